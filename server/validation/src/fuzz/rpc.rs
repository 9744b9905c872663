//! The `rpc` target: a live in-process server (tokens on, tight limits) called with random and
//! mutated messages on every RPC of the coupling and jobs services.

use super::mutate::Mutator;
use super::{Failures, SLOW_S, Tally, explained, guarded, last_panic};
use std::time::Duration;
use surfzone_client::proto;
use surfzone_service::error::CliError;
use surfzone_service::serve::limits::Limits;
use surfzone_service::serve::{ServeOptions, start};
use tonic::transport::Channel;

type Jobs = proto::jobs_client::JobsClient<Channel>;
type Coupling = proto::coupling_client::CouplingClient<Channel>;

fn with_token<T>(mut r: tonic::Request<T>, token: &str) -> tonic::Request<T> {
    if let Ok(v) = format!("Bearer {token}").parse() {
        r.metadata_mut().insert("authorization", v);
    }
    r
}

/// Random doubles, sometimes far too many.
fn doubles(m: &mut Mutator) -> Vec<f64> {
    let n = match m.below(10) {
        0 => 20_000 + m.below(80_000),
        1 => 0,
        _ => m.below(40),
    };
    (0..n).map(|_| m.f64()).collect()
}

fn window(m: &mut Mutator, sessions: &[String]) -> proto::WindowInput {
    let session = if m.chance(5) || sessions.is_empty() {
        format!("s{}", m.u64())
    } else {
        m.pick(sessions).clone()
    };
    let tick = |m: &mut Mutator| match m.below(4) {
        0 => -(m.u64() as i64 % 1000),
        1 => i64::MAX - (m.u64() % 10) as i64,
        _ => (m.u64() % 200_000) as i64,
    };
    let zones = (0..m.below(3))
        .map(|_| proto::ZoneInput {
            zone: (m.u64() % 4) as u32,
            samples: (0..m.below(4))
                .map(|_| proto::ZoneSample {
                    tick: tick(m),
                    eta: doubles(m),
                    u: doubles(m),
                    w: doubles(m),
                })
                .collect(),
        })
        .collect();
    proto::WindowInput {
        session,
        window: if m.chance(3) { m.u64() } else { m.u64() % 4 },
        attempt: (m.u64() % 3) as u32,
        start_tick: tick(m),
        end_tick: tick(m),
        r#final: m.chance(4),
        zones,
        ..Default::default()
    }
}

/// What one case asks of the server.
struct Ctx<'a> {
    jobs: Jobs,
    coupling: Coupling,
    tokens: &'a [String],
    sessions: Vec<String>,
    job_ids: Vec<String>,
    scenes: Vec<String>,
}

fn id(m: &mut Mutator, known: &[String]) -> String {
    match m.below(6) {
        0 => String::new(),
        1 => "../../etc/passwd".into(),
        2 => "x".repeat(100_000),
        3 if !known.is_empty() => m.pick(known).clone(),
        _ => format!("j{}-{}", m.u64() % 1_000_000, m.below(3)),
    }
}

type Outcome = Result<(), tonic::Status>;

async fn call(c: &mut Ctx<'_>, m: &mut Mutator) -> Outcome {
    let token = match m.below(20) {
        0 => String::new(),
        1 => "szt_not-known".into(),
        _ => m.pick(c.tokens).clone(),
    };
    let scene = |m: &mut Mutator, scenes: &[String]| {
        let s = m.pick(scenes).clone();
        if m.chance(4) { s } else { m.mutate(&s) }
    };
    let files = |m: &mut Mutator| -> Vec<proto::DataFile> {
        let n = if m.chance(20) { 5_000 } else { m.below(3) };
        (0..n)
            .map(|i| proto::DataFile {
                name: match m.below(4) {
                    0 => "../x.csv".into(),
                    1 => format!("f{i}.csv"),
                    2 => "/abs.csv".into(),
                    _ => format!("{}.csv", m.u64()),
                },
                content: vec![b'1'; m.below(3000)],
            })
            .collect()
    };
    macro_rules! r {
        ($x:expr) => {
            with_token(tonic::Request::new($x), &token)
        };
    }
    match m.below(11) {
        0 => {
            let req = proto::SubmitRequest {
                scene_name: if m.chance(5) {
                    "../../x.xml".into()
                } else {
                    "f.xml".into()
                },
                scene_xml: scene(m, &c.scenes),
                files: files(m),
                tmax: if m.chance(2) { 0.01 } else { m.f64() },
                tout: m.f64(),
            };
            let id = c.jobs.submit(r!(req)).await?.into_inner().id;
            c.job_ids.push(id);
            Ok(())
        }
        1 => c.jobs.list(r!(proto::ListRequest {})).await.map(drop),
        2 => c
            .jobs
            .status(r!(proto::JobRef { id: id(m, &c.job_ids) }))
            .await
            .map(drop),
        3 => {
            // The first update, then the watch is dropped.
            let mut s = c
                .jobs
                .watch(r!(proto::JobRef { id: id(m, &c.job_ids) }))
                .await?
                .into_inner();
            s.message().await.map(drop)
        }
        4 => c
            .jobs
            .cancel(r!(proto::JobRef { id: id(m, &c.job_ids) }))
            .await
            .map(drop),
        5 => {
            let req = proto::FetchRequest {
                id: id(m, &c.job_ids),
                chunk_bytes: if m.chance(3) { (m.u64() % (8 << 20)) as u32 } else { 0 },
            };
            let mut s = c.jobs.fetch(r!(req)).await?.into_inner();
            while s.message().await?.is_some() {}
            Ok(())
        }
        6 => {
            let req = proto::OpenSessionRequest {
                scene_xml: scene(m, &c.scenes),
                files: files(m),
                name: if m.chance(5) { "../n".into() } else { "fuzz".into() },
                timeout_ms: (m.u64() % 3000) as u32,
            };
            let s = c.coupling.open_session(r!(req)).await?.into_inner().session;
            c.sessions.push(s);
            Ok(())
        }
        7 => {
            let req = proto::HandshakeRequest {
                session: id(m, &c.sessions),
                constants: Some(proto::Constants {
                    g: if m.chance(2) { 9.81 } else { m.f64() },
                    rho0: if m.chance(2) { 1000.0 } else { m.f64() },
                    depth: if m.chance(2) { 0.3 } else { m.f64() },
                    swl: m.f64(),
                    frame: m.chance(2).then_some(proto::Frame {
                        x_offset: m.f64(),
                        datum: (m.u64() % 4) as i32,
                    }),
                }),
                tick_seconds: if m.chance(2) { 1e-6 } else { m.f64() },
                window_ticks: (m.u64() % 100_000) as i64 - 10,
                end_tick: (m.u64() % 100_000) as i64 - 10,
                feedback: (0..m.below(3))
                    .map(|_| proto::FeedbackPoints {
                        zone: (m.u64() % 3) as u32,
                        xi: doubles(m),
                    })
                    .collect(),
                participant: "fuzz".into(),
            };
            c.coupling.handshake(r!(req)).await.map(drop)
        }
        8 => {
            let n = 1 + m.below(4);
            let ws: Vec<proto::WindowInput> = (0..n).map(|_| window(m, &c.sessions)).collect();
            let mut s = c.coupling.exchange(r!(tokio_stream::iter(ws))).await?.into_inner();
            while s.message().await?.is_some() {}
            Ok(())
        }
        9 => c
            .coupling
            .get_state(r!(proto::SessionRef {
                session: id(m, &c.sessions),
            }))
            .await
            .map(drop),
        _ => c
            .coupling
            .close(r!(proto::SessionRef {
                session: id(m, &c.sessions),
            }))
            .await
            .map(drop),
    }
}

pub fn rpc_target(cases: usize, seed: u64, out: &std::path::Path, failures: &mut Failures) -> Result<Tally, CliError> {
    let other = |e: String| CliError::Other(format!("fuzz rpc: {e}"));
    let dir = out.join("rpc-server");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| other(e.to_string()))?;
    let (a, la) = surfzone_service::serve::auth::new_token("fuzz", false).map_err(other)?;
    let (b, lb) = surfzone_service::serve::auth::new_token("other", false).map_err(other)?;
    let tokens_file = dir.join("tokens.txt");
    std::fs::write(&tokens_file, format!("{la}\n{lb}\n")).map_err(|e| other(e.to_string()))?;
    let mut o = ServeOptions::loopback(dir.join("data"), 1).map_err(other)?;
    o.zenoh_listen.clear();
    o.tokens = Some(tokens_file);
    o.shutdown_grace = Duration::from_secs(1);
    o.limits = Limits {
        particles: 20_000,
        sim_time_s: 0.05,
        queued_per_tenant: 4,
        sessions_per_tenant: 4,
        sessions: 6,
        message_bytes: 8 << 20,
        scene_bytes: 1 << 20,
        ..Limits::default()
    };
    let srv = start(o).map_err(other)?;
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| other(e.to_string()))?;
    let ch = rt
        .block_on(
            tonic::transport::Endpoint::from_shared(srv.url())
                .map_err(|e| other(e.to_string()))?
                .connect(),
        )
        .map_err(|e| other(e.to_string()))?;
    let tokens = [a, b];
    let mut c = Ctx {
        jobs: Jobs::new(ch.clone()).max_decoding_message_size(64 << 20),
        coupling: Coupling::new(ch),
        tokens: &tokens,
        sessions: Vec::new(),
        job_ids: Vec::new(),
        scenes: vec![
            surfzone_service::scenes::open_box::small_coupled_box(0.04, 0.6, 10.0),
            surfzone_service::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), 0.01, 0.01, ""),
        ],
    };
    let mut m = Mutator::new(seed);
    let mut t = Tally::default();
    for k in 0..cases {
        let before = (t.panics, t.slow, t.unexplained);
        let slow = Duration::from_secs_f64(SLOW_S);
        let r = guarded(&mut t, || {
            rt.block_on(async { tokio::time::timeout(slow, call(&mut c, &mut m)).await })
        });
        match r {
            Some(Ok(Ok(()))) => t.accepted += 1,
            Some(Ok(Err(s))) => {
                t.refused += 1;
                if !explained(s.message()) {
                    t.unexplained += 1;
                }
            }
            Some(Err(_)) => t.slow += 1,
            None => {}
        }
        if (t.panics, t.slow, t.unexplained) != before {
            failures.keep("rpc", &format!("case {k} (seed {seed:#x}): {}", last_panic()), "");
        }
        // Old job and session ids stay known, but not without bound.
        c.job_ids.truncate(64);
        c.sessions.truncate(64);
    }
    drop(c);
    srv.stop().map_err(other)?;
    Ok(t)
}
