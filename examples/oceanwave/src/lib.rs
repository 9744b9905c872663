//! surfzone-oceanwave: an OceanWave3D-like stub wave model that couples to a surfzone server
//! through the client SDK. Linear potential flow in the x–z plane (Zakharov form, spectral,
//! exact per-mode time integration, `model`), OceanWave3D-style relaxation zones for generation
//! and absorption (`relax`), a flume with gauges and the two-way assimilation of SPH's feedback
//! over the SPH footprint (`flume`), and the coupling loop (`coupler`).

pub mod coupler;
pub mod flume;
pub mod model;
pub mod relax;
