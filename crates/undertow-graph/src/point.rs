//! Points: fixed or prescribed-motion nodes with one port and no state.

use std::f64::consts::TAU;

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId, PortKinematics, Ports, RhsError, Role};

/// Constant velocity until a time; the scene file writes `(until: .., velocity: (vx, vy, vz))`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct VelocitySegment {
    /// End of the segment \[s\] (it starts where the previous one ended, or at t = 0).
    pub until: f64,
    /// Velocity [m/s], world frame.
    pub velocity: Vector3<f64>,
}

/// Piecewise-constant velocity from a start position: the point is at `start` at t = 0, moves
/// with each segment's velocity until that segment's `until`, and holds still after the last.
/// The position at every segment's start is computed once, so that a position is found by a
/// binary search over the segments (O(log n)), not by summing them.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    start: Vector3<f64>,
    segments: Vec<VelocitySegment>,
    /// position \[m\] at the end of each segment
    ends: Vec<Vector3<f64>>,
}

impl Piecewise {
    /// The path from `start` \[m\] (world frame, at t = 0) along `segments` (strictly increasing
    /// `until`, > 0).
    pub fn new(start: Vector3<f64>, segments: Vec<VelocitySegment>) -> Self {
        let mut ends = Vec::with_capacity(segments.len());
        let (mut p, mut t_prev) = (start, 0.0);
        for s in &segments {
            p += s.velocity * (s.until - t_prev);
            ends.push(p);
            t_prev = s.until;
        }
        Self {
            start,
            segments,
            ends,
        }
    }

    /// Position at t = 0 \[m\], world frame.
    pub fn start(&self) -> Vector3<f64> {
        self.start
    }

    /// The segments.
    pub fn segments(&self) -> &[VelocitySegment] {
        &self.segments
    }

    /// Position \[m\] and velocity [m/s] at `t` \[s\]. At a switch instant (t equal to a
    /// segment's `until`) the velocity of the segment that starts there is returned (segments
    /// are closed on the left); before t = 0 the point is at `start` with the first segment's
    /// velocity.
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        // the first segment that has not ended at t
        let k = self.segments.partition_point(|s| s.until <= t);
        match self.segments.get(k) {
            Some(s) => {
                let (p0, t0) = match k {
                    0 => (self.start, 0.0),
                    _ => (self.ends[k - 1], self.segments[k - 1].until),
                };
                (p0 + s.velocity * (t - t0).max(0.0), s.velocity)
            }
            None => (
                self.ends.last().copied().unwrap_or(self.start),
                Vector3::zeros(),
            ),
        }
    }
}

/// One sinusoidal component of a [`Harmonic`] motion: `amplitude sin(2 pi t / period + phase)`;
/// the scene file writes `(amplitude: (ax, ay, az), period: .., phase: ..)`, `phase` optional.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct HarmonicComponent {
    /// Amplitude \[m\], world frame (each axis moves with this amplitude, all in phase).
    pub amplitude: Vector3<f64>,
    /// Period \[s\], > 0.
    pub period: f64,
    /// Phase \[rad\] at t = 0 (in a scene file, default 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f64,
}

/// A sum of harmonics about a mean position, optionally ramped in and optionally riding on a
/// piecewise-constant-velocity drift of the mean:
///
/// p(t) = d(t) + r(t) sum_k a_k sin(w_k t + phi_k),  w_k = 2 pi / T_k,
///
/// with d the drift path from the mean position ([`Piecewise`], the mean itself without drift)
/// and r the ramp: 1 without a ramp-in, else the quintic smoothstep r(s) = 10 s^3 - 15 s^4 +
/// 6 s^5 of s = t / t_ramp (clamped to [0, 1]). The ramp starts the point at rest and without
/// acceleration at t = 0, and joins the full motion at t_ramp with continuous velocity and
/// acceleration (only the jerk jumps there), so the ramp end is no breakpoint. Velocity and
/// acceleration are the analytic derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonic {
    drift: Piecewise,
    components: Vec<HarmonicComponent>,
    ramp: Option<f64>,
}

impl Harmonic {
    /// The motion about `mean` \[m\] (world frame) of the sum of `components`, ramped in over
    /// `ramp` \[s\] (> 0) if given, its mean moving along `drift` (may be empty).
    pub fn new(
        mean: Vector3<f64>,
        components: Vec<HarmonicComponent>,
        ramp: Option<f64>,
        drift: Vec<VelocitySegment>,
    ) -> Self {
        Self {
            drift: Piecewise::new(mean, drift),
            components,
            ramp,
        }
    }

    /// The ramp r and its first two time derivatives at `t`.
    fn ramp(&self, t: f64) -> (f64, f64, f64) {
        match self.ramp {
            Some(tr) if t < tr => {
                if t <= 0.0 {
                    return (0.0, 0.0, 0.0);
                }
                let s = t / tr;
                let (s2, s3) = (s * s, s * s * s);
                (
                    s3 * (10.0 - 15.0 * s + 6.0 * s2),
                    30.0 * s2 * (1.0 - s) * (1.0 - s) / tr,
                    60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (tr * tr),
                )
            }
            _ => (1.0, 0.0, 0.0),
        }
    }

    /// Position \[m\], velocity [m/s] and acceleration [m/s^2], world frame, at `t` \[s\].
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (mut h, mut hd, mut hdd) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        for c in &self.components {
            let w = TAU / c.period;
            let (s, co) = (w * t + c.phase).sin_cos();
            h += c.amplitude * s;
            hd += c.amplitude * (w * co);
            hdd -= c.amplitude * (w * w * s);
        }
        let (r, rd, rdd) = self.ramp(t);
        let (p0, v0) = self.drift.at(t);
        (
            p0 + h * r,
            v0 + hd * r + h * rd,
            hdd * r + hd * (2.0 * rd) + h * rdd,
        )
    }
}

/// How a point moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// At rest at a position \[m\], world frame.
    Fixed(Vector3<f64>),
    /// Piecewise-constant velocity; acceleration is zero except at the switch instants.
    Piecewise(Piecewise),
    /// A sum of harmonics about a mean position.
    Harmonic(Harmonic),
}

impl Motion {
    /// A [`Piecewise`] motion from `start` \[m\] along `segments`.
    pub fn piecewise(start: Vector3<f64>, segments: Vec<VelocitySegment>) -> Self {
        Motion::Piecewise(Piecewise::new(start, segments))
    }

    /// Position \[m\], velocity [m/s] and acceleration [m/s^2], world frame, at `t` \[s\]. At a
    /// switch instant of a piecewise velocity the velocity of the segment that starts there is
    /// returned, and the acceleration (a Dirac impulse there) is reported as zero.
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            Motion::Fixed(p) => (*p, Vector3::zeros(), Vector3::zeros()),
            Motion::Piecewise(m) => {
                let (p, v) = m.at(t);
                (p, v, Vector3::zeros())
            }
            Motion::Harmonic(h) => h.at(t),
        }
    }

    /// The instants \[s\] where the velocity or the acceleration jumps: a piecewise velocity's
    /// switches (a harmonic's drift included); a harmonic motion itself has none.
    pub fn breakpoints(&self) -> Vec<f64> {
        let untils = |m: &Piecewise| m.segments.iter().map(|s| s.until).collect();
        match self {
            Motion::Fixed(_) => Vec::new(),
            Motion::Piecewise(m) => untils(m),
            Motion::Harmonic(h) => untils(&h.drift),
        }
    }
}

/// A point node: a fixed anchor or a kinematically driven end.
#[derive(Debug, Clone)]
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
        self.motion.breakpoints()
    }
    fn boxed_clone(&self) -> Box<dyn Component> {
        Box::new(self.clone())
    }
    fn publish(&self, t: f64, _env: &Env, _y: &[f64], ports: &mut Ports) {
        let (p, v, a) = self.motion.at(t);
        ports.kinematics[self.port.0 as usize] = PortKinematics {
            p_w: p,
            v_w: v,
            a_w: a,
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
        let (p, _, _) = self.motion.at(t);
        out.copy_from_slice(&[p.x, p.y, p.z]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(until: f64, velocity: Vector3<f64>) -> VelocitySegment {
        VelocitySegment { until, velocity }
    }

    fn paper_path() -> Motion {
        Motion::piecewise(
            Vector3::new(0.0, 0.0, -50.0),
            vec![
                seg(10.0, Vector3::zeros()),
                seg(35.0, Vector3::z()),
                seg(45.0, Vector3::zeros()),
                seg(70.0, Vector3::x()),
            ],
        )
    }

    #[test]
    fn piecewise_motion_integrates_the_paper_path() {
        let m = paper_path();
        assert_eq!(m.at(35.0).0, Vector3::new(0.0, 0.0, -25.0));
        assert_eq!(m.at(20.0).1, Vector3::z());
        assert_eq!(m.at(70.0).0, Vector3::new(25.0, 0.0, -25.0));
        let (p, v, a) = m.at(80.0);
        assert_eq!(
            (p, v, a),
            (Vector3::new(25.0, 0.0, -25.0), Vector3::zeros(), a)
        );
        assert_eq!(m.at(-1.0).0, Vector3::new(0.0, 0.0, -50.0));
        assert_eq!(m.breakpoints(), vec![10.0, 35.0, 45.0, 70.0]);
    }

    #[test]
    fn at_a_switch_the_segment_that_starts_there_gives_the_velocity() {
        let m = paper_path();
        // 10 s: the rising segment starts; 35 s: the pause starts; 70 s: the last one ends
        assert_eq!(m.at(10.0).1, Vector3::z());
        assert_eq!(m.at(35.0).1, Vector3::zeros());
        assert_eq!(m.at(45.0).1, Vector3::x());
        assert_eq!(m.at(70.0).1, Vector3::zeros());
        // the position is continuous across each switch
        for t in [10.0, 35.0, 45.0, 70.0] {
            let (below, at) = (m.at(t - 1e-9).0, m.at(t).0);
            assert!((below - at).norm() < 2e-9, "t = {t}: {below} vs {at}");
        }
    }

    #[test]
    fn binary_search_finds_the_position_the_linear_sum_gives() {
        // 1,000 segments of irregular lengths and velocities, checked against a running sum
        let mut segments = Vec::new();
        let mut t = 0.0;
        for k in 0..1000 {
            let x = k as f64;
            t += 0.01 + 0.02 * (x * 0.37).sin().abs();
            let v = Vector3::new((x * 0.11).sin(), (x * 0.07).cos(), 0.5 - (x * 0.013).sin());
            segments.push(seg(t, v));
        }
        let start = Vector3::new(1.0, -2.0, -30.0);
        let m = Motion::piecewise(start, segments.clone());
        let linear = |t: f64| {
            let (mut p, mut t_prev) = (start, 0.0);
            for s in &segments {
                if t < s.until {
                    return (p + s.velocity * (t - t_prev).max(0.0), s.velocity);
                }
                p += s.velocity * (s.until - t_prev);
                t_prev = s.until;
            }
            (p, Vector3::zeros())
        };
        let t_end = segments.last().unwrap().until;
        for i in 0..=4000 {
            let t = -0.1 + (t_end + 0.2) * i as f64 / 4000.0;
            let (p, v, _) = m.at(t);
            let (pl, vl) = linear(t);
            assert!((p - pl).norm() < 1e-12, "t = {t}: {p} vs {pl}");
            assert_eq!(v, vl, "t = {t}");
        }
        for s in &segments {
            assert_eq!(m.at(s.until).1, linear(s.until).1);
        }
    }

    fn heave_and_surge() -> Vec<HarmonicComponent> {
        vec![
            HarmonicComponent {
                amplitude: Vector3::new(0.0, 0.0, 1.5),
                period: 8.0,
                phase: 0.3,
            },
            HarmonicComponent {
                amplitude: Vector3::new(2.0, 0.5, 0.0),
                period: 13.0,
                phase: -1.1,
            },
        ]
    }

    #[test]
    fn harmonic_position_velocity_and_acceleration_are_the_analytic_ones() {
        let mean = Vector3::new(10.0, 0.0, -5.0);
        let cs = heave_and_surge();
        let m = Motion::Harmonic(Harmonic::new(mean, cs.clone(), None, Vec::new()));
        for i in 0..=1000 {
            let t = -5.0 + 0.0737 * i as f64;
            let (mut p, mut v, mut a) = (mean, Vector3::zeros(), Vector3::zeros());
            for c in &cs {
                let w = 2.0 * std::f64::consts::PI / c.period;
                p += c.amplitude * (w * t + c.phase).sin();
                v += c.amplitude * w * (w * t + c.phase).cos();
                a -= c.amplitude * w * w * (w * t + c.phase).sin();
            }
            let (pm, vm, am) = m.at(t);
            assert!((pm - p).norm() < 1e-12, "t = {t}");
            assert!((vm - v).norm() < 1e-12, "t = {t}");
            assert!((am - a).norm() < 1e-12, "t = {t}");
        }
        assert!(m.breakpoints().is_empty());
    }

    #[test]
    fn ramped_harmonic_velocity_and_acceleration_match_differences_of_position() {
        let drift = vec![seg(30.0, Vector3::new(0.2, 0.0, 0.0))];
        let m = Motion::Harmonic(Harmonic::new(
            Vector3::new(0.0, 0.0, -5.0),
            heave_and_surge(),
            Some(20.0),
            drift,
        ));
        // at rest, without acceleration, at the mean at t = 0 but for the drift's velocity
        let (p0, v0, a0) = m.at(0.0);
        assert_eq!(p0, Vector3::new(0.0, 0.0, -5.0));
        assert_eq!((v0, a0), (Vector3::new(0.2, 0.0, 0.0), Vector3::zeros()));
        let h = 1e-4;
        let mut worst: f64 = 0.0;
        for i in 1..600 {
            let t = 0.1 * i as f64 + 0.013;
            if (t - 30.0).abs() < 2.0 * h {
                continue; // the drift's switch: a breakpoint
            }
            let (p, v, a) = m.at(t);
            let (pp, vp, _) = m.at(t + h);
            let (pm, vm, _) = m.at(t - h);
            let v_fd = (pp - pm) / (2.0 * h);
            let a_fd = (vp - vm) / (2.0 * h);
            let a_fd2 = (pp - 2.0 * p + pm) / (h * h);
            worst = worst.max((v - v_fd).norm()).max((a - a_fd).norm());
            assert!((v - v_fd).norm() < 1e-7, "t = {t}: {v} vs {v_fd}");
            assert!((a - a_fd).norm() < 1e-7, "t = {t}: {a} vs {a_fd}");
            assert!((a - a_fd2).norm() < 1e-5, "t = {t}: {a} vs {a_fd2}");
        }
        assert!(worst > 0.0);
        // velocity and acceleration continuous where the ramp ends: no breakpoint there
        let (_, v_l, a_l) = m.at(20.0 - 1e-9);
        let (_, v_r, a_r) = m.at(20.0 + 1e-9);
        assert!((v_l - v_r).norm() < 1e-8 && (a_l - a_r).norm() < 1e-8);
        assert_eq!(m.breakpoints(), vec![30.0]);
    }
}
