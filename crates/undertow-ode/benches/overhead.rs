//! Integrator overhead per RHS evaluation on a trivial RHS (dy/dt = -y) of dimension 600 and
//! 6000: the integrator's own work (stage sums, error norm, dense output, bookkeeping) is
//! `time per evaluation of the scheme - time per evaluation of the bare RHS`.
//!
//! Throughput is reported in RHS evaluations per second (1 element = 1 evaluation), so
//! ns/eval = 1e9 / throughput. Run with `cargo bench -p undertow-ode --bench overhead`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;
use undertow_core::RhsError;
use undertow_ode::{
    integrate, Dopri5Settings, Flow, ImplicitSettings, Method, Observer, OdeSystem, Span, Stats,
};

struct Decay {
    n: usize,
    mask: Vec<bool>,
}

impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        for (d, v) in dydt.iter_mut().zip(y) {
            *d = -v;
        }
        Ok(())
    }
    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(&self.mask)
    }
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        // Wider than the true (diagonal) band, as a tether's would be.
        Some((2, 2))
    }
}

struct Quiet;

impl Observer for Quiet {
    fn output(&mut self, _t: f64, y: &[f64]) -> Flow {
        black_box(y[0]);
        Flow::Continue
    }
}

fn decay(n: usize) -> Decay {
    Decay {
        n,
        mask: (0..n).map(|i| i % 2 == 0).collect(),
    }
}

/// 100 steps of 0.01 s over [0, 1] s; DOPRI5 runs with loose tolerances and h_init = h_max so
/// that its step is fixed but every step still computes the error norm. `dense`: one output
/// instant inside every step (dense output built and evaluated each step).
fn run(method: &Method, n: usize, dense: bool) -> Stats {
    let span = Span {
        t0: 0.0,
        t_end: 1.0,
        breakpoints: vec![],
        outputs: if dense {
            (0..100).map(|i| 0.01 * i as f64 + 0.005).collect()
        } else {
            vec![]
        },
    };
    let mut sys = decay(n);
    let mut y: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let s = integrate(&mut sys, method, &span, &mut y, &mut Quiet).expect("run");
    black_box(&y);
    s
}

fn methods() -> Vec<(&'static str, Method, bool)> {
    let dp = Method::Dopri5(Dopri5Settings {
        h_init: Some(0.01),
        h_max: 0.01,
        ..Dopri5Settings::new(1.0, 1.0)
    });
    vec![
        ("dopri5", dp.clone(), false),
        ("dopri5_dense_each_step", dp, true),
        ("rk4", Method::Rk4 { h: 0.01 }, false),
        (
            "symplectic_euler",
            Method::SymplecticEuler { h: 0.01 },
            false,
        ),
        (
            "implicit_band_2_2",
            Method::Implicit(ImplicitSettings {
                h_init: Some(0.01),
                h_max: 0.01,
                ..ImplicitSettings::new(1.0, 1.0)
            }),
            false,
        ),
    ]
}

fn overhead(c: &mut Criterion) {
    let mut g = c.benchmark_group("per_rhs_eval");
    g.measurement_time(Duration::from_secs(3));
    g.warm_up_time(Duration::from_secs(1));
    for n in [600usize, 6000] {
        // The bare RHS, for subtraction.
        let evals = 600u64;
        g.throughput(Throughput::Elements(evals));
        g.bench_with_input(BenchmarkId::new("bare_rhs", n), &n, |b, &n| {
            let mut sys = decay(n);
            let y = vec![1.0; n];
            let mut d = vec![0.0; n];
            b.iter(|| {
                for _ in 0..evals {
                    sys.rhs(0.0, black_box(&y), &mut d).unwrap();
                    black_box(&mut d);
                }
            })
        });
        for (name, m, dense) in methods() {
            let evals = run(&m, n, dense).rhs_evals;
            g.throughput(Throughput::Elements(evals));
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, &n| {
                b.iter(|| run(&m, n, dense))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, overhead);
criterion_main!(benches);
