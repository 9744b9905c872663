//! A wavemaker's stroke in time: the harmonics of a piston's motion (`PaddleMotion`), and a
//! flap's rotation about its hinge that makes that stroke at the still water level
//! (`FlapMotion`).

use super::paddle::PaddleDef;
use glam::DVec3;

/// One harmonic of a paddle's stroke: A sin(ωτ + φ).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

/// A piston wavemaker's motion along `dir`, τ after it starts:
/// X(τ) = R(τ/τ_r) Σ A_i sin(ω_i τ + φ_i) − X(0), with the ramp R(s) = 6s² − 8s³ + 3s⁴ for
/// s < 1 (1 after; 1 throughout without a ramp), whose slope is 0 at both ends. A regular wave
/// has one harmonic (A = gain·S/2 from Biesel) and, at 2nd order, Madsen's at 2ω and 2φ; an
/// irregular sea one per component. Measured from the start (−X(0)), as DualSPHysics's
/// sinusoids, so a phase makes no jump.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct PaddleMotion {
    pub dir: DVec3,
    pub harmonics: Vec<Harmonic>,
    /// Ramp duration (s); 0: none.
    pub ramp: f64,
}

impl PaddleMotion {
    /// The ramp R and its rate dR/dτ, τ after the start.
    pub fn ramp_at(&self, tau: f64) -> (f64, f64) {
        if self.ramp > 0.0 && tau < self.ramp {
            let s = tau / self.ramp;
            (
                s * s * (6.0 - 8.0 * s + 3.0 * s * s),
                12.0 * s * (1.0 - s) * (1.0 - s) / self.ramp,
            )
        } else {
            (1.0, 0.0)
        }
    }

    /// Stroke position (along `dir`, not yet relative to the start) and its rate, τ after start.
    fn stroke(&self, tau: f64) -> (f64, f64) {
        let (r, dr) = self.ramp_at(tau);
        let (mut x, mut v) = (0.0, 0.0);
        for h in &self.harmonics {
            let (s, c) = (h.omega * tau + h.phase).sin_cos();
            x += h.amplitude * s;
            v += h.amplitude * h.omega * c;
        }
        (r * x, dr * x + r * v)
    }

    /// Displacement from the position at the start, and velocity, τ after the start.
    pub fn eval(&self, tau: f64) -> (DVec3, DVec3) {
        let (x, v) = self.stroke(tau);
        let (x0, _) = self.stroke(0.0);
        (self.dir * (x - x0), self.dir * v)
    }
}

/// A flap's rotation about its hinge: the stroke X(τ) of its face at the still water level (a
/// [`PaddleMotion`] along x, from `start` until `finish`, then held), made by turning
/// θ = atan(X/lever) about the axis through `point` along unit `axis`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct FlapMotion {
    pub point: DVec3,
    pub axis: DVec3,
    pub lever: f64,
    pub stroke: PaddleMotion,
    pub start: f64,
    pub finish: Option<f64>,
}

impl FlapMotion {
    /// The rotation of a flap wavemaker (None for a piston).
    pub fn of_paddle(w: &PaddleDef) -> Option<FlapMotion> {
        let h = w.flap.as_ref()?;
        Some(FlapMotion {
            point: h.axis0,
            axis: (h.axis1 - h.axis0).normalize(),
            lever: h.lever,
            stroke: PaddleMotion {
                dir: DVec3::X,
                ..w.motion.clone()
            },
            start: w.start,
            finish: w.finish,
        })
    }

    /// The stroke at the still water level and its rate at time t.
    pub fn stroke_at(&self, t: f64) -> (f64, f64) {
        if t <= self.start {
            return (0.0, 0.0);
        }
        let (t, moving) = match self.finish {
            Some(f) if t >= f => (f, false),
            _ => (t, true),
        };
        let (x, v) = self.stroke.eval(t - self.start);
        (x.x, if moving { v.x } else { 0.0 })
    }

    /// The angle for a stroke `x` at the still water level and the angular velocity for a
    /// stroke rate `v` there.
    pub fn angle(&self, x: f64, v: f64) -> (f64, f64) {
        let l = self.lever;
        ((x / l).atan(), v * l / (l * l + x * x))
    }
}
