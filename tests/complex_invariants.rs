//! Invariants of the coupled complex (vessel -> lift -> cage -> excursion -> ROV): statics of a
//! hanging cage, spring against constraint couplings, and the scene built in Rust against the
//! scene file.
mod common;

#[path = "../examples/two_link.rs"]
#[allow(dead_code)]
mod two_link;

use common::{from_text, load, run, Outcome};

/// A cage (the two-link scene's) hanging on the lift umbilical from a fixed point in still
/// water, with end links `ends`.
fn hanging_cage(ends: &str) -> String {
    format!(
        r#"Scene(
    name: "hanging-cage", duration: 120.0, gravity: 9.81,
    water: Some(Water(density: 1025.0, current: Uniform((0.0, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-7, atol: 1e-9),
    output: Output(dt: 0.5),
    points: [Point(name: "top", motion: Fixed((0.0, 0.0, 0.0)))],
    bodies: [Body(
        name: "cage",
        model: Custom((
            mass: 800.0,
            center_of_gravity: (0.0, 0.0, -0.3),
            inertia: Diagonal((300.0, 300.0, 200.0)),
            added_mass: Diagonal((600.0, 600.0, 900.0, 100.0, 100.0, 50.0)),
            linear_damping: Diagonal((200.0, 200.0, 300.0, 100.0, 100.0, 100.0)),
            quadratic_damping: Diagonal((800.0, 800.0, 1200.0, 300.0, 300.0, 300.0)),
            restoring: Submerged(volume: 0.4, center_of_buoyancy: (0.0, 0.0, 0.2)),
            thrusters: [],
        )),
        pose: (position: (0.0, 0.0, -100.5), orientation: (0.0, 0.0, 0.0)),
    )],
    tethers: [Tether(
        name: "lift",
        from: Mount(at: "top"),
        to: Mount(at: "cage", offset: Some((0.0, 0.0, 0.5))),
        length: 100.0, elements: 49, diameter: 0.03, linear_density: 1.5,
        drag: Drag(normal: 1.2, tangential: 0.02, lateral: 0.0),
        added_mass: 1.0,
        model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: {ends}),
        initial_shape: Straight,
        winch: None,
    )],
)"#
    )
}

fn mean_after(out: &Outcome, col: &str, after: f64) -> (f64, f64) {
    let t = out.rows.col("t");
    let v: Vec<f64> = out
        .rows
        .col(col)
        .into_iter()
        .zip(t)
        .filter(|(_, t)| *t > after)
        .map(|(v, _)| v)
        .collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let spread = v.iter().fold(0.0f64, |a, x| a.max((x - mean).abs()));
    (mean, spread)
}

#[test]
fn hanging_cage_top_tension_is_the_wet_weight_of_cage_and_umbilical() {
    let (g, rho) = (9.81, 1025.0);
    let cage = (800.0 - rho * 0.4) * g;
    let area = std::f64::consts::PI * 0.03 * 0.03 / 4.0;
    let per_metre = (1.5 - rho * area) * g;
    let umbilical = per_metre * 100.0;
    // the model lumps a link's mass into each of its N = 49 elements: N / (N + 1) of the length
    let lumped = per_metre * 100.0 * 49.0 / 50.0;
    for ends in ["Spring(k: 1000000.0)", "Constraint"] {
        let out = run(from_text(&hanging_cage(ends)));
        let (top, spread) = mean_after(&out, "lift.tension_from", 100.0);
        let (bottom, _) = mean_after(&out, "lift.tension_to", 100.0);
        let e_cont = (top - (cage + umbilical)) / (cage + umbilical);
        let e_lumped = (top - (cage + lumped)) / (cage + lumped);
        let e_bottom = (bottom - cage) / cage;
        eprintln!(
            "{ends}: top {top:.2} N (+-{spread:.2e} over 100..120 s) against cage {cage:.2} + \
             umbilical {umbilical:.2} N: {:+.3} %; against the lumped umbilical {lumped:.2} N: \
             {:+.4} %; bottom {bottom:.2} N against the cage's {cage:.2} N: {:+.4} %; {} RHS \
             evaluations",
            100.0 * e_cont,
            100.0 * e_lumped,
            100.0 * e_bottom,
            out.stats.rhs_evals
        );
        assert!(e_cont.abs() < 5e-3, "{ends}: {e_cont}");
        assert!(e_lumped.abs() < 1e-3, "{ends}: {e_lumped}");
        // (spring ends: the mean over an axial oscillation of +-100 N still decaying at 120 s)
        assert!(e_bottom.abs() < 1e-3, "{ends}: {e_bottom}");
    }
}

/// Thread CPU time \[s\] (user + system, clock ticks of 10 ms): the tests of this binary run
/// on parallel threads, so the process's CPU time would count the others.
fn thread_cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    let fields: Vec<f64> = stat
        .rsplit_once(')')
        .map(|(_, rest)| {
            rest.split_whitespace()
                .map(|f| f.parse().unwrap_or(0.0))
                .collect()
        })
        .unwrap_or_default();
    fields
        .get(11)
        .zip(fields.get(12))
        .map_or(0.0, |(u, s)| (u + s) / 100.0)
}

/// Runs a scene file; the outcome and the thread CPU time it took.
fn timed(file: &str) -> (Outcome, f64) {
    let sim = load(file);
    let cpu = thread_cpu();
    let out = run(sim);
    (out, thread_cpu() - cpu)
}

const MOUNTS: [&str; 4] = [
    "lift.tension_from",
    "lift.tension_to",
    "excursion.tension_from",
    "excursion.tension_to",
];

/// Spring and constraint couplings of the two-link scene, every mount of both tethers, over the
/// rows with t >= 20 s: the row-by-row rms difference is within 1 % of the mount's rms tension
/// and the peak tensions agree within 1 %. The rms, not the largest row: the spring-ended
/// excursion snaps taut 0.1 s later than the rigid one (its end links stretch), so on the
/// steep flank of the snap single rows differ by a few percent of the peak while the load
/// history agrees. From t = 20 s: the spring-ended run starts with unstretched end springs, its
/// cage drops a few millimetres and rings on them (2.4 % rms in 10-20 s, docs/performance.md);
/// the constraint run's lift starts with a 42 kN jerk at t = 0 (the straight lift is 1.5e-3 short
/// of its length). Prints each coupling's cost: steps, RHS evaluations and CPU time.
#[test]
fn two_link_spring_and_constraint_ends_agree_within_one_percent_of_each_mounts_rms_and_peak_tension(
) {
    let (spring, spring_cpu) = timed("vessel_cage_rov.ron");
    let (constraint, constraint_cpu) = timed("vessel_cage_rov_constraint.ron");
    let t = spring.rows.col("t");
    for col in MOUNTS {
        let (a, b) = (spring.rows.col(col), constraint.rows.col(col));
        let pairs: Vec<(f64, f64)> = a
            .iter()
            .zip(&b)
            .zip(&t)
            .filter(|(_, t)| **t >= 20.0)
            .map(|((a, b), _)| (*a, *b))
            .collect();
        let n = pairs.len() as f64;
        let rms = |f: &dyn Fn(&(f64, f64)) -> f64| {
            (pairs.iter().map(|p| f(p).powi(2)).sum::<f64>() / n).sqrt()
        };
        let (diff, level) = (rms(&|p| p.0 - p.1), rms(&|p| p.1));
        let peak = |k: usize| pairs.iter().map(|p| [p.0, p.1][k]).fold(f64::MIN, f64::max);
        let peak_rel = (peak(0) - peak(1)) / peak(1);
        let largest = pairs.iter().map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!(
            "{col} (t >= 20 s): rms tension {level:.2} N, rms difference {:.3} %; peak spring \
             {:.2} N, constraint {:.2} N: {:+.3} %; largest row difference {:.2} % of the peak",
            100.0 * diff / level,
            peak(0),
            peak(1),
            100.0 * peak_rel,
            100.0 * largest / peak(1)
        );
        assert!(
            diff < 0.01 * level,
            "{col}: rms difference {diff} N of {level} N"
        );
        assert!(peak_rel.abs() < 0.01, "{col}: peaks differ by {peak_rel}");
    }
    eprintln!(
        "cost over the 60 s: spring ends {} steps ({} rejected), {} RHS evaluations, {spring_cpu:.2} \
         s CPU; constraint ends {} steps ({} rejected), {} RHS evaluations, {constraint_cpu:.2} s CPU",
        spring.stats.accepted,
        spring.stats.rejected,
        spring.stats.rhs_evals,
        constraint.stats.accepted,
        constraint.stats.rejected,
        constraint.stats.rhs_evals
    );
    // the stiff end springs (lift k / l_link = 5e5 N/m) set the spring-ended run's step
    assert!(constraint.stats.rhs_evals * 3 < spring.stats.rhs_evals);
}

/// The comparison above means something only if the scene is not on a knife edge: a 1e-6 m
/// sideways offset of the ROV's start moves no mount's tension by more than 0.1 % of its peak
/// (after t = 1 s) at any row (constraint ends). With the excursion mounted on the ROV's stern, as this scene
/// had it before, the same offset moved the excursion's tensions by 90 % of their peak: the pull
/// tipped the ROV over and its out-of-plane motion grew by a factor e every 1.5 s.
#[test]
fn two_link_mount_tensions_do_not_move_under_a_micrometre_sideways_offset_of_the_rov() {
    let file = "vessel_cage_rov_constraint.ron";
    let src = std::fs::read_to_string(common::scene_path(file)).unwrap();
    let from = "position: (-0.2, 0.0, -121.2)";
    assert!(src.contains(from), "{file}: the ROV's start moved");
    let offset = run(from_text(
        &src.replace(from, "position: (-0.2, 1e-6, -121.2)"),
    ));
    let base = run(load(file));
    for col in MOUNTS {
        let (a, b) = (offset.rows.col(col), base.rows.col(col));
        // the peak after the constraint run's jerk at t = 0 (42 kN on the lift)
        let peak = b
            .iter()
            .zip(base.rows.col("t"))
            .filter(|(_, t)| *t >= 1.0)
            .fold(0.0f64, |m, (x, _)| m.max(x.abs()));
        let largest = a
            .iter()
            .zip(&b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{col}: a 1 um sideways start offset moves the tension by {largest:.3e} N at most, \
             {:.4} % of its peak {peak:.1} N",
            100.0 * largest / peak
        );
        assert!(largest < 1e-3 * peak, "{col}: {largest} N of {peak} N");
    }
}

#[test]
fn two_link_built_in_rust_gives_the_scene_files_timeseries_bit_for_bit() {
    for (scene, constraint_ends) in [
        ("vessel_cage_rov.ron", false),
        ("vessel_cage_rov_constraint.ron", true),
    ] {
        let file = run(load(scene));
        let code = run(two_link::two_link(60.0, constraint_ends).expect("two_link builds"));
        assert_eq!(file.rows.columns, code.rows.columns);
        assert_eq!(file.rows.rows.len(), code.rows.rows.len());
        let mut differing = 0;
        for (a, b) in file.rows.rows.iter().zip(&code.rows.rows) {
            differing += a
                .iter()
                .zip(b)
                .filter(|(x, y)| x.to_bits() != y.to_bits())
                .count();
        }
        eprintln!(
            "{scene}: {} rows x {} columns, {differing} values differ in any bit; {} / {} RHS \
             evaluations",
            file.rows.rows.len(),
            file.rows.columns.len(),
            file.stats.rhs_evals,
            code.stats.rhs_evals
        );
        assert_eq!(differing, 0, "{scene}");
        assert_eq!(file.stats.rhs_evals, code.stats.rhs_evals, "{scene}");
    }
}

/// A free-floating vessel -> lift -> cage -> excursion -> ROV chain: no gravity, no drag, no
/// current, water for the added mass; the bodies start moving, the tethers at rest.
const FREE_CHAIN: &str = r#"Scene(
    name: "free-chain", duration: 20.0, gravity: 0.0,
    water: Some(Water(density: 1025.0, current: Uniform((0.0, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-9, atol: 1e-11),
    output: Output(dt: 0.5),
    points: [],
    bodies: [
        Body(name: "vessel",
            model: Custom((mass: 6000.0, inertia: Diagonal((8000.0, 30000.0, 30000.0)),
                added_mass: Diagonal((600.0, 3000.0, 4000.0, 1000.0, 5000.0, 4000.0)))),
            velocity: (linear: (0.5, 0.1, 0.0), angular: (0.0, 0.0, 0.05))),
        Body(name: "cage",
            model: Custom((mass: 800.0, inertia: Diagonal((300.0, 300.0, 200.0)),
                added_mass: Diagonal((600.0, 600.0, 900.0, 100.0, 100.0, 50.0)))),
            pose: (position: (0.0, 0.0, -50.5), orientation: (0.0, 0.0, 0.0)),
            velocity: (linear: (0.0, -0.2, 0.1), angular: (0.1, 0.0, 0.0))),
        Body(name: "rov",
            model: Custom((mass: 13.5, inertia: Diagonal((0.26, 0.23, 0.37)),
                added_mass: Diagonal((6.36, 7.12, 18.68, 0.19, 0.14, 0.22)))),
            pose: (position: (0.0, 0.0, -71.2), orientation: (0.0, 0.0, 0.0)),
            velocity: (linear: (0.3, 0.0, -0.2), angular: (0.0, 0.0, 0.4))),
    ],
    tethers: [
        Tether(name: "lift", from: Mount(at: "vessel"),
            to: Mount(at: "cage", offset: Some((0.0, 0.0, 0.5))),
            length: 50.0, elements: 24, diameter: 0.03, linear_density: 1.5,
            drag: Drag(normal: 0.0, tangential: 0.0, lateral: 0.0), added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 100000.0)),
            initial_shape: Straight, winch: None),
        Tether(name: "excursion", from: Mount(at: "cage", offset: Some((0.0, 0.0, -0.5))),
            to: Mount(at: "rov", offset: Some((0.0, 0.0, 0.2))),
            length: 20.0, elements: 19, diameter: 0.008, linear_density: 0.0515,
            drag: Drag(normal: 0.0, tangential: 0.0, lateral: 0.0), added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),
            initial_shape: Straight, winch: None),
    ],
)"#;

/// Linear and angular momentum (about the world origin) of the whole chain at every output
/// row: bodies `(M_RB + M_A) nu` turned into the world frame, tether elements `mu v`.
struct Momentum {
    /// per body: (M_RB + M_A) diagonal in body axes (CG at the origin)
    bodies: Vec<[f64; 6]>,
    /// per tether: element mass with added mass, kg
    elements: Vec<f64>,
    rows: Vec<(f64, [f64; 3], [f64; 3])>,
}

impl undertow::graph::Recorder for Momentum {
    fn row(
        &mut self,
        graph: &mut undertow::graph::Graph,
        t: f64,
        y: &[f64],
        _row: &[f64],
    ) -> undertow::ode::Flow {
        use nalgebra::{Quaternion, UnitQuaternion, Vector3};
        let (mut p, mut l) = (Vector3::zeros(), Vector3::zeros());
        let (mut off, mut nb, mut nt) = (0, 0, 0);
        for c in graph.components() {
            let s = &y[off..off + c.state_len()];
            match c.role() {
                undertow::core::Role::Node if c.state_len() > 0 => {
                    let m = self.bodies[nb];
                    nb += 1;
                    let r = Vector3::new(s[0], s[1], s[2]);
                    let q =
                        UnitQuaternion::from_quaternion(Quaternion::new(s[3], s[4], s[5], s[6]));
                    let h_lin = Vector3::new(m[0] * s[7], m[1] * s[8], m[2] * s[9]);
                    let h_ang = Vector3::new(m[3] * s[10], m[4] * s[11], m[5] * s[12]);
                    let pw = q * h_lin;
                    p += pw;
                    l += r.cross(&pw) + q * h_ang;
                }
                undertow::core::Role::Edge => {
                    let mu = self.elements[nt];
                    nt += 1;
                    for e in s.chunks_exact(6) {
                        let (r, v) = (
                            Vector3::new(e[0], e[1], e[2]),
                            Vector3::new(e[3], e[4], e[5]),
                        );
                        p += mu * v;
                        l += r.cross(&(mu * v));
                    }
                }
                _ => {}
            }
            off += c.state_len();
        }
        self.rows.push((t, [p.x, p.y, p.z], [l.x, l.y, l.z]));
        undertow::ode::Flow::Continue
    }
}

#[test]
fn free_floating_chain_conserves_linear_and_angular_momentum() {
    let mut sim = from_text(FREE_CHAIN);
    let rho = 1025.0;
    let element = |d: f64, lambda: f64, length: f64, n: f64| {
        let l = length / (n + 1.0);
        lambda * l + rho * std::f64::consts::PI * d * d / 4.0 * l
    };
    let mut rec = Momentum {
        bodies: vec![
            [6600.0, 9000.0, 10000.0, 9000.0, 35000.0, 34000.0],
            [1400.0, 1400.0, 1700.0, 400.0, 400.0, 250.0],
            [19.86, 20.62, 32.18, 0.45, 0.37, 0.59],
        ],
        elements: vec![
            element(0.03, 1.5, 50.0, 24.0),
            element(0.008, 0.0515, 20.0, 19.0),
        ],
        rows: Vec::new(),
    };
    let mut y = sim.graph.initial_state();
    let stats = undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rec)
        .unwrap_or_else(|f| panic!("{f}"));
    let (_, p0, l0) = rec.rows[0];
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (mut dp, mut dl) = (0.0f64, 0.0f64);
    for (_, p, l) in &rec.rows {
        dp = dp.max(norm([p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]]));
        dl = dl.max(norm([l[0] - l0[0], l[1] - l0[1], l[2] - l0[2]]));
    }
    let (ep, el) = (dp / norm(p0), dl / norm(l0));
    // the bodies move: the tethers must have been set in motion for the test to mean anything
    let (_, p_end, _) = rec.rows[rec.rows.len() - 1];
    eprintln!(
        "free chain over 20 s (rtol 1e-9): |P0| = {:.4} kg m/s, |L0| = {:.4} kg m^2/s; largest \
         drift |P - P0| = {dp:.3e} ({ep:.2e} of |P0|), |L - L0| = {dl:.3e} ({el:.2e} of |L0|); \
         P(20 s) = {p_end:?}; {} steps",
        norm(p0),
        norm(l0),
        stats.accepted
    );
    assert!(ep < 1e-6, "linear momentum drifts by {ep} of |P0|");
    assert!(el < 1e-6, "angular momentum drifts by {el} of |L0|");
}
