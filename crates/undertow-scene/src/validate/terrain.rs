//! Checks of the seabed, the obstacles and the contact parameters, by field path.

use std::collections::HashSet;
use std::path::Path;

use undertow_ocean::seabed::MAX_GRID_NODES;
use undertow_ocean::Bathymetry;

use super::{num, Checker};
use crate::schema::*;

/// The most obstacles a scene may have.
pub const MAX_OBSTACLES: usize = 100_000;
/// The most triangles (summed over meshes) a scene may have.
pub const MAX_TRIANGLES: usize = 10_000_000;

impl Checker {
    pub(super) fn terrain(&mut self, s: &SceneFile) {
        if let Some(b) = &s.seabed {
            self.seabed(b);
        }
        if s.obstacles.len() > MAX_OBSTACLES {
            self.bad(
                "obstacles",
                format!("{} obstacles", s.obstacles.len()),
                format!("at most {MAX_OBSTACLES} obstacles"),
            );
            return;
        }
        let mut names = HashSet::new();
        let mut triangles = 0usize;
        for (i, o) in s.obstacles.iter().enumerate() {
            let f = format!("obstacles[{i}]");
            self.name(&format!("{f}.name"), &o.name, &mut names, "obstacle");
            self.finite_vec(&format!("{f}.position"), o.position, "position, m");
            self.finite_vec(
                &format!("{f}.orientation"),
                o.orientation,
                "roll, pitch, yaw, rad",
            );
            if let ObstacleShape::Mesh { triangles: t, .. } = &o.shape {
                triangles = triangles.saturating_add(t.len());
                if triangles > MAX_TRIANGLES {
                    self.bad(
                        &format!("{f}.shape.triangles"),
                        format!("{} triangles", t.len()),
                        format!("at most {MAX_TRIANGLES} triangles over all meshes"),
                    );
                    return;
                }
            }
            self.obstacle_shape(&format!("{f}.shape"), &o.shape);
        }
        for (i, b) in s.bodies.iter().enumerate() {
            for (k, p) in b.contact_points.iter().enumerate() {
                let f = format!("bodies[{i}].contact_points[{k}]");
                self.finite_vec(&format!("{f}.offset"), p.offset_b, "offset, m, body FLU");
                self.positive(&format!("{f}.radius"), p.radius, "radius, m");
                self.positive(&format!("{f}.area"), p.area, "contact area, m^2");
            }
        }
        self.contact(&s.contact);
    }

    fn seabed(&mut self, b: &SeabedSpec) {
        match b {
            SeabedSpec::Surface(Seabed::Flat { depth }) => {
                self.positive("seabed.depth", *depth, "water depth, m");
            }
            SeabedSpec::Surface(Seabed::Plane {
                depth,
                slope_x,
                slope_y,
            }) => {
                self.finite("seabed.depth", *depth, "water depth at x = y = 0, m");
                self.finite("seabed.slope_x", *slope_x, "dz/dx");
                self.finite("seabed.slope_y", *slope_y, "dz/dy");
            }
            // built in code, checked when it was built (`Bathymetry::new`)
            SeabedSpec::Surface(Seabed::Grid(_)) => {}
            SeabedSpec::Bathymetry(BathymetrySpec::Grid { x, y, depth }) => {
                let ok = self.ticks("seabed.x", x) & self.ticks("seabed.y", y);
                if !ok {
                    return;
                }
                if x.len().saturating_mul(y.len()) > MAX_GRID_NODES {
                    self.bad(
                        "seabed.x",
                        format!("{} x {} nodes", x.len(), y.len()),
                        format!("at most {MAX_GRID_NODES} grid nodes"),
                    );
                    return;
                }
                if depth.len() != y.len() {
                    self.bad_derived(
                        "seabed.depth",
                        format!("{} rows", depth.len()),
                        format!("one row per y tick ({})", y.len()),
                    );
                    return;
                }
                for (j, row) in depth.iter().enumerate() {
                    let f = format!("seabed.depth[{j}]");
                    if row.len() != x.len() {
                        self.bad_derived(
                            &f,
                            format!("{} values", row.len()),
                            format!("one depth per x tick ({})", x.len()),
                        );
                        continue;
                    }
                    for (i, d) in row.iter().enumerate() {
                        self.finite(&format!("{f}[{i}]"), *d, "water depth, m");
                    }
                }
            }
            SeabedSpec::Bathymetry(BathymetrySpec::MoorDyn { file }) => {
                if let Err(m) = Bathymetry::read_moordyn(Path::new(file)) {
                    self.bad(
                        "seabed.file",
                        format!("{file:?}"),
                        format!("a readable MoorDyn bathymetry file ({m})"),
                    );
                }
            }
        }
    }

    /// At least 2 finite, strictly increasing ticks.
    fn ticks(&mut self, f: &str, t: &[f64]) -> bool {
        if t.len() < 2 {
            self.bad_derived(f, format!("{} ticks", t.len()), "at least 2 ticks");
            return false;
        }
        let mut ok = true;
        for (i, v) in t.iter().enumerate() {
            ok &= self.finite(&format!("{f}[{i}]"), *v, "grid tick, m");
        }
        if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
            self.bad(
                &format!("{f}[{}]", k + 1),
                num(t[k + 1]),
                format!(
                    "strictly increasing ticks (the one before is {})",
                    num(t[k])
                ),
            );
            ok = false;
        }
        ok
    }

    fn obstacle_shape(&mut self, f: &str, s: &ObstacleShape) {
        match s {
            ObstacleShape::Box { half_extents } => {
                for (i, h) in half_extents.iter().enumerate() {
                    self.positive(&format!("{f}.half_extents[{i}]"), *h, "half extent, m");
                }
            }
            ObstacleShape::Cylinder { radius, length }
            | ObstacleShape::Capsule { radius, length } => {
                self.positive(&format!("{f}.radius"), *radius, "radius, m");
                self.positive(&format!("{f}.length"), *length, "length, m");
            }
            ObstacleShape::Sphere { radius } => {
                self.positive(&format!("{f}.radius"), *radius, "radius, m");
            }
            ObstacleShape::Mesh {
                vertices,
                triangles,
            } => {
                if triangles.is_empty() {
                    self.bad(
                        &format!("{f}.triangles"),
                        "[]".into(),
                        "at least one triangle",
                    );
                }
                for (k, p) in vertices.iter().enumerate() {
                    self.finite_vec(&format!("{f}.vertices[{k}]"), *p, "vertex, m");
                }
                if let Some(k) = triangles
                    .iter()
                    .position(|t| t.iter().any(|&i| i as usize >= vertices.len()))
                {
                    self.bad(
                        &format!("{f}.triangles[{k}]"),
                        format!("{:?}", triangles[k]),
                        format!("vertex indices below {}", vertices.len()),
                    );
                }
            }
        }
    }

    fn contact(&mut self, c: &ContactLaw) {
        self.positive(
            "contact.stiffness",
            c.stiffness,
            "stiffness per contact area, Pa/m",
        );
        if let Some(d) = c.damping {
            self.non_negative("contact.damping", d, "damping per contact area, Pa s/m");
        }
        let fr = &c.friction;
        for (name, k) in [("axial", &fr.axial), ("lateral", &fr.lateral)] {
            let f = format!("contact.friction.{name}");
            let ok = self.non_negative(&format!("{f}.mu_static"), k.static_, "coefficient")
                & self.non_negative(&format!("{f}.mu_kinetic"), k.kinetic, "coefficient");
            if ok && k.kinetic > k.static_ {
                self.bad(
                    &format!("{f}.mu_kinetic"),
                    num(k.kinetic),
                    format!("at most mu_static ({})", num(k.static_)),
                );
            }
        }
        self.positive(
            "contact.friction.slip_speed",
            fr.slip_speed,
            "regularisation slip speed, m/s",
        );
    }
}
