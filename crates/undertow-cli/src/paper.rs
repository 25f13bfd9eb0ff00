//! `undertow paper`: the whole paper in one command (scenarios 5.1 and 5.2, the LMS
//! comparison, Figures 5-8 and the table of section 5).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use undertow_plot::{CompareNames, Run};
use undertow_scene::{Ends, Figures, SceneFile, Solver, TetherModelSpec};

use crate::runner::{self, RunReport};

/// The scenes the paper command runs, embedded so that it works from any directory.
const SCENE_5_1: &str = include_str!("../../../assets/scenes/paper_5_1.ron");
const SCENE_5_1_AXIAL: &str = include_str!("../../../assets/scenes/paper_5_1_axial.ron");
const SCENE_5_1_CONSTRAINT: &str = include_str!("../../../assets/scenes/paper_5_1_constraint.ron");
const SCENE_5_2: &str = include_str!("../../../assets/scenes/paper_5_2.ron");
const SCENE_5_2_CONSTRAINT: &str = include_str!("../../../assets/scenes/paper_5_2_constraint.ron");

/// The end gain k_acm \[N\] of the scene's first tether (the paper's Table 1 value lives in the
/// asset, `ends: Spring(k: ..)`), the unit of the LMS stiffnesses the paper compares.
fn end_gain(scene: &SceneFile, file: &str) -> Result<f64> {
    match scene.tethers.first().map(|t| &t.model) {
        Some(TetherModelSpec::Aceam {
            ends: Ends::Spring { k },
            ..
        }) => Ok(*k),
        _ => Err(anyhow!(
            "{file}: the first tether must be `Aceam(.., ends: Spring(k: ..))`: its k is the \
             LMS comparison's k_acm"
        )),
    }
}

struct Case {
    key: &'static str,
    label: String,
    scene: SceneFile,
}

fn parse(src: &str, name: &str) -> Result<SceneFile> {
    undertow_scene::parse(src, name).map_err(|e| anyhow!("{e}"))
}

fn cases() -> Result<Vec<Case>> {
    let base = parse(SCENE_5_1, "assets/scenes/paper_5_1.ron")?;
    let k_acm = end_gain(&base, "assets/scenes/paper_5_1.ron")?;
    let lms = |factor: f64, key: &'static str| {
        let mut s = base.clone();
        s.name = format!("paper-5.1-lms-{factor}k");
        s.tethers[0].model = TetherModelSpec::LumpedMass {
            stiffness: factor * k_acm,
            damping: 0.0,
        };
        Case {
            key,
            label: format!("LMS, k_lms = {factor} k_acm"),
            scene: s,
        }
    };
    let mut reference = base.clone();
    reference.name = "paper-5.1-reference".into();
    reference.solver = Solver::Dopri5 {
        rtol: 1e-9,
        atol: 1e-12,
        h_max: None,
    };
    Ok(vec![
        Case {
            key: "paper_5_1",
            label: "ACEAM, exact regulator (default)".into(),
            scene: base.clone(),
        },
        Case {
            key: "paper_5_1_axial",
            label: "ACEAM, paper's axial regulator".into(),
            scene: parse(SCENE_5_1_AXIAL, "assets/scenes/paper_5_1_axial.ron")?,
        },
        Case {
            key: "paper_5_1_constraint",
            label: "ACEAM, exact regulator, constraint ends".into(),
            scene: parse(
                SCENE_5_1_CONSTRAINT,
                "assets/scenes/paper_5_1_constraint.ron",
            )?,
        },
        lms(40.0, "paper_5_1_lms40"),
        lms(0.11, "paper_5_1_lms011"),
        Case {
            key: "paper_5_1_reference",
            label: "reference: exact regulator, rtol 1e-9, atol 1e-12".into(),
            scene: reference,
        },
        Case {
            key: "paper_5_2",
            label: "scenario 5.2 (winch), exact regulator".into(),
            scene: parse(SCENE_5_2, "assets/scenes/paper_5_2.ron")?,
        },
        Case {
            key: "paper_5_2_constraint",
            label: "scenario 5.2 (winch), exact regulator, constraint ends".into(),
            scene: parse(
                SCENE_5_2_CONSTRAINT,
                "assets/scenes/paper_5_2_constraint.ron",
            )?,
        },
    ])
}

struct Done {
    key: &'static str,
    figures: Figures,
    label: String,
    report: RunReport,
    run: Run,
}

/// Tension errors against the reference: (rms, max) \[N\] at the root and the fast end.
fn tension_errors(run: &Run, reference: &Run) -> Result<[(f64, f64); 2]> {
    let mut out = [(0.0, 0.0); 2];
    for (k, col) in ["umbilical.tension_from", "umbilical.tension_to"]
        .iter()
        .enumerate()
    {
        let a = run.require(col).map_err(|e| anyhow!("{e}"))?;
        let b = reference.require(col).map_err(|e| anyhow!("{e}"))?;
        let n = a.len().min(b.len());
        let mut sq = 0.0;
        let mut mx: f64 = 0.0;
        for i in 0..n {
            let d = (a[i] - b[i]).abs();
            sq += d * d;
            mx = mx.max(d);
        }
        out[k] = ((sq / n as f64).sqrt(), mx);
    }
    Ok(out)
}

fn value_at(run: &Run, col: &str, t: f64) -> f64 {
    let times = run.times();
    let Some(c) = run.column(col) else {
        return f64::NAN;
    };
    times
        .iter()
        .position(|&x| (x - t).abs() < 1e-9)
        .map_or(f64::NAN, |i| c[i])
}

/// Runs everything and writes figures, runs and paper_table.md into `out`.
pub fn paper_command(out: &Path) -> Result<Vec<PathBuf>> {
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let cases = cases()?;
    let bar = ProgressBar::new(cases.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").map_err(|e| anyhow!("{e}"))?,
    );
    let mut done = Vec::new();
    for c in cases {
        bar.set_message(c.label.clone());
        let mut sim = undertow_scene::build(&c.scene).map_err(|e| anyhow!("{}: {e}", c.key))?;
        let dir = out.join("runs").join(c.key);
        let with_nodes = matches!(c.key, "paper_5_1" | "paper_5_2");
        let report = runner::run_simulation(&mut sim, &dir, with_nodes)?;
        if let Some(d) = &report.diverged {
            return Err(anyhow!("{}: the run diverged: {d}", c.key));
        }
        let run = Run::load(&dir).map_err(|e| anyhow!("{e}"))?;
        done.push(Done {
            key: c.key,
            figures: c.scene.output.figures,
            label: c.label,
            report,
            run,
        });
        bar.inc(1);
    }
    bar.finish_with_message("runs done; drawing figures");
    let get = |key: &str| {
        done.iter()
            .find(|d| d.key == key)
            .ok_or_else(|| anyhow!("missing run {key}"))
    };
    let mut written = Vec::new();
    let fig = |r: Result<Vec<PathBuf>, undertow_plot::PlotError>| r.map_err(|e| anyhow!("{e}"));
    // The figure sets (names, the paper's bounds) are the scenes' own `output.figures`.
    for key in ["paper_5_1", "paper_5_2"] {
        let d = get(key)?;
        written.extend(runner::draw_figures(&d.run, &d.figures, out)?);
    }
    let aceam = &get("paper_5_1")?.run;
    // Figures 7 and 8: ACEAM against the LMS at the two stiffnesses
    let against = [
        (
            "paper_5_1_lms40",
            "LMS, k_lms = 40 k_acm",
            [
                "fig7a_lengths_lms40.png",
                "lms40_root_tension.png",
                "lms40_fast_tension.png",
            ],
        ),
        (
            "paper_5_1_lms011",
            "LMS, k_lms = 0.11 k_acm",
            [
                "fig7b_lengths_lms011.png",
                "fig8a_root_tension.png",
                "fig8b_fast_tension.png",
            ],
        ),
    ];
    for (key, label, [lengths, root_tension, fast_tension]) in against {
        let names = CompareNames {
            lengths: lengths.into(),
            root_tension: root_tension.into(),
            fast_tension: fast_tension.into(),
        };
        written.extend(fig(undertow_plot::compare(
            aceam,
            "ACEAM (exact regulator)",
            &get(key)?.run,
            label,
            "umbilical",
            out,
            names,
        ))?);
    }
    let table = table(&done)?;
    let tp = out.join("paper_table.md");
    fs::write(&tp, table).with_context(|| format!("writing {}", tp.display()))?;
    written.push(tp);
    Ok(written)
}

fn table(done: &[Done]) -> Result<String> {
    let reference = &done
        .iter()
        .find(|d| d.key == "paper_5_1_reference")
        .ok_or_else(|| anyhow!("no reference run"))?
        .run;
    let mut s = String::new();
    writeln!(s, "# The paper's scenarios, reproduced\n")?;
    writeln!(
        s,
        "Made by `undertow paper`. Scene 5.1 unless noted; DOPRI5 rtol 1e-3, atol 1e-6 unless \
         noted. Wall seconds cover the integration only, measured in this run, one core. Tension \
         errors are against the reference run (exact regulator, spring ends, rtol 1e-9), over \
         the 0.1 s output rows.\n"
    )?;
    writeln!(
        s,
        "| run | RHS evals | steps | rejected | wall s | max \\|L_a - L_r\\|/L_r | root T err rms / max, N | fast T err rms / max, N | T_root, T_fast at 9.9 s | at 34.9 s | at 69.9 s |"
    )?;
    writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for d in done {
        let st = d.report.stats;
        let err = d.report.summary["tethers"]["umbilical"]["max_abs_length_error"]
            .as_f64()
            .unwrap_or(f64::NAN);
        let te = if d.key.starts_with("paper_5_1") {
            let e = tension_errors(&d.run, reference)?;
            (
                format!("{:.2} / {:.2}", e[0].0, e[0].1),
                format!("{:.2} / {:.2}", e[1].0, e[1].1),
            )
        } else {
            ("-".into(), "-".into())
        };
        let at = |t: f64| {
            format!(
                "{:.1}, {:.1}",
                value_at(&d.run, "umbilical.tension_from", t),
                value_at(&d.run, "umbilical.tension_to", t)
            )
        };
        writeln!(
            s,
            "| {} (`{}`) | {} | {} | {} | {:.3} | {:.4} % | {} | {} | {} | {} | {} |",
            d.label,
            d.key,
            st.rhs_evals,
            st.accepted,
            st.rejected,
            d.report.wall_seconds,
            err * 100.0,
            te.0,
            te.1,
            at(9.9),
            at(34.9),
            at(69.9)
        )?;
    }
    let get = |k: &str| done.iter().find(|d| d.key == k);
    if let (Some(a), Some(l40), Some(l011), Some(ax)) = (
        get("paper_5_1"),
        get("paper_5_1_lms40"),
        get("paper_5_1_lms011"),
        get("paper_5_1_axial"),
    ) {
        let r = |x: &Done| x.report.wall_seconds / a.report.wall_seconds;
        let e = |x: &Done| x.report.stats.rhs_evals as f64 / a.report.stats.rhs_evals as f64;
        writeln!(s, "\n## Against the paper's claims\n")?;
        writeln!(
            s,
            "- LMS at 40 k_acm costs {:.1}x the wall time and {:.1}x the RHS evaluations of ACEAM \
             (exact regulator); the paper reports about 25x the CPU time.",
            r(l40),
            e(l40)
        )?;
        writeln!(
            s,
            "- LMS at 0.11 k_acm costs {:.1}x the wall time and {:.1}x the evaluations (the paper: \
             about the same time), with max length error {:.3} % against ACEAM's {:.4} %.",
            r(l011),
            e(l011),
            l011.report.summary["tethers"]["umbilical"]["max_abs_length_error"]
                .as_f64()
                .unwrap_or(f64::NAN)
                * 100.0,
            a.report.summary["tethers"]["umbilical"]["max_abs_length_error"]
                .as_f64()
                .unwrap_or(f64::NAN)
                * 100.0,
        )?;
        writeln!(
            s,
            "- The paper's axial regulator needs {:.1}x the evaluations of the exact one on this \
             scene.",
            e(ax)
        )?;
    }
    Ok(s)
}
