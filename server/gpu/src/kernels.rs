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
//! - `zones.wgsl`: the engine's `zones` run on what it reads back (`open_boundary_zones_match_the_cpu`).
//!
//! Every pipeline binds only the arrays its entry point uses: `common.wgsl` declares them all in
//! group 0, naga (wgpu's own WGSL front end) says which globals each entry point reaches, and each
//! [`Pipe`] gets a layout, and the run a bind group, of those alone. So no stage needs more
//! storage buffers per shader stage than it uses ([`storage_buffers_needed`]).

use crate::context::GpuError;
use surfzone_engine::scene::params::Parameters;
use surfzone_engine::sph::SphConstants;
use surfzone_engine::sph::kernel::KernelKind;
use surfzone_engine::sph::mdbc::SlipMode;
use surfzone_engine::sph::shifting::Shifting;
use surfzone_engine::sph::viscosity::ViscoKind;

const COMMON: &str = include_str!("shaders/common.wgsl");
const SORT: &str = include_str!("shaders/sort.wgsl");
const SCAN: &str = include_str!("shaders/scan.wgsl");
const FORCES: &str = include_str!("shaders/forces.wgsl");
const REDUCE: &str = include_str!("shaders/reduce.wgsl");
const INTEGRATE: &str = include_str!("shaders/integrate.wgsl");
const GAUGES: &str = include_str!("shaders/gauges.wgsl");
const ZONES: &str = include_str!("shaders/zones.wgsl");
const RELAX: &str = include_str!("shaders/relax.wgsl");

/// Storage buffers declared in `common.wgsl` (bindings 1–29 of group 0): the run's arrays,
/// each pipeline binding the ones it uses.
pub const STORAGE_BUFFERS: u32 = 29;

/// One compute pipeline and the group-0 bindings its entry point uses (binding 0 is the uniform
/// parameters, the others storage arrays); the run binds it a group of those alone.
pub struct Pipe {
    pub pipeline: wgpu::ComputePipeline,
    pub layout: wgpu::BindGroupLayout,
    /// The entry point.
    pub name: &'static str,
    /// The group-0 bindings it uses, ascending.
    pub bindings: Vec<u32>,
    /// Storage buffers it uses in group 1 (the gauges' or the zones' own).
    pub group1_storage: u32,
    /// Its place in the run's bind groups (`Kernels::pipes`).
    pub id: usize,
}

impl Pipe {
    /// Storage buffers the pipeline binds for the compute stage (both groups).
    pub fn storage_buffers(&self) -> u32 {
        self.bindings.iter().filter(|&&b| b != 0).count() as u32 + self.group1_storage
    }
}

/// The WGSL of each module the kernels are built from (`common.wgsl` in front), by name.
fn sources() -> [(&'static str, String); 8] {
    let with_common = |src: &str| format!("{COMMON}\n{src}");
    [
        ("sort", with_common(SORT)),
        ("scan", with_common(SCAN)),
        ("forces", with_common(FORCES)),
        ("reduce", with_common(REDUCE)),
        ("integrate", with_common(INTEGRATE)),
        // The gauges reuse the pair separation, kernel gradient and EOS of the forces.
        ("gauges", with_common(&format!("{FORCES}\n{GAUGES}"))),
        ("zones", with_common(ZONES)),
        ("relax", with_common(RELAX)),
    ]
}

/// An entry point's name and the (group, binding) of each resource it uses.
type EntryBindings = (String, Vec<(u32, u32)>);

/// Which (group, binding) each entry point of `src` uses, as naga reads the module.
fn bindings_by_entry(name: &str, src: &str) -> Result<Vec<EntryBindings>, GpuError> {
    let module = naga::front::wgsl::parse_str(src)
        .map_err(|e| GpuError::Device(format!("{name}.wgsl: {}", e.emit_to_string(src))))?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .map_err(|e| GpuError::Device(format!("{name}.wgsl does not validate: {e:?}")))?;
    Ok(module
        .entry_points
        .iter()
        .enumerate()
        .map(|(i, ep)| {
            let used = info.get_entry_point(i);
            let mut b: Vec<(u32, u32)> = module
                .global_variables
                .iter()
                .filter(|(h, _)| !used[*h].is_empty())
                .filter_map(|(_, g)| g.binding.as_ref().map(|r| (r.group, r.binding)))
                .collect();
            b.sort_unstable();
            (ep.name.clone(), b)
        })
        .collect())
}

/// Each module's name, WGSL and entry points' bindings, read once per process (the shaders are
/// fixed at build time; every run and `storage_buffers_needed` share the reading).
type Parsed = Vec<(&'static str, String, Vec<EntryBindings>)>;

fn parsed() -> Result<&'static Parsed, GpuError> {
    static PARSED: std::sync::OnceLock<Result<Parsed, GpuError>> = std::sync::OnceLock::new();
    PARSED
        .get_or_init(|| {
            sources()
                .into_iter()
                .map(|(name, src)| bindings_by_entry(name, &src).map(|b| (name, src, b)))
                .collect()
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// Every entry point of every module with the storage buffers it binds, the most first.
pub fn storage_buffers_by_entry() -> Result<Vec<(String, u32)>, GpuError> {
    let mut out = Vec::new();
    for (name, _, eps) in parsed()? {
        for (ep, b) in eps {
            let n = b.iter().filter(|&&(g, k)| !(g == 0 && k == 0)).count() as u32;
            out.push((format!("{name}::{ep}"), n));
        }
    }
    out.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    Ok(out)
}

/// The most storage buffers any pipeline binds in one shader stage: what a device must allow
/// (`max_storage_buffers_per_shader_stage`).
pub fn storage_buffers_needed() -> Result<u32, GpuError> {
    Ok(storage_buffers_by_entry()?.first().map_or(0, |e| e.1))
}

/// Every pipeline of a run.
pub struct Kernels {
    pub bin_keys: Pipe,
    pub clear_counts: Pipe,
    pub count_bins: Pipe,
    pub scan_local: Pipe,
    pub scan_sums: Pipe,
    pub scan_add: Pipe,
    pub scatter: Pipe,
    pub sort_bins: Pipe,
    /// The gather and the copy back in two passes each (see `sort.wgsl`).
    pub gather: [Pipe; 2],
    pub copy_back: [Pipe; 2],
    pub set_count: Pipe,
    pub forces: Pipe,
    /// mDBC boundary densities, before each `forces` (mDBC scenes only).
    pub mdbc: Pipe,
    /// mDBC2's no-penetration correction, before the evaluation that finishes a step
    /// (`NoPenetration` scenes only).
    pub no_penetration: Pipe,
    /// Particle shifting's gradients, before the evaluation that finishes a step (`Shifting`
    /// scenes only).
    pub shifting: Pipe,
    pub reduce_partial: Pipe,
    /// reduce_dt with MODE 0 (predictor), 1 (corrector), 2 (Verlet).
    pub reduce_dt: [Pipe; 3],
    /// The workgroups `reduce_partial` is dispatched with: enough to cover the particles once,
    /// at most 256 (its `GROUPS`; see `reduce.wgsl`).
    pub reduce_groups: u32,
    pub save: Pipe,
    pub predictor: Pipe,
    pub corrector: Pipe,
    pub verlet: Pipe,
    pub damp: Pipe,
    /// apply_motion: Symplectic half step (0), rest of the step (1), placement at the start
    /// (2), Verlet step (3).
    pub motion: [Pipe; 4],
    pub check: Pipe,
    pub end_step: Pipe,
    /// Gauges (`gauges.wgsl`), with the measurement's buffer in bind group 1.
    pub gauge_layout: wgpu::BindGroupLayout,
    pub probe_points: Pipe,
    pub probe_maxz: Pipe,
    pub probe_force: Pipe,
    /// Open boundary zones (`zones.wgsl`), with the zones' buffers in bind group 1.
    pub zone_layout: wgpu::BindGroupLayout,
    pub zone_select: Pipe,
    pub zone_apply: Pipe,
    /// Relaxation zones (`relax.wgsl`), with the zones' table and terms in bind group 1.
    pub relax_layout: wgpu::BindGroupLayout,
    pub relax: Pipe,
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

/// The uniform parameters at `binding`, for compute.
fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Kernels {
    /// `n_cap`: the particles the buffers hold (it sizes the time step's reduction).
    pub fn new(device: &wgpu::Device, c: &SphConstants, params: &Parameters, n_cap: u32) -> Result<Kernels, GpuError> {
        let gauge_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gauges"),
            entries: &[storage_entry(0)],
        });
        let zone_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("zones"),
            entries: &[storage_entry(0), storage_entry(1), storage_entry(2)],
        });
        let relax_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("relaxation zones"),
            entries: &[storage_entry(0), storage_entry(1)],
        });
        let parsed = parsed()?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut modules = Vec::new();
        for (name, src, used) in parsed {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(src.as_str().into()),
            });
            modules.push((*name, module, used));
        }
        let next_id = std::cell::Cell::new(0usize);
        // A pipeline of entry point `entry` of module `m`, its group-0 layout of the bindings the
        // entry point uses, and `group1` (the gauges' or the zones' layout) where it has one.
        let pipe_in =
            |m: &str, entry: &'static str, constants: &[(&str, f64)], group1: Option<&wgpu::BindGroupLayout>| {
                let (_, module, used) = modules.iter().find(|(n, _, _)| *n == m).expect("a module of sources()");
                let used = &used
                    .iter()
                    .find(|(e, _)| e == entry)
                    .expect("an entry point of the module")
                    .1;
                let bindings: Vec<u32> = used.iter().filter(|(g, _)| *g == 0).map(|(_, k)| *k).collect();
                let group1_storage = used.iter().filter(|(g, _)| *g == 1).count() as u32;
                let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
                    .iter()
                    .map(|&k| if k == 0 { uniform_entry(0) } else { storage_entry(k) })
                    .collect();
                let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(entry),
                    entries: &entries,
                });
                let groups: Vec<Option<&wgpu::BindGroupLayout>> = match group1 {
                    Some(g) => vec![Some(&layout), Some(g)],
                    None => vec![Some(&layout)],
                };
                let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(entry),
                    bind_group_layouts: &groups,
                    immediate_size: 0,
                });
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pl),
                    module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants,
                        zero_initialize_workgroup_memory: true,
                    },
                    cache: None,
                });
                let id = next_id.get();
                next_id.set(id + 1);
                Pipe {
                    pipeline,
                    layout,
                    name: entry,
                    bindings,
                    group1_storage,
                    id,
                }
            };
        let pipe = |m: &str, entry: &'static str, constants: &[(&str, f64)]| pipe_in(m, entry, constants, None);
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
            bin_keys: pipe("sort", "bin_keys", &[]),
            clear_counts: pipe("sort", "clear_counts", &[]),
            count_bins: pipe("sort", "count_bins", &[]),
            scan_local: pipe("scan", "scan_local", &[]),
            scan_sums: pipe("scan", "scan_sums", &[]),
            scan_add: pipe("scan", "scan_add", &[]),
            scatter: pipe("sort", "scatter", &[]),
            sort_bins: pipe("sort", "sort_bins", &[]),
            gather: ["gather_pos", "gather_rest"].map(|e| pipe("sort", e, &[])),
            copy_back: ["copy_back_pos", "copy_back_rest"].map(|e| pipe("sort", e, &[])),
            set_count: pipe("sort", "set_count", &[]),
            forces: pipe("forces", "forces", &force_consts),
            mdbc: pipe("forces", "mdbc", &force_consts),
            no_penetration: pipe("forces", "no_penetration", &force_consts),
            shifting: pipe("forces", "shifting", &shift_consts),
            reduce_partial: pipe("reduce", "reduce_partial", &[("GROUPS", groups)]),
            reduce_dt: [0.0, 1.0, 2.0].map(|m| pipe("reduce", "reduce_dt", &[("MODE", m), ("GROUPS", groups)])),
            reduce_groups,
            save: pipe("integrate", "save", &[]),
            predictor: pipe("integrate", "predictor", &[]),
            corrector: pipe("integrate", "corrector", &step_consts),
            verlet: pipe("integrate", "verlet", &step_consts),
            damp: pipe("integrate", "damp", &[]),
            motion: [0.0, 1.0, 2.0, 3.0].map(|m| pipe("integrate", "apply_motion", &[("MOTION_AT", m)])),
            check: pipe("integrate", "check", &[]),
            end_step: pipe("integrate", "end_step", &[]),
            probe_points: pipe_in("gauges", "probe_points", &force_consts, Some(&gauge_layout)),
            probe_maxz: pipe_in("gauges", "probe_maxz", &force_consts, Some(&gauge_layout)),
            probe_force: pipe_in("gauges", "probe_force", &force_consts, Some(&gauge_layout)),
            zone_select: pipe_in("zones", "zone_select", &[], Some(&zone_layout)),
            zone_apply: pipe_in("zones", "zone_apply", &[], Some(&zone_layout)),
            relax: pipe_in("relax", "relax", &[], Some(&relax_layout)),
            gauge_layout,
            zone_layout,
            relax_layout,
        };
        debug_assert_eq!(k.pipes().len(), next_id.get(), "every pipeline is listed in `pipes`");
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(format!("the GPU refused surfzone's kernels: {e}")));
        }
        Ok(k)
    }
}

impl Kernels {
    /// Every pipeline, in the order of their ids (the run's bind groups follow it).
    pub fn pipes(&self) -> Vec<&Pipe> {
        let mut v = vec![
            &self.bin_keys,
            &self.clear_counts,
            &self.count_bins,
            &self.scan_local,
            &self.scan_sums,
            &self.scan_add,
            &self.scatter,
            &self.sort_bins,
            &self.set_count,
            &self.forces,
            &self.mdbc,
            &self.no_penetration,
            &self.shifting,
            &self.reduce_partial,
            &self.save,
            &self.predictor,
            &self.corrector,
            &self.verlet,
            &self.damp,
            &self.check,
            &self.end_step,
            &self.probe_points,
            &self.probe_maxz,
            &self.probe_force,
            &self.zone_select,
            &self.zone_apply,
            &self.relax,
        ];
        v.extend(self.gather.iter());
        v.extend(self.copy_back.iter());
        v.extend(self.reduce_dt.iter());
        v.extend(self.motion.iter());
        v.sort_by_key(|p| p.id);
        v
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The most storage buffers a stage may bind: what many Vulkan and GL drivers offer per
    /// shader stage (Mesa's llvmpipe GL adapter, for one, offers 16).
    const STAGE_LIMIT: u32 = 16;
    /// WebGPU's default `maxStorageBuffersPerShaderStage`, the target for the core step's stages.
    const CORE_LIMIT: u32 = 8;
    /// The core WCSPH step's entry points (no zones, mDBC, shifting, bodies, damping or gauges).
    const CORE: &[&str] = &[
        "sort::bin_keys",
        "sort::clear_counts",
        "sort::count_bins",
        "sort::scatter",
        "sort::sort_bins",
        "sort::gather_pos",
        "sort::gather_rest",
        "sort::copy_back_pos",
        "sort::copy_back_rest",
        "sort::set_count",
        "scan::scan_local",
        "scan::scan_sums",
        "scan::scan_add",
        "forces::forces",
        "reduce::reduce_partial",
        "reduce::reduce_dt",
        "integrate::save",
        "integrate::predictor",
        "integrate::corrector",
        "integrate::verlet",
        "integrate::check",
        "integrate::end_step",
    ];
    /// Core stages over `CORE_LIMIT` today, with what they bind (none: the forces and the
    /// corrector, which reach the mDBC and shifting arrays in branches an override constant
    /// turns off, came within it by packing their pairs of arrays). Each may only come down.
    const CORE_OVER: &[(&str, u32)] = &[];

    #[test]
    fn every_shader_parses_and_validates_with_its_entry_points() {
        for (name, src) in sources() {
            let eps = bindings_by_entry(name, &src).unwrap_or_else(|e| panic!("{e}"));
            assert!(!eps.is_empty(), "{name}.wgsl has no entry point");
            for (ep, b) in &eps {
                assert!(
                    b.iter().all(|&(g, _)| g <= 1),
                    "{name}::{ep} binds a group past 1: {b:?}"
                );
            }
        }
    }

    #[test]
    fn no_stage_binds_more_storage_buffers_than_the_limits() {
        let all = storage_buffers_by_entry().expect("the shaders parse");
        println!("storage buffers per entry point: {all:?}");
        for (ep, n) in &all {
            assert!(
                *n <= STAGE_LIMIT,
                "{ep} binds {n} storage buffers (limit {STAGE_LIMIT})"
            );
        }
        for core in CORE {
            let (_, n) = all
                .iter()
                .find(|(e, _)| e == core)
                .unwrap_or_else(|| panic!("no entry point {core}"));
            match CORE_OVER.iter().find(|(e, _)| e == core) {
                Some(&(_, allowed)) => assert!(*n <= allowed, "{core} binds {n} storage buffers (was {allowed})"),
                None => assert!(
                    *n <= CORE_LIMIT,
                    "{core} binds {n} storage buffers (core limit {CORE_LIMIT})"
                ),
            }
        }
        assert!(storage_buffers_needed().expect("parses") <= STAGE_LIMIT);
    }

    #[test]
    fn the_binding_reader_sees_what_an_entry_point_reaches() {
        let src = "@group(0) @binding(1) var<storage, read_write> a: array<f32>;\n\
                   @group(0) @binding(2) var<storage, read_write> b: array<f32>;\n\
                   @group(1) @binding(0) var<storage, read_write> c: array<f32>;\n\
                   fn touch() { b[0] = 1.0; }\n\
                   @compute @workgroup_size(1) fn one() { a[0] = 2.0; }\n\
                   @compute @workgroup_size(1) fn two() { touch(); c[0] = 3.0; }";
        let eps = bindings_by_entry("test", src).expect("valid");
        let of = |name: &str| {
            eps.iter()
                .find(|(e, _)| e == name)
                .map(|(_, b)| b.clone())
                .expect("entry")
        };
        assert_eq!(of("one"), vec![(0, 1)]);
        assert_eq!(of("two"), vec![(0, 2), (1, 0)]);
    }
}
