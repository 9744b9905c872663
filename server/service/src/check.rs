//! `surfzone check SCENE.xml`: validates a scene without running it and says what it would run.

use crate::error::CliError;
use serde::Serialize;
use surfzone_engine::Scene;
use surfzone_engine::scene::params::{
    BoundaryMethod, DensityDiffusion, KernelKind, Shifting, SlipMode, StepAlgorithm, ViscoKind,
};

#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    pub scene: String,
    pub dim: u32,
    pub n_fluid: usize,
    pub n_boundary: usize,
    pub n_moving: usize,
    pub dp: f64,
    pub h: f64,
    pub c0: f64,
    pub hswl: f64,
    pub dt_first_s: f64,
    pub time_max_s: f64,
    pub time_out_s: f64,
    pub modules: Vec<String>,
    pub gauges: Vec<String>,
    pub cells: usize,
    pub memory_estimate_mb: f64,
    pub domain_min: [f64; 3],
    pub domain_max: [f64; 3],
    pub warnings: Vec<String>,
}

/// Bytes the CPU backend keeps per particle: host state (f64 positions, velocity, density,
/// ids), the saved state of the integrator, kernel inputs, derivatives and sort arrays.
const BYTES_PER_PARTICLE: f64 =
    (24 + 12 + 4 + 4 + 2 + 1) as f64 + (24 + 12 + 4) as f64 + (16 + 16 + 4) as f64 + 16.0 + 16.0;

pub fn check(scene: &Scene) -> CheckReport {
    let p = &scene.params;
    let mut modules = vec![
        format!("{}D", if scene.three_d { 3 } else { 2 }),
        match p.kernel {
            KernelKind::Wendland => "kernel: Wendland C2".into(),
            KernelKind::CubicSpline => "kernel: cubic spline".into(),
        },
        match p.step_algorithm {
            StepAlgorithm::Symplectic => "integrator: Symplectic".into(),
            StepAlgorithm::Verlet => format!("integrator: Verlet (Euler every {} steps)", p.verlet_steps),
        },
        match p.visco_kind {
            ViscoKind::Artificial => format!(
                "viscosity: artificial, alpha = {} (boundary x{})",
                p.visco, p.visco_bound_factor
            ),
            ViscoKind::Laminar => format!(
                "viscosity: laminar, nu = {} m2/s (boundary x{})",
                p.visco, p.visco_bound_factor
            ),
        },
        match p.density_dt {
            DensityDiffusion::None => "density diffusion: none".into(),
            DensityDiffusion::Molteni => format!("density diffusion: Molteni, delta = {}", p.density_dt_value),
            DensityDiffusion::Fourtakas => format!("density diffusion: Fourtakas, delta = {}", p.density_dt_value),
            DensityDiffusion::FourtakasFull => {
                format!("density diffusion: Fourtakas (full), delta = {}", p.density_dt_value)
            }
        },
        match p.boundary {
            BoundaryMethod::Dbc => "boundaries: DBC".into(),
            BoundaryMethod::Mdbc => format!(
                "boundaries: mDBC ({}{}), {} of {} boundary particles with a wall normal",
                match p.slip_mode {
                    SlipMode::Vel0 => "SlipMode 1, English et al. 2021",
                    SlipMode::NoSlip => "SlipMode 2, mDBC2 density, no-slip wall viscosity",
                    SlipMode::FreeSlip => "SlipMode 3, mDBC2 density, free-slip wall viscosity",
                },
                if p.no_penetration {
                    ", no-penetration correction"
                } else {
                    ""
                },
                scene.bound_normals.iter().filter(|g| **g != glam::Vec3::ZERO).count(),
                scene.bound_normals.len()
            ),
        },
        match p.dt_fixed {
            Some(dt) => format!("time step: fixed {dt} s"),
            None => format!("time step: variable, CFL {}", scene.cfl),
        },
    ];
    if p.shifting != Shifting::Off {
        modules.push(format!(
            "particle shifting: {}, ShiftCoef {}, {}",
            match p.shifting {
                Shifting::NoBound => "Shifting 1 (none next to walls)",
                Shifting::NoFixed => "Shifting 2 (none next to fixed walls)",
                _ => "Shifting 3 (full)",
            },
            p.shift_coef,
            if p.shift_tfs > 0.0 {
                format!("free surface below div r = {}", p.shift_tfs)
            } else {
                "no free-surface detection".into()
            }
        ));
    }
    if scene.periodic.iter().any(|&b| b) {
        let axes: Vec<String> = (0..3)
            .filter(|&a| scene.periodic[a])
            .map(|a| {
                format!(
                    "{} (period {:.6} m)",
                    ["x", "y", "z"][a],
                    scene.domain_max[a] - scene.domain_min[a]
                )
            })
            .collect();
        modules.push(format!("periodic: {}", axes.join(", ")));
    }
    if !scene.motions.is_empty() {
        modules.push(format!("motion: {} moving bodies", scene.motions.len()));
    }
    if !scene.gauges.is_empty() {
        modules.push(format!("gauges: {}", scene.gauges.len()));
    }
    for p in &scene.wave_paddles {
        modules.push(format!("wavemaker: <{}> on mkbound {}", p.element, p.mkbound));
    }
    for p in &scene.solitary {
        let heights: Vec<String> = p.train.iter().map(|w| format!("{}", w.wave.height)).collect();
        modules.push(format!(
            "wavemaker: <piston_solitary> on mkbound {}, {} wave(s) of H {} m",
            p.mkbound,
            p.train.len(),
            heights.join(", ")
        ));
    }
    if !scene.damping.is_empty() {
        modules.push(format!("damping: {} zones", scene.damping.len()));
    }
    if !scene.ml_pistons.is_empty() {
        let layers: Vec<String> = scene
            .ml_pistons
            .iter()
            .map(|m| format!("mkbound {} ({} series)", m.mkbound, m.series.len()))
            .collect();
        modules.push(format!("multi-layer pistons: {} (CPU backend)", layers.join(", ")));
    }
    if !scene.relaxation.is_empty() {
        modules.push(format!("relaxation zones: {}", scene.relaxation.len()));
    }
    if let Some(io) = &scene.inout {
        modules.push(format!(
            "open boundaries: {} inout zones, {} buffer particles (CPU backend)",
            io.zones.len(),
            scene.buffer_zone.len()
        ));
        for (i, c) in crate::coupled_zones::coupled_zones(scene) {
            modules.push(crate::coupled_zones::describe(i, c));
        }
    }
    if let Some(b) = &scene.backend {
        let adapter = b.adapter.as_ref().map(|a| format!(", adapter {a}")).unwrap_or_default();
        modules.push(format!(
            "backend: {}{adapter} (the scene's choice; --backend overrides it)",
            b.name
        ));
    }
    let grid = scene.grid();
    let n = scene.particles.len();
    let cells = grid.n_cells();
    CheckReport {
        scene: scene.file.clone(),
        dim: if scene.three_d { 3 } else { 2 },
        n_fluid: scene.n_fluid(),
        n_boundary: scene.n_boundary(),
        n_moving: scene.particles.count(surfzone_engine::particles::Kind::Moving),
        dp: scene.dp,
        h: scene.h,
        c0: scene.c0,
        hswl: scene.hswl,
        dt_first_s: scene.first_dt(),
        time_max_s: p.time_max,
        time_out_s: p.time_out,
        modules,
        gauges: scene
            .gauges
            .iter()
            .map(|g| format!("{} {}", g.kind.tag(), g.name))
            .collect(),
        cells,
        memory_estimate_mb: (n as f64 * BYTES_PER_PARTICLE + cells as f64 * 8.0 + 2.0 * n as f64 * 4.0) / 1e6,
        domain_min: scene.domain_min.to_array(),
        domain_max: scene.domain_max.to_array(),
        warnings: scene.warnings.clone(),
    }
}

/// A scene `check` refuses: every problem the reading found, and its warnings.
#[derive(Debug, Clone, Serialize)]
pub struct CheckFailure {
    pub scene: String,
    pub ok: bool,
    pub errors: Vec<Problem>,
    pub warnings: Vec<String>,
}

/// One problem, located.
#[derive(Debug, Clone, Serialize)]
pub struct Problem {
    pub file: String,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

pub fn failure(scene: &str, e: &surfzone_engine::SceneError) -> CheckFailure {
    CheckFailure {
        scene: scene.to_string(),
        ok: false,
        errors: e
            .all()
            .map(|p| Problem {
                file: p.file.clone(),
                line: p.line,
                column: p.column,
                message: p.message.clone(),
            })
            .collect(),
        warnings: e.warnings.clone(),
    }
}

pub fn print(r: &CheckReport) -> Result<(), CliError> {
    outln!("scene {}: OK", r.scene);
    outln!(
        "  {}D, dp = {} m, h = {:.6} m, c0 = {:.4} m/s (hswl {:.4} m)",
        r.dim,
        r.dp,
        r.h,
        r.c0,
        r.hswl
    );
    outln!(
        "  particles: {} fluid, {} boundary ({} moving), {} in all",
        r.n_fluid,
        r.n_boundary,
        r.n_moving,
        r.n_fluid + r.n_boundary
    );
    outln!(
        "  first dt {:.6e} s, TimeMax {} s, TimeOut {} s",
        r.dt_first_s,
        r.time_max_s,
        r.time_out_s
    );
    outln!(
        "  domain [{:.4}, {:.4}, {:.4}] .. [{:.4}, {:.4}, {:.4}], {} cells of 2h",
        r.domain_min[0],
        r.domain_min[1],
        r.domain_min[2],
        r.domain_max[0],
        r.domain_max[1],
        r.domain_max[2],
        r.cells
    );
    outln!("  memory estimate: {:.1} MB", r.memory_estimate_mb);
    outln!("  modules: {}", r.modules.join("; "));
    if !r.gauges.is_empty() {
        outln!("  gauges: {}", r.gauges.join(", "));
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}
