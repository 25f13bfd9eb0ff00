//! Flexible tethers as chains of point elements (Blintsov 2017).
//!
//! A tether of N point elements p_1..p_N hangs between a `from` port (the paper's root, node 0)
//! and a `to` port (the fast end, node N + 1) or ends free. Link k joins node k and node k + 1.
//! Each element feels gravity, buoyancy and drag in its natural frame ([`drag`]); the links are
//! held by one of the internal models of [`InternalModel`]:
//!
//! - ACEAM with the paper's axial regulator ([`aceam::axial`], eqs. 5-6, O(N));
//! - ACEAM with the exact regulator ([`aceam::exact`], a tridiagonal solve, O(N));
//! - lumped masses on springs that cannot push ([`lms`]).
//!
//! A [`Winch`] at either end coils links one after the other (eq. 7). Equations as
//! implemented: docs/model.md.
#![warn(missing_docs)]

pub mod aceam;
pub mod contact;
pub mod drag;
pub mod equilibrium;
mod layout;
pub mod lms;
mod params;
pub mod shape;
#[cfg(feature = "serde")]
pub mod spec;
mod tether;
pub mod winch;

pub use contact::{ContactTally, ElementContact};
pub use equilibrium::{equilibrium, equilibrium_on, EquilibriumError};
pub use params::{
    AddedMass, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, TetherParams,
};
pub use shape::{lay_along_polyline, lay_along_polyline_behind, lay_tether, ShapeError};
pub use tether::{Tether, TetherError, FORCE_AXES, FORCE_SOURCES, OUTPUT_COLUMNS};
pub use winch::{Winch, WinchEnd, WinchSegment};

/// Relative shortening beyond which a rope link counts as slack and carries no force until it
/// is taut again: a link with l < l_g (1 - SLACK_BAND) is not regulated.
pub const SLACK_BAND: f64 = 1e-3;

/// Time constant \[s\] with which coiled elements follow the drum (the `from` port), so that an
/// element released again starts at the drum with the drum's velocity.
pub const COILED_TRACKING: f64 = 0.02;

/// Fraction of l_link below which the centripetal term of the link at a winch drum (exact
/// regulator, constraint ends) is taken at that radius instead of the link's length, so that
/// the regulated tension stays bounded as the link is coiled to nothing.
pub const DRUM_LINK_FLOOR: f64 = 0.1;
