//! The two-link DP scene runs under its controllers: the ROV reaches and holds its point (within
//! 0.3 m over the last 5 s) while the cage is lowered 10 m. Prints the wall and CPU time of one
//! control interval (0.1 s of the ROV's loop), a measurement, not an assertion.

use undertow_control::{from_scene, ControlLoop};
use undertow_sim::Simulator;

/// User + system CPU time of this process \[s\] (Linux /proc; None elsewhere).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // fields 14 and 15 of stat (utime, stime) in clock ticks (USER_HZ = 100 on Linux)
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

#[test]
fn two_link_dp_holds_the_rov_while_the_cage_is_lowered() {
    let path = format!(
        "{}/../../assets/scenes/two_link_dp.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let scene = undertow_scene::load_simulation(
        std::path::Path::new(&path),
        &undertow_scene::Limits::default(),
        false,
    )
    .unwrap();
    let t_end = scene.span.t_end;
    let mut sim = Simulator::new(scene.graph, scene.method).unwrap();
    let rov = sim.sensor_id("rov.position").unwrap();
    let cage = sim.sensor_id("cage.z").unwrap();
    let controllers = from_scene(&scene.controllers, &sim).unwrap();
    let mut ctl = ControlLoop::new(controllers, 0.0).unwrap();
    let (wall, cpu) = (std::time::Instant::now(), cpu_seconds());
    let n = (t_end / 0.1).round() as usize;
    let mut worst: f64 = 0.0;
    for k in 1..=n {
        let t = k as f64 * 0.1;
        ctl.run_until(&mut sim, t).unwrap();
        if t >= t_end - 5.0 {
            let p = sim.sensor(rov).unwrap();
            let e = ((p[0] + 4.8).powi(2) + p[1].powi(2) + (p[2] + 81.2).powi(2)).sqrt();
            worst = worst.max(e);
        }
    }
    let wall = wall.elapsed().as_secs_f64();
    let cpu = cpu.zip(cpu_seconds()).map(|(a, b)| b - a);
    let z = sim.sensor(cage).unwrap()[0];
    println!(
        "two_link_dp: {n} control intervals of 0.1 s: wall {:.3} ms, CPU {} per interval; \
         RHS evaluations {} ({:.0} per interval); ROV error over the last 5 s <= {worst:.3} m; \
         cage z {z:.2} m",
        1e3 * wall / n as f64,
        cpu.map_or("n/a".into(), |c| format!("{:.3} ms", 1e3 * c / n as f64)),
        sim.stats().rhs_evals,
        sim.stats().rhs_evals as f64 / n as f64
    );
    assert!(worst < 0.3, "{worst}");
    // lowered by the winch: 60 m -> 70 m released (the ramp at 0.5 m/s^2 loses 0.25 m)
    assert!(z < -69.5 && z > -71.0, "{z}");
}
