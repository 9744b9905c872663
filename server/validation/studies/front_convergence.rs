//! The dam-break front of `surfzone validate dambreak2d`'s case at several resolutions, against
//! Koshizuka & Oka (1996): how the front moves as dp falls.
//!
//! ```text
//! cargo run --release -p surfzone-validation --example front_convergence -- [--threads N]
//!     [--boundary 1|2] [--slip 1|2|3] DP...
//! ```
//! Each DP (m, for the column a = 1 m) runs the validation's own scene and gauge
//! (`validate::dambreak_case_at`) to T = 3 and prints Z and its error at each reference point.
//! `--boundary 1` gives the walls DBC (DualSPHysics's `Boundary` 1) instead of the validation's
//! mDBC (2), everything else the same; `--slip` picks mDBC's `SlipMode` (1, the validation's;
//! 2 no-slip; 3 free slip).

use surfzone_engine::Scene;
use surfzone_service::scenes::Physics;
use surfzone_validation::dambreak2d::{FrontRun, dambreak_case_at, dambreak_physics, front_errors, run_front};
use surfzone_validation::report::Case;

fn main() -> Result<(), String> {
    let mut threads = 2usize;
    let mut boundary = dambreak_physics().boundary;
    let mut slip_mode = dambreak_physics().slip_mode;
    let mut dps = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--threads" => {
                threads = args
                    .next()
                    .ok_or("--threads needs a value")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}"))?
            }
            "--boundary" => {
                boundary = match args.next().as_deref() {
                    Some("1") => 1,
                    Some("2") => 2,
                    other => return Err(format!("--boundary takes 1 (DBC) or 2 (mDBC), found {other:?}")),
                }
            }
            "--slip" => {
                slip_mode = match args.next().as_deref() {
                    Some("1") => 1,
                    Some("2") => 2,
                    Some("3") => 3,
                    other => return Err(format!("--slip takes 1, 2 or 3 (mDBC's SlipMode), found {other:?}")),
                }
            }
            dp => dps.push(dp.parse::<f64>().map_err(|e| format!("dp {dp}: {e}"))?),
        }
    }
    if dps.is_empty() {
        return Err("give one or more dp values (m), e.g. 0.02 0.01 0.005".into());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    for dp in dps {
        let physics = Physics {
            boundary,
            slip_mode,
            ..dambreak_physics()
        };
        let Case { xml, t_end, a, .. } = dambreak_case_at(dp, &physics);
        let scene = Scene::from_xml(&xml, "dambreak2d.xml").map_err(|e| e.to_string())?;
        let wall = std::time::Instant::now();
        let FrontRun { series, steps, .. } = pool.install(|| run_front(&scene, t_end)).map_err(|e| e.to_string())?;
        println!(
            "dp = {dp} m (a/dp = {:.0}), Boundary {boundary}, SlipMode {slip_mode}, {} particles, {steps} steps, {:.0} s",
            a / dp,
            scene.particles.len(),
            wall.elapsed().as_secs_f64()
        );
        println!("  T      Z_exp  Z_sph  error");
        for f in front_errors(&series, a) {
            println!(
                "  {:.3}  {:.3}  {:.3}  {:+5.1} %",
                f.t_nondim,
                f.z_exp,
                f.z_sph,
                100.0 * f.error
            );
        }
    }
    Ok(())
}
