//! A PID from one sensor channel to one input channel, with output limits, anti-windup by
//! conditional integration and a first-order filter on the derivative of the measurement.
//!
//! With `e = r − y` at sample `k` (period T):
//! `u = kp e + I + D`, clamped to `[u_min, u_max]`; `I += ki e T` only when the unclamped `u`
//! is within the limits or `e` drives it back inside (conditional integration);
//! `D = a D − kd (1 − a) (y − y_prev) / T` with `a = tf / (tf + T)` (derivative on the
//! measurement, so a set-point step gives no kick; `tf = 0`: unfiltered).

use crate::sensors::Sensors;
use crate::Controller;
use undertow_sim::{InputId, SensorId, SimError, Simulator};

/// Gains and limits of a [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional gain [input unit / sensor unit].
    pub kp: f64,
    /// Integral gain [input unit / (sensor unit s)].
    pub ki: f64,
    /// Derivative gain [input unit s / sensor unit].
    pub kd: f64,
    /// Time constant of the derivative filter \[s\] (0: none).
    pub tf: f64,
    /// Output limits [input unit].
    pub u_min: f64,
    /// Output limits [input unit].
    pub u_max: f64,
}

/// A PID controller (see the module docs).
pub struct Pid {
    gains: PidGains,
    period: f64,
    sensor: (SensorId, usize),
    input: (InputId, usize),
    /// The input vector written: the other channels hold these values.
    u: Vec<f64>,
    /// Set-point [sensor unit].
    pub setpoint: f64,
    integral: f64,
    derivative: f64,
    y_prev: Option<f64>,
    name: String,
    last: f64,
    saturated: bool,
    /// How the controller sees its sensor.
    pub sensors: Sensors,
}

impl Pid {
    /// A PID at period `period` \[s\] from channel `sensor.1` of `sensor.0` to channel
    /// `input.1` of `input.0` (the other channels of the input keep what they hold, so that
    /// several controllers can share one input).
    pub fn new(
        sim: &Simulator,
        sensor: (SensorId, usize),
        input: (InputId, usize),
        gains: PidGains,
        period: f64,
        setpoint: f64,
    ) -> Result<Self, SimError> {
        let size = sim.input_entry(input.0).size;
        let s_size = sim.sensor_entry(sensor.0).size;
        if input.1 >= size || sensor.1 >= s_size {
            return Err(SimError::Size {
                name: format!(
                    "{} channel {} / {} channel {}",
                    sim.sensor_entry(sensor.0).name,
                    sensor.1,
                    sim.input_entry(input.0).name,
                    input.1
                ),
                expected: size.min(s_size),
                given: input.1.max(sensor.1) + 1,
            });
        }
        Ok(Self {
            gains,
            period,
            sensor,
            input,
            u: vec![0.0; size],
            setpoint,
            integral: 0.0,
            derivative: 0.0,
            y_prev: None,
            name: "pid".into(),
            last: 0.0,
            saturated: false,
            sensors: Sensors::new(),
        })
    }

    /// The same controller named `name` (its output columns are `<name>.<column>`).
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.to_string();
        self
    }

    /// The control law for measurement `y`: the clamped output, updating the integral and the
    /// filtered derivative.
    pub fn control(&mut self, y: f64) -> f64 {
        let g = self.gains;
        let t = self.period;
        let e = self.setpoint - y;
        if let Some(yp) = self.y_prev {
            let a = g.tf / (g.tf + t);
            self.derivative = a * self.derivative - g.kd * (1.0 - a) * (y - yp) / t;
        }
        self.y_prev = Some(y);
        let raw = g.kp * e + self.integral + self.derivative;
        let u = raw.clamp(g.u_min, g.u_max);
        let inside = raw == u;
        self.saturated = !inside;
        self.last = u;
        if inside || (raw > g.u_max && e < 0.0) || (raw < g.u_min && e > 0.0) {
            self.integral += g.ki * e * t;
        }
        u
    }
}

impl Controller for Pid {
    fn period(&self) -> f64 {
        self.period
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn columns(&self) -> Vec<String> {
        vec!["command".into(), "saturated".into()]
    }

    fn outputs(&self, out: &mut [f64]) {
        out[0] = self.last;
        out[1] = f64::from(u8::from(self.saturated));
    }

    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let y = self.sensors.read(sim, self.sensor.0, t)?[self.sensor.1];
        let u = self.control(y);
        self.u.copy_from_slice(sim.input_values(self.input.0));
        self.u[self.input.1] = u;
        sim.set_input(self.input.0, &self.u)
    }
}
