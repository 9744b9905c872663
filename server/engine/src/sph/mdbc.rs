//! Modified dynamic boundary conditions (mDBC; English et al. 2021, Comp. Part. Mech. 9,
//! doi:10.1007/s40571-021-00403-3): the walls' densities from ghost nodes, and with mDBC2
//! (`SlipMode` 2 no-slip, 3 free slip) the velocity each wall lends to the fluid–wall viscosity
//! ([`wall_viscous_velocity`]). With `SlipMode` 1 the walls keep their own velocity.
//!
//! Each boundary particle b with a ghost vector g (`scene::normals`) gets its density from the
//! fluid around its ghost node r_g = r_b + g, mirrored across the wall. With dr = r_g − r_j and
//! V_j = m_j/ρ_j, the first-order Taylor expansion ρ_j ≈ ρ_g − ∇ρ·dr, weighted by V_j W and by
//! V_j ∇W and summed over the fluid j within 2h of r_g, gives the corrected (Liu & Liu 2006)
//! system
//!
//!   [ Σ V W       −Σ V W drᵀ    ] [ρ_g ]   [ Σ m W  ]
//!   [ Σ V ∇W      −Σ V ∇W drᵀ   ] [∇ρ  ] = [ Σ m ∇W ],
//!
//! solved here in f32 with the gradient rows multiplied by h and the gradient unknowns scaled
//! by h, which keeps every entry of order one and leaves the determinant unchanged. Then
//! ρ_b = ρ_g + ∇ρ·(r_b − r_g) = ρ_g − ∇ρ·g. Where the determinant is below 1e-3 (a ghost with
//! fluid on one side only) the zeroth-order Shepard value Σ m W / Σ V W is taken; with no fluid
//! near the ghost, ρ0. These are DualSPHysics's rules (`JSphCpu_mdbc.cpp`, read for them). The
//! result is held at ρ0 or more, as DualSPHysics's integrator holds every wall density
//! (`ComputeVelrhopBound`): a wall in tension would pull the fluid onto it.
//!
//! Unlike DualSPHysics, which corrects once per Symplectic step (in the predictor) and carries
//! the boundary density through the corrector by continuity, surfzone corrects before every
//! force evaluation and does no boundary continuity at all: one rule, the same on both
//! backends, and the corrector sees walls consistent with the predicted fluid.

use super::SphConstants;
use super::kernel::KernelKind;
use super::kernel::{CubicSpline, Kernel, Wendland};
use crate::nsearch::{CellGrid, CellSort, for_each_neighbour_row};
use crate::sph::interaction::KernelInputs;
use glam::Vec3;
use rayon::prelude::*;

/// mDBC's rule (`SlipMode`), as DualSPHysics 5.4 numbers them. Modes 2 and 3 share mDBC2's
/// density and differ in the velocity the walls lend to the fluid–wall viscosity
/// (`sph::mdbc::wall_viscous_velocity`); the walls' own velocity (their motion) is what the
/// continuity term sees in every mode.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipMode {
    /// 1: mDBC as English et al. 2021: the ghost's density carried to the wall particle by the
    /// fitted density gradient; the wall keeps its velocity.
    Vel0,
    /// 2 (no-slip) and 3 (free slip), DualSPHysics's mDBC2 density: the ghost's density, the
    /// hydrostatic pressure across the gap cloned onto the wall, Shepard where the fit is
    /// ill-conditioned, never below ρ0 where the ghost is nearly dry. No-slip walls lend the
    /// viscosity the tangential part of 2 v_wall − v_ghost, free-slip walls that of v_ghost.
    NoSlip,
    FreeSlip,
}

/// Boundary condition of the boundary particles (`Boundary`).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundaryMethod {
    /// Dynamic boundary conditions (Crespo et al. 2007): density by continuity (DualSPHysics 1).
    Dbc,
    /// Modified DBC (English et al. 2021): density from a ghost node mirrored across the wall
    /// (DualSPHysics 2); `SlipMode` picks the rule.
    Mdbc,
}

/// Below this |det| the first-order system is ill-conditioned: Shepard instead.
pub const DETERMINANT_LIMIT: f32 = 1e-3;

/// The ghost node of a particle at offset `off` in cell `c`, moved by `g`: its cell (clamped into
/// the grid, or on a periodic axis wrapped round it) and its offset in that cell, in the f32
/// arithmetic a device kernel uses.
#[inline]
pub fn ghost_cell(grid: &CellGrid, c: [u32; 3], off: [f32; 3], g: Vec3) -> ([u32; 3], [f32; 3]) {
    let cell = grid.cell as f32;
    let mut gc = [0u32; 3];
    let mut go = [0f32; 3];
    for a in 0..3 {
        let rel = c[a] as f32 * cell + off[a] + g[a];
        let n = grid.dims[a] as f32;
        let k = if grid.periodic[a] {
            (rel / cell).floor()
        } else {
            (rel / cell).floor().clamp(0.0, n - 1.0)
        };
        gc[a] = if grid.periodic[a] { k.rem_euclid(n) } else { k } as u32;
        go[a] = rel - k * cell;
    }
    (gc, go)
}

/// Solves the N×N system `m`·x = `rhs` (N = 3 in 2D, 4 in 3D; the arrays hold 4) with
/// [`crate::linalg::solve`]: x and the determinant, zeros where a pivot is exactly zero.
#[inline]
pub fn solve<const N: usize>(m: [[f32; 4]; 4], rhs: [f32; 4]) -> ([f32; 4], f32) {
    crate::linalg::solve(m, rhs, N).unwrap_or(([0.0; 4], 0.0))
}

/// The mDBC density of one boundary particle from the fluid around its ghost node, given the
/// ghost's cell `gc` and offset `go` there and the ghost vector `g`.
#[inline]
#[allow(clippy::too_many_arguments)] // the run's context, then the ghost
fn density_at_ghost<K: Kernel, const D3: bool>(
    k: &K,
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    gc: [u32; 3],
    go: [f32; 3],
    g: Vec3,
) -> Ghost {
    let cell = grid.cell as f32;
    let h = c.h as f32;
    let four_h2 = (4.0 * c.h * c.h) as f32;
    let mass = c.mass_fluid as f32;
    // Unknowns: ρ_g and h·∇ρ along the used axes (x, z in 2D; x, y, z in 3D).
    let axes: &[usize] = if D3 { &[0, 1, 2] } else { &[0, 2] };
    let mut m = [[0f32; 4]; 4];
    let mut rhs = [0f32; 4];
    let mut vel = [0f32; 3];
    let lend = c.walls_lend_velocity();
    for_each_neighbour_row::<D3>(grid, gc, cell, |first, last, sh| {
        let (py, pz) = (go[1] + sh[1], go[2] + sh[2]);
        for j in sort.fluid_run(first, last) {
            let pj = inp.posc(j);
            let dr = [
                (go[0] - pj[0]) + (gc[0] as f32 + sh[0] - pj[3]) * cell,
                if D3 { py - pj[1] } else { 0.0 },
                pz - pj[2],
            ];
            let rr2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
            if rr2 >= four_h2 {
                continue;
            }
            let w = k.w(rr2);
            let fac = k.fac(rr2);
            let vol = mass / inp.velrho[j][3];
            let vw = vol * w;
            m[0][0] += vw;
            rhs[0] += mass * w;
            if lend {
                for (v, &vj) in vel.iter_mut().zip(&inp.velrho[j][..3]) {
                    *v += vw * vj;
                }
            }
            for (col, &a) in axes.iter().enumerate() {
                m[0][col + 1] -= vw * dr[a] / h;
            }
            for (row, &a) in axes.iter().enumerate() {
                let gh = fac * dr[a] * h;
                m[row + 1][0] += vol * gh;
                rhs[row + 1] += mass * gh;
                for (col, &b) in axes.iter().enumerate() {
                    m[row + 1][col + 1] -= vol * gh * dr[b] / h;
                }
            }
        }
    });
    if m[0][0] <= 0.0 {
        return Ghost {
            rho: c.rho0() as f32,
            vel: None,
        };
    }
    let vel = Some(vel.map(|v| v / m[0][0]));
    if c.mdbc2 {
        return Ghost {
            rho: mdbc2_density::<D3>(c, &m, &rhs, g),
            vel,
        };
    }
    let (x, det) = if D3 { solve::<4>(m, rhs) } else { solve::<3>(m, rhs) };
    let rho = if det.abs() >= DETERMINANT_LIMIT {
        let mut rho = x[0];
        for (col, &a) in axes.iter().enumerate() {
            rho -= x[col + 1] * g[a] / h;
        }
        rho
    } else {
        rhs[0] / m[0][0]
    };
    // A wall never pulls on the fluid (the module's note): next to the free surface the ghosts'
    // cut kernel support extrapolates densities below ρ0.
    Ghost {
        rho: rho.max(c.rho0() as f32),
        vel,
    }
}

/// What the fluid around a ghost node gives its wall particle.
struct Ghost {
    /// The wall particle's density.
    rho: f32,
    /// The fluid's velocity at the ghost (Shepard: Σ V W v / Σ V W); `None` where no fluid is
    /// within 2h of the ghost (a dry wall).
    vel: Option<[f32; 3]>,
}

/// The velocity an mDBC2 wall particle lends to the fluid–wall viscosity (DualSPHysics 5.4's
/// rule): the tangential part, across the wall's normal n̂ = g/|g|, of 2 v_w − v_g (no-slip,
/// `SlipMode` 2: the ghost's velocity mirrored about the wall's) or of v_g (free slip, 3), with
/// v_w the wall's own velocity and v_g the fluid's at the ghost. A dry wall (no fluid near its
/// ghost) lends the tangential part of v_w.
///
/// DualSPHysics also drops a dry wall from the fluid's sums (mass 0); surfzone keeps its mass.
///
/// History and measurements: `docs/validation/walls.md` (`wall_viscous_velocity`).
pub fn wall_viscous_velocity(slip: SlipMode, g: Vec3, v_wall: [f32; 3], v_ghost: Option<[f32; 3]>) -> [f32; 3] {
    let n = g / g.length();
    let w = Vec3::from_array(v_wall);
    let v = match v_ghost.map(Vec3::from_array) {
        None => w,
        Some(vg) if slip == SlipMode::NoSlip => 2.0 * w - vg,
        Some(vg) => vg,
    };
    (v - n * v.dot(n)).to_array()
}

/// DualSPHysics's mDBC2 density of a wall particle (`SlipMode` 2 and 3) from its ghost's
/// assembled system `m`·x = `rhs` (with fluid near the ghost):
/// - the ghost's density: ρ0 or more, by Shepard, where the ghost is nearly dry (Σ V W < 0.1);
///   else the corrected value where the system is invertible (|det| ≥ 1e-3) and its scaled
///   condition number is at most 50; else Shepard;
/// - the wall's pressure is the ghost's plus the hydrostatic pressure across the gap,
///   p_b = p_g − ρ0 (g·n̂) |g|, n̂ = g/|g| pointing into the fluid, and its density the Tait
///   density of that pressure (DualSPHysics converts with c0² both ways; the same to first
///   order in ρ − ρ0).
///
/// DualSPHysics also subtracts the wall's own acceleration from g; surfzone leaves it out (the
/// wall-normal acceleration of a piston, ω²S/2 ≈ 1.2 m/s² in the flumes here, changes p_b by
/// ρ0 a |g|, under a tenth of the wave's dynamic pressure).
fn mdbc2_density<const D3: bool>(c: &SphConstants, m: &[[f32; 4]; 4], rhs: &[f32; 4], g: Vec3) -> f32 {
    let rho0 = c.rho0() as f32;
    let shepard = rhs[0] / m[0][0];
    let rho_g = if m[0][0] < 0.1 {
        shepard.max(rho0)
    } else {
        let (x, det) = if D3 { solve::<4>(*m, *rhs) } else { solve::<3>(*m, *rhs) };
        if det.abs() >= DETERMINANT_LIMIT && condition::<D3>(m, c.h as f32, c.dp as f32) <= CONDITION_LIMIT {
            x[0]
        } else {
            shepard
        }
    };
    let gap = g.length();
    let gravity = Vec3::new(c.gravity.x as f32, c.gravity.y as f32, c.gravity.z as f32);
    let p_b = c.eos.pressure(rho_g) - rho0 * gravity.dot(g / gap) * gap;
    // Tait has no density for p ≤ −B; a wall that far in tension (a degenerate fit under a
    // ceiling) is held just above it.
    let b = c.eos.b;
    c.eos.density_for_pressure((p_b as f64).max(-0.99 * b)) as f32
}

/// mDBC2's bound on the scaled condition number, above which Shepard is used (DualSPHysics).
pub const CONDITION_LIMIT: f32 = 50.0;

/// DualSPHysics's scaled condition number dp²·‖A‖∞·‖A⁻¹‖∞ of the unscaled system A, rebuilt
/// from the scaled one `m` (gradient rows × h, gradient unknowns / h).
fn condition<const D3: bool>(m: &[[f32; 4]; 4], h: f32, dp: f32) -> f32 {
    let n = if D3 { 4 } else { 3 };
    let mut a = [[0f32; 4]; 4];
    for r in 0..n {
        for c in 0..n {
            let rs = if r == 0 { 1.0 } else { 1.0 / h };
            let cs = if c == 0 { 1.0 } else { h };
            a[r][c] = m[r][c] * rs * cs;
        }
    }
    let norm = |x: &[[f32; 4]; 4]| {
        (0..n)
            .map(|r| (0..n).map(|c| x[r][c].abs()).sum::<f32>())
            .fold(0f32, f32::max)
    };
    let mut inv = [[0f32; 4]; 4];
    for c in 0..n {
        let mut e = [0f32; 4];
        e[c] = 1.0;
        let (x, _) = if D3 { solve::<4>(a, e) } else { solve::<3>(a, e) };
        for r in 0..n {
            inv[r][c] = x[r];
        }
    }
    dp * dp * norm(&a) * norm(&inv)
}

/// Sets the density of every boundary particle with a ghost vector from the fluid around its
/// ghost node (others keep ρ0), in the particles and in the kernel inputs (density, pressure,
/// P/ρ, 1/ρ). `ghost` is indexed by particle id; `idp` and `rho` are the sorted particles'.
pub fn correct_boundary_density(
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &mut KernelInputs,
    idp: &[u32],
    rho: &mut [f32],
    ghost: &[Vec3],
) {
    match c.kernel {
        KernelKind::Wendland => correct_with(Wendland::new(c.h, c.three_d), c, grid, sort, inp, idp, rho, ghost),
        KernelKind::CubicSpline => correct_with(CubicSpline::new(c.h, c.three_d), c, grid, sort, inp, idp, rho, ghost),
    }
}

#[allow(clippy::too_many_arguments)] // the kernel, then correct_boundary_density's arguments
fn correct_with<K: Kernel>(
    k: K,
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &mut KernelInputs,
    idp: &[u32],
    rho: &mut [f32],
    ghost: &[Vec3],
) {
    let nb = sort.n_boundary();
    let rho0 = c.rho0() as f32;
    // Straight into the particles' densities (the pass reads only the kernel inputs), then into
    // the inputs: no buffer per evaluation. The walls' lent velocities are filled only where
    // they are read.
    let lend = c.walls_lend_velocity();
    let mut wall_visc = std::mem::take(&mut inp.wall_visc);
    wall_visc.clear();
    if lend {
        wall_visc.resize(nb, [0.0; 3]);
    }
    let read: &KernelInputs = inp;
    let wall = |i: usize| -> (f32, [f32; 3]) {
        let g = ghost[idp[i] as usize];
        let v_wall = [read.velrho[i][0], read.velrho[i][1], read.velrho[i][2]];
        if g == Vec3::ZERO {
            return (rho0, v_wall);
        }
        let p = read.posc(i);
        let (gc, go) = ghost_cell(grid, read.cells[i], [p[0], p[1], p[2]], g);
        let gh = if c.three_d {
            density_at_ghost::<K, true>(&k, c, grid, sort, read, gc, go, g)
        } else {
            density_at_ghost::<K, false>(&k, c, grid, sort, read, gc, go, g)
        };
        let lent = if lend {
            wall_viscous_velocity(c.slip_mode, g, v_wall, gh.vel)
        } else {
            v_wall
        };
        (gh.rho, lent)
    };
    if lend {
        rho[..nb]
            .par_iter_mut()
            .zip(wall_visc.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, (r, wv))| (*r, *wv) = wall(i));
    } else {
        rho[..nb]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, r)| *r = wall(i).0);
    }
    inp.wall_visc = wall_visc;
    for (i, &r) in rho[..nb].iter().enumerate() {
        inp.velrho[i][3] = r;
        let pr = c.eos.pressure(r);
        inp.press[i] = pr;
        inp.pq[i] = [pr / r, 1.0 / r];
    }
}

/// The no-penetration correction (`NoPenetration`, DualSPHysics 5.4's mDBC2 option), per fluid
/// particle: a velocity change along each axis that the integrator puts in place of that axis's
/// acceleration (`sph::integrator`), or nothing.
///
/// A fluid particle a is corrected by each first-layer wall particle b (ghost vector |g| below
/// 1.75 dp) within 1.25 dp whose plane it is close to: with n̂ = g/|g| (into the fluid) and the
/// normal distance d = n̂·(r_a − r_b) below 0.75 |g| (a resting fluid row sits at |g|). Along
/// each axis c where the relative velocity dv = v_a − v_b runs towards the wall (dv_c n̂_c < 0)
/// b asks for −f dv_c n̂_c², f = 3 − 4 max(d/|g|, 1/4): nothing at 3/4 of the resting distance,
/// the approach cancelled at half of it, reflected at a quarter and closer. The change along c
/// is the mean over the walls that asked.
///
/// DualSPHysics writes the ratio as |dr_c / n̂_c| in metres, which is below 1/4 for any dp under
/// 0.3 m and so always reflects; surfzone takes the normal distance in units of |g|, the
/// dimensionless ramp the constants 3, 4 and 1/4 describe. DualSPHysics's second test,
/// dr_c n̂_c < 0.75 (metres), holds for every pair within 1.25 dp of a wall that small, and is
/// left out.
///
/// `out` is indexed like the sorted particles; boundary entries are zero. The fourth lane is 1
/// where some axis is corrected, else 0.
pub fn no_penetration(
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    idp: &[u32],
    ghost: &[Vec3],
    out: &mut Vec<[f32; 4]>,
) {
    let nb = sort.n_boundary();
    let n = inp.velrho.len();
    out.clear();
    out.resize(n, [0.0; 4]);
    let cell = grid.cell as f32;
    let dp = c.dp as f32;
    let reach2 = (1.25 * dp) * (1.25 * dp);
    let first_layer = 1.75 * dp;
    let three_d = c.three_d;
    out[nb..]
        .par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(k, o)| {
            let i = nb + k;
            let pa = inp.posc(i);
            let va = inp.velrho[i];
            let mut sum = [0f32; 3];
            let mut count = [0f32; 3];
            let mut visit = |first: u32, last: u32, sh: [f32; 3]| {
                for b in sort.boundary_run(first, last) {
                    let pb = inp.posc(b);
                    let dr = [
                        (pa[0] - pb[0]) + (pa[3] + sh[0] - pb[3]) * cell,
                        if three_d { pa[1] + sh[1] - pb[1] } else { 0.0 },
                        pa[2] + sh[2] - pb[2],
                    ];
                    let rr2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
                    if rr2 >= reach2 {
                        continue;
                    }
                    let g = ghost[idp[b] as usize];
                    let len = g.length();
                    if len == 0.0 || len >= first_layer {
                        continue;
                    }
                    let nh = g / len;
                    let d = nh.x * dr[0] + nh.y * dr[1] + nh.z * dr[2];
                    if d >= 0.75 * len {
                        continue;
                    }
                    let f = 3.0 - 4.0 * (d / len).max(0.25);
                    let vb = inp.velrho[b];
                    for a in 0..3 {
                        let dv = va[a] - vb[a];
                        if nh[a].abs() > 1e-3 && dv * nh[a] < 0.0 {
                            count[a] += 1.0;
                            sum[a] -= f * dv * nh[a] * nh[a];
                        }
                    }
                }
            };
            if three_d {
                for_each_neighbour_row::<true>(grid, inp.cells[i], cell, &mut visit);
            } else {
                for_each_neighbour_row::<false>(grid, inp.cells[i], cell, &mut visit);
            }
            for a in 0..3 {
                if count[a] > 0.0 {
                    o[a] = sum[a] / count[a];
                    o[3] = 1.0;
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bed (ghost vector up) moving at 0.1 m/s along x under fluid whose ghost-node velocity
    /// is (0.3, 0, −0.2): no-slip mirrors the ghost's velocity about the wall's and keeps the
    /// tangential part, 2·0.1 − 0.3 = −0.1; free slip keeps the ghost's tangential 0.3; a dry
    /// wall lends its own.
    #[test]
    fn walls_lend_the_viscosity_a_tangential_velocity() {
        let g = Vec3::new(0.0, 0.0, 0.02);
        let wall = [0.1, 0.0, 0.0];
        let ghost = Some([0.3, 0.0, -0.2]);
        let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6);
        let v = wall_viscous_velocity(SlipMode::NoSlip, g, wall, ghost);
        assert!(close(v, [-0.1, 0.0, 0.0]), "{v:?}");
        let v = wall_viscous_velocity(SlipMode::FreeSlip, g, wall, ghost);
        assert!(close(v, [0.3, 0.0, 0.0]), "{v:?}");
        let v = wall_viscous_velocity(SlipMode::NoSlip, g, wall, None);
        assert!(close(v, [0.1, 0.0, 0.0]), "{v:?}");
        // A side wall (ghost vector along −x): the tangential part is along z.
        let v = wall_viscous_velocity(SlipMode::NoSlip, Vec3::new(-0.02, 0.0, 0.0), [0.0; 3], ghost);
        assert!(close(v, [0.0, 0.0, 0.2]), "{v:?}");
    }

    #[test]
    fn solve_matches_a_known_system() {
        let m = [
            [2.0, 1.0, -1.0, 0.0],
            [-3.0, -1.0, 2.0, 0.0],
            [-2.0, 1.0, 2.0, 0.0],
            [0.0; 4],
        ];
        let (x, det) = solve::<3>(m, [8.0, -11.0, -3.0, 0.0]);
        for (a, b) in x.iter().zip([2.0, 3.0, -1.0]) {
            assert!((a - b).abs() < 1e-5, "{x:?}");
        }
        assert!((det - -1.0).abs() < 1e-5, "det {det}");
        let m4 = [
            [4.0, 0.0, 0.0, 1.0],
            [0.0, 3.0, 0.0, 0.0],
            [0.0, 0.0, 2.0, 0.0],
            [1.0, 0.0, 0.0, 1.0],
        ];
        let (x, det) = solve::<4>(m4, [5.0, 3.0, 2.0, 2.0]);
        for (a, b) in x.iter().zip([1.0, 1.0, 1.0, 1.0]) {
            assert!((a - b).abs() < 1e-5, "{x:?}");
        }
        assert!((det - 18.0).abs() < 1e-4, "det {det}");
    }
}
