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

/// The port at `offset_b` [m] (body FLU) of the body whose states start at `y[at..]`
/// (position world, quaternion [w, x, y, z], then u v w p q r body FLU): its position,
/// velocity and acceleration, world frame, the acceleration from the body's derivative
/// `dydt[at..]` (every force on the body in it): R (v' + w' x r + w x (v + w x r)).
fn body_point(
    y: &[f64],
    dydt: &[f64],
    at: usize,
    offset_b: [f64; 3],
) -> [nalgebra::Vector3<f64>; 3] {
    use nalgebra::{UnitQuaternion, Vector3};
    let v3 = |s: &[f64], k: usize| Vector3::new(s[at + k], s[at + k + 1], s[at + k + 2]);
    let q = nalgebra::Quaternion::new(y[at + 3], y[at + 4], y[at + 5], y[at + 6]);
    let r_wb = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
    let r = Vector3::from(offset_b);
    let (v, w) = (v3(y, 7), v3(y, 10));
    let (vd, wd) = (v3(dydt, 7), v3(dydt, 10));
    [
        v3(y, 0) + r_wb * r,
        r_wb * (v + w.cross(&r)),
        r_wb * (vd + wd.cross(&r) + w.cross(&(v + w.cross(&r)))),
    ]
}

/// The length of the link between (p, v, a) triples `x` and `z` less what the exact
/// regulator's reference model asks of it: its second derivative from the states and the
/// derivative, l'' = e . (a_z - a_x) + (|v_z - v_x|^2 - l'^2) / l, against
/// ((l_link - l) / T0 - l') / T1 (T0 = 0.1 s, T1 = 0.025 s) [m/s^2].
fn link_defect(
    x: &[nalgebra::Vector3<f64>; 3],
    z: &[nalgebra::Vector3<f64>; 3],
    l_link: f64,
) -> f64 {
    let (dp, dv, da) = (z[0] - x[0], z[1] - x[1], z[2] - x[2]);
    let l = dp.norm();
    let e = dp / l;
    let ld = e.dot(&dv);
    let ldd = e.dot(&da) + (dv.norm_squared() - ld * ld) / l;
    ldd - ((l_link - l) / 0.1 - ld) / 0.025
}

/// cage_landing after `t` s (coupling on or off): the lift's last two links (the one at the
/// cage, regulated with its port's acceleration, and the interior one before it) against the
/// regulator's reference model, from one evaluation of the right-hand side: (defect at the
/// cage, interior defect, the excursion's spring force at the cage [N]).
fn cage_landing_lift_link_defects(t: f64, coupled: bool) -> (f64, f64, f64) {
    use undertow::ode::OdeSystem;
    let mut sim = load_for("cage_landing.ron", t);
    sim.graph.set_body_coupling(coupled);
    let mut y = sim.graph.initial_state();
    let mut rows = common::Rows::default();
    undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rows)
        .unwrap_or_else(|f| panic!("{f}"));
    let g = &mut sim.graph;
    let mut dydt = vec![0.0; g.dim()];
    g.rhs(t, &y, &mut dydt).unwrap();
    let start = |name: &str| -> (usize, usize) {
        let mut at = 0;
        for c in g.components() {
            if c.name() == name {
                return (at, c.state_len());
            }
            at += c.state_len();
        }
        panic!("no component {name}")
    };
    let (cage, _) = start("cage");
    let (lift, len) = start("lift");
    let port = body_point(&y, &dydt, cage, [0.0, 0.0, 0.5]);
    let element = |i: usize| {
        let v3 = |s: &[f64], k: usize| {
            nalgebra::Vector3::new(
                s[lift + 6 * i + k],
                s[lift + 6 * i + k + 1],
                s[lift + 6 * i + k + 2],
            )
        };
        [v3(&y, 0), v3(&y, 3), v3(&dydt, 3)]
    };
    // the element next to the cage: the one of the two ends' nearer to its port
    let n = len / 6;
    let (last, before) = if (element(n - 1)[0] - port[0]).norm() < (element(0)[0] - port[0]).norm()
    {
        (n - 1, n - 2)
    } else {
        (0, 1)
    };
    let l_link = 104.0 / 52.0;
    let at_cage = link_defect(&element(last), &port, l_link);
    let interior = link_defect(&element(before), &element(last), l_link);
    let mut row = vec![0.0; g.columns().len()];
    g.output_row(t, &y, &mut row).unwrap();
    let col = |name: &str| row[g.columns().iter().position(|c| c == name).unwrap()];
    (at_cage, interior, col("excursion.tension_from"))
}

/// cage_landing's cage holds the lift's regulated end link and the excursion's spring end:
/// the acceleration the lift's solve gives the cage's port must be the cage's own, from every
/// force on it (the spring's pull included), so that the end link follows the regulator's
/// reference model as the interior links do (the graph's coupling solve, docs/model.md
/// "Several tethers at one body").
#[test]
fn regulated_end_link_at_a_body_with_a_spring_end_follows_the_reference_model() {
    let t = 1.0;
    let (at_cage, interior, spring) = cage_landing_lift_link_defects(t, true);
    let (off_cage, off_interior, _) = cage_landing_lift_link_defects(t, false);
    eprintln!(
        "cage_landing at {t} s: lift's end link at the cage l'' - reference {at_cage:.3e} m/s^2 \
         coupled, {off_cage:.3e} uncoupled; interior link {interior:.3e} / {off_interior:.3e}; \
         excursion spring force at the cage {spring:.2} N"
    );
    // the excursion pulls: what the lift's solve must see through the cage's mass
    assert!(spring > 1.0, "{spring}");
    // the method: an interior link, regulated with its elements, follows the model to rounding
    assert!(
        interior.abs() < 1e-7 && off_interior.abs() < 1e-7,
        "{interior} {off_interior}"
    );
    assert!(
        at_cage.abs() < 1e-7,
        "end link at the cage: {at_cage:e} m/s^2"
    );
    // uncoupled, the lift's solve misses the spring's pull on the cage
    assert!(
        off_cage.abs() > 1e3 * at_cage.abs().max(1e-10),
        "{off_cage:e}"
    );
}
