#!/usr/bin/env python3
"""A heavy elastic line with a harmonically moving fairlead in MoorDyn 2.7 and in undertow (LMS
and ACEAM), for docs/performance.md ("Suspended line with a harmonic fairlead: against MoorDyn").

The line (150 m, 40 kg/m, d = 0.08 m, EA = 2e8 N) hangs between a fixed lower end at
(0, 0, -120) and a fairlead at (90, 0, -20), fully suspended and fully submerged (MoorDyn's
seabed is put at 1000 m, far below the line; undertow has neither seabed nor free surface in
this scene). The fairlead moves harmonically along the chord from the anchor, 4 m at an 8 s
period, ramped in over 16 s by the same quintic smoothstep undertow's `Harmonic(ramp: ..)` uses; both codes start from
their static equilibrium (MoorDyn: its dynamic-relaxation initial condition; undertow:
`initial_shape: Equilibrium`). The top tension of both is the tension of the last segment at
the fairlead (undertow's `tension_to`; for MoorDyn EA times the strain of its last segment,
computed from its node positions, which is its segment tension with BA = 0): the same end-force
definition, without the end node's share of weight and drag. Reported over the last three
periods (32-56 s): mean, amplitude ((max - min) / 2) and first harmonic of the top tension, and
the CPU time of each code. MoorDyn is stepped in 1 ms `Step`s, each given the secant velocity of
the fairlead over it (see `run_moordyn`: with 10 ms steps and the fairlead's own velocity its
amplitude read 15 % low).

Usage (not run by CI; MoorDyn is pip-installed on first use, so run it in a virtual
environment):

    python3 -m venv .venv-moordyn
    cargo build --release
    .venv-moordyn/bin/python bench/moordyn_line.py --undertow target/release/undertow \\
        --out out/moordyn_line

`--elements N` sets undertow's element count (MoorDyn N + 1 segments, its dtM in proportion to
the segment length). Writes OUT/moordyn_line.json, the undertow scenes and runs under OUT, and prints a Markdown table.
`--axial-added-mass` sets the axial added-mass coefficient of both codes (MoorDyn's CaAx and
undertow's `added_mass: (normal, axial)` tuple; default 0, a slender line's physics; equal to
`--added-mass` gives undertow's isotropic model and the rope slack).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import time
from pathlib import Path

# the paper comparison's MoorDyn installer and console silencer (this script's directory is on
# sys.path when it is run as bench/moordyn_line.py)
from moordyn_paper import MOORDYN_VERSION, Silence, ensure_moordyn

LENGTH = 150.0
DIAM = 0.08
MASS = 40.0
EA = 2.0e8
CD, CDAX, CA = 1.2, 0.008, 1.0
CAAX = 0.0
ELEMENTS = 39  # undertow's N: N + 1 = 40 segments, as MoorDyn's NumSegs
SEGS = ELEMENTS + 1
ANCHOR = (0.0, 0.0, -120.0)
FAIRLEAD = (90.0, 0.0, -20.0)
# fairlead motion along the chord (anchor to fairlead): 4 m amplitude, 8 s period
CHORD = (0.6689, 0.0, 0.7433)
AMPLITUDE, PERIOD, RAMP = 4.0, 8.0, 16.0
DURATION = 56.0
WINDOW = (32.0, 56.0)
OUTPUT_DT = 0.01
RHO, G = 1025.0, 9.81


def fairlead(t: float):
    """Position and velocity of the fairlead at t: undertow's Harmonic with a quintic ramp."""
    w = 2.0 * math.pi / PERIOD
    h, hd = AMPLITUDE * math.sin(w * t), AMPLITUDE * w * math.cos(w * t)
    if t <= 0.0:
        r, rd = 0.0, 0.0
    elif t < RAMP:
        s = t / RAMP
        r = s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)
        rd = 30.0 * s * s * (1.0 - s) ** 2 / RAMP
    else:
        r, rd = 1.0, 0.0
    x = [FAIRLEAD[k] + CHORD[k] * r * h for k in range(3)]
    v = [CHORD[k] * (r * hd + rd * h) for k in range(3)]
    return x, v


DECK = """--------------------- MoorDyn Input File ------------------------------------
Suspended elastic line, harmonic fairlead (undertow bench/moordyn_line.py)
----------------------- LINE TYPES ------------------------------------------
TypeName   Diam    Mass/m   EA      BA/-zeta  EI   Cd    Ca    CdAx   CaAx
(name)     (m)     (kg/m)   (N)     (N-s/-)   (-)  (-)   (-)   (-)    (-)
wire       {diam}  {mass}   {ea}    0         0    {cd}  {ca}  {cdax} {caax}
---------------------- POINTS --------------------------------
ID   Attachment  X       Y     Z      Mass   Volume  CdA    CA
(#)   (-)        (m)     (m)   (m)    (kg)   (m^3)   (m^2)  (-)
1    Fixed       {ax}    {ay}  {az}   0      0       0      0
2    Coupled     {fx}    {fy}  {fz}   0      0       0      0
---------------------- LINES --------------------------------------
ID   LineType   AttachA  AttachB  UnstrLen  NumSegs  LineOutputs
(#)   (name)     (#)      (#)       (m)       (-)     (-)
1    wire       1        2        {length}  {segs}   -
---------------------- OPTIONS -----------------------------------------
0        writeLog
{dt}     dtM
RK4      tScheme
{g}      g
{rho}    rho
1000     WtrDpth
300      TmaxIC
4.0      CdScaleIC
1e-6     threshIC
----------------------- OUTPUTS -----------------------------------------
------------------------- need this line --------------------------------------
"""


def top_tension_md(md, line) -> float:
    a = md.GetLineNodePos(line, SEGS - 1)
    b = md.GetLineNodePos(line, SEGS)
    strain = math.dist(a, b) / (LENGTH / SEGS) - 1.0
    return EA * max(strain, 0.0)


def run_moordyn(md, work: Path, dt: float, caax: float, coupling: float):
    """MoorDyn over `coupling`-long `Step`s. Inside a `Step` MoorDyn moves a coupled point at
    the velocity it is given from the position it is given (Point::updateFairlead): with the
    fairlead's own velocity at the start of each step its path overshoots the prescribed one by
    a dt^2 / 2 at the step's end (1.2e-4 m at 0.01 s here), the very instant the tension is
    read, and with EA / l = 5.3e7 N/m on the last segment that is kilonewtons. So each step is
    given the secant velocity (x(t + dt) - x(t)) / dt: the path is the prescribed one at every
    step boundary and within a dt^2 / 8 between them."""
    work.mkdir(parents=True, exist_ok=True)
    deck = (work / "line.txt").resolve()
    deck.write_text(DECK.format(diam=DIAM, mass=MASS, ea=EA, cd=CD, ca=CA, cdax=CDAX, caax=caax,
                                ax=ANCHOR[0], ay=ANCHOR[1], az=ANCHOR[2], fx=FAIRLEAD[0],
                                fy=FAIRLEAD[1], fz=FAIRLEAD[2], length=LENGTH, segs=SEGS,
                                dt=repr(dt), g=G, rho=RHO))
    t_out, ten = [], []
    cwd = os.getcwd()
    os.chdir(work)
    try:
        with Silence():
            system = md.Create(str(deck))
            x, v = fairlead(0.0)
            c0 = time.process_time()
            md.Init(system, x, v)
            cpu_ic = time.process_time() - c0
        line = md.GetLine(system, 1)
        steps = round(DURATION / coupling)
        every = round(OUTPUT_DT / coupling)
        cpu = 0.0
        for k in range(steps + 1):
            t = k * coupling
            if k % every == 0:
                t_out.append(t)
                ten.append(top_tension_md(md, line))
            if k == steps:
                break
            x, _ = fairlead(t)
            x1, _ = fairlead(t + coupling)
            v = [(x1[i] - x[i]) / coupling for i in range(3)]
            c0 = time.process_time()
            with Silence():
                md.Step(system, x, v, t, coupling)
            cpu += time.process_time() - c0
        with Silence():
            md.Close(system)
    finally:
        os.chdir(cwd)
    return {"t": t_out, "tension": ten, "cpu_s": cpu, "cpu_ic_s": cpu_ic}


def undertow_scene(model: str) -> str:
    models = {
        "lms": f"LumpedMass(stiffness: {EA!r}, damping: 0.0)",
        # a rope takes one added-mass coefficient: with normal and axial ones, a rod (the
        # line stays taut here)
        "aceam": "Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint, slack: "
                 + ("Rope)" if CAAX == CA else "Rod)"),
    }
    added = f"{CA}" if CAAX == CA else f"({CA}, {CAAX})"
    return f"""// bench/moordyn_line.py: suspended elastic line, harmonic fairlead ({model})
Scene(
    name: "moordyn-line-{model}",
    duration: {DURATION},
    gravity: {G},
    water: Some(Water(density: {RHO}, current: Uniform((0.0, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-6, atol: 1e-8),
    output: Output(dt: {OUTPUT_DT}),
    points: [
        Point(name: "anchor", motion: Fixed(({ANCHOR[0]}, {ANCHOR[1]}, {ANCHOR[2]}))),
        Point(name: "fairlead", motion: Harmonic(
            mean: ({FAIRLEAD[0]}, {FAIRLEAD[1]}, {FAIRLEAD[2]}),
            components: [(amplitude: ({AMPLITUDE * CHORD[0]!r}, 0.0, {AMPLITUDE * CHORD[2]!r}), period: {PERIOD}, phase: 0.0)],
            ramp: Some({RAMP}),
        )),
    ],
    bodies: [],
    tethers: [
        Tether(
            name: "line",
            from: Mount(at: "anchor"),
            to: Mount(at: "fairlead"),
            length: {LENGTH},
            elements: {ELEMENTS},
            diameter: {DIAM},
            linear_density: {MASS},
            drag: Drag(normal: {CD}, tangential: {CDAX}, lateral: 0.0),
            added_mass: {added},
            model: {models[model]},
            initial_shape: Equilibrium,
            winch: None,
        ),
    ],
)
"""


def run_undertow(exe: Path, out: Path, model: str):
    out.mkdir(parents=True, exist_ok=True)
    scene = out / f"line_{model}.ron"
    scene.write_text(undertow_scene(model))
    run_dir = out / f"run_{model}"
    c0 = os.times()
    subprocess.check_call([str(exe), "run", str(scene), "--out", str(run_dir), "--no-figures"],
                          stdout=subprocess.DEVNULL)
    c1 = os.times()
    rows = list(csv.DictReader((run_dir / "timeseries.csv").open()))
    summary = json.loads((run_dir / "summary.json").read_text())
    return {
        "t": [float(r["t"]) for r in rows],
        "tension": [float(r["line.tension_to"]) for r in rows],
        "cpu_s": (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system),
        "integration_wall_s": summary.get("wall_seconds"),
        "rhs_evals": summary["integrator"]["rhs_evals"],
        "steps": summary["integrator"]["steps"],
    }


def stats(r):
    w = [x for t, x in zip(r["t"], r["tension"]) if WINDOW[0] - 1e-9 <= t <= WINDOW[1] + 1e-9]
    # the first harmonic at the fairlead's period over the window's whole periods
    om = 2.0 * math.pi / PERIOD
    h = [(t, x) for t, x in zip(r["t"], r["tension"]) if WINDOW[0] - 1e-9 <= t < WINDOW[1] - 1e-9]
    c = 2.0 / len(h) * sum(x * math.cos(om * t) for t, x in h)
    s = 2.0 / len(h) * sum(x * math.sin(om * t) for t, x in h)
    return {"mean_n": sum(w) / len(w), "amplitude_n": (max(w) - min(w)) / 2.0,
            "first_harmonic_n": math.hypot(c, s), "t0_n": r["tension"][0]}


def main():
    global CA, CAAX, CD, CDAX, ELEMENTS, SEGS
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--undertow", type=Path, default=Path("target/release/undertow"))
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--dt", type=float, default=None,
                    help="MoorDyn dtM [s] (RK4; default 5e-4 s at 40 segments, in proportion "
                         "to the segment length)")
    ap.add_argument("--coupling", type=float, default=1e-3,
                    help="MoorDyn's coupling step [s]: the length of each Step (the tension is "
                         "read and the fairlead set between steps)")
    ap.add_argument("--elements", type=int, default=ELEMENTS,
                    help="undertow's element count N (MoorDyn gets N + 1 segments)")
    ap.add_argument("--axial-added-mass", type=float, default=0.0,
                    help="axial added-mass coefficient of both codes (MoorDyn CaAx, undertow's "
                         "added_mass axial)")
    ap.add_argument("--added-mass", type=float, default=CA,
                    help="normal added-mass coefficient of both codes (undertow's isotropic C_a)")
    ap.add_argument("--cd", type=float, default=CD,
                    help="normal drag coefficient of both codes (0 with --cdax 0: no drag, which "
                         "tells inertia from damping)")
    ap.add_argument("--cdax", type=float, default=CDAX,
                    help="axial drag coefficient of both codes (on pi d l)")
    args = ap.parse_args()
    CD, CDAX = args.cd, args.cdax
    CA = args.added_mass
    CAAX = args.axial_added_mass
    ELEMENTS, SEGS = args.elements, args.elements + 1
    if args.dt is None:
        args.dt = 5e-4 * 40 / SEGS
    if abs(round(OUTPUT_DT / args.coupling) * args.coupling - OUTPUT_DT) > 1e-12:
        ap.error(f"--coupling {args.coupling}: must divide the output step {OUTPUT_DT} s")
    md = ensure_moordyn()
    args.out.mkdir(parents=True, exist_ok=True)
    res = {"moordyn": run_moordyn(md, args.out / "moordyn", args.dt, args.axial_added_mass,
                                     args.coupling)}
    for model in ("lms", "aceam"):
        res[model] = run_undertow(args.undertow, args.out, model)
    ref = stats(res["moordyn"])
    table = ["| code | top tension at t = 0 [kN] | mean [kN] | amplitude [kN] | first harmonic [kN] "
             "| mean vs MoorDyn | amplitude vs MoorDyn | CPU [s] |",
             "|---|---|---|---|---|---|---|---|"]
    summary = {"settings": {"dtM": args.dt, "coupling": args.coupling, "elements": ELEMENTS,
                            "segments": SEGS, "Ca": CA, "CaAx": args.axial_added_mass, "Cd": CD,
                            "CdAx": CDAX, "window_s": WINDOW}}
    for name in ("moordyn", "lms", "aceam"):
        s = stats(res[name])
        s["cpu_s"] = res[name]["cpu_s"]
        for k in ("rhs_evals", "steps", "cpu_ic_s", "integration_wall_s"):
            if k in res[name]:
                s[k] = res[name][k]
        s["mean_vs_moordyn"] = s["mean_n"] / ref["mean_n"] - 1.0
        s["amplitude_vs_moordyn"] = s["amplitude_n"] / ref["amplitude_n"] - 1.0
        summary[name] = s
        label = {"moordyn": f"MoorDyn {MOORDYN_VERSION} ({SEGS} segments, RK4, dtM "
                            f"{args.dt:g} s, Step {args.coupling:g} s, CaAx "
                            f"{args.axial_added_mass:g})",
                 "lms": f"undertow LMS (N = {ELEMENTS}, Dopri5 1e-6)",
                 "aceam": f"undertow ACEAM exact, constraint ends (N = {ELEMENTS}, Dopri5 "
                          "1e-6)"}[name]
        table.append(f"| {label} | {s['t0_n'] / 1e3:.3f} | {s['mean_n'] / 1e3:.3f} | "
                     f"{s['amplitude_n'] / 1e3:.3f} | {s['first_harmonic_n'] / 1e3:.3f} | "
                     f"{s['mean_vs_moordyn'] * 100:+.2f} % | "
                     f"{s['amplitude_vs_moordyn'] * 100:+.2f} % | {s['cpu_s']:.2f} |")
    (args.out / "moordyn_line.json").write_text(json.dumps(summary, indent=2))
    print("\n".join(table))


if __name__ == "__main__":
    main()
