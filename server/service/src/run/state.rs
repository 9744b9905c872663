//! The run loop's own state (gauge clocks, the snapshot list, the output files' lengths, the
//! times already spent), and the checkpoints it writes and restarts from.
//!
//! A checkpoint is written only right after the gauge and zone CSVs are flushed, so the files
//! on disk then end exactly at the checkpoint's last row; it records their lengths. A restart
//! cuts each file back to its recorded length (dropping what an interrupted run wrote after
//! it, which the restarted run writes again, identically) and appends from there. Snapshots
//! keep their numbering from the checkpoint's list: one the interrupted run wrote after it is
//! written again under the same name.

use super::CheckpointOptions;
use crate::checkpoint::{self, AbortInWrite, Header, RestartFrom};
use crate::error::CliError;
use crate::output::append_csv::AppendCsv;
use crate::output::summary::Resumed;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use surfzone_engine::gauges::GaugeClock;
use surfzone_engine::{Backend, Scene};

/// What the run loop carries from step to step besides the backend.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LoopState {
    pub clocks: Vec<GaugeClock>,
    /// Snapshots written: (time, number as in the file names).
    pub pvd: Vec<(f64, String)>,
    pub next_out: f64,
    pub next_checkpoint: f64,
    pub mass0: f64,
    /// Wall and loop seconds of the run's earlier parts (before the last restart).
    pub wall_s: f64,
    pub loop_s: f64,
    pub resumed: Vec<Resumed>,
    /// Each gauge CSV's and zone CSV's length at the checkpoint (None: not yet created).
    pub gauge_len: Vec<Option<u64>>,
    pub zone_len: Vec<Option<u64>>,
}

impl LoopState {
    /// A run's state before its first step.
    pub fn start(scene: &Scene, mass0: f64, first_checkpoint: f64) -> LoopState {
        LoopState {
            clocks: vec![GaugeClock::new(); scene.gauges.len()],
            pvd: Vec::new(),
            next_out: scene.params.time_out,
            next_checkpoint: first_checkpoint,
            mass0,
            wall_s: 0.0,
            loop_s: 0.0,
            resumed: Vec::new(),
            gauge_len: Vec::new(),
            zone_len: Vec::new(),
        }
    }
}

/// When and where checkpoints are written.
pub struct Checkpointer {
    every_s: Option<f64>,
    wall: Option<Duration>,
    keep: usize,
    abort: Option<AbortInWrite>,
    dir: PathBuf,
    out: PathBuf,
    scene_path: PathBuf,
    /// The scene file's CRC-32, taken at the first write (a job may be asked for one at any
    /// time).
    scene_crc: Option<String>,
    last_wall: Instant,
    /// Checkpoints this process wrote, and the newest one (step, file).
    written: u64,
    last: Option<(u64, PathBuf)>,
}

impl Checkpointer {
    pub fn new(opts: &CheckpointOptions, scene_path: &Path, out: &Path) -> Checkpointer {
        Checkpointer {
            every_s: opts.every_s,
            wall: opts.wall_min.map(|m| Duration::from_secs_f64(60.0 * m)),
            keep: opts.keep.unwrap_or(2),
            abort: opts.abort_in,
            dir: out.join(checkpoint::DIR),
            out: out.to_path_buf(),
            scene_path: scene_path.to_path_buf(),
            scene_crc: None,
            last_wall: Instant::now(),
            written: 0,
            last: None,
        }
    }

    /// Whether the end of the run is a checkpoint too (with `--checkpoint-every`: a run that
    /// can be run on past its end; not with wall-clock checkpoints alone, a job's).
    pub fn at_end(&self) -> bool {
        self.every_s.is_some()
    }

    /// The simulated time of the first scheduled checkpoint.
    pub fn first(&self) -> f64 {
        self.every_s.unwrap_or(f64::INFINITY)
    }

    /// Whether a checkpoint is due now (at simulated time `t`): its simulated or wall-clock
    /// interval has passed, or the run is being suspended.
    pub fn due(&self, st: &LoopState, t: f64, suspend: bool) -> bool {
        suspend || t >= st.next_checkpoint || self.wall.is_some_and(|w| self.last_wall.elapsed() >= w)
    }

    /// Whether the newest checkpoint is of step `step`.
    pub fn written_at(&self, step: u64) -> bool {
        self.last.as_ref().is_some_and(|(s, _)| *s == step)
    }

    /// The newest checkpoint's path.
    pub fn last(&self) -> Option<String> {
        self.last.as_ref().map(|(_, p)| p.display().to_string())
    }

    /// Writes a checkpoint of `sim` and `st` now: the CSVs must have just been flushed.
    /// `(wall_s, loop_s)` are this part's seconds so far.
    pub fn write(
        &mut self,
        sim: &mut Box<dyn Backend>,
        st: &mut LoopState,
        files: &[AppendCsv],
        zone_csv: &[AppendCsv],
        (wall_s, loop_s): (f64, f64),
    ) -> Result<(), CliError> {
        let crc = match &self.scene_crc {
            Some(c) => c.clone(),
            None => {
                let c = checkpoint::file_crc32(&self.scene_path).map_err(CliError::BadInput)?;
                self.scene_crc.insert(c).clone()
            }
        };
        let t = sim.time();
        if let Some(e) = self.every_s {
            while st.next_checkpoint <= t {
                st.next_checkpoint += e;
            }
        }
        let lens = |csv: &[AppendCsv]| -> Result<Vec<Option<u64>>, CliError> {
            csv.iter()
                .map(|f| f.len_on_disk().map_err(|e| crate::error::io_err(f.path(), e)))
                .collect()
        };
        let mut saved = st.clone();
        saved.gauge_len = lens(files)?;
        saved.zone_len = lens(zone_csv)?;
        saved.wall_s += wall_s;
        saved.loop_s += loop_s;
        let started = Instant::now();
        let engine = sim.checkpoint().map_err(CliError::BadInput)?;
        let run = postcard::to_stdvec(&saved).map_err(|e| CliError::Other(format!("checkpoint: {e}")))?;
        let n = sim.particles().map(|p| p.len() as u64).unwrap_or(0);
        let header = Header::now(&self.scene_path, crc, sim.backend_name(), sim.steps(), t, n);
        let bytes = checkpoint::encode(&header, &engine, &run).map_err(CliError::Other)?;
        self.written += 1;
        let abort = self
            .abort
            .filter(|a| a.nth == self.written)
            .map(|a| a.after_bytes.min(bytes.len() / 2));
        let path = checkpoint::write_atomically(&self.dir, &checkpoint::file_name(header.step), &bytes, abort)
            .map_err(CliError::Other)?;
        checkpoint::prune(&self.dir, self.keep);
        tracing::info!(
            file = %path.display(),
            time = t,
            steps = header.step,
            bytes = bytes.len(),
            seconds = started.elapsed().as_secs_f64(),
            "checkpoint"
        );
        self.last = Some((header.step, path));
        self.last_wall = Instant::now();
        Ok(())
    }

    /// Continues a run from the checkpoint `from` asks for: `sim` (just built from the scene)
    /// takes its state, the CSVs are cut back to the checkpoint's lengths, and the loop's
    /// state comes back with this restart recorded.
    pub fn restart(
        &mut self,
        from: &RestartFrom,
        sim: &mut Box<dyn Backend>,
        files: &mut [AppendCsv],
        zone_csv: &mut [AppendCsv],
    ) -> Result<LoopState, CliError> {
        let c = checkpoint::find(from, &self.out, &self.scene_path, sim.backend_name()).map_err(CliError::BadInput)?;
        let bad = |why: String| CliError::BadInput(format!("{}: {why}", c.path.display()));
        sim.restore_checkpoint(&c.engine).map_err(bad)?;
        let mut st: LoopState =
            postcard::from_bytes(&c.run).map_err(|e| bad(format!("the run loop's state does not decode: {e}")))?;
        if st.clocks.len() != files.len() || st.gauge_len.len() != files.len() || st.zone_len.len() != zone_csv.len() {
            return Err(bad(format!(
                "it records {} gauges and {} zones; the scene has {} and {}",
                st.gauge_len.len(),
                st.zone_len.len(),
                files.len(),
                zone_csv.len()
            )));
        }
        for (f, len) in files
            .iter_mut()
            .zip(&st.gauge_len)
            .chain(zone_csv.iter_mut().zip(&st.zone_len))
        {
            f.resume(*len).map_err(|e| bad(e.to_string()))?;
        }
        let t = sim.time();
        st.next_checkpoint = match self.every_s {
            Some(e) => ((t / e).floor() + 1.0) * e,
            None => f64::INFINITY,
        };
        st.resumed.push(Resumed {
            time_s: t,
            step: sim.steps(),
            checkpoint: c.path.display().to_string(),
        });
        self.last = Some((c.header.step, c.path.clone()));
        Ok(st)
    }
}
