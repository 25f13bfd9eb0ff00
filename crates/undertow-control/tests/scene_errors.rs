//! A controller's bad value or unknown id is refused naming the file, line and field, with the
//! entries the component does have.

fn scene(controller: &str) -> String {
    let path = format!(
        "{}/../../assets/scenes/rov_station_keeping.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let src = std::fs::read_to_string(path).unwrap();
    let start = src.find("    controllers: [").unwrap();
    format!(
        "{}    controllers: [\n{controller}\n    ],\n)\n",
        &src[..start]
    )
}

fn error_of(src: &str, name: &str) -> String {
    let path = std::env::temp_dir().join(format!("undertow-{}-{name}.ron", std::process::id()));
    std::fs::write(&path, src).unwrap();
    let e = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    let _ = std::fs::remove_file(&path);
    e
}

#[test]
fn an_unknown_body_is_refused_naming_line_field_and_the_entries_there_are() {
    let src = scene(
        "        HeadingAutopilot(name: \"hdg\", body: \"rob\", period: 0.1, heading: 0.5,\n                         kp: 20.0, kd: 10.0, n_max: 20.0),",
    );
    let line = src
        .lines()
        .position(|l| l.contains("body: \"rob\""))
        .unwrap()
        + 1;
    let e = error_of(&src, "body");
    assert!(e.contains(&format!(":{line}:")), "{e}");
    assert!(e.contains("controllers[0].body"), "{e}");
    assert!(e.contains("no sensor `rob.pose`"), "{e}");
}

#[test]
fn an_unknown_sensor_lists_the_components_sensors() {
    let src = scene(
        "        Pid(name: \"depth\", period: 0.1, sensor: \"rov.depth\", input: \"rov.force\",\n            input_channel: 2, setpoint: -20.0, kp: 10.0, u_min: -50.0, u_max: 50.0),",
    );
    let e = error_of(&src, "sensor");
    assert!(e.contains("controllers[0].sensor"), "{e}");
    assert!(e.contains("rov.pose") && e.contains("rov.z"), "{e}");
}

#[test]
fn a_zero_period_and_a_negative_noise_are_refused_with_their_fields() {
    let src = scene(
        "        HeadingAutopilot(name: \"hdg\", body: \"rov\", period: 0.0, heading: 0.5,\n            kp: 20.0, kd: 10.0, n_max: 20.0,\n            sensors: [SensorModel(id: \"rov.pose\", noise: [-1.0])]),",
    );
    let e = error_of(&src, "period");
    assert!(e.contains("controllers[0].period"), "{e}");
    let fixed = src.replace("period: 0.0", "period: 0.1");
    let e = error_of(&fixed, "noise");
    assert!(e.contains("controllers[0].sensors[0].noise[0]"), "{e}");
}

#[test]
fn a_heading_and_a_depth_autopilot_share_the_body_force_and_hold_their_axes() {
    let src = scene(
        "        HeadingAutopilot(name: \"hdg\", body: \"rov\", period: 0.1, heading: 0.5,\n            kp: 20.0, kd: 10.0, n_max: 20.0, omega_ref: Some(1.0)),\n        DepthAutopilot(name: \"dep\", body: \"rov\", period: 0.1, z: -18.0,\n            kp: 100.0, ki: 10.0, kd: 200.0, f_max: 60.0, omega_ref: Some(0.5)),",
    );
    let path = std::env::temp_dir().join(format!("undertow-{}-ap.ron", std::process::id()));
    std::fs::write(&path, &src).unwrap();
    let scene =
        undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false).unwrap();
    let _ = std::fs::remove_file(&path);
    let mut sim = undertow_sim::Simulator::new(scene.graph, scene.method).unwrap();
    let pose = sim.sensor_id("rov.pose").unwrap();
    let c = undertow_control::from_scene(&scene.controllers, &sim).unwrap();
    let mut ctl = undertow_control::ControlLoop::new(c, 0.0).unwrap();
    ctl.run_until(&mut sim, 30.0).unwrap();
    let p = sim.sensor(pose).unwrap();
    println!(
        "after 30 s: z = {:.4} m (set -18), heading {:.4} rad (set 0.5)",
        p[2], p[5]
    );
    assert!((p[2] + 18.0).abs() < 0.05, "z {}", p[2]);
    assert!((p[5] - 0.5).abs() < 0.02, "heading {}", p[5]);
}
