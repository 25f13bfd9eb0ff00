"""examples/python/ray_sweep.py on a local Ray: its table equals `undertow sweep`'s."""

import csv
import importlib.util
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXE = ROOT / "target" / "debug" / "undertow"

GRID = r'''Sweep(cases: Grid([
    (path: "duration", values: [2.0]),
    (path: r#"tethers["umbilical"].elements"#, values: [5, 9, 13]),
    (path: "tethers[0].model.ends.k", values: [1e3, 1e4]),
]), metrics: [
    Metric(name: "max_length_error", column: "umbilical.max_abs_length_error", stat: Summary),
    Metric(column: "umbilical.tension_to", stat: Final, until: 1.5),
    Metric(column: "umbilical.tension_from", stat: Rms, from: 0.5),
])'''


def table(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    timing = rows[0].index("cpu_seconds")
    return [r[:timing] + r[timing + 1 :] for r in rows]


def test_the_ray_sweep_table_equals_the_cli_sweeps(tmp_path):
    pytest.importorskip("ray")
    if not EXE.exists():
        pytest.skip("the CLI is not built (cargo build --profile test --bin undertow)")
    spec = importlib.util.spec_from_file_location("ray_sweep", ROOT / "examples" / "python" / "ray_sweep.py")
    ray_sweep = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ray_sweep)
    grid = tmp_path / "grid.ron"
    grid.write_text(GRID)
    scene = ROOT / "assets" / "scenes" / "paper_5_1.ron"
    path = ray_sweep.ray_sweep(str(scene), str(grid), tmp_path / "ray", num_cpus=2, per_task=2)
    subprocess.run(
        [EXE, "sweep", scene, "--grid", grid, "--out", tmp_path / "cli", "--threads", "2"],
        check=True,
        capture_output=True,
    )
    a, b = table(path), table(tmp_path / "cli" / "sweep.csv")
    assert len(a) == 7 and a[0][0] == "case"
    assert a == b
    status = a[0].index("status")
    assert all(r[status] == "ok" for r in a[1:])
