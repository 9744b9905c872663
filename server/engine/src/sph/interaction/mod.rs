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
//! one-layer DBC bed in 8 s (`studies/standing_wave.rs`, `docs/validation/wave_decay.md`).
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
use super::diffusion::DensityDiffusion;
use super::kernel::KernelKind;
use super::kernel::{CubicSpline, Kernel, Wendland};
use super::viscosity::ViscoKind;
use crate::nsearch::{CellGrid, CellSort, for_each_neighbour_row, for_each_neighbour_window};
use rayon::prelude::*;

mod inputs;
pub use inputs::*;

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
        // 9 rows in 3D, each one window or, across a periodic end of x, two.
        let mut rows = [(0u32, 0u32, [0f32; 3]); 18];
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
        let (px, py, pz, pw) = (a.p[0], a.p[1] + sh[1], a.p[2] + sh[2], a.p[3] + sh[0]);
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
            let (py, pz, pw) = (pa[1] + sh[1], pa[2] + sh[2], pa[3] + sh[0]);
            for b in self.sort.fluid_window(first, last) {
                let pb = self.inp.posc(b);
                let drx = (pa[0] - pb[0]) + (pw - pb[3]) * c.cell;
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
            let (py, pz, pw) = (pa[1] + sh[1], pa[2] + sh[2], pa[3] + sh[0]);
            for b in self.sort.fluid_window(first, last) {
                let pb = self.inp.posc(b);
                let dr = [
                    (pa[0] - pb[0]) + (pw - pb[3]) * c.cell,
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

// The candidate screening with AVX2 intrinsics (the engine's only `unsafe`).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx2;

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
mod tests;
