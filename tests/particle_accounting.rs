//! Particles are never silently lost or duplicated: every initial id is either still in the run
//! or recorded as excluded with its reason, and a run past PartsOutMax stops with a clear error.

use std::collections::BTreeSet;
use surfzone_engine::{Backend, NumericalError, Scene, Simulation};

/// The small dam break with its domain cut at x = 0.5 m: the surge leaves through the cut and
/// those particles are excluded by position.
fn clipped_dam(parts_out_max: Option<f64>) -> Scene {
    clipped_at(0.5, 0.6, parts_out_max)
}

/// The small dam break run for `time_max` with its domain cut at x = `cut`.
fn clipped_at(cut: f64, time_max: f64, parts_out_max: Option<f64>) -> Scene {
    let mut xml = surfzone_tests::small_dam_break(time_max, "");
    xml = xml.replace(
        r#"<posmax x="default" y="default" z="default + 50%" />"#,
        &format!(r#"<posmax x="{cut}" y="default" z="default + 50%" />"#),
    );
    if let Some(p) = parts_out_max {
        xml = xml.replace(
            r#"<parameter key="RhopOutMin""#,
            &format!(
                r#"<parameter key="PartsOutMax" value="{p}" />
            <parameter key="RhopOutMin""#
            ),
        );
    }
    Scene::from_xml(&xml, "clipped.xml").expect("scene")
}

#[test]
fn ids_are_conserved_and_exclusions_accounted() {
    let scene = clipped_dam(None);
    let mut sim = Simulation::new(&scene).expect("simulation");
    while sim.time() < scene.params.time_max {
        sim.step().expect("step");
    }
    accounted(&mut sim, &scene, 0.5);
}

/// The same on the GPU backend, whose device records exclusions and whose host reads them after
/// each batch of up to 256 steps (and starts the device's record again from its first slot):
/// the dam cut at x = 0.25 m, over 0.1 s (1396 steps): 17 particles leave between 0.069 and
/// 0.097 s (steps 960 to 1390), across two batches or more (on lavapipe).
#[test]
fn the_gpu_accounts_for_its_exclusions_too() {
    let scene = clipped_at(0.25, 0.1, None);
    let Some(mut g) = surfzone_tests::gpu_or_skip(&scene) else {
        return;
    };
    g.advance(scene.params.time_max).expect("gpu run");
    accounted(&mut g, &scene, 0.25);
}

/// Every initial id is in the run or excluded (by position, past x = `cut`), once, and the
/// fluid mass is the rest's.
fn accounted(sim: &mut dyn Backend, scene: &Scene, cut: f64) {
    let initial: BTreeSet<u32> = scene.particles.idp.iter().copied().collect();
    assert_eq!(initial.len(), scene.particles.len(), "ids are unique at the start");
    let now: Vec<u32> = sim.particles().expect("particles").idp.clone();
    let excluded: Vec<u32> = sim.excluded().iter().map(|e| e.idp).collect();
    assert!(!excluded.is_empty(), "the cut domain must exclude part of the surge");
    assert!(
        sim.excluded()
            .iter()
            .all(|e| e.reason.as_str() == "position" && e.pos.x > cut)
    );
    let mut all: Vec<u32> = now.iter().chain(&excluded).copied().collect();
    all.sort_unstable();
    let unique: BTreeSet<u32> = all.iter().copied().collect();
    assert_eq!(
        unique.len(),
        all.len(),
        "a particle is both present and excluded, or duplicated"
    );
    assert_eq!(unique, initial, "a particle vanished without being recorded");
    let counts = sim.excluded_counts();
    assert_eq!(counts.get("position").copied(), Some(excluded.len()));
    let mass = sim.fluid_mass();
    let expected = (scene.n_fluid() - excluded.len()) as f64 * sim.constants().mass_fluid;
    assert!((mass - expected).abs() < 1e-9 * expected);
}

#[test]
fn parts_out_max_stops_the_run_with_time_and_step() {
    let scene = clipped_dam(Some(0.01));
    let mut sim = Simulation::new(&scene).expect("simulation");
    let err = loop {
        match sim.step() {
            Ok(_) if sim.time() < scene.params.time_max => continue,
            Ok(_) => panic!("the run should stop once 1 % of the fluid is excluded"),
            Err(e) => break e,
        }
    };
    match &err {
        NumericalError::TooManyExcluded {
            excluded,
            initial,
            rule,
            ..
        } => {
            assert_eq!(*rule, "PartsOutMax");
            assert!(*excluded as f64 > 0.01 * *initial as f64);
        }
        other => panic!("unexpected error {other}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("PartsOutMax") && msg.contains("t = ") && msg.contains("step"),
        "{msg}"
    );
}
