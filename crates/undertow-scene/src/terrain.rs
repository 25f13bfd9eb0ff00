//! From the scene's seabed and obstacles to the ocean crate's terrain (the contact law and the
//! obstacles' shapes are the ocean crate's own types, parsed as they are).

use std::path::Path;
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use undertow_ocean::{
    Bathymetry, BathymetryError, MoorDynFileError, Obstacle, ObstacleError, Obstacles, Seabed,
    Terrain,
};

use crate::schema::{BathymetrySpec, SceneFile, SeabedSpec};

/// Why the ocean crate refused a scene's terrain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// The obstacles (a shape's size, the count).
    #[error("{0}")]
    Obstacles(ObstacleError),
    /// The seabed's grid or MoorDyn file.
    #[error("seabed: {0}")]
    Seabed(#[from] BathymetryError),
    /// The MoorDyn bathymetry file (cannot be read or parsed).
    #[error("seabed: {0}")]
    SeabedFile(#[from] MoorDynFileError),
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
                shape: o.shape.clone(),
                position: Vector3::from(o.position),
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
        SeabedSpec::Surface(s) => s.clone(),
        SeabedSpec::Bathymetry(BathymetrySpec::Grid { x, y, depth }) => {
            let z = depth
                .iter()
                .map(|row| row.iter().map(|d| -d).collect())
                .collect();
            Seabed::Grid(Bathymetry::new(x.clone(), y.clone(), z)?)
        }
        SeabedSpec::Bathymetry(BathymetrySpec::MoorDyn { file }) => {
            Seabed::Grid(Bathymetry::read_moordyn(Path::new(file))?)
        }
    })
}
