//! The initial densities of a case: the fluid's hydrostatic start (`rhopgradient`, as GenCase
//! computes it) and the walls' pressure extrapolated from the fluid around them.

use super::geometry::{Lattice, Material};
use crate::particles::Particles;
use crate::sph::eos::Tait;
use glam::DVec3;

/// Hydrostatic initial density (`rhopgradient`): 1 ρ0 everywhere; 3 depth below the highest
/// fluid particle; 2 (default) depth below the top H of the particle's own run of fluid in its
/// vertical lattice column, where H is the z of a boundary node capping the run directly, as
/// GenCase computes it: ρ = ρ0 (1 + ρ0 g (H − z)/B)^(1/γ). Boundaries start at ρ0.
pub(super) fn initial_density(p: &mut Particles, lattice: &Lattice, mode: i64, eos: &Tait, g: f64, zmax: f64) {
    if mode == 1 {
        return;
    }
    // H for each fluid node, walking each column from the top down.
    let mut top_of = std::collections::HashMap::new();
    let nz = lattice.n[2] as i64;
    for i in 0..lattice.n[0] as i64 {
        for j in 0..lattice.n[1] as i64 {
            let mut run_top: Option<f64> = None;
            for kk in (0..nz).rev() {
                match lattice.get([i, j, kk]) {
                    Some(Material::Fluid(_)) => {
                        let z = lattice.position([i, j, kk]).z;
                        let h = *run_top.get_or_insert(z);
                        top_of.insert((i, j, kk), h);
                    }
                    Some(Material::Bound(_)) => run_top = Some(lattice.position([i, j, kk]).z),
                    None => run_top = None,
                }
            }
        }
    }
    for i in 0..p.len() {
        if !p.kind[i].is_fluid() {
            continue;
        }
        let x = p.pos[i];
        let top = if mode == 2 {
            let idx = lattice.snap(x);
            top_of.get(&(idx[0], idx[1], idx[2])).copied().unwrap_or(zmax)
        } else {
            zmax
        };
        p.rho[i] = eos.hydrostatic_density(g, top - x.z) as f32;
    }
}

/// Boundary particles start with the pressure the fluid around them implies (GenCase starts them
/// at ρ0): P_b = Σ_a W_ab (P_a + ρ0 g (z_a − z_b)) / Σ_a W_ab over fluid a within 2h, the
/// hydrostatic pressure extrapolated to the wall. Without it the walls start at zero pressure
/// under a loaded column and the fluid first falls into them, which rings for many sound
/// crossings. Walls with no fluid near keep ρ0.
pub(super) fn boundary_density_from_fluid(p: &mut Particles, eos: &Tait, g: f64, h: f64, three_d: bool) {
    use crate::sph::kernel::{Kernel, Wendland};
    use std::collections::HashMap;
    let cell = 2.0 * h;
    let key = |x: DVec3| {
        (
            (x.x / cell).floor() as i64,
            (x.y / cell).floor() as i64,
            (x.z / cell).floor() as i64,
        )
    };
    let mut cells: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            cells.entry(key(p.pos[i])).or_default().push(i);
        }
    }
    let w = Wendland::new(h, three_d);
    let ys: &[i64] = if three_d { &[-1, 0, 1] } else { &[0] };
    for b in 0..p.len() {
        if p.kind[b].is_fluid() {
            continue;
        }
        let xb = p.pos[b];
        let c = key(xb);
        let (mut sw, mut swp) = (0.0, 0.0);
        for dx in -1..=1 {
            for &dy in ys {
                for dz in -1..=1 {
                    for &a in cells
                        .get(&(c.0 + dx, c.1 + dy, c.2 + dz))
                        .map(Vec::as_slice)
                        .unwrap_or(&[])
                    {
                        let r2 = (p.pos[a] - xb).length_squared();
                        if r2 < cell * cell {
                            let wab = w.w(r2 as f32) as f64;
                            sw += wab;
                            swp += wab * (eos.pressure(p.rho[a]) as f64 + eos.rho0 * g * (p.pos[a].z - xb.z));
                        }
                    }
                }
            }
        }
        if sw > 0.0 && swp > 0.0 {
            p.rho[b] = eos.density_for_pressure(swp / sw) as f32;
        }
    }
}
