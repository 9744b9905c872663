//! Command-line failures and their exit statuses: 2 bad input, 3 numerical failure, 1 other.

use std::fmt;

#[derive(Debug)]
pub enum CliError {
    /// The scene or an argument is wrong: exit 2.
    BadInput(String),
    /// The simulation failed (NaN, particle loss past the limit): exit 3.
    Numerical(String),
    /// Anything else (I/O, internal): exit 1.
    Other(String),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::Numerical(_) => 3,
            CliError::Other(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::BadInput(m) => write!(f, "bad input: {m}"),
            CliError::Numerical(m) => write!(f, "numerical failure: {m}"),
            CliError::Other(m) => write!(f, "error: {m}"),
        }
    }
}

impl std::error::Error for CliError {}

impl From<surfzone_engine::SceneError> for CliError {
    fn from(e: surfzone_engine::SceneError) -> Self {
        CliError::BadInput(e.to_string())
    }
}

/// I/O failures name the path they concern.
pub fn io_err(path: &std::path::Path, e: std::io::Error) -> CliError {
    CliError::Other(format!("{}: {e}", path.display()))
}
