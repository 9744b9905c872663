//! What a zone imposes, and where it comes from: velocity profiles over z, time series, the
//! velocity modes, and a coupling peer's gridded samples (`CoupledInput`).

use super::*;

/// A velocity profile over z: the speed along the zone's inward normal.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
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
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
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
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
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
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct CoupledSample {
    pub t: f64,
    pub eta: Vec<f64>,
    pub u: Vec<f64>,
    pub w: Vec<f64>,
}

/// A zone driven by a coupling peer (docs/coupling.md): the grid it declares and the samples
/// received. Values are interpolated linearly in time, clamped at both ends (DualSPHysics's
/// `JSphInOutGridData` rule), and linearly in each of (xi, section, z), clamped to the grid.
///
/// The velocity grid spans the buffer along the normal (`xi`), not only the plane: a wave's
/// phase changes across the buffer (k · layers · dp, 0.25 rad for 8 layers at H/dp 5 and kd 1),
/// and a profile taken at the plane and applied to the whole buffer makes the entering wave a
/// few per cent low (`studies/box_decay.rs`).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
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
