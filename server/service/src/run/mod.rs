//! `surfzone run`: the main job. Reads a scene, runs it to TimeMax, writes snapshots, gauge
//! CSVs, `run.log` and `summary.json` into the output folder.

use crate::error::{CliError, io_err};
use crate::output::append_csv::AppendCsv;
use crate::output::gauge_csv::{gauge_file, row};
use crate::output::summary::{Summary, ZoneSummary};

/// `InOut_<i>.csv`: one row per recorded time (every gauge or snapshot time), cumulative counts.
const ZONE_CSV_HEADER: &str =
    "time [s];created;removed;buffer_to_fluid;fluid_to_buffer;mass_in [kg];mass_out [kg];zsurf [m];eta_measured [m]";
use crate::output::vtu::{Subset, write_pvd, write_snapshot};
use crate::progress::Progress;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use surfzone_engine::gauges::GaugeClock;
use surfzone_engine::scene::params::StepAlgorithm;
use surfzone_engine::{Backend, Scene};

use crate::backends::{BackendChoice, open_backend};
use crate::checkpoint::AbortInWrite;
pub use crate::checkpoint::RestartFrom;

mod state;
use state::{Checkpointer, LoopState};

/// What `surfzone run` was asked to do.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub scene: PathBuf,
    pub out: Option<PathBuf>,
    pub threads: Option<usize>,
    pub tmax: Option<f64>,
    pub tout: Option<f64>,
    /// No progress output (tests, benchmarks).
    pub quiet: bool,
    /// Skip particle snapshots (benchmarks).
    pub no_snapshots: bool,
    /// `--backend`; None: the scene's choice, else the CPU.
    pub backend: Option<BackendChoice>,
    /// `--adapter`: GPU adapter by name (substring) or index.
    pub adapter: Option<String>,
    /// A server job's hooks: progress reports and cancellation.
    pub control: Option<RunControl>,
    /// Checkpoints: how often, how many kept, where a restart starts.
    pub checkpoints: CheckpointOptions,
}

/// `--checkpoint-every`, `--checkpoint-wall`, `--keep-checkpoints`, `--restart`.
#[derive(Debug, Clone, Default)]
pub struct CheckpointOptions {
    /// Simulated seconds between checkpoints (written at the first output event after each
    /// multiple, and at the end of the run).
    pub every_s: Option<f64>,
    /// Wall-clock minutes between checkpoints.
    pub wall_min: Option<f64>,
    /// Checkpoints kept (the newest; default 2).
    pub keep: Option<usize>,
    /// Continue from a checkpoint into the same output folder.
    pub restart: Option<RestartFrom>,
    /// A test's interrupted write (`--abort-in-checkpoint N`, hidden).
    pub abort_in: Option<AbortInWrite>,
    /// Where the backend keeps no checkpoints, run without them (a job's periodic ones)
    /// instead of refusing.
    pub optional: bool,
}

impl CheckpointOptions {
    /// Whether the run writes checkpoints at all.
    pub fn on(&self) -> bool {
        self.every_s.is_some() || self.wall_min.is_some()
    }

    /// Bad values are bad input, named by flag.
    pub fn check(&self) -> Result<(), CliError> {
        if let Some(s) = self.every_s
            && !(s > 0.0 && s.is_finite())
        {
            return Err(CliError::BadInput(format!(
                "--checkpoint-every {s}: must be a positive number of simulated seconds"
            )));
        }
        if let Some(m) = self.wall_min
            && !(m > 0.0 && m.is_finite())
        {
            return Err(CliError::BadInput(format!(
                "--checkpoint-wall {m}: must be a positive number of minutes"
            )));
        }
        if self.keep == Some(0) {
            return Err(CliError::BadInput("--keep-checkpoints 0: keep at least one".into()));
        }
        Ok(())
    }
}

/// How a server job follows and stops a run: `progress(time, steps)` after every advance; the
/// run stops at the next advance once `cancel` is set (its summary's status is "cancelled"),
/// or, once `suspend` is set, writes a checkpoint there and stops ("suspended"), to be
/// continued with a restart.
#[derive(Clone)]
pub struct RunControl {
    pub cancel: Arc<std::sync::atomic::AtomicBool>,
    pub progress: Arc<dyn Fn(f64, u64) + Send + Sync>,
    pub suspend: Arc<std::sync::atomic::AtomicBool>,
}

impl std::fmt::Debug for RunControl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunControl").finish_non_exhaustive()
    }
}

/// The default output folder: `<scene stem>_out` beside the scene.
pub fn default_out_dir(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    scene.with_file_name(format!("{stem}_out"))
}

/// Reads and parses a scene file; every problem is bad input naming the file.
pub fn load_scene(path: &Path) -> Result<Scene, CliError> {
    Ok(read_scene(path)??)
}

/// Reads a scene file and parses it, keeping the reading's problems apart (`surfzone check
/// --json` lists them one by one); the outer error is a file that cannot be read.
pub fn read_scene(path: &Path) -> Result<Result<Scene, surfzone_engine::SceneError>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::BadInput(format!("{}: cannot read the scene: {e}", path.display())))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let files = move |name: &str| -> Result<Vec<u8>, String> {
        let f = dir.join(name);
        std::fs::read(&f).map_err(|e| format!("cannot read {}: {e}", f.display()))
    };
    Ok(Scene::from_xml_with_files(&text, &path.display().to_string(), &files))
}

/// Applies command-line overrides of TimeMax and TimeOut. A later end moves the gauges that end
/// at the scene's TimeMax (their default) to it; an earlier one leaves them, so that a run to
/// an earlier end samples its last instant as the longer run does (and a restart past it goes
/// on exactly).
pub fn apply_overrides(scene: &mut Scene, tmax: Option<f64>, tout: Option<f64>) -> Result<(), CliError> {
    if let Some(t) = tmax {
        if !(t > 0.0 && t.is_finite()) {
            return Err(CliError::BadInput(format!(
                "--tmax {t}: must be a positive number of seconds"
            )));
        }
        let xml_end = scene.params.time_max;
        if t > xml_end {
            for g in &mut scene.gauges {
                for end in [&mut g.timing.compute_end, &mut g.timing.output_end] {
                    if *end == xml_end {
                        *end = t;
                    }
                }
            }
        }
        scene.params.time_max = t;
    }
    if let Some(t) = tout {
        if !(t > 0.0 && t.is_finite()) {
            return Err(CliError::BadInput(format!(
                "--tout {t}: must be a positive number of seconds"
            )));
        }
        scene.params.time_out = t;
    }
    Ok(())
}

pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let n = threads.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    if n == 0 {
        return Err(CliError::BadInput("--threads must be at least 1".into()));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| CliError::Other(format!("cannot start {n} threads: {e}")))
}

/// Runs a scene file as `surfzone run` does and returns its summary.
pub fn run(opts: &RunOptions) -> Result<Summary, CliError> {
    let mut scene = load_scene(&opts.scene)?;
    if let Some(why) = crate::coupled_zones::refusal(&scene, "`surfzone run`") {
        return Err(CliError::BadInput(why));
    }
    apply_overrides(&mut scene, opts.tmax, opts.tout)?;
    let out = opts.out.clone().unwrap_or_else(|| default_out_dir(&opts.scene));
    run_scene(&scene, &out, opts)
}

/// A writer that appends to the run log (shared by the tracing subscriber).
#[derive(Clone)]
struct LogFile(Arc<Mutex<std::fs::File>>);

impl std::io::Write for LogFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("log lock poisoned"))?
            .write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("log lock poisoned"))?
            .flush()
    }
}

/// Runs an already parsed scene into `out`.
pub fn run_scene(scene: &Scene, out: &Path, opts: &RunOptions) -> Result<Summary, CliError> {
    let parts = out.join("parts");
    std::fs::create_dir_all(&parts).map_err(|e| io_err(&parts, e))?;
    opts.checkpoints.check()?;
    let log_path = out.join("run.log");
    // A restart continues the log.
    let log = if opts.checkpoints.restart.is_some() {
        std::fs::OpenOptions::new().create(true).append(true).open(&log_path)
    } else {
        std::fs::File::create(&log_path)
    }
    .map_err(|e| io_err(&log_path, e))?;
    let writer = LogFile(Arc::new(Mutex::new(log)));
    let subscriber = tracing_subscriber::fmt()
        .with_ansi(false)
        .with_writer(move || writer.clone())
        .finish();
    let pool = thread_pool(opts.threads)?;
    let threads = pool.current_num_threads();
    // The log's subscriber is the default of the thread the loop runs on: the pool's.
    pool.install(|| tracing::subscriber::with_default(subscriber, || run_loop(scene, out, opts, threads)))
}

fn run_loop(scene: &Scene, out: &Path, opts: &RunOptions, threads: usize) -> Result<Summary, CliError> {
    let wall = Instant::now();
    let p = &scene.params;
    tracing::info!(scene = %scene.file, dim = if scene.three_d { 3 } else { 2 }, dp = scene.dp, h = scene.h, c0 = scene.c0, n_fluid = scene.n_fluid(), n_boundary = scene.n_boundary(), threads, "run starts");
    for w in &scene.warnings {
        tracing::warn!("{w}");
    }
    for path in crate::waves::save_paddle_files(scene, out)? {
        tracing::info!(file = %path.display(), "wavemaker series written");
    }
    let (choice, adapter) = crate::backends::backend_for(scene, opts.backend, opts.adapter.clone());
    let mut sim = open_backend(scene, choice, adapter.as_deref())?;
    tracing::info!(backend = sim.backend_name(), device = %sim.device_name(), "backend");
    let eos = sim.constants().eos;
    let mut files: Vec<AppendCsv> = scene.gauges.iter().map(|g| gauge_file(out, g)).collect();
    let mut zone_csv: Vec<AppendCsv> = (0..sim.zone_stats().len())
        .map(|i| AppendCsv::new(out.join(format!("InOut_{i}.csv")), ZONE_CSV_HEADER))
        .collect();
    let asked = opts.checkpoints.on() || opts.checkpoints.restart.is_some();
    let mut ckpt = if asked && !sim.writes_checkpoints() {
        let why = format!(
            "checkpoints and restarts: the {} backend keeps no checkpoints yet",
            sim.backend_name()
        );
        if !opts.checkpoints.optional || opts.checkpoints.restart.is_some() {
            return Err(CliError::BadInput(format!("{why}; run with --backend cpu")));
        }
        tracing::warn!("{why}: the run writes none");
        Checkpointer::new(&CheckpointOptions::default(), &opts.scene, out)
    } else {
        Checkpointer::new(&opts.checkpoints, &opts.scene, out)
    };
    let snapshot = |sim: &mut Box<dyn Backend>, pvd: &mut Vec<(f64, String)>| -> Result<(), CliError> {
        if opts.no_snapshots {
            return Ok(());
        }
        let k = pvd.len();
        let t = sim.time();
        for subset in [Subset::Fluid, Subset::Bound] {
            let name = format!("{}_{k:04}.vtu", subset.stem());
            let path = out.join("parts").join(&name);
            let parts = sim.particles().map_err(|e| CliError::Numerical(e.to_string()))?;
            write_snapshot(&path, parts, subset, t, &eos, p.save_pos_double).map_err(|e| io_err(&path, e))?;
        }
        pvd.push((t, format!("{:04}", k)));
        tracing::info!(part = k, time = t, steps = sim.steps(), "snapshot");
        Ok(())
    };
    let gauges = |sim: &mut Box<dyn Backend>,
                  files: &mut Vec<AppendCsv>,
                  clocks: &mut Vec<GaugeClock>|
     -> Result<(), CliError> {
        let t = sim.time();
        let due: Vec<usize> = (0..scene.gauges.len())
            .filter(|&i| clocks[i].compute_due(&scene.gauges[i].timing, t))
            .collect();
        if due.is_empty() {
            return Ok(());
        }
        let defs: Vec<_> = due.iter().map(|&i| scene.gauges[i].clone()).collect();
        let values = sim.measure(&defs).map_err(|e| CliError::Numerical(e.to_string()))?;
        for (k, &i) in due.iter().enumerate() {
            if clocks[i].output_due(&scene.gauges[i].timing, t) {
                files[i].push(row(&scene.gauges[i], t, &values[k]));
            }
        }
        Ok(())
    };
    let flush = |files: &mut Vec<AppendCsv>, zone_csv: &mut Vec<AppendCsv>| -> Result<(), CliError> {
        for (f, g) in files.iter_mut().zip(&scene.gauges) {
            if g.timing.output {
                f.flush()
                    .map_err(|e| CliError::Other(format!("gauge {}: {e}", g.name)))?;
            }
        }
        for f in zone_csv.iter_mut() {
            f.flush().map_err(|e| io_err(f.path(), e))?;
        }
        Ok(())
    };
    let zone_row = |sim: &dyn Backend, csv: &mut Vec<AppendCsv>| {
        let m = sim.constants().mass_fluid;
        for (c, z) in csv.iter_mut().zip(sim.zone_stats()) {
            c.push(format!(
                "{:.6};{};{};{};{};{:.6e};{:.6e};{:.6};{:.6}",
                sim.time(),
                z.created,
                z.removed,
                z.to_fluid,
                z.from_fluid,
                z.to_fluid as f64 * m,
                z.from_fluid as f64 * m,
                z.zsurf,
                z.eta_measured
            ));
        }
    };

    let mut st = match &opts.checkpoints.restart {
        Some(from) => {
            let mut st = ckpt.restart(from, &mut sim, &mut files, &mut zone_csv)?;
            // What falls due at the checkpoint's instant under this run's gauge ends: nothing
            // when it ran before the checkpoint, the samples a run that ended there left for
            // past its end when this one runs on (`--tmax`).
            gauges(&mut sim, &mut files, &mut st.clocks)?;
            tracing::info!(
                checkpoint = %st.resumed.last().map_or("", |r| r.checkpoint.as_str()),
                time = sim.time(),
                steps = sim.steps(),
                "run resumes"
            );
            st
        }
        None => {
            let mut st = LoopState::start(scene, sim.fluid_mass(), ckpt.first());
            gauges(&mut sim, &mut files, &mut st.clocks)?;
            snapshot(&mut sim, &mut st.pvd)?;
            zone_row(sim.as_ref(), &mut zone_csv);
            flush(&mut files, &mut zone_csv)?;
            st
        }
    };
    let pvd_files = |pvd: &[(f64, String)]| -> Result<(), CliError> {
        if opts.no_snapshots {
            return Ok(());
        }
        for subset in [Subset::Fluid, Subset::Bound] {
            let entries: Vec<(f64, String)> = pvd
                .iter()
                .map(|(t, k)| (*t, format!("parts/{}_{k}.vtu", subset.stem())))
                .collect();
            let path = out.join(format!("{}.pvd", subset.stem()));
            write_pvd(&path, &entries).map_err(|e| io_err(&path, e))?;
        }
        Ok(())
    };
    let mut progress = Progress::new(opts.quiet, p.time_max);
    let loop_start = Instant::now();
    let mut failure = None;
    let mut stopped: Option<&str> = None;
    while sim.time() < p.time_max {
        // Run to the next event (a gauge falling due, a snapshot, the end): a backend may then
        // record many steps at once without missing one.
        let next_gauge = scene
            .gauges
            .iter()
            .zip(&st.clocks)
            .map(|(g, c)| c.next_compute(&g.timing))
            .fold(f64::INFINITY, f64::min);
        let until = next_gauge.min(st.next_out).min(p.time_max);
        if let Err(e) = sim.advance(until) {
            failure = Some(e);
            break;
        }
        gauges(&mut sim, &mut files, &mut st.clocks)?;
        zone_row(sim.as_ref(), &mut zone_csv);
        if sim.time() >= st.next_out || sim.time() >= p.time_max {
            snapshot(&mut sim, &mut st.pvd)?;
            flush(&mut files, &mut zone_csv)?;
            while st.next_out <= sim.time() {
                st.next_out += p.time_out;
            }
        }
        progress.update(sim.time(), p.time_max, sim.steps());
        let suspend = opts
            .control
            .as_ref()
            .is_some_and(|c| c.suspend.load(std::sync::atomic::Ordering::Relaxed));
        if ckpt.due(&st, sim.time(), suspend) {
            flush(&mut files, &mut zone_csv)?;
            pvd_files(&st.pvd)?;
            let at = (wall.elapsed().as_secs_f64(), loop_start.elapsed().as_secs_f64());
            ckpt.write(&mut sim, &mut st, &files, &zone_csv, at)?;
        }
        if let Some(c) = &opts.control {
            (c.progress)(sim.time(), sim.steps());
            if c.cancel.load(std::sync::atomic::Ordering::Relaxed) {
                stopped = Some("cancelled");
                break;
            }
            if suspend {
                stopped = Some("suspended");
                break;
            }
        }
    }
    let loop_s = loop_start.elapsed().as_secs_f64();
    progress.finish();
    if failure.is_some() {
        // Keep the state that failed for inspection.
        snapshot(&mut sim, &mut st.pvd)?;
    }
    flush(&mut files, &mut zone_csv)?;
    // The end of a run with checkpoints is one too: it can be run on (`--restart --tmax`).
    if failure.is_none() && stopped.is_none() && ckpt.at_end() && !ckpt.written_at(sim.steps()) {
        pvd_files(&st.pvd)?;
        let at = (wall.elapsed().as_secs_f64(), loop_s);
        ckpt.write(&mut sim, &mut st, &files, &zone_csv, at)?;
    }
    write_awas_logs(sim.as_ref(), out)?;
    pvd_files(&st.pvd)?;

    let status = match (&failure, stopped) {
        (Some(_), _) => "failed",
        (None, Some(s)) => s,
        (None, None) => "completed",
    };
    let summary = summarise(
        scene,
        sim.as_mut(),
        &st,
        status,
        failure.as_ref().map(|e| e.to_string()),
        (st.wall_s + wall.elapsed().as_secs_f64(), st.loop_s + loop_s),
        threads,
        ckpt.last(),
    );
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).map_err(|e| CliError::Other(e.to_string()))?;
    std::fs::write(&path, json + "\n").map_err(|e| io_err(&path, e))?;
    tracing::info!(
        steps = summary.steps,
        time = summary.time_simulated_s,
        particle_steps_per_s = summary.particle_steps_per_s,
        "run ends"
    );
    match failure {
        Some(e) => {
            tracing::error!("{e}");
            Err(CliError::Numerical(e.to_string()))
        }
        None => Ok(summary),
    }
}

/// AWAS records (`<awas_zsurf><savedata>` > 0), also after a failure.
fn write_awas_logs(sim: &dyn Backend, out: &Path) -> Result<(), CliError> {
    for (mkbound, log) in sim.awas_logs() {
        if log.is_empty() {
            continue;
        }
        let mut csv =
            String::from("time [s];gaugex [m];eta_target [m];eta_measured [m];du [m/s];offset [m];acelimited\n");
        for s in log {
            csv.push_str(&format!(
                "{:.6};{:.6};{:.6e};{:.6e};{:.6e};{:.6e};{}\n",
                s.time,
                s.gauge_x,
                s.eta_target,
                s.eta_measured,
                s.du,
                s.offset,
                u8::from(s.limited)
            ));
        }
        let path = out.join(format!("AWAS_mkbound{mkbound}.csv"));
        std::fs::write(&path, csv).map_err(|e| io_err(&path, e))?;
    }
    Ok(())
}

/// `summary.json` of a run that ended with `status` (the whole run's wall and loop seconds,
/// over all its parts).
#[allow(clippy::too_many_arguments)]
fn summarise(
    scene: &Scene,
    sim: &mut dyn Backend,
    st: &LoopState,
    status: &str,
    error: Option<String>,
    (wall_s, loop_s): (f64, f64),
    threads: usize,
    last_checkpoint: Option<String>,
) -> Summary {
    let p = &scene.params;
    let n_total = scene.n_fluid() + scene.n_boundary();
    let mut warnings = scene.warnings.clone();
    let counts = sim.excluded_counts();
    let n_excluded: usize = counts.values().sum();
    if n_excluded > 0 {
        warnings.push(format!("{n_excluded} fluid particles were excluded: {counts:?}"));
    }
    if sim.dt_raised_count() > 0 {
        warnings.push(format!(
            "the time step was raised to dt_min in {} force evaluations",
            sim.dt_raised_count()
        ));
    }
    let phase_seconds: BTreeMap<String, f64> = sim
        .phase_times()
        .into_iter()
        .map(|(k, d)| (k, d.as_secs_f64()))
        .collect();
    let m = sim.constants().mass_fluid;
    let zones = sim
        .zone_stats()
        .iter()
        .enumerate()
        .map(|(index, z)| {
            let finite = |v: f64| v.is_finite().then_some(v);
            ZoneSummary {
                index,
                created: z.created,
                removed: z.removed,
                buffer_to_fluid: z.to_fluid,
                fluid_to_buffer: z.from_fluid,
                mass_in_kg: z.to_fluid as f64 * m,
                mass_out_kg: z.from_fluid as f64 * m,
                zsurf_m: finite(z.zsurf),
                eta_measured_m: finite(z.eta_measured),
                gauge_offset_m: finite(z.gauge_offset),
            }
        })
        .collect();
    Summary {
        scene: scene.file.clone(),
        status: status.into(),
        error,
        dim: if scene.three_d { 3 } else { 2 },
        dp: scene.dp,
        h: scene.h,
        c0: scene.c0,
        n_fluid: scene.n_fluid(),
        n_boundary: scene.n_boundary(),
        n_fluid_final: sim.particles().map(|p| p.n_fluid()).unwrap_or(0),
        steps: sim.steps(),
        time_simulated_s: sim.time(),
        wall_s,
        loop_s,
        particle_steps_per_s: n_total as f64 * sim.steps() as f64 / loop_s.max(1e-12),
        threads,
        backend: sim.backend_name().into(),
        device: sim.device_name(),
        step_algorithm: match p.step_algorithm {
            StepAlgorithm::Symplectic => "symplectic".into(),
            StepAlgorithm::Verlet => "verlet".into(),
        },
        fluid_mass_initial_kg: st.mass0,
        fluid_mass_final_kg: sim.fluid_mass(),
        excluded: counts.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
        dt_min_raised_steps: sim.dt_raised_count(),
        snapshots: st.pvd.len(),
        phase_seconds,
        zones,
        restarts: st.resumed.len(),
        resumed_from_s: st.resumed.last().map(|r| r.time_s),
        resumed: st.resumed.clone(),
        last_checkpoint,
        warnings,
    }
}
