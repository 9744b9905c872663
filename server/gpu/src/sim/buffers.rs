//! The device's buffers: the particle arrays and their sorted twins, how they are created,
//! bound in the kernels' order, and grown when the zones need room.

use super::*;

pub(super) struct Buffers {
    /// Every buffer of bind group 0 in binding order, each with its bytes per particle (0:
    /// not sized by the particle count), so that [`GpuSimulation::grow`] can enlarge the
    /// particle arrays. The named fields below are buffers it never replaces; the particle
    /// arrays the host reads are reached by their binding ([`Buffers::posc`] and the rest).
    pub(super) bound: Vec<(wgpu::Buffer, u64)>,
    pub(super) params: wgpu::Buffer,
    pub(super) state: wgpu::Buffer,
    pub(super) counts: wgpu::Buffer,
    pub(super) begin: wgpu::Buffer,
    pub(super) records: wgpu::Buffer,
    pub(super) motion: wgpu::Buffer,
    /// mDBC ghost vectors by particle id (one zero entry with DBC).
    pub(super) ghost: wgpu::Buffer,
    /// Read-back of the state and a batch's records, reused every batch.
    pub(super) staging: wgpu::Buffer,
    /// Each pipeline's group 0, of the buffers it uses (`Kernels::pipes`, by id).
    pub(super) groups: Vec<wgpu::BindGroup>,
}

impl Buffers {
    pub(super) fn binding(&self, i: usize) -> &wgpu::Buffer {
        &self.bound[i].0
    }
    pub(super) fn posc(&self) -> &wgpu::Buffer {
        self.binding(2)
    }
    pub(super) fn cell(&self) -> &wgpu::Buffer {
        self.binding(3)
    }
    pub(super) fn velrho(&self) -> &wgpu::Buffer {
        self.binding(4)
    }
    pub(super) fn ident(&self) -> &wgpu::Buffer {
        self.binding(5)
    }
    pub(super) fn keys(&self) -> &wgpu::Buffer {
        self.binding(16)
    }
    pub(super) fn excluded(&self) -> &wgpu::Buffer {
        self.binding(24)
    }
}

pub(super) fn storage(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

pub(super) fn init(device: &wgpu::Device, label: &str, data: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: data,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    })
}

pub(super) fn readback_buffer(device: &wgpu::Device, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: bytes.max(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A bind group of `bufs`, bound whole in order from binding 0.
pub(super) fn bind_in_order<'a>(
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

/// Each pipeline's group 0: of `bound` (every buffer in binding order), the bindings it uses.
pub(super) fn bind_pipes(device: &wgpu::Device, k: &Kernels, bound: &[(wgpu::Buffer, u64)]) -> Vec<wgpu::BindGroup> {
    k.pipes()
        .iter()
        .map(|p| {
            let entries: Vec<wgpu::BindGroupEntry> = p
                .bindings
                .iter()
                .map(|&i| wgpu::BindGroupEntry {
                    binding: i,
                    resource: bound[i as usize].0.as_entire_binding(),
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(p.name),
                layout: &p.layout,
                entries: &entries,
            })
        })
        .collect()
}

pub(super) fn groups(n: u32, per: u32) -> (u32, u32) {
    let g = n.div_ceil(per).max(1);
    if g <= 65535 { (g, 1) } else { (65535, g.div_ceil(65535)) }
}

impl GpuSimulation {
    /// Enlarges the particle arrays to hold at least `need` particles, for open boundary zones
    /// that bring in more fluid than they let out. Each array sized by the particle count is
    /// replaced by one of twice its capacity, or of `need` and 1024 more where that is larger,
    /// with its contents copied over on the device, and the bind groups are made again. The
    /// kernels stay as they are: each runs over the particles in the arrays, not over their
    /// capacity, and the time step's reduction strides over however many there are, so a run
    /// that grows gives the same results as one that had the room from the start.
    pub(super) fn grow(&mut self, need: u64) -> Result<(), GpuError> {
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
                "the open boundary zones need room for {need} particles, and adapter {} holds at most \
                 {most} in an array ({:.1} MiB per binding); the box takes in far more fluid than it \
                 lets out: run it with --backend cpu",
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
        self.b.groups = bind_pipes(d, &self.k, &self.b.bound);
        if let Some(z) = &mut self.zones {
            z.resize(d, &self.k.zone_layout, cap as u32);
        }
        tracing::info!(from = self.n_cap, to = cap, "the GPU's particle arrays grew");
        self.n_cap = cap as u32;
        Ok(())
    }
}
