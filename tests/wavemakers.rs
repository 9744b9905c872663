//! Wavemakers from `<special><wavepaddles>`: a regular-wave piston moves its mk as Biesel's
//! stroke and the ramp say, on the CPU run, and bad wavemaker input is refused by name and line.

use surfzone_engine::Scene;
use surfzone_engine::motion::BodyTrack;
use surfzone_service::scenes::{Physics, still_tank};

/// A 2 m flume of still water 0.266 m deep with a piston (mkbound 1) near its left wall, driven
/// by `piston` (the body of `<piston>`).
fn flume(piston: &str) -> String {
    flume_with("piston", piston)
}

/// The same flume, its wavemaker element named `tag` (`piston`, `piston_spectrum`).
fn flume_with(tag: &str, piston: &str) -> String {
    let paddle = r#"                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.04" y="-1" z="0.02" />
                        <size x="0.04" y="2" z="0.4" />
                    </drawbox>
                    <setmkfluid mk="0" />"#;
    let motion = r#"        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
    </casedef>"#;
    let special = format!(
        "<execution>\n        <special>\n            <wavepaddles>\n                <{tag}>\n{piston}\n                </{tag}>\n            </wavepaddles>\n        </special>"
    );
    // TimeMax 6 s (the timeline ends there); the run test stops at 0.2 s.
    let xml = still_tank(0.266, 2.0, 0.02, None, &Physics::default(), 6.0, 0.1);
    assert!(xml.contains("<setmkfluid mk=\"0\" />") && xml.contains("<execution>"));
    xml.replacen("                    <setmkfluid mk=\"0\" />", paddle, 1)
        .replacen("    </casedef>", motion, 1)
        .replacen("<execution>", &special, 1)
}

/// Each particle's initial position, by id.
fn start_positions(scene: &Scene) -> std::collections::HashMap<u32, glam::DVec3> {
    scene
        .particles
        .idp
        .iter()
        .zip(&scene.particles.pos)
        .map(|(i, x)| (*i, *x))
        .collect()
}

/// (id, displacement from its initial position) of every particle of mk `mk`.
fn displacements(scene: &Scene, p: &surfzone_engine::particles::Particles, mk: u16) -> Vec<(u32, glam::DVec3)> {
    let start = start_positions(scene);
    (0..p.len())
        .filter(|&i| p.mk[i] == mk)
        .map(|i| (p.idp[i], p.pos[i] - start[&p.idp[i]]))
        .collect()
}

const PISTON: &str = r#"                    <mkbound value="1" />
                    <start value="0" />
                    <duration value="0" />
                    <depth value="0.266" />
                    <pistondir x="1" y="0" z="0" />
                    <waveorder value="1" />
                    <waveheight value="0.1" />
                    <waveperiod value="1.3" />
                    <gainstroke value="1" />
                    <phase value="0" />
                    <ramp value="2" />"#;

/// wave_checks.md: d = 0.266 m, T = 1.3 s, H = 0.1 m → stroke S = 0.113686 m. After a ramp of
/// two periods the piston is at +S/2 a quarter period later, at rest at the start, and its
/// velocity is the derivative of its position.
#[test]
fn piston_follows_biesel_and_the_ramp() {
    let scene = Scene::from_xml(&flume(PISTON), "flume.xml").expect("scene");
    let body = &BodyTrack::of_scene(&scene).expect("bodies")[0];
    let t = |periods: f64| periods * 1.3;
    let x = |tt: f64| body.timeline.displacement(tt).x;
    assert!((x(t(2.25)) - 0.113686 / 2.0).abs() < 1e-6, "x = {}", x(t(2.25)));
    assert!((x(t(3.75)) + 0.113686 / 2.0).abs() < 1e-6);
    assert!(x(1e-4).abs() < 1e-9 && body.timeline.velocity(1e-4).x.abs() < 1e-4);
    for tt in [0.3, 1.0, 2.0, 3.1, 4.0] {
        let h = 1e-6;
        let fd = (x(tt + h) - x(tt - h)) / (2.0 * h);
        assert!((body.timeline.velocity(tt).x - fd).abs() < 1e-6, "t = {tt}");
        assert_eq!(body.timeline.displacement(tt).z, 0.0);
    }
}

/// The CPU run moves the piston's particles by the timeline's displacement, and nothing else.
#[test]
fn a_run_moves_the_piston_particles() {
    let scene = Scene::from_xml(&flume(PISTON), "flume.xml").expect("scene");
    let mk = scene.mk_of_mkbound(1).expect("piston mk");
    let body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    let mut sim = surfzone_engine::Simulation::new(&scene).expect("sim");
    while sim.time() < 0.2 {
        sim.step().expect("step");
    }
    let t = sim.time();
    let want = body.timeline.displacement(t);
    assert!(want.x > 1e-4, "the piston has moved by t = {t}: {want}");
    let moved = displacements(&scene, sim.particles(), mk);
    assert!(!moved.is_empty());
    for (id, d) in moved {
        assert!((d - want).length() < 1e-9, "particle {id}: {d} vs {want}");
    }
}

/// Refused with the element named: a piston whose mk has no motion object, wavemakers and
/// options not implemented yet, a flap with a pistondir or without its hinge axis (or, in 2D,
/// one not along y), an order other than 1 or 2, a non-positive height.
#[test]
fn bad_wavemakers_are_errors() {
    let err = |xml: String| Scene::from_xml(&xml, "flume.xml").expect_err("refused").to_string();
    let no_object = flume(PISTON).replace(
        "            <objreal ref=\"1\">\n                <begin mov=\"1\" start=\"0\" />\n                <mvnull id=\"1\" />\n            </objreal>\n",
        "",
    );
    assert!(!no_object.contains("objreal"));
    let e = err(no_object);
    assert!(e.contains("no <objreal ref=\"1\">"), "{e}");
    assert!(e.starts_with("flume.xml:"), "{e}");
    let e = err(flume(&format!(
        "{PISTON}\n<savemotion xpos=\"0\" zpos=\"-0.1\" timedt=\"-1\" />"
    )));
    assert!(e.contains("timedt must be > 0"), "{e}");
    // A solitary piston takes no period: a regular piston's elements are named, each.
    let e = err(flume(PISTON)
        .replace("<piston>", "<piston_solitary>")
        .replace("</piston>", "</piston_solitary>"));
    assert!(
        e.contains("<waveperiod> is not supported inside <piston_solitary>")
            && e.contains("<ramp> is not supported inside <piston_solitary>"),
        "{e}"
    );
    // A flap turns about its hinge: no pistondir, and a hinge axis is required.
    let e = err(flume(PISTON)
        .replace("<piston>", "<flap>")
        .replace("</piston>", "</flap>"));
    assert!(
        e.contains("<pistondir> inside <flap> is a DualSPHysics feature surfzone does not implement yet"),
        "{e}"
    );
    let e = err(flume_with(
        "flap",
        &FLAP.replace("<flapaxis1 x=\"0.06\" y=\"1\" z=\"0.01\" />", ""),
    ));
    assert!(e.contains("<flapaxis1>"), "{e}");
    let e = err(flume_with(
        "flap",
        &FLAP.replace("y=\"1\" z=\"0.01\"", "y=\"0\" z=\"1\""),
    ));
    assert!(e.contains("must lie along y"), "{e}");
    let e = err(flume(
        &PISTON.replace("<waveorder value=\"1\" />", "<waveorder value=\"3\" />"),
    ));
    assert!(e.contains("must be 1 or 2"), "{e}");
    let e = err(flume(
        &PISTON.replace("<waveheight value=\"0.1\" />", "<waveheight value=\"-0.1\" />"),
    ));
    assert!(e.contains("<waveheight> must be > 0"), "{e}");
    let e = err(flume(&PISTON.replace("<ramp value=\"2\" />", "<ramps value=\"2\" />")));
    assert!(e.contains("<ramps>"), "{e}");
}

const SPECTRUM: &str = r#"                    <mkbound value="1" />
                    <depth value="0.266" />
                    <pistondir x="1" y="0" z="0" />
                    <spectrum value="jonswap" />
                    <discretization value="regular" />
                    <waveorder value="1" />
                    <waveheight value="0.05" />
                    <waveperiod value="1.5" />
                    <peakcoef value="3.3" />
                    <waves value="40" />
                    <randomseed value="5" />
                    <serieini value="0" autofit="true" />
                    <ramptime value="0" />"#;

/// An irregular piston (`<piston_spectrum>`, JONSWAP Hs 0.05 m, Tp 1.5 s, 40 regular bins):
/// the components carry Hs (1e-6, the band integral's accuracy); autofit starts the paddle at a
/// zero crossing, so its displacement is the plain sum of the components' Biesel strokes
/// (1e-9 m); and the theoretical elevation at the paddle has the variance m0 over the repeat
/// period 1/Δf of the bins, where every difference-frequency cross term integrates to zero (the
/// sum-frequency terms leave about 1 %, so 2 % on Hm0).
#[test]
fn piston_spectrum_makes_the_sea_of_its_components() {
    use surfzone_engine::scene::wavepaddles_xml::PaddleSea;
    let scene = Scene::from_xml(&flume_with("piston_spectrum", SPECTRUM), "flume.xml").expect("scene");
    let def = &scene.wave_paddles[0];
    let PaddleSea::Irregular { sea, .. } = &def.sea else {
        panic!("not an irregular sea: {:?}", def.sea)
    };
    assert_eq!(sea.components.len(), 40);
    assert!((4.0 * sea.m0().sqrt() / 0.05 - 1.0).abs() < 1e-6);
    let body = &BodyTrack::of_scene(&scene).expect("bodies")[0];
    let strokes = sea.paddle_amplitudes(surfzone_engine::waves::Paddle::Piston, 9.81);
    for t in [0.0, 0.7, 3.3, 5.9] {
        let want: f64 = sea
            .components
            .iter()
            .zip(&strokes)
            .map(|(c, a)| a * (c.omega * t + c.phase).sin())
            .sum();
        let got = body.timeline.displacement(t).x;
        assert!((got - want).abs() < 1e-9, "t = {t}: {got} vs {want}");
    }
    let df = sea.components[1].f - sea.components[0].f;
    let (period, n) = (1.0 / df, 20_000);
    let var = (0..n)
        .map(|i| def.eta(0.0, (i as f64 + 0.5) * period / n as f64).powi(2))
        .sum::<f64>()
        / n as f64;
    let hm0 = 4.0 * var.sqrt();
    assert!((hm0 / 0.05 - 1.0).abs() < 0.02, "Hm0 of the series {hm0}");
}

/// `<piston_spectrum>` at waveorder 2 (the sea above): the paddle adds one harmonic per pair of
/// components whose difference frequency is in [fp/10, fmin), at that difference frequency, to
/// the first-order motion (the timeline is their sum, measured from the start, to 1e-9 m); the
/// 2nd-order elevation adds the bound long waves, a set-down under the groups: it is
/// anti-correlated (below −0.95) with the groups' energy, the difference-frequency part of η₁²,
/// and averages to zero over the repeat period. AWAS's target follows the paddle's order.
#[test]
fn piston_spectrum_second_order_adds_bound_long_waves() {
    use surfzone_engine::scene::wavepaddles_xml::PaddleSea;
    let body = SPECTRUM.replace("<waveorder value=\"1\" />", "<waveorder value=\"2\" />");
    let scene = Scene::from_xml(&flume_with("piston_spectrum", &body), "flume.xml").expect("scene");
    let def = &scene.wave_paddles[0];
    let PaddleSea::Irregular { sea, order } = &def.sea else {
        panic!("not an irregular sea: {:?}", def.sea)
    };
    assert_eq!(*order, 2);
    let n = sea.components.len();
    let fmin = sea.band.0;
    let expected = (0..n)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            let df = sea.components[i].f - sea.components[j].f;
            df >= 0.1 / 1.5 && df < fmin
        })
        .count();
    assert!(expected > 100, "{expected} pairs");
    assert_eq!(sea.bound.len(), expected);
    let h = &def.motion.harmonics;
    assert_eq!(h.len(), n + expected);
    for (p, hm) in sea.bound.iter().zip(&h[n..]) {
        assert!((hm.omega - p.omega).abs() < 1e-12 && hm.omega < std::f64::consts::TAU * fmin);
    }
    let x = |t: f64| -> f64 { h.iter().map(|c| c.amplitude * (c.omega * t + c.phase).sin()).sum() };
    let track = &BodyTrack::of_scene(&scene).expect("bodies")[0];
    for t in [0.0, 0.7, 3.3, 5.9] {
        let got = track.timeline.displacement(t).x;
        assert!((got - (x(t) - x(0.0))).abs() < 1e-9, "t = {t}: {got}");
    }
    // The long waves against the groups' energy, over the repeat period 1/Δf.
    let df = sea.components[1].f - sea.components[0].f;
    let (period, m) = (1.0 / df, 4000);
    let (mut sb, mut sg, mut sbb, mut sgg, mut sbg, mut mean) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..m {
        let t = (i as f64 + 0.5) * period / m as f64;
        let b = def.eta_of_order(0.0, t, 2) - def.eta_of_order(0.0, t, 1);
        assert!((b - sea.eta_bound(0.0, t)).abs() < 1e-12);
        let groups: f64 = sea
            .bound
            .iter()
            .map(|p| {
                let (a, c) = (&sea.components[p.hi], &sea.components[p.lo]);
                a.amplitude * c.amplitude * (p.omega * t + a.phase - c.phase).cos()
            })
            .sum();
        (sb, sg, sbb, sgg, sbg, mean) = (
            sb + b,
            sg + groups,
            sbb + b * b,
            sgg + groups * groups,
            sbg + b * groups,
            mean + b,
        );
    }
    let mf = m as f64;
    let corr = (sbg / mf - sb * sg / (mf * mf))
        / ((sbb / mf - (sb / mf).powi(2)).sqrt() * (sgg / mf - (sg / mf).powi(2)).sqrt());
    let rms = (sbb / mf).sqrt();
    assert!(corr < -0.95, "correlation with the groups {corr}");
    assert!((mean / mf).abs() < 1e-6 * rms.max(1e-12) + 1e-12, "mean {}", mean / mf);
    assert!(rms > 1e-5 && rms < 0.05 * 0.05, "bound wave rms {rms} m");
    // AWAS over a 2nd-order sea: its target includes the bound waves unless told otherwise.
    let awas = format!("{body}\n<awas_zsurf>\n<swl value=\"0.27\" />\n<gaugex valuedp=\"5\" />\n</awas_zsurf>");
    let scene = Scene::from_xml(&flume_with("piston_spectrum", &awas), "flume.xml").expect("scene");
    assert_eq!(scene.wave_paddles[0].awas.as_ref().map(|a| a.order), Some(2));
}

/// Irregular wavemaker input refused with the element named: an unknown spectrum or
/// discretisation (listing the valid ones), 2nd order for a flap (not implemented, and said so)
/// or over too many components, a typo, a negative
/// `calcserielength` timemax; the seed's `saveseriwaves` read with a warning.
#[test]
fn bad_spectrum_wavemakers_are_errors() {
    let err = |body: String| match Scene::from_xml(&flume_with("piston_spectrum", &body), "flume.xml") {
        Ok(_) => panic!("accepted: {body}"),
        Err(e) => e.to_string(),
    };
    let e = err(SPECTRUM.replace("\"jonswap\"", "\"jonswop\""));
    assert!(e.contains("jonswop") && e.contains("pierson-moskowitz"), "{e}");
    let e = err(SPECTRUM.replace("\"regular\"", "\"stretchd\""));
    assert!(e.contains("cosstretched"), "{e}");
    let flap = match Scene::from_xml(
        &flume_with(
            "flap_spectrum",
            &SPECTRUM
                .replace(
                    "<pistondir x=\"1\" y=\"0\" z=\"0\" />",
                    "<flapaxis0 x=\"0.06\" y=\"0\" z=\"0.01\" />\n<flapaxis1 x=\"0.06\" y=\"1\" z=\"0.01\" />",
                )
                .replace("<waveorder value=\"1\" />", "<waveorder value=\"2\" />"),
        ),
        "flume.xml",
    ) {
        Ok(_) => panic!("2nd-order flap spectrum accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        flap.contains("bound long waves") && flap.contains("pistons only"),
        "{flap}"
    );
    let many = SPECTRUM
        .replace("<waveorder value=\"1\" />", "<waveorder value=\"2\" />")
        .replace("<waves value=\"40\" />", "<waves value=\"2500\" />");
    let e = err(many);
    assert!(e.contains("at most 2000 <waves>"), "{e}");
    let e = err(SPECTRUM.replace("<waves value=\"40\" />", "<wave value=\"40\" />"));
    assert!(e.contains("<wave>") && e.contains("waves"), "{e}");
    // The seed's spelling is read as DualSPHysics's name, with a warning naming the line.
    let seed = flume_with(
        "piston_spectrum",
        &format!("{SPECTRUM}\n<saveseriwaves timemin=\"0\" timemax=\"10\" xpos=\"0\" />"),
    );
    let scene = Scene::from_xml(&seed, "flume.xml").expect("alias accepted");
    assert!(scene.wave_paddles[0].save_serie_waves.is_some());
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("flume.xml:") && w.contains("<saveseriewaves>")),
        "{:?}",
        scene.warnings
    );
    let e = err(format!("{SPECTRUM}\n<calcserielength timemax=\"-10\" />"));
    assert!(e.contains("<calcserielength> timemax must be > 0"), "{e}");
}

/// `PISTON` with `<awas_zsurf>` from 0.5 s (swl 0.27 m, gauge 5 dp in front, acceleration limit
/// `limit`).
fn awas_piston(limit: f64, extra: &str) -> String {
    awas_piston_from(0.5, limit, extra)
}

/// [`awas_piston`] with AWAS from `start` seconds.
fn awas_piston_from(start: f64, limit: f64, extra: &str) -> String {
    format!(
        "{PISTON}\n<awas_zsurf>\n<startawas value=\"{start}\" />\n<swl value=\"0.27\" />\n<elevation value=\"1\" />\n<gaugex valuedp=\"5\" />\n<limitace value=\"{limit}\" />\n<savedata value=\"1\" />\n{extra}</awas_zsurf>"
    )
}

/// AWAS's update rule on a synthetic measurement: after a still-water reading at the swl (the
/// calibration), with the surface at the target plus 1 cm (a reflected crest), the paddle's
/// velocity is the target's minus sqrt(g/d)·0.01 from the second update after startawas on
/// (the first starts the clock), and the correction's displacement is the
/// trapezoid integral of that (1e-12); before startawas nothing changes; with limitace the total
/// acceleration stays within limitace·(S/2)ω².
#[test]
fn awas_absorbs_what_exceeds_the_target() {
    let scene = Scene::from_xml(&flume(&awas_piston(0.0, "")), "flume.xml").expect("scene");
    let mut body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    let def = scene.wave_paddles[0].clone();
    let du = -(9.81f64 / 0.266).sqrt() * 0.01;
    let gauge_x = |b: &BodyTrack, t: f64| match b.awas.as_ref().expect("awas").gauge(b.displacement_at(t).x) {
        surfzone_engine::gauges::GaugeKind::Swl { point0, .. } => point0.x,
        other => panic!("not an SWL line: {other:?}"),
    };
    // Front of the piston at rest: x = 0.08 (the box 0.04 .. 0.08); the gauge 5 dp = 0.1 m on.
    assert!(
        (gauge_x(&body, 0.0) - 0.18).abs() < 1e-9,
        "gauge at {}",
        gauge_x(&body, 0.0)
    );
    let dt = 1e-3;
    // The first measurement calibrates the gauge: still water at the swl.
    body.awas_update(0.0, Some(0.27));
    assert_eq!(body.awas.as_ref().and_then(|a| a.bias()), Some(0.0));
    let mut t = 0.0;
    while t < 0.5 - 1e-12 {
        let target = def.eta_of_order(gauge_x(&body, t) - 0.08, t, 1);
        body.awas_update(t, Some(0.27 + target + 0.01));
        t += dt;
    }
    assert_eq!(
        body.displacement_at(t),
        body.timeline.displacement(t),
        "before startawas"
    );
    for k in 0..100 {
        let target = def.eta_of_order(gauge_x(&body, t) - 0.08, t, 1);
        body.awas_update(t, Some(0.27 + target + 0.01));
        let dv = body.velocity_at(t).x - body.timeline.velocity(t).x;
        let want = if k == 0 { 0.0 } else { du };
        assert!((dv - want).abs() < 1e-12, "step {k}: correction {dv} vs {want}");
        t += dt;
    }
    // The first update at or after 0.5 s starts the clock; then ΔU rises from 0 to du over
    // the first interval (trapezoid: half of it) and stays for 98 more.
    let off = body.displacement_at(t - dt).x - body.timeline.displacement(t - dt).x;
    assert!((off - 98.5 * dt * du).abs() < 1e-12, "offset {off}");

    let scene = Scene::from_xml(&flume(&awas_piston(2.0, "")), "flume.xml").expect("scene");
    let mut body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    let w = surfzone_engine::waves::RegularWave::new(0.266, 1.3, 0.1, 9.81);
    let ace_max = 2.0 * 0.5 * w.stroke(surfzone_engine::waves::Paddle::Piston) * w.omega * w.omega;
    body.awas_update(0.0, Some(0.27));
    let mut t = 0.6;
    let mut u_prev: Option<f64> = None;
    for _ in 0..50 {
        // A 10 cm jump of the surface asks for a velocity change far past the limit.
        body.awas_update(t, Some(0.37));
        let u = body.velocity_at(t).x;
        if let Some(p) = u_prev {
            assert!(
                ((u - p) / dt).abs() <= ace_max * (1.0 + 1e-9),
                "acceleration {}",
                (u - p) / dt
            );
        }
        u_prev = Some(u);
        t += dt;
    }
    let log = &body.awas.as_ref().expect("awas").log;
    assert!(log.iter().skip(1).all(|s| s.limited), "the limit acted");
}

/// A CPU run with AWAS keeps the paddle's particles on the corrected motion (timeline plus
/// the absorption's correction), and bad AWAS input is refused by name.
#[test]
fn awas_runs_and_bad_awas_is_refused() {
    let scene = Scene::from_xml(&flume(&awas_piston(2.0, "")), "flume.xml").expect("scene");
    let mk = scene.mk_of_mkbound(1).expect("piston mk");
    let mut sim = surfzone_engine::Simulation::new(&scene).expect("sim");
    while sim.time() < 0.7 {
        sim.step().expect("step");
    }
    let logs = surfzone_engine::Backend::awas_logs(&sim);
    assert_eq!(logs.len(), 1);
    assert!(!logs[0].1.is_empty() && logs[0].1[0].time >= 0.5);
    let last = *logs[0].1.last().expect("sample");
    let body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    let want = body.timeline.displacement(sim.time()).x + last.offset + last.du * (sim.time() - last.time);
    let moved = displacements(&scene, sim.particles(), mk);
    for (id, d) in moved {
        assert!((d.x - want).abs() < 1e-9, "particle {id}: {} vs {want}", d.x);
    }
    let err = |xml: String| match Scene::from_xml(&xml, "flume.xml") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    let e = err(flume(
        &awas_piston(2.0, "<gaugex value=\"0.1\" />\n")
            .replace("<gaugex valuedp=\"5\" />\n", "")
            .replace("<gaugex value=\"0.1\" />", "<gaugex value=\"0.1\" valuedp=\"5\" />"),
    ));
    assert!(e.contains("exactly one of value"), "{e}");
    let e = err(flume(&awas_piston(2.0, "").replace("<swl value=\"0.27\" />\n", "")));
    assert!(e.contains("<swl>"), "{e}");
    let e = err(flume(&awas_piston(2.0, "<gaugexx value=\"1\" />\n")));
    assert!(e.contains("gaugexx"), "{e}");
    let e = err(flume(&awas_piston(2.0, "").replace(
        "<pistondir x=\"1\" y=\"0\" z=\"0\" />",
        "<pistondir x=\"-1\" y=\"0\" z=\"0\" />",
    )));
    assert!(e.contains("+x"), "{e}");
}

/// On the GPU backend the piston moves the same way (many steps per submission, the motion
/// table interpolated on the device): its particles within f32 rounding of the timeline's
/// displacement (the bound of the paddle parity test: steps · ε · 2h).
#[test]
fn the_gpu_moves_the_piston_too() {
    gpu_follows_the_timeline(&flume(PISTON));
}

/// The irregular piston on the GPU: the same motion-table path, a sum of 40 harmonics sampled
/// on the host, the same bound.
#[test]
fn the_gpu_moves_the_irregular_piston_too() {
    gpu_follows_the_timeline(&flume_with("piston_spectrum", SPECTRUM));
}

/// Runs `xml` on the GPU to 0.2 s and holds the piston's particles to the timeline's
/// displacement within steps · ε · 2h.
fn gpu_follows_the_timeline(xml: &str) {
    use surfzone_engine::Backend;
    let scene = Scene::from_xml(xml, "flume.xml").expect("scene");
    let Some(mut g) = surfzone_tests::gpu_or_skip(&scene) else {
        return;
    };
    let mk = scene.mk_of_mkbound(1).expect("piston mk");
    let body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    g.advance(0.2).expect("gpu run");
    let want = body.timeline.displacement(g.time());
    let bound = g.steps() as f64 * f32::EPSILON as f64 * g.grid().cell;
    let moved = displacements(&scene, g.particles().expect("download"), mk);
    let worst = moved.iter().fold(0f64, |m, (_, d)| m.max((*d - want).length()));
    assert!(want.x.abs() > 1e-4 && !moved.is_empty(), "the piston has moved: {want}");
    assert!(
        worst <= bound,
        "piston particles {worst:.2e} m off the timeline (bound {bound:.1e})"
    );
}

/// AWAS on the GPU (one step per submission, the gauge reduced on the device): from startawas
/// (here 0.2 s) to 0.4 s the correction follows the CPU's. Both measure the same flow in f32
/// with different summation orders, a relative 1e-6 per sum that the flow amplifies a little;
/// the bound, 2 % of the largest correction velocity plus 1e-5 m/s, is far below the correction
/// itself (a device without the update would differ by all of it).
#[test]
fn awas_on_the_gpu_follows_the_cpu() {
    use surfzone_engine::Backend;
    let scene = Scene::from_xml(&flume(&awas_piston_from(0.2, 2.0, "")), "flume.xml").expect("scene");
    let Some(mut g) = surfzone_tests::gpu_or_skip(&scene) else {
        return;
    };
    let mut c = surfzone_engine::Simulation::new(&scene).expect("sim");
    c.advance(0.4).expect("cpu");
    g.advance(0.4).expect("gpu");
    assert_eq!(c.steps(), g.steps());
    let (lc, lg) = (c.awas_logs()[0].1.to_vec(), g.awas_logs()[0].1.to_vec());
    assert_eq!(lc.len(), lg.len());
    let du_max = lc.iter().fold(0f64, |m, s| m.max(s.du.abs()));
    let gap = lc.iter().zip(&lg).fold(0f64, |m, (a, b)| m.max((a.du - b.du).abs()));
    eprintln!(
        "AWAS correction: largest {du_max:.3e} m/s, CPU-GPU gap {gap:.3e} m/s over {} updates",
        lc.len()
    );
    assert!(du_max > 1e-4, "the correction acted");
    assert!(
        gap <= 0.02 * du_max + 1e-5,
        "GPU correction {gap:.2e} m/s from the CPU's"
    );
}

const FLAP: &str = r#"                    <mkbound value="1" />
                    <start value="0" />
                    <duration value="0" />
                    <depth value="0.266" />
                    <variabledraft value="0" />
                    <flapaxis0 x="0.06" y="0" z="0.01" />
                    <flapaxis1 x="0.06" y="1" z="0.01" />
                    <waveorder value="1" />
                    <waveheight value="0.05" />
                    <waveperiod value="1.3" />
                    <gainstroke value="1" />
                    <phase value="0" />
                    <ramp value="0.2" />"#;

/// A flap hinged on the bed: after its ramp its stroke at the still water level swings ±S/2
/// (Biesel's flap transfer function), its angle is atan(X/d), and a CPU run turns its particles
/// rigidly about the hinge: each keeps its distance to the axis and has turned by the body's
/// angle (1e-9), with velocity ω × r.
#[test]
fn flap_turns_about_its_hinge() {
    use surfzone_engine::waves::{Paddle, RegularWave};
    let scene = Scene::from_xml(&flume_with("flap", FLAP), "flume.xml").expect("scene");
    let body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    let w = RegularWave::new(0.266, 1.3, 0.05, 9.81);
    let half = 0.5 * w.stroke(Paddle::Flap { hinge: 0.0 });
    // sin(ωτ) = 1 a quarter period after the ramp (0.2 T).
    let tq = 1.3 * (1.0 + 0.25);
    let (x, v) = body.stroke_at(tq);
    assert!((x - half).abs() < 1e-9 && v.abs() < 1e-9, "stroke {x} vs {half}");
    let (theta, _) = body.angle_at(tq).expect("a flap");
    assert!((theta - (half / 0.266).atan()).abs() < 1e-12);
    assert_eq!(body.displacement_at(tq), glam::DVec3::ZERO);

    let mk = scene.mk_of_mkbound(1).expect("flap mk");
    let mut sim = surfzone_engine::Simulation::new(&scene).expect("sim");
    while sim.time() < 0.3 {
        sim.step().expect("step");
    }
    let t = sim.time();
    let (theta, omega) = body.angle_at(t).expect("a flap");
    assert!(theta.abs() > 1e-3, "the flap has turned by t = {t}: {theta}");
    let start = start_positions(&scene);
    let hinge = glam::DVec3::new(0.06, 0.0, 0.01);
    let p = sim.particles();
    let mut n = 0;
    for i in (0..p.len()).filter(|&i| p.mk[i] == mk) {
        let (a, b) = (start[&p.idp[i]] - hinge, p.pos[i] - hinge);
        assert!((a.length() - b.length()).abs() < 1e-9, "distance to the hinge changed");
        if a.length() > 0.05 {
            // Turning about +y by θ: x' = x cos θ + z sin θ, z' = −x sin θ + z cos θ.
            let (s, c) = theta.sin_cos();
            let want = glam::DVec3::new(a.x * c + a.z * s, 0.0, -a.x * s + a.z * c);
            assert!((b - want).length() < 1e-9, "particle {} off the rotation", p.idp[i]);
            let vel = glam::DVec3::Y.cross(b) * omega;
            assert!((p.vel[i].as_dvec3() - vel).length() < 1e-6, "velocity");
            n += 1;
        }
    }
    assert!(n > 10);
}

/// On the GPU the flap turns the same way (angle and angular velocity in the motion table,
/// Rodrigues's rotation on the device): particles within the f32 rounding of a rotation per
/// half step, 2·steps·ε·|r| with |r| ≤ 0.45 m, of the CPU's.
#[test]
fn the_gpu_turns_the_flap_too() {
    use surfzone_engine::Backend;
    let scene = Scene::from_xml(&flume_with("flap", FLAP), "flume.xml").expect("scene");
    let Some(mut g) = surfzone_tests::gpu_or_skip(&scene) else {
        return;
    };
    let mut c = surfzone_engine::Simulation::new(&scene).expect("sim");
    c.advance(0.3).expect("cpu");
    g.advance(0.3).expect("gpu");
    assert_eq!(c.steps(), g.steps());
    let mk = scene.mk_of_mkbound(1).expect("flap mk");
    let pc = c.particles().clone();
    let pg = g.particles().expect("download").clone();
    let ig: std::collections::HashMap<u32, usize> = pg.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let (mut dx, mut dv, mut vmax) = (0f64, 0f64, 0f64);
    for i in (0..pc.len()).filter(|&i| pc.mk[i] == mk) {
        let j = ig[&pc.idp[i]];
        dx = dx.max((pc.pos[i] - pg.pos[j]).length());
        dv = dv.max((pc.vel[i] - pg.vel[j]).length() as f64);
        vmax = vmax.max(pc.vel[i].length() as f64);
    }
    let bound = 2.0 * c.steps() as f64 * f32::EPSILON as f64 * 0.45;
    eprintln!("flap: position gap {dx:.2e} m (bound {bound:.1e}), velocity gap {dv:.2e} (max {vmax:.3})");
    assert!(vmax > 1e-3, "the flap moves");
    assert!(dx <= bound, "flap particles {dx:.2e} m from the CPU's");
    assert!(dv <= 1e-4 * vmax, "flap velocity differs by {dv:.2e}");
}

/// With mDBC (`Boundary` 2) a flap's ghost vectors turn with it: on the CPU by the body's angle
/// (a rotation about +y by θ), on the GPU to the CPU's vectors, both within the f32 rounding of
/// one rotation per half step, 2·steps·ε of |g| (the vectors are stored in f32); and the two
/// backends' walls get the same densities.
#[test]
fn mdbc_ghost_vectors_turn_with_the_flap() {
    use surfzone_engine::Backend;
    let xml = flume_with("flap", FLAP).replacen(
        r#"<parameter key="Boundary" value="1" />"#,
        r#"<parameter key="Boundary" value="2" />"#,
        1,
    );
    let scene = Scene::from_xml(&xml, "flume.xml").expect("scene");
    let body = BodyTrack::of_scene(&scene).expect("bodies")[0].clone();
    let mk = scene.mk_of_mkbound(1).expect("flap mk");
    let mut c = surfzone_engine::Simulation::new(&scene).expect("sim");
    c.advance(0.15).expect("cpu");
    let bound = 2.0 * c.steps() as f64 * f32::EPSILON as f64;
    let (theta, _) = body.angle_at(c.time()).expect("a flap");
    eprintln!("flap angle {theta:.3e} rad at {} s", c.time());
    assert!(theta.abs() > 1e-3, "the flap has turned: {theta}");
    let q = glam::DQuat::from_axis_angle(glam::DVec3::Y, theta);
    let flap_ids: Vec<u32> = (0..scene.particles.len())
        .filter(|&i| scene.particles.mk[i] == mk)
        .map(|i| scene.particles.idp[i])
        .collect();
    let mut turned = 0;
    for &id in &flap_ids {
        let g0 = scene.bound_normals[id as usize].as_dvec3();
        let g = c.ghost_vectors()[id as usize].as_dvec3();
        assert!(
            (g - q * g0).length() <= bound * g0.length(),
            "ghost of {id}: {g} vs {}",
            q * g0
        );
        turned += usize::from(g0 != glam::DVec3::ZERO);
    }
    assert!(turned > 20, "{turned} flap particles with ghosts");
    let Some(mut g) = surfzone_tests::gpu_or_skip(&scene) else {
        return;
    };
    g.advance(0.15).expect("gpu");
    let gg = g.ghost_vectors().expect("ghost download");
    let mut gap = 0f64;
    for &id in &flap_ids {
        let (a, b) = (c.ghost_vectors()[id as usize], gg[id as usize]);
        gap = gap.max(((a - b).length() / a.length().max(1e-30)) as f64);
    }
    let pc = c.particles().clone();
    let pg = g.particles().expect("download").clone();
    let ig: std::collections::HashMap<u32, usize> = pg.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let drho = (0..pc.len())
        .filter(|&i| !pc.kind[i].is_fluid())
        .map(|i| (pc.rho[i] - pg.rho[ig[&pc.idp[i]]]).abs())
        .fold(0f32, f32::max);
    eprintln!("mDBC flap: ghost gap {gap:.2e} relative (bound {bound:.1e}), wall density gap {drho:.2e} kg/m³");
    assert!(gap <= bound, "GPU ghost vectors {gap:.2e} from the CPU's");
    // The CPU–GPU density bound of tests/mdbc.rs (1e-5 relative).
    assert!(drho < 0.01, "wall density gap {drho}");
}

/// `<savemotion periods periodsteps>` (_FmtXML_WavePaddles.xml): the span and the step in wave
/// periods.
#[test]
fn savemotion_in_wave_periods() {
    let s = Scene::from_xml(
        &flume(&format!(
            "{PISTON}\n<savemotion periods=\"3\" periodsteps=\"40\" xpos=\"0.5\" />"
        )),
        "flume.xml",
    )
    .expect("scene");
    let p = &s.wave_paddles[0];
    let t = match &p.sea {
        surfzone_engine::wavemakers::paddle::PaddleSea::Regular { wave, .. } => 2.0 * std::f64::consts::PI / wave.omega,
        _ => panic!("a regular piston"),
    };
    let m = &p.save_motion[0];
    assert!((m.time.unwrap() - 3.0 * t).abs() < 1e-12 && (m.dt.unwrap() - t / 40.0).abs() < 1e-12);
}

/// DualSPHysics 4's `<fixeddepth>` (an elevated piston): 0 leaves it off, with a warning.
#[test]
fn fixeddepth_zero_is_accepted_with_a_warning() {
    let with = |v: &str| flume(&format!("{PISTON}\n<fixeddepth value=\"{v}\" />"));
    let s = Scene::from_xml(&with("0"), "flume.xml").expect("scene");
    assert!(s.warnings.iter().any(|w| w.contains("fixeddepth")), "{:?}", s.warnings);
    let e = Scene::from_xml(&with("0.1"), "flume.xml")
        .expect_err("refused")
        .to_string();
    assert!(e.contains("elevated piston"), "{e}");
}

/// `piston_focused`: the components crest together at xf (their linear sum there peaks at
/// Σ a, half the most probable highest of 1000 waves, Hs √(ln 1000 / 2) / 2), and nowhere
/// else along the flume as high.
#[test]
fn focused_components_crest_together_at_xf() {
    let focused = r#"                    <mkbound value="1" />
                    <depth value="0.266" />
                    <spectrum value="jonswap" />
                    <discretization value="regular" />
                    <waves value="40" />
                    <waveheight value="0.04" />
                    <waveperiod value="1.2" />
                    <xf value="2.5" />
                    <fphase value="0" />
                    <maxwaveh nwaves="1000" />
                    <fmovtime value="20" />"#;
    let s = Scene::from_xml(&flume_with("piston_focused", focused), "flume.xml").expect("scene");
    let surfzone_engine::wavemakers::paddle::PaddleSea::Irregular { sea, .. } = &s.wave_paddles[0].sea else {
        panic!("an irregular sea");
    };
    let crest = 0.5 * 0.04 * (1000f64.ln() / 2.0).sqrt();
    let sum: f64 = sea.components.iter().map(|c| c.amplitude).sum();
    assert!((sum - crest).abs() < 1e-12, "{sum} vs {crest}");
    let (mut best, mut at) = (f64::NEG_INFINITY, (0.0, 0.0));
    for i in 0..=60 {
        let x = 0.1 * i as f64;
        for j in 0..=3000 {
            let t = 0.01 * j as f64;
            let e = sea.eta(x, t);
            if e > best {
                (best, at) = (e, (x, t));
            }
        }
    }
    assert!((at.0 - 2.5).abs() < 0.05, "the highest crest at x = {} m", at.0);
    assert!((best - crest).abs() < 1e-3 * crest, "{best} vs {crest}");
    assert_eq!(s.wave_paddles[0].finish, Some(20.0));
}
