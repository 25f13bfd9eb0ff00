//! The scene file's types, mirroring the RON text one to one.
//!
//! Every name here (struct, field, variant) is what the file writes: they are the contract
//! (`docs/scene.md`, `assets/scenes/spec_paper_5_1.ron`). Units are SI, positions and velocities
//! are in the world frame (right-handed, z up, origin at the mean free surface) unless a field
//! says otherwise. These types only describe the file; [`crate::validate`] checks the values,
//! and the model builder turns them into a simulation.
//!
//! One definition of each type: what a physics crate holds is used here as that crate defines
//! it (serde behind each crate's `serde` feature): the current, the flat and plane seabeds,
//! obstacle shapes and the contact law (`undertow-ocean`), the implicit scheme (`undertow-ode`).
//! A component's scene entry lives in its own crate with the function that builds it:
//! `Body(...)` in `undertow_body::spec`, `Tether(...)` in `undertow_tether::spec`, `Point(...)`
//! in `undertow_graph::spec`. What is left here is the scene's own: the root, the water, the
//! solver, the outputs, the bathymetry forms of the seabed and the obstacles' poses.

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
    /// Time integrator and its settings; default [`Solver::Auto`] with its default
    /// tolerances.
    #[serde(default)]
    pub solver: Solver,
    /// What the run writes and how often.
    pub output: Output,
    /// Named points (fixed or kinematically driven) that tethers mount on.
    pub points: Vec<PointSpec>,
    /// Rigid bodies (vessels, cages, ROVs: docs/bodies.md) that tethers mount on.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Tethers, each between two mounts (or hanging free from one).
    pub tethers: Vec<TetherSpec>,
    /// The seabed; default `None`: no seabed (tethers and bodies fall through any depth).
    #[serde(default)]
    pub seabed: Option<SeabedSpec>,
    /// Fixed obstacles (pipelines, jacket legs, rocks); default none.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The contact law's parameters for the seabed and the obstacles; default
    /// [`ContactLaw::default`] (MoorDyn's stiffness, critical damping, no friction).
    #[serde(default)]
    pub contact: ContactLaw,
    /// Controllers run at their sample periods while the scene runs (docs/control.md);
    /// default none.
    #[serde(default)]
    pub controllers: Vec<crate::controllers::ControllerSpec>,
}

/// The seabed (`seabed`): the ocean crate's [`Seabed`] as it defines it, `Flat(depth: ..)` and
/// `Plane(depth: .., slope_x: .., slope_y: ..)`, or a bathymetry the scene reads,
/// [`BathymetrySpec`]'s `Grid(...)` and `MoorDyn(...)`. The file writes the four forms alike,
/// as one enum's variants (read by [`SeabedSpec`]'s `Deserialize`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SeabedSpec {
    /// A flat or plane seabed (a built [`Seabed::Grid`] is accepted from code; a file cannot
    /// write one).
    Surface(Seabed),
    /// A bathymetry grid, written out or read from a file.
    Bathymetry(BathymetrySpec),
}

/// A bathymetry as the scene file gives it (depth positive down); the ocean crate's
/// [`Bathymetry`](undertow_ocean::Bathymetry) once built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "SeabedSpec", deny_unknown_fields)]
pub enum BathymetrySpec {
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

/// The variants a scene's `seabed` may name, in the order the messages list them.
const SEABED_FORMS: &[&str] = &["Flat", "Plane", "Grid", "MoorDyn"];

/// Reads the variant's name, then hands the variant to the type that defines it ([`Seabed`]
/// for `Flat` and `Plane`, [`BathymetrySpec`] for `Grid` and `MoorDyn`) on the same
/// deserializer: positions, field names and messages are that type's own.
impl<'de> Deserialize<'de> for SeabedSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, value::EnumAccessDeserializer, EnumAccess, IntoDeserializer};

        /// A variant's name, read as an identifier (RON keeps it for its messages).
        struct Tag(String);
        impl<'de> Deserialize<'de> for Tag {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct Name;
                impl<'de> de::Visitor<'de> for Name {
                    type Value = Tag;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        f.write_str("a variant name")
                    }
                    fn visit_str<E: de::Error>(self, v: &str) -> Result<Tag, E> {
                        Ok(Tag(v.to_string()))
                    }
                }
                d.deserialize_identifier(Name)
            }
        }
        /// The enum again, its name already read.
        struct Replay<A> {
            tag: String,
            rest: A,
        }
        impl<'de, A: de::VariantAccess<'de>> EnumAccess<'de> for Replay<A> {
            type Error = A::Error;
            type Variant = A;
            fn variant_seed<S: de::DeserializeSeed<'de>>(
                self,
                seed: S,
            ) -> Result<(S::Value, A), A::Error> {
                let tag: de::value::StringDeserializer<A::Error> = self.tag.into_deserializer();
                Ok((seed.deserialize(tag)?, self.rest))
            }
        }
        struct Forms;
        impl<'de> de::Visitor<'de> for Forms {
            type Value = SeabedSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a seabed: Flat, Plane, Grid or MoorDyn")
            }
            fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<SeabedSpec, A::Error> {
                let (Tag(tag), rest) = data.variant::<Tag>()?;
                let surface = match tag.as_str() {
                    "Flat" | "Plane" => true,
                    "Grid" | "MoorDyn" => false,
                    _ => return Err(de::Error::unknown_variant(&tag, SEABED_FORMS)),
                };
                let again = EnumAccessDeserializer::new(Replay { tag, rest });
                if surface {
                    Seabed::deserialize(again).map(SeabedSpec::Surface)
                } else {
                    BathymetrySpec::deserialize(again).map(SeabedSpec::Bathymetry)
                }
            }
        }
        d.deserialize_enum("SeabedSpec", SEABED_FORMS, Forms)
    }
}

/// A fixed obstacle placed by pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Obstacle", deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name, unique among obstacles (for messages).
    pub name: String,
    /// The shape in the obstacle's own axes.
    pub shape: ObstacleShape,
    /// Position of the obstacle's origin, m, world frame.
    pub position: Vec3,
    /// zyx Euler angles (roll, pitch, yaw) of the obstacle's axes in the world frame, rad;
    /// default zero.
    #[serde(default)]
    pub orientation: Vec3,
}

/// The water: density and current.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Density of the water, kg/m^3 (sea water about 1024). 0 is allowed and means vacuum.
    pub density: f64,
    /// Velocity of the water: `Uniform((vx, vy, vz))` m/s, world frame, or a depth profile
    /// `Profile([(z, (vx, vy, vz)), ...])` with z in m (strictly increasing), linear between the
    /// given depths, constant (the nearest entry's) above the highest and below the lowest.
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
    /// Whether the water has a free surface at z = 0 (default true): a tether element above it
    /// keeps its weight only, one crossing it is loaded by its submerged part. `false`: the
    /// water fills all space, every tether element is wholly submerged whatever its height (the
    /// paper's model, Blintsov 2017, whose scenes set it); no waves then. Bodies are modelled
    /// wholly submerged either way.
    #[serde(default = "free_surface_default")]
    pub free_surface: bool,
    /// How the waves' linear (Airy) kinematics on the tethers are taken up to the instantaneous
    /// surface: `Wheeler` (default: every depth factor at z' = (z - eta) h / (h + eta), z - eta
    /// in deep water, so a crest's particles move as those at z = 0) or `None` (the formulas at
    /// the point below z = 0, those at z = 0 above it). Read only with `waves`.
    #[serde(default = "wave_stretching_default")]
    pub wave_stretching: Stretching,
}

fn wave_stretching_default() -> Stretching {
    Stretching::Wheeler
}

fn free_surface_default() -> bool {
    true
}

fn auto_rtol() -> f64 {
    1e-3
}

fn auto_atol() -> f64 {
    1e-6
}

impl Default for Solver {
    /// `Auto` with its default tolerances (rtol 1e-3, atol 1e-6).
    fn default() -> Self {
        Solver::Auto {
            rtol: auto_rtol(),
            atol: auto_atol(),
            h_max: None,
        }
    }
}

/// Time integrator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Solver {
    /// Chooses `Dopri5` or `Implicit` (the ESDIRK 3(2)) with these settings from the scene when
    /// it is built (docs/scene.md, "Solver"; [`crate::auto`]): the implicit scheme for one
    /// exact-regulator tether between points with at least [`crate::AUTO_IMPLICIT_ELEMENTS`]
    /// elements, and for bodies with exact-regulator tethers whose ends at the bodies are
    /// regulated links where the Jacobian's fastest rate at t = 0 asks DOPRI5 for at least
    /// [`crate::AUTO_STIFFNESS_RATIO`] steps per output step; the explicit one otherwise.
    /// `summary.json` says which and why.
    Auto {
        /// Relative tolerance, in (0, 1); default 1e-3.
        #[serde(default = "auto_rtol")]
        rtol: f64,
        /// Absolute tolerance (m, m/s), in (0, 1); default 1e-6.
        #[serde(default = "auto_atol")]
        atol: f64,
        /// Largest step, s (default: none).
        #[serde(default)]
        h_max: Option<f64>,
    },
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
        scheme: undertow_ode::ImplicitScheme,
        /// The stages' Newton steps: `Simplified` (the default), `Anderson`, `Refreshed`,
        /// `Predicted` or `PredictedOnce`.
        #[serde(default)]
        newton: undertow_ode::NewtonIteration,
    },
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

/// A rigid body (vessel, ROV): the body crate's scene entry `Body(...)`, see docs/bodies.md.
pub use undertow_body::spec::{BodySpec, WavesSpec};
pub use undertow_core::Current;
/// A point: the graph crate's scene entry `Point(...)`.
pub use undertow_graph::spec::{MotionSpec, PointSpec};
pub use undertow_graph::{HarmonicComponent, VelocitySegment};
pub use undertow_ocean::{ContactLaw, Coulomb, Friction, ObstacleShape, Seabed, Stretching};
/// A tether: the tether crate's scene entry `Tether(...)`.
pub use undertow_tether::spec::{Drag, End, InitialShape, TetherSpec, WinchSpec};
pub use undertow_tether::{
    AddedMass, Ends, InternalModel, Regulator, Slack, WinchEnd, WinchSegment,
};

/// The file's name for a tether's `model`: the tether crate's [`InternalModel`].
pub type TetherModelSpec = InternalModel;

impl Water {
    /// The medium every component sees (`Env::water`): density and current.
    pub fn medium(&self) -> undertow_core::Water {
        undertow_core::Water {
            density: self.density,
            current: self.current.clone(),
        }
    }
}

#[cfg(test)]
mod figures_tests {
    use super::Output;

    fn figures(src: &str) -> Result<super::Figures, ron::error::SpannedError> {
        ron::from_str::<Output>(&format!("Output(dt: 0.1, {src})")).map(|o| o.figures)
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
