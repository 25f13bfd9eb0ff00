//! Classic fourth-order Runge–Kutta (Kutta 1901) with a fixed step: four RHS evaluations per
//! step, weights 1/6, 1/3, 1/3, 1/6.

use crate::api::{OdeSystem, Stats};
use crate::fixed_step::{FixedStep, StepTimes};
use undertow_core::RhsError;

/// Stage buffers of RK4.
#[derive(Clone)]
pub(crate) struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    ytmp: Vec<f64>,
}

impl Rk4 {
    pub fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            ytmp: z(),
        }
    }
}

impl FixedStep for Rk4 {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tm: StepTimes,
        y: &[f64],
        y_new: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        let n = y.len();
        let Self {
            k1,
            k2,
            k3,
            k4,
            ytmp,
        } = self;
        let (h, half) = (tm.h, 0.5 * tm.h);
        let t_mid = tm.t + half;
        let yt = &mut ytmp[..n];
        stats.rhs_evals += 1;
        sys.rhs(tm.t_first, y, k1)?;
        let k1 = &k1[..n];
        for i in 0..n {
            yt[i] = y[i] + half * k1[i];
        }
        stats.rhs_evals += 1;
        sys.rhs(t_mid, yt, k2)?;
        let k2 = &k2[..n];
        for i in 0..n {
            yt[i] = y[i] + half * k2[i];
        }
        stats.rhs_evals += 1;
        sys.rhs(t_mid, yt, k3)?;
        let k3 = &k3[..n];
        for i in 0..n {
            yt[i] = y[i] + h * k3[i];
        }
        stats.rhs_evals += 1;
        sys.rhs(tm.t_last, yt, k4)?;
        let (k4, y_new) = (&k4[..n], &mut y_new[..n]);
        let h6 = h / 6.0;
        for i in 0..n {
            y_new[i] = y[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        Ok(())
    }
}
