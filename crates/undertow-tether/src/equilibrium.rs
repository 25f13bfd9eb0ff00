//! The static shape of a tether: where its elements rest under weight, buoyancy and the drag of
//! the current on still elements, between its end positions (docs/model.md, "Static
//! equilibrium").
//!
//! Unknowns: the element positions p_1..p_N and the link tensions T_k, ordered
//! (T_0, p_1, T_1, p_2, ..., p_N, T_N) (no T_N for a free end). Equations, in the same order:
//! one per link, its law at rest, and three per element, its force balance
//!
//! T_i e_i - T_{i-1} e_{i-1} + w + D(e_i, -u(p_i)) = 0,
//!
//! with e_k the unit vector of link k, w the element's weight less buoyancy, D the drag of
//! [`crate::drag::force`] on the element's own link (a free end's: the link before it) and u the
//! current. A link the ACEAM regulator holds has its given length l_k = l_link; a spring link
//! (LMS, or ACEAM's end springs) carries T_k = k (l_k - l_link) / l_link, so an LMS line comes
//! out prestressed. Every equation involves only neighbouring unknowns: the Jacobian is a band
//! of 6 sub- and 6 super-diagonals, found by central differences in 13 colour groups and
//! factored by the band LU, so each Newton step is O(N). Steps are damped by backtracking on
//! the squared residual. Converged below [`TOLERANCE`], or, where no step lowers the residual
//! any more, within [`FLOOR_FACTOR`] times its round-off floor, which grows as N^2 (on paper
//! 5.1's line it passes the fixed tolerance near N = 500).
//!
//! On a seabed or against obstacles the external force adds the contact law's normal reaction
//! at rest, k_b A delta along the surface normal (the same law the run uses, at zero velocity:
//! no damping and no friction, so the static shape is the frictionless one; friction at rest
//! is indeterminate without the history of how the line was laid). Where Newton from the
//! sagging parabola stalls there, it starts once more from the line laid along the seabed and
//! rising to the upper mount (`grounded_guess`).

use nalgebra::Vector3;
use undertow_core::{BandMatrix, Env};
use undertow_ocean::{ContactLaw, ContactPoint, Terrain};
use undertow_ode::BandLu;

use crate::drag::{self, DragConstants};
use crate::params::{Ends, FarEnd, InternalModel, Slack, TetherParams};
use crate::shape::ShapeError;
use crate::tether::surface::Hydro;

type V3 = Vector3<f64>;

/// Newton iterations allowed before the solve gives up.
pub const MAX_ITERATIONS: usize = 100;

/// Converged when every scaled residual is below this: force balances relative to the largest
/// external force on an element, link laws relative to l_link.
pub const TOLERANCE: f64 = 1e-11;

/// A solve whose line search stalls below this scaled residual has converged as far as round-off
/// lets it (it happens on stiff contact).
pub const STALL_TOLERANCE: f64 = 1e-9;

/// A solve whose line search stalls has also converged where every scaled residual is within
/// this many times its round-off floor u (|J| |x|)_i (u = 2^-53, J the Jacobian, x the
/// unknowns): what rounding the exact solution to floating point alone leaves in that row. The
/// floor grows as N^2 (the tensions relative to an element's force times the coordinates
/// relative to a link's length); measured on paper 5.1 (docs/model.md, "Static equilibrium"),
/// Newton stops at 1.5-2.9 times it and one-ulp changes of the positions move the residual by
/// 1.6-3.1 times it.
pub const FLOOR_FACTOR: f64 = 8.0;

/// Half-width of the Jacobian's band.
const BAND: usize = 6;

/// Why [`equilibrium`] found no static shape: the tether's set-up, or the Newton solve (at which
/// iteration, with what residual).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// A winch starts with part of the tether on its drum.
    #[error(
        "Equilibrium needs the whole tether released, but the winch starts with {released} m of \
         {length} m released: lay a partly coiled tether out with Straight or Polyline"
    )]
    PartlyCoiled {
        /// The length released at the start \[m\].
        released: f64,
        /// The tether's length \[m\].
        length: f64,
    },
    /// The end positions given do not match the tether's ends (a far end on a port needs its
    /// position, a free one none), or the tether has no elements.
    #[error("Equilibrium: the end positions do not match the tether's ends")]
    Ends,
    /// The two mounts are at one place.
    #[error("Equilibrium: the two mounts coincide at t = 0")]
    MountsCoincide,
    /// The first guess could not be laid along its parabola.
    #[error(transparent)]
    FirstGuess(#[from] ShapeError),
    /// Nothing pulls on the elements.
    #[error(
        "Equilibrium: no force acts on the elements (neutrally buoyant, no current): the static \
         shape is not unique; lay the tether out with Straight or Polyline"
    )]
    NoForce,
    /// Newton used up its iterations ([`MAX_ITERATIONS`]).
    #[error(
        "Equilibrium: Newton did not converge in {MAX_ITERATIONS} iterations: largest scaled \
         residual {residual:.3e} (tolerance {TOLERANCE:.0e})"
    )]
    NotConverged {
        /// The largest scaled residual left.
        residual: f64,
    },
    /// The Newton matrix was singular.
    #[error(
        "Equilibrium: the static equations are singular at iteration {iteration} (unknown \
         {unknown}, {}), largest scaled residual {residual:.3e}",
        describe(*unknown)
    )]
    Singular {
        /// The Newton iteration (from 1).
        iteration: usize,
        /// The unknown of the zero pivot (in the module's ordering).
        unknown: usize,
        /// The largest scaled residual then.
        residual: f64,
    },
    /// No step along the Newton direction lowered the residual, and it is above its round-off
    /// floor ([`FLOOR_FACTOR`]).
    #[error(
        "Equilibrium: Newton stalled at iteration {iteration}: no step along the Newton \
         direction lowers the largest scaled residual {residual:.3e} (tolerance \
         {TOLERANCE:.0e}; {excess:.3e} times what {FLOOR_FACTOR} times its round-off floor \
         allows); the mounts may be farther apart than the tether can reach"
    )]
    Stalled {
        /// The Newton iteration (from 1).
        iteration: usize,
        /// The largest scaled residual.
        residual: f64,
        /// The largest ratio of a scaled residual to its allowance, the larger of
        /// [`TOLERANCE`] and [`FLOOR_FACTOR`] times its round-off floor (above 1).
        excess: f64,
    },
    /// The shape found needs a link that cannot push to push.
    #[error(
        "Equilibrium: link {link} would have to push ({tension:.6e} N) to hold the static \
         shape, which a rope or a spring link cannot"
    )]
    Pushes {
        /// The link (from 0 at the `from` end).
        link: usize,
        /// Its tension \[N\] (negative).
        tension: f64,
    },
}

/// How a link behaves at rest.
#[derive(Debug, Clone, Copy)]
enum Law {
    /// held at its given length by the regulator
    Rigid,
    /// a spring of `ks` [N/m] that cannot push
    Spring(f64),
}

struct Problem<'a> {
    n: usize,
    links: usize,
    l_link: f64,
    from: V3,
    to: Option<V3>,
    weight: V3,
    drag: DragConstants,
    env: &'a Env,
    /// the terrain and each element's contact point, where the scene has a terrain
    contact: Option<(&'a Terrain, ContactPoint)>,
    laws: Vec<Law>,
    /// the free surface (still, at z = 0) and the constants of an element's load by its
    /// submerged part; `None`: the water fills all space, or there is no water
    surface: Option<Hydro>,
    /// force scale \[N\]
    f_scale: f64,
    /// per link, the unit vector and length of the last residual
    e: Vec<V3>,
    len: Vec<f64>,
}

impl Problem<'_> {
    fn size(&self) -> usize {
        3 * self.n + self.links
    }

    fn node(&self, x: &[f64], k: usize) -> V3 {
        if k == 0 {
            self.from
        } else if k == self.n + 1 {
            self.to.expect("node n + 1 exists only with a `to` port")
        } else {
            V3::new(x[4 * k - 3], x[4 * k - 2], x[4 * k - 1])
        }
    }

    /// The external force \[N\] on element i, at rest, with tangent `t`.
    fn external(&self, p: &V3, t: &V3) -> V3 {
        self.free_force(p, t) + self.contact_force(p, t)
    }

    /// Weight, buoyancy and the current's drag \[N\] on an element at rest at `p`: by its
    /// submerged part under the still surface z = 0 when its span reaches it, as the run
    /// computes them (`tether::surface::sea_force`, the waves' elevation and particles taken
    /// at rest), else the wholly submerged element's.
    fn free_force(&self, p: &V3, t: &V3) -> V3 {
        let drag = drag::force(&self.drag, t, &(-self.env.current_at(p)));
        match &self.surface {
            Some(h) if h.reaches(p.z, t.z) => {
                let f = h.wet_fraction(p.z, 0.0, t.z);
                V3::new(0.0, 0.0, f * h.buoyancy - h.weight) + drag * f
            }
            _ => self.weight + drag,
        }
    }

    /// The terrain's reaction \[N\] on an element at rest at `p` (zero without a terrain).
    fn contact_force(&self, p: &V3, t: &V3) -> V3 {
        self.contact
            .as_ref()
            .map_or(V3::zeros(), |(terrain, point)| {
                terrain.total_force(p, &V3::zeros(), t, point)
            })
    }

    /// The element's tangent: its own link, or for a free end the link before it.
    fn tangent(&self, i: usize) -> V3 {
        self.e[i.min(self.links - 1)]
    }

    fn residual(&mut self, x: &[f64], r: &mut [f64]) {
        for k in 0..self.links {
            let d = self.node(x, k + 1) - self.node(x, k);
            let l = d.norm();
            self.len[k] = l;
            self.e[k] = d / l;
            let stretch = l - self.l_link;
            r[4 * k] = match self.laws[k] {
                Law::Rigid => stretch,
                Law::Spring(ks) => x[4 * k] / ks - stretch,
            } / self.l_link;
        }
        for i in 1..=self.n {
            let p = self.node(x, i);
            let mut f = self.external(&p, &self.tangent(i)) - self.e[i - 1] * x[4 * (i - 1)];
            if i < self.links {
                f += self.e[i] * x[4 * i];
            }
            for a in 0..3 {
                r[4 * i - 3 + a] = f[a] / self.f_scale;
            }
        }
    }

    /// The Jacobian of [`Problem::residual`] by central differences, 13 columns at a time (the
    /// columns of one group are further apart than the band is wide, so no row sees two).
    fn jacobian(&mut self, x: &mut [f64], jac: &mut BandMatrix, rp: &mut [f64], rm: &mut [f64]) {
        let m = self.size();
        let (h_t, h_p) = (1e-3 * self.f_scale, 1e-5 * self.l_link);
        let step = |j: usize| if j.is_multiple_of(4) { h_t } else { h_p };
        for g in 0..(2 * BAND + 1).min(m) {
            for j in (g..m).step_by(2 * BAND + 1) {
                x[j] += step(j);
            }
            self.residual(x, rp);
            for j in (g..m).step_by(2 * BAND + 1) {
                x[j] -= 2.0 * step(j);
            }
            self.residual(x, rm);
            for j in (g..m).step_by(2 * BAND + 1) {
                let h = step(j);
                x[j] += h;
                let (r0, r1) = jac.rows(j);
                for i in r0..=r1 {
                    jac.set(i, j, (rp[i] - rm[i]) / (2.0 * h));
                }
            }
        }
    }
}

fn max_abs(r: &[f64]) -> f64 {
    r.iter().fold(0.0, |a, v| a.max(v.abs()))
}

/// The largest ratio of a scaled residual `r_i` to its allowance, the larger of [`TOLERANCE`]
/// and [`FLOOR_FACTOR`] times its round-off floor u sum_j |J_ij| |x_j|: the change in row i
/// when every unknown is rounded by a relative u = 2^-53 (which covers the rounding of the
/// row's own terms, the tensions and coordinates it is made of). At most 1: the residual is as
/// small as floating point lets the static equations be solved.
fn floor_excess(jac: &BandMatrix, x: &[f64], r: &[f64], floor: &mut [f64]) -> f64 {
    let u = 0.5 * f64::EPSILON;
    floor.iter_mut().for_each(|f| *f = 0.0);
    for (j, xj) in x.iter().enumerate() {
        let (r0, r1) = jac.rows(j);
        for (i, f) in floor.iter_mut().enumerate().take(r1 + 1).skip(r0) {
            *f += jac.get(i, j).abs() * xj.abs();
        }
    }
    r.iter()
        .zip(floor.iter())
        .map(|(ri, f)| ri.abs() / TOLERANCE.max(FLOOR_FACTOR * u * f))
        .fold(0.0, f64::max)
}

/// The element positions \[m\], world frame, at which the tether described by `params` rests in
/// `env` with its root at `from` \[m\] and its far end at `to` \[m\] (`None` for a free end, which
/// then hangs straight along the force on its elements: down, and down-current in a current).
/// The Newton iterations start from `params.initial_positions` if it holds N positions, else
/// from a parabola of the tether's length sagging between the mounts. Errors say why: a tether
/// partly on its drum, a singular system, or no convergence (after how many iterations, with
/// what residual).
pub fn equilibrium(
    params: &TetherParams,
    env: &Env,
    from: V3,
    to: Option<V3>,
) -> Result<Vec<V3>, EquilibriumError> {
    equilibrium_on(params, env, from, to, None, true)
}

/// [`equilibrium`] on a terrain: the elements rest on the seabed and against the obstacles of
/// `contact` under its law's normal stiffness (frictionless, see the module's opening). The
/// first guess is lifted out of the seabed onto its surface. `free_surface`: whether the water
/// ends at the still surface z = 0 (a scene's `water.free_surface`, default true; with waves
/// the shape is solved against this mean surface), an element's buoyancy and drag then taken
/// by its submerged part as in the run; `false`: the water fills all space (the paper's
/// model), as [`equilibrium`] with the surface far above.
pub fn equilibrium_on(
    params: &TetherParams,
    env: &Env,
    from: V3,
    to: Option<V3>,
    contact: Option<(&Terrain, &ContactLaw)>,
    free_surface: bool,
) -> Result<Vec<V3>, EquilibriumError> {
    let n = params.elements;
    if let Some(l0) = params.winch.as_ref().and_then(|w| w.initial_length()) {
        if l0 < params.length {
            return Err(EquilibriumError::PartlyCoiled {
                released: l0,
                length: params.length,
            });
        }
    }
    if n == 0 || matches!(params.to, FarEnd::Port(_)) != to.is_some() {
        return Err(EquilibriumError::Ends);
    }
    let links = params.links();
    let l_link = params.link_length();
    let (laws, rod) = match params.model {
        InternalModel::LumpedMass { stiffness, .. } => {
            (vec![Law::Spring(stiffness / l_link); links], false)
        }
        InternalModel::Aceam { ends, slack, .. } => {
            let mut laws = vec![Law::Rigid; links];
            if let Ends::Spring { k } = ends {
                laws[0] = Law::Spring(k / l_link);
                if to.is_some() {
                    laws[links - 1] = Law::Spring(k / l_link);
                }
            }
            (laws, slack == Slack::Rod)
        }
    };
    let mut pb = Problem {
        n,
        links,
        l_link,
        from,
        to,
        weight: params.element_net_weight(env),
        drag: params.drag_constants(env),
        env,
        contact: contact.map(|(terrain, law)| {
            let area = params.diameter * params.link_length();
            // mass only sets the damping, which is zero at rest
            (terrain, law.point(0.5 * params.diameter, area, 1.0))
        }),
        laws,
        surface: (free_surface && env.density() > 0.0).then(|| Hydro::new(params, env)),
        f_scale: 1.0,
        e: vec![V3::zeros(); links],
        len: vec![0.0; links],
    };
    let mut guess = if params.initial_positions.len() == n {
        params.initial_positions.clone()
    } else {
        first_guess(&pb)?
    };
    let m = pb.size();
    let mut x = vec![0.0; m];
    let lift = |guess: &mut Vec<V3>| {
        if let Some(bed) = contact.and_then(|(t, _)| t.seabed.as_ref()) {
            let r = 0.5 * params.diameter;
            for p in guess.iter_mut() {
                p.z = p.z.max(bed.height(p.x, p.y).0 + r);
            }
        }
    };
    lift(&mut guess);
    for (i, p) in guess.iter().enumerate() {
        x[4 * i + 1..4 * i + 4].copy_from_slice(p.as_slice());
    }
    // the force scale: the largest free (contact-less) external force on an element of the
    // first guess; a first guess pressed into an obstacle must not loosen the tolerance
    let mut r = vec![0.0; m];
    pb.residual(&x, &mut r);
    pb.f_scale = (1..=n)
        .map(|i| pb.free_force(&pb.node(&x, i), &pb.tangent(i)).norm())
        .fold(0.0, f64::max);
    if pb.f_scale == 0.0 {
        return Err(EquilibriumError::NoForce);
    }
    least_squares_tensions(&pb, &x)
        .into_iter()
        .enumerate()
        .for_each(|(k, t)| x[4 * k] = t);

    let mut work = Work::new(m);
    let direct = newton(&mut pb, &mut x, &mut work);
    let grounded = match &direct {
        Err(EquilibriumError::Stalled { .. } | EquilibriumError::NotConverged { .. })
        | Err(EquilibriumError::Singular { .. })
            if params.initial_positions.len() != n && pb.contact.is_some() =>
        {
            grounded_guess(&pb)
        }
        _ => None,
    };
    match (direct, grounded) {
        (Ok(()), _) => finish(&mut pb, &x, &mut r, links, rod),
        (Err(e), Some(mut guess)) => {
            // Newton from the sagging parabola lost its way on the seabed: again from the line
            // laid along the seabed and rising to the upper mount, the first error if that
            // fails too
            lift(&mut guess);
            for (i, p) in guess.iter().enumerate() {
                x[4 * i + 1..4 * i + 4].copy_from_slice(p.as_slice());
            }
            least_squares_tensions(&pb, &x)
                .into_iter()
                .enumerate()
                .for_each(|(k, t)| x[4 * k] = t);
            newton(&mut pb, &mut x, &mut work).map_err(|_| e)?;
            finish(&mut pb, &x, &mut r, links, rod)
        }
        (Err(e), None) => Err(e),
    }
}

/// A first guess for a line resting on the seabed between two mounts: laid straight from the
/// lower mount towards the upper one, then rising along a parabola, horizontal at the
/// touchdown, to the upper mount, the touchdown placed (bisection) so that the two together
/// are the tether's length. `None` where that shape does not exist: no `to` mount, mounts
/// one above the other or level, or a line too short to reach the lower mount's level
/// (it then hangs clear) or too long to lie in one straight stretch.
fn grounded_guess(pb: &Problem) -> Option<Vec<V3>> {
    let to = pb.to?;
    let (n, l) = (pb.n, pb.l_link);
    let length = l * pb.links as f64;
    let (low, high) = if pb.from.z <= to.z {
        (pb.from, to)
    } else {
        (to, pb.from)
    };
    let horizontal = V3::new(high.x - low.x, high.y - low.y, 0.0);
    let (span, rise) = (horizontal.norm(), high.z - low.z);
    if span == 0.0 || rise <= 0.0 {
        return None;
    }
    let u = horizontal / span;
    const SAMPLES: usize = 512;
    // the parabola over a horizontal run x, from the touchdown
    let curve = |x: f64| -> Vec<V3> {
        (0..=SAMPLES)
            .map(|j| {
                let s = j as f64 / SAMPLES as f64;
                V3::new(x * s, 0.0, rise * s * s)
            })
            .collect()
    };
    let arc = |x: f64| -> f64 { curve(x).windows(2).map(|w| (w[1] - w[0]).norm()).sum() };
    let total = |x: f64| span - x + arc(x);
    if total(span) >= length || span + rise <= length {
        return None;
    }
    // total falls from span + rise (x = 0) to arc(span) (x = span)
    let (mut lo, mut hi) = (0.0, span);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if total(mid) > length {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let run = lo;
    let touchdown = low + u * (span - run);
    let mut vertices = vec![low];
    vertices.extend(
        curve(run)
            .into_iter()
            .map(|c| touchdown + u * c.x + V3::z() * c.z),
    );
    if pb.from.z > to.z {
        vertices.reverse();
    }
    crate::shape::lay_along_polyline(&vertices, l, n).ok()
}

/// The Newton solve's work space.
struct Work {
    jac: BandMatrix,
    lu: BandLu,
    r: Vec<f64>,
    rp: Vec<f64>,
    rm: Vec<f64>,
    dx: Vec<f64>,
    trial: Vec<f64>,
    floor: Vec<f64>,
}

impl Work {
    fn new(m: usize) -> Self {
        Self {
            jac: BandMatrix::zeros(m, BAND, BAND),
            lu: BandLu::new(m, BAND, BAND),
            r: vec![0.0; m],
            rp: vec![0.0; m],
            rm: vec![0.0; m],
            dx: vec![0.0; m],
            trial: vec![0.0; m],
            floor: vec![0.0; m],
        }
    }
}

/// Newton's iterations on the static equations from `x`, damped by backtracking on the squared
/// residual; `x` is left at the converged shape: every scaled residual below [`TOLERANCE`], or,
/// where no step lowers the residual any more (or the iterations run out), below
/// [`STALL_TOLERANCE`] or within [`FLOOR_FACTOR`] times its round-off floor.
fn newton(pb: &mut Problem, x: &mut Vec<f64>, w: &mut Work) -> Result<(), EquilibriumError> {
    let Work {
        jac,
        lu,
        r,
        rp,
        rm,
        dx,
        trial,
        floor,
    } = w;
    pb.residual(x, r);
    let mut res = max_abs(r);
    let mut iterations = 0;
    while res > TOLERANCE {
        if iterations == MAX_ITERATIONS {
            // the last Jacobian, one step behind x: the floor changes little over a step
            if floor_excess(jac, x, r, floor) <= 1.0 {
                return Ok(());
            }
            return Err(EquilibriumError::NotConverged { residual: res });
        }
        iterations += 1;
        pb.jacobian(x, jac, rp, rm);
        lu.factor(jac).map_err(|s| EquilibriumError::Singular {
            iteration: iterations,
            unknown: s.column,
            residual: res,
        })?;
        dx.iter_mut().zip(r.iter()).for_each(|(d, ri)| *d = -ri);
        lu.solve(dx);
        // backtracking on the squared residual (Armijo, halving the step)
        let phi0: f64 = r.iter().map(|v| v * v).sum();
        let mut lambda = 1.0;
        loop {
            trial
                .iter_mut()
                .zip(x.iter().zip(dx.iter()))
                .for_each(|(t, (xi, d))| *t = xi + lambda * d);
            pb.residual(trial, rp);
            let phi: f64 = rp.iter().map(|v| v * v).sum();
            if phi.is_finite() && phi <= (1.0 - 1e-4 * lambda) * phi0 {
                break;
            }
            lambda *= 0.5;
            if lambda < 1e-10 && res < STALL_TOLERANCE {
                // round-off: the penalty contact's stiffness (k_b A, 1e4-1e5 times an element's
                // weight per metre) limits what central differences can resolve
                return Ok(());
            }
            if lambda < 1e-10 {
                // round-off: at large N the positions' last bits move the force balances by
                // more than TOLERANCE (the floor grows as N^2)
                let excess = floor_excess(jac, x, r, floor);
                if excess <= 1.0 {
                    return Ok(());
                }
                return Err(EquilibriumError::Stalled {
                    iteration: iterations,
                    residual: res,
                    excess,
                });
            }
        }
        std::mem::swap(x, trial);
        std::mem::swap(r, rp);
        res = max_abs(r);
    }
    Ok(())
}

/// The converged shape, refused if a link that cannot push would have to.
fn finish(
    pb: &mut Problem,
    x: &[f64],
    r: &mut [f64],
    links: usize,
    rod: bool,
) -> Result<Vec<V3>, EquilibriumError> {
    pb.residual(x, r);
    for k in 0..links {
        let t = x[4 * k];
        let pushes = match pb.laws[k] {
            Law::Spring(_) => t < 0.0,
            Law::Rigid => !rod && t < 0.0,
        };
        if pushes {
            return Err(EquilibriumError::Pushes {
                link: k,
                tension: t,
            });
        }
    }
    Ok((1..=pb.n).map(|i| pb.node(x, i)).collect())
}

/// Which unknown column `j` of the system is.
fn describe(j: usize) -> String {
    match j % 4 {
        0 => format!("the tension of link {}", j / 4),
        a => format!("coordinate {} of element {}", a - 1, j / 4 + 1),
    }
}

/// The tensions that balance the external forces best on the shape `x` (least squares): the
/// normal equations (E^T E) T = -E^T f are tridiagonal, with E the map from tensions to element
/// forces. Without them Newton would start from T = 0, where the system is singular.
fn least_squares_tensions(pb: &Problem, x: &[f64]) -> Vec<f64> {
    let (n, links) = (pb.n, pb.links);
    let e: Vec<V3> = (0..links)
        .map(|k| (pb.node(x, k + 1) - pb.node(x, k)).normalize())
        .collect();
    let tangent = |i: usize| e[i.min(links - 1)];
    let f: Vec<V3> = (1..=n)
        .map(|i| pb.external(&pb.node(x, i), &tangent(i)))
        .collect();
    let mut a = BandMatrix::zeros(links, 1, 1);
    let mut b = vec![0.0; links];
    for k in 0..links {
        // link k pulls element k (if any) by +T e_k and element k + 1 (if any) by -T e_k
        let mut d = 0.0;
        if k >= 1 {
            d += 1.0;
            b[k] -= e[k].dot(&f[k - 1]);
        }
        if k < n {
            d += 1.0;
            b[k] += e[k].dot(&f[k]);
        }
        a.set(k, k, d);
        if k + 1 < links {
            let c = -e[k].dot(&e[k + 1]);
            a.set(k, k + 1, c);
            a.set(k + 1, k, c);
        }
    }
    let mut lu = BandLu::new(links, 1, 1);
    match lu.factor(&a) {
        Ok(()) => {
            lu.solve(&mut b);
            b
        }
        Err(_) => vec![pb.f_scale * n as f64; links],
    }
}

/// Where Newton starts without a given shape: for a free end, straight along the force on its
/// elements; between two mounts, a parabola of the tether's length sagging along the force's
/// part normal to the chord (the straight chord if the mounts are a length or more apart).
fn first_guess(pb: &Problem) -> Result<Vec<V3>, EquilibriumError> {
    let (n, l) = (pb.n, pb.l_link);
    let Some(to) = pb.to else {
        let mut t = -V3::z();
        for _ in 0..50 {
            match pb.free_force(&pb.from, &t).try_normalize(0.0) {
                Some(u) => t = u,
                None => break,
            }
        }
        return Ok((1..=n).map(|i| pb.from + t * (i as f64 * l)).collect());
    };
    let chord = to - pb.from;
    let span = chord.norm();
    let length = l * pb.links as f64;
    if span == 0.0 {
        return Err(EquilibriumError::MountsCoincide);
    }
    let c = chord / span;
    if span >= length {
        return Ok((1..=n)
            .map(|i| pb.from + chord * (i as f64 / (n + 1) as f64))
            .collect());
    }
    // the free force: a mount resting on the seabed would otherwise turn the sag upward
    let f = pb.free_force(&pb.from, &c);
    let sag_dir = (f - c * c.dot(&f))
        .try_normalize(1e-12)
        .or_else(|| (-V3::z() - c * (-c.z)).try_normalize(1e-12))
        .unwrap_or_else(|| c.cross(&V3::x()).normalize());
    let vertices = 16 * (n + 1);
    let shape = |h: f64| -> Vec<V3> {
        (0..=vertices)
            .map(|j| {
                let s = j as f64 / vertices as f64;
                pb.from + chord * s + sag_dir * (4.0 * h * s * (1.0 - s))
            })
            .collect()
    };
    let arc = |v: &[V3]| -> f64 { v.windows(2).map(|w| (w[1] - w[0]).norm()).sum() };
    let (mut lo, mut hi) = (0.0, length);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if arc(&shape(mid)) < length {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(crate::shape::lay_along_polyline(&shape(hi), l, n)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{DragCoefficients, Regulator};
    use undertow_core::PortId;
    use undertow_core::{Current, Water};

    fn params(model: InternalModel, to: FarEnd) -> TetherParams {
        TetherParams {
            name: "line".into(),
            length: 30.0,
            elements: 29,
            diameter: 0.01,
            linear_density: 0.3,
            drag: DragCoefficients {
                normal: 1.2,
                tangential: 0.01,
            },
            added_mass: 1.0.into(),
            model,
            from: PortId(0),
            to,
            initial_positions: Vec::new(),
            initial_velocities: Vec::new(),
            winch: None,
        }
    }

    fn sea(current: V3) -> Env {
        Env {
            gravity: 9.81,
            water: Some(Water {
                density: 1024.0,
                current: Current::Uniform(current),
            }),
        }
    }

    const ACEAM: InternalModel = InternalModel::Aceam {
        regulator: Regulator::Exact,
        t0: 0.1,
        t1: 0.025,
        ends: Ends::Constraint,
        slack: Slack::Rope,
    };

    #[test]
    fn a_free_line_in_a_current_hangs_straight_along_the_force_on_its_elements() {
        let p = params(ACEAM, FarEnd::Free);
        let env = sea(V3::new(0.5, 0.0, 0.0));
        let x = equilibrium(&p, &env, V3::zeros(), None).unwrap();
        let l = p.link_length();
        let t = (x[0] / l).normalize();
        // every element on the line from the root, one link apart
        for (i, xi) in x.iter().enumerate() {
            assert!(
                (xi - t * (l * (i + 1) as f64)).norm() < 1e-9,
                "element {}",
                i + 1
            );
        }
        // the line leans down-current, and the force on an element is along it
        assert!(t.x > 0.05 && t.z < 0.0, "{t}");
        let f = p.element_net_weight(&env)
            + drag::force(&p.drag_constants(&env), &t, &V3::new(-0.5, 0.0, 0.0));
        assert!(f.normalize().cross(&t).norm() < 1e-9);
    }

    #[test]
    fn mounts_farther_apart_than_the_length_are_refused_with_the_residual() {
        let p = params(ACEAM, FarEnd::Port(PortId(1)));
        let err = equilibrium(
            &p,
            &sea(V3::zeros()),
            V3::zeros(),
            Some(V3::new(31.0, 0.0, 0.0)),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                EquilibriumError::Singular { residual, .. }
                    | EquilibriumError::NotConverged { residual }
                    if residual > TOLERANCE
            ) || matches!(
                err,
                EquilibriumError::Stalled { residual, excess, .. }
                    if residual > TOLERANCE && excess > 1.0
            ),
            "{err:?}"
        );
        let m = err.to_string();
        assert!(m.contains("residual") && m.contains("iteration"), "{m}");
    }
}
