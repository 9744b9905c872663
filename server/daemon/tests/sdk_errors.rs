//! The Rust SDK's errors against a `surfzone serve` process, as the Python, C and Fortran SDKs'
//! tests see them (client-sdk/tests): a server that is not there is `Error::Connect`, and a server
//! killed mid-run is an error within the participant's timeout, not a hang. (NaN and wrong
//! array sizes: tests/coupling.rs.)

use std::net::TcpListener;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use surfzone_client::{Error, Participant, proto};

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// `surfzone serve` on free loopback ports with `extra` arguments, listening when this returns.
fn serve(data: &std::path::Path, extra: &[&str]) -> (Child, String) {
    let (port, zenoh) = (free_port(), free_port());
    let child = Command::new(env!("CARGO_BIN_EXE_surfzone"))
        .args(["serve", "--grpc", &format!("127.0.0.1:{port}")])
        .args(extra)
        .args([
            "--zenoh-listen",
            &format!("tcp/127.0.0.1:{zenoh}"),
            "--threads",
            "1",
            "--data",
        ])
        .arg(data)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("surfzone serve");
    let start = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(start.elapsed() < Duration::from_secs(30), "the server did not listen");
        std::thread::sleep(Duration::from_millis(100));
    }
    (child, format!("http://127.0.0.1:{port}"))
}

fn still(zone: &proto::ZoneLayout, tick: i64) -> proto::ZoneSample {
    let n = zone.velocity_xi.len().max(1) * zone.section.len().max(1) * zone.z.len();
    proto::ZoneSample {
        tick,
        eta: vec![0.0; zone.eta_xi.len()],
        u: vec![0.0; n],
        w: if zone.takes_w { vec![0.0; n] } else { vec![] },
    }
}

/// A participant of a session of the bundled coupled box on `url`, handshaken and one window
/// in (its stream to the server open), and the box's zone.
fn one_window_into(url: &str, timeout: Duration, name: &str) -> (Participant, proto::ZoneLayout) {
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/coupled_box.xml"
    ))
    .expect("the bundled coupled scene");
    let mut p = Participant::connect(url, timeout).expect("connect");
    let open = p
        .open_session(&scene, vec![], name, Duration::from_secs(30))
        .expect("open");
    p.handshake(proto::HandshakeRequest {
        constants: open.constants,
        tick_seconds: 0.01,
        window_ticks: 5,
        end_tick: 50,
        ..Default::default()
    })
    .expect("handshake");
    let zone = p.zones()[0].clone();
    p.write_zone(zone.zone, vec![still(&zone, 0), still(&zone, 5)]);
    p.advance().expect("a good window");
    (p, zone)
}

#[test]
fn a_missing_and_a_vanished_server_are_errors_within_the_timeout() {
    let timeout = Duration::from_secs(5);
    let absent = format!("127.0.0.1:{}", free_port());
    let t = Instant::now();
    match Participant::connect(&absent, timeout) {
        Err(Error::Connect { message, .. }) => assert!(!message.is_empty()),
        other => panic!("connect to nothing: {:?}", other.err()),
    }
    assert!(t.elapsed() < timeout + Duration::from_secs(1));

    let data = std::env::temp_dir().join(format!("surfzone-sdk-errors-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&data);
    let (mut server, url) = serve(&data, &[]);
    let (mut p, zone) = one_window_into(&url, timeout, "sdk-errors");

    server.kill().expect("kill the server");
    server.wait().expect("reap it");
    p.write_zone(zone.zone, vec![still(&zone, 5), still(&zone, 10)]);
    let t = Instant::now();
    let e = p.advance().expect_err("the server is gone");
    assert!(
        t.elapsed() < timeout + Duration::from_secs(1),
        "{e} after {:?}",
        t.elapsed()
    );
    assert!(!e.to_string().is_empty());
    let _ = std::fs::remove_dir_all(&data);
}

#[test]
fn sigterm_stops_the_server_within_its_grace_while_a_peer_holds_its_stream() {
    let data = std::env::temp_dir().join(format!("surfzone-sdk-grace-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&data);
    let (mut server, url) = serve(&data, &["--shutdown-grace", "1"]);
    let (_p, _zone) = one_window_into(&url, Duration::from_secs(10), "grace");
    let t = Instant::now();
    let kill = Command::new("kill")
        .args(["-TERM", &server.id().to_string()])
        .status()
        .expect("kill");
    assert!(kill.success());
    loop {
        if let Some(status) = server.try_wait().expect("wait") {
            assert!(status.success(), "a stop is a clean exit: {status}");
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(1 + 9),
            "still running after {:?}",
            t.elapsed()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = std::fs::remove_dir_all(&data);
}

#[test]
fn a_bad_shutdown_grace_is_refused() {
    let o = Command::new(env!("CARGO_BIN_EXE_surfzone"))
        .args(["serve", "--shutdown-grace=-1", "--zenoh-listen", "none"])
        .output()
        .expect("surfzone");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shutdown-grace must be 0 to 3600"));
}
