//! The scene graph: nodes (points, bodies) own ports, edges (tethers) connect them; one state
//! vector with a block per component; one coupled right-hand side for the integrator.
//!
//! Build a scene with [`Builder`] (unique names, ports allocated once), [`Builder::finish`] it
//! into a [`Graph`] (topology frozen, buffers allocated), and [`run`] it with any
//! [`undertow_ode::Method`] (one integration over the span; the product's run loop,
//! `undertow_sim::run`, gives the same rows through the stepping simulator). A [`Model`] makes
//! several runs' data from one built scene. The graph evaluates its components in three stages (see
//! `undertow-core`): nodes publish port kinematics, edges derive and load ports, nodes derive.
#![warn(missing_docs)]

mod builder;
mod coupling;
mod graph;
mod model;
pub mod point;
mod run;
#[cfg(feature = "serde")]
pub mod spec;

pub use builder::{BuildError, Builder};
pub use graph::{Graph, Shape};
pub use model::Model;
pub use point::{Harmonic, HarmonicComponent, Motion, Piecewise, Point, VelocitySegment};
pub use run::{run, Recorder};
