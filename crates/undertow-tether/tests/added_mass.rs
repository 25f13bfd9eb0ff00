//! Normal and axial added mass (docs/model.md, "Added mass"): an element's acceleration is
//! W F with W = (I - t t^T) / (m + C_n rho V) + t t^T / (m + C_a rho V), in every model, and a
//! tether pulled along its axis by its end needs (m + C_a rho V) a per element.

use nalgebra::Vector3;
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_tether::{
    lay_along_polyline, AddedMass, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack,
    Tether, TetherParams,
};

const RHO: f64 = 1025.0;
const G: f64 = 9.81;
const N: usize = 12;
const LENGTH: f64 = 13.0;
const DIAMETER: f64 = 0.05;
const DENSITY: f64 = 6.0;
const CN: f64 = 1.0;
const CA: f64 = 0.2;

fn env(gravity: f64) -> Env {
    Env {
        gravity,
        water: Some(Water {
            density: RHO,
            current: Current::Uniform(Vector3::zeros()),
        }),
    }
}

fn models() -> [(&'static str, InternalModel); 3] {
    let aceam = |regulator| InternalModel::Aceam {
        regulator,
        t0: 0.1,
        t1: 0.025,
        ends: Ends::Spring { k: 1e5 },
        slack: Slack::Rod,
    };
    [
        ("exact", aceam(Regulator::Exact)),
        ("axial", aceam(Regulator::Axial)),
        (
            "lms",
            InternalModel::LumpedMass {
                stiffness: 1e6,
                damping: 0.0,
            },
        ),
    ]
}

fn params(model: InternalModel, to: FarEnd, positions: Vec<Vector3<f64>>) -> TetherParams {
    TetherParams {
        name: "line".into(),
        length: LENGTH,
        elements: N,
        diameter: DIAMETER,
        linear_density: DENSITY,
        drag: DragCoefficients {
            normal: 0.0,
            tangential: 0.0,
        },
        added_mass: AddedMass::PerDirection {
            normal: CN,
            axial: CA,
        },
        model,
        from: PortId(0),
        to,
        initial_positions: positions,
        initial_velocities: Vec::new(),
        winch: None,
    }
}

/// Element mass, displaced volume and the two masses with added mass, for links of `l_link`.
fn masses(l_link: f64) -> (f64, f64, f64, f64) {
    let m = DENSITY * l_link;
    let v = std::f64::consts::PI * DIAMETER * DIAMETER / 4.0 * l_link;
    (m, v, m + CN * RHO * v, m + CA * RHO * v)
}

fn ports(points: &[(Vector3<f64>, Vector3<f64>)]) -> Ports {
    let mut ports = Ports::new(points.len());
    for (i, &(p, a)) in points.iter().enumerate() {
        ports.kinematics[i] = PortKinematics {
            p_w: p,
            a_w: a,
            ..PortKinematics::default()
        };
    }
    ports
}

/// A straight tether at rest between two fixed ports, along `dir`, under gravity: its links at
/// their given lengths carry no tension, so every element accelerates as W F with F its wet
/// weight, F = -(m - rho V) g e_z.
#[test]
fn accelerations_follow_the_mass_tensor_in_every_model_and_direction() {
    let l_link = LENGTH / (N as f64 + 1.0);
    let (m, v, mu_n, mu_a) = masses(l_link);
    let f = Vector3::new(0.0, 0.0, -(m - RHO * v) * G);
    let dirs = [
        ("horizontal", Vector3::x()),
        ("vertical", -Vector3::z()),
        ("oblique", Vector3::new(1.0, 0.3, -0.8).normalize()),
    ];
    for (name, model) in models() {
        for (what, t) in dirs {
            let root = Vector3::new(1.0, 2.0, -3.0);
            let end = root + t * LENGTH;
            let positions = lay_along_polyline(&[root, end], l_link, N).unwrap();
            let mut tether =
                Tether::new(params(model, FarEnd::Port(PortId(1)), positions), &env(G)).unwrap();
            let mut p = ports(&[(root, Vector3::zeros()), (end, Vector3::zeros())]);
            let mut y = vec![0.0; tether.state_len()];
            tether.initial_state(&mut y);
            let mut dydt = vec![0.0; y.len()];
            tether
                .derivative(0.0, &env(G), &y, &mut p, &mut dydt)
                .unwrap();
            let expected = (f - t * t.dot(&f)) / mu_n + t * (t.dot(&f) / mu_a);
            for i in 0..N {
                let a = Vector3::new(dydt[6 * i + 3], dydt[6 * i + 4], dydt[6 * i + 5]);
                let err = (a - expected).norm() / expected.norm();
                assert!(
                    err < 1e-9,
                    "{name}, {what}, element {}: {a} against {expected} ({err:.1e})",
                    i + 1
                );
            }
        }
    }
}

/// A straight tether hanging free from a port that accelerates along the tether's axis, at
/// rest, with constraint ends and no gravity: every link is held, so every element must follow
/// the port along its axis, and the port pulls N (m + C_a rho V) a; across the axis the
/// elements take W F alone.
#[test]
fn an_axial_pull_moves_the_axial_mass() {
    let l_link = LENGTH / N as f64;
    let (_, _, _, mu_a) = masses(l_link);
    let model = InternalModel::Aceam {
        regulator: Regulator::Exact,
        t0: 0.1,
        t1: 0.025,
        ends: Ends::Constraint,
        slack: Slack::Rod,
    };
    let t = Vector3::new(0.6, 0.0, -0.8);
    let root = Vector3::zeros();
    let positions = lay_along_polyline(&[root, t * LENGTH], l_link, N).unwrap();
    let mut tether = Tether::new(params(model, FarEnd::Free, positions), &env(0.0)).unwrap();
    for a in [2.5, -0.7] {
        let mut p = ports(&[(root, -t * a)]);
        let mut y = vec![0.0; tether.state_len()];
        tether.initial_state(&mut y);
        let mut dydt = vec![0.0; y.len()];
        tether
            .derivative(0.0, &env(0.0), &y, &mut p, &mut dydt)
            .unwrap();
        let (force_from, _) = tether.end_forces();
        // the tether pulls its port back towards itself, along +t
        let expected = t * (N as f64 * mu_a * a);
        let err = (force_from - expected).norm() / expected.norm();
        assert!(
            err < 1e-9,
            "a = {a}: {force_from} against {expected} ({err:.1e})"
        );
        for i in 0..N {
            let acc = Vector3::new(dydt[6 * i + 3], dydt[6 * i + 4], dydt[6 * i + 5]);
            assert!(
                (acc + t * a).norm() < 1e-9 * a.abs(),
                "element {}: {acc}",
                i + 1
            );
        }
    }
}
