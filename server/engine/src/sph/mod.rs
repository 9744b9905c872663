//! The weakly compressible SPH model: kernels, equation of state, the interaction loops
//! (momentum, continuity, viscosity, density diffusion), the time step and the integrators.

pub mod constants;
pub mod diffusion;
pub mod eos;
pub mod integrator;
pub mod interaction;
pub mod kernel;
pub mod mdbc;
pub mod shifting;
pub mod timestep;
pub mod viscosity;

pub use constants::SphConstants;
