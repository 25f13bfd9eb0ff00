//! Controllers: a small [`Controller`] trait (read sensors, write inputs, at the controller's
//! own sample period, zero-order hold), the loop that runs controllers on a
//! [`Simulator`] ([`ControlLoop`]: every sample instant is an exact landing and, when an input
//! changes, a breakpoint of the integrator, not a restart), and shipped controllers:
//! [`Pid`] (any sensor channel to any input channel) and [`StationKeeping`] (x, y, z and
//! heading of a body through its own thrust allocation).
#![warn(missing_docs)]

mod autopilot;
mod pid;
mod scene;
mod sensors;
mod station;
mod winch;

pub use autopilot::{Autopilot, Axis, AxisGains};
pub use pid::{Pid, PidGains};
pub use scene::from_scene;
pub use sensors::{SensorModel, Sensors};
pub use station::{StationKeeping, StationKeepingGains};
use undertow_sim::{Landing, SimError, Simulator};
pub use winch::{height, ConstantTension, DrumLimits, HeaveCompensation};

/// A discrete-time controller. [`ControlLoop`] calls [`Controller::update`] at `t0 + k T`
/// (T = [`Controller::period`]); what it writes is held until its next sample.
pub trait Controller: Send {
    /// The sample period T \[s\], > 0.
    fn period(&self) -> f64;
    /// Reads the sensors and writes the inputs at sample instant `t` \[s\].
    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError>;
    /// Its name: its output columns are `<name>.<column>`.
    fn name(&self) -> &str {
        ""
    }
    /// Names of what it reports (commands, saturation), in the order of
    /// [`Controller::outputs`]; default none.
    fn columns(&self) -> Vec<String> {
        Vec::new()
    }
    /// Writes what it reports after its last update, one value per column.
    fn outputs(&self, _out: &mut [f64]) {}
}

/// A controller [`ControlLoop::new`] cannot run: its sample period is not a finite positive
/// number.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("controller {index}: period = {period} s, expected a finite period > 0")]
pub struct PeriodError {
    /// The controller's index in the loop's list.
    pub index: usize,
    /// Its period \[s\].
    pub period: f64,
}

/// Runs controllers on a simulator: each controller's sample instants are exact landings of the
/// integrator, and their input changes breakpoints (the integrator keeps its step size and
/// controller memory across them).
pub struct ControlLoop {
    controllers: Vec<Box<dyn Controller>>,
    /// The next sample instant of each controller (index `k` of `t0 + k T`).
    next: Vec<u64>,
    t0: f64,
    /// How many columns each controller reports.
    widths: Vec<usize>,
}

impl ControlLoop {
    /// A loop over `controllers`, their first samples at `t0` \[s\]. Periods must be finite and
    /// positive (an error names the controller's index and period).
    pub fn new(controllers: Vec<Box<dyn Controller>>, t0: f64) -> Result<Self, PeriodError> {
        for (index, c) in controllers.iter().enumerate() {
            let period = c.period();
            if !(period > 0.0 && period.is_finite()) {
                return Err(PeriodError { index, period });
            }
        }
        Ok(Self {
            next: vec![0; controllers.len()],
            widths: controllers.iter().map(|c| c.columns().len()).collect(),
            controllers,
            t0,
        })
    }

    fn instant(&self, i: usize) -> f64 {
        self.t0 + self.next[i] as f64 * self.controllers[i].period()
    }

    /// How many columns [`ControlLoop::outputs`] writes.
    pub fn width(&self) -> usize {
        self.widths.iter().sum()
    }

    /// The columns of every controller, each `<name>.<column>`, in the order of
    /// [`ControlLoop::outputs`].
    pub fn columns(&self) -> Vec<String> {
        self.controllers
            .iter()
            .flat_map(|c| {
                let name = c.name().to_string();
                c.columns().into_iter().map(move |k| format!("{name}.{k}"))
            })
            .collect()
    }

    /// What every controller reports after its last update, one value per column of
    /// [`ControlLoop::columns`].
    pub fn outputs(&self, out: &mut [f64]) {
        let mut at = 0;
        for (c, &n) in self.controllers.iter().zip(&self.widths) {
            c.outputs(&mut out[at..at + n]);
            at += n;
        }
    }

    /// Runs the simulator and the controllers until `t_end` \[s\].
    pub fn run_until(&mut self, sim: &mut Simulator, t_end: f64) -> Result<(), SimError> {
        loop {
            let t = sim.t();
            for i in 0..self.controllers.len() {
                // A sample within a few ulp of t is this one (k T carries rounding).
                if self.instant(i) <= t + 4.0 * f64::EPSILON * t.abs().max(1.0) {
                    self.controllers[i].update(t, sim)?;
                    self.next[i] += 1;
                }
            }
            if t >= t_end {
                return Ok(());
            }
            let next = (0..self.controllers.len())
                .map(|i| self.instant(i))
                .fold(t_end, f64::min);
            sim.advance_to_landing(next, Landing::Exact)?;
        }
    }
}
