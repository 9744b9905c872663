use super::*;
use crate::{Scene, Simulation};

/// A dam break (column 0.4 × 0.4 m, 0.4 m deep in 3D) at dp 0.02 (2D) or 0.04 (3D), with the
/// given viscosity treatment and density diffusion, and `extra` parameters (XML).
fn dam_break_with(three_d: bool, visco_treatment: u8, ddt: u8, extra: &str) -> Scene {
    let (dp, y0, y1) = if three_d { (0.04, -0.2, 0.6) } else { (0.02, 0.0, 0.0) };
    let (fy, fs, by, bs) = if three_d {
        (0.0, 0.4, -0.04, 0.84)
    } else {
        (-1.0, 2.0, -1.0, 2.0)
    };
    let xml = format!(
        r#"<case><casedef>
        <constantsdef><gravity x="0" y="0" z="-9.81" /><rhop0 value="1000" /><hswl value="0" auto="true" />
        <gamma value="7" /><speedsystem value="0" auto="true" /><coefsound value="20" />
        <speedsound value="0" auto="true" /><coefh value="1.0" /><cflnumber value="0.2" /></constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry><definition dp="{dp}"><pointmin x="-0.2" y="{y0}" z="-0.2" /><pointmax x="1.4" y="{y1}" z="1" /></definition>
        <commands><mainlist><setdrawmode mode="full" /><setmkfluid mk="0" />
        <drawbox><boxfill>solid</boxfill><point x="0" y="{fy}" z="0" /><size x="0.4" y="{fs}" z="0.4" /></drawbox>
        <setmkbound mk="0" />
        <drawbox><boxfill>bottom | left | right | front | back</boxfill><point x="0" y="{by}" z="0" /><size x="1" y="{bs}" z="0.8" /></drawbox>
        </mainlist></commands></geometry></casedef>
        <execution><parameters><parameter key="StepAlgorithm" value="2" />
        <parameter key="ViscoTreatment" value="{visco_treatment}" /><parameter key="Visco" value="{visco}" />
        <parameter key="DensityDT" value="{ddt}" /><parameter key="TimeMax" value="1" /><parameter key="TimeOut" value="1" />
        {extra}</parameters></execution></case>"#,
        visco = if visco_treatment == 3 { 1e-6 } else { 0.01 },
    );
    Scene::from_xml(&xml, "dam_break.xml").expect("scene")
}

/// The AVX2 build of the pair loops (packed screening, gathers, 8-lane pair terms) gives the
/// baseline build's derivatives and time-step terms bit for bit: same neighbours, same order,
/// same operations. Checked on a moving dam break in 2D and 3D, with artificial and laminar
/// viscosity and each density diffusion (Fourtakas's hydrostatic series included).
#[test]
fn avx2_build_matches_baseline_bit_for_bit() {
    if !has_avx2() {
        eprintln!("this CPU has no AVX2: only the baseline build runs here");
    }
    for three_d in [false, true] {
        // The last two: no-slip mDBC2 walls (their viscous velocities).
        let no_slip = r#"<parameter key="Boundary" value="2" /><parameter key="SlipMode" value="2" />"#;
        for (visco, ddt, extra) in [
            (1, 0, ""),
            (1, 1, ""),
            (1, 2, ""),
            (1, 3, ""),
            (3, 2, ""),
            (1, 2, no_slip),
            (3, 1, no_slip),
        ] {
            let mut sim = Simulation::new(&dam_break_with(three_d, visco, ddt, extra)).expect("simulation");
            for _ in 0..40 {
                sim.step().expect("step");
            }
            let (d0, d1, s0, s1) = sim.derivatives_both_builds();
            assert!(d0.iter().flatten().any(|x| *x != 0.0));
            let differ = d0
                .iter()
                .zip(&d1)
                .position(|(a, b)| a.map(f32::to_bits) != b.map(f32::to_bits));
            assert_eq!(
                differ, None,
                "3D {three_d}, visco {visco}, ddt {ddt}, {extra}: first differing particle"
            );
            assert_eq!(s0.visc_dt_max.to_bits(), s1.visc_dt_max.to_bits());
            assert_eq!(s0.ace_max.to_bits(), s1.ace_max.to_bits());
        }
    }
}

/// As DualSPHysics: Molteni's (1) and Fourtakas's (2) diffusion are left out for fluid with
/// a DBC wall particle within 2h, while `DensityDT` 3 and mDBC walls keep it there and every
/// code keeps it away from the walls. Checked on a moving 2D dam break against the
/// same state's derivatives without diffusion.
#[test]
fn diffusion_is_left_out_next_to_walls_as_dualsphysics_does() {
    let mdbc = r#"<parameter key="Boundary" value="2" />"#;
    for (ddt, extra, off_near_walls) in [
        (1, "", true),
        (2, "", true),
        (3, "", false),
        (1, mdbc, false),
        (2, mdbc, false),
    ] {
        let mut sim = Simulation::new(&dam_break_with(false, 1, ddt, extra)).expect("simulation");
        for _ in 0..60 {
            sim.step().expect("step");
        }
        let h2 = 4.0 * sim.consts.h * sim.consts.h;
        let p = sim.particles().clone();
        let near: Vec<bool> = (0..p.len())
            .map(|i| {
                p.kind[i].is_fluid()
                    && (0..p.len()).any(|b| !p.kind[b].is_fluid() && (p.pos[i] - p.pos[b]).length_squared() < h2)
            })
            .collect();
        let (with, _, _, _) = sim.derivatives_both_builds();
        let kept = sim.consts.density_dt;
        sim.consts.density_dt = DensityDiffusion::None;
        let (without, _, _, _) = sim.derivatives_both_builds();
        sim.consts.density_dt = kept;
        let (mut near_same, mut near_n, mut far_differ) = (0, 0, 0);
        for i in (0..p.len()).filter(|&i| p.kind[i].is_fluid()) {
            let same = with[i][3].to_bits() == without[i][3].to_bits();
            if near[i] {
                near_n += 1;
                near_same += usize::from(same);
            } else {
                far_differ += usize::from(!same);
            }
        }
        assert!(
            near_n > 50 && far_differ > 50,
            "ddt {ddt} {extra}: {near_n} near, {far_differ} far differ"
        );
        if off_near_walls {
            assert_eq!(near_same, near_n, "ddt {ddt} {extra}: diffusion next to the walls");
        } else {
            assert!(
                near_same < near_n / 10,
                "ddt {ddt} {extra}: {near_same} of {near_n} without diffusion"
            );
        }
    }
}

/// Both branches are exact to 1e-6 relative (a few f32 ulps).
#[test]
fn hydrostatic_ratio_series_matches_powf() {
    for i in -200..=200 {
        let x = i as f32 * 0.0005;
        let exact = (1.0 + x as f64).powf(1.0 / 7.0) - 1.0;
        let s = hydrostatic_ratio_m1(x, 1.0 / 7.0) as f64;
        let tol = 1e-6 * exact.abs() + 1e-12;
        assert!((s - exact).abs() <= tol, "x={x}: {s} vs {exact}");
    }
}
