//! Helpers shared by the graph's validation tests: a recorder that keeps every output row (and,
//! on request, the state), and a compact way to build a scene of fixed points and one tether.
#![allow(dead_code)] // each test binary uses a different subset

use nalgebra::Vector3;
use undertow_core::{Current, Water};
use undertow_core::{Env, PortId};
use undertow_graph::{Builder, Graph, Motion, Point, Recorder};
use undertow_ode::{Dopri5Settings, Flow, Method, Span, Stats};
use undertow_tether::{
    DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether, TetherParams, Winch,
};

/// Every output row of a run, and the state at each row if `keep_states`.
#[derive(Default)]
pub struct Rows {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    pub states: Vec<Vec<f64>>,
    pub keep_states: bool,
}

impl Rows {
    pub fn keeping_states() -> Self {
        Self {
            keep_states: true,
            ..Self::default()
        }
    }

    /// The values of column `name` at every row (panics on an unknown name: a test bug).
    pub fn col(&self, name: &str) -> Vec<f64> {
        let i = self
            .columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.columns));
        self.rows.iter().map(|r| r[i]).collect()
    }

    pub fn t(&self) -> Vec<f64> {
        self.col("t")
    }
}

impl Recorder for Rows {
    fn row(&mut self, graph: &mut Graph, _t: f64, y: &[f64], row: &[f64]) -> Flow {
        if self.columns.is_empty() {
            self.columns = graph.columns().to_vec();
        }
        self.rows.push(row.to_vec());
        if self.keep_states {
            self.states.push(y.to_vec());
        }
        Flow::Continue
    }
}

pub fn vacuum(g: f64) -> Env {
    Env {
        gravity: g,
        water: None,
    }
}

pub fn water(density: f64, current: Vector3<f64>) -> Env {
    Env {
        gravity: 9.81,
        water: Some(Water {
            density,
            current: Current::Uniform(current),
        }),
    }
}

pub fn aceam(regulator: Regulator, ends: Ends) -> InternalModel {
    InternalModel::Aceam {
        regulator,
        t0: 0.1,
        t1: 0.025,
        ends,
        slack: Slack::Rod,
    }
}

/// What a test tether needs beyond the defaults.
pub struct TetherSpec {
    pub length: f64,
    pub elements: usize,
    pub diameter: f64,
    pub linear_density: f64,
    pub drag: DragCoefficients,
    pub added_mass: f64,
    pub model: InternalModel,
    pub initial_positions: Vec<Vector3<f64>>,
    pub initial_velocities: Vec<Vector3<f64>>,
    pub winch: Option<Winch>,
}

pub const NO_DRAG: DragCoefficients = DragCoefficients {
    normal: 0.0,
    tangential: 0.0,
};

/// The tether `umbilical` of `spec` from the port `from` to `to`.
pub fn tether_params(spec: TetherSpec, from: PortId, to: FarEnd) -> TetherParams {
    TetherParams {
        name: "umbilical".into(),
        length: spec.length,
        elements: spec.elements,
        diameter: spec.diameter,
        linear_density: spec.linear_density,
        drag: spec.drag,
        added_mass: spec.added_mass.into(),
        model: spec.model,
        from,
        to,
        initial_positions: spec.initial_positions,
        initial_velocities: spec.initial_velocities,
        winch: spec.winch,
    }
}

/// A scene: a point `root` (fixed at `root`), optionally a point `end` moving as `end`, and one
/// tether `umbilical` from `root` to `end` (or free).
pub fn scene(env: Env, root: Vector3<f64>, end: Option<Motion>, spec: TetherSpec) -> Graph {
    let mut b = Builder::new(env.clone());
    let p_root = b.new_port();
    b.add(Box::new(Point::new("root", Motion::Fixed(root), p_root)))
        .unwrap();
    let to = match end {
        Some(m) => {
            let p: PortId = b.new_port();
            b.add(Box::new(Point::new("end", m, p))).unwrap();
            FarEnd::Port(p)
        }
        None => FarEnd::Free,
    };
    let params = tether_params(spec, p_root, to);
    let tether = Tether::new(params, &env).expect("valid tether");
    b.add(Box::new(tether)).unwrap();
    b.finish()
}

pub fn dopri5(rtol: f64, atol: f64) -> Method {
    Method::Dopri5(Dopri5Settings::new(rtol, atol))
}

/// Outputs every `dt` from 0 to `t_end` (k dt, not summed), breakpoints from the graph.
pub fn span(graph: &Graph, t_end: f64, dt: f64) -> Span {
    let n = (t_end / dt).round() as usize;
    Span {
        t0: 0.0,
        t_end,
        breakpoints: graph.breakpoints(),
        outputs: (0..=n).map(|k| (k as f64 * dt).min(t_end)).collect(),
    }
}

/// Runs `graph` from its initial state; panics if the run fails (the failure is the message).
pub fn run(graph: &mut Graph, method: &Method, span: &Span, rows: &mut Rows) -> Stats {
    let mut y = graph.initial_state();
    undertow_graph::run(graph, method, span, &mut y, rows).unwrap_or_else(|f| panic!("{f}"))
}

/// Element `i` (1-based) position from a state vector whose only block is the tether's.
pub fn element(y: &[f64], i: usize) -> Vector3<f64> {
    let s = 6 * (i - 1);
    Vector3::new(y[s], y[s + 1], y[s + 2])
}

/// Element `i` (1-based) velocity from a state vector whose only block is the tether's.
pub fn element_velocity(y: &[f64], i: usize) -> Vector3<f64> {
    let s = 6 * (i - 1);
    Vector3::new(y[s + 3], y[s + 4], y[s + 5])
}
