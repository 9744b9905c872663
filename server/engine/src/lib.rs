//! surfzone-engine: weakly compressible SPH of DualSPHysics class, in 2D and 3D.
//!
//! Pure physics: it reads scene text it is handed and advances particle arrays. No async
//! runtime, GPU or network here; files, clocks for users and transports live in the daemon.

pub mod backend;
pub mod error;
pub mod gauges;
pub mod linalg;
pub mod motion;
pub mod nsearch;
pub mod particles;
pub mod scene;
pub mod setup;
pub mod simulation;
pub mod sph;
pub mod wavemakers;
pub mod waves;
pub mod zones;

pub use backend::Backend;
pub use error::{NumericalError, SceneError};
pub use scene::{BackendRequest, Scene};
pub use simulation::Simulation;
