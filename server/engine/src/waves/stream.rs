//! Steep regular waves by the stream-function method of Rienecker & Fenton (1981), in the form
//! Fenton (1988) gives it: in the frame moving with the wave (X = x − ct, z above the bed),
//!
//!   ψ(X, z) = −ū z + Σ_{j=1}^{N} B_j sinh(jkz)/cosh(jkd) cos(jkX),
//!
//! with the surface η(X) a streamline (ψ = −Q) on which Bernoulli holds,
//! ½(u² + w²) + g η = R, imposed at N + 1 points over half a wavelength, plus the mean depth d,
//! the height H and, for a given period, c = L/T. The current is Stokes's first definition: no
//! mean Eulerian current, c = ū. Newton's method (finite-difference Jacobian, LU from nalgebra)
//! from linear theory, raising the height in steps as Fenton does for steep waves.

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// A solved stream-function wave.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct StreamWave {
    pub depth: f64,
    pub height: f64,
    pub wavelength: f64,
    pub period: f64,
    pub k: f64,
    /// Phase speed c (= ū).
    pub celerity: f64,
    /// Volume flux under the wave in the moving frame and Bernoulli's constant.
    pub q: f64,
    pub r: f64,
    /// Stream-function coefficients B_1..B_N.
    pub b: Vec<f64>,
    /// Surface cosine coefficients: η(X) = e_0 + Σ e_j cos(jkX) (above the bed).
    pub e: Vec<f64>,
    pub g: f64,
}

/// What is held fixed besides height and depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Given {
    Wavelength(f64),
    Period(f64),
}

/// Unknowns: η_0..η_N, B_1..B_N, ū, Q, R, k.
struct Layout {
    n: usize,
}

impl Layout {
    fn eta(&self, m: usize) -> usize {
        m
    }
    fn b(&self, j: usize) -> usize {
        self.n + j // j = 1..N → n+1 .. 2n
    }
    fn ubar(&self) -> usize {
        2 * self.n + 1
    }
    fn q(&self) -> usize {
        2 * self.n + 2
    }
    fn r(&self) -> usize {
        2 * self.n + 3
    }
    fn k(&self) -> usize {
        2 * self.n + 4
    }
    fn len(&self) -> usize {
        2 * self.n + 5
    }
}

/// The residuals of the 2N + 5 equations at the unknowns `x`.
fn residuals(x: &[f64], l: &Layout, h: f64, d: f64, given: Given, g: f64) -> Vec<f64> {
    let n = l.n;
    let (ubar, q, r, k) = (x[l.ubar()], x[l.q()], x[l.r()], x[l.k()]);
    let mut f = Vec::with_capacity(l.len());
    for m in 0..=n {
        let eta = x[l.eta(m)];
        let kx = PI * m as f64 / n as f64; // k X_m, X_m = m L / (2N)
        let (mut psi, mut u, mut w) = (-ubar * eta, -ubar, 0.0);
        for j in 1..=n {
            let jf = j as f64;
            let bj = x[l.b(j)];
            // sinh(jkη)/cosh(jkd) and cosh(jkη)/cosh(jkd) without overflow for large jkd.
            let (s, c) = ratio(jf * k * eta, jf * k * d);
            let (sn, cs) = (jf * kx).sin_cos();
            psi += bj * s * cs;
            u += jf * k * bj * c * cs;
            w += jf * k * bj * s * sn;
        }
        f.push(psi + q);
        f.push(0.5 * (u * u + w * w) + g * eta - r);
    }
    // Mean depth by the trapezoid rule over half a wavelength, and the height.
    let mut mean = 0.5 * (x[l.eta(0)] + x[l.eta(n)]);
    for m in 1..n {
        mean += x[l.eta(m)];
    }
    f.push(mean / n as f64 - d);
    f.push(x[l.eta(0)] - x[l.eta(n)] - h);
    f.push(match given {
        Given::Wavelength(len) => k * len - 2.0 * PI,
        Given::Period(t) => k * ubar * t - 2.0 * PI,
    });
    f
}

/// (sinh a / cosh b, cosh a / cosh b) for 0 ≤ a ≲ b + small, stable for large arguments.
fn ratio(a: f64, b: f64) -> (f64, f64) {
    if b < 20.0 {
        (a.sinh() / b.cosh(), a.cosh() / b.cosh())
    } else {
        let e = (a - b).exp();
        let tiny = (-a - b).exp();
        (e - tiny, e + tiny)
    }
}

/// Newton's method on the residuals from `x`; returns the converged unknowns.
fn newton(mut x: Vec<f64>, l: &Layout, h: f64, d: f64, given: Given, g: f64) -> Result<Vec<f64>, String> {
    let size = l.len();
    for _ in 0..60 {
        let f0 = residuals(&x, l, h, d, given, g);
        let norm: f64 = f0.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm < 1e-13 * (1.0 + g * d) {
            return Ok(x);
        }
        let mut jac = DMatrix::<f64>::zeros(size, size);
        for c in 0..size {
            let step = 1e-7 * x[c].abs().max(1e-3 * d);
            let mut xp = x.clone();
            xp[c] += step;
            let fp = residuals(&xp, l, h, d, given, g);
            for rr in 0..size {
                jac[(rr, c)] = (fp[rr] - f0[rr]) / step;
            }
        }
        let rhs = DVector::from_vec(f0.iter().map(|v| -v).collect());
        let dx = jac
            .lu()
            .solve(&rhs)
            .ok_or("singular Jacobian in the stream-function solve")?;
        for c in 0..size {
            x[c] += dx[c];
        }
        if dx.iter().any(|v| !v.is_finite()) {
            return Err("the stream-function iteration diverged".into());
        }
    }
    let f = residuals(&x, l, h, d, given, g);
    let norm: f64 = f.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm < 1e-9 * (1.0 + g * d) {
        Ok(x)
    } else {
        Err(format!(
            "the stream-function iteration did not converge (residual {norm:.2e})"
        ))
    }
}

impl StreamWave {
    /// Solves a wave of height `height` in water `depth` deep with `n` Fourier terms (10–30
    /// typical; steeper waves need more), its wavelength or period given.
    pub fn solve(height: f64, depth: f64, given: Given, n: usize, g: f64) -> Result<StreamWave, String> {
        if !(height > 0.0 && depth > 0.0 && n >= 2) {
            return Err("the stream-function wave needs height > 0, depth > 0 and at least 2 terms".into());
        }
        let l = Layout { n };
        let k0 = match given {
            Given::Wavelength(len) => 2.0 * PI / len,
            Given::Period(t) => super::wavenumber(t, depth, g),
        };
        let c0 = (g * (k0 * depth).tanh() / k0).sqrt();
        // Linear start at a small height, then the height raised in steps (each solution
        // extrapolated to start the next).
        let steps = ((height / depth) / 0.05).ceil().max(1.0) as usize * 2;
        let mut x = vec![0.0; l.len()];
        let h1 = height / steps as f64;
        for m in 0..=n {
            x[l.eta(m)] = depth + 0.5 * h1 * (PI * m as f64 / n as f64).cos();
        }
        x[l.b(1)] = 0.5 * h1 * c0 / (k0 * depth).tanh();
        x[l.ubar()] = c0;
        x[l.q()] = c0 * depth;
        x[l.r()] = 0.5 * c0 * c0 + g * depth;
        x[l.k()] = k0;
        let mut prev: Option<Vec<f64>> = None;
        for s in 1..=steps {
            let hs = height * s as f64 / steps as f64;
            let guess = match &prev {
                Some(p) if s > 1 => x.iter().zip(p).map(|(a, b)| 2.0 * a - b).collect(),
                _ => x.clone(),
            };
            let sol = newton(guess, &l, hs, depth, given, g)?;
            prev = Some(std::mem::replace(&mut x, sol));
        }
        let k = x[l.k()];
        // Cosine coefficients of the surface from its nodes (a discrete cosine transform with
        // trapezoid end weights), so that η(X_m) = η_m.
        let eta: Vec<f64> = (0..=n).map(|m| x[l.eta(m)]).collect();
        let e: Vec<f64> = (0..=n)
            .map(|j| {
                let mut sum = 0.0;
                for (m, v) in eta.iter().enumerate() {
                    let w = if m == 0 || m == n { 0.5 } else { 1.0 };
                    sum += w * v * (PI * (j * m) as f64 / n as f64).cos();
                }
                let w = if j == 0 || j == n { 1.0 } else { 2.0 };
                w * sum / n as f64
            })
            .collect();
        let ubar = x[l.ubar()];
        Ok(StreamWave {
            depth,
            height,
            wavelength: 2.0 * PI / k,
            period: 2.0 * PI / (k * ubar),
            k,
            celerity: ubar,
            q: x[l.q()],
            r: x[l.r()],
            b: (1..=n).map(|j| x[l.b(j)]).collect(),
            e,
            g,
        })
    }

    /// The depth-mean velocity of the wave's mass transport in the fixed frame, (c d − Q)/d
    /// (Stokes's first definition: no mean Eulerian current, so all of it is Stokes drift).
    pub fn transport_velocity(&self) -> f64 {
        (self.celerity * self.depth - self.q) / self.depth
    }

    /// Surface elevation above the bed at x (t = 0: the crest at x = 0).
    pub fn surface(&self, x: f64) -> f64 {
        self.e
            .iter()
            .enumerate()
            .map(|(j, ej)| ej * (j as f64 * self.k * x).cos())
            .sum()
    }

    /// Velocity (u, w) in the fixed frame at x and z above the bed, t = 0.
    pub fn velocity(&self, x: f64, z: f64) -> (f64, f64) {
        let (mut u, mut w) = (0.0, 0.0);
        for (i, bj) in self.b.iter().enumerate() {
            let j = (i + 1) as f64;
            let (s, c) = ratio(j * self.k * z, j * self.k * self.depth);
            let (sn, cs) = (j * self.k * x).sin_cos();
            u += j * self.k * bj * c * cs;
            w += j * self.k * bj * s * sn;
        }
        // Moving-frame u is −ū + Σ …; the fixed frame adds c = ū.
        (u, w)
    }
}

/// A stream-function wave on the uniform current that cancels its mass transport (Stokes's
/// second definition), seen from the fixed frame: what a wave of `height` and absolute `period`
/// is in a flume or a box whose ends add no net mass (a closed end, or a zone with
/// `returncurrent`). Its phase speed is c + U, U < 0 the current.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamOnCurrent {
    /// The wave in the frame moving with the current (Stokes's first definition there).
    pub wave: StreamWave,
    /// The uniform current U (m/s): minus the wave's mass transport over the depth.
    pub current: f64,
}

impl StreamOnCurrent {
    /// Solves for the absolute period: the wave's period in the current's frame is Doppler
    /// shifted, ω − kU, and U = −(c d − Q)/d depends on the wave, so the two are iterated
    /// (a few iterations: U/c is of order (H/L)²).
    pub fn solve(height: f64, depth: f64, period: f64, n: usize, g: f64) -> Result<StreamOnCurrent, String> {
        let omega = 2.0 * PI / period;
        let mut wave = StreamWave::solve(height, depth, Given::Period(period), n, g)?;
        let mut current = 0.0;
        for _ in 0..50 {
            let u = -wave.transport_velocity();
            let converged = (u - current).abs() < 1e-12 * wave.celerity;
            current = u;
            if converged {
                return Ok(StreamOnCurrent { wave, current });
            }
            wave = StreamWave::solve(
                height,
                depth,
                Given::Period(2.0 * PI / (omega - wave.k * current)),
                n,
                g,
            )?;
        }
        Err("the stream-function wave's return current did not converge".into())
    }

    /// Phase speed in the fixed frame.
    pub fn celerity(&self) -> f64 {
        self.wave.celerity + self.current
    }

    /// Elevation above the still water level at x, time t (the crest at x = 0 at t = 0).
    pub fn eta(&self, x: f64, t: f64) -> f64 {
        self.wave.surface(x - self.celerity() * t) - self.wave.depth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// wave_checks.md: raschii's FentonWave(height 0.25, depth 0.5, length 2, N 20): the surface
    /// above the bed at x = 0, 0.1, 0.2, 0.3 m and u at (0, 0.2 m above the bed). Both solve the
    /// same equations to round-off; 1e-6 leaves room for their different iterations.
    #[test]
    fn matches_raschii() {
        let w = StreamWave::solve(0.25, 0.5, Given::Wavelength(2.0), 20, 9.81).expect("solves");
        for (x, want) in [
            (0.0, 0.67352456),
            (0.1, 0.61795882),
            (0.2, 0.57230232),
            (0.3, 0.53352878),
        ] {
            let got = w.surface(x);
            assert!((got - want).abs() < 1e-6, "x = {x}: {got} vs {want}");
        }
        let u = w.velocity(0.0, 0.2).0;
        assert!((u - 0.27263788).abs() < 1e-6, "u = {u}");
    }

    /// A low wave is Airy's: celerity from the dispersion relation and the crest at d + H/2, to
    /// the order of the (H/L)² terms neglected.
    #[test]
    fn low_waves_are_linear() {
        let (d, t, h) = (0.5, 1.5, 0.002);
        let w = StreamWave::solve(h, d, Given::Period(t), 12, 9.81).expect("solves");
        let k = super::super::wavenumber(t, d, 9.81);
        assert!((w.k / k - 1.0).abs() < 1e-4, "k {} vs {k}", w.k);
        assert!((w.surface(0.0) - (d + h / 2.0)).abs() < 1e-5 * d);
        assert!((w.period - t).abs() < 1e-10);
    }

    /// The wave on its return current keeps the absolute period and carries no mass (the
    /// fixed-frame flux, (c d − Q) + U d, is zero), and its phase speed lies below the first
    /// definition's by about the mean transport velocity.
    #[test]
    fn the_return_current_cancels_the_transport() {
        let (h, d, t) = (0.06, 0.3, 1.0);
        let w = StreamOnCurrent::solve(h, d, t, 20, 9.81).expect("solves");
        let k = w.wave.k;
        assert!(
            (k * w.celerity() * t / (2.0 * PI) - 1.0).abs() < 1e-10,
            "absolute period"
        );
        let flux = (w.wave.transport_velocity() + w.current) * d;
        assert!(flux.abs() < 1e-12, "net flux {flux}");
        let first = StreamWave::solve(h, d, Given::Period(t), 20, 9.81).expect("solves");
        let transport = first.transport_velocity();
        assert!(w.current < 0.0 && (w.current + transport).abs() < 0.05 * transport);
        assert!(w.celerity() < first.celerity);
        // Still faster than linear theory: the amplitude dispersion of a wave this steep.
        let c_lin = 2.0 * PI / t / super::super::wavenumber(t, d, 9.81);
        assert!(w.celerity() > 1.005 * c_lin, "{} vs {c_lin}", w.celerity());
        assert!((w.eta(0.0, 0.0) - (w.wave.surface(0.0) - d)).abs() < 1e-15);
        assert!((w.eta(w.celerity() * 0.3, 0.3) - w.eta(0.0, 0.0)).abs() < 1e-12);
    }
}
