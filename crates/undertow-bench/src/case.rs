//! One run of a scene variant: build it, integrate it with the product's run loop
//! ([`undertow_sim::run`]), keep what the comparison needs, and time it.

use anyhow::{anyhow, bail, Result};
use undertow_graph::{Graph, Recorder};
use undertow_ode::{Flow, Method, Stats};
use undertow_scene::{SceneFile, TetherModelSpec};

use crate::cputime::{thread_cpu_seconds, Stopwatch};

/// Largest |length error| (relative) a stability probe may reach before it counts as unstable
/// (the issue's definition: 10 %).
pub const UNSTABLE_LENGTH_ERROR: f64 = 0.1;

/// Largest |length error| a grid case may reach before it is stopped as diverged (100 %: the
/// tether is twice its length). Grid cases are not held to the stability map's 10 %, so that
/// a soft model (LMS at 0.11 k_acm stretches by more than 10 % under the paper's loads) is
/// reported with its (large) errors instead of as unstable.
pub const DIVERGED_LENGTH_ERROR: f64 = 1.0;

/// What one run keeps at every output instant (the scene's `output.dt`), for its first tether.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Output instants \[s\].
    pub t: Vec<f64>,
    /// Magnitude of the force on the `from` mount \[N\].
    pub tension_from: Vec<f64>,
    /// Magnitude of the force on the `to` mount \[N\] (0 for a free end).
    pub tension_to: Vec<f64>,
    /// (L_a - L_r) / L_r, dimensionless, signed.
    pub length_error: Vec<f64>,
    /// Position \[m\], world frame, of the tether point at the probe arc length (the reference's
    /// last element: see [`Probe`]), interpolated between this run's nodes.
    pub probe_w: Vec<[f64; 3]>,
    /// Lengths \[m\] of the two end links: from the `from` mount to the first released element,
    /// and from the last element to the `to` mount (NaN for a free end).
    pub end_links: Vec<[f64; 2]>,
}

/// Where along the tether the node position error is measured: at arc length `arc` \[m\] from
/// the root, measured on the unstretched tether (node i of a tether with link length l sits at
/// i l). With the reference's element count this is its last element, next to the fast end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Arc length from the root \[m\].
    pub arc: f64,
}

impl Probe {
    /// The last element of the first tether of `scene` (N L / (N + 1) with a `to` mount, L for
    /// a free end).
    pub fn last_element(scene: &SceneFile) -> Result<Self> {
        let t = scene
            .tethers
            .first()
            .ok_or_else(|| anyhow!("the scene has no tether: nothing to measure"))?;
        let n = t.elements as f64;
        let arc = match t.to {
            undertow_scene::End::Free => t.length,
            undertow_scene::End::Mount { .. } => t.length * n / (n + 1.0),
        };
        Ok(Probe { arc })
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// It reached the end of the span with every check passed.
    Finished,
    /// It was stopped (the length error exceeded its limit, a value turned non-finite, or the
    /// integrator failed): what happened and when.
    Unstable(String),
    /// It was stopped, stable so far, when its evaluation budget ran out.
    Budget,
}

impl Status {
    /// Whether the run finished.
    pub fn is_finished(&self) -> bool {
        matches!(self, Status::Finished)
    }
}

/// The outcome of one run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Rows kept at the output instants (up to where the run stopped).
    pub trace: Trace,
    /// The integrator's counters.
    pub stats: Stats,
    /// CPU time of the integration on its thread \[s\] (wall time where the OS gives no thread
    /// CPU time: see [`crate::cputime`]).
    pub cpu_seconds: f64,
    /// Wall time of the integration \[s\].
    pub wall_seconds: f64,
    /// Largest |length error| of the first tether over every accepted step (the tether's own
    /// running statistic), dimensionless.
    pub max_abs_length_error: f64,
    /// Where the run got to \[s\]: the end of the span, the last accepted step when the budget
    /// stopped it, the output instant where it was stopped, or the time of the failure.
    pub t_reached: f64,
    /// How the run ended.
    pub status: Status,
    /// The budget that stopped it ([`Status::Budget`]), if any.
    pub budget: Option<Budget>,
    /// The counters at the first accepted step at or after each instant asked for
    /// ([`run_case_with`]'s `marks`), in order, up to where the run stopped.
    pub marks: Vec<Mark>,
}

/// The cost of a run up to an instant: taken at the first accepted step at or after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// The instant asked for \[s\].
    pub at: f64,
    /// The accepted step's time \[s\] (>= `at`).
    pub t: f64,
    /// CPU time of the run's thread since the integration started \[s\].
    pub cpu_s: f64,
    /// Wall time since the integration started \[s\].
    pub wall_s: f64,
    /// RHS evaluations so far (with the Jacobians' frozen-tension evaluations).
    pub rhs_evals: u64,
    /// Accepted steps so far.
    pub steps: u64,
}

/// `scene` with every tether's model replaced by `model` and, if given, its element count set
/// to `elements` (the initial polyline stays valid: N elements need N L / (N + 1) of it).
pub fn variant(scene: &SceneFile, model: &TetherModelSpec, elements: Option<usize>) -> SceneFile {
    let mut s = scene.clone();
    for t in &mut s.tethers {
        t.model = *model;
        if let Some(n) = elements {
            t.elements = n;
        }
    }
    s
}

/// Limits of one run beyond the scene's span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest |length error| (relative) before the run is stopped as unstable.
    pub length: f64,
    /// Largest number of RHS evaluations; the run stops (not a failure) when it is spent.
    /// `None`: no limit.
    pub max_evals: Option<u64>,
    /// Largest CPU time of the run's thread \[s\] (read at most every 0.25 s of wall time, after
    /// an accepted step); the run stops (not a failure) when it is spent. `None`: no limit.
    pub max_cpu_s: Option<f64>,
    /// Largest wall time of the run \[s\], checked after every accepted step; the run stops (not
    /// a failure) when it is spent. `None`: no limit.
    pub max_wall_s: Option<f64>,
}

impl Limits {
    /// The grid's limits: stop at [`DIVERGED_LENGTH_ERROR`], no budget.
    pub const GRID: Limits = Limits {
        length: DIVERGED_LENGTH_ERROR,
        max_evals: None,
        max_cpu_s: None,
        max_wall_s: None,
    };
    /// The stability map's: stop at [`UNSTABLE_LENGTH_ERROR`], no budget.
    pub const STABILITY: Limits = Limits {
        length: UNSTABLE_LENGTH_ERROR,
        max_evals: None,
        max_cpu_s: None,
        max_wall_s: None,
    };

    /// Whether any budget (evaluations, CPU or wall time) is set.
    pub fn has_budget(&self) -> bool {
        self.max_evals.is_some() || self.max_cpu_s.is_some() || self.max_wall_s.is_some()
    }
}

/// Which budget of [`Limits`] stopped a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// `max_evals` RHS evaluations.
    Evaluations,
    /// `max_cpu_s` seconds of CPU time.
    Cpu,
    /// `max_wall_s` seconds of wall time.
    Wall,
}

impl Budget {
    /// "evaluations", "cpu" or "wall".
    pub fn name(&self) -> &'static str {
        match self {
            Budget::Evaluations => "evaluations",
            Budget::Cpu => "cpu",
            Budget::Wall => "wall",
        }
    }
}

/// Validates and builds `scene`, and runs it with `method` instead of its own solver.
///
/// Errors (`Err`) are problems with the case itself (a variant that does not validate or
/// build); a run that diverges or whose |length error| exceeds `limits.length` returns `Ok`
/// with [`Status::Unstable`].
///
/// The run goes through the product's loop, [`undertow_sim::run`], except when it needs what
/// that loop does not offer, an evaluation budget: then [`drive`] makes the same calls to the
/// graph, in the same order.
pub fn run_case(
    scene: &SceneFile,
    method: &Method,
    probe: Probe,
    limits: Limits,
) -> Result<RunOutcome> {
    run_case_with(
        scene,
        method,
        probe,
        limits,
        &undertow_scene::Limits::default(),
        &[],
    )
}

/// [`run_case`] with the scene's resource limits (`docs/limits.md`; `undertow run --max-*`)
/// given: a scene over one of them is refused (`Err`) with the field, the count and the limit;
/// and `marks`, increasing instants \[s\] at which the run's cost so far is kept
/// ([`RunOutcome::marks`]).
pub fn run_case_with(
    scene: &SceneFile,
    method: &Method,
    probe: Probe,
    limits: Limits,
    scene_limits: &undertow_scene::Limits,
    marks: &[f64],
) -> Result<RunOutcome> {
    let issues = undertow_scene::validate::validate_with(scene, scene_limits, false);
    if let Some(i) = issues.first() {
        bail!(
            "scene `{}`: {} = {}: expected {}",
            scene.name,
            i.field,
            i.value,
            i.expected
        );
    }
    let mut sim = undertow_scene::build::build_with(scene, scene_limits, false)
        .map_err(|e| anyhow!("scene `{}`: {e}", scene.name))?;
    let tether = scene
        .tethers
        .first()
        .ok_or_else(|| anyhow!("scene `{}` has no tether", scene.name))?;
    let mut rec = TraceRecorder::new(
        &sim.graph,
        tether,
        probe,
        sim.span.outputs.len(),
        limits.length,
    )?;
    let mut y = sim.graph.initial_state();
    let clock = Stopwatch::start();
    let mut kept = Vec::with_capacity(marks.len());
    let (result, budget_hit, t_accepted) = if limits.has_budget() || !marks.is_empty() {
        drive(
            &mut sim.graph,
            method,
            &sim.span,
            &mut y,
            &mut rec,
            &limits,
            (marks, &mut kept),
        )
    } else {
        (
            undertow_sim::run(&mut sim.graph, method, &sim.span, &mut y, &mut rec),
            None,
            None,
        )
    };
    let (cpu_seconds, wall_seconds) = clock.stop();
    let max_abs_length_error = sim
        .graph
        .summaries()
        .into_iter()
        .find(|(name, _)| name == &tether.name)
        .and_then(|(_, s)| {
            s.into_iter()
                .find(|(k, _)| k == "max_abs_length_error")
                .map(|(_, v)| v)
        })
        .unwrap_or(f64::NAN);
    let t_reached = match &result {
        Err(f) => f.t,
        Ok(_) if rec.stopped.is_some() => rec.last_t,
        Ok(_) => t_accepted.unwrap_or(sim.span.t_end),
    };
    let (stats, mut status) = match result {
        Ok(stats) => (stats, Status::Finished),
        Err(f) => (f.stats, Status::Unstable(f.to_string())),
    };
    if let Some(why) = rec.stopped.take() {
        status = Status::Unstable(why);
    } else if status.is_finished() && !within(max_abs_length_error, limits.length) {
        status = Status::Unstable(format!(
            "|length error| reached {} % between output instants (limit {} %)",
            percent(max_abs_length_error),
            limits.length * 100.0
        ));
    } else if budget_hit.is_some() && status.is_finished() {
        status = Status::Budget;
    }
    let budget = budget_hit.filter(|_| status == Status::Budget);
    Ok(RunOutcome {
        trace: rec.trace,
        stats,
        cpu_seconds,
        wall_seconds,
        max_abs_length_error,
        t_reached,
        status,
        budget,
        marks: kept,
    })
}

/// Whether `v` is a number with |v| <= `limit` (NaN is not).
fn within(v: f64, limit: f64) -> bool {
    v.abs() <= limit
}

/// `100 x` a relative value, readable at any size ("12.3", "3.2e15").
pub fn percent(v: f64) -> String {
    let p = v.abs() * 100.0;
    if p < 1e4 {
        format!("{p:.3}")
    } else {
        format!("{p:.2e}")
    }
}

/// The run loop's calls ([`undertow_sim::run`]: `rhs` for the integrator; `accepted_step` after
/// each step; `output_row`, then the recorder, at each output instant, and the graph's
/// Jacobian band for the integrator), with the budgets of `limits` (evaluations, CPU and wall
/// time, checked after every accepted step), pushing onto `marks.1` the cost at the first
/// accepted step at or after each instant of `marks.0` ([`Mark`]). Returns the run's result, the
/// budget that stopped it, if one did, and the time of the last accepted step.
pub fn drive<R: Recorder>(
    graph: &mut Graph,
    method: &Method,
    span: &undertow_ode::Span,
    y: &mut [f64],
    rec: &mut R,
    limits: &Limits,
    marks: (&[f64], &mut Vec<Mark>),
) -> (
    Result<Stats, undertow_ode::Failure>,
    Option<Budget>,
    Option<f64>,
) {
    use std::cell::{Cell, RefCell};
    use undertow_core::RhsError;
    use undertow_ode::{Failure, FailureReason, Observer, OdeSystem};

    /// The time budgets, checked by every evaluation and after every accepted step (so that a
    /// run stuck in rejected steps stops too).
    struct Caps {
        max_cpu_s: Option<f64>,
        max_wall_s: Option<f64>,
        wall: std::time::Instant,
        cpu0: Option<f64>,
        /// wall time of the last CPU-time read \[s\]
        cpu_read_at: Cell<f64>,
        hit: Cell<Option<Budget>>,
    }
    impl Caps {
        fn check(&self) -> Option<Budget> {
            if self.hit.get().is_some() {
                return self.hit.get();
            }
            if self.max_wall_s.is_none() && self.max_cpu_s.is_none() {
                return None;
            }
            let wall = self.wall.elapsed().as_secs_f64();
            let hit = if self.max_wall_s.is_some_and(|w| wall >= w) {
                Some(Budget::Wall)
            } else if let (Some(cap), Some(c0)) = (self.max_cpu_s, self.cpu0) {
                // the thread's CPU time costs a system call: read every 0.25 s of wall time
                if wall - self.cpu_read_at.get() >= 0.25 {
                    self.cpu_read_at.set(wall);
                    thread_cpu_seconds()
                        .is_some_and(|c| c - c0 >= cap)
                        .then_some(Budget::Cpu)
                } else {
                    None
                }
            } else {
                // no thread CPU clock here: the CPU budget is applied to the wall time
                self.max_cpu_s
                    .is_some_and(|cap| wall >= cap)
                    .then_some(Budget::Cpu)
            };
            self.hit.set(hit);
            hit
        }
    }

    struct Sys<'a, 'g> {
        g: &'a RefCell<&'g mut Graph>,
        evals: &'a Cell<u64>,
        caps: &'a Caps,
        mask: Option<Vec<bool>>,
        dim: usize,
        band: Option<(usize, usize)>,
    }
    impl Sys<'_, '_> {
        fn budget(&self) -> Result<(), RhsError> {
            match self.caps.check() {
                Some(b) => Err(RhsError {
                    message: format!("stopped: the {} budget ran out", b.name()),
                }),
                None => Ok(()),
            }
        }
    }
    impl OdeSystem for Sys<'_, '_> {
        fn dim(&self) -> usize {
            self.dim
        }
        fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
            self.budget()?;
            self.evals.set(self.evals.get() + 1);
            self.g.borrow_mut().rhs(t, y, dydt)
        }
        fn kinematic_mask(&self) -> Option<&[bool]> {
            self.mask.as_deref()
        }
        fn describe(&self, index: usize) -> String {
            self.g.borrow().describe(index)
        }
        fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
            self.band
        }
        fn augmented_jacobian_layout(&self) -> Option<undertow_core::AugmentedLayout> {
            self.g.borrow().augmented_jacobian_layout()
        }
        fn augmented_jacobian(
            &mut self,
            t: f64,
            y: &[f64],
            jac: &mut undertow_core::BandMatrix,
        ) -> Result<Option<u64>, RhsError> {
            self.budget()?;
            let r = self.g.borrow_mut().augmented_jacobian(t, y, jac);
            if let Ok(Some(e)) = r {
                self.evals.set(self.evals.get() + e);
            }
            r
        }
        fn block_jacobian_layout(&self) -> Option<undertow_ode::BlockLayout> {
            self.g.borrow().block_jacobian_layout()
        }
        fn block_jacobian(
            &mut self,
            t: f64,
            y: &[f64],
            f0: &[f64],
            jac: &mut undertow_ode::BlockJacobian,
        ) -> Result<Option<u64>, RhsError> {
            let r = self.g.borrow_mut().block_jacobian(t, y, f0, jac);
            if let Ok(Some(e)) = r {
                self.evals.set(self.evals.get() + e);
            }
            r
        }
    }
    struct Obs<'a, 'g, R> {
        g: &'a RefCell<&'g mut Graph>,
        evals: &'a Cell<u64>,
        caps: &'a Caps,
        max_evals: u64,
        rec: &'a mut R,
        row: Vec<f64>,
        error: Option<(f64, RhsError)>,
        t: Option<f64>,
        steps: u64,
        marks: &'a [f64],
        kept: &'a mut Vec<Mark>,
        clock: Stopwatch,
    }
    impl<R: Recorder> Observer for Obs<'_, '_, R> {
        fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
            self.g.borrow_mut().accepted_step(t, y);
            self.t = Some(t);
            self.steps += 1;
            while let Some(&at) = self.marks.get(self.kept.len()) {
                if t < at {
                    break;
                }
                let (cpu_s, wall_s) = self.clock.stop();
                self.kept.push(Mark {
                    at,
                    t,
                    cpu_s,
                    wall_s,
                    rhs_evals: self.evals.get(),
                    steps: self.steps,
                });
            }
            if self.evals.get() >= self.max_evals {
                self.caps.hit.set(Some(Budget::Evaluations));
                return Flow::Stop;
            }
            if self.caps.check().is_some() {
                return Flow::Stop;
            }
            Flow::Continue
        }
        fn output(&mut self, t: f64, y: &[f64]) -> Flow {
            let mut g = self.g.borrow_mut();
            if let Err(e) = g.output_row(t, y, &mut self.row) {
                self.error = Some((t, e));
                return Flow::Stop;
            }
            self.rec.row(&mut g, t, y, &self.row)
        }
    }

    let mask = graph.kinematic_mask().map(<[bool]>::to_vec);
    let dim = graph.dim();
    let band = graph.jacobian_bandwidth();
    let ncols = graph.columns().len();
    let cell = RefCell::new(graph);
    let evals = Cell::new(0);
    let caps = Caps {
        max_cpu_s: limits.max_cpu_s,
        max_wall_s: limits.max_wall_s,
        wall: std::time::Instant::now(),
        cpu0: limits.max_cpu_s.and_then(|_| thread_cpu_seconds()),
        cpu_read_at: Cell::new(0.0),
        hit: Cell::new(None),
    };
    let mut sys = Sys {
        g: &cell,
        evals: &evals,
        caps: &caps,
        mask,
        dim,
        band,
    };
    let mut obs = Obs {
        g: &cell,
        evals: &evals,
        caps: &caps,
        max_evals: limits.max_evals.unwrap_or(u64::MAX),
        rec,
        row: vec![0.0; ncols],
        error: None,
        t: None,
        steps: 0,
        marks: marks.0,
        kept: marks.1,
        clock: Stopwatch::start(),
    };
    let result = undertow_ode::integrate(&mut sys, method, span, y, &mut obs);
    let (budget_hit, t_last) = (caps.hit.get(), obs.t);
    if let Some((t, e)) = obs.error {
        let stats = match &result {
            Ok(s) => *s,
            Err(f) => f.stats,
        };
        return (
            Err(Failure {
                t,
                reason: FailureReason::Rhs(e),
                stats,
            }),
            budget_hit,
            t_last,
        );
    }
    match result {
        // a budget that ran out inside an evaluation fails the integration: a stop, not a
        // failure of the case
        Err(f) if budget_hit.is_some() && matches!(f.reason, FailureReason::Rhs(_)) => {
            (Ok(f.stats), budget_hit, Some(t_last.unwrap_or(span.t0)))
        }
        r => (r, budget_hit, t_last),
    }
}

/// The graph's shapes: (component index, points \[m\] world frame with an active flag).
type Shapes = Vec<(usize, Vec<(nalgebra::Vector3<f64>, bool)>)>;

/// Keeps the trace in memory (allocated once for every output instant) and stops the run
/// when it turns unstable.
struct TraceRecorder {
    col_from: usize,
    col_to: usize,
    col_err: usize,
    tether_index: usize,
    /// probe position in node units: node index s = arc / l_link
    probe_node: f64,
    /// whether the tether ends at a mount (else free)
    to_mount: bool,
    shapes: Shapes,
    trace: Trace,
    limit: f64,
    last_t: f64,
    stopped: Option<String>,
}

impl TraceRecorder {
    fn new(
        graph: &Graph,
        tether: &undertow_scene::TetherSpec,
        probe: Probe,
        rows: usize,
        limit: f64,
    ) -> Result<Self> {
        let col = |what: &str| {
            let name = format!("{}.{what}", tether.name);
            graph
                .columns()
                .iter()
                .position(|c| *c == name)
                .ok_or_else(|| anyhow!("the run has no column `{name}`"))
        };
        let tether_index = graph
            .components()
            .iter()
            .position(|c| c.name() == tether.name)
            .ok_or_else(|| anyhow!("the graph has no component `{}`", tether.name))?;
        let links = match tether.to {
            undertow_scene::End::Free => tether.elements,
            undertow_scene::End::Mount { .. } => tether.elements + 1,
        } as f64;
        let l_link = tether.length / links;
        Ok(Self {
            col_from: col("tension_from")?,
            col_to: col("tension_to")?,
            col_err: col("length_error")?,
            tether_index,
            probe_node: probe.arc / l_link,
            to_mount: matches!(tether.to, undertow_scene::End::Mount { .. }),
            shapes: Vec::new(),
            trace: Trace {
                t: Vec::with_capacity(rows),
                tension_from: Vec::with_capacity(rows),
                tension_to: Vec::with_capacity(rows),
                length_error: Vec::with_capacity(rows),
                probe_w: Vec::with_capacity(rows),
                end_links: Vec::with_capacity(rows),
            },
            limit,
            last_t: 0.0,
            stopped: None,
        })
    }

    /// The probe point and the two end-link lengths, from the graph's shapes at (t, y).
    fn probe_position(&mut self, graph: &mut Graph, t: f64, y: &[f64]) -> ([f64; 3], [f64; 2]) {
        graph.shapes(t, y, &mut self.shapes);
        let Some((_, pts)) = self.shapes.iter().find(|(i, _)| *i == self.tether_index) else {
            return ([f64::NAN; 3], [f64::NAN; 2]);
        };
        if pts.len() < 2 {
            return ([f64::NAN; 3], [f64::NAN; 2]);
        }
        let last = pts.len() - 1;
        // the first released element follows the coiled ones (flag false)
        let first = pts
            .iter()
            .skip(1)
            .position(|(_, active)| *active)
            .map_or(1, |i| i + 1);
        let l_from = (pts[first].0 - pts[0].0).norm();
        let l_to = if self.to_mount {
            (pts[last].0 - pts[last - 1].0).norm()
        } else {
            f64::NAN
        };
        let s = self.probe_node.clamp(0.0, last as f64);
        // Nodes within 1e-9 of an integer index are taken as they are: with the reference's own
        // element count the probe is exactly its last element.
        let i = (s + 1e-9).floor() as usize;
        let f = (s - i as f64).max(0.0);
        let p0 = pts[i.min(last)].0;
        let p = if f < 1e-9 || i >= last {
            p0
        } else {
            p0 + (pts[i + 1].0 - p0) * f
        };
        ([p.x, p.y, p.z], [l_from, l_to])
    }
}

impl Recorder for TraceRecorder {
    fn row(&mut self, graph: &mut Graph, t: f64, y: &[f64], row: &[f64]) -> Flow {
        let (tf, tt, le) = (row[self.col_from], row[self.col_to], row[self.col_err]);
        let (p, ends) = self.probe_position(graph, t, y);
        self.last_t = t;
        let tr = &mut self.trace;
        tr.t.push(t);
        tr.tension_from.push(tf);
        tr.tension_to.push(tt);
        tr.length_error.push(le);
        tr.probe_w.push(p);
        tr.end_links.push(ends);
        let finite = tf.is_finite() && tt.is_finite() && le.is_finite();
        if !finite || p.iter().any(|v| !v.is_finite()) {
            self.stopped = Some(format!(
                "a value turned non-finite at t = {t:.6} s (tensions {tf} N, {tt} N, length \
                 error {le})"
            ));
            return Flow::Stop;
        }
        if le.abs() > self.limit {
            self.stopped = Some(format!(
                "|length error| = {} % at t = {t:.6} s exceeds {} %",
                percent(le),
                self.limit * 100.0
            ));
            return Flow::Stop;
        }
        Flow::Continue
    }
}
