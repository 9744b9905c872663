//! `mlpiston_regular`: regular waves from a multi-layer piston (`<mlayerpistons><piston1d>`)
//! driven by layered velocities computed from linear theory (each layer the Airy wave's
//! horizontal velocity at its height, at the paddle), against the target height and against
//! the single piston that makes the same wave (`waves_regular`'s, Biesel's stroke, no AWAS).
//!
//! The flume is `waves_regular`'s absorbing one without AWAS (the damping zone over the last
//! 0.6 L): the piston's mk is driven either by the layers (20 layers over the depth, rows every
//! T/50, the wavemakers' 2-period ramp) or by the `<piston>` wavemaker. The height is
//! Mansard & Funke's incident fundamental at the three gauges 1.0–1.25 L from the paddle,
//! compared with the fundamental of a steady stream-function wave of the target height (the
//! wave of H/d 0.38 is far from linear), and the two pistons' heights with each other.

use crate::flume::{FlumeRun, G, HEIGHT, PERIOD, flume, incident_wave, physics, run_flume, stream_fundamental};
use crate::report::{Mode, Report, finish, in_pool, metric};
use surfzone_engine::Scene;
use surfzone_engine::waves::RegularWave;
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Flume};

/// The velocity file's name beside the scene.
pub const VELOCITY_FILE: &str = "mlpiston_velx.csv";

/// Layers of the series over the depth.
const LAYERS: usize = 20;

/// The flume (without AWAS) and its window, as `waves_regular`'s absorbing flume. The reduced
/// form's window starts when the end of the ramp has reached the last gauge (plus half a
/// period) rather than after its reflection from the damping zone has come back: both pistons
/// are measured the same way, the comparison is unchanged, and it saves a quarter of CI's run.
fn ml_flume(mode: Mode) -> (Flume, (f64, f64)) {
    let (mut f, mut window) = flume(mode, true);
    f.awas = false;
    if mode == Mode::Reduced {
        let w = RegularWave::new(f.depth, PERIOD, HEIGHT, G);
        let t_a = 2.0 * PERIOD + (f.gauges_x[2] - f.piston_face()) / w.group_celerity() + 0.5 * PERIOD;
        window = (t_a, t_a + 2.0 * PERIOD);
        f.time_max = window.1 + 0.01;
        f.time_out = f.time_max;
    }
    (f, window)
}

/// The layered series: rows every T/50 to the end of the run, the layers at the middle of
/// `LAYERS` equal slices of the still water, u = R(t) (H/2) ω cosh k(z − z_bed) / sinh kd ·
/// cos ωt at the paddle (x = 0), R the wavemakers' ramp over 2 periods.
pub fn velocity_csv(mode: Mode) -> String {
    velocity_csv_of(&ml_flume(mode).0)
}

fn velocity_csv_of(f: &Flume) -> String {
    let w = RegularWave::new(f.depth, PERIOD, HEIGHT, G);
    // The still water fills z from the bed's surface (dp/2 above its top particle row, z = dp/2)
    // to the SWL.
    let bed = 0.5 * f.dp;
    let swl = f.swl();
    let d = swl - bed;
    let zs: Vec<f64> = (0..LAYERS)
        .map(|i| bed + (i as f64 + 0.5) * d / LAYERS as f64)
        .collect();
    let ramp = 2.0 * PERIOD;
    let dt = PERIOD / 50.0;
    let rows = (f.time_max / dt).ceil() as usize + 2;
    let mut out = String::from("px:;0;py:;0\ntime");
    for i in 0..LAYERS {
        out.push_str(&format!(";pz_{i}"));
    }
    for i in 0..LAYERS {
        out.push_str(&format!(";vel_{i}"));
    }
    out.push('\n');
    for j in 0..rows {
        let t = j as f64 * dt;
        let r = ramp_at(t, ramp);
        out.push_str(&format!("{t:.6}"));
        for z in &zs {
            out.push_str(&format!(";{z:.6}"));
        }
        for z in &zs {
            let (u, _) = w.velocity1(-w.omega * t, z - swl);
            out.push_str(&format!(";{:.8e}", r * u));
        }
        out.push('\n');
    }
    out
}

/// The wavemakers' ramp R(s) = 6s² − 8s³ + 3s⁴ (`wavemakers::stroke`).
fn ramp_at(t: f64, ramp: f64) -> f64 {
    if t >= ramp {
        1.0
    } else {
        let s = t / ramp;
        s * s * (6.0 - 8.0 * s + 3.0 * s * s)
    }
}

/// The scene: the piston flume with the `<piston>` wavemaker replaced by the layered piston on
/// the same mkbound (its `<motion>` stays `<mvnull>`).
pub fn ml_scene_xml(mode: Mode) -> String {
    ml_scene_of(&ml_flume(mode).0, mode)
}

/// A coarse layered-piston flume (dp 5 cm, 2 s) and its series: the fuzz validation's seed.
pub fn small_case() -> (String, String) {
    let mut f = ml_flume(Mode::Reduced).0;
    f.dp = 0.05;
    f.time_max = 2.0;
    f.time_out = 2.0;
    (ml_scene_of(&f, Mode::Reduced), velocity_csv_of(&f))
}

fn ml_scene_of(f: &Flume, mode: Mode) -> String {
    let xml = scenes::piston_flume(f, &physics(mode));
    let ml = format!(
        r#"            <mlayerpistons>
                <piston1d>
                    <mkbound value="1" />
                    <filevelx value="{VELOCITY_FILE}" />
                    <incz value="0" />
                    <timedataini value="0" />
                    <smooth value="0" />
                </piston1d>
            </mlayerpistons>
"#
    );
    crate::flume::without_wavemaker(xml, &ml)
}

/// The data files the scene names, as (name, contents).
pub fn data_files(mode: Mode) -> Vec<(String, String)> {
    vec![(VELOCITY_FILE.to_string(), velocity_csv(mode))]
}

fn incident_height(
    f: &Flume,
    scene: &Scene,
    window: (f64, f64),
    threads: usize,
) -> Result<(f64, f64, FlumeRun), CliError> {
    let run = in_pool(threads, || run_flume(scene, window))??;
    let (h, kr) = incident_wave(f, &run.records, window, PERIOD)?;
    Ok((h, kr, run))
}

/// `mlpiston_regular`: the layered piston's incident fundamental within 3 % of a steady wave's of
/// the target height at H/dp 10 (full, the issue's figure) and within 5 % of the single
/// piston's; reduced (H/dp 5, coefsound 10): 20 % (`waves_regular`'s bound at H/dp 5) and 5 %
/// (both pistons lose the same to the coarse lattice: the comparison does not widen).
pub fn mlpiston_regular(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let (f, window) = ml_flume(mode);
    let csv = velocity_csv(mode);
    let files = |name: &str| -> Result<Vec<u8>, String> {
        if name == VELOCITY_FILE {
            Ok(csv.as_bytes().to_vec())
        } else {
            Err(format!("no data file \"{name}\" in this validation"))
        }
    };
    let scene = Scene::from_xml_with_files(&ml_scene_xml(mode), "mlpiston_regular.xml", &files)?;
    let single = Scene::from_xml(&scenes::piston_flume(&f, &physics(mode)), "piston_regular.xml")?;
    let particles = scene.particles.len();
    let (h_ml, kr_ml, run) = incident_height(&f, &scene, window, threads)?;
    let zc = surfzone_service::signal::zero_crossing_heights(&run.records, window);
    let h_zc = zc.iter().sum::<f64>() / zc.len().max(1) as f64;
    let (h_one, kr_one, run_one) = incident_height(&f, &single, window, threads)?;
    let h_fund = stream_fundamental(f.depth, HEIGHT).unwrap_or(HEIGHT);
    let h_limit = if mode == Mode::Full { 0.03 } else { 0.20 };
    let (m0, m1) = run.mass;
    let metrics = vec![
        metric(
            "incident wave height error (relative)",
            h_ml / h_fund - 1.0,
            h_limit,
            &format!(
                "multi-layer piston ({LAYERS} layers of Airy velocity): incident fundamental {h_ml:.4} m (Kr {kr_ml:.3}) against {h_fund:.4} m, the fundamental of a steady stream-function wave of H = {HEIGHT} m; zero up-crossing mean height {h_zc:.4} m"
            ),
        ),
        metric(
            "against the single piston (relative)",
            h_ml / h_one - 1.0,
            0.05,
            &format!(
                "the <piston> wavemaker on the same flume (Biesel's stroke, no AWAS): {h_one:.4} m (Kr {kr_one:.3})"
            ),
        ),
        metric(
            "fluid mass change (relative)",
            ((m1 - m0) / m0).abs(),
            1e-12,
            "layered run",
        ),
    ];
    Ok(finish(
        "mlpiston_regular",
        mode,
        format!(
            "piston1d of {LAYERS} layers, rows every T/50, ramp 2 T; H = {HEIGHT} m, T = {PERIOD} s, d = {} m, dp = {} m (H/dp = {}), window {:.2}-{:.2} s, damping over the last 0.6 L, no AWAS; DBC walls, Symplectic, Wendland, artificial visco 0.01, Molteni DDT 0.1",
            f.depth,
            f.dp,
            HEIGHT / f.dp,
            window.0,
            window.1
        ),
        metrics,
        wall,
        particles,
        run.steps + run_one.steps,
    ))
}
