//! Jobs that are not lost (issue 6): `surfzone serve` as a real process, the command-line client
//! against it, the server killed (SIGKILL) mid-job and restarted on the same data folder, and
//! the fetched results compared with a local `surfzone run` of the same scene; jobs that run on
//! from their checkpoints after a `kill -9` or a SIGTERM (issue 42).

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
    serve_with(port, data, &[])
}

/// `surfzone serve` with more flags.
fn serve_with(port: u16, data: &Path, extra: &[&str]) -> Child {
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
        .args(extra)
        .stdout(std::process::Stdio::null())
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

/// A dam break of about 1100 particles (dp 1 cm) over `time_max` seconds, with a gauge (its
/// rows must continue across a restart).
fn scene(time_max: f64) -> String {
    let gauges = r#"<swl name="wl"><computedt value="0.002" /><output value="true" /><outputdt value="0.002" />
        <pointdp coefdp="0.5" /><point0 x="0.3" y="0" z="0" /><point2 x="0.3" y="0" z="0.5" /></swl>"#;
    surfzone_service::scenes::dam_break(
        0.2,
        0.8,
        0.01,
        None,
        &Default::default(),
        time_max,
        time_max / 2.0,
        gauges,
    )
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

/// Submits a scene file; its job's id.
fn submit(u: &str, scene: &Path) -> String {
    json(&["submit", scene.to_str().expect("path"), "--json", "--server", u])["id"]
        .as_str()
        .expect("id")
        .to_string()
}

/// Watches job `id` to its end, checks that it completed after one restart, and gives the
/// simulated time it resumed from.
fn completed_once_resumed(u: &str, id: &str) -> f64 {
    let o = surfzone().args(["watch", id, "--server", u]).output().expect("watch");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = json(&["status", id, "--json", "--server", u]);
    assert_eq!(
        (j["state"].as_str(), j["restarts"].as_u64()),
        (Some("completed"), Some(1)),
        "{j}"
    );
    j["resumed_from_s"].as_f64().expect("resumed_from_s")
}

/// Waits until job `id` has reached `t` seconds of simulated time.
fn wait_until(u: &str, id: &str, t: f64) -> serde_json::Value {
    let start = Instant::now();
    loop {
        let j = json(&["status", id, "--json", "--server", u]);
        if j["state"] == "running" && j["time_s"].as_f64().unwrap_or(0.0) >= t {
            return j;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the job never got to t = {t}: {j}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A finished job's outputs against a local `surfzone run` of its scene, byte for byte (but
/// the log and summary, which hold wall times), and its summary.
fn fetched_matches_local(u: &str, id: &str, scene: &Path, d: &Path) -> serde_json::Value {
    let fetched = d.join(format!("fetched-{id}"));
    let o = surfzone()
        .args(["fetch", id, "--server", u, "--out"])
        .arg(&fetched)
        .output()
        .expect("fetch");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let local = d.join(format!("local-{id}"));
    let o = surfzone()
        .args(["run", "--quiet", "--threads", "1", "--out"])
        .arg(&local)
        .arg(scene)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (files_under(&fetched), files_under(&local));
    assert_eq!(a, b, "the same files (a completed job keeps no checkpoints)");
    for f in a
        .iter()
        .filter(|f| !["run.log", "summary.json"].contains(&f.to_string_lossy().as_ref()))
    {
        assert!(
            std::fs::read(fetched.join(f)).expect("fetched") == std::fs::read(local.join(f)).expect("local"),
            "{} differs",
            f.display()
        );
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fetched.join("summary.json")).expect("summary")).expect("json");
    let l: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(local.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(s["steps"], l["steps"]);
    s
}

/// `kill -9` of the server at 70 % of a job that checkpoints every 0.6 s of wall time: the
/// restarted server runs it on from its newest checkpoint (not from zero), to the same outputs.
#[test]
fn a_job_killed_at_70_percent_runs_on_from_its_checkpoint() {
    let d = scratch("resume");
    let data = d.join("data");
    let port = free_port();
    let path = d.join("dam.xml");
    let tmax = 0.3;
    std::fs::write(&path, scene(tmax)).expect("write");
    let flags = ["--checkpoint-minutes", "0.01"];
    let mut server = serve_with(port, &data, &flags);
    let u = url(port);
    let id = submit(&u, &path);
    wait_until(&u, &id, 0.7 * tmax);
    let ckpts = data.join("jobs").join(&id).join("out").join("checkpoints");
    assert!(
        std::fs::read_dir(&ckpts).is_ok_and(|mut r| r.next().is_some()),
        "no checkpoint by 70 %"
    );
    server.kill().expect("kill");
    let _ = server.wait();

    let mut server = serve_with(port, &data, &flags);
    let from = completed_once_resumed(&u, &id);
    assert!(from > 0.2 * tmax, "ran on from t = {from}, not from a late checkpoint");
    let s = fetched_matches_local(&u, &id, &path, &d);
    assert_eq!(s["restarts"], 1, "{s}");
    server.kill().expect("kill");
    let _ = server.wait();
}

/// SIGTERM: the running job writes a checkpoint and stops; the next server runs it on from
/// there (the job had no periodic checkpoint: `--checkpoint-minutes 0`).
#[test]
fn a_stopped_server_checkpoints_its_running_job_and_the_next_one_runs_it_on() {
    let d = scratch("sigterm");
    let data = d.join("data");
    let port = free_port();
    let path = d.join("dam.xml");
    std::fs::write(&path, scene(0.25)).expect("write");
    let flags = ["--checkpoint-minutes", "0", "--shutdown-grace", "20"];
    let mut server = serve_with(port, &data, &flags);
    let u = url(port);
    let id = submit(&u, &path);
    let at = wait_until(&u, &id, 0.1)["time_s"].as_f64().expect("time");
    let o = Command::new("kill")
        .args(["-TERM", &server.id().to_string()])
        .output()
        .expect("kill -TERM");
    assert!(o.status.success());
    let start = Instant::now();
    let status = server.wait().expect("the server exits");
    assert!(status.success(), "{status:?}");
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "the stop took {:?}",
        start.elapsed()
    );
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data.join("jobs").join(&id).join("job.json")).expect("job.json"))
            .expect("json");
    assert_eq!(record["state"], "queued", "{record}");
    assert!(record["error"].as_str().unwrap_or("").contains("suspended"), "{record}");

    let mut server = serve_with(port, &data, &flags);
    let from = completed_once_resumed(&u, &id);
    assert!(from >= at, "ran on from t = {from}, before the stop at {at}");
    fetched_matches_local(&u, &id, &path, &d);
    server.kill().expect("kill");
    let _ = server.wait();
}
