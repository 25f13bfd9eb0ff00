//! The lumped-mass-spring links pass: every released link's unit vector, length and spring
//! tension ([`crate::lms`]'s law), through the links kernel the regulators use too.

use undertow_core::RhsError;

use super::data::{link, sum_and_min, Link, Nodes};
use super::links::links_split;
use super::{Tether, STRIDE, V3};
use crate::lms;
use crate::winch::Coiling;

impl Tether {
    /// Lumped masses on springs: every released link's unit vector, length and tension (the
    /// link at the drum with its given length), and the check for coincident nodes. The
    /// external forces wait for `accel_pass`, so that the drag's square root is not on the
    /// same chain as the link's. Returns whether some element but the last reaches the free
    /// surface, as [`Tether::links_pass`].
    #[inline(always)]
    pub(super) fn lms(
        &mut self,
        nodes: &Nodes,
        c: Coiling,
        stiffness: f64,
        damping: f64,
    ) -> Result<bool, RhsError> {
        let (ks, cs) = (stiffness / self.l_link, damping / self.l_link);
        // without damping the links' rates are not needed: a third of the links pass
        if damping == 0.0 {
            self.lms_links(nodes, c, |lk: &Link, g| lms::spring_tension(ks, lk.l, g))
        } else {
            self.lms_links(nodes, c, |lk: &Link, g| {
                lms::tension(ks, cs, lk.l, lk.ld, g)
            })
        }
    }

    /// `lms` with `tension(link, given length)`.
    #[inline(always)]
    fn lms_links<T: Fn(&Link, f64) -> f64>(
        &mut self,
        nodes: &Nodes,
        c: Coiling,
        tension: T,
    ) -> Result<bool, RhsError> {
        let (n, links, first, l_link) = (self.n, self.links, c.first, self.l_link);
        let split = self.deep_split(nodes, c);
        let d = &mut self.data;
        let s = &mut d.soa;
        let y = nodes.y;
        let el = |i: usize| {
            let s = &y[STRIDE * (i - 1)..STRIDE * i];
            (V3::new(s[0], s[1], s[2]), V3::new(s[3], s[4], s[5]))
        };
        let (p1, v1) = el(first + 1);
        let lk = link(&nodes.from.p_w, &nodes.from.v_w, &p1, &v1);
        let l0 = lk.l;
        let (e0, t0) = if first > 0 && !(l0 > 0.0 && l0.is_finite()) {
            // the element at the drum at the instant it is released
            (V3::zeros(), 0.0)
        } else {
            (lk.e, tension(&lk, c.partial))
        };
        s.set_e(first, &e0);
        d.len[first] = l0;
        d.tension[first] = t0;
        d.force_from += e0 * t0;
        let a = first + 1..n;
        let (yel, _) = y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        let hydro = self.hydro;
        let reaches = links_split(
            &|lk: &Link| tension(lk, l_link),
            &hydro,
            split,
            yel,
            [
                &mut s.ex[a.clone()],
                &mut s.ey[a.clone()],
                &mut s.ez[a.clone()],
            ],
            &mut d.tension[a.clone()],
            &mut d.len[a],
        );
        if let Some(t) = nodes.to {
            let (p, v) = el(n);
            let lk = link(&p, &v, &t.p_w, &t.v_w);
            let tn = tension(&lk, l_link);
            s.set_e(n, &lk.e);
            d.len[n] = lk.l;
            d.tension[n] = tn;
            d.force_to -= lk.e * tn;
        }
        let (rest, least) = sum_and_min(&d.len[first + 1..links]);
        d.length = l0 + rest;
        d.least = least;
        // the link at the drum may have no length; every other link must have one
        if !(rest.is_finite() && least > 0.0 && (first > 0 || (l0 > 0.0 && l0.is_finite()))) {
            return Err(self.bad_link(first, "its two nodes coincide"));
        }
        Ok(reaches || self.deep_reaches(nodes, first, split))
    }
}
