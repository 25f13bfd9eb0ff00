//! What contact costs one tether's right-hand side: the paper's tether (exact regulator, spring
//! ends, the 5.1 triangle reaching 50 m down) without a terrain, with a flat seabed at 40 m
//! (the elements below it, about a fifth, in contact; the rest tested and clear), and with 1,
//! 10, 100 and 1000 spheres of radius 1 m on a lattice over the region the tether spans (the
//! obstacles' grid answers each element; cases in `contact_setup/mod.rs`). ns per evaluation;
//! criterion's elem/s gives ns per element. Run:
//! `cargo bench -p undertow-tether --bench contact -- --warm-up-time 1 --measurement-time 2`.
//! Results: docs/performance.md ("Contact").

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use undertow_core::Component;

mod common;
use common::{models, paper_tether};
mod contact_setup;
use contact_setup::{law, terrain, CASES};

fn contact(c: &mut Criterion) {
    let model = models()[0].1;
    let mut g = c.benchmark_group("contact_rhs");
    for n in [100usize, 1000] {
        for name in CASES {
            let (mut tether, mut ports, env, y) = paper_tether(n, model);
            if let Some(t) = terrain(name) {
                tether.set_contact(t, &law());
            }
            let mut dydt = vec![0.0; y.len()];
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    ports.clear_loads();
                    tether
                        .derivative(0.0, &env, black_box(&y), &mut ports, &mut dydt)
                        .expect("the triangle is a valid state");
                    black_box(&dydt);
                })
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30);
    targets = contact
}
criterion_main!(benches);
