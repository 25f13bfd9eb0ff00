//! Ports that share a body, where the force of at least one depends on the acceleration the
//! port is given (a tether's regulated end link): each edge's solve sees the body's response
//! to its own force only (the port's inverse mass), so the coupling through the body is solved
//! here, exactly for forces affine in the port accelerations (docs/model.md, "Several tethers
//! at one body").
//!
//! With end c at port p_c, the acceleration the edge of c must be given is
//! a_c = a0_c + W_cc f_c + sum_{d != c, same body} W_cd f_d (a0 the body's acceleration from
//! its own loads: weight, hydrodynamics, thrusters, contact). The edge's own solve handles
//! W_cc f_c; the rest, da_c, is published. Each edge's forces are affine in the da of its ends:
//! f = f0 + S da, S found by probing (three evaluations per acceleration-dependent end), and
//! da = M f with M the cross inverse masses. So (I - S M) f = f0, a dense system of three rows
//! per end, solved, and the coupled edges are evaluated once more with their da published.
//!
//! Every end's port has its edge alone, so f_d is that port's load. The ends of edges that
//! are not coupled here (spring ends, LMS end links: forces of the state only) are evaluated
//! first, with the edges the coupling does not touch: their forces are in the loads `before`
//! the coupled edges, and enter f0 (with S = 0) as they are.

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId};
use undertow_ode::{DenseLu, DenseMatrix};

/// The size of the probe [m/s^2]: small, so that a rope's active set stays put, large
/// against the rounding of forces of some kN.
const PROBE: f64 = 1e-3;

/// One end of an edge at a coupled body's port.
#[derive(Clone)]
struct End {
    port: PortId,
    /// component index of the body owning the port
    body: usize,
    /// component index of the edge attached at the port
    edge: usize,
    /// the edge's force there depends on the port's acceleration
    responsive: bool,
}

/// The coupling of one scene, with its buffers (allocated once).
#[derive(Clone)]
pub(crate) struct Coupling {
    ends: Vec<End>,
    /// edges with at least one acceleration-dependent end here
    pub(crate) edges: Vec<usize>,
    /// forces \[N\] at the ends: with no da (f0), then the solution
    f0: Vec<Vector3<f64>>,
    f: Vec<Vector3<f64>>,
    /// the port loads before the coupled edges are evaluated, per port (those restored before
    /// each of their evaluations): the uncoupled edges' forces, zero at the coupled edges' ends
    pub(crate) before: Vec<Vector3<f64>>,
    /// S (force at end q per da at end r) and M (acceleration at r per force at q), row-major
    /// blocks of ends x ends
    s: Vec<Matrix3<f64>>,
    w: Vec<Matrix3<f64>>,
    /// the dense system (3 ends)^2, its factors and its right-hand side / solution
    a: DenseMatrix,
    lu: DenseLu,
    x: Vec<f64>,
    /// derivative buffer for the probes (the scene's dimension)
    pub(crate) scratch: Vec<f64>,
}

impl Coupling {
    /// The coupling of `components`, or `None` when no body has two or more edge ends of
    /// which one is acceleration-dependent (the scene then pays nothing).
    pub(crate) fn find(
        components: &[Box<dyn Component>],
        n_ports: usize,
        dim: usize,
        env: &Env,
    ) -> Option<Self> {
        let mut edges_at = vec![Vec::new(); n_ports];
        for (i, c) in components.iter().enumerate() {
            if c.role() == undertow_core::Role::Edge {
                for p in c.ports() {
                    edges_at[p.0 as usize].push(i);
                }
            }
        }
        let mut ends = Vec::new();
        for (b, c) in components.iter().enumerate() {
            if c.role() != undertow_core::Role::Node {
                continue;
            }
            // a body's ports with exactly one edge each (what the scene builder makes: a port
            // per mount); a port shared by two edges would need a different acceleration for
            // each, and is left uncoupled
            // whether the node reports cross inverse masses at all (any state will tell)
            let y = vec![0.0; c.state_len()];
            let mine: Vec<End> = c
                .ports()
                .into_iter()
                .filter(|p| c.cross_inverse_mass(env, &y, *p, *p).is_some())
                .filter(|p| edges_at[p.0 as usize].len() == 1)
                .map(|p| {
                    let edge = edges_at[p.0 as usize][0];
                    End {
                        port: p,
                        body: b,
                        edge,
                        responsive: components[edge].force_depends_on_acceleration(p),
                    }
                })
                .collect();
            if mine.len() >= 2 && mine.iter().any(|e| e.responsive) {
                ends.extend(mine);
            }
        }
        if ends.is_empty() {
            return None;
        }
        let mut edges: Vec<usize> = ends
            .iter()
            .filter(|e| e.responsive)
            .map(|e| e.edge)
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let n = ends.len();
        Some(Self {
            ends,
            edges,
            f0: vec![Vector3::zeros(); n],
            f: vec![Vector3::zeros(); n],
            before: vec![Vector3::zeros(); n_ports],
            s: vec![Matrix3::zeros(); n * n],
            w: vec![Matrix3::zeros(); n * n],
            a: DenseMatrix::zeros(3 * n),
            lu: DenseLu::new(3 * n),
            x: vec![0.0; 3 * n],
            scratch: vec![0.0; dim],
        })
    }

    /// The cross inverse masses of the ends on one body, after publishing.
    pub(crate) fn update_masses(
        &mut self,
        components: &[Box<dyn Component>],
        offsets: &[usize],
        env: &Env,
        y: &[f64],
    ) {
        let n = self.ends.len();
        for r in 0..n {
            for q in 0..n {
                let (er, eq) = (&self.ends[r], &self.ends[q]);
                self.w[r * n + q] = if r != q && er.body == eq.body {
                    let (c, o) = (&components[er.body], offsets[er.body]);
                    c.cross_inverse_mass(env, &y[o..o + c.state_len()], er.port, eq.port)
                        .unwrap_or_else(Matrix3::zeros)
                } else {
                    Matrix3::zeros()
                };
            }
        }
    }

    /// Records the forces at the ends with no da: their ports' loads (an uncoupled edge's end,
    /// a spring's, among them: its force, there since `before`).
    pub(crate) fn record_base(&mut self, force_w: &[Vector3<f64>]) {
        for (k, e) in self.ends.iter().enumerate() {
            self.f0[k] = force_w[e.port.0 as usize];
        }
        self.s.fill(Matrix3::zeros());
    }

    /// Number of ends.
    pub(crate) fn len(&self) -> usize {
        self.ends.len()
    }

    /// The port of end `k` if it is an acceleration-dependent end of `edge`.
    pub(crate) fn probe(&self, edge: usize, k: usize) -> Option<PortId> {
        let e = &self.ends[k];
        (e.edge == edge && e.responsive).then_some(e.port)
    }

    /// The probe size [m/s^2].
    pub(crate) fn probe_size(&self) -> f64 {
        PROBE
    }

    /// Column `j` of S for the ends of `edge` against end `r`, from the port loads after a probe
    /// of `PROBE` along axis j at r.
    pub(crate) fn record_probe(
        &mut self,
        edge: usize,
        r: usize,
        j: usize,
        force_w: &[Vector3<f64>],
    ) {
        let n = self.ends.len();
        for q in 0..n {
            if self.ends[q].edge != edge {
                continue;
            }
            let p = self.ends[q].port.0 as usize;
            let df = (force_w[p] - self.f0[q]) / PROBE;
            self.s[q * n + r].set_column(j, &df);
        }
    }

    /// Solves (I - S M) f = f0 for the forces at the ends. `None` when the system is
    /// singular or its solution not finite.
    pub(crate) fn solve(&mut self) -> Option<()> {
        let n = self.ends.len();
        // A = I - S M, block (q, q') = -sum_r S[q][r] M[r][q']
        for q in 0..n {
            for qq in 0..n {
                let mut blk = Matrix3::zeros();
                for r in 0..n {
                    let s = &self.s[q * n + r];
                    if *s != Matrix3::zeros() {
                        blk -= s * self.w[r * n + qq];
                    }
                }
                if q == qq {
                    blk += Matrix3::identity();
                }
                for i in 0..3 {
                    for j in 0..3 {
                        self.a.set(3 * q + i, 3 * qq + j, blk[(i, j)]);
                    }
                }
            }
            for i in 0..3 {
                self.x[3 * q + i] = self.f0[q][i];
            }
        }
        self.lu.factor(&self.a).ok()?;
        self.lu.solve(&mut self.x);
        if !self.x.iter().all(|v| v.is_finite()) {
            return None;
        }
        for q in 0..n {
            self.f[q] = Vector3::new(self.x[3 * q], self.x[3 * q + 1], self.x[3 * q + 2]);
        }
        Some(())
    }

    /// The da [m/s^2] to publish at each acceleration-dependent end's port, from the solved
    /// forces: (port, da).
    pub(crate) fn accelerations(&self) -> impl Iterator<Item = (PortId, Vector3<f64>)> + '_ {
        let n = self.ends.len();
        (0..n).filter(|&r| self.ends[r].responsive).map(move |r| {
            let mut da = Vector3::zeros();
            for q in 0..n {
                da += self.w[r * n + q] * self.f[q];
            }
            (self.ends[r].port, da)
        })
    }

    /// The ends: (port, edge component, whether acceleration-dependent).
    pub(crate) fn ends(&self) -> impl Iterator<Item = (PortId, usize, bool)> + '_ {
        self.ends.iter().map(|e| (e.port, e.edge, e.responsive))
    }

    /// The number of acceleration-dependent ends (three unknowns each in the block
    /// Jacobian: the da published at their ports).
    pub(crate) fn responsive_len(&self) -> usize {
        self.ends.iter().filter(|e| e.responsive).count()
    }

    /// The da of the last [`Coupling::solve`] at each acceleration-dependent end, three
    /// entries each, in the order of [`Coupling::accelerations`], into `out`.
    pub(crate) fn solved_accelerations(&self, out: &mut [f64]) {
        for (k, (_, da)) in self.accelerations().enumerate() {
            out[3 * k..3 * k + 3].copy_from_slice(da.as_slice());
        }
    }

    /// Adds `da` (three entries per acceleration-dependent end, that order) to the published
    /// accelerations of their ports.
    pub(crate) fn publish_accelerations(
        &self,
        da: &[f64],
        kinematics: &mut [undertow_core::PortKinematics],
    ) {
        let ends = self.ends.iter().filter(|e| e.responsive);
        for (k, e) in ends.enumerate() {
            kinematics[e.port.0 as usize].a_w +=
                Vector3::new(da[3 * k], da[3 * k + 1], da[3 * k + 2]);
        }
    }

    /// The map whose fixed point the coupling solves, at the port loads `force_w` (each end's
    /// force: its port's load): `g_r = sum_q W_rq f_q`, the da that end r's port
    /// must be given, three entries per acceleration-dependent end, into `out`. Uses the
    /// inverse masses of the last [`Coupling::update_masses`].
    pub(crate) fn fixed_point(&self, force_w: &[Vector3<f64>], out: &mut [f64]) {
        let n = self.ends.len();
        for (k, r) in (0..n).filter(|&r| self.ends[r].responsive).enumerate() {
            let mut da = Vector3::zeros();
            for q in 0..n {
                da += self.w[r * n + q] * force_w[self.ends[q].port.0 as usize];
            }
            out[3 * k..3 * k + 3].copy_from_slice(da.as_slice());
        }
    }
}
