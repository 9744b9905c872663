//! Initial conditions on the particles GenCase made: `<casedef><initials>` (GenCase's
//! template) and `<execution><special><initialize>` (`_FmtXML_Initialize.xml`).
//!
//! - velocity: `<initials><velocity mkfluid x y z>` (a uniform vector), or with a `<direction>`
//!   and a profile along z: `<velocity v>` uniform, `<velocity2 v z v2 z2>` linear through the
//!   two points, `<velocity3 v z v2 z2 v3 z3>` the parabola through the three (Lagrange's form),
//!   in the direction's unit vector; `<special><initialize><fluidvelocity>` the same with a
//!   direction; `<onlypos><posmin/><posmax/>` limits either to a box (missing bounds open).
//! - `<initials><move mkfluid|mkbound x y z>` and `<rotateaxis mk… angle anglesunits>` with
//!   `axisp1`, `axisp2` move a mk's particles (the rotation right-handed about p2 − p1, as the
//!   geometry's `drawrotate`).
//! - `<initials><densitydepth mkfluid>` asks for the hydrostatic density by depth, which is
//!   what surfzone gives fluid anyway (`rhopgradient`): accepted.
//! - `<initialize><boundnormal_*>` set mDBC normals: accepted with a warning, surfzone computes
//!   them from the lattice (docs/scenes.md).

use super::xml::{El, Result, unknown_element};
use crate::particles::Particles;
use glam::{DQuat, DVec3};

/// The mk (as in the particles) an element names with `mkfluid` or `mkbound`.
fn mk_of(c: &El, fluidcount: u16, fluid_only: bool) -> Result<u16> {
    match (c.opt_i64("mkfluid")?, c.opt_i64("mkbound")?) {
        (Some(f), None) if f >= 0 => Ok(f as u16 + 1),
        (None, Some(b)) if b >= 0 && !fluid_only => Ok(b as u16 + fluidcount + 1),
        _ if fluid_only => Err(c.err(format!("<{}>: give mkfluid", c.name()))),
        _ => Err(c.err(format!("<{}>: give one of mkfluid or mkbound", c.name()))),
    }
}

/// `<onlypos>`: the box a setting is limited to (missing bounds open).
fn only_pos(c: &El) -> Result<(DVec3, DVec3)> {
    let (mut lo, mut hi) = (DVec3::splat(f64::NEG_INFINITY), DVec3::splat(f64::INFINITY));
    if let Some(o) = c.child("onlypos")? {
        o.check_children(&["posmin", "posmax"])?;
        for (name, slot) in [("posmin", &mut lo), ("posmax", &mut hi)] {
            if let Some(p) = o.child(name)? {
                p.check_attrs(&["x", "y", "z"])?;
                for (k, a) in ["x", "y", "z"].iter().enumerate() {
                    if let Some(v) = p.opt_f64(a)? {
                        slot[k] = v;
                    }
                }
            }
        }
    }
    Ok((lo, hi))
}

/// A velocity setting: the vector at each height z.
enum Profile {
    Uniform(DVec3),
    Along(DVec3, Vec<(f64, f64)>),
}

impl Profile {
    fn at(&self, z: f64) -> DVec3 {
        match self {
            Profile::Uniform(v) => *v,
            Profile::Along(dir, pts) => {
                // Lagrange's polynomial through the (z, v) points: constant, linear or parabolic.
                let mut v = 0.0;
                for (i, &(zi, vi)) in pts.iter().enumerate() {
                    let mut l = 1.0;
                    for (j, &(zj, _)) in pts.iter().enumerate() {
                        if i != j {
                            l *= (z - zj) / (zi - zj);
                        }
                    }
                    v += vi * l;
                }
                *dir * v
            }
        }
    }
}

fn profile(c: &El) -> Result<Profile> {
    if c.child("direction")?.is_none() {
        return Ok(Profile::Uniform(c.xyz_or_zero_of(&["mkfluid", "mkbound"])?));
    }
    let dir = c.req_child("direction")?.xyz()?;
    if dir.length() == 0.0 {
        return Err(c.err(format!("<{}><direction> has zero length", c.name())));
    }
    let dir = dir.normalize();
    let forms = [("velocity", 1), ("velocity2", 2), ("velocity3", 3)];
    for (name, n) in forms {
        if let Some(v) = c.child(name)? {
            let mut pts = Vec::new();
            for k in 1..=n {
                let suffix = if k == 1 { String::new() } else { k.to_string() };
                let vk = v.f64(&format!("v{suffix}"))?;
                let zk = if n == 1 { 0.0 } else { v.f64(&format!("z{suffix}"))? };
                pts.push((zk, vk));
            }
            if pts.windows(2).any(|w| w[0].0 == w[1].0) || (n == 3 && pts[0].0 == pts[2].0) {
                return Err(v.err(format!("<{name}>: the heights z must differ")));
            }
            return Ok(Profile::Along(dir, pts));
        }
    }
    Err(c.err(format!("<{}>: give <velocity>, <velocity2> or <velocity3>", c.name())))
}

fn set_velocity(c: &El, p: &mut Particles, mk: u16) -> Result<()> {
    let prof = profile(c)?;
    let (lo, hi) = only_pos(c)?;
    for i in 0..p.len() {
        let x = p.pos[i];
        if p.mk[i] == mk && p.kind[i].is_fluid() && x.cmpge(lo).all() && x.cmple(hi).all() {
            p.vel[i] = prof.at(x.z).as_vec3();
        }
    }
    Ok(())
}

/// `<casedef><initials>`.
pub fn apply_initials(el: &El, p: &mut Particles, fluidcount: u16) -> Result<()> {
    el.check_attrs(&[])?;
    for c in el.children()? {
        match c.name() {
            "velocity" => {
                let mk = mk_of(&c, fluidcount, true)?;
                set_velocity(&c, p, mk)?;
            }
            "move" => {
                let mk = mk_of(&c, fluidcount, false)?;
                let d = c.xyz_or_zero_of(&["mkfluid", "mkbound"])?;
                for i in (0..p.len()).filter(|&i| p.mk[i] == mk) {
                    p.pos[i] += d;
                }
            }
            "rotateaxis" => {
                c.check_attrs(&["mkfluid", "mkbound", "angle", "anglesunits"])?;
                let mk = mk_of(&c, fluidcount, false)?;
                let mut ang = c.f64("angle")?;
                match c.attr("anglesunits").unwrap_or("degrees") {
                    "degrees" => ang = ang.to_radians(),
                    "radians" => {}
                    u => {
                        return Err(c.attr_err(
                            "anglesunits",
                            format!("anglesunits=\"{u}\": expected degrees or radians"),
                        ));
                    }
                }
                let (a, b) = (c.req_child("axisp1")?.xyz()?, c.req_child("axisp2")?.xyz()?);
                if (b - a).length() == 0.0 {
                    return Err(c.err("<rotateaxis>: axisp1 and axisp2 coincide"));
                }
                let q = DQuat::from_axis_angle((b - a).normalize(), ang);
                for i in (0..p.len()).filter(|&i| p.mk[i] == mk) {
                    p.pos[i] = a + q * (p.pos[i] - a);
                }
            }
            "densitydepth" => {}
            _ => c.soft(unknown_element(
                &c,
                el,
                &["velocity", "move", "rotateaxis", "densitydepth"],
            )),
        }
    }
    Ok(())
}

/// `<execution><special><initialize>`.
pub fn apply_initialize(el: &El, p: &mut Particles, fluidcount: u16) -> Result<()> {
    el.check_attrs(&[])?;
    for c in el.children()? {
        match c.name() {
            "fluidvelocity" => {
                let mk = mk_of(&c, fluidcount, true)?;
                set_velocity(&c, p, mk)?;
            }
            n if n.starts_with("boundnormal_") => c.warn(format!(
                "<{n}>: surfzone computes mDBC's wall normals from its own lattice (docs/scenes.md), not from this setting"
            )),
            _ => c.soft(unknown_element(&c, el, &["fluidvelocity", "boundnormal_set", "boundnormal_plane"])),
        }
    }
    Ok(())
}
