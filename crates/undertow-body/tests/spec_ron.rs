//! The scene's `Body(...)` entries in RON: examples that parse and build, and errors.
use undertow_body::spec::{build, BodySpec};
use undertow_body::BodyError;
use undertow_core::Component;

/// Example specs (the scene files the lead may add as assets/scenes/body_*.ron).
pub const SUPPLY: &str = r#"Body(
    name: "supply",
    model: Preset("supply"),
    pose: (position: (0.0, 0.0, 0.0), orientation: (0.0, 0.0, 0.0)),
    command: Piecewise([
        (t: 0.0, values: [0.0, 0.0, 0.0, 0.0, 100.0, 100.0]),
        (t: 30.0, values: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0]),
    ]),
    waves: Some(Regular(amplitude: 1.0, omega: 0.6, direction: 3.141592653589793)),
)"#;
/// Otter USV with constant propeller speeds [rad/s].
pub const OTTER: &str = r#"Body(
    name: "otter",
    model: Preset("otter"),
    command: Constant([100.0, 80.0]),
)"#;
/// BlueROV2 Heavy at 20 m depth, driven by a desired body force (FLU) through allocation.
pub const BLUEROV2: &str = r#"Body(
    name: "rov",
    model: Preset("bluerov2_heavy"),
    pose: (position: (0.0, 0.0, -20.0), orientation: (0.0, 0.0, 1.5707963267948966)),
    velocity: (linear: (0.2, 0.0, 0.0)),
    command: Force([
        (t: 0.0, force: (30.0, 0.0, 0.0)),
        (t: 10.0, force: (0.0, 10.0, 5.0), moment: (0.0, 0.0, 1.0)),
    ]),
)"#;
/// A custom submerged body (FLU coefficients) with one thruster.
pub const CUSTOM: &str = r#"Body(
    name: "sled",
    model: Custom((
        mass: 100.0,
        center_of_gravity: (0.0, 0.0, -0.1),
        inertia: Diagonal((10.0, 20.0, 20.0)),
        added_mass: Diagonal((10.0, 80.0, 80.0, 1.0, 8.0, 8.0)),
        linear_damping: Diagonal((20.0, 60.0, 60.0, 5.0, 10.0, 10.0)),
        quadratic_damping: Diagonal((50.0, 200.0, 200.0, 5.0, 20.0, 20.0)),
        restoring: Submerged(volume: 0.0976, center_of_buoyancy: (0.0, 0.0, 0.05)),
        thrusters: [(name: "main", position: (-1.0, 0.0, 0.0), direction: (1.0, 0.0, 0.0),
                     k_forward: 200.0, k_reverse: 150.0, command_min: -1.0, command_max: 1.0,
                     time_constant: 0.2)],
    )),
    command: Constant([0.5]),
)"#;

#[test]
fn example_specs_parse_and_build() {
    for (text, n_thr, n_cols) in [
        (SUPPLY, 6, 18),
        (OTTER, 2, 14),
        (BLUEROV2, 8, 23),
        (CUSTOM, 1, 13),
    ] {
        let spec: BodySpec = ron::from_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let body = build(&spec).unwrap();
        assert_eq!(body.state_len(), 13 + n_thr);
        assert_eq!(body.columns().len(), n_cols);
        assert_eq!(&body.columns()[..3], ["x", "y", "z"]);
    }
}

#[test]
fn unknown_fields_are_rejected() {
    let text = r#"Body(name: "x", model: Preset("otter"), colour: "red")"#;
    let err = ron::from_str::<BodySpec>(text).unwrap_err().to_string();
    assert!(err.contains("colour"), "{err}");
}

#[test]
fn bad_values_name_the_body_and_the_field() {
    let spec: BodySpec = ron::from_str(r#"Body(name: "b", model: Preset("bluerov3"))"#).unwrap();
    let e = build(&spec).unwrap_err();
    assert!(
        matches!(&e, BodyError::Spec { body, field, .. } if body == "b" && field == "model"),
        "{e}"
    );
    assert!(e.to_string().contains("bluerov3"));
    let spec: BodySpec =
        ron::from_str(r#"Body(name: "o", model: Preset("otter"), command: Constant([1.0]))"#)
            .unwrap();
    let e = build(&spec).unwrap_err().to_string();
    assert!(
        e.contains("2 values expected (one per thruster), got 1"),
        "{e}"
    );
    let spec: BodySpec = ron::from_str(
        r#"Body(name: "o", model: Preset("otter"), waves: Some(Regular(amplitude: 1.0, omega: 0.6, direction: 0.0)))"#,
    )
    .unwrap();
    let e = build(&spec).unwrap_err().to_string();
    assert!(e.contains("RAO"), "{e}");
}

#[test]
fn custom_model_in_flu_equals_the_same_model_built_in_frd() {
    // The BlueROV2 numbers (diagonal, CG at the origin, CB above) given as a custom FLU model
    // must reproduce the preset's dynamics exactly, thrusters included (geometry mirrored).
    let p = undertow_body::presets::bluerov2_heavy();
    let thr: Vec<String> = p
        .thrusters
        .iter()
        .map(|t| {
            let (q, d) = (t.position_frd, t.direction_frd);
            format!(
                "(name: \"{}\", position: ({}, {}, {}), direction: ({}, {}, {}), k_forward: {}, k_reverse: {}, command_min: -1.0, command_max: 1.0, time_constant: {})",
                t.name, q.x, -q.y, -q.z, d.x, -d.y, -d.z, t.k_forward, t.k_reverse, t.time_constant
            )
        })
        .collect();
    let text = format!(
        r#"Body(name: "c", model: Custom((mass: 13.5, inertia: Diagonal((0.26, 0.23, 0.37)),
            added_mass: Diagonal((6.36, 7.12, 18.68, 0.189, 0.135, 0.222)),
            linear_damping: Diagonal((13.7, 0.0, 33.0, 0.0, 0.8, 0.0)),
            quadratic_damping: Diagonal((141.0, 217.0, 190.0, 1.19, 0.47, 1.5)),
            restoring: Submerged(volume: 0.0134, center_of_buoyancy: (0.0, 0.0, 0.01)),
            thrusters: [{}])),
            pose: (orientation: (0.2, -0.1, 0.7)), velocity: (linear: (0.3, -0.1, 0.2), angular: (0.1, 0.2, -0.3)),
            command: Constant([0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6, -0.7]))"#,
        thr.join(", ")
    );
    let custom = build(&ron::from_str(&text).unwrap()).unwrap();
    let preset_text = text.replace(
        &text[text.find("model:").unwrap()..text.find("pose:").unwrap()],
        r#"model: Preset("bluerov2_heavy"), "#,
    );
    let preset = build(&ron::from_str(&preset_text).unwrap()).unwrap();
    let env = undertow_core::Env {
        gravity: 9.81,
        water: Some(undertow_core::Water {
            density: 1025.0,
            current: undertow_core::Current::Uniform(nalgebra::Vector3::new(0.2, -0.1, 0.0)),
        }),
    };
    let mut y = vec![0.0; 21];
    custom.initial_state(&mut y);
    for (i, v) in y.iter_mut().enumerate().skip(13) {
        *v = 0.1 * i as f64 - 1.5;
    }
    let (mut d1, mut d2) = (vec![0.0; 21], vec![0.0; 21]);
    let mut ports = undertow_core::Ports::new(0);
    let (mut c, mut p) = (custom, preset);
    c.derivative(1.0, &env, &y, &mut ports, &mut d1).unwrap();
    p.derivative(1.0, &env, &y, &mut ports, &mut d2).unwrap();
    let diff = d1
        .iter()
        .zip(&d2)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-12, "{diff}\n{d1:?}\n{d2:?}");
}
