//! What contact costs one tether's right-hand side: the paper's tether (exact regulator, spring
//! ends, the 5.1 triangle reaching 50 m down) without a terrain, with a flat seabed at 40 m
//! (the elements below it, about a fifth, in contact; the rest tested and clear), and with 1,
//! 10, 100 and 1000 spheres of radius 1 m on a lattice over the region the tether spans (the
//! BVH answers each element; a handful are in contact). ns per evaluation; criterion's elem/s
//! gives ns per element. Run:
//! `cargo bench -p undertow-tether --bench contact -- --warm-up-time 1 --measurement-time 2`.
//! Results: docs/performance.md ("Contact").

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nalgebra::{UnitQuaternion, Vector3};
use undertow_core::Component;
use undertow_ocean::{
    ContactLaw, Coulomb, Friction, Obstacle, ObstacleShape, Obstacles, Seabed, Terrain,
    MOORDYN_STIFFNESS,
};

mod common;
use common::{models, paper_tether};

fn law() -> ContactLaw {
    ContactLaw {
        stiffness: MOORDYN_STIFFNESS,
        damping: None,
        friction: Friction {
            axial: Coulomb {
                static_: 0.5,
                kinetic: 0.4,
            },
            lateral: Coulomb {
                static_: 0.8,
                kinetic: 0.6,
            },
            slip_speed: 0.01,
        },
    }
}

/// `n` spheres of radius 1 m on a k x k x k lattice (k^3 >= n) over x in [-50, 10], y in
/// [-10, 10], z in [-55, 0].
fn spheres(n: usize) -> Obstacles {
    let k = (n as f64).cbrt().ceil() as usize;
    let at = |i: usize, lo: f64, hi: f64| {
        if k == 1 {
            0.5 * (lo + hi)
        } else {
            lo + (hi - lo) * i as f64 / (k - 1) as f64
        }
    };
    let list: Vec<Obstacle> = (0..n)
        .map(|m| Obstacle {
            name: format!("s{m}"),
            shape: ObstacleShape::Sphere { radius: 1.0 },
            position: Vector3::new(
                at(m % k, -50.0, 10.0),
                at((m / k) % k, -10.0, 10.0),
                at(m / (k * k), -55.0, 0.0),
            ),
            orientation: UnitQuaternion::identity(),
        })
        .collect();
    Obstacles::new(&list).expect("valid spheres")
}

fn contact(c: &mut Criterion) {
    let model = models()[0].1;
    let mut g = c.benchmark_group("contact_rhs");
    for n in [100usize, 1000] {
        let cases: Vec<(String, Option<std::sync::Arc<Terrain>>)> = vec![
            ("none".into(), None),
            (
                "seabed".into(),
                Terrain::shared(Some(Seabed::Flat { depth: 40.0 }), None),
            ),
        ]
        .into_iter()
        .chain([1usize, 10, 100, 1000].into_iter().map(|k| {
            (
                format!("obstacles_{k}"),
                Terrain::shared(None, Some(spheres(k))),
            )
        }))
        .collect();
        for (name, terrain) in cases {
            let (mut tether, mut ports, env, y) = paper_tether(n, model);
            if let Some(t) = terrain {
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
