//! The exact regulator's augmented Jacobian (issue 15) is the tether's true Jacobian: eliminated
//! (df/dy = A − B D⁻¹ C), its product with a direction equals the central difference of the
//! whole right-hand side along it, at the ends (the end springs) and in the middle, on a moving
//! state of paper scene 5.1, for short and long tethers. At N = 10 001 the first element lies
//! within half a diameter of the free surface (the root is at z = 0): partly wet, it carries
//! its own, smaller added mass, which the Jacobian must use (it once used the submerged one:
//! a 61 % error in the first element's stiffness, and Newton iterations that alternated and
//! failed at steps of 1e-4 s).

use std::path::Path;

use undertow_core::BandMatrix;
use undertow_graph::{Graph, Recorder};
use undertow_ode::{Dopri5Settings, Flow, Method, OdeSystem};

struct Nothing;
impl Recorder for Nothing {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], _row: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// Paper scene 5.1 with `elements`, run to `t_end` by DOPRI5: the graph, the time and state.
fn moving_state(elements: usize, t_end: f64) -> (Graph, f64, Vec<f64>) {
    // the paper's scene is wholly submerged; this test wants the surface at the root
    moving_state_with(
        elements,
        t_end,
        &[("free_surface: false,", "free_surface: true,")],
    )
}

/// [`moving_state`] of paper scene 5.1 with the text replacements `edits` made first.
fn moving_state_with(
    elements: usize,
    t_end: f64,
    edits: &[(&str, &str)],
) -> (Graph, f64, Vec<f64>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    let mut text = std::fs::read_to_string(&src).unwrap();
    for (a, b) in edits {
        assert!(text.contains(a), "{a}");
        text = text.replace(a, b);
    }
    let text = text
        .replace("elements: 101,", &format!("elements: {elements},"))
        .replace("duration: 70.0,", &format!("duration: {t_end},"))
        .replace(
            "dt: 0.1, nodes: true",
            &format!("dt: {t_end}, nodes: false"),
        )
        .replace(
            "figures: Paper(figure: 5, bound: Some(0.0003))",
            "figures: None",
        );
    let (graph, y) = settled(&text, &format!("{elements}"));
    (graph, t_end, y)
}

/// The scene `text` loaded and run to its end by DOPRI5 at tight tolerances: its graph and
/// final state.
fn settled(text: &str, tag: &str) -> (Graph, Vec<f64>) {
    // one file per call (the tests run in parallel)
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!(
        "augmented_jacobian_{tag}_{}_{call}.ron",
        std::process::id()
    ));
    std::fs::write(&path, text).unwrap();
    let mut sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("scene");
    std::fs::remove_file(&path).ok();
    let mut y = sim.graph.initial_state();
    let method = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-9));
    undertow_graph::run(&mut sim.graph, &method, &sim.span, &mut y, &mut Nothing).expect("run");
    (sim.graph, y)
}

/// max over the rows of |J u − (f(y + εu) − f(y − εu)) / 2ε| relative to max |J u|, with J u
/// from the augmented Jacobian, for u the unit direction of state `j`.
fn mismatch(graph: &mut Graph, t: f64, y: &[f64], j: usize) -> (f64, usize) {
    let mut u = vec![0.0; y.len()];
    u[j] = 1.0;
    let eps = 1e-7 * y[j].abs().max(1.0);
    let ju = product(graph, t, y, &u);
    let cd = central(graph, t, y, &u, eps);
    worst(&ju, &cd)
}

/// max_i |a_i − b_i| / max |b|, and the row.
fn worst(a: &[f64], b: &[f64]) -> (f64, usize) {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut worst, mut at) = (0.0f64, 0);
    for i in 0..a.len() {
        let d = (a[i] - b[i]).abs() / scale;
        if d > worst {
            worst = d;
            at = i;
        }
    }
    (worst, at)
}

/// (f(y + εu) − f(y − εu)) / 2ε of the whole right-hand side (every tension solved again).
fn central(graph: &mut Graph, t: f64, y: &[f64], u: &[f64], eps: f64) -> Vec<f64> {
    let n = y.len();
    let yp: Vec<f64> = y.iter().zip(u).map(|(a, b)| a + eps * b).collect();
    let ym: Vec<f64> = y.iter().zip(u).map(|(a, b)| a - eps * b).collect();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    graph.rhs(t, &yp, &mut fp).unwrap();
    graph.rhs(t, &ym, &mut fm).unwrap();
    // the central difference's step as the states hold it
    (0..n).map(|i| (fp[i] - fm[i]) / (2.0 * eps)).collect()
}

/// J u, J = A − B D⁻¹ C from the augmented Jacobian written after an evaluation at (t, y).
fn product(graph: &mut Graph, t: f64, y: &[f64], u: &[f64]) -> Vec<f64> {
    let n = graph.dim();
    let layout = graph.augmented_jacobian_layout().expect("augmented");
    let size = layout.size;
    let mut f = vec![0.0; n];
    graph.rhs(t, y, &mut f).unwrap();
    let mut k = BandMatrix::zeros(size, layout.band.0, layout.band.1);
    graph
        .augmented_jacobian(t, y, &mut k)
        .unwrap()
        .expect("written");
    let mut is_state = vec![false; size];
    for &s in &layout.states {
        is_state[s] = true;
    }
    // [A u; C u] = K's state columns times u
    let mut kuv = vec![0.0; size];
    for (j, &col) in layout.states.iter().enumerate() {
        if u[j] != 0.0 {
            let (r0, r1) = k.rows(col);
            for (i, v) in kuv.iter_mut().enumerate().take(r1 + 1).skip(r0) {
                *v += k.get(i, col) * u[j];
            }
        }
    }
    // A's entries outside the band (a winch's coiled elements)
    for &(r, c, v) in k.outside() {
        if let Some(j) = layout.states.iter().position(|&s| s == c) {
            kuv[r] += v * u[j];
        }
    }
    let ku = |i: usize| kuv[i];
    // D z = C u: D is K's tridiagonal block on the auxiliary unknowns (Thomas algorithm).
    let aux: Vec<usize> = (0..size).filter(|&i| !is_state[i]).collect();
    let m = aux.len();
    let entry = |i: usize, c: usize| {
        let (r0, r1) = k.rows(c);
        if i >= r0 && i <= r1 {
            k.get(i, c)
        } else {
            0.0
        }
    };
    let (mut cp, mut dp) = (vec![0.0; m], vec![0.0; m]);
    for r in 0..m {
        let a = if r > 0 {
            entry(aux[r], aux[r - 1])
        } else {
            0.0
        };
        let b = entry(aux[r], aux[r]);
        let c = if r + 1 < m {
            entry(aux[r], aux[r + 1])
        } else {
            0.0
        };
        let den = b - a * if r > 0 { cp[r - 1] } else { 0.0 };
        cp[r] = c / den;
        dp[r] = (ku(aux[r]) - a * if r > 0 { dp[r - 1] } else { 0.0 }) / den;
    }
    let mut z = vec![0.0; m];
    for r in (0..m).rev() {
        z[r] = dp[r] - if r + 1 < m { cp[r] * z[r + 1] } else { 0.0 };
    }
    // J u = A u − B z
    let mut ju = vec![0.0; n];
    for (s, &row) in layout.states.iter().enumerate() {
        let mut v = ku(row);
        for (r, &c) in aux.iter().enumerate() {
            v -= entry(row, c) * z[r];
        }
        ju[s] = v;
    }
    ju
}

/// Every checked column within `bound` (relative to the column's largest entry).
fn check(elements: usize, bound: f64) {
    let (mut graph, t, y) = moving_state(elements, 0.02);
    let last = 6 * elements;
    for j in [
        0,
        1,
        3,
        5,
        6,
        9,
        last / 2 + 2,
        last / 2 + 4,
        last - 12,
        last - 6,
        last - 4,
        last - 1,
    ] {
        let (d, at) = mismatch(&mut graph, t, &y, j);
        eprintln!("N = {elements}: column {j}: relative mismatch {d:.2e} at row {at}");
        assert!(d < bound, "N = {elements}, column {j}: {d:e} at row {at}");
    }
}

#[test]
fn augmented_jacobian_eliminates_to_the_difference_jacobian_of_the_whole_rhs() {
    // measured: 4e-6 (N = 101) and 3e-5 (N = 1001), both at the fast end's last element
    check(101, 1e-4);
    check(1001, 1e-4);
}

#[test]
#[ignore = "N = 10 001: about 35 s in the test profile; cargo test -p undertow-scene --test augmented_jacobian -- --ignored"]
fn augmented_jacobian_eliminates_to_the_difference_jacobian_at_10001_elements() {
    // measured 1.2e-3 (the last element's z column; 2e-5 elsewhere at the ends): far below
    // what the Newton iteration needs (its contraction grows with the Jacobian's error)
    check(10001, 3e-3);
}

/// The tether's summary entry `key`.
fn summary(graph: &Graph, key: &str) -> f64 {
    graph
        .summaries()
        .iter()
        .flat_map(|(_, s)| s.iter())
        .find(|(k, _)| k == key)
        .map(|&(_, v)| v)
        .unwrap_or_else(|| panic!("no summary entry {key}"))
}

/// The paper's scene 5.1 (wholly submerged, current and drag) with `edits`: every checked
/// column of the closed-form Jacobian within `bound` of central differences of the whole
/// right-hand side (relative to the column's largest entry). Returns the worst.
fn check_analytic(elements: usize, edits: &[(&str, &str)], bound: f64) -> f64 {
    let (mut graph, t, y) = moving_state_with(elements, 0.02, edits);
    assert_eq!(summary(&graph, "analytic_jacobian"), 1.0);
    let before = summary(&graph, "jacobians_analytic");
    let last = 6 * elements;
    let mut all = 0.0f64;
    for j in [
        0,
        1,
        2,
        3,
        4,
        5,
        6,
        9,
        last / 2 + 1,
        last / 2 + 2,
        last / 2 + 4,
        last - 12,
        last - 6,
        last - 5,
        last - 4,
        last - 1,
    ] {
        let (d, at) = mismatch(&mut graph, t, &y, j);
        eprintln!("N = {elements} {edits:?}: column {j}: relative mismatch {d:.2e} at row {at}");
        assert!(d < bound, "N = {elements}, column {j}: {d:e} at row {at}");
        all = all.max(d);
    }
    assert!(
        summary(&graph, "jacobians_analytic") > before,
        "closed form used"
    );
    all
}

#[test]
fn closed_form_jacobian_eliminates_to_the_central_differences_with_spring_ends() {
    check_analytic(101, &[], 1e-5);
    check_analytic(1001, &[], 1e-5);
}

#[test]
fn closed_form_jacobian_eliminates_to_the_central_differences_with_constraint_ends() {
    let ends = [("ends: Spring(k: 10000.0)", "ends: Constraint")];
    check_analytic(101, &ends, 1e-5);
    check_analytic(1001, &ends, 1e-5);
}

#[test]
fn closed_form_jacobian_with_normal_and_axial_added_mass_eliminates_to_the_central_differences() {
    // the inverse mass (I - t t^T) / mu_n + t t^T / mu_a turns with the element's tangent
    check_analytic(
        101,
        &[("added_mass: 1.0,", "added_mass: (1.0, 0.2),")],
        1e-5,
    );
}

/// |a − b|₂ / |b|₂.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n).sqrt()
}

/// J d along a near-rigid displacement of all N = `elements`, in the line's plane: every link
/// turned rigidly about y by an angle theta(s) that varies smoothly along the line (sin(pi s)
/// plus the multiples of sin(2 pi s) and sin(3 pi s) that bring the fast end back to its
/// point), each element displaced by the sum of the turns of the links before it, velocities
/// held. No link stretches to first order, so the stiff entries (T / (l mu), growing as N^2)
/// cancel and J d is a small sum of large ones. Returns (closed form, forward differences),
/// each relative to the central differences.
fn near_rigid(elements: usize) -> (f64, f64) {
    let (mut graph, t, y) = moving_state_with(elements, 0.02, &[]);
    let n = elements;
    // nodes 0 (the root, at the origin) to n + 1 (the fast point, (0, 0, -50) until 10 s)
    let node = |k: usize| match k {
        0 => [0.0, 0.0],
        k if k == n + 1 => [0.0, -50.0],
        k => [y[6 * (k - 1)], y[6 * (k - 1) + 2]],
    };
    // link k's turn (l_k y × e_k = (dz, -dx)) times the three shapes
    let shapes = |k: usize| {
        let s = (k as f64 + 0.5) / (n + 1) as f64;
        let pi = std::f64::consts::PI;
        [(pi * s).sin(), (2.0 * pi * s).sin(), (3.0 * pi * s).sin()]
    };
    let turn = |k: usize| {
        let (a, b) = (node(k), node(k + 1));
        [b[1] - a[1], -(b[0] - a[0])]
    };
    // closure: sum_k theta_k turn_k = 0 for theta = shape 0 + b shape 1 + c shape 2
    let mut m = [[0.0; 3]; 2];
    for k in 0..=n {
        let (sh, tu) = (shapes(k), turn(k));
        for r in 0..2 {
            for c in 0..3 {
                m[r][c] += sh[c] * tu[r];
            }
        }
    }
    let det = m[0][1] * m[1][2] - m[0][2] * m[1][1];
    let b = (-m[0][0] * m[1][2] + m[0][2] * m[1][0]) / det;
    let c = (-m[0][1] * m[1][0] + m[0][0] * m[1][1]) / det;
    let mut d = vec![0.0; y.len()];
    let mut at = [0.0, 0.0];
    for k in 0..n {
        let (sh, tu) = (shapes(k), turn(k));
        let theta = 0.01 * (sh[0] + b * sh[1] + c * sh[2]);
        at = [at[0] + theta * tu[0], at[1] + theta * tu[1]];
        // element k + 1
        d[6 * k] = at[0];
        d[6 * k + 2] = at[1];
    }
    let cd = central(&mut graph, t, &y, &d, 1e-5);
    let cd6 = central(&mut graph, t, &y, &d, 1e-6);
    let closed = product(&mut graph, t, &y, &d);
    graph.set_analytic_jacobian(false);
    let fd = product(&mut graph, t, &y, &d);
    assert_eq!(summary(&graph, "jacobians_differenced"), 1.0);
    let (a, f) = (relative(&closed, &cd), relative(&fd, &cd));
    eprintln!(
        "N = {elements}: near-rigid J d against central differences: closed form {a:.2e}, \
         forward differences {f:.2e} (central at 1e-5 against 1e-6: {:.2e})",
        relative(&cd6, &cd)
    );
    (a, f)
}

#[test]
fn closed_form_jacobian_is_right_along_a_near_rigid_displacement_where_differences_are_not() {
    for n in [101, 1001] {
        let (closed, differences) = near_rigid(n);
        assert!(closed < 1e-4, "N = {n}: {closed:e}");
        if n == 1001 {
            // the forward differences' truncation d / l per column adds up here
            assert!(differences > 1e-2, "N = {n}: {differences:e}");
        }
    }
}

/// Paper scene 5.2 (the winch at the root point) with 201 elements, 5 m of its 100 m coiled
/// at the start and hauling in at 0.5 m/s from t = 0, run to 0.2 s by DOPRI5.
fn coiled_state() -> (Graph, f64, Vec<f64>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_2.ron");
    let t_end = 0.2;
    let text = std::fs::read_to_string(&src)
        .unwrap()
        .replace("elements: 101,", "elements: 201,")
        .replace("at: From, ", "at: From, initial_length: Some(95.0),")
        // two straight pieces of 47.5 m from the root to the fast point
        .replace(
            "(-43.30127, 0.0, -25.0)",
            "(-40.38873605350878, 0.0, -25.0)",
        )
        .replace(
            "(from: 10.0, until: 35.0, rate: -0.5)",
            "(from: 0.0, until: 35.0, rate: -0.5)",
        )
        .replace("duration: 70.0,", &format!("duration: {t_end},"))
        .replace(
            "dt: 0.1, nodes: true",
            &format!("dt: {t_end}, nodes: false"),
        )
        .replace(
            "figures: Paper(figure: 6, bound: Some(0.0007))",
            "figures: None",
        );
    let (graph, y) = settled(&text, "coiled");
    (graph, t_end, y)
}

#[test]
fn with_coiled_elements_the_augmented_jacobian_is_the_difference_jacobian_of_the_whole_rhs() {
    // 10 elements coiled (0.5 m links): their rows follow the drum link's direction, set by
    // the first released element (11), beyond the band for all but the last coiled ones.
    // Every column of the first 15 elements (coiled, released, and their velocities)
    let (mut graph, t, y) = coiled_state();
    let layout = graph.augmented_jacobian_layout().expect("augmented");
    let mut k = BandMatrix::zeros(layout.size, layout.band.0, layout.band.1);
    let mut f = vec![0.0; graph.dim()];
    graph.rhs(t, &y, &mut f).unwrap();
    graph.augmented_jacobian(t, &y, &mut k).unwrap();
    // the first coiled elements' rows reach beyond the band (45 entries: e has no y)
    assert!(k.outside().len() > 20, "{}", k.outside().len());
    let mut worst = 0.0f64;
    for j in 0..6 * 15 {
        let (d, at) = mismatch(&mut graph, t, &y, j);
        if d > worst {
            eprintln!("coiled: column {j}: relative mismatch {d:.2e} at row {at}");
            worst = d;
        }
    }
    assert!(worst < 1e-4, "{worst:e}");
}

/// The implicit scheme does not zero K between Jacobians (`OdeSystem::augmented_jacobian`):
/// the closed form written over the last closed form (same regulated links) is bit for bit
/// the one written into zeros, and where the tether cannot rely on what the matrix holds (its
/// first call, the differences, the closed form after them) it zeroes it itself: a matrix
/// filled with ones then gives the same bits too.
#[test]
fn augmented_jacobian_written_over_the_last_one_equals_the_one_written_into_zeros() {
    let (mut graph, t, y) = moving_state_with(101, 0.02, &[]);
    let layout = graph.augmented_jacobian_layout().expect("augmented");
    let zeros = || BandMatrix::zeros(layout.size, layout.band.0, layout.band.1);
    let mut reused = zeros();
    let mut f = vec![0.0; graph.dim()];
    // states near y, each entry moved by a different small amount
    let moved = |a: f64| -> Vec<f64> {
        let m = y.iter().enumerate();
        m.map(|(i, &v)| v + a * 1e-4 * ((i % 7) as f64 - 3.0))
            .collect()
    };
    let (before_a, before_d) = (
        summary(&graph, "jacobians_analytic"),
        summary(&graph, "jacobians_differenced"),
    );
    // (closed form, ones in the matrix first)
    let calls = [
        (true, true),
        (true, false),
        (false, true),
        (true, true),
        (true, false),
    ];
    for (call, &(analytic, ones)) in calls.iter().enumerate() {
        graph.set_analytic_jacobian(analytic);
        let ys = moved(call as f64);
        if ones {
            reused.data_mut().fill(1.0);
        }
        let mut fresh = zeros();
        for k in [&mut reused, &mut fresh] {
            graph.rhs(t, &ys, &mut f).unwrap();
            k.clear_outside();
            graph
                .augmented_jacobian(t, &ys, k)
                .unwrap()
                .expect("written");
        }
        let nonzero = fresh.data().iter().filter(|v| **v != 0.0).count();
        let differ = (reused.data().iter().zip(fresh.data()))
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        eprintln!("call {call} (closed form {analytic}): {nonzero} non-zero, {differ} differ");
        assert!(nonzero > 30 * 101, "call {call}: {nonzero}");
        assert_eq!(differ, 0, "call {call} (closed form {analytic})");
    }
    assert_eq!(summary(&graph, "jacobians_analytic") - before_a, 8.0);
    assert_eq!(summary(&graph, "jacobians_differenced") - before_d, 2.0);
}
