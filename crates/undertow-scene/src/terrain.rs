//! From the scene's seabed, obstacles and contact parameters to the ocean crate's terrain and
//! contact law.

use std::path::Path;
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use undertow_body::contact::BodyContactPoint;
use undertow_ocean::{
    Bathymetry, BathymetryError, ContactLaw, Coulomb, Friction, Obstacle, ObstacleShape, Obstacles,
    Seabed, Terrain,
};

use crate::schema::{ContactSpec, CoulombSpec, SceneFile, SeabedSpec, ShapeSpec};

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Why the ocean crate refused a scene's terrain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// The obstacles (a shape's size, the count).
    #[error("{0}")]
    Obstacles(String),
    /// The seabed's grid or MoorDyn file.
    #[error("seabed: {0}")]
    Seabed(#[from] BathymetryError),
    /// The MoorDyn bathymetry file (cannot be read or parsed).
    #[error("seabed: {0}")]
    SeabedFile(String),
}

/// The scene's terrain, or `None` when it has neither a seabed nor obstacles.
pub fn terrain(scene: &SceneFile) -> Result<Option<Arc<Terrain>>, TerrainError> {
    let seabed = scene.seabed.as_ref().map(seabed).transpose()?;
    let obstacles = if scene.obstacles.is_empty() {
        None
    } else {
        let list: Vec<Obstacle> = scene
            .obstacles
            .iter()
            .map(|o| Obstacle {
                name: o.name.clone(),
                shape: shape(&o.shape),
                position: v3(o.position),
                orientation: UnitQuaternion::from_euler_angles(
                    o.orientation[0],
                    o.orientation[1],
                    o.orientation[2],
                ),
            })
            .collect();
        Some(Obstacles::new(&list).map_err(TerrainError::Obstacles)?)
    };
    Ok(Terrain::shared(seabed, obstacles))
}

fn seabed(s: &SeabedSpec) -> Result<Seabed, TerrainError> {
    Ok(match s {
        SeabedSpec::Flat { depth } => Seabed::Flat { depth: *depth },
        SeabedSpec::Plane {
            depth,
            slope_x,
            slope_y,
        } => Seabed::Plane {
            depth: *depth,
            slope_x: *slope_x,
            slope_y: *slope_y,
        },
        SeabedSpec::Grid { x, y, depth } => {
            let z = depth
                .iter()
                .map(|row| row.iter().map(|d| -d).collect())
                .collect();
            Seabed::Grid(Bathymetry::new(x.clone(), y.clone(), z)?)
        }
        SeabedSpec::MoorDyn { file } => Seabed::Grid(
            Bathymetry::read_moordyn(Path::new(file)).map_err(TerrainError::SeabedFile)?,
        ),
    })
}

fn shape(s: &ShapeSpec) -> ObstacleShape {
    match s {
        ShapeSpec::Box { half_extents } => ObstacleShape::Box {
            half_extents: v3(*half_extents),
        },
        ShapeSpec::Cylinder { radius, length } => ObstacleShape::Cylinder {
            radius: *radius,
            length: *length,
        },
        ShapeSpec::Capsule { radius, length } => ObstacleShape::Capsule {
            radius: *radius,
            length: *length,
        },
        ShapeSpec::Sphere { radius } => ObstacleShape::Sphere { radius: *radius },
        ShapeSpec::Mesh {
            vertices,
            triangles,
        } => ObstacleShape::Mesh {
            vertices: vertices.iter().map(|p| v3(*p)).collect(),
            triangles: triangles.clone(),
        },
    }
}

fn coulomb(c: &CoulombSpec) -> Coulomb {
    Coulomb {
        static_: c.mu_static,
        kinetic: c.mu_kinetic,
    }
}

/// A body's contact points as its scene entry gives them.
pub fn body_points(spec: &crate::schema::BodySpec) -> Vec<BodyContactPoint> {
    spec.contact_points
        .iter()
        .map(|p| BodyContactPoint {
            offset_b: v3(p.offset),
            radius: p.radius,
            area: p.area,
        })
        .collect()
}

/// The scene's contact law.
pub fn contact_law(c: &ContactSpec) -> ContactLaw {
    ContactLaw {
        stiffness: c.stiffness,
        damping: c.damping,
        friction: Friction {
            axial: coulomb(&c.friction.axial),
            lateral: coulomb(&c.friction.lateral),
            slip_speed: c.friction.slip_speed,
        },
    }
}
