//! Open inlet/outlet boundary zones (DualSPHysics's `<inout>`; Tafuni et al. 2018, Verbrugghe
//! et al. 2019; docs/physics.md, "Absorption and open boundaries"); the GPU backend runs the same
//! rules on the device (`surfzone-gpu`, `sim/zones.rs`).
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
//! (`studies/box_decay`), and `inout_waves --full` (H/dp 8, coefh 1.2) went from H −5.3 %,
//! Kr 5.1 % to −2.5 %, 3.8 %.
//!
//! The data a zone imposes reaches it through [`ZoneInput`] — series from the scene or a file
//! today, the coupling server's samples next — so the physics here never knows the source.

mod absorbing;
pub mod damping;
mod ghost;
mod input;
pub mod relaxation;
mod set;
#[cfg(test)]
mod tests;
mod wave;
mod zone;

pub use absorbing::*;
use ghost::GhostInterpolator;
pub use input::*;
pub use set::*;
pub use wave::*;
pub use zone::*;
