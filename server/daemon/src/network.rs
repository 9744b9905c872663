//! The command line's network side: `serve`'s flags (TLS, tokens, limits), the flags every
//! client command shares (`--server`, `--ca`, `--token-file`, a client certificate), and
//! `token new`.

use clap::{Args, Subcommand};
use std::path::PathBuf;
use surfzone_client::ConnectOptions;
use surfzone_service::CliError;
use surfzone_service::serve::{self, exposure::TlsFiles, limits::Limits};

pub const DEFAULT_SERVER: &str = "http://127.0.0.1:50051";

/// How a client command reaches the server.
#[derive(Args, Debug, Clone)]
pub struct ClientArgs {
    /// The server: http://HOST:PORT, https://HOST:PORT (TLS) or HOST:PORT.
    #[arg(long, default_value = DEFAULT_SERVER)]
    pub server: String,
    /// A PEM CA certificate to trust for https:// [env SURFZONE_CA; default: the system's roots].
    #[arg(long, value_name = "PEM")]
    pub ca: Option<PathBuf>,
    /// The client's certificate, for a server with mutual TLS [env SURFZONE_TLS_CERT].
    #[arg(long, value_name = "PEM", requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// The client certificate's key [env SURFZONE_TLS_KEY].
    #[arg(long, value_name = "PEM", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// A file whose first line is the tenant's token [env SURFZONE_TOKEN, or SURFZONE_TOKEN_FILE].
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
}

impl ClientArgs {
    /// The connection's options: these flags, the environment for the rest.
    pub fn options(&self) -> Result<ConnectOptions, CliError> {
        let bad = |e: surfzone_client::Error| CliError::BadInput(e.to_string());
        let token = self
            .token_file
            .as_deref()
            .map(surfzone_client::read_token_file)
            .transpose()
            .map_err(bad)?;
        ConnectOptions {
            ca: self.ca.clone(),
            cert: self.tls_cert.clone(),
            key: self.tls_key.clone(),
            token,
            domain: None,
        }
        .or_env()
        .map_err(bad)
    }
}

/// `surfzone serve`'s flags.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// gRPC address to listen on. A non-loopback address needs --tls-cert, --tls-key and
    /// --tokens, or --insecure.
    #[arg(long, default_value = "127.0.0.1:50051")]
    grpc: std::net::SocketAddr,
    /// Where jobs, their inputs and outputs, and session records are kept.
    #[arg(long, default_value = "surfzone-data")]
    data: PathBuf,
    /// Jobs run at once.
    #[arg(long, default_value_t = 1)]
    max_jobs: usize,
    /// Threads per simulation [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// zenoh endpoint to listen on (peer mode, multicast scouting off); "none" for no zenoh.
    /// Loopback only, unless --insecure (surfzone's zenoh has no TLS).
    #[arg(long, default_value = "tcp/127.0.0.1:7447")]
    zenoh_listen: String,
    /// zenoh endpoint to connect to (repeatable).
    #[arg(long)]
    zenoh_connect: Vec<String>,
    /// Seconds open requests and streams may go on after SIGTERM or Ctrl-C; running jobs
    /// write a checkpoint within them and run on from it at the next start.
    #[arg(long, default_value_t = 10.0)]
    shutdown_grace: f64,
    /// Minutes of wall-clock time between a running job's checkpoints; 0 for none but a
    /// stop's.
    #[arg(long, default_value_t = 10.0, value_name = "MINUTES")]
    checkpoint_minutes: f64,
    /// The server's TLS certificate (PEM, its chain after it).
    #[arg(long, value_name = "PEM", requires = "tls_key")]
    tls_cert: Option<PathBuf>,
    /// The server certificate's private key (PEM).
    #[arg(long, value_name = "PEM", requires = "tls_cert")]
    tls_key: Option<PathBuf>,
    /// Mutual TLS: only clients with a certificate from this CA (PEM) connect.
    #[arg(long, value_name = "PEM", requires = "tls_cert")]
    tls_client_ca: Option<PathBuf>,
    /// The tenants: one line each, `NAME SHA256_HEX_OF_TOKEN [admin]` (`surfzone token new`
    /// makes them); read again on SIGHUP.
    #[arg(long, value_name = "FILE")]
    tokens: Option<PathBuf>,
    /// Serve a non-loopback address without TLS and tokens, and zenoh off the loopback: for a
    /// network you trust.
    #[arg(long)]
    insecure: bool,
    #[command(flatten)]
    limits: LimitArgs,
}

/// `serve`'s limits; each refusal is RESOURCE_EXHAUSTED naming its flag.
#[derive(Args, Debug)]
struct LimitArgs {
    /// Bytes of one scene's XML.
    #[arg(long, default_value_t = Limits::default().scene_bytes)]
    max_scene_bytes: usize,
    /// Data files sent with one scene.
    #[arg(long, default_value_t = Limits::default().data_files)]
    max_data_files: usize,
    /// Bytes of one data file.
    #[arg(long, default_value_t = Limits::default().data_file_bytes)]
    max_data_file_bytes: usize,
    /// Bytes of one scene's data files together.
    #[arg(long, default_value_t = Limits::default().data_bytes)]
    max_data_bytes: usize,
    /// Bytes of one gRPC message (decoded).
    #[arg(long, default_value_t = Limits::default().message_bytes)]
    max_message_bytes: usize,
    /// Particles (fluid and boundary) of one job's or session's scene.
    #[arg(long, default_value_t = Limits::default().particles)]
    max_particles: usize,
    /// Simulated seconds of one job or session.
    #[arg(long, default_value_t = Limits::default().sim_time_s)]
    max_sim_time: f64,
    /// Bytes of one job's output folder (checked as it runs; the job fails, its data kept).
    #[arg(long, default_value_t = Limits::default().job_disk_bytes)]
    max_job_disk_bytes: u64,
    /// Jobs one tenant may have queued or running.
    #[arg(long, default_value_t = Limits::default().queued_per_tenant)]
    max_queued_per_tenant: usize,
    /// Coupling sessions one tenant may have open.
    #[arg(long, default_value_t = Limits::default().sessions_per_tenant)]
    max_sessions_per_tenant: usize,
    /// Coupling sessions open in all.
    #[arg(long, default_value_t = Limits::default().sessions)]
    max_sessions: usize,
    /// Window exchanges one session may ask for per second.
    #[arg(long, default_value_t = Limits::default().windows_per_second)]
    max_windows_per_second: f64,
}

impl LimitArgs {
    fn limits(&self) -> Result<Limits, CliError> {
        if !(self.max_sim_time.is_finite() && self.max_sim_time > 0.0) {
            return Err(CliError::BadInput(format!(
                "--max-sim-time must be > 0 seconds, got {}",
                self.max_sim_time
            )));
        }
        if !(self.max_windows_per_second.is_finite() && self.max_windows_per_second > 0.0) {
            return Err(CliError::BadInput(format!(
                "--max-windows-per-second must be > 0, got {}",
                self.max_windows_per_second
            )));
        }
        if self.max_message_bytes < self.max_scene_bytes + self.max_data_bytes {
            tracing::warn!(
                "--max-message-bytes {} is under --max-scene-bytes + --max-data-bytes: a scene sent with all its data may not fit one message",
                self.max_message_bytes
            );
        }
        Ok(Limits {
            scene_bytes: self.max_scene_bytes,
            data_files: self.max_data_files,
            data_file_bytes: self.max_data_file_bytes,
            data_bytes: self.max_data_bytes,
            message_bytes: self.max_message_bytes,
            particles: self.max_particles,
            sim_time_s: self.max_sim_time,
            job_disk_bytes: self.max_job_disk_bytes,
            queued_per_tenant: self.max_queued_per_tenant,
            sessions_per_tenant: self.max_sessions_per_tenant,
            sessions: self.max_sessions,
            windows_per_second: self.max_windows_per_second,
        })
    }
}

/// `surfzone serve`.
pub fn serve(a: ServeArgs) -> Result<(), CliError> {
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    if !(a.shutdown_grace.is_finite() && (0.0..=3600.0).contains(&a.shutdown_grace)) {
        return Err(CliError::BadInput(format!(
            "--shutdown-grace must be 0 to 3600 seconds, got {}",
            a.shutdown_grace
        )));
    }
    if !(a.checkpoint_minutes.is_finite() && a.checkpoint_minutes >= 0.0) {
        return Err(CliError::BadInput(format!(
            "--checkpoint-minutes must be 0 or more, got {}",
            a.checkpoint_minutes
        )));
    }
    tracing_subscriber::fmt()
        .with_ansi(false)
        .with_writer(std::io::stderr)
        .init();
    let limits = a.limits.limits()?;
    let tls = match (a.tls_cert, a.tls_key) {
        (Some(cert), Some(key)) => Some(TlsFiles {
            cert,
            key,
            client_ca: a.tls_client_ca,
        }),
        _ => None,
    };
    serve::serve(serve::ServeOptions {
        grpc: a.grpc,
        data: a.data,
        max_jobs: a.max_jobs,
        threads,
        zenoh_listen: if a.zenoh_listen == "none" {
            vec![]
        } else {
            vec![a.zenoh_listen]
        },
        zenoh_connect: a.zenoh_connect,
        shutdown_grace: std::time::Duration::from_secs_f64(a.shutdown_grace),
        checkpoint_minutes: (a.checkpoint_minutes > 0.0).then_some(a.checkpoint_minutes),
        tls,
        tokens: a.tokens,
        insecure: a.insecure,
        limits,
    })
}

#[derive(Subcommand, Debug)]
pub enum TokenCmd {
    /// A fresh token for tenant NAME: the token on the first line (give it to the tenant), the
    /// tokens file's line for it on the second (add it to `serve --tokens FILE`).
    New {
        name: String,
        /// The tenant sees every tenant's jobs and sessions.
        #[arg(long)]
        admin: bool,
    },
}

pub fn token(cmd: TokenCmd) -> Result<(), CliError> {
    match cmd {
        TokenCmd::New { name, admin } => {
            let (token, line) = serve::auth::new_token(&name, admin).map_err(CliError::BadInput)?;
            surfzone_service::outln!("{token}");
            surfzone_service::outln!("{line}");
            Ok(())
        }
    }
}

/// `surfzone bench-load`'s flags.
#[derive(Args, Debug)]
pub struct LoadArgs {
    /// Seconds the load is held.
    #[arg(long, default_value_t = 120.0)]
    seconds: f64,
    /// Coupled sessions exchanging windows at once.
    #[arg(long, default_value_t = 8)]
    sessions: usize,
    /// Jobs queued at the start.
    #[arg(long, default_value_t = 50)]
    jobs: usize,
    /// Status calls a second.
    #[arg(long, default_value_t = 200.0)]
    status_rate: f64,
    /// Threads per simulation.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Also write the figures as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// `surfzone bench-load`.
pub fn bench_load(a: LoadArgs) -> Result<(), CliError> {
    use surfzone_service::load_bench::{LoadOptions, bench_load};
    if !(a.seconds.is_finite() && a.seconds >= 3.0 && a.status_rate.is_finite() && a.status_rate > 0.0) {
        return Err(CliError::BadInput(
            "--seconds must be at least 3 and --status-rate > 0".into(),
        ));
    }
    let r = bench_load(&LoadOptions {
        seconds: a.seconds,
        sessions: a.sessions,
        jobs: a.jobs,
        status_rate: a.status_rate,
        threads: a.threads.max(1),
    })?;
    surfzone_service::outln!(
        "bench-load: {:.0} s on loopback, {} sessions, {} jobs queued, {:.0} status calls/s asked",
        r.seconds,
        r.sessions,
        r.jobs_submitted,
        a.status_rate
    );
    surfzone_service::outln!(
        "  windows        {:>7}   p50 {:>8.1} ms   p99 {:>8.1} ms   ({:.1}/s before the stalled peer, {:.1}/s with it)",
        r.windows,
        r.window_p50_ms,
        r.window_p99_ms,
        r.window_rate_before_stall,
        r.window_rate_during_stall
    );
    surfzone_service::outln!(
        "  status calls   {:>7}   p50 {:>8.2} ms   p99 {:>8.2} ms   ({:.1}/s)",
        r.status_calls,
        r.status_p50_ms,
        r.status_p99_ms,
        r.status_rate
    );
    surfzone_service::outln!(
        "  jobs           {} completed, {} queued or running, {} lost",
        r.jobs_completed,
        r.jobs_queued_or_running,
        r.jobs_lost
    );
    surfzone_service::outln!("  errors         {} {:?}", r.errors, r.first_errors);
    surfzone_service::outln!("  peak RSS       {:.0} MB", r.peak_rss_mb);
    if let Some(p) = a.json {
        let text = serde_json::to_string_pretty(&r).map_err(|e| CliError::Other(e.to_string()))?;
        std::fs::write(&p, text).map_err(|e| surfzone_service::error::io_err(&p, e))?;
    }
    Ok(())
}
