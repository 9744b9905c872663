//! `surfzone-oceanwave`: the stub wave model as a client of a running server. It opens a
//! session on `surfzone serve` (or the container) from a scene whose inlet is coupled, drives
//! it with a regular wave (or a JONSWAP sea, `--jonswap`) window by window over gRPC or zenoh, assimilates SPH's feedback
//! (unless `--one-way`), and writes its gauges and a summary to `--out`.
//!
//! ```text
//! surfzone serve --data srv &                       # one terminal
//! surfzone-oceanwave --scene coupled_box.xml --periods 8 --out ow   # another
//! ```

use clap::{Parser, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;
use surfzone_oceanwave::coupler::{CoupleOptions, CoupledRun, Implicit, run_coupled_with};
use surfzone_oceanwave::flume::{FlumeConfig, Jonswap};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TransportArg {
    Grpc,
    Zenoh,
}

/// The stub wave model (linear potential flow with relaxation zones) coupled to a surfzone server.
#[derive(Debug, Parser)]
#[command(name = "surfzone-oceanwave", version)]
struct Args {
    /// The server's gRPC address.
    #[arg(long, default_value = "http://127.0.0.1:50051")]
    server: String,
    /// How windows travel: gRPC, or zenoh (then --zenoh names the server's endpoint).
    #[arg(long, value_enum, default_value = "grpc")]
    transport: TransportArg,
    /// The server's zenoh endpoint (e.g. tcp/127.0.0.1:7447), for --transport zenoh.
    #[arg(long)]
    zenoh: Option<String>,
    /// The SPH scene (DualSPHysics XML) whose first coupled zone the stub drives.
    #[arg(long)]
    scene: PathBuf,
    /// The regular wave: height (m) and period (s); with --jonswap, the sea's Hs and Tp.
    #[arg(long, default_value_t = 0.05)]
    height: f64,
    #[arg(long, default_value_t = 1.3)]
    period: f64,
    /// A JONSWAP sea (Hs --height, Tp --period) in place of the regular wave.
    #[arg(long)]
    jonswap: bool,
    /// The JONSWAP sea's peak enhancement, its number of components and its phases' seed.
    #[arg(long, default_value_t = 3.3)]
    gamma: f64,
    #[arg(long, default_value_t = 64)]
    components: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The stub's water depth (m); default: the scene's (the server checks it against the scene).
    #[arg(long)]
    depth: Option<f64>,
    /// Simulated time in wave periods, the 2-period ramp included.
    #[arg(long, default_value_t = 8.0)]
    periods: f64,
    /// Only drive the inlet; default: two-way, assimilating SPH's feedback over the footprint.
    #[arg(long)]
    one_way: bool,
    /// Two-way, iterate each window until SPH's feedback η changes by less than --tolerance
    /// (implicit coupling with Aitken relaxation; CPU sessions) instead of lagging it a window.
    #[arg(long)]
    implicit: bool,
    /// The implicit iterations' convergence on η (m), their most per window, and Aitken's
    /// first relaxation factor.
    #[arg(long, default_value_t = 1e-4)]
    tolerance: f64,
    #[arg(long, default_value_t = 10)]
    max_iterations: u32,
    #[arg(long, default_value_t = 0.5)]
    relaxation: f64,
    /// How far into the SPH box (m from the inlet plane) SPH reports back, two-way; default the
    /// stub's footprint (1 L) less L/32. Keep it inside the box's fluid.
    #[arg(long)]
    feedback_reach: Option<f64>,
    /// The coupling window (s) and the stub's steps per window.
    #[arg(long, default_value_t = 0.05)]
    window: f64,
    #[arg(long, default_value_t = 5)]
    substeps: u32,
    /// Each call's timeout (s); the session's idle timeout on the server is the same.
    #[arg(long, default_value_t = 120.0)]
    timeout: f64,
    /// The session's name on the server.
    #[arg(long, default_value = "oceanwave")]
    name: String,
    /// Where the stub writes its gauges (`stub_gauges.csv`) and `summary.json`.
    #[arg(long, default_value = "oceanwave_out")]
    out: PathBuf,
}

/// A bad argument (exit 2) or a failure (exit 1), with its message.
enum Failure {
    Usage(String),
    Run(String),
}

fn positive(v: f64, what: &str) -> Result<f64, Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Failure::Usage(format!("{what} must be > 0, got {v}")))
    }
}

fn main() {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => {}
        Err(Failure::Usage(m)) => {
            eprintln!("surfzone-oceanwave: bad input: {m}");
            std::process::exit(2);
        }
        Err(Failure::Run(m)) => {
            eprintln!("surfzone-oceanwave: error: {m}");
            std::process::exit(1);
        }
    }
}

fn run(a: &Args) -> Result<(), Failure> {
    let (height, period) = (positive(a.height, "--height")?, positive(a.period, "--period")?);
    let periods = positive(a.periods, "--periods")?;
    if a.implicit && a.one_way {
        return Err(Failure::Usage(
            "--implicit iterates the two-way feedback: it cannot go with --one-way".into(),
        ));
    }
    let implicit = if a.implicit {
        positive(a.tolerance, "--tolerance")?;
        if a.max_iterations == 0 {
            return Err(Failure::Usage("--max-iterations must be at least 1".into()));
        }
        if !(a.relaxation > 0.0 && a.relaxation <= 1.0) {
            return Err(Failure::Usage(format!(
                "--relaxation must be in (0, 1], got {}",
                a.relaxation
            )));
        }
        Some(Implicit {
            tolerance: a.tolerance,
            max_iterations: a.max_iterations,
            initial_relaxation: a.relaxation,
        })
    } else {
        None
    };
    let jonswap = if a.jonswap {
        if !(1.0..=20.0).contains(&a.gamma) {
            return Err(Failure::Usage(format!(
                "--gamma must be in [1, 20] (JONSWAP's range), got {}",
                a.gamma
            )));
        }
        if a.components == 0 {
            return Err(Failure::Usage("--components must be at least 1".into()));
        }
        Some(Jonswap {
            gamma: a.gamma,
            components: a.components,
            seed: a.seed,
        })
    } else {
        None
    };
    let window = positive(a.window, "--window")?;
    let timeout = Duration::from_secs_f64(positive(a.timeout, "--timeout")?);
    if let Some(d) = a.depth {
        positive(d, "--depth")?;
    }
    if let Some(r) = a.feedback_reach {
        positive(r, "--feedback-reach")?;
    }
    let zenoh = match (a.transport, &a.zenoh) {
        (TransportArg::Zenoh, None) => {
            return Err(Failure::Usage(
                "--transport zenoh needs --zenoh ENDPOINT (the one `surfzone serve --zenoh-listen` listens on)".into(),
            ));
        }
        (TransportArg::Zenoh, Some(z)) => Some(z.clone()),
        (TransportArg::Grpc, _) => None,
    };
    let scene_xml = std::fs::read_to_string(&a.scene)
        .map_err(|e| Failure::Usage(format!("{}: cannot read the scene: {e}", a.scene.display())))?;
    std::fs::create_dir_all(&a.out).map_err(|e| Failure::Run(format!("{}: {e}", a.out.display())))?;
    let tick = 1e-6;
    let opts = CoupleOptions {
        url: a.server.clone(),
        zenoh,
        scene_xml,
        name: a.name.clone(),
        two_way: !a.one_way,
        duration: periods * period,
        window,
        substeps: a.substeps.max(1),
        tick,
        rho0: None,
        swl: None,
        feedback_xi: Vec::new(),
        timeout,
        session_timeout: timeout,
        record: None,
        implicit,
    };
    let (depth, reach) = (a.depth, a.feedback_reach);
    let run = run_coupled_with(&opts, |c| {
        let mut cfg = FlumeConfig::standard(c.g, depth.unwrap_or(c.depth), height, period);
        cfg.jonswap = jonswap;
        // Feedback every L/32 from L/32 to `reach` (default: the footprint, less L/32).
        let l = cfg.wavelength();
        let reach = reach.unwrap_or((cfg.footprint - 1.0 / 32.0) * l);
        let n = (reach / (l / 32.0)).floor().max(1.0) as usize;
        let xi = (1..=n).map(|i| i as f64 * reach / n as f64).collect();
        Ok((cfg, xi))
    });
    let run = run.map_err(|e| Failure::Run(format!("the coupling failed: {e}")))?;
    write_outputs(&a.out, &run, a).map_err(|e| Failure::Run(format!("{}: {e}", a.out.display())))?;
    Ok(())
}

/// The root mean square of the finite values (None if none).
fn rms(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v.filter(|x| x.is_finite()) {
        s += x * x;
        n += 1;
    }
    (n > 0).then(|| (s / n as f64).sqrt())
}

fn write_outputs(out: &Path, run: &CoupledRun, a: &Args) -> std::io::Result<()> {
    let gauges = &run.flume.gauges;
    let mut f = std::io::BufWriter::new(std::fs::File::create(out.join("stub_gauges.csv"))?);
    write!(f, "time_s")?;
    for g in gauges {
        write!(f, ",{}_eta_m", g.name)?;
    }
    writeln!(f)?;
    let n = gauges.first().map_or(0, |g| g.t.len());
    for i in 0..n {
        write!(f, "{:.6}", gauges[0].t[i])?;
        for g in gauges {
            write!(f, ",{:.6e}", g.eta[i])?;
        }
        writeln!(f)?;
    }
    f.flush()?;
    let mut rt: Vec<f64> = run.timings.iter().map(|t| t.round_trip).collect();
    rt.sort_by(f64::total_cmp);
    let pct = |q: f64| {
        rt.get(((rt.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0.0)
    };
    let sph_gauges: serde_json::Map<String, serde_json::Value> = run
        .last_output
        .as_ref()
        .map(|o| {
            o.gauges
                .iter()
                .map(|g| (g.name.clone(), serde_json::json!(g.value)))
                .collect()
        })
        .unwrap_or_default();
    let summary = serde_json::json!({
        "session": run.session,
        "server": a.server,
        "scene": a.scene.display().to_string(),
        "two_way": !a.one_way,
        "sea": if a.jonswap { "jonswap" } else { "regular" },
        "height_m": a.height,
        "period_s": a.period,
        "jonswap": run.flume.config.jonswap.map(|j| serde_json::json!({"hs_m": a.height, "tp_s": a.period, "gamma": j.gamma, "components": j.components, "seed": j.seed})),
        "depth_m": run.flume.config.depth,
        "windows": run.timings.len(),
        "coupling": if a.one_way { "one-way" } else if a.implicit { "implicit" } else { "explicit" },
        "iterations_mean": run.timings.iter().map(|t| t.iterations as f64).sum::<f64>() / run.timings.len().max(1) as f64,
        "iterations_max": run.timings.iter().map(|t| t.iterations).max().unwrap_or(0),
        "interface_mismatch_rms_m": rms(run.timings.iter().map(|t| t.interface_mismatch)),
        "sph_steps": run.timings.iter().map(|t| t.sph_steps).sum::<u64>(),
        "sph_seconds": run.timings.iter().map(|t| t.sph).sum::<f64>(),
        "round_trip_p50_s": pct(0.5),
        "round_trip_p99_s": pct(0.99),
        "stub_gauges": gauges.iter().map(|g| serde_json::json!({"name": g.name, "x_m": g.x})).collect::<Vec<_>>(),
        "sph_gauges_last": sph_gauges,
    });
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&summary).map_err(std::io::Error::other)?,
    )?;
    println!(
        "session {}: {} windows, SPH {} steps in {:.1} s, round trip p50 {:.1} ms; outputs in {}",
        run.session,
        run.timings.len(),
        run.timings.iter().map(|t| t.sph_steps).sum::<u64>(),
        run.timings.iter().map(|t| t.sph).sum::<f64>(),
        1e3 * pct(0.5),
        out.display()
    );
    Ok(())
}
