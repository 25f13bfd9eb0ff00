//! Sweeps of scenario 5.1 cut to a few seconds: shards joined equal the whole sweep, a stopped
//! sweep resumes, a bad case is recorded and the rest run, metrics are the run's numbers.

use std::fs;
use std::path::{Path, PathBuf};

use undertow_graph::{Graph, Recorder};
use undertow_ode::Flow;
use undertow_sweep::table::TABLE;
use undertow_sweep::{merge, run_sweep, Plan, Shard, Table};

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("undertow-sweep-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

const METRICS: &str = r#"metrics: [
        Metric(name: "max_length_error", column: "umbilical.max_abs_length_error", stat: Summary),
        Metric(column: "umbilical.tension_to", stat: Final, until: 2.5),
        Metric(column: "umbilical.tension_from", stat: Max),
        Metric(column: "umbilical.tension_from", stat: Rms, from: 1.0),
    ]"#;

/// 3 element counts x 2 gains, 3 s of scenario 5.1 each.
fn grid(dir: &Path) -> PathBuf {
    let p = dir.join("grid.ron");
    fs::write(
        &p,
        format!(
            r##"Sweep(cases: Grid([
                (path: "duration", values: [3.0]),
                (path: r#"tethers["umbilical"].elements"#, values: [5, 9, 13]),
                (path: "tethers[0].model.ends.k", values: [1e3, 1e4]),
            ]), {METRICS})"##
        ),
    )
    .unwrap();
    p
}

#[test]
fn shards_merged_equal_the_unsharded_sweep() {
    let dir = scratch("shards");
    let plan = Plan::new(&scene(), &grid(&dir)).unwrap();
    assert_eq!(plan.cases.len(), 6);
    let whole = run_sweep(&plan, &dir.join("whole"), Shard::default(), Some(2), false).unwrap();
    assert_eq!((whole.ran, whole.not_ok), (6, 0));
    let mut shards = Vec::new();
    for index in 0..4 {
        let d = dir.join(format!("shard{index}"));
        let shard = Shard { index, count: 4 };
        let r = run_sweep(&plan, &d, shard, Some(1), false).unwrap();
        assert_eq!(r.ran, [2, 2, 1, 1][index]);
        shards.push(d);
    }
    let m = merge(&shards, &dir.join("merged")).unwrap();
    assert_eq!((m.rows, m.missing.len()), (6, 0));
    let a = Table::load(&dir.join("whole").join(TABLE)).unwrap();
    let b = Table::load(&m.path).unwrap();
    assert_eq!(a.without_timing(), b.without_timing());
    assert_ne!(
        a.header,
        a.without_timing().header,
        "the timing column is left out"
    );
    // Not a table of equal placeholders: the cases differ.
    let tension = a.column("max:umbilical.tension_from").unwrap();
    assert!(tension.windows(2).all(|w| w[0] != w[1]), "{tension:?}");
    // A merge of some shards says which cases are missing.
    let part = merge(&shards[..3], &dir.join("part")).unwrap();
    assert_eq!(part.missing, vec![3]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_stopped_sweep_runs_only_the_cases_it_has_not_recorded() {
    let dir = scratch("resume");
    let plan = Plan::new(&scene(), &grid(&dir)).unwrap();
    let out = dir.join("out");
    run_sweep(&plan, &out, Shard::default(), Some(2), false).unwrap();
    let full = Table::load(&out.join(TABLE)).unwrap();
    // As if killed after two cases, in the middle of writing a third row.
    let text = fs::read_to_string(out.join(TABLE)).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let cut = format!(
        "{}\n{}\n{}\n{}",
        lines[0],
        lines[2],
        lines[5],
        &lines[3][..10]
    );
    fs::write(out.join(TABLE), cut).unwrap();
    let r = run_sweep(&plan, &out, Shard::default(), Some(2), false).unwrap();
    assert_eq!((r.resumed, r.ran), (2, 4));
    let again = Table::load(&out.join(TABLE)).unwrap();
    assert_eq!(full.without_timing(), again.without_timing());
    // Everything recorded: nothing runs.
    let r = run_sweep(&plan, &out, Shard::default(), Some(2), false).unwrap();
    assert_eq!((r.resumed, r.ran), (6, 0));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_case_that_fails_is_recorded_with_its_message_and_the_others_run() {
    let dir = scratch("fail");
    let g = dir.join("list.ron");
    fs::write(
        &g,
        format!(
            r#"Sweep(cases: List(paths: ["duration", "tethers[0].length"],
                cases: [[2.0, 100.0], [2.0, -5.0], [1.0, 100.0]]), {METRICS})"#
        ),
    )
    .unwrap();
    let plan = Plan::new(&scene(), &g).unwrap();
    let r = run_sweep(&plan, &dir.join("out"), Shard::default(), Some(1), false).unwrap();
    assert_eq!((r.ran, r.not_ok), (3, 1));
    let t = Table::load(&r.table).unwrap();
    assert_eq!(t.column("status").unwrap(), ["ok", "failed", "ok"]);
    let msg = t.column("message").unwrap()[1];
    // The scene file's position of the field, the field, the swept value, the expectation.
    assert!(msg.contains("paper_5_1.ron:"), "{msg}");
    assert!(
        msg.contains("tethers[0].length = -5.0 (set by the sweep): expected"),
        "{msg}"
    );
    assert_eq!(t.column("rhs_evals").unwrap()[1], "0");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_path_or_column_that_does_not_exist_stops_the_sweep_and_names_close_matches() {
    let dir = scratch("paths");
    let g = dir.join("bad.ron");
    fs::write(
        &g,
        format!(r#"Sweep(cases: Grid([(path: "tethers[0].lenght", values: [1.0])]), {METRICS})"#),
    )
    .unwrap();
    let e = Plan::new(&scene(), &g).unwrap_err().to_string();
    assert!(e.contains("bad.ron: sweep path `tethers[0].lenght`"), "{e}");
    assert!(e.contains("close matches: `length`"), "{e}");
    fs::write(
        &g,
        r#"Sweep(cases: Grid([(path: "duration", values: [1.0])]),
                 metrics: [Metric(column: "umbilical.tension_too", stat: Max)])"#,
    )
    .unwrap();
    let e = Plan::new(&scene(), &g).unwrap_err().to_string();
    assert!(
        e.contains("no output column `umbilical.tension_too`"),
        "{e}"
    );
    assert!(e.contains("`umbilical.tension_to`"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}

/// Every value of one column, row by row.
struct Column {
    name: &'static str,
    rows: Vec<(f64, f64)>,
}

impl Recorder for Column {
    fn row(&mut self, graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        let i = graph.columns().iter().position(|c| c == self.name).unwrap();
        self.rows.push((t, row[i]));
        Flow::Continue
    }
}

#[test]
fn metrics_are_the_statistics_of_the_runs_own_rows() {
    let dir = scratch("metrics");
    let plan = Plan::new(&scene(), &grid(&dir)).unwrap();
    let case = &plan.cases[3];
    let o = plan.run_case(case);
    assert_eq!(o.status, "ok", "{}", o.message);
    let scene = plan.scene(case).unwrap();
    assert_eq!(scene.tethers[0].elements, 9);
    let mut sim = undertow_scene::build(&scene).unwrap();
    let mut y = sim.graph.initial_state();
    let mut from = Column {
        name: "umbilical.tension_from",
        rows: vec![],
    };
    undertow_graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut from).unwrap();
    let mut sim = undertow_scene::build(&scene).unwrap();
    let mut y = sim.graph.initial_state();
    let mut to = Column {
        name: "umbilical.tension_to",
        rows: vec![],
    };
    let stats =
        undertow_graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut to).unwrap();
    assert_eq!(o.rhs_evals, stats.rhs_evals);
    let final_to = to.rows.iter().rfind(|(t, _)| *t <= 2.5 + 1e-9).unwrap().1;
    let max_from = from.rows.iter().map(|r| r.1).fold(f64::MIN, f64::max);
    let late: Vec<f64> = from
        .rows
        .iter()
        .filter(|r| r.0 >= 1.0 - 1e-9)
        .map(|r| r.1)
        .collect();
    assert_eq!(late.len(), 21);
    let rms = (late.iter().map(|v| v * v).sum::<f64>() / late.len() as f64).sqrt();
    assert_eq!(o.metrics[1], final_to);
    assert_eq!(o.metrics[2], max_from);
    assert!(
        (o.metrics[3] - rms).abs() <= 1e-12 * rms,
        "{} {rms}",
        o.metrics[3]
    );
    let summary = sim.graph.summaries()[0]
        .1
        .iter()
        .find(|(k, _)| k == "max_abs_length_error")
        .unwrap()
        .1;
    assert_eq!(o.metrics[0], summary);
    fs::remove_dir_all(&dir).unwrap();
}

/// The longest-first order's estimate: proportional to the duration, growing with the element
/// count, and with a stiff end spring once its stability limit passes the accuracy limit
/// (docs/control.md's sweep: k = 1e6 N costs 5-8x the evaluations of k = 1e4 N).
#[test]
fn the_cost_estimate_grows_with_duration_elements_and_a_stiff_end_spring() {
    use undertow_scene::{Ends, TetherModelSpec};
    use undertow_sweep::run::estimated_cost;
    let base = undertow_scene::load(&scene()).unwrap();
    let cost = |f: &dyn Fn(&mut undertow_scene::SceneFile)| {
        let mut s = base.clone();
        f(&mut s);
        estimated_cost(&s)
    };
    let c0 = cost(&|_| {});
    let c2 = cost(&|s| s.duration *= 2.0);
    assert!((c2 / c0 - 2.0).abs() < 1e-12, "{c2} / {c0}");
    assert!(cost(&|s| s.tethers[0].elements = 201) > 1.9 * c0);
    let with_k = |k: f64| {
        cost(&|s| {
            if let TetherModelSpec::Aceam { ends, .. } = &mut s.tethers[0].model {
                *ends = Ends::Spring { k };
            }
        })
    };
    assert!(
        with_k(1e6) > 3.0 * with_k(1e4),
        "{} {}",
        with_k(1e6),
        with_k(1e4)
    );
    assert!(with_k(1e3) <= with_k(1e4));
}
