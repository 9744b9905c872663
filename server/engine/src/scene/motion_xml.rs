//! `<motion>`: `objreal ref=mkbound` with `begin` and chains of movements.

use super::inout_xml::DataFiles;
use super::xml::{El, Result, unknown_element};
use crate::motion::{Begin, BodyMotion, Movement, MovementDef, Turn1};
use glam::DVec3;

const MOVEMENTS: &[&str] = &[
    "begin",
    "wait",
    "mvnull",
    "mvrect",
    "mvrectace",
    "mvrectsinu",
    "mvrot",
    "mvrotace",
    "mvrotsinu",
    "mvfile",
    "mvrectfile",
    "mvpredef",
    "mvrotfile",
];
const UNIMPLEMENTED: &[&str] = &["mvcir", "mvcirace", "mvcirsinu", "mvrotadvfile", "mvpathfile"];

pub fn read_motion<'a>(el: &El<'a>, _two_d: bool, files: DataFiles) -> Result<Vec<(BodyMotion, El<'a>)>> {
    el.check_attrs(&[])?;
    let mut out: Vec<(BodyMotion, El<'a>)> = Vec::new();
    for obj in el.children()? {
        match obj.name() {
            "objreal" => {
                obj.check_attrs(&["ref"])?;
                let r = obj.i64("ref")?;
                if !(0..=u16::MAX as i64).contains(&r) {
                    return Err(obj.attr_err("ref", format!("<objreal> ref={r} is not a valid mkbound")));
                }
                if out.iter().any(|(m, _)| m.mkbound as i64 == r) {
                    return Err(obj.err(format!("mkbound {r} has two <objreal> motions")));
                }
                out.push((read_object(&obj, r as u16, files)?, obj));
            }
            "obj" => {
                return Err(
                    obj.err("<obj> (virtual parent motions) is not implemented; give each <objreal> its own motion")
                );
            }
            _ => return Err(unknown_element(&obj, el, &["objreal"])),
        }
    }
    Ok(out)
}

fn read_object(obj: &El, mkbound: u16, files: DataFiles) -> Result<BodyMotion> {
    let mut body = BodyMotion {
        mkbound,
        begins: Vec::new(),
        movements: Vec::new(),
    };
    for c in obj.children()? {
        let name = c.name();
        if UNIMPLEMENTED.contains(&name) {
            return Err(c.err(format!(
                "<{name}>: this movement type is not implemented yet (implemented: {})",
                MOVEMENTS[1..].join(", ")
            )));
        }
        if name == "begin" {
            c.check_attrs(&["mov", "start", "finish"])?;
            let finish = c.opt_f64("finish")?.filter(|f| *f >= 0.0);
            body.begins.push(Begin {
                mov: c.i64("mov")?,
                start: c.opt_f64("start")?.unwrap_or(0.0),
                finish,
            });
            continue;
        }
        if !MOVEMENTS.contains(&name) {
            return Err(unknown_element(&c, obj, MOVEMENTS));
        }
        let id = c.i64("id")?;
        if id <= 0 {
            return Err(c.attr_err("id", format!("<{name}> id must be > 0, found {id}")));
        }
        if body.movements.iter().any(|m| m.id == id) {
            return Err(c.attr_err("id", format!("<{name}> id {id} is used twice in this <objreal>")));
        }
        let duration = if name == "mvnull" { None } else { c.opt_f64("duration")? };
        if let Some(d) = duration
            && d < 0.0
        {
            return Err(c.attr_err(
                "duration",
                "negative durations (instantaneous movements) are not implemented",
            ));
        }
        let next = c.opt_i64("next")?.unwrap_or(0);
        let vec = |n: &str| -> Result<Option<DVec3>> { c.child(n)?.map(|e| e.xyz_or_zero()).transpose() };
        let to_rad = || -> Result<f64> {
            match c.attr("anglesunits").unwrap_or("degrees") {
                "degrees" => Ok(std::f64::consts::PI / 180.0),
                "radians" => Ok(1.0),
                u => Err(c.attr_err(
                    "anglesunits",
                    format!("anglesunits=\"{u}\": expected degrees or radians"),
                )),
            }
        };
        // `<x ang="…"/>` or `<x v="…"/>`: one angle, or None where the element is absent.
        let angle = |n: &str, attr: &str| -> Result<Option<f64>> {
            match c.child(n)? {
                None => Ok(None),
                Some(e) => {
                    e.check_attrs(&[attr])?;
                    Ok(Some(e.f64(attr)?))
                }
            }
        };
        let axis = || -> Result<(DVec3, DVec3)> { Ok((c.req_child("axisp1")?.xyz()?, c.req_child("axisp2")?.xyz()?)) };
        let movement = match name {
            "wait" | "mvnull" => {
                c.check_attrs(&["id", "duration", "next"])?;
                c.check_children(&[])?;
                Movement::Rest
            }
            "mvrect" => {
                c.check_attrs(&["id", "duration", "next"])?;
                c.check_children(&["vel"])?;
                Movement::Velocity(c.req_child("vel")?.xyz_or_zero()?)
            }
            "mvrectace" => {
                c.check_attrs(&["id", "duration", "next"])?;
                c.check_children(&["ace", "velini"])?;
                Movement::Acceleration {
                    ace: c.req_child("ace")?.xyz_or_zero()?,
                    velini: vec("velini")?,
                }
            }
            "mvrot" | "mvrotace" | "mvrotsinu" | "mvrotfile" => {
                c.check_attrs(&["id", "duration", "next", "anglesunits"])?;
                c.check_children(&[
                    "vel", "ace", "velini", "freq", "ampl", "phase", "file", "axisp1", "axisp2",
                ])?;
                let k = to_rad()?;
                let (p1, p2) = axis()?;
                let need = |n: &str, attr: &str| -> Result<f64> {
                    angle(n, attr)?.ok_or_else(|| c.err(format!("<{name}>: missing required element <{n}>")))
                };
                let turn = match name {
                    "mvrot" => Turn1::Velocity(need("vel", "ang")? * k),
                    "mvrotace" => Turn1::Acceleration {
                        ace: need("ace", "ang")? * k,
                        velini: angle("velini", "ang")?.map(|w| w * k),
                    },
                    "mvrotsinu" => Turn1::Sinusoid {
                        freq: need("freq", "v")?,
                        ampl: need("ampl", "v")? * k,
                        phase: angle("phase", "v")?.map(|p| p * k),
                    },
                    _ => {
                        let f = c.req_child("file")?;
                        let rows = read_rows(&f, files, &[0, 1])?;
                        Turn1::Series {
                            times: rows.iter().map(|r| r[0]).collect(),
                            angles: rows.iter().map(|r| r[1] * k).collect(),
                        }
                    }
                };
                Movement::Rotation { p1, p2, turn }
            }
            "mvfile" | "mvrectfile" | "mvpredef" => {
                c.check_attrs(&["id", "duration", "next"])?;
                c.check_children(&["file"])?;
                let f = c.req_child("file")?;
                f.check_attrs(&["name", "fields", "fieldtime", "fieldx", "fieldy", "fieldz"])?;
                let col = |a: &str| -> Result<Option<usize>> {
                    match f.opt_i64(a)? {
                        None => Ok(None),
                        Some(v) if v >= 0 => Ok(Some(v as usize)),
                        Some(v) => Err(f.attr_err(a, format!("<file> {a}={v}: a column index >= 0"))),
                    }
                };
                let tcol = col("fieldtime")?.unwrap_or(0);
                let xyz = [col("fieldx")?, col("fieldy")?, col("fieldz")?];
                if xyz.iter().all(Option::is_none) {
                    return Err(f.err("<file>: give at least one of fieldx, fieldy, fieldz"));
                }
                let mut cols = vec![tcol];
                cols.extend(xyz.iter().flatten());
                let rows = read_rows(&f, files, &cols)?;
                let pos = rows
                    .iter()
                    .map(|r| {
                        let mut k = 1;
                        let mut p = DVec3::ZERO;
                        for (a, c) in xyz.iter().enumerate() {
                            if c.is_some() {
                                p[a] = r[k];
                                k += 1;
                            }
                        }
                        p
                    })
                    .collect();
                Movement::Path {
                    times: rows.iter().map(|r| r[0]).collect(),
                    pos,
                }
            }
            _ => {
                c.check_attrs(&["id", "duration", "next", "anglesunits"])?;
                c.check_children(&["freq", "ampl", "phase"])?;
                let to_rad = to_rad()?;
                Movement::Sinusoid {
                    freq: c.req_child("freq")?.xyz_or_zero()?,
                    ampl: c.req_child("ampl")?.xyz_or_zero()?,
                    phase: vec("phase")?.map(|p| p * to_rad),
                }
            }
        };
        body.movements.push(MovementDef {
            id,
            duration,
            next,
            movement,
        });
    }
    if body.begins.is_empty() {
        return Err(obj.err(format!("<objreal ref=\"{mkbound}\"> has no <begin>")));
    }
    for b in &body.begins {
        if !body.movements.iter().any(|m| m.id == b.mov) {
            return Err(obj.err(format!("<begin mov=\"{}\">: no movement with that id", b.mov)));
        }
    }
    for m in &body.movements {
        if m.next != 0 && !body.movements.iter().any(|x| x.id == m.next) {
            return Err(obj.err(format!(
                "movement {} has next=\"{}\", which does not exist",
                m.id, m.next
            )));
        }
    }
    Ok(body)
}

/// The rows of a motion file (`<file name="…"/>`: numbers separated by blanks, commas or
/// semicolons, one time a row; lines that are not numbers, such as a header, are skipped),
/// keeping columns `cols` in that order. Times must increase.
fn read_rows(f: &El, files: DataFiles, cols: &[usize]) -> Result<Vec<Vec<f64>>> {
    let name = f.req_attr("name")?;
    let text = super::inout_xml::text_file(files, name)
        .map_err(|e| f.attr_err("name", format!("<file> name=\"{name}\": {e}")))?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let cells: Vec<f64> = line
            .split(|ch: char| ch.is_whitespace() || ch == ',' || ch == ';')
            .filter(|s| !s.is_empty())
            .map_while(|s| s.parse::<f64>().ok())
            .collect();
        if cells.is_empty() {
            continue;
        }
        let Some(row) = cols
            .iter()
            .map(|&c| cells.get(c).copied())
            .collect::<Option<Vec<f64>>>()
        else {
            return Err(f.attr_err(
                "name",
                format!(
                    "<file> \"{name}\" line {}: fewer than {} columns",
                    k + 1,
                    cols.iter().max().unwrap_or(&0) + 1
                ),
            ));
        };
        if let Some(last) = rows.last()
            && row[0] < last[0]
        {
            return Err(f.attr_err(
                "name",
                format!("<file> \"{name}\" line {}: time {} goes back", k + 1, row[0]),
            ));
        }
        // A repeated time (a file's first rows often repeat t = 0) keeps the later row.
        if rows.last().is_some_and(|l| l[0] == row[0]) {
            rows.pop();
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(f.attr_err("name", format!("<file> \"{name}\" holds no rows of numbers")));
    }
    Ok(rows)
}
