//! The free surface (docs/model.md, "The free surface"): buoyancy, drag and added mass by each
//! element's submerged part. A vertical tether hanging at rest from a point above the water
//! pulls its top with its weight in air above the surface plus its wet weight below; in a
//! regular wave its wetted length follows the elevation, its top force then also carrying the
//! axial Froude-Krylov and added-mass load of the submerged part.

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::Vector3;
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_ocean::SeaState;
use undertow_tether::{
    AddedMass, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether,
    TetherParams,
};

const RHO: f64 = 1025.0;
const G: f64 = 9.81;
const D: f64 = 0.06;
const DENSITY: f64 = 5.0;
const LENGTH: f64 = 20.0;
const N: usize = 40;
const TOP: f64 = 5.3;
const CA_T: f64 = 0.3;

fn env() -> Env {
    Env {
        gravity: G,
        water: Some(Water {
            density: RHO,
            current: Current::Uniform(Vector3::zeros()),
        }),
    }
}

/// A vertical tether of N elements hanging free from (0, 0, TOP), straight and at rest.
fn hanging(slack: Slack, drag: f64) -> Tether {
    // a rope takes one added-mass coefficient
    let added_mass = match slack {
        Slack::Rod => AddedMass::PerDirection {
            normal: 1.0,
            axial: CA_T,
        },
        Slack::Rope => AddedMass::Isotropic(1.0),
    };
    let l = LENGTH / N as f64;
    let params = TetherParams {
        name: "riser".into(),
        length: LENGTH,
        elements: N,
        diameter: D,
        linear_density: DENSITY,
        drag: DragCoefficients {
            normal: drag,
            tangential: drag,
        },
        added_mass,
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends: Ends::Constraint,
            slack,
        },
        from: PortId(0),
        to: FarEnd::Free,
        initial_positions: (1..=N)
            .map(|k| Vector3::new(0.0, 0.0, TOP - l * k as f64))
            .collect(),
        initial_velocities: Vec::new(),
        winch: None,
    };
    Tether::new(params, &env()).unwrap()
}

/// The top force's vertical component \[N\] (down is positive) at time `t`.
fn top_pull(tether: &mut Tether, t: f64) -> f64 {
    let mut ports = Ports::new(1);
    ports.kinematics[0] = PortKinematics {
        p_w: Vector3::new(0.0, 0.0, TOP),
        ..PortKinematics::default()
    };
    let mut y = vec![0.0; tether.state_len()];
    tether.initial_state(&mut y);
    let mut dydt = vec![0.0; y.len()];
    tether
        .derivative(t, &env(), &y, &mut ports, &mut dydt)
        .unwrap();
    let (from, _) = tether.end_forces();
    assert!(from.x.abs() + from.y.abs() < 1e-9 * from.z.abs());
    -from.z
}

#[test]
fn vertical_tether_from_above_the_water_pulls_with_air_weight_above_and_wet_weight_below() {
    // the N elements span the line from half a link below the top to half a link below the
    // free end (each its link's length about its node): 5.05 m of it in air, 14.95 m wet
    let l = LENGTH / N as f64;
    let area = PI * D * D / 4.0;
    let (upper, lower) = (TOP - 0.5 * l, TOP - 0.5 * l - LENGTH);
    let (in_air, wet) = (upper, -lower);
    let want = DENSITY * G * in_air + (DENSITY - RHO * area) * G * wet;
    for slack in [Slack::Rod, Slack::Rope] {
        let got = top_pull(&mut hanging(slack, 1.2), 0.0);
        let err = (got / want - 1.0).abs();
        eprintln!("{slack:?}: top tension {got:.6} N, air + wet weight {want:.6} N, error {err:e}");
        assert!(
            err < 1e-4,
            "{slack:?}: top tension {got} against {want}: {err:e}"
        );
    }
    // against the line wholly in water, the 5.05 m in air weigh rho A g more
    let submerged = (DENSITY - RHO * area) * G * LENGTH;
    assert!(want - submerged > 0.5 * RHO * area * G * in_air);
}

#[test]
fn in_a_regular_wave_the_wetted_length_follows_the_elevation() {
    let (amplitude, omega) = (1.2, 0.8);
    let sea = SeaState::Regular {
        amplitude,
        omega,
        direction: 0.0,
        phase: 0.0,
    }
    .realize(G)
    .unwrap();
    let sea = Arc::new(sea);
    // no drag: the tether is held still and the wave's particle velocity would add an axial
    // drag the formula below leaves out
    let mut tether = hanging(Slack::Rod, 0.0);
    tether.set_waves(sea.clone());
    let l = LENGTH / N as f64;
    let area = PI * D * D / 4.0;
    let volume = area * l;
    let k = omega * omega / G;
    let lower = TOP - 0.5 * l - LENGTH;
    let mut worst: f64 = 0.0;
    for j in 0..16 {
        let t = 0.55 * j as f64;
        let eta = amplitude * (omega * t).cos();
        // buoyancy of the wetted length, and each element's submerged fraction times the axial
        // inertia of the water's vertical acceleration at its node (at z = 0 above the mean
        // surface)
        let wetted = eta - lower;
        let inertia: f64 = (1..=N)
            .map(|i| {
                let z = TOP - l * i as f64;
                let f = ((eta - z + 0.5 * l) / l).clamp(0.0, 1.0);
                let az = -amplitude * omega * omega * (k * z.min(0.0)).exp() * (omega * t).cos();
                f * (1.0 + CA_T) * RHO * volume * az
            })
            .sum();
        let want = DENSITY * G * LENGTH - RHO * area * G * wetted - inertia;
        let got = top_pull(&mut tether, t);
        let err = (got / want - 1.0).abs();
        assert!(
            err < 1e-4,
            "t = {t}: elevation {eta:.3} m, wetted {wetted:.3} m: top tension {got} against \
             {want} ({err:e})"
        );
        worst = worst.max(err);
        assert_eq!(eta, sea.elevation(t, &Vector3::zeros()));
    }
    eprintln!("vertical tether in a 1.2 m regular wave, 16 instants: worst error {worst:e}");
}

#[test]
fn a_line_whose_last_element_alone_reaches_the_surface_loses_that_elements_dry_part() {
    // A vertical line between an anchor below and a port just above the water (`to`): only the
    // last element's span (its own link, to the port, checked apart from the links kernel)
    // reaches z = 0, with 3/4 of it under water. Straight at rest, end springs unstretched:
    // the internal forces cancel, so sum_i mu_a,i a_i = sum_i (f_i rho V g - m g) along z, with
    // f = 1 for every element but the last (3/4), and its axial added mass by that fraction.
    let l = LENGTH / (N + 1) as f64;
    let top = 0.75 * l;
    let bottom = top - LENGTH;
    let params = TetherParams {
        name: "rising".into(),
        length: LENGTH,
        elements: N,
        diameter: D,
        linear_density: DENSITY,
        drag: DragCoefficients {
            normal: 1.2,
            tangential: 0.01,
        },
        added_mass: AddedMass::PerDirection {
            normal: 1.0,
            axial: CA_T,
        },
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends: Ends::Spring { k: 1e4 },
            slack: Slack::Rod,
        },
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: (1..=N)
            .map(|k| Vector3::new(0.0, 0.0, bottom + l * k as f64))
            .collect(),
        initial_velocities: Vec::new(),
        winch: None,
    };
    let mut tether = Tether::new(params, &env()).unwrap();
    let mut ports = Ports::new(2);
    for (i, z) in [bottom, top].into_iter().enumerate() {
        ports.kinematics[i] = PortKinematics {
            p_w: Vector3::new(0.0, 0.0, z),
            ..PortKinematics::default()
        };
    }
    let mut y = vec![0.0; tether.state_len()];
    tether.initial_state(&mut y);
    let mut dydt = vec![0.0; y.len()];
    tether
        .derivative(0.0, &env(), &y, &mut ports, &mut dydt)
        .unwrap();
    let (from, to) = tether.end_forces();
    assert!(
        from.norm() + to.norm() < 1e-6,
        "the end springs are unstretched"
    );
    let (m, volume) = (DENSITY * l, PI * D * D / 4.0 * l);
    let wet = |i: usize| if i == N { 0.75 } else { 1.0 };
    let momentum: f64 = (1..=N)
        .map(|i| (m + wet(i) * CA_T * RHO * volume) * dydt[6 * (i - 1) + 5])
        .sum();
    let want: f64 = (1..=N).map(|i| (wet(i) * RHO * volume - m) * G).sum();
    let wholly_wet = N as f64 * (RHO * volume - m) * G;
    let err = (momentum / want - 1.0).abs();
    eprintln!("sum mu a {momentum:.9} N, want {want:.9} N ({err:e}); wholly wet {wholly_wet:.6} N");
    assert!(err < 1e-10, "sum mu a {momentum} against {want}: {err:e}");
    assert!((want - wholly_wet).abs() > 0.2 * RHO * volume * G);
}

#[test]
fn without_a_free_surface_the_line_above_z_zero_pulls_with_its_wet_weight_everywhere() {
    // the paper's model (`water.free_surface: false`): the water fills all space, so the same
    // line, 5.05 m of it above z = 0, weighs (m - rho A) g per metre along its whole length
    let area = PI * D * D / 4.0;
    let want = (DENSITY - RHO * area) * G * LENGTH;
    for slack in [Slack::Rod, Slack::Rope] {
        let mut tether = hanging(slack, 1.2);
        tether.without_free_surface();
        let got = top_pull(&mut tether, 0.0);
        let err = (got / want - 1.0).abs();
        eprintln!("{slack:?}: top tension {got:.6} N, wet weight {want:.6} N, error {err:e}");
        assert!(
            err < 1e-12,
            "{slack:?}: top tension {got} against {want}: {err:e}"
        );
    }
}

/// A taut LMS line of 400 elements, 20 m deep between two mounts, with element `lifted` raised
/// 1 m above the water (its two links stretched to about 21 m): its derivative with the free
/// surface, and with the water filling all space.
fn deep_line_with_one_element_in_air(lifted: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (n, length, depth) = (400, 100.0, -20.0);
    let l = length / (n + 1) as f64;
    let params = TetherParams {
        name: "deep".into(),
        length,
        elements: n,
        diameter: D,
        linear_density: DENSITY,
        drag: DragCoefficients {
            normal: 1.2,
            tangential: 0.1,
        },
        added_mass: AddedMass::Isotropic(1.0),
        model: InternalModel::LumpedMass {
            stiffness: 1e6,
            damping: 0.0,
        },
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: (1..=n)
            .map(|i| Vector3::new(i as f64 * l, 0.0, depth))
            .collect(),
        initial_velocities: Vec::new(),
        winch: None,
    };
    let env = env();
    let mut ports = Ports::new(2);
    for (i, x) in [0.0, length].into_iter().enumerate() {
        ports.kinematics[i] = PortKinematics {
            p_w: Vector3::new(x, 0.0, depth),
            ..PortKinematics::default()
        };
    }
    let mut wet = Tether::new(params, &env).unwrap();
    let mut y = vec![0.0; wet.state_len()];
    wet.initial_state(&mut y);
    y[6 * (lifted - 1) + 2] = 1.0;
    let mut filled = wet.clone();
    filled.without_free_surface();
    let (mut d_wet, mut d_filled) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    wet.derivative(0.0, &env, &y, &mut ports, &mut d_wet)
        .unwrap();
    ports.clear_loads();
    filled
        .derivative(0.0, &env, &y, &mut ports, &mut d_filled)
        .unwrap();
    (y, d_wet, d_filled)
}

#[test]
fn an_element_in_air_in_the_deep_run_the_links_loop_leaves_untested_is_still_found() {
    // The links loop tests for the surface only the elements its bound from the two ends'
    // heights cannot keep under water (docs/model.md, "The free surface"): here both ends are
    // 20 m deep, so the bound keeps 77 elements at the root and 76 at the `to` end under
    // water, and the loop leaves the run at the root untested. Element 20 (in that run) and
    // element 380 (tested in the loop) are put 1 m above the water in turn. For element 20
    // the proof after the pass fails on the stretched links and the run is tested element by
    // element: either way the element carries its weight in air and its own mass only, where
    // with the water everywhere it carries its wet weight and added mass. The tensions are
    // the same in both (LMS: the lengths), so the link force on it, a m - F_ext, agrees.
    let area = PI * D * D / 4.0;
    let m = DENSITY * 100.0 / 401.0;
    let (b, ma) = (RHO * area * 100.0 / 401.0, RHO * area * 100.0 / 401.0);
    for lifted in [20, 380] {
        let (_, d_wet, d_filled) = deep_line_with_one_element_in_air(lifted);
        let a = |d: &[f64]| d[6 * (lifted - 1) + 5];
        let link_wet = a(&d_wet) * m + m * G;
        let link_filled = a(&d_filled) * (m + ma) - (b - m) * G;
        let err = (link_wet / link_filled - 1.0).abs();
        println!(
            "element {lifted} in air: vertical link force {link_wet:.9} N (surface) against \
             {link_filled:.9} N (water everywhere): {err:.1e}; its acceleration {:.6} against \
             {:.6} m/s^2",
            a(&d_wet),
            a(&d_filled)
        );
        assert!(err < 1e-9, "element {lifted}: {err:e}");
        // the weight in air is felt: the accelerations differ by far more than round-off
        assert!((a(&d_wet) - a(&d_filled)).abs() > 1.0);
        // the elements under water are wholly submerged in both
        let far = if lifted > 200 { 100 } else { 300 };
        let i = 6 * (far - 1) + 5;
        assert!((d_wet[i] - d_filled[i]).abs() <= 1e-12 * d_filled[i].abs().max(1.0));
    }
}
