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
use undertow_core::Component;

mod common;
use common::{models, paper_tether};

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
