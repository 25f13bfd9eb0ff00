//! The stability map: the largest stable fixed step against N and stiffness, and the adaptive
//! solver's steps and rejections as N grows.
//!
//! A probe is the scene (its first `duration` seconds, cut to `max_steps` steps for fixed-step
//! schemes) with one model, element count and solver. It is **unstable** when the length error
//! exceeds 10 % ([`crate::case::UNSTABLE_LENGTH_ERROR`]) at an output instant or over the
//! accepted steps, when any value turns non-finite, or when the integrator or the right-hand side
//! fails; the failure is reported, never a panic.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use undertow_ode::{Dopri5Settings, ImplicitSettings, Method, NewtonIteration};
use undertow_plot::{Series, SeriesStyle};
use undertow_scene::{SceneFile, TetherModelSpec};

use crate::case::{run_case, variant, Limits, Probe, Status, UNSTABLE_LENGTH_ERROR};
use crate::grid::{describe_model, stiffness_of, with_stiffness, StabilityGrid};

/// The largest stable fixed step of one model, stiffness, N and scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedRow {
    /// Model family name.
    pub model: String,
    /// The model as run (with its stiffness).
    pub spec: TetherModelSpec,
    /// Its stiffness \[N\] (`None` for ACEAM with constraint ends).
    pub stiffness: Option<f64>,
    /// Element count N.
    pub elements: usize,
    /// "rk4" or "symplectic_euler".
    pub scheme: String,
    /// Largest step found stable \[s\]; `None`: unstable even at `h_min`.
    pub h_stable: Option<f64>,
    /// Smallest step found unstable \[s\]; `None`: stable up to `h_max`.
    pub h_unstable: Option<f64>,
    /// Simulated time of the probe at `h_stable` \[s\].
    pub simulated: f64,
    /// Number of probes run.
    pub probes: usize,
    /// Why the probe at `h_unstable` failed.
    pub message: String,
}

/// The adaptive solver's effort at one model, stiffness and N.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveRow {
    /// Model family name.
    pub model: String,
    /// The model as run.
    pub spec: TetherModelSpec,
    /// Its stiffness \[N\], if it has one.
    pub stiffness: Option<f64>,
    /// Element count N.
    pub elements: usize,
    /// One of [`ADAPTIVE_SCHEMES`].
    pub scheme: String,
    /// Relative tolerance (atol = 1e-3 rtol).
    pub rtol: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// RHS evaluations.
    pub rhs_evals: u64,
    /// Simulated time reached \[s\] (less than the probe's duration when the evaluation budget
    /// ran out, or the run failed).
    pub simulated: f64,
    /// How the probe ended ("finished", "budget", "cpu budget", or the failure).
    pub status: String,
    /// Jacobian evaluations (implicit scheme; 0 for DOPRI5).
    pub jacobians: u64,
    /// Matrix factorizations (implicit scheme; 0 for DOPRI5).
    pub factorizations: u64,
    /// Rejected steps whose Newton iterations did not converge (implicit scheme).
    pub newton_failures: u64,
    /// CPU time of the probe's thread \[s\] (the machine's load does not enter it; see
    /// [`crate::cputime`]).
    pub cpu_s: f64,
}

/// The whole map.
#[derive(Debug, Clone, Default)]
pub struct StabilityReport {
    /// Fixed-step rows.
    pub fixed: Vec<FixedRow>,
    /// Adaptive rows.
    pub adaptive: Vec<AdaptiveRow>,
}

/// Whether one fixed-step probe stayed stable, and why not.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeOutcome {
    /// Stable over the whole probe.
    pub stable: bool,
    /// Simulated time of the probe \[s\].
    pub simulated: f64,
    /// Why it is unstable (empty if stable).
    pub message: String,
}

/// The probe scene: `scene` with `model` and `elements`, ending at `duration` \[s\], with output
/// instants every `out_dt` \[s\].
fn probe_scene(
    scene: &SceneFile,
    model: &TetherModelSpec,
    elements: usize,
    duration: f64,
    out_dt: f64,
) -> SceneFile {
    let mut s = variant(scene, model, Some(elements));
    s.duration = duration;
    s.output.dt = out_dt.min(duration);
    s.output.nodes = false;
    s.output.figures = undertow_scene::Figures::None;
    s
}

/// Runs one fixed-step probe at step `h` \[s\]: the first min(duration, max_steps h) seconds of
/// the scene, with outputs every whole number of steps (so that outputs do not shorten steps).
pub fn fixed_probe(
    scene: &SceneFile,
    model: &TetherModelSpec,
    elements: usize,
    scheme: &str,
    h: f64,
    grid: &StabilityGrid,
) -> Result<ProbeOutcome> {
    let steps = ((grid.duration / h).ceil() as u64).clamp(1, grid.max_steps);
    let duration = steps as f64 * h;
    let per_output = (steps / 100).max(1);
    let s = probe_scene(scene, model, elements, duration, per_output as f64 * h);
    let method = match scheme {
        "rk4" => Method::Rk4 { h },
        "symplectic_euler" => Method::SymplecticEuler { h },
        other => bail!("fixed scheme `{other}`: expected rk4 or symplectic_euler"),
    };
    let out = run_case(&s, &method, Probe::last_element(&s)?, Limits::STABILITY)?;
    Ok(match out.status {
        Status::Finished | Status::Budget => ProbeOutcome {
            stable: true,
            simulated: duration,
            message: String::new(),
        },
        Status::Unstable(m) => ProbeOutcome {
            stable: false,
            simulated: duration,
            message: m,
        },
    })
}

/// What [`largest_stable_step`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct StableStep {
    /// Largest step found stable \[s\]; `None`: unstable even at `h_min`.
    pub stable: Option<f64>,
    /// Smallest step found unstable \[s\]; `None`: stable at `h_max`.
    pub unstable: Option<f64>,
    /// Probes run.
    pub probes: usize,
    /// Why the probe at `unstable` failed.
    pub message: String,
    /// Simulated time of the probe at `stable` \[s\].
    pub simulated: f64,
}

/// The largest stable step of `probe` between `h_min` and `h_max` \[s\]: steps down by 4x from
/// `h_max` until a stable one, then bisects (geometrically) until the stable and unstable steps
/// are within `ratio`.
pub fn largest_stable_step(
    mut probe: impl FnMut(f64) -> Result<ProbeOutcome>,
    h_max: f64,
    h_min: f64,
    ratio: f64,
) -> Result<StableStep> {
    let mut n = 1;
    let top = probe(h_max)?;
    if top.stable {
        return Ok(StableStep {
            stable: Some(h_max),
            unstable: None,
            probes: n,
            message: String::new(),
            simulated: top.simulated,
        });
    }
    let (mut hu, mut msg) = (h_max, top.message);
    let mut h = h_max / 4.0;
    let (mut hs, mut sim) = loop {
        if h < h_min {
            return Ok(StableStep {
                stable: None,
                unstable: Some(hu),
                probes: n,
                message: msg,
                simulated: 0.0,
            });
        }
        let o = probe(h)?;
        n += 1;
        if o.stable {
            break (h, o.simulated);
        }
        hu = h;
        msg = o.message;
        h /= 4.0;
    };
    while hu / hs > ratio {
        let m = (hs * hu).sqrt();
        let o = probe(m)?;
        n += 1;
        if o.stable {
            hs = m;
            sim = o.simulated;
        } else {
            hu = m;
            msg = o.message;
        }
    }
    Ok(StableStep {
        stable: Some(hs),
        unstable: Some(hu),
        probes: n,
        message: msg,
        simulated: sim,
    })
}

/// The adaptive schemes of the map: DOPRI5, and the implicit scheme with `newton: Simplified`
/// (the default), `Anderson`, `Refreshed`, `Predicted` or `PredictedOnce` (the names of the
/// bench grid's cases, [`crate::grid::SolverCase::scheme`]).
pub const ADAPTIVE_SCHEMES: [&str; 6] = [
    "dopri5",
    "implicit",
    "implicit_anderson",
    "implicit_refreshed",
    "implicit_predicted",
    "implicit_predicted_once",
];

/// The method of the adaptive `scheme` (one of [`ADAPTIVE_SCHEMES`]) at `rtol`, atol = 1e-3 rtol.
pub fn adaptive_method(scheme: &str, rtol: f64) -> Result<Method> {
    scheme_method(scheme, rtol, rtol * 1e-3)
}

/// The method of the adaptive `scheme` (one of [`ADAPTIVE_SCHEMES`]) at `rtol` and `atol`
/// (dimensionless, and in the state's units): the one name-to-method map of the map and the
/// scaling.
pub fn scheme_method(scheme: &str, rtol: f64, atol: f64) -> Result<Method> {
    let implicit = |newton| {
        Method::Implicit(ImplicitSettings {
            newton,
            ..ImplicitSettings::new(rtol, atol)
        })
    };
    Ok(match scheme {
        "dopri5" => Method::Dopri5(Dopri5Settings::new(rtol, atol)),
        "implicit" => implicit(NewtonIteration::Simplified),
        "implicit_anderson" => implicit(NewtonIteration::Anderson),
        "implicit_refreshed" => implicit(NewtonIteration::Refreshed),
        "implicit_predicted" => implicit(NewtonIteration::Predicted),
        "implicit_predicted_once" => implicit(NewtonIteration::PredictedOnce),
        other => bail!(
            "adaptive scheme `{other}`: expected one of {}",
            ADAPTIVE_SCHEMES.join(", ")
        ),
    })
}

/// Runs the adaptive `scheme` (one of [`ADAPTIVE_SCHEMES`]) at `rtol` (atol = 1e-3 rtol) over the
/// probe until `max_evals` evaluations (or `adaptive_max_cpu_s` of CPU time); returns its
/// counters, the simulated time reached, how it ended ("finished", "budget", "cpu budget", or
/// the failure) and its CPU time \[s\].
pub fn adaptive_probe(
    scene: &SceneFile,
    model: &TetherModelSpec,
    elements: usize,
    scheme: &str,
    rtol: f64,
    grid: &StabilityGrid,
) -> Result<(undertow_ode::Stats, f64, String, f64)> {
    let s = probe_scene(scene, model, elements, grid.duration, grid.duration / 100.0);
    let method = adaptive_method(scheme, rtol)?;
    let limits = Limits {
        length: UNSTABLE_LENGTH_ERROR,
        max_evals: Some(grid.max_evals),
        max_cpu_s: grid.adaptive_max_cpu_s,
        max_wall_s: None,
    };
    let out = run_case(&s, &method, Probe::last_element(&s)?, limits)?;
    let status = match (out.status, out.budget) {
        (Status::Finished, _) => "finished".to_string(),
        (Status::Budget, Some(crate::case::Budget::Cpu)) => "cpu budget".to_string(),
        (Status::Budget, _) => "budget".to_string(),
        (Status::Unstable(m), _) => m,
    };
    Ok((out.stats, out.t_reached, status, out.cpu_seconds))
}

/// Whether the implicit scheme is mapped for `model`: LMS (its Jacobian is banded) and ACEAM
/// with either regulator (the exact regulator's rods through the tether's augmented Jacobian;
/// the axial regulator, and the exact one with slack ropes, through a dense Jacobian of
/// differences, which the integrator refuses above 8192 states: that row then says so).
pub fn implicit_applies(model: &TetherModelSpec) -> bool {
    matches!(
        model,
        TetherModelSpec::LumpedMass { .. } | TetherModelSpec::Aceam { .. }
    )
}

/// Runs the whole map on `threads` threads.
pub fn run_map(
    scene: &SceneFile,
    grid: &StabilityGrid,
    threads: usize,
    progress: bool,
) -> Result<StabilityReport> {
    grid.check()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("starting the worker threads")?;
    let mut variants: Vec<(String, TetherModelSpec)> = Vec::new();
    for m in &grid.models {
        if m.stiffness.is_empty() || stiffness_of(&m.model).is_none() {
            variants.push((m.name.clone(), m.model));
        } else {
            for &k in &m.stiffness {
                variants.push((m.name.clone(), with_stiffness(&m.model, k)));
            }
        }
    }
    let mut fixed_jobs = Vec::new();
    let mut adaptive_jobs = Vec::new();
    for (name, spec) in &variants {
        for &n in &grid.elements {
            for scheme in &grid.fixed {
                fixed_jobs.push((name.clone(), *spec, n, scheme.clone()));
            }
            for scheme in &grid.adaptive {
                if scheme.starts_with("implicit") && !implicit_applies(spec) {
                    continue;
                }
                for &rtol in &grid.adaptive_rtol {
                    adaptive_jobs.push((name.clone(), *spec, n, scheme.clone(), rtol));
                }
            }
        }
    }
    let pb = if progress {
        let pb = indicatif::ProgressBar::new((fixed_jobs.len() + adaptive_jobs.len()) as u64);
        if let Ok(s) = indicatif::ProgressStyle::with_template(
            "stability [{elapsed_precise}] {bar:40} {pos}/{len} searches (eta {eta})",
        ) {
            pb.set_style(s);
        }
        pb
    } else {
        indicatif::ProgressBar::hidden()
    };
    // The largest N first: they take longest, and starting them first balances the threads.
    let mut order: Vec<usize> = (0..fixed_jobs.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(fixed_jobs[i].2));
    let fixed: Vec<Result<(usize, FixedRow)>> = pool.install(|| {
        order
            .par_iter()
            .map(|&i| {
                let (name, spec, n, scheme) = &fixed_jobs[i];
                let r = largest_stable_step(
                    |h| fixed_probe(scene, spec, *n, scheme, h, grid),
                    grid.h_max,
                    grid.h_min,
                    grid.ratio,
                )
                .with_context(|| format!("{name} N={n} {scheme}"))?;
                pb.inc(1);
                Ok((
                    i,
                    FixedRow {
                        model: name.clone(),
                        spec: *spec,
                        stiffness: stiffness_of(spec),
                        elements: *n,
                        scheme: scheme.clone(),
                        h_stable: r.stable,
                        h_unstable: r.unstable,
                        probes: r.probes,
                        message: r.message,
                        simulated: r.simulated,
                    },
                ))
            })
            .collect()
    });
    let mut fixed = fixed.into_iter().collect::<Result<Vec<_>>>()?;
    fixed.sort_by_key(|(i, _)| *i);
    let adaptive: Vec<Result<AdaptiveRow>> = pool.install(|| {
        adaptive_jobs
            .par_iter()
            .map(|(name, spec, n, scheme, rtol)| {
                let (st, t, status, cpu_s) =
                    adaptive_probe(scene, spec, *n, scheme, *rtol, grid)
                        .with_context(|| format!("{name} N={n} {scheme} rtol={rtol:e}"))?;
                pb.inc(1);
                Ok(AdaptiveRow {
                    model: name.clone(),
                    spec: *spec,
                    stiffness: stiffness_of(spec),
                    elements: *n,
                    scheme: scheme.clone(),
                    rtol: *rtol,
                    steps: st.accepted,
                    rejected: st.rejected,
                    rhs_evals: st.rhs_evals,
                    simulated: t,
                    status,
                    jacobians: st.jacobian_evals,
                    factorizations: st.factorizations,
                    newton_failures: st.newton_failures,
                    cpu_s,
                })
            })
            .collect()
    });
    pb.finish_and_clear();
    Ok(StabilityReport {
        fixed: fixed.into_iter().map(|(_, r)| r).collect(),
        adaptive: adaptive.into_iter().collect::<Result<Vec<_>>>()?,
    })
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.6e}"))
}

fn q(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The columns of stability.csv (documented in docs/performance.md).
pub const CSV_COLUMNS: &[&str] = &[
    "kind",
    "model",
    "model_spec",
    "stiffness_n",
    "elements",
    "scheme",
    "rtol",
    "h_stable_s",
    "h_unstable_s",
    "probes",
    "simulated_s",
    "steps",
    "rejected",
    "rhs_evals",
    "steps_per_s",
    "rejected_per_s",
    "status",
    "message",
    "jacobians",
    "factorizations",
    "newton_failures",
    "cpu_s",
];

fn label(model: &str, k: Option<f64>) -> String {
    match k {
        Some(k) => format!("{model} k={k:.0e} N"),
        None => model.to_string(),
    }
}

/// Writes stability.csv, stability.png (largest stable step against N for the first fixed-step
/// scheme; `stability_<scheme>.png` for the others), stability_adaptive.png and
/// stability_rejections.png (accepted and rejected steps per simulated second of the adaptive
/// schemes against N) into `dir`.
pub fn write_outputs(
    report: &StabilityReport,
    grid: &StabilityGrid,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let path = dir.join("stability.csv");
    let mut w = std::io::BufWriter::new(
        fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?,
    );
    writeln!(w, "{}", CSV_COLUMNS.join(","))?;
    for r in &report.fixed {
        let status = match (r.h_stable, r.h_unstable) {
            (Some(_), None) => format!("stable up to h_max = {:e} s", grid.h_max),
            (None, _) => format!("unstable down to h_min = {:e} s", grid.h_min),
            _ => "bracketed".into(),
        };
        writeln!(
            w,
            "fixed,{},{},{},{},{},,{},{},{},{},,,,,,{},{},,,,",
            q(&r.model),
            q(&describe_model(&r.spec)),
            opt(r.stiffness),
            r.elements,
            r.scheme,
            opt(r.h_stable),
            opt(r.h_unstable),
            r.probes,
            r.simulated,
            q(&status),
            q(&r.message)
        )?;
    }
    for r in &report.adaptive {
        let per = |v: u64| {
            if r.simulated > 0.0 {
                format!("{:.6e}", v as f64 / r.simulated)
            } else {
                String::new()
            }
        };
        writeln!(
            w,
            "adaptive,{},{},{},{},{},{:e},,,,{},{},{},{},{},{},{},,{},{},{},{:.6}",
            q(&r.model),
            q(&describe_model(&r.spec)),
            opt(r.stiffness),
            r.elements,
            r.scheme,
            r.rtol,
            r.simulated,
            r.steps,
            r.rejected,
            r.rhs_evals,
            per(r.steps),
            per(r.rejected),
            q(&r.status),
            r.jacobians,
            r.factorizations,
            r.newton_failures,
            r.cpu_s
        )?;
    }
    w.flush()?;
    written.push(path);

    // One chart per fixed-step scheme (stability.png for the first, stability_<scheme>.png for
    // the others), one series per model and stiffness, in the same order (and colours) in each.
    let mut variants: Vec<(String, Option<f64>)> = Vec::new();
    for r in &report.fixed {
        let k = (r.model.clone(), r.stiffness);
        if !variants.contains(&k) {
            variants.push(k);
        }
    }
    for (i, scheme) in grid.fixed.iter().enumerate() {
        let series: Vec<Series> = variants
            .iter()
            .map(|(m, k)| Series {
                label: label(m, *k),
                points: report
                    .fixed
                    .iter()
                    .filter(|r| &r.model == m && r.stiffness == *k && &r.scheme == scheme)
                    .filter_map(|r| r.h_stable.map(|h| (r.elements as f64, h)))
                    .collect(),
                style: SeriesStyle::LinePoints,
            })
            .collect();
        if series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        let path = if i == 0 {
            dir.join("stability.png")
        } else {
            dir.join(format!("stability_{scheme}.png"))
        };
        undertow_plot::xy_chart(
            &path,
            &format!(
                "{scheme}: largest stable step (|length error| <= 10 %, finite) over min({} s, {} steps)",
                grid.duration, grid.max_steps
            ),
            "elements N",
            "largest stable step, s",
            &series,
            true,
            true,
        )
        .map_err(|e| anyhow!("{e}"))?;
        written.push(path);
    }

    // The adaptive schemes: steps, and rejections, per simulated second.
    let mut akeys: Vec<(String, Option<f64>, String, u64)> = Vec::new();
    for r in &report.adaptive {
        let k = (
            r.model.clone(),
            r.stiffness,
            r.scheme.clone(),
            r.rtol.to_bits(),
        );
        if !akeys.contains(&k) {
            akeys.push(k);
        }
    }
    for (file, what, count) in [
        (
            "stability_adaptive.png",
            "accepted steps",
            (|r: &AdaptiveRow| r.steps) as fn(&AdaptiveRow) -> u64,
        ),
        (
            "stability_rejections.png",
            "rejected steps",
            |r: &AdaptiveRow| r.rejected,
        ),
    ] {
        let series: Vec<Series> = akeys
            .iter()
            .map(|(m, k, sch, rt)| Series {
                label: format!("{}, {sch} rtol={:e}", label(m, *k), f64::from_bits(*rt)),
                points: report
                    .adaptive
                    .iter()
                    .filter(|r| {
                        &r.model == m
                            && r.stiffness == *k
                            && &r.scheme == sch
                            && r.rtol.to_bits() == *rt
                            && r.simulated > 0.0
                    })
                    .map(|r| (r.elements as f64, count(r) as f64 / r.simulated))
                    .collect(),
                style: if sch.starts_with("implicit") {
                    SeriesStyle::Dashed
                } else {
                    SeriesStyle::LinePoints
                },
            })
            .collect();
        if !series.iter().any(|s| s.points.iter().any(|p| p.1 > 0.0)) {
            continue;
        }
        let path = dir.join(file);
        undertow_plot::xy_chart(
            &path,
            &format!(
                "Adaptive schemes: {what} per simulated second (probe of {} s)",
                grid.duration
            ),
            "elements N",
            &format!("{what} per simulated second, 1/s"),
            &series,
            true,
            true,
        )
        .map_err(|e| anyhow!("{e}"))?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bisection_brackets_a_known_threshold_within_the_ratio() {
        let h_crit = 3.7e-3;
        let probe = |h: f64| {
            Ok(ProbeOutcome {
                stable: h <= h_crit,
                simulated: 1.0,
                message: if h <= h_crit {
                    String::new()
                } else {
                    format!("h = {h}")
                },
            })
        };
        let r = largest_stable_step(probe, 0.05, 1e-7, 1.05).unwrap();
        let (hs, hu) = (r.stable.unwrap(), r.unstable.unwrap());
        assert!(hs <= h_crit && hu > h_crit, "{hs} {hu}");
        assert!(hu / hs <= 1.05);
        assert!(r.message.starts_with("h = "));
    }

    #[test]
    fn each_adaptive_scheme_name_runs_its_own_newton_iteration() {
        let newton = |s: &str| match adaptive_method(s, 1e-3).unwrap() {
            Method::Implicit(i) => {
                assert_eq!((i.rtol, i.atol), (1e-3, 1e-6), "{s}");
                Some(i.newton)
            }
            Method::Dopri5(d) => {
                assert_eq!((d.rtol, d.atol), (1e-3, 1e-6), "{s}");
                None
            }
            other => panic!("{s}: {other:?}"),
        };
        assert_eq!(newton("dopri5"), None);
        assert_eq!(newton("implicit"), Some(NewtonIteration::Simplified));
        assert_eq!(newton("implicit_anderson"), Some(NewtonIteration::Anderson));
        assert_eq!(
            newton("implicit_refreshed"),
            Some(NewtonIteration::Refreshed)
        );
        assert_eq!(
            newton("implicit_predicted"),
            Some(NewtonIteration::Predicted)
        );
        assert_eq!(
            newton("implicit_predicted_once"),
            Some(NewtonIteration::PredictedOnce)
        );
        let e = adaptive_method("rk4", 1e-3).unwrap_err().to_string();
        assert!(
            e.contains("`rk4`") && e.contains("implicit_refreshed"),
            "{e}"
        );
        // the grid refuses a name the map cannot run, before any probe
        let mut g = StabilityGrid {
            adaptive: ADAPTIVE_SCHEMES.iter().map(|s| s.to_string()).collect(),
            ..StabilityGrid::default()
        };
        g.check().unwrap();
        g.adaptive.push("implicit_newton".into());
        let e = g.check().unwrap_err().to_string();
        assert!(e.contains("`implicit_newton`"), "{e}");
    }

    #[test]
    fn bisection_reports_both_ends_of_the_range() {
        let always = |_h: f64| {
            Ok(ProbeOutcome {
                stable: true,
                simulated: 1.0,
                message: String::new(),
            })
        };
        assert_eq!(
            largest_stable_step(always, 0.05, 1e-7, 1.05)
                .unwrap()
                .stable,
            Some(0.05)
        );
        let never = |_h: f64| {
            Ok(ProbeOutcome {
                stable: false,
                simulated: 1.0,
                message: "x".into(),
            })
        };
        let r = largest_stable_step(never, 0.05, 1e-7, 1.05).unwrap();
        assert_eq!(r.stable, None);
        assert!(r.unstable.unwrap() < 4e-7);
    }
}
