//! A coupling session: one SPH run on its own worker thread, driven window by window by a
//! peer. Network tasks send it commands ([`Command`]) and never touch its particles; between
//! commands it waits at most the session's timeout, after which it fails and frees the run.

use crate::output::append_csv::AppendCsv;
use crate::output::gauge_csv::{gauge_file, row};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use surfzone_engine::gauges::{GaugeClock, GaugeValue};
use surfzone_engine::zones::{CoupledSample, VelocityMode, ZsurfMode};
use surfzone_engine::{Backend, Scene};
use surfzone_proto::v1 as pb;
use tokio::sync::oneshot;
use tonic::Status;

pub enum Command {
    Handshake(
        pb::HandshakeRequest,
        oneshot::Sender<Result<pb::HandshakeReply, Status>>,
    ),
    Window(pb::WindowInput, oneshot::Sender<Result<pb::WindowOutput, Status>>),
    Close(oneshot::Sender<pb::SessionState>),
}

/// The constants a scene's session runs with, and its coupled zones' layouts.
pub fn describe(scene: &Scene) -> Result<(pb::Constants, Vec<pb::ZoneLayout>), String> {
    let inout = scene.inout.as_ref().ok_or(
        "the scene has no <inout> zones: a coupling session needs a zone with <imposevelocity mode=\"coupled\">",
    )?;
    let mut zones = Vec::new();
    let mut depth_swl: Option<(f64, f64)> = None;
    for (k, d) in inout.zones.iter().enumerate() {
        let VelocityMode::Coupled(c) = &d.velocity else {
            continue;
        };
        match depth_swl {
            None => depth_swl = Some((c.depth, c.swl)),
            Some((dd, ss)) if (dd - c.depth).abs() > 1e-9 || (ss - c.swl).abs() > 1e-9 => {
                return Err(format!(
                    "coupled zone {k}: depth {} and swl {} differ from the first coupled zone's ({dd}, {ss})",
                    c.depth, c.swl
                ));
            }
            _ => {}
        }
        zones.push(pb::ZoneLayout {
            zone: k as u32,
            name: format!("inout{k}"),
            origin_x: d.origin.x,
            origin_y: d.origin.y,
            origin_z: d.origin.z,
            normal_x: d.normal.x,
            normal_y: d.normal.y,
            normal_z: d.normal.z,
            section: c.section.clone(),
            z: c.z.clone(),
            eta_xi: c.eta_xi.clone(),
            takes_eta: d.zsurf == ZsurfMode::Coupled,
            takes_w: true,
            absorbing_rate: d.absorbing.map_or(0.0, |a| a.rate(scene.gravity.z.abs())),
            velocity_xi: c.xi.clone(),
        });
    }
    let Some((depth, swl)) = depth_swl else {
        return Err("the scene has no zone with <imposevelocity mode=\"coupled\">".into());
    };
    let constants = pb::Constants {
        g: scene.gravity.length(),
        rho0: scene.rho0,
        depth,
        swl,
        frame: Some(pb::Frame {
            x_offset: 0.0,
            datum: pb::VerticalDatum::Bed as i32,
        }),
    };
    Ok((constants, zones))
}

/// What a session runs with.
pub struct SessionConfig {
    pub id: String,
    pub scene: Scene,
    pub constants: pb::Constants,
    pub zones: Vec<pb::ZoneLayout>,
    pub timeout: Duration,
    pub out: PathBuf,
    pub threads: usize,
}

/// The clock and window size a handshake fixed.
struct Clock {
    tick: f64,
    window_ticks: i64,
    end_tick: i64,
    windows: u64,
    feedback: Vec<pb::FeedbackPoints>,
}

fn invalid(msg: impl Into<String>) -> Status {
    Status::invalid_argument(msg.into())
}

/// Refuses a peer's constants that differ from the scene's (relative 1e-9 on g and ρ0, 1e-6 m
/// on depth and swl: the peers must agree, not nearly agree).
fn check_constants(ours: &pb::Constants, theirs: Option<&pb::Constants>) -> Result<(), Status> {
    let Some(c) = theirs else {
        return Err(invalid("constants: missing (g, rho0, depth, swl, frame are required)"));
    };
    let rel = |name: &str, a: f64, b: f64| -> Result<(), Status> {
        if !b.is_finite() || ((a - b) / a).abs() > 1e-9 {
            return Err(invalid(format!(
                "constants.{name}: the peer's {b} differs from the scene's {a}"
            )));
        }
        Ok(())
    };
    rel("g", ours.g, c.g)?;
    rel("rho0", ours.rho0, c.rho0)?;
    for (name, a, b) in [("depth", ours.depth, c.depth), ("swl", ours.swl, c.swl)] {
        if !b.is_finite() || (a - b).abs() > 1e-6 {
            return Err(invalid(format!(
                "constants.{name}: the peer's {b} m differs from the scene's {a} m"
            )));
        }
    }
    match &c.frame {
        None => return Err(invalid("constants.frame: missing")),
        Some(f) => {
            if !f.x_offset.is_finite() {
                return Err(invalid("constants.frame.x_offset: not a finite number"));
            }
            if !matches!(
                pb::VerticalDatum::try_from(f.datum),
                Ok(pb::VerticalDatum::Bed | pb::VerticalDatum::Swl)
            ) {
                return Err(invalid("constants.frame.datum: must be BED or SWL"));
            }
        }
    }
    Ok(())
}

/// The session's gauge records: the scene's gauges in `surfzone run`'s CSV layout, a row at
/// every computed value.
struct Recorder {
    files: Vec<AppendCsv>,
    clocks: Vec<GaugeClock>,
}

impl Recorder {
    fn sample(&mut self, scene: &Scene, sim: &mut dyn Backend) -> Result<Vec<GaugeValue>, String> {
        let t = sim.time();
        let due: Vec<usize> = (0..scene.gauges.len())
            .filter(|&i| self.clocks[i].compute_due(&scene.gauges[i].timing, t))
            .collect();
        if due.is_empty() {
            return Ok(Vec::new());
        }
        let defs: Vec<_> = due.iter().map(|&i| scene.gauges[i].clone()).collect();
        let values = sim.measure(&defs).map_err(|e| e.to_string())?;
        // A session records every value it computes (the peer sees them per window too).
        for (k, &i) in due.iter().enumerate() {
            self.files[i].push(row(&scene.gauges[i], t, &values[k]));
        }
        Ok(values)
    }

    fn next_due(&self, scene: &Scene) -> f64 {
        scene
            .gauges
            .iter()
            .zip(&self.clocks)
            .map(|(g, c)| c.next_compute(&g.timing))
            .fold(f64::INFINITY, f64::min)
    }

    /// Where the records stand (rows buffered, clocks), to come back to with `rewind`; rows are
    /// flushed only when the session ends, so a mark stays valid until then.
    fn mark(&self) -> (Vec<usize>, Vec<GaugeClock>) {
        (
            self.files.iter().map(AppendCsv::buffered).collect(),
            self.clocks.clone(),
        )
    }

    fn rewind(&mut self, (rows, clocks): &(Vec<usize>, Vec<GaugeClock>)) {
        for (f, &n) in self.files.iter_mut().zip(rows) {
            f.truncate(n);
        }
        self.clocks.clone_from(clocks);
    }

    fn flush(&mut self, scene: &Scene) -> Result<(), String> {
        for (f, g) in self.files.iter_mut().zip(&scene.gauges) {
            f.flush().map_err(|e| format!("gauge {}: {e}", g.name))?;
        }
        Ok(())
    }
}

/// The session's record of the window it answered last (a re-sent window is answered from it).
struct Last {
    window: u64,
    output: pb::WindowOutput,
}

/// An implicit coupling's checkpoint (a window sent with `checkpoint = true`): the run and its
/// gauge records as they were at the window's start, and the iteration run from it last. A
/// further iteration of the window returns to it; the next window accepts the last iteration
/// and drops it.
struct WindowCheckpoint {
    window: u64,
    state: Box<dyn std::any::Any + Send>,
    rec: (Vec<usize>, Vec<GaugeClock>),
    iteration: u32,
}

/// Checks that `w` may run as the next iteration of the checkpointed window.
fn check_iteration(cp: Option<&WindowCheckpoint>, w: &pb::WindowInput) -> Result<(), Status> {
    match cp {
        Some(c) if c.window == w.window => {
            if w.iteration == c.iteration + 1 {
                Ok(())
            } else {
                Err(Status::failed_precondition(format!(
                    "iteration: window {} has run iteration {}; the next is {} (or a re-send of {})",
                    w.window,
                    c.iteration,
                    c.iteration + 1,
                    c.iteration
                )))
            }
        }
        _ => Err(Status::failed_precondition(format!(
            "iteration: window {} was run without a checkpoint, so it cannot be iterated (send it with checkpoint = true)",
            w.window
        ))),
    }
}

/// Changes the shared state (a poisoned lock leaves it as it was).
fn update(state: &Mutex<pb::SessionState>, f: impl FnOnce(&mut pb::SessionState)) {
    if let Ok(mut s) = state.lock() {
        f(&mut s);
    }
}

/// Runs a session until it is closed, fails or times out.
pub fn worker(cfg: SessionConfig, rx: Receiver<Command>, state: Arc<Mutex<pb::SessionState>>) {
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(cfg.threads).build() {
        Ok(p) => p,
        Err(e) => {
            update(&state, |s| fail(s, format!("cannot start the session's threads: {e}")));
            return;
        }
    };
    let id = cfg.id.clone();
    let st = state.clone();
    let (result, rx) = pool.install(move || (run_session(&cfg, &rx, &st), rx));
    if let Err(e) = result {
        tracing::warn!(session = %id, "session failed: {e}");
        update(&state, |s| fail(s, e));
    }
    // Commands still queued get the final state.
    while let Ok(c) = rx.try_recv() {
        answer_dead(c, &state);
    }
}

fn fail(s: &mut pb::SessionState, e: String) {
    s.status = pb::SessionStatus::Failed as i32;
    s.error = e;
}

/// Answers a command that arrives after the session ended.
pub fn answer_dead(c: Command, state: &Mutex<pb::SessionState>) {
    let st = state.lock().map(|s| s.clone()).unwrap_or_default();
    let why = || Status::failed_precondition(format!("session {}: ended ({})", st.session, describe_state(&st)));
    match c {
        Command::Handshake(_, r) => {
            let _ = r.send(Err(why()));
        }
        Command::Window(_, r) => {
            let _ = r.send(Err(why()));
        }
        Command::Close(r) => {
            let _ = r.send(st.clone());
        }
    }
}

/// True for the states a session does not leave.
pub(crate) fn terminal(s: &pb::SessionState) -> bool {
    [
        pb::SessionStatus::Failed,
        pb::SessionStatus::Closed,
        pb::SessionStatus::Finished,
    ]
    .iter()
    .any(|x| *x as i32 == s.status)
}

pub fn describe_state(s: &pb::SessionState) -> String {
    let name = pb::SessionStatus::try_from(s.status)
        .map(|x| x.as_str_name().trim_start_matches("SESSION_STATUS_").to_lowercase())
        .unwrap_or_else(|_| "unknown".into());
    if s.error.is_empty() {
        name
    } else {
        format!("{name}: {}", s.error)
    }
}

fn run_session(cfg: &SessionConfig, rx: &Receiver<Command>, state: &Mutex<pb::SessionState>) -> Result<(), String> {
    let scene = &cfg.scene;
    std::fs::create_dir_all(&cfg.out).map_err(|e| format!("{}: {e}", cfg.out.display()))?;
    // The scene's backend (`<execution><surfzone><backend>`), else the CPU.
    let (choice, adapter) = crate::backends::backend_for(scene, None, None);
    let mut sim = crate::backends::open_backend(scene, choice, adapter.as_deref()).map_err(|e| e.to_string())?;
    let mut rec = Recorder {
        files: scene.gauges.iter().map(|g| gauge_file(&cfg.out, g)).collect(),
        clocks: vec![GaugeClock::new(); scene.gauges.len()],
    };
    rec.sample(scene, sim.as_mut())?;
    let mut clock: Option<Clock> = None;
    let mut last: Option<Last> = None;
    let mut sph_seconds = 0.0;
    let mut exchange_windows = 0u64;
    let mut iterations = 0u64;
    let mut checkpoint: Option<WindowCheckpoint> = None;
    let outcome = loop {
        let cmd = match rx.recv_timeout(cfg.timeout) {
            Ok(c) => c,
            Err(RecvTimeoutError::Timeout) => {
                break Err(format!(
                    "no message from the peer for {} ms (the session's timeout): the session failed and its run was freed",
                    cfg.timeout.as_millis()
                ));
            }
            Err(RecvTimeoutError::Disconnected) => break Err("the server is shutting down".into()),
        };
        match cmd {
            Command::Handshake(req, reply) => {
                let r = handshake(cfg, &req);
                if let Ok(c) = &r {
                    clock = Some(Clock {
                        tick: req.tick_seconds,
                        window_ticks: req.window_ticks,
                        end_tick: req.end_tick,
                        windows: c.windows,
                        feedback: req.feedback.clone(),
                    });
                    last = None;
                    checkpoint = None;
                    update(state, |s| s.status = pb::SessionStatus::Ready as i32);
                }
                let _ = reply.send(r);
            }
            Command::Window(w, reply) => {
                let Some(ck) = &clock else {
                    let _ = reply.send(Err(Status::failed_precondition("window before the handshake")));
                    continue;
                };
                // A re-send of the window (and iteration) answered last: from the record.
                if let Some(l) = &last
                    && l.window == w.window
                    && l.output.iteration == w.iteration
                {
                    let mut out = l.output.clone();
                    out.attempt = w.attempt;
                    out.replayed = true;
                    let _ = reply.send(Ok(out));
                    continue;
                }
                let iterating = last.as_ref().is_some_and(|l| l.window == w.window);
                let expected = if iterating {
                    w.window
                } else {
                    last.as_ref().map_or(0, |l| l.window + 1)
                };
                if let Err(s) = check_window(cfg, ck, &w, expected) {
                    let _ = reply.send(Err(s));
                    continue;
                }
                if iterating {
                    // Implicit coupling: back to the window's start, to run it with new samples.
                    if let Err(s) = check_iteration(checkpoint.as_ref(), &w) {
                        let _ = reply.send(Err(s));
                        continue;
                    }
                    if let Some(cp) = &checkpoint {
                        if let Err(e) = sim.restore_state(cp.state.as_ref()) {
                            let _ = reply.send(Err(Status::internal(e.clone())));
                            break Err(e);
                        }
                        rec.rewind(&cp.rec);
                    }
                } else {
                    if w.iteration != 0 {
                        let _ = reply.send(Err(invalid(format!(
                            "iteration: window {} is new, so its first run is iteration 0, got {}",
                            w.window, w.iteration
                        ))));
                        continue;
                    }
                    // The next window accepts the last iteration of the one before.
                    checkpoint = None;
                    if w.checkpoint {
                        match sim.save_state() {
                            Some(state) => {
                                checkpoint = Some(WindowCheckpoint {
                                    window: w.window,
                                    state,
                                    rec: rec.mark(),
                                    iteration: 0,
                                })
                            }
                            None => {
                                let _ = reply.send(Err(Status::failed_precondition(format!(
                                    "checkpoint: the session runs on the {} backend, which keeps no window checkpoints yet: implicit coupling (iterated windows) runs on the CPU",
                                    sim.backend_name()
                                ))));
                                continue;
                            }
                        }
                    }
                }
                update(state, |s| s.status = pb::SessionStatus::Running as i32);
                match run_window(cfg, ck, &w, sim.as_mut(), &mut rec) {
                    Ok(out) => {
                        sph_seconds += out.sph_seconds;
                        if iterating {
                            iterations += 1;
                            if let Some(cp) = checkpoint.as_mut() {
                                cp.iteration = w.iteration;
                            }
                        } else {
                            exchange_windows += 1;
                        }
                        let (done, tick, time, steps) = (w.window + 1, w.end_tick, sim.time(), sim.steps());
                        update(state, |s| {
                            s.windows_done = done;
                            s.tick = tick;
                            s.time_s = time;
                            s.sph_steps = steps;
                            if done == ck.windows {
                                s.status = pb::SessionStatus::Finished as i32;
                            }
                        });
                        last = Some(Last {
                            window: w.window,
                            output: out.clone(),
                        });
                        let _ = reply.send(Ok(out));
                    }
                    Err(e) => {
                        let _ = reply.send(Err(Status::aborted(e.clone())));
                        break Err(e);
                    }
                }
            }
            Command::Close(reply) => {
                update(state, |s| {
                    if s.status != pb::SessionStatus::Failed as i32 {
                        s.status = pb::SessionStatus::Closed as i32;
                    }
                });
                rec.flush(scene)?;
                write_summary(cfg, sim.as_ref(), (exchange_windows, iterations), sph_seconds, None)?;
                let _ = reply.send(state.lock().map(|s| s.clone()).unwrap_or_default());
                return Ok(());
            }
        }
    };
    rec.flush(scene)?;
    write_summary(
        cfg,
        sim.as_ref(),
        (exchange_windows, iterations),
        sph_seconds,
        outcome.as_ref().err(),
    )?;
    outcome
}

fn write_summary(
    cfg: &SessionConfig,
    sim: &dyn Backend,
    (windows, iterations): (u64, u64),
    sph_seconds: f64,
    error: Option<&String>,
) -> Result<(), String> {
    let zones: Vec<serde_json::Value> = sim
        .zone_stats()
        .iter()
        .enumerate()
        .map(|(i, z)| {
            let m = sim.constants().mass_fluid;
            serde_json::json!({
                "index": i,
                "created": z.created,
                "removed": z.removed,
                "mass_in_kg": z.to_fluid as f64 * m,
                "mass_out_kg": z.from_fluid as f64 * m,
            })
        })
        .collect();
    let summary = serde_json::json!({
        "session": cfg.id,
        "scene": cfg.scene.file,
        "n_fluid": cfg.scene.n_fluid(),
        "n_boundary": cfg.scene.n_boundary(),
        "status": if error.is_some() { "failed" } else { "completed" },
        "error": error,
        "windows": windows,
        "iterations": iterations,
        "steps": sim.steps(),
        "time_simulated_s": sim.time(),
        "sph_seconds": sph_seconds,
        "fluid_mass_final_kg": sim.fluid_mass(),
        "zones": zones,
    });
    let path = cfg.out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))
}

fn handshake(cfg: &SessionConfig, req: &pb::HandshakeRequest) -> Result<pb::HandshakeReply, Status> {
    check_constants(&cfg.constants, req.constants.as_ref())?;
    if !(req.tick_seconds > 0.0 && req.tick_seconds.is_finite()) {
        return Err(invalid(format!("tick_seconds: must be > 0, got {}", req.tick_seconds)));
    }
    if req.window_ticks <= 0 {
        return Err(invalid(format!("window_ticks: must be > 0, got {}", req.window_ticks)));
    }
    if req.end_tick <= 0 {
        return Err(invalid(format!("end_tick: must be > 0, got {}", req.end_tick)));
    }
    let dt = cfg.scene.params.dt_min.unwrap_or(0.0);
    if (req.window_ticks as f64 * req.tick_seconds) < dt {
        return Err(invalid(format!(
            "window_ticks: a window of {} s is shorter than the scene's minimum time step {dt} s",
            req.window_ticks as f64 * req.tick_seconds
        )));
    }
    for (i, f) in req.feedback.iter().enumerate() {
        if !cfg.zones.iter().any(|z| z.zone == f.zone) {
            return Err(invalid(format!(
                "feedback[{i}].zone: {} is not a coupled zone of the scene",
                f.zone
            )));
        }
        if f.xi.len() > 4096 {
            return Err(invalid(format!(
                "feedback[{i}].xi: {} points, at most 4096",
                f.xi.len()
            )));
        }
        if let Some(j) = f.xi.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(invalid(format!(
                "feedback[{i}].xi[{j}]: {} must be a finite distance ≥ 0 into the fluid",
                f.xi[j]
            )));
        }
    }
    let windows = ((req.end_tick + req.window_ticks - 1) / req.window_ticks) as u64;
    Ok(pb::HandshakeReply {
        zones: cfg.zones.clone(),
        window_ticks: req.window_ticks,
        end_tick: req.end_tick,
        windows,
        leader: "wave-model".into(),
    })
}

/// Checks a window against the clock and the zones' grids; every refusal names the field.
fn check_window(cfg: &SessionConfig, ck: &Clock, w: &pb::WindowInput, expected: u64) -> Result<(), Status> {
    if w.window != expected {
        return Err(Status::failed_precondition(format!(
            "window: expected {expected}{}, got {} (windows must increase one by one)",
            if expected > 0 {
                format!(" (or a re-send of {})", expected - 1)
            } else {
                String::new()
            },
            w.window
        )));
    }
    if w.window >= ck.windows {
        return Err(invalid(format!(
            "window: {} is past the run's last window {}",
            w.window,
            ck.windows - 1
        )));
    }
    let start = w.window as i64 * ck.window_ticks;
    let end = (start + ck.window_ticks).min(ck.end_tick);
    if w.start_tick != start || w.end_tick != end {
        return Err(invalid(format!(
            "start_tick/end_tick: window {} covers ticks [{start}, {end}], got [{}, {}]",
            w.window, w.start_tick, w.end_tick
        )));
    }
    if w.r#final != (w.window + 1 == ck.windows) {
        return Err(invalid(format!(
            "final: window {} of {} is{} the last",
            w.window,
            ck.windows,
            if w.window + 1 == ck.windows { "" } else { " not" }
        )));
    }
    for z in &cfg.zones {
        if !w.zones.iter().any(|i| i.zone == z.zone) {
            return Err(invalid(format!("zones: no samples for coupled zone {}", z.zone)));
        }
    }
    for (zi, input) in w.zones.iter().enumerate() {
        let Some(layout) = cfg.zones.iter().find(|z| z.zone == input.zone) else {
            return Err(invalid(format!(
                "zones[{zi}].zone: {} is not a coupled zone",
                input.zone
            )));
        };
        let s = &input.samples;
        if s.len() < 2 {
            return Err(invalid(format!(
                "zones[{zi}].samples: {} given, at least the window's two ends",
                s.len()
            )));
        }
        if s[0].tick != start || s[s.len() - 1].tick != end {
            return Err(invalid(format!(
                "zones[{zi}].samples: must start at tick {start} and end at {end}, got {} … {}",
                s[0].tick,
                s[s.len() - 1].tick
            )));
        }
        let nu = layout.velocity_xi.len().max(1) * layout.section.len() * layout.z.len();
        for (k, sm) in s.iter().enumerate() {
            let f = |name: &str| format!("zones[{zi}].samples[{k}].{name}");
            if k > 0 && sm.tick <= s[k - 1].tick {
                return Err(invalid(format!(
                    "{}: ticks must increase ({} after {})",
                    f("tick"),
                    sm.tick,
                    s[k - 1].tick
                )));
            }
            if sm.eta.len() != layout.eta_xi.len() {
                return Err(invalid(format!(
                    "{}: {} values, the layout has {} (eta_xi)",
                    f("eta"),
                    sm.eta.len(),
                    layout.eta_xi.len()
                )));
            }
            if sm.u.len() != nu {
                return Err(invalid(format!(
                    "{}: {} values, the layout has {nu} (velocity_xi × section × z)",
                    f("u"),
                    sm.u.len()
                )));
            }
            if !sm.w.is_empty() && sm.w.len() != nu {
                return Err(invalid(format!(
                    "{}: {} values, the layout has {nu} (velocity_xi × section × z) or none",
                    f("w"),
                    sm.w.len()
                )));
            }
            for (name, v) in [("eta", &sm.eta), ("u", &sm.u), ("w", &sm.w)] {
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(invalid(format!("{}[{i}]: {} is not a finite number", f(name), v[i])));
                }
            }
        }
    }
    Ok(())
}

fn run_window(
    cfg: &SessionConfig,
    ck: &Clock,
    w: &pb::WindowInput,
    sim: &mut dyn Backend,
    rec: &mut Recorder,
) -> Result<pb::WindowOutput, String> {
    let scene = &cfg.scene;
    for input in &w.zones {
        let samples = input
            .samples
            .iter()
            .map(|s| CoupledSample {
                t: s.tick as f64 * ck.tick,
                eta: s.eta.clone(),
                u: s.u.clone(),
                w: s.w.clone(),
            })
            .collect();
        sim.push_coupled(input.zone as usize, samples)
            .map_err(|e| format!("zone {}: {e}", input.zone))?;
    }
    let t_end = w.end_tick as f64 * ck.tick;
    let stats0 = sim.zone_stats();
    let steps0 = sim.steps();
    let wall = Instant::now();
    let mut values = Vec::new();
    while sim.time() < t_end {
        let until = rec.next_due(scene).min(t_end);
        Backend::advance(sim, until).map_err(|e| e.to_string())?;
        let v = rec.sample(scene, sim)?;
        if !v.is_empty() {
            values = v;
        }
    }
    let sph_seconds = wall.elapsed().as_secs_f64();
    let m = sim.constants().mass_fluid;
    let stats = sim.zone_stats();
    let t = sim.time();
    let diagnostics = cfg
        .zones
        .iter()
        .map(|z| {
            let k = z.zone as usize;
            let (a, b) = (&stats0[k], &stats[k]);
            let mismatch = sim.zones().and_then(|zs| {
                let d = &zs.defs[k];
                d.absorbing
                    .map(|ab| b.eta_measured - d.target_eta(ab.gauge_dist, t, ab.swl))
            });
            pb::ZoneDiagnostics {
                zone: z.zone,
                to_fluid: b.to_fluid - a.to_fluid,
                from_fluid: b.from_fluid - a.from_fluid,
                created: b.created - a.created,
                removed: b.removed - a.removed,
                mass_in_kg: (b.to_fluid - a.to_fluid) as f64 * m,
                mass_out_kg: (b.from_fluid - a.from_fluid) as f64 * m,
                eta_mismatch: mismatch.unwrap_or(f64::NAN),
            }
        })
        .collect();
    let mut feedback = Vec::with_capacity(ck.feedback.len());
    for f in &ck.feedback {
        let v = sim.zone_feedback(f.zone as usize, &f.xi).map_err(|e| e.to_string())?;
        feedback.push(pb::ZoneFeedback {
            zone: f.zone,
            tick: w.end_tick,
            xi: f.xi.clone(),
            eta: v.iter().map(|p| p[0]).collect(),
            u_surface: v.iter().map(|p| p[1]).collect(),
            w_surface: v.iter().map(|p| p[2]).collect(),
        });
    }
    let gauges = scene
        .gauges
        .iter()
        .zip(values.iter().chain(std::iter::repeat(&GaugeValue::MaxZ(f64::NAN))))
        .map(|(g, v)| pb::GaugeReading {
            name: g.name.clone(),
            value: match v {
                GaugeValue::Swl(p) => p.z,
                GaugeValue::MaxZ(z) => *z,
                GaugeValue::Velocity(u) | GaugeValue::Force(u) => u.x,
            },
        })
        .collect();
    Ok(pb::WindowOutput {
        session: cfg.id.clone(),
        window: w.window,
        attempt: w.attempt,
        start_tick: w.start_tick,
        end_tick: w.end_tick,
        r#final: w.r#final,
        iteration: w.iteration,
        feedback,
        diagnostics,
        gauges,
        sph_steps: sim.steps() - steps0,
        sph_seconds,
        replayed: false,
    })
}
