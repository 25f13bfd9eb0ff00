//! `solver: Auto` (issue 15): on each measured case it takes the scheme that was measured to
//! cost less (docs/performance.md, "solver: Auto"), and where a short window is cheap to run,
//! the chosen scheme takes fewer right-hand-side evaluations than the other one there.

mod common;

use undertow_graph::{Graph, Recorder};
use undertow_ode::{Dopri5Settings, Flow, ImplicitSettings, Method};

struct Nothing;
impl Recorder for Nothing {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], _row: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// A shipped scene with `edits` applied and its `solver` line replaced by `solver: Auto` at
/// the scene's own tolerances (rtol 1e-4 or 1e-3, atol 1e-6: those of the measurements).
fn auto_scene(scene: &str, edits: &[(&str, &str)]) -> undertow_scene::Simulation {
    let text = common::shipped_scene(scene, edits);
    let text: String = text
        .lines()
        .map(|l| match l.trim_start().strip_prefix("solver: Dopri5(") {
            Some(rest) => format!("    solver: Auto({rest}"),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        text.contains("solver: Auto("),
        "{scene}: a Dopri5 solver line"
    );
    let scene = undertow_scene::parse(&text, &format!("{scene}.ron")).expect("scene");
    undertow_scene::build(&scene).expect("build")
}

/// The RHS evaluations of a run of `sim` over `t_end` by `method`, the measure of cost here.
/// The implicit scheme's Jacobians are taken by differences (24 evaluations each for a tether's
/// augmented Jacobian): a closed-form one (the exact regulator's tether, `analytic.rs`) takes
/// one evaluation but about as much CPU as 22 more (docs/performance.md, issue 15), which the
/// count would not see.
fn rhs_evals(mut sim: undertow_scene::Simulation, method: &Method, t_end: f64) -> u64 {
    sim.graph.set_analytic_jacobian(false);
    let mut y = sim.graph.initial_state();
    let mut span = sim.span.clone();
    span.t_end = t_end;
    span.outputs.retain(|&t| t <= t_end);
    span.breakpoints.retain(|&t| t < t_end);
    undertow_graph::run(&mut sim.graph, method, &span, &mut y, &mut Nothing)
        .expect("run")
        .rhs_evals
}

/// Asserts Auto's choice on a case; with `window` (s), also that the chosen scheme takes
/// fewer evaluations there than the other one at the same tolerances.
fn check(scene: &str, edits: &[(&str, &str)], implicit: bool, window: Option<f64>) {
    let sim = auto_scene(scene, edits);
    let why = sim.solver_choice.clone().expect("a reason");
    eprintln!("{scene} {edits:?}: {why}");
    let (rtol, atol) = match &sim.method {
        Method::Implicit(s) => (s.rtol, s.atol),
        Method::Dopri5(s) => (s.rtol, s.atol),
        other => panic!("{scene}: Auto chose {other:?}"),
    };
    assert_eq!(
        matches!(sim.method, Method::Implicit(_)),
        implicit,
        "{scene} {edits:?}: {why}"
    );
    assert!(
        why.starts_with(if implicit { "esdirk32" } else { "dopri5" }),
        "{why}"
    );
    if let Some(t) = window {
        let ours = rhs_evals(auto_scene(scene, edits), &sim.method, t);
        let other = if implicit {
            Method::Dopri5(Dopri5Settings::new(rtol, atol))
        } else {
            Method::Implicit(ImplicitSettings::new(rtol, atol))
        };
        let theirs = rhs_evals(auto_scene(scene, edits), &other, t);
        eprintln!("  over {t} s: {ours} RHS evaluations, the other scheme {theirs}");
        assert!(ours < theirs, "{scene} {edits:?}: {ours} >= {theirs}");
    }
}

#[test]
fn auto_takes_the_implicit_scheme_for_the_constraint_ended_complex_with_a_fine_lift() {
    // measured over 10 s: implicit 185 steps, 7 500 RHS, 1.19 s; DOPRI5 7 234 steps, 46 172 RHS,
    // 15.31 s (docs/performance.md, "Bodies and tethers in one implicit solve")
    check(
        "vessel_cage_rov_constraint",
        &[("elements: 49,", "elements: 1001,")],
        true,
        Some(1.0),
    );
}

#[test]
fn auto_takes_the_implicit_scheme_for_the_constraint_ended_complex_from_201_lift_elements() {
    // 8.5 / 16.8 stability-bound steps per output step at 101 / 201 lift elements; measured
    // over 10 s: DOPRI5 2 966 / 6 500 RHS, implicit 4 402 / 4 539 (wall 0.28 / 0.99 s against
    // 0.31 / 0.56 s, loaded)
    check(
        "vessel_cage_rov_constraint",
        &[("elements: 49,", "elements: 101,")],
        false,
        Some(10.0),
    );
    check(
        "vessel_cage_rov_constraint",
        &[("elements: 49,", "elements: 201,")],
        true,
        Some(10.0),
    );
}

#[test]
fn auto_takes_the_explicit_scheme_for_the_constraint_ended_complex_as_shipped() {
    // measured over 60 s: DOPRI5 8 150 RHS, 1.045 G instructions; implicit 31 124, 3.599 G
    check("vessel_cage_rov_constraint", &[], false, Some(2.0));
    // one regulated end at the ROV, a slack tether: 0.6 and 1.5 steps per output step
    check("tethered_rov_constraint", &[], false, Some(10.0));
    check(
        "tethered_rov_constraint",
        &[("elements: 29,", "elements: 201,")],
        false,
        Some(10.0),
    );
}

#[test]
fn auto_takes_the_explicit_scheme_for_spring_ends_at_bodies_even_with_long_tethers() {
    // tethered_rov at N = 1001 (a slack tether): implicit 6x DOPRI5's CPU over 2 s;
    // vessel_cage_rov with a 1001-element lift: implicit 4.6x DOPRI5's steps
    check("tethered_rov", &[], false, Some(5.0));
    check(
        "tethered_rov",
        &[("elements: 29,", "elements: 1001,")],
        false,
        Some(0.2),
    );
    check(
        "vessel_cage_rov",
        &[("elements: 49,", "elements: 1001,")],
        false,
        None,
    );
}

#[test]
fn auto_keeps_the_explicit_scheme_for_lms_tethers_and_spring_ends_coupled_at_bodies() {
    // the block Jacobian covers both since helper cend16; Auto keeps the choice it made when
    // they fell back to the dense Jacobian. An LMS umbilical at the ROV (ratio 278.8 at 29
    // elements, 13 098 at 201): not calibrated (measured: the implicit scheme 11.6x cheaper
    // at 29 elements over 60 s, 7x dearer at 201 over the first 0.1 s), said so
    let lms = (
        "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),",
        "model: LumpedMass(stiffness: 2.0e5, damping: 500.0),",
    );
    for n in ["elements: 29,", "elements: 201,"] {
        let edits = [lms, ("elements: 29,", n)];
        check("tethered_rov", &edits, false, None);
        let why = auto_scene("tethered_rov", &edits).solver_choice.unwrap();
        assert!(why.contains("lumped-mass (LMS) tether at a body"), "{why}");
    }
    // a spring end and a regulated end coupled at the cage (the excursion's ends springs):
    // the spring-end rule
    let spring = (
        "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),\n            initial_shape: Polyline",
        "model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),\n            initial_shape: Polyline",
    );
    check("vessel_cage_rov_constraint", &[spring], false, None);
    let why = auto_scene("vessel_cage_rov_constraint", &[spring])
        .solver_choice
        .unwrap();
    assert!(why.contains("has a spring end at a body"), "{why}");
}

#[test]
fn auto_on_one_tether_between_points_follows_the_element_count() {
    // paper 5.1 (70 s, rtol 1e-3): DOPRI5 0.370 G instructions at N = 101 against the
    // implicit 0.471 G; at N = 1001 the implicit scheme 19.18 G against DOPRI5's 2.6x CPU
    check("paper_5_1", &[], false, None);
    check(
        "paper_5_1",
        &[("elements: 101,", "elements: 1001,")],
        true,
        None,
    );
}

#[test]
fn fastest_rate_of_an_undamped_oscillator_is_its_frequency() {
    // y'' = -w^2 y as a first-order system: eigenvalues +-i w, spectral radius w
    struct Osc(f64);
    impl undertow_ode::OdeSystem for Osc {
        fn dim(&self) -> usize {
            4
        }
        fn rhs(
            &mut self,
            _t: f64,
            y: &[f64],
            d: &mut [f64],
        ) -> Result<(), undertow_core::RhsError> {
            // two oscillators, w and w / 3: the faster one dominates
            d[0] = y[1];
            d[1] = -self.0 * self.0 * y[0];
            d[2] = y[3];
            d[3] = -self.0 * self.0 / 9.0 * y[2];
            Ok(())
        }
    }
    for w in [2.0, 150.0, 4000.0] {
        let rho = undertow_scene::fastest_rate(&mut Osc(w), 0.0, &[0.3, -0.1, 0.2, 0.5], 40)
            .expect("rate");
        assert!((rho / w - 1.0).abs() < 1e-3, "w {w}: rho {rho}");
    }
}

/// Both schemes on the block-layout cases around the threshold: Auto's reason, the RHS
/// evaluations and the wall time (loaded) over `AUTO_T` s (default 10), rtol 1e-4, atol 1e-6.
#[test]
#[ignore = "a measurement: see docs/performance.md, \"solver: Auto\""]
fn cost_of_the_cases_around_the_threshold() {
    let t_end: f64 = std::env::var("AUTO_T").map_or(10.0, |t| t.parse().unwrap());
    for (scene, a, b) in [
        (
            "vessel_cage_rov_constraint",
            "elements: 49,",
            "elements: 101,",
        ),
        (
            "vessel_cage_rov_constraint",
            "elements: 49,",
            "elements: 201,",
        ),
        (
            "vessel_cage_rov_constraint",
            "elements: 49,",
            "elements: 401,",
        ),
        ("tethered_rov_constraint", "elements: 29,", "elements: 29,"),
        ("tethered_rov_constraint", "elements: 29,", "elements: 201,"),
    ] {
        let e = [(a, b)];
        let sim = auto_scene(scene, &e);
        eprintln!("{scene} {b}: {}", sim.solver_choice.unwrap());
        for m in [
            Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6)),
            Method::Implicit(ImplicitSettings::new(1e-4, 1e-6)),
        ] {
            let t = std::time::Instant::now();
            let n = rhs_evals(auto_scene(scene, &e), &m, t_end);
            let name = if matches!(m, Method::Dopri5(_)) {
                "dopri5"
            } else {
                "implicit"
            };
            eprintln!(
                "  {name}: {n} RHS, {:.2} s wall (loaded)",
                t.elapsed().as_secs_f64()
            );
        }
    }
}
