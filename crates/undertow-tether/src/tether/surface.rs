//! The free surface and the waves on a tether's elements (docs/model.md, "The free surface"
//! and "Waves on the tether"): each element's submerged part against the instantaneous surface
//! (z = 0, or the wave elevation), and its load in the water particles' motion, Morison's drag
//! on the relative velocity and the Froude-Krylov plus added-mass inertia
//! (1 + C_a) rho V a_water across and along the element. A tether wholly below the lowest the
//! surface reaches, in a scene without waves, pays a few instructions per element for knowing it.

use std::sync::Arc;

use undertow_core::Env;
use undertow_ocean::{Kinematics, Sea};

use super::{Tether, STRIDE, V3};
use crate::contact::ElementContact;
use crate::drag::{self, DragConstants};
use crate::params::TetherParams;

/// The constants of an element's hydrostatic and hydrodynamic load by its submerged part (the
/// run's and the static solve's, `crate::equilibrium`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hydro {
    /// weight in air m g \[N\] and full buoyancy rho V g \[N\]
    pub weight: f64,
    pub buoyancy: f64,
    /// the mass of the water the element displaces, rho V \[kg\]
    pub displaced: f64,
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
    /// The constants of one element of the tether `params` in `env`, under a flat surface at
    /// z = 0 (no waves yet: `Tether::set_waves` raises `crest`).
    pub fn new(params: &TetherParams, env: &Env) -> Self {
        let l_link = params.link_length();
        let rho = env.density();
        let area = std::f64::consts::PI * params.diameter * params.diameter / 4.0;
        let volume = area * l_link;
        let mass = params.linear_density * l_link;
        let (ca_n, ca_a) = (params.added_mass.normal(), params.added_mass.axial());
        Self {
            weight: mass * env.gravity,
            buoyancy: rho * volume * env.gravity,
            displaced: rho * volume,
            mass,
            added: (ca_n * rho * volume, ca_a * rho * volume),
            inertia: ((1.0 + ca_n) * rho * volume, (1.0 + ca_a) * rho * volume),
            half_link: 0.5 * l_link,
            half_diameter: 0.5 * params.diameter,
            reach: 0.5 * l_link.max(params.diameter),
            crest: 0.0,
        }
    }

    /// Whether the span of an element with its node at height `z` \[m\] and the vertical
    /// component `tz` of its unit tangent reaches the lowest level of the surface. (A NaN
    /// height or tangent, from a non-finite state or coincident nodes, does not count: such a
    /// state is refused by the links' check in the same evaluation.)
    #[inline(always)]
    pub fn reaches(&self, z: f64, tz: f64) -> bool {
        // a select, not f64::max: one max instruction in the vectorised links kernel
        let up = self.half_link * tz.abs();
        let h = if up > self.half_diameter {
            up
        } else {
            self.half_diameter
        };
        z + h >= -self.crest
    }

    /// The submerged fraction [-] of an element with its node at height `z` \[m\] and the
    /// vertical component `tz` of its unit tangent, under a surface at height `eta` \[m\]:
    /// linear in the element's vertical extent.
    #[inline(always)]
    pub fn wet_fraction(&self, z: f64, eta: f64, tz: f64) -> f64 {
        let h = (self.half_link * tz.abs()).max(self.half_diameter);
        ((eta - z + h) / (2.0 * h)).clamp(0.0, 1.0)
    }
}

/// The force on an element by its submerged part (docs/model.md, "The free surface", "Waves
/// on the tether"): weight in air, and by the submerged fraction f of the element the
/// buoyancy, the drag on its velocity relative to the current and the wave particles, and the
/// inertia of the water's acceleration (1 + C_a) rho V a_w across and along it; the contact
/// force as everywhere. `SURFACE`: whether some element reaches the surface in this evaluation
/// (without, every f is 1 and is not computed).
#[inline(always)]
pub(super) fn sea_force<'a, const SURFACE: bool>(
    h: Hydro,
    dc: DragConstants,
    env: &'a Env,
    sea: Option<&'a Sea>,
    contact: Option<&'a ElementContact>,
    t: f64,
) -> impl Fn(&V3, &V3, &V3) -> V3 + 'a {
    move |p: &V3, v: &V3, i: &V3| {
        let (eta, w) = water_at(sea, t, p);
        let f = if SURFACE {
            h.wet_fraction(p.z, eta, i.z)
        } else {
            1.0
        };
        let mut force = V3::new(0.0, 0.0, f * h.buoyancy - h.weight);
        if f > 0.0 {
            let along = i * i.dot(&w.acceleration);
            let inertia = (w.acceleration - along) * h.inertia.0 + along * h.inertia.1;
            let drag = drag::force(&dc, i, &(v - env.current_at(p) - w.velocity));
            force += (drag + inertia) * f;
        }
        match contact {
            Some(c) => force + c.force(p, v, i),
            None => force,
        }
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
        // waves are not among the closed-form Jacobian's terms
        self.analytic = false;
    }

    /// Takes the free surface away: the water fills all space and every element is wholly
    /// submerged whatever its height (the paper's model; a scene's `water.free_surface:
    /// false`). The lowest level of the surface is then +infinity, which no element reaches.
    pub fn without_free_surface(&mut self) {
        self.hydro.crest = f64::NEG_INFINITY;
    }

    /// Whether some released element reaches the lowest level of the surface (z = 0, or minus
    /// the sum of the wave amplitudes) in this evaluation, its span about its node taken with
    /// its own link's tangent: `reaches`, the links kernel's answer for every element but the
    /// last (it has each element's height and new tangent at hand, so the check costs a few
    /// vectorised instructions per element there), and the last element here.
    #[inline(always)]
    pub(super) fn at_surface(&self, y: &[f64], reaches: bool) -> bool {
        let n = self.n;
        self.wet
            && (reaches
                || self
                    .hydro
                    .reaches(y[STRIDE * (n - 1) + 2], self.tangent(n).z))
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
