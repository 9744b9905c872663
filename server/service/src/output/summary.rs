//! `summary.json`: what a run was and what it did.

use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scene: String,
    /// "completed", "failed", "cancelled" (a job cancelled) or "suspended" (a job stopped
    /// with a checkpoint, to be resumed).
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
    /// Open boundary zones (`<inout>`), in file order; absent without any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<ZoneSummary>,
    /// How many times the run was restarted from a checkpoint, and the simulated time of the
    /// last restart (null: never).
    pub restarts: usize,
    pub resumed_from_s: Option<f64>,
    /// Each restart: where it resumed and from which file.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub resumed: Vec<Resumed>,
    /// The newest checkpoint the run wrote (null: none).
    pub last_checkpoint: Option<String>,
    pub warnings: Vec<String>,
}

/// One restart of a run from a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Resumed {
    pub time_s: f64,
    pub step: u64,
    pub checkpoint: String,
}

/// One open boundary zone at the end of the run: particle counts (cumulative), the mass that
/// crossed into and out of the fluid, and its last surfaces.
#[derive(Debug, Clone, Serialize)]
pub struct ZoneSummary {
    pub index: usize,
    pub created: u64,
    pub removed: u64,
    pub buffer_to_fluid: u64,
    pub fluid_to_buffer: u64,
    pub mass_in_kg: f64,
    pub mass_out_kg: f64,
    /// The zsurf the zone used last, and the elevation its absorbing gauge measured (null:
    /// none).
    pub zsurf_m: Option<f64>,
    pub eta_measured_m: Option<f64>,
    /// The absorbing gauge's reading of the still water at the start, minus swl: the offset its
    /// η is measured from (null: no `<absorbing>`).
    pub gauge_offset_m: Option<f64>,
}
