//! A chain of N equal point masses on N equal massless links of length l, hanging in vacuum from
//! a fixed point, swings with small-oscillation frequencies omega^2 l / g = the roots of the
//! Laguerre polynomial L_N (Bernoulli 1733; e.g. Routh, "Advanced Rigid Dynamics", art. 100).
//! The simulator's chain is started in the first mode shape with ~1e-3 rad amplitude and its
//! period, measured from the zero crossings of the lowest element, is compared with theory.

mod common;

use common::*;
use nalgebra::Vector3;
use undertow_ode::Method;
use undertow_tether::{Ends, Regulator};

const G: f64 = 9.81;
const LENGTH: f64 = 10.0;

/// L_N(x) and L_N'(x) by the three-term recurrence
/// (k + 1) L_{k+1} = (2k + 1 - x) L_k - k L_{k-1}, differentiated term by term.
fn laguerre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, 1.0 - x);
    let (mut d0, mut d1) = (0.0, -1.0);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0 - x) * p1 - kf * p0) / (kf + 1.0);
        let d2 = ((2.0 * kf + 1.0 - x) * d1 - p1 - kf * d0) / (kf + 1.0);
        (p0, p1, d0, d1) = (p1, p2, d1, d2);
    }
    (p1, d1)
}

/// The smallest root of L_N: Newton from x = 0, left of every (real, positive) root, where the
/// iteration rises monotonically to the first one.
fn smallest_laguerre_root(n: usize) -> f64 {
    let mut x = 0.0;
    for _ in 0..100 {
        let (p, d) = laguerre(n, x);
        let dx = p / d;
        x -= dx;
        if dx.abs() < 1e-15 {
            break;
        }
    }
    x
}

/// The linearised chain: x'' = -(g / l) A x for the horizontal displacements x_1..x_N (top
/// down), with link k above mass k carrying (N - k + 1) m g. Returns A's smallest eigenvalue and
/// its eigenvector (normalised to a bottom displacement of 1), by inverse iteration with the
/// Thomas algorithm (A is tridiagonal and weakly diagonally dominant).
fn first_mode(n: usize) -> (f64, Vec<f64>) {
    let nf = n as f64;
    let diag: Vec<f64> = (1..=n).map(|k| 2.0 * (nf - k as f64) + 1.0).collect();
    let sub: Vec<f64> = (1..=n).map(|k| -(nf - k as f64 + 1.0)).collect();
    let sup: Vec<f64> = (1..=n).map(|k| -(nf - k as f64)).collect();
    let mut x = vec![1.0; n];
    let mut lambda = 0.0;
    for _ in 0..500 {
        // solve A z = x
        let mut c = vec![0.0; n];
        let mut z = vec![0.0; n];
        let mut piv = diag[0];
        c[0] = sup[0] / piv;
        z[0] = x[0] / piv;
        for k in 1..n {
            piv = diag[k] - sub[k] * c[k - 1];
            c[k] = sup[k] / piv;
            z[k] = (x[k] - sub[k] * z[k - 1]) / piv;
        }
        for k in (0..n - 1).rev() {
            z[k] -= c[k] * z[k + 1];
        }
        let new_lambda = x[n - 1] / z[n - 1];
        let scale = z[n - 1];
        x = z.iter().map(|v| v / scale).collect();
        if (new_lambda - lambda).abs() < 1e-15 * new_lambda.abs() {
            lambda = new_lambda;
            break;
        }
        lambda = new_lambda;
    }
    (lambda, x)
}

/// Element positions of the chain displaced as `mode` (bottom displacement 1) scaled so that the
/// largest link angle is `angle` [rad]; every link has exactly length `l`. `drop` [m] lowers the
/// whole chain (to pre-stretch a root spring).
fn displaced_chain(mode: &[f64], l: f64, angle: f64, drop: f64) -> Vec<Vector3<f64>> {
    let mut prev = 0.0;
    let mut slopes = Vec::new();
    for &m in mode {
        slopes.push((m - prev) / l);
        prev = m;
    }
    let max_slope = slopes.iter().fold(0.0f64, |a, s| a.max(s.abs()));
    let mut p = Vector3::new(0.0, 0.0, -drop);
    slopes
        .iter()
        .map(|s| {
            let th = (s / max_slope * angle).asin();
            p += Vector3::new(l * th.sin(), 0.0, -l * th.cos());
            p
        })
        .collect()
}

/// Period [s] from the zero crossings of `x(t)`, linearly interpolated between rows: twice the
/// mean spacing of consecutive crossings.
fn period_from_crossings(t: &[f64], x: &[f64]) -> (f64, usize) {
    let mut crossings = Vec::new();
    for k in 1..t.len() {
        if x[k - 1] == 0.0 || x[k - 1].signum() != x[k].signum() {
            let s = x[k - 1] / (x[k - 1] - x[k]);
            crossings.push(t[k - 1] + s * (t[k] - t[k - 1]));
        }
    }
    let n = crossings.len();
    assert!(n >= 4, "only {n} zero crossings");
    (2.0 * (crossings[n - 1] - crossings[0]) / (n - 1) as f64, n)
}

#[test]
fn laguerre_roots_and_the_chain_eigenproblem_agree() {
    // Abramowitz & Stegun table 25.9: smallest zeros of L_5 and L_10.
    assert!((smallest_laguerre_root(5) - 0.263_560_319_718).abs() < 1e-10);
    assert!((smallest_laguerre_root(10) - 0.137_793_470_540).abs() < 1e-10);
    for n in [1usize, 2, 5, 10, 20] {
        let root = smallest_laguerre_root(n);
        let (lambda, _) = first_mode(n);
        eprintln!("N = {n}: smallest Laguerre root {root:.12}, chain eigenvalue {lambda:.12}");
        assert!((root - lambda).abs() < 1e-10 * root.max(1.0));
    }
}

/// Simulated period / theoretical period for a chain of `n` elements held by `model`; `k_root`
/// is the root spring's gain if the model has one (the chain is then pre-stretched).
fn measured_over_theory(n: usize, regulator: Regulator, ends: Ends, method: &Method) -> f64 {
    let l = LENGTH / n as f64;
    let lambda = smallest_laguerre_root(n);
    let omega = (lambda * G / l).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    let (_, mode) = first_mode(n);
    let linear_density = 1.0;
    let drop = match ends {
        // the root link is a spring: hang the chain at its static stretch T l / k
        Ends::Spring { k } => linear_density * LENGTH * G * l / k,
        Ends::Constraint => 0.0,
    };
    let mut g = scene(
        vacuum(G),
        Vector3::zeros(),
        None,
        TetherSpec {
            length: LENGTH,
            elements: n,
            diameter: 0.01,
            linear_density,
            drag: NO_DRAG,
            added_mass: 1.0,
            model: aceam(regulator, ends),
            initial_positions: displaced_chain(&mode, l, 1e-3, drop),
            initial_velocities: Vec::new(),
            winch: None,
        },
    );
    assert_eq!(undertow_ode::OdeSystem::dim(&g), 6 * n);
    let sp = span(&g, 4.6 * period, 0.005);
    let mut rows = Rows::keeping_states();
    let stats = run(&mut g, method, &sp, &mut rows);
    let t = rows.t();
    let x: Vec<f64> = rows.states.iter().map(|y| element(y, n).x).collect();
    let (measured, crossings) = period_from_crossings(&t, &x);
    let max_err = rows
        .col("umbilical.max_link_error")
        .iter()
        .fold(0.0f64, |a, v| a.max(*v));
    let ratio = measured / period;
    eprintln!(
        "{regulator:?} {ends:?} N = {n}: period {measured:.6} s vs theory {period:.6} s \
         (error {:+.4} %, {crossings} crossings, {} steps, max link error {max_err:.2e})",
        (ratio - 1.0) * 100.0,
        stats.accepted
    );
    ratio
}

#[test]
fn hanging_chain_period_matches_laguerre_theory() {
    for n in [5usize, 10] {
        let r = measured_over_theory(n, Regulator::Exact, Ends::Constraint, &dopri5(1e-9, 1e-12));
        assert!(
            (r - 1.0).abs() < 0.005,
            "Exact/Constraint N = {n}: ratio {r}"
        );
        // The axial regulator needs spring end links; a stiff k = 1e7 N root spring (stretch
        // ~1e-5 of a link under the chain's weight) makes the root link practically rigid.
        let r = measured_over_theory(
            n,
            Regulator::Axial,
            Ends::Spring { k: 1e7 },
            &dopri5(1e-9, 1e-12),
        );
        assert!(
            (r - 1.0).abs() < 0.005,
            "Axial/Spring(1e7) N = {n}: ratio {r}"
        );
    }
}

#[test]
fn hanging_chain_period_matches_laguerre_theory_with_the_implicit_scheme() {
    // the exact regulator's augmented Jacobian (tensions as unknowns) in the ESDIRK 3(2)
    let implicit = Method::Implicit(undertow_ode::ImplicitSettings::new(1e-7, 1e-10));
    for n in [5usize, 10] {
        for ends in [Ends::Constraint, Ends::Spring { k: 1e7 }] {
            let r = measured_over_theory(n, Regulator::Exact, ends, &implicit);
            assert!(
                (r - 1.0).abs() < 0.005,
                "Exact/{ends:?} N = {n}, implicit: ratio {r}"
            );
        }
    }
}
