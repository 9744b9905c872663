//! Irregular seas from a spectrum: the band, its discretisation into components, seeded random
//! phases, the linear elevation they make, and the paddle motion that makes it (each component
//! with its own Biesel stroke).
//!
//! Every discretisation splits the band [fmin, fmax] (where S ≥ 1 % of its peak) into `n` bins
//! and gives each bin one component whose amplitude carries the bin's energy exactly,
//! a_i = sqrt(2 ∫_bin S df), with S normalised so that ∫_band S df = (Hs/4)²: the components then
//! carry m0 = Σ a_i²/2 = (Hs/4)² to round-off whatever the bins. The bins:
//! - `Regular`: equal widths, the component at the bin centre. The series repeats after 1/Δf.
//! - `Random`: equal widths, the component at a seeded random frequency inside its bin, so the
//!   series does not repeat.
//! - `Stretched`: bins of equal energy, the component where the bin's cumulative energy reaches
//!   half: more components near the peak, where the energy is.
//! - `CosStretched`: bin edges from a quarter-cosine map on each side of the peak, dense at the
//!   peak and sparse at the tails (bins split between the sides as the band's width is).
//!
//! Phases are uniform on [0, 2π) from ChaCha8 seeded with `randomseed`, so a scene makes the
//! same sea on every machine and every run.

use super::bound::{self, BoundPair};
use super::spectrum::Spectrum;
use super::{Paddle, RegularWave, wavenumber};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use std::f64::consts::{FRAC_PI_2, TAU};

/// How the band is split into components.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretisation {
    Regular,
    Random,
    Stretched,
    CosStretched,
}

impl Discretisation {
    /// DualSPHysics's names: regular, random, stretched, cosstretched.
    pub fn parse(s: &str) -> Option<Discretisation> {
        match s {
            "regular" => Some(Discretisation::Regular),
            "random" => Some(Discretisation::Random),
            "stretched" => Some(Discretisation::Stretched),
            "cosstretched" => Some(Discretisation::CosStretched),
            _ => None,
        }
    }

    pub const NAMES: &'static [&'static str] = &["regular", "random", "stretched", "cosstretched"];
}

/// One linear wave component: η_i = a cos(k x − ω t − φ).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Component {
    pub f: f64,
    pub omega: f64,
    pub k: f64,
    pub amplitude: f64,
    pub phase: f64,
}

/// A long-crested irregular sea of linear components in water of constant depth.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct IrregularSea {
    pub depth: f64,
    pub spectrum: Spectrum,
    pub components: Vec<Component>,
    /// Factor the published spectrum was multiplied by so the band carries Hs.
    pub scale: f64,
    pub band: (f64, f64),
    /// How the band was split, and the phases' seed (to build the same sea with other counts).
    pub discretisation: Discretisation,
    pub seed: u64,
    /// The 2nd-order bound long waves ([`IrregularSea::add_bound_waves`]; empty until then).
    pub bound: Vec<BoundPair>,
}

/// Uniform on [0, 1) from 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// ∫ S over [a, b] by composite Simpson with `m` (even) intervals.
fn integral(spec: &Spectrum, a: f64, b: f64, m: usize) -> f64 {
    let h = (b - a) / m as f64;
    let mut s = spec.density(a) + spec.density(b);
    for j in 1..m {
        s += spec.density(a + j as f64 * h) * if j % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// Cumulative energy of S on a fine grid over [a, b]: (frequencies, ∫_a^f S).
fn cumulative(spec: &Spectrum, a: f64, b: f64, m: usize) -> (Vec<f64>, Vec<f64>) {
    let h = (b - a) / m as f64;
    let f: Vec<f64> = (0..=m).map(|j| a + j as f64 * h).collect();
    let mut c = vec![0.0; m + 1];
    for j in 1..=m {
        // Simpson on each fine interval (midpoint rule would bias the tails).
        let (x0, x1) = (f[j - 1], f[j]);
        let mid = 0.5 * (x0 + x1);
        c[j] = c[j - 1] + (spec.density(x0) + 4.0 * spec.density(mid) + spec.density(x1)) * h / 6.0;
    }
    (f, c)
}

/// The frequency where the cumulative energy reaches `e` (linear inverse on the fine grid).
fn inverse(f: &[f64], c: &[f64], e: f64) -> f64 {
    let j = c.partition_point(|&v| v < e).clamp(1, c.len() - 1);
    let (c0, c1) = (c[j - 1], c[j]);
    let s = if c1 > c0 { (e - c0) / (c1 - c0) } else { 0.0 };
    f[j - 1] + s * (f[j] - f[j - 1])
}

/// Fine-grid intervals for the band integrals: 2000 per component keeps the bins' energies
/// within 1e-10 of their exact value for these smooth spectra.
const FINE_PER_BIN: usize = 2000;

impl IrregularSea {
    /// The sea of `spectrum` over its 1 % band, in `n` components by `disc`, phases from `seed`.
    pub fn new(spectrum: Spectrum, depth: f64, g: f64, n: usize, disc: Discretisation, seed: u64) -> IrregularSea {
        let band = spectrum.band(0.01);
        Self::over_band(spectrum, band, depth, g, n, disc, seed)
    }

    /// As `new`, over a given band [fmin, fmax].
    pub fn over_band(
        spectrum: Spectrum,
        band: (f64, f64),
        depth: f64,
        g: f64,
        n: usize,
        disc: Discretisation,
        seed: u64,
    ) -> IrregularSea {
        let n = n.max(1);
        let (fmin, fmax) = band;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let m = FINE_PER_BIN * n;
        let total = integral(&spectrum, fmin, fmax, 2 * m);
        let scale = (spectrum.hs / 4.0).powi(2) / total;
        // Bin edges and the component's frequency in each bin.
        let (edges, freqs): (Vec<f64>, Vec<f64>) = match disc {
            Discretisation::Regular | Discretisation::Random => {
                let df = (fmax - fmin) / n as f64;
                let edges: Vec<f64> = (0..=n).map(|i| fmin + i as f64 * df).collect();
                let freqs = (0..n)
                    .map(|i| {
                        let s = if disc == Discretisation::Random {
                            unit(&mut rng)
                        } else {
                            0.5
                        };
                        edges[i] + s * df
                    })
                    .collect();
                (edges, freqs)
            }
            Discretisation::Stretched => {
                let (f, c) = cumulative(&spectrum, fmin, fmax, m);
                let e = c[m];
                let edges: Vec<f64> = (0..=n)
                    .map(|i| match i {
                        0 => fmin,
                        i if i == n => fmax,
                        i => inverse(&f, &c, e * i as f64 / n as f64),
                    })
                    .collect();
                let freqs = (0..n)
                    .map(|i| inverse(&f, &c, e * (i as f64 + 0.5) / n as f64))
                    .collect();
                (edges, freqs)
            }
            Discretisation::CosStretched => {
                let fp = 1.0 / spectrum.tp;
                let mut edges = vec![fmin];
                if n >= 2 && fmin < fp && fp < fmax {
                    let share = ((fp - fmin) / (fmax - fmin) * n as f64).round();
                    let n_low = share.clamp(1.0, (n - 1) as f64) as usize;
                    let n_high = n - n_low;
                    // Slope 0 at the peak on both sides: bins shrink toward fp.
                    for j in 1..=n_low {
                        let u = j as f64 / n_low as f64;
                        edges.push(fmin + (fp - fmin) * (FRAC_PI_2 * u).sin());
                    }
                    for j in 1..=n_high {
                        let u = j as f64 / n_high as f64;
                        edges.push(fp + (fmax - fp) * (1.0 - (FRAC_PI_2 * u).cos()));
                    }
                } else {
                    edges.extend((1..=n).map(|i| fmin + (fmax - fmin) * i as f64 / n as f64));
                }
                let freqs = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
                (edges, freqs)
            }
        };
        let components = freqs
            .iter()
            .enumerate()
            .map(|(i, &f)| {
                let e = scale * integral(&spectrum, edges[i], edges[i + 1], 2 * FINE_PER_BIN);
                Component {
                    f,
                    omega: TAU * f,
                    k: wavenumber(1.0 / f, depth, g),
                    amplitude: (2.0 * e.max(0.0)).sqrt(),
                    phase: 0.0,
                }
            })
            .collect::<Vec<_>>();
        let mut sea = IrregularSea {
            depth,
            spectrum,
            components,
            scale,
            band,
            discretisation: disc,
            seed,
            bound: Vec::new(),
        };
        for c in &mut sea.components {
            c.phase = TAU * unit(&mut rng);
        }
        sea
    }

    /// How long the series runs before its wave groups repeat (DualSPHysics's
    /// `calcserielength`), searched up to `tmax`: (length, found). The groups' pattern at lag T
    /// is measured by the normalised complex autocorrelation of the elevation,
    /// R(T) = |Σ a_i² e^{iω_i T}| / Σ a_i², which is 1 at T = 0 and wherever every component has
    /// turned by the same phase (the groups are back, whatever the carrier's phase: equal bins
    /// Δf recur exactly at 1/Δf). The series repeats at the first local maximum of R above 0.9
    /// after R has fallen below 0.5; without one by `tmax`, (tmax, false): the series is at
    /// least that long. Sampled 20 times per inverse bandwidth, the maximum refined by a
    /// parabola through the three samples around it.
    pub fn repetition_length(&self, tmax: f64) -> (f64, bool) {
        let total: f64 = self.components.iter().map(|c| c.amplitude * c.amplitude).sum();
        let r = |t: f64| -> f64 {
            let (re, im) = self.components.iter().fold((0.0, 0.0), |(re, im), c| {
                let e = c.amplitude * c.amplitude;
                let (s, co) = (c.omega * t).sin_cos();
                (re + e * co, im + e * s)
            });
            re.hypot(im) / total
        };
        let (first, last) = match (self.components.first(), self.components.last()) {
            (Some(a), Some(b)) if b.f > a.f && total > 0.0 => (a.f, b.f),
            // One component (or none): the groups are the same at every lag.
            _ => return (0.0, true),
        };
        let dt = 1.0 / (20.0 * (last - first));
        let (mut dropped, mut t) = (false, dt);
        while t <= tmax {
            let v = r(t);
            if v < 0.5 {
                dropped = true;
            } else if dropped && v >= 0.9 {
                let mut v = v;
                while r(t + dt) > v {
                    t += dt;
                    v = r(t);
                }
                let (a, b) = (r(t - dt), r(t + dt));
                let curvature = a - 2.0 * v + b;
                let shift = if curvature < 0.0 {
                    0.5 * (a - b) / curvature
                } else {
                    0.0
                };
                return (t + shift.clamp(-1.0, 1.0) * dt, true);
            }
            t += dt;
        }
        (tmax, false)
    }

    /// Zeroth moment the components carry, Σ a²/2.
    pub fn m0(&self) -> f64 {
        self.components.iter().map(|c| 0.5 * c.amplitude * c.amplitude).sum()
    }

    /// Linear elevation at distance x from the paddle, t after the series starts.
    pub fn eta(&self, x: f64, t: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * (c.k * x - c.omega * t - c.phase).cos())
            .sum()
    }

    /// The 2nd-order bound long waves of every pair of components whose difference frequency
    /// lies between a tenth of the peak frequency and the band's lower edge (`waves::bound`
    /// says why): O(N²) pairs.
    pub fn add_bound_waves(&mut self, g: f64) {
        let table: Vec<(f64, f64, f64)> = self.components.iter().map(|c| (c.omega, c.k, c.amplitude)).collect();
        let f_low = 0.1 / self.spectrum.tp;
        self.bound = bound::pairs(&table, f_low, self.band.0, self.depth, g);
    }

    /// Phase of a pair's long wave, Δω t + Δφ − Δk x.
    fn pair_phase(&self, p: &BoundPair, x: f64, t: f64) -> f64 {
        p.omega * t + self.components[p.hi].phase - self.components[p.lo].phase - p.k * x
    }

    /// The bound long waves' elevation (0 without [`IrregularSea::add_bound_waves`]).
    pub fn eta_bound(&self, x: f64, t: f64) -> f64 {
        self.bound
            .iter()
            .map(|p| p.amplitude * self.pair_phase(p, x, t).cos())
            .sum()
    }

    /// The bound long waves' velocity (u, w): u their Eulerian flux over the depth, uniform
    /// (long-wave approximation), w = −(z + d) ∂u/∂x.
    pub fn velocity_bound(&self, x: f64, z: f64, t: f64) -> (f64, f64) {
        let d = self.depth;
        self.bound.iter().fold((0.0, 0.0), |(u, w), p| {
            let th = self.pair_phase(p, x, t);
            let ub = p.flux / d;
            (u + ub * th.cos(), w - (z + d) * ub * p.k * th.sin())
        })
    }

    /// The piston motion that makes the bound long waves, as (amplitude, ω, phase) of
    /// A sin(ωt + phase), one per pair, given the first-order displacement amplitudes
    /// (`waves::bound`'s formula, with the evanescent modes at the face).
    pub fn bound_piston_motion(&self, displacement: &[f64], g: f64) -> Vec<(f64, f64, f64)> {
        let ev: Vec<f64> = self
            .components
            .iter()
            .zip(displacement)
            .map(|(c, x)| x * bound::piston_evanescent_elevation(c.omega, self.depth, g))
            .collect();
        self.bound
            .iter()
            .map(|p| {
                let (n, m) = (p.hi, p.lo);
                let (b, offset) = bound::piston_pair_motion(
                    p,
                    (self.components[n].amplitude, self.components[m].amplitude),
                    (displacement[n], displacement[m]),
                    (ev[n], ev[m]),
                    self.depth,
                );
                (b, p.omega, self.components[n].phase - self.components[m].phase + offset)
            })
            .collect()
    }

    /// Linear velocity (u, w) at distance x from the paddle and height z above the still water
    /// level, t after the series starts.
    pub fn velocity(&self, x: f64, z: f64, t: f64) -> (f64, f64) {
        let d = self.depth;
        self.components.iter().fold((0.0, 0.0), |(u, w), c| {
            let th = c.k * x - c.omega * t - c.phase;
            let a = c.amplitude * c.omega / (c.k * d).sinh();
            (
                u + a * (c.k * (z + d)).cosh() * th.cos(),
                w + a * (c.k * (z + d)).sinh() * th.sin(),
            )
        })
    }

    /// The paddle's stroke amplitude for each component (half its Biesel stroke): X_i =
    /// (a_i / m1_i) sin(ω_i t + φ_i), so that the paddle makes η_i = a_i cos(ω_i t + φ_i) there.
    pub fn paddle_amplitudes(&self, paddle: Paddle, g: f64) -> Vec<f64> {
        self.components
            .iter()
            .map(|c| {
                let w = RegularWave::new(self.depth, 1.0 / c.f, 2.0 * c.amplitude, g);
                c.amplitude / w.height_to_stroke(paddle)
            })
            .collect()
    }

    /// Shifts the series so it starts `t0` later: every phase advances by ω_i t0.
    pub fn shift(&mut self, t0: f64) {
        for c in &mut self.components {
            c.phase = (c.phase + c.omega * t0).rem_euclid(TAU);
        }
    }

    /// The first time t ≥ `from` where the paddle's displacement Σ A_i sin(ω_i t + φ_i) crosses
    /// zero (DualSPHysics's `serieini autofit`): starting there, the paddle needs no jump and
    /// its mean position is its rest position. Searched within 20 peak periods; None if none.
    pub fn zero_crossing(&self, amplitudes: &[f64], from: f64) -> Option<f64> {
        let x = |t: f64| -> f64 {
            self.components
                .iter()
                .zip(amplitudes)
                .map(|(c, a)| a * (c.omega * t + c.phase).sin())
                .sum()
        };
        let dt = self.spectrum.tp / 200.0;
        let (mut t, mut xt) = (from, x(from));
        if xt == 0.0 {
            return Some(from);
        }
        for _ in 0..4000 {
            let (t1, x1) = (t + dt, x(t + dt));
            if x1 == 0.0 || x1.signum() != xt.signum() {
                let (mut a, mut b) = (t, t1);
                for _ in 0..60 {
                    let mid = 0.5 * (a + b);
                    if x(mid).signum() == xt.signum() {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                return Some(0.5 * (a + b));
            }
            (t, xt) = (t1, x1);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::super::spectrum::SpectrumKind;
    use super::*;

    fn jonswap() -> Spectrum {
        Spectrum {
            kind: SpectrumKind::Jonswap { gamma: 3.3 },
            hs: 0.1,
            tp: 1.5,
        }
    }

    /// Every discretisation carries 4·sqrt(m0) = Hs (the 1 %; here 1e-6, the fine-grid
    /// integration's accuracy), keeps its components inside the band in increasing order, and
    /// the stretched bins hold equal energy.
    #[test]
    fn discretisations_carry_hs() {
        for disc in [
            Discretisation::Regular,
            Discretisation::Random,
            Discretisation::Stretched,
            Discretisation::CosStretched,
        ] {
            let sea = IrregularSea::new(jonswap(), 0.5, 9.81, 50, disc, 7);
            assert_eq!(sea.components.len(), 50, "{disc:?}");
            let hm0 = 4.0 * sea.m0().sqrt();
            assert!((hm0 / 0.1 - 1.0).abs() < 1e-6, "{disc:?}: Hm0 {hm0}");
            let (lo, hi) = sea.band;
            for w in sea.components.windows(2) {
                assert!(w[0].f < w[1].f, "{disc:?}: frequencies out of order");
            }
            assert!(sea.components[0].f > lo && sea.components[49].f < hi, "{disc:?}");
            if disc == Discretisation::Stretched {
                let a0 = sea.components[0].amplitude;
                for c in &sea.components {
                    assert!((c.amplitude / a0 - 1.0).abs() < 1e-6, "unequal energy bins");
                }
            }
        }
    }

    /// The same seed gives the same sea; another seed other phases; and the cosine-stretched
    /// bins are narrowest at the peak.
    #[test]
    fn seeded_phases_and_cosine_bins() {
        let a = IrregularSea::new(jonswap(), 0.5, 9.81, 40, Discretisation::Random, 3);
        let b = IrregularSea::new(jonswap(), 0.5, 9.81, 40, Discretisation::Random, 3);
        let c = IrregularSea::new(jonswap(), 0.5, 9.81, 40, Discretisation::Random, 4);
        assert_eq!(a, b);
        assert_ne!(a.components[0].phase, c.components[0].phase);
        let s = IrregularSea::new(jonswap(), 0.5, 9.81, 40, Discretisation::CosStretched, 3);
        let gaps: Vec<f64> = s.components.windows(2).map(|w| w[1].f - w[0].f).collect();
        let fp = 1.0 / 1.5;
        let near = s.components.iter().position(|c| c.f > fp).unwrap();
        assert!(gaps[near] < gaps[0] && gaps[near] < gaps[gaps.len() - 1]);
    }

    /// `calcserielength`: equal bins recur at 1/Δf (to 1e-4 of it, the parabola's accuracy on
    /// a peak sampled 20 times per inverse bandwidth); random, stretched and cosine-stretched
    /// bins (50 components, seed 3) do not recur within 1000 peak periods, and the search says
    /// so by returning its limit.
    #[test]
    fn series_length_without_repetition() {
        let reg = IrregularSea::new(jonswap(), 0.5, 9.81, 40, Discretisation::Regular, 3);
        let df = reg.components[1].f - reg.components[0].f;
        let (len, found) = reg.repetition_length(1000.0);
        assert!(found && (len * df - 1.0).abs() < 1e-4, "{len} vs {}", 1.0 / df);
        let double = IrregularSea::new(jonswap(), 0.5, 9.81, 80, Discretisation::Regular, 3);
        let (len2, _) = double.repetition_length(1000.0);
        assert!(
            (len2 / len - 2.0).abs() < 1e-3,
            "twice the bins, twice the length: {len2}"
        );
        for disc in [
            Discretisation::Random,
            Discretisation::Stretched,
            Discretisation::CosStretched,
        ] {
            let sea = IrregularSea::new(jonswap(), 0.5, 9.81, 50, disc, 3);
            assert_eq!(sea.repetition_length(1500.0), (1500.0, false), "{disc:?}");
        }
    }

    /// The zero crossing is one (the displacement changes sign there), and after shifting the
    /// series to it the paddle starts at its rest position.
    #[test]
    fn autofit_starts_at_a_zero_crossing() {
        let mut sea = IrregularSea::new(jonswap(), 0.5, 9.81, 30, Discretisation::Stretched, 11);
        let amp = sea.paddle_amplitudes(Paddle::Piston, 9.81);
        let x = |s: &IrregularSea, t: f64| -> f64 {
            s.components
                .iter()
                .zip(&amp)
                .map(|(c, a)| a * (c.omega * t + c.phase).sin())
                .sum()
        };
        let t0 = sea.zero_crossing(&amp, 0.3).expect("a crossing");
        assert!(t0 >= 0.3);
        assert!(x(&sea, t0 - 1e-4).signum() != x(&sea, t0 + 1e-4).signum());
        sea.shift(t0);
        let scale: f64 = amp.iter().sum();
        assert!(x(&sea, 0.0).abs() < 1e-9 * scale);
    }
}
