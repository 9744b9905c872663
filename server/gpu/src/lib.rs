//! surfzone-gpu: the wgpu compute backend. The engine's physics in WGSL kernels
//! (`src/shaders/`), driven by [`GpuSimulation`], which implements the engine's
//! [`Backend`](surfzone_engine::Backend) trait. Runs on any Vulkan, Metal or DX12 adapter, and
//! on machines without a GPU through Mesa's lavapipe; f32 only, no float atomics.

pub mod context;
pub mod kernels;
pub mod layout;
pub mod sim;

pub use context::{GpuError, list_adapters};
pub use sim::GpuSimulation;
