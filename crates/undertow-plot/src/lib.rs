//! Figures (PNG) drawn from the files an `undertow run` writes into its output directory.
//!
//! This crate reads outputs only; it does not depend on any other undertow crate, so it can draw
//! runs made by any version of the simulator that honours the run-directory contract
//! (`shared/spec/outputs.md`). Text is drawn with an embedded DejaVu Sans (see
//! `assets/fonts/DejaVu-LICENSE.txt`), so no system fonts are needed.
//!
//! # Reading a run
//! [`Run::load`] reads `timeseries.csv` (required), `nodes.csv` and `summary.json` (both
//! optional; the figures that need them say so in their error). Columns are found by name, extra
//! columns are ignored, and a missing column is an error that names the file and the column.
//!
//! # Docs: which figure shows what
//! All figures are 1600 × 1000 px PNGs on white, titled, with axis labels in SI units and a
//! legend to the right of the plot.
//!
//! [`paper_figures`] (the paper's Figures 5 and 6; `prefix` "fig5" or "fig6"):
//!
//! | file | content |
//! |---|---|
//! | `<prefix>a_shapes.png` | tether shape in the x–z plane at t0..t6 = 0, 10, 22.5, 35, 45, 57.5, 70 s (nearest output instant; instants outside the run left out), one line per instant, legend "t0 = 0 s" ...; equal metres per pixel on x and z; root mount ■ and fast-end mount ▲ (omitted for a free end) in the colour of their instant; coiled (unreleased) elements not drawn; an arrow with "current 1.0 m/s" in the emptiest corner when `summary.json` has a non-zero `current_w` (its x–z projection) |
//! | `<prefix>b_lengths.png` | top: L_r (`paid_out`) and L_a (`length`, sum of link lengths) against time, m; bottom: \|L_a − L_r\| / L_r in % with the paper's bound as a dashed line ("paper bound 0.03 %") |
//! | `<prefix>c_root_force.png` | F_x, F_y, F_z of the force the tether exerts on its root (`from`) mount against time, N, world frame |
//! | `<prefix>d_fast_force.png` | the same for the fast-end (`to`) mount |
//!
//! [`compare`] (the paper's Figures 7 and 8: LMS against ACEAM; file names from
//! [`CompareNames`]):
//!
//! | default file | content |
//! |---|---|
//! | `lengths.png` | sum of link lengths L of both runs against time, m, with L_r of the first run dashed |
//! | `root_tension.png` | magnitude of the root-mount force of both runs against time, N |
//! | `fast_tension.png` | magnitude of the fast-end force of both runs against time, N |
//!
//! [`complex_figures`] (any scene, the whole complex; names by what they show, see
//! [`COMPLEX_FILES`]): `complex_side.png` (x–z) and `complex_plan.png` (x–y), every tether and
//! every body's box outline to scale at chosen instants with the current arrow (and a seabed
//! where [`ComplexOptions::seabed`] gives one); `complex_3d.png`, an axonometric view at the final
//! instant; `tensions.png`, `bodies.png`, `thrusters.png` against time. Body sizes and thrust
//! limits come from `summary.json` (`bodies.<name>.length`, `.width`, `.height`,
//! `<thruster>.max_thrust`, `.min_thrust`).
//!
//! [`replay_html`] writes `replay.html`, a self-contained page replaying the run in 3-D (canvas,
//! no network), and [`side_animation`] `complex.gif`, the side view over time.
//!
//! [`xy_chart`] draws any labelled x–y series, optionally log–log (error against cost, Pareto
//! fronts), with the same fonts and layout.
//!
//! Reading a figure: in `b`, L_r and L_a usually coincide to the eye (the error is a few
//! hundredths of a percent); L_r is drawn wide and light with L_a narrow on top, and the bottom
//! panel shows the difference. In [`compare`] the first run is drawn wide and the second narrow
//! on top, for the same reason.
#![warn(missing_docs)]

mod animate;
mod complex;
mod csv;
mod error;
mod figures;
mod render;
mod replay;
mod run;
#[cfg(test)]
mod synthetic;
// `synthetic.rs` names the crate as its integration tests and examples do.
#[cfg(test)]
extern crate self as undertow_plot;

pub use animate::{side_animation, AnimationInfo, ANIMATION_FILE, ANIMATION_SIZE};
pub use complex::{complex_figures, ComplexOptions, COMPLEX_FILES};
pub use error::PlotError;
pub use figures::{compare, paper_figures, paper_figures_at, CompareNames, PAPER_INSTANTS};
pub use render::{xy_chart, Series, SeriesStyle, DEFAULT_SIZE};
pub use replay::{replay_html, ReplayInfo, DEFAULT_MAX_VALUES, MAX_FRAMES, REPLAY_FILE};
pub use run::{
    Node, NodeSnapshot, Run, Summary, TetherSummary, NODES_FILE, SUMMARY_FILE, TETHER_COLUMNS,
    TIMESERIES_FILE,
};
