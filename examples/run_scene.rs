//! The library top to bottom: a scene file -> a validated, built model -> one coupled state ->
//! the integrator -> outputs, here the tensions at both ends of every tether and the run's
//! statistics, printed as a table every `--every` seconds.
//!
//! `cargo run --release --example run_scene -- [SCENE.ron] [--every SECONDS]`
//! (default: `assets/scenes/paper_5_1.ron`, every 10 s).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use undertow::graph::{Graph, Recorder};
use undertow::ode::Flow;

/// Keeps the output rows at multiples of `every` [s].
struct Table {
    every: f64,
    columns: Vec<usize>,
    rows: Vec<Vec<f64>>,
}

impl Recorder for Table {
    fn row(&mut self, _graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        let k = (t / self.every).round();
        if (t - k * self.every).abs() < 1e-9 {
            self.rows
                .push(self.columns.iter().map(|&i| row[i]).collect());
        }
        Flow::Continue
    }
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let mut file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/paper_5_1.ron");
    let mut every = 10.0;
    while let Some(a) = args.next() {
        if a == "--every" {
            let v = args
                .next()
                .ok_or_else(|| anyhow!("--every needs a value in seconds"))?;
            every = v
                .parse()
                .with_context(|| format!("--every {v}: expected seconds"))?;
        } else {
            file = PathBuf::from(a);
        }
    }
    // scene file -> validated model (errors name the file, line, column, field and value)
    let scene = undertow::scene::load(&file).map_err(|e| anyhow!("{e}"))?;
    let mut sim = undertow::scene::build(&scene).map_err(|e| anyhow!("{e}"))?;
    // the columns to show: time and the tension at both ends of each tether
    let names = sim.graph.columns().to_vec();
    let columns: Vec<usize> = (0..names.len())
        .filter(|&i| {
            i == 0 || names[i].ends_with(".tension_from") || names[i].ends_with(".tension_to")
        })
        .collect();
    let mut table = Table {
        every,
        columns: columns.clone(),
        rows: Vec::new(),
    };
    // one coupled state for every component; the integrator of the scene's `solver`
    let mut y = sim.graph.initial_state();
    let clock = Instant::now();
    let stats = undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut table)
        .map_err(|f| anyhow!("{}: {f}", sim.name))?;
    let wall = clock.elapsed().as_secs_f64();
    println!(
        "{}: {} state entries, {} accepted steps ({} rejected), {} RHS evaluations, {wall:.3} s",
        sim.name,
        y.len(),
        stats.accepted,
        stats.rejected,
        stats.rhs_evals
    );
    let header: Vec<String> = columns
        .iter()
        .map(|&i| {
            if i == 0 {
                "t, s".to_string()
            } else {
                format!("{}, N", names[i])
            }
        })
        .collect();
    println!("| {} |", header.join(" | "));
    println!("|{}", "---|".repeat(header.len()));
    for r in &table.rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:.1}")).collect();
        println!("| {} |", cells.join(" | "));
    }
    for (component, summary) in sim.graph.summaries() {
        for (key, value) in summary {
            println!("{component}.{key} = {value:.6e}");
        }
    }
    Ok(())
}
