//! An open box: 2D still water on a DBC bed between an inlet zone at x = −dp/2 (its own wave, a
//! coupling peer's data, or a wall) and, `length` on, an absorbing outlet or a wall; laminar
//! viscosity 1e-6, Fourtakas diffusion, Symplectic, Wendland, coefsound 10, SWL gauges. The
//! choices and their measurements: `docs/validation/open_boundaries.md`.

use surfzone_engine::waves::RegularWave;

/// The coefh an open box runs at unless told otherwise (h = 2.12 dp in 2D): the h at which a
/// wave along the box keeps its height while the outlet's reflection does not grow
/// (`docs/validation/open_boundaries.md`).
pub const DEFAULT_COEFH: f64 = 1.5;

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

/// A 2D box of still water with an inlet at x = −dp/2 (see the module's doc).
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
    /// DualSPHysics's coefh (h = coefh·dp·sqrt(2) in 2D); [`DEFAULT_COEFH`] unless a case
    /// chooses.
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
/// A coarse coupled box ending at a wall (depth 0.3 m, a gauge mid-box, TimeMax `time_max`):
/// windows that cost little SPH, for load, fuzz and protocol tests.
pub fn small_coupled_box(dp: f64, length: f64, time_max: f64) -> String {
    box_with(&BoxSpec {
        dp,
        depth: 0.3,
        period: 1.3,
        height: 0.02,
        length,
        inlet: BoxInlet::Coupled,
        end: BoxEnd::Wall,
        gauges: vec![0.5 * length],
        time_max,
        coefh: DEFAULT_COEFH,
    })
}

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
     by a wall (server/service/src/scenes/open_box.rs writes it). -->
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

/// A box two wavelengths (of `sea`'s period in `depth`) long between an inlet making `sea` and
/// an absorbing outlet, SWL gauges at L − L/4, L − L/10 and L (for the three-gauge separation).
pub fn two_wavelength_box(dp: f64, depth: f64, sea: BoxSea, time_max: f64, coefh: f64) -> BoxSpec {
    let (period, height) = match sea {
        BoxSea::Regular { height, period } | BoxSea::Airy { height, period } => (period, height),
        BoxSea::Jonswap { hs, tp } => (tp, hs),
    };
    let l = RegularWave::new(depth, period, height, G).wavelength();
    BoxSpec {
        dp,
        depth,
        period,
        height,
        length: 2.0 * l,
        inlet: BoxInlet::Sea(sea),
        end: BoxEnd::Outlet,
        gauges: vec![l - 0.25 * l, l - 0.1 * l, l],
        time_max,
        coefh,
    }
}

const G: f64 = 9.81;
