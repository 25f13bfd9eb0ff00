//! The contact benchmark's terrains, shared by `benches/contact.rs` and
//! `examples/contact_count.rs` so that both measure the same evaluations.

use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use undertow_ocean::{
    ContactLaw, Coulomb, Friction, Obstacle, ObstacleShape, Obstacles, Seabed, Terrain,
    MOORDYN_STIFFNESS,
};

/// The benchmark's contact law: MoorDyn's stiffness, critical damping, friction with static
/// and kinetic levels in both directions.
pub fn law() -> ContactLaw {
    ContactLaw {
        stiffness: MOORDYN_STIFFNESS,
        damping: None,
        friction: Friction {
            axial: Coulomb {
                static_: 0.5,
                kinetic: 0.4,
            },
            lateral: Coulomb {
                static_: 0.8,
                kinetic: 0.6,
            },
            slip_speed: 0.01,
        },
    }
}

/// `n` spheres of radius 1 m on a k x k x k lattice (k^3 >= n) over x in [-50, 10], y in
/// [-10, 10], z in [-55, 0].
pub fn spheres(n: usize) -> Obstacles {
    let k = (n as f64).cbrt().ceil() as usize;
    let at = |i: usize, lo: f64, hi: f64| {
        if k == 1 {
            0.5 * (lo + hi)
        } else {
            lo + (hi - lo) * i as f64 / (k - 1) as f64
        }
    };
    let list: Vec<Obstacle> = (0..n)
        .map(|m| Obstacle {
            name: format!("s{m}"),
            shape: ObstacleShape::Sphere { radius: 1.0 },
            position: Vector3::new(
                at(m % k, -50.0, 10.0),
                at((m / k) % k, -10.0, 10.0),
                at(m / (k * k), -55.0, 0.0),
            ),
            orientation: UnitQuaternion::identity(),
        })
        .collect();
    Obstacles::new(&list).expect("valid spheres")
}

/// The benchmark's cases by name: `none`, `seabed` (flat at 40 m) and `obstacles_<k>`.
pub fn terrain(name: &str) -> Option<Arc<Terrain>> {
    match name {
        "none" => None,
        "seabed" => Terrain::shared(Some(Seabed::Flat { depth: 40.0 }), None),
        _ => {
            let k = name
                .strip_prefix("obstacles_")
                .and_then(|k| k.parse().ok())
                .expect("a case: none, seabed or obstacles_<k>");
            Terrain::shared(None, Some(spheres(k)))
        }
    }
}

/// The cases the benchmark runs.
pub const CASES: [&str; 6] = [
    "none",
    "seabed",
    "obstacles_1",
    "obstacles_10",
    "obstacles_100",
    "obstacles_1000",
];
