//! `inout_jonswap`: a JONSWAP sea made at an inlet and absorbed at an outlet; Hm0 at the
//! middle and the elevation against the sum of its components.

use crate::flume::{SeaMatch, sea_match};
use crate::inout_box::{BOX_COEFH, DEPTH, box_xml, dp_of, gauge_xs, run_box};
use crate::report::{Mode, Report, finish, in_pool, metric};
use surfzone_engine::zones::VelocityMode;
use surfzone_service::error::CliError;
use surfzone_service::scenes::open_box::BoxSea;

/// The JONSWAP sea of `inout_jonswap`: Hs 0.05 m, Tp 1 s in the same 0.3 m (kd 1.37 at the
/// peak), γ 3.3, 50 stretched components.
const HS: f64 = 0.05;

const TP: f64 = 1.0;

/// The window of `inout_jonswap` (s): from 6 Tp (the 2 Tp ramp, then 3.5 s for the components
/// at twice the peak frequency to reach the middle at their group velocity) for 20 Tp (full)
/// or 5 Tp (reduced: the Hm0 and correlation are against the same window of the target series, so a
/// shorter window leaves them as defined and trims the CI run by a fifth).
fn jonswap_window(mode: Mode) -> (f64, f64) {
    let t0 = 6.0 * TP;
    (t0, t0 + if mode == Mode::Full { 20.0 } else { 5.0 } * TP)
}

/// The sea's resolution: full dp 0.0075 m (Hs/dp 6.7), reduced 0.02 m (Hs/dp 2.5). History and
/// measurements: `docs/validation/open_boundaries.md` (`jonswap_dp`).
fn jonswap_dp(mode: Mode) -> f64 {
    if mode == Mode::Full { dp_of(mode) } else { 0.02 }
}

pub fn jonswap_scene_xml(mode: Mode) -> String {
    box_xml(
        jonswap_dp(mode),
        BoxSea::Jonswap { hs: HS, tp: TP },
        jonswap_window(mode).1 + 0.01,
    )
}

/// `inout_jonswap`: a JONSWAP sea generated at the inlet of the `inout_waves` box (2 L at Tp)
/// and absorbed at its outlet. At the middle, over the window: Hm0 = 4 std(η) within 7 % of the
/// target series' (the sea's own linear components at that position, `WaveZone::eta`, the
/// issue's figure) and the correlation with that series at least 0.9 (full: dp 0.0075 m,
/// Hs/dp 6.7, 20 Tp). Reduced (CI): dp 0.02 m (Hs/dp 2.5), 5 Tp, Hm0 within 15 % and
/// correlation at least 0.8: at 2.5 particles per Hs the short components (at 2 fp, 20 dp per
/// wavelength) lose height and phase over the box, as in `waves_irregular`'s reduced form
/// (bound 10 % at Hs/dp 3). The box loses 1.45 % of its fluid over that run (reported beside the
/// level; `inout_waves` bounds the box's mass).
pub fn inout_jonswap(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let dp = jonswap_dp(mode);
    let xml = jonswap_scene_xml(mode);
    let (t0, t1) = jonswap_window(mode);
    let (run, scene) = in_pool(threads, || run_box(&xml, t0 - 0.05))??;
    let zone = &scene.inout.as_ref().expect("zones").zones[0];
    let w = match &zone.velocity {
        VelocityMode::Wave(w) => w,
        _ => unreachable!("the inlet makes waves"),
    };
    let gx = gauge_xs(&scene);
    let n = ((t1 - t0) / TP * 50.0).round() as usize;
    let dt = (t1 - t0) / n as f64;
    // η from each gauge's still-water reading (3.3 mm, 0.2 dp, above the nominal level at H/dp 4).
    let eta = run.eta(t0, t1, n);
    let mid = eta.len() - 1;
    let offset = run.still[mid] - w.swl;
    let xi = gx[mid] - zone.origin.x;
    let target: Vec<f64> = (0..n).map(|i| w.eta(xi, t0 + i as f64 * dt)).collect();
    let ms = eta[mid].iter().sum::<f64>() / n as f64;
    let SeaMatch {
        hm0: hm0_sph,
        hm0_target,
        correlation: corr,
    } = sea_match(&eta[mid], &target);
    let (h_limit, c_limit) = if mode == Mode::Full { (0.07, 0.9) } else { (0.15, 0.8) };
    let metrics = vec![
        metric(
            "Hm0 error at the middle (relative)",
            hm0_sph / hm0_target - 1.0,
            h_limit,
            &format!(
                "Hm0 {hm0_sph:.4} m at x = {:.3} m vs {hm0_target:.4} m in the target series (Hs {HS} m)",
                gx[mid]
            ),
        ),
        metric(
            "1 - correlation",
            1.0 - corr,
            1.0 - c_limit,
            &format!("correlation {corr:.3} with the target series at the middle"),
        ),
        metric(
            "mean water level at the middle / (dp/2)",
            ms / (0.5 * dp),
            1.0,
            &format!(
                "{ms:.2e} m over the window (from the gauge's still reading, {offset:+.2e} m above the nominal still water level); fluid mass in the box {:+.2} % over the run",
                100.0 * (run.mass.1 / run.mass.0 - 1.0)
            ),
        ),
    ];
    Ok(finish(
        "inout_jonswap",
        mode,
        format!(
            "2D box 2 L long (L at Tp) between an inlet (JONSWAP Hs = {HS} m, Tp = {TP} s, gamma 3.3, 50 stretched components, seed 1, absorbing) and an outlet (absorbing), d = {DEPTH} m, dp = {dp} m (Hs/dp = {:.1}), window {t0}-{t1} s; laminar visco 1e-6, Fourtakas DDT 0.1, DBC bed, coefh {BOX_COEFH}",
            HS / dp
        ),
        metrics,
        wall,
        run.particles,
        run.steps,
    ))
}
