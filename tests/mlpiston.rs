//! Multi-layer pistons (`<special><mlayerpistons>`): read from the scene and its velocity files
//! as DualSPHysics's `_FmtXML_MLPistons.xml` and pydsphtools write them, each particle of the
//! piston moved as `mlpiston::MlPiston::motion_of` says; bad input refused with its place.

use surfzone_engine::wavemakers::mlpiston::MlPiston;
use surfzone_engine::{Scene, Simulation};
use surfzone_service::scenes::{Flume, Physics, piston_flume};

/// A small piston flume whose `<piston>` wavemaker is replaced by `special` (inside `<special>`).
fn flume(special: &str) -> String {
    let f = Flume {
        depth: 0.1,
        length: 0.8,
        dp: 0.02,
        wave_height: 0.02,
        wave_period: 1.0,
        ramp_periods: 0.0,
        awas: false,
        awas_drift: None,
        damping: None,
        gauges_x: Vec::new(),
        jonswap: None,
        flap: false,
        gauge_dt: 0.1,
        time_max: 1.0,
        time_out: 1.0,
    };
    let xml = piston_flume(&f, &Physics::default());
    let (i, j) = (
        xml.find("<piston>").unwrap(),
        xml.find("</piston>").unwrap() + "</piston>".len(),
    );
    let xml = format!("{}{}", &xml[..i], &xml[j..]);
    xml.replacen("<special>", &format!("<special>{special}"), 1)
}

const PISTON1D: &str = r#"
            <mlayerpistons>
                <piston1d>
                    <mkbound value="1" />
                    <filevelx value="velx.csv" />
                    <incz value="0.01" />
                    <timedataini value="0.5" />
                    <smooth value="1" />
                </piston1d>
            </mlayerpistons>"#;

/// Three layers whose velocities grow in time, faster higher up.
const VELX: &str = "px:;0.1;py:;0\ntime;pz_0;pz_1;pz_2;vel_0;vel_1;vel_2\n\
0;0.01;0.05;0.09;0;0;0\n\
1;0.01;0.05;0.09;0.01;0.02;0.03\n\
2;0.01;0.05;0.09;0.02;0.04;0.06\n";

fn read(xml: &str, csv: &str) -> Result<Scene, String> {
    let files = |name: &str| -> Result<Vec<u8>, String> {
        if name == "velx.csv" {
            Ok(csv.as_bytes().to_vec())
        } else {
            Err(format!("no file {name}"))
        }
    };
    Scene::from_xml_with_files(xml, "flume.xml", &files).map_err(|e| e.to_string())
}

/// After 40 steps every particle of the piston stands at its rest x plus the piston's
/// displacement for its id and moves with its velocity; the piston's layers move apart (its
/// top faster than its foot); nothing else of the boundary moves.
#[test]
fn the_piston_moves_each_particle_by_its_layer() {
    let scene = read(&flume(PISTON1D), VELX).expect("scene");
    assert_eq!(scene.ml_pistons.len(), 1);
    let mk = scene.mk_of_mkbound(1).unwrap();
    let piston = MlPiston::new(
        &scene.ml_pistons[0],
        mk,
        &(0..scene.particles.len())
            .filter(|&i| scene.particles.mk[i] == mk)
            .map(|i| (scene.particles.idp[i], scene.particles.pos[i]))
            .collect::<Vec<_>>(),
        scene.dp,
    );
    let rest: std::collections::HashMap<u32, glam::DVec3> = (0..scene.particles.len())
        .map(|i| (scene.particles.idp[i], scene.particles.pos[i]))
        .collect();
    let mut sim = Simulation::new(&scene).expect("cpu");
    for _ in 0..40 {
        sim.step().expect("step");
    }
    let t = sim.time();
    let p = sim.particles();
    let (mut moved, mut low, mut high) = (0, f64::MAX, f64::MIN);
    for i in 0..p.len() {
        let x0 = rest[&p.idp[i]];
        if p.mk[i] == mk {
            let (dx, u) = piston.motion_of(p.idp[i], t).expect("a piston particle");
            assert!((p.pos[i].x - (x0.x + dx)).abs() < 1e-12, "x off for id {}", p.idp[i]);
            assert!((p.vel[i].x as f64 - u).abs() < 1e-6 && p.vel[i].z == 0.0);
            assert_eq!((p.pos[i].y, p.pos[i].z), (x0.y, x0.z));
            moved += 1;
            low = low.min(dx);
            high = high.max(dx);
        } else if !p.kind[i].is_fluid() {
            assert_eq!(p.pos[i], x0, "a fixed boundary particle moved");
        }
    }
    assert!(moved > 10 && high > low && low > 0.0, "{moved} {low} {high}");
}

/// Refused with the place named: a piston whose mk has no `<motion>`, a velocity file with a
/// short row, times that do not increase, AWAS on the piston, an unknown piston kind.
#[test]
fn bad_multilayer_pistons_are_errors() {
    let e = read(
        &flume(PISTON1D).replace("<objreal ref=\"1\">", "<objreal ref=\"0\">"),
        VELX,
    )
    .unwrap_err();
    assert!(e.contains("mkbound 1") && e.contains("<motion>"), "{e}");
    let e = read(
        &flume(PISTON1D),
        &VELX.replace("1;0.01;0.05;0.09;0.01;0.02;0.03", "1;0.01;0.05"),
    )
    .unwrap_err();
    assert!(e.contains("velx.csv") && e.contains("line 4"), "{e}");
    let e = read(&flume(PISTON1D), &VELX.replace("\n2;", "\n0.5;")).unwrap_err();
    assert!(e.contains("times must increase"), "{e}");
    let awas = PISTON1D.replace("<smooth value=\"1\" />", "<smooth value=\"1\" /><awas_zsurf />");
    let e = read(&flume(&awas), VELX).unwrap_err();
    assert!(e.contains("awas_zsurf") && e.contains("not implemented"), "{e}");
    let e = read(&flume(&PISTON1D.replace("piston1d>", "piston3d>")), VELX).unwrap_err();
    assert!(e.contains("piston3d"), "{e}");
    let e = read(&flume(PISTON1D), "time;pz_0\n").unwrap_err();
    assert!(e.contains("header"), "{e}");
}

/// The GPU backend says it does not run them (rather than running without them).
#[test]
fn the_gpu_refuses_multilayer_pistons() {
    let scene = read(&flume(PISTON1D), VELX).expect("scene");
    match surfzone_gpu::GpuSimulation::new(&scene, None) {
        Ok(_) => panic!("the GPU ran a multi-layer piston"),
        Err(e) => assert!(e.to_string().contains("multi-layer piston"), "{e}"),
    }
}
