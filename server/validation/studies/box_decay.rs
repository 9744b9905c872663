//! How much height a regular wave keeps along an SPH box, and how much its outlet reflects:
//! the harness behind `surfzone_validation::inout_box::box_xml`'s choices (coefh 1.5, the outlet's hydrostatic
//! density and its gauge 8 dp in).
//!
//! An Airy wave (Stokes 2nd order with `--theory stokes2`; H 0.05 m, T 1.3 s, d 0.3 m: kd 0.96, the coupled demo's) enters a box 2 L long
//! through an inlet (`mode="wave"`) and leaves through the absorbing outlet; 29 SWL gauges from
//! 0.02 L to 1.77 L every L/16. Over the last 3 of `--periods` periods (the first two ramp),
//! `reflection::fit_decaying` fits an incident wave decaying from the inlet and a reflected one.
//!
//! ```text
//! cargo run --release -p surfzone-validation --example box_decay -- [--dp 0.0167] [--periods 8]
//!     [--coefh 1.5] [--outlet-density hydrostatic|extrapolated|linear] [--outlet-gauge-dp 8]
//!     [--inlet wave|coupled-linear|coupled-wheeler] [--return-current] [--inlet-density-linear]
//!     [--bed dbc|mdbc2] [--coefsound 10] [--profile]
//!     [--period 1.3] [--height 0.05] [--depth 0.3] [--inlet-absorbing true|false] [--ddt 0|1|2] [--ddt-value 0.1]
//!     [--velocity] [--theory airy|stokes2] [--cfl 0.2] [--shifting MODE[:TFS]]
//!     [--inlet-gauge-dp 5]
//! ```
//! The overrides rewrite the box's XML; the defaults are the box's own. `--inlet coupled-*`
//! drives a coupled inlet (`mode="coupled"`) with the same Airy wave, ramped over 2 periods,
//! pushed every 0.05 s window as 6 samples (as the stub sends them), its velocity profile
//! linear theory held constant above the still water level, or Wheeler-stretched (the stub's).
//! `--return-current` subtracts the waves' depth-mean return flow from the coupled samples, as
//! the stub does; `--inlet-density-linear` gives a coupled inlet `<imposerhop wave="linear">`.
//! `--bed mdbc2` gives the bed `waves_irregular`'s walls: mDBC2 (`Boundary 2`, `SlipMode 3`)
//! with `NoPenetration`. `--profile` prints each gauge's fundamental and 2nd-harmonic heights (twice the
//! amplitudes of its Fourier components at the wave's frequency and twice it). `--velocity` adds a velocity
//! gauge at mid-depth under each SWL gauge and fits the horizontal velocity the same way, as the
//! height a linear wave with that velocity amplitude has: a second instrument, free of the SWL
//! gauge's mass threshold at the surface. `--shifting 3:1.5` switches on particle shifting
//! (DualSPHysics's `Shifting` 3 with `ShiftTFS` 1.5). `--inlet-gauge-dp N` puts the wave inlet's
//! absorbing gauge N dp inside the fluid (default 5).
//!
//! Besides the fit it prints the box's fluid mass at the start and the end, and the fluid's
//! Shepard sum Σ V W by depth below the surface between 0.25 L and 1.75 L at the end (below 1
//! where the particles have spread while their density has not followed: `docs/coupling.md`).

use surfzone_engine::Simulation;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::waves::{RegularWave, reflection};
use surfzone_engine::zones::{CoupledSample, VelocityMode, WaveSea, WaveZone};
use surfzone_service::scenes::open_box::{BoxEnd, BoxInlet, BoxSea, BoxSpec, box_swl, box_with};

fn main() -> Result<(), String> {
    let mut dp = 0.0167;
    let mut periods = 8.0;
    let mut coefh: Option<String> = None;
    let mut density: Option<String> = None;
    let mut gauge_dp: Option<String> = None;
    let mut inlet = "wave".to_string();
    let mut return_current = false;
    let mut inlet_linear = false;
    let mut bed = "dbc".to_string();
    let mut coefsound: Option<String> = None;
    let mut profile = false;
    let (mut period, mut height) = (1.3, 0.05);
    let mut inlet_absorbing = true;
    let mut velocity = false;
    let mut theory = "airy".to_string();
    let mut depth = 0.3;
    let mut ddt: Option<String> = None;
    let mut ddt_value: Option<String> = None;
    let mut cfl: Option<String> = None;
    let mut shifting: Option<String> = None;
    let mut inlet_gauge_dp: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--dp" => dp = value()?.parse().map_err(|e| format!("--dp: {e}"))?,
            "--periods" => periods = value()?.parse().map_err(|e| format!("--periods: {e}"))?,
            "--coefh" => coefh = Some(value()?),
            "--outlet-density" => density = Some(value()?),
            "--outlet-gauge-dp" => gauge_dp = Some(value()?),
            "--inlet" => inlet = value()?,
            "--return-current" => return_current = true,
            "--inlet-density-linear" => inlet_linear = true,
            "--bed" => bed = value()?,
            "--coefsound" => coefsound = Some(value()?),
            "--profile" => profile = true,
            "--inlet-absorbing" => inlet_absorbing = value()?.parse().map_err(|e| format!("--inlet-absorbing: {e}"))?,
            "--velocity" => velocity = true,
            "--theory" => theory = value()?,
            "--depth" => depth = value()?.parse().map_err(|e| format!("--depth: {e}"))?,
            "--ddt" => ddt = Some(value()?),
            "--ddt-value" => ddt_value = Some(value()?),
            "--cfl" => cfl = Some(value()?),
            "--shifting" => shifting = Some(value()?),
            "--inlet-gauge-dp" => inlet_gauge_dp = Some(value()?),
            "--period" => period = value()?.parse().map_err(|e| format!("--period: {e}"))?,
            "--height" => height = value()?.parse().map_err(|e| format!("--height: {e}"))?,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let wave = RegularWave::new(depth, period, height, 9.81);
    let l = wave.wavelength();
    let at: Vec<f64> = (0..29).map(|i| (0.02 + i as f64 / 16.0) * l).collect();
    let mut xml = box_with(&BoxSpec {
        dp,
        depth,
        period,
        height,
        length: 2.0 * l,
        inlet: match inlet.as_str() {
            "wave" => BoxInlet::Sea(BoxSea::Regular { height, period }),
            "coupled-linear" | "coupled-wheeler" => BoxInlet::Coupled,
            other => return Err(format!("--inlet {other}: wave, coupled-linear or coupled-wheeler")),
        },
        end: BoxEnd::Outlet,
        gauges: at.clone(),
        coefh: surfzone_validation::inout_box::BOX_COEFH,
        time_max: periods * period,
    })
    .replace(r#"theory="stokes2""#, &format!(r#"theory="{theory}""#));
    let mut rewrite = |from: &str, to: String| -> Result<(), String> {
        if !xml.contains(from) {
            return Err(format!("the box's XML has no {from}"));
        }
        xml = xml.replace(from, &to);
        Ok(())
    };
    if let Some(c) = coefh {
        let from = format!(r#"<coefh value="{}" />"#, surfzone_validation::inout_box::BOX_COEFH);
        rewrite(&from, format!(r#"<coefh value="{c}" />"#))?;
    }
    if !inlet_absorbing {
        let zs = box_swl(dp, depth);
        rewrite(&format!(r#"<absorbing swl="{zs}" depth="{depth}" />"#), String::new())?;
    }
    if let Some(g) = inlet_gauge_dp {
        if !inlet_absorbing || inlet != "wave" {
            return Err("--inlet-gauge-dp needs the wave inlet with its absorbing correction".into());
        }
        let zs = box_swl(dp, depth);
        rewrite(
            &format!(r#"<absorbing swl="{zs}" depth="{depth}" />"#),
            format!(r#"<absorbing swl="{zs}" depth="{depth}"><gaugedist valuedp="{g}" /></absorbing>"#),
        )?;
    }
    if let Some(d) = ddt {
        rewrite(
            r#"<parameter key="DensityDT" value="2" />"#,
            format!(r#"<parameter key="DensityDT" value="{d}" />"#),
        )?;
    }
    if let Some(d) = ddt_value {
        rewrite(
            r#"<parameter key="DensityDTvalue" value="0.1" />"#,
            format!(r#"<parameter key="DensityDTvalue" value="{d}" />"#),
        )?;
    }
    if let Some(c) = cfl {
        rewrite(r#"<cflnumber value="0.2" />"#, format!(r#"<cflnumber value="{c}" />"#))?;
    }
    if let Some(s) = shifting {
        // MODE or MODE:TFS (DualSPHysics's Shifting and ShiftTFS; ShiftCoef stays -2).
        let (mode, tfs) = s.split_once(':').unwrap_or((s.as_str(), "0"));
        rewrite(
            r#"<parameter key="CoefDtMin" value="0.05" />"#,
            format!(
                r#"<parameter key="CoefDtMin" value="0.05" />
            <parameter key="Shifting" value="{mode}" />
            <parameter key="ShiftTFS" value="{tfs}" />"#
            ),
        )?;
    }
    if let Some(c) = coefsound {
        rewrite(r#"<coefsound value="10" />"#, format!(r#"<coefsound value="{c}" />"#))?;
    }
    match density.as_deref() {
        None | Some("hydrostatic") => {}
        Some("extrapolated") => rewrite(
            r#"<imposerhop mode="1" />
                    <imposezsurf mode="2">"#,
            r#"<imposerhop mode="2" />
                    <imposezsurf mode="2">"#
                .into(),
        )?,
        Some("linear") => rewrite(
            r#"<imposerhop mode="1" />
                    <imposezsurf mode="2">"#,
            r#"<imposerhop mode="1" wave="linear" />
                    <imposezsurf mode="2">"#
                .into(),
        )?,
        Some(other) => return Err(format!("--outlet-density {other}: hydrostatic, extrapolated or linear")),
    }
    if inlet_linear {
        rewrite(
            r#"<imposerhop mode="1" />
                    <imposezsurf mode="coupled" />"#,
            r#"<imposerhop mode="1" wave="linear" />
                    <imposezsurf mode="coupled" />"#
                .into(),
        )?;
    }
    if let Some(g) = gauge_dp {
        rewrite(
            r#"<gaugedist valuedp="8" />"#,
            format!(r#"<gaugedist valuedp="{g}" />"#),
        )?;
    }
    match bed.as_str() {
        "dbc" => {}
        "mdbc2" => rewrite(
            r#"<parameter key="ViscoBoundFactor" value="0" />"#,
            r#"<parameter key="ViscoBoundFactor" value="0" />
            <parameter key="Boundary" value="2" />
            <parameter key="SlipMode" value="3" />
            <parameter key="NoPenetration" value="1" />"#
                .into(),
        )?,
        other => return Err(format!("--bed {other}: dbc or mdbc2")),
    }
    let z_mid = box_swl(dp, depth) - 0.5 * depth;
    if velocity {
        let gauges: String = at
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                format!(
                    r#"<velocity name="u{k}"><point x="{}" y="0" z="{z_mid}" /></velocity>
"#,
                    surfzone_service::scenes::open_box::box_gauge_x(dp, x)
                )
            })
            .collect();
        rewrite("</gauges>", format!("{gauges}</gauges>"))?;
    }
    let scene = surfzone_engine::Scene::from_xml(&xml, "box_decay.xml").map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(&scene)?;
    let mass0 = sim.fluid_mass();
    let swl = box_swl(dp, depth);
    let t0 = (periods - 3.0) * period;
    let dt = period / 50.0;
    let mut records = vec![Vec::new(); scene.gauges.len()];
    let wall = std::time::Instant::now();
    let grid = match &sim.zones().ok_or("no zones")?.defs[0].velocity {
        VelocityMode::Coupled(c) => Some((c.z.clone(), c.xi.clone(), c.eta_xi.clone(), c.swl)),
        _ => None,
    };
    // The coupled inlet's data: the zone's own Airy wave (`mode="wave"`), ramped over 2 periods.
    let zone = |swl: f64| WaveZone {
        sea: WaveSea::Regular {
            wave,
            order: 1,
            phase: 0.0,
        },
        g: wave.g,
        swl,
        ramp: 2.0 * period,
        return_current,
    };
    let wheeler = inlet == "coupled-wheeler";
    let mut window_end = 0.0;
    while records[0].len() < 150 {
        if let Some((levels, xi, eta_xi, zswl)) = &grid
            && sim.time() >= window_end - 1e-12
        {
            let start = window_end;
            window_end += 0.05;
            let samples = (0..=5)
                .map(|j| theory_sample(&zone(*zswl), start + 0.01 * j as f64, levels, xi, eta_xi, wheeler))
                .collect();
            sim.push_coupled(0, samples)?;
        }
        sim.step().map_err(|e| e.to_string())?;
        // One sample per dt from t0, each at the first step past its time.
        if sim.time() >= t0 + records[0].len() as f64 * dt {
            for (k, v) in sim.measure(&scene.gauges).into_iter().enumerate() {
                match v {
                    GaugeValue::Swl(p) => records[k].push(p.z - swl),
                    GaugeValue::Velocity(u) => records[k].push(u.x),
                    _ => {}
                }
            }
        }
    }
    let xs: Vec<f64> = at
        .iter()
        .map(|x| surfzone_service::scenes::open_box::box_gauge_x(dp, *x) + 0.5 * dp)
        .collect();
    let u_records = records.split_off(at.len());
    if profile {
        for (x, r) in xs.iter().zip(&records) {
            let h = reflection::component_height(r, dt, wave.omega);
            let h2 = reflection::component_height(r, dt, 2.0 * wave.omega);
            println!("x/L {:.3} fundamental H {h:.4} m, 2nd harmonic {h2:.4} m", x / l);
        }
    }
    let fit = reflection::fit_decaying(&xs, &records, dt, wave.omega, wave.k)?;
    let excluded = sim.excluded().len();
    println!("inlet {inlet}");
    println!(
        "dp {dp} m (H/dp {:.1}), {} particles, {} steps, {:.0} s wall, {excluded} excluded",
        height / dp,
        sim.particles().len(),
        sim.steps(),
        wall.elapsed().as_secs_f64()
    );
    println!("from the inlet: {}", fit.describe(height, l));
    let mass1 = sim.fluid_mass();
    let layers = shepard_by_depth(sim.particles(), scene.h, dp, scene.rho0 * dp * dp, (0.25 * l, 1.75 * l));
    println!(
        "Shepard sum of the fluid (0.25-1.75 L) by depth below the surface: {}",
        layers
            .iter()
            .map(|(band, s)| format!("{band} {s:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "fluid mass in the box {mass0:.2} -> {mass1:.2} kg per metre of width ({:+.2} %)",
        100.0 * (mass1 / mass0 - 1.0)
    );
    if velocity {
        // u = (ω H/2) cosh(k(z − z_bed))/sinh(kd) under a linear wave of height H (the fit
        // gives twice the amplitude, as for η).
        let to_h = (wave.k * depth).sinh() / (wave.omega * (wave.k * (z_mid - (swl - depth))).cosh());
        let fu = reflection::fit_decaying(&xs, &u_records, dt, wave.omega, wave.k)?;
        println!(
            "from u at mid-depth: incident H {:.4} m ({:+.1} %), lost per wavelength {:.1} %, Kr {:.1} %, k/k_linear {:.3}",
            fu.incident * to_h,
            100.0 * (fu.incident * to_h / height - 1.0),
            100.0 * fu.loss_over(l),
            100.0 * fu.kr(),
            fu.k_ratio
        );
    }
    Ok(())
}

/// One coupled sample of the Airy wave at time t: η at the zone's η points and (u, w) at its
/// grid across the buffer (`xi`) and its levels, from the engine's own wave zone (`mode="wave"`'s
/// kinematics and ramp), at Wheeler-stretched levels (under the local η) or at the levels
/// themselves.
fn theory_sample(wave: &WaveZone, t: f64, levels: &[f64], xi: &[f64], eta_xi: &[f64], wheeler: bool) -> CoupledSample {
    let swl = wave.swl;
    let d = match &wave.sea {
        WaveSea::Regular { wave, .. } => wave.depth,
        WaveSea::Stream { wave, .. } => wave.depth,
        WaveSea::Irregular(sea) => sea.depth,
    };
    let (u, w) = xi
        .iter()
        .flat_map(|&x| {
            let eta = wave.eta(x, t);
            levels.iter().map(move |&z| {
                let z = if wheeler {
                    swl + d * ((z - swl).min(eta) - eta) / (d + eta)
                } else {
                    z
                };
                wave.velocity(x, z.max(swl - d), t)
            })
        })
        .unzip();
    CoupledSample {
        t,
        eta: eta_xi.iter().map(|&x| wave.eta(x, t)).collect(),
        u,
        w,
    }
}

/// The mean Shepard sum Σ_j V_j W_ij (V = m/ρ, self and boundary particles included) of
/// the fluid particles between x = `span`.0 and .1, by depth below the highest fluid particle
/// within 2–4 dp in x (`mass` the particles' mass): 1 where the particles' spacing agrees with their density, below 1 where
/// they have spread while their density has not followed.
fn shepard_by_depth(
    p: &surfzone_engine::particles::Particles,
    h: f64,
    dp: f64,
    mass: f64,
    span: (f64, f64),
) -> Vec<(&'static str, f64)> {
    use std::collections::HashMap;
    use surfzone_engine::particles::Kind;
    use surfzone_engine::sph::kernel::{Kernel, Wendland};
    let kernel = Wendland::new(h, false);
    let wet: Vec<usize> = (0..p.len())
        .filter(|&i| matches!(p.kind[i], Kind::Fluid | Kind::Buffer))
        .collect();
    let cell = 2.0 * h;
    let key = |x: f64, z: f64| ((x / cell).floor() as i64, (z / cell).floor() as i64);
    let mut cells: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for i in 0..p.len() {
        cells.entry(key(p.pos[i].x, p.pos[i].z)).or_default().push(i);
    }
    let column = |x: f64| (x / (2.0 * dp)).floor() as i64;
    let mut top: HashMap<i64, f64> = HashMap::new();
    for &i in &wet {
        let t = top.entry(column(p.pos[i].x)).or_insert(f64::MIN);
        *t = t.max(p.pos[i].z);
    }
    let bands: [(&str, f64, f64); 5] = [
        ("0-1 h", 0.0, 1.0),
        ("1-2 h", 1.0, 2.0),
        ("2-4 h", 2.0, 4.0),
        ("4-8 h", 4.0, 8.0),
        ("8 h to the bed", 8.0, f64::INFINITY),
    ];
    let mut sums = vec![(0.0, 0usize); bands.len()];
    for &i in wet.iter().filter(|&&i| p.kind[i] == Kind::Fluid) {
        let (x, z) = (p.pos[i].x, p.pos[i].z);
        if x < span.0 || x > span.1 {
            continue;
        }
        let near = |c: i64| [c - 1, c, c + 1].map(|k| top.get(&k).copied().unwrap_or(f64::MIN));
        let below = (near(column(x)).into_iter().fold(f64::MIN, f64::max) - z) / h;
        let Some(b) = bands.iter().position(|&(_, lo, hi)| below >= lo && below < hi) else {
            continue;
        };
        let (cx, cz) = key(x, z);
        let mut s = 0.0;
        for dx in -1..=1 {
            for dz in -1..=1 {
                for &j in cells.get(&(cx + dx, cz + dz)).map_or(&[][..], |v| v.as_slice()) {
                    let r2 = (p.pos[i] - p.pos[j]).length_squared();
                    if r2 < 4.0 * h * h {
                        s += mass / p.rho[j] as f64 * kernel.w(r2 as f32) as f64;
                    }
                }
            }
        }
        sums[b].0 += s;
        sums[b].1 += 1;
    }
    bands
        .iter()
        .zip(&sums)
        .map(|(&(name, ..), &(s, n))| (name, if n > 0 { s / n as f64 } else { f64::NAN }))
        .collect()
}
