//! Bad scene files are rejected with the right field path, line and column.
//!
//! Each case edits the contract file `assets/scenes/spec_paper_5_1.ron` in one place; the
//! positions asserted here were counted by hand in that file (e.g. line 36 is
//! `            length: 100.0,`, whose value starts in column 21).

use undertow_scene::{parse, SceneError};

const SPEC: &str = include_str!("../../../assets/scenes/spec_paper_5_1.ron");

/// The error from the spec file with `from` replaced (once) by `to`.
fn error_after(from: &str, to: &str) -> SceneError {
    assert!(
        SPEC.contains(from),
        "the spec file no longer contains {from:?}"
    );
    let source = SPEC.replacen(from, to, 1);
    match parse(&source, "case.ron") {
        Ok(_) => panic!("replacing {from:?} by {to:?} should be rejected"),
        Err(e) => e,
    }
}

fn assert_at(e: &SceneError, field: &str, line: usize, column: usize) {
    assert_eq!(
        (e.field.as_str(), e.line, e.column),
        (field, line, column),
        "wrong place in: {e}"
    );
    assert_eq!(e.file, "case.ron");
}

#[test]
fn unknown_field_is_placed_at_its_name_and_lists_the_known_fields() {
    let e = error_after("length: 100.0", "lenght: 100.0");
    assert_at(&e, "tethers[0].lenght", 36, 13);
    for known in [
        "`name`",
        "`length`",
        "`elements`",
        "`initial_shape`",
        "`winch`",
    ] {
        assert!(e.expected.contains(known), "{known} missing from: {e}");
    }
}

#[test]
fn missing_field_is_placed_at_the_end_of_its_struct() {
    let e = error_after("            diameter: 0.01,\n", "");
    // The Tether's closing `)` moved up from line 50 to line 49.
    assert_at(&e, "tethers[0].diameter", 49, 9);
    assert_eq!(e.value, "(missing)");
    assert!(e.expected.contains("`diameter`"), "{e}");
}

#[test]
fn negative_length_is_placed_at_its_value() {
    let e = error_after("length: 100.0", "length: -5.0");
    assert_at(&e, "tethers[0].length", 36, 21);
    assert_eq!(e.value, "-5.0");
    assert!(e.expected.contains("> 0"), "{e}");
}

#[test]
fn zero_elements_is_rejected() {
    let e = error_after("elements: 101", "elements: 0");
    assert_at(&e, "tethers[0].elements", 37, 23);
    assert_eq!(e.value, "0");
    assert!(e.expected.contains("at least 1"), "{e}");
}

#[test]
fn negative_elements_is_a_range_error_on_the_field() {
    let e = error_after("elements: 101", "elements: -3");
    assert_eq!((e.field.as_str(), e.line), ("tethers[0].elements", 37));
    assert_eq!(e.value, "-3");
}

#[test]
fn mount_naming_nothing_lists_the_points() {
    let e = error_after("to: Mount(at: \"fast\")", "to: Mount(at: \"nowhere\")");
    assert_at(&e, "tethers[0].to.at", 35, 27);
    assert_eq!(e.value, "\"nowhere\"");
    assert!(e.expected.contains("\"root\", \"fast\""), "{e}");
}

#[test]
fn non_increasing_segment_time_is_placed_at_the_later_segment() {
    let e = error_after("(until: 35.0", "(until: 5.0");
    assert_at(&e, "points[1].motion.segments[1].until", 23, 29);
    assert_eq!(e.value, "5.0");
    assert!(e.expected.contains("10.0 s"), "{e}");
}

#[test]
fn equal_segment_times_are_not_increasing() {
    let e = error_after("(until: 45.0", "(until: 35.0");
    assert_at(&e, "points[1].motion.segments[2].until", 24, 29);
}

#[test]
fn winch_paying_out_more_than_the_tether_has_is_rejected() {
    // Pays out 0.5 m/s for 25 s from 100 m: 112.5 m, more than the tether's 100 m (all of it
    // released at the start), whatever the drum could hold.
    let e = error_after(
        "winch: None,",
        "winch: Some(Winch(at: From, segments: [(from: 45.0, until: 70.0, rate: 0.5)], \
         max_length: Some(105.0))),",
    );
    assert_at(&e, "tethers[0].winch.segments[0].rate", 47, 84);
    assert!(e.expected.contains("the tether's length 100.0 m"), "{e}");
    assert!(e.expected.contains("max_length 105.0 m"), "{e}");
    assert!(e.expected.contains("112.5 m"), "{e}");
}

#[test]
fn a_coil_floor_of_a_whole_link_or_below_zero_is_rejected_at_the_field() {
    for bad in ["1.0", "-0.1"] {
        let e = error_after(
            "winch: None,",
            &format!(
                "winch: Some(Winch(at: From, segments: [(from: 45.0, until: 46.0, rate: -0.5)], \
                 coil_floor: Some({bad}))),"
            ),
        );
        assert_eq!(e.field, "tethers[0].winch.coil_floor", "{e}");
        assert!(e.expected.contains("fraction of a link"), "{e}");
    }
    let source = SPEC.replacen(
        "winch: None,",
        "winch: Some(Winch(at: From, segments: [(from: 45.0, until: 46.0, rate: -0.5)], \
         coil_floor: Some(0.5))),",
        1,
    );
    let scene = parse(&source, "case.ron").expect("a floor of half a link");
    assert_eq!(
        scene.tethers[0].winch.as_ref().unwrap().coil_floor,
        Some(0.5)
    );
}

#[test]
fn winch_drum_limits_are_checked_on_the_rate_limited_schedule() {
    // hauling in at 8 m/s for 1 s would take 8 m, below the 95 m minimum...
    let fast = "winch: Some(Winch(at: From, segments: [(from: 45.0, until: 46.0, rate: -8.0)], \
                min_length: Some(95.0)";
    let e = error_after("winch: None,", &format!("{fast})),"));
    assert!(e.expected.contains("92.0 m"), "{e}");
    // ... but a drum limited to 4 m/s^2 only gets up to 4 m/s: 2 m while it speeds up, 2 m
    // while it slows down after 46 s
    let source = SPEC.replacen(
        "winch: None,",
        &format!("{fast}, max_accel: Some(4.0))),"),
        1,
    );
    let scene = parse(&source, "case.ron").expect("hauling in 4 m stays above 95 m");
    let w = scene.tethers[0].winch.as_ref().unwrap();
    assert_eq!(w.max_accel, Some(4.0));
    // and a long ramped segment still hauls in nearly rate x duration: rejected at 70 s (the
    // ramp-up has cost 0.5^2 / (2 x 0.2) = 0.625 m of the 12.5 m)
    let e = error_after(
        "winch: None,",
        "winch: Some(Winch(at: From, segments: [(from: 45.0, until: 70.0, rate: -0.5)], \
         min_length: Some(90.0), max_accel: Some(0.2))),",
    );
    assert!(
        e.expected.contains("by t = 70.0 s") && e.expected.contains("88.125 m"),
        "{e}"
    );
}

#[test]
fn winch_initial_length_must_be_a_released_part_of_the_tether() {
    let e = error_after(
        "winch: None,",
        "winch: Some(Winch(at: From, segments: [], initial_length: Some(120.0))),",
    );
    assert_eq!(e.field, "tethers[0].winch.initial_length");
    assert!(
        e.expected.contains("at most the tether's length 100.0 m"),
        "{e}"
    );
    // every problem of the file, not only the first (the shape's comes first here)
    let source = SPEC.replacen(
        "winch: None,",
        "winch: Some(Winch(at: From, segments: [], initial_length: Some(20.0), \
         min_length: Some(30.0))),",
        1,
    );
    let scene = undertow_scene::load::parse_unvalidated(&source, "case.ron").unwrap();
    let all = undertow_scene::load::check(&scene, &source, "case.ron");
    assert!(
        all.iter()
            .any(|e| e.field == "tethers[0].winch.initial_length"
                && e.expected.contains("at least min_length 30.0 m")),
        "{all:?}"
    );
    // 40 m released: the triangle's 100 m polyline is long enough, but the released 40 m do
    // not end at the fast end
    let e = error_after(
        "winch: None,",
        "winch: Some(Winch(at: From, segments: [], initial_length: Some(40.0))),",
    );
    assert_eq!(e.field, "tethers[0].initial_shape");
    assert!(e.expected.contains("released length 40.0 m ends at"), "{e}");
}

#[test]
fn free_as_from_is_rejected() {
    let e = error_after("from: Mount(at: \"root\")", "from: Free");
    assert_at(&e, "tethers[0].from", 34, 19);
    assert_eq!(e.value, "Free");
}

#[test]
fn syntax_error_names_the_field_before_it_and_the_token() {
    let e = error_after("length: 100.0,", "length: 100.0 0,");
    assert_at(&e, "tethers[0].length", 36, 27);
    assert_eq!(e.value, "`0`");
    assert!(e.expected.contains("comma"), "{e}");
}

#[test]
fn unknown_variant_lists_the_variants() {
    let e = error_after("regulator: Exact", "regulator: Exakt");
    assert_at(&e, "tethers[0].model.regulator", 42, 37);
    assert!(e.expected.contains("`Exact`, `Axial`"), "{e}");
}

#[test]
fn wrong_struct_name_is_rejected() {
    let e = error_after("Tether(", "Tethr(");
    assert_at(&e, "tethers[0]", 32, 9);
}

#[test]
fn wrong_type_is_rejected_with_what_was_expected() {
    let e = error_after("nodes: false", "nodes: 1");
    assert_at(&e, "output.nodes", 13, 36);
    assert!(e.expected.contains("true"), "{e}");
    let e = error_after("name: \"umbilical\"", "name: 7");
    assert_at(&e, "tethers[0].name", 33, 19);
}

#[test]
fn unclosed_file_is_an_error_not_a_panic() {
    let e = error_after("    ],\n)", "    ],\n");
    assert_eq!(e.field, "scene");
    assert_eq!(e.value, "end of file");
}

#[test]
fn error_displays_file_line_column_field_value_expected() {
    let e = error_after("length: 100.0", "length: -5.0");
    assert_eq!(
        e.to_string(),
        "case.ron:36:21: tethers[0].length = -5.0: expected a number > 0 (full length, m)"
    );
}

#[test]
fn unreadable_file_is_an_error_without_position() {
    let e = undertow_scene::load(std::path::Path::new("/nonexistent/x.ron")).unwrap_err();
    assert_eq!((e.line, e.column), (0, 0));
    assert!(
        e.to_string().starts_with("/nonexistent/x.ron: scene = "),
        "{e}"
    );
}
