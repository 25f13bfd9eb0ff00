//! Waves on the tether (docs/model.md, "Waves on the tether"): one element held still in a
//! regular wave feels Morison's load with Airy kinematics at its depth,
//! F = C_d terms on -(u_current + u_wave) + (1 + C_a,n) rho V a_n + (1 + C_a,t) rho V a_t,
//! besides its wet weight; in deep water and in finite depth, with the dispersion relation's
//! residual checked. The kinematics here are written out again from the textbook (Faltinsen
//! 1990, table 2.1) and the wavenumber found by bisection, independently of undertow-ocean.

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_ocean::waves::wavenumber;
use undertow_ocean::SeaState;
use undertow_tether::{AddedMass, DragCoefficients, FarEnd, InternalModel, Tether, TetherParams};

const RHO: f64 = 1025.0;
const G: f64 = 9.81;
const D: f64 = 0.08;
const DENSITY: f64 = 9.0;
const L_LINK: f64 = 1.0;
const CD_N: f64 = 1.2;
const CD_T: f64 = 0.1;
const CA_N: f64 = 1.0;
const CA_T: f64 = 0.2;
const AMPLITUDE: f64 = 1.5;
const OMEGA: f64 = 0.9;
const HEADING: f64 = 0.5;
const PHASE: f64 = 0.2;

/// ω² = g k tanh(k h) by bisection (deep water: k = ω²/g).
fn k_bisection(omega: f64, depth: Option<f64>) -> f64 {
    let Some(h) = depth else {
        return omega * omega / G;
    };
    let f = |k: f64| G * k * (k * h).tanh() - omega * omega;
    let (mut lo, mut hi) = (1e-9, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Airy particle velocity and acceleration at `p`, time `t`.
fn airy(p: &Vector3<f64>, t: f64, depth: Option<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let k = k_bisection(OMEGA, depth);
    let e = Vector3::new(HEADING.cos(), HEADING.sin(), 0.0);
    let theta = OMEGA * t - k * p.dot(&e) + PHASE;
    let (ch, sh) = match depth {
        Some(h) => (
            (k * (p.z + h)).cosh() / (k * h).sinh(),
            (k * (p.z + h)).sinh() / (k * h).sinh(),
        ),
        None => ((k * p.z).exp(), (k * p.z).exp()),
    };
    let (a, w) = (AMPLITUDE, OMEGA);
    let u = e * (a * w * ch * theta.cos()) - Vector3::z() * (a * w * sh * theta.sin());
    let acc = -e * (a * w * w * ch * theta.sin()) - Vector3::z() * (a * w * w * sh * theta.cos());
    (u, acc)
}

#[test]
fn dispersion_relation_residual_below_1e_12_and_the_deep_limit_exact() {
    for h in [2.0, 25.0, 400.0] {
        let k = wavenumber(OMEGA, G, Some(h));
        let residual = (G * k * (k * h).tanh() - OMEGA * OMEGA) / (OMEGA * OMEGA);
        assert!(residual.abs() < 1e-12, "h = {h}: residual {residual:e}");
        assert!((k / k_bisection(OMEGA, Some(h)) - 1.0).abs() < 1e-12);
    }
    assert_eq!(wavenumber(OMEGA, G, None), OMEGA * OMEGA / G);
    // finite depth matters at 25 m for this wave: kh ~ 2, k 4 % above the deep value
    let k25 = wavenumber(OMEGA, G, Some(25.0));
    assert!(k25 / (OMEGA * OMEGA / G) - 1.0 > 0.01);
}

/// One element at `p` held still between two fixed ports along `axis`, on links at their given
/// length (an LMS spring of strain 0 carries nothing): its acceleration is W F_ext.
#[test]
fn one_element_held_still_in_a_regular_wave_feels_morison_with_airy_kinematics() {
    let current = Vector3::new(0.3, -0.1, 0.0);
    let env = Env {
        gravity: G,
        water: Some(Water {
            density: RHO,
            current: Current::Uniform(current),
        }),
    };
    let axis = Vector3::new(0.6, 0.3, -0.5).normalize();
    let p = Vector3::new(7.0, -3.0, -4.0);
    let (from, to) = (p - axis * L_LINK, p + axis * L_LINK);
    let volume = PI * D * D / 4.0 * L_LINK;
    let m = DENSITY * L_LINK;
    let (mu_n, mu_t) = (m + CA_N * RHO * volume, m + CA_T * RHO * volume);
    let mass = Matrix3::identity() * mu_n + axis * axis.transpose() * (mu_t - mu_n);
    let (ct, cn) = (
        0.5 * RHO * PI * D * L_LINK * CD_T,
        0.5 * RHO * D * L_LINK * CD_N,
    );
    let mut worst: f64 = 0.0;
    for depth in [None, Some(25.0)] {
        let params = TetherParams {
            name: "element".into(),
            length: 2.0 * L_LINK,
            elements: 1,
            diameter: D,
            linear_density: DENSITY,
            drag: DragCoefficients {
                normal: CD_N,
                tangential: CD_T,
            },
            added_mass: AddedMass::PerDirection {
                normal: CA_N,
                axial: CA_T,
            },
            model: InternalModel::LumpedMass {
                stiffness: 1.0,
                damping: 0.0,
            },
            from: PortId(0),
            to: FarEnd::Port(PortId(1)),
            initial_positions: vec![p],
            initial_velocities: Vec::new(),
            winch: None,
        };
        let mut tether = Tether::new(params, &env).unwrap();
        let sea = SeaState::Regular {
            amplitude: AMPLITUDE,
            omega: OMEGA,
            direction: HEADING,
            phase: PHASE,
        }
        .realize_in(G, depth)
        .unwrap();
        tether.set_waves(Arc::new(sea));
        let mut ports = Ports::new(2);
        for (k, q) in [from, to].into_iter().enumerate() {
            ports.kinematics[k] = PortKinematics {
                p_w: q,
                ..PortKinematics::default()
            };
        }
        let mut y = vec![0.0; 6];
        tether.initial_state(&mut y);
        let mut dydt = vec![0.0; 6];
        for j in 0..9 {
            let t = 0.77 * j as f64;
            tether
                .derivative(t, &env, &y, &mut ports, &mut dydt)
                .unwrap();
            let got = mass * Vector3::new(dydt[3], dydt[4], dydt[5]);
            let wet_weight = Vector3::z() * ((RHO * volume - m) * G);
            let (u, a) = airy(&p, t, depth);
            let v_rel = -(current + u);
            let vt = axis.dot(&v_rel);
            let v_perp = v_rel - axis * vt;
            let drag = -(axis * (ct * vt.abs() * vt) + v_perp * (cn * v_perp.norm()));
            let a_t = axis * axis.dot(&a);
            let inertia =
                (a - a_t) * ((1.0 + CA_N) * RHO * volume) + a_t * ((1.0 + CA_T) * RHO * volume);
            let wave = drag + inertia;
            let err = (got - wet_weight - wave).norm() / wave.norm();
            assert!(
                err < 1e-6,
                "depth {depth:?}, t = {t}: Morison force off by {err:e} (relative to the wave \
                 load {wave:?})"
            );
            worst = worst.max(err);
        }
    }
    eprintln!("Morison element, deep and 25 m, 9 instants each: worst relative error {worst:e}");
}
