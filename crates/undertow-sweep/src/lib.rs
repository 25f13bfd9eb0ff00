//! Parameter sweeps of a scene: any scene value by path, as a full grid, a list of cases or
//! seeded random samples; per case the metrics asked for, its status and its cost, one row in
//! `sweep.csv`. Cases run in parallel (rayon), a sweep can be split into shards (Slurm array
//! jobs) and joined again, and a sweep that stopped goes on where it was. docs/sweeps.md.
#![warn(missing_docs)]

use std::path::PathBuf;

use anyhow::{anyhow, bail, Result};

pub mod metrics;
pub mod path;
pub mod run;
pub mod spec;
pub mod table;

pub use metrics::MetricError;
pub use path::PathError;
pub use run::{run_sweep, CaseError, Outcome, Plan, Report, Shard, ShardError};
pub use spec::{Case, Metric, Stat, SweepFile};
pub use table::{merge, Table};

/// `undertow sweep`: run a sweep, or join its shards (`undertow sweep merge`).
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// The scene file (RON) every case starts from.
    #[arg(required = true)]
    scene: Option<PathBuf>,
    /// The sweep file (RON, docs/sweeps.md): the cases and the metrics.
    #[arg(long, required = true)]
    grid: Option<PathBuf>,
    /// Output directory: sweep.csv, sweep.json. Cases already recorded there are not run again.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Run only shard I of N (from 0): the cases whose number modulo N is I.
    #[arg(long, default_value = "0/1")]
    shard: Shard,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Debug, clap::Subcommand)]
enum SweepCommand {
    /// Join the sweep.csv of shard directories into one table in case order.
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the joined sweep.csv and sweep.json.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs `undertow sweep ...`.
pub fn sweep_command(args: SweepArgs) -> Result<()> {
    if let Some(SweepCommand::Merge { dirs, out }) = args.command {
        let m = merge(&dirs, &out)?;
        println!("wrote {} ({} cases)", m.path.display(), m.rows);
        if !m.missing.is_empty() {
            bail!(
                "{} cases of the sweep are in none of the shards: {:?}",
                m.missing.len(),
                m.missing
            );
        }
        return Ok(());
    }
    let need = |o: Option<PathBuf>, what: &str| o.ok_or_else(|| anyhow!("{what} is required"));
    let scene = need(args.scene, "SCENE")?;
    let grid = need(args.grid, "--grid")?;
    let out = need(args.out, "--out")?;
    let plan = Plan::new(&scene, &grid)?;
    let r = run_sweep(&plan, &out, args.shard, args.threads, true)?;
    println!(
        "wrote {}: {} cases in shard {}/{} ({} already recorded, {} run in {:.2} s wall), {} not ok",
        r.table.display(),
        r.in_shard,
        args.shard.index,
        args.shard.count,
        r.resumed,
        r.ran,
        r.wall_seconds,
        r.not_ok
    );
    Ok(())
}
