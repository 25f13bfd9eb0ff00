//! Forces per source on a tether (docs/outputs.md "Forces per source"): one element moving
//! between two fixed ports on strained LMS links, in vacuum, in a current and in a current with
//! waves. Newton's law for the element: its weight, buoyancy, drag, wave inertia and the two end
//! forces sum to its mass tensor times the acceleration the right-hand side gives it, to
//! rounding.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_ocean::SeaState;
use undertow_tether::{AddedMass, DragCoefficients, FarEnd, InternalModel, Tether, TetherParams};

const G: f64 = 9.81;
const RHO: f64 = 1025.0;
const D: f64 = 0.08;
const DENSITY: f64 = 9.0;
const CA_N: f64 = 1.0;
const CA_T: f64 = 0.2;

fn column(names: &[String], row: &[f64], source: &str) -> Vector3<f64> {
    let at = |axis: &str| {
        let name = format!("{source}_{axis}");
        row[names
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no {name}"))]
    };
    Vector3::new(at("fx"), at("fy"), at("fz"))
}

#[test]
fn one_elements_sources_sum_to_its_mass_times_acceleration() {
    let water = Water {
        density: RHO,
        current: Current::Uniform(Vector3::new(0.4, -0.2, 0.05)),
    };
    let cases = [
        ("vacuum", None, false),
        ("current", Some(water.clone()), false),
        ("current and waves", Some(water), true),
    ];
    let p = Vector3::new(7.0, -3.0, -4.0);
    let v = Vector3::new(0.3, 0.5, -0.2);
    let axis = Vector3::new(0.6, 0.3, -0.5).normalize();
    let (from, to) = (
        p - axis * 1.03,
        p + Vector3::new(0.2, 0.9, 0.4).normalize() * 1.05,
    );
    let mut worst: f64 = 0.0;
    for (what, water, waves) in cases {
        let env = Env { gravity: G, water };
        let params = TetherParams {
            name: "element".into(),
            length: 2.0,
            elements: 1,
            diameter: D,
            linear_density: DENSITY,
            drag: DragCoefficients {
                normal: 1.2,
                tangential: 0.1,
            },
            added_mass: AddedMass::PerDirection {
                normal: CA_N,
                axial: CA_T,
            },
            model: InternalModel::LumpedMass {
                stiffness: 2.0e4,
                damping: 30.0,
            },
            from: PortId(0),
            to: FarEnd::Port(PortId(1)),
            initial_positions: vec![p],
            initial_velocities: vec![v],
            winch: None,
        };
        let mut tether = Tether::new(params, &env).unwrap();
        if waves {
            let sea = SeaState::Regular {
                amplitude: 1.5,
                omega: 0.9,
                direction: 0.5,
                phase: 0.2,
            }
            .realize_in(G, None)
            .unwrap();
            tether.set_waves(Arc::new(sea));
        }
        let mut ports = Ports::new(2);
        for (k, q) in [from, to].into_iter().enumerate() {
            ports.kinematics[k] = PortKinematics {
                p_w: q,
                ..PortKinematics::default()
            };
        }
        let names = tether.force_columns(&|_| String::new());
        let mut out = vec![0.0; names.len()];
        let mut y = vec![0.0; 6];
        tether.initial_state(&mut y);
        let mut dydt = vec![0.0; 6];
        let t = 1.3;
        ports.clear_loads();
        tether
            .derivative(t, &env, &y, &mut ports, &mut dydt)
            .unwrap();
        tether.force_outputs(t, &env, &y, &ports, &mut out);
        // the element's own link (to the `to` port) is its tangent
        let e = (to - p).normalize();
        let rho = env.density();
        let volume = std::f64::consts::PI * D * D / 4.0;
        let (mu_n, mu_t) = (DENSITY + CA_N * rho * volume, DENSITY + CA_T * rho * volume);
        let mass = Matrix3::identity() * mu_n + e * e.transpose() * (mu_t - mu_n);
        let ma = mass * Vector3::new(dydt[3], dydt[4], dydt[5]);
        let sources = [
            "weight",
            "buoyancy",
            "drag",
            "wave_inertia",
            "end_from",
            "end_to",
        ];
        let parts: Vec<Vector3<f64>> = sources.iter().map(|s| column(&names, &out, s)).collect();
        let sum: Vector3<f64> = parts.iter().sum();
        let scale = parts.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let err = (sum - ma).norm() / scale;
        eprintln!("{what}: sum {sum:?}, M a {ma:?}, relative {err:e}");
        assert!(
            err < 1e-13,
            "{what}: sources sum off by {err:e} of the largest"
        );
        // the end forces are the opposite of what the ports received
        let ends = column(&names, &out, "end_from") + column(&names, &out, "end_to");
        assert!((ends + ports.force_w[0] + ports.force_w[1]).norm() < 1e-12 * scale);
        // each source is the physics it names
        assert_eq!(parts[0], Vector3::new(0.0, 0.0, -DENSITY * G));
        assert!((parts[1] - Vector3::new(0.0, 0.0, rho * volume * G)).norm() < 1e-12);
        assert_eq!(parts[2] == Vector3::zeros(), rho == 0.0, "{what}: drag");
        assert_eq!(parts[3] == Vector3::zeros(), !waves, "{what}: wave inertia");
        worst = worst.max(err);
    }
    eprintln!("one element, 3 media: worst relative error {worst:e}");
}
