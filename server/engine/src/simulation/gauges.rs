//! The gauges measured on a sorted particle state, for the CPU backend and, on downloaded state,
//! the GPU backend.

use crate::gauges::measure::Probe;
use crate::gauges::{GaugeDef, GaugeValue};
use crate::nsearch::{CellGrid, CellSort};
use crate::particles::Particles;
use crate::sph::SphConstants;
use crate::sph::interaction::{self, KernelInputs};
use glam::{DVec3, Vec3};

/// Measures `gauges` on a sorted particle state (`inputs` filled where a force gauge is asked):
/// the CPU backend's and, on downloaded state, the GPU backend's gauges.
pub fn measure_gauges(
    c: &SphConstants,
    grid: &CellGrid,
    sort: &CellSort,
    particles: &Particles,
    inputs: &KernelInputs,
    domain_min_z: f64,
    gauges: &[GaugeDef],
) -> Vec<GaugeValue> {
    let probe = Probe {
        particles,
        grid,
        sort,
        h: c.h,
        mass_fluid: c.mass_fluid,
        three_d: c.three_d,
        domain_min_z,
    };
    gauges
        .iter()
        .map(|g| {
            probe.measure(&g.kind, |mk| {
                let which: Vec<usize> = (0..sort.n_boundary()).filter(|&i| particles.mk[i] == mk).collect();
                let ace = interaction::boundary_accelerations(c, grid, sort, inputs, &which);
                ace.iter().map(|a| Vec3::from_array(*a).as_dvec3()).sum::<DVec3>() * c.mass_bound
            })
        })
        .collect()
}
