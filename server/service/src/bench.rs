//! `surfzone bench`: particle-steps per second on 2D dam breaks of about 20k, 80k and 320k
//! particles and a 3D dam break, and, where the DualSPHysics 4.2 CPU binary is present, the same
//! cases run by it in the same session, alternating, best of each.

use crate::backends::{BackendChoice, open_backend};
use crate::dualsphysics::{gencase_and_solve, v4_scene};
use crate::error::CliError;
use crate::scenes::open_box::{self, BoxEnd, BoxInlet, BoxSea, BoxSpec, box_with, two_wavelength_box};
use crate::scenes::{self, Physics};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;
use surfzone_engine::Scene;

/// A benchmark case: what it runs, and for how long.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    pub name: &'static str,
    pub geometry: Geometry,
    /// Simulated time per run (about the same number of steps for both programs).
    pub time_max: f64,
}

#[derive(Debug, Clone, Copy)]
pub enum Geometry {
    /// DualSPHysics's Val2D geometry (a = 1 m) at `dp`, or its 3D twin `width` wide.
    DamBreak { dp: f64, width: Option<f64>, coefh: f64 },
    /// `inout_waves`' box (dp 0.015 m) with its inlet and outlet zones, or (`zones` false)
    /// closed by walls (`bench_box_xml`).
    Box { zones: bool },
}

impl Case {
    /// Only surfzone runs it (both backends): DualSPHysics 4.2 has no open boundary zones.
    pub fn surfzone_only(&self) -> bool {
        matches!(self.geometry, Geometry::Box { .. })
    }

    /// The case's scene (surfzone's names), its time scaled by `scale`.
    fn scene_xml(&self, scale: f64) -> String {
        let t = self.time_max * scale;
        match self.geometry {
            Geometry::DamBreak { dp, width, coefh } => {
                scenes::dam_break(1.0, 4.0, dp, width, &physics(coefh), t, 100.0, "")
            }
            Geometry::Box { zones } => bench_box_xml(zones, t),
        }
    }
}

/// Larger dam breaks for a GPU (`scripts/gpu-bench.sh`), run only when named in `--cases`: the
/// 2D case at 1.3M and 5.2M particles, the 3D one at 1.5M, each over about the steps of its
/// smaller twin (the simulated time scaled with dp).
pub const LARGE_CASES: &[Case] = &[
    Case {
        name: "dambreak2d_1300k",
        geometry: Geometry::DamBreak {
            dp: 0.00125,
            width: None,
            coefh: 1.0,
        },
        time_max: 0.001,
    },
    Case {
        name: "dambreak2d_5m",
        geometry: Geometry::DamBreak {
            dp: 0.000625,
            width: None,
            coefh: 1.0,
        },
        time_max: 0.0005,
    },
    Case {
        name: "dambreak3d_1500k",
        geometry: Geometry::DamBreak {
            dp: 0.01,
            width: Some(0.5),
            coefh: 0.866025,
        },
        time_max: 0.00125,
    },
];

/// A case by name, of [`CASES`] or [`LARGE_CASES`].
pub fn case_named(name: &str) -> Option<&'static Case> {
    CASES.iter().chain(LARGE_CASES).find(|c| c.name == name)
}

pub const CASES: &[Case] = &[
    Case {
        name: "dambreak2d_20k",
        geometry: Geometry::DamBreak {
            dp: 0.01,
            width: None,
            coefh: 1.0,
        },
        time_max: 0.02,
    },
    Case {
        name: "dambreak2d_80k",
        geometry: Geometry::DamBreak {
            dp: 0.005,
            width: None,
            coefh: 1.0,
        },
        time_max: 0.004,
    },
    Case {
        name: "dambreak2d_320k",
        geometry: Geometry::DamBreak {
            dp: 0.0025,
            width: None,
            coefh: 1.0,
        },
        time_max: 0.0008,
    },
    Case {
        name: "dambreak3d_190k",
        geometry: Geometry::DamBreak {
            dp: 0.02,
            width: Some(0.5),
            coefh: 0.866025,
        },
        time_max: 0.0025,
    },
    // The zones' cost: the same box with and without them (issue 5). 3 s is the ramp and a
    // period, so the inlet makes waves and the outlet takes them.
    Case {
        name: "inout_box",
        geometry: Geometry::Box { zones: true },
        time_max: 3.0,
    },
    Case {
        name: "closed_box",
        geometry: Geometry::Box { zones: false },
        time_max: 3.0,
    },
];

/// The peer's name in the table.
const DSPH: &str = "DualSPHysics 4.2 CPU";

/// The physics both programs run: Symplectic, Wendland, artificial viscosity 0.01, Molteni
/// density diffusion 0.1 (DualSPHysics 4.2's DeltaSPH), CFL 0.2, coefsound 20.
fn physics(coefh: f64) -> Physics {
    Physics {
        step_algorithm: 2,
        visco_treatment: 1,
        visco: 0.01,
        density_dt: 1,
        coefh,
        coefsound: 20.0,
        // One layer of wall particles, as DualSPHysics's Val2D and GenCase's boxfill faces.
        wall_layers: Some(1),
        boundary: 1,
        slip_mode: 1,
        no_penetration: false,
        visco_bound_factor: 1.0,
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub case: String,
    pub program: String,
    pub particles: usize,
    pub steps: u64,
    pub loop_s: f64,
    pub particle_steps_per_s: f64,
    pub ns_per_particle_step: f64,
    /// surfzone only: share of the loop's wall time per phase the backend reports (CPU:
    /// sort, forces, integrate; the rest is time step, checks, motion).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub phase_share: Vec<(String, f64)>,
    /// GPU only: share of the device's own time per stage of a step (sort, forces, integrate,
    /// checks), from timestamp queries over `KERNEL_TIMING_STEPS` extra steps after the timed
    /// loop; empty where the adapter has no timestamp queries.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub kernel_share: Vec<(String, f64)>,
    /// The device: CPU threads, or the GPU adapter.
    pub device: String,
    /// GPU only: the device memory the run's arrays take, per particle (bytes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub device_bytes_per_particle: Option<f64>,
    /// Where the backend writes checkpoints: one written after the timed loop (the state
    /// serialised, the file encoded with its checksum, written and synced to the temporary
    /// folder): its bytes per particle, its seconds, and those seconds in steps of the loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<CheckpointCost>,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct CheckpointCost {
    pub bytes_per_particle: f64,
    pub write_s: f64,
    pub steps: f64,
}

/// Writes one checkpoint of `sim` as a run would (to the temporary folder, then removed).
fn checkpoint_cost(
    sim: &mut Box<dyn surfzone_engine::Backend>,
    n: usize,
    step_s: f64,
) -> Result<CheckpointCost, CliError> {
    let dir = std::env::temp_dir().join(format!("surfzone-bench-ckpt-{}", std::process::id()));
    let t0 = Instant::now();
    let engine = sim.checkpoint().map_err(CliError::Other)?;
    let header = crate::checkpoint::Header::now(
        Path::new("bench"),
        "00000000".into(),
        sim.backend_name(),
        sim.steps(),
        sim.time(),
        n as u64,
    );
    let bytes = crate::checkpoint::encode(&header, &engine, &[]).map_err(CliError::Other)?;
    let written = crate::checkpoint::write_atomically(&dir, "bench.szc", &bytes, None).map_err(CliError::Other);
    let write_s = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    written?;
    Ok(CheckpointCost {
        bytes_per_particle: bytes.len() as f64 / n as f64,
        write_s,
        steps: write_s / step_s,
    })
}

/// Steps timed stage by stage on a GPU (timestamp queries) after a benchmark's timed loop.
pub const KERNEL_TIMING_STEPS: u32 = 16;

/// One surfzone run of a case on a backend.
pub fn run_surfzone(
    c: &Case,
    threads: usize,
    scale: f64,
    backend: BackendChoice,
    adapter: Option<&str>,
) -> Result<Row, CliError> {
    let xml = c.scene_xml(scale);
    let scene = Scene::from_xml(&xml, c.name)?;
    let pool = crate::run::thread_pool(Some(threads))?;
    pool.install(|| -> Result<Row, CliError> {
        let mut sim = open_backend(&scene, backend, adapter)?;
        let n = scene.particles.len();
        let t0 = Instant::now();
        sim.advance(scene.params.time_max)
            .map_err(|e| CliError::Numerical(e.to_string()))?;
        let s = t0.elapsed().as_secs_f64();
        let steps = sim.steps();
        let ps = n as f64 * steps as f64 / s;
        let phase_share = sim
            .phase_times()
            .into_iter()
            .map(|(k, d)| (k, d.as_secs_f64() / s))
            .collect();
        let checkpoint = if sim.writes_checkpoints() {
            Some(checkpoint_cost(&mut sim, n, s / steps.max(1) as f64)?)
        } else {
            None
        };
        // After the timed loop, so that timing kernel by kernel does not slow the figure.
        let kernel = sim
            .kernel_times(KERNEL_TIMING_STEPS)
            .map_err(|e| CliError::Numerical(e.to_string()))?;
        let total: f64 = kernel.iter().map(|(_, d)| d.as_secs_f64()).sum();
        let kernel_share = kernel
            .into_iter()
            .filter(|_| total > 0.0)
            .map(|(k, d)| (k, d.as_secs_f64() / total))
            .collect();
        Ok(Row {
            case: c.name.into(),
            program: format!("surfzone {}", backend.as_str()),
            device: sim.device_name(),
            particles: n,
            steps,
            loop_s: s,
            particle_steps_per_s: ps,
            ns_per_particle_step: 1e9 / ps,
            phase_share,
            kernel_share,
            device_bytes_per_particle: sim.device_memory_bytes().map(|b| b as f64 / n as f64),
            checkpoint,
        })
    })
}
/// The same case as a DualSPHysics 4.2 (GenCase 4) case file: v4 names (`lattice` in
/// `constantsdef`, `DeltaSPH`), single-precision positions (its fastest mode).
fn v4_case(c: &Case, scale: f64) -> String {
    v4_scene(&c.scene_xml(scale))
}

/// One DualSPHysics 4.2 run of a case: GenCase, then the solver; its own loop time and steps.
pub fn run_dualsphysics(c: &Case, bin: &Path, work: &Path, threads: usize, scale: f64) -> Result<Row, CliError> {
    let dir = work.join(c.name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| crate::error::io_err(&dir, e))?;
    let def = dir.join("Case_Def.xml");
    std::fs::write(&def, v4_case(c, scale)).map_err(|e| crate::error::io_err(&def, e))?;
    let out = gencase_and_solve(bin, &dir, threads)?;
    let text = std::fs::read_to_string(out.join("Run.out")).map_err(|e| CliError::Other(format!("Run.out: {e}")))?;
    let grab = |key: &str| -> Option<f64> {
        text.lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split(':').nth(1))
            .and_then(|v| v.split_whitespace().next())
            .and_then(|v| v.parse().ok())
    };
    let steps =
        grab("Steps of simulation").ok_or_else(|| CliError::Other("Run.out has no 'Steps of simulation'".into()))?;
    let loop_s =
        grab("Simulation Runtime").ok_or_else(|| CliError::Other("Run.out has no 'Simulation Runtime'".into()))?;
    let n = grab("Particles of simulation (initial)")
        .ok_or_else(|| CliError::Other("Run.out has no particle count".into()))? as usize;
    let ps = n as f64 * steps / loop_s;
    Ok(Row {
        case: c.name.into(),
        program: DSPH.into(),
        particles: n,
        steps: steps as u64,
        loop_s,
        particle_steps_per_s: ps,
        ns_per_particle_step: 1e9 / ps,
        phase_share: Vec::new(),
        kernel_share: Vec::new(),
        device: format!("CPU, {threads} threads"),
        device_bytes_per_particle: None,
        checkpoint: None,
    })
}

pub fn print_table(rows: &[Row]) {
    outln!(
        "{:<18} {:<22} {:>9} {:>7} {:>9} {:>14} {:>10}",
        "case",
        "program",
        "particles",
        "steps",
        "loop s",
        "particle-st/s",
        "ns/p-step"
    );
    for r in rows {
        outln!(
            "{:<18} {:<22} {:>9} {:>7} {:>9.3} {:>14.4e} {:>10.1}",
            r.case,
            r.program,
            r.particles,
            r.steps,
            r.loop_s,
            r.particle_steps_per_s,
            r.ns_per_particle_step
        );
    }
    for r in rows.iter().filter(|r| !r.phase_share.is_empty()) {
        let parts: Vec<String> = r
            .phase_share
            .iter()
            .map(|(k, v)| format!("{k} {:.1} %", 100.0 * v))
            .collect();
        let rest = 1.0 - r.phase_share.iter().map(|(_, v)| v).sum::<f64>();
        outln!(
            "{:<18} {} loop time: {}, other {:.1} % ({})",
            r.case,
            r.program,
            parts.join(", "),
            100.0 * rest,
            r.device
        );
    }
    for r in rows {
        if let Some(c) = r.checkpoint {
            outln!(
                "{:<18} {} checkpoint: {:.1} bytes/particle, written in {:.3} s = {:.1} steps",
                r.case,
                r.program,
                c.bytes_per_particle,
                c.write_s,
                c.steps
            );
        }
    }
    for r in rows.iter().filter(|r| !r.kernel_share.is_empty()) {
        let parts: Vec<String> = r
            .kernel_share
            .iter()
            .map(|(k, v)| format!("{k} {:.1} %", 100.0 * v))
            .collect();
        outln!(
            "{:<18} {} device time per stage (timestamp queries, {KERNEL_TIMING_STEPS} steps): {}",
            r.case,
            r.program,
            parts.join(", ")
        );
    }
    for r in rows.iter() {
        if let Some(b) = r.device_bytes_per_particle {
            outln!("{:<18} {} device memory: {b:.0} bytes per particle", r.case, r.program);
        }
    }
}

/// Prints surfzone / DualSPHysics per case and how the cost per step grows with N (the
/// exponent of steps-time ∝ N^k between the smallest and largest 2D cases).
pub fn print_ratios_and_scaling(rows: &[Row]) {
    // Each surfzone backend against DualSPHysics, and the GPU against the CPU backend.
    let find = |case: &str, prog: &str| rows.iter().find(|r| r.case == case && r.program == prog);
    for r in rows.iter().filter(|r| r.program.starts_with("surfzone")) {
        let mut peers = vec![DSPH];
        if r.program == "surfzone gpu" {
            peers.push("surfzone cpu");
        }
        for peer in peers {
            if let Some(d) = find(&r.case, peer) {
                outln!(
                    "{:<18} {} / {} = {:.2}x",
                    r.case,
                    r.program,
                    d.program,
                    r.particle_steps_per_s / d.particle_steps_per_s
                );
            }
        }
    }
    // The zones' cost: per step against the closed twin, on each backend.
    for prog in ["surfzone cpu", "surfzone gpu"] {
        let (Some(z), Some(c)) = (find("inout_box", prog), find("closed_box", prog)) else {
            continue;
        };
        let per_step = |r: &Row| r.loop_s / r.steps as f64;
        let zones = z
            .phase_share
            .iter()
            .find(|(k, _)| k == "zones")
            .map_or(0.0, |(_, v)| *v);
        outln!(
            "{prog}: inout_box / closed_box: {:.3} ms / {:.3} ms per step = {:.2}x; the zones' own work {:.1} % of the loop (the rest is their buffers' forces{})",
            1e3 * per_step(z),
            1e3 * per_step(c),
            per_step(z) / per_step(c),
            100.0 * zones,
            if prog == "surfzone gpu" {
                ", and one step per batch instead of up to 256"
            } else {
                ""
            }
        );
    }
    let mut programs: Vec<&str> = rows.iter().map(|r| r.program.as_str()).collect();
    programs.sort();
    programs.dedup();
    for prog in programs {
        let two_d: Vec<&Row> = rows
            .iter()
            .filter(|r| r.program == prog && r.case.starts_with("dambreak2d"))
            .collect();
        if let (Some(a), Some(b)) = (two_d.first(), two_d.last())
            && b.particles > a.particles
        {
            let cost = |r: &Row| r.loop_s / r.steps as f64;
            let k = (cost(b) / cost(a)).ln() / (b.particles as f64 / a.particles as f64).ln();
            outln!(
                "{prog}: cost per step grows as N^{k:.3} from {} to {} particles",
                a.particles,
                b.particles
            );
        }
    }
}

/// The bench's open box: `inout_waves`' reduced box (Stokes waves H 0.06 m, T 1 s in 0.3 m, dp
/// 0.015 m) run for `time_max`, with its inlet and outlet zones or, `zones` false, closed by wall
/// columns at both ends (the same fluid: the twin the zones' cost per step is measured against,
/// `surfzone bench --cases inout_box,closed_box`).
fn bench_box_xml(zones: bool, time_max: f64) -> String {
    let sea = BoxSea::Regular {
        height: 0.06,
        period: 1.0,
    };
    let spec = two_wavelength_box(0.015, 0.3, sea, time_max, open_box::DEFAULT_COEFH);
    if zones {
        box_with(&spec)
    } else {
        box_with(&BoxSpec {
            inlet: BoxInlet::Wall,
            end: BoxEnd::Wall,
            ..spec
        })
    }
}
