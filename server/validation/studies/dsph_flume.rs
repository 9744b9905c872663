//! A regular-wave piston flume on DualSPHysics's own flume settings, surfzone beside
//! DualSPHysics 4.2 on the same particles and read with the same gauges (issue 37).
//!
//! ```text
//! cargo run --release -p surfzone-validation --example dsph_flume -- [--dualsphysics DIR]
//!     [--dp 0.012] [--ddt 1|2|3] [--tmax 9] [--threads 1] [--only surfzone|dsph]
//!     [--awas-drift 0|1] [--window-end T] [--dsph-out DIR]
//! ```
//! `--awas-drift 1` adds AWAS's drift correction (coefstroke 1.8, coefperiod 1, powerfunc 3);
//! without it DualSPHysics 4.2's paddle crept back out of its domain at 6.76 s of the 9.
//! `--window-end T` ends the analysed 2.5 periods at T instead of at `--tmax`; `--dsph-out DIR`
//! reads a finished DualSPHysics run's folder instead of running it (its work folder is kept).
//! The flume: still water 0.3 m deep, a second-order piston (H 0.06 m, T 1.2 s, 2-period ramp)
//! with AWAS, a damping zone from 3.1 L past the paddle to the end wall at 4.1 L; the walls
//! one layer of DBC particles (as DualSPHysics's flume examples draw them), artificial
//! viscosity α 0.01 with `ViscoBoundFactor` 0, density diffusion 0.1 (`--ddt 1` Molteni, the
//! default, as DualSPHysics 4.2 has; `--ddt 2` Fourtakas), coefh 1.2, coefsound 20,
//! Symplectic, Wendland. SWL gauges at 0.55, 1, 1.1, 1.25 and 2 L from the paddle's face; each
//! gauge's crest-to-trough height by zero up-crossing over the last 2.5 periods, against the
//! target H; Kr by Mansard & Funke from the gauges at 1, 1.1 and 1.25 L.
//!
//! DualSPHysics 4.2 (DIR holds `GenCase4_linux64`, `DualSPHysics4.2CPU_linux64` and
//! `PartVTK4_linux64`, from DualSPHysics/DualSPHysics at commit cc3956a, `bin/linux`, as
//! `../shared/tools/peer-dsph42.sh` extracts them; never committed here) runs the same XML in
//! its v4 names, GenCase 4 making its particles; its fluid is written every 0.02 s and read
//! by the SWL rule surfzone's gauges use (the mass Σ W m²/ρ on points every dp/4, the surface
//! where it falls below 0.4 m).

use std::path::PathBuf;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::waves::{RegularWave, reflection};
use surfzone_engine::{Scene, Simulation};
use surfzone_service::dualsphysics as dsph;
use surfzone_service::scenes::{Physics, piston_flume};
use surfzone_service::signal::{resample, zero_crossing_heights};
use surfzone_validation::flume::base_flume;

const G: f64 = 9.81;
const HEIGHT: f64 = 0.06;
const PERIOD: f64 = 1.2;
const DEPTH: f64 = 0.3;
/// Gauges, in wavelengths from the paddle's face.
const AT_L: [f64; 5] = [0.55, 1.0, 1.1, 1.25, 2.0];

fn main() -> Result<(), String> {
    let (mut dir, mut dp, mut ddt, mut tmax, mut threads, mut only) =
        (None::<PathBuf>, 0.012f64, 1u8, 9.0f64, 1usize, None::<String>);
    let (mut drift, mut dsph_out, mut window_end) = (false, None::<PathBuf>, None::<f64>);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let v = args.next().ok_or(format!("{a} needs a value"))?;
        let num = || v.parse::<f64>().map_err(|_| format!("{a} {v}: not a number"));
        match a.as_str() {
            "--dualsphysics" => dir = Some(v.clone().into()),
            "--dp" => dp = num()?,
            "--ddt" => ddt = num()? as u8,
            "--tmax" => tmax = num()?,
            "--threads" => threads = num()? as usize,
            "--only" => only = Some(v.clone()),
            "--awas-drift" => drift = v == "1",
            "--dsph-out" => dsph_out = Some(v.clone().into()),
            "--window-end" => window_end = Some(num()?),
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    let p = Physics {
        density_dt: ddt,
        coefh: 1.2,
        coefsound: 20.0,
        visco: 0.01,
        visco_bound_factor: 0.0,
        wall_layers: Some(1),
        boundary: 1,
        ..Physics::default()
    };
    let mut f = base_flume(dp, HEIGHT, PERIOD);
    if drift {
        // DualSPHysics's drift correction (its format file's values): without it the paddle
        // creeps back past its room behind it over 9 s.
        f.awas_drift = Some((1.8, 1.0, 3.0));
    }
    f.depth = (DEPTH / dp).round() * dp;
    let w = RegularWave::new(f.depth, PERIOD, HEIGHT, G);
    let l = w.wavelength();
    let face = f.piston_face();
    f.length = ((face + 4.1 * l) / dp).ceil() * dp;
    f.damping = Some((face + 3.1 * l, f.length));
    // Each gauge on a lattice column's midpoint.
    f.gauges_x = AT_L.iter().map(|a| face + (a * l / dp).round() * dp).collect();
    f.gauge_dt = 0.02;
    f.time_max = tmax;
    f.time_out = 0.02;
    let xml = piston_flume(&f, &p).replace(r#"<waveorder value="1" />"#, r#"<waveorder value="2" />"#);
    let end = window_end.unwrap_or(tmax);
    let window = (end - 2.5 * PERIOD, end);
    println!(
        "flume: d {} m, H {HEIGHT} m, T {PERIOD} s, L {l:.4} m, dp {dp} m (H/dp {:.1}), DensityDT {ddt}, length {:.3} m, gauges at {:?} L",
        f.depth,
        HEIGHT / dp,
        f.length,
        AT_L
    );
    let work = std::env::temp_dir().join(format!("surfzone-dsph-flume-{}", std::process::id()));
    std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;
    std::fs::write(work.join("flume.xml"), &xml).map_err(|e| e.to_string())?;

    if only.as_deref() != Some("dsph") {
        let scene = Scene::from_xml(&xml, "dsph_flume.xml").map_err(|e| e.to_string())?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| e.to_string())?;
        let wall = std::time::Instant::now();
        let (records, sim) = pool.install(|| run_surfzone(&scene, f.gauge_dt, tmax))?;
        println!(
            "surfzone: {} particles, {} steps, {:.0} s wall, {} fluid particles excluded",
            scene.particles.len(),
            sim.0,
            wall.elapsed().as_secs_f64(),
            sim.1
        );
        report("surfzone", &records, f.swl(), window, &f.gauges_x, face, l, f.depth);
    }
    if only.as_deref() != Some("surfzone") {
        let Some(dir) = dir.filter(|d| dsph::has_dsph42(d)) else {
            println!("DualSPHysics 4.2 is not there: give --dualsphysics DIR (../shared/tools/peer-dsph42.sh)");
            return Ok(());
        };
        let wall = std::time::Instant::now();
        let out = match &dsph_out {
            Some(o) => o.clone(),
            None => dsph::solve_v4(&dir, &work, &xml, threads)?,
        };
        let csv = work.join("csv");
        dsph::fluid_csv(&dir, &out, &csv)?;
        let scene = Scene::from_xml(&xml, "dsph_flume.xml").map_err(|e| e.to_string())?;
        let records = dsph::swl_series(&csv, &f.gauges_x, dp, scene.h, scene.rho0, 2.0 * f.depth)?;
        println!(
            "DualSPHysics 4.2: {:.0} s wall (with GenCase and PartVTK), {} fluid particles excluded",
            wall.elapsed().as_secs_f64(),
            dsph::particles_out(&out).map_or("?".to_string(), |n| n.to_string())
        );
        report(
            "DualSPHysics 4.2",
            &records,
            f.swl(),
            window,
            &f.gauges_x,
            face,
            l,
            f.depth,
        );
        let _ = std::fs::remove_dir_all(work.join("csv"));
    }
    Ok(())
}

/// surfzone on the scene to `tmax`: each gauge's (t, z) every `dt`; the steps and the fluid
/// particles excluded.
/// Each gauge's (t, z) samples.
type Records = Vec<Vec<(f64, f64)>>;

fn run_surfzone(scene: &Scene, dt: f64, tmax: f64) -> Result<(Records, (u64, usize)), String> {
    let mut sim = Simulation::new(scene)?;
    let mut records = vec![Vec::new(); scene.gauges.len()];
    let mut next = 0.0;
    while sim.time() < tmax {
        sim.step().map_err(|e| e.to_string())?;
        if sim.time() >= next {
            next += dt;
            for (k, v) in sim.measure(&scene.gauges).into_iter().enumerate() {
                if let GaugeValue::Swl(q) = v {
                    records[k].push((sim.time(), q.z));
                }
            }
        }
    }
    Ok((records, (sim.steps(), sim.excluded().len())))
}

/// Each gauge's crest-to-trough height in the window against the target (its surface z read
/// from `swl`), and Kr.
#[allow(clippy::too_many_arguments)] // one report line: the records and where they were taken
fn report(
    who: &str,
    records: &[Vec<(f64, f64)>],
    swl: f64,
    window: (f64, f64),
    xs: &[f64],
    face: f64,
    l: f64,
    depth: f64,
) {
    let rec: Vec<Vec<(f64, f64)>> = records
        .iter()
        .map(|r| r.iter().map(|&(t, z)| (t, z - swl)).collect())
        .collect();
    print!("{who}: H crest to trough, last 2.5 periods:");
    for (hh, x) in zero_crossing_heights(&rec, window).iter().zip(xs) {
        print!("  {:.2} L {:+.1} %", (x - face) / l, 100.0 * (hh / HEIGHT - 1.0));
    }
    let n = 120;
    let dt = (window.1 - window.0) / n as f64;
    let eta = resample(&rec[1..4], window, n);
    match reflection::separate(&xs[1..4], &eta, dt, depth, G, (Some(0.5 / PERIOD), Some(1.5 / PERIOD))) {
        Ok(r) => println!("  Kr {:.1} %", 100.0 * r.kr()),
        Err(e) => println!("  Kr: {e}"),
    }
}
