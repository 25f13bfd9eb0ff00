//! Many bodies in one implicit solve (issue 15): a cage hung from a deck point on a lift, with
//! K ROVs around it, each on its own tether to the cage (a garage of ROVs: an arrow, the cage's
//! states seen by every tether, each ROV's by its own). The block Jacobian differences the
//! bodies in colors (the cage alone, every ROV together: their rows do not overlap) and
//! factorizes the Schur complement on the bodies' states block-sparse (the ROVs eliminated
//! first, no fill). Checked: the colored Jacobian is the uncolored one, the sparse Schur
//! solve the dense one, and an implicit run agrees with DOPRI5 and with the dense fallback.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use undertow_graph::{Graph, Recorder};
use undertow_ode::{
    BlockJacobian, Dopri5Settings, Flow, ImplicitSettings, Method, NewtonIteration, OdeSystem,
    SchurSolve,
};

struct Nothing;
impl Recorder for Nothing {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], _row: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// The scene: a neutrally buoyant 800 kg cage 30 m below a deck point on a 29.5 m lift (15
/// elements), K BlueROV2 Heavy at 6 m from it in a ring, 1 m lower, each pushing 15 N outward
/// on a 7 m tether (7 elements, sagging) from the cage's rim; exact regulator, spring ends; a
/// 0.2 m/s current.
fn scene(k: usize) -> String {
    scene_with(k, [0.0; 3])
}

/// [`scene`] with each tether's `to` end at `rov_mount` \[m\] (body FLU) from its ROV's origin
/// (the ROV moved by the opposite, its tether where it was).
fn scene_with(k: usize, rov_mount: [f64; 3]) -> String {
    let mut bodies = String::from(
        r#"Body(
            name: "cage",
            model: Custom((
                mass: 800.0,
                center_of_gravity: (0.0, 0.0, -0.3),
                inertia: Diagonal((300.0, 300.0, 200.0)),
                added_mass: Diagonal((600.0, 600.0, 900.0, 100.0, 100.0, 50.0)),
                linear_damping: Diagonal((200.0, 200.0, 300.0, 100.0, 100.0, 100.0)),
                quadratic_damping: Diagonal((800.0, 800.0, 1200.0, 300.0, 300.0, 300.0)),
                restoring: Submerged(volume: 0.78049, center_of_buoyancy: (0.0, 0.0, 0.2)),
                thrusters: [],
            )),
            pose: (position: (0.0, 0.0, -30.0), orientation: (0.0, 0.0, 0.0)),
        ),
"#,
    );
    let mut tethers = String::from(
        r#"Tether(
            name: "lift",
            from: Mount(at: "deck"),
            to: Mount(at: "cage", offset: Some((0.0, 0.0, 0.5))),
            length: 29.5,
            elements: 15,
            diameter: 0.02,
            linear_density: 0.33,
            drag: Drag(normal: 1.2, tangential: 0.02, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 100000.0)),
            initial_shape: Straight,
            winch: None,
        ),
"#,
    );
    for i in 0..k {
        let a = std::f64::consts::TAU * i as f64 / k as f64;
        let (s, c) = a.sin_cos();
        let rov = [6.0 * c, 6.0 * s, -31.0];
        let mount = [0.5 * c, 0.5 * s, -0.5];
        let p0 = [mount[0], mount[1], -30.0 + mount[2]];
        // the midpoint lowered until the two segments are the tether's 7 m (bisection)
        let dist = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        let at = |sag: f64| {
            [
                0.5 * (p0[0] + rov[0]),
                0.5 * (p0[1] + rov[1]),
                0.5 * (p0[2] + rov[2]) - sag,
            ]
        };
        let (mut lo, mut hi) = (0.0, 7.0);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if dist(p0, at(m)) + dist(at(m), rov) < 7.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let mid = at(hi);
        bodies.push_str(&format!(
            r#"Body(
            name: "rov{i}",
            model: Preset("bluerov2_heavy"),
            pose: (position: ({:.12}, {:.12}, {:.12}), orientation: (0.0, 0.0, 0.0)),
            command: Force([(t: 0.0, force: ({:.12}, {:.12}, 0.0))]),
        ),
"#,
            rov[0] - rov_mount[0],
            rov[1] - rov_mount[1],
            rov[2] - rov_mount[2],
            15.0 * c,
            15.0 * s
        ));
        tethers.push_str(&format!(
            r#"Tether(
            name: "tether{i}",
            from: Mount(at: "cage", offset: Some(({:.12}, {:.12}, {:.12}))),
            to: Mount(at: "rov{i}", offset: Some(({:.12}, {:.12}, {:.12}))),
            length: 7.0,
            elements: 7,
            diameter: 0.008,
            linear_density: 0.0515,
            drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),
            initial_shape: Polyline([({:.12}, {:.12}, {:.12}), ({:.12}, {:.12}, {:.12}), ({:.12}, {:.12}, {:.12})]),
            winch: None,
        ),
"#,
            mount[0],
            mount[1],
            mount[2],
            rov_mount[0],
            rov_mount[1],
            rov_mount[2],
            p0[0],
            p0[1],
            p0[2],
            mid[0],
            mid[1],
            mid[2],
            rov[0],
            rov[1],
            rov[2]
        ));
    }
    format!(
        r#"Scene(
    name: "garage-{k}",
    duration: 1.0,
    gravity: 9.81,
    water: Some(Water(density: 1025.0, current: Uniform((0.2, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-4, atol: 1e-6),
    output: Output(dt: 0.1, nodes: false, figures: None),
    points: [Point(name: "deck", motion: Fixed((0.0, 0.0, 0.0)))],
    bodies: [
{bodies}    ],
    tethers: [
{tethers}    ],
)
"#
    )
}

/// A chain of `k` buoys (50 kg, 25 N net buoyancy each) rising from a seabed anchor 100 m down,
/// each 3 m above the last on a 2.4 m tether (4 elements) between their mounts 0.3 m below and
/// above their centres; exact regulator, spring ends (1e5 N/m), a 0.2 m/s current: a block
/// tridiagonal Schur complement.
fn chain(k: usize) -> String {
    let (mut bodies, mut tethers) = (String::new(), String::new());
    for i in 0..k {
        let z = -100.0 + 3.0 * (i + 1) as f64;
        bodies.push_str(&format!(
            r#"Body(
            name: "buoy{i}",
            model: Custom((
                mass: 50.0,
                center_of_gravity: (0.0, 0.0, -0.05),
                inertia: Diagonal((2.0, 2.0, 2.0)),
                added_mass: Diagonal((25.0, 25.0, 25.0, 1.0, 1.0, 1.0)),
                linear_damping: Diagonal((20.0, 20.0, 20.0, 5.0, 5.0, 5.0)),
                quadratic_damping: Diagonal((60.0, 60.0, 60.0, 5.0, 5.0, 5.0)),
                restoring: Submerged(volume: 0.051269, center_of_buoyancy: (0.0, 0.0, 0.05)),
                thrusters: [],
            )),
            pose: (position: (0.0, 0.0, {z:.6}), orientation: (0.0, 0.0, 0.0)),
        ),
"#
        ));
        let from = if i == 0 {
            "Mount(at: \"anchor\")".to_string()
        } else {
            format!(
                "Mount(at: \"buoy{}\", offset: Some((0.0, 0.0, 0.3)))",
                i - 1
            )
        };
        tethers.push_str(&format!(
            r#"Tether(
            name: "link{i}",
            from: {from},
            to: Mount(at: "buoy{i}", offset: Some((0.0, 0.0, -0.3))),
            length: {:.6},
            elements: 4,
            diameter: 0.01,
            linear_density: 0.0805,
            drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 100000.0)),
            initial_shape: Straight,
            winch: None,
        ),
"#,
            if i == 0 { 2.7 } else { 2.4 }
        ));
    }
    format!(
        r#"Scene(
    name: "buoy-chain-{k}",
    duration: 1.0,
    gravity: 9.81,
    water: Some(Water(density: 1025.0, current: Uniform((0.2, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-4, atol: 1e-6),
    output: Output(dt: 0.1, nodes: false, figures: None),
    points: [Point(name: "anchor", motion: Fixed((0.0, 0.0, -100.0)))],
    bodies: [
{bodies}    ],
    tethers: [
{tethers}    ],
)
"#
    )
}

/// How the implicit scheme's Newton matrix is made.
#[derive(Clone, Copy, Debug)]
enum Mode {
    /// The block Jacobian, bodies colored or one state at a time, its Schur solve.
    Block(bool, SchurSolve),
    /// The dense difference Jacobian of the whole state (the fallback).
    Dense,
}

/// The scene of `k` ROVs, loaded, in `mode`.
fn load(k: usize, mode: Mode) -> (Graph, undertow_ode::Span) {
    load_text(&scene(k), mode)
}

/// A scene's text, loaded, in `mode`.
fn load_text(text: &str, mode: Mode) -> (Graph, undertow_ode::Span) {
    let len = text.len();
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let path = std::env::temp_dir().join(format!(
        "many_bodies_{len}_{}_{}.ron",
        std::process::id(),
        CALLS.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::write(&path, text).unwrap();
    let sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("scene");
    std::fs::remove_file(&path).ok();
    let mut g = sim.graph;
    match mode {
        Mode::Block(colored, schur) => {
            g.set_body_coloring(colored);
            g.set_schur_solve(schur);
        }
        Mode::Dense => g.set_block_jacobian(false),
    }
    (g, sim.span)
}

/// A run of `k` ROVs over `t_end` by `method` in `mode`: the graph, the stats, the state.
fn run(
    k: usize,
    t_end: f64,
    method: &Method,
    mode: Mode,
) -> (Graph, undertow_ode::Stats, Vec<f64>) {
    run_ends(k, t_end, method, mode, true)
}

/// [`run`] with the end entries in closed form (`closed`) or by differences.
fn run_ends(
    k: usize,
    t_end: f64,
    method: &Method,
    mode: Mode,
    closed: bool,
) -> (Graph, undertow_ode::Stats, Vec<f64>) {
    let (mut g, mut span) = load(k, mode);
    g.set_closed_end_entries(closed);
    let mut y = g.initial_state();
    span.t_end = t_end;
    span.outputs.retain(|&t| t <= t_end);
    let stats = undertow_graph::run(&mut g, method, &span, &mut y, &mut Nothing).expect("run");
    (g, stats, y)
}

/// The block Jacobian at (t, y) and the evaluations it took.
fn block_jacobian(g: &mut Graph, t: f64, y: &[f64]) -> (BlockJacobian, u64) {
    let layout = g.block_jacobian_layout().expect("a block layout");
    let mask = g.kinematic_mask().map(<[bool]>::to_vec);
    let mut jac = BlockJacobian::for_layout(g.dim(), layout, mask.as_deref()).unwrap();
    let mut f0 = vec![0.0; g.dim()];
    g.rhs(t, y, &mut f0).unwrap();
    let evals = g
        .block_jacobian(t, y, &f0, &mut jac)
        .unwrap()
        .expect("written");
    jac.update();
    (jac, evals)
}

/// A state 0.2 s into the run (the tethers moving, off the start's symmetry) of `k` ROVs.
fn moving_state(k: usize) -> Vec<f64> {
    let dopri = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-8));
    run(k, 0.2, &dopri, Mode::Block(true, SchurSolve::Auto)).2
}

/// The largest difference, relative to max(1, |x|), between the two factorized Jacobians'
/// solves `(I − sJ)⁻¹ b` over every unit vector b and a mixed one.
fn solve_difference(a: &mut BlockJacobian, b: &mut BlockJacobian, n: usize) -> f64 {
    let mut worst = 0.0f64;
    let mut tests: Vec<Vec<f64>> = (0..n)
        .map(|k| (0..n).map(|i| f64::from(u8::from(i == k))).collect())
        .collect();
    tests.push((0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) / 5.0).collect());
    for v in tests {
        let (mut x1, mut x2) = (v.clone(), v);
        a.solve(&mut x1);
        b.solve(&mut x2);
        for (p, q) in x1.iter().zip(&x2) {
            worst = worst.max((p - q).abs() / q.abs().max(1.0));
        }
    }
    worst
}

#[test]
fn colored_body_columns_are_the_uncolored_ones_at_two_colors_of_evaluations() {
    let k = 12;
    let y = moving_state(k);
    let (mut plain, _) = load(k, Mode::Block(false, SchurSolve::Dense));
    let (mut colored, _) = load(k, Mode::Block(true, SchurSolve::Dense));
    // the end entries by differences here (colored against one at a time; in closed form
    // they take no evaluation: `end_entries_in_closed_form_take_no_evaluation`)
    plain.set_closed_end_entries(false);
    colored.set_closed_end_entries(false);
    // the first Jacobians check the tethers' port entries (one evaluation per tether) and
    // the colors (every body state alone); the second ones use them
    let _ = block_jacobian(&mut plain, 0.2, &y);
    let (mut j1, e1) = block_jacobian(&mut plain, 0.2, &y);
    let (_, e_check) = block_jacobian(&mut colored, 0.2, &y);
    let (mut j2, e2) = block_jacobian(&mut colored, 0.2, &y);
    assert_eq!(colored.body_colors(), Some(vec![1, k]));
    // per Jacobian: one per tether's band (closed-form A and C); 13 cage states and 21 per
    // ROV (13 + 8 thrusters); 6 end entries per spring end at a body (the lift's at the
    // cage, two per ROV tether). Uncolored 13 + 21 k + 6 (2 k + 1); colored: the body
    // columns in two colors (the cage, then every ROV: 13 + 21), the end entries in one
    // color per entry at the cage (6 (k + 1)), the ROVs' ends joining those colors
    eprintln!(
        "{k} ROVs: {e1} evaluations per Jacobian uncolored ({e_check} the check), {e2} colored"
    );
    let k1 = k as u64 + 1;
    assert_eq!(e1, k1 + 13 + 21 * (k1 - 1) + 6 * (2 * k1 - 1));
    assert_eq!(e2, k1 + 13 + 21 + 6 * k1);
    let (n, s) = (plain.dim(), 0.01);
    j1.factor(s).unwrap();
    j2.factor(s).unwrap();
    let d = solve_difference(&mut j1, &mut j2, n);
    eprintln!("  colored against uncolored: largest solve difference {d:.2e}");
    // the same differences of the same evaluations: the entries are the same numbers
    assert!(d <= 1e-14, "{d:e}");
}

#[test]
fn a_chain_of_buoys_takes_two_body_colors_and_a_block_tridiagonal_schur_complement() {
    let k = 12;
    let text = chain(k);
    let dopri = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-8));
    let y = {
        let (mut g, mut span) = load_text(&text, Mode::Block(true, SchurSolve::Auto));
        let mut y = g.initial_state();
        span.t_end = 0.2;
        span.outputs.retain(|&t| t <= 0.2);
        undertow_graph::run(&mut g, &dopri, &span, &mut y, &mut Nothing).expect("run");
        y
    };
    let (mut plain, _) = load_text(&text, Mode::Block(false, SchurSolve::Dense));
    let (mut colored, _) = load_text(&text, Mode::Block(true, SchurSolve::Sparse));
    let _ = block_jacobian(&mut plain, 0.2, &y);
    let (mut j1, e1) = block_jacobian(&mut plain, 0.2, &y);
    let _ = block_jacobian(&mut colored, 0.2, &y);
    let (mut j2, e2) = block_jacobian(&mut colored, 0.2, &y);
    // the buoys alternate (a buoy's column moves its two links' rows); the end entries (each
    // buoy's rows see the ends of its two links, 12 entries: 12 colors of differences
    // whatever k) are in closed form, no evaluation: k bands + 2 x 13 colored, k + 13 k
    // uncolored
    eprintln!("chain of {k} buoys: {e1} evaluations per Jacobian uncolored, {e2} colored");
    assert_eq!(colored.body_colors(), Some(vec![k / 2, k / 2]));
    assert_eq!(colored.closed_end_entries(), Some(true));
    let k = k as u64;
    assert_eq!(e1, k + 13 * k);
    assert_eq!(e2, k + 26);
    // block tridiagonal: the k - 1 neighbours' blocks, nothing filled
    assert_eq!(j2.sparse_schur(), Some(k as usize - 1));
    for s in [1e-3, 0.05] {
        j1.factor(s).unwrap();
        j2.factor(s).unwrap();
        let d = solve_difference(&mut j1, &mut j2, plain.dim());
        eprintln!("  s = {s}: colored and sparse against uncolored and dense {d:.2e}");
        assert!(d < 1e-10, "s = {s}: {d:e}");
    }
}

#[test]
fn sparse_schur_solve_is_the_dense_one() {
    let k = 12;
    let y = moving_state(k);
    let (mut dense, _) = load(k, Mode::Block(true, SchurSolve::Dense));
    let (mut sparse, _) = load(k, Mode::Block(true, SchurSolve::Sparse));
    let (mut j1, _) = block_jacobian(&mut dense, 0.2, &y);
    let (mut j2, _) = block_jacobian(&mut sparse, 0.2, &y);
    // the arrow: the cage linked with each ROV, nothing filled
    assert_eq!(j1.sparse_schur(), None);
    assert_eq!(j2.sparse_schur(), Some(k));
    for s in [1e-3, 0.05, 1.0] {
        j1.factor(s).unwrap();
        j2.factor(s).unwrap();
        let d = solve_difference(&mut j1, &mut j2, dense.dim());
        eprintln!("{k} ROVs, s = {s}: sparse against dense Schur solve {d:.2e}");
        assert!(d < 1e-10, "s = {s}: {d:e}");
    }
}

#[test]
fn implicit_run_of_many_rovs_agrees_with_dopri5_and_the_dense_fallback() {
    // 4 ROVs over 5 s: a few Jacobians, the later ones colored (the dense fallback's LU of
    // the whole state is the cost of a larger k)
    let (k, t_end) = (4, 5.0);
    let reference = Method::Dopri5(Dopri5Settings::new(1e-8, 1e-10));
    let implicit = Method::Implicit(ImplicitSettings::new(1e-4, 1e-6));
    let (g, _, y_ref) = run(k, t_end, &reference, Mode::Block(true, SchurSolve::Auto));
    let modes = [
        (
            "block, colored, sparse Schur",
            Mode::Block(true, SchurSolve::Sparse),
        ),
        (
            "block, uncolored, dense Schur",
            Mode::Block(false, SchurSolve::Dense),
        ),
        ("dense differences", Mode::Dense),
    ];
    // every body's position against the reference
    let bodies: Vec<usize> = {
        let mut at = 0;
        let mut v = Vec::new();
        for c in g.components() {
            if c.name() == "cage" || c.name().starts_with("rov") {
                v.push(at);
            }
            at += c.state_len();
        }
        v
    };
    let err = |y: &[f64]| {
        bodies
            .iter()
            .flat_map(|&a| (0..3).map(move |i| a + i))
            .map(|i| (y[i] - y_ref[i]).abs())
            .fold(0.0f64, f64::max)
    };
    let mut stats = Vec::new();
    for (name, mode) in modes {
        let (_, s, y) = run(k, t_end, &implicit, mode);
        eprintln!(
            "{k} ROVs (state {}), {name}: {:.2e} m; {} steps ({} rejected), {} Jacobians, {} factorizations, {} RHS",
            g.dim(),
            err(&y),
            s.accepted,
            s.rejected,
            s.jacobian_evals,
            s.factorizations,
            s.rhs_evals
        );
        assert!(err(&y) < 1e-3, "{name}: {:e}", err(&y));
        stats.push(s);
    }
    let dopri = Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6));
    let (_, s5, y5) = run(k, t_end, &dopri, Mode::Block(true, SchurSolve::Auto));
    eprintln!(
        "  DOPRI5 rtol 1e-4: {:.2e} m; {} steps, {} RHS",
        err(&y5),
        s5.accepted,
        s5.rhs_evals
    );
    // the colored sparse block Jacobian: fewer evaluations than either, the fallback's steps
    // within 10 %
    assert!(stats[0].jacobian_evals >= 2);
    assert!(stats[0].rhs_evals < stats[1].rhs_evals);
    assert!(stats[1].rhs_evals < stats[2].rhs_evals);
    assert!(stats[0].accepted.abs_diff(stats[2].accepted) * 10 <= stats[2].accepted);
}

/// Turns the body states `q` (w, x, y, z) by `angle` \[rad\] about `axis` (world frame).
fn turn(q: &mut [f64], angle: f64, axis: [f64; 3]) {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let (s, c) = (0.5 * angle).sin_cos();
    let r = [c, s * axis[0] / n, s * axis[1] / n, s * axis[2] / n];
    let p = [q[0], q[1], q[2], q[3]];
    q[0] = r[0] * p[0] - r[1] * p[1] - r[2] * p[2] - r[3] * p[3];
    q[1] = r[0] * p[1] + r[1] * p[0] + r[2] * p[3] - r[3] * p[2];
    q[2] = r[0] * p[2] - r[1] * p[3] + r[2] * p[0] + r[3] * p[1];
    q[3] = r[0] * p[3] + r[1] * p[2] - r[2] * p[1] + r[3] * p[0];
}

/// The bodies' rows of the tethers' spring-end entries in closed form (each end spring's
/// force derivative times its body's response to that force, no evaluation) are central
/// differences of the whole right-hand side, on a cage turned off its axes (mounts 0.5 m off
/// its origin) and ROVs turned each its own way with their mounts off their origins; every
/// other entry of the tethers in the bodies' rows is zero. The tolerance is the differences'
/// own error, estimated from differences at h and h / 2.
#[test]
fn closed_form_end_entries_are_central_differences_on_a_turned_hub_with_offset_mounts() {
    let k = 6;
    let text = scene_with(k, [0.15, -0.1, 0.2]);
    let dopri = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-8));
    let (mut g, mut span) = load_text(&text, Mode::Block(true, SchurSolve::Auto));
    let mut y = g.initial_state();
    span.t_end = 0.2;
    span.outputs.retain(|&t| t <= 0.2);
    undertow_graph::run(&mut g, &dopri, &span, &mut y, &mut Nothing).expect("run");
    let mut at = 0;
    let mut turned = 0;
    for (i, c) in g.components().iter().enumerate() {
        if c.name() == "cage" {
            turn(&mut y[at + 3..at + 7], 0.4, [1.0, 2.0, 3.0]);
            turned += 1;
        } else if c.name().starts_with("rov") {
            turn(&mut y[at + 3..at + 7], 0.1 * i as f64, [3.0, -1.0, 2.0]);
            turned += 1;
        }
        at += c.state_len();
    }
    assert_eq!(turned, k + 1);
    let (mut g, _) = load_text(&text, Mode::Block(true, SchurSolve::Auto));
    let _ = block_jacobian(&mut g, 0.2, &y);
    let (jac, evals) = block_jacobian(&mut g, 0.2, &y);
    assert_eq!(g.closed_end_entries(), Some(true));
    // the tethers' bands and the bodies in two colors, nothing for the end entries
    assert_eq!(evals, (k as u64 + 1) + 13 + 21);
    let layout = g.block_jacobian_layout().expect("a block layout");
    let (n, nd) = (g.dim(), layout.dense.len());
    let (mut yp, mut fp, mut fm) = (y.clone(), vec![0.0; n], vec![0.0; n]);
    // ∂f_dense/∂y_s by central differences at step h
    let mut central = |s: usize, h: f64| -> Vec<f64> {
        yp[s] = y[s] + h;
        g.rhs(0.2, &yp, &mut fp).unwrap();
        yp[s] = y[s] - h;
        g.rhs(0.2, &yp, &mut fm).unwrap();
        yp[s] = y[s];
        let inv = 1.0 / (2.0 * h);
        layout
            .dense
            .iter()
            .map(|&r| (fp[r] - fm[r]) * inv)
            .collect()
    };
    let (mut worst, mut noise_worst, mut columns) = (0.0f64, 0.0f64, 0);
    for (b, band) in layout.bands.iter().enumerate() {
        let m = band.layout.states.len();
        let mut mine = vec![vec![0.0; nd]; m];
        for &(d, j, v) in jac.coupling_entries(b) {
            mine[j][d] += v;
        }
        for (j, col) in mine.iter().enumerate() {
            let s = band.start + j;
            let h = 6e-6 * y[s].abs().max(1.0);
            let (c1, c2) = (central(s, h), central(s, 0.5 * h));
            let scale = c2.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let noise = c1
                .iter()
                .zip(&c2)
                .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
            let err = col
                .iter()
                .zip(&c2)
                .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
            if scale == 0.0 {
                assert!(col.iter().all(|&v| v == 0.0), "band {b}, state {j}");
                continue;
            }
            columns += 1;
            assert!(
                err <= 4.0 * noise + 1e-9 * scale,
                "band {b}, state {j}: {err:e} off, differences' error {noise:e}, entries {scale:e}"
            );
            worst = worst.max(err / scale);
            noise_worst = noise_worst.max(noise / scale);
        }
    }
    eprintln!(
        "{columns} end-entry columns: closed form within {worst:.1e} of central differences (relative to the column's largest entry; the differences' own error up to {noise_worst:.1e})"
    );
    // the end elements' positions: the lift's at the cage, each ROV tether's two ends
    assert_eq!(columns, 3 + 6 * k);
}

/// The end entries in closed form take no evaluation: a Jacobian of the cage and k ROVs
/// costs the k + 1 tethers' bands and the bodies' two colors (k + 35 evaluations, linear in
/// k), where the differenced end entries took 6 (k + 1) more (one color per entry at the
/// cage: each an evaluation of the whole scene, O(k^2) work per Jacobian).
#[test]
fn end_entries_in_closed_form_take_no_evaluation() {
    for k in [15usize, 30, 60] {
        let mut counts = [0u64; 2];
        for (c, closed) in [true, false].into_iter().enumerate() {
            let (mut g, _) = load(k, Mode::Block(true, SchurSolve::Auto));
            g.set_closed_end_entries(closed);
            let y = g.initial_state();
            let _ = block_jacobian(&mut g, 0.0, &y);
            counts[c] = block_jacobian(&mut g, 0.0, &y).1;
            assert_eq!(g.closed_end_entries(), Some(closed));
        }
        eprintln!(
            "{k} ROVs: {} evaluations per Jacobian in closed form, {} differenced",
            counts[0], counts[1]
        );
        let k1 = k as u64 + 1;
        assert_eq!(counts[0], k1 + 13 + 21);
        assert_eq!(counts[1], k1 + 13 + 21 + 6 * k1);
    }
}

/// The thread's CPU time \[s\] so far (`/proc/thread-self/schedstat`).
fn thread_cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    s.split_whitespace()
        .next()
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

/// For docs/performance.md ("Many bodies"): one run of `MANY_K` ROVs over `MANY_T` s in
/// `MANY_MODE` (`colored` = colored, sparse Schur; `plain` = uncolored, dense Schur, the block
/// Jacobian before; `dense` = the dense fallback; `dopri5`), rtol 1e-4, atol 1e-6: the counts,
/// the evaluations of a Jacobian at t = 0 (the second: colored where the mode colors) and the
/// time of one factorization there (in-process, `Instant`, the fastest of 5 batches of 20);
/// the process's CPU measured outside. `MANY_ENDS=diff`: the end entries by differences
/// (colored) instead of in closed form; the thread CPU of one Jacobian at t = 0 (the
/// right-hand side there and the block Jacobian into kept storage, the fastest of 3 batches
/// of at least 0.25 s each, after the first two) is printed too. `MANY_NEWTON=refreshed`:
/// `newton: Refreshed` (a Jacobian at a stage's first iterate when it needs a second).
#[test]
#[ignore = "a measurement: see docs/performance.md"]
fn cost_of_many_bodies() {
    let k: usize = std::env::var("MANY_K").map_or(10, |v| v.parse().unwrap());
    let t_end: f64 = std::env::var("MANY_T").map_or(1.0, |v| v.parse().unwrap());
    let name = std::env::var("MANY_MODE").unwrap_or_else(|_| "colored".into());
    let mode = match name.as_str() {
        "plain" => Mode::Block(false, SchurSolve::Dense),
        "dense" => Mode::Dense,
        _ => Mode::Block(true, SchurSolve::Sparse),
    };
    let closed = std::env::var("MANY_ENDS").map_or(true, |v| v != "diff");
    if let Mode::Block(..) = mode {
        let (mut g, _) = load(k, mode);
        g.set_closed_end_entries(closed);
        let y = g.initial_state();
        let _ = block_jacobian(&mut g, 0.0, &y);
        let (mut jac, evals) = block_jacobian(&mut g, 0.0, &y);
        // the fastest of 5 batches of 20 (the machine is shared: the least disturbed batch)
        let per = (0..5)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..20 {
                    jac.factor(0.01).unwrap();
                }
                start.elapsed().as_secs_f64() / 20.0
            })
            .fold(f64::INFINITY, f64::min);
        // as the implicit scheme takes one: the right-hand side at (t, y), then the Jacobian
        // into the storage it keeps (after the factorizations: its entries' lists
        // grow here without the scheme's clear, a few pushes)
        let mut f0 = vec![0.0; g.dim()];
        let per_jac = (0..3)
            .map(|_| {
                let (start, mut count) = (thread_cpu(), 0);
                while thread_cpu() - start < 0.25 {
                    g.rhs(0.0, &y, &mut f0).unwrap();
                    g.block_jacobian(0.0, &y, &f0, &mut jac)
                        .unwrap()
                        .expect("written");
                    count += 1;
                }
                (thread_cpu() - start) / f64::from(count)
            })
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{k} ROVs (state {}) {name}, ends closed {closed}: {evals} evaluations per Jacobian, {:.2} ms CPU per Jacobian, colors {:?}, {:.3} ms per factorization",
            g.dim(),
            per_jac * 1e3,
            g.body_colors(),
            per * 1e3
        );
    }
    let method = match name.as_str() {
        "dopri5" => Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6)),
        _ => {
            let mut settings = ImplicitSettings::new(1e-4, 1e-6);
            if std::env::var("MANY_NEWTON").is_ok_and(|v| v == "refreshed") {
                settings.newton = NewtonIteration::Refreshed;
            }
            Method::Implicit(settings)
        }
    };
    let (start, cpu) = (Instant::now(), thread_cpu());
    let (g, s, _) = run_ends(k, t_end, &method, mode, closed);
    eprintln!(
        "{k} ROVs (state {}) {name} over {t_end} s: {} steps ({} rejected, {} Newton), {} Jacobians, {} factorizations, {} RHS ({} in Jacobians), {:.2} s CPU, {:.2} s wall",
        g.dim(),
        s.accepted,
        s.rejected,
        s.newton_failures,
        s.jacobian_evals,
        s.factorizations,
        s.rhs_evals,
        s.jacobian_rhs_evals,
        thread_cpu() - cpu,
        start.elapsed().as_secs_f64()
    );
}
