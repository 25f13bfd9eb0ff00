//! Nanoseconds per right-hand-side evaluation of one tether, and per element, for each model at
//! N = 10, 100, 1000 and 10 000, in the paper's configuration: the 5.1 triangle (root at the
//! origin, apex 43.3 m downstream, fast end 50 m below the root), in the paper's water with the
//! uniform current of -1 m/s along x, both mounts fixed ports.
//!
//! Each benchmark calls `Component::derivative` in a loop on the same state. Throughput is in
//! elements, so criterion's "elem/s" gives ns/element = 1e9 / throughput; the time per iteration
//! is ns/evaluation. Run (quick):
//! `cargo bench -p undertow-tether --bench rhs -- --warm-up-time 1 --measurement-time 2`.
//! Instruction counts of the same evaluations (steadier than timings on a shared machine):
//! `examples/rhs_count.rs`. Results and targets: docs/performance.md.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nalgebra::Vector3;
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_ocean::{Current, Water};
use undertow_tether::{
    lay_along_polyline, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether,
    TetherParams,
};

/// The paper's tether (Table 1) with `n` elements on the 5.1 triangle, and the two fixed ports.
fn paper_tether(n: usize, model: InternalModel) -> (Tether, Ports, Env, Vec<f64>) {
    let env = Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1024.0,
            current: Current::Uniform(Vector3::new(-1.0, 0.0, 0.0)),
        }),
    };
    let root = Vector3::new(0.0, 0.0, 0.0);
    let fast = Vector3::new(0.0, 0.0, -50.0);
    let triangle = [root, Vector3::new(-43.30127, 0.0, -25.0), fast];
    let l = 100.0 / (n as f64 + 1.0);
    let params = TetherParams {
        name: "umbilical".into(),
        length: 100.0,
        elements: n,
        diameter: 0.01,
        linear_density: 0.08042477,
        drag: DragCoefficients {
            normal: 1.0,
            tangential: 0.1,
            lateral: 0.0,
        },
        added_mass: 1.0,
        model,
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: lay_along_polyline(&triangle, l, n).expect("the triangle is 100 m"),
        initial_velocities: Vec::new(),
        winch: None,
    };
    let tether = Tether::new(params, &env).expect("the paper's tether is valid");
    let mut ports = Ports::new(2);
    for (i, p) in [root, fast].into_iter().enumerate() {
        ports.kinematics[i] = PortKinematics {
            p_w: p,
            ..PortKinematics::default()
        };
    }
    let mut y = vec![0.0; tether.state_len()];
    tether.initial_state(&mut y);
    (tether, ports, env, y)
}

fn models() -> [(&'static str, InternalModel); 4] {
    let aceam = |regulator, ends| InternalModel::Aceam {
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
        (
            "lms",
            InternalModel::LumpedMass {
                stiffness: 4e5,
                damping: 0.0,
            },
        ),
    ]
}

fn rhs(c: &mut Criterion) {
    for (name, model) in models() {
        let mut g = c.benchmark_group(format!("tether_rhs/{name}"));
        for n in [10usize, 100, 1000, 10_000] {
            let (mut tether, mut ports, env, y) = paper_tether(n, model);
            let mut dydt = vec![0.0; y.len()];
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| {
                    ports.clear_loads();
                    tether
                        .derivative(0.0, &env, black_box(&y), &mut ports, &mut dydt)
                        .expect("the triangle is a valid state");
                    black_box(&dydt);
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
    targets = rhs
}
criterion_main!(benches);
