//! What a compute backend does for a run: the interface the daemon drives, implemented by the
//! CPU [`Simulation`](crate::Simulation) here and by the wgpu backend in `surfzone-gpu`.

use crate::error::NumericalError;
use crate::gauges::{GaugeDef, GaugeValue};
use crate::particles::ExcludedParticle;
use crate::particles::Particles;
use crate::sph::SphConstants;
use std::collections::BTreeMap;
use std::time::Duration;

/// A running simulation on some device.
pub trait Backend {
    /// `"cpu"` or `"gpu"`, as `summary.json` reports it.
    fn backend_name(&self) -> &'static str;

    /// The device it runs on, in words (threads, or the adapter's name).
    fn device_name(&self) -> String;

    fn constants(&self) -> &SphConstants;

    /// Simulated time now.
    fn time(&self) -> f64;

    /// Completed time steps (a Symplectic predictor–corrector pair is one).
    fn steps(&self) -> u64;

    /// Advances at least one time step, and more while the time is below `until`: it stops after
    /// the first step that reaches or passes `until`. Returns the steps done.
    fn advance(&mut self, until: f64) -> Result<u64, NumericalError>;

    /// The current particles (sorted order; excluded particles are gone).
    fn particles(&mut self) -> Result<&Particles, NumericalError>;

    /// Measures gauges on the current state.
    fn measure(&mut self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, NumericalError>;

    /// Particles removed so far, in the order they were removed (by id within a step).
    fn excluded(&self) -> &[ExcludedParticle];

    /// Excluded particle counts by reason.
    fn excluded_counts(&self) -> BTreeMap<&'static str, usize> {
        let mut m = BTreeMap::new();
        for e in self.excluded() {
            *m.entry(e.reason.as_str()).or_insert(0) += 1;
        }
        m
    }

    /// Force evaluations whose time step was raised to dt_min.
    fn dt_raised_count(&self) -> u64;

    /// Total fluid mass now.
    fn fluid_mass(&self) -> f64;

    /// Wall time per phase of the loop, by name (summary.json's `phase_seconds`).
    fn phase_times(&self) -> Vec<(String, Duration)>;

    /// The prescribed bodies' motion, for bodies whose motion the run itself corrects (AWAS).
    fn bodies(&self) -> &[crate::motion::BodyTrack];

    /// The absorbing wavemakers' records (`<awas_zsurf><savedata>`): (mkbound, samples).
    fn awas_logs(&self) -> Vec<(u16, &[crate::wavemakers::awas::AwasSample])> {
        self.bodies()
            .iter()
            .filter_map(|b| b.awas.as_ref().map(|a| (b.timeline.mkbound, a.log.as_slice())))
            .collect()
    }

    /// Each open boundary zone's counts and surfaces now (`<inout>`), in file order.
    fn zone_stats(&self) -> Vec<crate::zones::ZoneStats> {
        Vec::new()
    }

    /// The open boundary zones, if the scene has any.
    fn zones(&self) -> Option<&crate::zones::ZoneSet> {
        None
    }

    /// Adds a coupling peer's samples to coupled zone `k` (`ZoneSet::push_coupled`).
    fn push_coupled(&mut self, k: usize, samples: Vec<crate::zones::CoupledSample>) -> Result<(), String> {
        let _ = (k, samples);
        Err("the scene has no open boundary zones".into())
    }

    /// What SPH sees in front of zone `k` at distances `xi` from its plane now: [η, u_n, w] per
    /// point (`ZoneSet::feedback`), on the cells of the last step's sort.
    fn zone_feedback(&mut self, k: usize, xi: &[f64]) -> Result<Vec<[f64; 3]>, NumericalError> {
        let _ = (k, xi);
        Ok(Vec::new())
    }

    /// Advances about `steps` time steps timing each group of kernels on the device itself
    /// (GPU timestamp queries), and returns the device time per group. Empty where the device
    /// cannot time kernels (the CPU's phases are in [`Backend::phase_times`]).
    fn kernel_times(&mut self, steps: u32) -> Result<Vec<(String, Duration)>, NumericalError> {
        let _ = steps;
        Ok(Vec::new())
    }

    /// Bytes the backend holds on its device for the run's arrays (None on the CPU, whose
    /// arrays are ordinary memory).
    fn device_memory_bytes(&self) -> Option<u64> {
        None
    }

    /// A copy of the whole run as it is now (particles, integrator, motions, zones and their
    /// coupled inputs, counters), to come back to with [`Backend::restore_state`]: the start of
    /// a coupling window that an implicit coupling may run again. None where the backend keeps
    /// no such copy.
    fn save_state(&self) -> Option<Box<dyn std::any::Any + Send>> {
        None
    }

    /// Returns the run to a state [`Backend::save_state`] gave, exactly: the steps that follow
    /// are those that followed it then.
    fn restore_state(&mut self, state: &(dyn std::any::Any + Send)) -> Result<(), String> {
        let _ = state;
        Err(format!("the {} backend keeps no saved states", self.backend_name()))
    }

    /// Whether [`Backend::checkpoint`] and [`Backend::restore_checkpoint`] work here.
    fn writes_checkpoints(&self) -> bool {
        false
    }

    /// The whole run's state as bytes, for a checkpoint file: what
    /// [`Backend::restore_checkpoint`] needs, in a run built afresh from the same scene, to go
    /// on exactly as this one would have.
    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        Err(format!("the {} backend writes no checkpoints", self.backend_name()))
    }

    /// Continues from [`Backend::checkpoint`]'s bytes: called on a run just built from the
    /// checkpoint's scene, it leaves it in the checkpointed state (the wall-time counters
    /// excepted).
    fn restore_checkpoint(&mut self, bytes: &[u8]) -> Result<(), String> {
        let _ = bytes;
        Err(format!(
            "the {} backend cannot restart from checkpoints",
            self.backend_name()
        ))
    }
}
