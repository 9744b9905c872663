//! `surfzone waves`: the wave toolbox for designing a test before running it — a regular
//! wave's length, celerities and paddle stroke, and the spectra of irregular seas.

use crate::error::CliError;
use serde::Serialize;
use surfzone_engine::waves::spectrum::{Spectrum, SpectrumKind, discretise};
use surfzone_engine::waves::{Paddle, RegularWave};

const G: f64 = 9.81;

/// `surfzone waves regular`: what linear (or 2nd-order) theory and Biesel say about one wave.
#[derive(Debug, Clone, Serialize)]
pub struct RegularReport {
    pub depth_m: f64,
    pub period_s: f64,
    pub height_m: f64,
    pub order: u8,
    pub paddle: String,
    /// Hinge height above the bed (flap), as DualSPHysics's `variabledraft`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hinge_m: Option<f64>,
    pub wavelength_m: f64,
    pub k_rad_per_m: f64,
    pub kd: f64,
    pub celerity_m_s: f64,
    pub group_celerity_m_s: f64,
    pub stroke_m: f64,
    pub height_to_stroke: f64,
    /// 2nd order: amplitude of Madsen's second-harmonic paddle correction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_order_amplitude_m: Option<f64>,
    pub warnings: Vec<String>,
}

fn positive(name: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::BadInput(format!(
            "--{name} must be a positive number, got {v}"
        )))
    }
}

pub fn regular(
    depth: f64,
    period: f64,
    height: f64,
    order: u8,
    paddle: &str,
    hinge: Option<f64>,
) -> Result<RegularReport, CliError> {
    let (depth, period, height) = (
        positive("depth", depth)?,
        positive("period", period)?,
        positive("height", height)?,
    );
    if order != 1 && order != 2 {
        return Err(CliError::BadInput(format!("--order must be 1 or 2, got {order}")));
    }
    let p = match (paddle, hinge) {
        ("piston", None) => Paddle::Piston,
        ("piston", Some(_)) => return Err(CliError::BadInput("--hinge applies to --paddle flap only".into())),
        ("flap", h) => {
            let hinge = h.unwrap_or(0.0);
            if !hinge.is_finite() || hinge >= depth {
                return Err(CliError::BadInput(format!(
                    "--hinge {hinge} m must lie below the still water level (depth {depth} m)"
                )));
            }
            Paddle::Flap { hinge }
        }
        (other, _) => {
            return Err(CliError::BadInput(format!(
                "--paddle must be piston or flap, got '{other}'"
            )));
        }
    };
    let w = RegularWave::new(depth, period, height, G);
    let mut warnings = w.warnings(order);
    let second = if order == 2 {
        let a = w.madsen_amplitude(p);
        if a.is_none() {
            warnings.push(
                "Madsen's 2nd-order correction does not hold for a flap hinged above the bed; \
                 no second-order paddle amplitude is given"
                    .into(),
            );
        }
        a
    } else {
        None
    };
    Ok(RegularReport {
        depth_m: depth,
        period_s: period,
        height_m: height,
        order,
        paddle: paddle.into(),
        hinge_m: match p {
            Paddle::Flap { hinge } => Some(hinge),
            Paddle::Piston => None,
        },
        wavelength_m: w.wavelength(),
        k_rad_per_m: w.k,
        kd: w.k * depth,
        celerity_m_s: w.celerity(),
        group_celerity_m_s: w.group_celerity(),
        stroke_m: w.stroke(p),
        height_to_stroke: w.height_to_stroke(p),
        second_order_amplitude_m: second,
        warnings,
    })
}

pub fn print_regular(r: &RegularReport) {
    outln!(
        "regular wave: d = {} m, T = {} s, H = {} m (order {})",
        r.depth_m,
        r.period_s,
        r.height_m,
        r.order
    );
    outln!(
        "  wavelength {:.6} m, k {:.6} rad/m, kd {:.4}",
        r.wavelength_m,
        r.k_rad_per_m,
        r.kd
    );
    outln!(
        "  celerity {:.6} m/s, group celerity {:.6} m/s",
        r.celerity_m_s,
        r.group_celerity_m_s
    );
    let hinge = r
        .hinge_m
        .map(|h| format!(" hinged {h} m above the bed"))
        .unwrap_or_default();
    outln!(
        "  {}{hinge}: stroke {:.6} m (H/S = {:.5})",
        r.paddle,
        r.stroke_m,
        r.height_to_stroke
    );
    if let Some(a) = r.second_order_amplitude_m {
        outln!("  2nd-order paddle correction (Madsen): amplitude {a:.6} m at 2ω");
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
}

/// `surfzone waves spectrum`: the spectrum the generator would use, normalised to Hs.
#[derive(Debug, Clone, Serialize)]
pub struct SpectrumReport {
    pub spectrum: String,
    pub hs_m: f64,
    pub hm0_m: f64,
    pub tp_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// What the published formula was multiplied by so that 4·sqrt(m0) = Hs over the band.
    pub normalisation_factor: f64,
    pub f_hz: Vec<f64>,
    pub s_m2_per_hz: Vec<f64>,
}

#[allow(clippy::too_many_arguments)]
pub fn spectrum(
    kind: &str,
    hs: f64,
    tp: f64,
    gamma: Option<f64>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    n: usize,
) -> Result<SpectrumReport, CliError> {
    let (hs, tp) = (positive("hs", hs)?, positive("tp", tp)?);
    let kind = match (kind, gamma) {
        ("jonswap", g) => SpectrumKind::Jonswap {
            gamma: positive("gamma", g.unwrap_or(3.3))?,
        },
        ("pm", None) => SpectrumKind::PiersonMoskowitz,
        ("pm", Some(_)) => return Err(CliError::BadInput("--gamma applies to --spectrum jonswap only".into())),
        (other, _) => {
            return Err(CliError::BadInput(format!(
                "--spectrum must be jonswap or pm, got '{other}'"
            )));
        }
    };
    if n < 2 {
        return Err(CliError::BadInput(format!("--n must be at least 2, got {n}")));
    }
    let spec = Spectrum { kind, hs, tp };
    // By default the band where S is at least 1 % of its peak (docs/physics.md).
    let (lo, hi) = spec.band(0.01);
    let fmin = fmin.map(|f| positive("fmin", f)).transpose()?.unwrap_or(lo);
    let fmax = fmax.map(|f| positive("fmax", f)).transpose()?.unwrap_or(hi);
    if fmax <= fmin {
        return Err(CliError::BadInput(format!("--fmax {fmax} must exceed --fmin {fmin}")));
    }
    let d = discretise(&spec, fmin, fmax, n);
    Ok(SpectrumReport {
        spectrum: match kind {
            SpectrumKind::Jonswap { .. } => "jonswap".into(),
            SpectrumKind::PiersonMoskowitz => "pm".into(),
        },
        hs_m: hs,
        hm0_m: d.hm0(),
        tp_s: tp,
        gamma: match kind {
            SpectrumKind::Jonswap { gamma } => Some(gamma),
            SpectrumKind::PiersonMoskowitz => None,
        },
        normalisation_factor: d.scale,
        f_hz: d.f,
        s_m2_per_hz: d.s,
    })
}

pub fn spectrum_csv(r: &SpectrumReport) -> String {
    let mut s = String::from("f [Hz];S [m2/Hz]\n");
    for (f, v) in r.f_hz.iter().zip(&r.s_m2_per_hz) {
        s.push_str(&format!("{f};{v}\n"));
    }
    s
}

pub fn print_spectrum(r: &SpectrumReport) {
    outln!(
        "{} spectrum: Hs = {} m, Tp = {} s{}",
        r.spectrum,
        r.hs_m,
        r.tp_s,
        r.gamma.map(|g| format!(", gamma {g}")).unwrap_or_default()
    );
    outln!(
        "  {} bins over {:.4} .. {:.4} Hz; Hm0 = 4 sqrt(m0) = {:.6} m after scaling the formula by {:.5}",
        r.f_hz.len(),
        r.f_hz.first().copied().unwrap_or(0.0),
        r.f_hz.last().copied().unwrap_or(0.0),
        r.hm0_m,
        r.normalisation_factor
    );
    outln!("  (--json or --csv for the values)");
}

/// `surfzone waves series SCENE.xml [--out DIR]`: for each wavemaker of the scene, without
/// running SPH, the paddle's motion and the theoretical elevation at the paddle, from 0 to
/// TimeMax, 20 samples per wave period (the peak period of a spectrum):
/// `DIR/WavePiston_mkbound<N>.csv` (`WaveFlap_…` for a flap) with columns
/// `time [s];stroke [m];velocity [m/s];eta [m]` (stroke along pistondir from where the paddle
/// starts, a flap's at the still water level; eta under the same ramp and gain: by
/// Airy, plus Stokes's second harmonic at order 2, or the sum of an irregular sea's linear
/// components. In a progressive wave the water at the paddle moves with it, so eta follows the
/// paddle's velocity, a quarter period ahead of its stroke). Returns the files written.
pub fn series(
    scene_path: &std::path::Path,
    out: Option<&std::path::Path>,
) -> Result<Vec<std::path::PathBuf>, CliError> {
    use surfzone_engine::Scene;
    use surfzone_engine::motion::MotionTimeline;
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| CliError::BadInput(format!("{}: cannot read: {e}", scene_path.display())))?;
    let name = scene_path.display().to_string();
    let scene = Scene::from_xml(&text, &name)?;
    if scene.wave_paddles.is_empty() {
        return Err(CliError::BadInput(format!(
            "{name}: the scene has no <special><wavepaddles>"
        )));
    }
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => {
            let stem = scene_path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
            scene_path.with_file_name(format!("{stem}_out"))
        }
    };
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))?;
    let mut written = Vec::new();
    for piston in &scene.wave_paddles {
        let body = scene
            .motions
            .iter()
            .find(|m| m.mkbound == piston.mkbound)
            .ok_or_else(|| CliError::Other(format!("no motion for mkbound {}", piston.mkbound)))?;
        let timeline = MotionTimeline::build(body, scene.params.time_max, !scene.three_d).map_err(CliError::Other)?;
        let flap = surfzone_engine::wavemakers::stroke::FlapMotion::of_paddle(piston);
        let dir_p = piston.motion.dir;
        let dt = piston.period() / 20.0;
        let n = (scene.params.time_max / dt).floor() as usize;
        let mut csv = String::from("time [s];stroke [m];velocity [m/s];eta [m]\n");
        for k in 0..=n {
            let t = k as f64 * dt;
            let (x, v) = match &flap {
                // A flap's stroke at the still water level.
                Some(f) => f.stroke_at(t),
                None => (timeline.displacement(t).dot(dir_p), timeline.velocity(t).dot(dir_p)),
            };
            let active = t >= piston.start && piston.finish.is_none_or(|f| t < f);
            let eta = if active { piston.eta(0.0, t - piston.start) } else { 0.0 };
            csv.push_str(&format!("{t:.6};{x:.9};{v:.9};{eta:.9}\n"));
        }
        let kind = if flap.is_some() { "WaveFlap" } else { "WavePiston" };
        let path = dir.join(format!("{kind}_mkbound{}.csv", piston.mkbound));
        std::fs::write(&path, csv).map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
        written.push(path);
    }
    written.extend(save_paddle_files(&scene, &dir)?);
    Ok(written)
}

/// `surfzone waves stream`: a steep regular wave by the stream-function method (Rienecker &
/// Fenton), for checking how far Airy and Stokes 2nd order are from it.
#[derive(Debug, Clone, Serialize)]
pub struct StreamReport {
    pub depth_m: f64,
    pub height_m: f64,
    pub period_s: f64,
    pub wavelength_m: f64,
    pub k_rad_per_m: f64,
    pub celerity_m_s: f64,
    pub terms: usize,
    /// Crest and trough elevation above the still water level.
    pub crest_m: f64,
    pub trough_m: f64,
    /// Horizontal velocity under the crest at the surface and at the bed.
    pub u_crest_surface_m_s: f64,
    pub u_crest_bed_m_s: f64,
    /// Surface elevation above the still water level over one wavelength from the crest
    /// (`x_m`, `eta_m`), 40 points.
    pub x_m: Vec<f64>,
    pub eta_m: Vec<f64>,
    pub warnings: Vec<String>,
}

pub fn stream(
    depth: f64,
    height: f64,
    period: Option<f64>,
    length: Option<f64>,
    terms: usize,
) -> Result<StreamReport, CliError> {
    use surfzone_engine::waves::stream::{Given, StreamWave};
    let (depth, height) = (positive("depth", depth)?, positive("height", height)?);
    let given = match (period, length) {
        (Some(t), None) => Given::Period(positive("period", t)?),
        (None, Some(l)) => Given::Wavelength(positive("length", l)?),
        _ => return Err(CliError::BadInput("give exactly one of --period and --length".into())),
    };
    if !(2..=200).contains(&terms) {
        return Err(CliError::BadInput(format!("--terms must lie in 2..=200, got {terms}")));
    }
    let w = StreamWave::solve(height, depth, given, terms, G)
        .map_err(|e| CliError::BadInput(format!("{e} (a wave this steep may be past breaking)")))?;
    let lin = RegularWave::new(depth, w.period, height, G);
    let mut warnings = lin.warnings(2);
    warnings.retain(|s| !s.contains("2nd-order"));
    let x_m: Vec<f64> = (0..40).map(|i| i as f64 * w.wavelength / 40.0).collect();
    let eta_m = x_m.iter().map(|&x| w.surface(x) - depth).collect();
    Ok(StreamReport {
        depth_m: depth,
        height_m: height,
        period_s: w.period,
        wavelength_m: w.wavelength,
        k_rad_per_m: w.k,
        celerity_m_s: w.celerity,
        terms,
        crest_m: w.surface(0.0) - depth,
        trough_m: w.surface(0.5 * w.wavelength) - depth,
        u_crest_surface_m_s: w.velocity(0.0, w.surface(0.0)).0,
        u_crest_bed_m_s: w.velocity(0.0, 0.0).0,
        x_m,
        eta_m,
        warnings,
    })
}

pub fn print_stream(r: &StreamReport) {
    outln!(
        "stream-function wave ({} terms): H = {} m in d = {} m, T = {:.5} s",
        r.terms,
        r.height_m,
        r.depth_m,
        r.period_s
    );
    outln!(
        "  wavelength {:.5} m, k {:.5} rad/m, celerity {:.5} m/s",
        r.wavelength_m,
        r.k_rad_per_m,
        r.celerity_m_s
    );
    outln!(
        "  crest {:+.5} m, trough {:+.5} m above the still water level",
        r.crest_m,
        r.trough_m
    );
    outln!(
        "  u under the crest: {:.5} m/s at the surface, {:.5} m/s at the bed",
        r.u_crest_surface_m_s,
        r.u_crest_bed_m_s
    );
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
}

/// `<saveseriewaves>`: the individual waves of the theoretical elevation at xpos over
/// [timemin, timemax], by zero up-crossing (sampled every Tp/100): `Wave;Time [s];Period [s];
/// Height [m]`, one row per wave from its first up-crossing.
fn serie_waves_csv(
    p: &surfzone_engine::scene::wavepaddles_xml::PaddleDef,
    sw: &surfzone_engine::scene::wavepaddles_xml::SaveSerie,
) -> String {
    let n = ((sw.tmax - sw.tmin) / sw.dt).floor() as usize;
    let samples: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let t = sw.tmin + i as f64 * sw.dt;
            let tau = t - p.start;
            (t, if tau >= 0.0 { p.eta(sw.xpos, tau) } else { 0.0 })
        })
        .collect();
    let mut csv = String::from("Wave;Time [s];Period [s];Height [m]\n");
    for (k, w) in surfzone_engine::waves::zero_up_crossing_waves(&samples, 0.0)
        .iter()
        .enumerate()
    {
        csv.push_str(&format!("{};{:.6};{:.6};{:.6}\n", k + 1, w.t0, w.period, w.height));
    }
    csv
}

/// Component counts `<calcserielength>` reports beside the scene's own.
const SERIE_LENGTH_COUNTS: &[usize] = &[10, 20, 50, 100, 200, 500, 1000, 2000];

/// `<calcserielength timemax>`: how long the series runs before its wave groups repeat
/// (`IrregularSea::repetition_length`), for the scene's number of components and for 10, 20,
/// 50, … up to twice it, the same spectrum, discretisation and seed: `Waves;SerieLength [s];
/// Repeats` (Repeats false: no repetition within timemax, the series is at least that long).
/// The scene's own count is also logged as DualSPHysics prints it.
fn serie_length_csv(sea: &surfzone_engine::waves::irregular::IrregularSea, g: f64, tmax: f64) -> String {
    use surfzone_engine::waves::irregular::IrregularSea;
    let own = sea.components.len();
    let mut counts: Vec<usize> = SERIE_LENGTH_COUNTS.iter().copied().filter(|&n| n <= 2 * own).collect();
    counts.push(own);
    counts.sort_unstable();
    counts.dedup();
    let mut csv = String::from("Waves;SerieLength [s];Repeats\n");
    for n in counts {
        let (len, found) = if n == own {
            sea.repetition_length(tmax)
        } else {
            IrregularSea::new(sea.spectrum, sea.depth, g, n, sea.discretisation, sea.seed).repetition_length(tmax)
        };
        if n == own {
            let minimum = if found { "" } else { " (minimum)" };
            tracing::info!("Serie length: {len} seconds  {n} waves{minimum}");
        }
        csv.push_str(&format!("{n};{len:.6};{found}\n"));
    }
    csv
}

/// The files a scene's `<savemotion>` and `<saveserie>` ask for, written into `dir` (by
/// `surfzone run` before it starts, and by `waves series`):
/// - `WavePaddle_mkbNNNN.csv` (and `…_2.csv`, … for further `<savemotion>` lines): a header
///   block describing the paddle, then `Time [s];Position [m];Elevation_o1 [m];Elevation_o2 [m];
///   Velx_o1 [m/s];Velz_o1 [m/s];Velx_o2 [m/s];Velz_o2 [m/s]`, as DualSPHysics writes it — the
///   paddle's displacement along pistondir and the theoretical elevation and velocity at
///   (xpos, zpos) at 1st and 2nd order (an irregular sea: linear in both);
/// - `WavePaddle_mkbNNNN_serie.csv`: `Time [s];Position [m];Elevation [m]` over the series'
///   window;
/// - `WavePaddle_mkbNNNN_seriewaves.csv`: the series' individual waves (`serie_waves_csv`);
/// - `WavePaddle_mkbNNNN_serielength.csv`: `<calcserielength>`'s table (`serie_length_csv`).
pub fn save_paddle_files(
    scene: &surfzone_engine::Scene,
    dir: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, CliError> {
    use surfzone_engine::motion::MotionTimeline;
    use surfzone_engine::scene::wavepaddles_xml::PaddleSea;
    let mut written = Vec::new();
    for p in &scene.wave_paddles {
        if p.save_motion.is_empty()
            && p.save_serie.is_none()
            && p.save_serie_waves.is_none()
            && p.calc_serie_length.is_none()
        {
            continue;
        }
        std::fs::create_dir_all(dir).map_err(|e| crate::error::io_err(dir, e))?;
        let body = scene
            .motions
            .iter()
            .find(|m| m.mkbound == p.mkbound)
            .ok_or_else(|| CliError::Other(format!("no motion for mkbound {}", p.mkbound)))?;
        let timeline = MotionTimeline::build(body, scene.params.time_max, !scene.three_d).map_err(CliError::Other)?;
        let flap = surfzone_engine::wavemakers::stroke::FlapMotion::of_paddle(p);
        let position = |t: f64| match &flap {
            Some(f) => f.stroke_at(t).0,
            None => timeline.displacement(t).dot(p.motion.dir),
        };
        let (depth, kind) = match &p.sea {
            PaddleSea::Regular { wave, order } => (wave.depth, format!("Piston - Regular, order {order}")),
            PaddleSea::Irregular { sea, .. } => (
                sea.depth,
                format!("Piston - Irregular, {} components", sea.components.len()),
            ),
        };
        for (k, sm) in p.save_motion.iter().enumerate() {
            let t_end = sm.time.unwrap_or(scene.params.time_max);
            let dt = sm.dt.unwrap_or(p.period() / 20.0);
            let mut csv = format!(
                "Type of paddle: {kind}\nMovement direction: ({}:{}:{})\nStart time: {} [s]\nDepth: {depth} [m]\nGainStroke: {}\nSaveMotion: [time:{t_end} [s]  dt:{dt} [s]  xpos:{} [m]  zpos:{} [m]]\n\nTime [s];Position [m];Elevation_o1 [m];Elevation_o2 [m];Velx_o1 [m/s];Velz_o1 [m/s];Velx_o2 [m/s];Velz_o2 [m/s]\n",
                p.motion.dir.x, p.motion.dir.y, p.motion.dir.z, p.start, p.gain, sm.xpos, sm.zpos
            );
            let n = (t_end / dt + 1e-9).floor() as usize;
            for i in 0..=n {
                let t = i as f64 * dt;
                let tau = t - p.start;
                let active = tau >= 0.0 && p.finish.is_none_or(|f| t < f);
                let (e1, e2, v1, v2) = if active {
                    (
                        p.eta_of_order(sm.xpos, tau, 1),
                        p.eta_of_order(sm.xpos, tau, 2),
                        p.velocity_of_order(sm.xpos, sm.zpos, tau, 1),
                        p.velocity_of_order(sm.xpos, sm.zpos, tau, 2),
                    )
                } else {
                    (0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
                };
                csv.push_str(&format!(
                    "{t:.6};{:.6};{e1:.6};{e2:.6};{:.6};{:.6};{:.6};{:.6}\n",
                    position(t),
                    v1.0,
                    v1.1,
                    v2.0,
                    v2.1
                ));
            }
            let suffix = if k == 0 { String::new() } else { format!("_{}", k + 1) };
            let path = dir.join(format!("WavePaddle_mkb{:04}{suffix}.csv", p.mkbound));
            std::fs::write(&path, csv).map_err(|e| crate::error::io_err(&path, e))?;
            written.push(path);
        }
        if let Some(ss) = &p.save_serie {
            let mut csv = String::from("Time [s];Position [m];Elevation [m]\n");
            let n = ((ss.tmax - ss.tmin) / ss.dt + 1e-9).floor() as usize;
            for i in 0..=n {
                let t = ss.tmin + i as f64 * ss.dt;
                let tau = t - p.start;
                let eta = if tau >= 0.0 { p.eta(ss.xpos, tau) } else { 0.0 };
                csv.push_str(&format!("{t:.6};{:.6};{eta:.6}\n", position(t)));
            }
            let path = dir.join(format!("WavePaddle_mkb{:04}_serie.csv", p.mkbound));
            std::fs::write(&path, csv).map_err(|e| crate::error::io_err(&path, e))?;
            written.push(path);
        }
        if let Some(sw) = &p.save_serie_waves {
            let path = dir.join(format!("WavePaddle_mkb{:04}_seriewaves.csv", p.mkbound));
            std::fs::write(&path, serie_waves_csv(p, sw)).map_err(|e| crate::error::io_err(&path, e))?;
            written.push(path);
        }
        if let (Some(tmax), PaddleSea::Irregular { sea, .. }) = (p.calc_serie_length, &p.sea) {
            let path = dir.join(format!("WavePaddle_mkb{:04}_serielength.csv", p.mkbound));
            let g = scene.gravity.length();
            std::fs::write(&path, serie_length_csv(sea, g, tmax)).map_err(|e| crate::error::io_err(&path, e))?;
            written.push(path);
        }
    }
    Ok(written)
}
