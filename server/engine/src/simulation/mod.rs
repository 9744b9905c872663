//! A simulation assembled from a scene: the particle state, the neighbour structure, and the
//! time loop (sort → forces → integrate → exclude), on the CPU backend (rayon).

use crate::error::NumericalError;
use crate::gauges::{GaugeDef, GaugeKind, GaugeValue};
use crate::motion::BodyTrack;
use crate::nsearch::{CellGrid, CellSort, SortClass};
use crate::particles::{Kind, Particles};
use crate::scene::Scene;
use crate::scene::params::Parameters;
use crate::setup::RunSetup;
use crate::sph::SphConstants;
use crate::sph::integrator::StepAlgorithm;
use crate::sph::integrator::{self, SavedState};
use crate::sph::interaction::{self, ForceSummary, KernelInputs};
use crate::sph::shifting::Shifting;
use crate::sph::timestep::TimeStepRule;
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Slabs per cell along x in the CPU's sort, in 3D (see `CellSort`): the windows cut to the
/// sphere then hold about half a 3×3×3 block's particles, and the 3D loop ran 20–30 % faster
/// (4 beat 2 and 8). In 2D, with a quarter as many candidates, whole cells were as fast.
const X_SLABS_3D: u32 = 4;

pub use crate::particles::{ExcludedParticle, ExclusionReason};

/// Wall time spent in each phase of the loop.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    pub sort: Duration,
    pub forces: Duration,
    pub integrate: Duration,
    /// The open boundary zones' own work: imposing their data on the buffers before a step,
    /// moving, converting, creating and removing particles after it (their particles' forces
    /// are in `forces`).
    pub zones: Duration,
}

/// The outcome of one time step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    pub dt: f64,
    pub time: f64,
    /// A time step computed during this step was raised to dt_min.
    pub dt_raised: bool,
}

#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    pub consts: SphConstants,
    pub params: Parameters,
    particles: Particles,
    grid: CellGrid,
    sort: CellSort,
    sorted: bool,
    inputs: KernelInputs,
    deriv: Vec<[f32; 4]>,
    /// mDBC2's no-penetration velocity changes of the last correcting evaluation, sorted order
    /// (empty unless `NoPenetration`).
    nopen: Vec<[f32; 4]>,
    /// Particle shifting's gradients and weights of the last correcting evaluation, sorted
    /// order (empty unless `Shifting`).
    shift: Vec<crate::sph::shifting::ShiftInput>,
    saved: SavedState,
    motions: Vec<BodyTrack>,
    damping: Vec<crate::zones::damping::DampingZone>,
    relaxation: Vec<crate::zones::relaxation::RelaxZone>,
    ml_pistons: Vec<crate::wavemakers::mlpiston::MlPiston>,
    /// mDBC ghost vectors by particle id (empty with DBC); a flap's turn with its particles.
    ghost: Vec<Vec3>,
    domain: (DVec3, DVec3),
    rule: TimeStepRule,
    time: f64,
    steps: u64,
    dt_next: f64,
    verlet_counter: u32,
    pending_out: Vec<(usize, ExclusionReason)>,
    /// Particles the open boundary zones removed (dropped at the next sort, not excluded).
    pending_remove: Vec<usize>,
    zones: Option<crate::zones::ZoneSet>,
    excluded: Vec<ExcludedParticle>,
    n_fluid_initial: usize,
    dt_raised_count: u64,
    #[serde(skip)]
    pub timings: PhaseTimes,
}

mod bodies;
mod checkpoint;
mod gauges;
mod limits;

pub use gauges::measure_gauges;
pub use limits::check_exclusion_limits;

impl Simulation {
    /// Builds the run from a scene (with `time_max` from the scene's parameters).
    pub fn new(scene: &Scene) -> Result<Simulation, String> {
        let RunSetup {
            consts,
            rule,
            grid,
            motions,
            zones,
        } = RunSetup::of_scene(scene)?;
        let p = &scene.params;
        let particles = scene.particles.clone();
        let n_fluid_initial = particles.n_fluid();
        let saved = SavedState::of(&particles);
        Ok(Simulation {
            dt_next: scene.first_dt(),
            consts,
            params: p.clone(),
            particles,
            grid,
            sort: CellSort::default(),
            sorted: false,
            inputs: KernelInputs::default(),
            deriv: Vec::new(),
            nopen: Vec::new(),
            shift: Vec::new(),
            saved,
            motions,
            damping: scene.damping.clone(),
            relaxation: scene.relaxation.clone(),
            ml_pistons: crate::setup::ml_pistons(scene)?,
            ghost: scene.bound_normals.clone(),
            domain: (scene.domain_min, scene.domain_max),
            rule,
            time: 0.0,
            steps: 0,
            verlet_counter: 0,
            pending_out: Vec::new(),
            pending_remove: Vec::new(),
            zones,
            excluded: Vec::new(),
            n_fluid_initial,
            dt_raised_count: 0,
            timings: PhaseTimes::default(),
        })
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Replaces the damping zones the scene gave (`<special><damping>`) from the next step on:
    /// for harnesses that damp a start and then release it (`studies/tank_start.rs`).
    pub fn set_damping(&mut self, zones: Vec<crate::zones::damping::DampingZone>) {
        self.damping = zones;
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The current particles (sorted order; excluded particles are gone after the next sort).
    pub fn particles(&mut self) -> &Particles {
        self.ensure_sorted();
        &self.particles
    }

    pub fn excluded(&self) -> &[ExcludedParticle] {
        &self.excluded
    }

    /// Steps whose dt was raised to dt_min.
    pub fn dt_raised_count(&self) -> u64 {
        self.dt_raised_count
    }

    /// The mDBC ghost vectors by particle id (turned with the flaps); empty with DBC.
    pub fn ghost_vectors(&self) -> &[Vec3] {
        &self.ghost
    }

    pub fn grid(&self) -> &CellGrid {
        &self.grid
    }

    /// The time step the next step will use (Symplectic), or the last one (Verlet).
    pub fn dt_next(&self) -> f64 {
        self.dt_next
    }

    /// Counting sort of the particles by cell; excluded particles are dropped here.
    fn ensure_sorted(&mut self) {
        if self.sorted {
            return;
        }
        let t0 = Instant::now();
        let n = self.particles.len();
        let mut class: Vec<SortClass> = (0..n)
            .into_par_iter()
            .map(|i| {
                if self.particles.kind[i].in_fluid_section() {
                    SortClass::Fluid
                } else {
                    SortClass::Boundary
                }
            })
            .collect();
        let grid = self.grid;
        if grid.any_periodic() {
            // Fluid that left through a periodic end enters through the other (DualSPHysics's
            // UpdatePeriodicPos); boundaries stay where their motion puts them.
            let kind = &self.particles.kind;
            self.particles
                .pos
                .par_iter_mut()
                .zip(kind.par_iter())
                .with_min_len(4096)
                .filter(|(_, k)| k.in_fluid_section())
                .for_each(|(p, _)| *p = grid.wrap(*p));
        }
        let slabs = if self.consts.three_d { X_SLABS_3D } else { 1 };
        // u32::MAX marks a particle outside the grid (handled below, serially: they are few).
        let (mut cell, slab): (Vec<u32>, Vec<u8>) = self
            .particles
            .pos
            .par_iter()
            .with_min_len(4096)
            .map(|p| match grid.cell_of(*p) {
                None => (u32::MAX, 0),
                Some(c) => (grid.linear(c), if slabs > 1 { grid.slab_of(c, *p, slabs) } else { 0 }),
            })
            .unzip();
        for i in 0..n {
            if cell[i] != u32::MAX {
                continue;
            }
            if self.particles.kind[i] == Kind::Buffer {
                // A buffer particle outside the grid has left its zone.
                if !self.pending_remove.contains(&i) {
                    self.pending_remove.push(i);
                }
            } else if self.particles.kind[i].is_fluid() {
                if !self.pending_out.iter().any(|(j, _)| *j == i) {
                    self.pending_out.push((i, ExclusionReason::Position));
                }
            } else {
                // Boundaries never leave: a moving body that does is clamped into the edge cell.
                let r = (self.particles.pos[i] - grid.origin) / grid.cell;
                let c = [0, 1, 2].map(|a| (r[a].floor().max(0.0) as u32).min(grid.dims[a] - 1));
                cell[i] = grid.linear(c);
            }
        }
        for &i in &self.pending_remove {
            class[i] = SortClass::Out;
        }
        self.pending_remove.clear();
        for &(i, reason) in &self.pending_out {
            if class[i] == SortClass::Out {
                continue;
            }
            class[i] = SortClass::Out;
            self.excluded.push(ExcludedParticle {
                idp: self.particles.idp[i],
                time: self.time,
                reason,
                pos: self.particles.pos[i],
                vel: self.particles.vel[i],
                rho: self.particles.rho[i],
            });
        }
        self.pending_out.clear();
        self.sort = CellSort::build_with_slabs(&self.grid, &class, &cell, &slab, slabs);
        self.particles.permute(&self.sort.order);
        if self.params.step_algorithm == StepAlgorithm::Verlet {
            self.saved.permute(&self.sort.order);
        }
        self.sorted = true;
        self.timings.sort += t0.elapsed();
    }

    /// Fills the kernel inputs from the host state: cell offsets, velocity + density, pressure.
    fn prepare_inputs(&mut self) {
        self.inputs
            .fill(&self.grid, &self.sort, &self.particles, &self.consts.eos);
        self.deriv.resize(self.particles.len(), [0.0; 4]);
    }

    /// Particle shifting's gather on the state `edit` leaves (sorted first), for the shifting
    /// tests: the inputs and the sorted particles they index.
    #[cfg(test)]
    pub(crate) fn shifting_inputs(
        &mut self,
        edit: impl FnOnce(&mut Particles),
    ) -> (Vec<crate::sph::shifting::ShiftInput>, Particles) {
        edit(&mut self.particles);
        self.sorted = false;
        self.ensure_sorted();
        self.prepare_inputs();
        self.gather_shifting();
        (self.shift.clone(), self.particles.clone())
    }

    /// Particle shifting's gradients and weights of the current (sorted, prepared) state.
    fn gather_shifting(&mut self) {
        crate::sph::shifting::gather(
            &self.consts,
            self.params.shifting,
            self.params.shift_tfs,
            &self.grid,
            &self.sort,
            &self.inputs,
            &self.particles.kind,
            &mut self.shift,
        );
    }

    /// One force evaluation of the current state by the baseline and by the AVX2 build of the
    /// pair loops (for the test that they agree bit for bit).
    #[cfg(test)]
    pub(crate) fn derivatives_both_builds(&mut self) -> (Vec<[f32; 4]>, Vec<[f32; 4]>, ForceSummary, ForceSummary) {
        self.prepare_inputs();
        self.correct_walls();
        let c = &self.consts;
        let mut d = [self.deriv.clone(), self.deriv.clone()];
        let s0 = interaction::compute_forces_with(c, &self.grid, &self.sort, &self.inputs, &mut d[0], false);
        let s1 = interaction::compute_forces_with(c, &self.grid, &self.sort, &self.inputs, &mut d[1], true);
        let [d0, d1] = d;
        (d0, d1, s0, s1)
    }

    /// mDBC: the walls' densities (and mDBC2's wall velocities) from their ghost nodes, for the
    /// evaluation the inputs were just prepared for.
    fn correct_walls(&mut self) {
        let c = &self.consts;
        if c.mdbc {
            let p = &mut self.particles;
            crate::sph::mdbc::correct_boundary_density(
                c,
                &self.grid,
                &self.sort,
                &mut self.inputs,
                &p.idp,
                &mut p.rho,
                &self.ghost,
            );
        }
    }

    /// One force evaluation; `correcting` where its derivatives finish the step (Symplectic's
    /// corrector, Verlet), which is where the no-penetration correction is computed.
    fn forces(&mut self, correcting: bool) -> ForceSummary {
        let t0 = Instant::now();
        self.prepare_inputs();
        self.correct_walls();
        let c = &self.consts;
        if c.no_penetration && correcting {
            crate::sph::mdbc::no_penetration(
                c,
                &self.grid,
                &self.sort,
                &self.inputs,
                &self.particles.idp,
                &self.ghost,
                &mut self.nopen,
            );
        }
        if self.params.shifting != Shifting::Off && correcting {
            self.gather_shifting();
        }
        let c = &self.consts;
        let mut s = interaction::compute_forces(c, &self.grid, &self.sort, &self.inputs, &mut self.deriv);
        if self.zones.is_some() {
            // Buffer particles get forces too (they sit with the fluid), but their zone moves
            // them: the one-sided kernel at a buffer's back must not set the time step.
            let (kind, deriv) = (&self.particles.kind, &self.deriv);
            s.ace_max = (self.sort.n_boundary()..kind.len())
                .into_par_iter()
                .with_min_len(4096)
                .filter(|&i| kind[i] == Kind::Fluid)
                .map(|i| {
                    let d = deriv[i];
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                })
                .reduce(|| 0.0, f32::max);
        }
        self.timings.forces += t0.elapsed();
        s
    }

    /// Moves the fluid by the shift of the last correcting evaluation (`sph::shifting`).
    fn apply_shifting(&mut self, dt: f64) {
        if self.params.shifting != Shifting::Off {
            let c = &self.consts;
            crate::sph::shifting::apply(&mut self.particles, &self.shift, self.params.shift_coef, c.h, c.dp, dt);
        }
    }

    fn vel_max(&self) -> f64 {
        let all = self.params.dt_all_particles;
        let p = &self.particles;
        let v2 = (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter(|&i| all || p.kind[i].is_fluid())
            .map(|i| p.vel[i].length_squared())
            .reduce(|| 0.0, f32::max);
        (v2 as f64).sqrt()
    }

    fn dt_from(&mut self, s: ForceSummary) -> f64 {
        let (dt, raised) = self.rule.dt(s.ace_max as f64, self.vel_max(), s.visc_dt_max as f64);
        if raised {
            self.dt_raised_count += 1;
        }
        dt
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<StepReport, NumericalError> {
        self.ensure_sorted();
        if self.steps == 0 {
            self.set_moving(self.time);
        }
        if let Some(z) = &mut self.zones {
            let t0 = Instant::now();
            z.impose(self.time, &mut self.particles, &self.grid, &self.sort);
            self.timings.zones += t0.elapsed();
        }
        if self.motions.iter().any(|b| b.awas.is_some()) {
            self.update_awas();
        }
        let rho0 = self.consts.rho0() as f32;
        let dt;
        let raised_before = self.dt_raised_count;
        match self.params.step_algorithm {
            StepAlgorithm::Symplectic => {
                dt = self.dt_next;
                let s1 = self.forces(false);
                let dt_p = self.dt_from(s1);
                let t0 = Instant::now();
                self.saved.copy_from(&self.particles);
                integrator::symplectic_predictor(&mut self.particles, &self.saved, &self.deriv, dt, rho0);
                self.timings.integrate += t0.elapsed();
                self.set_moving(self.time + 0.5 * dt);
                let s2 = self.forces(true);
                let dt_c = self.dt_from(s2);
                let t0 = Instant::now();
                let nopen = self.consts.no_penetration.then_some(&self.nopen[..]);
                integrator::symplectic_corrector(&mut self.particles, &self.saved, &self.deriv, nopen, dt, rho0);
                self.apply_shifting(dt);
                self.timings.integrate += t0.elapsed();
                self.dt_next = dt_p.min(dt_c);
            }
            StepAlgorithm::Verlet => {
                let s = self.forces(true);
                dt = self.dt_from(s);
                self.verlet_counter += 1;
                let euler = self.verlet_counter >= self.params.verlet_steps;
                if euler {
                    self.verlet_counter = 0;
                }
                let t0 = Instant::now();
                let nopen = self.consts.no_penetration.then_some(&self.nopen[..]);
                integrator::verlet(
                    &mut self.particles,
                    &mut self.saved,
                    &self.deriv,
                    nopen,
                    dt,
                    euler,
                    rho0,
                );
                self.apply_shifting(dt);
                self.timings.integrate += t0.elapsed();
                self.dt_next = dt;
            }
        }
        let t0 = Instant::now();
        crate::zones::damping::apply(&self.damping, &mut self.particles, dt);
        crate::zones::relaxation::apply(&self.relaxation, &mut self.particles, self.time + dt, dt);
        self.timings.integrate += t0.elapsed();
        self.time += dt;
        self.set_moving(self.time);
        if let Some(z) = &mut self.zones {
            let t0 = Instant::now();
            let n = self.particles.len();
            let changes = z.after_step(dt, &mut self.particles);
            self.pending_remove.extend(changes.remove);
            if self.params.step_algorithm == StepAlgorithm::Verlet && changes.appended > 0 {
                self.saved.extend_from(&self.particles, n);
            }
            self.timings.zones += t0.elapsed();
        }
        self.steps += 1;
        self.sorted = false;
        self.check_particles()?;
        Ok(StepReport {
            dt,
            time: self.time,
            dt_raised: self.dt_raised_count > raised_before,
        })
    }

    /// Marks fluid leaving the domain or the density range; stops on non-finite values and on
    /// exclusion past the scene's limits.
    fn check_particles(&mut self) -> Result<(), NumericalError> {
        let (lo, hi) = self.domain;
        let periodic = self.grid.periodic;
        let (rmin, rmax) = (self.params.rhop_out_min as f32, self.params.rhop_out_max as f32);
        let p = &self.particles;
        let verdicts: Vec<(usize, Option<ExclusionReason>, bool)> = (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter_map(|i| {
                let finite = p.pos[i].is_finite() && p.vel[i].is_finite() && p.rho[i].is_finite();
                if !finite {
                    return Some((i, None, false));
                }
                if !p.kind[i].is_fluid() {
                    return None;
                }
                let x = p.pos[i];
                let out = (0..3).any(|a| !periodic[a] && (x[a] < lo[a] || x[a] > hi[a]));
                if out {
                    Some((i, Some(ExclusionReason::Position), true))
                } else if p.rho[i] < rmin || p.rho[i] > rmax {
                    Some((i, Some(ExclusionReason::Density), true))
                } else {
                    None
                }
            })
            .collect();
        for (i, reason, finite) in verdicts {
            if !finite {
                let what = format!(
                    "{} particle idp {} (mk {})",
                    if p.kind[i].is_fluid() { "fluid" } else { "boundary" },
                    p.idp[i],
                    p.mk[i]
                );
                return Err(NumericalError::NonFinite {
                    what,
                    time: self.time,
                    step: self.steps,
                });
            }
            if let Some(r) = reason {
                self.pending_out.push((i, r));
            }
        }
        let out = self.excluded.len() + self.pending_out.len();
        check_exclusion_limits(&self.params, out, self.n_fluid_initial, self.time, self.steps)
    }

    /// Measures the gauges on the current state (sorted order and cells of the last step, as
    /// DualSPHysics does).
    pub fn measure(&mut self, gauges: &[GaugeDef]) -> Vec<GaugeValue> {
        if !self.sorted && self.steps == 0 {
            self.ensure_sorted();
        }
        let needs_force = gauges.iter().any(|g| matches!(g.kind, GaugeKind::Force { .. }));
        if needs_force {
            self.prepare_inputs();
        }
        measure_gauges(
            &self.consts,
            &self.grid,
            &self.sort,
            &self.particles,
            &self.inputs,
            self.domain.0.z,
            gauges,
        )
    }

    /// Total fluid mass now (particles still in the run; buffer particles are not fluid).
    pub fn fluid_mass(&self) -> f64 {
        let p = &self.particles;
        let removed = self.pending_remove.iter().filter(|&&i| p.kind[i].is_fluid()).count();
        let pending = self
            .pending_out
            .iter()
            .filter(|(i, _)| p.kind[*i].is_fluid() && !self.pending_remove.contains(i))
            .count();
        (p.n_fluid() - pending - removed) as f64 * self.consts.mass_fluid
    }

    /// The open boundary zones, if the scene has any.
    pub fn zones(&self) -> Option<&crate::zones::ZoneSet> {
        self.zones.as_ref()
    }

    /// Adds a coupling peer's samples to coupled zone `k`.
    pub fn push_coupled(&mut self, k: usize, samples: Vec<crate::zones::CoupledSample>) -> Result<(), String> {
        match &mut self.zones {
            Some(z) => z.push_coupled(k, samples),
            None => Err("the scene has no open boundary zones".into()),
        }
    }

    /// What SPH sees in front of zone `k` at distances `xi` from its plane now: [η, u_n, w]
    /// per point (see `ZoneSet::feedback`); sorted state of the last step.
    pub fn zone_feedback(&mut self, k: usize, xi: &[f64]) -> Vec<[f64; 3]> {
        if !self.sorted && self.steps == 0 {
            self.ensure_sorted();
        }
        let Some(z) = &self.zones else { return Vec::new() };
        let probe = crate::gauges::measure::Probe {
            particles: &self.particles,
            grid: &self.grid,
            sort: &self.sort,
            h: self.consts.h,
            mass_fluid: self.consts.mass_fluid,
            three_d: self.consts.three_d,
            domain_min_z: self.domain.0.z,
        };
        z.feedback(k, xi, &probe)
    }

    /// The open boundary zones' counts and surfaces now.
    pub fn zone_stats(&self) -> Vec<crate::zones::ZoneStats> {
        self.zones.as_ref().map_or(Vec::new(), |z| z.stats.clone())
    }
}

impl crate::backend::Backend for Simulation {
    fn backend_name(&self) -> &'static str {
        "cpu"
    }

    /// The whole `Simulation`, cloned: every array, the integrator's saved state, motions,
    /// zones with their coupled inputs, counters.
    fn save_state(&self) -> Option<Box<dyn std::any::Any + Send>> {
        Some(Box::new(self.clone()))
    }

    /// Back to the clone; only the wall-time counters keep running.
    fn restore_state(&mut self, state: &(dyn std::any::Any + Send)) -> Result<(), String> {
        let saved = state
            .downcast_ref::<Simulation>()
            .ok_or("the saved state is not a CPU run's")?;
        let timings = self.timings;
        *self = saved.clone();
        self.timings = timings;
        Ok(())
    }

    fn writes_checkpoints(&self) -> bool {
        true
    }

    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        self.to_checkpoint()
    }

    fn restore_checkpoint(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.continue_from_checkpoint(bytes)
    }

    fn device_name(&self) -> String {
        format!("CPU, {} threads", rayon::current_num_threads())
    }

    fn constants(&self) -> &SphConstants {
        &self.consts
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn advance(&mut self, until: f64) -> Result<u64, NumericalError> {
        let mut n = 0;
        loop {
            self.step()?;
            n += 1;
            if self.time >= until {
                return Ok(n);
            }
        }
    }

    fn particles(&mut self) -> Result<&Particles, NumericalError> {
        Ok(Simulation::particles(self))
    }

    fn measure(&mut self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, NumericalError> {
        Ok(Simulation::measure(self, gauges))
    }

    fn excluded(&self) -> &[ExcludedParticle] {
        &self.excluded
    }

    fn dt_raised_count(&self) -> u64 {
        self.dt_raised_count
    }

    fn fluid_mass(&self) -> f64 {
        Simulation::fluid_mass(self)
    }

    fn bodies(&self) -> &[BodyTrack] {
        &self.motions
    }

    fn zone_stats(&self) -> Vec<crate::zones::ZoneStats> {
        Simulation::zone_stats(self)
    }

    fn zones(&self) -> Option<&crate::zones::ZoneSet> {
        Simulation::zones(self)
    }

    fn push_coupled(&mut self, k: usize, samples: Vec<crate::zones::CoupledSample>) -> Result<(), String> {
        Simulation::push_coupled(self, k, samples)
    }

    fn zone_feedback(&mut self, k: usize, xi: &[f64]) -> Result<Vec<[f64; 3]>, NumericalError> {
        Ok(Simulation::zone_feedback(self, k, xi))
    }

    fn phase_times(&self) -> Vec<(String, Duration)> {
        let mut phases = vec![
            ("sort".into(), self.timings.sort),
            ("forces".into(), self.timings.forces),
            ("integrate".into(), self.timings.integrate),
        ];
        if self.zones.is_some() {
            phases.push(("zones".into(), self.timings.zones));
        }
        phases
    }
}
