//! The one error type of the model layer: what is wrong, and where (file, line, key).

use std::fmt;

/// A problem with a model file (or a file it refers to), located by file, line and key.
///
/// Displayed as `"{file}:{line}: {key}: {message}"`, or `"{file}: {key}: {message}"` when no
/// line is known (an I/O error, or a name given on the command line).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    /// The file at fault, as the user named it (the model file, or a mesh file it refers to).
    pub file: String,
    /// 1-based line in `file`, when known.
    pub line: Option<usize>,
    /// Key path in the model file, e.g. `section[1].layers[2].thickness` (indices from 1,
    /// in the order the entries appear).
    pub key: String,
    /// What is wrong, with the valid range where there is one.
    pub message: String,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}: {}", self.file, line, self.key, self.message),
            None => write!(f, "{}: {}: {}", self.file, self.key, self.message),
        }
    }
}

impl std::error::Error for ModelError {}

/// A semantic problem found before its line is known: a key path and a message. The
/// [`Locator`](super::locate::Locator) turns it into a [`ModelError`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Fault {
    /// Key path, as in [`ModelError::key`].
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl Fault {
    /// A fault at `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Fault {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Result of a semantic check.
pub(crate) type Checked<T = ()> = Result<T, Fault>;
