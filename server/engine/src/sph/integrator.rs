//! Time integration of the particle state: Symplectic (Leimkuhler et al. 1996, as in
//! DualSPHysics) and Verlet with a periodic Euler step (Monaghan 1994).
//!
//! Fluid: density, velocity and position; boundaries: density only (DBC), clamped at ρ0 so
//! that walls never suck fluid in, as DualSPHysics does; open-boundary buffer particles:
//! nothing (their zone moves them and sets their state). Positions are f64 on the host.

use crate::particles::{Kind, Particles};
use glam::{DVec3, Vec3};

/// Time integration scheme (`StepAlgorithm`).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepAlgorithm {
    /// Verlet with an Euler step every `VerletSteps` steps (DualSPHysics 1).
    Verlet,
    /// Symplectic position-Verlet predictor–corrector (DualSPHysics 2).
    Symplectic,
}

fn ace_of(d: &[f32; 4]) -> Vec3 {
    Vec3::new(d[0], d[1], d[2])
}

/// Symplectic predictor: ρ, v, r advance by dt/2 from the saved state.
pub fn symplectic_predictor(p: &mut Particles, pre: &SavedState, deriv: &[[f32; 4]], dt: f64, rho0: f32) {
    let half = 0.5 * dt;
    let halff = half as f32;
    for i in 0..p.len() {
        let d = &deriv[i];
        let rho = pre.rho[i] + halff * d[3];
        if p.kind[i] == Kind::Buffer {
            continue;
        }
        if p.kind[i].is_fluid() {
            p.rho[i] = rho;
            p.vel[i] = pre.vel[i] + halff * ace_of(d);
            p.pos[i] = pre.pos[i] + pre.vel[i].as_dvec3() * half;
        } else {
            p.rho[i] = rho.max(rho0);
        }
    }
}

/// The no-penetration correction (`sph::mdbc::no_penetration`), as DualSPHysics applies it:
/// along each axis with a change s, the new velocity is `base + s` in place of the integrated
/// one and that axis's displacement is the new velocity times dt.
#[inline]
fn no_penetration(s: &[f32; 4], base: Vec3, v: &mut Vec3, dpos: &mut DVec3, dt: f64) {
    if s[3] == 0.0 {
        return;
    }
    for a in 0..3 {
        if s[a] != 0.0 {
            v[a] = base[a] + s[a];
            dpos[a] = v[a] as f64 * dt;
        }
    }
}

/// Symplectic corrector: v^{n+1} = v^n + dt a^{n+½}; r^{n+1} = r^n + dt (v^n + v^{n+1})/2;
/// ρ^{n+1} = ρ^n (2 − ε)/(2 + ε), ε = −(dρ/dt)^{n+½}/ρ^{n+½} · dt. `nopen`: the no-penetration
/// changes, applied from v^n.
pub fn symplectic_corrector(
    p: &mut Particles,
    pre: &SavedState,
    deriv: &[[f32; 4]],
    nopen: Option<&[[f32; 4]]>,
    dt: f64,
    rho0: f32,
) {
    let dtf = dt as f32;
    for i in 0..p.len() {
        let d = &deriv[i];
        let eps = -(d[3] / p.rho[i]) * dtf;
        let rho = pre.rho[i] * (2.0 - eps) / (2.0 + eps);
        if p.kind[i] == Kind::Buffer {
            continue;
        }
        if p.kind[i].is_fluid() {
            p.rho[i] = rho;
            let mut v = pre.vel[i] + dtf * ace_of(d);
            let mut dpos = (pre.vel[i].as_dvec3() + v.as_dvec3()) * (0.5 * dt);
            if let Some(s) = nopen {
                no_penetration(&s[i], pre.vel[i], &mut v, &mut dpos, dt);
            }
            p.pos[i] = pre.pos[i] + dpos;
            p.vel[i] = v;
        } else {
            p.rho[i] = rho.max(rho0);
        }
    }
}

/// One Verlet step. `prev` holds v^{n−1}, ρ^{n−1} and becomes v^n, ρ^n.
/// Regular: v^{n+1} = v^{n−1} + 2dt a^n, ρ likewise; Euler (every VerletSteps):
/// v^{n+1} = v^n + dt a^n. Both: r^{n+1} = r^n + dt v^n + dt²/2 a^n. `nopen`: the
/// no-penetration changes, applied from v^n.
pub fn verlet(
    p: &mut Particles,
    prev: &mut SavedState,
    deriv: &[[f32; 4]],
    nopen: Option<&[[f32; 4]]>,
    dt: f64,
    euler: bool,
    rho0: f32,
) {
    let dtf = dt as f32;
    for i in 0..p.len() {
        let d = &deriv[i];
        let a = ace_of(d);
        let (rho_new, mut v_new) = if euler {
            (p.rho[i] + dtf * d[3], p.vel[i] + dtf * a)
        } else {
            (prev.rho[i] + 2.0 * dtf * d[3], prev.vel[i] + 2.0 * dtf * a)
        };
        prev.rho[i] = p.rho[i];
        if p.kind[i] == Kind::Buffer {
            prev.vel[i] = p.vel[i];
            continue;
        }
        if p.kind[i].is_fluid() {
            let mut dpos = p.vel[i].as_dvec3() * dt + a.as_dvec3() * (0.5 * dt * dt);
            if let Some(s) = nopen {
                no_penetration(&s[i], p.vel[i], &mut v_new, &mut dpos, dt);
            }
            p.pos[i] += dpos;
            prev.vel[i] = p.vel[i];
            p.vel[i] = v_new;
            p.rho[i] = rho_new;
        } else {
            p.rho[i] = rho_new.max(rho0);
        }
    }
}

/// A copy of the fields an integrator needs from an earlier time level.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct SavedState {
    pub pos: Vec<DVec3>,
    pub vel: Vec<Vec3>,
    pub rho: Vec<f32>,
}

impl SavedState {
    pub fn of(p: &Particles) -> Self {
        SavedState {
            pos: p.pos.clone(),
            vel: p.vel.clone(),
            rho: p.rho.clone(),
        }
    }

    pub fn copy_from(&mut self, p: &Particles) {
        self.pos.clone_from(&p.pos);
        self.vel.clone_from(&p.vel);
        self.rho.clone_from(&p.rho);
    }

    /// Appends the state of particles `from..` of `p` (particles a zone created).
    pub fn extend_from(&mut self, p: &Particles, from: usize) {
        self.pos.extend_from_slice(&p.pos[from..]);
        self.vel.extend_from_slice(&p.vel[from..]);
        self.rho.extend_from_slice(&p.rho[from..]);
    }

    pub fn permute(&mut self, order: &[u32]) {
        self.pos = order.iter().map(|&i| self.pos[i as usize]).collect();
        self.vel = order.iter().map(|&i| self.vel[i as usize]).collect();
        self.rho = order.iter().map(|&i| self.rho[i as usize]).collect();
    }
}
