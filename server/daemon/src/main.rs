//! The `surfzone` command line.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use surfzone_service::backends::BackendChoice;
use surfzone_service::{CliError, analyse, bench, check, demo, dualsphysics, out, outln, remote, run, waves};
use surfzone_validation as validate;

mod network;

fn target(c: &network::ClientArgs) -> Result<remote::Target, CliError> {
    Ok(remote::Target {
        url: c.server.clone(),
        opts: c.options()?,
    })
}

#[derive(Parser)]
#[command(
    name = "surfzone",
    version,
    about = "SPH co-simulation server for coastal engineering"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The long-running server: coupling sessions and jobs over gRPC (health and reflection on).
    Serve(network::ServeArgs),
    /// Tenants' tokens for `serve --tokens`.
    Token {
        #[command(subcommand)]
        what: network::TokenCmd,
    },
    /// The server under load on loopback: coupled sessions, queued jobs, status calls and a
    /// stalled peer at once; latencies, errors, lost jobs and peak memory.
    BenchLoad(network::LoadArgs),
    /// The server's health (exit 0 while it is SERVING): a container's probe.
    Health {
        #[command(flatten)]
        conn: network::ClientArgs,
        #[arg(long)]
        json: bool,
    },
    /// Submit a scene (with the data files it names) to a server as a job.
    Submit {
        scene: PathBuf,
        #[command(flatten)]
        conn: network::ClientArgs,
        /// Override TimeMax (s).
        #[arg(long)]
        tmax: Option<f64>,
        /// Override TimeOut (s).
        #[arg(long)]
        tout: Option<f64>,
        /// Print {"id": ...}.
        #[arg(long)]
        json: bool,
    },
    /// A job's state, or every job's.
    Status {
        job: Option<String>,
        #[command(flatten)]
        conn: network::ClientArgs,
        #[arg(long)]
        json: bool,
    },
    /// Follow a job's progress until it ends.
    Watch {
        job: String,
        #[command(flatten)]
        conn: network::ClientArgs,
        #[arg(long)]
        json: bool,
    },
    /// Fetch a finished job's output folder.
    Fetch {
        job: String,
        #[command(flatten)]
        conn: network::ClientArgs,
        /// Where to write it (as `surfzone run` would have).
        #[arg(long)]
        out: PathBuf,
    },
    /// Cancel a queued or running job.
    Cancel {
        job: String,
        #[command(flatten)]
        conn: network::ClientArgs,
        #[arg(long)]
        json: bool,
    },
    /// Demonstrations: `demo coupled` runs the wave-model stub against a server on loopback.
    Demo {
        #[command(subcommand)]
        what: DemoCmd,
    },
    /// Run a scene (DualSPHysics case XML) to TimeMax.
    Run {
        scene: PathBuf,
        /// Output folder [default: <scene stem>_out beside the scene].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads [default: all cores]; results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Override TimeMax (s).
        #[arg(long)]
        tmax: Option<f64>,
        /// Override TimeOut, the snapshot interval (s).
        #[arg(long)]
        tout: Option<f64>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Compute backend [default: the scene's <execution><surfzone><backend>, else cpu].
        #[arg(long, value_enum)]
        backend: Option<BackendChoice>,
        /// GPU adapter, by index or part of its name (see `surfzone adapters`).
        #[arg(long)]
        adapter: Option<String>,
        /// Write a checkpoint (OUT/checkpoints/ckpt_<step>.szc) every this many simulated
        /// seconds, at the first output event after each multiple, and at the end.
        #[arg(long, value_name = "SECONDS_SIMULATED")]
        checkpoint_every: Option<f64>,
        /// Write a checkpoint every this many minutes of wall-clock time.
        #[arg(long, value_name = "MINUTES")]
        checkpoint_wall: Option<f64>,
        /// Checkpoints kept, the newest [default: 2].
        #[arg(long, value_name = "N")]
        keep_checkpoints: Option<usize>,
        /// Continue from a checkpoint into the same output folder: `latest` (the newest in
        /// OUT/checkpoints) or a checkpoint file.
        #[arg(long, value_name = "latest|FILE", num_args = 0..=1, default_missing_value = "latest")]
        restart: Option<run::RestartFrom>,
        /// Test hook: abort the process halfway through writing the N-th checkpoint.
        #[arg(long, value_name = "N", hide = true)]
        abort_in_checkpoint: Option<u64>,
    },
    /// List the GPU adapters this machine offers (for --adapter).
    Adapters,
    /// Wave theory for designing a test: regular waves and paddle strokes, spectra.
    Waves {
        #[command(subcommand)]
        what: WavesCmd,
    },
    /// Analyse a run's outputs: incident and reflected waves from SWL gauges.
    Analyse {
        #[command(subcommand)]
        what: AnalyseCmd,
    },
    /// Validate a scene without running it and print what it would run.
    Check {
        scene: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Run a physics validation (reduced by default, --full for the reported figure).
    Validate {
        name: Option<String>,
        #[arg(long)]
        full: bool,
        /// List the validations.
        #[arg(long)]
        list: bool,
        #[arg(long)]
        threads: Option<usize>,
        /// Also write the report as JSON into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the validation's scene (case XML) to this file and exit, to run it yourself.
        #[arg(long)]
        write_scene: Option<PathBuf>,
    },
    /// Benchmark particle-steps per second (and DualSPHysics 4.2 where its binary is present).
    Bench {
        #[arg(long)]
        threads: Option<usize>,
        /// Runs per program and case; the best is reported.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Comma-separated case names [default: all but the large GPU cases, `bench::LARGE_CASES`].
        #[arg(long)]
        cases: Option<String>,
        /// Folder with DualSPHysics4.2CPU_linux64 and GenCase4_linux64 [or SURFZONE_DSPH_DIR].
        #[arg(long)]
        dualsphysics: Option<PathBuf>,
        /// Multiplies each case's simulated time (more steps, steadier figures).
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// Also write the rows as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Compute backend(s) to measure: cpu, gpu, or both (cpu,gpu).
        #[arg(long, value_enum, value_delimiter = ',', default_value = "cpu")]
        backend: Vec<BackendChoice>,
        /// GPU adapter, by index or part of its name.
        #[arg(long)]
        adapter: Option<String>,
    },
}

#[derive(Subcommand)]
enum AnalyseCmd {
    /// Incident and reflected wave heights and Kr from 2 (Goda & Suzuki) or 3 (Mansard &
    /// Funke) vertical SWL gauge CSVs; gauge positions are read from the files.
    Reflection {
        /// GaugesSWL_<name>.csv files, 2 or 3.
        #[arg(num_args = 2..=3, required = true)]
        gauges: Vec<PathBuf>,
        /// Still water depth at the gauges (m).
        #[arg(long)]
        depth: f64,
        /// Start of the analysed window (s) [default: where all records begin].
        #[arg(long)]
        tmin: Option<f64>,
        /// End of the analysed window (s) [default: where the first record ends].
        #[arg(long)]
        tmax: Option<f64>,
        /// Lowest frequency analysed (Hz).
        #[arg(long)]
        fmin: Option<f64>,
        /// Highest frequency analysed (Hz).
        #[arg(long)]
        fmax: Option<f64>,
        /// Gravity (m/s²).
        #[arg(long, default_value_t = 9.81)]
        gravity: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum WavesCmd {
    /// A regular wave: length, celerities, and the paddle stroke that makes it (Biesel).
    #[command(allow_negative_numbers = true)]
    Regular {
        /// Still water depth at the paddle (m).
        #[arg(long)]
        depth: f64,
        /// Wave period (s).
        #[arg(long)]
        period: f64,
        /// Wave height (m).
        #[arg(long)]
        height: f64,
        /// Wave generation order: 1 (linear) or 2 (Stokes 2nd, Madsen's paddle correction).
        #[arg(long, default_value_t = 1)]
        order: u8,
        /// piston or flap.
        #[arg(long, default_value = "piston")]
        paddle: String,
        /// Flap hinge height above the bed (m), as DualSPHysics's variabledraft [default: 0].
        #[arg(long)]
        hinge: Option<f64>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// A steep regular wave by the stream-function method (Rienecker & Fenton).
    Stream {
        /// Still water depth (m).
        #[arg(long)]
        depth: f64,
        /// Wave height (m).
        #[arg(long)]
        height: f64,
        /// Wave period (s); or give --length.
        #[arg(long)]
        period: Option<f64>,
        /// Wavelength (m); or give --period.
        #[arg(long)]
        length: Option<f64>,
        /// Fourier terms.
        #[arg(long, default_value_t = 20)]
        terms: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// The paddle motion and theoretical elevation a scene's wavemakers produce, without SPH.
    Series {
        scene: PathBuf,
        /// Output folder [default: <scene stem>_out beside the scene].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A JONSWAP or Pierson-Moskowitz spectrum, normalised so that 4 sqrt(m0) = Hs.
    #[command(allow_negative_numbers = true)]
    Spectrum {
        /// jonswap or pm.
        #[arg(long)]
        spectrum: String,
        /// Significant wave height (m).
        #[arg(long)]
        hs: f64,
        /// Peak period (s).
        #[arg(long)]
        tp: f64,
        /// JONSWAP peak enhancement [default: 3.3].
        #[arg(long)]
        gamma: Option<f64>,
        /// Lowest frequency (Hz) [default: where S falls to 1 % of its peak].
        #[arg(long)]
        fmin: Option<f64>,
        /// Highest frequency (Hz) [default: where S falls to 1 % of its peak].
        #[arg(long)]
        fmax: Option<f64>,
        /// Frequency bins.
        #[arg(long, default_value_t = 200)]
        n: usize,
        /// Print JSON.
        #[arg(long, conflicts_with = "csv")]
        json: bool,
        /// Print CSV (f [Hz];S [m2/Hz]).
        #[arg(long)]
        csv: bool,
    },
}

#[derive(Subcommand)]
enum DemoCmd {
    /// Two-way coupling: the stub drives an SPH box's inlet and reads SPH's feedback.
    Coupled {
        #[arg(long, value_enum, default_value = "grpc")]
        transport: demo::Transport,
        #[arg(long, value_enum, default_value = "oneway")]
        case: demo::Case,
        #[arg(long)]
        out: PathBuf,
        /// Particle spacing (m).
        #[arg(long, default_value_t = 0.0125)]
        dp: f64,
        /// Periods analysed once the waves have settled (4 keeps each case within 5 minutes on
        /// 2 cores at the default dp; the validations' full forms analyse 6).
        #[arg(long, default_value_t = 4.0)]
        periods: f64,
        /// The SPH box's coefh (h = coefh·dp·sqrt(2)), the coupled box's default (every box's,
        /// open and coupled); a shorter h, such as 1.2, loses more of the wave along the box.
        #[arg(long, default_value_t = surfzone_service::scenes::coupled_box::DEFAULT_COEFH)]
        coefh: f64,
        #[arg(long)]
        threads: Option<usize>,
    },
}

fn main() {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("surfzone: {e}");
            std::process::exit(e.exit_code());
        }
    }
}

/// Prints a report as pretty JSON (the commands' `--json`).
fn print_json(r: &impl serde::Serialize) -> Result<(), CliError> {
    outln!(
        "{}",
        serde_json::to_string_pretty(r).map_err(|e| CliError::Other(e.to_string()))?
    );
    Ok(())
}

fn threads_or_all(t: Option<usize>) -> usize {
    t.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1))
}

fn dispatch(cmd: Cmd) -> Result<(), CliError> {
    match cmd {
        Cmd::Serve(args) => network::serve(args),
        Cmd::Token { what } => network::token(what),
        Cmd::BenchLoad(args) => network::bench_load(args),
        Cmd::Health { conn, json } => remote::health(&target(&conn)?, json),
        Cmd::Submit {
            scene,
            conn,
            tmax,
            tout,
            json,
        } => remote::submit(&target(&conn)?, &scene, tmax, tout, json),
        Cmd::Status { job, conn, json } => remote::status(&target(&conn)?, job.as_deref(), json),
        Cmd::Watch { job, conn, json } => remote::watch(&target(&conn)?, &job, json),
        Cmd::Fetch { job, conn, out } => remote::fetch(&target(&conn)?, &job, &out),
        Cmd::Cancel { job, conn, json } => remote::cancel(&target(&conn)?, &job, json),
        Cmd::Demo {
            what:
                DemoCmd::Coupled {
                    transport,
                    case,
                    out,
                    dp,
                    periods,
                    coefh,
                    threads,
                },
        } => {
            let r = demo::demo_coupled(&demo::DemoOptions {
                transport,
                case,
                out: out.clone(),
                dp,
                periods,
                coefh,
                threads: threads_or_all(threads),
                limits: demo::Limits::ISSUE,
            })?;
            outln!("demo coupled {:?} over {:?}: {}", case, transport, r.setup);
            for m in &r.metrics {
                outln!(
                    "  {:<34} {:>+9.4}  (limit {})  {}  {}",
                    m.name,
                    m.value,
                    m.limit,
                    if m.passed { "ok" } else { "FAILED" },
                    m.note
                );
            }
            let l = &r.latency;
            outln!(
                "  windows {}: round trip p50 {:.2} ms, p99 {:.2} ms; exchange (round trip − SPH) p50 {:.3} ms, p99 {:.3} ms; overhead {:.2} % of SPH time; {:.0} s wall",
                l.windows,
                1e3 * l.p50_round_trip_s,
                1e3 * l.p99_round_trip_s,
                1e3 * l.p50_exchange_s,
                1e3 * l.p99_exchange_s,
                100.0 * l.overhead_ratio,
                r.wall_s
            );
            outln!("  outputs in {}", out.display());
            if r.passed {
                Ok(())
            } else {
                Err(CliError::Other(
                    "demo coupled: a figure failed (see summary.json)".into(),
                ))
            }
        }
        Cmd::Run {
            scene,
            out,
            threads,
            tmax,
            tout,
            quiet,
            backend,
            adapter,
            checkpoint_every,
            checkpoint_wall,
            keep_checkpoints,
            restart,
            abort_in_checkpoint,
        } => {
            let s = run::run(&run::RunOptions {
                scene,
                out,
                threads,
                tmax,
                tout,
                quiet,
                no_snapshots: false,
                backend,
                adapter,
                control: None,
                checkpoints: run::CheckpointOptions {
                    every_s: checkpoint_every,
                    wall_min: checkpoint_wall,
                    keep: keep_checkpoints,
                    restart,
                    abort_in: abort_in_checkpoint.map(|nth| surfzone_service::checkpoint::AbortInWrite {
                        nth,
                        after_bytes: usize::MAX,
                    }),
                    optional: false,
                },
            })?;
            if let Some(r) = s.resumed.last() {
                outln!(
                    "resumed at t = {:.4} s (step {}) from {}",
                    r.time_s,
                    r.step,
                    r.checkpoint
                );
            }
            outln!(
                "completed {} steps to t = {:.4} s: {} particles, {:.3e} particle-steps/s on {}, {:.1} s",
                s.steps,
                s.time_simulated_s,
                s.n_fluid + s.n_boundary,
                s.particle_steps_per_s,
                s.device,
                s.wall_s
            );
            Ok(())
        }
        Cmd::Waves { what } => match what {
            WavesCmd::Regular {
                depth,
                period,
                height,
                order,
                paddle,
                hinge,
                json,
            } => {
                let r = waves::regular(depth, period, height, order, &paddle, hinge)?;
                if json {
                    print_json(&r)?;
                } else {
                    waves::print_regular(&r);
                }
                Ok(())
            }
            WavesCmd::Stream {
                depth,
                height,
                period,
                length,
                terms,
                json,
            } => {
                let r = waves::stream(depth, height, period, length, terms)?;
                if json {
                    print_json(&r)?;
                } else {
                    waves::print_stream(&r);
                }
                Ok(())
            }
            WavesCmd::Series { scene, out } => {
                for f in waves::series(&scene, out.as_deref())? {
                    outln!("wrote {}", f.display());
                }
                Ok(())
            }
            WavesCmd::Spectrum {
                spectrum,
                hs,
                tp,
                gamma,
                fmin,
                fmax,
                n,
                json,
                csv,
            } => {
                let r = waves::spectrum(&spectrum, hs, tp, gamma, fmin, fmax, n)?;
                if json {
                    print_json(&r)?;
                } else if csv {
                    out!("{}", waves::spectrum_csv(&r));
                } else {
                    waves::print_spectrum(&r);
                }
                Ok(())
            }
        },
        Cmd::Analyse {
            what:
                AnalyseCmd::Reflection {
                    gauges,
                    depth,
                    tmin,
                    tmax,
                    fmin,
                    fmax,
                    gravity,
                    json,
                },
        } => {
            let r = analyse::reflection(&analyse::ReflectionOptions {
                gauges,
                depth,
                tmin,
                tmax,
                fmin,
                fmax,
                g: gravity,
            })?;
            if json {
                print_json(&r)?;
            } else {
                analyse::print_reflection(&r);
            }
            Ok(())
        }
        Cmd::Adapters => {
            let list = surfzone_gpu::list_adapters();
            if list.is_empty() {
                outln!("no GPU adapters (install Mesa's lavapipe, Debian mesa-vulkan-drivers, for a CPU one)");
            }
            for a in list {
                outln!("{a}");
            }
            Ok(())
        }
        Cmd::Check { scene, json } => {
            let s = match run::read_scene(&scene)? {
                Ok(s) => s,
                Err(e) if json => {
                    print_json(&check::failure(&scene.display().to_string(), &e))?;
                    return Err(CliError::BadInput(format!(
                        "{} problems in {}",
                        e.all().count(),
                        scene.display()
                    )));
                }
                Err(e) => {
                    for w in &e.warnings {
                        eprintln!("warning: {w}");
                    }
                    return Err(e.into());
                }
            };
            let r = check::check(&s);
            if json {
                print_json(&r)?;
                Ok(())
            } else {
                check::print(&r)
            }
        }
        Cmd::Validate {
            name,
            full,
            list,
            threads,
            out,
            write_scene,
        } => {
            if list || name.is_none() {
                for v in validate::ALL {
                    outln!("{:<16} {}", v.name, v.about);
                }
                return if list {
                    Ok(())
                } else {
                    Err(CliError::BadInput("give a validation NAME (see --list)".into()))
                };
            }
            let v = validate::find(name.as_deref().unwrap_or_default())?;
            let mode = if full {
                validate::Mode::Full
            } else {
                validate::Mode::Reduced
            };
            if let Some(path) = write_scene {
                std::fs::write(&path, (v.scene)(mode)).map_err(|e| surfzone_service::error::io_err(&path, e))?;
                // The data files the scene names, beside it.
                let dir = path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
                for (name, text) in validate::data_files(v.name, mode) {
                    let p = dir.join(name);
                    std::fs::write(&p, text).map_err(|e| surfzone_service::error::io_err(&p, e))?;
                }
                return Ok(());
            }
            let r = (v.run)(mode, threads_or_all(threads))?;
            validate::print(&r);
            if let Some(dir) = out {
                validate::save(&r, &dir)?;
            }
            if r.passed {
                Ok(())
            } else {
                Err(CliError::Other(format!("validation {} failed", r.name)))
            }
        }
        Cmd::Bench {
            threads,
            repeat,
            cases,
            dualsphysics,
            scale,
            json,
            backend,
            adapter,
        } => {
            let threads = threads_or_all(threads);
            let wanted: Vec<&bench::Case> = match &cases {
                None => bench::CASES.iter().collect(),
                Some(list) => {
                    let mut v = Vec::new();
                    for n in list.split(',') {
                        v.push(bench::case_named(n.trim()).ok_or_else(|| {
                            CliError::BadInput(format!(
                                "no bench case '{n}' (known: {})",
                                bench::CASES
                                    .iter()
                                    .chain(bench::LARGE_CASES)
                                    .map(|c| c.name)
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ))
                        })?);
                    }
                    v
                }
            };
            let dsph = dualsphysics::find_dualsphysics(dualsphysics.as_deref());
            match &dsph {
                Some(d) => outln!(
                    "DualSPHysics 4.2 CPU found in {}: running it on the same cases, alternating with surfzone",
                    d.display()
                ),
                None => {
                    outln!("DualSPHysics 4.2 CPU not found (--dualsphysics DIR or SURFZONE_DSPH_DIR): surfzone only")
                }
            }
            outln!("{threads} threads, best of {repeat}");
            let work = std::env::temp_dir().join(format!("surfzone-bench-{}", std::process::id()));
            let mut rows = Vec::new();
            for c in wanted {
                let mut best_s: Vec<Option<bench::Row>> = vec![None; backend.len()];
                let mut best_d: Option<bench::Row> = None;
                for _ in 0..repeat.max(1) {
                    for (k, &b) in backend.iter().enumerate() {
                        let r = bench::run_surfzone(c, threads, scale, b, adapter.as_deref())?;
                        if best_s[k]
                            .as_ref()
                            .is_none_or(|x| r.particle_steps_per_s > x.particle_steps_per_s)
                        {
                            best_s[k] = Some(r);
                        }
                    }
                    if let Some(bin) = dsph.as_ref().filter(|_| !c.surfzone_only()) {
                        let r = bench::run_dualsphysics(c, bin, &work, threads, scale)?;
                        if best_d
                            .as_ref()
                            .is_none_or(|b| r.particle_steps_per_s > b.particle_steps_per_s)
                        {
                            best_d = Some(r);
                        }
                    }
                }
                rows.extend(best_s.into_iter().flatten());
                rows.extend(best_d);
            }
            let _ = std::fs::remove_dir_all(&work);
            bench::print_table(&rows);
            bench::print_ratios_and_scaling(&rows);
            if let Some(path) = json {
                std::fs::write(
                    &path,
                    serde_json::to_string_pretty(&rows).map_err(|e| CliError::Other(e.to_string()))?,
                )
                .map_err(|e| surfzone_service::error::io_err(&path, e))?;
            }
            Ok(())
        }
    }
}
