//! `replay.html`: one self-contained page (no network: its script draws on the browser's own
//! canvas) that animates a run's tethers, coloured by tension, and its bodies, boxes to scale.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use crate::complex::bodies;
use crate::figures::has_to_mount;
use crate::run::Run;
use crate::PlotError;

/// The page, with `/*UNDERTOW_DATA*/null` where the run's data goes.
const TEMPLATE: &str = include_str!("replay.html");
const DATA_SLOT: &str = "/*UNDERTOW_DATA*/null";

/// File name of the replay page inside a run directory.
pub const REPLAY_FILE: &str = "replay.html";

/// Default bound on the numbers embedded in the page (about 10 bytes each).
pub const DEFAULT_MAX_VALUES: usize = 3_000_000;
/// Most frames a page holds, whatever the budget.
pub const MAX_FRAMES: usize = 5_000;

/// What [`replay_html`] embedded.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayInfo {
    /// The page written.
    pub path: PathBuf,
    /// Output rows of the run.
    pub rows: usize,
    /// Frames embedded: every `stride`-th row from the first, and the last row.
    pub frames: usize,
    /// Row stride of the decimation (1: every row).
    pub stride: usize,
    /// Numbers embedded (positions, poses, tensions, times).
    pub values: usize,
    /// Size of the page, bytes.
    pub bytes: usize,
}

/// Rows kept: every `stride`-th from 0, and the last.
fn kept_rows(rows: usize, stride: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (0..rows).step_by(stride.max(1)).collect();
    if out.last() != Some(&(rows - 1)) {
        out.push(rows - 1);
    }
    out
}

/// Rounds a node coordinate to 0.1 mm (the page's size is mostly node positions).
fn mm(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// Writes `replay.html` for `run` at `path`, with at most about `max_values` numbers embedded
/// (node positions rounded to 0.1 mm; body poses, tensions and times exact). Needs `nodes.csv`
/// when the run has tethers.
pub fn replay_html(run: &Run, path: &Path, max_values: usize) -> Result<ReplayInfo, PlotError> {
    let times = run.times();
    let rows = times.len();
    let tethers = run.tethers();
    let bodies = bodies(run);
    // numbers per frame: node coordinates, two tensions per tether, six per body, the time
    let mut per_frame = 1 + 6 * bodies.len();
    let mut node_counts = Vec::with_capacity(tethers.len());
    for t in &tethers {
        let n = run.nodes_at(t, times[0])?.nodes.len();
        node_counts.push(n);
        per_frame += 3 * n + 2;
    }
    let frames_allowed = (max_values / per_frame.max(1)).clamp(2, MAX_FRAMES);
    // every stride-th row and the last: at most frames_allowed frames
    let stride = (rows.saturating_sub(1)).div_ceil(frames_allowed - 1).max(1);
    let keep = kept_rows(rows, stride);
    let kept_times: Vec<f64> = keep.iter().map(|&i| times[i]).collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: &[f64]| {
        for k in 0..3 {
            if p[k].is_finite() {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    };
    let mut tmin = f64::INFINITY;
    let mut tmax: f64 = 0.0;
    let mut tether_data = Vec::with_capacity(tethers.len());
    for t in &tethers {
        let mut nodes = Vec::with_capacity(keep.len());
        for &time in &kept_times {
            let snap = run.nodes_at(t, time)?;
            let mut flat = Vec::with_capacity(3 * snap.nodes.len());
            for n in snap.nodes.iter().filter(|n| n.released || n.index == 0) {
                grow(&n.position);
                flat.extend(n.position.iter().map(|x| mm(*x)));
            }
            nodes.push(flat);
        }
        let from = run.require(&format!("{t}.tension_from"))?;
        let to = run.require(&format!("{t}.tension_to"))?;
        let has_to = has_to_mount(run, t);
        let pick = |c: &[f64]| keep.iter().map(|&i| c[i]).collect::<Vec<f64>>();
        let (f, tt) = (pick(from), pick(to));
        for v in f.iter().chain(if has_to { tt.iter() } else { [].iter() }) {
            if v.is_finite() {
                tmax = tmax.max(*v);
                if *v > 0.0 {
                    tmin = tmin.min(*v);
                }
            }
        }
        tether_data.push(json!({
            "name": t,
            "nodes": nodes,
            "tension_from": f,
            "tension_to": tt,
            "has_to": has_to,
        }));
    }
    let mut body_data = Vec::with_capacity(bodies.len());
    for b in &bodies {
        let pose: Vec<[f64; 6]> = keep
            .iter()
            .map(|&i| {
                let p = [
                    b.pose[0][i],
                    b.pose[1][i],
                    b.pose[2][i],
                    b.pose[3][i],
                    b.pose[4][i],
                    b.pose[5][i],
                ];
                grow(&p[..3]);
                if let Some(cs) = b.corners(i) {
                    for c in cs {
                        grow(&c);
                    }
                }
                p
            })
            .collect();
        body_data.push(json!({ "name": b.name, "dims": b.dims, "pose": pose }));
    }
    if lo[0] > hi[0] {
        return Err(PlotError::Data {
            file: run.dir().join(crate::TIMESERIES_FILE),
            message: "no tether and no body positions: nothing to replay".into(),
        });
    }
    if !tmin.is_finite() {
        tmin = 1.0;
    }
    // A tether that goes slack for an instant would stretch a logarithmic scale over tens of
    // decades: four decades below the largest tension are shown, lower ones get the lowest colour.
    let tmin = tmin.max(1e-4 * tmax);
    let tmax = tmax.max(tmin * 1.001);
    // Tensions of a complex span decades (a lift umbilical's kN, an excursion tether's N): a
    // logarithmic colour scale shows both.
    let log = tmax / tmin > 100.0;
    let tmin_scale = if log { tmin } else { 0.0 };
    let center: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let radius = (0..3)
        .map(|k| 0.5 * (hi[k] - lo[k]))
        .fold(0.0_f64, f64::max)
        .max(1.0);
    let values = keep.len() * per_frame;
    let note = if stride == 1 {
        format!("all {rows} output rows embedded ({values} numbers)")
    } else {
        format!(
            "decimated: every {stride}th of {rows} output rows ({} frames, {values} numbers; bound {max_values}); positions between frames interpolated linearly",
            keep.len()
        )
    };
    let duration = times[rows - 1];
    let data = json!({
        "scene": run.summary().and_then(|s| s.scene.clone()).unwrap_or_else(|| run.dir().display().to_string()),
        "duration": duration,
        "times": kept_times,
        "tethers": tether_data,
        "bodies": body_data,
        "current": run.current(),
        "seabed": Value::Null,
        "bounds": [[lo[0], hi[0]], [lo[1], hi[1]], [lo[2], hi[2]]],
        "center": center,
        "radius": radius,
        "tension_scale": { "min": tmin_scale, "max": tmax, "log": log },
        "note": format!("{note}. Tether colour: tension drawn linearly between the two mount tensions (the run writes no per-link tension)."),
    });
    // `</` would end the script element early.
    let text = serde_json::to_string(&data)
        .map_err(|e| PlotError::InvalidArgument(format!("replay data: {e}")))?
        .replace("</", "<\\/");
    let page = TEMPLATE.replacen(DATA_SLOT, &text, 1);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        crate::render::ensure_dir(dir)?;
    }
    std::fs::write(path, &page).map_err(|e| PlotError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    Ok(ReplayInfo {
        path: path.to_path_buf(),
        rows,
        frames: keep.len(),
        stride,
        values,
        bytes: page.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_rows_take_every_stride_and_the_last() {
        assert_eq!(kept_rows(5, 1), vec![0, 1, 2, 3, 4]);
        assert_eq!(kept_rows(10, 4), vec![0, 4, 8, 9]);
        assert_eq!(kept_rows(9, 4), vec![0, 4, 8]);
        assert!(TEMPLATE.contains(DATA_SLOT));
    }
}
