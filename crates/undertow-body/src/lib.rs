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
//! * [`error`]: [`BodyError`], why a body could not be built;
//! * `spec` (feature `serde`): the serde types of a scene's `Body(...)` entry and `spec::build`;
//! * [`system`]: one body alone in an environment as an ODE system (tests, examples).
//!
//! See `docs/bodies.md` for the equations, the frames and the validation.
#![warn(missing_docs)]

pub mod allocation;
pub mod component;
pub mod contact;
pub mod error;
pub mod fossen;
pub mod frames;
pub mod kinematics;
pub mod presets;
#[cfg(feature = "serde")]
pub mod spec;
pub mod system;
pub mod thruster;
pub mod waves;

pub use allocation::{Allocation, Allocator};
pub use component::{Body, Command, CommandStep, ForceStep, InitialState};
pub use fossen::{BodyModel, BodyParams, Coriolis, CrossFlow, PointWeight, Restoring};
pub use frames::{Matrix6, Vector6};
#[cfg(feature = "serde")]
pub use spec::{build, BodySpec};
pub use thruster::Thruster;
pub use waves::{RaoTable, SeaState};

pub use error::BodyError;
