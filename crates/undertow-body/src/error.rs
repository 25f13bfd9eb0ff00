//! Why a body could not be built: the body crate's one error type.

/// Why a body could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BodyError {
    /// A parameter is out of its range or inconsistent.
    #[error("invalid body model: {0}")]
    Invalid(String),
    /// A preset name that does not exist.
    #[error("unknown body preset `{0}` (expected one of: supply, otter, bluerov2_heavy)")]
    UnknownPreset(String),
    /// A field of a scene's body entry is wrong.
    #[error("body `{body}`, field `{field}`: {message}")]
    Spec {
        /// The body's name.
        body: String,
        /// The field, as a path (`command.Force[1].t`).
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
}

impl BodyError {
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        BodyError::Invalid(message.into())
    }
}
