//! The scenes surfzone writes, as DualSPHysics case XML so that they go through the same reader
//! as users' files: a dam break, a still tank, a piston flume, an open box between an inlet and
//! an outlet, and the box a wave model couples to. Each builder holds its own defaults; the
//! validations, the demo, the bench and the studies all build their cases here.

pub mod coupled_box;
pub mod dam_break;
pub mod flume;
pub mod open_box;
pub mod still_tank;

pub use dam_break::dam_break;
pub use flume::{Flume, Jonswap, piston_flume};
pub use still_tank::still_tank;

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
pub(super) fn walls(length: f64, height: f64, dp: f64, width: Option<f64>, layers: u32) -> String {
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

pub fn parameters(p: &Physics, time_max: f64, time_out: f64) -> String {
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

pub fn constants(p: &Physics) -> String {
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
pub(super) fn lattice_y(width: Option<f64>, dp: f64) -> (f64, f64, f64, f64) {
    match width {
        None => (0.0, 0.0, -1.0, 2.0),
        Some(w) => (-2.0 * dp, w + 2.0 * dp, 0.0, w),
    }
}

/// The lattice's clip box, `margin` beyond the tank on every side (y only in 3D).
pub(super) fn clip_box(length: f64, height: f64, width: Option<f64>, margin: f64) -> String {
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
