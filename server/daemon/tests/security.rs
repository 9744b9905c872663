//! The network side of the command line (issue 43): `surfzone token new`, `serve` refusing an
//! open address without TLS and tokens, and a real `serve` process over TLS with tokens reached
//! by `health`, `status` (`--ca`, `--token-file`, `SURFZONE_TOKEN`), its tokens file re-read on
//! SIGHUP and a SIGTERM that exits 0.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn surfzone() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_surfzone"));
    // The tests' own environment must not lend a token or a CA.
    for v in [
        "SURFZONE_TOKEN",
        "SURFZONE_TOKEN_FILE",
        "SURFZONE_CA",
        "SURFZONE_TLS_CERT",
        "SURFZONE_TLS_KEY",
    ] {
        c.env_remove(v);
    }
    c
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("surfzone-security-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch");
    d
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A CA and a certificate for localhost from it, as PEM files in `dir`: (ca, cert, key); a
/// client certificate from the same CA as `client.pem` and `client.key`.
fn certificates(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    use rcgen::{BasicConstraints, CertificateParams, CertifiedIssuer, IsCa, KeyPair};
    let mut p = CertificateParams::new(Vec::<String>::new()).expect("params");
    p.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    let ca = CertifiedIssuer::self_signed(p, KeyPair::generate().expect("key")).expect("CA");
    let key = KeyPair::generate().expect("key");
    let cert = CertificateParams::new(vec!["localhost".to_string()])
        .expect("params")
        .signed_by(&key, &ca)
        .expect("signed");
    let w = |n: &str, t: &str| {
        let f = dir.join(n);
        std::fs::write(&f, t).expect("write");
        f
    };
    let ckey = KeyPair::generate().expect("key");
    let ccert = CertificateParams::new(vec!["a-client".to_string()])
        .expect("params")
        .signed_by(&ckey, &ca)
        .expect("signed");
    w("client.pem", &ccert.pem());
    w("client.key", &ckey.serialize_pem());
    (
        w("ca.pem", &ca.pem()),
        w("server.pem", &cert.pem()),
        w("server.key", &key.serialize_pem()),
    )
}

/// `surfzone serve` on 127.0.0.1:`port` with TLS (`cert`, `key`) and `extra` flags.
fn serve_tls(port: u16, dir: &Path, cert: &Path, key: &Path, extra: &[&OsStr]) -> std::process::Child {
    surfzone()
        .args([
            "serve",
            "--grpc",
            &format!("127.0.0.1:{port}"),
            "--threads",
            "1",
            "--zenoh-listen",
            "none",
        ])
        .arg("--data")
        .arg(dir.join("data"))
        .arg("--tls-cert")
        .arg(cert)
        .arg("--tls-key")
        .arg(key)
        .args(extra)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("serve")
}

/// `surfzone token new NAME`: (token, line).
fn new_token(name: &str) -> (String, String) {
    let o = surfzone().args(["token", "new", name]).output().expect("token new");
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8(o.stdout).expect("utf-8");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "{out}");
    (lines[0].to_string(), lines[1].to_string())
}

#[test]
fn token_new_prints_the_token_then_its_line() {
    let (token, line) = new_token("lab-a");
    assert!(token.starts_with("szt_") && token.len() > 40, "{token}");
    let words: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(words.len(), 2, "{line}");
    assert_eq!(words[0], "lab-a");
    assert_eq!(words[1].len(), 64, "a SHA-256 digest in hexadecimal: {line}");
    assert!(!line.contains(&token[4..]), "the line discloses the token");
    let (t2, _) = new_token("lab-a");
    assert_ne!(token, t2, "two tokens alike");
    let o = surfzone()
        .args(["token", "new", "ops", "--admin"])
        .output()
        .expect("admin");
    assert!(
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .nth(1)
            .is_some_and(|l| l.ends_with(" admin"))
    );
    let o = surfzone()
        .args(["token", "new", "no/slash"])
        .output()
        .expect("bad name");
    assert!(!o.status.success() && text(&o).contains("tenant name"), "{}", text(&o));
}

#[test]
fn serve_refuses_an_open_address_without_tls_and_tokens() {
    let dir = scratch("open");
    let port = free_port().to_string();
    for extra in [vec![], vec!["--tokens", "missing.txt"]] {
        let o = surfzone()
            .args([
                "serve",
                "--grpc",
                &format!("0.0.0.0:{port}"),
                "--zenoh-listen",
                "none",
                "--data",
            ])
            .arg(dir.join("data"))
            .args(&extra)
            .output()
            .expect("serve");
        assert!(!o.status.success(), "served an open address: {}", text(&o));
        let t = text(&o);
        assert!(t.contains("not a loopback address") && t.contains("--insecure"), "{t}");
    }
    let o = surfzone()
        .args([
            "serve",
            "--zenoh-listen",
            "tcp/0.0.0.0:7447",
            "--grpc",
            &format!("127.0.0.1:{port}"),
            "--data",
        ])
        .arg(dir.join("data"))
        .output()
        .expect("serve");
    assert!(
        !o.status.success() && text(&o).contains("zenoh endpoint tcp/0.0.0.0:7447"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_tls_server_with_tokens_from_the_command_line() {
    let dir = scratch("tls");
    let (ca, cert, key) = certificates(&dir);
    let (token, line) = new_token("lab");
    let tokens = dir.join("tokens.txt");
    std::fs::write(&tokens, format!("# tenants\n{line}\n")).expect("tokens");
    let port = free_port();
    let server = format!("https://localhost:{port}");
    let mut child = serve_tls(port, &dir, &cert, &key, &[OsStr::new("--tokens"), tokens.as_os_str()]);
    let health = || {
        surfzone()
            .args(["health", "--server", &server, "--ca"])
            .arg(&ca)
            .output()
            .expect("health")
    };
    let start = Instant::now();
    while !health().status.success() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no health within 30 s: {}",
            text(&health())
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    assert_eq!(String::from_utf8_lossy(&health().stdout).trim(), "SERVING");
    let status = |extra: &[&str], env: Option<&str>| {
        let mut c = surfzone();
        c.args(["status", "--json", "--server", &server, "--ca"])
            .arg(&ca)
            .args(extra);
        if let Some(t) = env {
            c.env("SURFZONE_TOKEN", t);
        }
        c.output().expect("status")
    };
    // No token, a wrong one: refused, named as such.
    let o = status(&[], None);
    assert!(
        !o.status.success() && text(&o).contains("Unauthenticated"),
        "{}",
        text(&o)
    );
    let o = status(&[], Some("szt_wrong"));
    assert!(
        !o.status.success() && text(&o).contains("Unauthenticated"),
        "{}",
        text(&o)
    );
    // The token from a file, and from the environment.
    let tf = dir.join("lab.token");
    std::fs::write(&tf, format!("{token}\n")).expect("token file");
    let o = status(&["--token-file", tf.to_str().expect("path")], None);
    assert!(o.status.success(), "{}", text(&o));
    assert!(status(&[], Some(&token)).status.success());
    // Without the CA the server's certificate is not trusted.
    let o = surfzone()
        .args(["status", "--server", &server])
        .env("SURFZONE_TOKEN", &token)
        .output()
        .expect("status");
    assert!(!o.status.success(), "a certificate from an unknown CA was trusted");
    // A tenant added to the file is known after SIGHUP.
    let (t2, l2) = new_token("lab-2");
    let o = status(&[], Some(&t2));
    assert!(!o.status.success());
    std::fs::write(&tokens, format!("{line}\n{l2}\n")).expect("tokens");
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-HUP", &pid])
            .status()
            .expect("kill")
            .success()
    );
    let start = Instant::now();
    while !status(&[], Some(&t2)).status.success() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the new tenant is not known after SIGHUP"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    // A stop: exit 0.
    assert!(
        Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .expect("kill")
            .success()
    );
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().expect("wait") {
            assert!(s.success(), "serve exited with {s}");
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "serve did not stop within 30 s"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn mutual_tls_from_the_command_line() {
    let dir = scratch("mtls");
    let (ca, cert, key) = certificates(&dir);
    let port = free_port();
    let server = format!("https://localhost:{port}");
    let mut child = serve_tls(
        port,
        &dir,
        &cert,
        &key,
        &[OsStr::new("--tls-client-ca"), ca.as_os_str()],
    );
    let status = |with_cert: bool| {
        let mut c = surfzone();
        c.args(["status", "--server", &server, "--ca"]).arg(&ca);
        if with_cert {
            c.arg("--tls-cert")
                .arg(dir.join("client.pem"))
                .arg("--tls-key")
                .arg(dir.join("client.key"));
        }
        c.output().expect("status")
    };
    let start = Instant::now();
    while !status(true).status.success() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no answer with the client's certificate: {}",
            text(&status(true))
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let o = status(false);
    assert!(
        !o.status.success(),
        "answered a client without a certificate: {}",
        text(&o)
    );
    let _ = child.kill();
    let _ = child.wait();
}
