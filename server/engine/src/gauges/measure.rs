//! Gauge measurements on the current particle state, through the cell grid.

use super::{GaugeKind, GaugeValue};
use crate::nsearch::{CellGrid, CellSort};
use crate::particles::Particles;
use crate::sph::kernel::{Kernel, Wendland};
use glam::DVec3;

/// What a measurement reads: the sorted particles and the grid they were sorted on.
pub struct Probe<'a> {
    pub particles: &'a Particles,
    pub grid: &'a CellGrid,
    pub sort: &'a CellSort,
    pub h: f64,
    pub mass_fluid: f64,
    pub three_d: bool,
    /// Lowest z of the domain: MaxZ never reports less (DualSPHysics).
    pub domain_min_z: f64,
}

impl Probe<'_> {
    /// Σ_b f(b, W(|x − x_b|)) over fluid particles within 2h of x (across a periodic end of the
    /// grid too: the nearest image of each particle).
    fn sum_fluid(&self, x: DVec3, mut f: impl FnMut(usize, f64)) {
        let k = Wendland::new(self.h, self.three_d);
        let r2max = 4.0 * self.h * self.h;
        let g = self.grid;
        let x = g.wrap(x);
        let Some(c) = g.cell_of(x) else { return };
        let mut visit = |first: u32, last: u32, _: [f32; 3]| {
            for b in self.sort.fluid_run(first, last) {
                let mut d = x - self.particles.pos[b];
                for a in 0..3 {
                    if g.periodic[a] {
                        let len = g.period(a);
                        d[a] -= len * (d[a] / len).round();
                    }
                }
                let r2 = d.length_squared();
                if r2 < r2max && r2 >= 1e-18 {
                    f(b, k.w(r2 as f32) as f64);
                }
            }
        };
        if self.three_d {
            crate::nsearch::for_each_neighbour_row::<true>(g, c, g.cell as f32, &mut visit);
        } else {
            crate::nsearch::for_each_neighbour_row::<false>(g, c, g.cell as f32, &mut visit);
        }
    }

    /// Kernel-summed mass at x: Σ_b W m_b/ρ_b · m_b (DualSPHysics's SWL measure).
    pub fn mass_at(&self, x: DVec3) -> f64 {
        let m = self.mass_fluid;
        let mut s = 0.0;
        self.sum_fluid(x, |b, w| s += w * m / self.particles.rho[b] as f64 * m);
        s
    }

    pub fn velocity_at(&self, x: DVec3) -> DVec3 {
        let m = self.mass_fluid;
        let mut v = DVec3::ZERO;
        self.sum_fluid(x, |b, w| {
            v += self.particles.vel[b].as_dvec3() * (w * m / self.particles.rho[b] as f64)
        });
        v
    }

    /// Shepard-normalised velocity at x: Σ v_b W V_b / Σ W V_b (V_b = m/ρ_b), so that it is not
    /// reduced where the kernel is cut by the free surface; zero with no fluid near.
    pub fn shepard_velocity_at(&self, x: DVec3) -> DVec3 {
        let m = self.mass_fluid;
        let mut v = DVec3::ZERO;
        let mut wsum = 0.0;
        self.sum_fluid(x, |b, w| {
            let wv = w * m / self.particles.rho[b] as f64;
            v += self.particles.vel[b].as_dvec3() * wv;
            wsum += wv;
        });
        if wsum > 0.0 { v / wsum } else { DVec3::ZERO }
    }

    /// The surface along point0 → point2 (see [`swl_from_masses`]).
    pub fn swl(&self, point0: DVec3, point2: DVec3, point_dp: f64, mass_limit: f64) -> DVec3 {
        let points = swl_points(point0, point2, point_dp);
        let masses: Vec<f64> = points.iter().map(|p| self.mass_at(*p)).collect();
        swl_from_masses(&points, &masses, mass_limit)
    }

    /// Highest fluid z within `dist_limit` horizontally of point0, between point0.z and
    /// point0.z + height.
    pub fn max_z(&self, point0: DVec3, height: f64, dist_limit: f64) -> f64 {
        let mut zmax = f64::NEG_INFINITY;
        let nf = self.particles.len();
        for b in self.sort.n_boundary()..nf {
            let p = self.particles.pos[b];
            let (dx, dy) = (p.x - point0.x, if self.three_d { p.y - point0.y } else { 0.0 });
            if dx * dx + dy * dy <= dist_limit * dist_limit && p.z >= point0.z && p.z <= point0.z + height {
                zmax = zmax.max(p.z);
            }
        }
        zmax.max(self.domain_min_z)
    }

    pub fn measure(&self, kind: &GaugeKind, force: impl FnOnce(u16) -> DVec3) -> GaugeValue {
        match *kind {
            GaugeKind::Swl {
                point0,
                point2,
                point_dp,
                mass_limit,
            } => GaugeValue::Swl(self.swl(point0, point2, point_dp, mass_limit)),
            GaugeKind::Velocity { point } => GaugeValue::Velocity(self.velocity_at(point)),
            GaugeKind::MaxZ {
                point0,
                height,
                dist_limit,
            } => GaugeValue::MaxZ(self.max_z(point0, height, dist_limit)),
            GaugeKind::Force { mk, .. } => GaugeValue::Force(force(mk)),
        }
    }
}

/// The points an SWL gauge samples from point0 to point2, about `point_dp` apart: the first at
/// point0, the last at point2 (DualSPHysics's count: a remainder of a tenth of `point_dp` or
/// more adds a point).
pub fn swl_points(point0: DVec3, point2: DVec3, point_dp: f64) -> Vec<DVec3> {
    let len = (point2 - point0).length();
    let mut n = (len / point_dp).floor() as usize;
    if len - n as f64 * point_dp >= 0.1 * point_dp {
        n += 1;
    }
    let n = n.max(1);
    let d = (point2 - point0) / n as f64;
    (0..=n).map(|k| point0 + d * k as f64).collect()
}

/// The surface along the points of [`swl_points`] given the kernel-summed mass at each: where the
/// mass first drops below `mass_limit` after having been above it, interpolated linearly; the
/// last point if it never drops, the first if it was never above.
pub fn swl_from_masses(points: &[DVec3], masses: &[f64], mass_limit: f64) -> DVec3 {
    let d = if points.len() > 1 {
        points[1] - points[0]
    } else {
        DVec3::ZERO
    };
    let mut mpre = 0.0;
    for (p, &m) in points.iter().zip(masses) {
        if m > mass_limit {
            mpre = m;
        } else if m < mass_limit && mpre != 0.0 {
            let f = (mass_limit - mpre) / (m - mpre) - 1.0;
            return *p + d * f;
        }
    }
    if mpre != 0.0 {
        points[points.len() - 1]
    } else {
        points[0]
    }
}
