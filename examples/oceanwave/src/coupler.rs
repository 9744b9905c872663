//! The stub as a coupling participant: it opens a session on a surfzone server from an SPH
//! scene whose inlet takes coupled data, and then, window by window (the stub one window
//! ahead), sends η and the velocity profile at the inlet's section and reads back SPH's
//! feedback over the footprint, which it assimilates two-way.

use crate::flume::{Feedback, Flume, FlumeConfig};
use std::time::{Duration, Instant};
use surfzone_client::{Error, Participant, proto};

/// How the stub couples.
#[derive(Debug, Clone)]
pub struct CoupleOptions {
    pub url: String,
    /// The server's zenoh endpoint: windows over zenoh instead of gRPC.
    pub zenoh: Option<String>,
    pub scene_xml: String,
    pub name: String,
    /// Assimilate SPH's feedback (two-way) or only drive the inlet (one-way).
    pub two_way: bool,
    /// Simulated seconds, window length and model steps per window.
    pub duration: f64,
    pub window: f64,
    pub substeps: u32,
    /// Seconds per tick.
    pub tick: f64,
    /// The constants the stub runs with (checked by the server); `None`: the scene's, from the
    /// session's opening reply.
    pub rho0: Option<f64>,
    pub swl: Option<f64>,
    /// Where SPH reports back, m from the inlet plane into the box.
    pub feedback_xi: Vec<f64>,
    /// Every call's timeout, and the session's idle timeout on the server.
    pub timeout: Duration,
    pub session_timeout: Duration,
    /// Record the wave side's stream here (for `surfzone_client::replay`).
    pub record: Option<std::path::PathBuf>,
    /// Two-way, iterate each window to convergence (implicit coupling) instead of lagging SPH's
    /// feedback by a window (explicit).
    pub implicit: Option<Implicit>,
}

/// Implicit two-way coupling, preCICE's serial-implicit scheme with Aitken's dynamic
/// under-relaxation (Küttler & Wall 2008; preCICE's `aitken` acceleration): in window k the
/// stub assimilates an estimate F̃ of SPH's feedback at the window's end, runs the window, and
/// SPH runs it from its checkpoint with the stub's samples, giving F. The residual r = F − F̃
/// (η and u_s at the feedback points) updates the estimate, F̃ ← F̃ + ω r with
/// ω_j = −ω_{j−1} r_{j−1}·(r_j − r_{j−1}) / |r_j − r_{j−1}|², ω_0 = `initial_relaxation`,
/// until the largest change of η is below `tolerance` or `max_iterations` runs were made; the
/// next window accepts the last run. The estimate starts from the window before's feedback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Implicit {
    pub tolerance: f64,
    pub max_iterations: u32,
    pub initial_relaxation: f64,
}

/// One window's timing as the stub saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowTiming {
    /// From sending the window to its answer (s), and SPH's own time on it (s), all
    /// iterations together.
    pub round_trip: f64,
    pub sph: f64,
    pub sph_steps: u64,
    /// Runs of the window (1 explicit; implicit: the iterations to convergence).
    pub iterations: u32,
    /// SPH's η at the first feedback point minus the stub's own η there, at the window's end
    /// (the accepted run; NaN one-way).
    pub interface_mismatch: f64,
}

/// What a coupled run leaves.
pub struct CoupledRun {
    pub flume: Flume,
    pub timings: Vec<WindowTiming>,
    /// Mean η mismatch at the inlet's gauge over the last window, and all SPH gauges' last
    /// values (name → value).
    pub last_output: Option<proto::WindowOutput>,
    pub session: String,
}

/// Runs the stub against a server until the run's end.
pub fn run_coupled(opts: &CoupleOptions, config: FlumeConfig) -> Result<CoupledRun, Error> {
    run_coupled_with(opts, |_| Ok((config, opts.feedback_xi.clone())))
}

/// [`run_coupled`] with the stub's flume and its feedback points (m from the inlet plane into
/// the box; used two-way, in place of `opts.feedback_xi`) made from the server's constants (g,
/// ρ0, depth, swl of the scene, as the session's opening reply gives them): the form a model
/// that takes its water from the scene uses (`surfzone-oceanwave --scene`). An `Err` from
/// `make` ends the run before the handshake.
pub fn run_coupled_with(
    opts: &CoupleOptions,
    make: impl FnOnce(&proto::Constants) -> Result<(FlumeConfig, Vec<f64>), Error>,
) -> Result<CoupledRun, Error> {
    let mut p = match &opts.zenoh {
        Some(z) => Participant::connect_zenoh(&opts.url, z, opts.timeout)?,
        None => Participant::connect(&opts.url, opts.timeout)?,
    };
    let opened = p.open_session(&opts.scene_xml, vec![], &opts.name, opts.session_timeout)?;
    let constants = opened
        .constants
        .ok_or_else(|| Error::Protocol("the session's reply has no constants".into()))?;
    let rho0 = opts.rho0.unwrap_or(constants.rho0);
    let swl = opts.swl.unwrap_or(constants.swl);
    let (config, feedback_xi) = make(&constants)?;
    let mut flume = Flume::new(config);
    if let Some(path) = &opts.record {
        p.record_to(path)?;
    }
    let zone = opened
        .zones
        .first()
        .cloned()
        .ok_or_else(|| Error::Protocol("the scene has no coupled zone".into()))?;
    // The stub's frame: its interface is the inlet's plane.
    let x_offset = zone.origin_x - flume.interface_x;
    let window_ticks = (opts.window / opts.tick).round() as i64;
    let end_tick = (opts.duration / opts.tick).round() as i64;
    let cfg = &flume.config;
    p.handshake(proto::HandshakeRequest {
        session: String::new(),
        constants: Some(proto::Constants {
            g: cfg.g,
            rho0,
            depth: cfg.depth,
            swl,
            frame: Some(proto::Frame {
                x_offset,
                datum: proto::VerticalDatum::Swl as i32,
            }),
        }),
        tick_seconds: opts.tick,
        window_ticks,
        end_tick,
        feedback: if opts.two_way {
            vec![proto::FeedbackPoints {
                zone: zone.zone,
                xi: feedback_xi,
            }]
        } else {
            vec![]
        },
        participant: "surfzone-oceanwave stub".into(),
    })?;
    let zone = p
        .zones()
        .first()
        .cloned()
        .ok_or_else(|| Error::Protocol("handshake: no zones".into()))?;
    let z_rel: Vec<f64> = zone.z.iter().map(|z| z - swl).collect();
    let mut timings = Vec::new();
    let mut last_output = None;
    let mut pending_feedback: Option<Feedback> = None;
    flume.record();
    while p.is_coupling_ongoing() {
        let (t0, t1) = p.window_span();
        let start = opts.implicit.filter(|_| opts.two_way).map(|_| flume.clone());
        // Explicit: SPH's feedback from the window before, assimilated at this one's start.
        // Implicit: an estimate of this window's, iterated below.
        let mut guess = pending_feedback.take();
        let (mut iterations, mut round_trip, mut sph, mut sph_steps) = (0u32, 0.0, 0.0, 0u64);
        let mut aitken = Aitken::default();
        let out = loop {
            if let Some(s) = start.as_ref().filter(|_| iterations > 0) {
                flume = s.clone();
            }
            if let Some(fb) = &guess {
                flume.assimilate(fb);
            }
            let samples = run_window(&mut flume, &zone, &z_rel, (t0, t1), opts);
            p.write_zone(zone.zone, samples);
            let sent = Instant::now();
            let out = match (&start, iterations) {
                (None, _) => p.advance()?,
                (Some(_), 0) => p.advance_checkpointed()?,
                (Some(_), _) => p.iterate()?,
            };
            iterations += 1;
            round_trip += sent.elapsed().as_secs_f64();
            sph += out.sph_seconds;
            sph_steps += out.sph_steps;
            let fb = if opts.two_way {
                out.feedback.iter().find(|f| f.zone == zone.zone).map(|f| Feedback {
                    x: f.xi.iter().map(|xi| flume.interface_x + xi).collect(),
                    eta: f.eta.clone(),
                    u_surface: f.u_surface.clone(),
                })
            } else {
                None
            };
            let Some(imp) = opts.implicit.filter(|_| start.is_some()) else {
                pending_feedback = fb;
                break out;
            };
            let Some(fb) = fb else { break out };
            // The first window has no estimate yet: SPH's answer is the first.
            let Some(g) = guess.as_ref() else {
                guess = Some(fb.clone());
                pending_feedback = Some(fb);
                continue;
            };
            let change = fb
                .eta
                .iter()
                .zip(&g.eta)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            pending_feedback = Some(fb.clone());
            if change < imp.tolerance || iterations >= imp.max_iterations {
                break out;
            }
            guess = Some(aitken.update(g, &fb, imp.initial_relaxation));
        };
        let interface_mismatch = match out.feedback.iter().find(|f| f.zone == zone.zone) {
            Some(f) if opts.two_way && !f.xi.is_empty() => {
                f.eta[0] - flume.model.eta_at_points(&[flume.interface_x + f.xi[0]])[0]
            }
            _ => f64::NAN,
        };
        timings.push(WindowTiming {
            round_trip,
            sph,
            sph_steps,
            iterations,
            interface_mismatch,
        });
        last_output = Some(out);
    }
    let session = p.session().to_string();
    p.finalize()?;
    Ok(CoupledRun {
        flume,
        timings,
        last_output,
        session,
    })
}

/// Steps the flume through the window [t0, t1] in `opts.substeps` steps, recording its gauges,
/// and returns the zone's samples at the window's start and after each step.
fn run_window(
    flume: &mut Flume,
    zone: &proto::ZoneLayout,
    z_rel: &[f64],
    (t0, t1): (i64, i64),
    opts: &CoupleOptions,
) -> Vec<proto::ZoneSample> {
    let mut samples = vec![sample(flume, zone, z_rel, t0)];
    let n = opts.substeps.max(1) as i64;
    for s in 1..=n {
        let tick = t0 + (t1 - t0) * s / n;
        let prev = t0 + (t1 - t0) * (s - 1) / n;
        flume.step((tick - prev) as f64 * opts.tick);
        flume.record();
        samples.push(sample(flume, zone, z_rel, tick));
    }
    samples
}

/// Aitken's dynamic relaxation over the feedback's η and u_s (see [`Implicit`]).
#[derive(Default)]
struct Aitken {
    omega: f64,
    residual: Option<Vec<f64>>,
}

impl Aitken {
    /// The next estimate from the last `guess` and SPH's answer `fb` to it.
    fn update(&mut self, guess: &Feedback, fb: &Feedback, initial: f64) -> Feedback {
        let r: Vec<f64> = fb
            .eta
            .iter()
            .zip(&guess.eta)
            .chain(fb.u_surface.iter().zip(&guess.u_surface))
            .map(|(a, b)| a - b)
            .collect();
        self.omega = match &self.residual {
            None => initial,
            Some(prev) => {
                let (mut num, mut den) = (0.0, 0.0);
                for (a, b) in prev.iter().zip(&r) {
                    num += a * (b - a);
                    den += (b - a) * (b - a);
                }
                if den > 0.0 {
                    (-self.omega * num / den).clamp(-2.0, 2.0)
                } else {
                    self.omega
                }
            }
        };
        let n = guess.eta.len();
        let next = Feedback {
            x: guess.x.clone(),
            eta: (0..n).map(|i| guess.eta[i] + self.omega * r[i]).collect(),
            u_surface: (0..guess.u_surface.len())
                .map(|i| guess.u_surface[i] + self.omega * r[n + i])
                .collect(),
        };
        self.residual = Some(r);
        next
    }
}

/// The zone's sample at `tick` from the flume's present state: η at the layout's `eta_xi` (across
/// the buffer and at the absorbing gauge), u and w on the zone's levels at each of its positions across the buffer (the return
/// current subtracted from u). The zone faces +x: a position ξ along its normal is x0 + ξ.
fn sample(f: &Flume, zone: &proto::ZoneLayout, z_rel: &[f64], tick: i64) -> proto::ZoneSample {
    let x0 = f.interface_x;
    let xs: Vec<f64> = zone.eta_xi.iter().map(|xi| x0 + xi).collect();
    let eta = f.model.eta_at_points(&xs);
    let back = f.incident.return_current(f.model.t, f.config.depth);
    let buffer: Vec<f64> = if zone.velocity_xi.is_empty() {
        vec![x0]
    } else {
        zone.velocity_xi.iter().map(|xi| x0 + xi).collect()
    };
    let mut uu = Vec::new();
    let mut ww = Vec::new();
    for (_, u, w) in &f.model.kinematics(&buffer, z_rel) {
        for _ in 0..zone.section.len().max(1) {
            uu.extend(u.iter().map(|v| v - back));
            ww.extend(w.iter().copied());
        }
    }
    proto::ZoneSample {
        tick,
        eta,
        u: uu,
        w: if zone.takes_w { ww } else { vec![] },
    }
}
