//! A long tether on the implicit scheme (issue 15): 10 001 elements (1 cm links) hang, are
//! pulled sideways at the root and hauled in and paid out by a winch there, without
//! divergence and with a bounded length error; and what `solver: Auto` picks.
//!
//! The 10 001-element run takes minutes: `cargo test -p undertow-scene --test long_tether --
//! --include-ignored --nocapture` (docs/performance.md, "The long_tether test passes").
//! Measured (session 10, test profile): N = 10 001 takes 2921 accepted steps (719 rejected,
//! 190 Newton failures), 27 132 RHS evaluations, 506 Jacobians and 1876 factorizations, max
//! |length error| 0.0123 %, 95 s user CPU (loaded); N = 101 162 steps (41 rejected), 1216
//! evaluations, 0.0190 %. Since helper winch17 (the coiled elements' rows exact in the
//! Jacobian) N = 10 001 takes 3012 steps (730 rejected, 213 Newton failures), 25 957
//! evaluations, 453 Jacobians, 1854 factorizations, 0.0109 %, 90 s (loaded); N = 101 the same.
//!
//! The drum is a real one in two ways that the paper's scenario 5.2 does not need (traced in
//! sessions 9 and 10, docs/performance.md):
//! - Its rate is ramped (`max_accel: Some(5.0)`, 0.1 s to reach 0.5 m/s). An instantaneous
//!   rate step sets the line, held rigid by the exact regulator (about 18 kg with the added
//!   mass), ringing axially on the root's end spring (1e6 N/m at 1 cm links, period 27 ms,
//!   about ±2400 N): in the compression half-periods the spring pushes the line, and a pushing
//!   1 cm link throws its element sideways once the root moves sideways (step size underflow
//!   at 0.380 s without a floor, 0.493 s with `coil_floor` 0.5, 0.402 s with 0.9).
//! - An element is coiled while its drum link is still half a link long (`coil_floor:
//!   Some(0.5)`), so that link never shrinks to nothing. With the ramp alone the run
//!   underflowed at 0.816 s (element 47, v_x), 16 ms after the root's sideways stop, while
//!   paying out: an element released onto a drum link of nearly zero length. Floors of 0.35
//!   to 0.5 pass; 0.25 (0.866 s) and 0.75 (0.650 s) underflow: a window (docs).

use undertow_graph::{Graph, Recorder};
use undertow_ode::{Flow, Method, Stats};

/// A free-hanging 100 m tether (straight down, at rest, still water: its equilibrium) whose
/// root moves 0.5 m sideways at 1 m/s during 0.3-0.8 s while the winch at the root hauls in
/// 0.2 m (0.2-0.6 s, ramped: all in by 0.7 s) and pays it out again (0.7-1.1 s, all out by
/// 1.2 s).
fn scene(elements: usize, solver: &str) -> String {
    format!(
        r#"Scene(
    name: "hang-pull-pay-out",
    duration: 1.2,
    gravity: 9.81,
    water: Some(Water(density: 1024.0, current: Uniform((0.0, 0.0, 0.0)), free_surface: false)),
    {solver}
    output: Output(dt: 0.1),
    points: [
        Point(name: "root", motion: Piecewise(start: (0.0, 0.0, 0.0), segments: [
            (until: 0.3, velocity: (0.0, 0.0, 0.0)),
            (until: 0.8, velocity: (1.0, 0.0, 0.0)),
        ])),
    ],
    tethers: [
        Tether(
            name: "umbilical",
            from: Mount(at: "root"),
            to: Free,
            length: 100.0,
            elements: {elements},
            diameter: 0.01,
            linear_density: 0.1,
            drag: Drag(normal: 1.0, tangential: 0.1, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),
            initial_shape: Straight,
            winch: Some(Winch(at: From, max_accel: Some(5.0), coil_floor: Some(0.5), segments: [
                (from: 0.2, until: 0.6, rate: -0.5),
                (from: 0.7, until: 1.1, rate: 0.5),
            ])),
        ),
    ],
)"#
    )
}

struct Length {
    col: Option<usize>,
    /// (t, released length) at each output instant.
    rows: Vec<(f64, f64)>,
}

impl Recorder for Length {
    fn row(&mut self, graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        let c = *self.col.get_or_insert_with(|| {
            let cols = graph.columns();
            cols.iter()
                .position(|s| s == "umbilical.paid_out")
                .expect("the paid_out column")
        });
        self.rows.push((t, row[c]));
        Flow::Continue
    }
}

/// Runs the scene: the method, the counters, the largest |length error| (a fraction) and the
/// released length at each output instant.
fn run(elements: usize, solver: &str) -> (Method, Stats, f64, Vec<(f64, f64)>) {
    let scene = undertow_scene::parse(&scene(elements, solver), "long_tether.ron")
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = undertow_scene::build(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut y = sim.graph.initial_state();
    let mut rec = Length {
        col: None,
        rows: Vec::new(),
    };
    let stats = undertow_graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rec)
        .unwrap_or_else(|f| panic!("N = {elements}: {f}"));
    let err = sim
        .graph
        .summaries()
        .into_iter()
        .find(|(name, _)| name == "umbilical")
        .and_then(|(_, s)| s.into_iter().find(|(k, _)| k == "max_abs_length_error"))
        .map(|(_, v)| v)
        .expect("length error");
    (sim.method, stats, err, rec.rows)
}

fn check(elements: usize, bound: f64) {
    let (method, stats, err, rows) = run(elements, "solver: Implicit(rtol: 1e-3, atol: 1e-6),");
    assert!(matches!(method, Method::Implicit(_)));
    eprintln!(
        "N = {elements}: {} steps ({} rejected, {} Newton failures), {} RHS evaluations, {} \
         Jacobians, {} factorizations; max |length error| {:.4} %",
        stats.accepted,
        stats.rejected,
        stats.newton_failures,
        stats.rhs_evals,
        stats.jacobian_evals,
        stats.factorizations,
        100.0 * err
    );
    // the run reached its end, hauled in 0.2 m and paid it out again (the ramps lag the
    // schedule by 0.5^2 / (2 x 5) = 0.025 m until each segment's ramp-down)
    let at = |t: f64| rows.iter().find(|r| (r.0 - t).abs() < 1e-9).expect("row").1;
    assert!((at(0.0) - 100.0).abs() < 1e-12);
    assert!((at(0.6) - 99.825).abs() < 1e-9, "{}", at(0.6));
    assert!((at(0.7) - 99.8).abs() < 1e-9, "{}", at(0.7));
    assert!((at(1.2) - 100.0).abs() < 1e-9, "{}", at(1.2));
    assert!(
        err < bound,
        "N = {elements}: length error {err:e} >= {bound:e}"
    );
}

#[test]
fn hundred_one_elements_hang_are_pulled_and_paid_out_with_the_length_held() {
    // measured 0.0190 %: the end spring's stretch under the line's wet weight and the pull
    check(101, 5e-4);
}

#[test]
#[ignore = "minutes: 10 001 elements (module doc)"]
fn ten_thousand_one_elements_hang_are_pulled_and_paid_out_with_the_length_held() {
    check(10_001, 1e-3);
}

#[test]
fn auto_takes_the_explicit_scheme_for_short_tethers_and_the_implicit_one_for_long() {
    for (elements, implicit) in [(101, false), (1001, true)] {
        let scene = undertow_scene::parse(&scene(elements, ""), "auto.ron").expect("scene");
        assert!(matches!(scene.solver, undertow_scene::Solver::Auto { .. }));
        let sim = undertow_scene::build(&scene).expect("build");
        assert_eq!(
            matches!(sim.method, Method::Implicit(_)),
            implicit,
            "N = {elements}"
        );
        let why = sim.solver_choice.expect("the reason");
        assert!(why.contains(&format!("{elements} elements")), "{why}");
        eprintln!("N = {elements}: {why}");
    }
    // a scene that names its solver keeps it, with no reason to give
    let scene = undertow_scene::parse(
        &scene(1001, "solver: Dopri5(rtol: 1e-3, atol: 1e-6),"),
        "named.ron",
    )
    .expect("scene");
    let sim = undertow_scene::build(&scene).expect("build");
    assert!(matches!(sim.method, Method::Dopri5(_)) && sim.solver_choice.is_none());
}
