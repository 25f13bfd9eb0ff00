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
///
/// With a ramp τ each velocity switch (each segment's `until` t_k, the last one's included: the
/// step to rest) is replaced by the cubic smoothstep blend v = v_k + Δv S(x), S(x) = 3x² − 2x³,
/// x = (t − t_k + τ/2) / τ, over [t_k − τ/2, t_k + τ/2]. S(x) − H(x − 1/2) is odd about x = 1/2,
/// so the blend's position offset from the unramped path, Δv τ G(x) with G(x) = y³ − y⁴/2,
/// y = min(x, 1 − x), vanishes at both ends: outside the blends the position is the unramped
/// one exactly (the same arithmetic). The acceleration Δv 6x(1 − x) / τ is continuous (zero at
/// the blend's ends, 1.5 |Δv| / τ at the switch); the jerk jumps at the blend's ends. t = 0 is
/// no switch: the point starts with the first segment's velocity, as without a ramp.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    start: Vector3<f64>,
    segments: Vec<VelocitySegment>,
    /// position \[m\] at the end of each segment
    ends: Vec<Vector3<f64>>,
    /// blend duration τ \[s\] of each switch, `None`: velocity steps
    ramp: Option<f64>,
}

impl Piecewise {
    /// The path from `start` \[m\] (world frame, at t = 0) along `segments` (strictly increasing
    /// `until`, > 0), with velocity steps at the switches.
    pub fn new(start: Vector3<f64>, segments: Vec<VelocitySegment>) -> Self {
        Self::with_ramp(start, segments, None)
    }

    /// The same path with each switch blended over `ramp` \[s\] (`None`: steps) centred on it.
    /// The blends must not overlap nor start before t = 0 (`ramp` ≤ every segment's duration,
    /// `ramp` / 2 ≤ the first `until`; the scene's validation says which segment does not).
    pub fn with_ramp(
        start: Vector3<f64>,
        segments: Vec<VelocitySegment>,
        ramp: Option<f64>,
    ) -> Self {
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
            ramp,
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

    /// The blend duration \[s\] of each switch (`None`: velocity steps).
    pub fn ramp(&self) -> Option<f64> {
        self.ramp
    }

    /// Position \[m\], velocity [m/s] and acceleration [m/s^2] at `t` \[s\], world frame.
    /// Without a ramp, at a switch instant (t equal to a segment's `until`) the velocity of the
    /// segment that starts there is returned (segments are closed on the left) and the
    /// acceleration (a Dirac impulse there) is reported as zero, as it is everywhere; before
    /// t = 0 the point is at `start` with the first segment's velocity.
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        // the first segment that has not ended at t
        let k = self.segments.partition_point(|s| s.until <= t);
        let (p, v) = match self.segments.get(k) {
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
        };
        match self.ramp {
            None => (p, v, Vector3::zeros()),
            Some(tau) => self.blended(t, k, tau, p, v),
        }
    }

    /// The unramped `(p, v)` at `t` (in segment `k`, the first not ended) with the blend of the
    /// switch `t` lies in, if any, added. Blends do not overlap, so only the switches at segment
    /// `k`'s two ends can hold `t`.
    fn blended(
        &self,
        t: f64,
        k: usize,
        tau: f64,
        p: Vector3<f64>,
        v: Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let half = 0.5 * tau;
        // switch j ends segment j: from its velocity to the next one's (rest after the last)
        // segment k started at switch k - 1 (at or before t) and ends at switch k (after t)
        let j = match k.checked_sub(1) {
            Some(j) if t - self.segments[j].until < half => j,
            _ if k < self.segments.len() && self.segments[k].until - t < half => k,
            _ => return (p, v, Vector3::zeros()),
        };
        let t_j = self.segments[j].until;
        let after = self
            .segments
            .get(j + 1)
            .map_or(Vector3::zeros(), |s| s.velocity);
        let dv = after - self.segments[j].velocity;
        let x = (t - t_j + half) / tau;
        // the unramped velocity holds H(x - 1/2) of the step (1 from the switch on)
        let (s, step) = (x * x * (3.0 - 2.0 * x), if t < t_j { 0.0 } else { 1.0 });
        let y = x.min(1.0 - x);
        let g = y * y * y * (1.0 - 0.5 * y);
        (
            p + dv * (tau * g),
            v + dv * (s - step),
            dv * (6.0 * x * (1.0 - x) / tau),
        )
    }

    /// The instants \[s\] no step of the integrator crosses: without a ramp the switches (the
    /// velocity jumps); with one the blends' two ends t_k ± τ/2 (the jerk jumps, and with it the
    /// slope of a constraint end's force), not the switch itself (smooth there). Two blends that
    /// touch (a segment as long as the ramp) share one end: their computed ends, equal but for
    /// round-off, would leave a step of a few ulp between them.
    fn breakpoints(&self) -> Vec<f64> {
        let Some(tau) = self.ramp else {
            return self.segments.iter().map(|s| s.until).collect();
        };
        let half = 0.5 * tau;
        let mut b: Vec<f64> = Vec::with_capacity(2 * self.segments.len());
        for s in &self.segments {
            let start = s.until - half;
            if !matches!(b.last(), Some(&end) if start - end <= 1e-9 * tau) {
                b.push(start);
            }
            b.push(s.until + half);
        }
        b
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
        // the drift has no ramp: its acceleration is zero
        let (p0, v0, _) = self.drift.at(t);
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
    /// Piecewise-constant velocity (acceleration zero except at the switch instants), or with a
    /// ramp the switches blended by a cubic smoothstep.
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
            Motion::Piecewise(m) => m.at(t),
            Motion::Harmonic(h) => h.at(t),
        }
    }

    /// The instants \[s\] where the velocity or the acceleration jumps: a piecewise velocity's
    /// switches (a harmonic's drift included), or with a ramp its blends' ends, where the jerk
    /// jumps; a harmonic motion itself has none.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Motion::Fixed(_) => Vec::new(),
            Motion::Piecewise(m) => m.breakpoints(),
            Motion::Harmonic(h) => h.drift.breakpoints(),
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

    /// The paper's path with each switch blended over `tau`.
    fn ramped(tau: f64) -> Motion {
        let Motion::Piecewise(m) = paper_path() else {
            unreachable!()
        };
        Motion::Piecewise(Piecewise::with_ramp(
            m.start(),
            m.segments().to_vec(),
            Some(tau),
        ))
    }

    #[test]
    fn ramped_position_is_the_integral_of_velocity_and_velocity_of_acceleration() {
        let m = ramped(1.0);
        let h = 1e-4;
        let (mut worst_v, mut worst_a): (f64, f64) = (0.0, 0.0);
        // 5 ms apart over 0..71 s: every blend sampled at 200 points
        for i in 0..=14_200 {
            let t = 0.005 * i as f64 + 0.0013;
            let (p, v, a) = m.at(t);
            let (pp, vp, _) = m.at(t + h);
            let (pm, vm, _) = m.at(t - h);
            worst_v = worst_v.max((v - (pp - pm) / (2.0 * h)).norm());
            worst_a = worst_a.max((a - (vp - vm) / (2.0 * h)).norm());
            // the second difference of position too (the jerk's jumps at the blends' ends
            // give O(h) there, |jerk jump| = 6 |dv| / tau^2 = 6 m/s^3)
            let a2 = (pp - 2.0 * p + pm) / (h * h);
            assert!((a - a2).norm() < 1e-3, "t = {t}: {a} vs {a2}");
        }
        // central differences (no sample within h of a blend's end): the error h^2 |p'''| / 6
        // = 1e-8 m/s with the jerk |dv| |6 - 12 x| / tau^2, 6 m/s^3 at a blend's ends, and for
        // the acceleration h^2 |v'''| / 6 = 2e-8 m/s^2 with v''' = -12 dv / tau^3 in a blend;
        // round-off adds about 1e-16 * 50 m / h = 5e-11 m/s and 1e-16 * 1 m/s / h = 1e-12 m/s^2
        assert!(worst_v < 1.01e-8, "velocity vs d(position)/dt: {worst_v:e}");
        assert!(
            worst_a < 2.01e-8,
            "acceleration vs d(velocity)/dt: {worst_a:e}"
        );
        assert!(worst_v > 1e-9, "the blends were sampled: {worst_v:e}");
    }

    #[test]
    fn ramped_acceleration_peaks_at_one_and_a_half_dv_over_tau_on_the_switch() {
        for tau in [0.2, 1.0, 4.0] {
            let m = ramped(tau);
            // |dv| = 1 m/s at each switch of the paper path: 0 -> z, z -> 0, 0 -> x, x -> 0
            for (t, dv) in [
                (10.0, Vector3::z()),
                (35.0, -Vector3::z()),
                (45.0, Vector3::x()),
                (70.0, -Vector3::x()),
            ] {
                let (_, v, a) = m.at(t);
                assert!((a - dv * (1.5 / tau)).norm() < 1e-12, "{tau} s at {t}: {a}");
                // halfway through the blend the velocity is halfway
                let (_, v_before, _) = m.at(t - tau);
                assert!((v - (v_before + 0.5 * dv)).norm() < 1e-15, "{t}: {v}");
                // and no sample of the blend exceeds it
                let peak = (0..=1000)
                    .map(|i| m.at(t - 0.5 * tau + tau * i as f64 / 1000.0).2.norm())
                    .fold(0.0, f64::max);
                assert!((peak - 1.5 / tau).abs() < 1e-12, "{tau} s at {t}: {peak}");
            }
        }
    }

    #[test]
    fn ramped_path_is_the_unramped_one_outside_the_blends() {
        let (steps, m) = (paper_path(), ramped(1.0));
        for i in 0..=8000 {
            let t = -1.0 + 0.01 * i as f64;
            if [10.0, 35.0, 45.0, 70.0].iter().any(|s| (t - s).abs() < 0.5) {
                continue;
            }
            // the same arithmetic: equal to the last bit, the acceleration zero
            assert_eq!(m.at(t), steps.at(t), "t = {t}");
        }
        // the end of the whole path: (25, 0, -25) m, at rest, after the last blend
        assert_eq!(m.at(70.5).0, Vector3::new(25.0, 0.0, -25.0));
        assert_eq!(
            m.at(80.0),
            (
                Vector3::new(25.0, 0.0, -25.0),
                Vector3::zeros(),
                Vector3::zeros()
            )
        );
        // inside a blend it leads or lags by at most dv tau G(1/2) = 1 * 1 * 3/32 m
        let (p, _, _) = m.at(10.0);
        assert!(
            (p - Vector3::new(0.0, 0.0, -50.0 + 0.09375)).norm() < 1e-14,
            "{p}"
        );
    }

    #[test]
    fn ramped_velocity_and_acceleration_are_continuous_at_the_blends_ends() {
        let m = ramped(1.0);
        for t in [9.5, 10.5, 34.5, 35.5, 44.5, 45.5, 69.5, 70.5] {
            let (p_l, v_l, a_l) = m.at(t - 1e-9);
            let (p_r, v_r, a_r) = m.at(t + 1e-9);
            assert!((p_l - p_r).norm() < 3e-9, "t = {t}: {p_l} vs {p_r}");
            assert!((v_l - v_r).norm() < 1e-8, "t = {t}: {v_l} vs {v_r}");
            // 6 x (1 - x) / tau at 1e-9 s from an end: 6e-9 m/s^2
            assert!(
                a_l.norm() < 1e-8 && a_r.norm() < 1e-8,
                "t = {t}: {a_l} {a_r}"
            );
        }
    }

    #[test]
    fn ramped_breakpoints_are_the_blends_ends_and_touching_blends_share_one() {
        assert_eq!(
            ramped(1.0).breakpoints(),
            vec![9.5, 10.5, 34.5, 35.5, 44.5, 45.5, 69.5, 70.5]
        );
        // the pause 35-45 s as long as the ramp: the blends of 35 and 45 s meet at 40 s
        assert_eq!(
            ramped(10.0).breakpoints(),
            vec![5.0, 15.0, 30.0, 40.0, 50.0, 65.0, 75.0]
        );
        // a harmonic's drift keeps its steps (it has no ramp)
        let h = Motion::Harmonic(Harmonic::new(
            Vector3::zeros(),
            heave_and_surge(),
            Some(5.0),
            vec![seg(30.0, Vector3::x())],
        ));
        assert_eq!(h.breakpoints(), vec![30.0]);
    }
}
