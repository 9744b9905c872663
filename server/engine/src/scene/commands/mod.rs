//! GenCase's drawing commands (`<geometry><commands><mainlist>`): the lattice each draws on, the
//! materials (`setmkfluid`, `setmkbound`, `setmknext*`), the draw mode, the transformation
//! matrix (`move`, `rotate`, `rotateline`, `scale`, `matrix*`), the shapes (`shapes`), the fills
//! and redraws, lists and GenCase's variables (`vars`), run in order as GenCase runs them.
//!
//! The transformation follows GenCase 4 (measured against its binary): each `move`, `rotate`
//! or `scale` multiplies the current matrix on the right, so the last one given acts first on a
//! shape's points; `rotate ang` turns by `ang` degrees clockwise about its axis, seen from the
//! axis' tip (a right-handed turn by −ang).

mod bathymetry;
mod fills;
mod mesh;
mod mesh_files;
mod shapes;
mod vars;

pub(super) use vars::read_predefinition;

use super::casedef::MAX_LATTICE_NODES;
use super::geometry::{DrawMode, Lattice, Material};
use super::inout_xml::DataFiles;
use super::xml::{El, Result, unknown_element};
use glam::{DAffine3, DQuat, DVec3};

/// Drawing state while the command list runs.
pub(super) struct DrawState<'f> {
    /// The scene's data files (meshes).
    files: DataFiles<'f>,
    current: Option<Option<Material>>,
    mode: DrawMode,
    matrix: DAffine3,
    saved: Vec<DAffine3>,
    fluidcount: i64,
    boundcount: i64,
    /// `setactive drawpoints`: shapes make particles (false: shapes only for mDBC's normals).
    draw_points: bool,
    /// `setmknextfluid` / `setmknextbound`: each shape takes the next mk.
    next_fluid: bool,
    next_bound: bool,
    /// `setlinebegin` / `drawlineto`: where the next line starts.
    line_at: Option<DVec3>,
}

impl DrawState<'_> {
    /// A point of a shape, in world coordinates.
    fn tp(&self, p: DVec3) -> DVec3 {
        self.matrix.transform_point3(p)
    }

    /// Whether the matrix only translates (boxes stay on the lattice's axes).
    fn translation_only(&self) -> bool {
        self.matrix.matrix3 == glam::DMat3::IDENTITY
    }

    /// The material the next shape draws with, and advances `setmknext*`.
    fn take_material(&mut self, c: &El) -> Result<Option<Material>> {
        let m = self.current.ok_or_else(|| {
            c.err(format!(
                "<{}> before any <setmkfluid>, <setmkbound> or <setmkvoid>",
                c.name()
            ))
        })?;
        match m {
            Some(Material::Fluid(k)) if self.next_fluid => {
                self.current = Some(Some(Material::Fluid(k + 1)));
            }
            Some(Material::Bound(k)) if self.next_bound => {
                self.current = Some(Some(Material::Bound(k + 1)));
            }
            _ => {}
        }
        Ok(m)
    }
}

pub(super) fn read_geometry(
    el: &El,
    fluidcount: i64,
    boundcount: i64,
    warnings: &mut Vec<String>,
    files: DataFiles,
) -> Result<(Lattice, bool, f64)> {
    el.check_attrs(&[])?;
    el.check_children(&["predefinition", "definition", "commands"])?;
    let def = el.req_child("definition")?;
    def.check_attrs(&["dp"])?;
    def.check_children(&["pointref", "pointmin", "pointmax"])?;
    let dp = def.f64("dp")?;
    if dp <= 0.0 {
        return Err(def.attr_err("dp", format!("<definition> dp must be > 0, found {dp}")));
    }
    // GenCase's predefined variable: the particle spacing.
    let _ = el.ctx.vars.borrow_mut().set("Dp", dp, false);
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
    el.ctx.vars.borrow_mut().lattice = Some((pmin.to_array(), dp));
    let max = match el.ctx.max_nodes.get() {
        0 => MAX_LATTICE_NODES,
        n => n.min(MAX_LATTICE_NODES),
    };
    let mut lattice = Lattice::new(dp, pmin, pmax, max).map_err(|n| {
        def.err(format!(
            "the clip box [pointmin, pointmax] at dp = {dp} has {n} {} {max}: check dp and the box",
            crate::scene::LATTICE_TOO_LARGE
        ))
    })?;
    let cmds = el.req_child("commands")?;
    cmds.check_attrs(&[])?;
    cmds.check_children(&["mainlist", "list"])?;
    let lists: Vec<El> = cmds.children()?.into_iter().filter(|c| c.name() == "list").collect();
    let main = cmds.req_child("mainlist")?;
    let mut st = DrawState {
        files,
        current: None,
        mode: DrawMode::Solid,
        matrix: DAffine3::IDENTITY,
        saved: Vec::new(),
        fluidcount,
        boundcount,
        draw_points: true,
        next_fluid: false,
        next_bound: false,
        line_at: None,
    };
    run_commands(&main, &lists, &mut lattice, &mut st, 0)?;
    // 2D when the lattice has a single node along y (GenCase 4's rule).
    let three_d = lattice.n[1] > 1;
    Ok((lattice, three_d, dp))
}

/// The drawing commands surfzone runs, beside the variable commands (`vars`); the rest of
/// GenCase's are named as not implemented yet.
const COMMANDS: &[&str] = &[
    "setmkfluid",
    "setmkbound",
    "setmkvoid",
    "setmknextfluid",
    "setmknextbound",
    "setmknextauto",
    "setmkbackvoid",
    "setmkbackfluid",
    "setmkbackbound",
    "setmkbackclear",
    "setdrawmode",
    "setshapemode",
    "shapeout",
    "cellsout",
    "pointsmkout",
    "debugout",
    "printf",
    "abort",
    "setactive",
    "setnormalinvert",
    "setfrdrawmode",
    "setdpctes",
    "resetdraw",
    "move",
    "scale",
    "rotate",
    "rotateline",
    "matrixreset",
    "matrixsave",
    "matrixload",
    "drawpoint",
    "drawpoints",
    "setlinebegin",
    "drawlineto",
    "drawline",
    "drawlines",
    "drawtriangle",
    "drawquadri",
    "drawtrianglesstrip",
    "drawtrianglesfan",
    "drawpolygon",
    "drawtriangles",
    "drawbox",
    "drawprism",
    "drawpyramid",
    "drawbeach",
    "drawextrude",
    "drawsphere",
    "drawcylinder",
    "drawwave",
    "drawfilestl",
    "drawfileply",
    "drawfilevtk",
    "drawbathymetry",
    "fillbox",
    "fillpoint",
    "fillvoidpoint",
    "fillprism",
    "fillfigure",
    "redraw",
    "redrawnear",
    "redrawnearbox",
    "redrawbox",
    "runlist",
];

fn run_commands(list: &El, lists: &[El], lat: &mut Lattice, st: &mut DrawState<'_>, depth: u32) -> Result<()> {
    if depth > 32 {
        return Err(list.err("<runlist> nests more than 32 levels deep (a list that calls itself?)"));
    }
    list.check_attrs(&["name", "printcall"])?;
    for c in list.children()? {
        // GenCase's `if` on any command: the command runs only where the expression holds.
        if let Some(cond) = c.raw_attr("if") {
            let e = cond.trim().trim_start_matches('#');
            match c.ctx.vars.borrow().eval(e) {
                Ok(0.0) => continue,
                Ok(_) => {}
                Err(why) => return Err(c.attr_err("if", format!("<{}> if=\"{cond}\": {why}", c.name()))),
            }
        }
        if vars::run(&c)? {
            continue;
        }
        if shapes::run(&c, lat, st)? {
            continue;
        }
        match c.name() {
            "setmkfluid" | "setmkbound" => {
                c.check_attrs(&["mk", "if"])?;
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
                c.check_attrs(&["if"])?;
                st.current = Some(None);
            }
            "drawfilestl" | "drawfileply" | "drawfilevtk" => {
                let m = st.take_material(&c)?;
                if st.draw_points {
                    mesh::draw_mesh(&c, lat, st, m)?;
                }
            }
            "drawbathymetry" => {
                let m = st.take_material(&c)?;
                if st.draw_points {
                    bathymetry::draw_bathymetry(&c, lat, st, m)?;
                }
            }
            "setmknextfluid" | "setmknextbound" => {
                c.check_attrs(&["next", "if"])?;
                let on = c.opt_bool("next")?.unwrap_or(true);
                if c.name() == "setmknextfluid" {
                    st.next_fluid = on;
                } else {
                    st.next_bound = on;
                }
            }
            "setmknextauto" => {
                c.check_attrs(&["auto", "if"])?;
                if c.opt_bool("auto")?.unwrap_or(false) {
                    c.soft(c.attr_err(
                        "auto",
                        "<setmknextauto auto=\"true\"> is a DualSPHysics feature surfzone does not implement yet",
                    ));
                }
            }
            "setdrawmode" => {
                c.check_attrs(&["mode", "if"])?;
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
            // GenCase 4 draws as if they were not there (measured on boxes and fills).
            "setmkbackvoid" | "setmkbackfluid" | "setmkbackbound" | "setmkbackclear" => {
                c.check_attrs(&["mk", "if"])?;
                c.warn(format!(
                    "<{}> is ignored: GenCase 4 draws the same particles with it and without it",
                    c.name()
                ));
            }
            // Files for viewing the geometry and messages: they do not change the particles.
            "setshapemode" | "shapeout" | "cellsout" | "pointsmkout" | "debugout" | "printf" => {}
            "abort" => {
                let text = c.raw_attr("text").unwrap_or("the case asks GenCase to stop");
                let text = c.ctx.vars.borrow().interpolate_hash(text);
                return Err(c.err(format!("<abort>: {text}")));
            }
            "setactive" => {
                c.check_attrs(&["drawpoints", "drawshapes", "vtkout", "if"])?;
                if let Some(v) = c.opt_bool("drawpoints")? {
                    st.draw_points = v;
                }
            }
            // mDBC normals come from surfzone's own computation (docs/scenes.md).
            "setnormalinvert" => c.check_attrs(&["invert", "if"])?,
            "setfrdrawmode" => {
                c.check_attrs(&["auto", "if"])?;
                if c.opt_bool("auto")?.unwrap_or(false) {
                    c.soft(c.attr_err(
                        "auto",
                        "<setfrdrawmode auto=\"true\"> (GenCase's free drawing, off the lattice) is a DualSPHysics feature surfzone does not implement yet",
                    ));
                }
            }
            "setdpctes" => {
                c.warn(
                    "<setdpctes>: surfzone draws with GenCase's default tolerances (0.6 dp for lines and triangles)",
                );
            }
            "resetdraw" => {
                c.check_attrs(&["if"])?;
                st.current = None;
                st.mode = DrawMode::Solid;
                st.matrix = DAffine3::IDENTITY;
                st.next_fluid = false;
                st.next_bound = false;
                st.draw_points = true;
            }
            "move" => {
                let v = c.xyz()?;
                st.matrix *= DAffine3::from_translation(v);
            }
            "scale" => {
                let v = c.xyz()?;
                st.matrix *= DAffine3::from_scale(v);
            }
            "rotate" => {
                c.check_attrs(&["ang", "x", "y", "z", "if"])?;
                let ang = c.f64("ang")?;
                let axis = DVec3::new(c.f64("x")?, c.f64("y")?, c.f64("z")?);
                st.matrix *= rotation(&c, ang, DVec3::ZERO, axis)?;
            }
            "rotateline" => {
                c.check_attrs(&["ang", "if"])?;
                let ang = c.f64("ang")?;
                let pts = points(&c)?;
                if pts.len() != 2 {
                    return Err(c.err("<rotateline> needs two <point>s: the axis"));
                }
                st.matrix *= rotation(&c, ang, pts[0], pts[1] - pts[0])?;
            }
            "matrixreset" => {
                c.check_attrs(&["if"])?;
                st.matrix = DAffine3::IDENTITY;
            }
            "matrixsave" => st.saved.push(st.matrix),
            "matrixload" => {
                st.matrix = st
                    .saved
                    .pop()
                    .ok_or_else(|| c.err("<matrixload> without a <matrixsave> before it"))?;
            }
            "runlist" => {
                c.check_attrs(&["name", "times", "if"])?;
                let name = c.req_attr("name")?;
                let times = c.opt_i64("times")?.unwrap_or(1);
                let l = lists.iter().find(|l| l.attr("name") == Some(name)).ok_or_else(|| {
                    c.attr_err("name", format!("<runlist name=\"{name}\">: no <list> with that name"))
                })?;
                for _ in 0..times.max(0) {
                    run_commands(l, lists, lat, st, depth + 1)?;
                }
            }
            _ => {
                let known: Vec<&str> = COMMANDS.iter().chain(vars::VARIABLE_COMMANDS).copied().collect();
                c.soft(unknown_element(&c, list, &known));
            }
        }
    }
    Ok(())
}

/// GenCase's rotation by `ang` degrees about the line through `at` along `axis` (clockwise seen
/// from the axis' tip, as GenCase 4 turns).
fn rotation(c: &El, ang: f64, at: DVec3, axis: DVec3) -> Result<DAffine3> {
    if axis.length_squared() == 0.0 {
        return Err(c.err(format!("<{}>: the rotation axis has zero length", c.name())));
    }
    let q = DQuat::from_axis_angle(axis.normalize(), -ang.to_radians());
    Ok(DAffine3::from_translation(at) * DAffine3::from_quat(q) * DAffine3::from_translation(-at))
}

/// The `<point>` children of a command, as written (untransformed).
fn points(c: &El) -> Result<Vec<DVec3>> {
    let mut out = Vec::new();
    for p in c.children()? {
        if p.name() == "point" {
            out.push(p.xyz()?);
        }
    }
    Ok(out)
}
