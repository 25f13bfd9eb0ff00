//! Winch control on the scenes: heave compensation with a perfect sensor keeps the cage still
//! (its heave amplitude at omega = 0.6 rad/s cut by >= 90 % against the same scene without the
//! controller); constant tension holds a drum's tension in a band; seeded sensor noise is
//! deterministic; a winch's commanded rate restored from a snapshot replays bit for bit.

use undertow_control::{from_scene, ControlLoop};
use undertow_sim::Simulator;

fn load(name: &str) -> undertow_scene::Simulation {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    undertow_scene::load_simulation(
        std::path::Path::new(&path),
        &undertow_scene::Limits::default(),
        false,
    )
    .unwrap()
}

/// Runs a scene (with or without its controllers) to `t_end`, sampling `sensor` every 0.1 s.
fn run(name: &str, controlled: bool, t_end: f64, sensor: &str) -> (Vec<(f64, f64)>, Simulator) {
    run_with(name, controlled, t_end, sensor, |_| {})
}

fn run_with(
    name: &str,
    controlled: bool,
    t_end: f64,
    sensor: &str,
    edit: impl Fn(&mut undertow_scene::Simulation),
) -> (Vec<(f64, f64)>, Simulator) {
    let mut scene = load(name);
    edit(&mut scene);
    let mut sim = Simulator::new(scene.graph, scene.method).unwrap();
    let id = sim.sensor_id(sensor).unwrap();
    let controllers = if controlled {
        from_scene(&scene.controllers, &sim).unwrap()
    } else {
        Vec::new()
    };
    let mut ctl = ControlLoop::new(controllers, 0.0).unwrap();
    let mut out = Vec::new();
    let n = (t_end / 0.1).round() as usize;
    for k in 1..=n {
        ctl.run_until(&mut sim, k as f64 * 0.1).unwrap();
        out.push((sim.t(), sim.sensor(id).unwrap()[0]));
    }
    (out, sim)
}

/// Half the peak-to-peak range over t >= `from`.
fn amplitude(samples: &[(f64, f64)], from: f64) -> f64 {
    let v = samples.iter().filter(|s| s.0 >= from).map(|s| s.1);
    let (lo, hi) = v.fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)));
    0.5 * (hi - lo)
}

#[test]
fn heave_compensation_cuts_the_cage_heave_at_0_6_rad_s_by_at_least_90_percent() {
    let t_end = 40.0;
    let (open, _) = run("heave_compensation", false, t_end, "cage.z");
    let (closed, sim) = run("heave_compensation", true, t_end, "cage.z");
    // two wave periods (2 pi / 0.6 = 10.5 s) after the start transient
    let from = t_end - 21.0;
    let (a_open, a_closed) = (amplitude(&open, from), amplitude(&closed, from));
    let cut = 1.0 - a_closed / a_open;
    println!(
        "cage heave amplitude: open {a_open:.4} m, compensated {a_closed:.4} m: cut {:.1} %; \
         RHS evaluations {}",
        100.0 * cut,
        sim.stats().rhs_evals
    );
    assert!(a_open > 0.3, "the vessel does not move the cage: {a_open}");
    assert!(cut >= 0.9, "{cut}");
}

#[test]
fn seeded_sensor_noise_gives_the_same_run_and_another_seed_another() {
    let (a, _) = run("rov_station_keeping", true, 3.0, "rov.x");
    let (b, _) = run("rov_station_keeping", true, 3.0, "rov.x");
    assert_eq!(a, b);
    // another seed: other noise, which reaches the commands and the motion
    let reseed = |s: &mut undertow_scene::Simulation| {
        if let undertow_scene::ControllerSpec::StationKeeping { sensors, .. } =
            &mut s.controllers[0].spec
        {
            sensors[0].seed = 8;
        }
    };
    let (c, _) = run_with("rov_station_keeping", true, 3.0, "rov.x", reseed);
    assert_ne!(a, c);
}

#[test]
fn a_restored_snapshot_replays_the_winch_commands_bit_for_bit() {
    let scene = load("heave_compensation");
    let mut sim = Simulator::new(scene.graph, scene.method).unwrap();
    let rate = sim.input("lift.winch_rate").unwrap();
    let paid = sim.sensor_id("lift.paid_out").unwrap();
    let step = |sim: &mut Simulator, k: usize| {
        sim.set_input(rate, &[0.3 * (0.7 * k as f64).sin()])
            .unwrap();
        sim.advance_to_landing(0.1 * (k + 1) as f64, undertow_sim::Landing::Exact)
            .unwrap();
    };
    for k in 0..20 {
        step(&mut sim, k);
    }
    let snap = sim.state();
    for k in 20..40 {
        step(&mut sim, k);
    }
    let first = (sim.y().to_vec(), sim.sensor(paid).unwrap()[0]);
    sim.set_state(&snap).unwrap();
    for k in 20..40 {
        step(&mut sim, k);
    }
    let again = (sim.y().to_vec(), sim.sensor(paid).unwrap()[0]);
    assert_eq!(first.1.to_bits(), again.1.to_bits());
    assert!(first
        .0
        .iter()
        .zip(&again.0)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    // the drum moved: 45 m released at the start
    assert!((first.1 - 45.0).abs() > 1e-3, "{}", first.1);
}

/// A tethered ROV pushing away from a deck winch that holds the tether's tension at the drum.
const CONSTANT_TENSION: &str = r#"Scene(
    name: "constant-tension", duration: 40.0, gravity: 9.81,
    water: Some(Water(density: 1000.0, current: Uniform((-0.3, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-4, atol: 1e-6),
    output: Output(dt: 0.1),
    points: [Point(name: "deck", motion: Fixed((0.0, 0.0, 0.0)))],
    bodies: [Body(
        name: "rov", model: Preset("bluerov2_heavy"),
        pose: (position: (0.2, 0.0, -20.2), orientation: (0.0, 0.0, 0.0)),
        command: Force([(t: 0.0, force: (40.0, 0.0, 0.0))]),
    )],
    tethers: [Tether(
        name: "umbilical", from: Mount(at: "deck"),
        to: Mount(at: "rov", offset: Some((-0.2, 0.0, 0.2))),
        length: 60.0, elements: 40, diameter: 0.008, linear_density: 0.0515,
        drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0), added_mass: 1.0,
        model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),
        initial_shape: Polyline([(0.0, 0.0, 0.0), (-11.18034, 0.0, -10.0), (0.0, 0.0, -20.0)]),
        winch: Some(Winch(at: From, segments: [], initial_length: Some(30.0),
                          max_rate: Some(1.0), max_accel: Some(1.0))),
    )],
    controllers: [ConstantTension(name: "ct", tether: "umbilical", period: 0.1,
                                  tension: SET, kp: KP, ki: KI, max_rate: 1.0,
                                  sensor: Some("umbilical.tension_from"))],
)"#;

/// The fast-end tension's range over 10-40 s, its mean and the released length at the end.
fn constant_tension(set: f64, kp: f64, ki: f64) -> ((f64, f64), f64, f64) {
    let src = CONSTANT_TENSION
        .replace("SET", &format!("{set:?}"))
        .replace("KP", &format!("{kp:?}"))
        .replace("KI", &format!("{ki:?}"));
    let file = undertow_scene::parse(&src, "constant_tension.ron").unwrap();
    let scene = undertow_scene::build(&file).unwrap();
    let mut sim = Simulator::new(scene.graph, scene.method).unwrap();
    let tension = sim.sensor_id("umbilical.tension_from").unwrap();
    let paid = sim.sensor_id("umbilical.paid_out").unwrap();
    let controllers = from_scene(&scene.controllers, &sim).unwrap();
    let mut ctl = ControlLoop::new(controllers, 0.0).unwrap();
    let (mut lo, mut hi, mut sum, mut n) = (f64::MAX, f64::MIN, 0.0, 0);
    for k in 1..=400 {
        let t = k as f64 * 0.1;
        ctl.run_until(&mut sim, t).unwrap();
        let v = sim.sensor(tension).unwrap()[0];
        if std::env::var("SHOW").is_ok() && k % 10 == 0 {
            println!("{t:.1} {v:.2} {:.3}", sim.sensor(paid).unwrap()[0]);
        }
        if t >= 10.0 {
            (lo, hi, sum, n) = (lo.min(v), hi.max(v), sum + v, n + 1);
        }
    }
    ((lo, hi), sum / n as f64, sim.sensor(paid).unwrap()[0])
}

#[test]
fn constant_tension_holds_the_mean_drum_tension_within_5_percent_and_its_range_within_60_percent() {
    let set = 5.0;
    let ((lo, hi), mean, released) = constant_tension(set, 0.05, 0.01);
    println!("tension over 10-40 s: {lo:.2} .. {hi:.2} N, mean {mean:.2} N (set {set} N); released {released:.2} m");
    // the mean is held within 5 %; the drum-end tension's own fluctuation (the end link's
    // spring against the tether's transverse motion, at 0.1 s sampling) stays within 60 % (measured -53 % .. +48 %)
    assert!((mean / set - 1.0).abs() < 0.05, "mean {mean}");
    assert!(lo > 0.4 * set && hi < 1.6 * set, "{lo} .. {hi}");
}
