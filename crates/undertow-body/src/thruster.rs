//! Thrusters: a fixed line of action in body axes, an actuator state (propeller speed or
//! normalized throttle) that follows its command through a first-order lag, and an asymmetric
//! quadratic thrust curve with saturation.
//!
//! Model (PVS `otter.py` / `supply.py`, Fossen 2021 ch. 9):
//!
//! * `ṅ = (sat(n_cmd) − n) / T_n`, `sat` clamping to `[command_min, command_max]`;
//! * `F(n) = k_forward n|n|` for `n ≥ 0`, `k_reverse n|n|` for `n < 0`, with `n` clamped too;
//! * the generalized force is `F (d, r × d)` with `d` the unit direction and `r` the position.
//!
//! PVS clamps the state itself (`n ← sat(n) + h (n_cmd − sat(n)) / T_n`); clamping the command
//! instead keeps the state inside the limits and gives the same thrust whenever the command is
//! within them, as in every reference run.

use crate::frames::Vector6;
use crate::BodyError;
use nalgebra::Vector3;

/// One thruster. Geometry in body FRD axes (see [`crate::frames`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    /// Name, unique within the body (output column `<body>.<name>.thrust`).
    pub name: String,
    /// A point on the line of action \[m\], body FRD, from the body origin.
    pub position_frd: Vector3<f64>,
    /// Direction of positive thrust (unit), body FRD.
    pub direction_frd: Vector3<f64>,
    /// Forward coefficient [N / unit²]: `F = k_forward n²` for n ≥ 0 (unit: that of the
    /// actuator state, e.g. RPM, rad/s or normalized throttle).
    pub k_forward: f64,
    /// Reverse coefficient [N / unit²]: `F = −k_reverse n²` for n < 0.
    pub k_reverse: f64,
    /// Lowest actuator state/command [unit], <= 0.
    pub command_min: f64,
    /// Highest actuator state/command [unit], >= 0.
    pub command_max: f64,
    /// Time constant T_n \[s\] of the actuator lag, > 0.
    pub time_constant: f64,
}

impl Thruster {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), BodyError> {
        let bad = |what: &str| {
            Err(BodyError::invalid(format!(
                "thruster `{}`: {what}",
                self.name
            )))
        };
        let n = self.direction_frd.norm();
        if !n.is_finite() || (n - 1.0).abs() > 1e-9 {
            return bad("direction must be a unit vector");
        }
        if !self.position_frd.iter().all(|v| v.is_finite()) {
            return bad("position must be finite");
        }
        if !(self.k_forward >= 0.0
            && self.k_reverse >= 0.0
            && self.k_forward.is_finite()
            && self.k_reverse.is_finite())
        {
            return bad("thrust coefficients must be finite and >= 0");
        }
        if !(self.command_min <= 0.0
            && self.command_max >= 0.0
            && self.command_min.is_finite()
            && self.command_max.is_finite())
        {
            return bad("command limits must satisfy command_min <= 0 <= command_max");
        }
        if !(self.time_constant > 0.0 && self.time_constant.is_finite()) {
            return bad("time_constant must be > 0 s");
        }
        Ok(())
    }

    /// Clamps an actuator state or command to the limits.
    #[inline]
    pub fn saturate(&self, n: f64) -> f64 {
        n.clamp(self.command_min, self.command_max)
    }

    /// Thrust \[N\] at the actuator state `n` (clamped).
    #[inline]
    pub fn thrust(&self, n: f64) -> f64 {
        let n = self.saturate(n);
        if n >= 0.0 {
            self.k_forward * n * n
        } else {
            -self.k_reverse * n * n
        }
    }

    /// Actuator rate ṅ [unit/s] for state `n` and command `command`.
    #[inline]
    pub fn rate(&self, n: f64, command: f64) -> f64 {
        (self.saturate(command) - n) / self.time_constant
    }

    /// Largest thrust \[N\] (at `command_max`).
    pub fn max_thrust(&self) -> f64 {
        self.thrust(self.command_max)
    }

    /// Smallest (most negative) thrust \[N\] (at `command_min`).
    pub fn min_thrust(&self) -> f64 {
        self.thrust(self.command_min)
    }

    /// The command that gives thrust `f` \[N\] in steady state (inverse of the curve), clamped to
    /// the limits. A zero coefficient on the requested side gives command 0.
    #[inline]
    pub fn command_for_thrust(&self, f: f64) -> f64 {
        let n = if f >= 0.0 {
            if self.k_forward > 0.0 {
                (f / self.k_forward).sqrt()
            } else {
                0.0
            }
        } else if self.k_reverse > 0.0 {
            -(-f / self.k_reverse).sqrt()
        } else {
            0.0
        };
        self.saturate(n)
    }

    /// Generalized force [N, N m] per newton of thrust, body FRD: `(d, r × d)`.
    pub fn unit_wrench_frd(&self) -> Vector6 {
        let m = self.position_frd.cross(&self.direction_frd);
        let d = self.direction_frd;
        Vector6::new(d.x, d.y, d.z, m.x, m.y, m.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn otter_left() -> Thruster {
        Thruster {
            name: "left".into(),
            position_frd: Vector3::new(0.0, -0.395, 0.0),
            direction_frd: Vector3::x(),
            k_forward: 0.01108,
            k_reverse: 0.006445,
            command_min: -101.73666550381692,
            command_max: 103.93086427398005,
            time_constant: 0.1,
        }
    }

    #[test]
    fn thrust_curve_is_asymmetric_and_saturates() {
        let t = otter_left();
        assert!((t.thrust(100.0) - 110.8).abs() < 1e-9);
        assert!((t.thrust(-100.0) + 64.45).abs() < 1e-9);
        // PVS: n_max = sqrt(0.5 * 24.4 * 9.81 / k_pos), so the largest thrust is 119.682 N.
        assert!((t.thrust(1e6) - 0.5 * 24.4 * 9.81).abs() < 1e-9);
        assert!((t.thrust(-1e6) + 0.5 * 13.6 * 9.81).abs() < 1e-9);
    }

    #[test]
    fn command_for_thrust_inverts_the_curve() {
        let t = otter_left();
        for &n in &[-90.0, -3.0, 0.0, 5.0, 100.0] {
            assert!((t.command_for_thrust(t.thrust(n)) - n).abs() < 1e-9);
        }
    }

    #[test]
    fn unit_wrench_has_the_yaw_arm_of_pvs() {
        // PVS: N = -l1 * T1 with l1 = -0.395 for the left propeller.
        let w = otter_left().unit_wrench_frd();
        assert!((w[0] - 1.0).abs() < 1e-15 && (w[5] - 0.395).abs() < 1e-15);
    }
}
