//! The scene's `Body(...)` entry (serde, RON) and [`build`].
//!
//! Units SI; frames: **world z up** for poses, **body FLU** (x forward, y left, z up) for
//! velocities, forces, offsets and custom-model coefficients (for a diagonal matrix FLU and
//! Fossen's FRD coincide; see [`crate::frames`]).
//!
//! ```ron
//! Body(
//!     name: "rov",
//!     model: Preset("bluerov2_heavy"),
//!     pose: (position: (0.0, 0.0, -20.0), orientation: (0.0, 0.0, 0.0)),
//!     velocity: (linear: (0.0, 0.0, 0.0), angular: (0.0, 0.0, 0.0)),
//!     command: Force([(t: 0.0, force: (40.0, 0.0, 0.0), moment: (0.0, 0.0, 0.0))]),
//! )
//! ```

use crate::component::{Body, Command, CommandStep, ForceStep, InitialState};
use crate::contact::BodyContactPoint;
use crate::fossen::{rigid_body_mass_matrix, BodyModel, BodyParams, Coriolis, Restoring};
use crate::frames::{flu_to_frd, matrix3_swap, matrix6_swap, Matrix6, Vector6};
use crate::kinematics::quaternion_from_euler_zyx;
use crate::presets;
use crate::thruster::Thruster;
use crate::waves::{Sea, SeaState};
use crate::BodyError;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use undertow_core::Env;

/// Gravity [m/s²] used by [`build`] for wave numbers (`build_in` takes the scene's).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// One rigid body of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Body", deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name; output columns are `<name>.x` etc.
    pub name: String,
    /// The model: a preset or a custom model.
    pub model: ModelSpec,
    /// Initial pose (default: at the origin, level, heading along world x).
    #[serde(default)]
    pub pose: PoseSpec,
    /// Initial velocity (default: at rest).
    #[serde(default)]
    pub velocity: VelocitySpec,
    /// What drives the thrusters (default: nothing).
    #[serde(default)]
    pub command: CommandSpec,
    /// Waves acting on a surface vessel with an RAO table (default: none, and then nothing
    /// about waves is computed).
    #[serde(default)]
    pub waves: Option<WavesSpec>,
    /// Contact points against the scene's seabed and obstacles (skids, a cage's base corners);
    /// default none.
    #[serde(default)]
    pub contact_points: Vec<BodyContactPoint>,
    /// Outer dimensions (length along body x, width along y, height along z) \[m\] of the box,
    /// centred on the body origin in body axes (FLU), that figures and the replay draw; drawing
    /// only, no physics. *Default*: the preset's ([`presets::preset_dimensions`]), none for a
    /// custom model (then the body is drawn as a marker).
    #[serde(default)]
    pub dimensions: Option<[f64; 3]>,
}

/// The model of a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ModelSpec {
    /// A preset: `"supply"`, `"otter"` or `"bluerov2_heavy"`.
    Preset(String),
    /// A model given in full.
    Custom(Box<CustomModelSpec>),
}

/// Initial pose.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Position of the body origin \[m\], world frame.
    #[serde(default)]
    pub position: [f64; 3],
    /// zyx Euler angles (roll, pitch, yaw) \[rad\] of body FLU in the world frame.
    #[serde(default)]
    pub orientation: [f64; 3],
}

/// Initial velocity, body FLU.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocitySpec {
    /// (u, v, w) [m/s], body FLU.
    #[serde(default)]
    pub linear: [f64; 3],
    /// (p, q, r) [rad/s], body FLU.
    #[serde(default)]
    pub angular: [f64; 3],
}

/// Thruster command.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum CommandSpec {
    /// No command (thrusters idle).
    #[default]
    None,
    /// One command per thruster, constant, in each thruster's unit (PVS supply: RPM; Otter:
    /// rad/s; BlueROV2: normalized throttle in [−1, 1]).
    Constant(Vec<f64>),
    /// Piecewise-constant thruster commands; zero before the first step.
    Piecewise(Vec<CommandStepSpec>),
    /// Piecewise-constant desired body force through thrust allocation; zero before the first
    /// step. One step for a constant demand.
    Force(Vec<ForceStepSpec>),
}

/// A step of a piecewise thruster command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandStepSpec {
    /// Start \[s\], increasing.
    pub t: f64,
    /// One command per thruster.
    pub values: Vec<f64>,
}

/// A step of a desired body force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceStepSpec {
    /// Start \[s\], increasing.
    pub t: f64,
    /// Force (X, Y, Z) \[N\], body FLU.
    #[serde(default)]
    pub force: [f64; 3],
    /// Moment (K, M, N) [N m] about the body origin, body FLU.
    #[serde(default)]
    pub moment: [f64; 3],
}

/// Waves on a surface vessel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum WavesSpec {
    /// A regular wave.
    Regular {
        /// Amplitude \[m\].
        amplitude: f64,
        /// Frequency [rad/s].
        omega: f64,
        /// Direction the waves travel \[rad\], world frame (π: toward −x, a head sea for a
        /// vessel heading along +x).
        direction: f64,
        /// Phase of the elevation at the origin at t = 0 \[rad\].
        #[serde(default)]
        phase: f64,
    },
    /// An irregular long-crested sea from a JONSWAP spectrum.
    Jonswap {
        /// Significant wave height \[m\].
        hs: f64,
        /// Peak period \[s\].
        tp: f64,
        /// Peakedness [-] (default 3.3).
        #[serde(default = "default_gamma")]
        gamma: f64,
        /// Direction the waves travel \[rad\], world frame.
        direction: f64,
        /// Number of components (default 100).
        #[serde(default = "default_components")]
        components: usize,
        /// Lowest frequency [rad/s] (default 0.5 ω_p).
        #[serde(default)]
        omega_min: Option<f64>,
        /// Highest frequency [rad/s] (default 4 ω_p).
        #[serde(default)]
        omega_max: Option<f64>,
        /// PRNG seed (default 0): the same seed gives the same sea.
        #[serde(default)]
        seed: u64,
    },
}

impl WavesSpec {
    /// The sea state this entry describes, its defaults filled in (JONSWAP's frequency range
    /// 0.5 to 4 times the peak frequency).
    pub fn sea_state(&self) -> SeaState {
        match *self {
            WavesSpec::Regular {
                amplitude,
                omega,
                direction,
                phase,
            } => SeaState::Regular {
                amplitude,
                omega,
                direction,
                phase,
            },
            WavesSpec::Jonswap {
                hs,
                tp,
                gamma,
                direction,
                components,
                omega_min,
                omega_max,
                seed,
            } => {
                let wp = TAU / tp;
                SeaState::Jonswap {
                    hs,
                    tp,
                    gamma,
                    direction,
                    components,
                    omega_min: omega_min.unwrap_or(0.5 * wp),
                    omega_max: omega_max.unwrap_or(4.0 * wp),
                    seed,
                }
            }
        }
    }
}

/// Puts `body`, built from `spec`, in the scene's sea `sea`: a vessel with a motion RAO table
/// (preset "supply") gets its wave-frequency motion from it and `Ok(true)`; other bodies are
/// not moved by waves (`Ok(false)`). A body with waves of its own is refused: one sea per
/// scene.
pub fn set_sea(spec: &BodySpec, body: &mut Body, sea: &Sea) -> Result<bool, BodyError> {
    let name = spec.name.as_str();
    if spec.waves.is_some() {
        return Err(spec_err(
            name,
            "waves",
            "a body's own waves and the scene's water.waves at once: keep one (water.waves \
             moves every vessel with a motion RAO table and loads the tethers)",
        ));
    }
    let rao = match &spec.model {
        ModelSpec::Preset(p) => presets::preset_rao(p).map_err(|e| spec_err(name, "model", e))?,
        ModelSpec::Custom(_) => None,
    };
    Ok(match rao {
        Some(rao) => {
            body.set_waves(sea.clone(), &rao);
            true
        }
        None => false,
    })
}

fn default_gamma() -> f64 {
    3.3
}

fn default_components() -> usize {
    100
}

/// A 6×6 matrix (acting on (u, v, w, p, q, r)), body FLU.
// Parsed once per scene: the size of the full variant is irrelevant.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum MatrixSpec {
    /// All zero.
    #[default]
    Zero,
    /// Diagonal entries.
    Diagonal([f64; 6]),
    /// Rows of the full matrix.
    Full([[f64; 6]; 6]),
}

impl MatrixSpec {
    fn to_frd(&self) -> Matrix6 {
        match self {
            MatrixSpec::Zero => Matrix6::zeros(),
            MatrixSpec::Diagonal(d) => Matrix6::from_diagonal(&Vector6::from(*d)),
            MatrixSpec::Full(rows) => matrix6_swap(&Matrix6::from_fn(|i, j| rows[i][j])),
        }
    }
}

/// Inertia about the centre of gravity [kg m²], body FLU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum InertiaSpec {
    /// (I_xx, I_yy, I_zz).
    Diagonal([f64; 3]),
    /// Rows of the full symmetric tensor.
    Full([[f64; 3]; 3]),
}

/// Restoring forces of a custom model.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum RestoringSpec {
    /// None.
    #[default]
    None,
    /// Fully submerged: buoyancy `ρ g volume` at the centre of buoyancy.
    Submerged {
        /// Displaced volume \[m³\].
        volume: f64,
        /// Centre of buoyancy \[m\], body FLU.
        center_of_buoyancy: [f64; 3],
    },
    /// Surface vessel, linear about the floating equilibrium at the body origin:
    /// `τ = −G η`, η = (x, y, z, roll, pitch, yaw) in the world frame, G in body FLU.
    Surface {
        /// G (6×6) [N/m, N, N m].
        matrix: MatrixSpec,
    },
}

/// Which Coriolis terms to model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoriolisSpec {
    /// Rigid-body term.
    pub rigid: bool,
    /// Added-mass term.
    pub added: bool,
}

impl Default for CoriolisSpec {
    fn default() -> Self {
        Self {
            rigid: true,
            added: true,
        }
    }
}

/// A thruster of a custom model, body FLU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterSpec {
    /// Name, unique within the body.
    pub name: String,
    /// A point on the line of action \[m\], body FLU.
    pub position: [f64; 3],
    /// Direction of positive thrust, body FLU (normalized here; must not be zero).
    pub direction: [f64; 3],
    /// Forward coefficient [N/unit²].
    pub k_forward: f64,
    /// Reverse coefficient [N/unit²].
    pub k_reverse: f64,
    /// Lowest command [unit], <= 0.
    pub command_min: f64,
    /// Highest command [unit], >= 0.
    pub command_max: f64,
    /// Lag time constant \[s\], > 0.
    pub time_constant: f64,
}

/// A custom body model, body FLU about the body origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomModelSpec {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of gravity \[m\], body FLU.
    #[serde(default)]
    pub center_of_gravity: [f64; 3],
    /// Inertia about the centre of gravity.
    pub inertia: InertiaSpec,
    /// Added mass (default zero).
    #[serde(default)]
    pub added_mass: MatrixSpec,
    /// Linear damping [N s/m, N m s] (default zero).
    #[serde(default)]
    pub linear_damping: MatrixSpec,
    /// Quadratic damping on |ν|ν [N s²/m², N m s²] (default zero).
    #[serde(default)]
    pub quadratic_damping: MatrixSpec,
    /// Restoring forces (default none).
    #[serde(default)]
    pub restoring: RestoringSpec,
    /// Coriolis terms (default both on).
    #[serde(default)]
    pub coriolis: CoriolisSpec,
    /// Free DOFs (surge, sway, heave, roll, pitch, yaw) (default all).
    #[serde(default = "all_dofs")]
    pub dofs: [bool; 6],
    /// Thrusters (default none).
    #[serde(default)]
    pub thrusters: Vec<ThrusterSpec>,
}

fn all_dofs() -> [bool; 6] {
    [true; 6]
}

fn spec_err(body: &str, field: &str, e: impl std::fmt::Display) -> BodyError {
    BodyError::Spec {
        body: body.to_string(),
        field: field.to_string(),
        message: e.to_string(),
    }
}

fn custom_params(c: &CustomModelSpec) -> BodyParams {
    let v = |a: &[f64; 3]| flu_to_frd(&Vector3::from(*a));
    let r_g = v(&c.center_of_gravity);
    let i_g = matrix3_swap(&match &c.inertia {
        InertiaSpec::Diagonal(d) => Matrix3::from_diagonal(&Vector3::from(*d)),
        InertiaSpec::Full(r) => Matrix3::from_fn(|i, j| r[i][j]),
    });
    let restoring = match &c.restoring {
        RestoringSpec::None => Restoring::None,
        RestoringSpec::Submerged {
            volume,
            center_of_buoyancy,
        } => Restoring::Submerged {
            volume: *volume,
            r_b_frd: v(center_of_buoyancy),
        },
        RestoringSpec::Surface { matrix } => Restoring::Surface {
            g_matrix: matrix.to_frd(),
            point_weights: Vec::new(),
        },
    };
    BodyParams {
        mass: c.mass,
        r_g_frd: r_g,
        m_rb: rigid_body_mass_matrix(c.mass, &r_g, &i_g),
        m_a: c.added_mass.to_frd(),
        d_linear: c.linear_damping.to_frd(),
        d_quadratic: c.quadratic_damping.to_frd(),
        cross_flow: None,
        restoring,
        coriolis: Coriolis {
            rigid: c.coriolis.rigid,
            added: c.coriolis.added,
        },
        dofs: c.dofs,
        thrusters: c
            .thrusters
            .iter()
            .map(|t| {
                let d = Vector3::from(t.direction);
                Thruster {
                    name: t.name.clone(),
                    position_frd: v(&t.position),
                    direction_frd: flu_to_frd(&(d / d.norm())),
                    k_forward: t.k_forward,
                    k_reverse: t.k_reverse,
                    command_min: t.command_min,
                    command_max: t.command_max,
                    time_constant: t.time_constant,
                }
            })
            .collect(),
    }
}

/// Builds the body of `spec`, with gravity [`STANDARD_GRAVITY`] for wave numbers.
pub fn build(spec: &BodySpec) -> Result<Body, BodyError> {
    build_with_gravity(spec, STANDARD_GRAVITY)
}

/// Builds the body of `spec` for the scene environment `env` (its gravity for wave numbers;
/// the body keeps no copy: the graph passes the environment to every evaluation).
pub fn build_in(spec: &BodySpec, env: &Env) -> Result<Body, BodyError> {
    build_with_gravity(spec, env.gravity)
}

fn build_with_gravity(spec: &BodySpec, gravity: f64) -> Result<Body, BodyError> {
    let name = spec.name.as_str();
    if name.is_empty() {
        return Err(spec_err(name, "name", "must not be empty"));
    }
    let params = match &spec.model {
        ModelSpec::Preset(p) => presets::preset(p).map_err(|e| spec_err(name, "model", e))?,
        ModelSpec::Custom(c) => {
            if let Some(t) = c.thrusters.iter().find(|t| {
                let n = Vector3::from(t.direction).norm();
                !(n > 0.0 && n.is_finite())
            }) {
                return Err(spec_err(
                    name,
                    &format!("model.Custom.thrusters[{}].direction", t.name),
                    "must be a non-zero finite vector",
                ));
            }
            custom_params(c)
        }
    };
    let model = BodyModel::new(params).map_err(|e| spec_err(name, "model", e))?;
    let o = spec.pose.orientation;
    let initial = InitialState {
        position_w: Vector3::from(spec.pose.position),
        orientation: quaternion_from_euler_zyx(o[0], o[1], o[2]),
        nu_b: Vector6::new(
            spec.velocity.linear[0],
            spec.velocity.linear[1],
            spec.velocity.linear[2],
            spec.velocity.angular[0],
            spec.velocity.angular[1],
            spec.velocity.angular[2],
        ),
        thruster_states: None,
    };
    let command = match &spec.command {
        CommandSpec::None => Command::None,
        CommandSpec::Constant(v) => Command::Thrusters(vec![CommandStep {
            t: f64::NEG_INFINITY,
            values: v.clone(),
        }]),
        CommandSpec::Piecewise(steps) => Command::Thrusters(
            steps
                .iter()
                .map(|s| CommandStep {
                    t: s.t,
                    values: s.values.clone(),
                })
                .collect(),
        ),
        CommandSpec::Force(steps) => Command::Force(
            steps
                .iter()
                .map(|s| ForceStep {
                    t: s.t,
                    tau_b: Vector6::new(
                        s.force[0],
                        s.force[1],
                        s.force[2],
                        s.moment[0],
                        s.moment[1],
                        s.moment[2],
                    ),
                })
                .collect(),
        ),
    };
    let mut body =
        Body::new(name, model, initial, command).map_err(|e| spec_err(name, "command", e))?;
    let dimensions = match (&spec.dimensions, &spec.model) {
        (Some(d), _) => Some(*d),
        (None, ModelSpec::Preset(p)) => presets::preset_dimensions(p),
        (None, ModelSpec::Custom(_)) => None,
    };
    if let Some(d) = dimensions {
        if !d.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(spec_err(
                name,
                "dimensions",
                format!("{d:?}: expected (length, width, height) in m, each finite and > 0"),
            ));
        }
        body.set_dimensions(d);
    }
    if let Some(w) = &spec.waves {
        let rao = match &spec.model {
            ModelSpec::Preset(p) => {
                presets::preset_rao(p).map_err(|e| spec_err(name, "waves", e))?
            }
            ModelSpec::Custom(_) => None,
        };
        let rao = rao.ok_or_else(|| {
            spec_err(
                name,
                "waves",
                "waves need a vessel with a motion RAO table (preset \"supply\")",
            )
        })?;
        let sea = w.sea_state();
        let sea = sea
            .realize(gravity)
            .map_err(|e| spec_err(name, "waves", e))?;
        body.set_waves(sea, &rao);
    }
    Ok(body)
}
