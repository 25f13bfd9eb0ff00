//! The time loop shared by the fixed-step schemes: a nominal grid `anchor + k h`, with the step
//! that would cross a breakpoint, an output instant or t_end shortened to end exactly on it (and
//! the grid re-anchored there), so that outputs are states of the scheme, not interpolations.

use crate::api::{Failure, FailureReason, Flow, Observer, OdeSystem, RhsError, Span, Stats};
use crate::norm::{all_finite, first_non_finite};
use crate::schedule::{invalid, Schedule};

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
pub(crate) trait FixedStep {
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

/// Runs `scheme` with nominal step `h` over `span`; see [`crate::integrate`].
pub(crate) fn run<F: FixedStep, S: OdeSystem + ?Sized, O: Observer + ?Sized>(
    scheme: &mut F,
    h: f64,
    sys: &mut S,
    span: &Span,
    y: &mut [f64],
    obs: &mut O,
) -> Result<Stats, Failure> {
    if !(h > 0.0 && h.is_finite()) {
        return Err(invalid(
            span.t0,
            format!("step h = {h} s must be finite and > 0"),
        ));
    }
    let mut sched = Schedule::new(span)?;
    let mut cur = y.to_vec();
    let mut next = vec![0.0; y.len()];
    let mut stats = Stats::default();
    let mut t = sched.t0;
    let mut anchor = t;
    let mut k: u64 = 0;
    let mut at_breakpoint = false;

    if sched.emit_outputs_at(t, &cur, obs) == Flow::Stop {
        y.copy_from_slice(&cur);
        return Ok(stats);
    }
    loop {
        let (stop, is_breakpoint) = sched.next_stop();
        let event = match sched.next_output() {
            Some(o) if o < stop => o,
            _ => stop,
        };
        let nominal = anchor + (k + 1) as f64 * h;
        let lands = nominal >= event - LAND_SLACK * h;
        let t_new = if lands { event } else { nominal };
        if t_new <= t {
            // h is below the resolution of t: the grid would not advance.
            y.copy_from_slice(&cur);
            return Err(Failure {
                t,
                reason: FailureReason::StepSizeUnderflow {
                    h,
                    index: None,
                    what: String::new(),
                },
                stats,
            });
        }
        let ends_on_breakpoint = lands && is_breakpoint && event == stop;
        let tm = StepTimes {
            t,
            h: t_new - t,
            t_first: if at_breakpoint { t.next_up() } else { t },
            t_last: if ends_on_breakpoint {
                t_new.next_down()
            } else {
                t_new
            },
        };
        if let Err(e) = scheme.step(sys, tm, &cur, &mut next, &mut stats) {
            y.copy_from_slice(&cur);
            return Err(Failure {
                t,
                reason: FailureReason::Rhs(e),
                stats,
            });
        }
        if !all_finite(&next) {
            let index = first_non_finite(&next).unwrap_or(0);
            y.copy_from_slice(&cur);
            return Err(Failure {
                t,
                reason: FailureReason::NonFinite {
                    index,
                    what: sys.describe(index),
                },
                stats,
            });
        }
        std::mem::swap(&mut cur, &mut next);
        stats.accepted += 1;
        t = t_new;
        if lands {
            anchor = t;
            k = 0;
        } else {
            k += 1;
        }
        if obs.accepted_step(t, &cur) == Flow::Stop
            || sched.emit_outputs_at(t, &cur, obs) == Flow::Stop
        {
            break;
        }
        at_breakpoint = ends_on_breakpoint;
        if ends_on_breakpoint {
            sched.pass_breakpoint();
        }
        if lands && event == stop && !is_breakpoint {
            break;
        }
    }
    y.copy_from_slice(&cur);
    Ok(stats)
}
