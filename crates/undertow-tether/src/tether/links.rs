//! The links pass: each released link's unit vector, length and one value per link that the
//! model asks for (the regulators' row term, LMS's tension), in one vectorised loop shared by
//! every model, and the check for links of no length.

use undertow_core::RhsError;

use super::data::{link, sum_and_min, Link, Nodes};
use super::surface::Hydro;
use super::{Tether, STRIDE, V3};
use crate::winch::Coiling;

impl Tether {
    /// The released links `first..links`: each link's unit vector and length, and `extra(link,
    /// given length)` into `q`; their sum and the shortest but the drum's into the data. The
    /// links between two elements go through one vectorised loop; the link at the root (or
    /// drum) and the link to the `to` port are computed apart. Returns whether some released
    /// element but the last reaches the free surface (`Tether::at_surface`): tested in the loop
    /// only where no bound on the tether's reach rules it out (`Tether::deep_split`).
    #[inline(always)]
    pub(super) fn links_pass<X: Fn(&Link, f64) -> f64>(
        &mut self,
        nodes: &Nodes,
        c: Coiling,
        extra: X,
    ) -> bool {
        let (n, first, l_link) = (self.n, c.first, self.l_link);
        let split = self.deep_split(nodes, c);
        let d = &mut self.data;
        let s = &mut d.soa;
        let out = &mut s.q;
        let (p0, v0) = nodes.at(first);
        let (p1, v1) = nodes.at(first + 1);
        let lk = link(&p0, &v0, &p1, &v1);
        (s.ex[first], s.ey[first], s.ez[first]) = (lk.e.x, lk.e.y, lk.e.z);
        d.len[first] = lk.l;
        out[first] = extra(&lk, c.partial);
        let (yel, _) = nodes.y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        let hydro = self.hydro;
        let mut reaches = false;
        if n > first + 1 {
            let a = first + 1..n;
            reaches = links_split(
                &|lk: &Link| extra(lk, l_link),
                &hydro,
                split,
                yel,
                [
                    &mut s.ex[a.clone()],
                    &mut s.ey[a.clone()],
                    &mut s.ez[a.clone()],
                ],
                &mut out[a.clone()],
                &mut d.len[a],
            );
        }
        if let Some(t) = nodes.to {
            let (p, v) = nodes.at(n);
            let lk = link(&p, &v, &t.p_w, &t.v_w);
            (s.ex[n], s.ey[n], s.ez[n]) = (lk.e.x, lk.e.y, lk.e.z);
            d.len[n] = lk.l;
            out[n] = extra(&lk, l_link);
        }
        let (rest, least) = sum_and_min(&d.len[first + 1..self.links]);
        d.length = d.len[first] + rest;
        d.least = least;
        reaches || self.deep_reaches(nodes, first, split)
    }

    /// Which elements of the links loop (`first + 1..n`, numbered from 0 there) may be left
    /// untested for the surface, from the heights of the two ends alone (O(1), before the
    /// links are computed): element i is no higher than the end it is counted from plus the
    /// links between, each taken at l_link (1 + [`STRETCH_MARGIN`]). The elements that bound
    /// cannot keep under the surface's lowest level, less the reach of an element's span, are
    /// tested (all of them when fewer than [`MIN_UNTESTED`] would not be). What the loop leaves
    /// untested is proven deep with the lengths it computed
    /// (`Tether::deep_reaches`); a line stretched by more than the margin is still right, only
    /// tested one by one more often.
    #[inline(always)]
    pub(super) fn deep_split(&self, nodes: &Nodes, c: Coiling) -> Split {
        const ALL: Split = Split { at: 0, head: false };
        if !self.wet {
            return ALL;
        }
        let (n, first, h) = (self.n, c.first, &self.hydro);
        let m = n.saturating_sub(first + 1);
        // the level a node must stay below [m] (+infinity without a free surface)
        let level = -h.crest - h.reach;
        let step = self.l_link * (1.0 + STRETCH_MARGIN);
        let full = c.partial * (1.0 + STRETCH_MARGIN) + (self.links - first - 1) as f64 * step;
        let z0 = nodes.from.p_w.z;
        // elements 0..s and the node after them under the root's bound: s + 1 < q
        let head = |q: f64| ((q.ceil() - 2.0).max(0.0) as usize).min(m);
        match nodes.to {
            Some(t) => {
                let zt = t.p_w.z;
                // the whole tether: halfway between the two ends' bounds
                if z0 + zt + full < 2.0 * level {
                    return ALL;
                }
                let head = head((level - z0) / step);
                // elements s..m and the node before them under the `to` port's bound
                let s = (n + 1 - first) as f64 - (level - zt) / step;
                let tail = ((s.floor() + 1.0).max(0.0) as usize).min(m);
                if head.max(m - tail) < MIN_UNTESTED {
                    // too few to pay for the second loop and the proof
                    Split { at: m, head: false }
                } else if head > m - tail {
                    Split {
                        at: head,
                        head: true,
                    }
                } else {
                    Split {
                        at: tail,
                        head: false,
                    }
                }
            }
            None if z0 + full < level => ALL,
            None => match head((level - z0) / step) {
                at if at < MIN_UNTESTED => Split { at: m, head: false },
                at => Split { at, head: true },
            },
        }
    }

    /// Whether some element the links loop left untested (`split`) reaches the surface. First
    /// the proof that none does, from the lengths just computed: the untested elements lie on
    /// the chain between two nodes whose heights are known (the tested element next to them,
    /// the root or the `to` port), so each is no higher than half the two heights and the
    /// chain's length together (no higher than the one node plus the chain, for a free end);
    /// the chain's length is this evaluation's sum less the tested links', each at least the
    /// shortest link (O(1)). Only if that bound fails are the untested elements tested one by
    /// one (the links' own tangents).
    #[inline(always)]
    pub(super) fn deep_reaches(&self, nodes: &Nodes, first: usize, split: Split) -> bool {
        let (n, links, d) = (self.n, self.links, &self.data);
        let m = n.saturating_sub(first + 1);
        if !self.wet || (!split.head && split.at >= m) {
            // nothing untested
            return false;
        }
        let z = |i: usize| nodes.y[STRIDE * (i - 1) + 2];
        let z0 = nodes.from.p_w.z;
        // the untested elements (by element number), the chain's end nodes' heights and the
        // tested links, which the chain leaves out (each no shorter than the shortest, the
        // drum's link its own length)
        let (deep, (za, zb), tested) = if split.head {
            let b = first + split.at.min(m) + 1;
            let tested = (links - b) as f64 * d.least;
            (first + 1..b, (z0, Some(z(b))), tested)
        } else if split.at == 0 {
            (
                first + 1..first + 1 + m,
                (z0, nodes.to.map(|t| t.p_w.z)),
                0.0,
            )
        } else {
            let b = first + split.at.min(m);
            let tested = d.len[first] + (b - first - 1) as f64 * d.least;
            (
                b + 1..first + 1 + m,
                (z(b), nodes.to.map(|t| t.p_w.z)),
                tested,
            )
        };
        if deep.is_empty() {
            return false;
        }
        let chain = d.length - tested;
        // the sums' round-off, generously
        let slack = 1e-12 * links as f64 * d.length;
        let top = match zb {
            Some(zb) => 0.5 * (za + zb + chain),
            None => za + chain,
        };
        let h = self.hydro;
        top + slack + h.reach >= -h.crest && self.test_each(nodes, deep)
    }

    /// Whether one of the elements `deep` reaches the surface, each tested with its own link
    /// (where the bound of [`Tether::deep_reaches`] fails: rare, out of line).
    #[cold]
    #[inline(never)]
    fn test_each(&self, nodes: &Nodes, deep: std::ops::Range<usize>) -> bool {
        let z = |i: usize| nodes.y[STRIDE * (i - 1) + 2];
        deep.into_iter()
            .any(|i| self.hydro.reaches(z(i), self.data.soa.ez[i]))
    }

    /// The external force on each element with its own link as its tangent (after
    /// [`Tether::links_pass`]; a free end's is [`Tether::free_end`]).
    #[inline(always)]
    pub(super) fn external_pass<E: Fn(&V3, &V3, &V3) -> V3>(&mut self, ext: &E, nodes: &Nodes) {
        let (n, first) = (self.n, nodes.first);
        let s = &mut self.data.soa;
        let (yel, _) = nodes.y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        // every element with a link of its own; a free end's tangent is the link before
        let last = if nodes.to.is_some() { n } else { n - 1 };
        let a = first + 1..last + 1;
        super::external::external_kernel(
            ext,
            [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
            &yel[..last - first],
            [&mut s.fx[a.clone()], &mut s.fy[a.clone()], &mut s.fz[a]],
        );
    }

    /// The error for a link of zero or non-finite length, found after a pass that only checked
    /// the sum and the smallest of the lengths. The link at the drum may have zero length.
    pub(super) fn bad_link(&self, first: usize, what: &str) -> RhsError {
        let len = &self.data.len;
        let k = (first..self.links)
            .find(|&k| {
                let drum = k == first && first > 0 && len[k].is_finite();
                let fine = len[k] > 0.0 && len[k].is_finite();
                !(drum || fine)
            })
            .unwrap_or(first);
        RhsError {
            message: format!(
                "tether {}: link {k} has length {} ({what})",
                self.params.name, len[k]
            ),
        }
    }
}

/// How much longer than l_link the bound before the links pass takes each link (a margin for
/// the regulators' length error and LMS's stretch).
const STRETCH_MARGIN: f64 = 0.01;

/// The fewest elements worth a loop without the surface test of their own when the rest need
/// it (fewer cost more in the second loop and the proof than the test saves; measured,
/// docs/performance.md "Free surface check").
const MIN_UNTESTED: usize = 64;

// The vectorised loops are functions of separate slices: the compiler then knows that no two
// of them overlap (no run-time overlap checks before each loop).

/// Where the links loop tests the elements for the free surface (`Tether::deep_split`): the
/// loop's elements `0..at` are left untested and the rest tested (`head`), or the other way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Split {
    pub at: usize,
    pub head: bool,
}

/// [`links_kernel`] over the loop's two parts, the one `split` leaves untested without the
/// surface test. Returns whether a tested element reaches the surface.
#[inline(always)]
pub(super) fn links_split<X: Fn(&Link) -> f64>(
    extra: &X,
    surface: &Hydro,
    split: Split,
    yel: &[[f64; STRIDE]],
    [ex, ey, ez]: [&mut [f64]; 3],
    out: &mut [f64],
    len: &mut [f64],
) -> bool {
    let at = split.at.min(len.len());
    let (ex, ey, ez) = (
        ex.split_at_mut(at),
        ey.split_at_mut(at),
        ez.split_at_mut(at),
    );
    let (out, len) = (out.split_at_mut(at), len.split_at_mut(at));
    let (y0, y1) = (&yel[..at + 1], &yel[at..]);
    let (e0, e1) = ([ex.0, ey.0, ez.0], [ex.1, ey.1, ez.1]);
    if split.head {
        links_kernel::<false, X>(extra, surface, y0, e0, out.0, len.0);
        links_kernel::<true, X>(extra, surface, y1, e1, out.1, len.1)
    } else {
        let reaches = links_kernel::<true, X>(extra, surface, y0, e0, out.0, len.0);
        links_kernel::<false, X>(extra, surface, y1, e1, out.1, len.1);
        reaches
    }
}

// The vectorised loops are functions of separate slices: the compiler then knows that no two
// of them overlap (no run-time overlap checks before each loop).

/// The links between consecutive elements of `yel` (one fewer than the elements): unit
/// vectors, lengths and `extra(link)` into `out`. The external forces are a pass of their own
/// (`external_kernel`), so that the drag's square root does not wait on the link's. With
/// `TEST`, returns whether the span of some element but the last (about its node, with its own
/// link, the one just computed) reaches the free surface's lowest level (`Hydro::reaches`);
/// without, the loop is the one before the free surface and returns false.
#[inline(always)]
pub(super) fn links_kernel<const TEST: bool, X: Fn(&Link) -> f64>(
    extra: &X,
    surface: &Hydro,
    yel: &[[f64; STRIDE]],
    [ex, ey, ez]: [&mut [f64]; 3],
    out: &mut [f64],
    len: &mut [f64],
) -> bool {
    let m = len.len();
    let (yel, ex, ey, ez) = (&yel[..m + 1], &mut ex[..m], &mut ey[..m], &mut ez[..m]);
    let out = &mut out[..m];
    // an integer or, which vectorises with the loop (a floating-point max reduction would not)
    let mut reaches = 0u64;
    for k in 0..m {
        let (a, b) = (&yel[k], &yel[k + 1]);
        let lk = link(
            &V3::new(a[0], a[1], a[2]),
            &V3::new(a[3], a[4], a[5]),
            &V3::new(b[0], b[1], b[2]),
            &V3::new(b[3], b[4], b[5]),
        );
        (ex[k], ey[k], ez[k]) = (lk.e.x, lk.e.y, lk.e.z);
        len[k] = lk.l;
        out[k] = extra(&lk);
        if TEST {
            reaches |= u64::from(surface.reaches(a[2], lk.e.z));
        }
    }
    reaches != 0
}
