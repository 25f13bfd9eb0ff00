"""The Python package against the CLI's outputs and messages."""

import csv
import math
import pathlib
import subprocess

import numpy as np
import pytest

import undertow

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENE = ROOT / "assets" / "scenes" / "paper_5_1.ron"


def short_scene(duration: float = 3.0, elements: int = 9) -> str:
    text = SCENE.read_text()
    text = text.replace("duration: 70.0", f"duration: {duration}")
    text = text.replace("elements: 101", f"elements: {elements}")
    return text.replace("nodes: true, figures: true", "nodes: false, figures: false")


def test_run_writes_the_cli_files_and_load_run_reads_every_column(tmp_path):
    summary = undertow.run(short_scene(), out=tmp_path)
    assert summary["scene"] == "paper-5.1"
    assert summary["duration"] == 3.0
    assert summary["integrator"]["rhs_evals"] > 0
    cols = undertow.load_run(tmp_path, frame=False)
    with open(tmp_path / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    assert list(cols) == rows[0]
    assert all(isinstance(v, np.ndarray) and v.dtype == np.float64 for v in cols.values())
    t = cols["t"]
    assert len(t) == len(rows) - 1 == 31
    assert t[-1] == pytest.approx(3.0)
    i = rows[0].index("umbilical.tension_to")
    np.testing.assert_array_equal(cols["umbilical.tension_to"], [float(r[i]) for r in rows[1:]])
    # The fast end is at 50 m below the root at rest: the tether's length error is small.
    assert np.max(np.abs(cols["umbilical.length_error"])) < 0.02


def test_a_run_from_a_file_equals_the_clis(tmp_path):
    scene = tmp_path / "scene.ron"
    scene.write_text(short_scene(2.0, 5))
    undertow.run(scene, out=tmp_path / "py")
    exe = ROOT / "target" / "debug" / "undertow"
    if not exe.exists():
        pytest.skip("the CLI is not built (cargo build)")
    subprocess.run([exe, "run", scene, "--out", tmp_path / "cli"], check=True, capture_output=True)
    a = undertow.load_run(tmp_path / "py", frame=False)
    b = undertow.load_run(tmp_path / "cli", frame=False)
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_a_refused_scene_raises_the_clis_message_with_its_parts(tmp_path):
    scene = tmp_path / "bad.ron"
    scene.write_text(short_scene().replace("length: 100.0", "length: -5.0"))
    with pytest.raises(undertow.SceneFileError) as e:
        undertow.run(scene, out=tmp_path / "out")
    err = e.value
    assert isinstance(err, ValueError)
    assert err.file == str(scene)
    assert err.field == "tethers[0].length"
    assert err.value == "-5.0"
    assert err.line > 0 and err.column > 0
    assert str(err) == f"{scene}:{err.line}:{err.column}: tethers[0].length = -5.0: expected {err.expected}"
    assert not (tmp_path / "out").exists()


def test_a_syntax_error_in_ron_text_names_the_string_and_position():
    with pytest.raises(undertow.SceneFileError) as e:
        undertow.check(short_scene().replace("gravity: 9.81,", "gravity: 9.81"))
    assert str(e.value).startswith("<string>:")
    assert e.value.line > 0


def test_load_run_gives_a_dataframe_when_pandas_is_installed(tmp_path):
    pandas = pytest.importorskip("pandas")
    undertow.run(short_scene(1.0, 5), out=tmp_path)
    df = undertow.load_run(tmp_path)
    assert isinstance(df, pandas.DataFrame)
    assert df.columns[0] == "t" and len(df) == 11
    assert math.isclose(df["t"].iloc[-1], 1.0)
