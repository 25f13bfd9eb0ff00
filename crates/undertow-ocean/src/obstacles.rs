//! Fixed obstacles placed by pose (pipelines, jacket legs, a cage's frame, rocks), their
//! geometry and point queries through parry3d-f64, found through a uniform grid built at
//! set-up (`broad_phase`: the same cost for 1 obstacle or thousands).
//!
//! parry is glam-based; this file is the one boundary: shapes and poses are converted once at
//! set-up, and a query converts only the query point (three numbers) and its answer.

use nalgebra::{UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};

use crate::broad_phase::Grid;
use crate::contact::Touch;

/// The most obstacles [`Obstacles::new`] takes (2^26; a scene allows far fewer).
pub const MAX_OBSTACLES: usize = 1 << 26;

/// An obstacle's shape in its own axes \[m\], centred on its origin; the scene file's
/// `obstacles[i].shape`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub enum ObstacleShape {
    /// A box with the given half extents along its x, y, z axes.
    Box {
        /// Half extents \[m\], each > 0.
        half_extents: Vector3<f64>,
    },
    /// A cylinder along its own x axis (a pipeline along x at zero rotation).
    Cylinder {
        /// Radius \[m\], > 0.
        radius: f64,
        /// Length \[m\], > 0.
        length: f64,
    },
    /// A capsule (a cylinder with hemispherical ends) along its own x axis.
    Capsule {
        /// Radius \[m\], > 0.
        radius: f64,
        /// Length of the cylindrical part \[m\], > 0.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius \[m\], > 0.
        radius: f64,
    },
    /// A closed triangle mesh (inside and outside from its pseudo-normals; a triangle's
    /// vertices counter-clockwise seen from outside).
    Mesh {
        /// Vertices \[m\], in the obstacle's axes.
        vertices: Vec<Vector3<f64>>,
        /// Triangles as indices into `vertices`.
        triangles: Vec<[u32; 3]>,
    },
}

/// An obstacle: a shape and where it is (fixed during a run).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Name (for messages).
    pub name: String,
    /// The shape, in the obstacle's axes.
    pub shape: ObstacleShape,
    /// Position of the obstacle's origin \[m\], world frame.
    pub position: Vector3<f64>,
    /// Orientation: the rotation from the obstacle's axes to the world frame.
    pub orientation: UnitQuaternion<f64>,
}

/// Why [`Obstacles::new`] refused a list: too many obstacles, or one of them (named) and what is
/// wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObstacleError {
    /// More than [`MAX_OBSTACLES`].
    #[error("{count} obstacles: expected at most {MAX_OBSTACLES}")]
    TooMany {
        /// The obstacles given.
        count: usize,
    },
    /// One obstacle's geometry or pose.
    #[error("obstacle `{obstacle}`: {problem}")]
    Invalid {
        /// The obstacle's name.
        obstacle: String,
        /// What is wrong with it.
        problem: GeometryError,
    },
}

/// What is wrong with one obstacle's geometry or pose (the value, and the expectation).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A size that is not a finite positive number.
    #[error("{what} {value}: expected a finite number > 0")]
    NotPositive {
        /// Which size ("radius", "half extent x", ...).
        what: &'static str,
        /// Its value \[m\].
        value: f64,
    },
    /// A pose with a non-finite number.
    #[error("pose (position {position:?}, orientation {orientation:?}): expected finite numbers")]
    Pose {
        /// Position \[m\], world frame.
        position: [f64; 3],
        /// Orientation quaternion (i, j, k, w).
        orientation: [f64; 4],
    },
    /// A mesh with no triangle.
    #[error("mesh with no triangles: expected at least one")]
    NoTriangles,
    /// A mesh vertex with a non-finite coordinate.
    #[error("mesh vertex {index}: expected finite coordinates")]
    Vertex {
        /// The vertex.
        index: usize,
    },
    /// A triangle indexing past the vertices.
    #[error("mesh triangle {index} {triangle:?}: expected vertex indices below {vertices}")]
    Triangle {
        /// The triangle.
        index: usize,
        /// Its vertex indices.
        triangle: [u32; 3],
        /// The number of vertices.
        vertices: usize,
    },
    /// A mesh parry3d refused.
    #[error("mesh: {0:?}")]
    Mesh(parry3d_f64::shape::TriMeshBuilderError),
}

/// The obstacles of a scene, ready for queries.
pub struct Obstacles {
    shapes: Vec<(SharedShape, Pose)>,
    /// the obstacles' boxes (world frame) on a uniform grid, in nalgebra, so that a point far
    /// from every obstacle is turned away before anything is converted
    grid: Grid,
}

impl std::fmt::Debug for Obstacles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Obstacles({} shapes)", self.shapes.len())
    }
}

#[inline]
fn v(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

impl Obstacles {
    /// Builds the shapes and their grid. Errors name the obstacle and what is wrong (a
    /// non-positive size, a mesh without triangles or with an index out of range, a non-finite
    /// pose).
    pub fn new(list: &[Obstacle]) -> Result<Self, ObstacleError> {
        if list.len() > MAX_OBSTACLES {
            // the grid indexes its entries (at most 32 per obstacle) by u32
            return Err(ObstacleError::TooMany { count: list.len() });
        }
        let mut shapes = Vec::with_capacity(list.len());
        for o in list {
            shapes.push(build(o).map_err(|problem| ObstacleError::Invalid {
                obstacle: o.name.clone(),
                problem,
            })?);
        }
        let boxes: Vec<_> = shapes
            .iter()
            .map(|(s, p)| {
                let b = s.compute_aabb(p);
                (
                    Vector3::new(b.mins.x, b.mins.y, b.mins.z),
                    Vector3::new(b.maxs.x, b.maxs.y, b.maxs.z),
                )
            })
            .collect();
        let grid = Grid::new(&boxes);
        Ok(Self { shapes, grid })
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Calls `f` with every contact of the sphere of radius `radius` \[m\] centred at `p_w`
    /// \[m\] (world frame) with an obstacle: its outward normal and penetration. A centre found
    /// inside an obstacle is pushed out through the nearest face. Allocates nothing.
    #[inline(always)]
    pub fn for_each_touch(&self, p_w: &Vector3<f64>, radius: f64, mut f: impl FnMut(Touch)) {
        // the grid's scan inlines into the caller's loop; the narrow phase is called
        self.grid.for_each_near(p_w, radius, |i| {
            if let Some(t) = self.touch(i, p_w, radius) {
                f(t)
            }
        });
    }

    /// The contact of obstacle `i` with the sphere of radius `radius` at `p_w`, if any.
    #[inline(never)]
    fn touch(&self, i: usize, p_w: &Vector3<f64>, radius: f64) -> Option<Touch> {
        let (shape, pose) = &self.shapes[i];
        let proj = shape.project_point(pose, v(p_w), false);
        let d = Vector3::new(proj.point.x, proj.point.y, proj.point.z) - p_w;
        let dist = d.norm();
        if proj.is_inside {
            (dist > 0.0).then(|| Touch {
                normal: d / dist,
                depth: dist + radius,
            })
        } else {
            (dist < radius && dist > 0.0).then(|| Touch {
                normal: -d / dist,
                depth: radius - dist,
            })
        }
    }
}

fn positive(what: &'static str, x: f64) -> Result<f64, GeometryError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(GeometryError::NotPositive { what, value: x })
    }
}

fn build(o: &Obstacle) -> Result<(SharedShape, Pose), GeometryError> {
    let q = o.orientation.quaternion();
    if !o
        .position
        .iter()
        .chain(q.coords.iter())
        .all(|c| c.is_finite())
    {
        return Err(GeometryError::Pose {
            position: o.position.into(),
            orientation: q.coords.into(),
        });
    }
    let mut rot = Rotation::from_xyzw(q.i, q.j, q.k, q.w);
    // parry's cylinders and capsules run along their y axis; ours along x
    let y_to_x = Rotation::from_rotation_z(-std::f64::consts::FRAC_PI_2);
    let shape = match &o.shape {
        ObstacleShape::Box { half_extents: h } => SharedShape::cuboid(
            positive("half extent x", h.x)?,
            positive("half extent y", h.y)?,
            positive("half extent z", h.z)?,
        ),
        ObstacleShape::Sphere { radius } => SharedShape::ball(positive("radius", *radius)?),
        ObstacleShape::Cylinder { radius, length } => {
            rot *= y_to_x;
            SharedShape::cylinder(
                0.5 * positive("length", *length)?,
                positive("radius", *radius)?,
            )
        }
        ObstacleShape::Capsule { radius, length } => SharedShape::capsule_x(
            0.5 * positive("length", *length)?,
            positive("radius", *radius)?,
        ),
        ObstacleShape::Mesh {
            vertices,
            triangles,
        } => {
            if triangles.is_empty() {
                return Err(GeometryError::NoTriangles);
            }
            if let Some(k) = vertices
                .iter()
                .position(|p| !p.iter().all(|c| c.is_finite()))
            {
                return Err(GeometryError::Vertex { index: k });
            }
            if let Some(t) = triangles
                .iter()
                .position(|t| t.iter().any(|&i| i as usize >= vertices.len()))
            {
                return Err(GeometryError::Triangle {
                    index: t,
                    triangle: triangles[t],
                    vertices: vertices.len(),
                });
            }
            SharedShape::trimesh_with_flags(
                vertices.iter().map(v).collect(),
                triangles.clone(),
                TriMeshFlags::ORIENTED,
            )
            .map_err(GeometryError::Mesh)?
        }
    };
    Ok((shape, Pose::from_parts(v(&o.position), rot)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ob(shape: ObstacleShape, position: Vector3<f64>) -> Obstacle {
        Obstacle {
            name: "o".into(),
            shape,
            position,
            orientation: UnitQuaternion::identity(),
        }
    }

    fn touches(o: &Obstacles, p: Vector3<f64>, r: f64) -> Vec<Touch> {
        let mut out = Vec::new();
        o.for_each_touch(&p, r, |t| out.push(t));
        out
    }

    #[test]
    fn a_pipeline_along_x_pushes_a_touching_sphere_radially_out() {
        let pipe = ob(
            ObstacleShape::Cylinder {
                radius: 0.5,
                length: 100.0,
            },
            Vector3::new(0.0, 0.0, -99.5),
        );
        let o = Obstacles::new(&[pipe]).unwrap();
        // 0.55 m above the axis at x = 30 (well inside the length, which runs along x)
        let t = touches(&o, Vector3::new(30.0, 0.0, -98.95), 0.1);
        assert_eq!(t.len(), 1);
        assert!((t[0].normal - Vector3::z()).norm() < 1e-9);
        assert!((t[0].depth - 0.05).abs() < 1e-9);
        // inside: pushed out through the nearest face
        let t = touches(&o, Vector3::new(30.0, 0.3, -99.5), 0.1);
        assert!((t[0].normal - Vector3::y()).norm() < 1e-9);
        assert!((t[0].depth - 0.3).abs() < 1e-9);
        assert!(touches(&o, Vector3::new(30.0, 0.0, -98.0), 0.1).is_empty());
    }

    #[test]
    fn a_closed_mesh_knows_its_inside() {
        // a tetrahedron, faces counter-clockwise from outside
        let vertices = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        let triangles = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let o = Obstacles::new(&[ob(
            ObstacleShape::Mesh {
                vertices,
                triangles,
            },
            Vector3::zeros(),
        )])
        .unwrap();
        let t = touches(&o, Vector3::new(0.2, 0.2, 0.05), 0.01);
        assert_eq!(t.len(), 1);
        assert!((t[0].normal + Vector3::z()).norm() < 1e-9);
        assert!((t[0].depth - 0.06).abs() < 1e-9);
    }

    #[test]
    fn bad_geometry_is_refused_with_the_obstacle_named() {
        let e = Obstacles::new(&[ob(ObstacleShape::Sphere { radius: -1.0 }, Vector3::zeros())])
            .unwrap_err();
        assert_eq!(
            e,
            ObstacleError::Invalid {
                obstacle: "o".into(),
                problem: GeometryError::NotPositive {
                    what: "radius",
                    value: -1.0
                }
            }
        );
        assert_eq!(
            e.to_string(),
            "obstacle `o`: radius -1: expected a finite number > 0"
        );
        let e = Obstacles::new(&[ob(
            ObstacleShape::Mesh {
                vertices: vec![],
                triangles: vec![],
            },
            Vector3::zeros(),
        )])
        .unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");
        let e = Obstacles::new(&[ob(
            ObstacleShape::Sphere { radius: 1.0 },
            Vector3::new(f64::NAN, 0.0, 0.0),
        )])
        .unwrap_err();
        assert!(
            matches!(&e, ObstacleError::Invalid { problem: GeometryError::Pose { position, .. }, .. } if position[0].is_nan()),
            "{e:?}"
        );
        assert!(
            e.to_string().starts_with(
                "obstacle `o`: pose (position [NaN, 0.0, 0.0], orientation [0.0, 0.0, 0.0, 1.0])"
            ),
            "{e}"
        );
    }
}
