//! A measured figure and the bound it is held to, as the demo and the validations report them.

use serde::Serialize;

/// One measured figure and the bound it must respect.
#[derive(Debug, Clone, Serialize)]
pub struct Metric {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    pub passed: bool,
    pub note: String,
}
