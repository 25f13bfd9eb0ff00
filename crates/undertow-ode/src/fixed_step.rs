//! The time loop shared by the fixed-step schemes: a nominal grid `anchor + k h`, with the step
//! that would cross a breakpoint, an output instant or t_end shortened to end exactly on it (and
//! the grid re-anchored there), so that outputs are states of the scheme, not interpolations.

use crate::api::{Failure, FailureReason, Flow, Observer, OdeSystem, Stats};
use crate::norm::{all_finite, first_non_finite};
use crate::schedule::{invalid, Schedule};
use undertow_core::RhsError;

/// The instants of one step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepTimes {
    /// Start of the step \[s\].
    pub t: f64,
    /// Length of the step \[s\].
    pub h: f64,
    /// Where start-of-step evaluations are made \[s\]: `t`, or one ulp after it when the step
    /// starts on a breakpoint (so that f sees its value on the step's side of the jump).
    pub t_first: f64,
    /// Where end-of-step evaluations are made \[s\]: `t + h`, or one ulp before it when the step
    /// ends on a breakpoint.
    pub t_last: f64,
}

/// One step of a fixed-step scheme.
pub(crate) trait FixedStep: Clone {
    /// Writes the state after one step from `y` into `y_new`, counting RHS evaluations.
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        tm: StepTimes,
        y: &[f64],
        y_new: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError>;
}

/// A step within this fraction of `h` of an event is stretched to land on it instead of leaving
/// a sliver step (the grid points `anchor + k h` carry rounding errors of a few ulp).
const LAND_SLACK: f64 = 1e-9;

/// A fixed-step scheme's time loop, warm across calls of [`FixedDriver::advance_to`]: every
/// target is landed on exactly (outputs and targets are states of the scheme), and the grid is
/// re-anchored there.
#[derive(Clone)]
pub(crate) struct FixedDriver<F> {
    scheme: F,
    h: f64,
    sched: Schedule,
    t: f64,
    cur: Vec<f64>,
    next: Vec<f64>,
    anchor: f64,
    k: u64,
    /// The next step starts on a discontinuity of f.
    at_breakpoint: bool,
    started: bool,
    stats: Stats,
}

impl<F: FixedStep> FixedDriver<F> {
    /// Replaces the breakpoints after the current time.
    pub fn replace_breakpoints(&mut self, bps: &[f64]) {
        self.sched.replace_after(self.t, bps);
    }

    /// The instants the run will not step across.
    pub fn schedule(&self) -> &Schedule {
        &self.sched
    }

    /// A driver at (t0, y0) with nominal step `h` \[s\] (checked: finite, > 0).
    pub fn new(scheme: F, h: f64, sched: Schedule, t0: f64, y0: &[f64]) -> Result<Self, Failure> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(invalid(
                t0,
                format!("step h = {h} s must be finite and > 0"),
            ));
        }
        Ok(Self {
            scheme,
            h,
            sched,
            t: t0,
            cur: y0.to_vec(),
            next: vec![0.0; y0.len()],
            anchor: t0,
            k: 0,
            at_breakpoint: false,
            started: false,
            stats: Stats::default(),
        })
    }

    pub fn t(&self) -> f64 {
        self.t
    }

    pub fn y(&self) -> &[f64] {
        &self.cur
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// f is discontinuous at the current time from now on.
    pub fn discontinuity(&mut self) {
        self.at_breakpoint = true;
    }

    /// Replaces the state; the grid is re-anchored at `t`.
    pub fn set_state(&mut self, t: f64, y: &[f64]) {
        self.t = t;
        self.cur.copy_from_slice(y);
        self.anchor = t;
        self.k = 0;
        self.at_breakpoint = true;
        self.sched.seek(t);
    }

    fn fail(&self, t: f64, reason: FailureReason) -> Failure {
        Failure {
            t,
            reason,
            stats: self.stats,
        }
    }

    /// Integrates until exactly `target` \[s\].
    pub fn advance_to<S: OdeSystem + ?Sized, O: Observer + ?Sized>(
        &mut self,
        sys: &mut S,
        target: f64,
        obs: &mut O,
    ) -> Result<Flow, Failure> {
        if !self.started {
            self.started = true;
            if self.sched.emit_outputs_at(self.t, &self.cur, obs) == Flow::Stop {
                return Ok(Flow::Stop);
            }
        }
        let h = self.h;
        while self.t < target {
            let t = self.t;
            let (stop, is_breakpoint) = match self.sched.next_breakpoint() {
                Some(b) if b <= target => (b, true),
                _ => (target, false),
            };
            let event = match self.sched.next_output() {
                Some(o) if o < stop => o,
                _ => stop,
            };
            let nominal = self.anchor + (self.k + 1) as f64 * h;
            let lands = nominal >= event - LAND_SLACK * h;
            let t_new = if lands { event } else { nominal };
            if t_new <= t {
                // h is below the resolution of t: the grid would not advance.
                let reason = FailureReason::StepSizeUnderflow {
                    h,
                    index: None,
                    what: String::new(),
                };
                return Err(self.fail(t, reason));
            }
            let ends_on_breakpoint = lands && is_breakpoint && event == stop;
            let tm = StepTimes {
                t,
                h: t_new - t,
                t_first: if self.at_breakpoint { t.next_up() } else { t },
                t_last: if ends_on_breakpoint {
                    t_new.next_down()
                } else {
                    t_new
                },
            };
            let stepped = self
                .scheme
                .step(sys, tm, &self.cur, &mut self.next, &mut self.stats);
            if let Err(e) = stepped {
                return Err(self.fail(t, FailureReason::Rhs(e)));
            }
            if !all_finite(&self.next) {
                let index = first_non_finite(&self.next).unwrap_or(0);
                let what = sys.describe(index);
                return Err(self.fail(t, FailureReason::NonFinite { index, what }));
            }
            std::mem::swap(&mut self.cur, &mut self.next);
            self.stats.accepted += 1;
            self.t = t_new;
            if lands {
                self.anchor = t_new;
                self.k = 0;
            } else {
                self.k += 1;
            }
            if obs.accepted_step(t_new, &self.cur) == Flow::Stop
                || self.sched.emit_outputs_at(t_new, &self.cur, obs) == Flow::Stop
            {
                return Ok(Flow::Stop);
            }
            self.at_breakpoint = ends_on_breakpoint;
            if ends_on_breakpoint {
                self.sched.pass_breakpoint();
            }
        }
        Ok(Flow::Continue)
    }
}
