//! The `undertow` command line: run, check, plot and compare scenes.
//!
//! This is the only crate that knows clap and progress bars; everything it does is a call into
//! the library crates.
#![warn(missing_docs)]

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, Result};
use clap::{Parser, Subcommand};

pub mod paper;
pub mod runner;

/// undertow: simulate underwater complexes (vessel, tethers, cage, ROVs) in water.
#[derive(Debug, Parser)]
#[command(name = "undertow", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene and write timeseries.csv, summary.json (and nodes.csv, figures on request).
    Run {
        /// The scene file (RON).
        scene: PathBuf,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Write nodes.csv even if the scene does not ask for it.
        #[arg(long)]
        nodes: bool,
        /// Do not draw figures even if the scene asks for them.
        #[arg(long)]
        no_figures: bool,
    },
    /// Reproduce the paper: scenarios 5.1 and 5.2, the LMS comparison, Figures 5-8 and
    /// paper_table.md, all in DIR.
    Paper {
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Speed against accuracy: run a scene over a grid of models, solvers and tolerances
    /// against a converged reference (bench.csv, pareto.png), or map stability (--stability).
    Bench(undertow_bench::BenchArgs),
    /// A parameter sweep: any scene value by path over a grid, a list or random samples, the
    /// metrics of every case in sweep.csv; `sweep merge` joins shards (docs/sweeps.md).
    Sweep(undertow_sweep::SweepArgs),
    /// Validate a scene file without running it.
    Check {
        /// The scene file (RON).
        scene: PathBuf,
    },
    /// Redraw a run's figures from its CSV files, without running it again.
    Plot {
        /// A directory written by `undertow run`.
        run_dir: PathBuf,
    },
    /// Overlay two runs of the same tether: lengths, root and fast-end tensions.
    Compare {
        /// The first run directory.
        run_a: PathBuf,
        /// The second run directory.
        run_b: PathBuf,
        /// Where to write lengths.png, root_tension.png, fast_tension.png.
        #[arg(long)]
        out: PathBuf,
        /// The tether to compare (default: the first tether of run A).
        #[arg(long)]
        tether: Option<String>,
    },
}

fn execute(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scene,
            out,
            nodes,
            no_figures,
        } => {
            let mut sim = runner::load_simulation(&scene)?;
            let figures = sim.figures && !no_figures;
            let with_nodes = sim.nodes || nodes || figures;
            let report = runner::run_simulation(&mut sim, &out, with_nodes)?;
            if let Some(msg) = &report.diverged {
                return Err(anyhow!(
                    "{}: the run diverged: {msg} (rows up to then are in {})",
                    scene.display(),
                    out.join("timeseries.csv").display()
                ));
            }
            println!(
                "{}: {} steps ({} rejected), {} RHS evaluations, {:.3} s wall",
                sim.name,
                report.stats.accepted,
                report.stats.rejected,
                report.stats.rhs_evals,
                report.wall_seconds
            );
            if let Some(t) = report.summary["tethers"].as_object() {
                for (name, s) in t {
                    println!(
                        "  {name}: max |length error| {:.4} %, max tension from {:.1} N, to {:.1} N",
                        s["max_abs_length_error"].as_f64().unwrap_or(f64::NAN) * 100.0,
                        s["max_tension_from"].as_f64().unwrap_or(f64::NAN),
                        s["max_tension_to"].as_f64().unwrap_or(f64::NAN),
                    );
                }
            }
            if figures {
                for p in runner::draw_run_figures(&out)? {
                    println!("  wrote {}", p.display());
                }
            }
            Ok(())
        }
        Command::Paper { out } => {
            for p in paper::paper_command(&out)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Bench(args) => undertow_bench::bench_command(args),
        Command::Sweep(args) => undertow_sweep::sweep_command(args),
        Command::Check { scene } => {
            let sim = runner::load_simulation(&scene)?;
            println!(
                "{}: ok ({} state variables, {} output instants)",
                scene.display(),
                undertow_ode::OdeSystem::dim(&sim.graph),
                sim.span.outputs.len()
            );
            Ok(())
        }
        Command::Plot { run_dir } => {
            for p in runner::draw_run_figures(&run_dir)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Compare {
            run_a,
            run_b,
            out,
            tether,
        } => {
            let a = undertow_plot::Run::load(&run_a).map_err(|e| anyhow!("{e}"))?;
            let b = undertow_plot::Run::load(&run_b).map_err(|e| anyhow!("{e}"))?;
            let tether = match tether {
                Some(t) => t,
                None => a
                    .tethers()
                    .first()
                    .cloned()
                    .ok_or_else(|| anyhow!("{}: the run has no tether", run_a.display()))?,
            };
            let label = |r: &undertow_plot::Run, d: &PathBuf| {
                r.summary()
                    .and_then(|s| s.scene.clone())
                    .unwrap_or_else(|| d.display().to_string())
            };
            let paths = undertow_plot::compare(
                &a,
                &label(&a, &run_a),
                &b,
                &label(&b, &run_b),
                &tether,
                &out,
                undertow_plot::CompareNames::default(),
            )
            .map_err(|e| anyhow!("{e}"))?;
            for p in paths {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
    }
}

/// The program: parses the command line, runs it, prints one error message on failure.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
