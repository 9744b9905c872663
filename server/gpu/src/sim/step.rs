//! Recording and running batches of steps: the stages of a step (sort, forces, integrate,
//! checks), the motion tables and AWAS between batches, and the stage timer.

use super::*;

/// The stages of a step, as `kernel_times` reports them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stage {
    /// Bin keys, counts, scan, scatter, in-bin order, gather.
    Sort,
    /// Pair interactions and the dt reductions.
    Forces,
    /// Save, predictor, corrector or Verlet, body motion.
    Integrate,
    /// Exclusion marks, non-finite checks and the end-of-step record.
    Checks,
}

pub(super) const STAGES: [(Stage, &str); 4] = [
    (Stage::Sort, "sort"),
    (Stage::Forces, "forces"),
    (Stage::Integrate, "integrate"),
    (Stage::Checks, "checks"),
];

/// Where `encode_step` records a stage's dispatches.
pub(super) trait Recorder {
    fn stage(&mut self, stage: Stage, record: &dyn Fn(&mut wgpu::ComputePass<'_>));
}

/// All stages into one compute pass (the normal run).
pub(super) struct OnePass<'a, 'p>(&'a mut wgpu::ComputePass<'p>);

impl Recorder for OnePass<'_, '_> {
    fn stage(&mut self, _: Stage, record: &dyn Fn(&mut wgpu::ComputePass<'_>)) {
        record(self.0)
    }
}

/// Each stage in its own pass, with timestamps written at its start and end.
pub(super) struct Timed<'a> {
    pub(super) enc: &'a mut wgpu::CommandEncoder,
    pub(super) set: &'a wgpu::QuerySet,
    pub(super) stages: Vec<Stage>,
}

impl Recorder for Timed<'_> {
    fn stage(&mut self, stage: Stage, record: &dyn Fn(&mut wgpu::ComputePass<'_>)) {
        let q = 2 * self.stages.len() as u32;
        let mut pass = self.enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("timed stage"),
            timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                query_set: self.set,
                beginning_of_pass_write_index: Some(q),
                end_of_pass_write_index: Some(q + 1),
            }),
        });
        record(&mut pass);
        self.stages.push(stage);
    }
}

/// Timestamp queries for one timed batch, and the device time summed per stage.
pub(super) struct Profiler {
    pub(super) set: wgpu::QuerySet,
    pub(super) resolve: wgpu::Buffer,
    pub(super) period_ns: f64,
    pub(super) times: [Duration; 4],
}

/// Most stages a step records (Symplectic: sort, forces, integrate, forces, integrate, checks).
pub(super) const STAGES_PER_STEP: u32 = 6;

impl GpuSimulation {
    /// Sets `pipe` and its bind group on `pass`.
    pub(super) fn use_pipe(&self, pass: &mut wgpu::ComputePass, pipe: &Pipe) {
        pass.set_pipeline(&pipe.pipeline);
        pass.set_bind_group(0, &self.b.groups[pipe.id], &[]);
    }

    pub(super) fn dispatch(&self, pass: &mut wgpu::ComputePass, pipe: &Pipe, n: u32, per: u32) {
        self.use_pipe(pass, pipe);
        let (x, y) = groups(n, per);
        pass.dispatch_workgroups(x, y, 1);
    }

    pub(super) fn encode_sort(&self, pass: &mut wgpu::ComputePass) {
        let k = &self.k;
        let n = self.live();
        self.dispatch(pass, &k.bin_keys, n, WG);
        self.dispatch(pass, &k.clear_counts, self.n_bins, WG);
        self.dispatch(pass, &k.count_bins, n, WG);
        self.dispatch(pass, &k.scan_local, self.n_chunks * 1024, 1024);
        self.dispatch(pass, &k.scan_sums, 1, 1);
        self.dispatch(pass, &k.scan_add, self.n_chunks * 1024, 1024);
        self.dispatch(pass, &k.scatter, n, WG);
        self.dispatch(pass, &k.sort_bins, self.n_bins, WG);
        for p in k.gather.iter().chain(&k.copy_back) {
            self.dispatch(pass, p, n, WG);
        }
        self.dispatch(pass, &k.set_count, 1, 1);
    }

    pub(super) fn encode_forces(&self, pass: &mut wgpu::ComputePass, mode: usize) {
        let k = &self.k;
        if self.consts.mdbc {
            self.dispatch(pass, &k.mdbc, self.live(), WG);
        }
        // Modes 1 and 2 finish a step (corrector, Verlet): the no-penetration changes are theirs.
        if self.consts.no_penetration && mode != 0 {
            self.dispatch(pass, &k.no_penetration, self.live(), WG);
        }
        if self.params.shifting != Shifting::Off && mode != 0 {
            self.dispatch(pass, &k.shifting, self.live(), WG);
        }
        self.dispatch(pass, &k.forces, self.live(), WG);
        self.use_pipe(pass, &k.reduce_partial);
        pass.dispatch_workgroups(k.reduce_groups, 1, 1);
        self.use_pipe(pass, &k.reduce_dt[mode]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Records one whole step, stage by stage, through `rec`; `motion` moves the prescribed
    /// bodies at the predictor's half step and at the end of the step.
    pub(super) fn encode_step(&self, rec: &mut impl Recorder, motion: bool) {
        let k = &self.k;
        let damping = self.n_damping > 0;
        let n = self.live();
        // After the corrector (or Verlet's step) and the damping, as the CPU backend.
        let relax = |p: &mut wgpu::ComputePass| {
            if let Some(r) = &self.relax {
                p.set_bind_group(1, &r.bind, &[]);
                self.dispatch(p, &k.relax, n, WG);
            }
        };
        rec.stage(Stage::Sort, &|p| self.encode_sort(p));
        match self.params.step_algorithm {
            StepAlgorithm::Symplectic => {
                rec.stage(Stage::Forces, &|p| self.encode_forces(p, 0));
                rec.stage(Stage::Integrate, &|p| {
                    self.dispatch(p, &k.save, n, WG);
                    self.dispatch(p, &k.predictor, n, WG);
                    if motion {
                        self.dispatch(p, &k.motion[0], n, WG);
                    }
                });
                rec.stage(Stage::Forces, &|p| self.encode_forces(p, 1));
                rec.stage(Stage::Integrate, &|p| {
                    self.dispatch(p, &k.corrector, n, WG);
                    if damping {
                        self.dispatch(p, &k.damp, n, WG);
                    }
                    relax(p);
                    if motion {
                        self.dispatch(p, &k.motion[1], n, WG);
                    }
                });
            }
            StepAlgorithm::Verlet => {
                rec.stage(Stage::Forces, &|p| self.encode_forces(p, 2));
                rec.stage(Stage::Integrate, &|p| {
                    self.dispatch(p, &k.verlet, n, WG);
                    if damping {
                        self.dispatch(p, &k.damp, n, WG);
                    }
                    relax(p);
                    if motion {
                        self.dispatch(p, &k.motion[3], n, WG);
                    }
                });
            }
        }
        rec.stage(Stage::Checks, &|p| {
            self.dispatch(p, &k.check, n, WG);
            self.use_pipe(p, &k.end_step);
            p.dispatch_workgroups(1, 1, 1);
        });
    }

    /// Uploads the bodies' motion tables for a batch of up to `steps` steps from the current
    /// time: each body's displacement still to make (beyond what its particles have had) and
    /// velocity, sampled from the host's f64 timeline over the longest time the batch can span.
    pub(super) fn motion_table(&mut self, steps: u32) {
        let samples = motion_samples(steps);
        let tau = steps as f64 * self.dt_bound() / (samples - 2) as f64;
        let mut table = vec![Motion {
            delta: [tau as f32, samples as f32, 0.0, 0.0],
            vel: [0.0; 4],
        }];
        for body in &self.motions {
            let applied = body.applied();
            for k in 0..samples {
                let t = self.time + k as f64 * tau;
                // A turning body's samples carry its angle still to turn and its angular velocity.
                let (d, v) = match body.angle_at(t) {
                    Some((theta, omega)) => (
                        Vec3::new((theta - body.applied_angle()) as f32, 0.0, 0.0),
                        Vec3::new(omega as f32, 0.0, 0.0),
                    ),
                    None => (
                        (body.displacement_at(t) - applied).as_vec3(),
                        body.velocity_at(t).as_vec3(),
                    ),
                };
                table.push(Motion {
                    delta: [d.x, d.y, d.z, body.mk as f32],
                    vel: [v.x, v.y, v.z, 0.0],
                });
            }
        }
        // Then two entries per body: a turning body's axis point (relative to the grid origin; w 1)
        // and axis, or zeros (w 0) for a translating body.
        for body in &self.motions {
            match body.rotation_axis() {
                Some((point, axis)) => {
                    let p = (point - self.grid.origin).as_vec3();
                    let a = axis.as_vec3();
                    table.push(Motion {
                        delta: [p.x, p.y, p.z, 1.0],
                        vel: [0.0; 4],
                    });
                    table.push(Motion {
                        delta: [a.x, a.y, a.z, 0.0],
                        vel: [0.0; 4],
                    });
                }
                None => table.extend([<Motion as bytemuck::Zeroable>::zeroed(); 2]),
            }
        }
        self.gpu
            .queue
            .write_buffer(&self.b.motion, 0, bytemuck::cast_slice(&table));
    }

    /// Feeds each absorbing wavemaker the surface its gauge measures on the device now and
    /// places the bodies again where a correction changed (as the CPU backend does each step).
    pub(super) fn update_awas(&mut self) -> Result<(), NumericalError> {
        let t = self.time;
        let asks: Vec<(usize, GaugeDef)> = self
            .motions
            .iter()
            .enumerate()
            .filter(|_| self.steps > 0)
            .filter_map(|(i, b)| {
                let kind = b.awas_gauge(t)?;
                Some((
                    i,
                    GaugeDef {
                        name: format!("awas_mkbound{}", b.timeline.mkbound),
                        kind,
                        timing: surfzone_engine::gauges::GaugeTiming::every_step(),
                    },
                ))
            })
            .collect();
        let defs: Vec<GaugeDef> = asks.iter().map(|(_, d)| d.clone()).collect();
        let values = if defs.is_empty() {
            Vec::new()
        } else {
            self.measure_on_device(&defs).map_err(|e| self.device_error(e))?
        };
        let mut changed = false;
        for (i, body) in self.motions.iter_mut().enumerate() {
            if body.awas.is_none() {
                continue;
            }
            let z = asks
                .iter()
                .zip(&values)
                .find(|((j, _), _)| *j == i)
                .and_then(|(_, v)| match v {
                    GaugeValue::Swl(p) => Some(p.z),
                    _ => None,
                });
            changed |= body.awas_update(t, z);
        }
        if changed {
            self.place_bodies();
        }
        Ok(())
    }

    /// Places the bodies where their motion has them at the start of the run (its own small
    /// submission).
    pub(super) fn place_bodies(&mut self) {
        self.motion_table(1);
        self.gpu
            .queue
            .write_buffer(&self.b.state, T_BATCH_OFFSET, bytemuck::bytes_of(&0f32));
        let mut enc = self.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.dispatch(&mut pass, &self.k.motion[2], self.live(), WG);
        }
        self.gpu.queue.submit([enc.finish()]);
        let t = self.time;
        for body in &mut self.motions {
            body.move_to(t);
            body.turn_to(t);
        }
    }

    /// The largest time step the next steps can take (the rule's bound, or the next step's dt
    /// when that is larger, as DtIni can be): a batch that short cannot pass `until`.
    pub(super) fn dt_bound(&self) -> f64 {
        self.rule.max_dt().max(self.state.dt as f64)
    }

    /// Runs one batch of `steps` steps and folds its records into the host's view.
    pub(super) fn batch(&mut self, steps: u32) -> Result<(), NumericalError> {
        self.batch_timed(steps, None)
    }

    /// `batch`, and with `profiler` each stage of each step in its own compute pass between
    /// two timestamps, whose device time is added to `profiler.times`.
    pub(super) fn batch_timed(&mut self, steps: u32, profiler: Option<&mut Profiler>) -> Result<(), NumericalError> {
        let t0 = Instant::now();
        let with_motion = !self.motions.is_empty();
        if with_motion {
            self.motion_table(steps);
        }
        if let Some(r) = &mut self.relax {
            r.upload(&self.gpu.queue, self.time);
        }
        // Reset the batch's step counter and clock.
        self.gpu
            .queue
            .write_buffer(&self.b.state, 12, bytemuck::bytes_of(&0u32));
        self.gpu
            .queue
            .write_buffer(&self.b.state, T_BATCH_OFFSET, bytemuck::bytes_of(&0f32));
        let mut enc = self.encoder();
        let mut timed_stages = Vec::new();
        match &profiler {
            None => {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
                let mut rec = OnePass(&mut pass);
                for _ in 0..steps {
                    self.encode_step(&mut rec, with_motion);
                }
            }
            Some(prof) => {
                let mut rec = Timed {
                    enc: &mut enc,
                    set: &prof.set,
                    stages: Vec::new(),
                };
                for _ in 0..steps {
                    self.encode_step(&mut rec, with_motion);
                }
                timed_stages = rec.stages;
                enc.resolve_query_set(&prof.set, 0..2 * timed_stages.len() as u32, &prof.resolve, 0);
            }
        }
        if self.zones.is_some() {
            // The particles the zones act on after this batch, counted in its read-back.
            self.encode_zone_select(&mut enc);
        }
        self.gpu.queue.submit([enc.finish()]);
        let t1 = Instant::now();
        let (time, step) = (self.time, self.steps);
        let numerical = move |e: GpuError| NumericalError::Device {
            what: e.to_string(),
            time,
            step,
        };
        let before = self.state;
        let rec = self.read_state(steps, self.zones.is_some()).map_err(numerical)?;
        let st = self.state;
        let mut times = Vec::with_capacity(rec.len());
        for r in &rec {
            self.last_dt = f32::from_bits(r[0]) as f64;
            self.time += self.last_dt;
            times.push(self.time);
        }
        self.steps += st.k as u64;
        if st.n_excluded > before.n_excluded {
            let size = std::mem::size_of::<Excluded>() as u64;
            let raw = self
                .read(
                    None,
                    &[(
                        self.b.excluded(),
                        before.n_excluded as u64 * size,
                        (st.n_excluded - before.n_excluded) as u64 * size,
                    )],
                )
                .map_err(numerical)?;
            let mut new: Vec<Excluded> = bytemuck::pod_collect_to_vec(&raw[0]);
            new.sort_by_key(|e| (e.step, e.idp));
            let first_step = before.step;
            for e in new {
                let kk = (e.step.saturating_sub(first_step) as usize).min(times.len().saturating_sub(1));
                let c = self.grid.coords(e.cell);
                let pos = self.grid.cell_origin(c) + Vec3::new(e.posc[0], e.posc[1], e.posc[2]).as_dvec3();
                self.excluded.push(ExcludedParticle {
                    idp: e.idp,
                    time: times.get(kk).copied().unwrap_or(self.time),
                    reason: if e.reason == 0 {
                        ExclusionReason::Position
                    } else {
                        ExclusionReason::Density
                    },
                    pos,
                    vel: Vec3::new(e.velrho[0], e.velrho[1], e.velrho[2]),
                    rho: e.velrho[3],
                });
            }
        }
        if st.n_excluded > 0 {
            // Read: the next batch's records start again at the first slot, so that a run that
            // takes fluid in through zones never outgrows the buffer.
            self.gpu
                .queue
                .write_buffer(&self.b.state, N_EXCLUDED_OFFSET, bytemuck::bytes_of(&0u32));
            self.state.n_excluded = 0;
        }
        if let Some(prof) = profiler {
            let raw = self
                .read(None, &[(&prof.resolve, 0, 16 * timed_stages.len() as u64)])
                .map_err(numerical)?;
            let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&raw[0]);
            for (k, stage) in timed_stages.iter().enumerate() {
                let ns = ticks[2 * k + 1].saturating_sub(ticks[2 * k]) as f64 * prof.period_ns;
                prof.times[*stage as usize] += Duration::from_secs_f64(ns * 1e-9);
            }
        }
        self.host = None;
        self.readback_time += t1.elapsed();
        self.loop_time += t0.elapsed();
        // The device moved the bodies to the batch's end: the host's record follows.
        let t = self.time;
        for body in &mut self.motions {
            body.move_to(t);
            body.turn_to(t);
        }
        if st.n_nonfinite > 0 {
            return Err(NumericalError::NonFinite {
                what: format!(
                    "particle idp {} (and {} values in all)",
                    st.first_bad_idp, st.n_nonfinite
                ),
                time: self.time,
                step: self.steps,
            });
        }
        check_exclusion_limits(
            &self.params,
            self.excluded.len(),
            self.n_fluid_initial,
            self.time,
            self.steps,
        )
    }
}
