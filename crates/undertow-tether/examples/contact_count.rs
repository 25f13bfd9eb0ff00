//! Calls the tether's right-hand side `iters` times with one of the contact benchmark's
//! terrains (`benches/contact.rs`: `none`, `seabed`, `obstacles_<k>`), for counting
//! instructions per evaluation under callgrind (the difference between two iteration counts
//! removes the set-up): `valgrind --tool=callgrind --callgrind-out-file=/dev/null
//! target/debug/examples/contact_count obstacles_1000 100 200`. Results: docs/performance.md
//! ("Contact").

use std::hint::black_box;

use undertow_core::Component;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{models, paper_tether};
#[path = "../benches/contact_setup/mod.rs"]
#[allow(dead_code)] // the benchmark's list of cases: this program takes one by name
mod contact_setup;
use contact_setup::{law, terrain};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "contact_count CASE N ITERS (CASE: none, seabed, obstacles_<k>)";
    let [case, n, iters] = [1, 2, 3].map(|i| args.get(i).expect(usage).as_str());
    let n: usize = n.parse().expect("N");
    let iters: usize = iters.parse().expect("iterations");
    let (mut tether, mut ports, env, y) = paper_tether(n, models()[0].1);
    if let Some(t) = terrain(case) {
        tether.set_contact(t, &law());
    }
    let mut dydt = vec![0.0; y.len()];
    for _ in 0..iters {
        ports.clear_loads();
        tether
            .derivative(0.0, &env, black_box(&y), &mut ports, &mut dydt)
            .expect("the triangle is a valid state");
        black_box(&dydt);
    }
}
