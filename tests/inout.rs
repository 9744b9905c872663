//! Open inlet/outlet zones (`<special><inout>`, issue 5) on the CPU backend: a uniform current
//! through a short box, a still box between closed zones, the particle accounting, and bad
//! input refused with the place and the rule.

use std::collections::HashSet;
use surfzone_engine::Scene;
use surfzone_engine::Simulation;
use surfzone_engine::particles::Kind;

fn scene(xml: &str) -> Scene {
    match Scene::from_xml(xml, "inout.xml") {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn err(xml: &str) -> String {
    match Scene::from_xml(xml, "inout.xml") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

/// Volume flux per unit width through the slab |x − xm| < w/2: Σ (m/ρ) u_x / w over its fluid.
fn flux(sim: &mut Simulation, xm: f64, w: f64, mass: f64) -> f64 {
    let p = sim.particles();
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid && (p.pos[i].x - xm).abs() < 0.5 * w)
        .map(|i| mass / p.rho[i] as f64 * p.vel[i].x as f64)
        .sum::<f64>()
        / w
}

/// The bundled current (U = 0.2 m/s in 0.30 m of water, dp 0.02 m, inlet and outlet 6 layers):
/// after a 1.5 s transient, over 1.5 s sampled every 0.05 s,
/// - the flow rate through a 0.2 m slab mid-box is U·d within 2 % (the issue's figure; the
///   velocity profile is not uniform — the bed's friction slows the bottom rows — but the zones
///   impose the flux);
/// - the fluid mass inside the box stays within 1 % of its mean;
/// - no particle is lost or duplicated: ids are unique at every sample, and the particles now
///   are the initial ones plus those created minus those removed, zone by zone.
#[test]
fn uniform_current_through_the_box() {
    let s = scene(&surfzone_tests::example_scene("inout_current.xml"));
    assert_eq!(s.inout.as_ref().map(|d| d.zones.len()), Some(2));
    let buffers0 = s.particles.kind.iter().filter(|k| **k == Kind::Buffer).count();
    assert_eq!(buffers0, 2 * 6 * 15, "6 layers of 15 rows below zsurf at each zone");
    current_holds(&s, "current");
}

/// The same current with the inlet's velocity from a DualSPHysics `gridveldata` CSV
/// (`<imposevelocity mode="3">`): a sheared profile u(z) = 0.1 + 0.2 (z − z_bed)/d on a
/// 3 × 4 grid over the buffer, whose depth mean is 0.2 m/s, held over time: the flow rate
/// mid-box is U·d within 2 % and the accounting holds, as for the uniform inlet. Interpolation
/// (bilinear in x–z, linear in time, clamped) is checked on the zone of a grid whose values
/// halve from t = 0 to 20 s and that carries z velocities, and bad files are refused naming the
/// file, the line and the rule.
#[test]
fn current_from_gridveldata() {
    use surfzone_engine::zones::ZoneInput;
    let xml = surfzone_tests::example_scene("inout_current.xml").replacen(
        "<imposevelocity mode=\"0\">\n                        <velocity v=\"0.2\" />",
        "<imposevelocity mode=\"3\">\n<gridveldata file=\"grid.csv\" />\n<gridposzero x=\"-0.14\" z=\"0.01\" />",
        1,
    );
    assert!(xml.contains("gridveldata"));
    // x = −0.14, −0.07, 0 (the buffer, 6 dp behind the plane at x = 0); z = 0.01 … 0.31.
    let (nx, nz, d, zb) = (3, 4, 0.30, 0.01);
    let csv = |t1_scale: f64, vars: &str| {
        let mut s = format!("fmtversion;grid_dpx;grid_dpz;grid_nx;grid_nz;vars\n1;0.07;0.1;{nx};{nz};{vars}\n\ntime");
        for ix in 0..nx {
            for iz in 0..nz {
                s += &format!(";vx_x{ix}_z{iz}");
            }
        }
        s += "\n";
        for (t, k) in [(0.0, 1.0), (20.0, t1_scale)] {
            s += &format!("{t}");
            for _ in 0..nx {
                for iz in 0..nz {
                    s += &format!(";{}", k * (0.1 + 0.2 * (0.1 * iz as f64) / d));
                }
            }
            if vars == "velx velz" {
                for _ in 0..nx * nz {
                    s += &format!(";{}", 0.01 * k);
                }
            }
            s += "\n";
        }
        s
    };
    let with = |text: String| {
        move |name: &str| -> Result<Vec<u8>, String> {
            if name == "grid.csv" {
                Ok(text.clone().into_bytes())
            } else {
                Err(format!("no file {name}"))
            }
        }
    };
    // Interpolation: at t = 10 (scale 0.75), z = zb + 0.05 (between the first two levels).
    let f = with(csv(0.5, "velx velz"));
    let s = Scene::from_xml_with_files(&xml, "inout.xml", &f).expect("scene");
    let z = &s.inout.as_ref().expect("zones").zones[0];
    let v = z
        .velocity(10.0, glam::DVec3::new(-0.1, 0.0, zb + 0.05))
        .expect("imposed");
    let want = 0.75 * (0.1 + 0.2 * 0.05 / d);
    assert!(
        (v.x - want).abs() < 1e-12 && (v.z - 0.0075).abs() < 1e-12,
        "{v} vs {want}"
    );
    let v = z.velocity(99.0, glam::DVec3::new(5.0, 0.0, 9.0)).expect("clamped");
    assert!(
        (v.x - 0.5 * 0.3).abs() < 1e-12,
        "clamped to the last time and the top level: {v}"
    );
    // Refusals name the file, the line and the rule.
    for (text, what) in [
        (csv(0.5, "velx").replace("grid_nz;vars", "grid_nz"), "first line"),
        (csv(0.5, "velx").replace("1;0.07", "2;0.07"), "fmtversion"),
        (csv(0.5, "velx").replace("velx\n", "velocity\n"), "vars"),
        (csv(0.5, "velx").replace("\n20;", "\n0;"), "times must increase"),
        (csv(0.5, "velx").replace("\n20;", "\n20;nan;"), "finite numbers"),
    ] {
        let e = match Scene::from_xml_with_files(&xml, "inout.xml", &with(text)) {
            Ok(_) => panic!("accepted a bad grid ({what})"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains("grid.csv:") && e.contains(what), "{what}: {e}");
    }
    let e = err(&xml.replacen("<gridposzero", "<awas />\n<gridposzero", 1));
    assert!(e.contains("awas") && e.contains("<absorbing>"), "{e}");
    // The current it drives.
    let f = with(csv(1.0, "velx"));
    current_holds(
        &Scene::from_xml_with_files(&xml, "inout.xml", &f).expect("scene"),
        "gridveldata current",
    );
}

fn current_holds(s: &Scene, what: &str) {
    let n0 = s.particles.len();
    let mass = s.rho0 * s.dp * s.dp;
    let (u, d) = (0.2, 0.30);
    let mut sim = Simulation::new(s).expect("simulation");
    let mut q = Vec::new();
    let mut masses = Vec::new();
    let mut t_next = 1.5;
    while sim.time() < 3.0 {
        sim.step().expect("step");
        if sim.time() >= t_next {
            t_next += 0.05;
            q.push(flux(&mut sim, 0.5, 0.2, mass));
            masses.push(sim.fluid_mass());
            let p = sim.particles();
            let ids: HashSet<u32> = p.idp.iter().copied().collect();
            assert_eq!(ids.len(), p.len(), "a duplicated id at t = {}", sim.time());
        }
    }
    let q_mean = q.iter().sum::<f64>() / q.len() as f64;
    assert!(
        (q_mean / (u * d) - 1.0).abs() < 0.02,
        "flow rate {q_mean:.5} m2/s vs imposed {:.5}",
        u * d
    );
    let m_mean = masses.iter().sum::<f64>() / masses.len() as f64;
    let spread = masses.iter().fold(0f64, |a, m| a.max((m / m_mean - 1.0).abs()));
    eprintln!(
        "{what}: flow rate {q_mean:.5} m2/s vs {:.5} ({:+.2} %), fluid mass within {:.2} % of its mean",
        u * d,
        100.0 * (q_mean / (u * d) - 1.0),
        100.0 * spread
    );
    for m in &masses {
        assert!((m / m_mean - 1.0).abs() < 0.01, "fluid mass {m} vs mean {m_mean}");
    }
    let stats = sim.zone_stats();
    let created: u64 = stats.iter().map(|z| z.created).sum();
    let removed: u64 = stats.iter().map(|z| z.removed).sum();
    assert!(stats[0].to_fluid > 300 && stats[1].from_fluid > 300, "{stats:?}");
    let n_now = sim.particles().len();
    assert_eq!(n_now as i64, n0 as i64 + created as i64 - removed as i64, "{stats:?}");
    assert!(sim.excluded().is_empty());
}

/// The same box with both zones closed (velocity 0, density extrapolated from the fluid through
/// the ghost nodes): the water stays still — every fluid particle's speed below 1e-3·sqrt(g d)
/// from 1 s to 2 s (the issue's figure; measured 2.6e-4 m/s against 1.7e-3) — and the fluid
/// mass within 0.5 %. With the density hydrostatic from zsurf instead the zones' corners at the
/// surface reach 2e-3 m/s: the buffer's top row then carries dp/2 of head that the fluid's top
/// row (GenCase's density, from the top particle) does not. The window ends at 2 s: from about
/// 3 s this lattice starts to rearrange in the interior at mid-depth, zones or walls alike (a
/// closed DBC tank of the same water reaches 5e-3 m/s at 4.4 s), which is the engine's
/// still-water behaviour and not the zones'.
#[test]
fn still_box_between_closed_zones() {
    let xml = surfzone_tests::example_scene("inout_current.xml")
        .replace("<velocity v=\"0.2\" />", "<velocity v=\"0\" />")
        .replace(
            "<velocity v=\"-0.2\" comment=\"Along the inward direction (-x): outflow\" />",
            "<velocity v=\"0\" />",
        )
        .replace("<imposerhop mode=\"1\" />", "<imposerhop mode=\"2\" />");
    let s = scene(&xml);
    let mut sim = Simulation::new(&s).expect("simulation");
    let m0 = sim.fluid_mass();
    let limit = 1e-3 * (9.81f64 * 0.30).sqrt();
    let mut vmax_late: f64 = 0.0;
    while sim.time() < 2.0 {
        sim.step().expect("step");
        if sim.time() > 1.0 {
            let p = sim.particles();
            let v = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid)
                .map(|i| p.vel[i].length() as f64)
                .fold(0.0, f64::max);
            vmax_late = vmax_late.max(v);
        }
    }
    let m1 = sim.fluid_mass();
    assert!((m1 / m0 - 1.0).abs() < 0.005, "fluid mass {m0} -> {m1}");
    assert!(vmax_late < limit, "max speed {vmax_late:.2e} m/s vs {limit:.2e}");
    eprintln!("still box: max speed {vmax_late:.2e} m/s (limit {limit:.2e}), mass {m0} -> {m1}");
}

/// `inout_waves`'s box (an inlet and an absorbing outlet, both with `<absorbing>`, the outlet's
/// density hydrostatic below its measured surface) on still water (the inlet's wave 1 µm high):
/// each zone's gauge is zeroed on the still water at the start (`gauge_offset_m`), so the
/// corrections leave the water where it is. The SWL gauge reads a resting surface above the
/// lattice's (its mass threshold); measured from swl, that offset drove both zones outward and
/// drained the box: 1.6 % of its fluid in these 2 s (454.5 → 447.1 kg, measured with the
/// zeroing taken out). Bound: the fluid mass within 0.2 % over 2 s, the offsets
/// between 0 and dp/2.
#[test]
fn absorbing_gauges_are_zeroed_on_still_water() {
    use surfzone_service::scenes::open_box::{BoxEnd, BoxInlet, BoxSea, BoxSpec, box_with};
    let dp = 0.015;
    let xml = box_with(&BoxSpec {
        dp,
        depth: 0.3,
        period: 1.0,
        height: 0.06,
        length: 1.5,
        inlet: BoxInlet::Sea(BoxSea::Regular {
            height: 1e-6,
            period: 1.0,
        }),
        end: BoxEnd::Outlet,
        gauges: vec![0.75],
        time_max: 2.0,
        coefh: surfzone_service::scenes::open_box::DEFAULT_COEFH,
    });
    let s = scene(&xml);
    let mut sim = Simulation::new(&s).expect("simulation");
    let m0 = sim.fluid_mass();
    while sim.time() < 2.0 {
        sim.step().expect("step");
    }
    let m1 = sim.fluid_mass();
    let offsets: Vec<f64> = sim.zone_stats().iter().map(|z| z.gauge_offset).collect();
    eprintln!("still box with absorbing zones: mass {m0} -> {m1}, gauge offsets {offsets:?}");
    assert!((m1 / m0 - 1.0).abs() < 0.002, "fluid mass {m0} -> {m1}");
    for o in offsets {
        // NaN (a zone that never zeroed its gauge) fails this too.
        assert!(o > 0.0 && o <= 0.5 * dp, "offset {o}");
    }
}

/// Bad zones are errors naming the element and the rule.
#[test]
fn bad_zones_are_refused() {
    let base = surfzone_tests::example_scene("inout_current.xml");
    let e = err(&base.replacen("<layers value=\"6\" />", "", 1));
    assert!(e.contains("<layers>"), "{e}");
    let e = err(&base.replacen("<direction x=\"1\" z=\"0\" />", "<direction x=\"1\" z=\"1\" />", 1));
    assert!(e.contains("perpendicular"), "{e}");
    let e = err(&base.replacen("<imposevelocity mode=\"0\">", "<imposevelocity mode=\"4\">", 1));
    assert!(e.contains("gridveldata"), "{e}");
    let e = err(&base.replacen("<refilling value=\"1\" />", "<refilling value=\"3\" />", 1));
    assert!(
        e.contains("<refilling> value 3: expected 0 (full), 1 (below zsurf) or 2"),
        "{e}"
    );
    let e = err(&base.replacen(
        "<imposerhop mode=\"1\" />",
        "<imposerhop mode=\"1\" wave=\"linear\" />",
        1,
    ));
    assert!(
        e.contains("wave") && e.contains("<absorbing> with a design period"),
        "{e}"
    );
    let e = err(&base.replacen(
        "<imposerhop mode=\"1\" />",
        "<imposerhop mode=\"2\" wave=\"linear\" />",
        1,
    ));
    assert!(e.contains("needs mode 1"), "{e}");
    let e = err(&base.replacen(
        "<imposerhop mode=\"1\" />",
        "<imposerhop mode=\"1\" wave=\"cubic\" />",
        1,
    ));
    assert!(e.contains("cubic"), "{e}");
    let e = err(&base.replacen("<imposerhop mode=\"1\" />", "<imposerhop mode=\"7\" />", 1));
    assert!(e.contains("<imposerhop> mode 7"), "{e}");
    let e = err(&base.replacen("<velocity v=\"0.2\" />", "<velocity v=\"0.2\" w=\"1\" />", 1));
    assert!(e.contains("w"), "{e}");
    let series = base.replacen(
        "<imposevelocity mode=\"0\">\n                        <velocity v=\"0.2\" />",
        "<imposevelocity mode=\"1\">\n<velocitytimes>\n<timevalue time=\"1\" v=\"0\" />\n<timevalue time=\"0.5\" v=\"1\" />\n</velocitytimes>",
        1,
    );
    let e = err(&series);
    assert!(e.contains("times must increase"), "{e}");
    let file = base.replacen(
        "<imposevelocity mode=\"0\">\n                        <velocity v=\"0.2\" />",
        "<imposevelocity mode=\"1\">\n<velocityfile file=\"inlet_u.csv\" />",
        1,
    );
    let e = err(&file);
    assert!(e.contains("inlet_u.csv"), "{e}");
    // Read through a data-file reader: a series over time, interpolated.
    let files = |name: &str| -> Result<Vec<u8>, String> {
        assert_eq!(name, "inlet_u.csv");
        Ok(b"time;v\n0;0\n1;0.2\n".to_vec())
    };
    let s = Scene::from_xml_with_files(&file, "inout.xml", &files).expect("scene");
    use surfzone_engine::zones::ZoneInput;
    let z = &s.inout.as_ref().expect("zones").zones[0];
    let v = z.velocity(0.5, glam::DVec3::new(0.0, 0.0, 0.1)).expect("imposed");
    assert!((v.x - 0.1).abs() < 1e-12 && v.z == 0.0, "{v}");
}

/// surfzone's wave zones: `<imposevelocity mode="wave">` gives each buffer particle the wave's
/// kinematics (Airy here: u at the still water level = (H/2) ω coth kd under the crest, less
/// the return current g H²/(8 c d)), `<imposezsurf mode="wave">` the still water level plus the
/// wave, and `<absorbing>` the shallow-water rate sqrt(g/d) unless a period gives a piston's ω/F(kd),
/// which tends to it as kd → 0; a wave surface without a wave velocity is refused.
#[test]
fn wave_zones() {
    use surfzone_engine::zones::{VelocityMode, ZoneInput};
    let base = surfzone_tests::example_scene("inout_current.xml");
    let inlet = base.replacen(
        "<imposevelocity mode=\"0\">\n                        <velocity v=\"0.2\" />",
        "<imposevelocity mode=\"wave\">\n<wave theory=\"airy\" height=\"0.04\" period=\"1.2\" depth=\"0.3\" swl=\"0.31\" ramp=\"0\" />",
        1,
    );
    let with_surface = inlet.replacen(
        "<imposezsurf mode=\"0\">\n                        <zsurf value=\"0.31\" />\n                    </imposezsurf>",
        "<imposezsurf mode=\"wave\" />\n<absorbing swl=\"0.31\" depth=\"0.3\" />",
        1,
    );
    assert_ne!(with_surface, inlet);
    let s = scene(&with_surface);
    let z = &s.inout.as_ref().expect("zones").zones[0];
    let w = surfzone_engine::waves::RegularWave::new(0.3, 1.2, 0.04, 9.81);
    assert!(matches!(z.velocity, VelocityMode::Wave(_)));
    // At t = 0 the crest is at the plane.
    assert!((z.zsurf(0.0).expect("surface") - (0.31 + 0.02)).abs() < 1e-12);
    let v = z.velocity(0.0, glam::DVec3::new(-0.01, 0.0, 0.31)).expect("wave");
    let back = 9.81 * 0.04 * 0.04 / (8.0 * w.celerity() * 0.3);
    let u_crest = 0.02 * w.omega / (w.k * 0.3).tanh();
    assert!(
        (v.x - (u_crest - back)).abs() < 1e-9 && v.z.abs() < 1e-9,
        "{v} vs {}",
        u_crest - back
    );
    let a = z.absorbing.expect("absorbing");
    // The zone's own period: a piston's rate, ω/F(kd) (Biesel's H/S), and its celerity ω/k.
    let rate = a.rate(9.81);
    let piston = w.height_to_stroke(surfzone_engine::waves::Paddle::Piston);
    assert!((rate - w.omega / piston).abs() < 1e-12, "the zone's own period: {rate}");
    assert!((a.celerity(9.81) - w.celerity()).abs() < 1e-12);
    let shallow = surfzone_engine::zones::Absorbing {
        period: Some(200.0),
        ..a
    };
    assert!((shallow.rate(9.81) / (9.81f64 / 0.3).sqrt() - 1.0).abs() < 1e-3);
    let none = surfzone_engine::zones::Absorbing { period: None, ..a };
    assert_eq!(none.rate(9.81), (9.81f64 / 0.3).sqrt());
    let e = err(&base.replacen(
        "<imposezsurf mode=\"0\">\n                        <zsurf value=\"0.31\" />\n                    </imposezsurf>",
        "<imposezsurf mode=\"wave\" />",
        1,
    ));
    assert!(e.contains("mode=\"wave\"") && e.contains("imposevelocity"), "{e}");
}

/// `<wave theory="stream">`: the zone's surface and kinematics are the stream-function wave's
/// (`waves::stream`, solved with the zone's terms) with its crest at the plane at t = 0, the
/// velocity taken no higher than the wave's own surface, less the wave's mean volume flux
/// (c d − Q)/d; `terms` belongs to the stream theory only and a wave the method cannot solve is
/// refused naming the element.
#[test]
fn stream_function_wave_zones() {
    use surfzone_engine::waves::stream::{Given, StreamWave};
    use surfzone_engine::zones::ZoneInput;
    let base = surfzone_tests::example_scene("inout_current.xml").replacen(
        "<imposezsurf mode=\"0\">\n                        <zsurf value=\"0.31\" />\n                    </imposezsurf>",
        "<imposezsurf mode=\"wave\" />",
        1,
    );
    let with = |wave: &str| {
        base.replacen(
            "<imposevelocity mode=\"0\">\n                        <velocity v=\"0.2\" />",
            &format!("<imposevelocity mode=\"wave\">\n{wave}"),
            1,
        )
    };
    let xml = with(r#"<wave theory="stream" height="0.1" period="1.2" depth="0.3" swl="0.31" ramp="0" terms="16" />"#);
    let s = scene(&xml);
    let z = &s.inout.as_ref().expect("zones").zones[0];
    let w = StreamWave::solve(0.1, 0.3, Given::Period(1.2), 16, 9.81).expect("solves");
    let back = (w.celerity * 0.3 - w.q) / 0.3;
    assert!(back > 0.0 && back < 0.05, "mean flux {back}");
    // The crest at the plane at t = 0, higher than half the height above the still level.
    let crest = z.zsurf(0.0).expect("surface") - 0.31;
    assert!(
        (crest - (w.surface(0.0) - 0.3)).abs() < 1e-12 && crest > 0.055,
        "{crest}"
    );
    // A quarter period on, the plane is at X = −L/4.
    let t = 0.3;
    let x = -w.wavelength / 4.0;
    assert!((z.zsurf(t).expect("surface") - 0.31 - (w.surface(x) - 0.3)).abs() < 1e-12);
    // Under the crest, at mid-depth and above the surface (clamped to it).
    for (zabs, zb) in [(0.16, 0.15), (0.5, w.surface(0.0))] {
        let v = z.velocity(0.0, glam::DVec3::new(-0.01, 0.0, zabs)).expect("wave");
        let (u, ww) = w.velocity(0.0, zb);
        assert!(
            (v.x - (u - back)).abs() < 1e-9 && (v.z - ww).abs() < 1e-9,
            "{v} vs {u}, {ww}"
        );
    }
    let e = err(&with(
        r#"<wave theory="airy" height="0.04" period="1.2" depth="0.3" swl="0.31" terms="16" />"#,
    ));
    assert!(e.contains("terms") && e.contains("stream"), "{e}");
    let e = err(&with(
        r#"<wave theory="stream" height="0.04" period="1.2" depth="0.3" swl="0.31" terms="1" />"#,
    ));
    assert!(e.contains("terms must be 2..64"), "{e}");
    let e = err(&with(
        r#"<wave theory="cnoidal" height="0.04" period="1.2" depth="0.3" swl="0.31" />"#,
    ));
    assert!(e.contains("airy, stokes2 or stream"), "{e}");
}

/// surfzone's coupled zones: `<imposevelocity mode="coupled">` declares the grid a coupling
/// peer fills (levels from the bed to zmax, η across the buffer and at the absorbing gauge), and bad
/// declarations are refused naming the rule.
#[test]
fn coupled_zones_declare_their_grid() {
    let xml =
        surfzone_validation::coupled::scene(surfzone_service::demo::Case::Oneway, surfzone_validation::Mode::Reduced);
    let s = Scene::from_xml(&xml, "coupled.xml").expect("scene");
    let z = &s.inout.as_ref().expect("zones").zones[0];
    let surfzone_engine::zones::VelocityMode::Coupled(c) = &z.velocity else {
        panic!("a coupled inlet");
    };
    assert_eq!(c.z.len(), 16);
    assert!((c.z[0] - (c.swl - c.depth)).abs() < 1e-12 && (c.z[15] - (c.swl + 0.5 * c.depth)).abs() < 1e-12);
    assert_eq!(c.section.len(), 1);
    // u, w every dp from the back of the buffer to the plane; η there too and at the gauge.
    let (layers, dp) = (z.layers as usize, s.dp);
    assert_eq!(c.xi.len(), layers + 1);
    assert!(
        (c.xi[0] + layers as f64 * dp).abs() < 1e-12 && c.xi[layers] == 0.0,
        "{:?}",
        c.xi
    );
    let gauge = z.absorbing.expect("the coupled inlet absorbs").gauge_dist;
    assert_eq!(
        c.eta_xi.len(),
        layers + 2,
        "the buffer's points and the absorbing gauge"
    );
    assert_eq!(&c.eta_xi[..=layers], &c.xi[..], "η where u and w are");
    assert_eq!(c.eta_xi[layers + 1], gauge);
    let one = Scene::from_xml(&xml.replacen("<coupled ", r#"<coupled bufferpoints="1" "#, 1), "c.xml").expect("scene");
    let surfzone_engine::zones::VelocityMode::Coupled(c1) = &one.inout.as_ref().expect("zones").zones[0].velocity
    else {
        panic!("a coupled inlet");
    };
    assert_eq!(c1.xi, vec![0.0], "bufferpoints 1: the plane alone");
    let e = err(&xml.replacen("<coupled ", r#"<coupled bufferpoints="0" "#, 1));
    assert!(e.contains("bufferpoints"), "{e}");
    let e = err(&xml.replacen(r#"<imposevelocity mode="coupled">"#, r#"<imposevelocity mode="0">"#, 1));
    assert!(e.contains("coupled"), "{e}");
    let e = err(&xml.replacen(r#"zlevels="16""#, r#"zlevels="1""#, 1));
    assert!(e.contains("zlevels"), "{e}");
    let e = err(&xml.replacen(r#"depth="0.3" zlevels"#, r#"depth="-1" zlevels"#, 1));
    assert!(e.contains("depth"), "{e}");
    let e = err(&xml.replacen(r#"<coupled "#, r#"<coupled typo="1" "#, 1));
    assert!(e.contains("typo"), "{e}");
}

/// The validations' generated boxes write their SWL gauges as CSV under `surfzone run`, as the
/// flumes' do (DualSPHysics writes a gauge only with `<output value="true">`, so a box scene
/// saved with `--write-scene` and run by hand gave no gauge files before).
#[test]
fn generated_box_gauges_write_their_series() {
    use surfzone_service::scenes::open_box::BoxSea;
    use surfzone_validation::inout_box::box_xml;
    let sea = BoxSea::Regular {
        height: 0.05,
        period: 1.3,
    };
    let s = scene(&box_xml(0.015, sea, 1.0));
    assert_eq!(s.gauges.len(), 3, "three SWL gauges");
    for g in &s.gauges {
        assert!(g.timing.output && g.timing.output_dt > 0.0, "{g:?}");
    }
}

/// A zone given by particles (`<zone2d><particles mkfluid direction>`, as DualSPHysics's
/// `CaseWaves2D` gives its inlet): a column of fluid mk 1 drawn where the inlet's first buffer
/// layer goes makes the same zone, buffer and fluid as the bundled current's `<line>`; a mk
/// with no particles, or particles two layers thick, is refused naming the rule.
#[test]
fn a_zone_from_particles_equals_its_line() {
    let line = surfzone_tests::example_scene("inout_current.xml");
    let column = r#"<setmkfluid mk="1" /><drawline><point x="-0.02" y="0" z="0.02" /><point x="-0.02" y="0" z="0.40" /></drawline>
                    <setmkfluid mk="0" />"#;
    let inlet = r#"<line>
                            <point x="-0.01" z="0.02" />
                            <point2 x="-0.01" z="0.40" />
                            <direction x="1" z="0" />
                        </line>"#;
    assert!(line.contains(inlet), "the bundled scene's inlet");
    let drawn = line.replacen(r#"<setmkfluid mk="0" />"#, column, 1);
    let particles = drawn.replacen(inlet, r#"<particles mkfluid="1" direction="right" />"#, 1);
    let (a, b) = (scene(&line), scene(&particles));
    let (za, zb) = (&a.inout.as_ref().unwrap().zones[0], &b.inout.as_ref().unwrap().zones[0]);
    assert!(
        (za.origin - zb.origin).length() < 1e-12,
        "{:?} against {:?}",
        za.origin,
        zb.origin
    );
    assert_eq!((za.normal, za.tangents, za.layers), (zb.normal, zb.tangents, zb.layers));
    assert!((za.extent[0] - zb.extent[0]).abs() < 1e-12);
    let buffer = |s: &Scene| -> Vec<glam::DVec3> {
        (0..s.particles.len())
            .filter(|&i| s.particles.kind[i] == Kind::Buffer)
            .map(|i| s.particles.pos[i])
            .collect()
    };
    let (ba, bb) = (buffer(&a), buffer(&b));
    assert_eq!(ba.len(), bb.len());
    assert!(ba.iter().zip(&bb).all(|(p, q)| (*p - *q).length() < 1e-12));
    assert_eq!(a.n_fluid(), b.n_fluid(), "the column became the buffer's first layer");
    let e = err(&drawn.replacen(inlet, r#"<particles mkfluid="5" direction="right" />"#, 1));
    assert!(
        e.contains("mkfluid=\"5\"") && e.contains("no fluid particles of that mk"),
        "{e}"
    );
    let thick = drawn.replacen(
        column,
        &format!("{column}<setmkfluid mk=\"1\" /><drawline><point x=\"-0.04\" y=\"0\" z=\"0.02\" /><point x=\"-0.04\" y=\"0\" z=\"0.40\" /></drawline><setmkfluid mk=\"0\" />"),
        1,
    );
    let e = err(&thick.replacen(inlet, r#"<particles mkfluid="1" direction="right" />"#, 1));
    assert!(e.contains("one layer of them"), "{e}");
}

/// Found by `surfzone validate fuzz`: a zone whose opening ran to z = 1e300 made the reader
/// enumerate its buffer without end; it is refused, with the zone's place, before any buffer
/// particle is made.
#[test]
fn an_opening_too_large_for_its_buffer_is_refused() {
    let xml = surfzone_service::scenes::open_box::small_coupled_box(0.025, 1.0, 1.0);
    surfzone_engine::Scene::from_xml(&xml, "box.xml").expect("the box as it is");
    let at = xml.find("<point2 x=\"").expect("the zone's line");
    let z = at + xml[at..].find(" z=\"").expect("its z") + 4;
    let end = z + xml[z..].find('"').expect("the value's end");
    let huge = format!("{}1e300{}", &xml[..z], &xml[end..]);
    let start = std::time::Instant::now();
    let e = surfzone_engine::Scene::from_xml(&huge, "box.xml")
        .expect_err("refused")
        .to_string();
    assert!(e.contains("<inoutzone>") && e.contains("buffer particles"), "{e}");
    assert!(e.contains("box.xml:"), "no place: {e}");
    assert!(
        start.elapsed().as_secs_f64() < 5.0,
        "the refusal took {:?}",
        start.elapsed()
    );
}
