//! The tether's data: the buffers one right-hand-side evaluation works in (allocated once, at
//! build), the nodes it reads, and one link's kinematics.

use nalgebra::Vector3;
use undertow_core::PortKinematics;

use super::{STRIDE, V3};

/// The per-link and per-element values of one evaluation, one array per component (structure
/// of arrays), so that the loops over the elements handle two elements per SSE2 instruction.
/// Every array has n + 2 entries, indexed by link or element number (link k joins nodes k and
/// k + 1; node 0 is the `from` port, or for a winch node `first` the drum; element i is node i;
/// node n + 1 the `to` port).
#[derive(Clone)]
pub(super) struct Soa {
    /// link unit vectors, world frame (entry n stays zero for a free end: no link n)
    pub ex: Vec<f64>,
    pub ey: Vec<f64>,
    pub ez: Vec<f64>,
    /// external force \[N\] on each element: gravity, buoyancy, drag
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub fz: Vec<f64>,
    /// per link: the exact regulator's alpha - centripetal term [m/s^2], or the axial
    /// regulator's alpha [m/s^2] (LMS tensions go straight into the tensions)
    pub q: Vec<f64>,
    /// per element, the axial regulator's: the axial force \[N\]; the axial velocity [m/s], then
    /// the sum of the alphas of the links before the element [m/s^2]
    pub fa: Vec<f64>,
    pub va: Vec<f64>,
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
    pub fn e(&self, k: usize) -> V3 {
        V3::new(self.ex[k], self.ey[k], self.ez[k])
    }

    #[inline(always)]
    pub fn f(&self, i: usize) -> V3 {
        V3::new(self.fx[i], self.fy[i], self.fz[i])
    }

    #[inline(always)]
    pub fn set_e(&mut self, k: usize, e: &V3) {
        (self.ex[k], self.ey[k], self.ez[k]) = (e.x, e.y, e.z);
    }

    #[inline(always)]
    pub fn set_f(&mut self, i: usize, f: &V3) {
        (self.fx[i], self.fy[i], self.fz[i]) = (f.x, f.y, f.z);
    }
}

/// The nodes of one evaluation: the `from` port (for a winch, the drum in node `first`), the
/// elements from the state, the `to` port in node n + 1.
#[derive(Clone, Copy)]
pub(super) struct Nodes<'a> {
    pub y: &'a [f64],
    pub from: &'a PortKinematics,
    pub to: Option<&'a PortKinematics>,
    pub first: usize,
    pub n: usize,
}

impl Nodes<'_> {
    /// Position \[m\] and velocity [m/s] of node i, world frame.
    #[inline(always)]
    pub fn at(&self, i: usize) -> (V3, V3) {
        if i == self.first {
            (self.from.p_w, self.from.v_w)
        } else if i <= self.n {
            element(self.y, i)
        } else {
            self.to
                .map_or((V3::zeros(), V3::zeros()), |t| (t.p_w, t.v_w))
        }
    }
}

/// Position \[m\] and velocity [m/s] of element i (1-based) in the state `y`.
#[inline(always)]
pub(super) fn element(y: &[f64], i: usize) -> (V3, V3) {
    state(&y[STRIDE * (i - 1)..STRIDE * i])
}

/// Position and velocity of one element's state block.
#[inline(always)]
pub(super) fn state(s: &[f64]) -> (V3, V3) {
    (V3::new(s[0], s[1], s[2]), V3::new(s[3], s[4], s[5]))
}

/// Per-evaluation buffers and running statistics; link arrays have one entry per link.
#[derive(Clone)]
pub(super) struct Data {
    pub soa: Soa,
    pub len: Vec<f64>,
    pub tension: Vec<f64>,
    /// the given length of link `lg_first` is `lg_partial`, of every other link l_link
    pub lg_first: usize,
    pub lg_partial: f64,
    /// the exact regulator's feed-forward for link `lg_first` with constraint ends, l_g' / T1 +
    /// l_g'' [m/s^2] (zero without a winch, or while the winch holds still)
    pub lg_feed: f64,
    // the exact regulator's solve: rows (diagonal, coupling with the next row, right-hand
    // side), the Thomas coefficients and the solution; the rope's active set
    pub active: Vec<bool>,
    pub sub: Vec<f64>,
    pub diag: Vec<f64>,
    pub sup: Vec<f64>,
    pub rhs: Vec<f64>,
    pub scratch: Vec<f64>,
    pub x: Vec<f64>,
    pub force_from: Vector3<f64>,
    pub force_to: Vector3<f64>,
    /// whether some element is not wholly under the free surface in this evaluation; then
    /// each element's inverse masses across and along it [1/kg], by element number
    pub surface: bool,
    pub wn: Vec<f64>,
    pub wa: Vec<f64>,
    pub first: usize,
    pub paid_out: f64,
    /// the released links' total length \[m\] and the shortest of them but the one at the drum
    /// (or root), of the last links pass
    pub length: f64,
    pub least: f64,
    pub slack_links: usize,
    pub max_abs_length_error: f64,
    pub max_link_error: f64,
    pub max_tension_from: f64,
    pub max_tension_to: f64,
    pub max_slack_links: usize,
    /// the smallest link tension over accepted steps \[N\] (negative: a rod pushing), the link
    /// and the time \[s\] where it was
    pub min_tension: f64,
    pub min_tension_link: usize,
    pub min_tension_t: f64,
    /// the regulated tensions are kept as they are, not solved (the augmented Jacobian's
    /// evaluations at frozen tensions)
    pub frozen: bool,
    /// augmented Jacobians written with A and C in closed form, and by forward differences
    pub jacobians_analytic: u64,
    pub jacobians_differenced: u64,
}

impl Data {
    pub fn new(n: usize, links: usize, l_link: f64) -> Self {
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
            surface: false,
            wn: vec![0.0; n + 2],
            wa: vec![0.0; n + 2],
            first: 0,
            paid_out: 0.0,
            length: 0.0,
            least: 0.0,
            slack_links: 0,
            max_abs_length_error: 0.0,
            max_link_error: 0.0,
            max_tension_from: 0.0,
            max_tension_to: 0.0,
            max_slack_links: 0,
            min_tension: f64::INFINITY,
            min_tension_link: 0,
            min_tension_t: 0.0,
            frozen: false,
            jacobians_analytic: 0,
            jacobians_differenced: 0,
        }
    }
}

/// One link's kinematics: from node (pk, vk) to node (pn, vn).
#[derive(Clone, Copy)]
pub(super) struct Link {
    /// unit vector from node k to node k + 1
    pub e: V3,
    /// length \[m\]
    pub l: f64,
    /// rate of change of the length [m/s]
    pub ld: f64,
    /// centripetal term (|dv|^2 - ld^2) / l [m/s^2] of the exact link kinematics
    pub cen: f64,
}

#[inline(always)]
pub(super) fn link(pk: &V3, vk: &V3, pn: &V3, vn: &V3) -> Link {
    let dp = pn - pk;
    let l = dp.norm();
    let inv = 1.0 / l;
    let e = dp * inv;
    let dv = vn - vk;
    let ld = e.dot(&dv);
    let cen = (dv.norm_squared() - ld * ld) * inv;
    Link { e, l, ld, cen }
}

/// Sum and smallest of the lengths, with four running sums so that the additions do not wait
/// on each other.
pub(super) fn sum_and_min(len: &[f64]) -> (f64, f64) {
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
