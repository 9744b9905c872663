//! `surfzone validate NAME [--full]`: physics checks against analytical values and experiments.
//! Each has a full form (the figure quoted in reports) and a reduced form that CI runs, with
//! the resolution, duration and tolerance of each written beside it.

use crate::error::CliError;
use crate::scenes::{self, Physics};
use serde::Serialize;
use std::path::Path;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::{Scene, Simulation};

/// Koshizuka & Oka (1996) surge front, as digitised in pypr/pysph (`shared/reference`):
/// (T = t·sqrt(2g/a), Z = x_front/a).
pub const KOSHIZUKA_OKA_1996: &[(f64, f64)] = &[
    (0.0, 1.000),
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312–324, doi:10.1098/rsta.1952.0007: the
/// surge front of the same column (n² = 2) in their two sizes, a = 2.25 in and a = 1.125 in
/// (their Fig. 3 as digitised in pypr/pysph, `pysph/examples/db_exp_data.py`): (T, Z) as for
/// [`KOSHIZUKA_OKA_1996`]. The second experiment on this geometry shows how far the measured
/// fronts themselves differ: at T = 2.72 they give Z = 3.24 and 3.37 where Koshizuka & Oka's
/// gives 3.00.
pub const MARTIN_MOYCE_1952_A225: &[(f64, f64)] = &[
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
    (4.034, 4.944),
];
/// See [`MARTIN_MOYCE_1952_A225`]; the smaller column, a = 1.125 in.
pub const MARTIN_MOYCE_1952_A1125: &[(f64, f64)] = &[
    (0.849, 1.245),
    (1.212, 1.443),
    (1.602, 1.884),
    (2.283, 2.689),
    (2.950, 3.728),
    (3.598, 4.528),
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Reduced,
    Full,
}

/// One measured figure and the bound it must respect.
#[derive(Debug, Clone, Serialize)]
pub struct Metric {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    pub passed: bool,
    pub note: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub name: String,
    pub mode: String,
    pub setup: String,
    pub metrics: Vec<Metric>,
    pub passed: bool,
    pub wall_s: f64,
    pub particles: usize,
    pub steps: u64,
}

pub struct Validation {
    pub name: &'static str,
    pub about: &'static str,
    pub run: fn(Mode, usize) -> Result<Report, CliError>,
    /// The scene the validation runs, as case XML (for `--write-scene`).
    pub scene: fn(Mode) -> String,
}

pub const ALL: &[Validation] = &[
    Validation {
        name: "dambreak2d",
        about: "2D dam break on a dry bed: surge front vs Koshizuka & Oka (1996) for T <= 3 (20 %)",
        run: dambreak2d,
        scene: |m| dambreak_case(m).xml,
    },
    Validation {
        name: "hydrostatic2d",
        about: "2D still-water tank: bed pressure within 2 % of hydrostatic, speed below 1e-3 sqrt(g d)",
        run: |m, t| hydrostatic(m, t, false),
        scene: |m| hydrostatic_case(m, false).xml,
    },
    Validation {
        name: "hydrostatic3d",
        about: "3D still-water tank: bed pressure within 2 % of hydrostatic, speed below 1e-3 sqrt(g d)",
        run: |m, t| hydrostatic(m, t, true),
        scene: |m| hydrostatic_case(m, true).xml,
    },
    Validation {
        name: "waves_regular",
        about: "piston flume, regular waves: incident H within 3 % (H/dp 10), Kr < 5 % with AWAS + damping, >= 3x without",
        run: crate::validate_waves::waves_regular,
        scene: crate::validate_waves::scene_xml,
    },
    Validation {
        name: "waves_flap",
        about: "flap flume (hinge on the bed), H = 0.08 m: incident H within 3 % (dp 0.008, H/dp 10), Kr < 5 % with AWAS + damping, >= 3x without",
        run: crate::validate_waves::waves_flap,
        scene: crate::validate_waves::flap_scene_xml,
    },
    Validation {
        name: "waves_irregular",
        about: "piston flume, JONSWAP with AWAS: gauge Hm0 within 7 % of the components' linear series, correlation >= 0.9",
        run: crate::validate_waves::waves_irregular,
        scene: crate::validate_waves::irregular_scene_xml,
    },
    Validation {
        name: "waves_decay",
        about: "piston flume, regular waves: with mDBC the height at 5 L within 5 % (H/dp 10), and less loss than DBC",
        run: crate::validate_waves::waves_decay,
        scene: crate::validate_waves::decay_scene_xml,
    },
    Validation {
        name: "inout_waves",
        about: "open boundaries: Stokes waves from an inlet to an absorbing outlet, 2 L box: H and eta RMSE within 4 %, Kr <= 4 %, mean level drift < dp/2",
        run: crate::validate_inout::inout_waves,
        scene: crate::validate_inout::waves_scene_xml,
    },
    Validation {
        name: "inout_waves_airy",
        about: "open boundaries: Airy waves (kh 1.37, H/L 0.016) from an inlet to an absorbing outlet, 2 L box: H and eta RMSE (vs linear theory) within 4 %, Kr <= 4 %, mean level drift < dp/2",
        run: crate::validate_inout::inout_waves_airy,
        scene: crate::validate_inout::airy_scene_xml,
    },
    Validation {
        name: "inout_jonswap",
        about: "open boundaries: a JONSWAP sea from an inlet to an absorbing outlet, 2 L box: Hm0 at the middle within 7 % of the target series",
        run: crate::validate_inout::inout_jonswap,
        scene: crate::validate_inout::jonswap_scene_xml,
    },
    Validation {
        name: "coupled_oneway",
        about: "coupling over gRPC: the stub's regular wave (kh 0.96) through a coupled inlet; SPH gauges' height within 5 %, phase within 0.05 T",
        run: |m, t| crate::validate_coupled::coupled(crate::demo::Case::Oneway, crate::demo::Transport::Grpc, m, t),
        scene: |m| crate::validate_coupled::scene(crate::demo::Case::Oneway, m),
    },
    Validation {
        name: "coupled_reflecting",
        about: "two-way coupling over gRPC: an SPH box ending at a wall; the stub sees Kr >= 0.8 (only the feedback makes it)",
        run: |m, t| crate::validate_coupled::coupled(crate::demo::Case::Reflecting, crate::demo::Transport::Grpc, m, t),
        scene: |m| crate::validate_coupled::scene(crate::demo::Case::Reflecting, m),
    },
    Validation {
        name: "coupled_absorbing",
        about: "two-way coupling over gRPC: an SPH box ending in an absorbing outlet; the stub sees Kr < 5 %",
        run: |m, t| crate::validate_coupled::coupled(crate::demo::Case::Absorbing, crate::demo::Transport::Grpc, m, t),
        scene: |m| crate::validate_coupled::scene(crate::demo::Case::Absorbing, m),
    },
    Validation {
        name: "coupled_oneway_zenoh",
        about: "the one-way case with its windows over zenoh",
        run: |m, t| crate::validate_coupled::coupled(crate::demo::Case::Oneway, crate::demo::Transport::Zenoh, m, t),
        scene: |m| crate::validate_coupled::scene(crate::demo::Case::Oneway, m),
    },
    Validation {
        name: "coupled_reflecting_zenoh",
        about: "the reflecting case with its windows over zenoh",
        run: |m, t| {
            crate::validate_coupled::coupled(crate::demo::Case::Reflecting, crate::demo::Transport::Zenoh, m, t)
        },
        scene: |m| crate::validate_coupled::scene(crate::demo::Case::Reflecting, m),
    },
    Validation {
        name: "coupled_absorbing_zenoh",
        about: "the absorbing case with its windows over zenoh",
        run: |m, t| crate::validate_coupled::coupled(crate::demo::Case::Absorbing, crate::demo::Transport::Zenoh, m, t),
        scene: |m| crate::validate_coupled::scene(crate::demo::Case::Absorbing, m),
    },
    Validation {
        name: "awas_long",
        about: "piston with AWAS over 50 (full 100) periods: mean paddle position and water level drift below 1 %, no particle loss",
        run: crate::validate_waves::awas_long,
        scene: crate::validate_waves::long_scene_xml,
    },
];

pub fn find(name: &str) -> Result<&'static Validation, CliError> {
    ALL.iter().find(|v| v.name == name).ok_or_else(|| {
        let names: Vec<&str> = ALL.iter().map(|v| v.name).collect();
        CliError::BadInput(format!("no validation named '{name}' (known: {})", names.join(", ")))
    })
}

pub(crate) fn metric(name: &str, value: f64, limit: f64, note: &str) -> Metric {
    Metric {
        name: name.into(),
        value,
        limit,
        passed: value.abs() <= limit,
        note: note.into(),
    }
}

pub(crate) fn parse(xml: &str, name: &str) -> Result<Scene, CliError> {
    Ok(Scene::from_xml(xml, name)?)
}

pub(crate) fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> Result<T, CliError> {
    let pool = crate::run::thread_pool(Some(threads))?;
    Ok(pool.install(f))
}

/// A generated case and the numbers its checks need.
pub struct Case {
    pub xml: String,
    pub dp: f64,
    pub t_end: f64,
    pub a: f64,
}

/// The dam break of DualSPHysics's Val2D case (column a = 1 m wide, 2 m high, tank 4 m; walls
/// thick enough to hold the kernel support), run to T = 3, with the front measured as
/// DualSPHysics's Val2D measures it: a horizontal SWL gauge 0.03 a above the bed. Full: dp = 0.01
/// (a/dp = 100, Val2D's resolution). Reduced (CI): dp = 0.02 (a/dp = 50), with the same 20 %
/// bound: DualSPHysics 4.2 with Val2D's own settings (one-layer walls, Verlet, α = 0.02,
/// DeltaSPH 0.1) gives −4.9 % to +17.1 % at this dp with this gauge (measured here).
///
/// The walls are mDBC ([`dambreak_physics`]) since 2026-12-15. DBC keeps the fluid off its wall
/// by a gap wider than the wall's own dp/2, which a bed does not have; removing that gap is what
/// mDBC is for (English et al. 2021, the module `sph::mdbc`). With mDBC every point is nearer the
/// experiment (`examples/front_convergence`, 2026-12-15): at dp 0.02 −0.6 … +16.0 % (DBC
/// −5.1 … +18.7 %), at dp 0.01 −0.7 … +20.2 % (DBC +0.1 … +21.9 %), at dp 0.005 −1.4 … +20.0 %
/// (DBC −0.8 … +21.3 %), all with `SlipMode` 1, whose walls lend the viscous term their own
/// velocity (zero).
///
/// Since 2026-12-16 the walls are no-slip (`SlipMode` 2, DualSPHysics 5.4's mDBC2: the wall
/// lends the viscous term the tangential part of 2 v_wall − v_ghost, the fluid's velocity at its
/// ghost mirrored about the wall's). The experiment's bed is a no-slip wall, and this is the wall
/// that grows one: on Stokes's first problem (`tests/mdbc.rs`) its velocity profile is within
/// 2.0 % of U of the exact one, where `SlipMode` 1's is 8.2 % off and free slip (3) 93 %.
/// The front (2026-12-16): dp 0.02 −0.8 … +18.7 % (the reduced form), dp 0.01 −0.6 … +19.3 %
/// (the full form; Z 3.582 at T = 2.72, the bound's 3.604), dp 0.005 −1.4 … +19.6 % (Z 3.591;
/// `front_convergence --slip 2`, 3099 s): converged inside the bound. With DualSPHysics's rule
/// that a wall with a dry ghost leaves the fluid's sums (since dropped, `sph::mdbc`) they were
/// +18.6, +19.7 and +19.7 %. Free slip (`SlipMode` 3) at dp 0.02: −0.5 … +22.3 %.
/// At dp 0.02 the no-slip front is ahead of `SlipMode` 1's (mDBC2's density rule differs), at
/// dp 0.01 behind it, and it moves less with dp (+0.6 points from 0.02 to 0.01, against +4.2).
///
/// On this case with DBC and Molteni's diffusion on both codes (`examples/dsph_front`,
/// 2026-12-14) DualSPHysics 4.2 gives −3.4 … +18.0 % at dp 0.02 and −0.0 … +21.7 % at dp 0.01,
/// where surfzone gives −5.1 … +19.0 % and +0.1 … +21.9 %: the two codes' fronts agree within
/// 0.2 % of Z at every point. The experiments themselves differ by far more than any of these
/// fronts' distance to the bound: at T = 2.72 Martin & Moyce's two columns of this shape ran to Z = 3.24 and 3.37
/// where Koshizuka & Oka's ran to 3.00 ([`MARTIN_MOYCE_1952_A225`]; the report prints them
/// beside each point), and Koshizuka & Oka's own MPS computation in the same paper gives 3.65
/// there (pysph's digitisation), +22 % on their experiment.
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
/// physics, for resolution and wall studies (`examples/front_convergence`, `dsph_front`).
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

/// Linear interpolation in a table of (T, Z), `None` outside its range.
pub fn interpolate_within(s: &[(f64, f64)], t: f64) -> Option<f64> {
    let (first, last) = (s.first()?.0, s.last()?.0);
    (first..=last).contains(&t).then(|| interpolate(s, t))
}

/// Linear interpolation in a time series (clamped at the ends).
fn interpolate(s: &[(f64, f64)], t: f64) -> f64 {
    match s.iter().position(|(ti, _)| *ti >= t) {
        None => s.last().map(|p| p.1).unwrap_or(f64::NAN),
        Some(0) => s[0].1,
        Some(i) => {
            let (t0, x0) = s[i - 1];
            let (t1, x1) = s[i];
            x0 + (x1 - x0) * (t - t0) / (t1 - t0)
        }
    }
}

/// Still water settling in a tank with DBC walls. The bed pressure is the mean Tait pressure of
/// the fluid within 3 dp of the bed in the middle third of the tank, compared with ρ0 g (d − z̄),
/// the hydrostatic pressure at those particles' mean height z̄ above the bed (the particles sit
/// 1–3 dp above the bed, so ρ0 g d itself would be 4–12 % off by geometry alone); the free
/// surface is dp/2 above the top layer and the wall surface dp/2 above the bed particles, so
/// d = 0.5 m is the water between them. Run for 40·sqrt(d/g) (the reduced 3D tank 35, the
/// reduced 2D tank 30; the issue asks for at least 20): 2D d = 0.5 m, dp d/50 (full) or d/25
/// (reduced); 3D d = 0.3 m, dp d/20 or d/10.
pub fn hydrostatic_case(mode: Mode, three_d: bool) -> Case {
    let (d, layers) = match (three_d, mode) {
        (false, Mode::Full) => (0.5, 50.0),
        (false, Mode::Reduced) => (0.5, 25.0),
        (true, Mode::Full) => (0.3, 20.0),
        (true, Mode::Reduced) => (0.3, 10.0),
    };
    let dp = d / layers;
    let g: f64 = 9.81;
    // A lattice start rearranges into a disordered packing between about 10 and 25 sqrt(d/g)
    // and then settles; 40 sqrt(d/g) (the issue asks for at least 20) sees it settled. The
    // reduced 3D tank stops at 35: its largest speed there is 0.61e-3 sqrt(g d), on its plateau
    // (1.04, 0.74, 0.61, 0.58, 0.59e-3 at 30, 32.5, 35, 37.5, 40 sqrt(d/g); 2026-12-14), and it
    // is the longest test in CI.
    //
    // The reduced 2D tank stops at 30: its largest speed falls below the criterion from 25 on
    // and is on its plateau from 30 (at 20, 22.5, 25, 27.5, 30, 32.5, 35, 37.5, 40 sqrt(d/g):
    // 2.1, 1.1, 0.86, 0.58, 0.42, 0.45, 0.38, 0.31, 0.36e-3 sqrt(g d); snapshots of
    // `--write-scene`'s scene, 2026-12-15).
    let t_end = match (three_d, mode) {
        (_, Mode::Full) => 40.0,
        (true, Mode::Reduced) => 35.0,
        (false, Mode::Reduced) => 30.0,
    } * (d / g).sqrt();
    let length = if three_d { d } else { 2.0 * d };
    // 3D uses DualSPHysics's 3D smoothing length h = 1.5 dp (coefh 0.866025), as its 3D dam
    // break does; 2D uses coefh 1.0 as Val2D.
    //
    // 3D walls are mDBC (DualSPHysics 5's modified DBC). With DBC the 3D tank keeps its bed
    // pressure (+0.9 %) but not the residual-speed criterion: the free-surface particles next to
    // the walls, where DBC's wall particles above the water gain density from the fluid below
    // them, drift along the walls at 3–4 mm/s, 2.3e-3 sqrt(g d) after 40 sqrt(d/g) (10 layers,
    // measured here; `--write-scene` and Boundary 1 reproduce it). mDBC's wall densities follow
    // the fluid's, and the drift is 5.9e-4 sqrt(g d) on the same tank. The full form (20 layers)
    // does not settle by 40 sqrt(d/g) with either wall: mDBC 5.8e-3 sqrt(g d) (10 mm/s; bed
    // pressure +0.9 %, 2026-12-13, 1873 s), DBC 2.8e-3 sqrt(g d) (the same scene with Boundary 1,
    // `surfzone run`, 858 s). In 2D DBC settles below the criterion (4.3e-4 sqrt(g d)).
    // Snapshots every 2.5 sqrt(d/g) of the 20-layer mDBC tank (2026-12-14): the largest speed
    // stays at 4–7e-3 sqrt(g d) from 5 to 25 sqrt(d/g), carried by particles in the bulk and
    // next to the bed (still rearranging); from 35 sqrt(d/g) the fastest is a surface particle
    // next to a side wall, speeding up (2.7, 3.4, 4.0, 5.8e-3 at 32.5–40 sqrt(d/g)). The
    // 10-layer tank falls from 2.6e-2 to 5.9e-4 over the same times.
    //
    // Since 2026-12-15 the mDBC walls hold ρ0 or more (`sph::mdbc`, as DualSPHysics's
    // integrator holds every wall): walls next to the surface took densities below ρ0 from their
    // ghosts' cut kernel support and pulled on the fluid. The 20-layer tank then ends at
    // 4.1e-3 sqrt(g d) (7.0 mm/s; bed pressure +0.9 %; 2498 s, 1 thread, shared), against
    // 5.8e-3 before: better, still not settled. The 10-layer tank is unchanged (6.0e-4).
    //
    // Run on past 40 (2026-12-15: `--write-scene`'s scene through `surfzone run --tmax 13.99
    // --tout 0.437`, 1 thread, stopped at 42.5 sqrt(d/g)): the bulk keeps settling, its rms
    // speed 1.19e-3, 7.4e-4, 3.6e-4, 3.3e-4 sqrt(g d) at 20, 30, 40, 42.5 and the 99th
    // percentile 1.15e-3 at 42.5, but the largest stays at 4.0–4.1e-3 from 40 on. At 37.5, 40
    // and 42.5 it is a different particle each time, each 1.5 dp under the surface in the
    // column next to a side wall (three different walls) and moving into that wall at 5–7 mm/s.
    // So a longer run does not look likely to settle it: what is left is where the walls meet the
    // surface, not in the bulk.
    //
    // The same snapshots split by place (2026-12-15; within 3.5 dp of the surface or deeper,
    // within 1.5 dp of a side wall or not; rms and max in 1e-3 sqrt(g d) at 30, 35, 40, 42.5
    // sqrt(d/g)): surface by the walls rms 0.74, 0.55, 0.60, 0.56, max 3.7, 2.1, 4.1, 4.1;
    // surface away from them 1.10, 0.85, 0.70, 0.64, max 3.0, 2.6, 2.5, 2.2; deep by the walls
    // 0.52, 0.35, 0.17, 0.14, max 3.1, 2.6, 1.2, 1.0; deep inside 0.74, 0.40, 0.25, 0.23, max
    // 4.0, 2.2, 1.5, 1.8. So the walls' surface is the worst, but the rest has not settled
    // either: every group's max is still above 1e-3 at 42.5, and all but the walls' surface are
    // still falling (the bulk's rms by about e every 10 sqrt(d/g)).
    //
    // DualSPHysics 4.2 (CPU) on the same 20-layer tank (2026-12-15: GenCase4 on a v4 copy of the
    // geometry, 7220 fluid particles as here; DBC walls and Molteni's ΔSPH 0.1, 4.2 having
    // neither mDBC nor Fourtakas's term; the same α, coefsound, coefh, Symplectic, Wendland):
    // its largest speed at 40 sqrt(d/g) is 8.4e-3 sqrt(g d), twice this tank's 4.1e-3, with rms
    // 8.6e-4 (3.6e-4 here) and 4.6e-3, 7.0e-3, 9.1e-3 at 20, 28, 36. Neither code meets the
    // issue's 1e-3 on it.
    //
    // mDBC2 walls instead (`SlipMode` 3, DualSPHysics 5.4's density rule, no wall viscosity as
    // it requires here; the same scene otherwise, `surfzone run`, 1268 s, 2 threads,
    // 2026-12-15): 7.5e-3 sqrt(g d) at 40 (rms 4.8e-4), worse than SlipMode 1's 4.1e-3.
    //
    // No-slip mDBC2 walls (`SlipMode` 2 with the wall viscosity, the dam break's walls since
    // 2026-12-16; the same scene otherwise, `surfzone run`, 1 thread, shared, 2828 s): the
    // largest speed at 30, 32.5, 35, 37.5, 40 sqrt(d/g) is 3.5, 5.4, 3.6, 2.2, 2.3e-3
    // sqrt(g d), the 99th percentile 1.6, 1.5, 1.3, 1.2, 1.2e-3 and the rms 5.5, 5.0, 4.3, 3.8,
    // 3.6e-4; 132 particles above 1e-3 at 40 (156 with SlipMode 1). The bulk is SlipMode 1's
    // (rms 3.6e-4 at 40 both) and the largest stays in the same band: the walls' slip is not what
    // keeps the tank moving, and it keeps SlipMode 1.
    //
    // Particle shifting instead (`Shifting` 3, ShiftCoef −2, ShiftTFS 2.75, SlipMode 1;
    // `surfzone run`, 1 thread, stopped at 17.5 sqrt(d/g), 2026-12-16): rms speed 1.5, 1.6, 1.8,
    // 1.4e-3 sqrt(g d) at 10, 12.5, 15, 17.5, with 3700–4600 of the 7220 particles above 1e-3,
    // more than the unshifted tank (rms 1.19e-3 at 20): shifting stirs this tank.
    //
    // Walls ending at the water's top layer instead of a depth above it (2026-12-15: the
    // scene's outer wall box 0.33 m high instead of 0.63, 7155 wall particles; `surfzone run`,
    // 1 thread, shared), so that no wall particle stands above the water: until the lattice
    // gives way the tank is still, its largest speed 1.1, 0.18, 0.34e-3 sqrt(g d) at 2.5, 5,
    // 7.5 sqrt(d/g) where this tank has 11.5, 6.3, 6.1e-3. The dry walls above the surface
    // push the fluid next to them down (their pressure term acts on the fluid's own pressure
    // even where they hold ρ0) and start a slosh. Later the lattice's rearrangement dominates
    // in both: the low-walled tank ends at 3.8e-3 sqrt(g d) at 40 (rms 4.4e-4, 99th percentile
    // 1.5e-3, both flat from 32.5), its fastest particles deep inside, and its walls' surface
    // at 1.7e-3 (4.1e-3 here). So the dry walls are not what keeps the 20-layer tank above
    // 1e-3; the disorder the lattice leaves is.
    //
    // The validation's tank run on to 60 sqrt(d/g) (2026-12-15: `--write-scene`'s scene with
    // TimeMax 10.49 s and TimeOut 0.437 s, `surfzone run`, 1 thread, shared, 3349 s; identical
    // to the earlier run up to 42.5): the largest speed at 45, 47.5, 50, 52.5, 55, 57.5, 60 is
    // 4.4, 2.6, 3.4, 3.2, 2.6, 3.0, 2.3e-3 sqrt(g d), the 99th percentile 1.08, 0.99, 0.97,
    // 0.96, 0.89, 0.84, 0.76e-3 and the rms 3.1, 2.7, 2.6, 2.5, 2.5, 2.4, 2.1e-4; 30 particles
    // above 1e-3 at 60 (156 at 40), the fastest at the surface away from the walls (the walls'
    // surface 1.5e-3). Still settling, slowly: a longer run is not a way to meet 1e-3 here.
    //
    // A damped start instead (2026-12-16; `examples/tank_start.rs --damp-for T --tau τ` on this
    // case's scene, 1 thread, two runs side by side; every fluid velocity multiplied by
    // exp(−dt/τ) after each step, then the damping switched off; the jittered runs used an
    // earlier form of it whose random numbers were not ChaCha8's). τ 0.1 s (0.57 sqrt(d/g)) for 10 sqrt(d/g): the largest speed at
    // its end 1.4e-3 sqrt(g d) (rms 2.2e-4), then 4.0e-3 (rms 1.1e-3) 2.5 sqrt(d/g) after the
    // release, as the lattice gives way; with the start jittered by ±0.1 dp, 3.7e-3 at the end
    // (rms 7.1e-4) and 8.9e-3 after. τ 0.5 s for 25 sqrt(d/g): the lattice gives way under the
    // damping too (rms 5.2e-4 at 5, 1.23e-3 at 15) and at 25, still damped, the largest speed is
    // 4.3e-3 (rms 6.9e-4), where the undamped tank has 4.4e-3 (rms 9.9e-4), and 2.5 sqrt(d/g)
    // after the release 4.3e-3 again (rms 9.2e-4, rising); jittered by
    // ±0.02 dp with τ 0.5 s for 15: 5.3e-3 at 15 and 7.2e-3 at 17.5. Under damping the
    // particles move at the speed the rearranging packing's forces give them over τ, so the
    // motion is driven, not left over: damping the start does not settle this tank.
    //
    // Other packings instead (`tank_start --packing fcc|bcc`; the fluid region's 7220 cubic sites replaced by
    // 7200 face-centred or body-centred cubic sites at the same number density, hydrostatic
    // densities, mass per particle scaled to the region's): both start hotter (rms 1.1e-2 and
    // 1.5e-2 sqrt(g d) at 2.5 sqrt(d/g), where the cubic start has 2.0e-3; the walls stay cubic)
    // and at 17.5 fcc is at rms 1.7e-3, max 8.5e-3 (cubic 1.3e-3, 4.0e-3), bcc at 12.5 at rms
    // 3.6e-3, max 1.2e-2. Neither is a way to a quieter tank.
    let physics = Physics {
        coefh: if three_d { 0.866025 } else { 1.0 },
        boundary: if three_d { 2 } else { 1 },
        ..Physics::default()
    };
    let xml = scenes::still_tank(
        d,
        length,
        dp,
        if three_d { Some(d) } else { None },
        &physics,
        t_end,
        t_end / 10.0,
    );
    Case {
        xml,
        dp,
        t_end,
        a: length,
    }
}

pub fn hydrostatic(mode: Mode, threads: usize, three_d: bool) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let Case {
        xml,
        dp,
        t_end,
        a: length,
    } = hydrostatic_case(mode, three_d);
    let layers = (hydrostatic_depth(three_d) / dp).round();
    let g: f64 = 9.81;
    let name = if three_d { "hydrostatic3d" } else { "hydrostatic2d" };
    let scene = parse(&xml, &format!("{name}.xml"))?;
    let particles = scene.particles.len();
    let rho0 = scene.rho0;
    let (p_mean, p_expect, vmax, steps, mass, surface) = in_pool(threads, || -> Result<_, CliError> {
        let mut sim = Simulation::new(&scene).map_err(CliError::Other)?;
        let m0 = sim.fluid_mass();
        let p0 = sim.particles().clone();
        let fluid_z = p0
            .pos
            .iter()
            .zip(&p0.kind)
            .filter(|(_, k)| k.is_fluid())
            .map(|(p, _)| p.z);
        let surface = fluid_z.clone().fold(f64::NEG_INFINITY, f64::max) + 0.5 * dp;
        let bed = fluid_z.fold(f64::INFINITY, f64::min) - dp;
        while sim.time() < t_end {
            sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
        }
        let eos = sim.consts.eos;
        let m1 = sim.fluid_mass();
        let n_ex = sim.excluded().len();
        let steps = sim.steps();
        let p = sim.particles();
        let (mut sum_p, mut sum_e, mut n, mut vmax) = (0.0, 0.0, 0usize, 0f64);
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            vmax = vmax.max(p.vel[i].length() as f64);
            let x = p.pos[i];
            let middle = x.x > length / 3.0 && x.x < 2.0 * length / 3.0;
            if middle && x.z - bed <= 3.0 * dp + 1e-9 {
                sum_p += eos.pressure(p.rho[i]) as f64;
                sum_e += rho0 * g * (surface - x.z);
                n += 1;
            }
        }
        Ok((
            sum_p / n as f64,
            sum_e / n as f64,
            vmax,
            steps,
            (m0, m1, n_ex),
            surface - bed - 0.5 * dp,
        ))
    })??;
    let vref = (g * surface).sqrt();
    let metrics = vec![
        metric(
            "bed pressure error (relative)",
            (p_mean - p_expect) / p_expect,
            0.02,
            &format!(
                "mean {p_mean:.1} Pa vs hydrostatic {p_expect:.1} Pa (rho0 g d = {:.1} Pa)",
                rho0 * g * surface
            ),
        ),
        metric(
            "max speed / sqrt(g d)",
            vmax / vref,
            1e-3,
            &format!("max |v| = {vmax:.3e} m/s"),
        ),
        metric(
            "fluid mass change (relative)",
            (mass.1 - mass.0) / mass.0,
            1e-12,
            &format!("{} particles excluded", mass.2),
        ),
    ];
    Ok(finish(
        name,
        mode,
        format!(
            "d = {surface:.3} m, dp = {dp} m ({layers} layers), {:.2} s = {:.0} sqrt(d/g), Symplectic, Wendland, artificial visco 0.01, Fourtakas DDT 0.1, {} walls",
            t_end,
            t_end / (hydrostatic_depth(three_d) / g).sqrt(),
            if three_d { "mDBC" } else { "DBC" }
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}

fn hydrostatic_depth(three_d: bool) -> f64 {
    if three_d { 0.3 } else { 0.5 }
}

pub(crate) fn finish(
    name: &str,
    mode: Mode,
    setup: String,
    metrics: Vec<Metric>,
    wall: std::time::Instant,
    particles: usize,
    steps: u64,
) -> Report {
    Report {
        name: name.into(),
        mode: if mode == Mode::Full {
            "full".into()
        } else {
            "reduced".into()
        },
        setup,
        passed: metrics.iter().all(|m| m.passed),
        metrics,
        wall_s: wall.elapsed().as_secs_f64(),
        particles,
        steps,
    }
}

/// Prints a report as a table.
pub fn print(r: &Report) {
    outln!("validation {} ({}): {}", r.name, r.mode, verdict(r));
    outln!("  {}", r.setup);
    outln!("  {} particles, {} steps, {:.1} s wall", r.particles, r.steps, r.wall_s);
    for m in &r.metrics {
        outln!(
            "  [{}] {:<34} {:>+12.4e}  (limit {:.1e})  {}",
            if m.passed { "ok" } else { "FAIL" },
            m.name,
            m.value,
            m.limit,
            m.note
        );
    }
}

/// PASSED, or FAILED with the criteria over their limits, so that a log shows which at once
/// (a test may assert only some of a report's criteria; `tests/validation.rs` says which).
fn verdict(r: &Report) -> String {
    if r.passed {
        return "PASSED".into();
    }
    let failed: Vec<&str> = r
        .metrics
        .iter()
        .filter(|m| !m.passed)
        .map(|m| m.name.as_str())
        .collect();
    format!(
        "FAILED ({} of {}: {})",
        failed.len(),
        r.metrics.len(),
        failed.join("; ")
    )
}

/// Writes the report as JSON beside other outputs.
pub fn save(r: &Report, dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| crate::error::io_err(dir, e))?;
    let path = dir.join(format!("validate_{}_{}.json", r.name, r.mode));
    let json = serde_json::to_string_pretty(r).map_err(|e| CliError::Other(e.to_string()))?;
    std::fs::write(&path, json).map_err(|e| crate::error::io_err(&path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_report_names_its_failed_criteria() {
        let report = |values: &[f64]| {
            let metrics = values
                .iter()
                .enumerate()
                .map(|(i, &v)| metric(&format!("m{i}"), v, 1.0, ""))
                .collect();
            finish(
                "x",
                Mode::Reduced,
                String::new(),
                metrics,
                std::time::Instant::now(),
                0,
                0,
            )
        };
        assert_eq!(verdict(&report(&[0.5, 0.9])), "PASSED");
        assert_eq!(verdict(&report(&[0.5, 2.0, -3.0])), "FAILED (2 of 3: m1; m2)");
    }

    #[test]
    fn reference_tables_interpolate_only_within_their_range() {
        let mm = MARTIN_MOYCE_1952_A225;
        assert_eq!(interpolate_within(mm, 2.547), Some(2.995));
        let z = interpolate_within(mm, 2.719).unwrap();
        assert!((z - (2.995 + (4.134 - 2.995) * (2.719 - 2.547) / (3.345 - 2.547))).abs() < 1e-12);
        assert_eq!(interpolate_within(mm, 0.381), None);
        assert_eq!(interpolate_within(mm, 5.0), None);
        assert_eq!(interpolate_within(&[], 1.0), None);
    }
}
