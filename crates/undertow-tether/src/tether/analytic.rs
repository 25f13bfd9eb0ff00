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
use undertow_core::{BandMatrix, Env, PortId, PortKinematics};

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
    /// G_k = (I - e_k e_k^T) / l_k and H_k = d(e_k T_k)/dx_{k+1} of link k at the last
    /// evaluation (module documentation): `spring` its stiffness per metre K / l_link for an end
    /// spring, whose tension is a function of its length (`Tether::aceam_ends`), `None` for
    /// a link at a frozen tension.
    #[inline(always)]
    fn link_gh(&self, k: usize, spring: Option<f64>) -> (M3, M3) {
        let d = &self.data;
        let e = d.soa.e(k);
        let eet = e * e.transpose();
        let g = (M3::identity() - eet) / d.len[k];
        let mut h = g * d.tension[k];
        if let Some(spring) = spring {
            h += eet * spring;
        }
        (g, h)
    }

    /// The end spring's force on `port` by the entries of its end element
    /// ([`undertow_core::Component::port_force_jacobian`]), at the last evaluation: the force
    /// is e T of the end link (`from`: +e_first T, the link from the port to the element;
    /// `to`: -e_n T, the link from the element to the port), so its derivative by the element's
    /// position is H of that link either way, and nothing by its velocity. `false` for a
    /// tether without end springs, a port it does not hold, or an end link without a length
    /// (an element at the drum as it is released).
    pub(super) fn end_force_jacobian(&self, port: PortId, out: &mut [V3]) -> bool {
        let InternalModel::Aceam {
            ends: Ends::Spring { k },
            ..
        } = self.params.model
        else {
            return false;
        };
        let (n, first) = (self.n, self.data.first);
        let link = if port == self.from && first < n {
            first
        } else if Some(port) == self.to && n > 0 {
            n
        } else {
            return false;
        };
        let l = self.data.len[link];
        if out.len() != STRIDE || l.is_nan() || l <= 1e-9 * self.l_link {
            return false;
        }
        let (_, h) = self.link_gh(link, Some(k / self.l_link));
        for (c, v) in out[..3].iter_mut().enumerate() {
            *v = h.column(c).into_owned();
        }
        out[3..].fill(V3::zeros());
        true
    }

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
    /// into `jac`, zeroed or holding this function's last write with the same `lo`, `hi` and
    /// coiled elements (the same entries, every one rewritten). O(N), no allocation.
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
        // G_k and H_k of link k (an end spring's outside the regulated links)
        let gh = |k: usize| self.link_gh(k, (k < lo || k > hi).then_some(spring));
        let vel = |i: usize| V3::new(y[STRIDE * i - 3], y[STRIDE * i - 2], y[STRIDE * i - 1]);
        // element i's rows, with (G, H) of link i - 1 and of link i (if it has one)
        let element = |i: usize, (gp, hp): (M3, M3), (gi, hi): (M3, M3)| {
            let tau = if i < self.links { i } else { i - 1 };
            let t = d.soa.e(tau);
            let own_link = i < self.links;
            let (dfv, dft) = if self.wet {
                drag::force_jacobian(&self.drag, &t, &(vel(i) - vc))
            } else {
                (M3::zeros(), M3::zeros())
            };
            // W X, and M = W dF/dt + dW/dt F_total
            let (wh_p, wh_i, wdfv, m) = match self.aniso {
                Some(a) => {
                    let mut ftot = d.soa.f(i) - d.soa.e(i - 1) * d.tension[i - 1];
                    if own_link {
                        ftot += d.soa.e(i) * d.tension[i];
                    }
                    let w = a.matrix(&t);
                    (
                        w * hp,
                        w * hi,
                        w * dfv,
                        w * dft + a.tangent_jacobian(&t, &ftot),
                    )
                }
                None => {
                    let w = self.inv_mu;
                    (hp * w, hi * w, dfv * w, dft * w)
                }
            };
            let mut r = NodeRows {
                a: V3::new(f0[STRIDE * i - 3], f0[STRIDE * i - 2], f0[STRIDE * i - 1]),
                prev: wh_p,
                own: -wh_p,
                next: M3::zeros(),
                vel: wdfv,
            };
            if own_link {
                r.next += wh_i;
                r.own -= wh_i;
            }
            if tau == i {
                let mg = m * gi;
                r.next += mg;
                r.own -= mg;
            } else {
                let mg = m * gp;
                r.own += mg;
                r.prev -= mg;
            }
            r
        };
        // C row k's blocks: the positions of nodes k - 1 .. k + 2, the velocities of k, k + 1
        let zero_row = ([V3::zeros(); 4], [V3::zeros(); 2]);
        let zero_node = NodeRows {
            a: V3::zeros(),
            prev: M3::zeros(),
            own: M3::zeros(),
            next: M3::zeros(),
            vel: M3::zeros(),
        };
        // the last elements' rows and the last links' C rows, by number mod 4: element j's
        // columns are written, one after the other in the band storage (column-major), once
        // the rows of elements j - 1 .. j + 1 and of links j - 2 .. j + 1 are known
        let mut elements = [zero_node; 4];
        let mut crows = [zero_row; 4];
        let (ku, ld, size) = (jac.ku(), jac.kl() + jac.ku() + 1, jac.n());
        let data = jac.data_mut();
        let mut flush = |j: usize, elements: &[NodeRows; 4], crows: &[([V3; 4], [V3; 2]); 4]| {
            let base = SLOT * (j - 1);
            let (er, cr) = (|i: usize| &elements[i % 4], |k: usize| &crows[k % 4]);
            for c in 0..3 {
                // column x_j, c: rows from link j - 2's to element j + 1's
                let col = base + 1 + c;
                let mut put = |row: usize, v: f64| data[col * ld + ku + row - col] = v;
                if j >= 2 {
                    put(SLOT * (j - 2), cr(j - 2).0[3][c]);
                    for q in 0..3 {
                        put(SLOT * (j - 2) + 4 + q, er(j - 1).next[(q, c)]);
                    }
                }
                put(base, cr(j - 1).0[2][c]);
                for q in 0..3 {
                    put(base + 4 + q, er(j).own[(q, c)]);
                }
                if base + SLOT < size {
                    put(base + SLOT, cr(j).0[1][c]);
                }
                if j < n {
                    for q in 0..3 {
                        put(base + SLOT + 4 + q, er(j + 1).prev[(q, c)]);
                    }
                }
                if base + 2 * SLOT < size {
                    put(base + 2 * SLOT, cr(j + 1).0[0][c]);
                }
                // column v_j, c
                let col = base + 4 + c;
                let mut put = |row: usize, v: f64| data[col * ld + ku + row - col] = v;
                put(base, cr(j - 1).1[1][c]);
                put(base + 1 + c, 1.0);
                for q in 0..3 {
                    put(base + 4 + q, er(j).vel[(q, c)]);
                }
                if base + SLOT < size {
                    put(base + SLOT, cr(j).1[0][c]);
                }
            }
        };
        let mut link_prev = gh(0);
        for node in 1..=n + 1 {
            let link_own = if node < self.links {
                gh(node)
            } else {
                (M3::zeros(), M3::zeros())
            };
            let near = if node == 1 {
                // the `from` port: a_w + W e_0 T_0
                NodeRows {
                    a: from.a_w + from.inv_mass_w * d.soa.e(0) * d.tension[0],
                    next: from.inv_mass_w * link_prev.0 * d.tension[0],
                    ..zero_node
                }
            } else {
                elements[(node - 1) % 4]
            };
            let rows = if node <= n {
                element(node, link_prev, link_own)
            } else if let (true, Some(p)) = (hi == n, to) {
                // the `to` port: a_w - W e_n T_n
                let e = d.soa.e(n);
                NodeRows {
                    a: p.a_w - p.inv_mass_w * e * d.tension[n],
                    prev: p.inv_mass_w * link_prev.0 * d.tension[n],
                    ..zero_node
                }
            } else {
                zero_node
            };
            elements[node % 4] = rows;
            // the row of link k = node - 1, between node k (`near`) and node k + 1 (`rows`)
            let k = node - 1;
            let g_k = link_prev.0;
            link_prev = link_own;
            crows[k % 4] = if k < lo || k > hi {
                zero_row
            } else {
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
                let geo = g_k * (rows.a - near.a);
                let et = e.transpose();
                (
                    [
                        -(et * near.prev).transpose(),
                        (et * (rows.prev - near.own)).transpose() - geo + dq_x,
                        (et * (rows.own - near.next)).transpose() + geo - dq_x,
                        (et * rows.next).transpose(),
                    ],
                    [
                        -(et * near.vel).transpose() + dq_v,
                        (et * rows.vel).transpose() - dq_v,
                    ],
                )
            };
            if node >= 3 {
                flush(node - 2, &elements, &crows);
            }
        }
        // the last element: no element or link after it
        elements[(n + 1) % 4] = zero_node;
        crows[(n + 1) % 4] = zero_row;
        flush(n, &elements, &crows);
    }
}
