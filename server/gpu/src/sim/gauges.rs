//! Gauges on the GPU backend: measured on the device from the sorted state, or on the host
//! from a download (the reference the device's are tested against).

use super::*;

impl GpuSimulation {
    /// The gauges measured on the host from a download of the device state, by the CPU's
    /// `Probe`: the twin the device's gauge kernels are tested against.
    pub fn measure_on_host(&self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, GpuError> {
        let (p, sort) = self.download_with_cells()?;
        let mut inputs = KernelInputs::default();
        if gauges.iter().any(|g| matches!(g.kind, GaugeKind::Force { .. })) {
            inputs.fill(&self.grid, &sort, &p, &self.consts.eos);
        }
        Ok(measure_gauges(
            &self.consts,
            &self.grid,
            &sort,
            &p,
            &inputs,
            self.domain_min_z,
            gauges,
        ))
    }

    /// A point as (offset from its cell's corner, cell index bits), or u32::MAX outside the grid.
    pub(super) fn gauge_point(&self, p: DVec3) -> ([f32; 4], Option<[u32; 3]>) {
        let p = self.grid.wrap(p);
        match self.grid.cell_of(p) {
            Some(c) => {
                let o = self.grid.offset_in(c, p);
                ([o.x, o.y, o.z, bits(self.grid.linear(c))], Some(c))
            }
            None => ([0.0, 0.0, 0.0, bits(u32::MAX)], None),
        }
    }

    /// Measures the gauges with the kernels of `gauges.wgsl`: the device sums over the particles
    /// near each gauge and only those sums come back (the CPU's `Probe` is the twin).
    pub(super) fn measure_on_device(&mut self, gauges: &[GaugeDef]) -> Result<Vec<GaugeValue>, GpuError> {
        // Inputs: every sample point of SWL and velocity gauges, MaxZ lines, force mks.
        let mut points: Vec<DVec3> = Vec::new();
        let mut first_point = Vec::with_capacity(gauges.len());
        let mut swl_lines = Vec::new();
        let (mut maxz, mut force) = (Vec::new(), Vec::new());
        for g in gauges {
            first_point.push(points.len());
            match &g.kind {
                GaugeKind::Swl {
                    point0,
                    point2,
                    point_dp,
                    ..
                } => {
                    let line = swl_points(*point0, *point2, *point_dp);
                    points.extend(&line);
                    swl_lines.push(line);
                }
                GaugeKind::Velocity { point } => points.push(*point),
                GaugeKind::MaxZ { .. } => maxz.push(g),
                GaugeKind::Force { mk, .. } => force.push(*mk),
            }
        }
        let (np, nz, nf) = (points.len(), maxz.len(), force.len());
        let h = self.consts.h;
        let ad = if self.consts.three_d {
            21.0 / (16.0 * std::f64::consts::PI * h * h * h)
        } else {
            7.0 / (4.0 * std::f64::consts::PI * h * h)
        };
        let mut io: Vec<[f32; 4]> = vec![
            [bits(np as u32), bits(nz as u32), bits(nf as u32), 0.0],
            [ad as f32, (1.0 / h) as f32, 0.0, 0.0],
        ];
        io.extend(points.iter().map(|p| self.gauge_point(*p).0));
        let mut maxz_cells = Vec::with_capacity(nz);
        for g in &maxz {
            if let GaugeKind::MaxZ {
                point0,
                height,
                dist_limit,
            } = g.kind
            {
                let (pt, c) = self.gauge_point(point0);
                io.push(pt);
                io.push([dist_limit as f32, height as f32, 0.0, 0.0]);
                maxz_cells.push(c);
            }
        }
        io.extend(force.iter().map(|&mk| [bits(mk as u32), 0.0, 0.0, 0.0]));
        let out_at = io.len();
        io.resize(out_at + np + nz + nf, [0.0; 4]);
        let bytes: &[u8] = bytemuck::cast_slice(&io);
        match &self.gauge_io {
            Some((buf, _)) if buf.size() >= bytes.len() as u64 => self.gpu.queue.write_buffer(buf, 0, bytes),
            _ => {
                let buf = init(&self.gpu.device, "gauges", bytes);
                let bind = bind_in_order(&self.gpu.device, &self.k.gauge_layout, "gauges", [&buf]);
                self.gauge_io = Some((buf, bind));
            }
        }
        let (buf, bind) = self.gauge_io.as_ref().expect("made just above");
        let mut enc = self.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(1, bind, &[]);
            if np > 0 {
                self.use_pipe(&mut pass, &self.k.probe_points);
                pass.dispatch_workgroups((np as u32).div_ceil(64), 1, 1);
            }
            if nz > 0 {
                self.use_pipe(&mut pass, &self.k.probe_maxz);
                pass.dispatch_workgroups((nz as u32).div_ceil(64), 1, 1);
            }
            if nf > 0 {
                self.use_pipe(&mut pass, &self.k.probe_force);
                pass.dispatch_workgroups(nf as u32, 1, 1);
            }
        }
        self.gpu.queue.submit([enc.finish()]);
        let size = std::mem::size_of::<[f32; 4]>() as u64;
        let raw = self.read(None, &[(buf, out_at as u64 * size, (np + nz + nf) as u64 * size)])?;
        let out: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&raw[0]);
        let (at_points, rest) = out.split_at(np);
        let (at_maxz, at_force) = rest.split_at(nz);
        let (mut kz, mut kf, mut ks) = (0, 0, 0);
        let values = gauges
            .iter()
            .zip(&first_point)
            .map(|(g, &first)| match &g.kind {
                GaugeKind::Swl { mass_limit, .. } => {
                    let line = &swl_lines[ks];
                    ks += 1;
                    let masses: Vec<f64> = at_points[first..first + line.len()]
                        .iter()
                        .map(|o| o[0] as f64)
                        .collect();
                    GaugeValue::Swl(swl_from_masses(line, &masses, *mass_limit))
                }
                GaugeKind::Velocity { .. } => {
                    let o = at_points[first];
                    GaugeValue::Velocity(DVec3::new(o[1] as f64, o[2] as f64, o[3] as f64))
                }
                GaugeKind::MaxZ { .. } => {
                    let (o, c) = (at_maxz[kz], maxz_cells[kz]);
                    kz += 1;
                    let z = match c {
                        Some(c) if o[0] > 0.0 => self.grid.cell_origin(c).z + o[1] as f64,
                        _ => f64::NEG_INFINITY,
                    };
                    GaugeValue::MaxZ(z.max(self.domain_min_z))
                }
                GaugeKind::Force { .. } => {
                    let o = at_force[kf];
                    kf += 1;
                    GaugeValue::Force(Vec3::new(o[0], o[1], o[2]).as_dvec3() * self.consts.mass_bound)
                }
            })
            .collect();
        Ok(values)
    }
}
