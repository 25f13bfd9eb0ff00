//! `sweep.csv`: one row per case (case number, parameters, metrics, status, cost, message),
//! appended as cases finish, read back to resume, joined across shards.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};

/// The table's file name in a sweep directory.
pub const TABLE: &str = "sweep.csv";
/// The sweep's description in a sweep directory.
pub const META: &str = "sweep.json";

/// Columns after the parameters and metrics, in order.
pub const TAIL: [&str; 4] = ["status", "rhs_evals", "cpu_seconds", "message"];

/// The column that differs between two runs of the same case: CPU time.
pub const TIMING: &str = "cpu_seconds";

/// What a sweep directory holds besides its table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// The scene file, as given.
    pub scene: String,
    /// The sweep file, as given.
    pub grid: String,
    /// Cases in the whole sweep (all shards).
    pub cases_total: usize,
    /// This directory's shard: (index from 0, count).
    pub shard: (usize, usize),
    /// The table's header.
    pub header: Vec<String>,
}

impl Meta {
    /// Reads `DIR/sweep.json`.
    pub fn load(dir: &Path) -> Result<Meta> {
        let p = dir.join(META);
        let text = fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        serde_json::from_str(&text).with_context(|| format!("reading {}", p.display()))
    }

    /// Writes `DIR/sweep.json`.
    pub fn save(&self, dir: &Path) -> Result<()> {
        let p = dir.join(META);
        fs::write(&p, serde_json::to_string_pretty(self)? + "\n")
            .with_context(|| format!("writing {}", p.display()))
    }
}

/// One CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180); a line break
/// inside a message becomes a space, so that a row is one line.
fn field(s: &str) -> String {
    let s = s.replace(['\n', '\r'], " ");
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// A row as one line of CSV, with its line break.
pub fn line(fields: &[String]) -> String {
    let mut s = fields
        .iter()
        .map(|f| field(f))
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    s
}

/// Splits one CSV line (without its line break) into fields; `None` if a quote is not closed.
fn split(line: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (false, '"') => quoted = true,
            (false, ',') => out.push(std::mem::take(&mut cur)),
            (_, c) => cur.push(c),
        }
    }
    if quoted {
        return None;
    }
    out.push(cur);
    Some(out)
}

/// A sweep table: its header and its rows by case number.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names; the first is `case`.
    pub header: Vec<String>,
    /// Rows by case number, each with every column (the first is the case number).
    pub rows: BTreeMap<usize, Vec<String>>,
}

impl Table {
    /// An empty table.
    pub fn new(header: Vec<String>) -> Self {
        Self {
            header,
            rows: BTreeMap::new(),
        }
    }

    /// Reads `path`; a last line cut short (a run killed while writing it) is left out, as is a
    /// row with the wrong number of fields.
    pub fn load(path: &Path) -> Result<Table> {
        let text =
            fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut lines = text.split_inclusive('\n').filter(|l| l.ends_with('\n'));
        let header = lines
            .next()
            .and_then(|l| split(l.trim_end_matches(['\n', '\r'])))
            .ok_or_else(|| anyhow!("{}: no header line", path.display()))?;
        let mut table = Table::new(header);
        for l in lines {
            let Some(f) = split(l.trim_end_matches(['\n', '\r'])) else {
                continue;
            };
            if f.len() != table.header.len() {
                continue;
            }
            if let Ok(id) = f[0].parse() {
                table.rows.insert(id, f);
            }
        }
        Ok(table)
    }

    /// Writes the whole table, rows in case order, through a temporary file so that a reader
    /// never sees half of it.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut text = line(&self.header);
        for r in self.rows.values() {
            text.push_str(&line(r));
        }
        let tmp = path.with_extension("csv.tmp");
        fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
        fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
    }

    /// The value of column `name` in every row, in case order.
    pub fn column(&self, name: &str) -> Option<Vec<&str>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.values().map(|r| r[i].as_str()).collect())
    }

    /// The table without its timing column (what two runs of the same sweep agree on).
    pub fn without_timing(&self) -> Table {
        let keep: Vec<usize> = (0..self.header.len())
            .filter(|&i| self.header[i] != TIMING)
            .collect();
        let pick = |r: &Vec<String>| keep.iter().map(|&i| r[i].clone()).collect::<Vec<_>>();
        Table {
            header: pick(&self.header),
            rows: self.rows.iter().map(|(k, r)| (*k, pick(r))).collect(),
        }
    }
}

/// Appends rows to a table file as cases finish, one whole line per write, flushed at once.
#[derive(Debug)]
pub struct Appender {
    file: fs::File,
}

impl Appender {
    /// Opens `path` to append.
    pub fn open(path: &Path) -> Result<Self> {
        let file = fs::OpenOptions::new()
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(Self { file })
    }

    /// Appends one row.
    pub fn push(&mut self, row: &[String]) -> std::io::Result<()> {
        self.file.write_all(line(row).as_bytes())?;
        self.file.flush()
    }
}

/// What [`merge`] found.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The merged table's file.
    pub path: PathBuf,
    /// Rows in it.
    pub rows: usize,
    /// Cases of the sweep missing from every shard.
    pub missing: Vec<usize>,
}

/// Joins the tables of `dirs` (shards of one sweep) into `out/sweep.csv` in case order. The
/// shards must have the same header and sweep size; a case in two shards must have the same
/// parameters there.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged> {
    let first = dirs
        .first()
        .ok_or_else(|| anyhow!("no sweep directory to merge"))?;
    let meta = Meta::load(first)?;
    let mut table = Table::new(meta.header.clone());
    let params = meta.header.len() - 1 - TAIL.len();
    for d in dirs {
        let m = Meta::load(d)?;
        if m.header != meta.header || m.cases_total != meta.cases_total {
            bail!(
                "{} is not a shard of the same sweep as {} (header or case count differ)",
                d.display(),
                first.display()
            );
        }
        let t = Table::load(&d.join(TABLE))?;
        for (id, row) in t.rows {
            if let Some(old) = table.rows.get(&id) {
                if old[..=params] != row[..=params] {
                    bail!("case {id} differs between shards ({})", d.display());
                }
            }
            table.rows.insert(id, row);
        }
    }
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let path = out.join(TABLE);
    table.save(&path)?;
    Meta {
        shard: (0, 1),
        ..meta.clone()
    }
    .save(out)?;
    let missing = (0..meta.cases_total)
        .filter(|id| !table.rows.contains_key(id))
        .collect();
    Ok(Merged {
        path,
        rows: table.rows.len(),
        missing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_with_commas_and_quotes_reads_back_as_written() {
        let row: Vec<String> = ["3", r#"tethers["a"].k"#, "x, y", "plain"]
            .map(String::from)
            .to_vec();
        let l = line(&row);
        assert_eq!(split(l.trim_end()).unwrap(), row);
    }

    #[test]
    fn a_row_cut_short_is_left_out() {
        let dir = std::env::temp_dir().join(format!("undertow-sweep-cut-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join(TABLE);
        fs::write(&p, "case,a\n0,1\n1,2\n2,\"unclosed").unwrap();
        let t = Table::load(&p).unwrap();
        assert_eq!(t.rows.keys().copied().collect::<Vec<_>>(), vec![0, 1]);
        fs::remove_dir_all(&dir).unwrap();
    }
}
