//! Without damping and forces, the kinetic energy ½ νᵀ (M_RB + M_A) ν is conserved (the
//! Coriolis terms do no work), to the integrator's tolerance.
use nalgebra::{Matrix3, Vector3};
use undertow_body::fossen::rigid_body_mass_matrix;
use undertow_body::system::{simulate, SingleBody};
use undertow_body::{
    Body, BodyModel, BodyParams, Command, Coriolis, InitialState, Matrix6, Restoring, Vector6,
};
use undertow_core::Env;
use undertow_ode::{Dopri5Settings, Method};

fn body() -> SingleBody {
    let rg = Vector3::new(0.05, -0.02, 0.1);
    let ig = Matrix3::new(1.2, 0.05, -0.02, 0.05, 1.6, 0.03, -0.02, 0.03, 2.1);
    // A full, symmetric positive definite added mass with couplings (sway–yaw, heave–pitch).
    let mut m_a = Matrix6::from_diagonal(&Vector6::new(4.0, 9.0, 14.0, 0.3, 0.5, 0.6));
    for &(i, j, v) in &[
        (1usize, 5usize, 0.7),
        (2, 4, -0.5),
        (0, 4, 0.2),
        (1, 3, 0.15),
    ] {
        m_a[(i, j)] = v;
        m_a[(j, i)] = v;
    }
    let params = BodyParams {
        mass: 25.0,
        r_g_frd: rg,
        m_rb: rigid_body_mass_matrix(25.0, &rg, &ig),
        m_a,
        d_linear: Matrix6::zeros(),
        d_quadratic: Matrix6::zeros(),
        cross_flow: None,
        restoring: Restoring::None,
        coriolis: Coriolis {
            rigid: true,
            added: true,
        },
        dofs: [true; 6],
        thrusters: vec![],
    };
    let init = InitialState {
        nu_b: Vector6::new(1.0, -0.5, 0.3, 0.8, -0.6, 1.1),
        ..Default::default()
    };
    let body = Body::new("free", BodyModel::new(params).unwrap(), init, Command::None).unwrap();
    let env = Env {
        gravity: 9.81,
        water: Some(undertow_core::Water {
            density: 1025.0,
            current: undertow_core::Current::Uniform(Vector3::zeros()),
        }),
    };
    SingleBody::new(body, env, 0)
}

fn drift(method: &Method) -> (f64, f64) {
    let mut sys = body();
    let (run, _) = simulate(&mut sys, method, 30.0, 0.5).unwrap();
    let model = sys.body.model();
    let energy = |y: &[f64]| model.kinetic_energy(&undertow_body::component::nu_frd(y), true);
    let e0 = energy(&run.states[0]);
    let worst = run
        .states
        .iter()
        .map(|y| (energy(y) - e0).abs() / e0)
        .fold(0.0, f64::max);
    // The motion is not trivial: the angular velocity turns in the body.
    let w_change = (Vector6::from_column_slice(&run.states.last().unwrap()[7..13])
        - Vector6::from_column_slice(&run.states[0][7..13]))
    .norm();
    (worst, w_change)
}

#[test]
fn kinetic_energy_with_added_mass_is_conserved_with_coriolis_on() {
    let (d5, change) = drift(&Method::Dopri5(Dopri5Settings::new(1e-11, 1e-12)));
    let (d4, _) = drift(&Method::Rk4 { h: 0.005 });
    println!("free body, 30 s: relative kinetic energy drift Dopri5(1e-11) {d5:.2e}, RK4(h = 5 ms) {d4:.2e}; |Δν| {change:.3}");
    assert!(change > 0.1, "the body should tumble");
    assert!(d5 < 1e-8, "{d5}");
    assert!(d4 < 1e-8, "{d4}");
}
