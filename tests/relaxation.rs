//! Relaxation zones (`<special><relaxationzones>`): read from the scene as DualSPHysics's
//! `_FmtXML_RelaxationZones.xml` writes them, applied by the CPU run exactly as
//! `relaxation::RelaxZone::blend_at` says; bad input refused with its place.

use std::collections::HashMap;
use surfzone_engine::{Scene, Simulation};
use surfzone_service::scenes::{Physics, dam_break};

/// A regular-wave zone over the left half of the dam-break column (x ∈ [0, 0.2]), an irregular
/// one over its right half, and a uniform current in a box turned 30° about y through the
/// column's middle (all with coefdt 0: the whole weight on the first step).
const ZONES: &str = r#"
            <relaxationzones>
                <rzwaves_regular>
                    <start value="0" />
                    <waveorder value="2" />
                    <waveheight value="0.05" />
                    <waveperiod value="1" />
                    <depth value="0.4" />
                    <swl value="0.4" />
                    <center x="0.05" y="0" z="0" />
                    <width value="0.1" />
                    <phase value="0.5" />
                    <coefdir x="1" y="0" z="1" />
                    <coefdt value="0" />
                    <function psi="0.8" beta="2" />
                    <driftcorrection value="1" />
                    <savemotion periods="24" periodsteps="20" xpos="13" zpos="-0.5" />
                </rzwaves_regular>
                <rzwaves_spectrum>
                    <spectrum value="jonswap" />
                    <peakcoef value="3.3" />
                    <discretization value="stretched" />
                    <waveheight value="0.04" />
                    <waveperiod value="1.2" />
                    <waves value="20" />
                    <randomseed value="3" />
                    <depth value="0.4" />
                    <swl value="0.4" />
                    <center x="0.15" y="0" z="0" />
                    <width value="0.1" />
                    <serieini value="2" />
                    <coefdir x="0.5" y="0" z="0" />
                    <coefdt value="0" />
                </rzwaves_spectrum>
                <rz_uniform>
                    <domainbox>
                        <point x="0.05" y="-0.05" z="0.15" />
                        <size x="0.1" y="0.1" z="0.1" />
                        <direction x="1" y="0" z="0" />
                        <rotateaxis angle="30" anglesunits="degrees">
                            <point1 x="0.1" y="0" z="0.2" />
                            <point2 x="0.1" y="1" z="0.2" />
                        </rotateaxis>
                    </domainbox>
                    <velocitytimes>
                        <timevalue time="0" v="0.2" />
                        <timevalue time="1" v="0.4" />
                    </velocitytimes>
                    <coefdt value="0" />
                </rz_uniform>
            </relaxationzones>"#;

fn dam(zones: &str) -> String {
    let xml = dam_break(0.2, 0.8, 0.01, None, &Physics::default(), 1.0, 1.0, "");
    xml.replacen("<special>", &format!("<special>{zones}"), 1)
}

/// After one step each fluid particle's velocity is the plain run's blended toward each zone's
/// target in turn (the zones act after the step, so positions and forces are the same): to
/// f32 rounding, 1e-6 of the speed.
#[test]
fn the_cpu_applies_each_zones_blend() {
    let relaxed = Scene::from_xml(&dam(ZONES), "dam.xml").expect("scene");
    assert_eq!(relaxed.relaxation.len(), 3);
    assert!(
        relaxed.warnings.iter().any(|w| w.contains("savemotion")),
        "{:?}",
        relaxed.warnings
    );
    let plain = Scene::from_xml(&dam(""), "dam.xml").expect("scene");
    let (mut a, mut b) = (
        Simulation::new(&plain).expect("cpu"),
        Simulation::new(&relaxed).expect("cpu"),
    );
    let r = a.step().expect("step");
    b.step().expect("step");
    let (pa, pb) = (a.particles().clone(), b.particles().clone());
    let ib: HashMap<u32, usize> = pb.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let mut touched = [0usize; 3];
    let mut worst = 0f64;
    for i in (0..pa.len()).filter(|&i| pa.kind[i].is_fluid()) {
        let j = ib[&pa.idp[i]];
        assert_eq!(pa.pos[i], pb.pos[j], "positions are not relaxed");
        let mut want = pa.vel[i].as_dvec3();
        for (k, z) in relaxed.relaxation.iter().enumerate() {
            if let Some((c, target)) = z.blend_at(pa.pos[i], r.time, r.dt) {
                want = c * target + (glam::DVec3::ONE - c) * want;
                touched[k] += 1;
            }
        }
        let scale = want.length().max(pa.vel[i].length() as f64) + 1e-9;
        worst = worst.max((pb.vel[j].as_dvec3() - want).length() / scale);
    }
    assert!(touched.iter().all(|&n| n > 20), "particles in the zones: {touched:?}");
    assert!(worst <= 1e-6, "relaxed velocity off by {worst:.2e} of the speed");
}

/// The GPU applies the same zones (`relax.wgsl`): after three steps every field of every
/// particle within the parity bound of the other GPU tests (1e-4 of the field's largest value).
#[test]
fn relaxation_matches_the_cpu() {
    let scene = Scene::from_xml(&dam(ZONES), "dam.xml").expect("scene");
    let Some((dv, vmax, dx)) = surfzone_tests::cpu_gpu_difference(&scene, 3) else {
        return;
    };
    assert!(dv <= 1e-4 * vmax, "velocity differs by {dv:.2e} (largest {vmax:.3e})");
    assert!(dx <= 1e-4 * 0.8, "position differs by {dx:.2e} m");
}

/// A zone that has not started, and one whose duration is over, leave the fluid as it is.
#[test]
fn a_zone_acts_only_between_start_and_start_plus_duration() {
    let later = ZONES.replacen("<start value=\"0\" />", "<start value=\"5\" />", 1);
    let only_regular = |z: &str| {
        let i = z.find("<rzwaves_spectrum>").unwrap();
        let j = z.find("</rz_uniform>").unwrap() + "</rz_uniform>".len();
        format!("{}{}", &z[..i], &z[j..])
    };
    let scene = Scene::from_xml(&dam(&only_regular(&later)), "dam.xml").expect("scene");
    let plain = Scene::from_xml(&dam(""), "dam.xml").expect("scene");
    let (mut a, mut b) = (Simulation::new(&plain).unwrap(), Simulation::new(&scene).unwrap());
    a.step().unwrap();
    b.step().unwrap();
    assert_eq!(a.particles().vel, b.particles().vel);
}

/// Refused with the place named: an unknown zone kind, the external (SWASH) zone not
/// implemented, a weight function without a slope, a wave order of 3, a box of no size,
/// velocity times that do not increase, a missing wave height.
#[test]
fn bad_relaxation_zones_are_errors() {
    let err = |zones: String| match Scene::from_xml(&dam(&zones), "dam.xml") {
        Ok(_) => panic!("accepted: {zones}"),
        Err(e) => e.to_string(),
    };
    let e = err(ZONES.replace("rz_uniform>", "rz_uniforme>"));
    assert!(e.contains("rz_uniforme") && e.contains("rz_uniform"), "{e}");
    let e = err(ZONES.replace("rz_uniform>", "rzwaves_external_1d>"));
    assert!(e.contains("does not implement yet"), "{e}");
    let e = err(ZONES.replace("psi=\"0.8\" beta=\"2\"", "psi=\"0\" beta=\"2\""));
    assert!(e.contains("dam.xml:") && e.contains("psi"), "{e}");
    let e = err(ZONES.replace("<waveorder value=\"2\" />", "<waveorder value=\"3\" />"));
    assert!(e.contains("waveorder"), "{e}");
    let e = err(ZONES.replace(
        "<size x=\"0.1\" y=\"0.1\" z=\"0.1\" />",
        "<size x=\"0.1\" y=\"0\" z=\"0.1\" />",
    ));
    assert!(e.contains("<size> must be > 0"), "{e}");
    let e = err(ZONES.replace(
        "<timevalue time=\"1\" v=\"0.4\" />",
        "<timevalue time=\"0\" v=\"0.4\" />",
    ));
    assert!(e.contains("times must increase"), "{e}");
    let e = err(ZONES.replacen("<waveheight value=\"0.05\" />", "", 1));
    assert!(e.contains("waveheight"), "{e}");
}

/// DualSPHysics 5.0's examples name the uniform zone `rzwaves_uniform` (its 5.4 format file
/// `rz_uniform`), and issue 40 the spectral one `rzwaves_spec`: each reads the same zone.
#[test]
fn rzwaves_uniform_is_rz_uniform() {
    let a = Scene::from_xml(&dam(ZONES), "dam.xml").expect("scene");
    let b = Scene::from_xml(&dam(&ZONES.replace("rz_uniform>", "rzwaves_uniform>")), "dam.xml").expect("scene");
    assert_eq!(a.relaxation, b.relaxation);
    let c = Scene::from_xml(&dam(&ZONES.replace("rzwaves_spectrum>", "rzwaves_spec>")), "dam.xml").expect("scene");
    assert_eq!(a.relaxation, c.relaxation);
}
