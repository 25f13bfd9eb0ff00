//! The extremes: N = 1, 2 and 10^4, a tether pulled taut, a tether going slack and taut again,
//! sharp bends (links below 60°), a fast winch, end stiffness from 1e3 to 1e8 N. Each either runs
//! with bounded error, checked against what the physics says it must be, or stops with a clear
//! message (naming the tether and the time); none may panic or return silently wrong numbers.

use nalgebra::Vector3;
use std::path::Path;

use undertow_bench::case::{run_case, variant, Limits, Probe, RunOutcome, Status};
use undertow_ode::{Dopri5Settings, Method};
use undertow_scene::{
    Ends, InitialShape, MotionSpec, Regulator, SceneFile, Slack, TetherModelSpec, VelocitySegment,
    WinchEnd, WinchSegment, WinchSpec,
};

fn paper() -> SceneFile {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    let mut s = undertow_scene::load(&p).expect("the paper scene loads");
    s.output.nodes = false;
    s.output.figures = undertow_scene::Figures::None;
    s
}

fn aceam(regulator: Regulator, ends: Ends, slack: Slack) -> TetherModelSpec {
    TetherModelSpec::Aceam {
        regulator,
        t0: 0.1,
        t1: 0.025,
        ends,
        slack,
    }
}

fn exact() -> TetherModelSpec {
    aceam(Regulator::Exact, Ends::Spring { k: 1e4 }, Slack::Rod)
}

fn lms(k: f64) -> TetherModelSpec {
    TetherModelSpec::LumpedMass {
        stiffness: k,
        damping: 0.0,
    }
}

fn dopri(rtol: f64) -> Method {
    Method::Dopri5(Dopri5Settings::new(rtol, rtol * 1e-3))
}

fn run(scene: &SceneFile, method: &Method) -> RunOutcome {
    run_case(
        scene,
        method,
        Probe::last_element(scene).expect("a tether"),
        Limits::STABILITY,
    )
    .expect("the case validates and builds")
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// A stopped run must say what happened, to which tether (or state entry) and when.
fn assert_clear_message(why: &str) {
    assert!(
        why.contains("t = ") && (why.contains("umbilical") || why.contains("length error")),
        "unclear failure message: {why}"
    );
}

/// Link length of the paper's tether with `n` elements between two mounts [m].
fn link(n: usize) -> f64 {
    100.0 / (n as f64 + 1.0)
}

/// The end links obey their spring law: the force on each mount is |k (l_end - l) / l| (the
/// paper's spring ends may push), or max(0, k (l_end - l) / l) for LMS links (they cannot).
/// Returns the largest deviation [N].
fn spring_law_residual(o: &RunOutcome, k: f64, l: f64, can_push: bool) -> f64 {
    let law = |le: f64| {
        let t = k * (le - l) / l;
        if can_push {
            t.abs()
        } else {
            t.max(0.0)
        }
    };
    o.trace
        .end_links
        .iter()
        .zip(o.trace.tension_from.iter().zip(&o.trace.tension_to))
        .map(|(e, (tf, tt))| (tf - law(e[0])).abs().max((tt - law(e[1])).abs()))
        .fold(0.0, f64::max)
}

/// With the interior links held by the regulator, the whole length error is the stretch of the
/// two end links: (L_a - L_r) / L_r = (l_from + l_to - 2 l) / L. Returns, at each output
/// instant, what is left: the interior links' own drift (relative to L).
fn interior_drift(o: &RunOutcome, l: f64) -> Vec<f64> {
    o.trace
        .length_error
        .iter()
        .zip(&o.trace.end_links)
        .map(|(le, e)| le - (e[0] + e[1] - 2.0 * l) / 100.0)
        .collect()
}

/// The deficit the exact regulator leaves in a link that starts `d0` [m] short: its reference
/// model (T0 = 0.1 s, T1 = 0.025 s, a double pole at -20 1/s) closes it as
/// d0 (1 + 20 t) exp(-20 t).
fn reference_recovery(d0: f64, t: f64) -> f64 {
    d0 * (1.0 + 20.0 * t) * (-20.0 * t).exp()
}

#[test]
fn one_and_two_elements_run_the_paper_scene_and_stretch_only_their_end_springs() {
    for n in [1, 2] {
        let s = variant(&paper(), &exact(), Some(n));
        // N = 2 starts 16.7 % short (see below): the grid's limit, not the map's 10 %
        let o = run_case(
            &s,
            &dopri(1e-6),
            Probe::last_element(&s).unwrap(),
            Limits::GRID,
        )
        .unwrap();
        assert_eq!(o.status, Status::Finished, "N = {n}");
        assert_eq!(o.trace.t.last().copied(), Some(70.0));
        // the mounts feel the springs (N = 1: both links are springs, no regulated link)
        let r = spring_law_residual(&o, 1e4, link(n), true);
        assert!(
            r < 1e-6,
            "N = {n}: end forces depart from the spring law by {r} N"
        );
        // N = 2: the regulated middle link starts as the chord across the triangle's 60° apex,
        // 33.3 m long with its halves: 16.7 m short. It closes as the reference model says;
        // N = 1 has no regulated link (its element sits on the apex).
        let d0 = if n == 2 { 100.0 / 6.0 } else { 0.0 };
        for (t, d) in o.trace.t.iter().zip(interior_drift(&o, link(n))) {
            let want = -reference_recovery(d0, *t) / 100.0;
            assert!(
                (d - want).abs() < 1e-8,
                "N = {n}, t = {t}: drift {d}, expected {want}"
            );
        }
        // the end springs carry the paper's loads (hundreds of N) over two long links
        let late: Vec<f64> = o.trace.length_error[20..].to_vec();
        let le = max_abs(&late);
        assert!(le > 1e-3 && le < 0.1, "N = {n}: max |length error| {le}");
    }
}

#[test]
fn one_element_lms_pulls_its_mounts_by_hookes_law_and_goes_slack() {
    // N = 1 LMS: two 50 m spring links. The current and the fast end's path leave one of them
    // slack at times (a chord shorter than its length: negative length error), which the 10 %
    // stability limit would call unstable: this run uses the grid's limit.
    let k = 4e5;
    let s = variant(&paper(), &lms(k), Some(1));
    let o = run_case(
        &s,
        &dopri(1e-6),
        Probe::last_element(&s).unwrap(),
        Limits::GRID,
    )
    .unwrap();
    assert_eq!(o.status, Status::Finished);
    let r = spring_law_residual(&o, k, link(1), false);
    assert!(r < 1e-6, "end forces depart from max(0, k strain) by {r} N");
    // stretched links are stretched by T / k only: the length error is never above it
    for (le, (tf, tt)) in o
        .trace
        .length_error
        .iter()
        .zip(o.trace.tension_from.iter().zip(&o.trace.tension_to))
    {
        assert!(*le <= (tf + tt) / (2.0 * k) + 1e-12, "{le} vs {tf} {tt}");
    }
}

#[test]
fn ten_thousand_elements_hold_their_length_over_a_short_span() {
    let n = 10_000;
    let l = link(n);
    let mut s = variant(&paper(), &exact(), Some(n));
    s.duration = 0.05;
    s.output.dt = 0.01;
    // rtol 1e-6: with atol 1e-9 m the 1 cm links are resolved (1e-3 leaves 1e-6 of drift)
    let o = run(&s, &dopri(1e-6));
    assert_eq!(o.status, Status::Finished, "{:?}", o.status);
    assert_eq!(o.trace.t.len(), 6);
    assert!(spring_law_residual(&o, 1e4, l, true) < 1e-6);
    // With 10^4 elements the triangle's apex falls mid-link: that link starts at half its
    // length (a 60° fold), the tether 5e-5 short. The regulator closes the gap as its reference
    // model says; every other interior link holds.
    for (t, d) in o.trace.t.iter().zip(interior_drift(&o, l)) {
        let want = -reference_recovery(0.5 * l, *t) / 100.0;
        assert!(
            (d - want).abs() < 1e-9,
            "t = {t}: interior drift {d}, the apex link's recovery predicts {want}"
        );
    }
    // LMS at N = 1e4: 40 k_acm on links of 1 cm; its stable step is ~1e-5 s
    let mut s = variant(&paper(), &lms(4e5), Some(n));
    s.duration = 0.005;
    s.output.dt = 0.001;
    let o = run(&s, &dopri(1e-3));
    assert_eq!(o.status, Status::Finished, "{:?}", o.status);
    assert!(spring_law_residual(&o, 4e5, l, false) < 1e-6);
    assert!(max_abs(&o.trace.length_error) < 1e-4);
}

/// A straight tether hanging from the root to a fast end exactly its length below (taut, every
/// link at its length), the end then pulled down at 1 m/s for 3 s: the tether cannot reach, so
/// it must stretch by the distance.
fn taut_scene(model: TetherModelSpec) -> SceneFile {
    let mut s = variant(&paper(), &model, None);
    s.duration = 3.0;
    s.output.dt = 0.05;
    s.points[1].motion = MotionSpec::Piecewise {
        start: Vector3::new(0.0, 0.0, -100.0),
        segments: vec![VelocitySegment {
            until: 3.0,
            velocity: Vector3::new(0.0, 0.0, -1.0),
        }],
        ramp: None,
    };
    s.tethers[0].initial_shape = InitialShape::Straight;
    s
}

#[test]
fn a_tether_pulled_taut_stretches_by_the_distance_or_stops_with_a_clear_message() {
    for (name, model) in [
        ("exact, spring ends", exact()),
        ("LMS 40 k_acm", lms(4e5)),
        (
            "exact, constraint ends",
            aceam(Regulator::Exact, Ends::Constraint, Slack::Rod),
        ),
    ] {
        let o = run(&taut_scene(model), &dopri(1e-4));
        eprintln!(
            "taut, {name}: {:?}, final length error {:?}, fast-end tension {:?} N",
            o.status,
            o.trace.length_error.last(),
            o.trace.tension_to.last()
        );
        match &o.status {
            Status::Finished => {
                // at 3 s the ends are 103 m apart: L_a >= 103 m, and the straight tether
                // takes no more than that
                let le = *o.trace.length_error.last().unwrap();
                let geometric = 103.0 / 100.0 - 1.0;
                assert!(
                    (le - geometric).abs() < 2e-3,
                    "{name}: length error {le}, the ends are {geometric} apart"
                );
                // and the tension is what stretching costs: T ~ k * strain of the springs
                let t = *o.trace.tension_to.last().unwrap();
                assert!(t.is_finite() && t > 1e3, "{name}: tension {t} N");
            }
            Status::Unstable(why) => {
                assert!(
                    matches!(
                        model,
                        TetherModelSpec::Aceam {
                            ends: Ends::Constraint,
                            ..
                        }
                    ),
                    "{name} stopped: {why}"
                );
                assert_clear_message(why);
            }
            Status::Budget => unreachable!("no budget"),
        }
    }
}

/// A heavy tether stretched straight across from the root to a fast end its length away; the
/// end runs towards the root at 5 m/s for 4 s (far faster than the tether sinks: it goes
/// slack), then back at 4.75 m/s to 99 m, and holds: the tether snaps taut again, sagging by
/// about 6 m.
fn slack_scene(model: TetherModelSpec) -> SceneFile {
    let mut s = variant(&paper(), &model, None);
    s.duration = 12.0;
    s.output.dt = 0.05;
    s.tethers[0].linear_density = 0.3; // sinks (net weight 2.2 N/m)
    s.points[1].motion = MotionSpec::Piecewise {
        start: Vector3::new(100.0, 0.0, 0.0),
        segments: vec![
            VelocitySegment {
                until: 4.0,
                velocity: Vector3::new(-5.0, 0.0, 0.0),
            },
            VelocitySegment {
                until: 8.0,
                velocity: Vector3::new(4.75, 0.0, 0.0),
            },
        ],
        ramp: None,
    };
    s.tethers[0].initial_shape = InitialShape::Straight;
    s.water.as_mut().unwrap().current = undertow_scene::Current::Uniform(Vector3::zeros());
    s
}

#[test]
fn a_tether_going_slack_and_taut_again_keeps_its_length_or_says_why_not() {
    for (name, model, bound) in [
        ("exact rod", exact(), 2e-3),
        (
            "exact rope",
            aceam(Regulator::Exact, Ends::Spring { k: 1e4 }, Slack::Rope),
            2e-3,
        ),
        ("LMS 40 k_acm", lms(4e5), 2e-3),
    ] {
        let o = run(&slack_scene(model), &dopri(1e-4));
        eprintln!(
            "slack and taut, {name}: {:?}, max |length error| {}, max tension {} N",
            o.status,
            max_abs(&o.trace.length_error),
            max_abs(&o.trace.tension_to)
        );
        match &o.status {
            Status::Finished => {
                // once taut again (after 8 s, the end back at 99 m), the tether is whole:
                // length error within the end springs' (or LMS links') stretch
                let late: Vec<f64> = o
                    .trace
                    .t
                    .iter()
                    .zip(&o.trace.length_error)
                    .filter(|(t, _)| **t >= 9.0)
                    .map(|(_, e)| *e)
                    .collect();
                assert!(!late.is_empty());
                let e = max_abs(&late);
                assert!(e < bound, "{name}: |length error| {e} after re-tensioning");
            }
            Status::Unstable(why) => {
                assert_clear_message(why);
                panic!("{name} stopped: {why}");
            }
            Status::Budget => unreachable!(),
        }
    }
}

/// A zigzag start: ten legs of ten links, each leg 20° from the horizontal and the next going
/// back, so that adjacent links meet at 40° at every fold (the folds sit on elements, so every
/// link starts at its length), then two links straight down to the fast end, which holds for
/// 4 s, then pulls down at 1 m/s.
fn zigzag_scene(model: TetherModelSpec) -> SceneFile {
    let mut s = variant(&paper(), &model, None);
    s.duration = 8.0;
    s.output.dt = 0.05;
    let l = 100.0 / 102.0;
    let theta = 20f64.to_radians();
    let mut verts = vec![[0.0, 0.0, 0.0]];
    for k in 0..10 {
        let p: [f64; 3] = *verts.last().unwrap();
        let dx = if k % 2 == 0 { -1.0 } else { 1.0 } * 10.0 * l * theta.cos();
        verts.push([p[0] + dx, 0.0, p[2] - 10.0 * l * theta.sin()]);
    }
    let p = *verts.last().unwrap();
    let end = [p[0], 0.0, p[2] - 2.0 * l];
    verts.push(end);
    s.tethers[0].initial_shape = InitialShape::Polyline(verts);
    s.points[1].motion = MotionSpec::Piecewise {
        start: end.into(),
        segments: vec![
            VelocitySegment {
                until: 4.0,
                velocity: Vector3::new(0.0, 0.0, 0.0),
            },
            VelocitySegment {
                until: 8.0,
                velocity: Vector3::new(0.0, 0.0, -1.0),
            },
        ],
        ramp: None,
    };
    s
}

#[test]
fn sharp_bends_below_60_degrees_hold_with_the_exact_regulator() {
    // the start shape really has links meeting below 60°
    let s = zigzag_scene(exact());
    let sim = undertow_scene::build(&s).unwrap();
    let y = sim.graph.initial_state();
    let pts: Vec<[f64; 3]> = y.chunks(6).map(|c| [c[0], c[1], c[2]]).collect();
    let min_angle = pts
        .windows(3)
        .map(|w| {
            let a: Vec<f64> = (0..3).map(|i| w[0][i] - w[1][i]).collect();
            let b: Vec<f64> = (0..3).map(|i| w[2][i] - w[1][i]).collect();
            let dot: f64 = (0..3).map(|i| a[i] * b[i]).sum();
            let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
            let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
            (dot / (na * nb)).acos().to_degrees()
        })
        .fold(180.0, f64::min);
    assert!(min_angle < 60.0, "sharpest bend {min_angle}°");

    let o = run(&s, &dopri(1e-4));
    assert_eq!(o.status, Status::Finished, "{:?}", o.status);
    // only the end springs stretch (the exact regulator needs no small angles)
    let d = max_abs(&interior_drift(&o, link(101)));
    assert!(d < 1e-5, "interior links drift at the folds by {d}");

    // the paper's axial regulator: it loses accuracy at such bends; it must still either
    // finish with a bounded (< 10 %) error or stop and say why
    let o = run(
        &zigzag_scene(aceam(Regulator::Axial, Ends::Spring { k: 1e4 }, Slack::Rod)),
        &dopri(1e-4),
    );
    eprintln!(
        "zigzag, axial regulator: {:?}, max |length error| {}",
        o.status,
        max_abs(&o.trace.length_error)
    );
    match &o.status {
        Status::Finished => assert!(max_abs(&o.trace.length_error) <= 0.1),
        Status::Unstable(why) => assert_clear_message(why),
        Status::Budget => unreachable!(),
    }
}

#[test]
fn a_fast_winch_hauls_in_and_pays_out_with_bounded_length_error() {
    // 5 m/s, ten times the paper's 5.2 rate: 30 m in over 6 s, then out again
    let mut s = variant(&paper(), &exact(), None);
    s.duration = 16.0;
    s.output.dt = 0.1;
    s.tethers[0].winch = Some(WinchSpec {
        at: WinchEnd::From,
        segments: vec![
            WinchSegment {
                from: 2.0,
                until: 8.0,
                rate: -5.0,
            },
            WinchSegment {
                from: 9.0,
                until: 15.0,
                rate: 5.0,
            },
        ],
        min_length: None,
        max_length: None,
        max_rate: None,
        max_accel: None,
        initial_length: None,
        coil_floor: None,
    });
    let hauling = |t: f64| (2.5..=8.0).contains(&t);
    let paying = |t: f64| (9.5..=15.0).contains(&t);

    // exact regulator (rod links): holds the length both ways; only the end springs stretch,
    // under the kN the drum needs to drag the tether in along its axis at 5 m/s
    let o = run_case(
        &s,
        &dopri(1e-4),
        Probe::last_element(&s).unwrap(),
        Limits::GRID,
    )
    .unwrap();
    assert_eq!(o.status, Status::Finished, "{:?}", o.status);
    let e = max_abs(&o.trace.length_error);
    assert!(e < 0.01, "exact: |length error| {e}");
    for (t, tf) in o.trace.t.iter().zip(&o.trace.tension_from) {
        if hauling(*t) {
            assert!(
                *tf > 1e3,
                "exact, t = {t}: hauling at 5 m/s takes only {tf} N"
            );
        }
    }

    // LMS (rope links): taut while hauled in, stretched by at most T / k; paid out faster than
    // the current pulls it, it piles up at the drum (slack: L_a < L_r, no root force).
    let k = 4e5;
    let mut s = s.clone();
    s.tethers[0].model = lms(k);
    let o = run_case(
        &s,
        &dopri(1e-4),
        Probe::last_element(&s).unwrap(),
        Limits::GRID,
    )
    .unwrap();
    assert_eq!(o.status, Status::Finished, "{:?}", o.status);
    let rows = o
        .trace
        .t
        .iter()
        .zip(&o.trace.length_error)
        .zip(&o.trace.tension_from);
    for ((t, le), tf) in rows {
        if hauling(*t) {
            assert!(
                *le > 0.0 && *le <= tf / k,
                "LMS, t = {t}: length error {le}, T/k = {}",
                tf / k
            );
        }
        if paying(*t) {
            assert!(
                *le < 0.0 && *tf < 1.0,
                "LMS, t = {t}: paid out but {le}, root {tf} N"
            );
        }
    }
}

#[test]
fn end_stiffness_from_1e3_to_1e8_n_stretches_only_the_end_links() {
    let mut base = paper();
    base.duration = 12.0; // the start, and the fast end's first velocity jump at 10 s
    let l = link(101);
    for k in [1e3, 1e4, 1e5, 1e6, 1e7, 1e8] {
        let s = variant(
            &base,
            &aceam(Regulator::Exact, Ends::Spring { k }, Slack::Rod),
            None,
        );
        let o = run(&s, &dopri(1e-5));
        assert_eq!(o.status, Status::Finished, "k = {k:e}: {:?}", o.status);
        let r = spring_law_residual(&o, k, l, true);
        assert!(r < 1e-6 * k.max(1e4), "k = {k:e}: spring law off by {r} N");
        let d = max_abs(&interior_drift(&o, l));
        assert!(d < 1e-5, "k = {k:e}: interior links drift by {d}");
    }
}

#[test]
fn lms_stiffness_from_1e3_to_1e8_n_runs_and_pulls_by_hookes_law() {
    let mut base = paper();
    base.duration = 12.0;
    let l = link(101);
    for k in [1e3, 1e4, 1e5, 1e6, 1e7, 1e8] {
        let s = variant(&base, &lms(k), None);
        let o = run(&s, &dopri(1e-3));
        match &o.status {
            Status::Finished => {
                let r = spring_law_residual(&o, k, l, false);
                assert!(r < 1e-6 * k.max(1e4), "k = {k:e}: spring law off by {r} N");
                // the stiffer the links, the closer the tether keeps its length
                let le = max_abs(&o.trace.length_error);
                assert!(le < 0.1, "k = {k:e}: |length error| {le}");
            }
            // soft links stretch beyond the 10 % the map allows: that must be the reason
            Status::Unstable(why) => {
                assert!(k <= 1e3 && why.contains("length error"), "k = {k:e}: {why}");
            }
            Status::Budget => unreachable!(),
        }
    }
}
