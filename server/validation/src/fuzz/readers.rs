//! The reader targets: mutated scenes (`scene`) and mutated data files beside their scenes
//! (`series`).

use super::mutate::Mutator;
use super::{Failures, Tally, explained, guarded_apart, last_panic};
use crate::report::Mode;
use surfzone_engine::Scene;
use surfzone_service::error::CliError;

/// The lattice the fuzzed reader may allocate (its particle bound).
const MAX_NODES: usize = 2_000_000;

/// A seed: a scene and the data files beside it.
struct Seed {
    name: String,
    xml: String,
    files: Vec<(String, String)>,
}

fn read(xml: &str, files: &[(String, String)]) -> Result<Scene, surfzone_engine::SceneError> {
    let resolve = |name: &str| -> Result<Vec<u8>, String> {
        files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| c.as_bytes().to_vec())
            .ok_or_else(|| format!("no data file {name}"))
    };
    Scene::from_xml_bounded(xml, "fuzz.xml", &resolve, MAX_NODES)
}

/// The seeds that read as they are, within `max_s` each (cheap enough to mutate by the
/// thousand).
fn usable(all: Vec<Seed>, max_s: f64) -> Vec<Seed> {
    all.into_iter()
        .filter(|s| {
            let t = std::time::Instant::now();
            read(&s.xml, &s.files).is_ok() && t.elapsed().as_secs_f64() < max_s
        })
        .collect()
}

fn scene_seeds() -> Vec<Seed> {
    let mut v: Vec<Seed> = crate::ALL
        .iter()
        .map(|val| Seed {
            name: val.name.to_string(),
            xml: (val.scene)(Mode::Reduced),
            files: crate::data_files(val.name, Mode::Reduced),
        })
        .collect();
    v.push(Seed {
        name: "dam_break".into(),
        xml: surfzone_service::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), 0.1, 0.05, ""),
        files: vec![],
    });
    v
}

/// Reads one mutated input and tallies the outcome.
fn one(t: &mut Tally, failures: &mut Failures, target: &str, xml: &str, files: &[(String, String)]) {
    let slow_before = t.slow;
    let (x, f) = (xml.to_string(), files.to_vec());
    match guarded_apart(t, move || read(&x, &f)) {
        Some(Ok(scene)) => {
            t.accepted += 1;
            if scene.particles.len() > MAX_NODES {
                t.over_bound += 1;
                failures.keep(target, "a scene over its particle bound", xml);
            }
        }
        Some(Err(e)) => {
            t.refused += 1;
            // A SceneError must name its place (a line) and say its rule.
            if !explained(&e.message) || e.line == 0 {
                t.unexplained += 1;
                failures.keep(target, &format!("a refusal without a reason: {e}"), xml);
            }
        }
        None => failures.keep(target, &format!("panic or hang: {}", last_panic()), xml),
    }
    if t.slowest_s > super::SLOW_S && t.slow > slow_before {
        failures.keep(target, "slow", xml);
    }
}

pub fn scene_target(cases: usize, seed: u64, failures: &mut Failures) -> Result<Tally, CliError> {
    let seeds = usable(scene_seeds(), 0.05);
    surfzone_service::outln!(
        "fuzz: scene seeds {}",
        seeds.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")
    );
    if seeds.is_empty() {
        return Err(CliError::Other("fuzz: no scene seed reads".into()));
    }
    let mut m = Mutator::new(seed);
    let mut t = Tally::default();
    for k in 0..cases {
        let s = &seeds[k % seeds.len()];
        let xml = m.mutate(&s.xml);
        one(&mut t, failures, &format!("scene-{}", s.name), &xml, &s.files);
    }
    Ok(t)
}

/// Scenes that read a data file, each with the file's name: the layered piston's series, an
/// inlet's velocity series, a moving body's motion file.
fn series_seeds() -> Vec<(Seed, String)> {
    let mut v = Vec::new();
    let (xml, csv) = crate::mlpiston::small_case();
    v.push((
        Seed {
            name: "mlpiston".into(),
            xml,
            files: vec![(crate::mlpiston::VELOCITY_FILE.to_string(), csv)],
        },
        crate::mlpiston::VELOCITY_FILE.to_string(),
    ));
    let coupled = surfzone_service::scenes::open_box::small_coupled_box(0.025, 1.0, 10.0);
    if let (Some(a), Some(b)) = (
        coupled.find("<imposevelocity mode=\"coupled\">"),
        coupled.find("<imposezsurf mode=\"coupled\" />"),
    ) {
        let b = b + "<imposezsurf mode=\"coupled\" />".len();
        let xml = format!(
            "{}<imposevelocity mode=\"1\">\n<velocityfile file=\"inlet_u.csv\" />\n</imposevelocity>\n<imposerhop mode=\"0\" />\n<imposezsurf mode=\"0\" />{}",
            &coupled[..a],
            &coupled[b..]
        );
        let series: String = (0..200)
            .map(|i| format!("{:.3};{:.5}\n", i as f64 * 0.05, 0.05 * (i as f64 * 0.3).sin()))
            .collect();
        v.push((
            Seed {
                name: "inlet".into(),
                xml,
                files: vec![("inlet_u.csv".into(), format!("time;v\n{series}"))],
            },
            "inlet_u.csv".into(),
        ));
    }
    v
}

pub fn series_target(cases: usize, seed: u64, failures: &mut Failures) -> Result<Tally, CliError> {
    let seeds: Vec<(Seed, String)> = series_seeds()
        .into_iter()
        .filter(|(s, _)| read(&s.xml, &s.files).is_ok())
        .collect();
    if seeds.is_empty() {
        return Err(CliError::Other("fuzz: no series seed reads".into()));
    }
    let mut m = Mutator::new(seed);
    let mut t = Tally::default();
    for k in 0..cases {
        let (s, file) = &seeds[k % seeds.len()];
        let files: Vec<(String, String)> = s
            .files
            .iter()
            .map(|(n, c)| (n.clone(), if n == file { m.mutate(c) } else { c.clone() }))
            .collect();
        let before = t.unexplained + t.panics + t.slow + t.over_bound;
        one(&mut t, failures, &format!("series-{}", s.name), &s.xml, &files);
        if t.unexplained + t.panics + t.slow + t.over_bound > before {
            let text = files
                .iter()
                .find(|(n, _)| n == file)
                .map(|(_, c)| c.as_str())
                .unwrap_or("");
            failures.keep(
                &format!("series-{}-file", s.name),
                "the data file of the case above",
                text,
            );
        }
    }
    Ok(t)
}
