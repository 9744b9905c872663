//! `rz_regular`: regular waves made by a relaxation zone (`<rzwaves_regular>`) at one end of the
//! seed's flume, a damping zone at the other: the incident height against the target and the
//! reflection Kr, with the wave of `waves_regular` (H = 0.1 m, T = 1.3 s, d = 0.266 m).
//!
//! The flume is `waves_regular`'s with the piston standing still (its wall closes the tank) and
//! no AWAS: the zone, one wavelength wide, lies against the wall (centre L/2 in front of it),
//! the three SWL gauges stand 0.5 L, 0.6 L and 0.75 L past the zone's far edge (Mansard & Funke's
//! spacings), and the damping zone covers the last 0.6 L. The zone is set as DualSPHysics's own
//! regular-wave example (`CaseRZ_RegularWaves`: one wavelength wide against the end of the
//! tank) sets it: Stokes 2nd-order velocities (`waveorder` 2), u alone relaxed (`coefdir` 1, 0,
//! 0), ψ = 0.35, β = 5, `coefdt` 1000, the drift correction on (`driftcorrection` 1: the closed
//! flume carries no net flux). On the reduced flume (H/dp 5) the choices moved the incident
//! fundamental and Kr so: Airy with u and w relaxed and ψ 0.9, β 1: 0.0899 m, 6.6 %; Airy, u
//! alone: 0.0901 m, 2.0 %; Stokes, u and w: 0.1033 m, 4.5 %; these settings: 0.1044 m, 3.4 %.

use crate::flume::{FlumeRun, G, HEIGHT, PERIOD, base_flume, incident_wave, physics, run_flume, stream_fundamental};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::waves::RegularWave;
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Flume};
use surfzone_service::signal::{resample, zero_crossing_heights};

/// The flume, the zone's centre and width, and the analysis window. Full: dp = 0.01 m (H/dp =
/// 10, the issue's resolution); reduced: dp = 0.02 m (H/dp = 5), coefsound 10.
fn rz_flume(mode: Mode) -> (Flume, (f64, f64), (f64, f64)) {
    let dp = if mode == Mode::Full { HEIGHT / 10.0 } else { 0.02 };
    let mut f = Flume {
        awas: false,
        ..base_flume(dp, HEIGHT, PERIOD)
    };
    let w = RegularWave::new(f.depth, PERIOD, HEIGHT, G);
    let l = w.wavelength();
    let face = f.piston_face();
    let zone = (face + 0.5 * l, l);
    f.length = ((face + 3.0 * l) / dp).ceil() * dp;
    f.damping = Some((face + 2.4 * l, f.length));
    let x0 = face + 1.5 * l;
    f.gauges_x = vec![x0, x0 + 0.1 * l, x0 + 0.25 * l];
    // As in `waves_regular`: the end of the ramp has reached the damping zone's far end and come
    // back to the gauges at the group celerity, plus half a period; two periods from there.
    let cg = w.group_celerity();
    let t_a = 2.0 * PERIOD + (2.0 * f.length - zone.0 - x0) / cg + 0.5 * PERIOD;
    let window = (t_a, t_a + 2.0 * PERIOD);
    f.time_max = window.1 + 0.01;
    f.time_out = f.time_max;
    (f, zone, window)
}

/// The `<relaxationzones>` element of the flume.
fn zone_xml(f: &Flume, zone: (f64, f64)) -> String {
    format!(
        r#"            <relaxationzones>
                <rzwaves_regular>
                    <start value="0" />
                    <duration value="0" />
                    <waveorder value="2" />
                    <waveheight value="{h}" />
                    <waveperiod value="{t}" />
                    <depth value="{d}" />
                    <swl value="{swl}" />
                    <center x="{cx}" y="0" z="0" />
                    <width value="{w}" />
                    <phase value="0" />
                    <ramp value="{ramp}" />
                    <coefdir x="1" y="0" z="0" />
                    <coefdt value="1000" />
                    <function psi="0.35" beta="5" />
                    <driftcorrection value="1" />
                </rzwaves_regular>
            </relaxationzones>
"#,
        h = f.wave_height,
        t = f.wave_period,
        d = f.depth,
        swl = f.swl(),
        cx = zone.0,
        w = zone.1,
        ramp = f.ramp_periods,
    )
}

/// The case XML: the piston flume without its wavemaker, with the zone in `<special>`.
pub fn rz_scene_xml(mode: Mode) -> String {
    let (f, zone, _) = rz_flume(mode);
    let xml = scenes::piston_flume(&f, &physics(mode));
    crate::flume::without_wavemaker(xml, &zone_xml(&f, zone))
}

/// `rz_regular`: the incident height (Mansard & Funke's fundamental, against the target H, the
/// fundamental of the Stokes wave the zone imposes) within 3 % at H/dp 10
/// (full; the issue's figure) and Kr ≤ 3 %; reduced (H/dp 5, coefsound 10): within 20 % and
/// Kr ≤ 10 %, the bounds `waves_regular` keeps at H/dp 5 for its height (a 2-dp-high wave loses
/// more than a tenth of its height over a wavelength there: docs/validation/wave_decay.md) and
/// twice its Kr, for a zone whose weight spans only 47 dp.
pub fn rz_regular(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let (f, _, window) = rz_flume(mode);
    let xml = rz_scene_xml(mode);
    let scene = parse(&xml, "rz_regular.xml")?;
    let particles = scene.particles.len();
    let FlumeRun {
        records,
        steps,
        mass: (m0, m1),
    } = in_pool(threads, || run_flume(&scene, window))??;
    let (h_inc, kr) = incident_wave(&f, &records, window, PERIOD)?;
    let zc = zero_crossing_heights(&records, window);
    let h_zc = zc.iter().sum::<f64>() / zc.len() as f64;
    let (h_limit, kr_limit) = if mode == Mode::Full { (0.03, 0.03) } else { (0.20, 0.10) };
    let w = RegularWave::new(f.depth, PERIOD, HEIGHT, G);
    // The zone imposes a Stokes 2nd-order wave, whose fundamental is H: the incident
    // fundamental is compared with that (a steady stream-function wave of this H/d 0.38 has a
    // fundamental of 0.091 m, printed beside it), the height with the zero up-crossing mean.
    let h_fund = stream_fundamental(f.depth, HEIGHT).unwrap_or(f64::NAN);
    let metrics = vec![
        metric(
            "incident wave height error (relative)",
            h_inc / HEIGHT - 1.0,
            h_limit,
            &format!(
                "incident fundamental (Mansard & Funke, three gauges 0.5-0.75 L past the zone) {h_inc:.4} m against the target \
                 {HEIGHT} m (a stream-function wave of that height: {h_fund:.4} m); zero up-crossing mean {h_zc:.4} m"
            ),
        ),
        metric(
            "Kr",
            kr,
            kr_limit,
            "relaxation zone at the wall + damping zone over the last 0.6 L",
        ),
        metric(
            "fluid mass change (relative)",
            ((m1 - m0) / m0).abs(),
            1e-12,
            "the zone changes velocities only",
        ),
    ];
    Ok(finish(
        "rz_regular",
        mode,
        format!(
            "relaxation zone (rzwaves_regular, Stokes 2nd order, width L, coefdir 1,0,0, coefdt 1000, psi 0.35, beta 5, drift correction 1), H = {HEIGHT} m, T = {PERIOD} s, d = {} m (L = {:.3} m), dp = {} m (H/dp = {}), ramp 2 T, window {:.2}-{:.2} s; DBC walls, Symplectic, Wendland, artificial visco 0.01, Molteni DDT 0.1",
            f.depth,
            w.wavelength(),
            f.dp,
            HEIGHT / f.dp,
            window.0,
            window.1
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}

/// The sea of `rz_irregular`: `waves_irregular`'s (JONSWAP Hs = 0.06 m, Tp = 1.3 s, γ 3.3, 50
/// stretched components, seed 7).
const HS: f64 = 0.06;

const TP: f64 = 1.3;

/// Peak periods in the window: 20 (full, as `waves_irregular`) or 4 (reduced): the Hm0 and the
/// correlation are against the same window of the target series, so a shorter one leaves them
/// as defined, and it keeps CI's time (over 10 Tp the reduced form gave +0.7 %, 0.940; over 6
/// Tp +2.7 %, 0.948).
fn irregular_periods(mode: Mode) -> f64 {
    if mode == Mode::Full { 20.0 } else { 4.0 }
}

/// The flume of `rz_irregular`: the zone (one peak wavelength L_p wide) against the still piston's
/// wall, a gauge 0.5 L_p past it, a damping zone over the last 0.6 L_p of 2.5 L_p of water. The
/// window: from when the ramp (2 Tp) has ended and its end has reached the gauge. Full: dp =
/// 0.01 m (Hs/dp = 6); reduced: dp = 0.02 m (Hs/dp = 3).
fn irregular_rz_flume(mode: Mode) -> (Flume, (f64, f64), (f64, f64)) {
    let dp = if mode == Mode::Full { 0.01 } else { 0.02 };
    let mut f = Flume {
        awas: false,
        ..base_flume(dp, HS, TP)
    };
    let w = RegularWave::new(f.depth, TP, HS, G);
    let l = w.wavelength();
    let face = f.piston_face();
    let zone = (face + 0.5 * l, l);
    f.length = ((face + 2.5 * l) / dp).ceil() * dp;
    f.damping = Some((face + 1.9 * l, f.length));
    f.gauges_x = vec![face + 1.5 * l];
    let t_a = 2.0 * TP + (f.gauges_x[0] - zone.0) / w.group_celerity();
    let window = (t_a, t_a + irregular_periods(mode) * TP);
    f.time_max = window.1 + 0.01;
    f.time_out = f.time_max;
    (f, zone, window)
}

pub fn rz_irregular_scene_xml(mode: Mode) -> String {
    let (f, zone, _) = irregular_rz_flume(mode);
    let zone_xml = format!(
        r#"            <relaxationzones>
                <rzwaves_spectrum>
                    <spectrum value="jonswap" />
                    <peakcoef value="3.3" />
                    <discretization value="stretched" />
                    <waveorder value="1" />
                    <waveheight value="{HS}" />
                    <waveperiod value="{TP}" />
                    <waves value="50" />
                    <randomseed value="7" />
                    <depth value="{d}" />
                    <swl value="{swl}" />
                    <center x="{cx}" y="0" z="0" />
                    <width value="{w}" />
                    <ramptime value="{ramp}" />
                    <coefdir x="1" y="0" z="1" />
                    <coefdt value="1000" />
                    <function psi="0.9" beta="1" />
                    <driftcorrection value="1" />
                </rzwaves_spectrum>
            </relaxationzones>
"#,
        d = f.depth,
        swl = f.swl(),
        cx = zone.0,
        w = zone.1,
        ramp = 2.0 * TP,
    );
    let xml = scenes::piston_flume(&f, &crate::waves_irregular::irregular_physics(mode));
    crate::flume::without_wavemaker(xml, &zone_xml)
}

/// `rz_irregular`: over 20 peak periods (reduced: 6) the gauge's η(t) against the linear series
/// of the zone's components at that position: Hm0 within 7 % of the target's and correlation at
/// least 0.9 (full, the issue's figures); reduced (Hs/dp = 3): 10 % and 0.85, the bounds
/// `waves_irregular` keeps at that resolution (its note says why).
pub fn rz_irregular(mode: Mode, threads: usize) -> Result<Report, CliError> {
    use crate::flume::{SeaMatch, sea_match};
    use surfzone_engine::zones::relaxation::{RelaxTarget, WaveSource};
    let wall = std::time::Instant::now();
    let (f, zone, window) = irregular_rz_flume(mode);
    let scene = parse(&rz_irregular_scene_xml(mode), "rz_irregular.xml")?;
    let particles = scene.particles.len();
    let sea = match scene.relaxation.first().map(|z| &z.target) {
        Some(RelaxTarget::Waves {
            sea: WaveSource::Spectrum(sea),
            ..
        }) => sea.clone(),
        _ => return Err(CliError::Other("rz_irregular: the scene lost its spectral zone".into())),
    };
    let FlumeRun {
        records,
        steps,
        mass: (m0, m1),
    } = in_pool(threads, || run_flume(&scene, window))??;
    let n = 40 * irregular_periods(mode) as usize;
    let eta_sph = &resample(&records, window, n)[0];
    let x_rel = f.gauges_x[0] - zone.0;
    let dt = (window.1 - window.0) / n as f64;
    let target: Vec<f64> = (0..n).map(|i| sea.eta(x_rel, window.0 + i as f64 * dt)).collect();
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
            &format!("Hm0 {hm0_sph:.4} m at the gauge vs {hm0_target:.4} m from the zone's components (Hs {HS} m)"),
        ),
        metric(
            "1 - correlation",
            1.0 - corr,
            1.0 - c_limit,
            &format!("correlation {corr:.3} with the linear series at the gauge"),
        ),
        metric("fluid mass change (relative)", ((m1 - m0) / m0).abs(), 1e-12, ""),
    ];
    Ok(finish(
        "rz_irregular",
        mode,
        format!(
            "relaxation zone (rzwaves_spectrum, width L_p, coefdir 1,0,1, coefdt 1000, drift correction 1), JONSWAP Hs = {HS} m, Tp = {TP} s, gamma 3.3, 50 stretched components, seed 7, d = {} m, dp = {} m (Hs/dp = {}), gauge {:.3} m past the zone's centre, window {:.2}-{:.2} s ({} Tp); waves_irregular's physics (mDBC2, NoPenetration, laminar visco)",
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

/// `rz_current`'s channel: periodic along x, `LENGTH` long, still water `CURRENT_DEPTH` deep on
/// a flat bed; the zone's box over the whole depth from x = 0.25 to 0.75 m.
const LENGTH: f64 = 2.0;

const CURRENT_DEPTH: f64 = 0.2;

/// The current the zone imposes, reached over `CURRENT_RAMP` seconds.
const CURRENT: f64 = 0.3;

const CURRENT_RAMP: f64 = 2.0;

/// Resolution and run: full dp = 0.01 m (20 layers) over 5 flushing times (L/U = 6.7 s);
/// reduced dp = 0.02 m (10 layers), coefsound 10, over 2.
fn current_setup(mode: Mode) -> (f64, f64) {
    let flush = LENGTH / CURRENT;
    match mode {
        Mode::Full => (0.01, CURRENT_RAMP + 5.0 * flush),
        Mode::Reduced => (0.02, CURRENT_RAMP + 2.0 * flush),
    }
}

/// The physics: the wave flumes' (DBC, artificial α = 0.01) with no viscous drag from the bed
/// (`ViscoBoundFactor` 0), so the current is not a boundary layer's, and Fourtakas's density
/// diffusion (`DensityDT` 2): with Molteni's (1) the still water of this periodic channel rises
/// by 2 mm/s (the level at x = 1.5 m from 0.2136 to 0.2295 m in 8 s, the zone off; with 0 or 2
/// it holds to 0.3 mm), the known expansion of Molteni's term, which smooths the hydrostatic
/// density gradient away.
fn current_physics(mode: Mode) -> surfzone_service::scenes::Physics {
    surfzone_service::scenes::Physics {
        visco_bound_factor: 0.0,
        density_dt: 2,
        ..physics(mode)
    }
}

pub fn rz_current_scene_xml(mode: Mode) -> String {
    let (dp, t_end) = current_setup(mode);
    let n = (CURRENT_DEPTH / dp).round() as usize;
    let m = (LENGTH / dp).round() as usize;
    let xs = (m - 1) as f64 * dp;
    let p = current_physics(mode);
    let params = scenes::parameters(&p, t_end, t_end).replacen(
        "            <parameter key=\"TimeMax\"",
        "            <parameter key=\"XPeriodicIncZ\" value=\"0\" />\n            <parameter key=\"TimeMax\"",
        1,
    );
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- A periodic channel driven by a relaxation zone (generated by surfzone): depth {CURRENT_DEPTH} m,
     length {LENGTH} m, current {CURRENT} m/s, dp {dp} m. -->
<case>
    <casedef>
{consts}
        <geometry>
            <definition dp="{dp}">
                <pointmin x="0" y="0" z="{zmin}" />
                <pointmax x="{LENGTH}" y="0" z="{zmax}" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="0" z="{bed}" />
                        <size x="{xs}" y="0" z="{bedsize}" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="0" z="{dp}" />
                        <size x="{xs}" y="0" z="{fsize}" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>
            <relaxationzones>
                <rz_uniform>
                    <start value="0" />
                    <domainbox>
                        <point x="0.25" y="-1" z="{bed}" />
                        <size x="0.5" y="2" z="{boxz}" />
                        <direction x="1" y="0" z="0" />
                    </domainbox>
                    <velocitytimes>
                        <timevalue time="0" v="0" />
                        <timevalue time="{CURRENT_RAMP}" v="{CURRENT}" />
                    </velocitytimes>
                    <coefdt value="1000" />
                    <function psi="0.9" beta="1" />
                </rz_uniform>
            </relaxationzones>
            <gauges>
                <swl name="mid">
                    <computedt value="0.1" />
                    <output value="false" />
                    <pointdp coefdp="0.25" />
                    <point0 x="1.5" y="0" z="{gz0}" />
                    <point2 x="1.5" y="0" z="{gz2}" />
                </swl>
            </gauges>
        </special>
{params}
    </execution>
</case>
"#,
        consts = scenes::constants(&p),
        zmin = -3.0 * dp,
        zmax = 3.0 * CURRENT_DEPTH,
        bed = -2.0 * dp,
        bedsize = 2.0 * dp,
        fsize = (n - 1) as f64 * dp,
        boxz = 3.0 * CURRENT_DEPTH,
        gz0 = 0.5 * dp,
        gz2 = 2.0 * CURRENT_DEPTH,
    )
}

/// `rz_current`: after the ramp and one flushing time, the depth-mean current over x = 1.25 to
/// 1.75 m (half a channel from the zone) within 2 % of the zone's, averaged over the rest of
/// the run (full and reduced: the zone's weight, not the lattice, sets it), the still level
/// within 1 dp, no particle lost.
pub fn rz_current(mode: Mode, threads: usize) -> Result<Report, CliError> {
    use surfzone_engine::Simulation;
    use surfzone_engine::gauges::GaugeValue;
    let wall = std::time::Instant::now();
    let (dp, t_end) = current_setup(mode);
    let scene = parse(&rz_current_scene_xml(mode), "rz_current.xml")?;
    let particles = scene.particles.len();
    let t_measure = CURRENT_RAMP + LENGTH / CURRENT;
    let level = |sim: &mut Simulation| -> f64 {
        match sim.measure(&scene.gauges).first() {
            Some(GaugeValue::Swl(p)) => p.z,
            _ => f64::NAN,
        }
    };
    let run = || -> Result<(f64, f64, f64, f64, usize, u64), CliError> {
        let mut sim = Simulation::new(&scene).map_err(CliError::Other)?;
        let (m0, top0) = (sim.fluid_mass(), level(&mut sim));
        let (mut sum_u, mut sum_top, mut samples) = (0.0, 0.0, 0usize);
        let mut next = t_measure;
        while sim.time() < t_end {
            sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
            if sim.time() >= next {
                next += 0.1;
                let p = sim.particles();
                let (mut u, mut k) = (0.0, 0usize);
                for i in (0..p.len()).filter(|&i| p.kind[i].is_fluid()) {
                    if (1.25..=1.75).contains(&p.pos[i].x) {
                        u += p.vel[i].x as f64;
                        k += 1;
                    }
                }
                if k > 0 {
                    sum_u += u / k as f64;
                    sum_top += level(&mut sim);
                    samples += 1;
                }
            }
        }
        let n = samples.max(1) as f64;
        let dm = ((sim.fluid_mass() - m0) / m0).abs();
        Ok((sum_u / n, sum_top / n, top0, dm, sim.excluded().len(), sim.steps()))
    };
    let (u, top, top0, dm, lost, steps) = in_pool(threads, run)??;
    let metrics = vec![
        metric(
            "current error (relative)",
            u / CURRENT - 1.0,
            0.02,
            &format!(
                "depth-mean u over x = 1.25-1.75 m {u:.4} m/s, t = {t_measure:.1}-{t_end:.1} s, against the zone's {CURRENT} m/s"
            ),
        ),
        metric(
            "surface change (dp)",
            (top - top0) / dp,
            1.0,
            &format!("SWL gauge at x = 1.5 m: mean {top:.4} m against {top0:.4} m at rest"),
        ),
        metric(
            "fluid particles lost",
            lost as f64,
            0.0,
            "none may leave a periodic channel",
        ),
        metric("fluid mass change (relative)", dm, 1e-12, ""),
    ];
    Ok(finish(
        "rz_current",
        mode,
        format!(
            "periodic channel L = {LENGTH} m, d = {CURRENT_DEPTH} m, dp = {dp} m; rz_uniform over x = 0.25-0.75 m, {CURRENT} m/s after a {CURRENT_RAMP} s ramp, coefdt 1000, psi 0.9, beta 1; DBC bed without viscous drag (ViscoBoundFactor 0), Symplectic, Wendland, artificial visco 0.01, Fourtakas DDT 0.1; run to {t_end:.1} s"
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}
