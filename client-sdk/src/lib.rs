//! surfzone's client SDK: what an external wave model links to couple with a surfzone server,
//! and a client for its jobs service.
//!
//! The window exchange runs over gRPC (`Participant::connect`) or zenoh
//! (`Participant::connect_zenoh`: the same protobuf messages as zenoh puts) with the same
//! semantics.
//!
//! The participant API has the shape solver developers know from preCICE: connect, open a
//! session (or attach to one), handshake (constants, clock, feedback points), read the zone
//! layout and the window size, write each zone's samples, advance, read SPH's feedback,
//! finalize. Calls block (the SDK drives its own tokio runtime), errors are values and every
//! call that waits on the server has a timeout.
//!
//! ```no_run
//! use std::time::Duration;
//! use surfzone_client::{Participant, proto};
//! # fn main() -> Result<(), surfzone_client::Error> {
//! let mut p = Participant::connect("http://127.0.0.1:50051", Duration::from_secs(10))?;
//! let opened = p.open_session("<case>…</case>", vec![], "demo", Duration::from_secs(30))?;
//! let reply = p.handshake(proto::HandshakeRequest {
//!     constants: opened.constants,
//!     tick_seconds: 1e-6,
//!     window_ticks: 50_000,
//!     end_tick: 10_000_000,
//!     ..Default::default()
//! })?;
//! while p.is_coupling_ongoing() {
//!     let (t0, t1) = p.window_span();
//!     let samples = vec![/* η, u, w at t0 … t1 on the zone's grid */];
//!     p.write_zone(0, samples);
//!     let out = p.advance()?;
//!     let _feedback = &out.feedback;
//! }
//! p.finalize()?;
//! # Ok(()) }
//! ```

mod connect;
mod jobs;
pub mod replay;
pub use connect::{Bearer, ConnectOptions, Transport, health, read_token_file, server_url};
pub use jobs::{JobsClient, is_terminal};

pub use surfzone_proto::v1 as proto;

use connect::channel;
use proto::coupling_client::CouplingClient;
use std::future::IntoFuture;
use std::time::Duration;
use tokio::runtime::Runtime;
use tokio::sync::mpsc;

/// What can go wrong talking to a server.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("cannot connect to {url}: {message}")]
    Connect { url: String, message: String },
    #[error("{what}: no answer within {after:?}")]
    Timeout { what: String, after: Duration },
    /// The server refused the request (its message names the field and the rule).
    #[error("{what}: refused ({code:?}): {message}")]
    Refused {
        what: String,
        code: tonic::Code,
        message: String,
    },
    #[error("{0}")]
    Protocol(String),
    #[error("cannot start the SDK's runtime: {0}")]
    Runtime(String),
    /// The connection's options (TLS files, token) cannot be used.
    #[error("{0}")]
    Config(String),
}

impl Error {
    fn status(what: &str, s: tonic::Status) -> Error {
        Error::Refused {
            what: what.into(),
            code: s.code(),
            message: s.message().into(),
        }
    }
}

pub(crate) fn runtime() -> Result<Runtime, Error> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .map_err(|e| Error::Runtime(e.to_string()))
}

/// Waits for `f` at most `timeout`; a transport status becomes `Refused`.
pub(crate) fn call<T>(
    rt: &Runtime,
    what: &str,
    timeout: Duration,
    f: impl std::future::Future<Output = Result<tonic::Response<T>, tonic::Status>>,
) -> Result<T, Error> {
    match rt.block_on(async { tokio::time::timeout(timeout, f).await }) {
        Err(_) => Err(Error::Timeout {
            what: what.into(),
            after: timeout,
        }),
        Ok(Err(s)) => Err(Error::status(what, s)),
        Ok(Ok(r)) => Ok(r.into_inner()),
    }
}

/// The open window exchange stream.
struct Stream {
    tx: mpsc::Sender<proto::WindowInput>,
    rx: tonic::Streaming<proto::WindowOutput>,
}

/// The zenoh data plane of a participant: windows out on `surfzone/<session>/window/in`,
/// answers back on `.../window/out`.
struct ZenohLink {
    session: zenoh::Session,
    replies: Option<zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>>,
}

fn code_named(name: &str) -> tonic::Code {
    use tonic::Code::*;
    match name {
        "InvalidArgument" => InvalidArgument,
        "FailedPrecondition" => FailedPrecondition,
        "NotFound" => NotFound,
        "Aborted" => Aborted,
        "Unavailable" => Unavailable,
        "Internal" => Internal,
        "Unauthenticated" => Unauthenticated,
        "ResourceExhausted" => ResourceExhausted,
        _ => Unknown,
    }
}

/// Opens a zenoh session in peer mode connected to `endpoint` (no listening, no multicast
/// scouting).
async fn open_zenoh(endpoint: &str) -> Result<zenoh::Session, Error> {
    let mut c = zenoh::Config::default();
    let conf = |e: zenoh::Error| Error::Connect {
        url: endpoint.into(),
        message: format!("zenoh config: {e}"),
    };
    c.insert_json5("mode", "\"peer\"").map_err(conf)?;
    c.insert_json5("listen/endpoints", "[]").map_err(conf)?;
    c.insert_json5("connect/endpoints", &format!("[{endpoint:?}]"))
        .map_err(conf)?;
    c.insert_json5("scouting/multicast/enabled", "false").map_err(conf)?;
    zenoh::open(c).await.map_err(|e| Error::Connect {
        url: endpoint.into(),
        message: format!("zenoh: {e}"),
    })
}

/// A coupling participant (the wave model's side of a session).
pub struct Participant {
    rt: Runtime,
    url: String,
    client: CouplingClient<Transport>,
    /// TLS and the token (kept for a reconnect; the token goes on every zenoh put too).
    opts: ConnectOptions,
    timeout: Duration,
    session: String,
    zones: Vec<proto::ZoneLayout>,
    tick_seconds: f64,
    window_ticks: i64,
    end_tick: i64,
    windows: u64,
    /// The next window to send, and the last one sent (for a re-send).
    window: u64,
    pending: Vec<proto::ZoneInput>,
    last_sent: Option<proto::WindowInput>,
    stream: Option<Stream>,
    zenoh: Option<ZenohLink>,
    /// Where the accepted handshake and windows are recorded (see `replay`).
    recorder: Option<replay::Recorder>,
}

impl Participant {
    /// Connects to a server (`http://host:port`, `https://host:port`); `timeout` bounds every
    /// later call's wait. TLS files and the token come from the environment
    /// ([`ConnectOptions::from_env`]).
    pub fn connect(url: &str, timeout: Duration) -> Result<Participant, Error> {
        Participant::connect_with(url, timeout, ConnectOptions::from_env()?)
    }

    /// As [`Participant::connect`], with these TLS files and token.
    pub fn connect_with(url: &str, timeout: Duration, opts: ConnectOptions) -> Result<Participant, Error> {
        let rt = runtime()?;
        let ch = channel(&rt, url, timeout, &opts)?;
        Ok(Participant {
            rt,
            url: url.into(),
            client: CouplingClient::new(ch).max_decoding_message_size(64 << 20),
            opts,
            timeout,
            session: String::new(),
            zones: Vec::new(),
            tick_seconds: 0.0,
            window_ticks: 0,
            end_tick: 0,
            windows: 0,
            window: 0,
            pending: Vec::new(),
            last_sent: None,
            stream: None,
            zenoh: None,
            recorder: None,
        })
    }

    /// Records the handshake and every window the server accepts from now on to `path`, for
    /// [`replay::replay`] (call before the handshake).
    pub fn record_to(&mut self, path: &std::path::Path) -> Result<(), Error> {
        self.recorder = Some(replay::Recorder::create(path)?);
        Ok(())
    }

    /// Connects with the windows on zenoh: control (open, handshake, state, close) over gRPC at
    /// `url`, the window exchange as zenoh puts to and from the server's `zenoh_endpoint`
    /// (e.g. `tcp/127.0.0.1:7447`). The semantics are gRPC's: the same refusals, timeouts and
    /// re-sends.
    pub fn connect_zenoh(url: &str, zenoh_endpoint: &str, timeout: Duration) -> Result<Participant, Error> {
        Participant::connect_zenoh_with(url, zenoh_endpoint, timeout, ConnectOptions::from_env()?)
    }

    /// As [`Participant::connect_zenoh`], with these TLS files (gRPC's) and token (both
    /// planes').
    pub fn connect_zenoh_with(
        url: &str,
        zenoh_endpoint: &str,
        timeout: Duration,
        opts: ConnectOptions,
    ) -> Result<Participant, Error> {
        let mut p = Participant::connect_with(url, timeout, opts)?;
        let z =
            p.rt.block_on(async { tokio::time::timeout(timeout, open_zenoh(zenoh_endpoint)).await })
                .map_err(|_| Error::Timeout {
                    what: format!("zenoh connect to {zenoh_endpoint}"),
                    after: timeout,
                })??;
        p.zenoh = Some(ZenohLink {
            session: z,
            replies: None,
        });
        Ok(p)
    }

    /// Subscribes to the session's answers on zenoh (before any window is put).
    fn zenoh_subscribe(&mut self) -> Result<(), Error> {
        let key = format!("surfzone/{}/window/out", self.session);
        let timeout = self.timeout;
        let Some(z) = self.zenoh.as_mut() else { return Ok(()) };
        let sub = self
            .rt
            .block_on(async {
                tokio::time::timeout(timeout, z.session.declare_subscriber(key.clone()).into_future()).await
            })
            .map_err(|_| Error::Timeout {
                what: format!("zenoh subscribe {key}"),
                after: timeout,
            })?
            .map_err(|e| Error::Protocol(format!("zenoh subscribe {key}: {e}")))?;
        z.replies = Some(sub);
        Ok(())
    }

    /// One window over zenoh: put it, wait for its answer (re-putting every 5 s of silence:
    /// the server answers a repeat from its record).
    fn exchange_zenoh(&mut self, input: proto::WindowInput) -> Result<proto::WindowOutput, Error> {
        use prost::Message;
        if self.zenoh.as_ref().is_some_and(|z| z.replies.is_none()) {
            self.zenoh_subscribe()?;
        }
        let timeout = self.timeout;
        let key = format!("surfzone/{}/window/in", self.session);
        let Some(z) = self.zenoh.as_ref() else {
            return Err(Error::Protocol("no zenoh link".into()));
        };
        let Some(sub) = z.replies.as_ref() else {
            return Err(Error::Protocol("no zenoh subscriber".into()));
        };
        let bytes = input.encode_to_vec();
        let token = self.opts.token.clone().unwrap_or_default();
        let (window, attempt) = (input.window, input.attempt);
        self.rt.block_on(async {
            let deadline = tokio::time::Instant::now() + timeout;
            loop {
                z.session
                    .put(key.clone(), bytes.clone())
                    .attachment(token.as_bytes().to_vec())
                    .await
                    .map_err(|e| Error::Protocol(format!("zenoh put {key}: {e}")))?;
                let resend = tokio::time::Instant::now() + Duration::from_secs(5);
                loop {
                    let until = resend.min(deadline);
                    let sample = match tokio::time::timeout_at(until, sub.recv_async()).await {
                        Err(_) if until == deadline => {
                            return Err(Error::Timeout {
                                what: format!("window {window} over zenoh"),
                                after: timeout,
                            });
                        }
                        Err(_) => break,
                        Ok(Err(e)) => return Err(Error::Protocol(format!("zenoh: {e}"))),
                        Ok(Ok(s)) => s,
                    };
                    let reply = proto::WindowReply::decode(sample.payload().to_bytes().as_ref())
                        .map_err(|e| Error::Protocol(format!("zenoh reply: {e}")))?;
                    match reply.result {
                        Some(proto::window_reply::Result::Output(o)) if o.window == window && o.attempt == attempt => {
                            return Ok(o);
                        }
                        Some(proto::window_reply::Result::Refusal(r)) if r.window == window && r.attempt == attempt => {
                            return Err(Error::Refused {
                                what: format!("window {window}"),
                                code: code_named(&r.code),
                                message: r.message,
                            });
                        }
                        // An answer to an earlier window or attempt: not ours.
                        _ => {}
                    }
                }
            }
        })
    }

    /// Opens a session from a scene whose zones take coupled data. Without a message for
    /// `session_timeout` the server fails the session and frees it.
    pub fn open_session(
        &mut self,
        scene_xml: &str,
        files: Vec<proto::DataFile>,
        name: &str,
        session_timeout: Duration,
    ) -> Result<proto::OpenSessionReply, Error> {
        let req = proto::OpenSessionRequest {
            scene_xml: scene_xml.into(),
            files,
            name: name.into(),
            timeout_ms: session_timeout.as_millis().min(u32::MAX as u128) as u32,
        };
        let mut c = self.client.clone();
        let reply = call(&self.rt, "OpenSession", self.timeout, c.open_session(req))?;
        self.session = reply.session.clone();
        self.zones = reply.zones.clone();
        Ok(reply)
    }

    /// Attaches to a session opened elsewhere (this process restarted, a monitor): its state,
    /// closing it and hand-built windows ([`Participant::send_window`]) then address it.
    pub fn attach(&mut self, session: &str) {
        self.session = session.into();
        self.stream = None;
        if let Some(z) = self.zenoh.as_mut() {
            z.replies = None;
        }
    }

    /// Sends a hand-built window as it is (`advance` builds them from the written zones) and
    /// returns the server's answer; the participant's own window counter does not move.
    pub fn send_window(&mut self, mut input: proto::WindowInput) -> Result<proto::WindowOutput, Error> {
        if input.session.is_empty() {
            input.session = self.session.clone();
        }
        self.exchange(input)
    }

    /// The session this participant talks to.
    pub fn session(&self) -> &str {
        &self.session
    }

    /// The peer's constants, clock and feedback points; the server refuses a mismatch.
    pub fn handshake(&mut self, mut req: proto::HandshakeRequest) -> Result<proto::HandshakeReply, Error> {
        req.session = self.session.clone();
        self.tick_seconds = req.tick_seconds;
        let mut c = self.client.clone();
        let reply = call(&self.rt, "Handshake", self.timeout, c.handshake(req.clone()))?;
        if let Some(r) = self.recorder.as_mut() {
            r.write(&req)?;
        }
        self.zones = reply.zones.clone();
        self.window_ticks = reply.window_ticks;
        self.end_tick = reply.end_tick;
        self.windows = reply.windows;
        self.window = 0;
        if self.zenoh.is_some() {
            self.zenoh_subscribe()?;
        }
        Ok(reply)
    }

    pub fn zones(&self) -> &[proto::ZoneLayout] {
        &self.zones
    }

    pub fn window_ticks(&self) -> i64 {
        self.window_ticks
    }

    pub fn tick_seconds(&self) -> f64 {
        self.tick_seconds
    }

    /// The index of the window `advance` sends next.
    pub fn window(&self) -> u64 {
        self.window
    }

    /// The next window's [start, end] ticks (the last window ends at the run's end tick).
    pub fn window_span(&self) -> (i64, i64) {
        let start = self.window as i64 * self.window_ticks;
        (start, (start + self.window_ticks).min(self.end_tick))
    }

    /// Still water for zone `zone` over the next window (η = u = w = 0 at its two ends), on
    /// the zone's grid: what a peer sends before its model has a wave (and what tests send).
    pub fn still_samples(&self, zone: usize) -> Vec<proto::ZoneSample> {
        let Some(z) = self.zones.get(zone) else {
            return Vec::new();
        };
        let (t0, t1) = self.window_span();
        let nu = z.velocity_xi.len() * z.section.len() * z.z.len();
        [t0, t1]
            .iter()
            .map(|&tick| proto::ZoneSample {
                tick,
                eta: vec![0.0; z.eta_xi.len()],
                u: vec![0.0; nu],
                w: vec![0.0; nu],
            })
            .collect()
    }

    /// Whether windows remain.
    pub fn is_coupling_ongoing(&self) -> bool {
        self.window < self.windows
    }

    /// Sets a zone's samples for the next window (at least its two ends).
    pub fn write_zone(&mut self, zone: u32, samples: Vec<proto::ZoneSample>) {
        self.pending.retain(|z| z.zone != zone);
        self.pending.push(proto::ZoneInput { zone, samples });
    }

    fn open_stream(&mut self) -> Result<(), Error> {
        let (tx, rx) = mpsc::channel(4);
        let mut c = self.client.clone();
        let rx = call(
            &self.rt,
            "Exchange",
            self.timeout,
            c.exchange(tokio_stream::wrappers::ReceiverStream::new(rx)),
        )?;
        self.stream = Some(Stream { tx, rx });
        Ok(())
    }

    fn exchange(&mut self, input: proto::WindowInput) -> Result<proto::WindowOutput, Error> {
        if self.zenoh.is_some() {
            return self.exchange_zenoh(input);
        }
        if self.stream.is_none() {
            self.open_stream()?;
        }
        let what = format!("window {}", input.window);
        let timeout = self.timeout;
        let Some(s) = self.stream.as_mut() else {
            return Err(Error::Protocol("no exchange stream".into()));
        };
        let res = self.rt.block_on(async {
            tokio::time::timeout(timeout, async {
                s.tx.send(input)
                    .await
                    .map_err(|_| Error::Protocol("the server closed the exchange stream".into()))?;
                match s.rx.message().await {
                    Ok(Some(out)) => Ok(out),
                    Ok(None) => Err(Error::Protocol("the server ended the exchange stream".into())),
                    Err(st) => Err(Error::status(&what, st)),
                }
            })
            .await
        });
        let out = match res {
            Err(_) => Err(Error::Timeout {
                what: format!("window {}", self.window),
                after: timeout,
            }),
            Ok(r) => r,
        };
        if out.is_err() {
            // A broken stream is not reused: the next call opens a new one.
            self.stream = None;
        }
        out
    }

    /// Sends the next window (the zones written since the last advance) and returns SPH's
    /// answer: feedback at the window's end, diagnostics, gauges.
    pub fn advance(&mut self) -> Result<proto::WindowOutput, Error> {
        self.advance_with(false)
    }

    /// As [`Participant::advance`], asking SPH to keep the run's state at the window's start,
    /// so that [`Participant::iterate`] can run the window again (implicit coupling; CPU
    /// sessions). The next advance accepts the window's last iteration.
    pub fn advance_checkpointed(&mut self) -> Result<proto::WindowOutput, Error> {
        self.advance_with(true)
    }

    fn advance_with(&mut self, checkpoint: bool) -> Result<proto::WindowOutput, Error> {
        if !self.is_coupling_ongoing() {
            return Err(Error::Protocol("advance after the last window".into()));
        }
        let (start, end) = self.window_span();
        let input = proto::WindowInput {
            session: self.session.clone(),
            window: self.window,
            attempt: 0,
            start_tick: start,
            end_tick: end,
            r#final: self.window + 1 == self.windows,
            iteration: 0,
            checkpoint,
            interpolation: proto::Interpolation::Linear as i32,
            zones: std::mem::take(&mut self.pending),
        };
        self.last_sent = Some(input.clone());
        let out = self.exchange(input.clone())?;
        if let Some(r) = self.recorder.as_mut() {
            r.write(&input)?;
        }
        self.window += 1;
        Ok(out)
    }

    /// Runs the window sent last again, from the state SPH kept at its start (it was sent with
    /// [`Participant::advance_checkpointed`]), with the zones written since: the next iteration
    /// of an implicit coupling. Its span is [`Participant::last_span`].
    pub fn iterate(&mut self) -> Result<proto::WindowOutput, Error> {
        let Some(prev) = self.last_sent.as_ref() else {
            return Err(Error::Protocol("iterate before any window was sent".into()));
        };
        let input = proto::WindowInput {
            attempt: 0,
            iteration: prev.iteration + 1,
            zones: std::mem::take(&mut self.pending),
            ..prev.clone()
        };
        self.last_sent = Some(input.clone());
        let out = self.exchange(input.clone())?;
        if let Some(r) = self.recorder.as_mut() {
            r.write(&input)?;
        }
        Ok(out)
    }

    /// The [start, end] ticks of the window sent last (the one `iterate` runs again).
    pub fn last_span(&self) -> Option<(i64, i64)> {
        self.last_sent.as_ref().map(|w| (w.start_tick, w.end_tick))
    }

    /// Re-sends the last window after a failure (a new stream, the next attempt): the server
    /// answers it once, from its record if it already ran it.
    pub fn resend(&mut self) -> Result<proto::WindowOutput, Error> {
        let Some(mut input) = self.last_sent.clone() else {
            return Err(Error::Protocol("nothing sent yet".into()));
        };
        input.attempt += 1;
        self.last_sent = Some(input.clone());
        self.stream = None;
        let ran = input.window;
        let out = self.exchange(input)?;
        if self.window == ran {
            self.window += 1;
        }
        Ok(out)
    }

    /// Drops the connection and connects again (same session).
    pub fn reconnect(&mut self) -> Result<(), Error> {
        self.stream = None;
        let ch = channel(&self.rt, &self.url, self.timeout, &self.opts)?;
        self.client = CouplingClient::new(ch).max_decoding_message_size(64 << 20);
        Ok(())
    }

    pub fn state(&self) -> Result<proto::SessionState, Error> {
        let mut c = self.client.clone();
        call(
            &self.rt,
            "GetState",
            self.timeout,
            c.get_state(proto::SessionRef {
                session: self.session.clone(),
            }),
        )
    }

    /// Closes the session (the server writes its records and frees it).
    pub fn finalize(mut self) -> Result<proto::SessionState, Error> {
        self.stream = None;
        let mut c = self.client.clone();
        call(
            &self.rt,
            "Close",
            self.timeout,
            c.close(proto::SessionRef {
                session: self.session.clone(),
            }),
        )
    }
}
