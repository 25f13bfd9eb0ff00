//! `complex.gif`: the side view of the complex over time, for slides (plotters' GIF backend).

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::complex::side_frame;
use crate::render::{ensure_dir, ensure_font, render};
use crate::run::Run;
use crate::PlotError;

/// File name of the animation inside a run directory.
pub const ANIMATION_FILE: &str = "complex.gif";
/// Size of a frame, px.
pub const ANIMATION_SIZE: (u32, u32) = (1200, 750);

/// What [`side_animation`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationInfo {
    /// The GIF written.
    pub path: PathBuf,
    /// Frames in it (every `stride`-th output row and the last).
    pub frames: usize,
    /// Output rows between frames.
    pub stride: usize,
    /// Delay between frames, ms (real time where the 20 ms GIF floor allows).
    pub delay_ms: u32,
}

/// Writes the side view (x–z) of the complex at up to `max_frames` output instants, one fixed
/// window for all frames, as a looping GIF at `path`. `seabed` as in
/// [`crate::ComplexOptions::seabed`].
pub fn side_animation(
    run: &Run,
    path: &Path,
    max_frames: usize,
    seabed: Option<&[(f64, f64)]>,
) -> Result<AnimationInfo, PlotError> {
    let times = run.times();
    let rows = times.len();
    if max_frames < 2 {
        return Err(PlotError::InvalidArgument(format!(
            "an animation needs at least 2 frames, not {max_frames}"
        )));
    }
    // every stride-th row and the last: at most max_frames frames
    let stride = (rows.saturating_sub(1)).div_ceil(max_frames - 1).max(1);
    let mut keep: Vec<usize> = (0..rows).step_by(stride).collect();
    if keep.last() != Some(&(rows - 1)) {
        keep.push(rows - 1);
    }
    // One window for every frame, so that the picture does not jump.
    let mut frames = Vec::with_capacity(keep.len());
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for &i in &keep {
        let fig = side_frame(run, i, seabed)?;
        for tr in &fig.panels[0].traces {
            for p in tr
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
            {
                xr = (xr.0.min(p.0), xr.1.max(p.0));
                yr = (yr.0.min(p.1), yr.1.max(p.1));
            }
        }
        frames.push(fig);
    }
    let dt = if keep.len() > 1 {
        (times[rows - 1] - times[0]) / (keep.len() - 1) as f64
    } else {
        0.0
    };
    let delay_ms = ((dt * 1000.0).round() as u32).clamp(20, 1000);
    ensure_font()?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        ensure_dir(dir)?;
    }
    let draw_err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let mut gif =
        BitMapBackend::gif(path, ANIMATION_SIZE, delay_ms).map_err(|e| draw_err(e.to_string()))?;
    for mut fig in frames {
        fig.size = ANIMATION_SIZE;
        fig.panels[0].x_range = Some(xr);
        fig.panels[0].y_range = Some(yr);
        let img = render(&fig).map_err(|e| draw_err(e.to_string()))?;
        gif.blit_bitmap((0, 0), img.size, &img.rgb)
            .map_err(|e| draw_err(e.to_string()))?;
        gif.present().map_err(|e| draw_err(e.to_string()))?;
    }
    Ok(AnimationInfo {
        path: path.to_path_buf(),
        frames: keep.len(),
        stride,
        delay_ms,
    })
}
