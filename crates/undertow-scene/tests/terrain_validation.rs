//! Bad seabed and obstacle geometry is refused with the file, line and field named: a negative
//! radius, a grid with a missing row or a short row, a NaN pose, a mesh with no triangles, a
//! MoorDyn bathymetry file with a node missing.

use undertow_scene::parse;

const SPEC: &str = include_str!("../../../assets/scenes/spec_paper_5_1.ron");

/// The contract scene with `extra` fields added at the end of its root.
fn with(extra: &str) -> String {
    let end = SPEC.rfind(')').expect("the root closes");
    format!("{}    {extra}\n)\n", &SPEC[..end])
}

/// The 1-based line of the last occurrence of `needle` in `text` (in the added fields).
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the scene"));
    text[..at].lines().count() + usize::from(text[..at].ends_with('\n'))
}

fn sphere(radius: &str, position: &str) -> String {
    format!(
        "obstacles: [Obstacle(name: \"rock\",\n        shape: Sphere(radius: {radius}),\n        \
         position: {position})],"
    )
}

#[test]
fn bad_geometry_is_refused_naming_file_line_and_field() {
    let cases: Vec<(String, &str, &str, &str)> = vec![
        (sphere("-1.0", "(0.0, 0.0, -10.0)"), "obstacles[0].shape.radius", "-1.0", "> 0"),
        (sphere("1.0", "(0.0, NaN, -10.0)"), "obstacles[0].position[1]", "NaN", "finite"),
        (
            "obstacles: [Obstacle(name: \"frame\", shape: Mesh(vertices: [(0.0, 0.0, 0.0)],\n        \
             triangles: []), position: (0.0, 0.0, -10.0))],"
                .into(),
            "obstacles[0].shape.triangles",
            "triangles: []",
            "at least one triangle",
        ),
        (
            "seabed: Some(Grid(x: [0.0, 10.0, 20.0], y: [0.0, 10.0],\n        \
             depth: [[100.0, 100.0, 100.0],\n        [100.0, 100.0]])),"
                .into(),
            "seabed.depth[1]",
            "[100.0, 100.0]]",
            "one depth per x tick (3)",
        ),
        (
            "seabed: Some(Grid(x: [0.0, 10.0], y: [0.0, 10.0, 20.0],\n        \
             depth: [[100.0, 100.0], [100.0, 100.0]])),"
                .into(),
            "seabed.depth",
            "depth: [[",
            "one row per y tick (3)",
        ),
        (
            "seabed: Some(Flat(depth: -5.0)),".into(),
            "seabed.depth",
            "depth: -5.0",
            "> 0",
        ),
    ];
    for (extra, field, anchor, expected) in cases {
        let text = with(&extra);
        let e = parse(&text, "case.ron").expect_err(field);
        let line = line_of(&text, anchor);
        println!("{e}");
        assert_eq!(e.file, "case.ron");
        assert_eq!(e.field, field, "{e}");
        assert_eq!(e.line, line, "{e}");
        assert!(e.expected.contains(expected), "{e}");
    }
}

#[test]
fn moordyn_bathymetry_file_is_read_relative_to_the_scene_and_its_errors_name_its_line() {
    let dir = std::env::temp_dir().join(format!("undertow-bathymetry-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.ron");
    std::fs::write(&scene, with("seabed: Some(MoorDyn(file: \"bathy.txt\")),")).unwrap();
    // a good file: read from the scene's directory, whatever the working directory
    std::fs::write(
        dir.join("bathy.txt"),
        "2 2\n-100 100\n-100 100\n-100 -100 60\n100 -100 40\n-100 100 60\n100 100 40\n",
    )
    .unwrap();
    let s = undertow_scene::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    let sim = undertow_scene::build(&s).unwrap_or_else(|e| panic!("{e}"));
    drop(sim);
    // a node missing: the scene's field is named, with the bathymetry file's problem
    std::fs::write(
        dir.join("bathy.txt"),
        "2 2\n-100 100\n-100 100\n-100 -100 60\n100 -100 40\n-100 100 60\n",
    )
    .unwrap();
    let e = undertow_scene::load(&scene).expect_err("a node is missing");
    println!("{e}");
    assert_eq!(e.field, "seabed.file");
    assert!(
        e.line > 0 && e.expected.contains("3 of 4") && e.expected.contains("x = 100, y = 100"),
        "{e}"
    );
    // a row off the ticks: the bathymetry file's line
    std::fs::write(
        dir.join("bathy.txt"),
        "2 2\n-100 100\n-100 100\n-100 -100 60\n50 -100 40\n",
    )
    .unwrap();
    let e = undertow_scene::load(&scene).expect_err("off the ticks");
    println!("{e}");
    assert!(e.expected.contains("bathy.txt:5:"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_seabed_forms_read_into_the_ocean_crates_seabed_and_survive_being_written_back() {
    use undertow_scene::{BathymetrySpec, SceneFile, Seabed, SeabedSpec};
    let plane = parse(
        &with("seabed: Some(Plane(depth: 80.0, slope_x: 0.01, slope_y: -0.02)),"),
        "plane.ron",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        plane.seabed,
        Some(SeabedSpec::Surface(Seabed::Plane {
            depth: 80.0,
            slope_x: 0.01,
            slope_y: -0.02
        }))
    );
    let grid = parse(
        &with("seabed: Some(Grid(x: [0.0, 10.0], y: [0.0, 10.0], depth: [[50.0, 60.0], [70.0, 80.0]])),"),
        "grid.ron",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        grid.seabed,
        Some(SeabedSpec::Bathymetry(BathymetrySpec::Grid {
            x: vec![0.0, 10.0],
            y: vec![0.0, 10.0],
            depth: vec![vec![50.0, 60.0], vec![70.0, 80.0]]
        }))
    );
    for s in [&plane, &grid] {
        // as RON text, and as the sweep's serde tree (JSON), the scene reads back the same
        let text = ron::ser::to_string(s).unwrap();
        assert_eq!(&parse(&text, "written.ron").unwrap(), s, "{text}");
        let tree = serde_json::to_value(s).unwrap();
        assert_eq!(&serde_json::from_value::<SceneFile>(tree).unwrap(), s);
    }
}

#[test]
fn a_misspelt_seabed_form_or_field_is_refused_naming_its_line_and_the_choices() {
    let cases = [
        (
            "seabed: Some(Flatt(depth: 5.0)),",
            "Flatt",
            "seabed",
            "one of `Flat`, `Plane`, `Grid`, `MoorDyn`",
        ),
        (
            "seabed: Some(Flat(dept: 5.0)),",
            "dept",
            "seabed.dept",
            "a known field of Flat: `depth`",
        ),
        (
            "seabed: Some(Grid(xx: [0.0, 1.0], y: [0.0, 1.0], depth: [[1.0, 1.0], [1.0, 1.0]])),",
            "xx",
            "seabed.xx",
            "a known field of Grid: one of `x`, `y`, `depth`",
        ),
        (
            "seabed: Some(MoorDyn(fil: \"b.txt\")),",
            "fil",
            "seabed.fil",
            "a known field of MoorDyn: `file`",
        ),
    ];
    for (extra, anchor, field, expected) in cases {
        let text = with(extra);
        let e = parse(&text, "case.ron").expect_err(field);
        println!("{e}");
        assert_eq!(e.field, field, "{e}");
        assert_eq!(e.line, line_of(&text, anchor), "{e}");
        assert!(e.expected.contains(expected), "{e}");
    }
}
