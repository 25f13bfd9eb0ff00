//! The scene file's types, mirroring the RON text one to one.
//!
//! Every name here (struct, field, variant) is what the file writes: they are the contract
//! (`docs/scene.md`, `assets/scenes/spec_paper_5_1.ron`). Units are SI, positions and velocities
//! are in the world frame (right-handed, z up, origin at the mean free surface) unless a field
//! says otherwise. These types only describe the file; [`crate::validate`] checks the values,
//! and the model builder turns them into a simulation.

use serde::{Deserialize, Serialize};

/// A 3-vector as the file writes it, `(x, y, z)`.
pub type Vec3 = [f64; 3];

/// The whole scene file: the root `Scene(...)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Scene", deny_unknown_fields)]
pub struct SceneFile {
    /// Name of the scene, written into `summary.json` (any non-empty text).
    pub name: String,
    /// Simulated time span, s; the run goes from t = 0 to t = duration.
    pub duration: f64,
    /// Magnitude of gravity, m/s^2; gravity points along -z of the world frame.
    pub gravity: f64,
    /// The water the scene is in; `None` is vacuum (no buoyancy, drag or added mass).
    pub water: Option<Water>,
    /// Time integrator and its settings.
    pub solver: Solver,
    /// What the run writes and how often.
    pub output: Output,
    /// Named points (fixed or kinematically driven) that tethers mount on.
    pub points: Vec<Point>,
    /// Rigid bodies (vessels, cages, ROVs: docs/bodies.md) that tethers mount on.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Tethers, each between two mounts (or hanging free from one).
    pub tethers: Vec<Tether>,
}

/// The water: density and current.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Density of the water, kg/m^3 (sea water about 1024). 0 is allowed and means vacuum.
    pub density: f64,
    /// Velocity of the water.
    pub current: Current,
}

/// Velocity field of the water, m/s, world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Current {
    /// The same velocity everywhere, `(vx, vy, vz)` m/s, world frame.
    Uniform(Vec3),
    /// A depth profile: `[(z, (vx, vy, vz)), ...]` with z in m (world frame, z up, strictly
    /// increasing) and the velocity in m/s, world frame. Linear between the given depths,
    /// constant (the nearest entry's) above the highest and below the lowest.
    Profile(Vec<(f64, Vec3)>),
}

impl Current {
    /// Velocity of the water at height `z` (m, world frame), m/s, world frame.
    ///
    /// An empty profile (rejected by validation) gives zero.
    pub fn velocity_at(&self, z: f64) -> Vec3 {
        match self {
            Current::Uniform(v) => *v,
            Current::Profile(table) => {
                let (Some(first), Some(last)) = (table.first(), table.last()) else {
                    return [0.0; 3];
                };
                if z <= first.0 {
                    return first.1;
                }
                if z >= last.0 {
                    return last.1;
                }
                for pair in table.windows(2) {
                    let ((z0, v0), (z1, v1)) = (pair[0], pair[1]);
                    if z <= z1 {
                        let s = if z1 > z0 { (z - z0) / (z1 - z0) } else { 1.0 };
                        return [
                            v0[0] + s * (v1[0] - v0[0]),
                            v0[1] + s * (v1[1] - v0[1]),
                            v0[2] + s * (v1[2] - v0[2]),
                        ];
                    }
                }
                last.1
            }
        }
    }
}

/// Time integrator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Solver {
    /// Dormand–Prince 5(4) with adaptive step.
    Dopri5 {
        /// Relative tolerance, dimensionless, in (0, 1).
        rtol: f64,
        /// Absolute tolerance (on positions in m and velocities in m/s alike), in (0, 1).
        atol: f64,
        /// Largest step allowed, s; `None` (the default): no limit beyond the run.
        #[serde(default)]
        h_max: Option<f64>,
    },
    /// Classic fourth-order Runge–Kutta with a fixed step.
    Rk4 {
        /// Step, s, > 0.
        h: f64,
    },
    /// Semi-implicit (symplectic) Euler with a fixed step.
    SymplecticEuler {
        /// Step, s, > 0.
        h: f64,
    },
    /// An L-stable implicit ESDIRK 3(2) scheme with adaptive step, for stiff scenes (stiff LMS
    /// springs): Newton iterations on a finite-difference Jacobian (banded where the scene
    /// allows, e.g. one LMS tether between points).
    Implicit {
        /// Relative tolerance, in (0, 1).
        rtol: f64,
        /// Absolute tolerance (state units: m, m/s), > 0.
        atol: f64,
        /// Largest step, s (default: none).
        #[serde(default)]
        h_max: Option<f64>,
        /// The ESDIRK tableau (default `Esdirk32`).
        #[serde(default)]
        scheme: ImplicitScheme,
    },
}

/// The tableau of the implicit solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ImplicitScheme {
    /// Kvaerno's ESDIRK 3(2): L-stable, resolves stiff oscillations rather than damping them.
    #[default]
    Esdirk32,
    /// Kennedy and Carpenter's ESDIRK 4(3)6L\[2\]SA: fewer steps; its error estimate is optimistic
    /// on undamped stiff oscillations, which it damps.
    Esdirk43,
}

/// What a run writes (see `docs/spec/outputs.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval between output rows, s, in (0, duration].
    pub dt: f64,
    /// Write `nodes.csv` (every element of every tether at every output instant). Default false.
    #[serde(default)]
    pub nodes: bool,
    /// Draw the scene's figures (PNG). Default false.
    #[serde(default)]
    pub figures: bool,
}

/// A named point whose motion is prescribed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// Name, unique among points and bodies; mounts refer to it.
    pub name: String,
    /// How the point moves.
    pub motion: Motion,
}

/// Prescribed motion of a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Motion {
    /// At rest at `(x, y, z)`, m, world frame.
    Fixed(Vec3),
    /// Piecewise constant velocity: starts at `start` at t = 0 and moves with each segment's
    /// velocity until that segment's `until`; holds still after the last one.
    Piecewise {
        /// Position at t = 0, m, world frame.
        start: Vec3,
        /// Velocity segments in time order (`until` strictly increasing, > 0).
        segments: Vec<Segment>,
    },
}

impl Motion {
    /// Position at t = 0, m, world frame.
    pub fn start(&self) -> Vec3 {
        match self {
            Motion::Fixed(p) => *p,
            Motion::Piecewise { start, .. } => *start,
        }
    }

    /// Position at time `t` (s), m, world frame. Before t = 0 the point is at its start.
    pub fn position_at(&self, t: f64) -> Vec3 {
        match self {
            Motion::Fixed(p) => *p,
            Motion::Piecewise { start, segments } => {
                let mut p = *start;
                let mut t0 = 0.0_f64;
                for s in segments {
                    if t <= t0 {
                        break;
                    }
                    let dt = t.min(s.until) - t0;
                    if dt > 0.0 {
                        for (pk, vk) in p.iter_mut().zip(s.velocity) {
                            *pk += vk * dt;
                        }
                    }
                    t0 = t0.max(s.until);
                }
                p
            }
        }
    }

    /// Velocity at time `t` (s), m/s, world frame. At a switch instant `until` the velocity of
    /// the segment that ends there is returned (segments are closed on the right).
    pub fn velocity_at(&self, t: f64) -> Vec3 {
        match self {
            Motion::Fixed(_) => [0.0; 3],
            Motion::Piecewise { segments, .. } => {
                if t < 0.0 {
                    return [0.0; 3];
                }
                segments
                    .iter()
                    .find(|s| t <= s.until)
                    .map_or([0.0; 3], |s| s.velocity)
            }
        }
    }
}

/// One constant-velocity segment of a [`Motion::Piecewise`], written `(until: .., velocity: ..)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// End of the segment, s (it starts where the previous one ended, or at 0).
    pub until: f64,
    /// Velocity during the segment, m/s, world frame.
    pub velocity: Vec3,
}

/// A rigid body (vessel, ROV): the body crate's scene entry `Body(...)`, see docs/bodies.md.
pub use undertow_body::spec::BodySpec;

/// A tether: a chain of `elements` point elements joined by `elements + 1` links.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tether {
    /// Name, unique among tethers; used in output column names (`<name>.length`).
    pub name: String,
    /// Where link 0 starts (the root). Must be a mount, not `Free`.
    pub from: End,
    /// Where the last link ends: a mount, or `Free` (the last element hangs free).
    pub to: End,
    /// Full (released) length of the tether, m, > 0.
    pub length: f64,
    /// Number of point elements N (>= 1); the tether has N + 1 links of `length / (N + 1)`
    /// with a mount at `to`, or N links of `length / N` with a free end.
    pub elements: usize,
    /// Outer diameter, m, > 0.
    pub diameter: f64,
    /// Mass per unit length in air, kg/m, > 0.
    pub linear_density: f64,
    /// Drag coefficients, dimensionless.
    pub drag: Drag,
    /// Added-mass coefficients, dimensionless, >= 0: one number C_a, the same in every direction
    /// (mu = m + C_a * rho * (pi d^2 / 4) * l_link, the paper's), or `(normal, axial)`.
    pub added_mass: AddedMass,
    /// How the link lengths are held.
    pub model: TetherModelSpec,
    /// Shape of the tether at t = 0 (at rest).
    pub initial_shape: InitialShape,
    /// A winch that changes the released length; `None`: constant length.
    pub winch: Option<Winch>,
}

/// A tether's added-mass coefficients: `1.0` (the same in every direction) or `(1.0, 0.0)`
/// (normal, axial).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AddedMass {
    /// C_a in every direction.
    Isotropic(f64),
    /// (C_n across the element, C_a along it).
    PerDirection(f64, f64),
}

/// One end of a tether.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum End {
    /// Attached to a point or a body.
    Mount {
        /// Name of the point or body.
        at: String,
        /// Attachment offset from the body's origin, m, in body axes; only for body mounts.
        /// Default `None` (the origin).
        #[serde(default)]
        offset: Option<Vec3>,
    },
    /// Not attached: the last element hangs free (only allowed for `to`).
    Free,
}

/// Drag coefficients of the tether, per component of the relative velocity in the element's
/// natural frame (F = -0.5 rho S c v|v|). Dimensionless, >= 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Normal coefficient c_n (area S = d * l_link).
    pub normal: f64,
    /// Tangential coefficient c_t (wetted area S = pi * d * l_link).
    pub tangential: f64,
    /// Lateral coefficient c_l: must be 0 (default). The relative velocity has no lateral
    /// component in the natural frame (k is normal to it), so c_l cannot act; the field stays in
    /// the format because the spec's scene files carry it (docs/model.md, "Drag").
    #[serde(default)]
    pub lateral: f64,
}

/// How the tether's link lengths are held.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TetherModelSpec {
    /// The paper's ACEAM: a regulator drives each link's length to its reference.
    Aceam {
        /// Which regulator law.
        regulator: Regulator,
        /// Reference model time constant T0, s, > 0.
        t0: f64,
        /// Reference model time constant T1, s, > 0.
        t1: f64,
        /// How the two end links (at the mounts) are held.
        ends: Ends,
        /// Whether a link may push; default [`Slack::Rod`] (the paper's behaviour).
        #[serde(default)]
        slack: Slack,
    },
    /// Lumped-mass-spring baseline: every link is a spring-damper, tension
    /// `stiffness * (l - l_g) / l_g + damping * (dl/dt) / l_g`, never negative.
    LumpedMass {
        /// Axial stiffness (tension per unit strain), N, > 0.
        stiffness: f64,
        /// Axial damping (tension per unit strain rate), N*s, >= 0.
        damping: f64,
    },
}

/// The ACEAM regulator law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Regulator {
    /// Without the axial-projection approximation (`docs/spec/exact_regulator.md`).
    Exact,
    /// The paper's published regulator (axial projections; loses accuracy when overbent).
    Axial,
}

/// How the ACEAM end links (mount to first / last element) are held.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Ends {
    /// Proportional law (the paper's): end-link tension k * (l - l_ref) / l_ref.
    Spring {
        /// Proportional gain, N, > 0.
        k: f64,
    },
    /// The end links are regulated like the interior ones.
    Constraint,
}

/// Whether an ACEAM link may carry compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Slack {
    /// A link cannot push: a negative regulator tension is replaced by zero (slack).
    Rope,
    /// The regulator may push (a rod), as the paper's regulator does. The default, so that the
    /// paper's scenes mean what the paper computed.
    #[default]
    Rod,
}

/// Shape of the tether at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum InitialShape {
    /// Laid along this polyline from its first vertex (m, world frame), which must be the
    /// `from` mount's start position; the polyline must be at least as long as the tether.
    Polyline(Vec<Vec3>),
    /// Straight from the `from` mount to the `to` mount; for a free end, hanging straight down.
    Straight,
}

/// A winch that pays out or hauls in the tether at one end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Winch {
    /// Which end the drum is at.
    pub at: WinchEnd,
    /// Rate segments in time order, not overlapping; outside them the rate is 0.
    pub segments: Vec<WinchSegment>,
    /// Shortest released length allowed, m, >= 0; default `None`: the length must stay > 0.
    #[serde(default)]
    pub min_length: Option<f64>,
    /// What the drum holds, m, >= `length`; default `None`: the tether's `length`. The tether
    /// starts fully released, so no schedule may pay out beyond `length` whatever this is.
    #[serde(default)]
    pub max_length: Option<f64>,
    /// Largest |rate| the drum can run at, m/s, > 0; default `None`: no limit.
    #[serde(default)]
    pub max_rate: Option<f64>,
    /// Largest rate change per second, m/s^2, > 0; default `None`: rates switch instantly.
    #[serde(default)]
    pub max_accel: Option<f64>,
    /// Released length at t = 0, m, in (0, `length`]: the rest starts coiled on the drum and
    /// `initial_shape` lays out the released part only; default `None`: fully released.
    #[serde(default)]
    pub initial_length: Option<f64>,
}

impl Winch {
    /// Released length at time `t` (s), m, starting from `initial` (m) at t = 0, with the rates
    /// switching instantly (ignores `max_accel`, and the limits).
    pub fn paid_out_at(&self, initial: f64, t: f64) -> f64 {
        self.segments.iter().fold(initial, |l, s| {
            let dt = t.min(s.until) - s.from;
            if dt > 0.0 {
                l + s.rate * dt
            } else {
                l
            }
        })
    }

    /// Winch rate at time `t` (s), m/s (negative hauls in); 0 outside the segments.
    pub fn rate_at(&self, t: f64) -> f64 {
        self.segments
            .iter()
            .find(|s| t >= s.from && t < s.until)
            .map_or(0.0, |s| s.rate)
    }
}

/// The tether end a winch is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum WinchEnd {
    /// At the `from` mount (the root).
    From,
    /// At the `to` mount.
    To,
}

/// One constant-rate segment of a winch, written `(from: .., until: .., rate: ..)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WinchSegment {
    /// Start of the segment, s, >= 0.
    pub from: f64,
    /// End of the segment, s, > `from`.
    pub until: f64,
    /// Rate of change of the released length, m/s: positive pays out, negative hauls in.
    pub rate: f64,
}
