//! The tether component: model constants, per-evaluation data, and the right-hand side.

use nalgebra::Vector3;
use undertow_core::{Component, Env, PortId, PortKinematics, Ports, RhsError, Role};

use crate::aceam::exact;
use crate::contact::ElementContact;
use crate::drag::{self, DragConstants};
use crate::params::{Ends, FarEnd, InternalModel, Regulator, Slack, TetherParams};
use crate::winch::{Coiling, WinchEnd};
use crate::{lms, COILED_TRACKING, DRUM_LINK_FLOOR, SLACK_BAND};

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
pub struct Tether {
    params: TetherParams,
    n: usize,
    links: usize,
    l_link: f64,
    mu: f64,
    inv_mu: f64,
    net_weight: Vector3<f64>,
    drag: DragConstants,
    wet: bool,
    to: Option<PortId>,
    /// the winch is at the scene's `to` end: the tether runs from that end (its `from` and `to`
    /// ports swapped, its elements numbered from there), and what it reports is swapped back
    flipped: bool,
    /// contact with the scene's seabed and obstacles (none: the tether pays nothing for it)
    contact: Option<ElementContact>,
    data: Data,
}

/// The per-link and per-element values of one evaluation, one array per component (structure
/// of arrays), so that the loops over the elements handle two elements per SSE2 instruction.
/// Every array has n + 2 entries, indexed by link or element number (link k joins nodes k and
/// k + 1; node 0 is the `from` port, or for a winch node `first` the drum; element i is node i;
/// node n + 1 the `to` port).
struct Soa {
    /// link unit vectors, world frame (entry n stays zero for a free end: no link n)
    ex: Vec<f64>,
    ey: Vec<f64>,
    ez: Vec<f64>,
    /// external force \[N\] on each element: gravity, buoyancy, drag
    fx: Vec<f64>,
    fy: Vec<f64>,
    fz: Vec<f64>,
    /// per link: the exact regulator's alpha - centripetal term [m/s^2], or the axial
    /// regulator's alpha [m/s^2] (LMS tensions go straight into the tensions)
    q: Vec<f64>,
    /// per element, the axial regulator's: the axial force \[N\]; the axial velocity [m/s], then
    /// the sum of the alphas of the links before the element [m/s^2]
    fa: Vec<f64>,
    va: Vec<f64>,
}

impl Soa {
    fn new(n: usize) -> Self {
        let z = vec![0.0; n + 2];
        Self {
            ex: z.clone(),
            ey: z.clone(),
            ez: z.clone(),
            fx: z.clone(),
            fy: z.clone(),
            fz: z.clone(),
            q: z.clone(),
            fa: z.clone(),
            va: z,
        }
    }

    #[inline(always)]
    fn e(&self, k: usize) -> V3 {
        V3::new(self.ex[k], self.ey[k], self.ez[k])
    }

    #[inline(always)]
    fn f(&self, i: usize) -> V3 {
        V3::new(self.fx[i], self.fy[i], self.fz[i])
    }

    #[inline(always)]
    fn set_e(&mut self, k: usize, e: &V3) {
        (self.ex[k], self.ey[k], self.ez[k]) = (e.x, e.y, e.z);
    }
}

/// The nodes of one evaluation: the `from` port (for a winch, the drum in node `first`), the
/// elements from the state, the `to` port in node n + 1.
#[derive(Clone, Copy)]
struct Nodes<'a> {
    y: &'a [f64],
    from: &'a PortKinematics,
    to: Option<&'a PortKinematics>,
    first: usize,
    n: usize,
}

impl Nodes<'_> {
    /// Position \[m\] and velocity [m/s] of node i, world frame.
    #[inline(always)]
    fn at(&self, i: usize) -> (V3, V3) {
        if i == self.first {
            (self.from.p_w, self.from.v_w)
        } else if i <= self.n {
            let s = &self.y[STRIDE * (i - 1)..STRIDE * i];
            (V3::new(s[0], s[1], s[2]), V3::new(s[3], s[4], s[5]))
        } else {
            self.to
                .map_or((V3::zeros(), V3::zeros()), |t| (t.p_w, t.v_w))
        }
    }
}

/// Per-evaluation buffers and running statistics; link arrays have one entry per link.
struct Data {
    soa: Soa,
    len: Vec<f64>,
    tension: Vec<f64>,
    /// the given length of link `lg_first` is `lg_partial`, of every other link l_link
    lg_first: usize,
    lg_partial: f64,
    /// the exact regulator's feed-forward for link `lg_first` with constraint ends, l_g' / T1 +
    /// l_g'' [m/s^2] (zero without a winch, or while the winch holds still)
    lg_feed: f64,
    // the exact regulator's solve: rows (diagonal, coupling with the next row, right-hand
    // side), the Thomas coefficients and the solution; the rope's active set
    active: Vec<bool>,
    sub: Vec<f64>,
    diag: Vec<f64>,
    sup: Vec<f64>,
    rhs: Vec<f64>,
    scratch: Vec<f64>,
    x: Vec<f64>,
    force_from: Vector3<f64>,
    force_to: Vector3<f64>,
    first: usize,
    paid_out: f64,
    length: f64,
    slack_links: usize,
    max_abs_length_error: f64,
    max_link_error: f64,
    max_tension_from: f64,
    max_tension_to: f64,
    max_slack_links: usize,
}

impl Data {
    fn new(n: usize, links: usize, l_link: f64) -> Self {
        let z = Vector3::zeros();
        Self {
            soa: Soa::new(n),
            len: vec![0.0; links],
            tension: vec![0.0; links],
            lg_first: 0,
            lg_partial: l_link,
            lg_feed: 0.0,
            active: vec![true; links],
            sub: vec![0.0; links],
            diag: vec![0.0; links],
            sup: vec![0.0; links],
            rhs: vec![0.0; links],
            scratch: vec![0.0; links],
            x: vec![0.0; links],
            force_from: z,
            force_to: z,
            first: 0,
            paid_out: 0.0,
            length: 0.0,
            slack_links: 0,
            max_abs_length_error: 0.0,
            max_link_error: 0.0,
            max_tension_from: 0.0,
            max_tension_to: 0.0,
            max_slack_links: 0,
        }
    }
}

/// One link's kinematics: from node (pk, vk) to node (pn, vn).
#[derive(Clone, Copy)]
struct Link {
    /// unit vector from node k to node k + 1
    e: V3,
    /// length \[m\]
    l: f64,
    /// rate of change of the length [m/s]
    ld: f64,
    /// centripetal term (|dv|^2 - ld^2) / l [m/s^2] of the exact link kinematics
    cen: f64,
}

#[inline(always)]
fn link(pk: &V3, vk: &V3, pn: &V3, vn: &V3) -> Link {
    let dp = pn - pk;
    let l = dp.norm();
    let inv = 1.0 / l;
    let e = dp * inv;
    let dv = vn - vk;
    let ld = e.dot(&dv);
    let cen = (dv.norm_squared() - ld * ld) * inv;
    Link { e, l, ld, cen }
}

/// The reference model's alpha - centripetal term of a link of given length `g` \[m\]: the exact
/// regulator's row term.
#[inline(always)]
fn exact_q(lk: &Link, g: f64, (inv_t0, inv_t1): (f64, f64)) -> f64 {
    ((g - lk.l) * inv_t0 - lk.ld) * inv_t1 - lk.cen
}

/// Sum and smallest of the lengths, with four running sums so that the additions do not wait
/// on each other.
fn sum_and_min(len: &[f64]) -> (f64, f64) {
    let (chunks, rest) = len.as_chunks::<4>();
    let mut s = [0.0; 4];
    let mut m = [f64::INFINITY; 4];
    for c in chunks {
        for j in 0..4 {
            s[j] += c[j];
            m[j] = if c[j] < m[j] { c[j] } else { m[j] };
        }
    }
    let mut total = (s[0] + s[1]) + (s[2] + s[3]);
    let mut least = m[0].min(m[1]).min(m[2].min(m[3]));
    for &l in rest {
        total += l;
        least = least.min(l);
    }
    (total, least)
}

impl Tether {
    /// Builds a tether in the environment `env` (its density sets buoyancy, drag and added
    /// mass). Errors name the tether, the value and what was expected.
    pub fn new(mut params: TetherParams, env: &Env) -> Result<Self, TetherError> {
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
        let flipped = matches!(&params.winch, Some(w) if w.at() == WinchEnd::To);
        if flipped {
            let FarEnd::Port(to) = params.to else {
                return Err(err(
                    "a winch at the `to` end needs a `to` port (the end is free)".into(),
                ));
            };
            params.to = FarEnd::Port(params.from);
            params.from = to;
            params.initial_positions.reverse();
            params.initial_velocities.reverse();
        }
        let links = params.links();
        let l_link = params.link_length();
        let rho = env.density();
        let area = std::f64::consts::PI * params.diameter * params.diameter / 4.0;
        let volume = area * l_link;
        let mass = params.linear_density * l_link;
        let mu = mass + params.added_mass * rho * volume;
        let net_weight = Vector3::new(0.0, 0.0, -(mass - rho * volume) * env.gravity);
        let drag = DragConstants {
            tangential: 0.5
                * rho
                * std::f64::consts::PI
                * params.diameter
                * l_link
                * params.drag.tangential,
            normal: 0.5 * rho * params.diameter * l_link * params.drag.normal,
        };
        let to = match params.to {
            FarEnd::Port(id) => Some(id),
            FarEnd::Free => None,
        };
        Ok(Self {
            n,
            links,
            l_link,
            mu,
            inv_mu: 1.0 / mu,
            net_weight,
            drag,
            wet: rho > 0.0,
            to,
            flipped,
            contact: None,
            data: Data::new(n, links, l_link),
            params,
        })
    }

    /// Puts the tether's elements in contact with `terrain` under `law` (crate::contact).
    pub fn set_contact(
        &mut self,
        terrain: std::sync::Arc<undertow_ocean::Terrain>,
        law: &undertow_ocean::ContactLaw,
    ) {
        let d = self.params.diameter;
        self.contact = Some(ElementContact::new(terrain, law, d, self.l_link, self.mu));
    }

    /// The contact columns (crate::contact::COLUMNS) at `y`, with the tangents of the last
    /// evaluation, every element given its arc length from the scene's `from` end.
    fn contact_outputs(&self, c: &ElementContact, y: &[f64]) -> [f64; 5] {
        let (n, first, d) = (self.n, self.data.first, &self.data);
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
            (p, v, axis, if self.flipped { d.paid_out - s } else { s })
        });
        let higher = n > first + 1 && at(first + 1).0.z > at(n).0.z;
        c.outputs(elements, higher != self.flipped)
    }

    /// The parameters this tether runs with: those it was built from, except that for a winch
    /// at the `to` end `from` and `to` are swapped and the elements listed from that end.
    pub fn params(&self) -> &TetherParams {
        &self.params
    }

    /// Mass of one element with its added mass, mu \[kg\].
    pub fn element_mass(&self) -> f64 {
        self.mu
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
        self.swap_back(self.data.force_from, self.data.force_to)
    }

    /// A pair (at the running `from`, at the running `to`) as the scene names its ends.
    fn swap_back<T>(&self, a: T, b: T) -> (T, T) {
        if self.flipped {
            (b, a)
        } else {
            (a, b)
        }
    }

    /// Released length L_r(t) \[m\].
    pub fn paid_out(&self, t: f64) -> f64 {
        match &self.params.winch {
            Some(w) => w.paid_out(w.initial_length().unwrap_or(self.params.length), t),
            None => self.params.length,
        }
    }

    fn coiling(&self, t: f64) -> Coiling {
        match &self.params.winch {
            Some(_) => Coiling::at(
                self.params.length,
                self.paid_out(t),
                self.l_link,
                self.n - 1,
            ),
            None => Coiling {
                first: 0,
                partial: self.l_link,
            },
        }
    }

    /// The exact regulator's feed-forward l_g' / T1 + l_g'' [m/s^2] for the partly coiled link
    /// with constraint ends (its given length is L_r - (L_full - (q_r + 1) l_link), so l_g' is
    /// the pay-out rate); zero when the coiling is clamped (all but one element coiled, or
    /// nothing coiled) and for other models (spring ends hold that link by the proportional law).
    fn feed_forward(&self, t: f64, released: f64, first: usize) -> f64 {
        let (Some(w), InternalModel::Aceam { t1, ends, .. }) =
            (&self.params.winch, self.params.model)
        else {
            return 0.0;
        };
        let coiled = self.params.length - released;
        let tracking = coiled >= 0.0 && (coiled / self.l_link).floor() as usize == first;
        if ends == Ends::Constraint && tracking {
            w.rate(t) / t1 + w.accel(t)
        } else {
            0.0
        }
    }

    /// Given length \[m\] of link k (eq. 7): link `lg_first` is partly coiled.
    fn given(&self, k: usize) -> f64 {
        if k == self.data.lg_first {
            self.data.lg_partial
        } else {
            self.l_link
        }
    }

    /// The error for a link of zero or non-finite length, found after a pass that only checked
    /// the sum and the smallest of the lengths. The link at the drum may have zero length.
    fn bad_link(&self, first: usize, what: &str) -> RhsError {
        let len = &self.data.len;
        let k = (first..self.links)
            .find(|&k| {
                let drum = k == first && first > 0 && len[k].is_finite();
                let fine = len[k] > 0.0 && len[k].is_finite();
                !(drum || fine)
            })
            .unwrap_or(first);
        RhsError {
            message: format!(
                "tether {}: link {k} has length {} ({what})",
                self.params.name, len[k]
            ),
        }
    }

    /// Links wholly coiled on the drum: no length, no tension.
    fn clear_coiled(&mut self, first: usize) {
        self.data.len[..first].fill(0.0);
        self.data.tension[..first].fill(0.0);
    }

    /// The right-hand side for one medium: `ext(p, v, tangent)` is the external force on an
    /// element (gravity, buoyancy and drag).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn rhs<E: Fn(&V3, &V3, &V3) -> V3>(
        &mut self,
        ext: E,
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
                self.lms(&nodes, c, stiffness, damping)?;
            }
            InternalModel::Aceam {
                regulator,
                t0,
                t1,
                ends,
                slack,
            } => {
                let inv_t = (1.0 / t0, 1.0 / t1);
                let spring = match ends {
                    Ends::Spring { k } => Some(k),
                    Ends::Constraint => None,
                };
                match regulator {
                    Regulator::Exact => {
                        self.links_pass(&ext, &nodes, c, |lk, g| exact_q(lk, g, inv_t))
                    }
                    Regulator::Axial => self.links_pass(&ext, &nodes, c, |_, _| 0.0),
                }
                if spring.is_none() && self.params.winch.is_some() {
                    // The link at the drum, regulated to its moving given length: the rate and
                    // acceleration of that length fed forward, so that hauling does not lag.
                    // Its centripetal term |dv_perp|^2 / l grows without bound as the link
                    // shortens to nothing (a point mass swinging on a vanishing radius, which a
                    // drum's fairlead does not let happen): below DRUM_LINK_FLOOR l_link it is
                    // taken at that radius (docs/model.md, "Winch").
                    let (p0, v0) = nodes.at(c.first);
                    let (p1, v1) = nodes.at(c.first + 1);
                    let mut lk = link(&p0, &v0, &p1, &v1);
                    let floor = DRUM_LINK_FLOOR * self.l_link;
                    if lk.l < floor {
                        lk.cen *= lk.l / floor;
                    }
                    self.data.soa.q[c.first] = exact_q(&lk, c.partial, inv_t) + self.data.lg_feed;
                }
                let springs = self.aceam_ends(&ext, &nodes, c, spring)?;
                match (regulator, slack) {
                    (Regulator::Axial, _) => self.axial(&nodes, springs, inv_t),
                    (Regulator::Exact, Slack::Rod) => {
                        self.exact_rod(from, to, c.first, spring.is_none(), springs)?
                    }
                    (Regulator::Exact, Slack::Rope) => {
                        self.rope(from, to, c.first, spring.is_none(), springs)?
                    }
                }
            }
        }
        self.accel_pass(&ext, y, c.first, dydt);
        Ok(())
    }

    /// The released links `first..links`: each link's unit vector and length, `extra(link,
    /// given length)` into `q`, and the external force on each element with its own link as
    /// its tangent. The links between two elements go through one vectorised loop; the link at
    /// the root (or drum) and the link to the `to` port are computed apart.
    #[inline(always)]
    fn links_pass<E: Fn(&V3, &V3, &V3) -> V3, X: Fn(&Link, f64) -> f64>(
        &mut self,
        ext: &E,
        nodes: &Nodes,
        c: Coiling,
        extra: X,
    ) {
        let (n, first, l_link) = (self.n, c.first, self.l_link);
        let d = &mut self.data;
        let s = &mut d.soa;
        let out = &mut s.q;
        let (p0, v0) = nodes.at(first);
        let (p1, v1) = nodes.at(first + 1);
        let lk = link(&p0, &v0, &p1, &v1);
        (s.ex[first], s.ey[first], s.ez[first]) = (lk.e.x, lk.e.y, lk.e.z);
        d.len[first] = lk.l;
        out[first] = extra(&lk, c.partial);
        let (yel, _) = nodes.y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        if n > first + 1 {
            let a = first + 1..n;
            links_kernel(
                &|lk: &Link| extra(lk, l_link),
                yel,
                [
                    &mut s.ex[a.clone()],
                    &mut s.ey[a.clone()],
                    &mut s.ez[a.clone()],
                ],
                &mut out[a.clone()],
                &mut d.len[a],
            );
        }
        if let Some(t) = nodes.to {
            let (p, v) = nodes.at(n);
            let lk = link(&p, &v, &t.p_w, &t.v_w);
            (s.ex[n], s.ey[n], s.ez[n]) = (lk.e.x, lk.e.y, lk.e.z);
            d.len[n] = lk.l;
            out[n] = extra(&lk, l_link);
        }
        // every element with a link of its own; a free end's tangent is the link before
        let last = if nodes.to.is_some() { n } else { n - 1 };
        let a = first + 1..last + 1;
        drag_kernel(
            ext,
            [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
            &yel[..last - first],
            [&mut s.fx[a.clone()], &mut s.fy[a.clone()], &mut s.fz[a]],
        );
    }

    /// The free end's external force (its tangent is the last link's).
    #[inline(always)]
    fn free_end<E: Fn(&V3, &V3, &V3) -> V3>(&mut self, ext: &E, nodes: &Nodes) {
        let n = self.n;
        let s = &mut self.data.soa;
        let (p, v) = nodes.at(n);
        let f = ext(&p, &v, &s.e(n - 1));
        (s.fx[n], s.fy[n], s.fz[n]) = (f.x, f.y, f.z);
    }

    /// What the ACEAM models share after the links pass: the link at the drum (or root) with
    /// its given length, the free end, the check for coincident nodes, the length, and the end
    /// springs. Returns the springs' forces on their links (zero without springs): `from`
    /// pulls element first + 1 by -f_from, `to` pulls element n by +f_to.
    #[inline(always)]
    fn aceam_ends<E: Fn(&V3, &V3, &V3) -> V3>(
        &mut self,
        ext: &E,
        nodes: &Nodes,
        c: Coiling,
        spring: Option<f64>,
    ) -> Result<(V3, V3), RhsError> {
        let (n, first, l_link) = (self.n, c.first, self.l_link);
        if first > 0 && self.data.len[first] < 1e-9 * l_link {
            // The element at the drum at the instant it is released: the link has no
            // direction yet and, with a given length of zero, no force either.
            self.data.soa.set_e(first, &V3::zeros());
            self.data.soa.q[first] = 0.0;
        }
        if self.to.is_none() {
            self.free_end(ext, nodes);
        }
        let d = &mut self.data;
        let (rest, least) = sum_and_min(&d.len[first + 1..self.links]);
        let total = d.len[first] + rest;
        d.length = total;
        if !(total.is_finite() && least > 0.0 && (first > 0 || d.len[first] > 0.0)) {
            return Err(self.bad_link(first, "its two nodes coincide or the state is not finite"));
        }
        let mut springs = (V3::zeros(), V3::zeros());
        if let Some(k) = spring {
            let t = k * (d.len[first] - c.partial) / l_link;
            springs.0 = d.soa.e(first) * t;
            d.tension[first] = t;
            d.force_from += springs.0;
            if self.to.is_some() {
                let t = k * (d.len[n] - l_link) / l_link;
                springs.1 = d.soa.e(n) * t;
                d.tension[n] = t;
                d.force_to -= springs.1;
            }
        }
        Ok(springs)
    }

    /// Force \[N\] on element i that no regulator sets, end springs included.
    #[inline(always)]
    fn known_force(&self, i: usize, first: usize, (f_from, f_to): (V3, V3)) -> V3 {
        let mut f = self.data.soa.f(i);
        if i == first + 1 {
            f -= f_from;
        }
        if i == self.n {
            f += f_to;
        }
        f
    }

    /// The exact regulator's row of link k: its right-hand side q_k - e_k . (b_{k+1} - b_k),
    /// with b the acceleration of a node without the regulated tensions (a port's own), and the
    /// inverse masses along the link of its two nodes.
    fn exact_row(
        &self,
        k: usize,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        springs: (V3, V3),
    ) -> (f64, f64, f64) {
        let e = self.data.soa.e(k);
        let node = |i: usize| match to {
            Some(t) if i == self.n + 1 => (e.dot(&(t.inv_mass_w * e)), t.a_w),
            _ if i == first => (e.dot(&(from.inv_mass_w * e)), from.a_w),
            _ => (
                self.inv_mu,
                self.known_force(i, first, springs) * self.inv_mu,
            ),
        };
        let ((wk, bk), (wk1, bk1)) = (node(k), node(k + 1));
        (self.data.soa.q[k] - e.dot(&(bk1 - bk)), wk, wk1)
    }

    /// The exact regulator for rods: the rows of the tridiagonal system (a vectorised pass for
    /// the interior rows, the end rows with their ports and springs), solved from both ends at
    /// once into the tensions.
    fn exact_rod(
        &mut self,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        constraint: bool,
        springs: (V3, V3),
    ) -> Result<(), RhsError> {
        let (n, inv_mu) = (self.n, self.inv_mu);
        let row_to_port = constraint && to.is_some();
        let lo = if constraint { first } else { first + 1 };
        let hi = if row_to_port { n } else { n - 1 };
        if lo > hi {
            return Ok(());
        }
        let m = hi - lo + 1;
        {
            let d = &mut self.data;
            let s = &d.soa;
            let (a, b) = (lo..lo + m, lo + 1..lo + 1 + m);
            rows_kernel(
                inv_mu,
                [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
                [&s.ex[b.clone()], &s.ey[b.clone()], &s.ez[b.clone()]],
                [&s.fx[a.clone()], &s.fy[a.clone()], &s.fz[a.clone()]],
                [&s.fx[b.clone()], &s.fy[b.clone()], &s.fz[b]],
                &s.q[a],
                &mut d.diag[..m],
                &mut d.sup[..m],
                &mut d.rhs[..m],
            );
        }
        let d = &mut self.data;
        let s = &d.soa;
        if constraint {
            // the end rows at ports: a port's own acceleration and inverse mass
            let e = s.e(first);
            d.diag[0] = -(e.dot(&(from.inv_mass_w * e)) + inv_mu);
            d.rhs[0] = s.q[first] - e.dot(&(s.f(first + 1) * inv_mu - from.a_w));
            if let (true, Some(t)) = (row_to_port, to) {
                let e = s.e(n);
                d.diag[m - 1] = -(inv_mu + e.dot(&(t.inv_mass_w * e)));
                d.rhs[m - 1] = s.q[n] - e.dot(&(t.a_w - s.f(n) * inv_mu));
            }
        } else {
            // the end springs pull elements lo (by -f_from) and n (by f_to)
            let (f_from, f_to) = springs;
            d.rhs[0] -= inv_mu * s.e(lo).dot(&f_from);
            d.rhs[m - 1] -= inv_mu * s.e(hi).dot(&f_to);
        }
        exact::twisted(
            &d.diag[..m],
            &d.sup[..m],
            &d.rhs[..m],
            &mut d.scratch[..m],
            &mut d.tension[lo..=hi],
        );
        d.slack_links = 0;
        if lo == first {
            d.force_from += d.soa.e(first) * d.tension[first];
        }
        if row_to_port {
            d.force_to -= d.soa.e(n) * d.tension[n];
        }
        // a vanishing pivot (coincident nodes) shows as a non-finite tension
        let (sum, _) = sum_and_min(&d.tension[lo..=hi]);
        if !sum.is_finite() {
            let r = d.tension[lo..=hi]
                .iter()
                .position(|v| !v.is_finite())
                .unwrap_or(0);
            return Err(RhsError {
                message: format!(
                    "tether {}: the exact regulator's system is singular at link {}",
                    self.params.name,
                    r + lo
                ),
            });
        }
        Ok(())
    }

    /// The exact regulator for a rope (links cannot push): the rows are built for the
    /// regulated links, slack links carrying T = 0, and solved; links asked to push are dropped
    /// and the system solved again (an active set; each pass O(N), links only leave the set).
    fn rope(
        &mut self,
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        first: usize,
        constraint: bool,
        springs: (V3, V3),
    ) -> Result<(), RhsError> {
        let n = self.n;
        let (lo, hi) = match (constraint, to) {
            (false, _) => (first + 1, n.saturating_sub(1)),
            (true, Some(_)) => (first, n),
            (true, None) => (first, n - 1),
        };
        let inv_mu = self.inv_mu;
        self.data.slack_links = 0;
        if lo > hi {
            return Ok(());
        }
        let m = hi - lo + 1;
        let mut slack_count = 0;
        for k in lo..=hi {
            let r = k - lo;
            let (rhs, wk, wk1) = if k == lo || k == hi {
                self.exact_row(k, from, to, first, springs)
            } else {
                // between two elements, neither at a spring
                let (_, rhs) = interior_row(&self.data.soa, k, inv_mu);
                (rhs, inv_mu, inv_mu)
            };
            let d = &mut self.data;
            let e = d.soa.e(k);
            let lg = if k == first {
                d.lg_partial
            } else {
                self.l_link
            };
            let taut = d.len[k] >= lg * (1.0 - SLACK_BAND);
            d.active[k] = taut;
            if taut {
                d.diag[r] = -(wk + wk1);
                d.sub[r] = if k > lo {
                    inv_mu * e.dot(&d.soa.e(k - 1))
                } else {
                    0.0
                };
                d.sup[r] = if k < hi {
                    inv_mu * e.dot(&d.soa.e(k + 1))
                } else {
                    0.0
                };
                d.rhs[r] = rhs;
            } else {
                slack_count += 1;
                d.diag[r] = 1.0;
                d.sub[r] = 0.0;
                d.sup[r] = 0.0;
                d.rhs[r] = 0.0;
            }
        }
        let d = &mut self.data;
        for _pass in 0..=m {
            exact::thomas(
                &d.sub[..m],
                &d.diag[..m],
                &d.sup[..m],
                &d.rhs[..m],
                &mut d.scratch[..m],
                &mut d.x[..m],
            )
            .map_err(|r| RhsError {
                message: format!(
                    "tether {}: the exact regulator's system is singular at link {}",
                    self.params.name,
                    r + lo
                ),
            })?;
            let mut dropped = false;
            for r in 0..m {
                if d.x[r] < 0.0 && d.active[r + lo] {
                    d.active[r + lo] = false;
                    d.diag[r] = 1.0;
                    d.sub[r] = 0.0;
                    d.sup[r] = 0.0;
                    d.rhs[r] = 0.0;
                    if r + 1 < m {
                        d.sub[r + 1] = 0.0;
                    }
                    if r > 0 {
                        d.sup[r - 1] = 0.0;
                    }
                    slack_count += 1;
                    dropped = true;
                }
            }
            if !dropped {
                break;
            }
        }
        d.slack_links = slack_count;
        for k in lo..=hi {
            d.tension[k] = if d.active[k] {
                d.x[k - lo].max(0.0)
            } else {
                0.0
            };
        }
        if lo == first {
            d.force_from += d.soa.e(first) * d.tension[first];
        }
        if hi == n && to.is_some() {
            d.force_to -= d.soa.e(n) * d.tension[n];
        }
        Ok(())
    }

    /// The paper's axial regulator (eqs. 5-6): each element's axial force and velocity and each
    /// link's alpha (vectorised passes), then [`crate::aceam::axial::solve`]'s sums and the
    /// link forces by forward substitution (two passes of running sums).
    fn axial(&mut self, nodes: &Nodes, springs: (V3, V3), (inv_t0, inv_t1): (f64, f64)) {
        let (n, links, l_link, mu) = (self.n, self.links, self.l_link, self.mu);
        let first = nodes.first;
        // elements first+1..=n: tangent e_i (the free end's is e_{n-1})
        let last = if links > n { n } else { n - 1 };
        {
            let s = &mut self.data.soa;
            let r = first + 1..last + 1;
            let (yel, _) = nodes.y[STRIDE * first..STRIDE * last].as_chunks::<STRIDE>();
            axial_kernel(
                [&s.ex[r.clone()], &s.ey[r.clone()], &s.ez[r.clone()]],
                [&s.fx[r.clone()], &s.fy[r.clone()], &s.fz[r.clone()]],
                yel,
                &mut s.fa[r.clone()],
                &mut s.va[r],
            );
        }
        // the elements at the springs, and the free end
        for i in [first + 1, n] {
            let e = self.data.soa.e(if i < links { i } else { i - 1 });
            let f = self.known_force(i, first, springs);
            let (_, v) = nodes.at(i);
            let s = &mut self.data.soa;
            s.fa[i] = f.dot(&e);
            s.va[i] = v[0] * e.x + v[1] * e.y + v[2] * e.z;
        }
        let d = &mut self.data;
        let s = &mut d.soa;
        {
            // alpha of links first+1..n-1 (between released elements)
            let r = first + 1..n;
            let (va, vb) = (&s.va[r.clone()], &s.va[first + 2..n + 1]);
            let (len, q) = (&d.len[r.clone()], &mut s.q[r]);
            for k in 0..q.len().min(va.len()).min(vb.len()).min(len.len()) {
                q[k] = ((l_link - len[k]) * inv_t0 - (vb[k] - va[k])) * inv_t1;
            }
        }
        // a_d(i) = a_d(first + 1) + A_i, A_i the sum of the alphas before element i; the sum of
        // the force equations gives a_d(first + 1)
        let (mut a, mut sum_mu, mut sum_mu_a, mut sum_f) = (0.0, 0.0, 0.0, 0.0);
        for i in first + 1..=n {
            if i > first + 1 {
                a += s.q[i - 1];
            }
            sum_mu += mu;
            sum_mu_a += mu * a;
            sum_f += s.fa[i];
            s.va[i] = a;
        }
        let a0 = (sum_f - sum_mu_a) / sum_mu;
        let mut t = 0.0;
        for i in first + 1..n {
            t = t + mu * (s.va[i] + a0) - s.fa[i];
            d.tension[i] = t;
        }
        d.slack_links = 0;
    }

    /// Lumped masses on springs: every released link's unit vector, length and tension (the
    /// link at the drum with its given length), and the check for coincident nodes. The
    /// external forces wait for `accel_pass`, so that the drag's square root is not on the
    /// same chain as the link's.
    #[inline(always)]
    fn lms(
        &mut self,
        nodes: &Nodes,
        c: Coiling,
        stiffness: f64,
        damping: f64,
    ) -> Result<(), RhsError> {
        let (ks, cs) = (stiffness / self.l_link, damping / self.l_link);
        // without damping the links' rates are not needed: a third of the links pass
        if damping == 0.0 {
            self.lms_links(nodes, c, |lk: &Link, g| lms::spring_tension(ks, lk.l, g))
        } else {
            self.lms_links(nodes, c, |lk: &Link, g| {
                lms::tension(ks, cs, lk.l, lk.ld, g)
            })
        }
    }

    /// `lms` with `tension(link, given length)`.
    #[inline(always)]
    fn lms_links<T: Fn(&Link, f64) -> f64>(
        &mut self,
        nodes: &Nodes,
        c: Coiling,
        tension: T,
    ) -> Result<(), RhsError> {
        let (n, links, first, l_link) = (self.n, self.links, c.first, self.l_link);
        let d = &mut self.data;
        let s = &mut d.soa;
        let y = nodes.y;
        let el = |i: usize| {
            let s = &y[STRIDE * (i - 1)..STRIDE * i];
            (V3::new(s[0], s[1], s[2]), V3::new(s[3], s[4], s[5]))
        };
        let (p1, v1) = el(first + 1);
        let lk = link(&nodes.from.p_w, &nodes.from.v_w, &p1, &v1);
        let l0 = lk.l;
        let (e0, t0) = if first > 0 && !(l0 > 0.0 && l0.is_finite()) {
            // the element at the drum at the instant it is released
            (V3::zeros(), 0.0)
        } else {
            (lk.e, tension(&lk, c.partial))
        };
        s.set_e(first, &e0);
        d.len[first] = l0;
        d.tension[first] = t0;
        d.force_from += e0 * t0;
        let a = first + 1..n;
        let (yel, _) = y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        lms_links_kernel(
            &|lk: &Link| tension(lk, l_link),
            yel,
            [
                &mut s.ex[a.clone()],
                &mut s.ey[a.clone()],
                &mut s.ez[a.clone()],
            ],
            &mut d.tension[a.clone()],
            &mut d.len[a],
        );
        if let Some(t) = nodes.to {
            let (p, v) = el(n);
            let lk = link(&p, &v, &t.p_w, &t.v_w);
            let tn = tension(&lk, l_link);
            s.set_e(n, &lk.e);
            d.len[n] = lk.l;
            d.tension[n] = tn;
            d.force_to -= lk.e * tn;
        }
        let (rest, least) = sum_and_min(&d.len[first + 1..links]);
        d.length = l0 + rest;
        // the link at the drum may have no length; every other link must have one
        if !(rest.is_finite() && least > 0.0 && (first > 0 || (l0 > 0.0 && l0.is_finite()))) {
            return Err(self.bad_link(first, "its two nodes coincide"));
        }
        Ok(())
    }

    /// Vectorised pass over the released elements: acceleration from the external force and
    /// the tensions of the element's two links, and the velocity, into dydt. The regulators
    /// have the external forces already; LMS computes them here, its links being known.
    #[inline(always)]
    fn accel_pass<E: Fn(&V3, &V3, &V3) -> V3>(
        &self,
        ext: &E,
        y: &[f64],
        first: usize,
        dydt: &mut [f64],
    ) {
        if !matches!(self.params.model, InternalModel::LumpedMass { .. }) {
            return self.accel_known(y, first, dydt);
        }
        let (n, links, inv_mu) = (self.n, self.links, self.inv_mu);
        let d = &self.data;
        let s = &d.soa;
        // elements with both links; a free end after
        let last = links.min(n + 1) - 1;
        let (a, b) = (first + 1..last + 1, first..last);
        let (yel, _) = y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        let (del, _) = dydt[STRIDE * first..STRIDE * n].as_chunks_mut::<STRIDE>();
        let m = last - first;
        lms_accel_kernel(
            ext,
            inv_mu,
            [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
            &d.tension[a],
            [&s.ex[b.clone()], &s.ey[b.clone()], &s.ez[b.clone()]],
            &d.tension[b],
            &yel[..m],
            &mut del[..m],
        );
        if last < n {
            let st = &yel[n - 1 - first];
            let g = s.e(n - 1);
            let (p, v) = (V3::new(st[0], st[1], st[2]), V3::new(st[3], st[4], st[5]));
            let f = (ext(&p, &v, &g) - g * d.tension[n - 1]) * inv_mu;
            del[n - 1 - first] = [st[3], st[4], st[5], f.x, f.y, f.z];
        }
    }

    /// `accel_pass` for the regulators, whose external forces are known: one copy for every
    /// medium, out of line (inlined into each, it took about 5 more instructions per element).
    #[inline(never)]
    fn accel_known(&self, y: &[f64], first: usize, dydt: &mut [f64]) {
        let (n, links, inv_mu) = (self.n, self.links, self.inv_mu);
        let d = &self.data;
        let s = &d.soa;
        let last = links.min(n + 1) - 1;
        let (a, b) = (first + 1..last + 1, first..last);
        let (yel, _) = y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        let (del, _) = dydt[STRIDE * first..STRIDE * n].as_chunks_mut::<STRIDE>();
        let m = last - first;
        accel_kernel(
            inv_mu,
            [&s.fx[a.clone()], &s.fy[a.clone()], &s.fz[a.clone()]],
            [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
            &d.tension[a],
            [&s.ex[b.clone()], &s.ey[b.clone()], &s.ez[b.clone()]],
            &d.tension[b],
            &yel[..m],
            &mut del[..m],
        );
        if last < n {
            let f = (s.f(n) - s.e(n - 1) * d.tension[n - 1]) * inv_mu;
            let st = &yel[n - 1 - first];
            del[n - 1 - first] = [st[3], st[4], st[5], f.x, f.y, f.z];
        }
    }

    /// Largest relative error |l - l_g| / l_g over the links held by the regulator (or, for
    /// LMS, over all released links) in the last evaluation.
    fn link_error(&self, first: usize) -> f64 {
        let d = &self.data;
        let (lo, hi) = match self.params.model {
            InternalModel::Aceam {
                ends: Ends::Spring { .. },
                ..
            } => (first + 1, self.n.saturating_sub(1)),
            // every link is held (constraint ends) or a spring (LMS); on a winch, the partly
            // coiled link's relative error is meaningless as its given length goes to zero
            _ if self.params.winch.is_some() => (first + 1, self.links - 1),
            _ => (first, self.links - 1),
        };
        (lo..=hi.min(self.links - 1))
            .filter(|&k| k < self.links)
            .map(|k| {
                let lg = self.given(k);
                ((d.len[k] - lg) / lg).abs()
            })
            .fold(0.0, f64::max)
    }
}

// The vectorised loops, as functions of separate slices: the compiler then knows that no two
// of them overlap (no run-time overlap checks before each loop).

/// The links between consecutive elements of `yel` (one fewer than the elements): unit
/// vectors, lengths and `extra(link)`. The external forces are a pass of their own
/// (`drag_kernel`), so that the drag's square root does not wait on the link's.
#[inline(always)]
fn links_kernel<X: Fn(&Link) -> f64>(
    extra: &X,
    yel: &[[f64; STRIDE]],
    [ex, ey, ez]: [&mut [f64]; 3],
    out: &mut [f64],
    len: &mut [f64],
) {
    let m = len.len();
    let (yel, ex, ey, ez) = (&yel[..m + 1], &mut ex[..m], &mut ey[..m], &mut ez[..m]);
    let out = &mut out[..m];
    for k in 0..m {
        let (a, b) = (&yel[k], &yel[k + 1]);
        let lk = link(
            &V3::new(a[0], a[1], a[2]),
            &V3::new(a[3], a[4], a[5]),
            &V3::new(b[0], b[1], b[2]),
            &V3::new(b[3], b[4], b[5]),
        );
        (ex[k], ey[k], ez[k]) = (lk.e.x, lk.e.y, lk.e.z);
        len[k] = lk.l;
        out[k] = extra(&lk);
    }
}

/// The external force `ext(p, v, e)` on elements (states `yel`) with tangent `e`.
#[inline(always)]
fn drag_kernel<E: Fn(&V3, &V3, &V3) -> V3>(
    ext: &E,
    [ex, ey, ez]: [&[f64]; 3],
    yel: &[[f64; STRIDE]],
    [fx, fy, fz]: [&mut [f64]; 3],
) {
    let m = yel.len();
    let (ex, ey, ez, fx, fy, fz) = (
        &ex[..m],
        &ey[..m],
        &ez[..m],
        &mut fx[..m],
        &mut fy[..m],
        &mut fz[..m],
    );
    for k in 0..m {
        let st = &yel[k];
        let (p, v) = (V3::new(st[0], st[1], st[2]), V3::new(st[3], st[4], st[5]));
        let f = ext(&p, &v, &V3::new(ex[k], ey[k], ez[k]));
        (fx[k], fy[k], fz[k]) = (f.x, f.y, f.z);
    }
}

/// The interior rows of the exact regulator's system: link k's unit vector `e` and the next
/// one's `g`, the external forces `f` on node k and `h` on node k + 1, and q_k.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rows_kernel(
    inv_mu: f64,
    [ex, ey, ez]: [&[f64]; 3],
    [gx, gy, gz]: [&[f64]; 3],
    [fx, fy, fz]: [&[f64]; 3],
    [hx, hy, hz]: [&[f64]; 3],
    q: &[f64],
    diag: &mut [f64],
    off: &mut [f64],
    rhs: &mut [f64],
) {
    let m = q.len();
    let (ex, ey, ez, gx, gy, gz) = (&ex[..m], &ey[..m], &ez[..m], &gx[..m], &gy[..m], &gz[..m]);
    let (fx, fy, fz, hx, hy, hz) = (&fx[..m], &fy[..m], &fz[..m], &hx[..m], &hy[..m], &hz[..m]);
    let (diag, off, rhs) = (&mut diag[..m], &mut off[..m], &mut rhs[..m]);
    let interior = -(inv_mu + inv_mu);
    for r in 0..m {
        let e = V3::new(ex[r], ey[r], ez[r]);
        let db = V3::new(hx[r], hy[r], hz[r]) * inv_mu - V3::new(fx[r], fy[r], fz[r]) * inv_mu;
        diag[r] = interior;
        off[r] = inv_mu * e.dot(&V3::new(gx[r], gy[r], gz[r]));
        rhs[r] = q[r] - e.dot(&db);
    }
}

/// Row k of the exact regulator's system between two elements: the diagonal -(w_k + w_{k+1})
/// and the right-hand side q_k - e_k . (b_{k+1} - b_k), b = f / mu, w = 1 / mu.
#[inline(always)]
fn interior_row(s: &Soa, k: usize, inv_mu: f64) -> (f64, f64) {
    let db = s.f(k + 1) * inv_mu - s.f(k) * inv_mu;
    (-(inv_mu + inv_mu), s.q[k] - s.e(k).dot(&db))
}

/// The axial regulator's axial forces and velocities of elements (states `yel`) with tangent
/// `e`.
#[inline(always)]
fn axial_kernel(
    [ex, ey, ez]: [&[f64]; 3],
    [fx, fy, fz]: [&[f64]; 3],
    yel: &[[f64; STRIDE]],
    fa: &mut [f64],
    va: &mut [f64],
) {
    let m = fa.len();
    let (ex, ey, ez, fx, fy, fz) = (&ex[..m], &ey[..m], &ez[..m], &fx[..m], &fy[..m], &fz[..m]);
    let (yel, va) = (&yel[..m], &mut va[..m]);
    for j in 0..m {
        let e = V3::new(ex[j], ey[j], ez[j]);
        fa[j] = V3::new(fx[j], fy[j], fz[j]).dot(&e);
        let v = &yel[j];
        va[j] = v[3] * e.x + v[4] * e.y + v[5] * e.z;
    }
}

/// Accelerations of elements from their external forces `f` and the tensions `t` along `e`
/// (their own link) and `u` along `g` (the link before), and velocities, into the state
/// derivative.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn accel_kernel(
    inv_mu: f64,
    [fx, fy, fz]: [&[f64]; 3],
    [ex, ey, ez]: [&[f64]; 3],
    t: &[f64],
    [gx, gy, gz]: [&[f64]; 3],
    u: &[f64],
    yel: &[[f64; STRIDE]],
    del: &mut [[f64; STRIDE]],
) {
    let m = yel.len();
    let (fx, fy, fz, ex, ey, ez) = (&fx[..m], &fy[..m], &fz[..m], &ex[..m], &ey[..m], &ez[..m]);
    let (gx, gy, gz, t, u, del) = (
        &gx[..m],
        &gy[..m],
        &gz[..m],
        &t[..m],
        &u[..m],
        &mut del[..m],
    );
    for k in 0..m {
        let f = V3::new(fx[k], fy[k], fz[k]) + V3::new(ex[k], ey[k], ez[k]) * t[k]
            - V3::new(gx[k], gy[k], gz[k]) * u[k];
        let a = f * inv_mu;
        let st = &yel[k];
        del[k] = [st[3], st[4], st[5], a.x, a.y, a.z];
    }
}

/// LMS links between consecutive elements of `yel` (one fewer than the elements): unit
/// vectors, lengths and `tension(link)`.
#[inline(always)]
fn lms_links_kernel<X: Fn(&Link) -> f64>(
    tension: &X,
    yel: &[[f64; STRIDE]],
    [ex, ey, ez]: [&mut [f64]; 3],
    t: &mut [f64],
    len: &mut [f64],
) {
    let m = len.len();
    let (yel, ex, ey, ez, t) = (
        &yel[..m + 1],
        &mut ex[..m],
        &mut ey[..m],
        &mut ez[..m],
        &mut t[..m],
    );
    for k in 0..m {
        let (a, b) = (&yel[k], &yel[k + 1]);
        let lk = link(
            &V3::new(a[0], a[1], a[2]),
            &V3::new(a[3], a[4], a[5]),
            &V3::new(b[0], b[1], b[2]),
            &V3::new(b[3], b[4], b[5]),
        );
        (ex[k], ey[k], ez[k]) = (lk.e.x, lk.e.y, lk.e.z);
        len[k] = lk.l;
        t[k] = tension(&lk);
    }
}

/// LMS accelerations of elements (states `yel`) from their external forces `ext(p, v, e)`
/// and the tensions `t` along `e` (their own link) and `u` along `g` (the link before), and
/// velocities, into the state derivative.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn lms_accel_kernel<E: Fn(&V3, &V3, &V3) -> V3>(
    ext: &E,
    inv_mu: f64,
    [ex, ey, ez]: [&[f64]; 3],
    t: &[f64],
    [gx, gy, gz]: [&[f64]; 3],
    u: &[f64],
    yel: &[[f64; STRIDE]],
    del: &mut [[f64; STRIDE]],
) {
    let m = yel.len();
    let (ex, ey, ez, gx, gy, gz) = (&ex[..m], &ey[..m], &ez[..m], &gx[..m], &gy[..m], &gz[..m]);
    let (t, u, del) = (&t[..m], &u[..m], &mut del[..m]);
    for k in 0..m {
        let st = &yel[k];
        let (p, v) = (V3::new(st[0], st[1], st[2]), V3::new(st[3], st[4], st[5]));
        let e = V3::new(ex[k], ey[k], ez[k]);
        let f = ext(&p, &v, &e) + e * t[k] - V3::new(gx[k], gy[k], gz[k]) * u[k];
        let a = f * inv_mu;
        del[k] = [st[3], st[4], st[5], a.x, a.y, a.z];
    }
}

impl Component for Tether {
    fn name(&self) -> &str {
        &self.params.name
    }

    fn role(&self) -> Role {
        Role::Edge
    }

    fn state_len(&self) -> usize {
        STRIDE * self.n
    }

    fn initial_state(&self, y: &mut [f64]) {
        for i in 0..self.n {
            let p = self.params.initial_positions[i];
            let v = self
                .params
                .initial_velocities
                .get(i)
                .copied()
                .unwrap_or_else(Vector3::zeros);
            y[STRIDE * i..STRIDE * (i + 1)].copy_from_slice(&[p.x, p.y, p.z, v.x, v.y, v.z]);
        }
    }

    fn kinematic_mask(&self, mask: &mut [bool]) {
        for (i, m) in mask.iter_mut().enumerate() {
            *m = i % STRIDE < 3;
        }
    }

    fn describe(&self, index: usize) -> String {
        const NAMES: [&str; 6] = ["x", "y", "z", "vx", "vy", "vz"];
        // numbered from the scene's `from` end
        let i = index / STRIDE;
        let element = if self.flipped { self.n - i } else { i + 1 };
        format!(
            "tether {}, element {element}, {}",
            self.params.name,
            NAMES[index % STRIDE]
        )
    }

    fn ports(&self) -> Vec<PortId> {
        std::iter::once(self.params.from).chain(self.to).collect()
    }

    fn force_depends_on_acceleration(&self, port: PortId) -> bool {
        // a regulated end link's tension follows from the acceleration its port is given
        matches!(
            self.params.model,
            InternalModel::Aceam {
                ends: Ends::Constraint,
                ..
            }
        ) && self.ports().contains(&port)
    }

    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        // LMS couples each element to its neighbours only. In the interleaved layout the
        // acceleration rows of element i (6i + 3 .. 6i + 5) reach the position of i - 1 (from
        // column 6i - 6: 11 below the diagonal) and that of i + 1 (to 6i + 8: 5 above); only
        // axial damping reaches the neighbours' velocities (to 6i + 11: 8 above). Declaring
        // the damped band for an undamped tether would cost 3 needless evaluations of the 17
        // per Jacobian. A regulator's solve couples every element: dense.
        match self.params.model {
            InternalModel::LumpedMass { damping, .. } if damping > 0.0 => {
                Some((2 * STRIDE - 1, STRIDE + 2))
            }
            InternalModel::LumpedMass { .. } => Some((2 * STRIDE - 1, STRIDE - 1)),
            InternalModel::Aceam { .. } => None,
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        match &self.params.winch {
            Some(w) => w.breakpoints(
                self.l_link,
                self.params.length - w.initial_length().unwrap_or(self.params.length),
            ),
            None => Vec::new(),
        }
    }

    fn derivative(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &mut Ports,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        let c = self.coiling(t);
        let first = c.first;
        let paid_out = self.paid_out(t);
        let feed = self.feed_forward(t, paid_out, first);
        let d = &mut self.data;
        d.first = first;
        d.paid_out = paid_out;
        d.lg_feed = feed;
        d.force_from = Vector3::zeros();
        d.force_to = Vector3::zeros();
        d.lg_first = first;
        d.lg_partial = c.partial;
        self.clear_coiled(first);
        // borrowed, not copied: at N = 10 the copies are a measurable part of the call
        let from = ports.kin(self.params.from);
        let to = self.to.map(|id| ports.kin(id));
        let (weight, dc) = (self.net_weight, self.drag);
        // one copy of the passes per medium, so that the element loops test nothing about it
        match &env.water {
            _ if self.contact.is_some() => {
                let contact = self.contact.clone().expect("contact is set");
                let wet = self.wet;
                let ext = move |p: &V3, v: &V3, i: &V3| {
                    let drag = if wet {
                        drag::force(&dc, i, &(v - env.current_at(p)))
                    } else {
                        V3::zeros()
                    };
                    weight + drag + contact.force(p, v, i)
                };
                self.rhs(ext, y, from, to, c, dydt)?
            }
            _ if !self.wet => self.rhs(|_: &V3, _: &V3, _: &V3| weight, y, from, to, c, dydt)?,
            Some(w) if w.current.is_uniform() => {
                let vc = w.current.velocity_at(&Vector3::zeros());
                let ext = move |_: &V3, v: &V3, i: &V3| weight + drag::force(&dc, i, &(v - vc));
                self.rhs(ext, y, from, to, c, dydt)?
            }
            _ => {
                let ext =
                    |p: &V3, v: &V3, i: &V3| weight + drag::force(&dc, i, &(v - env.current_at(p)));
                self.rhs(ext, y, from, to, c, dydt)?
            }
        }
        let d = &mut self.data;
        if first > 0 {
            // Coiled elements follow places laid out behind the drum along the drum link, at
            // their arc length on the tether, moving with the pay-out rate, so that a released
            // element leaves the drum where and as fast as the drum pays out. The places are
            // shifted out by the drum link's stretch (its length beyond its given length, never
            // negative), so that a released element joins its neighbour at one link length when
            // the tether is taut, and piles up at the drum when it is paid out faster than the
            // tether moves away (a slack drum link has no stretch).
            let coiled = self.params.length - d.paid_out;
            let rate = self.params.winch.as_ref().map_or(0.0, |w| w.rate(t));
            let e = d.soa.e(first);
            let stretch = (d.len[first] - c.partial).max(0.0);
            let v_target = from.v_w + e * rate;
            for i in 1..=first {
                let s = STRIDE * (i - 1);
                let p_target = from.p_w + e * (i as f64 * self.l_link - coiled + stretch);
                for a in 0..3 {
                    dydt[s + a] = v_target[a] + (p_target[a] - y[s + a]) / COILED_TRACKING;
                    dydt[s + 3 + a] = from.a_w[a] + (v_target[a] - y[s + 3 + a]) / COILED_TRACKING;
                }
            }
        }
        ports.add_force(self.params.from, d.force_from);
        if let Some(to) = self.to {
            ports.add_force(to, d.force_to);
        }
        Ok(())
    }

    fn columns(&self) -> Vec<String> {
        [
            "tension_from",
            "tension_to",
            "force_from_x",
            "force_from_y",
            "force_from_z",
            "force_to_x",
            "force_to_y",
            "force_to_z",
            "length",
            "paid_out",
            "length_error",
            "max_link_error",
            "slack_links",
            "released_elements",
        ]
        .iter()
        .chain(if self.contact.is_some() {
            crate::contact::COLUMNS.iter()
        } else {
            [].iter()
        })
        .map(|s| s.to_string())
        .collect()
    }

    fn outputs(&self, _t: f64, y: &[f64], out: &mut [f64]) {
        let d = &self.data;
        let (ff, ft) = self.swap_back(d.force_from, d.force_to);
        let vals = [
            ff.norm(),
            ft.norm(),
            ff.x,
            ff.y,
            ff.z,
            ft.x,
            ft.y,
            ft.z,
            d.length,
            d.paid_out,
            (d.length - d.paid_out) / d.paid_out,
            self.link_error(d.first),
            d.slack_links as f64,
            (self.n - d.first) as f64,
        ];
        out[..vals.len()].copy_from_slice(&vals);
        if let Some(c) = &self.contact {
            out[vals.len()..].copy_from_slice(&self.contact_outputs(c, y));
        }
    }

    fn accepted_step(&mut self, t: f64, y: &[f64], ports: &Ports) {
        let c = self.coiling(t);
        let from = ports.kin(self.params.from).p_w;
        let to = self.to.map(|id| ports.kin(id).p_w);
        // node k: the `from` port (or, for coiled elements, the drum in slot `first`), the
        // elements, the `to` port
        let node = |k: usize| {
            if k == c.first {
                from
            } else if k <= self.n {
                let s = &y[STRIDE * (k - 1)..STRIDE * k - 3];
                Vector3::new(s[0], s[1], s[2])
            } else {
                to.unwrap_or(from)
            }
        };
        let mut total = 0.0;
        for k in c.first..self.links {
            let l = (node(k + 1) - node(k)).norm();
            self.data.len[k] = l;
            total += l;
        }
        self.data.lg_first = c.first;
        self.data.lg_partial = c.partial;
        let released = self.paid_out(t);
        let err = ((total - released) / released).abs();
        let link_err = self.link_error(c.first);
        let d = &mut self.data;
        d.max_abs_length_error = d.max_abs_length_error.max(err);
        d.max_link_error = d.max_link_error.max(link_err);
        d.max_tension_from = d.max_tension_from.max(d.force_from.norm());
        d.max_tension_to = d.max_tension_to.max(d.force_to.norm());
        d.max_slack_links = d.max_slack_links.max(d.slack_links);
    }

    fn summary(&self) -> Vec<(String, f64)> {
        let d = &self.data;
        let (tf, tt) = self.swap_back(d.max_tension_from, d.max_tension_to);
        vec![
            ("max_abs_length_error".into(), d.max_abs_length_error),
            ("max_tension_from".into(), tf),
            ("max_tension_to".into(), tt),
            ("max_link_error".into(), d.max_link_error),
            ("max_slack_links".into(), d.max_slack_links as f64),
        ]
    }

    fn shape(&self, t: f64, y: &[f64], ports: &Ports, out: &mut Vec<(Vector3<f64>, bool)>) {
        let first = self.coiling(t).first;
        let start = out.len();
        out.push((ports.kin(self.params.from).p_w, true));
        for i in 0..self.n {
            let s = &y[STRIDE * i..STRIDE * i + 3];
            out.push((Vector3::new(s[0], s[1], s[2]), i >= first));
        }
        if let Some(to) = self.to {
            out.push((ports.kin(to).p_w, true));
        }
        if self.flipped {
            // listed from the scene's `from` end
            out[start..].reverse();
        }
    }
}
