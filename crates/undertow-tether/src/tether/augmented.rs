//! The exact regulator's augmented Jacobian for the implicit scheme (issue 15; the method in
//! docs/model.md, "The implicit scheme's Jacobian").
//!
//! The tensions T of the regulated links solve S(y) T = r(y) inside every evaluation, so
//! df/dy is dense. With T an unknown of its own the pieces are banded: A = ∂f/∂y and
//! C = ∂R/∂y at fixed T (R = S T − r, the regulator's rows), B = ∂f/∂T (an element's
//! acceleration moves by W e_k per unit tension of its link k) and D = ∂R/∂T = S, the
//! tridiagonal matrix itself; df/dy = A − B D⁻¹ C exactly. Unknowns interleaved as
//! [T_0, x_1, v_1, T_1, x_2, v_2, ..., T_last]: link k at 7k, element i at 7(i − 1) + 1, and the
//! band is (13, 10) (the row of link k reaches the positions of nodes k − 1 to k + 2).
//!
//! A and C are written in closed form (`analytic.rs`, one evaluation with the tensions frozen)
//! where the tether has only the terms written there, else taken by forward differences of
//! evaluations with the tensions frozen at the last evaluation's (`Data::frozen`), columns 24
//! apart perturbed together: 24 evaluations per Jacobian whatever N. B and D are exact. Links that are not regulated (end springs, coiled
//! links) get the row T_k = 0 (their forces are functions of y, seen by the differences).

use undertow_core::{AugmentedLayout, BandMatrix};
use undertow_core::{Env, PortId, PortTension, Ports, RhsError};

use super::{Tether, STRIDE};
use crate::params::{Ends, InternalModel, Regulator, Slack};

/// Augmented rows per element (its state and the tension of the link after it).
const SLOT: usize = STRIDE + 1;
/// The band of the augmented matrix.
const BAND: (usize, usize) = (2 * SLOT - 1, SLOT + 3);
/// Column groups of the differences: columns this far apart share no row.
const GROUPS: usize = BAND.0 + BAND.1 + 1;

/// Augmented index of state entry `j` of the tether's block.
#[inline(always)]
fn state_slot(j: usize) -> usize {
    SLOT * (j / STRIDE) + 1 + j % STRIDE
}

impl Tether {
    /// Whether the augmented Jacobian applies: the exact regulator for rods.
    fn has_augmented(&self) -> bool {
        matches!(
            self.params.model,
            InternalModel::Aceam {
                regulator: Regulator::Exact,
                slack: Slack::Rod,
                ..
            }
        )
    }

    /// The layout of [`Tether::augmented_jacobian`] (module documentation).
    pub(super) fn augmented_layout(&self) -> Option<AugmentedLayout> {
        self.has_augmented().then(|| AugmentedLayout {
            size: STRIDE * self.n + self.links,
            band: BAND,
            states: (0..STRIDE * self.n).map(state_slot).collect(),
        })
    }

    /// The force at `port` as its end link's tension times a direction, with constraint ends
    /// ([`undertow_core::Component::port_tension`]): link `first` at the `from` port (force
    /// `e_first T_first`), link `n` at the `to` port (`-e_n T_n`), the direction a function of
    /// the port's and the end element's positions.
    pub(super) fn port_tension(&self, port: PortId) -> Option<PortTension> {
        let constraint = matches!(
            self.params.model,
            InternalModel::Aceam {
                ends: Ends::Constraint,
                ..
            }
        );
        let (n, first) = (self.n, self.data.first);
        if !self.has_augmented() || !constraint || first >= n {
            return None;
        }
        let d = &self.data;
        if port == self.from {
            Some(PortTension {
                unknown: SLOT * first,
                tension: d.tension[first],
                direction: d.soa.e(first),
                entries: STRIDE * first..STRIDE * (first + 1),
            })
        } else if Some(port) == self.to {
            Some(PortTension {
                unknown: SLOT * n,
                tension: d.tension[n],
                direction: -d.soa.e(n),
                entries: STRIDE * (n - 1)..STRIDE * n,
            })
        } else {
            None
        }
    }

    /// The regulated links `lo..=hi` of the last evaluation (empty when lo > hi).
    fn regulated(&self) -> (usize, usize) {
        let constraint = matches!(
            self.params.model,
            InternalModel::Aceam {
                ends: Ends::Constraint,
                ..
            }
        );
        let (n, first) = (self.n, self.data.first);
        let lo = if constraint { first } else { first + 1 };
        let hi = if constraint && self.to.is_some() {
            n
        } else {
            n - 1
        };
        (lo, hi)
    }

    /// The regulator's residuals R = S T − r of links lo..=hi at the last evaluation's rows
    /// and the tensions in `data.tension`, into `out[lo..=hi]`.
    fn residuals(&self, (lo, hi): (usize, usize), out: &mut [f64]) {
        let d = &self.data;
        for (r, k) in (lo..=hi).enumerate() {
            let mut v = d.diag[r] * d.tension[k] - d.rhs[r];
            if k > lo {
                v += d.sup[r - 1] * d.tension[k - 1];
            }
            if k < hi {
                v += d.sup[r] * d.tension[k + 1];
            }
            out[k] = v;
        }
    }

    /// Writes the augmented Jacobian at `y`, right after an evaluation there; returns the
    /// evaluations spent, or `None` where it does not apply.
    pub(super) fn augmented_jacobian(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &mut Ports,
        jac: &mut BandMatrix,
    ) -> Result<Option<u64>, RhsError> {
        use undertow_core::Component;
        if !self.has_augmented() {
            return Ok(None);
        }
        let (n, links) = (self.n, self.links);
        let (lo, hi) = self.regulated();
        let first = self.data.first;
        // closed form where the tether has only the terms `analytic.rs` covers and no element
        // is at the free surface in the evaluation just made (its inverse masses are its own)
        let analytic = self.analytic && self.analytic_allowed && !self.data.surface;
        let mut w = std::mem::take(&mut self.work);
        w.t0.copy_from_slice(&self.data.tension);
        self.residuals((lo, hi), &mut w.r0);
        // The closed form writes the same entries at every call with the same links
        // regulated and elements coiled: then `jac` (this call's last write, see
        // `OdeSystem::augmented_jacobian`) needs no zeroing, the writes replace every entry.
        let pattern = (lo, hi, first);
        let rewrite = analytic && w.pattern == Some(pattern);
        w.pattern = None;
        if !rewrite {
            jac.data_mut().fill(0.0);
        }
        self.write_b_d((lo, hi), jac);
        // A and C by differences at frozen tensions
        let (f0, f1, yp) = (&mut w.f0, &mut w.f1, &mut w.y);
        self.data.frozen = true;
        let mut result = self.derivative(t, env, y, ports, f0);
        if analytic && result.is_ok() && !self.data.surface {
            let from = *ports.kin(self.from);
            let to = self.to.map(|p| *ports.kin(p));
            self.analytic_a_c(env, y, f0, &from, to.as_ref(), (lo, hi), jac);
            self.data.frozen = false;
            self.data.tension.copy_from_slice(&w.t0);
            self.data.jacobians_analytic += 1;
            w.pattern = Some(pattern);
            self.work = w;
            return Ok(Some(1));
        }
        self.data.jacobians_differenced += 1;
        if rewrite {
            // the closed form did not apply after all: the differences write other entries
            jac.data_mut().fill(0.0);
            self.write_b_d((lo, hi), jac);
        }
        let size = STRIDE * n + links;
        yp.copy_from_slice(y);
        let mut evals = 1;
        for g in 0..GROUPS {
            if result.is_err() {
                break;
            }
            let cols = &w.cols[w.group_start[g]..w.group_start[g + 1]];
            for &j in cols {
                yp[j] = y[j] + perturbation(y[j]);
            }
            if cols.is_empty() {
                continue;
            }
            evals += 1;
            self.data.tension.copy_from_slice(&w.t0);
            result = self.derivative(t, env, yp, ports, f1);
            if result.is_err() {
                break;
            }
            self.residuals((lo, hi), &mut w.r1);
            for &j in cols {
                let c = state_slot(j);
                let inv = 1.0 / (yp[j] - y[j]);
                let (r0, r1) = (c.saturating_sub(BAND.1), (c + BAND.0).min(size - 1));
                // column c's rows r0..=r1 lie one after the other in band storage
                let base = jac.index(r0, c);
                let col = &mut jac.data_mut()[base..=base + (r1 - r0)];
                // the rows slot by slot: a link's tension row, then an element's six
                let (mut k, mut q) = (r0 / SLOT, r0 % SLOT);
                for v in col.iter_mut() {
                    if q == 0 {
                        if k >= lo && k <= hi {
                            *v = (w.r1[k] - w.r0[k]) * inv;
                        }
                    } else {
                        let s = STRIDE * k + q - 1;
                        *v = (f1[s] - f0[s]) * inv;
                    }
                    q += 1;
                    if q == SLOT {
                        (k, q) = (k + 1, 0);
                    }
                }
                yp[j] = y[j];
            }
        }
        self.data.frozen = false;
        self.data.tension.copy_from_slice(&w.t0);
        self.work = w;
        if result.is_ok() {
            self.coiled_jacobian(t, ports.kin(self.from), y, state_slot, jac);
        }
        result.map(|()| Some(evals))
    }

    /// Writes B and D (exact) for the regulated links `lo..=hi`, the row T_k = 0 for the
    /// others.
    fn write_b_d(&self, (lo, hi): (usize, usize), jac: &mut BandMatrix) {
        let (n, first) = (self.n, self.data.first);
        for k in 0..self.links {
            let c = SLOT * k;
            if k < lo || k > hi {
                jac.set(c, c, 1.0);
                continue;
            }
            let e = self.data.soa.e(k);
            for (node, sign) in [(k, 1.0), (k + 1, -1.0)] {
                if node > first && node <= n {
                    let a = self.element_inv_mass(node, &e) * sign;
                    let row = SLOT * (node - 1) + 4;
                    for q in 0..3 {
                        jac.set(row + q, c, a[q]);
                    }
                }
            }
            let r = k - lo;
            jac.set(c, c, self.data.diag[r]);
            if k > lo {
                jac.set(SLOT * (k - 1), c, self.data.sup[r - 1]);
            }
            if k < hi {
                jac.set(SLOT * (k + 1), c, self.data.sup[r]);
            }
        }
    }
}

impl Tether {
    /// W_i e for element i: its own wet inverse mass where the free surface is modelled (an
    /// element crossing it carries less added mass than a submerged one), as the evaluation
    /// used.
    fn element_inv_mass(&self, i: usize, e: &super::V3) -> super::V3 {
        use super::mass::{Aniso, InvMass};
        let d = &self.data;
        if d.surface {
            let w = Aniso {
                wn: d.wn[i],
                wa: d.wa[i],
            };
            return w.apply(&self.tangent(i), e);
        }
        match self.aniso {
            Some(w) => w.apply(&self.tangent(i), e),
            None => e * self.inv_mu,
        }
    }
}

/// The perturbation of entry `y`, as the integrator's (Hairer's `sqrt(uround max(1e-5, |y|))`),
/// rounded so that `y + δ` is exact.
#[inline]
fn perturbation(y: f64) -> f64 {
    let d = (f64::EPSILON * y.abs().max(1e-5)).sqrt();
    (y + d) - y
}

/// Work space of the augmented Jacobian, allocated at build.
#[derive(Default, Clone)]
pub(super) struct AugmentedWork {
    t0: Vec<f64>,
    r0: Vec<f64>,
    r1: Vec<f64>,
    f0: Vec<f64>,
    f1: Vec<f64>,
    y: Vec<f64>,
    /// The state columns of each difference group: group g's are
    /// `cols[group_start[g]..group_start[g + 1]]`.
    cols: Vec<usize>,
    group_start: Vec<usize>,
    /// `(lo, hi, first)` of the last call if it wrote the closed form (and returned), else
    /// `None`: the entries that call wrote, and only those, may be non-zero in its matrix.
    pattern: Option<(usize, usize, usize)>,
}

impl AugmentedWork {
    pub fn new(n: usize, links: usize) -> Self {
        Self {
            t0: vec![0.0; links],
            r0: vec![0.0; links],
            r1: vec![0.0; links],
            f0: vec![0.0; STRIDE * n],
            f1: vec![0.0; STRIDE * n],
            y: vec![0.0; STRIDE * n],
            cols: (0..GROUPS)
                .flat_map(|g| (0..STRIDE * n).filter(move |&j| state_slot(j) % GROUPS == g))
                .collect(),
            group_start: (0..=GROUPS)
                .map(|g| {
                    (0..STRIDE * n)
                        .filter(|&j| state_slot(j) % GROUPS < g)
                        .count()
                })
                .collect(),
            pattern: None,
        }
    }
}
