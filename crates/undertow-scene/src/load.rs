//! Reading a scene file: RON parsing, then validation, with every error placed in the text.

use std::path::Path;

use ron::error::{Error as RonError, SpannedError};

use crate::build::{build_with, Simulation};
use crate::error::SceneError;
use crate::limits::Limits;
use crate::locate::{line_col, locate, offset_of, path_at, skip_trivia, token_at};
use crate::schema::{BathymetrySpec, SceneFile, SeabedSpec};
use crate::validate::{validate_with, Issue};

/// How many problems [`check`] places in the source at most: placing one scans the file, so
/// placing every problem of a file with thousands would take time quadratic in its size.
pub const MAX_REPORTED: usize = 20;

/// Largest scene file read \[bytes\]: the asset scenes are a few kB.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Reads, parses and validates the scene file at `path`. Errors name `path` as given.
pub fn load(path: &Path) -> Result<SceneFile, SceneError> {
    load_with(path, &Limits::default())
}

/// [`load`] with the resources checked against `limits`.
pub fn load_with(path: &Path, limits: &Limits) -> Result<SceneFile, SceneError> {
    let (source, file) = read(path)?;
    let mut scene = parse_unvalidated(&source, &file)?;
    resolve_files(&mut scene, path);
    match check_with(&scene, &source, &file, limits, false)
        .into_iter()
        .next()
    {
        Some(e) => Err(e),
        None => Ok(scene),
    }
}

/// A bathymetry file named relative to the scene is read from the scene's directory.
fn resolve_files(scene: &mut SceneFile, path: &Path) {
    if let Some(SeabedSpec::Bathymetry(BathymetrySpec::MoorDyn { file: f })) = &mut scene.seabed {
        let p = Path::new(f.as_str());
        if p.is_relative() {
            if let Some(dir) = path.parent() {
                *f = dir.join(p).display().to_string();
            }
        }
    }
}

fn read(path: &Path) -> Result<(String, String), SceneError> {
    let file = path.display().to_string();
    let unreadable = |expected: String| SceneError {
        file: file.clone(),
        line: 0,
        column: 0,
        field: "scene".into(),
        value: "(unreadable)".into(),
        expected,
    };
    let size = std::fs::metadata(path)
        .map_err(|e| unreadable(format!("a readable UTF-8 text file ({e})")))?
        .len();
    if size > MAX_FILE_BYTES {
        return Err(SceneError {
            value: format!("{size} bytes"),
            ..unreadable(format!(
                "a scene file of at most {MAX_FILE_BYTES} bytes (is this a scene?)"
            ))
        });
    }
    let source = std::fs::read_to_string(path)
        .map_err(|e| unreadable(format!("a readable UTF-8 text file ({e})")))?;
    Ok((source, file))
}

/// Reads, parses, validates and builds the scene at `path`, checking every resource against
/// `limits` (`nodes`: `nodes.csv` is written even if the scene does not ask for it). Errors of
/// every stage, the build's included, name the file, line, column and field.
pub fn load_simulation(
    path: &Path,
    limits: &Limits,
    nodes: bool,
) -> Result<Simulation, SceneError> {
    let (source, file) = read(path)?;
    let mut scene = parse_unvalidated(&source, &file)?;
    resolve_files(&mut scene, path);
    if let Some(e) = check_with(&scene, &source, &file, limits, nodes)
        .into_iter()
        .next()
    {
        return Err(e);
    }
    build_with(&scene, limits, nodes).map_err(|f| {
        place(
            Issue {
                field: f.field,
                show_source: f.value.is_none(),
                value: f.value.unwrap_or_default(),
                expected: f.expected,
            },
            &source,
            &file,
        )
    })
}

/// Parses and validates a scene from its text; `file_name` is only used in errors.
/// Returns the first problem in the file.
pub fn parse(source: &str, file_name: &str) -> Result<SceneFile, SceneError> {
    parse_with(source, file_name, &Limits::default())
}

/// [`parse`] with the resources checked against `limits`.
pub fn parse_with(source: &str, file_name: &str, limits: &Limits) -> Result<SceneFile, SceneError> {
    let scene = parse_unvalidated(source, file_name)?;
    match check_with(&scene, source, file_name, limits, false)
        .into_iter()
        .next()
    {
        Some(e) => Err(e),
        None => Ok(scene),
    }
}

/// Parses a scene without validating its values (syntax, field names and types only).
pub fn parse_unvalidated(source: &str, file_name: &str) -> Result<SceneFile, SceneError> {
    ron::Options::default()
        .from_str::<SceneFile>(source)
        .map_err(|e| from_ron(&e, source, file_name))
}

/// Validates a parsed scene with the default [`Limits`]; returns the first [`MAX_REPORTED`]
/// problems, each placed in `source` (the text the scene was parsed from), in file order.
/// Empty: the scene is valid.
pub fn check(scene: &SceneFile, source: &str, file_name: &str) -> Vec<SceneError> {
    check_with(scene, source, file_name, &Limits::default(), false)
}

/// [`check`] with the resources checked against `limits`.
pub fn check_with(
    scene: &SceneFile,
    source: &str,
    file_name: &str,
    limits: &Limits,
    nodes: bool,
) -> Vec<SceneError> {
    validate_with(scene, limits, nodes)
        .into_iter()
        .take(MAX_REPORTED)
        .map(|issue| place(issue, source, file_name))
        .collect()
}

/// Gives a validation issue its position in the source.
fn place(issue: Issue, source: &str, file: &str) -> SceneError {
    let loc = locate(source, &issue.field);
    let (line, column) = loc.as_ref().map_or((0, 0), |l| (l.line, l.column));
    let value = match &loc {
        Some(l) if issue.show_source && l.exact && !l.text.is_empty() => l.text.clone(),
        _ => issue.value,
    };
    SceneError {
        file: file.to_string(),
        line,
        column,
        field: issue.field,
        value,
        expected: issue.expected,
    }
}

/// The text of the value at `path`, if it is a single token.
fn located_value(source: &str, path: &str) -> Option<String> {
    locate(source, path)
        .filter(|l| l.exact && l.is_atom && !l.text.is_empty())
        .map(|l| l.text)
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn one_of(names: &[&str]) -> String {
    match names {
        [] => "nothing (no names are allowed here)".to_string(),
        [one] => format!("`{one}`"),
        _ => {
            let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            format!("one of {}", list.join(", "))
        }
    }
}

/// Turns ron's error into a [`SceneError`]: ron gives the position and the problem, the
/// source text gives the field path at that position and the token found there.
fn from_ron(e: &SpannedError, source: &str, file: &str) -> SceneError {
    // ron's span runs from where it started reading the offending item to where it stopped.
    // It may start on the white space before the item: point at the item itself.
    let start = offset_of(source, e.span.start.line, e.span.start.col);
    let end = offset_of(source, e.span.end.line, e.span.end.col);
    let start = match skip_trivia(source, start) {
        s if end > start => s.min(end),
        s => s,
    };
    let at = |offset: usize| line_col(source, offset);
    let path = {
        let (line, column) = at(start);
        path_at(source, line, column)
    };
    let (mut line, mut column) = at(start);
    let mut field = if path.is_empty() {
        "scene".to_string()
    } else {
        path.clone()
    };
    let mut value = token_at(source, start);
    let expected = match &e.code {
        RonError::NoSuchStructField {
            expected,
            found,
            outer,
        } => {
            field = if path.ends_with(found.as_str()) {
                path.clone()
            } else {
                join(&path, found)
            };
            value = unknown_field_value(source, start, found);
            let owner = outer
                .as_deref()
                .map(|o| format!(" of {o}"))
                .unwrap_or_default();
            format!("a known field{owner}: {}", one_of(expected))
        }
        RonError::MissingStructField { field: name, outer } => {
            // ron stops at the closing bracket of the struct that lacks the field.
            let parent = path_at(source, e.span.end.line, e.span.end.col);
            field = join(&parent, name);
            (line, column) = at(end);
            value = "(missing)".to_string();
            let owner = outer
                .as_deref()
                .map(|o| format!(" of {o}"))
                .unwrap_or_default();
            format!("the required field `{name}`{owner} to be given")
        }
        RonError::DuplicateStructField { field: name, .. } => {
            field = if path.ends_with(name) {
                path.clone()
            } else {
                join(&path, name)
            };
            value = "(given twice)".to_string();
            format!("`{name}` only once")
        }
        RonError::NoSuchEnumVariant {
            expected,
            found,
            outer,
        } => {
            value = format!("`{found}`");
            let owner = outer
                .as_deref()
                .map(|o| format!(" of {o}"))
                .unwrap_or_default();
            format!("a variant{owner}: {}", one_of(expected))
        }
        RonError::InvalidValueForType { expected, found } => {
            value = found.clone();
            expected.clone()
        }
        RonError::ExpectedDifferentStructName { expected, found } => {
            value = format!("`{found}(...)`");
            format!("`{expected}(...)` here")
        }
        RonError::ExpectedDifferentLength { expected, found } => {
            value = format!("{found} items");
            if expected == "an array of length 3" {
                "a 3-vector (x, y, z)".to_string()
            } else {
                expected.clone()
            }
        }
        RonError::Eof => {
            value = "end of file".to_string();
            "more text: the file ends inside a value (an unclosed bracket?)".to_string()
        }
        RonError::TrailingCharacters => {
            "the end of the file after the `Scene(...)` value".to_string()
        }
        RonError::ExpectedComma => "a comma `,` before the next item".to_string(),
        RonError::ExpectedFloat => "a number".to_string(),
        RonError::ExpectedInteger => "a whole number".to_string(),
        RonError::IntegerOutOfBounds => {
            value = located_value(source, &path).unwrap_or(value);
            "a whole number in range (counts cannot be negative)".to_string()
        }
        RonError::ExpectedOption => {
            value = located_value(source, &path).unwrap_or(value);
            "`Some(value)` or `None` (an optional field)".to_string()
        }
        RonError::ExpectedBoolean => "`true` or `false`".to_string(),
        RonError::ExpectedString => "a string in double quotes".to_string(),
        RonError::ExpectedStructLikeEnd | RonError::ExpectedOptionEnd => {
            "a closing `)` (a missing comma, or an extra value?)".to_string()
        }
        RonError::ExpectedArrayEnd => "a closing `]` (a missing comma?)".to_string(),
        RonError::Message(m) => m.clone(),
        other => {
            // ron's wording is already "Expected ...": keep it, in lower case, as the
            // "expected" part.
            let text = other.to_string();
            match text.strip_prefix("Expected ") {
                Some(rest) => rest.to_string(),
                None => format!("valid RON here ({text})"),
            }
        }
    };
    SceneError {
        file: file.to_string(),
        line,
        column,
        field,
        value,
        expected,
    }
}

/// The value written after an unknown field's name (`found: value`), or a placeholder when the
/// text there is not `name:` (ron may point elsewhere).
fn unknown_field_value(source: &str, start: usize, found: &str) -> String {
    let rest = &source[start.min(source.len())..];
    let Some(after) = rest.strip_prefix(found) else {
        return format!("(unknown field `{found}`)");
    };
    let after = after.trim_start();
    match after.strip_prefix(':') {
        Some(v) => {
            let offset = source.len() - v.len();
            token_at(source, skip_trivia(source, offset))
        }
        None => format!("(unknown field `{found}`)"),
    }
}
