//! The instants a run must respect: validated span, sorted breakpoints, pending outputs.

use crate::api::{Failure, FailureReason, Flow, Observer, Span, Stats};

/// A failure for invalid settings, raised before any step.
pub(crate) fn invalid(t: f64, message: String) -> Failure {
    Failure {
        t,
        reason: FailureReason::InvalidSettings(message),
        stats: Stats::default(),
    }
}

/// A validated [`Span`] with cursors over its breakpoints and outputs.
pub(crate) struct Schedule<'a> {
    /// Start time \[s\].
    pub t0: f64,
    /// End time \[s\].
    pub t_end: f64,
    /// Breakpoints strictly inside (t0, t_end), increasing, without duplicates \[s\].
    breakpoints: Vec<f64>,
    next_bp: usize,
    outputs: &'a [f64],
    next_out: usize,
}

impl<'a> Schedule<'a> {
    /// Checks the span and sorts its breakpoints (the only allocation of the schedule).
    pub fn new(span: &'a Span) -> Result<Self, Failure> {
        let (t0, t_end) = (span.t0, span.t_end);
        if !t0.is_finite() || !t_end.is_finite() {
            return Err(invalid(
                t0,
                format!("t0 = {t0} and t_end = {t_end} must be finite"),
            ));
        }
        if t_end <= t0 {
            return Err(invalid(
                t0,
                format!("t_end = {t_end} s must exceed t0 = {t0} s"),
            ));
        }
        if let Some(b) = span.breakpoints.iter().find(|b| b.is_nan()) {
            return Err(invalid(t0, format!("breakpoint {b} is not a number")));
        }
        let mut breakpoints: Vec<f64> = span
            .breakpoints
            .iter()
            .copied()
            .filter(|&b| b > t0 && b < t_end)
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        let mut prev = t0;
        for &o in &span.outputs {
            if !(o >= t0 && o <= t_end) {
                return Err(invalid(
                    t0,
                    format!("output instant {o} s lies outside [{t0}, {t_end}] s"),
                ));
            }
            if o < prev {
                return Err(invalid(
                    t0,
                    format!("output instants must increase ({o} s follows {prev} s)"),
                ));
            }
            prev = o;
        }
        Ok(Self {
            t0,
            t_end,
            breakpoints,
            next_bp: 0,
            outputs: &span.outputs,
            next_out: 0,
        })
    }

    /// The next instant a step must end on: the next breakpoint, or t_end. The flag says whether
    /// it is a breakpoint (a discontinuity of f).
    pub fn next_stop(&self) -> (f64, bool) {
        match self.breakpoints.get(self.next_bp) {
            Some(&b) => (b, true),
            None => (self.t_end, false),
        }
    }

    /// Moves past the breakpoint the run has just landed on.
    pub fn pass_breakpoint(&mut self) {
        self.next_bp += 1;
    }

    /// The next output instant not yet served.
    pub fn next_output(&self) -> Option<f64> {
        self.outputs.get(self.next_out).copied()
    }

    /// Marks the next output instant as served.
    pub fn pop_output(&mut self) {
        self.next_out += 1;
    }

    /// Serves every pending output instant `<= t` with the state `y` (exact at `t`; callers use
    /// this only where every pending instant `<= t` equals `t`).
    pub fn emit_outputs_at<O: Observer + ?Sized>(
        &mut self,
        t: f64,
        y: &[f64],
        obs: &mut O,
    ) -> Flow {
        while let Some(o) = self.next_output() {
            if o > t {
                break;
            }
            self.pop_output();
            if obs.output(o, y) == Flow::Stop {
                return Flow::Stop;
            }
        }
        Flow::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(bps: Vec<f64>, outs: Vec<f64>) -> Span {
        Span {
            t0: 0.0,
            t_end: 1.0,
            breakpoints: bps,
            outputs: outs,
        }
    }

    #[test]
    fn breakpoints_are_sorted_deduplicated_and_clipped_to_the_open_span() {
        let s = span(vec![0.7, 0.0, 1.0, 0.3, 0.7, -2.0, 5.0], vec![]);
        let mut sch = Schedule::new(&s).unwrap();
        assert_eq!(sch.next_stop(), (0.3, true));
        sch.pass_breakpoint();
        assert_eq!(sch.next_stop(), (0.7, true));
        sch.pass_breakpoint();
        assert_eq!(sch.next_stop(), (1.0, false));
    }

    #[test]
    fn bad_spans_are_invalid_settings() {
        let bad = [
            Span {
                t_end: 0.0,
                ..span(vec![], vec![])
            },
            Span {
                t_end: f64::NAN,
                ..span(vec![], vec![])
            },
            span(vec![f64::NAN], vec![]),
            span(vec![], vec![0.5, 0.4]),
            span(vec![], vec![1.5]),
            span(vec![], vec![f64::NAN]),
        ];
        for s in &bad {
            match Schedule::new(s) {
                Err(Failure {
                    reason: FailureReason::InvalidSettings(_),
                    ..
                }) => {}
                _ => panic!("accepted {s:?}"),
            }
        }
    }
}
