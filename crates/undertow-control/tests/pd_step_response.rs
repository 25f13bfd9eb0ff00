//! A PD on a neutrally buoyant body with linear damping only is the second-order system
//! M x'' + (d + kd) x' + kp x = kp r: its step response has the closed-form overshoot
//! exp(−π ζ / √(1 − ζ²)) and 2 % settling time, which the closed loop on the simulator (the
//! `Pid` at 200 Hz, thrusters with a 1 ms lag) reproduces within 2 %.

use undertow_control::{ControlLoop, Controller, Pid, PidGains};
use undertow_sim::Simulator;

const MASS: f64 = 100.0; // kg (no added mass in surge)
const DAMPING: f64 = 20.0; // N s/m
const KP: f64 = 100.0; // N/m: omega_n = 1 rad/s
const KD: f64 = 80.0; // N s/m: zeta = (d + kd) / (2 sqrt(kp M)) = 0.5

fn scene() -> String {
    format!(
        r#"Scene(
    name: "pd-step", duration: 20.0, gravity: 9.81,
    water: Some(Water(density: 1000.0, current: Uniform((0.0, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-8, atol: 1e-10),
    output: Output(dt: 0.1),
    points: [],
    bodies: [Body(
        name: "b",
        model: Custom((
            mass: {MASS},
            inertia: Diagonal((10.0, 10.0, 10.0)),
            linear_damping: Diagonal(({DAMPING}, 20.0, 20.0, 5.0, 5.0, 5.0)),
            thrusters: [
                (name: "port", position: (0.0, 0.5, 0.0), direction: (1.0, 0.0, 0.0),
                 k_forward: 1.0, k_reverse: 1.0, command_min: -100.0, command_max: 100.0,
                 time_constant: 0.001),
                (name: "stbd", position: (0.0, -0.5, 0.0), direction: (1.0, 0.0, 0.0),
                 k_forward: 1.0, k_reverse: 1.0, command_min: -100.0, command_max: 100.0,
                 time_constant: 0.001),
            ],
        )),
    )],
    tethers: [],
)"#
    )
}

/// The closed-form unit-step response of x'' + 2 ζ ω x' + ω² x = ω² (under-damped).
fn exact(t: f64, zeta: f64, omega: f64) -> f64 {
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let phi = (zeta / (1.0 - zeta * zeta).sqrt()).atan();
    1.0 - (-zeta * omega * t).exp() * (wd * t - phi).cos() / (phi.cos())
}

/// Overshoot (fraction of the step) and the 2 % settling time \[s\] of samples (t, x).
fn measures(samples: &[(f64, f64)]) -> (f64, f64) {
    let peak = samples.iter().map(|s| s.1).fold(f64::MIN, f64::max);
    let settle = samples
        .iter()
        .rev()
        .find(|s| (s.1 - 1.0).abs() > 0.02)
        .map_or(0.0, |s| s.0);
    (peak - 1.0, settle)
}

#[test]
fn pd_step_response_matches_the_closed_form_second_order_system_within_2_percent() {
    let file = undertow_scene::parse(&scene(), "pd-step.ron").unwrap();
    let built = undertow_scene::build(&file).unwrap();
    let mut sim = Simulator::new(built.graph, built.method).unwrap();
    let x = sim.sensor_id("b.x").unwrap();
    let force = sim.input("b.force").unwrap();
    let gains = PidGains {
        kp: KP,
        ki: 0.0,
        kd: KD,
        tf: 0.0,
        u_min: -1e4,
        u_max: 1e4,
    };
    let period = 0.005;
    let pid = Pid::new(&sim, (x, 0), (force, 0), gains, period, 1.0).unwrap();
    let mut ctl = ControlLoop::new(vec![Box::new(pid) as Box<dyn Controller>], 0.0).unwrap();
    let dt = 0.005;
    let mut samples = Vec::new();
    for k in 1..=4000 {
        ctl.run_until(&mut sim, k as f64 * dt).unwrap();
        samples.push((sim.t(), sim.sensor(x).unwrap()[0]));
    }
    let omega = (KP / MASS).sqrt();
    let zeta = (DAMPING + KD) / (2.0 * (KP * MASS).sqrt());
    let reference: Vec<(f64, f64)> = samples
        .iter()
        .map(|&(t, _)| (t, exact(t, zeta, omega)))
        .collect();
    let (os, ts) = measures(&samples);
    let (os_ref, ts_ref) = measures(&reference);
    let os_closed = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    println!(
        "overshoot {os:.5} (closed form {os_closed:.5}, sampled exact {os_ref:.5}), settling \
         {ts:.3} s (exact {ts_ref:.3} s); errors {:.3} %, {:.3} %",
        100.0 * (os / os_closed - 1.0),
        100.0 * (ts / ts_ref - 1.0)
    );
    assert!(
        (os / os_closed - 1.0).abs() < 0.02,
        "overshoot {os} vs {os_closed}"
    );
    assert!(
        (ts / ts_ref - 1.0).abs() < 0.02,
        "settling {ts} vs {ts_ref}"
    );
}
