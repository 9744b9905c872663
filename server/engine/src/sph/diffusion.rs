//! The density diffusion terms (`DensityDT`), added to the continuity equation by the pair
//! loops of `sph::interaction`.
//!
//! Molteni & Colagrossi (2009): D_a = 2 δ h c0 Σ_b (ρ_a − ρ_b) (r_ab·∇_a W_ab)/(r² + η²) m_b/ρ_b;
//! Fourtakas et al. (2019): the same with the hydrostatic part of ρ_a − ρ_b removed.
//! Summed over fluid neighbours only, and left out for a particle with a wall within 2h where
//! `SphConstants::ddt_off_near_walls` says so (DualSPHysics's rule; `docs/physics.md`).

/// Density diffusion term (`DensityDT`; v4 `DeltaSPH`).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum DensityDiffusion {
    None,
    /// Molteni & Colagrossi (2009), over fluid pairs; left out next to DBC walls.
    Molteni,
    /// Fourtakas et al. (2019), over fluid pairs; left out next to DBC walls.
    Fourtakas,
    /// Fourtakas et al. (2019), over fluid pairs, kept next to walls (DualSPHysics's
    /// `DensityDT` 3, "DDT2Full"). Which fluid particles count as next to a wall:
    /// `SphConstants::ddt_off_near_walls`.
    FourtakasFull,
}
