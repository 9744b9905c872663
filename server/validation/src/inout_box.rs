//! The open boundary validations' box (`scenes::open_box`, two wavelengths long between an
//! inlet and an absorbing outlet), its forms and the run and analysis the cases share.

use crate::report::{Mode, parse};
use surfzone_engine::Simulation;
use surfzone_engine::gauges::GaugeValue;
use surfzone_service::error::CliError;
use surfzone_service::scenes::open_box::{BoxSea, BoxSpec, box_with, two_wavelength_box};
use surfzone_service::signal::resample;

pub(crate) const G: f64 = 9.81;

/// Water depth and the regular wave: T = 1 s in 0.3 m, kd = 1.37 (L = 1.373 m), H = 0.06 m
/// (H/L 0.044, Ursell number 4: well inside Stokes 2nd order).
pub(crate) const DEPTH: f64 = 0.3;

pub(crate) const PERIOD: f64 = 1.0;

pub(crate) const HEIGHT: f64 = 0.06;

/// Periods of the regular run after the 2-period ramp.
pub(crate) const PERIODS: f64 = 20.0;

/// `inout_waves_airy`'s Airy wave: `inout_waves`' T = 1 s in the same 0.3 m (kd 1.37), H =
/// 0.0225 m (H/L 0.016). See `inout_waves_airy` for why this wave.
pub(crate) const AIRY_PERIOD: f64 = 1.0;

pub(crate) const AIRY_HEIGHT: f64 = 0.0225;

/// The boxes' coefh: the open box's default (`scenes::open_box::DEFAULT_COEFH`), as the coupled
/// boxes' (see [`box_xml`] for why).
pub const BOX_COEFH: f64 = 1.5;

/// Resolution of each form: full dp = 0.0075 m (H/dp = 8), reduced 0.015 m (H/dp = 4).
pub(crate) fn dp_of(mode: Mode) -> f64 {
    if mode == Mode::Full { 0.0075 } else { 0.015 }
}

/// The box: a bed under 2 L of water `DEPTH` deep (whole lattice rows: fluid rows at dp … d,
/// bed face at dp/2, surface at d + dp/2), an inlet at x = −dp/2 making `sea` (its velocity and
/// surface from theory, hydrostatic density, absorbing correction) and an outlet at
/// x = 2L + dp/2 (velocity 0 plus the absorbing correction at the sea's period, its gauge
/// 8 dp inside, density hydrostatic below the measured surface), both 8 layers and refilled
/// below zsurf. SWL gauges at L − L/4, L − L/10 and L (the middle, last) for the three-gauge
/// separation. Laminar viscosity ν = 1e-6 (see `crate::waves_decay::decay_physics` for why not
/// α = 0.01), Fourtakas density diffusion 0.1, DBC bed without wall viscosity, Symplectic,
/// Wendland, coefh 1.5, coefsound 10.
///
/// Why coefh 1.5 (h = 2.12 dp): at a fixed h/dp SPH's discretisation error does not vanish as dp
/// shrinks (Quinlan, Basa & Lastiwka 2006), and a wave along the box loses height at a rate h/dp
/// sets; at 1.5 the sea keeps its height while the outlet, whose buffer follows its surface, does
/// not reflect more than at 1.2. One coefh for the regular and the irregular sea.
///
/// Why the outlet's density is hydrostatic below its measured surface and its gauge 8 dp in
/// (not extrapolated, 5 dp): in the same box, Kr was 6.5 % extrapolated with the gauge at
/// 5 dp and 5.4 % at 8 dp; hydrostatic, 3.2 % at 5 dp and 2.4 % at 8 dp.
///
/// History and measurements: `docs/validation/open_boundaries.md` (`box_xml`).
pub fn box_xml(dp: f64, sea: BoxSea, time_max: f64) -> String {
    box_with(&box_spec(dp, sea, time_max))
}

/// The layout of [`box_xml`]'s box.
pub(crate) fn box_spec(dp: f64, sea: BoxSea, time_max: f64) -> BoxSpec {
    two_wavelength_box(dp, DEPTH, sea, time_max, BOX_COEFH)
}

/// Periods a run lasts after the 2-period ramp: `PERIODS`, reduced 6, so 4 whole periods are
/// analysed from 4 T. History and measurements: `docs/validation/open_boundaries.md`
/// (`periods`).
pub(crate) fn periods(mode: Mode) -> f64 {
    if mode == Mode::Full { PERIODS } else { 6.0 }
}

/// A regular-wave validation of the box: its wave, resolution and length.
pub(crate) struct RegularCase {
    pub(crate) name: &'static str,
    pub(crate) height: f64,
    pub(crate) period: f64,
    /// Airy (linear) waves at the inlet, η judged against linear theory; else Stokes 2nd order,
    /// judged against the steady wave.
    pub(crate) airy: bool,
    pub(crate) dp: f64,
    /// Periods after the 2-period ramp.
    pub(crate) periods: f64,
}

impl RegularCase {
    fn sea(&self) -> BoxSea {
        let (height, period) = (self.height, self.period);
        if self.airy {
            BoxSea::Airy { height, period }
        } else {
            BoxSea::Regular { height, period }
        }
    }

    pub(crate) fn xml(&self) -> String {
        box_xml(self.dp, self.sea(), (2.0 + self.periods) * self.period)
    }
}

/// The bound on a regular case's height error and η RMSE (of H): the 4 %, 8 % in the
/// reduced forms (see `inout_waves`).
pub(crate) fn regular_limit(mode: Mode) -> f64 {
    if mode == Mode::Full { 0.04 } else { 0.08 }
}

/// `inout_waves`' case.
pub(crate) fn stokes_case(mode: Mode) -> RegularCase {
    RegularCase {
        name: "inout_waves",
        height: HEIGHT,
        period: PERIOD,
        airy: false,
        dp: dp_of(mode),
        periods: periods(mode),
    }
}

/// `inout_waves_airy`'s case: `inout_waves`' box and resolutions (H/dp 3 full, 1.5 reduced; see
/// `docs/validation/open_boundaries.md` for why the reduced form can be this coarse).
pub(crate) fn airy_case(mode: Mode) -> RegularCase {
    RegularCase {
        name: "inout_waves_airy",
        height: AIRY_HEIGHT,
        period: AIRY_PERIOD,
        airy: true,
        dp: dp_of(mode),
        periods: periods(mode),
    }
}

/// Records of the SWL gauges (time, z) from `from` on, the run's steps and particles.
pub(crate) struct BoxRun {
    records: Vec<Vec<(f64, f64)>>,
    pub(crate) steps: u64,
    pub(crate) particles: usize,
    pub(crate) mass: (f64, f64),
    /// Each SWL gauge's reading in the still water at t = 0 (NaN for other kinds).
    pub(crate) still: Vec<f64>,
}

impl BoxRun {
    /// η at each gauge on n samples over [t0, t1), from the gauge's own reading of the still
    /// water at t = 0, as a laboratory gauge is zeroed and as the zones' absorbing gauges are
    /// (`inout::ZoneStats::gauge_offset`): the SWL gauge's mass threshold reads a resting
    /// surface about 0.2 dp above the lattice's nominal one, the instrument's offset, not the
    /// water's.
    pub(crate) fn eta(&self, t0: f64, t1: f64, n: usize) -> Vec<Vec<f64>> {
        resample(&self.records, (t0, t1), n)
            .into_iter()
            .zip(&self.still)
            .map(|(e, z0)| e.iter().map(|z| z - z0).collect())
            .collect()
    }
}

/// The x of each of a box's SWL gauges (NaN for other kinds).
pub(crate) fn gauge_xs(scene: &surfzone_engine::Scene) -> Vec<f64> {
    scene
        .gauges
        .iter()
        .map(|g| match &g.kind {
            surfzone_engine::gauges::GaugeKind::Swl { point0, .. } => point0.x,
            _ => f64::NAN,
        })
        .collect()
}

pub(crate) fn run_box(xml: &str, from: f64) -> Result<(BoxRun, surfzone_engine::Scene), CliError> {
    let scene = parse(xml, "inout_box.xml")?;
    let mut sim = Simulation::new(&scene).map_err(CliError::Other)?;
    let m0 = sim.fluid_mass();
    let still = sim
        .measure(&scene.gauges)
        .into_iter()
        .map(|v| match v {
            GaugeValue::Swl(p) => p.z,
            _ => f64::NAN,
        })
        .collect();
    let mut records = vec![Vec::new(); scene.gauges.len()];
    let mut next = from;
    while sim.time() < scene.params.time_max {
        sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
        if sim.time() >= next {
            next += 0.01;
            for (k, v) in sim.measure(&scene.gauges).into_iter().enumerate() {
                if let GaugeValue::Swl(p) = v {
                    records[k].push((sim.time(), p.z));
                }
            }
        }
    }
    let particles = sim.particles().len();
    Ok((
        BoxRun {
            records,
            steps: sim.steps(),
            particles,
            mass: (m0, sim.fluid_mass()),
            still,
        },
        scene,
    ))
}
