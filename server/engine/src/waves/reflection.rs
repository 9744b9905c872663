//! Separating incident and reflected waves from free-surface records at gauges along a flume:
//! Goda & Suzuki (1976) for two gauges, Mansard & Funke (1980) for three (their least-squares
//! fit, which for two gauges is Goda & Suzuki's exact solution).
//!
//! At each frequency f of the records' discrete Fourier transform, with k from the dispersion
//! relation, the complex amplitude at gauge j is modelled as Z_j = I e^{−ik x_j} + R e^{ik x_j}
//! (I travelling toward +x, R toward −x) plus noise; I and R minimise Σ_j |Z_j − model_j|².
//! Frequencies where the gauge spacing cannot tell the two apart are skipped: those where the
//! smallest eigenvalue of the fit's normal matrix, n − |Σ_j e^{2ik x_j}|, is below
//! n (1 − cos 2π·0.05) — for two gauges exactly Goda & Suzuki's rule 0.05 < Δx/L < 0.45.

use super::wavenumber;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

/// The fraction of a wavelength closer to 0 or ½ than which a gauge pair cannot separate
/// incident from reflected waves (Goda & Suzuki 1976).
pub const MIN_SPACING_FRACTION: f64 = 0.05;

/// One frequency of the separation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencySplit {
    pub f: f64,
    /// Amplitudes of the incident and reflected components (m).
    pub incident: f64,
    pub reflected: f64,
}

/// The separation over a band.
#[derive(Debug, Clone, PartialEq)]
pub struct Reflection {
    /// Frequencies used, with their incident and reflected amplitudes.
    pub bins: Vec<FrequencySplit>,
    /// Zeroth moments of the incident and reflected spectra over the bins used (m²).
    pub m0_incident: f64,
    pub m0_reflected: f64,
    /// Frequency resolution of the records (Hz).
    pub df: f64,
}

impl Reflection {
    /// Kr = sqrt(m0_R / m0_I).
    pub fn kr(&self) -> f64 {
        (self.m0_reflected / self.m0_incident).sqrt()
    }

    /// Spectral heights Hm0 = 4 sqrt(m0) of the incident and reflected waves.
    pub fn hm0(&self) -> (f64, f64) {
        (4.0 * self.m0_incident.sqrt(), 4.0 * self.m0_reflected.sqrt())
    }

    /// Heights of regular waves of the same energy, H = 2 sqrt(2 m0) (for a regular wave, its
    /// height).
    pub fn regular_heights(&self) -> (f64, f64) {
        (
            2.0 * (2.0 * self.m0_incident).sqrt(),
            2.0 * (2.0 * self.m0_reflected).sqrt(),
        )
    }
}

/// Why a separation cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub enum ReflectionError {
    TooFewGauges(usize),
    Lengths,
    TooShort(usize),
    NoUsableFrequency,
    NonFinite(usize, usize),
}

impl std::fmt::Display for ReflectionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReflectionError::TooFewGauges(n) => write!(f, "the separation needs 2 or 3 gauges, got {n}"),
            ReflectionError::Lengths => write!(f, "the gauge records must have the same length"),
            ReflectionError::TooShort(n) => write!(f, "the records have {n} samples; at least 16 are needed"),
            ReflectionError::NoUsableFrequency => write!(
                f,
                "no frequency in the band has a gauge spacing between {} and {} of its wavelength",
                MIN_SPACING_FRACTION,
                0.5 - MIN_SPACING_FRACTION
            ),
            ReflectionError::NonFinite(g, i) => write!(f, "gauge {g}: sample {i} is not a finite number"),
        }
    }
}

impl std::error::Error for ReflectionError {}

/// Separates incident and reflected waves: `x` the gauges' positions along the wave direction,
/// `eta` their elevation records (same length, sampled every `dt`, means removed here), over
/// frequencies in [fmin, fmax] (`None`: all the record resolves).
pub fn separate(
    x: &[f64],
    eta: &[Vec<f64>],
    dt: f64,
    depth: f64,
    g: f64,
    band: (Option<f64>, Option<f64>),
) -> Result<Reflection, ReflectionError> {
    if !(2..=3).contains(&x.len()) || eta.len() != x.len() {
        return Err(ReflectionError::TooFewGauges(x.len()));
    }
    let n = eta[0].len();
    if eta.iter().any(|e| e.len() != n) {
        return Err(ReflectionError::Lengths);
    }
    if n < 16 {
        return Err(ReflectionError::TooShort(n));
    }
    for (j, e) in eta.iter().enumerate() {
        if let Some(i) = e.iter().position(|v| !v.is_finite()) {
            return Err(ReflectionError::NonFinite(j, i));
        }
    }
    let fft = FftPlanner::<f64>::new().plan_fft_forward(n);
    let spectra: Vec<Vec<Complex64>> = eta
        .iter()
        .map(|e| {
            let mean = e.iter().sum::<f64>() / n as f64;
            let mut buf: Vec<Complex64> = e.iter().map(|v| Complex64::new(v - mean, 0.0)).collect();
            fft.process(&mut buf);
            buf
        })
        .collect();
    let df = 1.0 / (n as f64 * dt);
    let (lo, hi) = (band.0.unwrap_or(0.0), band.1.unwrap_or(f64::INFINITY));
    let m = x.len() as f64;
    let threshold = m * (1.0 - (std::f64::consts::TAU * MIN_SPACING_FRACTION).cos());
    let mut bins = Vec::new();
    // Bins 1 .. n/2 (exclusive of Nyquist for even n): one-sided amplitudes 2|Z|/n.
    for b in 1..n.div_ceil(2) {
        let f = b as f64 * df;
        if f < lo || f > hi {
            continue;
        }
        let k = wavenumber(1.0 / f, depth, g);
        // The forward transform of a cos(ωt + φ) is (n/2) a e^{iφ} at ω's bin: Z = 2X/n is the
        // complex amplitude A of η = Re{A e^{iωt}}, as in the model.
        let z: Vec<Complex64> = spectra.iter().map(|s| s[b] * (2.0 / n as f64)).collect();
        let e: Vec<Complex64> = x.iter().map(|&xj| Complex64::from_polar(1.0, -k * xj)).collect();
        // Normal equations [[m, S], [S*, m]] [I; R] = [Σ e_j* Z_j; Σ e_j Z_j], S = Σ e_j*².
        let s: Complex64 = e.iter().map(|v| v.conj() * v.conj()).sum();
        if m - s.norm() < threshold {
            continue;
        }
        let r1: Complex64 = e.iter().zip(&z).map(|(v, zj)| v.conj() * zj).sum();
        let r2: Complex64 = e.iter().zip(&z).map(|(v, zj)| v * zj).sum();
        let det = m * m - s.norm_sqr();
        let inc = (r1 * m - s * r2) / det;
        let refl = (r2 * m - s.conj() * r1) / det;
        bins.push(FrequencySplit {
            f,
            incident: inc.norm(),
            reflected: refl.norm(),
        });
    }
    if bins.is_empty() {
        return Err(ReflectionError::NoUsableFrequency);
    }
    let m0 = |a: fn(&FrequencySplit) -> f64| bins.iter().map(|s| 0.5 * a(s).powi(2)).sum::<f64>();
    Ok(Reflection {
        m0_incident: m0(|s| s.incident),
        m0_reflected: m0(|s| s.reflected),
        bins,
        df,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::waves::irregular::{Discretisation, IrregularSea};
    use crate::waves::spectrum::{Spectrum, SpectrumKind};

    /// A regular incident wave (H 0.1 m, T 1.25 s) and its reflection (Kr 0.3, shifted 1 rad)
    /// over a whole number of periods: two and three gauges recover H and Kr to 1e-9 (exact
    /// arithmetic but for round-off).
    #[test]
    fn regular_pair_is_recovered() {
        let (d, g, t_wave) = (0.5, 9.81, 1.25);
        let k = wavenumber(t_wave, d, g);
        let w = std::f64::consts::TAU / t_wave;
        let dt = t_wave / 50.0;
        let n = 50 * 16;
        let xs = [3.0, 3.31, 3.52];
        let eta = |x: f64| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let t = i as f64 * dt;
                    0.05 * (w * t - k * x).cos() + 0.015 * (w * t + k * x + 1.0).cos()
                })
                .collect()
        };
        for count in [2, 3] {
            let records: Vec<Vec<f64>> = xs[..count].iter().map(|&x| eta(x)).collect();
            let r = separate(&xs[..count], &records, dt, d, g, (None, None)).expect("separation");
            let (hi, hr) = r.regular_heights();
            assert!((hi - 0.1).abs() < 1e-9, "{count} gauges: H_I {hi}");
            assert!((hr - 0.03).abs() < 1e-9, "{count} gauges: H_R {hr}");
            assert!((r.kr() - 0.3).abs() < 1e-9);
        }
    }

    /// An irregular JONSWAP sea and a reflection of it (Kr 0.2, each component's phase shifted
    /// at random): the separation gives Kr within 2 % of 0.2 and Hm0 within 2 % of Hs, the
    /// share of energy lying at frequencies the spacing cannot resolve and leaking between
    /// bins in a record that is not periodic.
    #[test]
    fn irregular_pair_is_recovered() {
        let (d, g) = (0.5, 9.81);
        let spec = Spectrum {
            kind: SpectrumKind::Jonswap { gamma: 3.3 },
            hs: 0.08,
            tp: 1.4,
        };
        let inc = IrregularSea::new(spec, d, g, 200, Discretisation::Random, 1);
        let refl = IrregularSea::new(spec, d, g, 200, Discretisation::Random, 1);
        let shifts = IrregularSea::new(spec, d, g, 200, Discretisation::Random, 9);
        let dt = 0.02;
        let n = 30_000;
        let xs = [4.0, 4.3, 4.75];
        let records: Vec<Vec<f64>> = xs
            .iter()
            .map(|&x| {
                (0..n)
                    .map(|i| {
                        let t = i as f64 * dt;
                        let mut v = inc.eta(x, t);
                        for (c, s) in refl.components.iter().zip(&shifts.components) {
                            v += 0.2 * c.amplitude * (-c.k * x - c.omega * t - s.phase).cos();
                        }
                        v
                    })
                    .collect()
            })
            .collect();
        let r = separate(&xs, &records, dt, d, g, (Some(0.3), Some(2.0))).expect("separation");
        assert!((r.kr() / 0.2 - 1.0).abs() < 0.02, "Kr {}", r.kr());
        assert!((r.hm0().0 / 0.08 - 1.0).abs() < 0.02, "Hm0 {}", r.hm0().0);
    }

    /// Gauges a half wavelength apart cannot separate a regular wave: refused, not guessed.
    #[test]
    fn degenerate_spacing_is_refused() {
        let (d, g, t_wave) = (0.5, 9.81, 1.25);
        let k = wavenumber(t_wave, d, g);
        let half = std::f64::consts::PI / k;
        let w = std::f64::consts::TAU / t_wave;
        let dt = t_wave / 50.0;
        let rec = |x: f64| (0..800).map(|i| (w * i as f64 * dt - k * x).cos()).collect::<Vec<_>>();
        let f0 = 1.0 / t_wave;
        let e = separate(
            &[1.0, 1.0 + half],
            &[rec(1.0), rec(1.0 + half)],
            dt,
            d,
            g,
            (Some(0.99 * f0), Some(1.01 * f0)),
        );
        assert_eq!(e, Err(ReflectionError::NoUsableFrequency));
    }
}
