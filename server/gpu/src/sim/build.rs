//! Setting a run up on the device: the scene unpacked once (`surfzone_engine::setup`), the
//! particle arrays uploaded, the pipelines built.

use super::*;

/// Where a run's device comes from.
enum Source<'a> {
    /// An adapter to open (see [`context::open`]).
    Adapter(Option<&'a str>),
    /// A device and queue the caller keeps.
    Shared(&'a wgpu::Device, &'a wgpu::Queue),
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
        GpuSimulation::build(scene, Source::Adapter(adapter), room)
    }

    /// Uploads a scene to a device and queue the caller opened and keeps (tests and the server
    /// can share one device between runs); its limits are checked as an adapter's.
    pub fn with_device(
        scene: &Scene,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        room: Option<u32>,
    ) -> Result<GpuSimulation, GpuError> {
        GpuSimulation::build(scene, Source::Shared(device, queue), room)
    }

    fn build(scene: &Scene, source: Source, room: Option<u32>) -> Result<GpuSimulation, GpuError> {
        let p = &scene.params;
        if !scene.ml_pistons.is_empty() {
            return Err(GpuError::Limit(format!(
                "{}: the scene has {} multi-layer piston(s) (<special><mlayerpistons>); the GPU backend does not \
                 run them yet: use --backend cpu",
                scene.file,
                scene.ml_pistons.len()
            )));
        }
        let RunSetup {
            consts,
            rule,
            grid,
            motions,
            zones: zone_set,
        } = RunSetup::of_scene(scene).map_err(GpuError::Device)?;
        let parts = &scene.particles;
        let n = parts.len();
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
        // The largest binding: a particle array (`pre` and `acered`, 32 bytes a particle), the bins, or with zones the exclusion records
        // and the zones' records, which hold every particle the arrays can.
        let mut largest = (n_cap as u64 * 32).max(n_bins as u64 * 4);
        if zone_set.is_some() {
            largest = largest.max(n_cap as u64 * std::mem::size_of::<Excluded>() as u64);
        }
        let needed = storage_buffers_needed()?;
        let gpu = match source {
            Source::Adapter(adapter) => context::open(adapter, largest, needed)?,
            Source::Shared(device, queue) => context::shared(device, queue, largest, needed)?,
        };
        let k = Kernels::new(&gpu.device, &consts, p, n_cap)?;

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
        // Two entries a particle each (`common.wgsl`); 13 and 15 are placeholders the kernels
        // no longer declare, kept so that the table's index is the binding.
        let pre = storage(d, "pre", n64 * 32);
        let acered = storage(d, "acered", n64 * 32);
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
            (pre, 32),
            (storage(d, "unused 13", 16), 0),
            (acered, 32),
            (storage(d, "unused 15", 16), 0),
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
        let groups = bind_pipes(d, &k, &bound);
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
            groups,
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
            relax: None,
            last_dt: 0.0,
        };
        sim.relax = relax::DeviceRelax::new(scene, sim.grid.origin, &sim.gpu.device, &sim.k.relax_layout)?;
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
            sim.encode_sort(&mut pass);
        }
        sim.gpu.queue.submit([enc.finish()]);
        sim.read_state(0, false)?;
        Ok(sim)
    }
}
