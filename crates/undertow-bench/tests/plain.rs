//! The plain implementation of the paper scene's tether computes the product's derivative, so
//! that the benchmarks compare the same arithmetic with and without the product's generality.

use std::path::Path;

use nalgebra::Vector3;
use undertow_bench::plain::{PlainModel, PlainTether};
use undertow_bench::variant;
use undertow_ode::OdeSystem;
use undertow_scene::{Ends, Regulator, Slack, TetherModelSpec};

fn paper() -> undertow_scene::SceneFile {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/paper_5_1.ron");
    undertow_scene::load(&p).expect("the paper scene loads")
}

#[test]
fn plain_tether_derivative_equals_the_products_for_exact_and_lms() {
    let cases = [
        (
            TetherModelSpec::Aceam {
                regulator: Regulator::Exact,
                t0: 0.1,
                t1: 0.025,
                ends: Ends::Spring { k: 1e4 },
                slack: Slack::Rod,
            },
            PlainModel::ExactSpring {
                t0: 0.1,
                t1: 0.025,
                k: 1e4,
            },
        ),
        (
            TetherModelSpec::LumpedMass {
                stiffness: 4e5,
                damping: 0.0,
            },
            PlainModel::Lms { k: 4e5 },
        ),
    ];
    for (spec, plain_model) in cases {
        for n in [1usize, 2, 3, 10, 101] {
            let s = variant(&paper(), &spec, Some(n));
            let mut sim = undertow_scene::build(&s).expect("builds");
            let mut y = sim.graph.initial_state();
            // a state off equilibrium: links stretched and squeezed, elements moving, and the
            // whole line a metre deeper, so that no element's span reaches the free surface
            // (the root is at z = 0; the plain model is a fully submerged line)
            for (i, v) in y.iter_mut().enumerate() {
                let x = i as f64;
                *v += if i % 6 < 3 { 0.01 } else { 0.5 } * (0.37 * x).sin();
                if i % 6 == 2 {
                    *v -= 1.0;
                }
            }
            // t = 20 s: the fast end rises at 1 m/s through (0, 0, -40)
            let t = 20.0;
            let mut want = vec![0.0; y.len()];
            sim.graph.rhs(t, &y, &mut want).expect("valid state");
            let mut plain = PlainTether::paper(n, plain_model, Vector3::new(-1.0, 0.0, 0.0));
            let mut got = vec![0.0; y.len()];
            assert!(plain.rhs(
                &y,
                &Vector3::zeros(),
                &Vector3::new(0.0, 0.0, -40.0),
                &Vector3::new(0.0, 0.0, 1.0),
                &mut got
            ));
            let scale = want.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (i, (a, b)) in want.iter().zip(&got).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-9 * scale,
                    "{spec:?} N = {n}: entry {i}: product {a}, plain {b}"
                );
            }
        }
    }
}
