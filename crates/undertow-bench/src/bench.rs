//! The accuracy and cost grid: every case against the reference, the Pareto front, the verdict.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use rayon::prelude::*;
use serde_json::{json, Value};
use undertow_ode::{Dopri5Settings, Method, Stats};
use undertow_plot::{Series, SeriesStyle};
use undertow_scene::{SceneFile, TetherModelSpec};

use crate::case::{run_case, variant, Limits, Probe, Status, Trace};
use crate::cputime::{cpu_clock_available, machine, median};
use crate::errors::{compare, CaseErrors};
use crate::grid::{describe_model, BenchGrid, SolverCase};
use crate::pareto;

/// One case of the grid: a model variant, an element count and a solver setting.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSpec {
    /// The variant's name (from the grid).
    pub model_name: String,
    /// The tether model.
    pub model: TetherModelSpec,
    /// Element count N.
    pub elements: usize,
    /// Solver and setting.
    pub solver: SolverCase,
}

/// A finished (or stopped) case with its cost and errors.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// What was run.
    pub spec: CaseSpec,
    /// How the (first) run ended.
    pub status: Status,
    /// Integrator counters of the first run (every repeat is identical).
    pub stats: Stats,
    /// CPU seconds of each timed run, in run order (one run only if the case was unstable).
    pub cpu_runs: Vec<f64>,
    /// Median CPU seconds over the runs.
    pub cpu_seconds: f64,
    /// Median wall seconds over the runs.
    pub wall_seconds: f64,
    /// Errors against the reference (NaN if the case did not finish).
    pub errors: CaseErrors,
}

/// The reference run and how converged it is.
#[derive(Debug, Clone)]
pub struct ReferenceReport {
    /// "Aceam(Exact, ...) N=101, dopri5 rtol=1e-10 atol=1e-13".
    pub description: String,
    /// Its counters.
    pub stats: Stats,
    /// Its CPU seconds (one run).
    pub cpu_seconds: f64,
    /// The check run (same model, looser tolerance) against the reference: errors below these
    /// are not resolved by this reference.
    pub check: CaseErrors,
    /// The check run's description.
    pub check_description: String,
    /// The reference trace.
    pub trace: Trace,
}

/// A competitor of the default model in the verdict: one model variant, or a family of them
/// (every LMS variant run with an explicit scheme: at each accuracy, its cheapest stiffness).
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The model's name, or the family's ("LMS, explicit schemes").
    pub name: String,
    /// One row per point of the competitor's Pareto front.
    pub rows: Vec<VerdictRow>,
}

/// The cost of a competitor at one of its Pareto points, and the default model's at the same
/// accuracy.
#[derive(Debug, Clone, PartialEq)]
pub struct VerdictRow {
    /// The competitor's headline error at this point (see [`CaseErrors::error`]).
    pub level: f64,
    /// The competitor's CPU seconds at this point.
    pub cpu: f64,
    /// The case that achieved it ("lms-40k dopri5 rtol=1e-3").
    pub case: String,
    /// The default model's least CPU seconds at an error at most `level` (`None`: no default
    /// case is that accurate).
    pub default_cpu: Option<f64>,
}

impl VerdictRow {
    /// How many times cheaper the default model is at this accuracy (`cpu / default_cpu`).
    pub fn ratio(&self) -> Option<f64> {
        self.default_cpu.map(|d| self.cpu / d)
    }
}

impl Verdict {
    /// The competitor's most accurate point (the last of its front), if it has any.
    pub fn best(&self) -> Option<&VerdictRow> {
        self.rows.last()
    }

    /// The competitor's least CPU seconds at an error at most `level` (`None`: not reached).
    pub fn cpu_at(&self, level: f64) -> Option<f64> {
        self.rows
            .iter()
            .filter(|r| r.level <= level)
            .map(|r| r.cpu)
            .min_by(f64::total_cmp)
    }
}

/// Everything a grid run produced.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// The scene's name.
    pub scene: String,
    /// The grid's default model.
    pub default_model: String,
    /// The reference.
    pub reference: ReferenceReport,
    /// Every case, in grid order.
    pub cases: Vec<CaseResult>,
    /// The default model against each other model (and the LMS family).
    pub verdict: Vec<Verdict>,
    /// Worker threads that ran cases at the same time.
    pub threads: usize,
    /// The accuracy levels of the verdict (headline error, dimensionless).
    pub levels: Vec<f64>,
}

impl BenchReport {
    /// The default model's least CPU seconds at an error at most `level`.
    pub fn default_cpu_at(&self, level: f64) -> Option<f64> {
        let pts: Vec<(f64, f64)> =
            finished(&self.cases, |c| c.spec.model_name == self.default_model)
                .map(|c| (c.cpu_seconds, c.errors.error))
                .collect();
        pareto::cost_at(&pts, level)
    }
}

/// Options of a grid run that are not in the grid file.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads (cases run in parallel, each on one thread).
    pub threads: usize,
    /// Timed repeats per case (overrides the grid's).
    pub repeats: Option<usize>,
    /// Show a progress bar on stderr.
    pub progress: bool,
}

/// The cases of `grid` for `scene`, in order: model, element count, solver.
pub fn cases(scene: &SceneFile, grid: &BenchGrid) -> Vec<CaseSpec> {
    let n0 = scene.tethers.first().map_or(1, |t| t.elements);
    let mut ns = vec![n0];
    for &n in &grid.elements {
        if !ns.contains(&n) {
            ns.push(n);
        }
    }
    let mut out = Vec::new();
    for m in &grid.models {
        let sweeps = m.solvers.as_ref().unwrap_or(&grid.solvers);
        for &n in &ns {
            for s in sweeps {
                for solver in s.cases() {
                    out.push(CaseSpec {
                        model_name: m.name.clone(),
                        model: m.model,
                        elements: n,
                        solver,
                    });
                }
            }
        }
    }
    out
}

fn progress_bar(total: u64, show: bool, what: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {bar:40} {pos}/{len} runs (eta {eta})",
    ) {
        pb.set_style(style);
    }
    pb.set_prefix(what.to_string());
    pb
}

/// Runs the reference, then every case of `grid` on `opts.threads` threads, and compares.
pub fn run_grid(scene: &SceneFile, grid: &BenchGrid, opts: &RunOptions) -> Result<BenchReport> {
    grid.check()?;
    let probe = Probe::last_element(scene)?;
    let n0 = scene.tethers[0].elements;
    let repeats = opts.repeats.unwrap_or(grid.repeats).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .context("starting the worker threads")?;
    let r = &grid.reference;
    let ref_scene = variant(scene, &r.model, None);
    let check_rtol = r.check_rtol.unwrap_or(10.0 * r.rtol);
    let check_atol = r.atol * check_rtol / r.rtol;
    let ref_method = Method::Dopri5(Dopri5Settings::new(r.rtol, r.atol));
    let check_method = Method::Dopri5(Dopri5Settings::new(check_rtol, check_atol));
    let (ref_out, check_out) = pool.install(|| {
        rayon::join(
            || run_case(&ref_scene, &ref_method, probe, Limits::GRID),
            || run_case(&ref_scene, &check_method, probe, Limits::GRID),
        )
    });
    let (ref_out, check_out) = (ref_out?, check_out?);
    let describe = |rtol: f64, atol: f64| {
        format!(
            "{} N={n0}, dopri5 rtol={rtol:e} atol={atol:e}",
            describe_model(&r.model)
        )
    };
    if let Status::Unstable(why) = &ref_out.status {
        return Err(anyhow!(
            "the reference run ({}) did not finish: {why}",
            describe(r.rtol, r.atol)
        ));
    }
    let check = match &check_out.status {
        Status::Finished | Status::Budget => compare(
            &check_out.trace,
            &ref_out.trace,
            check_out.max_abs_length_error,
        )
        .map_err(|e| anyhow!("reference check: {e}"))?,
        Status::Unstable(_) => CaseErrors::unfinished(check_out.max_abs_length_error),
    };
    let reference = ReferenceReport {
        description: describe(r.rtol, r.atol),
        stats: ref_out.stats,
        cpu_seconds: ref_out.cpu_seconds,
        check,
        check_description: describe(check_rtol, check_atol),
        trace: ref_out.trace,
    };

    let specs = cases(scene, grid);
    let pb = progress_bar((specs.len() * repeats) as u64, opts.progress, "bench");
    let results: Vec<Result<CaseResult>> = pool.install(|| {
        specs
            .par_iter()
            .map(|spec| {
                let r = run_one(scene, spec, repeats, probe, &reference.trace, &pb);
                r.with_context(|| {
                    format!(
                        "case {} N={} {}",
                        spec.model_name,
                        spec.elements,
                        spec.solver.label()
                    )
                })
            })
            .collect()
    });
    pb.finish_and_clear();
    let cases = results.into_iter().collect::<Result<Vec<_>>>()?;
    let verdict = verdict(&cases, &grid.default_model, grid);
    Ok(BenchReport {
        scene: scene.name.clone(),
        default_model: grid.default_model.clone(),
        reference,
        cases,
        verdict,
        threads: opts.threads.max(1),
        levels: grid.verdict_levels.clone(),
    })
}

fn run_one(
    scene: &SceneFile,
    spec: &CaseSpec,
    repeats: usize,
    probe: Probe,
    reference: &Trace,
    pb: &indicatif::ProgressBar,
) -> Result<CaseResult> {
    let s = variant(scene, &spec.model, Some(spec.elements));
    let method = spec.solver.method();
    let first = run_case(&s, &method, probe, Limits::GRID)?;
    pb.inc(1);
    let mut cpu = vec![first.cpu_seconds];
    let mut wall = vec![first.wall_seconds];
    if first.status.is_finished() {
        for _ in 1..repeats {
            let o = run_case(&s, &method, probe, Limits::GRID)?;
            cpu.push(o.cpu_seconds);
            wall.push(o.wall_seconds);
            pb.inc(1);
        }
    } else {
        pb.inc(repeats as u64 - 1);
    }
    let errors = if first.status.is_finished() {
        compare(&first.trace, reference, first.max_abs_length_error).map_err(|e| anyhow!(e))?
    } else {
        CaseErrors::unfinished(first.max_abs_length_error)
    };
    Ok(CaseResult {
        spec: spec.clone(),
        status: first.status,
        stats: first.stats,
        cpu_seconds: median(&cpu),
        wall_seconds: median(&wall),
        cpu_runs: cpu,
        errors,
    })
}

fn finished<'a>(
    cases: &'a [CaseResult],
    keep: impl Fn(&CaseResult) -> bool + 'a,
) -> impl Iterator<Item = &'a CaseResult> + 'a {
    cases
        .iter()
        .filter(move |c| c.status.is_finished() && c.errors.error.is_finite() && keep(c))
}

/// The verdict: for each other model (and for the family of LMS variants run with explicit
/// schemes), at each point of its Pareto front, its cost against the default model's least cost
/// at the same or better accuracy.
pub fn verdict(cases: &[CaseResult], default_model: &str, grid: &BenchGrid) -> Vec<Verdict> {
    let def: Vec<(f64, f64)> = finished(cases, |c| c.spec.model_name == default_model)
        .map(|c| (c.cpu_seconds, c.errors.error))
        .collect();
    let compete = |name: String, keep: &dyn Fn(&CaseResult) -> bool| {
        let mine: Vec<&CaseResult> = finished(cases, keep).collect();
        let pts: Vec<(f64, f64)> = mine
            .iter()
            .map(|c| (c.cpu_seconds, c.errors.error))
            .collect();
        let rows = pareto::front(&pts)
            .into_iter()
            .map(|i| VerdictRow {
                level: pts[i].1,
                cpu: pts[i].0,
                case: format!(
                    "{} N={} {}",
                    mine[i].spec.model_name,
                    mine[i].spec.elements,
                    mine[i].spec.solver.label()
                ),
                default_cpu: pareto::cost_at(&def, pts[i].1),
            })
            .collect();
        Verdict { name, rows }
    };
    let mut out: Vec<Verdict> = grid
        .models
        .iter()
        .filter(|m| m.name != default_model)
        .map(|m| {
            compete(m.name.clone(), &|c: &CaseResult| {
                c.spec.model_name == m.name
            })
        })
        .collect();
    let is_lms = |c: &CaseResult| matches!(c.spec.model, TetherModelSpec::LumpedMass { .. });
    let lms_models = grid
        .models
        .iter()
        .filter(|m| {
            matches!(m.model, TetherModelSpec::LumpedMass { .. }) && m.name != default_model
        })
        .count();
    if lms_models > 1 {
        out.push(compete(
            "LMS, explicit schemes (any stiffness)".into(),
            &|c: &CaseResult| {
                is_lms(c) && c.spec.model_name != default_model && !c.spec.solver.is_implicit()
            },
        ));
        out.push(compete(
            "LMS, implicit scheme (any stiffness)".into(),
            &|c: &CaseResult| {
                is_lms(c) && c.spec.model_name != default_model && c.spec.solver.is_implicit()
            },
        ));
    }
    out
}

fn csv_field(s: &str) -> String {
    if s.contains(',') || s.contains('"') || s.contains('\n') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The columns of bench.csv, in order (documented in docs/performance.md).
pub const CSV_COLUMNS: &[&str] = &[
    "model",
    "model_spec",
    "elements",
    "scheme",
    "setting",
    "atol",
    "status",
    "cpu_s",
    "wall_s",
    "cpu_s_min",
    "cpu_s_max",
    "repeats",
    "rhs_evals",
    "steps",
    "rejected",
    "max_abs_length_error",
    "rms_tension_error_from_n",
    "max_tension_error_from_n",
    "rms_tension_error_to_n",
    "max_tension_error_to_n",
    "rms_node_error_m",
    "error",
    "on_front",
    "reference",
    "message",
    "jacobians",
    "factorizations",
    "newton_failures",
];

/// One number read off a case (an error, dimensionless).
type OfCase<'a> = &'a dyn Fn(&CaseResult) -> f64;

/// Each case's (CPU seconds, `error`); NaN for both where the case did not finish.
fn cpu_and(report: &BenchReport, error: OfCase) -> Vec<(f64, f64)> {
    report
        .cases
        .iter()
        .map(|c| {
            if c.status.is_finished() {
                (c.cpu_seconds, error(c))
            } else {
                (f64::NAN, f64::NAN)
            }
        })
        .collect()
}

/// Writes bench.csv, bench.json, verdict.md, reference.csv (the reference run's trace),
/// pareto.png and pareto_length.png into `dir`; returns the paths written.
pub fn write_outputs(report: &BenchReport, dir: &Path) -> Result<Vec<PathBuf>> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let headline = |c: &CaseResult| c.errors.error;
    let front = pareto::front(&cpu_and(report, &headline));

    // bench.csv
    let path = dir.join("bench.csv");
    let mut w = std::io::BufWriter::new(
        fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?,
    );
    writeln!(w, "{}", CSV_COLUMNS.join(","))?;
    for (i, c) in report.cases.iter().enumerate() {
        let (status, message) = match &c.status {
            Status::Finished => ("finished", String::new()),
            Status::Unstable(m) => ("unstable", m.clone()),
            Status::Budget => ("budget", String::new()),
        };
        let atol = c
            .spec
            .solver
            .atol()
            .map_or(String::new(), |a| format!("{a:e}"));
        let min = c.cpu_runs.iter().copied().fold(f64::INFINITY, f64::min);
        let max = c.cpu_runs.iter().copied().fold(0.0, f64::max);
        let e = &c.errors;
        let fields = [
            csv_field(&c.spec.model_name),
            csv_field(&describe_model(&c.spec.model)),
            c.spec.elements.to_string(),
            c.spec.solver.scheme().to_string(),
            format!("{:e}", c.spec.solver.setting()),
            atol,
            status.to_string(),
            format!("{:.6e}", c.cpu_seconds),
            format!("{:.6e}", c.wall_seconds),
            format!("{min:.6e}"),
            format!("{max:.6e}"),
            c.cpu_runs.len().to_string(),
            c.stats.rhs_evals.to_string(),
            c.stats.accepted.to_string(),
            c.stats.rejected.to_string(),
            format!("{:.6e}", e.max_abs_length_error),
            format!("{:.6e}", e.rms_tension_from),
            format!("{:.6e}", e.max_tension_from),
            format!("{:.6e}", e.rms_tension_to),
            format!("{:.6e}", e.max_tension_to),
            format!("{:.6e}", e.rms_node),
            format!("{:.6e}", e.error),
            u8::from(front.contains(&i)).to_string(),
            csv_field(&report.reference.description),
            csv_field(&message),
            c.stats.jacobian_evals.to_string(),
            c.stats.factorizations.to_string(),
            c.stats.newton_failures.to_string(),
        ];
        writeln!(w, "{}", fields.join(","))?;
    }
    w.flush()?;
    written.push(path);

    // pareto.png (headline error) and pareto_length.png (length error) against CPU seconds,
    // one series per model, the front over all models dashed
    let models: Vec<String> = {
        let mut v: Vec<String> = Vec::new();
        for c in &report.cases {
            if !v.contains(&c.spec.model_name) {
                v.push(c.spec.model_name.clone());
            }
        }
        v
    };
    let series_of = |y: &dyn Fn(&CaseResult) -> f64| -> Vec<Series> {
        models
            .iter()
            .map(|m| {
                Series::points(
                    m.clone(),
                    report
                        .cases
                        .iter()
                        .filter(|c| &c.spec.model_name == m && c.status.is_finished())
                        .map(|c| (c.cpu_seconds, y(c)))
                        .collect(),
                )
            })
            .collect()
    };
    let charts: [(&str, &str, &str, OfCase); 2] = [
        (
            "pareto.png",
            "tension error against CPU time",
            "RMS tension error (worse end) / RMS reference tension, %",
            &headline,
        ),
        (
            "pareto_length.png",
            "length error against cost",
            "max |L_a - L_r| / L_r over the run, %",
            &|c| c.errors.max_abs_length_error,
        ),
    ];
    for (file, what, y_label, error) in charts {
        let mut series = series_of(&|c| error(c) * 100.0);
        let pts = cpu_and(report, error);
        series.push(Series {
            label: "Pareto front (all models)".into(),
            points: pareto::front(&pts)
                .iter()
                .map(|&i| (pts[i].0, pts[i].1 * 100.0))
                .collect(),
            style: SeriesStyle::Dashed,
        });
        let path = dir.join(file);
        undertow_plot::xy_chart(
            &path,
            &format!("{}: {what}", report.scene),
            "CPU time of the run, s",
            y_label,
            &series,
            true,
            true,
        )
        .map_err(|e| anyhow!("{e}"))?;
        written.push(path);
    }

    // reference.csv: the reference trace, for comparisons made outside (bench/moordyn_paper.py)
    let path = dir.join("reference.csv");
    let mut w = std::io::BufWriter::new(
        fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?,
    );
    writeln!(
        w,
        "t,tension_from,tension_to,length_error,probe_x,probe_y,probe_z"
    )?;
    let r = &report.reference.trace;
    for i in 0..r.t.len() {
        let p = r.probe_w[i];
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            r.t[i], r.tension_from[i], r.tension_to[i], r.length_error[i], p[0], p[1], p[2]
        )?;
    }
    w.flush()?;
    written.push(path);

    // verdict.md
    let path = dir.join("verdict.md");
    fs::write(&path, verdict_markdown(report))
        .with_context(|| format!("writing {}", path.display()))?;
    written.push(path);

    // bench.json
    let path = dir.join("bench.json");
    let (cores, cpu) = machine();
    let errs = |e: &CaseErrors| {
        json!({
            "max_abs_length_error": e.max_abs_length_error,
            "rms_tension_error_from_n": e.rms_tension_from,
            "max_tension_error_from_n": e.max_tension_from,
            "rms_tension_error_to_n": e.rms_tension_to,
            "max_tension_error_to_n": e.max_tension_to,
            "rms_node_error_m": e.rms_node,
            "error": e.error,
        })
    };
    let v: Value = json!({
        "scene": report.scene,
        "machine": { "logical_cpus": cores, "cpu_model": cpu },
        "threads": report.threads,
        "cost_clock": if cpu_clock_available() { "thread CPU time (/proc/thread-self/schedstat)" } else { "wall time (no thread CPU clock on this system)" },
        "reference": {
            "description": report.reference.description,
            "cpu_s": report.reference.cpu_seconds,
            "rhs_evals": report.reference.stats.rhs_evals,
            "steps": report.reference.stats.accepted,
            "check": report.reference.check_description,
            "check_errors": errs(&report.reference.check),
        },
        "default_model": report.default_model,
        "verdict": report.verdict.iter().map(|v| json!({
            "against": v.name,
            "best": v.best().map(|r| json!({
                "error": r.level, "cpu_s": r.cpu, "case": r.case,
                "default_cpu_s": r.default_cpu, "ratio": r.ratio(),
            })),
            "at_levels": report.levels.iter().map(|&l| json!({
                "level": l,
                "cpu_s": v.cpu_at(l),
                "default_cpu_s": report.default_cpu_at(l),
                "ratio": v.cpu_at(l).zip(report.default_cpu_at(l)).map(|(a, b)| a / b),
            })).collect::<Vec<_>>(),
            "rows": v.rows.iter().map(|r| json!({
                "error": r.level,
                "cpu_s": r.cpu,
                "case": r.case,
                "default_cpu_s": r.default_cpu,
                "ratio": r.ratio(),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    });
    fs::write(&path, serde_json::to_string_pretty(&v)?)
        .with_context(|| format!("writing {}", path.display()))?;
    written.push(path);
    Ok(written)
}

/// The verdict as Markdown: a summary line per competitor, then its Pareto points.
pub fn verdict_markdown(report: &BenchReport) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "Reference: {} ({} RHS evaluations). Its check run ({}) differs from it by a headline \
         error of {:.2e}: smaller errors are not resolved.\n\n",
        report.reference.description,
        report.reference.stats.rhs_evals,
        report.reference.check_description,
        report.reference.check.error
    ));
    s.push_str(&format!(
        "Headline error: RMS tension error of the worse end / RMS reference tension. Ratio: the \
         competitor's least CPU time at an accuracy / the default model `{}`'s least CPU time at \
         the same or better accuracy.\n\nAt each competitor's best accuracy:\n\n",
        report.default_model
    ));
    // one Pareto point: competitor, error, case, CPU s, default CPU s, ratio
    let row = |name: &str, r: &VerdictRow| {
        format!(
            "| {name} | {:.3} % | {} | {:.4} | {} | {} |\n",
            r.level * 100.0,
            r.case,
            r.cpu,
            r.default_cpu.map_or("-".into(), |d| format!("{d:.4}")),
            r.ratio().map_or("-".into(), |x| format!("{x:.1}x"))
        )
    };
    s.push_str("| competitor | best error | its case | its CPU s | default CPU s | ratio |\n");
    s.push_str("|---|---|---|---|---|---|\n");
    for v in &report.verdict {
        match v.best() {
            Some(r) => s.push_str(&row(&v.name, r)),
            None => s.push_str(&format!(
                "| {} | - | no finished case | - | - | - |\n",
                v.name
            )),
        }
    }
    if !report.levels.is_empty() {
        s.push_str("\nAt fixed accuracy levels (`-`: the competitor never gets there):\n\n");
        s.push_str("| competitor |");
        for l in &report.levels {
            s.push_str(&format!(" <= {} % |", l * 100.0));
        }
        s.push_str("\n|---|");
        for _ in &report.levels {
            s.push_str("---|");
        }
        s.push_str(&format!("\n| default `{}`, CPU s |", report.default_model));
        for &l in &report.levels {
            match report.default_cpu_at(l) {
                Some(c) => s.push_str(&format!(" {c:.4} |")),
                None => s.push_str(" - |"),
            }
        }
        s.push('\n');
        for v in &report.verdict {
            s.push_str(&format!("| {} |", v.name));
            for &l in &report.levels {
                match v.cpu_at(l).zip(report.default_cpu_at(l)) {
                    Some((a, b)) => s.push_str(&format!(" {:.1}x |", a / b)),
                    None => s.push_str(" - |"),
                }
            }
            s.push('\n');
        }
    }
    s.push_str("\nEvery Pareto point:\n\n| competitor | error | case | CPU s | default CPU s | ratio |\n|---|---|---|---|---|---|\n");
    for v in &report.verdict {
        for r in &v.rows {
            s.push_str(&row(&v.name, r));
        }
    }
    s
}
