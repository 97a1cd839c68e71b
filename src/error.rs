//! The one error type of the crate.

use std::fmt;

/// Where in a capture file something went wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The capture's name (usually its file name).
    pub file: String,
    /// 1-based line number in the file.
    pub line: u64,
    /// 1-based column (field) number, when one field is at fault.
    pub column: Option<usize>,
    /// The field's name in the lab format (`ax`, …, `dt`), when known.
    pub field: Option<&'static str>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: line {}", self.file, self.line)?;
        match (self.column, self.field) {
            (Some(column), Some(field)) => write!(f, ", column {column} ({field})"),
            (Some(column), None) => write!(f, ", column {column}"),
            _ => Ok(()),
        }
    }
}

/// Everything that can go wrong in Attitude Lab, with enough context for the
/// user to find and fix it.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A capture file could not be read at a given place.
    Parse {
        /// Where the problem is.
        location: Location,
        /// What was expected and what was found.
        message: String,
    },
    /// A capture file is unusable as a whole (empty, no samples, …).
    Capture {
        /// The capture's name.
        file: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be read or written.
    Io {
        /// The path involved.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A setting or argument has a value that cannot be used.
    Setting {
        /// The setting's name.
        name: String,
        /// Why the value cannot be used.
        message: String,
    },
    /// The data does not allow a computation (degenerate vectors, too few samples, …).
    Analysis(String),
    /// A chart could not be drawn on its backend.
    Chart(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Parse { location, message } => write!(f, "{location}: {message}"),
            Error::Capture { file, message } => write!(f, "{file}: {message}"),
            Error::Io { path, message } => write!(f, "{path}: {message}"),
            Error::Setting { name, message } => write!(f, "setting `{name}`: {message}"),
            Error::Analysis(message) => f.write_str(message),
            Error::Chart(message) => write!(f, "chart: {message}"),
        }
    }
}

impl std::error::Error for Error {}

impl Error {
    /// A setting error.
    pub fn setting(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Setting { name: name.into(), message: message.into() }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
