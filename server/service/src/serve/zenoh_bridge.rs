//! The zenoh data plane: each coupling session's windows, gauges and state on key expressions,
//! the same protobuf messages as over gRPC (see `coupling.proto`, `WindowReply`). Peer mode
//! with explicit endpoints and multicast scouting off; the control plane (open, handshake,
//! close) stays on gRPC. Every message to the server carries the tenant's token as its zenoh
//! attachment (as gRPC calls carry `authorization`); one without the token of the session's
//! tenant is dropped unanswered (logged): an answer would be heard by the session's own peer.

use super::auth::{Auth, Tenant};
use super::coupling::{Sessions, ask_window, session_state};
use super::session::terminal;
use prost::Message;
use std::sync::Arc;
use std::time::Duration;
use surfzone_proto::v1 as pb;

/// A zenoh session in peer mode listening on `listen` and connecting to `connect`, with
/// multicast scouting off (nothing is discovered that was not named).
pub async fn open(listen: &[String], connect: &[String]) -> Result<zenoh::Session, String> {
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, key: &str, v: String| {
        c.insert_json5(key, &v)
            .map_err(|e| format!("zenoh config {key} = {v}: {e}"))
    };
    set(&mut c, "mode", "\"peer\"".into())?;
    set(
        &mut c,
        "listen/endpoints",
        serde_json::to_string(listen).map_err(|e| e.to_string())?,
    )?;
    set(
        &mut c,
        "connect/endpoints",
        serde_json::to_string(connect).map_err(|e| e.to_string())?,
    )?;
    set(&mut c, "scouting/multicast/enabled", "false".into())?;
    zenoh::open(c).await.map_err(|e| format!("zenoh: {e}"))
}

/// The key of a session's channel `what` (window/in, window/out, state, gauge/<name>).
pub fn key(session: &str, what: &str) -> String {
    format!("surfzone/{session}/{what}")
}

/// Serves session `id` on zenoh until it ends.
pub(crate) fn spawn_session(z: zenoh::Session, sessions: Sessions, id: String, auth: Arc<Auth>) {
    tokio::spawn(async move {
        if let Err(e) = serve_session(&z, &sessions, &id, &auth).await {
            tracing::warn!(session = %id, "zenoh bridge: {e}");
        }
    });
}

/// The tenant of a zenoh message, from its attachment (the token, as UTF-8).
fn tenant_of(auth: &Auth, attachment: Option<&zenoh::bytes::ZBytes>) -> Option<Tenant> {
    let token = attachment.and_then(|a| String::from_utf8(a.to_bytes().to_vec()).ok());
    auth.tenant_of(token.as_deref())
}

async fn serve_session(z: &zenoh::Session, sessions: &Sessions, id: &str, auth: &Auth) -> Result<(), String> {
    let err = |e: zenoh::Error| e.to_string();
    let sub = z.declare_subscriber(key(id, "window/in")).await.map_err(err)?;
    let queryable = z.declare_queryable(key(id, "state")).await.map_err(err)?;
    // Windows run one after another, in the order they arrive, on their own task, so that
    // state queries are answered while SPH runs.
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<(Vec<u8>, Option<Tenant>)>();
    let (zw, sw, idw) = (z.clone(), sessions.clone(), id.to_string());
    let windows = tokio::spawn(async move {
        let publisher = match zw.declare_publisher(key(&idw, "window/out")).await {
            Ok(p) => p,
            Err(e) => return tracing::warn!(session = %idw, "zenoh publisher: {e}"),
        };
        while let Some((bytes, who)) = rx.recv().await {
            // Every participant of the session hears what is put on its answer key, so a
            // message without a known token, or of another tenant, gets no answer at all (it
            // would reach the session's own peer): it is logged and dropped. Such a peer's
            // gRPC calls (open, attach's state, handshake) are refused with the reason.
            let Some(who) = who.filter(|w| session_state(&sw, &idw, w).is_some()) else {
                tracing::warn!(session = %idw, "zenoh window dropped: no token of the session's tenant (UNAUTHENTICATED or NOT_FOUND)");
                continue;
            };
            let result = match pb::WindowInput::decode(bytes.as_slice()) {
                Err(e) => pb::window_reply::Result::Refusal(pb::Refusal {
                    window: 0,
                    attempt: 0,
                    code: "InvalidArgument".into(),
                    message: format!("payload: not a surfzone.v1.WindowInput: {e}"),
                }),
                Ok(mut w) => {
                    w.session = idw.clone();
                    let (window, attempt) = (w.window, w.attempt);
                    match ask_window(&sw, &idw, &who, w).await {
                        Ok(out) => {
                            for g in &out.gauges {
                                let _ = zw.put(key(&idw, &format!("gauge/{}", g.name)), g.encode_to_vec()).await;
                            }
                            pb::window_reply::Result::Output(out)
                        }
                        Err(s) => pb::window_reply::Result::Refusal(pb::Refusal {
                            window,
                            attempt,
                            code: format!("{:?}", s.code()),
                            message: s.message().to_string(),
                        }),
                    }
                }
            };
            let reply = pb::WindowReply { result: Some(result) };
            if let Err(e) = publisher.put(reply.encode_to_vec()).await {
                tracing::warn!(session = %idw, "zenoh put: {e}");
            }
        }
    });
    let mut tick = tokio::time::interval(Duration::from_millis(500));
    loop {
        tokio::select! {
            s = sub.recv_async() => {
                let Ok(sample) = s else { break };
                let who = tenant_of(auth, sample.attachment());
                if tx.send((sample.payload().to_bytes().to_vec(), who)).is_err() {
                    break;
                }
            }
            q = queryable.recv_async() => {
                let Ok(query) = q else { break };
                let who = tenant_of(auth, query.attachment());
                if let Some(st) = who.and_then(|w| session_state(sessions, id, &w)) {
                    let _ = query.reply(key(id, "state"), st.encode_to_vec()).await;
                }
            }
            _ = tick.tick() => {
                if session_state(sessions, id, &Tenant::anonymous()).is_none_or(|s| terminal(&s)) {
                    break;
                }
            }
        }
    }
    drop(tx);
    let _ = windows.await;
    Ok(())
}
