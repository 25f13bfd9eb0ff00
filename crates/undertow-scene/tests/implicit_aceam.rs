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
    let err = sim
        .graph
        .summaries()
        .into_iter()
        .find(|(name, _)| name == "umbilical")
        .and_then(|(_, s)| s.into_iter().find(|(k, _)| k == "max_abs_length_error"))
        .map(|(_, v)| v)
        .expect("length error");
    (rec, stats, err)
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
