//! Reading a whole case: `<case><casedef>…</casedef><execution>…</execution></case>`.

use super::commands::read_geometry;
use super::geometry::Material;
use super::initial_density::{boundary_density_from_fluid, initial_density};
use super::params::{BoundaryMethod, Parameters, read_parameters};
use super::xml::{Ctx, El, Result, unknown_element};
use super::{BackendRequest, Scene, gauges_xml, motion_xml, normals, wavepaddles_xml};
use crate::error::SceneError;
use crate::motion::{Begin, Movement, MovementDef};
use crate::particles::{Kind, Particles};
use crate::sph::eos::Tait;
use glam::{DVec3, Vec3};

/// The lattice may not exceed this many nodes (about 1 GB of labels): a larger one is almost
/// certainly a unit mistake in dp or the clip box.
pub(crate) const MAX_LATTICE_NODES: usize = 500_000_000;

/// Elements DualSPHysics defines that surfzone does not implement yet: named, so the error says
/// "not implemented" rather than "unknown".
const CASEDEF_UNIMPLEMENTED: &[&str] = &["floatings", "properties", "patterns"];

const SPECIAL_UNIMPLEMENTED: &[&str] = &[
    "accinputs",
    "chrono",
    "moordyn",
    "moordynplus",
    "shifting",
    "outputparts",
    "savedt",
    "timeout",
    "flexstrucs",
    "vres",
];

/// The values of `constantsdef`.
#[derive(Debug, Clone, PartialEq)]
struct Constants {
    gravity: DVec3,
    rho0: f64,
    rhopgradient: i64,
    hswl: Option<f64>,
    gamma: f64,
    speedsystem: Option<f64>,
    coefsound: f64,
    speedsound: Option<f64>,
    coefh: Option<f64>,
    hdp: Option<f64>,
    h: Option<f64>,
    cfl: f64,
    b: Option<f64>,
    /// Explicit `massbound` / `massfluid`, checked against ρ0 dp^dim once dp is known.
    masses: Vec<(String, f64)>,
}

pub fn read_case(text: &str, file: &str, files: super::inout_xml::DataFiles, max_nodes: usize) -> Result<Scene> {
    let repaired = super::lenient::repair(text);
    let ctx = Ctx::default();
    ctx.max_nodes.set(max_nodes);
    for (line, col, w) in repaired.warnings {
        ctx.warn_at(line, col, w);
    }
    let doc = roxmltree::Document::parse(&repaired.text).map_err(|e| {
        let p = e.pos();
        SceneError::new(file, p.row, p.col, format!("malformed XML: {e}"))
    })?;
    let read = read_document(&doc, file, files, &ctx);
    let mut errors = ctx.take_errors();
    let warnings = ctx.take_warnings();
    match read {
        Ok(mut scene) if errors.is_empty() => {
            let mut all = warnings;
            all.append(&mut scene.warnings);
            scene.warnings = all;
            Ok(scene)
        }
        other => {
            if let Err(e) = other {
                errors.push(e);
                errors.sort_by_key(|e| (e.line, e.column));
                errors.dedup();
            }
            let mut first = errors.remove(0);
            first.also = errors;
            first.warnings = warnings;
            Err(first)
        }
    }
}

/// Elements of `<casedef>` surfzone reads.
const CASEDEF_CHILDREN: &[&str] = &["constantsdef", "mkconfig", "geometry", "motion", "normals", "initials"];

fn read_document<'a>(
    doc: &'a roxmltree::Document<'a>,
    file: &'a str,
    files: super::inout_xml::DataFiles,
    ctx: &'a Ctx,
) -> Result<Scene> {
    let root = El::new(doc.root_element(), file, ctx);
    if root.name() != "case" {
        return Err(root.err(format!("the root element must be <case>, found <{}>", root.name())));
    }
    // <case> carries GenCase's metadata (app, date); DualSPHysics ignores it, and so do we.
    root.check_children(&["casedef", "execution"])?;
    let casedef = root.req_child("casedef")?;
    casedef.check_attrs(&["requiredversion"])?;
    for c in casedef.children()? {
        let n = c.name();
        if CASEDEF_UNIMPLEMENTED.contains(&n) {
            c.soft(c.err(format!(
                "<casedef><{n}> is a DualSPHysics feature surfzone does not implement yet"
            )));
        } else if !CASEDEF_CHILDREN.contains(&n) {
            c.soft(unknown_element(&c, &casedef, CASEDEF_CHILDREN));
        }
    }
    // GenCase's predefined variables Gravity_x/y/z, then <predefinition>, which may feed any
    // later value.
    if let Some(g) = casedef
        .node
        .children()
        .find(|n| n.has_tag_name("constantsdef"))
        .and_then(|k| k.children().find(|n| n.has_tag_name("gravity")))
    {
        let mut vars = ctx.vars.borrow_mut();
        for a in ["x", "y", "z"] {
            if let Some(v) = g.attribute(a).and_then(super::xml::parse_f64) {
                let _ = vars.set(&format!("Gravity_{a}"), v, false);
            }
        }
    }
    // GenCase's variables first: <predefinition> may feed any later value.
    if let Some(g) = casedef.child("geometry")?
        && let Some(pre) = g.child("predefinition")?
    {
        super::commands::read_predefinition(&pre)?;
    }
    if let Some(n) = casedef.child("normals")? {
        n.warn(
            "<normals>: surfzone computes mDBC's wall normals from its own lattice (the boundary particles' \
             nearest fluid-reachable nodes, docs/scenes.md), not from this section",
        );
    }
    let mut warnings = Vec::new();
    let k = read_constants(&casedef.req_child("constantsdef")?, &mut warnings)?;
    let mkconfig = casedef.req_child("mkconfig")?;
    mkconfig.check_attrs(&["boundcount", "fluidcount"])?;
    // GenCase's metadata on the lattice's orientation; it changes no particle.
    mkconfig.check_children(&["mkorientfluid", "mkorientbound"])?;
    let fluidcount = mkconfig.i64("fluidcount")?;
    let boundcount = mkconfig.i64("boundcount")?;
    if fluidcount < 1 || boundcount < 1 || fluidcount + boundcount > 65_000 {
        return Err(mkconfig.err("<mkconfig>: fluidcount and boundcount must be >= 1 and add up to at most 65000"));
    }
    let geometry = casedef.req_child("geometry")?;
    let (lattice, three_d, dp) = read_geometry(&geometry, fluidcount, boundcount, &mut warnings, files)?;

    let motions = match casedef.child("motion")? {
        Some(m) => motion_xml::read_motion(&m, !three_d, files)?,
        None => Vec::new(),
    };
    let mk_of = |m: Material| -> u16 {
        match m {
            Material::Fluid(f) => f + 1,
            Material::Bound(b) => b + fluidcount as u16 + 1,
        }
    };
    for (mot, el) in &motions {
        if !lattice.materials.contains(&Material::Bound(mot.mkbound)) {
            return Err(el.attr_err(
                "ref",
                format!(
                    "<objreal ref=\"{}\">: no boundary particles have mkbound {}",
                    mot.mkbound, mot.mkbound
                ),
            ));
        }
    }
    let moving: Vec<u16> = motions.iter().map(|(m, _)| m.mkbound).collect();

    // Assemble particles: fixed boundaries, moving boundaries, fluid; each by mk, then lattice order.
    let mut groups: Vec<(Kind, u16, Material)> = lattice
        .materials
        .iter()
        .map(|&m| {
            let kind = match m {
                Material::Fluid(_) => Kind::Fluid,
                Material::Bound(b) if moving.contains(&b) => Kind::Moving,
                Material::Bound(_) => Kind::Fixed,
            };
            (kind, mk_of(m), m)
        })
        .collect();
    groups.sort_by_key(|g| (g.0, g.1));
    let mut particles = Particles::default();
    let mut bound_mks = Vec::new();
    let nodes = lattice.nodes();
    for &(kind, mk, m) in &groups {
        if let Material::Bound(b) = m {
            bound_mks.push((mk, b));
        }
        for &(idx, nm) in &nodes {
            if nm == m {
                let id = particles.len() as u32;
                particles.push(id, kind, mk, lattice.position(idx), Vec3::ZERO, k.rho0 as f32);
            }
        }
    }
    if let Some(i) = casedef.child("initials")? {
        super::initials_xml::apply_initials(&i, &mut particles, fluidcount as u16)?;
    }
    let n_fluid = particles.n_fluid();
    if n_fluid == 0 {
        return Err(geometry.err("the geometry makes no fluid particles (no <setmkfluid> shape drew any lattice node)"));
    }

    // Constants that depend on the particles.
    let fluid_z = particles
        .pos
        .iter()
        .zip(&particles.kind)
        .filter(|(_, k)| k.is_fluid())
        .map(|(p, _)| p.z);
    let (zmin, zmax) = fluid_z.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
    let hswl = k.hswl.unwrap_or(zmax - zmin);
    let g = k.gravity.length();
    let speedsystem = k.speedsystem.unwrap_or((g * hswl).sqrt());
    let c0 = match (k.speedsound, k.b) {
        (Some(c), _) => c,
        (None, Some(b)) if b > 0.0 => (b * k.gamma / k.rho0).sqrt(),
        _ if k.coefsound > 0.0 => k.coefsound * speedsystem,
        _ => {
            return Err(casedef.err(format!(
                "<constantsdef>: <coefsound> is {} and <speedsound> automatic: the speed of sound would be 0; give coefsound > 0 or <speedsound auto=\"false\" value=..>",
                k.coefsound
            )));
        }
    };
    let dim_n = if three_d { 3 } else { 2 };
    for (name, m) in &k.masses {
        let own = k.rho0 * dp.powi(dim_n);
        if ((m - own) / own).abs() > 1e-6 {
            warnings.push(format!(
                "<{name} value=\"{m}\">: surfzone's particles weigh rho0 dp^{dim_n} = {own} kg, as GenCase computes it; the explicit value is not used"
            ));
        }
    }
    if !(c0 > 0.0 && c0.is_finite()) {
        return Err(casedef.err(format!(
            "speed of sound c0 = {c0} is not positive: give <speedsound> or a non-zero hswl and gravity"
        )));
    }
    let dim = if three_d { 3.0 } else { 2.0 };
    let h = match (k.h, k.hdp, k.coefh) {
        (Some(h), _, _) => h,
        (None, Some(hdp), _) => hdp * dp,
        (None, None, Some(coefh)) => coefh * (dim * dp * dp).sqrt(),
        (None, None, None) => return Err(casedef.err("<constantsdef>: give <coefh> or <hdp>")),
    };
    let eos = Tait::new(k.rho0, c0, k.gamma);
    // The hydrostatic column is along z: its weight is gravity's z component (the whole of g in
    // every flume; a body force along the bed, as in a periodic channel, loads no column).
    let gz = k.gravity.z.abs();
    initial_density(&mut particles, &lattice, k.rhopgradient, &eos, gz, zmax);
    if k.rhopgradient != 1 {
        boundary_density_from_fluid(&mut particles, &eos, gz, h, three_d);
    }

    // Execution.
    let mut params = Parameters::default();
    let mut gauge_el = None;
    let mut paddles_el = None;
    let mut damping = Vec::new();
    let mut relaxation = Vec::new();
    let mut ml_pistons = Vec::new();
    let mut inout_el = None;
    let mut backend = None;
    let mut processed = None;
    if let Some(exe) = root.child("execution")? {
        exe.check_attrs(&[])?;
        for c in exe.children()? {
            match c.name() {
                "parameters" => {
                    params = read_parameters(&c)?;
                    if params.shift_tfs >= dim {
                        c.warn(format!(
                            "parameter ShiftTFS {} is not below {dim}, the position divergence inside the fluid in {}D: \
                             every particle counts as free surface (DualSPHysics suggests 1.5 in 2D, 2.75 in 3D)",
                            params.shift_tfs, dim
                        ));
                    }
                }
                "special" => {
                    c.check_attrs(&[])?;
                    for s in c.children()? {
                        let n = s.name();
                        if n == "gauges" {
                            gauge_el = Some(s);
                        } else if n == "wavepaddles" {
                            paddles_el = Some(s);
                        } else if n == "damping" {
                            damping = super::damping_xml::read_damping(&s)?;
                        } else if n == "mlayerpistons" {
                            for d in super::mlpistons_xml::read_mlpistons(&s, files)? {
                                ml_pistons.push((d, s));
                            }
                        } else if n == "relaxationzones" {
                            relaxation = super::relaxation_xml::read_relaxation(&s, k.gravity.length())?;
                        } else if n == "inout" {
                            inout_el = Some(s);
                        } else if n == "initialize" {
                            super::initials_xml::apply_initialize(&s, &mut particles, fluidcount as u16)?;
                        } else if SPECIAL_UNIMPLEMENTED.contains(&n) {
                            s.soft(s.err(format!(
                                "<special><{n}> is a DualSPHysics feature surfzone does not implement yet"
                            )));
                        } else {
                            s.soft(unknown_element(
                                &s,
                                &c,
                                &[
                                    "gauges",
                                    "wavepaddles",
                                    "damping",
                                    "relaxationzones",
                                    "mlayerpistons",
                                    "inout",
                                ],
                            ));
                        }
                    }
                }
                "surfzone" => backend = read_surfzone(&c)?,
                // What GenCase writes into a processed case: surfzone rebuilds it all from
                // <casedef> and checks its particle counts against <particles>.
                "particles" => processed = Some(c),
                // `uservars`: the variables a case exported (`exportvar`), as GenCase lists them.
                "constants" | "motion" | "vtkout" | "uservars" => {}
                _ => c.soft(unknown_element(
                    &c,
                    &exe,
                    &[
                        "parameters",
                        "special",
                        "surfzone",
                        "particles",
                        "constants",
                        "motion",
                        "vtkout",
                        "uservars",
                    ],
                )),
            }
        }
    } else {
        return Err(root.err("<case> has no <execution><parameters>: TimeMax and TimeOut are required"));
    }
    if let Some(el) = processed {
        super::processed::check_counts(&el, &particles, fluidcount as u16)?;
    }

    // Open boundary zones: their initial buffers join the particles (before the domain is
    // taken from them); fluid the geometry put inside a buffer or behind it is removed.
    let (inout, buffer_zone) = match inout_el {
        None => (None, Vec::new()),
        Some(el) => {
            let y2d = particles.pos.first().map_or(0.0, |p| p.y);
            let points_of = |mkfluid: u16| -> Vec<DVec3> {
                (0..particles.len())
                    .filter(|&i| particles.kind[i].is_fluid() && particles.mk[i] == mkfluid + 1)
                    .map(|i| particles.pos[i])
                    .collect()
            };
            let site = super::inout_xml::ZoneSite {
                three_d,
                dp,
                y2d,
                g,
                files,
                points_of: &points_of,
            };
            let def = super::inout_xml::read_inout(&el, site)?;
            let buffers = add_buffers(&mut particles, &def, dp, three_d, &eos, g, &mut warnings);
            (Some(def), buffers)
        }
    };

    // Domain: the particles' bounding box, adjusted by <simulationdomain> and IncZ.
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in &particles.pos {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let (mut dmin, mut dmax) = (lo, hi);
    for a in 0..3 {
        dmin[a] = params.domain.min[a].resolve(lo[a], lo[a], hi[a]);
        dmax[a] = params.domain.max[a].resolve(hi[a], lo[a], hi[a]);
    }
    dmax.z += params.inc_z * (hi.z - lo.z);
    if !three_d {
        dmin.y = lo.y;
        dmax.y = hi.y;
    }
    // A periodic axis spans the particles and half a dp beyond each (DualSPHysics's
    // MapRealPos: the period is the particles' extent plus dp), whatever <simulationdomain> says.
    let periodic = params.periodic.axes;
    if periodic[1] && !three_d {
        return Err(casedef.err(
            "periodic boundaries in y (YPeriodicInc*, XYPeriodic, YZPeriodic) need a 3D case: this one is 2D (DualSPHysics refuses it too)",
        ));
    }
    for a in 0..3 {
        if periodic[a] {
            dmin[a] = lo[a] - 0.5 * dp;
            dmax[a] = hi[a] + 0.5 * dp;
        }
    }
    if params.periodic.any() {
        let periods: Vec<f64> = (0..3).filter(|&a| periodic[a]).map(|a| dmax[a] - dmin[a]).collect();
        if crate::nsearch::grid::periodic_cell(&periods, 2.0 * h).is_none() {
            let axes: Vec<String> = (0..3)
                .filter(|&a| periodic[a])
                .map(|a| format!("{} {:.6} m", ["x", "y", "z"][a], dmax[a] - dmin[a]))
                .collect();
            return Err(casedef.err(format!(
                "periodic boundaries: the period along {} (the particles' extent plus dp) must span at least 3 \
                 kernel supports 2h = {:.6} m{}",
                axes.join(" and "),
                2.0 * h,
                if periods.len() > 1 {
                    ", and two periodic periods must share a cell of 2h to 3h that divides both (surfzone's grid \
                     rule; not yet implemented otherwise)"
                } else {
                    ""
                }
            )));
        }
    }
    for a in 0..3 {
        if dmin[a] > lo[a] + 1e-9 || dmax[a] < hi[a] - 1e-9 {
            warnings.push(format!(
                "the simulation domain [{:.4}, {:.4}] along {} leaves out initial particles; they will be excluded",
                dmin[a],
                dmax[a],
                ["x", "y", "z"][a]
            ));
        }
    }

    // Wavemakers drive the motion of their mk, which <motion> must declare (as DualSPHysics).
    let mut motions = motions;
    let mut wave_paddles = Vec::new();
    let mut solitary = Vec::new();
    if let Some(el) = paddles_el {
        let (paddles, solitary_pistons) = wavepaddles_xml::read_wavepaddles(&el, k.gravity.length(), dp, !three_d)?;
        for (piston, at) in solitary_pistons {
            let Some((body, _)) = motions.iter_mut().find(|(m, _)| m.mkbound == piston.mkbound) else {
                return Err(at.err(format!(
                    "<piston_solitary> drives mkbound {0}, which has no <objreal ref=\"{0}\"> in <motion> \
                     (DualSPHysics needs one, with <mvnull>)",
                    piston.mkbound
                )));
            };
            let (times, pos) = piston.path();
            body.begins = vec![Begin {
                mov: 1,
                start: piston.start(),
                finish: None,
            }];
            body.movements = vec![MovementDef {
                id: 1,
                duration: None,
                next: 0,
                movement: Movement::Path { times, pos },
            }];
            solitary.push(piston);
        }
        for (piston, at) in paddles {
            let Some((body, _)) = motions.iter_mut().find(|(m, _)| m.mkbound == piston.mkbound) else {
                return Err(at.err(format!(
                    "<{0}> drives mkbound {1}, which has no <objreal ref=\"{1}\"> in <motion> \
                     (DualSPHysics needs one, with <mvnull>)",
                    piston.element, piston.mkbound
                )));
            };
            body.begins = vec![Begin {
                mov: 1,
                start: piston.start,
                finish: piston.finish,
            }];
            body.movements = vec![MovementDef {
                id: 1,
                duration: None,
                next: 0,
                // A flap turns about its hinge (wavemakers::stroke::FlapMotion); its translation is none.
                movement: if piston.flap.is_some() {
                    Movement::Rest
                } else {
                    Movement::Paddle(piston.motion.clone())
                },
            }];
            for w in &piston.warnings {
                warnings.push(format!("wave paddle of mkbound {}: {w}", piston.mkbound));
            }
            wave_paddles.push(piston);
        }
    }

    let bound_normals = match params.boundary {
        BoundaryMethod::Dbc => Vec::new(),
        BoundaryMethod::Mdbc => {
            let n_bound = particles.n_boundary();
            debug_assert!(
                particles.idp[..n_bound]
                    .iter()
                    .enumerate()
                    .all(|(i, &id)| id as usize == i)
            );
            let g = normals::ghost_vectors(&lattice, &particles.pos[..n_bound], 2.0 * h, three_d);
            if g.iter().all(|v| *v == DVec3::ZERO) {
                return Err(casedef.err(
                    "Boundary 2 (mDBC): no boundary particle lies within 2h of a node fluid can reach, so no \
                     wall normal could be computed",
                ));
            }
            g.iter().map(|v| v.as_vec3()).collect()
        }
    };

    let mass_fluid = k.rho0 * dp.powi(if three_d { 3 } else { 2 });
    super::mlpistons_xml::check_drives(&ml_pistons, &motions, &wave_paddles)?;
    let ml_pistons: Vec<_> = ml_pistons.into_iter().map(|(d, _)| d).collect();
    let gauges = match gauge_el {
        Some(el) => gauges_xml::read_gauges(
            &el,
            &gauges_xml::GaugeEnv {
                dp,
                h,
                mass_fluid,
                three_d,
                time_max: params.time_max,
                time_out: params.time_out,
                bound_mks: &bound_mks,
            },
        )?,
        None => Vec::new(),
    };
    Ok(Scene {
        file: file.to_string(),
        three_d,
        dp,
        h,
        c0,
        rho0: k.rho0,
        gamma: k.gamma,
        gravity: k.gravity,
        cfl: k.cfl,
        hswl,
        particles,
        bound_normals,
        bound_mks,
        params,
        motions: motions.into_iter().map(|(m, _)| m).collect(),
        gauges,
        domain_min: dmin,
        domain_max: dmax,
        periodic,
        wave_paddles,
        solitary,
        damping,
        relaxation,
        ml_pistons,
        inout,
        buffer_zone,
        backend,
        warnings,
    })
}

/// Removes the fluid inside or behind each zone's buffer and adds the zones' buffer particles
/// (kind `Buffer`, the first fluid mk, ids after every other particle), with the zone's velocity
/// at t = 0 and hydrostatic density below its initial zsurf (ρ0 without one). Returns each buffer
/// particle's zone, by id.
fn add_buffers(
    particles: &mut Particles,
    def: &super::inout_xml::InOutDef,
    dp: f64,
    three_d: bool,
    eos: &Tait,
    g: f64,
    warnings: &mut Vec<String>,
) -> Vec<(u32, usize)> {
    use crate::zones::ZoneInput;
    let keep: Vec<u32> = (0..particles.len())
        .filter(|&i| {
            !particles.kind[i].is_fluid()
                || !def.zones.iter().any(|d| {
                    let (s, inside) = d.locate(particles.pos[i], three_d, 0.0);
                    s < 0.0 && inside
                })
        })
        .map(|i| i as u32)
        .collect();
    let dropped = particles.len() - keep.len();
    if dropped > 0 {
        warnings.push(format!(
            "{dropped} fluid particles of the geometry lay in or behind an <inoutzone>'s buffer and were removed"
        ));
        particles.permute(&keep);
    }
    let mk = (0..particles.len())
        .find(|&i| particles.kind[i].is_fluid())
        .map_or(1, |i| particles.mk[i]);
    let mut next = particles.idp.iter().max().map_or(0, |m| m + 1);
    let mut zone_of = Vec::new();
    for (k, d) in def.zones.iter().enumerate() {
        let zs = d.initial_zsurf();
        for p in d.buffer_points(dp, three_d, zs) {
            let rho = match zs {
                Some(z) if z > p.z => eos.hydrostatic_density(g, z - p.z),
                _ => eos.rho0,
            };
            let v = d.velocity(0.0, p).unwrap_or(DVec3::ZERO);
            particles.push(next, Kind::Buffer, mk, p, v.as_vec3(), rho as f32);
            zone_of.push((next, k));
            next += 1;
        }
    }
    zone_of
}

fn value(el: &El) -> Result<f64> {
    el.check_attrs(&["value"])?;
    el.f64("value")
}

/// `<x value=".." auto="true|false"/>`: `None` when automatic.
fn value_or_auto(el: &El) -> Result<Option<f64>> {
    el.check_attrs(&["value", "auto"])?;
    if el.opt_bool("auto")?.unwrap_or(false) {
        Ok(None)
    } else {
        Ok(Some(el.f64("value")?))
    }
}

fn read_constants(el: &El, warnings: &mut Vec<String>) -> Result<Constants> {
    el.check_attrs(&[])?;
    let mut k = Constants {
        gravity: DVec3::new(0.0, 0.0, -9.81),
        rho0: 1000.0,
        rhopgradient: 2,
        hswl: None,
        gamma: 7.0,
        speedsystem: None,
        coefsound: 20.0,
        speedsound: None,
        coefh: None,
        hdp: None,
        h: None,
        cfl: 0.2,
        b: None,
        masses: Vec::new(),
    };
    for c in el.children()? {
        match c.name() {
            "gravity" => k.gravity = c.xyz()?,
            "rhop0" => k.rho0 = positive(&c, value(&c)?)?,
            "rhopgradient" => {
                k.rhopgradient = {
                    c.check_attrs(&["value"])?;
                    let v = c.i64("value")?;
                    if !(1..=3).contains(&v) {
                        return Err(c.attr_err(
                            "value",
                            "<rhopgradient> value must be 1 (rho0), 2 (water column) or 3 (max water height)",
                        ));
                    }
                    v
                }
            }
            "hswl" => k.hswl = value_or_auto(&c)?,
            "gamma" => k.gamma = positive(&c, value(&c)?)?,
            "speedsystem" => k.speedsystem = value_or_auto(&c)?,
            // DualSPHysics reads it only where speedsound is automatic; 0 is common beside an
            // explicit speedsound (its inlet/outlet examples).
            "coefsound" => {
                let v = value(&c)?;
                if v.is_nan() || v < 0.0 {
                    return Err(c.attr_err("value", format!("<coefsound> value must be >= 0, found {v}")));
                }
                k.coefsound = v;
            }
            "speedsound" => k.speedsound = value_or_auto(&c)?,
            "coefh" | "coefficient" => k.coefh = Some(positive(&c, value(&c)?)?),
            "hdp" => k.hdp = Some(positive(&c, value(&c)?)?),
            "h" => k.h = value_or_auto(&c)?,
            "cflnumber" => k.cfl = positive(&c, value(&c)?)?,
            "lattice" => {
                c.check_attrs(&["bound", "fluid"])?;
                for a in ["bound", "fluid"] {
                    if let Some(v) = c.opt_i64(a)?
                        && v != 1
                    {
                        return Err(c.attr_err(
                            a,
                            format!("<lattice {a}=\"{v}\">: only the simple cubic lattice (1) is implemented"),
                        ));
                    }
                }
            }
            "eps" => {
                if value(&c)? != 0.0 {
                    warnings.push("<eps> (XSPH) is ignored, as DualSPHysics v5 ignores it".to_string());
                }
            }
            // Tait's B = c0² ρ0 / γ: an explicit B sets the speed of sound.
            "b" => k.b = value_or_auto(&c)?,
            "massbound" | "massfluid" => {
                if let Some(v) = value_or_auto(&c)? {
                    k.masses.push((c.name().to_string(), v));
                }
            }
            _ => {
                return Err(unknown_element(
                    &c,
                    el,
                    &[
                        "gravity",
                        "rhop0",
                        "rhopgradient",
                        "hswl",
                        "gamma",
                        "speedsystem",
                        "coefsound",
                        "speedsound",
                        "coefh",
                        "hdp",
                        "h",
                        "cflnumber",
                        "lattice",
                        "eps",
                        "b",
                        "massbound",
                        "massfluid",
                    ],
                ));
            }
        }
    }
    if k.coefh.is_some() && k.hdp.is_some() {
        return Err(el.err("<constantsdef>: give <coefh> or <hdp>, not both"));
    }
    Ok(k)
}

fn positive(el: &El, v: f64) -> Result<f64> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(el.attr_err("value", format!("<{}> value must be > 0, found {v}", el.name())))
    }
}

/// `<execution><surfzone>`: settings only surfzone reads (DualSPHysics takes its device from the
/// command line). `<backend value="cpu|gpu" [adapter="NAME|INDEX"] />` picks the compute backend.
fn read_surfzone(el: &El) -> Result<Option<BackendRequest>> {
    el.check_attrs(&[])?;
    let mut backend = None;
    for c in el.children()? {
        match c.name() {
            "backend" => {
                c.check_attrs(&["value", "adapter"])?;
                let name = c.req_attr("value")?;
                if name != "cpu" && name != "gpu" {
                    return Err(c.attr_err("value", format!("backend '{name}' is not one of cpu, gpu")));
                }
                let adapter = c.attr("adapter").map(str::to_string);
                if adapter.is_some() && name != "gpu" {
                    return Err(c.attr_err("adapter", "an adapter applies to the gpu backend only"));
                }
                backend = Some(BackendRequest {
                    name: name.to_string(),
                    adapter,
                });
            }
            _ => return Err(unknown_element(&c, el, &["backend"])),
        }
    }
    Ok(backend)
}
