//! The simulator on a scene: stepping in intervals is one run, a snapshot replays bit for bit,
//! names resolve to typed ids with their sizes, and unknown names list the close matches.

use undertow_sim::{Landing, SimError, Simulator};

fn scene(name: &str) -> Simulator {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    let sim = undertow_scene::build(&file).unwrap();
    Simulator::new(sim.graph, sim.method).unwrap()
}

#[test]
fn stepping_in_tenths_of_a_second_agrees_with_one_advance_and_costs_no_more_than_5_percent() {
    let t_end = 20.0;
    let mut once = scene("tethered_rov");
    once.advance_to(t_end).unwrap();
    let mut steps = scene("tethered_rov");
    let pose = steps.sensor_id("rov.pose").unwrap();
    for k in 1..=200 {
        steps.advance_to(k as f64 * 0.1).unwrap();
        // reading a sensor between intervals (as a controller would) must not change the run
        steps.sensor(pose).unwrap();
    }
    assert_eq!(steps.t(), t_end);
    let (a, b) = (steps.stats().rhs_evals, once.stats().rhs_evals);
    let ratio = a as f64 / b as f64;
    println!("rhs evaluations: stepped {a}, once {b}, ratio {ratio:.4}");
    assert!(ratio <= 1.05, "{ratio}");
    // the scene's tolerance is rtol 1e-4, atol 1e-6: positions of O(20 m) agree far within
    // 10 rtol
    let worst = steps
        .y()
        .iter()
        .zip(once.y())
        .map(|(p, q)| (p - q).abs() / (1e-6 + 1e-4 * q.abs()))
        .fold(0.0, f64::max);
    println!("largest difference in tolerances: {worst:.3e}");
    assert!(worst <= 10.0, "{worst}");
}

#[test]
fn a_restored_snapshot_replays_bit_for_bit_with_inputs_changed_along_the_way() {
    let mut sim = scene("tethered_rov");
    let force = sim.input("rov.force").unwrap();
    sim.advance_to(1.0).unwrap();
    let snap = sim.state();
    let run = |sim: &mut Simulator| {
        for k in 0..10 {
            let fx = 10.0 * (k as f64).sin();
            sim.set_input(force, &[fx, 0.0, -5.0, 0.0, 0.0, 1.0])
                .unwrap();
            sim.advance_to_landing(1.0 + 0.1 * (k + 1) as f64, Landing::Exact)
                .unwrap();
        }
        (
            sim.y().iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            sim.stats(),
        )
    };
    let first = run(&mut sim);
    sim.set_input(force, &[0.0; 6]).unwrap();
    sim.set_state(&snap).unwrap();
    assert_eq!(sim.t(), 1.0);
    let second = run(&mut sim);
    assert_eq!(first.0, second.0);
    sim.reset().unwrap();
    assert_eq!(sim.t(), 0.0);
}

#[test]
fn names_resolve_to_ids_with_sizes_and_unknown_names_list_close_matches() {
    let mut sim = scene("vessel_cage_rov");
    let pose = sim.sensor_id("rov.pose").unwrap();
    assert_eq!(sim.sensor_entry(pose).size, 6);
    let t = sim.sensor_id("excursion.tension_to").unwrap();
    assert_eq!(sim.sensor_entry(t).units, "N");
    let thr = sim.input("rov.thrusters").unwrap();
    assert_eq!(sim.input_entry(thr).size, 8);
    assert!(sim.sensor(t).unwrap()[0] >= 0.0);
    match sim.sensor_id("rov.pos") {
        Err(SimError::UnknownName { close, .. }) => {
            assert!(close.contains(&"rov.pose".to_string()), "{close:?}")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    let e = sim.input("rov.forc").unwrap_err().to_string();
    assert!(e.contains("rov.force"), "{e}");
    let force = sim.input("rov.force").unwrap();
    assert!(matches!(
        sim.set_input(force, &[1.0; 3]),
        Err(SimError::Size {
            expected: 6,
            given: 3,
            ..
        })
    ));
}
