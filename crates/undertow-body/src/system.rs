//! One body alone in an environment, as an [`OdeSystem`]: for validation tests, examples and
//! quick studies without the scene assembler. The assembler (`undertow-graph`) does the same
//! for many components.

use crate::component::Body;
use undertow_core::RhsError;
use undertow_core::{Component, Env, Ports};
use undertow_ode::{integrate, Failure, Flow, Method, Observer, OdeSystem, Span, Stats};

/// A body and its environment, with a port table for the body's own ports (no edges: the port
/// loads stay zero unless a test sets them).
#[derive(Debug, Clone)]
pub struct SingleBody {
    /// The body.
    pub body: Body,
    /// The environment.
    pub env: Env,
    /// The port table (the body's ports; loads set by the caller stay as set).
    pub ports: Ports,
    mask: Vec<bool>,
}

impl SingleBody {
    /// Wraps `body` in `env` with `n_ports` ports in the table.
    pub fn new(body: Body, env: Env, n_ports: usize) -> Self {
        let mut mask = vec![false; body.state_len()];
        body.kinematic_mask(&mut mask);
        Self {
            body,
            env,
            ports: Ports::new(n_ports),
            mask,
        }
    }

    /// The initial state.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.body.state_len()];
        self.body.initial_state(&mut y);
        y
    }
}

impl OdeSystem for SingleBody {
    fn dim(&self) -> usize {
        self.body.state_len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self.body.publish(t, &self.env, y, &mut self.ports);
        self.body.derivative(t, &self.env, y, &mut self.ports, dydt)
    }

    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(&self.mask)
    }

    fn describe(&self, index: usize) -> String {
        self.body.describe(index)
    }
}

/// The output columns of a run, one row per output instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeseries {
    /// Column names (without the body prefix), as [`Component::columns`].
    pub columns: Vec<String>,
    /// Output instants \[s\].
    pub t: Vec<f64>,
    /// One row of values per instant.
    pub rows: Vec<Vec<f64>>,
    /// The full state at each instant.
    pub states: Vec<Vec<f64>>,
}

impl Timeseries {
    /// The values of column `name`, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }
}

struct Recorder {
    body: Body,
    ports: Ports,
    series: Timeseries,
}

impl Observer for Recorder {
    fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
        self.body.accepted_step(t, y, &self.ports);
        Flow::Continue
    }

    fn output(&mut self, t: f64, y: &[f64]) -> Flow {
        let mut row = vec![0.0; self.series.columns.len()];
        self.body.outputs(t, y, &mut row);
        self.series.t.push(t);
        self.series.rows.push(row);
        self.series.states.push(y.to_vec());
        Flow::Continue
    }
}

/// Runs `sys` from t = 0 to `t_end` \[s\] with `method`, recording the outputs every `dt_out` \[s\]
/// (and at t = 0 and `t_end`). The body's command switches are breakpoints.
pub fn simulate(
    sys: &mut SingleBody,
    method: &Method,
    t_end: f64,
    dt_out: f64,
) -> Result<(Timeseries, Stats), Failure> {
    let n_out = (t_end / dt_out).round() as usize;
    let mut outputs: Vec<f64> = (0..=n_out)
        .map(|k| (k as f64 * dt_out).min(t_end))
        .collect();
    outputs.dedup();
    if outputs.last() != Some(&t_end) {
        outputs.push(t_end);
    }
    let span = Span {
        t0: 0.0,
        t_end,
        breakpoints: sys.body.breakpoints(),
        outputs,
    };
    let mut rec = Recorder {
        body: sys.body.clone(),
        ports: sys.ports.clone(),
        series: Timeseries {
            columns: sys.body.columns(),
            t: Vec::new(),
            rows: Vec::new(),
            states: Vec::new(),
        },
    };
    let mut y = sys.initial_state();
    let stats = integrate(sys, method, &span, &mut y, &mut rec)?;
    Ok((rec.series, stats))
}
