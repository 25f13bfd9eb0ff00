//! The scene's `Point(...)` entry (serde, RON) and the point it builds: a component crate owns
//! its scene entry, as `undertow-body`'s and `undertow-tether`'s `spec` do.
//!
//! [`MotionSpec`] is the file's form of [`Motion`]: the arguments of its constructors, made of
//! the motion's own parts ([`VelocitySegment`], [`HarmonicComponent`]); how a point moves is
//! computed in one place, [`Motion::at`]. Positions m, velocities m/s, world frame, z up.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use undertow_core::PortId;

use crate::point::{Harmonic, HarmonicComponent, Motion, Piecewise, Point, VelocitySegment};

/// A named point whose motion is prescribed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Point", deny_unknown_fields)]
pub struct PointSpec {
    /// Name, unique among points and bodies; mounts refer to it.
    pub name: String,
    /// How the point moves.
    pub motion: MotionSpec,
}

impl PointSpec {
    /// The point, publishing on `port`.
    pub fn point(&self, port: PortId) -> Point {
        Point::new(self.name.clone(), self.motion.motion(), port)
    }
}

/// Prescribed motion of a point, as the file writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Motion", deny_unknown_fields)]
pub enum MotionSpec {
    /// At rest at `(x, y, z)`, m, world frame.
    Fixed(Vector3<f64>),
    /// Piecewise constant velocity: starts at `start` at t = 0 and moves with each segment's
    /// velocity until that segment's `until`; holds still after the last one.
    Piecewise {
        /// Position at t = 0, m, world frame.
        start: Vector3<f64>,
        /// Velocity segments in time order (`until` strictly increasing, > 0).
        segments: Vec<VelocitySegment>,
        /// Blend duration of each velocity switch, s, > 0: the step replaced by a cubic
        /// smoothstep centred on the switch (docs/scene.md); at most every segment's duration
        /// and twice the first `until`. Default `None`: velocity steps.
        #[serde(default)]
        ramp: Option<f64>,
    },
    /// A sum of harmonics about `mean`: p = d(t) + r(t) sum a sin(2 pi t / period + phase),
    /// with d the mean moved by `drift` and r the ramp-in (docs/scene.md).
    Harmonic {
        /// Mean position, m, world frame.
        mean: Vector3<f64>,
        /// The harmonic components (at least one).
        components: Vec<HarmonicComponent>,
        /// Ramp-in time, s, > 0: the motion grows from rest by a quintic smoothstep over it.
        /// Default `None`: the full motion from t = 0.
        #[serde(default)]
        ramp: Option<f64>,
        /// Piecewise-constant velocity of the mean, as `Piecewise`'s segments. Default `[]`.
        #[serde(default)]
        drift: Vec<VelocitySegment>,
    },
}

impl MotionSpec {
    /// The motion the simulator runs.
    pub fn motion(&self) -> Motion {
        match self {
            MotionSpec::Fixed(p) => Motion::Fixed(*p),
            MotionSpec::Piecewise {
                start,
                segments,
                ramp,
            } => Motion::Piecewise(Piecewise::with_ramp(*start, segments.clone(), *ramp)),
            MotionSpec::Harmonic {
                mean,
                components,
                ramp,
                drift,
            } => Motion::Harmonic(Harmonic::new(
                *mean,
                components.clone(),
                *ramp,
                drift.clone(),
            )),
        }
    }

    /// Position at t = 0 \[m\], world frame (where mounts on the point start).
    pub fn start(&self) -> Vector3<f64> {
        match self {
            MotionSpec::Fixed(p) => *p,
            MotionSpec::Piecewise { start, .. } => *start,
            MotionSpec::Harmonic { .. } => self.motion().at(0.0).0,
        }
    }
}
