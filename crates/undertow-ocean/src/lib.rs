//! What a scene's tethers and bodies can touch: a seabed, obstacles, and the contact law; and
//! the sea state (waves) they share. Gravity, the water's density and its current (the
//! environment every component sees) are `undertow-core`'s `Env`.
//!
//! Frame: world, right-handed, z up, origin at the mean free surface (depth is negative z).
//! Units: SI.
#![warn(missing_docs)]

mod broad_phase;
pub mod contact;
pub mod obstacles;
pub mod seabed;
pub mod waves;

pub use contact::{
    contact_force, ContactForce, ContactLaw, ContactPoint, Coulomb, Friction, Terrain, Touch,
    MOORDYN_DAMPING, MOORDYN_STIFFNESS,
};
pub use obstacles::{GeometryError, Obstacle, ObstacleError, ObstacleShape, Obstacles};
pub use seabed::{Bathymetry, BathymetryError, MoorDynFileError, Seabed};
pub use waves::{Kinematics, Sea, SeaState, Stretching, WaveComponent, WaveError};
