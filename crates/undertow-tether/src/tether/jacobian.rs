//! An approximate, banded Jacobian of an ACEAM tether for the implicit scheme (issue 15).
//!
//! The regulators' tensions come from a solve over every link, so the true Jacobian is dense.
//! What makes the explicit schemes take short steps is local: the transverse waves across the
//! shortest links, whose stiffness is the geometric one of each link at its tension,
//! T / l (I - e e^T). This is the Jacobian with the last evaluation's tensions frozen, plus
//! the local parts a link's tension changes by:
//!
//! - an end spring (`ends: Spring(k)`): its axial stiffness k / l_link along e e^T;
//! - a regulated link: the regulator's reference model T1 l'' + l' + (l - l_g) / T0 = 0 read as
//!   a spring and damper of the link alone, stiffness 1 / (T0 T1 w_s) and damping 1 / (T1 w_s)
//!   along e e^T, w_s the sum of its two elements' inverse masses (the global solve spreads the
//!   same response over the neighbouring links: the Newton iterations absorb the difference);
//! - the drag's derivative with respect to the element's own velocity (its tangent frozen).
//!
//! In the interleaved layout (x, v per element) an element's acceleration reaches its
//! neighbours' positions and velocities: the band is (11, 8), as for a damped LMS, and its
//! Newton matrix is factorized in O(N). An anisotropic element is taken with its normal inverse
//! mass (the transverse waves are what the band is for).

use nalgebra::Matrix3;
use undertow_core::Env;
use undertow_ode::BandMatrix;

use super::data::element;
use super::{Tether, STRIDE, V3};
use crate::params::{Ends, InternalModel};

/// Which approximation the band holds (the prototype's candidates; `Regulated` is kept).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum BandModel {
    /// Not provided: the implicit scheme takes forward differences of the whole RHS over the
    /// band (the global coupling is then aliased into it).
    Differences,
    /// Frozen tensions (geometric stiffness), end springs and drag.
    Geometric,
    /// [`BandModel::Geometric`] plus each regulated link's reference model as a local spring
    /// and damper.
    Regulated,
    /// The exact regulator's augmented Jacobian (`augmented.rs`), `Regulated` where it does
    /// not apply.
    Augmented,
}

impl BandModel {
    /// The prototype's switch (UNDERTOW_ACEAM_BAND = differences | geometric | regulated).
    pub fn from_env() -> Self {
        match std::env::var("UNDERTOW_ACEAM_BAND").as_deref() {
            Ok("differences") => Self::Differences,
            Ok("geometric") => Self::Geometric,
            Ok("regulated") => Self::Regulated,
            _ => Self::Augmented,
        }
    }
}

/// Adds `w m` to the 3x3 block of `jac` at (row, col).
#[inline(always)]
fn add_block(jac: &mut BandMatrix, row: usize, col: usize, w: f64, m: &Matrix3<f64>) {
    for r in 0..3 {
        for c in 0..3 {
            let ix = jac.index(row + r, col + c);
            jac.data_mut()[ix] += w * m[(r, c)];
        }
    }
}

impl Tether {
    /// Writes the approximate Jacobian (module documentation) from the last evaluation, at the
    /// state `y`. `false` for LMS (its finite-difference band is exact) and for
    /// [`BandModel::Differences`].
    pub(super) fn write_band_jacobian(&self, env: &Env, y: &[f64], jac: &mut BandMatrix) -> bool {
        let (inv_t0, inv_t1, spring) = match self.params.model {
            InternalModel::Aceam { t0, t1, ends, .. } => (
                1.0 / t0,
                1.0 / t1,
                match ends {
                    Ends::Spring { k } => Some(k),
                    Ends::Constraint => None,
                },
            ),
            InternalModel::LumpedMass { .. } => return false,
        };
        if self.band_model == BandModel::Differences {
            return false;
        }
        let regulated = self.band_model != BandModel::Geometric;
        let d = &self.data;
        let (n, first) = (self.n, d.first);
        let w = self.aniso.map_or(self.inv_mu, |a| a.wn);
        let is_element = |i: usize| i > first && i <= n;
        let pos = |i: usize| STRIDE * (i - 1);
        let vel = |i: usize| STRIDE * (i - 1) + 3;
        for i in 1..=n {
            for c in 0..3 {
                let ix = jac.index(pos(i) + c, vel(i) + c);
                jac.data_mut()[ix] = 1.0;
            }
        }
        let id = Matrix3::identity();
        for k in first..self.links {
            let (a, b) = (k, k + 1);
            let e = d.soa.e(k);
            let l = d.len[k];
            if !(l > 0.0) || e == V3::zeros() {
                continue;
            }
            let eet = e * e.transpose();
            let spring_link = spring.is_some() && (k == first || (k == n && self.to.is_some()));
            let (stiff, damp) = if spring_link {
                (spring.unwrap_or(0.0) / self.l_link, 0.0)
            } else if regulated {
                let ws = w * (is_element(a) as u8 + is_element(b) as u8) as f64;
                (inv_t0 * inv_t1 / ws, inv_t1 / ws)
            } else {
                (0.0, 0.0)
            };
            let g = eet * stiff + (id - eet) * (d.tension[k] / l);
            let cm = eet * damp;
            for (node, sign) in [(a, 1.0), (b, -1.0)] {
                if !is_element(node) {
                    continue;
                }
                let row = vel(node);
                for (other, s2) in [(b, 1.0), (a, -1.0)] {
                    if is_element(other) {
                        add_block(jac, row, pos(other), sign * s2 * w, &g);
                        if damp != 0.0 {
                            add_block(jac, row, vel(other), sign * s2 * w, &cm);
                        }
                    }
                }
            }
        }
        if self.wet {
            let dc = self.drag;
            for i in first + 1..=n {
                let (p, v) = element(y, i);
                let t = d.soa.e(if i == n && self.to.is_none() { n - 1 } else { i });
                let vf = v - env.current_at(&p);
                let vt = t.dot(&vf);
                let vp = vf - t * vt;
                let vn = vp.norm();
                let tt = t * t.transpose();
                let mut m = tt * (-2.0 * dc.tangential * vt.abs());
                if vn > 0.0 {
                    m -= ((id - tt) * vn + vp * vp.transpose() / vn) * dc.normal;
                }
                add_block(jac, vel(i), vel(i), w, &m);
            }
        }
        true
    }
}
