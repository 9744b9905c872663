//! `focused`: a focused wave group from `piston_focused` (JONSWAP, Hs 0.04 m, Tp 1.2 s, 40
//! regular components, in d = 0.3 m) along a flume with a damping zone past the focus, against
//! the linear superposition of its own components (`IrregularSea::eta`): where the group
//! focuses (the gauge, of seven 0.3 m apart around xf, with the highest crest), when (the
//! crest's time at xf against the linear sum's), and how high.
//!
//! Full: dp = 0.01 m (the focused crest, 0.037 m, 3.7 dp), coefsound 20: the highest crest
//! within 0.2 Lp of xf and its time within 0.15 Tp (nonlinearity moves a focus of this
//! steepness, k_p A ≈ 0.1, downstream and earlier by a fraction of a wavelength and a period:
//! Baldock et al. 1996), the crest within 15 % of the linear sum (the flume studies'
//! dissipation over the 3 m, `docs/validation/wave_decay.md`, and the 2nd-order crest rise of a
//! few per cent). Reduced (CI): xf = 2 m, dp = 0.02 m (crest 1.9 dp), coefsound 10: within
//! 0.5 Lp and 0.3 Tp, the crest within 40 %: the short components, 5 to 10 dp long, are damped
//! and slowed by the coarse lattice (numerical dissipation and dispersion), and they carry the
//! focus, which moves downstream (+0.34 Lp at xf = 3 m); the full resolution holds 0.2 Lp. The
//! run ends a period after the linear focus.

use crate::flume::{base_flume, physics, swl_records, with_wavemaker};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::wavemakers::paddle::PaddleSea;
use surfzone_service::error::CliError;
use surfzone_service::scenes::piston_flume;

const DEPTH: f64 = 0.3;
const HS: f64 = 0.04;
const TP: f64 = 1.2;
/// Gauges from the focus point, 0.3 m apart.
const OFFSETS: [f64; 7] = [-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9];

/// The focus point from the paddle: 3 m (full), 2 m (reduced, a shorter run).
fn xf(mode: Mode) -> f64 {
    if mode == Mode::Full { 3.0 } else { 2.0 }
}

fn setup(mode: Mode) -> (String, Vec<f64>, f64) {
    let dp = if mode == Mode::Full { 0.01 } else { 0.02 };
    let xf = xf(mode);
    let mut f = base_flume(dp, HS, TP);
    f.depth = DEPTH;
    f.awas = false;
    let face = f.piston_face();
    f.gauges_x = OFFSETS.iter().map(|o| face + xf + o).collect();
    f.length = ((face + xf + 3.0) / dp).ceil() * dp;
    f.damping = Some((face + xf + 1.2, f.length));
    f.gauge_dt = 0.01;
    f.time_max = 14.0;
    f.time_out = f.time_max;
    let xml = piston_flume(&f, &physics(mode));
    let focused = format!(
        r#"<piston_focused>
                    <mkbound value="1" />
                    <start value="0" />
                    <depth value="{DEPTH}" />
                    <pistondir x="1" y="0" z="0" />
                    <spectrum value="jonswap" />
                    <discretization value="regular" />
                    <waves value="40" />
                    <waveheight value="{HS}" />
                    <waveperiod value="{TP}" />
                    <xf value="{xf}" />
                    <fphase value="0" />
                    <maxwaveh nwaves="1000" />
                </piston_focused>"#
    );
    (
        with_wavemaker(xml, &focused),
        OFFSETS.iter().map(|o| xf + o).collect(),
        face,
    )
}

pub fn focused_scene_xml(mode: Mode) -> String {
    setup(mode).0
}

pub fn focused(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let (xml, xs, _) = setup(mode);
    let xf = xf(mode);
    let mut scene = parse(&xml, "focused.xml")?;
    let PaddleSea::Irregular { sea, .. } = &scene.wave_paddles[0].sea else {
        return Err(CliError::Other("focused: the wavemaker is not an irregular sea".into()));
    };
    // The linear focus: the time of the components' highest sum at xf.
    let (mut tf, mut crest_lin) = (0.0, f64::NEG_INFINITY);
    for k in 0..=(scene.params.time_max / 0.001) as usize {
        let t = k as f64 * 0.001;
        let e = sea.eta(xf, t);
        if e > crest_lin {
            (tf, crest_lin) = (t, e);
        }
    }
    // Until the group has passed the last gauge: a period after the focus.
    let tmax = tf + TP;
    scene.params.time_max = tmax;
    let (records, steps) = in_pool(threads, || swl_records(&scene, tmax, 0.01))??;
    // Each gauge's crest above its still level (the mean over the first second).
    let crests: Vec<(f64, f64)> = records
        .iter()
        .map(|r| {
            let still: Vec<f64> = r.iter().filter(|(t, _)| *t < 1.0).map(|p| p.1).collect();
            let level = still.iter().sum::<f64>() / still.len().max(1) as f64;
            r.iter()
                .map(|&(t, z)| (t, z - level))
                .fold((0.0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
        })
        .collect();
    let at = (0..crests.len())
        .max_by(|&a, &b| crests[a].1.total_cmp(&crests[b].1))
        .unwrap_or(0);
    let centre = OFFSETS.iter().position(|o| *o == 0.0).unwrap_or(2);
    let full = mode == Mode::Full;
    let lp = surfzone_engine::waves::RegularWave::new(DEPTH, TP, HS, crate::flume::G).wavelength();
    let (place_limit, t_limit, a_limit) = if full { (0.2, 0.15, 0.15) } else { (0.5, 0.3, 0.40) };
    let metrics = vec![
        metric(
            "focus place: shift from xf (in Lp)",
            (xs[at] - xf) / lp,
            place_limit,
            &format!(
                "the highest crest {:.4} m at x = {} m from the paddle (gauges 0.3 m apart; xf = {xf} m, Lp = {lp:.3} m)",
                crests[at].1, xs[at]
            ),
        ),
        metric(
            "focus time error at xf (in Tp)",
            (crests[centre].0 - tf) / TP,
            t_limit,
            &format!("crest at t = {:.3} s, the linear sum's at {tf:.3} s", crests[centre].0),
        ),
        metric(
            "crest at xf against the linear sum (relative)",
            crests[centre].1 / crest_lin - 1.0,
            a_limit,
            &format!("{:.4} m against {crest_lin:.4} m", crests[centre].1),
        ),
    ];
    Ok(finish(
        "focused",
        mode,
        format!(
            "piston_focused, JONSWAP Hs {HS} m, Tp {TP} s, 40 regular components, d = {DEPTH} m, xf = {xf} m, dp = {} m; damping zone from xf + 1.2 m; DBC walls, Symplectic, Wendland, artificial visco 0.01, Molteni DDT 0.1",
            scene.dp
        ),
        metrics,
        wall,
        scene.particles.len(),
        steps,
    ))
}
