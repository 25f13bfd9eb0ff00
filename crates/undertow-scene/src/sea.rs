//! From the scene's `water.waves` and `water.depth` to the one realized sea every vessel and
//! tether of the scene shares.

use std::sync::Arc;

use undertow_ocean::Sea;

use crate::schema::SceneFile;

/// The scene's sea, realized once (its components drawn from the seed, each wavenumber from
/// the dispersion relation in `water.depth`, its kinematics stretched by
/// `water.wave_stretching`), or `None` without waves. The error says what is
/// wrong with the values and what was expected.
pub fn sea(scene: &SceneFile) -> Result<Option<Arc<Sea>>, String> {
    let Some(water) = &scene.water else {
        return Ok(None);
    };
    let Some(waves) = &water.waves else {
        return Ok(None);
    };
    if water.density <= 0.0 {
        return Err("waves in water of density > 0 (they load the tethers through it)".into());
    }
    waves
        .sea_state()
        .realize_in(scene.gravity, water.depth)
        .map(|s| Some(Arc::new(s.with_stretching(water.wave_stretching))))
        .map_err(|e| e.to_string())
}
