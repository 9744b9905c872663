//! Wave spectra for irregular seas: JONSWAP (Goda's form) and Pierson–Moskowitz, normalised so
//! that the band actually used carries 4·sqrt(m0) = Hs exactly (docs/physics.md explains why the
//! published fits need it), and their discretisation into components.

/// A one-sided variance density spectrum S(f) [m²/Hz].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub enum SpectrumKind {
    /// Peak enhancement γ (3.3 typical); σ = 0.07 below the peak, 0.09 above.
    Jonswap {
        gamma: f64,
    },
    PiersonMoskowitz,
}

/// A spectrum of significant height `hs` and peak period `tp`, before normalisation.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Spectrum {
    pub kind: SpectrumKind,
    pub hs: f64,
    pub tp: f64,
}

impl Spectrum {
    /// S(f) as published: Goda's JONSWAP (with its βJ fit) or Pierson–Moskowitz.
    pub fn density(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        let fp = 1.0 / self.tp;
        let base = self.hs * self.hs * fp.powi(4) * f.powi(-5) * (-1.25 * (fp / f).powi(4)).exp();
        match self.kind {
            SpectrumKind::PiersonMoskowitz => 5.0 / 16.0 * base,
            SpectrumKind::Jonswap { gamma } => {
                let beta = 0.0624 / (0.230 + 0.0336 * gamma - 0.185 / (1.9 + gamma)) * (1.094 - 0.01915 * gamma.ln());
                let sigma = if f <= fp { 0.07 } else { 0.09 };
                let r = (-(f - fp).powi(2) / (2.0 * sigma * sigma * fp * fp)).exp();
                beta * base * gamma.powf(r)
            }
        }
    }

    /// The band where S ≥ `fraction` of its peak value (docs/physics.md uses 1 %), by bisection on
    /// each side of the peak.
    pub fn band(&self, fraction: f64) -> (f64, f64) {
        let fp = 1.0 / self.tp;
        let limit = fraction * self.density(fp);
        let edge = |mut inside: f64, mut outside: f64| {
            for _ in 0..200 {
                let mid = 0.5 * (inside + outside);
                if self.density(mid) >= limit {
                    inside = mid;
                } else {
                    outside = mid;
                }
            }
            0.5 * (inside + outside)
        };
        (edge(fp, 1e-3 * fp), edge(fp, 100.0 * fp))
    }
}

/// A spectrum sampled on `n` equal bins over [fmin, fmax] and scaled so that its zeroth moment
/// over that band gives 4·sqrt(m0) = Hs: frequencies (bin centres), densities, bin width, and the
/// factor the published formula was multiplied by.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    pub f: Vec<f64>,
    pub s: Vec<f64>,
    pub df: f64,
    pub scale: f64,
}

impl Discrete {
    /// Zeroth moment m0 = Σ S Δf.
    pub fn m0(&self) -> f64 {
        self.s.iter().sum::<f64>() * self.df
    }

    /// Spectral significant height Hm0 = 4·sqrt(m0).
    pub fn hm0(&self) -> f64 {
        4.0 * self.m0().sqrt()
    }

    /// Amplitudes of the components, a_i = sqrt(2 S_i Δf): Σ a_i²/2 = m0.
    pub fn amplitudes(&self) -> Vec<f64> {
        self.s.iter().map(|s| (2.0 * s * self.df).sqrt()).collect()
    }
}

/// Samples `spec` on `n` bins over [fmin, fmax] (bin centres) and normalises it to Hs.
pub fn discretise(spec: &Spectrum, fmin: f64, fmax: f64, n: usize) -> Discrete {
    let df = (fmax - fmin) / n as f64;
    let f: Vec<f64> = (0..n).map(|i| fmin + (i as f64 + 0.5) * df).collect();
    let raw: Vec<f64> = f.iter().map(|&x| spec.density(x)).collect();
    let m0: f64 = raw.iter().sum::<f64>() * df;
    let scale = (spec.hs / 4.0).powi(2) / m0;
    Discrete {
        s: raw.iter().map(|v| v * scale).collect(),
        f,
        df,
        scale,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// wave_checks.md: peak at fp = 1/Tp, and after normalisation 4·sqrt(m0) = Hs (the issue's
    /// 1 %; here to 1e-12, since the scale is computed from the same sum); the components carry
    /// that m0. The raw Goda fit gives 4·sqrt(m0) ≈ 1.034 Hs at γ = 3.3 over the full band
    /// (docs/physics.md), so the factor applied is about 1/1.07 there.
    #[test]
    fn jonswap_peak_and_normalisation() {
        let spec = Spectrum {
            kind: SpectrumKind::Jonswap { gamma: 3.3 },
            hs: 0.1,
            tp: 1.5,
        };
        let fp = 1.0 / 1.5;
        for df in [-0.01, 0.01] {
            assert!(spec.density(fp) > spec.density(fp + df));
        }
        let full = discretise(&spec, 0.2 * fp, 10.0 * fp, 20000);
        assert!(
            (full.scale.sqrt().recip() - 1.034).abs() < 0.003,
            "raw Hm0/Hs {}",
            full.scale.sqrt().recip()
        );
        let (lo, hi) = spec.band(0.01);
        assert!(lo < fp && hi > fp && spec.density(lo) > 0.0);
        let d = discretise(&spec, lo, hi, 200);
        assert!((d.hm0() - 0.1).abs() <= 1e-12);
        let m0_components: f64 = d.amplitudes().iter().map(|a| a * a / 2.0).sum();
        assert!((m0_components - d.m0()).abs() <= 1e-12 * d.m0());
    }

    /// Pierson–Moskowitz integrates to 4·sqrt(m0) = Hs by itself (m0 = Hs²/16 analytically).
    #[test]
    fn pierson_moskowitz_carries_hs() {
        let spec = Spectrum {
            kind: SpectrumKind::PiersonMoskowitz,
            hs: 2.0,
            tp: 8.0,
        };
        let fp = 1.0 / 8.0;
        let d = discretise(&spec, 0.05 * fp, 40.0 * fp, 200_000);
        assert!((d.scale - 1.0).abs() < 1e-3, "scale {}", d.scale);
    }
}
