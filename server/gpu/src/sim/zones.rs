//! Open boundary zones (`<inout>`) on the GPU backend.
//!
//! The zones' rules are the CPU backend's own (`surfzone_engine::zones::ZoneSet`), run on the
//! host over the particles they read: every fluid and buffer particle behind a zone's plane or
//! within its reach in front of it (`ZoneSet::reach`: the mirrored buffer, the zone's gauges,
//! a kernel support around each). After each step the device selects those (`zone_select`) and
//! the host reads them back and runs the step's zone update on them (buffer particles move,
//! cross into the fluid, are refilled behind, leave; fluid enters the buffer), then writes back
//! what changed (`zone_apply`): new particles at the end of the arrays, removed ones marked for
//! the next sort, whose compaction on the device drops them. Before the next step the host
//! imposes the zones' velocity and density on the same copy and writes the buffer particles
//! again. Both updates run where the CPU backend runs them, on the state it would have, so the
//! two backends agree to the f32 rounding of the device's positions.
//!
//! Two differences from the CPU remain, both in rare coincidences. The device checks the fluid
//! for exclusion (density or position out of range) inside the step, before the zone update;
//! the CPU checks after it, so a particle that leaves the valid range in the same step as it
//! enters a buffer is excluded here and converted or removed there. And the zone update visits
//! the particles in the arrays' order, by the cells of the step's start and by id within a
//! cell; the CPU's sort keeps a cell's particles in their previous order (and in 3D splits a
//! cell into x slabs): where two buffer particles of one zone cross in the same step and cell,
//! their refills may take each other's new ids (the same particles, labelled the other way).
//!
//! Cost: one step per batch, whose read-back brings the selection's count with the device's
//! state, and one more read-back per step for the selected particles, plus the host's work on
//! a few layers of particles per zone.

use super::{GpuSimulation, WG, bind_in_order, place};
use crate::context::GpuError;
use crate::layout::{KIND_OUT, ZONE_NEW, ZoneRec};
use glam::Vec3;
use std::time::{Duration, Instant};
use surfzone_engine::error::NumericalError;
use surfzone_engine::nsearch::{CellGrid, CellSort, SortClass};
use surfzone_engine::particles::{Kind, Particles};
use surfzone_engine::scene::Scene;
use surfzone_engine::zones::ZoneSet;
use wgpu::util::DeviceExt;

/// A GPU run's zones: their rules and state, their buffers on the device, and the particles of
/// the last selection.
pub(super) struct DeviceZones {
    pub set: ZoneSet,
    table: wgpu::Buffer,
    rec: wgpu::Buffer,
    ctl: wgpu::Buffer,
    bind: wgpu::BindGroup,
    /// From a step's zone update to the next step's impose: the particles read back, sorted
    /// by cell on the host, and each one's index in the device's arrays.
    local: Option<Local>,
    /// The selection's count, where the last batch selected and read it with its state.
    selected: Option<u32>,
    /// Host and read-back time spent on the zones.
    pub time: Duration,
}

struct Local {
    p: Particles,
    index: Vec<u32>,
    sort: CellSort,
}

impl DeviceZones {
    pub fn new(
        set: ZoneSet,
        scene: &Scene,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        n_cap: u32,
    ) -> DeviceZones {
        let origin = scene.grid().origin;
        let mut slabs = Vec::new();
        for (k, d) in set.defs.iter().enumerate() {
            let o = (d.origin - origin).as_vec3();
            let n = d.normal.as_vec3();
            // Everything behind the plane (buffer, and fluid past it, which the zone removes);
            // in front, the zone's reach and a particle spacing more for a step's motion.
            slabs.push([o.x, o.y, o.z, -f32::MAX]);
            slabs.push([n.x, n.y, n.z, (set.reach(k) + scene.dp) as f32]);
        }
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let table = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("zone slabs"),
            contents: bytemuck::cast_slice(&slabs),
            usage,
        });
        let rec = records(device, n_cap);
        let ctl = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("zone counts"),
            size: 16,
            usage,
            mapped_at_creation: false,
        });
        let bind = zone_group(device, layout, [&table, &rec, &ctl]);
        DeviceZones {
            set,
            table,
            rec,
            ctl,
            bind,
            local: None,
            selected: None,
            time: Duration::ZERO,
        }
    }

    /// New records for arrays of `n_cap` particles (after they grew; the records hold nothing
    /// between a step's zone update and the next).
    pub fn resize(&mut self, device: &wgpu::Device, layout: &wgpu::BindGroupLayout, n_cap: u32) {
        self.rec = records(device, n_cap);
        self.bind = zone_group(device, layout, [&self.table, &self.rec, &self.ctl]);
    }

    /// Drops the copy of the last selection (after a sort outside the step loop, which
    /// reorders the arrays): the next impose selects again.
    pub fn forget_copy(&mut self) {
        self.local = None;
        self.selected = None;
    }
}

/// The zones' records: a selection holds at most every particle, and a write set at most
/// every particle the arrays can hold.
fn records(device: &wgpu::Device, n_cap: u32) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("zone records"),
        size: n_cap.max(1) as u64 * std::mem::size_of::<ZoneRec>() as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Bind group 1 of the zones' kernels: the slabs, the records, the counts.
fn zone_group(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, bufs: [&wgpu::Buffer; 3]) -> wgpu::BindGroup {
    bind_in_order(device, layout, "zones", bufs)
}

/// `p` sorted by cell for the impose's neighbour sums (particles outside the grid dropped, as
/// the CPU backend's sort drops buffer particles that left it), with `index` following.
fn sorted(grid: &CellGrid, mut p: Particles, index: Vec<u32>) -> Local {
    let n = p.len();
    let mut class = vec![SortClass::Fluid; n];
    let cell: Vec<u32> = (0..n)
        .map(|i| match grid.cell_of(p.pos[i]) {
            Some(c) => grid.linear(c),
            None => {
                class[i] = SortClass::Out;
                0
            }
        })
        .collect();
    let sort = CellSort::build_with_slabs(grid, &class, &cell, &vec![0; n], 1);
    p.permute(&sort.order);
    let index = sort.order.iter().map(|&o| index[o as usize]).collect();
    Local { p, index, sort }
}

impl GpuSimulation {
    /// Records the selection of the particles the zones act on (the zones' count reset first).
    pub(super) fn encode_zone_select(&self, enc: &mut wgpu::CommandEncoder) {
        let z = self.zones.as_ref().expect("called with zones");
        self.gpu.queue.write_buffer(&z.ctl, 0, bytemuck::bytes_of(&[0u32; 2]));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_bind_group(1, &z.bind, &[]);
        self.dispatch(&mut pass, &self.k.zone_select, self.live(), WG);
    }

    /// The zones' count of selected particles, for a read-back beside the batch's state.
    pub(super) fn zone_count_region(&self) -> Option<(&wgpu::Buffer, u64, u64)> {
        self.zones.as_ref().map(|z| (&z.ctl, 0, 4))
    }

    /// Notes the count a batch's read-back brought (its selection is read next).
    pub(super) fn zone_count_read(&mut self, count: u32) {
        if let Some(z) = &mut self.zones {
            z.selected = Some(count);
        }
    }

    /// The particles the zones act on, in the arrays' order (whatever order the device found
    /// them in): the order the CPU's zone update visits its particles in, the cells of the
    /// step's start. Selected by the last batch (its count read with the batch's state), or now.
    fn zone_select(&mut self) -> Result<(Particles, Vec<u32>), GpuError> {
        let count = match self.zones.as_mut().and_then(|z| z.selected.take()) {
            Some(c) => c,
            None => {
                let mut enc = self.encoder();
                self.encode_zone_select(&mut enc);
                self.gpu.queue.submit([enc.finish()]);
                let z = self.zones.as_ref().expect("called with zones");
                bytemuck::pod_read_unaligned(&self.read(None, &[(&z.ctl, 0, 4)])?[0])
            }
        };
        let z = self.zones.as_ref().expect("called with zones");
        let size = std::mem::size_of::<ZoneRec>() as u64;
        let mut recs: Vec<ZoneRec> =
            bytemuck::pod_collect_to_vec(&self.read(None, &[(&z.rec, 0, count as u64 * size)])?[0]);
        recs.sort_by_key(|r| r.idx);
        let mut p = Particles::default();
        let mut index = Vec::with_capacity(recs.len());
        for r in &recs {
            let c = self.grid.coords(r.cell);
            let pos = self.grid.cell_origin(c) + Vec3::new(r.posc[0], r.posc[1], r.posc[2]).as_dvec3();
            let kind = if r.code & 0xff == Kind::Buffer as u32 {
                Kind::Buffer
            } else {
                Kind::Fluid
            };
            let v = r.velrho;
            p.push(r.id, kind, (r.code >> 8) as u16, pos, Vec3::new(v[0], v[1], v[2]), v[3]);
            index.push(r.idx);
        }
        Ok((p, index))
    }

    /// Writes `recs` into the device's arrays (no wait).
    fn zone_write(&self, recs: &[ZoneRec]) {
        if recs.is_empty() {
            return;
        }
        let z = self.zones.as_ref().expect("called with zones");
        let q = &self.gpu.queue;
        q.write_buffer(&z.rec, 0, bytemuck::cast_slice(recs));
        q.write_buffer(&z.ctl, 4, bytemuck::bytes_of(&(recs.len() as u32)));
        let mut enc = self.encoder();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_bind_group(1, &z.bind, &[]);
            self.dispatch(&mut pass, &self.k.zone_apply, recs.len() as u32, WG);
        }
        q.submit([enc.finish()]);
    }

    /// Local particle j as a record for device index `idx`.
    fn zone_record(&self, l: &Particles, j: usize, idx: u32, kind: u32) -> ZoneRec {
        let (posc, cell) = place(&self.grid, l.pos[j]);
        let v = l.vel[j];
        ZoneRec {
            posc,
            velrho: [v.x, v.y, v.z, l.rho[j]],
            cell,
            idx,
            id: l.idp[j],
            code: kind | ((l.mk[j] as u32) << 8),
        }
    }

    /// Before a step: the zones' velocity and density on their buffer particles.
    pub(super) fn zones_before_step(&mut self) -> Result<(), NumericalError> {
        if self.zones.is_none() {
            return Ok(());
        }
        let t0 = Instant::now();
        let local = match self.zones.as_mut().and_then(|z| z.local.take()) {
            Some(l) => l,
            // The first step: the state as the scene set it.
            None => {
                let (p, index) = self.zone_select().map_err(|e| self.device_error(e))?;
                sorted(&self.grid, p, index)
            }
        };
        let Local { mut p, index, sort } = local;
        let z = self.zones.as_mut().expect("checked above");
        z.set.impose(self.time, &mut p, &self.grid, &sort);
        let recs: Vec<ZoneRec> = (0..p.len())
            .filter(|&j| p.kind[j] == Kind::Buffer)
            .map(|j| self.zone_record(&p, j, index[j], Kind::Buffer as u32))
            .collect();
        self.zone_write(&recs);
        self.host = None;
        self.zones.as_mut().expect("checked above").time += t0.elapsed();
        Ok(())
    }

    /// After a step: buffer particles move, cross, are refilled and leave; fluid enters.
    pub(super) fn zones_after_step(&mut self) -> Result<(), NumericalError> {
        if self.zones.is_none() {
            return Ok(());
        }
        let t0 = Instant::now();
        let (mut p, index) = self.zone_select().map_err(|e| self.device_error(e))?;
        let before: Vec<Kind> = p.kind.clone();
        let z = self.zones.as_mut().expect("checked above");
        let changes = z.set.after_step(self.last_dt, &mut p);
        let n_dev = self.state.n;
        let n_new = n_dev as u64 + changes.appended as u64;
        if n_new > self.n_cap as u64 {
            self.grow(n_new).map_err(|e| self.device_error(e))?;
        }
        let mut removed = vec![false; before.len()];
        for &j in &changes.remove {
            removed[j] = true;
        }
        let mut recs = Vec::new();
        let mut kept_index = Vec::with_capacity(p.len());
        let mut keep = Vec::with_capacity(p.len());
        for j in 0..p.len() {
            if j >= before.len() {
                let idx = n_dev + (j - before.len()) as u32;
                recs.push(self.zone_record(&p, j, idx, Kind::Buffer as u32 | ZONE_NEW));
                kept_index.push(idx);
                keep.push(j);
            } else if removed[j] {
                recs.push(self.zone_record(&p, j, index[j], KIND_OUT));
            } else {
                if before[j] == Kind::Buffer || p.kind[j] != before[j] {
                    recs.push(self.zone_record(&p, j, index[j], p.kind[j] as u32));
                }
                kept_index.push(index[j]);
                keep.push(j);
            }
        }
        self.zone_write(&recs);
        if n_new > n_dev as u64 {
            self.gpu
                .queue
                .write_buffer(&self.b.state, 0, bytemuck::bytes_of(&(n_new as u32)));
            self.state.n = n_new as u32;
        }
        // The copy the next impose works on: without the removed particles, with the new ones.
        let mut kept = Particles::default();
        for &j in &keep {
            kept.push(p.idp[j], p.kind[j], p.mk[j], p.pos[j], p.vel[j], p.rho[j]);
        }
        let local = sorted(&self.grid, kept, kept_index);
        let z = self.zones.as_mut().expect("checked above");
        z.local = Some(local);
        z.time += t0.elapsed();
        self.host = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn the_host_copy_is_sorted_by_cell_with_its_indices() {
        let grid = CellGrid::covering(DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), 0.25, true);
        let mut p = Particles::default();
        for (k, x) in [0.9, 0.1, 0.6, 2.0].iter().enumerate() {
            p.push(k as u32, Kind::Fluid, 0, DVec3::new(*x, 0.0, 0.1), Vec3::ZERO, 1000.0);
        }
        let l = sorted(&grid, p, vec![10, 11, 12, 13]);
        // The particle at x = 2 is outside the grid and dropped.
        assert_eq!(l.index, vec![11, 12, 10]);
        assert_eq!(l.p.idp, vec![1, 2, 0]);
        assert_eq!(l.sort.len(), 3);
    }
}
