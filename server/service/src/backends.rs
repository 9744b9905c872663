//! Choosing and opening a compute backend for a run (`--backend cpu|gpu`, `--adapter`).

use crate::error::CliError;
use surfzone_engine::{Backend, Scene, Simulation};
use surfzone_gpu::{GpuError, GpuSimulation};

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// The reference backend: rayon threads on the CPU.
    Cpu,
    /// The wgpu compute backend (any Vulkan, Metal or DX12 adapter; lavapipe without a GPU).
    Gpu,
}

impl BackendChoice {
    pub fn as_str(self) -> &'static str {
        match self {
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
        }
    }
}

/// The backend and adapter a run uses: `backend` and `adapter` (the command line's), else the
/// scene's `<execution><surfzone><backend>`, else the CPU. A backend other than the scene's
/// drops the scene's adapter.
pub fn backend_for(
    scene: &Scene,
    backend: Option<BackendChoice>,
    adapter: Option<String>,
) -> (BackendChoice, Option<String>) {
    let asked = scene.backend.as_ref();
    let from_scene = match asked.map(|b| b.name.as_str()) {
        Some("gpu") => Some(BackendChoice::Gpu),
        Some(_) => Some(BackendChoice::Cpu),
        None => None,
    };
    let choice = backend.or(from_scene).unwrap_or(BackendChoice::Cpu);
    let scene_adapter = asked
        .filter(|_| from_scene == Some(choice))
        .and_then(|b| b.adapter.clone());
    (choice, adapter.or(scene_adapter))
}

/// Opens `scene` on the chosen backend. A missing adapter or an exceeded device limit is an
/// error naming what is missing.
pub fn open_backend(scene: &Scene, choice: BackendChoice, adapter: Option<&str>) -> Result<Box<dyn Backend>, CliError> {
    match choice {
        BackendChoice::Cpu => {
            if adapter.is_some() {
                return Err(CliError::BadInput("--adapter applies to --backend gpu only".into()));
            }
            let sim = Simulation::new(scene).map_err(|e| CliError::BadInput(format!("{}: {e}", scene.file)))?;
            Ok(Box::new(sim))
        }
        BackendChoice::Gpu => match GpuSimulation::new(scene, adapter) {
            Ok(sim) => Ok(Box::new(sim)),
            Err(e @ GpuError::NoAdapter(_)) | Err(e @ GpuError::Limit(_)) => {
                Err(CliError::BadInput(format!("--backend gpu: {e}")))
            }
            Err(e) => Err(CliError::Other(format!("--backend gpu: {e}"))),
        },
    }
}
