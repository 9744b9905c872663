//! `surfzone validate fuzz`: no input crashes the server (issue 43). Three targets, each run on
//! seeded random mutations of real-looking inputs:
//!
//! - `scene`: the scene reader on every validation's own scene and the service's scenes,
//!   mutated (bytes changed, spans cut or doubled, numbers made extreme, elements inserted,
//!   truncated). Every outcome must be a scene or a `SceneError` with a place; never a panic,
//!   a case slower than [`SLOW_S`], or a scene over the particle bound the reader was given.
//! - `series`: the data-file readers (the layered piston's CSV, an inlet's velocity series, a
//!   motion file) on mutated files beside their unmutated scenes.
//! - `rpc`: every RPC of a live in-process server (tokens on, tight limits) on random and
//!   mutated messages: out-of-order windows, huge repeated fields, NaN, unknown ids, mutated
//!   scenes. Every call must answer (a status or a reply) within [`SLOW_S`], and nothing in the
//!   process may panic.
//!
//! A failing input is written under `<out>/fuzz_failures/` to be kept as a regression test.
//! Full: 100,000 cases per target; reduced (CI): 1,500 per target (the same harness, fewer
//! cases: a smoke test of the targets, not a search).

mod mutate;
mod readers;
mod rpc;

use crate::report::{Mode, Report, finish, metric};
use std::panic::AssertUnwindSafe;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use surfzone_service::error::CliError;

/// A case slower than this is a hang.
pub const SLOW_S: f64 = 10.0;

/// Panics anywhere in the process while a target runs (the server's threads too).
static PANICS: AtomicUsize = AtomicUsize::new(0);
static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

/// What one target saw.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub cases: usize,
    /// Accepted inputs (a scene read, a call answered OK).
    pub accepted: usize,
    /// Refused with an error that names its place or rule.
    pub refused: usize,
    pub panics: usize,
    pub slow: usize,
    /// Refusals without a place or a rule (an empty message, a bare "error").
    pub unexplained: usize,
    /// Accepted scenes over the particle bound the reader was given.
    pub over_bound: usize,
    pub slowest_s: f64,
    pub wall_s: f64,
}

/// Where failing inputs go.
pub struct Failures {
    dir: std::path::PathBuf,
    kept: usize,
}

impl Failures {
    fn keep(&mut self, target: &str, why: &str, input: &str) {
        if self.kept >= 50 {
            return;
        }
        let _ = std::fs::create_dir_all(&self.dir);
        let path = self.dir.join(format!("{target}_{:03}.txt", self.kept));
        let _ = std::fs::write(&path, format!("{why}\n---\n{input}"));
        self.kept += 1;
    }
}

/// Runs `f` on one case: its panic caught and counted, its time measured.
pub(crate) fn guarded<T>(t: &mut Tally, f: impl FnOnce() -> T) -> Option<T> {
    let before = PANICS.load(Ordering::SeqCst);
    let start = Instant::now();
    let r = std::panic::catch_unwind(AssertUnwindSafe(f));
    let s = start.elapsed().as_secs_f64();
    t.cases += 1;
    t.slowest_s = t.slowest_s.max(s);
    if s > SLOW_S {
        t.slow += 1;
    }
    if t.cases.is_multiple_of(10_000) {
        eprintln!(
            "fuzz: {} cases, {} accepted, {} refused, {} panics, {} slow",
            t.cases, t.accepted, t.refused, t.panics, t.slow
        );
    }
    let panicked = PANICS.load(Ordering::SeqCst) > before;
    if panicked {
        t.panics += 1;
    }
    match r {
        Ok(v) if !panicked => Some(v),
        _ => None,
    }
}

/// As [`guarded`], on a thread of its own: a case that does not end within [`SLOW_S`] is
/// counted slow and left behind (its thread runs on, detached), so that one hang does not stop
/// the search.
pub(crate) fn guarded_apart<T: Send + 'static>(t: &mut Tally, f: impl FnOnce() -> T + Send + 'static) -> Option<T> {
    let (tx, rx) = std::sync::mpsc::channel();
    let spawned = std::thread::Builder::new().name("fuzz-case".into()).spawn(move || {
        let _ = tx.send(std::panic::catch_unwind(AssertUnwindSafe(f)));
    });
    let mut out = None;
    guarded(t, || {
        if spawned.is_err() {
            return;
        }
        match rx.recv_timeout(std::time::Duration::from_secs_f64(SLOW_S * 1.5)) {
            Ok(Ok(v)) => out = Some(v),
            // A panic: counted by the hook.
            Ok(Err(_)) => {}
            Err(_) => {
                if let Ok(mut s) = LAST_PANIC.lock() {
                    *s = format!(
                        "no answer within {} s (the case's thread is left running)",
                        SLOW_S * 1.5
                    );
                }
            }
        }
    })?;
    out
}

/// The last panic's message (for the failure file).
pub(crate) fn last_panic() -> String {
    LAST_PANIC.lock().map(|s| s.clone()).unwrap_or_default()
}

/// A refusal's text names a place or a rule when it says something beyond a bare word.
pub(crate) fn explained(message: &str) -> bool {
    message.trim().len() >= 8
}

/// Runs `f` with every panic in the process counted (and still reported by the hook before).
fn with_counted_panics<T>(f: impl FnOnce() -> T) -> T {
    let old = std::sync::Arc::new(std::panic::take_hook());
    let chained = old.clone();
    std::panic::set_hook(Box::new(move |info| {
        PANICS.fetch_add(1, Ordering::SeqCst);
        if let Ok(mut s) = LAST_PANIC.lock() {
            *s = info.to_string();
        }
        chained(info);
    }));
    let r = f();
    // Back to the hook before.
    let _ = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| old(info)));
    r
}

/// `fuzz` with `cases` per target (`None`: the mode's count), failures written under `out`.
pub fn run_targets(cases: usize, out: &std::path::Path, seed: u64) -> Result<Vec<(String, Tally)>, CliError> {
    let mut failures = Failures {
        dir: out.join("fuzz_failures"),
        kept: 0,
    };
    with_counted_panics(|| {
        let mut all = Vec::new();
        let start = Instant::now();
        let mut t = readers::scene_target(cases, seed, &mut failures)?;
        t.wall_s = start.elapsed().as_secs_f64();
        all.push(("scene".to_string(), t));
        let start = Instant::now();
        let mut t = readers::series_target(cases, seed ^ 0x5e_12e5, &mut failures)?;
        t.wall_s = start.elapsed().as_secs_f64();
        all.push(("series".to_string(), t));
        let start = Instant::now();
        let mut t = rpc::rpc_target(cases, seed ^ 0x4_9c, out, &mut failures)?;
        t.wall_s = start.elapsed().as_secs_f64();
        all.push(("rpc".to_string(), t));
        Ok(all)
    })
}

/// The validation: every target's panics, slow cases, unexplained refusals and scenes over
/// their bound, each to be 0.
pub fn fuzz(mode: Mode, _threads: usize) -> Result<Report, CliError> {
    let wall = Instant::now();
    let cases = match mode {
        Mode::Full => 100_000,
        Mode::Reduced => 1_500,
    };
    let out = std::env::temp_dir().join(format!("surfzone-fuzz-{}", std::process::id()));
    let tallies = run_targets(cases, &out, 0x5eed_2026)?;
    let mut metrics = Vec::new();
    let mut setup = format!("{cases} cases per target, seed 0x5eed2026:");
    let mut total = 0;
    for (name, t) in &tallies {
        total += t.cases;
        setup.push_str(&format!(
            " {name} {} cases ({} accepted, {} refused; slowest {:.3} s; {:.0} s),",
            t.cases, t.accepted, t.refused, t.slowest_s, t.wall_s
        ));
        let note = "must be 0";
        metrics.push(metric(&format!("{name}: panics"), t.panics as f64, 0.0, note));
        metrics.push(metric(
            &format!("{name}: cases over {SLOW_S} s"),
            t.slow as f64,
            0.0,
            note,
        ));
        let what = if name == "rpc" {
            "refusals without a reason"
        } else {
            "refusals without a place or a reason"
        };
        metrics.push(metric(&format!("{name}: {what}"), t.unexplained as f64, 0.0, note));
        if name != "rpc" {
            metrics.push(metric(
                &format!("{name}: scenes over the bound"),
                t.over_bound as f64,
                0.0,
                note,
            ));
        }
    }
    setup.pop();
    if metrics.iter().any(|m| !m.passed) {
        setup.push_str(&format!("; failing inputs in {}", out.join("fuzz_failures").display()));
    }
    let _ = total;
    Ok(finish("fuzz", mode, setup, metrics, wall, 0, 0))
}
