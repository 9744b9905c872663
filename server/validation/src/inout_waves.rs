//! `inout_waves`, `inout_waves_airy`: regular waves made at an inlet and absorbed at an outlet;
//! the height, the surface against theory, the reflection and the mass over the run.

use crate::inout_box::{BOX_COEFH, DEPTH, G, RegularCase, airy_case, gauge_xs, regular_limit, run_box, stokes_case};
use crate::report::{Mode, Report, finish, in_pool, metric};
use surfzone_engine::waves::reflection;
use surfzone_engine::waves::stream::StreamOnCurrent;
use surfzone_engine::zones::{VelocityMode, WaveSea};
use surfzone_service::error::CliError;

pub fn waves_scene_xml(mode: Mode) -> String {
    stokes_case(mode).xml()
}

pub fn airy_scene_xml(mode: Mode) -> String {
    airy_case(mode).xml()
}

/// `inout_waves`: Stokes 2nd-order waves (H 0.06 m, T 1 s, d 0.3 m: kd 1.37) generated at an inlet
/// and absorbed at an outlet of a box two wavelengths long.
///
/// History and measurements: `docs/validation/open_boundaries.md` (`inout_waves`).
pub fn inout_waves(mode: Mode, threads: usize) -> Result<Report, CliError> {
    regular_box(&stokes_case(mode), mode, threads)
}

/// `inout_waves_airy`: Airy waves (H 0.0225 m, T 1 s, d 0.3 m: kd 1.37, H/L 0.016) through
/// `inout_waves`' box, judged as `inout_waves` is (height, η RMSE, Kr, drift, mass) with η against
/// linear theory at the gauge.
///
/// Why this wave. Linear theory describes a wave only where its second-order part is small, and
/// an inlet driven by linear kinematics (velocity and surface) also sends out a free second
/// harmonic (Madsen 1971 for the piston), which beats with the bound one along the box. The
/// bound harmonic is a2 = k a²·cosh kd (2 + cosh 2kd)/(4 sinh³ kd), 2.1 % of H here; at the
/// middle the free harmonic (1.76 times shorter than the bound one) is nearly in phase with
/// it, and where the free one cancels the bound one at the inlet their sum there is 4.2 % of H,
/// 3.0 % of H in RMSE against linear theory. Amplitude dispersion (Stokes's third-order
/// celerity, +0.18 % at this ka 0.052) adds 0.4 %. Both grow as H², so the Airy wave is half as
/// steep as the Stokes case's, at the same kd and dp, so that theory itself leaves some of the
/// 4 % bound to the box.
///
/// History and measurements: `docs/validation/open_boundaries.md` (`inout_waves_airy`).
pub fn inout_waves_airy(mode: Mode, threads: usize) -> Result<Report, CliError> {
    regular_box(&airy_case(mode), mode, threads)
}

/// Runs a regular case's box and judges its middle gauge.
fn regular_box(case: &RegularCase, mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let dp = case.dp;
    let (height, period, airy) = (case.height, case.period, case.airy);
    let xml = case.xml();
    let tmax = (2.0 + case.periods) * period;
    let t0 = 4.0 * period;
    let (run, scene) = in_pool(threads, || run_box(&xml, t0 - 0.05))??;
    let zone = &scene.inout.as_ref().expect("zones").zones[0];
    let (wave, swl) = match &zone.velocity {
        VelocityMode::Wave(w) => match &w.sea {
            WaveSea::Regular { wave, .. } => (*wave, w.swl),
            WaveSea::Stream { .. } | WaveSea::Irregular(_) => unreachable!("a regular box"),
        },
        _ => unreachable!("the inlet makes waves"),
    };
    let gx = gauge_xs(&scene);
    // Whole periods from t0 to the end.
    let n_per = ((tmax - t0) / period).floor();
    let t1 = t0 + n_per * period;
    let n = (n_per * 50.0) as usize;
    let dt = (t1 - t0) / n as f64;
    // η from each gauge's still-water reading (3.3 mm, 0.2 dp, above the nominal level at H/dp 4).
    let eta = run.eta(t0, t1, n);
    let mid = eta.len() - 1;
    let offset = run.still[mid] - swl;
    let eta_mean = eta[mid].iter().sum::<f64>() / n as f64;
    let xi = gx[mid] - zone.origin.x;
    let times = || (0..n).map(|i| t0 + i as f64 * dt);
    let stokes: Vec<f64> = times().map(|t| wave.eta2(wave.k * xi - wave.omega * t)).collect();
    let rms_against = |r: &[f64]| (eta[mid].iter().zip(r).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n as f64).sqrt();
    let rmse_stokes = rms_against(&stokes);
    // The reference: linear theory for the Airy case; for the Stokes case the steady wave of
    // this H, T and d, which the inlet's Stokes 2nd-order kinematics approximate (see
    // `inout_waves`).
    let (theory, reference) = if airy {
        let theory: Vec<f64> = times().map(|t| wave.eta1(wave.k * xi - wave.omega * t)).collect();
        let about = format!(
            "against linear theory at the gauge; against Airy and its bound 2nd harmonic (Stokes 2nd order) {:.1} % of H",
            100.0 * rmse_stokes / height
        );
        (theory, about)
    } else {
        let steady = StreamOnCurrent::solve(height, DEPTH, period, 20, G)
            .map_err(|e| CliError::Other(format!("the reference wave: {e}")))?;
        let theory: Vec<f64> = times().map(|t| steady.eta(xi, t)).collect();
        let about = format!(
            "against the steady wave of this H, T and d at the gauge (stream function, 20 terms, on the return current {:+.4} m/s that cancels its transport, as the inlet's returncurrent does: c = {:.4} m/s, {:+.1} % on linear theory); against Stokes 2nd order {:.1} % of H",
            steady.current,
            steady.celerity(),
            100.0 * (steady.celerity() / wave.celerity() - 1.0),
            100.0 * rmse_stokes / height
        );
        (theory, about)
    };
    let rmse = rms_against(&theory);
    // The fundamental's lag behind theory's (periods) and its height: what the RMSE is made of.
    let (z_sph, z_th) = (
        reflection::component(&eta[mid], dt, wave.omega),
        reflection::component(&theory, dt, wave.omega),
    );
    let lag = -(z_sph / z_th).arg() / std::f64::consts::TAU;
    let h2 = |r: &[f64]| 2.0 * reflection::component(r, dt, 2.0 * wave.omega).norm();
    // What is left after the first three harmonics: the noise's share of the RMSE.
    let harmonics: Vec<Vec<f64>> = [&eta[mid], &theory]
        .iter()
        .map(|r| {
            let c: Vec<_> = (1..=3)
                .map(|j| reflection::component(r, dt, j as f64 * wave.omega))
                .collect();
            (0..n)
                .map(|i| {
                    let t = i as f64 * dt;
                    c.iter()
                        .enumerate()
                        .map(|(j, z)| {
                            let (sin, cos) = ((j + 1) as f64 * wave.omega * t).sin_cos();
                            z.re * cos - z.im * sin
                        })
                        .sum::<f64>()
                })
                .collect()
        })
        .collect();
    let rmse_harmonics = (harmonics[0]
        .iter()
        .zip(&harmonics[1])
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let samples: Vec<(f64, f64)> = eta[mid]
        .iter()
        .enumerate()
        .map(|(i, e)| (t0 + i as f64 * dt, *e))
        .collect();
    let waves = surfzone_engine::waves::zero_up_crossing_waves(&samples, 0.0);
    let h = waves.iter().map(|w| w.height).sum::<f64>() / waves.len().max(1) as f64;
    let sep = reflection::separate(&gx, &eta, dt, DEPTH, G, (Some(0.5 / period), Some(1.5 / period)))
        .map_err(|e| CliError::Other(format!("reflection analysis: {e}")))?;
    let per = 50;
    let mean = |k: usize| eta[mid][k * per..(k + 2) * per].iter().sum::<f64>() / (2 * per) as f64;
    let drift = mean(n / per - 2) - mean(0);
    let h_limit = regular_limit(mode);
    let metrics = vec![
        metric(
            "wave height error at the middle (relative)",
            h / height - 1.0,
            h_limit,
            &format!(
                "H = {h:.4} m (mean crest to trough of {} waves by zero up-crossing), target {height} m",
                waves.len()
            ),
        ),
        metric(
            "eta RMSE at the middle / H",
            rmse / height,
            h_limit,
            &format!(
                "{reference}, from 2 periods after the ramp; mean η {eta_mean:+.2e} m, from the gauge's reading at rest ({offset:+.2e} m above swl); the fundamental {:.4} m against {:.4} m, lagging by {lag:+.4} T; the 2nd harmonic {:.4} m against {:.4} m; the first three harmonics alone give {:.1} % of H",
                2.0 * z_sph.norm(),
                2.0 * z_th.norm(),
                h2(&eta[mid]),
                h2(&theory),
                100.0 * rmse_harmonics / height
            ),
        ),
        metric(
            "Kr",
            sep.kr(),
            0.04,
            &format!(
                "Mansard & Funke, gauges at {:.3}, {:.3}, {:.3} m; incident H {:.4} m",
                gx[0],
                gx[1],
                gx[2],
                sep.regular_heights().0
            ),
        ),
        metric(
            "mean water level drift / (dp/2)",
            drift / (0.5 * dp),
            1.0,
            &format!("{drift:.2e} m between the first and the last two periods at the middle"),
        ),
        metric(
            "fluid mass change in the box (relative)",
            run.mass.1 / run.mass.0 - 1.0,
            0.01,
            &format!(
                "{:.2} kg to {:.2} kg (per metre of width) over the run; the bound is issue 5's for the current box",
                run.mass.0, run.mass.1
            ),
        ),
    ];
    Ok(finish(
        case.name,
        mode,
        format!(
            "2D box 2 L long between an inlet ({}, absorbing) and an outlet (absorbing), H = {height} m, T = {period} s, d = {DEPTH} m (kd = {:.2}), dp = {dp} m (H/dp = {}), {} periods after a 2-period ramp; laminar visco 1e-6, Fourtakas DDT 0.1, DBC bed, coefh {BOX_COEFH}",
            if airy { "Airy" } else { "Stokes 2nd order" },
            wave.k * DEPTH,
            height / dp,
            case.periods
        ),
        metrics,
        wall,
        run.particles,
        run.steps,
    ))
}
