//! The CPU backend gives bit-identical results for any thread count: interactions are
//! gather-only and every reduction is a max, so the order of work does not matter.

use surfzone_engine::particles::{Kind, Particles};
use surfzone_engine::{Scene, Simulation};

fn run(threads: usize, steps: usize, scene: &Scene) -> Particles {
    run_zones(threads, steps, scene).0
}

/// The particles after `steps` steps on `threads` threads, and the zones' counts (created,
/// removed, buffer to fluid, fluid to buffer, over all zones).
fn run_zones(threads: usize, steps: usize, scene: &Scene) -> (Particles, [u64; 4]) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = Simulation::new(scene).expect("simulation");
        for _ in 0..steps {
            sim.step().expect("step");
        }
        let counts = sim.zone_stats().iter().fold([0; 4], |c, z| {
            [
                c[0] + z.created,
                c[1] + z.removed,
                c[2] + z.to_fluid,
                c[3] + z.from_fluid,
            ]
        });
        (sim.particles().clone(), counts)
    })
}

/// Bit for bit, with the ids in the same order.
fn assert_same(a: &Particles, b: &Particles, what: &str) {
    assert_eq!(a.idp, b.idp, "{what}: order differs");
    assert!(
        a.pos
            .iter()
            .zip(&b.pos)
            .all(|(x, y)| x.to_array().map(f64::to_bits) == y.to_array().map(f64::to_bits)),
        "{what}: positions differ"
    );
    assert!(
        a.vel
            .iter()
            .zip(&b.vel)
            .all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits)),
        "{what}: velocities differ"
    );
    assert!(
        a.rho.iter().zip(&b.rho).all(|(x, y)| x.to_bits() == y.to_bits()),
        "{what}: densities differ"
    );
}

#[test]
fn one_two_and_three_threads_agree_bit_for_bit() {
    for algorithm in [1, 2] {
        let physics = surfzone_service::scenes::Physics {
            step_algorithm: algorithm,
            ..Default::default()
        };
        let xml = surfzone_service::scenes::dam_break(0.2, 0.8, 0.01, None, &physics, 1.0, 1.0, "");
        let scene = Scene::from_xml(&xml, "dam.xml").expect("scene");
        let a = run(1, 300, &scene);
        for threads in [2, 3] {
            let b = run(threads, 300, &scene);
            assert_same(&a, &b, &format!("dam break, {threads} threads"));
        }
        // The dam has actually moved, so the comparison means something.
        assert!(a.vel.iter().any(|v| v.length() > 0.1));
    }
}

/// Open boundary zones too (particles created, removed and converted, buffers imposed or
/// extrapolated from the fluid): the bundled current box, and the same with its outlet's
/// velocity and density extrapolated from the fluid at ghost nodes, over 1000 steps each.
#[test]
fn zones_agree_bit_for_bit_for_any_thread_count() {
    let current = surfzone_tests::example_scene("inout_current.xml");
    let outlet = "<imposevelocity mode=\"0\">\n                        <velocity v=\"-0.2\" comment=\"Along the inward direction (-x): outflow\" />\n                    </imposevelocity>\n                    <imposerhop mode=\"1\" />";
    assert!(current.contains(outlet));
    let extrapolated = current.replace(outlet, "<imposevelocity mode=\"2\" />\n<imposerhop mode=\"2\" />");
    for (name, xml) in [
        ("current", current.clone()),
        ("current, extrapolated outlet", extrapolated),
    ] {
        let scene = Scene::from_xml(&xml, "box.xml").expect("scene");
        let (a, counts) = run_zones(1, 1000, &scene);
        eprintln!("{name}: created, removed, to fluid, from fluid {counts:?}");
        for threads in [2, 3] {
            assert_same(&a, &run(threads, 1000, &scene), &format!("{name}, {threads} threads"));
        }
        // Particles crossed the inlet in those steps and, in the plain current, the outlet too:
        // every kind of zone event happened. The extrapolated outlet's buffer takes its state
        // from the ghost nodes every step, whether or not anything crossed it yet.
        let events = if name == "current" { &counts[..] } else { &counts[..1] };
        assert!(events.iter().all(|&c| c > 0) && counts[2] > 0, "{name}: {counts:?}");
        assert!(a.kind.contains(&Kind::Buffer), "{name}: no buffer");
    }
}
