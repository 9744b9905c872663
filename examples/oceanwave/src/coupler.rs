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
}

/// One window's timing as the stub saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowTiming {
    /// From sending the window to its answer (s), and SPH's own time on it (s).
    pub round_trip: f64,
    pub sph: f64,
    pub sph_steps: u64,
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
        if let Some(fb) = pending_feedback.take() {
            flume.assimilate(&fb);
        }
        let (t0, t1) = p.window_span();
        let ts = opts.tick;
        let mut samples = vec![sample(&flume, &zone, &z_rel, t0)];
        let n = opts.substeps.max(1) as i64;
        for s in 1..=n {
            let tick = t0 + (t1 - t0) * s / n;
            let prev = t0 + (t1 - t0) * (s - 1) / n;
            flume.step((tick - prev) as f64 * ts);
            flume.record();
            samples.push(sample(&flume, &zone, &z_rel, tick));
        }
        p.write_zone(zone.zone, samples);
        let sent = Instant::now();
        let out = p.advance()?;
        timings.push(WindowTiming {
            round_trip: sent.elapsed().as_secs_f64(),
            sph: out.sph_seconds,
            sph_steps: out.sph_steps,
        });
        if opts.two_way
            && let Some(f) = out.feedback.iter().find(|f| f.zone == zone.zone)
        {
            pending_feedback = Some(Feedback {
                x: f.xi.iter().map(|xi| flume.interface_x + xi).collect(),
                eta: f.eta.clone(),
                u_surface: f.u_surface.clone(),
            });
        }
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
