//! The `max_link_error` output column (and the `max_link_error` summary built from the same
//! function) is the largest relative error |l - l_g| / l_g over the links the regulator holds:
//! the interior links with spring ends, every link with constraint ends.

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_tether::{
    DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether, TetherParams,
};

const N: usize = 5;

/// A V-shaped tether (links 0..2 sloping down at 30 degrees, links 3..N up at 30 degrees: not
/// straight, since a straight chain between two fixed mounts is statically indeterminate and
/// its constraint system singular) of N elements and N + 1 links of given length 1 m, the
/// links having the actual lengths `lengths`; evaluated once; returns the max_link_error column.
fn max_link_error(ends: Ends, lengths: [f64; N + 1]) -> f64 {
    let a = 30f64.to_radians();
    let mut p = Vector3::zeros();
    let mut nodes = Vec::new();
    for (k, l) in lengths.iter().enumerate() {
        let dir = if k < 3 {
            Vector3::new(a.cos(), 0.0, -a.sin())
        } else {
            Vector3::new(a.cos(), 0.0, a.sin())
        };
        p += dir * *l;
        nodes.push(p);
    }
    let to_port = nodes.pop().unwrap();
    let env = Env {
        gravity: 9.81,
        water: None,
    };
    let params = TetherParams {
        name: "t".into(),
        length: (N + 1) as f64,
        elements: N,
        diameter: 0.01,
        linear_density: 1.0,
        drag: DragCoefficients {
            normal: 0.0,
            tangential: 0.0,
        },
        added_mass: 0.0.into(),
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends,
            slack: Slack::Rod,
        },
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: nodes,
        initial_velocities: Vec::new(),
        winch: None,
    };
    let mut tether = Tether::new(params, &env).unwrap();
    let mut ports = Ports::new(2);
    let fixed = |p: Vector3<f64>| PortKinematics {
        p_w: p,
        v_w: Vector3::zeros(),
        a_w: Vector3::zeros(),
        inv_mass_w: Matrix3::zeros(),
    };
    ports.kinematics[0] = fixed(Vector3::zeros());
    ports.kinematics[1] = fixed(to_port);
    let mut y = vec![0.0; tether.state_len()];
    tether.initial_state(&mut y);
    let mut dydt = vec![0.0; y.len()];
    tether
        .derivative(0.0, &env, &y, &mut ports, &mut dydt)
        .unwrap();
    let cols = tether.columns();
    let mut out = vec![0.0; cols.len()];
    tether.outputs(0.0, &y, &mut out);
    out[cols.iter().position(|c| c == "max_link_error").unwrap()]
}

#[test]
fn spring_ends_max_link_error_covers_the_interior_links_only() {
    // both end links 1 % long, interior links exact: the springs hold the end links, so the
    // column reads 0; then one interior link 1 % long
    let e = max_link_error(Ends::Spring { k: 1e4 }, [1.01, 1.0, 1.0, 1.0, 1.0, 1.01]);
    let interior = max_link_error(Ends::Spring { k: 1e4 }, [1.0, 1.0, 1.01, 1.0, 1.0, 1.0]);
    eprintln!("spring ends, link 2 1 % long: max_link_error {interior:.6}");
    assert!((interior - 0.01).abs() < 1e-9, "{interior}");
    eprintln!("spring ends, end links 1 % long: max_link_error {e:.3e}");
    assert!(e.abs() < 1e-12, "{e}");
}

#[test]
fn constraint_ends_max_link_error_includes_the_to_end_link() {
    // only link N (element N -> port) is 1 % long
    let e = max_link_error(Ends::Constraint, [1.0, 1.0, 1.0, 1.0, 1.0, 1.01]);
    eprintln!("constraint ends, link N 1 % long: max_link_error {e:.6}");
    assert!((e - 0.01).abs() < 1e-9, "{e}");
}

#[test]
fn constraint_ends_max_link_error_includes_the_root_link() {
    // only link 0 (port -> element 1) is 1 % long
    let e = max_link_error(Ends::Constraint, [1.01, 1.0, 1.0, 1.0, 1.0, 1.0]);
    eprintln!("constraint ends, link 0 1 % long: max_link_error {e:.6}");
    assert!((e - 0.01).abs() < 1e-9, "{e}");
}

/// Not a column test, but found with it: a chain lying exactly straight between two fixed
/// mounts is statically indeterminate (N + 1 collinear length constraints on N elements that
/// can only move along the line), so -J W J^T is singular, not negative definite as
/// docs/design/exact_regulator.md says "while no link has zero length". The evaluation must
/// then fail with a named error, not return NaN or panic.
#[test]
fn straight_chain_between_fixed_mounts_with_constraint_ends_fails_cleanly() {
    let env = Env {
        gravity: 9.81,
        water: None,
    };
    let params = TetherParams {
        name: "taut".into(),
        length: (N + 1) as f64,
        elements: N,
        diameter: 0.01,
        linear_density: 1.0,
        drag: DragCoefficients {
            normal: 0.0,
            tangential: 0.0,
        },
        added_mass: 0.0.into(),
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends: Ends::Constraint,
            slack: Slack::Rod,
        },
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: (1..=N).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect(),
        initial_velocities: Vec::new(),
        winch: None,
    };
    let mut tether = Tether::new(params, &env).unwrap();
    let mut ports = Ports::new(2);
    ports.kinematics[1].p_w = Vector3::new((N + 1) as f64, 0.0, 0.0);
    let mut y = vec![0.0; tether.state_len()];
    tether.initial_state(&mut y);
    let mut dydt = vec![0.0; y.len()];
    let r = tether.derivative(0.0, &env, &y, &mut ports, &mut dydt);
    eprintln!("straight taut chain, constraint ends: {r:?}");
    let e = r.expect_err("a straight chain between fixed mounts is singular");
    assert!(
        e.message.contains("taut") && e.message.contains("singular"),
        "{e}"
    );
}
