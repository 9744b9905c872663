//! A piston flume (regular or JONSWAP waves) with optional AWAS and a damping zone.

use super::*;

/// A regular-wave piston flume: still water `depth` deep (a whole number of dp: the lattice
/// fills dp .. depth above the bed's face at z = 0, the surface lies dp/2 above the top layer and
/// the bed's surface dp/2 above its face), a piston near the left wall, vertical SWL gauges, and
/// optionally AWAS at the piston and a damping zone at the far end.
#[derive(Debug, Clone, PartialEq)]
pub struct Flume {
    pub depth: f64,
    /// Inner length of the tank (m).
    pub length: f64,
    pub dp: f64,
    pub wave_height: f64,
    pub wave_period: f64,
    /// Ramp, in periods.
    pub ramp_periods: f64,
    /// `<awas_zsurf>` at the piston (DualSPHysics's defaults).
    pub awas: bool,
    /// AWAS's drift correction (coefstroke, coefperiod, powerfunc).
    pub awas_drift: Option<(f64, f64, f64)>,
    /// A damping zone from limitmin x to limitmax x (and 1 m beyond: overlimit).
    pub damping: Option<(f64, f64)>,
    /// Vertical SWL gauges at these x (named g0, g1, ...).
    pub gauges_x: Vec<f64>,
    /// An irregular sea instead of the regular wave (`<piston_spectrum>`, JONSWAP with this
    /// Hs = `wave_height` and Tp = `wave_period`).
    pub jonswap: Option<Jonswap>,
    /// A flap hinged on the bed at the paddle's foot instead of a piston (regular waves).
    pub flap: bool,
    pub gauge_dt: f64,
    pub time_max: f64,
    pub time_out: f64,
}

impl Flume {
    /// The x of the piston's face at rest: behind it room for half its stroke and two dp.
    pub fn piston_face(&self) -> f64 {
        use surfzone_engine::waves::{Paddle, RegularWave};
        let w = RegularWave::new(self.depth, self.wave_period, self.wave_height, 9.81);
        // A flap's top (two depths up) swings twice its stroke at the still water level.
        let (paddle, reach) = if self.flap {
            (Paddle::Flap { hinge: 0.0 }, 2.0)
        } else {
            (Paddle::Piston, 1.0)
        };
        let half = 0.5 * w.stroke(paddle) * reach;
        let x0 = ((half + 2.0 * self.dp) / self.dp).ceil() * self.dp;
        x0 + 2.0 * self.dp
    }

    /// The still water level z.
    pub fn swl(&self) -> f64 {
        self.depth + 0.5 * self.dp
    }
}

/// The JONSWAP sea of an irregular [`Flume`]: γ, components (stretched bins), random seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jonswap {
    pub gamma: f64,
    pub waves: usize,
    pub seed: u64,
}

/// The case XML of a [`Flume`] (2D).
pub fn piston_flume(f: &Flume, p: &Physics) -> String {
    let dp = f.dp;
    let layers = p.layers(false);
    let height = 2.0 * f.depth;
    let face = f.piston_face();
    let piston_x = face - 2.0 * dp;
    let gauges: String = f
        .gauges_x
        .iter()
        .enumerate()
        .map(|(k, x)| {
            format!(
                r#"                <swl name="g{k}">
                    <computedt value="{dt}" />
                    <output value="true" />
                    <outputdt value="{dt}" />
                    <pointdp coefdp="0.25" />
                    <point0 x="{x}" y="0" z="{z0}" />
                    <point2 x="{x}" y="0" z="{z2}" />
                </swl>
"#,
                dt = f.gauge_dt,
                z0 = 0.5 * dp,
                z2 = height,
            )
        })
        .collect();
    let awas = if f.awas {
        format!(
            r#"                    <awas_zsurf>
                        <swl value="{swl}" />
                        <gaugex valuedp="5" />
                        <gaugezmin value="{zmin}" />
                        <gaugezmax value="{height}" />
                        <limitace value="2" />
{drift}                    </awas_zsurf>
"#,
            swl = f.swl(),
            zmin = 0.5 * dp,
            drift = f
                .awas_drift
                .map(|(a, b, c)| format!(
                    "                        <correction coefstroke=\"{a}\" coefperiod=\"{b}\" powerfunc=\"{c}\" />\n"
                ))
                .unwrap_or_default(),
        )
    } else {
        String::new()
    };
    let damping = match f.damping {
        Some((a, b)) => format!(
            r#"            <damping>
                <dampingzone>
                    <limitmin x="{a}" y="0" z="0" />
                    <limitmax x="{b}" y="0" z="0" />
                    <overlimit value="1" />
                    <redumax value="10" />
                </dampingzone>
            </damping>
"#
        ),
        None => String::new(),
    };
    let paddle = match f.jonswap {
        None if f.flap => format!(
            r#"                <flap>
                    <mkbound value="1" />
                    <depth value="{depth}" />
                    <variabledraft value="0" />
                    <flapaxis0 x="{hx}" y="0" z="{hz}" />
                    <flapaxis1 x="{hx}" y="1" z="{hz}" />
                    <waveorder value="1" />
                    <waveheight value="{hw}" />
                    <waveperiod value="{tw}" />
                    <ramp value="{ramp}" />
{awas}                </flap>"#,
            depth = f.depth,
            hx = face - dp,
            hz = 0.5 * dp,
            hw = f.wave_height,
            tw = f.wave_period,
            ramp = f.ramp_periods,
        ),
        None => format!(
            r#"                <piston>
                    <mkbound value="1" />
                    <depth value="{depth}" />
                    <pistondir x="1" y="0" z="0" />
                    <waveorder value="1" />
                    <waveheight value="{hw}" />
                    <waveperiod value="{tw}" />
                    <ramp value="{ramp}" />
{awas}                </piston>"#,
            depth = f.depth,
            hw = f.wave_height,
            tw = f.wave_period,
            ramp = f.ramp_periods,
        ),
        Some(j) => format!(
            r#"                <piston_spectrum>
                    <mkbound value="1" />
                    <depth value="{depth}" />
                    <pistondir x="1" y="0" z="0" />
                    <spectrum value="jonswap" />
                    <discretization value="stretched" />
                    <waveorder value="1" />
                    <waveheight value="{hw}" />
                    <waveperiod value="{tw}" />
                    <peakcoef value="{gamma}" />
                    <waves value="{n}" />
                    <randomseed value="{seed}" />
                    <serieini value="0" autofit="true" />
                    <ramptime value="{ramp}" />
{awas}                </piston_spectrum>"#,
            depth = f.depth,
            hw = f.wave_height,
            tw = f.wave_period,
            gamma = j.gamma,
            n = j.waves,
            seed = j.seed,
            ramp = f.ramp_periods * f.wave_period,
        ),
    };
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- A piston flume (generated by surfzone): depth {depth} m, length {length} m,
     H (Hs) = {hw} m, T (Tp) = {tw} s, dp = {dp} m. -->
<case>
    <casedef>
{consts}
        <geometry>
            <definition dp="{dp}">
{clip}
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
{walls}
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{piston_x}" y="-1" z="{dp}" />
                        <size x="{pw}" y="2" z="{height}" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <fillbox x="{seedx}" y="0" z="{seedz}">
                        <modefill>void</modefill>
                        <point x="0" y="-1" z="0" />
                        <size x="{length}" y="2" z="{fill}" />
                    </fillbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <wavepaddles>
{paddle}
            </wavepaddles>
{damping}            <gauges>
{gauges}            </gauges>
        </special>
{params}
    </execution>
</case>
"#,
        depth = f.depth,
        length = f.length,
        hw = f.wave_height,
        tw = f.wave_period,
        consts = constants(p),
        clip = clip_box(f.length, height, None, (layers + 1) as f64 * dp),
        walls = walls(f.length, height, dp, None, layers),
        pw = 2.0 * dp,
        seedx = 0.5 * (face + f.length),
        seedz = 0.5 * f.depth,
        fill = f.depth + 0.5 * dp,
        params = parameters(p, f.time_max, f.time_out),
    )
}
