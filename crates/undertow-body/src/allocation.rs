//! Thrust allocation: from a desired generalized force τ_d (6-DOF, body FRD) to thrusts within
//! their limits, and from thrusts to commands.
//!
//! Method: weighted pseudo-inverse with redistribution (the "redistributed pseudo-inverse" of
//! Fossen 2021, ch. 11.2.3, after Durham's cascaded generalized inverse):
//!
//! 1. `f = W⁻¹ Bᵀ (B W⁻¹ Bᵀ)⁺ τ`, the least `Σ w_i f_i²` solution of `B f = τ` (B: 6 × r, the
//!    unit wrenches of the thrusters as columns; `⁺`: Moore–Penrose, so that DOFs no thruster
//!    reaches, e.g. heave on a ship, are simply left unmet);
//! 2. thrusts outside `[F_min, F_max]` are clamped and frozen, their contribution removed from
//!    τ, and step 1 repeats with the remaining thrusters, until none violates its limits.
//!
//! The result reports the wrench achieved and the part of the demand not met; a demand is
//! `feasible` when the unmet part is below a relative tolerance. Each solve is a 6×6 symmetric
//! eigen-decomposition on the stack: after [`Allocator::new`] nothing allocates.

use crate::frames::{Matrix6, Vector6};
use crate::thruster::Thruster;
use crate::BodyError;
use nalgebra::SymmetricEigen;

/// Relative tolerance of "demand met": `|τ_unmet| <= TOL (|τ_d| + 1 N)` per component.
pub const FEASIBILITY_TOLERANCE: f64 = 1e-9;

/// The outcome of one allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    /// The generalized force the allocated thrusts give [N, N m], body FRD.
    pub achieved: Vector6,
    /// Demand minus achieved [N, N m], body FRD.
    pub unmet: Vector6,
    /// Whether any thruster was clamped at a limit.
    pub saturated: bool,
    /// Whether the demand is met (unmet part within [`FEASIBILITY_TOLERANCE`]).
    pub feasible: bool,
}

/// A thrust allocator for a fixed set of thrusters. Holds its work buffers.
#[derive(Debug, Clone)]
pub struct Allocator {
    columns: Vec<Vector6>,
    w_inv: Vec<f64>,
    f_min: Vec<f64>,
    f_max: Vec<f64>,
    fixed: Vec<bool>,
}

impl Allocator {
    /// An allocator for `thrusters` with weights `weights` (> 0, one per thruster; a larger
    /// weight makes a thruster less used). `None`: all weights 1.
    pub fn new(thrusters: &[Thruster], weights: Option<&[f64]>) -> Result<Self, BodyError> {
        if thrusters.is_empty() {
            return Err(BodyError::invalid("allocation needs at least one thruster"));
        }
        let w_inv = match weights {
            None => vec![1.0; thrusters.len()],
            Some(w) => {
                if w.len() != thrusters.len() || w.iter().any(|&x| !(x > 0.0 && x.is_finite())) {
                    return Err(BodyError::invalid(
                        "allocation weights: one positive weight per thruster",
                    ));
                }
                w.iter().map(|x| 1.0 / x).collect()
            }
        };
        Ok(Self {
            columns: thrusters.iter().map(|t| t.unit_wrench_frd()).collect(),
            w_inv,
            f_min: thrusters.iter().map(|t| t.min_thrust()).collect(),
            f_max: thrusters.iter().map(|t| t.max_thrust()).collect(),
            fixed: vec![false; thrusters.len()],
        })
    }

    /// Number of thrusters.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether there is no thruster (never: [`Allocator::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// Allocates the demand `tau_d` [N, N m], body FRD, into `thrust` \[N\] (length
    /// [`Allocator::len`]). Does not allocate memory.
    pub fn allocate(&mut self, tau_d: &Vector6, thrust: &mut [f64]) -> Allocation {
        let r = self.columns.len();
        debug_assert_eq!(thrust.len(), r);
        self.fixed.iter_mut().for_each(|f| *f = false);
        let mut tau_rem = *tau_d;
        let mut saturated = false;
        // Each pass freezes at least one thruster or ends: at most r + 1 passes.
        for _ in 0..=r {
            let mut a = Matrix6::zeros();
            for i in (0..r).filter(|&i| !self.fixed[i]) {
                let c = &self.columns[i];
                a += self.w_inv[i] * c * c.transpose();
            }
            let x = pseudo_solve(&a, &tau_rem);
            let mut violated = false;
            for i in (0..r).filter(|&i| !self.fixed[i]) {
                thrust[i] = self.w_inv[i] * self.columns[i].dot(&x);
            }
            for (i, f) in thrust.iter_mut().enumerate() {
                if self.fixed[i] {
                    continue;
                }
                if *f > self.f_max[i] || *f < self.f_min[i] {
                    *f = f.clamp(self.f_min[i], self.f_max[i]);
                    self.fixed[i] = true;
                    tau_rem -= self.columns[i] * *f;
                    violated = true;
                    saturated = true;
                }
            }
            if !violated || self.fixed.iter().all(|&f| f) {
                break;
            }
        }
        let achieved = self
            .columns
            .iter()
            .zip(thrust.iter())
            .fold(Vector6::zeros(), |acc, (c, f)| acc + c * *f);
        let unmet = tau_d - achieved;
        let feasible =
            (0..6).all(|k| unmet[k].abs() <= FEASIBILITY_TOLERANCE * (tau_d[k].abs() + 1.0) + 1e-9);
        Allocation {
            achieved,
            unmet,
            saturated,
            feasible,
        }
    }
}

/// `a⁺ b` for a symmetric positive semi-definite 6×6 `a`, eigenvalues below `1e-10 λ_max`
/// treated as zero.
fn pseudo_solve(a: &Matrix6, b: &Vector6) -> Vector6 {
    let eig = SymmetricEigen::new(*a);
    let lmax = eig.eigenvalues.amax();
    if lmax <= 0.0 {
        return Vector6::zeros();
    }
    let mut x = Vector6::zeros();
    for k in 0..6 {
        let l = eig.eigenvalues[k];
        if l > 1e-10 * lmax {
            let v = eig.eigenvectors.column(k);
            x += v * (v.dot(b) / l);
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn thr(name: &str, p: [f64; 3], d: [f64; 3], fmax: f64) -> Thruster {
        Thruster {
            name: name.into(),
            position_frd: Vector3::from(p),
            direction_frd: Vector3::from(d).normalize(),
            k_forward: fmax,
            k_reverse: fmax,
            command_min: -1.0,
            command_max: 1.0,
            time_constant: 0.1,
        }
    }

    #[test]
    fn pseudo_inverse_leaves_unreachable_dofs_unmet() {
        let t = [
            thr("a", [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], 100.0),
            thr("b", [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], 100.0),
        ];
        let mut al = Allocator::new(&t, None).unwrap();
        let mut f = [0.0; 2];
        let res = al.allocate(&Vector6::new(50.0, 0.0, 10.0, 0.0, 0.0, 20.0), &mut f);
        // X = fa + fb = 50, N = fa - fb = 20 (r × d: (0,-1,0)×(1,0,0) = (0,0,1)).
        assert!((f[0] - 35.0).abs() < 1e-9 && (f[1] - 15.0).abs() < 1e-9);
        assert!((res.unmet[2] - 10.0).abs() < 1e-9 && !res.feasible && !res.saturated);
    }

    #[test]
    fn redistribution_moves_load_to_free_thrusters() {
        // Three parallel thrusters, the middle one weak: surge demand 150 N.
        let t = [
            thr("a", [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], 100.0),
            thr("b", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 10.0),
            thr("c", [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], 100.0),
        ];
        let mut al = Allocator::new(&t, None).unwrap();
        let mut f = [0.0; 3];
        let res = al.allocate(&Vector6::new(150.0, 0.0, 0.0, 0.0, 0.0, 0.0), &mut f);
        assert!(res.saturated && res.feasible, "{res:?}");
        assert!((f[1] - 10.0).abs() < 1e-9);
        assert!((f[0] - 70.0).abs() < 1e-9 && (f[2] - 70.0).abs() < 1e-9);
    }
}
