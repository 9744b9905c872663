//! Particle shifting (DualSPHysics's `Shifting`; Lind et al. 2012, J. Comput. Phys. 231, with
//! Skillen et al. 2013's coefficient): each fluid particle moves, besides its advection, down the
//! gradient of the particle concentration, which keeps the particles evenly spread where the flow
//! would disorder them.
//!
//! For fluid particle a, over its neighbours b (fluid and buffer; walls by the mode) with
//! volume V_b = m_b/ρ_b:
//! - the concentration gradient ∇C_a = Σ V_b ∇_a W_ab;
//! - the position divergence ∇·r_a = −Σ V_b (r_a − r_b)·∇_a W_ab, about 2 (3 in 3D) inside the
//!   fluid and less near the free surface, where the kernel is cut;
//! - the shift δr_a = A h |v_a| dt ∇C_a (A = `ShiftCoef`, negative: down the gradient), times
//!   (∇·r_a − T)/(dim − T) where T = `ShiftTFS` > 0 (no shift where ∇·r_a < T: at the free
//!   surface a full-support gradient would push particles out of the water), each component
//!   held within ±0.1 dp.
//!
//! The modes say what walls do: `NoBound` (1) gives no shift to a particle with any wall
//! neighbour, `NoFixed` (2) none to one with a fixed-wall neighbour (moving walls count in the
//! sums), `Full` (3) shifts every fluid particle with every wall in the sums. DualSPHysics holds
//! only the positive side of each component to 0.1 dp; surfzone holds both, so that the cap
//! does not favour a direction.
//!
//! The sums are taken on the correcting evaluation's state (the Symplectic midpoint, or the
//! Verlet step's), as DualSPHysics does, and the shift is added to the step's new positions.

use super::SphConstants;
use super::interaction::KernelInputs;
use super::kernel::KernelKind;
use super::kernel::{CubicSpline, Kernel, Wendland};
use crate::nsearch::{CellGrid, CellSort, for_each_neighbour_row};
use crate::particles::{Kind, Particles};
use glam::DVec3;
use rayon::prelude::*;

/// Particle shifting (`Shifting`; `sph::shifting`): which particles shift, and what walls do.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shifting {
    /// 0: no shifting.
    Off,
    /// 1: no shift for fluid with a wall neighbour (DualSPHysics's "ignore bound").
    NoBound,
    /// 2: no shift for fluid with a fixed-wall neighbour; moving walls count in the sums.
    NoFixed,
    /// 3: every fluid particle, every wall in the sums.
    Full,
}

/// What the correcting evaluation leaves for the shift of each sorted particle: ∇C (x, y, z)
/// and the weight |v| · the free-surface factor (0: no shift).
pub type ShiftInput = [f32; 4];

/// Fills `out` (indexed like the sorted particles; zero for walls and buffers) with each fluid
/// particle's concentration gradient and shift weight.
#[allow(clippy::too_many_arguments)] // the scene's constants, the sorted state, the mode
pub fn gather(
    c: &SphConstants,
    mode: Shifting,
    tfs: f64,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    kind: &[Kind],
    out: &mut Vec<ShiftInput>,
) {
    match c.kernel {
        KernelKind::Wendland => gather_with(Wendland::new(c.h, c.three_d), c, mode, tfs, grid, sort, inp, kind, out),
        KernelKind::CubicSpline => gather_with(
            CubicSpline::new(c.h, c.three_d),
            c,
            mode,
            tfs,
            grid,
            sort,
            inp,
            kind,
            out,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
fn gather_with<K: Kernel>(
    k: K,
    c: &SphConstants,
    mode: Shifting,
    tfs: f64,
    grid: &CellGrid,
    sort: &CellSort,
    inp: &KernelInputs,
    kind: &[Kind],
    out: &mut Vec<ShiftInput>,
) {
    let nb = sort.n_boundary();
    let n = inp.velrho.len();
    out.clear();
    out.resize(n, [0.0; 4]);
    let cell = grid.cell as f32;
    let reach2 = cell * cell;
    let (mf, mb) = (c.mass_fluid as f32, c.mass_bound as f32);
    let three_d = c.three_d;
    let dim = if three_d { 3.0 } else { 2.0 };
    let tfs = tfs as f32;
    out[nb..]
        .par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(j, o)| {
            let i = nb + j;
            if kind[i] != Kind::Fluid {
                return;
            }
            let pa = inp.posc(i);
            let mut grad = [0f32; 3];
            let mut divr = 0f32;
            let mut blocked = false;
            let mut visit = |first: u32, last: u32, sh: [f32; 3]| {
                // r_a − r_b and its square.
                let sep = |b: usize| {
                    let pb = inp.posc(b);
                    let dr = [
                        (pa[0] - pb[0]) + (pa[3] + sh[0] - pb[3]) * cell,
                        if three_d { pa[1] + sh[1] - pb[1] } else { 0.0 },
                        pa[2] + sh[2] - pb[2],
                    ];
                    (dr, dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2])
                };
                let mut add = |b: usize, m: f32| {
                    let (dr, rr2) = sep(b);
                    if rr2 >= reach2 || rr2 < 1e-18 {
                        return;
                    }
                    let f = k.fac(rr2) * m / inp.velrho[b][3];
                    for a in 0..3 {
                        grad[a] += f * dr[a];
                    }
                    divr -= f * rr2;
                };
                for b in sort.boundary_run(first, last) {
                    if sep(b).1 >= reach2 {
                        continue;
                    }
                    match mode {
                        Shifting::NoBound => blocked = true,
                        Shifting::NoFixed if kind[b] == Kind::Fixed => blocked = true,
                        _ => add(b, mb),
                    }
                }
                for b in sort.fluid_run(first, last) {
                    add(b, mf);
                }
            };
            if three_d {
                for_each_neighbour_row::<true>(grid, inp.cells[i], cell, &mut visit);
            } else {
                for_each_neighbour_row::<false>(grid, inp.cells[i], cell, &mut visit);
            }
            if blocked {
                return;
            }
            let surface = if tfs > 0.0 {
                if divr < tfs { 0.0 } else { (divr - tfs) / (dim - tfs) }
            } else {
                1.0
            };
            let v = inp.velrho[i];
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            *o = [grad[0], grad[1], grad[2], speed * surface];
        });
}

/// Adds each fluid particle's shift A h |v| dt ∇C (times its free-surface factor, components
/// held within ±0.1 dp) to its position. Returns the largest shift (m).
pub fn apply(p: &mut Particles, input: &[ShiftInput], coef: f64, h: f64, dp: f64, dt: f64) -> f64 {
    let scale = coef * h * dt;
    let cap = 0.1 * dp;
    let mut largest: f64 = 0.0;
    for (i, s) in input.iter().enumerate() {
        if s[3] == 0.0 || p.kind[i] != Kind::Fluid {
            continue;
        }
        let w = scale * s[3] as f64;
        let d = DVec3::new(s[0] as f64, s[1] as f64, s[2] as f64) * w;
        let d = d.clamp(DVec3::splat(-cap), DVec3::splat(cap));
        largest = largest.max(d.length());
        p.pos[i] += d;
    }
    largest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Scene, Simulation};

    /// Still water 0.4 m wide and 0.2 m deep at dp 0.01 in a DBC tank (coefh 1.2, Wendland),
    /// with `Shifting` `mode` and `ShiftTFS` 1.5.
    fn tank(mode: u8) -> Simulation {
        let xml = format!(
            r#"<case><casedef>
            <constantsdef><gravity x="0" y="0" z="-9.81" /><rhop0 value="1000" /><hswl value="0" auto="true" />
            <gamma value="7" /><speedsystem value="0" auto="true" /><coefsound value="10" />
            <speedsound value="0" auto="true" /><coefh value="1.2" /><cflnumber value="0.2" /></constantsdef>
            <mkconfig boundcount="240" fluidcount="9" />
            <geometry><definition dp="0.01"><pointmin x="-0.1" y="0" z="-0.1" /><pointmax x="0.6" y="0" z="0.5" /></definition>
            <commands><mainlist><setdrawmode mode="full" /><setmkfluid mk="0" />
            <drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="0.4" y="2" z="0.2" /></drawbox>
            <setmkbound mk="0" />
            <drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" /><size x="0.4" y="2" z="0.3" /></drawbox>
            </mainlist></commands></geometry></casedef>
            <execution><parameters><parameter key="StepAlgorithm" value="2" />
            <parameter key="Shifting" value="{mode}" /><parameter key="ShiftTFS" value="1.5" />
            <parameter key="TimeMax" value="1" /><parameter key="TimeOut" value="1" />
            </parameters></execution></case>"#
        );
        Simulation::new(&Scene::from_xml(&xml, "shifting_tank.xml").expect("scene")).expect("simulation")
    }

    fn fluid_index(p: &Particles, at: DVec3) -> usize {
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .min_by(|&a, &b| (p.pos[a] - at).length().total_cmp(&(p.pos[b] - at).length()))
            .expect("fluid")
    }

    fn moving(p: &mut Particles) {
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                p.vel[i] = glam::Vec3::new(1.0, 0.0, 0.0);
            }
        }
    }

    /// On the resting lattice the concentration gradient vanishes inside the fluid (the sums
    /// are symmetric, so only f32 rounding is left: below 1e-3/h where a surface particle's is
    /// of order 1/h), the weight is |v| there within 6 % (∇·r within 1.5 % of 2: the lattice's
    /// first-moment sum is 0.994 at coefh 1.2, `kernel.rs`, and the hydrostatic density takes
    /// another 0.5 % off the volumes at this depth; the weight (∇·r − 1.5)/0.5 has 4 times
    /// ∇·r's relative error), and zero at the free surface, where ∇·r falls below ShiftTFS.
    #[test]
    fn the_lattice_does_not_shift_and_the_surface_is_detected() {
        let mut sim = tank(3);
        let (s, p) = sim.shifting_inputs(moving);
        let h = sim.consts.h as f32;
        let inside = fluid_index(&p, DVec3::new(0.2, 0.0, 0.1));
        let g = s[inside];
        assert!((g[0].abs() + g[2].abs()) * h < 1e-3, "interior gradient {g:?}");
        assert!((g[3] - 1.0).abs() < 0.06, "interior weight {}", g[3]);
        let top = fluid_index(&p, DVec3::new(0.2, 0.0, 0.3));
        assert_eq!(s[top][3], 0.0, "surface particle at {:?}", p.pos[top]);
        assert!(
            s[top][2] * h < -0.1,
            "a surface particle's gradient points down into the water: {:?}",
            s[top]
        );
    }

    /// A particle moved 0.2 dp towards its right neighbour sees more particles on that side
    /// (∇C along +x) and is shifted back towards its lattice site, by less than it was moved.
    #[test]
    fn a_displaced_particle_is_shifted_back() {
        let mut sim = tank(3);
        let site = DVec3::new(0.2, 0.0, 0.1);
        let dp = 0.01;
        let (s, mut p) = sim.shifting_inputs(|p| {
            moving(p);
            let i = fluid_index(p, site);
            p.pos[i].x += 0.2 * dp;
        });
        let i = fluid_index(&p, site + DVec3::new(0.2 * dp, 0.0, 0.0));
        assert!(s[i][0] > 0.0, "gradient {:?}", s[i]);
        let before = p.pos[i].x;
        let dt = 1e-3;
        apply(&mut p, &s, -2.0, sim.consts.h, dp, dt);
        let moved = p.pos[i].x - before;
        assert!(moved < 0.0 && moved > -0.2 * dp, "shift {moved}");
    }

    /// `Shifting 1` leaves fluid next to a wall in place; `Shifting 3` shifts it (the wall in
    /// its sums); both shift the interior alike.
    #[test]
    fn modes_decide_what_walls_do() {
        let near_bed = DVec3::new(0.2, 0.0, 0.005);
        let inside = DVec3::new(0.2, 0.0, 0.1);
        let (s1, p1) = tank(1).shifting_inputs(moving);
        let (s3, p3) = tank(3).shifting_inputs(moving);
        let (b1, b3) = (fluid_index(&p1, near_bed), fluid_index(&p3, near_bed));
        assert_eq!(s1[b1][3], 0.0, "Shifting 1 at {:?}", p1.pos[b1]);
        // The tank's bed is one layer of particles, so the kernel is cut below the first fluid
        // row: ∇·r falls (to about 1.7) and ∇C points up, into the water.
        assert!(
            s3[b3][3] > 0.0 && s3[b3][2] > 0.0,
            "Shifting 3 at {:?}: {:?}",
            p3.pos[b3],
            s3[b3]
        );
        assert_eq!(s1[fluid_index(&p1, inside)], s3[fluid_index(&p3, inside)]);
    }
}
