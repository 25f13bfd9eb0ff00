//! The free surface and the waves on a tether's elements (docs/model.md, "The free surface"
//! and "Waves on the tether"): each element's submerged part against the instantaneous surface
//! (z = 0, or the wave elevation), and its load in the water particles' motion, Morison's drag
//! on the relative velocity and the Froude-Krylov plus added-mass inertia
//! (1 + C_a) rho V a_water across and along the element. A tether wholly below the lowest the
//! surface reaches, in a scene without waves, never comes here.

use std::sync::Arc;

use undertow_ocean::{Kinematics, Sea};

use super::{Tether, STRIDE, V3};

/// The constants of an element's hydrostatic and hydrodynamic load by its submerged part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Hydro {
    /// weight in air m g \[N\] and full buoyancy rho V g \[N\]
    pub weight: f64,
    pub buoyancy: f64,
    /// mass m \[kg\] and full added mass C_a rho V across and along \[kg\]
    pub mass: f64,
    pub added: (f64, f64),
    /// (1 + C_a) rho V across and along \[kg\]: the inertia of the water's acceleration
    pub inertia: (f64, f64),
    /// half the link length and half the diameter \[m\]: an element spans its link's vertical
    /// projection about its node, at least one diameter
    pub half_link: f64,
    pub half_diameter: f64,
    /// the highest any element can reach above its node, half a link or half a diameter \[m\]
    pub reach: f64,
    /// the highest the surface reaches, the sum of the wave amplitudes \[m\] (0: no waves)
    pub crest: f64,
}

impl Hydro {
    /// The submerged fraction [-] of an element with its node at height `z` \[m\] and the
    /// vertical component `tz` of its unit tangent, under a surface at height `eta` \[m\]:
    /// linear in the element's vertical extent.
    #[inline(always)]
    pub fn wet_fraction(&self, z: f64, eta: f64, tz: f64) -> f64 {
        let h = (self.half_link * tz.abs()).max(self.half_diameter);
        ((eta - z + h) / (2.0 * h)).clamp(0.0, 1.0)
    }

    /// Whether some element of the state `y` (the ports at `from` and `to`, a free end
    /// without) may reach the surface: its span above its node, with its own link's tangent,
    /// above the lowest the surface reaches. One comparison per element; the tangent (a square
    /// root) only for the few elements within a link of that level.
    #[inline(always)]
    pub fn reaches_surface(&self, y: &[f64], from: &V3, to: Option<&V3>) -> bool {
        let (el, _) = y.as_chunks::<STRIDE>();
        let level = -self.crest;
        let near = level - self.reach;
        let n = el.len();
        let at = |i: usize| V3::new(el[i][0], el[i][1], el[i][2]);
        for (k, s) in el.iter().enumerate() {
            let z = s[2];
            if z < near {
                continue;
            }
            // element k's own link: to the next node (for a free end, from the node before)
            let (a, b) = match (k + 1 < n, to) {
                (true, _) => (at(k), at(k + 1)),
                (false, Some(t)) => (at(k), *t),
                (false, None) if k > 0 => (at(k - 1), at(k)),
                (false, None) => (*from, at(k)),
            };
            let d = b - a;
            let tz = d.z / d.norm();
            let h = (self.half_link * tz.abs()).max(self.half_diameter);
            // a NaN here (coincident nodes) counts as reaching: the careful path
            let top = z + h;
            if top >= level || top.is_nan() {
                return true;
            }
        }
        false
    }
}

/// The surface and water particles at one point: the elevation \[m\] and the kinematics (none
/// without waves).
#[inline(always)]
pub(super) fn water_at(sea: Option<&Sea>, t: f64, p: &V3) -> (f64, Kinematics) {
    match sea {
        Some(s) => s.kinematics(t, p),
        None => (0.0, Kinematics::default()),
    }
}

impl Tether {
    /// Gives the tether's elements the scene's sea: their loads then follow the water
    /// particles and the wave elevation.
    pub fn set_waves(&mut self, sea: Arc<Sea>) {
        self.hydro.crest = sea.components.iter().map(|c| c.amplitude.abs()).sum();
        self.sea = Some(sea);
    }

    /// Each released element's inverse masses across and along it, with the added mass of its
    /// submerged part, into the data (for an evaluation where some element reaches the
    /// surface).
    pub(super) fn wet_masses(&mut self, t: f64, y: &[f64], first: usize) {
        let h = self.hydro;
        let sea = self.sea.as_deref();
        for i in first + 1..=self.n {
            let s = &y[STRIDE * (i - 1)..STRIDE * i];
            let p = V3::new(s[0], s[1], s[2]);
            let eta = match sea {
                Some(sea) => sea.elevation(t, &p),
                None => 0.0,
            };
            let f = h.wet_fraction(p.z, eta, self.tangent(i).z);
            self.data.wn[i] = 1.0 / (h.mass + f * h.added.0);
            self.data.wa[i] = 1.0 / (h.mass + f * h.added.1);
        }
    }
}
