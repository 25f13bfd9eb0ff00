//! Views of a run of the two-link complex: the figure set a scene names, the replay page (self
//! contained, the run embedded) and the animation, through the `undertow` program.

use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_undertow");

/// The two-link scene cut to `duration` [s] with the figure set `figures`, run into a fresh
/// directory.
fn two_link_run(name: &str, duration: &str, figures: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("undertow-views-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scene = std::fs::read_to_string(root.join("assets/scenes/vessel_cage_rov.ron"))
        .unwrap()
        .replace("duration: 60.0", &format!("duration: {duration}"))
        .replace("figures: Complex", &format!("figures: {figures}"));
    let file = d.join("scene.ron");
    std::fs::write(&file, scene).unwrap();
    let out = d.join("run");
    let r = Command::new(BIN)
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    out
}

/// Width and height of a PNG from its IHDR chunk.
fn png_size(path: &PathBuf) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn complex_figure_set_draws_every_view_named_by_what_it_shows() {
    let out = two_link_run("complex", "5.0", "Complex");
    let mut sizes = Vec::new();
    for name in undertow::plot::COMPLEX_FILES {
        let (w, h) = png_size(&out.join(name));
        sizes.push(format!("{name} {w}x{h}"));
        assert_eq!(w, 1600, "{name}");
        assert!(h >= 1000, "{name}");
    }
    eprintln!("{}", sizes.join(", "));
    // no paper figure for a scene that does not ask for them
    assert!(!out.join("fig5a_shapes.png").exists());
}

#[test]
fn paper_figure_set_keeps_the_papers_names() {
    let out = two_link_run("paper", "2.0", "Paper(figure: 6, bound: Some(0.0007))");
    for name in [
        "fig6a_shapes.png",
        "fig6b_lengths.png",
        "fig6c_root_force.png",
        "fig6d_fast_force.png",
        "excursion_fig6a_shapes.png",
    ] {
        assert_eq!(png_size(&out.join(name)), (1600, 1000), "{name}");
    }
    assert!(!out.join("complex_side.png").exists());
}

#[test]
fn replay_page_is_self_contained_with_the_run_embedded() {
    let out = two_link_run("replay", "3.0", "None");
    let r = Command::new(BIN).arg("view").arg(&out).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let page = std::fs::read_to_string(out.join("replay.html")).unwrap();
    // nothing fetched: no address, no external script, style sheet or image
    for needle in ["http:", "https:", "src=", "<link", "url(", "import "] {
        assert!(!page.contains(needle), "the page holds `{needle}`");
    }
    assert!(!page.contains("/*UNDERTOW_DATA*/null"), "no data embedded");
    // the ROV's last position, as timeseries.csv prints it, is in the embedded data
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = ts.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let last: Vec<&str> = lines.last().unwrap().split(',').collect();
    for col in ["rov.x", "rov.z", "cage.z", "lift.tension_from"] {
        let i = header.iter().position(|h| *h == col).unwrap();
        assert!(page.contains(last[i]), "{col} = {} not embedded", last[i]);
    }
    eprintln!(
        "{} ({} bytes)",
        String::from_utf8_lossy(&r.stdout).trim(),
        page.len()
    );
}

#[test]
fn animation_is_a_gif_of_the_asked_number_of_frames() {
    let out = two_link_run("gif", "2.0", "None");
    let r = Command::new(BIN)
        .args([
            "animate".as_ref(),
            out.as_os_str(),
            "--frames".as_ref(),
            "3".as_ref(),
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let gif = std::fs::read(out.join("complex.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    let stdout = String::from_utf8_lossy(&r.stdout);
    eprintln!("{} ({} bytes)", stdout.trim(), gif.len());
    // 21 rows in at most 3 frames: rows 0, 10 and 20
    assert!(stdout.contains("(3 frames, every 10 rows"), "{stdout}");
}

#[test]
fn seabed_profile_of_a_sloped_seabed_is_the_plane_under_the_complex() {
    let d = std::env::temp_dir().join(format!("undertow-views-{}-seabed", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // through the anchor (x = 90 m, z = -100 m) and below the initial polyline everywhere
    let (depth, slope_x) = (104.5, 0.05);
    let scene = std::fs::read_to_string(root.join("assets/scenes/seabed_touchdown.ron"))
        .unwrap()
        .replace("duration: 120.0", "duration: 1.0")
        .replace(
            "seabed: Some(Flat(depth: 100.0))",
            &format!("seabed: Some(Plane(depth: {depth}, slope_x: {slope_x}, slope_y: 0.0))"),
        );
    assert!(scene.contains("Plane("), "the asset's seabed line moved");
    let file = d.join("scene.ron");
    std::fs::write(&file, scene).unwrap();
    let out = d.join("run");
    let r = Command::new(BIN)
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let profile = summary["seabed_profile"]
        .as_array()
        .expect("a seabed profile");
    assert!(profile.len() > 100);
    let mut worst = 0.0_f64;
    let mut last_x = f64::NEG_INFINITY;
    for p in profile {
        let (x, z) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        assert!(x > last_x, "ascending x");
        last_x = x;
        worst = worst.max((z - (-depth + slope_x * x)).abs());
    }
    eprintln!(
        "seabed profile: {} points, worst |z - plane| {worst:e} m",
        profile.len()
    );
    assert!(worst < 1e-12);
    let (w, _) = png_size(&out.join("complex_side.png"));
    assert_eq!(w, 1600);
}
