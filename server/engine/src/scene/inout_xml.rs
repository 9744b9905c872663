//! `<special><inout>`: open inlet/outlet zones as DualSPHysics's `_FmtXML_InOut.xml` writes them
//! (see `crate::inout` for what they do).
//!
//! Read: `<inout>` with `<inoutzone>` children. In a zone: `refilling` (0 full, 1 below zsurf;
//! default 1), `inputtreatment` (0 keep, 1 convert, 2 remove; default 0), `layers`, the zone —
//! `<zone2d><line>` (point, point2, direction; 2D) or `<zone3d><box>` (point, size with one zero
//! side, direction along that side; 3D) —, `imposevelocity` (mode 0: `velocity v`, `velocity2 v
//! v2 z z2`, `velocity3 v v2 v3 z z2 z3`; mode 1: `velocitytimes`, `velocitytimes2`,
//! `velocitytimes3` of `timevalue`, or `velocityfile`, `velocityfile2`, `velocityfile3` CSVs;
//! mode 2: extrapolated), `imposerhop` (0 ρ0, 1 hydrostatic from zsurf, 2 extrapolated; default
//! 0), `imposezsurf` (0 `zsurf value`; 1 `zsurftimes` or `zsurffile`; 2 measured, with `zsurf0`,
//! `zsurfmin`, `zsurffit`; each with `remove`) and surfzone's `<absorbing swl depth>` with an
//! optional `<gaugedist value|valuedp>`.
//!
//! Accepted without effect (performance knobs of DualSPHysics's implementation): `memoryresize`,
//! `useboxlimit`, `refillingrate`, `extrapolatemode`, `resizetime`, `savevtk`. `determlimit` is
//! read: the determinant below which extrapolation falls back to Shepard. DualSPHysics's default
//! 1e+3 means zeroth order always; surfzone's default is 1e-3, first order where the fluid allows
//! (the rule), and a given value is honoured.
//!
//! `imposevelocity` mode 3 reads `gridveldata` CSVs (see [`read_grid`]); its `awas` is refused
//! (surfzone's `<absorbing>` does that job).
//!
//! Refused by name: `flowvelocity`, `jetcircle`,
//! `refilling` 2, zones from `particles`, `circle` and the `rotate*` transforms.

use super::xml::{El, Result, unknown_element};
use crate::inout::{
    Absorbing, CoupledInput, CoupledSample, DensityMode, InputTreatment, Profile, Refilling, Series, VelocityMode,
    WaveSea, WaveZone, ZoneDef, ZsurfMode,
};
use crate::waves::RegularWave;
use crate::waves::irregular::{Discretisation, IrregularSea};
use crate::waves::spectrum::{Spectrum, SpectrumKind};
use glam::DVec3;

/// Reads a data file a scene names (relative to the scene), for the reader.
pub type DataFiles<'f> = &'f dyn Fn(&str) -> std::result::Result<String, String>;

/// The zones, and the determinant limit of the extrapolation.
#[derive(Debug, Clone, PartialEq)]
pub struct InOutDef {
    pub zones: Vec<ZoneDef>,
    pub determ_limit: f64,
}

const INOUT_CHILDREN: &[&str] = &[
    "memoryresize",
    "useboxlimit",
    "determlimit",
    "extrapolatemode",
    "refillingrate",
    "inoutzone",
];
const ZONE_CHILDREN: &[&str] = &[
    "refilling",
    "inputtreatment",
    "layers",
    "zone2d",
    "zone3d",
    "imposevelocity",
    "imposerhop",
    "imposezsurf",
    "absorbing",
];

/// `<name value="..."/>` as a number.
fn num<'a>(el: &El<'a>, name: &str) -> Result<Option<(f64, El<'a>)>> {
    match el.child(name)? {
        Some(c) => {
            c.check_attrs(&["value"])?;
            Ok(Some((c.f64("value")?, c)))
        }
        None => Ok(None),
    }
}

fn int_choice(el: &El, name: &str, default: i64, allowed: &[i64], meaning: &str) -> Result<i64> {
    match num(el, name)? {
        None => Ok(default),
        Some((v, c)) => {
            if v.fract() == 0.0 && allowed.contains(&(v as i64)) {
                Ok(v as i64)
            } else {
                Err(c.attr_err("value", format!("<{name}> value {v}: expected {meaning}")))
            }
        }
    }
}

/// Reads `<inout>`; `y2d` is the y of a 2D case's particles.
pub fn read_inout(el: &El, three_d: bool, dp: f64, y2d: f64, g: f64, files: DataFiles) -> Result<InOutDef> {
    el.check_attrs(&["resizetime"])?;
    el.check_children(INOUT_CHILDREN)?;
    let determ_limit = match el.child("determlimit")? {
        None => 1e-3,
        Some(c) => {
            c.check_attrs(&["value"])?;
            let v = c.f64("value")?;
            if !(v > 0.0 && v.is_finite()) {
                return Err(c.attr_err("value", format!("<determlimit> must be > 0, got {v}")));
            }
            v
        }
    };
    let mut zones = Vec::new();
    for c in el.children()? {
        if c.name() == "inoutzone" {
            zones.push(read_zone(&c, three_d, dp, y2d, g, files)?);
        }
    }
    if zones.is_empty() {
        return Err(el.err("<inout> has no enabled <inoutzone>"));
    }
    Ok(InOutDef { zones, determ_limit })
}

fn point(el: &El, name: &str, three_d: bool, y2d: f64) -> Result<DVec3> {
    let c = el.req_child(name)?;
    c.check_attrs(&["x", "y", "z"])?;
    let mut p = c.xyz_or_zero()?;
    if !three_d {
        p.y = y2d;
    }
    Ok(p)
}

fn read_zone(el: &El, three_d: bool, dp: f64, y2d: f64, g: f64, files: DataFiles) -> Result<ZoneDef> {
    el.check_attrs(&[])?;
    el.check_children(ZONE_CHILDREN)?;
    let refilling = match int_choice(el, "refilling", 1, &[0, 1, 2], "0 (full) or 1 (below zsurf)")? {
        0 => Refilling::Full,
        1 => Refilling::BelowZsurf,
        _ => {
            let c = el.req_child("refilling")?;
            return Err(c.attr_err(
                "value",
                "<refilling> 2 (advanced, for reverse flows) is not implemented: use 0 or 1",
            ));
        }
    };
    let input = match int_choice(
        el,
        "inputtreatment",
        0,
        &[0, 1, 2],
        "0 (keep), 1 (convert) or 2 (remove)",
    )? {
        0 => InputTreatment::Keep,
        1 => InputTreatment::Convert,
        _ => InputTreatment::Remove,
    };
    let layers = match num(el, "layers")? {
        None => return Err(el.err("<inoutzone>: missing required element <layers> (the buffer's particle layers)")),
        Some((v, c)) => {
            if v.fract() != 0.0 || !(1.0..=64.0).contains(&v) {
                return Err(c.attr_err(
                    "value",
                    format!("<layers> must be a whole number from 1 to 64, got {v}"),
                ));
            }
            v as u32
        }
    };
    let (origin, normal, tangents, extent) = read_geometry(el, three_d, y2d)?;
    let velocity = read_velocity(el, g, files)?;
    let zsurf_el = el.child("imposezsurf")?;
    let (zsurf, remove_above_zsurf) = match &zsurf_el {
        None => (ZsurfMode::None, false),
        Some(z) => read_zsurf(z, dp, files)?,
    };
    let density = read_density(el)?;
    if zsurf == ZsurfMode::Wave && !matches!(velocity, VelocityMode::Wave(_)) {
        return Err(zsurf_el.as_ref().map_or_else(
            || el.err(""),
            |z| {
                z.attr_err(
                    "mode",
                    "<imposezsurf mode=\"wave\"> needs <imposevelocity mode=\"wave\">: the surface is that wave's",
                )
            },
        ));
    }
    if zsurf == ZsurfMode::Coupled && !matches!(velocity, VelocityMode::Coupled(_)) {
        return Err(zsurf_el.as_ref().map_or_else(
            || el.err(""),
            |z| {
                z.attr_err(
                    "mode",
                    "<imposezsurf mode=\"coupled\"> needs <imposevelocity mode=\"coupled\">: the surface is the peer's",
                )
            },
        ));
    }
    if matches!(velocity, VelocityMode::Coupled(_)) && normal.z.abs() > 1e-9 {
        return Err(el.err("<inoutzone> with <imposevelocity mode=\"coupled\">: the zone's direction must be horizontal (the peer's profiles are vertical)"));
    }
    if matches!(density, DensityMode::Hydrostatic | DensityMode::LinearWave) && zsurf == ZsurfMode::None {
        return Err(el.req_child("imposerhop")?.attr_err(
            "mode",
            "<imposerhop mode=\"1\"> (hydrostatic) needs the zone's <imposezsurf>",
        ));
    }
    if refilling == Refilling::BelowZsurf && zsurf == ZsurfMode::None {
        return Err(el.err(
            "<inoutzone>: refilling 1 (below zsurf, the default) needs <imposezsurf>; give one, or <refilling value=\"0\" />",
        ));
    }
    let absorbing = match el.child("absorbing")? {
        None => None,
        Some(a) => {
            a.check_attrs(&["swl", "depth", "period"])?;
            a.check_children(&["gaugedist"])?;
            let swl = a.f64("swl")?;
            let depth = a.f64("depth")?;
            if !(depth > 0.0 && depth.is_finite() && swl.is_finite()) {
                return Err(a.attr_err("depth", format!("<absorbing> depth must be > 0, got {depth}")));
            }
            let gauge_dist = match a.child("gaugedist")? {
                None => 5.0 * dp,
                Some(g) => {
                    g.check_attrs(&["value", "valuedp"])?;
                    match (g.opt_f64("value")?, g.opt_f64("valuedp")?) {
                        (Some(v), None) if v > 0.0 => v,
                        (None, Some(v)) if v > 0.0 => v * dp,
                        _ => return Err(g.err("<gaugedist>: give one of value or valuedp, > 0")),
                    }
                }
            };
            // The design period: given, else the zone's own wave's, else shallow water.
            let period = match a.opt_f64("period")? {
                Some(t) if t > 0.0 && t.is_finite() => Some(t),
                Some(t) => return Err(a.attr_err("period", format!("<absorbing> period must be > 0, got {t}"))),
                None => match &velocity {
                    VelocityMode::Wave(w) => Some(w.sea.period()),
                    _ => None,
                },
            };
            Some(Absorbing {
                swl,
                depth,
                gauge_dist,
                period,
            })
        }
    };
    if density == DensityMode::LinearWave && absorbing.and_then(|a| a.period).is_none() {
        return Err(el.req_child("imposerhop")?.attr_err(
            "wave",
            "<imposerhop wave=\"linear\"> needs the zone's <absorbing> with a design period (its period, or the zone's own wave)",
        ));
    }
    let mut velocity = velocity;
    if let VelocityMode::Coupled(c) = &mut velocity {
        // The grid: sections spread over the zone's horizontal extent, and η wanted at the
        // plane, over the buffer and at the absorbing gauge.
        let tmp = ZoneDef {
            origin,
            normal,
            tangents,
            extent,
            layers,
            refilling,
            input,
            velocity: VelocityMode::Extrapolated,
            density,
            zsurf: ZsurfMode::None,
            remove_above_zsurf,
            absorbing,
        };
        let (lo, hi) = tmp.section_range();
        let n = c.section.len();
        c.section = (0..n)
            .map(|i| {
                if n == 1 {
                    0.5 * (lo + hi)
                } else {
                    lo + (hi - lo) * i as f64 / (n - 1) as f64
                }
            })
            .collect();
        // u, w from the back of the buffer to the plane, every dp by default.
        let n = if c.xi.is_empty() {
            layers as usize + 1
        } else {
            c.xi.len()
        };
        let back = -(layers as f64) * dp;
        c.xi = (0..n)
            .map(|i| {
                if n == 1 {
                    0.0
                } else {
                    back * (1.0 - i as f64 / (n - 1) as f64)
                }
            })
            .collect();
        // η across the buffer too (its surface follows the wave there: `ZoneSet::surface_at`).
        c.eta_xi = c.xi.clone();
        if let Some(a) = absorbing {
            c.eta_xi.push(a.gauge_dist);
        }
    }
    Ok(ZoneDef {
        origin,
        normal,
        tangents,
        extent,
        layers,
        refilling,
        input,
        velocity,
        density,
        zsurf,
        remove_above_zsurf,
        absorbing,
    })
}

type Geometry = (DVec3, DVec3, [DVec3; 2], [f64; 2]);

fn read_geometry(el: &El, three_d: bool, y2d: f64) -> Result<Geometry> {
    let (want, other) = if three_d {
        ("zone3d", "zone2d")
    } else {
        ("zone2d", "zone3d")
    };
    if let Some(c) = el.child(other)? {
        return Err(c.err(format!(
            "<{other}> in a {}D case: use <{want}>",
            if three_d { 3 } else { 2 }
        )));
    }
    let z = el.req_child(want)?;
    z.check_attrs(&[])?;
    for c in z.children()? {
        match c.name() {
            "line" if !three_d => {}
            "box" if three_d => {}
            "particles" | "circle" => {
                return Err(c.err(format!(
                    "<{want}><{}> is not implemented: define the zone by a {}",
                    c.name(),
                    if three_d { "<box>" } else { "<line>" }
                )));
            }
            _ => return Err(unknown_element(&c, &z, &[if three_d { "box" } else { "line" }])),
        }
    }
    let shape = z.req_child(if three_d { "box" } else { "line" })?;
    shape.check_attrs(&[])?;
    for c in shape.children()? {
        if c.name().starts_with("rotate") {
            return Err(c.err(format!("<{}> (rotated zones) is not implemented", c.name())));
        }
    }
    let dir_el = shape.req_child("direction")?;
    dir_el.check_attrs(&["x", "y", "z"])?;
    let mut dir = dir_el.xyz_or_zero()?;
    if !three_d {
        dir.y = 0.0;
    }
    if !(dir.length() > 0.0 && dir.is_finite()) {
        return Err(dir_el.err("<direction> must be a non-zero vector (in 2D, with an x or z part)"));
    }
    let normal = dir.normalize();
    if !three_d {
        shape.check_children(&["point", "point2", "direction"])?;
        let a = point(&shape, "point", false, y2d)?;
        let b = point(&shape, "point2", false, y2d)?;
        let len = (b - a).length();
        if len <= 0.0 || len.is_nan() {
            return Err(shape.err("<line>: point and point2 must differ"));
        }
        let t = (b - a) / len;
        if t.dot(normal).abs() > 1e-6 {
            return Err(dir_el.err(format!(
                "<direction> must be perpendicular to the line (surfzone); the line runs along ({:.4}, {:.4})",
                t.x, t.z
            )));
        }
        return Ok((a, normal, [t, DVec3::ZERO], [len, 0.0]));
    }
    shape.check_children(&["point", "size", "direction"])?;
    let a = point(&shape, "point", true, y2d)?;
    let size_el = shape.req_child("size")?;
    size_el.check_attrs(&["x", "y", "z"])?;
    let size = size_el.xyz_or_zero()?;
    let zeros: Vec<usize> = (0..3).filter(|&i| size[i] == 0.0).collect();
    if zeros.len() != 1 || (0..3).any(|i| size[i] < 0.0) {
        return Err(size_el.err(format!(
            "<box><size> must have exactly one zero side (the zone's plane) and the others > 0, got {size}"
        )));
    }
    let axis = zeros[0];
    let mut unit = DVec3::ZERO;
    unit[axis] = 1.0;
    if normal.dot(unit).abs() < 1.0 - 1e-9 {
        return Err(dir_el.err(format!(
            "<direction> must be along the box's zero side ({}), as the zone's plane is perpendicular to it",
            ["x", "y", "z"][axis]
        )));
    }
    let others: Vec<usize> = (0..3).filter(|&i| i != axis).collect();
    let t = others.iter().map(|&i| {
        let mut e = DVec3::ZERO;
        e[i] = 1.0;
        e
    });
    let t: Vec<DVec3> = t.collect();
    Ok((a, normal, [t[0], t[1]], [size[others[0]], size[others[1]]]))
}

fn mode_of(el: &El, allowed: &[i64], meaning: &str) -> Result<i64> {
    match el.opt_f64("mode")? {
        None => Ok(0),
        Some(v) if v.fract() == 0.0 && allowed.contains(&(v as i64)) => Ok(v as i64),
        Some(v) => Err(el.attr_err("mode", format!("<{}> mode {v}: expected {meaning}", el.name()))),
    }
}

/// `<imposerhop mode>`; surfzone adds `wave="linear"` to mode 1: the pressure below the
/// surface as a linear wave of the zone's `<absorbing>` design period makes it (checked by the
/// caller, which has the absorbing element).
fn read_density(el: &El) -> Result<DensityMode> {
    let Some(r) = el.child("imposerhop")? else {
        return Ok(DensityMode::Fixed);
    };
    r.check_attrs(&["mode", "wave"])?;
    r.check_children(&[])?;
    let mode = match mode_of(&r, &[0, 1, 2], "0 (fixed), 1 (hydrostatic) or 2 (extrapolated)")? {
        0 => DensityMode::Fixed,
        1 => DensityMode::Hydrostatic,
        _ => DensityMode::Extrapolated,
    };
    match (r.attr("wave"), mode) {
        (None, _) => Ok(mode),
        (Some("linear"), DensityMode::Hydrostatic) => Ok(DensityMode::LinearWave),
        (Some("linear"), _) => Err(r.attr_err("wave", "<imposerhop wave=\"linear\"> needs mode 1 (hydrostatic)")),
        (Some(other), _) => Err(r.attr_err("wave", format!("<imposerhop> wave \"{other}\": expected linear"))),
    }
}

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
    let text = files(name).map_err(|e| c.attr_err("file", format!("<{}> file \"{name}\": {e}", c.name())))?;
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

fn read_velocity(el: &El, g: f64, files: DataFiles) -> Result<VelocityMode> {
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

fn read_zsurf(z: &El, dp: f64, files: DataFiles) -> Result<(ZsurfMode, bool)> {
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
    let text = files(name).map_err(|e| c.attr_err("file", format!("<gridveldata> file \"{name}\": {e}")))?;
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
