//! The tether's elements against the seabed and obstacles: each element is a sphere of the
//! tether's radius with contact area diameter x link length, under the scene's contact law
//! (`undertow_ocean::contact`), its friction in the element's natural frame (its tangent i_n,
//! the same one drag uses). The contact force is one more external force of the element, so the
//! regulators hold the link lengths with it present.

use std::sync::Arc;

use nalgebra::Vector3;
use undertow_ocean::{ContactLaw, ContactPoint, Terrain};

type V3 = Vector3<f64>;

/// The output columns of a tether in contact (after its own): elements on the seabed, the
/// seabed's normal reaction and friction \[N\] (magnitudes of their sums over the elements),
/// the obstacles' force \[N\] (magnitude of the sum), and the touchdown point's arc length from
/// the `from` end \[m\] (NaN when none is on the seabed).
pub const COLUMNS: [&str; 5] = [
    "on_seabed",
    "seabed_reaction",
    "seabed_friction",
    "obstacle_force",
    "touchdown",
];

/// A tether's contact: the scene's terrain and its elements' contact constants.
#[derive(Debug, Clone)]
pub struct ElementContact {
    terrain: Arc<Terrain>,
    point: ContactPoint,
}

/// What the elements' contacts add up to at one instant (outputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactTally {
    /// Elements touching the seabed.
    pub on_seabed: usize,
    /// The seabed's normal reaction summed over the elements \[N\], world frame.
    pub reaction: V3,
    /// The seabed's friction summed over the elements \[N\], world frame.
    pub friction: V3,
    /// The obstacles' force (normal and friction) summed over the elements \[N\], world frame.
    pub obstacles: V3,
    /// Arc length \[m\] from the `from` end of the touchdown point: the first element on the
    /// seabed met coming from the tether's higher end; when none touches the seabed (no laid
    /// length), the element at the lower end.
    pub touchdown: f64,
}

impl ElementContact {
    /// The contact of elements of diameter `diameter` \[m\] on links of `l_link` \[m\] with mass
    /// `mu` \[kg\] (added mass included, for the default critical damping).
    pub fn new(
        terrain: Arc<Terrain>,
        law: &ContactLaw,
        diameter: f64,
        l_link: f64,
        mu: f64,
    ) -> Self {
        Self {
            terrain,
            point: law.point(0.5 * diameter, diameter * l_link, mu),
        }
    }

    /// The element's contact constants.
    pub fn point(&self) -> &ContactPoint {
        &self.point
    }

    /// The contact force \[N\] on an element at `p` \[m\] with velocity `v` [m/s] and tangent
    /// `axis`, world frame.
    #[inline(always)]
    pub fn force(&self, p: &V3, v: &V3, axis: &V3) -> V3 {
        self.terrain.total_force(p, v, axis, &self.point)
    }

    /// The values of [`COLUMNS`] for `elements` (as [`ElementContact::tally`]).
    pub fn outputs(
        &self,
        elements: impl Iterator<Item = (V3, V3, V3, f64)>,
        from_is_higher: bool,
    ) -> [f64; 5] {
        let t = self.tally(elements, from_is_higher);
        [
            t.on_seabed as f64,
            t.reaction.norm(),
            t.friction.norm(),
            t.obstacles.norm(),
            t.touchdown,
        ]
    }

    /// Adds up the contacts of `elements`: (position, velocity, tangent, arc length from the
    /// `from` end), in any order; `from_is_higher` tells which end the touchdown is looked for
    /// from (the grounded element nearest that end).
    pub fn tally(
        &self,
        elements: impl Iterator<Item = (V3, V3, V3, f64)>,
        from_is_higher: bool,
    ) -> ContactTally {
        let mut t = ContactTally {
            on_seabed: 0,
            reaction: V3::zeros(),
            friction: V3::zeros(),
            obstacles: V3::zeros(),
            touchdown: 0.0,
        };
        let (mut first, mut last) = (f64::INFINITY, f64::NEG_INFINITY);
        // the arc lengths of the two ends: the lower one is the touchdown when nothing is
        // grounded
        let (mut s_min, mut s_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for (p, v, axis, s) in elements {
            s_min = s_min.min(s);
            s_max = s_max.max(s);
            let (seabed, obstacles) = self.terrain.force(&p, &v, &axis, &self.point);
            t.obstacles += obstacles.total();
            if let Some(f) = seabed {
                t.on_seabed += 1;
                t.reaction += f.normal;
                t.friction += f.friction;
                first = first.min(s);
                last = last.max(s);
            }
        }
        t.touchdown = match (t.on_seabed > 0, from_is_higher) {
            (true, true) => first,
            (true, false) => last,
            // no grounded length: the touchdown point is the lower end itself
            (false, true) => s_max,
            (false, false) => s_min,
        };
        if !t.touchdown.is_finite() {
            t.touchdown = 0.0;
        }
        t
    }
}
