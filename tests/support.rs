//! Helpers shared by the integration tests.

use std::path::PathBuf;

/// A fresh, empty folder under the system's temporary directory for one test's files.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("surfzone-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// The text of a bundled example scene, `examples/scenes/<name>`.
pub fn example_scene(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A small 2D dam break (column 0.2 m × 0.4 m, tank 0.8 m) at dp = 0.01: about 1100 particles.
pub fn small_dam_break(time_max: f64, gauges: &str) -> String {
    surfzone_service::scenes::dam_break(
        0.2,
        0.8,
        0.01,
        None,
        &surfzone_service::scenes::Physics::default(),
        time_max,
        time_max / 4.0,
        gauges,
    )
}

/// The GPU backend for `scene`, or None (with the reason printed) where this machine has no
/// adapter — except where SURFZONE_REQUIRE_GPU is set (CI), where a missing adapter fails.
pub fn gpu_or_skip(scene: &surfzone_engine::Scene) -> Option<surfzone_gpu::GpuSimulation> {
    gpu_with_room_or_skip(scene, None)
}

/// As [`gpu_or_skip`], with the arrays' room before they first grow
/// (`GpuSimulation::with_room`).
pub fn gpu_with_room_or_skip(scene: &surfzone_engine::Scene, room: Option<u32>) -> Option<surfzone_gpu::GpuSimulation> {
    match surfzone_gpu::GpuSimulation::with_room(scene, None, room) {
        Ok(g) => Some(g),
        Err(surfzone_gpu::GpuError::NoAdapter(m)) if std::env::var_os("SURFZONE_REQUIRE_GPU").is_none() => {
            eprintln!("skipping the GPU test: {m}");
            None
        }
        Err(e) => panic!("GPU backend: {e}"),
    }
}

/// The largest differences between the CPU and the GPU backends after `steps` steps of `scene`,
/// particle by particle (matched by id): (velocity, the largest CPU speed component, position),
/// or None where there is no GPU (as [`gpu_or_skip`]).
pub fn cpu_gpu_difference(scene: &surfzone_engine::Scene, steps: usize) -> Option<(f64, f64, f64)> {
    use surfzone_engine::Backend;
    let mut g = gpu_or_skip(scene)?;
    let mut c = surfzone_engine::Simulation::new(scene).expect("cpu");
    for _ in 0..steps {
        c.step().expect("cpu step");
        g.advance(0.0).expect("gpu step");
    }
    assert_eq!(Backend::steps(&c), g.steps());
    let (pc, pg) = (c.particles().clone(), g.particles().expect("download").clone());
    let ig: std::collections::HashMap<u32, usize> = pg.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let (mut dv, mut vmax, mut dx) = (0f64, 0f64, 0f64);
    for i in 0..pc.len() {
        let j = ig[&pc.idp[i]];
        dv = dv.max((pc.vel[i] - pg.vel[j]).abs().max_element() as f64);
        vmax = vmax.max(pc.vel[i].abs().max_element() as f64);
        dx = dx.max((pc.pos[i] - pg.pos[j]).abs().max_element());
    }
    Some((dv, vmax, dx))
}
