//! Stiffly accurate ESDIRK schemes (singly diagonally implicit Runge–Kutta with an explicit
//! first stage) for stiff systems: Kværnø's 3(2) (BIT 44, 2004) and Kennedy & Carpenter's
//! 4(3) ARK4(3)6L\[2\]SA, implicit part (Appl. Numer. Math. 44, 2003), over one engine.
//!
//! The first stage is explicit (it is the last stage of the previous step: FSAL); the implicit
//! ones share the diagonal γ, so one matrix `I - h γ J` serves every stage. The last stage is
//! the solution (stiffly accurate); the embedded solution gives the error estimate
//! `h Σ (b_j − b̂_j) k_j`, filtered by `(I − hγJ)⁻¹`. Each implicit stage is solved by
//! simplified Newton iterations with Hairer's convergence control (rate θ, stop when
//! `θ/(1-θ) ||Δz|| <= κ`), started from a predictor: the first implicit stage from the last
//! step's interpolant extrapolated, a later one from the cubic through the step's start and
//! the last stage; the finite-difference Jacobian (banded by column grouping when the
//! system declares a band) is kept across steps while Newton converges fast, and refactorized
//! only when `h γ` changes.

use crate::api::{FailureReason, ImplicitScheme, NewtonIteration, OdeSystem, Stats, Tolerances};
use crate::band_lu::Singular;
use crate::driver::{underflow_reason, AdaptiveScheme, Attempt, Trial};
use crate::fixed_step::{FixedStep, StepTimes};
use crate::jacobian::NewtonMatrix;
use crate::jacobian::TooLarge;
use crate::norm::{first_non_finite, max_nan, sum_lanes};
use undertow_core::RhsError;

/// Most stages of a tableau (the explicit one included).
const MAX_STAGES: usize = 6;

/// A stiffly accurate ESDIRK tableau: `a[0]` is the explicit first stage (zero), every later
/// row has γ on the diagonal, and the last row is the solution's weights b.
pub(crate) struct Tableau {
    /// Stages, the explicit first one included.
    pub stages: usize,
    /// The diagonal.
    pub gamma: f64,
    /// `a[i][j]`, j <= i.
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Stage abscissae.
    pub c: [f64; MAX_STAGES],
    /// `b − b̂`: weights of the error estimate.
    pub e: [f64; MAX_STAGES],
    /// Order of the solution (checked by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    pub order: i32,
    /// Order of the embedded solution: the local error estimate is `O(h^(embedded + 1))`.
    pub embedded: i32,
}

/// Kværnø's γ: the root of `6γ³ − 18γ² + 9γ − 1 = 0` in (1/3, 1/2) that makes the stiffly
/// accurate third-order scheme L-stable.
const G3: f64 = 0.435_866_521_508_458_999_416_019_451_193_556_843;
const K3_A31: f64 = (-4.0 * G3 * G3 + 6.0 * G3 - 1.0) / (4.0 * G3);
const K3_A32: f64 = (-2.0 * G3 + 1.0) / (4.0 * G3);
const K3_A41: f64 = (6.0 * G3 - 1.0) / (12.0 * G3);
const K3_A42: f64 = -1.0 / ((24.0 * G3 - 12.0) * G3);
const K3_A43: f64 = (-6.0 * G3 * G3 + 6.0 * G3 - 1.0) / (6.0 * G3 - 3.0);

/// Kværnø's ESDIRK 3(2): four stages, stages 3 and 4 both end at `t + h`; stage 3 is the
/// embedded second-order solution (its stability function tends to −0.957 at infinity: not
/// L-stable, hence the filter).
pub(crate) const KVAERNO32: Tableau = Tableau {
    stages: 4,
    gamma: G3,
    a: [
        [0.0; MAX_STAGES],
        [G3, G3, 0.0, 0.0, 0.0, 0.0],
        [K3_A31, K3_A32, G3, 0.0, 0.0, 0.0],
        [K3_A41, K3_A42, K3_A43, G3, 0.0, 0.0],
        [0.0; MAX_STAGES],
        [0.0; MAX_STAGES],
    ],
    c: [0.0, 2.0 * G3, 1.0, 1.0, 0.0, 0.0],
    e: [K3_A41 - K3_A31, K3_A42 - K3_A32, K3_A43 - G3, G3, 0.0, 0.0],
    order: 3,
    embedded: 2,
};

const KC_B: [f64; MAX_STAGES] = [
    82889.0 / 524892.0,
    0.0,
    15625.0 / 83664.0,
    69875.0 / 102672.0,
    -2260.0 / 8211.0,
    0.25,
];
const KC_BHAT: [f64; MAX_STAGES] = [
    4586570599.0 / 29645900160.0,
    0.0,
    178811875.0 / 945068544.0,
    814220225.0 / 1159782912.0,
    -3700637.0 / 11593932.0,
    61727.0 / 225920.0,
];

/// Kennedy & Carpenter's ARK4(3)6L\[2\]SA, implicit part (SUNDIALS' `ARK436L2SA_DIRK_6_3_4`):
/// six stages, γ = 1/4, every abscissa within the step, L-stable, embedded third order.
pub(crate) const KC43: Tableau = Tableau {
    stages: 6,
    gamma: 0.25,
    a: [
        [0.0; MAX_STAGES],
        [0.25, 0.25, 0.0, 0.0, 0.0, 0.0],
        [8611.0 / 62500.0, -1743.0 / 31250.0, 0.25, 0.0, 0.0, 0.0],
        [
            5012029.0 / 34652500.0,
            -654441.0 / 2922500.0,
            174375.0 / 388108.0,
            0.25,
            0.0,
            0.0,
        ],
        [
            15267082809.0 / 155376265600.0,
            -71443401.0 / 120774400.0,
            730878875.0 / 902184768.0,
            2285395.0 / 8070912.0,
            0.25,
            0.0,
        ],
        KC_B,
    ],
    c: [0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0],
    e: [
        KC_B[0] - KC_BHAT[0],
        KC_B[1] - KC_BHAT[1],
        KC_B[2] - KC_BHAT[2],
        KC_B[3] - KC_BHAT[3],
        KC_B[4] - KC_BHAT[4],
        KC_B[5] - KC_BHAT[5],
    ],
    order: 4,
    embedded: 3,
};

impl ImplicitScheme {
    pub(crate) fn tableau(self) -> &'static Tableau {
        match self {
            ImplicitScheme::Esdirk32 => &KVAERNO32,
            ImplicitScheme::Esdirk43 => &KC43,
        }
    }
}

/// Newton tolerance on the estimated remaining error of a stage, in the weighted norm where 1
/// is the local error tolerance (Hairer and Wanner's κ, 0.01-0.1; 0.03 before issue 15's
/// session 7: with 0.1 paper 5.1 at N = 101 takes 3152 evaluations and 52 Jacobians instead
/// of 3960 and 74, its end tensions as close to the reference; docs/performance.md
/// "Implicit ACEAM").
pub const NEWTON_KAPPA: f64 = 0.1;
/// Newton iterations per stage before the step is retried.
pub const NEWTON_MAX_ITERS: usize = 7;
/// The Jacobian is re-estimated before the next step when a stage converged slower than this
/// rate (θ = ||Δz_k|| / ||Δz_(k-1)||); below it the old Jacobian is kept.
pub const JACOBIAN_REUSE_RATE: f64 = 0.1;
/// Safety factor of the step controller.
pub const SAFETY: f64 = 0.9;
/// Smallest ratio new step / old step.
pub const FAC_MIN: f64 = 0.2;
/// Largest ratio new step / old step.
pub const FAC_MAX: f64 = 5.0;
/// The step is kept (no refactorization) when the controller proposes a growth by less than
/// this factor (1.2 before issue 15's session 7; 1.5: paper 5.1 at N = 101 refactorizes 219
/// times instead of 286, N = 10 001's first second 180 instead of 243).
pub const KEEP_STEP_BELOW: f64 = 1.5;
/// The step after a Newton failure with a fresh Jacobian, as a fraction of the failed one.
pub const NEWTON_FAILURE_SHRINK: f64 = 0.5;
/// After a Newton failure with a fresh Jacobian the steps are held below this fraction of the
/// failed one, a bound that grows by [`NEWTON_CAP_RELAX`] per accepted step: where Newton's
/// convergence, not the error estimate, limits the step (the error asks for twice the step
/// and Newton fails there), the controller would otherwise grow into the same failure every
/// few steps (paper 5.1, N = 101: 138 Newton failures of 177 rejections without the bound,
/// 46 of 88 with it; docs/performance.md "Implicit ACEAM").
pub const NEWTON_FAILURE_CAP: f64 = 0.7;
/// With [`NewtonIteration::Anderson`], a second iteration that fails the rate test but grew
/// by less than this factor is given the secant step instead of a rejection.
pub const ANDERSON_RESCUE_RATE: f64 = 2.0;
/// Growth per accepted step of the bound of [`NEWTON_FAILURE_CAP`].
pub const NEWTON_CAP_RELAX: f64 = 1.05;

/// The first implicit stage's predictor extrapolates the last accepted step's interpolant at
/// most this many of its lengths beyond its end; farther, the explicit part of the stage plus
/// h γ k_1 serves. With the stage predictors (module documentation) paper 5.1 at N = 101
/// takes 3986 evaluations and 76 Jacobians instead of 8289 and 206 (Newton tolerance 0.03;
/// docs/performance.md "Implicit ACEAM").
pub const EXTRAPOLATE_MAX: f64 = 3.0;

/// Why the implicit stages of a step could not be completed.
enum StageFailure {
    /// The Newton iteration diverged or converged too slowly, or `I - hγJ` was singular.
    Newton,
    /// A stage value or derivative was not finite (index of the first such entry).
    NonFinite(usize),
    /// The right-hand side failed.
    Rhs(RhsError),
}

/// Stage vectors and Newton work space of one step.
#[derive(Clone)]
pub(crate) struct Stages {
    /// Stage derivatives `k_1..k_s`; `k_1` is f at the start of the step.
    k: Vec<Vec<f64>>,
    /// Explicit part of the current stage, `y0 + h Σ_{j<i} a_ij k_j`.
    r: Vec<f64>,
    /// Current stage value; the new state after the last stage.
    z: Vec<f64>,
    fz: Vec<f64>,
    /// Newton increments; the filtered error estimate after [`Stages::error_norm`].
    dz: Vec<f64>,
    /// `1 / (atol + rtol |y0|)`: weights of the Newton norm.
    inv_scale: Vec<f64>,
    /// Convergence factor θ/(1-θ) carried between stages and steps (Hairer's `FACONV`).
    eta: f64,
    /// Largest Newton rate of the last step.
    theta_max: f64,
    /// Newton iterations (one RHS evaluation each) in the last step.
    iterations: u64,
    /// State and derivative at the start of the last accepted step, for the predictor.
    prev_y: Vec<f64>,
    prev_f: Vec<f64>,
    /// Length of the last accepted step; NaN when there is none to extrapolate from.
    prev_h: f64,
    /// With [`NewtonIteration::Anderson`] (else empty): the last iterate and its increment.
    z_last: Vec<f64>,
    dz_last: Vec<f64>,
    /// With [`NewtonIteration::Refreshed`] or [`NewtonIteration::Predicted`]: a stage's second
    /// iteration re-estimates the Jacobian at its first iterate.
    refresh: bool,
    /// With [`NewtonIteration::Predicted`] (and [`NewtonIteration::PredictedOnce`]: the first
    /// implicit stage only): a stage with an extrapolated predictor estimates the Jacobian
    /// there, before its first increment.
    at_predictor: bool,
    /// With [`NewtonIteration::PredictedOnce`]: the Jacobian at the first implicit stage's
    /// predictor only.
    first_predictor_only: bool,
    /// Whether the Newton matrix was re-estimated at a stage iterate in the last attempt (it
    /// is then no longer the step start's).
    refreshed: bool,
}

impl Stages {
    pub fn new(n: usize, tab: &Tableau, newton: NewtonIteration) -> Self {
        let z = || vec![0.0; n];
        let anderson = || match newton {
            NewtonIteration::Simplified
            | NewtonIteration::Refreshed
            | NewtonIteration::Predicted
            | NewtonIteration::PredictedOnce => Vec::new(),
            NewtonIteration::Anderson => z(),
        };
        Self {
            k: (0..tab.stages).map(|_| z()).collect(),
            r: z(),
            z: z(),
            fz: z(),
            dz: z(),
            inv_scale: z(),
            eta: 1.0,
            theta_max: 0.0,
            iterations: 0,
            prev_y: z(),
            prev_f: z(),
            prev_h: f64::NAN,
            z_last: anderson(),
            dz_last: anderson(),
            refresh: matches!(
                newton,
                NewtonIteration::Refreshed
                    | NewtonIteration::Predicted
                    | NewtonIteration::PredictedOnce
            ),
            at_predictor: matches!(
                newton,
                NewtonIteration::Predicted | NewtonIteration::PredictedOnce
            ),
            first_predictor_only: newton == NewtonIteration::PredictedOnce,
            refreshed: false,
        }
    }

    /// Solves `z = r + hγ f(t, z)` from the guess in `self.z`, then sets `k = (z - r) / (hγ)`.
    /// Writing the stage derivative from the stage equation rather than as f(z) keeps
    /// Newton's residual error from being amplified by the stiff eigenvalues.
    #[allow(clippy::too_many_arguments)]
    fn solve_stage<S: OdeSystem + ?Sized>(
        sys: &mut S,
        t: f64,
        hg: f64,
        newton: &mut NewtonMatrix,
        r: &[f64],
        z: &mut [f64],
        k: &mut [f64],
        fz: &mut [f64],
        dz: &mut [f64],
        inv_scale: &[f64],
        eta: &mut f64,
        theta_max: &mut f64,
        iterations: &mut u64,
        stats: &mut Stats,
        anderson: Option<(&mut [f64], &mut [f64])>,
        mut refresh: Option<&mut bool>,
        at_predictor: bool,
    ) -> Result<(), StageFailure> {
        let n = z.len();
        let r = &r[..n];
        let mut prev = 0.0;
        let mut anderson = anderson.map(|(zl, dl)| (&mut zl[..n], &mut dl[..n]));
        for it in 0..NEWTON_MAX_ITERS {
            stats.rhs_evals += 1;
            *iterations += 1;
            sys.rhs(t, z, fz).map_err(StageFailure::Rhs)?;
            let mut new_matrix = false;
            if it == usize::from(!at_predictor) {
                if let Some(refreshed) = &mut refresh {
                    // At iteration 0 there is no rate to carry across the matrices.
                    new_matrix = it == 1;
                    // The step start's Jacobian misses how the links turned since; the first
                    // iterate is near the stage (docs/performance.md, "The Jacobian at the
                    // first iterate"), and the predictor nearer than the step's start
                    // ("Newton at large N").
                    **refreshed = true;
                    newton
                        .evaluate(sys, t, z, fz, stats)
                        .map_err(StageFailure::Rhs)?;
                    if newton.factor(hg, stats).is_err() {
                        return Err(StageFailure::Newton);
                    }
                }
            }
            for i in 0..n {
                dz[i] = r[i] + hg * fz[i] - z[i];
            }
            newton.solve(dz);
            stats.linear_solves += 1;
            let dz_r: &[f64] = dz;
            let norm = (sum_lanes(n, |i| {
                let q = dz_r[i] * inv_scale[i];
                q * q
            }) / n.max(1) as f64)
                .sqrt();
            if !norm.is_finite() {
                let index = first_non_finite(fz)
                    .or_else(|| first_non_finite(dz))
                    .unwrap_or(0);
                return Err(StageFailure::NonFinite(index));
            }
            if new_matrix {
                // A rate across two matrices estimates the convergence (the stopping test's η)
                // but is no reason to reject: the rate test waits for two increments of the
                // new matrix.
                let theta = norm / prev;
                if theta < 1.0 {
                    *theta_max = theta_max.max(theta);
                    *eta = theta / (1.0 - theta);
                }
            } else if it > 0 {
                let theta = norm / prev;
                // Hairer's look-ahead: the iterations left cannot reach the tolerance.
                let left = (NEWTON_MAX_ITERS - 1 - it) as i32;
                let fails = theta >= 0.99 || theta.powi(left) / (1.0 - theta) * norm > NEWTON_KAPPA;
                if anderson.is_some() && it == 1 && fails && theta < ANDERSON_RESCUE_RATE {
                    // the secant step below decides; no rate to carry from this iteration
                    *eta = 1.0;
                } else {
                    if theta >= 0.99 {
                        return Err(StageFailure::Newton);
                    }
                    *theta_max = theta_max.max(theta);
                    *eta = theta / (1.0 - theta);
                    if fails {
                        return Err(StageFailure::Newton);
                    }
                }
            }
            match &mut anderson {
                Some((z_last, dz_last)) if it > 0 => {
                    // depth-1 Anderson: the combination of the last two iterates whose
                    // increments cancel in the Newton norm, moved by the same combination
                    let (mut num, mut den) = (0.0, 0.0);
                    for i in 0..n {
                        let w = inv_scale[i] * inv_scale[i];
                        let dd = dz[i] - dz_last[i];
                        num += w * dz[i] * dd;
                        den += w * dd * dd;
                    }
                    let alpha = if den > 0.0 { num / den } else { 0.0 };
                    for i in 0..n {
                        let (zi, di) = (z[i], dz[i]);
                        z[i] = zi + di - alpha * (zi - z_last[i] + di - dz_last[i]);
                        z_last[i] = zi;
                        dz_last[i] = di;
                    }
                }
                Some((z_last, dz_last)) => {
                    z_last.copy_from_slice(z);
                    dz_last.copy_from_slice(&dz[..n]);
                    for i in 0..n {
                        z[i] += dz[i];
                    }
                }
                None => {
                    for i in 0..n {
                        z[i] += dz[i];
                    }
                }
            }
            if *eta * norm <= NEWTON_KAPPA || norm == 0.0 {
                let inv = 1.0 / hg;
                for i in 0..n {
                    k[i] = (z[i] - r[i]) * inv;
                }
                return Ok(());
            }
            prev = norm;
        }
        Err(StageFailure::Newton)
    }

    /// The implicit stages from `y0` with `k_1 = f(t, y0)` already in place and `newton`
    /// factorized for `h γ`. Stages with `c = 1` are evaluated at `t_last`. On success the new
    /// state is in `z`.
    #[allow(clippy::too_many_arguments)]
    fn compute<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tab: &Tableau,
        t: f64,
        h: f64,
        t_last: f64,
        y0: &[f64],
        newton: &mut NewtonMatrix,
        stats: &mut Stats,
    ) -> Result<(), StageFailure> {
        let n = y0.len();
        let hg = h * tab.gamma;
        self.theta_max = 0.0;
        self.iterations = 0;
        // Hairer: start each step from a slightly pessimistic convergence factor.
        self.eta = self.eta.max(f64::EPSILON).powf(0.8);
        let Self {
            k,
            r,
            z,
            fz,
            dz,
            inv_scale,
            eta,
            theta_max,
            iterations,
            prev_y,
            prev_f,
            prev_h,
            z_last,
            dz_last,
            refresh,
            at_predictor,
            first_predictor_only,
            refreshed,
        } = self;
        *refreshed = false;
        let (r, z) = (&mut r[..n], &mut z[..n]);
        for i in 1..tab.stages {
            let (done, rest) = k.split_at_mut(i);
            let row = &tab.a[i];
            r.copy_from_slice(y0);
            for (kj, &a) in done.iter().zip(row) {
                if a != 0.0 {
                    let (kj, ha) = (&kj[..n], h * a);
                    for m in 0..n {
                        r[m] += ha * kj[m];
                    }
                }
            }
            // Predictor. The first implicit stage: the previous step's interpolant extrapolated
            // to the stage's time, as RADAU5 extrapolates its collocation polynomial (without a
            // previous step, or far beyond it, the explicit part plus k_1). A later stage: the
            // cubic through (t, y0, k_1) and the last stage (its value and derivative), at
            // this stage's time: the stage itself where both share an abscissa.
            if i == 1 {
                let ahead = tab.c[1] * h / *prev_h;
                if ahead <= EXTRAPOLATE_MAX {
                    hermite(1.0 + ahead, *prev_h, prev_y, prev_f, y0, &done[0], z);
                } else {
                    let k1 = &done[0][..n];
                    for m in 0..n {
                        z[m] = r[m] + hg * k1[m];
                    }
                }
            } else if tab.c[i] != tab.c[i - 1] {
                // z holds the last stage; fz is free until the stage's first evaluation
                let c = tab.c[i - 1];
                let last = &mut fz[..n];
                last.copy_from_slice(z);
                hermite(tab.c[i] / c, c * h, y0, &done[0], last, &done[i - 1], z);
            }
            let ti = if tab.c[i] == 1.0 {
                t_last
            } else {
                t + tab.c[i] * h
            };
            Self::solve_stage(
                sys,
                ti,
                hg,
                newton,
                r,
                z,
                &mut rest[0],
                fz,
                dz,
                inv_scale,
                eta,
                theta_max,
                iterations,
                stats,
                (!z_last.is_empty()).then_some((&mut z_last[..], &mut dz_last[..])),
                refresh.then_some(&mut *refreshed),
                *at_predictor && (i == 1 || (!*first_predictor_only && tab.c[i] != tab.c[i - 1])),
            )?;
        }
        Ok(())
    }

    /// Newton weights `1 / (atol + rtol |y0|)` for the step from `y0`.
    fn set_scale(&mut self, y0: &[f64], atol: f64, rtol: f64) {
        for (s, y) in self.inv_scale.iter_mut().zip(y0) {
            *s = 1.0 / (atol + rtol * y.abs());
        }
    }

    /// Hairer's norm of the filtered error estimate `(I - hγJ)^-1 h Σ (b_j − b̂_j) k_j` (left
    /// in `dz`), NaN if the new state is not finite. The embedded solution of the 3(2) pair is
    /// not L-stable (its stability function tends to −0.957 at infinity), so the raw estimate
    /// of a stiff component does not vanish and would force tiny steps; the filter,
    /// Shampine's and RADAU5's, leaves non-stiff components alone (to O(h)) and damps stiff
    /// ones by `1 / (1 − hγλ)`.
    fn error_norm(
        &mut self,
        tab: &Tableau,
        h: f64,
        y0: &[f64],
        atol: f64,
        rtol: f64,
        newton: &mut NewtonMatrix,
    ) -> f64 {
        let n = y0.len();
        if n == 0 {
            return 0.0;
        }
        let (z, e) = (&self.z[..n], &mut self.dz[..n]);
        e.fill(0.0);
        for (kj, &w) in self.k.iter().zip(&tab.e) {
            if w != 0.0 {
                let (kj, hw) = (&kj[..n], h * w);
                for i in 0..n {
                    e[i] += hw * kj[i];
                }
            }
        }
        newton.solve(e);
        let e: &[f64] = e;
        let s = sum_lanes(n, |i| {
            let q = e[i] / (atol + rtol * max_nan(y0[i].abs(), z[i].abs()));
            q * q
        });
        (s / n as f64).sqrt()
    }

    /// The entry with the largest weighted filtered error of the last [`Stages::error_norm`].
    fn worst_error(&self, y0: &[f64], atol: f64, rtol: f64) -> Option<usize> {
        let scale = |i: usize| atol + rtol * y0[i].abs().max(self.z[i].abs());
        arg_max(y0.len(), |i| (self.dz[i] / scale(i)).abs())
    }

    /// The entry with the largest weighted Newton increment of the last iteration.
    fn worst_increment(&self) -> Option<usize> {
        arg_max(self.dz.len(), |i| (self.dz[i] * self.inv_scale[i]).abs())
    }
}

/// The index of the largest `v(i)` that is not NaN, if any.
fn arg_max(n: usize, v: impl Fn(usize) -> f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for i in 0..n {
        let x = v(i);
        if !x.is_nan() && best.is_none_or(|(_, b)| x > b) {
            best = Some((i, x));
        }
    }
    best.map(|(i, _)| i)
}

/// Cubic Hermite interpolation between (y0, f0) and (y1, f1) over a step h, at fraction θ:
/// third order, and built from the FSAL derivatives: no extra evaluation.
#[allow(clippy::too_many_arguments)]
fn hermite(theta: f64, h: f64, y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64], out: &mut [f64]) {
    let t1 = 1.0 - theta;
    let h00 = (1.0 + 2.0 * theta) * t1 * t1;
    let h10 = theta * t1 * t1 * h;
    let h01 = theta * theta * (3.0 - 2.0 * theta);
    let h11 = -theta * theta * t1 * h;
    let n = out.len();
    let (y0, f0, y1, f1) = (&y0[..n], &f0[..n], &y1[..n], &f1[..n]);
    for i in 0..n {
        out[i] = h00 * y0[i] + h10 * f0[i] + h01 * y1[i] + h11 * f1[i];
    }
}

/// Adaptive ESDIRK as a scheme of the shared driver ([`crate::driver`]): its stages, the Newton
/// matrix and when to renew it, its step controller, and what it remembers for a failure report.
#[derive(Clone)]
pub(crate) struct Esdirk {
    tab: &'static Tableau,
    st: Stages,
    newton: NewtonMatrix,
    /// Local error O(h^(p̂+1)) for an embedded order p̂: the controller's exponent.
    expo: f64,
    /// Whether k_1 is a true evaluation of f at the start of the step (not the FSAL stage
    /// derivative), so that it can serve as the base point of a difference Jacobian.
    k1_evaluated: bool,
    need_jacobian: bool,
    /// The Jacobian was estimated at the current (t, y0): a Newton failure cannot be blamed on
    /// an old Jacobian.
    jacobian_fresh: bool,
    factored_hg: f64,
    rejected_last: bool,
    non_finite: Option<usize>,
    /// The entry that decided the last rejection (largest weighted error or Newton increment).
    worst: Option<usize>,
    /// The last trial was accepted: its filtered error is still in `st.dz` (and its start state
    /// in `st.z`), so that an underflow after steps that shrank without a rejection can still
    /// name the entry that drove them.
    accepted_last: bool,
    /// The step starts on a discontinuity: start-of-step evaluations one ulp after it.
    after_breakpoint: bool,
    /// The largest step Newton is trusted with: a fraction of the last step whose Newton
    /// iterations failed with a fresh Jacobian, relaxed after each accepted step.
    h_newton: f64,
    /// The last accepted step's end derivative (f on the left of its end) once a restart at
    /// that end has replaced `st.k[0]` by f on the right of it: the interpolant's, which
    /// serves the outputs inside the step after the restart too.
    end_derivative: Vec<f64>,
    /// Whether `end_derivative` holds the interpolant's end derivative (else `st.k[0]` does).
    end_kept: bool,
}

impl Esdirk {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        n: usize,
        scheme: ImplicitScheme,
        newton_iteration: NewtonIteration,
        bandwidth: Option<(usize, usize)>,
        mask: Option<&[bool]>,
        augmented: Option<undertow_core::AugmentedLayout>,
        blocks: Option<crate::block::BlockLayout>,
    ) -> Result<Self, TooLarge> {
        let tab = scheme.tableau();
        Ok(Self {
            tab,
            st: Stages::new(n, tab, newton_iteration),
            newton: NewtonMatrix::with_blocks(n, bandwidth, mask, augmented, blocks)?,
            expo: -1.0 / (tab.embedded + 1) as f64,
            k1_evaluated: false,
            need_jacobian: true,
            jacobian_fresh: false,
            factored_hg: f64::NAN,
            rejected_last: false,
            non_finite: None,
            worst: None,
            accepted_last: false,
            after_breakpoint: false,
            h_newton: f64::INFINITY,
            end_derivative: vec![0.0; n],
            end_kept: false,
        })
    }
}

impl AdaptiveScheme for Esdirk {
    fn start<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tol: &Tolerances,
        t: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<f64, RhsError> {
        stats.rhs_evals += 1;
        sys.rhs(t, y0, &mut self.st.k[0])?;
        self.end_kept = false;
        self.k1_evaluated = true;
        self.st.prev_h = f64::NAN;
        match tol.h_init {
            Some(h) => Ok(h.min(tol.h_max)),
            None => {
                let Stages { k, r, fz, .. } = &mut self.st;
                let order = self.tab.embedded + 1;
                tol.initial_step(sys, t, y0, &k[0], order, r, fz, stats)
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
        let Trial { t, h, t_last } = step;
        let tab = self.tab;
        let t_first = if self.after_breakpoint {
            t.next_up()
        } else {
            t
        };
        if self.st.at_predictor {
            // Every stage's matrix is estimated at its own predictor (the first stage's
            // always): none at the step's start, and a failure is always a fresh matrix's.
            self.need_jacobian = false;
            self.jacobian_fresh = true;
            self.factored_hg = f64::NAN;
        } else if self.need_jacobian {
            if self.k1_evaluated {
                self.newton
                    .evaluate(sys, t_first, y0, &self.st.k[0], stats)?;
            } else {
                // f(y0) is the Jacobian's base point only: k_1 stays the last stage's
                // derivative from its stage equation (FSAL). f(y0) adds the stiff eigenvalues
                // times that stage's Newton error, which in the stages' explicit parts and
                // predictors sent Newton's first increments far off at large N
                // (docs/performance.md, "Newton at large N").
                stats.rhs_evals += 1;
                sys.rhs(t_first, y0, &mut self.st.fz)?;
                self.newton.evaluate(sys, t_first, y0, &self.st.fz, stats)?;
            }
            self.need_jacobian = false;
            self.jacobian_fresh = true;
            self.factored_hg = f64::NAN;
        }
        let hg = h * tab.gamma;
        let mut outcome = Ok(());
        let mut singular = false;
        if hg != self.factored_hg && !self.st.at_predictor {
            match self.newton.factor(hg, stats) {
                Ok(()) => self.factored_hg = hg,
                Err(Singular { .. }) => {
                    self.factored_hg = f64::NAN;
                    singular = true;
                    outcome = Err(StageFailure::Newton);
                }
            }
        }
        let st = &mut self.st;
        if outcome.is_ok() {
            st.set_scale(y0, tol.atol, tol.rtol);
            outcome = st.compute(sys, tab, t, h, t_last, y0, &mut self.newton, stats);
        }
        self.accepted_last = false;
        match outcome {
            Ok(()) => {}
            Err(StageFailure::Rhs(e)) => return Err(e),
            Err(failure) => {
                stats.newton_failures += 1;
                self.rejected_last = true;
                self.non_finite = match failure {
                    StageFailure::NonFinite(i) => Some(i),
                    _ => None,
                };
                if !singular {
                    self.worst = st.worst_increment();
                }
                // A Newton failure says nothing about the convergence rate to expect next.
                st.eta = 1.0;
                if st.refreshed {
                    // the matrix is a stage iterate's now: the next attempt starts from a
                    // Jacobian at the step's start
                    self.need_jacobian = true;
                }
                return Ok(Attempt::Rejected(if self.jacobian_fresh {
                    self.h_newton = h * NEWTON_FAILURE_CAP;
                    h * NEWTON_FAILURE_SHRINK
                } else {
                    // Blame the old Jacobian first: re-estimate it and retry the same step.
                    self.need_jacobian = true;
                    h
                }));
            }
        }
        stats.linear_solves += 1;
        let err = st.error_norm(tab, h, y0, tol.atol, tol.rtol, &mut self.newton);
        if !err.is_finite() {
            self.rejected_last = true;
            self.non_finite = first_non_finite(&st.z);
            if self.non_finite.is_none() {
                self.worst = st.worst_error(y0, tol.atol, tol.rtol);
            }
            return Ok(Attempt::Rejected(h * FAC_MIN));
        }
        self.non_finite = None;
        let fac = (SAFETY * err.powf(self.expo)).clamp(FAC_MIN, FAC_MAX);
        if err > 1.0 {
            self.rejected_last = true;
            self.worst = st.worst_error(y0, tol.atol, tol.rtol);
            return Ok(Attempt::Rejected(h * fac.min(1.0)));
        }
        let mut h_next = h * if self.rejected_last {
            fac.min(1.0)
        } else {
            fac
        };
        self.rejected_last = false;
        // Newton, not the error, bounds the step here: approach the step that failed slowly.
        h_next = h_next.min(self.h_newton.max(h));
        self.h_newton *= NEWTON_CAP_RELAX;
        if st.theta_max > JACOBIAN_REUSE_RATE {
            self.need_jacobian = true;
        }
        if !self.need_jacobian && h_next >= h && h_next < KEEP_STEP_BELOW * h {
            // Not worth a refactorization.
            h_next = h;
        }
        self.jacobian_fresh = false;
        Ok(Attempt::Accepted(h_next))
    }

    fn accept(&mut self, y0: &mut Vec<f64>, h: f64, _dense: bool) {
        // FSAL: the last stage derivative is f at the new state (up to the Newton tolerance).
        // After the swaps `st.z` and `st.k[last]` hold the state and derivative at the start
        // of the step, for the interpolant.
        std::mem::swap(y0, &mut self.st.z);
        self.st.k.swap(0, self.tab.stages - 1);
        let last = self.tab.stages - 1;
        self.st.prev_y.copy_from_slice(&self.st.z);
        self.st.prev_f.copy_from_slice(&self.st.k[last]);
        self.st.prev_h = h;
        self.accepted_last = true;
        self.k1_evaluated = false;
        self.after_breakpoint = false;
        self.end_kept = false;
    }

    fn interpolate(&mut self, theta: f64, h: f64, y_new: &[f64], out: &mut [f64]) {
        let st = &self.st;
        let last = self.tab.stages - 1;
        let f_end = if self.end_kept {
            &self.end_derivative
        } else {
            &st.k[0]
        };
        hermite(theta, h, &st.z, &st.k[last], y_new, f_end, out);
    }

    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y0: &[f64],
        jacobian_jumps: bool,
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        // f (and, at a component's breakpoint, its Jacobian) may jump here: fresh evaluations
        // on the right of it. The last step's interpolant keeps the derivative on the left.
        if !self.end_kept {
            std::mem::swap(&mut self.st.k[0], &mut self.end_derivative);
            self.end_kept = true;
        }
        stats.rhs_evals += 1;
        sys.rhs(t.next_up(), y0, &mut self.st.k[0])?;
        self.k1_evaluated = true;
        self.after_breakpoint = true;
        self.st.prev_h = f64::NAN;
        if jacobian_jumps {
            self.need_jacobian = true;
        }
        Ok(())
    }

    fn underflow<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tol: &Tolerances,
        h: f64,
        y0: &[f64],
    ) -> FailureReason {
        if self.accepted_last {
            self.worst = self.st.worst_error(y0, tol.atol, tol.rtol);
        }
        underflow_reason(sys, h, self.non_finite, self.worst)
    }
}

/// An ESDIRK scheme with a fixed step, a fresh Jacobian every step and a tight Newton
/// tolerance, for convergence studies.
#[derive(Clone)]
pub(crate) struct EsdirkFixed {
    tab: &'static Tableau,
    st: Stages,
    newton: NewtonMatrix,
}

impl EsdirkFixed {
    pub fn new(
        n: usize,
        bandwidth: Option<(usize, usize)>,
        mask: Option<&[bool]>,
        scheme: ImplicitScheme,
        augmented: Option<undertow_core::AugmentedLayout>,
    ) -> Result<Self, TooLarge> {
        let tab = scheme.tableau();
        Ok(Self {
            tab,
            st: Stages::new(n, tab, NewtonIteration::Simplified),
            newton: NewtonMatrix::new(n, bandwidth, mask, augmented)?,
        })
    }
}

impl FixedStep for EsdirkFixed {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tm: StepTimes,
        y: &[f64],
        y_new: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        stats.rhs_evals += 1;
        sys.rhs(tm.t_first, y, &mut self.st.k[0])?;
        self.newton
            .evaluate(sys, tm.t_first, y, &self.st.k[0], stats)?;
        let singular = |h: f64| RhsError {
            message: format!("ESDIRK: iteration matrix singular at h = {h:e} s"),
        };
        self.newton
            .factor(tm.h * self.tab.gamma, stats)
            .map_err(|_| singular(tm.h))?;
        // Newton converged far below the truncation error, so that it does not blur the order.
        self.st.set_scale(y, 1e-13, 1e-13);
        self.st.eta = 1.0;
        match self.st.compute(
            sys,
            self.tab,
            tm.t,
            tm.h,
            tm.t_last,
            y,
            &mut self.newton,
            stats,
        ) {
            Ok(()) => {
                y_new.copy_from_slice(&self.st.z);
                Ok(())
            }
            Err(StageFailure::Rhs(e)) => Err(e),
            Err(_) => Err(RhsError {
                message: format!("ESDIRK: Newton iteration failed at h = {:e} s", tm.h),
            }),
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index notation mirrors the tableau algebra
mod tests {
    use super::*;

    /// y' = -λ y.
    struct Decay(f64);
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
            dydt[0] = -self.0 * y[0];
            Ok(())
        }
    }

    /// One stage z = r + hγ f(z) of y' = -λ₁ y solved with the Jacobian of y' = -λ₀ y: the
    /// outcome and the iterations spent.
    fn stale_jacobian_stage(newton_iteration: NewtonIteration) -> (Result<f64, ()>, u64) {
        let (hg, lambda0, lambda1, r) = (0.1, 100.0, 300.0, 1.0);
        let mut newton = NewtonMatrix::new(1, None, None, None).unwrap();
        let mut stats = Stats::default();
        newton
            .evaluate(&mut Decay(lambda0), 0.0, &[1.0], &[-lambda0], &mut stats)
            .unwrap();
        newton.factor(hg, &mut stats).unwrap();
        let (mut z, mut k, mut fz, mut dz) = ([r], [0.0], [0.0], [0.0]);
        let (mut eta, mut theta_max, mut iterations) = (1.0, 0.0, 0);
        let (mut z_last, mut dz_last) = ([0.0], [0.0]);
        let mut refreshed = false;
        let anderson = match newton_iteration {
            NewtonIteration::Simplified
            | NewtonIteration::Refreshed
            | NewtonIteration::Predicted
            | NewtonIteration::PredictedOnce => None,
            NewtonIteration::Anderson => Some((&mut z_last[..], &mut dz_last[..])),
        };
        let out = Stages::solve_stage(
            &mut Decay(lambda1),
            0.0,
            hg,
            &mut newton,
            &[r],
            &mut z,
            &mut k,
            &mut fz,
            &mut dz,
            &[1e6],
            &mut eta,
            &mut theta_max,
            &mut iterations,
            &mut stats,
            anderson,
            matches!(
                newton_iteration,
                NewtonIteration::Refreshed
                    | NewtonIteration::Predicted
                    | NewtonIteration::PredictedOnce
            )
            .then_some(&mut refreshed),
            matches!(
                newton_iteration,
                NewtonIteration::Predicted | NewtonIteration::PredictedOnce
            ),
        );
        (out.map(|()| z[0]).map_err(|_| ()), iterations)
    }

    #[test]
    fn refreshed_jacobian_solves_a_linear_stage_whose_step_start_jacobian_fails() {
        // The same stage: simplified Newton with the matrix of hγλ₀ = 10 is rejected (above);
        // re-estimated at the first iterate the Jacobian is the stage's own, so the second
        // iteration lands on z = 1/31 (to the finite difference's rounding) and the third
        // confirms it. The rate test waits for two increments of the new matrix.
        let (z, iterations) = stale_jacobian_stage(NewtonIteration::Refreshed);
        let z = z.expect("converged");
        assert!((z - 1.0 / 31.0).abs() < 1e-12, "{z}");
        assert_eq!(iterations, 3);
    }

    #[test]
    fn jacobian_at_the_predictor_solves_a_linear_stage_whose_step_start_jacobian_fails() {
        // The same stage: estimated at the predictor, before the first increment, the Jacobian
        // is the stage's own, so the first iteration lands on z = 1/31 and the second confirms
        // it, one iteration fewer than with the Jacobian at the first iterate.
        let (z, iterations) = stale_jacobian_stage(NewtonIteration::Predicted);
        let z = z.expect("converged");
        assert!((z - 1.0 / 31.0).abs() < 1e-12, "{z}");
        assert_eq!(iterations, 2);
    }

    #[test]
    fn anderson_step_solves_a_linear_stage_whose_simplified_newton_oscillates() {
        // hγλ₀ = 10 in the Newton matrix, hγλ₁ = 30 in the stage: simplified Newton's error
        // goes as μ = (hγλ₀ − hγλ₁) / (1 + hγλ₀) = −20/11 per iteration (growing, sign
        // flipping: rejected at its second iteration); the secant step of depth-1 Anderson is
        // exact on a linear scalar stage, z = r / (1 + hγλ₁) = 1/31, found at its second
        // iteration and confirmed by the third.
        let (simplified, _) = stale_jacobian_stage(NewtonIteration::Simplified);
        assert!(simplified.is_err(), "{simplified:?}");
        let (z, iterations) = stale_jacobian_stage(NewtonIteration::Anderson);
        let z = z.expect("converged");
        assert!((z - 1.0 / 31.0).abs() < 1e-12, "{z}");
        assert_eq!(iterations, 3);
    }

    type C = (f64, f64);
    fn mul(a: C, b: C) -> C {
        (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
    }
    fn div(a: C, b: C) -> C {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    }
    fn abs(a: C) -> f64 {
        a.0.hypot(a.1)
    }

    /// Weights of the embedded solution, b̂ = b − e.
    fn bhat(tab: &Tableau) -> [f64; MAX_STAGES] {
        std::array::from_fn(|j| tab.a[tab.stages - 1][j] - tab.e[j])
    }

    /// Order conditions up to order 4 (Butcher's trees) for weights `b`; returns the highest
    /// order all of whose conditions hold to 1e-14.
    fn order_of(tab: &Tableau, b: &[f64; MAX_STAGES]) -> usize {
        let s = tab.stages;
        let (a, c) = (&tab.a, &tab.c);
        let dot = |u: &[f64], v: &[f64]| (0..s).map(|i| u[i] * v[i]).sum::<f64>();
        let av = |v: &[f64]| -> Vec<f64> { (0..s).map(|i| dot(&a[i][..s], v)).collect() };
        let cv: Vec<f64> = c[..s].to_vec();
        let c2: Vec<f64> = cv.iter().map(|x| x * x).collect();
        let c3: Vec<f64> = cv.iter().map(|x| x * x * x).collect();
        let ac = av(&cv);
        let ac2 = av(&c2);
        let aac = av(&ac);
        let cac: Vec<f64> = (0..s).map(|i| cv[i] * ac[i]).collect();
        let b = &b[..s];
        let conditions: [(usize, f64, f64); 8] = [
            (1, b.iter().sum(), 1.0),
            (2, dot(b, &cv), 0.5),
            (3, dot(b, &c2), 1.0 / 3.0),
            (3, dot(b, &ac), 1.0 / 6.0),
            (4, dot(b, &c3), 0.25),
            (4, dot(b, &cac), 0.125),
            (4, dot(b, &ac2), 1.0 / 12.0),
            (4, dot(b, &aac), 1.0 / 24.0),
        ];
        let mut order = 4;
        for (p, got, want) in conditions {
            if (got - want).abs() > 1e-14 {
                order = order.min(p - 1);
            }
        }
        order
    }

    #[test]
    fn tableaux_satisfy_their_order_conditions() {
        for (name, tab) in [("3(2)", &KVAERNO32), ("4(3)", &KC43)] {
            let s = tab.stages;
            for i in 0..s {
                let row: f64 = tab.a[i][..s].iter().sum();
                assert!((row - tab.c[i]).abs() < 1e-15, "{name}: row sum {i}");
                if i > 0 {
                    assert_eq!(tab.a[i][i], tab.gamma, "{name}: diagonal {i}");
                }
                assert!(tab.c[i] <= 1.0, "{name}: c{i} beyond the step");
            }
            // Stiffly accurate: the solution is the last stage.
            assert_eq!(tab.c[s - 1], 1.0);
            let b = tab.a[s - 1];
            assert_eq!(order_of(tab, &b), tab.order as usize, "{name}");
            assert_eq!(order_of(tab, &bhat(tab)), tab.embedded as usize, "{name}");
        }
        // Kværnø's γ is the L-stability root.
        let g = KVAERNO32.gamma;
        assert!((6.0 * g * g * g - 18.0 * g * g + 9.0 * g - 1.0).abs() < 1e-15);
    }

    /// R(z) = y1 / y0 for y' = λ y with h λ = z, from the stage recursion with each implicit
    /// stage solved exactly, in complex arithmetic, for weights `b`.
    fn stability(tab: &Tableau, b: &[f64; MAX_STAGES], z: C) -> C {
        let s = tab.stages;
        // h k_j = z Y_j with Y_1 = 1; Y_i = (1 + Σ_{j<i} a_ij z Y_j) / (1 - γ z).
        let mut zy = [(0.0, 0.0); MAX_STAGES];
        zy[0] = z;
        for i in 1..s {
            let mut r = (1.0, 0.0);
            for j in 0..i {
                r.0 += tab.a[i][j] * zy[j].0;
                r.1 += tab.a[i][j] * zy[j].1;
            }
            zy[i] = mul(z, div(r, (1.0 - tab.gamma * z.0, -tab.gamma * z.1)));
        }
        let mut y = (1.0, 0.0);
        for j in 0..s {
            y.0 += b[j] * zy[j].0;
            y.1 += b[j] * zy[j].1;
        }
        y
    }

    #[test]
    fn stability_functions_are_l_stable() {
        for (name, tab) in [("3(2)", &KVAERNO32), ("4(3)", &KC43)] {
            let b = tab.a[tab.stages - 1];
            // A-stable: |R| <= 1 on the imaginary axis and in the left half-plane.
            for e in -3..9 {
                for m in [1.0, 2.0, 5.0] {
                    let y = m * 10f64.powi(e);
                    for z in [(0.0, y), (-y, 0.0), (-y, 3.0 * y), (-y, 0.3 * y)] {
                        let r = abs(stability(tab, &b, z));
                        assert!(r <= 1.0 + 1e-14, "{name}: |R({z:?})| = {r}");
                    }
                }
            }
            // L-stable: R -> 0 at infinity (like 1/z).
            assert!(abs(stability(tab, &b, (-1e12, 0.0))) < 1e-10, "{name}");
            // Consistent: R(z) = e^z + O(z^(p+1)).
            let z = -1e-2;
            let err = (stability(tab, &b, (z, 0.0)).0 - z.exp()).abs();
            assert!(err < 1e-2f64.powi(tab.order + 1), "{name}: {err}");
        }
    }

    /// |(R(z) − R̂(z)) / (1 − γz)|: the filtered error estimate for y' = λy, per unit y.
    fn filtered_estimate(tab: &Tableau, z: C) -> f64 {
        let b = tab.a[tab.stages - 1];
        let (r, rh) = (stability(tab, &b, z), stability(tab, &bhat(tab), z));
        abs(div(
            (r.0 - rh.0, r.1 - rh.1),
            (1.0 - tab.gamma * z.0, -tab.gamma * z.1),
        ))
    }

    #[test]
    fn filtered_estimates_vanish_on_stiff_decay_and_rate_undamped_oscillations_as_documented() {
        for tab in [&KVAERNO32, &KC43] {
            // Very stiff decay: the estimate vanishes (like 1/z), so such components do not
            // limit the step.
            assert!(filtered_estimate(tab, (-1e8, 0.0)) < 1e-7);
            // Non-stiff: the estimate is the embedded scheme's local error, O(z^(p̂+1)).
            let (e1, e2) = (
                filtered_estimate(tab, (0.0, 1e-2)),
                filtered_estimate(tab, (0.0, 2e-2)),
            );
            let p = (e2 / e1).log2();
            assert!((p - (tab.embedded + 1) as f64).abs() < 0.05, "slope {p}");
        }
        // Undamped oscillations with hω = 3..30, which both schemes damp: the 4(3) estimate
        // is 3..30 times smaller than the 3(2) one (ImplicitScheme's documentation).
        for x in [3.0, 10.0, 30.0] {
            let (e3, e4) = (
                filtered_estimate(&KVAERNO32, (0.0, x)),
                filtered_estimate(&KC43, (0.0, x)),
            );
            assert!(e3 > 3.0 * e4 && e3 < 30.0 * e4, "hω = {x}: {e3} vs {e4}");
            assert!(e3 > 0.05, "hω = {x}: {e3}");
        }
    }
}
