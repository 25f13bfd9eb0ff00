//! Calls the tether's right-hand side `iters` times for one model and N, for counting
//! instructions per evaluation under callgrind (the difference between two iteration counts
//! removes the setup): `valgrind --tool=callgrind --callgrind-out-file=/dev/null
//! target/release/examples/rhs_count lms 1000 200`; with a fourth argument `time`, the
//! fastest of 300 batches of `iters` evaluations, in ns. Models as in benches/rhs.rs.

use std::hint::black_box;

use undertow_core::Component;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{models, paper_tether};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = models()
        .into_iter()
        .find(|(name, _)| *name == args[1])
        .expect("model: exact_spring, exact_constraint, axial_spring or lms")
        .1;
    let n: usize = args[2].parse().expect("N");
    let iters: usize = args[3].parse().expect("iterations");
    let (mut tether, mut ports, env, y) = paper_tether(n, model);
    let mut dydt = vec![0.0; y.len()];
    let mut eval = || {
        ports.clear_loads();
        tether
            .derivative(0.0, &env, black_box(&y), &mut ports, &mut dydt)
            .expect("the triangle is a valid state");
        black_box(&dydt);
    };
    if args.get(4).map(String::as_str) == Some("time") {
        // the fastest of many short batches: the least disturbed by other load on the machine
        let best = (0..300)
            .map(|_| {
                let t = std::time::Instant::now();
                for _ in 0..iters {
                    eval();
                }
                t.elapsed().as_secs_f64() / iters as f64
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "{:.1} ns/evaluation, {:.2} ns/element",
            best * 1e9,
            best * 1e9 / n as f64
        );
    } else {
        for _ in 0..iters {
            eval();
        }
    }
}
