//! `initial_shape: Equilibrium` with the free surface (docs/model.md, "Static equilibrium"): the
//! static solve takes each element's buoyancy and drag by its submerged part under the still
//! surface z = 0, as the run does, so a line crossing the surface from a mount above the water
//! starts at rest and stays there, and its top tension is its weight in air above the surface
//! plus its wet weight below; the same for a line grounded on a seabed near the surface. And the
//! end forces with the end's share of the line (docs/outputs.md, "What the end forces include"):
//! two mounts holding a line at rest carry its whole wet weight.

mod common;

use common::*;
use undertow::graph::{Graph, Recorder};
use undertow::ode::Flow;

const RHO: f64 = 1025.0;
const G: f64 = 9.81;

/// Every output row, and the largest element speed over them \[m/s\] (the scene's only state is
/// its tether's: points have none).
#[derive(Default)]
struct Still {
    rows: Rows,
    speed: f64,
}

impl Recorder for Still {
    fn row(&mut self, graph: &mut Graph, t: f64, y: &[f64], row: &[f64]) -> Flow {
        for s in y.chunks_exact(6) {
            self.speed = self
                .speed
                .max((s[3] * s[3] + s[4] * s[4] + s[5] * s[5]).sqrt());
        }
        self.rows.row(graph, t, y, row)
    }
}

/// Runs `src` to its end: its rows, the largest element speed, and the elements' count.
fn run_still(src: &str) -> (Rows, f64, usize) {
    let mut sim = from_text(src);
    let mut y = sim.graph.initial_state();
    let mut rec = Still::default();
    undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rec)
        .unwrap_or_else(|f| panic!("{f}"));
    (rec.rows, rec.speed, y.len() / 6)
}

#[allow(clippy::too_many_arguments)]
fn scene(
    points: &str,
    to: &str,
    length: f64,
    elements: usize,
    diameter: f64,
    density: f64,
    model: &str,
    seabed: &str,
) -> String {
    format!(
        "Scene(name: \"surface-equilibrium\", duration: 10.0, gravity: {G:?},
         water: Some(Water(density: {RHO:?}, current: Uniform((0.0, 0.0, 0.0)))),
         solver: Dopri5(rtol: 1e-8, atol: 1e-10), output: Output(dt: 0.5, forces: true),
         points: [{points}],
         tethers: [Tether(name: \"line\", from: Mount(at: \"a\"), to: {to}, length: {length:?},
             elements: {elements}, diameter: {diameter:?}, linear_density: {density:?},
             drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0), added_mass: 1.0,
             model: {model}, initial_shape: Equilibrium, winch: None)],
         seabed: {seabed})",
    )
}

const ACEAM: &str = "Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint)";
/// stiff enough that the line stretches by 3e-5 of its length under its own weight
const LMS: &str = "LumpedMass(stiffness: 1.0e7, damping: 0.0)";

#[test]
fn line_from_a_mount_above_the_water_started_at_equilibrium_stays_still_with_air_and_wet_weight() {
    // a vertical line of 20 m hanging free from 5.3 m above z = 0, 40 elements: each spans its
    // link about its node, so 5.3 - l / 2 m of the line is in air and the rest under water
    let (top, length, n, d, m) = (5.3, 20.0, 40, 0.06, 5.0);
    let l = length / n as f64;
    let area = std::f64::consts::PI * d * d / 4.0;
    let in_air = top - 0.5 * l;
    let want = m * G * in_air + (m - RHO * area) * G * (length - in_air);
    let wholly_wet = (m - RHO * area) * G * length;
    for (name, model) in [("ACEAM", ACEAM), ("LMS", LMS)] {
        let src = scene(
            &format!("Point(name: \"a\", motion: Fixed((0.0, 0.0, {top:?})))"),
            "Free",
            length,
            n,
            d,
            m,
            model,
            "None",
        );
        let (rows, speed, elements) = run_still(&src);
        assert_eq!(elements, n);
        let t_top = rows.col("line.tension_from");
        let with_share = rows.col("line.tension_from_line");
        let err = (t_top[0] / want - 1.0).abs();
        let spread = t_top
            .iter()
            .map(|t| (t / t_top[0] - 1.0).abs())
            .fold(0.0, f64::max);
        println!(
            "{name}: top tension {:.6} N against air + wet weight {want:.6} N ({err:.2e}; wholly \
             wet {wholly_wet:.3} N); over 10 s it moves by {spread:.1e} of itself and no element \
             moves faster than {speed:.2e} m/s",
            t_top[0]
        );
        assert!(err < 1e-4, "{name}: top tension error {err:e}");
        // the stiff springs (k / l = 2e7 N/m) ring at the Newton residual's 1e-11 of a link
        let (v_max, s_max) = if name == "LMS" {
            (2e-6, 1e-5)
        } else {
            (1e-6, 1e-6)
        };
        assert!(speed < v_max, "{name}: an element moves at {speed} m/s");
        assert!(
            spread < s_max,
            "{name}: the top tension moved by {spread:e}"
        );
        // a free end's root has no share: its elements carry the whole line
        assert_eq!(with_share[0], t_top[0]);
        assert!(want - wholly_wet > 0.5 * RHO * area * G * in_air);
    }
}

#[test]
fn line_from_above_the_water_to_a_seabed_near_the_surface_rests_on_the_piecewise_catenary() {
    // 30 m of line from an anchor on a seabed 4 m deep to a mount 3 m above the water, 27 m
    // away: 18 m of it lies on the seabed, the rest climbs 3.99 m in water and 3 m in air
    grounded_line_from_above_the_water(27.0);
}

#[test]
fn a_sharp_touchdown_just_under_the_surface_still_starts_at_rest_on_the_piecewise_catenary() {
    // the same line with its anchor 24 m from the mount: 22 m laid, the 8 m that climb bend
    // sharply at the touchdown and cross the surface 4 m further on. Newton from the sagging
    // parabola stalls there (scaled residual 0.34 for ACEAM, 0.37 for LMS); the continuation
    // in the surface's part finds the shape (docs/model.md, "Static equilibrium")
    grounded_line_from_above_the_water(24.0);
}

/// A line from an anchor on a seabed 4 m deep to a mount 3 m above the water, `span` away,
/// started at `Equilibrium`, for ACEAM and LMS: on a frictionless seabed the horizontal
/// tension H is the same everywhere and a catenary's tension grows by its weight per metre
/// times the height it climbs, so the top tension is T = H + w_wet h_wet + w_air h_air (the half
/// link at the mount included, `_line`); and over 10 s of run no element moves.
fn grounded_line_from_above_the_water(span: f64) {
    let (depth, top, length, n, d, m) = (4.0, 3.0, 30.0, 239, 0.03, 2.0);
    let area = std::f64::consts::PI * d * d / 4.0;
    let (w_wet, w_air) = ((m - RHO * area) * G, m * G);
    // where the laid elements' centres rest: a radius up, less the penalty's static penetration
    let kb = 3.0e6;
    let rest = -depth + 0.5 * d - w_wet / (kb * d);
    for (name, model) in [("ACEAM", ACEAM), ("LMS", LMS)] {
        let src = scene(
            &format!(
                "Point(name: \"a\", motion: Fixed((0.0, 0.0, {rest:?}))), \
                 Point(name: \"f\", motion: Fixed(({span:?}, 0.0, {top:?})))"
            ),
            "Mount(at: \"f\")",
            length,
            n,
            d,
            m,
            model,
            &format!("Some(Flat(depth: {depth:?}))"),
        );
        let (rows, speed, elements) = run_still(&src);
        assert_eq!(elements, n);
        let h = rows.col("line.force_from_x")[0].abs();
        let t_line = rows.col("line.tension_to_line")[0];
        let t_link = rows.col("line.tension_to")[0];
        let want = h + w_wet * (-rest) + w_air * top;
        let reaction = rows.col("line.seabed_reaction")[0];
        let (err, err_link) = ((t_line / want - 1.0).abs(), (t_link / want - 1.0).abs());
        println!(
            "{name} on a seabed {depth} m deep, {span} m span: H {h:.4} N, laid {:.3} m, top \
             tension with the half link {t_line:.5} N against H + w h {want:.5} N ({err:.2e}; \
             the end link's {t_link:.5} N, {err_link:.2e}); no element moves faster than \
             {speed:.2e} m/s",
            reaction / w_wet
        );
        assert!(
            reaction > 5.0 * w_wet,
            "{name}: the line does not lie on the seabed"
        );
        assert!(err < 1e-4, "{name}: top tension error {err:e}");
        // the end link alone misses the half link's weight in air, w_air l / 2
        assert!(err_link > 1e-3, "{name}: {err_link:e}");
        // the stiff springs (k / l = 8e7 N/m) ring at the Newton residual's 1e-11 of a link
        let v_max = if name == "LMS" { 2e-6 } else { 1e-6 };
        assert!(speed < v_max, "{name}: an element moves at {speed} m/s");
    }
}

#[test]
fn two_mounts_holding_a_line_at_rest_carry_its_whole_wet_weight_with_the_end_shares() {
    // a 30 m line of 29 elements sagging between two mounts 20 m apart, wholly under water:
    // the end links' tensions carry the 29 elements' weight, N / (N + 1) of the line; with
    // the half link at each end added, the whole line
    let (length, n, d, m) = (30.0, 29, 0.01, 0.3);
    let w = (m - RHO * std::f64::consts::PI * d * d / 4.0) * G * length;
    let src = scene(
        "Point(name: \"a\", motion: Fixed((0.0, 0.0, -10.0))), \
         Point(name: \"f\", motion: Fixed((20.0, 0.0, -10.0)))",
        "Mount(at: \"f\")",
        length,
        n,
        d,
        m,
        ACEAM,
        "None",
    );
    let (rows, _, _) = run_still(&src);
    let down = |c: &str| -rows.col(c)[0];
    let links = down("line.force_from_z") + down("line.force_to_z");
    let line = down("line.force_from_line_z") + down("line.force_to_line_z");
    let (e_links, e_line) = (
        links / (w * n as f64 / (n + 1) as f64) - 1.0,
        line / w - 1.0,
    );
    println!(
        "mounts carry {links:.9} N by the end links (N / (N + 1) of the wet weight: \
         {e_links:+.2e}), {line:.9} N with the shares (the wet weight {w:.9} N: {e_line:+.2e})"
    );
    assert!(e_links.abs() < 1e-9, "end links: {e_links:e}");
    assert!(e_line.abs() < 1e-9, "with the shares: {e_line:e}");
    // the shares are vertical at rest: the horizontal pulls are the end links'
    assert_eq!(
        rows.col("line.force_from_line_x")[0],
        rows.col("line.force_from_x")[0]
    );
}
