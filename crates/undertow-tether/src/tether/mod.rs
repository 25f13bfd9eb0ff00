//! The tether component (Blintsov 2017): its model (the parameters and the constants derived
//! from them, immutable during a run) and the order of the passes of one right-hand-side
//! evaluation. The passes live one idea per file: the links ([`links`]), the external force
//! ([`external`]), ACEAM's end links ([`ends`]), the exact regulator ([`exact`]), the paper's
//! axial regulator ([`axial`]), the lumped-mass springs ([`lumped`]), the accelerations
//! ([`accel`]) and the winch ([`coiling`]); the buffers they work in are in [`data`], and the
//! tether as a scene component in [`component`].

mod accel;
mod analytic;
mod augmented;
mod axial;
mod coiling;
mod component;
pub use component::OUTPUT_COLUMNS;
mod data;
mod ends;
mod exact;
mod external;
mod links;
mod lumped;
mod mass;
mod sources;
pub use sources::{FORCE_AXES, FORCE_SOURCES};
pub(crate) mod surface;

use std::sync::Arc;

use nalgebra::Vector3;
use undertow_core::{Env, PortId, PortKinematics, RhsError};

use crate::contact::ElementContact;
use crate::drag::DragConstants;
use crate::layout::Layout;
use crate::params::{Ends, FarEnd, InternalModel, Regulator, Slack, TetherParams};
use crate::winch::{Coiling, Winch};
use accel::Computed;
use data::{Data, Nodes};
use exact::exact_q;
use mass::{Aniso, Iso, PerElement};
use surface::Hydro;

/// A tether that cannot be built from its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct TetherError {
    /// The tether's name.
    pub tether: String,
    /// What is wrong, with the value and what was expected.
    pub message: String,
}

impl std::fmt::Display for TetherError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "tether `{}`: {}", self.tether, self.message)
    }
}

impl std::error::Error for TetherError {}

/// Entries per element in the state block: position (3) then velocity (3), world frame.
const STRIDE: usize = 6;

type V3 = Vector3<f64>;

/// One tether: its parameters, the constants derived from them and the environment (the model),
/// and the buffers one right-hand-side evaluation works in (the data), allocated once.
#[derive(Clone)]
pub struct Tether {
    /// What the tether was built from, shared by every run of a scene (a run's copy of the
    /// tether copies the pointer, not the initial positions and the winch's segments).
    params: Arc<TetherParams>,
    /// The run's drum: the winch as built, then as commanded (`winch_rate`), or none.
    winch: Option<Winch>,
    n: usize,
    links: usize,
    l_link: f64,
    /// element mass with added mass [kg]: across the element (every direction when isotropic)
    /// and along it
    mu: f64,
    mu_axial: f64,
    inv_mu: f64,
    /// the inverse mass tensor's two values, when normal and axial added mass differ
    aniso: Option<Aniso>,
    net_weight: Vector3<f64>,
    drag: DragConstants,
    wet: bool,
    /// the ports the tether runs from and to (for a winch at the scene's `to` end, swapped:
    /// see [`Layout`])
    from: PortId,
    to: Option<PortId>,
    layout: Layout,
    /// contact with the scene's seabed and obstacles (none: the tether pays nothing for it)
    contact: Option<ElementContact>,
    /// the free surface and the waves (none: the tether pays for a check of its highest
    /// element only)
    hydro: Hydro,
    sea: Option<std::sync::Arc<undertow_ocean::Sea>>,
    /// work space of the augmented Jacobian
    work: augmented::AugmentedWork,
    /// whether the augmented Jacobian's A and C are written in closed form (`analytic.rs`:
    /// the tether has only the terms written there), chosen at set-up; else forward
    /// differences
    analytic: bool,
    /// closed-form A and C allowed (`Component::set_analytic_jacobian`; default true)
    analytic_allowed: bool,
    data: Data,
}

impl Tether {
    /// Builds a tether in the environment `env` (its density sets buoyancy, drag and added
    /// mass). Errors name the tether, the value and what was expected.
    pub fn new(params: TetherParams, env: &Env) -> Result<Self, TetherError> {
        let err = |message: String| TetherError {
            tether: params.name.clone(),
            message,
        };
        let n = params.elements;
        if n == 0 {
            return Err(err("elements = 0: expected at least 1".into()));
        }
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(format!(
                    "{what} = {v}: expected a positive finite number"
                )))
            }
        };
        positive("length", params.length)?;
        positive("diameter", params.diameter)?;
        positive("linear_density", params.linear_density)?;
        if params.initial_positions.len() != n {
            return Err(err(format!(
                "{} initial positions for {n} elements",
                params.initial_positions.len()
            )));
        }
        if !params.initial_velocities.is_empty() && params.initial_velocities.len() != n {
            return Err(err(format!(
                "{} initial velocities for {n} elements",
                params.initial_velocities.len()
            )));
        }
        match params.model {
            InternalModel::Aceam {
                regulator,
                t0,
                t1,
                ends,
                ..
            } => {
                positive("t0", t0)?;
                positive("t1", t1)?;
                if let Ends::Spring { k } = ends {
                    positive("ends.k", k)?;
                }
                if regulator == Regulator::Axial && ends == Ends::Constraint {
                    return Err(err(
                        "ends: Constraint needs regulator: Exact (the paper's axial regulator \
                         holds its end links by the proportional law: use ends: Spring(k: ...))"
                            .into(),
                    ));
                }
            }
            InternalModel::LumpedMass { stiffness, damping } => {
                positive("stiffness", stiffness)?;
                if !(damping.is_finite() && damping >= 0.0) {
                    return Err(err(format!("damping = {damping}: expected >= 0")));
                }
            }
        }
        if let Some(l0) = params.winch.as_ref().and_then(|w| w.initial_length()) {
            if !(l0 > 0.0 && l0 <= params.length) {
                return Err(err(format!(
                    "winch initial length = {l0}: expected a released length in (0, length = {}]",
                    params.length
                )));
            }
        }
        let layout = Layout::new(params.winch.as_ref(), n);
        let scene_to = match params.to {
            FarEnd::Port(id) => Some(id),
            FarEnd::Free => None,
        };
        let (from, to) = match (layout.flipped(), scene_to) {
            (false, _) => (params.from, scene_to),
            (true, Some(to)) => (to, Some(params.from)),
            (true, None) => {
                return Err(err(
                    "a winch at the `to` end needs a `to` port (the end is free)".into(),
                ))
            }
        };
        let links = params.links();
        let l_link = params.link_length();
        let rho = env.density();
        // the element's mass, added mass and displacement: one definition (surface.rs)
        let hydro = Hydro::new(&params, env);
        let mu = hydro.mass + hydro.added.0;
        let mu_axial = hydro.mass + hydro.added.1;
        let aniso = (mu_axial != mu).then(|| Aniso {
            wn: 1.0 / mu,
            wa: 1.0 / mu_axial,
        });
        if aniso.is_some()
            && matches!(
                params.model,
                InternalModel::Aceam {
                    regulator: Regulator::Exact,
                    slack: Slack::Rope,
                    ..
                }
            )
        {
            return Err(err(
                "added_mass (normal, axial) with slack: Rope is not implemented: use slack: Rod, \
                 or one added-mass coefficient"
                    .into(),
            ));
        }
        let net_weight = Vector3::new(0.0, 0.0, -(hydro.mass - hydro.displaced) * env.gravity);
        let drag = DragConstants {
            tangential: 0.5
                * rho
                * std::f64::consts::PI
                * params.diameter
                * l_link
                * params.drag.tangential,
            normal: 0.5 * rho * params.diameter * l_link * params.drag.normal,
        };
        let mut tether = Self {
            n,
            links,
            l_link,
            mu,
            mu_axial,
            inv_mu: 1.0 / mu,
            aniso,
            net_weight,
            drag,
            wet: rho > 0.0,
            from,
            to,
            layout,
            contact: None,
            hydro,
            sea: None,
            work: augmented::AugmentedWork::new(n, links),
            analytic: false,
            analytic_allowed: true,
            data: Data::new(n, links, l_link),
            winch: params.winch.clone(),
            params: Arc::new(params),
        };
        tether.analytic = tether.analytic_covers(env);
        Ok(tether)
    }

    /// Puts the tether's elements in contact with `terrain` under `law` (crate::contact).
    pub fn set_contact(
        &mut self,
        terrain: std::sync::Arc<undertow_ocean::Terrain>,
        law: &undertow_ocean::ContactLaw,
    ) {
        let d = self.params.diameter;
        // contact is not among the closed-form Jacobian's terms
        self.analytic = false;
        self.contact = Some(ElementContact::new(terrain, law, d, self.l_link, self.mu));
    }

    /// The contact columns (crate::contact::COLUMNS) at `y`, with the tangents of the last
    /// evaluation, every element given its arc length from the scene's `from` end.
    fn contact_outputs(&self, c: &ElementContact, y: &[f64]) -> [f64; 5] {
        let (n, first, d) = (self.n, self.data.first, &self.data);
        let flipped = self.layout.flipped();
        let coiled = self.params.length - d.paid_out;
        let at = |i: usize| {
            let s = &y[STRIDE * (i - 1)..STRIDE * i];
            (V3::new(s[0], s[1], s[2]), V3::new(s[3], s[4], s[5]))
        };
        let elements = (first + 1..=n).map(|i| {
            let (p, v) = at(i);
            let axis = d.soa.e(if i == n && self.to.is_none() {
                n - 1
            } else {
                i
            });
            let s = i as f64 * self.l_link - coiled;
            (p, v, axis, if flipped { d.paid_out - s } else { s })
        });
        let higher = n > first + 1 && at(first + 1).0.z > at(n).0.z;
        c.outputs(elements, higher != flipped)
    }

    /// The parameters this tether was built from, in the scene's order (elements from the
    /// `from` end, whichever end a winch is at); their winch is the drum as built, before any
    /// command ([`Tether::winch`] is the run's).
    pub fn params(&self) -> &TetherParams {
        &self.params
    }

    /// The parameters, shared by every copy of this tether (each run of a scene made with
    /// `undertow_graph::Model::data`): copies point at one allocation.
    pub fn shared_params(&self) -> &Arc<TetherParams> {
        &self.params
    }

    /// The run's drum: as built, or as commanded since (`winch_rate`).
    pub fn winch(&self) -> Option<&Winch> {
        self.winch.as_ref()
    }

    /// Mass of one element with its added mass, mu \[kg\] (across the element, when its normal
    /// and axial added mass differ).
    pub fn element_mass(&self) -> f64 {
        self.mu
    }

    /// Mass of one element with its axial added mass \[kg\] (equal to [`Tether::element_mass`]
    /// for one added-mass coefficient).
    pub fn element_mass_axial(&self) -> f64 {
        self.mu_axial
    }

    /// Length of one link \[m\].
    pub fn link_length(&self) -> f64 {
        self.l_link
    }

    /// Link tensions \[N\] of the last evaluation (link k joins node k and k + 1; node 0 is the
    /// `from` port, or the `to` port for a winch there). Links wholly coiled on a winch read 0.
    pub fn tensions(&self) -> &[f64] {
        &self.data.tension
    }

    /// Link lengths \[m\] of the last evaluation, numbered as [`Tether::tensions`].
    pub fn link_lengths(&self) -> &[f64] {
        &self.data.len
    }

    /// Force \[N\], world frame, the tether exerted on its `from` and `to` ports in the last
    /// evaluation (the paper's F_root and F_fast).
    pub fn end_forces(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.layout.ends(self.data.force_from, self.data.force_to)
    }

    /// The right-hand side for one medium: `ext(p, v, tangent)` is the external force on an
    /// element wholly under the surface (gravity, buoyancy and drag), `wet` the force by its
    /// submerged part, taken when some element reaches the free surface in this evaluation
    /// (decided after the links pass, which knows every tangent: `Tether::at_surface`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn rhs<E: Fn(&V3, &V3, &V3) -> V3, W: Fn(&V3, &V3, &V3) -> V3>(
        &mut self,
        ext: E,
        wet: W,
        t: f64,
        y: &[f64],
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        c: Coiling,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        let nodes = Nodes {
            y,
            from,
            to,
            first: c.first,
            n: self.n,
        };
        match self.params.model {
            InternalModel::LumpedMass { stiffness, damping } => {
                let reaches = self.lms(&nodes, c, stiffness, damping)?;
                self.data.surface = self.at_surface(y, reaches);
                if self.data.surface {
                    self.wet_masses(t, y, c.first);
                    let d = &self.data;
                    let w = PerElement {
                        wn: &d.wn,
                        wa: &d.wa,
                    };
                    self.accel_pass(Computed(&wet), w, y, c.first, dydt);
                    return Ok(());
                }
                match self.aniso {
                    None => self.accel_pass(Computed(&ext), Iso(self.inv_mu), y, c.first, dydt),
                    Some(w) => self.accel_pass(Computed(&ext), w, y, c.first, dydt),
                }
                Ok(())
            }
            InternalModel::Aceam {
                regulator, t0, t1, ..
            } => {
                let inv_t = (1.0 / t0, 1.0 / t1);
                let reaches = match regulator {
                    Regulator::Exact => self.links_pass(&nodes, c, |lk, g| exact_q(lk, g, inv_t)),
                    Regulator::Axial => self.links_pass(&nodes, c, |_, _| 0.0),
                };
                self.data.surface = self.at_surface(y, reaches);
                if self.data.surface {
                    self.wet_masses(t, y, c.first);
                    self.aceam(&wet, &nodes, c, dydt)
                } else {
                    self.aceam(&ext, &nodes, c, dydt)
                }
            }
        }
    }

    /// ACEAM after the links pass, with the external force `ext`: the elements' forces, the
    /// end links, the regulator's solve and the accelerations.
    #[inline(always)]
    fn aceam<E: Fn(&V3, &V3, &V3) -> V3>(
        &mut self,
        ext: &E,
        nodes: &Nodes,
        c: Coiling,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        let InternalModel::Aceam {
            regulator,
            t0,
            t1,
            ends,
            slack,
        } = self.params.model
        else {
            unreachable!("called for ACEAM only")
        };
        let (y, from, to) = (nodes.y, nodes.from, nodes.to);
        let inv_t = (1.0 / t0, 1.0 / t1);
        let spring = match ends {
            Ends::Spring { k } => Some(k),
            Ends::Constraint => None,
        };
        self.external_pass(ext, nodes);
        if spring.is_none() && self.winch.is_some() {
            self.drum_link(nodes, c, inv_t);
        }
        let springs = self.aceam_ends(ext, nodes, c, spring)?;
        match (regulator, slack) {
            (Regulator::Axial, _) => self.axial(nodes, springs, inv_t),
            (Regulator::Exact, Slack::Rod) => {
                self.exact_rod(from, to, c.first, spring.is_none(), springs)?
            }
            (Regulator::Exact, Slack::Rope) => {
                self.rope(from, to, c.first, spring.is_none(), springs)?
            }
        }
        if self.data.surface {
            let d = &self.data;
            let w = PerElement {
                wn: &d.wn,
                wa: &d.wa,
            };
            self.accel_known(w, y, c.first, dydt);
            return Ok(());
        }
        match self.aniso {
            None => self.accel_known(Iso(self.inv_mu), y, c.first, dydt),
            Some(w) => self.accel_known(w, y, c.first, dydt),
        }
        Ok(())
    }
}
