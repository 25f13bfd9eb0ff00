//! Station keeping of a body (x, y, z, heading) in Fossen's DP form: a nonlinear PID in body
//! axes on the error to a smoothed set-point, written as the body's `force` input (FLU), which
//! the body allocates to its own thrusters.
//!
//! Reference model, per axis (x, y, z world; heading ψ): a critically damped second-order
//! filter `ẍ_d = ω² (r − x_d) − 2 ω ẋ_d`, stepped with the sample period (semi-implicit Euler).
//! Law: with `R = R_z(ψ)` (roll and pitch are left to the body's restoring),
//! `e_b = Rᵀ (p_d − p)`, `ė_b = Rᵀ ṗ_d − ν_lin`, and the heading error wrapped to (−π, π],
//! `τ = Kp e + Ki ∫ e dt + Kd ė` for (X, Y, Z) and N. The force (X, Y, Z) is limited to
//! `f_max` in norm and N to `n_max`; while a limit holds the integral is frozen (anti-windup),
//! and [`StationKeeping::saturated`] reports it.

use crate::sensors::Sensors;
use crate::Controller;
use undertow_sim::{InputId, SensorId, SimError, Simulator};

/// Gains, limits and reference model of [`StationKeeping`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationKeepingGains {
    /// Position gains: proportional [N/m], integral [N/(m s)], derivative [N s/m].
    pub kp: f64,
    /// See `kp`.
    pub ki: f64,
    /// See `kp`.
    pub kd: f64,
    /// Heading gains: proportional [N m/rad], integral [N m/(rad s)], derivative [N m s/rad].
    pub kp_yaw: f64,
    /// See `kp_yaw`.
    pub ki_yaw: f64,
    /// See `kp_yaw`.
    pub kd_yaw: f64,
    /// Largest force \[N\] (norm of X, Y, Z) and yaw moment [N m].
    pub f_max: f64,
    /// See `f_max`.
    pub n_max: f64,
    /// Natural frequency of the reference model [rad/s] (infinite: the set-point is used raw).
    pub omega_ref: f64,
}

/// Station keeping of one body (see the module docs).
pub struct StationKeeping {
    gains: StationKeepingGains,
    period: f64,
    pose: SensorId,
    velocity: SensorId,
    force: InputId,
    /// Set-point: x, y, z \[m\] world, heading \[rad\].
    pub target: [f64; 4],
    /// Reference-model state: position / heading and its rate.
    reference: Option<([f64; 4], [f64; 4])>,
    integral: [f64; 4],
    saturated: bool,
    tau: [f64; 6],
    name: String,
    /// How the controller sees its sensors.
    pub sensors: Sensors,
}

/// One sample of the reference model of one axis: from `state` (set-point and its rate; `None`:
/// start at the measurement `x` at rest) towards `target` at natural frequency `omega` [rad/s]
/// over `dt` \[s\] (semi-implicit Euler); an infinite `omega` gives the raw target. `angle`:
/// the error is wrapped to (−π, π].
pub(crate) fn reference_step(
    state: Option<(f64, f64)>,
    x: f64,
    target: f64,
    omega: f64,
    dt: f64,
    angle: bool,
) -> (f64, f64) {
    if !omega.is_finite() {
        return (target, 0.0);
    }
    let (mut pd, mut vd) = state.unwrap_or((x, 0.0));
    let err = if angle {
        wrap(target - pd)
    } else {
        target - pd
    };
    vd += dt * (omega * omega * err - 2.0 * omega * vd);
    pd += dt * vd;
    (pd, vd)
}

/// An angle wrapped to (−π, π].
pub(crate) fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

impl StationKeeping {
    /// Holds body `body` (a scene component with `pose`, `velocity` and `force`) at `target`
    /// (x, y, z \[m\] world, heading \[rad\]) with period `period` \[s\].
    pub fn new(
        sim: &Simulator,
        body: &str,
        target: [f64; 4],
        gains: StationKeepingGains,
        period: f64,
    ) -> Result<Self, SimError> {
        Ok(Self {
            gains,
            period,
            pose: sim.sensor_id(&format!("{body}.pose"))?,
            velocity: sim.sensor_id(&format!("{body}.velocity"))?,
            force: sim.input(&format!("{body}.force"))?,
            target,
            reference: None,
            integral: [0.0; 4],
            saturated: false,
            tau: [0.0; 6],
            name: body.to_string(),
            sensors: Sensors::new(),
        })
    }

    /// Whether the last command hit a limit (force or moment).
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The last command: X, Y, Z \[N\], K, M, N \[N m\], body FLU.
    pub fn force(&self) -> [f64; 6] {
        self.tau
    }

    /// The same controller named `name` (its output columns are `<name>.<column>`; default:
    /// the body's name).
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.to_string();
        self
    }

    /// The reference model's set-point now (x, y, z, heading).
    pub fn reference(&self) -> Option<[f64; 4]> {
        self.reference.map(|r| r.0)
    }
}

impl Controller for StationKeeping {
    fn period(&self) -> f64 {
        self.period
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn columns(&self) -> Vec<String> {
        [
            "X",
            "Y",
            "Z",
            "N",
            "x_ref",
            "y_ref",
            "z_ref",
            "heading_ref",
            "saturated",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    }

    fn outputs(&self, out: &mut [f64]) {
        let r = self.reference().unwrap_or(self.target);
        let t = self.tau;
        out[..9].copy_from_slice(&[
            t[0],
            t[1],
            t[2],
            t[5],
            r[0],
            r[1],
            r[2],
            r[3],
            f64::from(u8::from(self.saturated)),
        ]);
    }

    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let mut pose = [0.0; 6];
        pose.copy_from_slice(self.sensors.read(sim, self.pose, t)?);
        let mut nu = [0.0; 6];
        nu.copy_from_slice(self.sensors.read(sim, self.velocity, t)?);
        let g = self.gains;
        let dt = self.period;
        let now = [pose[0], pose[1], pose[2], pose[5]];
        let (mut pd, mut vd) = ([0.0; 4], [0.0; 4]);
        for k in 0..4 {
            let state = self.reference.map(|(p, v)| (p[k], v[k]));
            (pd[k], vd[k]) = reference_step(state, now[k], self.target[k], g.omega_ref, dt, k == 3);
        }
        self.reference = Some((pd, vd));
        let (s, c) = pose[5].sin_cos();
        // world -> body (yaw only)
        let to_b = |x: f64, y: f64| (c * x + s * y, -s * x + c * y);
        let (ex, ey) = to_b(pd[0] - pose[0], pd[1] - pose[1]);
        let e = [ex, ey, pd[2] - pose[2], wrap(pd[3] - pose[5])];
        let (vx, vy) = to_b(vd[0], vd[1]);
        let de = [vx - nu[0], vy - nu[1], vd[2] - nu[2], vd[3] - nu[5]];
        let gain = |k: usize| {
            if k == 3 {
                (g.kp_yaw, g.ki_yaw, g.kd_yaw)
            } else {
                (g.kp, g.ki, g.kd)
            }
        };
        let mut tau = [0.0; 4];
        for k in 0..4 {
            let (kp, ki, kd) = gain(k);
            tau[k] = kp * e[k] + ki * self.integral[k] + kd * de[k];
        }
        let f = (tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2]).sqrt();
        let f_sat = f > g.f_max;
        if f_sat {
            for v in &mut tau[..3] {
                *v *= g.f_max / f;
            }
        }
        let n_sat = tau[3].abs() > g.n_max;
        tau[3] = tau[3].clamp(-g.n_max, g.n_max);
        self.saturated = f_sat || n_sat;
        for (k, (i, e)) in self.integral.iter_mut().zip(e).enumerate() {
            let frozen = if k == 3 { n_sat } else { f_sat };
            if !frozen {
                *i += e * dt;
            }
        }
        self.tau = [tau[0], tau[1], tau[2], 0.0, 0.0, tau[3]];
        sim.set_input(self.force, &self.tau)
    }
}
