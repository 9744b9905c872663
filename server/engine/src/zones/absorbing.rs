//! surfzone's absorbing correction of a zone's normal velocity (`<absorbing>`).

/// surfzone's absorbing correction (`<absorbing>` in a zone): u_n ← u_n − (η_SPH − η_T)·G, the
/// buffer moving as a piston that absorbs the waves reaching it. G is sqrt(g/d) in shallow water
/// (the form, the default) and ω/F(kd) for a design period T, F Biesel's piston transfer
/// function (H/S; [`Absorbing::rate`]).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Absorbing {
    /// Still water level z, from which η is measured.
    pub swl: f64,
    /// Water depth d.
    pub depth: f64,
    /// Distance of the gauge inside the fluid from the plane (default 5 dp).
    pub gauge_dist: f64,
    /// The design period whose celerity sets c/d; None: shallow water, c = sqrt(g d).
    pub period: Option<f64>,
}

impl Absorbing {
    /// d/(d + η) under a surface at `zsurf` (d where there is none): the correction is a
    /// volume flux, c·(η − η_target) per unit width, spread over the water column above the
    /// particle, d + η deep. Spread over d alone (the linear form, u = (η − η_target)·c/d) an
    /// outgoing wave carries a mean outflow c·⟨η²⟩/d = c·H²/(8d), and the level falls until
    /// ⟨η⟩ = −H²/(8d) (1.5 mm under `inout_waves`'s wave) to stop it; with the flux form
    /// the outflow is c·⟨η − η_target⟩ and the level holds.
    pub fn flux_factor(&self, zsurf: Option<f64>) -> f64 {
        let column = zsurf.map_or(self.depth, |z| z - (self.swl - self.depth));
        self.depth / column.max(0.5 * self.depth)
    }

    /// G (1/s): the normal velocity correction per metre of elevation error. The buffer moves
    /// as one piston over the depth, and a piston moving at U radiates a wave of amplitude
    /// F(kd)·U/ω (Biesel; F = H/S, [`crate::waves::RegularWave::height_to_stroke`]), so the
    /// piston that cancels a wave of elevation η at it moves at U = ω η/F(kd). Without a design
    /// period, shallow water: F → kd and G = sqrt(g/d).
    ///
    /// History and measurements: `docs/validation/open_boundaries.md` (`rate`).
    pub fn rate(&self, g: f64) -> f64 {
        match self.period {
            None => (g / self.depth).sqrt(),
            Some(t) => {
                let wave = crate::waves::RegularWave::new(self.depth, t, 0.0, g);
                std::f64::consts::TAU / t / wave.height_to_stroke(crate::waves::Paddle::Piston)
            }
        }
    }

    /// The celerity (m/s) of the waves the zone absorbs, which sets the delays between its
    /// gauge, its plane and its buffer: ω/k at the design period, sqrt(g d) without one.
    pub fn celerity(&self, g: f64) -> f64 {
        match self.period {
            None => (g * self.depth).sqrt(),
            Some(t) => std::f64::consts::TAU / t / crate::waves::wavenumber(t, self.depth, g),
        }
    }
}
