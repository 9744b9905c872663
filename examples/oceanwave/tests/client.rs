//! `surfzone-oceanwave` as a client of a separately started server: it couples to a coupled
//! box over gRPC and over zenoh, writes its gauges and summary, and says clearly what is wrong
//! when the server is not there or an argument is.

use std::path::PathBuf;
use std::process::Command;
use surfzone_service::scenes::coupled_box::{Case, scene_xml};
use surfzone_service::serve::{ServeOptions, start};

fn stub() -> Command {
    Command::new(env!("CARGO_BIN_EXE_surfzone-oceanwave"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("surfzone-oceanwave-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch");
    d
}

#[test]
fn the_stub_couples_to_a_running_server_over_grpc_and_zenoh() {
    let d = scratch("couple");
    // The bundled example a user starts from.
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/coupled_box.xml");
    let server = start(ServeOptions::loopback(d.join("server"), 1).expect("options")).expect("server");
    let zenoh = server.zenoh.clone().expect("zenoh endpoint");
    for (transport, extra, out) in [
        ("grpc", vec![], d.join("grpc")),
        ("zenoh", vec!["--zenoh".to_string(), zenoh], d.join("zenoh")),
    ] {
        let o = stub()
            .args(["--server", &server.url(), "--transport", transport, "--periods", "1"])
            .args(&extra)
            .arg("--scene")
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("stub");
        assert_eq!(
            o.status.code(),
            Some(0),
            "{transport}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
        // 1 period of 1.3 s in windows of 0.05 s.
        assert_eq!(s["windows"], 26, "{transport}: {s}");
        assert!(s["sph_steps"].as_u64().unwrap_or(0) > 0, "{s}");
        assert_eq!(s["depth_m"], 0.3, "the scene's depth, from the server: {s}");
        let g = s["sph_gauges_last"]["m0"].as_f64().expect("SPH's gauge");
        assert!((g - 0.3).abs() < 0.05, "SPH's surface near the still level: {g}");
        let csv = std::fs::read_to_string(out.join("stub_gauges.csv")).expect("gauges");
        assert!(csv.starts_with("time_s,stub0_eta_m"), "{csv}");
        assert!(csv.lines().count() > 100, "a row per stub step");
    }
    // A JONSWAP sea in place of the regular wave.
    let (s, out) = couple(
        &server.url(),
        &scene,
        &d.join("jonswap"),
        &["--jonswap", "--height", "0.04", "--periods", "2"],
    );
    assert_eq!(s["sea"], "jonswap", "{s}");
    assert_eq!(s["jonswap"]["components"], 64, "{s}");
    assert_eq!(s["windows"], 52, "{s}");
    let csv = std::fs::read_to_string(out.join("stub_gauges.csv")).expect("gauges");
    // Two periods into the 2-period ramp the sea (Hs 0.04 m: a standard deviation of 0.01 m
    // once ramped) has reached the first gauge, 0.1 L past the generation zone: 4.5 mm with
    // seed 1, where one period in (the ramp at a quarter) it is still under 0.1 mm.
    let moved = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1)?.parse::<f64>().ok())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(moved > 1e-3, "the sea reaches the stub's first gauge: {moved}");
    // Implicit two-way coupling: each window iterated from SPH's checkpoint.
    let (s, _) = couple(
        &server.url(),
        &scene,
        &d.join("implicit"),
        &["--implicit", "--periods", "0.5"],
    );
    assert_eq!(s["coupling"], "implicit", "{s}");
    assert_eq!(s["windows"], 13, "{s}");
    let (mean, max) = (
        s["iterations_mean"].as_f64().unwrap_or(0.0),
        s["iterations_max"].as_u64().unwrap_or(0),
    );
    // Every window after the first runs at least twice (an estimate, then its check), at most
    // --max-iterations (10) times.
    assert!(mean > 1.5 && (2..=10).contains(&max), "{s}");
    server.stop().expect("stop");
    // The server gone: a clear error, exit 1.
    let o = stub()
        .args(["--server", &server_url_gone(), "--periods", "1"])
        .arg("--scene")
        .arg(&scene)
        .arg("--out")
        .arg(d.join("gone"))
        .output()
        .expect("stub");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("cannot connect"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Runs the stub against `url` with `args` into `out`; its summary (exit 0 asserted).
fn couple(url: &str, scene: &std::path::Path, out: &std::path::Path, args: &[&str]) -> (serde_json::Value, PathBuf) {
    let o = stub()
        .args(["--server", url])
        .args(args)
        .arg("--scene")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .output()
        .expect("stub");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
    (s, out.to_path_buf())
}

/// A loopback address nothing listens on.
fn server_url_gone() -> String {
    format!(
        "http://127.0.0.1:{}",
        surfzone_service::serve::free_port().expect("port")
    )
}

#[test]
fn bad_arguments_exit_2_naming_the_argument() {
    let d = scratch("bad");
    let scene = d.join("s.xml");
    std::fs::write(&scene, scene_xml(Case::Oneway, 0.05, 1.5)).expect("scene");
    for (args, what) in [
        (vec!["--transport", "zenoh"], "--zenoh ENDPOINT"),
        (vec!["--height=-1"], "--height must be > 0"),
        (vec!["--periods", "NaN"], "--periods must be > 0"),
        (vec!["--jonswap", "--gamma", "0.5"], "--gamma must be in [1, 20]"),
        (
            vec!["--jonswap", "--components", "0"],
            "--components must be at least 1",
        ),
    ] {
        let o = stub().args(&args).arg("--scene").arg(&scene).output().expect("stub");
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(what),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = stub()
        .args(["--scene", "/nonexistent/scene.xml"])
        .output()
        .expect("stub");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/scene.xml"));
}
