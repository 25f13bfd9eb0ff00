//! The block-structured Newton matrix of a scene of bodies and tethers (issue 15: one state,
//! one integrator, bodies and several tethers in the same implicit solve): each tether's
//! augmented band, the bodies' states dense, the tether ends' springs coupling them; solved by
//! block elimination. It is the scene's whole Jacobian: `(I − sJ)` solved by blocks, applied
//! back, equals a dense central-difference Jacobian of the whole right-hand side; an implicit
//! run with it agrees with DOPRI5; and a Jacobian costs as many evaluations whatever the
//! tether's element count.

mod common;
use std::sync::atomic::{AtomicUsize, Ordering};

use undertow_graph::{Graph, Recorder};
use undertow_ode::{BlockJacobian, Dopri5Settings, Flow, ImplicitSettings, Method, OdeSystem};

struct Nothing;
impl Recorder for Nothing {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], _row: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// A shipped scene with `edits` applied (text replacements), run for `t_end` by `method`:
/// the graph, the stats and the state.
fn run(
    scene: &str,
    edits: &[(&str, &str)],
    t_end: f64,
    method: Option<Method>,
    blocks: bool,
) -> (Graph, undertow_ode::Stats, Vec<f64>) {
    // the files a scene names (cage_landing's bathymetry) are beside it
    let text = common::shipped_scene(scene, edits).replace(
        "file: \"",
        concat!(
            "file: \"",
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/scenes/"
        ),
    );
    // one file per call: the tests run in parallel threads of one process, and two of them
    // may write the same scene text (one removing it while the other still reads it)
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let path = std::env::temp_dir().join(format!(
        "block_jacobian_{scene}_{}_{}.ron",
        std::process::id(),
        CALLS.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::write(&path, text).unwrap();
    let mut sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("scene");
    std::fs::remove_file(&path).ok();
    sim.graph.set_block_jacobian(blocks);
    let mut y = sim.graph.initial_state();
    let mut span = sim.span.clone();
    span.t_end = t_end;
    span.outputs.retain(|&t| t <= t_end);
    let method = method.unwrap_or(Method::Dopri5(Dopri5Settings::new(1e-8, 1e-10)));
    let stats =
        undertow_graph::run(&mut sim.graph, &method, &span, &mut y, &mut Nothing).expect("run");
    (sim.graph, stats, y)
}

/// The block Jacobian at (t, y), with the evaluations it took.
fn block_jacobian(graph: &mut Graph, t: f64, y: &[f64]) -> (BlockJacobian, u64) {
    let layout = graph.block_jacobian_layout().expect("a block layout");
    let mask = graph.kinematic_mask().map(<[bool]>::to_vec);
    let mut jac = BlockJacobian::for_layout(graph.dim(), layout, mask.as_deref()).unwrap();
    let mut f0 = vec![0.0; graph.dim()];
    graph.rhs(t, y, &mut f0).unwrap();
    let evals = graph
        .block_jacobian(t, y, &f0, &mut jac)
        .unwrap()
        .expect("written");
    jac.update();
    (jac, evals)
}

/// The largest relative mismatch, over test vectors b, between the Jacobian the block solve
/// applies, J x = (x − b) / s for x = (I − sJ)⁻¹ b, and the difference of the whole
/// right-hand side along x (step 1e-7 / max |x|; `central`: central, else forward as the
/// Jacobian's own columns): every unit vector, and a mixed one with `mixed`. Relative to the
/// largest |difference| along that vector, at least 1 (a column of a quaternion's kinematics
/// has entries of 1e-7 s^-1 whose differences' rounding is of their size).
fn mismatch(graph: &mut Graph, t: f64, y: &[f64], s: f64, central: bool, mixed: bool) -> f64 {
    let n = graph.dim();
    let (mut jac, _) = block_jacobian(graph, t, y);
    jac.factor(s).unwrap();
    let (solves, combined) = jac.z_counts();
    eprintln!("  Z: {solves} band solves, {combined} columns combined");
    let mut worst = 0.0f64;
    let mut tests: Vec<Vec<f64>> = (0..n)
        .map(|k| (0..n).map(|i| f64::from(u8::from(i == k))).collect())
        .collect();
    if mixed {
        tests.push((0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) / 5.0).collect());
    }
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for (k, b) in tests.iter().enumerate() {
        let mut x = b.clone();
        jac.solve(&mut x);
        let jx: Vec<f64> = x.iter().zip(b).map(|(x, b)| (x - b) / s).collect();
        let xn = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let eps = 1e-7 / xn;
        let yp: Vec<f64> = y.iter().zip(&x).map(|(y, x)| y + eps * x).collect();
        graph.rhs(t, &yp, &mut fp).unwrap();
        let ym: Vec<f64> = if central {
            y.iter().zip(&x).map(|(y, x)| y - eps * x).collect()
        } else {
            y.to_vec()
        };
        graph.rhs(t, &ym, &mut fm).unwrap();
        let h = if central { 2.0 * eps } else { eps };
        let fd: Vec<f64> = fp.iter().zip(&fm).map(|(p, m)| (p - m) / h).collect();
        let scale = fd.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let (mut d, mut at) = (0.0f64, 0);
        for (i, (j, f)) in jx.iter().zip(&fd).enumerate() {
            if (j - f).abs() / scale > d {
                (d, at) = ((j - f).abs() / scale, i);
            }
        }
        report_worst(graph, (d, worst), (at, k, n), (jx[at], fd[at]));
        worst = worst.max(d);
    }
    worst
}

/// Prints a mismatch `d` above the worst so far (and above 1e-4): its row, the direction `k`
/// (a state of the `n`, or a mixed vector), J x against the reference there.
fn report_worst(
    graph: &Graph,
    (d, worst): (f64, f64),
    (at, k, n): (usize, usize, usize),
    (jx, reference): (f64, f64),
) {
    if d > worst && d > 1e-4 {
        let vector = if k < n {
            graph.describe(k)
        } else {
            "mixed".into()
        };
        eprintln!(
            "  worst so far {d:.2e}: row {at} ({}), vector {k} ({vector}), J x {jx} vs {reference}",
            graph.describe(at),
        );
    }
}

/// The whole right-hand side's forward-difference Jacobian at (t, y), dense, column-major,
/// each column at the perturbation the block Jacobian takes it at: the bodies' states (the
/// layout's dense ones) at sqrt(uround) max(1, |y_j|), the tethers' at the integrator's
/// sqrt(uround max(1e-5, |y_j|)) (the dense fallback's matrix, but for the bodies' step).
fn dense_jacobian(graph: &mut Graph, t: f64, y: &[f64]) -> Vec<f64> {
    let n = graph.dim();
    let body = graph.block_jacobian_layout().expect("a block layout").dense;
    let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
    graph.rhs(t, y, &mut f0).unwrap();
    let mut jac = vec![0.0; n * n];
    let mut yp = y.to_vec();
    for j in 0..n {
        let d = if body.contains(&j) {
            f64::EPSILON.sqrt() * y[j].abs().max(1.0)
        } else {
            (f64::EPSILON * y[j].abs().max(1e-5)).sqrt()
        };
        yp[j] = y[j] + d;
        let d = yp[j] - y[j];
        graph.rhs(t, &yp, &mut f1).unwrap();
        for i in 0..n {
            jac[j * n + i] = (f1[i] - f0[i]) / d;
        }
        yp[j] = y[j];
    }
    jac
}

/// The largest relative mismatch, over every unit vector b and a mixed one, between the
/// Jacobian the block solve applies, J x = (x − b) / s for x = (I − sJ)⁻¹ b, and the dense
/// forward-difference Jacobian of the whole right-hand side times x ([`dense_jacobian`]: the
/// matrix the block Jacobian stands for), each component's rows relative to their largest
/// |J_dense x|, at least 1.
/// Unlike [`mismatch`] it compares the same one-sided differences at the same steps: where
/// the right-hand side is not smooth at the scale of the steps (a stiff line's curvature,
/// a link that cannot push at zero strain, a plane of symmetry) both see the same.
fn mismatch_to_dense(graph: &mut Graph, t: f64, y: &[f64], s: f64) -> f64 {
    let n = graph.dim();
    let dense = dense_jacobian(graph, t, y);
    let mut blocks = Vec::new();
    let mut at = 0;
    for c in graph.components() {
        blocks.push(at..at + c.state_len());
        at += c.state_len();
    }
    let (mut jac, _) = block_jacobian(graph, t, y);
    jac.factor(s).unwrap();
    let mut tests: Vec<Vec<f64>> = (0..n)
        .map(|k| (0..n).map(|i| f64::from(u8::from(i == k))).collect())
        .collect();
    tests.push((0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) / 5.0).collect());
    let mut worst = 0.0f64;
    for (k, b) in tests.iter().enumerate() {
        let mut x = b.clone();
        jac.solve(&mut x);
        let jx: Vec<f64> = x.iter().zip(b).map(|(x, b)| (x - b) / s).collect();
        let jd: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| dense[j * n + i] * x[j]).sum())
            .collect();
        // each component's rows against their largest |J_dense x| (at least 1): a tether's
        // rows sum kN tensions per kg, a body's a few of them
        let (mut d, mut at) = (0.0f64, 0);
        for r in &blocks {
            let scale = jd[r.clone()].iter().fold(1.0f64, |a, v| a.max(v.abs()));
            for i in r.clone() {
                let e = (jx[i] - jd[i]).abs() / scale;
                if e > d {
                    (d, at) = (e, i);
                }
            }
        }
        report_worst(graph, (d, worst), (at, k, n), (jx[at], jd[at]));
        worst = worst.max(d);
    }
    worst
}

/// The first state of component `name` in the scene's state vector.
fn state_of(graph: &Graph, name: &str) -> usize {
    graph
        .components()
        .iter()
        .take_while(|c| c.name() != name)
        .map(|c| c.state_len())
        .sum()
}

/// Turns body `body`'s attitude (quaternion [w, x, y, z] at its states 3..7) by `angle` \[rad\]
/// about the world z axis.
fn yaw_body(graph: &Graph, y: &mut [f64], body: &str, angle: f64) {
    let at = state_of(graph, body);
    let (sn, c) = (0.5 * angle).sin_cos();
    let [w, x, yq, z] = [y[at + 3], y[at + 4], y[at + 5], y[at + 6]];
    y[at + 3] = c * w - sn * z;
    y[at + 4] = c * x - sn * yq;
    y[at + 5] = c * yq + sn * x;
    y[at + 6] = c * z + sn * w;
}

#[test]
fn block_newton_matrix_is_the_whole_scenes_difference_jacobian() {
    // measured (central differences, every unit vector and a mixed one): tethered_rov
    // 4.7e-5 (linear in the graph's difference step from 1.5e-8 up: 3.0e-4 at 1e-7, the
    // forward differences' truncation); vessel_cage_rov, its vessel turned 1e-3 rad off the
    // head sea (the kink, next test), 4.0e-4 whatever the graph's step (3e-9 to 1e-7): the
    // scene is symmetric about the plane y = 0, where its vertical rows are even in the
    // out-of-plane positions, so their derivative is 0 while one-sided differences give
    // h f''/2 (1.0e-4 per unit of the cage's y at the excursion tether's first element, the
    // tether's own band differences among them)
    for (scene, yaw, bound) in [("tethered_rov", 0.0, 1e-4), ("vessel_cage_rov", 1e-3, 1e-3)] {
        let (mut g, _, mut y) = run(scene, &[], 0.5, None, true);
        if yaw != 0.0 {
            yaw_body(&g, &mut y, "vessel", yaw);
        }
        for s in [1e-5, 1e-3, 1e-2] {
            let d = mismatch(&mut g, 0.5, &y, s, true, true);
            eprintln!("{scene}: s = {s}: relative mismatch of J x {d:.2e}");
            assert!(d < bound, "{scene}, s = {s}: {d:e}");
        }
    }
}

#[test]
fn block_newton_matrix_with_a_regulated_end_at_a_body_is_the_difference_jacobian() {
    // tethered_rov_constraint: the umbilical's end link at the ROV regulated with the whole
    // tether (ends: Constraint), so the ROV's rows see every element through the end link's
    // tension, the tether's augmented unknown T_c: J x from the block solve against central
    // differences of the whole right-hand side, every unit vector and a mixed one
    let (mut g, _, y) = run("tethered_rov_constraint", &[], 0.5, None, true);
    let layout = g.block_jacobian_layout().expect("a block layout");
    assert_eq!((layout.bands.len(), layout.algebraic), (1, 0));
    for s in [1e-5, 1e-3, 1e-2] {
        let d = mismatch(&mut g, 0.5, &y, s, true, true);
        eprintln!("tethered_rov_constraint: s = {s}: relative mismatch of J x {d:.2e}");
        assert!(d < 1e-4, "s = {s}: {d:e}");
    }
}

#[test]
fn block_newton_matrix_with_two_regulated_ends_at_one_body_is_the_difference_jacobian() {
    // vessel_cage_rov_constraint: both tethers' end links regulated, the two at the cage
    // solved together through its mass (the graph's coupling solve), so each tether's rows
    // reach the other's states; the da published at the two cage ports are the block
    // Jacobian's algebraic unknowns (6). In the head sea (the vessel's heading on its RAO
    // table's kink, so forward differences as the Jacobian's own, every unit vector):
    // measured 3.9e-5. With the lift hung from a fixed point instead of the vessel (no kink;
    // central differences, every unit vector and a mixed one): 8.4e-5
    let (mut g, _, y) = run("vessel_cage_rov_constraint", &[], 0.5, None, true);
    assert!(g.has_body_coupling());
    let layout = g.block_jacobian_layout().expect("a block layout");
    assert_eq!((layout.bands.len(), layout.algebraic), (2, 6));
    for s in [1e-5, 1e-3, 1e-2] {
        let d = mismatch(&mut g, 0.5, &y, s, false, false);
        eprintln!("vessel_cage_rov_constraint: s = {s}: relative mismatch of J x {d:.2e}");
        assert!(d < 2e-4, "s = {s}: {d:e}");
    }
    let deck = [
        (
            "points: [],",
            "points: [Point(name: \"deck\", motion: Fixed((0.0, 0.0, 0.0)))],",
        ),
        ("from: Mount(at: \"vessel\"),", "from: Mount(at: \"deck\"),"),
    ];
    let (mut g, _, y) = run("vessel_cage_rov_constraint", &deck, 0.5, None, true);
    for s in [1e-5, 1e-2] {
        let d = mismatch(&mut g, 0.5, &y, s, true, true);
        eprintln!("the lift from a fixed point: s = {s}: relative mismatch of J x {d:.2e}");
        assert!(d < 2e-4, "s = {s}: {d:e}");
    }
}

/// tethered_rov's umbilical as a lumped-mass tether (`LumpedMass`, EA 2e5 N, axial
/// damping `damping` N s): no augmented unknowns, a plain band.
fn lms_umbilical(damping: &str) -> [(&'static str, String); 1] {
    [(
        "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),",
        format!("model: LumpedMass(stiffness: 2.0e5, damping: {damping}),"),
    )]
}

/// `edits` as the `&str` pairs [`run`] takes.
fn as_edits<'a>(e: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
    e.iter().map(|(a, b)| (*a, b.as_str())).collect()
}

#[test]
fn block_newton_matrix_with_an_lms_tether_at_a_body_is_the_difference_jacobian() {
    // vessel_cage_rov_constraint with its lift a lumped-mass tether (EA 1e7 N, axial damping
    // `damping` N s) hung from a fixed point 0.05 m aside (off the scene's plane of symmetry,
    // where one-sided differences of the out-of-plane entries give h f''/2 for a derivative
    // of 0): its block is its plain band (undamped 11 + 5, damped 11 + 8: its own
    // differences, the ports held), the cage's rows see its end element through the end
    // link's spring law, and at the cage that LMS end and the excursion's regulated end link
    // are coupled (the excursion end's da the 3 algebraic unknowns). Taut: the cage's wet
    // weight, 3.8 kN, on the lift, at 0.45 s near its largest stretch after the start at zero
    // strain (a link that cannot push has a kink at zero strain, where one-sided and central
    // differences differ). J x from the block solve against the dense forward-difference
    // Jacobian at the same steps, every unit vector and a mixed one. The LMS end's force
    // (its 5e6 N/m end link) reaches the excursion's rows through the coupling (the da of
    // the excursion's end, W f of the LMS end's force): in excursion element 1's vz row
    // -464 per m of the LMS end element's z, +410 per m of the cage's z, which the stiff
    // link moves nearly together in x = (I - sJ)^-1 b at s = 1e-2, leaving 6.68 of their
    // +-400. There the dense reference (those two columns at 1.5e-7 and 1.5e-6 m) is 1.6e-2
    // off the right-hand side's derivative along x (6.6835, steps 1e-3 to 1e-5 of x: smooth
    // in that row), the block's 2.7e-3 (measured): 1.4e-3 / 1.0e-3 of the rows' scale
    // (damping 0 / 5000) against the dense one at s = 1e-2, up to 2.2e-5 / 9.0e-5 at 1e-5 /
    // 1e-3; and that row checked against the derivative along x
    for damping in ["0.0", "5000.0"] {
        let model = format!("model: LumpedMass(stiffness: 1.0e7, damping: {damping}),\n            initial_shape: Straight");
        let edits = [
            (
                "points: [],",
                "points: [Point(name: \"deck\", motion: Fixed((0.05, 0.0, 0.0)))],",
            ),
            ("from: Mount(at: \"vessel\"),", "from: Mount(at: \"deck\"),"),
            (
                "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),\n            initial_shape: Straight",
                model.as_str(),
            ),
        ];
        let t = 0.45;
        let (mut g, _, y) = run("vessel_cage_rov_constraint", &edits, t, None, true);
        assert!(g.has_body_coupling());
        let layout = g.block_jacobian_layout().expect("a block layout");
        assert_eq!((layout.bands.len(), layout.algebraic), (2, 3));
        let band = layout.bands[0].layout.band;
        assert_eq!(band, if damping == "0.0" { (11, 5) } else { (11, 8) });
        for (s, bound) in [(1e-5, 2e-4), (1e-3, 2e-4), (1e-2, 3e-3)] {
            let d = mismatch_to_dense(&mut g, t, &y, s);
            eprintln!("LMS lift (damping {damping}): s = {s}: relative mismatch of J x to the dense Jacobian's {d:.2e}");
            assert!(d < bound, "damping {damping}, s = {s}: {d:e}");
        }
        let (row, col) = (state_of(&g, "excursion") + 5, state_of(&g, "cage") + 2);
        let (block, along) = row_along_solve(&mut g, t, &y, 1e-2, col, row);
        eprintln!(
            "LMS lift (damping {damping}): {} row of J x, x = (I - sJ)^-1 e({}), s = 1e-2: \
             block {block:.6} against the derivative along x {along:.6}",
            g.describe(row),
            g.describe(col)
        );
        assert!(
            (block - along).abs() < 1e-3 * along.abs(),
            "{block} {along}"
        );
    }
}

/// Row `row` of J x for x = (I - sJ)^-1 e_col from the block solve, and the derivative of
/// the whole right-hand side's row along x (central differences at 1e-4 of x's largest
/// entry, where the row is smooth).
fn row_along_solve(
    graph: &mut Graph,
    t: f64,
    y: &[f64],
    s: f64,
    col: usize,
    row: usize,
) -> (f64, f64) {
    let n = graph.dim();
    let (mut jac, _) = block_jacobian(graph, t, y);
    jac.factor(s).unwrap();
    let mut x = vec![0.0; n];
    x[col] = 1.0;
    jac.solve(&mut x);
    let block = (x[row] - f64::from(u8::from(row == col))) / s;
    let eps = 1e-4 / x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let yp: Vec<f64> = y.iter().zip(&x).map(|(y, x)| y + eps * x).collect();
    let ym: Vec<f64> = y.iter().zip(&x).map(|(y, x)| y - eps * x).collect();
    graph.rhs(t, &yp, &mut fp).unwrap();
    graph.rhs(t, &ym, &mut fm).unwrap();
    (block, (fp[row] - fm[row]) / (2.0 * eps))
}

/// vessel_cage_rov_constraint's excursion tether with spring ends again: at the cage its
/// spring end and the lift's regulated end link, coupled through the cage.
const EXCURSION_SPRING: (&str, &str) = (
    "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),\n            initial_shape: Polyline",
    "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),\n            initial_shape: Polyline",
);

#[test]
fn block_newton_matrix_with_a_spring_and_a_regulated_end_at_one_body_is_the_difference_jacobian() {
    // vessel_cage_rov_constraint with the excursion's ends springs (cage_landing's ends
    // without its winch and seabed): the lift's end link at the cage regulated, the
    // excursion's end there a spring, so the graph's coupling solve holds the cage's two
    // ends together; the lift end's da is the block Jacobian's algebraic unknown (3), the
    // spring end enters the cage's rows as any spring end. In the head sea (the kink:
    // forward differences as the Jacobian's own, every unit vector), then with the lift hung
    // from a fixed point (central differences, every unit vector and a mixed one)
    let deck = [
        (
            "points: [],",
            "points: [Point(name: \"deck\", motion: Fixed((0.0, 0.0, 0.0)))],",
        ),
        ("from: Mount(at: \"vessel\"),", "from: Mount(at: \"deck\"),"),
        EXCURSION_SPRING,
    ];
    for (edits, central, bound) in [(&deck[2..], false, 1e-3), (&deck[..], true, 1e-3)] {
        let (mut g, _, y) = run("vessel_cage_rov_constraint", edits, 0.5, None, true);
        assert!(g.has_body_coupling());
        let layout = g.block_jacobian_layout().expect("a block layout");
        assert_eq!((layout.bands.len(), layout.algebraic), (2, 3));
        for s in [1e-5, 1e-3, 1e-2] {
            let d = mismatch(&mut g, 0.5, &y, s, central, central);
            eprintln!("spring and regulated end at the cage (central: {central}): s = {s}: relative mismatch of J x {d:.2e}");
            assert!(d < bound, "central {central}, s = {s}: {d:e}");
        }
    }
}

#[test]
fn block_newton_matrix_with_coiled_elements_is_the_difference_jacobian() {
    // cage_landing itself with a lift of 201 elements (0.52 m links): 7 of them coiled on the
    // vessel's drum, following the drum link's direction (set by the first released element,
    // beyond the band for all but the last coiled ones). In the head sea (the kink: forward
    // differences as the Jacobian's own), then with the lift's drum on a fixed point and
    // spring ends (central differences and a mixed vector), every unit vector. (With
    // constraint ends the regulator holds the drum link at its given length, where the coiled
    // places' shift by its stretch, never negative, has a kink: the Jacobian takes the side
    // the state is on, central differences the mean of both.)
    let edits = [
        ("elements: 51,", "elements: 201,"),
        (
            "t1: 0.025, ends: Constraint),",
            "t1: 0.025, ends: Spring(k: 10000.0)),",
        ),
        (
            "points: [],",
            "points: [Point(name: \"deck\", motion: Fixed((0.0, 0.0, 0.0)))],",
        ),
        ("from: Mount(at: \"vessel\"),", "from: Mount(at: \"deck\"),"),
    ];
    for (edits, central, bound) in [(&edits[..1], false, 1e-3), (&edits[..], true, 1e-3)] {
        let (mut g, _, y) = run("cage_landing", edits, 0.5, None, true);
        // the coiled elements' entries beyond the band are there
        let (mut jac, _) = block_jacobian(&mut g, 0.5, &y);
        assert!(!jac.band_mut(0).outside().is_empty());
        for s in [1e-5, 1e-3, 1e-2] {
            let d = mismatch(&mut g, 0.5, &y, s, central, central);
            eprintln!(
                "coiled lift (central: {central}): s = {s}: relative mismatch of J x {d:.2e}"
            );
            assert!(d < bound, "central {central}, s = {s}: {d:e}");
        }
    }
    // and the lift an LMS tether (its plain band, differenced by the graph), in the head sea:
    // against the dense forward differences at the block Jacobian's perturbations (the
    // scene's plane of symmetry: one-sided differences of its out-of-plane entries give
    // h f''/2 for a derivative of 0, the LMS test above)
    // (101 elements, 1.03 m links: 3 coiled, beyond the plain band (11, 5) from the second
    // last coiled one)
    let lms = [
        ("elements: 51,", "elements: 101,"),
        (
            "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),",
            "model: LumpedMass(stiffness: 2.0e5, damping: 500.0),",
        ),
    ];
    let (mut g, _, y) = run("cage_landing", &lms, 0.5, None, true);
    let (mut jac, _) = block_jacobian(&mut g, 0.5, &y);
    assert!(!jac.band_mut(0).outside().is_empty());
    for s in [1e-5, 1e-2] {
        let d = mismatch_to_dense(&mut g, 0.5, &y, s);
        eprintln!(
            "coiled LMS lift: s = {s}: relative mismatch of J x to the dense Jacobian's {d:.2e}"
        );
        assert!(d < 2e-4, "LMS, s = {s}: {d:e}");
    }
}

#[test]
fn at_the_head_seas_kink_the_block_jacobian_is_the_forward_difference_one() {
    // In a head sea the vessel's heading sits on a node of its RAO table's heading grid
    // (180 degrees), where the linear interpolation in heading has a kink: the lift's rows have
    // one-sided derivatives of +-78.6 per unit of the vessel's qz (element 2's vz) and a
    // central difference their mean. The block Jacobian, like the dense fallback, takes the
    // forward (+h) side, as the dense fallback does; measured 3.9e-4 against forward
    // differences along the unit vectors (the symmetry residual of the test above), 3.9e-2
    // along a direction whose qz is negative (the mixed vector: the other side)
    let (mut g, _, y) = run("vessel_cage_rov", &[], 0.5, None, true);
    for s in [1e-5, 1e-3, 1e-2] {
        let d = mismatch(&mut g, 0.5, &y, s, false, false);
        eprintln!("vessel_cage_rov at the kink: s = {s}: relative mismatch of J x {d:.2e}");
        assert!(d < 1e-3, "s = {s}: {d:e}");
    }
}

/// Evaluations per block Jacobian of `scene` with its `elements: {placeholder},` set to each
/// of `sizes`, after `edits`, at t = 0.05 s.
fn evaluations_per_jacobian(
    scene: &str,
    placeholder: usize,
    sizes: [usize; 2],
    edits: &[(&str, &str)],
) -> [u64; 2] {
    let from = format!("elements: {placeholder},");
    sizes.map(|n| {
        let e = format!("elements: {n},");
        let mut all = edits.to_vec();
        all.push((from.as_str(), e.as_str()));
        let (mut g, _, y) = run(scene, &all, 0.05, None, true);
        let (_, evals) = block_jacobian(&mut g, 0.05, &y);
        eprintln!(
            "{scene}, N = {n}: {evals} evaluations per block Jacobian (state {})",
            g.dim()
        );
        evals
    })
}

#[test]
fn block_jacobian_costs_as_many_evaluations_whatever_the_element_count() {
    let counts = evaluations_per_jacobian("tethered_rov", 29, [29, 290], &[]);
    assert_eq!(counts[0], counts[1]);
    // regulated ends, two of them coupled at the cage: 1 per tether band (its closed-form A
    // and C, `analytic.rs`; 25 by differences, 138 in all), 53 body states, 6 algebraic
    // unknowns, 24 end entries, 1 + 1 per band re-evaluated at y, and (the first Jacobian) 1
    // check per band
    let counts = evaluations_per_jacobian("vessel_cage_rov_constraint", 49, [49, 201], &[]);
    assert_eq!(counts, [90, 90]);
    // an LMS umbilical (plain band, undamped: 11 + 5 + 1 groups and its base, counted one
    // each) and a spring and a regulated end at one body (cage_landing's lift)
    let lms = lms_umbilical("0.0");
    let counts = evaluations_per_jacobian("tethered_rov", 29, [29, 290], &as_edits(&lms));
    assert_eq!(counts[0], counts[1]);
    let counts = evaluations_per_jacobian("cage_landing", 51, [51, 201], &[]);
    assert_eq!(counts[0], counts[1]);
}

/// An implicit run of `scene` over `t_end` with the block Jacobian, one with the dense
/// difference Jacobian (today's fallback) and DOPRI5 at the scene's tolerance, against DOPRI5
/// at rtol 1e-8: the largest error in the position of `body`, and the stats.
fn compare(scene: &str, body: &str, t_end: f64, bound: f64) {
    compare_edited(scene, &[], body, t_end, bound);
}

/// [`compare`] on a shipped scene with `edits` applied.
fn compare_edited(scene: &str, edits: &[(&str, &str)], body: &str, t_end: f64, bound: f64) {
    let (g, _, reference) = run(scene, edits, t_end, None, true);
    let implicit = Method::Implicit(ImplicitSettings::new(1e-4, 1e-6));
    let dopri = Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6));
    let (_, sb, yb) = run(scene, edits, t_end, Some(implicit.clone()), true);
    let (_, sd, yd) = run(scene, edits, t_end, Some(implicit), false);
    let (_, s5, y5) = run(scene, edits, t_end, Some(dopri), true);
    // the body's position: the first three entries of its block
    let at = state_of(&g, body);
    let err = |y: &[f64]| {
        (0..3)
            .map(|k| (y[at + k] - reference[at + k]).abs())
            .fold(0.0f64, f64::max)
    };
    eprintln!(
        "{scene} (state {}): {body} position error vs DOPRI5 at rtol 1e-8 after {t_end} s:",
        g.dim()
    );
    for (name, s, y) in [
        ("implicit, block Jacobian", sb, &yb),
        ("implicit, dense differences", sd, &yd),
        ("DOPRI5 rtol 1e-4", s5, &y5),
    ] {
        eprintln!(
            "  {name}: {:.2e} m; {} steps ({} rejected, {} Newton), {} Jacobians, {} factorizations, {} RHS",
            err(y),
            s.accepted,
            s.rejected,
            s.newton_failures,
            s.jacobian_evals,
            s.factorizations,
            s.rhs_evals
        );
    }
    assert!(err(&yb) < bound, "{scene}: {:e}", err(&yb));
    // the block Jacobian, not the dense one: fewer evaluations, as many steps within 10 %
    assert!(sb.jacobian_evals > 0);
    assert!(sb.rhs_evals < sd.rhs_evals);
    assert!(sb.accepted.abs_diff(sd.accepted) * 10 <= sd.accepted);
}

#[test]
fn implicit_run_with_the_block_jacobian_agrees_with_dopri5() {
    // measured: 2.99e-6 m after 5 s, the same 589 steps as the dense differences
    compare("tethered_rov", "rov", 5.0, 1e-4);
}

#[test]
fn implicit_run_with_a_regulated_end_at_a_body_agrees_with_dopri5() {
    compare("tethered_rov_constraint", "rov", 5.0, 1e-4);
}

#[test]
fn implicit_run_with_two_regulated_ends_at_one_body_agrees_with_dopri5() {
    compare("vessel_cage_rov_constraint", "rov", 2.0, 1e-3);
}

#[test]
fn implicit_run_with_an_lms_tether_at_a_body_agrees_with_dopri5() {
    compare_edited(
        "tethered_rov",
        &as_edits(&lms_umbilical("500.0")),
        "rov",
        5.0,
        1e-4,
    );
}

#[test]
fn implicit_run_with_a_spring_and_a_regulated_end_at_one_body_agrees_with_dopri5() {
    compare("cage_landing", "cage", 2.0, 1e-3);
}

#[test]
fn implicit_run_of_two_tethers_and_three_bodies_agrees_with_dopri5() {
    compare("vessel_cage_rov", "rov", 2.0, 1e-3);
}

/// For docs/performance.md ("Bodies and tethers in one implicit solve"): one run, its counts
/// printed; the process's CPU time measured outside (`/usr/bin/time`). Environment:
/// `BLOCKS_SCENE` (a shipped scene's name), `BLOCKS_EDIT` ("from=>to", optional; several
/// separated by `;`), `BLOCKS_T`
/// (the span, s), `BLOCKS_MODE` (`block`, `dense` or `dopri5`; rtol 1e-4, atol 1e-6).
#[test]
#[ignore = "a measurement: see docs/performance.md"]
fn cost_of_one_run() {
    let scene = std::env::var("BLOCKS_SCENE").unwrap_or_else(|_| "tethered_rov".into());
    let edit = std::env::var("BLOCKS_EDIT").unwrap_or_default();
    let t_end: f64 = std::env::var("BLOCKS_T").map_or(1.0, |t| t.parse().unwrap());
    let mode = std::env::var("BLOCKS_MODE").unwrap_or_else(|_| "block".into());
    let edits: Vec<(&str, &str)> = edit.split(';').filter_map(|e| e.split_once("=>")).collect();
    let method = match mode.as_str() {
        "dopri5" => Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6)),
        _ => Method::Implicit(ImplicitSettings::new(1e-4, 1e-6)),
    };
    let (g, s, _) = run(&scene, &edits, t_end, Some(method), mode != "dense");
    eprintln!(
        "{scene} [{edit}] {mode} over {t_end} s (state {}): {} steps ({} rejected, {} Newton), {} Jacobians, {} factorizations, {} RHS",
        g.dim(),
        s.accepted,
        s.rejected,
        s.newton_failures,
        s.jacobian_evals,
        s.factorizations,
        s.rhs_evals
    );
}
