//! What `surfzone run` writes: summary.json keys, VTU snapshots with DualSPHysics's array names
//! and TimeValue field data, .pvd collections, and gauge CSVs laid out as DualSPHysics v5 writes
//! them (header line, `;`, `%f` time, `%g` values, LF).

use base64::Engine;
use std::path::Path;
use surfzone_service::run::{RunOptions, run};

const GAUGES: &str = r#"                <default>
                    <output value="true" />
                    <computedt value="0.01" />
                    <outputdt value="0.01" />
                </default>
                <swl name="wl">
                    <pointdp coefdp="0.5" />
                    <point0 x="0.1" y="0" z="0.0" />
                    <point2 x="0.1" y="0" z="0.6" />
                </swl>
                <velocity name="v1">
                    <point x="0.1" y="0" z="0.05" />
                </velocity>
                <maxz name="mz">
                    <point0 x="0.1" y="0" z="0" />
                    <height value="1" />
                    <distlimit coefdp="2" />
                </maxz>
                <force name="walls">
                    <target mkbound="0" />
                </force>"#;

fn decode_array(text: &str) -> Vec<u8> {
    let raw = base64::engine::general_purpose::STANDARD
        .decode(text.trim())
        .expect("base64");
    let n = u32::from_le_bytes(raw[..4].try_into().expect("header")) as usize;
    assert_eq!(raw.len(), 4 + n, "VTK binary header counts the bytes that follow");
    raw[4..].to_vec()
}

fn check_vtu(path: &Path, expect_n: usize) -> f64 {
    let text = std::fs::read_to_string(path).expect("vtu");
    let doc = roxmltree::Document::parse(&text).expect("vtu is XML");
    let grid = doc
        .descendants()
        .find(|n| n.has_tag_name("UnstructuredGrid"))
        .expect("UnstructuredGrid");
    let first = grid.children().find(|n| n.is_element()).expect("child");
    assert!(first.has_tag_name("FieldData"), "FieldData must come before Piece");
    let tv = first
        .children()
        .find(|n| n.attribute("Name") == Some("TimeValue"))
        .expect("TimeValue");
    let time = f64::from_le_bytes(decode_array(tv.text().unwrap_or(""))[..8].try_into().expect("f64"));
    let piece = grid.children().find(|n| n.has_tag_name("Piece")).expect("Piece");
    let n: usize = piece.attribute("NumberOfPoints").expect("n").parse().expect("n");
    assert_eq!(n, expect_n);
    for (name, bytes_per) in [
        ("Idp", 4),
        ("Vel", 12),
        ("Rhop", 4),
        ("Press", 4),
        ("Mk", 2),
        ("Type", 1),
        ("Points", 12),
    ] {
        let a = piece
            .descendants()
            .find(|d| d.attribute("Name") == Some(name))
            .unwrap_or_else(|| panic!("array {name}"));
        assert_eq!(decode_array(a.text().unwrap_or("")).len(), n * bytes_per, "{name}");
    }
    time
}

#[test]
fn run_writes_summary_snapshots_and_dualsphysics_gauges() {
    let dir = surfzone_tests::scratch("outputs");
    let scene = dir.join("dam.xml");
    std::fs::write(&scene, surfzone_tests::small_dam_break(0.1, GAUGES)).expect("write scene");
    let s = run(&RunOptions {
        scene: scene.clone(),
        quiet: true,
        threads: Some(2),
        ..Default::default()
    })
    .expect("run");
    let out = dir.join("dam_out");
    assert!(s.steps > 0 && s.particle_steps_per_s > 0.0);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
    for key in [
        "dim",
        "dp",
        "h",
        "c0",
        "n_fluid",
        "n_boundary",
        "steps",
        "time_simulated_s",
        "wall_s",
        "particle_steps_per_s",
        "threads",
        "backend",
        "fluid_mass_initial_kg",
        "fluid_mass_final_kg",
        "excluded",
        "warnings",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks {key}");
    }

    // Snapshots at t = 0, TimeOut, ..., TimeMax: fluid and boundary files, times increasing.
    let mut last = -1.0;
    for k in 0..s.snapshots {
        let t = check_vtu(&out.join(format!("parts/PartFluid_{k:04}.vtu")), s.n_fluid);
        check_vtu(&out.join(format!("parts/PartBound_{k:04}.vtu")), s.n_boundary);
        assert!(t > last);
        last = t;
    }
    assert!(s.snapshots >= 5);
    let pvd = std::fs::read_to_string(out.join("PartFluid.pvd")).expect("pvd");
    assert_eq!(pvd.matches("<DataSet").count(), s.snapshots);
    assert!(pvd.contains("file=\"parts/PartFluid_0000.vtu\""));

    let headers = [
        (
            "GaugesSWL_wl.csv",
            "time [s];swlx [m];swly [m];swlz [m];pos0x [m];pos0y [m];pos0z [m];pos2x [m];pos2y [m];pos2z [m]",
            10,
        ),
        (
            "GaugesVel_v1.csv",
            "time [s];velx [m/s];vely [m/s];velz [m/s];posx [m];posy [m];posz [m]",
            7,
        ),
        ("GaugesMaxZ_mz.csv", "time [s];zmax [m];posx [m];posy [m];posz [m]", 5),
        (
            "GaugesForce_walls.csv",
            "time [s];force [N];forcex [N];forcey [N];forcez [N]",
            5,
        ),
    ];
    for (file, header, cols) in headers {
        let text = std::fs::read_to_string(out.join(file)).unwrap_or_else(|_| panic!("{file}"));
        assert!(!text.contains('\r'), "{file}: LF line endings");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(header), "{file}");
        let rows: Vec<&str> = lines.collect();
        assert!(rows.len() >= 10, "{file}: one row per 0.01 s");
        for r in &rows {
            let f: Vec<&str> = r.split(';').collect();
            assert_eq!(f.len(), cols, "{file}: {r}");
            let (int, frac) = f[0].split_once('.').expect("time as %f");
            assert!(
                frac.len() == 6 && int.chars().all(|c| c.is_ascii_digit()),
                "{file}: time {}",
                f[0]
            );
            assert!(
                f[1..].iter().all(|v| v.parse::<f64>().is_ok()
                    && !v.ends_with('.')
                    && !(v.contains('.') && !v.contains('e') && v.ends_with('0'))),
                "{file}: %g values in {r}"
            );
        }
    }
    // The SWL gauge sees the column's surface, which falls from 0.4 m as the dam collapses.
    let swl = std::fs::read_to_string(out.join("GaugesSWL_wl.csv")).expect("swl");
    let z: Vec<f64> = swl
        .lines()
        .skip(1)
        .map(|l| l.split(';').nth(3).expect("swlz").parse().expect("z"))
        .collect();
    assert!((z[0] - 0.4).abs() < 0.02, "initial surface {}", z[0]);
    assert!(z.last().copied().unwrap_or(1.0) < z[0] - 0.02);
    // At t = 0 the walls carry the column's weight. A one-particle-thick DBC wall sees the fluid
    // only through the first of the ~3 layers the kernel support (2.8 dp) reaches into it, and
    // gets about 85 % of the load, so the check is that the gauge measures the load, within 20 %.
    let force = std::fs::read_to_string(out.join("GaugesForce_walls.csv")).expect("force");
    let fz: f64 = force
        .lines()
        .nth(1)
        .expect("row")
        .split(';')
        .nth(4)
        .expect("fz")
        .parse()
        .expect("fz");
    let weight = s.fluid_mass_initial_kg * 9.81;
    assert!(
        (fz + weight).abs() < 0.20 * weight,
        "force on the walls {fz} N vs weight {weight} N"
    );
}
