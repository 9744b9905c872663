//! `<special><inout>`: open inlet/outlet zones as DualSPHysics's `_FmtXML_InOut.xml` writes them
//! (see `crate::zones` for what they do).
//!
//! Read: `<inout>` with `<inoutzone>` children. In a zone: `refilling` (0 full, 1 below zsurf,
//! 2 advanced, for reverse flows; default 1), `inputtreatment` (0 keep, 1 convert, 2 remove; default 0), `layers`, the zone —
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
//! zones from `particles`, `circle` and the `rotate*` transforms.

use super::xml::{El, Result, unknown_element};
use crate::zones::{Absorbing, DensityMode, InputTreatment, Refilling, VelocityMode, ZoneDef, ZsurfMode};
use glam::DVec3;

mod velocity;
use velocity::{read_velocity, read_zsurf};

/// Reads a data file a scene names (relative to the scene), for the reader: its bytes (text
/// series, or meshes that may be binary).
pub type DataFiles<'f> = &'f dyn Fn(&str) -> std::result::Result<Vec<u8>, String>;

/// A data file as text.
pub(crate) fn text_file(files: DataFiles, name: &str) -> std::result::Result<String, String> {
    String::from_utf8(files(name)?).map_err(|_| "not UTF-8 text".to_string())
}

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

/// The positions of the fluid particles of a `mkfluid` (a zone given by `<particles>`).
pub type MkPoints<'a> = &'a dyn Fn(u16) -> Vec<DVec3>;

/// What a zone is read against: the case's dimension, spacing, the y of a 2D case's
/// particles, gravity, its data files and its fluid particles by mk.
#[derive(Clone, Copy)]
pub struct ZoneSite<'a> {
    pub three_d: bool,
    pub dp: f64,
    pub y2d: f64,
    pub g: f64,
    pub files: DataFiles<'a>,
    pub points_of: MkPoints<'a>,
}

/// Reads `<inout>`.
pub fn read_inout(el: &El, site: ZoneSite) -> Result<InOutDef> {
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
            zones.push(read_zone(&c, site)?);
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

fn read_zone(el: &El, site: ZoneSite) -> Result<ZoneDef> {
    let ZoneSite { dp, g, files, .. } = site;
    el.check_attrs(&[])?;
    el.check_children(ZONE_CHILDREN)?;
    let refilling = match int_choice(
        el,
        "refilling",
        1,
        &[0, 1, 2],
        "0 (full), 1 (below zsurf) or 2 (advanced, for reverse flows)",
    )? {
        0 => Refilling::Full,
        1 => Refilling::BelowZsurf,
        _ => Refilling::Advanced,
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
    let (origin, normal, tangents, extent) = read_geometry(el, site)?;
    check_buffer_size(el, extent, layers, dp, site.three_d)?;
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

/// The buffer's particles (layers × the opening's lattice) within the reader's bound, before
/// any is made: an opening of 1e300 m, or one far larger than the domain, is refused here.
fn check_buffer_size(el: &El, extent: [f64; 2], layers: u32, dp: f64, three_d: bool) -> Result<()> {
    let max = match el.ctx.max_nodes.get() {
        0 => super::casedef::MAX_LATTICE_NODES,
        n => n.min(super::casedef::MAX_LATTICE_NODES),
    };
    let across = |e: f64| {
        if e.is_finite() && e >= 0.0 {
            e / dp + 1.0
        } else {
            f64::INFINITY
        }
    };
    let n = layers as f64 * across(extent[0]) * if three_d { across(extent[1]) } else { 1.0 };
    if n > max as f64 {
        return Err(el.err(format!(
            "<inoutzone>: its opening ({} × {} m) and {layers} layers would make {n:.3e} buffer particles at dp = {dp}, more than {max}: check the zone's points and size",
            extent[0], extent[1]
        )));
    }
    Ok(())
}

fn read_geometry(el: &El, site: ZoneSite) -> Result<Geometry> {
    let ZoneSite { three_d, y2d, .. } = site;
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
            "particles" => return from_particles(&c, site),
            "circle" => {
                return Err(c.err(format!(
                    "<{want}><{}> is not implemented: define the zone by a {}",
                    c.name(),
                    if three_d { "<box>" } else { "<line>" }
                )));
            }
            _ => {
                return Err(unknown_element(
                    &c,
                    &z,
                    &[if three_d { "box" } else { "line" }, "particles"],
                ));
            }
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

/// `<particles mkfluid direction>`: a zone on the fluid particles of `mkfluid` (GenCase drew
/// them where the inlet's first buffer layer goes), its plane dp/2 in front of them along the
/// direction the fluid enters (`left` −x, `right` +x, `front` −y, `back` +y, `bottom` −z, `top`
/// +z, or `custom` with `<direction>`), its extent theirs across it. Those particles become the
/// buffer's first layer (the scene removes fluid in a buffer, and the buffer's lattice puts its
/// first layer where they were).
fn from_particles(c: &El, site: ZoneSite) -> Result<Geometry> {
    let ZoneSite {
        three_d,
        dp,
        y2d,
        points_of,
        ..
    } = site;
    c.check_attrs(&["mkfluid", "direction"])?;
    c.check_children(&["direction", "rotate"])?;
    if let Some(r) = c.child("rotate")? {
        r.check_attrs(&["angle", "centerx", "centery", "centerz", "anglesunits"])?;
        if r.opt_f64("angle")?.is_some_and(|a| a != 0.0) {
            return Err(
                r.err("<particles><rotate> (a turned zone) is a DualSPHysics feature surfzone does not implement yet")
            );
        }
    }
    let mk = c.i64("mkfluid")?;
    let mk = u16::try_from(mk).map_err(|_| c.attr_err("mkfluid", format!("<particles> mkfluid={mk}: not an mk")))?;
    let mut normal = match c.req_attr("direction")?.trim() {
        "left" => -DVec3::X,
        "right" => DVec3::X,
        "front" => -DVec3::Y,
        "back" => DVec3::Y,
        "bottom" => -DVec3::Z,
        "top" => DVec3::Z,
        "custom" => {
            let d = c.req_child("direction")?.xyz_or_zero()?;
            if !(d.length() > 0.0 && d.is_finite()) {
                return Err(c.err("<particles direction=\"custom\">: <direction> must be a non-zero vector"));
            }
            d
        }
        other => {
            return Err(c.attr_err(
                "direction",
                format!("<particles direction=\"{other}\">: expected left, right, front, back, top, bottom or custom"),
            ));
        }
    };
    if !three_d {
        normal.y = 0.0;
        if normal.length() == 0.0 {
            return Err(c.attr_err("direction", "<particles>: a 2D zone's direction needs an x or z part"));
        }
    }
    let normal = normal.normalize();
    let pts = points_of(mk);
    if pts.is_empty() {
        return Err(c.attr_err(
            "mkfluid",
            format!("<particles mkfluid=\"{mk}\">: the geometry drew no fluid particles of that mk"),
        ));
    }
    // The tangents: in 2D the x–z perpendicular; in 3D two axes across the normal.
    let tangents = if three_d {
        let up = if normal.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
        let t0 = up.cross(normal).normalize();
        [t0, normal.cross(t0).normalize()]
    } else {
        let t = DVec3::new(-normal.z, 0.0, normal.x);
        [if t.x + t.z < 0.0 { -t } else { t }, DVec3::ZERO]
    };
    let front = pts.iter().map(|p| p.dot(normal)).fold(f64::NEG_INFINITY, f64::max);
    let back = pts.iter().map(|p| p.dot(normal)).fold(f64::INFINITY, f64::min);
    if front - back > 0.5 * dp {
        return Err(c.attr_err(
            "mkfluid",
            format!(
                "<particles mkfluid=\"{mk}\">: its particles span {:.4} m along the direction; surfzone takes a zone from one layer of them",
                front - back
            ),
        ));
    }
    let span = |t: DVec3| {
        let v: Vec<f64> = pts.iter().map(|p| p.dot(t)).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi - lo)
    };
    let (a0, e0) = span(tangents[0]);
    let (a1, e1) = if three_d { span(tangents[1]) } else { (0.0, 0.0) };
    let mut origin = normal * (front + 0.5 * dp) + tangents[0] * a0 + tangents[1] * a1;
    if !three_d {
        origin.y = y2d;
    }
    Ok((origin, normal, tangents, [e0, e1]))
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
