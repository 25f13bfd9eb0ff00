//! A minimal CSV reader for the run directory's files.
//!
//! The run files are machine-written (no embedded commas, no multi-line cells), so a full CSV
//! implementation would only add a dependency. Cells may be wrapped in double quotes, which are
//! stripped; surrounding whitespace is ignored.

use std::path::Path;

use crate::PlotError;

/// A parsed CSV file: header names and the raw cells of each data row, with their line numbers.
pub(crate) struct Table {
    pub header: Vec<String>,
    /// (1-based line number, cells) for every non-empty data line.
    pub rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Index of a header name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

fn split_line(line: &str) -> Vec<String> {
    line.split(',')
        .map(|c| {
            let c = c.trim();
            let c = c
                .strip_prefix('"')
                .and_then(|c| c.strip_suffix('"'))
                .unwrap_or(c);
            c.to_string()
        })
        .collect()
}

fn open(path: &Path, why_needed: &str) -> Result<std::io::BufReader<std::fs::File>, PlotError> {
    std::fs::File::open(path)
        .map(|f| std::io::BufReader::with_capacity(1 << 16, f))
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                PlotError::MissingFile {
                    path: path.to_path_buf(),
                    why: why_needed.to_string(),
                }
            } else {
                PlotError::Io {
                    path: path.to_path_buf(),
                    source: e,
                }
            }
        })
}

/// Data lines of a CSV file (non-empty lines after the header), counted without keeping them.
pub(crate) fn count_rows(path: &Path, why_needed: &str) -> Result<usize, PlotError> {
    use std::io::BufRead;
    let mut r = open(path, why_needed)?;
    let mut line = Vec::new();
    let mut n = 0usize;
    loop {
        line.clear();
        let read = r.read_until(b'\n', &mut line).map_err(|e| PlotError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        if read == 0 {
            break;
        }
        if !line.iter().all(u8::is_ascii_whitespace) {
            n += 1;
        }
    }
    Ok(n.saturating_sub(1))
}

/// Reads and splits a CSV file, keeping only the data rows `keep(k, cells)` accepts (`k`: the row's number
/// among the data rows, from 0); every data row must have as many cells as the header. Read line
/// by line: memory holds the kept rows only.
pub(crate) fn read_table_where(
    path: &Path,
    why_needed: &str,
    mut keep: impl FnMut(usize, &[String]) -> bool,
) -> Result<Table, PlotError> {
    use std::io::BufRead;
    let reader = open(path, why_needed)?;
    let mut lines = reader
        .lines()
        .enumerate()
        .map(|(i, l)| {
            l.map(|l| (i + 1, l.trim_end_matches('\r').to_string()))
                .map_err(|e| PlotError::Io {
                    path: path.to_path_buf(),
                    source: e,
                })
        })
        .filter(|r| r.as_ref().map_or(true, |(_, l)| !l.trim().is_empty()));
    let Some((header_line, header)) = lines.next().transpose()? else {
        return Err(PlotError::Parse {
            path: path.to_path_buf(),
            line: 1,
            column: String::new(),
            message: "empty file: expected a header row".into(),
        });
    };
    let header = split_line(&header);
    for (i, h) in header.iter().enumerate() {
        if h.is_empty() {
            return Err(PlotError::Parse {
                path: path.to_path_buf(),
                line: header_line,
                column: String::new(),
                message: format!("header cell {} is empty", i + 1),
            });
        }
        // A duplicated name would make `column(name)` ambiguous.
        if header[..i].contains(h) {
            return Err(PlotError::Parse {
                path: path.to_path_buf(),
                line: header_line,
                column: h.clone(),
                message: "column name appears twice in the header".into(),
            });
        }
    }
    let mut rows = Vec::new();
    for (k, item) in lines.enumerate() {
        let (n, line) = item?;
        let cells = split_line(&line);
        if cells.len() != header.len() {
            return Err(PlotError::Parse {
                path: path.to_path_buf(),
                line: n,
                column: String::new(),
                message: format!(
                    "{} cells, but the header has {} columns",
                    cells.len(),
                    header.len()
                ),
            });
        }
        if keep(k, &cells) {
            rows.push((n, cells));
        }
    }
    Ok(Table { header, rows })
}

/// Parses one numeric cell; an empty cell is a missing value (NaN), which figures leave as a gap.
pub(crate) fn parse_number(
    path: &Path,
    line: usize,
    column: &str,
    cell: &str,
) -> Result<f64, PlotError> {
    if cell.is_empty() {
        return Ok(f64::NAN);
    }
    cell.parse::<f64>().map_err(|_| PlotError::Parse {
        path: path.to_path_buf(),
        line,
        column: column.to_string(),
        message: format!("`{cell}` is not a number"),
    })
}
