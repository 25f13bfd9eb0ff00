//! Helpers shared by the top-level validation tests: loading the project's scene files, a
//! recorder that keeps every output row, and runs of whole scenes.
#![allow(dead_code)] // each test binary uses a different subset

use std::path::PathBuf;

use undertow::graph::{Graph, Recorder};
use undertow::ode::{Flow, Stats};
use undertow::scene::Simulation;

/// Path of a file in assets/scenes.
pub fn scene_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(file)
}

/// Loads, validates and builds a scene file of assets/scenes.
pub fn load(file: &str) -> Simulation {
    let scene = undertow::scene::load(&scene_path(file)).unwrap_or_else(|e| panic!("{e}"));
    undertow::scene::build(&scene).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// Parses, validates and builds a scene from its text.
pub fn from_text(src: &str) -> Simulation {
    let scene = undertow::scene::parse(src, "test.ron").unwrap_or_else(|e| panic!("{e}"));
    undertow::scene::build(&scene).unwrap_or_else(|e| panic!("{e}"))
}

/// Every output row of a run.
#[derive(Default, Clone)]
pub struct Rows {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Rows {
    /// The values of column `name` at every row (panics on an unknown name: a test bug).
    pub fn col(&self, name: &str) -> Vec<f64> {
        let i = self
            .columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.columns));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

impl Recorder for Rows {
    fn row(&mut self, graph: &mut Graph, _t: f64, _y: &[f64], row: &[f64]) -> Flow {
        if self.columns.is_empty() {
            self.columns = graph.columns().to_vec();
        }
        self.rows.push(row.to_vec());
        Flow::Continue
    }
}

/// What a whole run gives: its rows, its integrator counters, and its components' summaries.
#[derive(Clone)]
pub struct Outcome {
    pub rows: Rows,
    pub stats: Stats,
    pub summaries: Vec<(String, Vec<(String, f64)>)>,
    /// The state at the end of the run.
    pub y: Vec<f64>,
}

impl Outcome {
    /// Summary value `key` of component `component`.
    pub fn summary(&self, component: &str, key: &str) -> f64 {
        self.summaries
            .iter()
            .find(|(c, _)| c == component)
            .and_then(|(_, kv)| kv.iter().find(|(k, _)| k == key))
            .map(|(_, v)| *v)
            .unwrap_or_else(|| panic!("no summary {component}.{key} in {:?}", self.summaries))
    }
}

/// Runs a simulation to its end; panics with the failure's message if it fails.
pub fn run(mut sim: Simulation) -> Outcome {
    let mut y = sim.graph.initial_state();
    let mut rows = Rows::default();
    let stats = undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rows)
        .unwrap_or_else(|f| panic!("{}: {f}", sim.name));
    Outcome {
        rows,
        stats,
        summaries: sim.graph.summaries(),
        y,
    }
}

/// Largest absolute value of a column.
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}
