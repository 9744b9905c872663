//! `surfzone serve`: the long-running server. gRPC (tonic) carries the coupling service, the
//! jobs service, health and reflection. Simulations run on worker threads (one per coupling
//! session, `--max-jobs` for jobs) and take requests as commands between steps: network tasks
//! never touch particle arrays. Every coupling and jobs call passes the token gate (`auth`) and
//! the limits (`limits`); TLS and the exposure rule are `exposure`'s; see docs/security.md.

pub mod auth;
pub mod coupling;
pub mod exposure;
pub mod job_files;
pub mod jobs;
pub mod limits;
pub mod session;
pub mod zenoh_bridge;

use crate::error::CliError;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use surfzone_proto::v1 as pb;

/// What `surfzone serve` was asked for.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    pub grpc: SocketAddr,
    pub data: PathBuf,
    pub max_jobs: usize,
    /// Threads per simulation (a session or a job).
    pub threads: usize,
    /// zenoh endpoints to listen on and to connect to; no zenoh when both are empty.
    pub zenoh_listen: Vec<String>,
    pub zenoh_connect: Vec<String>,
    /// After a stop (SIGTERM, Ctrl-C, [`ServerHandle::stop`]), how long open requests and
    /// streams (a peer's window exchange, a watch) may go on before they are closed.
    pub shutdown_grace: std::time::Duration,
    /// Wall-clock minutes between a running job's checkpoints (None: only at a stop).
    pub checkpoint_minutes: Option<f64>,
    /// TLS on gRPC (None: plain HTTP/2).
    pub tls: Option<exposure::TlsFiles>,
    /// The tenants' tokens file (None: every call is the anonymous tenant).
    pub tokens: Option<PathBuf>,
    /// Serve a non-loopback address without TLS and tokens, and zenoh off the loopback.
    pub insecure: bool,
    pub limits: limits::Limits,
}

impl ServeOptions {
    /// A loopback server on a free port with zenoh on a free port too (tests, demos).
    pub fn loopback(data: PathBuf, threads: usize) -> Result<ServeOptions, String> {
        Ok(ServeOptions {
            grpc: "127.0.0.1:0".parse().map_err(|e| format!("{e}"))?,
            data,
            max_jobs: 1,
            threads,
            zenoh_listen: vec![format!("tcp/127.0.0.1:{}", free_port()?)],
            zenoh_connect: vec![],
            shutdown_grace: std::time::Duration::from_secs(2),
            checkpoint_minutes: Some(10.0),
            tls: None,
            tokens: None,
            insecure: false,
            limits: limits::Limits::default(),
        })
    }

    /// The zenoh endpoint a peer connects to: the first it listens on.
    pub fn zenoh_endpoint(&self) -> Option<&str> {
        self.zenoh_listen.first().map(String::as_str)
    }
}

/// A loopback TCP port free now.
pub fn free_port() -> Result<u16, String> {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .map_err(|e| format!("no free port: {e}"))
}

pub(crate) fn unix_ms() -> u128 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis())
        .unwrap_or(0)
}

/// A server running on its own threads (tests, demos): its address and a way to stop it.
pub struct ServerHandle {
    pub addr: SocketAddr,
    /// The zenoh endpoint it listens on, if any.
    pub zenoh: Option<String>,
    tls: bool,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<Result<(), String>>>,
}

impl ServerHandle {
    /// `https://localhost:PORT` when the server has TLS (a certificate names the host, not
    /// the address), `http://127.0.0.1:PORT` otherwise.
    pub fn url(&self) -> String {
        if self.tls {
            format!("https://localhost:{}", self.addr.port())
        } else {
            format!("http://{}", self.addr)
        }
    }

    /// Stops accepting requests and waits for the server's tasks to end.
    pub fn stop(mut self) -> Result<(), String> {
        self.shutdown()
    }

    fn shutdown(&mut self) -> Result<(), String> {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        match self.thread.take() {
            Some(t) => t.join().map_err(|_| "the server thread panicked".to_string())?,
            None => Ok(()),
        }
    }
}

impl Drop for ServerHandle {
    fn drop(&mut self) {
        let _ = self.shutdown();
    }
}

async fn serve_on(
    listener: tokio::net::TcpListener,
    opts: ServeOptions,
    stop: impl std::future::Future<Output = ()> + Send + 'static,
    ready: Option<std::sync::mpsc::Sender<Result<(), String>>>,
) -> Result<(), String> {
    let r = setup(&opts).await;
    if let Some(tx) = ready {
        let _ = tx.send(r.as_ref().map(|_| ()).map_err(String::clone));
    }
    let (store, zenoh, _token, auth) = r?;
    serve_ready(listener, opts, stop, store, zenoh, auth).await
}

type Setup = (
    Arc<jobs::Store>,
    Option<zenoh::Session>,
    Option<zenoh::liveliness::LivelinessToken>,
    Arc<auth::Auth>,
);

/// The exposure rule and the tokens, the job store (its workers started) and the zenoh session
/// with the server's liveliness token.
async fn setup(opts: &ServeOptions) -> Result<Setup, String> {
    let zenoh_all: Vec<String> = opts.zenoh_listen.iter().chain(&opts.zenoh_connect).cloned().collect();
    exposure::check(
        opts.grpc,
        opts.tls.is_some(),
        opts.tokens.is_some(),
        &zenoh_all,
        opts.insecure,
    )?;
    let auth = match &opts.tokens {
        Some(p) => auth::Auth::from_file(p)?,
        None => auth::Auth::open_door(),
    };
    reload_on_sighup(auth.clone());
    let store = jobs::Store::open(&opts.data, opts.threads, opts.checkpoint_minutes, opts.limits.clone())?;
    store.start_workers(opts.max_jobs);
    let zenoh = if opts.zenoh_listen.is_empty() && opts.zenoh_connect.is_empty() {
        None
    } else {
        Some(zenoh_bridge::open(&opts.zenoh_listen, &opts.zenoh_connect).await?)
    };
    // The server's liveliness token, held while it serves.
    let token = match &zenoh {
        Some(z) => Some(
            z.liveliness()
                .declare_token(format!("surfzone/server/{}", z.zid()))
                .await
                .map_err(|e| format!("zenoh liveliness: {e}"))?,
        ),
        None => None,
    };
    Ok((store, zenoh, token, auth))
}

async fn serve_ready(
    listener: tokio::net::TcpListener,
    opts: ServeOptions,
    stop: impl std::future::Future<Output = ()> + Send + 'static,
    store: Arc<jobs::Store>,
    zenoh: Option<zenoh::Session>,
    auth: Arc<auth::Auth>,
) -> Result<(), String> {
    use tonic::service::interceptor::InterceptedService;
    let grace = opts.shutdown_grace;
    // Set at a stop: new jobs and sessions are refused UNAVAILABLE from then on.
    let draining = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let coupling = coupling::CouplingService::new(
        opts.data.clone(),
        opts.threads,
        zenoh,
        auth.clone(),
        opts.limits.clone(),
        draining.clone(),
    );
    let sessions = coupling.sessions();
    let jobs = jobs::JobsService {
        store: Arc::clone(&store),
        draining: draining.clone(),
    };
    let (reporter, health) = tonic_health::server::health_reporter();
    reporter
        .set_serving::<pb::coupling_server::CouplingServer<coupling::CouplingService>>()
        .await;
    reporter
        .set_serving::<pb::jobs_server::JobsServer<jobs::JobsService>>()
        .await;
    let reflection = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(pb::FILE_DESCRIPTOR_SET)
        .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
        .build_v1()
        .map_err(|e| format!("reflection: {e}"))?;
    tracing::info!(addr = %listener.local_addr().map(|a| a.to_string()).unwrap_or_default(), data = %opts.data.display(), "serving gRPC");
    // A stop drains first, the server still answering: health says NOT_SERVING, new jobs and
    // sessions are refused, running jobs write a checkpoint (within the grace) and are queued
    // to run on at the next start, open sessions are closed (their records written). Then
    // tonic stops; a client that keeps a stream open (a watch) gets the grace again, no more.
    let (stopped_tx, stopped_rx) = tokio::sync::oneshot::channel::<()>();
    let suspending = Arc::clone(&store);
    let health_reporter = reporter.clone();
    let stop = async move {
        stop.await;
        health_reporter
            .set_not_serving::<pb::coupling_server::CouplingServer<coupling::CouplingService>>()
            .await;
        health_reporter
            .set_not_serving::<pb::jobs_server::JobsServer<jobs::JobsService>>()
            .await;
        health_reporter
            .set_service_status("", tonic_health::ServingStatus::NotServing)
            .await;
        draining.store(true, std::sync::atomic::Ordering::SeqCst);
        tracing::info!("stopping: health NOT_SERVING, no new work taken");
        let _ = tokio::task::spawn_blocking(move || suspending.suspend_running(grace)).await;
        coupling::close_all(&sessions).await;
        let _ = stopped_tx.send(());
    };
    let mut builder = tonic::transport::Server::builder()
        .tcp_nodelay(true)
        .layer(tower::util::MapResponseLayer::new(limits::name_message_limit));
    if let Some(t) = &opts.tls {
        builder = builder
            .tls_config(t.server_config()?)
            .map_err(|e| format!("TLS: {e}"))?;
    }
    let gate = auth::Gate(auth);
    let max_message = opts.limits.message_bytes;
    // Health stays open (a container's probe has no token); reflection describes only the
    // public protocol.
    let server = builder
        .add_service(health)
        .add_service(reflection)
        .add_service(InterceptedService::new(
            pb::coupling_server::CouplingServer::new(coupling).max_decoding_message_size(max_message),
            gate.clone(),
        ))
        .add_service(InterceptedService::new(
            pb::jobs_server::JobsServer::new(jobs)
                .max_decoding_message_size(max_message)
                // A job's outputs (VTU, CSV: text and f32 arrays) compress 3–10×; tonic
                // compresses only for clients that ask for it.
                .send_compressed(tonic::codec::CompressionEncoding::Gzip)
                .accept_compressed(tonic::codec::CompressionEncoding::Gzip),
            gate,
        ))
        .serve_with_incoming_shutdown(tokio_stream::wrappers::TcpListenerStream::new(listener), stop);
    let served = tokio::select! {
        r = server => r.map_err(|e| format!("gRPC server: {e}")),
        () = async {
            if stopped_rx.await.is_ok() {
                tokio::time::sleep(grace).await;
            } else {
                std::future::pending::<()>().await;
            }
        } => {
            tracing::warn!(grace_s = grace.as_secs_f64(), "connections still open after the stop's grace: closed");
            Ok(())
        }
    };
    served
}

fn runtime() -> Result<tokio::runtime::Runtime, String> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the server's runtime: {e}"))
}

/// Starts a server on its own threads and returns once it listens.
pub fn start(opts: ServeOptions) -> Result<ServerHandle, String> {
    let zenoh = opts.zenoh_endpoint().map(str::to_string);
    let tls = opts.tls.is_some();
    let std_listener = std::net::TcpListener::bind(opts.grpc).map_err(|e| format!("--grpc {}: {e}", opts.grpc))?;
    std_listener.set_nonblocking(true).map_err(|e| e.to_string())?;
    let addr = std_listener.local_addr().map_err(|e| e.to_string())?;
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let thread = std::thread::Builder::new()
        .name("surfzone-serve".into())
        .spawn(move || {
            let rt = runtime()?;
            rt.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(std_listener).map_err(|e| e.to_string())?;
                serve_on(
                    listener,
                    opts,
                    async {
                        let _ = stop_rx.await;
                    },
                    Some(ready_tx),
                )
                .await
            })
        })
        .map_err(|e| e.to_string())?;
    match ready_rx.recv_timeout(std::time::Duration::from_secs(60)) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(e),
        Err(_) => return Err("the server did not start within 60 s".into()),
    }
    Ok(ServerHandle {
        addr,
        zenoh,
        tls,
        stop: Some(stop_tx),
        thread: Some(thread),
    })
}

/// Reads the tokens file again on each SIGHUP ([`auth::Auth::reload`]; a file that no longer
/// reads leaves the table in force).
fn reload_on_sighup(auth: Arc<auth::Auth>) {
    #[cfg(unix)]
    if auth.enabled() {
        let Ok(mut hup) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::hangup()) else {
            return tracing::warn!("SIGHUP cannot be caught here: the tokens file is read only at the start");
        };
        tokio::spawn(async move {
            while hup.recv().await.is_some() {
                match auth.reload() {
                    Ok(n) => tracing::info!(tenants = n, "SIGHUP: the tokens file read again"),
                    Err(e) => tracing::error!("SIGHUP: {e}; the tokens read before stay in force"),
                }
            }
        });
    }
    #[cfg(not(unix))]
    let _ = auth;
}

/// `surfzone serve`: runs until Ctrl-C or SIGTERM.
pub fn serve(opts: ServeOptions) -> Result<(), CliError> {
    std::fs::create_dir_all(&opts.data).map_err(|e| crate::error::io_err(&opts.data, e))?;
    let rt = runtime().map_err(CliError::Other)?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind(opts.grpc)
            .await
            .map_err(|e| CliError::BadInput(format!("--grpc {}: {e}", opts.grpc)))?;
        eprintln!(
            "surfzone serve: gRPC{} on {}, zenoh on {:?} (connecting to {:?}), data in {}, {}",
            if opts.tls.is_some() { " (TLS)" } else { "" },
            opts.grpc,
            opts.zenoh_listen,
            opts.zenoh_connect,
            opts.data.display(),
            match &opts.tokens {
                Some(p) => format!("tokens from {}", p.display()),
                None => "no tokens".into(),
            }
        );
        serve_on(
            listener,
            opts,
            async {
                let ctrl_c = tokio::signal::ctrl_c();
                #[cfg(unix)]
                {
                    let mut term = match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
                        Ok(t) => t,
                        Err(_) => {
                            let _ = ctrl_c.await;
                            return;
                        }
                    };
                    tokio::select! {
                        _ = ctrl_c => {},
                        _ = term.recv() => {},
                    }
                }
                #[cfg(not(unix))]
                {
                    let _ = ctrl_c.await;
                }
            },
            None,
        )
        .await
        .map_err(CliError::Other)
    })
}
