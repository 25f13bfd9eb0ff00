//! The paper's figures (5–8) from one or two run directories.

use std::path::{Path, PathBuf};

use plotters::style::{RGBColor, BLACK};

use crate::render::{
    color, ensure_dir, fmt_num, write_png, Arrow, Figure, LegendEntry, Mark, Panel, Trace,
    DEFAULT_SIZE,
};
use crate::run::{Run, NODES_FILE};
use crate::PlotError;

/// The paper's instants t0..t6 for the shape plots (Fig. 5a, 6a), s.
pub const PAPER_INSTANTS: [f64; 7] = [0.0, 10.0, 22.5, 35.0, 45.0, 57.5, 70.0];

/// File names written by [`compare`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompareNames {
    /// Sum of link lengths of both runs and L_r against time.
    pub lengths: String,
    /// Magnitude of the root (`from`) mount force against time.
    pub root_tension: String,
    /// Magnitude of the fast-end (`to`) mount force against time.
    pub fast_tension: String,
}

impl Default for CompareNames {
    fn default() -> Self {
        CompareNames {
            lengths: "lengths.png".into(),
            root_tension: "root_tension.png".into(),
            fast_tension: "fast_tension.png".into(),
        }
    }
}

/// "fig5" -> "Fig. 5"; any other prefix is used as it is.
fn display_prefix(prefix: &str) -> String {
    match prefix.strip_prefix("fig") {
        Some(rest) if !rest.is_empty() && rest.chars().all(|c| c.is_ascii_digit()) => {
            format!("Fig. {rest}")
        }
        _ => prefix.to_string(),
    }
}

fn check_file_name(name: &str) -> Result<(), PlotError> {
    if name.is_empty() || name.contains('/') || name.contains('\\') {
        return Err(PlotError::InvalidArgument(format!(
            "`{name}` must be a plain file name (no directories)"
        )));
    }
    Ok(())
}

/// (t, value) pairs of one column against the run's time.
pub(crate) fn series(run: &Run, column: &str) -> Result<Vec<(f64, f64)>, PlotError> {
    let v = run.require(column)?;
    Ok(run.times().iter().copied().zip(v.iter().copied()).collect())
}

fn time_range(runs: &[&Run]) -> Option<(f64, f64)> {
    let mut r = (f64::INFINITY, f64::NEG_INFINITY);
    for run in runs {
        for &t in run.times().iter().filter(|t| t.is_finite()) {
            r = (r.0.min(t), r.1.max(t));
        }
    }
    (r.1 > r.0).then_some(r)
}

/// Whether the tether's `to` end is attached to a mount: a free end exerts no force, so its
/// `tension_to` column is zero throughout (the nodes file alone cannot tell node N+1 from N).
pub(crate) fn has_to_mount(run: &Run, tether: &str) -> bool {
    match run.column(&format!("{tether}.tension_to")) {
        Some(v) => v.iter().any(|x| x.is_finite() && *x != 0.0),
        None => true,
    }
}

/// The x–z shape panel of `tether` at the output instants nearest to `instants`.
fn shapes_panel(run: &Run, tether: &str, instants: &[f64]) -> Result<Panel, PlotError> {
    let node_times = match run.node_times(tether) {
        Some(t) if !t.is_empty() => t,
        // Let `nodes_at` produce the error that names the file and says what is missing.
        _ => {
            run.nodes_at(tether, 0.0)?;
            return Err(PlotError::Data {
                file: run.dir().join(NODES_FILE),
                message: format!("no rows for tether `{tether}`"),
            });
        }
    };
    let (lo, hi) = (node_times[0], node_times[node_times.len() - 1]);
    // An instant counts as inside the run if it is within half an output interval of it.
    let half_dt = if node_times.len() > 1 {
        0.5 * (hi - lo) / (node_times.len() - 1) as f64
    } else {
        0.0
    };
    let to_mount = has_to_mount(run, tether);
    let mut traces = Vec::new();
    let mut markers = Vec::new();
    let mut drawn = 0;
    for (i, &t) in instants.iter().enumerate() {
        if !t.is_finite() || t < lo - half_dt || t > hi + half_dt {
            continue;
        }
        let snap = run.nodes_at(tether, t)?;
        // Coiled elements sit on the winch drum, not in the water; the mount point (node 0) is
        // always part of the hanging line.
        let pts: Vec<(f64, f64)> = snap
            .nodes
            .iter()
            .filter(|n| n.released || n.index == 0)
            .map(|n| (n.position[0], n.position[2]))
            .collect();
        if pts.is_empty() {
            continue;
        }
        let c = color(i);
        if let Some(root) = snap.nodes.iter().find(|n| n.index == 0) {
            markers.push(Trace::new(
                None,
                vec![(root.position[0], root.position[2])],
                c,
                Mark::Square,
            ));
        }
        if to_mount {
            if let Some(last) = snap.nodes.last().filter(|n| n.index > 0) {
                markers.push(Trace::new(
                    None,
                    vec![(last.position[0], last.position[2])],
                    c,
                    Mark::Triangle,
                ));
            }
        }
        traces.push(Trace::new(
            Some(format!("t{i} = {} s", fmt_num(snap.t, 3))),
            pts,
            c,
            Mark::Line,
        ));
        drawn += 1;
    }
    if drawn == 0 {
        let list: Vec<String> = instants.iter().map(|t| fmt_num(*t, 3)).collect();
        return Err(PlotError::Data {
            file: run.dir().join(NODES_FILE),
            message: format!(
                "none of the instants [{}] s lies within the node output of `{tether}` ({} .. {} s)",
                list.join(", "),
                fmt_num(lo, 3),
                fmt_num(hi, 3)
            ),
        });
    }
    // Markers after the lines so that they are on top.
    traces.extend(markers);
    let gray = crate::render::PALETTE[7];
    let mut extra_legend = vec![LegendEntry {
        label: "root mount".into(),
        color: gray,
        mark: Mark::Square,
        width: 3,
    }];
    if to_mount {
        extra_legend.push(LegendEntry {
            label: "fast-end mount".into(),
            color: gray,
            mark: Mark::Triangle,
            width: 3,
        });
    }
    let arrow = run.current().and_then(|c| {
        let speed = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        if speed.is_nan() || speed <= 0.0 {
            return None;
        }
        let in_plane = c[0].hypot(c[2]);
        let speed_s = if speed >= 0.1 {
            format!("{speed:.1}")
        } else {
            fmt_num(speed, 4)
        };
        Some(if in_plane > 1e-6 * speed {
            Arrow {
                dir: (c[0], c[2]),
                label: format!("current {speed_s} m/s"),
            }
        } else {
            Arrow {
                dir: (0.0, 0.0),
                label: format!("current {speed_s} m/s along y"),
            }
        })
    });
    Ok(Panel {
        x_label: "x, m".into(),
        y_label: "z, m".into(),
        traces,
        extra_legend,
        equal_aspect: true,
        arrow,
        ..Panel::default()
    })
}

fn scene_suffix(run: &Run) -> String {
    run.summary()
        .and_then(|s| s.scene.as_deref())
        .map(|s| format!(" ({s})"))
        .unwrap_or_default()
}

fn force_panel(
    run: &Run,
    tether: &str,
    end: &str,
    t_range: (f64, f64),
) -> Result<Panel, PlotError> {
    let mut traces = Vec::new();
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        traces.push(Trace::new(
            Some(format!("F_{axis}")),
            series(run, &format!("{tether}.force_{end}_{axis}"))?,
            color(k),
            Mark::Line,
        ));
    }
    Ok(Panel {
        x_label: "t, s".into(),
        y_label: "force, N".into(),
        traces,
        x_range: Some(t_range),
        ..Panel::default()
    })
}

/// Draws Figures 5 a–d (or 6 a–d, with `prefix` "fig6") of the paper for `tether` at the
/// paper's instants [`PAPER_INSTANTS`]; see [`paper_figures_at`].
pub fn paper_figures(
    run: &Run,
    tether: &str,
    prefix: &str,
    bound: Option<f64>,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    paper_figures_at(run, tether, prefix, bound, &PAPER_INSTANTS, out_dir)
}

/// Draws the four figures `<prefix>a_shapes.png`, `<prefix>b_lengths.png`,
/// `<prefix>c_root_force.png`, `<prefix>d_fast_force.png` into `out_dir` (created if missing)
/// and returns their paths in that order.
///
/// `instants` (s) are the shape-plot times; those outside the run are left out, the others are
/// drawn at the nearest output instant. `bound` is the paper's accuracy bound as a fraction of
/// L_r (e.g. 0.0003), drawn as a dashed line in panel b. All inputs are checked before any file
/// is written, so an error leaves no partial set of figures.
pub fn paper_figures_at(
    run: &Run,
    tether: &str,
    prefix: &str,
    bound: Option<f64>,
    instants: &[f64],
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let figs = paper_figure_set(run, tether, prefix, bound, instants)?;
    write_all(&figs, out_dir)
}

/// Writes (figure, file name) pairs into `out_dir`, creating it if missing.
pub(crate) fn write_all(
    figs: &[(Figure, String)],
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_dir(out_dir)?;
    let mut out = Vec::with_capacity(figs.len());
    for (fig, name) in figs {
        let path = out_dir.join(name);
        write_png(fig, &path)?;
        out.push(path);
    }
    Ok(out)
}

/// The four figures of [`paper_figures_at`] with their file names, built but not drawn.
fn paper_figure_set(
    run: &Run,
    tether: &str,
    prefix: &str,
    bound: Option<f64>,
    instants: &[f64],
) -> Result<Vec<(Figure, String)>, PlotError> {
    check_file_name(prefix)?;
    if let Some(b) = bound {
        if !(b.is_finite() && b > 0.0) {
            return Err(PlotError::InvalidArgument(format!(
                "bound {b} must be a positive fraction of L_r (e.g. 0.0003 for 0.03 %)"
            )));
        }
    }
    let t_range = time_range(&[run]).ok_or_else(|| PlotError::Data {
        file: run.dir().join(crate::run::TIMESERIES_FILE),
        message: "fewer than two distinct output instants: nothing to draw against time".into(),
    })?;
    let fig_name = display_prefix(prefix);
    let scene = scene_suffix(run);

    let shapes = Figure {
        title: format!("{fig_name}a: {tether} in the x–z plane{scene}"),
        size: DEFAULT_SIZE,
        panels: vec![shapes_panel(run, tether, instants)?],
    };

    let l_r = series(run, &format!("{tether}.paid_out"))?;
    let l_a = series(run, &format!("{tether}.length"))?;
    let rel: Vec<(f64, f64)> = l_a
        .iter()
        .zip(&l_r)
        .map(|(&(t, a), &(_, r))| {
            let e = if r > 0.0 {
                100.0 * (a - r).abs() / r
            } else {
                f64::NAN
            };
            (t, e)
        })
        .collect();
    let mut err_traces = vec![Trace::new(
        Some("|L_a − L_r| / L_r".into()),
        rel,
        color(3),
        Mark::Line,
    )];
    if let Some(b) = bound {
        err_traces.push(
            Trace::new(
                Some(format!("paper bound {} %", fmt_num(100.0 * b, 6))),
                vec![(t_range.0, 100.0 * b), (t_range.1, 100.0 * b)],
                BLACK,
                Mark::Dashed,
            )
            .width(3),
        );
    }
    let lengths = Figure {
        title: format!("{fig_name}b: released length and sum of link lengths, {tether}{scene}"),
        size: DEFAULT_SIZE,
        panels: vec![
            Panel {
                x_label: "t, s".into(),
                y_label: "length, m".into(),
                traces: vec![
                    // L_r wide and light underneath, L_a narrow on top: both stay visible
                    // where they coincide.
                    Trace::new(
                        Some("L_r (paid out)".into()),
                        l_r,
                        RGBColor(255, 170, 90),
                        Mark::Line,
                    )
                    .width(9),
                    Trace::new(Some("L_a (sum of links)".into()), l_a, color(0), Mark::Line)
                        .width(3),
                ],
                x_range: Some(t_range),
                ..Panel::default()
            },
            Panel {
                x_label: "t, s".into(),
                y_label: "relative error, %".into(),
                traces: err_traces,
                x_range: Some(t_range),
                y_from_zero: true,
                ..Panel::default()
            },
        ],
    };
    let root = Figure {
        title: format!("{fig_name}c: force on the root mount, {tether}{scene}"),
        size: DEFAULT_SIZE,
        panels: vec![force_panel(run, tether, "from", t_range)?],
    };
    let fast = Figure {
        title: format!("{fig_name}d: force on the fast-end mount, {tether}{scene}"),
        size: DEFAULT_SIZE,
        panels: vec![force_panel(run, tether, "to", t_range)?],
    };

    Ok([
        (shapes, "a_shapes"),
        (lengths, "b_lengths"),
        (root, "c_root_force"),
        (fast, "d_fast_force"),
    ]
    .into_iter()
    .map(|(fig, suffix)| (fig, format!("{prefix}{suffix}.png")))
    .collect())
}

/// Overlays two runs of the same tether (the paper's Figures 7 and 8: LMS against ACEAM) and
/// writes three figures into `out_dir` (created if missing), named by `names`: the sum of link
/// lengths of both runs with L_r (taken from run `a`), the root-mount tension magnitude and the
/// fast-end tension magnitude, all against time. Returns the paths in that order.
pub fn compare(
    a: &Run,
    label_a: &str,
    b: &Run,
    label_b: &str,
    tether: &str,
    out_dir: &Path,
    names: CompareNames,
) -> Result<Vec<PathBuf>, PlotError> {
    let figs = compare_figure_set(a, label_a, b, label_b, tether, &names)?;
    write_all(&figs, out_dir)
}

/// The three figures of [`compare`] with their file names, built but not drawn.
fn compare_figure_set(
    a: &Run,
    label_a: &str,
    b: &Run,
    label_b: &str,
    tether: &str,
    names: &CompareNames,
) -> Result<Vec<(Figure, String)>, PlotError> {
    for n in [&names.lengths, &names.root_tension, &names.fast_tension] {
        check_file_name(n)?;
    }
    let t_range = time_range(&[a, b]).ok_or_else(|| PlotError::Data {
        file: a.dir().join(crate::run::TIMESERIES_FILE),
        message: "fewer than two distinct output instants: nothing to draw against time".into(),
    })?;
    // Run a wide underneath, run b narrow on top: where they agree both remain visible.
    let pair = |column: &str, y_label: &str, extra: Option<Trace>| -> Result<Panel, PlotError> {
        let mut traces = vec![
            Trace::new(
                Some(label_a.to_string()),
                series(a, &format!("{tether}.{column}"))?,
                color(0),
                Mark::Line,
            )
            .width(7),
            Trace::new(
                Some(label_b.to_string()),
                series(b, &format!("{tether}.{column}"))?,
                color(1),
                Mark::Line,
            )
            .width(3),
        ];
        traces.extend(extra);
        Ok(Panel {
            x_label: "t, s".into(),
            y_label: y_label.into(),
            traces,
            x_range: Some(t_range),
            ..Panel::default()
        })
    };
    let l_r = Trace::new(
        Some("L_r (paid out)".into()),
        series(a, &format!("{tether}.paid_out"))?,
        BLACK,
        Mark::Dashed,
    )
    .width(2);
    let figs = [
        (
            Figure {
                title: format!("Sum of link lengths, {tether}: {label_a} vs {label_b}"),
                size: DEFAULT_SIZE,
                panels: vec![pair("length", "length, m", Some(l_r))?],
            },
            &names.lengths,
        ),
        (
            Figure {
                title: format!("Root-mount tension, {tether}: {label_a} vs {label_b}"),
                size: DEFAULT_SIZE,
                panels: vec![pair("tension_from", "|F_root|, N", None)?],
            },
            &names.root_tension,
        ),
        (
            Figure {
                title: format!("Fast-end tension, {tether}: {label_a} vs {label_b}"),
                size: DEFAULT_SIZE,
                panels: vec![pair("tension_to", "|F_fast|, N", None)?],
            },
            &names.fast_tension,
        ),
    ];
    Ok(figs.into_iter().map(|(f, n)| (f, n.clone())).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::render;
    use crate::synthetic::{write_run, SynthSpec};

    fn temp_run(name: &str, spec: &SynthSpec) -> (PathBuf, Run) {
        let dir =
            std::env::temp_dir().join(format!("undertow-plot-unit-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        write_run(&dir, spec).unwrap();
        let run = Run::load(&dir).unwrap();
        (dir, run)
    }

    #[test]
    fn display_prefix_turns_fig_numbers_into_figure_names() {
        assert_eq!(display_prefix("fig5"), "Fig. 5");
        assert_eq!(display_prefix("fig12"), "Fig. 12");
        assert_eq!(display_prefix("figx"), "figx");
        assert_eq!(display_prefix("run"), "run");
    }

    #[test]
    fn shapes_skip_coiled_elements_but_keep_the_root_mount() {
        let spec = SynthSpec {
            variable_length: true,
            ..SynthSpec::default()
        };
        let (dir, run) = temp_run("coiled", &spec);
        // At 35 s, L_r = 87.5 m: one 10 m element is on the drum.
        let panel = shapes_panel(&run, "umbilical", &[35.0]).unwrap();
        let line = &panel.traces[0];
        assert_eq!(line.label.as_deref(), Some("t0 = 35 s"));
        assert_eq!(line.points.len(), spec.elements + 2 - 1);
        assert_eq!(line.points[0], (0.0, 0.0));
        // The synthetic writer parks coiled elements at (5, 5): none may be drawn.
        assert!(line.points.iter().all(|p| *p != (5.0, 5.0)));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn instants_outside_the_run_are_left_out_and_none_inside_is_an_error() {
        let (dir, run) = temp_run("instants", &SynthSpec::default());
        let panel = shapes_panel(&run, "umbilical", &[0.0, 35.0, 100.0]).unwrap();
        let labels: Vec<_> = panel
            .traces
            .iter()
            .filter_map(|t| t.label.clone())
            .collect();
        assert_eq!(labels, vec!["t0 = 0 s", "t1 = 35 s"]);
        // Two lines, two root markers, two fast-end markers.
        assert_eq!(panel.traces.len(), 6);
        let e = shapes_panel(&run, "umbilical", &[100.0, 200.0]).unwrap_err();
        assert!(e.to_string().contains("nodes.csv"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn current_arrow_follows_summary_and_is_absent_in_vacuum() {
        let (dir, run) = temp_run("current", &SynthSpec::default());
        let arrow = shapes_panel(&run, "umbilical", &PAPER_INSTANTS)
            .unwrap()
            .arrow
            .unwrap();
        assert_eq!(arrow.dir, (-1.0, 0.0));
        assert_eq!(arrow.label, "current 1.0 m/s");
        let _ = std::fs::remove_dir_all(&dir);
        let (dir, run) = temp_run(
            "vacuum",
            &SynthSpec {
                current: false,
                ..SynthSpec::default()
            },
        );
        assert!(shapes_panel(&run, "umbilical", &PAPER_INSTANTS)
            .unwrap()
            .arrow
            .is_none());
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn free_end_gets_no_fast_end_marker() {
        let dir =
            std::env::temp_dir().join(format!("undertow-plot-unit-{}-free", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("timeseries.csv"),
            "t,rope.tension_from,rope.tension_to\n0,5,0\n1,6,0\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("nodes.csv"),
            "t,tether,node,x,y,z,released\n0,rope,0,0,0,0,1\n0,rope,1,0,0,-1,1\n\
             1,rope,0,0,0,0,1\n1,rope,1,0.1,0,-1,1\n",
        )
        .unwrap();
        let run = Run::load(&dir).unwrap();
        let panel = shapes_panel(&run, "rope", &[0.0, 1.0]).unwrap();
        assert!(panel.traces.iter().all(|t| t.mark != Mark::Triangle));
        assert!(panel.traces.iter().any(|t| t.mark == Mark::Square));
        assert!(panel
            .extra_legend
            .iter()
            .all(|e| e.label != "fast-end mount"));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn rendered_shapes_have_equal_metres_per_pixel_and_every_distinct_instant_visible() {
        let (dir, run) = temp_run("aspect", &SynthSpec::default());
        let fig = Figure {
            title: "shapes".into(),
            size: DEFAULT_SIZE,
            panels: vec![shapes_panel(&run, "umbilical", &PAPER_INSTANTS).unwrap()],
        };
        crate::render::ensure_font().unwrap();
        let img = render(&fig).unwrap();
        let p = img.panels[0];
        let mx = (p.x_range.1 - p.x_range.0) / f64::from(p.dims.0);
        let mz = (p.y_range.1 - p.y_range.0) / f64::from(p.dims.1);
        assert!((mx / mz - 1.0).abs() < 1e-9, "x {mx} m/px, z {mz} m/px");
        // The synthetic tether is at rest over 0-10 s and 35-45 s, so t0 lies under t1 and t3
        // under t4; every other instant must show in its own colour.
        for i in [1, 2, 4, 5, 6] {
            let n = img.count_color(p.origin, p.dims, color(i), 12);
            assert!(n > 400, "instant t{i}: only {n} pixels of its colour");
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    /// Renders each figure and checks that every labelled trace shows in its colour inside
    /// its panel's plotting area (so data, not just axes, was drawn).
    fn assert_traces_visible(figs: &[(Figure, String)]) {
        crate::render::ensure_font().unwrap();
        for (fig, name) in figs {
            let img = render(fig).unwrap();
            assert_eq!(img.size, DEFAULT_SIZE);
            for (panel, info) in fig.panels.iter().zip(&img.panels) {
                for tr in panel.traces.iter().filter(|t| t.label.is_some()) {
                    let n = img.count_color(info.origin, info.dims, tr.color, 12);
                    assert!(n > 300, "{name}: `{:?}` has only {n} pixels", tr.label);
                }
            }
        }
    }

    #[test]
    fn time_figures_draw_every_series_inside_the_plotting_area() {
        let (dir, run) = temp_run("timefigs", &SynthSpec::default());
        let figs =
            paper_figure_set(&run, "umbilical", "fig5", Some(3e-4), &PAPER_INSTANTS).unwrap();
        let names: Vec<&str> = figs.iter().map(|(_, n)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "fig5a_shapes.png",
                "fig5b_lengths.png",
                "fig5c_root_force.png",
                "fig5d_fast_force.png"
            ]
        );
        // Shapes are checked per instant above (some instants coincide in the synthetic run).
        assert_traces_visible(&figs[1..]);
        let bound = &figs[1].0.panels[1].traces[1];
        assert_eq!(bound.label.as_deref(), Some("paper bound 0.03 %"));
        assert_eq!(bound.points[0].1, 0.03);
        let (dir_b, lms) = temp_run(
            "timefigs-lms",
            &SynthSpec {
                lms_like: true,
                ..SynthSpec::default()
            },
        );
        let cmp = compare_figure_set(
            &lms,
            "LMS",
            &run,
            "ACEAM",
            "umbilical",
            &CompareNames::default(),
        )
        .unwrap();
        assert_traces_visible(&cmp);
        let _ = std::fs::remove_dir_all(dir);
        let _ = std::fs::remove_dir_all(dir_b);
    }

    #[test]
    fn relative_error_panel_is_the_percent_difference_of_the_length_columns() {
        let (dir, run) = temp_run("relerr", &SynthSpec::default());
        let figs = paper_figure_set(&run, "umbilical", "fig5", None, &PAPER_INSTANTS).unwrap();
        let err = &figs[1].0.panels[1].traces;
        assert_eq!(err.len(), 1, "no bound line without a bound");
        let l_a = run.column("umbilical.length").unwrap();
        let l_r = run.column("umbilical.paid_out").unwrap();
        for (k, &(t, e)) in err[0].points.iter().enumerate() {
            assert_eq!(t, run.times()[k]);
            let want = 100.0 * (l_a[k] - l_r[k]).abs() / l_r[k];
            assert!((e - want).abs() <= 1e-12 * want.max(1e-12));
        }
        let _ = std::fs::remove_dir_all(dir);
    }
}
