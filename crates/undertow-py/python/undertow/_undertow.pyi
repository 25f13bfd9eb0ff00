"""Type stubs of the native module (crates/undertow-py/src/lib.rs)."""

from typing import Dict, List, Tuple

import numpy as np
import numpy.typing as npt

class SceneFileError(ValueError):
    """A refused scene; the message is the CLI's."""

    file: str
    line: int
    column: int
    field: str
    value: str
    expected: str

class DivergedError(RuntimeError):
    """A run that diverged (rows up to then are written)."""

def run(scene: str, out: str, nodes: bool = False) -> str: ...
def check(scene: str) -> None: ...
def load_columns(dir: str) -> Dict[str, npt.NDArray[np.float64]]: ...
def sweep_header(scene: str, grid: str) -> Tuple[List[str], int]: ...
def sweep_cases(scene: str, grid: str, cases: List[int]) -> List[List[str]]: ...
