//! The prescribed bodies of a CPU run: each moved to its place and velocity at a time (rigid
//! motions, flaps' turns, multi-layer pistons' layers), and AWAS fed the surface its gauge
//! measures.

use super::Simulation;
use crate::gauges::GaugeKind;
use crate::gauges::measure::Probe;
use crate::particles::Kind;

impl Simulation {
    /// Moves the prescribed bodies to their position and velocity at time t.
    pub(super) fn set_moving(&mut self, t: f64) {
        for body in &mut self.motions {
            let (delta, v) = body.move_to(t);
            let v = v.as_vec3();
            let turn = body.turn_to(t);
            let q = turn.map(|r| glam::DQuat::from_axis_angle(r.axis, r.dtheta));
            for i in 0..self.particles.len() {
                if self.particles.mk[i] != body.mk || self.particles.kind[i] != Kind::Moving {
                    continue;
                }
                match (turn, q) {
                    (Some(r), Some(q)) => {
                        // A flap: rigid rotation about its hinge axis, velocity ω × r.
                        let arm = q * (self.particles.pos[i] - r.point);
                        self.particles.pos[i] = r.point + arm;
                        if let Some(g) = self.ghost.get_mut(self.particles.idp[i] as usize) {
                            *g = (q * g.as_dvec3()).as_vec3();
                        }
                        self.particles.vel[i] = (r.axis.cross(arm) * r.omega).as_vec3();
                    }
                    _ => {
                        self.particles.pos[i] += delta;
                        self.particles.vel[i] = v;
                    }
                }
            }
        }
        let p = &mut self.particles;
        for piston in &self.ml_pistons {
            piston.place(t, &p.idp, &p.mk, &mut p.pos, &mut p.vel);
        }
    }

    /// Feeds each absorbing wavemaker the surface its gauge measures now, and places the
    /// bodies again where a correction changed.
    pub(super) fn update_awas(&mut self) {
        let probe = Probe {
            particles: &self.particles,
            grid: &self.grid,
            sort: &self.sort,
            h: self.consts.h,
            mass_fluid: self.consts.mass_fluid,
            three_d: self.consts.three_d,
            domain_min_z: self.domain.0.z,
        };
        let t = self.time;
        let first = self.steps == 0;
        let mut changed = false;
        for body in self.motions.iter_mut().filter(|b| b.awas.is_some()) {
            // No measurement before the first step (the GPU backend has no sorted state then;
            // both calibrate after it).
            let z = match body.awas_gauge(t).filter(|_| !first) {
                Some(GaugeKind::Swl {
                    point0,
                    point2,
                    point_dp,
                    mass_limit,
                }) => Some(probe.swl(point0, point2, point_dp, mass_limit).z),
                _ => None,
            };
            changed |= body.awas_update(t, z);
        }
        if changed {
            self.set_moving(t);
        }
    }
}
