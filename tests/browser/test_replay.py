"""The replay page (`undertow view`) in a real headless browser (Debian's chromium).

Runs the `undertow` binary (UNDERTOW_BIN, default target/release/undertow) on a 10 s cut of the
two-link scene, writes replay.html with `undertow view`, then loads it in headless chromium with
`#t=6.5` and checks: no script or console errors, the ROV position the page reports equals the
row of timeseries.csv at 6.5 s, and a screenshot is not blank and shows the tension colours of
both tethers. Standard library and pytest only (PNG decoded with zlib).
"""

import csv
import html
import json
import os
import re
import shutil
import struct
import subprocess
import tempfile
import zlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SEEK = 6.5
WINDOW = (1280, 800)
# The page's colour map (replay.html, STOPS), low -> high tension.
STOPS = [(0.0, (40, 60, 200)), (0.33, (30, 180, 200)), (0.5, (60, 200, 80)),
         (0.75, (240, 200, 40)), (1.0, (220, 40, 30))]


def colour_at(s):
    s = min(1.0, max(0.0, s))
    for (s0, a), (s1, b) in zip(STOPS, STOPS[1:]):
        if s <= s1:
            f = (s - s0) / (s1 - s0)
            return tuple(round(a[j] + f * (b[j] - a[j])) for j in range(3))
    return STOPS[-1][1]


def scale_of(t, scale):
    import math
    if scale["log"]:
        lo, hi = math.log10(scale["min"]), math.log10(scale["max"])
        return (math.log10(max(t, scale["min"])) - lo) / (hi - lo)
    return (t - scale["min"]) / (scale["max"] - scale["min"])


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.fail("no chromium on PATH: run .ci/browser_test.sh (installs Debian's chromium)")


def browser(args, url, tmp):
    profile = tempfile.mkdtemp(dir=tmp)
    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--no-first-run", "--hide-scrollbars", "--force-device-scale-factor=1",
           f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
           f"--window-size={WINDOW[0]},{WINDOW[1]}", "--virtual-time-budget=3000", *args, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def decode_png(path):
    """(width, height, rows of RGB tuples) of an 8-bit RGB or RGBA PNG."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), (depth, ctype)
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(width)])
        prev = line
    return width, height, rows


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    exe = Path(os.environ.get("UNDERTOW_BIN", ROOT / "target" / "release" / "undertow"))
    if not exe.exists():
        pytest.fail(f"{exe} not found: build it with `cargo build --release` or set UNDERTOW_BIN")
    tmp = tmp_path_factory.mktemp("replay")
    scene = (ROOT / "assets" / "scenes" / "vessel_cage_rov.ron").read_text()
    scene = scene.replace("duration: 60.0", "duration: 10.0")
    scene = re.sub(r"figures: \w+", "figures: None", scene)
    path = tmp / "two_link_10s.ron"
    path.write_text(scene)
    out = tmp / "run"
    subprocess.run([str(exe), "run", str(path), "--out", str(out)], check=True, timeout=600)
    view = subprocess.run([str(exe), "view", str(out)], check=True, capture_output=True,
                          text=True, timeout=120)
    print(view.stdout)
    return out


def page_state(run_dir, tmp_path):
    url = (run_dir / "replay.html").as_uri() + f"#t={SEEK}"
    r = browser(["--dump-dom"], url, tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    errors = re.search(r'<pre id="errors">(.*?)</pre>', r.stdout, re.S)
    state = re.search(r'<pre id="state">(.*?)</pre>', r.stdout, re.S)
    assert errors is not None and state is not None, r.stdout[:2000]
    return html.unescape(errors.group(1)), json.loads(html.unescape(state.group(1))), r.stderr


def test_page_is_self_contained(run_dir):
    text = (run_dir / "replay.html").read_text()
    assert "http:" not in text and "https:" not in text
    assert re.search(r"\bsrc\s*=", text) is None
    assert "/*UNDERTOW_DATA*/null" not in text


def test_seek_puts_the_rov_where_timeseries_has_it_without_errors(run_dir, tmp_path):
    errors, state, stderr = page_state(run_dir, tmp_path)
    assert errors.strip() == "", errors
    assert state["errors"] == 0
    assert "Uncaught" not in stderr, stderr[-2000:]
    assert abs(state["t"] - SEEK) < 1e-12
    with open(run_dir / "timeseries.csv") as f:
        row = next(r for r in csv.DictReader(f) if abs(float(r["t"]) - SEEK) < 1e-9)
    want = [float(row["rov.x"]), float(row["rov.y"]), float(row["rov.z"])]
    got = state["bodies"]["rov"]
    print("rov at", SEEK, "s: page", got, "timeseries", want)
    assert max(abs(a - b) for a, b in zip(got, want)) < 1e-9
    lift = next(t for t in state["tensions"] if t["tether"] == "lift")
    assert abs(lift["from"] - float(row["lift.tension_from"])) < 1e-9


def test_screenshot_is_not_blank_and_shows_the_tension_colours(run_dir, tmp_path):
    _, state, _ = page_state(run_dir, tmp_path)
    shot = tmp_path / "replay.png"
    url = (run_dir / "replay.html").as_uri() + f"#t={SEEK}"
    r = browser([f"--screenshot={shot}"], url, tmp_path)
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    w, h, rows = decode_png(shot)
    print(f"screenshot {w} x {h} px, {shot.stat().st_size} bytes")
    assert (w, h) == WINDOW
    x0, y0, cw, ch = [round(v) for v in state["canvas"]]
    px = [rows[y][x] for y in range(y0, min(h, y0 + ch)) for x in range(x0, min(w, x0 + cw))]
    ink = sum(1 for p in px if p != (255, 255, 255))
    print(f"canvas {cw} x {ch} px, {ink} not white")
    assert ink > 0.005 * len(px), "the canvas is blank"
    scale = state["scale"]
    for t in state["tensions"]:
        for end in ("from", "to"):
            c = colour_at(scale_of(t[end], scale))
            n = sum(1 for p in px if max(abs(p[j] - c[j]) for j in range(3)) <= 12)
            print(f"{t['tether']} {end} end: {t[end]:.1f} N -> rgb{c}: {n} px in the canvas")
            assert n >= 10, f"{t['tether']} {end}-end colour {c} not in the canvas"
