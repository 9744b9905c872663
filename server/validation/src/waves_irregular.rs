//! `waves_irregular`: a JONSWAP sea from a piston, the elevation at each gauge against the sum of
//! its components.

use crate::flume::{DEPTH, FlumeRun, G, SeaMatch, base_flume, coefsound, run_flume, sea_match};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use crate::waves_decay::decay_physics;
use surfzone_engine::waves::RegularWave;
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Flume, Physics};
use surfzone_service::signal::resample;

/// The sea of `waves_irregular`: JONSWAP Hs = 0.06 m, Tp = 1.3 s, γ 3.3, 50 stretched
/// components, seed 7, in the seed's depth.
const HS: f64 = 0.06;

const TP: f64 = 1.3;

/// Peak periods in the window of `waves_irregular`: 20 (full) or 10 (reduced, CI). The Hm0 and
/// the correlation are against the same window of the target series, so a shorter one leaves
/// them as defined; it halves the CI run. The full form's run (29 s) is the one that holds the
/// fluid on the bed over a long sea.
fn irregular_periods(mode: Mode) -> f64 {
    if mode == Mode::Full { 20.0 } else { 10.0 }
}

/// The flume of `waves_irregular`: a piston with AWAS making the sea, a gauge 0.5 L_p from the
/// paddle, 1.5 L_p of water and a damping zone over the last 0.6 L_p (L_p the peak wavelength).
/// The window: `irregular_periods` peak periods from when the ramp (2 Tp) has ended and its end
/// has reached the gauge. Full: dp = 0.01 m (Hs/dp = 6); reduced: dp = 0.02 m (Hs/dp = 3).
pub fn irregular_flume(mode: Mode) -> (Flume, (f64, f64)) {
    let dp = if mode == Mode::Full { 0.01 } else { 0.02 };
    let depth = (DEPTH / dp).round() * dp;
    let w = RegularWave::new(depth, TP, HS, G);
    let l = w.wavelength();
    let mut f = Flume {
        jonswap: Some(scenes::Jonswap {
            gamma: 3.3,
            waves: 50,
            seed: 7,
        }),
        ..base_flume(dp, HS, TP)
    };
    let face = f.piston_face();
    f.length = ((face + 1.5 * l) / dp).ceil() * dp;
    f.damping = Some((face + 0.9 * l, f.length));
    f.gauges_x = vec![face + 0.5 * l];
    let t_a = 2.0 * TP + 0.5 * l / w.group_celerity();
    let window = (t_a, t_a + irregular_periods(mode) * TP);
    f.time_max = window.1 + 0.01;
    f.time_out = f.time_max;
    (f, window)
}

pub fn irregular_scene_xml(mode: Mode) -> String {
    scenes::piston_flume(&irregular_flume(mode).0, &irregular_physics(mode))
}

/// The physics of `waves_irregular`: `waves_decay`'s (mDBC2 walls without viscosity, laminar ν,
/// coefh 1.2) with DualSPHysics's `NoPenetration` correction.
///
/// History and measurements: `docs/validation/waves.md` (`irregular_physics`).
pub(crate) fn irregular_physics(mode: Mode) -> Physics {
    Physics {
        no_penetration: true,
        coefsound: coefsound(mode),
        ..decay_physics(2)
    }
}

/// `waves_irregular`: over 20 peak periods (reduced: 10) the gauge's η(t) against the linear series the
/// paddle's components make at that position (`PaddleDef::eta`, the same components and
/// phases): Hm0 = 4 std(η) within 7 % of the target's and correlation at least 0.9 (the issue's
/// figures, full). Reduced (Hs/dp = 3): Hm0 within 10 % and correlation at least 0.85, the
/// issue's figures widened for a lattice half as fine, where the sea's short components are a
/// fraction of dp high and the lattice's dispersion shifts their phases (measured over 10 Tp
/// at coefsound 10: −3.5 %, 0.938; at 20: −1.2 %, 0.939, and over 20 Tp −4.9 %, 0.938; with DBC
/// and α = 0.01, which take a sixth of a regular wave's height by one wavelength at H/dp = 5, it
/// was −13 %, 0.951).
pub fn waves_irregular(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let (f, window) = irregular_flume(mode);
    let xml = scenes::piston_flume(&f, &irregular_physics(mode));
    let scene = parse(&xml, "waves_irregular.xml")?;
    let particles = scene.particles.len();
    let FlumeRun {
        records,
        steps,
        mass: (m0, m1),
    } = in_pool(threads, || run_flume(&scene, window))??;
    let n = 40 * irregular_periods(mode) as usize;
    let eta_sph = &resample(&records, window, n)[0];
    let paddle = &scene.wave_paddles[0];
    let x_rel = f.gauges_x[0] - f.piston_face();
    let dt = (window.1 - window.0) / n as f64;
    let target: Vec<f64> = (0..n)
        .map(|i| paddle.eta(x_rel, window.0 + i as f64 * dt - paddle.start))
        .collect();
    let SeaMatch {
        hm0: hm0_sph,
        hm0_target,
        correlation: corr,
    } = sea_match(eta_sph, &target);
    let (h_limit, c_limit) = if mode == Mode::Full { (0.07, 0.9) } else { (0.10, 0.85) };
    let metrics = vec![
        metric(
            "Hm0 error (relative)",
            hm0_sph / hm0_target - 1.0,
            h_limit,
            &format!("Hm0 {hm0_sph:.4} m at the gauge vs {hm0_target:.4} m from the components (Hs {HS} m)"),
        ),
        metric(
            "1 - correlation",
            1.0 - corr,
            1.0 - c_limit,
            &format!("correlation {corr:.3} with the linear series at the gauge"),
        ),
        metric("fluid mass change (relative)", (m1 - m0) / m0, 1e-12, ""),
    ];
    Ok(finish(
        "waves_irregular",
        mode,
        format!(
            "piston with AWAS, JONSWAP Hs = {HS} m, Tp = {TP} s, gamma 3.3, 50 stretched components, seed 7, d = {} m, dp = {} m (Hs/dp = {}), gauge {:.3} m from the paddle, window {:.2}-{:.2} s ({} Tp); mDBC2 walls (SlipMode 3, NoPenetration) without viscosity, coefh 1.2, laminar visco 1e-6 m2/s, Molteni DDT 0.1",
            f.depth,
            f.dp,
            HS / f.dp,
            x_rel,
            window.0,
            window.1,
            irregular_periods(mode)
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}
