//! The errors a component raises through the trait: a right-hand side that cannot be evaluated
//! ([`RhsError`]) and an input it refuses ([`InputError`]).

/// An error raised by a right-hand side (e.g. a singular solve), with where it happened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct RhsError {
    /// What went wrong and where (component, element).
    pub message: String,
}

/// Why an input was refused ([`crate::Component::set_input`], [`crate::Component::set_inputs`]):
/// the component, by its kind (`"body"`, `"tether"`, or `"component"` when the trait's default
/// answers) and name, and what was wrong with which values against what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// No component of that name (raised by whoever looks components up by name).
    #[error("no component named `{name}`")]
    UnknownComponent {
        /// The name asked for.
        name: String,
    },
    /// The component takes no inputs through [`crate::Component::set_inputs`].
    #[error("component `{component}` has no inputs")]
    NoInputs {
        /// The component's name.
        component: String,
    },
    /// The component has no input of that index ([`crate::Component::input_specs`]).
    #[error("{kind} `{component}` has no input number {index}")]
    NoSuchInput {
        /// The kind of component.
        kind: &'static str,
        /// The component's name.
        component: String,
        /// The index asked for.
        index: usize,
    },
    /// The input cannot act: the part it drives is missing (a body's force input without
    /// thrusters).
    #[error("{kind} `{component}` has no {missing}")]
    Missing {
        /// The kind of component.
        kind: &'static str,
        /// The component's name.
        component: String,
        /// What it lacks, e.g. "thrusters".
        missing: &'static str,
    },
    /// The input takes its values together with the time they are set at
    /// ([`crate::Component::set_input_at`]).
    #[error("{kind} `{component}`: input {index} ({values:?}) needs the time it is set at")]
    NeedsTime {
        /// The kind of component.
        kind: &'static str,
        /// The component's name.
        component: String,
        /// The input's index.
        index: usize,
        /// The values given.
        values: Vec<f64>,
    },
    /// The wrong number of values.
    #[error("{kind} `{component}`: {given} inputs given, expected {per} ({expected})")]
    Count {
        /// The kind of component.
        kind: &'static str,
        /// The component's name.
        component: String,
        /// How many were given.
        given: usize,
        /// How many it takes.
        expected: usize,
        /// What each value is, e.g. "one command per thruster".
        per: &'static str,
    },
    /// Values that break the input's rule (a wrong count for a fixed-size input, a non-finite
    /// number).
    #[error(
        "{kind} `{component}`: {input} = {}{}: expected {expected}",
        shown(values),
        at.map_or(String::new(), |t| format!(" at t = {t} s"))
    )]
    Values {
        /// The kind of component.
        kind: &'static str,
        /// The component's name.
        component: String,
        /// The input (and the part of it), e.g. "force input", "thruster `stbd` command".
        input: String,
        /// The values given.
        values: Vec<f64>,
        /// The time \[s\] they were set at, for an input set with its time.
        at: Option<f64>,
        /// What the input takes, e.g. "a finite number".
        expected: &'static str,
    },
}

/// One value as a number, several as a list.
fn shown(values: &[f64]) -> String {
    match values {
        [v] => v.to_string(),
        _ => format!("{values:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_value_is_named_with_its_component_its_time_and_the_rule() {
        let e = InputError::Values {
            kind: "tether",
            component: "umbilical".into(),
            input: "winch_rate".into(),
            values: vec![f64::NAN],
            at: Some(2.5),
            expected: "one finite rate [m/s]",
        };
        assert_eq!(
            e.to_string(),
            "tether `umbilical`: winch_rate = NaN at t = 2.5 s: expected one finite rate [m/s]"
        );
        let e = InputError::Values {
            kind: "body",
            component: "rov".into(),
            input: "force input".into(),
            values: vec![1.0, 2.0],
            at: None,
            expected: "6 finite numbers",
        };
        assert_eq!(
            e.to_string(),
            "body `rov`: force input = [1.0, 2.0]: expected 6 finite numbers"
        );
    }
}
