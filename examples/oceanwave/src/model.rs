//! Linear potential flow in the x–z plane, Zakharov form (Zakharov 1968; docs/coupling.md):
//!
//!   ∂t η = G0 φ̃,   ∂t φ̃ = −g η,
//!
//! η the free surface, φ̃ the velocity potential at the still water level, G0 the
//! Dirichlet-to-Neumann operator, |k| tanh(|k| h) per Fourier mode over a flat bed h deep. The
//! domain is periodic (length `length`, `n` points); each mode is a harmonic oscillator of
//! frequency ω_k = sqrt(g G0(k)) and is advanced exactly (a rotation), so the linear dispersion
//! relation holds to round-off at every kh and energy and mass are conserved. Relaxation zones
//! (`relax.rs`) act between steps and make the domain's ends inflow and outflow.
//!
//! Kinematics under the surface come from the modes: for φ̂_k,
//! u = Re Σ i k φ̂_k C_k(z) e^{ikx}, w = Re Σ |k| φ̂_k S_k(z) e^{ikx}, with C = cosh(|k|(z+h)) /
//! cosh(|k|h), S = sinh(|k|(z+h)) / cosh(|k|h), and Wheeler stretching z' = h (z − η)/(h + η)
//! below the surface (constant above it).

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::TAU;
use std::sync::Arc;

/// The model's state and its spectral operators.
#[derive(Clone)]
pub struct Model {
    pub g: f64,
    pub depth: f64,
    pub length: f64,
    /// Grid spacing and time.
    pub dx: f64,
    pub t: f64,
    pub eta: Vec<f64>,
    pub phi: Vec<f64>,
    /// Signed wavenumber of each FFT bin.
    k: Vec<f64>,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

/// ω² = g k tanh(k h).
pub fn omega(k: f64, h: f64, g: f64) -> f64 {
    (g * k.abs() * (k.abs() * h).tanh()).sqrt()
}

/// The wavenumber of period `period` in depth h (Newton on ω² = g k tanh kh).
pub fn wavenumber(period: f64, h: f64, g: f64) -> f64 {
    let w = TAU / period;
    let mut k = (w * w / g).max(w / (g * h).sqrt());
    for _ in 0..100 {
        let t = (k * h).tanh();
        let f = g * k * t - w * w;
        let df = g * t + g * k * h * (1.0 - t * t);
        let dk = f / df;
        k -= dk;
        if dk.abs() < 1e-15 * k {
            break;
        }
    }
    k
}

/// cosh(k(z+h))/cosh(kh) and sinh(k(z+h))/cosh(kh) for k ≥ 0, z ≤ 0, without overflow.
fn depth_factors(k: f64, z: f64, h: f64) -> (f64, f64) {
    let a = (k * z).exp();
    let b = (-k * (z + 2.0 * h)).exp();
    let d = 1.0 + (-2.0 * k * h).exp();
    ((a + b) / d, (a - b) / d)
}

impl Model {
    /// Still water on `n` points over a periodic domain `length` long, `depth` deep.
    pub fn new(n: usize, length: f64, depth: f64, g: f64) -> Model {
        let mut planner = FftPlanner::new();
        let k = (0..n)
            .map(|j| {
                let m = if j <= n / 2 { j as f64 } else { j as f64 - n as f64 };
                TAU * m / length
            })
            .collect();
        Model {
            g,
            depth,
            length,
            dx: length / n as f64,
            t: 0.0,
            eta: vec![0.0; n],
            phi: vec![0.0; n],
            k,
            fwd: planner.plan_fft_forward(n),
            inv: planner.plan_fft_inverse(n),
        }
    }

    pub fn n(&self) -> usize {
        self.eta.len()
    }

    pub fn x(&self, j: usize) -> f64 {
        j as f64 * self.dx
    }

    fn spectrum(&self, f: &[f64]) -> Vec<Complex64> {
        let mut c: Vec<Complex64> = f.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        self.fwd.process(&mut c);
        let n = f.len() as f64;
        for v in &mut c {
            *v /= n;
        }
        c
    }

    fn field(&self, mut c: Vec<Complex64>) -> Vec<f64> {
        self.inv.process(&mut c);
        c.iter().map(|v| v.re).collect()
    }

    /// G0 of each bin.
    fn g0(&self, k: f64) -> f64 {
        k.abs() * (k.abs() * self.depth).tanh()
    }

    /// Advances by dt, each mode exactly.
    pub fn step(&mut self, dt: f64) {
        let e = self.spectrum(&self.eta);
        let p = self.spectrum(&self.phi);
        let mut e2 = e.clone();
        let mut p2 = p.clone();
        for j in 0..self.n() {
            let g0 = self.g0(self.k[j]);
            if g0 == 0.0 {
                // The mean: η̂0 (the mass) is fixed, φ̂0 drifts as −g η̂0 t.
                p2[j] = p[j] - e[j] * (self.g * dt);
                continue;
            }
            let w = (self.g * g0).sqrt();
            let (s, c) = (w * dt).sin_cos();
            e2[j] = e[j] * c + p[j] * (g0 / w * s);
            p2[j] = p[j] * c - e[j] * (self.g / w * s);
        }
        self.eta = self.field(e2);
        self.phi = self.field(p2);
        self.t += dt;
    }

    /// Energy per unit width: ½ ∫ (g η² + φ̃ G0 φ̃) dx (ρ = 1), and mass ∫ η dx.
    pub fn energy_and_mass(&self) -> (f64, f64) {
        let e = self.spectrum(&self.eta);
        let p = self.spectrum(&self.phi);
        let mut en = 0.0;
        for j in 0..self.n() {
            en += self.g * e[j].norm_sqr() + self.g0(self.k[j]) * p[j].norm_sqr();
        }
        (0.5 * en * self.length, e[0].re * self.length)
    }

    /// η at x (the Fourier series, so between grid points too).
    pub fn eta_at(&self, x: f64) -> f64 {
        self.eta_at_points(&[x])[0]
    }

    /// η at several x from one transform.
    pub fn eta_at_points(&self, xs: &[f64]) -> Vec<f64> {
        let e = self.spectrum(&self.eta);
        xs.iter().map(|&x| eval(&e, &self.k, x)).collect()
    }

    /// η and the kinematics at x on levels `z` (relative to the still water level, m), for
    /// several x at once: (η, u[z], w[z]) per x. Levels above the surface take the surface's
    /// values; below it Wheeler's stretching maps z to h (z − η)/(h + η).
    pub fn kinematics(&self, xs: &[f64], z: &[f64]) -> Vec<(f64, Vec<f64>, Vec<f64>)> {
        let e = self.spectrum(&self.eta);
        let p = self.spectrum(&self.phi);
        let h = self.depth;
        xs.iter()
            .map(|&x| {
                let eta = eval(&e, &self.k, x);
                let mut u = Vec::with_capacity(z.len());
                let mut w = Vec::with_capacity(z.len());
                for &zz in z {
                    let zs = (h * (zz.min(eta) - eta) / (h + eta)).clamp(-h, 0.0);
                    let (mut uu, mut ww) = (0.0, 0.0);
                    for (j, &k) in self.k.iter().enumerate() {
                        if k == 0.0 {
                            continue;
                        }
                        let (c, s) = depth_factors(k.abs(), zs, h);
                        let ph = Complex64::from_polar(1.0, k * x) * p[j];
                        // u = ∂x φ: i k φ̂ e^{ikx}; w = ∂z φ.
                        uu += (Complex64::new(0.0, k) * ph).re * c;
                        ww += ph.re * k.abs() * s;
                    }
                    u.push(uu);
                    w.push(ww);
                }
                (eta, u, w)
            })
            .collect()
    }
}

/// Re Σ ĉ_j e^{i k_j x}.
fn eval(c: &[Complex64], k: &[f64], x: f64) -> f64 {
    c.iter()
        .zip(k)
        .map(|(c, &k)| (c * Complex64::from_polar(1.0, k * x)).re)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A progressive mode advanced over many periods keeps the phase speed of ω² = g k tanh kh
    /// across kh 0.1–10: the relative frequency error, read off the mode's phase, is below 1e-6.
    #[test]
    fn dispersion_error_below_1e_6_for_kh_01_to_10() {
        let (g, h) = (9.81, 1.0);
        for kh in [0.1, 0.3, 1.0, 3.0, 10.0] {
            let k = kh / h;
            let waves = 4.0;
            let length = waves * TAU / k;
            let mut m = Model::new(64, length, h, g);
            let w_exact = (g * k * (kh).tanh()).sqrt();
            let a = 1e-3;
            for j in 0..m.n() {
                let th = k * m.x(j);
                m.eta[j] = a * th.cos();
                m.phi[j] = g * a / w_exact * th.sin();
            }
            let period = TAU / w_exact;
            let steps = 400;
            let dt = 10.0 * period / steps as f64;
            for _ in 0..steps {
                m.step(dt);
            }
            // η = a cos(kx − ω t): the phase of bin `waves` gives ω t.
            let e = m.spectrum(&m.eta);
            let bin = e[waves as usize];
            let phase = -bin.arg();
            let t = m.t;
            let wrapped = (phase - w_exact * t).rem_euclid(TAU);
            let err = wrapped.min(TAU - wrapped) / (w_exact * t);
            assert!(err < 1e-6, "kh {kh}: relative ω error {err:e}");
            assert!(
                (2.0 * bin.norm() - a).abs() < 1e-9 * a.max(1.0),
                "kh {kh}: amplitude {}",
                2.0 * bin.norm()
            );
        }
    }

    /// Without relaxation a random sea keeps its energy and mass to round-off.
    #[test]
    fn energy_and_mass_are_conserved() {
        let mut m = Model::new(256, 20.0, 0.5, 9.81);
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for j in 0..m.n() {
            m.eta[j] = 0.01 * rnd();
            m.phi[j] = 0.01 * rnd();
        }
        let (e0, m0) = m.energy_and_mass();
        for _ in 0..2000 {
            m.step(0.01);
        }
        let (e1, m1) = m.energy_and_mass();
        assert!(((e1 - e0) / e0).abs() < 1e-10, "energy {e0} -> {e1}");
        assert!((m1 - m0).abs() < 1e-12 * m.length, "mass {m0} -> {m1}");
    }

    /// The kinematics of a progressive Airy wave match theory at the still water level and at
    /// the bed, and u ∝ cosh(k(z+h)) between.
    #[test]
    fn kinematics_match_airy() {
        let (g, h) = (9.81, 0.3);
        let k = wavenumber(1.3, h, g);
        let length = 3.0 * TAU / k;
        let mut m = Model::new(128, length, h, g);
        let w = omega(k, h, g);
        let a = 1e-4;
        for j in 0..m.n() {
            let th = k * m.x(j);
            m.eta[j] = a * th.cos();
            m.phi[j] = g * a / w * th.sin();
        }
        let z = [-h, -0.5 * h, -1e-12];
        let out = m.kinematics(&[0.0, 0.25 * TAU / k], &z);
        // x = 0 (crest): u = a ω cosh(k(z+h))/sinh(kh), w = 0.
        for (i, &zz) in z.iter().enumerate() {
            let u = a * w * (k * (zz + h)).cosh() / (k * h).sinh();
            assert!(
                (out[0].1[i] - u).abs() < 1e-3 * a * w,
                "u at z {zz}: {} vs {u}",
                out[0].1[i]
            );
            assert!(out[0].2[i].abs() < 1e-3 * a * w);
        }
        // A quarter wavelength on (η = 0, falling... rising): w = a ω sinh(k(z+h))/sinh(kh).
        let ws = a * w;
        assert!(
            (out[1].2[2] - ws).abs() < 2e-3 * ws,
            "w at the surface {} vs {ws}",
            out[1].2[2]
        );
        assert!((m.eta_at(0.0) - a).abs() < 1e-9);
    }
}
