//! The buffer particles' values extrapolated from the fluid at their ghost nodes.

use super::*;
use crate::nsearch::{CellGrid, CellSort};
use crate::particles::{Kind, Particles};
use crate::sph::kernel::{Kernel, Wendland};
use glam::DVec3;

/// First-order corrected interpolation of density and velocity from the fluid (not the buffer)
/// around a ghost node, continued to the buffer particle by the gradients (the mDBC system of
/// `sph::mdbc`, in f64 on the host); Shepard where the system is ill-conditioned.
pub(crate) struct GhostInterpolator<'a> {
    pub(crate) p: &'a Particles,
    pub(crate) grid: &'a CellGrid,
    pub(crate) sort: &'a CellSort,
    pub(crate) ctx: &'a ZoneContext,
}

impl GhostInterpolator<'_> {
    /// (ρ, v) at `target` from the fluid around `ghost`; None with no fluid near the ghost.
    pub(crate) fn at(&self, ghost: DVec3, target: DVec3) -> Option<(f64, DVec3)> {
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
        let solved = (0..4).map(|q| crate::linalg::solve(m, rhs[q], n)).collect::<Vec<_>>();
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
