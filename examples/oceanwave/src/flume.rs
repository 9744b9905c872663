//! The stub's numerical flume in its own frame x (m): a generation zone at the seaward end
//! relaxing toward the incident wave (and so absorbing what comes back), the free domain with
//! the gauges, the coupling interface at `interface_x`, the SPH footprint beyond it, and an
//! absorption zone at the far end.
//!
//! Two-way, the footprint is where SPH's feedback is assimilated (docs/coupling.md): once per
//! window, at the window's start, η ← η + W (η_SPH − η) and φ̃ ← φ̃ + W (φ̃_SPH − φ̃), with
//! ∂x φ̃_SPH = u_s (the linear form of u_s + η_x w_s) integrated from the first feedback point,
//! where φ̃_SPH takes the model's own value, and W rising smoothly from 0 at the interface to 1
//! a `blend` length into the footprint. Waves reflected inside the SPH box so enter the model
//! and leave through its generation zone.
//!
//! ```text
//!  0 ── generation ── 2L ── gauges ── interface ── footprint ── absorption ── end
//! ```

use crate::model::{Model, wavenumber};
use crate::relax::{Incident, Zone};

/// How the flume is laid out and driven.
#[derive(Debug, Clone, PartialEq)]
pub struct FlumeConfig {
    pub g: f64,
    pub depth: f64,
    /// The regular wave's height and period; with `jonswap`, the sea's Hs and Tp.
    pub height: f64,
    pub period: f64,
    /// An irregular sea in place of the regular wave.
    pub jonswap: Option<Jonswap>,
    /// The incident wave's ramp, in periods.
    pub ramp_periods: f64,
    /// Lengths in wavelengths: the generation zone, the free domain between it and the
    /// interface, the footprint beyond the interface, the blend inside the footprint, the
    /// absorption zone.
    pub generation: f64,
    pub free: f64,
    pub footprint: f64,
    pub blend: f64,
    pub absorption: f64,
    pub points_per_wavelength: usize,
    /// Free-surface gauges: name and position relative to the interface (m, negative seaward).
    pub gauges: Vec<(String, f64)>,
}

/// A JONSWAP sea's shape: peak enhancement, component count, phases' seed (Hs and Tp are the
/// config's `height` and `period`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jonswap {
    pub gamma: f64,
    pub components: usize,
    pub seed: u64,
}

impl FlumeConfig {
    /// The coupled demo's flume for a wave: generation 2 L, free 1 L, footprint 1 L (blend
    /// 1 L: the whole footprint), absorption 3 L, 32 points per wavelength; four gauges
    /// 0.2–0.9 L seaward of the interface. The relaxation acts once per step, so a zone is
    /// steeper (and reflects more) the shorter the step: at the demo's 0.01 s steps (T 1.3 s) a
    /// 2 L absorber reflects 2.2 % over the footprint, a 3 L one 0.6 % (the 2 L one 0.9 % at
    /// T/50 steps).
    ///
    /// Why the blend spans the footprint: where SPH's wave differs from the model's (SPH's incident
    /// wave is a few per cent lower at these resolutions), the assimilation changes the model's
    /// wave along the blend, and a change made over a longer distance reflects less.
    ///
    /// History and measurements: `docs/validation/coupled.md` (`standard`).
    pub fn standard(g: f64, depth: f64, height: f64, period: f64) -> FlumeConfig {
        let l = std::f64::consts::TAU / wavenumber(period, depth, g);
        FlumeConfig {
            g,
            depth,
            height,
            period,
            jonswap: None,
            ramp_periods: 2.0,
            generation: 2.0,
            free: 1.0,
            footprint: 1.0,
            blend: 1.0,
            absorption: 3.0,
            points_per_wavelength: 32,
            gauges: [0.9, 0.7, 0.45, 0.2]
                .iter()
                .enumerate()
                .map(|(i, f)| (format!("stub{i}"), -f * l))
                .collect(),
        }
    }

    pub fn wavelength(&self) -> f64 {
        std::f64::consts::TAU / wavenumber(self.period, self.depth, self.g)
    }
}

/// A gauge's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Gauge {
    pub name: String,
    /// Position in the stub's frame.
    pub x: f64,
    pub t: Vec<f64>,
    pub eta: Vec<f64>,
}

/// SPH's feedback along the footprint (positions in the stub's frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    pub x: Vec<f64>,
    pub eta: Vec<f64>,
    pub u_surface: Vec<f64>,
}

#[derive(Clone)]
pub struct Flume {
    pub config: FlumeConfig,
    pub model: Model,
    pub incident: Incident,
    pub interface_x: f64,
    generation: Zone,
    absorption: Zone,
    /// The footprint's assimilation weight: 0 at the interface, 1 a blend length in.
    blend: Zone,
    pub gauges: Vec<Gauge>,
}

impl Flume {
    pub fn new(config: FlumeConfig) -> Flume {
        let l = config.wavelength();
        let interface_x = (config.generation + config.free) * l;
        let end = interface_x + (config.footprint + config.absorption) * l;
        let n = (end / l * config.points_per_wavelength as f64).round() as usize;
        let model = Model::new(n, end, config.depth, config.g);
        let ramp = config.ramp_periods * config.period;
        let incident = match config.jonswap {
            None => Incident::new(config.height, config.period, config.depth, config.g, ramp),
            Some(j) => Incident::jonswap(
                config.height,
                config.period,
                j.gamma,
                config.depth,
                config.g,
                ramp,
                j.components,
                j.seed,
            ),
        };
        let gauges = config
            .gauges
            .iter()
            .map(|(name, x)| Gauge {
                name: name.clone(),
                x: interface_x + x,
                t: Vec::new(),
                eta: Vec::new(),
            })
            .collect();
        Flume {
            generation: Zone {
                inner: config.generation * l,
                outer: 0.0,
            },
            absorption: Zone {
                inner: interface_x + config.footprint * l,
                outer: end,
            },
            blend: Zone {
                inner: interface_x,
                outer: interface_x + config.blend * l,
            },
            config,
            model,
            incident,
            interface_x,
            gauges,
        }
    }

    /// Advances by dt and applies the relaxation zones.
    pub fn step(&mut self, dt: f64) {
        self.model.step(dt);
        let t = self.model.t;
        let inc = &self.incident;
        self.generation.relax(&mut self.model, 1.0, |x| inc.at(x, t));
        self.absorption.relax(&mut self.model, 1.0, |_| (0.0, 0.0));
    }

    /// Records every gauge at the model's time.
    pub fn record(&mut self) {
        let xs: Vec<f64> = self.gauges.iter().map(|g| g.x).collect();
        for (g, e) in self.gauges.iter_mut().zip(self.model.eta_at_points(&xs)) {
            g.t.push(self.model.t);
            g.eta.push(e);
        }
    }

    /// The assimilation weight at x: the blend's smooth rise, then 1 over the rest of the
    /// footprint.
    fn weight(&self, x: f64) -> f64 {
        if x < self.blend.inner {
            0.0
        } else if x >= self.blend.outer {
            1.0
        } else {
            // The blend zone's strength rises from its inner edge (the interface).
            self.blend.strength(x)
        }
    }

    /// Assimilates SPH's feedback over the footprint (see the module's note). Points with a
    /// non-finite value are skipped.
    pub fn assimilate(&mut self, fb: &Feedback) {
        let pts: Vec<(f64, f64, f64)> = (0..fb.x.len())
            .filter(|&i| fb.eta[i].is_finite() && fb.u_surface[i].is_finite())
            .map(|i| (fb.x[i], fb.eta[i], fb.u_surface[i]))
            .collect();
        if pts.len() < 2 {
            return;
        }
        // φ̃_SPH at the points: the model's φ̃ at the first, then ∫ u_s dx (trapezoids).
        let phi0 = interpolate_grid(&self.model.phi, self.model.dx, pts[0].0);
        let mut phi = vec![phi0];
        for w in pts.windows(2) {
            let last = phi[phi.len() - 1];
            phi.push(last + 0.5 * (w[0].2 + w[1].2) * (w[1].0 - w[0].0));
        }
        let (x0, x1) = (pts[0].0, pts[pts.len() - 1].0);
        for j in 0..self.model.n() {
            let x = self.model.x(j);
            if x < x0 || x > x1 {
                continue;
            }
            let w = self.weight(x);
            if w <= 0.0 {
                continue;
            }
            let k = pts.partition_point(|p| p.0 <= x).clamp(1, pts.len() - 1);
            let f = (x - pts[k - 1].0) / (pts[k].0 - pts[k - 1].0);
            let e = pts[k - 1].1 + (pts[k].1 - pts[k - 1].1) * f;
            let p = phi[k - 1] + (phi[k] - phi[k - 1]) * f;
            self.model.eta[j] += w * (e - self.model.eta[j]);
            self.model.phi[j] += w * (p - self.model.phi[j]);
        }
    }
}

/// Linear interpolation of a periodic grid field at x.
fn interpolate_grid(f: &[f64], dx: f64, x: f64) -> f64 {
    let n = f.len();
    let s = (x / dx).rem_euclid(n as f64);
    let i = s.floor() as usize % n;
    let frac = s - s.floor();
    f[i] + (f[(i + 1) % n] - f[i]) * frac
}

#[cfg(test)]
mod tests {
    use super::*;
    use surfzone_engine::waves::reflection;

    /// The stub's own absorber: a regular wave (kh ≈ 1, H/L 0.02) generated at one end and
    /// absorbed at the other reflects below 2 % (Mansard–Funke over the gauges, the last 8
    /// periods of 24). Also at kh ≈ 0.5 and 2.5.
    #[test]
    fn absorber_reflects_below_2_percent() {
        for period in [1.3, 2.4, 0.7] {
            let cfg = FlumeConfig::standard(9.81, 0.3, 0.03, period);
            let mut f = Flume::new(cfg);
            let dt = period / 50.0;
            for _ in 0..24 * 50 {
                f.step(dt);
                f.record();
            }
            let keep = 8 * 50;
            let gs = &f.gauges[..3];
            let x: Vec<f64> = gs.iter().map(|g| g.x).collect();
            let eta: Vec<Vec<f64>> = gs.iter().map(|g| g.eta[g.eta.len() - keep..].to_vec()).collect();
            let r = reflection::separate(&x, &eta, dt, 0.3, 9.81, (Some(0.5 / period), Some(1.5 / period)))
                .expect("separable");
            let (hi, _) = r.regular_heights();
            eprintln!("stub absorber T {period} s: Kr {:.4}, incident H {hi:.5} m", r.kr());
            assert!(r.kr() < 0.02, "T {period}: Kr {:.4}", r.kr());
            assert!((hi - 0.03).abs() < 0.03 * 0.02, "T {period}: incident H {hi}");
        }
    }
}
