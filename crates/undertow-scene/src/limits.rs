//! The resources a scene implies, counted in checked arithmetic before anything is allocated,
//! and the limits they are compared with (docs/limits.md).
//!
//! Every count is computed from the parsed file alone (no model is built), in `f64` where a
//! count comes from a ratio of times (so that `1e300 / 5e-324` is `inf`, not a wrapped integer)
//! and with `checked_*` integer arithmetic elsewhere.

use crate::schema::{End, InitialShape, MotionSpec, SceneFile, Solver, TetherSpec};
use undertow_body::spec::WavesSpec;

/// Upper bounds on what one scene may ask for. The defaults hold every asset scene with a wide
/// margin and keep a run within a few GB of disk and memory; a user who means more raises them
/// (`undertow run --max-output-rows ...`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Rows of `timeseries.csv` (output instants): `duration / output.dt + 2`.
    pub max_output_rows: u64,
    /// Rows of `nodes.csv`: output instants times the nodes of all tethers.
    pub max_node_rows: u64,
    /// Steps a run is made to take at least: `duration / h` for fixed-step schemes,
    /// `duration / h_max` for adaptive ones.
    pub max_steps: u64,
    /// Wave components of one body's sea state.
    pub max_wave_components: u64,
    /// Elements of all tethers together.
    pub max_elements: u64,
    /// Breakpoints of the run (segment ends of prescribed motions and winch schedules, and the
    /// instants a link is wholly coiled or starts to be released).
    pub max_breakpoints: u64,
    /// Vertices of all initial-shape polylines together.
    pub max_vertices: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_output_rows: 10_000_000,
            max_node_rows: 100_000_000,
            max_steps: 1_000_000_000,
            max_wave_components: 10_000,
            max_elements: 100_000,
            max_breakpoints: 1_000_000,
            max_vertices: 1_000_000,
        }
    }
}

/// One resource over its limit: the field that asks for it, the count, and what would lower it.
#[derive(Debug, Clone, PartialEq)]
pub struct Excess {
    /// Path of the field that sets the count.
    pub field: String,
    /// The field's value as the file has it (shown in the error).
    pub value: String,
    /// What is counted (e.g. "output rows").
    pub what: &'static str,
    /// The count (may be `inf` when a ratio overflows).
    pub count: f64,
    /// The limit it exceeds.
    pub limit: u64,
    /// The command-line option that raises the limit.
    pub option: &'static str,
    /// How to ask for less.
    pub remedy: String,
}

impl Excess {
    /// The error's "expected" text: the limit, the count, the remedy and the option.
    pub fn expected(&self) -> String {
        format!(
            "at most {} {} (this asks for {}): {}, or raise the limit with {}",
            self.limit,
            self.what,
            count_text(self.count),
            self.remedy,
            self.option
        )
    }
}

fn count_text(x: f64) -> String {
    if x.is_finite() && x < 1e15 {
        format!("{}", x.ceil() as u64)
    } else {
        format!("{x:.3e}")
    }
}

/// The last multiple k of `dt` that is an output instant: `floor(duration / dt)`, with a
/// relative 1e-12 so that a duration of exactly k dt, rounded, still ends on k; `inf` when the
/// ratio overflows or is not a number (validation refuses such inputs before this matters).
pub fn last_output_multiple(duration: f64, dt: f64) -> f64 {
    let r = duration / dt * (1.0 + 1e-12);
    if r.is_finite() && r >= 0.0 {
        r.floor()
    } else {
        f64::INFINITY
    }
}

/// Output instants of a run, as [`crate::output_instants`] makes them: 0, dt, ..., k dt, and
/// the end time if it is not k dt.
pub fn output_rows(duration: f64, dt: f64) -> f64 {
    let k = last_output_multiple(duration, dt);
    let end_extra = duration - k * dt > 1e-9 * dt;
    k + 1.0 + f64::from(u8::from(end_extra))
}

/// Nodes written per output instant: the `from` attachment, the elements, and the `to` mount.
fn nodes_per_row(scene: &SceneFile) -> f64 {
    scene
        .tethers
        .iter()
        .map(|t| t.elements as f64 + 1.0 + f64::from(u8::from(matches!(t.to, End::Mount { .. }))))
        .sum()
}

/// Breakpoints a tether's winch gives the run, counted from above: two per segment, plus one
/// per link length paid out or hauled in within the run.
fn winch_breakpoints(t: &TetherSpec, duration: f64) -> f64 {
    let Some(w) = &t.winch else { return 0.0 };
    let link = t.length / t.elements.max(1) as f64;
    w.segments
        .iter()
        .map(|s| {
            let span = (s.until.min(duration) - s.from.max(0.0)).max(0.0);
            2.0 + (s.rate.abs() * span / link).ceil()
        })
        .sum()
}

/// Every resource of `scene` over `limits`, in file order. `nodes`: whether `nodes.csv` is
/// written (the scene's `output.nodes` or `figures`, or the command line's `--nodes`).
pub fn excesses(scene: &SceneFile, limits: &Limits, nodes: bool) -> Vec<Excess> {
    let mut out = Vec::new();
    let duration = scene.duration;
    let mut over = |field: String,
                    value: String,
                    what: &'static str,
                    count: f64,
                    limit: u64,
                    option: &'static str,
                    remedy: String| {
        // NaN counts come from values validation refuses on its own
        if count > limit as f64 {
            out.push(Excess {
                field,
                value,
                what,
                count,
                limit,
                option,
                remedy,
            });
        }
    };
    let rows = output_rows(duration, scene.output.dt);
    over(
        "output.dt".into(),
        format!("{:?}", scene.output.dt),
        "output rows",
        rows,
        limits.max_output_rows,
        "--max-output-rows",
        format!(
            "a larger output.dt (at least {:.3e} s) or a shorter duration",
            duration / limits.max_output_rows as f64
        ),
    );
    if nodes {
        let field = if scene.output.nodes {
            "output.nodes"
        } else {
            "output.figures"
        };
        over(
            field.into(),
            "true".into(),
            "nodes.csv rows",
            rows * nodes_per_row(scene),
            limits.max_node_rows,
            "--max-node-rows",
            "`nodes: false` and `figures: false` (and no --nodes), a larger output.dt or fewer \
             elements"
                .into(),
        );
    }
    let (field, h, scheme) = match scene.solver {
        Solver::Rk4 { h } | Solver::SymplecticEuler { h } => ("solver.h", Some(h), "fixed step"),
        Solver::Dopri5 { h_max, .. }
        | Solver::Auto { h_max, .. }
        | Solver::Implicit { h_max, .. } => ("solver.h_max", h_max, "largest step"),
    };
    if let Some(h) = h {
        over(
            field.into(),
            format!("{h:?}"),
            "steps",
            duration / h,
            limits.max_steps,
            "--max-steps",
            format!(
                "a larger {scheme} (at least {:.3e} s) or a shorter duration",
                duration / limits.max_steps as f64
            ),
        );
    }
    let scene_waves = scene.water.as_ref().and_then(|w| w.waves.as_ref());
    let waves = scene_waves
        .map(|w| ("water.waves.components".to_string(), w))
        .into_iter()
        .chain((scene.bodies.iter().enumerate()).filter_map(|(i, b)| {
            Some((format!("bodies[{i}].waves.components"), b.waves.as_ref()?))
        }));
    for (field, w) in waves {
        if let WavesSpec::Jonswap { components, .. } = w {
            over(
                field,
                components.to_string(),
                "wave components",
                *components as f64,
                limits.max_wave_components,
                "--max-wave-components",
                "fewer components (100 resolve a JONSWAP spectrum well)".into(),
            );
        }
    }
    let mut elements = 0.0;
    for (i, t) in scene.tethers.iter().enumerate() {
        elements += t.elements as f64;
        over(
            format!("tethers[{i}].elements"),
            t.elements.to_string(),
            "elements (all tethers together)",
            elements,
            limits.max_elements,
            "--max-elements",
            "fewer elements".into(),
        );
        if elements > limits.max_elements as f64 {
            break;
        }
    }
    let mut vertices = 0.0;
    for (i, t) in scene.tethers.iter().enumerate() {
        if let InitialShape::Polyline(v) = &t.initial_shape {
            vertices += v.len() as f64;
            over(
                format!("tethers[{i}].initial_shape"),
                format!("[{} vertices]", v.len()),
                "polyline vertices (all tethers together)",
                vertices,
                limits.max_vertices,
                "--max-vertices",
                "fewer vertices".into(),
            );
            if vertices > limits.max_vertices as f64 {
                break;
            }
        }
    }
    let mut bps = 0.0;
    let mut first_over = None;
    for (i, p) in scene.points.iter().enumerate() {
        if let MotionSpec::Piecewise { segments, ramp, .. } = &p.motion {
            // a ramped switch gives two: its blend's ends
            bps += (segments.len() * if ramp.is_some() { 2 } else { 1 }) as f64;
            if bps > limits.max_breakpoints as f64 && first_over.is_none() {
                first_over = Some((format!("points[{i}].motion.segments"), segments.len()));
            }
        }
    }
    for (i, t) in scene.tethers.iter().enumerate() {
        bps += winch_breakpoints(t, duration);
        if bps > limits.max_breakpoints as f64 && first_over.is_none() {
            let n = t.winch.as_ref().map_or(0, |w| w.segments.len());
            first_over = Some((format!("tethers[{i}].winch.segments"), n));
        }
    }
    if let Some((field, n)) = first_over {
        over(
            field,
            format!("[{n} segments]"),
            "breakpoints",
            bps,
            limits.max_breakpoints,
            "--max-breakpoints",
            "fewer segments, or for a winch fewer elements (one breakpoint per link paid out)"
                .into(),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_rows_of_overflowing_ratios_are_infinite_not_wrapped() {
        assert_eq!(output_rows(1e300, 5e-324), f64::INFINITY);
        assert_eq!(output_rows(f64::NAN, 1.0), f64::INFINITY);
        for (duration, dt) in [
            (10.0, 0.5),
            (1.0, 1e-4),
            (10.25, 0.5),
            (560.0, 0.01),
            (1.0, 0.3),
        ] {
            let n = crate::output_instants(duration, dt).len() as f64;
            assert_eq!(output_rows(duration, dt), n, "{duration} / {dt}");
        }
    }
}
