//! The RON scene format of undertow: the file's types ([`schema`]), loading with positioned
//! errors ([`load()`], [`parse`]), and validation of every value ([`validate`]).
//!
//! The format is described in `docs/scene.md`; `assets/scenes/spec_paper_5_1.ron` is the
//! contract it must keep loading.
#![warn(missing_docs)]

pub mod auto;
pub mod build;
pub mod controllers;
pub mod error;
pub mod limits;
pub mod load;
pub mod locate;
pub mod schema;
pub mod sea;
pub mod terrain;
pub mod validate;

pub use auto::{
    fastest_rate, run_cost, CostWeights, AUGMENTED_COST, AUTO_IMPLICIT_ELEMENTS,
    AUTO_STIFFNESS_RATIO, BLOCK_COST,
};
pub use build::{build, output_instants, BuildFailure, Simulation};
pub use controllers::{ControllerSpec, SensorModel};
pub use error::SceneError;
pub use limits::Limits;
pub use load::{load, load_simulation, load_with, parse, parse_with};
pub use schema::*;
