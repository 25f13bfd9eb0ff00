//! Speed, accuracy and stability of undertow's tether models and integrators.
//!
//! `undertow bench SCENE.ron --out DIR [--grid grid.ron]` ([`bench_command`]) runs the scene
//! over a grid of model variants and solver settings ([`grid::BenchGrid`]), in parallel, compares
//! every case with a converged reference run ([`errors`]), and writes `DIR/bench.csv`,
//! `DIR/pareto.png` (error against CPU time, log–log, the Pareto front dashed), `verdict.md` and
//! `bench.json`. With `--stability` it maps instead the largest stable fixed step against the
//! element count and the stiffness, and the adaptive solver's steps and rejections
//! ([`stability`]): `DIR/stability.csv`, `stability.png`, `stability_adaptive.png`.
//!
//! Cost is the CPU time of the thread that ran the case ([`cputime`]), so that cases measured in
//! the same run can be compared on a loaded machine; cases run in parallel on `--threads`
//! threads (default: every core), one case per thread at a time. Method and results:
//! `docs/performance.md`.
#![warn(missing_docs)]

use std::path::PathBuf;

use anyhow::{anyhow, Result};

pub mod bench;
pub mod case;
pub mod cputime;
pub mod errors;
pub mod grid;
pub mod pareto;
pub mod plain;
pub mod scaling;
pub mod stability;

pub use bench::{run_grid, BenchReport, CaseResult, CaseSpec, RunOptions};
pub use case::{run_case, variant, Probe, RunOutcome, Status, Trace};
pub use grid::{default_grid, load_grid, BenchGrid};

/// The arguments of `undertow bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// The scene file (RON) to run over the grid.
    pub scene: PathBuf,
    /// Output directory (created if missing): bench.csv, pareto.png, verdict.md, bench.json; or,
    /// with --stability, stability.csv, stability.png and stability_adaptive.png.
    #[arg(long)]
    pub out: PathBuf,
    /// The grid of model variants, solvers and tolerances (RON; see docs/performance.md).
    /// Default: the scene's model, the paper's regulator and LMS at 0.11, 4 and 40 times the
    /// end-link gain, DOPRI5 at rtol 1e-2 .. 1e-6.
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// Map stability instead: the largest stable fixed step against N and stiffness, and
    /// DOPRI5's steps and rejections against N (settings: the grid's `stability`).
    #[arg(long)]
    pub stability: bool,
    /// Timed repeats per case (the median is reported); default: the grid's (3).
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Worker threads running cases at the same time; default: every core (with --scaling:
    /// 1, cases in increasing N, so that the peak memory after a case is that case's).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Measure instead the cost per simulated second against the element count (settings: the
    /// grid's `scaling`, default N = 101 .. 100,001, implicit and DOPRI5, the first 1 s, 300 s
    /// CPU and 600 s wall per case): scaling.csv, scaling.json (the log-log slopes), scaling.png.
    #[arg(long, conflicts_with = "stability")]
    pub scaling: bool,
    /// Raise the scene's element limit (docs/limits.md; default 100,000, so N = 100,001 is
    /// refused without it), as `undertow run --max-elements`.
    #[arg(long)]
    pub max_elements: Option<u64>,
    /// With --scaling: run nothing; read the rows of a scaling.csv written before, refit and
    /// redraw them into --out.
    #[arg(long, requires = "scaling")]
    pub from_csv: Option<PathBuf>,
}

/// Runs `undertow bench`: the grid (or, with `--stability`, the stability map) and its outputs;
/// prints the files written and the verdict.
pub fn bench_command(args: BenchArgs) -> Result<()> {
    let scene = undertow_scene::load(&args.scene).map_err(|e| anyhow!("{e}"))?;
    let first = scene
        .tethers
        .first()
        .ok_or_else(|| anyhow!("{}: the scene has no tether to bench", args.scene.display()))?;
    let grid = match &args.grid {
        Some(p) => load_grid(p)?,
        None => default_grid(&first.model),
    };
    let threads = args.threads.unwrap_or_else(|| {
        if args.scaling {
            1
        } else {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        }
    });
    if args.repeats == Some(0) {
        return Err(anyhow!("--repeats 0: expected at least 1"));
    }
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    if args.scaling {
        let sgrid = grid.scaling.clone().unwrap_or_default();
        sgrid.check()?;
        let report = match &args.from_csv {
            Some(csv) => scaling::report_from_rows(
                scaling::read_csv(csv)?,
                &sgrid,
                grid::describe_model(&sgrid.model.unwrap_or(first.model)),
            ),
            None => scaling::run_scaling(&scene, &sgrid, threads, args.max_elements, progress)?,
        };
        for p in scaling::write_outputs(&report, &sgrid, &args.out)? {
            println!("wrote {}", p.display());
        }
        print!("{}", scaling::markdown(&report));
        return Ok(());
    }
    if args.stability {
        let sgrid = grid.stability.clone().unwrap_or_default();
        let report = stability::run_map(&scene, &sgrid, threads, progress)?;
        for p in stability::write_outputs(&report, &sgrid, &args.out)? {
            println!("wrote {}", p.display());
        }
        return Ok(());
    }
    let opts = RunOptions {
        threads,
        repeats: args.repeats,
        progress,
    };
    let report = run_grid(&scene, &grid, &opts)?;
    for p in bench::write_outputs(&report, &args.out)? {
        println!("wrote {}", p.display());
    }
    let unstable = report
        .cases
        .iter()
        .filter(|c| !c.status.is_finished())
        .count();
    println!(
        "{} cases ({} unstable) on {} threads; reference: {}",
        report.cases.len(),
        unstable,
        report.threads,
        report.reference.description
    );
    print!("{}", bench::verdict_markdown(&report));
    Ok(())
}
