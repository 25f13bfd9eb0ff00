//! The scene's `Tether(...)` entry (serde, RON) and what builds the tether's parameters from
//! it, as `undertow-body`'s `spec` does for `Body(...)`: a component crate owns its scene entry.
//!
//! The entry is made of the tether's own configuration types ([`InternalModel`],
//! [`AddedMass`], [`WinchSegment`], [`WinchEnd`]); only what the file describes and the model
//! does not hold (mount names, the initial shape, the drum's limits, the spec's `lateral` drag
//! coefficient) is written here. Units SI, world frame z up. The scene crate checks the values
//! and resolves the mounts' names; [`TetherSpec::params`] lays the tether out.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use undertow_core::{Env, PortId};
use undertow_ocean::{ContactLaw, Terrain};

use crate::{
    lay_tether, AddedMass, DragCoefficients, FarEnd, InternalModel, TetherParams, Winch, WinchEnd,
    WinchSegment,
};

/// A 3-vector as the file writes it, `(x, y, z)`.
pub type Vec3 = [f64; 3];

/// A tether: a chain of `elements` point elements joined by `elements + 1` links.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Tether", deny_unknown_fields)]
pub struct TetherSpec {
    /// Name, unique among tethers; used in output column names (`<name>.length`).
    pub name: String,
    /// Where link 0 starts (the root). Must be a mount, not `Free`.
    pub from: End,
    /// Where the last link ends: a mount, or `Free` (the last element hangs free).
    pub to: End,
    /// Full (released) length of the tether, m, > 0.
    pub length: f64,
    /// Number of point elements N (>= 1); the tether has N + 1 links of `length / (N + 1)`
    /// with a mount at `to`, or N links of `length / N` with a free end.
    pub elements: usize,
    /// Outer diameter, m, > 0.
    pub diameter: f64,
    /// Mass per unit length in air, kg/m, > 0.
    pub linear_density: f64,
    /// Drag coefficients, dimensionless.
    pub drag: Drag,
    /// Added-mass coefficients, dimensionless, >= 0: one number C_a, the same in every direction
    /// (mu = m + C_a * rho * (pi d^2 / 4) * l_link, the paper's), or `(normal, axial)`.
    pub added_mass: AddedMass,
    /// How the link lengths are held.
    pub model: InternalModel,
    /// Shape of the tether at t = 0 (at rest).
    pub initial_shape: InitialShape,
    /// A winch that changes the released length; `None`: constant length.
    pub winch: Option<WinchSpec>,
}

/// One end of a tether.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum End {
    /// Attached to a point or a body.
    Mount {
        /// Name of the point or body.
        at: String,
        /// Attachment offset from the body's origin, m, in body axes; only for body mounts.
        /// Default `None` (the origin).
        #[serde(default)]
        offset: Option<Vec3>,
    },
    /// Not attached: the last element hangs free (only allowed for `to`).
    Free,
}

/// Drag coefficients of the tether as the file writes them, per component of the relative
/// velocity in the element's natural frame (F = -0.5 rho S c v|v|). Dimensionless, >= 0.
///
/// The file's form of [`DragCoefficients`] with the spec's `lateral`, which the model has no
/// place for: the relative velocity has no lateral component in the natural frame (k is normal
/// to it), so c_l cannot act and must be 0; the field stays in the format because the spec's
/// scene files carry it (docs/model.md, "Drag").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Normal coefficient c_n (area S = d * l_link).
    pub normal: f64,
    /// Tangential coefficient c_t (wetted area S = pi * d * l_link).
    pub tangential: f64,
    /// Lateral coefficient c_l: must be 0 (the default).
    #[serde(default)]
    pub lateral: f64,
}

impl Drag {
    /// The model's coefficients.
    pub fn coefficients(&self) -> DragCoefficients {
        DragCoefficients {
            normal: self.normal,
            tangential: self.tangential,
        }
    }
}

/// Shape of the tether at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum InitialShape {
    /// Laid along this polyline from its first vertex (m, world frame), which must be the
    /// `from` mount's start position; the polyline must be at least as long as the tether.
    Polyline(Vec<Vec3>),
    /// Straight from the `from` mount to the `to` mount; for a free end, hanging straight down.
    Straight,
    /// At rest in static equilibrium under weight, buoyancy and the current's drag between its
    /// mounts (a free end hangs straight down-current), solved before the run; an LMS line is
    /// prestressed. Needs the whole tether released (docs/model.md, "Static equilibrium").
    Equilibrium,
}

/// A winch that pays out or hauls in the tether at one end: the drum's schedule ([`Winch`]'s
/// end, segments and acceleration limit) and the limits the scene checks it against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Winch", deny_unknown_fields)]
pub struct WinchSpec {
    /// Which end the drum is at.
    pub at: WinchEnd,
    /// Rate segments in time order, not overlapping; outside them the rate is 0.
    pub segments: Vec<WinchSegment>,
    /// Shortest released length allowed, m, >= 0; default `None`: the length must stay > 0.
    #[serde(default)]
    pub min_length: Option<f64>,
    /// What the drum holds, m, >= `length`; default `None`: the tether's `length`. The tether
    /// starts fully released, so no schedule may pay out beyond `length` whatever this is.
    #[serde(default)]
    pub max_length: Option<f64>,
    /// Largest |rate| the drum can run at, m/s, > 0; default `None`: no limit.
    #[serde(default)]
    pub max_rate: Option<f64>,
    /// Largest rate change per second, m/s^2, > 0; default `None`: rates switch instantly.
    #[serde(default)]
    pub max_accel: Option<f64>,
    /// Released length at t = 0, m, in (0, `length`]: the rest starts coiled on the drum and
    /// `initial_shape` lays out the released part only; default `None`: fully released.
    #[serde(default)]
    pub initial_length: Option<f64>,
    /// Given length of the link at the drum, as a fraction of l_link in [0, 1), at which its
    /// element is coiled (hauling in) or released (paying out); default `None`: 0, eq. 7
    /// (docs/model.md, "Winch").
    #[serde(default)]
    pub coil_floor: Option<f64>,
}

impl WinchSpec {
    /// The drum the tether runs: its end, segments and acceleration limit. Segments are cut at
    /// `duration` \[s\]: what the drum would do after the run is not scheduled (a segment far
    /// past the end would otherwise give breakpoints nobody reaches).
    pub fn drum(&self, duration: f64) -> Winch {
        let segments = self
            .segments
            .iter()
            .filter(|s| s.from < duration)
            .map(|s| WinchSegment {
                until: s.until.min(duration),
                ..*s
            })
            .collect();
        let drum = Winch::new(self.at, segments, self.max_accel)
            .with_coil_floor(self.coil_floor.unwrap_or(0.0));
        match self.initial_length {
            Some(l0) => drum.with_initial_length(l0),
            None => drum,
        }
    }
}

/// Why a tether entry could not be laid out: the field under the tether's path
/// (`.initial_shape`, or empty for the tether as a whole) and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: expected {expected}")]
pub struct SpecError {
    /// The field under the tether, e.g. `.initial_shape`.
    pub field: &'static str,
    /// What was expected, and what was found instead.
    pub expected: String,
}

/// A mount as the scene resolved it: the port and its position at t = 0 \[m\], world frame.
pub type Mounted = (PortId, Vector3<f64>);

impl TetherSpec {
    /// The released length at t = 0 \[m\]: the winch's `initial_length` or, when it has none
    /// or one outside (0, `length`], the whole tether.
    pub fn released_at_start(&self) -> f64 {
        self.winch
            .as_ref()
            .and_then(|w| w.initial_length)
            .filter(|l| *l > 0.0 && *l <= self.length)
            .unwrap_or(self.length)
    }

    /// The tether's parameters between the resolved mounts `from` and `to` (`None`: a free
    /// end), laid out on its initial shape (an `Equilibrium` solved in `env` on `contact`'s
    /// terrain, under the still free surface z = 0 when `free_surface`, else wholly
    /// submerged: [`crate::equilibrium_on`]), its winch cut at `duration` \[s\].
    pub fn params(
        &self,
        from: Mounted,
        to: Option<Mounted>,
        env: &Env,
        contact: Option<(&Terrain, &ContactLaw)>,
        free_surface: bool,
        duration: f64,
    ) -> Result<TetherParams, SpecError> {
        let mut params = TetherParams {
            name: self.name.clone(),
            length: self.length,
            elements: self.elements,
            diameter: self.diameter,
            linear_density: self.linear_density,
            drag: self.drag.coefficients(),
            added_mass: self.added_mass,
            model: self.model,
            from: from.0,
            to: to.map_or(FarEnd::Free, |(id, _)| FarEnd::Port(id)),
            initial_positions: Vec::new(),
            initial_velocities: Vec::new(),
            winch: self.winch.as_ref().map(|w| w.drum(duration)),
        };
        let to_p = to.map(|(_, p)| p);
        params.initial_positions = match &self.initial_shape {
            InitialShape::Equilibrium => {
                crate::equilibrium_on(&params, env, from.1, to_p, contact, free_surface).map_err(
                    |m| SpecError {
                        field: ".initial_shape",
                        expected: format!("a static equilibrium the solver can find: {m}"),
                    },
                )?
            }
            shape => self
                .laid_out(shape, from.1, to_p, params.link_length())
                .map_err(|m| SpecError {
                    field: ".initial_shape",
                    expected: format!("a shape the tether can be laid on: {m}"),
                })?,
        };
        Ok(params)
    }

    /// The element positions \[m\] of a tether laid along its `Straight` or `Polyline` shape, a
    /// partly coiled one with its coiled elements behind the drum.
    fn laid_out(
        &self,
        shape: &InitialShape,
        from_p: Vector3<f64>,
        to: Option<Vector3<f64>>,
        l_link: f64,
    ) -> Result<Vec<Vector3<f64>>, crate::ShapeError> {
        let released = self.released_at_start();
        // Straight between mounts closer than the released length: the elements are spaced
        // evenly between them, so every link starts shorter than its rest length by the same
        // factor.
        let mut spacing = 1.0;
        let vertices: Vec<Vector3<f64>> = match shape {
            InitialShape::Polyline(v) => v.iter().map(|p| Vector3::from(*p)).collect(),
            InitialShape::Straight | InitialShape::Equilibrium => match to {
                Some(p) => {
                    let d = (p - from_p).norm();
                    if d < released {
                        spacing = d / released;
                    }
                    vec![from_p, p]
                }
                None => vec![from_p, from_p - Vector3::new(0.0, 0.0, released)],
            },
        };
        // A tether partly on a drum: its coiled elements start behind the drum (for a drum at
        // `to`, laid from that end).
        lay_tether(
            &vertices,
            l_link * spacing,
            self.elements,
            released * spacing,
            (self.length - released) * spacing,
            self.winch.as_ref().map(|w| w.at),
        )
    }
}
