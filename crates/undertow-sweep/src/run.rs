//! Running a sweep: the cases of one shard in parallel (rayon), each recorded in `sweep.csv` as
//! it finishes, cases already recorded skipped.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context, Result};
use serde_json::Value as Tree;
use undertow_bench::cputime::Stopwatch;
use undertow_scene::{BuildFailure, SceneError, SceneFile};

use crate::metrics::{Gauges, MetricError};
use crate::path::{self, PathError};
use crate::spec::{Case, SweepFile};
use crate::table::{Appender, Meta, Table, TABLE, TAIL};

/// Which share of the cases a run takes: case `i` belongs to shard `i % count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

/// A `--shard` not written `I/N` with 0 <= I < N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--shard {0}: expected I/N with 0 <= I < N (e.g. 0/4)")]
pub struct ShardError(pub String);

impl std::str::FromStr for Shard {
    type Err = ShardError;

    fn from_str(s: &str) -> Result<Self, ShardError> {
        let bad = || ShardError(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// A sweep ready to run: the scene as a tree, the sweep file and its cases.
#[derive(Debug, Clone)]
pub struct Plan {
    scene_file: String,
    source: String,
    base: Tree,
    grid_file: String,
    /// The sweep file.
    pub sweep: SweepFile,
    /// Every case of the sweep (all shards).
    pub cases: Vec<Case>,
    /// sweep.csv's header.
    pub header: Vec<String>,
}

/// Why a case could not run to its end (its row's `failed` message).
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// A swept value cannot be set where its path points.
    #[error(transparent)]
    Path(#[from] PathError),
    /// A swept value has no serde tree (a non-finite number...).
    #[error("value {value}: {source}")]
    Value {
        /// The value, as RON's debug form.
        value: String,
        /// serde_json's reason.
        source: serde_json::Error,
    },
    /// The tree with the case's values is not a scene file's.
    #[error("{file}: the swept scene: {source}")]
    Scene {
        /// The scene file.
        file: String,
        /// serde's reason.
        source: serde_json::Error,
    },
    /// The swept scene fails validation (a swept value is shown as the sweep's).
    #[error(transparent)]
    Invalid(SceneError),
    /// The swept scene cannot be built.
    #[error("{file}: {source}")]
    Build {
        /// The scene file.
        file: String,
        /// What the builder refused.
        source: BuildFailure,
    },
    /// A metric's column or summary entry is missing.
    #[error(transparent)]
    Metric(#[from] MetricError),
}

/// How a case ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The metrics, in the sweep file's order (NaN where the case failed).
    pub metrics: Vec<f64>,
    /// `ok`, `diverged` (metrics over the rows up to the divergence) or `failed`.
    pub status: &'static str,
    /// RHS evaluations.
    pub rhs_evals: u64,
    /// CPU seconds of the case's thread: setting up, validating, building and running.
    pub cpu_seconds: f64,
    /// Why it diverged or failed; empty when ok.
    pub message: String,
}

fn to_tree(v: &ron::Value) -> Result<Tree, CaseError> {
    serde_json::to_value(v).map_err(|source| CaseError::Value {
        value: format!("{v:?}"),
        source,
    })
}

/// A parameter value as sweep.csv writes it: RON text.
pub fn show(v: &ron::Value) -> String {
    ron::to_string(v).unwrap_or_else(|_| format!("{v:?}"))
}

impl Plan {
    /// Reads the scene and the sweep file and checks every path against the scene, so that a
    /// path that does not exist stops the sweep before any case runs.
    pub fn new(scene: &Path, grid: &Path) -> Result<Plan> {
        let scene_file = scene.display().to_string();
        let source = fs::read_to_string(scene)
            .with_context(|| format!("{scene_file}: cannot read the scene"))?;
        let parsed = undertow_scene::load::parse_unvalidated(&source, &scene_file)
            .map_err(|e| anyhow!("{e}"))?;
        let base = serde_json::to_value(&parsed)?;
        let sweep = SweepFile::load(grid)?;
        let grid_file = grid.display().to_string();
        for p in sweep.paths() {
            path::resolve(&base, &p).map_err(|e| anyhow!("{grid_file}: {e}"))?;
        }
        let cases = sweep.cases();
        let mut header = vec!["case".to_string()];
        header.extend(sweep.paths());
        header.extend(sweep.metrics.iter().map(|m| m.label()));
        header.extend(TAIL.map(String::from));
        let plan = Plan {
            scene_file,
            source,
            base,
            grid_file,
            sweep,
            cases,
            header,
        };
        plan.check_metrics()?;
        Ok(plan)
    }

    /// Checks the metrics' columns on the scene as written, when it is valid as it is (a scene
    /// may be valid only with the sweep's values: then every case checks them).
    fn check_metrics(&self) -> Result<()> {
        let Ok(scene) = undertow_scene::parse(&self.source, &self.scene_file) else {
            return Ok(());
        };
        let Ok(sim) = undertow_scene::build(&scene) else {
            return Ok(());
        };
        Gauges::new(&self.sweep.metrics, &sim.graph)
            .map_err(|e| anyhow!("{}: {e}", self.grid_file))?;
        Ok(())
    }

    /// The scene of `case`: the file's tree with the case's values set, validated as a scene
    /// file is (the error of a swept value shows that value).
    pub fn scene(&self, case: &Case) -> Result<SceneFile, CaseError> {
        let mut tree = self.base.clone();
        let mut set = Vec::new();
        for (p, v) in self.sweep.paths().iter().zip(&case.values) {
            let canonical = path::set(&mut tree, p, to_tree(v)?)?;
            set.push((canonical, show(v)));
        }
        let scene: SceneFile = serde_json::from_value(tree).map_err(|source| CaseError::Scene {
            file: self.scene_file.clone(),
            source,
        })?;
        let issues = undertow_scene::load::check(&scene, &self.source, &self.scene_file);
        if let Some(mut e) = issues.into_iter().next() {
            if let Some((_, v)) = set.iter().find(|(c, _)| e.field.starts_with(c.as_str())) {
                e.value = format!("{v} (set by the sweep)");
            }
            return Err(CaseError::Invalid(e));
        }
        Ok(scene)
    }

    /// Runs one case to its end on the calling thread.
    pub fn run_case(&self, case: &Case) -> Outcome {
        let watch = Stopwatch::start();
        let n = self.sweep.metrics.len();
        let mut out = Outcome {
            metrics: vec![f64::NAN; n],
            status: "failed",
            rhs_evals: 0,
            cpu_seconds: 0.0,
            message: String::new(),
        };
        let result = (|| -> Result<(), CaseError> {
            let scene = self.scene(case)?;
            let mut sim = undertow_scene::build(&scene).map_err(|source| CaseError::Build {
                file: self.scene_file.clone(),
                source,
            })?;
            let mut gauges = Gauges::new(&self.sweep.metrics, &sim.graph)?;
            let mut y = sim.graph.initial_state();
            let run =
                undertow_sim::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut gauges);
            let (stats, diverged) = match run {
                Ok(s) => (s, None),
                Err(f) => (f.stats, Some(f.to_string())),
            };
            out.rhs_evals = stats.rhs_evals;
            out.metrics = gauges.values(&self.sweep.metrics, &sim.graph)?;
            match diverged {
                None => out.status = "ok",
                Some(m) => {
                    out.status = "diverged";
                    out.message = m;
                }
            }
            Ok(())
        })();
        if let Err(e) = result {
            out.status = "failed";
            out.message = e.to_string();
        }
        out.cpu_seconds = watch.stop().0;
        out
    }

    /// The case number and parameter values: the start of the case's row.
    fn key(case: &Case) -> Vec<String> {
        let mut r = vec![case.id.to_string()];
        r.extend(case.values.iter().map(show));
        r
    }

    /// A case's row in sweep.csv.
    pub fn row(&self, case: &Case, o: &Outcome) -> Vec<String> {
        let mut r = Self::key(case);
        r.extend(o.metrics.iter().map(|m| m.to_string()));
        r.push(o.status.to_string());
        r.push(o.rhs_evals.to_string());
        r.push(format!("{:.6}", o.cpu_seconds));
        r.push(o.message.clone());
        r
    }
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct Report {
    /// The table.
    pub table: PathBuf,
    /// Cases of this shard.
    pub in_shard: usize,
    /// Cases found already recorded and not run again.
    pub resumed: usize,
    /// Cases run now.
    pub ran: usize,
    /// Of all the shard's cases, how many are not `ok`.
    pub not_ok: usize,
    /// Wall time of the cases run now \[s\].
    pub wall_seconds: f64,
}

/// A relative estimate of a case's cost (for ordering, never reported): the number of moving
/// entries (tether elements, six per body) times the steps the solver will take over the
/// scene's duration. A fixed step gives them directly; an adaptive one takes the larger of
/// the accuracy limit (DOPRI5's steps grow as tol^(-1/5)) and the stability limit of the
/// stiffest link, ω = √(k / ρ_l) / l_link for end springs or LMS links of stiffness k (an
/// explicit scheme's stability boundary about 3.3 / ω per step).
pub fn estimated_cost(scene: &SceneFile) -> f64 {
    use undertow_scene::{Ends, Solver, TetherModelSpec};
    let entries: usize =
        scene.tethers.iter().map(|t| t.elements).sum::<usize>() + 6 * scene.bodies.len() + 1;
    let stiffest = scene
        .tethers
        .iter()
        .map(|t| {
            let links = t.elements as f64 + 1.0;
            let l = t.length / links;
            let k = match &t.model {
                TetherModelSpec::Aceam {
                    ends: Ends::Spring { k },
                    ..
                } => *k,
                TetherModelSpec::LumpedMass { stiffness, .. } => *stiffness,
                _ => 0.0,
            };
            (k / t.linear_density).sqrt() / l
        })
        .fold(0.0, f64::max);
    let rate = match scene.solver {
        Solver::Rk4 { h } | Solver::SymplecticEuler { h } => 1.0 / h,
        Solver::Dopri5 { rtol, .. } | Solver::Auto { rtol, .. } => {
            (10.0 * rtol.powf(-0.2)).max(stiffest / 3.3)
        }
        // implicit: stiffness costs Newton work, not steps
        Solver::Implicit { rtol, .. } => 10.0 * rtol.powf(-0.2),
    };
    entries as f64 * scene.duration * rate
}

/// Runs the cases of `shard` that `out/sweep.csv` does not already hold, on `threads` threads
/// (default: one per core), appending each row as it finishes; at the end the table is written
/// again in case order.
pub fn run_sweep(
    plan: &Plan,
    out: &Path,
    shard: Shard,
    threads: Option<usize>,
    progress: bool,
) -> Result<Report> {
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let meta = Meta {
        scene: plan.scene_file.clone(),
        grid: plan.grid_file.clone(),
        cases_total: plan.cases.len(),
        shard: (shard.index, shard.count),
        header: plan.header.clone(),
    };
    let table_path = out.join(TABLE);
    let mut table = Table::new(plan.header.clone());
    if table_path.exists() {
        let old = Table::load(&table_path)?;
        let recorded = Meta::load(out).ok();
        if old.header != plan.header || recorded.as_ref().is_some_and(|m| *m != meta) {
            bail!(
                "{} holds another sweep (its header or sweep.json differ): use another --out",
                out.display()
            );
        }
        // Keep only rows whose parameters are this sweep's (the sweep file may have changed).
        let params = plan.sweep.paths().len();
        for (id, row) in old.rows {
            let Some(case) = plan.cases.get(id) else {
                continue;
            };
            if row[..=params] == Plan::key(case)[..] && id % shard.count == shard.index {
                table.rows.insert(id, row);
            }
        }
    }
    meta.save(out)?;
    // Rewritten whole: drops a line cut short by a killed run before appending after it.
    table.save(&table_path)?;
    let mine: Vec<&Case> = plan
        .cases
        .iter()
        .filter(|c| c.id % shard.count == shard.index)
        .collect();
    let todo: Vec<&Case> = mine
        .iter()
        .copied()
        .filter(|c| !table.rows.contains_key(&c.id))
        .collect();
    let resumed = mine.len() - todo.len();
    let appender = Mutex::new(Appender::open(&table_path)?);
    let done = Mutex::new((Vec::new(), None::<std::io::Error>));
    let total = todo.len();
    let start = std::time::Instant::now();
    // Longest first (an estimate, `estimated_cost`): with the longest cases started last, the
    // tail of a sweep is one thread finishing them while the others idle. Threads take the
    // cases from one queue in that order; the table is keyed by case id, so its order and the
    // resume semantics do not depend on the order cases run in.
    let mut queue: Vec<(f64, &Case)> = todo
        .iter()
        .map(|&c| (plan.scene(c).map_or(0.0, |s| estimated_cost(&s)), c))
        .collect();
    queue.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.id.cmp(&b.1.id)));
    let next = AtomicUsize::new(0);
    let job = |case: &Case| {
        let o = plan.run_case(case);
        let row = plan.row(case, &o);
        let written = appender.lock().map(|mut a| a.push(&row));
        let mut d = done.lock().unwrap_or_else(|p| p.into_inner());
        if let Ok(Err(e)) = written {
            d.1.get_or_insert(e);
        }
        if progress {
            eprintln!(
                "case {} ({}/{total}): {} in {:.2} s CPU{}",
                case.id,
                d.0.len() + 1,
                o.status,
                o.cpu_seconds,
                if o.message.is_empty() {
                    String::new()
                } else {
                    format!(": {}", o.message)
                }
            );
        }
        d.0.push((case.id, row));
    };
    let work = || {
        rayon::scope(|s| {
            for _ in 0..rayon::current_num_threads().min(queue.len()) {
                s.spawn(|_| loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((_, case)) = queue.get(i) else {
                        break;
                    };
                    job(case);
                });
            }
        });
    };
    match threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| anyhow!("--threads {t}: {e}"))?
            .install(work),
        None => work(),
    }
    let wall_seconds = start.elapsed().as_secs_f64();
    let (rows, io_error) = done.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = io_error {
        bail!("writing {}: {e}", table_path.display());
    }
    let ran = rows.len();
    table.rows.extend(rows);
    table.save(&table_path)?;
    let status = plan.header.len() - TAIL.len();
    let not_ok = table.rows.values().filter(|r| r[status] != "ok").count();
    Ok(Report {
        table: table_path,
        in_shard: mine.len(),
        resumed,
        ran,
        not_ok,
        wall_seconds,
    })
}
