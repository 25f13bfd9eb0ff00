//! Every value of a scene is checked against its range, and cross-references are resolved.
//!
//! Cases edit the contract file `assets/scenes/spec_paper_5_1.ron`; lines refer to it.

use undertow_scene::load::{check, parse_unvalidated};
use undertow_scene::{parse, SceneError};

const SPEC: &str = include_str!("../../../assets/scenes/spec_paper_5_1.ron");

fn edited(edits: &[(&str, &str)]) -> String {
    let mut s = SPEC.to_string();
    for (from, to) in edits {
        assert!(
            s.contains(from),
            "the spec file no longer contains {from:?}"
        );
        s = s.replacen(from, to, 1);
    }
    s
}

fn first_error(edits: &[(&str, &str)]) -> SceneError {
    match parse(&edited(edits), "case.ron") {
        Ok(_) => panic!("edits {edits:?} should be rejected"),
        Err(e) => e,
    }
}

/// (edits, field, line, words the "expected" part must contain)
type Case = (
    &'static [(&'static str, &'static str)],
    &'static str,
    usize,
    &'static str,
);

const CASES: &[Case] = &[
    (&[("duration: 70.0", "duration: 0.0")], "duration", 6, "> 0"),
    (
        &[("duration: 70.0", "duration: NaN")],
        "duration",
        6,
        "finite",
    ),
    (&[("gravity: 9.81", "gravity: -9.81")], "gravity", 7, ">= 0"),
    (
        &[("density: 1024.0", "density: -1.0")],
        "water.density",
        9,
        ">= 0",
    ),
    (
        &[("Uniform((-1.0, 0.0, 0.0))", "Uniform((-1.0, inf, 0.0))")],
        "water.current[1]",
        10,
        "finite",
    ),
    (
        &[(
            "Uniform((-1.0, 0.0, 0.0))",
            "Profile([(-10.0, (0.0, 0.0, 0.0)), (-20.0, (1.0, 0.0, 0.0))])",
        )],
        "water.current[1][0]",
        10,
        "strictly increasing",
    ),
    (&[("rtol: 1e-3", "rtol: 1.0")], "solver.rtol", 12, "< 1"),
    (&[("atol: 1e-6", "atol: 0.0")], "solver.atol", 12, "> 0"),
    (
        &[("atol: 1e-6)", "atol: 1e-6, h_max: Some(-1.0))")],
        "solver.h_max",
        12,
        "> 0",
    ),
    (
        &[("Dopri5(rtol: 1e-3, atol: 1e-6)", "Rk4(h: 0.0)")],
        "solver.h",
        12,
        "> 0",
    ),
    (
        &[("Dopri5(rtol: 1e-3, atol: 1e-6)", "SymplecticEuler(h: 80.0)")],
        "solver.h",
        12,
        "<= duration",
    ),
    (&[("dt: 0.1", "dt: 100.0")], "output.dt", 13, "<= duration"),
    (&[("dt: 0.1", "dt: -0.1")], "output.dt", 13, "> 0"),
    (
        &[("name: \"fast\"", "name: \"root\"")],
        "points[1].name",
        17,
        "unique",
    ),
    (
        &[("name: \"root\"", "name: \"\"")],
        "points[0].name",
        15,
        "non-empty",
    ),
    (
        &[("name: \"fast\"", "name: \"fa st\"")],
        "points[1].name",
        17,
        "column",
    ),
    (
        &[("name: \"umbilical\"", "name: \"\"")],
        "tethers[0].name",
        33,
        "non-empty",
    ),
    (
        &[("(until: 10.0", "(until: 0.0")],
        "points[1].motion.segments[0].until",
        22,
        "> 0",
    ),
    (
        &[(
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ],",
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ], ramp: Some(0.0),",
        )],
        "points[1].motion.ramp",
        26,
        "> 0",
    ),
    (
        &[(
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ],",
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ], ramp: Some(inf),",
        )],
        "points[1].motion.ramp",
        26,
        "finite",
    ),
    (
        &[(
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ],",
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ], ramp: Some(12.0),",
        )],
        "points[1].motion.ramp",
        26,
        "at most 10.0 s: points[1].motion.segments[2] (35.0 to 45.0 s) is 10.0 s long, and the blends at its two ends would overlap",
    ),
    (
        &[(
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ],",
            "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ], ramp: Some(20.5),",
        )],
        "points[1].motion.ramp",
        26,
        "at most 20.0 s: points[1].motion.segments[0] ends at 10.0 s, and the blend there would start before t = 0",
    ),
    (
        &[("start: (0.0, 0.0, -50.0)", "start: (0.0, NaN, -50.0)")],
        "points[1].motion.start[1]",
        19,
        "finite",
    ),
    (
        &[("bodies: []", "bodies: [Body(name: \"rov\")]")],
        "bodies[0].model",
        30,
        "required field `model`",
    ),
    (
        &[(
            "Mount(at: \"root\")",
            "Mount(at: \"root\", offset: Some((1.0, 0.0, 0.0)))",
        )],
        "tethers[0].from.offset",
        34,
        "body axes",
    ),
    (
        &[("diameter: 0.01", "diameter: 0.0")],
        "tethers[0].diameter",
        38,
        "> 0",
    ),
    (
        &[("linear_density: 0.08042477", "linear_density: -0.1")],
        "tethers[0].linear_density",
        39,
        "> 0",
    ),
    (
        &[("normal: 1.0", "normal: -1.0")],
        "tethers[0].drag.normal",
        40,
        ">= 0",
    ),
    (
        &[("lateral: 0.0", "lateral: -0.5")],
        "tethers[0].drag.lateral",
        40,
        "0 (or leave it out)",
    ),
    (
        &[("added_mass: 1.0", "added_mass: -1.0")],
        "tethers[0].added_mass",
        41,
        ">= 0",
    ),
    (&[("t0: 0.1", "t0: 0.0")], "tethers[0].model.t0", 42, "> 0"),
    (
        &[("t1: 0.025", "t1: -0.025")],
        "tethers[0].model.t1",
        42,
        "> 0",
    ),
    (
        &[("k: 10000.0", "k: 0.0")],
        "tethers[0].model.ends.k",
        42,
        "> 0",
    ),
    (
        &[(
            "Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0))",
            "LumpedMass(stiffness: 0.0, damping: 0.0)",
        )],
        "tethers[0].model.stiffness",
        42,
        "> 0",
    ),
    (
        &[(
            "Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0))",
            "LumpedMass(stiffness: 4.0e5, damping: -1.0)",
        )],
        "tethers[0].model.damping",
        42,
        ">= 0",
    ),
    (
        &[("Polyline([(0.0, 0.0, 0.0), ", "Polyline([(0.0, 0.0, 1.0), ")],
        "tethers[0].initial_shape[0]",
        46,
        "`from` mount's start position",
    ),
    (
        &[(
            "(-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)",
            "(0.0, 0.0, -50.0)",
        )],
        "tethers[0].initial_shape",
        46,
        "initial_shape polyline is 50.0 m long, shorter than the tether's length 100.0 m",
    ),
    (
        &[(
            "[(0.0, 0.0, 0.0), (-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)]",
            "[(0.0, 0.0, 0.0)]",
        )],
        "tethers[0].initial_shape",
        46,
        "at least 2 vertices",
    ),
    (
        &[("(0.0, 0.0, -50.0)]", "(0.0, 0.0, -60.0)]")],
        "tethers[0].initial_shape",
        46,
        "`to` mount's start position",
    ),
    (
        &[
            (
                "Polyline([(0.0, 0.0, 0.0), (-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)])",
                "Straight",
            ),
            ("length: 100.0", "length: 40.0"),
        ],
        "tethers[0].initial_shape",
        46,
        "no farther apart than the tether's length 40.0 m",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [(from: 10.0, until: 35.0, rate: -0.5)], \
             min_length: Some(90.0))),",
        )],
        "tethers[0].winch.segments[0].rate",
        47,
        "released length >= min_length 90.0 m; by t = 35.0 s this one has hauled in to 87.5 m",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [(from: 0.0, until: 70.0, rate: -2.0)])),",
        )],
        "tethers[0].winch.segments[0].rate",
        47,
        "> 0 m (no min_length)",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [(from: 45.0, until: 70.0, rate: 0.5)])),",
        )],
        "tethers[0].winch.segments[0].rate",
        47,
        "the tether's length 100.0 m",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [(from: 10.0, until: 35.0, rate: -0.5)], \
             max_rate: Some(0.25))),",
        )],
        "tethers[0].winch.segments[0].rate",
        47,
        "max_rate",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [(from: 10.0, until: 35.0, rate: -0.5), \
             (from: 30.0, until: 40.0, rate: 0.5)])),",
        )],
        "tethers[0].winch.segments[1].from",
        47,
        "may not overlap",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [(from: 10.0, until: 10.0, rate: -0.5)])),",
        )],
        "tethers[0].winch.segments[0].until",
        47,
        "after the segment's start",
    ),
    (
        &[(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [], max_length: Some(50.0))),",
        )],
        "tethers[0].winch.max_length",
        47,
        "at least the tether's length",
    ),
    (
        &[
            ("to: Mount(at: \"fast\")", "to: Free"),
            ("winch: None,", "winch: Some(Winch(at: To, segments: [])),"),
            (
                "Polyline([(0.0, 0.0, 0.0), (-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)])",
                "Straight",
            ),
        ],
        "tethers[0].winch.at",
        47,
        "no drum",
    ),
    (
        &[(
            "current: Uniform((-1.0, 0.0, 0.0)),",
            "current: Uniform((-1.0, 0.0, 0.0)), free_surface: false, \
             waves: Some(Jonswap(hs: 2.5, tp: 9.0, direction: 0.0, components: 20, seed: 7)),",
        )],
        "water.free_surface",
        10,
        "waves need a surface",
    ),
];

#[test]
fn each_out_of_range_value_is_reported_on_its_field_and_line() {
    for (edits, field, line, words) in CASES {
        let e = first_error(edits);
        assert_eq!(
            (e.field.as_str(), e.line),
            (*field, *line),
            "edits {edits:?} gave: {e}"
        );
        assert!(e.expected.contains(words), "edits {edits:?} gave: {e}");
    }
}

#[test]
fn straight_shape_between_mounts_closer_than_the_length_is_accepted() {
    // The mounts start 50 m apart: a straight 100 m tether between them starts slack.
    let s = edited(&[(
        "Polyline([(0.0, 0.0, 0.0), (-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)])",
        "Straight",
    )]);
    let scene = parse(&s, "a.ron").unwrap();
    assert_eq!(
        scene.tethers[0].initial_shape,
        undertow_scene::InitialShape::Straight
    );
}

#[test]
fn all_problems_are_collected_in_file_order() {
    let source = edited(&[
        ("duration: 70.0", "duration: -1.0"),
        ("diameter: 0.01", "diameter: 0.0"),
        ("k: 10000.0", "k: -1.0"),
    ]);
    let scene = parse_unvalidated(&source, "case.ron").unwrap();
    let errors = check(&scene, &source, "case.ron");
    let fields: Vec<&str> = errors.iter().map(|e| e.field.as_str()).collect();
    assert_eq!(
        fields,
        ["duration", "tethers[0].diameter", "tethers[0].model.ends.k"]
    );
    let lines: Vec<usize> = errors.iter().map(|e| e.line).collect();
    assert_eq!(lines, [6, 38, 42]);
}

#[test]
fn vacuum_and_zero_density_are_both_accepted() {
    let none = edited(&[(
        "Some(Water(                  // None: vacuum (no buoyancy, drag or added mass)\n        density: 1024.0,\n        current: Uniform((-1.0, 0.0, 0.0)),\n    ))",
        "None",
    )]);
    assert!(parse(&none, "a.ron").unwrap().water.is_none());
    let zero = edited(&[("density: 1024.0", "density: 0.0")]);
    assert_eq!(parse(&zero, "a.ron").unwrap().water.unwrap().density, 0.0);
}

#[test]
fn duplicate_tether_names_are_rejected_on_the_second() {
    let start = SPEC.find("        Tether(").unwrap();
    let end = SPEC.find("    ],\n)").unwrap();
    let tether = &SPEC[start..end];
    let source = SPEC.replacen(tether, &format!("{tether}{tether}"), 1);
    let e = parse(&source, "case.ron").unwrap_err();
    // The copy starts on line 51, so its name is on line 52.
    assert_eq!(
        (e.field.as_str(), e.line, e.column),
        ("tethers[1].name", 52, 19),
        "{e}"
    );
    assert!(
        e.expected.contains("is already called \"umbilical\""),
        "{e}"
    );
}

#[test]
fn a_tether_named_like_a_point_is_refused_at_its_name() {
    // one namespace for points, bodies and tethers (docs/scene.md): the run's components are
    // looked up by name, so the builder could not take both
    let shared = SPEC.replacen("name: \"umbilical\"", "name: \"root\"", 1);
    let e = parse(&shared, "case.ron").unwrap_err();
    assert_eq!(e.field, "tethers[0].name", "{e}");
    assert!(
        e.line > 0 && e.expected.contains("a point, body or tether"),
        "{e}"
    );
}

#[test]
fn a_ramp_as_long_as_the_shortest_segment_is_accepted_and_built_and_none_by_default() {
    // the pause 35-45 s is 10 s: blends of 10 s centred on 35 and 45 s meet at 40 s
    let s = edited(&[(
        "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ],",
        "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ], ramp: Some(10.0),",
    )]);
    let scene = parse(&s, "a.ron").unwrap();
    let motion = scene.points[1].motion.motion();
    let undertow_scene::MotionSpec::Piecewise { ramp, .. } = &scene.points[1].motion else {
        panic!("the fast end is Piecewise");
    };
    assert_eq!(*ramp, Some(10.0));
    assert_eq!(
        motion.breakpoints(),
        vec![5.0, 15.0, 30.0, 40.0, 50.0, 65.0, 75.0]
    );
    // 1 m/s up from 10 s blended over 10 s: at the switch 1.5 |dv| / tau = 0.15 m/s^2
    assert!((motion.at(10.0).2.z - 0.15).abs() < 1e-15);
    // without the field: the steps (serde default), the switches the breakpoints
    let plain = parse(SPEC, "spec.ron").unwrap();
    let undertow_scene::MotionSpec::Piecewise { ramp, .. } = &plain.points[1].motion else {
        panic!("the fast end is Piecewise");
    };
    assert_eq!(*ramp, None);
    assert_eq!(
        plain.points[1].motion.motion().breakpoints(),
        vec![10.0, 35.0, 45.0, 70.0]
    );
}

#[test]
fn a_ramped_switch_counts_two_breakpoints_against_the_limit() {
    let limits = undertow_scene::Limits {
        max_breakpoints: 7,
        ..Default::default()
    };
    // four switches: 4 breakpoints as steps, 8 blend ends with a 1 s ramp
    assert!(undertow_scene::parse_with(SPEC, "spec.ron", &limits).is_ok());
    let ramped = edited(&[(
        "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ],",
        "(until: 70.0, velocity: (1.0, 0.0, 0.0)),\n                ], ramp: Some(1.0),",
    )]);
    let e = undertow_scene::parse_with(&ramped, "r.ron", &limits).unwrap_err();
    assert_eq!(e.field, "points[1].motion.segments", "{e}");
    assert!(e.to_string().contains("breakpoints"), "{e}");
}
