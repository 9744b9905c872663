//! A run on the GPU: the particle state lives on the device; the host records batches of steps
//! (sort → forces → time step → integrate → check, all on the device, dt included) and reads
//! back a few numbers per batch. Particle data comes back only for outputs and gauges.

use crate::context::{self, Gpu, GpuError};
use crate::kernels::{Kernels, STORAGE_BUFFERS};
use crate::layout::{Damping, Excluded, KIND_BUFFER, KIND_OUT, Motion, Params, State};
use glam::{DVec3, Vec3};
use std::time::{Duration, Instant};
use surfzone_engine::backend::Backend;
use surfzone_engine::error::NumericalError;
use surfzone_engine::gauges::measure::{swl_from_masses, swl_points};
use surfzone_engine::gauges::{GaugeDef, GaugeKind, GaugeValue};
use surfzone_engine::motion::BodyTrack;
use surfzone_engine::nsearch::{CellGrid, CellSort};
use surfzone_engine::particles::{Kind, Particles};
use surfzone_engine::scene::Scene;
use surfzone_engine::scene::params::{KernelKind, Parameters, Shifting, StepAlgorithm};
use surfzone_engine::simulation::{ExcludedParticle, ExclusionReason, check_exclusion_limits, measure_gauges};
use surfzone_engine::sph::SphConstants;
use surfzone_engine::sph::interaction::{Coefs, KernelInputs};
use surfzone_engine::sph::kernel::{CubicSpline, Wendland};
use surfzone_engine::sph::timestep::TimeStepRule;
use wgpu::util::DeviceExt;

mod zones;

/// Most steps recorded in one submission.
const MAX_BATCH: u32 = 256;
/// Samples of a body's motion table per step of a batch (at the largest dt: finer at any
/// other). Linear interpolation of a sinusoid of period T between samples dt/4 apart is off by
/// (2π dt/4T)²/8 of its amplitude, below 1e-7 for dt < T/1000.
const MOTION_SAMPLES_PER_STEP: u32 = 4;

/// Byte offset of `State::t_batch`.
const T_BATCH_OFFSET: u64 = std::mem::offset_of!(State, t_batch) as u64;
/// Byte offset of `State::n_excluded`.
const N_EXCLUDED_OFFSET: u64 = std::mem::offset_of!(State, n_excluded) as u64;

/// Samples in a batch's motion table per body.
fn motion_samples(steps: u32) -> u32 {
    MOTION_SAMPLES_PER_STEP * steps + 2
}
const WG: u32 = 128;

struct Buffers {
    /// Every buffer of bind group 0 in binding order, each with its bytes per particle (0:
    /// not sized by the particle count), so that [`GpuSimulation::grow`] can enlarge the
    /// particle arrays. The named fields below are buffers it never replaces; the particle
    /// arrays the host reads are reached by their binding ([`Buffers::posc`] and the rest).
    bound: Vec<(wgpu::Buffer, u64)>,
    params: wgpu::Buffer,
    state: wgpu::Buffer,
    counts: wgpu::Buffer,
    begin: wgpu::Buffer,
    records: wgpu::Buffer,
    motion: wgpu::Buffer,
    /// mDBC ghost vectors by particle id (one zero entry with DBC).
    ghost: wgpu::Buffer,
    /// Read-back of the state and a batch's records, reused every batch.
    staging: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl Buffers {
    fn binding(&self, i: usize) -> &wgpu::Buffer {
        &self.bound[i].0
    }
    fn posc(&self) -> &wgpu::Buffer {
        self.binding(2)
    }
    fn cell(&self) -> &wgpu::Buffer {
        self.binding(3)
    }
    fn velrho(&self) -> &wgpu::Buffer {
        self.binding(4)
    }
    fn ident(&self) -> &wgpu::Buffer {
        self.binding(5)
    }
    fn keys(&self) -> &wgpu::Buffer {
        self.binding(16)
    }
    fn excluded(&self) -> &wgpu::Buffer {
        self.binding(24)
    }
}

/// The stages of a step, as `kernel_times` reports them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// Bin keys, counts, scan, scatter, in-bin order, gather.
    Sort,
    /// Pair interactions and the dt reductions.
    Forces,
    /// Save, predictor, corrector or Verlet, body motion.
    Integrate,
    /// Exclusion marks, non-finite checks and the end-of-step record.
    Checks,
}

const STAGES: [(Stage, &str); 4] = [
    (Stage::Sort, "sort"),
    (Stage::Forces, "forces"),
    (Stage::Integrate, "integrate"),
    (Stage::Checks, "checks"),
];

/// Where `encode_step` records a stage's dispatches.
trait Recorder {
    fn stage(&mut self, stage: Stage, record: &dyn Fn(&mut wgpu::ComputePass<'_>));
}

/// All stages into one compute pass (the normal run).
struct OnePass<'a, 'p>(&'a mut wgpu::ComputePass<'p>);

impl Recorder for OnePass<'_, '_> {
    fn stage(&mut self, _: Stage, record: &dyn Fn(&mut wgpu::ComputePass<'_>)) {
        record(self.0)
    }
}

/// Each stage in its own pass, with timestamps written at its start and end.
struct Timed<'a> {
    enc: &'a mut wgpu::CommandEncoder,
    set: &'a wgpu::QuerySet,
    bind: &'a wgpu::BindGroup,
    stages: Vec<Stage>,
}

impl Recorder for Timed<'_> {
    fn stage(&mut self, stage: Stage, record: &dyn Fn(&mut wgpu::ComputePass<'_>)) {
        let q = 2 * self.stages.len() as u32;
        let mut pass = self.enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("timed stage"),
            timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                query_set: self.set,
                beginning_of_pass_write_index: Some(q),
                end_of_pass_write_index: Some(q + 1),
            }),
        });
        pass.set_bind_group(0, self.bind, &[]);
        record(&mut pass);
        self.stages.push(stage);
    }
}

/// Timestamp queries for one timed batch, and the device time summed per stage.
struct Profiler {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    period_ns: f64,
    times: [Duration; 4],
}

/// Most stages a step records (Symplectic: sort, forces, integrate, forces, integrate, checks).
const STAGES_PER_STEP: u32 = 6;

/// What one run of the sort kernels read and wrote, for the tests against their CPU twins
/// ([`crate::kernels::twins`]).
#[derive(Debug, Clone)]
pub struct SortProbe {
    /// Before the sort: offsets (x, y, z, cell x), cells and (id, kind code) of each particle.
    pub posc: Vec<[f32; 4]>,
    pub cell: Vec<u32>,
    pub ident: Vec<[u32; 2]>,
    /// What `bin_keys` gave each particle, the bin counts and the bin starts (the scan).
    pub keys: Vec<u32>,
    pub counts: Vec<u32>,
    pub begin: Vec<u32>,
    /// (id, kind code) in the sorted order.
    pub sorted_ident: Vec<[u32; 2]>,
}

/// The GPU backend's run.
pub struct GpuSimulation {
    gpu: Gpu,
    k: Kernels,
    b: Buffers,
    consts: SphConstants,
    params: Parameters,
    grid: CellGrid,
    n_cap: u32,
    n_bins: u32,
    n_chunks: u32,
    motions: Vec<BodyTrack>,
    /// Damping zones the device applies after each step.
    n_damping: usize,
    rule: TimeStepRule,
    domain_min_z: f64,
    time: f64,
    steps: u64,
    /// The state read back after the last batch.
    state: State,
    excluded: Vec<ExcludedParticle>,
    n_fluid_initial: usize,
    host: Option<Particles>,
    loop_time: Duration,
    readback_time: Duration,
    /// The gauges' input/output buffer and its bind group, kept between measurements (grown
    /// when a measurement needs more).
    gauge_io: Option<(wgpu::Buffer, wgpu::BindGroup)>,
    /// The open boundary zones (`<inout>`), if the scene has any.
    zones: Option<zones::DeviceZones>,
    /// The dt of the last step.
    last_dt: f64,
}

/// A position as the device holds it: the offset from the corner of its cell (w: the cell's x
/// index) and the cell's linear index; a point outside the grid goes to the nearest cell.
fn place(grid: &CellGrid, x: DVec3) -> ([f32; 4], u32) {
    let r = (x - grid.origin) / grid.cell;
    let c = [0, 1, 2].map(|a| {
        if a == 1 && grid.dims[1] == 1 {
            0
        } else {
            (r[a].floor().max(0.0) as u32).min(grid.dims[a] - 1)
        }
    });
    let o = grid.offset_in(c, x);
    ([o.x, o.y, o.z, c[0] as f32], grid.linear(c))
}

fn storage(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn init(device: &wgpu::Device, label: &str, data: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: data,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    })
}

fn readback_buffer(device: &wgpu::Device, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: bytes.max(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A bind group of `bufs`, bound whole in order from binding 0.
fn bind_in_order<'a>(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    bufs: impl IntoIterator<Item = &'a wgpu::Buffer>,
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = bufs
        .into_iter()
        .enumerate()
        .map(|(i, buf)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: buf.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

fn bind_all(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, bound: &[(wgpu::Buffer, u64)]) -> wgpu::BindGroup {
    bind_in_order(device, layout, "surfzone", bound.iter().map(|(buf, _)| buf))
}

fn groups(n: u32, per: u32) -> (u32, u32) {
    let g = n.div_ceil(per).max(1);
    if g <= 65535 { (g, 1) } else { (65535, g.div_ceil(65535)) }
}

impl GpuSimulation {
    /// Uploads a scene to the adapter `adapter` (see [`context::open`]).
    pub fn new(scene: &Scene, adapter: Option<&str>) -> Result<GpuSimulation, GpuError> {
        GpuSimulation::with_room(scene, adapter, None)
    }

    /// As [`GpuSimulation::new`], with the arrays holding `room` particles beyond the scene's
    /// before they first grow (default: with open boundary zones, the scene's count and 1024
    /// more; without, none, as nothing adds particles).
    pub fn with_room(scene: &Scene, adapter: Option<&str>, room: Option<u32>) -> Result<GpuSimulation, GpuError> {
        let p = &scene.params;
        let consts = SphConstants::of_scene(scene);
        let grid = scene.grid();
        let rule = TimeStepRule::of_scene(scene);
        let parts = &scene.particles;
        let n = parts.len();
        let zone_set = surfzone_engine::inout::ZoneSet::of_scene(scene, &consts);
        // Open boundary zones append particles at the end of the arrays and leave the ones they
        // remove for the next sort: room for the box to hold twice its particles before the
        // arrays grow (`grow`).
        let room = match (&zone_set, room) {
            (None, _) => 0,
            (Some(_), Some(r)) => r as usize,
            (Some(_), None) => n + 1024,
        };
        let n_cap = (n + room).max(1) as u32;
        let n_cells = grid.n_cells();
        let n_bins = 2 * n_cells as u64 + 1;
        if n_bins > u32::MAX as u64 / 2 {
            return Err(GpuError::Limit(format!(
                "the domain has {n_cells} cells of 2h; the GPU backend indexes bins with 32 bits"
            )));
        }
        let n_bins = n_bins as u32;
        let n_chunks = n_bins.div_ceil(1024);
        // The largest binding: a particle array, the bins, or with zones the exclusion records
        // and the zones' records, which hold every particle the arrays can.
        let mut largest = (n_cap as u64 * 16).max(n_bins as u64 * 4);
        if zone_set.is_some() {
            largest = largest.max(n_cap as u64 * std::mem::size_of::<Excluded>() as u64);
        }
        let gpu = context::open(adapter, largest, STORAGE_BUFFERS)?;
        let k = Kernels::new(&gpu.device, &consts, p, n_cap)?;
        let motions = BodyTrack::of_scene(scene).map_err(GpuError::Device)?;

        // Initial state, unsorted: the first sort puts it in order.
        let mut posc = Vec::with_capacity(n);
        let mut cell = Vec::with_capacity(n);
        for &x in &parts.pos {
            let (o, c) = place(&grid, x);
            posc.push(o);
            cell.push(c);
        }
        let velrho: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let v = parts.vel[i];
                [v.x, v.y, v.z, parts.rho[i]]
            })
            .collect();
        let ident: Vec<[u32; 2]> = (0..n)
            .map(|i| [parts.idp[i], parts.kind[i] as u32 | ((parts.mk[i] as u32) << 8)])
            .collect();
        let dt0 = scene.first_dt();
        let state0 = State {
            n: n as u32,
            n_bound: 0,
            step: 0,
            k: 0,
            dt: dt0 as f32,
            dt_next: dt0 as f32,
            dt_p: 0.0,
            raised: 0,
            n_excluded: 0,
            n_nonfinite: 0,
            first_bad_idp: u32::MAX,
            t_batch: 0.0,
        };
        let params = params_of(&consts, &rule, scene, n_cap, n_chunks, motions.len() as u32);
        let d = &gpu.device;
        let n64 = n_cap as u64;
        let b16 = |label| storage(d, label, n64 * 16);
        let prm = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let state = init(d, "state", bytemuck::bytes_of(&state0));
        // Sized for n_cap particles, the first n filled.
        let with_room = |label, data: &[u8], per: u64| {
            let buf = storage(d, label, n64 * per);
            gpu.queue.write_buffer(&buf, 0, data);
            buf
        };
        let posc_buf = with_room("posc", bytemuck::cast_slice(&posc), 16);
        let cell_buf = with_room("cell", bytemuck::cast_slice(&cell), 4);
        let velrho_buf = with_room("velrho", bytemuck::cast_slice(&velrho), 16);
        let ident_buf = with_room("ident", bytemuck::cast_slice(&ident), 8);
        let prev = with_room("prev", bytemuck::cast_slice(&velrho), 16);
        let posc_b = b16("posc_b");
        let cell_b = storage(d, "cell_b", n64 * 4);
        let velrho_b = b16("velrho_b");
        let ident_b = storage(d, "ident_b", n64 * 8);
        let prev_b = b16("prev_b");
        let pre_posc = b16("pre_posc");
        let pre_velrho = b16("pre_velrho");
        let ace = b16("ace");
        let red = b16("red");
        let keys = storage(d, "keys", n64 * 4);
        let ranks = storage(d, "ranks", n64 * 4);
        let counts = storage(d, "counts", n_bins as u64 * 4);
        let begin = storage(d, "begin", n_bins as u64 * 4);
        let order = storage(d, "order", n64 * 4);
        let sums = storage(d, "sums", n_chunks as u64 * 4);
        let partials = storage(d, "partials", 256 * 16);
        let records = storage(d, "records", MAX_BATCH as u64 * 8);
        // The exclusions of one batch (the host reads them and resets the count after each):
        // every fluid particle at most once; with zones, every particle the arrays can hold.
        let n_fluid = if zone_set.is_some() {
            n64
        } else {
            parts.n_fluid().max(1) as u64
        };
        let excluded = storage(d, "excluded", n_fluid * std::mem::size_of::<Excluded>() as u64);
        let motion_entries = 1 + motions.len().max(1) as u64 * (motion_samples(MAX_BATCH) as u64 + 2);
        let motion = storage(d, "motion", motion_entries * std::mem::size_of::<Motion>() as u64);
        let damping = init(d, "damping", bytemuck::cast_slice(&damping_table(scene, &grid)));
        // mDBC ghost vectors by particle id (boundaries have ids 0..n_boundary).
        let ghost_table: Vec<[f32; 4]> = if scene.bound_normals.is_empty() {
            vec![[0.0; 4]]
        } else {
            scene.bound_normals.iter().map(|g| [g.x, g.y, g.z, 0.0]).collect()
        };
        if consts.mdbc && scene.bound_normals.len() != parts.n_boundary() {
            return Err(GpuError::Device(format!(
                "mDBC needs a ghost vector for each of the {} boundary particles; the scene has {}",
                parts.n_boundary(),
                scene.bound_normals.len()
            )));
        }
        let ghost = init(d, "ghost", bytemuck::cast_slice(&ghost_table));
        // mDBC2's velocities (common.wgsl): the walls' entries where they lend a velocity, every
        // particle's with NoPenetration.
        let mdbc2_vel = storage(
            d,
            "mdbc2_vel",
            if consts.no_penetration {
                n64 * 16
            } else if consts.walls_lend_velocity() {
                parts.n_boundary().max(1) as u64 * 16
            } else {
                16
            },
        );
        let shifting = p.shifting != Shifting::Off;
        let shift = storage(d, "shift", if shifting { n64 * 16 } else { 16 });
        // Binding order, as the kernels declare them (kernels.rs), with bytes per particle.
        let per_excluded = if zone_set.is_some() {
            std::mem::size_of::<Excluded>() as u64
        } else {
            0
        };
        let bound: Vec<(wgpu::Buffer, u64)> = vec![
            (prm.clone(), 0),
            (state.clone(), 0),
            (posc_buf, 16),
            (cell_buf, 4),
            (velrho_buf, 16),
            (ident_buf, 8),
            (prev, 16),
            (posc_b, 16),
            (cell_b, 4),
            (velrho_b, 16),
            (ident_b, 8),
            (prev_b, 16),
            (pre_posc, 16),
            (pre_velrho, 16),
            (ace, 16),
            (red, 16),
            (keys, 4),
            (ranks, 4),
            (counts.clone(), 0),
            (begin.clone(), 0),
            (order, 4),
            (sums, 0),
            (partials, 0),
            (records.clone(), 0),
            (excluded, per_excluded),
            (motion.clone(), 0),
            (damping, 0),
            (ghost.clone(), 0),
            (mdbc2_vel, if consts.no_penetration { 16 } else { 0 }),
            (shift, if shifting { 16 } else { 0 }),
        ];
        let bind = bind_all(d, &k.layout, &bound);
        let b = Buffers {
            bound,
            params: prm,
            state,
            counts,
            begin,
            records,
            motion,
            ghost,
            // The state, a batch's records and the zones' count.
            staging: readback_buffer(d, std::mem::size_of::<State>() as u64 + MAX_BATCH as u64 * 8 + 16),
            bind,
        };
        let mut sim = GpuSimulation {
            gpu,
            k,
            b,
            consts,
            params: p.clone(),
            grid,
            n_cap,
            n_bins,
            n_chunks,
            motions,
            n_damping: scene.damping.len(),
            rule,
            domain_min_z: scene.domain_min.z,
            time: 0.0,
            steps: 0,
            state: state0,
            excluded: Vec::new(),
            n_fluid_initial: parts.n_fluid(),
            host: None,
            loop_time: Duration::ZERO,
            readback_time: Duration::ZERO,
            gauge_io: None,
            zones: None,
            last_dt: 0.0,
        };
        if let Some(set) = zone_set {
            sim.zones = Some(zones::DeviceZones::new(
                set,
                scene,
                &sim.gpu.device,
                &sim.k.zone_layout,
                n_cap,
            ));
        }
        // Sorted from the start, as the CPU backend is before its first step.
        let mut enc = sim.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(0, &sim.b.bind, &[]);
            sim.encode_sort(&mut pass);
        }
        sim.gpu.queue.submit([enc.finish()]);
        sim.read_state(0, false)?;
        Ok(sim)
    }

    /// The adapter this run uses.
    pub fn adapter(&self) -> String {
        self.gpu.describe()
    }

    fn encoder(&self) -> wgpu::CommandEncoder {
        self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("surfzone"),
        })
    }

    /// The particles in the arrays now (the device's count as last read or set): what a
    /// per-particle kernel is dispatched over, rather than the arrays' capacity (idle
    /// invocations cost time on some devices: lavapipe's steps took 1.7 times as long with
    /// twice the capacity). A batch's sorts only ever shrink the count.
    fn live(&self) -> u32 {
        self.state.n.max(1)
    }

    /// The particles the arrays hold before they must grow.
    pub fn capacity(&self) -> u32 {
        self.n_cap
    }

    /// Enlarges the particle arrays to hold at least `need` particles, for open boundary zones
    /// that bring in more fluid than they let out. Each array sized by the particle count is
    /// replaced by one of twice its capacity, or of `need` and 1024 more where that is larger,
    /// with its contents copied over on the device, and the bind groups are made again. The
    /// kernels stay as they are: each runs over the particles in the arrays, not over their
    /// capacity, and the time step's reduction strides over however many there are, so a run
    /// that grows gives the same results as one that had the room from the start.
    fn grow(&mut self, need: u64) -> Result<(), GpuError> {
        let limits = &self.gpu.limits;
        let per_binding = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        let widest = self
            .b
            .bound
            .iter()
            .map(|(_, per)| *per)
            .chain([std::mem::size_of::<crate::layout::ZoneRec>() as u64])
            .max()
            .unwrap_or(16);
        let most = (per_binding / widest).min(u32::MAX as u64);
        let cap = (2 * self.n_cap as u64).max(need + 1024).min(most);
        if cap < need {
            return Err(GpuError::Limit(format!(
                "the open boundary zones need room for {need} particles, and adapter {} holds at most                  {most} in an array ({:.1} MiB per binding); the box takes in far more fluid than it                  lets out: run it with --backend cpu",
                self.gpu.info.name,
                per_binding as f64 / 1048576.0
            )));
        }
        let mut enc = self.encoder();
        let d = &self.gpu.device;
        for (buf, per) in &mut self.b.bound {
            if *per > 0 {
                let grown = storage(d, "grown", cap * *per);
                enc.copy_buffer_to_buffer(buf, 0, &grown, 0, buf.size());
                *buf = grown;
            }
        }
        // Params.n_cap, the uniform block's first field (the kernels do not read it).
        self.gpu
            .queue
            .write_buffer(&self.b.params, 0, bytemuck::bytes_of(&(cap as u32)));
        self.gpu.queue.submit([enc.finish()]);
        self.b.bind = bind_all(d, &self.k.layout, &self.b.bound);
        if let Some(z) = &mut self.zones {
            z.resize(d, &self.k.zone_layout, cap as u32);
        }
        tracing::info!(from = self.n_cap, to = cap, "the GPU's particle arrays grew");
        self.n_cap = cap as u32;
        Ok(())
    }

    fn dispatch(&self, pass: &mut wgpu::ComputePass, pipe: &wgpu::ComputePipeline, n: u32, per: u32) {
        pass.set_pipeline(pipe);
        let (x, y) = groups(n, per);
        pass.dispatch_workgroups(x, y, 1);
    }

    fn encode_sort(&self, pass: &mut wgpu::ComputePass) {
        let k = &self.k;
        let n = self.live();
        self.dispatch(pass, &k.bin_keys, n, WG);
        self.dispatch(pass, &k.clear_counts, self.n_bins, WG);
        self.dispatch(pass, &k.count_bins, n, WG);
        self.dispatch(pass, &k.scan_local, self.n_chunks * 1024, 1024);
        self.dispatch(pass, &k.scan_sums, 1, 1);
        self.dispatch(pass, &k.scan_add, self.n_chunks * 1024, 1024);
        self.dispatch(pass, &k.scatter, n, WG);
        self.dispatch(pass, &k.sort_bins, self.n_bins, WG);
        self.dispatch(pass, &k.gather, n, WG);
        self.dispatch(pass, &k.copy_back, n, WG);
        self.dispatch(pass, &k.set_count, 1, 1);
    }

    fn encode_forces(&self, pass: &mut wgpu::ComputePass, mode: usize) {
        let k = &self.k;
        if self.consts.mdbc {
            self.dispatch(pass, &k.mdbc, self.live(), WG);
        }
        // Modes 1 and 2 finish a step (corrector, Verlet): the no-penetration changes are theirs.
        if self.consts.no_penetration && mode != 0 {
            self.dispatch(pass, &k.no_penetration, self.live(), WG);
        }
        if self.params.shifting != Shifting::Off && mode != 0 {
            self.dispatch(pass, &k.shifting, self.live(), WG);
        }
        self.dispatch(pass, &k.forces, self.live(), WG);
        pass.set_pipeline(&k.reduce_partial);
        pass.dispatch_workgroups(k.reduce_groups, 1, 1);
        pass.set_pipeline(&k.reduce_dt[mode]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Records one whole step, stage by stage, through `rec`; `motion` moves the prescribed
    /// bodies at the predictor's half step and at the end of the step.
    fn encode_step(&self, rec: &mut impl Recorder, motion: bool) {
        let k = &self.k;
        let damping = self.n_damping > 0;
        let n = self.live();
        rec.stage(Stage::Sort, &|p| self.encode_sort(p));
        match self.params.step_algorithm {
            StepAlgorithm::Symplectic => {
                rec.stage(Stage::Forces, &|p| self.encode_forces(p, 0));
                rec.stage(Stage::Integrate, &|p| {
                    self.dispatch(p, &k.save, n, WG);
                    self.dispatch(p, &k.predictor, n, WG);
                    if motion {
                        self.dispatch(p, &k.motion[0], n, WG);
                    }
                });
                rec.stage(Stage::Forces, &|p| self.encode_forces(p, 1));
                rec.stage(Stage::Integrate, &|p| {
                    self.dispatch(p, &k.corrector, n, WG);
                    if damping {
                        self.dispatch(p, &k.damp, n, WG);
                    }
                    if motion {
                        self.dispatch(p, &k.motion[1], n, WG);
                    }
                });
            }
            StepAlgorithm::Verlet => {
                rec.stage(Stage::Forces, &|p| self.encode_forces(p, 2));
                rec.stage(Stage::Integrate, &|p| {
                    self.dispatch(p, &k.verlet, n, WG);
                    if damping {
                        self.dispatch(p, &k.damp, n, WG);
                    }
                    if motion {
                        self.dispatch(p, &k.motion[3], n, WG);
                    }
                });
            }
        }
        rec.stage(Stage::Checks, &|p| {
            self.dispatch(p, &k.check, n, WG);
            p.set_pipeline(&k.end_step);
            p.dispatch_workgroups(1, 1, 1);
        });
    }

    /// Copies regions (buffer, byte offset, bytes) from the device in one submission and one
    /// wait, through `staging` where given (it must hold them all), else a buffer made for it.
    fn read(
        &self,
        staging: Option<&wgpu::Buffer>,
        regions: &[(&wgpu::Buffer, u64, u64)],
    ) -> Result<Vec<Vec<u8>>, GpuError> {
        let sizes: Vec<u64> = regions.iter().map(|r| r.2.max(4).div_ceil(4) * 4).collect();
        let total: u64 = sizes.iter().sum();
        let made;
        let staging = match staging {
            Some(s) => s,
            None => {
                made = readback_buffer(&self.gpu.device, total);
                &made
            }
        };
        let mut enc = self.encoder();
        let mut at = 0;
        for ((src, offset, _), &size) in regions.iter().zip(&sizes) {
            enc.copy_buffer_to_buffer(src, *offset, staging, at, size);
            at += size;
        }
        self.gpu.queue.submit([enc.finish()]);
        let slice = staging.slice(..total);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("the GPU stopped answering: {e}")))?;
        rx.recv()
            .map_err(|_| GpuError::Device("a read-back never completed".into()))?
            .map_err(|e| GpuError::Device(format!("cannot read back from the GPU: {e}")))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Device(format!("cannot map a read-back buffer: {e}")))?
            .to_vec();
        staging.unmap();
        let mut out = Vec::with_capacity(regions.len());
        let mut at = 0;
        for (r, &size) in regions.iter().zip(&sizes) {
            out.push(data[at as usize..(at + r.2) as usize].to_vec());
            at += size;
        }
        Ok(out)
    }

    /// Reads the device state and the records of the last `steps` steps (one round trip,
    /// through the run's own staging buffer).
    /// With `zones`, also the zones' selection count the batch ended with.
    fn read_state(&mut self, steps: u32, zones: bool) -> Result<Vec<[u32; 2]>, GpuError> {
        let state_bytes = std::mem::size_of::<State>() as u64;
        let mut regions = vec![(&self.b.state, 0, state_bytes), (&self.b.records, 0, steps as u64 * 8)];
        regions.extend(self.zone_count_region().filter(|_| zones));
        let r = self.read(Some(&self.b.staging), &regions)?;
        self.state = bytemuck::pod_read_unaligned(&r[0]);
        if let Some(count) = r.get(2) {
            self.zone_count_read(bytemuck::pod_read_unaligned(count));
        }
        Ok(bytemuck::pod_collect_to_vec(&r[1]))
    }

    /// Uploads the bodies' motion tables for a batch of up to `steps` steps from the current
    /// time: each body's displacement still to make (beyond what its particles have had) and
    /// velocity, sampled from the host's f64 timeline over the longest time the batch can span.
    fn motion_table(&mut self, steps: u32) {
        let samples = motion_samples(steps);
        let tau = steps as f64 * self.dt_bound() / (samples - 2) as f64;
        let mut table = vec![Motion {
            delta: [tau as f32, samples as f32, 0.0, 0.0],
            vel: [0.0; 4],
        }];
        for body in &self.motions {
            let applied = body.applied();
            for k in 0..samples {
                let t = self.time + k as f64 * tau;
                // A flap's samples carry its angle still to turn and its angular velocity.
                let (d, v) = match body.angle_at(t) {
                    Some((theta, omega)) => (
                        Vec3::new((theta - body.applied_angle()) as f32, 0.0, 0.0),
                        Vec3::new(omega as f32, 0.0, 0.0),
                    ),
                    None => (
                        (body.displacement_at(t) - applied).as_vec3(),
                        body.velocity_at(t).as_vec3(),
                    ),
                };
                table.push(Motion {
                    delta: [d.x, d.y, d.z, body.mk as f32],
                    vel: [v.x, v.y, v.z, 0.0],
                });
            }
        }
        // Then two entries per body: a flap's hinge point (relative to the grid origin; w 1)
        // and axis, or zeros (w 0) for a translating body.
        for body in &self.motions {
            match &body.flap {
                Some(f) => {
                    let p = (f.point - self.grid.origin).as_vec3();
                    let a = f.axis.as_vec3();
                    table.push(Motion {
                        delta: [p.x, p.y, p.z, 1.0],
                        vel: [0.0; 4],
                    });
                    table.push(Motion {
                        delta: [a.x, a.y, a.z, 0.0],
                        vel: [0.0; 4],
                    });
                }
                None => table.extend([<Motion as bytemuck::Zeroable>::zeroed(); 2]),
            }
        }
        self.gpu
            .queue
            .write_buffer(&self.b.motion, 0, bytemuck::cast_slice(&table));
    }

    /// Feeds each absorbing wavemaker the surface its gauge measures on the device now and
    /// places the bodies again where a correction changed (as the CPU backend does each step).
    fn update_awas(&mut self) -> Result<(), NumericalError> {
        let t = self.time;
        let asks: Vec<(usize, GaugeDef)> = self
            .motions
            .iter()
            .enumerate()
            .filter(|_| self.steps > 0)
            .filter_map(|(i, b)| {
                let kind = b.awas_gauge(t)?;
                Some((
                    i,
                    GaugeDef {
                        name: format!("awas_mkbound{}", b.timeline.mkbound),
                        kind,
                        timing: surfzone_engine::gauges::GaugeTiming::every_step(),
                    },
                ))
            })
            .collect();
        let defs: Vec<GaugeDef> = asks.iter().map(|(_, d)| d.clone()).collect();
        let values = if defs.is_empty() {
            Vec::new()
        } else {
            self.measure_on_device(&defs).map_err(|e| self.device_error(e))?
        };
        let mut changed = false;
        for (i, body) in self.motions.iter_mut().enumerate() {
            if body.awas.is_none() {
                continue;
            }
            let z = asks
                .iter()
                .zip(&values)
                .find(|((j, _), _)| *j == i)
                .and_then(|(_, v)| match v {
                    GaugeValue::Swl(p) => Some(p.z),
                    _ => None,
                });
            changed |= body.awas_update(t, z);
        }
        if changed {
            self.place_bodies();
        }
        Ok(())
    }

    /// Places the bodies where their motion has them at the start of the run (its own small
    /// submission).
    fn place_bodies(&mut self) {
        self.motion_table(1);
        self.gpu
            .queue
            .write_buffer(&self.b.state, T_BATCH_OFFSET, bytemuck::bytes_of(&0f32));
        let mut enc = self.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(0, &self.b.bind, &[]);
            self.dispatch(&mut pass, &self.k.motion[2], self.live(), WG);
        }
        self.gpu.queue.submit([enc.finish()]);
        let t = self.time;
        for body in &mut self.motions {
            body.move_to(t);
            body.turn_to(t);
        }
    }

    /// The largest time step the next steps can take (the rule's bound, or the next step's dt
    /// when that is larger, as DtIni can be): a batch that short cannot pass `until`.
    fn dt_bound(&self) -> f64 {
        self.rule.max_dt().max(self.state.dt as f64)
    }

    /// Runs the sort kernels once on the current state and returns what they read and wrote
    /// (for the kernels' twin tests). The state stays a valid one: the next step sorts again,
    /// and particles this sort removes are reported by the next batch as usual.
    pub fn probe_sort(&mut self) -> Result<SortProbe, GpuError> {
        let n = self.state.n as u64;
        let before = self.read(
            None,
            &[
                (self.b.posc(), 0, n * 16),
                (self.b.cell(), 0, n * 4),
                (self.b.ident(), 0, n * 8),
            ],
        )?;
        let mut enc = self.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(0, &self.b.bind, &[]);
            self.encode_sort(&mut pass);
        }
        self.gpu.queue.submit([enc.finish()]);
        let nb = self.n_bins as u64 * 4;
        let after = self.read(
            None,
            &[
                (self.b.keys(), 0, n * 4),
                (&self.b.counts, 0, nb),
                (&self.b.begin, 0, nb),
                (&self.b.state, 0, std::mem::size_of::<State>() as u64),
            ],
        )?;
        let mut state: State = bytemuck::pod_read_unaligned(&after[3]);
        // Left for the next batch to read back, as for any exclusion.
        state.n_excluded = self.state.n_excluded;
        self.state = state;
        // The zones' copy holds indices of the order before this sort.
        if let Some(z) = &mut self.zones {
            z.forget_copy();
        }
        let sorted = self.read(None, &[(self.b.ident(), 0, state.n as u64 * 8)])?;
        self.host = None;
        Ok(SortProbe {
            posc: bytemuck::pod_collect_to_vec(&before[0]),
            cell: bytemuck::pod_collect_to_vec(&before[1]),
            ident: bytemuck::pod_collect_to_vec(&before[2]),
            keys: bytemuck::pod_collect_to_vec(&after[0]),
            counts: bytemuck::pod_collect_to_vec(&after[1]),
            begin: bytemuck::pod_collect_to_vec(&after[2]),
            sorted_ident: bytemuck::pod_collect_to_vec(&sorted[0]),
        })
    }

    /// The grid the device sorts on.
    pub fn grid(&self) -> &CellGrid {
        &self.grid
    }

    /// Runs one batch of `steps` steps and folds its records into the host's view.
    fn batch(&mut self, steps: u32) -> Result<(), NumericalError> {
        self.batch_timed(steps, None)
    }

    /// `batch`, and with `profiler` each stage of each step in its own compute pass between
    /// two timestamps, whose device time is added to `profiler.times`.
    fn batch_timed(&mut self, steps: u32, profiler: Option<&mut Profiler>) -> Result<(), NumericalError> {
        let t0 = Instant::now();
        let with_motion = !self.motions.is_empty();
        if with_motion {
            self.motion_table(steps);
        }
        // Reset the batch's step counter and clock.
        self.gpu
            .queue
            .write_buffer(&self.b.state, 12, bytemuck::bytes_of(&0u32));
        self.gpu
            .queue
            .write_buffer(&self.b.state, T_BATCH_OFFSET, bytemuck::bytes_of(&0f32));
        let mut enc = self.encoder();
        let mut timed_stages = Vec::new();
        match &profiler {
            None => {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
                pass.set_bind_group(0, &self.b.bind, &[]);
                let mut rec = OnePass(&mut pass);
                for _ in 0..steps {
                    self.encode_step(&mut rec, with_motion);
                }
            }
            Some(prof) => {
                let mut rec = Timed {
                    enc: &mut enc,
                    set: &prof.set,
                    bind: &self.b.bind,
                    stages: Vec::new(),
                };
                for _ in 0..steps {
                    self.encode_step(&mut rec, with_motion);
                }
                timed_stages = rec.stages;
                enc.resolve_query_set(&prof.set, 0..2 * timed_stages.len() as u32, &prof.resolve, 0);
            }
        }
        if self.zones.is_some() {
            // The particles the zones act on after this batch, counted in its read-back.
            self.encode_zone_select(&mut enc);
        }
        self.gpu.queue.submit([enc.finish()]);
        let t1 = Instant::now();
        let (time, step) = (self.time, self.steps);
        let numerical = move |e: GpuError| NumericalError::Device {
            what: e.to_string(),
            time,
            step,
        };
        let before = self.state;
        let rec = self.read_state(steps, self.zones.is_some()).map_err(numerical)?;
        let st = self.state;
        let mut times = Vec::with_capacity(rec.len());
        for r in &rec {
            self.last_dt = f32::from_bits(r[0]) as f64;
            self.time += self.last_dt;
            times.push(self.time);
        }
        self.steps += st.k as u64;
        if st.n_excluded > before.n_excluded {
            let size = std::mem::size_of::<Excluded>() as u64;
            let raw = self
                .read(
                    None,
                    &[(
                        self.b.excluded(),
                        before.n_excluded as u64 * size,
                        (st.n_excluded - before.n_excluded) as u64 * size,
                    )],
                )
                .map_err(numerical)?;
            let mut new: Vec<Excluded> = bytemuck::pod_collect_to_vec(&raw[0]);
            new.sort_by_key(|e| (e.step, e.idp));
            let first_step = before.step;
            for e in new {
                let kk = (e.step.saturating_sub(first_step) as usize).min(times.len().saturating_sub(1));
                let c = self.grid.coords(e.cell);
                let pos = self.grid.cell_origin(c) + Vec3::new(e.posc[0], e.posc[1], e.posc[2]).as_dvec3();
                self.excluded.push(ExcludedParticle {
                    idp: e.idp,
                    time: times.get(kk).copied().unwrap_or(self.time),
                    reason: if e.reason == 0 {
                        ExclusionReason::Position
                    } else {
                        ExclusionReason::Density
                    },
                    pos,
                    vel: Vec3::new(e.velrho[0], e.velrho[1], e.velrho[2]),
                    rho: e.velrho[3],
                });
            }
        }
        if st.n_excluded > 0 {
            // Read: the next batch's records start again at the first slot, so that a run that
            // takes fluid in through zones never outgrows the buffer.
            self.gpu
                .queue
                .write_buffer(&self.b.state, N_EXCLUDED_OFFSET, bytemuck::bytes_of(&0u32));
            self.state.n_excluded = 0;
        }
        if let Some(prof) = profiler {
            let raw = self
                .read(None, &[(&prof.resolve, 0, 16 * timed_stages.len() as u64)])
                .map_err(numerical)?;
            let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&raw[0]);
            for (k, stage) in timed_stages.iter().enumerate() {
                let ns = ticks[2 * k + 1].saturating_sub(ticks[2 * k]) as f64 * prof.period_ns;
                prof.times[*stage as usize] += Duration::from_secs_f64(ns * 1e-9);
            }
        }
        self.host = None;
        self.readback_time += t1.elapsed();
        self.loop_time += t0.elapsed();
        // The device moved the bodies to the batch's end: the host's record follows.
        let t = self.time;
        for body in &mut self.motions {
            body.move_to(t);
            body.turn_to(t);
        }
        if st.n_nonfinite > 0 {
            return Err(NumericalError::NonFinite {
                what: format!(
                    "particle idp {} (and {} values in all)",
                    st.first_bad_idp, st.n_nonfinite
                ),
                time: self.time,
                step: self.steps,
            });
        }
        check_exclusion_limits(
            &self.params,
            self.excluded.len(),
            self.n_fluid_initial,
            self.time,
            self.steps,
        )
    }

    /// The device state as host particles, in the device's sorted order. `keep_out`: keep the
    /// particles marked for removal at the next sort (as fluid), as the CPU backend's gauges see
    /// them; else drop them. Also returns the cells of the last sort and the bin starts.
    fn download(&self, keep_out: bool) -> Result<(Particles, Vec<u32>, Vec<u32>), GpuError> {
        let n = self.state.n as u64;
        let r = self.read(
            None,
            &[
                (self.b.posc(), 0, n * 16),
                (self.b.cell(), 0, n * 4),
                (self.b.velrho(), 0, n * 16),
                (self.b.ident(), 0, n * 8),
                (&self.b.begin, 0, self.n_bins as u64 * 4),
            ],
        )?;
        let posc: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&r[0]);
        let cell: Vec<u32> = bytemuck::pod_collect_to_vec(&r[1]);
        let velrho: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&r[2]);
        let ident: Vec<[u32; 2]> = bytemuck::pod_collect_to_vec(&r[3]);
        let begin: Vec<u32> = bytemuck::pod_collect_to_vec(&r[4]);
        let mut p = Particles::default();
        let mut cells = Vec::with_capacity(n as usize);
        for i in 0..n as usize {
            let code = ident[i][1];
            let kind = match code & 0xff {
                0 => Kind::Fixed,
                1 => Kind::Moving,
                KIND_BUFFER => Kind::Buffer,
                KIND_OUT if !keep_out => continue,
                _ => Kind::Fluid,
            };
            let c = self.grid.coords(cell[i]);
            let o = posc[i];
            p.idp.push(ident[i][0]);
            p.kind.push(kind);
            p.mk.push((code >> 8) as u16);
            p.pos
                .push(self.grid.cell_origin(c) + Vec3::new(o[0], o[1], o[2]).as_dvec3());
            let v = velrho[i];
            p.vel.push(Vec3::new(v[0], v[1], v[2]));
            p.rho.push(v[3]);
            cells.push(cell[i]);
        }
        Ok((p, cells, begin))
    }
}

/// Bits of a u32 in an f32 lane (the gauge buffer's counts and cell indices).
fn bits(u: u32) -> f32 {
    f32::from_bits(u)
}

impl GpuSimulation {
    /// The mDBC ghost vectors by particle id as the device holds them now (turned with the
    /// flaps); empty with DBC.
    pub fn ghost_vectors(&self) -> Result<Vec<Vec3>, GpuError> {
        if !self.consts.mdbc {
            return Ok(Vec::new());
        }
        let r = self.read(None, &[(&self.b.ghost, 0, self.b.ghost.size())])?;
        let g: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&r[0]);
        Ok(g.iter().map(|v| Vec3::new(v[0], v[1], v[2])).collect())
    }

    /// The device state as host particles, with the particles marked for removal kept (as the
    /// CPU's gauges see them), and the cells of the last sort as a host `CellSort` over them.
    fn download_with_cells(&self) -> Result<(Particles, CellSort), GpuError> {
        let (p, cells, begin) = self.download(true)?;
        let sort = CellSort {
            order: (0..p.len() as u32).collect(),
            begin,
            cell: cells,
            slab: vec![0; p.len()],
            n_cells: self.grid.n_cells(),
            slabs: 1,
        };
        Ok((p, sort))
    }

    /// The gauges measured on the host from a download of the device state, by the CPU's
    /// `Probe`: the twin the device's gauge kernels are tested against.
    pub fn measure_on_host(&self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, GpuError> {
        let (p, sort) = self.download_with_cells()?;
        let mut inputs = KernelInputs::default();
        if gauges.iter().any(|g| matches!(g.kind, GaugeKind::Force { .. })) {
            inputs.fill(&self.grid, &sort, &p, &self.consts.eos);
        }
        Ok(measure_gauges(
            &self.consts,
            &self.grid,
            &sort,
            &p,
            &inputs,
            self.domain_min_z,
            gauges,
        ))
    }

    /// A point as (offset from its cell's corner, cell index bits), or u32::MAX outside the grid.
    fn gauge_point(&self, p: DVec3) -> ([f32; 4], Option<[u32; 3]>) {
        match self.grid.cell_of(p) {
            Some(c) => {
                let o = self.grid.offset_in(c, p);
                ([o.x, o.y, o.z, bits(self.grid.linear(c))], Some(c))
            }
            None => ([0.0, 0.0, 0.0, bits(u32::MAX)], None),
        }
    }

    /// Measures the gauges with the kernels of `gauges.wgsl`: the device sums over the particles
    /// near each gauge and only those sums come back (the CPU's `Probe` is the twin).
    fn measure_on_device(&mut self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, GpuError> {
        // Inputs: every sample point of SWL and velocity gauges, MaxZ lines, force mks.
        let mut points: Vec<DVec3> = Vec::new();
        let mut first_point = Vec::with_capacity(gauges.len());
        let mut swl_lines = Vec::new();
        let (mut maxz, mut force) = (Vec::new(), Vec::new());
        for g in gauges {
            first_point.push(points.len());
            match &g.kind {
                GaugeKind::Swl {
                    point0,
                    point2,
                    point_dp,
                    ..
                } => {
                    let line = swl_points(*point0, *point2, *point_dp);
                    points.extend(&line);
                    swl_lines.push(line);
                }
                GaugeKind::Velocity { point } => points.push(*point),
                GaugeKind::MaxZ { .. } => maxz.push(g),
                GaugeKind::Force { mk, .. } => force.push(*mk),
            }
        }
        let (np, nz, nf) = (points.len(), maxz.len(), force.len());
        let h = self.consts.h;
        let ad = if self.consts.three_d {
            21.0 / (16.0 * std::f64::consts::PI * h * h * h)
        } else {
            7.0 / (4.0 * std::f64::consts::PI * h * h)
        };
        let mut io: Vec<[f32; 4]> = vec![
            [bits(np as u32), bits(nz as u32), bits(nf as u32), 0.0],
            [ad as f32, (1.0 / h) as f32, 0.0, 0.0],
        ];
        io.extend(points.iter().map(|p| self.gauge_point(*p).0));
        let mut maxz_cells = Vec::with_capacity(nz);
        for g in &maxz {
            if let GaugeKind::MaxZ {
                point0,
                height,
                dist_limit,
            } = g.kind
            {
                let (pt, c) = self.gauge_point(point0);
                io.push(pt);
                io.push([dist_limit as f32, height as f32, 0.0, 0.0]);
                maxz_cells.push(c);
            }
        }
        io.extend(force.iter().map(|&mk| [bits(mk as u32), 0.0, 0.0, 0.0]));
        let out_at = io.len();
        io.resize(out_at + np + nz + nf, [0.0; 4]);
        let bytes: &[u8] = bytemuck::cast_slice(&io);
        match &self.gauge_io {
            Some((buf, _)) if buf.size() >= bytes.len() as u64 => self.gpu.queue.write_buffer(buf, 0, bytes),
            _ => {
                let buf = init(&self.gpu.device, "gauges", bytes);
                let bind = bind_in_order(&self.gpu.device, &self.k.gauge_layout, "gauges", [&buf]);
                self.gauge_io = Some((buf, bind));
            }
        }
        let (buf, bind) = self.gauge_io.as_ref().expect("made just above");
        let mut enc = self.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(0, &self.b.bind, &[]);
            pass.set_bind_group(1, bind, &[]);
            if np > 0 {
                pass.set_pipeline(&self.k.probe_points);
                pass.dispatch_workgroups((np as u32).div_ceil(64), 1, 1);
            }
            if nz > 0 {
                pass.set_pipeline(&self.k.probe_maxz);
                pass.dispatch_workgroups((nz as u32).div_ceil(64), 1, 1);
            }
            if nf > 0 {
                pass.set_pipeline(&self.k.probe_force);
                pass.dispatch_workgroups(nf as u32, 1, 1);
            }
        }
        self.gpu.queue.submit([enc.finish()]);
        let size = std::mem::size_of::<[f32; 4]>() as u64;
        let raw = self.read(None, &[(buf, out_at as u64 * size, (np + nz + nf) as u64 * size)])?;
        let out: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&raw[0]);
        let (at_points, rest) = out.split_at(np);
        let (at_maxz, at_force) = rest.split_at(nz);
        let (mut kz, mut kf, mut ks) = (0, 0, 0);
        let values = gauges
            .iter()
            .zip(&first_point)
            .map(|(g, &first)| match &g.kind {
                GaugeKind::Swl { mass_limit, .. } => {
                    let line = &swl_lines[ks];
                    ks += 1;
                    let masses: Vec<f64> = at_points[first..first + line.len()]
                        .iter()
                        .map(|o| o[0] as f64)
                        .collect();
                    GaugeValue::Swl(swl_from_masses(line, &masses, *mass_limit))
                }
                GaugeKind::Velocity { .. } => {
                    let o = at_points[first];
                    GaugeValue::Velocity(DVec3::new(o[1] as f64, o[2] as f64, o[3] as f64))
                }
                GaugeKind::MaxZ { .. } => {
                    let (o, c) = (at_maxz[kz], maxz_cells[kz]);
                    kz += 1;
                    let z = match c {
                        Some(c) if o[0] > 0.0 => self.grid.cell_origin(c).z + o[1] as f64,
                        _ => f64::NEG_INFINITY,
                    };
                    GaugeValue::MaxZ(z.max(self.domain_min_z))
                }
                GaugeKind::Force { .. } => {
                    let o = at_force[kf];
                    kf += 1;
                    GaugeValue::Force(Vec3::new(o[0], o[1], o[2]).as_dvec3() * self.consts.mass_bound)
                }
            })
            .collect();
        Ok(values)
    }

    fn device_error(&self, e: GpuError) -> NumericalError {
        NumericalError::Device {
            what: e.to_string(),
            time: self.time,
            step: self.steps,
        }
    }
}

/// The scene's damping zones for the device, relative to the grid origin (one empty entry when
/// there are none: a binding cannot be empty).
fn damping_table(scene: &Scene, grid: &CellGrid) -> Vec<Damping> {
    use surfzone_engine::damping::DampingShape;
    let o = grid.origin;
    let v4 = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    let mut table: Vec<Damping> = scene
        .damping
        .iter()
        .map(|z| {
            let mut g = Damping {
                redumax: z.redumax as f32,
                overlimit: z.overlimit as f32,
                factor: v4(z.factor, 0.0),
                ..Damping::default()
            };
            match &z.shape {
                DampingShape::Plane {
                    origin,
                    normal,
                    width,
                    domain,
                } => {
                    g.kind = 0;
                    g.a = v4(*origin - o, *width);
                    g.b = v4(*normal, if domain.is_some() { 1.0 } else { 0.0 });
                    if let Some(dm) = domain {
                        // Unbounded z limits stay infinite-like in f32.
                        let clamp = |z: f64| (z - o.z).clamp(-1e30, 1e30) as f32;
                        g.c = [clamp(dm.zmin), clamp(dm.zmax), 0.0, 0.0];
                        let q = dm.quad.map(|p| [(p.x - o.x) as f32, (p.y - o.y) as f32]);
                        g.quad = [
                            [q[0][0], q[0][1], q[1][0], q[1][1]],
                            [q[2][0], q[2][1], q[3][0], q[3][1]],
                        ];
                    }
                }
                DampingShape::Box { inner, outer, faces } => {
                    g.kind = 1;
                    g.faces = faces.iter().enumerate().map(|(k, on)| u32::from(*on) << k).sum();
                    g.a = v4(inner.0 - o, 0.0);
                    g.b = v4(inner.1 - o, 0.0);
                    g.c = v4(outer.0 - o, 0.0);
                    g.d = v4(outer.1 - o, 0.0);
                }
                DampingShape::Cylinder {
                    point,
                    axis,
                    rmin,
                    rmax,
                } => {
                    g.kind = 2;
                    g.a = v4(*point - o, 0.0);
                    g.b = v4(*axis, 0.0);
                    g.c = [*rmin as f32, *rmax as f32, 0.0, 0.0];
                }
            }
            g
        })
        .collect();
    if table.is_empty() {
        table.push(Damping::default());
    }
    table
}

/// The uniform block of a run: the interaction coefficients the CPU loops use
/// ([`Coefs`]), the grid, the time-step rule and the exclusion limits.
fn params_of(c: &SphConstants, rule: &TimeStepRule, scene: &Scene, n_cap: u32, n_chunks: u32, n_motion: u32) -> Params {
    let grid = scene.grid();
    let p = &scene.params;
    let k = Coefs::new(c, &grid);
    let (inv_h, ad, bwen) = match c.kernel {
        KernelKind::Wendland => {
            let [a, b, w] = Wendland::new(c.h, c.three_d).coefficients();
            (a, b, w)
        }
        KernelKind::CubicSpline => {
            let [a, b] = CubicSpline::new(c.h, c.three_d).coefficients();
            (a, b, 0.0)
        }
    };
    let hi = scene.domain_max - grid.origin;
    let [gx, gy, gz] = k.gravity;
    Params {
        n_cap,
        dims_x: grid.dims[0],
        dims_y: grid.dims[1],
        dims_z: grid.dims[2],
        n_cells: grid.n_cells() as u32,
        n_motion,
        verlet_steps: p.verlet_steps.max(1),
        n_chunks,
        cell: k.cell,
        h: k.h,
        eta2: k.eta2,
        four_h2: k.four_h2,
        mass_f: k.mass_f,
        mass_b: k.mass_b,
        c0: k.c0,
        visco: k.visco,
        visco_b: k.visco_b,
        ddt_coef: k.ddt,
        rho0: k.rho0,
        ddt_gz: k.ddt_gz,
        gravity: [gx, gy, gz, 0.0],
        inv_gamma: k.inv_gamma,
        eos_b: c.eos.b as f32,
        gamma: c.eos.gamma as f32,
        cfl: rule.cfl as f32,
        dt_min: rule.dt_min as f32,
        dt_fixed: rule.dt_fixed.unwrap_or(0.0) as f32,
        rhop_min: p.rhop_out_min as f32,
        rhop_max: p.rhop_out_max as f32,
        kernel_ad: ad,
        kernel_inv_h: inv_h,
        kernel_bwen: bwen,
        n_damping: scene.damping.len() as u32,
        dom_hi: [hi.x as f32, hi.y as f32, hi.z as f32, 0.0],
    }
}

impl Backend for GpuSimulation {
    fn backend_name(&self) -> &'static str {
        "gpu"
    }

    fn device_name(&self) -> String {
        self.adapter()
    }

    fn constants(&self) -> &SphConstants {
        &self.consts
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn advance(&mut self, until: f64) -> Result<u64, NumericalError> {
        if self.steps == 0 && !self.motions.is_empty() {
            self.place_bodies();
        }
        let start = self.steps;
        let awas = self.motions.iter().any(|b| b.awas.is_some());
        loop {
            let bound = self.dt_bound();
            // Steps that cannot pass `until` at the largest dt, at least one; one at a time
            // where AWAS corrects a paddle from each step's measurement.
            let room = ((until - self.time) / bound).floor();
            let n = if awas {
                self.update_awas()?;
                1
            } else if self.zones.is_some() {
                // The zones update their particles between steps.
                1
            } else if room.is_finite() && room > 1.0 {
                (room as u32).min(MAX_BATCH)
            } else {
                1
            };
            self.zones_before_step()?;
            self.batch(n)?;
            self.zones_after_step()?;
            if self.time >= until {
                return Ok(self.steps - start);
            }
        }
    }

    fn particles(&mut self) -> Result<&Particles, NumericalError> {
        if self.host.is_none() {
            let (p, _, _) = self.download(false).map_err(|e| self.device_error(e))?;
            self.host = Some(p);
        }
        Ok(self.host.as_ref().expect("downloaded just above"))
    }

    fn measure(&mut self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, NumericalError> {
        self.measure_on_device(gauges).map_err(|e| self.device_error(e))
    }

    fn excluded(&self) -> &[ExcludedParticle] {
        &self.excluded
    }

    fn bodies(&self) -> &[BodyTrack] {
        &self.motions
    }

    fn dt_raised_count(&self) -> u64 {
        self.state.raised as u64
    }

    fn fluid_mass(&self) -> f64 {
        // The zones' counts: buffer particles that became fluid, and fluid that became buffer
        // or was removed.
        let (into, out) = self
            .zone_stats()
            .iter()
            .fold((0, 0), |a, z| (a.0 + z.to_fluid, a.1 + z.from_fluid));
        let n = self.n_fluid_initial as i64 - self.excluded.len() as i64 + into as i64 - out as i64;
        n as f64 * self.consts.mass_fluid
    }

    fn zone_stats(&self) -> Vec<surfzone_engine::inout::ZoneStats> {
        self.zones.as_ref().map_or_else(Vec::new, |z| z.set.stats.clone())
    }

    fn zones(&self) -> Option<&surfzone_engine::inout::ZoneSet> {
        self.zones.as_ref().map(|z| &z.set)
    }

    fn push_coupled(&mut self, k: usize, samples: Vec<surfzone_engine::inout::CoupledSample>) -> Result<(), String> {
        match &mut self.zones {
            Some(z) => z.set.push_coupled(k, samples),
            None => Err("the scene has no open boundary zones".into()),
        }
    }

    fn zone_feedback(&mut self, k: usize, xi: &[f64]) -> Result<Vec<[f64; 3]>, NumericalError> {
        if self.zones.is_none() {
            return Ok(Vec::new());
        }
        // The probe on a download of the device state, as the CPU's on its own (the cells of
        // the last sort, the particles where the step left them).
        let (p, sort) = self.download_with_cells().map_err(|e| self.device_error(e))?;
        let probe = surfzone_engine::gauges::measure::Probe {
            particles: &p,
            grid: &self.grid,
            sort: &sort,
            h: self.consts.h,
            mass_fluid: self.consts.mass_fluid,
            three_d: self.consts.three_d,
            domain_min_z: self.domain_min_z,
        };
        let z = self.zones.as_ref().expect("checked above");
        Ok(z.set.feedback(k, xi, &probe))
    }

    fn kernel_times(&mut self, steps: u32) -> Result<Vec<(String, Duration)>, NumericalError> {
        if !self.gpu.timestamps {
            return Ok(Vec::new());
        }
        let steps = if self.motions.is_empty() && self.zones.is_none() {
            steps.clamp(1, MAX_BATCH)
        } else {
            1
        };
        let count = 2 * STAGES_PER_STEP * steps;
        let mut prof = Profiler {
            set: self.gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("stage timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolve: self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("stage timestamps"),
                size: 8 * count as u64,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            period_ns: self.gpu.queue.get_timestamp_period() as f64,
            times: [Duration::ZERO; 4],
        };
        self.zones_before_step()?;
        self.batch_timed(steps, Some(&mut prof))?;
        self.zones_after_step()?;
        Ok(STAGES
            .iter()
            .map(|(stage, name)| (name.to_string(), prof.times[*stage as usize]))
            .collect())
    }

    fn phase_times(&self) -> Vec<(String, Duration)> {
        vec![
            (
                "device_and_submit".into(),
                self.loop_time.saturating_sub(self.readback_time),
            ),
            ("wait_and_readback".into(), self.readback_time),
            ("zones".into(), self.zones.as_ref().map_or(Duration::ZERO, |z| z.time)),
        ]
    }
}
