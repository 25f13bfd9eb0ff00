//! The whole paper scene, the scene graph's right-hand side, and the plain implementation.
//!
//! - `paper_scene/<model>`: the 70 s scenario 5.1 (assets/scenes/paper_5_1.ron) with DOPRI5 at
//!   rtol 1e-3, atol 1e-6, through the product's run loop with a recorder that keeps nothing
//!   (the graph is rebuilt outside the timed part).
//! - `graph_rhs/<model>`: one evaluation of the assembled scene (two points and the tether:
//!   ports published, loads cleared and gathered) at the start state, N = 101.
//! - `plain_rhs/<model>/N`: [`undertow_bench::plain`], the same model with nothing the paper
//!   scene does not use (no winch, bodies, current profile, ports or trait objects): the
//!   "build without those features". Compare with `tether_rhs/<model>/N` of
//!   `cargo bench -p undertow-tether --bench rhs`.
//! - `current/<kind>`: the graph's evaluation with the uniform current, and with the same current
//!   given as a depth profile (what a scene that uses the feature pays).
//!
//! Throughput is in elements (ns/element = 1e9 / throughput). Run (quick):
//! `cargo bench -p undertow-bench --bench scene -- --warm-up-time 1 --measurement-time 2`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{
    criterion_group, criterion_main, BatchSize, BenchmarkGroup, BenchmarkId, Criterion, Throughput,
};
use nalgebra::Vector3;
use undertow_bench::plain::{PlainModel, PlainTether};
use undertow_bench::variant;
use undertow_graph::{Graph, Recorder};
use undertow_ode::{Dopri5Settings, Flow, Method, OdeSystem};
use undertow_scene::{Ends, Regulator, SceneFile, Slack, TetherModelSpec};

fn paper() -> SceneFile {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    let mut s = undertow_scene::load(&p).expect("the paper scene loads");
    s.output.nodes = false;
    s.output.figures = undertow_scene::Figures::None;
    s
}

fn models() -> [(&'static str, TetherModelSpec); 3] {
    let aceam = |regulator, ends| TetherModelSpec::Aceam {
        regulator,
        t0: 0.1,
        t1: 0.025,
        ends,
        slack: Slack::Rod,
    };
    [
        (
            "exact_spring",
            aceam(Regulator::Exact, Ends::Spring { k: 1e4 }),
        ),
        (
            "exact_constraint",
            aceam(Regulator::Exact, Ends::Constraint),
        ),
        (
            "axial_spring",
            aceam(Regulator::Axial, Ends::Spring { k: 1e4 }),
        ),
    ]
}

struct Nothing;

impl Recorder for Nothing {
    fn row(&mut self, _g: &mut Graph, _t: f64, y: &[f64], row: &[f64]) -> Flow {
        black_box((y[0], row[0]));
        Flow::Continue
    }
}

fn whole_scene(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper_scene");
    g.sample_size(10);
    let method = Method::Dopri5(Dopri5Settings::new(1e-3, 1e-6));
    for (name, model) in models() {
        let s = variant(&paper(), &model, None);
        g.bench_function(name, |b| {
            b.iter_batched(
                || undertow_scene::build(&s).expect("builds"),
                |mut sim| {
                    let mut y = sim.graph.initial_state();
                    let st =
                        undertow_sim::run(&mut sim.graph, &method, &sim.span, &mut y, &mut Nothing)
                            .expect("the paper scene runs");
                    black_box((st, y))
                },
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

/// One evaluation of the built scene's right-hand side at its start state, as `name`.
fn rhs_at_start(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, s: &SceneFile) {
    let mut sim = undertow_scene::build(s).expect("builds");
    let y = sim.graph.initial_state();
    let mut dydt = vec![0.0; y.len()];
    g.bench_function(name, |b| {
        b.iter(|| {
            sim.graph.rhs(0.0, black_box(&y), &mut dydt).expect("valid");
            black_box(&dydt);
        })
    });
}

fn graph_rhs(c: &mut Criterion) {
    let mut g = c.benchmark_group("graph_rhs");
    g.throughput(Throughput::Elements(101));
    for (name, model) in models() {
        rhs_at_start(&mut g, name, &variant(&paper(), &model, None));
    }
    g.finish();
}

fn current(c: &mut Criterion) {
    let mut g = c.benchmark_group("current");
    g.throughput(Throughput::Elements(101));
    let uniform = paper();
    let mut profile = paper();
    // the same -1 m/s everywhere, written as a depth profile
    profile.water.as_mut().expect("water").current = undertow_scene::Current::Profile(vec![
        (-200.0, [-1.0, 0.0, 0.0].into()),
        (-100.0, [-1.0, 0.0, 0.0].into()),
        (0.0, [-1.0, 0.0, 0.0].into()),
    ]);
    for (name, s) in [("uniform", uniform), ("profile", profile)] {
        rhs_at_start(&mut g, name, &s);
    }
    g.finish();
}

/// The triangle start, as the product lays it out.
fn triangle_state(n: usize) -> Vec<f64> {
    let tri = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(-43.30127, 0.0, -25.0),
        Vector3::new(0.0, 0.0, -50.0),
    ];
    let pts = undertow_tether::lay_along_polyline(&tri, 100.0 / (n as f64 + 1.0), n)
        .expect("the triangle is 100 m");
    pts.iter()
        .flat_map(|p| [p.x, p.y, p.z, 0.0, 0.0, 0.0])
        .collect()
}

fn plain_rhs(c: &mut Criterion) {
    let current = Vector3::new(-1.0, 0.0, 0.0);
    for (name, model) in [
        (
            "exact_spring",
            PlainModel::ExactSpring {
                t0: 0.1,
                t1: 0.025,
                k: 1e4,
            },
        ),
        ("lms", PlainModel::Lms { k: 4e5 }),
    ] {
        let mut g = c.benchmark_group(format!("plain_rhs/{name}"));
        for n in [10usize, 100, 1000, 10_000] {
            let mut t = PlainTether::paper(n, model, current);
            let y = triangle_state(n);
            let mut dydt = vec![0.0; y.len()];
            let (p0, p1, v1) = (
                Vector3::zeros(),
                Vector3::new(0.0, 0.0, -50.0),
                Vector3::zeros(),
            );
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| {
                    let ok = t.rhs(black_box(&y), &p0, &p1, &v1, &mut dydt);
                    black_box((ok, &dydt));
                })
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30);
    targets = plain_rhs, graph_rhs, current, whole_scene
}
criterion_main!(benches);
