//! The CPU run's state as checkpoint bytes, and back.
//!
//! A checkpoint holds the whole [`Simulation`], serialised with serde into postcard's compact
//! binary form (varint integers, IEEE-754 floats as their little-endian bytes, so every value
//! comes back bit for bit): the particle arrays in their sorted order, the neighbour
//! structure and kernel inputs of the last step, the integrator's saved state (Verlet's
//! previous arrays and counter, Symplectic's half-step values), the time-step state (time,
//! steps, the next dt), the bodies' tracks (applied displacement and angle, AWAS's filters,
//! offsets and logs), damping, the open boundary zones (buffers, ids, series positions,
//! coupled inputs, counters), and the excluded particles. Only the wall-time counters are left
//! out.
//!
//! Restoring replaces a run freshly built from the same scene with the checkpoint's, except
//! what is the scene's own and may have been asked afresh: the end of the run (`TimeMax`,
//! `TimeOut`, a `--tmax` given on restart) and the bodies' motion timelines laid out up to
//! it, which are taken from the fresh run. For the same end they are the checkpoint's own; a
//! later end lays a looping motion out further.

use super::Simulation;

impl Simulation {
    /// The run's state as postcard bytes.
    pub fn to_checkpoint(&self) -> Result<Vec<u8>, String> {
        postcard::to_stdvec(self).map_err(|e| format!("cannot serialise the CPU run: {e}"))
    }

    /// This run (just built from the checkpoint's scene) continued from a checkpoint's bytes.
    pub fn continue_from_checkpoint(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut saved: Simulation =
            postcard::from_bytes(bytes).map_err(|e| format!("the CPU run's state does not decode: {e}"))?;
        if saved.motions.len() != self.motions.len()
            || saved.motions.iter().zip(&self.motions).any(|(a, b)| a.mk != b.mk)
        {
            return Err(format!(
                "the checkpoint's moving bodies (mk {:?}) are not the scene's (mk {:?})",
                saved.motions.iter().map(|m| m.mk).collect::<Vec<_>>(),
                self.motions.iter().map(|m| m.mk).collect::<Vec<_>>()
            ));
        }
        for (m, fresh) in saved.motions.iter_mut().zip(&self.motions) {
            m.timeline = fresh.timeline.clone();
        }
        saved.params.time_max = self.params.time_max;
        saved.params.time_out = self.params.time_out;
        saved.timings = self.timings;
        *self = saved;
        Ok(())
    }
}
