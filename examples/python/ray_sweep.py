"""A sweep as Ray tasks over the Python package: the cases of an ``undertow sweep`` file
(docs/sweeps.md), a few per task, on a local Ray on this machine or on a Ray cluster; the rows
are gathered into ``OUT/sweep.csv`` in case order, the table ``undertow sweep`` writes.

    pip install ./crates/undertow-py ray
    python examples/python/ray_sweep.py --out out/ray_sweep                 # the end-gain sweep of 5.1
    python examples/python/ray_sweep.py --scene S.ron --grid G.ron --out DIR --address ray://head:10001

On a cluster the scene and sweep files must be readable at the same paths on every node (a
shared file system), and the package installed on every node.
"""

from __future__ import annotations

import argparse
import csv
import os
import pathlib
import time
from typing import List, Optional, Sequence

import ray

import undertow

ROOT = pathlib.Path(__file__).resolve().parents[2]


@ray.remote
def run_cases(scene: str, grid: str, cases: List[int]) -> List[List[str]]:
    # One task runs its cases one after the other on one core, as a thread of `undertow sweep` does.
    return undertow.sweep_cases(scene, grid, cases)


def ray_sweep(
    scene: str,
    grid: str,
    out: pathlib.Path,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    per_task: int = 1,
) -> pathlib.Path:
    """Run every case of the sweep as Ray tasks; returns the path of the table written."""
    scene, grid = os.path.abspath(scene), os.path.abspath(grid)
    header, count = undertow.sweep_header(scene, grid)
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, num_cpus=num_cpus if address is None else None)
    try:
        chunks = [list(range(i, min(i + per_task, count))) for i in range(0, count, per_task)]
        futures = [run_cases.remote(scene, grid, c) for c in chunks]
        rows = [row for chunk in ray.get(futures) for row in chunk]
    finally:
        if started_here:
            ray.shutdown()
    rows.sort(key=lambda r: int(r[0]))
    out.mkdir(parents=True, exist_ok=True)
    path = out / "sweep.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    return path


def main(argv: Optional[Sequence[str]] = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", default=str(ROOT / "assets" / "scenes" / "paper_5_1.ron"))
    p.add_argument("--grid", default=str(ROOT / "assets" / "sweeps" / "end_gain.ron"))
    p.add_argument("--out", required=True, type=pathlib.Path)
    p.add_argument("--address", default=None, help="a Ray cluster's address (default: a local Ray here)")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray (default: all)")
    p.add_argument("--per-task", type=int, default=1, help="cases per Ray task")
    a = p.parse_args(argv)
    start = time.perf_counter()
    path = ray_sweep(a.scene, a.grid, a.out, a.address, a.num_cpus, a.per_task)
    print(f"wrote {path} in {time.perf_counter() - start:.2f} s wall")


if __name__ == "__main__":
    main()
