//! `surfzone waves regular|spectrum`: the JSON keys users' scripts read, the figures of
//! `shared/reference/wave_checks.md`, and bad input refused with the flag named.

use surfzone_service::waves;

#[test]
fn regular_piston_reports_the_hand_values_under_the_issue_keys() {
    let r = waves::regular(0.266, 1.3, 0.1, 1, "piston", None).expect("report");
    let v = serde_json::to_value(&r).expect("json");
    for key in [
        "wavelength_m",
        "k_rad_per_m",
        "celerity_m_s",
        "group_celerity_m_s",
        "stroke_m",
        "height_to_stroke",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing JSON key {key}");
    }
    // wave_checks.md: L = 1.8774 m, H/S = 0.87961, S = 0.113686 m.
    assert!((r.wavelength_m - 1.8774).abs() < 1e-4);
    assert!((r.height_to_stroke - 0.87961).abs() < 5e-6);
    assert!((r.stroke_m - 0.113686).abs() < 5e-7);
    assert!(r.warnings.is_empty());
}

#[test]
fn flap_and_second_order_and_warnings() {
    let r = waves::regular(0.5, 1.4, 0.05, 2, "flap", Some(0.0)).expect("flap on the bed");
    assert!(r.stroke_m > 0.05 / 2.0 && r.second_order_amplitude_m.is_some());
    let above = waves::regular(0.5, 1.4, 0.05, 2, "flap", Some(0.1)).expect("flap above the bed");
    assert!(above.second_order_amplitude_m.is_none());
    assert!(above.warnings.iter().any(|w| w.contains("Madsen")));
    let breaking = waves::regular(0.3, 2.0, 0.26, 1, "piston", None).expect("report");
    assert!(
        breaking.warnings.iter().any(|w| w.contains("McCowan")),
        "{:?}",
        breaking.warnings
    );
}

#[test]
fn bad_input_names_the_flag() {
    let e = |r: Result<waves::RegularReport, surfzone_service::CliError>| r.expect_err("refused").to_string();
    assert!(e(waves::regular(-1.0, 1.3, 0.1, 1, "piston", None)).contains("--depth"));
    assert!(e(waves::regular(0.3, f64::NAN, 0.1, 1, "piston", None)).contains("--period"));
    assert!(e(waves::regular(0.3, 1.3, 0.1, 3, "piston", None)).contains("--order"));
    assert!(e(waves::regular(0.3, 1.3, 0.1, 1, "wedge", None)).contains("--paddle"));
    assert!(e(waves::regular(0.3, 1.3, 0.1, 1, "piston", Some(0.1))).contains("--hinge"));
    assert!(e(waves::regular(0.3, 1.3, 0.1, 1, "flap", Some(0.4))).contains("--hinge"));
    let s = waves::spectrum("jonswap", 0.1, 1.5, None, Some(2.0), Some(1.0), 100).expect_err("band");
    assert!(s.to_string().contains("--fmax"));
    assert!(waves::spectrum("tma", 0.1, 1.5, None, None, None, 100).is_err());
}

/// The spectrum the generator would use: 4·sqrt(m0) = Hs within the issue's 1 % (exact here by
/// construction of the scale, so this checks the keys, the band and the normalisation), the peak
/// at 1/Tp, and the keys hm0_m, tp_s, f_hz, s_m2_per_hz.
#[test]
fn spectrum_is_normalised_and_peaks_at_fp() {
    for (kind, gamma) in [("jonswap", Some(3.3)), ("jonswap", Some(1.0)), ("pm", None)] {
        let r = waves::spectrum(kind, 0.12, 1.6, gamma, None, None, 400).expect("spectrum");
        let v = serde_json::to_value(&r).expect("json");
        for key in ["hm0_m", "tp_s", "f_hz", "s_m2_per_hz"] {
            assert!(v.get(key).is_some(), "missing JSON key {key}");
        }
        assert!((r.hm0_m - 0.12).abs() <= 0.01 * 0.12);
        let df = r.f_hz[1] - r.f_hz[0];
        let m0: f64 = r.s_m2_per_hz.iter().sum::<f64>() * df;
        assert!((4.0 * m0.sqrt() - 0.12).abs() <= 0.01 * 0.12);
        let peak = r
            .s_m2_per_hz
            .iter()
            .enumerate()
            .fold((0, 0.0), |m, (i, &s)| if s > m.1 { (i, s) } else { m })
            .0;
        assert!(
            (r.f_hz[peak] - 1.0 / 1.6).abs() <= df,
            "{kind}: peak at {} Hz",
            r.f_hz[peak]
        );
        // The default band ends where S is 1 % of the peak.
        let smax = r.s_m2_per_hz[peak];
        assert!(r.s_m2_per_hz[0] < 0.05 * smax && r.s_m2_per_hz[r.s_m2_per_hz.len() - 1] < 0.05 * smax);
    }
}

/// `surfzone waves series` on the bundled piston flume: DualSPHysics-style columns, and after
/// the two-period ramp a stroke of ±S/2 (Biesel, 0.0568 m) with the elevation at the paddle
/// reaching ±H/2 a quarter period ahead of it.
#[test]
fn series_of_the_bundled_piston_flume() {
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes/piston_flume.xml");
    let out = std::env::temp_dir().join(format!("surfzone_series_{}", std::process::id()));
    let files = waves::series(&scene, Some(&out)).expect("series");
    assert_eq!(files.len(), 1);
    let text = std::fs::read_to_string(&files[0]).expect("csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time [s];stroke [m];velocity [m/s];eta [m]"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(';').map(|v| v.parse().expect("number")).collect())
        .collect();
    let after: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] > 3.0 * 1.3).collect();
    let max = |k: usize| after.iter().fold(0f64, |m, r| m.max(r[k].abs()));
    assert!((max(1) - 0.113686 / 2.0).abs() < 2e-4, "stroke amplitude {}", max(1));
    assert!((max(3) - 0.05).abs() < 2e-4, "eta amplitude {}", max(3));
    // Where the stroke crosses zero going forward, eta is at its crest.
    let k = after
        .iter()
        .position(|r| r[1].abs() < 1e-6 && r[2] > 0.0)
        .expect("zero crossing");
    assert!((after[k][3] - 0.05).abs() < 1e-6);
    let _ = std::fs::remove_dir_all(&out);
}

/// Every bundled example scene reads, and the wave-flume examples have the wavemakers, AWAS and
/// damping zones they describe.
#[test]
fn the_example_scenes_read() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("examples/scenes") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("xml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("read");
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        let scene = match surfzone_engine::Scene::from_xml(&text, &name) {
            Ok(s) => s,
            Err(e) => panic!("{name}: {e}"),
        };
        match name.as_str() {
            "coupled_box.xml" | "coupled_wall.xml" => {
                let coupled = surfzone_service::coupled_zones::coupled_zones(&scene);
                assert_eq!(coupled.len(), 1, "{name}: one coupled inlet");
                assert_eq!(coupled[0].0, 0, "{name}: the inlet is zone 0");
                let zones = scene.inout.as_ref().map_or(0, |io| io.zones.len());
                assert_eq!(
                    zones,
                    if name == "coupled_box.xml" { 2 } else { 1 },
                    "{name}: an outlet or a wall"
                );
            }
            "damping_flume.xml" => {
                assert!(
                    scene.wave_paddles[0].awas.is_some() && scene.damping.len() == 1,
                    "{name}"
                );
            }
            "flap_flume.xml" => {
                let p = &scene.wave_paddles[0];
                assert!(
                    p.element == "flap" && p.flap.is_some() && p.save_motion.len() == 1,
                    "{name}"
                );
            }
            "mdbc_flume.xml" => {
                assert_eq!(
                    scene.params.boundary,
                    surfzone_engine::scene::params::BoundaryMethod::Mdbc
                );
                assert_eq!(scene.bound_normals.len(), scene.particles.n_boundary());
                assert!(
                    scene.wave_paddles[0].awas.is_some() && scene.damping.len() == 1,
                    "{name}"
                );
            }
            "jonswap_awas_flume.xml" => {
                let p = &scene.wave_paddles[0];
                assert_eq!(p.element, "piston_spectrum");
                assert!(p.awas.is_some() && scene.damping.len() == 1, "{name}");
            }
            _ => {}
        }
        names.push(name);
    }
    for want in [
        "piston_flume.xml",
        "damping_flume.xml",
        "jonswap_awas_flume.xml",
        "mdbc_flume.xml",
        "dambreak2d.xml",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} missing");
    }
}

/// `surfzone waves stream` on raschii's case (wave_checks.md): the crest above the still water
/// level and the wavelength it was given; the period form gives back its period; both
/// --period and --length, or neither, is an error naming them.
#[test]
fn stream_function_wave_from_the_toolbox() {
    let r = waves::stream(0.5, 0.25, None, Some(2.0), 20).expect("stream wave");
    assert!((r.crest_m - (0.67352456 - 0.5)).abs() < 1e-6, "crest {}", r.crest_m);
    assert!((r.wavelength_m - 2.0).abs() < 1e-9);
    assert!((r.crest_m - r.trough_m - 0.25).abs() < 1e-9);
    let p = waves::stream(0.266, 0.1, Some(1.3), None, 20).expect("stream wave");
    assert!((p.period_s - 1.3).abs() < 1e-9);
    for (t, l) in [(Some(1.0), Some(2.0)), (None, None)] {
        let e = waves::stream(0.5, 0.1, t, l, 20).expect_err("refused").to_string();
        assert!(e.contains("--period") && e.contains("--length"), "{e}");
    }
}

/// `<savemotion>` and `<saveserie>`: `waves series` writes DualSPHysics's `WavePaddle_mkbNNNN`
/// files; the regular piston's file gives after the ramp an elevation amplitude of H/2 at
/// order 1 and the Airy velocity amplitude (H/2)ω cosh k(z+d)/sinh kd at zpos; the irregular
/// serie's elevation is the components' sum at xpos.
#[test]
fn savemotion_and_saveserie_files() {
    let dir = std::env::temp_dir().join(format!("surfzone_savemotion_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes");
    let regular = std::fs::read_to_string(examples.join("piston_flume.xml")).expect("read").replace(
        "<ramp value=\"2\" comment=\"Periods of ramp\" />",
        "<ramp value=\"2\" comment=\"Periods of ramp\" />\n<savemotion time=\"8\" timedt=\"0.01\" xpos=\"0.5\" zpos=\"-0.1\" />",
    );
    let scene_path = dir.join("regular.xml");
    std::fs::write(&scene_path, regular).expect("write");
    let files = waves::series(&scene_path, Some(&dir)).expect("series");
    let motion = files
        .iter()
        .find(|f| f.ends_with("WavePaddle_mkb0001.csv"))
        .expect("savemotion file");
    let text = std::fs::read_to_string(motion).expect("read");
    let header = "Time [s];Position [m];Elevation_o1 [m];Elevation_o2 [m];Velx_o1 [m/s];Velz_o1 [m/s];Velx_o2 [m/s];Velz_o2 [m/s]";
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip_while(|l| *l != header)
        .skip(1)
        .map(|l| l.split(';').map(|v| v.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 801);
    let after: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] > 3.0 * 1.3).collect();
    let max = |k: usize| after.iter().fold(0f64, |m, r| m.max(r[k].abs()));
    let w = surfzone_engine::waves::RegularWave::new(0.266, 1.3, 0.1, 9.81);
    let (k, d) = (w.k, 0.266);
    let u_amp = 0.05 * w.omega * (k * (d - 0.1)).cosh() / (k * d).sinh();
    assert!((max(2) - 0.05).abs() < 1e-4, "eta_o1 amplitude {}", max(2));
    assert!(
        (max(4) - u_amp).abs() < 1e-3 * u_amp,
        "u_o1 amplitude {} vs {u_amp}",
        max(4)
    );

    let jonswap = std::fs::read_to_string(examples.join("jonswap_awas_flume.xml"))
        .expect("read")
        .replace(
            "<ramptime value=\"2.6\" />",
            "<ramptime value=\"2.6\" />\n<saveserie timemin=\"0\" timemax=\"30\" timedt=\"0.05\" xpos=\"1.5\" />\n<saveseriewaves timemin=\"5\" timemax=\"65\" xpos=\"1.5\" />",
        );
    let scene_path = dir.join("jonswap.xml");
    std::fs::write(&scene_path, &jonswap).expect("write");
    let files = waves::series(&scene_path, Some(&dir)).expect("series");
    let serie = files
        .iter()
        .find(|f| f.ends_with("WavePaddle_mkb0001_serie.csv"))
        .expect("saveserie file");
    let scene = surfzone_engine::Scene::from_xml(&jonswap, "jonswap.xml").expect("scene");
    let p = &scene.wave_paddles[0];
    let text = std::fs::read_to_string(serie).expect("read");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("Time [s];Position [m];Elevation [m]"));
    for l in lines.step_by(37) {
        let v: Vec<f64> = l.split(';').map(|x| x.parse().expect("number")).collect();
        assert!((v[2] - p.eta(1.5, v[0])).abs() < 1e-6, "t = {}", v[0]);
    }
    // The series' waves: each row's height is the series' range between its up-crossings, and
    // their mean period is the components' Tz = sqrt(m0/m2) within 10 % (about 70 waves: the
    // sampling error of a mean of that many periods of spread ~Tz/3 is ~4 %).
    let waves_file = files
        .iter()
        .find(|f| f.ends_with("WavePaddle_mkb0001_seriewaves.csv"))
        .expect("saveseriewaves file");
    let text = std::fs::read_to_string(waves_file).expect("read");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("Wave;Time [s];Period [s];Height [m]"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(';').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert!(rows.len() > 30, "{} waves", rows.len());
    let r = &rows[3];
    let seg: Vec<f64> = (0..=400).map(|i| p.eta(1.5, r[1] + r[2] * i as f64 / 400.0)).collect();
    let range = seg.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) - seg.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    assert!(
        (r[3] - range).abs() < 2e-3 * range.max(1e-3),
        "height {} vs {range}",
        r[3]
    );
    let surfzone_engine::scene::wavepaddles_xml::PaddleSea::Irregular { sea, .. } = &p.sea else {
        panic!("irregular")
    };
    let (m0, m2) = sea.components.iter().fold((0.0, 0.0), |(a, b), c| {
        let e = 0.5 * c.amplitude * c.amplitude;
        (a + e, b + e * c.f * c.f)
    });
    let tz = (m0 / m2).sqrt();
    let t_mean = rows.iter().map(|r| r[2]).sum::<f64>() / rows.len() as f64;
    assert!((t_mean / tz - 1.0).abs() < 0.10, "mean period {t_mean} vs Tz {tz}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `<calcserielength timemax>`: `waves series` writes `WavePaddle_mkbNNNN_serielength.csv` with
/// the repetition length for the scene's count and the standard ones up to twice it; with equal
/// bins (`regular`) the series repeats after 1/Δf, so 50 components over the band [f0, f1]
/// repeat after 50/(f1 − f0) and 100 after twice that (1e-3: the search's parabola); the
/// stretched bins of the bundled flume do not repeat within timemax, flagged false.
#[test]
fn calcserielength_file() {
    let dir = std::env::temp_dir().join(format!("surfzone_serielength_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes");
    let base = std::fs::read_to_string(examples.join("jonswap_awas_flume.xml"))
        .expect("read")
        .replace(
            "<ramptime value=\"2.6\" />",
            "<ramptime value=\"2.6\" />\n<calcserielength timemax=\"400\" />",
        );
    let read = |xml: &str, name: &str| -> Vec<(usize, f64, bool)> {
        let scene_path = dir.join(name);
        std::fs::write(&scene_path, xml).expect("write");
        let files = waves::series(&scene_path, Some(&dir)).expect("series");
        let file = files
            .iter()
            .find(|f| f.ends_with("WavePaddle_mkb0001_serielength.csv"))
            .expect("serielength file");
        let text = std::fs::read_to_string(file).expect("read");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("Waves;SerieLength [s];Repeats"));
        lines
            .map(|l| {
                let v: Vec<&str> = l.split(';').collect();
                (v[0].parse().expect("n"), v[1].parse().expect("length"), v[2] == "true")
            })
            .collect()
    };
    let regular = read(
        &base.replace(
            "<discretization value=\"stretched\" />",
            "<discretization value=\"regular\" />",
        ),
        "regular.xml",
    );
    assert_eq!(regular.iter().map(|r| r.0).collect::<Vec<_>>(), vec![10, 20, 50, 100]);
    let scene = surfzone_engine::Scene::from_xml(&base, "base.xml").expect("scene");
    let surfzone_engine::scene::wavepaddles_xml::PaddleSea::Irregular { sea, .. } = &scene.wave_paddles[0].sea else {
        panic!("irregular")
    };
    let (f0, f1) = sea.band;
    for &(n, len, found) in &regular {
        let want = n as f64 / (f1 - f0);
        if want < 400.0 {
            assert!(found && (len / want - 1.0).abs() < 1e-3, "{n} waves: {len} vs {want}");
        } else {
            assert!(!found && len == 400.0, "{n} waves: {len}");
        }
    }
    let stretched = read(&base, "stretched.xml");
    let own = stretched.iter().find(|r| r.0 == 50).expect("the scene's own count");
    assert_eq!((own.1, own.2), (400.0, false));
    let _ = std::fs::remove_dir_all(&dir);
}
