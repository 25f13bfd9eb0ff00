//! The immutable parameters of one tether (its model), as the scene gives them.

use nalgebra::Vector3;
use undertow_core::{Env, PortId};

use crate::drag::DragConstants;

use crate::winch::Winch;

/// Hydrodynamic coefficients of the tether (paper section 4.2), dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragCoefficients {
    /// Normal coefficient c_n, on the projected area d * l_link.
    pub normal: f64,
    /// Tangential coefficient c_t, on the wetted area pi * d * l_link.
    pub tangential: f64,
    // No lateral coefficient: in the paper's natural frame the lateral relative velocity is
    // zero by construction (k_n is normal to v_f), and the normal coefficient acts in every
    // direction across a round tether (docs/model.md, "Drag").
}

/// The tether's added-mass coefficients (dimensionless): an element of mass m and volume V
/// has the mass tensor m I + rho V (C_n (I - t t^T) + C_a t t^T) for its unit tangent t.
/// A scene file writes `1.0` (isotropic) or `(1.0, 0.0)` (normal, axial).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(from = "AddedMassText", into = "AddedMassText")
)]
pub enum AddedMass {
    /// The paper's: mu = m + C rho V in every direction.
    Isotropic(f64),
    /// Across the element (C_n) and along it (C_a); a slender line has C_a near 0.
    PerDirection {
        /// Normal coefficient C_n.
        normal: f64,
        /// Axial coefficient C_a.
        axial: f64,
    },
}

impl AddedMass {
    /// The coefficient across the element.
    pub fn normal(&self) -> f64 {
        match *self {
            Self::Isotropic(c) => c,
            Self::PerDirection { normal, .. } => normal,
        }
    }

    /// The coefficient along the element.
    pub fn axial(&self) -> f64 {
        match *self {
            Self::Isotropic(c) => c,
            Self::PerDirection { axial, .. } => axial,
        }
    }
}

/// How a scene file spells [`AddedMass`]: a number or a pair (serde cannot read a struct
/// variant from a bare pair).
#[cfg(feature = "serde")]
#[derive(Clone, Copy, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
enum AddedMassText {
    Isotropic(f64),
    PerDirection(f64, f64),
}

#[cfg(feature = "serde")]
impl From<AddedMassText> for AddedMass {
    fn from(t: AddedMassText) -> Self {
        match t {
            AddedMassText::Isotropic(c) => Self::Isotropic(c),
            AddedMassText::PerDirection(normal, axial) => Self::PerDirection { normal, axial },
        }
    }
}

#[cfg(feature = "serde")]
impl From<AddedMass> for AddedMassText {
    fn from(a: AddedMass) -> Self {
        match a {
            AddedMass::Isotropic(c) => Self::Isotropic(c),
            AddedMass::PerDirection { normal, axial } => Self::PerDirection(normal, axial),
        }
    }
}

impl From<f64> for AddedMass {
    fn from(c: f64) -> Self {
        Self::Isotropic(c)
    }
}

/// Which inverse-dynamics regulator ACEAM uses (a scene file writes `Exact` or `Axial`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Regulator {
    /// The regulator without axial projections (docs/model.md): a tridiagonal solve per
    /// evaluation of the exact link-length kinematics.
    Exact,
    /// The paper's regulator (eqs. 5-6): axial projections of velocities and forces on each
    /// element's own axis, solved in O(N) (equivalent to the paper's H = B^-1 R).
    Axial,
}

/// How the end links (mount to first/last element) are held.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub enum Ends {
    /// The paper's proportional law: tension k (l - l_g) / l_g, with l_g = l_link.
    Spring {
        /// Gain k \[N\] (force per unit strain).
        k: f64,
    },
    /// The end links are regulated like the interior ones (needs the Exact regulator).
    Constraint,
}

/// What a regulated link does when the regulator asks it to push. The default is [`Slack::Rod`],
/// so that the paper's scenes mean what the paper computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Slack {
    /// A rope: tension never negative; a link asked to push goes slack (its constraint is
    /// dropped and the system re-solved), and a link shorter than its given length by more than
    /// [`crate::SLACK_BAND`] (relative) carries no force until it is taut again.
    Rope,
    /// A rod: the regulator may push (negative tension), as in the paper.
    #[default]
    Rod,
}

/// The internal force model of a tether (a scene file's `tethers[i].model`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub enum InternalModel {
    /// Automatic control of the elements' axial motion (the paper's ACEAM).
    Aceam {
        /// Which regulator.
        regulator: Regulator,
        /// Reference model time constant T0 \[s\].
        t0: f64,
        /// Reference model time constant T1 \[s\].
        t1: f64,
        /// End links.
        ends: Ends,
        /// Slack handling (Exact regulator only; the Axial one is as published); in a scene
        /// file, default [`Slack::Rod`].
        #[cfg_attr(feature = "serde", serde(default))]
        slack: Slack,
    },
    /// Lumped masses on springs that cannot push: tension max(0, k e + c de/dt) with the strain
    /// e = (l - l_g) / l_g.
    LumpedMass {
        /// Spring gain k \[N\] (force per unit strain).
        stiffness: f64,
        /// Axial damping c [N s] (force per unit strain rate).
        damping: f64,
    },
}

/// The far end of a tether.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FarEnd {
    /// Attached to a port (a point or a body's attachment point): N + 1 links of L / (N + 1).
    Port(PortId),
    /// Hanging free: N links of L / N, the last element is the free end.
    Free,
}

/// The parameters of one tether (immutable during a run).
#[derive(Debug, Clone, PartialEq)]
pub struct TetherParams {
    /// Unique name in the scene.
    pub name: String,
    /// Full length L_full \[m\], > 0.
    pub length: f64,
    /// Number of point elements N, >= 1.
    pub elements: usize,
    /// Diameter d \[m\], > 0.
    pub diameter: f64,
    /// Mass per unit length [kg/m], > 0.
    pub linear_density: f64,
    /// Drag coefficients.
    pub drag: DragCoefficients,
    /// Added-mass coefficients (dimensionless): one for every direction (the paper's) or
    /// normal and axial ones (`1.0.into()` is the isotropic 1.0).
    pub added_mass: AddedMass,
    /// Internal force model.
    pub model: InternalModel,
    /// The port the tether starts at (the paper's root).
    pub from: PortId,
    /// The far end (the paper's fast end), or free.
    pub to: FarEnd,
    /// Initial element positions \[m\], world frame, (N): usually from [`crate::lay_along_polyline`].
    pub initial_positions: Vec<Vector3<f64>>,
    /// Initial element velocities [m/s], world frame, (N); empty means at rest.
    pub initial_velocities: Vec<Vector3<f64>>,
    /// A winch at either end (see [`Winch::at`]), or none.
    pub winch: Option<Winch>,
}

impl TetherParams {
    /// Number of links: N + 1 between two ports, N with a free end.
    pub fn links(&self) -> usize {
        match self.to {
            FarEnd::Port(_) => self.elements + 1,
            FarEnd::Free => self.elements,
        }
    }

    /// Length of one link l_link \[m\] (eq. 4 with the two end links).
    pub fn link_length(&self) -> f64 {
        self.length / self.links() as f64
    }

    /// Weight less buoyancy of one element \[N\], world frame (z up), fully submerged in `env`.
    pub fn element_net_weight(&self, env: &Env) -> Vector3<f64> {
        let l_link = self.link_length();
        let volume = std::f64::consts::PI * self.diameter * self.diameter / 4.0 * l_link;
        let mass = self.linear_density * l_link;
        Vector3::new(0.0, 0.0, -(mass - env.density() * volume) * env.gravity)
    }

    /// The drag constants 0.5 rho S c of one element in `env` [kg/m].
    pub fn drag_constants(&self, env: &Env) -> DragConstants {
        let (rho, d, l_link) = (env.density(), self.diameter, self.link_length());
        DragConstants {
            tangential: 0.5 * rho * std::f64::consts::PI * d * l_link * self.drag.tangential,
            normal: 0.5 * rho * d * l_link * self.drag.normal,
        }
    }
}
