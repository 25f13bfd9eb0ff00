//! A synthetic run directory shaped like the paper's scenarios 5.1 / 5.2, for tests and the
//! `render_synthetic` example. It depends on std and the crate's column names only so that
//! integration tests and examples can include it with `#[path]`.
//!
//! Kinematics follow the pinned scenario: root fixed at the origin; fast end at (0, 0, -50) for
//! 0-10 s, rising at 1 m/s to (0, 0, -25) at 35 s, at rest until 45 s, then moving at +1 m/s in x
//! to (25, 0, -25) at 70 s. The tether is a curve from root to fast end bowed downstream (-x, the
//! current's direction), its bow chosen so that the polyline through the nodes has the length
//! L_a = L_r (1 + e(t)) with a small known e(t).
#![allow(dead_code)]

use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// What to put into the synthetic run.
#[derive(Debug, Clone)]
pub struct SynthSpec {
    /// Scenario 5.2: haul in 0.5 m/s over 10-35 s, pay out 45-70 s, coiling elements at the root.
    pub variable_length: bool,
    /// Make the run look like a soft LMS model: larger, lagging length error and tension ripple.
    pub lms_like: bool,
    /// Write nodes.csv.
    pub with_nodes: bool,
    /// Write `current_w` = (-1, 0, 0) into summary.json (otherwise null).
    pub current: bool,
    /// Number of output rows (701 = 0..70 s every 0.1 s).
    pub rows: usize,
    /// Number of elements N (nodes 0..N+1 are written).
    pub elements: usize,
    /// Tether name.
    pub tether: String,
}

impl Default for SynthSpec {
    fn default() -> Self {
        SynthSpec {
            variable_length: false,
            lms_like: false,
            with_nodes: true,
            current: true,
            rows: 701,
            elements: 9,
            tether: "umbilical".into(),
        }
    }
}

/// Full length of the tether, m (paper: 100 m).
pub const L_FULL: f64 = 100.0;
/// Duration, s.
pub const DURATION: f64 = 70.0;

/// Fast-end position at time t, m.
pub fn fast_end(t: f64) -> [f64; 3] {
    if t < 10.0 {
        [0.0, 0.0, -50.0]
    } else if t < 35.0 {
        [0.0, 0.0, -50.0 + (t - 10.0)]
    } else if t < 45.0 {
        [0.0, 0.0, -25.0]
    } else {
        [t.min(70.0) - 45.0, 0.0, -25.0]
    }
}

/// Released length L_r at time t, m.
pub fn paid_out(spec: &SynthSpec, t: f64) -> f64 {
    if !spec.variable_length {
        return L_FULL;
    }
    if t < 10.0 {
        L_FULL
    } else if t < 35.0 {
        L_FULL - 0.5 * (t - 10.0)
    } else if t < 45.0 {
        L_FULL - 12.5
    } else {
        L_FULL - 12.5 + 0.5 * (t.min(70.0) - 45.0)
    }
}

/// Relative length error (L_a - L_r) / L_r at time t.
pub fn length_error(spec: &SynthSpec, t: f64) -> f64 {
    if spec.lms_like {
        // A soft spring chain stretches under load and lags behind the prescribed motion.
        0.004 + 0.006 * (1.0 - (-(t / 15.0)).exp()) + 0.002 * (0.9 * t).sin()
    } else if spec.variable_length && (10.0..35.0).contains(&t) {
        4.5e-4 * (std::f64::consts::PI * (t - 10.0) / 25.0).sin() + 1e-4
    } else {
        1e-4 + 1.2e-4 * (0.3 * t).sin().powi(2)
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Points of the bowed curve from `r` to `f` at `n + 1` equally spaced parameters, with bow `b`.
fn curve(r: [f64; 3], f: [f64; 3], b: f64, n: usize) -> Vec<[f64; 3]> {
    let chord = sub(f, r);
    // In-plane normal pointing to -x (downstream); the chord is never horizontal along x here
    // except at the end, where (chord_z, -chord_x) still points away from +x for chord_z < 0.
    let c = unit(chord);
    let mut nrm = [c[2], 0.0, -c[0]];
    if nrm[0] > 0.0 {
        nrm = [-nrm[0], 0.0, -nrm[2]];
    }
    (0..=n)
        .map(|k| {
            let s = k as f64 / n as f64;
            let bow = b * (std::f64::consts::PI * s).sin();
            [
                r[0] + s * chord[0] + bow * nrm[0],
                r[1] + s * chord[1],
                r[2] + s * chord[2] + bow * nrm[2],
            ]
        })
        .collect()
}

fn polyline_length(p: &[[f64; 3]]) -> f64 {
    p.windows(2).map(|w| norm(sub(w[1], w[0]))).sum()
}

/// The hanging nodes (root, released elements, fast end) whose polyline has length `length`.
pub fn shape(t: f64, length: f64, segments: usize) -> Vec<[f64; 3]> {
    let r = [0.0, 0.0, 0.0];
    let f = fast_end(t);
    let (mut lo, mut hi) = (0.0, length);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if polyline_length(&curve(r, f, mid, segments)) < length {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    curve(r, f, 0.5 * (lo + hi), segments)
}

/// Number of elements coiled on the root winch at released length `l_r`.
pub fn coiled(spec: &SynthSpec, l_r: f64) -> usize {
    let link = L_FULL / (spec.elements + 1) as f64;
    (((L_FULL - l_r) / link).floor() as usize).min(spec.elements)
}

/// Writes timeseries.csv, summary.json and (if asked) nodes.csv into `dir` (created if missing).
pub fn write_run(dir: &Path, spec: &SynthSpec) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let tn = &spec.tether;
    let n = spec.elements;
    let mut ts = String::new();
    let mut header = vec!["t".to_string()];
    // The columns a run is read by, which a test checks against the tether's own.
    for c in undertow_plot::TETHER_COLUMNS {
        header.push(format!("{tn}.{c}"));
    }
    // A point and an unknown extra column: readers must ignore what they do not use.
    for c in ["fast.x", "fast.y", "fast.z", "integrator.h"] {
        header.push(c.to_string());
    }
    ts.push_str(&header.join(","));
    ts.push('\n');
    let mut nodes = String::from("t,tether,node,x,y,z,released\n");
    let mut max_err: f64 = 0.0;
    for i in 0..spec.rows {
        let t = if spec.rows > 1 {
            DURATION * i as f64 / (spec.rows - 1) as f64
        } else {
            0.0
        };
        let l_r = paid_out(spec, t);
        let e = length_error(spec, t);
        max_err = max_err.max(e.abs());
        let l_a = l_r * (1.0 + e);
        let k = if spec.variable_length {
            coiled(spec, l_r)
        } else {
            0
        };
        let hanging = shape(t, l_a, n - k + 1);
        // Tensions: the root carries the drag of the whole tether, the fast end more as it moves
        // against the current; the LMS-like run rings.
        let ripple = if spec.lms_like {
            1.0 + 0.15 * (2.1 * t).sin()
        } else {
            1.0
        };
        let haul = if spec.variable_length && (10.0..35.0).contains(&t) {
            1.6
        } else {
            1.0
        };
        let t_root = (60.0 + 40.0 * t / DURATION + 10.0 * (0.4 * t).sin()) * ripple * haul;
        let t_fast = (90.0 + 300.0 * (t / DURATION).powi(2)) * ripple * haul;
        let d_root = unit(sub(hanging[1], hanging[0]));
        let d_fast = unit(sub(hanging[hanging.len() - 2], hanging[hanging.len() - 1]));
        let side = 0.02 * (0.7 * t).sin();
        let f_root = [t_root * d_root[0], t_root * side, t_root * d_root[2]];
        let f_fast = [t_fast * d_fast[0], -t_fast * side, t_fast * d_fast[2]];
        let fe = fast_end(t);
        let row = [
            t,
            norm(f_root),
            norm(f_fast),
            f_root[0],
            f_root[1],
            f_root[2],
            f_fast[0],
            f_fast[1],
            f_fast[2],
            l_a,
            l_r,
            e,
            fe[0],
            fe[1],
            fe[2],
            1e-3,
        ];
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
        ts.push_str(&cells.join(","));
        ts.push('\n');
        if spec.with_nodes {
            let tt = format!("{t:.4}");
            // Node 0: the root mount.
            let _ = writeln!(nodes, "{tt},{tn},0,{},{},{},1", 0.0, 0.0, 0.0);
            // Coiled elements sit at the winch (offset so a wrongly drawn one would show).
            for m in 1..=k {
                let _ = writeln!(nodes, "{tt},{tn},{m},{},{},{},0", 5.0, 0.0, 5.0);
            }
            for (j, p) in hanging.iter().enumerate().skip(1) {
                let _ = writeln!(nodes, "{tt},{tn},{},{},{},{},1", k + j, p[0], p[1], p[2]);
            }
        }
    }
    std::fs::write(dir.join("timeseries.csv"), ts)?;
    if spec.with_nodes {
        std::fs::write(dir.join("nodes.csv"), nodes)?;
    }
    let current = if spec.current {
        "[-1.0, 0.0, 0.0]"
    } else {
        "null"
    };
    let scene = if spec.variable_length {
        "synthetic-5.2"
    } else {
        "synthetic-5.1"
    };
    let summary = format!(
        r#"{{
  "scene": "{scene}",
  "duration": {DURATION},
  "wall_seconds": 0.05,
  "realtime_factor": 1400.0,
  "integrator": {{ "method": "dopri5", "steps": 4000, "rejected": 120, "rhs_evals": 24000 }},
  "tethers": {{ "{tn}": {{ "max_abs_length_error": {max_err}, "max_tension_from": 120.0, "max_tension_to": 400.0 }} }},
  "current_w": {current}
}}
"#
    );
    std::fs::write(dir.join("summary.json"), summary)?;
    Ok(())
}
