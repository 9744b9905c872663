//! Multi-layer pistons (DualSPHysics's `<special><mlayerpistons>`; Altomare, Suzuki, Domínguez,
//! Crespo & Gómez-Gesteira 2015, "Coupling between SWASH and SPH for real coastal problems",
//! 10th SPHERIC workshop): a piston whose particles do not move as one body but each with the
//! horizontal velocity an external model (SWASH) gives at its height, so that the piston
//! reproduces the model's flow through a vertical section.
//!
//! A series gives, at times t_j, the model's layers: their heights z_ij (in the scene's frame,
//! `incz` added) and velocities u_ij. At a height z the velocity of row j is the layers'
//! linear interpolation in z (held at the lowest and highest layer's value beyond them); between
//! rows it is linear in time (held before the first row and after the last). A particle at rest
//! at (x₀, y, z₀) moves along x with
//!
//!   u(t) = Σ_k w_k u_k(z₀, t + τ_k),   x(t) = x₀ + Σ_k w_k ∫₀ᵗ u_k(z₀, t' + τ_k) dt',
//!
//! one series for `piston1d` (w = 1), or the `veldata` series of a `piston2d` at positions y_k,
//! w_k the linear weights of the particle's y between the two nearest (held beyond the ends);
//! τ_k is a series' `timedataini` (the series is read from that time on). The integral is
//! exact for the piecewise-linear u (trapezoids), so the position never drifts from the velocity.
//! `smooth` (`smoothz`) averages each row's profile over the 2s + 1 nearest particle levels
//! (surfzone's reading of DualSPHysics's "smooth motion level").

use glam::{DVec3, Vec3};
use std::collections::BTreeMap;

/// One velocity series: the layers' heights and velocities at each time.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct LayerSeries {
    /// Where along y the series applies (`piston2d`'s `posy`; 0 for `piston1d`).
    pub y: f64,
    /// The series' time at the run's start (`timedataini`).
    pub offset: f64,
    pub times: Vec<f64>,
    /// Per row, the layers' heights (increasing) and velocities.
    pub z: Vec<Vec<f64>>,
    pub u: Vec<Vec<f64>>,
}

impl LayerSeries {
    /// Row j's velocity at height z.
    pub fn row_velocity(&self, j: usize, z: f64) -> f64 {
        let (zs, us) = (&self.z[j], &self.u[j]);
        let k = zs.partition_point(|&zk| zk <= z);
        if k == 0 {
            us[0]
        } else if k == zs.len() {
            us[k - 1]
        } else {
            let s = (z - zs[k - 1]) / (zs[k] - zs[k - 1]);
            us[k - 1] + s * (us[k] - us[k - 1])
        }
    }
}

/// A multi-layer piston as the scene gives it.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct MlPistonDef {
    pub mkbound: u16,
    /// One series (`piston1d`) or several along y, increasing (`piston2d`).
    pub series: Vec<LayerSeries>,
    /// Levels each side of the moving average over the particles' heights (0: none).
    pub smooth: u32,
}

/// A level's velocity and its integral at each row of a series.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
struct LevelTrack {
    u: Vec<f64>,
    /// ∫ u from the first row's time to row j's.
    cum: Vec<f64>,
}

impl LevelTrack {
    /// u and ∫ u from the first row, at series time τ.
    fn at(&self, times: &[f64], tau: f64) -> (f64, f64) {
        let n = times.len();
        if tau <= times[0] {
            return (self.u[0], (tau - times[0]) * self.u[0]);
        }
        if tau >= times[n - 1] {
            return (self.u[n - 1], self.cum[n - 1] + (tau - times[n - 1]) * self.u[n - 1]);
        }
        let j = times.partition_point(|&t| t <= tau) - 1;
        let s = (tau - times[j]) / (times[j + 1] - times[j]);
        let u = self.u[j] + s * (self.u[j + 1] - self.u[j]);
        (u, self.cum[j] + 0.5 * (tau - times[j]) * (self.u[j] + u))
    }
}

/// A particle of the piston: its rest x, its level, and its series' weights.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
struct Slot {
    x0: f64,
    level: usize,
    weights: Vec<(usize, f64)>,
}

/// A multi-layer piston in a run: its particles (by id) and each level's track per series.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct MlPiston {
    pub mk: u16,
    slots: BTreeMap<u32, Slot>,
    /// Per series, its times and each level's track.
    times: Vec<Vec<f64>>,
    offsets: Vec<f64>,
    tracks: Vec<Vec<LevelTrack>>,
}

/// The weights of the series at `y` (series sorted by y): the two nearest, linear; held
/// beyond the ends.
fn y_weights(ys: &[f64], y: f64) -> Vec<(usize, f64)> {
    let n = ys.len();
    if n == 1 || y <= ys[0] {
        return vec![(0, 1.0)];
    }
    if y >= ys[n - 1] {
        return vec![(n - 1, 1.0)];
    }
    let k = ys.partition_point(|&v| v <= y);
    let s = (y - ys[k - 1]) / (ys[k] - ys[k - 1]);
    vec![(k - 1, 1.0 - s), (k, s)]
}

impl MlPiston {
    /// The piston of `def` over its particles `(id, rest position)`, whose mk is `mk`; `dp`
    /// groups their heights into levels.
    pub fn new(def: &MlPistonDef, mk: u16, particles: &[(u32, DVec3)], dp: f64) -> MlPiston {
        // Levels: the particles' distinct heights (to a hundredth of dp).
        let mut levels: Vec<f64> = Vec::new();
        let key = |z: f64| (z / (0.01 * dp)).round();
        let mut sorted: Vec<f64> = particles.iter().map(|(_, p)| p.z).collect();
        sorted.sort_by(f64::total_cmp);
        for z in sorted {
            if levels.last().is_none_or(|&l| key(l) != key(z)) {
                levels.push(z);
            }
        }
        let ys: Vec<f64> = def.series.iter().map(|s| s.y).collect();
        let slots = particles
            .iter()
            .map(|&(id, p)| {
                let level = levels.partition_point(|&l| key(l) < key(p.z)).min(levels.len() - 1);
                (
                    id,
                    Slot {
                        x0: p.x,
                        level,
                        weights: y_weights(&ys, p.y),
                    },
                )
            })
            .collect();
        let s = def.smooth as usize;
        let tracks = def
            .series
            .iter()
            .map(|series| {
                let rows = series.times.len();
                // Each row's profile at the levels, smoothed over 2s + 1 levels.
                let raw: Vec<Vec<f64>> = (0..rows)
                    .map(|j| levels.iter().map(|&z| series.row_velocity(j, z)).collect())
                    .collect();
                let smooth: Vec<Vec<f64>> = raw
                    .iter()
                    .map(|row| {
                        (0..levels.len())
                            .map(|l| {
                                let (a, b) = (l.saturating_sub(s), (l + s).min(levels.len() - 1));
                                row[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
                            })
                            .collect()
                    })
                    .collect();
                (0..levels.len())
                    .map(|l| {
                        let u: Vec<f64> = smooth.iter().map(|row| row[l]).collect();
                        let mut cum = vec![0.0; rows];
                        for j in 1..rows {
                            cum[j] = cum[j - 1] + 0.5 * (series.times[j] - series.times[j - 1]) * (u[j] + u[j - 1]);
                        }
                        LevelTrack { u, cum }
                    })
                    .collect()
            })
            .collect();
        MlPiston {
            mk,
            slots,
            times: def.series.iter().map(|s| s.times.clone()).collect(),
            offsets: def.series.iter().map(|s| s.offset).collect(),
            tracks,
        }
    }

    /// The x displacement from rest and the x velocity of particle `id` at time t (None: not
    /// one of the piston's).
    pub fn motion_of(&self, id: u32, t: f64) -> Option<(f64, f64)> {
        self.slots.get(&id).map(|slot| self.slot_motion(slot, t))
    }

    /// A particle's x displacement from rest and x velocity at time t.
    fn slot_motion(&self, slot: &Slot, t: f64) -> (f64, f64) {
        let (mut x, mut u) = (0.0, 0.0);
        for &(k, w) in &slot.weights {
            let track = &self.tracks[k][slot.level];
            let (times, off) = (&self.times[k], self.offsets[k]);
            let (uk, ck) = track.at(times, t + off);
            let (_, c0) = track.at(times, off);
            x += w * (ck - c0);
            u += w * uk;
        }
        (x, u)
    }

    /// Places the piston's particles for time t: x at rest plus the displacement, velocity
    /// along x.
    pub fn place(&self, t: f64, idp: &[u32], mk: &[u16], pos: &mut [DVec3], vel: &mut [Vec3]) {
        for i in 0..idp.len() {
            if mk[i] != self.mk {
                continue;
            }
            if let Some(slot) = self.slots.get(&idp[i]) {
                let (dx, u) = self.slot_motion(slot, t);
                pos[i].x = slot.x0 + dx;
                vel[i] = Vec3::new(u as f32, 0.0, 0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(y: f64, offset: f64) -> LayerSeries {
        // Two layers at z = 0.1 and 0.3; u rises linearly in time at each, twice as fast above.
        let times = vec![0.0, 1.0, 2.0];
        LayerSeries {
            y,
            offset,
            times: times.clone(),
            z: vec![vec![0.1, 0.3]; 3],
            u: times.iter().map(|&t| vec![t, 2.0 * t]).collect(),
        }
    }

    /// Between the layers u is linear in z; in time linear between rows and held after; the
    /// displacement is the exact integral (u = t below: x = t²/2), and held u integrates on.
    #[test]
    fn velocity_and_displacement_follow_the_series() {
        let def = MlPistonDef {
            mkbound: 1,
            series: vec![series(0.0, 0.0)],
            smooth: 0,
        };
        let parts = [
            (7, DVec3::new(1.0, 0.0, 0.1)),
            (8, DVec3::new(1.0, 0.0, 0.2)),
            (9, DVec3::new(1.0, 0.0, 0.5)),
        ];
        let p = MlPiston::new(&def, 3, &parts, 0.1);
        let (x, u) = p.motion_of(7, 1.5).unwrap();
        assert!((u - 1.5).abs() < 1e-12 && (x - 1.125).abs() < 1e-12, "{x} {u}");
        let (_, u) = p.motion_of(8, 1.0).unwrap();
        assert!((u - 1.5).abs() < 1e-12);
        let (x, u) = p.motion_of(9, 3.0).unwrap();
        // Above the top layer: u = 2t to t = 2 (x = 4), then held at 4 for 1 s.
        assert!((u - 4.0).abs() < 1e-12 && (x - 8.0).abs() < 1e-12, "{x} {u}");
        assert!(p.motion_of(10, 1.0).is_none());
    }

    /// A series read from its time offset on moves the piston from rest at the run's start;
    /// two series along y are blended by the particle's y.
    #[test]
    fn offsets_and_y_weights() {
        let def = MlPistonDef {
            mkbound: 1,
            series: vec![series(0.0, 1.0), series(2.0, 0.0)],
            smooth: 0,
        };
        let parts = [(1, DVec3::new(0.0, 0.5, 0.1))];
        let p = MlPiston::new(&def, 3, &parts, 0.1);
        let (x, u) = p.motion_of(1, 0.0).unwrap();
        assert_eq!(x, 0.0);
        assert!((u - 0.75 * 1.0).abs() < 1e-12, "{u}");
        let (x, _) = p.motion_of(1, 0.5).unwrap();
        // Series 0 from τ = 1 to 1.5 (∫ t = 0.625), series 1 from 0 to 0.5 (0.125).
        assert!((x - (0.75 * 0.625 + 0.25 * 0.125)).abs() < 1e-12, "{x}");
    }
}
