//! Water-wave theory for wave generation (`docs/physics.md`, "Wave theory" and
//! "Wavemakers"): linear dispersion, Airy and Stokes 2nd-order waves, Biesel transfer functions
//! of piston and flap paddles, Madsen's 2nd-order paddle correction, the breaking and validity
//! limits, and the JONSWAP and Pierson–Moskowitz spectra. Pure functions of f64, no state.

pub mod bound;
pub mod irregular;
pub mod reflection;
pub mod spectrum;
pub mod stream;

use std::f64::consts::PI;

/// Wavenumber k of a wave of period `period` in water of depth `depth` (ω² = g k tanh kd), by
/// Newton's method from Fenton & McKee's explicit estimate, to 1e-12 relative.
pub fn wavenumber(period: f64, depth: f64, g: f64) -> f64 {
    let omega = 2.0 * PI / period;
    let k0 = omega * omega / g;
    // Fenton & McKee (1990): within about 1 % everywhere, so Newton needs a few steps.
    let mut k = k0 / (k0 * depth).powf(0.75).tanh().powf(2.0 / 3.0);
    for _ in 0..50 {
        let t = (k * depth).tanh();
        let f = g * k * t - omega * omega;
        let df = g * t + g * k * depth * (1.0 - t * t);
        let step = f / df;
        k -= step;
        if step.abs() <= 1e-12 * k {
            break;
        }
    }
    k
}

/// Which wavemaker moves the water.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Paddle {
    Piston,
    /// A flap hinged `hinge` metres above the bed (DualSPHysics `variabledraft`; 0: on the bed,
    /// < 0: below it).
    Flap {
        hinge: f64,
    },
}

/// A regular wave in water of constant depth, and what a paddle must do to make it.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct RegularWave {
    pub depth: f64,
    pub period: f64,
    pub height: f64,
    pub g: f64,
    pub k: f64,
    pub omega: f64,
}

impl RegularWave {
    pub fn new(depth: f64, period: f64, height: f64, g: f64) -> RegularWave {
        RegularWave {
            depth,
            period,
            height,
            g,
            k: wavenumber(period, depth, g),
            omega: 2.0 * PI / period,
        }
    }

    pub fn wavelength(&self) -> f64 {
        2.0 * PI / self.k
    }

    pub fn celerity(&self) -> f64 {
        self.omega / self.k
    }

    /// c_g = c/2 · (1 + 2kd / sinh 2kd).
    pub fn group_celerity(&self) -> f64 {
        let kd2 = 2.0 * self.k * self.depth;
        0.5 * self.celerity() * (1.0 + kd2 / kd2.sinh())
    }

    /// Wave height over full paddle stroke (Biesel), H/S.
    pub fn height_to_stroke(&self, paddle: Paddle) -> f64 {
        let (k, d) = (self.k, self.depth);
        let kd = k * d;
        let denom = (2.0 * kd).sinh() + 2.0 * kd;
        match paddle {
            Paddle::Piston => 2.0 * ((2.0 * kd).cosh() - 1.0) / denom,
            Paddle::Flap { hinge } => {
                4.0 * kd.sinh() / denom * (kd.sinh() + ((k * hinge).cosh() - kd.cosh()) / (k * (d - hinge)))
            }
        }
    }

    /// Full stroke S the paddle needs for this wave height.
    pub fn stroke(&self, paddle: Paddle) -> f64 {
        self.height / self.height_to_stroke(paddle)
    }

    /// Airy elevation at phase θ = kx − ωt.
    pub fn eta1(&self, theta: f64) -> f64 {
        0.5 * self.height * theta.cos()
    }

    /// Stokes 2nd-order elevation (first plus second harmonic) at phase θ.
    pub fn eta2(&self, theta: f64) -> f64 {
        let (k, d, h) = (self.k, self.depth, self.height);
        let kd = k * d;
        self.eta1(theta)
            + k * h * h / 16.0 * kd.cosh() * (2.0 + (2.0 * kd).cosh()) / kd.sinh().powi(3) * (2.0 * theta).cos()
    }

    /// Airy velocity (u, w) at phase θ and height z above the still water level (−d ≤ z).
    pub fn velocity1(&self, theta: f64, z: f64) -> (f64, f64) {
        let (k, d) = (self.k, self.depth);
        let a = 0.5 * self.height * self.omega / (k * d).sinh();
        (
            a * (k * (z + d)).cosh() * theta.cos(),
            a * (k * (z + d)).sinh() * theta.sin(),
        )
    }

    /// Stokes 2nd-order horizontal velocity at phase θ and height z above the still water level.
    pub fn u2(&self, theta: f64, z: f64) -> f64 {
        let (k, d, h) = (self.k, self.depth, self.height);
        self.velocity1(theta, z).0
            + 3.0 / 16.0 * h * h * self.omega * k * (2.0 * k * (z + d)).cosh() / (k * d).sinh().powi(4)
                * (2.0 * theta).cos()
    }

    /// Stokes 2nd-order vertical velocity at phase θ and height z above the still water level.
    pub fn w2(&self, theta: f64, z: f64) -> f64 {
        let (k, d, h) = (self.k, self.depth, self.height);
        self.velocity1(theta, z).1
            + 3.0 / 16.0 * h * h * self.omega * k * (2.0 * k * (z + d)).sinh() / (k * d).sinh().powi(4)
                * (2.0 * theta).sin()
    }

    /// Amplitude of Madsen's (1971) 2nd-order paddle motion, X2(t) = a2 sin(2ωt + 2φ), which
    /// cancels the free second harmonic: H²/(32 d F)·(3 cosh kd/sinh³ kd − 2/m1), m1 = H/S;
    /// F = 1 for a piston, 1 − d/(2(d + l_b)) for a flap hinged l_b below the bed. None for a
    /// flap hinged above the bed (Madsen's form does not hold there; docs/physics.md).
    pub fn madsen_amplitude(&self, paddle: Paddle) -> Option<f64> {
        let (k, d, h) = (self.k, self.depth, self.height);
        let f = match paddle {
            Paddle::Piston => 1.0,
            Paddle::Flap { hinge } if hinge <= 0.0 => 1.0 - d / (2.0 * (d - hinge)),
            Paddle::Flap { .. } => return None,
        };
        let m1 = self.height_to_stroke(paddle);
        let kd = k * d;
        Some(h * h / (32.0 * d * f) * (3.0 * kd.cosh() / kd.sinh().powi(3) - 2.0 / m1))
    }

    /// Breaking and validity warnings for this wave (empty when none applies).
    pub fn warnings(&self, order: u8) -> Vec<String> {
        let (k, d, h) = (self.k, self.depth, self.height);
        let l = self.wavelength();
        let mut w = Vec::new();
        let miche = 0.142 * (k * d).tanh() * l;
        if h > miche {
            w.push(format!(
                "H = {h} m exceeds the Miche breaking limit 0.142 L tanh kd = {miche:.4} m: the wave breaks"
            ));
        }
        if h > 0.78 * d {
            w.push(format!(
                "H/d = {:.3} exceeds McCowan's breaking limit 0.78: the wave breaks",
                h / d
            ));
        }
        let ursell = h * l * l / d.powi(3);
        let madsen = 8.0 * PI * PI / 3.0;
        if order >= 2 && ursell >= madsen {
            w.push(format!(
                "H L²/d³ = {ursell:.2} is at or above Madsen's limit 8π²/3 = {madsen:.2} for 2nd-order \
                 wave generation: a stream-function (cnoidal) wave fits better"
            ));
        }
        w
    }
}

/// One wave of a record by zero up-crossing: its first up-crossing, period and height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndividualWave {
    pub t0: f64,
    pub period: f64,
    /// Highest minus lowest sample between its up-crossings.
    pub height: f64,
}

/// The individual waves of a record (t, η) by zero up-crossing about `level` (up-crossing
/// instants interpolated between samples; one wave per pair of consecutive up-crossings).
pub fn zero_up_crossing_waves(samples: &[(f64, f64)], level: f64) -> Vec<IndividualWave> {
    let ups: Vec<(usize, f64)> = samples
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0].1 < level && w[1].1 >= level)
        .map(|(i, w)| (i, w[0].0 + (w[1].0 - w[0].0) * (level - w[0].1) / (w[1].1 - w[0].1)))
        .collect();
    ups.windows(2)
        .map(|pair| {
            let ((i0, t0), (i1, t1)) = (pair[0], pair[1]);
            let seg = &samples[i0..=i1];
            let hi = seg.iter().fold(f64::NEG_INFINITY, |m, s| m.max(s.1));
            let lo = seg.iter().fold(f64::INFINITY, |m, s| m.min(s.1));
            IndividualWave {
                t0,
                period: t1 - t0,
                height: hi - lo,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    /// `shared/reference/wave_checks.md`: L to the digits given there.
    #[test]
    fn dispersion_matches_the_hand_table() {
        for (t, d, l, kd) in [
            (1.2, 0.4, 1.936, 1.298),
            (2.0, 0.7, 4.624, 0.951),
            (1.0, 0.5, 1.513, 2.076),
            (1.3, 0.266, 1.8774, 0.8902),
        ] {
            let k = wavenumber(t, d, G);
            assert!(
                (2.0 * PI / k - l).abs() <= 6e-4,
                "T {t} d {d}: L {} vs {l}",
                2.0 * PI / k
            );
            assert!((k * d - kd).abs() <= 6e-4, "T {t} d {d}: kd {} vs {kd}", k * d);
            // The dispersion relation itself to 1e-12.
            let w = 2.0 * PI / t;
            assert!((G * k * (k * d).tanh() - w * w).abs() <= 1e-12 * w * w);
        }
    }

    /// Deep and shallow limits: L → g T²/2π and c → sqrt(g d).
    #[test]
    fn dispersion_limits() {
        let deep = RegularWave::new(100.0, 2.0, 0.1, G);
        assert!((deep.wavelength() - G * 4.0 / (2.0 * PI)).abs() < 1e-9);
        let shallow = RegularWave::new(0.01, 100.0, 0.001, G);
        assert!((shallow.celerity() / (G * 0.01).sqrt() - 1.0).abs() < 1e-4);
        assert!((shallow.group_celerity() / shallow.celerity() - 1.0).abs() < 1e-4);
    }

    /// wave_checks.md: d 0.266, T 1.3, H 0.1 → H/S 0.87961, S 0.113686 m (DualSPHysics 4.2 too).
    #[test]
    fn piston_biesel_matches_the_hand_value() {
        let w = RegularWave::new(0.266, 1.3, 0.1, G);
        assert!((w.height_to_stroke(Paddle::Piston) - 0.87961).abs() < 5e-6);
        assert!((w.stroke(Paddle::Piston) - 0.113686).abs() < 5e-7);
    }

    /// A flap hinged on the bed: the general form at l = 0 equals the closed form of docs/physics.md,
    /// and in deep water a flap makes the same wave as a piston (H/S → 2).
    #[test]
    fn flap_biesel_limits() {
        let w = RegularWave::new(0.5, 1.4, 0.05, G);
        let kd = w.k * w.depth;
        let closed = 4.0 * kd.sinh() * (kd * kd.sinh() - kd.cosh() + 1.0) / (kd * ((2.0 * kd).sinh() + 2.0 * kd));
        assert!((w.height_to_stroke(Paddle::Flap { hinge: 0.0 }) - closed).abs() < 1e-12);
        let deep = RegularWave::new(10.0, 1.0, 0.05, G);
        assert!((deep.height_to_stroke(Paddle::Piston) - 2.0).abs() < 1e-6);
        // Flap on the bed, kd ≫ 1: H/S → 2 (1 − 1/kd).
        let kd = deep.k * deep.depth;
        assert!((deep.height_to_stroke(Paddle::Flap { hinge: 0.0 }) - 2.0 * (1.0 - 1.0 / kd)).abs() < 1e-6);
    }

    /// In deep water the second harmonic is k a²/2 (a = H/2), as Stokes found; and
    /// warnings fire at the limits.
    #[test]
    fn stokes_second_order_and_warnings() {
        let w = RegularWave::new(50.0, 1.0, 0.1, G);
        // Deep water: the second harmonic has amplitude k a²/2 = k H²/8.
        let a2 = w.eta2(0.0) - w.eta1(0.0);
        assert!((a2 - w.k * 0.01 / 8.0).abs() < 1e-9);
        assert!(w.warnings(2).is_empty());
        let steep = RegularWave::new(0.3, 3.0, 0.25, G);
        let msgs = steep.warnings(2);
        assert!(msgs.iter().any(|m| m.contains("McCowan")), "{msgs:?}");
        assert!(msgs.iter().any(|m| m.contains("Madsen")), "{msgs:?}");
        assert!(
            RegularWave::new(1.0, 1.0, 0.3, G)
                .warnings(1)
                .iter()
                .any(|m| m.contains("Miche"))
        );
    }

    #[test]
    fn zero_up_crossings_split_a_sine_into_its_waves() {
        let samples: Vec<(f64, f64)> = (0..=1000)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t, 0.3 + 0.05 * (2.0 * std::f64::consts::PI * (t - 0.123) / 2.5).sin())
            })
            .collect();
        let w = zero_up_crossing_waves(&samples, 0.3);
        // Up-crossings at t = 0.123, 2.623, 5.123, 7.623: three waves.
        assert_eq!(w.len(), 3, "{w:?}");
        for x in &w {
            assert!((x.period - 2.5).abs() < 1e-6 && (x.height - 0.1).abs() < 1e-5, "{x:?}");
        }
    }
}
