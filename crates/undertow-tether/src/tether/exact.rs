//! The exact regulator (docs/model.md, "Regulator `Exact`"): the rows of its tridiagonal
//! system in the link tensions, solved for rods (the two-ended elimination) and for ropes (an
//! active set of taut links, re-solved while a link is asked to push).

use undertow_core::{PortKinematics, RhsError};

use super::data::{sum_and_min, Link, Soa};
use super::mass::{Aniso, InvMass};
use super::{Tether, V3};
use crate::aceam::exact;
use crate::SLACK_BAND;

/// The reference model's alpha - centripetal term of a link of given length `g` \[m\]: the exact
/// regulator's row term.
#[inline(always)]
pub(super) fn exact_q(lk: &Link, g: f64, (inv_t0, inv_t1): (f64, f64)) -> f64 {
    ((g - lk.l) * inv_t0 - lk.ld) * inv_t1 - lk.cen
}

/// The derivatives of [`exact_q`] by the position and the velocity of the link's far node
/// (node k + 1; the near node's are their negatives), for the unit vector `e`, length `l` and
/// relative velocity `dv` = v_{k+1} - v_k: with G = (I - e e^T) / l (the derivative of e),
/// l_dot = e . dv and cen = (|dv|^2 - l_dot^2) / l,
///
/// dq/dx = -(e / t0 + G dv) / t1 + (2 l_dot G dv + cen e) / l,
/// dq/dv = -e / t1 - 2 (dv - l_dot e) / l.
#[inline(always)]
pub(super) fn exact_q_jacobian(e: &V3, l: f64, dv: &V3, (inv_t0, inv_t1): (f64, f64)) -> (V3, V3) {
    let ld = e.dot(dv);
    let inv_l = 1.0 / l;
    let cen = (dv.norm_squared() - ld * ld) * inv_l;
    // G dv
    let gdv = (dv - e * ld) * inv_l;
    let dx = -(e * inv_t0 + gdv) * inv_t1 + (gdv * (2.0 * ld) + e * cen) * inv_l;
    let dvel = -e * inv_t1 - (dv - e * ld) * (2.0 * inv_l);
    (dx, dvel)
}

impl Tether {
    /// The exact regulator's row of link k: its right-hand side q_k - e_k . (b_{k+1} - b_k),
    /// with b the acceleration of a node without the regulated tensions (a port's own), and the
    /// inverse masses along the link of its two nodes.
    pub(super) fn exact_row(
        &self,
        k: usize,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        springs: (V3, V3),
    ) -> (f64, f64, f64) {
        let e = self.data.soa.e(k);
        let node = |i: usize| match to {
            Some(t) if i == self.n + 1 => (e.dot(&(t.inv_mass_w * e)), t.a_w),
            _ if i == first => (e.dot(&(from.inv_mass_w * e)), from.a_w),
            _ => {
                let w = self.node_inv_mass(i);
                (w, self.known_force(i, first, springs) * w)
            }
        };
        let ((wk, bk), (wk1, bk1)) = (node(k), node(k + 1));
        (self.data.soa.q[k] - e.dot(&(bk1 - bk)), wk, wk1)
    }

    /// The exact regulator for rods: the rows of the tridiagonal system (a vectorised pass for
    /// the interior rows, the end rows with their ports and springs), solved from both ends at
    /// once into the tensions.
    pub(super) fn exact_rod(
        &mut self,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        constraint: bool,
        springs: (V3, V3),
    ) -> Result<(), RhsError> {
        let (n, inv_mu) = (self.n, self.inv_mu);
        let row_to_port = constraint && to.is_some();
        let lo = if constraint { first } else { first + 1 };
        let hi = if row_to_port { n } else { n - 1 };
        if lo > hi {
            return Ok(());
        }
        let m = hi - lo + 1;
        if self.data.surface {
            let (wn, wa) = (
                std::mem::take(&mut self.data.wn),
                std::mem::take(&mut self.data.wa),
            );
            let w = |i: usize| Aniso {
                wn: wn[i],
                wa: wa[i],
            };
            self.tensor_rows(w, lo, hi, from, to, first, springs);
            (self.data.wn, self.data.wa) = (wn, wa);
        } else if let Some(w) = self.aniso {
            self.tensor_rows(|_| w, lo, hi, from, to, first, springs);
        } else {
            {
                let d = &mut self.data;
                let s = &d.soa;
                let (a, b) = (lo..lo + m, lo + 1..lo + 1 + m);
                rows_kernel(
                    inv_mu,
                    [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
                    [&s.ex[b.clone()], &s.ey[b.clone()], &s.ez[b.clone()]],
                    [&s.fx[a.clone()], &s.fy[a.clone()], &s.fz[a.clone()]],
                    [&s.fx[b.clone()], &s.fy[b.clone()], &s.fz[b]],
                    &s.q[a],
                    &mut d.diag[..m],
                    &mut d.sup[..m],
                    &mut d.rhs[..m],
                );
            }
            let d = &mut self.data;
            let s = &d.soa;
            if constraint {
                // the end rows at ports: a port's own acceleration and inverse mass
                let e = s.e(first);
                d.diag[0] = -(e.dot(&(from.inv_mass_w * e)) + inv_mu);
                d.rhs[0] = s.q[first] - e.dot(&(s.f(first + 1) * inv_mu - from.a_w));
                if let (true, Some(t)) = (row_to_port, to) {
                    let e = s.e(n);
                    d.diag[m - 1] = -(inv_mu + e.dot(&(t.inv_mass_w * e)));
                    d.rhs[m - 1] = s.q[n] - e.dot(&(t.a_w - s.f(n) * inv_mu));
                }
            } else {
                // the end springs pull elements lo (by -f_from) and n (by f_to)
                let (f_from, f_to) = springs;
                d.rhs[0] -= inv_mu * s.e(lo).dot(&f_from);
                d.rhs[m - 1] -= inv_mu * s.e(hi).dot(&f_to);
            }
        }
        let d = &mut self.data;
        if d.frozen {
            return Ok(());
        }
        exact::twisted(
            &d.diag[..m],
            &d.sup[..m],
            &d.rhs[..m],
            &mut d.scratch[..m],
            &mut d.tension[lo..=hi],
        );
        d.slack_links = 0;
        if lo == first {
            d.force_from += d.soa.e(first) * d.tension[first];
        }
        if row_to_port {
            d.force_to -= d.soa.e(n) * d.tension[n];
        }
        // a vanishing pivot (coincident nodes) shows as a non-finite tension
        let (sum, _) = sum_and_min(&d.tension[lo..=hi]);
        if !sum.is_finite() {
            let r = d.tension[lo..=hi]
                .iter()
                .position(|v| !v.is_finite())
                .unwrap_or(0);
            return Err(RhsError {
                message: format!(
                    "tether {}: the exact regulator's system is singular at link {}",
                    self.params.name,
                    r + lo
                ),
            });
        }
        Ok(())
    }

    /// The rows `lo..=hi` of the exact regulator's system for elements with normal and axial
    /// added mass (docs/model.md, "Added mass"): row k is
    /// e_k W_k e_{k-1} T_{k-1} - (e_k W_k e_k + e_k W_{k+1} e_k) T_k + e_k W_{k+1} e_{k+1} T_{k+1}
    /// = q_k - e_k . (b_{k+1} - b_k), with W_i the tensor of node i (a port's own 3x3 inverse
    /// mass) and b_i = W_i F_i (a port's own acceleration). Still symmetric and tridiagonal: the
    /// coupling of rows k and k + 1 is e_k W_{k+1} e_{k+1}. One scalar pass, O(N). `w(i)` is
    /// element i's tensor (the same for all, or each its own at the free surface).
    #[allow(clippy::too_many_arguments)]
    fn tensor_rows<W: Fn(usize) -> Aniso + Copy>(
        &mut self,
        w: W,
        lo: usize,
        hi: usize,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        springs: (V3, V3),
    ) {
        for k in lo..=hi {
            let r = k - lo;
            let e = self.data.soa.e(k);
            let ends = (lo, from, to, first, springs);
            let (wk, bk) = self.tensor_node(w, k, &e, ends);
            let (wk1, bk1) = self.tensor_node(w, k + 1, &e, ends);
            let off = if k < hi {
                w(k + 1).quad(&self.tangent(k + 1), &e, &self.data.soa.e(k + 1))
            } else {
                0.0
            };
            let rhs = self.data.soa.q[k] - e.dot(&(bk1 - bk));
            let d = &mut self.data;
            d.diag[r] = -(wk + wk1);
            d.sup[r] = off;
            d.rhs[r] = rhs;
        }
    }

    /// Node i's inverse mass along `e` (e . W_i e) and its acceleration without the regulated
    /// tensions b_i, in the rows from `lo`: a port's own, or an element's from its tensor.
    #[allow(clippy::type_complexity)]
    fn tensor_node<W: Fn(usize) -> Aniso>(
        &self,
        w: W,
        i: usize,
        e: &V3,
        (lo, from, to, first, springs): (
            usize,
            &PortKinematics,
            Option<&PortKinematics>,
            usize,
            (V3, V3),
        ),
    ) -> (f64, V3) {
        match to {
            Some(t) if i == self.n + 1 => (e.dot(&(t.inv_mass_w * e)), t.a_w),
            _ if i == first && lo == first => (e.dot(&(from.inv_mass_w * e)), from.a_w),
            _ => {
                let t = self.tangent(i);
                (
                    w(i).along(&t, e),
                    w(i).apply(&t, &self.known_force(i, first, springs)),
                )
            }
        }
    }

    /// Element i's (isotropic) inverse mass: the tether's, or at the free surface its own (a
    /// rope has one added-mass coefficient, so its elements stay isotropic there).
    #[inline(always)]
    fn node_inv_mass(&self, i: usize) -> f64 {
        if self.data.surface {
            self.data.wn[i]
        } else {
            self.inv_mu
        }
    }

    /// The tangent of element i: its own link, a free end's the link before.
    #[inline(always)]
    pub(super) fn tangent(&self, i: usize) -> V3 {
        self.data.soa.e(if i < self.links { i } else { i - 1 })
    }

    /// The exact regulator for a rope (links cannot push): the rows are built for the
    /// regulated links, slack links carrying T = 0, and solved; links asked to push are dropped
    /// and the system solved again (an active set; each pass O(N), links only leave the set).
    pub(super) fn rope(
        &mut self,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        constraint: bool,
        springs: (V3, V3),
    ) -> Result<(), RhsError> {
        let n = self.n;
        let (lo, hi) = match (constraint, to) {
            (false, _) => (first + 1, n.saturating_sub(1)),
            (true, Some(_)) => (first, n),
            (true, None) => (first, n - 1),
        };
        let inv_mu = self.inv_mu;
        self.data.slack_links = 0;
        if lo > hi {
            return Ok(());
        }
        let m = hi - lo + 1;
        let mut slack_count = 0;
        for k in lo..=hi {
            let r = k - lo;
            let (rhs, wk, wk1) = if k == lo || k == hi {
                self.exact_row(k, from, to, first, springs)
            } else if self.data.surface {
                let (wk, wk1) = (self.data.wn[k], self.data.wn[k + 1]);
                let s = &self.data.soa;
                (
                    s.q[k] - s.e(k).dot(&(s.f(k + 1) * wk1 - s.f(k) * wk)),
                    wk,
                    wk1,
                )
            } else {
                // between two elements, neither at a spring
                let (_, rhs) = interior_row(&self.data.soa, k, inv_mu);
                (rhs, inv_mu, inv_mu)
            };
            // the couplings: node k's inverse mass to the row before, node k + 1's to the next
            let (w_prev, w_next) = if self.data.surface {
                (self.node_inv_mass(k), self.node_inv_mass(k + 1))
            } else {
                (inv_mu, inv_mu)
            };
            let d = &mut self.data;
            let e = d.soa.e(k);
            let lg = if k == first {
                d.lg_partial
            } else {
                self.l_link
            };
            let taut = d.len[k] >= lg * (1.0 - SLACK_BAND);
            d.active[k] = taut;
            if taut {
                d.diag[r] = -(wk + wk1);
                d.sub[r] = if k > lo {
                    w_prev * e.dot(&d.soa.e(k - 1))
                } else {
                    0.0
                };
                d.sup[r] = if k < hi {
                    w_next * e.dot(&d.soa.e(k + 1))
                } else {
                    0.0
                };
                d.rhs[r] = rhs;
            } else {
                slack_count += 1;
                d.diag[r] = 1.0;
                d.sub[r] = 0.0;
                d.sup[r] = 0.0;
                d.rhs[r] = 0.0;
            }
        }
        let d = &mut self.data;
        for _pass in 0..=m {
            exact::thomas(
                &d.sub[..m],
                &d.diag[..m],
                &d.sup[..m],
                &d.rhs[..m],
                &mut d.scratch[..m],
                &mut d.x[..m],
            )
            .map_err(|r| RhsError {
                message: format!(
                    "tether {}: the exact regulator's system is singular at link {}",
                    self.params.name,
                    r + lo
                ),
            })?;
            let mut dropped = false;
            for r in 0..m {
                if d.x[r] < 0.0 && d.active[r + lo] {
                    d.active[r + lo] = false;
                    d.diag[r] = 1.0;
                    d.sub[r] = 0.0;
                    d.sup[r] = 0.0;
                    d.rhs[r] = 0.0;
                    if r + 1 < m {
                        d.sub[r + 1] = 0.0;
                    }
                    if r > 0 {
                        d.sup[r - 1] = 0.0;
                    }
                    slack_count += 1;
                    dropped = true;
                }
            }
            if !dropped {
                break;
            }
        }
        d.slack_links = slack_count;
        for k in lo..=hi {
            d.tension[k] = if d.active[k] {
                d.x[k - lo].max(0.0)
            } else {
                0.0
            };
        }
        if lo == first {
            d.force_from += d.soa.e(first) * d.tension[first];
        }
        if hi == n && to.is_some() {
            d.force_to -= d.soa.e(n) * d.tension[n];
        }
        Ok(())
    }
}

/// The interior rows of the exact regulator's system: link k's unit vector `e` and the next
/// one's `g`, the external forces `f` on node k and `h` on node k + 1, and q_k.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rows_kernel(
    inv_mu: f64,
    [ex, ey, ez]: [&[f64]; 3],
    [gx, gy, gz]: [&[f64]; 3],
    [fx, fy, fz]: [&[f64]; 3],
    [hx, hy, hz]: [&[f64]; 3],
    q: &[f64],
    diag: &mut [f64],
    off: &mut [f64],
    rhs: &mut [f64],
) {
    let m = q.len();
    let (ex, ey, ez, gx, gy, gz) = (&ex[..m], &ey[..m], &ez[..m], &gx[..m], &gy[..m], &gz[..m]);
    let (fx, fy, fz, hx, hy, hz) = (&fx[..m], &fy[..m], &fz[..m], &hx[..m], &hy[..m], &hz[..m]);
    let (diag, off, rhs) = (&mut diag[..m], &mut off[..m], &mut rhs[..m]);
    let interior = -(inv_mu + inv_mu);
    for r in 0..m {
        let e = V3::new(ex[r], ey[r], ez[r]);
        let db = V3::new(hx[r], hy[r], hz[r]) * inv_mu - V3::new(fx[r], fy[r], fz[r]) * inv_mu;
        diag[r] = interior;
        off[r] = inv_mu * e.dot(&V3::new(gx[r], gy[r], gz[r]));
        rhs[r] = q[r] - e.dot(&db);
    }
}

/// Row k of the exact regulator's system between two elements: the diagonal -(w_k + w_{k+1})
/// and the right-hand side q_k - e_k . (b_{k+1} - b_k), b = f / mu, w = 1 / mu.
#[inline(always)]
fn interior_row(s: &Soa, k: usize, inv_mu: f64) -> (f64, f64) {
    let db = s.f(k + 1) * inv_mu - s.f(k) * inv_mu;
    (-(inv_mu + inv_mu), s.q[k] - s.e(k).dot(&db))
}
