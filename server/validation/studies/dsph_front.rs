//! The dam-break front of DualSPHysics 4.2 beside surfzone's, on `surfzone validate
//! dambreak2d`'s own case and with its own instrument, so that issue 2's figure can be read
//! against the code it is asked to beat at the same resolution.
//!
//! ```text
//! cargo run --release -p surfzone-validation --example dsph_front -- --dualsphysics DIR [--full]
//!     [--threads 2] [--val2d]
//! ```
//! `--val2d` takes DualSPHysics's `CaseDambreakVal2D` settings instead (Verlet, α 0.02 with
//! `ViscoBoundFactor` 1, one layer of DBC walls, Molteni's diffusion as 4.2 has), and both
//! runs are printed against Martin & Moyce's (1952) larger column too.
//! DIR holds `GenCase4_linux64`, `DualSPHysics4.2CPU_linux64` and `PartVTK4_linux64` (from the
//! DualSPHysics/DualSPHysics repository, commit cc3956a, `bin/linux`; never committed here).
//! The validation's scene (dp 0.02, or 0.01 with `--full`) runs with Molteni's density
//! diffusion 0.1 and DBC walls on both codes, as DualSPHysics 4.2 has no other diffusion
//! (`DeltaSPH`) and no mDBC, everything else as the validation (Symplectic, Wendland, coefh
//! 1.0, artificial viscosity 0.01).
//! DualSPHysics writes its fluid every 0.005 s; `PartVTK4 -savecsv` gives positions and
//! densities; the front is the validation's SWL gauge at z = 0.03 m applied to them
//! (`gauges::measure::swl_points`, `swl_from_masses`, the mass Σ W m²/ρ with the same
//! kernel). surfzone's front is its own gauge, every step.

use std::path::{Path, PathBuf};
use std::process::Command;
use surfzone_engine::Scene;
use surfzone_engine::gauges::measure::{swl_from_masses, swl_points};
use surfzone_engine::sph::kernel::{Kernel, Wendland};
use surfzone_service::dualsphysics::{gencase_and_solve, run_tool, v4_scene};
use surfzone_service::scenes::Physics;
use surfzone_validation::Mode;
use surfzone_validation::dambreak2d::{dambreak_case_at, dambreak_dp, dambreak_physics, front_errors, run_front};
use surfzone_validation::reference::{MARTIN_MOYCE_1952_A225, interpolate_within};
use surfzone_validation::report::Case;

fn main() -> Result<(), String> {
    let mut dir: Option<PathBuf> = None;
    let mut mode = Mode::Reduced;
    let mut threads = 2usize;
    let mut val2d = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--dualsphysics" => dir = Some(args.next().ok_or("--dualsphysics needs a folder")?.into()),
            "--full" => mode = Mode::Full,
            "--val2d" => val2d = true,
            "--threads" => {
                threads = args
                    .next()
                    .ok_or("--threads needs a value")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}"))?
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let dir = dir.ok_or("give --dualsphysics DIR (DualSPHysics 4.2's bin/linux)")?;
    for b in ["GenCase4_linux64", "DualSPHysics4.2CPU_linux64", "PartVTK4_linux64"] {
        if !dir.join(b).is_file() {
            return Err(format!(
                "{} is not there: this comparison runs only with DualSPHysics 4.2",
                dir.join(b).display()
            ));
        }
    }
    // History and measurements: `docs/validation/dambreak.md` (`main`).
    let physics = if val2d {
        // DualSPHysics's CaseDambreakVal2D's own settings: Verlet, α 0.02 with the walls'
        // viscosity (ViscoBoundFactor 1), coefh 1.0, one layer of DBC walls.
        Physics {
            step_algorithm: 1,
            visco: 0.02,
            visco_bound_factor: 1.0,
            wall_layers: Some(1),
            boundary: 1,
            slip_mode: 1,
            ..dambreak_physics()
        }
    } else {
        Physics {
            boundary: 1,
            ..dambreak_physics()
        }
    };
    let Case { xml, dp, t_end, a } = dambreak_case_at(dambreak_dp(mode), &physics);
    let v5 = xml.replace(
        r#"<parameter key="DensityDT" value="2" />"#,
        r#"<parameter key="DensityDT" value="1" />"#,
    );
    let work = std::env::temp_dir().join(format!("surfzone-dsph-front-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;

    // surfzone, every step.
    let scene = Scene::from_xml(&v5, "dambreak2d_molteni.xml").map_err(|e| e.to_string())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let ours = pool
        .install(|| run_front(&scene, t_end))
        .map_err(|e| e.to_string())?
        .series;

    // DualSPHysics 4.2 on the same case in its v4 names, its fluid written every 0.005 s.
    let def = work.join("Case_Def.xml");
    let v4 = v4_scene(&v5);
    let i = v4
        .find("<parameter key=\"TimeOut\" value=\"")
        .ok_or("the scene has no TimeOut")?;
    let j = v4[i..].find("/>").ok_or("the scene's TimeOut is not closed")? + i + 2;
    let v4 = format!("{}<parameter key=\"TimeOut\" value=\"0.005\" />{}", &v4[..i], &v4[j..]);
    std::fs::write(&def, v4).map_err(|e| e.to_string())?;
    let out = gencase_and_solve(&dir, &work, threads).map_err(|e| e.to_string())?;
    let csv = work.join("csv");
    run_tool(
        Command::new(dir.join("PartVTK4_linux64"))
            .arg("-dirin")
            .arg(&out)
            .arg("-savecsv")
            .arg(csv.join("PartFluid"))
            .arg("-onlytype:-all,+fluid")
            .arg("-vars:-all,+rhop"),
        "PartVTK4",
    )
    .map_err(|e| e.to_string())?;
    let theirs = dsph_front(&csv, dp, scene.h, scene.rho0)?;

    println!("dam break a = {a} m, dp = {dp} m, Molteni 0.1, the validation's SWL gauge at z = 0.03 m");
    println!("  T      Z_exp   surfzone        DualSPHysics 4.2");
    for (o, d) in front_errors(&ours, a).iter().zip(front_errors(&theirs, a)) {
        println!(
            "  {:.3}  {:.3}   {:.3} ({:+5.1} %)  {:.3} ({:+5.1} %)",
            o.t_nondim,
            o.z_exp,
            o.z_sph,
            100.0 * o.error,
            d.z_sph,
            100.0 * d.error
        );
    }
    println!("  against Martin & Moyce (1952), a = 2.25 in:");
    println!("  T      Z_MM    surfzone          DualSPHysics 4.2");
    for &(t, z) in MARTIN_MOYCE_1952_A225 {
        let time = t / (2.0 * 9.81 / a).sqrt();
        let (Some(o), Some(d)) = (interpolate_within(&ours, time), interpolate_within(&theirs, time)) else {
            continue;
        };
        let (o, d) = (o / a, d / a);
        println!(
            "  {t:.3}  {z:.3}   {o:.3} ({:+5.1} %)  {d:.3} ({:+5.1} %)",
            100.0 * (o - z) / z,
            100.0 * (d - z) / z
        );
    }
    let _ = std::fs::remove_dir_all(&work);
    Ok(())
}

/// The front of each `PartFluid_NNNN.csv` (PartVTK4's: a `TimeStep [s]` line and its value,
/// then a `Pos.x [m];…` header and rows), by the validation's gauge: points every dp/2 along
/// z = 0.03 m from x = −dp/2 to 4 m + dp/2, the mass Σ W m²/ρ at each, the front where it first
/// falls below 0.4 m (DualSPHysics's 2D mass limit).
fn dsph_front(csv: &Path, dp: f64, h: f64, rho0: f64) -> Result<Vec<(f64, f64)>, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(csv)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("PartFluid_") && n[10..].starts_with(|c: char| c.is_ascii_digit()))
        })
        .collect();
    files.sort();
    let k = Wendland::new(h, false);
    let m = rho0 * dp * dp;
    let z = 0.03;
    let points = swl_points(
        glam::DVec3::new(-0.5 * dp, 0.0, z),
        glam::DVec3::new(4.0 + 0.5 * dp, 0.0, z),
        0.5 * dp,
    );
    let mut series = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        let lines: Vec<&str> = text.lines().collect();
        let t_line = lines
            .iter()
            .position(|l| l.starts_with("TimeStep"))
            .ok_or(format!("{}: no TimeStep", f.display()))?;
        let t: f64 = lines[t_line + 1]
            .split(';')
            .next()
            .and_then(|v| v.trim().parse().ok())
            .ok_or(format!("{}: bad time", f.display()))?;
        let head = lines
            .iter()
            .position(|l| l.starts_with("Pos.x"))
            .ok_or(format!("{}: no header", f.display()))?;
        // Particles near the gauge's line, bucketed by x in cells of 2h.
        let mut cells: std::collections::HashMap<i64, Vec<(f64, f64, f64)>> = Default::default();
        for l in &lines[head + 1..] {
            let v: Vec<f64> = l.split(';').filter_map(|c| c.trim().parse().ok()).collect();
            if v.len() >= 4 && (v[2] - z).abs() < 2.0 * h {
                cells
                    .entry((v[0] / (2.0 * h)).floor() as i64)
                    .or_default()
                    .push((v[0], v[2], v[3]));
            }
        }
        let masses: Vec<f64> = points
            .iter()
            .map(|p| {
                let c = (p.x / (2.0 * h)).floor() as i64;
                let mut s = 0.0;
                for cc in c - 1..=c + 1 {
                    for &(x, pz, rho) in cells.get(&cc).map_or(&[][..], |v| &v[..]) {
                        let r2 = ((x - p.x).powi(2) + (pz - z).powi(2)) as f32;
                        s += k.w(r2) as f64 * m * m / rho;
                    }
                }
                s
            })
            .collect();
        series.push((t, swl_from_masses(&points, &masses, 0.4 * m).x));
    }
    if series.is_empty() {
        return Err(format!("{} holds no PartFluid_NNNN.csv", csv.display()));
    }
    Ok(series)
}
