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

/// A regular wave along a line of gauges, fitted as one incident wave that decays and one
/// reflected wave: the fundamental's complex amplitude at gauge j, Z_j, is modelled as
/// I e^{−α x_j} e^{−iκ x_j} + R e^{iκ x_j} (positions from the incident wave's origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayFit {
    /// Heights (twice the amplitudes) of the incident wave at x = 0 and of the reflected one.
    pub incident: f64,
    pub reflected: f64,
    /// Amplitude decay rate of the incident wave (1/m).
    pub alpha: f64,
    /// κ / k: the fitted wavenumber over the one given.
    pub k_ratio: f64,
    /// RMS of the fit's residual over the gauges (m).
    pub rms: f64,
}

impl DecayFit {
    /// The fraction of the incident height lost over a distance `l`: 1 − e^{−α l}.
    pub fn loss_over(&self, l: f64) -> f64 {
        1.0 - (-self.alpha * l).exp()
    }

    pub fn kr(&self) -> f64 {
        self.reflected / self.incident
    }

    /// One line of the fit against a target `height`, its loss over a `wavelength`.
    pub fn describe(&self, height: f64, wavelength: f64) -> String {
        format!(
            "incident H {:.4} m ({:+.1} %), lost per wavelength {:.1} %, reflected H {:.4} m (Kr {:.1} %), k/k_linear {:.3}, rms residual {:.1e} m",
            self.incident,
            100.0 * (self.incident / height - 1.0),
            100.0 * self.loss_over(wavelength),
            self.reflected,
            100.0 * self.kr(),
            self.k_ratio,
            self.rms
        )
    }
}

/// The complex amplitude of angular frequency ω in `record` (uniform samples every `dt`, over
/// whole periods of ω): (2/n) Σ e_i exp(−iω i dt).
pub fn component(record: &[f64], dt: f64, omega: f64) -> Complex64 {
    let sum: Complex64 = record
        .iter()
        .enumerate()
        .map(|(i, e)| Complex64::from_polar(*e, -omega * i as f64 * dt))
        .sum();
    sum * (2.0 / record.len() as f64)
}

/// The height of ω's component in `record`: twice its amplitude ([`component`]).
pub fn component_height(record: &[f64], dt: f64, omega: f64) -> f64 {
    2.0 * component(record, dt, omega).norm()
}

/// Fits [`DecayFit`] to records sampled every `dt` over whole periods of ω at gauges `xs`: I
/// and R by least squares for each (α, κ) on a grid (α from 0 to 3/span in 600 steps, κ/k from
/// 0.95 to 1.05 in steps of 0.001), keeping the pair of least residual. Needs at least four
/// gauges spread over more than half a wavelength.
pub fn fit_decaying(xs: &[f64], records: &[Vec<f64>], dt: f64, omega: f64, k: f64) -> Result<DecayFit, String> {
    if xs.len() != records.len() || xs.len() < 4 {
        return Err(format!(
            "{} gauges and {} records: need at least 4 of each",
            xs.len(),
            records.len()
        ));
    }
    let span = xs.iter().fold(f64::MIN, |a, &b| a.max(b)) - xs.iter().fold(f64::MAX, |a, &b| a.min(b));
    if span.is_nan() || span * k <= std::f64::consts::PI {
        return Err(format!("the gauges span {span} m, less than half a wavelength"));
    }
    let z: Vec<Complex64> = records.iter().map(|r| component(r, dt, omega)).collect();
    let mut best: Option<(f64, DecayFit)> = None;
    for ik in -50..=50 {
        let ratio = 1.0 + 0.001 * ik as f64;
        let kappa = k * ratio;
        for ia in 0..=600 {
            let alpha = 3.0 / span * ia as f64 / 600.0;
            let basis: Vec<(Complex64, Complex64)> = xs
                .iter()
                .map(|&x| {
                    (
                        Complex64::from_polar((-alpha * x).exp(), -kappa * x),
                        Complex64::from_polar(1.0, kappa * x),
                    )
                })
                .collect();
            let (mut a11, mut a12, mut a22) = (Complex64::default(), Complex64::default(), Complex64::default());
            let (mut r1, mut r2) = (Complex64::default(), Complex64::default());
            for ((b1, b2), y) in basis.iter().zip(&z) {
                a11 += b1.conj() * b1;
                a12 += b1.conj() * b2;
                a22 += b2.conj() * b2;
                r1 += b1.conj() * y;
                r2 += b2.conj() * y;
            }
            let det = a11 * a22 - a12 * a12.conj();
            if det.norm() < 1e-12 * a11.norm() * a22.norm() {
                continue;
            }
            let i_amp = (r1 * a22 - a12 * r2) / det;
            let r_amp = (a11 * r2 - a12.conj() * r1) / det;
            let res: f64 = basis
                .iter()
                .zip(&z)
                .map(|((b1, b2), y)| (y - i_amp * b1 - r_amp * b2).norm_sqr())
                .sum();
            if best.as_ref().is_none_or(|(r, _)| res < *r) {
                best = Some((
                    res,
                    DecayFit {
                        incident: 2.0 * i_amp.norm(),
                        reflected: 2.0 * r_amp.norm(),
                        alpha,
                        k_ratio: ratio,
                        rms: (res / xs.len() as f64).sqrt(),
                    },
                ));
            }
        }
    }
    best.map(|b| b.1)
        .ok_or_else(|| "the gauges cannot separate the two waves".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::waves::irregular::{Discretisation, IrregularSea};
    use crate::waves::spectrum::{Spectrum, SpectrumKind};

    /// A decaying incident wave (H 0.05 m at x = 0, 3 % of its height lost per wavelength,
    /// its wavenumber 1 % below linear theory's) and a reflected one (H 0.002 m) at 29 gauges
    /// over 1.8 L: the fit recovers them within its grid's steps.
    #[test]
    fn decaying_wave_is_recovered() {
        let (d, g, t_wave) = (0.3, 9.81, 1.3);
        let k = wavenumber(t_wave, d, g);
        let l = std::f64::consts::TAU / k;
        let w = std::f64::consts::TAU / t_wave;
        let alpha = -(0.97f64).ln() / l;
        let kappa = 0.99 * k;
        let dt = t_wave / 50.0;
        let n = 50 * 4;
        let xs: Vec<f64> = (0..29).map(|i| 0.02 * l + i as f64 * l / 16.0).collect();
        let records: Vec<Vec<f64>> = xs
            .iter()
            .map(|&x| {
                (0..n)
                    .map(|i| {
                        let t = i as f64 * dt;
                        0.025 * (-alpha * x).exp() * (w * t - kappa * x).cos() + 0.001 * (w * t + kappa * x + 0.7).cos()
                    })
                    .collect()
            })
            .collect();
        let f = fit_decaying(&xs, &records, dt, w, k).expect("fit");
        let step = 3.0 / (xs[28] - xs[0]) / 600.0;
        assert!((f.alpha - alpha).abs() <= step, "alpha {} vs {alpha}", f.alpha);
        assert!((f.k_ratio - 0.99).abs() < 1e-9, "k ratio {}", f.k_ratio);
        assert!((f.incident - 0.05).abs() < 2e-4, "H_I {}", f.incident);
        assert!((f.reflected - 0.002).abs() < 2e-4, "H_R {}", f.reflected);
        assert!((f.loss_over(l) - 0.03).abs() < 2e-3, "loss {}", f.loss_over(l));
        assert!(fit_decaying(&xs[..3], &records[..3], dt, w, k).is_err());
    }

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
