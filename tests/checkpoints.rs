//! Checkpoints and restarts of `surfzone run`: a run interrupted and restarted from a
//! checkpoint writes, byte for byte, what the uninterrupted run writes (every gauge, zone and
//! AWAS row, every snapshot, the final state's every particle array), for any thread counts;
//! a checkpoint of another scene, a damaged one, or none at all is refused by name.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use surfzone_service::CliError;
use surfzone_service::checkpoint;
use surfzone_service::run::{CheckpointOptions, RestartFrom, RunControl, RunOptions, run};

/// A short 2D flume with every kind of state a run carries: a piston making regular waves with
/// AWAS, a damping zone, an open inlet zone at the far end (its buffer particles, created as they enter the fluid), mDBC
/// walls with the no-penetration correction, shifting, and gauges of each type.
fn flume(step_algorithm: u32) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="20" />
            <speedsound value="0" auto="true" />
            <coefh value="1.2" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.02">
                <pointmin x="-0.1" y="0" z="-0.1" />
                <pointmax x="1.6" y="0" z="0.6" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox comment="bed, under the outlet's buffer too">
                        <boxfill>solid</boxfill>
                        <point x="-0.061" y="-1" z="-0.061" />
                        <size x="1.562" y="2" z="0.062" />
                    </drawbox>
                    <drawbox comment="back wall">
                        <boxfill>solid</boxfill>
                        <point x="-0.061" y="-1" z="-0.061" />
                        <size x="0.042" y="2" z="0.5" />
                    </drawbox>
                    <setmkbound mk="1" />
                    <drawbox comment="piston">
                        <boxfill>solid</boxfill>
                        <point x="0.019" y="-1" z="0.019" />
                        <size x="0.042" y="2" z="0.42" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.079" y="-1" z="0.019" />
                        <size x="1.122" y="2" z="0.242" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <wavepaddles>
                <piston>
                    <mkbound value="1" />
                    <start value="0" />
                    <duration value="0" />
                    <depth value="0.25" />
                    <pistondir x="1" y="0" z="0" />
                    <waveorder value="1" />
                    <waveheight value="0.03" />
                    <waveperiod value="0.8" />
                    <gainstroke value="1" />
                    <phase value="0" />
                    <ramp value="1" />
                    <awas_zsurf>
                        <startawas value="0.1" />
                        <swl value="0.26" />
                        <gaugex valuedp="5" />
                        <gaugezmin value="0.05" />
                        <gaugezmax value="0.45" />
                        <gaugedp value="0.25" />
                        <limitace value="2" />
                        <savedata value="1" />
                    </awas_zsurf>
                </piston>
            </wavepaddles>
            <damping>
                <dampingzone>
                    <limitmin x="0.7" y="0" z="0" />
                    <limitmax x="1.0" y="0" z="0" />
                    <overlimit value="1" />
                    <redumax value="10" />
                    <factorxyz x="1" y="1" z="1" />
                </dampingzone>
            </damping>
            <inout>
                <inoutzone comment="an inlet at the far end">
                    <refilling value="1" />
                    <inputtreatment value="1" />
                    <layers value="4" />
                    <zone2d>
                        <line>
                            <point x="1.21" z="0.02" />
                            <point2 x="1.21" z="0.40" />
                            <direction x="-1" z="0" />
                        </line>
                    </zone2d>
                    <imposevelocity mode="0">
                        <velocity v="0.05" comment="inflow along -x" />
                    </imposevelocity>
                    <imposerhop mode="1" />
                    <imposezsurf mode="0">
                        <zsurf value="0.27" />
                    </imposezsurf>
                </inoutzone>
            </inout>
            <gauges>
                <default>
                    <computedt value="0.01" />
                    <output value="true" />
                    <outputdt value="0.02" />
                </default>
                <swl name="eta">
                    <pointdp coefdp="0.5" />
                    <point0 x="0.5" y="0" z="0.05" />
                    <point2 x="0.5" y="0" z="0.45" />
                </swl>
                <velocity name="u">
                    <point x="0.4" y="0" z="0.15" />
                </velocity>
                <maxz name="crest">
                    <point0 x="0.6" y="0" z="0" />
                    <height value="0.5" />
                    <distlimit coefdp="2" />
                </maxz>
                <force name="piston">
                    <target mkbound="1" />
                </force>
            </gauges>
        </special>
        <parameters>
            <parameter key="Boundary" value="2" />
            <parameter key="SlipMode" value="3" />
            <parameter key="NoPenetration" value="1" />
            <parameter key="StepAlgorithm" value="{step_algorithm}" />
            <parameter key="VerletSteps" value="40" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.01" />
            <parameter key="ViscoBoundFactor" value="0" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="Shifting" value="2" />
            <parameter key="ShiftCoef" value="-2" />
            <parameter key="CoefDtMin" value="0.05" />
            <parameter key="TimeMax" value="0.4" />
            <parameter key="TimeOut" value="0.1" />
            <parameter key="RhopOutMin" value="700" />
            <parameter key="RhopOutMax" value="1300" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 50%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
"#
    )
}

fn options(scene: &Path, out: &Path, threads: usize, every: f64) -> RunOptions {
    RunOptions {
        scene: scene.to_path_buf(),
        out: Some(out.to_path_buf()),
        threads: Some(threads),
        quiet: true,
        checkpoints: CheckpointOptions {
            every_s: Some(every),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Every file under `dir` except the run's log, summary and checkpoints, by relative path.
fn outputs(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read_dir").flatten() {
            let p = e.path();
            let rel = p.strip_prefix(dir).expect("prefix").to_path_buf();
            if p.is_dir() {
                if rel != Path::new(checkpoint::DIR) {
                    stack.push(p);
                }
            } else if !["run.log", "summary.json"].contains(&rel.to_string_lossy().as_ref()) {
                found.push((rel, std::fs::read(&p).expect("read")));
            }
        }
    }
    found.sort();
    found
}

/// The backend's state in the newest checkpoint of a run's output (the final state).
fn final_state(out: &Path) -> (u64, Vec<u8>) {
    let (step, path) = checkpoint::list(&out.join(checkpoint::DIR))
        .pop()
        .expect("a checkpoint");
    (step, checkpoint::read(&path).expect("checkpoint reads").engine)
}

fn assert_same_outputs(a: &Path, b: &Path) {
    let (fa, fb) = (outputs(a), outputs(b));
    let names = |f: &[(PathBuf, Vec<u8>)]| f.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "the runs wrote different files");
    for ((p, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{} differs ({} against {} bytes)",
            p.display(),
            x.len(),
            y.len()
        );
    }
    for want in [
        "GaugesSWL_eta.csv",
        "GaugesVel_u.csv",
        "GaugesMaxZ_crest.csv",
        "GaugesForce_piston.csv",
        "InOut_0.csv",
        "AWAS_mkbound1.csv",
    ] {
        assert!(fa.iter().any(|(p, _)| p == Path::new(want)), "no {want}");
    }
    let (sa, ea) = final_state(a);
    let (sb, eb) = final_state(b);
    assert_eq!(sa, sb, "the runs ended at different steps");
    assert!(ea == eb, "the final states differ");
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json")
}

/// Symplectic: the run is stopped (as a job is cancelled) after its checkpoint at 0.2 s, with
/// rows written past it, and restarted from `latest` on another thread count.
#[test]
fn a_run_stopped_and_restarted_writes_what_the_uninterrupted_run_writes_byte_for_byte() {
    let dir = surfzone_tests::scratch("ckpt-stop");
    let scene = dir.join("flume.xml");
    std::fs::write(&scene, flume(2)).expect("scene");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let full = run(&options(&scene, &a, 2, 0.2)).expect("uninterrupted run");
    assert_eq!((full.status.as_str(), full.restarts), ("completed", 0));
    assert!(
        full.zones[0].created > 0,
        "the outlet's buffer made no particles: {:?}",
        full.zones
    );

    let cancel = Arc::new(AtomicBool::new(false));
    let c = cancel.clone();
    let mut first = options(&scene, &b, 1, 0.2);
    first.control = Some(RunControl {
        cancel: cancel.clone(),
        progress: Arc::new(move |t, _| {
            if t > 0.27 {
                c.store(true, Ordering::Relaxed);
            }
        }),
        suspend: Arc::new(AtomicBool::new(false)),
    });
    let part = run(&first).expect("first part");
    assert_eq!(part.status, "cancelled");
    assert!(part.time_simulated_s < 0.3, "{}", part.time_simulated_s);
    let mut second = options(&scene, &b, 2, 0.2);
    second.checkpoints.restart = Some(RestartFrom::Latest);
    let rest = run(&second).expect("restart");
    assert_eq!(
        (rest.status.as_str(), rest.restarts, rest.steps),
        ("completed", 1, full.steps)
    );
    let resumed = rest.resumed_from_s.expect("resumed_from_s");
    assert!((0.2..0.27).contains(&resumed), "resumed at {resumed}");
    assert_same_outputs(&a, &b);
    let s = summary(&b);
    assert_eq!(s["restarts"], 1);
    assert_eq!(s["resumed"][0]["time_s"], resumed);
}

/// Verlet (its counter and previous arrays): a run to half the end, then run on to the end
/// with `--restart` (as DualSPHysics's -partbegin is used), equals the run to the end.
#[test]
fn a_run_to_half_time_continued_by_a_restart_equals_the_whole_run() {
    let dir = surfzone_tests::scratch("ckpt-half");
    let scene = dir.join("flume.xml");
    std::fs::write(&scene, flume(1)).expect("scene");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let full = run(&options(&scene, &a, 2, 0.15)).expect("uninterrupted run");
    let mut first = options(&scene, &b, 2, 0.15);
    first.tmax = Some(0.2);
    run(&first).expect("first half");
    let mut second = options(&scene, &b, 1, 0.15);
    second.checkpoints.restart = Some(RestartFrom::Latest);
    let rest = run(&second).expect("restart");
    assert_eq!((rest.steps, rest.restarts), (full.steps, 1));
    assert_same_outputs(&a, &b);
    assert_eq!(
        checkpoint::list(&b.join(checkpoint::DIR)).len(),
        2,
        "--keep-checkpoints defaults to 2"
    );
}

fn bad_input(r: Result<surfzone_service::output::summary::Summary, CliError>) -> String {
    match r {
        Err(CliError::BadInput(m)) => m,
        other => panic!("expected bad input, got {other:?}"),
    }
}

#[test]
fn restarts_from_another_scene_a_damaged_checkpoint_or_none_are_refused_by_name() {
    let dir = surfzone_tests::scratch("ckpt-refuse");
    let scene = dir.join("flume.xml");
    std::fs::write(
        &scene,
        flume(2).replace("TimeMax\" value=\"0.4", "TimeMax\" value=\"0.05"),
    )
    .expect("scene");
    let out = dir.join("out");
    let mut restart = options(&scene, &out, 2, 0.02);
    restart.checkpoints.restart = Some(RestartFrom::Latest);
    let e = bad_input(run(&restart));
    assert!(
        e.contains("no checkpoint in") && e.contains("--checkpoint-every"),
        "{e}"
    );

    run(&options(&scene, &out, 2, 0.02)).expect("run");
    let newest = checkpoint::list(&out.join(checkpoint::DIR))
        .pop()
        .expect("checkpoint")
        .1;

    // The same scene file, edited.
    let text = std::fs::read_to_string(&scene).expect("scene");
    std::fs::write(&scene, text.replace("<case>", "<case><!-- edited -->")).expect("edit");
    let e = bad_input(run(&restart));
    assert!(e.contains("CRC-32") && e.contains("not for"), "{e}");
    std::fs::write(&scene, text).expect("restore");

    // One byte of the particle state flipped.
    let mut bytes = std::fs::read(&newest).expect("read");
    let k = bytes.len() / 2;
    bytes[k] ^= 1;
    std::fs::write(&newest, &bytes).expect("damage");
    let e = bad_input(run(&restart));
    assert!(e.contains("bad checksum") && e.contains("the one before is"), "{e}");
    let mut explicit = restart.clone();
    explicit.checkpoints.restart = Some(RestartFrom::File(newest.clone()));
    let e = bad_input(run(&explicit));
    assert!(
        e.contains(&newest.display().to_string()) && e.contains("damaged"),
        "{e}"
    );
}

/// The engine alone: a state restored from its checkpoint bytes serialises to the same bytes
/// and steps on exactly as the original does.
#[test]
fn the_cpu_state_comes_back_from_its_bytes_and_steps_on_identically() {
    use surfzone_engine::{Backend, Scene, Simulation};
    let scene = Scene::from_xml(&flume(2), "flume.xml").expect("scene");
    let mut a = Simulation::new(&scene).expect("simulation");
    for _ in 0..150 {
        a.step().expect("step");
    }
    let bytes = a.to_checkpoint().expect("bytes");
    let mut b = Simulation::new(&scene).expect("simulation");
    b.restore_checkpoint(&bytes).expect("restore");
    assert!(
        b.to_checkpoint().expect("bytes") == bytes,
        "the restored state serialises differently"
    );
    for k in 0..100 {
        a.step().unwrap_or_else(|e| panic!("original, step {k}: {e}"));
        b.step().unwrap_or_else(|e| panic!("restored, step {k}: {e}"));
    }
    assert!(
        a.to_checkpoint().expect("bytes") == b.to_checkpoint().expect("bytes"),
        "the runs parted"
    );
}

/// Run on past the scene's own end: a run to the scene's TimeMax (0.2 s) continued with
/// `--restart --tmax 0.4` equals a run with `--tmax 0.4` from the start, gauge rows past 0.2 s
/// included (gauges that end at TimeMax move with a later `--tmax`).
#[test]
fn a_restart_with_a_later_tmax_runs_on_past_the_scenes_end() {
    let dir = surfzone_tests::scratch("ckpt-extend");
    let scene = dir.join("flume.xml");
    std::fs::write(
        &scene,
        flume(2).replace("TimeMax\" value=\"0.4", "TimeMax\" value=\"0.2"),
    )
    .expect("scene");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let mut longer = options(&scene, &a, 2, 0.1);
    longer.tmax = Some(0.4);
    let full = run(&longer).expect("run to 0.4 s");
    run(&options(&scene, &b, 2, 0.1)).expect("run to the scene's end");
    let mut on = options(&scene, &b, 2, 0.1);
    on.tmax = Some(0.4);
    on.checkpoints.restart = Some(RestartFrom::Latest);
    let rest = run(&on).expect("restart to 0.4 s");
    assert_eq!(rest.steps, full.steps);
    assert_same_outputs(&a, &b);
    let rows = std::fs::read_to_string(b.join("GaugesSWL_eta.csv")).expect("gauge");
    let last: f64 = rows
        .lines()
        .last()
        .and_then(|l| l.split(';').next())
        .and_then(|t| t.parse().ok())
        .expect("a row");
    // Rows every 0.02 s; the one due at 0.4 s falls past the end (the last step ends after it).
    assert!(last > 0.37, "the gauge stopped at {last} s");
}
