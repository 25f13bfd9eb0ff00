//! The benchmark's tether, shared by `benches/rhs.rs` and `examples/rhs_count.rs` so that both
//! measure the same evaluations: the paper's configuration (the 5.1 triangle, the paper's water
//! with the uniform current of -1 m/s along x, both mounts fixed ports).

use nalgebra::Vector3;
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_tether::{
    lay_along_polyline, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether,
    TetherParams,
};

/// The paper's tether (Table 1) with `n` elements on the 5.1 triangle, and the two fixed ports.
pub fn paper_tether(n: usize, model: InternalModel) -> (Tether, Ports, Env, Vec<f64>) {
    let env = Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1024.0,
            current: Current::Uniform(Vector3::new(-1.0, 0.0, 0.0)),
        }),
    };
    let root = Vector3::new(0.0, 0.0, 0.0);
    let fast = Vector3::new(0.0, 0.0, -50.0);
    let triangle = [root, Vector3::new(-43.30127, 0.0, -25.0), fast];
    let l = 100.0 / (n as f64 + 1.0);
    let params = TetherParams {
        name: "umbilical".into(),
        length: 100.0,
        elements: n,
        diameter: 0.01,
        linear_density: 0.08042477,
        drag: DragCoefficients {
            normal: 1.0,
            tangential: 0.1,
        },
        added_mass: 1.0.into(),
        model,
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: lay_along_polyline(&triangle, l, n).expect("the triangle is 100 m"),
        initial_velocities: Vec::new(),
        winch: None,
    };
    let tether = Tether::new(params, &env).expect("the paper's tether is valid");
    let mut ports = Ports::new(2);
    for (i, p) in [root, fast].into_iter().enumerate() {
        ports.kinematics[i] = PortKinematics {
            p_w: p,
            ..PortKinematics::default()
        };
    }
    let mut y = vec![0.0; tether.state_len()];
    tether.initial_state(&mut y);
    (tether, ports, env, y)
}

pub fn models() -> [(&'static str, InternalModel); 4] {
    let aceam = |regulator, ends| InternalModel::Aceam {
        regulator,
        t0: 0.1,
        t1: 0.025,
        ends,
        slack: Slack::Rod,
    };
    [
        (
            "exact_spring",
            aceam(Regulator::Exact, Ends::Spring { k: 1e4 }),
        ),
        (
            "exact_constraint",
            aceam(Regulator::Exact, Ends::Constraint),
        ),
        (
            "axial_spring",
            aceam(Regulator::Axial, Ends::Spring { k: 1e4 }),
        ),
        (
            "lms",
            InternalModel::LumpedMass {
                stiffness: 4e5,
                damping: 0.0,
            },
        ),
    ]
}
