//! The instants a run must respect: validated span, sorted breakpoints, pending outputs.

use crate::api::{Failure, FailureReason, Flow, Observer, Span, Stats};

/// A failure for invalid settings, raised before any step.
pub(crate) fn invalid(t: f64, message: impl ToString) -> Failure {
    Failure {
        t,
        reason: FailureReason::InvalidSettings(message.to_string()),
        stats: Stats::default(),
    }
}

/// Validated instants (breakpoints, outputs) with cursors over them. Owns its vectors (allocated
/// once at set-up) so that a stepping integrator keeps it across calls.
#[derive(Debug, Clone)]
pub(crate) struct Schedule {
    /// Start time \[s\].
    pub t0: f64,
    /// End of the run \[s\] (infinite for an open-ended one): a step never crosses it.
    pub end: f64,
    /// Breakpoints strictly inside (t0, t_end), increasing, without duplicates \[s\].
    breakpoints: Vec<f64>,
    next_bp: usize,
    outputs: Vec<f64>,
    next_out: usize,
}

impl Schedule {
    /// Checks the span and sorts its breakpoints (the only allocation of the schedule).
    pub fn new(span: &Span) -> Result<Self, Failure> {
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
        Self::build(t0, t_end, &span.breakpoints, &span.outputs)
    }

    /// An open-ended schedule from `t0` \[s\] (a stepping integrator's).
    pub fn open(t0: f64, breakpoints: &[f64], outputs: &[f64]) -> Result<Self, Failure> {
        if !t0.is_finite() {
            return Err(invalid(t0, format!("t0 = {t0} must be finite")));
        }
        Self::build(t0, f64::INFINITY, breakpoints, outputs)
    }

    fn build(t0: f64, t_end: f64, bps: &[f64], outputs: &[f64]) -> Result<Self, Failure> {
        if let Some(b) = bps.iter().find(|b| b.is_nan()) {
            return Err(invalid(t0, format!("breakpoint {b} is not a number")));
        }
        let mut breakpoints: Vec<f64> = bps
            .iter()
            .copied()
            .filter(|&b| b > t0 && b < t_end)
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        let mut prev = t0;
        for &o in outputs {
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
            end: t_end,
            breakpoints,
            next_bp: 0,
            outputs: outputs.to_vec(),
            next_out: 0,
        })
    }

    /// The next breakpoint not yet passed.
    pub fn next_breakpoint(&self) -> Option<f64> {
        self.breakpoints.get(self.next_bp).copied()
    }

    /// Moves the cursors to time `t` \[s\]: breakpoints and outputs at or before it count as
    /// passed (a state restored or reset to `t`).
    pub fn seek(&mut self, t: f64) {
        self.next_bp = self.breakpoints.partition_point(|&b| b <= t);
        self.next_out = self.outputs.partition_point(|&o| o <= t);
    }

    /// Replaces every breakpoint after `t` \[s\] with those of `bps` inside (t, end), sorted
    /// and without duplicates; the ones at or before `t` count as passed. NaNs are dropped
    /// (the caller's components give finite instants). Allocates only when the list outgrows
    /// its capacity.
    pub fn replace_after(&mut self, t: f64, bps: &[f64]) {
        let keep = self.breakpoints.partition_point(|&b| b <= t);
        self.breakpoints.truncate(keep);
        let end = self.end;
        self.breakpoints
            .extend(bps.iter().copied().filter(|&b| b > t && b < end));
        self.breakpoints[keep..].sort_by(f64::total_cmp);
        self.breakpoints.dedup();
        self.next_bp = keep;
    }

    /// The breakpoints not yet passed, increasing.
    pub fn pending_breakpoints(&self) -> &[f64] {
        &self.breakpoints[self.next_bp..]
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
        assert_eq!(sch.next_breakpoint(), Some(0.3));
        sch.pass_breakpoint();
        assert_eq!(sch.next_breakpoint(), Some(0.7));
        sch.pass_breakpoint();
        assert_eq!(sch.next_breakpoint(), None);
    }

    #[test]
    fn replaced_breakpoints_keep_the_passed_ones_and_sort_the_new_ones() {
        let s = span(vec![0.2, 0.4, 0.6], vec![]);
        let mut sch = Schedule::new(&s).unwrap();
        sch.pass_breakpoint();
        sch.replace_after(0.3, &[0.9, 0.5, 0.1, 0.5, 1.5, f64::NAN]);
        assert_eq!(sch.pending_breakpoints(), &[0.5, 0.9]);
        sch.seek(0.0);
        assert_eq!(sch.pending_breakpoints(), &[0.2, 0.5, 0.9]);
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
