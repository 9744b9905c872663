//! A standing wave in a closed tank: how fast the fluid alone takes a wave's energy, apart from
//! paddles and absorbers (issue 37).
//!
//! The tank (DBC walls of one particle layer, DualSPHysics's flume settings unless told: α 0.01,
//! `ViscoBoundFactor` 0, Molteni's diffusion 0.1, coefh 1.2, coefsound 20, Symplectic,
//! Wendland) holds still water d deep over an effective length ℓ between the walls' faces
//! (dp/2 inside the wall particles). The first sloshing mode, k = π/ℓ, ω² = g k tanh(k d),
//! starts from a flat surface with the linear potential-flow velocities of the moment η passes
//! through zero:
//!
//!   u = −a ω cosh(k z′)/sinh(k d) sin(k x′),   w = a ω sinh(k z′)/sinh(k d) cos(k x′),
//!
//! (x′, z′ from the left wall's and the bed's faces), so that η = a e^(−γt) cos(k x′) sin(ω t).
//! A viscous fluid with a free-slip bed takes the energy of a linear wave at the rate
//! 2μ∫S:S dV = 2ρν k² g a² per unit area (Lamb 1932, §348–349), from E = ρ g a²/2, so
//! a ∝ exp(−2 ν k² t) at any depth. The surface of the first mode is read from SWL gauges at
//! ℓ/6 and 5ℓ/6, where the third mode's cos(3kx′) vanishes and the even modes cancel in
//! (η(ℓ/6) − η(5ℓ/6)) / (2 cos(π/6)); γ is fitted to the log of the half-period peaks of that
//! series (after the first period), and compared with 2 ν_eff k² for ν_eff of the artificial
//! viscosity: ν_eff = α h c0 / 16 in 2D for DualSPHysics's form, which acts on approaching pairs
//! only (Monaghan's α h c0 / 8 without that switch; derived in `docs/validation/wave_decay.md`).
//!
//! ```text
//! cargo run --release -p surfzone-validation --example standing_wave -- [--dp 0.012] [--length 0.5]
//!     [--depth 0.3] [--amplitude 0.015] [--periods 10] [--visco 0.01] [--laminar NU]
//!     [--ddt 0|1|2|3] [--coefh 1.2] [--coefsound 20] [--layers 1] [--vbf 0] [--boundary 1|2]
//!     [--slip 1|2|3] [--start velocity|paddle] [--cycles 3] [--stroke 0.003]
//!     [--dualsphysics DIR]
//! ```
//! `--start paddle` starts the wave instead with a piston at the left wall moved
//! x = A sin(ωt) (`--stroke` A) for `--cycles` periods of the first mode and then held: a start
//! DualSPHysics 4.2 can run from the same XML, which `--dualsphysics DIR` then does beside
//! surfzone (`surfzone_service::dualsphysics`), the fit starting a period after the piston stops.
//! `--laminar NU` replaces the artificial viscosity by Lo & Shao's laminar term with ν = NU (a
//! check of the instrument: its decay is 2 NU k²). Set `RAYON_NUM_THREADS` for the threads.

use std::path::PathBuf;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::{Scene, Simulation};
use surfzone_service::dualsphysics as dsph;
use surfzone_service::scenes::{Physics, piston_flume, still_tank};
use surfzone_validation::flume::base_flume;

fn main() -> Result<(), String> {
    let (mut dp, mut ell, mut depth, mut a, mut periods) = (0.012f64, 0.5f64, 0.3f64, 0.015f64, 10.0f64);
    let (mut start, mut cycles, mut stroke, mut dir) = ("velocity".to_string(), 3.0f64, 0.003f64, None::<PathBuf>);
    let mut p = Physics {
        coefh: 1.2,
        coefsound: 20.0,
        density_dt: 1,
        visco: 0.01,
        visco_bound_factor: 0.0,
        wall_layers: Some(1),
        ..Physics::default()
    };
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let v = args.next().ok_or(format!("{flag} needs a value"))?;
        let num = || v.parse::<f64>().map_err(|_| format!("{flag} {v}: not a number"));
        match flag.as_str() {
            "--dp" => dp = num()?,
            "--length" => ell = num()?,
            "--depth" => depth = num()?,
            "--amplitude" => a = num()?,
            "--periods" => periods = num()?,
            "--start" => start = v.clone(),
            "--cycles" => cycles = num()?,
            "--stroke" => stroke = num()?,
            "--dualsphysics" => dir = Some(v.clone().into()),
            "--visco" => p.visco = num()?,
            "--laminar" => {
                p.visco_treatment = 3;
                p.visco = num()?;
            }
            "--ddt" => p.density_dt = num()? as u8,
            "--coefh" => p.coefh = num()?,
            "--coefsound" => p.coefsound = num()?,
            "--layers" => p.wall_layers = Some(num()? as u32),
            "--vbf" => p.visco_bound_factor = num()?,
            "--boundary" => p.boundary = num()? as u8,
            "--slip" => p.slip_mode = num()? as u8,
            _ => return Err(format!("unknown argument {flag}")),
        }
    }
    let depth = (depth / dp).round() * dp;
    let tank = match start.as_str() {
        "velocity" => velocity_start(dp, ell, depth, &p)?,
        "paddle" => paddle_start(dp, ell, depth, &p, cycles, stroke)?,
        other => return Err(format!("--start {other}: velocity or paddle")),
    };
    let mut scene = Scene::from_xml(&tank.xml, "standing_wave.xml").map_err(|e| e.to_string())?;
    let g = scene.gravity.length();
    let k = std::f64::consts::PI / tank.ell;
    let d = tank.depth;
    let omega = (g * k * (k * d).tanh()).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    if start == "velocity" {
        for i in 0..scene.particles.len() {
            if !scene.particles.kind[i].is_fluid() {
                continue;
            }
            let x = scene.particles.pos[i];
            let (xp, zp) = (x.x - tank.x0, x.z - 0.5 * dp);
            let s = a * omega / (k * d).sinh();
            scene.particles.vel[i] = glam::Vec3::new(
                (-s * (k * zp).cosh() * (k * xp).sin()) as f32,
                0.0,
                (s * (k * zp).sinh() * (k * xp).cos()) as f32,
            );
        }
    }
    let (h, c0) = (scene.h, scene.c0);
    let nu = if p.visco_treatment == 3 {
        p.visco
    } else {
        p.visco * h * c0 / 16.0
    };
    println!(
        "start {start}: dp {dp} m, h {h:.5} m, c0 {c0:.3} m/s, length {:.4} m, depth {d:.4} m, kd {:.3}, T {period:.4} s",
        tank.ell,
        k * d
    );
    // The first period after the start (or after the paddle stops) holds its transient.
    let fit_from = tank.forced_periods * period + period;
    let t_end = (periods + tank.forced_periods) * period;
    let sample = period / 200.0;
    let mut sim = Simulation::new(&scene)?;
    let mass0 = sim.fluid_mass();
    let wall = std::time::Instant::now();
    let mut records = vec![Vec::new(); 2];
    while sim.time() < t_end {
        sim.step().map_err(|e| e.to_string())?;
        if sim.time() < records[0].len() as f64 * sample {
            continue;
        }
        for (r, v) in records.iter_mut().zip(sim.measure(&scene.gauges)) {
            if let GaugeValue::Swl(q) = v {
                r.push((sim.time(), q.z));
            }
        }
    }
    println!(
        "surfzone: {} fluid particles, {} steps, {:.0} s wall, {} excluded, mass {:+.3e}",
        scene.n_fluid(),
        sim.steps(),
        wall.elapsed().as_secs_f64(),
        sim.excluded().len(),
        sim.fluid_mass() / mass0 - 1.0
    );
    for e in sim.excluded().iter().take(4) {
        println!(
            "  excluded idp {} at t {:.3} s ({:?}): x {:.4} z {:.4} m, v ({:.3}, {:.3}) m/s, rho {:.1}",
            e.idp, e.time, e.reason, e.pos.x, e.pos.z, e.vel.x, e.vel.z, e.rho
        );
    }
    let theory = 2.0 * nu * k * k;
    decay("surfzone", &records, period, fit_from, theory, p.visco * h * c0, k);
    if let Some(dir) = dir {
        if !dsph::has_dsph42(&dir) {
            println!("DualSPHysics 4.2 is not in {}: skipped", dir.display());
            return Ok(());
        }
        let work = std::env::temp_dir().join(format!("surfzone-standing-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&work);
        let v5 = set_param(&tank.xml, "TimeMax", t_end + 0.01);
        let v5 = set_param(&v5, "TimeOut", 0.01);
        let wall = std::time::Instant::now();
        let out = dsph::solve_v4(&dir, &work, &v5, 1)?;
        let csv = work.join("csv");
        dsph::fluid_csv(&dir, &out, &csv)?;
        let records = dsph::swl_series(&csv, &tank.gauges, dp, h, scene.rho0, 2.0 * d)?;
        println!(
            "DualSPHysics 4.2: {:.0} s wall (with GenCase and PartVTK), {} fluid particles excluded",
            wall.elapsed().as_secs_f64(),
            dsph::particles_out(&out).map_or("?".to_string(), |n| n.to_string())
        );
        decay(
            "DualSPHysics 4.2",
            &records,
            period,
            fit_from,
            theory,
            p.visco * h * c0,
            k,
        );
        let _ = std::fs::remove_dir_all(&work);
    }
    Ok(())
}

/// A tank built for the test: its XML, the effective length and depth, the x of the left
/// face, the gauges' x and how many periods a paddle forces it first.
struct Tank {
    xml: String,
    ell: f64,
    depth: f64,
    x0: f64,
    gauges: Vec<f64>,
    forced_periods: f64,
}

/// The gauges' XML: vertical SWL gauges at `xs`.
fn gauges_xml(xs: &[f64], dp: f64, depth: f64) -> String {
    xs.iter()
        .enumerate()
        .map(|(i, x)| {
            format!(
                r#"                <swl name="s{i}">
                    <computedt value="0.001" />
                    <pointdp coefdp="0.25" />
                    <point0 x="{x}" y="0" z="{z0}" />
                    <point2 x="{x}" y="0" z="{z2}" />
                </swl>
"#,
                z0 = 0.5 * dp,
                z2 = 2.0 * depth,
            )
        })
        .collect()
}

/// The gauges at ℓ/6 and 5ℓ/6 from the left face `x0`.
fn gauge_xs(x0: f64, ell: f64) -> Vec<f64> {
    vec![x0 + ell / 6.0, x0 + 5.0 * ell / 6.0]
}

/// The still tank whose fluid the velocity start sets moving: walls' faces dp/2 inside the
/// wall particles, so the particle length is ℓ + dp; the water's lattice reaches depth − dp/2.
fn velocity_start(dp: f64, ell: f64, depth: f64, p: &Physics) -> Result<Tank, String> {
    let length = ((ell + dp) / dp).round() * dp;
    let ell = length - dp;
    let tank = still_tank(depth - 0.5 * dp, length, dp, None, p, 1e9, 1e9);
    let scene = Scene::from_xml(&tank, "standing_wave.xml").map_err(|e| e.to_string())?;
    let d = top_of_fluid(&scene) + 0.5 * dp - 0.5 * dp;
    let gauges = gauge_xs(0.5 * dp, ell);
    let xml = tank.replace(
        "    <execution>\n",
        &format!(
            "    <execution>\n        <special>\n            <gauges>\n{}            </gauges>\n        </special>\n",
            gauges_xml(&gauges, dp, d)
        ),
    );
    Ok(Tank {
        xml,
        ell,
        depth: d,
        x0: 0.5 * dp,
        gauges,
        forced_periods: 0.0,
    })
}

/// A piston flume closed at both ends whose piston moves x = A sin(ωt) for `cycles` periods of
/// the tank's first mode, then stops: the same XML runs in DualSPHysics 4.2.
fn paddle_start(dp: f64, ell: f64, depth: f64, p: &Physics, cycles: f64, stroke: f64) -> Result<Tank, String> {
    let mut f = base_flume(dp, 0.002, 1.0);
    f.depth = depth;
    f.awas = false;
    let face = f.piston_face();
    f.length = ((face + ell) / dp).round() * dp;
    f.time_max = 1e9;
    f.time_out = 1e9;
    let probe = Scene::from_xml(&piston_flume(&f, p), "standing_wave.xml").map_err(|e| e.to_string())?;
    let parts = &probe.particles;
    let paddle = (0..parts.len())
        .filter(|&i| parts.kind[i] == surfzone_engine::particles::Kind::Moving)
        .map(|i| parts.pos[i].x)
        .fold(f64::NEG_INFINITY, f64::max);
    let x0 = paddle + 0.5 * dp;
    let ell = (f.length - 0.5 * dp) - x0;
    let d = f.depth;
    let k = std::f64::consts::PI / ell;
    let omega = (9.81 * k * (k * d).tanh()).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    f.gauges_x = gauge_xs(x0, ell);
    f.gauge_dt = 0.001;
    let mut xml = piston_flume(&f, p);
    if let (Some(i), Some(j)) = (
        xml.find("            <wavepaddles>"),
        xml.find("            </wavepaddles>\n"),
    ) {
        xml.replace_range(i..j + "            </wavepaddles>\n".len(), "");
    }
    let xml = xml.replace(
        r#"<mvnull id="1" />"#,
        &format!(
            r#"<mvrectsinu id="1" duration="{dur}" next="2">
                    <freq x="{fr}" y="0" z="0" />
                    <ampl x="{stroke}" y="0" z="0" />
                    <phase x="0" y="0" z="0" />
                </mvrectsinu>
                <wait id="2" duration="1000" />"#,
            dur = cycles * period,
            fr = 1.0 / period,
        ),
    );
    Ok(Tank {
        xml,
        ell,
        depth: d,
        x0,
        gauges: f.gauges_x.clone(),
        forced_periods: cycles,
    })
}

fn top_of_fluid(scene: &Scene) -> f64 {
    let parts = &scene.particles;
    (0..parts.len())
        .filter(|&i| parts.kind[i].is_fluid())
        .map(|i| parts.pos[i].z)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `<parameter key="KEY" value="…" />` set to `v`.
fn set_param(xml: &str, key: &str, v: f64) -> String {
    let tag = format!("<parameter key=\"{key}\" value=\"");
    match xml.find(&tag) {
        Some(i) => {
            let j = xml[i..].find("/>").map_or(xml.len(), |j| i + j + 2);
            format!("{}{tag}{v}\" />{}", &xml[..i], &xml[j..])
        }
        None => xml.to_string(),
    }
}

/// The first mode's decay from the two gauges' records: (η(ℓ/6) − η(5ℓ/6)) / (2 cos(π/6)),
/// its half-period peaks from `fit_from` on, the fitted rate against `theory`.
fn decay(who: &str, records: &[Vec<(f64, f64)>], period: f64, fit_from: f64, theory: f64, ahc: f64, k: f64) {
    let weight = 2.0 * (std::f64::consts::PI / 6.0).cos();
    let series: Vec<(f64, f64)> = records[0]
        .iter()
        .zip(&records[1])
        .map(|(&(t, z0), &(_, z1))| (t, (z0 - z1) / weight))
        .collect();
    let peaks = half_period_peaks(&series, period);
    let fit: Vec<(f64, f64)> = peaks.iter().copied().filter(|&(t, _)| t > fit_from).collect();
    if fit.len() < 4 {
        println!("{who}: too few peaks after {fit_from:.2} s to fit");
        return;
    }
    let (gamma, a0) = log_fit(&fit);
    let peaks_text: Vec<String> = fit.iter().map(|(_, z)| format!("{:.4}", z.abs())).collect();
    println!("{who}: |peaks| (m) {}", peaks_text.join(" "));
    println!(
        "{who}: decay rate {gamma:.4} 1/s (a0 {a0:.4} m, {} peaks); 2 nu k^2 = {theory:.4} 1/s: ratio {:.2}; nu of the fit {:.3e} m2/s = alpha h c0 / {:.2}",
        fit.len(),
        gamma / theory,
        gamma / (2.0 * k * k),
        ahc / (gamma / (2.0 * k * k))
    );
}

/// The extreme of |z| in each half period (t from the first zero crossing), refined by a
/// parabola through the sample and its two neighbours.
fn half_period_peaks(s: &[(f64, f64)], period: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let half = 0.5 * period;
    let mut k = 0usize;
    loop {
        let (lo, hi) = (k as f64 * half, (k + 1) as f64 * half);
        let idx: Vec<usize> = (0..s.len()).filter(|&i| s[i].0 >= lo && s[i].0 < hi).collect();
        if idx.len() < 5 || s.last().is_none_or(|l| l.0 < hi) {
            break;
        }
        let best = *idx
            .iter()
            .max_by(|&&i, &&j| s[i].1.abs().total_cmp(&s[j].1.abs()))
            .expect("a non-empty window");
        if best > 0 && best + 1 < s.len() {
            let (t0, z0) = s[best - 1];
            let (t1, z1) = s[best];
            let (t2, z2) = s[best + 1];
            // Vertex of the parabola through three points.
            let d1 = (z1 - z0) / (t1 - t0);
            let d2 = (z2 - z1) / (t2 - t1);
            let c = (d2 - d1) / (t2 - t0);
            if c != 0.0 {
                // Newton's form z = z0 + d1 (t − t0) + c (t − t0)(t − t1); its vertex.
                let tv = 0.5 * (t0 + t1) - d1 / (2.0 * c);
                let zv = z0 + d1 * (tv - t0) + c * (tv - t0) * (tv - t1);
                // Keep the vertex only inside the three samples.
                if tv > t0 && tv < t2 {
                    out.push((tv, zv));
                    k += 1;
                    continue;
                }
            }
        }
        out.push(s[best]);
        k += 1;
    }
    out
}

/// Least squares of ln|z| = ln a0 − γ t: (γ, a0).
fn log_fit(p: &[(f64, f64)]) -> (f64, f64) {
    let n = p.len() as f64;
    let (st, sy, stt, sty) = p.iter().fold((0.0, 0.0, 0.0, 0.0), |(a, b, c, d), &(t, z)| {
        let y = z.abs().ln();
        (a + t, b + y, c + t * t, d + t * y)
    });
    let slope = (n * sty - st * sy) / (n * stt - st * st);
    let icpt = (sy - slope * st) / n;
    (-slope, icpt.exp())
}
