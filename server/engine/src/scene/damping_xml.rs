//! `<special><damping>`: damping zones as DualSPHysics's `_FmtXML_Damping.xml` writes them —
//! `dampingzone` (limitmin, limitmax, optional `domain` prism), `dampingbox` (directions,
//! limitmin/limitmax boxes of pointini–pointend) and `dampingcylinder` (point1, point2,
//! limitmin/limitmax radius), each with overlimit (default 0), redumax (10) and factorxyz (1).

use super::xml::{El, Result, unknown_element};
use crate::zones::damping::{BOX_FACES, DampingShape, DampingZone, PrismDomain};
use glam::{DVec2, DVec3};

const KINDS: &[&str] = &["dampingzone", "dampingbox", "dampingcylinder"];
const COMMON: &[&str] = &["overlimit", "redumax", "factorxyz"];

/// Reads the zones; in 2D the y parts of factors are irrelevant and left as given.
pub fn read_damping(el: &El) -> Result<Vec<DampingZone>> {
    el.check_attrs(&[])?;
    let mut zones = Vec::new();
    for c in el.children()? {
        let own: &[&str] = match c.name() {
            "dampingzone" => &["limitmin", "limitmax", "domain"],
            "dampingbox" => &["directions", "limitmin", "limitmax"],
            "dampingcylinder" => &["point1", "point2", "limitmin", "limitmax"],
            _ => return Err(unknown_element(&c, el, KINDS)),
        };
        c.check_attrs(&[])?;
        let allowed: Vec<&str> = own.iter().chain(COMMON).copied().collect();
        c.check_children(&allowed)?;
        let shape = match c.name() {
            "dampingzone" => plane(&c)?,
            "dampingbox" => boxed(&c)?,
            _ => cylinder(&c)?,
        };
        zones.push(common(&c, shape)?);
    }
    Ok(zones)
}

fn point(el: &El, name: &str) -> Result<DVec3> {
    let c = el.req_child(name)?;
    c.check_attrs(&["x", "y", "z"])?;
    c.xyz()
}

fn number<'a>(el: &El<'a>, name: &str, default: f64) -> Result<(f64, Option<El<'a>>)> {
    Ok(match el.child(name)? {
        Some(c) => {
            c.check_attrs(&["value"])?;
            (c.f64("value")?, Some(c))
        }
        None => (default, None),
    })
}

fn common<'a>(el: &El<'a>, shape: DampingShape) -> Result<DampingZone> {
    let (overlimit, at) = number(el, "overlimit", 0.0)?;
    let bad = |at: Option<El>, msg: String| match at {
        Some(c) => c.attr_err("value", msg),
        None => el.err(msg),
    };
    if !(overlimit >= 0.0 && overlimit.is_finite()) {
        return Err(bad(
            at,
            format!("<{}><overlimit> must be >= 0, got {overlimit}", el.name()),
        ));
    }
    let (redumax, at) = number(el, "redumax", 10.0)?;
    if !(redumax >= 0.0 && redumax.is_finite()) {
        return Err(bad(at, format!("<{}><redumax> must be >= 0, got {redumax}", el.name())));
    }
    let factor = match el.child("factorxyz")? {
        Some(c) => {
            c.check_attrs(&["x", "y", "z"])?;
            let f = c.xyz()?;
            if !(f.is_finite() && f.min_element() >= 0.0) {
                return Err(c.err(format!("<factorxyz> must be >= 0 in each component, got {f}")));
            }
            f
        }
        None => DVec3::ONE,
    };
    Ok(DampingZone {
        shape,
        overlimit,
        redumax,
        factor,
    })
}

fn plane(el: &El) -> Result<DampingShape> {
    let (a, b) = (point(el, "limitmin")?, point(el, "limitmax")?);
    let width = (b - a).length();
    if !(width > 0.0 && width.is_finite()) {
        return Err(el.err("<dampingzone>: limitmin and limitmax must be different points"));
    }
    let domain = match el.child("domain")? {
        None => None,
        Some(d) => {
            d.check_attrs(&["zmin", "zmax"])?;
            d.check_children(&["point1", "point2", "point3", "point4"])?;
            let zmin = d.opt_f64("zmin")?.unwrap_or(f64::NEG_INFINITY);
            let zmax = d.opt_f64("zmax")?.unwrap_or(f64::INFINITY);
            if zmin > zmax {
                return Err(d.err(format!("<domain>: zmin {zmin} is above zmax {zmax}")));
            }
            let mut quad = [DVec2::ZERO; 4];
            for (k, q) in quad.iter_mut().enumerate() {
                let c = d.req_child(&format!("point{}", k + 1))?;
                c.check_attrs(&["x", "y"])?;
                *q = DVec2::new(c.f64("x")?, c.f64("y")?);
            }
            Some(PrismDomain { zmin, zmax, quad })
        }
    };
    Ok(DampingShape::Plane {
        origin: a,
        normal: (b - a) / width,
        width,
        domain,
    })
}

fn corners(el: &El, name: &str) -> Result<(DVec3, DVec3)> {
    let c = el.req_child(name)?;
    c.check_attrs(&[])?;
    c.check_children(&["pointini", "pointend"])?;
    let (a, b) = (point(&c, "pointini")?, point(&c, "pointend")?);
    Ok((a.min(b), a.max(b)))
}

/// `directions`: comma-separated face names, `all`, and `-name` to switch one off, applied in
/// order (DualSPHysics's "all,-top,-left,-bottom").
fn directions(el: &El) -> Result<[bool; 6]> {
    let Some(c) = el.child("directions")? else {
        return Ok([true; 6]);
    };
    c.check_attrs(&["value"])?;
    let text = c.req_attr("value")?;
    let mut faces = [false; 6];
    for token in text.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let (on, name) = match token.strip_prefix('-') {
            Some(rest) => (false, rest.trim()),
            None => (true, token),
        };
        if name == "all" {
            faces = [on; 6];
            continue;
        }
        let k = BOX_FACES.iter().position(|f| *f == name).ok_or_else(|| {
            c.attr_err(
                "value",
                format!("<directions>: \"{name}\" is not a face (all, {})", BOX_FACES.join(", ")),
            )
        })?;
        faces[k] = on;
    }
    Ok(faces)
}

fn boxed(el: &El) -> Result<DampingShape> {
    let faces = directions(el)?;
    let inner = corners(el, "limitmin")?;
    let outer = corners(el, "limitmax")?;
    for (k, name) in BOX_FACES.iter().enumerate() {
        let a = k / 2;
        let gap = if k % 2 == 0 {
            inner.0[a] - outer.0[a]
        } else {
            outer.1[a] - inner.1[a]
        };
        if faces[k] && gap.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(el.err(format!(
                "<dampingbox>: on its {name} face the limitmax box must lie beyond the limitmin box \
                 (gap {gap}); switch the face off in <directions> if it is not damped"
            )));
        }
    }
    Ok(DampingShape::Box { inner, outer, faces })
}

fn cylinder(el: &El) -> Result<DampingShape> {
    let (p1, p2) = (point(el, "point1")?, point(el, "point2")?);
    let len = (p2 - p1).length();
    if !(len > 0.0 && len.is_finite()) {
        return Err(el.err("<dampingcylinder>: point1 and point2 must be different points"));
    }
    let radius = |name: &str| -> Result<f64> {
        let c = el.req_child(name)?;
        c.check_attrs(&["radius"])?;
        let r = c.f64("radius")?;
        if !(r >= 0.0 && r.is_finite()) {
            return Err(c.attr_err("radius", format!("<{name}> radius must be >= 0, got {r}")));
        }
        Ok(r)
    };
    let (rmin, rmax) = (radius("limitmin")?, radius("limitmax")?);
    if rmax.partial_cmp(&rmin) != Some(std::cmp::Ordering::Greater) {
        return Err(el.err(format!(
            "<dampingcylinder>: limitmax radius {rmax} must exceed limitmin radius {rmin}"
        )));
    }
    Ok(DampingShape::Cylinder {
        point: p1,
        axis: (p2 - p1) / len,
        rmin,
        rmax,
    })
}
