//! `Harmonic` point motions and `initial_shape: Equilibrium` load, validate and build from the
//! contract file edited in one place, and bad values are refused at their field.

use nalgebra::Vector3;
use undertow_scene::{build, parse, MotionSpec};

const SPEC: &str = include_str!("../../../assets/scenes/spec_paper_5_1.ron");

const PIECEWISE: &str = "motion: Piecewise(
                start: (0.0, 0.0, -50.0),";

const HARMONIC: &str = "motion: Harmonic(
                mean: (0.0, 0.0, -50.0),
                components: [(amplitude: (2.0, 0.0, 1.0), period: 12.0, phase: 0.5),
                             (amplitude: (0.0, 0.3, 0.0), period: 5.0)],
                ramp: Some(20.0),
                drift: [(until: 10.0, velocity: (0.1, 0.0, 0.0))],
            ), _old: Piecewise(
                start: (0.0, 0.0, -50.0),";

const POLYLINE: &str =
    "initial_shape: Polyline([(0.0, 0.0, 0.0), (-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)]),";

/// The spec file with the fast end moving harmonically (its old motion removed) and `shape`.
fn edited(shape: &str) -> String {
    let s = SPEC.replacen(PIECEWISE, HARMONIC, 1);
    // drop the old Piecewise (now under `_old`) up to the end of its segment list
    let a = s.find(", _old: Piecewise(").expect("edited");
    let b =
        a + s[a..].find("],\n            ),").expect("segments end") + "],\n            ),".len();
    let s = format!("{}{}", &s[..a], &s[b - 1..]);
    s.replacen(POLYLINE, shape, 1)
}

#[test]
fn harmonic_motion_and_equilibrium_shape_load_and_build() {
    let src = edited("initial_shape: Equilibrium,");
    let scene = parse(&src, "case.ron").unwrap_or_else(|e| panic!("{e}"));
    let m = &scene.points[1].motion;
    let MotionSpec::Harmonic {
        components, ramp, ..
    } = m
    else {
        panic!("{m:?}")
    };
    assert_eq!(
        (components.len(), components[1].phase, *ramp),
        (2, 0.0, Some(20.0))
    );
    // ramped: at the mean at t = 0; after the ramp the sum of the components plus the drift
    assert_eq!(m.start(), Vector3::new(0.0, 0.0, -50.0));
    let t = 25.0_f64;
    let w = |period: f64| 2.0 * std::f64::consts::PI / period;
    // the motion the simulator runs
    let p = m.motion().at(t).0;
    let expect = [
        1.0 + 2.0 * (w(12.0) * t + 0.5).sin(),
        0.3 * (w(5.0) * t).sin(),
        -50.0 + (w(12.0) * t + 0.5).sin(),
    ];
    for a in 0..3 {
        assert!((p[a] - expect[a]).abs() < 1e-12, "{p:?} vs {expect:?}");
    }
    let sim = build(&scene).unwrap_or_else(|e| panic!("{e}"));
    // the harmonic motion adds no breakpoint; its drift's switch at 10 s does
    assert!(sim.span.breakpoints.contains(&10.0));
}

#[test]
fn harmonic_period_must_be_positive() {
    let src = edited(POLYLINE).replacen("period: 5.0", "period: 0.0", 1);
    let e = parse(&src, "case.ron").unwrap_err();
    assert_eq!(e.field, "points[1].motion.components[1].period", "{e}");
}

#[test]
fn equilibrium_needs_the_whole_tether_released() {
    let src = SPEC
        .replacen(POLYLINE, "initial_shape: Equilibrium,", 1)
        .replacen(
            "winch: None,",
            "winch: Some(Winch(at: From, segments: [], initial_length: Some(60.0))),",
            1,
        );
    let e = parse(&src, "case.ron").unwrap_err();
    assert_eq!(e.field, "tethers[0].initial_shape", "{e}");
    assert!(e.to_string().contains("whole tether released"), "{e}");
}
