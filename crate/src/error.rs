//! The one error type of the crate: every failure that user input can cause.

use thiserror::Error;

/// Everything that can go wrong with user input. Nothing in the crate panics on user input: it
/// returns one of these, naming the field or value at fault.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A configuration field has an impossible value.
    #[error("invalid config: `{field}` {reason}")]
    InvalidConfig {
        /// The dotted path of the field, e.g. `boxes[1].mass`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A name (task, cost variant) that is not known.
    #[error("unknown {what} `{name}`")]
    UnknownName {
        /// What kind of name.
        what: &'static str,
        /// The name given.
        name: String,
    },
    /// An action index outside 0..count.
    #[error("action {action} is out of range: the robot has actions 0..{count}")]
    ActionOutOfRange {
        /// The index given.
        action: i64,
        /// How many actions there are.
        count: usize,
    },
    /// `step` on an episode that has terminated or been truncated.
    #[error("the episode is over: call reset before step")]
    EpisodeOver,
    /// `step` before the first `reset`.
    #[error("the env has not been reset: call reset before step")]
    NotReset,
    /// A document (config, policy) that does not parse.
    #[error("cannot parse {what}: {message}")]
    Parse {
        /// What was being parsed.
        what: &'static str,
        /// The parser's message.
        message: String,
    },
    /// A file or folder that cannot be read or written.
    #[error("cannot {action} `{path}`: {message}")]
    Io {
        /// What was being done: "read", "write", "create".
        action: &'static str,
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A buffer or argument of the wrong size.
    #[error("`{what}` has length {got}, expected {expected}")]
    Length {
        /// What was passed.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length needed.
        expected: usize,
    },
}

impl Error {
    /// An [`Error::InvalidConfig`] for `field`.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidConfig { field: field.into(), reason: reason.into() }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(action: &'static str, path: impl AsRef<std::path::Path>, e: &std::io::Error) -> Self {
        Error::Io { action, path: path.as_ref().display().to_string(), message: e.to_string() }
    }
}
