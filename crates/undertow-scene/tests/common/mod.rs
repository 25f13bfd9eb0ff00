//! What several of this crate's integration tests share.

use std::path::Path;

/// The text of the shipped scene `assets/scenes/<scene>.ron` with each `(a, b)` of `edits`
/// replaced (every `a` must occur: an edit that no longer matches fails the test).
pub fn shipped_scene(scene: &str, edits: &[(&str, &str)]) -> String {
    let src =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/scenes/{scene}.ron"));
    let mut text = std::fs::read_to_string(&src).unwrap();
    for (a, b) in edits {
        assert!(text.contains(a), "{scene}: {a}");
        text = text.replace(a, b);
    }
    text
}
