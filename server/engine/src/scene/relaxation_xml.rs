//! `<special><relaxationzones>`: relaxation zones as DualSPHysics's
//! `_FmtXML_RelaxationZones.xml` writes them — `rzwaves_regular`, `rzwaves_spectrum` (also
//! `rzwaves_spec`) and
//! `rz_uniform` (also by DualSPHysics 5.0's name, `rzwaves_uniform`; the physics:
//! `crate::zones::relaxation`). `rzwaves_external_1d` (velocities
//! from SWASH's files) is named and refused as not implemented yet. The elements that only make
//! DualSPHysics write extra files (`savemotion`, `saveserie`, `saveseriewaves`,
//! `calcserielength`) are accepted with a warning that surfzone does not write them.

use super::wavepaddles_xml::{non_negative, positive, read_spectrum_sea, required, value};
use super::xml::{El, Result, unknown_element};
use crate::waves::RegularWave;
use crate::zones::relaxation::{OrientedBox, RelaxTarget, RelaxZone, WaveSource};
use glam::{DQuat, DVec3};

const KINDS: &[&str] = &["rzwaves_regular", "rzwaves_spectrum", "rz_uniform"];
const UNIMPLEMENTED: &[&str] = &["rzwaves_external_1d", "rzwaves_external_2d", "rz_meshdata"];
const OUTPUTS: &[&str] = &["savemotion", "saveserie", "saveseriewaves", "calcserielength"];
const COMMON: &[&str] = &["start", "duration", "coefdt", "function"];
const WAVES: &[&str] = &[
    "waveorder",
    "waveheight",
    "waveperiod",
    "depth",
    "swl",
    "center",
    "width",
    "coefdir",
    "driftcorrection",
];
const REGULAR: &[&str] = &["phase", "ramp"];
const SPECTRUM: &[&str] = &[
    "spectrum",
    "peakcoef",
    "discretization",
    "waves",
    "randomseed",
    "ramptime",
    "serieini",
];
const UNIFORM: &[&str] = &["domainbox", "velocity", "velocitytimes"];

/// Reads the zones; `g` is |gravity|.
pub fn read_relaxation(el: &El, g: f64) -> Result<Vec<RelaxZone>> {
    el.check_attrs(&[])?;
    let mut zones = Vec::new();
    for c in el.children()? {
        let name = c.name();
        if UNIMPLEMENTED.contains(&name) {
            return Err(c.err(format!(
                "<relaxationzones><{name}> is a DualSPHysics relaxation zone surfzone does not implement yet \
                 (implemented: {})",
                KINDS.join(", ")
            )));
        }
        let own: &[&[&str]] = match name {
            "rzwaves_regular" => &[COMMON, WAVES, REGULAR, OUTPUTS],
            // `rzwaves_spec`: the name issue 40 gives it.
            "rzwaves_spectrum" | "rzwaves_spec" => &[COMMON, WAVES, SPECTRUM, OUTPUTS],
            // DualSPHysics 5.0's examples name it `rzwaves_uniform`; its 5.4 format file `rz_uniform`.
            "rz_uniform" | "rzwaves_uniform" => &[COMMON, UNIFORM],
            _ => return Err(unknown_element(&c, el, KINDS)),
        };
        c.check_attrs(&[])?;
        let allowed: Vec<&str> = own.iter().flat_map(|s| s.iter()).copied().collect();
        c.check_children(&allowed)?;
        for o in OUTPUTS {
            if c.child(o)?.is_some() {
                c.warn(format!(
                    "<{name}><{o}>: surfzone does not write DualSPHysics's relaxation-zone files; \
                     use <gauges> to record the waves"
                ));
            }
        }
        let target = match name {
            "rz_uniform" | "rzwaves_uniform" => uniform(&c)?,
            _ => waves(&c, g, name != "rzwaves_regular")?,
        };
        zones.push(common(&c, target)?);
    }
    Ok(zones)
}

fn common(el: &El, target: RelaxTarget) -> Result<RelaxZone> {
    let start = non_negative(el, "start")?;
    let duration = non_negative(el, "duration")?;
    let coefdt = match value(el, "coefdt")? {
        None => 1000.0,
        Some((v, _)) if v >= 0.0 && v.is_finite() => v,
        Some((v, c)) => return Err(c.attr_err("value", format!("<coefdt> must be a finite number >= 0, got {v}"))),
    };
    let (psi, beta) = match el.child("function")? {
        None => (0.9, 1.0),
        Some(c) => {
            c.check_attrs(&["psi", "beta"])?;
            let psi = c.opt_f64("psi")?.unwrap_or(0.9);
            let beta = c.opt_f64("beta")?.unwrap_or(1.0);
            for (n, v) in [("psi", psi), ("beta", beta)] {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(c.attr_err(n, format!("<function> {n} must be > 0, got {v}")));
                }
            }
            let f1 = ((1.0 + psi) * beta).tanh() - ((1.0 - psi) * beta).tanh();
            if 2.0 * (psi * beta).tanh() - f1 <= 1e-9 {
                return Err(c.err(format!(
                    "<function psi=\"{psi}\" beta=\"{beta}\">: the weight is flat across the zone \
                     (its centre value equals its edge value)"
                )));
            }
            (psi, beta)
        }
    };
    Ok(RelaxZone {
        start,
        duration,
        coefdt,
        psi,
        beta,
        target,
    })
}

fn waves(el: &El, g: f64, spectrum: bool) -> Result<RelaxTarget> {
    let order = match value(el, "waveorder")? {
        None => 1,
        Some((v, _)) if v == 1.0 || v == 2.0 => v as u8,
        Some((v, c)) => return Err(c.attr_err("value", format!("<waveorder> must be 1 or 2, got {v}"))),
    };
    let height = positive(el, "waveheight", None)?;
    let period = positive(el, "waveperiod", None)?;
    let depth = positive(el, "depth", None)?;
    let (swl, _) = required(el, "swl")?;
    let center = el.req_child("center")?;
    center.check_attrs(&["x", "y", "z"])?;
    let center_x = center.xyz_or_zero()?.x;
    let width = positive(el, "width", None)?;
    let coefdir = match el.child("coefdir")? {
        None => DVec3::X,
        Some(c) => {
            c.check_attrs(&["x", "y", "z"])?;
            let v = c.xyz_or_zero()?;
            if !(v.is_finite() && v.min_element() >= 0.0 && v.max_element() <= 1.0) {
                return Err(c.err(format!("<coefdir> must lie in [0, 1] in each component, got {v}")));
            }
            v
        }
    };
    let drift = non_negative(el, "driftcorrection")?;
    let sea = if spectrum {
        let mut sea = read_spectrum_sea(el, g, depth, height, period)?;
        if order == 2 {
            sea.add_bound_waves(g);
        }
        if let Some(c) = el.child("serieini")? {
            c.check_attrs(&["value"])?;
            let t0 = c.f64("value")?;
            if !(t0 >= 0.0 && t0.is_finite()) {
                return Err(c.attr_err("value", format!("<serieini> must be a finite time >= 0, got {t0}")));
            }
            sea.shift(t0);
        }
        WaveSource::Spectrum(sea)
    } else {
        let wave = RegularWave::new(depth, period, height, g);
        for w in wave.warnings(order) {
            el.warn(format!("<{}>: {w}", el.name()));
        }
        let phase = value(el, "phase")?.map(|(v, _)| v).unwrap_or(0.0);
        if !phase.is_finite() {
            return Err(el.err("<phase> must be finite"));
        }
        WaveSource::Regular { wave, order, phase }
    };
    let ramp = if spectrum {
        non_negative(el, "ramptime")?
    } else {
        non_negative(el, "ramp")? * period
    };
    Ok(RelaxTarget::Waves {
        center_x,
        half_width: 0.5 * width,
        swl,
        depth,
        coefdir,
        drift,
        ramp,
        sea,
    })
}

fn uniform(el: &El) -> Result<RelaxTarget> {
    let b = el.req_child("domainbox")?;
    b.check_attrs(&[])?;
    b.check_children(&["point", "size", "direction", "rotateaxis"])?;
    let xyz = |name: &str| -> Result<(DVec3, El)> {
        let c = b.req_child(name)?;
        c.check_attrs(&["x", "y", "z"])?;
        Ok((c.xyz_or_zero()?, c))
    };
    let (point, _) = xyz("point")?;
    let (size, size_el) = xyz("size")?;
    if !(size.is_finite() && size.min_element() > 0.0) {
        return Err(size_el.err(format!("<domainbox><size> must be > 0 in each component, got {size}")));
    }
    let (dir, dir_el) = xyz("direction")?;
    if !(dir.is_finite() && dir.length() > 0.0) {
        return Err(dir_el.err(format!("<domainbox><direction> must be a non-zero vector, got {dir}")));
    }
    let dir = dir.normalize();
    let (pivot, rotation) = match b.child("rotateaxis")? {
        None => (DVec3::ZERO, DQuat::IDENTITY),
        Some(r) => {
            r.check_attrs(&["angle", "anglesunits"])?;
            r.check_children(&["point1", "point2"])?;
            let angle = r.f64("angle")?;
            let angle = match r.attr("anglesunits").unwrap_or("degrees") {
                "degrees" => angle.to_radians(),
                "radians" => angle,
                u => {
                    return Err(r.attr_err(
                        "anglesunits",
                        format!("anglesunits=\"{u}\": expected degrees or radians"),
                    ));
                }
            };
            let p = |n: &str| -> Result<DVec3> {
                let c = r.req_child(n)?;
                c.check_attrs(&["x", "y", "z"])?;
                c.xyz_or_zero()
            };
            let (p1, p2) = (p("point1")?, p("point2")?);
            let axis = p2 - p1;
            if !(axis.is_finite() && axis.length() > 0.0) {
                return Err(r.err("<rotateaxis>: point1 and point2 must differ"));
            }
            (p1, DQuat::from_axis_angle(axis.normalize(), angle))
        }
    };
    let domain = OrientedBox {
        point,
        size,
        pivot,
        rotation,
    };
    let speed = match el.child("velocitytimes")? {
        Some(t) => {
            t.check_attrs(&[])?;
            t.check_children(&["timevalue"])?;
            let mut table: Vec<(f64, f64)> = Vec::new();
            for c in t.children()? {
                c.check_attrs(&["time", "v"])?;
                let (time, v) = (c.f64("time")?, c.f64("v")?);
                if !(time.is_finite() && v.is_finite()) {
                    return Err(c.err(format!("<timevalue>: time and v must be finite, got {time}, {v}")));
                }
                if let Some(&(last, _)) = table.last()
                    && time <= last
                {
                    return Err(c.attr_err("time", format!("<timevalue> times must increase: {time} after {last}")));
                }
                table.push((time, v));
            }
            if table.is_empty() {
                return Err(t.err("<velocitytimes> holds no <timevalue>"));
            }
            table
        }
        None => {
            let (v, c) = required(el, "velocity")?;
            if !v.is_finite() {
                return Err(c.attr_err("value", format!("<velocity> must be finite, got {v}")));
            }
            vec![(0.0, v)]
        }
    };
    Ok(RelaxTarget::Uniform {
        center: domain.world(0.5 * size),
        half_width: 0.5 * (dir.abs() * size).element_sum(),
        dir: rotation * dir,
        domain,
        speed,
    })
}
