//! Relaxation zones (DualSPHysics's `<special><relaxationzones>`; Altomare, Domínguez, Crespo,
//! González-Cao, Suzuki, Gómez-Gesteira & Troch 2017, "Long-crested wave generation and
//! absorption for SPH-based DualSPHysics model", Coastal Engineering 127, 37–54): after each
//! step the fluid's velocity inside a zone is blended toward a target velocity,
//!
//!   v_c ← f_c v_T,c + (1 − f_c) v_c,   f_c = C_c · F(s),
//!
//! so the zone makes the waves (or the current) it is given and absorbs whatever else reaches
//! it. s ∈ [−1, 1] is the signed distance from the zone's centre plane over its half width;
//! outside that nothing changes. The weight across the zone (Altomare et al. 2017, eq. 13) is
//!
//!   F(s) = [tanh((s + ψ)β) − tanh((s − ψ)β) − F₁] / [2 tanh(ψβ) − F₁],
//!   F₁ = tanh((1 + ψ)β) − tanh((1 − ψ)β),
//!
//! 1 at the centre and 0 at both edges (`<function psi beta>`, 0.9 and 1 by default). The
//! strength per step is C_c = coefdir_c · min(1, coefdt · dt) (`<coefdt>` 1000 by default: a
//! tenth of the way a step at dt = 1e-4 s; coefdt 0 applies the full weight each step); the
//! clamp at 1 is surfzone's: a blend beyond the target would overshoot it.
//!
//! Targets:
//! - **Regular waves** (`rzwaves_regular`): Airy or Stokes 2nd-order velocities (`waves`,
//!   [`crate::waves::RegularWave::velocity1`], `u2`, `w2`) at phase θ = k(x − x_c) − ωτ − φπ,
//!   τ the time since `start`, z measured from `swl`, ramped over `ramp` periods by the
//!   wavemakers' ramp R(s) = 6s² − 8s³ + 3s⁴.
//! - **Irregular waves** (`rzwaves_spectrum`): the linear velocities of the same sea the
//!   spectral wavemakers build ([`crate::waves::irregular::IrregularSea`]; with `waveorder` 2
//!   its bound long waves' too), ramped over `ramptime` seconds.
//! - **A uniform current** (`rz_uniform`): v(τ) along a direction, in an oriented box (the
//!   weight across the box along that direction), constant or interpolated from `velocitytimes`.
//!
//! With `driftcorrection` c > 0 the waves' horizontal target has c times their Stokes drift
//! taken off, ū_s(z) = Σ a_i² ω_i k_i cosh 2k_i(z + d) / (2 sinh² k_i d) (Dean & Dalrymple 1991,
//! §7.4; a = H/2 for a regular wave), so that a zone at the end of a closed flume does not drive
//! the mean current the drift's return flow would otherwise need.

use crate::particles::Particles;
use crate::waves::RegularWave;
use crate::waves::irregular::IrregularSea;
use glam::{DQuat, DVec3};
use rayon::prelude::*;

/// One relaxation zone.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct RelaxZone {
    /// When the zone starts acting (s).
    pub start: f64,
    /// How long it acts (s); 0: to the end of the run.
    pub duration: f64,
    /// The blend's rate per second of step (`coefdt`; 0: the full weight every step).
    pub coefdt: f64,
    /// The weight function's ψ and β.
    pub psi: f64,
    pub beta: f64,
    pub target: RelaxTarget,
}

/// What a zone relaxes the fluid toward.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum RelaxTarget {
    /// Long-crested waves along +x in a slab |x − center_x| ≤ half_width.
    Waves {
        center_x: f64,
        half_width: f64,
        /// The still water level z and the depth the waves are computed for.
        swl: f64,
        depth: f64,
        /// Per-component strengths (`coefdir`; y is not relaxed).
        coefdir: DVec3,
        /// Fraction of the Stokes drift taken off the horizontal target.
        drift: f64,
        /// Ramp length (s) from the start; 0: none.
        ramp: f64,
        sea: WaveSource,
    },
    /// A current along `dir` inside an oriented box.
    Uniform {
        domain: OrientedBox,
        /// Unit direction of the current (the box's rotation applied).
        dir: DVec3,
        /// Half the box's extent along `dir`.
        half_width: f64,
        /// The box's centre.
        center: DVec3,
        /// (time, speed) pairs, times increasing; one pair: a constant speed.
        speed: Vec<(f64, f64)>,
    },
}

/// The waves a zone makes.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum WaveSource {
    Regular {
        wave: RegularWave,
        /// 1 (Airy) or 2 (Stokes 2nd order).
        order: u8,
        /// Initial phase φ, in units of π.
        phase: f64,
    },
    Spectrum(IrregularSea),
}

/// A box of `size` from its corner `point`, turned by `rotation` about `pivot` (a point on the
/// rotation's axis).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct OrientedBox {
    pub point: DVec3,
    pub size: DVec3,
    pub pivot: DVec3,
    pub rotation: DQuat,
}

impl OrientedBox {
    /// Coordinates of `x` in the unturned box, from its corner.
    pub fn local(&self, x: DVec3) -> DVec3 {
        self.rotation.inverse() * (x - self.pivot) + self.pivot - self.point
    }

    /// Strictly inside (as DualSPHysics tests its three plane distances).
    pub fn contains(&self, x: DVec3) -> bool {
        let u = self.local(x);
        u.cmpgt(DVec3::ZERO).all() && u.cmplt(self.size).all()
    }

    /// A point of the unturned box's frame (from its corner) in the scene's frame.
    pub fn world(&self, u: DVec3) -> DVec3 {
        self.rotation * (self.point + u - self.pivot) + self.pivot
    }
}

/// The wavemakers' smooth ramp R(s) = 6s² − 8s³ + 3s⁴ over `ramp` seconds (1 after, and
/// throughout when `ramp` is 0).
fn ramp_at(tau: f64, ramp: f64) -> f64 {
    if ramp > 0.0 && tau < ramp {
        let s = (tau / ramp).max(0.0);
        s * s * (6.0 - 8.0 * s + 3.0 * s * s)
    } else {
        1.0
    }
}

/// Linear interpolation in a (time, value) table, held at its ends.
fn interpolate(table: &[(f64, f64)], t: f64) -> f64 {
    match table {
        [] => 0.0,
        [(_, v)] => *v,
        _ => {
            let j = table.partition_point(|&(ti, _)| ti <= t);
            if j == 0 {
                table[0].1
            } else if j == table.len() {
                table[j - 1].1
            } else {
                let ((t0, v0), (t1, v1)) = (table[j - 1], table[j]);
                v0 + (v1 - v0) * (t - t0) / (t1 - t0)
            }
        }
    }
}

impl WaveSource {
    /// Target velocity (u, w) at x from the zone's centre, z from the still water level, τ
    /// after the start, before the ramp; `drift` of the Stokes drift taken off u.
    pub fn velocity(&self, x: f64, z: f64, tau: f64, drift: f64) -> (f64, f64) {
        match self {
            WaveSource::Regular { wave, order, phase } => {
                let theta = wave.k * x - wave.omega * tau - phase * std::f64::consts::PI;
                let (mut u, w) = if *order >= 2 {
                    (wave.u2(theta, z), wave.w2(theta, z))
                } else {
                    wave.velocity1(theta, z)
                };
                if drift != 0.0 {
                    let (k, d) = (wave.k, wave.depth);
                    let a = 0.5 * wave.height;
                    u -= drift * a * a * wave.omega * k * (2.0 * k * (z + d)).cosh() / (2.0 * (k * d).sinh().powi(2));
                }
                (u, w)
            }
            WaveSource::Spectrum(sea) => {
                let (u1, w1) = sea.velocity(x, z, tau);
                let (ub, wb) = sea.velocity_bound(x, z, tau);
                let (mut u, w) = (u1 + ub, w1 + wb);
                if drift != 0.0 {
                    let d = sea.depth;
                    let s: f64 = sea
                        .components
                        .iter()
                        .map(|c| {
                            c.amplitude * c.amplitude * c.omega * c.k * (2.0 * c.k * (z + d)).cosh()
                                / (2.0 * (c.k * d).sinh().powi(2))
                        })
                        .sum();
                    u -= drift * s;
                }
                (u, w)
            }
        }
    }
}

impl RelaxZone {
    /// The weight F(s) across the zone, s the signed distance from its centre over its half
    /// width; 0 outside [−1, 1].
    pub fn weight(&self, s: f64) -> f64 {
        if !(-1.0..=1.0).contains(&s) {
            return 0.0;
        }
        let (a, b) = (self.psi, self.beta);
        let f1 = ((1.0 + a) * b).tanh() - ((1.0 - a) * b).tanh();
        let top = ((s + a) * b).tanh() - ((s - a) * b).tanh() - f1;
        let bottom = 2.0 * (a * b).tanh() - f1;
        (top / bottom).clamp(0.0, 1.0)
    }

    /// Whether the zone acts at time t.
    pub fn active_at(&self, t: f64) -> bool {
        t >= self.start && (self.duration <= 0.0 || t <= self.start + self.duration)
    }

    /// The blend's strength for a step of dt (before the per-component factors).
    pub fn strength(&self, dt: f64) -> f64 {
        if self.coefdt > 0.0 {
            (self.coefdt * dt).min(1.0)
        } else {
            1.0
        }
    }

    /// The blend factors per component and the target velocity at `x`, time t (after the
    /// step), for a step of dt; None where the zone does not act.
    pub fn blend_at(&self, x: DVec3, t: f64, dt: f64) -> Option<(DVec3, DVec3)> {
        let tau = t - self.start;
        match &self.target {
            RelaxTarget::Waves {
                center_x,
                half_width,
                swl,
                coefdir,
                drift,
                ramp,
                sea,
                ..
            } => {
                let f = self.weight((x.x - center_x) / half_width);
                if f == 0.0 {
                    return None;
                }
                let r = ramp_at(tau, *ramp);
                let (u, w) = sea.velocity(x.x - center_x, x.z - swl, tau, *drift);
                let c = *coefdir * (f * self.strength(dt));
                Some((DVec3::new(c.x, 0.0, c.z), DVec3::new(u * r, 0.0, w * r)))
            }
            RelaxTarget::Uniform {
                domain,
                dir,
                half_width,
                center,
                speed,
            } => {
                if !domain.contains(x) {
                    return None;
                }
                let f = self.weight((x - *center).dot(*dir) / half_width);
                if f == 0.0 {
                    return None;
                }
                let c = f * self.strength(dt);
                Some((DVec3::splat(c), *dir * interpolate(speed, tau)))
            }
        }
    }
}

/// Relaxes the fluid's velocities toward the zones' targets after a step of `dt` that ended at
/// time `t`, zone after zone (as DualSPHysics applies them, after damping).
pub fn apply(zones: &[RelaxZone], p: &mut Particles, t: f64, dt: f64) {
    if !zones.iter().any(|z| z.active_at(t)) {
        return;
    }
    let (pos, kind) = (&p.pos, &p.kind);
    p.vel
        .par_iter_mut()
        .enumerate()
        .with_min_len(4096)
        .filter(|(i, _)| kind[*i].is_fluid())
        .for_each(|(i, v)| {
            for z in zones.iter().filter(|z| z.active_at(t)) {
                if let Some((c, target)) = z.blend_at(pos[i], t, dt) {
                    let old = v.as_dvec3();
                    *v = (c * target + (DVec3::ONE - c) * old).as_vec3();
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn waves(order: u8) -> RelaxZone {
        RelaxZone {
            start: 0.0,
            duration: 0.0,
            coefdt: 1000.0,
            psi: 0.9,
            beta: 1.0,
            target: RelaxTarget::Waves {
                center_x: 1.0,
                half_width: 0.5,
                swl: 0.7,
                depth: 0.7,
                coefdir: DVec3::new(1.0, 0.0, 1.0),
                drift: 0.0,
                ramp: 0.0,
                sea: WaveSource::Regular {
                    wave: RegularWave::new(0.7, 2.0, 0.1, 9.81),
                    order,
                    phase: 0.0,
                },
            },
        }
    }

    /// F is 1 at the centre, 0 at both edges and outside, symmetric, and falls monotonically.
    #[test]
    fn weight_shape() {
        let z = waves(1);
        assert!((z.weight(0.0) - 1.0).abs() < 1e-12);
        assert!(z.weight(1.0).abs() < 1e-12 && z.weight(-1.0).abs() < 1e-12);
        assert_eq!(z.weight(1.01), 0.0);
        let mut last = 1.0;
        for i in 1..=20 {
            let s = i as f64 / 20.0;
            let f = z.weight(s);
            assert!((f - z.weight(-s)).abs() < 1e-12);
            assert!(f <= last + 1e-15, "F({s}) = {f} rose from {last}");
            last = f;
        }
    }

    /// At the centre with coefdt 0 the fluid takes the wave's Airy velocity; half of it with a
    /// strength of one half; nothing outside the slab.
    #[test]
    fn blend_reaches_the_target() {
        let mut z = waves(1);
        z.coefdt = 0.0;
        let wave = RegularWave::new(0.7, 2.0, 0.1, 9.81);
        let t = 0.3;
        let x = DVec3::new(1.0, 0.0, 0.5);
        let (c, v) = z.blend_at(x, t, 1e-4).unwrap();
        let (u, w) = wave.velocity1(-wave.omega * t, 0.5 - 0.7);
        assert!((c.x - 1.0).abs() < 1e-12 && (c.z - 1.0).abs() < 1e-12 && c.y == 0.0);
        assert!((v.x - u).abs() < 1e-12 && (v.z - w).abs() < 1e-12);
        z.coefdt = 5000.0;
        let (c, _) = z.blend_at(x, t, 1e-4).unwrap();
        assert!((c.x - 0.5).abs() < 1e-12);
        assert!(z.blend_at(DVec3::new(1.6, 0.0, 0.5), t, 1e-4).is_none());
    }

    /// The drift taken off a regular wave is its Stokes drift (H²ωk cosh 2k(z+d) / 8 sinh² kd).
    #[test]
    fn drift_correction_is_the_stokes_drift() {
        let wave = RegularWave::new(0.7, 2.0, 0.1, 9.81);
        let src = WaveSource::Regular {
            wave,
            order: 1,
            phase: 0.0,
        };
        let z = -0.3;
        let (u0, _) = src.velocity(0.2, z, 1.1, 0.0);
        let (u1, _) = src.velocity(0.2, z, 1.1, 1.0);
        let (k, d, h) = (wave.k, wave.depth, wave.height);
        let us = h * h * wave.omega * k * (2.0 * k * (z + d)).cosh() / (8.0 * (k * d).sinh().powi(2));
        assert!(((u0 - u1) - us).abs() < 1e-12);
    }

    /// A box turned 90° about a vertical axis through its corner holds the points it should,
    /// and the uniform target follows the speed table.
    #[test]
    fn uniform_box_and_speed_table() {
        let domain = OrientedBox {
            point: DVec3::ZERO,
            size: DVec3::new(2.0, 1.0, 1.0),
            pivot: DVec3::ZERO,
            rotation: DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2),
        };
        assert!(domain.contains(DVec3::new(-0.5, 1.5, 0.5)));
        assert!(!domain.contains(DVec3::new(1.5, 0.5, 0.5)));
        let table = [(0.0, 0.0), (2.0, 0.5), (4.0, 0.0)];
        assert!((interpolate(&table, 1.0) - 0.25).abs() < 1e-12);
        assert_eq!(interpolate(&table, 9.0), 0.0);
        assert_eq!(interpolate(&table, -1.0), 0.0);
        let dir = DVec3::Y;
        let z = RelaxZone {
            start: 1.0,
            duration: 0.0,
            coefdt: 0.0,
            psi: 0.9,
            beta: 1.0,
            target: RelaxTarget::Uniform {
                center: domain.world(domain.size * 0.5),
                domain,
                dir,
                half_width: 1.0,
                speed: table.to_vec(),
            },
        };
        assert!(!z.active_at(0.5));
        let (c, v) = z.blend_at(DVec3::new(-0.5, 1.0, 0.5), 2.0, 1e-4).unwrap();
        assert!((c.x - 1.0).abs() < 1e-12);
        assert!((v - DVec3::new(0.0, 0.25, 0.0)).length() < 1e-12);
    }
}
