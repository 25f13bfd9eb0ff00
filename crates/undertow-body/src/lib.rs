//! Rigid marine bodies for undertow: 6-DOF vessels and ROVs after Fossen (2021), with added
//! mass, linear/quadratic damping, restoring forces, thrusters with allocation, current and
//! RAO-driven wave motion; presets `supply`, `otter` (Python Vehicle Simulator) and
//! `bluerov2_heavy` (von Benzon et al. 2022).
//!
//! * [`fossen`]: the model ([`BodyModel`], immutable, FRD axes) and ν̇ without allocation;
//! * [`frames`]: the one place converting NED/FRD ↔ world z up / body FLU;
//! * [`kinematics`]: quaternions in the state, Euler angles on output;
//! * [`thruster`], [`allocation`]: actuators and thrust allocation;
//! * [`waves`]: RAO tables, regular and JONSWAP seas (seeded), wave-frequency motion;
//! * [`presets`]: the three presets with every number's origin;
//! * [`component`]: [`Body`], the scene component (`Role::Node`);
//! * [`contact`]: a body's contact points against the seabed and obstacles;
//! * [`spec`]: the serde types of a scene's `Body(...)` entry and [`spec::build`];
//! * [`system`]: one body alone in an environment as an ODE system (tests, examples).
//!
//! See `docs/bodies.md` for the equations, the frames and the validation.
#![warn(missing_docs)]

pub mod allocation;
pub mod component;
pub mod contact;
pub mod fossen;
pub mod frames;
pub mod kinematics;
pub mod presets;
pub mod spec;
pub mod system;
pub mod thruster;
pub mod waves;

pub use allocation::{Allocation, Allocator};
pub use component::{Body, Command, CommandStep, ForceStep, InitialState};
pub use fossen::{BodyModel, BodyParams, Coriolis, CrossFlow, PointWeight, Restoring};
pub use frames::{Matrix6, Vector6};
pub use spec::{build, BodySpec};
pub use thruster::Thruster;
pub use waves::{RaoTable, SeaState};

/// Why a body could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BodyError {
    /// A parameter is out of its range or inconsistent.
    #[error("invalid body model: {0}")]
    Invalid(String),
    /// A preset name that does not exist.
    #[error("unknown body preset `{0}` (expected one of: supply, otter, bluerov2_heavy)")]
    UnknownPreset(String),
    /// A field of a scene's body entry is wrong.
    #[error("body `{body}`, field `{field}`: {message}")]
    Spec {
        /// The body's name.
        body: String,
        /// The field, as a path (`command.Force[1].t`).
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
}

impl BodyError {
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        BodyError::Invalid(message.into())
    }
}
