//! A wavemaker's definition, as the scene reader (`scene::wavepaddles_xml`) fills it: what it
//! makes (a regular wave or an irregular sea), how it moves (a piston, or a flap about its hinge),
//! its active absorption and what it saves; and the theoretical elevation and velocity its wave
//! has at a point, from the wave theories of `waves`.

use super::awas::AwasDef;
use super::stroke::PaddleMotion;
use crate::waves::RegularWave;
use crate::waves::irregular::IrregularSea;
use glam::DVec3;

/// What a wavemaker makes.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum PaddleSea {
    /// A regular wave, made at 1st or 2nd order.
    Regular { wave: RegularWave, order: u8 },
    /// An irregular sea from a spectrum, made at 1st order or, at 2nd, with its bound long
    /// waves (piston only); phases already shifted to `serieini`. The sea holds its bound pairs
    /// when the paddle makes them or AWAS's target elevation includes them.
    Irregular { sea: IrregularSea, order: u8 },
}

/// A wavemaker read from the scene: a piston, or a flap (`flap` set). A flap's `motion` is the
/// horizontal stroke of its face at the still water level, which it makes by rotating about its
/// hinge axis.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct PaddleDef {
    /// The element it came from: `piston`, `piston_spectrum`, `flap` or `flap_spectrum`.
    pub element: String,
    /// The hinge of a flap.
    pub flap: Option<FlapHinge>,
    pub mkbound: u16,
    pub start: f64,
    /// End of the motion (`None`: the end of the run; DualSPHysics's duration 0).
    pub finish: Option<f64>,
    pub motion: PaddleMotion,
    pub sea: PaddleSea,
    /// `gainstroke`: the stroke's factor over Biesel's (the wave made is `gain` times `sea`).
    pub gain: f64,
    /// Active absorption (`<awas_zsurf>`), if switched on.
    pub awas: Option<AwasDef>,
    /// `<savemotion>` requests, in order (each writes its own file).
    pub save_motion: Vec<SaveMotion>,
    /// `<saveserie>` (irregular waves).
    pub save_serie: Option<SaveSerie>,
    /// `<saveseriewaves timemin timemax xpos>` (irregular waves): the series' individual waves.
    pub save_serie_waves: Option<SaveSerie>,
    /// `<calcserielength timemax>` (irregular waves): how long the series runs before its wave
    /// groups repeat, searched up to timemax, for this and other numbers of components
    /// ([`crate::waves::irregular::IrregularSea::repetition_length`]).
    pub calc_serie_length: Option<f64>,
    /// Validity and breaking warnings, and aliases used.
    pub warnings: Vec<String>,
}

/// A flap's hinge: the axis through `axis0` and `axis1` (`flapaxis0/1`), `variabledraft` the
/// hinge's height above the bed (< 0: below it), `lever` its height below the still water
/// level (depth − variabledraft). The flap turns by θ = atan(X/lever) for a stroke X at the
/// still water level; positive θ turns about axis0 → axis1 by the right-hand rule.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct FlapHinge {
    pub axis0: DVec3,
    pub axis1: DVec3,
    pub variabledraft: f64,
    pub lever: f64,
}

/// `<savemotion time timedt xpos zpos>`: the paddle's position and the theoretical elevation and
/// velocity at (xpos from the paddle, zpos below the still water level: zpos = −depth of the
/// point), from 0 to `time` every `timedt` (defaults: TimeMax, T/20; xpos 0, zpos 0).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SaveMotion {
    pub time: Option<f64>,
    pub dt: Option<f64>,
    pub xpos: f64,
    pub zpos: f64,
}

/// `<saveserie timemin timemax timedt xpos>`: the irregular series (position, elevation at
/// xpos) over [timemin, timemax].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SaveSerie {
    pub tmin: f64,
    pub tmax: f64,
    pub dt: f64,
    pub xpos: f64,
}

impl PaddleDef {
    /// The theoretical elevation the paddle makes, x from the paddle's rest position, τ after it
    /// starts, under the same ramp and gain (what `saveserie` and `waves series` write).
    pub fn eta(&self, x: f64, tau: f64) -> f64 {
        let order = match &self.sea {
            PaddleSea::Regular { order, .. } | PaddleSea::Irregular { order, .. } => *order,
        };
        self.eta_of_order(x, tau, order)
    }

    /// As [`PaddleDef::eta`], with the elevation taken to `order` (1 or 2) whatever order the
    /// paddle makes it at (AWAS's `elevation`); an irregular sea's 2nd order adds its bound long
    /// waves.
    pub fn eta_of_order(&self, x: f64, tau: f64, order: u8) -> f64 {
        let ramp = self.motion.ramp_at(tau).0;
        let e = match &self.sea {
            PaddleSea::Regular { wave, .. } => {
                // η ∝ cos(ωτ + φ) at the paddle: θ = kx − ωτ − φ.
                let phase = self.motion.harmonics[0].phase;
                let theta = wave.k * x - wave.omega * tau - phase;
                if order == 2 { wave.eta2(theta) } else { wave.eta1(theta) }
            }
            PaddleSea::Irregular { sea, .. } => {
                let e = sea.eta(x, tau);
                if order == 2 { e + sea.eta_bound(x, tau) } else { e }
            }
        };
        ramp * self.gain * e
    }

    /// The theoretical velocity (u, w) x from the paddle's rest position and z above the still
    /// water level, τ after the paddle starts, to `order` (as [`PaddleDef::eta_of_order`]).
    pub fn velocity_of_order(&self, x: f64, z: f64, tau: f64, order: u8) -> (f64, f64) {
        let ramp = self.motion.ramp_at(tau).0 * self.gain;
        let (u, w) = match &self.sea {
            PaddleSea::Regular { wave, .. } => {
                let phase = self.motion.harmonics[0].phase;
                let theta = wave.k * x - wave.omega * tau - phase;
                if order == 2 {
                    (wave.u2(theta, z), wave.w2(theta, z))
                } else {
                    wave.velocity1(theta, z)
                }
            }
            PaddleSea::Irregular { sea, .. } => {
                let (u, w) = sea.velocity(x, z, tau);
                if order == 2 {
                    let (ub, wb) = sea.velocity_bound(x, z, tau);
                    (u + ub, w + wb)
                } else {
                    (u, w)
                }
            }
        };
        (ramp * u, ramp * w)
    }

    /// A period to sample the motion with: the wave's, or the sea's peak period.
    pub fn period(&self) -> f64 {
        match &self.sea {
            PaddleSea::Regular { wave, .. } => wave.period,
            PaddleSea::Irregular { sea, .. } => sea.spectrum.tp,
        }
    }
}
