//! Issue 14: every resource a scene implies is refused with its number before it is allocated,
//! `check` is linear in the file, build-stage errors are placed in the file, and a run's output
//! directory is always whole and always that run's own (signals, stale files, full disks).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use undertow::scene::{parse, parse_with, Limits};

const BIN: &str = env!("CARGO_BIN_EXE_undertow");

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("undertow-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn asset(file: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(file);
    std::fs::read_to_string(p).unwrap()
}

/// A small scene: a 6 m tether of `elements` elements between two fixed points, in vacuum.
fn small(duration: &str, solver: &str, output: &str, elements: usize, winch: &str) -> String {
    format!(
        r#"Scene(
    name: "small",
    duration: {duration},
    gravity: 9.81,
    water: None,
    solver: {solver},
    output: {output},
    points: [
        Point(name: "root", motion: Fixed((0.0, 0.0, 0.0))),
        Point(name: "fast", motion: Fixed((4.0, 0.0, 0.0))),
    ],
    tethers: [
        Tether(
            name: "umbilical",
            from: Mount(at: "root"),
            to: Mount(at: "fast"),
            length: 6.0,
            elements: {elements},
            diameter: 0.01,
            linear_density: 0.1,
            drag: Drag(normal: 1.0, tangential: 0.1, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
            initial_shape: Polyline([(0.0, 0.0, 0.0), (2.0, 0.0, -2.23606797749979), (4.0, 0.0, 0.0)]),
            winch: {winch},
        ),
    ],
)
"#
    )
}

const DOPRI: &str = "Dopri5(rtol: 1e-6, atol: 1e-9)";

/// The error of `text`, which must be refused at `field` with every one of `words`.
fn refused(text: &str, field: &str, words: &[&str]) -> String {
    let e = parse(text, "case.ron").expect_err("refused");
    assert_eq!(e.field, field, "{e}");
    assert!(e.line > 0, "no position: {e}");
    let msg = e.to_string();
    for w in words {
        assert!(msg.contains(w), "`{w}` not in: {msg}");
    }
    msg
}

#[test]
fn output_rows_over_the_limit_are_refused_with_the_count_even_when_the_ratio_overflows() {
    let d = Limits::default().max_output_rows.to_string();
    refused(
        &small("1e300", DOPRI, "Output(dt: 5e-324)", 5, "None"),
        "output.dt",
        &[&d, "output rows", "inf", "--max-output-rows"],
    );
    // 560 s at 1e-9 s: 5.6e11 rows (the 560 GB the issue saw allocated up front)
    refused(
        &small("560.0", DOPRI, "Output(dt: 1e-9)", 5, "None"),
        "output.dt",
        &[
            "(this asks for 560000000001)",
            "a larger output.dt (at least 5.600e-5 s)",
        ],
    );
    // raised on purpose, the same scene is accepted up to the new limit
    let lim = Limits {
        max_output_rows: 10_001,
        ..Limits::default()
    };
    let text = small("1.0", DOPRI, "Output(dt: 1e-4)", 5, "None");
    assert!(parse_with(&text, "case.ron", &lim).is_ok());
    let lim = Limits {
        max_output_rows: 10_000,
        ..lim
    };
    let e = parse_with(&text, "case.ron", &lim).unwrap_err();
    assert!(
        e.expected
            .contains("at most 10000 output rows (this asks for 10001)"),
        "{e}"
    );
}

#[test]
fn node_rows_are_counted_as_rows_times_nodes_and_refused_with_the_remedy() {
    // 100,001 rows x 1,002 nodes (root, 1,000 elements, fast end) = 100,201,002 > 1e8
    refused(
        &small(
            "100.0",
            DOPRI,
            "Output(dt: 0.001, nodes: true)",
            1000,
            "None",
        ),
        "output.nodes",
        &[
            "nodes.csv rows",
            "100201002",
            "`nodes: false`",
            "--max-node-rows",
        ],
    );
    // the same rows without nodes.csv are fine
    assert!(parse(
        &small("100.0", DOPRI, "Output(dt: 0.001)", 1000, "None"),
        "c"
    )
    .is_ok());
}

#[test]
fn fixed_steps_and_a_tiny_h_max_are_refused_by_check_with_the_step_count() {
    refused(
        &small("3.0", "Rk4(h: 1e-300)", "Output(dt: 0.1)", 5, "None"),
        "solver.h",
        &[
            "steps (this asks for 3.000e300)",
            "--max-steps",
            "a larger fixed step",
        ],
    );
    refused(
        &small(
            "3.0",
            "Dopri5(rtol: 1e-6, atol: 1e-9, h_max: Some(1e-300))",
            "Output(dt: 0.1)",
            5,
            "None",
        ),
        "solver.h_max",
        &["steps (this asks for 3.000e300)", "a larger largest step"],
    );
}

#[test]
fn elements_of_all_tethers_together_are_bounded() {
    refused(
        &small("1.0", DOPRI, "Output(dt: 0.1)", 100_001, "None"),
        "tethers[0].elements",
        &["at most 100000 elements", "100001", "--max-elements"],
    );
}

#[test]
fn wave_components_are_refused_before_the_sea_is_realised() {
    let supply = asset("body_supply.ron");
    let waves = supply
        .lines()
        .find(|l| l.contains("waves:"))
        .unwrap()
        .trim()
        .trim_end_matches(',')
        .to_string();
    for (n, shown) in [
        ("10000000", "10000000"),
        ("18446744073709551615", "1.845e19"),
    ] {
        let text = supply.replace(
            &waves,
            &format!(
                "waves: Some(Jonswap(hs: 2.0, tp: 8.0, gamma: 3.3, direction: 0.0, components: {n}))"
            ),
        );
        refused(
            &text,
            "bodies[0].waves.components",
            &["at most 10000 wave components", shown],
        );
    }
}

#[test]
fn a_winch_segment_far_past_the_run_gives_no_breakpoints_after_it() {
    // hauling in 1 mm/s until 1e9 s: before the cut at the end time this asked for 1e6 m of
    // coiling, one breakpoint per 1.2 m link, in a loop that allocated until it aborted
    let winch =
        "Some(Winch(at: From, segments: [WinchSegment(from: 0.0, until: 1e9, rate: -0.001)], \
                 min_length: Some(1.0)))";
    let text = small("10.0", DOPRI, "Output(dt: 0.1)", 5, winch);
    let scene = parse(&text, "case.ron").unwrap();
    let sim = undertow::scene::build(&scene).unwrap();
    assert!(
        sim.span.breakpoints.len() <= 4,
        "{:?}",
        sim.span.breakpoints
    );
    // and many links crossed within the run are refused with their count
    let winch =
        "Some(Winch(at: From, segments: [WinchSegment(from: 0.0, until: 10.0, rate: -0.5)], \
                 min_length: Some(0.5)))";
    let text = small("10.0", DOPRI, "Output(dt: 0.1)", 1000, winch);
    let lim = Limits {
        max_breakpoints: 100,
        ..Limits::default()
    };
    let e = parse_with(&text, "case.ron", &lim).unwrap_err();
    assert_eq!(e.field, "tethers[0].winch.segments", "{e}");
    // 5 m hauled in over 6 mm links: 834 + 2
    assert!(
        e.expected
            .contains("at most 100 breakpoints (this asks for 836)"),
        "{e}"
    );
}

/// `n` winch segments that all overlap the first: every one is a validation problem.
fn overlapping_segments(n: usize) -> String {
    let segs: Vec<String> = (0..n)
        .map(|_| "WinchSegment(from: 0.0, until: 1.0, rate: 0.0)".to_string())
        .collect();
    let winch = format!("Some(Winch(at: From, segments: [{}]))", segs.join(", "));
    small("2.0", DOPRI, "Output(dt: 0.1)", 5, &winch)
}

#[test]
fn check_reads_the_file_a_bounded_number_of_times_however_many_problems_it_has() {
    let work = |n: usize| {
        let text = overlapping_segments(n);
        let before = undertow::scene::locate::scanned_bytes();
        let e = parse(&text, "case.ron").unwrap_err();
        assert_eq!(e.field, "tethers[0].winch.segments[1].from", "{e}");
        let scanned = undertow::scene::locate::scanned_bytes() - before;
        (scanned as f64, text.len() as f64)
    };
    let (w8, len8) = work(8_000);
    let (w16, len16) = work(16_000);
    // placing the first problems scans the text a fixed number of times (not once per problem:
    // 8,000 problems took 18 s before)
    assert!(
        w8 <= 2.0 * (undertow::scene::load::MAX_REPORTED as f64 + 1.0) * len8,
        "{w8} {len8}"
    );
    let growth = (w16 / w8) / (len16 / len8);
    assert!(
        (0.8..1.25).contains(&growth),
        "work grows {growth} x the size"
    );
}

#[test]
fn build_stage_errors_point_at_the_field_with_the_name_once() {
    let otter = asset("body_otter.ron");
    let text = otter.replace("Constant([100.0, 80.0])", "Constant([100.0])");
    let dir = scratch("build-err");
    let p = dir.join("otter.ron");
    std::fs::write(&p, &text).unwrap();
    let Err(e) = undertow::scene::load_simulation(&p, &Limits::default(), false) else {
        panic!("built")
    };
    let msg = e.to_string();
    assert_eq!(e.field, "bodies[0].command", "{msg}");
    let line = text.lines().position(|l| l.contains("Constant(")).unwrap() + 1;
    assert_eq!(e.line, line, "{msg}");
    assert!(
        msg.contains("2 values expected (one per thruster), got 1"),
        "{msg}"
    );
    assert_eq!(
        msg.matches("otter").count(),
        1,
        "the body's name repeated: {msg}"
    );
    // an infinite command names the value, not a count that matches
    let text = otter.replace("Constant([100.0, 80.0])", "Constant([100.0, inf])");
    std::fs::write(&p, &text).unwrap();
    let Err(e) = undertow::scene::load_simulation(&p, &Limits::default(), false) else {
        panic!("built")
    };
    let msg = e.to_string();
    assert!(msg.contains("value 1 is inf"), "{msg}");
    assert!(!msg.contains("got 2"), "{msg}");
}

#[test]
fn a_name_with_a_line_separator_gives_a_one_line_message() {
    let text = small("1.0", DOPRI, "Output(dt: 0.1)", 5, "None")
        .replace("name: \"umbilical\"", "name: \"umb\u{2028}ilical\nx\"");
    let msg = parse(&text, "case.ron").unwrap_err().to_string();
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(!msg.contains('\u{2028}'), "{msg}");
}

#[test]
fn straight_between_mounts_closer_than_the_length_starts_with_evenly_shortened_links() {
    // 4 m apart, 6 m of tether: docs/scene.md says the links start shorter, evenly spaced
    let text = small("1.0", DOPRI, "Output(dt: 0.1)", 5, "None").replace(
        "Polyline([(0.0, 0.0, 0.0), (2.0, 0.0, -2.23606797749979), (4.0, 0.0, 0.0)])",
        "Straight",
    );
    let scene = parse(&text, "case.ron").unwrap();
    let mut sim = undertow::scene::build(&scene).unwrap();
    let y = sim.graph.initial_state();
    let mut shapes = Vec::new();
    sim.graph.shapes(0.0, &y, &mut shapes);
    let pts: Vec<_> = shapes[0].1.iter().map(|(p, _)| *p).collect();
    assert_eq!(
        pts.len(),
        7,
        "root, 5 elements, fast end: 6 links of 1 m rest length"
    );
    for w in pts.windows(2) {
        let d = (w[1] - w[0]).norm();
        assert!(
            (d - 4.0 / 6.0).abs() < 1e-12,
            "link {d} m, expected 4 m / 6"
        );
    }
}

/// Rows of a CSV: every one ends with a newline and has as many cells as the header.
fn whole_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{} ends mid-row", path.display());
    let mut lines = text.lines();
    let cells = lines.next().unwrap().split(',').count();
    let mut n = 0;
    for l in lines {
        assert_eq!(
            l.split(',').count(),
            cells,
            "a cut row in {}: {l}",
            path.display()
        );
        n += 1;
    }
    n
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn a_signal_ends_the_run_with_whole_rows_and_a_summary_that_says_interrupted() {
    // a run of many minutes (1e8 fixed steps), stopped once it has written a few rows
    let dir = scratch("signal");
    let scene = dir.join("long.ron");
    std::fs::write(
        &scene,
        small(
            "1e5",
            "Rk4(h: 1e-3)",
            "Output(dt: 0.05, nodes: true)",
            5,
            "None",
        ),
    )
    .unwrap();
    for (sig, name) in [("TERM", "term"), ("INT", "int")] {
        let out = dir.join(name);
        // an earlier, finished run in the same directory must not survive as if it were this one
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("summary.json"), "{\"interrupted\": false}").unwrap();
        let mut child = Command::new(BIN)
            .args(["run", "--quiet", "--out"])
            .arg(&out)
            .arg(&scene)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        let ok = Command::new("kill")
            .args([&format!("-{sig}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(ok.success());
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no exit after SIG{sig}"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert!(!status.success(), "an interrupted run exits non-zero");
        assert!(err.contains("interrupted at t = "), "{err}");
        let s = summary(&out);
        assert_eq!(s["interrupted"], true, "{s}");
        let t = s["t_reached"].as_f64().unwrap();
        assert!(t > 0.0 && t < 1e5, "{t}");
        let rows = whole_rows(&out.join("timeseries.csv"));
        assert!(rows >= 2, "{rows} rows");
        // the rows cover up to where the run stopped, every 0.05 s from 0
        assert!(
            (rows as f64 - 1.0) * 0.05 <= t + 1e-9,
            "{rows} rows past t = {t}"
        );
        whole_rows(&out.join("nodes.csv"));
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("partial"))
            .collect();
        assert!(leftovers.is_empty(), "staging left behind");
    }
}

#[test]
fn a_run_replaces_an_earlier_run_whole_and_refuses_a_directory_of_other_files() {
    let dir = scratch("atomic");
    let scene = dir.join("s.ron");
    std::fs::write(&scene, small("0.5", DOPRI, "Output(dt: 0.1)", 5, "None")).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    for stale in ["nodes.csv", "fig5a.png", "summary.json"] {
        std::fs::write(out.join(stale), "stale").unwrap();
    }
    let o = Command::new(BIN)
        .args(["run", "--quiet", "--out"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["summary.json", "timeseries.csv"]);
    assert_eq!(summary(&out)["interrupted"], false);
    // a directory holding files no run writes is not replaced (`--out .` must be safe)
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = Command::new(BIN)
        .args(["run", "--quiet", "--out"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("notes.txt"), "{err}");
    assert!(out.join("notes.txt").exists() && out.join("timeseries.csv").exists());
}

#[test]
fn check_refuses_what_run_would_refuse_and_the_limit_is_raisable_on_the_command_line() {
    let dir = scratch("limits-cli");
    let scene = dir.join("s.ron");
    std::fs::write(&scene, small("1.0", DOPRI, "Output(dt: 1e-4)", 5, "None")).unwrap();
    let o = Command::new(BIN)
        .args(["check", "--max-output-rows", "1000"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("output.dt = 0.0001: expected at most 1000 output rows (this asks for 10001)"),
        "{err}"
    );
    let o = Command::new(BIN)
        .args(["check", "--max-output-rows", "10001"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
