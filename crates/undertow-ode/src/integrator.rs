//! The stepping integrator: one object per run that keeps its state across calls, so that a
//! caller (a simulator, a controller's loop) advances in intervals and changes inputs between
//! them without starting again. [`crate::integrate`] is one call of it.

use crate::api::{Failure, Flow, Method, Observer, OdeSystem, Span, Stats};
use crate::dopri5::{Dopri5, Dopri5Fixed};
use crate::driver::{AdaptiveDriver, Landing};
use crate::esdirk::{Esdirk, EsdirkFixed};
use crate::euler::SymplecticEuler;
use crate::fixed_step::FixedDriver;
use crate::norm::first_non_finite;
use crate::rk4::Rk4;
use crate::schedule::{invalid, Schedule};
use crate::{FailureReason, ImplicitScheme};

// Boxed or not, a run holds one engine: the size difference of the variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone)]
enum Engine {
    Dopri5(AdaptiveDriver<Dopri5>),
    Implicit(AdaptiveDriver<Esdirk>),
    Rk4(FixedDriver<Rk4>),
    Euler(FixedDriver<SymplecticEuler>),
    Dopri5Fixed(FixedDriver<Dopri5Fixed>),
    EsdirkFixed(FixedDriver<EsdirkFixed>),
}

macro_rules! each {
    ($engine:expr, $d:ident => $body:expr) => {
        match $engine {
            Engine::Dopri5($d) => $body,
            Engine::Implicit($d) => $body,
            Engine::Rk4($d) => $body,
            Engine::Euler($d) => $body,
            Engine::Dopri5Fixed($d) => $body,
            Engine::EsdirkFixed($d) => $body,
        }
    };
}

/// A run in progress: the scheme, its settings (validated once, at [`Integrator::new`]), the
/// time and state, and the scheme's memory (step size, step controller, first-same-as-last
/// stage, the implicit scheme's Newton matrix), kept warm across
/// [`Integrator::advance_to`] calls. Allocates at `new` only.
///
/// An input change of the system between calls is declared with
/// [`Integrator::discontinuity`]: a breakpoint, not a fresh start (one RHS evaluation on the
/// right of it; the step controller's memory survives, and the step size too unless the jump
/// calls for a shorter first step). `Clone` gives a snapshot from which a run replays bit for
/// bit.
#[derive(Clone)]
pub struct Integrator {
    engine: Engine,
}

impl Integrator {
    /// An integrator for `sys` with `method` from (t0 \[s\], y0). Checks the settings
    /// ([`FailureReason::InvalidSettings`]: positive finite steps and tolerances, `y0` of the
    /// system's size, a kinematic mask for semi-implicit Euler, a Newton matrix within
    /// [`crate::implicit::MAX_NEWTON_MATRIX_BYTES`]) and that `y0` is finite
    /// ([`FailureReason::NonFinite`]).
    pub fn new<S: OdeSystem + ?Sized>(
        sys: &S,
        method: &Method,
        t0: f64,
        y0: &[f64],
    ) -> Result<Self, Failure> {
        Self::with_schedule(sys, method, Schedule::open(t0, &[], &[])?, y0)
    }

    /// As [`Integrator::new`], with the system's breakpoints \[s\] (instants where f jumps, any
    /// order: no step crosses one) and output instants \[s\] (increasing, served to the
    /// observer of [`Integrator::advance_to`]).
    pub fn with_instants<S: OdeSystem + ?Sized>(
        sys: &S,
        method: &Method,
        t0: f64,
        y0: &[f64],
        breakpoints: &[f64],
        outputs: &[f64],
    ) -> Result<Self, Failure> {
        Self::with_schedule(sys, method, Schedule::open(t0, breakpoints, outputs)?, y0)
    }

    /// An integrator for a run over `span` from `y0`, read in intervals as the caller likes
    /// (`span.outputs` are not served: the caller reads the state at its own targets). It takes
    /// the steps [`crate::integrate`] takes over the span: its breakpoints and its end are never
    /// crossed, so the last step ends on `span.t_end` however the intervals fall.
    pub fn for_span<S: OdeSystem + ?Sized>(
        sys: &S,
        method: &Method,
        span: &Span,
        y0: &[f64],
    ) -> Result<Self, Failure> {
        let bare = Span {
            outputs: Vec::new(),
            ..span.clone()
        };
        Self::with_schedule(sys, method, Schedule::new(&bare)?, y0)
    }

    pub(crate) fn with_schedule<S: OdeSystem + ?Sized>(
        sys: &S,
        method: &Method,
        sched: Schedule,
        y0: &[f64],
    ) -> Result<Self, Failure> {
        let t0 = sched.t0;
        check_problem(sys, t0, y0)?;
        let n = y0.len();
        let engine = match method {
            Method::Dopri5(tol) => {
                tol.validate().map_err(|m| invalid(t0, m))?;
                Engine::Dopri5(AdaptiveDriver::new(Dopri5::new(n), *tol, sched, t0, y0))
            }
            Method::Implicit(set) => {
                let tol = set.tolerances();
                tol.validate().map_err(|m| invalid(t0, m))?;
                let scheme = Esdirk::new(
                    n,
                    set.scheme,
                    set.newton,
                    sys.jacobian_bandwidth(),
                    sys.kinematic_mask(),
                    sys.augmented_jacobian_layout(),
                    sys.block_jacobian_layout(),
                )
                .map_err(|m| invalid(t0, m))?;
                Engine::Implicit(AdaptiveDriver::new(scheme, tol, sched, t0, y0))
            }
            Method::Rk4 { h } => Engine::Rk4(FixedDriver::new(Rk4::new(n), *h, sched, t0, y0)?),
            Method::SymplecticEuler { h } => {
                let scheme = match sys.kinematic_mask() {
                    None => {
                        return Err(invalid(
                            t0,
                            "semi-implicit Euler needs a kinematic mask (the system gave none)"
                                .to_string(),
                        ))
                    }
                    Some(mask) => SymplecticEuler::new(mask, n).ok_or_else(|| {
                        invalid(
                            t0,
                            format!("kinematic mask has {} entries for {n} states", mask.len()),
                        )
                    })?,
                };
                Engine::Euler(FixedDriver::new(scheme, *h, sched, t0, y0)?)
            }
        };
        Ok(Self { engine })
    }

    /// Dormand–Prince's fifth-order solution with a fixed step (see [`crate::dopri5_fixed`]).
    pub(crate) fn dopri5_fixed<S: OdeSystem + ?Sized>(
        sys: &S,
        h: f64,
        sched: Schedule,
        y0: &[f64],
    ) -> Result<Self, Failure> {
        let t0 = sched.t0;
        check_problem(sys, t0, y0)?;
        let scheme = Dopri5Fixed::new(y0.len());
        let engine = Engine::Dopri5Fixed(FixedDriver::new(scheme, h, sched, t0, y0)?);
        Ok(Self { engine })
    }

    /// Kværnø's ESDIRK 3(2) with a fixed step (see [`crate::esdirk_fixed`]).
    pub(crate) fn esdirk_fixed<S: OdeSystem + ?Sized>(
        sys: &S,
        h: f64,
        sched: Schedule,
        y0: &[f64],
    ) -> Result<Self, Failure> {
        let t0 = sched.t0;
        check_problem(sys, t0, y0)?;
        let scheme = EsdirkFixed::new(
            y0.len(),
            sys.jacobian_bandwidth(),
            sys.kinematic_mask(),
            ImplicitScheme::Esdirk32,
            sys.augmented_jacobian_layout(),
        )
        .map_err(|s| invalid(t0, s))?;
        let driver = FixedDriver::new(scheme, h, sched, t0, y0)?;
        Ok(Self {
            engine: Engine::EsdirkFixed(driver),
        })
    }

    /// Integrates until `target` \[s\] (at or after [`Integrator::t`]), calling the observer
    /// after every accepted step and at every pending output instant up to `target`.
    /// Adaptive schemes end as `landing` says (exactly on `target`, or past it with the
    /// state at `target` interpolated by the dense output); fixed-step schemes always land on
    /// it. `Ok(Flow::Stop)` if the observer stopped the run (the state is then the one last
    /// handed to it). On failure the state is the last accepted one, at [`Failure::t`].
    pub fn advance_to<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
        &mut self,
        sys: &mut S,
        target: f64,
        landing: Landing,
        obs: &mut O,
    ) -> Result<Flow, Failure> {
        if target.is_nan() || target < self.t() {
            return Err(invalid(
                self.t(),
                format!(
                    "target t = {target} s lies before the integrator's t = {} s",
                    self.t()
                ),
            ));
        }
        match &mut self.engine {
            Engine::Dopri5(d) => d.advance_to(sys, target, landing, obs),
            Engine::Implicit(d) => d.advance_to(sys, target, landing, obs),
            Engine::Rk4(d) => d.advance_to(sys, target, obs),
            Engine::Euler(d) => d.advance_to(sys, target, obs),
            Engine::Dopri5Fixed(d) => d.advance_to(sys, target, obs),
            Engine::EsdirkFixed(d) => d.advance_to(sys, target, obs),
        }
    }

    /// The system's right-hand side is discontinuous at [`Integrator::t`] from now on (an input
    /// changed there): the next step starts with a fresh stage derivative on the right of it
    /// (one RHS evaluation), keeping the step controller's memory. After an exact landing that
    /// is not a scheduled breakpoint, DOPRI5 sizes the first step by the jump: the weighted norm of `f(t+) − f(t−)` against
    /// that of the last jump scales the error of the first trial after it (`err (J / J_last)
    /// (h / h_last)^5`), and the step is shrunk (never grown, by at most 5x) when that exceeds
    /// 0.5; otherwise, and for the other schemes, the step size is kept. After an interpolated
    /// landing the interpolated state becomes the scheme's state (the work past it is
    /// discarded). Calling it twice at one instant costs nothing more.
    pub fn discontinuity(&mut self) {
        each!(&mut self.engine, d => d.discontinuity())
    }

    /// Replaces the breakpoints after [`Integrator::t`] with `breakpoints` \[s\] (any order;
    /// those at or before `t`, or past the run's end, are ignored; after an interpolated
    /// landing without [`Integrator::discontinuity`], `t` is the end of the step taken past it): the instants where the
    /// system's right-hand side will jump, as an input set at `t` has made them (a commanded
    /// winch drum coiling or releasing a link). No step crosses them, exactly as with those
    /// given at set-up. Allocates only when the list outgrows what it held.
    pub fn set_breakpoints_after(&mut self, breakpoints: &[f64]) {
        each!(&mut self.engine, d => d.replace_breakpoints(breakpoints))
    }

    /// The breakpoints \[s\] still ahead (increasing): no step crosses them.
    pub fn pending_breakpoints(&self) -> &[f64] {
        each!(&self.engine, d => d.schedule().pending_breakpoints())
    }

    /// Replaces time and state (a reset, or a state restored from elsewhere); the next step
    /// starts with a fresh stage derivative, keeping the step size and controller memory. To
    /// replay a run bit for bit, restore a clone of the whole integrator instead.
    pub fn set_state(&mut self, t: f64, y: &[f64]) {
        each!(&mut self.engine, d => d.set_state(t, y))
    }

    /// The current time \[s\].
    pub fn t(&self) -> f64 {
        each!(&self.engine, d => d.t())
    }

    /// The state at [`Integrator::t`].
    pub fn y(&self) -> &[f64] {
        each!(&self.engine, d => d.y())
    }

    /// Counters since the integrator was made.
    pub fn stats(&self) -> Stats {
        each!(&self.engine, d => d.stats())
    }

    /// The step the scheme will try next \[s\] (the fixed step for fixed-step schemes; 0 for an
    /// adaptive scheme before its first step).
    pub fn step_size(&self) -> f64 {
        each!(&self.engine, d => d.step_size())
    }
}

/// Checks that the state fits the system and is finite.
pub(crate) fn check_problem<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    y: &[f64],
) -> Result<(), Failure> {
    if y.len() != sys.dim() {
        return Err(invalid(
            t0,
            format!("state has {} entries, the system {}", y.len(), sys.dim()),
        ));
    }
    if let Some(index) = first_non_finite(y) {
        return Err(Failure {
            t: t0,
            reason: FailureReason::NonFinite {
                index,
                what: sys.describe(index),
            },
            stats: Stats::default(),
        });
    }
    Ok(())
}
