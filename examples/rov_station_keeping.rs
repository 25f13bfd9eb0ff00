//! A control-design experiment: a BlueROV2 Heavy on a 30 m tether from a fixed deck point holds
//! station 8 m downstream of its start against a 0.3 m/s current, with a PID position
//! controller whose desired force (limited to 60 N, with the integrator held while the limit
//! is reached) is allocated to the eight thrusters every 0.1 s (zero-order hold). The gains are swept in parallel (rayon), each case run twice: with the tether
//! modelled (ACEAM, exact regulator) and with the tether left out, so that the table shows what
//! the tether costs the controller: its steady pull, and the error it leaves.
//!
//! `cargo run --release --example rov_station_keeping`
//!
//! The loop is the library's: `Graph::set_inputs` sets the thruster commands (held until set
//! again), `undertow::graph::run` integrates one control interval, the last output row gives
//! the pose and velocity the controller reads.

use anyhow::{anyhow, Result};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use undertow::body::frames::flu6_to_frd;
use undertow::body::{presets, Allocator, BodyModel, Vector6};
use undertow::graph::{Graph, Recorder};
use undertow::ode::{Flow, Span};
use undertow::scene::SceneFile;

/// The controller's sample time [s].
const DT: f64 = 0.1;
/// How long each case runs [s], and the window the errors are measured over (after the
/// transient) [s].
const DURATION: f64 = 60.0;
const SETTLED: f64 = 30.0;
/// The largest horizontal or vertical force the controller asks for [N]: about what the
/// thrusters give in every direction, so that the allocation is never asked the impossible
/// (which would upset the heading and attitude it must also hold).
const F_MAX: f64 = 60.0;

/// The last output row of an interval.
#[derive(Default)]
struct LastRow(Vec<f64>);

impl Recorder for LastRow {
    fn row(&mut self, _graph: &mut Graph, _t: f64, _y: &[f64], row: &[f64]) -> Flow {
        self.0.clear();
        self.0.extend_from_slice(row);
        Flow::Continue
    }
}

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
}

fn column(graph: &Graph, name: &str) -> Result<usize> {
    graph
        .columns()
        .iter()
        .position(|c| c == name)
        .ok_or_else(|| anyhow!("no output column {name}"))
}

/// One closed-loop run of `scene` with `gains`, holding the ROV at `target` (world, m).
fn run(scene: &SceneFile, gains: Gains, target: Vector3<f64>) -> Result<Outcome> {
    let mut sim = undertow::scene::build(scene).map_err(|e| anyhow!("{e}"))?;
    let g = &mut sim.graph;
    let cols: Vec<usize> = [
        "rov.x", "rov.y", "rov.z", "rov.yaw", "rov.u", "rov.v", "rov.w", "rov.r",
    ]
    .iter()
    .map(|c| column(g, c))
    .collect::<Result<_>>()?;
    let model = BodyModel::new(presets::bluerov2_heavy()).map_err(|e| anyhow!("{e}"))?;
    let thrusters = model.thrusters();
    let mut alloc = Allocator::new(thrusters, None).map_err(|e| anyhow!("{e}"))?;
    let mut thrust = vec![0.0; thrusters.len()];
    let mut commands = vec![0.0; thrusters.len()];
    let mut y = g.initial_state();
    let mut last = LastRow::default();
    let (mut integral, mut t, mut evals) = (Vector3::zeros(), 0.0, 0);
    let (mut sq, mut n, mut worst, mut fx_sum) = (0.0, 0usize, 0.0f64, 0.0);
    // the pose at t = 0
    let span = Span {
        t0: 0.0,
        t_end: 1e-9,
        breakpoints: Vec::new(),
        outputs: vec![1e-9],
    };
    undertow::graph::run(g, &sim.method, &span, &mut y, &mut last).map_err(|f| anyhow!("{f}"))?;
    while t < DURATION - 1e-9 {
        let r = &last.0;
        let p = Vector3::new(r[cols[0]], r[cols[1]], r[cols[2]]);
        let yaw = r[cols[3]];
        let rot = Matrix3::new(
            yaw.cos(),
            -yaw.sin(),
            0.0,
            yaw.sin(),
            yaw.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        // body FLU velocities to world (roll and pitch stay small: restoring keeps them so)
        let v = rot * Vector3::new(r[cols[4]], r[cols[5]], r[cols[6]]);
        let e = target - p;
        let mut f_w = e * gains.kp - v * gains.kd + integral * gains.ki;
        let demand = f_w.norm();
        if demand > F_MAX {
            f_w *= F_MAX / demand;
        } else {
            // integrate only while the demand is met (anti-windup)
            integral += e * DT;
        }
        let f_b = rot.transpose() * f_w;
        // hold the heading with a PD on yaw [N m/rad, N m s/rad]
        let m_z = -20.0 * yaw - 10.0 * r[cols[7]];
        let tau_flu = Vector6::new(f_b.x, f_b.y, f_b.z, 0.0, 0.0, m_z);
        alloc.allocate(&flu6_to_frd(&tau_flu), &mut thrust);
        for (c, (th, &f)) in commands.iter_mut().zip(thrusters.iter().zip(&thrust)) {
            *c = th.command_for_thrust(f);
        }
        g.set_inputs("rov", &commands).map_err(|e| anyhow!(e))?;
        let span = Span {
            t0: t,
            t_end: t + DT,
            breakpoints: Vec::new(),
            outputs: vec![t + DT],
        };
        let stats = undertow::graph::run(g, &sim.method, &span, &mut y, &mut last)
            .map_err(|f| anyhow!("t = {t:.1} s: {f}"))?;
        evals += stats.rhs_evals;
        t += DT;
        if t > SETTLED {
            let err = e.norm();
            sq += err * err;
            n += 1;
            worst = worst.max(err);
            fx_sum += f_w.x;
        }
    }
    Ok(Outcome {
        rms_error: (sq / n as f64).sqrt(),
        max_error: worst,
        mean_force_x: fx_sum / n as f64,
        rhs_evals: evals,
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
    let target = Vector3::new(-7.8, 0.0, -20.2);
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
        "ROV station keeping 8 m downstream against a 0.3 m/s current, PID at {DT} s; errors \
         over {SETTLED}-{DURATION} s"
    );
    println!(
        "| kp, N/m | kd, N s/m | ki, N/(m s) | RMS error with tether, m | max, m | mean x force, N | \
         RMS error without tether, m | mean x force, N | RHS evaluations (tether) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (g, a, b) in &runs {
        match (a, b) {
            (Ok(a), Ok(b)) => println!(
                "| {} | {} | {} | {:.3} | {:.3} | {:.1} | {:.3} | {:.1} | {} |",
                g.kp,
                g.kd,
                g.ki,
                a.rms_error,
                a.max_error,
                a.mean_force_x,
                b.rms_error,
                b.mean_force_x,
                a.rhs_evals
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
