//! The one adaptive driver, shared by DOPRI5 and the ESDIRKs: the step loop that clips steps to
//! breakpoints and to the caller's target, serves outputs by the scheme's dense output, lands on
//! or interpolates at the target, restarts the stage derivative at a discontinuity, and reports
//! a failure with where and when. A scheme ([`AdaptiveScheme`]) brings its stages, its error
//! estimate, its step controller, its interpolant and what it remembers for a failure report.
//!
//! The driver is warm across calls: [`AdaptiveDriver::advance_to`] may be called again and again
//! with later targets, and the step size, the first-same-as-last stage and the scheme's memory
//! (the PI controller's last error, the ESDIRK's Newton matrix) carry over. A discontinuity of f
//! at the current time ([`AdaptiveDriver::discontinuity`]) only re-evaluates the stage
//! derivative on the right of it (one RHS evaluation): the controller's memory survives it, and
//! so does the step size unless the size of the jump, against the last jump and the error of
//! the first trial after it ([`JumpTrial`]), calls for a shorter first step.

use crate::api::{Failure, FailureReason, Flow, Observer, OdeSystem, Stats, Tolerances};
use crate::schedule::Schedule;
use undertow_core::RhsError;

/// One trial step: from `t` over `h`; stages at the step's end are evaluated at `t_last` (one
/// ulp before a breakpoint the step ends on).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Trial {
    pub t: f64,
    pub h: f64,
    pub t_last: f64,
}

/// The scheme's verdict on a trial, with the step it proposes next \[s\] (before `h_max`).
pub(crate) enum Attempt {
    Accepted(f64),
    Rejected(f64),
}

/// What an adaptive scheme brings to the driver.
pub(crate) trait AdaptiveScheme: Clone {
    /// Evaluates the first stage derivative f(t, y0) and returns the first step (`h_init`
    /// within `h_max`, or Hairer's heuristic).
    fn start<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tol: &Tolerances,
        t: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<f64, RhsError>;

    /// Computes the trial step from `y0` and judges it by its error estimate.
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tol: &Tolerances,
        step: Trial,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<Attempt, RhsError>;

    /// Takes the accepted trial: swaps the new state into `y0`, keeping the start of the step for
    /// the interpolant (prepared when `dense`), the last stage as the next first one (FSAL).
    fn accept(&mut self, y0: &mut Vec<f64>, h: f64, dense: bool);

    /// The state at fraction `theta` of the last accepted step of length `h` that ended on
    /// `y_new`, into `out`.
    fn interpolate(&mut self, theta: f64, h: f64, y_new: &[f64], out: &mut [f64]);

    /// f may jump at `t`: the first stage derivative is evaluated again on its right (and the
    /// Jacobian renewed when `jacobian_jumps`).
    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y0: &[f64],
        jacobian_jumps: bool,
        stats: &mut Stats,
    ) -> Result<(), RhsError>;

    /// f jumps at `t` (an input changed): like [`AdaptiveScheme::restart`], and returns the
    /// weighted RMS norm \[1/s\] of the jump of the first stage derivative, `f(t+) - f(t-)`
    /// weighted by `atol + rtol |y|`, if the scheme holds `f(t-)` (its first-same-as-last
    /// stage). The default: a plain restart, no norm.
    fn restart_after_jump<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y0: &[f64],
        _tol: &Tolerances,
        stats: &mut Stats,
    ) -> Result<Option<f64>, RhsError> {
        self.restart(sys, t, y0, false, stats)?;
        Ok(None)
    }

    /// The weighted error norm of the last trial and the power of its step it scales with
    /// (5 for DOPRI5's fourth-order estimate), if the scheme judges by one such norm.
    fn trial_error(&self) -> Option<(f64, i32)> {
        None
    }

    /// Why the step fell below `h_min`: the entry that drove it down.
    fn underflow<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        tol: &Tolerances,
        h: f64,
        y0: &[f64],
    ) -> FailureReason;
}

/// The report of a step-size underflow: non-finite if the last trial was not finite, else an
/// underflow naming the entry with the largest weighted error (if any).
pub(crate) fn underflow_reason<S: OdeSystem + ?Sized>(
    sys: &S,
    h: f64,
    non_finite: Option<usize>,
    worst: Option<usize>,
) -> FailureReason {
    match non_finite {
        Some(index) => FailureReason::NonFinite {
            index,
            what: sys.describe(index),
        },
        None => FailureReason::StepSizeUnderflow {
            h,
            index: worst,
            what: worst.map(|i| sys.describe(i)).unwrap_or_default(),
        },
    }
}

/// How a call of `advance_to` ends on its target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Landing {
    /// The last step is clipped to end exactly on the target (bitwise): use it where f will be
    /// discontinuous (a controller's sample instant) or where the state must be a state of the
    /// scheme.
    Exact,
    /// Steps go on past the target as the error control chooses, and the state at the target
    /// is the scheme's dense output (no RHS evaluation, no shortened step): a run read in
    /// intervals costs what one run costs. A discontinuity declared at an interpolated target
    /// moves the scheme back to it (the work past it is discarded).
    #[default]
    Interpolate,
}

/// The first trial after a jump of f: the weighted norm \[1/s\] of the jump, the trial's step
/// \[s\], its error norm and the power of the step that error scales with.
#[derive(Debug, Clone, Copy)]
struct JumpTrial {
    jump: f64,
    h: f64,
    err: f64,
    order: i32,
}

/// The error the first step after a jump is sized for (the step controller's own target with
/// its safety factor is about 0.6 after a rejection).
const JUMP_TARGET_ERROR: f64 = 0.5;
/// The most a jump shrinks the step (the controllers' smallest ratio after a rejection).
const JUMP_SHRINK_MIN: f64 = 0.2;

impl JumpTrial {
    /// The step to try after a jump of norm `jump`, given the step `h` the controller proposes:
    /// the error of the first trial after the last jump, scaled by the ratio of the jumps
    /// (the transient a jump starts is linear in it) and by `(h / h_then)^order`, and `h`
    /// shrunk (never grown, by at most [`JUMP_SHRINK_MIN`]) so that it is about
    /// [`JUMP_TARGET_ERROR`]. `h` unchanged when the prediction is within the target.
    fn first_step(&self, jump: f64, h: f64) -> f64 {
        if !(self.jump > 0.0 && self.err.is_finite() && self.err > 0.0 && self.h > 0.0) {
            return h;
        }
        let predicted = self.err * (jump / self.jump) * (h / self.h).powi(self.order);
        if predicted.is_nan() || predicted <= JUMP_TARGET_ERROR {
            return h;
        }
        h * (JUMP_TARGET_ERROR / predicted)
            .powf(1.0 / self.order as f64)
            .max(JUMP_SHRINK_MIN)
    }
}

/// The adaptive step loop over a scheme `A`, warm across calls.
#[derive(Clone)]
pub(crate) struct AdaptiveDriver<A> {
    scheme: A,
    tol: Tolerances,
    sched: Schedule,
    /// Time \[s\] and state of the last accepted step (the scheme's own state).
    t: f64,
    y0: Vec<f64>,
    /// The step to try next \[s\].
    h: f64,
    started: bool,
    /// The last accepted step (its start \[s\], its length \[s\]), while its interpolant holds.
    last: Option<(f64, f64)>,
    /// The stage derivative at `t` is to be evaluated again on the right of `t`.
    pending_restart: bool,
    /// ... because an input changed at the end of the last accepted step (the scheme still
    /// holds f on the left of it): the size of the jump can choose the first step.
    pending_jump: bool,
    /// The first trial after the last jump: the jump's norm, the trial's step and its error.
    last_jump: Option<JumpTrial>,
    /// The norm of the jump the next trial is the first after.
    measuring: Option<f64>,
    /// The last accepted step ended on a scheduled breakpoint (restarted there as scheduled).
    on_breakpoint: bool,
    /// The caller's view is an interpolated state (in `yout`) at this time, before `t`.
    view: Option<f64>,
    yout: Vec<f64>,
    stats: Stats,
}

impl<A: AdaptiveScheme> AdaptiveDriver<A> {
    /// A driver at (t0, y0) with validated tolerances and schedule.
    pub fn new(scheme: A, tol: Tolerances, sched: Schedule, t0: f64, y0: &[f64]) -> Self {
        Self {
            scheme,
            tol,
            sched,
            t: t0,
            y0: y0.to_vec(),
            h: 0.0,
            started: false,
            last: None,
            pending_restart: false,
            pending_jump: false,
            last_jump: None,
            measuring: None,
            on_breakpoint: false,
            view: None,
            yout: vec![0.0; y0.len()],
            stats: Stats::default(),
        }
    }

    pub fn t(&self) -> f64 {
        self.view.unwrap_or(self.t)
    }

    pub fn y(&self) -> &[f64] {
        if self.view.is_some() {
            &self.yout
        } else {
            &self.y0
        }
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The step the controller will try next \[s\] (0 before the first step).
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// f is discontinuous at the caller's current time from now on (an input changed): the
    /// next step starts with a fresh stage derivative on the right of it. An interpolated view
    /// becomes the scheme's state (the work past it is discarded).
    pub fn discontinuity(&mut self) {
        let mut held = true;
        if let Some(tv) = self.view.take() {
            std::mem::swap(&mut self.y0, &mut self.yout);
            self.t = tv;
            self.last = None;
            // the scheme's first stage is that of the step's end, not of the view
            held = false;
        }
        if self.started {
            self.pending_restart = true;
            // an input changed on a scheduled breakpoint is restarted as the schedule's own
            // jumps are (a commanded change at a scheduled instant takes the scheduled steps)
            self.pending_jump = held && !self.on_breakpoint;
        }
    }

    /// Replaces the state (a restore or a reset): the next step starts from (t, y) with a fresh
    /// stage derivative, keeping the step size and the controller's memory.
    pub fn set_state(&mut self, t: f64, y: &[f64]) {
        self.view = None;
        self.last = None;
        self.t = t;
        self.y0.copy_from_slice(y);
        self.sched.seek(t);
        self.on_breakpoint = false;
        if self.started {
            self.pending_restart = true;
            self.pending_jump = false;
        }
    }

    /// Replaces the breakpoints after the scheme's own time (past an interpolated view, the
    /// end of the last step: no step is ever taken from before it again without a
    /// [`AdaptiveDriver::discontinuity`], which moves that time back first).
    pub fn replace_breakpoints(&mut self, bps: &[f64]) {
        self.sched.replace_after(self.t, bps);
    }

    /// The instants the run will not step across.
    pub fn schedule(&self) -> &Schedule {
        &self.sched
    }

    fn fail(&self, t: f64, reason: FailureReason) -> Failure {
        Failure {
            t,
            reason,
            stats: self.stats,
        }
    }

    /// Serves the pending outputs `<= until` that lie within the last accepted step, by its
    /// interpolant (exact at its end).
    fn serve_outputs<O: Observer + ?Sized>(&mut self, until: f64, obs: &mut O) -> Flow {
        while let Some(o) = self.sched.next_output() {
            if o > until || o > self.t {
                break;
            }
            self.sched.pop_output();
            if o == self.t {
                if obs.output(o, &self.y0) == Flow::Stop {
                    self.view = None;
                    return Flow::Stop;
                }
            } else if let Some((t_old, h)) = self.last {
                self.scheme
                    .interpolate((o - t_old) / h, h, &self.y0, &mut self.yout);
                if obs.output(o, &self.yout) == Flow::Stop {
                    self.view = Some(o);
                    return Flow::Stop;
                }
            }
        }
        Flow::Continue
    }

    /// Integrates until `target` \[s\] (`>=` the current time), ending as `landing` says.
    /// Returns [`Flow::Stop`] if the observer stopped the run (the state is then the one last
    /// handed to it).
    pub fn advance_to<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
        &mut self,
        sys: &mut S,
        target: f64,
        landing: Landing,
        obs: &mut O,
    ) -> Result<Flow, Failure> {
        if !self.started {
            if self
                .sched
                .emit_outputs_at(self.t.min(target), &self.y0, obs)
                == Flow::Stop
            {
                return Ok(Flow::Stop);
            }
            let (t, tol) = (self.t, self.tol);
            match self.scheme.start(sys, &tol, t, &self.y0, &mut self.stats) {
                Ok(h) => self.h = h,
                Err(e) => return Err(self.fail(t, FailureReason::Rhs(e))),
            }
            self.started = true;
            self.pending_restart = false;
        }
        if let Some(tv) = self.view {
            // The last step already went past the previous target.
            if self.serve_outputs(target, obs) == Flow::Stop {
                return Ok(Flow::Stop);
            }
            if target < self.t {
                if target != tv {
                    let (t_old, h) = self.last.expect("an interpolated view has its step");
                    self.scheme
                        .interpolate((target - t_old) / h, h, &self.y0, &mut self.yout);
                    self.view = Some(target);
                }
                return Ok(Flow::Continue);
            }
            self.view = None;
        }
        if target <= self.t {
            return Ok(Flow::Continue);
        }
        let tol = self.tol;
        if self.pending_restart {
            self.pending_restart = false;
            let t = self.t;
            if std::mem::take(&mut self.pending_jump) {
                // f jumps here: size the first step by the jump against the last one
                match self
                    .scheme
                    .restart_after_jump(sys, t, &self.y0, &tol, &mut self.stats)
                {
                    Err(e) => return Err(self.fail(t, FailureReason::Rhs(e))),
                    Ok(Some(jump)) => {
                        if let Some(last) = &self.last_jump {
                            self.h = last.first_step(jump, self.h);
                        }
                        self.measuring = Some(jump);
                    }
                    Ok(None) => {}
                }
            } else if let Err(e) = self
                .scheme
                .restart(sys, t, &self.y0, false, &mut self.stats)
            {
                return Err(self.fail(t, FailureReason::Rhs(e)));
            }
        }
        loop {
            let (t, h) = (self.t, self.h);
            // Hairer's test `0.1 |h| <= |t| uround`: t + h would not move t.
            if h < tol.h_min || 0.1 * h <= t.abs() * f64::EPSILON {
                let reason = self.scheme.underflow(sys, &tol, h, &self.y0);
                return Err(self.fail(t, reason));
            }
            let (stop, is_breakpoint) = match self.sched.next_breakpoint() {
                Some(b) if landing == Landing::Interpolate || b <= target => (b, true),
                _ if landing == Landing::Exact => (target, false),
                // a run over a span ends on its end whatever the intervals it is read in
                _ if target <= self.sched.end => (self.sched.end, false),
                _ => (f64::INFINITY, false),
            };
            // Stretch by up to 1 % (within h_max) rather than leave a sliver before the stop.
            let lands = stop - t <= (1.01 * h).min(tol.h_max);
            let (h_step, t_new) = if lands { (stop - t, stop) } else { (h, t + h) };
            let t_last = if lands && is_breakpoint {
                stop.next_down()
            } else {
                t_new
            };
            let trial = Trial {
                t,
                h: h_step,
                t_last,
            };
            let verdict = self
                .scheme
                .attempt(sys, &tol, trial, &self.y0, &mut self.stats);
            if let Some(jump) = self.measuring.take() {
                if let Some((err, order)) = self.scheme.trial_error() {
                    self.last_jump = Some(JumpTrial {
                        jump,
                        h: h_step,
                        err,
                        order,
                    });
                }
            }
            let mut h_next = match verdict {
                Err(e) => return Err(self.fail(t, FailureReason::Rhs(e))),
                Ok(Attempt::Rejected(h_retry)) => {
                    self.stats.rejected += 1;
                    self.h = h_retry;
                    continue;
                }
                Ok(Attempt::Accepted(h_next)) => h_next.min(tol.h_max),
            };
            self.stats.accepted += 1;
            if lands && h_next >= h_step {
                // The step was clipped to the stop, not limited by its error: keep the proposal
                // made before clipping instead of shrinking the history to the clipped length.
                h_next = h_next.max(h);
            }
            let dense = t_new > target || matches!(self.sched.next_output(), Some(o) if o < t_new);
            self.scheme.accept(&mut self.y0, h_step, dense);
            self.t = t_new;
            self.h = h_next;
            self.last = Some((t, h_step));
            self.on_breakpoint = lands && is_breakpoint;
            if obs.accepted_step(t_new, &self.y0) == Flow::Stop {
                return Ok(Flow::Stop);
            }
            if self.serve_outputs(target, obs) == Flow::Stop {
                return Ok(Flow::Stop);
            }
            if lands && is_breakpoint {
                self.sched.pass_breakpoint();
                // f may jump here: the FSAL stage was evaluated on the left of the breakpoint,
                // the next step needs the value on its right.
                if let Err(e) = self
                    .scheme
                    .restart(sys, t_new, &self.y0, true, &mut self.stats)
                {
                    return Err(self.fail(t_new, FailureReason::Rhs(e)));
                }
            }
            if t_new >= target {
                if t_new > target {
                    self.scheme.interpolate(
                        (target - t) / h_step,
                        h_step,
                        &self.y0,
                        &mut self.yout,
                    );
                    self.view = Some(target);
                }
                return Ok(Flow::Continue);
            }
        }
    }
}
