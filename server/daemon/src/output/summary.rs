//! `summary.json`: what a run was and what it did.

use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scene: String,
    /// "completed" or "failed".
    pub status: String,
    /// The one-line reason a failed run stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub dim: u32,
    pub dp: f64,
    pub h: f64,
    pub c0: f64,
    pub n_fluid: usize,
    pub n_boundary: usize,
    pub n_fluid_final: usize,
    pub steps: u64,
    pub time_simulated_s: f64,
    pub wall_s: f64,
    /// Seconds inside the time-stepping loop (set-up and final output excluded).
    pub loop_s: f64,
    /// (n_fluid + n_boundary) × completed steps / loop_s; a Symplectic pair is one step.
    pub particle_steps_per_s: f64,
    pub threads: usize,
    pub backend: String,
    /// The device the backend ran on: CPU threads, or the GPU adapter's name and driver.
    pub device: String,
    pub step_algorithm: String,
    pub fluid_mass_initial_kg: f64,
    pub fluid_mass_final_kg: f64,
    /// Excluded fluid particles by reason.
    pub excluded: BTreeMap<String, usize>,
    pub dt_min_raised_steps: u64,
    pub snapshots: usize,
    pub phase_seconds: BTreeMap<String, f64>,
    pub warnings: Vec<String>,
}
