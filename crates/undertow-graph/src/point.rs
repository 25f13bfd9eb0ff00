//! Points: fixed or prescribed-motion nodes with one port and no state.

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId, PortKinematics, Ports, RhsError, Role};

/// Constant velocity until a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocitySegment {
    /// End of the segment \[s\] (it starts where the previous one ended, or at t = 0).
    pub until: f64,
    /// Velocity [m/s], world frame.
    pub velocity: Vector3<f64>,
}

/// How a point moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// At rest at a position \[m\], world frame.
    Fixed(Vector3<f64>),
    /// Starts at `start` \[m\] at t = 0 and moves with piecewise-constant velocity; holds still
    /// after the last segment. Acceleration is zero except at the switch instants.
    Piecewise {
        /// Position at t = 0 \[m\], world frame.
        start: Vector3<f64>,
        /// Segments with strictly increasing `until`.
        segments: Vec<VelocitySegment>,
    },
}

impl Motion {
    /// Position \[m\] and velocity [m/s], world frame, at `t` \[s\]. At a switch instant the
    /// velocity of the segment that starts there is returned.
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Motion::Fixed(p) => (*p, Vector3::zeros()),
            Motion::Piecewise { start, segments } => {
                let mut p = *start;
                let mut v = Vector3::zeros();
                let mut t_prev = 0.0;
                for s in segments {
                    if t < s.until {
                        p += s.velocity * (t - t_prev).max(0.0);
                        v = s.velocity;
                        return (p, v);
                    }
                    p += s.velocity * (s.until - t_prev);
                    t_prev = s.until;
                }
                (p, v)
            }
        }
    }
}

/// A point node: a fixed anchor or a kinematically driven end.
pub struct Point {
    name: String,
    motion: Motion,
    port: PortId,
}

impl Point {
    /// A point called `name` that moves as `motion` and publishes its kinematics on `port`.
    pub fn new(name: impl Into<String>, motion: Motion, port: PortId) -> Self {
        Self {
            name: name.into(),
            motion,
            port,
        }
    }

    /// The point's port.
    pub fn port(&self) -> PortId {
        self.port
    }
}

impl Component for Point {
    fn name(&self) -> &str {
        &self.name
    }
    fn role(&self) -> Role {
        Role::Node
    }
    fn state_len(&self) -> usize {
        0
    }
    fn initial_state(&self, _y: &mut [f64]) {}
    fn kinematic_mask(&self, _mask: &mut [bool]) {}
    fn ports(&self) -> Vec<PortId> {
        vec![self.port]
    }
    fn breakpoints(&self) -> Vec<f64> {
        match &self.motion {
            Motion::Fixed(_) => Vec::new(),
            Motion::Piecewise { segments, .. } => segments.iter().map(|s| s.until).collect(),
        }
    }
    fn publish(&mut self, t: f64, _y: &[f64], ports: &mut Ports) {
        let (p, v) = self.motion.at(t);
        ports.kinematics[self.port.0 as usize] = PortKinematics {
            p_w: p,
            v_w: v,
            a_w: Vector3::zeros(),
            inv_mass_w: Matrix3::zeros(),
        };
    }
    fn derivative(
        &mut self,
        _t: f64,
        _env: &Env,
        _y: &[f64],
        _ports: &mut Ports,
        _dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        Ok(())
    }
    fn columns(&self) -> Vec<String> {
        vec!["x".into(), "y".into(), "z".into()]
    }
    fn outputs(&self, t: f64, _y: &[f64], out: &mut [f64]) {
        let (p, _) = self.motion.at(t);
        out.copy_from_slice(&[p.x, p.y, p.z]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_motion_integrates_the_paper_path() {
        let m = Motion::Piecewise {
            start: Vector3::new(0.0, 0.0, -50.0),
            segments: vec![
                VelocitySegment {
                    until: 10.0,
                    velocity: Vector3::zeros(),
                },
                VelocitySegment {
                    until: 35.0,
                    velocity: Vector3::z(),
                },
                VelocitySegment {
                    until: 45.0,
                    velocity: Vector3::zeros(),
                },
                VelocitySegment {
                    until: 70.0,
                    velocity: Vector3::x(),
                },
            ],
        };
        assert_eq!(m.at(35.0).0, Vector3::new(0.0, 0.0, -25.0));
        assert_eq!(m.at(20.0).1, Vector3::z());
        assert_eq!(m.at(70.0).0, Vector3::new(25.0, 0.0, -25.0));
        assert_eq!(
            m.at(80.0),
            (Vector3::new(25.0, 0.0, -25.0), Vector3::zeros())
        );
    }
}
