//! Tait's equation of state (Monaghan 1994; Batchelor 1967), as DualSPHysics uses it:
//! P = B ((ρ/ρ0)^γ − 1), B = c0² ρ0 / γ.

/// The equation of state and the hydrostatic profile it implies.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Tait {
    pub rho0: f64,
    pub gamma: f64,
    pub b: f64,
}

impl Tait {
    pub fn new(rho0: f64, c0: f64, gamma: f64) -> Self {
        Tait {
            rho0,
            gamma,
            b: c0 * c0 * rho0 / gamma,
        }
    }

    /// Pressure, in the f32 the interaction loops use. γ = 7 takes the fast path of `powi`.
    #[inline(always)]
    pub fn pressure(&self, rho: f32) -> f32 {
        let x = rho / self.rho0 as f32;
        let xg = if self.gamma == 7.0 {
            x.powi(7)
        } else {
            x.powf(self.gamma as f32)
        };
        self.b as f32 * (xg - 1.0)
    }

    /// The density with Tait pressure `p`: ρ = ρ0 (1 + P/B)^(1/γ).
    pub fn density_for_pressure(&self, p: f64) -> f64 {
        self.rho0 * (1.0 + p / self.b).powf(1.0 / self.gamma)
    }

    /// Density whose Tait pressure equals ρ0·g·depth: ρ = ρ0 (1 + ρ0 g depth / B)^(1/γ).
    pub fn hydrostatic_density(&self, g: f64, depth: f64) -> f64 {
        self.density_for_pressure(self.rho0 * g * depth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydrostatic_density_inverts_pressure() {
        let t = Tait::new(1000.0, 44.3, 7.0);
        let rho = t.hydrostatic_density(9.81, 0.5);
        let p = t.pressure(rho as f32) as f64;
        assert!((p - 1000.0 * 9.81 * 0.5).abs() < 0.5, "p = {p}");
        assert_eq!(t.pressure(1000.0), 0.0);
    }
}
