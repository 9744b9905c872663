//! `surfzone bench-load`: the server under load on loopback (issue 43). For `seconds`, at once:
//! `sessions` coupled sessions exchanging windows as fast as SPH runs them, `jobs` queued jobs,
//! status calls at `status_rate` a second, and one more peer that, from a third of the run on,
//! sends a window on its stream and then stalls (sends no more, reads no answer). Reported: errors, jobs lost, window and status-call
//! latencies (p50, p99), the stalled peer's effect (the others' window rate with it), and the
//! process's peak resident memory. A benchmark, not a test: nothing here is asserted.

use crate::demo::percentile;
use crate::error::CliError;
use crate::scenes::open_box::small_coupled_box;
use crate::serve::{ServeOptions, start};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use surfzone_client::{ConnectOptions, JobsClient, Participant, proto};

#[derive(Debug, Clone)]
pub struct LoadOptions {
    pub seconds: f64,
    pub sessions: usize,
    pub jobs: usize,
    pub status_rate: f64,
    pub threads: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct LoadReport {
    pub seconds: f64,
    pub sessions: usize,
    pub windows: usize,
    pub window_p50_ms: f64,
    pub window_p99_ms: f64,
    pub jobs_submitted: usize,
    pub jobs_completed: usize,
    pub jobs_queued_or_running: usize,
    pub jobs_lost: usize,
    pub status_calls: usize,
    pub status_rate: f64,
    pub status_p50_ms: f64,
    pub status_p99_ms: f64,
    pub errors: usize,
    pub first_errors: Vec<String>,
    /// Windows a second of the sessions before and while the stalled peer holds its stream.
    pub window_rate_before_stall: f64,
    pub window_rate_during_stall: f64,
    pub peak_rss_mb: f64,
}

/// The process's peak resident set (VmHWM), in MB.
pub fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|k| k.parse::<f64>().ok()))
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn handshake(p: &mut Participant, opened: &proto::OpenSessionReply) -> Result<(), surfzone_client::Error> {
    let mut c = opened.constants.unwrap_or_default();
    c.frame = Some(proto::Frame {
        x_offset: 0.0,
        datum: proto::VerticalDatum::Swl as i32,
    });
    p.handshake(proto::HandshakeRequest {
        constants: Some(c),
        tick_seconds: 1e-6,
        // Windows of 10 ms of simulated time; the run far longer than the benchmark.
        window_ticks: 10_000,
        end_tick: 1_000_000_000,
        ..Default::default()
    })
    .map(drop)
}

struct Shared {
    stop: AtomicBool,
    errors: AtomicUsize,
    first_errors: Mutex<Vec<String>>,
    /// (seconds since the start, latency in s) of each window.
    windows: Mutex<Vec<(f64, f64)>>,
    status: Mutex<Vec<f64>>,
}

impl Shared {
    fn error(&self, e: impl std::fmt::Display) {
        self.errors.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut v) = self.first_errors.lock()
            && v.len() < 10
        {
            v.push(e.to_string());
        }
    }
}

pub fn bench_load(o: &LoadOptions) -> Result<LoadReport, CliError> {
    let other = CliError::Other;
    let dir = std::env::temp_dir().join(format!("surfzone-bench-load-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut so = ServeOptions::loopback(dir.join("data"), o.threads).map_err(other)?;
    so.zenoh_listen.clear();
    so.limits.sessions = so.limits.sessions.max(o.sessions + 2);
    so.limits.sessions_per_tenant = so.limits.sessions;
    so.limits.queued_per_tenant = so.limits.queued_per_tenant.max(o.jobs + 1);
    let srv = start(so).map_err(other)?;
    let url = srv.url();
    let t = Duration::from_secs(60);
    let shared = Arc::new(Shared {
        stop: AtomicBool::new(false),
        errors: AtomicUsize::new(0),
        first_errors: Mutex::new(Vec::new()),
        windows: Mutex::new(Vec::new()),
        status: Mutex::new(Vec::new()),
    });
    let start_at = Instant::now();
    // The jobs, queued at once.
    let jobs = JobsClient::connect_with(&url, t, ConnectOptions::default()).map_err(|e| other(e.to_string()))?;
    let job_scene = crate::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), 0.1, 0.05, "");
    let mut ids = Vec::new();
    for k in 0..o.jobs {
        match jobs.submit(proto::SubmitRequest {
            scene_name: format!("load{k}.xml"),
            scene_xml: job_scene.clone(),
            ..Default::default()
        }) {
            Ok(id) => ids.push(id),
            Err(e) => shared.error(format!("submit: {e}")),
        }
    }
    let mut handles = Vec::new();
    for k in 0..o.sessions {
        let (sh, url, scene) = (shared.clone(), url.clone(), small_coupled_box(0.04, 0.6, 1000.0));
        handles.push(std::thread::spawn(move || {
            let run = || -> Result<(), surfzone_client::Error> {
                let mut p = Participant::connect_with(&url, t, ConnectOptions::default())?;
                let opened = p.open_session(&scene, vec![], &format!("load{k}"), t)?;
                handshake(&mut p, &opened)?;
                while !sh.stop.load(Ordering::Relaxed) {
                    p.write_zone(0, p.still_samples(0));
                    let w0 = Instant::now();
                    p.advance()?;
                    let at = start_at.elapsed().as_secs_f64();
                    if let Ok(mut v) = sh.windows.lock() {
                        v.push((at, w0.elapsed().as_secs_f64()));
                    }
                }
                p.finalize().map(drop)
            };
            if let Err(e) = run() {
                sh.error(format!("session {k}: {e}"));
            }
        }));
    }
    // Status calls at the rate asked, over the jobs' ids.
    {
        let (sh, url, ids) = (shared.clone(), url.clone(), ids.clone());
        let rate = o.status_rate;
        handles.push(std::thread::spawn(move || {
            let Ok(c) = JobsClient::connect_with(&url, t, ConnectOptions::default()) else {
                return sh.error("status client: cannot connect");
            };
            let gap = Duration::from_secs_f64(1.0 / rate.max(1e-3));
            let mut next = Instant::now();
            let mut k = 0;
            while !sh.stop.load(Ordering::Relaxed) && !ids.is_empty() {
                let s0 = Instant::now();
                match c.status(&ids[k % ids.len()]) {
                    Ok(_) => {
                        if let Ok(mut v) = sh.status.lock() {
                            v.push(s0.elapsed().as_secs_f64());
                        }
                    }
                    Err(e) => sh.error(format!("status: {e}")),
                }
                k += 1;
                next += gap;
                if let Some(d) = next.checked_duration_since(Instant::now()) {
                    std::thread::sleep(d);
                }
            }
        }));
    }
    // The stalled peer: from a third of the run, a window stream opened and then neither fed
    // nor read.
    let stall_from = o.seconds / 3.0;
    {
        let (sh, url, scene) = (shared.clone(), url.clone(), small_coupled_box(0.04, 0.6, 1000.0));
        handles.push(std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs_f64(stall_from));
            let run = || -> Result<(), String> {
                let mut p = Participant::connect_with(&url, t, ConnectOptions::default()).map_err(|e| e.to_string())?;
                let opened = p
                    .open_session(&scene, vec![], "stalled", t)
                    .map_err(|e| e.to_string())?;
                handshake(&mut p, &opened).map_err(|e| e.to_string())?;
                p.write_zone(0, p.still_samples(0));
                p.advance().map_err(|e| e.to_string())?;
                let (t0, t1) = p.window_span();
                let next = proto::WindowInput {
                    session: opened.session.clone(),
                    window: 1,
                    start_tick: t0,
                    end_tick: t1,
                    zones: vec![proto::ZoneInput {
                        zone: 0,
                        samples: p.still_samples(0),
                    }],
                    ..Default::default()
                };
                let rt = tokio::runtime::Builder::new_current_thread()
                    .enable_all()
                    .build()
                    .map_err(|e| e.to_string())?;
                rt.block_on(async {
                    let ch = tonic::transport::Endpoint::from_shared(url.clone())
                        .map_err(|e| e.to_string())?
                        .connect()
                        .await
                        .map_err(|e| e.to_string())?;
                    let mut c = proto::coupling_client::CouplingClient::new(ch);
                    let (tx, rx) = tokio::sync::mpsc::channel::<proto::WindowInput>(1);
                    let _ = tx.send(next).await;
                    let _stream = c
                        .exchange(tokio_stream::wrappers::ReceiverStream::new(rx))
                        .await
                        .map_err(|e| e.to_string())?;
                    // Window 1 sent, its answer never read, the stream held open until the
                    // benchmark ends.
                    while !sh.stop.load(Ordering::Relaxed) {
                        tokio::time::sleep(Duration::from_millis(100)).await;
                    }
                    drop(tx);
                    Ok::<(), String>(())
                })
            };
            if let Err(e) = run() {
                sh.error(format!("stalled peer: {e}"));
            }
        }));
    }
    std::thread::sleep(Duration::from_secs_f64(o.seconds));
    shared.stop.store(true, Ordering::Relaxed);
    for h in handles {
        let _ = h.join();
    }
    let elapsed = start_at.elapsed().as_secs_f64();
    // Every job submitted is still known to the server, in a state it can be in.
    let listed = jobs.list().map_err(|e| other(e.to_string()))?;
    let state = |id: &str| listed.iter().find(|j| j.id == id).map(|j| j.state);
    let completed = ids
        .iter()
        .filter(|id| state(id) == Some(proto::JobState::Completed as i32))
        .count();
    let waiting = ids
        .iter()
        .filter(|id| {
            matches!(state(id), Some(s) if s == proto::JobState::Queued as i32 || s == proto::JobState::Running as i32)
        })
        .count();
    let lost = ids.len() - completed - waiting;
    let windows = shared.windows.lock().map(|v| v.clone()).unwrap_or_default();
    let rate_in = |a: f64, b: f64| windows.iter().filter(|(t, _)| *t >= a && *t < b).count() as f64 / (b - a).max(1e-9);
    let mut wl: Vec<f64> = windows.iter().map(|(_, l)| l * 1e3).collect();
    let mut sl: Vec<f64> = shared
        .status
        .lock()
        .map(|v| v.iter().map(|l| l * 1e3).collect())
        .unwrap_or_default();
    let report = LoadReport {
        seconds: elapsed,
        sessions: o.sessions,
        windows: wl.len(),
        window_p50_ms: percentile(&mut wl, 0.5),
        window_p99_ms: percentile(&mut wl, 0.99),
        jobs_submitted: ids.len(),
        jobs_completed: completed,
        jobs_queued_or_running: waiting,
        jobs_lost: lost,
        status_calls: sl.len(),
        status_rate: sl.len() as f64 / elapsed,
        status_p50_ms: percentile(&mut sl, 0.5),
        status_p99_ms: percentile(&mut sl, 0.99),
        errors: shared.errors.load(Ordering::Relaxed),
        first_errors: shared.first_errors.lock().map(|v| v.clone()).unwrap_or_default(),
        window_rate_before_stall: rate_in(stall_from * 0.25, stall_from),
        window_rate_during_stall: rate_in(stall_from + 1.0, o.seconds),
        peak_rss_mb: peak_rss_mb(),
    };
    srv.stop().map_err(other)?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(report)
}
