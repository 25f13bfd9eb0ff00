//! `solver: Auto` (issue 15): on each measured case it takes the scheme that was measured to
//! cost less (docs/performance.md, "solver: Auto"), and where a short window is cheap to run,
//! the chosen scheme takes fewer right-hand-side evaluations than the other one there.

mod common;

use undertow_graph::{Graph, Recorder};
use undertow_ode::{Dopri5Settings, Flow, ImplicitSettings, Method, Stats};

struct Nothing;
impl Recorder for Nothing {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], _row: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// A shipped scene with `edits` applied and its `solver` line replaced by `solver: Auto` at
/// the scene's own tolerances (rtol 1e-4 or 1e-3, atol 1e-6: those of the measurements).
fn auto_scene(scene: &str, edits: &[(&str, &str)]) -> undertow_scene::Simulation {
    // the files a scene names (cage_landing's bathymetry) are beside it
    let text = common::shipped_scene(scene, edits).replace(
        "file: \"",
        concat!(
            "file: \"",
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/scenes/"
        ),
    );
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

/// A run's integrator counts, as the cost tables print them.
fn counts(st: &Stats) -> String {
    format!(
        "{} steps ({} rejected, {} Newton), {} RHS ({} in Jacobians), {} Jacobians, {} \
         factorizations, {} solves",
        st.accepted,
        st.rejected,
        st.newton_failures,
        st.rhs_evals,
        st.jacobian_rhs_evals,
        st.jacobian_evals,
        st.factorizations,
        st.linear_solves
    )
}

/// A run of `sim` over `t_end` by `method` with the Jacobians users get (closed form where a
/// tether has one): its counters, its cost in evaluation equivalents (the measure of cost
/// here, `undertow_scene::run_cost`) and its thread CPU time \[s\] (loaded).
fn cost(mut sim: undertow_scene::Simulation, method: &Method, t_end: f64) -> (Stats, f64, f64) {
    let mut y = sim.graph.initial_state();
    let mut span = sim.span.clone();
    span.t_end = t_end;
    span.outputs.retain(|&t| t <= t_end);
    span.breakpoints.retain(|&t| t < t_end);
    let cpu = thread_cpu();
    let stats =
        undertow_graph::run(&mut sim.graph, method, &span, &mut y, &mut Nothing).expect("run");
    let cpu = thread_cpu() - cpu;
    let c = undertow_scene::run_cost(&sim.graph, &stats).expect("a calibrated layout");
    (stats, c, cpu)
}

/// The other scheme than `m`, at its tolerances.
fn other_scheme(m: &Method) -> Method {
    match m {
        Method::Implicit(s) => Method::Dopri5(Dopri5Settings::new(s.rtol, s.atol)),
        Method::Dopri5(s) => Method::Implicit(ImplicitSettings::new(s.rtol, s.atol)),
        other => panic!("Auto chose {other:?}"),
    }
}

/// Asserts Auto's choice on a case; with `window` (s), also that the chosen scheme costs less
/// there (evaluation equivalents) than the other one at the same tolerances.
fn check(scene: &str, edits: &[(&str, &str)], implicit: bool, window: Option<f64>) {
    let sim = auto_scene(scene, edits);
    let why = sim.solver_choice.clone().expect("a reason");
    eprintln!("{scene} {edits:?}: {why}");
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
        let (_, ours, _) = cost(auto_scene(scene, edits), &sim.method, t);
        let (_, theirs, _) = cost(auto_scene(scene, edits), &other_scheme(&sim.method), t);
        eprintln!("  over {t} s: {ours:.0} evaluation equivalents, the other scheme {theirs:.0}");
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
fn auto_takes_the_implicit_scheme_where_the_finest_tether_at_a_body_has_regulated_ends() {
    // cage_landing: the lift regulated, the excursion's ends springs (at the cage and the ROV).
    // Over 2 s (evaluation equivalents, implicit / DOPRI5): 10.9 at 51 lift elements (ratio
    // 3.0), 2.35 at 601 (27.3), 0.82 at 1001 (45.4; thread CPU 0.44)
    check("cage_landing", &[], false, Some(2.0));
    let why = auto_scene("cage_landing", &[]).solver_choice.unwrap();
    assert!(why.contains("has a spring end at a body"), "{why}");
    assert!(why.contains("not stiff enough"), "{why}");
    check(
        "cage_landing",
        &[("elements: 51,", "elements: 601,")],
        false,
        Some(2.0),
    );
    check(
        "cage_landing",
        &[("elements: 51,", "elements: 1001,")],
        true,
        Some(2.0),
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

/// Both schemes on every case of docs/performance.md's "solver: Auto" table (those whose
/// name contains `AUTO_CASES`, default all): Auto's choice, each scheme's counters, its cost in
/// evaluation equivalents and its thread CPU (loaded), and the two ratios implicit / DOPRI5.
#[test]
#[ignore = "a measurement: see docs/performance.md, \"solver: Auto\""]
fn cost_of_the_cases() {
    let only = std::env::var("AUTO_CASES").unwrap_or_default();
    let (e101, e1001) = ("elements: 101,", "elements: 1001,");
    let (l49, l51, t29) = ("elements: 49,", "elements: 51,", "elements: 29,");
    for (scene, a, b, t_end) in [
        ("paper_5_1", e101, e101, 70.0),
        ("paper_5_1", e101, e1001, 70.0),
        ("tethered_rov", t29, t29, 5.0),
        ("tethered_rov", t29, e1001, 2.0),
        ("vessel_cage_rov", l49, e1001, 2.0),
        ("tethered_rov_constraint", t29, t29, 10.0),
        ("tethered_rov_constraint", t29, "elements: 201,", 10.0),
        ("vessel_cage_rov_constraint", l49, l49, 10.0),
        ("vessel_cage_rov_constraint", l49, e101, 10.0),
        ("vessel_cage_rov_constraint", l49, "elements: 201,", 10.0),
        ("vessel_cage_rov_constraint", l49, "elements: 401,", 10.0),
        ("vessel_cage_rov_constraint", l49, e1001, 2.0),
        ("cage_landing", l51, l51, 2.0),
        ("cage_landing", l51, "elements: 201,", 2.0),
        ("cage_landing", l51, "elements: 401,", 2.0),
        ("cage_landing", l51, "elements: 601,", 2.0),
        ("cage_landing", l51, "elements: 801,", 2.0),
        ("cage_landing", l51, e1001, 2.0),
        ("cage_landing", l51, e1001, 10.0),
    ] {
        let case = format!("{scene} {b} {t_end} s");
        if !case.contains(&only) {
            continue;
        }
        let e = [(a, b)];
        let sim = auto_scene(scene, &e);
        eprintln!("{case}: {}", sim.solver_choice.unwrap());
        let (rtol, atol) = match &sim.method {
            Method::Implicit(s) => (s.rtol, s.atol),
            Method::Dopri5(s) => (s.rtol, s.atol),
            other => panic!("{other:?}"),
        };
        let mut both = Vec::new();
        for m in [
            Method::Dopri5(Dopri5Settings::new(rtol, atol)),
            Method::Implicit(ImplicitSettings::new(rtol, atol)),
        ] {
            let (st, c, cpu) = cost(auto_scene(scene, &e), &m, t_end);
            eprintln!(
                "  {}: {}: {c:.0} evaluation equivalents, {cpu:.3} s CPU",
                if both.is_empty() {
                    "dopri5"
                } else {
                    "implicit"
                },
                counts(&st)
            );
            both.push((c, cpu));
        }
        eprintln!(
            "  implicit / dopri5: cost {:.2}, CPU {:.2}",
            both[1].0 / both[0].0,
            both[1].1 / both[0].1
        );
    }
}

/// The calling thread's CPU time \[s\] (as undertow-bench's `cputime.rs`: Linux's
/// `/proc/thread-self/schedstat`, after a yield that brings it up to date).
fn thread_cpu() -> f64 {
    std::thread::yield_now();
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("schedstat");
    s.split_whitespace().next().unwrap().parse::<f64>().unwrap() * 1e-9
}

/// Thread CPU seconds per call of `op`: batches of 1, 2, 4, ... calls between two reads of the
/// clock (a read costs microseconds) until one batch takes at least `budget` s.
fn per_call(budget: f64, mut op: impl FnMut()) -> f64 {
    op();
    let mut calls = 1u64;
    loop {
        let start = thread_cpu();
        for _ in 0..calls {
            op();
        }
        let used = thread_cpu() - start;
        if used >= budget {
            return used / calls as f64;
        }
        calls *= 2;
    }
}

/// The cost model's calibration (docs/performance.md, "solver: Auto", the cost model): on each
/// case, after `AUTO_CAL_T` s (default 0.5) of DOPRI5, the thread CPU of one RHS evaluation, one
/// Newton-matrix evaluation (closed form, and by differences), one factorization (h γ = 1e-3 s)
/// and one solve, each in RHS evaluations of the scene (the Jacobian with its own evaluations).
#[test]
#[ignore = "a measurement: see docs/performance.md, \"solver: Auto\""]
fn cost_weights_calibration() {
    use undertow_ode::implicit::NewtonMatrix;
    use undertow_ode::{OdeSystem, Stats};
    let t_cal: f64 = std::env::var("AUTO_CAL_T").map_or(0.5, |t| t.parse().unwrap());
    let budget = 0.2;
    eprintln!("| case | layout | states | RHS, us | evaluations counted in a Jacobian (closed form / differences) | w_jac closed form | w_jac differences | w_fac | w_solve |");
    for (scene, a, b) in [
        ("paper_5_1", "elements: 101,", "elements: 101,"),
        ("paper_5_1", "elements: 101,", "elements: 1001,"),
        ("paper_5_1", "elements: 101,", "elements: 3001,"),
        (
            "vessel_cage_rov_constraint",
            "elements: 49,",
            "elements: 49,",
        ),
        (
            "vessel_cage_rov_constraint",
            "elements: 49,",
            "elements: 201,",
        ),
        (
            "vessel_cage_rov_constraint",
            "elements: 49,",
            "elements: 1001,",
        ),
        ("tethered_rov", "elements: 29,", "elements: 29,"),
        ("tethered_rov", "elements: 29,", "elements: 1001,"),
        ("cage_landing", "elements: 51,", "elements: 51,"),
        ("cage_landing", "elements: 51,", "elements: 1001,"),
    ] {
        let e = [(a, b)];
        let mut sim = auto_scene(scene, &e);
        let mut y = sim.graph.initial_state();
        let mut span = sim.span.clone();
        span.t_end = t_cal;
        span.outputs.retain(|&t| t <= t_cal);
        span.breakpoints.retain(|&t| t < t_cal);
        undertow_graph::run(
            &mut sim.graph,
            &Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6)),
            &span,
            &mut y,
            &mut Nothing,
        )
        .expect("run");
        let g = &mut sim.graph;
        let layout = if g.augmented_jacobian_layout().is_some() {
            "augmented"
        } else if g.block_jacobian_layout().is_some() {
            "block"
        } else {
            "band/dense"
        };
        let n = y.len();
        let mut f0 = vec![0.0; n];
        let t_rhs = per_call(budget, || g.rhs(t_cal, &y, &mut f0).unwrap());
        g.rhs(t_cal, &y, &mut f0).unwrap();
        let mut m = NewtonMatrix::for_system(&*g).expect("a Newton matrix");
        let jac = |g: &mut undertow_graph::Graph, m: &mut NewtonMatrix, analytic: bool| {
            g.set_analytic_jacobian(analytic);
            let mut st = Stats::default();
            m.evaluate(g, t_cal, &y, &f0, &mut st).unwrap();
            let counted = st.rhs_evals;
            let t = per_call(budget, || {
                m.evaluate(g, t_cal, &y, &f0, &mut Stats::default())
                    .unwrap()
            });
            (counted, t / t_rhs)
        };
        let (c_diff, w_diff) = jac(g, &mut m, false);
        let (c_an, w_an) = jac(g, &mut m, true);
        let hg = 1e-3;
        let w_fac = per_call(budget, || {
            m.factor(hg, &mut Stats::default()).unwrap();
        }) / t_rhs;
        let mut rhs_b = f0.clone();
        let w_solve = per_call(budget, || {
            rhs_b.copy_from_slice(&f0);
            m.solve(&mut rhs_b);
        }) / t_rhs;
        eprintln!(
            "| {scene} {b} | {layout} | {n} | {:.1} | {c_an} / {c_diff} | {w_an:.2} | {w_diff:.2} | {w_fac:.2} | {w_solve:.3} |",
            t_rhs * 1e6
        );
    }
}

/// Issue 15's target "at N = 101 the implicit scheme costs at most 1.5x the explicit default":
/// paper scene 5.1 over its 70 s (rtol 1e-3) by DOPRI5, the implicit scheme and the implicit
/// scheme with `newton: Refreshed`, `AUTO_REPEATS` (default 7) times in turn: the counters,
/// the cost in evaluation equivalents and the median thread CPU (loaded).
#[test]
#[ignore = "a measurement: see docs/performance.md, \"solver: Auto\""]
fn implicit_over_explicit_at_101_elements() {
    let repeats: usize = std::env::var("AUTO_REPEATS").map_or(7, |t| t.parse().unwrap());
    let refreshed = ImplicitSettings {
        newton: undertow_ode::NewtonIteration::Refreshed,
        ..ImplicitSettings::new(1e-3, 1e-6)
    };
    let methods = [
        ("dopri5", Method::Dopri5(Dopri5Settings::new(1e-3, 1e-6))),
        (
            "implicit",
            Method::Implicit(ImplicitSettings::new(1e-3, 1e-6)),
        ),
        ("implicit, newton: Refreshed", Method::Implicit(refreshed)),
    ];
    let mut cpu = vec![Vec::new(); methods.len()];
    let mut costs = vec![0.0; methods.len()];
    for _ in 0..repeats {
        for (i, (_, m)) in methods.iter().enumerate() {
            let (st, c, t) = cost(auto_scene("paper_5_1", &[]), m, 70.0);
            if cpu[i].is_empty() {
                eprintln!(
                    "{}: {}: {c:.0} evaluation equivalents",
                    methods[i].0,
                    counts(&st)
                );
            }
            costs[i] = c;
            cpu[i].push(t);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let base = median(&mut cpu[0]);
    for i in 0..methods.len() {
        let m = median(&mut cpu[i]);
        eprintln!(
            "{}: median CPU {m:.4} s over {repeats} runs; / DOPRI5: cost {:.2}, CPU {:.2}",
            methods[i].0,
            costs[i] / costs[0],
            m / base
        );
    }
}
