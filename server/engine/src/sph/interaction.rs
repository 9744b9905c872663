//! The particle interactions of one force evaluation, gather-only: each particle sums over its
//! neighbours and writes only its own derivatives, so the result does not depend on threads.
//!
//! Fluid particle a (Monaghan 1992; DualSPHysics's form):
//!   dv_a/dt = −Σ_b m_b [(P_a + P_b)/(ρ_a ρ_b) + Π_ab] ∇_a W_ab + g  (+ laminar term),
//!   dρ_a/dt =  Σ_b m_b (v_a − v_b)·∇_a W_ab + D_a (density diffusion).
//! The diffusion D_a sums over fluid neighbours only, and is left out altogether for a fluid
//! particle with any wall particle within 2h where `SphConstants::ddt_off_near_walls` (Molteni's
//! or Fourtakas's `DensityDT` 2 term with DBC walls), as DualSPHysics 4.2 and 5.4 do (their
//! `deltap1 = FLT_MAX` on a boundary neighbour; 5.4 also with mDBC walls, which surfzone does not
//! follow: `ddt_off_near_walls`). Next to a wall the fluid's support is
//! cut, and the diffusion of the cut sum drains the density, hence the pressure, of the layers
//! on the wall: with it, a closed tank's standing wave lost 1.4–2.1 % of its fluid through a
//! one-layer DBC bed in 8 s (`examples/standing_wave.rs`, `docs/validation/wave_decay.md`).
//! Boundary particle a (DBC, Crespo et al. 2007): only the continuity sum over fluid neighbours.
//!
//! Positions arrive as f32 offsets from the corner of each particle's cell; a pair's separation
//! is formed in the frame of the neighbour's cell, so precision does not depend on where in the
//! domain the pair is.
//!
//! On x86-64 CPUs with AVX2 (detected at run time) the fluid loop runs a second build of the
//! same code, `fluid_avx2`, whose screening, gathers and pair terms work 8 lanes at a time
//! (module `avx2`, the engine's only `unsafe`); it finds the same neighbours in the same order
//! and does the same operations, so both builds give the same bits (tested).

use super::SphConstants;
use super::eos::Tait;
use super::kernel::{CubicSpline, Kernel, Wendland};
use crate::nsearch::{CellGrid, CellSort, for_each_neighbour_row, for_each_neighbour_window};
use crate::particles::Particles;
use crate::scene::params::{DensityDiffusion, KernelKind, ViscoKind};
use rayon::prelude::*;

/// The sorted particle data a force evaluation reads (the layout a GPU kernel gets too).
#[derive(Debug, Clone, Default)]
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
    /// Fills the inputs from a sorted host state: cell offsets, velocity + density, pressure.
    pub fn fill(&mut self, grid: &CellGrid, sort: &CellSort, p: &Particles, eos: &Tait) {
        let n = p.len();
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
fn hydrostatic_ratio_m1(x: f32, inv_gamma: f32) -> f32 {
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

/// What a fluid particle brings to its pair sums: its offset in its own cell (the cell's x index
/// in the fourth lane; each row's y, z shift is added when that row is screened).
struct Side {
    p: [f32; 4],
    v: [f32; 3],
    rho: f32,
    /// P/ρ.
    q: f32,
    /// 1/ρ.
    inv: f32,
}

/// Running sums of one fluid particle, lane by lane: ace x, y, z, dρ/dt without the diffusion,
/// the ViscDt max, the density diffusion; and whether a wall particle was within 2h.
#[derive(Default)]
struct Acc {
    s: [[f32; LANES]; 6],
    near_wall: bool,
}

/// Most neighbours gathered before the pair terms run (more are handled in several batches).
const NB_CAP: usize = 256;

/// The neighbours of one fluid particle, gathered into lane arrays (one per rayon task, reused).
pub(crate) struct Neighbours {
    n: usize,
    b: [u32; NB_CAP],
    dr: [[f32; NB_CAP]; 3],
    rr2: [f32; NB_CAP],
    dv: [[f32; NB_CAP]; 3],
    rhob: [f32; NB_CAP],
    qb: [f32; NB_CAP],
    invb: [f32; NB_CAP],
    hyd: [f32; NB_CAP],
    /// mDBC2 walls: v_a minus the wall's viscous velocity.
    dvv: [[f32; NB_CAP]; 3],
    /// r² of the chunk of candidates being screened.
    scratch: [f32; CHUNK],
}

impl Neighbours {
    fn new() -> Box<Self> {
        Box::new(Neighbours {
            n: 0,
            b: [0; NB_CAP],
            dr: [[0.0; NB_CAP]; 3],
            rr2: [0.0; NB_CAP],
            dv: [[0.0; NB_CAP]; 3],
            rhob: [0.0; NB_CAP],
            qb: [0.0; NB_CAP],
            invb: [0.0; NB_CAP],
            hyd: [0.0; NB_CAP],
            dvv: [[0.0; NB_CAP]; 3],
            scratch: [0.0; CHUNK],
        })
    }
}

/// The LANES values of `v` from `g`.
#[inline(always)]
fn lane(v: &[f32; NB_CAP], g: usize) -> &[f32; LANES] {
    v[g..g + LANES]
        .try_into()
        .expect("lane group inside the neighbour arrays")
}

struct Ctx<'a, K> {
    k: K,
    c: Coefs,
    grid: &'a CellGrid,
    sort: &'a CellSort,
    inp: &'a KernelInputs,
}

impl<'a, K: Kernel> Ctx<'a, K> {
    fn new(k: K, c: &SphConstants, grid: &'a CellGrid, sort: &'a CellSort, inp: &'a KernelInputs) -> Self {
        Ctx {
            k,
            c: Coefs::new(c, grid),
            grid,
            sort,
            inp,
        }
    }

    /// Visits the windows of neighbour candidates of sorted particle `i`, row by row (first and
    /// last bin). In 3D they are cut to the kernel's sphere; in 2D, with a quarter as many
    /// candidates, cutting them did not pay (measured) and the windows are whole rows of cells
    /// (a 2D sort has one slab per cell, so bins are cells).
    #[inline(always)]
    fn windows<const D3: bool>(&self, i: usize, f: impl FnMut(u32, u32, [f32; 3])) {
        if D3 {
            let off = [self.inp.posc[0][i], self.inp.posc[1][i], self.inp.posc[2][i]];
            for_each_neighbour_window::<D3>(self.grid, self.inp.cells[i], off, self.sort.slabs, self.c.cell, f);
        } else {
            debug_assert_eq!(self.sort.slabs, 1, "2D sorts whole cells");
            for_each_neighbour_row::<D3>(self.grid, self.inp.cells[i], self.c.cell, f);
        }
    }

    /// Derivatives of fluid particle `i`: (ace xyz, dρ/dt) and its largest ViscDt term.
    ///
    /// The neighbours are gathered first, all rows together, into the lane arrays of `nb`
    /// (fluid, then boundary neighbours), and the pair terms then run over those arrays LANES at
    /// a time. Gathering apart from the arithmetic keeps the arithmetic vectorised and its loads
    /// clear of the stores that just filled the arrays.
    #[inline(always)]
    fn fluid<const D3: bool, const LAM: bool, const DDT: u8, const AVX: bool>(
        &self,
        i: usize,
        nb: &mut Neighbours,
    ) -> ([f32; 4], f32) {
        let c = &self.c;
        let pa = self.inp.posc(i);
        let [vax, vay, vaz, rhoa] = self.inp.velrho[i];
        let [qa, inva] = self.inp.pq[i];
        let a = Side {
            p: pa,
            v: [vax, vay, vaz],
            rho: rhoa,
            q: qa,
            inv: inva,
        };
        let mut acc = Acc::default();
        // The windows once, for the fluid and the boundary neighbours.
        let mut rows = [(0u32, 0u32, [0f32; 3]); 9];
        let mut n_rows = 0;
        self.windows::<D3>(i, |first, last, sh| {
            rows[n_rows] = (first, last, sh);
            n_rows += 1;
        });
        let rows = &rows[..n_rows];
        nb.n = 0;
        for &(first, last, sh) in rows {
            self.screen::<D3, LAM, DDT, true, AVX>(&a, sh, self.sort.fluid_window(first, last), nb, &mut acc);
        }
        self.pair_terms::<D3, LAM, DDT, true, AVX>(&a, nb, &mut acc);
        nb.n = 0;
        for &(first, last, sh) in rows {
            self.screen::<D3, LAM, DDT, false, AVX>(&a, sh, self.sort.boundary_window(first, last), nb, &mut acc);
        }
        self.pair_terms::<D3, LAM, DDT, false, AVX>(&a, nb, &mut acc);
        let mut sum = [0f32; 4];
        for k in 0..4 {
            sum[k] = acc.s[k].iter().sum();
        }
        let viscdt = acc.s[4].iter().fold(0f32, |m, &v| m.max(v));
        if !(c.ddt_wall_off && acc.near_wall) {
            sum[3] += acc.s[5].iter().sum::<f32>();
        }
        (
            [
                sum[0] + c.gravity[0],
                sum[1] + c.gravity[1],
                sum[2] + c.gravity[2],
                sum[3],
            ],
            viscdt,
        )
    }

    /// Appends to `nb` the candidates of `range` within 2h of `a` (the row's frame is `a`'s
    /// shifted by `sh`). A branch-free pass computes r² for a chunk, a second keeps the indices
    /// within range: the in-or-out test on every candidate would otherwise be a branch the CPU
    /// mispredicts about one time in three. The test is one unsigned compare on the bits of r²
    /// (non-negative floats order as their bits): 1e-18 ≤ r² < 4h², which also drops a NaN.
    #[inline(always)]
    fn screen<const D3: bool, const LAM: bool, const DDT: u8, const FLUID_B: bool, const AVX: bool>(
        &self,
        a: &Side,
        sh: [f32; 3],
        range: std::ops::Range<usize>,
        nb: &mut Neighbours,
        acc: &mut Acc,
    ) {
        let c = &self.c;
        let (px, py, pz, pw) = (a.p[0], a.p[1] + sh[1], a.p[2] + sh[2], a.p[3]);
        let lo = 1e-18f32.to_bits();
        let span = c.four_h2.to_bits() - lo;
        let [xs, ys, zs, ws] = &self.inp.posc;
        let mut start = range.start;
        while start < range.end {
            let end = (start + CHUNK).min(range.end);
            let len = end - start;
            if nb.n + CHUNK > NB_CAP {
                self.pair_terms::<D3, LAM, DDT, FLUID_B, AVX>(a, nb, acc);
                nb.n = 0;
            }
            let (cx, cy, cz, cw) = (&xs[start..end], &ys[start..end], &zs[start..end], &ws[start..end]);
            #[cfg(target_arch = "x86_64")]
            if AVX {
                // SAFETY: AVX is only true inside `fluid_avx2`, which runs where `has_avx2()`.
                #[allow(unsafe_code)]
                unsafe {
                    nb.n = avx2::screen_chunk::<D3>([px, py, pz, pw], c.cell, c.four_h2, [cx, cy, cz, cw], start, nb);
                }
                start = end;
                continue;
            }
            let rr = &mut nb.scratch;
            for k in 0..len {
                let drx = (px - cx[k]) + (pw - cw[k]) * c.cell;
                let dry = if D3 { py - cy[k] } else { 0.0 };
                let drz = pz - cz[k];
                rr[k] = drx * drx + dry * dry + drz * drz;
            }
            let first = nb.n;
            let mut n = first;
            for (k, r) in nb.scratch[..len].iter().enumerate() {
                nb.b[n] = (start + k) as u32;
                n += usize::from(r.to_bits().wrapping_sub(lo) < span);
            }
            for j in first..n {
                let b = nb.b[j] as usize;
                nb.dr[0][j] = (px - xs[b]) + (pw - ws[b]) * c.cell;
                nb.dr[1][j] = if D3 { py - ys[b] } else { 0.0 };
                nb.dr[2][j] = pz - zs[b];
                nb.rr2[j] = nb.scratch[b - start];
            }
            nb.n = n;
            start = end;
        }
    }

    /// The sums of fluid particle `a` over the gathered neighbours `nb` (all fluid, or all
    /// boundary: `FLUID_B`). One division per pair (1/(r² + η²)) and one more for the viscous
    /// terms; (P_a + P_b)/(ρ_a ρ_b) is formed as (P_a/ρ_a)(1/ρ_b) + (P_b/ρ_b)(1/ρ_a).
    #[inline(always)]
    fn pair_terms<const D3: bool, const LAM: bool, const DDT: u8, const FLUID_B: bool, const AVX: bool>(
        &self,
        a: &Side,
        nb: &mut Neighbours,
        acc: &mut Acc,
    ) {
        let n = nb.n;
        if n == 0 {
            return;
        }
        let c = &self.c;
        let (mb, visco) = if FLUID_B {
            (c.mass_f, c.visco)
        } else {
            (c.mass_b, c.visco_b)
        };
        // Pad to whole lane groups: padding lanes sit at r = 2h, where the kernel gradient is
        // exactly 0, so they add nothing.
        let np = n.div_ceil(LANES) * LANES;
        let last = nb.b[n - 1];
        for k in n..np {
            nb.b[k] = last;
            nb.dr[0][k] = 0.0;
            nb.dr[1][k] = 0.0;
            nb.dr[2][k] = 0.0;
            nb.rr2[k] = c.four_h2;
        }
        acc.near_wall |= !FLUID_B;
        // Fourtakas's hydrostatic part (2, 3), over fluid pairs as the diffusion.
        let with_hyd = DDT >= 2 && FLUID_B;
        #[cfg(target_arch = "x86_64")]
        let gathered = if AVX {
            // SAFETY: AVX is only true inside `fluid_avx2`, which runs where `has_avx2()`.
            #[allow(unsafe_code)]
            unsafe {
                avx2::gather::<D3>(a.v, &self.inp.velrho, &self.inp.pq, nb, np);
                if with_hyd {
                    avx2::hydrostatic(c.rho0, c.ddt_gz, c.inv_gamma, nb, np);
                }
            }
            true
        } else {
            false
        };
        #[cfg(not(target_arch = "x86_64"))]
        let gathered = false;
        if !gathered {
            for k in 0..np {
                let b = nb.b[k] as usize;
                let vb = &self.inp.velrho[b];
                let [q_b, inv_b] = self.inp.pq[b];
                nb.dv[0][k] = a.v[0] - vb[0];
                nb.dv[1][k] = if D3 { a.v[1] - vb[1] } else { 0.0 };
                nb.dv[2][k] = a.v[2] - vb[2];
                nb.rhob[k] = vb[3];
                nb.qb[k] = q_b;
                nb.invb[k] = inv_b;
                if with_hyd {
                    nb.hyd[k] = c.rho0 * hydrostatic_ratio_m1(c.ddt_gz * nb.dr[2][k], self.c.inv_gamma);
                }
            }
        }
        // mDBC2 walls lend the viscous terms their own velocity
        // (`sph::mdbc::wall_viscous_velocity`); the same scalar loop in both builds.
        let wall_v = !FLUID_B && c.wall_visc;
        if wall_v {
            for k in 0..np {
                let w = self.inp.wall_visc[nb.b[k] as usize];
                nb.dvv[0][k] = a.v[0] - w[0];
                nb.dvv[1][k] = if D3 { a.v[1] - w[1] } else { 0.0 };
                nb.dvv[2][k] = a.v[2] - w[2];
            }
        }
        for g in (0..np).step_by(LANES) {
            let l_dr: [&[f32; LANES]; 3] = std::array::from_fn(|d| lane(&nb.dr[d], g));
            let l_dv: [&[f32; LANES]; 3] = std::array::from_fn(|d| lane(&nb.dv[d], g));
            let l_dvv: [&[f32; LANES]; 3] = if wall_v {
                std::array::from_fn(|d| lane(&nb.dvv[d], g))
            } else {
                l_dv
            };
            let (l_rr2, l_rhob, l_qb, l_invb) =
                (lane(&nb.rr2, g), lane(&nb.rhob, g), lane(&nb.qb, g), lane(&nb.invb, g));
            let l_hyd = lane(&nb.hyd, g);
            for l in 0..LANES {
                let (drx, dry, drz, rr2) = (l_dr[0][l], l_dr[1][l], l_dr[2][l], l_rr2[l]);
                let fac = self.k.fac(rr2);
                let (frx, fry, frz) = (fac * drx, fac * dry, fac * drz);
                let (dvx, dvy, dvz) = (l_dv[0][l], l_dv[1][l], l_dv[2][l]);
                let rhob = l_rhob[l];
                // Pressure gradient: −m_b (P_a + P_b)/(ρ_a ρ_b) ∇W.
                let p_vpm = -(a.q * l_invb[l] + l_qb[l] * a.inv) * mb;
                let mut ax = p_vpm * frx;
                let mut ay = p_vpm * fry;
                let mut az = p_vpm * frz;
                // Continuity.
                let arho = mb * (dvx * frx + dvy * fry + dvz * frz);
                let inv_r2 = 1.0 / (rr2 + c.eta2);
                // The viscous terms' velocity difference (a wall's viscous velocity on mDBC2).
                let (dvx, dvy, dvz) = (l_dvv[0][l], l_dvv[1][l], l_dvv[2][l]);
                let dot = dvx * drx + dvy * dry + dvz * drz;
                let dot_rr2 = dot * inv_r2;
                let rfr = fac * rr2;
                if LAM {
                    // Laminar (Lo & Shao 2002): + m_b 4ν (r·∇W)/((ρa+ρb)(r²+η²)) v_ab.
                    let lam = mb * 4.0 * visco * rfr * inv_r2 / (a.rho + rhob);
                    ax += lam * dvx;
                    ay += lam * dvy;
                    az += lam * dvz;
                } else {
                    // Artificial viscosity (Monaghan 1992) with the constant c0, for
                    // approaching pairs: Π = −α c0 μ / ρ̄, μ = h v·r/(r² + η²).
                    let pi = -visco * c.c0 * c.h * dot_rr2 * 2.0 / (a.rho + rhob) * mb;
                    let pi = if dot < 0.0 { pi } else { 0.0 };
                    ax -= pi * frx;
                    ay -= pi * fry;
                    az -= pi * frz;
                }
                let mut ddt = 0.0;
                if DDT != 0 && FLUID_B {
                    // Density diffusion: Molteni & Colagrossi (2009), or Fourtakas et al.
                    // (2019) with the hydrostatic part of ρa − ρb removed.
                    let hyd = if with_hyd { l_hyd[l] } else { 0.0 };
                    let drho = a.rho - rhob + hyd;
                    ddt = c.ddt * drho * rfr * inv_r2 * (mb * l_invb[l]);
                }
                acc.s[0][l] += ax;
                acc.s[1][l] += ay;
                acc.s[2][l] += az;
                acc.s[3][l] += arho;
                acc.s[4][l] = acc.s[4][l].max(dot_rr2);
                acc.s[5][l] += ddt;
            }
        }
    }

    /// dρ/dt of boundary particle `i` from its fluid neighbours (DBC).
    #[inline(always)]
    fn boundary<const D3: bool>(&self, i: usize) -> [f32; 4] {
        let c = &self.c;
        let pa = self.inp.posc(i);
        let [vax, vay, vaz, _] = self.inp.velrho[i];
        let mut arho = 0f32;
        self.windows::<D3>(i, |first, last, sh| {
            let (py, pz) = (pa[1] + sh[1], pa[2] + sh[2]);
            for b in self.sort.fluid_window(first, last) {
                let pb = self.inp.posc(b);
                let drx = (pa[0] - pb[0]) + (pa[3] - pb[3]) * c.cell;
                let dry = if D3 { py - pb[1] } else { 0.0 };
                let drz = pz - pb[2];
                let rr2 = drx * drx + dry * dry + drz * drz;
                if rr2 >= c.four_h2 || rr2 < 1e-18 {
                    continue;
                }
                let fac = self.k.fac(rr2);
                let [vbx, vby, vbz, _] = self.inp.velrho[b];
                let dvy = if D3 { vay - vby } else { 0.0 };
                arho += c.mass_f * fac * ((vax - vbx) * drx + dvy * dry + (vaz - vbz) * drz);
            }
        });
        [0.0, 0.0, 0.0, arho]
    }

    /// Acceleration of boundary particle `i` due to its fluid neighbours (pressure and
    /// artificial or laminar viscosity), for force gauges: the force on a body is Σ m_a a_a.
    /// An mDBC2 wall takes its viscous velocity (`sph::mdbc`), so that the force on it is the
    /// reaction to the force it puts on the fluid.
    fn boundary_ace<const D3: bool, const LAM: bool>(&self, i: usize) -> [f32; 3] {
        let c = &self.c;
        let pa = self.inp.posc(i);
        let [mut vax, mut vay, mut vaz, rhoa] = self.inp.velrho[i];
        let pra = self.inp.press[i];
        // An mDBC2 wall's viscous velocity, as the fluid sees it (`pair_terms`).
        if c.wall_visc {
            [vax, vay, vaz] = self.inp.wall_visc[i];
        }
        let mut a = [0f32; 3];
        self.windows::<D3>(i, |first, last, sh| {
            let (py, pz) = (pa[1] + sh[1], pa[2] + sh[2]);
            for b in self.sort.fluid_window(first, last) {
                let pb = self.inp.posc(b);
                let dr = [
                    (pa[0] - pb[0]) + (pa[3] - pb[3]) * c.cell,
                    if D3 { py - pb[1] } else { 0.0 },
                    pz - pb[2],
                ];
                let rr2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
                if rr2 >= c.four_h2 || rr2 < 1e-18 {
                    continue;
                }
                let fac = self.k.fac(rr2);
                let fr = [fac * dr[0], fac * dr[1], fac * dr[2]];
                let [vbx, vby, vbz, rhob] = self.inp.velrho[b];
                let dv = [vax - vbx, if D3 { vay - vby } else { 0.0 }, vaz - vbz];
                let p_vpm = -(pra + self.inp.press[b]) / (rhoa * rhob) * c.mass_f;
                let dot = dv[0] * dr[0] + dv[1] * dr[1] + dv[2] * dr[2];
                let visc = if LAM {
                    let rfr = dr[0] * fr[0] + dr[1] * fr[1] + dr[2] * fr[2];
                    let lam = c.mass_f * 4.0 * c.visco_b * rfr / ((rhoa + rhob) * (rr2 + c.eta2));
                    [lam * dv[0], lam * dv[1], lam * dv[2]]
                } else if dot < 0.0 {
                    let amubar = c.h * dot / (rr2 + c.eta2);
                    let pi = (-c.visco_b * c.c0 * amubar / ((rhoa + rhob) * 0.5)) * c.mass_f;
                    [-pi * fr[0], -pi * fr[1], -pi * fr[2]]
                } else {
                    [0.0; 3]
                };
                for k in 0..3 {
                    a[k] += p_vpm * fr[k] + visc[k];
                }
            }
        });
        a
    }
}

/// The candidate screening with AVX2 intrinsics: the one place the engine uses `unsafe` (loads
/// and stores through pointers, always from slices whose length was checked).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx2 {
    use super::{CHUNK, NB_CAP, Neighbours};
    use std::arch::x86_64::*;

    /// For each 8-bit mask of kept lanes, the lanes to gather so the kept ones come first.
    const PACK: [[i32; 8]; 256] = {
        let mut t = [[0i32; 8]; 256];
        let mut m = 0;
        while m < 256 {
            let (mut j, mut l) = (0, 0);
            while l < 8 {
                if m & (1 << l) != 0 {
                    t[m][j] = l;
                    j += 1;
                }
                l += 1;
            }
            m += 1;
        }
        t
    };

    /// Screens the candidates `cand` (x, y, z offsets and the cell's x index; sorted indices
    /// from `start`) against particle `p` (the row's frame), appending those with
    /// 1e-18 ≤ r² < 4h² to `nb` exactly as the scalar loop does: same r², same order.
    /// Returns the new neighbour count.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn screen_chunk<const D3: bool>(
        p: [f32; 4],
        cell: f32,
        four_h2: f32,
        cand: [&[f32]; 4],
        start: usize,
        nb: &mut Neighbours,
    ) -> usize {
        let [cx, cy, cz, cw] = cand;
        let len = cx.len();
        assert!(len <= CHUNK && cy.len() == len && cz.len() == len && cw.len() == len);
        assert!(nb.n + CHUNK <= NB_CAP, "room for a whole chunk");
        let mut n = nb.n;
        let (vpx, vpy, vpz, vpw) = (
            _mm256_set1_ps(p[0]),
            _mm256_set1_ps(p[1]),
            _mm256_set1_ps(p[2]),
            _mm256_set1_ps(p[3]),
        );
        let (vcell, vlo, vhi) = (_mm256_set1_ps(cell), _mm256_set1_ps(1e-18), _mm256_set1_ps(four_h2));
        let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let zero = _mm256_setzero_ps();
        let mut k = 0;
        while k + 8 <= len {
            // SAFETY (loads): k + 8 <= len, the length of every candidate slice.
            let (x, y, z, w) = unsafe {
                (
                    _mm256_loadu_ps(cx.as_ptr().add(k)),
                    _mm256_loadu_ps(cy.as_ptr().add(k)),
                    _mm256_loadu_ps(cz.as_ptr().add(k)),
                    _mm256_loadu_ps(cw.as_ptr().add(k)),
                )
            };
            let drx = _mm256_add_ps(_mm256_sub_ps(vpx, x), _mm256_mul_ps(_mm256_sub_ps(vpw, w), vcell));
            let dry = if D3 { _mm256_sub_ps(vpy, y) } else { zero };
            let drz = _mm256_sub_ps(vpz, z);
            let rr = if D3 {
                _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(drx, drx), _mm256_mul_ps(dry, dry)),
                    _mm256_mul_ps(drz, drz),
                )
            } else {
                // The scalar loop adds dry² = 0 too: x + 0 = x, so the sum is the same.
                _mm256_add_ps(_mm256_mul_ps(drx, drx), _mm256_mul_ps(drz, drz))
            };
            let keep = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GE_OQ>(rr, vlo),
                _mm256_cmp_ps::<_CMP_LT_OQ>(rr, vhi),
            );
            let mask = _mm256_movemask_ps(keep) as usize;
            if mask != 0 {
                // SAFETY (table load): PACK has 256 rows of 8 i32.
                let perm = unsafe { _mm256_loadu_si256(PACK[mask].as_ptr().cast()) };
                let idx = _mm256_add_epi32(_mm256_set1_epi32((start + k) as i32), iota);
                // SAFETY (stores): n + 8 <= nb.n + k + 8 <= nb.n + CHUNK <= NB_CAP, the length
                // of every neighbour array; lanes past the kept ones are overwritten later or
                // lie past the count.
                debug_assert!(n + 8 <= NB_CAP);
                unsafe {
                    _mm256_storeu_si256(nb.b.as_mut_ptr().add(n).cast(), _mm256_permutevar8x32_epi32(idx, perm));
                    _mm256_storeu_ps(nb.dr[0].as_mut_ptr().add(n), _mm256_permutevar8x32_ps(drx, perm));
                    _mm256_storeu_ps(nb.dr[1].as_mut_ptr().add(n), _mm256_permutevar8x32_ps(dry, perm));
                    _mm256_storeu_ps(nb.dr[2].as_mut_ptr().add(n), _mm256_permutevar8x32_ps(drz, perm));
                    _mm256_storeu_ps(nb.rr2.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(rr, perm));
                }
                n += mask.count_ones() as usize;
            }
            k += 8;
        }
        // The tail (fewer than 8), one candidate at a time with the same operations. Handing it
        // to `screen`'s two scalar passes instead was measured 2–7 % slower per particle-step
        // (21k dam break, 1 thread, best of 4 and of 6): a 2D row has about 13 candidates, so
        // the tail is a large share of the screening.
        let (lo, span) = (1e-18f32.to_bits(), four_h2.to_bits() - 1e-18f32.to_bits());
        while k < len {
            let drx = (p[0] - cx[k]) + (p[3] - cw[k]) * cell;
            let dry = if D3 { p[1] - cy[k] } else { 0.0 };
            let drz = p[2] - cz[k];
            let rr = drx * drx + dry * dry + drz * drz;
            if rr.to_bits().wrapping_sub(lo) < span {
                nb.b[n] = (start + k) as u32;
                nb.dr[0][n] = drx;
                nb.dr[1][n] = dry;
                nb.dr[2][n] = drz;
                nb.rr2[n] = rr;
                n += 1;
            }
            k += 1;
        }
        n
    }

    /// Fills `nb`'s v_a − v_b, ρ_b, P_b/ρ_b and 1/ρ_b for its first `np` neighbours (a whole
    /// number of lane groups) with 8-lane gathers: the values the scalar loop copies.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn gather<const D3: bool>(
        va: [f32; 3],
        velrho: &[[f32; 4]],
        pq: &[[f32; 2]],
        nb: &mut Neighbours,
        np: usize,
    ) {
        assert!(np.is_multiple_of(8) && np <= NB_CAP && pq.len() == velrho.len() && !velrho.is_empty());
        assert!(velrho.len() <= i32::MAX as usize / 4, "gather offsets fit in i32");
        // The gathers read through raw offsets, so every index is clamped to the last particle
        // (a no-op: the screening only keeps indices of particles).
        let last = _mm256_set1_epi32((velrho.len() - 1) as i32);
        let vr = velrho.as_ptr().cast::<f32>();
        let q = pq.as_ptr().cast::<f32>();
        let (vax, vay, vaz) = (_mm256_set1_ps(va[0]), _mm256_set1_ps(va[1]), _mm256_set1_ps(va[2]));
        for g in (0..np).step_by(8) {
            // SAFETY: g + 8 <= np <= NB_CAP; every b <= velrho.len() − 1 (clamped), so 4b + 3
            // and 2b + 1 are inside `velrho` and `pq`.
            unsafe {
                let b = _mm256_min_epu32(_mm256_loadu_si256(nb.b.as_ptr().add(g).cast()), last);
                let b4 = _mm256_slli_epi32::<2>(b);
                let b2 = _mm256_slli_epi32::<1>(b);
                let one = _mm256_set1_epi32(1);
                let vbx = _mm256_i32gather_ps::<4>(vr, b4);
                let vbz = _mm256_i32gather_ps::<4>(vr, _mm256_add_epi32(b4, _mm256_set1_epi32(2)));
                let rhob = _mm256_i32gather_ps::<4>(vr, _mm256_add_epi32(b4, _mm256_set1_epi32(3)));
                let qb = _mm256_i32gather_ps::<4>(q, b2);
                let invb = _mm256_i32gather_ps::<4>(q, _mm256_add_epi32(b2, one));
                _mm256_storeu_ps(nb.dv[0].as_mut_ptr().add(g), _mm256_sub_ps(vax, vbx));
                let dvy = if D3 {
                    let vby = _mm256_i32gather_ps::<4>(vr, _mm256_add_epi32(b4, one));
                    _mm256_sub_ps(vay, vby)
                } else {
                    _mm256_setzero_ps()
                };
                _mm256_storeu_ps(nb.dv[1].as_mut_ptr().add(g), dvy);
                _mm256_storeu_ps(nb.dv[2].as_mut_ptr().add(g), _mm256_sub_ps(vaz, vbz));
                _mm256_storeu_ps(nb.rhob.as_mut_ptr().add(g), rhob);
                _mm256_storeu_ps(nb.qb.as_mut_ptr().add(g), qb);
                _mm256_storeu_ps(nb.invb.as_mut_ptr().add(g), invb);
            }
        }
    }

    /// Fourtakas's hydrostatic term ρ0 ((1 + ddt_gz Δz)^(1/γ) − 1) of `nb`'s first `np`
    /// neighbours: 8 lanes of `hydrostatic_ratio_m1`'s series where all 8 are inside its
    /// range, the scalar function otherwise; the same operations either way.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn hydrostatic(rho0: f32, ddt_gz: f32, inv_gamma: f32, nb: &mut Neighbours, np: usize) {
        assert!(np.is_multiple_of(8) && np <= NB_CAP);
        let a = inv_gamma;
        let c2 = a * (a - 1.0) * 0.5;
        let c3 = c2 * (a - 2.0) / 3.0;
        let c4 = c3 * (a - 3.0) * 0.25;
        let (va, vc2, vc3, vc4) = (
            _mm256_set1_ps(a),
            _mm256_set1_ps(c2),
            _mm256_set1_ps(c3),
            _mm256_set1_ps(c4),
        );
        let (vgz, vrho0, lim) = (_mm256_set1_ps(ddt_gz), _mm256_set1_ps(rho0), _mm256_set1_ps(0.05));
        let abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff));
        for g in (0..np).step_by(8) {
            // SAFETY: g + 8 <= np <= NB_CAP.
            let dz = unsafe { _mm256_loadu_ps(nb.dr[2].as_ptr().add(g)) };
            let x = _mm256_mul_ps(vgz, dz);
            let small = _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_and_ps(x, abs_mask), lim);
            if _mm256_movemask_ps(small) == 0xff {
                let t = _mm256_add_ps(vc3, _mm256_mul_ps(x, vc4));
                let t = _mm256_add_ps(vc2, _mm256_mul_ps(x, t));
                let t = _mm256_add_ps(va, _mm256_mul_ps(x, t));
                let r = _mm256_mul_ps(vrho0, _mm256_mul_ps(x, t));
                // SAFETY: as the load.
                unsafe { _mm256_storeu_ps(nb.hyd.as_mut_ptr().add(g), r) };
            } else {
                for k in g..g + 8 {
                    nb.hyd[k] = rho0 * super::hydrostatic_ratio_m1(ddt_gz * nb.dr[2][k], inv_gamma);
                }
            }
        }
    }
}

/// Candidates screened per pass of the two-pass pair loop.
const CHUNK: usize = 64;

/// Pairs evaluated together in the lane arrays of the pair loop.
const LANES: usize = 8;

/// Minimum number of particles per parallel task: big enough to amortise scheduling.
const MIN_TASK: usize = 128;

/// Whether this CPU runs the pair loops' AVX2 build (`fluid_avx2`). Checked at run time, so one
/// binary runs everywhere; std caches the answer.
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `Ctx::fluid` compiled for AVX2: candidates are screened 8 at a time and packed with a
/// permutation (`avx2::screen_chunk`), and the pair terms run 8 lanes to a register instead of
/// the baseline's 4 (SSE2). Only the instruction width changes: the neighbours, their order, the
/// operations and their order are the same (no fused multiply-add; Rust does not contract
/// `a * b + c`), so the results are bit-identical to the baseline build's.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fluid_avx2<K: Kernel, const D3: bool, const LAM: bool, const DDT: u8>(
    ctx: &Ctx<K>,
    i: usize,
    nb: &mut Neighbours,
) -> ([f32; 4], f32) {
    ctx.fluid::<D3, LAM, DDT, true>(i, nb)
}

/// Derivatives of fluid particle `i` by the widest build this CPU runs.
#[inline(always)]
fn fluid_best<K: Kernel, const D3: bool, const LAM: bool, const DDT: u8>(
    ctx: &Ctx<K>,
    avx2: bool,
    i: usize,
    nb: &mut Neighbours,
) -> ([f32; 4], f32) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is `has_avx2()`: the CPU has the feature `fluid_avx2` is built for.
        #[allow(unsafe_code)]
        return unsafe { fluid_avx2::<K, D3, LAM, DDT>(ctx, i, nb) };
    }
    let _ = avx2;
    ctx.fluid::<D3, LAM, DDT, false>(i, nb)
}

fn run<K: Kernel, const D3: bool, const LAM: bool, const DDT: u8>(
    ctx: &Ctx<K>,
    mdbc: bool,
    deriv: &mut [[f32; 4]],
    avx2: bool,
) -> ForceSummary {
    let nb = ctx.sort.n_boundary();
    let (bound, fluid) = deriv.split_at_mut(nb);
    if mdbc {
        // mDBC sets boundary densities from ghost nodes before the evaluation (sph::mdbc).
        bound.fill([0.0; 4]);
    } else {
        bound
            .par_iter_mut()
            .with_min_len(MIN_TASK)
            .enumerate()
            .for_each(|(i, d)| *d = ctx.boundary::<D3>(i));
    }
    let (visc_dt_max, ace2_max) = fluid
        .par_iter_mut()
        .with_min_len(MIN_TASK)
        .enumerate()
        .map_init(Neighbours::new, |buf, (j, d)| {
            let (r, v) = fluid_best::<K, D3, LAM, DDT>(ctx, avx2, nb + j, buf);
            *d = r;
            (v, r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    ForceSummary {
        visc_dt_max,
        ace_max: ace2_max.sqrt(),
    }
}

/// The density diffusion of the pair loops: 0 none, 1 Molteni over fluid pairs, 2 Fourtakas over
/// fluid pairs, 3 Fourtakas over all pairs. The GPU kernels take the same codes.
///
/// With mDBC DualSPHysics runs Molteni's term over fluid–boundary pairs too; surfzone keeps it to
/// fluid pairs: on the `waves_decay` flume (H/dp = 5, 2 L) the boundary pairs cost 5 % of the
/// wave height (0.0710 against 0.0749 m at 2 L, measured here).
pub fn ddt_code(c: &SphConstants) -> u8 {
    match c.density_dt {
        DensityDiffusion::None => 0,
        DensityDiffusion::Molteni => 1,
        DensityDiffusion::Fourtakas => 2,
        DensityDiffusion::FourtakasFull => 3,
    }
}

fn dispatch<K: Kernel>(ctx: &Ctx<K>, c: &SphConstants, deriv: &mut [[f32; 4]], avx2: bool) -> ForceSummary {
    let lam = c.visco_kind == ViscoKind::Laminar;
    let ddt = ddt_code(c);
    let mdbc = c.mdbc;
    macro_rules! go {
        ($d3:literal) => {
            match (lam, ddt) {
                (false, 0) => run::<K, $d3, false, 0>(ctx, mdbc, deriv, avx2),
                (false, 1) => run::<K, $d3, false, 1>(ctx, mdbc, deriv, avx2),
                (false, 2) => run::<K, $d3, false, 2>(ctx, mdbc, deriv, avx2),
                (false, _) => run::<K, $d3, false, 3>(ctx, mdbc, deriv, avx2),
                (true, 0) => run::<K, $d3, true, 0>(ctx, mdbc, deriv, avx2),
                (true, 1) => run::<K, $d3, true, 1>(ctx, mdbc, deriv, avx2),
                (true, 2) => run::<K, $d3, true, 2>(ctx, mdbc, deriv, avx2),
                (true, _) => run::<K, $d3, true, 3>(ctx, mdbc, deriv, avx2),
            }
        };
    }
    if c.three_d { go!(true) } else { go!(false) }
}

/// Builds the interaction context for the scene's kernel and evaluates `$body` with it: the one
/// place where the kernel choice becomes a type.
macro_rules! with_ctx {
    ($c:expr, $grid:expr, $sort:expr, $inp:expr, $ctx:ident => $body:expr) => {{
        match $c.kernel {
            KernelKind::Wendland => {
                let $ctx = Ctx::new(Wendland::new($c.h, $c.three_d), $c, $grid, $sort, $inp);
                $body
            }
            KernelKind::CubicSpline => {
                let $ctx = Ctx::new(CubicSpline::new($c.h, $c.three_d), $c, $grid, $sort, $inp);
                $body
            }
        }
    }};
}

/// One force evaluation over all particles: `deriv[i]` = (dv/dt, dρ/dt) of sorted particle i.
pub fn compute_forces(
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    deriv: &mut [[f32; 4]],
) -> ForceSummary {
    compute_forces_with(c, grid, sort, inp, deriv, has_avx2())
}

/// `compute_forces` by the baseline build (`avx2` false) or the AVX2 one (true, only where
/// `has_avx2()`): the tests compare the two.
pub(crate) fn compute_forces_with(
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    deriv: &mut [[f32; 4]],
    avx2: bool,
) -> ForceSummary {
    let avx2 = avx2 && has_avx2();
    with_ctx!(c, grid, sort, inp, ctx => dispatch(&ctx, c, deriv, avx2))
}

/// Accelerations of the boundary particles `which` (sorted indices) due to the fluid.
pub fn boundary_accelerations(
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    which: &[usize],
) -> Vec<[f32; 3]> {
    let lam = c.visco_kind == ViscoKind::Laminar;
    with_ctx!(c, grid, sort, inp, ctx => which
        .iter()
        .map(|&i| match (c.three_d, lam) {
            (false, false) => ctx.boundary_ace::<false, false>(i),
            (false, true) => ctx.boundary_ace::<false, true>(i),
            (true, false) => ctx.boundary_ace::<true, false>(i),
            (true, true) => ctx.boundary_ace::<true, true>(i),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Scene, Simulation};

    /// A dam break (column 0.4 × 0.4 m, 0.4 m deep in 3D) at dp 0.02 (2D) or 0.04 (3D), with the
    /// given viscosity treatment and density diffusion, and `extra` parameters (XML).
    fn dam_break_with(three_d: bool, visco_treatment: u8, ddt: u8, extra: &str) -> Scene {
        let (dp, y0, y1) = if three_d { (0.04, -0.2, 0.6) } else { (0.02, 0.0, 0.0) };
        let (fy, fs, by, bs) = if three_d {
            (0.0, 0.4, -0.04, 0.84)
        } else {
            (-1.0, 2.0, -1.0, 2.0)
        };
        let xml = format!(
            r#"<case><casedef>
            <constantsdef><gravity x="0" y="0" z="-9.81" /><rhop0 value="1000" /><hswl value="0" auto="true" />
            <gamma value="7" /><speedsystem value="0" auto="true" /><coefsound value="20" />
            <speedsound value="0" auto="true" /><coefh value="1.0" /><cflnumber value="0.2" /></constantsdef>
            <mkconfig boundcount="240" fluidcount="9" />
            <geometry><definition dp="{dp}"><pointmin x="-0.2" y="{y0}" z="-0.2" /><pointmax x="1.4" y="{y1}" z="1" /></definition>
            <commands><mainlist><setdrawmode mode="full" /><setmkfluid mk="0" />
            <drawbox><boxfill>solid</boxfill><point x="0" y="{fy}" z="0" /><size x="0.4" y="{fs}" z="0.4" /></drawbox>
            <setmkbound mk="0" />
            <drawbox><boxfill>bottom | left | right | front | back</boxfill><point x="0" y="{by}" z="0" /><size x="1" y="{bs}" z="0.8" /></drawbox>
            </mainlist></commands></geometry></casedef>
            <execution><parameters><parameter key="StepAlgorithm" value="2" />
            <parameter key="ViscoTreatment" value="{visco_treatment}" /><parameter key="Visco" value="{visco}" />
            <parameter key="DensityDT" value="{ddt}" /><parameter key="TimeMax" value="1" /><parameter key="TimeOut" value="1" />
            {extra}</parameters></execution></case>"#,
            visco = if visco_treatment == 3 { 1e-6 } else { 0.01 },
        );
        Scene::from_xml(&xml, "dam_break.xml").expect("scene")
    }

    /// The AVX2 build of the pair loops (packed screening, gathers, 8-lane pair terms) gives the
    /// baseline build's derivatives and time-step terms bit for bit: same neighbours, same order,
    /// same operations. Checked on a moving dam break in 2D and 3D, with artificial and laminar
    /// viscosity and each density diffusion (Fourtakas's hydrostatic series included).
    #[test]
    fn avx2_build_matches_baseline_bit_for_bit() {
        if !has_avx2() {
            eprintln!("this CPU has no AVX2: only the baseline build runs here");
        }
        for three_d in [false, true] {
            // The last two: no-slip mDBC2 walls (their viscous velocities).
            let no_slip = r#"<parameter key="Boundary" value="2" /><parameter key="SlipMode" value="2" />"#;
            for (visco, ddt, extra) in [
                (1, 0, ""),
                (1, 1, ""),
                (1, 2, ""),
                (1, 3, ""),
                (3, 2, ""),
                (1, 2, no_slip),
                (3, 1, no_slip),
            ] {
                let mut sim = Simulation::new(&dam_break_with(three_d, visco, ddt, extra)).expect("simulation");
                for _ in 0..40 {
                    sim.step().expect("step");
                }
                let (d0, d1, s0, s1) = sim.derivatives_both_builds();
                assert!(d0.iter().flatten().any(|x| *x != 0.0));
                let differ = d0
                    .iter()
                    .zip(&d1)
                    .position(|(a, b)| a.map(f32::to_bits) != b.map(f32::to_bits));
                assert_eq!(
                    differ, None,
                    "3D {three_d}, visco {visco}, ddt {ddt}, {extra}: first differing particle"
                );
                assert_eq!(s0.visc_dt_max.to_bits(), s1.visc_dt_max.to_bits());
                assert_eq!(s0.ace_max.to_bits(), s1.ace_max.to_bits());
            }
        }
    }

    /// As DualSPHysics: Molteni's (1) and Fourtakas's (2) diffusion are left out for fluid with
    /// a DBC wall particle within 2h, while `DensityDT` 3 and mDBC walls keep it there and every
    /// code keeps it away from the walls. Checked on a moving 2D dam break against the
    /// same state's derivatives without diffusion.
    #[test]
    fn diffusion_is_left_out_next_to_walls_as_dualsphysics_does() {
        let mdbc = r#"<parameter key="Boundary" value="2" />"#;
        for (ddt, extra, off_near_walls) in [
            (1, "", true),
            (2, "", true),
            (3, "", false),
            (1, mdbc, false),
            (2, mdbc, false),
        ] {
            let mut sim = Simulation::new(&dam_break_with(false, 1, ddt, extra)).expect("simulation");
            for _ in 0..60 {
                sim.step().expect("step");
            }
            let h2 = 4.0 * sim.consts.h * sim.consts.h;
            let p = sim.particles().clone();
            let near: Vec<bool> = (0..p.len())
                .map(|i| {
                    p.kind[i].is_fluid()
                        && (0..p.len()).any(|b| !p.kind[b].is_fluid() && (p.pos[i] - p.pos[b]).length_squared() < h2)
                })
                .collect();
            let (with, _, _, _) = sim.derivatives_both_builds();
            let kept = sim.consts.density_dt;
            sim.consts.density_dt = DensityDiffusion::None;
            let (without, _, _, _) = sim.derivatives_both_builds();
            sim.consts.density_dt = kept;
            let (mut near_same, mut near_n, mut far_differ) = (0, 0, 0);
            for i in (0..p.len()).filter(|&i| p.kind[i].is_fluid()) {
                let same = with[i][3].to_bits() == without[i][3].to_bits();
                if near[i] {
                    near_n += 1;
                    near_same += usize::from(same);
                } else {
                    far_differ += usize::from(!same);
                }
            }
            assert!(
                near_n > 50 && far_differ > 50,
                "ddt {ddt} {extra}: {near_n} near, {far_differ} far differ"
            );
            if off_near_walls {
                assert_eq!(near_same, near_n, "ddt {ddt} {extra}: diffusion next to the walls");
            } else {
                assert!(
                    near_same < near_n / 10,
                    "ddt {ddt} {extra}: {near_same} of {near_n} without diffusion"
                );
            }
        }
    }

    /// Both branches are exact to 1e-6 relative (a few f32 ulps).
    #[test]
    fn hydrostatic_ratio_series_matches_powf() {
        for i in -200..=200 {
            let x = i as f32 * 0.0005;
            let exact = (1.0 + x as f64).powf(1.0 / 7.0) - 1.0;
            let s = hydrostatic_ratio_m1(x, 1.0 / 7.0) as f64;
            let tol = 1e-6 * exact.abs() + 1e-12;
            assert!((s - exact).abs() <= tol, "x={x}: {s} vs {exact}");
        }
    }
}
