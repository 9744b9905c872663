//! GenCase's drawing commands (`<geometry><commands><mainlist>`): the lattice each draws on, the
//! materials (`setmkfluid`, `setmkbound`), `setdrawmode`, shapes and lists, as GenCase runs them.

use super::casedef::MAX_LATTICE_NODES;
use super::geometry::{BoxFaces, DrawMode, Lattice, Material};
use super::xml::{El, Result, unknown_element};
use glam::DVec3;

/// Drawing state while the command list runs.
struct DrawState {
    current: Option<Option<Material>>,
    mode: DrawMode,
    offset: DVec3,
    fluidcount: i64,
    boundcount: i64,
}

pub(super) fn read_geometry(
    el: &El,
    fluidcount: i64,
    boundcount: i64,
    warnings: &mut Vec<String>,
) -> Result<(Lattice, bool, f64)> {
    el.check_attrs(&[])?;
    el.check_children(&["definition", "commands"])?;
    let def = el.req_child("definition")?;
    def.check_attrs(&["dp"])?;
    def.check_children(&["pointref", "pointmin", "pointmax"])?;
    let dp = def.f64("dp")?;
    if dp <= 0.0 {
        return Err(def.attr_err("dp", format!("<definition> dp must be > 0, found {dp}")));
    }
    let pref = def.child("pointref")?.map(|p| p.xyz()).transpose()?;
    let pmin = def.req_child("pointmin")?.xyz()?;
    if let Some(r) = pref {
        let off = (r - pmin) / dp;
        if (off - off.round()).abs().max_element() > 1e-6 {
            warnings.push(format!(
                "<pointref> ({}, {}, {}) is not on the lattice through <pointmin>: surfzone anchors the lattice at pointmin, as GenCase 4 does",
                r.x, r.y, r.z
            ));
        }
    }
    let pmax = def.req_child("pointmax")?.xyz()?;
    for a in 0..3 {
        if pmin[a] > pmax[a] {
            return Err(def.err(format!(
                "<pointmin> {} = {} is above <pointmax> {}",
                ["x", "y", "z"][a],
                pmin[a],
                pmax[a]
            )));
        }
    }
    let mut lattice = Lattice::new(dp, pmin, pmax, MAX_LATTICE_NODES).map_err(|n| {
        def.err(format!("the clip box [pointmin, pointmax] at dp = {dp} has {n} lattice nodes, more than {MAX_LATTICE_NODES}: check dp and the box"))
    })?;
    let cmds = el.req_child("commands")?;
    cmds.check_attrs(&[])?;
    cmds.check_children(&["mainlist", "list"])?;
    let lists: Vec<El> = cmds.children()?.into_iter().filter(|c| c.name() == "list").collect();
    let main = cmds.req_child("mainlist")?;
    let mut st = DrawState {
        current: None,
        mode: DrawMode::Solid,
        offset: DVec3::ZERO,
        fluidcount,
        boundcount,
    };
    run_commands(&main, &lists, &mut lattice, &mut st, 0)?;
    // 2D when the lattice has a single node along y (GenCase 4's rule).
    let three_d = lattice.n[1] > 1;
    Ok((lattice, three_d, dp))
}

const COMMANDS: &[&str] = &[
    "setmkfluid",
    "setmkbound",
    "setmkvoid",
    "setdrawmode",
    "setshapemode",
    "drawbox",
    "fillbox",
    "drawpolygon",
    "drawprism",
    "shapeout",
    "move",
    "matrixreset",
    "runlist",
];

fn run_commands(list: &El, lists: &[El], lat: &mut Lattice, st: &mut DrawState, depth: u32) -> Result<()> {
    if depth > 32 {
        return Err(list.err("<runlist> nests more than 32 levels deep (a list that calls itself?)"));
    }
    list.check_attrs(&["name", "printcall"])?;
    for c in list.children()? {
        match c.name() {
            "setmkfluid" | "setmkbound" => {
                c.check_attrs(&["mk"])?;
                let mk = c.i64("mk")?;
                let fluid = c.name() == "setmkfluid";
                let count = if fluid { st.fluidcount } else { st.boundcount };
                if mk < 0 || mk >= count {
                    return Err(c.attr_err(
                        "mk",
                        format!("<{}> mk={mk} is outside 0..{} set by <mkconfig>", c.name(), count - 1),
                    ));
                }
                let mk = mk as u16;
                st.current = Some(Some(if fluid {
                    Material::Fluid(mk)
                } else {
                    Material::Bound(mk)
                }));
            }
            "setmkvoid" => {
                c.check_attrs(&[])?;
                st.current = Some(None);
            }
            "setdrawmode" => {
                c.check_attrs(&["mode"])?;
                st.mode = match c.req_attr("mode")?.trim() {
                    "full" => DrawMode::Full,
                    "solid" => DrawMode::Solid,
                    "face" => DrawMode::Face,
                    "wire" => {
                        return Err(c.attr_err(
                            "mode",
                            "<setdrawmode> mode=\"wire\" (edges only) is not implemented; use full, solid or face",
                        ));
                    }
                    m => {
                        return Err(c.attr_err(
                            "mode",
                            format!("<setdrawmode> mode=\"{m}\": expected full, solid, face or wire"),
                        ));
                    }
                };
            }
            "setshapemode" | "shapeout" => {
                // Shape files for viewing the geometry: accepted; they do not change the particles.
                c.check_attrs(&["file", "reset", "format", "savenormal"])?;
            }
            "move" => st.offset += c.xyz()?,
            "matrixreset" => {
                c.check_attrs(&[])?;
                st.offset = DVec3::ZERO;
            }
            "drawbox" => {
                c.check_attrs(&[])?;
                c.check_children(&["boxfill", "point", "size", "endpoint"])?;
                let m = material(&c, st)?;
                let fill = c.req_child("boxfill")?;
                fill.check_attrs(&[])?;
                let faces = BoxFaces::parse(fill.text()).map_err(|w| {
                    fill.err(format!(
                        "<boxfill>: '{w}' is not solid, all, or a face (bottom, top, left, right, front, back)"
                    ))
                })?;
                let p = c.req_child("point")?.xyz()? + st.offset;
                let size = box_size(&c, p - st.offset)?;
                lat.draw_box(p, size, faces, st.mode, m);
            }
            "fillbox" => {
                c.check_attrs(&["x", "y", "z"])?;
                c.check_children(&["modefill", "point", "size", "endpoint"])?;
                let seed = DVec3::new(c.f64("x")?, c.f64("y")?, c.f64("z")?) + st.offset;
                let mf = c.req_child("modefill")?;
                mf.check_attrs(&[])?;
                if mf.text().trim() != "void" {
                    return Err(mf.err(format!(
                        "<modefill>{}</modefill>: surfzone implements 'void' (fill the empty nodes)",
                        mf.text()
                    )));
                }
                let Some(m) = material(&c, st)? else {
                    return Err(c.err("<fillbox> after <setmkvoid>: filling with void does nothing"));
                };
                let p = c.req_child("point")?.xyz()? + st.offset;
                let size = box_size(&c, p - st.offset)?;
                lat.fill_box(seed, p, size, m);
            }
            "drawpolygon" | "drawprism" => {
                c.check_attrs(&[])?;
                c.check_children(&["point"])?;
                let m = material(&c, st)?;
                let mut pts: Vec<DVec3> = Vec::new();
                for p in c.children()? {
                    pts.push(p.xyz()? + st.offset);
                }
                if c.name() == "drawpolygon" {
                    // A fan of face triangles from the first vertex.
                    if pts.len() < 3 {
                        return Err(c.err("<drawpolygon> needs at least 3 points"));
                    }
                    for w in 1..pts.len() - 1 {
                        lat.draw_triangle(pts[0], pts[w], pts[w + 1], m);
                    }
                } else {
                    // Bottom outline then top outline; GenCase draws only the prism's surface.
                    let n = pts.len() / 2;
                    if !pts.len().is_multiple_of(2) || n < 3 {
                        return Err(c.err("<drawprism> needs 2·n points (n >= 3): the bottom outline, then the top"));
                    }
                    if st.mode != DrawMode::Solid {
                        for w in 1..n - 1 {
                            lat.draw_triangle(pts[0], pts[w], pts[w + 1], m);
                            lat.draw_triangle(pts[n], pts[n + w], pts[n + w + 1], m);
                        }
                        for i in 0..n {
                            let j = (i + 1) % n;
                            lat.draw_triangle(pts[i], pts[j], pts[n + j], m);
                            lat.draw_triangle(pts[i], pts[n + j], pts[n + i], m);
                        }
                    }
                }
            }
            "runlist" => {
                c.check_attrs(&["name", "times"])?;
                let name = c.req_attr("name")?;
                let times = c.opt_i64("times")?.unwrap_or(1);
                let l = lists.iter().find(|l| l.attr("name") == Some(name)).ok_or_else(|| {
                    c.attr_err("name", format!("<runlist name=\"{name}\">: no <list> with that name"))
                })?;
                for _ in 0..times.max(0) {
                    run_commands(l, lists, lat, st, depth + 1)?;
                }
            }
            _ => return Err(unknown_element(&c, list, COMMANDS)),
        }
    }
    Ok(())
}

fn material(c: &El, st: &DrawState) -> Result<Option<Material>> {
    st.current.ok_or_else(|| {
        c.err(format!(
            "<{}> before any <setmkfluid>, <setmkbound> or <setmkvoid>",
            c.name()
        ))
    })
}

/// A box's extent from `<size>` or `<endpoint>`.
fn box_size(c: &El, p: DVec3) -> Result<DVec3> {
    match (c.child("size")?, c.child("endpoint")?) {
        (Some(s), None) => s.xyz(),
        (None, Some(e)) => Ok(e.xyz()? - p),
        _ => Err(c.err(format!("<{}> needs exactly one of <size> or <endpoint>", c.name()))),
    }
}
