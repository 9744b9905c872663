//! The constants of a run, derived once from the scene as DualSPHysics derives them.

use super::eos::Tait;
use crate::sph::diffusion::DensityDiffusion;
use crate::sph::kernel::KernelKind;
use crate::sph::mdbc::SlipMode;
use crate::sph::viscosity::ViscoKind;
use glam::DVec3;

/// Everything the interaction loops and integrators need to know about the physics.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SphConstants {
    pub three_d: bool,
    pub dp: f64,
    /// Smoothing length; the kernel support is 2h and the cells are 2h.
    pub h: f64,
    /// Speed of sound c0 (constant, as in DualSPHysics's artificial viscosity and time step).
    pub c0: f64,
    pub eos: Tait,
    pub gravity: DVec3,
    pub cfl: f64,
    pub mass_fluid: f64,
    pub mass_bound: f64,
    /// η² = (0.1 h)², keeps 1/(r² + η²) finite.
    pub eta2: f64,
    pub kernel: KernelKind,
    pub visco_kind: ViscoKind,
    pub visco: f64,
    pub visco_bound_factor: f64,
    pub density_dt: DensityDiffusion,
    pub delta: f64,
    /// mDBC (`Boundary` 2): boundary density from ghost nodes (`sph::mdbc`) instead of
    /// continuity.
    pub mdbc: bool,
    /// mDBC with DualSPHysics's mDBC2 density rule (`SlipMode` 2 or 3, `sph::mdbc`).
    pub mdbc2: bool,
    /// mDBC2's no-penetration correction (`NoPenetration`, `sph::mdbc::no_penetration`).
    pub no_penetration: bool,
    /// mDBC's rule (`SlipMode`): with mDBC2 (2 no-slip, 3 free slip) it also picks the velocity
    /// the walls lend to the fluid–wall viscosity (`sph::mdbc`).
    pub slip_mode: SlipMode,
}

impl SphConstants {
    /// Whether the walls lend the fluid–wall viscosity a velocity of their own
    /// (`sph::mdbc::wall_viscous_velocity`): mDBC2 walls with wall viscosity (a non-zero
    /// `ViscoBoundFactor`). Without wall viscosity they lend nothing, and the time step's viscous term sees the
    /// walls' own velocity (DualSPHysics takes the lent one there too); so mDBC2 walls without
    /// viscosity, the wave flumes', run as they did before the lent velocity was built.
    pub fn walls_lend_velocity(&self) -> bool {
        self.mdbc2 && self.visco_bound_factor != 0.0
    }

    /// Whether the density diffusion is left out for every fluid particle with a wall particle
    /// within its support (`sph::interaction`): with Molteni's (`DensityDT` 1) or Fourtakas's
    /// (2) term on DBC walls, as DualSPHysics does; never for `DensityDT` 3, and never on mDBC
    /// walls, where DualSPHysics 5.4 cuts Fourtakas's term too but surfzone keeps it: without
    /// it next to the walls the 10-layer 3D still tank on mDBC walls (`surfzone validate
    /// hydrostatic3d`) did not settle (7.4e-2 sqrt(gd) at 35 sqrt(d/g) against 6.0e-4 with it),
    /// while the DBC leak it prevents has no mDBC twin (an mDBC wall's density comes from the
    /// fluid in front of it, not from a hold at ρ0).
    pub fn ddt_off_near_walls(&self) -> bool {
        match self.density_dt {
            DensityDiffusion::Molteni | DensityDiffusion::Fourtakas => !self.mdbc,
            DensityDiffusion::None | DensityDiffusion::FourtakasFull => false,
        }
    }

    pub fn rho0(&self) -> f64 {
        self.eos.rho0
    }
}
