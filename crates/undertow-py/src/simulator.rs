//! `undertow.Simulator`: the stepping simulator (`undertow_sim::Simulator`) from Python: inputs
//! and sensors by name, numpy arrays in and out, the GIL released while it integrates.

use nalgebra::DMatrix;
use numpy::{Complex64, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use std::sync::{Mutex, MutexGuard, TryLockError};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use undertow_ode::OdeSystem;
use undertow_sim::{Entry, Landing, SimError, SimState};

use crate::{build, DivergedError, Source};

/// A simulator error as a Python exception: names and sizes are `ValueError`s, a failed
/// integration or evaluation is a `DivergedError` (where and when).
fn sim_error(e: SimError) -> PyErr {
    match e {
        SimError::Integration(_) | SimError::Sensor { .. } => DivergedError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

fn landing(exact: bool) -> Landing {
    if exact {
        Landing::Exact
    } else {
        Landing::Interpolate
    }
}

/// A matrix as a 2-D numpy array (C order).
fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut data = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        data.extend(m.row(i).iter());
    }
    PyArray1::from_vec(py, data).reshape([m.nrows(), m.ncols()])
}

fn entry_dict<'py>(py: Python<'py>, e: &Entry) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &e.name)?;
    d.set_item("size", e.size)?;
    d.set_item("units", &e.units)?;
    d.set_item("frame", &e.frame)?;
    Ok(d)
}

/// A snapshot of a simulator (`Simulator.state()`): its time, state vector, the integrator's
/// memory and the inputs set so far; `Simulator.set_state` replays from it bit for bit.
#[pyclass(name = "State", module = "undertow._undertow", frozen)]
pub struct PyState(SimState);

#[pymethods]
impl PyState {
    /// Time, s.
    #[getter]
    fn t(&self) -> f64 {
        self.0.t()
    }

    /// The state vector (a copy; `Simulator.state_names()` names its entries).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.y())
    }
}

/// A scene being simulated, stepped from Python (docs/python.md).
#[pyclass(name = "Simulator", module = "undertow._undertow")]
pub struct PySimulator {
    /// A Mutex makes the class shareable between Python threads; calls never wait on it (a
    /// thread holding the GIL while another integrates without it would deadlock): a busy
    /// simulator is an error.
    sim: Mutex<undertow_sim::Simulator>,
    name: String,
    /// Whether rows carry the per-source forces (asked here or by the scene's `output`).
    forces: bool,
}

impl PySimulator {
    fn open(py: Python<'_>, source: &Source, forces: bool) -> PyResult<Self> {
        let mut built = build(py, source)?;
        let g = &built.graph;
        let asked = (0..g.components().len()).any(|i| !g.force_columns(i).is_empty());
        let forces = forces || asked;
        if forces && !asked {
            built.graph.set_force_outputs(true);
        }
        let sim = undertow_sim::Simulator::new(built.graph, built.method)
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", source.name())))?;
        Ok(Self {
            sim: Mutex::new(sim),
            name: built.name,
            forces,
        })
    }

    fn sim(&self) -> PyResult<MutexGuard<'_, undertow_sim::Simulator>> {
        match self.sim.try_lock() {
            Ok(g) => Ok(g),
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(PyRuntimeError::new_err(
                "the simulator is busy in another thread (one call at a time)",
            )),
        }
    }
}

#[pymethods]
impl PySimulator {
    /// A simulator of a scene: a path, or the RON text of a scene (`"Scene(...)"`).
    /// `forces=True` computes the forces per source (`forces()`), as the scene's
    /// `output: Output(forces: true)` does.
    #[new]
    #[pyo3(signature = (scene, forces = false))]
    fn new(py: Python<'_>, scene: std::path::PathBuf, forces: bool) -> PyResult<Self> {
        Self::open(py, &Source::of(&scene.to_string_lossy()), forces)
    }

    /// A simulator of the scene file at `path` (`forces` as for the constructor).
    #[staticmethod]
    #[pyo3(signature = (path, forces = false))]
    fn from_file(py: Python<'_>, path: std::path::PathBuf, forces: bool) -> PyResult<Self> {
        Self::open(py, &Source::File(path), forces)
    }

    /// A simulator of a scene given as RON text (`forces` as for the constructor).
    #[staticmethod]
    #[pyo3(signature = (text, forces = false))]
    fn from_string(py: Python<'_>, text: String, forces: bool) -> PyResult<Self> {
        Self::open(py, &Source::Text(text), forces)
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Time, s.
    #[getter]
    fn t(&self) -> PyResult<f64> {
        Ok(self.sim()?.t())
    }

    /// Integrates until `t` (s) (`exact`: the last step ends on `t`, else the state there is
    /// the scheme's dense output). The GIL is released.
    #[pyo3(signature = (t, exact = false))]
    fn advance_to(&self, py: Python<'_>, t: f64, exact: bool) -> PyResult<()> {
        let mut guard = self.sim()?;
        let sim: &mut undertow_sim::Simulator = &mut guard;
        py.detach(move || sim.advance_to_landing(t, landing(exact)))
            .map_err(sim_error)
    }

    /// Integrates over `dt` (s) from `t`, as `advance_to`.
    #[pyo3(signature = (dt, exact = false))]
    fn step(&self, py: Python<'_>, dt: f64, exact: bool) -> PyResult<()> {
        let mut guard = self.sim()?;
        let sim: &mut undertow_sim::Simulator = &mut guard;
        let target = sim.t() + dt;
        py.detach(move || sim.advance_to_landing(target, landing(exact)))
            .map_err(sim_error)
    }

    /// Sets input `name` (`<component>.<input>`, e.g. `rov.force`) to `values`, held until
    /// set again (zero-order hold).
    fn set_input(&self, name: &str, values: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let mut sim = self.sim()?;
        let id = sim.input(name).map_err(sim_error)?;
        sim.set_input(id, values.as_slice()?).map_err(sim_error)
    }

    /// The values of sensor `name` (`<component>.<sensor>`, e.g. `rov.pose`) at `t`.
    fn sensor<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut sim = self.sim()?;
        let id = sim.sensor_id(name).map_err(sim_error)?;
        let v = sim.sensor(id).map_err(sim_error)?;
        Ok(PyArray1::from_slice(py, v))
    }

    /// The forces per source at `t` (docs/outputs.md "Forces per source"), each the force on
    /// its component in world axes: `{"<body>.<source>": [fx, fy, fz (N), mx, my, mz (N m,
    /// about the body origin)], "<tether>.<source>": [fx, fy, fz (N)]}`, e.g. `rov.thrust`,
    /// `rov.pull_umbilical`, `umbilical.drag`, `umbilical.force_to_line`; the magnitudes
    /// `<tether>.tension_<end>_line` are one value each. Read as the sensors are (free after an exact
    /// landing). Needs `forces=True` (or the scene's `output: Output(forces: true)`).
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if !self.forces {
            return Err(PyValueError::new_err(format!(
                "{}: forces per source are not computed: make the simulator with \
                 forces=True (or give the scene output: Output(forces: true))",
                self.name
            )));
        }
        let mut sim = self.sim()?;
        let row = sim.row().map_err(sim_error)?.to_vec();
        let g = sim.graph();
        let columns = g.columns();
        let d = PyDict::new(py);
        // the columns of one source are consecutive, `<component>.<source>_<axis>`; a column
        // without an axis suffix (`tension_to_line`) is a source of its own
        const AXES: [&str; 9] = ["x", "y", "z", "fx", "fy", "fz", "mx", "my", "mz"];
        let stem = |c: &str| match c.rsplit_once('_') {
            Some((s, axis)) if AXES.contains(&axis) => s.to_string(),
            _ => c.to_string(),
        };
        for i in 0..g.components().len() {
            let range = g.force_columns(i);
            let mut k = range.start;
            while k < range.end {
                let name = stem(&columns[k]);
                let mut e = k + 1;
                while e < range.end && stem(&columns[e]) == name {
                    e += 1;
                }
                d.set_item(name, PyArray1::from_slice(py, &row[k..e]))?;
                k = e;
            }
        }
        Ok(d)
    }

    /// The input table: `[{name, size, units, frame}, ...]`.
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.sim()?.inputs().map(|e| entry_dict(py, e)).collect()
    }

    /// The sensor table: `[{name, size, units, frame}, ...]`.
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.sim()?.sensors().map(|e| entry_dict(py, e)).collect()
    }

    /// The state vector at `t` (a copy).
    fn y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.sim()?.y()))
    }

    /// The name of every state entry (`Graph::describe`).
    fn state_names(&self) -> PyResult<Vec<String>> {
        let mut sim = self.sim()?;
        let n = sim.y().len();
        let g = sim.graph();
        Ok((0..n).map(|i| g.describe(i)).collect())
    }

    /// A snapshot to restore with `set_state`.
    fn state(&self) -> PyResult<PyState> {
        Ok(PyState(self.sim()?.state()))
    }

    /// Restores a snapshot of this simulator (time, state, integrator memory, inputs).
    fn set_state(&self, state: &PyState) -> PyResult<()> {
        let mut sim = self.sim()?;
        let (have, want) = (state.0.y().len(), sim.y().len());
        if have != want {
            return Err(PyValueError::new_err(format!(
                "the snapshot has {have} states, this simulator {want}"
            )));
        }
        sim.set_state(&state.0).map_err(sim_error)
    }

    /// The linear model at `t`, its state and its held inputs (docs/linearization.md):
    /// `{"A", "B", "C", "D"}` as 2-D numpy arrays, `"states"`, `"inputs"`, `"outputs"` (names),
    /// `"x0"`, `"u0"`, `"y0"` (the operating point), `"t"` and `"eigenvalues"` (complex, of A).
    /// Inputs never set are held at zero from then on. The GIL is released.
    fn linearize<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut guard = self.sim()?;
        let sim: &mut undertow_sim::Simulator = &mut guard;
        let (lin, eig) = py
            .detach(move || {
                let lin = sim.linearize()?;
                let eig = lin.eigenvalues()?;
                Ok::<_, undertow_sim::LinearizeError>((lin, eig))
            })
            .map_err(|e| DivergedError::new_err(e.to_string()))?;
        let d = PyDict::new(py);
        d.set_item("A", matrix(py, &lin.a)?)?;
        d.set_item("B", matrix(py, &lin.b)?)?;
        d.set_item("C", matrix(py, &lin.c)?)?;
        d.set_item("D", matrix(py, &lin.d)?)?;
        d.set_item("states", &lin.states)?;
        d.set_item("inputs", &lin.inputs)?;
        d.set_item("outputs", &lin.outputs)?;
        d.set_item("x0", PyArray1::from_slice(py, &lin.x0))?;
        d.set_item("u0", PyArray1::from_slice(py, &lin.u0))?;
        d.set_item("y0", PyArray1::from_slice(py, &lin.y0))?;
        d.set_item("t", lin.t)?;
        let eig: Vec<Complex64> = eig.iter().map(|z| Complex64::new(z.re, z.im)).collect();
        d.set_item("eigenvalues", PyArray1::from_vec(py, eig))?;
        Ok(d)
    }

    /// Back to the initial state and time.
    fn reset(&self) -> PyResult<()> {
        self.sim()?.reset().map_err(sim_error)
    }

    /// The integrator's counters since the start: `{accepted, rejected, rhs_evals,
    /// jacobian_evals, factorizations, sensor_evals}`.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.sim()?;
        let s = sim.stats();
        let d = PyDict::new(py);
        d.set_item("accepted", s.accepted)?;
        d.set_item("rejected", s.rejected)?;
        d.set_item("rhs_evals", s.rhs_evals)?;
        d.set_item("jacobian_evals", s.jacobian_evals)?;
        d.set_item("factorizations", s.factorizations)?;
        d.set_item("sensor_evals", sim.sensor_evals())?;
        Ok(d)
    }
}
