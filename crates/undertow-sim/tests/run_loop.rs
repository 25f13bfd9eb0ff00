//! The run loop on the simulator (`undertow_sim::run`, one output interval at a time) gives
//! the rows, the final state and the counters of one integration over the span
//! (`undertow_graph::run`) bit for bit, with breakpoints (winch switches, command steps), a
//! fixed-step scheme, and an end that is not an output instant; a recorder stops it early.

use undertow_graph::{Graph, Recorder};
use undertow_ode::{Flow, ImplicitSettings, Method, Span};

#[derive(Default)]
struct Rows {
    bits: Vec<u64>,
    steps: u64,
    stop_after: Option<u64>,
}

impl Recorder for Rows {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], row: &[f64]) -> Flow {
        self.bits.extend(row.iter().map(|v| v.to_bits()));
        Flow::Continue
    }
    fn step(&mut self, _t: f64) -> Flow {
        self.steps += 1;
        match self.stop_after {
            Some(n) if self.steps >= n => Flow::Stop,
            _ => Flow::Continue,
        }
    }
}

fn build(name: &str) -> undertow_scene::Simulation {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    undertow_scene::build(&file).unwrap()
}

/// Both loops over `span` with `method`: (rows, final state, counters, summaries) each.
fn both(name: &str, method: Option<Method>, span: impl Fn(&Span) -> Span, stop: Option<u64>) {
    let mut results = Vec::new();
    for simulator in [false, true] {
        let mut sim = build(name);
        let method = method.clone().unwrap_or(sim.method.clone());
        let span = span(&sim.span);
        let mut y = sim.graph.initial_state();
        let mut rows = Rows {
            stop_after: stop,
            ..Rows::default()
        };
        let stats = if simulator {
            undertow_sim::run(&mut sim.graph, &method, &span, &mut y, &mut rows)
        } else {
            undertow_graph::run(&mut sim.graph, &method, &span, &mut y, &mut rows)
        }
        .unwrap();
        let y: Vec<u64> = y.iter().map(|v| v.to_bits()).collect();
        let summaries = format!("{:?}", sim.graph.summaries());
        results.push((rows.bits, y, stats, summaries, rows.steps));
    }
    let (a, b) = (&results[0], &results[1]);
    println!(
        "{name}: {} row values, {} RHS evaluations, {} steps",
        a.0.len(),
        a.2.rhs_evals,
        a.4
    );
    assert!(!a.0.is_empty());
    assert_eq!(a.0, b.0, "{name}: rows differ");
    assert_eq!(a.1, b.1, "{name}: final states differ");
    assert_eq!(a.2, b.2, "{name}: counters differ");
    assert_eq!(a.3, b.3, "{name}: summaries differ");
}

#[test]
fn the_run_loop_on_the_simulator_gives_one_integrations_rows_bit_for_bit() {
    let same = |s: &Span| s.clone();
    // the paper's scene 5.2: winch switches are breakpoints
    both("paper_5_2", None, same, None);
    // force steps of the ROV (breakpoints), spring ends
    both("tethered_rov", None, same, None);
    // constraint ends at two bodies (their coupling)
    both("vessel_cage_rov_constraint", None, same, None);
}

/// The implicit scheme's last step before a breakpoint ends on it and the restart there
/// replaces its end derivative by the one on the right of it: the rows inside that step, served
/// after the restart by the simulator's loop, must still come from the step's own interpolant.
/// Constraint ends make it visible: the end link's tension answers the interpolated end
/// velocity (the fast end's tension was 1018 N instead of 122 N at 34.4 s).
#[test]
fn the_run_loop_gives_one_integrations_rows_bit_for_bit_under_the_implicit_scheme() {
    let implicit = Method::Implicit(ImplicitSettings::new(1e-3, 1e-6));
    both(
        "paper_5_1_constraint",
        Some(implicit.clone()),
        |s: &Span| s.clone(),
        None,
    );
    both("paper_5_2", Some(implicit), |s: &Span| s.clone(), None);
}

#[test]
fn the_run_loop_ends_on_an_end_between_output_instants_and_with_a_fixed_step() {
    // the end 0.05 s after the last output instant: the last step still ends on it
    let off = |s: &Span| Span {
        t_end: 10.05,
        outputs: s.outputs.iter().copied().filter(|&o| o <= 10.0).collect(),
        ..s.clone()
    };
    both("tethered_rov", None, off, None);
    both(
        "paper_5_1",
        Some(Method::Rk4 { h: 1e-3 }),
        |s: &Span| Span {
            t_end: 5.0,
            outputs: s.outputs.iter().copied().filter(|&o| o <= 5.0).collect(),
            ..s.clone()
        },
        None,
    );
}

#[test]
fn a_recorder_stops_the_run_loop_where_it_stops_one_integration() {
    both("tethered_rov", None, |s: &Span| s.clone(), Some(150));
}

/// The cost of the two loops on the paper's scene 5.1, one loop per process, for an instruction
/// count: `UNDERTOW_LOOP=graph|simulator valgrind --tool=callgrind <this test binary>
/// --ignored --exact paper_scene_through_one_loop` (docs/performance.md, "The run loop").
#[test]
#[ignore = "a cost measurement, run by hand under callgrind"]
fn paper_scene_through_one_loop() {
    let simulator = std::env::var("UNDERTOW_LOOP").as_deref() == Ok("simulator");
    let mut sim = build("paper_5_1");
    let mut y = sim.graph.initial_state();
    let mut rows = Rows::default();
    let stats = if simulator {
        undertow_sim::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rows)
    } else {
        undertow_graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rows)
    }
    .unwrap();
    println!(
        "{} loop: {} RHS evaluations, {} row values",
        if simulator { "simulator" } else { "graph" },
        stats.rhs_evals,
        rows.bits.len()
    );
}
