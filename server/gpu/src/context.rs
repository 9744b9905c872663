//! Finding an adapter and opening a device, with errors that say what is missing.

use std::fmt;

/// Why the GPU backend cannot run.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuError {
    /// No adapter at all, or none matching `--adapter`.
    NoAdapter(String),
    /// The adapter lacks a limit the run needs.
    Limit(String),
    /// The device refused something (shader, pipeline, buffer).
    Device(String),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoAdapter(s) | GpuError::Limit(s) | GpuError::Device(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for GpuError {}

/// An opened device and what it is.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// Whether the device writes timestamps around compute passes (per-kernel timing).
    pub timestamps: bool,
}

impl Gpu {
    /// "name (backend, driver info)".
    pub fn describe(&self) -> String {
        let i = &self.info;
        format!("{} ({:?}, {} {})", i.name, i.backend, i.driver, i.driver_info)
            .trim_end()
            .to_string()
    }
}

fn instance() -> wgpu::Instance {
    // WGPU_BACKEND (e.g. "vulkan") narrows the backends, so that a missing Vulkan driver is an
    // error instead of a silent fall-back to GL.
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// The adapters this machine offers, as "index: name (backend, type)".
pub fn list_adapters() -> Vec<String> {
    let inst = instance();
    pollster::block_on(inst.enumerate_adapters(wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all())))
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let i = a.get_info();
            format!("{k}: {} ({:?}, {:?})", i.name, i.backend, i.device_type)
        })
        .collect()
}

/// Opens the adapter named by `which` (an index into [`list_adapters`], or a case-insensitive
/// part of its name), or the default high-performance one. `needs` are the storage-buffer
/// bytes the largest binding needs and the number of storage buffers per stage.
pub fn open(which: Option<&str>, largest_binding: u64, storage_buffers: u32) -> Result<Gpu, GpuError> {
    let inst = instance();
    let adapters =
        pollster::block_on(inst.enumerate_adapters(wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all())));
    let adapter = match which {
        Some(w) => {
            let pick = match w.parse::<usize>() {
                Ok(k) => adapters.into_iter().nth(k),
                Err(_) => {
                    let w = w.to_lowercase();
                    adapters
                        .into_iter()
                        .find(|a| a.get_info().name.to_lowercase().contains(&w))
                }
            };
            pick.ok_or_else(|| {
                GpuError::NoAdapter(format!(
                    "no GPU adapter matches --adapter {w:?}; adapters here: [{}]",
                    list_adapters().join("; ")
                ))
            })?
        }
        None => pollster::block_on(inst.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| {
            GpuError::NoAdapter(format!(
                "no GPU adapter found ({e}); on Linux without a GPU, install Mesa's lavapipe \
                 (Debian: mesa-vulkan-drivers), or run with --backend cpu"
            ))
        })?,
    };
    let info = adapter.get_info();
    let have = adapter.limits();
    check_limits(&info.name, &have, largest_binding, storage_buffers)?;
    // Timestamp queries only where the adapter has them: they time kernels, nothing needs them.
    let optional = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("surfzone"),
        required_features: optional,
        required_limits: have.clone(),
        ..Default::default()
    }))
    .map_err(|e| GpuError::Device(format!("adapter {} refused a device: {e}", info.name)))?;
    Ok(Gpu {
        device,
        queue,
        info,
        limits: have,
        timestamps: optional.contains(wgpu::Features::TIMESTAMP_QUERY),
    })
}

/// Whether limits `have` (of adapter `name`) allow a binding of `largest_binding` bytes and
/// `storage_buffers` storage buffers per shader stage.
fn check_limits(name: &str, have: &wgpu::Limits, largest_binding: u64, storage_buffers: u32) -> Result<(), GpuError> {
    if have.max_storage_buffers_per_shader_stage < storage_buffers {
        return Err(GpuError::Limit(format!(
            "adapter {} allows {} storage buffers per shader stage (max_storage_buffers_per_shader_stage); \
             surfzone's kernels need {storage_buffers}",
            name, have.max_storage_buffers_per_shader_stage
        )));
    }
    let per_binding = have.max_storage_buffer_binding_size.min(have.max_buffer_size);
    if largest_binding > per_binding {
        return Err(GpuError::Limit(format!(
            "this scene needs a {:.1} MiB storage buffer (32 bytes per particle) but adapter {} allows \
             {:.1} MiB per binding (max_storage_buffer_binding_size): scenes up to about {} particles fit",
            largest_binding as f64 / 1048576.0,
            name,
            per_binding as f64 / 1048576.0,
            per_binding / 32
        )));
    }
    Ok(())
}

/// A device and queue someone else opened (a test's, the server's), checked against what the run
/// needs as [`open`] checks an adapter's.
pub fn shared(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    largest_binding: u64,
    storage_buffers: u32,
) -> Result<Gpu, GpuError> {
    let info = device.adapter_info();
    let limits = device.limits();
    check_limits(&info.name, &limits, largest_binding, storage_buffers)?;
    Ok(Gpu {
        device: device.clone(),
        queue: queue.clone(),
        info,
        limits,
        timestamps: device.features().contains(wgpu::Features::TIMESTAMP_QUERY),
    })
}
