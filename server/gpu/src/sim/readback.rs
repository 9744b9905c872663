//! What comes back from the device: the batch's state and exclusions, the particles for
//! outputs, the ghost vectors, and the sort's intermediate arrays for the tests.

use super::*;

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

impl GpuSimulation {
    /// Copies regions (buffer, byte offset, bytes) from the device in one submission and one
    /// wait, through `staging` where given (it must hold them all), else a buffer made for it.
    pub(super) fn read(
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
    pub(super) fn read_state(&mut self, steps: u32, zones: bool) -> Result<Vec<[u32; 2]>, GpuError> {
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

    /// The device state as host particles, in the device's sorted order. `keep_out`: keep the
    /// particles marked for removal at the next sort (as fluid), as the CPU backend's gauges see
    /// them; else drop them. Also returns the cells of the last sort and the bin starts.
    pub(super) fn download(&self, keep_out: bool) -> Result<(Particles, Vec<u32>, Vec<u32>), GpuError> {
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
pub(super) fn bits(u: u32) -> f32 {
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
    pub(super) fn download_with_cells(&self) -> Result<(Particles, CellSort), GpuError> {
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

    pub(super) fn device_error(&self, e: GpuError) -> NumericalError {
        NumericalError::Device {
            what: e.to_string(),
            time: self.time,
            step: self.steps,
        }
    }
}
