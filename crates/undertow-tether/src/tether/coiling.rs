//! The tether on a winch (eq. 7): the released length, which links are coiled and the given
//! length of the partly coiled one, the exact regulator's feed-forward of that length, and the
//! coiled elements, which follow places laid out behind the drum.

use undertow_core::{BandMatrix, PortKinematics};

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

    /// The coiled elements' rows of the Jacobian of [`Tether::track_coiled`] at `y`, exact,
    /// written into `jac` (state entry `j` at row and column `slot(j)`) over whatever the
    /// differences put there: a coiled element's derivative reads its own state (−1/τ on the
    /// diagonal, τ = `COILED_TRACKING`) and, through the drum link's direction e and length L
    /// (from the drum `from.p_w` to the first released element `first + 1`), that element's
    /// position p. With P = I − e eᵀ, σ_i = i l_link − coiled + stretch and the pay-out rate
    /// ṡ: ∂ẋ_i/∂p = ṡ P / L + (σ_i P / L + [stretch > 0] e eᵀ) / τ, ∂v̇_i/∂p = ṡ P / (L τ).
    /// The entries beyond the band (all but the last few coiled elements') are outside
    /// entries ([`BandMatrix::set_outside`]): nothing reads a coiled element's state but
    /// itself, so the band solves take them exactly. Column groups of differences credit
    /// those rows' response to p to a column in the band, which this overwrites.
    pub(super) fn coiled_jacobian(
        &self,
        t: f64,
        from: &PortKinematics,
        y: &[f64],
        slot: impl Fn(usize) -> usize,
        jac: &mut BandMatrix,
    ) {
        let d = &self.data;
        let first = d.first;
        if first == 0 || self.winch.is_none() {
            return;
        }
        let (kl, ku, size) = (jac.kl(), jac.ku(), jac.n());
        let tau = COILED_TRACKING;
        let s0 = STRIDE * first;
        let p = super::V3::new(y[s0], y[s0 + 1], y[s0 + 2]);
        let delta = p - from.p_w;
        let len = delta.norm();
        let coupled = len > 0.0 && len.is_finite();
        let e = if coupled {
            delta / len
        } else {
            super::V3::zeros()
        };
        let coiled = self.params.length - d.paid_out;
        let rate = self.winch.as_ref().map_or(0.0, |w| w.rate(t));
        let stretch = len - d.lg_partial;
        let taut = if stretch > 0.0 { 1.0 } else { 0.0 };
        // allocates only when more elements are coiled than at any Jacobian before
        jac.reserve_outside(first * 3 * STRIDE);
        for i in 1..=first {
            let sigma = i as f64 * self.l_link - coiled + stretch.max(0.0);
            for q in 0..STRIDE {
                let r = slot(STRIDE * (i - 1) + q);
                for c in r.saturating_sub(kl)..=(r + ku).min(size - 1) {
                    jac.set(r, c, 0.0);
                }
                jac.set(r, r, -1.0 / tau);
                if !coupled {
                    continue;
                }
                let a = q % 3;
                for b in 0..3 {
                    let proj = f64::from(u8::from(a == b)) - e[a] * e[b];
                    let v = if q < 3 {
                        rate * proj / len + (sigma * proj / len + taut * e[a] * e[b]) / tau
                    } else {
                        rate * proj / (len * tau)
                    };
                    let c = slot(s0 + b);
                    if v == 0.0 {
                        continue;
                    }
                    if c <= r + ku && r <= c + kl {
                        jac.set(r, c, v);
                    } else {
                        jac.set_outside(r, c, v);
                    }
                }
            }
        }
    }
}
