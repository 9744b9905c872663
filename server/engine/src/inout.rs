//! Open inlet/outlet boundary zones (DualSPHysics's `<inout>`; Tafuni et al. 2018, Verbrugghe
//! et al. 2019; PHYSICS.md, "Open boundaries"), on the CPU backend.
//!
//! A zone is a plane with an inward normal n (into the fluid) and a tangential extent (a 2D
//! line's length, a 3D box face's two sides). Behind it lies a buffer of `layers` particle
//! layers. For a point r, s = (r − r0)·n is its signed distance from the plane: s ≥ 0 in the
//! fluid, −layers·dp ≤ s < 0 in the buffer.
//!
//! Each step, after the fluid has moved ([`ZoneSet::after_step`]):
//! - buffer particles move with their velocity (kinematically);
//! - a buffer particle that crossed the plane (s ≥ 0) becomes fluid, and a new buffer particle is
//!   created one buffer width behind it (always with `refilling` 0, only below zsurf with 1),
//!   unless another buffer particle of the zone is within dp/2 of that spot;
//! - a buffer particle past the back of the buffer (s < −layers·dp), or out of the zone's
//!   tangential extent, or above zsurf with `remove`, is removed;
//! - fluid that entered the buffer becomes buffer (`inputtreatment` 1), is removed (2) or is
//!   left (0); fluid past the buffer is removed.
//!
//! Before each step's forces ([`ZoneSet::impose`]) every buffer particle gets its zone's velocity
//! and density: imposed (a profile in z over time, hydrostatic from zsurf, ρ0), or extrapolated
//! from the fluid at its ghost node r − 2 s n, mirrored across the plane, by first-order corrected
//! interpolation (the mDBC system) with a Shepard fallback where the system is ill-conditioned.
//! With `absorbing`, the inward-normal velocity becomes u_n − (η_SPH − η_target)·G (G =
//! sqrt(g/d) in shallow water, a piston's ω/F(kd) for a design period: `Absorbing::rate`), η_SPH
//! measured by a gauge `gauge_dist` inside the fluid gauge_dist/c earlier (the travel time of the
//! waves to absorb from the gauge to the plane), from the gauge's first reading of the still
//! water (its offset), and η_target the surface the zone imposes at the
//! gauge then (a series or its wave; none, still water, where zsurf is measured or absent).
//!
//! Across the buffer the waves go on as they would in the sea beyond it: a zone that makes waves
//! takes its wave's surface at each buffer particle's own ξ for the hydrostatic density and the
//! refilling, and a measured zone with `<absorbing>` its gauge's surface delayed by the outgoing
//! waves' travel time to the particle; the correction's excess is delayed likewise
//! ([`ZoneSet::surface_at`], `excess_at`), and where the zone imposes its velocity its buffer
//! particles rise and fall with that surface (`surface_rate`). One flat surface over the whole buffer (as
//! DualSPHysics's own zones have, and keep here) leaves the fluid within 2h of the plane without
//! the wave's slope there, and the plane reflects: on `inout_waves`'s Stokes wave (H/dp 4) the
//! outlet's Kr was 4.0 % at coefh 1.2 and 5.7 % at 1.5 that way, 2.0 % and 0.4 % now
//! (`examples/box_decay`), and `inout_waves --full` (H/dp 8, coefh 1.2) went from H −5.3 %,
//! Kr 5.1 % to −2.5 %, 3.8 %.
//!
//! The data a zone imposes reaches it through [`ZoneInput`] — series from the scene or a file
//! today, the coupling server's samples next — so the physics here never knows the source.

use crate::gauges::measure::Probe;
use crate::nsearch::{CellGrid, CellSort};
use crate::particles::{Kind, Particles};
use crate::sph::eos::Tait;
use crate::sph::kernel::{Kernel, Wendland};
use glam::DVec3;

/// A velocity profile over z: the speed along the zone's inward normal.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// The same speed at every z (`velocity v`).
    Uniform(f64),
    /// The line through (z, v) and (z2, v2) (`velocity2`).
    Linear { v: [f64; 2], z: [f64; 2] },
    /// The parabola through three (z, v) points (`velocity3`).
    Parabolic { v: [f64; 3], z: [f64; 3] },
}

impl Profile {
    pub fn at(&self, z: f64) -> f64 {
        match self {
            Profile::Uniform(v) => *v,
            Profile::Linear { v, z: zz } => v[0] + (v[1] - v[0]) * (z - zz[0]) / (zz[1] - zz[0]),
            Profile::Parabolic { v, z: zz } => {
                // Lagrange through the three points.
                let l = |i: usize, j: usize, k: usize| (z - zz[j]) * (z - zz[k]) / ((zz[i] - zz[j]) * (zz[i] - zz[k]));
                v[0] * l(0, 1, 2) + v[1] * l(1, 0, 2) + v[2] * l(2, 0, 1)
            }
        }
    }

    /// The profile a fraction `f` of the way from `self` to `other` (same shape), value by value.
    fn lerp(&self, other: &Profile, f: f64) -> Profile {
        let mix = |a: f64, b: f64| a + (b - a) * f;
        match (self, other) {
            (Profile::Uniform(a), Profile::Uniform(b)) => Profile::Uniform(mix(*a, *b)),
            (Profile::Linear { v: a, z: za }, Profile::Linear { v: b, z: zb }) => Profile::Linear {
                v: [mix(a[0], b[0]), mix(a[1], b[1])],
                z: [mix(za[0], zb[0]), mix(za[1], zb[1])],
            },
            (Profile::Parabolic { v: a, z: za }, Profile::Parabolic { v: b, z: zb }) => Profile::Parabolic {
                v: [mix(a[0], b[0]), mix(a[1], b[1]), mix(a[2], b[2])],
                z: [mix(za[0], zb[0]), mix(za[1], zb[1]), mix(za[2], zb[2])],
            },
            // Series hold one shape (the reader checks); keep the earlier sample otherwise.
            _ => self.clone(),
        }
    }
}

/// Samples over time, linearly interpolated and clamped at both ends (times increase strictly).
#[derive(Debug, Clone, PartialEq)]
pub struct Series<T> {
    pub samples: Vec<(f64, T)>,
}

impl<T: Clone> Series<T> {
    pub fn constant(v: T) -> Self {
        Series {
            samples: vec![(0.0, v)],
        }
    }

    fn bracket(&self, t: f64) -> (usize, usize, f64) {
        let s = &self.samples;
        let j = s.partition_point(|(ts, _)| *ts <= t);
        if j == 0 {
            (0, 0, 0.0)
        } else if j == s.len() {
            (j - 1, j - 1, 0.0)
        } else {
            let (t0, t1) = (s[j - 1].0, s[j].0);
            (j - 1, j, (t - t0) / (t1 - t0))
        }
    }
}

impl Series<f64> {
    pub fn at(&self, t: f64) -> f64 {
        let (a, b, f) = self.bracket(t);
        self.samples[a].1 + (self.samples[b].1 - self.samples[a].1) * f
    }
}

impl Series<Profile> {
    pub fn at(&self, t: f64) -> Profile {
        let (a, b, f) = self.bracket(t);
        self.samples[a].1.lerp(&self.samples[b].1, f)
    }
}

/// Where a zone's velocity comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum VelocityMode {
    /// A profile along the inward normal, over time (`imposevelocity` modes 0 and 1).
    Imposed(Series<Profile>),
    /// From the fluid at the ghost node (mode 2).
    Extrapolated,
    /// surfzone's `mode="wave"`: the kinematics of a wave entering along the inward normal.
    Wave(Box<WaveZone>),
    /// surfzone's `mode="coupled"`: samples a coupling peer sends, window by window.
    Coupled(Box<CoupledInput>),
    /// DualSPHysics's mode 3 (`gridveldata`): world x and z velocities on an x–z grid over
    /// time, read from a file. The grid's `xi` holds absolute x (not distances from the
    /// plane), its `u` the x velocity; `swl`, `depth` and `eta_xi` are unused.
    Grid(Box<CoupledInput>),
}

/// One time sample of a coupled zone: η at each of the grid's `eta_xi`, u (along the inward
/// normal) and w at each (xi, section, z), xi-major then section-major (index =
/// (i_xi · len(section) + i_section) · len(z) + i_z).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledSample {
    pub t: f64,
    pub eta: Vec<f64>,
    pub u: Vec<f64>,
    pub w: Vec<f64>,
}

/// A zone driven by a coupling peer (COUPLING.md): the grid it declares and the samples
/// received. Values are interpolated linearly in time, clamped at both ends (DualSPHysics's
/// `JSphInOutGridData` rule), and linearly in each of (xi, section, z), clamped to the grid.
///
/// The velocity grid spans the buffer along the normal (`xi`), not only the plane: a wave's
/// phase changes across the buffer (k · layers · dp, 0.25 rad for 8 layers at H/dp 5 and kd 1),
/// and a profile taken at the plane and applied to the whole buffer makes the entering wave a
/// few per cent low (`examples/box_decay.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledInput {
    /// The still water level (z) the peer's η is measured from, and the water depth there.
    pub swl: f64,
    pub depth: f64,
    /// Positions along the zone's first tangent (m from its origin), increasing.
    pub section: Vec<f64>,
    /// Levels (absolute z), increasing.
    pub z: Vec<f64>,
    /// Distances along the inward normal from the plane (negative in the buffer) where u and w
    /// are given, increasing; `[0.0]`: the plane's profile for the whole buffer.
    pub xi: Vec<f64>,
    /// Distances from the plane into the fluid where η is given, increasing (0 first).
    pub eta_xi: Vec<f64>,
    /// The samples received, in time order.
    pub samples: Vec<CoupledSample>,
}

/// Linear interpolation weights of x in the increasing grid `g`, clamped: (i, j, f).
fn grid_weights(g: &[f64], x: f64) -> (usize, usize, f64) {
    let j = g.partition_point(|v| *v <= x);
    if j == 0 {
        (0, 0, 0.0)
    } else if j == g.len() {
        (j - 1, j - 1, 0.0)
    } else {
        (j - 1, j, (x - g[j - 1]) / (g[j] - g[j - 1]))
    }
}

impl CoupledInput {
    /// How long samples are kept behind the newest window (the absorbing gauge's delay reads
    /// into the past).
    const KEEP_S: f64 = 2.0;

    /// Adds a window's samples: their sizes must match the grid, their values be finite and
    /// their times increase. Samples at or after the first new time are replaced (a re-sent
    /// window overrides what it covers); samples older than `KEEP_S` are dropped.
    pub fn push(&mut self, new: Vec<CoupledSample>) -> Result<(), String> {
        let (ne, nu) = (self.eta_xi.len(), self.velocity_len());
        for (k, s) in new.iter().enumerate() {
            if s.eta.len() != ne {
                return Err(format!(
                    "samples[{k}].eta: {} values, the grid has {ne} (eta_xi)",
                    s.eta.len()
                ));
            }
            if s.u.len() != nu {
                return Err(format!(
                    "samples[{k}].u: {} values, the grid has {nu} (xi × section × z)",
                    s.u.len()
                ));
            }
            if !s.w.is_empty() && s.w.len() != nu {
                return Err(format!(
                    "samples[{k}].w: {} values, the grid has {nu} (xi × section × z) or none",
                    s.w.len()
                ));
            }
            for (name, v) in [("eta", &s.eta), ("u", &s.u), ("w", &s.w)] {
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(format!("samples[{k}].{name}[{i}]: {} is not a finite number", v[i]));
                }
            }
            if !s.t.is_finite() || (k > 0 && s.t <= new[k - 1].t) {
                return Err(format!(
                    "samples[{k}].t: times must increase (got {} after {})",
                    s.t,
                    if k > 0 { new[k - 1].t } else { f64::NAN }
                ));
            }
        }
        let Some(first) = new.first().map(|s| s.t) else {
            return Err("no samples".into());
        };
        self.samples.retain(|s| s.t < first && s.t >= first - Self::KEEP_S);
        self.samples.extend(new);
        Ok(())
    }

    /// The number of u (and w) values a sample carries: len(xi) · len(section) · len(z).
    pub fn velocity_len(&self) -> usize {
        self.xi.len() * self.section.len() * self.z.len()
    }

    /// The time span the samples cover.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.samples.first()?.t, self.samples.last()?.t))
    }

    fn time_weights(&self, t: f64) -> Option<(usize, usize, f64)> {
        if self.samples.is_empty() {
            return None;
        }
        let j = self.samples.partition_point(|s| s.t <= t);
        let n = self.samples.len();
        Some(if j == 0 {
            (0, 0, 0.0)
        } else if j == n {
            (n - 1, n - 1, 0.0)
        } else {
            let (a, b) = (self.samples[j - 1].t, self.samples[j].t);
            (j - 1, j, (t - a) / (b - a))
        })
    }

    /// η (above swl) at `xi` from the plane, time t; 0 before any sample.
    pub fn eta(&self, t: f64, xi: f64) -> f64 {
        let Some((a, b, f)) = self.time_weights(t) else {
            return 0.0;
        };
        let (i, j, g) = grid_weights(&self.eta_xi, xi);
        let at = |s: &CoupledSample| s.eta[i] + (s.eta[j] - s.eta[i]) * g;
        let (ea, eb) = (at(&self.samples[a]), at(&self.samples[b]));
        ea + (eb - ea) * f
    }

    /// (u along the normal, w) at `xi` along the normal from the plane, section position `s` and
    /// height z, time t; 0 before any sample.
    pub fn velocity(&self, t: f64, xi: f64, s: f64, z: f64) -> (f64, f64) {
        let Some((a, b, f)) = self.time_weights(t) else {
            return (0.0, 0.0);
        };
        let (k0, k1, fx) = grid_weights(&self.xi, xi);
        let (i0, i1, fs) = grid_weights(&self.section, s);
        let (j0, j1, fz) = grid_weights(&self.z, z);
        let (ns, nz) = (self.section.len(), self.z.len());
        let trilinear = |v: &[f64]| {
            if v.is_empty() {
                return 0.0;
            }
            let at = |k: usize, i: usize, j: usize| v[(k * ns + i) * nz + j];
            let plane = |k: usize| {
                let lo = at(k, i0, j0) + (at(k, i1, j0) - at(k, i0, j0)) * fs;
                let hi = at(k, i0, j1) + (at(k, i1, j1) - at(k, i0, j1)) * fs;
                lo + (hi - lo) * fz
            };
            let (p0, p1) = (plane(k0), plane(k1));
            p0 + (p1 - p0) * fx
        };
        let (sa, sb) = (&self.samples[a], &self.samples[b]);
        let (ua, ub) = (trilinear(&sa.u), trilinear(&sb.u));
        let (wa, wb) = (trilinear(&sa.w), trilinear(&sb.w));
        (ua + (ub - ua) * f, wa + (wb - wa) * f)
    }
}

/// The sea a wave zone makes.
#[derive(Debug, Clone, PartialEq)]
pub enum WaveSea {
    /// A regular wave at order 1 (Airy) or 2 (Stokes), its crest at the plane at t = −phase/ω.
    Regular {
        wave: crate::waves::RegularWave,
        order: u8,
        phase: f64,
    },
    /// A steep regular wave by the stream-function method (`waves::stream`), its crest at the
    /// plane at t = −phase/ω. Its kinematics hold up to the wave's own surface, so none is
    /// taken at the still water level.
    Stream {
        wave: Box<crate::waves::stream::StreamWave>,
        phase: f64,
    },
    /// A linear irregular sea (its components' phases as drawn).
    Irregular(crate::waves::irregular::IrregularSea),
}

impl WaveSea {
    /// The regular wave's period, or the sea's peak period.
    pub fn period(&self) -> f64 {
        match self {
            WaveSea::Regular { wave, .. } => wave.period,
            WaveSea::Stream { wave, .. } => wave.period,
            WaveSea::Irregular(sea) => sea.spectrum.tp,
        }
    }
}

/// A wave entering a zone: the sea, the still water level, a ramp over the first `ramp`
/// seconds, R = ½(1 − cos(π t/ramp)), and whether the waves' mean mass flux is returned.
///
/// Kinematics at a point ξ = (x − x0)·n from the plane (negative in the buffer) and z − swl
/// above the still water level (taken at the still water level above it: the linear
/// kinematics grow without bound there). With `return_current`, the depth-mean return flow
/// that carries the waves' Stokes transport back, M/(ρ d) = g H²/(8 c d) for a regular wave
/// (Σ g a_i²/(2 c_i d) for a sea), is subtracted from the normal velocity, so the zone adds no
/// net mass and the mean level holds (as a flume's closed end does).
#[derive(Debug, Clone, PartialEq)]
pub struct WaveZone {
    pub sea: WaveSea,
    pub g: f64,
    pub swl: f64,
    pub ramp: f64,
    pub return_current: bool,
}

impl WaveZone {
    fn ramp_at(&self, t: f64) -> f64 {
        if self.ramp <= 0.0 || t >= self.ramp {
            1.0
        } else if t <= 0.0 {
            0.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp).cos())
        }
    }

    /// Elevation above the still water level at ξ, time t.
    pub fn eta(&self, xi: f64, t: f64) -> f64 {
        let e = match &self.sea {
            WaveSea::Regular { wave, order, phase } => {
                let th = wave.k * xi - wave.omega * t - phase;
                if *order == 2 { wave.eta2(th) } else { wave.eta1(th) }
            }
            WaveSea::Stream { wave, phase } => wave.surface(stream_x(wave, *phase, xi, t)) - wave.depth,
            WaveSea::Irregular(sea) => sea.eta(xi, t),
        };
        self.ramp_at(t) * e
    }

    /// (normal, vertical) velocity at ξ, height z (absolute), time t.
    pub fn velocity(&self, xi: f64, z: f64, t: f64) -> (f64, f64) {
        let zr = (z - self.swl).min(0.0);
        let (u, w, back) = match &self.sea {
            WaveSea::Regular { wave, order, phase } => {
                let th = wave.k * xi - wave.omega * t - phase;
                let (u, w) = if *order == 2 {
                    (wave.u2(th, zr), wave.w2(th, zr))
                } else {
                    wave.velocity1(th, zr)
                };
                let back = wave.g * wave.height * wave.height / (8.0 * wave.celerity() * wave.depth);
                (u, w, back)
            }
            WaveSea::Stream { wave, phase } => {
                let x = stream_x(wave, *phase, xi, t);
                // Above the bed, no higher than the wave's own surface there.
                let zb = (z - self.swl + wave.depth).clamp(0.0, wave.surface(x));
                let (u, w) = wave.velocity(x, zb);
                // The mean volume flux in the fixed frame, returned as a depth-mean flow.
                let back = wave.transport_velocity();
                (u, w, back)
            }
            WaveSea::Irregular(sea) => {
                let (u, w) = sea.velocity(xi, zr, t);
                let g = self.g;
                let back: f64 = sea
                    .components
                    .iter()
                    .map(|c| g * c.amplitude * c.amplitude / (2.0 * c.omega / c.k * sea.depth))
                    .sum();
                (u, w, back)
            }
        };
        let r = self.ramp_at(t);
        let back = if self.return_current { back * r } else { 0.0 };
        (r * u - back, r * w)
    }
}

/// Where ξ is at time t in a stream-function wave's own frame (its crest at x = 0 at t = 0):
/// x = ξ − (ωt + phase)/k.
fn stream_x(wave: &crate::waves::stream::StreamWave, phase: f64, xi: f64, t: f64) -> f64 {
    xi - (std::f64::consts::TAU / wave.period * t + phase) / wave.k
}

/// The pressure head (p/(ρ0 g), m) at height z under a surface at zs of a linear wave of
/// wavenumber k in water `depth` deep whose still level is swl: (swl − z) + η cosh(k(z − z_bed))/
/// cosh(kd) below swl, zs − z above it (continuous at swl), 0 above the surface.
pub fn linear_wave_head(z: f64, zs: f64, swl: f64, depth: f64, k: f64) -> f64 {
    let head = if z >= swl {
        zs - z
    } else {
        swl - z + (zs - swl) * (k * (z - (swl - depth))).cosh() / (k * depth).cosh()
    };
    head.max(0.0)
}

/// Where a zone's density comes from (`imposerhop` modes 0–2, and surfzone's `wave="linear"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DensityMode {
    Fixed,
    Hydrostatic,
    Extrapolated,
    /// The pressure under the zone's surface as linear wave theory gives it at the design
    /// period of the zone's `<absorbing>`: below the still water level the hydrostatic head
    /// plus η cosh(k(z − z_bed))/cosh(kd), the dynamic part decaying with depth; above it the
    /// head below the surface. Hydrostatic from the surface overstates the dynamic pressure at
    /// the bed by 1 − 1/cosh(kd) of ρ g η (52 % at kd 1.37), and the outlet then pushes back on
    /// a crest's lower water.
    LinearWave,
}

/// Where a zone's free surface comes from (`imposezsurf`).
#[derive(Debug, Clone, PartialEq)]
pub enum ZsurfMode {
    /// None given: the zone has no free surface (refilling everywhere, no hydrostatic density).
    None,
    /// Fixed or over time (modes 0 and 1).
    Imposed(Series<f64>),
    /// Measured from the fluid in front of the zone (mode 2): `zsurf0` until the first
    /// measurement, never below `zmin`, lowered by `fit`.
    Measured { zsurf0: f64, zmin: f64, fit: f64 },
    /// surfzone's `mode="wave"`: the still water level plus the zone's wave at the plane.
    Wave,
    /// surfzone's `mode="coupled"`: the still water level plus the peer's η at the plane.
    Coupled,
}

/// `refilling`: when a buffer particle that became fluid is replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refilling {
    /// Always (0, "simple full").
    Full,
    /// Only where the new particle is below zsurf (1, "simple below zsurf").
    BelowZsurf,
}

/// `inputtreatment`: what happens to fluid that enters the buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputTreatment {
    /// 0: nothing (it stays fluid).
    Keep,
    /// 1: it becomes buffer (an outlet needs this).
    Convert,
    /// 2: it is removed.
    Remove,
}

/// surfzone's absorbing correction (`<absorbing>` in a zone): u_n ← u_n − (η_SPH − η_T)·G, the
/// buffer moving as a piston that absorbs the waves reaching it. G is sqrt(g/d) in shallow water
/// (the form, the default) and ω/F(kd) for a design period T, F Biesel's piston transfer
/// function (H/S; [`Absorbing::rate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Absorbing {
    /// Still water level z, from which η is measured.
    pub swl: f64,
    /// Water depth d.
    pub depth: f64,
    /// Distance of the gauge inside the fluid from the plane (default 5 dp).
    pub gauge_dist: f64,
    /// The design period whose celerity sets c/d; None: shallow water, c = sqrt(g d).
    pub period: Option<f64>,
}

impl Absorbing {
    /// d/(d + η) under a surface at `zsurf` (d where there is none): the correction is a
    /// volume flux, c·(η − η_target) per unit width, spread over the water column above the
    /// particle, d + η deep. Spread over d alone (the linear form, u = (η − η_target)·c/d) an
    /// outgoing wave carries a mean outflow c·⟨η²⟩/d = c·H²/(8d), and the level falls until
    /// ⟨η⟩ = −H²/(8d) (1.5 mm under `inout_waves`'s wave) to stop it; with the flux form
    /// the outflow is c·⟨η − η_target⟩ and the level holds.
    pub fn flux_factor(&self, zsurf: Option<f64>) -> f64 {
        let column = zsurf.map_or(self.depth, |z| z - (self.swl - self.depth));
        self.depth / column.max(0.5 * self.depth)
    }

    /// G (1/s): the normal velocity correction per metre of elevation error. The buffer moves
    /// as one piston over the depth, and a piston moving at U radiates a wave of amplitude
    /// F(kd)·U/ω (Biesel; F = H/S, [`crate::waves::RegularWave::height_to_stroke`]), so the
    /// piston that cancels a wave of elevation η at it moves at U = ω η/F(kd). Without a design
    /// period, shallow water: F → kd and G = sqrt(g/d).
    ///
    /// Matching the wave's depth-integrated flux instead (G = ω/(kd), the form until
    /// 2026-12-15) is 5.5 % short of that at `inout_waves`' kd 1.37, and with the buffer
    /// following its surface (`ZoneSet::surface_rate`) the outlet reflected 3.3–3.4 % of that
    /// wave at coefh 1.2 and 1.5, against 1.0–1.2 % with ω/F (`examples/box_decay`,
    /// `docs/coupling.md`).
    pub fn rate(&self, g: f64) -> f64 {
        match self.period {
            None => (g / self.depth).sqrt(),
            Some(t) => {
                let wave = crate::waves::RegularWave::new(self.depth, t, 0.0, g);
                std::f64::consts::TAU / t / wave.height_to_stroke(crate::waves::Paddle::Piston)
            }
        }
    }

    /// The celerity (m/s) of the waves the zone absorbs, which sets the delays between its
    /// gauge, its plane and its buffer: ω/k at the design period, sqrt(g d) without one.
    pub fn celerity(&self, g: f64) -> f64 {
        match self.period {
            None => (g * self.depth).sqrt(),
            Some(t) => std::f64::consts::TAU / t / crate::waves::wavenumber(t, self.depth, g),
        }
    }
}

/// One zone as the scene defines it.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneDef {
    /// A corner of the zone on its plane, and the plane's inward unit normal.
    pub origin: DVec3,
    pub normal: DVec3,
    /// Unit tangents and the zone's extent along them (the second is unused in 2D).
    pub tangents: [DVec3; 2],
    pub extent: [f64; 2],
    pub layers: u32,
    pub refilling: Refilling,
    pub input: InputTreatment,
    pub velocity: VelocityMode,
    pub density: DensityMode,
    pub zsurf: ZsurfMode,
    /// `remove` in `imposezsurf`: buffer particles above zsurf are removed.
    pub remove_above_zsurf: bool,
    pub absorbing: Option<Absorbing>,
}

/// What a zone needs from the world each step: the target velocity at a point and the target
/// surface. The scene's series implement it; the coupling server's samples will too.
pub trait ZoneInput {
    /// Target velocity (m/s) at `x`, time `t`; `None`: extrapolate from the fluid.
    fn velocity(&self, t: f64, x: DVec3) -> Option<DVec3>;
    /// Target surface z at time `t`, if the zone imposes one.
    fn zsurf(&self, t: f64) -> Option<f64>;
}

impl ZoneInput for ZoneDef {
    fn velocity(&self, t: f64, x: DVec3) -> Option<DVec3> {
        match &self.velocity {
            VelocityMode::Imposed(series) => Some(self.normal * series.at(t).at(x.z)),
            VelocityMode::Extrapolated => None,
            VelocityMode::Wave(w) => {
                let xi = (x - self.origin).dot(self.normal);
                let (u, wz) = w.velocity(xi, x.z, t);
                Some(self.normal * u + DVec3::Z * wz)
            }
            VelocityMode::Coupled(c) => {
                let xi = (x - self.origin).dot(self.normal);
                let (u, wz) = c.velocity(t, xi, self.section_coord(x), x.z);
                Some(self.normal * u + DVec3::Z * wz)
            }
            VelocityMode::Grid(g) => {
                let (u, wz) = g.velocity(t, x.x, 0.0, x.z);
                Some(DVec3::new(u, 0.0, wz))
            }
        }
    }

    fn zsurf(&self, t: f64) -> Option<f64> {
        match (&self.zsurf, &self.velocity) {
            (ZsurfMode::Imposed(s), _) => Some(s.at(t)),
            (ZsurfMode::Wave, VelocityMode::Wave(w)) => Some(w.swl + w.eta(0.0, t)),
            (ZsurfMode::Coupled, VelocityMode::Coupled(c)) => Some(c.swl + c.eta(t, 0.0)),
            _ => None,
        }
    }
}

/// A record's value at time t, linearly interpolated (its first value before it starts).
fn delayed(h: &[(f64, f64)], t: f64) -> Option<f64> {
    let j = h.partition_point(|s| s.0 < t);
    match (j, h.len()) {
        (_, 0) => None,
        (0, _) => Some(h[0].1),
        (j, n) if j == n => Some(h[n - 1].1),
        (j, _) => {
            let (a, b) = (h[j - 1], h[j]);
            Some(a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0))
        }
    }
}

impl ZoneDef {
    /// The elevation the zone aims at `xi` inside the fluid at time t: its wave there, or its
    /// imposed surface series (the same everywhere) minus `swl`; 0 (still water) where the
    /// surface is measured or absent.
    pub fn target_eta(&self, xi: f64, t: f64, swl: f64) -> f64 {
        match (&self.zsurf, &self.velocity) {
            (ZsurfMode::Wave, VelocityMode::Wave(w)) => w.eta(xi, t),
            (_, VelocityMode::Coupled(c)) => c.swl + c.eta(t, xi) - swl,
            (ZsurfMode::Imposed(s), _) => s.at(t) - swl,
            _ => 0.0,
        }
    }

    /// Position of x along the plane's horizontal tangent (−n_y, n_x, 0) from the origin: a
    /// coupled zone's section coordinate (0 everywhere in 2D).
    pub fn section_coord(&self, x: DVec3) -> f64 {
        (x - self.origin).dot(DVec3::new(-self.normal.y, self.normal.x, 0.0))
    }

    /// The range of section coordinates the zone spans.
    pub fn section_range(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for a in [0.0, 1.0] {
            for b in [0.0, 1.0] {
                let c = self.origin + self.tangents[0] * (a * self.extent[0]) + self.tangents[1] * (b * self.extent[1]);
                let s = self.section_coord(c);
                lo = lo.min(s);
                hi = hi.max(s);
            }
        }
        (lo, hi)
    }

    /// The surface at t = 0 (a measured zone's `zsurf0`).
    pub fn initial_zsurf(&self) -> Option<f64> {
        match &self.zsurf {
            ZsurfMode::Measured { zsurf0, .. } => Some(*zsurf0),
            _ => self.zsurf(0.0),
        }
    }

    /// Signed distance of x from the plane (> 0 on the fluid side) and whether x lies within the
    /// zone's tangential extent (widened by `tol` on each side).
    pub fn locate(&self, x: DVec3, three_d: bool, tol: f64) -> (f64, bool) {
        let r = x - self.origin;
        let s = r.dot(self.normal);
        let inside = |a: usize| {
            let u = r.dot(self.tangents[a]);
            u >= -tol && u <= self.extent[a] + tol
        };
        (s, inside(0) && (!three_d || inside(1)))
    }

    /// The initial buffer: `layers` layers at s = −(k + ½) dp, on the zone's tangential lattice
    /// (from the origin every dp, both ends included), below `zsurf` when refilling asks.
    pub fn buffer_points(&self, dp: f64, three_d: bool, zsurf: Option<f64>) -> Vec<DVec3> {
        let count = |e: f64| (e / dp + 1e-9).floor() as usize + 1;
        let (n0, n1) = (count(self.extent[0]), if three_d { count(self.extent[1]) } else { 1 });
        let mut out = Vec::new();
        for k in 0..self.layers {
            for i in 0..n0 {
                for j in 0..n1 {
                    let p = self.origin - self.normal * ((k as f64 + 0.5) * dp)
                        + self.tangents[0] * (i as f64 * dp)
                        + self.tangents[1] * (j as f64 * dp);
                    if self.refilling == Refilling::BelowZsurf && zsurf.is_some_and(|z| p.z > z) {
                        continue;
                    }
                    out.push(p);
                }
            }
        }
        out
    }

    /// Where the zone's gauge stands: `dist` inside the fluid, mid-extent; a vertical line
    /// from `zmin` to `zmax`.
    fn gauge_line(&self, dist: f64, zmin: f64, zmax: f64) -> (DVec3, DVec3) {
        let mut c = self.origin + self.normal * dist + self.tangents[0] * (0.5 * self.extent[0]);
        if self.tangents[1] != DVec3::ZERO {
            c += self.tangents[1] * (0.5 * self.extent[1]);
        }
        (DVec3::new(c.x, c.y, zmin), DVec3::new(c.x, c.y, zmax))
    }
}

/// A zone's running counts, and its last imposed and measured surface.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ZoneStats {
    /// Buffer particles created (refilling).
    pub created: u64,
    /// Particles removed (past the buffer, out of its extent, above zsurf, or fluid removed by
    /// `inputtreatment` 2).
    pub removed: u64,
    /// Buffer particles that became fluid (mass into the fluid).
    pub to_fluid: u64,
    /// Fluid particles that became buffer or were removed entering it (mass out of the fluid).
    pub from_fluid: u64,
    /// zsurf the zone used last (NaN: none) and η its gauge measured last (NaN: none).
    pub zsurf: f64,
    pub eta_measured: f64,
    /// The absorbing gauge's offset, its first reading (of the still water the run starts
    /// from) minus swl, which the correction measures η from (NaN: none, or before the first
    /// step).
    pub gauge_offset: f64,
}

/// Everything the zones need from the run's constants.
#[derive(Debug, Clone, Copy)]
pub struct ZoneContext {
    pub dp: f64,
    pub h: f64,
    pub three_d: bool,
    pub g: f64,
    pub mass_fluid: f64,
    pub eos: Tait,
    /// Top and bottom of the simulation domain (the gauges measure up to it).
    pub zmax: f64,
    pub zmin: f64,
    /// Below this |det| the extrapolation takes the Shepard value (`determlimit`).
    pub determ_limit: f64,
}

/// The zones of a run, with their state.
#[derive(Debug, Clone)]
pub struct ZoneSet {
    pub defs: Vec<ZoneDef>,
    pub stats: Vec<ZoneStats>,
    /// The surface each zone uses now (measured zones update it every step).
    zsurf_now: Vec<Option<f64>>,
    /// Each absorbing zone's gauge record (t, η), kept for the travel-time delay.
    eta_history: Vec<Vec<(f64, f64)>>,
    /// Each measured zone's surface record (t, z) where the zone has `<absorbing>` (which gives
    /// the waves' celerity), for the surface across its buffer.
    zsurf_history: Vec<Vec<(f64, f64)>>,
    /// The time of the last [`ZoneSet::impose`].
    time: f64,
    /// Each zone's absorbing rate G and celerity (0 and ∞ without `<absorbing>`) and design
    /// wavenumber (with an absorbing period), solved once here rather than per buffer particle
    /// and step.
    absorb_rate: Vec<f64>,
    absorb_celerity: Vec<f64>,
    design_k: Vec<Option<f64>>,
    /// Each buffer particle's zone, by particle id.
    zone_of: std::collections::HashMap<u32, usize>,
    next_id: u32,
    ctx: ZoneContext,
}

/// What a step's zone update did to the particle arrays: the indices to remove (the caller drops
/// them at its next sort) and how many particles it appended.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ZoneChanges {
    pub remove: Vec<usize>,
    pub appended: usize,
}

impl ZoneSet {
    /// The zones of a scene whose particles already hold the initial buffers (the scene reader
    /// adds them, kind `Buffer`, each tagged with its zone in `buffer_zone`, by id).
    pub fn new(defs: Vec<ZoneDef>, buffer_zone: &[(u32, usize)], next_id: u32, ctx: ZoneContext) -> ZoneSet {
        let zsurf_now = defs.iter().map(|d| d.initial_zsurf()).collect();
        ZoneSet {
            stats: vec![
                ZoneStats {
                    zsurf: f64::NAN,
                    eta_measured: f64::NAN,
                    gauge_offset: f64::NAN,
                    ..Default::default()
                };
                defs.len()
            ],
            eta_history: vec![Vec::new(); defs.len()],
            zsurf_history: vec![Vec::new(); defs.len()],
            time: 0.0,
            absorb_rate: defs
                .iter()
                .map(|d| d.absorbing.map_or(0.0, |a| a.rate(ctx.g)))
                .collect(),
            absorb_celerity: defs
                .iter()
                .map(|d| d.absorbing.map_or(f64::INFINITY, |a| a.celerity(ctx.g)))
                .collect(),
            design_k: defs
                .iter()
                .map(|d| {
                    d.absorbing
                        .and_then(|a| a.period.map(|t| crate::waves::wavenumber(t, a.depth, ctx.g)))
                })
                .collect(),
            defs,
            zsurf_now,
            zone_of: buffer_zone.iter().copied().collect(),
            next_id,
            ctx,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.defs.is_empty()
    }

    /// The zones of `scene` as a run starts them (None without `<inout>`): both backends run
    /// these same rules.
    pub fn of_scene(scene: &crate::scene::Scene, consts: &crate::sph::SphConstants) -> Option<ZoneSet> {
        let def = scene.inout.as_ref()?;
        let next_id = scene.particles.idp.iter().max().map_or(0, |m| m + 1);
        Some(ZoneSet::new(
            def.zones.clone(),
            &scene.buffer_zone,
            next_id,
            ZoneContext {
                dp: scene.dp,
                h: scene.h,
                three_d: scene.three_d,
                g: scene.gravity.length(),
                mass_fluid: consts.mass_fluid,
                eos: consts.eos,
                zmax: scene.domain_max.z,
                zmin: scene.domain_min.z,
                determ_limit: def.determ_limit,
            },
        ))
    }

    /// How far into the fluid from zone `k`'s plane the zone reads particles: its buffer's
    /// depth mirrored (the ghost nodes), its gauges (2 dp for a measured surface, `gauge_dist`
    /// for the absorbing correction), and a kernel support (2h) around each.
    pub fn reach(&self, k: usize) -> f64 {
        let (d, c) = (&self.defs[k], &self.ctx);
        let gauge = d.absorbing.map_or(0.0, |a| a.gauge_dist);
        (d.layers as f64 * c.dp).max(gauge).max(2.0 * c.dp) + 2.0 * c.h
    }

    /// Updates each zone's surface for time t (imposed series, or measured by its gauge) and its
    /// absorbing gauge's η.
    fn update_surfaces(&mut self, t: f64, probe: &Probe) {
        let c = self.ctx;
        let mass_limit = if c.three_d { 0.5 } else { 0.4 } * c.mass_fluid;
        for (k, d) in self.defs.iter().enumerate() {
            let measure = |dist: f64, zmin: f64| -> f64 {
                let (a, b) = d.gauge_line(dist, zmin, c.zmax);
                probe.swl(a, b, 0.25 * c.dp, mass_limit).z
            };
            self.zsurf_now[k] = match &d.zsurf {
                ZsurfMode::Measured { zmin, fit, .. } => {
                    Some((measure(2.0 * c.dp, c.zmin.max(*zmin - c.dp)) - fit).max(*zmin))
                }
                _ => d.zsurf(t),
            };
            self.stats[k].zsurf = self.zsurf_now[k].unwrap_or(f64::NAN);
            if let Some(a) = d.absorbing {
                let reading = measure(a.gauge_dist, c.zmin) - a.swl;
                // Zeroed on the still water the run starts from, as a laboratory gauge is: the
                // SWL gauge's mass threshold reads a resting surface about 0.2 dp above the
                // lattice's (3.3 mm at dp 0.015), and uncorrected that offset drives the
                // correction outward until the zones have drained the box by as much. A first
                // reading more than dp from swl is water at another level, not the gauge's
                // offset, and is left for the correction to act on.
                let first = if reading.is_finite() && reading.abs() <= c.dp {
                    reading
                } else {
                    0.0
                };
                if self.stats[k].gauge_offset.is_nan() {
                    self.stats[k].gauge_offset = first;
                }
                let eta = reading - self.stats[k].gauge_offset;
                self.stats[k].eta_measured = eta;
                // The record the correction reads into the past (`excess_at`).
                let celerity = self.celerity(k);
                let tau = a.gauge_dist / celerity;
                let buffer_s = d.layers as f64 * c.dp / celerity;
                let h = &mut self.eta_history[k];
                if eta.is_finite() {
                    h.push((t, eta));
                }
                // Kept for the deepest layer's delay as well (see `excess_at`).
                h.retain(|&(ts, _)| ts >= t - 2.0 * (tau + buffer_s) - 0.05);
                if let (ZsurfMode::Measured { .. }, Some(z)) = (&d.zsurf, self.zsurf_now[k]) {
                    let lead = 2.0 * c.dp / celerity + buffer_s;
                    let hz = &mut self.zsurf_history[k];
                    hz.push((t, z));
                    hz.retain(|&(ts, _)| ts >= t - 2.0 * lead - 0.05);
                }
            }
        }
    }

    /// The celerity of the waves an absorbing zone absorbs ([`Absorbing::celerity`]).
    fn celerity(&self, k: usize) -> f64 {
        self.absorb_celerity[k]
    }

    /// The surface over a buffer particle at `xi` (< 0, behind the plane) at time t. A zone that
    /// makes waves (`mode="wave"`, `"coupled"`) has its wave's surface there; a measured zone with
    /// `<absorbing>` has the surface its gauge read 2 dp inside the fluid, delayed by the travel
    /// time of the outgoing waves from there to `xi`: the waves go on through the buffer as they
    /// would through the sea beyond it. Otherwise (DualSPHysics's zones) the one surface the zone
    /// has now.
    fn surface_at(&self, k: usize, xi: f64, t: f64) -> Option<f64> {
        let d = &self.defs[k];
        match (&d.zsurf, &d.velocity) {
            (ZsurfMode::Wave, VelocityMode::Wave(w)) => Some(w.swl + w.eta(xi, t)),
            (ZsurfMode::Coupled, VelocityMode::Coupled(c)) => Some(c.swl + c.eta(t, xi)),
            (ZsurfMode::Measured { zmin, .. }, _) if d.absorbing.is_some() => {
                delayed(&self.zsurf_history[k], t - self.surface_lag(k, xi))
                    .map(|z| z.max(*zmin))
                    .or(self.zsurf_now[k])
            }
            _ => self.zsurf_now[k],
        }
    }

    /// How long ago the measured surface over a buffer particle at `xi` passed the zone's
    /// surface gauge (2 dp inside the fluid): the outgoing waves' travel time from there.
    fn surface_lag(&self, k: usize, xi: f64) -> f64 {
        (2.0 * self.ctx.dp - xi.min(0.0)) / self.celerity(k)
    }

    /// How fast the surface over a buffer particle at `xi` rises (m/s) at time t, where the
    /// zone's surface is its gauge's, delayed across the buffer ([`ZoneSet::surface_at`]): the
    /// central difference of that record over 2·min(lag/2, 0.02 s), lag the particle's delay
    /// (2 dp/c at the plane), all of it in the past. None elsewhere.
    fn surface_rate(&self, k: usize, xi: f64, t: f64) -> Option<f64> {
        let d = &self.defs[k];
        if !matches!(d.zsurf, ZsurfMode::Measured { .. }) || d.absorbing.is_none() {
            return None;
        }
        let lag = self.surface_lag(k, xi);
        let half = (0.5 * lag).min(0.02);
        let history = &self.zsurf_history[k];
        let before = delayed(history, t - lag - half)?;
        let after = delayed(history, t - lag + half)?;
        Some((after - before) / (2.0 * half))
    }

    /// The absorbing correction's elevation excess (η_SPH − η_target) over a buffer particle at
    /// `xi` at time t: the gauge's reading `gauge_dist`/c earlier, when the outgoing waves now
    /// at the plane passed it, and −xi/c earlier still behind the plane, against the target
    /// there and then. Without the delay the correction leads by k·gaugedist and reflects about
    /// half that (17 % at 5 dp here).
    fn excess_at(&self, k: usize, xi: f64, t: f64) -> Option<f64> {
        let d = &self.defs[k];
        let a = d.absorbing?;
        let xi = xi.min(0.0);
        let ts = t - (a.gauge_dist - xi) / self.celerity(k);
        delayed(&self.eta_history[k], ts).map(|e| e - d.target_eta(a.gauge_dist, ts, a.swl))
    }

    /// Gives every buffer particle its zone's velocity and density at time t (sorted state:
    /// `grid` and `sort` must be those of `p`'s order).
    pub fn impose(&mut self, t: f64, p: &mut Particles, grid: &CellGrid, sort: &CellSort) {
        let c = self.ctx;
        let probe = Probe {
            particles: &*p,
            grid,
            sort,
            h: c.h,
            mass_fluid: c.mass_fluid,
            three_d: c.three_d,
            domain_min_z: c.zmin,
        };
        self.update_surfaces(t, &probe);
        self.time = t;
        let ghosts = GhostInterpolator {
            p: &*p,
            grid,
            sort,
            ctx: &c,
        };
        let mut updates = Vec::new();
        for i in sort.n_boundary()..p.len() {
            if p.kind[i] != Kind::Buffer {
                continue;
            }
            let Some(&k) = self.zone_of.get(&p.idp[i]) else {
                continue;
            };
            let d = &self.defs[k];
            let x = p.pos[i];
            let (s, _) = d.locate(x, c.three_d, 0.0);
            let ghost = x - d.normal * (2.0 * s);
            let need_ghost = matches!(d.velocity, VelocityMode::Extrapolated) || d.density == DensityMode::Extrapolated;
            let interp = if need_ghost { ghosts.at(ghost, x) } else { None };
            let mut v = match d.velocity(t, x) {
                Some(v) => v,
                None => interp.map_or(DVec3::ZERO, |g| g.1),
            };
            let zsurf = self.surface_at(k, s, t);
            if let (Some(excess), Some(a)) = (self.excess_at(k, s, t), d.absorbing) {
                v -= d.normal * (excess * self.absorb_rate[k] * a.flux_factor(zsurf));
            }
            // A buffer whose velocity is imposed along its normal follows its own surface, each
            // particle at its fraction of the water column, as the column under a moving surface
            // does (w from continuity, linear over the depth). Held still vertically, its
            // particles hung where crests had left them, and the fluid within 2h of the plane
            // met a surface that did not move: the outlet's reflection grew with h (5.0 % at
            // coefh 1.5 against 1.5 % at 1.2, `box_decay`; 3.3 % and 3.4 % with this, 1.2 % and
            // 1.0 % with the piston rate of `Absorbing::rate` as well).
            if matches!(d.velocity, VelocityMode::Imposed(_))
                && let (Some(rise), Some(zs), Some(a)) = (self.surface_rate(k, s, t), zsurf, d.absorbing)
            {
                let bed = a.swl - a.depth;
                let fraction = (x.z - bed) / (zs - bed).max(0.5 * a.depth);
                v.z += rise * fraction.clamp(0.0, 1.0);
            }
            let rho = match d.density {
                DensityMode::Fixed => c.eos.rho0,
                DensityMode::Hydrostatic => match zsurf {
                    Some(zs) if zs > x.z => c.eos.hydrostatic_density(c.g, zs - x.z),
                    _ => c.eos.rho0,
                },
                DensityMode::Extrapolated => interp.map_or(c.eos.rho0, |g| g.0),
                DensityMode::LinearWave => match (zsurf, self.design_k[k], d.absorbing) {
                    (Some(zs), Some(kw), Some(a)) if zs > x.z => c
                        .eos
                        .hydrostatic_density(c.g, linear_wave_head(x.z, zs, a.swl, a.depth, kw)),
                    _ => c.eos.rho0,
                },
            };
            updates.push((i, v.as_vec3(), rho as f32));
        }
        for (i, v, r) in updates {
            p.vel[i] = v;
            p.rho[i] = r;
        }
    }

    /// The zone update after a step of `dt` ending at time t (see the module's list). Particles
    /// are appended to `p`; indices to remove are returned, for the caller's next sort.
    pub fn after_step(&mut self, dt: f64, p: &mut Particles) -> ZoneChanges {
        let c = self.ctx;
        let mut changes = ZoneChanges::default();
        let n = p.len();
        let tol = 0.5 * c.dp;
        // Buffer particles move first; `occupied` then holds every buffer position per zone, so
        // that a refill never lands on a particle already there (particles that jitter across
        // the plane would otherwise add one each time they cross).
        let mut occupied: Vec<Vec<DVec3>> = vec![Vec::new(); self.defs.len()];
        for i in 0..n {
            if p.kind[i] == Kind::Buffer
                && let Some(&k) = self.zone_of.get(&p.idp[i])
            {
                p.pos[i] += p.vel[i].as_dvec3() * dt;
                occupied[k].push(p.pos[i]);
            }
        }
        let clear2 = (0.5 * c.dp).powi(2);
        for i in 0..n {
            match p.kind[i] {
                Kind::Buffer => {
                    let Some(&k) = self.zone_of.get(&p.idp[i]) else {
                        continue;
                    };
                    let d = &self.defs[k];
                    let depth = d.layers as f64 * c.dp;
                    let (s, inside) = d.locate(p.pos[i], c.three_d, tol);
                    let above =
                        d.remove_above_zsurf && self.surface_at(k, s, self.time).is_some_and(|z| p.pos[i].z > z);
                    if s >= 0.0 && inside {
                        // Into the fluid: it becomes fluid, and the buffer is refilled behind.
                        p.kind[i] = Kind::Fluid;
                        self.zone_of.remove(&p.idp[i]);
                        self.stats[k].to_fluid += 1;
                        let new = p.pos[i] - d.normal * depth;
                        let refill = match d.refilling {
                            Refilling::Full => true,
                            Refilling::BelowZsurf => {
                                self.surface_at(k, s - depth, self.time).is_none_or(|z| new.z <= z)
                            }
                        } && occupied[k].iter().all(|q| (*q - new).length_squared() >= clear2);
                        if refill {
                            let id = self.next_id;
                            self.next_id += 1;
                            let (mk, vel, rho) = (p.mk[i], p.vel[i], p.rho[i]);
                            p.push(id, Kind::Buffer, mk, new, vel, rho);
                            occupied[k].push(new);
                            self.zone_of.insert(id, k);
                            self.stats[k].created += 1;
                            changes.appended += 1;
                        }
                    } else if s < -depth || !inside || above {
                        self.zone_of.remove(&p.idp[i]);
                        self.stats[k].removed += 1;
                        changes.remove.push(i);
                    }
                }
                Kind::Fluid => {
                    for (k, d) in self.defs.iter().enumerate() {
                        let (s, inside) = d.locate(p.pos[i], c.three_d, 0.0);
                        if s >= 0.0 || !inside {
                            continue;
                        }
                        let past = s < -(d.layers as f64 * c.dp);
                        match (d.input, past) {
                            (_, true) | (InputTreatment::Remove, false) => {
                                self.stats[k].removed += 1;
                                self.stats[k].from_fluid += 1;
                                changes.remove.push(i);
                            }
                            (InputTreatment::Convert, false) => {
                                p.kind[i] = Kind::Buffer;
                                self.zone_of.insert(p.idp[i], k);
                                self.stats[k].from_fluid += 1;
                            }
                            (InputTreatment::Keep, false) => {}
                        }
                        break;
                    }
                }
                _ => {}
            }
        }
        changes
    }

    /// Adds a coupling peer's samples to zone `k` (see [`CoupledInput::push`]).
    pub fn push_coupled(&mut self, k: usize, samples: Vec<CoupledSample>) -> Result<(), String> {
        match self.defs.get_mut(k).map(|d| &mut d.velocity) {
            Some(VelocityMode::Coupled(c)) => c.push(samples),
            Some(_) => Err(format!(
                "zone {k} does not take coupled data (imposevelocity mode=\"coupled\")"
            )),
            None => Err(format!("zone {k}: the scene has {} zones", self.defs.len())),
        }
    }

    /// What SPH sees in front of zone `k` at each distance `xi` from its plane (mid-section):
    /// η above the zone's still water level (the SWL gauge's mass rule on a vertical line), and
    /// the velocity (along the inward normal, vertical) one dp below that surface,
    /// Shepard-normalised. NaN where no surface is found.
    pub fn feedback(&self, k: usize, xi: &[f64], probe: &Probe) -> Vec<[f64; 3]> {
        let c = self.ctx;
        let d = &self.defs[k];
        let swl = match (&d.velocity, d.absorbing) {
            (VelocityMode::Coupled(ci), _) => ci.swl,
            (_, Some(a)) => a.swl,
            _ => f64::NAN,
        };
        let mass_limit = if c.three_d { 0.5 } else { 0.4 } * c.mass_fluid;
        let (lo, hi) = d.section_range();
        let side = DVec3::new(-d.normal.y, d.normal.x, 0.0);
        // The mid-section point of the plane at the origin's height.
        let mid = d.origin + side * (0.5 * (lo + hi));
        xi.iter()
            .map(|&x| {
                let p = mid + d.normal * x;
                let (a, b) = (DVec3::new(p.x, p.y, c.zmin), DVec3::new(p.x, p.y, c.zmax));
                let zs = probe.swl(a, b, 0.25 * c.dp, mass_limit).z;
                if !zs.is_finite() {
                    return [f64::NAN; 3];
                }
                let v = probe.shepard_velocity_at(DVec3::new(p.x, p.y, zs - c.dp));
                [zs - swl, v.dot(d.normal), v.z]
            })
            .collect()
    }

    /// The buffer particles of each zone now.
    pub fn buffer_counts(&self) -> Vec<usize> {
        let mut n = vec![0; self.defs.len()];
        for &k in self.zone_of.values() {
            n[k] += 1;
        }
        n
    }
}

/// First-order corrected interpolation of density and velocity from the fluid (not the buffer)
/// around a ghost node, continued to the buffer particle by the gradients (the mDBC system of
/// `sph::mdbc`, in f64 on the host); Shepard where the system is ill-conditioned.
struct GhostInterpolator<'a> {
    p: &'a Particles,
    grid: &'a CellGrid,
    sort: &'a CellSort,
    ctx: &'a ZoneContext,
}

impl GhostInterpolator<'_> {
    /// (ρ, v) at `target` from the fluid around `ghost`; None with no fluid near the ghost.
    fn at(&self, ghost: DVec3, target: DVec3) -> Option<(f64, DVec3)> {
        let c = self.ctx;
        let k = Wendland::new(c.h, c.three_d);
        let r2max = 4.0 * c.h * c.h;
        let cell = self.grid.cell_of(ghost)?;
        let [nx, ny, nz] = self.grid.dims;
        let axes: &[usize] = if c.three_d { &[0, 1, 2] } else { &[0, 2] };
        let n = axes.len() + 1;
        let hh = c.h;
        // Columns: ρ, vx, vy, vz share the matrix.
        let mut m = [[0f64; 4]; 4];
        let mut rhs = [[0f64; 4]; 4];
        let ys = if c.three_d {
            cell[1].saturating_sub(1)..=(cell[1] + 1).min(ny - 1)
        } else {
            0..=0
        };
        let mass = c.mass_fluid;
        let mut any = false;
        for z in cell[2].saturating_sub(1)..=(cell[2] + 1).min(nz - 1) {
            for y in ys.clone() {
                for xx in cell[0].saturating_sub(1)..=(cell[0] + 1).min(nx - 1) {
                    for j in self.sort.fluid_range(self.grid.linear([xx, y, z])) {
                        if self.p.kind[j] != Kind::Fluid {
                            continue;
                        }
                        let dr = ghost - self.p.pos[j];
                        let rr2 = dr.length_squared();
                        if rr2 >= r2max {
                            continue;
                        }
                        any = true;
                        let w = k.w(rr2 as f32) as f64;
                        let fac = k.fac(rr2 as f32) as f64;
                        let rho = self.p.rho[j] as f64;
                        let vol = mass / rho;
                        let vel = self.p.vel[j].as_dvec3();
                        let vals = [rho, vel.x, vel.y, vel.z];
                        // Row 0: W; rows 1..: h ∇W (scaled as in mDBC).
                        let mut rows = [0f64; 4];
                        rows[0] = w;
                        for (r, &a) in axes.iter().enumerate() {
                            rows[r + 1] = fac * dr[a] * hh;
                        }
                        for row in 0..n {
                            m[row][0] += vol * rows[row];
                            for (col, &a) in axes.iter().enumerate() {
                                m[row][col + 1] -= vol * rows[row] * dr[a] / hh;
                            }
                            for (q, v) in vals.iter().enumerate() {
                                rhs[q][row] += vol * rows[row] * v;
                            }
                        }
                    }
                }
            }
        }
        if !any || m[0][0] <= 0.0 {
            return None;
        }
        let mut out = [0f64; 4];
        let shepard = |q: usize| rhs[q][0] / m[0][0];
        let to_target = target - ghost;
        let solved = (0..4).map(|q| solve(m, rhs[q], n)).collect::<Vec<_>>();
        for q in 0..4 {
            out[q] = match solved[q] {
                Some((x, det)) if det.abs() >= c.determ_limit => {
                    let mut v = x[0];
                    for (col, &a) in axes.iter().enumerate() {
                        v += x[col + 1] * to_target[a] / hh;
                    }
                    v
                }
                _ => shepard(q),
            };
        }
        Some((out[0], DVec3::new(out[1], if c.three_d { out[2] } else { 0.0 }, out[3])))
    }
}

/// Gaussian elimination with partial pivoting on the leading n×n block: (x, det), None if
/// singular.
fn solve(mut m: [[f64; 4]; 4], mut rhs: [f64; 4], n: usize) -> Option<([f64; 4], f64)> {
    let mut det = 1.0;
    for k in 0..n {
        let p = (k..n).max_by(|&a, &b| m[a][k].abs().total_cmp(&m[b][k].abs()))?;
        if p != k {
            m.swap(p, k);
            rhs.swap(p, k);
            det = -det;
        }
        let piv = m[k][k];
        if piv == 0.0 {
            return None;
        }
        det *= piv;
        for r in k + 1..n {
            let f = m[r][k] / piv;
            for cc in k..n {
                m[r][cc] -= f * m[k][cc];
            }
            rhs[r] -= f * rhs[k];
        }
    }
    let mut x = [0f64; 4];
    for k in (0..n).rev() {
        let mut s = rhs[k];
        for cc in k + 1..n {
            s -= m[k][cc] * x[cc];
        }
        x[k] = s / m[k][k];
    }
    Some((x, det))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D zone at x = 0 facing +x, 8 layers, with the given velocity and surface.
    fn zone(velocity: VelocityMode, zsurf: ZsurfMode, absorbing: Option<Absorbing>) -> ZoneSet {
        let def = ZoneDef {
            origin: DVec3::ZERO,
            normal: DVec3::X,
            tangents: [DVec3::Z, DVec3::ZERO],
            extent: [0.5, 0.0],
            layers: 8,
            refilling: Refilling::BelowZsurf,
            input: InputTreatment::Convert,
            velocity,
            density: DensityMode::Hydrostatic,
            zsurf,
            remove_above_zsurf: false,
            absorbing,
        };
        let ctx = ZoneContext {
            dp: 0.01,
            h: 0.015,
            three_d: false,
            g: 9.81,
            mass_fluid: 0.1,
            eos: Tait::new(1000.0, 17.0, 7.0),
            zmax: 0.6,
            zmin: -0.05,
            determ_limit: 1e-3,
        };
        ZoneSet::new(vec![def], &[], 0, ctx)
    }

    #[test]
    fn the_buffer_surface_follows_the_wave_behind_the_plane() {
        // A wave zone: at each buffer particle the wave's own surface there, not the plane's
        // (the phase changes by k·8dp = 0.36 rad across this buffer).
        let wave = crate::waves::RegularWave::new(0.3, 1.0, 0.06, 9.81);
        let w = WaveZone {
            sea: WaveSea::Regular {
                wave,
                order: 2,
                phase: 0.0,
            },
            g: 9.81,
            swl: 0.3,
            ramp: 0.0,
            return_current: false,
        };
        let set = zone(VelocityMode::Wave(Box::new(w.clone())), ZsurfMode::Wave, None);
        for xi in [0.0, -0.035, -0.08] {
            let z = set.surface_at(0, xi, 0.3).expect("a wave zone has a surface");
            assert!((z - (0.3 + w.eta(xi, 0.3))).abs() < 1e-12, "xi {xi}: {z}");
        }
        assert!((set.surface_at(0, -0.08, 0.3).unwrap() - set.surface_at(0, 0.0, 0.3).unwrap()).abs() > 5e-3);

        // A measured outlet with <absorbing>: its gauge's reading 2 dp inside, delayed by the
        // outgoing waves' travel time to the particle (c = ω/k at the design period).
        let a = Absorbing {
            swl: 0.3,
            depth: 0.3,
            gauge_dist: 0.08,
            period: Some(1.0),
        };
        let measured = ZsurfMode::Measured {
            zsurf0: 0.3,
            zmin: 0.0,
            fit: 0.0,
        };
        let mut set = zone(
            VelocityMode::Imposed(Series::constant(Profile::Uniform(0.0))),
            measured,
            Some(a),
        );
        let c = set.celerity(0);
        assert!((c - wave.celerity()).abs() < 1e-9 * c);
        let reading = |t: f64| 0.3 + 0.02 * (6.0 * t).sin();
        set.zsurf_history[0] = (0..400).map(|i| i as f64 * 1e-3).map(|t| (t, reading(t))).collect();
        set.zsurf_now[0] = Some(reading(0.399));
        for xi in [0.0, -0.04, -0.08] {
            let expect = reading(0.35 - (0.02 - xi) / c);
            let z = set.surface_at(0, xi, 0.35).unwrap();
            assert!((z - expect).abs() < 1e-6, "xi {xi}: {z} against {expect}");
        }
        // The correction's excess likewise: the gauge's η (gaugedist/c − xi/c earlier).
        set.eta_history[0] = (0..400)
            .map(|i| i as f64 * 1e-3)
            .map(|t| (t, reading(t) - 0.3))
            .collect();
        let e = set.excess_at(0, -0.04, 0.35).unwrap();
        assert!((e - (reading(0.35 - 0.12 / c) - 0.3)).abs() < 1e-6, "{e}");
        // And it rises as that surface does, at the same delay: 0.12 cos(6 t) m/s, to the
        // central difference's 1 − (6·0.02)²/6 = 0.24 % (the particle at the plane, lag 0.0145 s,
        // uses 2 × 7.2 ms: 0.06 %).
        for xi in [0.0, -0.04, -0.08] {
            let ts = 0.35 - (0.02 - xi) / c;
            let expect = 0.12 * (6.0 * ts).cos();
            let rise = set.surface_rate(0, xi, 0.35).unwrap();
            assert!((rise - expect).abs() < 3e-3 * 0.12, "xi {xi}: {rise} against {expect}");
        }
        // DualSPHysics's own measured zone (no <absorbing>) keeps one surface for its buffer.
        let mut plain = zone(
            VelocityMode::Extrapolated,
            ZsurfMode::Measured {
                zsurf0: 0.3,
                zmin: 0.0,
                fit: 0.0,
            },
            None,
        );
        plain.zsurf_now[0] = Some(0.31);
        assert_eq!(plain.surface_at(0, -0.08, 0.35), Some(0.31));
        assert_eq!(plain.surface_rate(0, -0.08, 0.35), None);
    }

    /// The absorbing rate is the piston's: a buffer moving at G·η radiates a wave of amplitude
    /// η (Biesel's H/S, 1.28 at this kd of 1.37), which at this depth needs more than the wave's
    /// depth-mean velocity ω/(kd) and in shallow water tends to it, sqrt(g/d).
    #[test]
    fn the_absorbing_rate_is_the_pistons() {
        let at = |period: Option<f64>| Absorbing {
            swl: 0.3,
            depth: 0.3,
            gauge_dist: 0.05,
            period,
        };
        let (g, d) = (9.81, 0.3);
        let t = 1.0;
        let k = crate::waves::wavenumber(t, d, g);
        let kd = k * d;
        let biesel = 2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd);
        let omega = std::f64::consts::TAU / t;
        let rate = at(Some(t)).rate(g);
        assert!((rate - omega / biesel).abs() < 1e-12 * rate, "{rate}");
        assert!(rate > 1.05 * omega / kd, "{rate} against the flux's {}", omega / kd);
        assert!((at(Some(t)).celerity(g) - omega / k).abs() < 1e-12);
        // A 20 s wave in 0.3 m (kd 0.086): within 0.2 % of shallow water's.
        let long = at(Some(20.0)).rate(g);
        assert!((long / (g / d).sqrt() - 1.0).abs() < 2e-3, "{long}");
        assert_eq!(at(None).rate(g), (g / d).sqrt());
        assert_eq!(at(None).celerity(g), (g * d).sqrt());
    }

    #[test]
    fn profiles_and_series() {
        assert_eq!(Profile::Uniform(2.0).at(5.0), 2.0);
        let lin = Profile::Linear {
            v: [1.0, 3.0],
            z: [2.0, 3.0],
        };
        assert!((lin.at(2.5) - 2.0).abs() < 1e-12);
        let par = Profile::Parabolic {
            v: [0.0, 0.608, 3.0],
            z: [4.0, 4.5, 5.0],
        };
        for (z, v) in [(4.0, 0.0), (4.5, 0.608), (5.0, 3.0)] {
            assert!((par.at(z) - v).abs() < 1e-12);
        }
        let s = Series {
            samples: vec![(0.0, 2.0), (2.0, 0.0), (2.5, 0.0), (4.5, 2.0)],
        };
        assert_eq!(s.at(-1.0), 2.0);
        assert!((s.at(1.0) - 1.0).abs() < 1e-12);
        assert!((s.at(3.5) - 1.0).abs() < 1e-12);
        assert_eq!(s.at(9.0), 2.0);
    }

    fn coupled() -> CoupledInput {
        CoupledInput {
            swl: 0.3,
            depth: 0.3,
            section: vec![0.0, 1.0],
            z: vec![0.0, 0.2],
            xi: vec![0.0],
            eta_xi: vec![0.0, 0.1],
            samples: Vec::new(),
        }
    }

    fn sample(t: f64, scale: f64) -> CoupledSample {
        // u = scale · (1 + section index + 10 · z index), w = −u.
        let u: Vec<f64> = (0..2)
            .flat_map(|i| (0..2).map(move |j| scale * (1.0 + i as f64 + 10.0 * j as f64)))
            .collect();
        CoupledSample {
            t,
            eta: vec![0.01 * scale, 0.02 * scale],
            w: u.iter().map(|v| -v).collect(),
            u,
        }
    }

    /// Linear in time (clamped at the ends), bilinear in (section, z) (clamped to the grid).
    #[test]
    fn coupled_input_interpolates_and_clamps() {
        let mut c = coupled();
        assert_eq!(c.velocity(0.5, 0.0, 0.5, 0.1), (0.0, 0.0), "no samples: still");
        c.push(vec![sample(0.0, 1.0), sample(1.0, 3.0)]).expect("valid");
        // At t = 0.5 the scale is 2; at section 0.5, z 0.1: 2 · (1 + 0.5 + 5) = 13.
        let (u, w) = c.velocity(0.5, 0.0, 0.5, 0.1);
        assert!((u - 13.0).abs() < 1e-12 && (w + 13.0).abs() < 1e-12, "{u} {w}");
        assert!(
            (c.velocity(-1.0, 0.0, 0.0, 0.0).0 - 1.0).abs() < 1e-12,
            "clamped before"
        );
        assert!(
            (c.velocity(5.0, -3.0, 9.0, 9.0).0 - 3.0 * 12.0).abs() < 1e-12,
            "clamped after and above"
        );
        assert!((c.eta(0.25, 0.05) - 1.5 * 0.015).abs() < 1e-12);
        // A window's samples replace what they cover.
        c.push(vec![sample(1.0, 5.0), sample(2.0, 5.0)]).expect("valid");
        assert_eq!(c.samples.len(), 3);
        assert!((c.eta(1.0, 0.0) - 0.05).abs() < 1e-12);
    }

    /// Across the buffer (xi) too: linear between the grid's positions, clamped past them.
    #[test]
    fn coupled_input_interpolates_across_the_buffer() {
        let mut c = CoupledInput {
            xi: vec![-0.2, 0.0],
            ..coupled()
        };
        // u = 1 + section index + 10 · z index + 100 · xi index, w = 2u.
        let u: Vec<f64> = (0..2)
            .flat_map(|k| {
                (0..2).flat_map(move |i| (0..2).map(move |j| 1.0 + i as f64 + 10.0 * j as f64 + 100.0 * k as f64))
            })
            .collect();
        let s = |t| CoupledSample {
            t,
            eta: vec![0.0, 0.0],
            w: u.iter().map(|v| 2.0 * v).collect(),
            u: u.clone(),
        };
        let mut short = s(0.0);
        short.u.truncate(4);
        assert!(c.push(vec![short]).expect_err("size").contains("xi × section × z"));
        c.push(vec![s(0.0), s(1.0)]).expect("valid");
        // xi −0.05 is 3/4 of the way to the plane: 1 + 0.5 + 5 + 75.
        let (uu, ww) = c.velocity(0.5, -0.05, 0.5, 0.1);
        assert!((uu - 81.5).abs() < 1e-12 && (ww - 163.0).abs() < 1e-12, "{uu} {ww}");
        assert!(
            (c.velocity(0.5, -1.0, 0.0, 0.0).0 - 1.0).abs() < 1e-12,
            "clamped behind"
        );
        assert!(
            (c.velocity(0.5, 0.3, 0.0, 0.0).0 - 101.0).abs() < 1e-12,
            "clamped inside"
        );
    }

    /// The linear wave's head: the still water's plus the dynamic part, which decays to
    /// η/cosh(kd) at the bed, continuous at the still water level, hydrostatic as kd → 0.
    #[test]
    fn linear_wave_head_decays_with_depth() {
        let (swl, d, eta) = (0.3, 0.3, 0.02);
        let k = 1.37 / d;
        let bed = linear_wave_head(0.0, swl + eta, swl, d, k);
        assert!((bed - (d + eta / 1.37f64.cosh())).abs() < 1e-12, "{bed}");
        let below = linear_wave_head(swl - 1e-9, swl + eta, swl, d, k);
        let above = linear_wave_head(swl + 1e-9, swl + eta, swl, d, k);
        assert!((below - above).abs() < 1e-8 && (above - eta).abs() < 1e-8);
        assert_eq!(linear_wave_head(swl + 2.0 * eta, swl + eta, swl, d, k), 0.0);
        let shallow = linear_wave_head(0.1, swl - eta, swl, d, 1e-6);
        assert!((shallow - (swl - eta - 0.1)).abs() < 1e-9, "{shallow}");
    }

    /// An outlet absorbing a progressive wave η = a cos θ (its target still water): the flux
    /// form's correction carries out c·⟨η⟩ = 0 over a period, so the level holds; the linear
    /// form's carries out c a²/(2d), which only a fallen level would stop.
    #[test]
    fn the_flux_form_takes_out_no_mean_flow() {
        let a = Absorbing {
            swl: 0.3,
            depth: 0.3,
            gauge_dist: 0.05,
            period: Some(1.0),
        };
        let (amp, n) = (0.03, 1000);
        let c = a.rate(9.81) * a.depth;
        let mean = |flux: bool| {
            (0..n)
                .map(|i| {
                    let eta = amp * (std::f64::consts::TAU * i as f64 / n as f64).cos();
                    let factor = if flux { a.flux_factor(Some(a.swl + eta)) } else { 1.0 };
                    let u = eta * c / a.depth * factor;
                    u * (a.depth + eta)
                })
                .sum::<f64>()
                / n as f64
        };
        assert!(mean(true).abs() < 1e-12, "{}", mean(true));
        let linear = c * amp * amp / (2.0 * a.depth);
        assert!((mean(false) / linear - 1.0).abs() < 1e-9, "{} {linear}", mean(false));
        assert_eq!(a.flux_factor(None), 1.0);
    }

    #[test]
    fn coupled_input_refuses_bad_samples() {
        let mut c = coupled();
        let mut s = sample(0.0, 1.0);
        s.u[2] = f64::NAN;
        let e = c.push(vec![s, sample(1.0, 1.0)]).expect_err("NaN");
        assert!(e.contains("samples[0].u[2]"), "{e}");
        let mut s = sample(0.0, 1.0);
        s.eta.pop();
        assert!(c.push(vec![s]).expect_err("size").contains("eta"));
        assert!(
            c.push(vec![sample(1.0, 1.0), sample(1.0, 1.0)])
                .expect_err("order")
                .contains("increase")
        );
        assert!(c.samples.is_empty(), "nothing kept from refused windows");
    }

    #[test]
    fn solve_recovers_a_system() {
        let m = [
            [2.0, 1.0, -1.0, 0.0],
            [-3.0, -1.0, 2.0, 0.0],
            [-2.0, 1.0, 2.0, 0.0],
            [0.0; 4],
        ];
        let (x, det) = solve(m, [8.0, -11.0, -3.0, 0.0], 3).expect("regular");
        for (a, b) in x.iter().zip([2.0, 3.0, -1.0]) {
            assert!((a - b).abs() < 1e-12);
        }
        assert!((det + 1.0).abs() < 1e-12);
    }

    #[test]
    fn velocity_lerp_keeps_the_shape() {
        let s = Series {
            samples: vec![
                (
                    0.0,
                    Profile::Linear {
                        v: [1.0, 3.0],
                        z: [2.0, 3.0],
                    },
                ),
                (
                    2.0,
                    Profile::Linear {
                        v: [0.0, 0.0],
                        z: [2.0, 3.0],
                    },
                ),
            ],
        };
        let mid = s.at(1.0);
        assert!((mid.at(3.0) - 1.5).abs() < 1e-12);
    }
}
