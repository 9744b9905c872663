//! `<special><wavepaddles>`: wavemakers that drive a boundary mk (which `<motion>` declares, with
//! `mvnull`, as DualSPHysics requires). Regular-wave pistons (`<piston>`) with DualSPHysics's
//! parameters (`_FmtXML_WavePaddles.xml`): mkbound, start, duration, depth, pistondir,
//! waveorder, waveheight, waveperiod, gainstroke, phase (in units of π), ramp (in periods).

use super::xml::{El, Result, unknown_element};
use crate::motion::PaddleMotion;
use crate::waves::{Paddle, RegularWave};
use glam::DVec3;

/// A piston wavemaker read from the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct PistonDef {
    pub mkbound: u16,
    pub start: f64,
    /// End of the motion (`None`: the end of the run; DualSPHysics's duration 0).
    pub finish: Option<f64>,
    pub motion: PaddleMotion,
    pub wave: RegularWave,
    /// `gainstroke`: the stroke's factor over Biesel's (the wave made is `gain` times `wave`).
    pub gain: f64,
    pub order: u8,
}

const PISTON_CHILDREN: &[&str] = &[
    "mkbound",
    "start",
    "duration",
    "depth",
    "pistondir",
    "waveorder",
    "waveheight",
    "waveperiod",
    "gainstroke",
    "phase",
    "ramp",
];

/// Wavemakers and options of DualSPHysics that surfzone does not have yet: refused by name.
const UNIMPLEMENTED: &[&str] = &["flap", "piston_spectrum", "flap_spectrum", "piston_solitary"];
const PISTON_UNIMPLEMENTED: &[&str] = &["savemotion", "usefiledata", "awas_zsurf"];

fn value<'a>(el: &El<'a>, name: &str) -> Result<Option<(f64, El<'a>)>> {
    match el.child(name)? {
        Some(c) => {
            c.check_attrs(&["value"])?;
            Ok(Some((c.f64("value")?, c)))
        }
        None => Ok(None),
    }
}

fn required<'a>(el: &El<'a>, name: &str) -> Result<(f64, El<'a>)> {
    value(el, name)?.ok_or_else(|| el.err(format!("<{}>: missing required element <{name}>", el.name())))
}

/// Reads the wavemakers; `g` is |gravity|.
pub fn read_wavepaddles<'a>(el: &El<'a>, g: f64, two_d: bool) -> Result<Vec<(PistonDef, El<'a>)>> {
    el.check_attrs(&[])?;
    let mut out = Vec::new();
    for c in el.children()? {
        let name = c.name();
        if UNIMPLEMENTED.contains(&name) {
            return Err(c.err(format!(
                "<wavepaddles><{name}> is a DualSPHysics wavemaker surfzone does not implement yet (implemented: piston)"
            )));
        }
        if name != "piston" {
            return Err(unknown_element(&c, el, &["piston"]));
        }
        out.push((read_piston(&c, g, two_d)?, c));
    }
    Ok(out)
}

fn read_piston(el: &El, g: f64, two_d: bool) -> Result<PistonDef> {
    el.check_attrs(&[])?;
    for c in el.children()? {
        let n = c.name();
        if PISTON_UNIMPLEMENTED.contains(&n) {
            return Err(c.err(format!("<piston><{n}> is not implemented yet")));
        }
        if !PISTON_CHILDREN.contains(&n) {
            return Err(unknown_element(&c, el, PISTON_CHILDREN));
        }
    }
    let (mk, mk_el) = required(el, "mkbound")?;
    if !(0.0..=u16::MAX as f64).contains(&mk) || mk.fract() != 0.0 {
        return Err(mk_el.attr_err("value", format!("mkbound {mk} is not a valid mkbound")));
    }
    let positive = |name: &str, default: Option<f64>| -> Result<f64> {
        let (v, at) = match value(el, name)? {
            Some((v, c)) => (v, Some(c)),
            None => match default {
                Some(d) => (d, None),
                None => return Err(el.err(format!("<piston>: missing required element <{name}>"))),
            },
        };
        if !(v > 0.0 && v.is_finite()) {
            let msg = format!("<piston><{name}> must be > 0, got {v}");
            return Err(match at {
                Some(c) => c.attr_err("value", msg),
                None => el.err(msg),
            });
        }
        Ok(v)
    };
    let depth = positive("depth", None)?;
    let height = positive("waveheight", None)?;
    let period = positive("waveperiod", None)?;
    let gain = positive("gainstroke", Some(1.0))?;
    let start = value(el, "start")?.map_or(0.0, |v| v.0);
    let duration = value(el, "duration")?.map_or(0.0, |v| v.0);
    let phase = value(el, "phase")?.map_or(0.0, |v| v.0) * std::f64::consts::PI;
    let ramp_periods = value(el, "ramp")?.map_or(0.0, |v| v.0);
    for (name, v) in [("start", start), ("duration", duration), ("ramp", ramp_periods)] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(el.err(format!("<piston><{name}> must be a finite number >= 0, got {v}")));
        }
    }
    let order = match value(el, "waveorder")? {
        None => 1,
        Some((v, _)) if v == 1.0 || v == 2.0 => v as u8,
        Some((v, c)) => return Err(c.attr_err("value", format!("<waveorder> must be 1 or 2, got {v}"))),
    };
    let mut dir = match el.child("pistondir")? {
        Some(c) => {
            c.check_attrs(&["x", "y", "z"])?;
            c.xyz()?
        }
        None => DVec3::X,
    };
    if two_d {
        dir.y = 0.0;
    }
    if !(dir.length() > 0.0 && dir.is_finite()) {
        return Err(el.err("<piston><pistondir> must be a non-zero direction (in 2D, one with an x or z part)"));
    }
    let wave = RegularWave::new(depth, period, height, g);
    let amplitude = 0.5 * gain * wave.stroke(Paddle::Piston);
    let second = if order == 2 {
        gain * wave.madsen_amplitude(Paddle::Piston).unwrap_or(0.0)
    } else {
        0.0
    };
    Ok(PistonDef {
        mkbound: mk as u16,
        start,
        finish: (duration > 0.0).then_some(start + duration),
        motion: PaddleMotion {
            dir: dir.normalize(),
            amplitude,
            second,
            omega: wave.omega,
            phase,
            ramp: ramp_periods * period,
        },
        wave,
        gain,
        order,
    })
}
