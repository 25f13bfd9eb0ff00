//! Heading and depth autopilots: one axis each, a PID on the error to a reference model's
//! set-point (the critically damped filter of [`crate::station`]), with a limit and
//! conditional integration, written into the body's `force` input (FLU) beside what other
//! controllers write there (each autopilot replaces only its own channel).
//!
//! Heading: ψ from `<body>.pose`, ψ̇ = (q sin φ + r cos φ) / cos θ from `<body>.velocity`,
//! the error wrapped to (−π, π]; output N [N m] (channel 5).
//! Depth: z (world) from `<body>.pose`, ż = −sin θ u + cos θ sin φ v + cos θ cos φ w; the
//! law's world-vertical force F is written as the body-axis heave force Z = F / (cos φ cos θ)
//! (channel 2), whose vertical part is F; |F| <= `f_max`.

use crate::sensors::Sensors;
use crate::station::{reference_step, wrap};
use crate::Controller;
use undertow_sim::{InputId, SensorId, SimError, Simulator};

/// Gains, limit and reference model of one autopilot axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisGains {
    /// Proportional gain [output unit / (m or rad)].
    pub kp: f64,
    /// Integral gain [output unit / ((m or rad) s)].
    pub ki: f64,
    /// Derivative gain [output unit s / (m or rad)].
    pub kd: f64,
    /// Largest |output| \[N or N m\].
    pub limit: f64,
    /// Reference model natural frequency [rad/s] (infinite: the raw set-point).
    pub omega_ref: f64,
}

/// Which axis an [`Autopilot`] holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Heading ψ \[rad\] (yaw moment).
    Heading,
    /// World z \[m\] (vertical force).
    Depth,
}

/// A heading or depth autopilot (see the module docs).
pub struct Autopilot {
    name: String,
    axis: Axis,
    gains: AxisGains,
    period: f64,
    pose: SensorId,
    velocity: SensorId,
    force: InputId,
    /// Set-point: heading \[rad\] or z \[m\] world.
    pub setpoint: f64,
    reference: Option<(f64, f64)>,
    integral: f64,
    command: f64,
    saturated: bool,
    /// How the controller sees its sensors.
    pub sensors: Sensors,
    u: [f64; 6],
}

impl Autopilot {
    /// An autopilot holding `axis` of body `body` at `setpoint` with period `period` \[s\].
    pub fn new(
        sim: &Simulator,
        name: &str,
        body: &str,
        axis: Axis,
        setpoint: f64,
        gains: AxisGains,
        period: f64,
    ) -> Result<Self, SimError> {
        Ok(Self {
            name: name.to_string(),
            axis,
            gains,
            period,
            pose: sim.sensor_id(&format!("{body}.pose"))?,
            velocity: sim.sensor_id(&format!("{body}.velocity"))?,
            force: sim.input(&format!("{body}.force"))?,
            setpoint,
            reference: None,
            integral: 0.0,
            command: 0.0,
            saturated: false,
            sensors: Sensors::new(),
            u: [0.0; 6],
        })
    }

    /// The last output: N [N m] (heading) or the vertical force F \[N\] (depth).
    pub fn command(&self) -> f64 {
        self.command
    }

    /// Whether the last output hit its limit.
    pub fn saturated(&self) -> bool {
        self.saturated
    }
}

impl Controller for Autopilot {
    fn period(&self) -> f64 {
        self.period
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn columns(&self) -> Vec<String> {
        let c = match self.axis {
            Axis::Heading => "yaw_moment",
            Axis::Depth => "heave_force",
        };
        vec![c.into(), "reference".into(), "saturated".into()]
    }

    fn outputs(&self, out: &mut [f64]) {
        out[0] = self.command;
        out[1] = self.reference.map_or(self.setpoint, |r| r.0);
        out[2] = f64::from(u8::from(self.saturated));
    }

    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let mut p = [0.0; 6];
        p.copy_from_slice(self.sensors.read(sim, self.pose, t)?);
        let mut nu = [0.0; 6];
        nu.copy_from_slice(self.sensors.read(sim, self.velocity, t)?);
        let (phi, theta) = (p[3], p[4]);
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let heading = self.axis == Axis::Heading;
        let (x, xdot) = if heading {
            (p[5], (nu[4] * sp + nu[5] * cp) / ct)
        } else {
            (p[2], -st * nu[0] + ct * sp * nu[1] + ct * cp * nu[2])
        };
        let g = self.gains;
        let (xd, vd) = reference_step(
            self.reference,
            x,
            self.setpoint,
            g.omega_ref,
            self.period,
            heading,
        );
        self.reference = Some((xd, vd));
        let e = if heading { wrap(xd - x) } else { xd - x };
        let raw = g.kp * e + g.ki * self.integral + g.kd * (vd - xdot);
        let u = raw.clamp(-g.limit, g.limit);
        self.saturated = raw != u;
        if !self.saturated || raw * e < 0.0 {
            self.integral += e * self.period;
        }
        self.command = u;
        self.u.copy_from_slice(sim.input_values(self.force));
        if heading {
            self.u[5] = u;
        } else {
            self.u[2] = u / (cp * ct);
        }
        sim.set_input(self.force, &self.u)
    }
}
