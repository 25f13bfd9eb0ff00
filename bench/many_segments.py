#!/usr/bin/env python3
"""Scenes for docs/performance.md, "Point motions with many segments": a heaving fairlead written
as S piecewise segments (S = 3000 .. 24000), and as one Harmonic motion. Usage: many_segments.py DIR"""
import math, sys
# A heaving fairlead written as S piecewise-constant-velocity segments (a sine of 1 m, 10 s),
# or as one Harmonic motion; a 20-element LMS line hanging from it.
def scene(S, harmonic=False, duration=60.0):
    if harmonic:
        motion = "Harmonic(mean: (30.0, 0.0, -10.0), components: [(amplitude: (0.0, 0.0, 1.0), period: 10.0, phase: 0.0)])"
    else:
        dt = duration / S
        segs = []
        for k in range(S):
            t0, t1 = k*dt, (k+1)*dt
            v = (math.sin(2*math.pi*t1/10) - math.sin(2*math.pi*t0/10)) / dt
            segs.append(f"(until: {t1!r}, velocity: (0.0, 0.0, {v!r}))")
        motion = "Piecewise(start: (30.0, 0.0, -10.0), segments: [" + ",".join(segs) + "])"
    return f"""Scene(
    name: "segments-{S}", duration: {duration}, gravity: 9.81,
    water: Some(Water(density: 1024.0, current: Uniform((0.0, 0.0, 0.0)))),
    solver: Dopri5(rtol: 1e-6, atol: 1e-8),
    output: Output(dt: 0.1),
    points: [Point(name: "anchor", motion: Fixed((0.0, 0.0, -40.0))), Point(name: "fairlead", motion: {motion})],
    bodies: [],
    tethers: [Tether(name: "line", from: Mount(at: "anchor"), to: Mount(at: "fairlead"), length: 55.0, elements: 20,
        diameter: 0.05, linear_density: 5.0, drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0), added_mass: 1.0,
        model: LumpedMass(stiffness: 1.0e6, damping: 0.0),
        initial_shape: Polyline([(0.0, 0.0, -40.0), (15.0, 0.0, -45.879556565045), (30.0, 0.0, -10.0)]), winch: None)],
)
"""
out = sys.argv[1]
for S in [3000, 6000, 12000, 24000]:
    open(f"{out}/seg_{S}.ron", "w").write(scene(S))
open(f"{out}/harmonic.ron", "w").write(scene(0, harmonic=True))
