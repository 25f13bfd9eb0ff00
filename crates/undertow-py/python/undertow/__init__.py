"""undertow: a simulator of underwater complexes (vessel, tethers, cage, ROVs) in water.

Scenes are RON files (docs/scene.md); a run writes ``timeseries.csv`` and ``summary.json``
(docs/outputs.md). Units are SI, the world frame has z up, body axes are forward-left-up.

>>> import undertow
>>> summary = undertow.run("assets/scenes/paper_5_1.ron", out="out/paper_5_1")
>>> run = undertow.load_run("out/paper_5_1")          # {column: numpy array}
>>> run["umbilical.tension_to"].max()

Stepping a scene (inputs and sensors by name, numpy arrays; docs/python.md):

>>> sim = undertow.Simulator.from_file("assets/scenes/tethered_rov.ron")
>>> sim.set_input("rov.force", numpy.array([40.0, 0, 0, 0, 0, 0]))   # N, N m, body FLU
>>> sim.advance_to(10.0)
>>> sim.sensor("rov.pose")                                          # x, y, z [m], roll, pitch, yaw
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Sequence, Tuple, Union

from ._undertow import DivergedError, SceneFileError, Simulator, State
from . import _undertow

__all__ = [
    "Simulator",
    "State",
    "run",
    "check",
    "load_run",
    "sweep_header",
    "sweep_cases",
    "SceneFileError",
    "DivergedError",
]

PathLike = Union[str, "os.PathLike[str]"]


def run(scene: PathLike, out: PathLike, nodes: bool = False) -> Dict[str, Any]:
    """Run a scene and write its outputs into ``out`` (created if missing).

    ``scene`` is a scene file's path, or the RON text of a scene (``"Scene(...)"``).
    Returns the contents of ``summary.json`` as a dict. The GIL is released while the scene
    runs, so threads can run scenes side by side.

    Raises ``SceneFileError`` (a ``ValueError``) with the CLI's message
    (``file:line:column: field = value: expected ...``) for a scene that is refused, and
    ``DivergedError`` (a ``RuntimeError``) for a run that diverged.
    """
    return json.loads(_undertow.run(os.fspath(scene), os.fspath(out), nodes))


def check(scene: PathLike) -> None:
    """Validate and build a scene (a path or RON text) without running it."""
    _undertow.check(os.fspath(scene))


def load_run(directory: PathLike, frame: Union[bool, None] = None) -> Any:
    """Read a run's ``timeseries.csv``: ``{column name: numpy float64 array}`` in file order.

    With pandas installed the result is a ``pandas.DataFrame`` (columns in file order);
    ``frame=False`` always gives the dict, ``frame=True`` requires pandas.
    """
    columns = _undertow.load_columns(os.fspath(directory))
    if frame is False:
        return columns
    try:
        import pandas
    except ImportError:
        if frame:
            raise
        return columns
    return pandas.DataFrame(columns)


def sweep_header(scene: PathLike, grid: PathLike) -> Tuple[List[str], int]:
    """The columns of a sweep's ``sweep.csv`` and its number of cases (docs/sweeps.md)."""
    return _undertow.sweep_header(os.fspath(scene), os.fspath(grid))


def sweep_cases(scene: PathLike, grid: PathLike, cases: Sequence[int]) -> List[List[str]]:
    """Run cases of a sweep (as ``undertow sweep`` does) and return their ``sweep.csv`` rows.

    Each case runs on the calling thread with the GIL released: the unit of work of a Ray
    task or a thread pool (examples/python/ray_sweep.py).
    """
    return _undertow.sweep_cases(os.fspath(scene), os.fspath(grid), list(cases))
