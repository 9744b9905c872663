//! What a validation reports: its figures against their bounds, printed as a table and saved as
//! JSON; the two forms (full, reduced) and the helpers every case shares.

use serde::Serialize;
use std::path::Path;
use surfzone_engine::Scene;
use surfzone_service::error::CliError;
pub use surfzone_service::figures::Metric;
use surfzone_service::outln;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Reduced,
    Full,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub name: String,
    pub mode: String,
    pub setup: String,
    pub metrics: Vec<Metric>,
    pub passed: bool,
    pub wall_s: f64,
    pub particles: usize,
    pub steps: u64,
}

pub(crate) fn metric(name: &str, value: f64, limit: f64, note: &str) -> Metric {
    Metric {
        name: name.into(),
        value,
        limit,
        passed: value.abs() <= limit,
        note: note.into(),
    }
}

pub(crate) fn parse(xml: &str, name: &str) -> Result<Scene, CliError> {
    Ok(Scene::from_xml(xml, name)?)
}

pub(crate) fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> Result<T, CliError> {
    let pool = surfzone_service::run::thread_pool(Some(threads))?;
    Ok(pool.install(f))
}

/// A generated case and the numbers its checks need.
pub struct Case {
    pub xml: String,
    pub dp: f64,
    pub t_end: f64,
    pub a: f64,
}

pub(crate) fn finish(
    name: &str,
    mode: Mode,
    setup: String,
    metrics: Vec<Metric>,
    wall: std::time::Instant,
    particles: usize,
    steps: u64,
) -> Report {
    Report {
        name: name.into(),
        mode: if mode == Mode::Full {
            "full".into()
        } else {
            "reduced".into()
        },
        setup,
        passed: metrics.iter().all(|m| m.passed),
        metrics,
        wall_s: wall.elapsed().as_secs_f64(),
        particles,
        steps,
    }
}

/// Prints a report as a table.
pub fn print(r: &Report) {
    outln!("validation {} ({}): {}", r.name, r.mode, verdict(r));
    outln!("  {}", r.setup);
    outln!("  {} particles, {} steps, {:.1} s wall", r.particles, r.steps, r.wall_s);
    for m in &r.metrics {
        outln!(
            "  [{}] {:<34} {:>+12.4e}  (limit {:.1e})  {}",
            if m.passed { "ok" } else { "FAIL" },
            m.name,
            m.value,
            m.limit,
            m.note
        );
    }
}

/// PASSED, or FAILED with the criteria over their limits, so that a log shows which at once
/// (a test may assert only some of a report's criteria; `tests/validation.rs` says which).
fn verdict(r: &Report) -> String {
    if r.passed {
        return "PASSED".into();
    }
    let failed: Vec<&str> = r
        .metrics
        .iter()
        .filter(|m| !m.passed)
        .map(|m| m.name.as_str())
        .collect();
    format!(
        "FAILED ({} of {}: {})",
        failed.len(),
        r.metrics.len(),
        failed.join("; ")
    )
}

/// Writes the report as JSON beside other outputs.
pub fn save(r: &Report, dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| surfzone_service::error::io_err(dir, e))?;
    let path = dir.join(format!("validate_{}_{}.json", r.name, r.mode));
    let json = serde_json::to_string_pretty(r).map_err(|e| CliError::Other(e.to_string()))?;
    std::fs::write(&path, json).map_err(|e| surfzone_service::error::io_err(&path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_report_names_its_failed_criteria() {
        let report = |values: &[f64]| {
            let metrics = values
                .iter()
                .enumerate()
                .map(|(i, &v)| metric(&format!("m{i}"), v, 1.0, ""))
                .collect();
            finish(
                "x",
                Mode::Reduced,
                String::new(),
                metrics,
                std::time::Instant::now(),
                0,
                0,
            )
        };
        assert_eq!(verdict(&report(&[0.5, 0.9])), "PASSED");
        assert_eq!(verdict(&report(&[0.5, 2.0, -3.0])), "FAILED (2 of 3: m1; m2)");
    }
}
