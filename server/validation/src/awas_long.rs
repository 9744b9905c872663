//! `awas_long`: a long regular-wave run with AWAS, the paddle's drift and the mean level.

use crate::flume::{DEPTH, G, HEIGHT, PERIOD, base_flume, physics};
use crate::report::{Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::Simulation;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::waves::{Paddle, RegularWave};
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Flume};

/// Periods of the long AWAS run.
fn long_periods(mode: Mode) -> f64 {
    if mode == Mode::Full { 100.0 } else { 50.0 }
}

/// The flume of `awas_long`: the regular wave of `waves_regular` from a piston with AWAS and the
/// seed's drift correction (coefstroke 1.8, coefperiod 1, powerfunc 3), 1.5 L of water, a
/// damping zone over the last 0.6 L, a gauge 0.5 L from the paddle. Full: dp = 0.02 m (H/dp =
/// 5), 100 periods; reduced: dp = 0.0325 m (d/dp = 8), 50 periods, coefsound 10 — the coarsest
/// lattice that still carries the wave, since drift is a slow effect that needs the periods
/// more than resolution.
pub fn long_flume(mode: Mode) -> Flume {
    let dp = if mode == Mode::Full { 0.02 } else { 0.0325 };
    let depth = (DEPTH / dp).round() * dp;
    let l = RegularWave::new(depth, PERIOD, HEIGHT, G).wavelength();
    let mut f = Flume {
        awas_drift: Some((1.8, 1.0, 3.0)),
        time_max: long_periods(mode) * PERIOD + 0.01,
        ..base_flume(dp, HEIGHT, PERIOD)
    };
    f.time_out = f.time_max;
    let face = f.piston_face();
    f.length = ((face + 1.5 * l) / dp).ceil() * dp;
    f.damping = Some((face + 0.9 * l, f.length));
    f.gauges_x = vec![face + 0.5 * l];
    f
}

pub fn long_scene_xml(mode: Mode) -> String {
    scenes::piston_flume(&long_flume(mode), &physics(mode))
}

/// `awas_long`: over the last 10 of the run's periods the paddle's mean position stays within
/// 1 % of its stroke of where it started; over the run's second half, after a spin-up as long,
/// the mean water level at the gauge stays within 1 % of the depth (the five window means of
/// that half, 10 periods each in full and 5 reduced, lie within 1 % of the depth of each other);
/// no particle is lost and the mass is exact (the issue's criteria, "a long run (≥ 50 wave
/// periods) with AWAS: mean paddle position and mean water level stay bounded (drift below 1 %
/// of the stroke and of the depth)", the same bounds in both forms).
///
/// History and measurements: `docs/validation/waves.md` (`awas_long`).
pub fn awas_long(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let f = long_flume(mode);
    let xml = scenes::piston_flume(&f, &physics(mode));
    let scene = parse(&xml, "awas_long.xml")?;
    let particles = scene.particles.len();
    let stroke = RegularWave::new(f.depth, PERIOD, HEIGHT, G).stroke(Paddle::Piston);
    let t_end = long_periods(mode) * PERIOD;
    let t_from = t_end - 10.0 * PERIOD;
    let early = (10.0 * PERIOD, 20.0 * PERIOD);
    let damping_start = f.damping.map_or(f64::INFINITY, |d| d.0);
    let (paddle, level, level0, (density, front), steps, mass, excluded) =
        in_pool(threads, || -> Result<_, CliError> {
            use surfzone_engine::Backend;
            let mut sim = Simulation::new(&scene).map_err(CliError::Other)?;
            let m0 = sim.fluid_mass();
            let level0 = match sim.measure(&scene.gauges)[0] {
                GaugeValue::Swl(p) => p.z,
                _ => f64::NAN,
            };
            let (mut paddle, mut level) = (Vec::new(), Vec::new());
            // Once a period: the fluid's mean density and its particles in front of the damping
            // zone, to tell a level that moved from a reading that moved.
            let (mut density, mut front) = (Vec::new(), Vec::new());
            while sim.time() < t_end {
                sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
                let t = sim.time();
                if t >= density.len() as f64 * PERIOD {
                    let p = sim.particles();
                    let (mut rho, mut n, mut ahead) = (0.0, 0usize, 0usize);
                    for i in 0..p.len() {
                        if p.kind[i].is_fluid() {
                            rho += f64::from(p.rho[i]);
                            n += 1;
                            ahead += usize::from(p.pos[i].x < damping_start);
                        }
                    }
                    density.push((t, rho / n.max(1) as f64));
                    front.push((t, ahead as f64));
                }
                if t >= early.0 {
                    paddle.push((t, sim.bodies()[0].applied().x));
                }
                if t >= early.0
                    && let GaugeValue::Swl(p) = sim.measure(&scene.gauges)[0]
                {
                    level.push((t, p.z));
                }
            }
            Ok((
                paddle,
                level,
                level0,
                (density, front),
                sim.steps(),
                (m0, sim.fluid_mass()),
                sim.excluded().len(),
            ))
        })??;
    // Time means over the last 10 periods (records at every step: weight by the step).
    let time_mean = |r: &[(f64, f64)]| {
        let mut num = 0.0;
        for w in r.windows(2) {
            num += 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0);
        }
        num / (r[r.len() - 1].0 - r[0].0)
    };
    let within = |r: &[(f64, f64)], (a, b): (f64, f64)| -> Vec<(f64, f64)> {
        r.iter().copied().filter(|&(t, _)| t >= a && t <= b).collect()
    };
    // The means of a record over `n` equal windows of (a, b).
    let means = |r: &[(f64, f64)], (a, b): (f64, f64), n: usize| -> Vec<f64> {
        let w = (b - a) / n as f64;
        (0..n)
            .map(|k| time_mean(&within(r, (a + k as f64 * w, a + (k + 1) as f64 * w))))
            .collect()
    };
    let rho = |window| means(&density, window, 1)[0];
    let x_mean = time_mean(&within(&paddle, (t_from, t_end)));
    let z_mean = time_mean(&within(&level, (t_from, t_end)));
    let z_early = time_mean(&within(&level, early));
    // The criterion: over the run's second half (after as long a spin-up), the means of its
    // five equal windows (10 periods each in full, 5 reduced) lie within 1 % of the depth of
    // each other.
    let second_half = means(&level, (0.5 * t_end, t_end), 5);
    let spread =
        second_half.iter().fold(f64::MIN, |a, &b| a.max(b)) - second_half.iter().fold(f64::MAX, |a, &b| a.min(b));
    // The 10-period means from period 10 on: the level's and the paddle's (a paddle standing
    // back moves the level with it) in mm, the level's above the still-water reading, and the
    // fluid particles in front of the damping zone. Does the flume drift throughout or settle?
    let decades = long_periods(mode) as usize / 10 - 1;
    let listed = |v: &[f64], scale: f64, offset: f64| -> String {
        v.iter()
            .map(|x| format!("{:+.1}", scale * (x - offset)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let from_10 = (early.0, t_end);
    let metrics = vec![
        metric(
            "mean paddle position / stroke",
            x_mean / stroke,
            0.01,
            &format!(
                "mean {x_mean:+.5} m over periods {}-{}, stroke {stroke:.4} m",
                long_periods(mode) - 10.0,
                long_periods(mode)
            ),
        ),
        metric(
            "mean water level drift / depth",
            spread / f.depth,
            0.01,
            &format!(
                "gauge 0.5 L from the paddle: the second half's five window means {} mm above the still-water reading, spread {:.1} mm; from periods 10-20 ({z_early:.4} m) to the last 10 ({z_mean:.4} m) {:+.2} % of the depth; the still-water reading was {level0:.4} m (offset of the last 10 periods {:+.2} % of the depth); the fluid's mean density {:.2} over periods 10-20, {:.2} over the last 10 kg/m3; 10-period means from period 10 on, mm above the still-water reading: {}; the paddle's, mm: {}; the particles in front of the damping zone: {}",
                listed(&second_half, 1e3, level0),
                1e3 * spread,
                100.0 * (z_mean - z_early) / f.depth,
                100.0 * (z_mean - level0) / f.depth,
                rho(early),
                rho((t_from, t_end)),
                listed(&means(&level, from_10, decades), 1e3, level0),
                listed(&means(&paddle, from_10, decades), 1e3, 0.0),
                listed(&means(&front, from_10, decades), 1.0, 0.0)
            ),
        ),
        metric("fluid particles lost", excluded as f64, 0.0, ""),
        metric("fluid mass change (relative)", (mass.1 - mass.0) / mass.0, 1e-12, ""),
    ];
    Ok(finish(
        "awas_long",
        mode,
        format!(
            "piston with AWAS and drift correction (1.8, 1, 3), H = {HEIGHT} m, T = {PERIOD} s, d = {} m, dp = {} m, {} periods, damping zone over the last 0.6 L; Molteni DDT 0.1",
            f.depth,
            f.dp,
            long_periods(mode)
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}
