//! The scene's one sea state (`water.waves`, docs/scene.md): it moves a vessel exactly as the
//! vessel's own `waves` field did, cannot be combined with it, and loads the tethers.
mod common;

use common::{from_text, run};

const OWN: &str =
    "            waves: Some(Regular(amplitude: 1.0, omega: 0.6, direction: 3.141592653589793)),\n";
const WATER: &str = "water: Some(Water(density: 1025.0, current: Uniform((0.0, 0.0, 0.0)))),";
const WATER_WAVES: &str = "water: Some(Water(density: 1025.0, current: Uniform((0.0, 0.0, 0.0)), \
     waves: Some(Regular(amplitude: 1.0, omega: 0.6, direction: 3.141592653589793)))),";

fn supply() -> String {
    let src = std::fs::read_to_string(common::scene_path("body_supply.ron")).unwrap();
    assert!(src.contains(OWN) && src.contains(WATER));
    src.replace("duration: 60.0", "duration: 20.0")
}

#[test]
fn the_scenes_sea_moves_a_vessel_bit_for_bit_as_its_own_waves_did() {
    let own = run(from_text(&supply()));
    let shared = run(from_text(
        &supply().replace(OWN, "").replace(WATER, WATER_WAVES),
    ));
    assert_eq!(own.rows.columns, shared.rows.columns);
    assert_eq!(own.rows.rows.len(), shared.rows.rows.len());
    let differ = (own.rows.rows.iter().flatten())
        .zip(shared.rows.rows.iter().flatten())
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    let heave = own.rows.col("supply.z");
    let amplitude = heave.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "{} rows x {} columns, {differ} values differ; heave amplitude {amplitude:.4} m",
        own.rows.rows.len(),
        own.rows.columns.len()
    );
    assert_eq!(differ, 0);
    assert!(amplitude > 0.5, "the vessel heaves in both");
}

#[test]
fn a_bodys_own_waves_with_the_scenes_waves_is_refused_naming_the_field() {
    let src = supply().replace(WATER, WATER_WAVES);
    let scene = undertow::scene::parse(&src, "test.ron").unwrap();
    let err = match undertow::scene::build(&scene) {
        Ok(_) => panic!("two seas accepted"),
        Err(e) => e.to_string(),
    };
    eprintln!("{err}");
    assert!(err.contains("bodies[0].waves"), "{err}");
    assert!(err.contains("water.waves"), "{err}");
}

#[test]
fn waves_load_an_umbilical_through_the_splash_zone() {
    let src = std::fs::read_to_string(common::scene_path("vessel_umbilical_waves.ron")).unwrap();
    let calm = src.replace(
        "waves: Some(Jonswap(hs: 2.5, tp: 9.0, direction: 3.141592653589793, components: 60, seed: 7)),",
        "",
    );
    assert_ne!(calm, src);
    let cut = |s: &str| s.replace("duration: 60.0", "duration: 10.0");
    let waves = run(from_text(&cut(&src)));
    let still = run(from_text(&cut(&calm)));
    let spread = |o: &common::Outcome| {
        let t = o.rows.col("lift.tension_from");
        let (lo, hi) = t
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        (lo, hi)
    };
    let (w, s) = (spread(&waves), spread(&still));
    eprintln!(
        "lift top tension over 10 s: waves {:.1}..{:.1} N ({} evaluations), calm {:.1}..{:.1} N \
         ({} evaluations)",
        w.0, w.1, waves.stats.rhs_evals, s.0, s.1, still.stats.rhs_evals
    );
    assert!(w.0.is_finite() && w.1.is_finite());
    assert!(
        w.1 - w.0 > 2.0 * (s.1 - s.0),
        "the sea moves the lift's tension"
    );
}
