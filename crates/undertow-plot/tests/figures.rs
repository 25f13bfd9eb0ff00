//! End-to-end: synthetic run directories on disk -> Run::load -> PNG files.

#[path = "../src/synthetic.rs"]
mod synthetic;

use std::path::{Path, PathBuf};

use synthetic::{write_run, SynthSpec};
use undertow_plot::{
    compare, paper_figures, paper_figures_at, xy_chart, CompareNames, PlotError, Run, Series,
    SeriesStyle,
};

/// A fresh, empty directory under the system temp dir, unique to this process and test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("undertow-plot-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Width and height from the IHDR chunk (bytes 16..24, big-endian) of a PNG file.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR");
    let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
    let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    (w, h)
}

/// The synthetic runs (and every reader of a run) find a tether by the tether's own output
/// columns: a column renamed in the tether fails here.
#[test]
fn tether_columns_read_are_the_tethers_own_output_columns() {
    let n = undertow_plot::TETHER_COLUMNS.len();
    assert_eq!(
        undertow_plot::TETHER_COLUMNS[..],
        undertow_tether::OUTPUT_COLUMNS[..n]
    );
}

/// A blank 1600 x 1000 white PNG compresses to a few kB; a drawn figure is far larger.
const MIN_BYTES: u64 = 40_000;

fn assert_figure(path: &Path) {
    assert_eq!(png_size(path), (1600, 1000), "{}", path.display());
    let len = std::fs::metadata(path).unwrap().len();
    assert!(len > MIN_BYTES, "{} has only {len} bytes", path.display());
}

#[test]
fn load_reads_every_row_column_tether_and_the_summary() {
    let dir = temp_dir("load");
    write_run(&dir, &SynthSpec::default()).unwrap();
    let run = Run::load(&dir).unwrap();
    assert_eq!(run.times().len(), 701);
    assert_eq!(run.times()[0], 0.0);
    assert!((run.times()[700] - 70.0).abs() < 1e-9);
    // Points and unknown columns are kept but are not tethers.
    assert_eq!(run.tethers(), vec!["umbilical".to_string()]);
    assert_eq!(run.column("fast.z").unwrap()[0], -50.0);
    assert!(run.column("integrator.h").is_some());
    assert!(run.column("nope").is_none());
    let paid = run.column("umbilical.paid_out").unwrap();
    assert!(paid.iter().all(|&l| l == 100.0));
    let s = run.summary().unwrap();
    assert_eq!(s.scene.as_deref(), Some("synthetic-5.1"));
    assert_eq!(s.duration, Some(70.0));
    assert_eq!(run.current(), Some([-1.0, 0.0, 0.0]));
    let max_e = s.tethers["umbilical"].max_abs_length_error.unwrap();
    let col_max = run
        .column("umbilical.length_error")
        .unwrap()
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    assert!((max_e - col_max).abs() < 1e-9, "{max_e} vs {col_max}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn nodes_at_returns_the_nearest_output_instant_with_all_nodes_in_order() {
    let dir = temp_dir("nodes");
    write_run(&dir, &SynthSpec::default()).unwrap();
    let run = Run::load(&dir).unwrap();
    let snap = run.nodes_at("umbilical", 22.53).unwrap();
    assert!((snap.t - 22.5).abs() < 1e-9);
    assert_eq!(snap.nodes.len(), 11);
    assert!(snap
        .nodes
        .iter()
        .enumerate()
        .all(|(i, n)| n.index == i as u32));
    // Node 0 is the root mount at the origin, node N+1 the fast end at (0, 0, -50 + 12.5).
    assert_eq!(snap.nodes[0].position, [0.0, 0.0, 0.0]);
    let last = snap.nodes[10].position;
    assert!((last[2] - (-37.5)).abs() < 1e-6, "{last:?}");
    // Clamped outside the run.
    assert_eq!(run.nodes_at("umbilical", 1e9).unwrap().t, 70.0);
    let e = run.nodes_at("other", 0.0).unwrap_err();
    assert!(e.to_string().contains("nodes.csv") && e.to_string().contains("other"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn paper_figures_write_four_1600x1000_pngs_with_content() {
    let dir = temp_dir("paper");
    let run_dir = dir.join("run");
    write_run(&run_dir, &SynthSpec::default()).unwrap();
    let run = Run::load(&run_dir).unwrap();
    let out = dir.join("figs/nested");
    let files = paper_figures(&run, "umbilical", "fig5", Some(3e-4), &out).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "fig5a_shapes.png",
            "fig5b_lengths.png",
            "fig5c_root_force.png",
            "fig5d_fast_force.png"
        ]
    );
    for f in &files {
        assert!(f.starts_with(&out));
        assert_figure(f);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn variable_length_run_draws_fig6_with_coiled_elements() {
    let dir = temp_dir("fig6");
    let spec = SynthSpec {
        variable_length: true,
        ..SynthSpec::default()
    };
    write_run(&dir, &spec).unwrap();
    let run = Run::load(&dir).unwrap();
    let snap = run.nodes_at("umbilical", 35.0).unwrap();
    assert_eq!(snap.nodes.iter().filter(|n| !n.released).count(), 1);
    let files = paper_figures(&run, "umbilical", "fig6", Some(7e-4), &dir.join("out")).unwrap();
    assert_eq!(files.len(), 4);
    assert!(files[0].ends_with("fig6a_shapes.png"));
    files.iter().for_each(|f| assert_figure(f));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn compare_writes_three_pngs_under_the_given_names() {
    let dir = temp_dir("compare");
    write_run(&dir.join("acm"), &SynthSpec::default()).unwrap();
    write_run(
        &dir.join("lms"),
        &SynthSpec {
            lms_like: true,
            ..SynthSpec::default()
        },
    )
    .unwrap();
    let a = Run::load(&dir.join("lms")).unwrap();
    let b = Run::load(&dir.join("acm")).unwrap();
    let out = dir.join("out");
    let files = compare(
        &a,
        "LMS",
        &b,
        "ACEAM",
        "umbilical",
        &out,
        CompareNames::default(),
    )
    .unwrap();
    assert_eq!(
        files,
        vec![
            out.join("lengths.png"),
            out.join("root_tension.png"),
            out.join("fast_tension.png")
        ]
    );
    files.iter().for_each(|f| assert_figure(f));
    let names = CompareNames {
        lengths: "fig7a_lengths_lms40.png".into(),
        ..CompareNames::default()
    };
    let files = compare(&a, "LMS", &b, "ACEAM", "umbilical", &out, names).unwrap();
    assert!(files[0].ends_with("fig7a_lengths_lms40.png"));
    assert_figure(&files[0]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn xy_chart_draws_log_log_series_and_rejects_undrawable_input() {
    let dir = temp_dir("xy");
    let cost: Vec<f64> = (0..10).map(|i| 10f64.powf(2.0 + 0.4 * i as f64)).collect();
    let series = [
        Series {
            label: "rk4".into(),
            points: cost.iter().map(|&c| (c, 1e10 * c.powi(-4))).collect(),
            style: SeriesStyle::LinePoints,
        },
        Series::points(
            "dopri5",
            cost.iter().map(|&c| (c, 1e12 * c.powi(-5))).collect(),
        ),
        Series::line(
            "zero error is skipped on a log axis",
            vec![(100.0, 0.0), (1e4, 0.0)],
        ),
    ];
    let path = dir.join("pareto.png");
    let written = xy_chart(&path, "Pareto", "cost", "error", &series, true, true).unwrap();
    assert_eq!(written, path);
    assert_figure(&path);
    let bad = [Series::points("zeros", vec![(1.0, 0.0), (2.0, -1.0)])];
    let e = xy_chart(&dir.join("bad.png"), "x", "x", "y", &bad, false, true).unwrap_err();
    assert!(matches!(e, PlotError::InvalidArgument(_)), "{e}");
    assert!(!dir.join("bad.png").exists());
    assert!(xy_chart(&dir.join("none.png"), "x", "x", "y", &[], false, false).is_err());
    let _ = std::fs::remove_dir_all(dir);
}

/// Rewrites timeseries.csv without the named column.
fn drop_column(dir: &Path, column: &str) {
    let path = dir.join("timeseries.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == column).unwrap();
    let keep = |line: &str| {
        line.split(',')
            .enumerate()
            .filter(|(i, _)| *i != k)
            .map(|(_, c)| c)
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut out = keep(&header.join(","));
    out.push('\n');
    for l in lines {
        out.push_str(&keep(l));
        out.push('\n');
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn missing_column_is_an_error_naming_file_and_column_and_nothing_is_written() {
    let dir = temp_dir("missingcol");
    write_run(&dir, &SynthSpec::default()).unwrap();
    drop_column(&dir, "umbilical.force_to_z");
    let run = Run::load(&dir).unwrap();
    let out = dir.join("out");
    let e = paper_figures(&run, "umbilical", "fig5", Some(3e-4), &out).unwrap_err();
    match &e {
        PlotError::MissingColumn { file, column } => {
            assert_eq!(column, "umbilical.force_to_z");
            assert!(file.ends_with("timeseries.csv"));
        }
        other => panic!("expected MissingColumn, got {other}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains("timeseries.csv") && msg.contains("umbilical.force_to_z"),
        "{msg}"
    );
    assert!(!out.exists(), "no partial set of figures may be written");
    // The same for a tether that is not in the run.
    let e = paper_figures(&run, "ghost", "fig5", None, &out).unwrap_err();
    assert!(e.to_string().contains("ghost"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn missing_nodes_csv_is_an_error_naming_it() {
    let dir = temp_dir("nonodes");
    write_run(
        &dir,
        &SynthSpec {
            with_nodes: false,
            ..SynthSpec::default()
        },
    )
    .unwrap();
    let run = Run::load(&dir).unwrap();
    assert!(!run.has_nodes());
    let e = paper_figures(&run, "umbilical", "fig5", None, &dir.join("out")).unwrap_err();
    assert!(matches!(e, PlotError::MissingFile { .. }), "{e}");
    assert!(e.to_string().contains("nodes.csv"), "{e}");
    // compare does not need nodes.
    let files = compare(
        &run,
        "a",
        &run,
        "b",
        "umbilical",
        &dir.join("out"),
        CompareNames::default(),
    );
    assert_eq!(files.unwrap().len(), 3);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn missing_timeseries_is_an_error_naming_the_file() {
    let dir = temp_dir("empty");
    let e = Run::load(&dir).unwrap_err();
    assert!(matches!(e, PlotError::MissingFile { .. }), "{e}");
    assert!(e.to_string().contains("timeseries.csv"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn malformed_files_are_errors_naming_line_column_or_field() {
    let dir = temp_dir("malformed");
    std::fs::write(dir.join("timeseries.csv"), "t,a.length\n0,1\n0.1,abc\n").unwrap();
    let e = Run::load(&dir).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("timeseries.csv") && msg.contains("line 3") && msg.contains("a.length"),
        "{msg}"
    );
    std::fs::write(dir.join("timeseries.csv"), "t,a.length\n0,1,2\n").unwrap();
    let msg = Run::load(&dir).unwrap_err().to_string();
    assert!(msg.contains("line 2") && msg.contains("3 cells"), "{msg}");
    std::fs::write(dir.join("timeseries.csv"), "time,a.length\n0,1\n").unwrap();
    let msg = Run::load(&dir).unwrap_err().to_string();
    assert!(msg.contains("`t`"), "{msg}");
    std::fs::write(dir.join("timeseries.csv"), "t,a.length\n0,1\n").unwrap();
    std::fs::write(dir.join("summary.json"), r#"{"current_w": [1, 2]}"#).unwrap();
    let msg = Run::load(&dir).unwrap_err().to_string();
    assert!(
        msg.contains("summary.json") && msg.contains("current_w"),
        "{msg}"
    );
    std::fs::write(dir.join("summary.json"), r#"{"current_w": null}"#).unwrap();
    assert_eq!(Run::load(&dir).unwrap().current(), None);
    std::fs::write(
        dir.join("nodes.csv"),
        "t,tether,node,x,y,z,released\n0,a,zero,0,0,0,1\n",
    )
    .unwrap();
    let msg = Run::load(&dir).unwrap_err().to_string();
    assert!(msg.contains("nodes.csv") && msg.contains("`node`"), "{msg}");
    std::fs::write(dir.join("nodes.csv"), "t,tether,node,x,y\n0,a,0,0,0\n").unwrap();
    let msg = Run::load(&dir).unwrap_err().to_string();
    assert!(msg.contains("nodes.csv") && msg.contains("`z`"), "{msg}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn shape_instants_are_a_parameter_and_bad_arguments_are_errors() {
    let dir = temp_dir("instants");
    write_run(&dir, &SynthSpec::default()).unwrap();
    let run = Run::load(&dir).unwrap();
    let out = dir.join("out");
    let files = paper_figures_at(&run, "umbilical", "x", None, &[5.0, 60.0], &out).unwrap();
    assert!(files[0].ends_with("xa_shapes.png"));
    assert_figure(&files[0]);
    let e = paper_figures_at(&run, "umbilical", "x", None, &[500.0], &out).unwrap_err();
    assert!(e.to_string().contains("500"), "{e}");
    assert!(paper_figures(&run, "umbilical", "fig5", Some(-1.0), &out).is_err());
    assert!(paper_figures(&run, "umbilical", "a/b", None, &out).is_err());
    let _ = std::fs::remove_dir_all(dir);
}
