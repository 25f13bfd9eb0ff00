//! The environment every component sees: gravity, water (density) and current; and what a
//! scene's tethers and bodies can touch: a seabed, obstacles, and the contact law; and the sea
//! state (waves) they share.
//!
//! Frame: world, right-handed, z up, origin at the mean free surface (depth is negative z).
//! Units: SI. Designed so that a depth profile of the current costs nothing for scenes that
//! use a uniform one.
#![warn(missing_docs)]

use nalgebra::Vector3;

mod broad_phase;
pub mod contact;
pub mod obstacles;
pub mod seabed;
pub mod waves;

pub use contact::{
    contact_force, ContactForce, ContactLaw, ContactPoint, Coulomb, Friction, Terrain, Touch,
    MOORDYN_DAMPING, MOORDYN_STIFFNESS,
};
pub use obstacles::{Obstacle, ObstacleShape, Obstacles};
pub use seabed::{Bathymetry, BathymetryError, MoorDynFileError, Seabed};
pub use waves::{Kinematics, Sea, SeaState, Stretching, WaveComponent, WaveError};

/// The environment of a scene. Immutable during a run (model, not state).
#[derive(Debug, Clone, PartialEq)]
pub struct Env {
    /// Gravitational acceleration magnitude [m/s^2], acting along -z.
    pub gravity: f64,
    /// The water, or `None` for vacuum (no buoyancy, drag or added mass).
    pub water: Option<Water>,
}

impl Env {
    /// Gravity vector [m/s^2], world frame.
    pub fn gravity_w(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, -self.gravity)
    }

    /// Water density [kg/m^3]; 0 in vacuum.
    pub fn density(&self) -> f64 {
        self.water.as_ref().map_or(0.0, |w| w.density)
    }

    /// Current velocity [m/s], world frame, at the point `p_w` \[m\]; zero in vacuum.
    #[inline]
    pub fn current_at(&self, p_w: &Vector3<f64>) -> Vector3<f64> {
        match &self.water {
            Some(w) => w.current.velocity_at(p_w),
            None => Vector3::zeros(),
        }
    }
}

/// Sea water properties.
#[derive(Debug, Clone, PartialEq)]
pub struct Water {
    /// Density [kg/m^3], > 0.
    pub density: f64,
    /// The current field.
    pub current: Current,
}

/// A current velocity field, world frame [m/s]; the scene file's `water.current`
/// (`Uniform((vx, vy, vz))` or `Profile([(z, (vx, vy, vz)), ...])`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub enum Current {
    /// The same velocity everywhere [m/s], world frame.
    Uniform(Vector3<f64>),
    /// Velocity against depth: `(z [m], velocity [m/s] world frame)` pairs with z strictly
    /// increasing; linear between them, constant beyond the ends.
    Profile(Vec<(f64, Vector3<f64>)>),
}

impl Current {
    /// The current velocity [m/s], world frame, at `p_w` \[m\].
    #[inline]
    pub fn velocity_at(&self, p_w: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Current::Uniform(v) => *v,
            Current::Profile(table) => profile_at(table, p_w.z),
        }
    }

    /// Whether the field is the same everywhere (lets a component evaluate it once per call).
    pub fn is_uniform(&self) -> bool {
        matches!(self, Current::Uniform(_))
    }
}

fn profile_at(table: &[(f64, Vector3<f64>)], z: f64) -> Vector3<f64> {
    match table {
        [] => Vector3::zeros(),
        [(_, v)] => *v,
        _ => {
            if z <= table[0].0 {
                return table[0].1;
            }
            for w in table.windows(2) {
                let ((z0, v0), (z1, v1)) = (w[0], w[1]);
                if z <= z1 {
                    let s = (z - z0) / (z1 - z0);
                    return v0 + (v1 - v0) * s;
                }
            }
            table[table.len() - 1].1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_interpolates_linearly_and_holds_beyond_ends() {
        let c = Current::Profile(vec![
            (-100.0, Vector3::new(0.0, 0.0, 0.0)),
            (0.0, Vector3::new(2.0, 0.0, 0.0)),
        ]);
        assert_eq!(c.velocity_at(&Vector3::new(0.0, 0.0, -50.0)).x, 1.0);
        assert_eq!(c.velocity_at(&Vector3::new(0.0, 0.0, -500.0)).x, 0.0);
        assert_eq!(c.velocity_at(&Vector3::new(0.0, 0.0, 5.0)).x, 2.0);
    }

    #[test]
    fn vacuum_has_no_density_and_no_current() {
        let env = Env {
            gravity: 9.81,
            water: None,
        };
        assert_eq!(env.density(), 0.0);
        assert_eq!(
            env.current_at(&Vector3::new(1.0, 2.0, 3.0)),
            Vector3::zeros()
        );
        assert_eq!(env.gravity_w().z, -9.81);
    }
}
