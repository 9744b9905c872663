//! Jobs that are not lost (issue 6): `surfzone serve` as a real process, the command-line client
//! against it, the server killed (SIGKILL) mid-job and restarted on the same data folder, and
//! the fetched results compared with a local `surfzone run` of the same scene.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

fn surfzone() -> Command {
    Command::new(env!("CARGO_BIN_EXE_surfzone"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("surfzone-jobs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch");
    d
}

fn free_port() -> u16 {
    // The tests run side by side: a port handed to one (and released by its probe) must not be
    // handed to another, or the vanished-server test finds the other's server listening there.
    static GIVEN: std::sync::Mutex<Vec<u16>> = std::sync::Mutex::new(Vec::new());
    let mut given = GIVEN.lock().expect("the ports handed out");
    loop {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map(|a| a.port())
            .expect("a free port");
        if !given.contains(&port) {
            given.push(port);
            return port;
        }
    }
}

/// Starts `surfzone serve` and waits until it answers.
fn serve(port: u16, data: &Path) -> Child {
    let mut child = surfzone()
        .args([
            "serve",
            "--grpc",
            &format!("127.0.0.1:{port}"),
            "--threads",
            "1",
            "--zenoh-listen",
            "none",
            "--data",
        ])
        .arg(data)
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("serve starts");
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        if surfzone()
            .args(["status", "--json", "--server", &url(port)])
            .output()
            .is_ok_and(|o| o.status.success())
        {
            return child;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("the server did not answer within 30 s");
}

fn url(port: u16) -> String {
    format!("http://127.0.0.1:{port}")
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = surfzone().args(args).output().expect("client runs");
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("json")
}

/// A dam break of about 1100 particles (dp 1 cm) over `time_max` seconds.
fn scene(time_max: f64) -> String {
    surfzone_service::scenes::dam_break(0.2, 0.8, 0.01, None, &Default::default(), time_max, time_max / 2.0, "")
}

fn files_under(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read dir").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(root).expect("under root").to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn jobs_survive_a_killed_server_and_match_a_local_run() {
    let d = scratch("restart");
    let data = d.join("data");
    let port = free_port();
    let long = d.join("long.xml");
    let short = d.join("short.xml");
    std::fs::write(&long, scene(0.3)).expect("write");
    std::fs::write(&short, scene(0.05)).expect("write");
    let mut server = serve(port, &data);
    let u = url(port);
    let id_long = json(&["submit", long.to_str().expect("path"), "--json", "--server", &u])["id"]
        .as_str()
        .expect("id")
        .to_string();
    let id_short = json(&["submit", short.to_str().expect("path"), "--json", "--server", &u])["id"]
        .as_str()
        .expect("id")
        .to_string();
    // Kill the server (SIGKILL: no shutdown code runs) once the long job is under way.
    let start = Instant::now();
    loop {
        let j = json(&["status", &id_long, "--json", "--server", &u]);
        if j["state"] == "running" && j["time_s"].as_f64().unwrap_or(0.0) > 0.01 {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "the job never ran: {j}");
        std::thread::sleep(Duration::from_millis(50));
    }
    server.kill().expect("kill");
    let _ = server.wait();

    let mut server = serve(port, &data);
    let all = json(&["status", "--json", "--server", &u]);
    let jobs = all.as_array().expect("a list");
    assert_eq!(jobs.len(), 2, "{all}");
    let long_job = jobs
        .iter()
        .find(|j| j["id"] == id_long.as_str())
        .expect("the long job is listed");
    assert!(
        matches!(long_job["state"].as_str(), Some("queued" | "running")),
        "{long_job}"
    );
    assert_eq!(long_job["restarts"], 1, "{long_job}");
    let short_job = jobs
        .iter()
        .find(|j| j["id"] == id_short.as_str())
        .expect("the short job is listed");
    assert!(
        matches!(short_job["state"].as_str(), Some("queued" | "running")),
        "{short_job}"
    );
    for id in [&id_long, &id_short] {
        let o = surfzone().args(["watch", id, "--server", &u]).output().expect("watch");
        assert!(o.status.success(), "watch {id}: {}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(json(&["status", id, "--json", "--server", &u])["state"], "completed");
    }

    // The fetched output is the local run's, file for file (the log and the summary hold wall
    // times).
    let fetched = d.join("fetched");
    let o = surfzone()
        .args(["fetch", &id_long, "--server", &u, "--out"])
        .arg(&fetched)
        .output()
        .expect("fetch");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let local = d.join("local");
    let o = surfzone()
        .args(["run", "--quiet", "--threads", "1", "--out"])
        .arg(&local)
        .arg(&long)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (files_under(&fetched), files_under(&local));
    assert_eq!(a, b, "the same files");
    assert!(a.len() >= 6, "{a:?}");
    for f in &a {
        let name = f.to_string_lossy();
        if name == "run.log" || name == "summary.json" {
            continue;
        }
        assert!(
            std::fs::read(fetched.join(f)).expect("fetched") == std::fs::read(local.join(f)).expect("local"),
            "{name} differs"
        );
    }
    let steps = |dir: &Path| -> serde_json::Value {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary")).expect("json");
        s["steps"].clone()
    };
    assert_eq!(steps(&fetched), steps(&local));

    // Cancelling a queued job.
    let id = json(&["submit", long.to_str().expect("path"), "--json", "--server", &u])["id"]
        .as_str()
        .expect("id")
        .to_string();
    let j = json(&["cancel", &id, "--json", "--server", &u]);
    assert!(matches!(j["state"].as_str(), Some("cancelled" | "running")), "{j}");
    let o = surfzone().args(["watch", &id, "--server", &u]).output().expect("watch");
    assert!(!o.status.success());
    assert_eq!(json(&["status", &id, "--json", "--server", &u])["state"], "cancelled");
    // A scene with a coupled zone has no peer as a job: refused at submission, naming the zone.
    let coupled = d.join("coupled.xml");
    std::fs::write(
        &coupled,
        surfzone_service::scenes::coupled_box::scene_xml(surfzone_service::demo::Case::Oneway, 0.05, 1.5),
    )
    .expect("write");
    let o = surfzone()
        .args(["submit", coupled.to_str().expect("path"), "--server", &u])
        .output()
        .expect("submit");
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("zone 0") && err.contains("coupling peer"), "{err}");
    // An unknown job is bad input, named.
    let o = surfzone()
        .args(["status", "nope", "--server", &u])
        .output()
        .expect("status");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no job"));
    server.kill().expect("kill");
    let _ = server.wait();
}

#[test]
fn a_vanished_server_is_a_clear_error() {
    let port = free_port();
    let o = surfzone()
        .args(["status", "--server", &url(port)])
        .output()
        .expect("status");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cannot connect"), "{err}");
}
