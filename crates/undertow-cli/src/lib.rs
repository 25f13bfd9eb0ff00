//! The `undertow` command line: run, check, plot, view, animate and compare scenes.
//!
//! This is the only crate that knows clap and progress bars; everything it does is a call into
//! the library crates.
#![warn(missing_docs)]

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::{anyhow, Result};
use clap::{Parser, Subcommand};
use undertow_scene::Limits;

pub mod controlled;
pub mod linearize;
pub mod paper;
pub mod runner;
pub mod seabed_profile;

/// undertow: simulate underwater complexes (vessel, tethers, cage, ROVs) in water.
#[derive(Debug, Parser)]
#[command(name = "undertow", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The resource limits of a scene (docs/limits.md), each raisable for a user who means it.
#[derive(Debug, Clone, clap::Args)]
struct LimitArgs {
    /// Most rows of timeseries.csv (output instants).
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_output_rows)]
    max_output_rows: u64,
    /// Most rows of nodes.csv (output instants times tether nodes).
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_node_rows)]
    max_node_rows: u64,
    /// Most steps implied by a fixed step `h` or a largest step `h_max`.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_steps)]
    max_steps: u64,
    /// Most wave components of one body's sea.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_wave_components)]
    max_wave_components: u64,
    /// Most elements of all tethers together.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_elements)]
    max_elements: u64,
    /// Most breakpoints (segment ends, links coiled or released).
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_breakpoints)]
    max_breakpoints: u64,
    /// Most initial-shape polyline vertices of all tethers together.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_vertices)]
    max_vertices: u64,
}

impl LimitArgs {
    fn limits(&self) -> Limits {
        Limits {
            max_output_rows: self.max_output_rows,
            max_node_rows: self.max_node_rows,
            max_steps: self.max_steps,
            max_wave_components: self.max_wave_components,
            max_elements: self.max_elements,
            max_breakpoints: self.max_breakpoints,
            max_vertices: self.max_vertices,
        }
    }
}

/// A flag that SIGINT and SIGTERM set (the run then stops at its next step and writes what it
/// has); a second signal while it is set ends the program at once.
fn stop_on_signals() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&flag))?;
        signal_hook::flag::register(sig, Arc::clone(&flag))?;
    }
    Ok(flag)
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
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        #[command(flatten)]
        limits: LimitArgs,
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
    /// The linear model (A, B, C, D as .npy, names and modes in linearization.json) of a
    /// scene at the state reached at time T with its inputs held (docs/linearization.md).
    Linearize(linearize::LinearizeArgs),
    /// Validate a scene file without running it.
    Check {
        /// The scene file (RON).
        scene: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Redraw a run's figures from its CSV files, without running it again.
    Plot {
        /// A directory written by `undertow run`.
        run_dir: PathBuf,
    },
    /// Write RUN_DIR/replay.html: a self-contained page (opens offline) animating the run's
    /// tethers, coloured by tension, and bodies, with play, speed, a time slider and an
    /// orbiting camera; `#t=12.5` in its address seeks.
    View {
        /// A directory written by `undertow run` (with nodes.csv when it has tethers).
        run_dir: PathBuf,
        /// Bound on the numbers embedded in the page (rows are decimated to fit).
        #[arg(long, default_value_t = undertow_plot::DEFAULT_MAX_VALUES)]
        max_values: usize,
    },
    /// Write RUN_DIR/complex.gif: the side view of the complex over time.
    Animate {
        /// A directory written by `undertow run` (with nodes.csv when it has tethers).
        run_dir: PathBuf,
        /// Most frames (rows are decimated to fit).
        #[arg(long, default_value_t = 150)]
        frames: usize,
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
            quiet,
            limits,
        } => {
            let mut sim = runner::load_simulation_with(&scene, &limits.limits(), nodes)?;
            let figures = sim.figures.any() && !no_figures;
            let with_nodes = sim.nodes || nodes || figures;
            let opts = runner::RunOptions {
                progress: !quiet,
                stop: Some(stop_on_signals()?),
            };
            let report = runner::run_simulation_with(&mut sim, &out, with_nodes, &opts)?;
            if report.interrupted {
                return Err(anyhow!(
                    "{}: interrupted at t = {:.6} s of {} s; the rows up to then are in {}",
                    scene.display(),
                    report.t_reached,
                    sim.span.t_end,
                    out.display()
                ));
            }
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
        Command::Linearize(args) => linearize::linearize_command(args),
        Command::Check { scene, limits } => {
            let sim = runner::load_simulation_with(&scene, &limits.limits(), false)?;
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
        Command::View {
            run_dir,
            max_values,
        } => {
            let run = undertow_plot::Run::load(&run_dir).map_err(|e| anyhow!("{e}"))?;
            let info = undertow_plot::replay_html(
                &run,
                &run_dir.join(undertow_plot::REPLAY_FILE),
                max_values,
            )
            .map_err(|e| anyhow!("{e}"))?;
            println!(
                "wrote {} ({} of {} rows as frames, stride {}, {} numbers, {} bytes)",
                info.path.display(),
                info.frames,
                info.rows,
                info.stride,
                info.values,
                info.bytes
            );
            Ok(())
        }
        Command::Animate { run_dir, frames } => {
            let run = undertow_plot::Run::load(&run_dir).map_err(|e| anyhow!("{e}"))?;
            let info = undertow_plot::side_animation(
                &run,
                &run_dir.join(undertow_plot::ANIMATION_FILE),
                frames,
                run.seabed_profile().as_deref(),
            )
            .map_err(|e| anyhow!("{e}"))?;
            println!(
                "wrote {} ({} frames, every {} rows, {} ms apart)",
                info.path.display(),
                info.frames,
                info.stride,
                info.delay_ms
            );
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
