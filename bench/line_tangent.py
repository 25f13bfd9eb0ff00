#!/usr/bin/env python3
"""A third lumped-mass code for bench/moordyn_line.py's line, written in numpy (for
docs/performance.md, "Suspended line with a harmonic fairlead: against MoorDyn"): the same
nodes, segments, weight, drag, added mass and fairlead motion as MoorDyn and undertow's LMS,
with the node's unit tangent (the one its drag splits the flow by, and its added mass is
normal to) chosen either way:

- `node`: the chord of its two neighbours, r[i+1] - r[i-1] normalised (MoorDyn's Line.cpp);
- `link`: its own link, toward the next node (undertow's element tangent).

Fixed-step RK4 (dt 5e-4 s at 40 segments), started from MoorDyn's static shape (its
dynamic-relaxation initial condition), the fairlead on its prescribed path at every stage.
Writes OUT/<tag>.json (t, top tension) and prints mean, amplitude and first harmonic over
32-56 s. About 50 s of CPU per run at 40 segments.

    .venv-moordyn/bin/python bench/line_tangent.py --out out/line_tangent --mass-tangent node --drag-tangent link
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

import numpy as np

import moordyn_line as ml
from moordyn_paper import Silence, ensure_moordyn


def static_shape(md, work: Path, segs: int) -> np.ndarray:
    """MoorDyn's initial condition of the line with `segs` segments: node positions [m]."""
    work.mkdir(parents=True, exist_ok=True)
    deck = (work / "line.txt").resolve()
    deck.write_text(ml.DECK.format(diam=ml.DIAM, mass=ml.MASS, ea=ml.EA, cd=ml.CD, ca=ml.CA,
                                   cdax=ml.CDAX, caax=0.0, ax=ml.ANCHOR[0], ay=ml.ANCHOR[1],
                                   az=ml.ANCHOR[2], fx=ml.FAIRLEAD[0], fy=ml.FAIRLEAD[1],
                                   fz=ml.FAIRLEAD[2], length=ml.LENGTH, segs=segs,
                                   dt=repr(5e-4 * 40 / segs), g=ml.G, rho=ml.RHO))
    cwd = os.getcwd()
    os.chdir(work)
    try:
        with Silence():
            system = md.Create(str(deck))
            x, v = ml.fairlead(0.0)
            md.Init(system, x, v)
        line = md.GetLine(system, 1)
        r = np.array([md.GetLineNodePos(line, i) for i in range(segs + 1)])
        with Silence():
            md.Close(system)
    finally:
        os.chdir(cwd)
    return r


def tangents(r: np.ndarray, kind: str) -> np.ndarray:
    """Unit tangents of the inner nodes 1..N-1 of nodes r (N + 1 of them)."""
    q = r[2:] - r[:-2] if kind == "node" else r[2:] - r[1:-1]
    return q / np.linalg.norm(q, axis=1)[:, None]


def simulate(r0: np.ndarray, mass_tangent: str, drag_tangent: str, dt: float):
    segs = len(r0) - 1
    l0 = ml.LENGTH / segs
    area = math.pi / 4.0 * ml.DIAM ** 2
    m = ml.MASS * l0
    mn = m + ml.CA * ml.RHO * area * l0  # across the line; none along it
    wz = -(m - ml.RHO * area * l0) * ml.G
    cn = 0.5 * ml.RHO * ml.DIAM * l0 * ml.CD
    ct = 0.5 * ml.RHO * math.pi * ml.DIAM * l0 * ml.CDAX
    anchor = np.array(ml.ANCHOR)

    def rhs(t, p, v):
        xf, vf = (np.array(a) for a in ml.fairlead(t))
        r = np.vstack([anchor, p, xf])
        d = r[1:] - r[:-1]
        length = np.linalg.norm(d, axis=1)
        qs = d / length[:, None]
        ten = ml.EA * np.maximum(length / l0 - 1.0, 0.0)
        f = ten[1:, None] * qs[1:] - ten[:-1, None] * qs[:-1]
        f[:, 2] += wz
        q = tangents(r, drag_tangent)
        vt = np.sum(q * -v, axis=1)
        vp = -v - vt[:, None] * q
        f += cn * np.linalg.norm(vp, axis=1)[:, None] * vp + ct * (np.abs(vt) * vt)[:, None] * q
        q = tangents(r, mass_tangent)
        fq = np.sum(q * f, axis=1)[:, None]
        return v, (f - fq * q) / mn + fq * q / m

    p, v = r0[1:-1].copy(), np.zeros((segs - 1, 3))
    steps, every = round(ml.DURATION / dt), round(ml.OUTPUT_DT / dt)
    out_t, out_ten = [], []
    for k in range(steps + 1):
        t = k * dt
        if k % every == 0:
            xf = np.array(ml.fairlead(t)[0])
            out_t.append(t)
            out_ten.append(ml.EA * (np.linalg.norm(xf - p[-1]) / l0 - 1.0))
        if k == steps:
            break
        a1 = rhs(t, p, v)
        a2 = rhs(t + dt / 2, p + dt / 2 * a1[0], v + dt / 2 * a1[1])
        a3 = rhs(t + dt / 2, p + dt / 2 * a2[0], v + dt / 2 * a2[1])
        a4 = rhs(t + dt, p + dt * a3[0], v + dt * a3[1])
        p = p + dt / 6 * (a1[0] + 2 * a2[0] + 2 * a3[0] + a4[0])
        v = v + dt / 6 * (a1[1] + 2 * a2[1] + 2 * a3[1] + a4[1])
    return {"t": out_t, "tension": out_ten}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--mass-tangent", choices=("node", "link"), default="node")
    ap.add_argument("--drag-tangent", choices=("node", "link"), default="node")
    ap.add_argument("--segments", type=int, default=ml.SEGS)
    args = ap.parse_args()
    md = ensure_moordyn()
    args.out.mkdir(parents=True, exist_ok=True)
    r0 = static_shape(md, args.out / f"ic_{args.segments}", args.segments)
    res = simulate(r0, args.mass_tangent, args.drag_tangent, 5e-4 * 40 / args.segments)
    tag = f"mass_{args.mass_tangent}_drag_{args.drag_tangent}_{args.segments}"
    (args.out / f"{tag}.json").write_text(json.dumps(res))
    s = ml.stats(res)
    print(f"{tag}: t0 {s['t0_n'] / 1e3:.3f} kN, mean {s['mean_n'] / 1e3:.3f} kN, amplitude "
          f"{s['amplitude_n'] / 1e3:.3f} kN, first harmonic {s['first_harmonic_n'] / 1e3:.3f} kN")


if __name__ == "__main__":
    main()
