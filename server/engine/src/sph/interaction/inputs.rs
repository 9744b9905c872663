//! What a force evaluation reads and returns: the sorted particle inputs (the layout a GPU
//! kernel gets too), the pair loops' constants in f32, and the step's summary.

use crate::nsearch::{CellGrid, CellSort};
use crate::particles::Particles;
use crate::sph::SphConstants;
use crate::sph::eos::Tait;
use rayon::prelude::*;

/// The sorted particle data a force evaluation reads (the layout a GPU kernel gets too).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct KernelInputs {
    /// Offset x, y, z from the corner of the particle's cell, and the cell's x index as f32:
    /// four arrays (structure of arrays, so that screening candidates reads them contiguously).
    pub posc: [Vec<f32>; 4],
    /// Velocity (x, y, z) and density.
    pub velrho: Vec<[f32; 4]>,
    pub press: Vec<f32>,
    /// P/ρ and 1/ρ, so that the pressure term needs no division.
    pub pq: Vec<[f32; 2]>,
    /// Cell coordinates (x, y, z) of each particle.
    pub cells: Vec<[u32; 3]>,
    /// The walls (the boundary particles, sorted): the velocity each lends to the fluid–wall
    /// viscosity, as `sph::mdbc::wall_viscous_velocity` sets it; filled and read only where
    /// `SphConstants::walls_lend_velocity`.
    pub wall_visc: Vec<[f32; 3]>,
}

impl KernelInputs {
    /// Fills the inputs from a sorted host state: cell offsets, velocity + density, pressure,
    /// for the particles the sort placed (the first `sort.cell.len()`; particles an open
    /// boundary zone appended since, at the end of the arrays, are not in the sort's cells until
    /// the next step sorts them).
    pub fn fill(&mut self, grid: &CellGrid, sort: &CellSort, p: &Particles, eos: &Tait) {
        let n = sort.cell.len().min(p.len());
        for a in &mut self.posc {
            a.resize(n, 0.0);
        }
        self.velrho.resize(n, [0.0; 4]);
        self.press.resize(n, 0.0);
        self.pq.resize(n, [0.0; 2]);
        self.cells.resize(n, [0; 3]);
        let [px, py, pz, pw] = &mut self.posc;
        px.par_iter_mut()
            .zip(py.par_iter_mut())
            .zip(pz.par_iter_mut())
            .zip(pw.par_iter_mut())
            .zip(self.velrho.par_iter_mut())
            .zip(self.press.par_iter_mut())
            .zip(self.pq.par_iter_mut())
            .zip(self.cells.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, (((((((ox, oy), oz), ow), vr), pr), pq), cc))| {
                let c = grid.coords(sort.cell[i]);
                *cc = c;
                let o = grid.offset_in(c, p.pos[i]);
                (*ox, *oy, *oz, *ow) = (o.x, o.y, o.z, c[0] as f32);
                let v = p.vel[i];
                let rho = p.rho[i];
                *vr = [v.x, v.y, v.z, rho];
                *pr = eos.pressure(rho);
                *pq = [*pr / rho, 1.0 / rho];
            });
    }

    /// Offset (x, y, z) and cell x index of sorted particle `i`.
    #[inline(always)]
    pub fn posc(&self, i: usize) -> [f32; 4] {
        [self.posc[0][i], self.posc[1][i], self.posc[2][i], self.posc[3][i]]
    }
}

/// What one evaluation returns besides the per-particle derivatives.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceSummary {
    /// max over pairs of v_ab·r_ab / (r² + η²) (DualSPHysics's ViscDt), for the time step.
    pub visc_dt_max: f32,
    /// max |dv/dt| over fluid particles (gravity included).
    pub ace_max: f32,
}

/// Coefficients of the interaction loops, in f32 (the GPU backend's kernels get the same).
#[derive(Debug, Clone, Copy)]
pub struct Coefs {
    /// Cell side, 2h.
    pub cell: f32,
    pub h: f32,
    pub eta2: f32,
    pub four_h2: f32,
    pub mass_f: f32,
    pub mass_b: f32,
    pub c0: f32,
    pub visco: f32,
    /// Visco · ViscoBoundFactor, for fluid–boundary pairs.
    pub visco_b: f32,
    /// Density diffusion coefficient 2 h δ c0.
    pub ddt: f32,
    pub rho0: f32,
    /// ρ0 |g| / B: Fourtakas's hydrostatic density ratio is (1 + ddt_gz Δz)^(1/γ).
    pub ddt_gz: f32,
    pub gravity: [f32; 3],
    pub inv_gamma: f32,
    /// `SphConstants::walls_lend_velocity`: fluid–wall pairs take the wall's viscous velocity
    /// from `KernelInputs::wall_visc` in the viscous terms and the time step's viscous term.
    pub wall_visc: bool,
    /// `SphConstants::ddt_off_near_walls`.
    pub ddt_wall_off: bool,
}

impl Coefs {
    pub fn new(c: &SphConstants, grid: &CellGrid) -> Self {
        Coefs {
            cell: grid.cell as f32,
            h: c.h as f32,
            eta2: c.eta2 as f32,
            four_h2: (4.0 * c.h * c.h) as f32,
            mass_f: c.mass_fluid as f32,
            mass_b: c.mass_bound as f32,
            c0: c.c0 as f32,
            visco: c.visco as f32,
            visco_b: (c.visco * c.visco_bound_factor) as f32,
            ddt: (2.0 * c.h * c.delta * c.c0) as f32,
            rho0: c.rho0() as f32,
            ddt_gz: (c.rho0() * c.gravity.z.abs() / c.eos.b) as f32,
            gravity: c.gravity.as_vec3().to_array(),
            inv_gamma: (1.0 / c.eos.gamma) as f32,
            wall_visc: c.walls_lend_velocity(),
            ddt_wall_off: c.ddt_off_near_walls(),
        }
    }
}

/// (1 + x)^(1/7) − 1, the hydrostatic density ratio of Fourtakas's term. Inside a kernel support
/// |x| = γ g |Δz| / c0² is of order 1e-3, where four terms of the binomial series are exact to
/// f32 (the next term is below x⁵); larger x takes expm1(a·ln1p(x)), which avoids the
/// cancellation of (1 + x)^a − 1 in f32.
#[inline(always)]
pub(crate) fn hydrostatic_ratio_m1(x: f32, inv_gamma: f32) -> f32 {
    if x.abs() < 0.05 {
        let a = inv_gamma;
        let c2 = a * (a - 1.0) * 0.5;
        let c3 = c2 * (a - 2.0) / 3.0;
        let c4 = c3 * (a - 3.0) * 0.25;
        x * (a + x * (c2 + x * (c3 + x * c4)))
    } else {
        (inv_gamma * x.ln_1p()).exp_m1()
    }
}
