//! A control-design experiment: a BlueROV2 Heavy on a 30 m tether from a fixed deck point holds
//! station 8 m downstream of its start against a 0.3 m/s current, under the shipped
//! `StationKeeping` controller at 10 Hz (zero-order hold): a nonlinear PID in body axes on a
//! smoothed set-point, its force (limited to 60 N) allocated by the body to its eight
//! thrusters. The gains are swept in parallel (rayon), each case run twice: with the tether
//! modelled (ACEAM, exact regulator) and with it left out, so that the table shows what the
//! tether costs the controller (its steady pull, and the error it leaves), and the cost of the
//! closed loop in RHS evaluations against the same scene open loop.
//!
//! `cargo run --release --example rov_station_keeping`
//!
//! The loop is the library's: `Simulator` (inputs and sensors by name, the integrator kept warm
//! across control intervals) and a `Controller` sampled every 0.1 s (`ControlLoop` runs
//! controllers the same way; here the loop is written out to read the controller's force).

use anyhow::{anyhow, Result};
use rayon::prelude::*;
use undertow::control::{Controller, StationKeeping, StationKeepingGains};
use undertow::scene::SceneFile;
use undertow::sim::{Landing, Simulator};

/// The controller's sample time [s].
const DT: f64 = 0.1;
/// How long each case runs [s], and the start of the window the errors are measured over.
const DURATION: f64 = 60.0;
const SETTLED: f64 = 30.0;

#[derive(Clone, Copy)]
struct Gains {
    /// proportional [N/m], derivative [N s/m], integral [N/(m s)]
    kp: f64,
    kd: f64,
    ki: f64,
}

struct Outcome {
    rms_error: f64,
    max_error: f64,
    mean_force_x: f64,
    rhs_evals: u64,
    open_loop_evals: u64,
}

fn simulator(scene: &SceneFile) -> Result<Simulator> {
    let built = undertow::scene::build(scene).map_err(|e| anyhow!("{e}"))?;
    Simulator::new(built.graph, built.method).map_err(|e| anyhow!("{e}"))
}

/// One closed-loop run of `scene` with `gains`, holding the ROV at `target` (world, m).
fn run(scene: &SceneFile, gains: Gains, target: [f64; 3]) -> Result<Outcome> {
    let mut open = simulator(scene)?;
    open.advance_to(DURATION).map_err(|e| anyhow!("{e}"))?;
    let mut sim = simulator(scene)?;
    let sk_gains = StationKeepingGains {
        kp: gains.kp,
        ki: gains.ki,
        kd: gains.kd,
        kp_yaw: 20.0,
        ki_yaw: 0.0,
        kd_yaw: 10.0,
        f_max: 60.0,
        n_max: 20.0,
        omega_ref: f64::INFINITY,
    };
    let pose = sim.sensor_id("rov.pose").map_err(|e| anyhow!("{e}"))?;
    let sk = StationKeeping::new(
        &sim,
        "rov",
        [target[0], target[1], target[2], 0.0],
        sk_gains,
        DT,
    )
    .map_err(|e| anyhow!("{e}"))?;
    let mut sk = sk;
    let (mut sq, mut n, mut worst, mut fx_sum) = (0.0, 0usize, 0.0f64, 0.0);
    // The controller samples at k DT (zero-order hold): each sample instant is an exact landing
    // of the integrator and, as the command changes, a breakpoint (not a restart).
    let mut k = 0u64;
    loop {
        let t = k as f64 * DT;
        sk.update(t, &mut sim).map_err(|e| anyhow!("{e}"))?;
        if t > SETTLED {
            let p = sim.sensor(pose).map_err(|e| anyhow!("{e}"))?;
            let err = ((target[0] - p[0]).powi(2)
                + (target[1] - p[1]).powi(2)
                + (target[2] - p[2]).powi(2))
            .sqrt();
            let f = sk.force();
            fx_sum += p[5].cos() * f[0] - p[5].sin() * f[1];
            sq += err * err;
            n += 1;
            worst = worst.max(err);
        }
        if t >= DURATION - 1e-9 {
            break;
        }
        k += 1;
        sim.advance_to_landing(k as f64 * DT, Landing::Exact)
            .map_err(|e| anyhow!("t = {t:.1} s: {e}"))?;
    }
    Ok(Outcome {
        rms_error: (sq / n as f64).sqrt(),
        max_error: worst,
        mean_force_x: fx_sum / n as f64,
        rhs_evals: sim.stats().rhs_evals + sim.sensor_evals(),
        open_loop_evals: open.stats().rhs_evals,
    })
}

fn main() -> Result<()> {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/tethered_rov.ron"
    );
    let mut with_tether =
        undertow::scene::load(std::path::Path::new(file)).map_err(|e| anyhow!("{e}"))?;
    with_tether.duration = DURATION;
    let mut free = with_tether.clone();
    free.tethers.clear();
    // 8 m downstream of the start, at the start depth
    let target = [-7.8, 0.0, -20.2];
    let mut cases = Vec::new();
    for kp in [50.0, 150.0, 400.0] {
        for kd in [100.0, 300.0] {
            for ki in [0.0, 20.0] {
                cases.push(Gains { kp, kd, ki });
            }
        }
    }
    let runs: Vec<(Gains, Result<Outcome>, Result<Outcome>)> = cases
        .par_iter()
        .map(|&g| (g, run(&with_tether, g, target), run(&free, g, target)))
        .collect();
    println!(
        "ROV station keeping 8 m downstream against a 0.3 m/s current, StationKeeping at {DT} s; \
         errors over {SETTLED}-{DURATION} s"
    );
    println!(
        "| kp, N/m | kd, N s/m | ki, N/(m s) | RMS error with tether, m | max, m | mean x force, N | \
         RMS error without tether, m | mean x force, N | RHS evaluations closed / open loop (tether) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (g, a, b) in &runs {
        match (a, b) {
            (Ok(a), Ok(b)) => println!(
                "| {} | {} | {} | {:.3} | {:.3} | {:.1} | {:.3} | {:.1} | {} / {} = {:.3} |",
                g.kp,
                g.kd,
                g.ki,
                a.rms_error,
                a.max_error,
                a.mean_force_x,
                b.rms_error,
                b.mean_force_x,
                a.rhs_evals,
                a.open_loop_evals,
                a.rhs_evals as f64 / a.open_loop_evals as f64
            ),
            (a, b) => println!(
                "| {} | {} | {} | {} | | | {} | | |",
                g.kp,
                g.kd,
                g.ki,
                a.as_ref().err().map_or("ok".into(), |e| e.to_string()),
                b.as_ref().err().map_or("ok".into(), |e| e.to_string())
            ),
        }
    }
    Ok(())
}
