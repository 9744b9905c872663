//! `solitary`: a solitary wave from DualSPHysics's `piston_solitary` (Boussinesq's theory,
//! Goring's paddle path) along a flat flume: its crest height at each gauge against the target,
//! and its celerity, from the crest's arrival times, against √(g (d + H)) (Rayleigh and
//! Boussinesq; KdV's √(g d)(1 + H/2d) is 1.6 % lower here).
//!
//! The flume: still water d = 0.2 m, H = 0.06 m (H/d = 0.3), the paddle's face at 0, gauges
//! 1, 2, 3 and 4 m away. Full: dp = 0.01 m (H/dp 6), coefsound 20, the crest within 10 % of H at
//! every gauge (the dissipation of the flume studies at H/dp 5–10, −2 to −8 % a wavelength,
//! `docs/validation/wave_decay.md`; a solitary wave is a wavelength or so long) and the
//! celerity within 3 % (the theories' spread at this H/d, Rayleigh's and Boussinesq's
//! celerities against KdV's, is under 2 %). Reduced (CI): dp = 0.02 m (H/dp 3), coefsound 10,
//! gauges at 1 and 2 m; the crest within 25 % (H/dp 3 loses height faster, by the same
//! studies) and the celerity within 6 % (its arrival times, one sample every 0.01 s over a
//! crossing of 0.6 s, carry the coarse surface's wobble).

use crate::flume::{G, base_flume, physics, swl_records, with_wavemaker};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::wavemakers::solitary::{SolitaryTheory, SolitaryWave};
use surfzone_service::error::CliError;
use surfzone_service::scenes::piston_flume;

const DEPTH: f64 = 0.2;
const HEIGHT: f64 = 0.06;

/// The scene, the gauges' distances from the paddle and the run's end.
fn setup(mode: Mode) -> (String, Vec<f64>, f64) {
    let full = mode == Mode::Full;
    let dp = if full { 0.01 } else { 0.02 };
    let mut f = base_flume(dp, HEIGHT, 2.0);
    f.depth = DEPTH;
    f.awas = false;
    let face = f.piston_face();
    let gauges: Vec<f64> = if full { vec![1.0, 2.0, 3.0, 4.0] } else { vec![1.0, 2.0] };
    f.gauges_x = gauges.iter().map(|g| face + g).collect();
    f.length = ((face + gauges.last().unwrap_or(&1.0) + 1.5) / dp).ceil() * dp;
    let wave = SolitaryWave {
        height: HEIGHT,
        depth: DEPTH,
        g: G,
        theory: SolitaryTheory::Boussinesq,
    };
    // Until the wave's back (half its duration behind the crest) has passed the last gauge.
    f.time_max = wave.duration() + gauges.last().unwrap_or(&1.0) / wave.celerity();
    f.time_out = f.time_max;
    f.gauge_dt = 0.01;
    let xml = piston_flume(&f, &physics(mode));
    // The flume's regular piston, replaced by the solitary one on the same mkbound.
    let solitary = format!(
        r#"<piston_solitary>
                    <mkbound value="1" />
                    <theory value="2" />
                    <start value="0" />
                    <depth value="{DEPTH}" />
                    <pistondir x="1" y="0" z="0" />
                    <waveheight value="{HEIGHT}" />
                </piston_solitary>"#
    );
    (
        with_wavemaker(xml, &solitary),
        f.gauges_x.iter().map(|x| x - face).collect(),
        f.time_max,
    )
}

pub fn solitary_scene_xml(mode: Mode) -> String {
    setup(mode).0
}

/// The crest of a gauge's series: its height above the gauge's own still level (the mean before
/// the wave, t < 0.3 s) and its time, the η-weighted mean time of the samples above half the
/// crest (a solitary wave's crest is flat over several samples; its mid-time is steadier than
/// the highest sample's).
fn crest(rec: &[(f64, f64)]) -> (f64, f64) {
    let still: Vec<f64> = rec.iter().filter(|(t, _)| *t < 0.3).map(|p| p.1).collect();
    let level = still.iter().sum::<f64>() / still.len().max(1) as f64;
    let top = rec.iter().map(|p| p.1 - level).fold(f64::NEG_INFINITY, f64::max);
    let (mut sw, mut swt) = (0.0, 0.0);
    for &(t, z) in rec {
        let eta = z - level;
        if eta > 0.5 * top {
            sw += eta;
            swt += eta * t;
        }
    }
    (swt / sw, top)
}

pub fn solitary(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let (xml, xs, tmax) = setup(mode);
    let scene = parse(&xml, "solitary.xml")?;
    let (records, steps) = in_pool(threads, || swl_records(&scene, tmax, 0.01))??;
    let crests: Vec<(f64, f64)> = records.iter().map(|r| crest(r)).collect();
    // Celerity: the least-squares slope of gauge distance against crest time.
    let n = xs.len() as f64;
    let (mt, mx) = (crests.iter().map(|c| c.0).sum::<f64>() / n, xs.iter().sum::<f64>() / n);
    let (mut sxt, mut stt) = (0.0, 0.0);
    for (c, x) in crests.iter().zip(&xs) {
        sxt += (c.0 - mt) * (x - mx);
        stt += (c.0 - mt) * (c.0 - mt);
    }
    let celerity = sxt / stt;
    let theory = (G * (DEPTH + HEIGHT)).sqrt();
    let full = mode == Mode::Full;
    let (h_limit, c_limit) = if full { (0.10, 0.03) } else { (0.25, 0.06) };
    let mut metrics: Vec<_> = crests
        .iter()
        .zip(&xs)
        .map(|(c, x)| {
            metric(
                &format!("crest height error at {x:.1} m (relative)"),
                c.1 / HEIGHT - 1.0,
                h_limit,
                &format!(
                    "crest {:.4} m above the gauge's still level at t = {:.3} s, target H = {HEIGHT} m",
                    c.1, c.0
                ),
            )
        })
        .collect();
    metrics.push(metric(
        "celerity error (relative)",
        celerity / theory - 1.0,
        c_limit,
        &format!("{celerity:.4} m/s from the crests' arrival times, against sqrt(g (d + H)) = {theory:.4} m/s"),
    ));
    Ok(finish(
        "solitary",
        mode,
        format!(
            "piston_solitary (Boussinesq, Goring's paddle), H = {HEIGHT} m on d = {DEPTH} m, dp = {} m, gauges at {xs:?} m from the paddle; DBC walls, Symplectic, Wendland, artificial visco 0.01, Molteni DDT 0.1",
            scene.dp
        ),
        metrics,
        wall,
        scene.particles.len(),
        steps,
    ))
}
