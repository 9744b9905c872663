//! Prescribed motion of boundary bodies (DualSPHysics's `motion` section): chains of movements,
//! each lasting `duration` and handing over to `next`, evaluated exactly in time.
//!
//! Rectilinear sinusoids follow DualSPHysics: over a movement that began at t0,
//! x(t) = x(t0) + A (sin(2πf(t − t0) + φ) − sin φ), per axis; rotational ones (`mvrotsinu`)
//! the same in the angle. Rotations (`mvrot`, `mvrotace`, `mvrotsinu`, `mvrotfile`) turn the
//! body about the axis through `axisp1` and `axisp2` by a positive angle clockwise seen from
//! `axisp2` (right-handed about axisp1 − axisp2), as DualSPHysics 4.2 turns it (measured: 90°/s
//! about (0,−1,0)→(0,1,0) takes (0.5, 0, 0) to (0.3535, 0, 0.3536) in 0.5 s); a body turns
//! about one axis and does not also translate. Motions from files (`mvfile`, `mvrectfile`, `mvpredef`,
//! `mvrotfile`) interpolate their rows linearly, in time since the movement began, and move
//! the body by each row's offset from the first row.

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
    /// `mvfile`: positions from a file at times since the movement began.
    Path { times: Vec<f64>, pos: Vec<DVec3> },
    /// A turn about the axis through `p1` and `p2` (right-handed about p1 − p2, DualSPHysics's sense).
    Rotation { p1: DVec3, p2: DVec3, turn: Turn1 },
}

/// How a rotational movement turns; angles in radians.
#[derive(Debug, Clone, PartialEq)]
pub enum Turn1 {
    /// `mvrot`: constant angular velocity.
    Velocity(f64),
    /// `mvrotace`: constant angular acceleration from `velini` (or the rate reached before).
    Acceleration { ace: f64, velini: Option<f64> },
    /// `mvrotsinu`: freq in Hz, amplitude and phase (None: carried over) in radians.
    Sinusoid { freq: f64, ampl: f64, phase: Option<f64> },
    /// `mvrotfile`: angles at times since the movement began.
    Series { times: Vec<f64>, angles: Vec<f64> },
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
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
struct Segment {
    t0: f64,
    t1: f64,
    /// Velocity at t0 (for constant acceleration).
    vel0: DVec3,
    /// Angular velocity at t0 (for constant angular acceleration).
    omega0: f64,
    kind: SegmentKind,
}

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
enum SegmentKind {
    Rest,
    Velocity(DVec3),
    Acceleration(DVec3),
    Sinusoid {
        omega: DVec3,
        ampl: DVec3,
        phase: DVec3,
    },
    Paddle(PaddleMotion),
    Path {
        times: Vec<f64>,
        pos: Vec<DVec3>,
    },
    /// A turn (its axis is the timeline's).
    Turn(TurnKind),
}

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
enum TurnKind {
    Velocity(f64),
    Acceleration(f64),
    Sinusoid { omega: f64, ampl: f64, phase: f64 },
    Series { times: Vec<f64>, angles: Vec<f64> },
}

/// Linear interpolation in a series at `tau` (held at its ends): value and rate.
fn interpolate<T>(times: &[f64], values: &[T], tau: f64) -> (T, T)
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let n = times.len();
    let zero = values[0] * 0.0;
    if tau <= times[0] {
        return (values[0], zero);
    }
    if tau >= times[n - 1] {
        return (values[n - 1], zero);
    }
    let k = times.partition_point(|&t| t <= tau).clamp(1, n - 1);
    let (t0, t1) = (times[k - 1], times[k]);
    let rate = (values[k] - values[k - 1]) * (1.0 / (t1 - t0));
    (values[k - 1] + rate * (tau - t0), rate)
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
            SegmentKind::Path { times, pos } => {
                let (p, v) = interpolate(times, pos, tau);
                (p - pos[0], v)
            }
            SegmentKind::Turn(_) => (DVec3::ZERO, DVec3::ZERO),
        }
    }

    /// Angle turned since t0 and angular velocity at time t (0 for a translation).
    fn eval_turn(&self, t: f64) -> (f64, f64) {
        let tau = t - self.t0;
        match &self.kind {
            SegmentKind::Turn(k) => match k {
                TurnKind::Velocity(w) => (w * tau, *w),
                TurnKind::Acceleration(a) => (self.omega0 * tau + 0.5 * a * tau * tau, self.omega0 + a * tau),
                TurnKind::Sinusoid { omega, ampl, phase } => (
                    ampl * ((omega * tau + phase).sin() - phase.sin()),
                    ampl * omega * (omega * tau + phase).cos(),
                ),
                TurnKind::Series { times, angles } => {
                    let (a, w) = interpolate(times, angles, tau);
                    (a - angles[0], w)
                }
            },
            _ => (0.0, 0.0),
        }
    }
}

/// A body's motion evaluated in time: displacement from the initial position and velocity.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct MotionTimeline {
    pub mkbound: u16,
    segments: Vec<Segment>,
    /// The axis the body turns about (a point on it, its unit direction), if it turns.
    pub axis: Option<(DVec3, DVec3)>,
}

impl MotionTimeline {
    /// Lays the chains out up to `t_end` (a chain that loops is unrolled until then).
    pub fn build(body: &BodyMotion, t_end: f64, two_d: bool) -> Result<MotionTimeline, String> {
        let mut segments = Vec::new();
        let mut axis: Option<(DVec3, DVec3)> = None;
        for b in &body.begins {
            let mut id = b.mov;
            let mut t = b.start;
            // An endless movement runs on past t_end (up to `finish`), and a looping chain is
            // unrolled one movement past it, so that the step that overshoots the end moves the
            // body as a longer run's would: a run's last instant does not depend on its TimeMax.
            let cut = b.finish.unwrap_or(f64::INFINITY);
            let end = t_end.max(b.start);
            let mut vel = DVec3::ZERO;
            let mut omega_now = 0.0;
            let mut phase_prev = DVec3::ZERO;
            let mut turn_phase_prev = 0.0;
            let mut guard = 0usize;
            let mut past_end = 0;
            while id != 0 && t < cut {
                if t >= end {
                    past_end += 1;
                    if past_end > 1 {
                        break;
                    }
                }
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
                let t1 = m.duration.map(|d| t + d).unwrap_or(f64::INFINITY).min(cut);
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
                    Movement::Path { times, pos } => SegmentKind::Path {
                        times: times.clone(),
                        pos: pos.clone(),
                    },
                    Movement::Rotation { p1, p2, turn } => {
                        let dir = (*p1 - *p2).normalize_or_zero();
                        if dir == DVec3::ZERO {
                            return Err(format!(
                                "motion of mkbound {}: movement {id} turns about an axis of zero length",
                                body.mkbound
                            ));
                        }
                        if two_d && (dir.x.abs() > 1e-9 || dir.z.abs() > 1e-9) {
                            return Err(format!(
                                "motion of mkbound {}: movement {id} turns about an axis not along y, out of a 2D case's plane",
                                body.mkbound
                            ));
                        }
                        match axis {
                            None => axis = Some((*p1, dir)),
                            Some((q, d)) => {
                                let off = (*p1 - q) - d * (*p1 - q).dot(d);
                                if (dir - d).length() > 1e-9 || off.length() > 1e-9 {
                                    return Err(format!(
                                        "motion of mkbound {}: turns about two different axes; surfzone implements one axis a body",
                                        body.mkbound
                                    ));
                                }
                            }
                        }
                        SegmentKind::Turn(match turn {
                            Turn1::Velocity(w) => TurnKind::Velocity(*w),
                            Turn1::Acceleration { ace, velini } => {
                                if let Some(w) = velini {
                                    omega_now = *w;
                                }
                                TurnKind::Acceleration(*ace)
                            }
                            Turn1::Sinusoid { freq, ampl, phase } => {
                                let ph = phase.unwrap_or(turn_phase_prev);
                                let omega = freq * std::f64::consts::TAU;
                                turn_phase_prev = omega * (t1 - t) + ph;
                                TurnKind::Sinusoid {
                                    omega,
                                    ampl: *ampl,
                                    phase: ph,
                                }
                            }
                            Turn1::Series { times, angles } => TurnKind::Series {
                                times: times.clone(),
                                angles: angles.clone(),
                            },
                        })
                    }
                };
                let mut seg = Segment {
                    t0: t,
                    t1,
                    vel0: vel,
                    omega0: omega_now,
                    kind,
                };
                if two_d {
                    seg.vel0.y = 0.0;
                    match &mut seg.kind {
                        SegmentKind::Velocity(v) | SegmentKind::Acceleration(v) => v.y = 0.0,
                        SegmentKind::Sinusoid { ampl, .. } => ampl.y = 0.0,
                        SegmentKind::Path { pos, .. } => pos.iter_mut().for_each(|p| p.y = 0.0),
                        SegmentKind::Rest | SegmentKind::Paddle(_) | SegmentKind::Turn(_) => {}
                    }
                }
                if t1.is_finite() {
                    vel = seg.eval(t1).1;
                    omega_now = seg.eval_turn(t1).1;
                }
                segments.push(seg);
                t = t1;
                id = m.next;
            }
        }
        segments.sort_by(|a, b| a.t0.total_cmp(&b.t0));
        let translates = segments
            .iter()
            .any(|s| !matches!(s.kind, SegmentKind::Rest | SegmentKind::Turn(_)));
        if axis.is_some() && translates {
            return Err(format!(
                "motion of mkbound {}: the body both turns and translates, which surfzone does not implement yet",
                body.mkbound
            ));
        }
        Ok(MotionTimeline {
            mkbound: body.mkbound,
            segments,
            axis,
        })
    }

    /// Angle turned about [`MotionTimeline::axis`] at time t.
    pub fn angle(&self, t: f64) -> f64 {
        self.segments
            .iter()
            .filter(|s| s.t0 < t)
            .map(|s| s.eval_turn(t.min(s.t1)).0)
            .sum()
    }

    /// Angular velocity about [`MotionTimeline::axis`] at time t.
    pub fn angular_velocity(&self, t: f64) -> f64 {
        self.segments
            .iter()
            .filter(|s| s.t0 <= t && t < s.t1)
            .map(|s| s.eval_turn(t).1)
            .sum()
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
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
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

    /// A turning body's angle and angular velocity at time t (None for others): a flap's, from
    /// its stroke; a rotational motion's, from its timeline.
    pub fn angle_at(&self, t: f64) -> Option<(f64, f64)> {
        match &self.flap {
            Some(f) => {
                let (x, v) = self.stroke_at(t);
                Some(f.angle(x, v))
            }
            None => self
                .timeline
                .axis
                .map(|_| (self.timeline.angle(t), self.timeline.angular_velocity(t))),
        }
    }

    /// The axis a turning body turns about: a point on it and its unit direction.
    pub fn rotation_axis(&self) -> Option<(DVec3, DVec3)> {
        match &self.flap {
            Some(f) => Some((f.point, f.axis)),
            None => self.timeline.axis,
        }
    }

    /// The angle already applied to a flap's particles.
    pub fn applied_angle(&self) -> f64 {
        self.applied_angle
    }

    /// Turns a turning body to time t: the rotation its particles must still make (None for other
    /// bodies).
    pub fn turn_to(&mut self, t: f64) -> Option<Turn> {
        let (theta, omega) = self.angle_at(t)?;
        let (point, axis) = self.rotation_axis()?;
        let dtheta = theta - self.applied_angle;
        self.applied_angle = theta;
        Some(Turn {
            point,
            axis,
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

    fn turning(movements: Vec<MovementDef>) -> MotionTimeline {
        MotionTimeline::build(&body(movements), 20.0, false).unwrap()
    }

    fn rot(id: i64, duration: Option<f64>, next: i64, turn: Turn1) -> MovementDef {
        MovementDef {
            id,
            duration,
            next,
            movement: Movement::Rotation {
                p1: DVec3::new(1.0, -1.0, 2.0),
                p2: DVec3::new(1.0, 1.0, 2.0),
                turn,
            },
        }
    }

    #[test]
    fn rotations_accumulate_and_keep_their_rate() {
        // 0.5 s at rest, then 1 s at 1 rad/s, then accelerating at 2 rad/s² from the rate reached.
        let tl = turning(vec![
            rot(1, Some(1.0), 2, Turn1::Velocity(1.0)),
            rot(2, None, 0, Turn1::Acceleration { ace: 2.0, velini: None }),
        ]);
        let (p, a) = tl.axis.unwrap();
        assert_eq!((p, a), (DVec3::new(1.0, -1.0, 2.0), DVec3::NEG_Y));
        assert_eq!(tl.angle(0.5), 0.0);
        assert!((tl.angle(1.0) - 0.5).abs() < 1e-15);
        assert!((tl.angle(2.0) - (1.0 + 0.5 + 0.25)).abs() < 1e-15);
        assert!((tl.angular_velocity(2.0) - 2.0).abs() < 1e-15);
        assert_eq!(tl.displacement(3.0), DVec3::ZERO);
    }

    #[test]
    fn rotational_sinusoid_and_series() {
        let tl = turning(vec![rot(
            1,
            None,
            0,
            Turn1::Sinusoid {
                freq: 0.5,
                ampl: 0.2,
                phase: Some(0.0),
            },
        )]);
        // T = 2 s: a quarter period after the start (0.5 s) the angle peaks.
        assert!((tl.angle(1.0) - 0.2).abs() < 1e-15);
        assert!((tl.angular_velocity(0.5) - 0.2 * std::f64::consts::PI).abs() < 1e-15);
        let series = Turn1::Series {
            times: vec![0.0, 1.0, 3.0],
            angles: vec![0.1, 0.3, -0.1],
        };
        let tl = turning(vec![rot(1, None, 0, series)]);
        assert!(
            (tl.angle(1.0) - 0.1).abs() < 1e-15,
            "half way to 0.3 from 0.1, relative to the first row"
        );
        assert!(
            tl.angle(2.5).abs() < 1e-15,
            "back at the first row's angle at tau = 2 s"
        );
        assert!((tl.angular_velocity(3.0) + 0.2).abs() < 1e-15);
        assert!((tl.angle(9.0) - (-0.2)).abs() < 1e-15, "held at the last row");
    }

    #[test]
    fn paths_from_files_and_what_is_refused() {
        let path = Movement::Path {
            times: vec![0.0, 2.0],
            pos: vec![DVec3::new(1.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 4.0)],
        };
        let tl = MotionTimeline::build(
            &body(vec![MovementDef {
                id: 1,
                duration: None,
                next: 0,
                movement: path,
            }]),
            10.0,
            false,
        )
        .unwrap();
        assert!((tl.displacement(1.5) - DVec3::new(0.5, 0.0, 2.0)).length() < 1e-15);
        assert!((tl.velocity(1.5) - DVec3::new(0.5, 0.0, 2.0)).length() < 1e-15);
        let both = body(vec![
            rot(1, Some(1.0), 2, Turn1::Velocity(1.0)),
            MovementDef {
                id: 2,
                duration: None,
                next: 0,
                movement: Movement::Velocity(DVec3::X),
            },
        ]);
        assert!(
            MotionTimeline::build(&both, 10.0, false)
                .unwrap_err()
                .contains("turns and translates")
        );
        let mut tilted = rot(1, None, 0, Turn1::Velocity(1.0));
        if let Movement::Rotation { p2, .. } = &mut tilted.movement {
            *p2 = DVec3::new(1.0, 1.0, 3.0);
        }
        assert!(
            MotionTimeline::build(&body(vec![tilted]), 10.0, true)
                .unwrap_err()
                .contains("not along y")
        );
    }
}
