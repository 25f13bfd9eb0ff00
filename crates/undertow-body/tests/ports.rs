//! Port kinematics: position/velocity of body points, and the acceleration split
//! `a = a_w + W f` (load-free part plus effective inverse mass times the port force).
mod common;

use common::sea;
use nalgebra::{Quaternion, Vector3};
use undertow_body::component::{point_w, NU, QUAT};
use undertow_body::kinematics::{quaternion_from_euler_zyx, rotation_matrix};
use undertow_body::{presets, Body, BodyModel, Command, CommandStep, InitialState, Vector6};
use undertow_core::{Component, InputError, PortId, Ports};

fn rov() -> (Body, undertow_core::Env) {
    let env = sea(Vector3::new(0.3, -0.2, 0.0));
    let init = InitialState {
        position_w: Vector3::new(1.0, 2.0, -10.0),
        orientation: quaternion_from_euler_zyx(0.3, -0.2, 0.8),
        nu_b: Vector6::new(0.4, -0.1, 0.2, 0.3, -0.2, 0.5),
        thruster_states: Some(vec![0.2, -0.3, 0.1, 0.4, -0.5, 0.2, 0.3, -0.1]),
    };
    let cmd = Command::Thrusters(vec![CommandStep {
        t: f64::NEG_INFINITY,
        values: vec![0.1; 8],
    }]);
    let mut b = Body::new(
        "rov",
        BodyModel::new(presets::bluerov2_heavy()).unwrap(),
        init,
        cmd,
    )
    .unwrap();
    b.add_port(Vector3::new(0.25, 0.1, -0.15), PortId(0));
    b.add_port(Vector3::new(-0.2, -0.1, 0.1), PortId(1));
    (b, env)
}

fn point_acceleration(y: &[f64], dydt: &[f64], r: &Vector3<f64>) -> Vector3<f64> {
    let q = Quaternion::new(y[QUAT], y[QUAT + 1], y[QUAT + 2], y[QUAT + 3]);
    let rot = rotation_matrix(&q);
    let v = Vector3::new(y[NU], y[NU + 1], y[NU + 2]);
    let w = Vector3::new(y[NU + 3], y[NU + 4], y[NU + 5]);
    let vd = Vector3::new(dydt[NU], dydt[NU + 1], dydt[NU + 2]);
    let wd = Vector3::new(dydt[NU + 3], dydt[NU + 4], dydt[NU + 5]);
    rot * (vd + w.cross(&v) + wd.cross(r) + w.cross(&w.cross(r)))
}

#[test]
fn port_acceleration_is_the_load_free_part_plus_inverse_mass_times_force() {
    let (mut b, env) = rov();
    let mut y = vec![0.0; b.state_len()];
    b.initial_state(&mut y);
    let mut ports = Ports::new(2);
    b.publish(0.5, &env, &y, &mut ports);
    let k = ports.kinematics[0];
    let f = Vector3::new(40.0, -25.0, 60.0);
    ports.force_w[0] = f;
    let mut dydt = vec![0.0; y.len()];
    b.derivative(0.5, &env, &y, &mut ports, &mut dydt).unwrap();
    let a = point_acceleration(&y, &dydt, &Vector3::new(0.25, 0.1, -0.15));
    let predicted = k.a_w + k.inv_mass_w * f;
    println!("port acceleration {a:?} vs a_w + W f {predicted:?}");
    assert!((a - predicted).norm() < 1e-10 * a.norm().max(1.0));
    // W is symmetric positive definite (a force never pulls a point backwards).
    assert!((k.inv_mass_w - k.inv_mass_w.transpose()).norm() < 1e-12);
    assert!(k.inv_mass_w.symmetric_eigenvalues().min() > 0.0);
}

#[test]
fn port_position_and_velocity_follow_the_body() {
    let (mut b, env) = rov();
    let mut y = vec![0.0; b.state_len()];
    b.initial_state(&mut y);
    let mut ports = Ports::new(2);
    b.publish(0.0, &env, &y, &mut ports);
    let r = Vector3::new(-0.2, -0.1, 0.1);
    assert!((ports.kinematics[1].p_w - point_w(&y, &r)).norm() < 1e-14);
    // Velocity = d/dt of the position along the kinematics (central difference).
    let mut dydt = vec![0.0; y.len()];
    b.derivative(0.0, &env, &y, &mut ports, &mut dydt).unwrap();
    let h = 1e-6;
    let step = |s: f64| {
        y.iter()
            .zip(&dydt)
            .map(|(a, d)| a + s * h * d)
            .collect::<Vec<_>>()
    };
    let fd = (point_w(&step(1.0), &r) - point_w(&step(-1.0), &r)) / (2.0 * h);
    assert!(
        (fd - ports.kinematics[1].v_w).norm() < 1e-8,
        "{fd:?} vs {:?}",
        ports.kinematics[1].v_w
    );
}

/// A force at port 1 accelerates port 0 by W_01 f: the body's cross inverse mass, checked
/// against the body's own dynamics; W_00 is the port's published inverse mass, and
/// W_01 = W_10^T (reciprocity of the symmetric mass matrix).
#[test]
fn a_force_at_one_port_accelerates_another_by_the_cross_inverse_mass() {
    let (mut b, env) = rov();
    let mut y = vec![0.0; b.state_len()];
    b.initial_state(&mut y);
    let mut ports = Ports::new(2);
    b.publish(0.5, &env, &y, &mut ports);
    let (p0, p1) = (PortId(0), PortId(1));
    let w01 = b.cross_inverse_mass(&env, &y, p0, p1).unwrap();
    let w10 = b.cross_inverse_mass(&env, &y, p1, p0).unwrap();
    let w00 = b.cross_inverse_mass(&env, &y, p0, p0).unwrap();
    assert!((w00 - ports.kinematics[0].inv_mass_w).norm() < 1e-15);
    assert!((w01 - w10.transpose()).norm() < 1e-12 * w01.norm());
    let f = Vector3::new(-30.0, 45.0, 20.0);
    ports.force_w[1] = f;
    let mut dydt = vec![0.0; y.len()];
    b.derivative(0.5, &env, &y, &mut ports, &mut dydt).unwrap();
    let a0 = point_acceleration(&y, &dydt, &Vector3::new(0.25, 0.1, -0.15));
    let predicted = ports.kinematics[0].a_w + w01 * f;
    println!("port 0 acceleration {a0:?} vs a_w + W_01 f {predicted:?}");
    assert!((a0 - predicted).norm() < 1e-10 * a0.norm().max(1.0));
    assert!(b.cross_inverse_mass(&env, &y, p0, PortId(7)).is_none());
}

/// A controller's thruster commands replace the schedule the body was built with: each
/// thruster's state then follows dn/dt = (sat(u) - n) / T_n with the new u (a command beyond
/// the limits saturates); a wrong count or a non-finite value is refused with a message.
#[test]
fn set_inputs_replace_the_command_schedule_and_refuse_bad_values() {
    use undertow_body::component::THRUSTERS;
    let (mut b, env) = rov();
    let mut y = vec![0.0; b.state_len()];
    b.initial_state(&mut y);
    let mut ports = Ports::new(2);
    let thrusters = b.model().thrusters().to_vec();
    let names = b.inputs();
    assert_eq!(names.len(), thrusters.len());
    assert!(names[0].ends_with(".command"), "{names:?}");
    let mut u: Vec<f64> = (0..thrusters.len())
        .map(|i| -0.6 + 0.2 * i as f64)
        .collect();
    u[7] = 5.0; // beyond command_max: saturates
    b.set_inputs(&u).unwrap();
    b.publish(0.5, &env, &y, &mut ports);
    let mut dydt = vec![0.0; y.len()];
    b.derivative(0.5, &env, &y, &mut ports, &mut dydt).unwrap();
    for (i, t) in thrusters.iter().enumerate() {
        let n = y[THRUSTERS + i];
        let want = (u[i].clamp(t.command_min, t.command_max) - n) / t.time_constant;
        assert!(
            (dydt[THRUSTERS + i] - want).abs() < 1e-12,
            "thruster {i}: {} against {want}",
            dydt[THRUSTERS + i]
        );
    }
    let e = b.set_inputs(&[0.1; 3]).unwrap_err();
    assert!(
        matches!(
            e,
            InputError::Count {
                given: 3,
                expected: 8,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("3 inputs given") && e.to_string().contains("(8)"),
        "{e}"
    );
    let mut bad = u.clone();
    bad[2] = f64::NAN;
    let e = b.set_inputs(&bad).unwrap_err();
    assert!(
        matches!(&e, InputError::Values { values, .. } if values[0].is_nan()),
        "{e:?}"
    );
    assert!(e.to_string().contains("expected a finite number"), "{e}");
}

/// A run's copy of a body (what `undertow_graph::Model::data` makes per run) shares its
/// parameters; a port added to a copy (set-up only) gives that copy its own, leaving the
/// original's as they were; a controller's commands stay the copy's own.
#[test]
fn copies_share_the_parameters_and_keep_their_own_commands() {
    let (a, env) = rov();
    let mut b = a.clone();
    assert!(a.shares_parameters_with(&b));
    b.set_input(0, &[0.5; 8]).unwrap();
    let mut y = vec![0.0; a.state_len()];
    a.initial_state(&mut y);
    let mut ports = Ports::new(2);
    let (mut da, mut db) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    let mut a = a;
    a.publish(0.5, &env, &y, &mut ports);
    a.derivative(0.5, &env, &y, &mut ports, &mut da).unwrap();
    b.publish(0.5, &env, &y, &mut ports);
    b.derivative(0.5, &env, &y, &mut ports, &mut db).unwrap();
    assert_ne!(da, db, "the copy's thrusters run its own commands");
    let mut c = a.clone();
    c.add_port(Vector3::zeros(), PortId(2));
    assert!(!a.shares_parameters_with(&c) && a.shares_parameters_with(&b));
    assert_eq!((a.ports().len(), c.ports().len()), (2, 3));
}

/// The body's derivative is affine in a port's load: `port_load_response` (three columns,
/// the world force's axes) is the derivative's change per newton of load at that port,
/// whatever load the other port carries, on a turned, moving ROV with mounts off its origin;
/// the rows it leaves zero (pose rates, thrusters) do not move.
#[test]
fn port_load_response_is_the_derivatives_change_per_unit_load() {
    let (mut b, env) = rov();
    let n = b.state_len();
    let mut y = vec![0.0; n];
    b.initial_state(&mut y);
    let mut ports = Ports::new(2);
    b.publish(0.5, &env, &y, &mut ports);
    let mut resp = vec![f64::NAN; 3 * n];
    assert!(!b.port_load_response(&env, &y, PortId(7), &mut resp));
    for port in [0usize, 1] {
        assert!(b.port_load_response(&env, &y, PortId(port as u32), &mut resp));
        ports.force_w[0] = Vector3::new(40.0, -25.0, 60.0);
        ports.force_w[1] = Vector3::new(-10.0, 5.0, 20.0);
        let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
        b.derivative(0.5, &env, &y, &mut ports, &mut f0).unwrap();
        let dload = Vector3::new(3.0, -7.0, 5.0);
        ports.force_w[port] += dload;
        b.derivative(0.5, &env, &y, &mut ports, &mut f1).unwrap();
        let mut worst = 0.0f64;
        for r in 0..n {
            let want = f1[r] - f0[r];
            let got = resp[r] * dload.x + resp[n + r] * dload.y + resp[2 * n + r] * dload.z;
            worst = worst.max((want - got).abs());
            if !(NU..NU + 6).contains(&r) {
                assert_eq!((want, got), (0.0, 0.0), "port {port}, row {r}");
            }
        }
        println!("port {port}: response against the derivative's change {worst:.1e}");
        assert!(worst < 1e-12, "port {port}: {worst:e}");
    }
}
