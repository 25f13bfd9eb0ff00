//! The `undertow` Python package's native module (`undertow._undertow`): running a scene,
//! stepping one (`Simulator`) and reading a run back as numpy arrays. The Python side (`python/undertow/__init__.py`) adds the
//! pandas view and the documentation; errors carry the CLI's messages.
#![warn(missing_docs)]

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use undertow_scene::{SceneError, Simulation};

mod simulator;

create_exception!(
    _undertow,
    SceneFileError,
    PyValueError,
    "A scene refused: the message is the CLI's (file:line:column: field = value: expected ...); \
     the parts are the attributes file, line, column, field, value, expected."
);
create_exception!(
    _undertow,
    DivergedError,
    PyRuntimeError,
    "A run that diverged: the message says where and when; the rows up to then are written."
);

fn scene_error(py: Python<'_>, e: &SceneError) -> PyErr {
    let err = SceneFileError::new_err(e.to_string());
    let value = err.value(py);
    let set = |k: &str, v: Bound<'_, PyAny>| value.setattr(k, v);
    let result = (|| {
        set("file", e.file.clone().into_pyobject(py)?.into_any())?;
        set("line", e.line.into_pyobject(py)?.into_any())?;
        set("column", e.column.into_pyobject(py)?.into_any())?;
        set("field", e.field.clone().into_pyobject(py)?.into_any())?;
        set("value", e.value.clone().into_pyobject(py)?.into_any())?;
        set("expected", e.expected.clone().into_pyobject(py)?.into_any())
    })();
    match result {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// Where a scene comes from: a file, or RON text (`Scene(...)`) given directly.
pub(crate) enum Source {
    File(PathBuf),
    Text(String),
}

impl Source {
    pub(crate) fn of(scene: &str) -> Source {
        if scene.trim_start().starts_with("Scene(") || scene.contains('\n') {
            Source::Text(scene.to_string())
        } else {
            Source::File(PathBuf::from(scene))
        }
    }

    /// Loads and validates the scene; the error is the CLI's.
    fn load(&self) -> Result<undertow_scene::SceneFile, SceneError> {
        match self {
            Source::File(p) => undertow_scene::load(p),
            Source::Text(t) => undertow_scene::parse(t, "<string>"),
        }
    }

    pub(crate) fn name(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Text(_) => "<string>".to_string(),
        }
    }
}

pub(crate) fn build(py: Python<'_>, source: &Source) -> PyResult<Simulation> {
    let scene = source.load().map_err(|e| scene_error(py, &e))?;
    undertow_scene::build(&scene)
        .map_err(|e| SceneFileError::new_err(format!("{}: {e}", source.name())))
}

/// Runs a scene (a path, or RON text) and writes `timeseries.csv` and `summary.json` (and
/// `nodes.csv` with `nodes=True` or when the scene asks) into `out`; returns summary.json's
/// text. The GIL is released while the scene runs.
#[pyfunction]
#[pyo3(signature = (scene, out, nodes = false))]
fn run(py: Python<'_>, scene: PathBuf, out: PathBuf, nodes: bool) -> PyResult<String> {
    let source = Source::of(&scene.to_string_lossy());
    let mut sim = build(py, &source)?;
    let with_nodes = sim.nodes || nodes;
    let report = py
        .detach(move || undertow_cli::runner::run_simulation(&mut sim, &out, with_nodes))
        .map_err(|e| PyOSError::new_err(format!("{e:#}")))?;
    if let Some(msg) = &report.diverged {
        return Err(DivergedError::new_err(format!(
            "{}: the run diverged: {msg} (rows up to then are in {})",
            source.name(),
            report.dir.join("timeseries.csv").display()
        )));
    }
    Ok(serde_json::to_string(&report.summary).unwrap_or_default())
}

/// Validates a scene (a path, or RON text) without running it; raises `SceneFileError`.
#[pyfunction]
fn check(py: Python<'_>, scene: PathBuf) -> PyResult<()> {
    build(py, &Source::of(&scene.to_string_lossy())).map(|_| ())
}

/// The columns of a run's `timeseries.csv` as `{name: numpy float64 array}`, in file order.
#[pyfunction]
fn load_columns<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let run =
        undertow_plot::Run::load(Path::new(&dir)).map_err(|e| PyOSError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for name in run.column_names() {
        let col = run.column(name).unwrap_or_default().to_vec();
        out.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(out)
}

fn sweep_plan(scene: &Path, grid: &Path) -> PyResult<undertow_sweep::Plan> {
    undertow_sweep::Plan::new(scene, grid).map_err(|e| PyValueError::new_err(format!("{e:#}")))
}

/// A sweep's header (the columns of sweep.csv) and its number of cases.
#[pyfunction]
fn sweep_header(scene: PathBuf, grid: PathBuf) -> PyResult<(Vec<String>, usize)> {
    let plan = sweep_plan(&scene, &grid)?;
    Ok((plan.header.clone(), plan.cases.len()))
}

/// Runs cases of a sweep (`undertow sweep`'s, docs/sweeps.md) one after the other and returns
/// their sweep.csv rows (as text fields). The GIL is released while they run.
#[pyfunction]
fn sweep_cases(
    py: Python<'_>,
    scene: PathBuf,
    grid: PathBuf,
    cases: Vec<usize>,
) -> PyResult<Vec<Vec<String>>> {
    let plan = sweep_plan(&scene, &grid)?;
    if let Some(bad) = cases.iter().find(|&&c| c >= plan.cases.len()) {
        return Err(PyValueError::new_err(format!(
            "case {bad}: the sweep has {} cases",
            plan.cases.len()
        )));
    }
    Ok(py.detach(|| {
        cases
            .iter()
            .map(|&c| {
                let case = &plan.cases[c];
                plan.row(case, &plan.run_case(case))
            })
            .collect()
    }))
}

/// The native module.
#[pymodule]
fn _undertow(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(load_columns, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_header, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_cases, m)?)?;
    m.add_class::<simulator::PySimulator>()?;
    m.add_class::<simulator::PyState>()?;
    m.add("SceneFileError", m.py().get_type::<SceneFileError>())?;
    m.add("DivergedError", m.py().get_type::<DivergedError>())?;
    Ok(())
}
