//! DualSPHysics's own wave examples, unmodified but for the diffusion both codes have, run by
//! surfzone and by DualSPHysics 4.2 side by side (issue 39): the particle counts of surfzone's
//! reading against GenCase 4's, and the wave heights at SWL gauges read the same way from both.
//!
//! ```text
//! cargo run --release -p surfzone-validation --example dsph_examples -- --dualsphysics DIR
//!     --case CasePistonBeach_REG_Def.xml --gauges 2,4,6 --tmax 10 --window 5,10 [--threads 2]
//!     [--irregular] [--only surfzone|dsph]
//! ```
//! The case file is the distributed example as its users have it (DualSPHysics's package, never
//! committed here). Both codes run it with Molteni's density diffusion (`DensityDT` 1, δ its
//! `DensityDTvalue`), the one DualSPHysics 4.2 has, to `--tmax`; DualSPHysics 4.2 reads it in
//! its v4 names (`<lattice>` added, `DeltaSPH` for `DensityDT`, no `DtFixed`/`DtFixedFile`,
//! which name a file in v4) after GenCase 4 makes its particles. The gauges (x in m) read the
//! surface as surfzone's 2D SWL gauges do, from surfzone's run and from DualSPHysics's fluid
//! every 0.02 s (`dualsphysics::swl_series`); each gauge's height over the window is crest to
//! trough by zero up-crossing, or with `--irregular` Hm0 = 4 σ(η).

use std::path::PathBuf;
use surfzone_engine::Scene;
use surfzone_service::dualsphysics as dsph;
use surfzone_service::signal::zero_crossing_heights;
use surfzone_validation::flume::{Records, swl_records};

/// The example with Molteni's diffusion, `tmax` and `tout`.
fn common(text: &str, tmax: f64, tout: f64) -> String {
    let mut s = text.to_string();
    let set = |s: &mut String, key: &str, value: &str| {
        let pat = format!("key=\"{key}\" value=\"");
        if let Some(i) = s.find(&pat) {
            let j = i + pat.len();
            let k = j + s[j..].find('"').unwrap_or(0);
            s.replace_range(j..k, value);
        }
    };
    set(&mut s, "DensityDT", "1");
    set(&mut s, "TimeMax", &tmax.to_string());
    set(&mut s, "TimeOut", &tout.to_string());
    s
}

/// A parameter's value as written.
fn param(s: &str, key: &str) -> Option<String> {
    let pat = format!("key=\"{key}\" value=\"");
    let i = s.find(&pat)? + pat.len();
    Some(s[i..i + s[i..].find('"')?].to_string())
}

/// The example in DualSPHysics 4.2's names.
fn v4(s: &str) -> String {
    let delta = param(s, "DensityDTvalue").unwrap_or_else(|| "0.1".into());
    let mut out = String::new();
    for line in s.lines() {
        let t = line.trim_start();
        if t.starts_with("<parameter key=\"DensityDT\"") {
            out += &format!("<parameter key=\"DeltaSPH\" value=\"{delta}\" />\n");
        } else if t.starts_with("<parameter key=\"DensityDTvalue\"")
            || t.starts_with("<parameter key=\"DtFixed\"")
            || t.starts_with("<parameter key=\"DtFixedFile\"")
        {
            continue;
        } else {
            out += line;
            out.push('\n');
        }
    }
    if !out.contains("<lattice") {
        out = out.replacen(
            "<constantsdef>",
            "<constantsdef>\n<lattice bound=\"1\" fluid=\"1\" />",
            1,
        );
    }
    out
}

/// surfzone's copy: the example with SWL gauges at `xs` every 0.02 s, from 0.5 dp to `ztop`.
fn with_gauges(s: &str, xs: &[f64], dp: f64, ztop: f64) -> String {
    let gauges: String = xs
        .iter()
        .enumerate()
        .map(|(k, x)| {
            format!(
                "<swl name=\"g{k}\"><computedt value=\"0.02\" /><pointdp coefdp=\"0.25\" /><point0 x=\"{x}\" y=\"0\" z=\"{}\" /><point2 x=\"{x}\" y=\"0\" z=\"{ztop}\" /></swl>\n",
                0.5 * dp
            )
        })
        .collect();
    s.replacen("<special>", &format!("<special>\n<gauges>\n{gauges}</gauges>\n"), 1)
}

fn heights(records: &Records, window: (f64, f64), irregular: bool, swl: f64) -> Vec<f64> {
    let rec: Records = records
        .iter()
        .map(|r| r.iter().map(|&(t, z)| (t, z - swl)).collect())
        .collect();
    if !irregular {
        return zero_crossing_heights(&rec, window);
    }
    rec.iter()
        .map(|r| {
            let e: Vec<f64> = r
                .iter()
                .filter(|(t, _)| *t >= window.0 && *t <= window.1)
                .map(|p| p.1)
                .collect();
            let mean = e.iter().sum::<f64>() / e.len().max(1) as f64;
            4.0 * (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / e.len().max(1) as f64).sqrt()
        })
        .collect()
}

fn main() -> Result<(), String> {
    let (mut dir, mut case, mut xs, mut tmax, mut window, mut threads, mut irregular, mut only) = (
        None::<PathBuf>,
        None::<PathBuf>,
        Vec::new(),
        10.0,
        (5.0, 10.0),
        2usize,
        false,
        None::<String>,
    );
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--irregular" {
            irregular = true;
            continue;
        }
        let v = args.next().ok_or(format!("{a} needs a value"))?;
        let nums = || -> Result<Vec<f64>, String> {
            v.split(',')
                .map(|x| x.trim().parse::<f64>().map_err(|_| format!("{a} {v}: not numbers")))
                .collect()
        };
        match a.as_str() {
            "--dualsphysics" => dir = Some(v.clone().into()),
            "--case" => case = Some(v.clone().into()),
            "--gauges" => xs = nums()?,
            "--tmax" => tmax = nums()?[0],
            "--window" => {
                let w = nums()?;
                window = (w[0], *w.get(1).unwrap_or(&tmax));
            }
            "--threads" => threads = nums()?[0] as usize,
            "--only" => only = Some(v.clone()),
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    let case = case.ok_or("give --case FILE (a DualSPHysics example's _Def.xml)")?;
    let text = std::fs::read_to_string(&case).map_err(|e| format!("{}: {e}", case.display()))?;
    let folder = case.parent().map(PathBuf::from).unwrap_or_default();
    let files = |name: &str| std::fs::read(folder.join(name)).map_err(|e| e.to_string());
    let base = common(&text, tmax, 0.02);
    let probe = Scene::from_xml_with_files(&base, &case.display().to_string(), &files).map_err(|e| e.to_string())?;
    let ztop = probe.domain_max.z.max(2.0 * probe.hswl);
    let swl = probe.hswl;
    let ours = with_gauges(&base, &xs, probe.dp, ztop);
    let scene = Scene::from_xml_with_files(&ours, "example.xml", &files).map_err(|e| e.to_string())?;
    println!(
        "{}: {} particles ({} fluid, {} boundary), dp {}, h {:.6}, c0 {:.4}, gauges at {:?} m, window {:?} s",
        case.display(),
        scene.particles.len(),
        scene.n_fluid(),
        scene.n_boundary(),
        scene.dp,
        scene.h,
        scene.c0,
        xs,
        window
    );
    let work = std::env::temp_dir().join(format!("surfzone-dsph-examples-{}", std::process::id()));
    std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;
    let mut rows: Vec<(String, Vec<f64>)> = Vec::new();
    if only.as_deref() != Some("dsph") {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| e.to_string())?;
        let wall = std::time::Instant::now();
        let (records, steps) = pool
            .install(|| swl_records(&scene, tmax, 0.02))
            .map_err(|e| e.to_string())?;
        println!("surfzone: {steps} steps, {:.0} s wall", wall.elapsed().as_secs_f64());
        rows.push(("surfzone".into(), heights(&records, window, irregular, swl)));
    }
    if only.as_deref() != Some("surfzone") {
        let Some(dir) = dir.filter(|d| dsph::has_dsph42(d)) else {
            println!("DualSPHysics 4.2 is not there: give --dualsphysics DIR (../shared/tools/peer-dsph42.sh)");
            return Ok(());
        };
        for entry in std::fs::read_dir(&folder).map_err(|e| e.to_string())?.flatten() {
            let p = entry.path();
            if p.is_file() && p.extension().is_some_and(|e| e != "xml") {
                let _ = std::fs::copy(&p, work.join(entry.file_name()));
            }
        }
        let wall = std::time::Instant::now();
        std::fs::write(work.join("Case_Def.xml"), v4(&base)).map_err(|e| e.to_string())?;
        let out = dsph::gencase_and_solve(&dir, &work, threads).map_err(|e| e.to_string())?;
        let gencase = std::fs::read_to_string(out.join("Case.xml")).unwrap_or_default();
        let np = gencase
            .split("<particles np=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .unwrap_or("?")
            .to_string();
        println!(
            "GenCase 4: {np} particles (surfzone: {}); DualSPHysics 4.2: {:.0} s wall with GenCase and PartVTK, {} fluid particles excluded",
            scene.particles.len(),
            wall.elapsed().as_secs_f64(),
            dsph::particles_out(&out).map_or("?".to_string(), |n| n.to_string())
        );
        let csv = work.join("csv");
        dsph::fluid_csv(&dir, &out, &csv)?;
        let records = dsph::swl_series(&csv, &xs, scene.dp, scene.h, scene.rho0, ztop)?;
        rows.push(("DualSPHysics 4.2".into(), heights(&records, window, irregular, swl)));
    }
    let what = if irregular { "Hm0" } else { "H (zero up-crossing)" };
    for (who, h) in &rows {
        let cells: Vec<String> = h.iter().zip(&xs).map(|(h, x)| format!("x {x}: {h:.4} m")).collect();
        println!("{who}: {what}: {}", cells.join(", "));
    }
    if rows.len() == 2 {
        let d: Vec<String> = rows[0]
            .1
            .iter()
            .zip(&rows[1].1)
            .map(|(a, b)| format!("{:+.1} %", 100.0 * (a / b - 1.0)))
            .collect();
        println!("surfzone against DualSPHysics 4.2: {}", d.join(", "));
    }
    let _ = std::fs::remove_dir_all(&work);
    Ok(())
}
