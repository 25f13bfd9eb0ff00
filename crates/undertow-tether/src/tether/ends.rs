//! ACEAM's end links, shared by both regulators: the link at the drum regulated to its moving
//! given length, the free end, the check for coincident nodes, the tether's length, the end
//! springs, and the force on an element that no regulator sets.

use undertow_core::RhsError;

use super::data::{link, Nodes};
use super::exact::exact_q;
use super::{Tether, V3};
use crate::winch::Coiling;
use crate::DRUM_LINK_FLOOR;

impl Tether {
    /// The link at the drum with constraint ends, regulated to its moving given length: the
    /// rate and acceleration of that length fed forward, so that hauling does not lag. Its
    /// centripetal term |dv_perp|^2 / l grows without bound as the link shortens to nothing (a
    /// point mass swinging on a vanishing radius, which a drum's fairlead does not let happen):
    /// below DRUM_LINK_FLOOR l_link it is taken at that radius (docs/model.md, "Winch").
    #[inline(always)]
    pub(super) fn drum_link(&mut self, nodes: &Nodes, c: Coiling, inv_t: (f64, f64)) {
        let (p0, v0) = nodes.at(c.first);
        let (p1, v1) = nodes.at(c.first + 1);
        let mut lk = link(&p0, &v0, &p1, &v1);
        let floor = DRUM_LINK_FLOOR * self.l_link;
        if lk.l < floor {
            lk.cen *= lk.l / floor;
        }
        self.data.soa.q[c.first] = exact_q(&lk, c.partial, inv_t) + self.data.lg_feed;
    }

    /// What the ACEAM models share after the links pass: the link at the drum (or root) with
    /// its given length, the free end, the check for coincident nodes, the length, and the end
    /// springs. Returns the springs' forces on their links (zero without springs): `from`
    /// pulls element first + 1 by -f_from, `to` pulls element n by +f_to.
    #[inline(always)]
    pub(super) fn aceam_ends<E: Fn(&V3, &V3, &V3) -> V3>(
        &mut self,
        ext: &E,
        nodes: &Nodes,
        c: Coiling,
        spring: Option<f64>,
    ) -> Result<(V3, V3), RhsError> {
        let (n, first, l_link) = (self.n, c.first, self.l_link);
        if first > 0 && self.data.len[first] < 1e-9 * l_link {
            // The element at the drum at the instant it is released: the link has no
            // direction yet and, with a given length of zero, no force either.
            self.data.soa.set_e(first, &V3::zeros());
            self.data.soa.q[first] = 0.0;
        }
        if self.to.is_none() {
            self.free_end(ext, nodes);
        }
        let d = &mut self.data;
        // the links pass summed the lengths
        let (total, least) = (d.length, d.least);
        if !(total.is_finite() && least > 0.0 && (first > 0 || d.len[first] > 0.0)) {
            return Err(self.bad_link(first, "its two nodes coincide or the state is not finite"));
        }
        let mut springs = (V3::zeros(), V3::zeros());
        if let Some(k) = spring {
            let t = k * (d.len[first] - c.partial) / l_link;
            springs.0 = d.soa.e(first) * t;
            d.tension[first] = t;
            d.force_from += springs.0;
            if self.to.is_some() {
                let t = k * (d.len[n] - l_link) / l_link;
                springs.1 = d.soa.e(n) * t;
                d.tension[n] = t;
                d.force_to -= springs.1;
            }
        }
        Ok(springs)
    }

    /// Force \[N\] on element i that no regulator sets, end springs included.
    #[inline(always)]
    pub(super) fn known_force(&self, i: usize, first: usize, (f_from, f_to): (V3, V3)) -> V3 {
        let mut f = self.data.soa.f(i);
        if i == first + 1 {
            f -= f_from;
        }
        if i == self.n {
            f += f_to;
        }
        f
    }
}
