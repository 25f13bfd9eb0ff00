//! Reading a run directory: `timeseries.csv`, `nodes.csv` (optional), `summary.json` (optional).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use crate::csv::{count_rows, parse_number, read_table_where};
use crate::PlotError;

/// File name of the time series inside a run directory.
pub const TIMESERIES_FILE: &str = "timeseries.csv";
/// File name of the node positions inside a run directory.
pub const NODES_FILE: &str = "nodes.csv";
/// File name of the run summary inside a run directory.
pub const SUMMARY_FILE: &str = "summary.json";

/// Most rows of `timeseries.csv` a [`Run`] keeps: a longer run is read decimated (every k-th
/// row and the last), so that figures of any run fit in memory (100,000 rows of 40 columns:
/// 32 MB).
pub const MAX_SERIES_ROWS: usize = 100_000;
/// Most node positions of `nodes.csv` a [`Run`] keeps (all tethers, all kept instants: 5e6
/// nodes, 160 MB); at most [`MAX_SNAPSHOTS`] instants are kept.
pub const MAX_NODE_POINTS: usize = 5_000_000;
/// Most output instants of `nodes.csv` a [`Run`] keeps (figures draw a handful).
pub const MAX_SNAPSHOTS: usize = 2_000;

/// Every `k`-th of `n` items and the last, with `k` chosen so that at most `max` are kept.
fn stride(n: usize, max: usize) -> usize {
    n.div_ceil(max.max(2) - 1).max(1)
}

/// The tether columns a run is read by (`<tether>.<column>` in `timeseries.csv`): the first of
/// the tether's output columns (`undertow_tether::OUTPUT_COLUMNS`; a test checks they are the
/// same). A column ending in one of them marks its prefix as a tether.
pub const TETHER_COLUMNS: [&str; 11] = [
    "tension_from",
    "tension_to",
    "force_from_x",
    "force_from_y",
    "force_from_z",
    "force_to_x",
    "force_to_y",
    "force_to_z",
    "length",
    "paid_out",
    "length_error",
];

/// One node of a tether at one output instant, as written to `nodes.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Node number: 0 is the `from` mount attachment point, 1..=N the elements, N+1 the `to`
    /// mount (absent for a free end).
    pub index: u32,
    /// Position in the world frame (z up), m.
    pub position: [f64; 3],
    /// `false` for an element coiled on a winch (not part of the hanging tether).
    pub released: bool,
}

/// All nodes of one tether at one output instant, sorted by node number.
#[derive(Debug, Clone, Copy)]
pub struct NodeSnapshot<'a> {
    /// The output instant these positions belong to, s.
    pub t: f64,
    /// The nodes, ascending `index`.
    pub nodes: &'a [Node],
}

/// The node snapshots of one tether, ascending time.
#[derive(Debug, Clone, Default)]
struct NodeTrack {
    times: Vec<f64>,
    frames: Vec<Vec<Node>>,
}

/// Per-tether figures of `summary.json`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TetherSummary {
    /// Largest |length_error| over all accepted steps, dimensionless (fraction of L_r).
    pub max_abs_length_error: Option<f64>,
}

/// The parts of `summary.json` the figures use; the whole document is kept in [`Summary::raw`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Scene name, e.g. `"paper-5.1"`.
    pub scene: Option<String>,
    /// Simulated duration, s.
    pub duration: Option<f64>,
    /// Wall-clock time of the integration only (not parsing or writing), s.
    pub wall_seconds: Option<f64>,
    /// Uniform water current velocity in the world frame (z up), m/s; `None` in vacuum, or when
    /// the field is absent or null.
    pub current_w: Option<[f64; 3]>,
    /// Per-tether summary, by tether name.
    pub tethers: BTreeMap<String, TetherSummary>,
    /// The whole parsed document, for fields this crate does not interpret.
    pub raw: serde_json::Value,
}

/// The outputs of one `undertow run`, loaded into memory.
#[derive(Debug, Clone)]
pub struct Run {
    dir: PathBuf,
    names: Vec<String>,
    /// Column-major: `columns[i]` holds every row of column `names[i]`.
    columns: Vec<Vec<f64>>,
    index: HashMap<String, usize>,
    /// `None` when the run wrote no nodes.csv.
    nodes: Option<HashMap<String, NodeTrack>>,
    summary: Option<Summary>,
}

impl Run {
    /// Loads the run directory `dir`.
    ///
    /// `timeseries.csv` is required and must have a `t` column; `nodes.csv` and `summary.json`
    /// are read when present (a diverged run may lack the summary; a run without
    /// `output.nodes: true` lacks nodes.csv). Unknown columns are kept and may be read with
    /// [`Run::column`]. Empty cells read as NaN and are drawn as gaps.
    pub fn load(dir: &Path) -> Result<Run, PlotError> {
        let ts_path = dir.join(TIMESERIES_FILE);
        let why = "every run writes it; is this a run directory?";
        let n = count_rows(&ts_path, why)?;
        let k = stride(n, MAX_SERIES_ROWS);
        let table = read_table_where(&ts_path, why, |i, _| i % k == 0 || i + 1 == n)?;
        if table.index("t").is_none() {
            return Err(PlotError::MissingColumn {
                file: ts_path,
                column: "t".into(),
            });
        }
        let mut columns = vec![Vec::with_capacity(table.rows.len()); table.header.len()];
        for (line, cells) in &table.rows {
            for (j, cell) in cells.iter().enumerate() {
                columns[j].push(parse_number(&ts_path, *line, &table.header[j], cell)?);
            }
        }
        let index = table
            .header
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        let mut run = Run {
            dir: dir.to_path_buf(),
            names: table.header,
            columns,
            index,
            nodes: None,
            summary: None,
        };
        if run.times().is_empty() {
            return Err(PlotError::Data {
                file: ts_path,
                message: "no data rows after the header".into(),
            });
        }
        let nodes_path = dir.join(NODES_FILE);
        if nodes_path.exists() {
            run.nodes = Some(load_nodes(&nodes_path, run.times())?);
        }
        let summary_path = dir.join(SUMMARY_FILE);
        if summary_path.exists() {
            run.summary = Some(load_summary(&summary_path)?);
        }
        Ok(run)
    }

    /// The directory this run was loaded from.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Header names of `timeseries.csv`, in file order.
    pub fn column_names(&self) -> &[String] {
        &self.names
    }

    /// All rows of one `timeseries.csv` column, or `None` if there is no such column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index.get(name).map(|&i| self.columns[i].as_slice())
    }

    /// Like [`Run::column`], but a missing column is an error naming the file and the column.
    pub fn require(&self, name: &str) -> Result<&[f64], PlotError> {
        self.column(name).ok_or_else(|| PlotError::MissingColumn {
            file: self.dir.join(TIMESERIES_FILE),
            column: name.to_string(),
        })
    }

    /// The output instants (`t` column), s.
    pub fn times(&self) -> &[f64] {
        // `load` guarantees the column exists.
        self.column("t").unwrap_or(&[])
    }

    /// Tether names found in `timeseries.csv` (columns `<tether>.tension_from`, `.length`, ...),
    /// in order of first appearance.
    pub fn tethers(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for name in &self.names {
            if let Some(tether) = TETHER_COLUMNS
                .iter()
                .find_map(|c| name.strip_suffix(c)?.strip_suffix('.'))
                .filter(|t| !t.is_empty() && !t.contains('.'))
            {
                if !out.iter().any(|o| o == tether) {
                    out.push(tether.to_string());
                }
            }
        }
        out
    }

    /// Whether the run wrote `nodes.csv`.
    pub fn has_nodes(&self) -> bool {
        self.nodes.is_some()
    }

    /// Instants at which `nodes.csv` holds positions of `tether`, ascending, s.
    pub fn node_times(&self, tether: &str) -> Option<&[f64]> {
        self.nodes
            .as_ref()?
            .get(tether)
            .map(|track| track.times.as_slice())
    }

    /// The nodes of `tether` at the output instant nearest to `t` (s).
    ///
    /// Errors name nodes.csv when the file is absent or does not mention the tether.
    pub fn nodes_at(&self, tether: &str, t: f64) -> Result<NodeSnapshot<'_>, PlotError> {
        let path = self.dir.join(NODES_FILE);
        let Some(nodes) = &self.nodes else {
            return Err(PlotError::MissingFile {
                path,
                why: "tether shapes need node positions; run the scene with `output.nodes: true`"
                    .into(),
            });
        };
        let track = nodes.get(tether).ok_or_else(|| PlotError::Data {
            file: path.clone(),
            message: format!("no rows for tether `{tether}`"),
        })?;
        if !t.is_finite() {
            return Err(PlotError::InvalidArgument(format!(
                "instant {t} is not a finite time"
            )));
        }
        let i = nearest(&track.times, t).ok_or_else(|| PlotError::Data {
            file: path,
            message: format!("no rows for tether `{tether}`"),
        })?;
        Ok(NodeSnapshot {
            t: track.times[i],
            nodes: &track.frames[i],
        })
    }

    /// The parsed `summary.json`, if the run wrote one.
    pub fn summary(&self) -> Option<&Summary> {
        self.summary.as_ref()
    }

    /// Water current from `summary.json` (world frame, m/s), if any.
    pub fn current(&self) -> Option<[f64; 3]> {
        self.summary.as_ref().and_then(|s| s.current_w)
    }

    /// The seabed under the side view from `summary.json` (`seabed_profile`: (x, z) \[m\] pairs,
    /// world frame, ascending x), if the scene has a seabed; malformed entries are skipped.
    pub fn seabed_profile(&self) -> Option<Vec<(f64, f64)>> {
        let list = self
            .summary
            .as_ref()?
            .raw
            .get("seabed_profile")?
            .as_array()?;
        let pts: Vec<(f64, f64)> = list
            .iter()
            .filter_map(|p| Some((p.get(0)?.as_f64()?, p.get(1)?.as_f64()?)))
            .collect();
        (pts.len() >= 2).then_some(pts)
    }
}

/// Index of the element of the ascending slice `times` nearest to `t`.
pub(crate) fn nearest(times: &[f64], t: f64) -> Option<usize> {
    if times.is_empty() {
        return None;
    }
    let k = times.partition_point(|&x| x < t);
    if k == 0 {
        return Some(0);
    }
    if k == times.len() {
        return Some(times.len() - 1);
    }
    Some(if t - times[k - 1] <= times[k] - t {
        k - 1
    } else {
        k
    })
}

/// Reads nodes.csv, keeping the instants of `times` (the kept rows of timeseries.csv), thinned
/// so that at most [`MAX_SNAPSHOTS`] instants and [`MAX_NODE_POINTS`] nodes are held.
fn load_nodes(path: &Path, times: &[f64]) -> Result<HashMap<String, NodeTrack>, PlotError> {
    let rows = count_rows(path, "node positions")?;
    let per_instant = rows.div_ceil(times.len().max(1)).max(1);
    let snapshots = MAX_SNAPSHOTS.min(MAX_NODE_POINTS / per_instant).max(2);
    let k = stride(times.len(), snapshots);
    let mut kept: Vec<f64> = times
        .iter()
        .enumerate()
        .filter(|(i, _)| i % k == 0 || i + 1 == times.len())
        .map(|(_, t)| *t)
        .collect();
    kept.sort_by(f64::total_cmp);
    let all = k == 1;
    // `t` is the first column of nodes.csv (docs/outputs.md); a file that has it elsewhere is
    // only read whole (k = 1) or refused below for its missing instants
    let table = read_table_where(path, "node positions", |_, cells| {
        if all {
            return true;
        }
        cells
            .first()
            .and_then(|c| c.parse::<f64>().ok())
            .is_some_and(|t| kept.binary_search_by(|x| x.total_cmp(&t)).is_ok())
    })?;
    let col = |name: &str| {
        table.index(name).ok_or_else(|| PlotError::MissingColumn {
            file: path.to_path_buf(),
            column: name.to_string(),
        })
    };
    let (it, itether, inode, ix, iy, iz) = (
        col("t")?,
        col("tether")?,
        col("node")?,
        col("x")?,
        col("y")?,
        col("z")?,
    );
    // Older writers (and the contract's first version) have no `released` column: everything
    // written is then hanging.
    let ireleased = table.index("released");
    let mut rows: HashMap<String, Vec<(f64, Node)>> = HashMap::new();
    for (line, cells) in &table.rows {
        let num = |j: usize| parse_number(path, *line, &table.header[j], &cells[j]);
        let t = num(it)?;
        if !t.is_finite() {
            return Err(PlotError::Parse {
                path: path.to_path_buf(),
                line: *line,
                column: "t".into(),
                message: "time must be a finite number".into(),
            });
        }
        let index: u32 = cells[inode].parse().map_err(|_| PlotError::Parse {
            path: path.to_path_buf(),
            line: *line,
            column: "node".into(),
            message: format!("`{}` is not a node number (0, 1, 2, ...)", cells[inode]),
        })?;
        let released = match ireleased {
            None => true,
            Some(j) => match cells[j].as_str() {
                "1" | "true" => true,
                "0" | "false" => false,
                other => {
                    return Err(PlotError::Parse {
                        path: path.to_path_buf(),
                        line: *line,
                        column: "released".into(),
                        message: format!("`{other}` is not 0 or 1"),
                    })
                }
            },
        };
        let node = Node {
            index,
            position: [num(ix)?, num(iy)?, num(iz)?],
            released,
        };
        rows.entry(cells[itether].clone())
            .or_default()
            .push((t, node));
    }
    let mut out = HashMap::new();
    for (tether, mut list) in rows {
        list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.index.cmp(&b.1.index)));
        let mut track = NodeTrack::default();
        for (t, node) in list {
            // Rows of one instant carry the same printed time, hence the same f64.
            if track.times.last() != Some(&t) {
                track.times.push(t);
                track.frames.push(Vec::new());
            }
            if let Some(frame) = track.frames.last_mut() {
                frame.push(node);
            }
        }
        out.insert(tether, track);
    }
    Ok(out)
}

fn load_summary(path: &Path) -> Result<Summary, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| PlotError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let raw: serde_json::Value = serde_json::from_str(&text).map_err(|e| PlotError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bad = |field: &str, expected: &str| PlotError::Json {
        path: path.to_path_buf(),
        message: format!("field `{field}`: expected {expected}"),
    };
    let obj = raw
        .as_object()
        .ok_or_else(|| bad("(top level)", "an object"))?;
    let opt_f64 = |field: &str| -> Result<Option<f64>, PlotError> {
        match obj.get(field) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(v) => v.as_f64().map(Some).ok_or_else(|| bad(field, "a number")),
        }
    };
    let scene = match obj.get("scene") {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => Some(
            v.as_str()
                .ok_or_else(|| bad("scene", "a string"))?
                .to_string(),
        ),
    };
    let current_w = match obj.get("current_w") {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => {
            let a = v
                .as_array()
                .filter(|a| a.len() == 3)
                .ok_or_else(|| bad("current_w", "[vx, vy, vz] in m/s or null"))?;
            let mut c = [0.0; 3];
            for (k, x) in a.iter().enumerate() {
                c[k] = x
                    .as_f64()
                    .ok_or_else(|| bad("current_w", "[vx, vy, vz] in m/s or null"))?;
            }
            Some(c)
        }
    };
    let mut tethers = BTreeMap::new();
    if let Some(t) = obj.get("tethers").filter(|v| !v.is_null()) {
        let t = t
            .as_object()
            .ok_or_else(|| bad("tethers", "an object keyed by tether name"))?;
        for (name, v) in t {
            let e = v.get("max_abs_length_error").and_then(|x| x.as_f64());
            tethers.insert(
                name.clone(),
                TetherSummary {
                    max_abs_length_error: e,
                },
            );
        }
    }
    Ok(Summary {
        scene,
        duration: opt_f64("duration")?,
        wall_seconds: opt_f64("wall_seconds")?,
        current_w,
        tethers,
        raw,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_picks_the_closer_neighbour_and_clamps_outside() {
        let t = [0.0, 0.1, 0.2, 0.3];
        assert_eq!(nearest(&t, -5.0), Some(0));
        assert_eq!(nearest(&t, 0.04), Some(0));
        assert_eq!(nearest(&t, 0.06), Some(1));
        assert_eq!(nearest(&t, 0.2), Some(2));
        assert_eq!(nearest(&t, 9.0), Some(3));
        assert_eq!(nearest(&[], 1.0), None);
    }

    #[test]
    fn a_run_longer_than_the_bounds_is_read_decimated_with_its_first_and_last_rows() {
        use std::io::Write;
        let dir =
            std::env::temp_dir().join(format!("undertow-plot-decimate-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let n = 2 * MAX_SERIES_ROWS + 7;
        let mut ts =
            std::io::BufWriter::new(std::fs::File::create(dir.join(TIMESERIES_FILE)).unwrap());
        let mut nodes =
            std::io::BufWriter::new(std::fs::File::create(dir.join(NODES_FILE)).unwrap());
        writeln!(ts, "t,c.length").unwrap();
        writeln!(nodes, "t,tether,node,x,y,z,released").unwrap();
        for i in 0..n {
            let t = i as f64 * 1e-3;
            writeln!(ts, "{t},{i}").unwrap();
            for k in 0..3 {
                writeln!(nodes, "{t},c,{k},{k},0,{i},1").unwrap();
            }
        }
        drop((ts, nodes));
        let run = Run::load(&dir).unwrap();
        let t = run.times();
        assert!(t.len() <= MAX_SERIES_ROWS, "{} rows kept", t.len());
        assert_eq!(t[0], 0.0);
        assert_eq!(
            *t.last().unwrap(),
            (n - 1) as f64 * 1e-3,
            "the last row is kept"
        );
        let c = run.column("c.length").unwrap();
        assert_eq!(*c.last().unwrap(), (n - 1) as f64);
        let nt = run.node_times("c").unwrap();
        assert!(nt.len() <= MAX_SNAPSHOTS, "{} instants kept", nt.len());
        let last = run.nodes_at("c", 1e9).unwrap();
        assert_eq!(last.nodes.len(), 3);
        assert_eq!(last.nodes[2].position[2], (n - 1) as f64);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
