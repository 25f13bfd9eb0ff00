//! The one error type of the scene loader.

/// Why a scene file was rejected: where, which field, the value found and what was expected.
///
/// Displays as `{file}:{line}:{column}: {field} = {value}: expected {expected}`; when the
/// position is unknown (`line == 0`, e.g. the file cannot be read) as
/// `{file}: {field} = {value}: expected {expected}`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneError {
    /// The file, as given to [`crate::load()`] or [`crate::parse`].
    pub file: String,
    /// Line of the offending text, 1-based; 0 when unknown.
    pub line: usize,
    /// Column of the offending text, 1-based, counted in characters; 0 when unknown.
    pub column: usize,
    /// Path of the field, e.g. `tethers[0].length` (`scene` for the file as a whole).
    pub field: String,
    /// The value found, as written in the file where possible.
    pub value: String,
    /// What was expected, in plain words.
    pub expected: String,
}

// Written by hand: thiserror's `#[error]` cannot switch on whether the position is known.
impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let e = self;
        if e.line == 0 {
            write!(f, "{}: ", e.file)?;
        } else {
            write!(f, "{}:{}:{}: ", e.file, e.line, e.column)?;
        }
        write!(
            f,
            "{} = {}: expected {}",
            one_line(&e.field),
            one_line(&e.value),
            one_line(&e.expected)
        )
    }
}

/// The text with every line break and control character escaped (`\n`, `\u{2028}`): a
/// message is one line, whatever a name in the file holds.
fn one_line(s: &str) -> std::borrow::Cow<'_, str> {
    let breaks = |c: char| c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{85}');
    if !s.chars().any(breaks) {
        return s.into();
    }
    s.chars()
        .map(|c| {
            if breaks(c) {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect::<String>()
        .into()
}

impl std::error::Error for SceneError {}
