//! `solver: Auto`: the explicit or the implicit scheme, from the scene's Jacobian structure
//! and its stiffness at t = 0 (docs/scene.md, "Solver"; the measurements behind the rule in
//! docs/performance.md, "solver: Auto").

use undertow_core::RhsError;
use undertow_graph::Graph;
use undertow_ode::{OdeSystem, Stats};

use crate::schema::{self, SceneFile};

/// The fewest tether elements for which `solver: Auto` takes the implicit scheme on one
/// tether between points (the augmented Jacobian's layout): measured on paper scene 5.1,
/// docs/performance.md "Implicit ACEAM".
pub const AUTO_IMPLICIT_ELEMENTS: usize = 1000;

/// The radius |h λ| of DOPRI5's stability region, 3.3: its extent along the negative real axis
/// (3.306 for R(z) = 1 + z + ... + z^5/120 + z^6/600) and up to 120 degrees from it (3.31-3.40);
/// it shrinks towards the imaginary axis (2.93 at 100 degrees, 2.27 at 92, 1.0 on the axis
/// itself), so for lightly damped modes the explicit step is somewhat below 3.3 / ρ: the ratio
/// below is then an underestimate, which errs towards DOPRI5.
pub const DOPRI5_STABILITY_BOUND: f64 = 3.3;

/// For a scene of bodies and tethers (the block Jacobian's layout, every tether end at a body
/// a regulated end link): the implicit scheme is taken where the explicit stability limit
/// 3.3 / ρ is at most this fraction of the output step (DOPRI5 would need at least this many
/// steps per output interval for stability alone). Measured on vessel_cage_rov_constraint
/// (docs/performance.md, "solver: Auto").
pub const AUTO_STIFFNESS_RATIO: f64 = 10.0;

/// The cost of an implicit run's operations in right-hand-side evaluations of the same scene
/// (evaluation equivalents): a deterministic stand-in for CPU time, calibrated with thread CPU
/// (docs/performance.md, "solver: Auto", the cost model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWeights {
    /// One Newton-matrix (Jacobian) estimate, its own evaluations included.
    pub jacobian: f64,
    /// One factorization of `I - hγ J`.
    pub factorization: f64,
    /// One solve with the factors (a Newton iteration's or the error filter's).
    pub solve: f64,
}

/// The weights for one tether between points (the exact regulator's augmented Jacobian, closed
/// form): measured 24.3 / 27.9 / 25.5 (Jacobian), 22.0 / 25.6 / 23.8 (factorization), 4.5 /
/// 5.2 / 5.0 (solve) at N = 101 / 1001 / 3001.
pub const AUGMENTED_COST: CostWeights = CostWeights {
    jacobian: 26.0,
    factorization: 25.0,
    solve: 5.0,
};

/// The weights for bodies and tethers (the block Jacobian): the medians of 7 scenes (the
/// constraint-ended complex, tethered_rov and cage_landing at 29-1001 elements), whose spread
/// is wide (Jacobian 27-89, factorization 9.8-56, solve 0.27-5.6): a scene whose evaluation is
/// dear (waves, a bathymetry) makes the matrix work cheap in evaluations.
pub const BLOCK_COST: CostWeights = CostWeights {
    jacobian: 45.0,
    factorization: 25.0,
    solve: 1.0,
};

/// A run's cost in evaluation equivalents: the RHS evaluations outside Jacobians plus the
/// weighted Jacobians, factorizations and solves ([`AUGMENTED_COST`] or [`BLOCK_COST`] by
/// `graph`'s layout). An explicit run's cost is its evaluations. `None` for an implicit run on
/// a graph with neither layout (its band or dense matrix is not calibrated).
pub fn run_cost(graph: &Graph, stats: &Stats) -> Option<f64> {
    let plain = (stats.rhs_evals - stats.jacobian_rhs_evals) as f64;
    if stats.jacobian_evals == 0 && stats.factorizations == 0 && stats.linear_solves == 0 {
        return Some(plain);
    }
    let w = if graph.augmented_jacobian_layout().is_some() {
        AUGMENTED_COST
    } else if graph.block_jacobian_layout().is_some() {
        BLOCK_COST
    } else {
        return None;
    };
    Some(
        plain
            + w.jacobian * stats.jacobian_evals as f64
            + w.factorization * stats.factorizations as f64
            + w.solve * stats.linear_solves as f64,
    )
}

/// For bodies and tethers where a tether with spring ends is mounted on a body but a tether with
/// more elements has regulated end links there (the stiff mode is in that one): the implicit
/// scheme is taken from this ratio (as [`AUTO_STIFFNESS_RATIO`]). Measured on cage_landing with
/// lifts of 51-1001 elements (ratio 27.3 at 601: DOPRI5 cheaper; 45.4 at 1001 and 55.1 at
/// 801: the implicit scheme; docs/performance.md, "solver: Auto").
pub const AUTO_SPRING_STIFFNESS_RATIO: f64 = 40.0;

/// Power iterations of the t = 0 Jacobian for its fastest rate.
const POWER_ITERATIONS: usize = 40;

/// The Jacobian's spectral radius ρ \[1/s\] at (t, y), estimated by `iterations` power
/// iterations of J v, each J v one forward difference of the right-hand side: for a pair of
/// eigenvalues ±iω (an undamped oscillation) the norm grows by ω per iteration but the
/// direction turns, so the estimate is the geometric mean of the last two growth factors
/// (the growth of J² over two iterations). Costs `iterations + 1` evaluations and allocates
/// its vectors (called once, at build time).
pub fn fastest_rate<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    iterations: usize,
) -> Result<f64, RhsError> {
    let n = y.len();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut f0 = vec![0.0; n];
    sys.rhs(t, y, &mut f0)?;
    // a start with a component along every mode: a fixed, irregular vector
    let mut v: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i * 7919 + 13) % 101) as f64 / 101.0)
        .collect();
    let delta = f64::EPSILON.sqrt() * norm(y).max(1.0);
    let (mut yp, mut fp) = (vec![0.0; n], vec![0.0; n]);
    let (mut last, mut rho) = (0.0_f64, 0.0_f64);
    for _ in 0..iterations {
        let nv = norm(&v);
        if nv == 0.0 || !nv.is_finite() {
            break;
        }
        for ((p, &yi), &vi) in yp.iter_mut().zip(y).zip(&v) {
            *p = yi + delta * vi / nv;
        }
        sys.rhs(t, &yp, &mut fp)?;
        for ((vi, &a), &b) in v.iter_mut().zip(&fp).zip(&f0) {
            *vi = (a - b) / delta;
        }
        let growth = norm(&v);
        rho = if last > 0.0 {
            (last * growth).sqrt()
        } else {
            growth
        };
        last = growth;
    }
    Ok(rho)
}

/// `solver: Auto`'s choice: (implicit, the reason in words, with the numbers). `graph` is the
/// built scene; `probe` a second build of it, which the estimate of ρ evaluates (so that the
/// run's own graph sees no evaluation before the integrator's).
pub(crate) fn choose(scene: &SceneFile, graph: &Graph, probe: &mut Graph) -> (bool, String) {
    let elements: usize = scene.tethers.iter().map(|t| t.elements).sum();
    let augmented = graph.augmented_jacobian_layout().is_some();
    if !augmented && graph.block_jacobian_layout().is_none() {
        return (
            false,
            format!(
                "dopri5: no O(N) Newton matrix (neither one exact-regulator tether between \
                 points nor the block Jacobian of bodies and such tethers); {elements} elements"
            ),
        );
    }
    if let Some(name) = lms_at_body(scene) {
        // as before the block Jacobian took LMS tethers (the choice this rule was measured
        // with), without the 41 evaluations of the rate
        return (
            false,
            format!(
                "dopri5: tether {name} is a lumped-mass (LMS) tether at a body: the block \
                 Jacobian applies, but Auto's threshold is not calibrated for it (measured on \
                 tethered_rov with an LMS umbilical: the implicit scheme 11.6x cheaper at 29 \
                 elements over 60 s, 7x dearer at 201 over the first 0.1 s); {elements} elements"
            ),
        );
    }
    let y0 = probe.initial_state();
    let rho = match fastest_rate(probe, 0.0, &y0, POWER_ITERATIONS) {
        Ok(r) if r.is_finite() && r > 0.0 => r,
        Ok(_) | Err(_) => {
            return (
                false,
                "dopri5: the Jacobian's fastest rate at t = 0 could not be estimated".into(),
            )
        }
    };
    let h_stab = DOPRI5_STABILITY_BOUND / rho;
    let dt = scene.output.dt;
    let ratio = dt / h_stab;
    let numbers = format!(
        "fastest rate at t = 0 rho = {rho:.4e} 1/s ({POWER_ITERATIONS} power iterations), \
         DOPRI5's stability limit {DOPRI5_STABILITY_BOUND}/rho = {h_stab:.3e} s, output step \
         {dt} s: {ratio:.1} stability-bound steps per output step; {elements} elements"
    );
    if augmented {
        // one tether between points: the measured threshold in elements
        return if elements < AUTO_IMPLICIT_ELEMENTS {
            (
                false,
                format!(
                    "dopri5: one tether between points, fewer than {AUTO_IMPLICIT_ELEMENTS} \
                     elements, where the explicit scheme costs less ({numbers})"
                ),
            )
        } else {
            (
                true,
                format!(
                    "esdirk32: one tether between points with the exact regulator's augmented \
                     Jacobian and at least {AUTO_IMPLICIT_ELEMENTS} elements: the explicit step \
                     is bound by stability ({numbers})"
                ),
            )
        };
    }
    if let Some(spring) = spring_end_at_body(scene) {
        let finest = finest_regulated_at_body(scene).filter(|r| r.elements > spring.elements);
        let Some(finest) = finest else {
            return (
                false,
                format!(
                    "dopri5: tether {} has a spring end at a body and no tether at a body with \
                     regulated ends has more elements: the implicit scheme's error control \
                     resolves the end springs' ring (measured on tethered_rov and \
                     vessel_cage_rov: the implicit scheme costs more at every element count) \
                     ({numbers})",
                    spring.name
                ),
            );
        };
        return if ratio >= AUTO_SPRING_STIFFNESS_RATIO {
            (
                true,
                format!(
                    "esdirk32: tether {} has a spring end at a body, but the finest tether \
                     {} ({} elements) has regulated ends, and the scene is stiff: {ratio:.1} >= \
                     {AUTO_SPRING_STIFFNESS_RATIO} ({numbers})",
                    spring.name, finest.name, finest.elements
                ),
            )
        } else {
            (
                false,
                format!(
                    "dopri5: tether {} has a spring end at a body (the finest tether {} has \
                     regulated ends) and the scene is not stiff enough for the spring ends' \
                     ring: {ratio:.1} < {AUTO_SPRING_STIFFNESS_RATIO} ({numbers})",
                    spring.name, finest.name
                ),
            )
        };
    }
    if ratio >= AUTO_STIFFNESS_RATIO {
        (
            true,
            format!(
                "esdirk32: the block Jacobian (bodies and exact-regulator tethers, regulated \
                 ends at the bodies) on a stiff scene: {ratio:.1} >= {AUTO_STIFFNESS_RATIO} \
                 ({numbers})"
            ),
        )
    } else {
        (
            false,
            format!(
                "dopri5: the block Jacobian applies but the scene is not stiff enough: \
                 {ratio:.1} < {AUTO_STIFFNESS_RATIO} ({numbers})"
            ),
        )
    }
}

/// Whether tether end `e` is mounted on one of the scene's bodies.
fn at_body(scene: &SceneFile, e: &schema::End) -> bool {
    match e {
        schema::End::Mount { at, .. } => scene.bodies.iter().any(|b| &b.name == at),
        schema::End::Free => false,
    }
}

/// The first lumped-mass tether (`model: LumpedMass`) mounted on a body at either end.
fn lms_at_body(scene: &SceneFile) -> Option<&str> {
    scene
        .tethers
        .iter()
        .find(|t| {
            matches!(t.model, undertow_tether::InternalModel::LumpedMass { .. })
                && (at_body(scene, &t.from) || at_body(scene, &t.to))
        })
        .map(|t| t.name.as_str())
}

/// Whether tether `t` is mounted on a body at either end.
fn tether_at_body(scene: &SceneFile, t: &schema::TetherSpec) -> bool {
    at_body(scene, &t.from) || at_body(scene, &t.to)
}

/// The spring-ended tether (`ends: Spring`) mounted on a body with the most elements (the
/// first of equals).
fn spring_end_at_body(scene: &SceneFile) -> Option<&schema::TetherSpec> {
    finest(scene.tethers.iter().filter(|t| {
        matches!(
            t.model,
            undertow_tether::InternalModel::Aceam {
                ends: undertow_tether::Ends::Spring { .. },
                ..
            }
        ) && tether_at_body(scene, t)
    }))
}

/// The exact regulator's tether with regulated end links (`ends: Constraint`) mounted on a body
/// with the most elements (the first of equals).
fn finest_regulated_at_body(scene: &SceneFile) -> Option<&schema::TetherSpec> {
    finest(scene.tethers.iter().filter(|t| {
        matches!(
            t.model,
            undertow_tether::InternalModel::Aceam {
                ends: undertow_tether::Ends::Constraint,
                ..
            }
        ) && tether_at_body(scene, t)
    }))
}

/// The first of the tethers with the most elements.
fn finest<'a>(
    tethers: impl Iterator<Item = &'a schema::TetherSpec>,
) -> Option<&'a schema::TetherSpec> {
    tethers.fold(None, |best: Option<&schema::TetherSpec>, t| match best {
        Some(b) if b.elements >= t.elements => Some(b),
        _ => Some(t),
    })
}
