//! The winch (paper section 4.5, eq. 7; scenario 5.2 of docs/spec/paper_scenarios.md): the
//! released tether keeps its length while links are coiled and released one after the other,
//! and the released length is the exact integral of the winch rate.

mod common;

use std::sync::OnceLock;

use common::*;

fn paper_5_2() -> &'static Outcome {
    static R: OnceLock<Outcome> = OnceLock::new();
    R.get_or_init(|| run(load("paper_5_2.ron")))
}

/// L_r(t) of scenario 5.2: 100 m, hauled in at 0.5 m/s over 10-35 s, paid out at 0.5 m/s over
/// 45-70 s.
fn paper_paid_out(t: f64) -> f64 {
    100.0 - 0.5 * (t.clamp(10.0, 35.0) - 10.0) + 0.5 * (t.clamp(45.0, 70.0) - 45.0)
}

#[test]
fn variable_length_error_stays_below_paper_bound_0_07_percent() {
    let r = paper_5_2();
    let rows_max = max_abs(&r.rows.col("umbilical.length_error"));
    let steps_max = r.summary("umbilical", "max_abs_length_error");
    let released = r.rows.col("umbilical.released_elements");
    let fewest = released.iter().fold(f64::INFINITY, |a, v| a.min(*v));
    eprintln!(
        "5.2 Exact/Spring: max |length error| {:.5} % over output rows, {:.5} % over accepted \
         steps (paper bound 0.07 %); fewest released elements {fewest} (of 101); {} steps, {} \
         RHS evaluations; max tension from {:.1} N, to {:.1} N",
        rows_max * 100.0,
        steps_max * 100.0,
        r.stats.accepted,
        r.stats.rhs_evals,
        r.summary("umbilical", "max_tension_from"),
        r.summary("umbilical", "max_tension_to"),
    );
    // 12.5 m hauled in: 12 whole links of 100/102 m are coiled at 35 s
    assert_eq!(fewest, 101.0 - 12.0);
    assert_eq!(*released.last().unwrap(), 101.0);
    assert!(rows_max < 7e-4, "output rows: {rows_max}");
    assert!(steps_max < 7e-4, "accepted steps: {steps_max}");
}

#[test]
fn released_length_integrates_the_rate_exactly() {
    let r = paper_5_2();
    let t = r.rows.col("t");
    let paid = r.rows.col("umbilical.paid_out");
    let mut worst = 0.0f64;
    for (tk, pk) in t.iter().zip(&paid) {
        let d = (pk - paper_paid_out(*tk)).abs();
        worst = worst.max(d);
        assert!(
            d <= 1e-12,
            "t = {tk}: paid_out {pk} vs {}",
            paper_paid_out(*tk)
        );
    }
    eprintln!(
        "5.2: paid_out column against the exact integral at {} rows: largest difference \
         {worst:.2e} m (bound 1e-12 m); L_r(35 s) = {}",
        t.len(),
        paid[350]
    );
    assert_eq!(paid[350], 87.5);
    assert_eq!(*paid.last().unwrap(), 100.0);
}

/// A 20 m tether of 19 elements hanging free from a drum in a current, hauled in at 1 m/s to
/// 3 m (3 released elements: 17 m / (20/19 m) = 16.15 links coiled), held, paid out again.
const HAUL: &str = r#"
Scene(
    name: "haul-in-and-out",
    duration: 50.0,
    gravity: 9.81,
    water: Some(Water(density: 1024.0, current: Uniform((-0.5, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-4, atol: 1e-7),
    output: Output(dt: 0.1),
    points: [Point(name: "root", motion: Fixed((0.0, 0.0, 0.0)))],
    tethers: [
        Tether(
            name: "umbilical",
            from: Mount(at: "root"),
            to: Free,
            length: 20.0,
            elements: 19,
            diameter: 0.01,
            linear_density: 0.3,
            drag: Drag(normal: 1.2, tangential: 0.1, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Spring(k: 10000.0)),
            initial_shape: Straight,
            winch: Some(Winch(at: From, segments: [
                (from: 5.0, until: 22.0, rate: -1.0),
                (from: 27.0, until: 44.0, rate: 1.0),
            ])),
        ),
    ],
)
"#;

#[test]
fn haul_in_to_a_few_links_and_pay_out_again_neither_crashes_nor_loses_elements() {
    let r = run(from_text(HAUL));
    let t = r.rows.col("t");
    let released = r.rows.col("umbilical.released_elements");
    let paid = r.rows.col("umbilical.paid_out");
    let err = r.rows.col("umbilical.length_error");
    let link = r.rows.col("umbilical.max_link_error");
    let l_link = 20.0 / 19.0;
    // eq. 7 at every row: released elements N - floor(L_coiled / l_link)
    for k in 0..t.len() {
        let exact_paid = 20.0 - (t[k].clamp(5.0, 22.0) - 5.0) + (t[k].clamp(27.0, 44.0) - 27.0);
        assert!((paid[k] - exact_paid).abs() <= 1e-12, "t = {}", t[k]);
        let q_r = ((20.0 - exact_paid) / l_link + 1e-12).floor();
        assert_eq!(released[k], 19.0 - q_r, "t = {}", t[k]);
    }
    let fewest = released.iter().fold(f64::INFINITY, |a, v| a.min(*v));
    let last = t.len() - 1;
    let max_err_released = max_abs(&err);
    // after the winch stops the end spring relaxes; the last rows show what is left
    eprintln!(
        "haul in/out: fewest released elements {fewest} (at L_r = {:.1} m), final {}; final \
         length error {:.3e}, max |length error| {:.3e} over rows ({:.3e} over steps), max \
         interior link error {:.3e}; {} steps, {} RHS evaluations",
        paid.iter().fold(f64::INFINITY, |a, v| a.min(*v)),
        released[last],
        err[last],
        max_err_released,
        r.summary("umbilical", "max_abs_length_error"),
        link.iter().fold(0.0f64, |a, v| a.max(*v)),
        r.stats.accepted,
        r.stats.rhs_evals
    );
    assert_eq!(fewest, 3.0);
    assert_eq!(released[last], 19.0);
    assert!(err[last].abs() < 1e-3, "final length error {}", err[last]);
}

/// Largest max_link_error of scenario 5.2 over the rows with t in (from, until].
fn link_error_between(from: f64, until: f64) -> (f64, f64) {
    let r = paper_5_2();
    let t = r.rows.col("t");
    let e = r.rows.col("umbilical.max_link_error");
    t.iter()
        .zip(&e)
        .filter(|(t, _)| **t > from && **t <= until)
        .fold((0.0, 0.0), |a, (t, e)| if *e > a.0 { (*e, *t) } else { a })
}

#[test]
fn haul_in_keeps_interior_links_within_0_05_percent() {
    let (e, t) = link_error_between(10.0, 35.0);
    eprintln!(
        "5.2 haul-in 10-35 s: largest interior link error {:.5} % at t = {t:.1} s",
        e * 100.0
    );
    assert!(e < 5e-4, "{e} at t = {t}");
}

/// While paying out, each element that leaves the drum turns the end link (a spring stretched
/// by T_from l / k) into an interior link that the regulator must hold at l: the stretch
/// becomes an interior link error of T_from / k (about 0.4 % at 45 N) that the reference model
/// pulls back within ~0.3 s, and the root tension drops to nearly zero meanwhile.
#[test]
fn pay_out_releases_elements_without_interior_link_jumps() {
    let (e, t) = link_error_between(45.0, 70.0);
    let r = paper_5_2();
    let time = r.rows.col("t");
    let tf = r.rows.col("umbilical.tension_from");
    let min_tf = time
        .iter()
        .zip(&tf)
        .filter(|(t, _)| **t > 46.0 && **t <= 70.0)
        .fold(f64::INFINITY, |a, (_, v)| a.min(*v));
    eprintln!(
        "5.2 pay-out 45-70 s: largest interior link error {:.5} % at t = {t:.1} s; smallest \
         root tension after 46 s {min_tf:.2} N",
        e * 100.0
    );
    assert!(e < 5e-4, "{e} at t = {t}");
}

/// Mean and largest |length error| over the rows with t in [from, until].
fn length_error_over(r: &Outcome, from: f64, until: f64) -> (f64, f64) {
    let t = r.rows.col("t");
    let e = r.rows.col("umbilical.length_error");
    let sel: Vec<f64> = t
        .iter()
        .zip(&e)
        .filter(|(t, _)| **t >= from && **t <= until)
        .map(|(_, e)| e.abs())
        .collect();
    (sel.iter().sum::<f64>() / sel.len() as f64, max_abs(&sel))
}

/// With constraint ends the link at the drum is regulated to its given length, which moves at
/// the winch rate. Without the feed-forward of that rate the reference model (T1 l'' + l' =
/// (l_g - l) / T0) would settle at a lag l_g - l = T0 |rate| = 0.05 m while the drum runs
/// (0.057 % of the 87.5-100 m released): the feed-forward must remove it.
#[test]
fn constraint_ended_winch_tracks_the_drum_without_lag() {
    let r = run(load("paper_5_2_constraint.ron"));
    let steps_max = r.summary("umbilical", "max_abs_length_error");
    let (haul_mean, haul_max) = length_error_over(&r, 15.0, 34.0);
    let (pay_mean, pay_max) = length_error_over(&r, 50.0, 69.0);
    let lag = 0.1 * 0.5 / 100.0;
    eprintln!(
        "5.2 Exact/Constraint: max |length error| {:.5} % over accepted steps (paper bound \
         0.07 %); steady hauling 15-34 s mean {:.5} % max {:.5} %, paying out 50-69 s mean \
         {:.5} % max {:.5} % (lag without feed-forward {:.3} %); {} steps, {} RHS evaluations; \
         max tension from {:.1} N",
        steps_max * 100.0,
        haul_mean * 100.0,
        haul_max * 100.0,
        pay_mean * 100.0,
        pay_max * 100.0,
        lag * 100.0,
        r.stats.accepted,
        r.stats.rhs_evals,
        r.summary("umbilical", "max_tension_from"),
    );
    assert!(steps_max < 7e-4, "{steps_max}");
    assert!(haul_mean < 0.05 * lag && pay_mean < 0.05 * lag);
    // the tension at the drum stays that of the tether, not of a point mass whirled on a
    // vanishing radius (spring ends: 254 N at most)
    assert!(r.summary("umbilical", "max_tension_from") < 300.0);
}

#[test]
fn constraint_ended_haul_in_to_a_few_links_and_out_again_keeps_every_element() {
    let r = run(from_text(
        &HAUL.replace("ends: Spring(k: 10000.0)", "ends: Constraint"),
    ));
    let released = r.rows.col("umbilical.released_elements");
    let err = r.rows.col("umbilical.length_error");
    let fewest = released.iter().fold(f64::INFINITY, |a, v| a.min(*v));
    let last = released.len() - 1;
    eprintln!(
        "haul in/out, constraint ends: fewest released elements {fewest}, final {}; max \
         |length error| {:.3e} over rows ({:.3e} over steps); {} steps, {} RHS evaluations, \
         max tension at the drum {:.1} N",
        released[last],
        max_abs(&err),
        r.summary("umbilical", "max_abs_length_error"),
        r.stats.accepted,
        r.stats.rhs_evals,
        r.summary("umbilical", "max_tension_from"),
    );
    assert_eq!(fewest, 3.0);
    assert_eq!(released[last], 19.0);
    // the spring-ended run of the same scene: 3.0e-3 over rows, 2.0e-4 at the end
    assert!(max_abs(&err) < 1e-2, "{}", max_abs(&err));
    assert!(err[last].abs() < 1e-3, "final length error {}", err[last]);
}

/// The same scene with the tether laid from the fast end to the root and the drum at its `to`
/// end computes the same motion: every column of one is the other's with `from` and `to`
/// swapped. The elements are laid out from the drum in both (the tether runs from the drum
/// inside the component), so the two runs do the same arithmetic.
#[test]
fn winch_at_the_to_end_mirrors_the_winch_at_the_from_end() {
    let (a, b) = (paper_5_2(), &run(load("paper_5_2_winch_at_to.ron")));
    let mut worst: f64 = 0.0;
    for (col_a, col_b) in [
        ("tension_from", "tension_to"),
        ("tension_to", "tension_from"),
        ("force_from_x", "force_to_x"),
        ("force_from_z", "force_to_z"),
        ("force_to_x", "force_from_x"),
        ("length", "length"),
        ("paid_out", "paid_out"),
        ("released_elements", "released_elements"),
    ] {
        let (va, vb) = (
            a.rows.col(&format!("umbilical.{col_a}")),
            b.rows.col(&format!("umbilical.{col_b}")),
        );
        assert_eq!(va.len(), vb.len());
        let scale = max_abs(&va).max(1e-12);
        for (x, y) in va.iter().zip(&vb) {
            let d = (x - y).abs() / scale;
            assert!(d < 1e-12, "{col_a} {x} against {col_b} {y}");
            worst = worst.max(d);
        }
    }
    let (ea, eb) = (
        a.summary("umbilical", "max_abs_length_error"),
        b.summary("umbilical", "max_abs_length_error"),
    );
    eprintln!(
        "winch at to: largest relative difference {worst:.2e} from the winch at from; max \
         |length error| {:.5} % against {:.5} %",
        eb * 100.0,
        ea * 100.0
    );
    assert!((ea - eb).abs() < 1e-12);
}

/// The drum's rate limited to 0.2 m/s^2: the rate ramps over 2.5 s at each switch (and 5 s
/// where it reverses). The paid_out column must be the integral of that rate-limited schedule,
/// computed here by stepping a rate limiter independently, and the length error must stay
/// below the paper's bound.
#[test]
fn ramped_winch_pays_out_the_rate_limited_schedule() {
    let src = std::fs::read_to_string(scene_path("paper_5_2.ron")).unwrap();
    let src = src.replace(
        "(from: 45.0, until: 70.0, rate: 0.5),   // pay out, m/s\n                ],",
        "(from: 45.0, until: 70.0, rate: 0.5),   // pay out, m/s\n                ],\n                max_accel: Some(0.2),",
    );
    assert!(src.contains("max_accel: Some(0.2)"));
    let r = run(from_text(&src));
    // independent: a rate limiter stepped at 1 us, its rate integrated by the trapezoid rule
    let command = |t: f64| {
        if (10.0..35.0).contains(&t) {
            -0.5
        } else if (45.0..70.0).contains(&t) {
            0.5
        } else {
            0.0
        }
    };
    let dt = 1e-6;
    let (mut rate, mut paid, mut t) = (0.0_f64, 100.0, 0.0);
    let mut expected = Vec::new();
    let times = r.rows.col("t");
    for &tk in &times {
        while t < tk - 0.5 * dt {
            let c = command(t);
            let next = rate + (c - rate).clamp(-0.2 * dt, 0.2 * dt);
            paid += 0.5 * (rate + next) * dt;
            rate = next;
            t += dt;
        }
        expected.push(paid);
    }
    let got = r.rows.col("umbilical.paid_out");
    let worst = got
        .iter()
        .zip(&expected)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let steps_max = r.summary("umbilical", "max_abs_length_error");
    eprintln!(
        "5.2 with max_accel 0.2 m/s^2: paid_out against an independent rate limiter: largest \
         difference {worst:.2e} m; L_r(35 s) = {:.4} m, L_r(70 s) = {:.4} m; max |length error| \
         {:.5} %; {} steps, {} RHS evaluations",
        got[350],
        got[700],
        steps_max * 100.0,
        r.stats.accepted,
        r.stats.rhs_evals
    );
    assert!(worst < 1e-5, "{worst}");
    // ramping up lags the instant schedule by rate^2 / (2 a) = 0.625 m
    assert!((got[350] - (87.5 + 0.625)).abs() < 1e-9, "{}", got[350]);
    assert!(steps_max < 7e-4, "{steps_max}");
}

/// A fast winch (5 m/s, ten times 5.2's: 30 m in over 6 s, then out again) on the tether with
/// constraint ends. Started and stopped instantly the drum link must jump to 5 m/s; the
/// regulator's transient then costs some length error, and a drum limited to 5 m/s^2 (1 s
/// ramps) removes most of it.
#[test]
fn fast_constraint_ended_winch_keeps_the_length_and_ramps_make_it_exact() {
    let src = std::fs::read_to_string(scene_path("paper_5_2_constraint.ron")).unwrap();
    let fast = src
        .replace("duration: 70.0", "duration: 16.0")
        .replace(
            "(from: 10.0, until: 35.0, rate: -0.5)",
            "(from: 2.0, until: 8.0, rate: -5.0)",
        )
        .replace(
            "(from: 45.0, until: 70.0, rate: 0.5)",
            "(from: 9.0, until: 15.0, rate: 5.0)",
        );
    assert!(fast.contains("rate: -5.0") && fast.contains("rate: 5.0"));
    let ramped = fast.replace(
        "rate: 5.0),   // pay out, m/s\n                ],",
        "rate: 5.0),   // pay out, m/s\n                ],\n                max_accel: Some(5.0),",
    );
    assert!(ramped.contains("max_accel"));
    let (a, b) = (run(from_text(&fast)), run(from_text(&ramped)));
    let (ea, eb) = (
        a.summary("umbilical", "max_abs_length_error"),
        b.summary("umbilical", "max_abs_length_error"),
    );
    let fewest = |r: &Outcome| {
        r.rows
            .col("umbilical.released_elements")
            .iter()
            .fold(f64::INFINITY, |m, v| m.min(*v))
    };
    eprintln!(
        "fast winch, constraint ends: max |length error| {:.4} % instant, {:.4} % ramped at 5 \
         m/s^2; fewest released elements {} / {}; max drum tension {:.0} N / {:.0} N; {} / {} \
         RHS evaluations",
        ea * 100.0,
        eb * 100.0,
        fewest(&a),
        fewest(&b),
        a.summary("umbilical", "max_tension_from"),
        b.summary("umbilical", "max_tension_from"),
        a.stats.rhs_evals,
        b.stats.rhs_evals
    );
    // 30 m of 100/102 m links: 30 coiled at 8 s (71 released)
    assert_eq!(fewest(&a), 101.0 - 30.0);
    assert!(ea < 5e-3, "{ea}");
    assert!(eb < 0.2 * ea, "{eb} against {ea}");
}

/// A deployment: 100 m of tether, 20 m of it released at the start (hanging from the drum in
/// a current), the rest coiled; paid out at 1 m/s for 60 s to 80 m. The coiled elements start
/// behind the drum, eq. 7 holds from the first row, and the released tether keeps its length.
const DEPLOY: &str = r#"
Scene(
    name: "deploy",
    duration: 70.0,
    gravity: 9.81,
    water: Some(Water(density: 1024.0, current: Uniform((-0.5, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-4, atol: 1e-7),
    output: Output(dt: 0.5),
    points: [Point(name: "drum", motion: Fixed((0.0, 0.0, 0.0)))],
    tethers: [
        Tether(
            name: "umbilical",
            from: Mount(at: "drum"),
            to: Free,
            length: 100.0,
            elements: 50,
            diameter: 0.02,
            linear_density: 0.6,
            drag: Drag(normal: 1.2, tangential: 0.1, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
            initial_shape: Straight,
            winch: Some(Winch(at: From, segments: [(from: 5.0, until: 65.0, rate: 1.0)],
                              initial_length: Some(20.0), max_accel: Some(0.5))),
        ),
    ],
)
"#;

#[test]
fn a_tether_partly_on_the_drum_deploys_per_eq_7() {
    for ends in ["Constraint", "Spring(k: 10000.0)"] {
        let r = run(from_text(
            &DEPLOY.replace("ends: Constraint", &format!("ends: {ends}")),
        ));
        let t = r.rows.col("t");
        let paid = r.rows.col("umbilical.paid_out");
        let released = r.rows.col("umbilical.released_elements");
        let err = r.rows.col("umbilical.length_error");
        let l_link = 100.0 / 50.0;
        for k in 0..t.len() {
            let q_r = ((100.0 - paid[k]) / l_link + 1e-12).floor();
            assert_eq!(released[k], 50.0 - q_r, "t = {}", t[k]);
        }
        // 20 m released at the start (10 elements), 80 m after the ramped minute (40)
        assert_eq!(paid[0], 20.0);
        assert_eq!(released[0], 10.0);
        assert!(
            (paid[t.len() - 1] - 80.0).abs() < 1e-9,
            "{}",
            paid[t.len() - 1]
        );
        assert_eq!(*released.last().unwrap(), 40.0);
        let worst = r.summary("umbilical", "max_abs_length_error");
        eprintln!(
            "deployment 20 m -> 80 m, ends {ends}: max |length error| {:.4} % over steps, \
             {:.4} % over rows; final {:.2e}; {} steps, {} RHS evaluations",
            worst * 100.0,
            max_abs(&err) * 100.0,
            err[t.len() - 1],
            r.stats.accepted,
            r.stats.rhs_evals
        );
        // constraint ends hold every link; spring ends stretch the drum link under the
        // hanging weight (up to ~220 N on a 1e4 N spring: 2 % of a 2 m link) and while the
        // drum accelerates
        let bound = if ends == "Constraint" { 1e-5 } else { 2e-3 };
        assert!(worst < bound, "{ends}: {worst}");
    }
}

/// A tether partly on a drum at its `to` end computes what the same tether with the drum at
/// its `from` end computes: 60 m, 25 m released between a fixed ROV 20 m below a drum and the
/// drum, paid out by 15 m over 15 s into a current (the scene's `from` and `to` swapped, the
/// polyline reversed). Columns must agree with `from` and `to` swapped.
#[test]
fn a_partly_coiled_tether_with_the_drum_at_the_to_end_mirrors_the_from_end() {
    let scene = |drum_at: &str| {
        let (from, to, shape) = if drum_at == "From" {
            (
                "drum",
                "rov",
                "[(0.0, 0.0, 0.0), (-7.5, 0.0, -10.0), (0.0, 0.0, -20.0)]",
            )
        } else {
            (
                "rov",
                "drum",
                "[(0.0, 0.0, -20.0), (-7.5, 0.0, -10.0), (0.0, 0.0, 0.0)]",
            )
        };
        format!(
            r#"Scene(
    name: "deploy-to-rov", duration: 25.0, gravity: 9.81,
    water: Some(Water(density: 1024.0, current: Uniform((-0.5, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-6, atol: 1e-9),
    output: Output(dt: 0.5),
    points: [
        Point(name: "drum", motion: Fixed((0.0, 0.0, 0.0))),
        Point(name: "rov", motion: Fixed((0.0, 0.0, -20.0))),
    ],
    tethers: [Tether(
        name: "umbilical", from: Mount(at: "{from}"), to: Mount(at: "{to}"),
        length: 60.0, elements: 29, diameter: 0.02, linear_density: 0.5,
        drag: Drag(normal: 1.2, tangential: 0.1, lateral: 0.0), added_mass: 1.0,
        model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
        initial_shape: Polyline({shape}),
        winch: Some(Winch(at: {drum_at}, segments: [(from: 2.0, until: 17.0, rate: 1.0)],
                          initial_length: Some(25.0), max_accel: Some(1.0))),
    )],
)"#
        )
    };
    let a = run(from_text(&scene("From")));
    let b = run(from_text(&scene("To")));
    let mut worst: f64 = 0.0;
    for (ca, cb) in [
        ("tension_from", "tension_to"),
        ("tension_to", "tension_from"),
        ("force_from_z", "force_to_z"),
        ("length", "length"),
        ("paid_out", "paid_out"),
        ("released_elements", "released_elements"),
    ] {
        let (va, vb) = (
            a.rows.col(&format!("umbilical.{ca}")),
            b.rows.col(&format!("umbilical.{cb}")),
        );
        let scale = max_abs(&va).max(1e-12);
        for (x, y) in va.iter().zip(&vb) {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    let released = a.rows.col("umbilical.released_elements");
    eprintln!(
        "partly coiled, drum at to against drum at from: largest relative difference \
         {worst:.2e}; released elements {} -> {}; max |length error| {:.2e} / {:.2e}",
        released[0],
        released[released.len() - 1],
        a.summary("umbilical", "max_abs_length_error"),
        b.summary("umbilical", "max_abs_length_error")
    );
    // 25 m of 60 / 30 m links released: 12 elements; 40 m: 19. (The 1.2 % length error is at
    // t = 0: the V's apex falls mid-link, whose chord is short; the regulator closes it in
    // 0.3 s.)
    assert_eq!((released[0], released[released.len() - 1]), (12.0, 19.0));
    assert!(worst < 1e-9, "{worst}");
}
