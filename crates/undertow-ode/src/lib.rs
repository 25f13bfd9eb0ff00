//! Time integrators for undertow: Dormand–Prince 5(4) with adaptive step, classic RK4,
//! semi-implicit (symplectic) Euler and adaptive L-stable ESDIRKs for stiff systems, over one
//! small system trait.
//!
//! The problem (an [`OdeSystem`]), the scheme and its settings (a [`Method`]) and the run's
//! outcome ([`Stats`] or [`Failure`]) are separate types; [`integrate`] runs any of them. An
//! [`Integrator`] is a run in progress, warm across [`Integrator::advance_to`] calls (step size,
//! step controller, first-same-as-last stage, Newton matrix), so that a caller advances in
//! intervals; an input change between them is declared with [`Integrator::discontinuity`], a
//! breakpoint (one RHS evaluation on its right), not a fresh start. Landing on a target is
//! either exact or by dense output ([`Landing`]). [`integrate`] is one `advance_to` of a new
//! integrator, and DOPRI5 and the ESDIRKs share one adaptive driver (the step loop, clipping,
//! outputs, breakpoints, failure reports), as the fixed-step schemes share theirs. After
//! set-up (work vectors, a sorted copy of the breakpoints) no scheme allocates: the step loop
//! only reads and writes slices allocated once.
//!
//! # Schemes
//!
//! * **[`Method::Dopri5`]**: Dormand–Prince 5(4) as in Hairer & Wanner's `dopri5.f`. Seven
//!   stages, the last evaluated at the new state and reused as the first of the next step
//!   (FSAL: 6 RHS evaluations per step), propagating the fifth-order solution. The embedded
//!   fourth-order solution gives the error estimate `err_i = h Σ_j e_j k_j,i`, measured in
//!   Hairer's norm
//!
//!   `‖err‖ = sqrt( (1/n) Σ_i ( err_i / (atol + rtol · max(|y_i|, |y_new,i|)) )² )`;
//!
//!   a step is accepted if `‖err‖ <= 1`. Step control is Hairer's PI (Lund) controller:
//!   `fac = clamp(‖err‖^EXPO1 / ‖err_prev‖^BETA / SAFETY, 1/FAC_MAX, 1/FAC_MIN)`,
//!   `h_new = h / fac`, with `BETA = 0.04`, `EXPO1 = 0.2 − 0.75 BETA = 0.17`, `SAFETY = 0.9`,
//!   `FAC_MIN = 0.2`, `FAC_MAX = 10`, `‖err_prev‖ >= 1e-4` (constants in [`controller`]). After a
//!   rejection `h_new = h / min(1/FAC_MIN, ‖err‖^EXPO1 / SAFETY)` and the following accepted
//!   step may not grow. A trial with a non-finite state or error is rejected and `h` shrinks by
//!   `FAC_MIN`; the run fails only when the step falls below `h_min` (or below the resolution
//!   of t): [`FailureReason::NonFinite`] if the last trial was not finite, else
//!   [`FailureReason::StepSizeUnderflow`]. Without `h_init`, the first step comes from Hairer's
//!   heuristic (one extra RHS evaluation: an explicit Euler probe estimating `y''`).
//!   Output instants are served by Shampine's fourth-order dense output (`contd5`), built from
//!   the stages already computed: **dense output costs no RHS evaluation** and does not shorten
//!   steps.
//! * **[`Method::Rk4`]**: classic fourth-order Runge–Kutta, fixed step `h`, 4 RHS evaluations
//!   per step.
//! * **[`Method::SymplecticEuler`]**: semi-implicit Euler, fixed step `h`, 2 RHS evaluations per
//!   step: the dynamic entries (`kinematic_mask` false) advance with `f(t, y)`, then the
//!   kinematic entries with `f(t, y*)` at the new velocities. First order, symplectic.
//! * **[`Method::Implicit`]**: a stiffly accurate, L-stable ESDIRK ([`ImplicitScheme`]): by
//!   default Kværnø's 3(2), four stages (the first explicit and shared with the previous step:
//!   FSAL), three implicit stages with one diagonal `γ ≈ 0.4359`, so one iteration matrix
//!   `I − hγJ` serves all of them; or Kennedy & Carpenter's 4(3) (six stages, γ = 1/4). The
//!   embedded solution gives the error estimate `h Σ (b_j − b̂_j) k_j`, filtered as
//!   `(I − hγJ)⁻¹ (…)` (Shampine's and RADAU5's filter) so that stiff components (where the
//!   embedded scheme is not L-stable) do not force tiny steps, measured in the same Hairer norm
//!   as DOPRI5; step ratio `clamp(0.9 ‖err‖^(−1/(p̂+1)), 0.2, 5)` (p̂ the embedded order), no
//!   growth after a rejection, and the step is kept when growth would be below 1.2 (no
//!   refactorization). Each stage is solved by simplified Newton iterations (Hairer's
//!   convergence control: rate θ, stop when `θ/(1−θ) ‖Δz‖ <= 0.03`, at most 7 iterations,
//!   abandoned early when the rate cannot reach the tolerance). The Jacobian is estimated by
//!   forward differences at the start of a step: banded if [`OdeSystem::jacobian_bandwidth`]
//!   gives `(lower, upper)`, with columns `j, j+w, j+2w, …` (`w = lower + upper + 1`) perturbed
//!   together, so it costs `w` RHS evaluations (plus one at the base point when the FSAL
//!   derivative cannot serve); dense (`dim` evaluations) otherwise. A Newton matrix (the
//!   Jacobian and its LU factors) above 1 GiB, 8192 dense states, is refused with an
//!   [`FailureReason::InvalidSettings`] naming the size and the memory it would need, rather
//!   than allocated (an allocation that fails aborts the process). **The declared band is
//!   checked** by the first Jacobian of a run (columns `3w` apart, `min(3w, dim)` evaluations):
//!   entries up to `w` outside it widen it (once, with a re-allocation), since a band that
//!   misses entries does not give a wrong solution but ruins Newton's convergence (a tether
//!   declaring (9, 11) for its (11, 5) ran 100 times slower). [`measure_jacobian_band`] gives a
//!   system's band at a state, for tests of a declaration. The Jacobian is kept across steps
//!   while every stage converges at a rate below 0.1, re-estimated after slow convergence,
//!   after a breakpoint, and before a Newton failure is blamed on the step size (then h
//!   halves, and the steps stay below 0.7 of the failed one, a bound relaxed by 5 % per
//!   accepted step). Band systems are factorized by an LU with partial pivoting within the band
//!   (LAPACK `gbtrf` storage), dense ones by a dense LU. **Second-order band systems** (a
//!   [`OdeSystem::kinematic_mask`] whose kinematic rows of the Jacobian hold one entry each, in
//!   a velocity's column: `x' = c v`) are solved in reduced form, on the dynamic entries only
//!   (`I − hγ J_vv − (hγ)² J_vx C`, the Schur complement of the kinematic block: exact), about
//!   ten times cheaper to factorize for a point-mass chain; a later Jacobian that breaks the
//!   structure switches back to the full band. Outputs are served by cubic Hermite
//!   interpolation of the step (third order, from the FSAL derivatives: no extra evaluation).
//!   Constants in [`implicit`]; a Newton failure counts as a rejected step. A system whose
//!   RHS solves for auxiliary unknowns (constraint forces) can instead give an **augmented
//!   Jacobian** ([`OdeSystem::augmented_jacobian`]): with those unknowns in the matrix, a
//!   Jacobian that is dense in the states alone becomes banded, and the Newton systems are
//!   solved exactly by one band LU of the augmented matrix (reduced, with a kinematic mask, to
//!   its dynamic and auxiliary unknowns as above).
//!
//! A run whose step falls below `h_min` fails with [`FailureReason::StepSizeUnderflow`],
//! naming the state entry ([`OdeSystem::describe`]) with the largest weighted error in the last
//! rejected trial (the last accepted step if the steps shrank without a rejection; for the
//! implicit scheme after a Newton failure, the largest weighted Newton increment).
//!
//! # Breakpoints, outputs, the end of the span
//!
//! No step crosses a breakpoint of [`Span::breakpoints`]: the step that would is clipped to end
//! exactly on it (bitwise), and the step after it starts with a fresh RHS evaluation. Stages
//! that fall on the breakpoint are evaluated one ulp inside their step (`f64::next_down` before,
//! `f64::next_up` after), so that `f` sees its value on the step's side of the jump whether the
//! system switches with `t < tb` or `t <= tb`. DOPRI5 stretches a step by up to 1 % (within
//! `h_max`) to land on a breakpoint or t_end rather than leave a sliver, and after landing
//! resumes with the step proposed before clipping when the error allows it. Fixed-step schemes
//! also shorten the step that would cross an output instant (outputs are states of the scheme),
//! then resume the nominal `h` from there. Every run ends exactly on `t_end`.
//!
//! After each accepted step [`Observer::accepted_step`] is called, then [`Observer::output`] for
//! every output instant in `(t_old, t_new]` (and at `t0` if listed, before the first step).
//!
//! # Counters
//!
//! [`Stats::rhs_evals`] counts every call of [`OdeSystem::rhs`], including the initial-step
//! probe, the fresh evaluations after breakpoints and, for the implicit scheme, Newton
//! iterations and difference Jacobians; [`Stats::rejected`] counts error rejections,
//! non-finite trials and Newton failures (these also in [`Stats::newton_failures`]);
//! [`Stats::jacobian_evals`] and [`Stats::factorizations`] count difference Jacobians and LU
//! factorizations.
#![warn(missing_docs)]

mod adaptive;
mod api;
mod band_lu;
mod block;
mod block_sparse;
mod dense_lu;
mod dopri5;
mod driver;
mod esdirk;
mod euler;
mod fixed_step;
mod integrator;
mod jacobian;
mod norm;
mod rk4;
mod schedule;
mod second_order;

pub use api::*;
pub use band_lu::{BandLu, Singular};
pub use block::{BandBlock, BlockJacobian, BlockLayout, SchurSolve, DENSE_SCHUR_MAX};
pub use dense_lu::{DenseLu, DenseMatrix};
pub use driver::Landing;
pub use integrator::Integrator;
pub use jacobian::measure_jacobian_band;

/// The constants of the DOPRI5 PI step-size controller (Hairer & Wanner, `dopri5.f`).
pub mod controller {
    pub use crate::dopri5::{BETA, EXPO1, FAC_MAX, FAC_MIN, SAFETY};
}

/// The constants of the implicit (ESDIRK) scheme's Newton iterations and step controller.
pub mod implicit {
    pub use crate::esdirk::{
        EXTRAPOLATE_MAX, FAC_MAX, FAC_MIN, JACOBIAN_REUSE_RATE, KEEP_STEP_BELOW, NEWTON_CAP_RELAX,
        NEWTON_FAILURE_CAP, NEWTON_FAILURE_SHRINK, NEWTON_KAPPA, NEWTON_MAX_ITERS, SAFETY,
    };
    pub use crate::jacobian::{newton_matrix_bytes, NewtonMatrix, MAX_NEWTON_MATRIX_BYTES};
}

use schedule::Schedule;

/// Integrates `sys` from `span.t0` to `span.t_end` with `method`: one
/// [`Integrator::advance_to`] landing exactly on `t_end`.
///
/// `y` holds y(t0) on entry and, on return, y(t_end), or the state last handed to the observer
/// if it returned [`Flow::Stop`] (the state at that output instant or accepted step). On
/// failure `y` holds the last accepted state (at [`Failure::t`]).
///
/// Settings are checked before anything else ([`FailureReason::InvalidSettings`]): positive
/// finite steps and tolerances, `t_end > t0`, output instants increasing within `[t0, t_end]`,
/// `y.len() == sys.dim()`, a kinematic mask of the right length for semi-implicit Euler.
/// A non-finite initial state is a [`FailureReason::NonFinite`] at t0.
pub fn integrate<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
    sys: &mut S,
    method: &Method,
    span: &Span,
    y: &mut [f64],
    obs: &mut O,
) -> Result<Stats, Failure> {
    integrator::check_problem(sys, span.t0, y)?;
    let sched = Schedule::new(span)?;
    run_once(
        sys,
        Integrator::with_schedule(sys, method, sched, y)?,
        span,
        y,
        obs,
    )
}

/// Dormand–Prince's fifth-order solution with a **fixed** step `h` \[s\] (no error control, no
/// FSAL: 7 RHS evaluations per step), with the fixed-step handling of breakpoints and outputs.
/// Meant for convergence studies (its observed order is 5); use [`Method::Dopri5`] otherwise.
pub fn dopri5_fixed<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
    sys: &mut S,
    h: f64,
    span: &Span,
    y: &mut [f64],
    obs: &mut O,
) -> Result<Stats, Failure> {
    integrator::check_problem(sys, span.t0, y)?;
    let sched = Schedule::new(span)?;
    run_once(
        sys,
        Integrator::dopri5_fixed(sys, h, sched, y)?,
        span,
        y,
        obs,
    )
}

/// Kværnø's ESDIRK 3(2) third-order solution with a **fixed** step `h` \[s\]: a fresh
/// finite-difference Jacobian (banded if the system says so) and factorization every step, Newton
/// iterations converged far below the truncation error. Meant for convergence studies (its
/// observed order is 3); use [`Method::Implicit`] otherwise. A Newton failure is reported as a
/// [`FailureReason::Rhs`] naming the step.
pub fn esdirk_fixed<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
    sys: &mut S,
    h: f64,
    span: &Span,
    y: &mut [f64],
    obs: &mut O,
) -> Result<Stats, Failure> {
    integrator::check_problem(sys, span.t0, y)?;
    let sched = Schedule::new(span)?;
    run_once(
        sys,
        Integrator::esdirk_fixed(sys, h, sched, y)?,
        span,
        y,
        obs,
    )
}

/// Runs `it` to `span.t_end` exactly and hands the state it ended on to `y`.
fn run_once<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
    sys: &mut S,
    mut it: Integrator,
    span: &Span,
    y: &mut [f64],
    obs: &mut O,
) -> Result<Stats, Failure> {
    let r = it.advance_to(sys, span.t_end, Landing::Exact, obs);
    y.copy_from_slice(it.y());
    r.map(|_| it.stats())
}
