//! `surfzone analyse reflection GAUGE.csv GAUGE.csv [GAUGE.csv] --depth D [--tmin S] [--tmax S]
//! [--fmin F] [--fmax F] [--json]`: incident and reflected waves from SWL gauge CSVs
//! (`GaugesSWL_<name>.csv` as surfzone and DualSPHysics write them), by
//! `surfzone_engine::waves::reflection` — Goda & Suzuki for two gauges, Mansard & Funke for
//! three. Each gauge's position is its `pos0x` column (the gauge must be vertical: pos0x = pos2x),
//! its elevation `swlz` minus its mean over the window. The records are resampled by linear
//! interpolation onto one time base, at the first file's median time step, over the window all
//! files cover.

use crate::CliError;
use serde::Serialize;
use std::path::{Path, PathBuf};
use surfzone_engine::waves::reflection;

/// What `analyse reflection` reports (`--json` prints it).
#[derive(Debug, Clone, Serialize)]
pub struct ReflectionReport {
    /// "goda-suzuki" (two gauges) or "mansard-funke" (three).
    pub method: &'static str,
    pub gauges: Vec<String>,
    pub gauges_x_m: Vec<f64>,
    pub depth_m: f64,
    pub tmin_s: f64,
    pub tmax_s: f64,
    pub dt_s: f64,
    pub df_hz: f64,
    /// Kr = sqrt(m0 reflected / m0 incident) over the frequencies used.
    pub kr: f64,
    /// Spectral heights 4 sqrt(m0).
    pub hm0_incident_m: f64,
    pub hm0_reflected_m: f64,
    /// Regular-wave heights of the same energy, 2 sqrt(2 m0): for regular waves, their height.
    pub h_incident_m: f64,
    pub h_reflected_m: f64,
    /// Per frequency used: the frequency, the incident and reflected heights (twice the
    /// component amplitude) and their ratio.
    pub f_hz: Vec<f64>,
    pub h_incident_per_f_m: Vec<f64>,
    pub h_reflected_per_f_m: Vec<f64>,
    pub kr_per_f: Vec<f64>,
    pub warnings: Vec<String>,
}

/// A gauge record: its x and its (time, swlz) samples.
struct Record {
    x: f64,
    t: Vec<f64>,
    z: Vec<f64>,
}

fn bad(path: &Path, line: usize, msg: impl std::fmt::Display) -> CliError {
    CliError::BadInput(format!("{}:{line}: {msg}", path.display()))
}

/// Reads an SWL gauge CSV; samples whose swlz is not a number (a gauge that lost the surface)
/// are dropped and counted in `warnings`.
fn read_swl(path: &Path, warnings: &mut Vec<String>) -> Result<Record, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::BadInput(format!("{}: cannot read: {e}", path.display())))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(';').map(str::trim).collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            bad(
                path,
                1,
                format!("not an SWL gauge file: no column \"{name}\" (a GaugesSWL_<name>.csv is expected)"),
            )
        })
    };
    let (ct, cz, cx0, cx2) = (col("time [s]")?, col("swlz [m]")?, col("pos0x [m]")?, col("pos2x [m]")?);
    let (mut t, mut z) = (Vec::new(), Vec::new());
    let mut x: Option<(f64, f64)> = None;
    let mut dropped = 0;
    for (k, line) in lines.enumerate() {
        let lineno = k + 2;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(';').collect();
        let num = |c: usize| -> Result<f64, CliError> {
            let s = f
                .get(c)
                .ok_or_else(|| bad(path, lineno, format!("{} fields, column {} missing", f.len(), c + 1)))?;
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(path, lineno, format!("\"{s}\" is not a number (column {})", header[c])))
        };
        let (tv, zv) = (num(ct)?, num(cz)?);
        if !tv.is_finite() {
            return Err(bad(path, lineno, format!("time {tv} is not finite")));
        }
        if t.last().is_some_and(|&last| tv <= last) {
            return Err(bad(path, lineno, format!("time {tv} does not increase")));
        }
        if x.is_none() {
            x = Some((num(cx0)?, num(cx2)?));
        }
        if zv.is_finite() {
            t.push(tv);
            z.push(zv);
        } else {
            dropped += 1;
        }
    }
    let Some((x0, x2)) = x else {
        return Err(bad(path, 2, "the file has no samples"));
    };
    if (x0 - x2).abs() > 1e-9 * x0.abs().max(1.0) {
        return Err(bad(
            path,
            2,
            format!("the gauge runs from x = {x0} to x = {x2}: reflection analysis needs vertical gauges"),
        ));
    }
    if dropped > 0 {
        warnings.push(format!(
            "{}: {dropped} samples without a surface were left out",
            path.display()
        ));
    }
    if dropped * 20 > t.len() + dropped {
        return Err(CliError::BadInput(format!(
            "{}: {dropped} of {} samples have no surface (more than 5 %): the gauge is not usable",
            path.display(),
            t.len() + dropped
        )));
    }
    Ok(Record { x: x0, t, z })
}

/// Linear interpolation of (t, z) at `at` (t increasing, `at` inside its range).
fn interpolate(t: &[f64], z: &[f64], at: f64) -> f64 {
    let j = t.partition_point(|&v| v < at).clamp(1, t.len() - 1);
    let s = (at - t[j - 1]) / (t[j] - t[j - 1]);
    z[j - 1] + s.clamp(0.0, 1.0) * (z[j] - z[j - 1])
}

/// Options of `analyse reflection`.
pub struct ReflectionOptions {
    pub gauges: Vec<PathBuf>,
    pub depth: f64,
    pub tmin: Option<f64>,
    pub tmax: Option<f64>,
    pub fmin: Option<f64>,
    pub fmax: Option<f64>,
    pub g: f64,
}

pub fn reflection(o: &ReflectionOptions) -> Result<ReflectionReport, CliError> {
    if !(2..=3).contains(&o.gauges.len()) {
        return Err(CliError::BadInput(format!(
            "analyse reflection takes 2 gauge files (Goda & Suzuki) or 3 (Mansard & Funke), got {}",
            o.gauges.len()
        )));
    }
    if !(o.depth > 0.0 && o.depth.is_finite()) {
        return Err(CliError::BadInput(format!("--depth must be > 0, got {}", o.depth)));
    }
    let mut warnings = Vec::new();
    let recs: Vec<Record> = o
        .gauges
        .iter()
        .map(|p| read_swl(p, &mut warnings))
        .collect::<Result<_, _>>()?;
    for (i, a) in recs.iter().enumerate() {
        for b in &recs[i + 1..] {
            if (a.x - b.x).abs() < 1e-9 {
                return Err(CliError::BadInput(format!(
                    "two gauges stand at the same x = {}: the separation needs distinct positions",
                    a.x
                )));
            }
        }
    }
    let start = recs.iter().map(|r| r.t[0]).fold(f64::NEG_INFINITY, f64::max);
    let end = recs
        .iter()
        .map(|r| *r.t.last().unwrap_or(&0.0))
        .fold(f64::INFINITY, f64::min);
    let t0 = o.tmin.map_or(start, |v| v.max(start));
    let t1 = o.tmax.map_or(end, |v| v.min(end));
    let mut steps: Vec<f64> = recs[0].t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let dt = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
    if !(t1 > t0 && dt > 0.0) {
        return Err(CliError::BadInput(format!(
            "the gauges share no time window inside [{}, {}] (they cover {start} to {end} s)",
            o.tmin.map_or("start".into(), |v| v.to_string()),
            o.tmax.map_or("end".into(), |v| v.to_string())
        )));
    }
    // A relative 1e-9 keeps a window of whole samples whole despite the CSV's rounded times.
    let n = ((t1 - t0) / dt * (1.0 + 1e-9)).floor() as usize + 1;
    let eta: Vec<Vec<f64>> = recs
        .iter()
        .map(|r| (0..n).map(|i| interpolate(&r.t, &r.z, t0 + i as f64 * dt)).collect())
        .collect();
    let xs: Vec<f64> = recs.iter().map(|r| r.x).collect();
    let sep = reflection::separate(&xs, &eta, dt, o.depth, o.g, (o.fmin, o.fmax))
        .map_err(|e| CliError::BadInput(format!("reflection analysis: {e}")))?;
    let (hm0_i, hm0_r) = sep.hm0();
    let (h_i, h_r) = sep.regular_heights();
    Ok(ReflectionReport {
        method: if xs.len() == 2 { "goda-suzuki" } else { "mansard-funke" },
        gauges: o.gauges.iter().map(|p| p.display().to_string()).collect(),
        gauges_x_m: xs,
        depth_m: o.depth,
        tmin_s: t0,
        tmax_s: t0 + (n - 1) as f64 * dt,
        dt_s: dt,
        df_hz: sep.df,
        kr: sep.kr(),
        hm0_incident_m: hm0_i,
        hm0_reflected_m: hm0_r,
        h_incident_m: h_i,
        h_reflected_m: h_r,
        f_hz: sep.bins.iter().map(|b| b.f).collect(),
        h_incident_per_f_m: sep.bins.iter().map(|b| 2.0 * b.incident).collect(),
        h_reflected_per_f_m: sep.bins.iter().map(|b| 2.0 * b.reflected).collect(),
        kr_per_f: sep
            .bins
            .iter()
            .map(|b| {
                if b.incident > 0.0 {
                    b.reflected / b.incident
                } else {
                    0.0
                }
            })
            .collect(),
        warnings,
    })
}

pub fn print_reflection(r: &ReflectionReport) {
    outln!(
        "reflection analysis ({}), gauges at x = {:?} m, depth {} m, {:.3} .. {:.3} s (dt {:.4} s, df {:.4} Hz)",
        r.method,
        r.gauges_x_m,
        r.depth_m,
        r.tmin_s,
        r.tmax_s,
        r.dt_s,
        r.df_hz
    );
    outln!(
        "  incident  Hm0 {:.5} m (regular-equivalent H {:.5} m)",
        r.hm0_incident_m,
        r.h_incident_m
    );
    outln!(
        "  reflected Hm0 {:.5} m (regular-equivalent H {:.5} m)",
        r.hm0_reflected_m,
        r.h_reflected_m
    );
    outln!("  Kr = {:.4} over {} frequencies", r.kr, r.f_hz.len());
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
}
