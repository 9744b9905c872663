//! The compute pipelines: each `.wgsl` file in `shaders/` (with `common.wgsl` in front), its
//! entry points, and the override constants the scene fixes (2D/3D, kernel, viscosity, density
//! diffusion). CPU twins of the sort and the scan, which the tests hold the kernels to, are in
//! [`twins`].
//!
//! Each shader and the CPU code it is tested against (`tests/gpu_parity.rs`):
//! - `sort.wgsl`, `scan.wgsl`: [`twins`] (`sort_kernels_match_their_cpu_twins`);
//! - `forces.wgsl`, `reduce.wgsl`, `integrate.wgsl`: the engine's `sph::interaction`,
//!   `sph::mdbc` (`tests/mdbc.rs`),
//!   `sph::timestep` and `sph::integrator` (one-step parity of every field, the dam break, the
//!   moving paddle), and `damping` (`damping_matches_the_cpu`);
//! - `gauges.wgsl`: the engine's `gauges::measure::Probe` (`gauge_kernels_match_their_cpu_twin`);
//! - `zones.wgsl`: the engine's `inout` runs on what it reads back (`open_boundary_zones_match_the_cpu`).

use crate::context::GpuError;
use surfzone_engine::scene::params::{KernelKind, Parameters, Shifting, SlipMode, ViscoKind};
use surfzone_engine::sph::SphConstants;

const COMMON: &str = include_str!("shaders/common.wgsl");
const SORT: &str = include_str!("shaders/sort.wgsl");
const SCAN: &str = include_str!("shaders/scan.wgsl");
const FORCES: &str = include_str!("shaders/forces.wgsl");
const REDUCE: &str = include_str!("shaders/reduce.wgsl");
const INTEGRATE: &str = include_str!("shaders/integrate.wgsl");
const GAUGES: &str = include_str!("shaders/gauges.wgsl");
const ZONES: &str = include_str!("shaders/zones.wgsl");

/// Storage buffers bound in `common.wgsl` (bindings 1–29).
pub const STORAGE_BUFFERS: u32 = 29;

/// Every pipeline of a run.
pub struct Kernels {
    pub layout: wgpu::BindGroupLayout,
    pub bin_keys: wgpu::ComputePipeline,
    pub clear_counts: wgpu::ComputePipeline,
    pub count_bins: wgpu::ComputePipeline,
    pub scan_local: wgpu::ComputePipeline,
    pub scan_sums: wgpu::ComputePipeline,
    pub scan_add: wgpu::ComputePipeline,
    pub scatter: wgpu::ComputePipeline,
    pub sort_bins: wgpu::ComputePipeline,
    pub gather: wgpu::ComputePipeline,
    pub copy_back: wgpu::ComputePipeline,
    pub set_count: wgpu::ComputePipeline,
    pub forces: wgpu::ComputePipeline,
    /// mDBC boundary densities, before each `forces` (mDBC scenes only).
    pub mdbc: wgpu::ComputePipeline,
    /// mDBC2's no-penetration correction, before the evaluation that finishes a step
    /// (`NoPenetration` scenes only).
    pub no_penetration: wgpu::ComputePipeline,
    /// Particle shifting's gradients, before the evaluation that finishes a step (`Shifting`
    /// scenes only).
    pub shifting: wgpu::ComputePipeline,
    pub reduce_partial: wgpu::ComputePipeline,
    /// reduce_dt with MODE 0 (predictor), 1 (corrector), 2 (Verlet).
    pub reduce_dt: [wgpu::ComputePipeline; 3],
    /// The workgroups `reduce_partial` is dispatched with: enough to cover the particles once,
    /// at most 256 (its `GROUPS`; see `reduce.wgsl`).
    pub reduce_groups: u32,
    pub save: wgpu::ComputePipeline,
    pub predictor: wgpu::ComputePipeline,
    pub corrector: wgpu::ComputePipeline,
    pub verlet: wgpu::ComputePipeline,
    pub damp: wgpu::ComputePipeline,
    /// apply_motion: Symplectic half step (0), rest of the step (1), placement at the start
    /// (2), Verlet step (3).
    pub motion: [wgpu::ComputePipeline; 4],
    pub check: wgpu::ComputePipeline,
    pub end_step: wgpu::ComputePipeline,
    /// Gauges (`gauges.wgsl`), with the measurement's buffer in bind group 1.
    pub gauge_layout: wgpu::BindGroupLayout,
    pub probe_points: wgpu::ComputePipeline,
    pub probe_maxz: wgpu::ComputePipeline,
    pub probe_force: wgpu::ComputePipeline,
    /// Open boundary zones (`zones.wgsl`), with the zones' buffers in bind group 1.
    pub zone_layout: wgpu::BindGroupLayout,
    pub zone_select: wgpu::ComputePipeline,
    pub zone_apply: wgpu::ComputePipeline,
}

/// A read-write storage buffer at `binding`, for compute.
fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let mut entries = vec![wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }];
    entries.extend((1..=STORAGE_BUFFERS).map(storage_entry));
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("surfzone"),
        entries: &entries,
    })
}

impl Kernels {
    /// `n_cap`: the particles the buffers hold (it sizes the time step's reduction).
    pub fn new(device: &wgpu::Device, c: &SphConstants, params: &Parameters, n_cap: u32) -> Result<Kernels, GpuError> {
        let layout = layout(device);
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("surfzone"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let gauge_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gauges"),
            entries: &[storage_entry(0)],
        });
        let gauge_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gauges"),
            bind_group_layouts: &[Some(&layout), Some(&gauge_layout)],
            immediate_size: 0,
        });
        let zone_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("zones"),
            entries: &[storage_entry(0), storage_entry(1), storage_entry(2)],
        });
        let zone_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("zones"),
            bind_group_layouts: &[Some(&layout), Some(&zone_layout)],
            immediate_size: 0,
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = |name: &str, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(format!("{COMMON}\n{src}").into()),
            })
        };
        let sort = module("sort", SORT);
        let scan = module("scan", SCAN);
        let forces = module("forces", FORCES);
        let reduce = module("reduce", REDUCE);
        let integrate = module("integrate", INTEGRATE);
        // The gauges reuse the pair separation, kernel gradient and EOS of the forces.
        let gauges = module("gauges", &format!("{FORCES}\n{GAUGES}"));
        let zones = module("zones", ZONES);
        let pipe_in = |pl: &wgpu::PipelineLayout, m: &wgpu::ShaderModule, entry: &str, constants: &[(&str, f64)]| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(pl),
                module: m,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    zero_initialize_workgroup_memory: true,
                },
                cache: None,
            })
        };
        let pipe = |m: &wgpu::ShaderModule, entry: &str, constants: &[(&str, f64)]| pipe_in(&pl, m, entry, constants);
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        let reduce_groups = n_cap.div_ceil(256).min(256);
        let groups = f64::from(reduce_groups);
        let ddt = f64::from(surfzone_engine::sph::interaction::ddt_code(c));
        let kernel = match c.kernel {
            KernelKind::Wendland => 0.0,
            KernelKind::CubicSpline => 1.0,
        };
        let force_consts = [
            ("D3", b(c.three_d)),
            ("KERNEL", kernel),
            ("LAM", b(c.visco_kind == ViscoKind::Laminar)),
            ("DDT", ddt),
            ("DDT_WALL_OFF", b(c.ddt_off_near_walls())),
            ("MDBC", b(c.mdbc)),
            ("MDBC2", b(c.mdbc2)),
            ("NO_SLIP", b(c.slip_mode == SlipMode::NoSlip)),
            ("WALL_VEL", b(c.walls_lend_velocity())),
            ("DP", c.dp),
            ("DT_ALL", b(params.dt_all_particles)),
        ];
        let shift_mode = match params.shifting {
            Shifting::Off => 0.0,
            Shifting::NoBound => 1.0,
            Shifting::NoFixed => 2.0,
            Shifting::Full => 3.0,
        };
        let mut shift_consts = force_consts.to_vec();
        shift_consts.extend([("SHIFT", shift_mode), ("SHIFT_TFS", params.shift_tfs)]);
        let step_consts = [
            ("NOPEN", b(c.no_penetration)),
            ("SHIFT_ON", b(params.shifting != Shifting::Off)),
            ("SHIFT_A", params.shift_coef * c.h),
            ("SHIFT_CAP", 0.1 * c.dp),
        ];
        let k = Kernels {
            bin_keys: pipe(&sort, "bin_keys", &[]),
            clear_counts: pipe(&sort, "clear_counts", &[]),
            count_bins: pipe(&sort, "count_bins", &[]),
            scan_local: pipe(&scan, "scan_local", &[]),
            scan_sums: pipe(&scan, "scan_sums", &[]),
            scan_add: pipe(&scan, "scan_add", &[]),
            scatter: pipe(&sort, "scatter", &[]),
            sort_bins: pipe(&sort, "sort_bins", &[]),
            gather: pipe(&sort, "gather", &[]),
            copy_back: pipe(&sort, "copy_back", &[]),
            set_count: pipe(&sort, "set_count", &[]),
            forces: pipe(&forces, "forces", &force_consts),
            mdbc: pipe(&forces, "mdbc", &force_consts),
            no_penetration: pipe(&forces, "no_penetration", &force_consts),
            shifting: pipe(&forces, "shifting", &shift_consts),
            reduce_partial: pipe(&reduce, "reduce_partial", &[("GROUPS", groups)]),
            reduce_dt: [0.0, 1.0, 2.0].map(|m| pipe(&reduce, "reduce_dt", &[("MODE", m), ("GROUPS", groups)])),
            reduce_groups,
            save: pipe(&integrate, "save", &[]),
            predictor: pipe(&integrate, "predictor", &[]),
            corrector: pipe(&integrate, "corrector", &step_consts),
            verlet: pipe(&integrate, "verlet", &step_consts),
            damp: pipe(&integrate, "damp", &[]),
            motion: [0.0, 1.0, 2.0, 3.0].map(|m| pipe(&integrate, "apply_motion", &[("MOTION_AT", m)])),
            check: pipe(&integrate, "check", &[]),
            end_step: pipe(&integrate, "end_step", &[]),
            probe_points: pipe_in(&gauge_pl, &gauges, "probe_points", &force_consts),
            probe_maxz: pipe_in(&gauge_pl, &gauges, "probe_maxz", &force_consts),
            probe_force: pipe_in(&gauge_pl, &gauges, "probe_force", &force_consts),
            zone_select: pipe_in(&zone_pl, &zones, "zone_select", &[]),
            zone_apply: pipe_in(&zone_pl, &zones, "zone_apply", &[]),
            gauge_layout,
            zone_layout,
            layout,
        };
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(format!("the GPU refused surfzone's kernels: {e}")));
        }
        Ok(k)
    }
}

/// CPU twins of the sort kernels: what `bin_keys` → `count_bins` → scan → `scatter` →
/// `sort_bins` must produce, written the plain way (tested against the kernels in
/// `tests/gpu_parity.rs`).
pub mod twins {
    use crate::layout::KIND_OUT;
    use surfzone_engine::nsearch::CellGrid;

    /// `bin_keys`: the bin of a particle at offset `o` (x, y, z, cell x) from the corner of cell
    /// `cell`, after moving it into the cell it has drifted to: boundary bins `0..nc`, fluid
    /// bins `nc..2nc`, and `2nc` for a removed particle or a fluid one that left the grid (a
    /// boundary one is clamped into the edge cell).
    pub fn bin_key(grid: &CellGrid, o: [f32; 4], cell: u32, code: u32) -> u32 {
        let nc = grid.n_cells() as u32;
        let kind = code & 0xff;
        if kind == KIND_OUT {
            return 2 * nc;
        }
        // Fluid and buffer particles (kinds 2 and 3) sort with the fluid and leave the run
        // outside the grid.
        let fluid = kind == 2 || kind == 3;
        let c = grid.coords(cell);
        let side = grid.cell as f32;
        let mut moved = [0u32; 3];
        for a in 0..3 {
            let to = c[a] as i64 + (o[a] / side).floor() as i64;
            if (to < 0 || to >= grid.dims[a] as i64) && fluid {
                return 2 * nc;
            }
            moved[a] = to.clamp(0, grid.dims[a] as i64 - 1) as u32;
        }
        let lin = grid.linear(moved);
        if fluid { nc + lin } else { lin }
    }

    /// `count_bins`: particles per bin (`n_bins` bins, the last one for removed particles).
    pub fn bin_counts(keys: &[u32], n_bins: usize) -> Vec<u32> {
        let mut c = vec![0u32; n_bins];
        for &k in keys {
            c[k as usize] += 1;
        }
        c
    }

    /// Exclusive prefix sum.
    pub fn exclusive_scan(counts: &[u32]) -> Vec<u32> {
        let mut run = 0u32;
        counts
            .iter()
            .map(|&c| {
                let b = run;
                run += c;
                b
            })
            .collect()
    }

    /// The sorted order of particles given their bin keys (`out_bin` drops a particle) and ids:
    /// by bin, then by id inside a bin.
    pub fn sorted_order(keys: &[u32], idp: &[u32], out_bin: u32) -> Vec<u32> {
        let mut order: Vec<u32> = (0..keys.len() as u32).filter(|&i| keys[i as usize] < out_bin).collect();
        order.sort_by_key(|&i| (keys[i as usize], idp[i as usize]));
        order
    }
}
