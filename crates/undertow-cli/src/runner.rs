//! Running one scene and writing what outputs.md promises.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use nalgebra::Vector3;
use serde_json::{json, Map, Value};
use undertow_core::Role;
use undertow_graph::{Graph, Recorder};
use undertow_ode::{Flow, Method, Stats};
use undertow_scene::{Figures, Simulation};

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
}

/// Loads, validates and builds a scene; errors name the file, line, column and field.
pub fn load_simulation(path: &Path) -> Result<Simulation> {
    let scene = undertow_scene::load(path).map_err(|e| anyhow!("{e}"))?;
    undertow_scene::build(&scene).map_err(|e| anyhow!("{}: {e}", path.display()))
}

struct CsvRecorder {
    ts: BufWriter<File>,
    nodes: Option<BufWriter<File>>,
    shapes: Vec<undertow_graph::Shape>,
    names: Vec<String>,
    io_error: Option<std::io::Error>,
    /// time spent formatting and writing rows \[s\], taken out of the integration wall time
    writing: f64,
}

impl CsvRecorder {
    fn write_row(
        &mut self,
        graph: &mut Graph,
        t: f64,
        y: &[f64],
        row: &[f64],
    ) -> std::io::Result<()> {
        let mut first = true;
        for v in row {
            if !first {
                self.ts.write_all(b",")?;
            }
            first = false;
            write!(self.ts, "{v}")?;
        }
        self.ts.write_all(b"\n")?;
        if let Some(w) = self.nodes.as_mut() {
            graph.shapes(t, y, &mut self.shapes);
            for (ci, pts) in &self.shapes {
                let name = &self.names[*ci];
                for (k, (p, active)) in pts.iter().enumerate() {
                    writeln!(
                        w,
                        "{t},{name},{k},{},{},{},{}",
                        p.x,
                        p.y,
                        p.z,
                        u8::from(*active)
                    )?;
                }
            }
        }
        Ok(())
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

/// Runs `sim` and writes timeseries.csv, summary.json and (if asked) nodes.csv into `out`.
pub fn run_simulation(sim: &mut Simulation, out: &Path, with_nodes: bool) -> Result<RunReport> {
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let ts_path = out.join("timeseries.csv");
    let mut ts = BufWriter::new(
        File::create(&ts_path).with_context(|| format!("creating {}", ts_path.display()))?,
    );
    writeln!(ts, "{}", sim.graph.columns().join(","))?;
    let nodes = if with_nodes {
        let p = out.join("nodes.csv");
        let mut w =
            BufWriter::new(File::create(&p).with_context(|| format!("creating {}", p.display()))?);
        writeln!(w, "t,tether,node,x,y,z,released")?;
        Some(w)
    } else {
        None
    };
    let names = sim
        .graph
        .components()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let mut rec = CsvRecorder {
        ts,
        nodes,
        shapes: Vec::new(),
        names,
        io_error: None,
        writing: 0.0,
    };
    let mut y = sim.graph.initial_state();
    let start = Instant::now();
    let result = undertow_graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rec);
    let wall = (start.elapsed().as_secs_f64() - rec.writing).max(0.0);
    rec.ts.flush()?;
    if let Some(w) = rec.nodes.as_mut() {
        w.flush()?;
    }
    if let Some(e) = rec.io_error {
        return Err(anyhow!("writing {}: {e}", out.display()));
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
            "steps": stats.accepted,
            "rejected": stats.rejected,
            "rhs_evals": stats.rhs_evals,
            "jacobian_evals": stats.jacobian_evals,
            "factorizations": stats.factorizations,
        },
        "tethers": tethers,
        "bodies": others,
        "current_w": current,
        "diverged": diverged,
        "figures": sim.figures,
    });
    let sp = out.join("summary.json");
    fs::write(&sp, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("writing {}", sp.display()))?;
    Ok(RunReport {
        stats,
        wall_seconds: wall,
        summary,
        dir: out.to_path_buf(),
        diverged,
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
            &undertow_plot::ComplexOptions::default(),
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
