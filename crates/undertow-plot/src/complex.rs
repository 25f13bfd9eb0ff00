//! Figures of the whole complex (every tether and every body together) for any scene, named by
//! what they show: side and plan views, a 3-D view, tensions, bodies, thrusters.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figures::{has_to_mount, series, write_all};
use crate::render::{
    color, ensure_dir, ensure_font, fmt_num, font, Arrow, Figure, LegendEntry, Mark, Panel, Trace,
    DEFAULT_SIZE, LEGEND_PX, TICK_PX, TITLE_PX,
};
use crate::run::{nearest, Run, NODES_FILE};
use crate::PlotError;

/// File names of [`complex_figures`], in the order it returns them.
pub const COMPLEX_FILES: [&str; 6] = [
    "complex_side.png",
    "complex_plan.png",
    "complex_3d.png",
    "tensions.png",
    "bodies.png",
    "thrusters.png",
];

/// What [`complex_figures`] draws beyond what the run holds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ComplexOptions {
    /// Instants of the side and plan views \[s\], drawn at the nearest output instant; empty:
    /// five evenly spaced over the run (start, quarters, end).
    pub instants: Vec<f64>,
    /// The seabed under the side view: (x, z) \[m\], world frame (z up), ascending x, drawn as a
    /// brown line; `None` draws none.
    pub seabed: Option<Vec<(f64, f64)>>,
}

impl ComplexOptions {
    /// The options a run's own outputs give: its seabed profile (`summary.json`), if any.
    pub fn of_run(run: &Run) -> Self {
        ComplexOptions {
            seabed: run.seabed_profile(),
            ..Default::default()
        }
    }
}

/// One rigid body of a run: its pose columns and the drawing box from `summary.json`.
pub(crate) struct BodyTrack<'a> {
    pub name: String,
    /// (length, width, height) \[m\], body axes, centred on the body origin.
    pub dims: Option<[f64; 3]>,
    /// x, y, z \[m\], roll, pitch, yaw \[rad\] columns.
    pub pose: [&'a [f64]; 6],
}

impl BodyTrack<'_> {
    pub fn position(&self, i: usize) -> [f64; 3] {
        [self.pose[0][i], self.pose[1][i], self.pose[2][i]]
    }

    /// The eight corners of the body's box \[m\], world frame, at row `i` (zyx Euler angles of
    /// body FLU in the world), or `None` without dimensions.
    pub fn corners(&self, i: usize) -> Option<[[f64; 3]; 8]> {
        let [l, w, h] = self.dims?;
        let r = rotation(self.pose[3][i], self.pose[4][i], self.pose[5][i]);
        let p = self.position(i);
        let mut out = [[0.0; 3]; 8];
        for (k, c) in out.iter_mut().enumerate() {
            let b = [
                if k & 1 == 0 { -0.5 * l } else { 0.5 * l },
                if k & 2 == 0 { -0.5 * w } else { 0.5 * w },
                if k & 4 == 0 { -0.5 * h } else { 0.5 * h },
            ];
            for (j, cj) in c.iter_mut().enumerate() {
                *cj = p[j] + r[j][0] * b[0] + r[j][1] * b[1] + r[j][2] * b[2];
            }
        }
        Some(out)
    }
}

/// The twelve edges of a box as pairs of corner numbers of [`BodyTrack::corners`].
pub(crate) const BOX_EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// R_wb of zyx Euler angles: R = Rz(yaw) Ry(pitch) Rx(roll).
pub(crate) fn rotation(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The rigid bodies of a run: names with all six pose columns, in column order.
pub(crate) fn bodies(run: &Run) -> Vec<BodyTrack<'_>> {
    let mut out = Vec::new();
    for name in run.column_names() {
        let Some(b) = name.strip_suffix(".roll") else {
            continue;
        };
        let cols: Vec<&[f64]> = ["x", "y", "z", "roll", "pitch", "yaw"]
            .iter()
            .filter_map(|c| run.column(&format!("{b}.{c}")))
            .collect();
        let Ok(pose) = <[&[f64]; 6]>::try_from(cols) else {
            continue;
        };
        let dims = run.summary().and_then(|s| {
            let d = s.raw.get("bodies")?.get(b)?;
            let g = |k: &str| d.get(k).and_then(|v| v.as_f64());
            Some([g("length")?, g("width")?, g("height")?])
        });
        out.push(BodyTrack {
            name: b.to_string(),
            dims,
            pose,
        });
    }
    out
}

/// Convex hull (Andrew's monotone chain) of 2-D points, closed (first point repeated).
pub(crate) fn hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    if let Some(&first) = h.first() {
        h.push(first);
    }
    h
}

/// The output instants nearest to the requested ones (or five evenly spaced), deduplicated.
fn view_instants(times: &[f64], asked: &[f64]) -> Vec<usize> {
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let wanted: Vec<f64> = if asked.is_empty() {
        (0..5)
            .map(|k| t0 + (t1 - t0) * f64::from(k) / 4.0)
            .collect()
    } else {
        asked.to_vec()
    };
    let mut idx: Vec<usize> = wanted
        .iter()
        .filter(|t| t.is_finite())
        .filter_map(|&t| nearest(times, t))
        .collect();
    idx.sort_unstable();
    idx.dedup();
    idx
}

/// Which plane a view shows: world axes (x, z) or (x, y).
#[derive(Clone, Copy, PartialEq)]
enum Plane {
    Side,
    Plan,
}

impl Plane {
    fn project(self, p: [f64; 3]) -> (f64, f64) {
        match self {
            Plane::Side => (p[0], p[2]),
            Plane::Plan => (p[0], p[1]),
        }
    }
}

/// The current of `summary.json`, if any and non-zero.
fn current(run: &Run) -> Option<[f64; 3]> {
    run.current()
        .filter(|c| c.iter().all(|x| x.is_finite()) && c.iter().any(|x| *x != 0.0))
}

/// Side (x–z) or plan (x–y) view of every tether and body at the output instants `rows`.
fn view_panel(
    run: &Run,
    rows: &[usize],
    plane: Plane,
    seabed: Option<&[(f64, f64)]>,
) -> Result<Panel, PlotError> {
    let times = run.times();
    let tethers = run.tethers();
    let bodies = bodies(run);
    let mut traces = Vec::new();
    let mut labels = Vec::new();
    let mut extra = Vec::new();
    for (k, &i) in rows.iter().enumerate() {
        let t = times[i];
        let c = color(k);
        let label = Some(format!("t = {} s", fmt_num(t, 2)));
        for tether in &tethers {
            let snap = run.nodes_at(tether, t)?;
            let pts: Vec<(f64, f64)> = snap
                .nodes
                .iter()
                .filter(|n| n.released || n.index == 0)
                .map(|n| plane.project(n.position))
                .collect();
            traces.push(Trace::new(label.clone(), pts, c, Mark::Line));
        }
        for b in &bodies {
            match b.corners(i) {
                Some(cs) => {
                    let outline = hull(cs.iter().map(|p| plane.project(*p)).collect());
                    traces.push(Trace::new(label.clone(), outline, c, Mark::Line).width(2));
                }
                None => traces.push(Trace::new(
                    label.clone(),
                    vec![plane.project(b.position(i))],
                    c,
                    Mark::Square,
                )),
            }
        }
    }
    if let Some(&last) = rows.last() {
        for b in &bodies {
            let (x, y) = plane.project(b.position(last));
            let size = match b.dims {
                Some([l, w, h]) => format!(
                    "{} × {} × {} m",
                    fmt_num(l, 3),
                    fmt_num(w, 3),
                    fmt_num(h, 3)
                ),
                None => "size not given".into(),
            };
            labels.push((x, y, format!("{} ({size})", b.name)));
        }
    }
    let grey = RGBColor(120, 120, 120);
    let brown = RGBColor(140, 90, 40);
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    for tr in &traces {
        for p in &tr.points {
            xr = (xr.0.min(p.0), xr.1.max(p.0));
        }
    }
    if plane == Plane::Side && run.current().is_some() && xr.0 <= xr.1 {
        // The mean free surface (z = 0), only for a scene in water.
        let pad = 0.05 * (xr.1 - xr.0).max(1.0);
        traces.push(
            Trace::new(
                Some("mean free surface".into()),
                vec![(xr.0 - pad, 0.0), (xr.1 + pad, 0.0)],
                grey,
                Mark::Dashed,
            )
            .width(2),
        );
    }
    if let (Plane::Side, Some(bed)) = (plane, seabed) {
        traces.push(Trace::new(Some("seabed".into()), bed.to_vec(), brown, Mark::Line).width(4));
    }
    if !bodies.is_empty() {
        extra.push(LegendEntry {
            label: "bodies: outline to scale".into(),
            color: grey,
            mark: Mark::Line,
            width: 2,
        });
    }
    let arrow = current(run).map(|v| {
        let (dx, dy) = plane.project(v);
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        Arrow {
            dir: (dx, dy),
            label: format!("current {} m/s", fmt_num(speed, 3)),
        }
    });
    let (x_label, y_label) = match plane {
        Plane::Side => ("x, m (world)", "z, m (world, up)"),
        Plane::Plan => ("x, m (world)", "y, m (world)"),
    };
    Ok(Panel {
        x_label: x_label.into(),
        y_label: y_label.into(),
        traces,
        extra_legend: extra,
        equal_aspect: true,
        arrow,
        labels,
        ..Panel::default()
    })
}

fn tensions_figure(run: &Run) -> Result<Option<Figure>, PlotError> {
    let tethers = run.tethers();
    let mut panels = Vec::new();
    for tether in &tethers {
        let mut traces = vec![Trace::new(
            Some("from end".into()),
            series(run, &format!("{tether}.tension_from"))?,
            color(0),
            Mark::Line,
        )];
        if has_to_mount(run, tether) {
            traces.push(Trace::new(
                Some("to end".into()),
                series(run, &format!("{tether}.tension_to"))?,
                color(1),
                Mark::Line,
            ));
        }
        panels.push(Panel {
            x_label: "t, s".into(),
            y_label: format!("{tether}: tension, N"),
            traces,
            ..Panel::default()
        });
    }
    Ok((!panels.is_empty()).then(|| Figure {
        title: "Tension at both ends of every tether (magnitude of the force on each mount)".into(),
        size: stacked_size(panels.len()),
        panels,
    }))
}

/// 1600 px wide, about 450 px per panel (at least the default height).
fn stacked_size(panels: usize) -> (u32, u32) {
    let h = 72 + 450 * panels as u32;
    (DEFAULT_SIZE.0, h.max(DEFAULT_SIZE.1))
}

fn bodies_figure(run: &Run) -> Option<Figure> {
    let t = run.times();
    let mut panels = Vec::new();
    for b in bodies(run) {
        let mut pos = Vec::new();
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let col = b.pose[k];
            let start = col.first().copied().unwrap_or(f64::NAN);
            pos.push(Trace::new(
                Some(format!("{axis} (start {} m)", fmt_num(start, 3))),
                t.iter().zip(col).map(|(t, v)| (*t, v - start)).collect(),
                color(k),
                Mark::Line,
            ));
        }
        panels.push(Panel {
            x_label: "t, s".into(),
            y_label: format!("{}: position − start, m", b.name),
            traces: pos,
            ..Panel::default()
        });
        let att = ["roll", "pitch", "yaw"]
            .iter()
            .enumerate()
            .map(|(k, axis)| {
                Trace::new(
                    Some((*axis).into()),
                    t.iter()
                        .zip(b.pose[3 + k])
                        .map(|(t, v)| (*t, v.to_degrees()))
                        .collect(),
                    color(k),
                    Mark::Line,
                )
            })
            .collect();
        panels.push(Panel {
            x_label: "t, s".into(),
            y_label: format!("{}: attitude, deg", b.name),
            traces: att,
            ..Panel::default()
        });
    }
    (!panels.is_empty()).then(|| Figure {
        title: "Bodies: position (from its start) and attitude (zyx Euler angles, world frame)"
            .into(),
        size: stacked_size(panels.len()),
        panels,
    })
}

fn summary_number(run: &Run, body: &str, key: &str) -> Option<f64> {
    run.summary()?
        .raw
        .get("bodies")?
        .get(body)?
        .get(key)?
        .as_f64()
}

fn thrusters_figure(run: &Run) -> Option<Figure> {
    let t = run.times();
    let mut panels = Vec::new();
    let mut idle = Vec::new();
    for b in bodies(run) {
        let prefix = format!("{}.", b.name);
        let thrusters: Vec<(&str, &[f64])> = run
            .column_names()
            .iter()
            .filter_map(|c| c.strip_prefix(&prefix)?.strip_suffix(".thrust"))
            .filter_map(|th| Some((th, run.column(&format!("{prefix}{th}.thrust"))?)))
            .collect();
        if thrusters.is_empty() {
            continue;
        }
        if thrusters.iter().all(|(_, v)| v.iter().all(|x| *x == 0.0)) {
            idle.push(b.name.clone());
            continue;
        }
        let mut traces = Vec::new();
        let mut limits: Vec<f64> = Vec::new();
        for (k, (th, v)) in thrusters.iter().enumerate() {
            let max = summary_number(run, &b.name, &format!("{th}.max_thrust"));
            let min = summary_number(run, &b.name, &format!("{th}.min_thrust"));
            let label = match (max, min) {
                (Some(hi), Some(lo)) => {
                    let at = v
                        .iter()
                        .filter(|x| **x >= hi * (1.0 - 1e-6) || **x <= lo * (1.0 - 1e-6))
                        .count();
                    for l in [hi, lo] {
                        if !limits
                            .iter()
                            .any(|x| (x - l).abs() <= 1e-9 * l.abs().max(1.0))
                        {
                            limits.push(l);
                        }
                    }
                    format!(
                        "{th} (at a limit {} % of rows)",
                        fmt_num(100.0 * at as f64 / v.len().max(1) as f64, 1)
                    )
                }
                _ => (*th).to_string(),
            };
            traces.push(Trace::new(
                Some(label),
                t.iter().copied().zip(v.iter().copied()).collect(),
                color(k),
                Mark::Line,
            ));
        }
        for l in &limits {
            traces.push(
                Trace::new(
                    Some("thrust limits".into()),
                    vec![(t[0], *l), (t[t.len() - 1], *l)],
                    RGBColor(0, 0, 0),
                    Mark::Dashed,
                )
                .width(2),
            );
        }
        panels.push(Panel {
            x_label: "t, s".into(),
            y_label: format!("{}: thrust, N", b.name),
            traces,
            ..Panel::default()
        });
        if let Some(sat) = run.column(&format!("{prefix}alloc_saturated")) {
            panels.push(Panel {
                x_label: "t, s".into(),
                y_label: format!("{}: allocation saturated", b.name),
                traces: vec![Trace::new(
                    Some("1: a thruster at its limit".into()),
                    t.iter().copied().zip(sat.iter().copied()).collect(),
                    color(3),
                    Mark::Line,
                )],
                y_from_zero: true,
                ..Panel::default()
            });
        }
    }
    let note = if idle.is_empty() {
        String::new()
    } else {
        format!(" (thrusters idle throughout: {})", idle.join(", "))
    };
    (!panels.is_empty()).then(|| Figure {
        title: format!("Thrusters: thrust of each and saturation{note}"),
        size: stacked_size(panels.len()),
        panels,
    })
}

/// Axis-aligned bounds \[m\] of a set of points: (min, max) per world axis.
fn bounds<'a>(pts: impl Iterator<Item = &'a [f64; 3]>) -> [(f64, f64); 3] {
    let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for p in pts {
        for k in 0..3 {
            if p[k].is_finite() {
                b[k] = (b[k].0.min(p[k]), b[k].1.max(p[k]));
            }
        }
    }
    b
}

/// A body in a 3-D view: name, box corners (none without dimensions), origin \[m\], world frame.
pub(crate) type Body3d = (String, Option<[[f64; 3]; 8]>, [f64; 3]);

/// What a 3-D view draws: tethers' polylines and bodies' boxes (or points), world frame.
pub(crate) struct Scene3d {
    pub tethers: Vec<(String, Vec<[f64; 3]>)>,
    pub bodies: Vec<Body3d>,
}

/// The tethers and bodies of a run at output row `i`.
pub(crate) fn scene_at(run: &Run, i: usize) -> Result<Scene3d, PlotError> {
    let t = run.times()[i];
    let mut tethers = Vec::new();
    for tether in run.tethers() {
        let snap = run.nodes_at(&tether, t)?;
        let pts = snap
            .nodes
            .iter()
            .filter(|n| n.released || n.index == 0)
            .map(|n| n.position)
            .collect();
        tethers.push((tether, pts));
    }
    let bodies = bodies(run)
        .iter()
        .map(|b| (b.name.clone(), b.corners(i), b.position(i)))
        .collect();
    Ok(Scene3d { tethers, bodies })
}

/// Draws a 3-D axonometric view (parallel projection, equal scale on the three axes) of `scene`
/// into an RGB buffer of `size`.
fn draw_3d(
    scene: &Scene3d,
    title: &str,
    size: (u32, u32),
    current: Option<[f64; 3]>,
) -> Result<Vec<u8>, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let mut rgb = vec![255u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let all: Vec<[f64; 3]> = scene
            .tethers
            .iter()
            .flat_map(|(_, p)| p.iter().copied())
            .chain(
                scene
                    .bodies
                    .iter()
                    .flat_map(|(_, c, p)| c.map(|c| c.to_vec()).unwrap_or_else(|| vec![*p])),
            )
            .collect();
        let b = bounds(all.iter());
        if b.iter().any(|r| r.0 > r.1) {
            return Err("nothing finite to draw".into());
        }
        let half = b.iter().map(|r| 0.5 * (r.1 - r.0)).fold(1.0_f64, f64::max) * 1.05;
        let c: Vec<f64> = b.iter().map(|r| 0.5 * (r.0 + r.1)).collect();
        let range = |k: usize| (c[k] - half)..(c[k] + half);
        // plotters draws its second axis upwards: (world x, world z, world y).
        let mut chart = ChartBuilder::on(&root)
            .caption(title, font(TITLE_PX))
            .margin(30)
            .build_cartesian_3d(range(0), range(2), range(1))
            .map_err(|e| err(&e))?;
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.35;
            p.scale = 0.85;
            p.into_matrix()
        });
        let fmt = |v: &f64| fmt_num(*v, 0);
        chart
            .configure_axes()
            .label_style(font(TICK_PX * 0.8))
            .light_grid_style(RGBColor(235, 235, 235))
            .bold_grid_style(RGBColor(200, 200, 200))
            .max_light_lines(2)
            .x_formatter(&fmt)
            .y_formatter(&fmt)
            .z_formatter(&fmt)
            .draw()
            .map_err(|e| err(&e))?;
        let name_style = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
        let axis_style = font(LEGEND_PX).color(&RGBColor(90, 90, 90));
        for (text, at) in [
            ("x, m", (c[0] + 1.2 * half, c[2] - half, c[1] - half)),
            ("z (up), m", (c[0] - half, c[2] + 1.12 * half, c[1] - half)),
            ("y, m", (c[0] - half, c[2] - half, c[1] + 1.25 * half)),
        ] {
            chart
                .draw_series(std::iter::once(Text::new(text, at, axis_style.clone())))
                .map_err(|e| err(&e))?;
        }
        for (k, (name, pts)) in scene.tethers.iter().enumerate() {
            let col = color(k);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p[0], p[2], p[1])),
                    col.stroke_width(3),
                ))
                .map_err(|e| err(&e))?
                .label(format!("tether {name}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 40, y)], col.stroke_width(4))
                });
        }
        for (k, (name, corners, p)) in scene.bodies.iter().enumerate() {
            let col = color(scene.tethers.len() + k);
            match corners {
                Some(cs) => {
                    for (a, bb) in BOX_EDGES {
                        chart
                            .draw_series(LineSeries::new(
                                [cs[a], cs[bb]].iter().map(|q| (q[0], q[2], q[1])),
                                col.stroke_width(2),
                            ))
                            .map_err(|e| err(&e))?;
                    }
                }
                None => {
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            (p[0], p[2], p[1]),
                            6,
                            col.filled(),
                        )))
                        .map_err(|e| err(&e))?;
                }
            }
            chart
                .draw_series(std::iter::once(Circle::new(
                    (p[0], p[2], p[1]),
                    4,
                    col.filled(),
                )))
                .map_err(|e| err(&e))?
                .label(format!("body {name}"))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 8), (x + 40, y + 8)], col.stroke_width(3))
                });
            chart
                .draw_series(std::iter::once(Text::new(
                    name.clone(),
                    (p[0], p[2], p[1]),
                    name_style.clone(),
                )))
                .map_err(|e| err(&e))?;
        }
        if let Some(v) = current {
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let l = 0.3 * half / speed;
            let from = (c[0] - 0.5 * l * v[0], c[2] + half, c[1] - 0.5 * l * v[1]);
            let to = (from.0 + l * v[0], from.1 + l * v[2], from.2 + l * v[1]);
            let blue = RGBColor(20, 60, 160);
            chart
                .draw_series(LineSeries::new([from, to], blue.stroke_width(5)))
                .map_err(|e| err(&e))?
                .label(format!(
                    "current {} m/s (arrow at the top)",
                    fmt_num(speed, 3)
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 40, y)], blue.stroke_width(5))
                });
            chart
                .draw_series(std::iter::once(Circle::new(to, 8, blue.filled())))
                .map_err(|e| err(&e))?;
        }
        chart
            .configure_series_labels()
            .label_font(font(LEGEND_PX))
            .legend_area_size(56)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(rgb)
}

fn write_rgb(path: &Path, size: (u32, u32), rgb: &[u8]) -> Result<(), PlotError> {
    let draw_err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let mut file = BitMapBackend::new(path, size);
    file.blit_bitmap((0, 0), size, rgb)
        .map_err(|e| draw_err(e.to_string()))?;
    file.present().map_err(|e| draw_err(e.to_string()))
}

/// The side view of the complex at output row `i` alone (one frame of an animation).
pub(crate) fn side_frame(
    run: &Run,
    i: usize,
    seabed: Option<&[(f64, f64)]>,
) -> Result<Figure, PlotError> {
    let mut panel = view_panel(run, &[i], Plane::Side, seabed)?;
    panel.traces.retain(|tr| !tr.points.is_empty());
    // The time is in the title; a fixed legend keeps the plotting area the same in every frame.
    for tr in &mut panel.traces {
        if tr.label.as_deref().is_some_and(|l| l.starts_with("t = ")) {
            tr.label = Some("tethers and bodies".into());
        }
    }
    Ok(Figure {
        title: format!(
            "The complex, side view (x–z), t = {} s",
            fmt_num(run.times()[i], 2)
        ),
        size: DEFAULT_SIZE,
        panels: vec![panel],
    })
}

/// Draws the figures of the whole complex into `out_dir` (created if missing) and returns the
/// files written, in the order of [`COMPLEX_FILES`]:
///
/// * `complex_side.png` (x–z) and `complex_plan.png` (x–y): every tether and every body (its
///   box outline to scale, or a square where the run gives no size) at the chosen instants,
///   one colour per instant, body names and sizes at the last instant, the current arrow, the
///   mean free surface (side view, scenes in water) and the seabed where given;
/// * `complex_3d.png`: an axonometric view of the complex at the final instant, equal scale on
///   all axes;
/// * `tensions.png`: both ends of every tether against time;
/// * `bodies.png`: position (from its start) and attitude of every body against time (only if
///   the run has bodies);
/// * `thrusters.png`: thrust of every thruster with its limits, and the allocation's saturation
///   flag (only for bodies whose thrusters act).
///
/// Needs `nodes.csv` for the views (the error says so). All figures are built before any file
/// is written.
pub fn complex_figures(
    run: &Run,
    opts: &ComplexOptions,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let times = run.times();
    if run.tethers().is_empty() && bodies(run).is_empty() {
        return Err(PlotError::Data {
            file: run.dir().join(crate::TIMESERIES_FILE),
            message: "no tether and no body columns: nothing to draw".into(),
        });
    }
    if !run.tethers().is_empty() && !run.has_nodes() {
        return Err(PlotError::MissingFile {
            path: run.dir().join(NODES_FILE),
            why: "the views of the complex need node positions; run the scene with \
                  `output.nodes: true`"
                .into(),
        });
    }
    ensure_font()?;
    let rows = view_instants(times, &opts.instants);
    let seabed = opts.seabed.as_deref();
    let figs = vec![
        (
            Figure {
                title: "The complex from the side (x–z): tethers and bodies at the instants shown"
                    .into(),
                size: DEFAULT_SIZE,
                panels: vec![view_panel(run, &rows, Plane::Side, seabed)?],
            },
            COMPLEX_FILES[0].to_string(),
        ),
        (
            Figure {
                title: "The complex from above (x–y): tethers and bodies at the instants shown"
                    .into(),
                size: DEFAULT_SIZE,
                panels: vec![view_panel(run, &rows, Plane::Plan, None)?],
            },
            COMPLEX_FILES[1].to_string(),
        ),
    ];
    let last = times.len() - 1;
    let scene = scene_at(run, last)?;
    let title = format!(
        "The complex at t = {} s (3-D, equal scale)",
        fmt_num(times[last], 2)
    );
    let path3d = out_dir.join(COMPLEX_FILES[2]);
    let img3d =
        draw_3d(&scene, &title, DEFAULT_SIZE, current(run)).map_err(|message| PlotError::Draw {
            path: path3d.clone(),
            message,
        })?;
    let mut later = Vec::new();
    if let Some(f) = tensions_figure(run)? {
        later.push((f, COMPLEX_FILES[3].to_string()));
    }
    if let Some(f) = bodies_figure(run) {
        later.push((f, COMPLEX_FILES[4].to_string()));
    }
    if let Some(f) = thrusters_figure(run) {
        later.push((f, COMPLEX_FILES[5].to_string()));
    }
    ensure_dir(out_dir)?;
    let mut out = write_all(&figs, out_dir)?;
    write_rgb(&path3d, DEFAULT_SIZE, &img3d)?;
    out.push(path3d);
    out.extend(write_all(&later, out_dir)?);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point_is_the_square_closed() {
        let h = hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.5),
            (1.0, 1.0),
            (0.0, 1.0),
        ]);
        assert_eq!(h.len(), 5);
        assert_eq!(h.first(), h.last());
        assert!(!h.contains(&(0.5, 0.5)));
    }

    #[test]
    fn rotation_by_yaw_turns_x_into_y() {
        let r = rotation(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!((r[1][0] - 1.0).abs() < 1e-15 && r[0][0].abs() < 1e-15);
        // pitch nose-down (positive pitch in z-up zyx): x axis gets a negative z component
        let r = rotation(0.0, 0.3, 0.0);
        assert!((r[2][0] + 0.3_f64.sin()).abs() < 1e-15);
    }
}
