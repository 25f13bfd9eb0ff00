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
    /// The seabed; default `None`: no seabed (tethers and bodies fall through any depth).
    #[serde(default)]
    pub seabed: Option<SeabedSpec>,
    /// Fixed obstacles (pipelines, jacket legs, rocks); default none.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The contact law's parameters for the seabed and the obstacles; default
    /// [`ContactSpec::default`].
    #[serde(default)]
    pub contact: ContactSpec,
    /// Controllers run at their sample periods while the scene runs (docs/control.md);
    /// default none.
    #[serde(default)]
    pub controllers: Vec<crate::controllers::ControllerSpec>,
}

/// The seabed, as a height below the mean free surface (depth positive down).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SeabedSpec {
    /// Flat at z = -depth.
    Flat {
        /// Water depth, m, > 0.
        depth: f64,
    },
    /// A plane z = -depth + slope_x x + slope_y y.
    Plane {
        /// Water depth at x = y = 0, m.
        depth: f64,
        /// dz/dx of the seabed (tan of its slope along x), dimensionless.
        slope_x: f64,
        /// dz/dy of the seabed, dimensionless.
        slope_y: f64,
    },
    /// Bathymetry on a regular grid, bilinear in each cell; outside the grid, the nearest
    /// edge's depth.
    Grid {
        /// x ticks, m, world frame, strictly increasing, at least 2.
        x: Vec<f64>,
        /// y ticks, m, world frame, strictly increasing, at least 2.
        y: Vec<f64>,
        /// Water depth at every node, m (positive down): one row per y tick, each with one
        /// value per x tick (`depth[j][i]` at (x\[i\], y\[j\])).
        depth: Vec<Vec<f64>>,
    },
    /// MoorDyn's bathymetry file (MoorDyn-C's seafloor file: `nx ny`, the x ticks, the y
    /// ticks, then `x y depth` rows); a relative path is relative to the scene file.
    MoorDyn {
        /// Path of the file.
        file: String,
    },
}

/// A fixed obstacle placed by pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Obstacle", deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name, unique among obstacles (for messages).
    pub name: String,
    /// The shape in the obstacle's own axes.
    pub shape: ShapeSpec,
    /// Position of the obstacle's origin, m, world frame.
    pub position: Vec3,
    /// zyx Euler angles (roll, pitch, yaw) of the obstacle's axes in the world frame, rad;
    /// default zero.
    #[serde(default)]
    pub orientation: Vec3,
}

/// An obstacle's shape, in its own axes, centred on its origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ShapeSpec {
    /// A box with these half extents along its x, y, z axes, m, each > 0.
    Box {
        /// Half extents, m.
        half_extents: Vec3,
    },
    /// A cylinder along its own x axis (a pipeline along x at zero orientation).
    Cylinder {
        /// Radius, m, > 0.
        radius: f64,
        /// Length, m, > 0.
        length: f64,
    },
    /// A capsule (hemispherical ends) along its own x axis.
    Capsule {
        /// Radius, m, > 0.
        radius: f64,
        /// Length of the cylindrical part, m, > 0.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, m, > 0.
        radius: f64,
    },
    /// A closed triangle mesh, faces counter-clockwise seen from outside.
    Mesh {
        /// Vertices, m, in the obstacle's axes.
        vertices: Vec<Vec3>,
        /// Triangles as indices into `vertices`, at least one.
        triangles: Vec<[u32; 3]>,
    },
}

/// The contact law's parameters (docs/model.md, "Seabed and obstacle contact").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Contact", deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal stiffness per contact area, Pa/m (N per m of penetration per m^2 of contact
    /// area, diameter x link length); default 3e6, MoorDyn's.
    #[serde(default = "default_contact_stiffness")]
    pub stiffness: f64,
    /// Normal damping per contact area, Pa s/m; default `None`: critical damping for each
    /// element's mass (MoorDyn's default is `Some(3e5)`).
    #[serde(default)]
    pub damping: Option<f64>,
    /// Friction; default none.
    #[serde(default)]
    pub friction: FrictionSpec,
}

fn default_contact_stiffness() -> f64 {
    undertow_ocean::MOORDYN_STIFFNESS
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self {
            stiffness: default_contact_stiffness(),
            damping: None,
            friction: FrictionSpec::default(),
        }
    }
}

/// Coulomb friction in a tether element's natural frame (a body's contact points use `axial`
/// in every direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Friction", deny_unknown_fields)]
pub struct FrictionSpec {
    /// Along the element's axis; default zero.
    #[serde(default)]
    pub axial: CoulombSpec,
    /// Across the element's axis; default zero.
    #[serde(default)]
    pub lateral: CoulombSpec,
    /// Slip speed below which friction is regularised (grows linearly to the static level),
    /// m/s, > 0; default 0.01.
    #[serde(default = "default_slip_speed")]
    pub slip_speed: f64,
}

fn default_slip_speed() -> f64 {
    0.01
}

impl Default for FrictionSpec {
    fn default() -> Self {
        Self {
            axial: CoulombSpec::default(),
            lateral: CoulombSpec::default(),
            slip_speed: default_slip_speed(),
        }
    }
}

/// Static and kinetic friction coefficients, dimensionless, >= 0, static >= kinetic.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename = "Coulomb", deny_unknown_fields)]
pub struct CoulombSpec {
    /// Static coefficient.
    pub mu_static: f64,
    /// Kinetic coefficient.
    pub mu_kinetic: f64,
}

/// The water: density and current.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Density of the water, kg/m^3 (sea water about 1024). 0 is allowed and means vacuum.
    pub density: f64,
    /// Velocity of the water.
    pub current: Current,
    /// The scene's sea state (default none: no waves, and nothing about waves is computed):
    /// `Regular(...)` or `Jonswap(...)` as a body's `waves` (docs/scene.md). It moves every
    /// vessel with a motion RAO table and loads every tether (Airy kinematics, Morison).
    #[serde(default)]
    pub waves: Option<WavesSpec>,
    /// Water depth, m, > 0, for the waves' dispersion and depth decay (default none: deep
    /// water). The seabed is set apart (`seabed`).
    #[serde(default)]
    pub depth: Option<f64>,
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
    /// Which figures (PNG) the run draws: `None` (the default; also `false`), `Complex` (the
    /// whole complex; also `true`) or `Paper(figure, bound)` (the paper's Figure 5 or 6 set).
    #[serde(default)]
    pub figures: Figures,
    /// Write the forces on every body and tether by source (thrust, damping, restoring, each
    /// tether's pull; weight, buoyancy, drag, the ends...) in timeseries.csv, after every other
    /// column (docs/outputs.md "Forces per source"). Default false: the run computes nothing
    /// for them.
    #[serde(default)]
    pub forces: bool,
}

/// The figure set a run draws (`output.figures`), a property of the scene, never of its name.
///
/// `true` and `false`, the file format's first spelling, stay valid: `true` is [`Figures::Complex`]
/// and `false` is [`Figures::None`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Figures {
    /// No figures.
    #[default]
    #[serde(alias = "false")]
    None,
    /// Figures of the whole complex, named by what they show: `complex_side.png`,
    /// `complex_plan.png`, `complex_3d.png`, `tensions.png`, `bodies.png`, `thrusters.png`
    /// (docs/outputs.md).
    #[serde(alias = "true")]
    Complex,
    /// The paper's figure set for every tether, `fig<figure>a_shapes.png` ... `fig<figure>d_fast_force.png`.
    Paper {
        /// The paper's figure number the set reproduces: 5 (scenario 5.1) or 6 (scenario 5.2).
        figure: u32,
        /// The paper's bound on |L_a - L_r| / L_r, dimensionless, drawn dashed on the length
        /// figure; *default* `None` (no bound drawn).
        #[serde(default)]
        bound: Option<f64>,
    },
}

impl Figures {
    /// Whether the scene asks for any figure.
    pub fn any(&self) -> bool {
        !matches!(self, Figures::None)
    }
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
    /// A sum of harmonics about `mean`: p = d(t) + r(t) sum a sin(2 pi t / period + phase),
    /// with d the mean moved by `drift` and r the ramp-in (docs/scene.md).
    Harmonic {
        /// Mean position, m, world frame.
        mean: Vec3,
        /// The harmonic components (at least one).
        components: Vec<HarmonicComponent>,
        /// Ramp-in time, s, > 0: the motion grows from rest by a quintic smoothstep over it.
        /// Default `None`: the full motion from t = 0.
        #[serde(default)]
        ramp: Option<f64>,
        /// Piecewise-constant velocity of the mean, as `Piecewise`'s segments. Default `[]`.
        #[serde(default)]
        drift: Vec<Segment>,
    },
}

/// One component of a [`Motion::Harmonic`], written `(amplitude: .., period: .., phase: ..)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicComponent {
    /// Amplitude per axis, m, world frame.
    pub amplitude: Vec3,
    /// Period, s, > 0.
    pub period: f64,
    /// Phase at t = 0, rad. Default 0.
    #[serde(default)]
    pub phase: f64,
}

impl Motion {
    /// The simulator's motion (one definition of how a point moves: the graph crate's).
    pub fn to_graph(&self) -> undertow_graph::Motion {
        use undertow_graph::{Harmonic, HarmonicComponent as C, Motion as G, VelocitySegment};
        let v = |a: Vec3| nalgebra::Vector3::new(a[0], a[1], a[2]);
        let segs = |s: &[Segment]| {
            s.iter()
                .map(|s| VelocitySegment {
                    until: s.until,
                    velocity: v(s.velocity),
                })
                .collect()
        };
        match self {
            Motion::Fixed(p) => G::Fixed(v(*p)),
            Motion::Piecewise { start, segments } => G::piecewise(v(*start), segs(segments)),
            Motion::Harmonic {
                mean,
                components,
                ramp,
                drift,
            } => G::Harmonic(Harmonic::new(
                v(*mean),
                components
                    .iter()
                    .map(|c| C {
                        amplitude: v(c.amplitude),
                        period: c.period,
                        phase: c.phase,
                    })
                    .collect(),
                *ramp,
                segs(drift),
            )),
        }
    }

    /// Position at t = 0, m, world frame.
    pub fn start(&self) -> Vec3 {
        match self {
            Motion::Fixed(p) => *p,
            Motion::Piecewise { start, .. } => *start,
            Motion::Harmonic { .. } => self.position_at(0.0),
        }
    }

    /// Position at time `t` (s), m, world frame. Before t = 0 a piecewise motion is at its
    /// start.
    pub fn position_at(&self, t: f64) -> Vec3 {
        self.to_graph().at(t).0.into()
    }

    /// Velocity at time `t` (s), m/s, world frame. At a switch instant `until` the velocity of
    /// the segment that starts there is returned (segments are closed on the left), as in the
    /// simulator.
    pub fn velocity_at(&self, t: f64) -> Vec3 {
        self.to_graph().at(t).1.into()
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
pub use undertow_body::spec::{BodySpec, WavesSpec};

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
    /// At rest in static equilibrium under weight, buoyancy and the current's drag between its
    /// mounts (a free end hangs straight down-current), solved before the run; an LMS line is
    /// prestressed. Needs the whole tether released (docs/model.md, "Static equilibrium").
    Equilibrium,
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

#[cfg(test)]
mod figures_tests {
    use super::Output;

    fn figures(src: &str) -> Result<super::Figures, String> {
        ron::from_str::<Output>(&format!("Output(dt: 0.1, {src})"))
            .map(|o| o.figures)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn figures_accept_the_set_and_the_old_flag() {
        use super::Figures::*;
        assert_eq!(figures("figures: true"), Ok(Complex));
        assert_eq!(figures("figures: false"), Ok(None));
        assert_eq!(figures("figures: None"), Ok(None));
        assert_eq!(figures("figures: Complex"), Ok(Complex));
        assert_eq!(
            figures("figures: Paper(figure: 6, bound: Some(0.0007))"),
            Ok(Paper {
                figure: 6,
                bound: Some(0.0007)
            })
        );
        assert_eq!(
            figures("figures: Paper(figure: 5)"),
            Ok(Paper {
                figure: 5,
                bound: Option::None
            })
        );
        assert_eq!(figures(""), Ok(None));
        assert!(figures("figures: Complx").is_err());
    }
}
