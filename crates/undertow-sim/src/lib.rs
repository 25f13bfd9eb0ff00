//! The stepping simulator: a finished scene ([`Graph`]) and an integrator kept warm across
//! calls, advanced in intervals, with inputs and sensors looked up by name once and used by
//! typed id, as MuJoCo's `ctrl`/`sensordata` and Drake's `Simulator::AdvanceTo`.
//!
//! ```no_run
//! # fn demo(graph: undertow_graph::Graph, method: undertow_ode::Method) -> Result<(), undertow_sim::SimError> {
//! use undertow_sim::Simulator;
//! let mut sim = Simulator::new(graph, method)?;
//! let force = sim.input("rov.force")?; // 6 values: X, Y, Z [N], K, M, N [N m], body FLU
//! let pose = sim.sensor_id("rov.pose")?; // x, y, z [m] world; roll, pitch, yaw [rad]
//! while sim.t() < 60.0 {
//!     let z = sim.sensor(pose)?[2];
//!     sim.set_input(force, &[0.0, 0.0, -10.0 * (z + 20.0), 0.0, 0.0, 0.0])?;
//!     sim.step(0.1)?;
//! }
//! # Ok(()) }
//! ```
//!
//! # Inputs and sensors
//! Each component lists its inputs ([`undertow_core::Component::input_specs`]: a body's
//! `thrusters` commands and its `force`, a FLU generalized force the body allocates to its own
//! thrusters) and its sensors ([`undertow_core::Component::sensor_specs`]: every output column,
//! and groups such as a body's `pose`, `position`, `velocity`, `heading`). Ids are
//! `<component>.<name>`; an unknown name is an error listing the close matches. Every entry has
//! a size, units and a frame ([`Entry`]): users give and read world-frame and FLU quantities
//! only.
//!
//! # Stepping
//! [`Simulator::advance_to`] integrates with the step size, the step controller and the
//! first-same-as-last stage carried over from the last call; by default the state at the
//! target is the scheme's dense output, so a run read in intervals with its inputs unchanged
//! takes the same steps as one run. [`Simulator::set_input`] with a changed value is a
//! breakpoint of the integrator (one RHS evaluation on the right of it), not a fresh start;
//! a controller's loop advances with [`Landing::Exact`] ([`Simulator::advance_to_landing`]) so
//! that its sample instants are states of the scheme.
//!
//! # Sensors and their cost
//! Sensor values are the components' outputs at the current (t, y). They need the caches of an
//! evaluation at exactly that (t, y): after an exact landing of DOPRI5 the last evaluation (its
//! first-same-as-last stage) is there and reading costs nothing; otherwise one evaluation is
//! made and counted in [`Simulator::sensor_evals`].
//!
//! # Save and restore
//! [`Simulator::state`] is a snapshot (time, state, the integrator's memory, the inputs set so
//! far); [`Simulator::set_state`] restores it, and the run from there replays bit for bit.
#![warn(missing_docs)]

use std::cell::RefCell;

use undertow_core::{Component, InputError, RhsError};
use undertow_graph::Graph;
use undertow_ode::{Failure, Flow, Integrator, Method, Observer, OdeSystem, Stats};

pub use undertow_ode::Landing;

mod linearize;
pub use linearize::{Linearization, LinearizeError, Mode};
mod run;
pub use run::{run, Recorder};

/// The id of an input, from [`Simulator::input`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct InputId(pub u32);

/// The id of a sensor, from [`Simulator::sensor_id`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SensorId(pub u32);

/// One entry of the input or sensor table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// `<component>.<name>`.
    pub name: String,
    /// Number of values.
    pub size: usize,
    /// Units of the values.
    pub units: String,
    /// Frame of the values ("" for scalars).
    pub frame: String,
}

/// What went wrong in a simulator call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// No input or sensor of that name.
    #[error("no {kind} named `{name}`; close matches: {}", if .close.is_empty() { "none".to_string() } else { .close.join(", ") })]
    UnknownName {
        /// "input" or "sensor".
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The closest names in the table.
        close: Vec<String>,
    },
    /// Values of the wrong count for an input.
    #[error("input `{name}` takes {expected} values, {given} given")]
    Size {
        /// The input.
        name: String,
        /// Its size.
        expected: usize,
        /// The count given.
        given: usize,
    },
    /// The component refused the values.
    #[error("input `{name}`: {error}")]
    Input {
        /// The input.
        name: String,
        /// The component's reason (boxed: it names values and the rule, and a simulator's
        /// result stays small).
        error: Box<InputError>,
    },
    /// The integration failed (where and when).
    #[error("{0}")]
    Integration(Failure),
    /// Evaluating the scene to read sensors failed.
    #[error("reading sensors at t = {t} s: {message}")]
    Sensor {
        /// Time \[s\].
        t: f64,
        /// The right-hand side's error.
        message: String,
    },
}

struct InputSlot {
    entry: Entry,
    component: usize,
    index: usize,
    /// Offset of its values in the snapshot's input vector.
    offset: usize,
}

struct SensorSlot {
    entry: Entry,
    /// Columns in the output row.
    columns: Vec<usize>,
    /// Offset of its values in the sensor buffer.
    offset: usize,
}

/// The scene and where it was last evaluated, so that sensors can tell whether the
/// components' caches hold (t, y).
struct Sys {
    graph: Graph,
    last_t: f64,
    last_y: Vec<f64>,
    /// whether evaluations record (t, y) at all (a recorded run evaluates at every output
    /// instant anyway, and spares the copy of y per evaluation)
    track: bool,
}

/// The scene as the integrator's system. The integrator and the observer take turns with the
/// scene (never at once), so a RefCell lets both reach it.
struct AsSystem<'a> {
    sys: &'a RefCell<Sys>,
    mask: &'a [bool],
    dim: usize,
}

impl OdeSystem for AsSystem<'_> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        let mut s = self.sys.borrow_mut();
        if s.track {
            s.last_t = t;
            s.last_y.copy_from_slice(y);
        }
        s.graph.rhs(t, y, dydt)
    }
    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(self.mask)
    }
    fn describe(&self, index: usize) -> String {
        self.sys.borrow().graph.describe(index)
    }
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        self.sys.borrow().graph.jacobian_bandwidth()
    }
    fn augmented_jacobian_layout(&self) -> Option<undertow_core::AugmentedLayout> {
        self.sys.borrow().graph.augmented_jacobian_layout()
    }
    fn augmented_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        jac: &mut undertow_core::BandMatrix,
    ) -> Result<Option<u64>, RhsError> {
        self.sys.borrow_mut().graph.augmented_jacobian(t, y, jac)
    }
    fn block_jacobian_layout(&self) -> Option<undertow_ode::BlockLayout> {
        self.sys.borrow().graph.block_jacobian_layout()
    }
    fn block_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &[f64],
        jac: &mut undertow_ode::BlockJacobian,
    ) -> Result<Option<u64>, undertow_core::RhsError> {
        self.sys.borrow_mut().graph.block_jacobian(t, y, f0, jac)
    }
}

/// Lets every component update its running statistics after each accepted step.
struct Steps<'a>(&'a RefCell<Sys>);

impl Observer for Steps<'_> {
    fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
        self.0.borrow_mut().graph.accepted_step(t, y);
        Flow::Continue
    }
    fn output(&mut self, _t: f64, _y: &[f64]) -> Flow {
        Flow::Continue
    }
}

/// A snapshot of a simulator ([`Simulator::state`]): restore it with
/// [`Simulator::set_state`] to replay from there bit for bit.
#[derive(Clone)]
pub struct SimState {
    integrator: Integrator,
    inputs: Vec<f64>,
    set: Vec<bool>,
}

impl SimState {
    /// Time \[s\].
    pub fn t(&self) -> f64 {
        self.integrator.t()
    }
    /// The state vector (the scene's layout, [`Graph::describe`] names its entries).
    pub fn y(&self) -> &[f64] {
        self.integrator.y()
    }
}

/// A scene being simulated. See the crate docs.
pub struct Simulator {
    sys: RefCell<Sys>,
    mask: Vec<bool>,
    integrator: Integrator,
    initial: SimState,
    landing: Landing,
    inputs: Vec<InputSlot>,
    /// The values of every input, flat (`InputSlot::offset`), and whether each was set.
    input_values: Vec<f64>,
    input_set: Vec<bool>,
    sensors: Vec<SensorSlot>,
    sensor_values: Vec<f64>,
    /// The time and state the sensor buffer was filled at.
    sensors_at: Option<f64>,
    row: Vec<f64>,
    sensor_evals: u64,
    /// Each component's breakpoints as it last gave them ([`Component::breakpoints`]), those
    /// given at set-up by no component (a span's own), and the work buffer of their union.
    component_bps: Vec<Vec<f64>>,
    fixed_bps: Vec<f64>,
    merged_bps: Vec<f64>,
}

/// A component's inputs (entry, index in its table) and sensors (entry, its columns).
type Entries = (Vec<(Entry, usize)>, Vec<(Entry, Vec<usize>)>);

fn entries_of(c: &dyn Component) -> Entries {
    let inputs = c
        .input_specs()
        .into_iter()
        .enumerate()
        .map(|(k, s)| {
            let e = Entry {
                name: format!("{}.{}", c.name(), s.name),
                size: s.size,
                units: s.units,
                frame: s.frame,
            };
            (e, k)
        })
        .collect();
    let sensors = c
        .sensor_specs()
        .into_iter()
        .map(|s| {
            let e = Entry {
                name: format!("{}.{}", c.name(), s.name),
                size: s.columns.len(),
                units: s.units,
                frame: s.frame,
            };
            (e, s.columns)
        })
        .collect();
    (inputs, sensors)
}

/// Levenshtein distance of two names (short strings: the quadratic table is fine at set-up).
fn distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Up to five names closest to `name`: the same component's entries and those within a third
/// of the name's length in edits.
fn close_matches<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let prefix = name.split('.').next().unwrap_or("");
    let mut scored: Vec<(usize, &str)> = names
        .map(|n| (distance(name, n), n))
        .filter(|(d, n)| *d <= name.len().max(3) / 3 || n.split('.').next() == Some(prefix))
        .collect();
    scored.sort();
    scored
        .into_iter()
        .take(5)
        .map(|(_, n)| n.to_string())
        .collect()
}

impl Simulator {
    /// A simulator of `graph` from its initial state at t = 0 with `method` (validated here:
    /// the integrator's settings errors come back as [`SimError::Integration`]).
    pub fn new(graph: Graph, method: Method) -> Result<Self, SimError> {
        Self::starting_at(graph, method, 0.0)
    }

    /// As [`Simulator::new`], from time `t0` \[s\].
    pub fn starting_at(graph: Graph, method: Method, t0: f64) -> Result<Self, SimError> {
        let y0 = graph.initial_state();
        let breakpoints = graph.breakpoints();
        Self::with_integrator(graph, &y0, &breakpoints, |view| {
            Integrator::with_instants(view, &method, t0, &y0, &breakpoints, &[])
        })
        .map_err(|b| SimError::Integration(b.0))
    }

    /// A simulator of `graph` from the state `y0` over `span` with `method`: it takes the
    /// steps of one integration over the span however it is advanced (the span's breakpoints
    /// and its end are never crossed), for the run loop ([`run`]).
    pub fn for_span(
        graph: Graph,
        method: &Method,
        span: &undertow_ode::Span,
        y0: &[f64],
    ) -> Result<Self, SimError> {
        Self::for_span_or_back(graph, method, span, y0).map_err(|b| SimError::Integration(b.0))
    }

    /// [`Simulator::for_span`], giving the graph back when the integrator refuses the settings.
    pub(crate) fn for_span_or_back(
        graph: Graph,
        method: &Method,
        span: &undertow_ode::Span,
        y0: &[f64],
    ) -> Result<Self, Box<(Failure, Graph)>> {
        Self::with_integrator(graph, y0, &span.breakpoints, |view| {
            Integrator::for_span(view, method, span, y0)
        })
    }

    fn with_integrator(
        graph: Graph,
        y0: &[f64],
        breakpoints: &[f64],
        make: impl FnOnce(&AsSystem) -> Result<Integrator, Failure>,
    ) -> Result<Self, Box<(Failure, Graph)>> {
        let mask = graph
            .kinematic_mask()
            .map(<[bool]>::to_vec)
            .unwrap_or_default();
        let n = y0.len();
        let mut inputs = Vec::new();
        let mut sensors = Vec::new();
        let (mut n_in, mut n_sens) = (0, 0);
        for (i, c) in graph.components().iter().enumerate() {
            let cols = graph.component_columns(i);
            let (ins, sens) = entries_of(c.as_ref());
            for (entry, index) in ins {
                let size = entry.size;
                inputs.push(InputSlot {
                    entry,
                    component: i,
                    index,
                    offset: n_in,
                });
                n_in += size;
            }
            for (entry, columns) in sens {
                let size = entry.size;
                sensors.push(SensorSlot {
                    entry,
                    columns: columns.iter().map(|&k| cols.start + k).collect(),
                    offset: n_sens,
                });
                n_sens += size;
            }
        }
        let row = vec![0.0; graph.columns().len()];
        let component_bps: Vec<Vec<f64>> =
            graph.components().iter().map(|c| c.breakpoints()).collect();
        let fixed_bps: Vec<f64> = breakpoints
            .iter()
            .copied()
            .filter(|b| !component_bps.iter().any(|l| l.contains(b)))
            .collect();
        let sys = RefCell::new(Sys {
            graph,
            last_t: f64::NAN,
            last_y: vec![0.0; n],
            track: true,
        });
        let view = AsSystem {
            sys: &sys,
            mask: &mask,
            dim: n,
        };
        let integrator = match make(&view) {
            Ok(i) => i,
            Err(f) => return Err(Box::new((f, sys.into_inner().graph))),
        };
        let initial = SimState {
            integrator: integrator.clone(),
            inputs: vec![0.0; n_in],
            set: vec![false; inputs.len()],
        };
        Ok(Self {
            sys,
            mask,
            integrator,
            initial,
            landing: Landing::Interpolate,
            input_values: vec![0.0; n_in],
            input_set: vec![false; inputs.len()],
            inputs,
            sensor_values: vec![0.0; n_sens],
            sensors,
            sensors_at: None,
            row,
            sensor_evals: 0,
            component_bps,
            fixed_bps,
            merged_bps: Vec::new(),
        })
    }

    /// The input called `name` (`<component>.<input>`, e.g. `rov.force`).
    pub fn input(&self, name: &str) -> Result<InputId, SimError> {
        match self.inputs.iter().position(|s| s.entry.name == name) {
            Some(i) => Ok(InputId(i as u32)),
            None => Err(SimError::UnknownName {
                kind: "input",
                name: name.to_string(),
                close: close_matches(name, self.inputs.iter().map(|s| s.entry.name.as_str())),
            }),
        }
    }

    /// The sensor called `name` (`<component>.<sensor>`, e.g. `rov.pose`,
    /// `excursion.tension_to`).
    pub fn sensor_id(&self, name: &str) -> Result<SensorId, SimError> {
        match self.sensors.iter().position(|s| s.entry.name == name) {
            Some(i) => Ok(SensorId(i as u32)),
            None => Err(SimError::UnknownName {
                kind: "sensor",
                name: name.to_string(),
                close: close_matches(name, self.sensors.iter().map(|s| s.entry.name.as_str())),
            }),
        }
    }

    /// The input table.
    pub fn inputs(&self) -> impl Iterator<Item = &Entry> {
        self.inputs.iter().map(|s| &s.entry)
    }

    /// The sensor table.
    pub fn sensors(&self) -> impl Iterator<Item = &Entry> {
        self.sensors.iter().map(|s| &s.entry)
    }

    /// The entry of an input.
    pub fn input_entry(&self, id: InputId) -> &Entry {
        &self.inputs[id.0 as usize].entry
    }

    /// The entry of a sensor.
    pub fn sensor_entry(&self, id: SensorId) -> &Entry {
        &self.sensors[id.0 as usize].entry
    }

    /// Sets an input from now on (held until set again: zero-order hold). A changed value is a
    /// breakpoint of the integrator at [`Simulator::t`]; the same values again cost nothing.
    pub fn set_input(&mut self, id: InputId, values: &[f64]) -> Result<(), SimError> {
        let k = id.0 as usize;
        let slot = &self.inputs[k];
        if values.len() != slot.entry.size {
            return Err(SimError::Size {
                name: slot.entry.name.clone(),
                expected: slot.entry.size,
                given: values.len(),
            });
        }
        let range = slot.offset..slot.offset + slot.entry.size;
        if self.input_set[k] && self.input_values[range.clone()] == *values {
            return Ok(());
        }
        let t = self.integrator.t();
        self.sys
            .get_mut()
            .graph
            .set_component_input_at(slot.component, t, slot.index, values)
            .map_err(|error| SimError::Input {
                name: slot.entry.name.clone(),
                error: Box::new(error),
            })?;
        self.input_values[range].copy_from_slice(values);
        self.input_set[k] = true;
        self.integrator.discontinuity();
        let c = self.inputs[k].component;
        self.refresh_breakpoints(c);
        self.sensors_at = None;
        Ok(())
    }

    /// Component `c`'s inputs changed at [`Simulator::t`]: if its breakpoints changed with
    /// them (a commanded drum's coil and release instants), the integrator's breakpoints after
    /// `t` become the union of every component's (and the set-up's own) after `t`.
    fn refresh_breakpoints(&mut self, c: usize) {
        let now = self.sys.get_mut().graph.components()[c].breakpoints();
        if now == self.component_bps[c] {
            return;
        }
        self.component_bps[c] = now;
        self.merged_bps.clear();
        self.merged_bps.extend_from_slice(&self.fixed_bps);
        for list in &self.component_bps {
            self.merged_bps.extend_from_slice(list);
        }
        self.integrator.set_breakpoints_after(&self.merged_bps);
    }

    /// The breakpoints \[s\] ahead, increasing: instants no step crosses (those of the scene at
    /// set-up and those its inputs have made since, such as a commanded drum's coil and
    /// release instants).
    pub fn pending_breakpoints(&self) -> &[f64] {
        self.integrator.pending_breakpoints()
    }

    /// The values an input holds now (zeros until it is first set).
    pub fn input_values(&self, id: InputId) -> &[f64] {
        let slot = &self.inputs[id.0 as usize];
        &self.input_values[slot.offset..slot.offset + slot.entry.size]
    }

    /// The values of a sensor at [`Simulator::t`] (size, units and frame in
    /// [`Simulator::sensor_entry`]).
    pub fn sensor(&mut self, id: SensorId) -> Result<&[f64], SimError> {
        self.update_sensors()?;
        let s = &self.sensors[id.0 as usize];
        Ok(&self.sensor_values[s.offset..s.offset + s.entry.size])
    }

    /// The whole output row at [`Simulator::t`] (columns as [`Graph::columns`]), read as the
    /// sensors are (free after an exact landing).
    pub fn row(&mut self) -> Result<&[f64], SimError> {
        self.update_sensors()?;
        Ok(&self.row)
    }

    fn update_sensors(&mut self) -> Result<(), SimError> {
        let t = self.integrator.t();
        if self.sensors_at == Some(t) {
            return Ok(());
        }
        let y = self.integrator.y();
        let sys = self.sys.get_mut();
        if sys.last_t == t && sys.last_y == y {
            sys.graph.fill_row(t, y, &mut self.row);
        } else {
            self.sensor_evals += 1;
            sys.graph
                .output_row(t, y, &mut self.row)
                .map_err(|e| SimError::Sensor {
                    t,
                    message: e.message,
                })?;
            sys.last_t = t;
            sys.last_y.copy_from_slice(y);
        }
        for s in &self.sensors {
            for (k, &c) in s.columns.iter().enumerate() {
                self.sensor_values[s.offset + k] = self.row[c];
            }
        }
        self.sensors_at = Some(t);
        Ok(())
    }

    /// How [`Simulator::advance_to`] and [`Simulator::step`] end on their target (default
    /// [`Landing::Interpolate`]).
    pub fn set_landing(&mut self, landing: Landing) {
        self.landing = landing;
    }

    /// Integrates until `t` \[s\].
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimError> {
        self.advance_to_landing(t, self.landing)
    }

    /// Integrates until `t` \[s\], ending on it as `landing` says.
    pub fn advance_to_landing(&mut self, t: f64, landing: Landing) -> Result<(), SimError> {
        let mut view = AsSystem {
            sys: &self.sys,
            mask: &self.mask,
            dim: self.mask.len(),
        };
        let r = self
            .integrator
            .advance_to(&mut view, t, landing, &mut Steps(&self.sys));
        self.sensors_at = None;
        r.map(|_| ()).map_err(SimError::Integration)
    }

    /// Integrates over `dt` \[s\] from [`Simulator::t`].
    pub fn step(&mut self, dt: f64) -> Result<(), SimError> {
        self.advance_to(self.t() + dt)
    }

    /// The time \[s\].
    pub fn t(&self) -> f64 {
        self.integrator.t()
    }

    /// The state vector at [`Simulator::t`].
    pub fn y(&self) -> &[f64] {
        self.integrator.y()
    }

    /// The scene (for its columns, summaries and shapes).
    pub fn graph(&mut self) -> &mut Graph {
        &mut self.sys.get_mut().graph
    }

    /// The scene back, as the run has left it (its summaries).
    pub fn into_graph(self) -> Graph {
        self.sys.into_inner().graph
    }

    /// The integrator's counters since the start (RHS evaluations, steps).
    pub fn stats(&self) -> Stats {
        self.integrator.stats()
    }

    /// Evaluations made only to read sensors (see the crate docs).
    pub fn sensor_evals(&self) -> u64 {
        self.sensor_evals
    }

    /// A snapshot to restore with [`Simulator::set_state`].
    pub fn state(&self) -> SimState {
        SimState {
            integrator: self.integrator.clone(),
            inputs: self.input_values.clone(),
            set: self.input_set.clone(),
        }
    }

    /// Restores a snapshot of this simulator: time, state, the integrator's memory and the
    /// inputs set when it was taken; inputs set only later are forgotten (their components
    /// follow what the scene built again: a body's command schedule, a winch's segments).
    pub fn set_state(&mut self, state: &SimState) -> Result<(), SimError> {
        self.integrator = state.integrator.clone();
        for (k, slot) in self.inputs.iter().enumerate() {
            if self.input_set[k] && !state.set[k] {
                self.sys
                    .get_mut()
                    .graph
                    .clear_component_input(slot.component, slot.index);
            }
        }
        for (k, slot) in self.inputs.iter().enumerate() {
            if state.set[k] {
                let v = &state.inputs[slot.offset..slot.offset + slot.entry.size];
                self.sys
                    .get_mut()
                    .graph
                    .set_component_input_at(slot.component, state.t(), slot.index, v)
                    .map_err(|error| SimError::Input {
                        name: slot.entry.name.clone(),
                        error: Box::new(error),
                    })?;
            }
        }
        self.input_values.copy_from_slice(&state.inputs);
        self.input_set.copy_from_slice(&state.set);
        // the snapshot's integrator holds the breakpoints of its inputs: the components, given
        // those inputs again, give them again
        let graph = &self.sys.get_mut().graph;
        for (list, c) in self.component_bps.iter_mut().zip(graph.components()) {
            *list = c.breakpoints();
        }
        self.sensors_at = None;
        self.sys.get_mut().last_t = f64::NAN;
        Ok(())
    }

    /// Back to the initial state and time (the integrator as new).
    pub fn reset(&mut self) -> Result<(), SimError> {
        let initial = self.initial.clone();
        self.set_state(&initial)
    }
}
