//! The frozen scene: one state vector, the coupled right-hand side.

use nalgebra::Vector3;

use crate::coupling::Coupling;
use undertow_core::{Component, Env, InputError, PortId, PortTension, Ports, RhsError, Role};
use undertow_ode::{BandBlock, BlockJacobian, BlockLayout, OdeSystem, SchurSolve};

/// The shape of one component: its index and its points \[m\], world frame, each with a flag
/// that is false for an inactive point (an element coiled on a winch).
pub type Shape = (usize, Vec<(Vector3<f64>, bool)>);

/// A finished scene (model + the data one evaluation works in).
pub struct Graph {
    env: Env,
    components: Vec<Box<dyn Component>>,
    /// start of each component's block in the state vector
    offsets: Vec<usize>,
    nodes: Vec<usize>,
    edges: Vec<usize>,
    ports: Ports,
    dim: usize,
    mask: Vec<bool>,
    columns: Vec<String>,
    col_offsets: Vec<usize>,
    /// derivative buffer for evaluations made only to read outputs
    scratch: Vec<f64>,
    /// ports sharing a body where a force depends on the port's acceleration (none: the
    /// scene pays nothing for it)
    coupling: Option<Coupling>,
    coupling_on: bool,
    /// where each component's per-source force columns start in a row, when the run writes
    /// them (none: rows end with the components' own columns and cost nothing more)
    forces: Option<Vec<std::ops::Range<usize>>>,
    /// whether the implicit scheme may use the block-structured Jacobian (the default)
    blocks_on: bool,
    /// how its Schur complement on the bodies is factorized, and whether bodies whose rows do
    /// not overlap are differenced together (the default)
    schur: SchurSolve,
    coloring_on: bool,
    /// whether the bodies' rows of the tethers' spring-end entries are written in closed form
    /// where every end has one (the default), not differenced
    closed_ends_on: bool,
    /// the block Jacobian's plan and buffers, made at its first evaluation
    plan: Option<BlockPlan>,
}

/// What [`Graph`]'s block Jacobian evaluates (made once, at its first call).
#[derive(Clone)]
struct BlockPlan {
    /// each band block's component and its ports at nodes with a state (bodies)
    bands: Vec<(usize, Vec<PortId>)>,
    /// the dense unknowns' states
    dense: Vec<usize>,
    /// the rows the bodies' entries are read at: the dense states, then the algebraic rows
    rows: Vec<usize>,
    /// the algebraic unknowns (three per acceleration-dependent coupled end: the da published
    /// at its port), their values at (t, y) and a perturbed copy
    algebraic: usize,
    da0: Vec<f64>,
    da: Vec<f64>,
    /// the extended right-hand side (the scene's, then the coupling's fixed-point map g) at
    /// (t, y) and da0, the base of every difference
    base: Vec<f64>,
    yp: Vec<f64>,
    f1: Vec<f64>,
    /// the right-hand side at (t, y) re-evaluated (the base of the bodies' probes)
    f2: Vec<f64>,
    /// per regulated end at a body of the band being written: the end's port and its
    /// tension at (t, y), and (`kc`, the scene's length each, read at the bodies' rows) the
    /// bodies' response to that tension ∂f/∂T
    ends: Vec<(PortId, PortTension)>,
    kc: Vec<f64>,
    /// whether the declared port entries have been checked against the right-hand side
    checked: bool,
    /// per body (a node with a state): its dense columns (indices into `dense`) and the rows
    /// its states can move (its own, its tethers', the bodies at a tether with a regulated
    /// end, the algebraic rows); the body of each dense column
    bodies: Vec<BodyColumns>,
    body_of: Vec<usize>,
    /// the bodies differenced together (no two of one color share a row), and whether the
    /// colors are used: after the first Jacobian, whose columns one at a time showed every
    /// body's column zero outside its rows
    colors: Vec<Vec<usize>>,
    colored: bool,
    /// the spring and LMS end entries of the bands (in the order the bands' loop takes
    /// them), their colors and their values' work space
    probes: Vec<EndProbe>,
    probe_colors: Vec<Vec<usize>>,
    probe_vals: Vec<f64>,
    /// the end entries in closed form ([`Graph::closed_probes`]): per spring end at a body,
    /// where its entries' values go; whether they are used (every end entry one of theirs,
    /// no coupled ends, and the first Jacobian's differences agreeing with them); the ends'
    /// force derivatives and a body's load response, work space
    closed: Vec<ClosedEnd>,
    closed_ok: bool,
    dfs: Vec<Vector3<f64>>,
    resp: Vec<f64>,
    /// per band block: whether its band is a plain one ([`Component::jacobian_bandwidth`],
    /// an LMS tether) that the graph differences itself ([`Graph::plain_band`]), and that
    /// work space: the block's derivative at y and perturbed, its perturbed state, the
    /// ports' loads before (restored before each of its evaluations)
    plain: Vec<bool>,
    pf0: Vec<f64>,
    pf1: Vec<f64>,
    pyp: Vec<f64>,
    loads: Vec<Vector3<f64>>,
}

/// A body's columns in the block Jacobian and the rows they can be non-zero in.
#[derive(Clone)]
struct BodyColumns {
    /// its dense columns
    cols: std::ops::Range<usize>,
    /// the rows of the extended right-hand side its states can move, disjoint ranges
    rows: Vec<std::ops::Range<usize>>,
    /// the components (and `usize::MAX` for the algebraic rows) those rows belong to, sorted
    touch: Vec<usize>,
}

/// One end entry of a band (a tether's state a body at its spring or LMS end sees).
#[derive(Clone)]
struct EndProbe {
    band: usize,
    entry: usize,
    /// its state in the scene
    state: usize,
    /// the dense unknowns whose rows it moves (the bodies at the ports whose force depends
    /// on it, the algebraic unknowns), ascending, and its place in the values
    dense: Vec<std::ops::Range<usize>>,
    at: usize,
    /// the bodies (and `usize::MAX` for the algebraic rows) those are, sorted
    touch: Vec<usize>,
}

/// One spring end of a band at a body, for the end entries in closed form: the force at
/// `port` by the tether's entries ([`Component::port_force_jacobian`]) times the body's
/// response to that force ([`Component::port_load_response`]).
#[derive(Clone)]
struct ClosedEnd {
    /// the tether and the body (component indices) and the port between them
    edge: usize,
    body: usize,
    port: PortId,
    /// the body's dense columns (as [`BodyColumns::cols`])
    cols: std::ops::Range<usize>,
    /// per entry of the end ([`Component::port_force_entries`], in order): where the body's
    /// rows of that entry start in the probes' values
    at: Vec<usize>,
}

/// Greedy coloring of the bodies: each takes the first color none of whose bodies shares a
/// row with it (their `touch` sets meet). Bodies of one color are differenced in one
/// evaluation.
fn color_bodies(bodies: &[BodyColumns]) -> Vec<Vec<usize>> {
    greedy_colors(bodies.iter().map(|b| b.touch.as_slice()))
}

/// Greedy coloring of sets (sorted): each takes the first color none of whose sets meets it.
fn greedy_colors<'a>(sets: impl Iterator<Item = &'a [usize]>) -> Vec<Vec<usize>> {
    let sets: Vec<&[usize]> = sets.collect();
    let meet = |a: &[usize], b: &[usize]| {
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].cmp(&b[j]) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => return true,
            }
        }
        false
    };
    let mut colors: Vec<Vec<usize>> = Vec::new();
    for (b, set) in sets.iter().enumerate() {
        match colors
            .iter_mut()
            .find(|c| c.iter().all(|&o| !meet(sets[o], set)))
        {
            Some(c) => c.push(b),
            None => colors.push(vec![b]),
        }
    }
    colors
}

/// Writes the end entries' values (`plan.probe_vals`, by colored differences or in closed
/// form) into the bodies' rows of their bands, each band's in the order the one-at-a-time
/// differences write them.
fn write_probes(plan: &BlockPlan, jac: &mut BlockJacobian) {
    for probe in &plan.probes {
        let len: usize = probe.dense.iter().map(ExactSizeIterator::len).sum();
        jac.set_coupling_dense(
            probe.band,
            probe.entry,
            &probe.dense,
            &plan.probe_vals[probe.at..probe.at + len],
        );
    }
}

/// The perturbation of entry `y` for the block Jacobian's differences of the whole right-hand
/// side, `sqrt(uround) max(1, |y|)`, rounded so that `y + δ` is exact. Larger than the
/// integrator's (`sqrt(uround max(1e-5, |y|))`, 5e-11 for a velocity at rest): a body's
/// velocity moves tether accelerations built from tensions of kN, whose rounding that
/// perturbation amplifies to a few % of the entry (vessel_cage_rov: 1.4e-2 of J x, against
/// 2e-5 with this one; tests/block_jacobian.rs).
#[inline]
fn perturbation(y: f64) -> f64 {
    let d = f64::EPSILON.sqrt() * y.abs().max(1.0);
    (y + d) - y
}

/// The perturbation of entry `y` for a plain band block's own differences
/// ([`Graph::plain_band`]): the integrator's, Hairer's `sqrt(uround max(1e-5, |y|))` (as the
/// banded Jacobian of one such tether alone and the tethers' augmented bands take it),
/// rounded so that `y + δ` is exact.
#[inline]
fn band_perturbation(y: f64) -> f64 {
    let d = (f64::EPSILON * y.abs().max(1e-5)).sqrt();
    (y + d) - y
}

/// The layout of an edge's plain band ([`Component::jacobian_bandwidth`], an LMS tether: no
/// augmented unknowns) as a band block's: its states in their own order.
fn plain_layout(c: &dyn Component) -> Option<undertow_core::AugmentedLayout> {
    let (kl, ku) = c.jacobian_bandwidth()?;
    let n = c.state_len();
    Some(undertow_core::AugmentedLayout {
        size: n,
        band: (kl, ku),
        states: (0..n).collect(),
    })
}

impl Clone for Graph {
    /// Another run of the same scene: every component copied as it is now (its parameters and
    /// its data), the buffers copied.
    fn clone(&self) -> Self {
        Self {
            env: self.env.clone(),
            components: self.components.iter().map(|c| c.boxed_clone()).collect(),
            offsets: self.offsets.clone(),
            nodes: self.nodes.clone(),
            edges: self.edges.clone(),
            ports: self.ports.clone(),
            dim: self.dim,
            mask: self.mask.clone(),
            columns: self.columns.clone(),
            col_offsets: self.col_offsets.clone(),
            scratch: self.scratch.clone(),
            coupling: self.coupling.clone(),
            coupling_on: self.coupling_on,
            forces: self.forces.clone(),
            blocks_on: self.blocks_on,
            schur: self.schur,
            coloring_on: self.coloring_on,
            closed_ends_on: self.closed_ends_on,
            plan: self.plan.clone(),
        }
    }
}

impl Graph {
    pub(crate) fn new(env: Env, components: Vec<Box<dyn Component>>, n_ports: usize) -> Self {
        let mut offsets = Vec::with_capacity(components.len());
        let mut dim = 0;
        for c in &components {
            offsets.push(dim);
            dim += c.state_len();
        }
        let mut mask = vec![false; dim];
        let mut columns = vec!["t".to_string()];
        let mut col_offsets = Vec::with_capacity(components.len());
        for (c, &o) in components.iter().zip(&offsets) {
            c.kinematic_mask(&mut mask[o..o + c.state_len()]);
            col_offsets.push(columns.len());
            for col in c.columns() {
                columns.push(format!("{}.{}", c.name(), col));
            }
        }
        let nodes = (0..components.len())
            .filter(|&i| components[i].role() == Role::Node)
            .collect();
        let edges = (0..components.len())
            .filter(|&i| components[i].role() == Role::Edge)
            .collect();
        let coupling = Coupling::find(&components, n_ports, dim, &env);
        Self {
            coupling,
            coupling_on: true,
            forces: None,
            blocks_on: true,
            schur: SchurSolve::Auto,
            coloring_on: true,
            closed_ends_on: true,
            plan: None,
            env,
            components,
            offsets,
            nodes,
            edges,
            ports: Ports::new(n_ports),
            dim,
            mask,
            columns,
            col_offsets,
            scratch: vec![0.0; dim],
        }
    }

    /// Whether the scene has ports that share a body and whose forces depend on the port's
    /// acceleration (several tethers with constraint ends at one body), solved together.
    pub fn has_body_coupling(&self) -> bool {
        self.coupling.is_some()
    }

    /// Turns the coupling of such ports through their body off (`false`: each tether's solve
    /// sees the body's response to its own force only) or on again (the default). For
    /// measuring what the coupling changes and costs.
    pub fn set_body_coupling(&mut self, on: bool) {
        self.coupling_on = on;
        // the block Jacobian's plan has the coupling's unknowns or not
        self.plan = None;
    }

    /// Lets the implicit scheme use the block-structured Jacobian (`true`, the default, where
    /// the scene has one: [`OdeSystem::block_jacobian_layout`]) or not (`false`: the dense
    /// finite-difference Jacobian of the whole state), for measuring what it changes. Set
    /// before an integrator is made.
    pub fn set_block_jacobian(&mut self, on: bool) {
        self.blocks_on = on;
    }

    /// How the block Jacobian's Schur complement on the bodies' states is factorized
    /// ([`SchurSolve`]: `Auto`, the default, block-sparse above
    /// [`undertow_ode::DENSE_SCHUR_MAX`] body unknowns), for measuring and testing. Set
    /// before an integrator is made.
    pub fn set_schur_solve(&mut self, schur: SchurSolve) {
        self.schur = schur;
    }

    /// Lets the block Jacobian difference bodies whose rows do not overlap in one evaluation
    /// (`true`, the default: a greedy coloring of the bodies) or each body state alone
    /// (`false`), for measuring and testing.
    pub fn set_body_coloring(&mut self, on: bool) {
        self.coloring_on = on;
        self.plan = None;
    }

    /// Lets the block Jacobian write the bodies' rows of the tethers' spring-end entries in
    /// closed form (`true`, the default, where every end at a body has one: the end spring's
    /// force derivative times the body's response to it, no evaluation) or by differences
    /// (`false`: colored where the bodies are, one column per entry at a body's ports), for
    /// measuring and testing.
    pub fn set_closed_end_entries(&mut self, on: bool) {
        self.closed_ends_on = on;
        self.plan = None;
    }

    /// Whether the block Jacobian's end entries are in closed form, once its first Jacobian
    /// has checked them against their differences; `None` before.
    pub fn closed_end_entries(&self) -> Option<bool> {
        let plan = self.plan.as_ref()?;
        plan.checked.then_some(plan.closed_ok)
    }

    /// The colors the block Jacobian differences the bodies in (bodies per color), once its
    /// plan is made and its first Jacobian has checked them; `None` before, or where the
    /// bodies are differenced one state at a time.
    pub fn body_colors(&self) -> Option<Vec<usize>> {
        let plan = self.plan.as_ref()?;
        (plan.checked && plan.colored).then(|| plan.colors.iter().map(Vec::len).collect())
    }

    /// Lets every component write its augmented Jacobian's blocks in closed form where it has
    /// one (`true`, the default: the exact regulator's tether, `undertow_tether`) or not
    /// (`false`: finite differences), for measuring and testing what it changes
    /// ([`Component::set_analytic_jacobian`]).
    pub fn set_analytic_jacobian(&mut self, on: bool) {
        for c in &mut self.components {
            c.set_analytic_jacobian(on);
        }
    }

    /// Sets the inputs of the component named `name` ([`Component::set_inputs`]: a body's
    /// thruster commands), held until set again; for a controller that runs the graph one
    /// control interval at a time.
    pub fn set_inputs(&mut self, name: &str, values: &[f64]) -> Result<(), InputError> {
        let c = self
            .components
            .iter_mut()
            .find(|c| c.name() == name)
            .ok_or_else(|| InputError::UnknownComponent {
                name: name.to_string(),
            })?;
        c.set_inputs(values)
    }

    /// Sets input `index` ([`Component::input_specs`]) of component `i` (its index in
    /// [`Graph::components`]), held until set again.
    pub fn set_component_input(
        &mut self,
        i: usize,
        index: usize,
        values: &[f64],
    ) -> Result<(), InputError> {
        self.components[i].set_input(index, values)
    }

    /// Forgets input `index` of component `i` ([`Component::clear_input`]).
    pub fn clear_component_input(&mut self, i: usize, index: usize) {
        self.components[i].clear_input(index);
    }

    /// [`Graph::set_component_input`] at time `t` \[s\] ([`Component::set_input_at`]).
    pub fn set_component_input_at(
        &mut self,
        i: usize,
        t: f64,
        index: usize,
        values: &[f64],
    ) -> Result<(), InputError> {
        self.components[i].set_input_at(t, index, values)
    }

    /// The columns of component `i` within an output row ([`Graph::columns`]), its
    /// per-source force columns apart ([`Graph::force_columns`]).
    pub fn component_columns(&self, i: usize) -> std::ops::Range<usize> {
        let o = self.col_offsets[i];
        let end = self
            .col_offsets
            .get(i + 1)
            .copied()
            .unwrap_or(self.base_columns());
        o..end
    }

    /// How many columns a row has without the per-source forces.
    fn base_columns(&self) -> usize {
        match &self.forces {
            Some(f) => f.first().map_or(self.columns.len(), |r| r.start),
            None => self.columns.len(),
        }
    }

    /// Writes the per-source forces of every component in each row from now on (`true`;
    /// docs/outputs.md "Forces per source") or not (`false`, the default: rows end with the
    /// components' own columns). Their columns, `<component>.<column>`
    /// ([`Component::force_columns`]), come after every other column; a body's pull of a port
    /// is named after the tethers attached there. Set-up only (before a run takes its row
    /// length from [`Graph::columns`]).
    pub fn set_force_outputs(&mut self, on: bool) {
        let base = self.base_columns();
        self.columns.truncate(base);
        self.forces = None;
        if !on {
            return;
        }
        let attached = |port: undertow_core::PortId| {
            let names: Vec<&str> = self
                .edges
                .iter()
                .map(|&e| &self.components[e])
                .filter(|c| c.ports().contains(&port))
                .map(|c| c.name())
                .collect();
            if names.is_empty() {
                format!("port{}", port.0)
            } else {
                names.join("+")
            }
        };
        let mut ranges = Vec::with_capacity(self.components.len());
        let mut extra = Vec::new();
        for c in &self.components {
            let start = base + extra.len();
            for col in c.force_columns(&attached) {
                extra.push(format!("{}.{}", c.name(), col));
            }
            ranges.push(start..base + extra.len());
        }
        self.columns.extend(extra);
        self.forces = Some(ranges);
    }

    /// The per-source force columns of component `i` within an output row (empty when the run
    /// does not write them, [`Graph::set_force_outputs`]).
    pub fn force_columns(&self, i: usize) -> std::ops::Range<usize> {
        self.forces.as_ref().map_or(0..0, |f| f[i].clone())
    }

    /// The environment.
    pub fn env(&self) -> &Env {
        &self.env
    }

    /// The components, in the order they were added.
    pub fn components(&self) -> &[Box<dyn Component>] {
        &self.components
    }

    /// The port table as last published.
    pub fn ports(&self) -> &Ports {
        &self.ports
    }

    /// The initial state of the whole scene.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.dim];
        for (c, &o) in self.components.iter().zip(&self.offsets) {
            c.initial_state(&mut y[o..o + c.state_len()]);
        }
        y
    }

    /// Every component's breakpoints, sorted, without duplicates.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self
            .components
            .iter()
            .flat_map(|c| c.breakpoints())
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// Output column names: `t`, then `<component>.<column>`.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    fn block(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i] + self.components[i].state_len()
    }

    /// Stage 1: every node publishes its ports at (t, y).
    pub fn publish(&mut self, t: f64, y: &[f64]) {
        for &i in &self.nodes {
            let r = self.offsets[i]..self.offsets[i] + self.components[i].state_len();
            self.components[i].publish(t, &self.env, &y[r], &mut self.ports);
        }
    }

    /// Evaluates the right-hand side at (t, y) and writes one output row (length
    /// [`Graph::columns`]).
    pub fn output_row(&mut self, t: f64, y: &[f64], row: &mut [f64]) -> Result<(), RhsError> {
        let mut scratch = std::mem::take(&mut self.scratch);
        let r = self.rhs(t, y, &mut scratch);
        self.scratch = scratch;
        r?;
        self.fill_row(t, y, row);
        Ok(())
    }

    /// Writes one output row at (t, y) from the caches of the last evaluation, which must have
    /// been at (t, y) ([`Graph::output_row`] makes one first).
    pub fn fill_row(&self, t: f64, y: &[f64], row: &mut [f64]) {
        row[0] = t;
        for (i, c) in self.components.iter().enumerate() {
            let b = self.offsets[i]..self.offsets[i] + c.state_len();
            c.outputs(t, &y[b.clone()], &mut row[self.component_columns(i)]);
            if let Some(f) = &self.forces {
                c.force_outputs(t, &self.env, &y[b], &self.ports, &mut row[f[i].clone()]);
            }
        }
    }

    /// Lets every component update its running statistics after an accepted step.
    pub fn accepted_step(&mut self, t: f64, y: &[f64]) {
        self.publish(t, y);
        for i in 0..self.components.len() {
            let r = self.block(i);
            self.components[i].accepted_step(t, &y[r], &self.ports);
        }
    }

    /// The shape of every component that has one (tether nodes), after publishing at (t, y):
    /// (component index, positions \[m\] world frame with an active flag).
    pub fn shapes(&mut self, t: f64, y: &[f64], out: &mut Vec<Shape>) {
        self.publish(t, y);
        out.clear();
        for (i, c) in self.components.iter().enumerate() {
            let mut s = Vec::new();
            let b = self.offsets[i]..self.offsets[i] + c.state_len();
            c.shape(t, &y[b], &self.ports, &mut s);
            if !s.is_empty() {
                out.push((i, s));
            }
        }
    }

    /// Each component's summary statistics.
    pub fn summaries(&self) -> Vec<(String, Vec<(String, f64)>)> {
        self.components
            .iter()
            .map(|c| (c.name().to_string(), c.summary()))
            .filter(|(_, s)| !s.is_empty())
            .collect()
    }
}

impl Graph {
    /// Evaluates component `i` into `out` (its block of a derivative vector).
    fn eval(&mut self, i: usize, t: f64, y: &[f64], out: &mut [f64]) -> Result<(), RhsError> {
        let r = self.block(i);
        self.components[i].derivative(t, &self.env, &y[r.clone()], &mut self.ports, &mut out[r])
    }

    /// The right-hand side with the coupling of `cp` (crate::coupling): the other edges, the
    /// coupled edges at the published accelerations, a probe per axis of each of their
    /// acceleration-dependent ends, the coupled system, the coupled edges once more with the
    /// body's response to the other ends' forces published, then the nodes.
    fn coupled_rhs(
        &mut self,
        cp: &mut Coupling,
        t: f64,
        y: &[f64],
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        self.uncoupled_edges(cp, t, y, dydt)?;
        for k in 0..cp.edges.len() {
            self.eval(cp.edges[k], t, y, dydt)?;
        }
        cp.record_base(&self.ports.force_w);
        let h = cp.probe_size();
        let mut scratch = std::mem::take(&mut cp.scratch);
        for k in 0..cp.edges.len() {
            let e = cp.edges[k];
            for end in 0..cp.len() {
                let Some(port) = cp.probe(e, end) else {
                    continue;
                };
                let p = port.0 as usize;
                for j in 0..3 {
                    self.ports.force_w.copy_from_slice(&cp.before);
                    let saved = self.ports.kinematics[p].a_w;
                    self.ports.kinematics[p].a_w[j] += h;
                    let r = self.eval(e, t, y, &mut scratch);
                    self.ports.kinematics[p].a_w = saved;
                    if let Err(err) = r {
                        cp.scratch = scratch;
                        return Err(err);
                    }
                    cp.record_probe(e, end, j, &self.ports.force_w);
                }
            }
        }
        cp.scratch = scratch;
        cp.solve().ok_or_else(|| RhsError {
            message: format!(
                "t = {t} s: the coupling of the tether ends through their bodies is singular"
            ),
        })?;
        self.ports.force_w.copy_from_slice(&cp.before);
        for (port, da) in cp.accelerations() {
            self.ports.kinematics[port.0 as usize].a_w += da;
        }
        for k in 0..cp.edges.len() {
            self.eval(cp.edges[k], t, y, dydt)?;
        }
        self.eval_nodes(t, y, dydt)
    }

    /// The start of an evaluation with the coupling `cp`: the edges it does not couple, the
    /// port loads they leave (`cp.before`), the coupled bodies' cross inverse masses.
    fn uncoupled_edges(
        &mut self,
        cp: &mut Coupling,
        t: f64,
        y: &[f64],
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        for k in 0..self.edges.len() {
            let i = self.edges[k];
            if !cp.edges.contains(&i) {
                self.eval(i, t, y, dydt)?;
            }
        }
        cp.before.copy_from_slice(&self.ports.force_w);
        cp.update_masses(&self.components, &self.offsets, &self.env, y);
        Ok(())
    }

    /// Stage 3: every node's derivative from the loads at its ports.
    fn eval_nodes(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        for k in 0..self.nodes.len() {
            let i = self.nodes[k];
            self.eval(i, t, y, dydt)?;
        }
        Ok(())
    }
}

impl OdeSystem for Graph {
    fn dim(&self) -> usize {
        self.dim
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self.publish(t, y);
        self.ports.clear_loads();
        if self.coupling_on {
            if let Some(mut cp) = self.coupling.take() {
                let r = self.coupled_rhs(&mut cp, t, y, dydt);
                self.coupling = Some(cp);
                return r;
            }
        }
        for &i in &self.edges {
            let r = self.offsets[i]..self.offsets[i] + self.components[i].state_len();
            self.components[i].derivative(
                t,
                &self.env,
                &y[r.clone()],
                &mut self.ports,
                &mut dydt[r],
            )?;
        }
        for &i in &self.nodes {
            let r = self.offsets[i]..self.offsets[i] + self.components[i].state_len();
            self.components[i].derivative(
                t,
                &self.env,
                &y[r.clone()],
                &mut self.ports,
                &mut dydt[r],
            )?;
        }
        Ok(())
    }

    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(&self.mask)
    }

    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        // Banded only when one component owns the whole state (e.g. one LMS tether between
        // points); the blocks of several components couple through their ports.
        let mut with_state = self.components.iter().filter(|c| c.state_len() > 0);
        match (with_state.next(), with_state.next()) {
            (Some(c), None) => c.jacobian_bandwidth(),
            _ => None,
        }
    }

    fn augmented_jacobian_layout(&self) -> Option<undertow_core::AugmentedLayout> {
        let mut with_state = self.components.iter().filter(|c| c.state_len() > 0);
        match (with_state.next(), with_state.next()) {
            (Some(c), None) if c.state_len() == self.dim => c.augmented_jacobian_layout(),
            _ => None,
        }
    }

    fn augmented_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        jac: &mut undertow_core::BandMatrix,
    ) -> Result<Option<u64>, RhsError> {
        // the ports were published for (t, y) by the evaluation just made
        let Some(i) = self.components.iter().position(|c| c.state_len() > 0) else {
            return Ok(None);
        };
        if self.components[i].state_len() != y.len() {
            return Ok(None);
        }
        self.components[i].augmented_jacobian(t, &self.env, y, &mut self.ports, jac)
    }

    fn block_jacobian_layout(&self) -> Option<BlockLayout> {
        self.block_layout()
    }

    fn block_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &[f64],
        jac: &mut BlockJacobian,
    ) -> Result<Option<u64>, RhsError> {
        if self.plan.is_none() {
            let Some(plan) = self.block_plan() else {
                return Ok(None);
            };
            self.plan = Some(plan);
        }
        let mut plan = self.plan.take().expect("made above");
        let r = self.block_columns(&mut plan, t, y, f0, jac);
        self.plan = Some(plan);
        r
    }

    fn describe(&self, index: usize) -> String {
        for (i, c) in self.components.iter().enumerate() {
            let r = self.block(i);
            if r.contains(&index) {
                return c.describe(index - r.start);
            }
        }
        format!("state[{index}]")
    }
}

/// The block-structured Jacobian (docs/model.md, "Several components in one implicit solve").
impl Graph {
    /// The component owning port `p` if it has a state (a body), else `None`.
    fn state_owner(&self, p: PortId) -> Option<usize> {
        self.nodes.iter().copied().find(|&i| {
            self.components[i].state_len() > 0 && self.components[i].ports().contains(&p)
        })
    }

    /// The block layout: every tether a band block (its augmented Jacobian, or its plain band
    /// where it has no augmented unknowns: an LMS tether), every body's state dense, three
    /// algebraic unknowns per acceleration-dependent end coupled through a body; `None`
    /// unless the scene has at least two components with a state, every state-owning edge
    /// one of those bands, every edge end at a body one whose force depends on a few of the
    /// edge's entries ([`Component::port_force_entries`]: springs, LMS end links) or a
    /// regulated end link ([`Component::port_tension`]), every acceleration-dependent
    /// coupled end a regulated end link. The dense unknowns are grouped by body (the
    /// algebraic ones a group of their own, linked with every body), each band seeing the
    /// bodies at its ports (and the algebraic group): the Schur complement is block-sparse in
    /// the bodies ([`SchurSolve`]); its size is bounded by the Newton matrix's memory limit,
    /// refused with an error when the integrator is made.
    fn block_layout(&self) -> Option<BlockLayout> {
        if !self.blocks_on {
            return None;
        }
        // coupled ends: every acceleration-dependent one a regulated end link (its force
        // T_c e_c), its da an algebraic unknown of the block Jacobian; the others (springs
        // and LMS end links at the same body: their forces are functions of the state,
        // checked with every edge below) enter the bodies' rows as any end does
        let algebraic = match (&self.coupling, self.coupling_on) {
            (Some(cp), true) => {
                let tension = cp.ends().all(|(p, e, responsive)| {
                    !responsive || self.components[e].port_tension(p).is_some()
                });
                if !tension {
                    return None;
                }
                3 * cp.responsive_len()
            }
            _ => 0,
        };
        let with_state: Vec<usize> = (0..self.components.len())
            .filter(|&i| self.components[i].state_len() > 0)
            .collect();
        if with_state.len() < 2 {
            return None;
        }
        // each body's group: its index among the nodes with a state
        let group_of = |i: usize| {
            self.nodes
                .iter()
                .filter(|&&k| self.components[k].state_len() > 0)
                .position(|&k| k == i)
        };
        let bodies = self
            .nodes
            .iter()
            .filter(|&&k| self.components[k].state_len() > 0)
            .count();
        let alg_group = (algebraic > 0).then_some(bodies);
        let (mut bands, mut dense, mut groups) = (Vec::new(), Vec::new(), Vec::new());
        for i in with_state {
            let c = &self.components[i];
            match c.role() {
                Role::Edge => {
                    let layout = match c.augmented_jacobian_layout() {
                        Some(l) => l,
                        None => plain_layout(c.as_ref())?,
                    };
                    for p in c.ports() {
                        let spring = !c.force_depends_on_acceleration(p)
                            && c.port_force_entries(p).is_some();
                        if self.state_owner(p).is_some() && !spring && c.port_tension(p).is_none() {
                            return None;
                        }
                    }
                    let mut seen: Vec<usize> = c
                        .ports()
                        .into_iter()
                        .filter_map(|p| self.state_owner(p).and_then(group_of))
                        .chain(alg_group)
                        .collect();
                    seen.sort_unstable();
                    seen.dedup();
                    bands.push(BandBlock {
                        start: self.offsets[i],
                        layout,
                        groups: seen,
                    });
                }
                Role::Node => {
                    dense.extend(self.block(i));
                    groups.push(c.state_len());
                }
            }
        }
        if algebraic > 0 {
            groups.push(algebraic);
        }
        let links = alg_group.map_or_else(Vec::new, |a| (0..bodies).map(|b| (b, a)).collect());
        (!bands.is_empty()).then_some(BlockLayout {
            bands,
            dense,
            algebraic,
            groups,
            links,
            schur: self.schur,
        })
    }

    /// The plan of [`Graph::block_layout`] with its buffers.
    fn block_plan(&self) -> Option<BlockPlan> {
        let layout = self.block_layout()?;
        let bands: Vec<(usize, Vec<PortId>)> = layout
            .bands
            .iter()
            .map(|b| {
                let i = self
                    .offsets
                    .iter()
                    .position(|&o| o == b.start)
                    .expect("a block");
                let i = (i..self.components.len())
                    .find(|&k| self.components[k].state_len() > 0)
                    .expect("a block");
                let ports = self.components[i]
                    .ports()
                    .into_iter()
                    .filter(|&p| self.state_owner(p).is_some())
                    .collect();
                (i, ports)
            })
            .collect();
        let ext = self.dim + layout.algebraic;
        let rows = layout.dense.iter().copied().chain(self.dim..ext).collect();
        let plain: Vec<bool> = bands
            .iter()
            .map(|&(i, _)| self.components[i].augmented_jacobian_layout().is_none())
            .collect();
        let longest = bands
            .iter()
            .zip(&plain)
            .filter(|(_, &p)| p)
            .map(|(&(i, _), _)| self.components[i].state_len())
            .max()
            .unwrap_or(0);
        let (bodies, body_of) = self.body_columns(&layout);
        let colors = if self.coloring_on {
            color_bodies(&bodies)
        } else {
            (0..bodies.len()).map(|b| vec![b]).collect()
        };
        let (probes, probe_vals) = self.end_probes(&layout, &bands, &bodies);
        let probe_colors = greedy_colors(probes.iter().map(|p| p.touch.as_slice()));
        let distinct = {
            let mut seen: Vec<(usize, usize)> = probes.iter().map(|p| (p.band, p.entry)).collect();
            seen.sort_unstable();
            seen.windows(2).all(|w| w[0] != w[1])
        };
        let colored = self.coloring_on && distinct;
        let closed = self.closed_ends(&layout, &bands, &bodies, &probes);
        let closed_ok = self.closed_ends_on && distinct && closed.is_some();
        let closed = closed.unwrap_or_default();
        let widest = bands
            .iter()
            .flat_map(|(i, ports)| {
                ports
                    .iter()
                    .filter_map(|&p| self.components[*i].port_force_entries(p))
            })
            .map(|e| e.len())
            .max()
            .unwrap_or(0);
        let body_len = bodies.iter().map(|b| b.cols.len()).max().unwrap_or(0);
        Some(BlockPlan {
            closed,
            closed_ok,
            dfs: vec![Vector3::zeros(); widest],
            resp: vec![0.0; 3 * body_len],
            bodies,
            body_of,
            colors,
            colored,
            probes,
            probe_colors,
            probe_vals,
            bands,
            dense: layout.dense,
            rows,
            algebraic: layout.algebraic,
            da0: vec![0.0; layout.algebraic],
            da: vec![0.0; layout.algebraic],
            base: vec![0.0; ext],
            yp: vec![0.0; self.dim],
            f1: vec![0.0; ext],
            f2: vec![0.0; ext],
            ends: Vec::new(),
            kc: Vec::new(),
            checked: false,
            plain,
            pf0: vec![0.0; longest],
            pf1: vec![0.0; longest],
            pyp: vec![0.0; longest],
            loads: vec![Vector3::zeros(); self.ports.force_w.len()],
        })
    }

    /// Each body's dense columns and the rows they can be non-zero in (for the colored
    /// differences, [`Graph::colored_columns`]): its own states; every edge at its ports (an
    /// edge without a state or with a regulated end at a port: the bodies at its ports too,
    /// whose rows see it through its tension); the algebraic rows. And the body of each
    /// dense column.
    fn body_columns(&self, layout: &BlockLayout) -> (Vec<BodyColumns>, Vec<usize>) {
        let ext = self.dim + layout.algebraic;
        let mut bodies = Vec::new();
        let mut body_of = Vec::with_capacity(layout.dense.len() + layout.algebraic);
        let mut at = 0;
        for &i in &self.nodes {
            let n = self.components[i].state_len();
            if n == 0 {
                continue;
            }
            let mine = self.components[i].ports();
            let mut touch = vec![i];
            for &e in &self.edges {
                let c = &self.components[e];
                let ports = c.ports();
                if !ports.iter().any(|p| mine.contains(p)) {
                    continue;
                }
                touch.push(e);
                if c.state_len() == 0 || ports.iter().any(|&p| c.port_tension(p).is_some()) {
                    touch.extend(ports.iter().filter_map(|&p| self.state_owner(p)));
                }
            }
            touch.sort_unstable();
            touch.dedup();
            let mut rows: Vec<std::ops::Range<usize>> = touch
                .iter()
                .map(|&k| self.block(k))
                .filter(|r| !r.is_empty())
                .collect();
            if layout.algebraic > 0 {
                rows.push(self.dim..ext);
                touch.push(usize::MAX);
            }
            body_of.extend(std::iter::repeat_n(bodies.len(), n));
            bodies.push(BodyColumns {
                cols: at..at + n,
                rows,
                touch,
            });
            at += n;
        }
        (bodies, body_of)
    }

    /// The spring and LMS end entries of the bands at bodies ([`Component::port_force_entries`])
    /// in the bands' order, each with the bodies whose rows it moves (its port's; the
    /// algebraic rows too), and the work space of their values.
    fn end_probes(
        &self,
        layout: &BlockLayout,
        bands: &[(usize, Vec<PortId>)],
        bodies: &[BodyColumns],
    ) -> (Vec<EndProbe>, Vec<f64>) {
        let nd_states = layout.dense.len();
        let body_at = |p: PortId| {
            let owner = self.state_owner(p)?;
            let start = self.offsets[owner];
            let d = layout.dense.iter().position(|&s| s == start)?;
            bodies.iter().position(|b| b.cols.start == d)
        };
        let (mut probes, mut at) = (Vec::new(), 0);
        for (k, (i, ports)) in bands.iter().enumerate() {
            let c = &self.components[*i];
            if ports.iter().any(|&p| c.port_tension(p).is_some()) {
                continue;
            }
            for &p in ports {
                let Some(e) = c.port_force_entries(p) else {
                    continue;
                };
                for j in e {
                    let mut touch: Vec<usize> = ports
                        .iter()
                        .filter(|&&q| c.port_force_entries(q).is_some_and(|r| r.contains(&j)))
                        .filter_map(|&q| body_at(q))
                        .collect();
                    touch.sort_unstable();
                    touch.dedup();
                    let mut dense: Vec<std::ops::Range<usize>> =
                        touch.iter().map(|&b| bodies[b].cols.clone()).collect();
                    if layout.algebraic > 0 {
                        dense.push(nd_states..nd_states + layout.algebraic);
                        touch.push(usize::MAX);
                    }
                    let len: usize = dense.iter().map(ExactSizeIterator::len).sum();
                    probes.push(EndProbe {
                        band: k,
                        entry: j,
                        state: self.offsets[*i] + j,
                        dense,
                        at,
                        touch,
                    });
                    at += len;
                }
            }
        }
        (probes, vec![0.0; at])
    }

    /// The spring ends of the bands at bodies whose entries [`Graph::end_probes`] lists, for
    /// the end entries in closed form ([`Graph::closed_probes`]); `None` where some end entry
    /// cannot be written so: the scene has coupled ends (their algebraic rows see the ends
    /// too), or an entry is not found once among the probes.
    fn closed_ends(
        &self,
        layout: &BlockLayout,
        bands: &[(usize, Vec<PortId>)],
        bodies: &[BodyColumns],
        probes: &[EndProbe],
    ) -> Option<Vec<ClosedEnd>> {
        if layout.algebraic > 0 {
            return None;
        }
        let mut ends = Vec::new();
        for (k, (i, ports)) in bands.iter().enumerate() {
            let c = &self.components[*i];
            if ports.iter().any(|&p| c.port_tension(p).is_some()) {
                continue;
            }
            for &port in ports {
                let Some(e) = c.port_force_entries(port) else {
                    continue;
                };
                let body = self.state_owner(port)?;
                let start = self.offsets[body];
                let d = layout.dense.iter().position(|&s| s == start)?;
                let b = bodies.iter().position(|b| b.cols.start == d)?;
                let mut at = Vec::with_capacity(e.len());
                for j in e {
                    let mut found = probes.iter().filter(|p| p.band == k && p.entry == j);
                    let (probe, None) = (found.next()?, found.next()) else {
                        return None;
                    };
                    // the body's rows among the probe's values
                    let mut off = probe.at;
                    for r in &probe.dense {
                        if *r == bodies[b].cols {
                            break;
                        }
                        off += r.len();
                    }
                    at.push(off);
                }
                ends.push(ClosedEnd {
                    edge: *i,
                    body,
                    port,
                    cols: bodies[b].cols.clone(),
                    at,
                });
            }
        }
        Some(ends)
    }

    /// The bodies' rows of the end entries in closed form at `y` into the probes' values
    /// (laid out as [`Graph::colored_probes`] leaves them): per spring end, ∂F/∂y_j of its
    /// force F at the port by each end entry j ([`Component::port_force_jacobian`], from the
    /// caches of the evaluation at (t, y)) times the body's response to F
    /// ([`Component::port_load_response`]), summed where an entry is at two ends. No
    /// evaluation. `false` where an end or a body gives none (nothing to use).
    fn closed_probes(&self, plan: &mut BlockPlan, y: &[f64]) -> bool {
        plan.probe_vals.fill(0.0);
        for ce in &plan.closed {
            let edge = &self.components[ce.edge];
            let dfs = &mut plan.dfs[..ce.at.len()];
            if !edge.port_force_jacobian(ce.port, dfs) {
                return false;
            }
            let body = &self.components[ce.body];
            let nb = body.state_len();
            let resp = &mut plan.resp[..3 * nb];
            if !body.port_load_response(&self.env, &y[self.block(ce.body)], ce.port, resp) {
                return false;
            }
            let (rx, rest) = resp.split_at(nb);
            let (ry, rz) = rest.split_at(nb);
            for (v, &at) in dfs.iter().zip(&ce.at) {
                if *v == Vector3::zeros() {
                    continue;
                }
                let vals = &mut plan.probe_vals[at..at + nb];
                for (r, val) in vals.iter_mut().enumerate() {
                    *val += rx[r] * v.x + ry[r] * v.y + rz[r] * v.z;
                }
            }
        }
        true
    }

    /// Whether the column just differenced along entry `j` of band `k` (in `plan.f1`) agrees
    /// with its closed form in `plan.probe_vals` ([`Graph::closed_probes`]) in the rows of
    /// every body at an end it is an entry of: within `CLOSED_TOL` of the largest entry of
    /// that end in that body's rows (its every entry's, closed form, or this column's:
    /// forward differences at [`perturbation`]'s step err by about 1e-6 of that on a spring
    /// link of a metre, also in a direction where the entry itself is nearly zero), and zero
    /// in the rows of bodies not at its ports.
    fn closed_probe_agrees(&self, plan: &BlockPlan, k: usize, j: usize) -> bool {
        /// Agreement asked of the first Jacobian's differences with the closed form.
        const CLOSED_TOL: f64 = 1e-3;
        let i = plan.bands[k].0;
        for ce in plan.closed.iter().filter(|ce| ce.edge == i) {
            let Some(e) = self.components[i].port_force_entries(ce.port) else {
                return false;
            };
            if !e.contains(&j) {
                continue;
            }
            let nb = ce.cols.len();
            let mut scale = ce
                .at
                .iter()
                .flat_map(|&a| &plan.probe_vals[a..a + nb])
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let mut worst = 0.0f64;
            let mine = &plan.probe_vals[ce.at[j - e.start]..ce.at[j - e.start] + nb];
            for (d, &c) in ce.cols.clone().zip(mine) {
                let a = plan.f1[plan.rows[d]];
                scale = scale.max(a.abs());
                worst = worst.max((a - c).abs());
            }
            if worst.is_nan() || worst > CLOSED_TOL * scale {
                return false;
            }
        }
        self.probe_holds(plan, k, j)
    }

    /// The extended right-hand side at (t, `y`) into `out` (the scene's length plus the
    /// algebraic unknowns'): without coupled ends the scene's right-hand side; with them, the
    /// scene's with the coupled ends' da held at `da` (no coupling solve: the other edges, the
    /// coupled edges with `da` published at their ports, the nodes), then the coupling's
    /// fixed-point map g (docs/model.md, "Several components in one implicit solve"). At the
    /// da the coupling solves for, the scene's part is its right-hand side.
    fn extended_rhs(
        &mut self,
        t: f64,
        y: &[f64],
        da: &[f64],
        out: &mut [f64],
    ) -> Result<(), RhsError> {
        if da.is_empty() {
            return self.rhs(t, y, &mut out[..self.dim]);
        }
        let mut cp = self.coupling.take().expect("coupled ends");
        let r = self.fixed_rhs(&mut cp, t, y, da, out);
        self.coupling = Some(cp);
        r
    }

    /// [`Graph::extended_rhs`] with the coupling `cp`.
    fn fixed_rhs(
        &mut self,
        cp: &mut Coupling,
        t: f64,
        y: &[f64],
        da: &[f64],
        out: &mut [f64],
    ) -> Result<(), RhsError> {
        let dim = self.dim;
        let (dydt, g) = out.split_at_mut(dim);
        self.publish(t, y);
        self.ports.clear_loads();
        self.uncoupled_edges(cp, t, y, dydt)?;
        cp.publish_accelerations(da, &mut self.ports.kinematics);
        for k in 0..cp.edges.len() {
            self.eval(cp.edges[k], t, y, dydt)?;
        }
        self.eval_nodes(t, y, dydt)?;
        cp.fixed_point(&self.ports.force_w, g);
        Ok(())
    }

    /// One forward-difference column of the extended right-hand side along the entries
    /// `cols` of `y` perturbed together (da held at `plan.da0`), into `plan.f1`, against
    /// `plan.base` (as differences divided by each entry's perturbation when `cols` is one
    /// entry). `plan.yp` holds `y` on return.
    fn difference(
        &mut self,
        plan: &mut BlockPlan,
        t: f64,
        y: &[f64],
        cols: std::ops::Range<usize>,
    ) -> Result<(), RhsError> {
        for j in cols.clone() {
            plan.yp[j] = y[j] + perturbation(y[j]);
        }
        let inv = if cols.len() == 1 {
            1.0 / (plan.yp[cols.start] - y[cols.start])
        } else {
            1.0
        };
        let r = self.extended_at(plan, t);
        plan.yp[cols.clone()].copy_from_slice(&y[cols]);
        for (a, b) in plan.f1.iter_mut().zip(&plan.base) {
            *a = (*a - b) * inv;
        }
        r
    }

    /// The extended right-hand side at `plan.yp` with the da held at `plan.da0`, into
    /// `plan.f1`.
    fn extended_at(&mut self, plan: &mut BlockPlan, t: f64) -> Result<(), RhsError> {
        let (mut f1, da0, yp) = (
            std::mem::take(&mut plan.f1),
            std::mem::take(&mut plan.da0),
            std::mem::take(&mut plan.yp),
        );
        let r = self.extended_rhs(t, &yp, &da0, &mut f1);
        (plan.f1, plan.da0, plan.yp) = (f1, da0, yp);
        r
    }

    /// Writes the block Jacobian at (t, y), f0 = f(t, y) just evaluated: each tether's
    /// augmented block (its own, ports fixed), then the whole right-hand side's columns of
    /// the bodies' states (and of the coupled ends' da, held fixed elsewhere), then the
    /// bodies' rows of the tether entries and tensions their ports see.
    fn block_columns(
        &mut self,
        plan: &mut BlockPlan,
        t: f64,
        y: &[f64],
        f0: &[f64],
        jac: &mut BlockJacobian,
    ) -> Result<Option<u64>, RhsError> {
        let mut evals = 0;
        // the end entries in closed form first: they read the tethers' caches at (t, y)
        let closed = plan.closed_ok && self.closed_probes(plan, y);
        if !plan.checked && !closed {
            plan.closed_ok = false;
        }
        // the tethers' own blocks: they read the caches of the evaluation at (t, y)
        for k in 0..plan.bands.len() {
            let i = plan.bands[k].0;
            if plan.plain[k] {
                evals += self.plain_band(plan, i, t, y, jac.band_mut(k))?;
                continue;
            }
            let r = self.block(i);
            match self.components[i].augmented_jacobian(
                t,
                &self.env,
                &y[r],
                &mut self.ports,
                jac.band_mut(k),
            )? {
                Some(e) => evals += e,
                None => return Ok(None),
            }
        }
        plan.yp.copy_from_slice(y);
        if plan.algebraic > 0 {
            // the da the coupling solved for at (t, y) (the evaluation of f0 the last), and
            // the extended right-hand side there
            let cp = self.coupling.as_ref().expect("coupled ends");
            cp.solved_accelerations(&mut plan.da0);
            let (mut base, da0) = (
                std::mem::take(&mut plan.base),
                std::mem::take(&mut plan.da0),
            );
            let r = self.extended_rhs(t, y, &da0, &mut base);
            (plan.base, plan.da0) = (base, da0);
            r?;
            evals += 1;
        } else {
            plan.base.copy_from_slice(f0);
        }
        if plan.checked && plan.colored {
            evals += self.colored_columns(plan, t, y, jac)?;
        } else {
            for c in 0..plan.dense.len() {
                let j = plan.dense[c];
                self.difference(plan, t, y, j..j + 1)?;
                evals += 1;
                if !plan.checked {
                    // the body's column must be zero outside its rows for the colors to hold
                    let rows = &plan.bodies[plan.body_of[c]].rows;
                    let inside = |r: usize| rows.iter().any(|g| g.contains(&r));
                    let outside = plan
                        .f1
                        .iter()
                        .enumerate()
                        .any(|(r, &v)| v != 0.0 && !inside(r));
                    if outside {
                        plan.colored = false;
                    }
                }
                jac.set_dense_column(c, &plan.f1);
            }
        }
        for c in 0..plan.algebraic {
            // the coupled ends' da: the scene with one of them moved, y held
            plan.da.copy_from_slice(&plan.da0);
            let h = perturbation(plan.da0[c]);
            plan.da[c] += h;
            let (mut f1, da) = (std::mem::take(&mut plan.f1), std::mem::take(&mut plan.da));
            let r = self.extended_rhs(t, y, &da, &mut f1);
            let inv = 1.0 / (da[c] - plan.da0[c]);
            (plan.f1, plan.da) = (f1, da);
            r?;
            evals += 1;
            for (a, b) in plan.f1.iter_mut().zip(&plan.base) {
                *a = (*a - b) * inv;
            }
            jac.set_dense_column(plan.dense.len() + c, &plan.f1);
        }
        for k in 0..plan.bands.len() {
            let i = plan.bands[k].0;
            if plan.bands[k]
                .1
                .iter()
                .any(|&p| self.components[i].port_tension(p).is_some())
            {
                match self.regulated_ends(plan, k, t, y, jac)? {
                    Some(e) => evals += e,
                    None => return Ok(None),
                }
                continue;
            }
            let o = self.offsets[i];
            let n = self.components[i].state_len();
            if plan.checked && (plan.colored || closed) {
                // the end entries' columns are all in closed form or differenced by colors
                // below
                continue;
            }
            for q in 0..plan.bands[k].1.len() {
                let p = plan.bands[k].1[q];
                let Some(e) = self.components[i].port_force_entries(p) else {
                    return Ok(None);
                };
                for j in e {
                    self.difference(plan, t, y, o + j..o + j + 1)?;
                    evals += 1;
                    if !plan.checked && !self.probe_holds(plan, k, j) {
                        plan.colored = false;
                    }
                    if !plan.checked && closed && !self.closed_probe_agrees(plan, k, j) {
                        plan.closed_ok = false;
                    }
                    jac.set_coupling_column(k, j, &plan.f1);
                }
            }
            if !plan.checked {
                // every other entry of the tether moved at once must leave the bodies' rows
                // as they were: else the port entries are not all the bodies see
                let mut seen = vec![false; n];
                for &p in &plan.bands[k].1 {
                    if let Some(e) = self.components[i].port_force_entries(p) {
                        seen[e].iter_mut().for_each(|s| *s = true);
                    }
                }
                for j in (0..n).filter(|&j| !seen[j]) {
                    plan.yp[o + j] = y[o + j] + perturbation(y[o + j]);
                }
                let r = self.extended_at(plan, t);
                plan.yp[o..o + n].copy_from_slice(&y[o..o + n]);
                evals += 1;
                let moved = plan.rows.iter().any(|&d| plan.f1[d] != plan.base[d]);
                r?;
                if moved {
                    return Ok(None);
                }
            }
        }
        if plan.checked && closed {
            write_probes(plan, jac);
        } else if plan.checked && plan.colored {
            evals += self.colored_probes(plan, t, y, jac)?;
        }
        plan.checked = true;
        if jac.outside() > 0 {
            // an entry the layout has no place for (a body seen by a tether not at it)
            return Ok(None);
        }
        Ok(Some(evals))
    }

    /// Whether the column just differenced along entry `j` of band `k` (a spring or LMS end
    /// entry, in `plan.f1`) is zero in every body row outside its probe's
    /// ([`Graph::end_probes`]).
    fn probe_holds(&self, plan: &BlockPlan, k: usize, j: usize) -> bool {
        let Some(probe) = plan.probes.iter().find(|p| p.band == k && p.entry == j) else {
            return false;
        };
        plan.rows
            .iter()
            .enumerate()
            .all(|(d, &r)| plan.f1[r] == 0.0 || probe.dense.iter().any(|g| g.contains(&d)))
    }

    /// The tethers' end entries (spring and LMS ends at bodies) by colored differences:
    /// the entries of one color (no two moving one body's rows) perturbed together in one
    /// evaluation, each read in its own bodies' rows; written in the order the one-at-a-time
    /// differences write them (each band's rows kept in the same order). Returns the
    /// evaluations spent.
    fn colored_probes(
        &mut self,
        plan: &mut BlockPlan,
        t: f64,
        y: &[f64],
        jac: &mut BlockJacobian,
    ) -> Result<u64, RhsError> {
        let mut evals = 0;
        for color in 0..plan.probe_colors.len() {
            for &p in &plan.probe_colors[color] {
                let j = plan.probes[p].state;
                plan.yp[j] = y[j] + perturbation(y[j]);
            }
            let r = self.extended_at(plan, t);
            for &p in &plan.probe_colors[color] {
                let j = plan.probes[p].state;
                plan.yp[j] = y[j];
            }
            r?;
            evals += 1;
            for &p in &plan.probe_colors[color] {
                let probe = &plan.probes[p];
                let inv = 1.0 / perturbation(y[probe.state]);
                let mut at = probe.at;
                for range in &probe.dense {
                    for d in range.clone() {
                        let r = plan.rows[d];
                        plan.probe_vals[at] = (plan.f1[r] - plan.base[r]) * inv;
                        at += 1;
                    }
                }
            }
        }
        write_probes(plan, jac);
        Ok(evals)
    }

    /// The bodies' columns by colored differences: the bodies of one color (no two sharing
    /// a row, [`color_bodies`]) have their k-th state perturbed together in one evaluation,
    /// each column read in its own body's rows. Returns the evaluations spent.
    fn colored_columns(
        &mut self,
        plan: &mut BlockPlan,
        t: f64,
        y: &[f64],
        jac: &mut BlockJacobian,
    ) -> Result<u64, RhsError> {
        let mut evals = 0;
        for color in 0..plan.colors.len() {
            let width = plan.colors[color]
                .iter()
                .map(|&b| plan.bodies[b].cols.len())
                .max()
                .unwrap_or(0);
            for k in 0..width {
                for &b in &plan.colors[color] {
                    let cols = &plan.bodies[b].cols;
                    if k < cols.len() {
                        let j = plan.dense[cols.start + k];
                        plan.yp[j] = y[j] + perturbation(y[j]);
                    }
                }
                let r = self.extended_at(plan, t);
                for &b in &plan.colors[color] {
                    let cols = &plan.bodies[b].cols;
                    if k < cols.len() {
                        let j = plan.dense[cols.start + k];
                        plan.yp[j] = y[j];
                    }
                }
                r?;
                evals += 1;
                for &b in &plan.colors[color] {
                    let body = &plan.bodies[b];
                    if k >= body.cols.len() {
                        continue;
                    }
                    let c = body.cols.start + k;
                    let j = plan.dense[c];
                    let inv = 1.0 / perturbation(y[j]);
                    for range in &body.rows {
                        for r in range.clone() {
                            plan.f1[r] = (plan.f1[r] - plan.base[r]) * inv;
                        }
                    }
                    jac.set_dense_rows(c, &plan.f1, &body.rows);
                }
            }
        }
        Ok(evals)
    }

    /// The own band of component `i`, a plain band block (an LMS tether at bodies): forward
    /// differences of its derivative with the ports held where they were published at
    /// (t, y), columns `kl + ku + 1` apart perturbed together (kl + ku + 2 evaluations of
    /// that component, whatever its length). The ports' loads are restored before each
    /// evaluation (a tether reads its mount's load for its end piece's inertia). Returns
    /// the evaluations spent (each of one component, counted as one).
    fn plain_band(
        &mut self,
        plan: &mut BlockPlan,
        i: usize,
        t: f64,
        y: &[f64],
        jac: &mut undertow_core::BandMatrix,
    ) -> Result<u64, RhsError> {
        let r = self.block(i);
        let (o, n) = (r.start, r.len());
        let (kl, ku) = (jac.kl(), jac.ku());
        let spacing = (kl + ku + 1).min(n.max(1));
        let (f0, f1, yp) = (&mut plan.pf0[..n], &mut plan.pf1[..n], &mut plan.pyp[..n]);
        plan.loads.copy_from_slice(&self.ports.force_w);
        let c = &mut self.components[i];
        c.derivative(t, &self.env, &y[r.clone()], &mut self.ports, f0)?;
        yp.copy_from_slice(&y[r]);
        for g in 0..spacing {
            for j in (g..n).step_by(spacing) {
                yp[j] = y[o + j] + band_perturbation(y[o + j]);
            }
            self.ports.force_w.copy_from_slice(&plan.loads);
            c.derivative(t, &self.env, yp, &mut self.ports, f1)?;
            for j in (g..n).step_by(spacing) {
                let inv = 1.0 / (yp[j] - y[o + j]);
                let (lo, hi) = jac.rows(j);
                for row in lo..=hi {
                    jac.set(row, j, (f1[row] - f0[row]) * inv);
                }
                yp[j] = y[o + j];
            }
        }
        self.ports.force_w.copy_from_slice(&plan.loads);
        c.exact_band_rows(t, &y[o..o + n], &self.ports, jac);
        Ok(spacing as u64 + 1)
    }

    /// The bodies' rows of band `k`, a tether whose ends at bodies are regulated end links
    /// (docs/model.md, "Several components in one implicit solve"): the force at such a port
    /// is `T_c e_c`, T_c one of the tether's augmented unknowns, solved with all its links,
    /// e_c the end link's direction. The bodies' rows (and the coupling's, g = W f) see the
    /// tether through T_c (its column ∂f_d/∂T_c = ∂f_d/∂F_c e_c: the bodies evaluated again
    /// with the port's load moved along e_c, exact, for the force enters linearly) and
    /// through e_c (the end elements' entries at fixed T_c: their whole differences less
    /// ∂f_d/∂T_c dT_c/dy_j, the tension's change read from the tether). Returns the
    /// evaluations spent, `None` where the tether does not fit (the dense fallback).
    fn regulated_ends(
        &mut self,
        plan: &mut BlockPlan,
        k: usize,
        t: f64,
        y: &[f64],
        jac: &mut BlockJacobian,
    ) -> Result<Option<u64>, RhsError> {
        let i = plan.bands[k].0;
        let (o, n) = (self.offsets[i], self.components[i].state_len());
        let ext = plan.base.len();
        // the scene at (t, y) again: the tether's tensions and the ports' loads there
        let (mut f2, da0) = (std::mem::take(&mut plan.f2), std::mem::take(&mut plan.da0));
        let r = self.extended_rhs(t, y, &da0, &mut f2);
        (plan.f2, plan.da0) = (f2, da0);
        r?;
        let mut evals = 1;
        plan.ends.clear();
        for q in 0..plan.bands[k].1.len() {
            let p = plan.bands[k].1[q];
            let Some(pt) = self.components[i].port_tension(p) else {
                return Ok(None);
            };
            plan.ends.push((p, pt));
        }
        let ne = plan.ends.len();
        if plan.kc.len() < ne * ext {
            plan.kc.resize(ne * ext, 0.0);
        }
        for e in 0..ne {
            // the bodies' response to the end's tension: its load moved by h e_c
            let (p, pt) = (plan.ends[e].0, plan.ends[e].1.clone());
            let h = pt.tension.abs().max(1.0) * 1e-3;
            let q = p.0 as usize;
            let saved = self.ports.force_w[q];
            self.ports.force_w[q] += pt.direction * h;
            let mut kc = std::mem::take(&mut plan.kc);
            let col = &mut kc[e * ext..(e + 1) * ext];
            col.fill(0.0);
            let r = self.eval_nodes(t, y, &mut col[..self.dim]);
            if let Some(cp) = &self.coupling {
                if plan.algebraic > 0 {
                    cp.fixed_point(&self.ports.force_w, &mut col[self.dim..]);
                }
            }
            self.ports.force_w[q] = saved;
            for &d in &plan.rows {
                col[d] = (col[d] - plan.f2[d]) / h;
            }
            jac.set_tension_column(k, pt.unknown, col);
            plan.kc = kc;
            r?;
        }
        // the end elements' entries: whole differences less the tensions' share
        for j in 0..n {
            if !plan.ends.iter().any(|(_, pt)| pt.entries.contains(&j)) {
                continue;
            }
            self.difference(plan, t, y, o + j..o + j + 1)?;
            evals += 1;
            let inv = 1.0 / perturbation(y[o + j]);
            for e in 0..ne {
                let (p, t0) = (plan.ends[e].0, plan.ends[e].1.tension);
                let Some(now) = self.components[i].port_tension(p) else {
                    return Ok(None);
                };
                let dt = (now.tension - t0) * inv;
                let col = &plan.kc[e * ext..(e + 1) * ext];
                for &d in &plan.rows {
                    plan.f1[d] -= col[d] * dt;
                }
            }
            jac.set_coupling_column(k, j, &plan.f1);
        }
        if !plan.checked {
            // every other entry of the tether moved at once must leave the ends' directions
            // as they were: else the bodies see more of the tether than T_c and those entries
            let ends = std::mem::take(&mut plan.ends);
            for j in (0..n).filter(|j| !ends.iter().any(|(_, pt)| pt.entries.contains(j))) {
                plan.yp[o + j] = y[o + j] + perturbation(y[o + j]);
            }
            let r = self.extended_at(plan, t);
            plan.yp[o..o + n].copy_from_slice(&y[o..o + n]);
            evals += 1;
            let same = ends.iter().all(|(p, pt)| {
                self.components[i]
                    .port_tension(*p)
                    .is_some_and(|now| now.direction == pt.direction && now.unknown == pt.unknown)
            });
            plan.ends = ends;
            r?;
            if !same {
                return Ok(None);
            }
        }
        Ok(Some(evals))
    }
}
