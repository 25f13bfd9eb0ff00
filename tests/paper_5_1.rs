//! The paper's scenario 5.1 (constant length, docs/spec/paper_scenarios.md): what the exact
//! regulator must hold with constraint ends and with the paper's spring ends, and how much work
//! DOPRI5 does with the exact against the published (axial) regulator. Each scene is run once
//! per test binary and shared by the tests that read it.

mod common;

use std::sync::OnceLock;

use common::*;

/// l_link of Table 1: 100 m over N + 1 = 102 links.
const L_LINK: f64 = 100.0 / 102.0;
/// The end springs' gain k [N] (Table 1).
const K_END: f64 = 1e4;

fn spring() -> &'static Outcome {
    static R: OnceLock<Outcome> = OnceLock::new();
    R.get_or_init(|| run(load("paper_5_1.ron")))
}

fn constraint() -> &'static Outcome {
    static R: OnceLock<Outcome> = OnceLock::new();
    R.get_or_init(|| run(load("paper_5_1_constraint.ron")))
}

/// The constraint-end scene under the implicit scheme at DOPRI5's tolerances, run as `undertow
/// run` runs it.
fn constraint_implicit() -> &'static Outcome {
    static R: OnceLock<Outcome> = OnceLock::new();
    R.get_or_init(|| {
        let src = std::fs::read_to_string(scene_path("paper_5_1_constraint.ron")).unwrap();
        let dopri5 = "solver: Dopri5(rtol: 1e-3, atol: 1e-6),";
        assert!(src.contains(dopri5));
        // through the simulator's run loop (`undertow run`'s), one output interval at a time
        let mut sim = from_text(&src.replace(dopri5, "solver: Implicit(rtol: 1e-3, atol: 1e-6),"));
        let mut y = sim.graph.initial_state();
        let mut rows = Rows::default();
        let stats = undertow::sim::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rows)
            .unwrap_or_else(|f| panic!("{}: {f}", sim.name));
        Outcome {
            rows,
            stats,
            summaries: sim.graph.summaries(),
            y,
        }
    })
}

fn axial() -> &'static Outcome {
    static R: OnceLock<Outcome> = OnceLock::new();
    R.get_or_init(|| run(load("paper_5_1_axial.ron")))
}

#[test]
fn constraint_ends_hold_total_length_within_0_02_percent() {
    let r = constraint();
    let rows_max = max_abs(&r.rows.col("umbilical.length_error"));
    let steps_max = r.summary("umbilical", "max_abs_length_error");
    eprintln!(
        "5.1 Exact/Constraint: max |length error| {:.5} % over output rows, {:.5} % over \
         accepted steps (bound 0.02 %); {} steps, {} RHS evaluations",
        rows_max * 100.0,
        steps_max * 100.0,
        r.stats.accepted,
        r.stats.rhs_evals
    );
    assert_eq!(r.rows.rows.len(), 701, "one row every 0.1 s over 70 s");
    assert!(rows_max < 2e-4, "output rows: {rows_max}");
    assert!(steps_max < 2e-4, "accepted steps: {steps_max}");
}

/// The implicit scheme's steps reach 1.8 s in the smooth stretches, and the last one before a
/// jump of the fast end's velocity (35 s, 45 s) ends on it: the output rows inside that step
/// come from its interpolant, which must use the derivative on the left of the jump (the end
/// link's tension answers the interpolated end velocity by ~200 N per m/s). With the
/// derivative on the right the fast end's tension rose to 1018 N at 34.4 s (DOPRI5: 122 N).
#[test]
fn implicit_constraint_ends_tension_within_1_percent_of_dopri5_at_every_output_row() {
    let (imp, dp) = (constraint_implicit(), constraint());
    assert_eq!(imp.rows.rows.len(), dp.rows.rows.len());
    for end in ["umbilical.tension_from", "umbilical.tension_to"] {
        let (a, b) = (imp.rows.col(end), dp.rows.col(end));
        let t = dp.rows.col("t");
        let (k, rel) = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
            .enumerate()
            .fold((0, 0.0f64), |m, (k, r)| if r > m.1 { (k, r) } else { m });
        eprintln!(
            "5.1 Exact/Constraint, implicit against DOPRI5 (rtol 1e-3): {end} off by at most \
             {:.4} % at t = {:.1} s ({:.2} N against {:.2} N); {} steps",
            rel * 100.0,
            t[k],
            a[k],
            b[k],
            imp.stats.accepted
        );
        assert!(
            rel < 0.01,
            "{end} at t = {}: {} N against {} N",
            t[k],
            a[k],
            b[k]
        );
    }
}

#[test]
fn spring_ends_interior_links_hold_length_within_0_005_percent() {
    let r = spring();
    let errs = r.rows.col("umbilical.max_link_error");
    let worst = errs.iter().fold(0.0f64, |a, v| a.max(*v));
    let at = errs.iter().position(|v| *v == worst).unwrap();
    let t = r.rows.col("t")[at];
    eprintln!(
        "5.1 Exact/Spring: largest interior link error {:.6} % at t = {t:.1} s (bound 0.005 %); \
         summary over accepted steps {:.6} %",
        worst * 100.0,
        r.summary("umbilical", "max_link_error") * 100.0
    );
    for (k, e) in errs.iter().enumerate() {
        assert!(*e < 5e-5, "row {k}: interior link error {e}");
    }
}

/// L_a - L_r = (l_0 - l) + (l_N - l) + sum over the 100 interior links of (l_m - l), and the
/// proportional law gives l_0 - l = T_from l / k and l_N - l = T_to l / k (while the springs
/// pull). So the residual L_a - L_r - (T_from + T_to) l / k is the interior links' error, at most
/// 100 l max_m |l_m - l| / l at each row (the max_link_error column), below 100 l 5e-5 = 4.9 mm
/// overall. The initial triangle puts element 51 exactly on the apex (50 m = 51 l), so the
/// initial shape adds no offset of its own beyond what the interior links show.
#[test]
fn spring_ends_total_error_is_explained_by_end_spring_stretch() {
    let r = spring();
    let t = r.rows.col("t");
    let la = r.rows.col("umbilical.length");
    let lr = r.rows.col("umbilical.paid_out");
    let tf = r.rows.col("umbilical.tension_from");
    let tt = r.rows.col("umbilical.tension_to");
    let link = r.rows.col("umbilical.max_link_error");
    let (mut worst_resid, mut worst_ratio, mut worst_total) = (0.0f64, 0.0f64, 0.0f64);
    let mut at_total = 0;
    for k in 0..t.len() {
        let stretch = (tf[k] + tt[k]) * L_LINK / K_END;
        let total = la[k] - lr[k];
        let resid = total - stretch;
        let row_bound = 100.0 * L_LINK * link[k] + 1e-9;
        assert!(
            resid.abs() <= row_bound,
            "t = {}: L_a - L_r = {total:.3e} m, spring stretch {stretch:.3e} m, residual \
             {resid:.3e} m > 100 l max_link_error = {row_bound:.3e} m",
            t[k]
        );
        assert!(
            resid.abs() < 100.0 * L_LINK * 5e-5,
            "t = {}: residual {resid}",
            t[k]
        );
        worst_resid = worst_resid.max(resid.abs());
        worst_ratio = worst_ratio.max(resid.abs() / row_bound);
        if total.abs() > worst_total {
            worst_total = total.abs();
            at_total = k;
        }
    }
    let k = at_total;
    eprintln!(
        "5.1 Exact/Spring: largest |L_a - L_r| {:.4e} m ({:.4} % of L_r) at t = {:.1} s, of which \
         the end springs' stretch is {:.4e} m; largest |residual| over all rows {worst_resid:.3e} \
         m (bound 100 l 5e-5 = {:.3e} m; largest |residual| / per-row bound {worst_ratio:.3})",
        worst_total,
        worst_total / lr[k] * 100.0,
        t[k],
        (tf[k] + tt[k]) * L_LINK / K_END,
        100.0 * L_LINK * 5e-5
    );
}

#[test]
fn dopri5_paper_scene_needs_fewer_evaluations_with_exact_than_axial() {
    let e = spring().stats;
    let a = axial().stats;
    let ratio = e.rhs_evals as f64 / a.rhs_evals as f64;
    eprintln!(
        "5.1 DOPRI5 rtol 1e-3: Exact/Spring {} RHS evaluations ({} steps, {} rejected), \
         Axial/Spring {} ({} steps, {} rejected): ratio {ratio:.3} (bound 0.5); axial max \
         |length error| {:.3} %",
        e.rhs_evals,
        e.accepted,
        e.rejected,
        a.rhs_evals,
        a.accepted,
        a.rejected,
        axial().summary("umbilical", "max_abs_length_error") * 100.0
    );
    assert!(ratio < 0.5, "exact/axial evaluations {ratio}");
}
