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
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    let text = std::fs::read_to_string(&src)
        .unwrap()
        .replace("elements: 101,", &format!("elements: {elements},"))
        // the paper's scene is wholly submerged; this test wants the surface at the root
        .replace("free_surface: false,", "free_surface: true,")
        .replace("duration: 70.0,", &format!("duration: {t_end},"))
        .replace(
            "dt: 0.1, nodes: true",
            &format!("dt: {t_end}, nodes: false"),
        )
        .replace(
            "figures: Paper(figure: 5, bound: Some(0.0003))",
            "figures: None",
        );
    let path = std::env::temp_dir().join(format!(
        "augmented_jacobian_{elements}_{}.ron",
        std::process::id()
    ));
    std::fs::write(&path, text).unwrap();
    let mut sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("scene");
    std::fs::remove_file(&path).ok();
    let mut y = sim.graph.initial_state();
    let method = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-9));
    undertow_graph::run(&mut sim.graph, &method, &sim.span, &mut y, &mut Nothing).expect("run");
    (sim.graph, t_end, y)
}

/// max over the rows of |J u − (f(y + εu) − f(y − εu)) / 2ε| relative to max |J u|, with J u
/// from the augmented Jacobian, for u the unit direction of state `j`.
fn mismatch(graph: &mut Graph, t: f64, y: &[f64], j: usize) -> (f64, usize) {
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
    let col = layout.states[j];
    // [A u; C u] = column `col` of K
    let ku = |i: usize| {
        let (r0, r1) = k.rows(col);
        if i >= r0 && i <= r1 {
            k.get(i, col)
        } else {
            0.0
        }
    };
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
    // J u = A u − B z, A's entries outside the band (a winch's coiled elements) included
    let mut ju = vec![0.0; n];
    for (s, &row) in layout.states.iter().enumerate() {
        let mut v = ku(row);
        for (r, &c) in aux.iter().enumerate() {
            v -= entry(row, c) * z[r];
        }
        ju[s] = v;
    }
    for &(r, c, v) in k.outside() {
        if c == col {
            let s = layout
                .states
                .iter()
                .position(|&s| s == r)
                .expect("a state row");
            ju[s] += v;
        }
    }
    let eps = 1e-7 * y[j].abs().max(1.0);
    let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
    yp[j] += eps;
    ym[j] -= eps;
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    graph.rhs(t, &yp, &mut fp).unwrap();
    graph.rhs(t, &ym, &mut fm).unwrap();
    let scale = ju.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let (mut worst, mut at) = (0.0f64, 0);
    for i in 0..n {
        let d = (ju[i] - (fp[i] - fm[i]) / (2.0 * (yp[j] - y[j]))).abs() / scale;
        if d > worst {
            worst = d;
            at = i;
        }
    }
    (worst, at)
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
    let path = std::env::temp_dir().join(format!(
        "augmented_jacobian_coiled_{}.ron",
        std::process::id()
    ));
    std::fs::write(&path, text).unwrap();
    let mut sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("scene");
    std::fs::remove_file(&path).ok();
    let mut y = sim.graph.initial_state();
    let method = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-9));
    undertow_graph::run(&mut sim.graph, &method, &sim.span, &mut y, &mut Nothing).expect("run");
    (sim.graph, t_end, y)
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
