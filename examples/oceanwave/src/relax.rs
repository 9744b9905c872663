//! Relaxation zones, OceanWave3D's way (Engsig-Karup et al. 2009; Jacobsen et al. 2012):
//! inside a zone, after each step, q ← q + s(ξ) (q_target − q) for q = η, φ̃, with
//! s(ξ) = (exp(ξ^3.5) − 1)/(e − 1) rising from 0 at the zone's inner edge (ξ = 0, toward the
//! free domain) to 1 at its outer end (ξ = 1).
//!
//! A generation zone relaxes toward the incident wave, so it also absorbs what comes back; an
//! absorption zone relaxes toward still water.

use crate::model::Model;

/// A zone from `inner` to `outer` (either may be the larger x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zone {
    pub inner: f64,
    pub outer: f64,
}

impl Zone {
    /// The relaxation strength at x: 0 outside or at the inner edge, 1 at the outer end.
    pub fn strength(&self, x: f64) -> f64 {
        let xi = (x - self.inner) / (self.outer - self.inner);
        if !(0.0..=1.0).contains(&xi) {
            return 0.0;
        }
        ((xi.powf(3.5)).exp() - 1.0) / (std::f64::consts::E - 1.0)
    }

    /// Relaxes the model toward `target(x) = (η, φ̃)` inside the zone, with strengths scaled by
    /// `scale` (1: the full weight).
    pub fn relax(&self, m: &mut Model, scale: f64, target: impl Fn(f64) -> (f64, f64)) {
        for j in 0..m.n() {
            let x = m.x(j);
            let s = scale * self.strength(x);
            if s > 0.0 {
                let (e, p) = target(x);
                m.eta[j] += s * (e - m.eta[j]);
                m.phi[j] += s * (p - m.phi[j]);
            }
        }
    }
}

/// One linear component of the incident sea: η = a cos(kx − ωt − φ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    pub amplitude: f64,
    pub k: f64,
    pub omega: f64,
    pub phase: f64,
}

/// The incident sea travelling toward +x, a sum of linear components (one for a regular Airy
/// wave, many for an irregular sea), ramped in over `ramp` seconds (R = ½(1 − cos(π t/ramp))):
/// η = R Σ a cos(kx − ωt − φ), φ̃ = R Σ (g a/ω) sin(kx − ωt − φ).
#[derive(Debug, Clone, PartialEq)]
pub struct Incident {
    pub components: Vec<Component>,
    pub g: f64,
    pub ramp: f64,
}

impl Incident {
    /// A regular Airy wave of height `height` and period `period`.
    pub fn new(height: f64, period: f64, depth: f64, g: f64, ramp: f64) -> Incident {
        Incident {
            components: vec![Component {
                amplitude: 0.5 * height,
                k: crate::model::wavenumber(period, depth, g),
                omega: std::f64::consts::TAU / period,
                phase: 0.0,
            }],
            g,
            ramp,
        }
    }

    /// A JONSWAP sea (significant height `hs`, peak period `tp`, peak enhancement `gamma`) in
    /// `n` components over the spectrum's 1 % band (stretched: dense at the peak), phases from
    /// `seed`: the engine's discretisation (`surfzone_engine::waves::irregular`, as a scene's
    /// `<piston_spectrum>` makes it), so the stub's sea is the one `surfzone waves spectrum`
    /// describes.
    #[allow(clippy::too_many_arguments)] // the sea's parameters, as the command line gives them
    pub fn jonswap(hs: f64, tp: f64, gamma: f64, depth: f64, g: f64, ramp: f64, n: usize, seed: u64) -> Incident {
        use surfzone_engine::waves::irregular::{Discretisation, IrregularSea};
        use surfzone_engine::waves::spectrum::{Spectrum, SpectrumKind};
        let spectrum = Spectrum {
            kind: SpectrumKind::Jonswap { gamma },
            hs,
            tp,
        };
        let sea = IrregularSea::new(spectrum, depth, g, n, Discretisation::Stretched, seed);
        Incident {
            components: sea
                .components
                .iter()
                .map(|c| Component {
                    amplitude: c.amplitude,
                    k: c.k,
                    omega: c.omega,
                    phase: c.phase,
                })
                .collect(),
            g,
            ramp,
        }
    }

    fn ramp_at(&self, t: f64) -> f64 {
        if t >= self.ramp {
            1.0
        } else if t <= 0.0 {
            0.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp).cos())
        }
    }

    /// (η, φ̃) at x, t.
    pub fn at(&self, x: f64, t: f64) -> (f64, f64) {
        let r = self.ramp_at(t);
        self.components.iter().fold((0.0, 0.0), |(e, p), c| {
            let th = c.k * x - c.omega * t - c.phase;
            (
                e + r * c.amplitude * th.cos(),
                p + r * c.amplitude * self.g / c.omega * th.sin(),
            )
        })
    }

    /// The depth-mean return current that carries the sea's Stokes transport back:
    /// Σ g a² k / (2 ω d) (g H² / (8 c d) for one wave), ramped as the sea.
    pub fn return_current(&self, t: f64, depth: f64) -> f64 {
        let r = self.ramp_at(t);
        self.components
            .iter()
            .map(|c| self.g * (r * c.amplitude).powi(2) * c.k / (2.0 * c.omega * depth))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_jonswap_sea_carries_its_hs_and_a_regular_wave_is_one_component() {
        // The engine normalises the discretised band to 4 sqrt(m0) = Hs: the stub's components
        // carry it to rounding.
        let sea = Incident::jonswap(0.04, 1.3, 3.3, 0.3, 9.81, 2.6, 64, 7);
        assert_eq!(sea.components.len(), 64);
        let m0: f64 = sea.components.iter().map(|c| 0.5 * c.amplitude * c.amplitude).sum();
        assert!((4.0 * m0.sqrt() - 0.04).abs() < 1e-9, "Hm0 {}", 4.0 * m0.sqrt());
        // After the ramp, η is the sum of the components.
        let (x, t) = (0.7, 5.0);
        let direct: f64 = sea
            .components
            .iter()
            .map(|c| c.amplitude * (c.k * x - c.omega * t - c.phase).cos())
            .sum();
        assert!((sea.at(x, t).0 - direct).abs() < 1e-15);
        let regular = Incident::new(0.05, 1.3, 0.3, 9.81, 2.6);
        let c = regular.components[0];
        let th = c.k * x - c.omega * t;
        assert_eq!(regular.at(x, t).0, 0.025 * th.cos());
        // The return current: g H² / (8 c d) for the regular wave.
        let celerity = c.omega / c.k;
        let want = 9.81 * 0.05 * 0.05 / (8.0 * celerity * 0.3);
        assert!((regular.return_current(t, 0.3) - want).abs() < 1e-15 * want.max(1.0));
    }
}
