//! The gRPC coupling service: sessions opened from scenes, handshakes and the window exchange,
//! each request passed to the session's worker thread as a command.

use super::auth::{Auth, Tenant, tenant};
use super::limits::{Bucket, Limits};
use super::session::{self, Command, SessionConfig};
use std::collections::HashMap;
use std::path::PathBuf;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;
use surfzone_engine::Scene;
use surfzone_proto::v1 as pb;
use surfzone_proto::v1::coupling_server::Coupling;
use tokio::sync::oneshot;
use tokio_stream::Stream;
use tonic::{Request, Response, Status, Streaming};

/// A session as the network side sees it: the worker's command queue and its state.
pub(crate) struct Handle {
    tx: mpsc::Sender<Command>,
    state: Arc<Mutex<pb::SessionState>>,
    /// The tenant that opened it.
    tenant: String,
    /// `--max-windows-per-second`.
    windows: Mutex<Bucket>,
}

impl Handle {
    fn open(&self) -> bool {
        self.state.lock().is_ok_and(|s| !session::terminal(&s))
    }
}

pub struct CouplingService {
    sessions: Sessions,
    data: PathBuf,
    threads: usize,
    counter: AtomicU64,
    /// The zenoh data plane, where the server runs one.
    zenoh: Option<zenoh::Session>,
    auth: Arc<Auth>,
    limits: Limits,
    /// Set while the server stops: no new session.
    draining: Arc<std::sync::atomic::AtomicBool>,
}

impl CouplingService {
    pub fn new(
        data: PathBuf,
        threads: usize,
        zenoh: Option<zenoh::Session>,
        auth: Arc<Auth>,
        limits: Limits,
        draining: Arc<std::sync::atomic::AtomicBool>,
    ) -> CouplingService {
        CouplingService {
            sessions: Arc::default(),
            data,
            threads,
            counter: AtomicU64::new(0),
            zenoh,
            auth,
            limits,
            draining,
        }
    }

    /// The session table (for a stop's [`close_all`]).
    pub(crate) fn sessions(&self) -> Sessions {
        self.sessions.clone()
    }
}

/// Closes every open session (a stop): each writes its records, and its peer's next call is
/// answered from its closed state.
pub(crate) async fn close_all(sessions: &Sessions) {
    let open: Vec<String> = match sessions.lock() {
        Ok(map) => map
            .iter()
            .filter(|(_, h)| h.open())
            .map(|(id, h)| {
                // The reason its peer reads in the session's state and in every later refusal.
                if let Ok(mut s) = h.state.lock()
                    && s.error.is_empty()
                {
                    s.error = "closed by the server's stop: open a new session when it is back".into();
                }
                id.clone()
            })
            .collect(),
        Err(_) => return,
    };
    for id in open {
        match ask(sessions, &id, &Tenant::anonymous(), false, Command::Close).await {
            Ok(s) => tracing::info!(session = %id, state = %session::describe_state(&s), "stopping: session closed"),
            Err(e) => tracing::warn!(session = %id, "stopping: {}", e.message()),
        }
    }
}

/// The files sent with a scene, as the scene reader asks for them by name.
pub fn file_resolver(files: &[pb::DataFile]) -> impl Fn(&str) -> Result<Vec<u8>, String> + '_ {
    move |name: &str| {
        let f = files
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| format!("the file {name} was not sent with the scene"))?;
        Ok(f.content.clone())
    }
}

pub(crate) type Sessions = Arc<Mutex<HashMap<String, Handle>>>;

fn no_session(id: &str) -> Status {
    Status::not_found(format!("session: no session {id:?}"))
}

/// Runs a window on session `id` for tenant `who` (the zenoh bridge's way in too), within the
/// session's `--max-windows-per-second`.
pub(crate) async fn ask_window(
    sessions: &Sessions,
    id: &str,
    who: &Tenant,
    w: pb::WindowInput,
) -> Result<pb::WindowOutput, Status> {
    ask(sessions, id, who, true, |t| Command::Window(w, t)).await?
}

/// Session `id`'s state now, if it exists and `who` may see it.
pub(crate) fn session_state(sessions: &Sessions, id: &str, who: &Tenant) -> Option<pb::SessionState> {
    let map = sessions.lock().ok()?;
    let h = map.get(id).filter(|h| who.sees(&h.tenant))?;
    h.state.lock().ok().map(|s| s.clone())
}

/// Sends a command to a session's worker and waits for its answer; another tenant's session is
/// `NOT_FOUND`, as one that does not exist.
async fn ask<T>(
    sessions: &Sessions,
    id: &str,
    who: &Tenant,
    window: bool,
    make: impl FnOnce(oneshot::Sender<T>) -> Command,
) -> Result<T, Status> {
    let (tx, rx) = oneshot::channel();
    {
        let map = sessions
            .lock()
            .map_err(|_| Status::internal("session table poisoned"))?;
        let h = map
            .get(id)
            .filter(|h| who.sees(&h.tenant))
            .ok_or_else(|| no_session(id))?;
        if window
            && !h
                .windows
                .lock()
                .map_err(|_| Status::internal("session poisoned"))?
                .take()
        {
            return Err(Status::resource_exhausted(format!(
                "--max-windows-per-second: session {id} asks for windows faster than the server allows"
            )));
        }
        let cmd = make(tx);
        if let Err(mpsc::SendError(c)) = h.tx.send(cmd) {
            session::answer_dead(c, &h.state);
        }
    }
    rx.await
        .map_err(|_| Status::unavailable(format!("session {id}: its worker ended without answering")))
}

#[tonic::async_trait]
impl Coupling for CouplingService {
    async fn open_session(
        &self,
        req: Request<pb::OpenSessionRequest>,
    ) -> Result<Response<pb::OpenSessionReply>, Status> {
        let who = tenant(&req)?;
        if self.draining.load(Ordering::SeqCst) {
            return Err(Status::unavailable(
                "the server is stopping: open the session when it is back",
            ));
        }
        let req = req.into_inner();
        self.limits.check_inputs(&req.scene_xml, &req.files)?;
        {
            let map = self
                .sessions
                .lock()
                .map_err(|_| Status::internal("session table poisoned"))?;
            let open: Vec<&Handle> = map.values().filter(|h| h.open()).collect();
            let mine = open.iter().filter(|h| h.tenant == who.name).count();
            self.limits.check_sessions(&who.name, mine, open.len())?;
        }
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let id = format!("s{}-{n}", super::unix_ms());
        let name = if req.name.is_empty() {
            "session".to_string()
        } else {
            req.name.clone()
        };
        super::limits::check_file_name(&name).map_err(|e| Status::invalid_argument(format!("name: {e}")))?;
        let scene = Scene::from_xml_bounded(
            &req.scene_xml,
            &format!("{name}.xml"),
            &file_resolver(&req.files),
            self.limits.lattice_nodes(),
        )
        .map_err(|e| self.limits.read_error(e))?;
        self.limits.check_particles(&scene)?;
        let (constants, zones) =
            session::describe(&scene).map_err(|e| Status::invalid_argument(format!("scene_xml: {e}")))?;
        let timeout = Duration::from_millis(if req.timeout_ms == 0 {
            30_000
        } else {
            req.timeout_ms as u64
        });
        let out = self.data.join("sessions").join(&id);
        std::fs::create_dir_all(&out).map_err(|e| Status::internal(format!("{}: {e}", out.display())))?;
        std::fs::write(out.join(format!("{name}.xml")), &req.scene_xml)
            .map_err(|e| Status::internal(format!("{}: {e}", out.display())))?;
        let state = Arc::new(Mutex::new(pb::SessionState {
            session: id.clone(),
            status: pb::SessionStatus::Open as i32,
            ..Default::default()
        }));
        let (tx, rx) = mpsc::channel();
        let cfg = SessionConfig {
            id: id.clone(),
            scene,
            constants,
            zones: zones.clone(),
            timeout,
            out,
            threads: self.threads,
        };
        let st = state.clone();
        std::thread::Builder::new()
            .name(format!("session-{id}"))
            .spawn(move || session::worker(cfg, rx, st))
            .map_err(|e| Status::internal(format!("cannot start the session's thread: {e}")))?;
        self.sessions
            .lock()
            .map_err(|_| Status::internal("session table poisoned"))?
            .insert(
                id.clone(),
                Handle {
                    tx,
                    state,
                    tenant: who.name.clone(),
                    windows: Mutex::new(Bucket::new(self.limits.windows_per_second)),
                },
            );
        if let Some(z) = &self.zenoh {
            super::zenoh_bridge::spawn_session(z.clone(), self.sessions.clone(), id.clone(), self.auth.clone());
        }
        tracing::info!(session = %id, name = %name, tenant = %who.name, "session opened");
        Ok(Response::new(pb::OpenSessionReply {
            session: id,
            constants: Some(constants),
            zones,
        }))
    }

    async fn handshake(&self, req: Request<pb::HandshakeRequest>) -> Result<Response<pb::HandshakeReply>, Status> {
        let who = tenant(&req)?;
        let req = req.into_inner();
        let id = req.session.clone();
        if session_state(&self.sessions, &id, &who).is_none() {
            return Err(no_session(&id));
        }
        self.limits.check_time(req.end_tick as f64 * req.tick_seconds)?;
        ask(&self.sessions, &id, &who, false, |tx| Command::Handshake(req, tx))
            .await?
            .map(Response::new)
    }

    type ExchangeStream = Pin<Box<dyn Stream<Item = Result<pb::WindowOutput, Status>> + Send>>;

    async fn exchange(
        &self,
        req: Request<Streaming<pb::WindowInput>>,
    ) -> Result<Response<Self::ExchangeStream>, Status> {
        let who = tenant(&req)?;
        let mut inbound = req.into_inner();
        let sessions = self.sessions.clone();
        let (tx, rx) = tokio::sync::mpsc::channel(4);
        tokio::spawn(async move {
            loop {
                let w = match inbound.message().await {
                    Ok(Some(w)) => w,
                    // The peer ended the stream, or vanished: the session's own timeout fails it
                    // if no new stream comes.
                    Ok(None) | Err(_) => break,
                };
                let id = w.session.clone();
                let answer = ask_window(&sessions, &id, &who, w).await;
                let failed = answer.is_err();
                if tx.send(answer).await.is_err() || failed {
                    break;
                }
            }
        });
        Ok(Response::new(Box::pin(tokio_stream::wrappers::ReceiverStream::new(rx))))
    }

    async fn get_state(&self, req: Request<pb::SessionRef>) -> Result<Response<pb::SessionState>, Status> {
        let who = tenant(&req)?;
        let id = req.into_inner().session;
        session_state(&self.sessions, &id, &who)
            .map(Response::new)
            .ok_or_else(|| no_session(&id))
    }

    async fn close(&self, req: Request<pb::SessionRef>) -> Result<Response<pb::SessionState>, Status> {
        let who = tenant(&req)?;
        let id = req.into_inner().session;
        let s = ask(&self.sessions, &id, &who, false, Command::Close).await?;
        tracing::info!(session = %id, state = %session::describe_state(&s), "session closed");
        Ok(Response::new(s))
    }
}
