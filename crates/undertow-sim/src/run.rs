//! The run loop: a scene over its span on the [`Simulator`], a row at every output instant.
//! `undertow run`, the paper command and the bench all run through [`run`].
//!
//! The loop advances one output interval at a time ([`Simulator::advance_to`] semantics: the
//! integrator stays warm, the state at an output instant is the scheme's dense output, the
//! span's breakpoints and its end are never crossed), so it takes the steps of one integration
//! over the span and its rows are those of [`undertow_ode::integrate`] bit for bit. Between
//! two intervals, in [`Simulator::record`], is where a run's controllers act.

use std::cell::RefCell;

use undertow_graph::{Builder, Graph};
use undertow_ode::{Failure, FailureReason, Flow, Landing, Method, Observer, Span, Stats};

pub use undertow_graph::Recorder;

use crate::{AsSystem, Simulator, Sys};

/// Runs `graph` from the state `y` (updated in place to the last state reached) over `span`
/// with `method`, calling the components' step statistics and `rec` after every accepted step
/// and `rec` with a row at every output instant (`span.outputs`). A recorder that returns
/// [`Flow::Stop`] ends the run as finished so far (`Ok`); a failure says where and when, with
/// the rows up to then written. The graph is the same graph afterwards, as the run left it.
pub fn run<R: Recorder>(
    graph: &mut Graph,
    method: &Method,
    span: &Span,
    y: &mut [f64],
    rec: &mut R,
) -> Result<Stats, Failure> {
    // an empty scene holds the graph's place while the simulator owns it
    let placeholder = Builder::new(graph.env().clone()).finish();
    let owned = std::mem::replace(graph, placeholder);
    let mut sim = match Simulator::for_span_or_back(owned, method, span, y) {
        Ok(sim) => sim,
        Err(back) => {
            let (failure, back) = *back;
            *graph = back;
            return Err(failure);
        }
    };
    let result = sim.record(span, rec);
    y.copy_from_slice(sim.y());
    *graph = sim.into_graph();
    result
}

/// The simulator's step observer with the recorder's say on stopping.
struct Recording<'a, R> {
    sys: &'a RefCell<Sys>,
    rec: &'a mut R,
}

impl<R: Recorder> Observer for Recording<'_, R> {
    fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
        self.sys.borrow_mut().graph.accepted_step(t, y);
        self.rec.step(t)
    }
    fn output(&mut self, _t: f64, _y: &[f64]) -> Flow {
        Flow::Continue
    }
}

impl Simulator {
    /// Advances through the output instants of `span` (increasing, from [`Simulator::t`]) to
    /// its end, handing `rec` a row at each instant: the run loop of [`run`]. Stops early,
    /// `Ok`, when `rec` says so.
    pub fn record<R: Recorder>(&mut self, span: &Span, rec: &mut R) -> Result<Stats, Failure> {
        // every row is an evaluation at its instant anyway: no (t, y) kept per evaluation
        self.sys.get_mut().track = false;
        self.sys.get_mut().last_t = f64::NAN;
        let result = self.record_outputs(span, rec);
        self.sys.get_mut().track = true;
        result.map(|()| self.stats())
    }

    fn record_outputs<R: Recorder>(&mut self, span: &Span, rec: &mut R) -> Result<(), Failure> {
        for &o in &span.outputs {
            if o > self.t() {
                let landing = if o >= span.t_end {
                    Landing::Exact
                } else {
                    Landing::Interpolate
                };
                if self.advance_recording(o, landing, rec)? == Flow::Stop {
                    return Ok(());
                }
            }
            // here, between two output intervals, is where a controller reads sensors and sets
            // inputs
            if self.write_row(rec)? == Flow::Stop {
                return Ok(());
            }
        }
        if self.t() < span.t_end {
            self.advance_recording(span.t_end, Landing::Exact, rec)?;
        }
        Ok(())
    }

    /// Integrates until `t` \[s\] as [`Simulator::advance_to_landing`], with `rec` told of every
    /// accepted step.
    fn advance_recording<R: Recorder>(
        &mut self,
        t: f64,
        landing: Landing,
        rec: &mut R,
    ) -> Result<Flow, Failure> {
        let mut view = AsSystem {
            sys: &self.sys,
            mask: &self.mask,
            dim: self.mask.len(),
        };
        let mut obs = Recording {
            sys: &self.sys,
            rec,
        };
        let r = self.integrator.advance_to(&mut view, t, landing, &mut obs);
        self.sensors_at = None;
        r
    }

    /// Evaluates the scene at (t, y) and hands the row to `rec`.
    fn write_row<R: Recorder>(&mut self, rec: &mut R) -> Result<Flow, Failure> {
        let t = self.integrator.t();
        let y = self.integrator.y();
        let sys = self.sys.get_mut();
        if let Err(e) = sys.graph.output_row(t, y, &mut self.row) {
            return Err(Failure {
                t,
                reason: FailureReason::Rhs(e),
                stats: self.integrator.stats(),
            });
        }
        self.sensors_at = None;
        Ok(rec.row(&mut sys.graph, t, y, &self.row))
    }
}
