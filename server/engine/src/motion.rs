//! Prescribed motion of boundary bodies (DualSPHysics's `motion` section): chains of movements,
//! each lasting `duration` and handing over to `next`, evaluated exactly in time.
//!
//! Rectilinear sinusoids follow DualSPHysics: over a movement that began at t0,
//! x(t) = x(t0) + A (sin(2πf(t − t0) + φ) − sin φ), per axis.

use crate::wavemakers::awas::Awas;
use crate::wavemakers::stroke::{FlapMotion, PaddleMotion};
use glam::DVec3;

/// One movement of a chain.
#[derive(Debug, Clone, PartialEq)]
pub enum Movement {
    /// `wait` and `mvnull`: no motion.
    Rest,
    /// `mvrect`: constant velocity.
    Velocity(DVec3),
    /// `mvrectace`: constant acceleration; `velini` or, if `None`, the velocity reached before.
    Acceleration { ace: DVec3, velini: Option<DVec3> },
    /// `mvrectsinu`: freq in Hz, ampl in m, phase in rad (`None`: carried over from before).
    Sinusoid {
        freq: DVec3,
        ampl: DVec3,
        phase: Option<DVec3>,
    },
    /// A wavemaker's piston stroke (`<special><wavepaddles><piston>`).
    Paddle(PaddleMotion),
}

/// A movement as written in the scene: id, duration (`None`: endless), next id (0: none).
#[derive(Debug, Clone, PartialEq)]
pub struct MovementDef {
    pub id: i64,
    pub duration: Option<f64>,
    pub next: i64,
    pub movement: Movement,
}

/// A `begin`: the chain starts with movement `mov` at `start` and is cut at `finish`.
#[derive(Debug, Clone, PartialEq)]
pub struct Begin {
    pub mov: i64,
    pub start: f64,
    pub finish: Option<f64>,
}

/// The motion of one boundary body (`objreal ref=mkbound`).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMotion {
    pub mkbound: u16,
    pub begins: Vec<Begin>,
    pub movements: Vec<MovementDef>,
}

/// A movement laid out in time, with everything needed to evaluate it at any instant.
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    t0: f64,
    t1: f64,
    /// Velocity at t0 (for constant acceleration).
    vel0: DVec3,
    kind: SegmentKind,
}

#[derive(Debug, Clone, PartialEq)]
enum SegmentKind {
    Rest,
    Velocity(DVec3),
    Acceleration(DVec3),
    Sinusoid { omega: DVec3, ampl: DVec3, phase: DVec3 },
    Paddle(PaddleMotion),
}

impl Segment {
    /// Displacement since t0 and velocity at time t (t0 ≤ t ≤ t1).
    fn eval(&self, t: f64) -> (DVec3, DVec3) {
        let tau = t - self.t0;
        match &self.kind {
            SegmentKind::Rest => (DVec3::ZERO, DVec3::ZERO),
            SegmentKind::Velocity(v) => (*v * tau, *v),
            SegmentKind::Acceleration(a) => (self.vel0 * tau + *a * (0.5 * tau * tau), self.vel0 + *a * tau),
            SegmentKind::Sinusoid { omega, ampl, phase } => {
                let arg = *omega * tau + *phase;
                let s = DVec3::new(
                    arg.x.sin() - phase.x.sin(),
                    arg.y.sin() - phase.y.sin(),
                    arg.z.sin() - phase.z.sin(),
                );
                let c = DVec3::new(arg.x.cos(), arg.y.cos(), arg.z.cos());
                (*ampl * s, *ampl * *omega * c)
            }
            SegmentKind::Paddle(p) => p.eval(tau),
        }
    }
}

/// A body's motion evaluated in time: displacement from the initial position and velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionTimeline {
    pub mkbound: u16,
    segments: Vec<Segment>,
}

impl MotionTimeline {
    /// Lays the chains out up to `t_end` (a chain that loops is unrolled until then).
    pub fn build(body: &BodyMotion, t_end: f64, two_d: bool) -> Result<MotionTimeline, String> {
        let mut segments = Vec::new();
        for b in &body.begins {
            let mut id = b.mov;
            let mut t = b.start;
            let limit = b.finish.unwrap_or(f64::INFINITY).min(t_end.max(b.start));
            let mut vel = DVec3::ZERO;
            let mut phase_prev = DVec3::ZERO;
            let mut guard = 0usize;
            while id != 0 && t < limit {
                guard += 1;
                if guard > 1_000_000 {
                    return Err(format!(
                        "motion of mkbound {}: the chain of movements never ends before t = {t_end}",
                        body.mkbound
                    ));
                }
                let m = body
                    .movements
                    .iter()
                    .find(|m| m.id == id)
                    .ok_or_else(|| format!("motion of mkbound {}: no movement with id {id}", body.mkbound))?;
                let t1 = m.duration.map(|d| t + d).unwrap_or(f64::INFINITY).min(limit);
                let kind = match &m.movement {
                    Movement::Rest => SegmentKind::Rest,
                    Movement::Velocity(v) => SegmentKind::Velocity(*v),
                    Movement::Acceleration { ace, velini } => {
                        if let Some(v) = velini {
                            vel = *v;
                        }
                        SegmentKind::Acceleration(*ace)
                    }
                    Movement::Sinusoid { freq, ampl, phase } => {
                        let ph = phase.unwrap_or(phase_prev);
                        let omega = *freq * std::f64::consts::TAU;
                        phase_prev = omega * (t1 - t) + ph;
                        SegmentKind::Sinusoid {
                            omega,
                            ampl: *ampl,
                            phase: ph,
                        }
                    }
                    Movement::Paddle(p) => {
                        let mut p = p.clone();
                        if two_d {
                            p.dir.y = 0.0;
                        }
                        SegmentKind::Paddle(p)
                    }
                };
                let mut seg = Segment {
                    t0: t,
                    t1,
                    vel0: vel,
                    kind,
                };
                if two_d {
                    seg.vel0.y = 0.0;
                    match &mut seg.kind {
                        SegmentKind::Velocity(v) | SegmentKind::Acceleration(v) => v.y = 0.0,
                        SegmentKind::Sinusoid { ampl, .. } => ampl.y = 0.0,
                        SegmentKind::Rest | SegmentKind::Paddle(_) => {}
                    }
                }
                if t1.is_finite() {
                    vel = seg.eval(t1).1;
                }
                segments.push(seg);
                t = t1;
                id = m.next;
            }
        }
        segments.sort_by(|a, b| a.t0.total_cmp(&b.t0));
        Ok(MotionTimeline {
            mkbound: body.mkbound,
            segments,
        })
    }

    /// Displacement from the initial position at time t.
    pub fn displacement(&self, t: f64) -> DVec3 {
        self.segments
            .iter()
            .filter(|s| s.t0 < t)
            .map(|s| s.eval(t.min(s.t1)).0)
            .sum()
    }

    /// Velocity at time t.
    pub fn velocity(&self, t: f64) -> DVec3 {
        self.segments
            .iter()
            .filter(|s| s.t0 <= t && t < s.t1)
            .map(|s| s.eval(t).1)
            .sum()
    }
}

/// A prescribed body during a run: its timeline, the mk of its particles, the displacement
/// already applied to them, and the active absorption correcting a wavemaker's motion.
#[derive(Debug, Clone)]
pub struct BodyTrack {
    pub timeline: MotionTimeline,
    pub mk: u16,
    applied: DVec3,
    pub awas: Option<Awas>,
    /// A flap's rotation, and the angle already applied to its particles.
    pub flap: Option<FlapMotion>,
    applied_angle: f64,
}

/// A rotation of a body's particles: by `dtheta` about the axis through `point` along unit
/// `axis`, after which they turn at `omega` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    pub point: DVec3,
    pub axis: DVec3,
    pub dtheta: f64,
    pub omega: f64,
}

impl BodyTrack {
    /// A body with nothing applied yet.
    pub fn new(timeline: MotionTimeline, mk: u16, awas: Option<Awas>, flap: Option<FlapMotion>) -> BodyTrack {
        BodyTrack {
            timeline,
            mk,
            applied: DVec3::ZERO,
            awas,
            flap,
            applied_angle: 0.0,
        }
    }

    /// The displacement applied to its particles so far.
    pub fn applied(&self) -> DVec3 {
        self.applied
    }

    /// The absorption's correction of the stroke and its rate at time t (0 without AWAS).
    fn correction(&self, t: f64) -> (f64, f64) {
        self.awas.as_ref().map_or((0.0, 0.0), |a| a.correction(t))
    }

    /// Displacement from the initial position at time t, with the absorption's correction (a
    /// flap's correction turns it instead).
    pub fn displacement_at(&self, t: f64) -> DVec3 {
        let c = if self.flap.is_some() { 0.0 } else { self.correction(t).0 };
        self.timeline.displacement(t) + DVec3::X * c
    }

    /// Velocity at time t, with the absorption's correction (translation only).
    pub fn velocity_at(&self, t: f64) -> DVec3 {
        let c = if self.flap.is_some() { 0.0 } else { self.correction(t).1 };
        self.timeline.velocity(t) + DVec3::X * c
    }

    /// The stroke at the still water level and its rate at time t: a flap's, with the
    /// absorption's correction; a piston's, its displacement along x.
    pub fn stroke_at(&self, t: f64) -> (f64, f64) {
        match &self.flap {
            Some(f) => {
                let (x, v) = f.stroke_at(t);
                let (cx, cv) = self.correction(t);
                (x + cx, v + cv)
            }
            None => (self.displacement_at(t).x, self.velocity_at(t).x),
        }
    }

    /// A flap's angle and angular velocity at time t (None for other bodies).
    pub fn angle_at(&self, t: f64) -> Option<(f64, f64)> {
        let f = self.flap.as_ref()?;
        let (x, v) = self.stroke_at(t);
        Some(f.angle(x, v))
    }

    /// The angle already applied to a flap's particles.
    pub fn applied_angle(&self) -> f64 {
        self.applied_angle
    }

    /// Turns a flap to time t: the rotation its particles must still make (None for other
    /// bodies).
    pub fn turn_to(&mut self, t: f64) -> Option<Turn> {
        let (theta, omega) = self.angle_at(t)?;
        let f = self.flap.as_ref()?;
        let dtheta = theta - self.applied_angle;
        self.applied_angle = theta;
        Some(Turn {
            point: f.point,
            axis: f.axis,
            dtheta,
            omega,
        })
    }

    /// Moves the body to time t: the displacement its particles must still make, and their
    /// velocity at t.
    pub fn move_to(&mut self, t: f64) -> (DVec3, DVec3) {
        let d = self.displacement_at(t);
        let delta = d - self.applied;
        self.applied = d;
        (delta, self.velocity_at(t))
    }

    /// The absorption's gauge, if the body has one and its update at time t needs a
    /// measurement.
    pub fn awas_gauge(&self, t: f64) -> Option<crate::gauges::GaugeKind> {
        let a = self.awas.as_ref()?;
        a.needs_measurement(t).then(|| a.gauge(self.stroke_at(t).0))
    }

    /// Feeds the absorption the surface its gauge measured at time t (None where
    /// [`BodyTrack::awas_gauge`] asked for none); true where its correction changed, so that the
    /// body must be placed again.
    pub fn awas_update(&mut self, t: f64, z_measured: Option<f64>) -> bool {
        let u = match &self.flap {
            Some(f) => f.stroke_at(t).1,
            None => self.timeline.velocity(t).x,
        };
        let disp = self.stroke_at(t).0;
        self.awas.as_mut().is_some_and(|a| a.update(t, z_measured, u, disp))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(movements: Vec<MovementDef>) -> BodyMotion {
        BodyMotion {
            mkbound: 1,
            begins: vec![Begin {
                mov: 1,
                start: 0.5,
                finish: None,
            }],
            movements,
        }
    }

    #[test]
    fn rectilinear_then_wait_then_sinusoid() {
        let b = body(vec![
            MovementDef {
                id: 1,
                duration: Some(1.0),
                next: 2,
                movement: Movement::Velocity(DVec3::new(2.0, 0.0, 0.0)),
            },
            MovementDef {
                id: 2,
                duration: Some(0.5),
                next: 3,
                movement: Movement::Rest,
            },
            MovementDef {
                id: 3,
                duration: None,
                next: 0,
                movement: Movement::Sinusoid {
                    freq: DVec3::new(0.5, 0.0, 0.0),
                    ampl: DVec3::new(0.1, 0.0, 0.0),
                    phase: Some(DVec3::ZERO),
                },
            },
        ]);
        let tl = MotionTimeline::build(&b, 10.0, true).unwrap();
        assert_eq!(tl.displacement(0.4), DVec3::ZERO);
        assert!((tl.displacement(1.0).x - 1.0).abs() < 1e-12);
        assert!((tl.displacement(1.8).x - 2.0).abs() < 1e-12);
        assert_eq!(tl.velocity(1.8), DVec3::ZERO);
        // Half a period into the sinusoid (T = 2 s): sin(π/2) = 1 at t = 2.0 + 0.5.
        assert!((tl.displacement(2.5).x - 2.1).abs() < 1e-12);
        assert!((tl.velocity(2.0).x - 0.1 * std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn acceleration_keeps_velocity_reached() {
        let b = body(vec![
            MovementDef {
                id: 1,
                duration: Some(1.0),
                next: 2,
                movement: Movement::Acceleration {
                    ace: DVec3::new(1.0, 0.0, 0.0),
                    velini: Some(DVec3::ZERO),
                },
            },
            MovementDef {
                id: 2,
                duration: Some(1.0),
                next: 0,
                movement: Movement::Acceleration {
                    ace: DVec3::ZERO,
                    velini: None,
                },
            },
        ]);
        let tl = MotionTimeline::build(&b, 10.0, false).unwrap();
        assert!((tl.displacement(1.5).x - 0.5).abs() < 1e-12);
        assert!((tl.displacement(2.5).x - 1.5).abs() < 1e-12);
        assert!((tl.velocity(2.0).x - 1.0).abs() < 1e-12);
        assert!((tl.displacement(5.0).x - 1.5).abs() < 1e-12);
    }
}
