//! Errors are values: every problem with user input names the file, the line and the rule broken.

use std::fmt;

/// A problem in a scene file: where it is and what rule it breaks. A reading reports every
/// independent problem it found: the first in the file here, the others in `also`, and the
/// warnings it had gathered by then in `warnings`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneError {
    pub file: String,
    pub line: u32,
    pub column: u32,
    pub message: String,
    pub also: Vec<SceneError>,
    pub warnings: Vec<String>,
}

impl SceneError {
    pub fn new(file: impl Into<String>, line: u32, column: u32, message: impl Into<String>) -> Self {
        SceneError {
            file: file.into(),
            line,
            column,
            message: message.into(),
            ..Default::default()
        }
    }

    /// This problem and the others found with it, in the order of the file.
    pub fn all(&self) -> impl Iterator<Item = &SceneError> {
        std::iter::once(self).chain(self.also.iter())
    }

    /// One problem, located, without the others.
    pub fn located(&self) -> String {
        format!("{}:{}:{}: {}", self.file, self.line, self.column, self.message)
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.located())?;
        for e in &self.also {
            write!(f, "\n{}", e.located())?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

/// Why a simulation stopped before its end time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NumericalError {
    #[error("non-finite value ({what}) at t = {time:.6} s, step {step}")]
    NonFinite { what: String, time: f64, step: u64 },
    #[error(
        "{excluded} of {initial} fluid particles excluded ({fraction:.1} %), past the limit {limit:.1} % ({rule}), at t = {time:.6} s, step {step}",
        fraction = 100.0 * *excluded as f64 / *initial as f64,
        limit = 100.0 * limit
    )]
    TooManyExcluded {
        excluded: usize,
        initial: usize,
        limit: f64,
        rule: &'static str,
        time: f64,
        step: u64,
    },
    /// The compute device failed (a GPU lost, a read-back refused).
    #[error("the compute device failed: {what}, at t = {time:.6} s, step {step}")]
    Device { what: String, time: f64, step: u64 },
}
