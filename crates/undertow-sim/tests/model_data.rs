//! One model, several data: runs made from one `Model` share nothing mutable, so two of them
//! stepped at once on two threads, or interleaved on one, give the bits each gives alone.

use std::sync::Arc;
use undertow_graph::Model;
use undertow_ode::Method;
use undertow_sim::{Landing, Simulator};

fn model(name: &str) -> (Model, Method) {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    let sim = undertow_scene::build(&file).unwrap();
    (Model::new(sim.graph), sim.method)
}

/// A rollout: the ROV pushed with force `fx` \[N\] (body FLU), changed every 0.1 s.
fn start(model: &Model, method: &Method) -> Simulator {
    Simulator::new(model.data(), method.clone()).unwrap()
}

fn interval(sim: &mut Simulator, fx: f64, k: usize) {
    let force = sim.input("rov.force").unwrap();
    let tension = sim.sensor_id("excursion.tension_to").unwrap();
    let f = fx * (1.0 + (k as f64).sin());
    sim.set_input(force, &[f, 0.0, -2.0, 0.0, 0.0, 0.5])
        .unwrap();
    sim.advance_to_landing(0.1 * (k + 1) as f64, Landing::Exact)
        .unwrap();
    sim.sensor(tension).unwrap();
}

const INTERVALS: usize = 20;

fn bits(sim: &Simulator) -> Vec<u64> {
    sim.y().iter().map(|v| v.to_bits()).collect()
}

fn alone(model: &Model, method: &Method, fx: f64) -> Vec<u64> {
    let mut sim = start(model, method);
    for k in 0..INTERVALS {
        interval(&mut sim, fx, k);
    }
    bits(&sim)
}

#[test]
fn two_runs_of_one_model_on_two_threads_give_the_bits_of_each_run_alone() {
    // constraint ends at the cage and the ROV: the coupling through the bodies (their cross
    // inverse masses, computed from the state) is evaluated in every step
    let (model, method) = model("vessel_cage_rov_constraint");
    assert!(model.graph().has_body_coupling());
    let a = alone(&model, &method, 20.0);
    let b = alone(&model, &method, -15.0);
    assert_ne!(
        a, b,
        "the two rollouts must differ for the test to tell anything"
    );

    let shared = Arc::new(model);
    let threads: Vec<_> = [20.0, -15.0]
        .into_iter()
        .map(|fx| {
            let (m, method) = (Arc::clone(&shared), method.clone());
            std::thread::spawn(move || alone(&m, &method, fx))
        })
        .collect();
    let got: Vec<Vec<u64>> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    assert_eq!(got[0], a);
    assert_eq!(got[1], b);

    // interleaved on one thread, interval by interval: nothing one run leaves behind reaches
    // the other
    let (mut x, mut y) = (start(&shared, &method), start(&shared, &method));
    for k in 0..INTERVALS {
        interval(&mut x, 20.0, k);
        interval(&mut y, -15.0, k);
    }
    assert_eq!(bits(&x), a);
    assert_eq!(bits(&y), b);
    // and the model itself is still as built
    assert_eq!(
        shared.data().initial_state(),
        shared.graph().initial_state()
    );
}
