//! Damping zones (`<special><damping>`): read from the scene, applied by the CPU run exactly as
//! `damping::DampingZone::reduction` says, and by the GPU as by the CPU; bad input refused with
//! its line.

use std::collections::HashMap;
use surfzone_engine::{Scene, Simulation};
use surfzone_service::scenes::{Physics, dam_break};

/// One zone of each shape over the dam-break column (x ∈ [0, 0.2], z ∈ [0, 0.4]): a plane
/// ramping toward +x inside a prism domain, a box damping through its top face, a cylinder
/// around a y axis.
const ZONES: &str = r#"
            <damping>
                <dampingzone>
                    <limitmin x="0.05" y="0" z="0" />
                    <limitmax x="0.15" y="0" z="0" />
                    <overlimit value="0.02" />
                    <redumax value="50" />
                    <factorxyz x="1" y="1" z="0.5" />
                    <domain zmin="0" zmax="0.3">
                        <point1 x="0" y="-1" />
                        <point2 x="0.2" y="-1" />
                        <point3 x="0.2" y="1" />
                        <point4 x="0" y="1" />
                    </domain>
                </dampingzone>
                <dampingbox>
                    <directions value="top" />
                    <limitmin>
                        <pointini x="0" y="-1" z="0" />
                        <pointend x="0.2" y="1" z="0.15" />
                    </limitmin>
                    <limitmax>
                        <pointini x="-0.1" y="-2" z="-0.1" />
                        <pointend x="0.3" y="2" z="0.35" />
                    </limitmax>
                    <redumax value="30" />
                </dampingbox>
                <dampingcylinder>
                    <point1 x="0.1" y="0" z="0.3" />
                    <point2 x="0.1" y="1" z="0.3" />
                    <limitmin radius="0.02" />
                    <limitmax radius="0.08" />
                    <redumax value="40" />
                </dampingcylinder>
            </damping>"#;

fn dam(zones: &str) -> String {
    let xml = dam_break(0.2, 0.8, 0.01, None, &Physics::default(), 1.0, 1.0, "");
    xml.replacen("<special>", &format!("<special>{zones}"), 1)
}

/// After one step the damped run's fluid velocities are the undamped run's times each zone's
/// reduction at the particle's position (the damping acts after the corrector, so positions
/// and forces of the first step are the same): to f32 rounding, 1e-6 relative.
#[test]
fn the_cpu_applies_each_zones_reduction() {
    let damped = Scene::from_xml(&dam(ZONES), "dam.xml").expect("scene");
    assert_eq!(damped.damping.len(), 3);
    let plain = Scene::from_xml(&dam(""), "dam.xml").expect("scene");
    let (mut a, mut b) = (
        Simulation::new(&plain).expect("cpu"),
        Simulation::new(&damped).expect("cpu"),
    );
    let dt = a.step().expect("step").dt;
    b.step().expect("step");
    let (pa, pb) = (a.particles().clone(), b.particles().clone());
    let ib: HashMap<u32, usize> = pb.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let (mut touched, mut worst) = (0, 0f64);
    for i in (0..pa.len()).filter(|&i| pa.kind[i].is_fluid()) {
        let j = ib[&pa.idp[i]];
        assert_eq!(pa.pos[i], pb.pos[j], "positions are not damped");
        let mut want = pa.vel[i].as_dvec3();
        for z in &damped.damping {
            want *= z.reduction(pa.pos[i], dt);
        }
        if want != pa.vel[i].as_dvec3() {
            touched += 1;
        }
        let scale = pa.vel[i].length() as f64 + 1e-12;
        worst = worst.max((pb.vel[j].as_dvec3() - want).length() / scale);
    }
    assert!(touched > 100, "only {touched} particles lie in the zones");
    assert!(worst <= 1e-6, "damped velocity off by {worst:.2e} of the speed");
}

/// The GPU applies the same zones: after three steps every field of every particle within the
/// parity bound of the other GPU tests (1e-4 of the field's largest value; with the device's
/// damping switched off the velocities differ by 1.9e-3 of the largest, 19 times that).
#[test]
fn damping_matches_the_cpu() {
    let scene = Scene::from_xml(&dam(ZONES), "dam.xml").expect("scene");
    let Some((dv, vmax, dx)) = surfzone_tests::cpu_gpu_difference(&scene, 3) else {
        return;
    };
    assert!(dv <= 1e-4 * vmax, "velocity differs by {dv:.2e} (largest {vmax:.3e})");
    assert!(dx <= 1e-4 * 0.8, "position differs by {dx:.2e} m");
}

/// Refused with the place named: a box face without a gap, an unknown face, a cylinder whose
/// radii are reversed, an unknown zone kind, a negative redumax.
#[test]
fn bad_damping_is_an_error() {
    let err = |zones: String| match Scene::from_xml(&dam(&zones), "dam.xml") {
        Ok(_) => panic!("accepted: {zones}"),
        Err(e) => e.to_string(),
    };
    let e = err(ZONES.replace("value=\"top\"", "value=\"all\"").replace(
        "<pointini x=\"-0.1\" y=\"-2\" z=\"-0.1\" />",
        "<pointini x=\"-0.1\" y=\"-2\" z=\"0\" />",
    ));
    assert!(e.contains("dampingbox") && e.contains("face"), "{e}");
    let e = err(ZONES.replace("value=\"top\"", "value=\"tops\""));
    assert!(e.contains("\"tops\" is not a face"), "{e}");
    let e = err(ZONES.replace("<limitmin radius=\"0.02\" />", "<limitmin radius=\"0.1\" />"));
    assert!(e.contains("must exceed limitmin radius"), "{e}");
    let e = err(ZONES.replace("dampingcylinder>", "dampingsphere>"));
    assert!(e.contains("dampingsphere"), "{e}");
    let e = err(ZONES.replace("<redumax value=\"50\" />", "<redumax value=\"-5\" />"));
    assert!(e.contains("dam.xml:") && e.contains("redumax"), "{e}");
}
