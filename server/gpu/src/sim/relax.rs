//! Relaxation zones (`<relaxationzones>`) on the GPU backend: `relax.wgsl` blends the fluid's
//! velocities toward each zone's target after the step, as the CPU backend's
//! `surfzone_engine::zones::relaxation::apply` does.
//!
//! The waves' targets are sums of terms u = B cosh K(z + d) cos θ, w = B sinh K(z + d) sin θ,
//! θ = K x − Ω τ_b − Φ (an Airy component: K = k, B = aω / sinh kd; a Stokes second harmonic:
//! K = 2k, Ω = 2ω, B = 3H²ωk / (16 sinh⁴ kd)), less the drift terms D cosh K(z + d). The host
//! writes each term's phase Φ at the start of every batch in f64, so the device's f32 clock τ_b
//! runs only over the batch and the phase keeps its precision over a long run. An irregular
//! zone of second order (its bound long waves) is refused.

use crate::context::GpuError;
use crate::layout::RelaxZone as DeviceZone;
use glam::DVec3;
use std::f64::consts::{PI, TAU};
use surfzone_engine::scene::Scene;
use surfzone_engine::zones::relaxation::{RelaxTarget, WaveSource};
use wgpu::util::DeviceExt;

/// One wave term on the host: K, Ω, B and its phase at the zone's start.
#[derive(Debug, Clone, Copy)]
struct Term {
    k: f64,
    omega: f64,
    b: f64,
    phase: f64,
}

/// The device's zones: their table (rewritten each batch with the batch's start), the terms and
/// speed tables, and the bind group of both.
pub(super) struct DeviceRelax {
    zones: Vec<DeviceZone>,
    /// Each zone's start (s), and every wave zone's terms in zone order.
    starts: Vec<f64>,
    waves: Vec<Term>,
    /// Everything in `rterm`: the wave terms (phases rewritten each batch), drift terms, speeds.
    terms: Vec<[f32; 4]>,
    table: wgpu::Buffer,
    rterm: wgpu::Buffer,
    pub bind: wgpu::BindGroup,
}

/// The wave and drift terms of a zone's waves.
fn wave_terms(sea: &WaveSource, drift: f64) -> Result<(Vec<Term>, Vec<[f32; 4]>), String> {
    let mut waves = Vec::new();
    let mut drifts = Vec::new();
    match sea {
        WaveSource::Regular { wave, order, phase } => {
            let (k, w, d, h) = (wave.k, wave.omega, wave.depth, wave.height);
            let phi = phase * PI;
            waves.push(Term {
                k,
                omega: w,
                b: 0.5 * h * w / (k * d).sinh(),
                phase: phi,
            });
            if *order >= 2 {
                waves.push(Term {
                    k: 2.0 * k,
                    omega: 2.0 * w,
                    b: 3.0 / 16.0 * h * h * w * k / (k * d).sinh().powi(4),
                    phase: 2.0 * phi,
                });
            }
            if drift != 0.0 {
                let a = 0.5 * h;
                let dd = drift * a * a * w * k / (2.0 * (k * d).sinh().powi(2));
                drifts.push([(2.0 * k) as f32, dd as f32, 0.0, 0.0]);
            }
        }
        WaveSource::Spectrum(sea) => {
            if !sea.bound.is_empty() {
                return Err(
                    "an irregular relaxation zone of waveorder 2 (its bound long waves) runs on the CPU \
                            backend only: use --backend cpu, or waveorder 1"
                        .into(),
                );
            }
            let d = sea.depth;
            for c in &sea.components {
                waves.push(Term {
                    k: c.k,
                    omega: c.omega,
                    b: c.amplitude * c.omega / (c.k * d).sinh(),
                    phase: c.phase,
                });
                if drift != 0.0 {
                    let dd = drift * c.amplitude * c.amplitude * c.omega * c.k / (2.0 * (c.k * d).sinh().powi(2));
                    drifts.push([(2.0 * c.k) as f32, dd as f32, 0.0, 0.0]);
                }
            }
        }
    }
    Ok((waves, drifts))
}

impl DeviceRelax {
    /// The scene's zones for the device (None without any).
    pub fn new(
        scene: &Scene,
        origin: DVec3,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
    ) -> Result<Option<DeviceRelax>, GpuError> {
        if scene.relaxation.is_empty() {
            return Ok(None);
        }
        let mut zones = Vec::new();
        let mut starts = Vec::new();
        let mut waves = Vec::new();
        // rterm: per zone, its wave terms (their phases written each batch) then its drift
        // terms, or its speed entries.
        let mut terms: Vec<[f32; 4]> = Vec::new();
        for z in &scene.relaxation {
            let mut g = DeviceZone {
                b: [1.0, 1.0, z.coefdt as f32, 0.0],
                c: [z.psi as f32, z.beta as f32, 0.0, 0.0],
                d: [z.duration as f32, 0.0, 0.0, 0.0],
                ..DeviceZone::default()
            };
            match &z.target {
                RelaxTarget::Waves {
                    center_x,
                    half_width,
                    swl,
                    depth,
                    coefdir,
                    drift,
                    ramp,
                    sea,
                } => {
                    let (w, dr) =
                        wave_terms(sea, *drift).map_err(|e| GpuError::Limit(format!("{}: {e}", scene.file)))?;
                    g.kind = 0;
                    g.a = [
                        (center_x - origin.x) as f32,
                        *half_width as f32,
                        (swl - origin.z) as f32,
                        *depth as f32,
                    ];
                    g.b[0] = coefdir.x as f32;
                    g.b[1] = coefdir.z as f32;
                    g.c[2] = *ramp as f32;
                    g.first = terms.len() as u32;
                    g.n_wave = w.len() as u32;
                    g.n_drift = dr.len() as u32;
                    terms.extend(std::iter::repeat_n([0.0; 4], w.len()));
                    terms.extend(dr);
                    waves.extend(w);
                }
                RelaxTarget::Uniform {
                    domain,
                    dir,
                    half_width,
                    center,
                    speed,
                } => {
                    g.kind = 1;
                    let c = (*center - origin).as_vec3();
                    g.e = [c.x, c.y, c.z, *half_width as f32];
                    let row = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
                    g.f = row(*dir);
                    // Rows of the inverse rotation: the columns of its transpose.
                    let m = glam::DMat3::from_quat(domain.rotation.inverse()).transpose();
                    g.r0 = row(m.x_axis);
                    g.r1 = row(m.y_axis);
                    g.r2 = row(m.z_axis);
                    g.pivot = row(domain.pivot - origin);
                    g.corner = row(domain.point - origin);
                    g.size = row(domain.size);
                    g.speed_first = terms.len() as u32;
                    g.n_speed = speed.len() as u32;
                    terms.extend(speed.iter().map(|&(t, v)| [t as f32, v as f32, 0.0, 0.0]));
                }
            }
            zones.push(g);
            starts.push(z.start);
        }
        if terms.is_empty() {
            terms.push([0.0; 4]);
        }
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let table = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("relaxation zones"),
            contents: bytemuck::cast_slice(&zones),
            usage,
        });
        let rterm = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("relaxation terms"),
            contents: bytemuck::cast_slice(&terms),
            usage,
        });
        let bind = super::bind_in_order(device, layout, "relaxation zones", [&table, &rterm]);
        Ok(Some(DeviceRelax {
            zones,
            starts,
            waves,
            terms,
            table,
            rterm,
            bind,
        }))
    }

    /// Writes the zones' clocks and the wave terms' phases for a batch starting at `time`.
    pub fn upload(&mut self, queue: &wgpu::Queue, time: f64) {
        let mut w = 0usize;
        for (g, &start) in self.zones.iter_mut().zip(&self.starts) {
            let tau0 = time - start;
            g.c[3] = tau0 as f32;
            if g.kind != 0 {
                continue;
            }
            for j in 0..g.n_wave as usize {
                let t = self.waves[w];
                w += 1;
                let phase = (t.phase + t.omega * tau0).rem_euclid(TAU);
                self.terms[g.first as usize + j] = [t.k as f32, t.omega as f32, t.b as f32, phase as f32];
            }
        }
        queue.write_buffer(&self.table, 0, bytemuck::cast_slice(&self.zones));
        queue.write_buffer(&self.rterm, 0, bytemuck::cast_slice(&self.terms));
    }
}
