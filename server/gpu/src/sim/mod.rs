//! A run on the GPU: the particle state lives on the device; the host records batches of steps
//! (sort → forces → time step → integrate → check, all on the device, dt included) and reads
//! back a few numbers per batch. Particle data comes back only for outputs and gauges.

use crate::context::{self, Gpu, GpuError};
use crate::kernels::{Kernels, Pipe, storage_buffers_needed};
use crate::layout::{Damping, Excluded, KIND_BUFFER, KIND_OUT, Motion, Params, State};
use glam::{DVec3, Vec3};
use std::time::{Duration, Instant};
use surfzone_engine::backend::Backend;
use surfzone_engine::error::NumericalError;
use surfzone_engine::gauges::measure::{swl_from_masses, swl_points};
use surfzone_engine::gauges::{GaugeDef, GaugeKind, GaugeValue};
use surfzone_engine::motion::BodyTrack;
use surfzone_engine::nsearch::{CellGrid, CellSort};
use surfzone_engine::particles::{Kind, Particles};
use surfzone_engine::scene::Scene;
use surfzone_engine::scene::params::Parameters;
use surfzone_engine::setup::RunSetup;
use surfzone_engine::simulation::{ExcludedParticle, ExclusionReason, check_exclusion_limits, measure_gauges};
use surfzone_engine::sph::SphConstants;
use surfzone_engine::sph::integrator::StepAlgorithm;
use surfzone_engine::sph::interaction::{Coefs, KernelInputs};
use surfzone_engine::sph::kernel::KernelKind;
use surfzone_engine::sph::kernel::{CubicSpline, Wendland};
use surfzone_engine::sph::shifting::Shifting;
use surfzone_engine::sph::timestep::TimeStepRule;
use wgpu::util::DeviceExt;

mod buffers;
mod build;
mod gauges;
mod params;
mod readback;
mod relax;
mod step;
mod zones;

use buffers::*;
use params::*;
use readback::*;
use step::*;

pub use readback::SortProbe;

/// Most steps recorded in one submission.
const MAX_BATCH: u32 = 256;
/// Samples of a body's motion table per step of a batch (at the largest dt: finer at any
/// other). Linear interpolation of a sinusoid of period T between samples dt/4 apart is off by
/// (2π dt/4T)²/8 of its amplitude, below 1e-7 for dt < T/1000.
const MOTION_SAMPLES_PER_STEP: u32 = 4;

/// Byte offset of `State::t_batch`.
const T_BATCH_OFFSET: u64 = std::mem::offset_of!(State, t_batch) as u64;
/// Byte offset of `State::n_excluded`.
const N_EXCLUDED_OFFSET: u64 = std::mem::offset_of!(State, n_excluded) as u64;

/// Samples in a batch's motion table per body.
fn motion_samples(steps: u32) -> u32 {
    MOTION_SAMPLES_PER_STEP * steps + 2
}
const WG: u32 = 128;

/// The GPU backend's run.
pub struct GpuSimulation {
    gpu: Gpu,
    k: Kernels,
    b: Buffers,
    consts: SphConstants,
    params: Parameters,
    grid: CellGrid,
    n_cap: u32,
    n_bins: u32,
    n_chunks: u32,
    motions: Vec<BodyTrack>,
    /// Damping zones the device applies after each step.
    n_damping: usize,
    rule: TimeStepRule,
    domain_min_z: f64,
    time: f64,
    steps: u64,
    /// The state read back after the last batch.
    state: State,
    excluded: Vec<ExcludedParticle>,
    n_fluid_initial: usize,
    host: Option<Particles>,
    loop_time: Duration,
    readback_time: Duration,
    /// The gauges' input/output buffer and its bind group, kept between measurements (grown
    /// when a measurement needs more).
    gauge_io: Option<(wgpu::Buffer, wgpu::BindGroup)>,
    /// The open boundary zones (`<inout>`), if the scene has any.
    zones: Option<zones::DeviceZones>,
    /// The relaxation zones (`<relaxationzones>`), if the scene has any.
    relax: Option<relax::DeviceRelax>,
    /// The dt of the last step.
    last_dt: f64,
}

/// A position as the device holds it: the offset from the corner of its cell (w: the cell's x
/// index) and the cell's linear index; a point outside the grid goes to the nearest cell.
fn place(grid: &CellGrid, x: DVec3) -> ([f32; 4], u32) {
    let r = (x - grid.origin) / grid.cell;
    let c = [0, 1, 2].map(|a| {
        if a == 1 && grid.dims[1] == 1 {
            0
        } else {
            (r[a].floor().max(0.0) as u32).min(grid.dims[a] - 1)
        }
    });
    let o = grid.offset_in(c, x);
    ([o.x, o.y, o.z, c[0] as f32], grid.linear(c))
}

impl GpuSimulation {
    /// The adapter this run uses.
    pub fn adapter(&self) -> String {
        self.gpu.describe()
    }

    fn encoder(&self) -> wgpu::CommandEncoder {
        self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("surfzone"),
        })
    }

    /// The particles in the arrays now (the device's count as last read or set): what a
    /// per-particle kernel is dispatched over, rather than the arrays' capacity (idle
    /// invocations cost time on some devices: lavapipe's steps took 1.7 times as long with
    /// twice the capacity). A batch's sorts only ever shrink the count.
    fn live(&self) -> u32 {
        self.state.n.max(1)
    }

    /// The particles the arrays hold before they must grow.
    pub fn capacity(&self) -> u32 {
        self.n_cap
    }

    /// The grid the device sorts on.
    pub fn grid(&self) -> &CellGrid {
        &self.grid
    }
}

impl Backend for GpuSimulation {
    fn device_memory_bytes(&self) -> Option<u64> {
        Some(self.b.bound.iter().map(|(buf, _)| buf.size()).sum::<u64>() + self.b.staging.size())
    }

    fn backend_name(&self) -> &'static str {
        "gpu"
    }

    fn device_name(&self) -> String {
        self.adapter()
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
        if self.steps == 0 && !self.motions.is_empty() {
            self.place_bodies();
        }
        let start = self.steps;
        let awas = self.motions.iter().any(|b| b.awas.is_some());
        loop {
            let bound = self.dt_bound();
            // Steps that cannot pass `until` at the largest dt, at least one; one at a time
            // where AWAS corrects a paddle from each step's measurement.
            let room = ((until - self.time) / bound).floor();
            let n = if awas {
                self.update_awas()?;
                1
            } else if self.zones.is_some() {
                // The zones update their particles between steps.
                1
            } else if room.is_finite() && room > 1.0 {
                (room as u32).min(MAX_BATCH)
            } else {
                1
            };
            self.zones_before_step()?;
            self.batch(n)?;
            self.zones_after_step()?;
            if self.time >= until {
                return Ok(self.steps - start);
            }
        }
    }

    fn particles(&mut self) -> Result<&Particles, NumericalError> {
        if self.host.is_none() {
            let (p, _, _) = self.download(false).map_err(|e| self.device_error(e))?;
            self.host = Some(p);
        }
        Ok(self.host.as_ref().expect("downloaded just above"))
    }

    fn measure(&mut self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, NumericalError> {
        self.measure_on_device(gauges).map_err(|e| self.device_error(e))
    }

    fn excluded(&self) -> &[ExcludedParticle] {
        &self.excluded
    }

    fn bodies(&self) -> &[BodyTrack] {
        &self.motions
    }

    fn dt_raised_count(&self) -> u64 {
        self.state.raised as u64
    }

    fn fluid_mass(&self) -> f64 {
        // The zones' counts: buffer particles that became fluid, and fluid that became buffer
        // or was removed.
        let (into, out) = self
            .zone_stats()
            .iter()
            .fold((0, 0), |a, z| (a.0 + z.to_fluid, a.1 + z.from_fluid));
        let n = self.n_fluid_initial as i64 - self.excluded.len() as i64 + into as i64 - out as i64;
        n as f64 * self.consts.mass_fluid
    }

    fn zone_stats(&self) -> Vec<surfzone_engine::zones::ZoneStats> {
        self.zones.as_ref().map_or_else(Vec::new, |z| z.set.stats.clone())
    }

    fn zones(&self) -> Option<&surfzone_engine::zones::ZoneSet> {
        self.zones.as_ref().map(|z| &z.set)
    }

    fn push_coupled(&mut self, k: usize, samples: Vec<surfzone_engine::zones::CoupledSample>) -> Result<(), String> {
        match &mut self.zones {
            Some(z) => z.set.push_coupled(k, samples),
            None => Err("the scene has no open boundary zones".into()),
        }
    }

    fn zone_feedback(&mut self, k: usize, xi: &[f64]) -> Result<Vec<[f64; 3]>, NumericalError> {
        if self.zones.is_none() {
            return Ok(Vec::new());
        }
        // The probe on a download of the device state, as the CPU's on its own (the cells of
        // the last sort, the particles where the step left them).
        let (p, sort) = self.download_with_cells().map_err(|e| self.device_error(e))?;
        let probe = surfzone_engine::gauges::measure::Probe {
            particles: &p,
            grid: &self.grid,
            sort: &sort,
            h: self.consts.h,
            mass_fluid: self.consts.mass_fluid,
            three_d: self.consts.three_d,
            domain_min_z: self.domain_min_z,
        };
        let z = self.zones.as_ref().expect("checked above");
        Ok(z.set.feedback(k, xi, &probe))
    }

    fn kernel_times(&mut self, steps: u32) -> Result<Vec<(String, Duration)>, NumericalError> {
        if !self.gpu.timestamps {
            return Ok(Vec::new());
        }
        let steps = if self.motions.is_empty() && self.zones.is_none() {
            steps.clamp(1, MAX_BATCH)
        } else {
            1
        };
        let count = 2 * STAGES_PER_STEP * steps;
        let mut prof = Profiler {
            set: self.gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("stage timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolve: self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("stage timestamps"),
                size: 8 * count as u64,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            period_ns: self.gpu.queue.get_timestamp_period() as f64,
            times: [Duration::ZERO; 4],
        };
        self.zones_before_step()?;
        self.batch_timed(steps, Some(&mut prof))?;
        self.zones_after_step()?;
        Ok(STAGES
            .iter()
            .map(|(stage, name)| (name.to_string(), prof.times[*stage as usize]))
            .collect())
    }

    fn phase_times(&self) -> Vec<(String, Duration)> {
        vec![
            (
                "device_and_submit".into(),
                self.loop_time.saturating_sub(self.readback_time),
            ),
            ("wait_and_readback".into(), self.readback_time),
            ("zones".into(), self.zones.as_ref().map_or(Duration::ZERO, |z| z.time)),
        ]
    }
}
