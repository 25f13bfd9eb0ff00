//! The seabed under a run's side view, sampled once when the run is written so that figures
//! drawn later from the run directory (which holds no scene) can show it.

use nalgebra::Vector3;
use undertow_graph::Graph;
use undertow_ocean::Seabed;

/// Samples along the profile: enough that a bilinear grid of a few hundred cells draws its kinks.
const SAMPLES: usize = 401;

/// The seabed's height along the x axis of the side view \[m\] (world frame, z up), as (x, z)
/// pairs in ascending x: over the tethers' initial x extent plus a quarter of it (at least 10 m)
/// on each side, on the line y = the tethers' mean initial y (a side view shows x-z; across a
/// seabed that varies in y this is the section under the complex, said in docs/outputs.md).
/// `None` when the scene has no seabed or no tether.
pub fn seabed_profile(
    seabed: Option<&Seabed>,
    graph: &mut Graph,
    t0: f64,
    y0: &[f64],
) -> Option<Vec<(f64, f64)>> {
    let seabed = seabed?;
    let mut shapes = Vec::new();
    graph.shapes(t0, y0, &mut shapes);
    let pts: Vec<Vector3<f64>> = shapes
        .iter()
        .flat_map(|(_, s)| s.iter().map(|(p, _)| *p))
        .collect();
    if pts.is_empty() {
        return None;
    }
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.x), hi.max(p.x))
        });
    let y = pts.iter().map(|p| p.y).sum::<f64>() / pts.len() as f64;
    let pad = (0.25 * (hi - lo)).max(10.0);
    let (a, b) = (lo - pad, hi + pad);
    Some(
        (0..SAMPLES)
            .map(|i| {
                let x = a + (b - a) * i as f64 / (SAMPLES - 1) as f64;
                (x, seabed.height(x, y).0)
            })
            .collect(),
    )
}
