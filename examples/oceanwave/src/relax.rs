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

/// A regular Airy wave travelling toward +x, ramped in over `ramp` seconds
/// (R = ½(1 − cos(π t/ramp))): η = R a cos(kx − ωt), φ̃ = R (g a/ω) sin(kx − ωt).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Incident {
    pub amplitude: f64,
    pub k: f64,
    pub omega: f64,
    pub g: f64,
    pub ramp: f64,
}

impl Incident {
    pub fn new(height: f64, period: f64, depth: f64, g: f64, ramp: f64) -> Incident {
        let k = crate::model::wavenumber(period, depth, g);
        Incident {
            amplitude: 0.5 * height,
            k,
            omega: std::f64::consts::TAU / period,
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
        let r = self.ramp_at(t) * self.amplitude;
        let th = self.k * x - self.omega * t;
        (r * th.cos(), r * self.g / self.omega * th.sin())
    }

    /// The depth-mean return current that carries the wave's Stokes transport back:
    /// g H² / (8 c d) = g a² k / (2 ω d), ramped as the wave.
    pub fn return_current(&self, t: f64, depth: f64) -> f64 {
        let a = self.ramp_at(t) * self.amplitude;
        self.g * a * a * self.k / (2.0 * self.omega * depth)
    }
}
