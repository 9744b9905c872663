//! `waves_decay`: a wave's height along a long flume, mDBC walls against DBC.

use crate::flume::{DEPTH, FlumeRun, G, HEIGHT, PERIOD, base_flume, physics, run_flume, stream_fundamental};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::waves::RegularWave;
use surfzone_engine::waves::reflection;
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Flume, Physics};
use surfzone_service::signal::{resample, zero_crossing_heights};

/// Wavelengths of water between the paddle and the last gauge of `waves_decay`.
fn decay_wavelengths(mode: Mode) -> usize {
    if mode == Mode::Full { 5 } else { 2 }
}

/// The flume of `waves_decay`: the piston of `waves_regular` with AWAS, SWL gauges at whole
/// wavelengths from the paddle (1 L to `decay_wavelengths` L), half a wavelength more of water and
/// a damping zone over the last 0.6 L past that.
///
/// History and measurements: `docs/validation/waves.md` (`decay_flume`).
pub fn decay_flume(mode: Mode) -> (Flume, (f64, f64)) {
    let dp = if mode == Mode::Full { 0.01 } else { 0.03 };
    let n = decay_wavelengths(mode);
    let w = RegularWave::new((DEPTH / dp).round() * dp, PERIOD, HEIGHT, G);
    let l = w.wavelength();
    let mut f = base_flume(dp, HEIGHT, PERIOD);
    let face = f.piston_face();
    let last = face + n as f64 * l;
    f.length = ((last + 1.1 * l) / dp).ceil() * dp;
    f.damping = Some((last + 0.5 * l, f.length));
    f.gauges_x = (1..=n).map(|k| face + k as f64 * l).collect();
    let t_a = 2.0 * PERIOD + (last - face) / w.group_celerity() + 0.5 * PERIOD;
    let window = (t_a, t_a + 2.0 * PERIOD);
    f.time_max = window.1 + 0.01;
    f.time_out = f.time_max;
    (f, window)
}

/// The physics of `waves_decay`: the other flumes' (Molteni DDT 0.1, Symplectic, Wendland) with
/// water's own viscosity, laminar ν = 1e-6 m²/s (ViscoTreatment 3), and no viscosity between
/// fluid and walls (ViscoBoundFactor 0), for both wall kinds.
///
/// Why no wall viscosity: the viscous term with a wall at rest acts as a friction of order
/// α c0 h, far above the real bed's: a lab flume's oscillatory boundary layer, sqrt(2ν/ω) =
/// 0.6 mm thick here, is a thirtieth of the coarsest dp. With it the walls took a tenth of the
/// height between 1 L and 2 L (H/dp = 5, α = 0.01: DBC 0.0812 → 0.0736 m, mDBC 0.0790 →
/// 0.0710 m); without it DBC loses 2.7 % there and mDBC nothing (0.0827 → 0.0805 m and
/// 0.0827 → 0.0835 m).
///
/// Why coefh 1.2 and mDBC2 (`SlipMode` 3): at coefh 1.0 (h = 1.41 dp, 25 neighbours) the kernel's
/// own error costs the wave height along the flume (in the open-boundary box, 10 % per wavelength
/// at 1.0 against 2.7 % at 1.2: `surfzone_validation::inout_box::box_xml`).
///
/// History and measurements: `docs/validation/waves.md` (`decay_physics`).
pub(crate) fn decay_physics(boundary: u8) -> Physics {
    Physics {
        boundary,
        slip_mode: 3,
        coefh: 1.2,
        visco_treatment: 3,
        visco: 1e-6,
        visco_bound_factor: 0.0,
        // History and measurements: `docs/validation/waves.md` (`decay_physics`).
        ..physics(Mode::Full)
    }
}

pub fn decay_scene_xml(mode: Mode) -> String {
    scenes::piston_flume(&decay_flume(mode).0, &decay_physics(2))
}

/// The height of the fundamental in `eta` (uniform samples over whole periods of `PERIOD`):
/// twice the amplitude of its Fourier component.
fn fundamental_height(eta: &[f64], dt: f64) -> f64 {
    reflection::component_height(eta, dt, std::f64::consts::TAU / PERIOD)
}

/// `waves_decay`: how much height the regular wave keeps along the flume, with mDBC and with
/// DBC walls. The figure: with mDBC the height at 5 L from the paddle within 5 % of the
/// target (full, H/dp = 10, mDBC only: an hour per run here). The reduced form also runs DBC
/// and holds that mDBC loses less of the fundamental at the last gauge (their ratio of losses below 1). Reduced
/// (H/dp = 3.3, 2 L): the mDBC height within 25 % at 2 L — at H/dp = 5 the DBC flume of
/// `waves_regular` loses a sixth of the height by 1 L, in DualSPHysics as here. The height is the mean
/// crest-to-trough height of the window's waves by zero up-crossing (what a gauge reading gives
/// an engineer); the fundamental's (twice its Fourier amplitude) is reported beside it.
pub fn waves_decay(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let mut heights = Vec::new();
    let mut fundamentals = Vec::new();
    let mut particles = 0;
    let mut steps = 0;
    let mut mass_change: f64 = 0.0;
    let (f, window) = decay_flume(mode);
    let mut speed = Vec::new();
    // The full form runs mDBC only: its 5 L flume at H/dp = 10 takes about an hour per run here.
    let boundaries: &[u8] = if mode == Mode::Full { &[2] } else { &[2, 1] };
    for &boundary in boundaries {
        let xml = scenes::piston_flume(&f, &decay_physics(boundary));
        let scene = parse(&xml, "waves_decay.xml")?;
        particles = particles.max(scene.particles.len());
        let t0 = std::time::Instant::now();
        let FlumeRun {
            records,
            steps: n_steps,
            mass: (m0, m1),
        } = in_pool(threads, || run_flume(&scene, window))??;
        let secs = t0.elapsed().as_secs_f64();
        speed.push(format!(
            "{}: {} particles, {n_steps} steps, {secs:.0} s, {:.2e} particle-steps/s",
            if boundary == 2 { "mDBC" } else { "DBC" },
            scene.particles.len(),
            scene.particles.len() as f64 * n_steps as f64 / secs
        ));
        steps += n_steps;
        mass_change = mass_change.max(((m1 - m0) / m0).abs());
        let n = 100;
        let dt = (window.1 - window.0) / n as f64;
        let h: Vec<f64> = resample(&records, window, n)
            .iter()
            .map(|eta| fundamental_height(eta, dt))
            .collect();
        fundamentals.push(h);
        heights.push(zero_crossing_heights(&records, window));
    }
    let hm = &heights[0];
    let last = hm.len() - 1;
    let list = |h: &[f64]| h.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ");
    let h_limit = if mode == Mode::Full { 0.05 } else { 0.25 };
    let mut metrics = vec![metric(
        "mDBC height error at the last gauge (relative)",
        hm[last] / HEIGHT - 1.0,
        h_limit,
        &format!(
            "{} L from the paddle; mDBC zero-crossing heights at 1..{} L: {} m (fundamental: {} m)",
            last + 1,
            last + 1,
            list(hm),
            list(&fundamentals[0])
        ),
    )];
    if let Some(hd) = heights.get(1) {
        // The walls' losses are compared on the fundamental: a gauge's crest-to-trough height
        // also carries the beat of the free second harmonic that first-order generation sheds,
        // a few per cent that depend on where the gauge stands, not on the walls (with laminar
        // viscosity DBC's zero-crossing height at 2 L came out 0.4 % short and mDBC's 6.3 %,
        // while their fundamentals were 5.1 % and 1.1 % short). The reference is the
        // fundamental of the steady stream-function wave of the target height.
        let reference = stream_fundamental(f.depth, HEIGHT).unwrap_or(HEIGHT);
        let loss_f = |h: f64| 1.0 - h / reference;
        metrics.push(metric(
            "mDBC loss / DBC loss at the last gauge (fundamental)",
            loss_f(fundamentals[0][last]) / loss_f(fundamentals[1][last]),
            1.0,
            &format!(
                "fundamental at {} L: mDBC {:.4} m, DBC {:.4} m, stream-function {reference:.4} m; DBC zero-crossing heights at 1..{} L: {} m (fundamental: {} m)",
                last + 1,
                fundamentals[0][last],
                fundamentals[1][last],
                last + 1,
                list(hd),
                list(&fundamentals[1])
            ),
        ));
    }
    metrics.push(metric(
        "fluid mass change (relative)",
        mass_change,
        1e-12,
        &speed.join("; "),
    ));
    Ok(finish(
        "waves_decay",
        mode,
        format!(
            "Piston with AWAS, H = {HEIGHT} m, T = {PERIOD} s, d = {} m, dp = {} m (H/dp = {}), gauges at 1..{} L, damping zone past them, window {:.2}-{:.2} s; mDBC2 (SlipMode 3; and, reduced, DBC) walls without viscosity (ViscoBoundFactor 0), coefh 1.2, Symplectic, Wendland, laminar visco 1e-6 m2/s, Molteni DDT 0.1",
            f.depth,
            f.dp,
            HEIGHT / f.dp,
            last + 1,
            window.0,
            window.1
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}
