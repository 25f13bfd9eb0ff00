//! The coupled right-hand side allocates nothing once the scene is built (a project rule: hot
//! paths allocate nothing after set-up). A counting global allocator counts per thread, so the
//! test harness's other threads do not disturb the count.
#![allow(unsafe_code)] // implementing GlobalAlloc is unsafe by definition

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::*;
use undertow::graph::{Graph, Recorder};
use undertow::ode::{Flow, OdeSystem, Span};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards every call to the system allocator unchanged; the counter is a const-
// initialised thread-local Cell, which neither allocates nor needs a destructor.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

struct Quiet;

impl Recorder for Quiet {
    fn row(&mut self, _g: &mut Graph, _t: f64, _y: &[f64], _row: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// The scene's graph and its state at `t` (integrated there from the start, so that a winch
/// scene has elements coiled as they would be).
fn graph_at(file: &str, t: f64) -> (Graph, Vec<f64>) {
    let mut sim = load(file);
    let mut y = sim.graph.initial_state();
    let span = Span {
        t0: 0.0,
        t_end: t,
        breakpoints: sim.span.breakpoints.clone(),
        outputs: vec![t],
    };
    undertow::graph::run(&mut sim.graph, &sim.method, &span, &mut y, &mut Quiet)
        .unwrap_or_else(|f| panic!("{file}: {f}"));
    (sim.graph, y)
}

/// Allocations over 100 right-hand-side evaluations after one warm-up call, at times around
/// `t` (both sides of nothing in particular: the coiling is what it is at `t`).
fn rhs_allocations(g: &mut Graph, t: f64, y: &[f64]) -> u64 {
    let mut dydt = vec![0.0; g.dim()];
    g.rhs(t, y, &mut dydt).unwrap();
    let before = allocations();
    for k in 0..100 {
        g.rhs(t + 1e-4 * k as f64, y, &mut dydt).unwrap();
    }
    allocations() - before
}

#[test]
fn right_hand_side_allocates_nothing_after_set_up() {
    let cases = [
        ("paper_5_1.ron", "Exact/Spring", 20.0),
        ("paper_5_1_constraint.ron", "Exact/Constraint", 20.0),
        ("paper_5_1_axial.ron", "Axial/Spring", 20.0),
        ("paper_5_1_lms.ron", "LumpedMass", 0.0),
        (
            "paper_5_2.ron",
            "Exact/Spring + winch, elements coiled",
            20.0,
        ),
        (
            "paper_5_2_constraint.ron",
            "Exact/Constraint + winch, drum link regulated",
            20.0,
        ),
        (
            "seabed_touchdown.ron",
            "a tether on a flat seabed, with friction, in a current profile",
            5.0,
        ),
        (
            "pipeline_crossing.ron",
            "a tether on the seabed and over a pipeline (obstacle grid), an ROV on skids",
            5.0,
        ),
        (
            "vessel_umbilical_waves.ron",
            "the scene's JONSWAP sea on a vessel and an umbilical through the splash zone",
            2.0,
        ),
        (
            "vessel_cage_rov_constraint.ron",
            "bodies, two constraint-ended tethers coupled through the cage",
            5.0,
        ),
    ];
    // the counter counts (otherwise this test could not fail)
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 10]);
    assert!(allocations() > before);
    drop(v);
    let mut failures = Vec::new();
    for (file, what, t) in cases {
        // The LMS scene is stiff (a full run takes ~1e6 evaluations): evaluate it at t = 0.
        let (mut g, y) = if t > 0.0 {
            graph_at(file, t)
        } else {
            let sim = load(file);
            let y = sim.graph.initial_state();
            (sim.graph, y)
        };
        let n = rhs_allocations(&mut g, t, &y);
        eprintln!("{file} ({what}) at t = {t} s: {n} allocations in 100 RHS evaluations");
        if n != 0 {
            failures.push(format!("{file}: {n}"));
        }
    }
    // The rope (active-set) path of the exact regulator, on the paper's scene.
    let src = std::fs::read_to_string(scene_path("paper_5_1.ron")).unwrap();
    let rope = src.replace(
        "ends: Spring(k: 10000.0))",
        "ends: Spring(k: 10000.0), slack: Rope)",
    );
    assert_ne!(rope, src);
    let mut sim = from_text(&rope);
    let y = sim.graph.initial_state();
    let n = rhs_allocations(&mut sim.graph, 0.0, &y);
    eprintln!("paper_5_1.ron with slack: Rope at t = 0 s: {n} allocations in 100 RHS evaluations");
    if n != 0 {
        failures.push(format!("rope: {n}"));
    }
    assert!(
        failures.is_empty(),
        "allocating right-hand sides: {failures:?}"
    );
}

#[test]
fn accepted_step_statistics_allocate_nothing() {
    // Component::accepted_step runs after every accepted step: "Must not allocate".
    let (mut g, y) = graph_at("paper_5_2.ron", 20.0);
    let mut dydt = vec![0.0; g.dim()];
    g.rhs(20.0, &y, &mut dydt).unwrap();
    g.accepted_step(20.0, &y);
    let before = allocations();
    for k in 0..100 {
        g.accepted_step(20.0 + 1e-4 * k as f64, &y);
    }
    let n = allocations() - before;
    eprintln!("paper_5_2.ron at t = 20 s: {n} allocations in 100 accepted_step calls");
    assert_eq!(n, 0);
}
