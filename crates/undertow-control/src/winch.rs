//! Winch control as launch-and-recovery systems have it, written to a tether's `winch_rate`
//! input [m/s] (positive pays out):
//!
//! - [`ConstantTension`]: pays out when the tension is above the set value and hauls in when
//!   below, `rate = kp (T − T_set) + ki ∫ (T − T_set) dt`, limited to `max_rate` (the integral
//!   frozen while limited, unless the error drives the rate back inside).
//! - [`HeaveCompensation`]: pays out at the vertical speed of the drum's mount on its body,
//!   so that the far end of the tether stays still while the body heaves. The mount's height
//!   `z_m = z + e_z · R r` (R: body FLU to world from the pose, which includes a vessel's
//!   wave-frequency motion; r: the mount's offset) is sampled, and the command over the coming
//!   interval is its mean speed there, predicted to second order from the last three samples:
//!   `rate = gain (2 z_k − 3 z_{k−1} + z_{k−2}) / T` (first order at the second sample, 0 at
//!   the first). Over an interval the drum then pays out the mount's rise with an error
//!   O(T³ z'''), where a zero-order hold of the measured speed would leave O(T² z'').
//!
//! Both keep the released length within the drum's limits: the rate towards a limit is at
//! most `sqrt(2 a d)` at a distance `d` from it (the speed the drum, at its acceleration limit
//! `a`, can stop from within `d`; 0 at the limit without an acceleration limit).

use crate::sensors::Sensors;
use crate::Controller;
use undertow_sim::{InputId, SensorId, SimError, Simulator};

/// The drum a winch controller drives: its length limits \[m\], acceleration and speed limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrumLimits {
    /// Shortest released length \[m\].
    pub min_length: f64,
    /// Longest released length \[m\].
    pub max_length: f64,
    /// Acceleration limit [m/s^2] (`None`: none).
    pub max_accel: Option<f64>,
    /// Speed limit [m/s] (infinite: none).
    pub max_rate: f64,
}

impl DrumLimits {
    /// `rate` [m/s] limited to the speed limit and, near a length limit, to what the drum
    /// can stop from before it.
    pub fn limit(&self, rate: f64, paid_out: f64) -> f64 {
        let rate = rate.clamp(-self.max_rate, self.max_rate);
        let stop = |d: f64| match self.max_accel {
            Some(a) => (2.0 * a * d.max(0.0)).sqrt(),
            None if d > 0.0 => f64::INFINITY,
            None => 0.0,
        };
        if rate > 0.0 {
            rate.min(stop(self.max_length - paid_out))
        } else {
            rate.max(-stop(paid_out - self.min_length))
        }
    }
}

/// Constant-tension control of a winch (see the module docs).
pub struct ConstantTension {
    name: String,
    period: f64,
    tension: SensorId,
    paid_out: SensorId,
    rate: InputId,
    /// Set tension \[N\].
    pub setpoint: f64,
    kp: f64,
    ki: f64,
    limits: DrumLimits,
    integral: f64,
    command: f64,
    measured: f64,
    saturated: bool,
    /// How the controller sees its sensors.
    pub sensors: Sensors,
}

impl ConstantTension {
    /// Holds sensor `tension` (a tether tension \[N\]) of `tether` at `setpoint` \[N\] with the
    /// gains `kp` [(m/s)/N] and `ki` [(m/s)/(N s)] at period `period` \[s\].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        sim: &Simulator,
        name: &str,
        tether: &str,
        tension: &str,
        setpoint: f64,
        (kp, ki): (f64, f64),
        limits: DrumLimits,
        period: f64,
    ) -> Result<Self, SimError> {
        Ok(Self {
            name: name.to_string(),
            period,
            tension: sim.sensor_id(tension)?,
            paid_out: sim.sensor_id(&format!("{tether}.paid_out"))?,
            rate: sim.input(&format!("{tether}.winch_rate"))?,
            setpoint,
            kp,
            ki,
            limits,
            integral: 0.0,
            command: 0.0,
            measured: 0.0,
            saturated: false,
            sensors: Sensors::new(),
        })
    }
}

impl Controller for ConstantTension {
    fn period(&self) -> f64 {
        self.period
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn columns(&self) -> Vec<String> {
        vec!["rate".into(), "tension".into(), "saturated".into()]
    }

    fn outputs(&self, out: &mut [f64]) {
        out[..3].copy_from_slice(&[
            self.command,
            self.measured,
            f64::from(u8::from(self.saturated)),
        ]);
    }

    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let tension = self.sensors.read(sim, self.tension, t)?[0];
        let paid = self.sensors.read(sim, self.paid_out, t)?[0];
        let e = tension - self.setpoint;
        let raw = self.kp * e + self.ki * self.integral;
        let u = self.limits.limit(raw, paid);
        self.saturated = u != raw;
        if !self.saturated || raw * e < 0.0 {
            self.integral += e * self.period;
        }
        self.command = u;
        self.measured = tension;
        sim.set_input(self.rate, &[u])
    }
}

/// Heave compensation of a winch on a body (see the module docs).
pub struct HeaveCompensation {
    name: String,
    period: f64,
    pose: SensorId,
    paid_out: SensorId,
    rate: InputId,
    offset: [f64; 3],
    /// Fraction of the mount's vertical speed paid out.
    pub gain: f64,
    limits: DrumLimits,
    command: f64,
    heave_rate: f64,
    /// The mount's height at the last two samples \[m\], latest first.
    heights: [Option<f64>; 2],
    /// How the controller sees its sensors.
    pub sensors: Sensors,
}

impl HeaveCompensation {
    /// Compensates the winch of `tether`, on body `body` at `offset` \[m\] (body FLU), with
    /// period `period` \[s\].
    pub fn new(
        sim: &Simulator,
        name: &str,
        (tether, body, offset): (&str, &str, [f64; 3]),
        gain: f64,
        limits: DrumLimits,
        period: f64,
    ) -> Result<Self, SimError> {
        Ok(Self {
            name: name.to_string(),
            period,
            pose: sim.sensor_id(&format!("{body}.pose"))?,
            paid_out: sim.sensor_id(&format!("{tether}.paid_out"))?,
            rate: sim.input(&format!("{tether}.winch_rate"))?,
            offset,
            gain,
            limits,
            command: 0.0,
            heave_rate: 0.0,
            heights: [None; 2],
            sensors: Sensors::new(),
        })
    }
}

/// The world height \[m\] of a point at `r` \[m\] (body FLU) of a body at `pose` (x, y, z
/// \[m\] world; roll, pitch, yaw \[rad\]).
pub fn height(pose: &[f64], r: [f64; 3]) -> f64 {
    let (sp, cp) = pose[3].sin_cos();
    let (st, ct) = pose[4].sin_cos();
    pose[2] - st * r[0] + ct * sp * r[1] + ct * cp * r[2]
}

impl Controller for HeaveCompensation {
    fn period(&self) -> f64 {
        self.period
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn columns(&self) -> Vec<String> {
        vec!["rate".into(), "mount_speed".into()]
    }

    fn outputs(&self, out: &mut [f64]) {
        out[..2].copy_from_slice(&[self.command, self.heave_rate]);
    }

    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let z = height(self.sensors.read(sim, self.pose, t)?, self.offset);
        let paid = self.sensors.read(sim, self.paid_out, t)?[0];
        let vz = match self.heights {
            [Some(z1), Some(z2)] => (2.0 * z - 3.0 * z1 + z2) / self.period,
            [Some(z1), None] => (z - z1) / self.period,
            _ => 0.0,
        };
        self.heights = [Some(z), self.heights[0]];
        self.heave_rate = vz;
        self.command = self.limits.limit(self.gain * vz, paid);
        sim.set_input(self.rate, &[self.command])
    }
}
