//! The command line: exit statuses (0 success, 2 bad input, 3 numerical failure) with one-line
//! reasons, `check`, `validate --list`, and `run` with its default output folder.

use std::path::PathBuf;
use std::process::Command;

fn surfzone() -> Command {
    Command::new(env!("CARGO_BIN_EXE_surfzone"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("surfzone-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch");
    d
}

fn scene(time_max: f64) -> String {
    surfzone_service::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), time_max, time_max / 2.0, "")
}

#[test]
fn malformed_scene_exits_2_with_file_and_line() {
    let d = scratch("malformed");
    let p = d.join("bad.xml");
    std::fs::write(&p, scene(0.01).replace("<coefh value=\"1\" />", "<coefh vlue=\"1\" />")).expect("write");
    let o = surfzone().arg("run").arg(&p).output().expect("run");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    // One line a problem, each naming the file: the misspelt attribute, and the value missing.
    let lines: Vec<&str> = err.trim().lines().collect();
    assert_eq!(lines.len(), 2, "a line a problem: {err}");
    assert!(lines.iter().all(|l| l.contains(&format!("{}:", p.display()))), "{err}");
    assert!(
        err.contains("unknown attribute 'vlue'") && err.contains("missing required attribute 'value'"),
        "{err}"
    );
    let o = surfzone().arg("check").arg(&p).output().expect("check");
    assert_eq!(o.status.code(), Some(2));
    let o = surfzone().arg("run").arg(d.join("missing.xml")).output().expect("run");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn numerical_failure_exits_3_and_keeps_outputs() {
    let d = scratch("numerical");
    let p = d.join("cut.xml");
    let xml = scene(0.6)
        .replace(
            r#"<posmax x="default" y="default" z="default + 50%" />"#,
            r#"<posmax x="0.45" y="default" z="default + 50%" />"#,
        )
        .replace(
            r#"<parameter key="RhopOutMin""#,
            "<parameter key=\"PartsOutMax\" value=\"0.01\" />\n<parameter key=\"RhopOutMin\"",
        );
    std::fs::write(&p, xml).expect("write");
    let o = surfzone().arg("run").arg(&p).arg("--quiet").output().expect("run");
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("PartsOutMax") && err.contains("step"), "{err}");
    let summary = std::fs::read_to_string(d.join("cut_out/summary.json")).expect("summary kept");
    assert!(summary.contains("\"status\": \"failed\""));
}

#[test]
fn run_succeeds_into_the_default_folder_and_check_describes_the_scene() {
    let d = scratch("ok");
    let p = d.join("dam.xml");
    std::fs::write(&p, scene(0.02)).expect("write");
    let o = surfzone().arg("check").arg(&p).output().expect("check");
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    for what in ["particles:", "h = ", "c0 = ", "first dt", "modules:", "memory estimate"] {
        assert!(text.contains(what), "check output lacks {what}: {text}");
    }
    let o = surfzone()
        .args(["run", "--threads", "1", "--tout", "0.01"])
        .arg(&p)
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "run.log",
        "PartFluid.pvd",
        "PartBound.pvd",
        "parts/PartFluid_0002.vtu",
    ] {
        assert!(d.join("dam_out").join(f).is_file(), "missing {f}");
    }
    let o = surfzone().args(["validate", "--list"]).output().expect("list");
    let list = String::from_utf8_lossy(&o.stdout);
    assert!(list.contains("dambreak2d") && list.contains("hydrostatic2d") && list.contains("hydrostatic3d"));
}

/// A scene whose inlet takes its data from a coupling peer: `run` refuses it (exit 2) naming
/// the zone and `surfzone serve`, where a peer can attach; `check` accepts it and says what grid
/// the zone expects.
#[test]
fn a_coupled_scene_is_refused_by_run_and_described_by_check() {
    use surfzone_service::demo::Case;
    let d = scratch("coupled");
    let p = d.join("coupled.xml");
    std::fs::write(
        &p,
        surfzone_service::scenes::coupled_box::scene_xml(Case::Oneway, 0.05, 1.5),
    )
    .expect("write");
    let o = surfzone().arg("run").arg(&p).output().expect("run");
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("zone 0 (<inoutzone> 1)") && err.contains("coupling peer") && err.contains("surfzone serve"),
        "{err}"
    );
    assert!(!d.join("coupled_out").exists(), "a refused run writes nothing");
    let o = surfzone().arg("check").arg(&p).output().expect("check");
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("coupled: zone 0 expects u, w on"), "{text}");
    assert!(!text.contains("coupled: zone 1"), "only the inlet is coupled: {text}");
}

/// An SWL gauge CSV (DualSPHysics v5 layout) of a regular incident wave (H 0.1 m, T 1.25 s,
/// depth 0.5 m) and its reflection (Kr 0.25) at x, over 16 periods at 50 samples per period,
/// on a still water level of 0.5 m.
fn synthetic_gauge(dir: &std::path::Path, name: &str, x: f64) -> PathBuf {
    let (d, t_wave) = (0.5, 1.25);
    let k = surfzone_engine::waves::wavenumber(t_wave, d, 9.81);
    let w = std::f64::consts::TAU / t_wave;
    let mut csv = String::from(
        "time [s];swlx [m];swly [m];swlz [m];pos0x [m];pos0y [m];pos0z [m];pos2x [m];pos2y [m];pos2z [m]\n",
    );
    for i in 0..800 {
        let t = i as f64 * t_wave / 50.0;
        let eta = 0.05 * (w * t - k * x).cos() + 0.0125 * (w * t + k * x + 0.4).cos();
        csv.push_str(&format!("{t:.6};{x};0;{};{x};0;0.1;{x};0;0.8\n", d + eta));
    }
    let p = dir.join(format!("GaugesSWL_{name}.csv"));
    std::fs::write(&p, csv).expect("write gauge");
    p
}

/// `analyse reflection` on two and three synthetic gauges: the JSON keys, H and Kr recovered
/// (to the 6 significant digits the CSV's time column keeps: 1e-4 relative), the method named.
#[test]
fn analyse_reflection_recovers_a_synthetic_pair() {
    let d = scratch("reflection");
    let g: Vec<PathBuf> = [("a", 3.0), ("b", 3.31), ("c", 3.52)]
        .iter()
        .map(|(n, x)| synthetic_gauge(&d, n, *x))
        .collect();
    for (count, method) in [(2, "goda-suzuki"), (3, "mansard-funke")] {
        let o = surfzone()
            .args(["analyse", "reflection"])
            .args(&g[..count])
            .args(["--depth", "0.5", "--json"])
            .output()
            .expect("analyse");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        assert_eq!(v["method"], method);
        let h = v["h_incident_m"].as_f64().expect("h_incident_m");
        let kr = v["kr"].as_f64().expect("kr");
        assert!((h / 0.1 - 1.0).abs() < 1e-4, "{method}: H_I {h}");
        assert!((kr / 0.25 - 1.0).abs() < 1e-4, "{method}: Kr {kr}");
        assert_eq!(v["gauges_x_m"].as_array().map(|a| a.len()), Some(count));
        for key in ["f_hz", "h_incident_per_f_m", "h_reflected_per_f_m", "kr_per_f"] {
            assert!(v[key].is_array(), "{key}");
        }
    }
}

/// Bad input exits 2 naming the file: one gauge only, a file that is not an SWL gauge, two
/// gauges at the same x.
#[test]
fn analyse_reflection_refuses_bad_input() {
    let d = scratch("reflection-bad");
    let a = synthetic_gauge(&d, "a", 3.0);
    let o = surfzone()
        .args(["analyse", "reflection"])
        .arg(&a)
        .args(["--depth", "0.5"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    let other = d.join("GaugesVel_v.csv");
    std::fs::write(
        &other,
        "time [s];velx [m/s];vely [m/s];velz [m/s];posx [m];posy [m];posz [m]\n0;0;0;0;1;0;0\n",
    )
    .expect("write");
    let o = surfzone()
        .args(["analyse", "reflection"])
        .arg(&a)
        .arg(&other)
        .args(["--depth", "0.5"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("GaugesVel_v.csv:1") && err.contains("swlz"), "{err}");
    let same = synthetic_gauge(&d, "same", 3.0);
    let o = surfzone()
        .args(["analyse", "reflection"])
        .arg(&a)
        .arg(&same)
        .args(["--depth", "0.5"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("same x"));
}

/// A reader that goes away (`surfzone check x.xml | head -1`) is not a crash: the command's
/// lines are dropped and it exits as it would have, here 0 (`println!` would panic, status 101).
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let d = scratch("closed-stdout");
    let p = d.join("dam.xml");
    std::fs::write(&p, scene(0.01)).expect("write");
    let mut child = surfzone()
        .arg("check")
        .arg(&p)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // Close the read end before the child has parsed the scene, so its writes fail (EPIPE).
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `check` names every independent problem at once, and `--json` lists them one by one.
#[test]
fn check_lists_every_problem_and_json_gives_each_its_place() {
    let d = scratch("problems");
    let p = d.join("bad.xml");
    let xml = scene(0.01)
        .replace("<coefh value=\"1\" />", "<coefh vlue=\"1\" value=\"1\" />")
        .replace("<mainlist>", "<mainlist>\n<drawellipsoid radius=\"1\" />");
    std::fs::write(&p, xml).expect("write");
    let o = surfzone().arg("check").arg(&p).output().expect("check");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("unknown attribute 'vlue'") && err.contains("<drawellipsoid>"),
        "{err}"
    );
    let o = surfzone().arg("check").arg("--json").arg(&p).output().expect("check");
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json on stdout");
    let errors = v["errors"].as_array().expect("errors");
    assert_eq!(errors.len(), 2, "{v}");
    assert!(
        errors
            .iter()
            .all(|e| e["line"].as_u64().unwrap_or(0) > 0 && e["file"].is_string())
    );
    assert_eq!(v["ok"], false);
}

/// `kill -9` in the middle of writing a checkpoint loses nothing: the process aborts halfway
/// through its third checkpoint's temporary file, `--restart` (latest) goes on from the second,
/// and the run's gauge rows and final state are those of a run never interrupted.
#[test]
fn a_run_killed_while_writing_a_checkpoint_restarts_from_the_one_before() {
    let d = scratch("ckpt-abort");
    let gauges = r#"<swl name="wl"><computedt value="0.005" /><output value="true" /><outputdt value="0.005" />
        <pointdp coefdp="0.5" /><point0 x="0.3" y="0" z="0" /><point2 x="0.3" y="0" z="0.5" /></swl>"#;
    let xml = surfzone_service::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), 0.25, 0.05, gauges);
    let p = d.join("dam.xml");
    std::fs::write(&p, xml).expect("write");
    let (a, b) = (d.join("a"), d.join("b"));
    let run = |out: &PathBuf, extra: &[&str]| {
        surfzone()
            .arg("run")
            .arg(&p)
            .arg("--quiet")
            .arg("--out")
            .arg(out)
            .args(["--checkpoint-every", "0.05"])
            .args(extra)
            .output()
            .expect("run")
    };
    let o = run(&a, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&b, &["--abort-in-checkpoint", "3"]);
    assert!(!o.status.success(), "the run was to abort");
    let ckpts = b.join("checkpoints");
    let names: Vec<String> = std::fs::read_dir(&ckpts)
        .expect("checkpoints")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.iter().filter(|n| n.ends_with(".szc")).count(), 2, "{names:?}");
    assert_eq!(names.iter().filter(|n| n.ends_with(".szc.tmp")).count(), 1, "{names:?}");
    let o = run(&b, &["--restart"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("resumed at t = 0.10"), "{said}");
    let read = |dir: &PathBuf, f: &str| std::fs::read(dir.join(f)).expect(f);
    assert!(
        read(&a, "GaugesSWL_wl.csv") == read(&b, "GaugesSWL_wl.csv"),
        "gauge rows differ"
    );
    assert!(
        read(&a, "parts/PartFluid_0005.vtu") == read(&b, "parts/PartFluid_0005.vtu"),
        "final snapshots differ"
    );
    let newest = |dir: &PathBuf| {
        let mut v: Vec<_> = std::fs::read_dir(dir.join("checkpoints"))
            .expect("checkpoints")
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "szc"))
            .collect();
        v.sort();
        v.pop().expect("a checkpoint")
    };
    let (ca, cb) = (newest(&a), newest(&b));
    assert_eq!(ca.file_name(), cb.file_name(), "the runs ended at different steps");
    let engine = |p: &PathBuf| surfzone_service::checkpoint::read(p).expect("reads").engine;
    assert!(engine(&ca) == engine(&cb), "the final states differ");
    let s: serde_json::Value =
        serde_json::from_str(&String::from_utf8_lossy(&read(&b, "summary.json"))).expect("summary");
    assert_eq!(s["restarts"], 1);
    let left: Vec<_> = std::fs::read_dir(&ckpts)
        .expect("checkpoints")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(
        left.is_empty(),
        "the interrupted write's temporary file is cleared: {left:?}"
    );
}
