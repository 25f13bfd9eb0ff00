//! Controllers: a small [`Controller`] trait (read sensors, write inputs, at the controller's
//! own sample period, zero-order hold), the loop that runs controllers on a
//! [`Simulator`] ([`ControlLoop`]: every sample instant is an exact landing and, when an input
//! changes, a breakpoint of the integrator, not a restart), and shipped controllers:
//! [`Pid`] (any sensor channel to any input channel) and [`StationKeeping`] (x, y, z and
//! heading of a body through its own thrust allocation).
#![warn(missing_docs)]

mod pid;
mod station;

pub use pid::{Pid, PidGains};
pub use station::{StationKeeping, StationKeepingGains};
use undertow_sim::{Landing, SimError, Simulator};

/// A discrete-time controller. [`ControlLoop`] calls [`Controller::update`] at `t0 + k T`
/// (T = [`Controller::period`]); what it writes is held until its next sample.
pub trait Controller: Send {
    /// The sample period T \[s\], > 0.
    fn period(&self) -> f64;
    /// Reads the sensors and writes the inputs at sample instant `t` \[s\].
    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError>;
}

/// Runs controllers on a simulator: each controller's sample instants are exact landings of the
/// integrator, and their input changes breakpoints (the integrator keeps its step size and
/// controller memory across them).
pub struct ControlLoop {
    controllers: Vec<Box<dyn Controller>>,
    /// The next sample instant of each controller (index `k` of `t0 + k T`).
    next: Vec<u64>,
    t0: f64,
}

impl ControlLoop {
    /// A loop over `controllers`, their first samples at `t0` \[s\]. Periods must be finite and
    /// positive (an error names the controller's index and period).
    pub fn new(controllers: Vec<Box<dyn Controller>>, t0: f64) -> Result<Self, String> {
        for (i, c) in controllers.iter().enumerate() {
            let p = c.period();
            if !(p > 0.0 && p.is_finite()) {
                return Err(format!(
                    "controller {i}: period = {p} s, expected a finite period > 0"
                ));
            }
        }
        Ok(Self {
            next: vec![0; controllers.len()],
            controllers,
            t0,
        })
    }

    fn instant(&self, i: usize) -> f64 {
        self.t0 + self.next[i] as f64 * self.controllers[i].period()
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
