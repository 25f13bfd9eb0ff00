//! Drawing: the embedded font, the figure/panel description and its rendering with plotters.
//!
//! Every figure is rendered into an RGB buffer first and then written as PNG; the buffer lets
//! the tests look at what was drawn (pixel counts inside the plotting area) without a PNG
//! decoder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

use crate::PlotError;

/// Family name under which the embedded DejaVu Sans is registered.
const FONT: &str = "sans-serif";
/// The font is embedded so that figures look the same on machines without system fonts.
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Default figure size, px. Large enough for print at the paper's column width.
pub const DEFAULT_SIZE: (u32, u32) = (1600, 1000);

pub(crate) const TITLE_PX: f64 = 40.0;
pub(crate) const LABEL_PX: f64 = 32.0;
pub(crate) const TICK_PX: f64 = 27.0;
pub(crate) const LEGEND_PX: f64 = 28.0;
/// Height of the strip at the top that holds the figure title, px.
const TITLE_STRIP: u32 = 72;
const MARGIN_TOP: u32 = 18;
const MARGIN_RIGHT: u32 = 34;
const MARGIN_LEFT: u32 = 16;
const MARGIN_BOTTOM: u32 = 8;
/// Room under the plotting area for tick labels and the x-axis label, px.
const X_LABEL_AREA: u32 = 92;
/// Room left of the plotting area for tick labels (up to ~8 characters) and the rotated y label.
const Y_LABEL_AREA: u32 = 175;
const LEGEND_ROW: i32 = 44;
const LEGEND_SWATCH: i32 = 64;

/// Registers the embedded font with plotters once per process.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static ONCE: Once = Once::new();
    static OK: AtomicBool = AtomicBool::new(false);
    ONCE.call_once(|| {
        let ok = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok();
        OK.store(ok, Ordering::SeqCst);
    });
    if OK.load(Ordering::SeqCst) {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Colour-blind-friendlier categorical palette (matplotlib's tab10).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The `i`-th palette colour, cycling.
pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// How one trace is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mark {
    Line,
    Dashed,
    Points,
    LinePoints,
    /// Square marker with a black outline (root mount).
    Square,
    /// Triangle marker with a black outline (fast-end mount).
    Triangle,
}

/// One set of points in one panel.
#[derive(Debug, Clone)]
pub(crate) struct Trace {
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub mark: Mark,
    pub width: u32,
}

impl Trace {
    pub fn new(
        label: Option<String>,
        points: Vec<(f64, f64)>,
        color: RGBColor,
        mark: Mark,
    ) -> Self {
        Trace {
            label,
            points,
            color,
            mark,
            width: 3,
        }
    }
    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }
}

/// A legend line that belongs to no single trace (e.g. the mount markers drawn once per instant).
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub color: RGBColor,
    pub mark: Mark,
    pub width: u32,
}

/// An arrow with a caption drawn in the emptiest corner of the plotting area.
#[derive(Debug, Clone)]
pub(crate) struct Arrow {
    /// Direction in the panel's data plane (x right, y up); need not be normalised. A zero
    /// vector draws the caption only.
    pub dir: (f64, f64),
    pub label: String,
}

/// One chart: axes, traces, legend.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel {
    pub x_label: String,
    pub y_label: String,
    pub traces: Vec<Trace>,
    pub extra_legend: Vec<LegendEntry>,
    /// Fixed x range; otherwise the data range.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; otherwise the data range (frames of an animation share one).
    pub y_range: Option<(f64, f64)>,
    /// Start the y axis at zero (for non-negative quantities such as errors).
    pub y_from_zero: bool,
    pub log_x: bool,
    pub log_y: bool,
    /// Same metres per pixel on both axes (shape plots).
    pub equal_aspect: bool,
    pub arrow: Option<Arrow>,
    /// Text drawn at data points (x, y), starting a little right of the point (body names).
    pub labels: Vec<(f64, f64, String)>,
}

/// A whole PNG: a title and panels stacked vertically.
#[derive(Debug, Clone)]
pub(crate) struct Figure {
    pub title: String,
    pub size: (u32, u32),
    pub panels: Vec<Panel>,
}

/// Where a panel's plotting area ended up and which data window it shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PanelInfo {
    /// Top-left corner of the plotting area in the image, px.
    pub origin: (i32, i32),
    /// Size of the plotting area, px.
    pub dims: (u32, u32),
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
}

/// An RGB image (3 bytes per pixel, row-major) and the layout of its panels.
// The layout is read by the tests only.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) struct Rendered {
    pub rgb: Vec<u8>,
    pub size: (u32, u32),
    pub panels: Vec<PanelInfo>,
}

impl Rendered {
    /// Number of pixels inside the rectangle whose colour is within `tol` (per channel) of `c`.
    #[cfg(test)]
    pub fn count_color(&self, origin: (i32, i32), dims: (u32, u32), c: RGBColor, tol: u8) -> usize {
        let mut n = 0;
        for y in origin.1.max(0)..(origin.1 + dims.1 as i32).min(self.size.1 as i32) {
            for x in origin.0.max(0)..(origin.0 + dims.0 as i32).min(self.size.0 as i32) {
                let i = 3 * (y as usize * self.size.0 as usize + x as usize);
                let p = &self.rgb[i..i + 3];
                if p[0].abs_diff(c.0) <= tol
                    && p[1].abs_diff(c.1) <= tol
                    && p[2].abs_diff(c.2) <= tol
                {
                    n += 1;
                }
            }
        }
        n
    }
    /// Number of pixels inside the rectangle that are not pure white.
    #[cfg(test)]
    pub fn count_ink(&self, origin: (i32, i32), dims: (u32, u32)) -> usize {
        let total = dims.0 as usize * dims.1 as usize;
        total - self.count_color(origin, dims, RGBColor(255, 255, 255), 0)
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Why a figure could not be drawn into its buffer.
#[derive(Debug, thiserror::Error)]
pub(crate) enum DrawError {
    /// plotters' own error.
    #[error(transparent)]
    Plotters(#[from] DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>),
    /// A panel has nothing to draw.
    #[error("no finite data to draw (all values missing, or non-positive on a log axis)")]
    NoData,
}

pub(crate) fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// Formats a number with at most `decimals` decimals and no trailing zeros ("22.5", "0", "0.03").
pub(crate) fn fmt_num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// Tick labels of a logarithmic axis: plain decimals between 0.001 and 10^5, otherwise "1e-6".
fn fmt_log_tick(v: &f64) -> String {
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        fmt_num(*v, 4)
    } else {
        // Ticks are computed as powers and carry rounding noise (1.0000000002e-6): keep four
        // significant digits, then drop trailing zeros of the mantissa ("1e-6", "2.5e7").
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// Decimals needed to tell apart the ticks of a linear axis spanning `span` (plotters puts at
/// most ~10 ticks on it, so the step is at least span / 10); extra zeros are trimmed later.
fn linear_decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 3;
    }
    let step = span / 10.0;
    (1.0 - step.log10().floor()).clamp(0.0, 12.0) as usize
}

/// Splits a trace into runs of drawable points (finite, and positive on a log axis), so that a
/// missing value leaves a gap instead of a line to a bogus point.
fn drawable_runs(points: &[(f64, f64)], log_x: bool, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let ok = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (!log_x || x > 0.0) && (!log_y || y > 0.0)
    };
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for p in points {
        if ok(p) {
            cur.push(*p);
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Data extent of the drawable points of all traces, or `None` when nothing can be drawn.
fn extent(panel: &Panel) -> Option<((f64, f64), (f64, f64))> {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for tr in &panel.traces {
        for run in drawable_runs(&tr.points, panel.log_x, panel.log_y) {
            for (x, y) in run {
                xr = (xr.0.min(x), xr.1.max(x));
                yr = (yr.0.min(y), yr.1.max(y));
            }
        }
    }
    (xr.0 <= xr.1).then_some((xr, yr))
}

/// Pads a linear data range by 5 % (a flat range by 1 % of its value, or by 1 when it is 0).
fn pad_linear((lo, hi): (f64, f64), from_zero: bool) -> (f64, f64) {
    let span = hi - lo;
    let pad = if span > 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        0.05 * span
    } else if lo != 0.0 {
        0.01 * lo.abs()
    } else {
        1.0
    };
    if from_zero && lo >= 0.0 {
        (0.0, hi + pad)
    } else {
        (lo - pad, hi + pad)
    }
}

/// Pads a positive range by 5 % of its decades (a flat one by a factor 2).
fn pad_log((lo, hi): (f64, f64)) -> (f64, f64) {
    let decades = (hi / lo).log10();
    if decades < 1e-9 {
        (lo / 2.0, hi * 2.0)
    } else {
        let f = 10f64.powf(0.05 * decades);
        (lo / f, hi * f)
    }
}

/// Grows the smaller of the two spans so that one data unit has the same length in pixels on
/// both axes, keeping each range centred on its data.
pub(crate) fn equal_aspect_ranges(
    (xr, yr): ((f64, f64), (f64, f64)),
    (w, h): (u32, u32),
) -> ((f64, f64), (f64, f64)) {
    let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
    let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
    // 5 % padding on the larger side so markers on the data's edge stay inside the frame.
    let dx = (xr.1 - xr.0).max(1e-9) * 1.1;
    let dy = (yr.1 - yr.0).max(1e-9) * 1.1;
    let per_px = (dx / w).max(dy / h);
    (
        (cx - 0.5 * per_px * w, cx + 0.5 * per_px * w),
        (cy - 0.5 * per_px * h, cy + 0.5 * per_px * h),
    )
}

fn legend_entries(panel: &Panel) -> Vec<LegendEntry> {
    let mut out: Vec<LegendEntry> = Vec::new();
    for tr in &panel.traces {
        if let Some(label) = &tr.label {
            if !out.iter().any(|e| &e.label == label) {
                out.push(LegendEntry {
                    label: label.clone(),
                    color: tr.color,
                    mark: tr.mark,
                    width: tr.width,
                });
            }
        }
    }
    out.extend(panel.extra_legend.iter().cloned());
    out
}

/// Width of the legend column right of the plot, px (0 when there is nothing to list).
fn legend_width(area: &Area, entries: &[LegendEntry]) -> Result<u32, DrawError> {
    let mut w = 0;
    for e in entries {
        let (tw, _) = area.estimate_text_size(&e.label, &font(LEGEND_PX))?;
        w = w.max(tw);
    }
    Ok(if entries.is_empty() {
        0
    } else {
        w + LEGEND_SWATCH as u32 + 52
    })
}

/// Draws a legend swatch (line or marker) centred vertically on `y`, from `x` to `x + LEGEND_SWATCH`.
fn draw_swatch(area: &Area, x: i32, y: i32, e: &LegendEntry) -> Result<(), DrawError> {
    let style = ShapeStyle {
        color: e.color.to_rgba(),
        filled: false,
        stroke_width: e.width.max(3),
    };
    let mid = x + LEGEND_SWATCH / 2;
    match e.mark {
        Mark::Line => area.draw(&PathElement::new(
            vec![(x, y), (x + LEGEND_SWATCH, y)],
            style,
        ))?,
        Mark::Dashed => {
            for k in 0..3 {
                let x0 = x + k * 24;
                area.draw(&PathElement::new(vec![(x0, y), (x0 + 14, y)], style))?;
            }
        }
        Mark::Points => area.draw(&Circle::new((mid, y), 7, e.color.filled()))?,
        Mark::LinePoints => {
            area.draw(&PathElement::new(
                vec![(x, y), (x + LEGEND_SWATCH, y)],
                style,
            ))?;
            area.draw(&Circle::new((mid, y), 7, e.color.filled()))?;
        }
        Mark::Square | Mark::Triangle => draw_marker(area, (mid, y), e.mark, e.color)?,
    }
    Ok(())
}

/// Draws a mount marker centred on `at` (pixels of `area`): filled with `c`, outlined in black.
fn draw_marker(area: &Area, at: (i32, i32), mark: Mark, c: RGBColor) -> Result<(), DrawError> {
    let offsets: &[(i32, i32)] = match mark {
        Mark::Triangle => &[(0, -13), (12, 8), (-12, 8)],
        _ => &[(-10, -10), (10, -10), (10, 10), (-10, 10)],
    };
    let pts: Vec<(i32, i32)> = offsets.iter().map(|o| (at.0 + o.0, at.1 + o.1)).collect();
    let mut outline = pts.clone();
    outline.push(pts[0]);
    area.draw(&Polygon::new(pts, c.filled()))?;
    area.draw(&PathElement::new(outline, BLACK.stroke_width(2)))?;
    Ok(())
}

fn draw_legend(area: &Area, entries: &[LegendEntry]) -> Result<(), DrawError> {
    let x = 14;
    let mut y = MARGIN_TOP as i32 + 24;
    let style = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
    for e in entries {
        draw_swatch(area, x, y, e)?;
        area.draw_text(&e.label, &style, (x + LEGEND_SWATCH + 16, y))?;
        y += LEGEND_ROW;
    }
    Ok(())
}

/// Renders the figure into an RGB buffer.
pub(crate) fn render(fig: &Figure) -> Result<Rendered, DrawError> {
    let (w, h) = fig.size;
    let mut rgb = vec![255u8; 3 * w as usize * h as usize];
    let mut infos = Vec::with_capacity(fig.panels.len());
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title_area, body) = root.split_vertically(TITLE_STRIP);
        title_area.draw_text(
            &fig.title,
            &font(TITLE_PX).pos(Pos::new(HPos::Center, VPos::Center)),
            ((w / 2) as i32, (TITLE_STRIP / 2) as i32 + 4),
        )?;
        let entries: Vec<Vec<LegendEntry>> = fig.panels.iter().map(legend_entries).collect();
        // One legend width for all panels keeps stacked time axes aligned.
        let mut lw = 0;
        for e in &entries {
            lw = lw.max(legend_width(&root, e)?);
        }
        let areas = body.split_evenly((fig.panels.len().max(1), 1));
        for ((panel, area), entries) in fig.panels.iter().zip(&areas).zip(&entries) {
            let (aw, _) = area.dim_in_pixel();
            let (plot_area, legend_area) = area.split_horizontally(aw.saturating_sub(lw));
            infos.push(draw_panel(&plot_area, panel)?);
            draw_legend(&legend_area, entries)?;
        }
        root.present()?;
    }
    Ok(Rendered {
        rgb,
        size: fig.size,
        panels: infos,
    })
}

fn builder<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, BitMapBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.margin_top(MARGIN_TOP)
        .margin_right(MARGIN_RIGHT)
        .margin_left(MARGIN_LEFT)
        .margin_bottom(MARGIN_BOTTOM)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    b
}

fn draw_panel(area: &Area, panel: &Panel) -> Result<PanelInfo, DrawError> {
    let (xr, yr) = extent(panel).ok_or(DrawError::NoData)?;
    let xr = match panel.x_range {
        Some(r) if r.1 > r.0 => r,
        _ if panel.log_x => pad_log(xr),
        _ if panel.equal_aspect => xr,
        _ => pad_linear(xr, false),
    };
    let yr = if let Some(r) = panel.y_range.filter(|r| r.1 > r.0) {
        r
    } else if panel.log_y {
        pad_log(yr)
    } else if panel.equal_aspect {
        yr
    } else {
        pad_linear(yr, panel.y_from_zero)
    };
    match (panel.log_x, panel.log_y) {
        (false, false) => {
            let (xr, yr) = if panel.equal_aspect {
                // The plotting area's size does not depend on the ranges: measure it with a
                // throw-away chart (building draws nothing), then choose ranges to fit it.
                let probe = builder(area).build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
                let dims = probe.plotting_area().dim_in_pixel();
                equal_aspect_ranges((xr, yr), dims)
            } else {
                (xr, yr)
            };
            draw_in(area, panel, xr.0..xr.1, yr.0..yr.1, xr, yr)
        }
        (true, false) => draw_in(area, panel, (xr.0..xr.1).log_scale(), yr.0..yr.1, xr, yr),
        (false, true) => draw_in(area, panel, xr.0..xr.1, (yr.0..yr.1).log_scale(), xr, yr),
        (true, true) => draw_in(
            area,
            panel,
            (xr.0..xr.1).log_scale(),
            (yr.0..yr.1).log_scale(),
            xr,
            yr,
        ),
    }
}

fn draw_in<X, Y>(
    area: &Area,
    panel: &Panel,
    x_spec: X,
    y_spec: Y,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<PanelInfo, DrawError>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut chart = builder(area).build_cartesian_2d(x_spec, y_spec)?;
    let (dx, dy) = (linear_decimals(xr.1 - xr.0), linear_decimals(yr.1 - yr.0));
    let linear_x = move |v: &f64| fmt_num(*v, dx);
    let linear_y = move |v: &f64| fmt_num(*v, dy);
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .axis_desc_style(font(LABEL_PX))
            .label_style(font(TICK_PX))
            .bold_line_style(RGBColor(210, 210, 210))
            .light_line_style(RGBColor(240, 240, 240))
            .axis_style(BLACK.stroke_width(2))
            .x_labels(10)
            .y_labels(8)
            .x_label_offset(0)
            .set_all_tick_mark_size(8);
        if panel.log_x {
            mesh.x_label_formatter(&fmt_log_tick);
        } else {
            mesh.x_label_formatter(&linear_x);
        }
        if panel.log_y {
            mesh.y_label_formatter(&fmt_log_tick);
        } else {
            mesh.y_label_formatter(&linear_y);
        }
        mesh.draw()?;
    }
    for tr in &panel.traces {
        let style = ShapeStyle {
            color: tr.color.to_rgba(),
            filled: false,
            stroke_width: tr.width,
        };
        for run in drawable_runs(&tr.points, panel.log_x, panel.log_y) {
            if matches!(tr.mark, Mark::Line | Mark::LinePoints) {
                chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
            }
            if tr.mark == Mark::Dashed {
                chart.draw_series(DashedLineSeries::new(run.iter().copied(), 18, 12, style))?;
            }
            if matches!(tr.mark, Mark::Points | Mark::LinePoints) {
                chart.draw_series(run.iter().map(|p| Circle::new(*p, 6, tr.color.filled())))?;
            }
            if matches!(tr.mark, Mark::Square | Mark::Triangle) {
                let pa = chart.plotting_area().strip_coord_spec();
                let base = pa.get_base_pixel();
                for p in &run {
                    let anchor = chart.backend_coord(p);
                    draw_marker(
                        &pa,
                        (anchor.0 - base.0, anchor.1 - base.1),
                        tr.mark,
                        tr.color,
                    )?;
                }
            }
        }
    }
    let label_style = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
    // Labels of nearby points (a cage under its vessel seen from above) are stacked downwards.
    let mut taken: Vec<(i32, i32, i32, i32)> = Vec::new();
    for (x, y, text) in &panel.labels {
        if x.is_finite() && y.is_finite() {
            let c = chart.backend_coord(&(*x, *y));
            let pa = chart.plotting_area().strip_coord_spec();
            let b = pa.get_base_pixel();
            let (tw, th) = pa.estimate_text_size(text, &font(LEGEND_PX))?;
            let (w, h) = (tw as i32, th as i32 + 4);
            let (lx, mut ly) = (c.0 - b.0 + 14, c.1 - b.1 - 14);
            while taken.iter().any(|r| {
                lx < r.0 + r.2 && r.0 < lx + w && ly - h / 2 < r.1 + r.3 && r.1 < ly + h / 2
            }) {
                ly += h;
            }
            taken.push((lx, ly - h / 2, w, h));
            pa.draw_text(text, &label_style, (lx, ly))?;
        }
    }
    let pa = chart.plotting_area().strip_coord_spec();
    let base = pa.get_base_pixel();
    let dims = pa.dim_in_pixel();
    if let Some(arrow) = &panel.arrow {
        // Pixel positions of the drawn data, relative to the plotting area, to find free room.
        let mut px: Vec<Vec<(i32, i32)>> = Vec::new();
        for tr in &panel.traces {
            for run in drawable_runs(&tr.points, panel.log_x, panel.log_y) {
                px.push(
                    run.iter()
                        .map(|p| {
                            let c = chart.backend_coord(p);
                            (c.0 - base.0, c.1 - base.1)
                        })
                        .collect(),
                );
            }
        }
        draw_arrow(&pa, dims, &px, arrow)?;
    }
    Ok(PanelInfo {
        origin: base,
        dims,
        x_range: xr,
        y_range: yr,
    })
}

/// Number of sample points of the polylines inside the box (x0, y0, w, h), sampling every few
/// pixels along each segment so that a line crossing the box counts even without a vertex in it.
pub(crate) fn occupancy(lines: &[Vec<(i32, i32)>], b: (i32, i32, i32, i32)) -> usize {
    let inside = |x: f64, y: f64| {
        x >= f64::from(b.0)
            && x <= f64::from(b.0 + b.2)
            && y >= f64::from(b.1)
            && y <= f64::from(b.1 + b.3)
    };
    let mut n = 0;
    for line in lines {
        if line.len() == 1 && inside(f64::from(line[0].0), f64::from(line[0].1)) {
            n += 1;
        }
        for s in line.windows(2) {
            let (a, c) = (s[0], s[1]);
            let len = f64::from((c.0 - a.0).abs().max((c.1 - a.1).abs()));
            let steps = (len / 3.0).ceil().max(1.0) as i32;
            for k in 0..=steps {
                let f = f64::from(k) / f64::from(steps);
                let x = f64::from(a.0) + f * f64::from(c.0 - a.0);
                let y = f64::from(a.1) + f * f64::from(c.1 - a.1);
                if inside(x, y) {
                    n += 1;
                }
            }
        }
    }
    n
}

fn draw_arrow(
    pa: &Area,
    dims: (u32, u32),
    lines: &[Vec<(i32, i32)>],
    arrow: &Arrow,
) -> Result<(), DrawError> {
    let style = font(LEGEND_PX).pos(Pos::new(HPos::Center, VPos::Center));
    let (tw, th) = pa.estimate_text_size(&arrow.label, &font(LEGEND_PX))?;
    let len = 150;
    let bw = (tw as i32).max(len) + 36;
    let bh = th as i32 + 78;
    let (w, h) = (dims.0 as i32, dims.1 as i32);
    let inset = 16;
    let corners = [
        (inset, inset),
        (w - bw - inset, inset),
        (inset, h - bh - inset),
        (w - bw - inset, h - bh - inset),
    ];
    let mut best = corners[0];
    let mut best_n = usize::MAX;
    for c in corners {
        let n = occupancy(lines, (c.0, c.1, bw, bh));
        if n < best_n {
            best_n = n;
            best = c;
        }
    }
    let (x0, y0) = best;
    pa.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        WHITE.mix(0.85).filled(),
    ))?;
    pa.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        RGBColor(150, 150, 150).stroke_width(1),
    ))?;
    let cx = x0 + bw / 2;
    pa.draw_text(&arrow.label, &style, (cx, y0 + 12 + th as i32 / 2))?;
    let norm = arrow.dir.0.hypot(arrow.dir.1);
    if norm > 0.0 && norm.is_finite() {
        // Screen y grows downwards.
        let (ux, uy) = (arrow.dir.0 / norm, -arrow.dir.1 / norm);
        let cy = y0 + bh - 34;
        let half = f64::from(len) / 2.0;
        let tail = (cx - (ux * half) as i32, cy - (uy * half) as i32);
        let tip = (cx + (ux * half) as i32, cy + (uy * half) as i32);
        let blue = RGBColor(20, 60, 160);
        pa.draw(&PathElement::new(vec![tail, tip], blue.stroke_width(5)))?;
        // Arrow head: a filled triangle 26 px long, 22 px wide.
        let (hl, hw) = (26.0, 11.0);
        let base = (f64::from(tip.0) - ux * hl, f64::from(tip.1) - uy * hl);
        let p1 = ((base.0 - uy * hw) as i32, (base.1 + ux * hw) as i32);
        let p2 = ((base.0 + uy * hw) as i32, (base.1 - ux * hw) as i32);
        let tip_ext = (
            (f64::from(tip.0) + ux * 4.0) as i32,
            (f64::from(tip.1) + uy * 4.0) as i32,
        );
        pa.draw(&Polygon::new(vec![tip_ext, p1, p2], blue.filled()))?;
    }
    Ok(())
}

/// Renders and writes the figure as PNG at `path`.
pub(crate) fn write_png(fig: &Figure, path: &Path) -> Result<Rendered, PlotError> {
    ensure_font()?;
    let draw_err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let img = render(fig).map_err(|e| draw_err(e.to_string()))?;
    let mut file = BitMapBackend::new(path, img.size);
    file.blit_bitmap((0, 0), img.size, &img.rgb)
        .map_err(|e| draw_err(e.to_string()))?;
    file.present().map_err(|e| draw_err(e.to_string()))?;
    Ok(img)
}

/// Creates `dir` (and parents) if missing.
pub(crate) fn ensure_dir(dir: &Path) -> Result<(), PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        source: e,
    })
}

/// How a [`Series`] is drawn by [`xy_chart`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A solid line through the points in the given order.
    #[default]
    Line,
    /// A filled circle at every point, no line.
    Points,
    /// Line and circles.
    LinePoints,
    /// A dashed line (reference values, bounds).
    Dashed,
}

/// One labelled data set of an [`xy_chart`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) pairs in the units named by the chart's axis labels. Non-finite values, and
    /// values <= 0 on a logarithmic axis, are skipped (they leave a gap in a line).
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: SeriesStyle,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Line,
        }
    }
    /// Markers only.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Points,
        }
    }
}

/// Draws a generic x–y chart (for example error against cost, log–log, for Pareto fronts) as a
/// 1600 × 1000 PNG at `path`, one colour per series in order, legend right of the plot.
///
/// Errors when `series` is empty or no series has a drawable point (all non-finite, or all
/// non-positive on a logarithmic axis).
pub fn xy_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> Result<PathBuf, PlotError> {
    if series.is_empty() {
        return Err(PlotError::InvalidArgument(format!(
            "{}: xy_chart needs at least one series",
            path.display()
        )));
    }
    let traces = series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mark = match s.style {
                SeriesStyle::Line => Mark::Line,
                SeriesStyle::Points => Mark::Points,
                SeriesStyle::LinePoints => Mark::LinePoints,
                SeriesStyle::Dashed => Mark::Dashed,
            };
            Trace::new(Some(s.label.clone()), s.points.clone(), color(i), mark)
        })
        .collect();
    let panel = Panel {
        x_label: x_label.into(),
        y_label: y_label.into(),
        traces,
        log_x,
        log_y,
        ..Panel::default()
    };
    if extent(&panel).is_none() {
        return Err(PlotError::InvalidArgument(format!(
            "{}: no series has a drawable point (finite{})",
            path.display(),
            if log_x || log_y {
                ", and positive on the logarithmic axes"
            } else {
                ""
            }
        )));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        ensure_dir(dir)?;
    }
    let fig = Figure {
        title: title.into(),
        size: DEFAULT_SIZE,
        panels: vec![panel],
    };
    write_png(&fig, path)?;
    Ok(path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmt_num_trims_trailing_zeros() {
        assert_eq!(fmt_num(22.5, 3), "22.5");
        assert_eq!(fmt_num(0.0, 3), "0");
        assert_eq!(fmt_num(-0.0001, 3), "0");
        assert_eq!(fmt_num(0.03, 4), "0.03");
        assert_eq!(fmt_num(70.0, 2), "70");
    }

    #[test]
    fn log_ticks_use_exponents_outside_readable_decimals() {
        assert_eq!(fmt_log_tick(&1e-6), "1e-6");
        assert_eq!(fmt_log_tick(&0.01), "0.01");
        assert_eq!(fmt_log_tick(&100.0), "100");
        assert_eq!(fmt_log_tick(&2.5e7), "2.5e7");
        assert_eq!(fmt_log_tick(&1.0000000002e-6), "1e-6");
    }

    #[test]
    fn linear_tick_decimals_resolve_a_tenth_of_the_span() {
        assert_eq!(linear_decimals(70.0), 1); // 10 s steps: "10.0" trimmed to "10"
        assert_eq!(linear_decimals(0.06), 4); // 100.005 m steps
        assert_eq!(linear_decimals(700.0), 0);
        assert_eq!(fmt_num(99.995, linear_decimals(0.06)), "99.995");
    }

    #[test]
    fn equal_aspect_ranges_have_same_units_per_pixel_and_contain_data() {
        let data = ((-43.3, 25.0), (-50.0, 0.0));
        for dims in [(1200, 700), (700, 1200), (1000, 1000)] {
            let (xr, yr) = equal_aspect_ranges(data, dims);
            let sx = (xr.1 - xr.0) / f64::from(dims.0);
            let sy = (yr.1 - yr.0) / f64::from(dims.1);
            assert!((sx / sy - 1.0).abs() < 1e-12, "{sx} vs {sy}");
            assert!(xr.0 < -43.3 && xr.1 > 25.0 && yr.0 < -50.0 && yr.1 > 0.0);
        }
    }

    #[test]
    fn drawable_runs_split_at_gaps_and_nonpositive_log_values() {
        let pts = [
            (1.0, 1.0),
            (2.0, f64::NAN),
            (3.0, 3.0),
            (4.0, 4.0),
            (5.0, -1.0),
        ];
        assert_eq!(drawable_runs(&pts, false, false).len(), 2);
        let runs = drawable_runs(&pts, false, true);
        assert_eq!(runs, vec![vec![(1.0, 1.0)], vec![(3.0, 3.0), (4.0, 4.0)]]);
    }

    #[test]
    fn occupancy_counts_a_segment_crossing_a_box_without_vertices_in_it() {
        let line = vec![vec![(0, 50), (200, 50)]];
        assert!(occupancy(&line, (90, 40, 20, 20)) > 0);
        assert_eq!(occupancy(&line, (90, 60, 20, 20)), 0);
    }

    #[test]
    fn rendered_series_color_appears_inside_the_plotting_area() {
        ensure_font().unwrap();
        let fig = Figure {
            title: "test".into(),
            size: DEFAULT_SIZE,
            panels: vec![Panel {
                x_label: "x, m".into(),
                y_label: "y, m".into(),
                traces: vec![Trace::new(
                    Some("diagonal".into()),
                    vec![(0.0, 0.0), (1.0, 1.0)],
                    color(3),
                    Mark::Line,
                )],
                ..Panel::default()
            }],
        };
        let img = render(&fig).unwrap();
        let p = img.panels[0];
        // A 3 px wide diagonal across ~90 % of a ~1200 x 800 plot covers well over 2000 pixels.
        let n = img.count_color(p.origin, p.dims, color(3), 10);
        assert!(n > 2000, "only {n} pixels of the series colour");
        // The title strip holds text.
        assert!(img.count_ink((0, 0), (img.size.0, TITLE_STRIP)) > 200);
    }
}
