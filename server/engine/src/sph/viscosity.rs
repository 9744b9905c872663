//! The viscosity models (`Viscotreatment`), as the pair loops of `sph::interaction` apply them.
//!
//! Artificial (Monaghan 1992, DualSPHysics's form): for approaching pairs (v_ab·r_ab < 0)
//!   Π_ab = −α c0 h (v_ab·r_ab) / (ρ̄_ab (r² + η²)),  η² = 0.01 h²,
//! and 0 otherwise; in 2D its effective kinematic viscosity is ν = α h c0 / 16 (the switch halves
//! Monaghan's α h c0 / 8; derivation in `docs/physics.md`).
//! Laminar (Lo & Shao 2002): m_b 4ν (r_ab·∇_a W_ab) / ((ρ_a + ρ_b)(r² + η²)) v_ab, ν = `Visco`.
//! Walls take `ViscoBoundFactor` × the fluid's coefficient.

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViscoKind {
    /// Monaghan (1992) artificial viscosity, coefficient α = `Visco`.
    Artificial,
    /// Laminar viscosity (Lo & Shao 2002), kinematic viscosity ν = `Visco`.
    Laminar,
}
