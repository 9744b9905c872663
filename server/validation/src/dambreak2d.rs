//! `dambreak2d`: a 2D dam break on a dry bed, the surge front against Koshizuka & Oka (1996).

use crate::reference::{
    KOSHIZUKA_OKA_1996, MARTIN_MOYCE_1952_A225, MARTIN_MOYCE_1952_A1125, interpolate, interpolate_within,
};
use crate::report::{Case, Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::{Scene, Simulation};
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Physics};

/// The dam break of DualSPHysics's Val2D case (column a = 1 m wide, 2 m high, tank 4 m; walls
/// thick enough to hold the kernel support), run to T = 3, with the front measured as
/// DualSPHysics's Val2D measures it: a horizontal SWL gauge 0.03 a above the bed. Full: dp = 0.01
/// (a/dp = 100, Val2D's resolution). Reduced (CI): dp = 0.02 (a/dp = 50), with the same 20 %
/// bound: DualSPHysics 4.2 with Val2D's own settings (one-layer walls, Verlet, α = 0.02,
/// DeltaSPH 0.1) gives −4.9 % to +17.1 % at this dp with this gauge (measured here).
///
/// History and measurements: `docs/validation/dambreak.md` (`dambreak_case`).
pub fn dambreak_case(mode: Mode) -> Case {
    dambreak_case_at(dambreak_dp(mode), &dambreak_physics())
}

/// The validation's resolution: dp 0.01 (full) or 0.02 (reduced) for a = 1 m.
pub fn dambreak_dp(mode: Mode) -> f64 {
    if mode == Mode::Full { 0.01 } else { 0.02 }
}

/// The validation's physics: DualSPHysics's defaults here (Symplectic, Wendland, artificial
/// viscosity 0.01, Fourtakas's diffusion 0.1, coefh 1.0, coefsound 20) with no-slip mDBC walls
/// (`Boundary` 2, `SlipMode` 2, wall viscosity as the fluid's).
pub fn dambreak_physics() -> Physics {
    Physics {
        boundary: 2,
        slip_mode: 2,
        ..Physics::default()
    }
}

/// The validation's dam break at any `dp` (the same column, tank and gauge) with the given
/// physics, for resolution and wall studies (`studies/front_convergence`, `dsph_front`).
pub fn dambreak_case_at(dp: f64, physics: &Physics) -> Case {
    let a = 1.0;
    let g: f64 = 9.81;
    let t_end = 3.0 / (2.0 * g / a).sqrt();
    // DualSPHysics's Val2D measures the front with a horizontal SWL gauge at z = 0.03 m for
    // a = 1 m: the same instrument at every resolution.
    let z = 0.03 * a;
    let gauge = format!(
        r#"                <swl name="front">
                    <computedt value="0" />
                    <pointdp coefdp="0.5" />
                    <point0 x="{x0}" y="0" z="{z}" />
                    <point2 x="{x2}" y="0" z="{z}" />
                </swl>"#,
        x0 = -0.5 * dp,
        x2 = 4.0 * a + 0.5 * dp,
    );
    let xml = scenes::dam_break(a, 4.0 * a, dp, None, physics, t_end, t_end, &gauge);
    Case { xml, dp, t_end, a }
}

/// A dam break run to `t_end` with its front read every step from the scene's first gauge
/// (the validation's SWL gauge).
pub struct FrontRun {
    /// (t, x of the front).
    pub series: Vec<(f64, f64)>,
    pub steps: u64,
    /// Fluid mass at the start and the end, kg.
    pub mass: (f64, f64),
    pub excluded: usize,
}

/// Runs `scene` (in the caller's thread pool) to `t_end`, reading the front every step.
pub fn run_front(scene: &Scene, t_end: f64) -> Result<FrontRun, CliError> {
    let mut sim = Simulation::new(scene).map_err(CliError::Other)?;
    let m0 = sim.fluid_mass();
    let mut series = Vec::new();
    while sim.time() < t_end {
        sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
        if let GaugeValue::Swl(p) = sim.measure(&scene.gauges)[0] {
            series.push((sim.time(), p.x));
        }
    }
    Ok(FrontRun {
        series,
        steps: sim.steps(),
        mass: (m0, sim.fluid_mass()),
        excluded: sim.excluded().len(),
    })
}

pub fn dambreak2d(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let Case { xml, dp, t_end, a } = dambreak_case(mode);
    let scene = parse(&xml, "dambreak2d.xml")?;
    let particles = scene.particles.len();
    let FrontRun {
        series,
        steps,
        mass,
        excluded,
    } = in_pool(threads, || run_front(&scene, t_end))??;
    let mut metrics = Vec::new();
    let mut worst: f64 = 0.0;
    for f in front_errors(&series, a) {
        worst = if f.error.abs() > worst.abs() { f.error } else { worst };
        // Martin & Moyce's fronts beside Koshizuka & Oka's, where their series reach: context
        // for the figure, not a second bound.
        let mm: Vec<String> = [MARTIN_MOYCE_1952_A225, MARTIN_MOYCE_1952_A1125]
            .iter()
            .filter_map(|s| interpolate_within(s, f.t_nondim))
            .map(|z| format!("{z:.3} ({:+.1} %)", 100.0 * (f.z_sph - z) / z))
            .collect();
        let mm = if mm.is_empty() {
            String::new()
        } else {
            format!("; Martin & Moyce 1952 (a = 2.25, 1.125 in): {}", mm.join(", "))
        };
        metrics.push(metric(
            &format!("front error at T = {}", f.t_nondim),
            f.error,
            0.20,
            &format!("Z_sph = {:.3}, Z_exp = {}{mm}", f.z_sph, f.z_exp),
        ));
    }
    metrics.push(metric(
        "fluid mass change (relative)",
        (mass.1 - mass.0) / mass.0,
        1e-12,
        &format!("{excluded} particles excluded"),
    ));
    Ok(finish(
        "dambreak2d",
        mode,
        format!(
            "a = {a} m, dp = {dp} m (a/dp = {}), no-slip mDBC walls (SlipMode 2), Symplectic, Wendland, artificial visco 0.01, Fourtakas DDT 0.1, coefh 1.0, T <= 3; worst front error {:+.1} %",
            a / dp,
            worst * 100.0
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}

/// A dam-break front against one of Koshizuka & Oka's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontError {
    /// T = t·sqrt(2g/a).
    pub t_nondim: f64,
    /// Z = x/a, simulated and measured.
    pub z_sph: f64,
    pub z_exp: f64,
    /// (Z_sph − Z_exp)/Z_exp.
    pub error: f64,
}

/// A front series (t, x) against Koshizuka & Oka (1996) at each of their points with
/// 0 < T ≤ 3, for a column `a` wide.
pub fn front_errors(series: &[(f64, f64)], a: f64) -> Vec<FrontError> {
    let g: f64 = 9.81;
    KOSHIZUKA_OKA_1996
        .iter()
        .filter(|(tt, _)| *tt > 0.0 && *tt <= 3.0)
        .map(|&(tt, z_exp)| {
            let z_sph = interpolate(series, tt / (2.0 * g / a).sqrt()) / a;
            FrontError {
                t_nondim: tt,
                z_sph,
                z_exp,
                error: (z_sph - z_exp) / z_exp,
            }
        })
        .collect()
}
