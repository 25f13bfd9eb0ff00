//! Scene values by path: `tethers["excursion"].length`, `water.current`, `bodies[0].pose.position`.
//!
//! A path is resolved on the scene's serde tree (the parsed file, every field present, defaults
//! filled in), before the scene is validated: the swept scene then goes through the same
//! validation as a scene file. Steps are `.field`, `[index]` and `["name"]` (or `['name']`: the
//! item of a list whose `name` is that). An enum variant is stepped through without naming it
//! (`tethers[0].model.ends.k` reaches the `k` of `Aceam(.., ends: Spring(k: ..))`), as the
//! validator's error paths do; the resolved path is written the same way, with indices, so that
//! a validation error on a swept value is recognised as the sweep's.

use serde_json::Value;

/// One step of a path as written.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
    Name(String),
}

/// A path resolved on a tree: where to write (a JSON pointer through the variants) and its
/// name in the validator's form (`tethers[0].model.ends.k`).
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// JSON pointer of the value in the scene's serde tree.
    pub pointer: String,
    /// The path with names replaced by indices and variants left out.
    pub canonical: String,
}

/// Why a sweep path cannot be read or set; every message starts with the path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// The path is not written as steps `.field`, `[index]`, `["name"]`.
    #[error("sweep path `{path}`: {problem}")]
    Syntax {
        /// The path as written.
        path: String,
        /// What is wrong with it.
        problem: Syntax,
    },
    /// A step of the path is not in the scene.
    #[error("sweep path `{path}`: {at} {problem}")]
    Missing {
        /// The path as written.
        path: String,
        /// Where the step was taken: `the scene` or the path so far (`` `tethers[0]` ``).
        at: String,
        /// What is there instead.
        problem: Missing,
    },
    /// The sweep's value does not fit where the path points.
    #[error("sweep path `{path}` holds {held}, the sweep gives {given}")]
    Mismatch {
        /// The path as written.
        path: String,
        /// What the scene holds there (`a number`, `a whole number`, `a list`...).
        held: &'static str,
        /// What the sweep gives, with its value.
        given: String,
    },
}

/// How a path is written wrongly.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Syntax {
    /// It does not start with a field name.
    #[error("expected a field name at its start (e.g. `water.current`)")]
    NoStart,
    /// A `.` is not followed by a field name (at this byte).
    #[error("expected a field name after `.` at {0}")]
    NoFieldAfterDot(usize),
    /// A `[` is never closed.
    #[error("a `[` without its `]`")]
    Unclosed,
    /// Brackets hold neither an index nor a quoted name.
    #[error("`[{0}]`: expected an index `[0]` or a name `[\"name\"]`")]
    BadIndex(String),
    /// A character that starts no step (at this byte).
    #[error("unexpected `{0}` at {1}: steps are `.field`, `[index]`, `[\"name\"]`")]
    Unexpected(char, usize),
}

/// What the scene holds where a step was taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Missing {
    /// Not a struct: no field to step into.
    #[error("is {kind}, it has no field `{field}`")]
    NotAStruct {
        /// What is there (`a number`...).
        kind: &'static str,
        /// The field asked for.
        field: String,
    },
    /// A struct without that field.
    #[error("has no field `{field}`; close matches: {close}")]
    NoField {
        /// The field asked for.
        field: String,
        /// The struct's fields close to it (all of them when none is).
        close: String,
    },
    /// Not a list: no item to step into.
    #[error("is {0}, not a list")]
    NotAList(&'static str),
    /// A list too short for the index.
    #[error("has {len} items, there is no [{index}]")]
    NoIndex {
        /// The list's length.
        len: usize,
        /// The index asked for.
        index: usize,
    },
    /// A list with no item of that name.
    #[error("has no item named \"{name}\"; close matches: {close}")]
    NoName {
        /// The name asked for.
        name: String,
        /// The items' names close to it (all of them when none is).
        close: String,
    },
    /// The resolved place is gone (the tree changed between resolving and setting).
    #[error("is not there any more")]
    Gone,
}

fn parse(path: &str) -> Result<Vec<Step>, PathError> {
    let bad = |problem: Syntax| PathError::Syntax {
        path: path.to_string(),
        problem,
    };
    let b = path.as_bytes();
    let mut steps = Vec::new();
    let mut i = 0;
    let word = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && (b[*i].is_ascii_alphanumeric() || b[*i] == b'_') {
            *i += 1;
        }
        path[s..*i].to_string()
    };
    let first = word(&mut i);
    if first.is_empty() {
        return Err(bad(Syntax::NoStart));
    }
    steps.push(Step::Key(first));
    while i < b.len() {
        match b[i] {
            b'.' => {
                i += 1;
                let w = word(&mut i);
                if w.is_empty() {
                    return Err(bad(Syntax::NoFieldAfterDot(i)));
                }
                steps.push(Step::Key(w));
            }
            b'[' => {
                i += 1;
                let close = path[i..].find(']').ok_or_else(|| bad(Syntax::Unclosed))?;
                let inner = path[i..i + close].trim();
                i += close + 1;
                let quoted = inner.len() >= 2
                    && ((inner.starts_with('"') && inner.ends_with('"'))
                        || (inner.starts_with('\'') && inner.ends_with('\'')));
                if quoted {
                    steps.push(Step::Name(inner[1..inner.len() - 1].to_string()));
                } else {
                    let k = inner
                        .parse()
                        .map_err(|_| bad(Syntax::BadIndex(inner.to_string())))?;
                    steps.push(Step::Index(k));
                }
            }
            c => return Err(bad(Syntax::Unexpected(c as char, i))),
        }
    }
    Ok(steps)
}

/// The variant key of an externally tagged enum value (`{"Spring": {...}}`): a single key
/// starting with a capital letter (fields are written in lower case).
fn variant(node: &Value) -> Option<&str> {
    match node {
        Value::Object(m) if m.len() == 1 => m
            .keys()
            .next()
            .filter(|k| k.starts_with(|c: char| c.is_ascii_uppercase()))
            .map(String::as_str),
        _ => None,
    }
}

fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "None",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "a struct",
    }
}

/// Edit distance, for the close matches of a misspelt name.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The candidates close to `name` (all of them when none is close), as "`a`, `b`".
pub fn close_matches<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let all: Vec<&str> = candidates.into_iter().collect();
    let limit = (name.chars().count() / 3).max(2);
    let mut close: Vec<(usize, &str)> = all
        .iter()
        .map(|c| (distance(name, c), *c))
        .filter(|(d, c)| *d <= limit || c.contains(name) || name.contains(c))
        .collect();
    close.sort();
    let list: Vec<&str> = if close.is_empty() {
        all
    } else {
        close.into_iter().map(|(_, c)| c).collect()
    };
    if list.is_empty() {
        return "(none)".to_string();
    }
    list.iter()
        .map(|c| format!("`{c}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Resolves `path` on `tree`; the error names the path, the step that does not exist and the
/// close matches there.
pub fn resolve(tree: &Value, path: &str) -> Result<Resolved, PathError> {
    let steps = parse(path)?;
    let mut node = tree;
    let mut pointer = String::new();
    let mut canonical = String::new();
    for step in &steps {
        // Step through enum variants until the step applies.
        loop {
            let applies = match (step, node) {
                (Step::Key(k), Value::Object(m)) => m.contains_key(k),
                (Step::Index(_) | Step::Name(_), Value::Array(_)) => true,
                _ => false,
            };
            if applies {
                break;
            }
            let Some(v) = variant(node) else { break };
            pointer.push('/');
            pointer.push_str(&escape(v));
            node = &node[v];
        }
        let at = if canonical.is_empty() {
            "the scene".to_string()
        } else {
            format!("`{canonical}`")
        };
        let fail = |problem: Missing| PathError::Missing {
            path: path.to_string(),
            at: at.clone(),
            problem,
        };
        match step {
            Step::Key(k) => {
                let Value::Object(m) = node else {
                    return Err(fail(Missing::NotAStruct {
                        kind: kind(node),
                        field: k.clone(),
                    }));
                };
                let Some(next) = m.get(k) else {
                    return Err(fail(Missing::NoField {
                        field: k.clone(),
                        close: close_matches(k, m.keys().map(String::as_str)),
                    }));
                };
                if !canonical.is_empty() {
                    canonical.push('.');
                }
                canonical.push_str(k);
                pointer.push('/');
                pointer.push_str(&escape(k));
                node = next;
            }
            Step::Index(i) => {
                let Value::Array(items) = node else {
                    return Err(fail(Missing::NotAList(kind(node))));
                };
                let Some(next) = items.get(*i) else {
                    return Err(fail(Missing::NoIndex {
                        len: items.len(),
                        index: *i,
                    }));
                };
                canonical.push_str(&format!("[{i}]"));
                pointer.push_str(&format!("/{i}"));
                node = next;
            }
            Step::Name(n) => {
                let Value::Array(items) = node else {
                    return Err(fail(Missing::NotAList(kind(node))));
                };
                let name_of = |v: &Value| {
                    let v = variant(v).map_or(v, |k| &v[k]);
                    v.get("name").and_then(Value::as_str).map(str::to_string)
                };
                let names: Vec<String> = items.iter().filter_map(name_of).collect();
                let Some(i) = items
                    .iter()
                    .position(|v| name_of(v).as_deref() == Some(n.as_str()))
                else {
                    return Err(fail(Missing::NoName {
                        name: n.clone(),
                        close: close_matches(n, names.iter().map(String::as_str)),
                    }));
                };
                canonical.push_str(&format!("[{i}]"));
                pointer.push_str(&format!("/{i}"));
                node = &items[i];
            }
        }
    }
    Ok(Resolved { pointer, canonical })
}

/// `value` made to fit where `old` is: a whole float where a count is, the content of the
/// variant that is there (the variant is kept), item by item in a list of the same length.
fn fit(old: &Value, new: Value, path: &str) -> Result<Value, PathError> {
    let mismatch = |held: &'static str, given: String| PathError::Mismatch {
        path: path.to_string(),
        held,
        given,
    };
    match (old, new) {
        (Value::Null, n) => Ok(n),
        (Value::Number(o), Value::Number(n)) => {
            if o.is_f64() {
                return Ok(Value::Number(n));
            }
            match n.as_f64() {
                Some(x) if n.is_f64() && x.fract() == 0.0 && x.abs() < 9.0e15 => {
                    Ok(Value::from(x as i64))
                }
                _ if n.is_f64() => Err(mismatch("a whole number", n.to_string())),
                _ => Ok(Value::Number(n)),
            }
        }
        (Value::Array(o), Value::Array(n)) if o.len() == n.len() => o
            .iter()
            .zip(n)
            .map(|(a, b)| fit(a, b, path))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array),
        (Value::Object(_), n) if variant(old).is_some() && variant(&n).is_none() => {
            let v = variant(old).unwrap_or_default().to_string();
            let inner = fit(&old[&v], n, path)?;
            Ok(Value::Object([(v, inner)].into_iter().collect()))
        }
        (o, n) if std::mem::discriminant(o) == std::mem::discriminant(&n) => Ok(n),
        (_, n) => Err(mismatch(kind(old), format!("{} ({n})", kind(&n)))),
    }
}

/// Sets the value at `path` in `tree` to `value`; returns the path in the validator's form.
pub fn set(tree: &mut Value, path: &str, value: Value) -> Result<String, PathError> {
    let r = resolve(tree, path)?;
    let slot = tree
        .pointer_mut(&r.pointer)
        .ok_or_else(|| PathError::Missing {
            path: path.to_string(),
            at: format!("`{}`", r.canonical),
            problem: Missing::Gone,
        })?;
    *slot = fit(slot, value, path)?;
    Ok(r.canonical)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn scene() -> Value {
        json!({
            "water": {"density": 1024.0, "current": {"Uniform": [-1.0, 0.0, 0.0]}},
            "tethers": [
                {"name": "umbilical", "elements": 101, "length": 100.0,
                 "model": {"Aceam": {"t0": 0.1, "ends": {"Spring": {"k": 1e4}}}}},
                {"name": "excursion", "elements": 10, "length": 30.0,
                 "model": {"LumpedMass": {"stiffness": 4e5}}},
            ],
        })
    }

    #[test]
    fn names_indices_and_variants_resolve_to_the_validators_path() {
        let mut t = scene();
        let c = set(&mut t, r#"tethers["excursion"].length"#, json!(45.0)).unwrap();
        assert_eq!(c, "tethers[1].length");
        assert_eq!(t["tethers"][1]["length"], json!(45.0));
        let c = set(&mut t, "tethers['umbilical'].model.ends.k", json!(1e5)).unwrap();
        assert_eq!(c, "tethers[0].model.ends.k");
        assert_eq!(
            t["tethers"][0]["model"]["Aceam"]["ends"]["Spring"]["k"],
            json!(1e5)
        );
    }

    #[test]
    fn a_value_replaces_the_content_of_the_variant_and_counts_stay_whole() {
        let mut t = scene();
        set(&mut t, "water.current", json!([-0.5, 0.1, 0.0])).unwrap();
        assert_eq!(t["water"]["current"], json!({"Uniform": [-0.5, 0.1, 0.0]}));
        set(&mut t, "tethers[0].elements", json!(51.0)).unwrap();
        assert_eq!(t["tethers"][0]["elements"], json!(51));
        let e = set(&mut t, "tethers[0].elements", json!(51.5))
            .unwrap_err()
            .to_string();
        assert!(e.contains("whole number"), "{e}");
        let e = set(&mut t, "tethers[0].name", json!(3.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("holds a string"), "{e}");
    }

    #[test]
    fn a_path_that_does_not_exist_names_the_step_and_the_close_matches() {
        let t = scene();
        let e = resolve(&t, "tethers[0].lenght").unwrap_err().to_string();
        assert!(e.contains("`tethers[0]` has no field `lenght`"), "{e}");
        assert!(e.contains("close matches: `length`"), "{e}");
        let e = resolve(&t, r#"tethers["umbilcal"].length"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no item named \"umbilcal\""), "{e}");
        assert!(e.contains("`umbilical`"), "{e}");
        let e = resolve(&t, "tethers[5].length").unwrap_err().to_string();
        assert!(e.contains("has 2 items"), "{e}");
        let e = resolve(&t, "watr.current").unwrap_err().to_string();
        assert!(
            e.contains("the scene has no field `watr`; close matches: `water`"),
            "{e}"
        );
    }
}
