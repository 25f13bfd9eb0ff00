//! The A and C blocks of the exact regulator's augmented Jacobian in closed form (issue 15;
//! docs/model.md, "Analytic A and C"): A = ∂f/∂y and C = ∂R/∂y at frozen tensions, for a
//! tether whose right-hand side has only the terms written here: the link forces (regulated
//! tensions frozen, end springs as functions of their lengths), gravity and buoyancy
//! (constant), the Morison drag on the velocity relative to a uniform current (or none, in
//! vacuum), the inverse mass with normal and axial added mass (a function of the element's
//! tangent), and the regulator's rows R_k = e_k . (a_{k+1} - a_k) - q_k with the ports held.
//! Anything else (a winch, seabed or obstacle contact, waves, a current that varies with
//! depth, an element at the free surface) is left to the forward differences of
//! `augmented.rs` (`Tether::analytic`, chosen at set-up; the free surface per Jacobian).
//!
//! With e_k, l_k and T_k link k's unit vector, length and (frozen or spring) tension,
//! G_k = (I - e_k e_k^T) / l_k (de_k/dx_{k+1} = G_k = -de_k/dx_k) and
//! H_k = T_k G_k (+ (K / l_link) e_k e_k^T for an end spring): d(e_k T_k)/dx_{k+1} = H_k.
//! Element i's acceleration a_i = W(t) (F(t, v_i) + e_i T_i - e_{i-1} T_{i-1}), t its tangent
//! link's e (its own link, a free end's the link before), has
//!
//!   da_i/dv_i = W dF/dv,
//!   da_i/dx_{i+1} = W H_i + [t = e_i] M G_i,
//!   da_i/dx_i = -W (H_i + H_{i-1}) - [t = e_i] M G_i + [t = e_{i-1}] M G_{i-1},
//!   da_i/dx_{i-1} = W H_{i-1} - [t = e_{i-1}] M G_{i-1},
//!
//! with M = W dF/dt + dW/dt (F + link forces) (`drag::force_jacobian`,
//! `Aniso::tangent_jacobian`). Row k of the regulator:
//! dR_k/dy = (a_{k+1} - a_k)^T de_k/dy + e_k^T (da_{k+1}/dy - da_k/dy) - dq_k/dy
//! (`exact_q_jacobian`), a port's acceleration a_w ± W_port e T with its W_port held.

use nalgebra::Matrix3;
use undertow_core::{BandMatrix, Env, PortKinematics};

use super::exact::exact_q_jacobian;
use super::{Tether, STRIDE, V3};
use crate::drag;
use crate::params::{Ends, InternalModel};

type M3 = Matrix3<f64>;

/// Augmented rows per element (as `augmented.rs`).
const SLOT: usize = STRIDE + 1;

/// A node's acceleration at frozen tensions and its derivatives (3x3 blocks, rows the
/// acceleration) by the positions of the node before it, its own and the next, and its own
/// velocity; a port's has only the entry of its neighbouring element.
#[derive(Clone, Copy)]
struct NodeRows {
    a: V3,
    prev: M3,
    own: M3,
    next: M3,
    vel: M3,
}

impl Tether {
    /// Whether A and C are written in closed form: the exact regulator for rods and none of the
    /// terms this file does not cover (module documentation), for the medium `env`. Decided at
    /// set-up (`Tether::analytic`).
    pub(super) fn analytic_covers(&self, env: &Env) -> bool {
        let uniform = env.water.as_ref().is_none_or(|w| w.current.is_uniform());
        self.winch.is_none()
            && self.contact.is_none()
            && self.sea.is_none()
            && (!self.wet || uniform)
            && matches!(
                self.params.model,
                InternalModel::Aceam {
                    regulator: crate::params::Regulator::Exact,
                    slack: crate::params::Slack::Rod,
                    ..
                }
            )
    }

    /// Writes A (the elements' rows) and C (the rows of the regulated links `lo..=hi`) at `y`
    /// in closed form, right after a frozen-tension evaluation there whose derivative is `f0`,
    /// into a zeroed `jac`. O(N), no allocation.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn analytic_a_c(
        &self,
        env: &Env,
        y: &[f64],
        f0: &[f64],
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        (lo, hi): (usize, usize),
        jac: &mut BandMatrix,
    ) {
        let InternalModel::Aceam { t0, t1, ends, .. } = self.params.model else {
            unreachable!("the augmented Jacobian is ACEAM's")
        };
        let inv_t = (1.0 / t0, 1.0 / t1);
        let spring = match ends {
            Ends::Spring { k } => k / self.l_link,
            Ends::Constraint => 0.0,
        };
        let n = self.n;
        let d = &self.data;
        let vc = env.current_at(&V3::zeros());
        let g = |k: usize| {
            let e = d.soa.e(k);
            (M3::identity() - e * e.transpose()) / d.len[k]
        };
        let h = |k: usize| {
            let e = d.soa.e(k);
            let mut m = g(k) * d.tension[k];
            if k < lo || k > hi {
                m += e * e.transpose() * spring;
            }
            m
        };
        let vel = |i: usize| V3::new(y[STRIDE * i - 3], y[STRIDE * i - 2], y[STRIDE * i - 1]);
        let element = |i: usize| {
            let tau = if i < self.links { i } else { i - 1 };
            let t = d.soa.e(tau);
            let own_link = i < self.links;
            let mut ftot = d.soa.f(i) - d.soa.e(i - 1) * d.tension[i - 1];
            if own_link {
                ftot += d.soa.e(i) * d.tension[i];
            }
            let (w, dw) = match self.aniso {
                Some(a) => (a.matrix(&t), a.tangent_jacobian(&t, &ftot)),
                None => (M3::identity() * self.inv_mu, M3::zeros()),
            };
            let (dfv, dft) = if self.wet {
                drag::force_jacobian(&self.drag, &t, &(vel(i) - vc))
            } else {
                (M3::zeros(), M3::zeros())
            };
            let m = w * dft + dw;
            let (gp, hp) = (g(i - 1), h(i - 1));
            let mut r = NodeRows {
                a: V3::new(f0[STRIDE * i - 3], f0[STRIDE * i - 2], f0[STRIDE * i - 1]),
                prev: w * hp,
                own: -(w * hp),
                next: M3::zeros(),
                vel: w * dfv,
            };
            if own_link {
                let hi = w * h(i);
                r.next += hi;
                r.own -= hi;
            }
            if tau == i {
                let mg = m * g(i);
                r.next += mg;
                r.own -= mg;
            } else {
                let mg = m * gp;
                r.own += mg;
                r.prev -= mg;
            }
            r
        };
        // augmented columns of element j's positions and velocities
        let xcol = |j: usize| SLOT * (j - 1) + 1;
        let vcol = |j: usize| SLOT * (j - 1) + 4;
        let mut before: Option<NodeRows> = None;
        for node in 1..=n + 1 {
            let rows = if node <= n {
                let r = element(node);
                let base = SLOT * (node - 1);
                for q in 0..3 {
                    jac.set(base + 1 + q, vcol(node) + q, 1.0);
                    let row = base + 4 + q;
                    for c in 0..3 {
                        if node > 1 {
                            jac.set(row, xcol(node - 1) + c, r.prev[(q, c)]);
                        }
                        jac.set(row, xcol(node) + c, r.own[(q, c)]);
                        if node < n {
                            jac.set(row, xcol(node + 1) + c, r.next[(q, c)]);
                        }
                        jac.set(row, vcol(node) + c, r.vel[(q, c)]);
                    }
                }
                r
            } else if let (true, Some(p)) = (hi == n, to) {
                // the `to` port: a_w - W e_n T_n
                let e = d.soa.e(n);
                NodeRows {
                    a: p.a_w - p.inv_mass_w * e * d.tension[n],
                    prev: p.inv_mass_w * g(n) * d.tension[n],
                    own: M3::zeros(),
                    next: M3::zeros(),
                    vel: M3::zeros(),
                }
            } else {
                break;
            };
            // the row of link k = node - 1, between node k (`before`) and node k + 1 (`rows`)
            let k = node - 1;
            let near = match before {
                Some(r) => r,
                // the `from` port: a_w + W e_0 T_0
                None => NodeRows {
                    a: from.a_w + from.inv_mass_w * d.soa.e(0) * d.tension[0],
                    prev: M3::zeros(),
                    own: M3::zeros(),
                    next: from.inv_mass_w * g(0) * d.tension[0],
                    vel: M3::zeros(),
                },
            };
            before = Some(rows);
            if k < lo || k > hi {
                continue;
            }
            let e = d.soa.e(k);
            let (v_near, v_far) = (
                if k >= 1 { vel(k) } else { from.v_w },
                if k < n {
                    vel(k + 1)
                } else {
                    to.map_or(V3::zeros(), |p| p.v_w)
                },
            );
            let (dq_x, dq_v) = exact_q_jacobian(&e, d.len[k], &(v_far - v_near), inv_t);
            let geo = g(k) * (rows.a - near.a);
            let et = e.transpose();
            // positions of nodes k - 1, k, k + 1, k + 2 and velocities of k, k + 1
            let px = [
                -(et * near.prev).transpose(),
                (et * (rows.prev - near.own)).transpose() - geo + dq_x,
                (et * (rows.own - near.next)).transpose() + geo - dq_x,
                (et * rows.next).transpose(),
            ];
            let pv = [
                -(et * near.vel).transpose() + dq_v,
                (et * rows.vel).transpose() - dq_v,
            ];
            let row = SLOT * k;
            for (s, p) in px.iter().enumerate() {
                let j = (k + s).wrapping_sub(1);
                if (1..=n).contains(&j) {
                    for c in 0..3 {
                        jac.set(row, xcol(j) + c, p[c]);
                    }
                }
            }
            for (s, p) in pv.iter().enumerate() {
                let j = k + s;
                if (1..=n).contains(&j) {
                    for c in 0..3 {
                        jac.set(row, vcol(j) + c, p[c]);
                    }
                }
            }
        }
    }
}
