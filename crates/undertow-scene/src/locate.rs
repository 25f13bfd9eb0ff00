//! Finding a field in the scene's source text, and the field at a position.
//!
//! ron reports positions for syntax and type errors but not which field they are in, and
//! validation errors have a field path (`tethers[0].length`) but no position. Both directions
//! use one small, error-tolerant scan of the RON text into a tree of `(...)`, `[...]` and
//! `{...}` groups with named fields and positions: it skips `//` and `/* */` comments and
//! string and char literals, so a `(` in a comment or a `length:` in a string is not matched,
//! and it follows nesting, so `length` of a nested struct is not taken for its parent's. It
//! never fails: on broken input it returns the best match it has.

use std::ops::Range;

/// Deeper nesting than this is skipped over (not indexed), so that hostile input cannot
/// overflow the stack. ron itself stops at 128 levels.
const MAX_DEPTH: usize = 256;

thread_local! {
    static SCANNED: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

fn scanned(bytes: usize) {
    SCANNED.with(|c| c.set(c.get().saturating_add(bytes as u64)));
}

/// Bytes of source text this thread's scans (tree scans and line counts) have read so far:
/// the work of placing errors, which tests bound to a multiple of the file's size.
#[doc(hidden)]
pub fn scanned_bytes() -> u64 {
    SCANNED.with(std::cell::Cell::get)
}

/// Where a field path was found in the source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// Line, 1-based.
    pub line: usize,
    /// Column, 1-based, in characters.
    pub column: usize,
    /// Whether the whole path was found; if not, this is its deepest ancestor that was.
    pub exact: bool,
    /// The value's text (whitespace collapsed, at most 60 characters).
    pub text: String,
    /// Whether the value is a single token (a number, string or identifier), not a group.
    pub is_atom: bool,
}

/// Finds the value of the field `path` (e.g. `tethers[0].model.t0`, `points[1].motion`) in
/// `source`. An empty path (or `scene`) is the root value. Single-item wrappers such as
/// `Some(..)`, `Polyline(..)` or `Uniform(..)` are looked through, so `water.density` finds the
/// density inside `Some(Water(..))`. Returns `None` only when the source holds no value at all.
pub fn locate(source: &str, path: &str) -> Option<Location> {
    let tree = Tree::scan(source);
    let root = tree.root.as_ref()?;
    let mut node = root;
    let mut exact = true;
    for step in parse_path(path) {
        match step_into(node, &step) {
            Some(next) => node = next,
            None => {
                exact = false;
                break;
            }
        }
    }
    let (line, column) = line_col(source, node.span.start);
    Some(Location {
        line,
        column,
        exact,
        text: compact(source, node.span.clone()),
        is_atom: matches!(node.kind, Kind::Atom),
    })
}

/// The path of the innermost field or item that contains the position `(line, column)`
/// (1-based, columns in characters) in `source`, in the form [`locate`] takes. Empty when the
/// position is outside the root value.
pub fn path_at(source: &str, line: usize, column: usize) -> String {
    let offset = offset_of(source, line, column);
    let tree = Tree::scan(source);
    let mut path = String::new();
    let Some(mut node) = tree.root.as_ref() else {
        return path;
    };
    while let Kind::Group {
        fields,
        items,
        is_list,
    } = &node.kind
    {
        if let Some(f) = fields
            .iter()
            .find(|f| f.key_start <= offset && offset < f.value.span.end.max(f.key_end + 1))
        {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(&f.key);
            node = &f.value;
            continue;
        }
        let Some(i) = items.iter().position(|n| n.span.contains(&offset)) else {
            break;
        };
        if !fields.is_empty() {
            // A stray value among named fields (e.g. `length: 1.0 2.0`): it belongs to the
            // field written before it, if any.
            if let Some(f) = fields.iter().rev().find(|f| f.key_start < offset) {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(&f.key);
            }
            break;
        }
        let wrapper = !is_list && fields.is_empty() && items.len() == 1;
        if !wrapper {
            path.push_str(&format!("[{i}]"));
        }
        node = &items[i];
    }
    path
}

/// 1-based line and column (in characters) of the byte `offset` in `source`.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let bytes = source.as_bytes();
    let end = offset.min(bytes.len());
    scanned(end);
    let mut line = 1;
    let mut column = 1;
    for &b in &bytes[..end] {
        if b == b'\n' {
            line += 1;
            column = 1;
        } else if b & 0xC0 != 0x80 {
            column += 1;
        }
    }
    (line, column)
}

/// Byte offset of the 1-based `(line, column)` in `source` (clamped to the text).
pub fn offset_of(source: &str, line: usize, column: usize) -> usize {
    let (mut l, mut c) = (1, 1);
    for (i, &b) in source.as_bytes().iter().enumerate() {
        if b & 0xC0 == 0x80 {
            continue;
        }
        if l > line || (l == line && c >= column) {
            return i;
        }
        if b == b'\n' {
            l += 1;
            c = 1;
        } else {
            c += 1;
        }
    }
    source.len()
}

/// The token that starts at byte `offset` (a word, number or string, or one character), for
/// showing what the parser stumbled on; `end of file` past the end.
pub fn token_at(source: &str, offset: usize) -> String {
    let bytes = source.as_bytes();
    let mut start = offset.min(bytes.len());
    while start < bytes.len() && bytes[start].is_ascii_whitespace() {
        start += 1;
    }
    if start >= bytes.len() {
        return "end of file".to_string();
    }
    let mut sc = Scanner::new(bytes);
    sc.i = start;
    let b = bytes[start];
    if b == b'"' {
        sc.skip_string();
    } else if is_word_byte(b) || b == b'-' || b == b'+' {
        sc.i += 1;
        while sc.i < bytes.len() && (is_word_byte(bytes[sc.i]) || bytes[sc.i] == b'.') {
            sc.i += 1;
        }
    } else {
        sc.i += 1;
        while sc.i < bytes.len() && bytes[sc.i] & 0xC0 == 0x80 {
            sc.i += 1;
        }
    }
    let text = compact(source, start..sc.i);
    if text.is_empty() {
        "?".to_string()
    } else {
        format!("`{text}`")
    }
}

/// The first byte at or after `offset` that is not white space or a comment.
pub fn skip_trivia(source: &str, offset: usize) -> usize {
    let mut sc = Scanner::new(source.as_bytes());
    sc.i = offset.min(source.len());
    sc.skip_ws();
    sc.i
}

/// The source text in `range`, whitespace runs collapsed to one space, cut at 60 characters.
fn compact(source: &str, range: Range<usize>) -> String {
    let Some(raw) = source.get(range) else {
        return String::new();
    };
    let words: Vec<&str> = raw.split_whitespace().collect();
    let joined = words.join(" ");
    if joined.chars().count() > 60 {
        let cut: String = joined.chars().take(57).collect();
        format!("{cut}...")
    } else {
        joined
    }
}

enum Step {
    Key(String),
    Index(usize),
}

fn parse_path(path: &str) -> Vec<Step> {
    let mut steps = Vec::new();
    if path == "scene" {
        return steps;
    }
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, mut rest) = match part.find('[') {
            Some(k) => (&part[..k], &part[k..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            steps.push(Step::Key(key.to_string()));
        }
        while let Some(close) = rest.find(']') {
            if let Ok(i) = rest[1..close].parse() {
                steps.push(Step::Index(i));
            }
            rest = &rest[close + 1..];
        }
    }
    steps
}

fn step_into<'t>(mut node: &'t Node, step: &Step) -> Option<&'t Node> {
    loop {
        let Kind::Group {
            fields,
            items,
            is_list,
        } = &node.kind
        else {
            return None;
        };
        let wrapper = !is_list && fields.is_empty() && items.len() == 1;
        match step {
            Step::Key(k) => {
                if let Some(f) = fields.iter().find(|f| &f.key == k) {
                    return Some(&f.value);
                }
                if !wrapper {
                    return None;
                }
                node = &items[0];
            }
            Step::Index(i) => {
                if wrapper && matches!(items[0].kind, Kind::Group { .. }) {
                    node = &items[0];
                    continue;
                }
                return items.get(*i);
            }
        }
    }
}

struct Node {
    span: Range<usize>,
    kind: Kind,
}

enum Kind {
    /// A number, string, char, identifier or stray character.
    Atom,
    /// `(..)`, `Name(..)`, `[..]` or `{..}`: named fields and unnamed items.
    Group {
        fields: Vec<Field>,
        items: Vec<Node>,
        is_list: bool,
    },
}

struct Field {
    key: String,
    key_start: usize,
    key_end: usize,
    value: Node,
}

struct Tree {
    root: Option<Node>,
}

impl Tree {
    fn scan(source: &str) -> Tree {
        scanned(source.len());
        let mut sc = Scanner::new(source.as_bytes());
        // `#![enable(...)]` attributes come before the value.
        loop {
            sc.skip_ws();
            if sc.peek() == Some(b'#') && sc.peek_at(1) == Some(b'!') {
                while let Some(b) = sc.peek() {
                    sc.i += 1;
                    if b == b']' {
                        break;
                    }
                }
            } else {
                break;
            }
        }
        sc.skip_ws();
        if sc.peek().is_none() {
            return Tree { root: None };
        }
        Tree {
            root: Some(sc.value(0, source)),
        }
    }
}

fn is_word_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b >= 0x80
}

struct Scanner<'a> {
    s: &'a [u8],
    i: usize,
}

impl<'a> Scanner<'a> {
    fn new(s: &'a [u8]) -> Self {
        Scanner { s, i: 0 }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn peek_at(&self, k: usize) -> Option<u8> {
        self.s.get(self.i + k).copied()
    }

    fn skip_ws(&mut self) {
        while let Some(b) = self.peek() {
            match b {
                b' ' | b'\t' | b'\n' | b'\r' => self.i += 1,
                b'/' if self.peek_at(1) == Some(b'/') => {
                    while let Some(c) = self.peek() {
                        if c == b'\n' {
                            break;
                        }
                        self.i += 1;
                    }
                }
                b'/' if self.peek_at(1) == Some(b'*') => {
                    // ron's block comments nest.
                    self.i += 2;
                    let mut level = 1;
                    while level > 0 && self.i < self.s.len() {
                        if self.peek() == Some(b'/') && self.peek_at(1) == Some(b'*') {
                            level += 1;
                            self.i += 2;
                        } else if self.peek() == Some(b'*') && self.peek_at(1) == Some(b'/') {
                            level -= 1;
                            self.i += 2;
                        } else {
                            self.i += 1;
                        }
                    }
                }
                _ => break,
            }
        }
    }

    /// At a `"`: skips the string with its escapes.
    fn skip_string(&mut self) {
        self.i += 1;
        while let Some(b) = self.peek() {
            self.i += 1;
            match b {
                b'\\' => self.i += 1,
                b'"' => break,
                _ => {}
            }
        }
        self.i = self.i.min(self.s.len());
    }

    /// At `r"` or `r#..#"`: skips the raw string.
    fn skip_raw_string(&mut self) {
        self.i += 1;
        let mut hashes = 0;
        while self.peek() == Some(b'#') {
            hashes += 1;
            self.i += 1;
        }
        self.i += 1; // the opening quote
        while self.i < self.s.len() {
            if self.s[self.i] == b'"' {
                let closing = (1..=hashes).all(|k| self.peek_at(k) == Some(b'#'));
                if closing {
                    self.i += 1 + hashes;
                    return;
                }
            }
            self.i += 1;
        }
        self.i = self.s.len();
    }

    /// At a `'`: skips a char literal, or just the quote if it does not look like one.
    fn skip_char(&mut self) {
        let start = self.i;
        self.i += 1;
        if self.peek() == Some(b'\\') {
            self.i += 2;
        }
        let limit = (self.i + 12).min(self.s.len());
        while self.i < limit {
            if self.s[self.i] == b'\'' {
                self.i += 1;
                return;
            }
            self.i += 1;
        }
        self.i = start + 1;
    }

    fn word(&mut self) {
        if self.peek() == Some(b'r') && self.peek_at(1) == Some(b'#') {
            self.i += 2;
        }
        while self.peek().is_some_and(is_word_byte) {
            self.i += 1;
        }
    }

    fn is_raw_string_start(&self) -> bool {
        if self.peek() != Some(b'r') {
            return false;
        }
        let mut k = 1;
        while self.peek_at(k) == Some(b'#') {
            k += 1;
        }
        self.peek_at(k) == Some(b'"')
    }

    /// One value. Does not consume a closing bracket, comma or colon (the caller does).
    fn value(&mut self, depth: usize, source: &str) -> Node {
        self.skip_ws();
        let start = self.i;
        let Some(b) = self.peek() else {
            return atom(start, start);
        };
        match b {
            b'(' | b'[' | b'{' => return self.group(start, depth, source),
            b')' | b']' | b'}' | b',' | b':' => return atom(start, start),
            b'"' => self.skip_string(),
            b'\'' => self.skip_char(),
            b'b' if matches!(self.peek_at(1), Some(b'"') | Some(b'\'')) => {
                self.i += 1;
                if self.peek() == Some(b'"') {
                    self.skip_string();
                } else {
                    self.skip_char();
                }
            }
            _ if self.is_raw_string_start() => self.skip_raw_string(),
            b'0'..=b'9' | b'+' | b'-' | b'.' => {
                self.i += 1;
                let mut prev = b;
                while let Some(c) = self.peek() {
                    let exponent_sign = (c == b'+' || c == b'-') && (prev == b'e' || prev == b'E');
                    if is_word_byte(c) || c == b'.' || exponent_sign {
                        self.i += 1;
                        prev = c;
                    } else {
                        break;
                    }
                }
            }
            _ if is_word_byte(b) => {
                self.word();
                let end = self.i;
                self.skip_ws();
                if self.peek() == Some(b'(') {
                    let mut node = self.group(self.i, depth, source);
                    node.span.start = start;
                    return node;
                }
                self.i = end;
                return atom(start, end);
            }
            _ => {
                self.i += 1;
                while self.peek().is_some_and(|c| c & 0xC0 == 0x80) {
                    self.i += 1;
                }
            }
        }
        atom(start, self.i)
    }

    /// At an opening bracket: the group up to and including its closing bracket.
    fn group(&mut self, start: usize, depth: usize, source: &str) -> Node {
        let open = self.s[self.i];
        let close = match open {
            b'(' => b')',
            b'[' => b']',
            _ => b'}',
        };
        if depth >= MAX_DEPTH {
            self.skip_balanced();
            return atom(start, self.i);
        }
        self.i += 1;
        let mut fields = Vec::new();
        let mut items = Vec::new();
        loop {
            self.skip_ws();
            let Some(b) = self.peek() else { break };
            if b == close {
                self.i += 1;
                break;
            }
            match b {
                // A mismatched closer ends this group too; the parent deals with it.
                b')' | b']' | b'}' => break,
                b',' | b':' => {
                    self.i += 1;
                    continue;
                }
                _ => {}
            }
            let before = self.i;
            if close == b')' && is_word_byte(b) && !self.is_raw_string_start() {
                self.word();
                let key_end = self.i;
                self.skip_ws();
                if self.peek() == Some(b':') {
                    self.i += 1;
                    let key = source.get(before..key_end).unwrap_or("").to_string();
                    let key = key.strip_prefix("r#").map(str::to_string).unwrap_or(key);
                    let value = self.value(depth + 1, source);
                    fields.push(Field {
                        key,
                        key_start: before,
                        key_end,
                        value,
                    });
                    continue;
                }
                self.i = before;
            }
            items.push(self.value(depth + 1, source));
            if self.i == before {
                self.i += 1;
            }
        }
        Node {
            span: start..self.i,
            kind: Kind::Group {
                fields,
                items,
                is_list: open != b'(',
            },
        }
    }

    /// At an opening bracket: skips to after the matching closer (or the end), without
    /// recursion.
    fn skip_balanced(&mut self) {
        let mut level = 0usize;
        while let Some(b) = self.peek() {
            match b {
                b'(' | b'[' | b'{' => {
                    level += 1;
                    self.i += 1;
                }
                b')' | b']' | b'}' => {
                    self.i += 1;
                    level = level.saturating_sub(1);
                    if level == 0 {
                        return;
                    }
                }
                b'"' => self.skip_string(),
                b'/' => {
                    let before = self.i;
                    self.skip_ws();
                    if self.i == before {
                        self.i += 1;
                    }
                }
                _ => self.i += 1,
            }
        }
    }
}

fn atom(start: usize, end: usize) -> Node {
    Node {
        span: start..end,
        kind: Kind::Atom,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = r#"// a comment with length: 3 and ( [
Scene(
    name: "x: (", /* block /* nested */ length: 9 */
    tethers: [
        Tether(name: "a", drag: Drag(length: 7.0), length: 1.0),
        Tether(
            name: "b",
            length: 2.5,
            shape: Polyline([(0.0, 0.0, 0.0), (1.0, 2.0, 3.0)]),
            water: Some(Water(density: 1.0)),
        ),
    ],
)
"#;

    #[test]
    fn locate_finds_nested_field_values_not_same_named_inner_fields() {
        let l = locate(SRC, "tethers[0].length").unwrap();
        assert_eq!((l.line, l.column, l.exact), (5, 60, true));
        assert_eq!(l.text, "1.0");
        let l = locate(SRC, "tethers[1].length").unwrap();
        assert_eq!((l.line, l.column, l.text.as_str()), (8, 21, "2.5"));
        let l = locate(SRC, "tethers[0].drag.length").unwrap();
        assert_eq!((l.line, l.column), (5, 46));
    }

    #[test]
    fn locate_looks_through_single_item_wrappers() {
        let l = locate(SRC, "tethers[1].shape[1]").unwrap();
        assert_eq!(
            (l.line, l.column, l.text.as_str()),
            (9, 47, "(1.0, 2.0, 3.0)")
        );
        let l = locate(SRC, "tethers[1].shape[1][2]").unwrap();
        assert_eq!(l.text, "3.0");
        let l = locate(SRC, "tethers[1].water.density").unwrap();
        assert_eq!((l.line, l.column, l.exact), (10, 40, true));
    }

    #[test]
    fn locate_falls_back_to_the_deepest_existing_ancestor() {
        let l = locate(SRC, "tethers[1].winch.max_length").unwrap();
        assert!(!l.exact);
        assert_eq!((l.line, l.column), (6, 9));
        assert!(locate("  // nothing\n", "x").is_none());
    }

    #[test]
    fn path_at_names_the_field_under_a_position() {
        assert_eq!(path_at(SRC, 8, 22), "tethers[1].length");
        assert_eq!(path_at(SRC, 8, 13), "tethers[1].length");
        assert_eq!(path_at(SRC, 9, 48), "tethers[1].shape[1][0]");
        assert_eq!(path_at(SRC, 5, 45), "tethers[0].drag.length");
        assert_eq!(path_at(SRC, 3, 5), "name");
        assert_eq!(path_at(SRC, 1, 5), "");
    }

    #[test]
    fn line_col_and_offset_of_are_inverse_with_multibyte_text() {
        let s = "ab\n\u{e9}\u{e9}x\ny";
        let x = s.find('x').unwrap();
        assert_eq!(line_col(s, x), (2, 3));
        assert_eq!(offset_of(s, 2, 3), x);
        assert_eq!(offset_of(s, 9, 9), s.len());
    }

    #[test]
    fn deep_nesting_does_not_overflow_the_stack() {
        let s = "[".repeat(100_000);
        assert!(locate(&s, "a[0]").is_some());
        assert!(!path_at(&s, 1, 50_000).is_empty());
    }
}
