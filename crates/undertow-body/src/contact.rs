//! A body's contact points (an ROV's skids, a cage's base corners) against the scene's seabed
//! and obstacles, under the same contact law as tether elements (`undertow_ocean::contact`):
//! each point a sphere of its own radius and contact area, its friction the law's axial one in
//! every direction; the forces act at the points, giving a force and a moment on the body.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use undertow_ocean::{ContactLaw, ContactPoint, Terrain};

use crate::frames::Vector6;

/// One contact point of a body; the scene file's `ContactPoint(offset: (x, y, z), radius: r,
/// area: a)` in a body's `contact_points`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename = "ContactPoint", deny_unknown_fields)
)]
pub struct BodyContactPoint {
    /// Where the point is \[m\], body FLU axes, from the body origin.
    #[cfg_attr(feature = "serde", serde(rename = "offset"))]
    pub offset_b: Vector3<f64>,
    /// Radius of its sphere \[m\], > 0.
    pub radius: f64,
    /// Its contact area \[m^2\], > 0 (a skid: its width x its length).
    pub area: f64,
}

/// A body's contact: the scene's terrain and its points' contact constants.
#[derive(Debug, Clone)]
pub struct BodyContact {
    terrain: Arc<Terrain>,
    points: Vec<(Vector3<f64>, ContactPoint)>,
}

/// The output columns of a body in contact: points touching the seabed, the seabed's normal
/// reaction \[N\] (magnitude of the sum over the points), its friction \[N\] and the obstacles'
/// force \[N\] (magnitudes of the sums).
pub const COLUMNS: [&str; 4] = [
    "on_seabed",
    "seabed_reaction",
    "seabed_friction",
    "obstacle_force",
];

impl BodyContact {
    /// The contact of `points` under `law`; the default (critical) damping of each point is
    /// for an equal share of `mass` \[kg\] (the body's heave mass, added mass included).
    pub fn new(
        terrain: Arc<Terrain>,
        law: &ContactLaw,
        points: &[BodyContactPoint],
        mass: f64,
    ) -> Self {
        let share = mass / points.len().max(1) as f64;
        Self {
            terrain,
            points: points
                .iter()
                .map(|p| (p.offset_b, law.point(p.radius, p.area, share)))
                .collect(),
        }
    }

    /// The contact forces at the points, each with its offset: (offset_b, seabed force, obstacle
    /// force), world frame \[N\], for a body at `p_w` \[m\] with body-to-world rotation `r_wb`
    /// and velocity `v_b` [m/s], `w_b` [rad/s] (body FLU).
    fn each(
        &self,
        p_w: &Vector3<f64>,
        r_wb: &Matrix3<f64>,
        v_b: &Vector3<f64>,
        w_b: &Vector3<f64>,
        mut f: impl FnMut(&Vector3<f64>, Option<undertow_ocean::ContactForce>, Vector3<f64>),
    ) {
        for (r_b, c) in &self.points {
            let q_w = p_w + r_wb * r_b;
            let v_w = r_wb * (v_b + w_b.cross(r_b));
            let (seabed, obstacles) = self.terrain.force(&q_w, &v_w, &Vector3::zeros(), c);
            f(r_b, seabed, obstacles.total());
        }
    }

    /// The contact's generalized force on the body, body FLU: (force \[N\], moment about the
    /// origin \[N m\]). Allocates nothing.
    pub fn wrench_b(
        &self,
        p_w: &Vector3<f64>,
        r_wb: &Matrix3<f64>,
        v_b: &Vector3<f64>,
        w_b: &Vector3<f64>,
    ) -> Vector6 {
        let mut tau = Vector6::zeros();
        self.each(p_w, r_wb, v_b, w_b, |r_b, s, o| {
            let f_b = r_wb.transpose() * (s.map_or(Vector3::zeros(), |s| s.total()) + o);
            let m_b = r_b.cross(&f_b);
            tau += Vector6::new(f_b.x, f_b.y, f_b.z, m_b.x, m_b.y, m_b.z);
        });
        tau
    }

    /// The values of [`COLUMNS`].
    pub fn outputs(
        &self,
        p_w: &Vector3<f64>,
        r_wb: &Matrix3<f64>,
        v_b: &Vector3<f64>,
        w_b: &Vector3<f64>,
    ) -> [f64; 4] {
        let (mut on, mut reaction, mut friction, mut obstacle) =
            (0, Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        self.each(p_w, r_wb, v_b, w_b, |_, s, o| {
            if let Some(s) = s {
                on += 1;
                reaction += s.normal;
                friction += s.friction;
            }
            obstacle += o;
        });
        [on as f64, reaction.norm(), friction.norm(), obstacle.norm()]
    }
}
