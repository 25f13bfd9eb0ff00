//! The tether on a winch (eq. 7): the released length, which links are coiled and the given
//! length of the partly coiled one, the exact regulator's feed-forward of that length, and the
//! coiled elements, which follow places laid out behind the drum.

use undertow_core::PortKinematics;

use super::{Tether, STRIDE};
use crate::params::{Ends, InternalModel};
use crate::winch::Coiling;
use crate::COILED_TRACKING;

impl Tether {
    /// Released length L_r(t) \[m\].
    pub fn paid_out(&self, t: f64) -> f64 {
        match &self.winch {
            Some(w) => w.paid_out(w.initial_length().unwrap_or(self.params.length), t),
            None => self.params.length,
        }
    }

    pub(super) fn coiling(&self, t: f64) -> Coiling {
        match &self.winch {
            Some(_) => Coiling::with_floor(
                self.params.length,
                self.paid_out(t),
                self.l_link,
                self.n - 1,
                self.drum_floor(),
            ),
            None => Coiling {
                first: 0,
                partial: self.l_link,
            },
        }
    }

    /// The drum link's shortest given length \[m\]: the winch's `coil_floor` l_link (0
    /// without a winch).
    pub(super) fn drum_floor(&self) -> f64 {
        self.winch
            .as_ref()
            .map_or(0.0, |w| w.coil_floor() * self.l_link)
    }

    /// The exact regulator's feed-forward l_g' / T1 + l_g'' [m/s^2] for the partly coiled link
    /// with constraint ends (its given length is L_r - (L_full - (q_r + 1) l_link), so l_g' is
    /// the pay-out rate); zero when the coiling is clamped (all but one element coiled, or
    /// nothing coiled) and for other models (spring ends hold that link by the proportional law).
    pub(super) fn feed_forward(&self, t: f64, released: f64, first: usize) -> f64 {
        let (Some(w), InternalModel::Aceam { t1, ends, .. }) = (&self.winch, self.params.model)
        else {
            return 0.0;
        };
        let coiled = self.params.length - released;
        let tracking =
            coiled >= 0.0 && ((coiled + self.drum_floor()) / self.l_link).floor() as usize == first;
        if ends == Ends::Constraint && tracking {
            w.rate(t) / t1 + w.accel(t)
        } else {
            0.0
        }
    }

    /// Given length \[m\] of link k (eq. 7): link `lg_first` is partly coiled.
    pub(super) fn given(&self, k: usize) -> f64 {
        if k == self.data.lg_first {
            self.data.lg_partial
        } else {
            self.l_link
        }
    }

    /// Links wholly coiled on the drum: no length, no tension.
    pub(super) fn clear_coiled(&mut self, first: usize) {
        self.data.len[..first].fill(0.0);
        self.data.tension[..first].fill(0.0);
    }

    /// The coiled elements `1..=first` (`first > 0`) follow places laid out behind the drum
    /// along the drum link, at their arc length on the tether, moving with the pay-out rate, so
    /// that a released element leaves the drum where and as fast as the drum pays out. The
    /// places are shifted out by the drum link's stretch (its length beyond its given length,
    /// never negative), so that a released element joins its neighbour at one link length when
    /// the tether is taut, and piles up at the drum when it is paid out faster than the tether
    /// moves away (a slack drum link has no stretch).
    pub(super) fn track_coiled(
        &self,
        t: f64,
        c: Coiling,
        from: &PortKinematics,
        y: &[f64],
        dydt: &mut [f64],
    ) {
        let d = &self.data;
        let first = c.first;
        let coiled = self.params.length - d.paid_out;
        let rate = self.winch.as_ref().map_or(0.0, |w| w.rate(t));
        let e = d.soa.e(first);
        let stretch = (d.len[first] - c.partial).max(0.0);
        let v_target = from.v_w + e * rate;
        for i in 1..=first {
            let s = STRIDE * (i - 1);
            let p_target = from.p_w + e * (i as f64 * self.l_link - coiled + stretch);
            for a in 0..3 {
                dydt[s + a] = v_target[a] + (p_target[a] - y[s + a]) / COILED_TRACKING;
                dydt[s + 3 + a] = from.a_w[a] + (v_target[a] - y[s + 3 + a]) / COILED_TRACKING;
            }
        }
    }
}
