//! The band a graph declares for the implicit scheme must hold every entry of the true
//! Jacobian: a band that misses one does not change the solution, but ruins Newton's
//! convergence (a tether once declared (9, 11) for its (11, 5): the paper scene then ran for
//! more than 9 minutes instead of 0.25 s).
//! The true band is measured here column by column, on the dense finite-difference Jacobian of
//! the whole graph, at states of the paper's scene 5.1 with the LMS tether.

mod common;

use common::*;
use nalgebra::Vector3;
use undertow_graph::{Motion, VelocitySegment};
use undertow_ode::{measure_jacobian_band, OdeSystem};
use undertow_tether::InternalModel;

/// Element positions on the paper's start triangle, root (0, 0, 0), apex (-43.3, 0, -25),
/// fast end (0, 0, -50): equal links along the polyline (the apex on the middle element).
fn triangle(n: usize) -> Vec<Vector3<f64>> {
    let (apex, end) = (
        Vector3::new(-43.30127, 0.0, -25.0),
        Vector3::new(0.0, 0.0, -50.0),
    );
    (1..=n)
        .map(|j| {
            let s = 2.0 * j as f64 / (n + 1) as f64;
            if s <= 1.0 {
                apex * s
            } else {
                apex + (end - apex) * (s - 1.0)
            }
        })
        .collect()
}

/// The paper's scene 5.1 with `n` LMS elements (the fast end moving or, if `free`, hanging
/// free), in the -1 m/s current.
fn paper_lms(n: usize, damping: f64, free: bool) -> undertow_graph::Graph {
    let fast = Motion::piecewise(
        Vector3::new(0.0, 0.0, -50.0),
        vec![VelocitySegment {
            until: 10.0,
            velocity: Vector3::new(0.0, 0.0, 1.0),
        }],
    );
    let positions = triangle(n);
    // Velocities that differ element to element, so that no drag or damping entry vanishes.
    let velocities = (0..n)
        .map(|i| Vector3::new(0.3 * (i % 3) as f64 - 0.2, 0.1 * (i % 2) as f64, 0.25))
        .collect();
    scene(
        water(1024.0, Vector3::new(-1.0, 0.0, 0.0)),
        Vector3::zeros(),
        (!free).then_some(fast),
        TetherSpec {
            length: 100.0,
            elements: n,
            diameter: 0.01,
            linear_density: 0.08042477,
            drag: undertow_tether::DragCoefficients {
                normal: 1.0,
                tangential: 0.1,
            },
            added_mass: 1.0,
            model: InternalModel::LumpedMass {
                stiffness: 4e5,
                damping,
            },
            initial_positions: positions,
            initial_velocities: velocities,
            winch: None,
        },
    )
}

/// The largest band measured on the dense Jacobian at the start, at a stretched start (every
/// link taut: a slack link has no tension, hence no entries from its stiffness or damping) and
/// after 0.5 s of the run.
fn measured_band(g: &mut undertow_graph::Graph) -> (usize, usize) {
    let y0 = g.initial_state();
    let stretched: Vec<f64> = y0
        .iter()
        .enumerate()
        // The free tether's N links are longer than the N + 1 of the triangle: 20 % takes
        // them taut too.
        .map(|(i, y)| if i % 6 < 3 { 1.2 * y } else { *y })
        .collect();
    let sp = span(g, 0.5, 0.5);
    let mut rows = Rows::keeping_states();
    run(g, &dopri5(1e-4, 1e-7), &sp, &mut rows);
    let later = rows.states.last().expect("a row at 0.5 s").clone();
    let mut band = (0, 0);
    for (t, y) in [(0.0, &y0), (0.0, &stretched), (0.5, &later)] {
        let (l, u) = measure_jacobian_band(g, t, y).expect("finite RHS");
        band = (band.0.max(l), band.1.max(u));
    }
    band
}

#[test]
fn declared_band_holds_every_nonzero_of_the_lms_jacobian() {
    // Element i's acceleration (rows 6i + 3 .. 6i + 5) depends on the positions of elements
    // i - 1 .. i + 1 (columns from 6i - 6: 11 below, to 6i + 8: 5 above), and with damping on
    // their velocities too (to 6i + 11: 8 above). The declaration is the measured band, not
    // wider, so that no evaluation per Jacobian is wasted.
    for (n, damping, free, want) in [
        (11, 0.0, false, (11, 5)),
        (11, 50.0, false, (11, 8)),
        (7, 0.0, true, (11, 5)),
        (7, 50.0, true, (11, 8)),
    ] {
        let mut g = paper_lms(n, damping, free);
        let declared = g.jacobian_bandwidth();
        let measured = measured_band(&mut g);
        assert_eq!(measured, want, "N = {n}, damping {damping}, free {free}");
        assert_eq!(
            declared,
            Some(want),
            "N = {n}, damping {damping}, free {free}"
        );
    }
}
