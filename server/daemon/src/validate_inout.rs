//! Validations of the open boundary zones (issue 5): regular waves generated at an inlet and
//! absorbed at an outlet of a box two wavelengths long (`inout_waves`), the same with a JONSWAP
//! sea (`inout_jonswap`).

use crate::error::CliError;
use crate::validate::{Mode, Report, finish, in_pool, metric, parse};
use crate::validate_waves::{SeaMatch, resample, sea_match};
use surfzone_engine::Simulation;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::inout::{VelocityMode, WaveSea};
use surfzone_engine::waves::stream::StreamOnCurrent;
use surfzone_engine::waves::{RegularWave, reflection};

const G: f64 = 9.81;
/// Water depth and the regular wave: T = 1 s in 0.3 m, kd = 1.37 (L = 1.373 m), H = 0.06 m
/// (H/L 0.044, Ursell number 4: well inside Stokes 2nd order).
const DEPTH: f64 = 0.3;
const PERIOD: f64 = 1.0;
const HEIGHT: f64 = 0.06;
/// Periods of the regular run after the 2-period ramp.
const PERIODS: f64 = 20.0;

/// `inout_waves_airy`'s Airy wave: `inout_waves`' T = 1 s in the same 0.3 m (kd 1.37), H =
/// 0.0225 m (H/L 0.016). See `inout_waves_airy` for why this wave.
const AIRY_PERIOD: f64 = 1.0;
const AIRY_HEIGHT: f64 = 0.0225;

/// The sea of a box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoxSea {
    /// Stokes 2nd-order regular waves.
    Regular { height: f64, period: f64 },
    /// Airy (linear) regular waves.
    Airy { height: f64, period: f64 },
    /// A JONSWAP sea (γ 3.3, 50 stretched components, seed 1).
    Jonswap { hs: f64, tp: f64 },
}

/// The boxes' coefh (see [`box_xml`] for why), the coupled boxes' too
/// (`validate_coupled::COUPLED_COEFH` is this).
pub const BOX_COEFH: f64 = 1.5;

/// Resolution of each form: full dp = 0.0075 m (H/dp = 8), reduced 0.015 m (H/dp = 4).
fn dp_of(mode: Mode) -> f64 {
    if mode == Mode::Full { 0.0075 } else { 0.015 }
}

/// The box: a bed under 2 L of water `DEPTH` deep (whole lattice rows: fluid rows at dp … d,
/// bed face at dp/2, surface at d + dp/2), an inlet at x = −dp/2 making `sea` (its velocity and
/// surface from theory, hydrostatic density, absorbing correction) and an outlet at
/// x = 2L + dp/2 (velocity 0 plus the absorbing correction at the sea's period, its gauge
/// 8 dp inside, density hydrostatic below the measured surface), both 8 layers and refilled
/// below zsurf. SWL gauges at L − L/4, L − L/10 and L (the middle, last) for the three-gauge
/// separation. Laminar viscosity ν = 1e-6 (see `validate_waves::decay_physics` for why not
/// α = 0.01), Fourtakas density diffusion 0.1, DBC bed without wall viscosity, Symplectic,
/// Wendland, coefh 1.5, coefsound 10.
///
/// Why coefh 1.5 ([`BOX_COEFH`], h = 2.12 dp; 1.2 until 2026-12-15): SPH's discretisation
/// error at a fixed h/dp does not vanish as dp shrinks (Quinlan, Basa & Lastiwka 2006, Int. J.
/// Numer. Meth. Eng. 66), and a wave along the box loses height to it at a rate set by h/dp, not by dp. The same wave loses
/// the same in a piston flume with no open boundary (`examples/flume_decay`), so the loss is the
/// interior's, not the zones'. Measured (incident height and decay fitted to 29 gauges over
/// 1.8 L, this machine, 2026-12-13/14): Airy H 0.05 m, T 1.3 s, d 0.3 m, dp 0.0167 m, per L:
/// 10 % at coefh 1.0, 2.8 % at 1.2, 2.0 % at 1.5, 0.9 % at 2.0 (the piston flume: 2.8, 1.4,
/// 0.6 %); `inout_waves`'s Stokes wave at H/dp 4: 2.0 % at 1.2, 0.6 % at 1.5. But the outlet
/// reflects more with a larger h: that wave's fitted Kr is 3.7 % at 1.2, 3.8 % at 1.5, 7.5 % at
/// 1.7, 7.9 % at 2.0, and `inout_waves --full` at 1.5 gave H −6.2 %, η RMSE 7.5 % and Kr
/// 10.4 % (Mansard–Funke) against −5.9 %, 6.3 % and 5.0 % at 1.2, so the boxes stay at 1.2.
/// Most of that growth was the buffer's one flat surface; with the waves going on across the
/// buffer (`ZoneSet::surface_at`, 2026-12-14) the Stokes wave's Kr at H/dp 4 is 2.0 % at 1.2 and
/// 0.4 % at 1.5, but `inout_waves --full` (H/dp 8) still gave Kr 7.8 % at 1.5 against 3.8 % at
/// 1.2, so the boxes stay at 1.2. With the flux-form correction and the steady-wave reference
/// (2026-12-15) the reduced `inout_waves` at 1.5 gives H +0.4 %, η RMSE 4.0 %, mass −0.73 % but
/// Kr 7.3 % (failing 4 %; 4.5 % at 1.2), and the reduced `inout_jonswap` Hm0 +1.8 %,
/// correlation 0.940 (−1.9 %, 0.916 at 1.2); `inout_jonswap --full` at 1.5 gives Hm0 −5.4 %
/// (passing 7 %; −8.7 % at 1.2), correlation 0.964 (1707 s, 2 threads). The box keeps one
/// coefh for its regular and its irregular sea: at 1.5 the regular wave's outlet reflected too
/// much, at 1.2 the sea lost too much, and choosing per case would be tuning, not a fix.
///
/// What let the boxes go to 1.5 (2026-12-15): the outlet's buffer now follows its surface
/// vertically and its correction is a piston's (`inout::Absorbing::rate`). The buffer's
/// particles had been held still vertically, so the fluid within 2h of the plane met a surface
/// that did not move, and more of it as h grew. On the reduced `inout_waves` at 1.5 the outlet's
/// Kr went from 7.3 % to 3.3 %, the η RMSE from 4.0 % to 2.3 % and the mass lost from 0.73 % to
/// 0.38 % (at 1.2: Kr 4.5 → 3.1 %, RMSE 3.5 → 2.4 %); the full figures are in README.md. With
/// the outlet's reflection no longer growing with h, the box takes the h at which the sea keeps
/// its height, and every box (open and coupled) has the same coefh.
///
/// Why the outlet's density is hydrostatic below its measured surface and its gauge 8 dp in
/// (not extrapolated, 5 dp): in the same box, Kr was 6.5 % extrapolated with the gauge at
/// 5 dp and 5.4 % at 8 dp; hydrostatic, 3.2 % at 5 dp and 2.4 % at 8 dp.
pub fn box_xml(dp: f64, sea: BoxSea, time_max: f64) -> String {
    box_with(&box_spec(dp, sea, time_max))
}

/// The layout of [`box_xml`]'s box.
fn box_spec(dp: f64, sea: BoxSea, time_max: f64) -> BoxSpec {
    let (period, height) = match sea {
        BoxSea::Regular { height, period } | BoxSea::Airy { height, period } => (period, height),
        BoxSea::Jonswap { hs, tp } => (tp, hs),
    };
    let l = RegularWave::new(DEPTH, period, height, G).wavelength();
    BoxSpec {
        dp,
        depth: DEPTH,
        period,
        height,
        length: 2.0 * l,
        inlet: BoxInlet::Sea(sea),
        end: BoxEnd::Outlet,
        gauges: vec![l - 0.25 * l, l - 0.1 * l, l],
        time_max,
        coefh: BOX_COEFH,
    }
}

/// What makes a box's waves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoxInlet {
    /// The zone's own wave (`mode="wave"`).
    Sea(BoxSea),
    /// A coupling peer's data (`mode="coupled"`).
    Coupled,
    /// No inlet: two wall columns just before the fluid's first one, as [`BoxEnd::Wall`] at the
    /// far end. With that end, the closed twin of a box, which the zones' cost is measured
    /// against (`surfzone bench --cases inout_box,closed_box`).
    Wall,
}

/// How a box ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxEnd {
    /// An absorbing outlet.
    Outlet,
    /// A vertical wall (the waves reflect).
    Wall,
}

/// A 2D box of still water with an inlet at x = −dp/2 (see [`box_xml`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpec {
    pub dp: f64,
    pub depth: f64,
    /// The design wave: the absorbing corrections' period, the domain's headroom.
    pub period: f64,
    pub height: f64,
    /// The fluid's length (m, rounded to whole dp).
    pub length: f64,
    pub inlet: BoxInlet,
    pub end: BoxEnd,
    /// SWL gauges' x (snapped by [`box_gauge_x`]).
    pub gauges: Vec<f64>,
    pub time_max: f64,
    /// DualSPHysics's coefh (h = coefh·dp·sqrt(2) in 2D): [`BOX_COEFH`] for the open boxes,
    /// `validate_coupled::COUPLED_COEFH` for the coupled validations' boxes.
    pub coefh: f64,
}

/// The still water level of a box `depth` deep: its fluid's top row plus dp/2.
pub fn box_swl(dp: f64, depth: f64) -> f64 {
    (depth / dp).round() * dp + 0.5 * dp
}

/// Where a box puts a gauge asked at x: the middle of a lattice cell.
pub fn box_gauge_x(dp: f64, x: f64) -> f64 {
    (x / dp).round() * dp + 0.5 * dp
}

/// A box's scene text.
pub fn box_with(b: &BoxSpec) -> String {
    let (dp, depth, period, height) = (b.dp, b.depth, b.period, b.height);
    let lb = (b.length / dp).round() * dp;
    let top = (depth / dp).round() * dp;
    let zs = box_swl(dp, depth);
    let layers = 8.0;
    let margin = (layers + 4.0) * dp;
    let e = 1e-3 * dp;
    let ztop = zs + 2.0 * height;
    let gauges: String = b
        .gauges
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            format!(
                r#"                <swl name="m{k}">
                    <computedt value="0.02" />
                    <output value="true" />
                    <outputdt value="0.02" />
                    <point0 x="{x}" y="0" z="{dp}" />
                    <point2 x="{x}" y="0" z="{ztop}" />
                    <pointdp coefdp="0.25" />
                </swl>
"#,
                x = box_gauge_x(dp, x)
            )
        })
        .collect();
    let (source, inlet_period) = match b.inlet {
        BoxInlet::Sea(sea @ (BoxSea::Regular { height, period } | BoxSea::Airy { height, period })) => (
            format!(
                r#"<imposevelocity mode="wave">
                        <wave theory="{theory}" height="{height}" period="{period}" depth="{depth}" swl="{zs}" ramp="2" />
                    </imposevelocity>
                    <imposerhop mode="1" />
                    <imposezsurf mode="wave" />"#,
                theory = if matches!(sea, BoxSea::Airy { .. }) {
                    "airy"
                } else {
                    "stokes2"
                }
            ),
            String::new(),
        ),
        BoxInlet::Sea(BoxSea::Jonswap { hs, tp }) => (
            format!(
                r#"<imposevelocity mode="wave">
                        <wavespectrum spectrum="jonswap" hs="{hs}" tp="{tp}" gamma="3.3" depth="{depth}" swl="{zs}" waves="50" randomseed="1" discretization="stretched" ramp="{ramp}" />
                    </imposevelocity>
                    <imposerhop mode="1" />
                    <imposezsurf mode="wave" />"#,
                ramp = 2.0 * tp
            ),
            String::new(),
        ),
        BoxInlet::Wall => (String::new(), String::new()),
        BoxInlet::Coupled => (
            format!(
                r#"<imposevelocity mode="coupled">
                        <coupled swl="{zs}" depth="{depth}" zlevels="16" />
                    </imposevelocity>
                    <imposerhop mode="1" />
                    <imposezsurf mode="coupled" />"#
            ),
            format!(r#" period="{period}""#),
        ),
    };
    // A zone's opening: refilled, 8 layers, its plane at x from the bed to the domain's top,
    // facing `dir` (+1: +x).
    let zone_head = |comment: &str, x: f64, dir: f64| {
        format!(
            r#"
                <inoutzone comment="{comment}">
                    <refilling value="1" />
                    <inputtreatment value="1" />
                    <layers value="{layers}" />
                    <zone2d>
                        <line>
                            <point x="{x}" z="{dp}" />
                            <point2 x="{x}" z="{ztop}" />
                            <direction x="{dir}" z="0" />
                        </line>
                    </zone2d>"#
        )
    };
    // Wall columns from x0 (three nodes, dp apart), from the bed's bottom to the domain's top.
    let wall_columns = |x0: f64| {
        format!(
            r#"
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{wx0}" y="-1" z="{wz0}" />
                        <size x="{wsx}" y="2" z="{wsz}" />
                    </drawbox>"#,
            wx0 = x0 - e,
            wz0 = -3.0 * dp - e,
            wsx = 2.0 * dp + 2.0 * e,
            wsz = zs + 4.0 * height + 3.0 * dp,
        )
    };
    let (outlet, wall) = match b.end {
        BoxEnd::Outlet => (
            format!(
                r#"{head}
                    <imposevelocity mode="0">
                        <velocity v="0" />
                    </imposevelocity>
                    <imposerhop mode="1" />
                    <imposezsurf mode="2">
                        <zsurf0 value="{zs}" />
                        <zsurffit value="0" />
                    </imposezsurf>
                    <absorbing swl="{zs}" depth="{depth}" period="{period}">
                        <gaugedist valuedp="8" />
                    </absorbing>
                </inoutzone>"#,
                head = zone_head("Outlet: still water plus the absorbing correction", lb + 0.5 * dp, -1.0)
            ),
            String::new(),
        ),
        // Three boundary columns dp past the fluid's last one, up to the domain's top.
        BoxEnd::Wall => (String::new(), wall_columns(lb + dp)),
    };
    let wall = if b.inlet == BoxInlet::Wall {
        wall_columns(-3.0 * dp) + &wall
    } else {
        wall
    };
    let inlet = if b.inlet == BoxInlet::Wall {
        String::new()
    } else {
        format!(
            r#"{head}
                    {source}
                    <absorbing swl="{zs}" depth="{depth}"{inlet_period} />
                </inoutzone>"#,
            head = zone_head("Inlet: the waves, with the absorbing correction", -0.5 * dp, 1.0),
        )
    };
    let inout = if inlet.is_empty() && outlet.is_empty() {
        String::new()
    } else {
        format!(
            r#"
            <inout>{inlet}{outlet}
            </inout>"#
        )
    };
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- surfzone: waves entering a 2D box through an inlet, leaving through an outlet or reflected
     by a wall (server/daemon/src/validate_inout.rs writes it). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <rhopgradient value="2" />
            <hswl value="{depth}" auto="false" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="{coefh}" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="{dp}">
                <pointmin x="{pminx}" y="0" z="{pminz}" />
                <pointmax x="{pmaxx}" y="0" z="{pmaxz}" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{bx0}" y="-1" z="{bz0}" />
                        <size x="{bsx}" y="2" z="{bsz}" />
                    </drawbox>{wall}
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{fx0}" y="-1" z="{fz0}" />
                        <size x="{fsx}" y="2" z="{fsz}" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>{inout}
            <gauges>
{gauges}            </gauges>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="3" />
            <parameter key="Visco" value="1e-6" />
            <parameter key="ViscoBoundFactor" value="0" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="CoefDtMin" value="0.05" />
            <parameter key="TimeMax" value="{time_max}" />
            <parameter key="TimeOut" value="{tout}" />
            <parameter key="RhopOutMin" value="700" />
            <parameter key="RhopOutMax" value="1300" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 100%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
"#,
        time_max = b.time_max,
        tout = b.time_max / 10.0,
        coefh = b.coefh,
        pminx = -margin - 2.0 * dp,
        pminz = -4.0 * dp,
        pmaxx = lb + margin + 2.0 * dp,
        pmaxz = zs + 4.0 * height + 0.2,
        bx0 = -margin - e,
        bz0 = -3.0 * dp - e,
        bsx = lb + 2.0 * margin + 2.0 * e,
        bsz = 3.0 * dp + 2.0 * e,
        fx0 = -e,
        fz0 = dp - e,
        fsx = lb + 2.0 * e,
        fsz = top - dp + 2.0 * e,
    )
}

/// The box of `inout_waves` (reduced, dp 0.015 m) run for `time_max`, with its inlet and outlet
/// zones or, `zones` false, closed by wall columns at both ends (the same fluid: the twin the
/// zones' cost per step is measured against, `surfzone bench --cases inout_box,closed_box`).
pub fn bench_box_xml(zones: bool, time_max: f64) -> String {
    let sea = BoxSea::Regular {
        height: HEIGHT,
        period: PERIOD,
    };
    let spec = box_spec(dp_of(Mode::Reduced), sea, time_max);
    if zones {
        box_with(&spec)
    } else {
        box_with(&BoxSpec {
            inlet: BoxInlet::Wall,
            end: BoxEnd::Wall,
            ..spec
        })
    }
}

/// Periods a run lasts after the ramp (2 T): `PERIODS`, reduced 7, so 5 whole periods are
/// analysed from 4 T (10 until 2026-12-15: see `inout_waves`).
fn periods(mode: Mode) -> f64 {
    if mode == Mode::Full { PERIODS } else { 7.0 }
}

/// A regular-wave validation of the box: its wave, resolution and length.
struct RegularCase {
    name: &'static str,
    height: f64,
    period: f64,
    /// Airy (linear) waves at the inlet, η judged against linear theory; else Stokes 2nd order,
    /// judged against the steady wave.
    airy: bool,
    dp: f64,
    /// Periods after the 2-period ramp.
    periods: f64,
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

    fn xml(&self) -> String {
        box_xml(self.dp, self.sea(), (2.0 + self.periods) * self.period)
    }
}

/// The bound on a regular case's height error and η RMSE (of H): the issue's 4 %, 8 % in the
/// reduced forms (see `inout_waves`).
fn regular_limit(mode: Mode) -> f64 {
    if mode == Mode::Full { 0.04 } else { 0.08 }
}

/// `inout_waves`' case.
fn stokes_case(mode: Mode) -> RegularCase {
    RegularCase {
        name: "inout_waves",
        height: HEIGHT,
        period: PERIOD,
        airy: false,
        dp: dp_of(mode),
        periods: periods(mode),
    }
}

/// `inout_waves_airy`'s case (see there for the resolutions).
fn airy_case(mode: Mode) -> RegularCase {
    RegularCase {
        name: "inout_waves_airy",
        height: AIRY_HEIGHT,
        period: AIRY_PERIOD,
        airy: true,
        dp: if mode == Mode::Full { dp_of(mode) } else { 0.01 },
        periods: periods(mode),
    }
}

pub fn waves_scene_xml(mode: Mode) -> String {
    stokes_case(mode).xml()
}

pub fn airy_scene_xml(mode: Mode) -> String {
    airy_case(mode).xml()
}

/// Records of the SWL gauges (time, z) from `from` on, the run's steps and particles.
struct BoxRun {
    records: Vec<Vec<(f64, f64)>>,
    steps: u64,
    particles: usize,
    mass: (f64, f64),
    /// Each SWL gauge's reading in the still water at t = 0 (NaN for other kinds).
    still: Vec<f64>,
}

impl BoxRun {
    /// η at each gauge on n samples over [t0, t1), from the gauge's own reading of the still
    /// water at t = 0, as a laboratory gauge is zeroed and as the zones' absorbing gauges are
    /// (`inout::ZoneStats::gauge_offset`): the SWL gauge's mass threshold reads a resting
    /// surface about 0.2 dp above the lattice's nominal one, the instrument's offset, not the
    /// water's.
    fn eta(&self, t0: f64, t1: f64, n: usize) -> Vec<Vec<f64>> {
        resample(&self.records, (t0, t1), n)
            .into_iter()
            .zip(&self.still)
            .map(|(e, z0)| e.iter().map(|z| z - z0).collect())
            .collect()
    }
}

/// The x of each of a box's SWL gauges (NaN for other kinds).
fn gauge_xs(scene: &surfzone_engine::Scene) -> Vec<f64> {
    scene
        .gauges
        .iter()
        .map(|g| match &g.kind {
            surfzone_engine::gauges::GaugeKind::Swl { point0, .. } => point0.x,
            _ => f64::NAN,
        })
        .collect()
}

fn run_box(xml: &str, from: f64) -> Result<(BoxRun, surfzone_engine::Scene), CliError> {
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

/// `inout_waves`: Stokes 2nd-order waves (H 0.06 m, T 1 s, d 0.3 m: kd 1.37) generated at an
/// inlet and absorbed at an outlet of a box two wavelengths long. At the middle: the mean
/// crest-to-trough height within 4 % of H, the RMSE of η (from the gauge's still-water reading)
/// against the steady wave there within 4 % of H, the reflection coefficient (three gauges, Mansard & Funke) at most 4 %, and the mean
/// water level drifting less than dp/2 from the first to the last two periods (the issue's
/// figures; Verbrugghe et al. 2019 report < 5 % and 4.3 %), and the box's fluid mass within
/// 1 % over the run (issue 5's bound for the current box). Full: dp 0.0075 m (H/dp 8), 20
/// periods after the ramp. Reduced (CI): dp 0.015 m (H/dp 4), 7 periods, the same bounds but
/// 8 % on height and RMSE: at H/dp 4 the waves lose height to the resolution over a
/// wavelength, as `waves_regular`'s reduced form at H/dp 5 does (−5 % there). Over 7 periods
/// (2026-12-15, coefh 1.2, 200 s): H −1.5 %, RMSE 3.5 % (5.1 % against Stokes 2nd order), Kr
/// 4.5 %, drift 0.11 dp/2, mass −0.43 %; since the outlet's buffer follows its surface (coefh
/// 1.5, 99 s): +4.0 %, 2.3 %, 3.3 %, −0.04 dp/2, −0.38 %.
///
/// The η reference is the steady wave of this H, T and d (the stream function, 20 terms, on
/// the return current that cancels its mass transport, as the inlet's `returncurrent` does),
/// not Stokes 2nd order (until 2026-12-15). At H/L 0.044 the steady wave runs 0.8 % faster
/// than linear theory (amplitude dispersion, a third-order effect Stokes 2nd order lacks), and
/// its shape differs at third order: the two theories differ by 0.8 % of H in RMSE at the
/// inlet and 2.0 % at the middle, half the bound, for a box that carried the wave perfectly.
/// The inlet is driven by Stokes 2nd-order kinematics; the wave that travels from it is the
/// steady one (`box_decay`'s fit finds SPH's k 1.3 % below linear theory's). The RMSE against
/// Stokes 2nd order is still reported.
pub fn inout_waves(mode: Mode, threads: usize) -> Result<Report, CliError> {
    regular_box(&stokes_case(mode), mode, threads)
}

/// `inout_waves_airy`: Airy waves (H 0.0225 m, T 1 s, d 0.3 m: kd 1.37, H/L 0.016) through
/// `inout_waves`' box, judged as `inout_waves` is (height, η RMSE, Kr, drift, mass) with η
/// against linear theory at the gauge. Full: dp 0.0075 m (H/dp 3, L/dp 183, d/dp 40; the
/// Stokes case's dp), 20 periods after the ramp. Reduced (CI): dp 0.01 m (H/dp 2.25), 7
/// periods, height and RMSE within 8 % as `inout_waves`' reduced form, Kr held below 10 % in
/// CI as there (2026-12-15, 534 s beside two other runs: H −1.1 %, RMSE 2.9 %, Kr 1.6 %, drift
/// +0.03 dp/2, mass −0.30 %). Full (2026-12-15, 1807 s, 1 thread, beside another run): H
/// +1.2 %, η RMSE 2.3 % (1.3 % against Airy and its bound harmonic), Kr 2.2 %, drift −0.02
/// dp/2, mass −0.42 %; the 2nd harmonic at the middle 0.0013 m in height (the bound one alone
/// 0.0009 m).
///
/// Why this wave. Linear theory describes a wave only where its second-order part is small, and
/// an inlet driven by linear kinematics (velocity and surface) also sends out a free second
/// harmonic (Madsen 1971 for the piston), which beats with the bound one along the box. The
/// bound harmonic is a2 = k a²·cosh kd (2 + cosh 2kd)/(4 sinh³ kd), 2.1 % of H here; at the
/// middle the free harmonic (1.76 times shorter than the bound one) is nearly in phase with
/// it, and where the free one cancels the bound one at the inlet their sum there is 4.2 % of H,
/// 3.0 % of H in RMSE against linear theory. Amplitude dispersion (Stokes's third-order
/// celerity, +0.18 % at this ka 0.052) adds 0.4 %. Both grow as H², so the Airy wave is half as
/// steep as the Stokes case's, at the same kd and dp, so that theory itself leaves some of the
/// 4 % bound to the box.
///
/// Measured first (2026-12-15), not kept: the deeper, steeper T 0.8 s, H 0.03 m (kd 1.96, H/L
/// 0.031; dp 0.0075, H/dp 4, 1019 s): H +2.7 %, η RMSE 4.5 % (fails 4 %: the first three
/// harmonics alone 3.8 %, the 2nd harmonic at the middle 0.0032 m in height, 11 % of H, where
/// the bound one is 5.7 %), Kr 4.35 % (fails 4 %), drift −0.04 dp/2, mass −0.23 %; reduced
/// (dp 0.01): −0.2 %, 2.6 %, 4.0 %. That wave was too steep for linear theory, and at kd 1.96
/// the outlet reflects more than at 1.37: its buffer moves with one velocity over the depth,
/// and a deeper wave's velocity profile departs further from uniform. A profiled correction
/// (linear theory's cosh over the depth in place of the piston's uniform rate, tried the same
/// day) brought the reduced Kr from 4.0 % to 3.4 % but moved the fundamental's phase by 0.007
/// T (RMSE 2.6 → 3.5 %), and was not kept.
pub fn inout_waves_airy(mode: Mode, threads: usize) -> Result<Report, CliError> {
    regular_box(&airy_case(mode), mode, threads)
}

/// Runs a regular case's box and judges its middle gauge.
fn regular_box(case: &RegularCase, mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let dp = case.dp;
    let (height, period, airy) = (case.height, case.period, case.airy);
    let xml = case.xml();
    let tmax = (2.0 + case.periods) * period;
    let t0 = 4.0 * period;
    let (run, scene) = in_pool(threads, || run_box(&xml, t0 - 0.05))??;
    let zone = &scene.inout.as_ref().expect("zones").zones[0];
    let (wave, swl) = match &zone.velocity {
        VelocityMode::Wave(w) => match &w.sea {
            WaveSea::Regular { wave, .. } => (*wave, w.swl),
            WaveSea::Stream { .. } | WaveSea::Irregular(_) => unreachable!("a regular box"),
        },
        _ => unreachable!("the inlet makes waves"),
    };
    let gx = gauge_xs(&scene);
    // Whole periods from t0 to the end.
    let n_per = ((tmax - t0) / period).floor();
    let t1 = t0 + n_per * period;
    let n = (n_per * 50.0) as usize;
    let dt = (t1 - t0) / n as f64;
    // η from each gauge's still-water reading (3.3 mm, 0.2 dp, above the nominal level at H/dp 4).
    let eta = run.eta(t0, t1, n);
    let mid = eta.len() - 1;
    let offset = run.still[mid] - swl;
    let eta_mean = eta[mid].iter().sum::<f64>() / n as f64;
    let xi = gx[mid] - zone.origin.x;
    let times = || (0..n).map(|i| t0 + i as f64 * dt);
    let stokes: Vec<f64> = times().map(|t| wave.eta2(wave.k * xi - wave.omega * t)).collect();
    let rms_against = |r: &[f64]| (eta[mid].iter().zip(r).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n as f64).sqrt();
    let rmse_stokes = rms_against(&stokes);
    // The reference: linear theory for the Airy case; for the Stokes case the steady wave of
    // this H, T and d, which the inlet's Stokes 2nd-order kinematics approximate (see
    // `inout_waves`).
    let (theory, reference) = if airy {
        let theory: Vec<f64> = times().map(|t| wave.eta1(wave.k * xi - wave.omega * t)).collect();
        let about = format!(
            "against linear theory at the gauge; against Airy and its bound 2nd harmonic (Stokes 2nd order) {:.1} % of H",
            100.0 * rmse_stokes / height
        );
        (theory, about)
    } else {
        let steady = StreamOnCurrent::solve(height, DEPTH, period, 20, G)
            .map_err(|e| CliError::Other(format!("the reference wave: {e}")))?;
        let theory: Vec<f64> = times().map(|t| steady.eta(xi, t)).collect();
        let about = format!(
            "against the steady wave of this H, T and d at the gauge (stream function, 20 terms, on the return current {:+.4} m/s that cancels its transport, as the inlet's returncurrent does: c = {:.4} m/s, {:+.1} % on linear theory); against Stokes 2nd order {:.1} % of H",
            steady.current,
            steady.celerity(),
            100.0 * (steady.celerity() / wave.celerity() - 1.0),
            100.0 * rmse_stokes / height
        );
        (theory, about)
    };
    let rmse = rms_against(&theory);
    // The fundamental's lag behind theory's (periods) and its height: what the RMSE is made of.
    let (z_sph, z_th) = (
        reflection::component(&eta[mid], dt, wave.omega),
        reflection::component(&theory, dt, wave.omega),
    );
    let lag = -(z_sph / z_th).arg() / std::f64::consts::TAU;
    let h2 = |r: &[f64]| 2.0 * reflection::component(r, dt, 2.0 * wave.omega).norm();
    // What is left after the first three harmonics: the noise's share of the RMSE.
    let harmonics: Vec<Vec<f64>> = [&eta[mid], &theory]
        .iter()
        .map(|r| {
            let c: Vec<_> = (1..=3)
                .map(|j| reflection::component(r, dt, j as f64 * wave.omega))
                .collect();
            (0..n)
                .map(|i| {
                    let t = i as f64 * dt;
                    c.iter()
                        .enumerate()
                        .map(|(j, z)| {
                            let (sin, cos) = ((j + 1) as f64 * wave.omega * t).sin_cos();
                            z.re * cos - z.im * sin
                        })
                        .sum::<f64>()
                })
                .collect()
        })
        .collect();
    let rmse_harmonics = (harmonics[0]
        .iter()
        .zip(&harmonics[1])
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let samples: Vec<(f64, f64)> = eta[mid]
        .iter()
        .enumerate()
        .map(|(i, e)| (t0 + i as f64 * dt, *e))
        .collect();
    let waves = surfzone_engine::waves::zero_up_crossing_waves(&samples, 0.0);
    let h = waves.iter().map(|w| w.height).sum::<f64>() / waves.len().max(1) as f64;
    let sep = reflection::separate(&gx, &eta, dt, DEPTH, G, (Some(0.5 / period), Some(1.5 / period)))
        .map_err(|e| CliError::Other(format!("reflection analysis: {e}")))?;
    let per = 50;
    let mean = |k: usize| eta[mid][k * per..(k + 2) * per].iter().sum::<f64>() / (2 * per) as f64;
    let drift = mean(n / per - 2) - mean(0);
    let h_limit = regular_limit(mode);
    let metrics = vec![
        metric(
            "wave height error at the middle (relative)",
            h / height - 1.0,
            h_limit,
            &format!(
                "H = {h:.4} m (mean crest to trough of {} waves by zero up-crossing), target {height} m",
                waves.len()
            ),
        ),
        metric(
            "eta RMSE at the middle / H",
            rmse / height,
            h_limit,
            &format!(
                "{reference}, from 2 periods after the ramp; mean η {eta_mean:+.2e} m, from the gauge's reading at rest ({offset:+.2e} m above swl); the fundamental {:.4} m against {:.4} m, lagging by {lag:+.4} T; the 2nd harmonic {:.4} m against {:.4} m; the first three harmonics alone give {:.1} % of H",
                2.0 * z_sph.norm(),
                2.0 * z_th.norm(),
                h2(&eta[mid]),
                h2(&theory),
                100.0 * rmse_harmonics / height
            ),
        ),
        metric(
            "Kr",
            sep.kr(),
            0.04,
            &format!(
                "Mansard & Funke, gauges at {:.3}, {:.3}, {:.3} m; incident H {:.4} m",
                gx[0],
                gx[1],
                gx[2],
                sep.regular_heights().0
            ),
        ),
        metric(
            "mean water level drift / (dp/2)",
            drift / (0.5 * dp),
            1.0,
            &format!("{drift:.2e} m between the first and the last two periods at the middle"),
        ),
        metric(
            "fluid mass change in the box (relative)",
            run.mass.1 / run.mass.0 - 1.0,
            0.01,
            &format!(
                "{:.2} kg to {:.2} kg (per metre of width) over the run; the bound is issue 5's for the current box",
                run.mass.0, run.mass.1
            ),
        ),
    ];
    Ok(finish(
        case.name,
        mode,
        format!(
            "2D box 2 L long between an inlet ({}, absorbing) and an outlet (absorbing), H = {height} m, T = {period} s, d = {DEPTH} m (kd = {:.2}), dp = {dp} m (H/dp = {}), {} periods after a 2-period ramp; laminar visco 1e-6, Fourtakas DDT 0.1, DBC bed, coefh {BOX_COEFH}",
            if airy { "Airy" } else { "Stokes 2nd order" },
            wave.k * DEPTH,
            height / dp,
            case.periods
        ),
        metrics,
        wall,
        run.particles,
        run.steps,
    ))
}

/// The JONSWAP sea of `inout_jonswap`: Hs 0.05 m, Tp 1 s in the same 0.3 m (kd 1.37 at the
/// peak), γ 3.3, 50 stretched components.
const HS: f64 = 0.05;
const TP: f64 = 1.0;

/// The window of `inout_jonswap` (s): from 6 Tp (the 2 Tp ramp, then 3.5 s for the components
/// at twice the peak frequency to reach the middle at their group velocity) for 20 Tp (full)
/// or 5 Tp (reduced: the Hm0 and correlation are against the same window of the target series, so a
/// shorter window leaves them as defined and trims the CI run by a fifth).
fn jonswap_window(mode: Mode) -> (f64, f64) {
    let t0 = 6.0 * TP;
    (t0, t0 + if mode == Mode::Full { 20.0 } else { 5.0 } * TP)
}

/// `inout_jonswap`'s resolution: the box's full dp (Hs/dp 6.7); reduced 0.02 m (Hs/dp 2.5),
/// coarser than `inout_waves`' 0.015 m to keep CI short (2026-12-15: Hm0 −1.9 %, correlation
/// 0.916 in 121 s; at 0.015 m −5.3 %, 0.963 in 290 s).
fn jonswap_dp(mode: Mode) -> f64 {
    if mode == Mode::Full { dp_of(mode) } else { 0.02 }
}

pub fn jonswap_scene_xml(mode: Mode) -> String {
    box_xml(
        jonswap_dp(mode),
        BoxSea::Jonswap { hs: HS, tp: TP },
        jonswap_window(mode).1 + 0.01,
    )
}

/// `inout_jonswap`: a JONSWAP sea generated at the inlet of the `inout_waves` box (2 L at Tp)
/// and absorbed at its outlet. At the middle, over the window: Hm0 = 4 std(η) within 7 % of the
/// target series' (the sea's own linear components at that position, `WaveZone::eta`, the
/// issue's figure) and the correlation with that series at least 0.9 (full: dp 0.0075 m,
/// Hs/dp 6.7, 20 Tp). Reduced (CI): dp 0.02 m (Hs/dp 2.5), 5 Tp, Hm0 within 15 % and
/// correlation at least 0.8: at 2.5 particles per Hs the short components (at 2 fp, 20 dp per
/// wavelength) lose height and phase over the box, as in `waves_irregular`'s reduced form
/// (bound 10 % at Hs/dp 3). The box loses 1.45 % of its fluid over that run (reported beside the
/// level; `inout_waves` bounds the box's mass).
pub fn inout_jonswap(mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let dp = jonswap_dp(mode);
    let xml = jonswap_scene_xml(mode);
    let (t0, t1) = jonswap_window(mode);
    let (run, scene) = in_pool(threads, || run_box(&xml, t0 - 0.05))??;
    let zone = &scene.inout.as_ref().expect("zones").zones[0];
    let w = match &zone.velocity {
        VelocityMode::Wave(w) => w,
        _ => unreachable!("the inlet makes waves"),
    };
    let gx = gauge_xs(&scene);
    let n = ((t1 - t0) / TP * 50.0).round() as usize;
    let dt = (t1 - t0) / n as f64;
    // η from each gauge's still-water reading (3.3 mm, 0.2 dp, above the nominal level at H/dp 4).
    let eta = run.eta(t0, t1, n);
    let mid = eta.len() - 1;
    let offset = run.still[mid] - w.swl;
    let xi = gx[mid] - zone.origin.x;
    let target: Vec<f64> = (0..n).map(|i| w.eta(xi, t0 + i as f64 * dt)).collect();
    let ms = eta[mid].iter().sum::<f64>() / n as f64;
    let SeaMatch {
        hm0: hm0_sph,
        hm0_target,
        correlation: corr,
    } = sea_match(&eta[mid], &target);
    let (h_limit, c_limit) = if mode == Mode::Full { (0.07, 0.9) } else { (0.15, 0.8) };
    let metrics = vec![
        metric(
            "Hm0 error at the middle (relative)",
            hm0_sph / hm0_target - 1.0,
            h_limit,
            &format!(
                "Hm0 {hm0_sph:.4} m at x = {:.3} m vs {hm0_target:.4} m in the target series (Hs {HS} m)",
                gx[mid]
            ),
        ),
        metric(
            "1 - correlation",
            1.0 - corr,
            1.0 - c_limit,
            &format!("correlation {corr:.3} with the target series at the middle"),
        ),
        metric(
            "mean water level at the middle / (dp/2)",
            ms / (0.5 * dp),
            1.0,
            &format!(
                "{ms:.2e} m over the window (from the gauge's still reading, {offset:+.2e} m above the nominal still water level); fluid mass in the box {:+.2} % over the run",
                100.0 * (run.mass.1 / run.mass.0 - 1.0)
            ),
        ),
    ];
    Ok(finish(
        "inout_jonswap",
        mode,
        format!(
            "2D box 2 L long (L at Tp) between an inlet (JONSWAP Hs = {HS} m, Tp = {TP} s, gamma 3.3, 50 stretched components, seed 1, absorbing) and an outlet (absorbing), d = {DEPTH} m, dp = {dp} m (Hs/dp = {:.1}), window {t0}-{t1} s; laminar visco 1e-6, Fourtakas DDT 0.1, DBC bed, coefh {BOX_COEFH}",
            HS / dp
        ),
        metrics,
        wall,
        run.particles,
        run.steps,
    ))
}
