//! The control for `box_decay`: how much height the same regular wave keeps along a piston
//! flume (no open boundary), fitted the same way.
//!
//! A piston with AWAS (first order, 2-period ramp) makes the wave (H 0.05 m, T 1.3 s, d 0.3 m
//! unless told); a damping zone takes it from 2.6 L to the wall at 3.6 L; 29 SWL gauges from
//! 0.5 L to 2.25 L past the piston's face every L/16. Over the last 3 of `--periods` periods,
//! `reflection::fit_decaying` fits an incident wave decaying from the first gauge and a
//! reflected one.
//!
//! ```text
//! cargo run --release -p surfzone-validation --example flume_decay -- [--dp 0.0167] [--periods 12]
//!     [--period 1.3] [--height 0.05] [--depth 0.3] [--physics box|flume] [--coefsound 10]
//!     [--ddt 0|1|2] [--coefh 1.2]
//! ```
//! `--physics box` (the default) is `scenes::open_box::box_with`'s: DBC bed without wall
//! viscosity, laminar ν 1e-6, Fourtakas 0.1, coefh 1.2, coefsound 10. `--physics flume` is
//! `waves_decay`'s: mDBC2 (`SlipMode 3`), Molteni 0.1, coefsound 20.

use surfzone_engine::Simulation;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::waves::{RegularWave, reflection};
use surfzone_service::scenes::{Flume, Physics, piston_flume};
use surfzone_validation::flume::base_flume;

fn main() -> Result<(), String> {
    let mut dp: f64 = 0.0167;
    let mut periods = 12.0;
    let (mut period, mut height, mut depth): (f64, f64, f64) = (1.3, 0.05, 0.3);
    let mut physics = "box".to_string();
    let mut coefsound: Option<String> = None;
    let mut ddt: Option<u8> = None;
    let mut coefh = 1.2;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--dp" => dp = value()?.parse().map_err(|e| format!("--dp: {e}"))?,
            "--periods" => periods = value()?.parse().map_err(|e| format!("--periods: {e}"))?,
            "--period" => period = value()?.parse().map_err(|e| format!("--period: {e}"))?,
            "--height" => height = value()?.parse().map_err(|e| format!("--height: {e}"))?,
            "--depth" => depth = value()?.parse().map_err(|e| format!("--depth: {e}"))?,
            "--physics" => physics = value()?,
            "--coefsound" => coefsound = Some(value()?),
            "--coefh" => coefh = value()?.parse().map_err(|e| format!("--coefh: {e}"))?,
            "--ddt" => ddt = Some(value()?.parse().map_err(|e| format!("--ddt: {e}"))?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let depth = (depth / dp).round() * dp;
    let mut p = Physics {
        coefh,
        visco_treatment: 3,
        visco: 1e-6,
        visco_bound_factor: 0.0,
        ..Physics::default()
    };
    let default_coefsound = match physics.as_str() {
        "box" => "10",
        "flume" => {
            p.boundary = 2;
            p.slip_mode = 3;
            p.density_dt = 1;
            "20"
        }
        other => return Err(format!("--physics {other}: box or flume")),
    };
    if let Some(d) = ddt {
        p.density_dt = d;
    }
    let wave = RegularWave::new(depth, period, height, 9.81);
    let l = wave.wavelength();
    let mut f = Flume {
        depth,
        gauge_dt: 0.02,
        time_max: periods * period,
        time_out: periods * period / 4.0,
        ..base_flume(dp, height, period)
    };
    let face = f.piston_face();
    f.length = ((face + 3.6 * l) / dp).ceil() * dp;
    f.damping = Some((face + 2.6 * l, f.length));
    // Each gauge on a lattice column's midpoint, as the box's are.
    let xs: Vec<f64> = (0..29)
        .map(|i| face + ((0.5 + i as f64 / 16.0) * l / dp).round() * dp)
        .collect();
    f.gauges_x = xs.clone();
    let mut xml = piston_flume(&f, &p);
    let c = coefsound.as_deref().unwrap_or(default_coefsound);
    xml = xml.replace(r#"<coefsound value="20" />"#, &format!(r#"<coefsound value="{c}" />"#));
    let scene = surfzone_engine::Scene::from_xml(&xml, "flume_decay.xml").map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(&scene)?;
    let swl = f.swl();
    let t0 = (periods - 3.0) * period;
    let dt = period / 50.0;
    let mut records = vec![Vec::new(); scene.gauges.len()];
    let wall = std::time::Instant::now();
    while records[0].len() < 150 {
        sim.step().map_err(|e| e.to_string())?;
        if sim.time() >= t0 + records[0].len() as f64 * dt {
            for (k, v) in sim.measure(&scene.gauges).into_iter().enumerate() {
                if let GaugeValue::Swl(q) = v {
                    records[k].push(q.z - swl);
                }
            }
        }
    }
    let rel: Vec<f64> = xs.iter().map(|x| x - xs[0]).collect();
    for (x, r) in rel.iter().zip(&records) {
        let h = reflection::component_height(r, dt, wave.omega);
        println!("x/L {:.3} fundamental H {h:.4} m", x / l);
    }
    let fit = reflection::fit_decaying(&rel, &records, dt, wave.omega, wave.k)?;
    println!(
        "physics {physics}, coefsound {c}, DensityDT {}, coefh {coefh}",
        p.density_dt
    );
    println!(
        "dp {dp} m (H/dp {:.1}), {} particles, {} steps, {:.0} s wall, {} excluded",
        height / dp,
        sim.particles().len(),
        sim.steps(),
        wall.elapsed().as_secs_f64(),
        sim.excluded().len()
    );
    println!("from the first gauge: {}", fit.describe(height, l));
    Ok(())
}
