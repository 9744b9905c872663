//! The wave validations' flume: DualSPHysics's own wave flume's layout (a piston or a flap, SWL
//! gauges, optional AWAS and damping), its physics per form, and the analysis the cases share.

use crate::report::Mode;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::waves::RegularWave;
use surfzone_engine::{Scene, Simulation};
use surfzone_service::error::CliError;
use surfzone_service::scenes::{Flume, Physics};
use surfzone_service::signal::resample;

pub(crate) const G: f64 = 9.81;

/// The seed's regular wave: H = 0.1 m, T = 1.3 s in d = 0.266 m (L = 1.877 m); the flume's
/// depth is the nearest whole number of dp.
pub(crate) const DEPTH: f64 = 0.266;

pub(crate) const HEIGHT: f64 = 0.1;

pub(crate) const PERIOD: f64 = 1.3;

/// The flap makes a lower wave of the same period (its stroke at the still water level is
/// 2.1 times the piston's for the same height, and its top swings twice that).
pub(crate) const FLAP_HEIGHT: f64 = 0.08;

/// Which regular-wave paddle a flume has: a piston making `HEIGHT`, or a flap hinged on the bed
/// making `FLAP_HEIGHT`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Maker {
    Piston,
    Flap,
}

impl Maker {
    fn height(self) -> f64 {
        match self {
            Maker::Piston => HEIGHT,
            Maker::Flap => FLAP_HEIGHT,
        }
    }
}

/// A flume of the seed's depth at `dp` (the lattice's depth: the nearest whole number of dp,
/// 0.26 m at dp 0.02, 0.27 m at 0.01) with a piston and AWAS, a 2-period ramp, nothing else yet:
/// each validation sets its length, zone, gauges and duration.
pub fn base_flume(dp: f64, wave_height: f64, wave_period: f64) -> Flume {
    Flume {
        depth: (DEPTH / dp).round() * dp,
        length: 0.0,
        dp,
        wave_height,
        wave_period,
        ramp_periods: 2.0,
        awas: true,
        awas_drift: None,
        damping: None,
        gauges_x: Vec::new(),
        jonswap: None,
        flap: false,
        gauge_dt: 0.0,
        time_max: 0.0,
        time_out: 0.0,
    }
}

/// The flume of `waves_regular`: the piston, 2 L of water in front of it, three SWL gauges 1.0 L,
/// 1.1 L and 1.25 L from the paddle (Mansard & Funke's spacings: x12 ≈ L/10, L/6 < x13 < L/3
/// away from L/5 and 3L/10), and with `absorbing` a damping zone over the last 0.6 L and AWAS at the
/// piston. Full: dp = 0.01 m (H/dp = 10); reduced: dp = 0.02 m (H/dp = 5) and coefsound 10.
pub fn flume(mode: Mode, absorbing: bool) -> (Flume, (f64, f64)) {
    flume_with(mode, absorbing, Maker::Piston)
}

/// [`flume`] with the paddle `maker`. Full: H/dp = 10 for either paddle, the issue's
/// resolution (dp 0.01 m for the piston's H = 0.1 m, 0.008 m for the flap's 0.08 m); reduced:
/// dp = 0.02 m.
pub fn flume_with(mode: Mode, absorbing: bool, maker: Maker) -> (Flume, (f64, f64)) {
    let dp = if mode == Mode::Full {
        maker.height() / 10.0
    } else {
        0.02
    };
    let w = RegularWave::new((DEPTH / dp).round() * dp, PERIOD, maker.height(), G);
    let l = w.wavelength();
    let mut f = Flume {
        awas: absorbing,
        flap: maker == Maker::Flap,
        ..base_flume(dp, maker.height(), PERIOD)
    };
    let face = f.piston_face();
    f.length = ((face + 2.0 * l) / dp).ceil() * dp;
    if absorbing {
        f.damping = Some((face + 1.4 * l, f.length));
    }
    let x0 = face + l;
    f.gauges_x = vec![x0, x0 + 0.1 * l, x0 + 0.25 * l];
    // The analysis window: the wave reflected by the far wall (in the reflecting flume) is at
    // full height over all gauges once the end of the ramp has travelled to the wall and back at
    // the group celerity, plus half a period; two periods from there.
    let cg = w.group_celerity();
    let t_a = 2.0 * PERIOD + (2.0 * f.length - face - x0) / cg + 0.5 * PERIOD;
    let window = (t_a, t_a + 2.0 * PERIOD);
    f.time_max = window.1 + 0.01;
    f.time_out = f.time_max;
    (f, window)
}

/// The physics of the wave flumes: DualSPHysics's defaults for wave cases, with Molteni &
/// Colagrossi's density diffusion (DualSPHysics 4.2's DeltaSPH, which the 2.1–3.4 % was
/// measured with). Fourtakas's diffusion, the engine's default, lost 5–10 % more height on this
/// flume at H/dp = 5 (0.076 against 0.085 m at 1.1 L, gauge zero-crossing heights; measured
/// here), a difference worth its own study.
pub(crate) fn physics(mode: Mode) -> Physics {
    Physics {
        density_dt: 1,
        coefsound: coefsound(mode),
        ..Physics::default()
    }
}

/// The flumes' coefsound: DualSPHysics's 20 for wave cases in full, 10 in the reduced forms (CI).
///
/// History and measurements: `docs/validation/waves.md` (`coefsound`).
pub(crate) fn coefsound(mode: Mode) -> f64 {
    if mode == Mode::Full { 20.0 } else { 10.0 }
}

/// What a flume run gives: each gauge's surface records (t, z) inside the window, the steps, and
/// the fluid mass before and after.
pub(crate) struct FlumeRun {
    pub(crate) records: Vec<Vec<(f64, f64)>>,
    pub(crate) steps: u64,
    pub(crate) mass: (f64, f64),
}

/// Each gauge's (t, z) samples.
pub type Records = Vec<Vec<(f64, f64)>>;

/// The scene on the CPU to `tmax`: each SWL gauge's (t, z) every `every` seconds, and the steps.
pub fn swl_records(scene: &Scene, tmax: f64, every: f64) -> Result<(Records, u64), CliError> {
    let mut sim = Simulation::new(scene).map_err(CliError::Other)?;
    let mut records = vec![Vec::new(); scene.gauges.len()];
    let mut next = 0.0;
    while sim.time() < tmax {
        sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
        if sim.time() >= next {
            next += every;
            for (k, v) in sim.measure(&scene.gauges).into_iter().enumerate() {
                if let GaugeValue::Swl(p) = v {
                    records[k].push((sim.time(), p.z));
                }
            }
        }
    }
    Ok((records, sim.steps()))
}

/// A `scenes::piston_flume` scene with its `<piston>` element replaced by `wavemaker` (another
/// wavemaker on the same mkbound).
pub(crate) fn with_wavemaker(xml: String, wavemaker: &str) -> String {
    let (Some(i), Some(j)) = (xml.find("<piston>"), xml.find("</piston>")) else {
        return xml;
    };
    let mut xml = xml;
    xml.replace_range(i..j + "</piston>".len(), wavemaker);
    xml
}

/// The incident fundamental's height and Kr at a flume's three gauges over `window` (Mansard &
/// Funke; 50 samples a period over whole periods, the fundamental's band 0.5–1.5 / T).
pub(crate) fn incident_wave(
    f: &Flume,
    records: &Records,
    window: (f64, f64),
    period: f64,
) -> Result<(f64, f64), CliError> {
    let n = 100;
    let eta = resample(records, window, n);
    let dt = (window.1 - window.0) / n as f64;
    let sep = surfzone_engine::waves::reflection::separate(
        &f.gauges_x,
        &eta,
        dt,
        f.depth,
        G,
        (Some(0.5 / period), Some(1.5 / period)),
    )
    .map_err(|e| CliError::Other(format!("reflection analysis: {e}")))?;
    Ok((sep.regular_heights().0, sep.kr()))
}

/// A `scenes::piston_flume` scene whose paddle is driven by something else: its `<piston>`
/// element taken out (the mk keeps its `<mvnull>` motion) and `special` put first in `<special>`
/// (a relaxation zone, a multi-layer piston).
pub(crate) fn without_wavemaker(xml: String, special: &str) -> String {
    with_wavemaker(xml, "").replacen("        <special>\n", &format!("        <special>\n{special}"), 1)
}

pub(crate) fn run_flume(scene: &Scene, window: (f64, f64)) -> Result<FlumeRun, CliError> {
    let mut sim = Simulation::new(scene).map_err(CliError::Other)?;
    let m0 = sim.fluid_mass();
    let mut records = vec![Vec::new(); scene.gauges.len()];
    while sim.time() < window.1 {
        sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
        if sim.time() >= window.0 - 0.1 {
            for (k, v) in sim.measure(&scene.gauges).into_iter().enumerate() {
                if let GaugeValue::Swl(p) = v {
                    records[k].push((sim.time(), p.z));
                }
            }
        }
    }
    Ok(FlumeRun {
        records,
        steps: sim.steps(),
        mass: (m0, sim.fluid_mass()),
    })
}

/// Twice the first Fourier amplitude of the steady stream-function wave (Rienecker & Fenton) of
/// crest-to-trough height `height` and period `PERIOD` in `depth`: what the fundamental of a
/// wave of that height is in fully nonlinear theory (below the height for a steep wave).
pub(crate) fn stream_fundamental(depth: f64, height: f64) -> Option<f64> {
    use surfzone_engine::waves::stream::{Given, StreamWave};
    let w = StreamWave::solve(height, depth, Given::Period(PERIOD), 20, G).ok()?;
    let n = 256;
    let a1 = (0..n)
        .map(|i| {
            let x = i as f64 * w.wavelength / n as f64;
            (w.surface(x) - depth) * (w.k * x).cos()
        })
        .sum::<f64>()
        * 2.0
        / n as f64;
    Some(2.0 * a1)
}

/// How a measured sea matches its target series (the same instants).
pub(crate) struct SeaMatch {
    /// 4 std(η) of the measured series.
    pub hm0: f64,
    /// 4 std(η) of the target.
    pub hm0_target: f64,
    /// Pearson's correlation of the two.
    pub correlation: f64,
}

pub(crate) fn sea_match(eta: &[f64], target: &[f64]) -> SeaMatch {
    let n = eta.len().min(target.len()) as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ms, mt) = (mean(eta), mean(target));
    let (mut sss, mut stt, mut sst) = (0.0, 0.0, 0.0);
    for (a, b) in eta.iter().zip(target) {
        sss += (a - ms) * (a - ms);
        stt += (b - mt) * (b - mt);
        sst += (a - ms) * (b - mt);
    }
    SeaMatch {
        hm0: 4.0 * (sss / n).sqrt(),
        hm0_target: 4.0 * (stt / n).sqrt(),
        correlation: sst / (sss * stt).sqrt(),
    }
}
