//! The cost per simulated second against the element count N (`undertow bench --scaling`):
//! the scene with each N of the grid's `scaling` section, over the same window from its start,
//! with each scheme, every case under a CPU and a wall-time budget; the log-log slope of the
//! cost against N fitted by least squares; `scaling.csv`, `scaling.json`, `scaling.png`.
//!
//! A case that runs out of its budget is kept with the time it reached (status `cpu budget` or
//! `wall budget`); a case the scene's resource limits refuse (`docs/limits.md`) is kept with
//! the refusal. The cost is also kept at fixed instants (`marks`), so that the slope can be
//! fitted over a window every case of a scheme reached, even when the largest N did not finish.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use undertow_ode::{ImplicitSettings, Method};
use undertow_plot::{Series, SeriesStyle};
use undertow_scene::{SceneFile, TetherModelSpec};

use crate::case::{run_case_with, variant, Budget, Limits, Mark, Probe, Status};
use crate::grid::describe_model;
use crate::stability::{scheme_method, ADAPTIVE_SCHEMES};

/// Settings of the scaling run (the grid file's `scaling: Some(ScalingGrid(...))`; without
/// one, [`ScalingGrid::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScalingGrid {
    /// Element counts N (odd: the start triangle's apex on an element).
    #[serde(default = "default_elements")]
    pub elements: Vec<usize>,
    /// Schemes: any of "implicit" (simplified Newton), "implicit_anderson",
    /// "implicit_refreshed", "implicit_predicted" and "implicit_predicted_once" (the implicit
    /// scheme with `newton: Anderson` / `Refreshed` / `Predicted` / `PredictedOnce`), "dopri5".
    #[serde(default = "default_schemes")]
    pub schemes: Vec<String>,
    /// Relative tolerance of both schemes, dimensionless.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance (m, m/s).
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// The tether model (scene syntax); `None`: the scene's own.
    #[serde(default)]
    pub model: Option<TetherModelSpec>,
    /// The window: simulated time from the scene's start \[s\], the same for every N.
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// Instants \[s\] (within the window, increasing) at which each case's cost so far is kept.
    #[serde(default = "default_marks")]
    pub marks: Vec<f64>,
    /// CPU-time budget of one case \[s\] (its thread's CPU time).
    #[serde(default = "default_max_cpu_s")]
    pub max_cpu_s: f64,
    /// Wall-time budget of one case \[s\] (on a loaded machine it ends a case before its CPU
    /// budget does).
    #[serde(default = "default_max_wall_s")]
    pub max_wall_s: f64,
    /// Cases whose first run took less than this CPU time \[s\] are run `repeats` times and the
    /// median kept (the smallest N take milliseconds).
    #[serde(default = "default_repeat_below_s")]
    pub repeat_below_s: f64,
    /// Timed runs of a quick case (see `repeat_below_s`), >= 1.
    #[serde(default = "default_repeats")]
    pub repeats: usize,
}

fn default_elements() -> Vec<usize> {
    vec![101, 301, 1001, 3001, 10001, 30001, 100001]
}
/// The scheme names a scaling grid may list.
const SCHEMES: [&str; 6] = ADAPTIVE_SCHEMES;

fn default_schemes() -> Vec<String> {
    vec!["implicit".into(), "dopri5".into()]
}
fn default_rtol() -> f64 {
    1e-3
}
fn default_atol() -> f64 {
    1e-6
}
fn default_duration() -> f64 {
    1.0
}
fn default_marks() -> Vec<f64> {
    vec![0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
}
fn default_max_cpu_s() -> f64 {
    300.0
}
fn default_max_wall_s() -> f64 {
    600.0
}
fn default_repeat_below_s() -> f64 {
    1.0
}
fn default_repeats() -> usize {
    3
}

impl Default for ScalingGrid {
    fn default() -> Self {
        ScalingGrid {
            elements: default_elements(),
            schemes: default_schemes(),
            rtol: default_rtol(),
            atol: default_atol(),
            model: None,
            duration: default_duration(),
            marks: default_marks(),
            max_cpu_s: default_max_cpu_s(),
            max_wall_s: default_max_wall_s(),
            repeat_below_s: default_repeat_below_s(),
            repeats: default_repeats(),
        }
    }
}

impl ScalingGrid {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        let pos = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(anyhow!("scaling.{what} = {v}: expected a positive number"))
            }
        };
        pos("duration", self.duration)?;
        pos("max_cpu_s", self.max_cpu_s)?;
        pos("max_wall_s", self.max_wall_s)?;
        pos("atol", self.atol)?;
        if !(self.repeat_below_s >= 0.0 && self.repeat_below_s.is_finite()) {
            bail!(
                "scaling.repeat_below_s = {}: expected >= 0",
                self.repeat_below_s
            );
        }
        if !(self.rtol > 0.0 && self.rtol < 1.0) {
            bail!("scaling.rtol = {}: expected in (0, 1)", self.rtol);
        }
        if self.elements.is_empty() || self.elements.contains(&0) {
            bail!("scaling.elements: expected a non-empty list of counts >= 1");
        }
        if self.repeats == 0 {
            bail!("scaling.repeats = 0: expected at least 1");
        }
        for s in &self.schemes {
            if !SCHEMES.contains(&s.as_str()) {
                bail!(
                    "scaling.schemes: `{s}`: expected one of {}",
                    SCHEMES.map(|n| format!("\"{n}\"")).join(", ")
                );
            }
        }
        if self.schemes.is_empty() {
            bail!(
                "scaling.schemes: empty: expected some of {}",
                SCHEMES.map(|n| format!("\"{n}\"")).join(", ")
            );
        }
        let mut last = 0.0;
        for &m in &self.marks {
            if !(m > last && m <= self.duration) {
                bail!(
                    "scaling.marks: {m}: expected increasing instants in (0, duration = {}]",
                    self.duration
                );
            }
            last = m;
        }
        Ok(())
    }

    fn method(&self, scheme: &str) -> Method {
        // `check` has refused unknown names; the fallback is the plain implicit scheme.
        scheme_method(scheme, self.rtol, self.atol)
            .unwrap_or_else(|_| Method::Implicit(ImplicitSettings::new(self.rtol, self.atol)))
    }
}

/// One case: one N, one scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingRow {
    /// Element count N.
    pub elements: usize,
    /// One of the grid's `schemes` ("implicit", "implicit_refreshed", ..., "dopri5").
    pub scheme: String,
    /// "finished", "cpu budget", "wall budget", "unstable: ...", "refused: ..." (by the scene's
    /// limits or validation) or "error: ...".
    pub status: String,
    /// Simulated time reached \[s\].
    pub simulated: f64,
    /// CPU time of the case's thread \[s\] (median of the repeats).
    pub cpu_s: f64,
    /// Wall time \[s\] (of the run whose CPU time is the median; loaded machine).
    pub wall_s: f64,
    /// Timed runs.
    pub runs: usize,
    /// The integrator's counters.
    pub stats: undertow_ode::Stats,
    /// Largest |length error| over the accepted steps, dimensionless.
    pub max_abs_length_error: f64,
    /// The process's peak resident memory when the case ended \[bytes\] (`VmHWM`; a high-water
    /// mark of the whole process, so an upper bound of this case's own; 0 where unknown).
    pub peak_rss_bytes: u64,
    /// The cost at the grid's marks (of the run whose CPU time is the median).
    pub marks: Vec<Mark>,
}

impl ScalingRow {
    /// CPU seconds per simulated second (NaN if nothing was simulated).
    pub fn cpu_per_simulated_s(&self) -> f64 {
        if self.simulated > 0.0 {
            self.cpu_s / self.simulated
        } else {
            f64::NAN
        }
    }
}

/// A least-squares line log10(y) = a + b log10(x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerFit {
    /// The exponent b (the log-log slope).
    pub slope: f64,
    /// The prefactor 10^a (y at x = 1).
    pub prefactor: f64,
    /// Points used.
    pub points: usize,
}

/// Fits y = c x^b by least squares on (log10 x, log10 y) over the points with x, y finite and
/// positive; `None` with fewer than two such points or a single distinct x.
pub fn power_fit(points: &[(f64, f64)]) -> Option<PowerFit> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.log10(), y.log10()))
        .collect();
    let n = logs.len() as f64;
    if logs.len() < 2 {
        return None;
    }
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some(PowerFit {
        slope,
        prefactor: 10f64.powf(my - slope * mx),
        points: logs.len(),
    })
}

/// The fits of one scheme.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchemeFit {
    /// One of the grid's `schemes` ("implicit", "implicit_refreshed", ..., "dopri5").
    pub scheme: String,
    /// CPU per simulated second against N over every case's own window (finished cases cover
    /// the whole window; a case stopped by its budget, its start only).
    pub cpu_all: Option<PowerFit>,
    /// The same over the finished cases only.
    pub cpu_finished: Option<PowerFit>,
    /// The largest mark every case of the scheme that reached a mark reached \[s\]; `None`:
    /// no case reached one.
    pub common_mark: Option<f64>,
    /// The element counts left out of the common-window fits: cases that ran but stopped
    /// before the first mark.
    pub short_of_marks: Vec<usize>,
    /// CPU per simulated second against N over [0, common_mark], every case that ran.
    pub cpu_common: Option<PowerFit>,
    /// Accepted steps per simulated second against N over [0, common_mark].
    pub steps_common: Option<PowerFit>,
    /// The element counts the fits span (smallest, largest) among the cases that ran.
    pub span: Option<(usize, usize)>,
}

/// The whole scaling run.
#[derive(Debug, Clone)]
pub struct ScalingReport {
    /// One row per N and scheme, N increasing.
    pub rows: Vec<ScalingRow>,
    /// The fits, one per scheme.
    pub fits: Vec<SchemeFit>,
    /// The model as run.
    pub model: String,
    /// Worker threads.
    pub threads: usize,
}

/// The fits of `scheme` over `rows` (see [`SchemeFit`]).
pub fn fit_scheme(rows: &[ScalingRow], scheme: &str) -> SchemeFit {
    let ran: Vec<&ScalingRow> = rows
        .iter()
        .filter(|r| r.scheme == scheme && r.simulated > 0.0)
        .collect();
    let cpu_all = power_fit(
        &ran.iter()
            .map(|r| (r.elements as f64, r.cpu_per_simulated_s()))
            .collect::<Vec<_>>(),
    );
    let cpu_finished = power_fit(
        &ran.iter()
            .filter(|r| r.status == "finished")
            .map(|r| (r.elements as f64, r.cpu_per_simulated_s()))
            .collect::<Vec<_>>(),
    );
    // the largest mark that every case reached (of those that reached one)
    let common = ran
        .iter()
        .filter_map(|r| r.marks.last().map(|m| m.at))
        .fold(f64::INFINITY, f64::min);
    let common = common.is_finite().then_some(common);
    let short_of_marks = ran
        .iter()
        .filter(|r| r.marks.is_empty())
        .map(|r| r.elements)
        .collect();
    let at = |r: &ScalingRow, m: f64| r.marks.iter().find(|k| k.at == m).copied();
    let (cpu_common, steps_common) = match common {
        Some(m) => {
            let pts: Vec<(f64, Mark)> = ran
                .iter()
                .filter_map(|r| at(r, m).map(|k| (r.elements as f64, k)))
                .collect();
            (
                power_fit(
                    &pts.iter()
                        .map(|(n, k)| (*n, k.cpu_s / k.t))
                        .collect::<Vec<_>>(),
                ),
                power_fit(
                    &pts.iter()
                        .map(|(n, k)| (*n, k.steps as f64 / k.t))
                        .collect::<Vec<_>>(),
                ),
            )
        }
        None => (None, None),
    };
    let span = ran
        .iter()
        .map(|r| r.elements)
        .min()
        .zip(ran.iter().map(|r| r.elements).max());
    SchemeFit {
        scheme: scheme.to_string(),
        cpu_all,
        cpu_finished,
        common_mark: common,
        short_of_marks,
        cpu_common,
        steps_common,
        span,
    }
}

/// The process's peak resident set (`VmHWM` of /proc/self/status) \[bytes\]; 0 where unknown.
pub fn peak_rss_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// Runs one case (N, scheme), repeating a quick one.
fn run_one(
    scene: &SceneFile,
    grid: &ScalingGrid,
    model: &TetherModelSpec,
    n: usize,
    scheme: &str,
    scene_limits: &undertow_scene::Limits,
) -> ScalingRow {
    let mut s = variant(scene, model, Some(n));
    s.duration = grid.duration;
    s.output.nodes = false;
    s.output.figures = undertow_scene::Figures::None;
    s.output.dt = s.output.dt.min(grid.duration);
    let limits = Limits {
        length: crate::case::DIVERGED_LENGTH_ERROR,
        max_evals: None,
        max_cpu_s: Some(grid.max_cpu_s),
        max_wall_s: Some(grid.max_wall_s),
    };
    let method = grid.method(scheme);
    let mut row = ScalingRow {
        elements: n,
        scheme: scheme.to_string(),
        status: String::new(),
        simulated: 0.0,
        cpu_s: f64::NAN,
        wall_s: f64::NAN,
        runs: 0,
        stats: undertow_ode::Stats::default(),
        max_abs_length_error: f64::NAN,
        peak_rss_bytes: 0,
        marks: Vec::new(),
    };
    let probe = match Probe::last_element(&s) {
        Ok(p) => p,
        Err(e) => {
            row.status = format!("error: {e}");
            return row;
        }
    };
    let mut outs = Vec::new();
    loop {
        match run_case_with(&s, &method, probe, limits, scene_limits, &grid.marks) {
            Ok(o) => {
                let quick = o.cpu_seconds < grid.repeat_below_s && o.status.is_finished();
                outs.push(o);
                if !quick || outs.len() >= grid.repeats {
                    break;
                }
            }
            Err(e) => {
                let msg = format!("{e:#}");
                row.status = if msg.contains("expected at most") {
                    format!("refused: {msg}")
                } else {
                    format!("error: {msg}")
                };
                row.peak_rss_bytes = peak_rss_bytes();
                return row;
            }
        }
    }
    // the run whose CPU time is the median
    outs.sort_by(|a, b| a.cpu_seconds.total_cmp(&b.cpu_seconds));
    let runs = outs.len();
    let o = outs.swap_remove(runs / 2);
    row.status = match (&o.status, o.budget) {
        (Status::Finished, _) => "finished".into(),
        (Status::Budget, Some(Budget::Wall)) => "wall budget".into(),
        (Status::Budget, Some(Budget::Cpu)) => "cpu budget".into(),
        (Status::Budget, _) => "budget".into(),
        (Status::Unstable(m), _) => format!("unstable: {m}"),
    };
    row.simulated = o.t_reached;
    row.cpu_s = o.cpu_seconds;
    row.wall_s = o.wall_seconds;
    row.runs = runs;
    row.stats = o.stats;
    row.max_abs_length_error = o.max_abs_length_error;
    row.marks = o.marks;
    row.peak_rss_bytes = peak_rss_bytes();
    row
}

/// Runs every case on `threads` threads (one case per thread; with one thread in increasing
/// N, so that the process's peak memory after a case is that case's); `max_elements` raises
/// the scene's element limit (`undertow run --max-elements`).
pub fn run_scaling(
    scene: &SceneFile,
    grid: &ScalingGrid,
    threads: usize,
    max_elements: Option<u64>,
    progress: bool,
) -> Result<ScalingReport> {
    grid.check()?;
    let tether = scene
        .tethers
        .first()
        .ok_or_else(|| anyhow!("the scene has no tether to scale"))?;
    let model = grid.model.unwrap_or(tether.model);
    let mut scene_limits = undertow_scene::Limits::default();
    if let Some(m) = max_elements {
        scene_limits.max_elements = m;
    }
    let mut jobs: Vec<(usize, String)> = Vec::new();
    for &n in &grid.elements {
        for s in &grid.schemes {
            jobs.push((n, s.clone()));
        }
    }
    jobs.sort_by_key(|j| j.0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("starting the worker threads")?;
    let pb = if progress {
        let pb = indicatif::ProgressBar::new(jobs.len() as u64);
        if let Ok(st) = indicatif::ProgressStyle::with_template(
            "scaling [{elapsed_precise}] {bar:40} {pos}/{len} cases",
        ) {
            pb.set_style(st);
        }
        pb
    } else {
        indicatif::ProgressBar::hidden()
    };
    let rows: Vec<ScalingRow> = if threads <= 1 {
        jobs.iter()
            .map(|(n, s)| {
                let r = run_one(scene, grid, &model, *n, s, &scene_limits);
                pb.inc(1);
                r
            })
            .collect()
    } else {
        // the largest N first: they take longest
        let mut order: Vec<usize> = (0..jobs.len()).collect();
        order.reverse();
        let mut done: Vec<(usize, ScalingRow)> = pool.install(|| {
            order
                .par_iter()
                .map(|&i| {
                    let (n, s) = &jobs[i];
                    let r = run_one(scene, grid, &model, *n, s, &scene_limits);
                    pb.inc(1);
                    (i, r)
                })
                .collect()
        });
        done.sort_by_key(|(i, _)| *i);
        done.into_iter().map(|(_, r)| r).collect()
    };
    pb.finish_and_clear();
    let fits = grid.schemes.iter().map(|s| fit_scheme(&rows, s)).collect();
    Ok(ScalingReport {
        rows,
        fits,
        model: describe_model(&model),
        threads: threads.max(1),
    })
}

/// The columns of scaling.csv (documented in docs/performance.md).
pub const CSV_COLUMNS: &[&str] = &[
    "elements",
    "scheme",
    "status",
    "simulated_s",
    "cpu_s",
    "wall_s",
    "runs",
    "cpu_per_simulated_s",
    "steps",
    "rejected",
    "newton_failures",
    "rhs_evals",
    "jacobians",
    "factorizations",
    "steps_per_simulated_s",
    "max_abs_length_error",
    "peak_rss_mb",
    "marks",
];

fn q(s: &str) -> String {
    if s.contains(',') || s.contains('"') || s.contains('\n') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn fit_json(f: &Option<PowerFit>) -> serde_json::Value {
    match f {
        Some(f) => {
            serde_json::json!({"slope": f.slope, "prefactor": f.prefactor, "points": f.points})
        }
        None => serde_json::Value::Null,
    }
}

/// Writes scaling.csv, scaling.json and scaling.png (CPU seconds per simulated second against
/// N, log-log, one line per scheme over the common window, with a dashed line of slope 1) and
/// scaling_steps.png (accepted steps per simulated second) into `dir`.
pub fn write_outputs(
    report: &ScalingReport,
    grid: &ScalingGrid,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let path = dir.join("scaling.csv");
    let mut w = std::io::BufWriter::new(
        fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?,
    );
    writeln!(w, "{}", CSV_COLUMNS.join(","))?;
    for r in &report.rows {
        let marks: Vec<String> = r
            .marks
            .iter()
            .map(|m| {
                format!(
                    "{}:{:.6}:{:.6e}:{}:{}",
                    m.at, m.t, m.cpu_s, m.steps, m.rhs_evals
                )
            })
            .collect();
        let st = &r.stats;
        let per_s = |v: f64| {
            if r.simulated > 0.0 {
                format!("{:.6e}", v / r.simulated)
            } else {
                String::new()
            }
        };
        writeln!(
            w,
            "{},{},{},{},{:.6e},{:.6e},{},{},{},{},{},{},{},{},{},{:.6e},{:.1},{}",
            r.elements,
            r.scheme,
            q(&r.status),
            r.simulated,
            r.cpu_s,
            r.wall_s,
            r.runs,
            per_s(r.cpu_s),
            st.accepted,
            st.rejected,
            st.newton_failures,
            st.rhs_evals,
            st.jacobian_evals,
            st.factorizations,
            per_s(st.accepted as f64),
            r.max_abs_length_error,
            r.peak_rss_bytes as f64 / 1048576.0,
            q(&marks.join(" "))
        )?;
    }
    w.flush()?;
    written.push(path);

    let path = dir.join("scaling.json");
    let fits: Vec<serde_json::Value> = report
        .fits
        .iter()
        .map(|f| {
            serde_json::json!({
                "scheme": f.scheme,
                "cpu_per_simulated_s_all": fit_json(&f.cpu_all),
                "cpu_per_simulated_s_finished": fit_json(&f.cpu_finished),
                "common_mark_s": f.common_mark,
                "elements_short_of_the_first_mark": f.short_of_marks,
                "cpu_per_simulated_s_common_window": fit_json(&f.cpu_common),
                "steps_per_simulated_s_common_window": fit_json(&f.steps_common),
                "elements_span": f.span,
            })
        })
        .collect();
    let json = serde_json::json!({
        "model": report.model,
        "threads": report.threads,
        "window_s": grid.duration,
        "rtol": grid.rtol,
        "atol": grid.atol,
        "max_cpu_s": grid.max_cpu_s,
        "max_wall_s": grid.max_wall_s,
        "cost_clock": if crate::cputime::cpu_clock_available() { "thread CPU time (/proc/thread-self/schedstat)" } else { "wall time (no thread CPU clock)" },
        "fits": fits,
    });
    fs::write(&path, serde_json::to_string_pretty(&json)?)
        .with_context(|| format!("writing {}", path.display()))?;
    written.push(path);

    // the charts: over the common window of each scheme (every case comparable), and the
    // whole-window value of each finished case as points
    let mut cpu_series = Vec::new();
    let mut step_series = Vec::new();
    for f in &report.fits {
        let rows: Vec<&ScalingRow> = report
            .rows
            .iter()
            .filter(|r| r.scheme == f.scheme && r.simulated > 0.0)
            .collect();
        if let Some(m) = f.common_mark {
            let pts = |g: &dyn Fn(&Mark) -> f64| -> Vec<(f64, f64)> {
                rows.iter()
                    .filter_map(|r| {
                        r.marks
                            .iter()
                            .find(|k| k.at == m)
                            .map(|k| (r.elements as f64, g(k)))
                    })
                    .collect()
            };
            let slope =
                |p: &Option<PowerFit>| p.map_or("-".to_string(), |p| format!("{:.2}", p.slope));
            cpu_series.push(Series {
                label: format!("{}, first {m} s (slope {})", f.scheme, slope(&f.cpu_common)),
                points: pts(&|k| k.cpu_s / k.t),
                style: SeriesStyle::LinePoints,
            });
            step_series.push(Series {
                label: format!(
                    "{}, first {m} s (slope {})",
                    f.scheme,
                    slope(&f.steps_common)
                ),
                points: pts(&|k| k.steps as f64 / k.t),
                style: SeriesStyle::LinePoints,
            });
        }
        let own: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.elements as f64, r.cpu_per_simulated_s()))
            .collect();
        if !own.is_empty() && f.common_mark != Some(grid.duration) {
            cpu_series.push(Series {
                label: format!(
                    "{}, own window (up to {} s or the budget; slope {})",
                    f.scheme,
                    grid.duration,
                    f.cpu_all
                        .map_or("-".to_string(), |p| format!("{:.2}", p.slope))
                ),
                points: own,
                style: SeriesStyle::Dashed,
            });
        }
    }
    // a line of slope 1 through the first scheme's smallest N
    if let Some(first) = cpu_series.first().and_then(|s| s.points.first()).copied() {
        let n_max = report.rows.iter().map(|r| r.elements).max().unwrap_or(1) as f64;
        cpu_series.push(Series {
            label: "slope 1 (cost linear in N)".into(),
            points: vec![first, (n_max, first.1 * n_max / first.0)],
            style: SeriesStyle::Dashed,
        });
    }
    for (file, title, y, series) in [
        (
            "scaling.png",
            "CPU seconds per simulated second against N",
            "CPU s per simulated s",
            &cpu_series,
        ),
        (
            "scaling_steps.png",
            "Accepted steps per simulated second against N",
            "accepted steps per simulated s",
            &step_series,
        ),
    ] {
        if series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        let path = dir.join(file);
        undertow_plot::xy_chart(
            &path,
            &format!("{title} (rtol {:e})", grid.rtol),
            "elements N",
            y,
            series,
            true,
            true,
        )
        .map_err(|e| anyhow!("{e}"))?;
        written.push(path);
    }
    Ok(written)
}

/// Splits one CSV line into fields (double quotes around a field with commas or quotes, `""`
/// inside for a quote), as [`write_outputs`] writes them.
fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Reads the rows of a `scaling.csv` back (to refit and redraw without running:
/// `undertow bench --scaling --from-csv`); errors name the file, line and column.
pub fn read_csv(path: &Path) -> Result<Vec<ScalingRow>> {
    let text = fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    if header != CSV_COLUMNS.join(",") {
        bail!(
            "{}:1: the header is not scaling.csv's: expected `{}`",
            path.display(),
            CSV_COLUMNS.join(",")
        );
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let f = split_csv(line);
        let at = |c: usize| -> Result<&str> {
            f.get(c).map(String::as_str).ok_or_else(|| {
                anyhow!(
                    "{}:{}: no column `{}`",
                    path.display(),
                    i + 2,
                    CSV_COLUMNS[c]
                )
            })
        };
        let num = |c: usize| -> Result<f64> {
            let v = at(c)?;
            if v.is_empty() {
                return Ok(f64::NAN);
            }
            v.parse::<f64>().map_err(|_| {
                anyhow!(
                    "{}:{}: {} = `{v}`: expected a number",
                    path.display(),
                    i + 2,
                    CSV_COLUMNS[c]
                )
            })
        };
        let int = |c: usize| -> Result<u64> { Ok(num(c)?.max(0.0) as u64) };
        let mut marks = Vec::new();
        for m in at(17)?.split_whitespace() {
            let p: Vec<&str> = m.split(':').collect();
            let v = |k: usize| p.get(k).and_then(|x| x.parse::<f64>().ok());
            match (v(0), v(1), v(2), v(3), v(4)) {
                (Some(at), Some(t), Some(cpu_s), Some(steps), Some(evals)) => marks.push(Mark {
                    at,
                    t,
                    cpu_s,
                    wall_s: f64::NAN,
                    rhs_evals: evals as u64,
                    steps: steps as u64,
                }),
                _ => bail!(
                    "{}:{}: marks: `{m}`: expected at:t:cpu_s:steps:rhs_evals",
                    path.display(),
                    i + 2
                ),
            }
        }
        rows.push(ScalingRow {
            elements: int(0)? as usize,
            scheme: at(1)?.to_string(),
            status: at(2)?.to_string(),
            simulated: num(3)?,
            cpu_s: num(4)?,
            wall_s: num(5)?,
            runs: int(6)? as usize,
            stats: undertow_ode::Stats {
                accepted: int(8)?,
                rejected: int(9)?,
                newton_failures: int(10)?,
                rhs_evals: int(11)?,
                jacobian_evals: int(12)?,
                factorizations: int(13)?,
                ..Default::default()
            },
            max_abs_length_error: num(15)?,
            peak_rss_bytes: (num(16)? * 1048576.0).max(0.0) as u64,
            marks,
        });
    }
    Ok(rows)
}

/// The report of rows read back with [`read_csv`]: the fits of each scheme in `grid`.
pub fn report_from_rows(rows: Vec<ScalingRow>, grid: &ScalingGrid, model: String) -> ScalingReport {
    let fits = grid.schemes.iter().map(|s| fit_scheme(&rows, s)).collect();
    ScalingReport {
        rows,
        fits,
        model,
        threads: 0,
    }
}

/// The table of docs/performance.md: one line per N and scheme (CPU and counts per simulated
/// second), then the fits.
pub fn markdown(report: &ScalingReport) -> String {
    let mut s = String::from(
        "| N | scheme | status | simulated s | CPU s | CPU s per simulated s | steps (rejected; Newton) | RHS evaluations | Jacobians | factorizations | max \\|length error\\| | peak RSS, MB |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &report.rows {
        let st = &r.stats;
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {} ({}; {}) | {} | {} | {} | {:.2e} % | {:.0} |\n",
            r.elements,
            r.scheme,
            r.status.split(':').next().unwrap_or(""),
            r.simulated,
            r.cpu_s,
            r.cpu_per_simulated_s(),
            st.accepted,
            st.rejected,
            st.newton_failures,
            st.rhs_evals,
            st.jacobian_evals,
            st.factorizations,
            r.max_abs_length_error * 100.0,
            r.peak_rss_bytes as f64 / 1048576.0
        ));
    }
    for f in &report.fits {
        let show = |p: &Option<PowerFit>| {
            p.map_or("-".into(), |p| {
                format!("{:.3} ({} points)", p.slope, p.points)
            })
        };
        s.push_str(&format!(
            "\n{}: slope of CPU per simulated second, first {} s (every case that got there{}): {}; whole window, finished cases: {}; every case over its own window: {}; steps per simulated second, first {} s: {}\n",
            f.scheme,
            f.common_mark.map_or("-".into(), |m| m.to_string()),
            if f.short_of_marks.is_empty() {
                String::new()
            } else {
                format!(", not N = {:?}", f.short_of_marks)
            },
            show(&f.cpu_common),
            show(&f.cpu_finished),
            show(&f.cpu_all),
            f.common_mark.map_or("-".into(), |m| m.to_string()),
            show(&f.steps_common),
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use undertow_ode::NewtonIteration;

    #[test]
    fn scaling_schemes_map_to_their_methods_and_unknown_names_are_refused() {
        let mut g = ScalingGrid {
            schemes: SCHEMES.iter().map(|s| s.to_string()).collect(),
            ..ScalingGrid::default()
        };
        g.check().unwrap();
        let newton = |s: &str| match g.method(s) {
            Method::Implicit(i) => Some(i.newton),
            _ => None,
        };
        assert_eq!(newton("implicit"), Some(NewtonIteration::Simplified));
        assert_eq!(
            newton("implicit_refreshed"),
            Some(NewtonIteration::Refreshed)
        );
        assert_eq!(
            newton("implicit_predicted_once"),
            Some(NewtonIteration::PredictedOnce)
        );
        assert_eq!(newton("dopri5"), None);
        g.schemes.push("rk4".into());
        let e = g.check().unwrap_err().to_string();
        assert!(
            e.contains("`rk4`") && e.contains("implicit_refreshed"),
            "{e}"
        );
    }

    #[test]
    fn slope_fit_recovers_an_exact_power_law_to_rounding() {
        // y = 3e-5 N^1.17 at the grid's counts: slope and prefactor exact to rounding
        let pts: Vec<(f64, f64)> = default_elements()
            .iter()
            .map(|&n| (n as f64, 3e-5 * (n as f64).powf(1.17)))
            .collect();
        let f = power_fit(&pts).unwrap();
        assert!((f.slope - 1.17).abs() < 1e-12, "{}", f.slope);
        assert!((f.prefactor / 3e-5 - 1.0).abs() < 1e-10, "{}", f.prefactor);
        assert_eq!(f.points, default_elements().len());
    }

    #[test]
    fn slope_fit_of_symmetric_noise_about_a_line_is_the_line() {
        // log-symmetric factors 2 and 1/2 on alternate points of N^1 (two pairs at mirrored
        // positions) leave the least-squares slope at 1: sum (x - mean) e = 0
        let xs = [1e2, 1e3, 1e4, 1e5];
        let ys = [1e2 * 2.0, 1e3 * 0.5, 1e4 * 0.5, 1e5 * 2.0];
        let pts: Vec<(f64, f64)> = xs.iter().zip(ys).map(|(x, y)| (*x, y)).collect();
        let f = power_fit(&pts).unwrap();
        assert!((f.slope - 1.0).abs() < 1e-12, "{}", f.slope);
    }

    #[test]
    fn slope_fit_skips_non_positive_points_and_needs_two_distinct_counts() {
        assert!(power_fit(&[(10.0, 1.0)]).is_none());
        assert!(power_fit(&[(10.0, 1.0), (10.0, 2.0)]).is_none());
        let f = power_fit(&[(10.0, 1.0), (100.0, 100.0), (1000.0, 0.0), (f64::NAN, 1.0)]).unwrap();
        assert_eq!(f.points, 2);
        assert!((f.slope - 2.0).abs() < 1e-12);
    }

    fn row(n: usize, status: &str, cpu: f64, sim: f64, marks: &[(f64, f64)]) -> ScalingRow {
        ScalingRow {
            elements: n,
            scheme: "implicit".into(),
            status: status.into(),
            simulated: sim,
            cpu_s: cpu,
            wall_s: cpu,
            runs: 1,
            stats: undertow_ode::Stats::default(),
            max_abs_length_error: 0.0,
            peak_rss_bytes: 0,
            marks: marks
                .iter()
                .map(|&(at, c)| Mark {
                    at,
                    t: at,
                    cpu_s: c,
                    wall_s: c,
                    rhs_evals: 0,
                    steps: n as u64,
                })
                .collect(),
        }
    }

    #[test]
    fn scaling_csv_reads_back_the_rows_it_was_written_from() {
        let dir = std::env::temp_dir().join(format!("undertow-scaling-{}", std::process::id()));
        let mut a = row(101, "finished", 0.5, 1.0, &[(0.1, 0.05), (1.0, 0.5)]);
        a.stats.accepted = 57;
        a.stats.jacobian_evals = 9;
        let mut b = row(
            100001,
            "refused: x = 1, \"y\": expected at most 2",
            f64::NAN,
            0.0,
            &[],
        );
        b.scheme = "dopri5".into();
        let grid = ScalingGrid::default();
        let report = report_from_rows(vec![a, b], &grid, "m".into());
        write_outputs(&report, &grid, &dir).unwrap();
        let back = read_csv(&dir.join("scaling.csv")).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].elements, 101);
        assert_eq!(back[0].stats.accepted, 57);
        assert_eq!(back[0].stats.jacobian_evals, 9);
        assert_eq!(back[0].marks.len(), 2);
        assert!((back[0].marks[1].cpu_s - 0.5).abs() < 1e-12);
        assert_eq!(back[1].status, report.rows[1].status);
        assert!(back[1].cpu_s.is_nan() && back[1].marks.is_empty());
    }

    #[test]
    fn the_common_window_is_the_largest_mark_every_case_reached() {
        // cost exactly N^1.5 per simulated second at every mark; the largest N was stopped by
        // its budget after the 0.1 s mark: the common fit uses 0.1 s and is exact
        let c = |n: f64, t: f64| 1e-6 * n.powf(1.5) * t;
        let rows = vec![
            row(
                101,
                "finished",
                c(101.0, 1.0),
                1.0,
                &[(0.1, c(101.0, 0.1)), (1.0, c(101.0, 1.0))],
            ),
            row(
                1001,
                "finished",
                c(1001.0, 1.0),
                1.0,
                &[(0.1, c(1001.0, 0.1)), (1.0, c(1001.0, 1.0))],
            ),
            row(
                10001,
                "cpu budget",
                c(10001.0, 0.3),
                0.3,
                &[(0.1, c(10001.0, 0.1))],
            ),
        ];
        let f = fit_scheme(&rows, "implicit");
        assert_eq!(f.common_mark, Some(0.1));
        assert!((f.cpu_common.unwrap().slope - 1.5).abs() < 1e-12);
        assert!((f.cpu_finished.unwrap().slope - 1.5).abs() < 1e-12);
        assert_eq!(f.cpu_finished.unwrap().points, 2);
        assert!((f.cpu_all.unwrap().slope - 1.5).abs() < 1e-12);
        // N steps by each mark: steps per simulated second N / 0.1, slope 1
        assert!((f.steps_common.unwrap().slope - 1.0).abs() < 1e-12);
        assert_eq!(f.span, Some((101, 10001)));
        assert!(f.short_of_marks.is_empty());
        // a case stopped before the first mark is left out of the common-window fits (listed)
        let mut more = rows.clone();
        more.push(row(100001, "wall budget", 60.0, 0.002, &[]));
        let g = fit_scheme(&more, "implicit");
        assert_eq!(g.common_mark, Some(0.1));
        assert_eq!(g.short_of_marks, vec![100001]);
        assert!((g.cpu_common.unwrap().slope - 1.5).abs() < 1e-12);
        assert_eq!(g.cpu_all.unwrap().points, 4);
    }
}
