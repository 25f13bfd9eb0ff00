//! Dormand–Prince 5(4) (Hairer & Wanner's DOPRI5): seven stages, first same as last (FSAL), an
//! embedded fourth-order error estimate, PI step control, Shampine's fourth-order dense output.
//!
//! The coefficients, the controller and the initial-step heuristic follow `dopri5.f` (Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.4–II.6) so that step sequences are
//! comparable with the reference code.

use crate::api::{FailureReason, OdeSystem, Stats, Tolerances};
use crate::driver::{underflow_reason, AdaptiveScheme, Attempt, Trial};
use crate::fixed_step::{FixedStep, StepTimes};
use crate::norm::{first_non_finite, max_nan, sum_lanes};
use undertow_core::RhsError;

const C2: f64 = 0.2;
const C3: f64 = 0.3;
const C4: f64 = 0.8;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Row 7 is the fifth-order solution (b = a7·); a72 = 0.
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error weights b - b̂ (e2 = 0).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine 1986, `contd5`; d2 = 0).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// PI (Lund) stabilisation exponent on the previous error.
pub const BETA: f64 = 0.04;
/// Exponent on the current error: 1/5 minus the share given to the previous error.
pub const EXPO1: f64 = 0.2 - 0.75 * BETA;
/// Safety factor on the proposed step.
pub const SAFETY: f64 = 0.9;
/// Smallest ratio new step / old step.
pub const FAC_MIN: f64 = 0.2;
/// Largest ratio new step / old step.
pub const FAC_MAX: f64 = 10.0;

/// The stage vectors of one step and the trial state.
#[derive(Clone)]
pub(crate) struct Stages {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    ytmp: Vec<f64>,
    y1: Vec<f64>,
}

impl Stages {
    pub fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
            ytmp: z(),
            y1: z(),
        }
    }

    /// Evaluates k1 = f(t, y0).
    fn first<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        stats.rhs_evals += 1;
        sys.rhs(t, y0, &mut self.k1)
    }

    /// Stages 2..7 and the fifth-order trial state `y1`, given `k1 = f(t, y0)`. Stages 6 and 7
    /// (c = 1) are evaluated at `t_last` (one ulp before a breakpoint the step ends on, so that
    /// f sees its value on the step's side of the jump).
    fn compute<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        t_last: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        let n = y0.len();
        let Self {
            k1,
            k2,
            k3,
            k4,
            k5,
            k6,
            k7,
            ytmp,
            y1,
        } = self;
        let (k1, yt) = (&k1[..n], &mut ytmp[..n]);
        for i in 0..n {
            yt[i] = y0[i] + h * (A21 * k1[i]);
        }
        stats.rhs_evals += 1;
        sys.rhs(t + C2 * h, yt, k2)?;
        let k2 = &k2[..n];
        for i in 0..n {
            yt[i] = y0[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        stats.rhs_evals += 1;
        sys.rhs(t + C3 * h, yt, k3)?;
        let k3 = &k3[..n];
        for i in 0..n {
            yt[i] = y0[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        stats.rhs_evals += 1;
        sys.rhs(t + C4 * h, yt, k4)?;
        let k4 = &k4[..n];
        for i in 0..n {
            yt[i] = y0[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        stats.rhs_evals += 1;
        sys.rhs(t + C5 * h, yt, k5)?;
        let k5 = &k5[..n];
        for i in 0..n {
            yt[i] =
                y0[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        stats.rhs_evals += 1;
        sys.rhs(t_last, yt, k6)?;
        let (k6, y1) = (&k6[..n], &mut y1[..n]);
        // Fused with the fifth-order sum, while k1..k6 are streamed anyway: the error sum
        // without its k7 term goes to `ytmp` (free now), so that the error norm reads 4 vectors
        // instead of 8.
        for i in 0..n {
            let (a, c, d, e, f) = (k1[i], k3[i], k4[i], k5[i], k6[i]);
            y1[i] = y0[i] + h * (A71 * a + A73 * c + A74 * d + A75 * e + A76 * f);
            yt[i] = E1 * a + E3 * c + E4 * d + E5 * e + E6 * f;
        }
        stats.rhs_evals += 1;
        sys.rhs(t_last, y1, k7)
    }

    /// Hairer's error norm of the step just computed by [`Stages::compute`]:
    /// `sqrt(mean((h Σ e_j k_j,i / (atol + rtol max(|y0_i|, |y1_i|)))^2))`. NaN if the trial is
    /// not finite (the max does not hide a NaN in `y1`). Reads the partial error sum that
    /// `compute` left in `ytmp`.
    fn error_norm(&self, h: f64, y0: &[f64], atol: f64, rtol: f64) -> f64 {
        let n = y0.len();
        if n == 0 {
            return 0.0;
        }
        #[inline(always)]
        fn term(h: f64, atol: f64, rtol: f64, partial: f64, k7: f64, y0: f64, y1: f64) -> f64 {
            let e = h * (partial + E7 * k7);
            let q = e / (atol + rtol * max_nan(y0.abs(), y1.abs()));
            q * q
        }
        // Four independent partial sums in fixed-size chunks: no bounds checks, and the loop
        // vectorizes (a single accumulator would serialise on the addition latency).
        let (cp, rp) = self.ytmp[..n].as_chunks::<4>();
        let (c7, r7) = self.k7[..n].as_chunks::<4>();
        let (cy1, ry1) = self.y1[..n].as_chunks::<4>();
        let (cy0, ry0) = y0.as_chunks::<4>();
        let m = cp.len();
        let (c7, cy1, cy0) = (&c7[..m], &cy1[..m], &cy0[..m]);
        let mut acc = [0.0f64; 4];
        for c in 0..m {
            for l in 0..4 {
                acc[l] += term(h, atol, rtol, cp[c][l], c7[c][l], cy0[c][l], cy1[c][l]);
            }
        }
        for i in 0..rp.len() {
            acc[0] += term(h, atol, rtol, rp[i], r7[i], ry0[i], ry1[i]);
        }
        let s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        (s / n as f64).sqrt()
    }

    /// The entry with the largest weighted error of the step just computed (the terms of
    /// [`Stages::error_norm`]); only called after a rejection, so the norm's pass stays lean.
    fn worst_error(&self, h: f64, y0: &[f64], atol: f64, rtol: f64) -> Option<usize> {
        worst_error(h, &self.ytmp, &self.k7, y0, &self.y1, atol, rtol)
    }

    /// The first non-finite entry of the trial state, or else of its derivative `k7`.
    fn first_non_finite(&self) -> Option<usize> {
        first_non_finite(&self.y1).or_else(|| first_non_finite(&self.k7))
    }
}

/// The entry with the largest `|h (partial_i + E7 k7_i)| / (atol + rtol max(|y0_i|, |y1_i|))`
/// (NaN terms skipped, an infinite one wins).
fn worst_error(
    h: f64,
    partial: &[f64],
    k7: &[f64],
    y0: &[f64],
    y1: &[f64],
    atol: f64,
    rtol: f64,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for i in 0..y0.len() {
        let e = h * (partial[i] + E7 * k7[i]);
        let q = (e / (atol + rtol * y0[i].abs().max(y1[i].abs()))).abs();
        if !q.is_nan() && best.is_none_or(|(_, b)| q > b) {
            best = Some((i, q));
        }
    }
    best.map(|(i, _)| i)
}

/// Dense-output coefficients of the last accepted step (Hairer's `rcont2..5`; `rcont1` is the
/// state at the start of the step) and the buffer that receives interpolated states.
#[derive(Clone)]
struct Dense {
    r2: Vec<f64>,
    r3: Vec<f64>,
    r4: Vec<f64>,
    r5: Vec<f64>,
    yout: Vec<f64>,
}

impl Dense {
    fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            r2: z(),
            r3: z(),
            r4: z(),
            r5: z(),
            yout: z(),
        }
    }

    /// Builds the interpolant of the step from `y0` with step `h` (stages and trial in `st`).
    /// Uses only stages already computed: dense output costs no RHS evaluation.
    fn prepare(&mut self, h: f64, y0: &[f64], st: &Stages) {
        let n = y0.len();
        let (r2, r3, r4, r5) = (
            &mut self.r2[..n],
            &mut self.r3[..n],
            &mut self.r4[..n],
            &mut self.r5[..n],
        );
        let (k1, k3, k4, k5, k6, k7, y1) = (
            &st.k1[..n],
            &st.k3[..n],
            &st.k4[..n],
            &st.k5[..n],
            &st.k6[..n],
            &st.k7[..n],
            &st.y1[..n],
        );
        for i in 0..n {
            let ydiff = y1[i] - y0[i];
            let bspl = h * k1[i] - ydiff;
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// The interpolated state at fraction `theta` of the step that started at `y0`.
    fn eval(&mut self, theta: f64, y0: &[f64]) -> &[f64] {
        let n = y0.len();
        let th1 = 1.0 - theta;
        let (r2, r3, r4, r5, out) = (
            &self.r2[..n],
            &self.r3[..n],
            &self.r4[..n],
            &self.r5[..n],
            &mut self.yout[..n],
        );
        for i in 0..n {
            out[i] = y0[i] + theta * (r2[i] + th1 * (r3[i] + theta * (r4[i] + th1 * r5[i])));
        }
        out
    }
}

/// The PI step-size controller of `dopri5.f`.
#[derive(Clone)]
struct Controller {
    /// Error of the last accepted step (at least 1e-4), for the PI term.
    facold: f64,
    /// Whether the last trial was rejected (then the step may not grow).
    rejected_last: bool,
}

impl Controller {
    fn new() -> Self {
        Self {
            facold: 1e-4,
            rejected_last: false,
        }
    }

    /// Next step after accepting step `h` with error norm `err <= 1`.
    fn accepted(&mut self, err: f64, h: f64) -> f64 {
        let fac11 = err.powf(EXPO1);
        let fac = (fac11 / self.facold.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let mut hnew = h / fac;
        if self.rejected_last {
            hnew = hnew.min(h);
        }
        self.facold = err.max(1e-4);
        self.rejected_last = false;
        hnew
    }

    /// Next trial after rejecting step `h` with error norm `err > 1`.
    fn rejected(&mut self, err: f64, h: f64) -> f64 {
        self.rejected_last = true;
        h / (1.0 / FAC_MIN).min(err.powf(EXPO1) / SAFETY)
    }

    /// Next trial after a non-finite trial of step `h`: shrink by the largest allowed factor.
    fn non_finite(&mut self, h: f64) -> f64 {
        self.rejected_last = true;
        h * FAC_MIN
    }
}

/// Adaptive DOPRI5 as a scheme of the shared driver ([`crate::driver`]): its stages, dense
/// output, PI controller and what it remembers for a failure report.
#[derive(Clone)]
pub(crate) struct Dopri5 {
    st: Stages,
    dense: Dense,
    ctrl: Controller,
    /// Index of the first non-finite entry of the last trial, if it was not finite.
    non_finite: Option<usize>,
    /// The entry with the largest weighted error in the last rejected trial.
    worst: Option<usize>,
    /// The last trial was accepted with this step, and its stages are still in place (swapped:
    /// its start state in `st.y1`, its k7 in `st.k1`), so that an underflow after steps that
    /// shrank without a rejection can still name the entry that drove them.
    accepted_last: Option<f64>,
    /// The weighted error norm of the last trial (NaN before the first).
    last_err: f64,
}

impl Dopri5 {
    pub fn new(n: usize) -> Self {
        Self {
            st: Stages::new(n),
            dense: Dense::new(n),
            ctrl: Controller::new(),
            non_finite: None,
            worst: None,
            accepted_last: None,
            last_err: f64::NAN,
        }
    }
}

impl AdaptiveScheme for Dopri5 {
    fn start<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tol: &Tolerances,
        t: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<f64, RhsError> {
        self.st.first(sys, t, y0, stats)?;
        match tol.h_init {
            Some(h) => Ok(h.min(tol.h_max)),
            None => {
                let Stages { k1, k2, ytmp, .. } = &mut self.st;
                tol.initial_step(sys, t, y0, k1, 5, ytmp, k2, stats)
            }
        }
    }

    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tol: &Tolerances,
        step: Trial,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<Attempt, RhsError> {
        let Trial { t, h, t_last, .. } = step;
        self.st.compute(sys, t, h, t_last, y0, stats)?;
        let err = self.st.error_norm(h, y0, tol.atol, tol.rtol);
        self.last_err = err;
        self.accepted_last = None;
        if !err.is_finite() {
            // None when only the norm overflowed: then an underflow is reported as such, in
            // the entry whose error overflowed.
            self.non_finite = self.st.first_non_finite();
            if self.non_finite.is_none() {
                self.worst = self.st.worst_error(h, y0, tol.atol, tol.rtol);
            }
            return Ok(Attempt::Rejected(self.ctrl.non_finite(h)));
        }
        self.non_finite = None;
        if err > 1.0 {
            self.worst = self.st.worst_error(h, y0, tol.atol, tol.rtol);
            return Ok(Attempt::Rejected(self.ctrl.rejected(err, h)));
        }
        Ok(Attempt::Accepted(self.ctrl.accepted(err, h)))
    }

    fn accept(&mut self, y0: &mut Vec<f64>, h: f64, dense: bool) {
        if dense {
            self.dense.prepare(h, y0, &self.st);
        }
        // FSAL: k7 = f(t_new, y1) is the next step's k1. After the swap `st.y1` holds the state
        // at the start of the step, which the interpolant needs.
        std::mem::swap(y0, &mut self.st.y1);
        std::mem::swap(&mut self.st.k1, &mut self.st.k7);
        self.accepted_last = Some(h);
    }

    fn interpolate(&mut self, theta: f64, _h: f64, _y_new: &[f64], out: &mut [f64]) {
        out.copy_from_slice(self.dense.eval(theta, &self.st.y1));
    }

    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y0: &[f64],
        _jacobian_jumps: bool,
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        self.accepted_last = None;
        self.st.first(sys, t.next_up(), y0, stats)
    }

    fn restart_after_jump<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y0: &[f64],
        tol: &Tolerances,
        stats: &mut Stats,
    ) -> Result<Option<f64>, RhsError> {
        // k1 holds f(t-, y0) (the last step's FSAL stage); ytmp is free until the next trial
        let n = y0.len();
        self.st.ytmp[..n].copy_from_slice(&self.st.k1[..n]);
        self.restart(sys, t, y0, false, stats)?;
        let (k1, left) = (&self.st.k1[..n], &self.st.ytmp[..n]);
        let sq = sum_lanes(n, |i| {
            let q = (k1[i] - left[i]) / (tol.atol + tol.rtol * y0[i].abs());
            q * q
        });
        Ok(Some((sq / n.max(1) as f64).sqrt()))
    }

    fn trial_error(&self) -> Option<(f64, i32)> {
        Some((self.last_err, 5))
    }

    fn underflow<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tol: &Tolerances,
        h: f64,
        y0: &[f64],
    ) -> FailureReason {
        if let Some(h_last) = self.accepted_last {
            let st = &self.st;
            self.worst = worst_error(h_last, &st.ytmp, &st.k1, &st.y1, y0, tol.atol, tol.rtol);
        }
        underflow_reason(sys, h, self.non_finite, self.worst)
    }
}

/// Dormand–Prince's fifth-order solution with a fixed step (no error control, seven RHS
/// evaluations per step: no FSAL), for convergence studies.
#[derive(Clone)]
pub(crate) struct Dopri5Fixed {
    st: Stages,
}

impl Dopri5Fixed {
    pub fn new(n: usize) -> Self {
        Self { st: Stages::new(n) }
    }
}

impl FixedStep for Dopri5Fixed {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tm: StepTimes,
        y: &[f64],
        y_new: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        self.st.first(sys, tm.t_first, y, stats)?;
        self.st.compute(sys, tm.t, tm.h, tm.t_last, y, stats)?;
        y_new.copy_from_slice(&self.st.y1);
        Ok(())
    }
}
