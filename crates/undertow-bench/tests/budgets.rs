//! The scaling run's bounds: a case past its time budget stops with what it reached, and the
//! scene's element limit refuses N = 100,001 unless it is raised (docs/limits.md).

use undertow_bench::case::{run_case_with, variant, Budget, Limits, Probe, Status};
use undertow_ode::{Dopri5Settings, Method};

fn paper() -> undertow_scene::SceneFile {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/paper_5_1.ron"
    );
    undertow_scene::load(std::path::Path::new(path)).expect("paper_5_1.ron loads")
}

#[test]
fn a_case_past_its_wall_budget_stops_with_the_time_and_marks_it_reached() {
    // 1,001 elements: the 70 s take several CPU seconds in any build (the paper's 101 took
    // under 50 ms in CI's build and finished inside the budget), the first millisecond a few
    let paper = paper();
    let model = paper.tethers[0].model;
    let scene = variant(&paper, &model, Some(1001));
    let limits = Limits {
        max_wall_s: Some(0.05),
        ..Limits::GRID
    };
    let method = Method::Dopri5(Dopri5Settings::new(1e-3, 1e-6));
    let marks = [1e-3, 69.0];
    let o = run_case_with(
        &scene,
        &method,
        Probe::last_element(&scene).unwrap(),
        limits,
        &undertow_scene::Limits::default(),
        &marks,
    )
    .unwrap();
    // the whole 70 s at N = 1001 take 5-6 CPU seconds with DOPRI5 (docs/performance.md, "against
    // N"): 100x the budget, so the run must stop early, as a budget, not a failure
    assert_eq!(o.status, Status::Budget, "{:?}", o.status);
    assert_eq!(o.budget, Some(Budget::Wall));
    assert!(o.t_reached > 0.0 && o.t_reached < 69.0, "{}", o.t_reached);
    assert!(o.wall_seconds >= 0.05, "{}", o.wall_seconds);
    // the first mark is kept at the first accepted step at or after it, the second never reached
    assert_eq!(o.marks.len(), 1, "{:?}", o.marks);
    let m = o.marks[0];
    assert!(m.t >= 1e-3 && m.steps >= 1 && m.rhs_evals >= 6 && m.cpu_s >= 0.0);
    assert!(m.steps <= o.stats.accepted && m.rhs_evals <= o.stats.rhs_evals);
}

#[test]
fn n_100001_is_refused_by_the_element_limit_and_accepted_when_it_is_raised() {
    let scene = paper();
    let model = scene.tethers[0].model;
    let big = variant(&scene, &model, Some(100_001));
    let method = Method::Dopri5(Dopri5Settings::new(1e-3, 1e-6));
    let probe = Probe::last_element(&big).unwrap();
    let refused = run_case_with(
        &big,
        &method,
        probe,
        Limits::GRID,
        &undertow_scene::Limits::default(),
        &[],
    )
    .expect_err("100,001 elements exceed the default limit of 100,000");
    let msg = format!("{refused:#}");
    assert!(
        msg.contains("tethers[0].elements") && msg.contains("at most 100000"),
        "{msg}"
    );
    // raised to 100,001 (undertow run --max-elements 100001) the scene builds and runs; a wall
    // budget of 0 stops it at its first evaluation
    let raised = undertow_scene::Limits {
        max_elements: 100_001,
        ..Default::default()
    };
    let o = run_case_with(
        &big,
        &method,
        probe,
        Limits {
            max_wall_s: Some(0.0),
            ..Limits::GRID
        },
        &raised,
        &[],
    )
    .expect("accepted with the raised limit");
    assert_eq!(o.status, Status::Budget, "{:?}", o.status);
    assert_eq!(o.stats.accepted, 0);
}
