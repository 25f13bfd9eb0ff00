//! Rigid bodies in scenes: tethers ending on bodies, the two-link complex, every scene file.
mod common;

use common::{load, max_abs, run, Outcome};

/// Loads a scene file with its duration cut to `duration` [s].
fn load_for(file: &str, duration: f64) -> undertow::scene::Simulation {
    let path = common::scene_path(file);
    let mut scene = undertow::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    scene.duration = duration;
    scene.output.dt = scene.output.dt.min(duration);
    undertow::scene::build(&scene).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn every_scene_file_builds_and_runs_its_first_second() {
    let dir = common::scene_path("");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("assets/scenes") {
        let p = entry.expect("entry").path();
        if p.extension().and_then(|e| e.to_str()) != Some("ron") {
            continue;
        }
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let out = run(load_for(&name, 1.0));
        assert!(out.stats.accepted > 0, "{name}");
        for row in &out.rows.rows {
            assert!(
                row.iter().all(|v| v.is_finite()),
                "{name}: non-finite output"
            );
        }
        n += 1;
    }
    assert!(n >= 10, "only {n} scene files");
}

#[test]
fn constraint_end_on_a_rigid_body_holds_length_and_agrees_with_spring_end() {
    let spring = run(load_for("tethered_rov.ron", 20.0));
    let constraint = run(load_for("tethered_rov_constraint.ron", 20.0));
    let e_c = max_abs(&constraint.rows.col("umbilical.length_error"));
    let e_s = max_abs(&spring.rows.col("umbilical.length_error"));
    let (xs, xc) = (spring.rows.col("rov.x"), constraint.rows.col("rov.x"));
    let (zs, zc) = (spring.rows.col("rov.z"), constraint.rows.col("rov.z"));
    let dx = xs
        .iter()
        .zip(&xc)
        .chain(zs.iter().zip(&zc))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "length error: constraint {e_c:.3e}, spring {e_s:.3e}; ROV position difference {dx:.3e} m; \
         evaluations: constraint {}, spring {}",
        constraint.stats.rhs_evals, spring.stats.rhs_evals
    );
    assert!(e_c < 1e-6, "constraint-ended tether length error {e_c}");
    // the spring end stretches by T l / k: a few 1e-5 of the length
    assert!(e_s < 1e-4, "spring-ended tether length error {e_s}");
    // the same physics: the ROV paths agree to the end spring's stretch
    assert!(dx < 1e-3, "ROV paths differ by {dx} m");
    // holding the end by the regulator removes the stiff spring from the step size
    assert!(constraint.stats.rhs_evals * 2 < spring.stats.rhs_evals);
}

#[test]
fn vessel_cage_rov_complex_runs_with_bounded_length_errors() {
    let out = run(load("vessel_cage_rov.ron"));
    let lift = max_abs(&out.rows.col("lift.length_error"));
    let excursion = max_abs(&out.rows.col("excursion.length_error"));
    let heave = max_abs(&out.rows.col("vessel.z"));
    let cage_z = out.rows.col("cage.z");
    eprintln!(
        "lift {lift:.3e}, excursion {excursion:.3e}, vessel heave {heave:.3} m, cage z {:.2}..{:.2} m",
        cage_z.iter().cloned().fold(f64::INFINITY, f64::min),
        cage_z.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    );
    // the vessel heaves with the RAO amplitude of a 1 m head sea at 0.6 rad/s (0.77 m)
    assert!((heave - 0.7718).abs() < 0.02, "heave {heave}");
    // the cage follows the vessel on the lift umbilical: it stays near its 100 m depth
    assert!(cage_z.iter().all(|z| (-102.0..-99.0).contains(z)));
    // the lift umbilical's end springs (k = 1e6 N) stretch by T l / k under the cage's ~4 kN
    assert!(lift < 2e-3, "lift length error {lift}");
    assert!(excursion < 5e-4, "excursion length error {excursion}");
}

/// Largest value of a column over the rows with t > `after`.
fn max_after(out: &Outcome, col: &str, after: f64) -> f64 {
    let t = out.rows.col("t");
    let v = out.rows.col(col);
    t.iter()
        .zip(&v)
        .filter(|(t, _)| **t > after)
        .fold(0.0f64, |a, (_, v)| a.max(v.abs()))
}

/// Vessel -> cage -> ROV with constraint ends on both tethers: the lift's lower end link and
/// the excursion's upper one meet at the cage. Each tether's solve includes the cage's response
/// to its own end force; the graph solves the two ends together through the cage's mass, so
/// that every link keeps its length as a single constraint-ended tether on a body does.
#[test]
fn constraint_ended_tethers_at_one_body_are_solved_together_through_it() {
    let sim = load("vessel_cage_rov_constraint.ron");
    assert!(sim.graph.has_body_coupling());
    let on = run(sim);
    let mut sim = load("vessel_cage_rov_constraint.ron");
    sim.graph.set_body_coupling(false);
    let off = run(sim);
    // after the start (the straight lift is 1.5e-3 short of its length at t = 0)
    let link = |o: &Outcome, t: &str| max_after(o, &format!("{t}.max_link_error"), 2.0);
    let (lift_on, exc_on) = (link(&on, "lift"), link(&on, "excursion"));
    let (lift_off, exc_off) = (link(&off, "lift"), link(&off, "excursion"));
    let cage_dz = on
        .rows
        .col("cage.z")
        .iter()
        .zip(off.rows.col("cage.z"))
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    eprintln!(
        "vessel-cage-rov, constraint ends, t > 2 s: largest link error lift {lift_on:.2e} / \
         excursion {exc_on:.2e} coupled through the cage, {lift_off:.2e} / {exc_off:.2e} \
         uncoupled; cage depth differs by {cage_dz:.3e} m; {} / {} RHS evaluations",
        on.stats.rhs_evals, off.stats.rhs_evals
    );
    // what is left coupled is the integration error at rtol 1e-4 (a single constraint-ended
    // tether on a body: below 1e-6); uncoupled, the excursion's end link at the cage drifts
    // by the cage's response to the lift's force, which its solve does not see
    assert!(lift_on < 5e-6 && exc_on < 5e-6, "{lift_on} {exc_on}");
    assert!(exc_off > 100.0 * exc_on, "{exc_off} against {exc_on}");
}
