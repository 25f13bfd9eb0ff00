//! The links pass: each released link's unit vector, length and one value per link that the
//! model asks for (the regulators' row term, LMS's tension), in one vectorised loop shared by
//! every model, and the check for links of no length.

use undertow_core::RhsError;

use super::data::{link, Link, Nodes};
use super::surface::Hydro;
use super::{Tether, STRIDE, V3};
use crate::winch::Coiling;

impl Tether {
    /// The released links `first..links`: each link's unit vector and length, and `extra(link,
    /// given length)` into `q`. The links between two elements go through one vectorised loop;
    /// the link at the root (or drum) and the link to the `to` port are computed apart. Returns
    /// whether some released element but the last reaches the free surface
    /// (`Tether::at_surface`).
    #[inline(always)]
    pub(super) fn links_pass<X: Fn(&Link, f64) -> f64>(
        &mut self,
        nodes: &Nodes,
        c: Coiling,
        extra: X,
    ) -> bool {
        let (n, first, l_link) = (self.n, c.first, self.l_link);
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
            reaches = links_kernel(
                &|lk: &Link| extra(lk, l_link),
                &hydro,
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
        reaches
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

// The vectorised loops are functions of separate slices: the compiler then knows that no two
// of them overlap (no run-time overlap checks before each loop).

/// The links between consecutive elements of `yel` (one fewer than the elements): unit
/// vectors, lengths and `extra(link)` into `out`. The external forces are a pass of their own
/// (`external_kernel`), so that the drag's square root does not wait on the link's. Returns
/// whether the span of some element but the last (about its node, with its own link, the one
/// just computed) reaches the free surface's lowest level (`Hydro::reaches`).
#[inline(always)]
pub(super) fn links_kernel<X: Fn(&Link) -> f64>(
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
        reaches |= u64::from(surface.reaches(a[2], lk.e.z));
    }
    reaches != 0
}
