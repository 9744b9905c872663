//! Progress of a run: a bar on a terminal, plain periodic lines otherwise, nothing when quiet.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

pub enum Progress {
    Bar(ProgressBar),
    Lines { last: Instant, start: Instant },
    Quiet,
}

impl Progress {
    pub fn new(quiet: bool, tmax: f64) -> Progress {
        if quiet {
            Progress::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new((tmax * 1e6).round() as u64);
            bar.set_style(
                ProgressStyle::with_template("{bar:30} t = {msg} [{elapsed_precise}, ETA {eta}]")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            Progress::Bar(bar)
        } else {
            Progress::Lines {
                last: Instant::now(),
                start: Instant::now(),
            }
        }
    }

    /// Reports simulated time `t` of `tmax` after `steps` steps.
    pub fn update(&mut self, t: f64, tmax: f64, steps: u64) {
        match self {
            Progress::Bar(b) => {
                b.set_position((t * 1e6).round() as u64);
                let rate = steps as f64 / b.elapsed().as_secs_f64().max(1e-9);
                b.set_message(format!("{t:.4} / {tmax} s, {rate:.0} steps/s"));
            }
            Progress::Lines { last, start } => {
                if last.elapsed() >= Duration::from_secs(10) {
                    *last = Instant::now();
                    let el = start.elapsed().as_secs_f64();
                    let eta = if t > 0.0 { el * (tmax - t) / t } else { f64::NAN };
                    eprintln!(
                        "t = {t:.4} / {tmax} s, {steps} steps, {:.0} steps/s, ETA {eta:.0} s",
                        steps as f64 / el.max(1e-9)
                    );
                }
            }
            Progress::Quiet => {}
        }
    }

    pub fn finish(&self) {
        if let Progress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}
