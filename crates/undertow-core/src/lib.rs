//! The one small trait every part of a scene implements, and the ports through which they meet.
//!
//! A scene is a graph: **nodes** (fixed or prescribed points, rigid bodies) own attachment
//! points called *ports*; **edges** (tethers) connect ports. The assembler (`undertow-graph`)
//! lays out one state vector with a block per component and evaluates the coupled right-hand
//! side in three stages, the same for every kind of component:
//!
//! 1. [`Component::publish`]: every node writes the kinematics of its ports (position, velocity,
//!    prescribed acceleration, effective inverse mass) from its own state block and the time.
//! 2. [`Component::derivative`] of every **edge**: reads the kinematics of the ports it is
//!    attached to, writes its own state derivative, and adds the force it exerts on each port.
//! 3. [`Component::derivative`] of every **node**: reads the loads gathered at its ports and
//!    writes its own state derivative.
//!
//! Components keep their parameters (the model) apart from their state (a slice of the global
//! vector they do not own). Caches filled by `derivative` (tensions, end forces) are *data*, as in
//! MuJoCo's `mjData`: [`Component::outputs`] reads what the last `derivative` call computed.
//!
//! Below the trait sits the vocabulary it speaks, which the crates under the components share:
//! the environment ([`Env`]: gravity, water, current), the errors ([`RhsError`],
//! [`InputError`]) and the band storage of Jacobians ([`BandMatrix`], [`AugmentedLayout`]).
//! This crate depends on nalgebra only: the integrators (`undertow-ode`) and the ocean
//! (`undertow-ocean`) sit above it.
#![warn(missing_docs)]

mod band;
mod env;
mod error;
#[cfg(any(test, feature = "test-support"))]
pub mod test_rng;

pub use band::{AugmentedLayout, BandMatrix};
pub use env::{Current, Env, Water};
pub use error::{InputError, RhsError};

use nalgebra::{Matrix3, Vector3};

/// The force an edge puts on a port as `tension direction`, the tension one of the edge's
/// augmented unknowns ([`Component::port_tension`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PortTension {
    /// The tension's index among the unknowns of the edge's augmented layout.
    pub unknown: usize,
    /// Its value \[N\] at the last evaluation.
    pub tension: f64,
    /// The force at the port per unit tension \[N/N\], world frame (unit length).
    pub direction: Vector3<f64>,
    /// The entries of the edge's state block the direction depends on (besides the port's
    /// kinematics).
    pub entries: std::ops::Range<usize>,
}

/// Index of a port in the scene's port table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PortId(pub u32);

/// Kinematics of one attachment point, world frame (z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortKinematics {
    /// Position \[m\], world frame.
    pub p_w: Vector3<f64>,
    /// Velocity [m/s], world frame.
    pub v_w: Vector3<f64>,
    /// Acceleration [m/s^2], world frame, of the part that does not depend on the loads applied
    /// at this port (for a prescribed point: its prescribed acceleration).
    pub a_w: Vector3<f64>,
    /// Effective inverse mass [1/kg] of the point, world frame (3x3): how a force applied here
    /// accelerates it. Zero for a point whose motion is prescribed.
    pub inv_mass_w: Matrix3<f64>,
}

impl Default for PortKinematics {
    fn default() -> Self {
        Self {
            p_w: Vector3::zeros(),
            v_w: Vector3::zeros(),
            a_w: Vector3::zeros(),
            inv_mass_w: Matrix3::zeros(),
        }
    }
}

/// The port table of a scene: kinematics published by nodes and loads gathered from edges.
/// Allocated once when the scene is built.
#[derive(Debug, Clone, Default)]
pub struct Ports {
    /// Kinematics per port, written by the owning node in stage 1.
    pub kinematics: Vec<PortKinematics>,
    /// Sum of forces \[N\], world frame, applied at each port by edges in stage 2.
    pub force_w: Vec<Vector3<f64>>,
}

impl Ports {
    /// A table of `n` ports at rest at the origin, with no load.
    pub fn new(n: usize) -> Self {
        Self {
            kinematics: vec![PortKinematics::default(); n],
            force_w: vec![Vector3::zeros(); n],
        }
    }

    /// Kinematics of port `id`.
    #[inline]
    pub fn kin(&self, id: PortId) -> &PortKinematics {
        &self.kinematics[id.0 as usize]
    }

    /// Adds the force `f_w` \[N\], world frame, at port `id`.
    #[inline]
    pub fn add_force(&mut self, id: PortId, f_w: Vector3<f64>) {
        self.force_w[id.0 as usize] += f_w;
    }

    /// Clears every load (start of stage 2).
    pub fn clear_loads(&mut self) {
        self.force_w.iter_mut().for_each(|f| *f = Vector3::zeros());
    }
}

/// One input of a component, as a simulator's input table lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputSpec {
    /// Name within the component (the simulator's id is `<component>.<name>`).
    pub name: String,
    /// Number of values.
    pub size: usize,
    /// Units of the values, e.g. "N, N m" or "thruster command".
    pub units: String,
    /// Frame of the values ("world", "body FLU", or "" for scalars).
    pub frame: String,
}

/// One sensor of a component: a group of its output columns read together.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SensorSpec {
    /// Name within the component (the simulator's id is `<component>.<name>`).
    pub name: String,
    /// Indices into [`Component::columns`], in the order the sensor gives them.
    pub columns: Vec<usize>,
    /// Units of the values.
    pub units: String,
    /// Frame of the values ("world", "body FLU", or "" for scalars).
    pub frame: String,
}

impl SensorSpec {
    /// A sensor of one output column, its units and frame from the column-naming conventions
    /// of the components (`x`/`y`/`z` world position, `u`..`r` body FLU velocities, `tension*`
    /// and `force*` in N, `*length*` and `paid_out` in m).
    pub fn from_column(index: usize, column: &str) -> Self {
        let (units, frame) = match column {
            "x" | "y" | "z" => ("m", "world"),
            "roll" | "pitch" | "yaw" => ("rad", "body FLU in world, Euler ZYX"),
            "u" | "v" | "w" => ("m/s", "body FLU"),
            "p" | "q" | "r" => ("rad/s", "body FLU"),
            c if c.starts_with("force_") => ("N", "world"),
            c if c.starts_with("tension") => ("N", ""),
            c if c.contains("length") || c == "paid_out" => ("m", ""),
            c if c.ends_with(".thrust") => ("N", "thruster axis"),
            _ => ("", ""),
        };
        Self {
            name: column.to_string(),
            columns: vec![index],
            units: units.to_string(),
            frame: frame.to_string(),
        }
    }
}

/// Whether a component owns ports (a node) or connects them (an edge).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Owns ports and publishes their kinematics: a point or a rigid body.
    Node,
    /// Connects ports and applies forces to them: a tether.
    Edge,
}

/// One component of a scene (a point, a body, a tether). See the crate doc for the stages.
pub trait Component: Send + Sync {
    /// The component's unique name in the scene (output columns are prefixed with it).
    fn name(&self) -> &str;

    /// Node or edge.
    fn role(&self) -> Role;

    /// Length of the component's block in the scene's state vector (0 for a prescribed point).
    fn state_len(&self) -> usize;

    /// Writes the initial state into `y` (length [`Component::state_len`]).
    fn initial_state(&self, y: &mut [f64]);

    /// Marks which entries of the block are kinematic (positions, orientations) with `true`;
    /// the rest (velocities) `false`. `mask` has length [`Component::state_len`].
    fn kinematic_mask(&self, mask: &mut [bool]);

    /// A readable name for entry `index` of the block, e.g. "element 17 vz".
    fn describe(&self, index: usize) -> String {
        format!("entry {index}")
    }

    /// Lower and upper bandwidth of this block's Jacobian (in its own state layout), or `None`
    /// when it is dense. Implicit integrators use it to evaluate the Jacobian by groups of
    /// columns.
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        None
    }

    /// The layout of [`Component::augmented_jacobian`] for this block, or `None` (the default).
    /// See `undertow_ode::OdeSystem::augmented_jacobian`.
    fn augmented_jacobian_layout(&self) -> Option<AugmentedLayout> {
        None
    }

    /// Writes this block's augmented Jacobian at `y` (its layout as
    /// [`Component::augmented_jacobian_layout`]), right after an evaluation of
    /// [`Component::derivative`] there with the same ports; returns the evaluations spent, or
    /// `None` (the default) where there is none. May evaluate the derivative again (the ports
    /// then hold its loads, as after any evaluation). `jac` is not zeroed between calls: it
    /// holds zeros or what the last call wrote into it (as
    /// `undertow_ode::OdeSystem::augmented_jacobian`'s).
    fn augmented_jacobian(
        &mut self,
        _t: f64,
        _env: &Env,
        _y: &[f64],
        _ports: &mut Ports,
        _jac: &mut BandMatrix,
    ) -> Result<Option<u64>, RhsError> {
        Ok(None)
    }

    /// Lets [`Component::augmented_jacobian`] write its blocks in closed form where the
    /// component has one (`true`, the default) or not (`false`: finite differences), for
    /// measuring and testing what it changes. The default does nothing.
    fn set_analytic_jacobian(&mut self, _on: bool) {}

    /// Overwrites the rows of this block's plain band Jacobian `jac` (its own state order, the
    /// band [`Component::jacobian_bandwidth`]) that forward differences by column groups
    /// cannot take, right after such differences at (t, y) with the same ports: rows that
    /// read states beyond the band (their response is credited to a column inside it), as a
    /// winch's coiled elements read the first released one. They may write entries beyond the
    /// band ([`BandMatrix::set_outside`]). The default writes nothing.
    fn exact_band_rows(&self, _t: f64, _y: &[f64], _ports: &Ports, _jac: &mut BandMatrix) {}

    /// Instants \[s\] where this component's inputs are discontinuous (prescribed velocity jumps,
    /// winch switches, a drum coiling or releasing a link), so the integrator never steps
    /// across them. Called at set-up, and again after each input set at run time
    /// ([`Component::set_input_at`], [`Component::clear_input`]): the instants after that time
    /// replace those given before (a commanded drum's own coil and release instants; none of a
    /// body's command schedule once a controller holds its commands).
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Names of this component's inputs (a body's thruster commands), in the order
    /// [`Component::set_inputs`] takes them; empty for a component without inputs. Set-up only.
    fn inputs(&self) -> Vec<String> {
        Vec::new()
    }

    /// Sets the inputs, held from now on until set again (they replace any schedule the
    /// component was built with): what a controller does between integration intervals, as
    /// MuJoCo's `ctrl`. Errors name the expected count or the bad value.
    fn set_inputs(&mut self, _values: &[f64]) -> Result<(), InputError> {
        Err(InputError::NoInputs {
            component: self.name().to_string(),
        })
    }

    /// The table of this component's inputs (set-up only); empty for a component without any.
    /// Entry `i` is set with [`Component::set_input`]`(i, ..)`.
    fn input_specs(&self) -> Vec<InputSpec> {
        Vec::new()
    }

    /// Sets input `index` of [`Component::input_specs`], held from now on until set again.
    /// Errors name the expected size or the bad value.
    fn set_input(&mut self, index: usize, _values: &[f64]) -> Result<(), InputError> {
        Err(InputError::NoSuchInput {
            kind: "component",
            component: self.name().to_string(),
            index,
        })
    }

    /// [`Component::set_input`] at time `t` \[s\] (the simulator's time when it is set): for
    /// inputs whose effect starts at an instant, such as a winch's commanded rate (its drum
    /// ramps from its state at `t`). By default the time is not needed.
    fn set_input_at(&mut self, _t: f64, index: usize, values: &[f64]) -> Result<(), InputError> {
        self.set_input(index, values)
    }

    /// Forgets input `index` ([`Component::input_specs`]): from now on the component follows
    /// what it was built with again (a body's command schedule, a winch's segments), as if the
    /// input had never been set. For restoring a snapshot taken before the input was first set,
    /// and for a reset. By default there is nothing to forget.
    fn clear_input(&mut self, _index: usize) {}

    /// The table of this component's sensors (set-up only): by default one per output column
    /// ([`SensorSpec::from_column`]); components add groups (a body's pose).
    fn sensor_specs(&self) -> Vec<SensorSpec> {
        self.columns()
            .iter()
            .enumerate()
            .map(|(i, c)| SensorSpec::from_column(i, c))
            .collect()
    }

    /// The ports this component owns (a node) or attaches to (an edge). Set-up only.
    fn ports(&self) -> Vec<PortId> {
        Vec::new()
    }

    /// Whether the force this edge puts on `port` depends on the acceleration published for
    /// that port (a regulated end link does; a spring does not). The graph then solves the
    /// coupling of such ports through the body they share. Set-up only.
    fn force_depends_on_acceleration(&self, _port: PortId) -> bool {
        false
    }

    /// For an edge: the entries of its state block (a range within it) that the force it puts
    /// on `port` depends on, besides the port's own kinematics and the time (a tether's end
    /// spring: the end element's position and velocity), after an evaluation; `None` (the
    /// default) when that force depends on more (a regulated end link's tension, solved with
    /// the whole tether) or the edge does not say. The scene's block-structured implicit
    /// Jacobian needs it to couple the edge with the body at `port` (`undertow_ode::BlockLayout`).
    fn port_force_entries(&self, _port: PortId) -> Option<std::ops::Range<usize>> {
        None
    }

    /// For an edge whose force at `port` is one of its augmented unknowns times a direction
    /// (a regulated end link: its tension, solved with the whole edge, along the link), after
    /// an evaluation: that unknown's index in [`Component::augmented_jacobian_layout`], its
    /// value and the direction, and the state entries the direction depends on besides the
    /// port's own kinematics ([`PortTension`]); `None` (the default) otherwise. The scene's
    /// block-structured implicit Jacobian needs it to couple such an edge with the body at
    /// `port`: the body's rows then see the edge through that unknown and those entries only.
    fn port_tension(&self, _port: PortId) -> Option<PortTension> {
        None
    }

    /// For an edge whose force at `port` depends on its state only through
    /// [`Component::port_force_entries`] (an end spring): that force's derivative by each of
    /// those entries, ∂F/∂y_j [N per unit of entry j], world frame, one vector per entry in
    /// their order, into `out` (their count long), in closed form from the caches of the last
    /// evaluation (which must have been at the state the Jacobian is taken at); `false` (the
    /// default) where the edge has no closed form for it (then nothing is written). The
    /// scene's block Jacobian takes the entries of a body's rows in the edge's end elements
    /// from it and the body's [`Component::port_load_response`], without differences. Must
    /// not allocate.
    fn port_force_jacobian(&self, _port: PortId, _out: &mut [Vector3<f64>]) -> bool {
        false
    }

    /// For a node owning `port`: how its derivative responds to the load gathered there,
    /// ∂(dy/dt)/∂F (F \[N\], world frame), at its state block `y` in `env`: three columns of
    /// [`Component::state_len`] each (the force's x, y, z in turn) into `out`, in closed form;
    /// `false` (the default) where the node does not give it (then nothing is written). The
    /// node's derivative must be affine in that load (a rigid body: `M⁻¹` times the load's
    /// generalized force). Must not allocate.
    fn port_load_response(&self, _env: &Env, _y: &[f64], _port: PortId, _out: &mut [f64]) -> bool {
        false
    }

    /// For a node owning both ports: the world-frame 3x3 map [m/(N s^2)] from a force \[N\] at
    /// port `q` to the acceleration it gives port `p` (`p == q`: the port's own
    /// [`PortKinematics::inv_mass_w`]) at the state block `y` in `env`; `None` when this
    /// component does not own both. Computed from the state: nothing is kept from the last
    /// [`Component::publish`]. Must not allocate.
    fn cross_inverse_mass(
        &self,
        _env: &Env,
        _y: &[f64],
        _p: PortId,
        _q: PortId,
    ) -> Option<Matrix3<f64>> {
        None
    }

    /// Stage 1 (nodes): writes the kinematics of this node's ports at time `t` \[s\] from `y`
    /// in the scene's environment `env` (the load-free port acceleration needs it).
    fn publish(&self, _t: f64, _env: &Env, _y: &[f64], _ports: &mut Ports) {}

    /// A copy of this component, parameters and data alike, for another run of the same scene
    /// (`undertow_graph::Model::data`).
    fn boxed_clone(&self) -> Box<dyn Component>;

    /// Stage 2 (edges) or 3 (nodes): writes dy/dt of this block; edges add their forces to ports.
    /// Must not allocate.
    fn derivative(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &mut Ports,
        dydt: &mut [f64],
    ) -> Result<(), RhsError>;

    /// Names of this component's output columns (without the `<name>.` prefix). Set-up only.
    fn columns(&self) -> Vec<String> {
        Vec::new()
    }

    /// Values of the output columns at (t, y), after a `derivative` call at the same (t, y).
    /// `out` has the length of [`Component::columns`].
    fn outputs(&self, _t: f64, _y: &[f64], _out: &mut [f64]) {}

    /// Names of this component's per-source force columns (without the `<name>.` prefix),
    /// written only when a run asks for them (`output.forces`, docs/outputs.md "Forces per
    /// source"); `attached(port)` names what is attached at one of its ports (the tethers
    /// there), for a node's column of that port's pull. Set-up only; none by default.
    fn force_columns(&self, _attached: &dyn Fn(PortId) -> String) -> Vec<String> {
        Vec::new()
    }

    /// Values of [`Component::force_columns`] at (t, y), after a `derivative` call at the same
    /// (t, y) whose port loads `ports` still holds. Recomputed from the state and that call's
    /// caches, so the right-hand side pays nothing for them. Must not allocate.
    fn force_outputs(&self, _t: f64, _env: &Env, _y: &[f64], _ports: &Ports, _out: &mut [f64]) {}

    /// Called after every accepted integrator step (for running statistics such as the largest
    /// length error), with the ports published at the accepted (t, y). Must not allocate.
    fn accepted_step(&mut self, _t: f64, _y: &[f64], _ports: &Ports) {}

    /// Statistics of the run so far, as (key, value) pairs for summary.json.
    fn summary(&self) -> Vec<(String, f64)> {
        Vec::new()
    }

    /// Positions \[m\], world frame, of the points that draw this component (tether: mounts and
    /// elements), with a flag for whether each is active (false for an element coiled on a
    /// winch). Used for nodes.csv; empty for components with no shape.
    fn shape(&self, _t: f64, _y: &[f64], _ports: &Ports, _out: &mut Vec<(Vector3<f64>, bool)>) {}
}
