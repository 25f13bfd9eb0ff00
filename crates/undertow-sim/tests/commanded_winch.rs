//! A drum commanded at run time (`<tether>.winch_rate`) is integrated as exactly as one
//! scheduled in the scene: the instants where it coils or releases a whole link become
//! breakpoints of the integrator when the command is set, so no step crosses them.

use undertow_ode::{Landing, Method};
use undertow_sim::Simulator;

/// paper_5_2 as written (`scheduled`), or with its winch's segments removed, to be commanded.
fn paper_5_2(scheduled: bool) -> (undertow_graph::Graph, Method, (f64, f64)) {
    let path = format!(
        "{}/../../assets/scenes/paper_5_2.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    if !scheduled {
        file.tethers[0].winch.as_mut().unwrap().segments.clear();
    }
    let sim = undertow_scene::build(&file).unwrap();
    let tol = match sim.method {
        Method::Dopri5(t) => (t.rtol, t.atol),
        _ => panic!("paper_5_2 runs DOPRI5"),
    };
    (sim.graph, sim.method, tol)
}

/// The scene's segments as commands: (instant s, rate m/s).
const COMMANDS: [(f64, f64); 4] = [(10.0, -0.5), (35.0, 0.0), (45.0, 0.5), (70.0, 0.0)];

#[test]
fn a_commanded_pay_out_lands_on_the_scheduled_coil_instants_at_the_scheduled_cost() {
    let (g, m, (rtol, atol)) = paper_5_2(true);
    let mut sched = Simulator::new(g, m).unwrap();
    let (g, m, _) = paper_5_2(false);
    let mut cmd = Simulator::new(g, m).unwrap();
    let rate = cmd.input("umbilical.winch_rate").unwrap();
    // before any command only the fast end's velocity switches lie ahead
    assert_eq!(cmd.pending_breakpoints(), &[10.0, 35.0, 45.0, 70.0]);
    let mut worst: f64 = 0.0; // largest weighted state difference
    let mut worst_row: f64 = 0.0; // largest difference of an output, relative to its column
    let mut coil_checked = 0;
    for k in 1..=140 {
        let t = 0.5 * k as f64;
        let command = COMMANDS.iter().find(|c| c.0 == t);
        let landing = if command.is_some() {
            Landing::Exact
        } else {
            Landing::Interpolate
        };
        sched.advance_to_landing(t, landing).unwrap();
        cmd.advance_to_landing(t, landing).unwrap();
        if let Some(&(_, r)) = command {
            cmd.set_input(rate, &[r]).unwrap();
            // the instants ahead until the next command (the commanded drum cannot know it):
            // the scheduled run's, the same to rounding
            let next = COMMANDS.iter().map(|c| c.0).find(|&c| c > t);
            let until = |list: &[f64]| -> Vec<f64> {
                let end = next.unwrap_or(f64::INFINITY);
                list.iter().copied().filter(|&x| x < end).collect()
            };
            let (a, b) = (
                until(sched.pending_breakpoints()),
                until(cmd.pending_breakpoints()),
            );
            assert_eq!(a.len(), b.len(), "at {t} s: {a:?} against {b:?}");
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-12 * x.abs(),
                    "at {t} s: {x} against {y}"
                );
            }
            coil_checked += a.len();
        }
        for (a, b) in sched.y().iter().zip(cmd.y()) {
            worst = worst.max((a - b).abs() / (atol + rtol * a.abs()));
        }
        let rs = sched.row().unwrap().to_vec();
        let rc = cmd.row().unwrap().to_vec();
        for (a, b) in rs.iter().zip(&rc) {
            worst_row = worst_row.max((a - b).abs() / (1.0 + a.abs()));
        }
    }
    let (ns, nc) = (sched.stats(), cmd.stats());
    let ratio = nc.rhs_evals as f64 / ns.rhs_evals as f64;
    eprintln!(
        "scheduled: {} RHS, {} steps, {} rejected; commanded: {} RHS, {} steps, {} rejected \
         (ratio {ratio:.4}); {coil_checked} instants compared; largest state difference \
         {worst:.3e} of the tolerance, largest output difference {worst_row:.3e} (relative)",
        ns.rhs_evals, ns.accepted, ns.rejected, nc.rhs_evals, nc.accepted, nc.rejected
    );
    assert!(coil_checked >= 2 * 12, "the coil instants were compared");
    assert!(
        worst <= 1.0,
        "states within the solver's tolerance: {worst}"
    );
    assert!(
        (ratio - 1.0).abs() <= 0.05,
        "RHS evaluations: ratio {ratio}"
    );
}

#[test]
fn a_held_command_declares_a_coil_instant_per_link_until_the_drum_is_empty() {
    let (g, m, _) = paper_5_2(false);
    let mut sim = Simulator::new(g, m).unwrap();
    let rate = sim.input("umbilical.winch_rate").unwrap();
    sim.advance_to_landing(1.0, Landing::Exact).unwrap();
    sim.set_input(rate, &[-0.5]).unwrap();
    // 100 m in 102 links: hauled in until every link but the last is coiled; the fast end's
    // velocity switches (10, 35, 45, 70 s) stay
    let fast_end = [10.0, 35.0, 45.0, 70.0];
    let b: Vec<f64> = sim
        .pending_breakpoints()
        .iter()
        .copied()
        .filter(|t| !fast_end.contains(t))
        .collect();
    let link = 100.0 / 102.0;
    assert_eq!(b.len(), 101, "{b:?}");
    assert_eq!(sim.pending_breakpoints().len(), 105);
    for (k, t) in b.iter().enumerate() {
        let expect = 1.0 + (k + 1) as f64 * link / 0.5;
        assert!(
            (t - expect).abs() < 1e-9,
            "crossing {k}: {t} against {expect}"
        );
    }
    // commanding again replaces them: stopped at 3 s, nothing ahead
    sim.advance_to_landing(3.0, Landing::Exact).unwrap();
    assert_eq!(sim.pending_breakpoints()[0], b[1]);
    sim.set_input(rate, &[0.0]).unwrap();
    assert_eq!(sim.pending_breakpoints(), &fast_end);
}
