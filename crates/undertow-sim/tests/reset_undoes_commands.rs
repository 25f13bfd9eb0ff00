//! `reset()` and `set_state()` undo what was commanded after the snapshot: a winch commanded
//! to pay out (its command list is part of the run's data, not of the scene) and a body's held
//! force go back to what the scene built, so the run from the snapshot replays bit for bit
//! the run that never had the command.

use undertow_ode::Method;
use undertow_sim::Simulator;

fn scene(name: &str) -> (undertow_graph::Graph, Method) {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    let sim = undertow_scene::build(&file).unwrap();
    (sim.graph, sim.method)
}

/// The state at `t_end` of the scene run from the start without any input.
fn untouched(name: &str, t_end: f64) -> Vec<f64> {
    let (g, m) = scene(name);
    let mut sim = Simulator::new(g, m).unwrap();
    sim.advance_to(t_end).unwrap();
    sim.y().to_vec()
}

#[test]
fn reset_and_restore_forget_a_winch_command_given_after_the_snapshot() {
    let expect = untouched("paper_5_2", 12.0);
    let (g, m) = scene("paper_5_2");
    let mut sim = Simulator::new(g, m).unwrap();
    let rate = sim.input("umbilical.winch_rate").unwrap();
    let paid = sim.sensor_id("umbilical.paid_out").unwrap();
    sim.advance_to(1.0).unwrap();
    let snapshot = sim.state();
    sim.set_input(rate, &[0.4]).unwrap();
    sim.advance_to(6.0).unwrap();
    let commanded = sim.sensor(paid).unwrap()[0];
    // from the snapshot (taken before the command) on, as if never commanded
    sim.set_state(&snapshot).unwrap();
    sim.advance_to(12.0).unwrap();
    assert_eq!(sim.y(), &expect[..], "restore replays the uncommanded run");
    sim.set_input(rate, &[0.4]).unwrap();
    sim.advance_to(13.0).unwrap();
    sim.reset().unwrap();
    sim.advance_to(12.0).unwrap();
    let back = sim.sensor(paid).unwrap()[0];
    assert_eq!(sim.y(), &expect[..], "reset replays the uncommanded run");
    // the command did move the drum: the check can fail
    let (g, m) = scene("paper_5_2");
    let mut plain = Simulator::new(g, m).unwrap();
    plain.advance_to(6.0).unwrap();
    let p6 = plain
        .sensor(plain.sensor_id("umbilical.paid_out").unwrap())
        .unwrap()[0];
    eprintln!(
        "paid out at 6 s: commanded {commanded} m, scheduled {p6} m; at 12 s after reset {back} m"
    );
    assert!((commanded - p6).abs() > 0.5, "{commanded} vs {p6}");
}

#[test]
fn reset_forgets_a_bodys_held_force() {
    let expect = untouched("tethered_rov", 3.0);
    let (g, m) = scene("tethered_rov");
    let mut sim = Simulator::new(g, m).unwrap();
    let force = sim.input("rov.force").unwrap();
    sim.set_input(force, &[-20.0, 5.0, 0.0, 0.0, 0.0, 1.0])
        .unwrap();
    sim.advance_to(2.0).unwrap();
    assert_ne!(sim.y(), &untouched("tethered_rov", 2.0)[..]);
    sim.reset().unwrap();
    sim.advance_to(3.0).unwrap();
    assert_eq!(sim.y(), &expect[..]);
}
