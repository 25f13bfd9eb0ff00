//! Running a graph with any integrator and recording its outputs.

use std::cell::RefCell;

use undertow_ode::{
    integrate, Failure, FailureReason, Flow, Method, Observer, OdeSystem, Span, Stats,
};

use crate::graph::Graph;

/// Receives the rows of a run.
pub trait Recorder {
    /// One output row at `t` \[s\] (columns as [`Graph::columns`]); `graph` has just been
    /// evaluated at (t, y), so shapes and caches are current.
    fn row(&mut self, graph: &mut Graph, t: f64, y: &[f64], row: &[f64]) -> Flow;

    /// After every accepted step, at `t` \[s\]: where a long run shows its progress or is
    /// told to stop (returning [`Flow::Stop`] ends the run as finished so far).
    fn step(&mut self, _t: f64) -> Flow {
        Flow::Continue
    }
}

/// Integrates `graph` from `y` (updated in place) over `span` with `method`, calling the
/// components' step statistics after every accepted step and `rec` at every output instant.
pub fn run<R: Recorder>(
    graph: &mut Graph,
    method: &Method,
    span: &Span,
    y: &mut [f64],
    rec: &mut R,
) -> Result<Stats, Failure> {
    let cell = RefCell::new(graph);
    let mask = cell.borrow().kinematic_mask().map(<[bool]>::to_vec);
    let dim = cell.borrow().dim();
    let mut sys = Sys {
        g: &cell,
        mask,
        dim,
    };
    let row = vec![0.0; cell.borrow().columns().len()];
    let mut obs = Obs {
        g: &cell,
        rec,
        row,
        error: None,
    };
    let result = integrate(&mut sys, method, span, y, &mut obs);
    if let Some((t, e)) = obs.error {
        let stats = match &result {
            Ok(s) => *s,
            Err(f) => f.stats,
        };
        return Err(Failure {
            t,
            reason: FailureReason::Rhs(e),
            stats,
        });
    }
    result
}

/// The graph as the integrator's system. The integrator and the observer take turns with the
/// graph (never at once), so a RefCell lets both reach it.
struct Sys<'a, 'g> {
    g: &'a RefCell<&'g mut Graph>,
    mask: Option<Vec<bool>>,
    dim: usize,
}

impl OdeSystem for Sys<'_, '_> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), undertow_core::RhsError> {
        self.g.borrow_mut().rhs(t, y, dydt)
    }
    fn kinematic_mask(&self) -> Option<&[bool]> {
        self.mask.as_deref()
    }
    fn describe(&self, index: usize) -> String {
        self.g.borrow().describe(index)
    }
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        self.g.borrow().jacobian_bandwidth()
    }
    fn augmented_jacobian_layout(&self) -> Option<undertow_core::AugmentedLayout> {
        self.g.borrow().augmented_jacobian_layout()
    }
    fn augmented_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        jac: &mut undertow_core::BandMatrix,
    ) -> Result<Option<u64>, undertow_core::RhsError> {
        self.g.borrow_mut().augmented_jacobian(t, y, jac)
    }
    fn block_jacobian_layout(&self) -> Option<undertow_ode::BlockLayout> {
        self.g.borrow().block_jacobian_layout()
    }
    fn block_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &[f64],
        jac: &mut undertow_ode::BlockJacobian,
    ) -> Result<Option<u64>, undertow_core::RhsError> {
        self.g.borrow_mut().block_jacobian(t, y, f0, jac)
    }
}

struct Obs<'a, 'g, R> {
    g: &'a RefCell<&'g mut Graph>,
    rec: &'a mut R,
    row: Vec<f64>,
    error: Option<(f64, undertow_core::RhsError)>,
}

impl<R: Recorder> Observer for Obs<'_, '_, R> {
    fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
        self.g.borrow_mut().accepted_step(t, y);
        self.rec.step(t)
    }

    fn output(&mut self, t: f64, y: &[f64]) -> Flow {
        let mut g = self.g.borrow_mut();
        if let Err(e) = g.output_row(t, y, &mut self.row) {
            self.error = Some((t, e));
            return Flow::Stop;
        }
        self.rec.row(&mut g, t, y, &self.row)
    }
}
