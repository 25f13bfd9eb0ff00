//! Hairer's initial-step heuristic, shared by the adaptive schemes.

use crate::api::{OdeSystem, Stats, Tolerances};
use crate::norm::{scaled_sq_sum, sum_lanes};
use undertow_core::RhsError;

impl Tolerances {
    /// Hairer's initial step (`hinit` in `dopri5.f`) for a scheme whose local error is
    /// `O(h^(order))`-controlled: an explicit Euler probe of size `0.01 ||y|| / ||f||`
    /// estimates the second derivative, and the step makes the local error about 0.01 in the
    /// weighted norm. Costs one RHS evaluation (into `f1`, with `ytmp` as scratch).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn initial_step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        f0: &[f64],
        order: i32,
        ytmp: &mut [f64],
        f1: &mut [f64],
        stats: &mut Stats,
    ) -> Result<f64, RhsError> {
        let (atol, rtol) = (self.atol, self.rtol);
        let n = y0.len();
        let dnf = scaled_sq_sum(f0, y0, atol, rtol);
        let dny = scaled_sq_sum(y0, y0, atol, rtol);
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.h_max);
        for i in 0..n {
            ytmp[i] = y0[i] + h * f0[i];
        }
        stats.rhs_evals += 1;
        sys.rhs(t0 + h, ytmp, f1)?;
        let (f0, f1, y0) = (&f0[..n], &f1[..n], &y0[..n]);
        let der2 = sum_lanes(n, |i| {
            let q = (f1[i] - f0[i]) / (atol + rtol * y0[i].abs());
            q * q
        })
        .sqrt()
            / h;
        // f64::max ignores a NaN probe: then the first-derivative estimate decides.
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / order as f64)
        };
        let h = (100.0 * h).min(h1).min(self.h_max);
        Ok(if h.is_finite() && h > 0.0 { h } else { 1e-6 })
    }
}
