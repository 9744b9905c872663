//! `waves_regular`, `waves_flap`: regular waves from a piston or a flap, their height against
//! the target and the reflection with and without absorption.

use crate::flume::{
    FLAP_HEIGHT, FlumeRun, G, HEIGHT, Maker, PERIOD, flume, flume_with, incident_wave, physics, run_flume,
    stream_fundamental,
};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::waves::{Paddle, RegularWave};
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self};
use surfzone_service::signal::zero_crossing_heights;

pub fn scene_xml(mode: Mode) -> String {
    scenes::piston_flume(&flume(mode, true).0, &physics(mode))
}

pub fn flap_scene_xml(mode: Mode) -> String {
    scenes::piston_flume(&flume_with(mode, true, Maker::Flap).0, &physics(mode))
}

/// `waves_regular`: in the absorbing flume (AWAS + damping zone) the wave height at the gauges
/// within 3 % of the target (full, H/dp = 10: the figure) and Kr below 5 %; the
/// reflecting flume's Kr at least 3 times larger. Reduced (H/dp = 5, coefsound 10): the height
/// within 20 %.
///
/// The height is crest to trough, by zero up-crossing, averaged over the three gauges (with Kr of a
/// few per cent the reflected wave changes it by about that much).
///
/// The reduced form runs at coefsound 10 (`coefsound`), half the steps.
///
/// History and measurements: `docs/validation/waves.md` (`waves_regular`).
pub fn waves_regular(mode: Mode, threads: usize) -> Result<Report, CliError> {
    regular(mode, threads, Maker::Piston)
}

/// `waves_flap`: `waves_regular` with a flap hinged on the bed making H = 0.08 m, the same bounds,
/// the same physics.
///
/// History and measurements: `docs/validation/waves.md` (`waves_flap`).
pub fn waves_flap(mode: Mode, threads: usize) -> Result<Report, CliError> {
    regular(mode, threads, Maker::Flap)
}

fn regular(mode: Mode, threads: usize, maker: Maker) -> Result<Report, CliError> {
    let (name, height) = match maker {
        Maker::Piston => ("waves_regular", HEIGHT),
        Maker::Flap => ("waves_flap", FLAP_HEIGHT),
    };
    let wall = std::time::Instant::now();
    let mut results = Vec::new();
    let mut particles = 0;
    let mut steps = 0;
    let mut mass_change: f64 = 0.0;
    for absorbing in [true, false] {
        let (f, window) = flume_with(mode, absorbing, maker);
        let xml = scenes::piston_flume(&f, &physics(mode));
        let scene = parse(&xml, &format!("{name}.xml"))?;
        particles = particles.max(scene.particles.len());
        let FlumeRun {
            records,
            steps: n_steps,
            mass: (m0, m1),
        } = in_pool(threads, || run_flume(&scene, window))??;
        steps += n_steps;
        mass_change = mass_change.max(((m1 - m0) / m0).abs());
        // 50 samples a period over the two-period window: whole periods, so no leakage.
        let (h_inc, kr) = incident_wave(&f, &records, window, PERIOD)?;
        let zc = zero_crossing_heights(&records, window);
        let h_zc = zc.iter().sum::<f64>() / zc.len() as f64;
        results.push((h_zc, h_inc, kr, window));
    }
    let (h_abs, h_fund, kr_abs, window) = results[0];
    let (_, _, kr_refl, _) = results[1];
    let h_limit = if mode == Mode::Full { 0.03 } else { 0.20 };
    let (f, _) = flume_with(mode, true, maker);
    let paddle = if maker == Maker::Flap {
        Paddle::Flap { hinge: 0.0 }
    } else {
        Paddle::Piston
    };
    let w = RegularWave::new(f.depth, PERIOD, height, G);
    let metrics = vec![
        metric(
            "wave height error (relative)",
            h_abs / height - 1.0,
            h_limit,
            &format!(
                "H = {h_abs:.4} m (crest to trough by zero up-crossing, mean of the three gauges at 1.0-1.25 L, absorbing flume), target {height} m; incident fundamental (Mansard & Funke) {h_fund:.4} m, against {:.4} m for a steady stream-function wave of the target height",
                stream_fundamental(f.depth, height).unwrap_or(f64::NAN)
            ),
        ),
        metric(
            "Kr with AWAS + damping zone",
            kr_abs,
            0.05,
            "Mansard & Funke, three gauges, over the fundamental's band",
        ),
        metric(
            "Kr absorbing / Kr reflecting",
            kr_abs / kr_refl,
            1.0 / 3.0,
            &format!("Kr without absorption (vertical wall at the end) = {kr_refl:.3}"),
        ),
        metric("fluid mass change (relative)", mass_change, 1e-12, "both runs"),
    ];
    Ok(finish(
        name,
        mode,
        format!(
            "{maker:?}, H = {height} m, T = {PERIOD} s, d = {} m (L = {:.3} m, stroke {:.4} m at the still water level), dp = {} m (H/dp = {}), ramp 2 T, window {:.2}-{:.2} s; DBC walls, Symplectic, Wendland, artificial visco 0.01, Molteni DDT 0.1",
            f.depth,
            w.wavelength(),
            w.stroke(paddle),
            f.dp,
            height / f.dp,
            window.0,
            window.1
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}
