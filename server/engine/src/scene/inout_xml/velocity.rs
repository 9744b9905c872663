//! A zone's velocity and surface as `<imposevelocity>` and `<imposezsurf>` give them: profiles,
//! time series and files, a coupling peer's grid (`gridveldata`), and surfzone's waves.

use super::*;
use crate::scene::xml::{El, Result};
use crate::waves::RegularWave;
use crate::waves::irregular::{Discretisation, IrregularSea};
use crate::waves::spectrum::{Spectrum, SpectrumKind};
use crate::zones::{CoupledInput, CoupledSample, Profile, Series, VelocityMode, WaveSea, WaveZone, ZsurfMode};

/// A profile from attributes v.., z.. of `c` (1, 2 or 3 points).
fn profile(c: &El, points: usize) -> Result<Profile> {
    let get = |n: &str| c.f64(n);
    let p = match points {
        1 => Profile::Uniform(get("v")?),
        2 => Profile::Linear {
            v: [get("v")?, get("v2")?],
            z: [get("z")?, get("z2")?],
        },
        _ => Profile::Parabolic {
            v: [get("v")?, get("v2")?, get("v3")?],
            z: [get("z")?, get("z2")?, get("z3")?],
        },
    };
    check_profile(c, &p)?;
    Ok(p)
}

fn check_profile(c: &El, p: &Profile) -> Result<()> {
    let ok = match p {
        Profile::Uniform(v) => v.is_finite(),
        Profile::Linear { v, z } => v.iter().chain(z).all(|x| x.is_finite()) && z[0] != z[1],
        Profile::Parabolic { v, z } => {
            v.iter().chain(z).all(|x| x.is_finite()) && z[0] != z[1] && z[1] != z[2] && z[0] != z[2]
        }
    };
    if ok {
        Ok(())
    } else {
        Err(c.err(format!(
            "<{}>: velocities must be finite and the profile's z values distinct",
            c.name()
        )))
    }
}

fn check_times<T>(c: &El, samples: &[(f64, T)]) -> Result<()> {
    if samples.is_empty() {
        return Err(c.err(format!("<{}> has no samples", c.name())));
    }
    for w in samples.windows(2) {
        if w[1].0 <= w[0].0 || w[1].0.is_nan() {
            return Err(c.err(format!(
                "<{}>: times must increase, but {} follows {}",
                c.name(),
                w[1].0,
                w[0].0
            )));
        }
    }
    if samples.iter().any(|s| !s.0.is_finite()) {
        return Err(c.err(format!("<{}>: times must be finite", c.name())));
    }
    Ok(())
}

/// A `;`-separated CSV of numbers with a header line: rows of `columns` values.
fn read_csv(c: &El, files: DataFiles, columns: usize, what: &str) -> Result<Vec<Vec<f64>>> {
    c.check_attrs(&["file"])?;
    let name = c.req_attr("file")?;
    let text = super::text_file(files, name)
        .map_err(|e| c.attr_err("file", format!("<{}> file \"{name}\": {e}", c.name())))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split([';', ',']).map(str::trim).collect();
        let parsed: Option<Vec<f64>> = cells.iter().map(|v| v.parse::<f64>().ok()).collect();
        match parsed {
            Some(v) if v.len() >= columns && v.iter().all(|x| x.is_finite()) => rows.push(v[..columns].to_vec()),
            // A header line (non-numbers) before the first row is skipped.
            None if rows.is_empty() => continue,
            _ => {
                return Err(c.attr_err(
                    "file",
                    format!(
                        "{name}:{}: expected {columns} finite numbers ({what}), got \"{line}\"",
                        k + 1
                    ),
                ));
            }
        }
    }
    Ok(rows)
}

pub(crate) fn read_velocity(el: &El, g: f64, files: DataFiles) -> Result<VelocityMode> {
    let Some(v) = el.child("imposevelocity")? else {
        return Err(el.err("<inoutzone>: missing required element <imposevelocity>"));
    };
    v.check_attrs(&["mode"])?;
    if v.attr("mode") == Some("wave") {
        return read_wave(&v, g).map(|w| VelocityMode::Wave(Box::new(w)));
    }
    if v.attr("mode") == Some("coupled") {
        return read_coupled(&v).map(|c| VelocityMode::Coupled(Box::new(c)));
    }
    let mode = mode_of(
        &v,
        &[0, 1, 2, 3],
        "0 (fixed), 1 (variable), 2 (extrapolated) or 3 (interpolated from gridveldata)",
    )?;
    if mode == 3 {
        return read_grid(&v, files).map(|g| VelocityMode::Grid(Box::new(g)));
    }
    for c in v.children()? {
        if matches!(c.name(), "flowvelocity" | "jetcircle") {
            return Err(c.err(format!("<imposevelocity><{}> is not implemented", c.name())));
        }
    }
    match mode {
        0 => {
            v.check_children(&["velocity", "velocity2", "velocity3"])?;
            let kids = v.children()?;
            let [c] = kids.as_slice() else {
                return Err(
                    v.err("<imposevelocity mode=\"0\"> needs exactly one of <velocity>, <velocity2>, <velocity3>")
                );
            };
            let (points, attrs): (usize, &[&str]) = match c.name() {
                "velocity" => (1, &["v"]),
                "velocity2" => (2, &["v", "v2", "z", "z2"]),
                _ => (3, &["v", "v2", "v3", "z", "z2", "z3"]),
            };
            c.check_attrs(attrs)?;
            Ok(VelocityMode::Imposed(Series::constant(profile(c, points)?)))
        }
        1 => {
            const KIDS: &[&str] = &[
                "velocitytimes",
                "velocitytimes2",
                "velocitytimes3",
                "velocityfile",
                "velocityfile2",
                "velocityfile3",
            ];
            v.check_children(KIDS)?;
            let kids = v.children()?;
            let [c] = kids.as_slice() else {
                return Err(v.err(format!(
                    "<imposevelocity mode=\"1\"> needs exactly one of {}",
                    KIDS.join(", ")
                )));
            };
            let points = match c.name().chars().last() {
                Some('2') => 2,
                Some('3') => 3,
                _ => 1,
            };
            let mut samples = Vec::new();
            if c.name().starts_with("velocitytimes") {
                c.check_attrs(&[])?;
                c.check_children(&["timevalue"])?;
                let attrs: &[&str] = match points {
                    1 => &["time", "v"],
                    2 => &["time", "v", "v2", "z", "z2"],
                    _ => &["time", "v", "v2", "v3", "z", "z2", "z3"],
                };
                for tv in c.children()? {
                    tv.check_attrs(attrs)?;
                    samples.push((tv.f64("time")?, profile(&tv, points)?));
                }
            } else {
                let columns = [2, 5, 7][points - 1];
                let what = ["time;v", "time;v;v2;z;z2", "time;v;v2;v3;z;z2;z3"][points - 1];
                for r in read_csv(c, files, columns, what)? {
                    let p = match points {
                        1 => Profile::Uniform(r[1]),
                        2 => Profile::Linear {
                            v: [r[1], r[2]],
                            z: [r[3], r[4]],
                        },
                        _ => Profile::Parabolic {
                            v: [r[1], r[2], r[3]],
                            z: [r[4], r[5], r[6]],
                        },
                    };
                    check_profile(c, &p)?;
                    samples.push((r[0], p));
                }
            }
            check_times(c, &samples)?;
            Ok(VelocityMode::Imposed(Series { samples }))
        }
        _ => {
            v.check_children(&[])?;
            Ok(VelocityMode::Extrapolated)
        }
    }
}

pub(crate) fn read_zsurf(z: &El, dp: f64, files: DataFiles) -> Result<(ZsurfMode, bool)> {
    z.check_attrs(&["mode"])?;
    if let Some(m @ ("wave" | "coupled")) = z.attr("mode") {
        z.check_children(&["remove", "savevtk"])?;
        let remove = match z.child("remove")? {
            None => false,
            Some(c) => {
                c.check_attrs(&["value"])?;
                c.opt_bool("value")?.unwrap_or(false)
            }
        };
        return Ok((
            if m == "wave" {
                ZsurfMode::Wave
            } else {
                ZsurfMode::Coupled
            },
            remove,
        ));
    }
    let mode = mode_of(z, &[0, 1, 2], "0 (fixed), 1 (variable) or 2 (measured)")?;
    let remove = match z.child("remove")? {
        None => false,
        Some(c) => {
            c.check_attrs(&["value"])?;
            c.opt_bool("value")?.unwrap_or(false)
        }
    };
    if let Some(c) = z.child("savevtk")? {
        c.check_attrs(&["value"])?;
    }
    let finite = |c: &El, v: f64| -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(c.err(format!("<{}> must be finite", c.name())))
        }
    };
    let zsurf = match mode {
        0 => {
            z.check_children(&["zsurf", "remove", "savevtk"])?;
            let c = z.req_child("zsurf")?;
            c.check_attrs(&["value"])?;
            ZsurfMode::Imposed(Series::constant(finite(&c, c.f64("value")?)?))
        }
        1 => {
            z.check_children(&["zsurftimes", "zsurffile", "remove", "savevtk"])?;
            let mut samples = Vec::new();
            let at = if let Some(c) = z.child("zsurftimes")? {
                c.check_attrs(&[])?;
                c.check_children(&["timevalue"])?;
                for tv in c.children()? {
                    tv.check_attrs(&["time", "zsurf"])?;
                    samples.push((tv.f64("time")?, finite(&tv, tv.f64("zsurf")?)?));
                }
                c
            } else if let Some(c) = z.child("zsurffile")? {
                for r in read_csv(&c, files, 2, "time;zsurf")? {
                    samples.push((r[0], r[1]));
                }
                c
            } else {
                return Err(z.err("<imposezsurf mode=\"1\"> needs <zsurftimes> or <zsurffile>"));
            };
            check_times(&at, &samples)?;
            ZsurfMode::Imposed(Series { samples })
        }
        _ => {
            z.check_children(&["zsurf0", "zsurfmin", "zsurffit", "remove", "savevtk"])?;
            let c = z.req_child("zsurf0")?;
            c.check_attrs(&["value"])?;
            let zsurf0 = finite(&c, c.f64("value")?)?;
            let zmin = match num(z, "zsurfmin")? {
                None => f64::NEG_INFINITY,
                Some((v, c)) => finite(&c, v)?,
            };
            let fit = match z.child("zsurffit")? {
                None => 0.5 * dp,
                Some(c) => {
                    c.check_attrs(&["value", "valuedp"])?;
                    match (c.opt_f64("value")?, c.opt_f64("valuedp")?) {
                        (Some(v), None) => finite(&c, v)?,
                        (None, Some(v)) => finite(&c, v)? * dp,
                        _ => return Err(c.err("<zsurffit>: give one of value or valuedp")),
                    }
                }
            };
            ZsurfMode::Measured { zsurf0, zmin, fit }
        }
    };
    Ok((zsurf, remove))
}

/// surfzone's `<imposevelocity mode="coupled">`: `<coupled swl depth [zlevels] [zmax]
/// [sections] [bufferpoints]/>`. A coupling peer sends the zone's η and u, w profiles: on
/// `zlevels` levels (default 16) from the bed (swl − depth) to `zmax` (default swl + depth/2),
/// at `sections` points across the zone (default 1, its middle; 2D zones have one), and at
/// `bufferpoints` positions along the normal from the back of the buffer to the plane (default
/// layers + 1, one every dp; 1: the plane's profile for the whole buffer). The positions are
/// set by the caller, which knows the buffer; here `xi` only holds their number.
fn read_coupled(v: &El) -> Result<CoupledInput> {
    v.check_children(&["coupled"])?;
    let c = v.req_child("coupled")?;
    c.check_attrs(&["swl", "depth", "zlevels", "zmax", "sections", "bufferpoints"])?;
    let swl = c.f64("swl")?;
    let depth = c.f64("depth")?;
    if !(depth > 0.0 && depth.is_finite() && swl.is_finite()) {
        return Err(c.attr_err("depth", format!("<coupled> depth must be > 0, got {depth}")));
    }
    let count = |name: &str, default: f64, min: f64| -> Result<usize> {
        let n = c.opt_f64(name)?.unwrap_or(default);
        if n.fract() != 0.0 || !(min..=1024.0).contains(&n) {
            return Err(c.attr_err(
                name,
                format!("<coupled> {name} must be a whole number from {min} to 1024, got {n}"),
            ));
        }
        Ok(n as usize)
    };
    let levels = count("zlevels", 16.0, 2.0)?;
    let sections = count("sections", 1.0, 1.0)?;
    // 0 stands for the default, which needs the zone's layers.
    let buffer_points = match c.opt_f64("bufferpoints")? {
        None => 0,
        Some(_) => count("bufferpoints", 1.0, 1.0)?,
    };
    let bed = swl - depth;
    let zmax = c.opt_f64("zmax")?.unwrap_or(swl + 0.5 * depth);
    if !(zmax > swl && zmax.is_finite()) {
        return Err(c.attr_err("zmax", format!("<coupled> zmax must be above swl {swl}, got {zmax}")));
    }
    Ok(CoupledInput {
        swl,
        depth,
        section: vec![0.0; sections],
        z: (0..levels)
            .map(|j| bed + (zmax - bed) * j as f64 / (levels - 1) as f64)
            .collect(),
        xi: vec![0.0; buffer_points],
        eta_xi: vec![0.0],
        samples: Vec::new(),
    })
}

/// DualSPHysics's `<imposevelocity mode="3">`: velocities on an x–z grid over time from a
/// `<gridveldata file>` CSV (`JSphInOutGridData`'s format 1), the grid's first point at
/// `<gridposzero x z>` (default 0, 0). `<gridresetvelz value="true">` imposes w = 0. The
/// file's first line is `fmtversion;grid_dpx;grid_dpz;grid_nx;grid_nz;vars`, its second the
/// values (`vars` is `velx` or `velx velz`); then, after a header line starting with `time`,
/// a row per time: the time, nx·nz x velocities (x-major: index nz·ix + iz), and as many z
/// velocities with `velx velz`. Velocities are world x and z components, interpolated
/// bilinearly in (x, z) and linearly in time, clamped at the grid's edges and the series' ends
/// (DualSPHysics extrapolates linearly before the grid's first x and z; surfzone holds the edge
/// value).
fn read_grid(v: &El, files: DataFiles) -> Result<CoupledInput> {
    if let Some(a) = v.child("awas")? {
        return Err(a.err("<imposevelocity mode=\"3\"><awas> is not implemented: give the zone an <absorbing> (surfzone's absorbing correction) instead"));
    }
    v.check_children(&["gridveldata", "gridposzero", "gridresetvelz"])?;
    let c = v.req_child("gridveldata")?;
    c.check_attrs(&["file"])?;
    let name = c.req_attr("file")?;
    let text =
        super::text_file(files, name).map_err(|e| c.attr_err("file", format!("<gridveldata> file \"{name}\": {e}")))?;
    let (x0, z0) = match v.child("gridposzero")? {
        None => (0.0, 0.0),
        Some(p) => {
            p.check_attrs(&["x", "z"])?;
            (p.opt_f64("x")?.unwrap_or(0.0), p.opt_f64("z")?.unwrap_or(0.0))
        }
    };
    let reset_w = match v.child("gridresetvelz")? {
        None => false,
        Some(r) => {
            r.check_attrs(&["value"])?;
            r.opt_bool("value")?.unwrap_or(false)
        }
    };
    let bad = |line: usize, what: String| c.attr_err("file", format!("{name}:{line}: {what}"));
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l.trim()));
    let cells = |l: &str| l.split([';', ',']).map(str::trim).map(String::from).collect::<Vec<_>>();
    let (n, head) = lines.next().ok_or_else(|| bad(1, "the file is empty".into()))?;
    let want = ["fmtversion", "grid_dpx", "grid_dpz", "grid_nx", "grid_nz", "vars"];
    if cells(head) != want {
        return Err(bad(n, format!("the first line must be \"{}\"", want.join(";"))));
    }
    let (n, values) = lines
        .next()
        .ok_or_else(|| bad(2, "missing the line of grid values".into()))?;
    let vals = cells(values);
    let num = |i: usize| -> Result<f64> {
        vals.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                bad(
                    n,
                    format!(
                        "{}: expected a number, got \"{}\"",
                        want[i],
                        vals.get(i).map_or("", |s| s)
                    ),
                )
            })
    };
    if num(0)? != 1.0 {
        return Err(bad(n, format!("fmtversion {}: only format 1 is known", num(0)?)));
    }
    let (dpx, dpz, nx, nz) = (num(1)?, num(2)?, num(3)?, num(4)?);
    if !(dpx > 0.0 && dpz > 0.0) {
        return Err(bad(n, format!("grid_dpx and grid_dpz must be > 0, got {dpx}, {dpz}")));
    }
    let count_ok = |v: f64| v.fract() == 0.0 && (1.0..=1024.0).contains(&v);
    if !(count_ok(nx) && count_ok(nz)) {
        return Err(bad(
            n,
            format!("grid_nx and grid_nz must be whole numbers from 1 to 1024, got {nx}, {nz}"),
        ));
    }
    let (nx, nz) = (nx as usize, nz as usize);
    let with_w = match vals.get(5).map(String::as_str) {
        Some("velx") => false,
        Some("velx velz") => true,
        other => {
            return Err(bad(
                n,
                format!(
                    "vars must be \"velx\" or \"velx velz\", got \"{}\"",
                    other.unwrap_or("")
                ),
            ));
        }
    };
    let npt = nx * nz;
    let columns = 1 + npt * if with_w { 2 } else { 1 };
    let mut samples: Vec<CoupledSample> = Vec::new();
    for (n, line) in lines {
        if line.is_empty() || (samples.is_empty() && line.starts_with("time")) {
            continue;
        }
        let row: Option<Vec<f64>> = cells(line)
            .iter()
            .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect();
        let row = match row {
            Some(r) if r.len() == columns => r,
            _ => {
                return Err(bad(
                    n,
                    format!(
                        "expected {columns} finite numbers (time, {npt} velx{}), got \"{line}\"",
                        if with_w { format!(", {npt} velz") } else { String::new() }
                    ),
                ));
            }
        };
        if let Some(last) = samples.last()
            && row[0] <= last.t
        {
            return Err(bad(
                n,
                format!("times must increase, but {} follows {}", row[0], last.t),
            ));
        }
        samples.push(CoupledSample {
            t: row[0],
            eta: Vec::new(),
            u: row[1..1 + npt].to_vec(),
            w: if with_w && !reset_w {
                row[1 + npt..].to_vec()
            } else {
                Vec::new()
            },
        });
    }
    if samples.is_empty() {
        return Err(bad(text.lines().count(), "no data rows".into()));
    }
    Ok(CoupledInput {
        swl: 0.0,
        depth: 0.0,
        section: vec![0.0],
        z: (0..nz).map(|j| z0 + dpz * j as f64).collect(),
        xi: (0..nx).map(|i| x0 + dpx * i as f64).collect(),
        eta_xi: Vec::new(),
        samples,
    })
}

/// surfzone's `<imposevelocity mode="wave">`: one of
/// - `<wave theory="airy|stokes2|stream" height period depth swl [phase] [ramp] [returncurrent]
///   [terms]/>` (phase in units of π as the wavemakers', ramp in periods, default 2; `stream`:
///   Rienecker & Fenton's stream-function wave with `terms` Fourier terms, default 20);
/// - `<wavespectrum spectrum="jonswap|pierson-moskowitz" hs tp depth swl [gamma] [waves]
///   [randomseed] [discretization] [ramp] [returncurrent]/>` (a linear sea, ramp in seconds,
///   default 2 Tp).
///
/// `returncurrent` (default true) subtracts the waves' depth-mean return flow.
fn read_wave(v: &El, g: f64) -> Result<WaveZone> {
    v.check_children(&["wave", "wavespectrum"])?;
    let kids = v.children()?;
    let [c] = kids.as_slice() else {
        return Err(v.err("<imposevelocity mode=\"wave\"> needs exactly one of <wave>, <wavespectrum>"));
    };
    let pos = |name: &str| -> Result<f64> {
        let x = c.f64(name)?;
        if x > 0.0 && x.is_finite() {
            Ok(x)
        } else {
            Err(c.attr_err(name, format!("<{}> {name} must be > 0, got {x}", c.name())))
        }
    };
    let swl = c.f64("swl")?;
    let return_current = c.opt_bool("returncurrent")?.unwrap_or(true);
    if c.name() == "wave" {
        c.check_attrs(&[
            "theory",
            "height",
            "period",
            "depth",
            "swl",
            "phase",
            "ramp",
            "returncurrent",
            "terms",
        ])?;
        let (depth, period, height) = (pos("depth")?, pos("period")?, pos("height")?);
        let phase = c.opt_f64("phase")?.unwrap_or(0.0) * std::f64::consts::PI;
        let ramp = c.opt_f64("ramp")?.unwrap_or(2.0).max(0.0) * period;
        let theory = c.req_attr("theory")?;
        if theory != "stream" && c.attr("terms").is_some() {
            return Err(c.attr_err("terms", "<wave> terms is for theory=\"stream\" only"));
        }
        let sea = match theory {
            "airy" | "stokes2" => WaveSea::Regular {
                wave: RegularWave::new(depth, period, height, g),
                order: if theory == "airy" { 1 } else { 2 },
                phase,
            },
            "stream" => {
                let terms = match c.opt_i64("terms")? {
                    None => 20,
                    Some(n) if (2..=64).contains(&n) => n as usize,
                    Some(n) => return Err(c.attr_err("terms", format!("terms must be 2..64, got {n}"))),
                };
                let given = crate::waves::stream::Given::Period(period);
                let wave = crate::waves::stream::StreamWave::solve(height, depth, given, terms, g)
                    .map_err(|e| c.err(format!("<wave theory=\"stream\">: {e}")))?;
                WaveSea::Stream {
                    wave: Box::new(wave),
                    phase,
                }
            }
            other => {
                return Err(c.attr_err(
                    "theory",
                    format!("<wave> theory \"{other}\": expected airy, stokes2 or stream"),
                ));
            }
        };
        return Ok(WaveZone {
            sea,
            g,
            swl,
            ramp,
            return_current,
        });
    }
    c.check_attrs(&[
        "spectrum",
        "hs",
        "tp",
        "depth",
        "swl",
        "gamma",
        "waves",
        "randomseed",
        "discretization",
        "ramp",
        "returncurrent",
    ])?;
    let kind = match c.req_attr("spectrum")? {
        "jonswap" => SpectrumKind::Jonswap {
            gamma: c.opt_f64("gamma")?.unwrap_or(3.3),
        },
        "pierson-moskowitz" => SpectrumKind::PiersonMoskowitz,
        other => {
            return Err(c.attr_err(
                "spectrum",
                format!("<wavespectrum> spectrum \"{other}\": expected jonswap or pierson-moskowitz"),
            ));
        }
    };
    let disc = match c.attr("discretization") {
        None => Discretisation::Stretched,
        Some(d) => Discretisation::parse(d).ok_or_else(|| {
            c.attr_err(
                "discretization",
                format!(
                    "discretization \"{d}\" is not one of {}",
                    Discretisation::NAMES.join(", ")
                ),
            )
        })?,
    };
    let waves = match c.opt_i64("waves")? {
        None => 50,
        Some(n) if (1..=100_000).contains(&n) => n as usize,
        Some(n) => return Err(c.attr_err("waves", format!("waves must be 1..100000, got {n}"))),
    };
    let seed = match c.opt_i64("randomseed")? {
        None => 0,
        Some(n) if n >= 0 => n as u64,
        Some(n) => return Err(c.attr_err("randomseed", format!("randomseed must be >= 0, got {n}"))),
    };
    let tp = pos("tp")?;
    let spectrum = Spectrum {
        kind,
        hs: pos("hs")?,
        tp,
    };
    let sea = IrregularSea::new(spectrum, pos("depth")?, g, waves, disc, seed);
    Ok(WaveZone {
        sea: WaveSea::Irregular(sea),
        g,
        swl,
        ramp: c.opt_f64("ramp")?.unwrap_or(2.0 * tp).max(0.0),
        return_current,
    })
}
