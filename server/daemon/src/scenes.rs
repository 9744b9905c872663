//! Scenes the validations and benchmarks build, written as DualSPHysics case XML so that they go
//! through the same reader as users' files.

/// Physics choices shared by the generated scenes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Physics {
    /// DualSPHysics StepAlgorithm: 1 Verlet, 2 Symplectic.
    pub step_algorithm: u8,
    /// DualSPHysics ViscoTreatment: 1 artificial (Visco is α), 3 laminar (Visco is ν, m²/s).
    pub visco_treatment: u8,
    pub visco: f64,
    /// DualSPHysics DensityDT: 0 none, 1 Molteni, 2 Fourtakas.
    pub density_dt: u8,
    pub coefh: f64,
    /// DualSPHysics coefsound: c0 = coefsound·sqrt(g·hswl).
    pub coefsound: f64,
    /// Layers of boundary particles in the walls; `None`: enough to hold the whole kernel
    /// support (2h) of the fluid next to them. DualSPHysics's Val2D draws a single layer.
    pub wall_layers: Option<u32>,
    /// DualSPHysics Boundary: 1 DBC, 2 mDBC.
    pub boundary: u8,
    /// DualSPHysics SlipMode (mDBC's rule): 1 English et al. 2021, 2 or 3 mDBC2
    /// (`surfzone_engine::sph::mdbc`). Written only when not 1.
    pub slip_mode: u8,
    /// DualSPHysics NoPenetration (mDBC2 only): the fluid's approach to a wall reflected
    /// within 3/4 of its resting distance (`surfzone_engine::sph::mdbc::no_penetration`).
    /// Written only when set.
    pub no_penetration: bool,
    /// DualSPHysics ViscoBoundFactor: the viscosity between fluid and walls, times Visco.
    pub visco_bound_factor: f64,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            step_algorithm: 2,
            visco_treatment: 1,
            visco: 0.01,
            density_dt: 2,
            coefh: 1.0,
            coefsound: 20.0,
            wall_layers: None,
            boundary: 1,
            slip_mode: 1,
            no_penetration: false,
            visco_bound_factor: 1.0,
        }
    }
}

impl Physics {
    /// Wall thickness in layers: the fluid particle nearest a wall sits dp from it and its
    /// support reaches 2h = 2·coefh·sqrt(dim)·dp, so ceil(2h/dp) layers hold it all.
    pub fn layers(&self, three_d: bool) -> u32 {
        self.wall_layers.unwrap_or_else(|| {
            let dim: f64 = if three_d { 3.0 } else { 2.0 };
            (2.0 * self.coefh * dim.sqrt()).ceil() as u32
        })
    }
}

/// The drawing commands of a tank's walls: bed, left and right walls (and front and back in
/// 3D) `layers` particles thick, the inner faces at x = 0, x = length, z = 0 (y = 0, width).
fn walls(length: f64, height: f64, dp: f64, width: Option<f64>, layers: u32) -> String {
    let (_, _, py, sy) = lattice_y(width, dp);
    if layers <= 1 {
        return format!(
            r#"                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right | front | back</boxfill>
                        <point x="0" y="{py}" z="0" />
                        <size x="{length}" y="{sy}" z="{height}" />
                    </drawbox>"#
        );
    }
    let t = (layers - 1) as f64 * dp;
    let (oy, oly, iy, ily) = match width {
        None => (py, sy, py, sy),
        Some(w) => (-t, w + 2.0 * t, dp, w - 2.0 * dp),
    };
    format!(
        r#"                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{ox}" y="{oy}" z="{ox}" />
                        <size x="{olx}" y="{oly}" z="{olz}" />
                    </drawbox>
                    <setmkvoid />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{dp}" y="{iy}" z="{dp}" />
                        <size x="{ilx}" y="{ily}" z="{height}" />
                    </drawbox>"#,
        ox = -t,
        olx = length + 2.0 * t,
        olz = height + t,
        ilx = length - 2.0 * dp,
    )
}

fn parameters(p: &Physics, time_max: f64, time_out: f64) -> String {
    format!(
        r#"        <parameters>
            <parameter key="Boundary" value="{}" />{}
            <parameter key="StepAlgorithm" value="{}" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="{}" />
            <parameter key="Visco" value="{}" />
            <parameter key="ViscoBoundFactor" value="{}" />
            <parameter key="DensityDT" value="{}" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="CoefDtMin" value="0.05" />
            <parameter key="TimeMax" value="{time_max}" />
            <parameter key="TimeOut" value="{time_out}" />
            <parameter key="RhopOutMin" value="700" />
            <parameter key="RhopOutMax" value="1300" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 50%" />
            </simulationdomain>
        </parameters>"#,
        p.boundary,
        if p.slip_mode == 1 {
            String::new()
        } else {
            format!("\n            <parameter key=\"SlipMode\" value=\"{}\" />", p.slip_mode)
        } + if p.no_penetration {
            "\n            <parameter key=\"NoPenetration\" value=\"1\" />"
        } else {
            ""
        },
        p.step_algorithm,
        p.visco_treatment,
        p.visco,
        p.visco_bound_factor,
        p.density_dt
    )
}

fn constants(p: &Physics) -> String {
    let (coefh, coefsound) = (p.coefh, p.coefsound);
    format!(
        r#"        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <rhopgradient value="2" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="{coefsound}" />
            <speedsound value="0" auto="true" />
            <coefh value="{coefh}" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />"#
    )
}

/// The y extent of the lattice and of the boxes: in 2D a single plane at y = 0 with boxes
/// spanning it; in 3D walls at y = 0 and y = width.
fn lattice_y(width: Option<f64>, dp: f64) -> (f64, f64, f64, f64) {
    match width {
        None => (0.0, 0.0, -1.0, 2.0),
        Some(w) => (-2.0 * dp, w + 2.0 * dp, 0.0, w),
    }
}

/// The lattice's clip box, `margin` beyond the tank on every side (y only in 3D).
fn clip_box(length: f64, height: f64, width: Option<f64>, margin: f64) -> String {
    let (ymin, ymax) = match width {
        None => (0.0, 0.0),
        Some(w) => (-margin, w + margin),
    };
    format!(
        r#"                <pointmin x="{m}" y="{ymin}" z="{m}" />
                <pointmax x="{x}" y="{ymax}" z="{z}" />"#,
        m = -margin,
        x = length + margin,
        z = height + margin,
    )
}

/// A dam break on a dry bed: a column `a` wide and `2a` high against the left wall of a tank
/// `length` long and `3a` high (DualSPHysics's Val2D geometry when a = 1, length = 4), in 2D,
/// or in 3D with a tank `width` wide. `gauges` is inserted into `<special>`.
#[allow(clippy::too_many_arguments)] // a scene builder: each argument is one dimension of the case
pub fn dam_break(
    a: f64,
    length: f64,
    dp: f64,
    width: Option<f64>,
    p: &Physics,
    time_max: f64,
    time_out: f64,
    gauges: &str,
) -> String {
    let (_, _, py, sy) = lattice_y(width, dp);
    let layers = p.layers(width.is_some());
    let (fy, fsy) = match width {
        None => (py, sy),
        Some(w) => (dp, w - 2.0 * dp),
    };
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- Dam break on a dry bed (generated by surfzone): column {a} m x {h2} m, tank {length} m x {h3} m. -->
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
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="{dp}" y="{fy}" z="{dp}" />
                        <size x="{fa}" y="{fsy}" z="{fh}" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>
            <gauges>
{gauges}
            </gauges>
        </special>
{params}
    </execution>
</case>
"#,
        consts = constants(p),
        h2 = 2.0 * a,
        h3 = 3.0 * a,
        fa = a - dp,
        fh = 2.0 * a - dp,
        clip = clip_box(length, 3.0 * a, width, (layers + 1) as f64 * dp),
        walls = walls(length, 3.0 * a, dp, width, layers),
        params = parameters(p, time_max, time_out),
    )
}

/// A tank of still water `depth` deep and `length` long (and `width` wide in 3D), walls one
/// water depth higher than the water.
pub fn still_tank(
    depth: f64,
    length: f64,
    dp: f64,
    width: Option<f64>,
    p: &Physics,
    time_max: f64,
    time_out: f64,
) -> String {
    let (_, _, py, sy) = lattice_y(width, dp);
    let layers = p.layers(width.is_some());
    // The water fills the void inside the walls up to `depth`: nodes dp above the bed to depth.
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- Still water in a tank (generated by surfzone): depth {depth} m, length {length} m. -->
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
                    <setmkfluid mk="0" />
                    <fillbox x="{seedx}" y="{seedy}" z="{seedz}">
                        <modefill>void</modefill>
                        <point x="0" y="{py}" z="0" />
                        <size x="{length}" y="{sy}" z="{fill}" />
                    </fillbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
{params}
    </execution>
</case>
"#,
        consts = constants(p),
        clip = clip_box(length, 2.0 * depth, width, (layers + 1) as f64 * dp),
        walls = walls(length, 2.0 * depth, dp, width, layers),
        seedx = 0.5 * length,
        seedy = width.map(|w| 0.5 * w).unwrap_or(0.0),
        seedz = 0.5 * depth,
        fill = depth + dp,
        params = parameters(p, time_max, time_out),
    )
}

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
