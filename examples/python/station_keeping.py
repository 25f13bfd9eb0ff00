"""ROV station keeping with the controller written in numpy, at 10 Hz, on undertow.Simulator.

A BlueROV2 Heavy on a 30 m tether holds a point 8 m downstream of its start against a 0.3 m/s
current (assets/scenes/tethered_rov.ron, or the scene given). The controller is the shipped
Rust `StationKeeping` (crates/undertow-control/src/station.rs) written again in numpy: a PID in
body axes (yaw rotation) on the error to the set-point, the force limited to 60 N in norm and
the yaw moment to 20 N m, the integral frozen while a limit holds; its force goes to the
body's `force` input (body FLU), which the body allocates to its eight thrusters.

    python examples/python/station_keeping.py [--scene SCENE] [--duration 60]
    python examples/python/station_keeping.py --bench 3     # against the Rust controller

``--bench N`` runs the Python loop and the Rust example ``station_keeping_timing`` (built with
``cargo build --release --example station_keeping_timing``) N times each, alternating which
goes first, and prints both wall times, their ratio and the RHS evaluations of each (the
same controller on the same scene: the final poses agree to rounding).
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import resource
import subprocess
import time

import numpy as np

import undertow

ROOT = pathlib.Path(__file__).resolve().parents[2]
DT = 0.1  # sample time [s]
TARGET = np.array([-7.8, 0.0, -20.2, 0.0])  # x, y, z [m] world, heading [rad]
KP, KI, KD = 150.0, 20.0, 300.0  # N/m, N/(m s), N s/m
KP_YAW, KI_YAW, KD_YAW = 20.0, 0.0, 10.0  # N m/rad, N m/(rad s), N m s/rad
F_MAX, N_MAX = 60.0, 20.0  # N, N m


def wrap(a: float) -> float:
    """An angle in (-pi, pi]."""
    w = math.fmod(a, 2.0 * math.pi)
    if w < 0.0:
        w += 2.0 * math.pi
    return w - 2.0 * math.pi if w > math.pi else w


class StationKeeping:
    """x, y, z and heading of a body: a PID in body axes with limits and anti-windup.

    Four-element vectors are cheaper as Python floats than as numpy arrays (a numpy call
    costs about a microsecond whatever its size); numpy carries the sensor values in and the
    force out (one array, reused).
    """

    def __init__(self, target: np.ndarray):
        self.target = [float(v) for v in target]
        self.integral = [0.0, 0.0, 0.0, 0.0]
        self.gains = [(KP, KI, KD)] * 3 + [(KP_YAW, KI_YAW, KD_YAW)]
        self.force = np.zeros(6)

    def update(self, sim: undertow.Simulator) -> np.ndarray:
        pose = sim.sensor("rov.pose").tolist()  # x, y, z [m] world; roll, pitch, yaw [rad]
        nu = sim.sensor("rov.velocity").tolist()  # u, v, w [m/s], p, q, r [rad/s] body FLU
        s, c = math.sin(pose[5]), math.cos(pose[5])
        dx, dy = self.target[0] - pose[0], self.target[1] - pose[1]
        # the world error in body axes (yaw only: roll and pitch are the body's restoring)
        e = [c * dx + s * dy, -s * dx + c * dy, self.target[2] - pose[2],
             wrap(self.target[3] - pose[5])]
        de = [-nu[0], -nu[1], -nu[2], -nu[5]]
        tau = [kp * ek + ki * ik + kd * dek
               for (kp, ki, kd), ek, ik, dek in zip(self.gains, e, self.integral, de)]
        f = math.sqrt(tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2])
        f_sat = f > F_MAX
        if f_sat:
            tau[0], tau[1], tau[2] = (v * (F_MAX / f) for v in tau[:3])
        n_sat = abs(tau[3]) > N_MAX
        tau[3] = min(max(tau[3], -N_MAX), N_MAX)
        for k, frozen in enumerate((f_sat, f_sat, f_sat, n_sat)):
            if not frozen:
                self.integral[k] += e[k] * DT
        self.force[0], self.force[1], self.force[2], self.force[5] = tau
        sim.set_input("rov.force", self.force)
        return self.force


def run(scene: pathlib.Path, duration: float) -> dict:
    """One closed-loop run: the controller at k DT, each sample an exact landing."""
    start, cpu = time.perf_counter(), time.process_time()
    sim = undertow.Simulator.from_file(scene)
    ctl = StationKeeping(TARGET)
    samples = round(duration / DT)
    errors = []
    for k in range(samples + 1):
        ctl.update(sim)
        if k * DT > duration / 2:
            p = sim.sensor("rov.pose")
            errors.append(float(np.linalg.norm(TARGET[:3] - p[:3])))
        if k < samples:
            sim.advance_to((k + 1) * DT, exact=True)
    pose = sim.sensor("rov.pose")
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    stats = sim.stats()
    return {
        "wall_s": wall,
        "cpu_s": cpu,
        "rhs_evals": stats["rhs_evals"],
        "sensor_evals": stats["sensor_evals"],
        "accepted": stats["accepted"],
        "pose": pose.tolist(),
        "rms_error": math.sqrt(sum(x * x for x in errors) / max(len(errors), 1)),
        "max_error": max(errors, default=0.0),
    }


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def rust(exe: pathlib.Path, scene: pathlib.Path, duration: float) -> dict:
    cpu = children_cpu()
    out = subprocess.run([str(exe), str(scene), str(duration)], check=True,
                         capture_output=True, text=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    r["cpu_s"] = children_cpu() - cpu  # the whole process: start-up included
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = ROOT / "assets" / "scenes" / "rov_station_keeping.ron"
    if not default.exists():
        default = ROOT / "assets" / "scenes" / "tethered_rov.ron"
    ap.add_argument("--scene", type=pathlib.Path, default=default)
    ap.add_argument("--duration", type=float, default=60.0, help="seconds simulated")
    ap.add_argument("--bench", type=int, default=0, metavar="N",
                    help="time N runs of each against the Rust controller, alternating")
    ap.add_argument("--rust-exe", type=pathlib.Path,
                    default=ROOT / "target" / "release" / "examples" / "station_keeping_timing")
    args = ap.parse_args()
    if args.bench == 0:
        r = run(args.scene, args.duration)
        print(f"{args.scene.name}: {args.duration} s in {r['wall_s']:.3f} s wall, "
              f"{r['rhs_evals']} RHS evaluations (+{r['sensor_evals']} for sensors); "
              f"RMS error over the second half {r['rms_error']:.3f} m, max {r['max_error']:.3f} m; "
              f"final pose {np.round(r['pose'], 4).tolist()}")
        return
    py, rs = [], []
    for i in range(args.bench):
        # both orders alternated: a drift in the machine's load falls on both sides
        if i % 2 == 0:
            py.append(run(args.scene, args.duration))
            rs.append(rust(args.rust_exe, args.scene, args.duration))
        else:
            rs.append(rust(args.rust_exe, args.scene, args.duration))
            py.append(run(args.scene, args.duration))
    for i, (p, r) in enumerate(zip(py, rs)):
        print(f"run {i}: python {p['wall_s']:.3f} s wall {p['cpu_s']:.3f} s CPU ({p['rhs_evals']} RHS), "
              f"rust {r['wall_s']:.3f} s wall {r['cpu_s']:.3f} s CPU ({r['rhs_evals']} RHS), "
              f"ratio {p['wall_s'] / r['wall_s']:.3f} wall, {p['cpu_s'] / r['cpu_s']:.3f} CPU")
    tp = sorted(p["wall_s"] for p in py)[len(py) // 2]
    tr = sorted(r["wall_s"] for r in rs)[len(rs) // 2]
    cp = sorted(p["cpu_s"] for p in py)[len(py) // 2]
    cr = sorted(r["cpu_s"] for r in rs)[len(rs) // 2]
    print(f"median CPU: python {cp:.3f} s, rust {cr:.3f} s (process), ratio {cp / cr:.3f}")
    dpose = max(abs(a - b) for a, b in zip(py[0]["pose"], rs[0]["pose"]))
    print(f"median: python {tp:.3f} s, rust {tr:.3f} s, ratio {tp / tr:.3f}; "
          f"RHS evaluations {py[0]['rhs_evals']} vs {rs[0]['rhs_evals']}; "
          f"final poses differ by at most {dpose:.2e}")


if __name__ == "__main__":
    main()
