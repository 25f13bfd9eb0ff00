//! Calls the tether's right-hand side `iters` times for one model and N, for counting
//! instructions per evaluation under callgrind (the difference between two iteration counts
//! removes the setup): `valgrind --tool=callgrind --callgrind-out-file=/dev/null
//! target/release/examples/rhs_count lms 1000 200`; with a further argument `time`, the
//! fastest of 300 batches of `iters` evaluations, in ns; with `deep`, the same tether and
//! mounts lowered by 200 m (both ends 200 and 250 m down, no element within 100 m of the
//! surface). Models as in benches/rhs.rs.

use std::hint::black_box;

use undertow_core::Component;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{models, paper_tether};

/// How far `deep` lowers the tether and its mounts \[m\].
const DEEP: f64 = 200.0;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = models()
        .into_iter()
        .find(|(name, _)| *name == args[1])
        .expect("model: exact_spring, exact_constraint, axial_spring or lms")
        .1;
    let n: usize = args[2].parse().expect("N");
    let iters: usize = args[3].parse().expect("iterations");
    let (mut tether, mut ports, env, mut y) = paper_tether(n, model);
    let flag = |f: &str| args[4..].iter().any(|a| a == f);
    if flag("deep") {
        // every node 200 m lower: the elements' states are (position, velocity) in sixes
        assert_eq!(y.len(), 6 * n, "one (position, velocity) per element");
        for node in y.chunks_exact_mut(6) {
            node[2] -= DEEP;
        }
        for k in &mut ports.kinematics {
            k.p_w.z -= DEEP;
        }
    }
    let mut dydt = vec![0.0; y.len()];
    let mut eval = || {
        ports.clear_loads();
        tether
            .derivative(0.0, &env, black_box(&y), &mut ports, &mut dydt)
            .expect("the triangle is a valid state");
        black_box(&dydt);
    };
    if flag("time") {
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
