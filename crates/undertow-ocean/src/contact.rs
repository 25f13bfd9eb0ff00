//! The contact law (a plain function of one contact point's state) and the scene's contact
//! geometry (a seabed and obstacles) that tethers and bodies query.
//!
//! Normal: a penalty on the contact area A (diameter x contact length for a tether element),
//! F_n = A max(0, k_b delta - c_b v_n), so the contact never pulls a point down as it leaves.
//! Friction: Coulomb in the point's natural frame (axial along the element's axis projected on
//! the surface, lateral across it), with static and kinetic levels, regularised below a slip
//! speed (docs/model.md, "Seabed and obstacle contact").

use std::sync::Arc;

use nalgebra::Vector3;

use crate::obstacles::Obstacles;
use crate::seabed::Seabed;

/// One contact: the surface's outward unit normal (world frame) and how deep the point's
/// sphere is in it \[m\], > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// Outward unit normal of the surface at the contact, world frame.
    pub normal: Vector3<f64>,
    /// Penetration \[m\], > 0.
    pub depth: f64,
}

/// Coulomb friction levels in one direction (dimensionless coefficients, >= 0, static >=
/// kinetic); the scene file writes `Coulomb(mu_static: .., mu_kinetic: ..)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename = "Coulomb", deny_unknown_fields)
)]
pub struct Coulomb {
    /// Static coefficient mu_s: the largest friction / normal force before sliding.
    #[cfg_attr(feature = "serde", serde(rename = "mu_static"))]
    pub static_: f64,
    /// Kinetic coefficient mu_k, once sliding (slip beyond twice the slip speed).
    #[cfg_attr(feature = "serde", serde(rename = "mu_kinetic"))]
    pub kinetic: f64,
}

/// Friction of a contact, in a tether element's natural frame (a body's contact points use
/// `axial` in every direction). In a scene file every field may be left out: no friction,
/// slip speed [`SCENE_SLIP_SPEED`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename = "Friction", deny_unknown_fields)
)]
pub struct Friction {
    /// Along the element's axis (for a body's contact point: every direction).
    #[cfg_attr(feature = "serde", serde(default))]
    pub axial: Coulomb,
    /// Across the element's axis.
    #[cfg_attr(feature = "serde", serde(default))]
    pub lateral: Coulomb,
    /// Regularisation slip speed v_s [m/s], > 0: below it friction grows linearly with the
    /// slip up to the static level; from v_s to 2 v_s it moves linearly to the kinetic level.
    #[cfg_attr(feature = "serde", serde(default = "scene_slip_speed"))]
    pub slip_speed: f64,
}

/// The slip speed a scene file's friction has when it does not give one \[m/s\].
pub const SCENE_SLIP_SPEED: f64 = 0.01;

#[cfg(feature = "serde")]
fn scene_slip_speed() -> f64 {
    SCENE_SLIP_SPEED
}

#[cfg(feature = "serde")]
fn moordyn_stiffness() -> f64 {
    MOORDYN_STIFFNESS
}

/// A scene's friction when it gives none: no friction, slip speed [`SCENE_SLIP_SPEED`].
impl Default for Friction {
    fn default() -> Self {
        Self {
            axial: Coulomb::default(),
            lateral: Coulomb::default(),
            slip_speed: SCENE_SLIP_SPEED,
        }
    }
}

impl Friction {
    /// No friction.
    pub const NONE: Friction = Friction {
        axial: Coulomb {
            static_: 0.0,
            kinetic: 0.0,
        },
        lateral: Coulomb {
            static_: 0.0,
            kinetic: 0.0,
        },
        slip_speed: 1e-3,
    };
}

/// The contact law's parameters for one contact point (set up once per tether or body).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Radius of the point's sphere \[m\] (half the diameter of a tether element): the point
    /// touches a surface when its centre is this close.
    pub radius: f64,
    /// Normal stiffness k_b A [N/m]: the stiffness per area \[Pa/m\] times the contact area.
    pub stiffness: f64,
    /// Normal damping c_b A [N s/m].
    pub damping: f64,
    /// Friction.
    pub friction: Friction,
}

/// The stiffness per area MoorDyn uses by default, k_b = 3e6 Pa/m.
pub const MOORDYN_STIFFNESS: f64 = 3.0e6;
/// The damping per area MoorDyn uses by default, c_b = 3e5 Pa s/m.
pub const MOORDYN_DAMPING: f64 = 3.0e5;

/// The contact law's parameters of a scene: per contact area, so that one law serves
/// elements and points of every size; the scene file's `contact: Contact(...)`, every field
/// optional (the default: MoorDyn's stiffness, critical damping, no friction).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename = "Contact", deny_unknown_fields)
)]
pub struct ContactLaw {
    /// Normal stiffness per contact area k_b \[Pa/m\] (N per m of penetration per m^2 of
    /// contact area, diameter x link length); default 3e6, MoorDyn's.
    #[cfg_attr(feature = "serde", serde(default = "moordyn_stiffness"))]
    pub stiffness: f64,
    /// Normal damping per contact area c_b \[Pa s/m\], or `None` (the default): critical
    /// damping for each point's mass (MoorDyn's default is `Some(3e5)`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub damping: Option<f64>,
    /// Friction; default none.
    #[cfg_attr(feature = "serde", serde(default))]
    pub friction: Friction,
}

impl Default for ContactLaw {
    fn default() -> Self {
        Self {
            stiffness: MOORDYN_STIFFNESS,
            damping: None,
            friction: Friction::default(),
        }
    }
}

impl ContactLaw {
    /// The contact of a point of radius `radius` \[m\], contact area `area` \[m^2\] (diameter x
    /// link length for a tether element) and mass `mass` \[kg\] (added mass included): k = k_b A
    /// and c = c_b A, or c = 2 sqrt(k m) (critical) without a damping per area.
    pub fn point(&self, radius: f64, area: f64, mass: f64) -> ContactPoint {
        let stiffness = self.stiffness * area;
        let damping = self
            .damping
            .map_or(2.0 * (stiffness * mass).sqrt(), |c| c * area);
        ContactPoint {
            radius,
            stiffness,
            damping,
            friction: self.friction,
        }
    }
}

/// The force of one contact on a point, split into its normal and friction parts \[N\], world
/// frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    /// The normal reaction \[N\] (along the surface normal, never pulling).
    pub normal: Vector3<f64>,
    /// The friction \[N\] (in the surface's tangent plane).
    pub friction: Vector3<f64>,
}

impl ContactForce {
    /// normal + friction \[N\].
    #[inline]
    pub fn total(&self) -> Vector3<f64> {
        self.normal + self.friction
    }
}

/// The regularised Coulomb level at slip speed `u` (>= 0) for levels `c`: mu_s u / v_s up to
/// v_s, then linearly to mu_k at 2 v_s, then mu_k.
#[inline]
fn level(c: &Coulomb, u: f64, vs: f64) -> f64 {
    if u <= vs {
        c.static_ * u / vs
    } else if u <= 2.0 * vs {
        c.static_ + (c.kinetic - c.static_) * (u - vs) / vs
    } else {
        c.kinetic
    }
}

/// The contact law: the force on a point at velocity `v` [m/s] (world frame; the surface is
/// fixed) in contact `t`, with axis `axis` (unit, world frame; a tether element's tangent, or
/// zero for a body's point, whose friction is then the axial one in every direction).
#[inline]
pub fn contact_force(
    t: &Touch,
    v: &Vector3<f64>,
    axis: &Vector3<f64>,
    c: &ContactPoint,
) -> ContactForce {
    let n = t.normal;
    let vn = v.dot(&n);
    let fn_ = (c.stiffness * t.depth - c.damping * vn).max(0.0);
    let vt = v - n * vn;
    let u = vt.norm();
    let fr = &c.friction;
    let friction = if u > 0.0 && fn_ > 0.0 {
        // the axis in the tangent plane; slip along it is axial, the rest lateral
        let a = axis - n * axis.dot(&n);
        let an = a.norm();
        let (va, vl) = if an > 1e-9 {
            let a = a / an;
            let va = a * vt.dot(&a);
            (va, vt - va)
        } else {
            (vt, Vector3::zeros())
        };
        let (la, ll) = if an > 1e-9 {
            (
                level(&fr.axial, u, fr.slip_speed),
                level(&fr.lateral, u, fr.slip_speed),
            )
        } else if axis.norm_squared() > 0.0 {
            // an element standing on end: every slip is across its axis
            let l = level(&fr.lateral, u, fr.slip_speed);
            (l, l)
        } else {
            let l = level(&fr.axial, u, fr.slip_speed);
            (l, l)
        };
        -(va * la + vl * ll) * (fn_ / u)
    } else {
        Vector3::zeros()
    };
    ContactForce {
        normal: n * fn_,
        friction,
    }
}

/// What a scene's components collide with: a seabed, obstacles, or both. Shared (read only)
/// by every tether and body of the scene.
#[derive(Debug, Default)]
pub struct Terrain {
    /// The seabed, if any.
    pub seabed: Option<Seabed>,
    /// The obstacles, if any.
    pub obstacles: Option<Obstacles>,
}

impl Terrain {
    /// A terrain to share, or `None` when there is nothing to touch (the scene then pays
    /// nothing for contact).
    pub fn shared(seabed: Option<Seabed>, obstacles: Option<Obstacles>) -> Option<Arc<Terrain>> {
        let obstacles = obstacles.filter(|o| !o.is_empty());
        (seabed.is_some() || obstacles.is_some()).then(|| Arc::new(Terrain { seabed, obstacles }))
    }

    /// The contact forces on a point at `p_w` \[m\] with velocity `v_w` [m/s] and axis `axis`
    /// (world frame): the seabed's (`None` when clear of it) and the obstacles' (summed over
    /// every obstacle it touches). Allocates nothing.
    #[inline]
    pub fn force(
        &self,
        p_w: &Vector3<f64>,
        v_w: &Vector3<f64>,
        axis: &Vector3<f64>,
        c: &ContactPoint,
    ) -> (Option<ContactForce>, ContactForce) {
        let seabed = self
            .seabed
            .as_ref()
            .and_then(|s| s.touch(p_w, c.radius))
            .map(|t| contact_force(&t, v_w, axis, c));
        let mut f = ContactForce::default();
        if let Some(o) = &self.obstacles {
            o.for_each_touch(p_w, c.radius, |t| {
                let g = contact_force(&t, v_w, axis, c);
                f.normal += g.normal;
                f.friction += g.friction;
            });
        }
        (seabed, f)
    }

    /// The total contact force \[N\] on a point (seabed and obstacles), world frame: the sum
    /// of [`Terrain::force`]'s, in the order it adds them.
    #[inline(always)]
    pub fn total_force(
        &self,
        p_w: &Vector3<f64>,
        v_w: &Vector3<f64>,
        axis: &Vector3<f64>,
        c: &ContactPoint,
    ) -> Vector3<f64> {
        // the tests inline into the element loop; the law (rare: a point in contact) is called
        let mut f = Vector3::zeros();
        if let Some(s) = &self.seabed {
            if let Some(t) = s.touch(p_w, c.radius) {
                let g = law(&t, v_w, axis, c);
                f = g.normal + g.friction;
            }
        }
        if let Some(obstacles) = &self.obstacles {
            // summed as `force` sums them: normals and frictions apart
            let mut o = ContactForce::default();
            obstacles.for_each_touch(p_w, c.radius, |t| {
                let g = law(&t, v_w, axis, c);
                o.normal += g.normal;
                o.friction += g.friction;
            });
            f += o.normal + o.friction;
        }
        f
    }
}

/// [`contact_force`] out of line: the callers' loops stay small.
#[inline(never)]
fn law(t: &Touch, v: &Vector3<f64>, axis: &Vector3<f64>, c: &ContactPoint) -> ContactForce {
    contact_force(t, v, axis, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(friction: Friction) -> ContactPoint {
        let law = ContactLaw {
            stiffness: MOORDYN_STIFFNESS,
            damping: None,
            friction,
        };
        law.point(0.01, 0.02, 1.0)
    }

    const FLAT: Touch = Touch {
        normal: Vector3::new(0.0, 0.0, 1.0),
        depth: 1e-4,
    };

    #[test]
    fn the_default_damping_is_critical_for_the_points_mass() {
        let c = point(Friction::NONE);
        // zeta = c / (2 sqrt(k m)) with m = 1 kg
        assert!((c.damping / (2.0 * c.stiffness.sqrt()) - 1.0).abs() < 1e-12);
        assert_eq!(c.stiffness, 3e6 * 0.02);
    }

    #[test]
    fn the_normal_force_never_pulls_a_leaving_point_down() {
        let c = point(Friction::NONE);
        let f = contact_force(&FLAT, &Vector3::new(0.0, 0.0, 0.0), &Vector3::x(), &c);
        assert!((f.normal.z - c.stiffness * 1e-4).abs() < 1e-9);
        let f = contact_force(&FLAT, &Vector3::new(0.0, 0.0, 10.0), &Vector3::x(), &c);
        assert_eq!(f.normal.z, 0.0);
    }

    #[test]
    fn friction_is_axial_or_lateral_by_the_elements_axis_with_static_and_kinetic_levels() {
        let fr = Friction {
            axial: Coulomb {
                static_: 0.6,
                kinetic: 0.5,
            },
            lateral: Coulomb {
                static_: 1.2,
                kinetic: 1.0,
            },
            slip_speed: 1e-3,
        };
        let c = point(fr);
        let fz = c.stiffness * 1e-4;
        let axis = Vector3::x();
        let slide = |v: Vector3<f64>| contact_force(&FLAT, &v, &axis, &c).friction;
        // sliding fast along the axis: kinetic axial level, against the slip
        assert!((slide(Vector3::new(1.0, 0.0, 0.0)).x + 0.5 * fz).abs() < 1e-9);
        // across: kinetic lateral level
        assert!((slide(Vector3::new(0.0, -1.0, 0.0)).y - 1.0 * fz).abs() < 1e-9);
        // at the slip speed: the static level
        assert!((slide(Vector3::new(1e-3, 0.0, 0.0)).x + 0.6 * fz).abs() < 1e-9);
        // below it: linear in the slip (regularised)
        assert!((slide(Vector3::new(0.5e-3, 0.0, 0.0)).x + 0.3 * fz).abs() < 1e-9);
    }
}
