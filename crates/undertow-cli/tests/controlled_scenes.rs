//! `undertow run` of the scenes with controllers: every row carries the controllers' columns
//! after the scene's, at every output instant, and the commands are the controllers'.

use std::path::Path;
use undertow_cli::runner::{load_simulation, run_simulation};

fn run(scene: &str, columns: &[&str]) -> (Vec<String>, Vec<Vec<f64>>, serde_json::Value) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes")
        .join(scene);
    let mut sim = load_simulation(&path).unwrap();
    let rows_expected = sim.span.outputs.len();
    let out = std::env::temp_dir().join(format!("undertow-cli-{}-{scene}", std::process::id()));
    let report = run_simulation(&mut sim, &out, false).unwrap();
    assert!(report.diverged.is_none(), "{:?}", report.diverged);
    let text = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), rows_expected, "{scene}");
    for c in columns {
        assert!(header.iter().any(|h| h == c), "{scene}: no column {c}");
    }
    // the scene's summaries still come from the scene (the graph was given back)
    assert!(report.summary["tethers"]
        .as_object()
        .is_some_and(|t| !t.is_empty()));
    (header, rows, report.summary)
}

#[test]
fn scenes_with_controllers_run_and_write_the_controllers_columns() {
    let (h, rows, _) = run("heave_compensation.ron", &["ahc.rate", "ahc.mount_speed"]);
    let rate = h.iter().position(|c| c == "ahc.rate").unwrap();
    assert!(rows.iter().any(|r| r[rate].abs() > 0.1));
    run(
        "rov_station_keeping.ron",
        &["dp.X", "dp.Y", "dp.Z", "dp.N", "dp.saturated"],
    );
    let (_, _, summary) = run("two_link_dp.ron", &["vessel_dp.X", "rov_dp.saturated"]);
    // summary.json lists the controllers: name, kind, period, the ids they write and read
    let c = summary["controllers"]
        .as_array()
        .expect("a controllers list");
    assert_eq!(c.len(), 2);
    assert_eq!(c[0]["name"], "vessel_dp");
    assert_eq!(c[0]["kind"], "StationKeeping");
    assert_eq!(c[0]["period"], 1.0);
    assert_eq!(c[0]["inputs"], serde_json::json!(["vessel.force"]));
    assert_eq!(
        c[0]["sensors"],
        serde_json::json!(["vessel.pose", "vessel.velocity"])
    );
    assert_eq!(c[1]["name"], "rov_dp");
    assert_eq!(c[1]["period"], 0.1);
}
