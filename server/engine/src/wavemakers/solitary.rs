//! Solitary waves from a piston (DualSPHysics's `piston_solitary`, `_FmtXML_WavePaddlesSolitary.xml`).
//!
//! A solitary wave of height H on depth d has the profile η(x, t) = H sech²(k (x − c t)). The
//! piston that makes it follows the water under it (Goring 1978): its face X(t) moves at the
//! depth-averaged velocity, dX/dt = c η(X, t) / (d + η(X, t)), a total stroke of 2H/(k d)
//! (√(16 H d / 3) for Boussinesq's k) over Goring's duration T = 2 (3.8 + H/d) / (k c), the wave
//! centred on the paddle at T/2. The theories differ in k and c:
//! - 1 Rayleigh (Serre 1953): k = √(3H / (4 d² (d + H))), c = √(g (d + H));
//! - 2 Boussinesq (Goring 1978): k = √(3H / (4 d³)), c = √(g (d + H));
//! - 3 KdV (Clamond & Germain 1999, first order): k = √(3H / (4 d³)), c = √(g d) (1 + H / (2d)).
//!
//! `durationcoef` stretches the movement's duration (and the profile's width with it); several
//! waves follow one another, wave i + 1 starting `startcoef` of wave i's duration after it, the
//! paddle adding each wave's own path to where the previous ones left it.

/// Which theory shapes the wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolitaryTheory {
    Rayleigh,
    Boussinesq,
    KdV,
}

/// One solitary wave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolitaryWave {
    pub height: f64,
    pub depth: f64,
    pub g: f64,
    pub theory: SolitaryTheory,
}

impl SolitaryWave {
    /// The profile's wavenumber k.
    pub fn k(&self) -> f64 {
        let (h, d) = (self.height, self.depth);
        match self.theory {
            SolitaryTheory::Rayleigh => (3.0 * h / (4.0 * d * d * (d + h))).sqrt(),
            SolitaryTheory::Boussinesq | SolitaryTheory::KdV => (3.0 * h / (4.0 * d * d * d)).sqrt(),
        }
    }

    /// The celerity c.
    pub fn celerity(&self) -> f64 {
        let (h, d, g) = (self.height, self.depth, self.g);
        match self.theory {
            SolitaryTheory::Rayleigh | SolitaryTheory::Boussinesq => (g * (d + h)).sqrt(),
            SolitaryTheory::KdV => (g * d).sqrt() * (1.0 + h / (2.0 * d)),
        }
    }

    /// Elevation at distance `xi` ahead of the crest.
    pub fn elevation(&self, xi: f64) -> f64 {
        let s = 1.0 / (self.k() * xi).cosh();
        self.height * s * s
    }

    /// Goring's duration of the paddle's movement.
    pub fn duration(&self) -> f64 {
        2.0 * (3.8 + self.height / self.depth) / (self.k() * self.celerity())
    }

    /// The paddle's total stroke.
    pub fn stroke(&self) -> f64 {
        2.0 * self.height / (self.k() * self.depth)
    }
}

/// A wave of a train: the wave, its start (s) and its duration coefficient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainWave {
    pub wave: SolitaryWave,
    pub start: f64,
    pub duration_coef: f64,
}

/// The paddle's displacement along its direction at `times` (relative to the first wave's
/// start), for a train of waves: each wave's Goring path, integrated with 4th-order
/// Runge–Kutta in 4000 steps of its duration, added to the paddle's position when it starts.
pub fn paddle_path(train: &[TrainWave]) -> (Vec<f64>, Vec<f64>) {
    const STEPS: usize = 4000;
    let t0 = train.first().map_or(0.0, |w| w.start);
    let mut times = vec![0.0];
    let mut xs = vec![0.0];
    let mut offset = 0.0;
    for w in train {
        let dur = w.wave.duration() * w.duration_coef;
        let (k, c, d, h) = (
            w.wave.k() / w.duration_coef,
            w.wave.celerity(),
            w.wave.depth,
            w.wave.height,
        );
        let centre_t = 0.5 * dur;
        let centre_x = 0.5 * w.wave.stroke() * w.duration_coef;
        let rate = |tau: f64, x: f64| {
            let s = 1.0 / (k * (c * (tau - centre_t) - (x - centre_x))).cosh();
            let eta = h * s * s;
            c * eta / (d + eta)
        };
        let dt = dur / STEPS as f64;
        let mut x = 0.0;
        let base = w.start - t0;
        for n in 0..STEPS {
            let tau = n as f64 * dt;
            let k1 = rate(tau, x);
            let k2 = rate(tau + 0.5 * dt, x + 0.5 * dt * k1);
            let k3 = rate(tau + 0.5 * dt, x + 0.5 * dt * k2);
            let k4 = rate(tau + dt, x + dt * k3);
            x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            let t = base + tau + dt;
            // A later wave may start before an earlier one ends: the path keeps its times ordered.
            if t > *times.last().unwrap_or(&0.0) {
                times.push(t);
                xs.push(offset + x);
            }
        }
        offset += x;
    }
    (times, xs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(theory: SolitaryTheory) -> SolitaryWave {
        SolitaryWave {
            height: 0.05,
            depth: 0.14,
            g: 9.81,
            theory,
        }
    }

    #[test]
    fn goring_stroke_and_duration() {
        let w = wave(SolitaryTheory::Boussinesq);
        // Goring (1978): S = √(16 H d / 3).
        assert!((w.stroke() - (16.0 * 0.05 * 0.14 / 3.0f64).sqrt()).abs() < 1e-12);
        let (t, x) = paddle_path(&[TrainWave {
            wave: w,
            start: 0.0,
            duration_coef: 1.0,
        }]);
        let end = *x.last().unwrap();
        // The integrated path covers the stroke but for the profile's tails beyond ±T/2
        // (sech² at k c T / 2 = 3.8 + H/d: a fraction ~4 e^−2·4.16 ≈ 1e−3 of the stroke).
        assert!((end - w.stroke()).abs() < 2e-3 * w.stroke(), "{end} vs {}", w.stroke());
        assert!((t.last().unwrap() - w.duration()).abs() < 1e-9);
        // Fastest at mid-stroke, where the paddle moves at c H / (d + H).
        let mid = t.len() / 2;
        let v = (x[mid + 1] - x[mid - 1]) / (t[mid + 1] - t[mid - 1]);
        assert!((v - w.celerity() * 0.05 / 0.19).abs() < 1e-3 * v, "{v}");
    }

    #[test]
    fn theories_and_trains() {
        let (r, b, k) = (
            wave(SolitaryTheory::Rayleigh),
            wave(SolitaryTheory::Boussinesq),
            wave(SolitaryTheory::KdV),
        );
        assert!(r.k() < b.k() && (b.k() - k.k()).abs() < 1e-15);
        assert!((k.celerity() - (9.81f64 * 0.14).sqrt() * (1.0 + 0.05 / 0.28)).abs() < 1e-12);
        assert!((r.elevation(0.0) - 0.05).abs() < 1e-15);
        let one = TrainWave {
            wave: b,
            start: 1.0,
            duration_coef: 1.0,
        };
        let two = TrainWave {
            start: 1.0 + b.duration(),
            ..one
        };
        let (t, x) = paddle_path(&[one, two]);
        assert!(t.windows(2).all(|w| w[1] > w[0]));
        assert!((x.last().unwrap() - 2.0 * paddle_path(&[one]).1.last().unwrap()).abs() < 1e-12);
    }
}
