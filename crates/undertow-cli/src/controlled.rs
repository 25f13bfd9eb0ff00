//! `undertow run` of a scene with `controllers: [...]`: the scene on the stepping
//! [`Simulator`] under a [`ControlLoop`] (each sample instant an exact landing and, when a
//! command changes, a breakpoint), every output instant an exact landing too, and each row the
//! scene's columns followed by the controllers' (`<name>.<column>`, docs/outputs.md).

use anyhow::{anyhow, Result};
use undertow_control::ControlLoop;
use undertow_graph::{Builder, Recorder};
use undertow_ode::{Failure, FailureReason, Flow, Stats};
use undertow_scene::Simulation;
use undertow_sim::{SimError, Simulator};

/// A scene's controllers, built on its simulator (which holds the scene's graph until
/// [`Controlled::run`] gives it back).
pub struct Controlled {
    sim: Simulator,
    ctl: ControlLoop,
    columns: Vec<String>,
}

impl Controlled {
    /// `None` for a scene without controllers. Takes the graph out of `scene` until
    /// [`Controlled::run`].
    pub fn new(scene: &mut Simulation) -> Result<Option<Self>> {
        if scene.controllers.is_empty() {
            return Ok(None);
        }
        let empty = Builder::new(scene.graph.env().clone()).finish();
        let graph = std::mem::replace(&mut scene.graph, empty);
        let mut sim = Simulator::starting_at(graph, scene.method.clone(), scene.span.t0)
            .map_err(|e| anyhow!("{e}"))?;
        let controllers =
            undertow_control::from_scene(&scene.controllers, &sim).map_err(|e| anyhow!("{e}"))?;
        let t0 = scene.span.t0;
        let ctl = ControlLoop::new(controllers, t0).map_err(|m| anyhow!("controllers: {m}"))?;
        let mut columns = sim.graph().columns().to_vec();
        columns.extend(ctl.columns());
        Ok(Some(Self { sim, ctl, columns }))
    }

    /// The columns of a row: the scene's, then each controller's.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Runs to the end of `scene.span`, handing `rec` a row at every output instant and the
    /// time after every control interval; gives the graph back to `scene`. Sensor reads that
    /// needed an evaluation are counted in `rhs_evals`.
    pub fn run<R: Recorder>(self, scene: &mut Simulation, rec: &mut R) -> Result<Stats, Failure> {
        let Self {
            mut sim, mut ctl, ..
        } = self;
        let result = run_loop(&mut sim, &mut ctl, scene, rec);
        let mut stats = sim.stats();
        stats.rhs_evals += sim.sensor_evals();
        scene.graph = sim.into_graph();
        result.map(|()| stats).map_err(|e| Failure { stats, ..e })
    }
}

fn failure(t: f64, e: SimError) -> Failure {
    match e {
        SimError::Integration(f) => f,
        other => Failure {
            t,
            reason: FailureReason::InvalidSettings(other.to_string()),
            stats: Stats::default(),
        },
    }
}

/// The control loop from output instant to output instant.
fn run_loop<R: Recorder>(
    sim: &mut Simulator,
    ctl: &mut ControlLoop,
    scene: &Simulation,
    rec: &mut R,
) -> Result<(), Failure> {
    let t0 = scene.span.t0;
    let mut row: Vec<f64> = Vec::new();
    let mut y: Vec<f64> = Vec::new();
    let outputs: Vec<f64> = scene
        .span
        .outputs
        .iter()
        .copied()
        .filter(|&t| t >= t0 && t <= scene.span.t_end)
        .chain([scene.span.t_end])
        .collect();
    let mut last = f64::NEG_INFINITY;
    for t_out in outputs {
        if t_out <= last {
            continue;
        }
        ctl.run_until(sim, t_out).map_err(|e| failure(sim.t(), e))?;
        if rec.step(sim.t()) == Flow::Stop {
            return Ok(());
        }
        last = t_out;
        if !scene.span.outputs.contains(&t_out) {
            continue;
        }
        let t = sim.t();
        row.clear();
        row.extend_from_slice(sim.row().map_err(|e| failure(t, e))?);
        let n = row.len();
        row.resize(n + ctl.width(), 0.0);
        ctl.outputs(&mut row[n..]);
        y.clear();
        y.extend_from_slice(sim.y());
        if rec.row(sim.graph(), t, &y, &row) == Flow::Stop {
            return Ok(());
        }
    }
    Ok(())
}
