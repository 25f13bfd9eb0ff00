"""undertow.Simulator: stepping a scene from Python, against the CLI's run of the same scene."""

import pathlib
import threading

import numpy as np
import pytest

import undertow

ROOT = pathlib.Path(__file__).resolve().parents[3]
ROV = ROOT / "assets" / "scenes" / "body_bluerov2.ron"
TETHERED = ROOT / "assets" / "scenes" / "tethered_rov.ron"


def rov_text(duration: float = 2.0) -> str:
    return ROV.read_text().replace("duration: 30.0", f"duration: {duration}")


def test_from_file_and_from_string_give_the_same_simulator():
    a = undertow.Simulator.from_file(ROV)
    b = undertow.Simulator.from_string(ROV.read_text())
    c = undertow.Simulator(str(ROV))
    assert a.name == b.name == c.name == "body-bluerov2"
    assert a.t == 0.0
    np.testing.assert_array_equal(a.y(), b.y())
    assert len(a.state_names()) == len(a.y())
    a.advance_to(1.0)
    b.advance_to(1.0)
    np.testing.assert_array_equal(a.y(), b.y())


def test_stepping_in_intervals_reproduces_the_clis_rows(tmp_path):
    # The state at an interval's end is the scheme's dense output, as the run's output rows.
    undertow.run(rov_text(2.0), out=tmp_path)
    cols = undertow.load_run(tmp_path, frame=False)
    sim = undertow.Simulator.from_string(rov_text(2.0))
    for k in range(1, 21):
        sim.step(0.1)
        assert sim.t == pytest.approx(0.1 * k, abs=1e-12)
        i = int(np.argmin(np.abs(cols["t"] - sim.t)))
        pose = sim.sensor("rov.pose")
        assert pose.shape == (6,) and pose.dtype == np.float64
        for j, c in enumerate(["rov.x", "rov.y", "rov.z"]):
            assert pose[j] == pytest.approx(cols[c][i], rel=1e-9, abs=1e-9)
        assert sim.sensor("rov.x")[0] == pose[0]


def test_advance_to_exact_lands_on_the_target_and_counts_evaluations():
    sim = undertow.Simulator.from_file(ROV)
    sim.advance_to(0.35, exact=True)
    assert sim.t == 0.35
    stats = sim.stats()
    assert stats["accepted"] > 0 and stats["rhs_evals"] >= 6 * stats["accepted"]
    sim.sensor("rov.pose")
    # DOPRI5's last stage of an exact landing is at (t, y): reading sensors is free.
    assert sim.stats()["sensor_evals"] == 0


def test_inputs_and_sensors_list_names_sizes_units_and_frames():
    sim = undertow.Simulator.from_file(ROV)
    inputs = {e["name"]: e for e in sim.inputs()}
    assert inputs["rov.thrusters"]["size"] == 8
    assert inputs["rov.force"]["size"] == 6
    assert inputs["rov.force"]["units"] == "N, N m"
    assert "FLU" in inputs["rov.force"]["frame"]
    sensors = {e["name"]: e for e in sim.sensors()}
    assert sensors["rov.pose"]["size"] == 6
    assert sensors["rov.velocity"]["size"] == 6
    assert set(sensors["rov.pose"]) == {"name", "size", "units", "frame"}


def test_a_held_force_input_accelerates_the_rov_forward():
    # 30 N forward from rest: the ROV's surge speed grows as 30 N / (m + X_udot) at first.
    sim = undertow.Simulator.from_file(ROV)
    sim.set_input("rov.force", np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    sim.advance_to(2.0)
    still = sim.sensor("rov.velocity")[0]
    sim.reset()
    sim.set_input("rov.force", np.array([30.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    sim.advance_to(2.0)
    u = sim.sensor("rov.velocity")[0]
    assert abs(still) < 1e-6
    assert u > 0.05


def test_state_and_set_state_replay_bit_for_bit():
    sim = undertow.Simulator.from_file(ROV)
    sim.set_input("rov.force", np.array([20.0, 5.0, 0.0, 0.0, 0.0, 1.0]))
    sim.advance_to(0.5)
    snap = sim.state()
    assert snap.t == sim.t
    np.testing.assert_array_equal(snap.y, sim.y())
    sim.advance_to(1.5)
    first = sim.y()
    sim.set_input("rov.force", np.array([-20.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    sim.set_state(snap)
    assert sim.t == 0.5
    sim.advance_to(1.5)
    np.testing.assert_array_equal(sim.y(), first)


def test_reset_returns_to_the_initial_state():
    sim = undertow.Simulator.from_file(ROV)
    y0 = sim.y()
    sim.advance_to(1.0)
    assert not np.array_equal(sim.y(), y0)
    sim.reset()
    assert sim.t == 0.0
    np.testing.assert_array_equal(sim.y(), y0)


def test_a_snapshot_of_another_scene_is_refused():
    a = undertow.Simulator.from_file(ROV)
    b = undertow.Simulator.from_file(TETHERED)
    with pytest.raises(ValueError, match="states"):
        a.set_state(b.state())


def test_unknown_names_and_wrong_sizes_raise_with_the_simulators_messages():
    sim = undertow.Simulator.from_file(ROV)
    with pytest.raises(ValueError, match=r"no sensor named `rov\.pos`; close matches: .*rov\.pose"):
        sim.sensor("rov.pos")
    with pytest.raises(ValueError, match=r"no input named `rov\.forc`"):
        sim.set_input("rov.forc", np.zeros(6))
    with pytest.raises(ValueError, match=r"input `rov\.force` takes 6 values, 3 given"):
        sim.set_input("rov.force", np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        sim.set_input("rov.force", np.array([np.nan, 0, 0, 0, 0, 0]))


def test_a_refused_scene_raises_the_clis_message(tmp_path):
    bad = tmp_path / "bad.ron"
    bad.write_text(ROV.read_text().replace("gravity: 9.81", "gravity: -9.81"))
    with pytest.raises(undertow.SceneFileError) as e:
        undertow.Simulator.from_file(bad)
    assert e.value.file == str(bad)
    assert e.value.field == "gravity"
    assert str(e.value).startswith(f"{bad}:{e.value.line}:{e.value.column}: gravity = -9.81")
    with pytest.raises(undertow.SceneFileError) as e:
        undertow.Simulator.from_string(ROV.read_text().replace("gravity: 9.81,", "gravity: 9.81"))
    assert str(e.value).startswith("<string>:")


def test_the_gil_is_released_while_stepping():
    # A Python thread keeps running while another integrates: with the GIL held it could not.
    sim = undertow.Simulator.from_file(TETHERED)
    done = threading.Event()
    ticks = 0

    def integrate():
        sim.advance_to(60.0)
        done.set()

    worker = threading.Thread(target=integrate)
    worker.start()
    while not done.is_set():
        ticks += 1
        done.wait(0.001)
    worker.join()
    assert sim.t == 60.0
    assert ticks > 5


def chain_scene(n: int) -> str:
    return f"""Scene(name: "hanging-chain", duration: 1.0, gravity: 9.81, water: None,
      solver: Dopri5(rtol: 1e-9, atol: 1e-12), output: Output(dt: 0.1),
      points: [Point(name: "root", motion: Fixed((0.0, 0.0, 0.0)))], bodies: [],
      tethers: [Tether(name: "chain", from: Mount(at: "root"), to: Free, length: 10.0,
        elements: {n}, diameter: 0.01, linear_density: 1.0,
        drag: Drag(normal: 0.0, tangential: 0.0, lateral: 0.0), added_mass: 1.0,
        model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
        initial_shape: Straight, winch: None)])"""


def test_linearize_gives_the_hanging_chains_laguerre_frequencies():
    # omega_k^2 l / g are the roots of the Laguerre polynomial L_N (numpy's, independently)
    n = 6
    sim = undertow.Simulator.from_string(chain_scene(n))
    lin = sim.linearize()
    assert lin["A"].shape == (6 * n, 6 * n)
    assert lin["B"].shape == (6 * n, 0)
    assert lin["C"].shape == (len(lin["outputs"]), 6 * n)
    assert len(lin["states"]) == 6 * n and lin["t"] == 0.0
    roots = np.polynomial.laguerre.lagroots([0] * n + [1])
    omega = np.sqrt(roots * 9.81 / (10.0 / n))
    eig = np.linalg.eigvals(lin["A"])
    np.testing.assert_allclose(np.sort(eig.imag), np.sort(lin["eigenvalues"].imag), atol=1e-6)
    for w in omega:
        # +i w twice (the x-z and y-z planes), undamped
        match = eig[np.argsort(np.abs(eig - 1j * w))[:2]]
        assert np.all(np.abs(match.imag - w) < 1e-4 * w), (w, match)
        assert np.all(np.abs(match.real) < 1e-4 * w), (w, match)


def test_linearize_of_the_rov_has_the_thruster_lag_and_an_input_matrix(tmp_path):
    sim = undertow.Simulator.from_file(ROV)
    sim.set_input("rov.thrusters", np.zeros(8))
    lin = sim.linearize()
    assert lin["inputs"][:8] == [f"rov.thrusters[{k}]" for k in range(8)]
    assert lin["B"].shape == (21, 14)
    # n' = (u - n) / T with T = 0.1 s
    np.testing.assert_allclose(np.diag(lin["A"])[13:], -10.0, rtol=1e-9)
    np.testing.assert_allclose(lin["B"][13:, :8], 10.0 * np.eye(8), atol=1e-9)
    # the CLI writes the same matrices as .npy files
    exe = ROOT / "target" / "debug" / "undertow"
    if not exe.exists():
        pytest.skip("the CLI is not built (cargo build)")
    import json
    import subprocess

    subprocess.run([exe, "linearize", ROV, "--at", "0", "--out", tmp_path], check=True,
                   capture_output=True)
    for m in "ABCD":
        np.testing.assert_array_equal(np.load(tmp_path / f"{m}.npy"), lin[m])
    doc = json.loads((tmp_path / "linearization.json").read_text())
    assert doc["states"] == lin["states"] and doc["inputs"] == lin["inputs"]
    assert doc["least_damped_modes"] or doc["slowest_modes"]


def test_forces_per_source_are_read_by_name_and_balance_across_a_mount():
    sim = undertow.Simulator.from_file(TETHERED, forces=True)
    sim.advance_to(3.0, exact=True)
    f = sim.forces()
    body = {"thrust", "damping", "restoring", "coriolis", "current_inertia", "pull_umbilical"}
    tether = {"weight", "buoyancy", "drag", "wave_inertia", "end_from", "end_to"}
    assert {f"rov.{s}" for s in body} <= set(f)
    assert {f"umbilical.{s}" for s in tether} <= set(f)
    assert all(v.shape == (6,) for k, v in f.items() if k.startswith("rov."))
    assert all(v.shape == (3,) for k, v in f.items() if k.startswith("umbilical.")
               and not k.startswith("umbilical.tension_"))
    # the ends with their share of the line: a force and its magnitude
    for end in ("from", "to"):
        line, tension = f[f"umbilical.force_{end}_line"], f[f"umbilical.tension_{end}_line"]
        assert tension.shape == (1,)
        np.testing.assert_allclose(tension[0], np.linalg.norm(line), rtol=1e-12)
    # the tether's pull on the ROV is the opposite of the ROV's mount force on the tether
    pull, end = f["rov.pull_umbilical"][:3], f["umbilical.end_to"]
    assert np.linalg.norm(pull) > 1.0
    np.testing.assert_allclose(pull, -end, rtol=0, atol=1e-9 * np.linalg.norm(end))
    # the water's weight on the tether: buoyancy up, weight down, both along z only
    w, b = f["umbilical.weight"], f["umbilical.buoyancy"]
    assert w[2] < 0 < b[2] and abs(w[0]) + abs(w[1]) + abs(b[0]) + abs(b[1]) == 0.0
    # reading is free after an exact landing, and the forces follow the state
    assert sim.stats()["sensor_evals"] == 0
    sim.advance_to(6.0, exact=True)
    assert not np.array_equal(sim.forces()["rov.pull_umbilical"], f["rov.pull_umbilical"])


def test_forces_need_to_be_asked_for():
    sim = undertow.Simulator.from_file(TETHERED)
    with pytest.raises(ValueError, match="forces=True"):
        sim.forces()
