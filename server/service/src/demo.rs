//! `surfzone demo coupled`: two-way coupling on loopback in one command. It starts a server,
//! runs the wave-model stub (`examples/oceanwave`) against it through the client SDK, and
//! writes the stub's gauges under `DIR/stub/`, the SPH box's under `DIR/sph/` (both as
//! `GaugesSWL_<name>.csv`), each side's summary and the demo's figures in `DIR/summary.json`.
//!
//! The wave: Airy, H = 0.05 m, T = 1.3 s in d = 0.3 m (kh = 0.96, L = 1.96 m). The SPH box
//! (dp 0.0125 m, H/dp 4) starts at the stub's interface with a coupled inlet and ends
//! - `oneway`: 1.25 L on, in an absorbing outlet; the stub does not read SPH back. Figure: the
//!   SPH gauges' wave height and phase against the stub's own wave at the same places.
//! - `reflecting`: 1 L on, at a vertical wall; the stub assimilates SPH's feedback over the
//!   footprint. Figure: the reflection coefficient the stub's gauges see (Mansard–Funke), which
//!   only the feedback can make.
//! - `absorbing`: 1 L on, in an absorbing outlet, two-way. Figure: the reflection the stub
//!   sees, which the interface itself must not add to.

use crate::error::{CliError, io_err};
use crate::figures::Metric;
use crate::output::gauge_csv::{gauge_file, row};
pub use crate::scenes::coupled_box::Case;
use crate::scenes::coupled_box::{DEPTH, G, HEIGHT, PERIOD, case_box, coupled_box};
use crate::scenes::open_box::{BoxEnd, box_gauge_x, box_swl, box_with};
use crate::serve::{ServeOptions, start};
use crate::signal::resample;
use glam::DVec3;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Duration;
use surfzone_engine::gauges::{GaugeDef, GaugeKind, GaugeTiming, GaugeValue};
use surfzone_engine::waves::reflection;
use surfzone_oceanwave::coupler::{CoupleOptions, WindowTiming, run_coupled};
use surfzone_oceanwave::flume::FlumeConfig;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    Grpc,
    Zenoh,
}

/// The bounds a coupled case's figures are held to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    /// One-way: |relative height error| and |phase error| (periods) at the SPH gauges.
    pub height: f64,
    pub phase: f64,
    /// Reflecting: the smallest Kr; absorbing: the largest.
    pub kr_reflecting: f64,
    pub kr_absorbing: f64,
}

impl Limits {
    /// The issue's figures: 5 %, 0.05 T, Kr ≥ 0.8, Kr < 5 %.
    pub const ISSUE: Limits = Limits {
        height: 0.05,
        phase: 0.05,
        kr_reflecting: 0.8,
        kr_absorbing: 0.05,
    };
}

#[derive(Debug, Clone)]
pub struct DemoOptions {
    pub transport: Transport,
    pub case: Case,
    pub out: PathBuf,
    /// Particle spacing (default 0.0125 m) and periods analysed after the waves settle
    /// (default 4).
    pub dp: f64,
    pub periods: f64,
    /// The SPH box's coefh (`scenes::coupled_box::DEFAULT_COEFH` unless told).
    pub coefh: f64,
    pub threads: usize,
    pub limits: Limits,
}

/// Round-trip statistics of the windows (s).
#[derive(Debug, Clone, Serialize)]
pub struct Latency {
    pub p50_round_trip_s: f64,
    pub p99_round_trip_s: f64,
    /// The round trip less SPH's own time: transport, (de)serialisation, scheduling.
    pub p50_exchange_s: f64,
    pub p99_exchange_s: f64,
    /// Σ exchange / Σ SPH time.
    pub overhead_ratio: f64,
    pub windows: usize,
    pub sph_steps: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct DemoReport {
    pub case: Case,
    pub transport: Transport,
    pub setup: String,
    pub metrics: Vec<Metric>,
    pub passed: bool,
    pub latency: Latency,
    pub wall_s: f64,
}

/// The `p` quantile of `v` (sorted in place; NaN when empty), the nearest rank.
pub(crate) fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let i = ((v.len() - 1) as f64 * p).round() as usize;
    v[i]
}

fn latency(t: &[WindowTiming]) -> Latency {
    let mut rt: Vec<f64> = t.iter().map(|w| w.round_trip).collect();
    let mut ex: Vec<f64> = t.iter().map(|w| (w.round_trip - w.sph).max(0.0)).collect();
    let sph: f64 = t.iter().map(|w| w.sph).sum();
    let exs: f64 = ex.iter().sum();
    Latency {
        p50_round_trip_s: percentile(&mut rt, 0.5),
        p99_round_trip_s: percentile(&mut rt, 0.99),
        p50_exchange_s: percentile(&mut ex, 0.5),
        p99_exchange_s: percentile(&mut ex, 0.99),
        overhead_ratio: exs / sph.max(1e-12),
        windows: t.len(),
        sph_steps: t.iter().map(|w| w.sph_steps).sum(),
    }
}

/// An SWL gauge definition for the stub's CSV (the same layout as SPH's).
fn stub_gauge(name: &str, x: f64, z0: f64, z1: f64) -> GaugeDef {
    GaugeDef {
        name: name.into(),
        kind: GaugeKind::Swl {
            point0: DVec3::new(x, 0.0, z0),
            point2: DVec3::new(x, 0.0, z1),
            point_dp: 0.0,
            mass_limit: 0.0,
        },
        timing: GaugeTiming::every_step(),
    }
}

/// Reads an SWL gauge CSV back: (time, swlz).
fn read_swl(path: &Path) -> Result<Vec<(f64, f64)>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(';').collect();
            Some((f.first()?.parse().ok()?, f.get(3)?.parse().ok()?))
        })
        .collect())
}

/// The fundamental's amplitude and phase (rad) of a record sampled every dt over whole
/// periods: η ≈ A cos(ω t − θ).
fn fundamental(eta: &[f64], t0: f64, dt: f64, omega: f64) -> (f64, f64) {
    let (mut c, mut s) = (0.0, 0.0);
    for (i, e) in eta.iter().enumerate() {
        let t = t0 + i as f64 * dt;
        c += e * (omega * t).cos();
        s += e * (omega * t).sin();
    }
    let n = eta.len() as f64;
    let (a, b) = (2.0 * c / n, 2.0 * s / n);
    ((a * a + b * b).sqrt(), b.atan2(a))
}

pub fn demo_coupled(opts: &DemoOptions) -> Result<DemoReport, CliError> {
    let wall = std::time::Instant::now();
    let dp = opts.dp;
    let cfg = FlumeConfig::standard(G, DEPTH, HEIGHT, PERIOD);
    let l = cfg.wavelength();
    let (end, length) = case_box(opts.case, l);
    let sph_gauges = coupled_box(end, length, dp, 0.0, opts.coefh).gauges;
    // Settled: the ramp (2 T), the front's trip from the stub's generation zone to the
    // interface, on to the far end and back to the stub's farthest gauge at the group
    // velocity, and a period's margin; then `periods` periods.
    let k = 2.0 * std::f64::consts::PI / l;
    let omega = 2.0 * std::f64::consts::PI / PERIOD;
    let cg = 0.5 * omega / k * (1.0 + 2.0 * k * DEPTH / (2.0 * k * DEPTH).sinh());
    let settle = 2.0 * PERIOD
        + cfg.free * l / cg
        + match opts.case {
            Case::Oneway => 0.75 * l / cg + PERIOD,
            _ => (2.0 * length + 0.9 * l) / cg + PERIOD,
        };
    let settle = (settle / PERIOD).ceil() * PERIOD;
    let duration = settle + opts.periods * PERIOD;
    let swl = box_swl(dp, DEPTH);
    let xml = box_with(&coupled_box(end, length, dp, duration, opts.coefh));
    let out = &opts.out;
    for d in ["stub", "sph", "server"] {
        let p = out.join(d);
        std::fs::create_dir_all(&p).map_err(|e| io_err(&p, e))?;
    }
    std::fs::write(out.join("sph").join("coupled_box.xml"), &xml).map_err(|e| io_err(out, e))?;
    let server = start(ServeOptions::loopback(out.join("server"), opts.threads).map_err(CliError::Other)?)
        .map_err(CliError::Other)?;
    let two_way = opts.case != Case::Oneway;
    // Feedback every L/32 from 2 dp to 2 dp short of the footprint's end (and the box's).
    let reach = (cfg.footprint * l).min(length) - 2.0 * dp;
    let nfb = (reach / (l / 32.0)).floor() as usize;
    let feedback_xi: Vec<f64> = (0..=nfb)
        .map(|i| 2.0 * dp + i as f64 * (reach - 2.0 * dp) / nfb as f64)
        .collect();
    // Reference gauges of the stub where SPH's are (one-way comparison).
    let x_in = -0.5 * dp;
    let mut stub_cfg = cfg.clone();
    for (j, x) in sph_gauges.iter().enumerate() {
        stub_cfg.gauges.push((format!("ref_m{j}"), box_gauge_x(dp, *x) - x_in));
    }
    let run = run_coupled(
        &CoupleOptions {
            url: server.url(),
            zenoh: match opts.transport {
                Transport::Zenoh => server.zenoh.clone(),
                Transport::Grpc => None,
            },
            scene_xml: xml.clone(),
            name: format!("demo_{:?}", opts.case).to_lowercase(),
            two_way,
            duration,
            window: 0.05,
            substeps: 5,
            tick: 1e-6,
            rho0: Some(1000.0),
            swl: Some(swl),
            feedback_xi,
            timeout: Duration::from_secs(120),
            session_timeout: Duration::from_secs(60),
            record: Some(out.join("stub").join("windows.pbs")),
            implicit: None,
        },
        stub_cfg,
    )
    .map_err(|e| CliError::Other(format!("the stub's coupling failed: {e}")))?;
    server.stop().map_err(CliError::Other)?;
    // The stub's gauges, in SPH's frame and z.
    let x_offset = x_in - run.flume.interface_x;
    let mut stub_records = Vec::new();
    for g in &run.flume.gauges {
        let def = stub_gauge(&g.name, g.x + x_offset, swl - DEPTH, swl + 2.0 * HEIGHT);
        let mut f = gauge_file(&out.join("stub"), &def);
        for (t, e) in g.t.iter().zip(&g.eta) {
            f.push(row(
                &def,
                *t,
                &GaugeValue::Swl(DVec3::new(g.x + x_offset, 0.0, swl + e)),
            ));
        }
        f.flush().map_err(|e| io_err(&out.join("stub"), e))?;
        stub_records.push(
            g.t.iter()
                .copied()
                .zip(g.eta.iter().map(|e| swl + e))
                .collect::<Vec<_>>(),
        );
    }
    // SPH's gauges and summary from the session's folder.
    let session_dir = out.join("server").join("sessions").join(&run.session);
    let mut sph_records = Vec::new();
    for j in 0..sph_gauges.len() {
        let name = format!("GaugesSWL_m{j}.csv");
        let src = session_dir.join(&name);
        std::fs::copy(&src, out.join("sph").join(&name)).map_err(|e| io_err(&src, e))?;
        sph_records.push(read_swl(&src)?);
    }
    let src = session_dir.join("summary.json");
    std::fs::copy(&src, out.join("sph").join("summary.json")).map_err(|e| io_err(&src, e))?;

    let n = (opts.periods * 50.0) as usize;
    let window = (settle, settle + opts.periods * PERIOD);
    let dt = (window.1 - window.0) / n as f64;
    let to_eta =
        |r: Vec<Vec<f64>>| -> Vec<Vec<f64>> { r.into_iter().map(|e| e.iter().map(|z| z - swl).collect()).collect() };
    let stub_eta = to_eta(resample(&stub_records, window, n));
    let sph_eta = to_eta(resample(&sph_records, window, n));
    let mut metrics = Vec::new();
    let lims = opts.limits;
    let lim = |name: &str, value: f64, limit: f64, note: String, passed: bool| Metric {
        name: name.into(),
        value,
        limit,
        passed,
        note,
    };
    match opts.case {
        Case::Oneway => {
            let base = cfg.gauges.len();
            for j in 0..sph_gauges.len() {
                let (a_s, p_s) = fundamental(&sph_eta[j], window.0, dt, omega);
                let (a_w, p_w) = fundamental(&stub_eta[base + j], window.0, dt, omega);
                let dh = a_s / a_w - 1.0;
                let mut dphi = (p_s - p_w) / std::f64::consts::TAU;
                dphi -= dphi.round();
                let at = format!("{:.3} L into the box", sph_gauges[j] / l);
                metrics.push(lim(
                    &format!("height error m{j} (relative)"),
                    dh,
                    lims.height,
                    format!("{at}: SPH fundamental H {:.4} m, stub {:.4} m", 2.0 * a_s, 2.0 * a_w),
                    dh.abs() <= lims.height,
                ));
                metrics.push(lim(
                    &format!("phase error m{j} (periods)"),
                    dphi,
                    lims.phase,
                    format!("{at}: SPH lags the stub by {dphi:+.4} T"),
                    dphi.abs() <= lims.phase,
                ));
            }
        }
        Case::Reflecting | Case::Absorbing => {
            let x: Vec<f64> = run.flume.gauges[..3].iter().map(|g| g.x).collect();
            let sep = reflection::separate(
                &x,
                &stub_eta[..3],
                dt,
                DEPTH,
                G,
                (Some(0.5 / PERIOD), Some(1.5 / PERIOD)),
            )
            .map_err(|e| CliError::Other(format!("reflection analysis: {e}")))?;
            let (hi, hr) = sep.regular_heights();
            let kr = sep.kr();
            let note = format!(
                "Mansard–Funke over the stub's gauges {:.2}, {:.2}, {:.2} L seaward of the interface: incident H {hi:.4} m, reflected {hr:.4} m",
                -(x[0] - run.flume.interface_x) / l,
                -(x[1] - run.flume.interface_x) / l,
                -(x[2] - run.flume.interface_x) / l
            );
            if opts.case == Case::Reflecting {
                let k = lims.kr_reflecting;
                metrics.push(lim(&format!("Kr seen by the stub (>= {k})"), kr, k, note, kr >= k));
            } else {
                let k = lims.kr_absorbing;
                metrics.push(lim(&format!("Kr seen by the stub (< {k})"), kr, k, note, kr < k));
            }
        }
    }
    let lat = latency(&run.timings);
    let report = DemoReport {
        case: opts.case,
        transport: opts.transport,
        setup: format!(
            "Airy H {HEIGHT} m, T {PERIOD} s, d {DEPTH} m (kh {:.2}, L {l:.3} m); SPH box {:.2} L ({}), dp {dp} m (H/dp {:.1}), coefh {}; windows 0.05 s (5 stub steps, 6 samples), analysed {} periods from t = {:.2} s; {}",
            k * DEPTH,
            length / l,
            if end == BoxEnd::Wall {
                "wall"
            } else {
                "absorbing outlet"
            },
            HEIGHT / dp,
            opts.coefh,
            opts.periods,
            settle,
            if two_way { "two-way" } else { "one-way" }
        ),
        passed: metrics.iter().all(|m| m.passed),
        metrics,
        latency: lat,
        wall_s: wall.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&report).map_err(|e| CliError::Other(e.to_string()))?;
    std::fs::write(out.join("summary.json"), json.clone() + "\n").map_err(|e| io_err(out, e))?;
    let stub_summary = serde_json::json!({
        "participant": "surfzone-oceanwave stub",
        "session": run.session,
        "interface_x_stub": run.flume.interface_x,
        "x_offset": x_offset,
        "points": run.flume.model.n(),
        "dx": run.flume.model.dx,
        "gauges": run.flume.gauges.iter().map(|g| serde_json::json!({"name": g.name, "x_sph": g.x + x_offset})).collect::<Vec<_>>(),
        "windows": run.timings.len(),
        "latency": report.latency,
    });
    std::fs::write(
        out.join("stub").join("summary.json"),
        serde_json::to_string_pretty(&stub_summary).unwrap_or_default() + "\n",
    )
    .map_err(|e| io_err(out, e))?;
    Ok(report)
}
