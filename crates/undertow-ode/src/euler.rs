//! Semi-implicit (symplectic) Euler with a fixed step, for second-order systems split into
//! dynamic entries (velocities) and kinematic entries (positions, orientations):
//!
//! 1. `f = f(t, y)`; the dynamic entries advance: `y_d += h f_d`;
//! 2. `f = f(t, y*)` at the state `y*` with the new dynamic entries; the kinematic entries
//!    advance: `y_k += h f_k`.
//!
//! Two RHS evaluations per step, first order, symplectic for separable Hamiltonian systems (a
//! modified energy is conserved, so oscillations neither grow nor decay over long runs). This is
//! how the Python Vehicle Simulator steps `nu` then `eta`.

use crate::api::{OdeSystem, Stats};
use crate::fixed_step::{FixedStep, StepTimes};
use undertow_core::RhsError;

/// The kinematic mask and the derivative buffer.
#[derive(Clone)]
pub(crate) struct SymplecticEuler {
    /// All ones for kinematic entries, zero for dynamic ones (from the system's mask at
    /// set-up): the updates select bitwise, which vectorizes where a branch on a `bool` per
    /// entry does not, and never lets a non-finite derivative of the other kind leak in (as a
    /// multiply by 0 or 1 would).
    kinematic: Vec<u64>,
    f: Vec<f64>,
}

/// `a` where `mask` is all ones, `b` where it is zero.
#[inline(always)]
fn select(mask: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

impl SymplecticEuler {
    /// `None` if the mask does not have one entry per state variable.
    pub fn new(mask: &[bool], n: usize) -> Option<Self> {
        (mask.len() == n).then(|| Self {
            kinematic: mask.iter().map(|&k| if k { u64::MAX } else { 0 }).collect(),
            f: vec![0.0; n],
        })
    }
}

impl FixedStep for SymplecticEuler {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tm: StepTimes,
        y: &[f64],
        y_new: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        let n = y.len();
        let h = tm.h;
        let (mask, y_new) = (&self.kinematic[..n], &mut y_new[..n]);
        stats.rhs_evals += 1;
        sys.rhs(tm.t_first, y, &mut self.f)?;
        let f = &self.f[..n];
        for i in 0..n {
            y_new[i] = select(mask[i], y[i], y[i] + h * f[i]);
        }
        stats.rhs_evals += 1;
        sys.rhs(tm.t_first, y_new, &mut self.f)?;
        let f = &self.f[..n];
        for i in 0..n {
            y_new[i] = select(mask[i], y_new[i] + h * f[i], y_new[i]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::select;

    #[test]
    fn bitwise_select_keeps_the_chosen_value_even_next_to_nan() {
        assert_eq!(select(u64::MAX, 1.5, f64::NAN), 1.5);
        assert_eq!(select(0, f64::NAN, -2.5), -2.5);
        assert!(select(u64::MAX, f64::NAN, 1.0).is_nan());
    }
}
