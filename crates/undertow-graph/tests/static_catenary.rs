//! A heavy tether between two fixed mounts at the same height settles into the discrete
//! catenary: N equal point masses of net weight w on N + 1 equal rigid links of length l. The
//! horizontal tension H is the same in every link and link k (from the left mount) carries the
//! vertical force V - k w, so tan(theta_k) = (V - k w) / H with theta_k its angle below the
//! horizontal; (H, V) follow from sum l cos(theta_k) = span and sum l sin(theta_k) = drop.
//! The end tensions are sqrt(H^2 + V^2) and sqrt(H^2 + (V - N w)^2).
//!
//! The same chain started at `Equilibrium` (the static Newton solve of
//! `undertow_tether::equilibrium`) must already be that catenary at t = 0 and stay still.

mod common;

use common::*;
use nalgebra::Vector3;
use undertow_core::Current;
use undertow_core::PortId;
use undertow_graph::Motion;
use undertow_ode::Method;
use undertow_tether::{
    equilibrium, lay_along_polyline, DragCoefficients, Ends, FarEnd, InternalModel, Regulator,
};

const SPAN: f64 = 20.0;
const LENGTH: f64 = 30.0;
const N: usize = 29;
const DIAMETER: f64 = 0.01;
const LINEAR_DENSITY: f64 = 0.3; // kg/m, > the 0.0804 kg/m of displaced water: it sinks
const RHO: f64 = 1024.0;
const G: f64 = 9.81;

/// (H, V) of the discrete chain with `links` links of length `l`, net weight `w` per element,
/// mounts `span` apart horizontally with the right one `drop` lower, by Newton's method.
fn discrete_catenary(links: usize, l: f64, w: f64, span: f64, drop: f64) -> (f64, f64) {
    let n_el = (links - 1) as f64;
    let (mut h, mut v) = (n_el * w / 2.0, n_el * w / 2.0);
    for _ in 0..100 {
        let (mut fx, mut fz) = (-span, -drop);
        let (mut jxh, mut jxv, mut jzh, mut jzv) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..links {
            let u = v - k as f64 * w;
            let r = (h * h + u * u).sqrt();
            let r3 = r * r * r;
            fx += l * h / r;
            fz += l * u / r;
            jxh += l * u * u / r3;
            jxv += -l * h * u / r3;
            jzh += -l * h * u / r3;
            jzv += l * h * h / r3;
        }
        let det = jxh * jzv - jxv * jzh;
        let dh = (fx * jzv - fz * jxv) / det;
        let dv = (jxh * fz - jzh * fx) / det;
        h -= dh;
        v -= dv;
        if dh.abs() + dv.abs() < 1e-13 * (h.abs() + v.abs()) {
            break;
        }
    }
    (h, v)
}

/// A parabola between the mounts whose arc length is the tether's, as a fine polyline.
fn parabola() -> Vec<Vector3<f64>> {
    let shape = |sag: f64| -> Vec<Vector3<f64>> {
        (0..=4000)
            .map(|i| {
                let x = SPAN * i as f64 / 4000.0;
                Vector3::new(x, 0.0, -4.0 * sag * x * (SPAN - x) / (SPAN * SPAN))
            })
            .collect()
    };
    let arc = |v: &[Vector3<f64>]| -> f64 { v.windows(2).map(|w| (w[1] - w[0]).norm()).sum() };
    let (mut lo, mut hi) = (0.0, LENGTH);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if arc(&shape(mid)) < LENGTH {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    shape(hi)
}

/// The catenary test's tether with `model`, laid at `positions`.
fn chain(model: InternalModel, positions: Vec<Vector3<f64>>) -> TetherSpec {
    TetherSpec {
        length: LENGTH,
        elements: N,
        diameter: DIAMETER,
        linear_density: LINEAR_DENSITY,
        // generous drag: it only damps the approach to rest, the end state has no flow
        drag: DragCoefficients {
            normal: 5.0,
            tangential: 1.0,
        },
        added_mass: 1.0,
        model,
        initial_positions: positions,
        initial_velocities: Vec::new(),
        winch: None,
    }
}

fn settle(ends: Ends, t_end: f64, method: &Method) -> (f64, f64, f64, f64) {
    let l = LENGTH / (N + 1) as f64;
    let positions = lay_along_polyline(&parabola(), l, N).unwrap();
    let right = Motion::Fixed(Vector3::new(SPAN, 0.0, 0.0));
    let mut g = scene(
        water(RHO, Vector3::zeros()),
        Vector3::zeros(),
        Some(right),
        chain(aceam(Regulator::Exact, ends), positions),
    );
    // Rows every second, then densely over the last TAIL seconds: the paper's end springs have
    // no damping, and the quadratic drag hardly damps their tiny, fast (~5000 rad/s for
    // k = 1e7 N) axial oscillation, so the end tension is averaged over many of its periods
    // (the mean of an oscillation about an equilibrium is the equilibrium value).
    const TAIL: f64 = 0.2;
    const DT_TAIL: f64 = 2e-5;
    let mut sp = span(&g, t_end - TAIL, 1.0);
    sp.t_end = t_end;
    let m = (TAIL / DT_TAIL).round() as usize;
    sp.outputs
        .extend((1..=m).map(|k| (t_end - TAIL + k as f64 * DT_TAIL).min(t_end)));
    *sp.outputs.last_mut().unwrap() = t_end;
    let mut rows = Rows::keeping_states();
    let stats = run(&mut g, method, &sp, &mut rows);
    let y = rows.states.last().unwrap();
    let v_max = (1..=N).fold(0.0f64, |a, i| a.max(element_velocity(y, i).norm()));
    let tail = |name: &str| {
        let c = rows.col(name);
        let tail = &c[c.len() - m..];
        let mean = tail.iter().sum::<f64>() / m as f64;
        let lo = tail.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mean, lo, hi)
    };
    let (t_from, lo_f, hi_f) = tail("umbilical.tension_from");
    let (t_to, lo_t, hi_t) = tail("umbilical.tension_to");
    let err = *rows.col("umbilical.length_error").last().unwrap();
    eprintln!(
        "{ends:?}: after {t_end} s ({} steps, {} RHS evaluations): largest element speed \
         {v_max:.2e} m/s, length error {err:.2e}; over the last {TAIL} s tension_from in \
         [{lo_f:.6}, {hi_f:.6}] N, tension_to in [{lo_t:.6}, {hi_t:.6}] N",
        stats.accepted, stats.rhs_evals
    );
    (t_from, t_to, v_max, err)
}

fn theory() -> (f64, f64) {
    let l = LENGTH / (N + 1) as f64;
    let area = std::f64::consts::PI * DIAMETER * DIAMETER / 4.0;
    let w = (LINEAR_DENSITY - RHO * area) * l * G;
    let (h, v) = discrete_catenary(N + 1, l, w, SPAN, 0.0);
    let left = (h * h + v * v).sqrt();
    let u = v - N as f64 * w;
    let right = (h * h + u * u).sqrt();
    eprintln!("discrete catenary: w = {w:.6} N, H = {h:.6} N, V = {v:.6} N, end tensions {left:.6} / {right:.6} N");
    (left, right)
}

#[test]
fn discrete_catenary_solution_closes_the_span() {
    // The theory itself: the links laid at theta_k reach the right mount.
    let l = 1.0;
    let w = 2.0;
    let (h, v) = discrete_catenary(30, l, w, SPAN, 3.0);
    let (mut x, mut z) = (0.0, 0.0);
    for k in 0..30 {
        let th = ((v - k as f64 * w) / h).atan();
        x += l * th.cos();
        z -= l * th.sin();
    }
    assert!(
        (x - SPAN).abs() < 1e-10 && (z + 3.0).abs() < 1e-10,
        "{x} {z}"
    );
}

fn check(ends: Ends, method: &Method) {
    let (left, right) = theory();
    let (t_from, t_to, v_max, err) = settle(ends, 60.0, method);
    let e_from = t_from / left - 1.0;
    let e_to = t_to / right - 1.0;
    eprintln!(
        "{ends:?}: tension_from {t_from:.6} N ({:+.4} %), tension_to {t_to:.6} N ({:+.4} %)",
        e_from * 100.0,
        e_to * 100.0
    );
    assert!(v_max < 1e-3, "not at rest: {v_max} m/s");
    assert!(e_from.abs() < 0.005, "tension_from {t_from} vs {left}");
    assert!(e_to.abs() < 0.005, "tension_to {t_to} vs {right}");
    assert!(err.abs() < 1e-5, "length error {err}");
}

#[test]
fn static_catenary_end_tensions_match_discrete_chain() {
    check(Ends::Constraint, &dopri5(1e-7, 1e-9));
}

#[test]
fn static_catenary_end_tensions_match_discrete_chain_with_the_implicit_scheme() {
    // the exact regulator's augmented Jacobian in the ESDIRK 3(2)
    let implicit = Method::Implicit(undertow_ode::ImplicitSettings::new(1e-7, 1e-9));
    check(Ends::Constraint, &implicit);
}

#[test]
fn static_catenary_end_tensions_match_discrete_chain_with_stiff_end_springs() {
    check(Ends::Spring { k: 1e7 }, &dopri5(1e-7, 1e-9));
}

/// The static shape of the chain with `model` in `env`, from the root at the origin to the
/// right mount (or free), solved by `undertow_tether::equilibrium`.
fn solved(model: InternalModel, env: &undertow_core::Env, free: bool) -> Vec<Vector3<f64>> {
    let to = if free {
        FarEnd::Free
    } else {
        FarEnd::Port(PortId(1))
    };
    let params = tether_params(chain(model, Vec::new()), PortId(0), to);
    let right = (!free).then(|| Vector3::new(SPAN, 0.0, 0.0));
    equilibrium(&params, env, Vector3::zeros(), right).expect("the static solve converges")
}

/// Runs the chain from `positions` for `t_end` s with outputs every `dt`; returns the rows and
/// the largest element speed at any output.
fn still(
    model: InternalModel,
    env: undertow_core::Env,
    positions: Vec<Vector3<f64>>,
    free: bool,
    t_end: f64,
    dt: f64,
) -> (Rows, f64) {
    let right = (!free).then(|| Motion::Fixed(Vector3::new(SPAN, 0.0, 0.0)));
    let mut g = scene(env, Vector3::zeros(), right, chain(model, positions));
    let sp = span(&g, t_end, dt);
    let mut rows = Rows::keeping_states();
    run(&mut g, &dopri5(1e-8, 1e-10), &sp, &mut rows);
    let v_max = rows
        .states
        .iter()
        .flat_map(|y| (1..=N).map(|i| element_velocity(y, i).norm()))
        .fold(0.0f64, f64::max);
    (rows, v_max)
}

fn started_at_equilibrium_is_the_catenary_and_stays_still(ends: Ends) {
    let env = water(RHO, Vector3::zeros());
    let model = aceam(Regulator::Exact, ends);
    let x = solved(model, &env, false);
    // the theory's nodes: link k at angle theta_k below the horizontal
    let l = LENGTH / (N + 1) as f64;
    let area = std::f64::consts::PI * DIAMETER * DIAMETER / 4.0;
    let w = (LINEAR_DENSITY - RHO * area) * l * G;
    let (h, v) = discrete_catenary(N + 1, l, w, SPAN, 0.0);
    let mut p = Vector3::zeros();
    let mut worst: f64 = 0.0;
    for (k, xk) in x.iter().enumerate() {
        let th = ((v - k as f64 * w) / h).atan();
        p += Vector3::new(l * th.cos(), 0.0, -l * th.sin());
        worst = worst.max((xk - p).norm());
    }
    let (left, right) = theory();
    let (rows, v_max) = still(model, env, x, false, 10.0, 0.05);
    let t_from = rows.col("umbilical.tension_from");
    let t_to = rows.col("umbilical.tension_to");
    let e_from = t_from[0] / left - 1.0;
    let e_to = t_to[0] / right - 1.0;
    eprintln!(
        "{ends:?} from Equilibrium: nodes within {worst:.2e} m of the discrete catenary, \
         tensions at t = 0 {:+.2e} / {:+.2e} relative, largest element speed over 10 s \
         {v_max:.2e} m/s",
        e_from, e_to
    );
    // with end springs the end links are stretched by T / k: the nodes move by that much
    let shape_tol = match ends {
        Ends::Constraint => 1e-9,
        Ends::Spring { k } => 2.0 * left / k * l * 30.0,
    };
    assert!(worst < shape_tol, "nodes {worst} m off the catenary");
    assert!(e_from.abs() < 1e-6 && e_to.abs() < 1e-6, "{e_from} {e_to}");
    assert!(v_max < 1e-6, "not still: {v_max} m/s");
}

#[test]
fn equilibrium_start_is_the_discrete_catenary_and_stays_still() {
    started_at_equilibrium_is_the_catenary_and_stays_still(Ends::Constraint);
}

#[test]
fn equilibrium_start_with_stiff_end_springs_stays_still() {
    started_at_equilibrium_is_the_catenary_and_stays_still(Ends::Spring { k: 1e7 });
}

/// The spread max |T - T(0)| of the top tension over a run, relative to `reference` \[N\].
fn spread(rows: &Rows, reference: f64) -> f64 {
    let t = rows.col("umbilical.tension_from");
    t.iter().fold(0.0f64, |a, ti| a.max((ti - t[0]).abs())) / reference
}

#[test]
fn lms_line_started_at_equilibrium_is_prestressed_and_shows_no_drop() {
    let env = water(RHO, Vector3::zeros());
    let model = InternalModel::LumpedMass {
        stiffness: 1e4,
        damping: 0.0,
    };
    let x = solved(model, &env, false);
    let (rows, v_max) = still(model, env.clone(), x, false, 10.0, 0.01);
    let (left, _) = theory();
    let s_eq = spread(&rows, left);
    // the same line laid unstretched on the parabola drops and rings
    let l = LENGTH / (N + 1) as f64;
    let laid = lay_along_polyline(&parabola(), l, N).unwrap();
    let (rows_laid, _) = still(model, env, laid, false, 10.0, 0.01);
    let s_laid = spread(&rows_laid, left);
    let t0 = rows.col("umbilical.tension_from")[0];
    eprintln!(
        "LMS k = 1e4 N: from Equilibrium top tension {t0:.6} N (rigid chain {left:.6} N), \
         spread over 10 s {s_eq:.2e}, largest speed {v_max:.2e} m/s; laid on the parabola: \
         spread {s_laid:.2e}"
    );
    assert!(s_eq < 1e-6, "top tension moves by {s_eq} relative");
    assert!(v_max < 1e-6, "not still: {v_max} m/s");
    assert!(s_laid > 1e-2, "the unstretched start should drop: {s_laid}");
    // the springs stretch by about T / k per unit length: the tension is near the rigid chain's
    assert!((t0 / left - 1.0).abs() < 0.02, "{t0} vs {left}");
}

#[test]
fn free_line_in_a_current_started_at_equilibrium_stays_still() {
    let mut env = water(RHO, Vector3::zeros());
    let profile = vec![
        (-40.0, Vector3::new(0.2, 0.0, 0.0)),
        (0.0, Vector3::new(0.6, 0.1, 0.0)),
    ];
    env.water.as_mut().unwrap().current = Current::Profile(profile);
    for model in [
        aceam(Regulator::Exact, Ends::Constraint),
        InternalModel::LumpedMass {
            stiffness: 1e4,
            damping: 0.0,
        },
    ] {
        let x = solved(model, &env, true);
        let (_, v_max) = still(model, env.clone(), x.clone(), true, 10.0, 0.05);
        eprintln!(
            "free end in a sheared current ({model:?}): end at {:.4?}, largest speed over 10 s \
             {v_max:.2e} m/s",
            x[N - 1]
        );
        // down-current and down, and still
        assert!(x[N - 1].x > 1.0 && x[N - 1].z < -10.0, "{}", x[N - 1]);
        assert!(v_max < 1e-6, "{model:?}: not still: {v_max} m/s");
    }
}
