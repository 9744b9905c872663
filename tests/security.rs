//! A server you can put on a network (issue 43): TLS and mutual TLS from the Rust SDK, tokens
//! on every RPC, tenants that see only their own jobs and sessions, each limit refused with its
//! flag's name, data-file names that would leave a job's folder, a symlink planted in a job's
//! output never followed by a fetch, and health NOT_SERVING while a stop drains. The same from
//! the command line (`surfzone serve`, `status`, `health`, `token new`) is in
//! server/daemon/tests/security.rs.

use std::path::{Path, PathBuf};
use std::time::Duration;
use surfzone_client::{ConnectOptions, Error, JobsClient, Participant, proto};
use surfzone_service::serve::auth::new_token;
use surfzone_service::serve::exposure::TlsFiles;
use surfzone_service::serve::limits::Limits;
use surfzone_service::serve::{ServeOptions, ServerHandle, start};
use tonic::Code;

const T: Duration = Duration::from_secs(30);

/// A CA, a server certificate for `localhost` and a client certificate, all from the CA,
/// written as PEM files in `dir`.
pub struct Pki {
    pub ca: PathBuf,
    pub server_cert: PathBuf,
    pub server_key: PathBuf,
    pub client_cert: PathBuf,
    pub client_key: PathBuf,
    /// A second CA that signed nothing the server knows.
    pub other_ca: PathBuf,
}

pub fn pki(dir: &Path) -> Pki {
    use rcgen::{BasicConstraints, CertificateParams, CertifiedIssuer, IsCa, KeyPair};
    let ca_params = || {
        let mut p = CertificateParams::new(Vec::<String>::new()).expect("CA params");
        p.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
        p
    };
    let ca = CertifiedIssuer::self_signed(ca_params(), KeyPair::generate().expect("key")).expect("CA");
    let other = CertifiedIssuer::self_signed(ca_params(), KeyPair::generate().expect("key")).expect("CA");
    let leaf = |names: Vec<String>| {
        let key = KeyPair::generate().expect("key");
        let cert = CertificateParams::new(names)
            .expect("params")
            .signed_by(&key, &ca)
            .expect("signed");
        (cert.pem(), key.serialize_pem())
    };
    let (sc, sk) = leaf(vec!["localhost".into()]);
    let (cc, ck) = leaf(vec!["a-wave-model".into()]);
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).expect("write PEM");
        p
    };
    Pki {
        ca: w("ca.pem", &ca.pem()),
        server_cert: w("server.pem", &sc),
        server_key: w("server.key", &sk),
        client_cert: w("client.pem", &cc),
        client_key: w("client.key", &ck),
        other_ca: w("other-ca.pem", &other.pem()),
    }
}

/// Tenants `lab` and `ops` (admin): their tokens and the tokens file.
struct Tenants {
    lab: String,
    other: String,
    admin: String,
    file: PathBuf,
}

fn tenants(dir: &Path) -> Tenants {
    let (lab, l1) = new_token("lab", false).expect("token");
    let (other, l2) = new_token("other-lab", false).expect("token");
    let (admin, l3) = new_token("ops", true).expect("token");
    let file = dir.join("tokens.txt");
    std::fs::write(&file, format!("# surfzone tenants\n{l1}\n{l2}\n{l3}\n")).expect("tokens file");
    Tenants {
        lab,
        other,
        admin,
        file,
    }
}

fn opts_for(token: Option<&str>) -> ConnectOptions {
    ConnectOptions {
        token: token.map(str::to_string),
        ..Default::default()
    }
}

fn server_with(dir: &Path, f: impl FnOnce(&mut ServeOptions)) -> ServerHandle {
    let mut o = ServeOptions::loopback(dir.join("server"), 1).expect("options");
    o.zenoh_listen.clear();
    f(&mut o);
    start(o).expect("server starts")
}

fn code(r: Result<impl std::fmt::Debug, Error>) -> (Code, String) {
    match r {
        Err(Error::Refused { code, message, .. }) => (code, message),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

fn small_job() -> proto::SubmitRequest {
    proto::SubmitRequest {
        scene_name: "dam.xml".into(),
        scene_xml: surfzone_tests::small_dam_break(0.05, ""),
        files: vec![],
        tmax: 0.0,
        tout: 0.0,
    }
}

fn coupled_box() -> String {
    surfzone_service::scenes::open_box::small_coupled_box(0.025, 1.0, 10.0)
}

/// A handshake with the server's constants (SWL datum), ticks of 1 µs.
fn handshake_request(opened: &proto::OpenSessionReply, window_ticks: i64, end_tick: i64) -> proto::HandshakeRequest {
    let mut c = opened.constants.expect("constants");
    c.frame = Some(proto::Frame {
        x_offset: 0.0,
        datum: proto::VerticalDatum::Swl as i32,
    });
    proto::HandshakeRequest {
        constants: Some(c),
        tick_seconds: 1e-6,
        window_ticks,
        end_tick,
        ..Default::default()
    }
}

#[test]
fn tls_and_mutual_tls_from_the_sdk() {
    let dir = surfzone_tests::scratch("security-tls");
    let p = pki(&dir);
    let srv = server_with(&dir, |o| {
        o.tls = Some(TlsFiles {
            cert: p.server_cert.clone(),
            key: p.server_key.clone(),
            client_ca: None,
        })
    });
    assert!(srv.url().starts_with("https://localhost:"), "{}", srv.url());
    let with_ca = ConnectOptions {
        ca: Some(p.ca.clone()),
        ..Default::default()
    };
    let c = JobsClient::connect_with(&srv.url(), T, with_ca.clone()).expect("TLS with the CA");
    c.list().expect("a call over TLS");
    // A CA that did not sign the server's certificate: no connection.
    let wrong = ConnectOptions {
        ca: Some(p.other_ca.clone()),
        ..Default::default()
    };
    assert!(
        JobsClient::connect_with(&srv.url(), T, wrong).is_err(),
        "an unknown CA connected"
    );
    // Plain HTTP/2 to a TLS port: no answer.
    let plain = JobsClient::connect_with(&format!("http://127.0.0.1:{}", srv.addr.port()), T, opts_for(None))
        .and_then(|c| c.list());
    assert!(plain.is_err(), "plain HTTP/2 was answered by a TLS server");
    // A CA with an http:// URL is a mistake, said as one.
    let e = JobsClient::connect_with(&format!("http://127.0.0.1:{}", srv.addr.port()), T, with_ca).err();
    assert!(matches!(&e, Some(Error::Config(m)) if m.contains("https://")), "{e:?}");
    drop(srv);

    // Mutual TLS: only a client with a certificate from the CA gets through.
    let srv = server_with(&dir, |o| {
        o.tls = Some(TlsFiles {
            cert: p.server_cert.clone(),
            key: p.server_key.clone(),
            client_ca: Some(p.ca.clone()),
        })
    });
    let mtls = ConnectOptions {
        ca: Some(p.ca.clone()),
        cert: Some(p.client_cert.clone()),
        key: Some(p.client_key.clone()),
        ..Default::default()
    };
    JobsClient::connect_with(&srv.url(), T, mtls.clone())
        .and_then(|c| c.list())
        .expect("mutual TLS with the client's certificate");
    let mut part = Participant::connect_with(&srv.url(), T, mtls).expect("a participant over mutual TLS");
    part.open_session(&coupled_box(), vec![], "mtls", T)
        .expect("a session over mutual TLS");
    let no_cert = ConnectOptions {
        ca: Some(p.ca.clone()),
        ..Default::default()
    };
    let r = JobsClient::connect_with(&srv.url(), T, no_cert).and_then(|c| c.list());
    assert!(
        r.is_err(),
        "a client without a certificate was answered under mutual TLS"
    );
}

#[test]
fn every_rpc_needs_a_known_token() {
    let dir = surfzone_tests::scratch("security-tokens");
    let t = tenants(&dir);
    let srv = server_with(&dir, |o| o.tokens = Some(t.file.clone()));
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("rt");
    for token in [None, Some("szt_not-a-token-of-this-server"), Some("")] {
        let ch = rt
            .block_on(
                tonic::transport::Endpoint::from_shared(srv.url())
                    .expect("url")
                    .connect(),
            )
            .expect("channel");
        let auth = token.map(|t| format!("Bearer {t}"));
        let with = move |mut r: tonic::Request<()>| {
            if let Some(a) = &auth {
                r.metadata_mut().insert("authorization", a.parse().expect("header"));
            }
            Ok(r)
        };
        let mut jobs = proto::jobs_client::JobsClient::with_interceptor(ch.clone(), with.clone());
        let mut cpl = proto::coupling_client::CouplingClient::with_interceptor(ch, with);
        let id = || proto::JobRef { id: "j1-0".into() };
        let sref = || proto::SessionRef { session: "s1-0".into() };
        let codes: Vec<(&str, Code)> = rt.block_on(async {
            vec![
                ("Submit", jobs.submit(small_job()).await.err().map(|s| s.code())),
                ("List", jobs.list(proto::ListRequest {}).await.err().map(|s| s.code())),
                ("Status", jobs.status(id()).await.err().map(|s| s.code())),
                ("Watch", jobs.watch(id()).await.err().map(|s| s.code())),
                ("Cancel", jobs.cancel(id()).await.err().map(|s| s.code())),
                (
                    "Fetch",
                    jobs.fetch(proto::FetchRequest {
                        id: "j1-0".into(),
                        chunk_bytes: 0,
                    })
                    .await
                    .err()
                    .map(|s| s.code()),
                ),
                (
                    "OpenSession",
                    cpl.open_session(proto::OpenSessionRequest {
                        scene_xml: coupled_box(),
                        ..Default::default()
                    })
                    .await
                    .err()
                    .map(|s| s.code()),
                ),
                (
                    "Handshake",
                    cpl.handshake(proto::HandshakeRequest {
                        session: "s1-0".into(),
                        ..Default::default()
                    })
                    .await
                    .err()
                    .map(|s| s.code()),
                ),
                (
                    "Exchange",
                    cpl.exchange(tokio_stream::iter(vec![proto::WindowInput::default()]))
                        .await
                        .err()
                        .map(|s| s.code()),
                ),
                ("GetState", cpl.get_state(sref()).await.err().map(|s| s.code())),
                ("Close", cpl.close(sref()).await.err().map(|s| s.code())),
            ]
            .into_iter()
            .map(|(n, c)| (n, c.unwrap_or(Code::Ok)))
            .collect()
        });
        for (rpc, c) in codes {
            assert_eq!(c, Code::Unauthenticated, "{rpc} with token {token:?}");
        }
    }
    // The right token passes.
    JobsClient::connect_with(&srv.url(), T, opts_for(Some(&t.lab)))
        .and_then(|c| c.list())
        .expect("a known token");
}

#[test]
fn a_tenant_sees_only_its_own_work_and_an_admin_all() {
    let dir = surfzone_tests::scratch("security-tenants");
    let t = tenants(&dir);
    let srv = server_with(&dir, |o| o.tokens = Some(t.file.clone()));
    let lab = JobsClient::connect_with(&srv.url(), T, opts_for(Some(&t.lab))).expect("lab");
    let other = JobsClient::connect_with(&srv.url(), T, opts_for(Some(&t.other))).expect("other");
    let admin = JobsClient::connect_with(&srv.url(), T, opts_for(Some(&t.admin))).expect("admin");
    let id = lab.submit(small_job()).expect("submit");
    lab.watch(&id, |_| {}).expect("the job ends");
    // Another tenant: NOT_FOUND on every job call, the job not listed.
    assert_eq!(code(other.status(&id)).0, Code::NotFound);
    assert_eq!(code(other.cancel(&id)).0, Code::NotFound);
    assert_eq!(code(other.watch(&id, |_| {})).0, Code::NotFound);
    assert_eq!(code(other.fetch(&id, &dir.join("stolen"))).0, Code::NotFound);
    assert!(!dir.join("stolen").exists());
    assert!(other.list().expect("list").iter().all(|j| j.id != id));
    // The same answer as for an id that does not exist: nothing is disclosed.
    let (c, m) = code(other.status("j0-0"));
    assert_eq!(c, Code::NotFound, "{m}");
    // The owner and the admin see it.
    assert!(lab.list().expect("list").iter().any(|j| j.id == id));
    assert!(admin.list().expect("list").iter().any(|j| j.id == id));
    admin.status(&id).expect("the admin sees every job");

    // Sessions: another tenant's Handshake, Exchange, GetState and Close are NOT_FOUND.
    let mut mine = Participant::connect_with(&srv.url(), T, opts_for(Some(&t.lab))).expect("lab participant");
    let opened = mine.open_session(&coupled_box(), vec![], "lab", T).expect("open");
    let mut theirs = Participant::connect_with(&srv.url(), T, opts_for(Some(&t.other))).expect("other participant");
    theirs.attach(&opened.session);
    assert_eq!(code(theirs.state()).0, Code::NotFound);
    let hs = handshake_request(&opened, 20_000, 1_000_000);
    assert_eq!(code(theirs.handshake(hs.clone())).0, Code::NotFound);
    mine.handshake(hs).expect("the owner's handshake");
    // A window sent on the other tenant's connection.
    assert_eq!(
        code(theirs.send_window(proto::WindowInput::default())).0,
        Code::NotFound
    );
    mine.write_zone(0, mine.still_samples(0));
    mine.advance().expect("the owner's window");
    let admin_part = {
        let mut a = Participant::connect_with(&srv.url(), T, opts_for(Some(&t.admin))).expect("admin participant");
        a.attach(&opened.session);
        a
    };
    admin_part.state().expect("the admin sees every session");
    assert_eq!(code(theirs.finalize()).0, Code::NotFound);
    mine.finalize().expect("the owner closes it");
}

#[test]
fn each_limit_is_refused_with_its_name() {
    let dir = surfzone_tests::scratch("security-limits");
    let t = tenants(&dir);
    let tight = Limits {
        scene_bytes: 20_000,
        data_files: 2,
        data_file_bytes: 1000,
        data_bytes: 1500,
        particles: 2_000,
        sim_time_s: 1.0,
        queued_per_tenant: 1,
        sessions_per_tenant: 1,
        sessions: 2,
        windows_per_second: 1.0,
        message_bytes: 50_000,
        ..Limits::default()
    };
    let srv = server_with(&dir, |o| {
        o.tokens = Some(t.file.clone());
        o.limits = tight;
    });
    let lab = JobsClient::connect_with(&srv.url(), T, opts_for(Some(&t.lab))).expect("lab");
    let refused = |req: proto::SubmitRequest, flag: &str| {
        let (c, m) = code(lab.submit(req));
        assert_eq!(c, Code::ResourceExhausted, "{flag}: {m}");
        assert!(m.starts_with(flag), "{flag}: {m}");
    };
    let file = |name: &str, n: usize| proto::DataFile {
        name: name.into(),
        content: vec![b'1'; n],
    };
    let mut big = small_job();
    big.scene_xml.push_str(&" ".repeat(20_000));
    refused(big, "--max-scene-bytes");
    let mut huge = small_job();
    huge.scene_xml.push_str(&" ".repeat(60_000));
    refused(huge, "--max-message-bytes");
    let mut r = small_job();
    r.files = vec![file("a.csv", 1), file("b.csv", 1), file("c.csv", 1)];
    refused(r, "--max-data-files");
    let mut r = small_job();
    r.files = vec![file("a.csv", 1001)];
    refused(r, "--max-data-file-bytes");
    let mut r = small_job();
    r.files = vec![file("a.csv", 900), file("b.csv", 900)];
    refused(r, "--max-data-bytes");
    let mut r = small_job();
    r.tmax = 2.0;
    refused(r, "--max-sim-time");
    let mut r = small_job();
    r.scene_xml = surfzone_service::scenes::dam_break(0.6, 1.6, 0.01, None, &Default::default(), 0.05, 0.01, "");
    refused(r, "--max-particles");
    // A clip box far larger than the limit allows is refused by the reader, before its
    // lattice is allocated.
    let mut r = small_job();
    r.scene_xml = surfzone_service::scenes::dam_break(0.4, 1.6, 0.0005, None, &Default::default(), 0.05, 0.01, "");
    let (c, m) = code(lab.submit(r));
    assert!(
        c == Code::ResourceExhausted && m.contains("lattice nodes, more than 64000"),
        "{c:?} {m}"
    );
    assert!(m.starts_with("--max-particles"), "{m}");
    // Names that would leave the job's folder.
    for bad in ["../escape.csv", "/etc/passwd", "sub/x.csv", "..", "a\\b.csv"] {
        let mut r = small_job();
        r.files = vec![file(bad, 1)];
        let (c, m) = code(lab.submit(r));
        assert!(
            c == Code::InvalidArgument && m.contains("files[0].name"),
            "{bad:?}: {c:?} {m}"
        );
    }
    // One job queued or running per tenant: a second waits its turn; another tenant's is not
    // counted.
    let mut long = small_job();
    long.tmax = 0.9;
    let first = lab.submit(long.clone()).expect("the first job");
    refused(long.clone(), "--max-queued-per-tenant");
    let other = JobsClient::connect_with(&srv.url(), T, opts_for(Some(&t.other))).expect("other");
    let theirs = other.submit(long).expect("another tenant's job");
    lab.cancel(&first).expect("cancel");
    other.cancel(&theirs).expect("cancel");

    // Sessions: one per tenant, two in all; windows at 1 a second.
    let open = |tok: &str| -> (Participant, Result<proto::OpenSessionReply, Error>) {
        let mut p = Participant::connect_with(&srv.url(), T, opts_for(Some(tok))).expect("participant");
        let r = p.open_session(&coupled_box(), vec![], "limits", T);
        (p, r)
    };
    let (mut p1, r1) = open(&t.lab);
    let opened = r1.expect("the lab's session");
    let (_, r) = open(&t.lab);
    let (c, m) = code(r);
    assert!(
        c == Code::ResourceExhausted && m.contains("--max-sessions-per-tenant"),
        "{m}"
    );
    let (_p2, r2) = open(&t.other);
    r2.expect("the other tenant's session");
    let (_, r) = open(&t.admin);
    let (c, m) = code(r);
    assert!(c == Code::ResourceExhausted && m.contains("--max-sessions:"), "{m}");
    p1.handshake(handshake_request(&opened, 2_000, 1_000_000))
        .expect("handshake");
    let (c, m) = code(p1.handshake(handshake_request(&opened, 2_000, 2_000_000)));
    assert!(c == Code::ResourceExhausted && m.contains("--max-sim-time"), "{m}");
    let mut refusal = None;
    for _ in 0..4 {
        p1.write_zone(0, p1.still_samples(0));
        if let Err(e) = p1.advance() {
            refusal = Some(e);
            break;
        }
    }
    let (c, m) = code(Err::<(), _>(
        refusal.expect("windows faster than 1 a second were all run"),
    ));
    assert!(
        c == Code::ResourceExhausted && m.contains("--max-windows-per-second"),
        "{m}"
    );
}

#[test]
fn a_job_over_its_disk_limit_fails_with_its_output_kept() {
    let dir = surfzone_tests::scratch("security-disk");
    let srv = server_with(&dir, |o| {
        o.limits = Limits {
            job_disk_bytes: 20_000,
            ..Limits::default()
        }
    });
    let c = JobsClient::connect_with(&srv.url(), T, opts_for(None)).expect("client");
    let mut r = small_job();
    r.tmax = 0.6;
    r.tout = 0.01;
    let id = c.submit(r).expect("submit");
    let j = c.watch(&id, |_| {}).expect("watch");
    assert_eq!(j.state, proto::JobState::Failed as i32, "{j:?}");
    assert!(j.error.contains("--max-job-disk-bytes"), "{}", j.error);
    assert!(j.time_s < 0.6, "the job ran to its end: {j:?}");
    let (files, _) = c.fetch(&id, &dir.join("kept")).expect("its output is kept and fetched");
    assert!(files > 0);
}

#[test]
fn fetch_never_follows_a_symlink_planted_in_a_job_folder() {
    let dir = surfzone_tests::scratch("security-symlink");
    let srv = server_with(&dir, |_| {});
    let c = JobsClient::connect_with(&srv.url(), T, opts_for(None)).expect("client");
    let id = c.submit(small_job()).expect("submit");
    let j = c.watch(&id, |_| {}).expect("watch");
    assert_eq!(j.state, proto::JobState::Completed as i32, "{j:?}");
    let secret = dir.join("secret.txt");
    std::fs::write(&secret, "outside the job's folder").expect("secret");
    let secrets = dir.join("secrets");
    std::fs::create_dir_all(&secrets).expect("dir");
    std::fs::write(secrets.join("key.txt"), "also outside").expect("secret");
    let out = dir.join("server").join("jobs").join(&id).join("out");
    std::os::unix::fs::symlink(&secret, out.join("leak.txt")).expect("plant a file link");
    std::os::unix::fs::symlink(&secrets, out.join("leakdir")).expect("plant a folder link");
    let got = dir.join("fetched");
    c.fetch(&id, &got).expect("fetch");
    assert!(!got.join("leak.txt").exists(), "a planted file link was followed");
    assert!(!got.join("leakdir").exists(), "a planted folder link was followed");
    assert!(got.read_dir().expect("fetched").count() > 0, "nothing fetched at all");
}

#[test]
fn health_says_not_serving_while_a_stop_drains() {
    let dir = surfzone_tests::scratch("security-drain");
    let srv = server_with(&dir, |o| o.shutdown_grace = Duration::from_secs(6));
    let url = srv.url();
    assert_eq!(
        surfzone_client::health(&url, T, &opts_for(None)).expect("health"),
        "SERVING"
    );
    let c = JobsClient::connect_with(&url, T, opts_for(None)).expect("client");
    // A job long enough to be running when the stop comes.
    let mut r = small_job();
    r.tmax = 30.0;
    r.tout = 0.02;
    let id = c.submit(r).expect("submit");
    let until = std::time::Instant::now() + Duration::from_secs(30);
    while c.status(&id).expect("status").state != proto::JobState::Running as i32 {
        assert!(std::time::Instant::now() < until, "the job never started");
        std::thread::sleep(Duration::from_millis(50));
    }
    let stopping = std::thread::spawn(move || srv.stop());
    let mut seen = Vec::new();
    let mut refused_submit = None;
    let until = std::time::Instant::now() + Duration::from_secs(10);
    while std::time::Instant::now() < until {
        match surfzone_client::health(&url, Duration::from_secs(2), &opts_for(None)) {
            Ok(s) => {
                if s == "NOT_SERVING" && refused_submit.is_none() {
                    refused_submit = Some(c.submit(small_job()));
                }
                seen.push(s);
            }
            Err(_) => break,
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    stopping.join().expect("stop").expect("a clean stop");
    assert!(
        seen.iter().any(|s| s == "NOT_SERVING"),
        "health while stopping: {seen:?}"
    );
    let (c2, m) = code(refused_submit.expect("a submission while draining"));
    assert!(c2 == Code::Unavailable && m.contains("stopping"), "{m}");
    // The running job was checkpointed and queued to run on.
    let rec = std::fs::read_to_string(dir.join("server").join("jobs").join(&id).join("job.json")).expect("record");
    assert!(rec.contains("\"queued\""), "{rec}");
}

#[test]
fn zenoh_windows_carry_the_token() {
    let dir = surfzone_tests::scratch("security-zenoh");
    let t = tenants(&dir);
    let srv = {
        let mut o = ServeOptions::loopback(dir.join("server"), 1).expect("options");
        o.tokens = Some(t.file.clone());
        start(o).expect("server starts")
    };
    let endpoint = srv.zenoh.clone().expect("a zenoh endpoint");
    let mut mine =
        Participant::connect_zenoh_with(&srv.url(), &endpoint, T, opts_for(Some(&t.lab))).expect("lab over zenoh");
    let opened = mine.open_session(&coupled_box(), vec![], "zenoh", T).expect("open");
    mine.handshake(handshake_request(&opened, 20_000, 1_000_000))
        .expect("handshake");
    // A window put with an unknown token, and with another tenant's: not run, not answered
    // (an answer would reach the session's own peer); their gRPC calls say why.
    let short = Duration::from_secs(2);
    for (tok, want) in [
        ("szt_unknown", Code::Unauthenticated),
        (t.other.as_str(), Code::NotFound),
    ] {
        let mut p = Participant::connect_zenoh_with(&srv.url(), &endpoint, short, opts_for(Some(tok))).expect("peer");
        p.attach(&opened.session);
        let w = proto::WindowInput {
            window: 0,
            ..Default::default()
        };
        let r = p.send_window(w);
        assert!(matches!(r, Err(Error::Timeout { .. })), "{tok}: {r:?}");
        assert_eq!(code(p.state()).0, want, "{tok}");
    }
    mine.write_zone(0, mine.still_samples(0));
    let out = mine.advance().expect("the owner's window over zenoh");
    assert_eq!(out.window, 0);
}
