//! DualSPHysics 4.2 beside surfzone, for `surfzone bench` and the side-by-side studies
//! (`server/validation/studies/`): finding its binaries, a surfzone case in 4.2's names, GenCase 4
//! and the solver, and, for the studies, the same case XML in 4.2's names with its `<special>` kept,
//! GenCase 4 and the solver, and the fluid's free surface read from its snapshots by the rule
//! surfzone's SWL gauges use. Needs DualSPHysics 4.2's `bin/linux` (`GenCase4_linux64`,
//! `DualSPHysics4.2CPU_linux64`, `PartVTK4_linux64`; `../shared/tools/peer-dsph42.sh`), never
//! committed here.

use crate::error::CliError;
use std::path::{Path, PathBuf};
use std::process::Command;
use surfzone_engine::gauges::measure::{swl_from_masses, swl_points};
use surfzone_engine::sph::kernel::{Kernel, Wendland};

/// Whether `dir` holds the three DualSPHysics 4.2 programs the harnesses run.
pub fn has_dsph42(dir: &Path) -> bool {
    ["GenCase4_linux64", "DualSPHysics4.2CPU_linux64", "PartVTK4_linux64"]
        .iter()
        .all(|b| dir.join(b).is_file())
}

/// GenCase 4 and DualSPHysics 4.2 on a surfzone-built case (`v5`) in 4.2's names
/// (`bench::v4_scene`), its `<special>` kept but for the gauges (4.2 has none), AWAS given the
/// gauge's y that 4.2 asks for. Returns the run's folder.
pub fn solve_v4(dir: &Path, work: &Path, v5: &str, threads: usize) -> Result<PathBuf, String> {
    let mut s = v5.to_string();
    if let (Some(i), Some(j)) = (s.find("            <gauges>"), s.find("            </gauges>\n")) {
        s.replace_range(i..j + "            </gauges>\n".len(), "");
    }
    // v4_scene drops `<special>` whole; keep it by renaming it around the call.
    let s = s
        .replace("<special>", "<SPECIAL_KEPT>")
        .replace("</special>", "</SPECIAL_KEPT>");
    let v4 = v4_scene(&s).replace("SPECIAL_KEPT", "special").replace(
        "<gaugex valuedp=\"5\" />",
        "<gaugex valuedp=\"5\" />\n                        <gaugey value=\"0\" />",
    );
    std::fs::create_dir_all(work).map_err(|e| e.to_string())?;
    std::fs::write(work.join("Case_Def.xml"), v4).map_err(|e| e.to_string())?;
    gencase_and_solve(dir, work, threads).map_err(|e| e.to_string())
}

/// The fluid of each snapshot of the run in `out` as `csv/PartFluid_NNNN.csv` (positions and
/// densities, PartVTK4's CSV).
pub fn fluid_csv(dir: &Path, out: &Path, csv: &Path) -> Result<(), String> {
    run_tool(
        Command::new(dir.join("PartVTK4_linux64"))
            .arg("-dirin")
            .arg(out)
            .arg("-savecsv")
            .arg(csv.join("PartFluid"))
            .arg("-onlytype:-all,+fluid")
            .arg("-vars:-all,+rhop"),
        "PartVTK4",
    )
    .map_err(|e| e.to_string())
}

/// Fluid particles excluded over the run, from its `Run.out`: the last `Particles out: N
/// (total: T)` line that 4.2 prints after a snapshot that excluded some; none, none excluded.
pub fn particles_out(out: &Path) -> Option<usize> {
    let text = std::fs::read_to_string(out.join("Run.out")).ok()?;
    match text.lines().rfind(|l| l.trim_start().starts_with("Particles out:")) {
        None => Some(0),
        Some(l) => l
            .split("(total:")
            .nth(1)
            .and_then(|v| v.trim().trim_end_matches(')').trim().parse().ok()),
    }
}

/// Each vertical gauge's surface z at x in `xs` in every `PartFluid_NNNN.csv` of `csv` (2D): the
/// mass Σ W m²/ρ on points every dp/4 from dp/2 to `ztop`, the surface where it falls below
/// 0.4 m (`gauges::measure::swl_from_masses`, as surfzone's 2D SWL gauges): (t, z) series.
pub fn swl_series(
    csv: &Path,
    xs: &[f64],
    dp: f64,
    h: f64,
    rho0: f64,
    ztop: f64,
) -> Result<Vec<Vec<(f64, f64)>>, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(csv)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("PartFluid_") && n[10..].starts_with(|c: char| c.is_ascii_digit()))
        })
        .collect();
    files.sort();
    let k = Wendland::new(h, false);
    let m = rho0 * dp * dp;
    let mut out = vec![Vec::new(); xs.len()];
    for f in files {
        let text = std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        let lines: Vec<&str> = text.lines().collect();
        let t_line = lines
            .iter()
            .position(|l| l.starts_with("TimeStep"))
            .ok_or(format!("{}: no TimeStep", f.display()))?;
        let t: f64 = lines
            .get(t_line + 1)
            .and_then(|l| l.split(';').next())
            .and_then(|v| v.trim().parse().ok())
            .ok_or(format!("{}: bad time", f.display()))?;
        let head = lines
            .iter()
            .position(|l| l.starts_with("Pos.x"))
            .ok_or(format!("{}: no header", f.display()))?;
        let parts: Vec<(f64, f64, f64)> = lines[head + 1..]
            .iter()
            .filter_map(|l| {
                let v: Vec<f64> = l.split(';').filter_map(|c| c.trim().parse().ok()).collect();
                (v.len() >= 4).then(|| (v[0], v[2], v[3]))
            })
            .collect();
        for (g, &x) in xs.iter().enumerate() {
            let near: Vec<&(f64, f64, f64)> = parts.iter().filter(|p| (p.0 - x).abs() < 2.0 * h).collect();
            let points = swl_points(
                glam::DVec3::new(x, 0.0, 0.5 * dp),
                glam::DVec3::new(x, 0.0, ztop),
                0.25 * dp,
            );
            let masses: Vec<f64> = points
                .iter()
                .map(|p| {
                    near.iter()
                        .map(|&&(px, pz, rho)| {
                            let r2 = (px - p.x).powi(2) + (pz - p.z).powi(2);
                            if r2 < 4.0 * h * h && r2 >= 1e-18 {
                                k.w(r2 as f32) as f64 * m * m / rho
                            } else {
                                0.0
                            }
                        })
                        .sum()
                })
                .collect();
            out[g].push((t, swl_from_masses(&points, &masses, 0.4 * m).z));
        }
    }
    if out.first().is_none_or(|s| s.is_empty()) {
        return Err(format!("{} holds no PartFluid_NNNN.csv", csv.display()));
    }
    Ok(out)
}

/// Where DualSPHysics 4.2's CPU binaries are: `--dualsphysics DIR` or `SURFZONE_DSPH_DIR`.
pub fn find_dualsphysics(dir: Option<&Path>) -> Option<PathBuf> {
    let d = dir
        .map(Path::to_path_buf)
        .or_else(|| std::env::var_os("SURFZONE_DSPH_DIR").map(PathBuf::from))?;
    (d.join("DualSPHysics4.2CPU_linux64").is_file() && d.join("GenCase4_linux64").is_file()).then_some(d)
}

/// A `scenes::dam_break` scene in DualSPHysics 4.2's names: `lattice` in `constantsdef`,
/// Molteni's diffusion (`DensityDT` 1) as `DeltaSPH`; no `rhopgradient`, `Boundary` or
/// `<special>` (v5 features; 4.2's DBC and hydrostatic start are the same), `IncZ` for the
/// domain's headroom (`default + 50%`), single-precision positions (its fastest mode).
pub fn v4_scene(v5: &str) -> String {
    let mut s = v5
        .replace(
            "<constantsdef>",
            "<constantsdef>\n            <lattice bound=\"1\" fluid=\"1\" />",
        )
        .replace("            <rhopgradient value=\"2\" />\n", "")
        .replace(
            "<parameter key=\"DensityDT\" value=\"1\" />",
            "<parameter key=\"DeltaSPH\" value=\"0.1\" />",
        )
        .replace("            <parameter key=\"DensityDTvalue\" value=\"0.1\" />\n", "")
        .replace("            <parameter key=\"Boundary\" value=\"1\" />\n", "");
    let cut = |s: &mut String, from: &str, to: &str, with: &str| {
        if let Some(i) = s.find(from)
            && let Some(j) = s[i..].find(to)
        {
            s.replace_range(i..i + j + to.len(), with);
        }
    };
    cut(&mut s, "        <special>", "        </special>\n", "");
    cut(
        &mut s,
        "            <simulationdomain>",
        "            </simulationdomain>\n",
        "            <parameter key=\"IncZ\" value=\"0.5\" />\n            <parameter key=\"PosDouble\" value=\"0\" />\n",
    );
    s
}

/// GenCase 4 on `dir/Case_Def.xml`, then DualSPHysics 4.2's CPU solver on `threads` threads;
/// the run's folder (`dir/out`, with `Run.out` and the `Part_NNNN.bi4` files).
pub fn gencase_and_solve(bin: &Path, dir: &Path, threads: usize) -> Result<PathBuf, CliError> {
    let out = dir.join("out");
    run_tool(
        Command::new(bin.join("GenCase4_linux64"))
            .arg(dir.join("Case_Def"))
            .arg(out.join("Case")),
        "GenCase4",
    )?;
    run_tool(
        Command::new(bin.join("DualSPHysics4.2CPU_linux64"))
            .arg(out.join("Case"))
            .arg(&out)
            .arg("-svres")
            .arg("-cpu")
            .arg(format!("-ompthreads:{threads}")),
        "DualSPHysics4.2",
    )?;
    Ok(out)
}

/// Runs one of DualSPHysics's programs; a failure names it (`what`) with the last lines it
/// printed.
pub fn run_tool(cmd: &mut Command, what: &str) -> Result<(), CliError> {
    let o = cmd.output().map_err(|e| CliError::Other(format!("{what}: {e}")))?;
    if !o.status.success() {
        return Err(CliError::Other(format!(
            "{what} failed: {}",
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .rev()
                .take(5)
                .collect::<Vec<_>>()
                .join(" | ")
        )));
    }
    Ok(())
}
