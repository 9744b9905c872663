//! Waves entering a zone: the sea a wave zone makes (Airy, Stokes, stream function, JONSWAP)
//! and its kinematics at a point of the buffer, with the optional return current.

/// The sea a wave zone makes.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum WaveSea {
    /// A regular wave at order 1 (Airy) or 2 (Stokes), its crest at the plane at t = −phase/ω.
    Regular {
        wave: crate::waves::RegularWave,
        order: u8,
        phase: f64,
    },
    /// A steep regular wave by the stream-function method (`waves::stream`), its crest at the
    /// plane at t = −phase/ω. Its kinematics hold up to the wave's own surface, so none is
    /// taken at the still water level.
    Stream {
        wave: Box<crate::waves::stream::StreamWave>,
        phase: f64,
    },
    /// A linear irregular sea (its components' phases as drawn).
    Irregular(crate::waves::irregular::IrregularSea),
}

impl WaveSea {
    /// The regular wave's period, or the sea's peak period.
    pub fn period(&self) -> f64 {
        match self {
            WaveSea::Regular { wave, .. } => wave.period,
            WaveSea::Stream { wave, .. } => wave.period,
            WaveSea::Irregular(sea) => sea.spectrum.tp,
        }
    }
}

/// A wave entering a zone: the sea, the still water level, a ramp over the first `ramp`
/// seconds, R = ½(1 − cos(π t/ramp)), and whether the waves' mean mass flux is returned.
///
/// Kinematics at a point ξ = (x − x0)·n from the plane (negative in the buffer) and z − swl
/// above the still water level (taken at the still water level above it: the linear
/// kinematics grow without bound there). With `return_current`, the depth-mean return flow
/// that carries the waves' Stokes transport back, M/(ρ d) = g H²/(8 c d) for a regular wave
/// (Σ g a_i²/(2 c_i d) for a sea), is subtracted from the normal velocity, so the zone adds no
/// net mass and the mean level holds (as a flume's closed end does).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct WaveZone {
    pub sea: WaveSea,
    pub g: f64,
    pub swl: f64,
    pub ramp: f64,
    pub return_current: bool,
}

impl WaveZone {
    fn ramp_at(&self, t: f64) -> f64 {
        if self.ramp <= 0.0 || t >= self.ramp {
            1.0
        } else if t <= 0.0 {
            0.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp).cos())
        }
    }

    /// Elevation above the still water level at ξ, time t.
    pub fn eta(&self, xi: f64, t: f64) -> f64 {
        let e = match &self.sea {
            WaveSea::Regular { wave, order, phase } => {
                let th = wave.k * xi - wave.omega * t - phase;
                if *order == 2 { wave.eta2(th) } else { wave.eta1(th) }
            }
            WaveSea::Stream { wave, phase } => wave.surface(stream_x(wave, *phase, xi, t)) - wave.depth,
            WaveSea::Irregular(sea) => sea.eta(xi, t),
        };
        self.ramp_at(t) * e
    }

    /// (normal, vertical) velocity at ξ, height z (absolute), time t.
    pub fn velocity(&self, xi: f64, z: f64, t: f64) -> (f64, f64) {
        let zr = (z - self.swl).min(0.0);
        let (u, w, back) = match &self.sea {
            WaveSea::Regular { wave, order, phase } => {
                let th = wave.k * xi - wave.omega * t - phase;
                let (u, w) = if *order == 2 {
                    (wave.u2(th, zr), wave.w2(th, zr))
                } else {
                    wave.velocity1(th, zr)
                };
                let back = wave.g * wave.height * wave.height / (8.0 * wave.celerity() * wave.depth);
                (u, w, back)
            }
            WaveSea::Stream { wave, phase } => {
                let x = stream_x(wave, *phase, xi, t);
                // Above the bed, no higher than the wave's own surface there.
                let zb = (z - self.swl + wave.depth).clamp(0.0, wave.surface(x));
                let (u, w) = wave.velocity(x, zb);
                // The mean volume flux in the fixed frame, returned as a depth-mean flow.
                let back = wave.transport_velocity();
                (u, w, back)
            }
            WaveSea::Irregular(sea) => {
                let (u, w) = sea.velocity(xi, zr, t);
                let g = self.g;
                let back: f64 = sea
                    .components
                    .iter()
                    .map(|c| g * c.amplitude * c.amplitude / (2.0 * c.omega / c.k * sea.depth))
                    .sum();
                (u, w, back)
            }
        };
        let r = self.ramp_at(t);
        let back = if self.return_current { back * r } else { 0.0 };
        (r * u - back, r * w)
    }
}

/// Where ξ is at time t in a stream-function wave's own frame (its crest at x = 0 at t = 0):
/// x = ξ − (ωt + phase)/k.
fn stream_x(wave: &crate::waves::stream::StreamWave, phase: f64, xi: f64, t: f64) -> f64 {
    xi - (std::f64::consts::TAU / wave.period * t + phase) / wave.k
}

/// The pressure head (p/(ρ0 g), m) at height z under a surface at zs of a linear wave of
/// wavenumber k in water `depth` deep whose still level is swl: (swl − z) + η cosh(k(z − z_bed))/
/// cosh(kd) below swl, zs − z above it (continuous at swl), 0 above the surface.
pub fn linear_wave_head(z: f64, zs: f64, swl: f64, depth: f64, k: f64) -> f64 {
    let head = if z >= swl {
        zs - z
    } else {
        swl - z + (zs - swl) * (k * (z - (swl - depth))).cosh() / (k * depth).cosh()
    };
    head.max(0.0)
}
