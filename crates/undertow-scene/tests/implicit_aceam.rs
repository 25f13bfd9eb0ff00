//! The implicit scheme on the exact regulator (issue 15): the ESDIRK with the tether's
//! augmented Jacobian (the link tensions as unknowns, banded) reproduces the paper's scene 5.1
//! as the converged explicit reference does.

use std::path::Path;

use undertow_graph::{Graph, Recorder};
use undertow_ode::{Dopri5Settings, Flow, ImplicitSettings, Method, NewtonIteration, Stats};

/// The two end tensions at every output instant.
#[derive(Default)]
struct Tensions {
    cols: Option<(usize, usize)>,
    rows: Vec<(f64, f64, f64)>,
}

impl Recorder for Tensions {
    fn row(&mut self, graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        let (a, b) = *self.cols.get_or_insert_with(|| {
            let c = graph.columns();
            let at = |n: &str| c.iter().position(|s| s == n).expect("column");
            (at("umbilical.tension_from"), at("umbilical.tension_to"))
        });
        self.rows.push((t, row[a], row[b]));
        Flow::Continue
    }
}

/// Runs the paper's scene 5.1 with `method`: its end tensions, statistics and largest length
/// error.
fn paper_5_1(method: Method) -> (Tensions, Stats, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    let mut sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("paper scene");
    let mut y = sim.graph.initial_state();
    let mut rec = Tensions::default();
    let stats =
        undertow_graph::run(&mut sim.graph, &method, &sim.span, &mut y, &mut rec).expect("the run");
    let err = length_error(&sim.graph);
    (rec, stats, err)
}

/// The umbilical's largest |L - L0| / L0 over the run, from the graph's summary.
fn length_error(graph: &undertow_graph::Graph) -> f64 {
    graph
        .summaries()
        .into_iter()
        .find(|(name, _)| name == "umbilical")
        .and_then(|(_, s)| s.into_iter().find(|(k, _)| k == "max_abs_length_error"))
        .map(|(_, v)| v)
        .expect("length error")
}

fn at(rows: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    let r = rows
        .iter()
        .find(|r| (r.0 - t).abs() < 1e-9)
        .expect("output instant");
    (r.1, r.2)
}

#[test]
fn paper_5_1_implicit_end_tensions_match_the_converged_reference() {
    end_tensions_match_the_converged_reference(NewtonIteration::Simplified);
}

#[test]
fn paper_5_1_implicit_with_anderson_steps_end_tensions_match_the_converged_reference() {
    end_tensions_match_the_converged_reference(NewtonIteration::Anderson);
}

#[test]
fn paper_5_1_implicit_with_refreshed_jacobians_end_tensions_match_the_converged_reference() {
    end_tensions_match_the_converged_reference(NewtonIteration::Refreshed);
}

#[test]
fn paper_5_1_implicit_with_the_jacobian_at_the_first_predictor_end_tensions_match_the_converged_reference(
) {
    end_tensions_match_the_converged_reference(NewtonIteration::PredictedOnce);
}

fn end_tensions_match_the_converged_reference(newton: NewtonIteration) {
    let (reference, ..) = paper_5_1(Method::Dopri5(Dopri5Settings::new(1e-10, 1e-13)));
    let (_, explicit, explicit_err) = paper_5_1(Method::Dopri5(Dopri5Settings::new(1e-3, 1e-6)));
    let (implicit, stats, err) = paper_5_1(Method::Implicit(ImplicitSettings {
        newton,
        ..ImplicitSettings::new(1e-4, 1e-7)
    }));
    eprintln!(
        "implicit ({newton:?}) rtol 1e-4: {} steps ({} rejected), {} RHS evaluations, {} Jacobians, {} \
         factorizations; max |length error| {err:.4e} (explicit rtol 1e-3: {explicit_err:.4e}, \
         {} steps, {} evaluations)",
        stats.accepted,
        stats.rejected,
        stats.rhs_evals,
        stats.jacobian_evals,
        stats.factorizations,
        explicit.accepted,
        explicit.rhs_evals
    );
    for t in [9.9, 34.9, 69.9] {
        let (rf, rt) = at(&reference.rows, t);
        let (f, to) = at(&implicit.rows, t);
        let (ef, et) = ((f - rf) / rf, (to - rt) / rt);
        eprintln!("t = {t}: tension_from {f:.6} vs {rf:.6} ({ef:+.2e}), tension_to {to:.6} vs {rt:.6} ({et:+.2e})");
        assert!(
            ef.abs() < 1e-3 && et.abs() < 1e-3,
            "t = {t}: {ef:e}, {et:e}"
        );
    }
    // the length error is the end springs' stretch, the same in both runs
    assert!(
        err <= explicit_err * 1.01,
        "{err} against the explicit run's {explicit_err}"
    );
}

#[test]
fn paper_5_1_implicit_with_jacobians_at_the_predictors_end_tensions_match_the_converged_reference()
{
    end_tensions_match_the_converged_reference(NewtonIteration::Predicted);
}

/// Paper scene 5.1 in smooth motion (the solved shape at rest as start, each switch of the
/// fast mount ramped over 1 s) with `elements` elements, implicit at rtol 1e-3, atol 1e-6, over
/// its 70 s: the statistics and the largest length error.
fn smooth_paper_5_1(elements: usize, newton: NewtonIteration) -> (Stats, f64) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    let mut text = std::fs::read_to_string(&src).unwrap();
    let solver = format!("solver: Implicit(rtol: 1e-3, atol: 1e-6, newton: {newton:?}),");
    for (a, b) in [
        ("elements: 101,", format!("elements: {elements},")),
        ("solver: Dopri5(rtol: 1e-3, atol: 1e-6),", solver),
        (
            "initial_shape: Polyline([(0.0, 0.0, 0.0), (-43.30127, 0.0, -25.0), (0.0, 0.0, -50.0)]),",
            "initial_shape: Equilibrium,".to_string(),
        ),
        ("\n                ],\n", "\n                ], ramp: Some(1.0),\n".to_string()),
        ("nodes: true", "nodes: false".to_string()),
        (
            "figures: Paper(figure: 5, bound: Some(0.0003))",
            "figures: None".to_string(),
        ),
    ] {
        assert_eq!(text.matches(a).count(), 1, "{a}");
        text = text.replace(a, &b);
    }
    let path = std::env::temp_dir().join(format!(
        "implicit_aceam_smooth_{elements}_{newton:?}_{}.ron",
        std::process::id()
    ));
    std::fs::write(&path, text).unwrap();
    let mut sim = undertow_scene::load_simulation(&path, &undertow_scene::Limits::default(), false)
        .expect("smooth scene");
    std::fs::remove_file(&path).ok();
    let mut y = sim.graph.initial_state();
    let method = sim.method.clone();
    let stats = undertow_graph::run(
        &mut sim.graph,
        &method,
        &sim.span,
        &mut y,
        &mut Tensions::default(),
    )
    .expect("the run");
    let err = length_error(&sim.graph);
    (stats, err)
}

/// Issue 15's target on smooth motion: with the Jacobian at each stage's predictor the steps
/// do not grow with the element count (N = 1001 within 1.25x N = 101's accepted steps; 242
/// against 235 when written; the Jacobian at the first iterate, `Refreshed`, took 321 against
/// 221 before k_1 stayed FSAL, 272 against 222 after, and `Simplified` 927 against 218), and
/// the length error stays the end springs' (within 1 % of `Refreshed`'s).
#[test]
fn jacobians_at_the_predictors_keep_the_steps_of_a_smooth_paper_5_1_independent_of_n() {
    let (coarse, _) = smooth_paper_5_1(101, NewtonIteration::Predicted);
    let (fine, err) = smooth_paper_5_1(1001, NewtonIteration::Predicted);
    let (_, err_refreshed) = smooth_paper_5_1(1001, NewtonIteration::Refreshed);
    eprintln!(
        "Predicted: N = 101 {} steps ({} rejected, {} Newton failures), N = 1001 {} ({}, {}); \
         length error {err:.4e} (Refreshed {err_refreshed:.4e})",
        coarse.accepted,
        coarse.rejected,
        coarse.newton_failures,
        fine.accepted,
        fine.rejected,
        fine.newton_failures
    );
    assert!(
        fine.accepted as f64 <= 1.25 * coarse.accepted as f64,
        "{} steps at N = 1001 against {} at N = 101",
        fine.accepted,
        coarse.accepted
    );
    assert!(err <= 1.01 * err_refreshed, "{err} against {err_refreshed}");
}

/// The Jacobian at the first implicit stage's predictor only (`PredictedOnce`): the smooth
/// paper 5.1's steps stay independent of N as with `Predicted` (N = 1001 within 1.25x
/// N = 101's; 243 against 235 when written) with at most 0.65x `Predicted`'s Jacobians at
/// N = 1001 (313 against 568 when written).
#[test]
fn one_jacobian_per_step_at_the_first_predictor_keeps_smooth_steps_independent_of_n() {
    let (coarse, _) = smooth_paper_5_1(101, NewtonIteration::PredictedOnce);
    let (fine, _) = smooth_paper_5_1(1001, NewtonIteration::PredictedOnce);
    let (every, _) = smooth_paper_5_1(1001, NewtonIteration::Predicted);
    eprintln!(
        "PredictedOnce: N = 101 {} steps, N = 1001 {} steps, {} Jacobians (Predicted: {})",
        coarse.accepted, fine.accepted, fine.jacobian_evals, every.jacobian_evals
    );
    assert!(
        fine.accepted as f64 <= 1.25 * coarse.accepted as f64,
        "{} steps at N = 1001 against {} at N = 101",
        fine.accepted,
        coarse.accepted
    );
    assert!(
        fine.jacobian_evals as f64 <= 0.65 * every.jacobian_evals as f64,
        "{} Jacobians against Predicted's {}",
        fine.jacobian_evals,
        every.jacobian_evals
    );
}

/// Simplified Newton, whose step-start Jacobians used to overwrite k_1 with f(y0): k_1 now stays
/// the last stage's derivative from its stage equation, and the smooth paper 5.1 at N = 1001
/// takes 576 steps instead of 927 (bound 700).
#[test]
fn a_step_start_jacobian_keeps_the_fsal_stage_derivative_and_newton_fails_less_at_n_1001() {
    let (stats, _) = smooth_paper_5_1(1001, NewtonIteration::Simplified);
    eprintln!(
        "Simplified, N = 1001: {} steps ({} rejected, {} Newton failures)",
        stats.accepted, stats.rejected, stats.newton_failures
    );
    assert!(stats.accepted <= 700, "{} steps", stats.accepted);
}
