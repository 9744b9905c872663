//! Gauges as DualSPHysics defines them (`special/gauges`, `_FmtXML_Gauges.xml`): free-surface
//! level along a line (SWL), velocity at a point, highest fluid near a vertical line, force on a
//! boundary body. Samples use the Wendland kernel and fluid particles only, as DualSPHysics does.

pub mod measure;

use glam::DVec3;

/// When a gauge measures and when it writes (times in s; dt 0 means every step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaugeTiming {
    pub compute_dt: f64,
    pub compute_start: f64,
    pub compute_end: f64,
    pub output: bool,
    pub output_dt: f64,
    pub output_start: f64,
    pub output_end: f64,
    pub save_vtk_part: bool,
}

impl GaugeTiming {
    /// Computed at every call over the whole run, never written (a gauge used internally, as
    /// AWAS's).
    pub fn every_step() -> GaugeTiming {
        GaugeTiming {
            compute_dt: 0.0,
            compute_start: 0.0,
            compute_end: f64::INFINITY,
            output: false,
            output_dt: 0.0,
            output_start: 0.0,
            output_end: f64::INFINITY,
            save_vtk_part: false,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum GaugeKind {
    /// Surface water level: the first point along point0 → point2 where the kernel-summed mass
    /// drops below `mass_limit` after having been above it.
    Swl {
        point0: DVec3,
        point2: DVec3,
        point_dp: f64,
        mass_limit: f64,
    },
    /// Kernel-weighted fluid velocity at a point (no Shepard normalisation, as DualSPHysics).
    Velocity { point: DVec3 },
    /// Highest fluid particle within `dist_limit` (horizontally) of the vertical line from point0.
    MaxZ {
        point0: DVec3,
        height: f64,
        dist_limit: f64,
    },
    /// Force of the fluid on the boundary particles of `mkbound`: Σ m a, from the pressure and
    /// viscous terms.
    Force { mkbound: u16, mk: u16 },
}

impl GaugeKind {
    /// DualSPHysics's file tag: `Gauges<tag>_<name>.csv`.
    pub fn tag(&self) -> &'static str {
        match self {
            GaugeKind::Swl { .. } => "SWL",
            GaugeKind::Velocity { .. } => "Vel",
            GaugeKind::MaxZ { .. } => "MaxZ",
            GaugeKind::Force { .. } => "Force",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct GaugeDef {
    pub name: String,
    pub kind: GaugeKind,
    pub timing: GaugeTiming,
}

/// One measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GaugeValue {
    Swl(DVec3),
    Velocity(DVec3),
    MaxZ(f64),
    Force(DVec3),
}

/// Tracks a gauge's next compute and output times, DualSPHysics's way: a sample is due at the
/// first step time at or after the next multiple of dt inside [start, end].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GaugeClock {
    compute_next: f64,
    output_next: f64,
}

impl GaugeClock {
    pub fn new() -> Self {
        GaugeClock {
            compute_next: 0.0,
            output_next: 0.0,
        }
    }

    /// Whether to compute at time t; if so the clock moves on.
    pub fn compute_due(&mut self, t: &GaugeTiming, time: f64) -> bool {
        if time >= self.compute_next && time >= t.compute_start && time <= t.compute_end {
            self.compute_next = next_multiple(t.compute_dt, time);
            true
        } else {
            false
        }
    }

    /// Whether a computed sample at time t is written; if so the clock moves on.
    /// The earliest time at which the next computation can fall due (infinite past the end).
    pub fn next_compute(&self, t: &GaugeTiming) -> f64 {
        let next = self.compute_next.max(t.compute_start);
        if next <= t.compute_end { next } else { f64::INFINITY }
    }

    pub fn output_due(&mut self, t: &GaugeTiming, time: f64) -> bool {
        if t.output && time >= self.output_next && time >= t.output_start && time <= t.output_end {
            self.output_next = next_multiple(t.output_dt, time);
            true
        } else {
            false
        }
    }
}

impl Default for GaugeClock {
    fn default() -> Self {
        Self::new()
    }
}

/// The smallest k·dt strictly greater than t (dt 0: every step, so t itself is "next").
fn next_multiple(dt: f64, t: f64) -> f64 {
    if dt <= 0.0 {
        return t;
    }
    let mut k = (t / dt).floor() + 1.0;
    if k * dt <= t {
        k += 1.0;
    }
    k * dt
}
