//! Running one scene and writing what outputs.md promises.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use nalgebra::Vector3;
use serde_json::{json, Map, Value};
use undertow_core::Role;
use undertow_graph::{Graph, Recorder};
use undertow_ode::{Flow, Method, Stats};
use undertow_scene::{Figures, Limits, Simulation};

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Integrator counters.
    pub stats: Stats,
    /// Integration wall time \[s\] (not parsing or writing).
    pub wall_seconds: f64,
    /// The summary.json contents.
    pub summary: Value,
    /// Where the run was written.
    pub dir: PathBuf,
    /// The divergence message, if the run diverged (rows up to then are kept).
    pub diverged: Option<String>,
    /// The run was stopped by a signal (SIGINT or SIGTERM) before its end time.
    pub interrupted: bool,
    /// The last time the run reached (an accepted step) \[s\].
    pub t_reached: f64,
}

/// How a run is shown and stopped.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Show a progress bar on stderr (only when stderr is a terminal).
    pub progress: bool,
    /// Set (by a signal handler) to stop the run at its next step, as finished so far.
    pub stop: Option<Arc<AtomicBool>>,
}

/// Loads, validates and builds a scene with the default limits; errors name the file, line,
/// column and field.
pub fn load_simulation(path: &Path) -> Result<Simulation> {
    load_simulation_with(path, &Limits::default(), false)
}

/// [`load_simulation`] with every resource checked against `limits` (`nodes`: nodes.csv is
/// written even if the scene does not ask for it).
pub fn load_simulation_with(path: &Path, limits: &Limits, nodes: bool) -> Result<Simulation> {
    undertow_scene::load_simulation(path, limits, nodes).map_err(|e| anyhow!("{e}"))
}

/// A CSV file being written: its writes' errors name it (a full disk says which file).
struct Sink {
    path: PathBuf,
    w: BufWriter<File>,
}

impl Sink {
    fn create(path: PathBuf) -> Result<Self> {
        let f = File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        Ok(Self {
            path,
            w: BufWriter::with_capacity(1 << 16, f),
        })
    }

    fn flush(&mut self) -> Result<()> {
        self.w.flush().map_err(|e| named(&self.path, e))
    }
}

/// An I/O error that names the file it happened on.
fn named(path: &Path, e: std::io::Error) -> anyhow::Error {
    anyhow!("writing {}: {e}", path.display())
}

struct CsvRecorder {
    ts: Sink,
    nodes: Option<Sink>,
    shapes: Vec<undertow_graph::Shape>,
    names: Vec<String>,
    io_error: Option<anyhow::Error>,
    /// time spent formatting and writing rows \[s\], taken out of the integration wall time
    writing: f64,
    /// a row is formatted here first, then written whole: a stopped run ends on a whole row
    line: Vec<u8>,
    progress: Progress,
    stop: Option<Arc<AtomicBool>>,
    interrupted: bool,
    t_reached: f64,
}

impl CsvRecorder {
    fn write_row(&mut self, graph: &mut Graph, t: f64, y: &[f64], row: &[f64]) -> Result<()> {
        let line = &mut self.line;
        line.clear();
        let mut first = true;
        for v in row {
            if !first {
                line.push(b',');
            }
            first = false;
            write!(line, "{v}")?;
        }
        line.push(b'\n');
        self.ts
            .w
            .write_all(line)
            .map_err(|e| named(&self.ts.path, e))?;
        if let Some(w) = self.nodes.as_mut() {
            graph.shapes(t, y, &mut self.shapes);
            for (ci, pts) in &self.shapes {
                let name = &self.names[*ci];
                for (k, (p, active)) in pts.iter().enumerate() {
                    line.clear();
                    writeln!(
                        line,
                        "{t},{name},{k},{},{},{},{}",
                        p.x,
                        p.y,
                        p.z,
                        u8::from(*active)
                    )?;
                    w.w.write_all(line).map_err(|e| named(&w.path, e))?;
                }
            }
        }
        Ok(())
    }
}

/// The progress bar of a long run: simulated time reached and the real-time factor.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    duration: f64,
    start: Instant,
    steps: u64,
}

impl Progress {
    fn new(show: bool, duration: f64) -> Self {
        let bar = (show && std::io::IsTerminal::is_terminal(&std::io::stderr())).then(|| {
            let bar = indicatif::ProgressBar::new(1000);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {msg} [{elapsed_precise}]")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        Self {
            bar,
            duration,
            start: Instant::now(),
            steps: 0,
        }
    }

    fn step(&mut self, t: f64) {
        self.steps += 1;
        // formatting costs more than a cheap step: every 64th step is plenty for a terminal
        let Some(bar) = &self.bar else { return };
        if !self.steps.is_multiple_of(64) {
            return;
        }
        let wall = self.start.elapsed().as_secs_f64();
        bar.set_position((1000.0 * t / self.duration) as u64);
        bar.set_message(format!(
            "t = {t:.3} / {:.3} s, real-time factor {:.3}",
            self.duration,
            t / wall.max(1e-9)
        ));
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Recorder for CsvRecorder {
    fn row(&mut self, graph: &mut Graph, t: f64, y: &[f64], row: &[f64]) -> Flow {
        let start = Instant::now();
        let r = self.write_row(graph, t, y, row);
        self.writing += start.elapsed().as_secs_f64();
        match r {
            Ok(()) => Flow::Continue,
            Err(e) => {
                self.io_error = Some(e);
                Flow::Stop
            }
        }
    }

    fn step(&mut self, t: f64) -> Flow {
        self.t_reached = t;
        self.progress.step(t);
        if self
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
        {
            self.interrupted = true;
            return Flow::Stop;
        }
        Flow::Continue
    }
}

fn method_name(m: &Method) -> &'static str {
    match m {
        Method::Dopri5(_) => "dopri5",
        Method::Rk4 { .. } => "rk4",
        Method::SymplecticEuler { .. } => "symplectic_euler",
        Method::Implicit(s) => match s.scheme {
            undertow_ode::ImplicitScheme::Esdirk32 => "esdirk32",
            undertow_ode::ImplicitScheme::Esdirk43 => "esdirk43",
        },
    }
}

/// The implicit scheme's Newton steps (`None` for an explicit scheme).
fn newton_name(m: &Method) -> Option<&'static str> {
    match m {
        Method::Implicit(s) => Some(match s.newton {
            undertow_ode::NewtonIteration::Simplified => "simplified",
            undertow_ode::NewtonIteration::Anderson => "anderson",
            undertow_ode::NewtonIteration::Refreshed => "refreshed",
            undertow_ode::NewtonIteration::Predicted => "predicted",
            undertow_ode::NewtonIteration::PredictedOnce => "predicted_once",
        }),
        _ => None,
    }
}

/// Runs `sim` and writes timeseries.csv, summary.json and (if asked) nodes.csv into `out`.
pub fn run_simulation(sim: &mut Simulation, out: &Path, with_nodes: bool) -> Result<RunReport> {
    run_simulation_with(sim, out, with_nodes, &RunOptions::default())
}

/// [`run_simulation`], shown and stopped as `opts` says. The files are written into a new
/// directory beside `out` and moved into place when the run ends (finished, diverged or
/// stopped), replacing an earlier run there: `out` never mixes two runs' files.
pub fn run_simulation_with(
    sim: &mut Simulation,
    out: &Path,
    with_nodes: bool,
    opts: &RunOptions,
) -> Result<RunReport> {
    let staging = OutputDir::begin(out)?;
    let report = write_run(sim, staging.path(), with_nodes, opts);
    match report {
        Ok(mut r) => {
            staging.commit()?;
            r.dir = out.to_path_buf();
            Ok(r)
        }
        Err(e) => {
            staging.abandon();
            Err(e)
        }
    }
}

/// A run's files while they are written: a hidden directory beside the final one.
struct OutputDir {
    tmp: PathBuf,
    out: PathBuf,
}

/// Files an earlier run may have left in its directory: a directory holding anything else is
/// not replaced (`--out .` must not delete a user's files).
fn is_run_file(name: &str) -> bool {
    [".csv", ".json", ".png", ".md", ".gif"]
        .iter()
        .any(|ext| name.ends_with(ext))
}

impl OutputDir {
    fn begin(out: &Path) -> Result<Self> {
        if out.exists() {
            let entries =
                fs::read_dir(out).with_context(|| format!("reading {}", out.display()))?;
            for e in entries {
                let e = e.with_context(|| format!("reading {}", out.display()))?;
                let name = e.file_name().to_string_lossy().into_owned();
                let file = e.file_type().map(|t| t.is_file()).unwrap_or(false);
                if !file || !is_run_file(&name) {
                    return Err(anyhow!(
                        "--out {}: the directory holds `{name}`, which no run writes; a run \
                         replaces its output directory as a whole, so give a new or empty \
                         directory, or one an earlier run wrote",
                        out.display()
                    ));
                }
            }
        }
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).with_context(|| format!("creating {}", parent.display()))?;
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp).with_context(|| format!("removing {}", tmp.display()))?;
        }
        fs::create_dir(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(Self {
            tmp,
            out: out.to_path_buf(),
        })
    }

    fn path(&self) -> &Path {
        &self.tmp
    }

    /// Moves the new run into place: the earlier one is renamed away first, then removed.
    fn commit(self) -> Result<()> {
        let old = self.tmp.with_extension("old");
        let had_old = self.out.exists();
        if had_old {
            fs::rename(&self.out, &old)
                .with_context(|| format!("moving the earlier run {} away", self.out.display()))?;
        }
        fs::rename(&self.tmp, &self.out).with_context(|| {
            format!(
                "moving {} into place at {}",
                self.tmp.display(),
                self.out.display()
            )
        })?;
        if had_old {
            fs::remove_dir_all(&old).with_context(|| format!("removing {}", old.display()))?;
        }
        Ok(())
    }

    fn abandon(self) {
        let _ = fs::remove_dir_all(&self.tmp);
    }
}

/// The scene's controllers for summary.json: name, kind, sample period \[s\] and the input
/// and sensor ids each writes and reads (docs/outputs.md).
fn controllers_summary(setups: &[undertow_scene::controllers::ControllerSetup]) -> Value {
    use undertow_scene::controllers::ControllerSpec as C;
    let list = setups
        .iter()
        .map(|c| {
            let s = &c.spec;
            let kind = match s {
                C::Pid { .. } => "Pid",
                C::StationKeeping { .. } => "StationKeeping",
                C::HeadingAutopilot { .. } => "HeadingAutopilot",
                C::DepthAutopilot { .. } => "DepthAutopilot",
                C::ConstantTension { .. } => "ConstantTension",
                C::HeaveCompensation { .. } => "HeaveCompensation",
            };
            let (sensors, inputs) = s.ids();
            let ids = |v: Vec<(&str, String)>| v.into_iter().map(|(_, id)| id).collect::<Vec<_>>();
            json!({
                "name": s.name(),
                "kind": kind,
                "period": s.period(),
                "inputs": ids(inputs),
                "sensors": ids(sensors),
            })
        })
        .collect();
    Value::Array(list)
}

fn write_run(
    sim: &mut Simulation,
    out: &Path,
    with_nodes: bool,
    opts: &RunOptions,
) -> Result<RunReport> {
    let names = sim
        .graph
        .components()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    // a scene with controllers runs on the stepping simulator (crate::controlled)
    let controlled = crate::controlled::Controlled::new(sim)?;
    let header = match &controlled {
        Some(c) => c.columns().join(","),
        None => sim.graph.columns().join(","),
    };
    let mut ts = Sink::create(out.join("timeseries.csv"))?;
    writeln!(ts.w, "{header}").map_err(|e| named(&ts.path, e))?;
    let nodes = if with_nodes {
        let mut w = Sink::create(out.join("nodes.csv"))?;
        writeln!(w.w, "t,tether,node,x,y,z,released").map_err(|e| named(&w.path, e))?;
        Some(w)
    } else {
        None
    };
    let mut rec = CsvRecorder {
        ts,
        nodes,
        shapes: Vec::new(),
        names,
        io_error: None,
        writing: 0.0,
        line: Vec::with_capacity(1024),
        progress: Progress::new(opts.progress, sim.span.t_end - sim.span.t0),
        stop: opts.stop.clone(),
        interrupted: false,
        t_reached: sim.span.t0,
    };
    let mut y = sim.graph.initial_state();
    let seabed = crate::seabed_profile::seabed_profile(
        sim.terrain.as_ref().and_then(|t| t.seabed.as_ref()),
        &mut sim.graph,
        sim.span.t0,
        &y,
    );
    let start = Instant::now();
    let result = match controlled {
        Some(c) => c.run(sim, &mut rec),
        None => undertow_sim::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rec),
    };
    let wall = (start.elapsed().as_secs_f64() - rec.writing).max(0.0);
    rec.progress.finish();
    if let Some(e) = rec.io_error {
        return Err(e);
    }
    rec.ts.flush()?;
    if let Some(w) = rec.nodes.as_mut() {
        w.flush()?;
    }
    let (stats, diverged) = match result {
        Ok(s) => (s, None),
        Err(f) => (f.stats, Some(f.to_string())),
    };
    let duration = sim.span.t_end - sim.span.t0;
    let mut tethers = Map::new();
    let mut others = Map::new();
    for (c, (name, kv)) in sim
        .graph
        .components()
        .iter()
        .filter(|c| !c.summary().is_empty())
        .zip(sim.graph.summaries())
    {
        let obj: Map<String, Value> = kv.into_iter().map(|(k, v)| (k, json!(v))).collect();
        if c.role() == Role::Edge {
            tethers.insert(name, Value::Object(obj));
        } else {
            others.insert(name, Value::Object(obj));
        }
    }
    let current = sim
        .graph
        .env()
        .water
        .as_ref()
        .map(|w| w.current.velocity_at(&Vector3::zeros()))
        .map(|v| json!([v.x, v.y, v.z]));
    let summary = json!({
        "scene": sim.name,
        "duration": duration,
        "wall_seconds": wall,
        "wall_seconds_covers": "integration, including the RHS evaluations at output instants; not parsing, building, or formatting and writing rows",
        "realtime_factor": duration / wall.max(1e-12),
        "integrator": {
            "method": method_name(&sim.method),
            "newton": newton_name(&sim.method),
            "steps": stats.accepted,
            "rejected": stats.rejected,
            "rhs_evals": stats.rhs_evals,
            "jacobian_evals": stats.jacobian_evals,
            "factorizations": stats.factorizations,
            "newton_failures": stats.newton_failures,
            "linear_solves": stats.linear_solves,
            "jacobian_rhs_evals": stats.jacobian_rhs_evals,
            "cost_evaluation_equivalents": undertow_scene::run_cost(&sim.graph, &stats),
            "auto": sim.solver_choice,
        },
        "tethers": tethers,
        "bodies": others,
        "current_w": current,
        "diverged": diverged,
        "interrupted": rec.interrupted,
        "t_reached": if diverged.is_none() && !rec.interrupted { sim.span.t_end } else { rec.t_reached },
        "figures": sim.figures,
        "seabed_profile": seabed,
        "controllers": controllers_summary(&sim.controllers),
    });
    let sp = out.join("summary.json");
    fs::write(&sp, serde_json::to_string_pretty(&summary)? + "\n").map_err(|e| named(&sp, e))?;
    Ok(RunReport {
        stats,
        wall_seconds: wall,
        summary,
        dir: out.to_path_buf(),
        diverged,
        interrupted: rec.interrupted,
        t_reached: rec.t_reached,
    })
}

/// The figure set a run directory asks for: the `figures` field its `summary.json` carries (the
/// scene's `output.figures`); a run written before that field existed gets the complex set.
pub fn run_figure_set(run: &undertow_plot::Run) -> Result<Figures> {
    match run.summary().and_then(|s| s.raw.get("figures")) {
        None | Some(Value::Null) => Ok(Figures::Complex),
        Some(v) => serde_json::from_value(v.clone()).map_err(|e| {
            anyhow!(
                "{}: field `figures`: {e} (expected \"None\", \"Complex\" or {{\"Paper\": {{\"figure\": 5, \"bound\": 0.0003}}}})",
                run.dir().join(undertow_plot::SUMMARY_FILE).display()
            )
        }),
    }
}

/// Draws the figure set the run's scene asks for (`output.figures`, recorded in summary.json).
pub fn draw_run_figures(dir: &Path) -> Result<Vec<PathBuf>> {
    let run = undertow_plot::Run::load(dir).map_err(|e| anyhow!("{e}"))?;
    let set = run_figure_set(&run)?;
    draw_figures(&run, &set, dir)
}

/// Draws `set` of the run `run` into `dir`: the paper's set per tether (the first tether's files
/// unprefixed, the others' prefixed by the tether's name) or the whole complex.
pub fn draw_figures(run: &undertow_plot::Run, set: &Figures, dir: &Path) -> Result<Vec<PathBuf>> {
    let plot = |r: Result<Vec<PathBuf>, undertow_plot::PlotError>| r.map_err(|e| anyhow!("{e}"));
    match set {
        Figures::None => Ok(Vec::new()),
        Figures::Complex => plot(undertow_plot::complex_figures(
            run,
            &undertow_plot::ComplexOptions::of_run(run),
            dir,
        )),
        Figures::Paper { figure, bound } => {
            let prefix = format!("fig{figure}");
            let mut out = Vec::new();
            for (i, t) in run.tethers().iter().enumerate() {
                let p = if i == 0 {
                    prefix.clone()
                } else {
                    format!("{t}_{prefix}")
                };
                out.extend(plot(undertow_plot::paper_figures(run, t, &p, *bound, dir))?);
            }
            Ok(out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_names_the_file_it_could_not_write() {
        // /dev/full fails every write with ENOSPC, unprivileged
        let path = PathBuf::from("/dev/full");
        if !path.exists() {
            return;
        }
        let f = fs::OpenOptions::new().write(true).open(&path).unwrap();
        let mut sink = Sink {
            path: path.clone(),
            w: BufWriter::with_capacity(16, f),
        };
        let e = sink
            .w
            .write_all(&[b'x'; 64])
            .map_err(|e| named(&sink.path, e))
            .and_then(|()| sink.flush())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("writing /dev/full: "), "{e}");
        assert!(e.contains("No space left on device"), "{e}");
    }
}
