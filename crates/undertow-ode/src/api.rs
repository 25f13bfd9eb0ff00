//! The public types of the integrators. Keep these names: every crate above codes against them.
//! The right-hand side's error and the band storage of an augmented Jacobian are
//! `undertow-core`'s ([`RhsError`], [`AugmentedLayout`], [`BandMatrix`]).

use crate::block::{BlockJacobian, BlockLayout};
use undertow_core::{AugmentedLayout, BandMatrix, RhsError};

/// A first-order system dy/dt = f(t, y).
pub trait OdeSystem {
    /// Number of state variables.
    fn dim(&self) -> usize;

    /// Writes f(t, y) into `dydt` (both of length [`OdeSystem::dim`]). Must not allocate.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError>;

    /// Which entries are kinematic (positions, orientations: their derivative is computed from the
    /// velocities). Semi-implicit Euler updates the other (dynamic) entries first, then these with
    /// the derivative evaluated at the new velocities. `None`: the system is not second order and
    /// semi-implicit Euler refuses it.
    fn kinematic_mask(&self) -> Option<&[bool]> {
        None
    }

    /// A human-readable name for state entry `index` (e.g. "tether umbilical, element 17, vz"),
    /// used when a run diverges.
    fn describe(&self, index: usize) -> String {
        format!("state[{index}]")
    }

    /// The band of the Jacobian df/dy as `(lower, upper)`: entry (i, j) may be non-zero only
    /// for `j - upper <= i <= j + lower`. The implicit scheme then estimates the Jacobian by
    /// finite differences with `lower + upper + 1` RHS evaluations (columns j, j + w, j + 2w...
    /// perturbed together) and factorizes it as a band matrix. `None` (the default): dense, `dim`
    /// evaluations per Jacobian, and refused (an `InvalidSettings` failure, before any
    /// allocation) above [`crate::implicit::MAX_NEWTON_MATRIX_BYTES`], 8192 states. A band narrower than the true one gives a wrong Jacobian (slow
    /// or failing Newton iterations), not a wrong solution.
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        None
    }

    /// The layout of an augmented Jacobian ([`OdeSystem::augmented_jacobian`]), or `None` (the
    /// default: the system has none). Called once, when an implicit scheme is set up.
    fn augmented_jacobian_layout(&self) -> Option<AugmentedLayout> {
        None
    }

    /// Writes the augmented Jacobian `K` at `(t, y)` into `jac` (band storage of the layout's
    /// size and band; zeros at the first call, afterwards what the last call wrote into it,
    /// not zeroed again: every entry that call may have made non-zero must be written or
    /// zeroed, its outside entries excepted, those are cleared), right after an evaluation of [`OdeSystem::rhs`] at the same
    /// `(t, y)`. `K`'s rows and columns are the states (at [`AugmentedLayout::states`]) and `m`
    /// auxiliary unknowns z (the rest): `[[A, B], [C, D]]` with `A = ∂f/∂y` and `B = ∂f/∂z` at
    /// fixed z, and `C = ∂R/∂y`, `D = ∂R/∂z` of the equations R(y, z) = 0 that define z inside
    /// the right-hand side (a system solved each evaluation, e.g. constraint forces). Then
    /// `df/dy = A − B D⁻¹ C` exactly, and the implicit scheme solves its Newton systems
    /// `(I − s df/dy) x = r` as `[[I − sA, −sB], [C, D]] (x, μ) = (r, 0)`: banded whenever K is,
    /// although df/dy is dense. `Ok(Some(e))`: written, with `e` RHS-sized evaluations spent
    /// (counted as RHS evaluations); `Ok(None)` (the default): not available at this state (the
    /// scheme falls back to finite differences for the rest of the run).
    fn augmented_jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _jac: &mut BandMatrix,
    ) -> Result<Option<u64>, RhsError> {
        Ok(None)
    }

    /// The block structure of the Jacobian ([`BlockLayout`]: band blocks with augmented
    /// Jacobians of their own, touching only a few dense unknowns), or `None` (the default).
    /// Used by the implicit scheme when there is no [`OdeSystem::augmented_jacobian_layout`];
    /// called once, when it is set up.
    fn block_jacobian_layout(&self) -> Option<BlockLayout> {
        None
    }

    /// Writes the block-structured Jacobian at `(t, y)` into `jac` (zeroed), right after an
    /// evaluation of [`OdeSystem::rhs`] there whose result is `f0`: each band block's augmented
    /// Jacobian ([`BlockJacobian::band_mut`]), the whole Jacobian's dense columns
    /// ([`BlockJacobian::set_dense_column`]) and the dense rows of the band blocks' columns
    /// that reach them ([`BlockJacobian::set_coupling_column`]). `Ok(Some(e))`: written, `e`
    /// RHS-sized evaluations spent; `Ok(None)` (the default): not available at this state (the
    /// scheme falls back to finite differences for the rest of the run).
    fn block_jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _f0: &[f64],
        _jac: &mut BlockJacobian,
    ) -> Result<Option<u64>, RhsError> {
        Ok(None)
    }
}

/// A time scheme and its settings. Plain data (serializable by the scene crate's own mirror).
#[derive(Debug, Clone, PartialEq)]
pub enum Method {
    /// Dormand–Prince 5(4), adaptive step, FSAL, PI step control, Hairer's error norm
    /// `sqrt(mean((err_i / (atol + rtol * max(|y_i|, |y_new_i|)))^2)) <= 1`, dense output.
    Dopri5(Dopri5Settings),
    /// Classic fourth-order Runge–Kutta with fixed step `h` \[s\].
    Rk4 {
        /// Step \[s\], > 0.
        h: f64,
    },
    /// Semi-implicit (symplectic) Euler with fixed step `h` \[s\]: dynamic entries first, then
    /// kinematic entries with the new velocities (as the Python Vehicle Simulator steps).
    SymplecticEuler {
        /// Step \[s\], > 0.
        h: f64,
    },
    /// L-stable, stiffly accurate ESDIRK (Kværnø's four-stage 3(2) by default, see
    /// [`ImplicitScheme`]), adaptive step, for stiff systems: simplified Newton iterations on a
    /// finite-difference Jacobian, banded if [`OdeSystem::jacobian_bandwidth`] says so, reused
    /// across steps while Newton converges fast.
    Implicit(ImplicitSettings),
}

/// Settings of the adaptive implicit (ESDIRK) scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct ImplicitSettings {
    /// Relative tolerance, > 0.
    pub rtol: f64,
    /// Absolute tolerance (state units), > 0.
    pub atol: f64,
    /// First step \[s\]; `None`: chosen automatically (Hairer's initial step heuristic).
    pub h_init: Option<f64>,
    /// Largest step \[s\]; `f64::INFINITY` for none.
    pub h_max: f64,
    /// Smallest step \[s\] before the run fails with [`FailureReason::StepSizeUnderflow`].
    pub h_min: f64,
    /// The tableau.
    pub scheme: ImplicitScheme,
    /// How each stage's Newton iteration takes its steps.
    pub newton: NewtonIteration,
}

impl ImplicitSettings {
    /// Tolerances with the defaults for the rest (automatic first step, no h_max, h_min 1e-12 s,
    /// [`ImplicitScheme::Esdirk32`]).
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h_init: None,
            h_max: f64::INFINITY,
            h_min: 1e-12,
            scheme: ImplicitScheme::Esdirk32,
            newton: NewtonIteration::Simplified,
        }
    }
}

/// The steps of the stages' Newton iterations in [`Method::Implicit`]. A scene file writes
/// `newton: Simplified`, `newton: Anderson`, `newton: Refreshed`, `newton: Predicted` or
/// `newton: PredictedOnce` in `Implicit(...)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum NewtonIteration {
    /// Simplified Newton: every iteration steps by `(I − hγJ)⁻¹` times the stage residual, with
    /// one Jacobian for all stages; Hairer's rate test rejects the step when an iteration does
    /// not contract.
    #[default]
    Simplified,
    /// Simplified Newton with Anderson acceleration of depth 1 from the second iteration on:
    /// the last two iterates are combined so that their Newton increments (weighted as the
    /// Newton norm) cancel, a secant step in the direction the iteration oscillates along. A
    /// stage whose second iteration would fail the rate test, but grows by less than 2x, gets
    /// that step instead of a rejection. It removes the sign-flipping increments of a
    /// Jacobian whose error in a soft direction exceeds the stiffness it scales
    /// (docs/performance.md, "Anderson acceleration"); two more state vectors.
    Anderson,
    /// Simplified Newton whose Jacobian is re-estimated at the stage's first iterate when the
    /// stage needs a second iteration (and the matrix refactorized), once per stage: the
    /// Jacobian of the step's start no longer describes a tether whose links turn during the
    /// step, the one at the first iterate does. One Jacobian and one factorization more per
    /// such stage; at large N it takes 2.7-3.4x fewer steps on smooth motion
    /// (docs/performance.md, "The Jacobian at the first iterate").
    Refreshed,
    /// Simplified Newton whose Jacobian is estimated at each stage's predictor (the stage's
    /// starting guess, extrapolated from the last steps) before the first increment, and the
    /// matrix factorized there: no Jacobian at the step's start. A stage that starts from the
    /// last one's value (the same abscissa) re-estimates it at its first iterate only if it
    /// needs a second iteration, as [`NewtonIteration::Refreshed`]. One Jacobian and one
    /// factorization per stage: on long tethers in smooth motion, where the step's start
    /// Jacobian sends the first increment far off, the steps stop growing with N (paper 5.1
    /// at N = 10 001 takes 1.4x N = 101's steps), but where the steps are short anyway (a
    /// tether's response to velocity jumps) its Jacobians cost more than they save
    /// (docs/performance.md, "Newton at large N").
    Predicted,
    /// As [`NewtonIteration::Predicted`] for the first implicit stage only (the one whose
    /// predictor is extrapolated from the last step): its Jacobian serves the step's later
    /// stages, each of which re-estimates it at its first iterate only if it needs a second
    /// iteration, as [`NewtonIteration::Refreshed`]. One Jacobian per step instead of one per
    /// new abscissa: on paper 5.1 in smooth motion 0.67-0.72x `Predicted`'s CPU at N = 3001
    /// and 10 001, with N = 10 001 at 1.5x N = 101's steps (docs/performance.md, "The
    /// Jacobian at the first predictor only").
    PredictedOnce,
}

/// The tableau of [`Method::Implicit`]: both are stiffly accurate, L-stable ESDIRKs with an
/// explicit first stage shared with the previous step (FSAL) and a filtered error estimate.
/// A scene file writes `scheme: Esdirk32` or `scheme: Esdirk43` in `Implicit(...)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ImplicitScheme {
    /// Kværnø's ESDIRK 3(2): 4 stages (3 implicit), γ ≈ 0.436, step control on the embedded
    /// second-order solution. Its estimate is pessimistic on smooth problems (global errors of
    /// about 2 tolerances on an oscillator period) and, for undamped stiff oscillations, stays
    /// large enough (0.07–0.3 per unit amplitude for hω in 3..30) that it resolves them rather
    /// than damp them, unless their amplitude is below the tolerance.
    #[default]
    Esdirk32,
    /// Kennedy & Carpenter's ARK4(3)6L\[2\]SA (implicit part): 6 stages (5 implicit), γ = 1/4,
    /// fourth order with an embedded third-order solution. Fewer steps, and less work for the
    /// same accuracy, on smooth problems and at tight tolerances; but its estimate is about the
    /// true local error (global errors of about 40 tolerances on an oscillator period), and for
    /// undamped stiff oscillations with hω in 3..30 it is 4–30 times smaller than the 3(2)
    /// one, so at equal tolerance it damps oscillations the 3(2) pair resolves.
    Esdirk43,
}

/// Tolerances and step bounds of an adaptive scheme: the one definition, validated once
/// ([`Tolerances::validate`]) when an [`crate::Integrator`] is made. They are DOPRI5's whole
/// settings ([`Dopri5Settings`]) and part of [`ImplicitSettings`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, > 0.
    pub rtol: f64,
    /// Absolute tolerance (state units), > 0.
    pub atol: f64,
    /// First step \[s\]; `None`: chosen automatically (Hairer's initial step heuristic).
    pub h_init: Option<f64>,
    /// Largest step \[s\]; `f64::INFINITY` for none.
    pub h_max: f64,
    /// Smallest step \[s\] before the run fails with [`FailureReason::StepSizeUnderflow`].
    pub h_min: f64,
}

impl Tolerances {
    /// Tolerances with the defaults for the rest (automatic first step, no h_max, h_min 1e-12 s).
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h_init: None,
            h_max: f64::INFINITY,
            h_min: 1e-12,
        }
    }

    /// Positive finite tolerances, a positive finite first step if given, `h_max > 0`,
    /// `0 <= h_min <= h_max`; the error says which value breaks which rule.
    pub fn validate(&self) -> Result<(), ToleranceError> {
        if !(self.rtol > 0.0 && self.rtol.is_finite()) {
            return Err(ToleranceError::Rtol(self.rtol));
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return Err(ToleranceError::Atol(self.atol));
        }
        if let Some(h) = self.h_init {
            if !(h > 0.0 && h.is_finite()) {
                return Err(ToleranceError::HInit(h));
            }
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return Err(ToleranceError::HMax(self.h_max));
        }
        if !(self.h_min >= 0.0 && self.h_min.is_finite() && self.h_min <= self.h_max) {
            return Err(ToleranceError::HMin {
                h_min: self.h_min,
                h_max: self.h_max,
            });
        }
        Ok(())
    }
}

/// A [`Tolerances`] value that breaks its rule (the value, and the rule).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ToleranceError {
    /// The relative tolerance.
    #[error("rtol = {0} must be finite and > 0")]
    Rtol(f64),
    /// The absolute tolerance.
    #[error("atol = {0} must be finite and > 0")]
    Atol(f64),
    /// The first step \[s\].
    #[error("h_init = {0} s must be finite and > 0")]
    HInit(f64),
    /// The largest step \[s\].
    #[error("h_max = {0} s must be > 0")]
    HMax(f64),
    /// The smallest step \[s\] (against the largest).
    #[error("h_min = {h_min} s must be finite, >= 0 and <= h_max = {h_max} s")]
    HMin {
        /// The smallest step \[s\].
        h_min: f64,
        /// The largest step \[s\].
        h_max: f64,
    },
}

/// Settings of the adaptive Dormand–Prince scheme: its tolerances and step bounds.
pub type Dopri5Settings = Tolerances;

impl ImplicitSettings {
    /// The tolerances and step bounds of these settings.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            rtol: self.rtol,
            atol: self.atol,
            h_init: self.h_init,
            h_max: self.h_max,
            h_min: self.h_min,
        }
    }
}

/// The time span of a run and the instants it must respect.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Start time \[s\].
    pub t0: f64,
    /// End time \[s\], > t0. The run ends exactly here.
    pub t_end: f64,
    /// Instants \[s\] where the system's inputs are discontinuous: a step never crosses one (it
    /// ends exactly on it and the next starts fresh: no FSAL reuse across it). Any order; values
    /// outside (t0, t_end) are ignored.
    pub breakpoints: Vec<f64>,
    /// Instants \[s\] at which [`Observer::output`] is called, increasing, within [t0, t_end].
    /// Adaptive schemes serve them by dense output (no step clipping), fixed-step schemes by
    /// shortening the step that would cross one.
    pub outputs: Vec<f64>,
}

/// Whether the run goes on after an observer call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// End the run now (not a failure): `integrate` returns `Ok` with the stats so far.
    Stop,
}

/// Receives the solution while a run goes on.
pub trait Observer {
    /// Called after every accepted step with the new time and state.
    fn accepted_step(&mut self, _t: f64, _y: &[f64]) -> Flow {
        Flow::Continue
    }
    /// Called at each instant of [`Span::outputs`] (including t0 if listed) with the state there.
    fn output(&mut self, t: f64, y: &[f64]) -> Flow;
}

/// Counters of one run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (error too large, a non-finite trial state, or, for the implicit scheme,
    /// Newton iterations that did not converge).
    pub rejected: u64,
    /// Right-hand-side evaluations (including those for dense output, if any).
    pub rhs_evals: u64,
    /// Jacobian evaluations (implicit schemes only).
    pub jacobian_evals: u64,
    /// Matrix factorizations (implicit schemes only).
    pub factorizations: u64,
    /// Rejected steps whose Newton iterations did not converge (implicit schemes only; also
    /// counted in `rejected`).
    pub newton_failures: u64,
    /// Solves with a factorized Newton matrix (implicit schemes only): one per Newton
    /// iteration and one per error estimate (its filter).
    pub linear_solves: u64,
    /// The RHS evaluations (of `rhs_evals`) spent in Jacobian estimates, including the
    /// closed-form Jacobians' own (implicit schemes only).
    pub jacobian_rhs_evals: u64,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq)]
pub enum FailureReason {
    /// The adaptive step fell below `h_min` (or below the resolution of t).
    StepSizeUnderflow {
        /// The step that was asked for \[s\].
        h: f64,
        /// The state entry with the largest weighted error in the last rejected trial (for the
        /// implicit scheme after a Newton failure: the largest weighted Newton increment);
        /// `None` if no trial was rejected for its error.
        index: Option<usize>,
        /// [`OdeSystem::describe`] of that entry (empty without one).
        what: String,
    },
    /// The state became NaN or infinite at an accepted step (fixed-step schemes) or in every trial.
    NonFinite {
        /// Index of the first non-finite entry.
        index: usize,
        /// [`OdeSystem::describe`] of that entry.
        what: String,
    },
    /// The right-hand side returned an error.
    Rhs(RhsError),
    /// The settings are invalid (e.g. h <= 0, rtol <= 0, a kinematic mask missing for
    /// semi-implicit Euler, t_end <= t0).
    InvalidSettings(String),
}

/// A failed run: where and when, and the counters up to then.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Time of failure \[s\] (start of the step that failed).
    pub t: f64,
    /// What went wrong.
    pub reason: FailureReason,
    /// Counters up to the failure.
    pub stats: Stats,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.reason {
            FailureReason::StepSizeUnderflow { h, index, what } => {
                write!(
                    f,
                    "step size underflow at t = {:.6} s (h = {h:.3e} s)",
                    self.t
                )?;
                if index.is_some() {
                    write!(f, " in {what}")?;
                }
                Ok(())
            }
            FailureReason::NonFinite { what, .. } => {
                write!(f, "state became non-finite at t = {:.6} s: {what}", self.t)
            }
            FailureReason::Rhs(e) => write!(f, "at t = {:.6} s: {e}", self.t),
            FailureReason::InvalidSettings(s) => write!(f, "invalid solver settings: {s}"),
        }
    }
}

impl std::error::Error for Failure {}
