//! The linearization against theory: the hanging chain's natural frequencies (the roots of the
//! Laguerre polynomial, as the period test of undertow-graph), the free ROV's Fossen linear
//! part, and the tethered ROV's response to a small thrust step against the nonlinear model.

use nalgebra::{DMatrix, DVector, Matrix6};
use undertow_sim::{Linearization, Simulator};

const G: f64 = 9.81;

fn from_text(text: &str) -> Simulator {
    let file = undertow_scene::parse(text, "<test>").unwrap_or_else(|e| panic!("{e}"));
    let sim = undertow_scene::build(&file).unwrap_or_else(|e| panic!("{e}"));
    Simulator::new(sim.graph, sim.method).unwrap()
}

fn asset(name: &str) -> String {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).unwrap()
}

/// L_N(x) and L_N'(x) by the three-term recurrence.
fn laguerre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, 1.0 - x);
    let (mut d0, mut d1) = (0.0, -1.0);
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0 - x) * p1 - kf * p0) / (kf + 1.0);
        let d2 = ((2.0 * kf + 1.0 - x) * d1 - p1 - kf * d0) / (kf + 1.0);
        (p0, p1, d0, d1) = (p1, p2, d1, d2);
    }
    (p1, d1)
}

/// Every root of L_N (real, positive, simple): Newton from below each one, deflating by the
/// roots already found (Abramowitz & Stegun 22.16).
fn laguerre_roots(n: usize) -> Vec<f64> {
    let mut roots: Vec<f64> = Vec::with_capacity(n);
    for _ in 0..n {
        let mut x = roots.last().map_or(0.0, |r| r + 1e-9);
        for _ in 0..200 {
            let (p, d) = laguerre(n, x);
            let s: f64 = roots.iter().map(|r| 1.0 / (x - r)).sum();
            let dx = p / (d - p * s);
            x -= dx;
            if dx.abs() < 1e-15 * x.abs().max(1.0) {
                break;
            }
        }
        roots.push(x);
    }
    roots
}

fn chain_scene(n: usize) -> String {
    format!(
        "Scene(name: \"hanging-chain\", duration: 1.0, gravity: {G}, water: None,
          solver: Dopri5(rtol: 1e-9, atol: 1e-12), output: Output(dt: 0.1),
          points: [Point(name: \"root\", motion: Fixed((0.0, 0.0, 0.0)))], bodies: [],
          tethers: [Tether(name: \"chain\", from: Mount(at: \"root\"), to: Free, length: 10.0,
            elements: {n}, diameter: 0.01, linear_density: 1.0,
            drag: Drag(normal: 0.0, tangential: 0.0, lateral: 0.0), added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
            initial_shape: Straight, winch: None)])"
    )
}

#[test]
fn linearized_hanging_chain_has_the_laguerre_frequencies_within_1e_4() {
    for n in [5usize, 10] {
        let mut sim = from_text(&chain_scene(n));
        let lin = sim.linearize().unwrap();
        assert_eq!(lin.a.nrows(), 6 * n);
        let eig = lin.eigenvalues().unwrap();
        let l = 10.0 / n as f64;
        let mut worst = 0.0f64;
        for root in laguerre_roots(n) {
            let omega = (root * G / l).sqrt();
            // each swing mode twice (the x-z and y-z planes), as a pair ±iω
            let mut near: Vec<_> = eig
                .iter()
                .filter(|z| z.im > 0.0)
                .map(|z| (((z.im - omega) / omega).abs(), z.re))
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(rel, re) in &near[..2] {
                worst = worst.max(rel);
                assert!(rel < 1e-4, "N = {n}: omega {omega}: relative error {rel:e}");
                assert!(
                    re.abs() < 1e-4 * omega,
                    "N = {n}: undamped swing, re {re:e}"
                );
            }
        }
        eprintln!("N = {n}: worst relative frequency error {worst:.2e}");
    }
}

/// diag(1, -1, -1, 1, -1, -1): FRD <-> FLU.
fn flip() -> Matrix6<f64> {
    Matrix6::from_diagonal(&nalgebra::Vector6::new(1.0, -1.0, -1.0, 1.0, -1.0, -1.0))
}

#[test]
fn linearized_rov_alone_is_its_fossen_models_linear_part() {
    let mut sim = from_text(&asset("body_bluerov2"));
    let thrusters = sim.input("rov.thrusters").unwrap();
    sim.set_input(thrusters, &[0.0; 8]).unwrap();
    let lin = sim.linearize().unwrap();
    // position 0..3, quaternion 3..7, ν (FLU) 7..13, thruster states 13..21
    assert_eq!(lin.a.nrows(), 21);
    let params = undertow_body::presets::bluerov2_heavy();
    let m = params.m_rb + params.m_a;
    let expected = flip() * (-m.try_inverse().unwrap() * params.d_linear) * flip();
    let a_vv = lin.a.view((7, 7), (6, 6));
    let err_vv = (a_vv - expected).abs().max();
    // at ν = 0 the quadratic damping and Coriolis terms have zero slope; the central difference
    // of the |ν|ν term leaves D_q h / M (h = 6e-6) ~ 6e-5 1/s
    assert!(
        err_vv < 1e-4,
        "velocity block off by {err_vv:e}\n{a_vv}\n{expected}"
    );
    // ṗ (world) = R ν: the identity at zero attitude
    let a_pv = lin.a.view((0, 7), (3, 3));
    let err_pv = (a_pv - nalgebra::Matrix3::<f64>::identity()).abs().max();
    assert!(err_pv < 1e-9, "{a_pv}");
    // thruster lag ṅ = (u − n)/T: −1/T on the diagonal, B = 1/T
    let t_n = undertow_body::presets::T200_TIME_CONSTANT;
    let a_nn = lin.a.view((13, 13), (8, 8));
    let err_nn = (a_nn + DMatrix::<f64>::identity(8, 8) / t_n).abs().max();
    assert!(err_nn < 1e-6, "{a_nn}");
    let b_n = lin.b.view((13, 0), (8, 8));
    let err_b = (b_n - DMatrix::<f64>::identity(8, 8) / t_n).abs().max();
    assert!(err_b < 1e-6, "{b_n}");
    eprintln!(
        "velocity block {err_vv:.2e}, kinematics {err_pv:.2e}, thrusters {err_nn:.2e}, {err_b:.2e}"
    );
}

/// z_{k+1} = e^{M dt} z_k with z = (δx, 1), M = [[A, B δu], [0, 0]]: the exact response of
/// the linear model to a held δu.
fn linear_response(
    lin: &Linearization,
    du: &DVector<f64>,
    dt: f64,
    steps: usize,
) -> Vec<DVector<f64>> {
    let n = lin.a.nrows();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(&lin.a);
    m.view_mut((0, n), (n, 1)).copy_from(&(&lin.b * du));
    let e = (m * dt).exp();
    let mut z = DVector::zeros(n + 1);
    z[n] = 1.0;
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        z = &e * &z;
        out.push(z.rows(0, n).into_owned());
    }
    out
}

#[test]
fn linear_model_of_the_tethered_rov_predicts_a_small_thrust_step_within_2_percent_over_5_s() {
    let text = asset("tethered_rov").replace("rtol: 1e-4, atol: 1e-6", "rtol: 1e-8, atol: 1e-10");
    let mut sim = from_text(&text);
    let force = sim.input("rov.force").unwrap();
    let u0 = [40.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_input(force, &u0).unwrap();
    sim.advance_to(40.0).unwrap();
    let start = sim.state();
    let lin = sim.linearize().unwrap();
    let x = lin
        .states
        .iter()
        .position(|s| s == "body rov, x")
        .expect("a state `body rov, x`");
    let k_force = lin.inputs.iter().position(|s| s == "rov.force[0]").unwrap();
    let step = 1.0; // N, 2.5 % of the operating force
    let mut du = DVector::zeros(lin.inputs.len());
    du[k_force] = step;
    let (dt, steps) = (0.25, 20);
    let predicted = linear_response(&lin, &du, dt, steps);
    // the nonlinear response: the stepped run minus the nominal one, from the same snapshot
    let mut run = |f: f64| {
        sim.set_state(&start).unwrap();
        sim.set_input(force, &[f, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
        (1..=steps)
            .map(|k| {
                sim.advance_to(start.t() + k as f64 * dt).unwrap();
                sim.y()[x]
            })
            .collect::<Vec<f64>>()
    };
    let nominal = run(u0[0]);
    let stepped = run(u0[0] + step);
    let actual: Vec<f64> = stepped.iter().zip(&nominal).map(|(s, n)| s - n).collect();
    eprintln!(
        "nominal drift over 5 s: {:.3e} m",
        nominal[steps - 1] - start.y()[x]
    );
    let peak = actual.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = predicted
        .iter()
        .zip(&actual)
        .map(|(p, a)| (p[x] - a).abs())
        .fold(0.0f64, f64::max);
    eprintln!(
        "thrust step {step} N: surge response {:.4} m at 5 s (linear {:.4} m); worst error \
         {worst:.2e} m = {:.2} % of the peak",
        actual[steps - 1],
        predicted[steps - 1][x],
        100.0 * worst / peak
    );
    assert!(peak > 1e-2, "the step moves the ROV: {peak}");
    assert!(worst <= 0.02 * peak, "{worst} vs peak {peak}");
}
