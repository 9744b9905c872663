//! Active wave absorption at a piston (AWAS; Schäffer & Klopman 2000, as the seed's slide and
//! docs/physics.md describe DualSPHysics's): a gauge a little in front of the paddle measures the
//! elevation η_M; what exceeds the target η_T is a wave coming back, which the paddle absorbs
//! by moving with it, in shallow-water form ΔU = sqrt(g/d) (η_T − η_M). The paddle's velocity is
//! U = U_T + ΔU; the correction's displacement is integrated by the trapezoid rule; the total
//! acceleration is limited to limitace·(S/2)ω²; an optional drift correction leaves out the
//! running mean of η_T − η_M (over coefperiod periods: a steady difference is no reflected
//! wave, and integrated it would drive the paddle away) and pulls the accumulated correction
//! back toward zero (see [`DriftCorrection`]).
//!
//! The measurement is made once per time step on the state at the step's end, and the paddle is
//! placed again at that instant with the new correction (the next step then moves it on). The
//! gauge's first reading, after the first step while the water is still, calibrates it: η_M is
//! measured from that reading, not from `swl` (see `Awas::bias`).

use super::paddle::{PaddleDef, PaddleSea};
use crate::gauges::GaugeKind;
use glam::DVec3;

/// Active wave absorption (`<awas_zsurf>`, Schäffer & Klopman 2000 as DualSPHysics applies
/// it): the elevation measured in front of the paddle corrects its velocity.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct AwasDef {
    /// When the correction starts (default: the end of the ramp).
    pub start: f64,
    /// Still water level z (m).
    pub swl: f64,
    /// Order of the target elevation: 1 or 2 (an irregular sea's 2nd order adds its bound long
    /// waves; its default is the paddle's waveorder).
    pub order: u8,
    /// Gauge distance in front of the paddle's face (m), and its y in 3D.
    pub gauge_x: f64,
    pub gauge_y: Option<f64>,
    /// Vertical extent of the gauge line (default: the simulation domain's).
    pub gauge_zmin: Option<f64>,
    pub gauge_zmax: Option<f64>,
    /// Spacing of the gauge's points (m).
    pub gauge_dz: f64,
    /// Surface mass threshold, a fraction of the fluid particle mass (default 0.4 in 2D, 0.5 in 3D).
    pub coef_mass_limit: Option<f64>,
    /// Writes `AWAS_mkbound<N>.csv` when > 0.
    pub save_data: u8,
    /// Acceleration limit as a factor of (S/2)ω² (0: none).
    pub limit_ace: f64,
    pub drift: Option<DriftCorrection>,
}

/// AWAS's drift correction (`<correction coefstroke coefperiod powerfunc>`): the running mean of
/// the elevation error over coefperiod periods is left out of the correction, and the paddle's
/// accumulated correction is pulled back toward zero over coefperiod periods, the faster the
/// closer it comes to coefstroke strokes.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct DriftCorrection {
    pub coef_stroke: f64,
    pub coef_period: f64,
    pub power: f64,
}

/// One AWAS update, for `savedata`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct AwasSample {
    pub time: f64,
    /// Gauge x (m).
    pub gauge_x: f64,
    pub eta_target: f64,
    pub eta_measured: f64,
    /// Velocity correction ΔU and the accumulated correction of the position (m/s, m).
    pub du: f64,
    pub offset: f64,
    /// Whether the acceleration limit cut this update.
    pub limited: bool,
}

/// The state of one piston's absorption.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Awas {
    pub def: AwasDef,
    paddle: PaddleDef,
    /// The paddle face's position along x at rest.
    front0: f64,
    /// The gauge's y (3D; the paddle's mid-width unless `gaugey` is given).
    gauge_y: f64,
    /// The gauge line's vertical extent and its mass threshold (kg).
    zmin: f64,
    zmax: f64,
    mass_limit: f64,
    ace_max: f64,
    /// Half stroke and period for the drift correction.
    half_stroke: f64,
    period: f64,
    sqrt_g_d: f64,
    offset: f64,
    du: f64,
    t_last: f64,
    u_last: f64,
    started: bool,
    /// The gauge's still-water reading minus `swl`, taken from its first measurement: the SWL
    /// rule's surface sits a fraction of dp off the true one, and uncorrected that constant
    /// offset would drive the paddle away at sqrt(g/d) times it.
    bias: Option<f64>,
    /// With drift correction: the running mean of η_T − η_M (time constant coefperiod·T),
    /// which the correction leaves out.
    mean_error: f64,
    pub log: Vec<AwasSample>,
}

/// Where an absorption's gauge stands and what it weighs with: the paddle face's x at rest, the
/// paddle's mid-width (the gauge's y unless `gaugey` says), the fluid particle's mass, |g|, the
/// domain's vertical extent (the gauge line's unless `gaugezmin`/`gaugezmax` say).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AwasPlacement {
    pub front0: f64,
    pub mid_y: f64,
    pub mass_fluid: f64,
    pub g: f64,
    pub domain_z: (f64, f64),
    pub three_d: bool,
}

impl Awas {
    /// The absorption of `paddle`, its gauge placed by `at`.
    pub fn new(paddle: &PaddleDef, def: &AwasDef, at: AwasPlacement) -> Awas {
        let depth = match &paddle.sea {
            PaddleSea::Regular { wave, .. } => wave.depth,
            PaddleSea::Irregular { sea, .. } => sea.depth,
        };
        // A regular paddle's (S/2) is its first harmonic; an irregular one's the amplitude of
        // the regular motion of the same variance, sqrt(Σ A_i²) over its first-order harmonics.
        let half_stroke = match &paddle.sea {
            PaddleSea::Regular { .. } => paddle.motion.harmonics[0].amplitude,
            PaddleSea::Irregular { sea, .. } => paddle
                .motion
                .harmonics
                .iter()
                .take(sea.components.len())
                .map(|h| h.amplitude.powi(2))
                .sum::<f64>()
                .sqrt(),
        };
        let (three_d, mass, g, domain_z, front0) = (at.three_d, at.mass_fluid, at.g, at.domain_z, at.front0);
        let period = paddle.period();
        let omega = std::f64::consts::TAU / period;
        let coef = def.coef_mass_limit.unwrap_or(if three_d { 0.5 } else { 0.4 });
        Awas {
            front0,
            gauge_y: def.gauge_y.unwrap_or(at.mid_y),
            zmin: def.gauge_zmin.unwrap_or(domain_z.0),
            zmax: def.gauge_zmax.unwrap_or(domain_z.1),
            mass_limit: coef * mass,
            ace_max: if def.limit_ace > 0.0 {
                def.limit_ace * half_stroke * omega * omega
            } else {
                f64::INFINITY
            },
            half_stroke,
            period,
            sqrt_g_d: (g / depth).sqrt(),
            offset: 0.0,
            du: 0.0,
            t_last: 0.0,
            u_last: 0.0,
            started: false,
            bias: None,
            mean_error: 0.0,
            def: def.clone(),
            paddle: paddle.clone(),
            log: Vec::new(),
        }
    }

    /// Whether the correction acts at time t (after startawas, while the paddle moves).
    fn active(&self, t: f64) -> bool {
        t >= self.def.start && t >= self.paddle.start && self.paddle.finish.is_none_or(|f| t < f)
    }

    /// The extra displacement along x the correction adds at time t (extrapolated from the last
    /// update with the current ΔU), and its velocity.
    pub fn correction(&self, t: f64) -> (f64, f64) {
        if !self.started {
            return (0.0, 0.0);
        }
        (self.offset + self.du * (t - self.t_last).max(0.0), self.du)
    }

    /// Whether an update at time t uses a measurement (the first one after startawas only
    /// starts the clock).
    pub fn needs_measurement(&self, t: f64) -> bool {
        self.bias.is_none() || (self.started && self.active(t))
    }

    /// The gauge's still-water offset from `swl`, once measured.
    pub fn bias(&self) -> Option<f64> {
        self.bias
    }

    /// The gauge line in front of the paddle, whose displacement along x is now `disp`.
    pub fn gauge(&self, disp: f64) -> GaugeKind {
        let x = self.gauge_x(disp);
        GaugeKind::Swl {
            point0: DVec3::new(x, self.gauge_y, self.zmin),
            point2: DVec3::new(x, self.gauge_y, self.zmax),
            point_dp: self.def.gauge_dz,
            mass_limit: self.mass_limit,
        }
    }

    fn gauge_x(&self, disp: f64) -> f64 {
        self.front0 + disp + self.def.gauge_x
    }

    /// The target elevation at the gauge (x from the paddle's rest face) at time t.
    fn eta_target(&self, x: f64, t: f64) -> f64 {
        self.paddle.eta_of_order(x, t - self.paddle.start, self.def.order)
    }

    /// One update at time t with the surface `z_measured` at the gauge (needed where
    /// [`Awas::needs_measurement`] says so; without it the update keeps the current correction),
    /// the paddle's wave-making velocity `u_target` and its displacement along x `disp` (before
    /// this update). Returns whether the correction's velocity changed (the paddle must then be
    /// placed again).
    pub fn update(&mut self, t: f64, z_measured: Option<f64>, u_target: f64, disp: f64) -> bool {
        if self.bias.is_none() {
            // The first measurement (the backends give it after the first step, in still
            // water) calibrates the gauge.
            if let Some(z) = z_measured {
                self.bias = Some(z - self.def.swl);
            }
            return false;
        }
        if !self.active(t) {
            let was_moving = self.du != 0.0;
            if self.started {
                // The paddle stopped: the correction stays where it is.
                self.offset += self.du * (t - self.t_last).max(0.0);
                self.du = 0.0;
                self.t_last = t;
            }
            self.u_last = u_target;
            return was_moving;
        }
        if !self.started {
            // The first sample starts the clock: a correction needs an interval to ramp up
            // within the acceleration limit.
            self.started = true;
            self.t_last = t;
            self.u_last = u_target;
            return false;
        }
        let Some(z_measured) = z_measured else {
            return false;
        };
        let dt = t - self.t_last;
        let x_rel = disp + self.def.gauge_x;
        let eta_t = self.eta_target(x_rel, t);
        let eta_m = z_measured - self.def.swl - self.bias.unwrap_or(0.0);
        let mut error = eta_t - eta_m;
        if let Some(dc) = self.def.drift {
            // A steady difference is no reflected wave (a mean-level change, the gauge's
            // response to steep waves): the correction keeps only what oscillates.
            let tau = dc.coef_period * self.period;
            self.mean_error += (dt / tau).min(1.0) * (error - self.mean_error);
            error -= self.mean_error;
        }
        let mut du = self.sqrt_g_d * error;
        if let Some(dc) = self.def.drift {
            // Pulled back at a rate that is linear for small offsets (time constant
            // 4·coefperiod·T, slow beside the wave, so absorption keeps working) and rises to
            // 1/(coefperiod·T) as the offset approaches coefstroke strokes.
            let reach = dc.coef_stroke * 2.0 * self.half_stroke;
            let s = (self.offset.abs() / reach).min(1.0);
            let rate = 0.25 + 0.75 * (1.0 - (1.0 - s).powf(dc.power));
            du -= self.offset / (dc.coef_period * self.period) * rate;
        }
        let mut limited = false;
        if dt > 0.0 {
            let u = u_target + du;
            let a = (u - self.u_last) / dt;
            if a.abs() > self.ace_max {
                du = self.u_last + self.ace_max * dt * a.signum() - u_target;
                limited = true;
            }
        }
        self.offset += 0.5 * dt * (self.du + du);
        self.du = du;
        self.t_last = t;
        self.u_last = u_target + du;
        if self.def.save_data > 0 {
            self.log.push(AwasSample {
                time: t,
                gauge_x: self.gauge_x(disp),
                eta_target: eta_t,
                eta_measured: eta_m,
                du,
                offset: self.offset,
                limited,
            });
        }
        true
    }
}
