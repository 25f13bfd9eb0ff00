//! A parameter sweep in parallel: scenario 5.1 over the end-link gain k (the paper's
//! proportional law) and the element count N, every case on its own rayon thread, each
//! compared with the constraint-ended model (k -> infinity) at the same N. Prints a markdown
//! table: the largest |length error|, the fast-end tension at 69.9 s, its difference from
//! the constraint-ended run, and the cost in RHS evaluations.
//!
//! `cargo run --release --example sweep_end_gain`

use anyhow::{anyhow, Result};
use rayon::prelude::*;
use undertow::graph::{Graph, Recorder};
use undertow::ode::Flow;
use undertow::scene::{Ends, SceneFile, TetherModelSpec};

/// The fast-end tension \[N\] at 69.9 s (the paper table's instant: at 70 s the fast end stops,
/// and a regulated end link answers that velocity jump at once).
#[derive(Default)]
struct Last {
    column: Option<usize>,
    tension_to: f64,
}

impl Recorder for Last {
    fn row(&mut self, graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        let i = *self.column.get_or_insert_with(|| {
            graph
                .columns()
                .iter()
                .position(|c| c == "umbilical.tension_to")
                .unwrap_or(0)
        });
        if (t - 69.9).abs() < 1e-9 {
            self.tension_to = row[i];
        }
        Flow::Continue
    }
}

struct Outcome {
    max_length_error: f64,
    tension_to: f64,
    rhs_evals: u64,
}

/// Scenario 5.1 with `ends` and `n` elements, run to its end.
fn run(base: &SceneFile, ends: Ends, n: usize) -> Result<Outcome> {
    let mut scene = base.clone();
    let t = &mut scene.tethers[0];
    t.elements = n;
    if let TetherModelSpec::Aceam { ends: e, .. } = &mut t.model {
        *e = ends;
    }
    let mut sim = undertow::scene::build(&scene).map_err(|e| anyhow!("{e}"))?;
    let mut y = sim.graph.initial_state();
    let mut last = Last::default();
    let stats = undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut last)
        .map_err(|f| anyhow!("k = {ends:?}, N = {n}: {f}"))?;
    let max_length_error = sim
        .graph
        .summaries()
        .into_iter()
        .flat_map(|(_, s)| s)
        .find(|(k, _)| k == "max_abs_length_error")
        .map_or(f64::NAN, |(_, v)| v);
    Ok(Outcome {
        max_length_error,
        tension_to: last.tension_to,
        rhs_evals: stats.rhs_evals,
    })
}

fn main() -> Result<()> {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/paper_5_1.ron");
    let base = undertow::scene::load(std::path::Path::new(file)).map_err(|e| anyhow!("{e}"))?;
    let gains = [1e3, 1e4, 1e5, 1e6];
    let counts = [25, 51, 101, 201];
    let cases: Vec<(Option<f64>, usize)> = counts
        .iter()
        .flat_map(|&n| {
            gains
                .iter()
                .map(move |&k| (Some(k), n))
                .chain(std::iter::once((None, n)))
        })
        .collect();
    let results: Vec<Result<Outcome>> = cases
        .par_iter()
        .map(|&(k, n)| {
            let ends = k.map_or(Ends::Constraint, |k| Ends::Spring { k });
            run(&base, ends, n)
        })
        .collect();
    println!(
        "| N | end gain k, N | max \\|length error\\| | fast-end tension at 69.9 s, N | \
         against constraint ends, N | RHS evaluations |"
    );
    println!("|---|---|---|---|---|---|");
    for (ci, &(k, n)) in cases.iter().enumerate() {
        let constraint = cases
            .iter()
            .position(|&(kk, nn)| kk.is_none() && nn == n)
            .and_then(|i| results[i].as_ref().ok())
            .map_or(f64::NAN, |o| o.tension_to);
        let gain = k.map_or("constraint".to_string(), |k| format!("{k:.0e}"));
        match &results[ci] {
            Ok(o) => println!(
                "| {n} | {gain} | {:.4} % | {:.1} | {:+.1} | {} |",
                100.0 * o.max_length_error,
                o.tension_to,
                o.tension_to - constraint,
                o.rhs_evals
            ),
            Err(e) => println!("| {n} | {gain} | failed: {e} | | | |"),
        }
    }
    Ok(())
}
