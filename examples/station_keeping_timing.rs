//! The Rust side of `examples/python/station_keeping.py`'s benchmark: one closed-loop case of
//! the ROV station keeping (the shipped `StationKeeping` at 10 Hz on the `Simulator`, exact
//! landings at the samples), timed, printed as one JSON line so that the Python script can set
//! it beside its numpy controller on the same scene.
//!
//! `cargo run --release --example station_keeping_timing -- [SCENE.ron] [DURATION]`

use std::time::Instant;

use anyhow::{anyhow, Result};
use undertow::control::{Controller, StationKeeping, StationKeepingGains};
use undertow::sim::{Landing, Simulator};

/// Sample time [s], gains and set-point of the station-keeping case (docs/control.md's cost
/// case: kp = 150 N/m, kd = 300 N s/m, ki = 20 N/(m s), 8 m downstream of the start).
const DT: f64 = 0.1;
const TARGET: [f64; 4] = [-7.8, 0.0, -20.2, 0.0];
const GAINS: StationKeepingGains = StationKeepingGains {
    kp: 150.0,
    ki: 20.0,
    kd: 300.0,
    kp_yaw: 20.0,
    ki_yaw: 0.0,
    kd_yaw: 10.0,
    f_max: 60.0,
    n_max: 20.0,
    omega_ref: f64::INFINITY,
};

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let file = args.next().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/scenes/tethered_rov.ron"
        )
        .to_string()
    });
    let duration: f64 = args.next().map_or(Ok(60.0), |d| d.parse())?;
    let start = Instant::now();
    let scene = undertow::scene::load(std::path::Path::new(&file)).map_err(|e| anyhow!("{e}"))?;
    let built = undertow::scene::build(&scene).map_err(|e| anyhow!("{e}"))?;
    let mut sim = Simulator::new(built.graph, built.method).map_err(|e| anyhow!("{e}"))?;
    let mut sk = StationKeeping::new(&sim, "rov", TARGET, GAINS, DT).map_err(|e| anyhow!("{e}"))?;
    let pose = sim.sensor_id("rov.pose").map_err(|e| anyhow!("{e}"))?;
    let samples = (duration / DT).round() as u64;
    for k in 0..=samples {
        sk.update(k as f64 * DT, &mut sim)
            .map_err(|e| anyhow!("{e}"))?;
        if k < samples {
            sim.advance_to_landing((k + 1) as f64 * DT, Landing::Exact)
                .map_err(|e| anyhow!("{e}"))?;
        }
    }
    let p = sim.sensor(pose).map_err(|e| anyhow!("{e}"))?.to_vec();
    let wall = start.elapsed().as_secs_f64();
    let s = sim.stats();
    println!(
        "{{\"wall_s\": {wall}, \"rhs_evals\": {}, \"sensor_evals\": {}, \"accepted\": {}, \
         \"pose\": {p:?}}}",
        s.rhs_evals,
        sim.sensor_evals(),
        s.accepted
    );
    Ok(())
}
