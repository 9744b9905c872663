//! `<special><wavepaddles>`: wavemakers that drive a boundary mk (which `<motion>` declares, with
//! `mvnull`, as DualSPHysics requires), with DualSPHysics's parameters
//! (`_FmtXML_WavePaddles.xml`):
//! - `<piston>`, regular waves: mkbound, start, duration, depth, pistondir, waveorder,
//!   waveheight, waveperiod, gainstroke, phase (in units of π), ramp (in periods);
//! - `<piston_spectrum>`, irregular waves: mkbound, start, duration, depth, pistondir, spectrum
//!   (jonswap, pierson-moskowitz), discretization (default stretched), waveorder (1, or 2 for
//!   the bound long waves, pistons only),
//!   waveheight (Hs), waveperiod (Tp), gainstroke, peakcoef (γ, default 3.3), waves (components,
//!   default 50), randomseed, serieini (value, autofit), ramptime (seconds);
//! - `<piston_focused>`: a `piston_spectrum` whose components all crest together at `xf` from
//!   the paddle (`fphase` the phase there, degrees). The focus time and the group's size are
//!   surfzone's reading (DualSPHysics's generator is a closed library): the components' phases
//!   φ = k xf − ω t_f + fphase, t_f = ramptime + fpretime + xf / c_g(f_max), so the slowest
//!   component of the band reaches xf after the ramp; their amplitudes scaled so the crest at
//!   focus, Σ a, is half the most probable highest of `maxwaveh nwaves` waves of the sea
//!   (Rayleigh: H_max = Hs √(ln N / 2), N 1000 by default); `fmovtime` stops the paddle;
//! - `<awas_zsurf>` inside either (`_FmtXML_WavePaddlesAwas.xml`): active absorption.

use super::xml::{El, Result, unknown_element};
pub use crate::wavemakers::awas::{AwasDef, DriftCorrection};
pub use crate::wavemakers::paddle::{FlapHinge, PaddleDef, PaddleSea, SaveMotion, SaveSerie};
use crate::wavemakers::stroke::{Harmonic, PaddleMotion};
use crate::waves::irregular::{Discretisation, IrregularSea};
use crate::waves::spectrum::{Spectrum, SpectrumKind};
use crate::waves::{Paddle, RegularWave};
use glam::DVec3;

const COMMON_CHILDREN: &[&str] = &[
    "mkbound",
    "start",
    "duration",
    "depth",
    "pistondir",
    "waveorder",
    "waveheight",
    "waveperiod",
    "gainstroke",
];
const PISTON_CHILDREN: &[&str] = &["phase", "ramp", "awas_zsurf", "savemotion"];
const FLAP_CHILDREN: &[&str] = &["variabledraft", "flapaxis0", "flapaxis1"];
const SPECTRUM_CHILDREN: &[&str] = &[
    "spectrum",
    "discretization",
    "peakcoef",
    "waves",
    "randomseed",
    "serieini",
    "ramptime",
    "awas_zsurf",
    "savemotion",
    "saveserie",
    "saveseriewaves",
    "calcserielength",
];

const AWAS_CHILDREN: &[&str] = &[
    "startawas",
    "swl",
    "elevation",
    "gaugex",
    "gaugey",
    "gaugezmin",
    "gaugezmax",
    "gaugedp",
    "coefmasslimit",
    "savedata",
    "limitace",
    "correction",
];

/// Wavemakers and options of DualSPHysics that surfzone does not have yet: refused by name.
const UNIMPLEMENTED: &[&str] = &[];
const KINDS: &[&str] = &["piston", "piston_spectrum", "flap", "flap_spectrum", "piston_focused"];
const FOCUSED_CHILDREN: &[&str] = &["xf", "fphase", "maxwaveh", "fpretime", "fmovtime", "fmovramp"];
const OPTIONS_UNIMPLEMENTED: &[&str] = &["usefiledata"];
/// The seed's spellings of DualSPHysics names (docs/scenes.md): accepted with a warning.
const ALIASES: &[(&str, &str)] = &[("saveseriwaves", "saveseriewaves")];

pub(super) fn value<'a>(el: &El<'a>, name: &str) -> Result<Option<(f64, El<'a>)>> {
    match el.child(name)? {
        Some(c) => {
            c.check_attrs(&["value"])?;
            Ok(Some((c.f64("value")?, c)))
        }
        None => Ok(None),
    }
}

pub(super) fn required<'a>(el: &El<'a>, name: &str) -> Result<(f64, El<'a>)> {
    value(el, name)?.ok_or_else(|| el.err(format!("<{}>: missing required element <{name}>", el.name())))
}

/// Reads the wavemakers; `g` is |gravity|.
/// The wavemakers of `<wavepaddles>`: pistons and flaps, and solitary-wave pistons.
pub type Wavemakers<'a> = (
    Vec<(PaddleDef, El<'a>)>,
    Vec<(super::solitary_xml::SolitaryDef, El<'a>)>,
);

pub fn read_wavepaddles<'a>(el: &El<'a>, g: f64, dp: f64, two_d: bool) -> Result<Wavemakers<'a>> {
    el.check_attrs(&[])?;
    let mut out = Vec::new();
    let mut solitary = Vec::new();
    for c in el.children()? {
        let name = c.name();
        if name == "piston_solitary" {
            solitary.push((super::solitary_xml::read_solitary(&c, g, two_d)?, c));
            continue;
        }
        if UNIMPLEMENTED.contains(&name) {
            return Err(c.err(format!(
                "<wavepaddles><{name}> is a DualSPHysics wavemaker surfzone does not implement yet \
                 (implemented: piston, piston_spectrum, flap, flap_spectrum, piston_solitary)"
            )));
        }
        if !KINDS.contains(&name) {
            return Err(unknown_element(&c, el, KINDS));
        }
        let spectrum = name.ends_with("_spectrum") || name == "piston_focused";
        let def = read_piston(&c, g, dp, two_d, spectrum, name.starts_with("flap"))?;
        out.push((def, c));
    }
    Ok((out, solitary))
}

/// A number that must be > 0 and finite; `default` when the element is absent (None: required).
pub(super) fn positive(el: &El, name: &str, default: Option<f64>) -> Result<f64> {
    let (v, at) = match value(el, name)? {
        Some((v, c)) => (v, Some(c)),
        None => match default {
            Some(d) => (d, None),
            None => return Err(el.err(format!("<{}>: missing required element <{name}>", el.name()))),
        },
    };
    if !(v > 0.0 && v.is_finite()) {
        let msg = format!("<{}><{name}> must be > 0, got {v}", el.name());
        return Err(match at {
            Some(c) => c.attr_err("value", msg),
            None => el.err(msg),
        });
    }
    Ok(v)
}

/// A number that must be ≥ 0 and finite, 0 when absent.
pub(super) fn non_negative(el: &El, name: &str) -> Result<f64> {
    match value(el, name)? {
        None => Ok(0.0),
        Some((v, _)) if v >= 0.0 && v.is_finite() => Ok(v),
        Some((v, c)) => Err(c.attr_err(
            "value",
            format!("<{}><{name}> must be a finite number >= 0, got {v}", el.name()),
        )),
    }
}

fn read_piston(el: &El, g: f64, dp: f64, two_d: bool, spectrum: bool, is_flap: bool) -> Result<PaddleDef> {
    el.check_attrs(&[])?;
    let tag = el.name();
    let own = if spectrum { SPECTRUM_CHILDREN } else { PISTON_CHILDREN };
    let mut allowed: Vec<&str> = COMMON_CHILDREN.iter().chain(own).copied().collect();
    let focused = tag == "piston_focused";
    if focused {
        allowed.extend(FOCUSED_CHILDREN);
    }
    if is_flap {
        // A flap has a hinge instead of a direction.
        allowed.retain(|n| *n != "pistondir");
        allowed.extend(FLAP_CHILDREN);
    }
    let mut warnings = Vec::new();
    for c in el.children()? {
        let n = c.name();
        let n = match ALIASES.iter().find(|(alias, _)| *alias == n) {
            Some((alias, proper)) => {
                let msg = format!("<{tag}><{alias}> is read as DualSPHysics's <{proper}>");
                warnings.push(c.err(msg).to_string());
                *proper
            }
            None => n,
        };
        if OPTIONS_UNIMPLEMENTED.contains(&n) {
            return Err(c.err(format!("<{tag}><{n}> is not implemented yet")));
        }
        // v4's elevated piston: 0 (the default) leaves it off.
        if n == "fixeddepth" {
            c.check_attrs(&["value"])?;
            let v = c.f64("value")?;
            if v != 0.0 {
                return Err(c.attr_err(
                    "value",
                    format!("<{tag}><fixeddepth value=\"{v}\">: an elevated piston is a DualSPHysics feature surfzone does not implement yet"),
                ));
            }
            c.warn(format!(
                "<{tag}><fixeddepth value=\"0\">: DualSPHysics 4's elevated piston, left off"
            ));
            continue;
        }
        if !allowed.contains(&n) {
            return Err(unknown_element(&c, el, &allowed));
        }
    }
    let (mk, mk_el) = required(el, "mkbound")?;
    if !(0.0..=u16::MAX as f64).contains(&mk) || mk.fract() != 0.0 {
        return Err(mk_el.attr_err("value", format!("mkbound {mk} is not a valid mkbound")));
    }
    let depth = positive(el, "depth", None)?;
    let flap = if is_flap {
        Some(read_hinge(el, depth, two_d)?)
    } else {
        None
    };
    let paddle = match &flap {
        Some(h) => Paddle::Flap { hinge: h.variabledraft },
        None => Paddle::Piston,
    };
    let height = positive(el, "waveheight", None)?;
    let period = positive(el, "waveperiod", None)?;
    let gain = positive(el, "gainstroke", Some(1.0))?;
    let start = non_negative(el, "start")?;
    let mut duration = non_negative(el, "duration")?;
    if focused && duration == 0.0 {
        duration = non_negative(el, "fmovtime")?;
        if duration > 0.0 && non_negative(el, "fmovramp")? > 0.0 {
            warnings.push(format!(
                "<piston_focused><fmovramp>: the paddle stops at fmovtime = {duration} s without the ramp down"
            ));
        }
    }
    let order = match value(el, "waveorder")? {
        None => 1,
        Some((v, _)) if v == 1.0 || v == 2.0 => v as u8,
        Some((v, c)) => return Err(c.attr_err("value", format!("<waveorder> must be 1 or 2, got {v}"))),
    };
    let mut dir = match if is_flap { None } else { el.child("pistondir")? } {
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
        return Err(el.err(format!(
            "<{tag}><pistondir> must be a non-zero direction (in 2D, one with an x or z part)"
        )));
    }
    let (mut sea, harmonics, ramp) = if spectrum {
        if order == 2 && is_flap {
            let c = el.req_child("waveorder")?;
            return Err(c.attr_err(
                "value",
                "<flap_spectrum> at waveorder 2: surfzone makes the bound long waves of irregular \
                 seas with pistons only (Barthel et al. 1983, the seed's piston form): use \
                 waveorder 1, or a piston_spectrum",
            ));
        }
        let (mut sea, amplitudes) = read_sea(el, g, depth, height, period, paddle, focused)?;
        let mut harmonics: Vec<Harmonic> = sea
            .components
            .iter()
            .zip(&amplitudes)
            .map(|(c, a)| Harmonic {
                amplitude: gain * a,
                omega: c.omega,
                phase: c.phase,
            })
            .collect();
        if order == 2 {
            check_pair_count(el, sea.components.len())?;
            sea.add_bound_waves(g);
            harmonics.extend(
                sea.bound_piston_motion(&amplitudes, g)
                    .into_iter()
                    .map(|(a, omega, phase)| Harmonic {
                        amplitude: gain * a,
                        omega,
                        phase,
                    }),
            );
        }
        let ramp = non_negative(el, "ramptime")?;
        (PaddleSea::Irregular { sea, order }, harmonics, ramp)
    } else {
        let wave = RegularWave::new(depth, period, height, g);
        let phase = value(el, "phase")?.map_or(0.0, |v| v.0) * std::f64::consts::PI;
        let ramp = non_negative(el, "ramp")? * period;
        let mut harmonics = vec![Harmonic {
            amplitude: 0.5 * gain * wave.stroke(paddle),
            omega: wave.omega,
            phase,
        }];
        if order == 2 {
            let Some(a2) = wave.madsen_amplitude(paddle) else {
                let c = el.req_child("waveorder")?;
                return Err(c.attr_err(
                    "value",
                    "2nd-order generation by a flap hinged above the bed needs Schäffer's (1996) \
                     theory, which surfzone does not implement yet: use waveorder 1 or a hinge at \
                     or below the bed",
                ));
            };
            harmonics.push(Harmonic {
                amplitude: gain * a2,
                omega: 2.0 * wave.omega,
                phase: 2.0 * phase,
            });
        }
        warnings.extend(wave.warnings(order));
        (PaddleSea::Regular { wave, order }, harmonics, ramp)
    };
    let awas = match el.child("awas_zsurf")? {
        Some(a) => {
            if (dir.normalize() - DVec3::X).length() > 1e-9 {
                return Err(a.err(format!(
                    "<awas_zsurf> needs a piston moving along +x (pistondir 1 0 0), as DualSPHysics's; got {dir}"
                )));
            }
            let def = read_awas(&a, dp, height, start + ramp, spectrum, order)?;
            // A 2nd-order target over a 1st-order sea needs the sea's bound waves too.
            if let PaddleSea::Irregular { sea, .. } = &mut sea
                && def.order == 2
                && sea.bound.is_empty()
            {
                check_pair_count(&a, sea.components.len())?;
                sea.add_bound_waves(g);
            }
            Some(def)
        }
        None => None,
    };
    let mut save_motion = Vec::new();
    let mut save_serie = None;
    let mut save_serie_waves = None;
    let mut calc_serie_length = None;
    for c in el.children()? {
        let opt = |a: &str| -> Result<Option<f64>> {
            match c.opt_f64(a)? {
                Some(v) if !v.is_finite() => Err(c.attr_err(a, format!("<{}> {a} must be finite", c.name()))),
                v => Ok(v),
            }
        };
        let positive_opt = |a: &str| -> Result<Option<f64>> {
            match opt(a)? {
                Some(v) if v <= 0.0 => Err(c.attr_err(a, format!("<{}> {a} must be > 0, got {v}", c.name()))),
                v => Ok(v),
            }
        };
        match c.name() {
            "savemotion" => {
                // `periods` and `periodsteps` (_FmtXML_WavePaddles.xml) give the span and the
                // step in wave periods: time = periods T, timedt = T / periodsteps.
                c.check_attrs(&["time", "timedt", "xpos", "zpos", "periods", "periodsteps"])?;
                let time = match positive_opt("periods")? {
                    Some(n) => Some(n * period),
                    None => positive_opt("time")?,
                };
                let dt = match positive_opt("periodsteps")? {
                    Some(n) => Some(period / n),
                    None => positive_opt("timedt")?,
                };
                save_motion.push(SaveMotion {
                    time,
                    dt,
                    xpos: opt("xpos")?.unwrap_or(0.0),
                    zpos: opt("zpos")?.unwrap_or(0.0),
                });
            }
            "saveserie" => {
                c.check_attrs(&["timemin", "timemax", "timedt", "xpos"])?;
                let tmin = opt("timemin")?.unwrap_or(0.0);
                let tmax = c.f64("timemax")?;
                if tmax <= tmin {
                    return Err(c.err(format!("<saveserie>: timemax {tmax} must exceed timemin {tmin}")));
                }
                save_serie = Some(SaveSerie {
                    tmin,
                    tmax,
                    dt: positive_opt("timedt")?.unwrap_or(0.05),
                    xpos: opt("xpos")?.unwrap_or(0.0),
                });
            }
            // DualSPHysics's name, or the seed's spelling of it.
            "saveseriewaves" | "saveseriwaves" => {
                c.check_attrs(&["timemin", "timemax", "xpos"])?;
                let tmin = opt("timemin")?.unwrap_or(0.0);
                let tmax = c.f64("timemax")?;
                if tmax <= tmin {
                    return Err(c.err(format!("<{}>: timemax {tmax} must exceed timemin {tmin}", c.name())));
                }
                save_serie_waves = Some(SaveSerie {
                    tmin,
                    tmax,
                    dt: period / 100.0,
                    xpos: opt("xpos")?.unwrap_or(0.0),
                });
            }
            "calcserielength" => {
                c.check_attrs(&["timemax"])?;
                let tmax = c.f64("timemax")?;
                if !(tmax > 0.0 && tmax.is_finite()) {
                    return Err(c.attr_err("timemax", format!("<calcserielength> timemax must be > 0, got {tmax}")));
                }
                if tmax > MAX_SERIE_LENGTH_PERIODS * period {
                    return Err(c.attr_err(
                        "timemax",
                        format!(
                            "<calcserielength> timemax {tmax} s is over {MAX_SERIE_LENGTH_PERIODS} peak periods \
                             ({} s), more than any run needs",
                            MAX_SERIE_LENGTH_PERIODS * period
                        ),
                    ));
                }
                calc_serie_length = Some(tmax);
            }
            _ => {}
        }
    }
    Ok(PaddleDef {
        save_motion,
        save_serie,
        save_serie_waves,
        calc_serie_length,
        flap,
        element: match (is_flap, spectrum) {
            (false, false) => "piston",
            (false, true) => "piston_spectrum",
            (true, false) => "flap",
            (true, true) => "flap_spectrum",
        }
        .to_string(),
        mkbound: mk as u16,
        start,
        finish: (duration > 0.0).then_some(start + duration),
        motion: PaddleMotion {
            dir: dir.normalize(),
            harmonics,
            ramp,
        },
        sea,
        gain,
        awas,
        warnings,
    })
}

/// A flap's `variabledraft`, `flapaxis0` and `flapaxis1` (in 2D the axis must lie along y).
fn read_hinge(el: &El, depth: f64, two_d: bool) -> Result<FlapHinge> {
    let variabledraft = value(el, "variabledraft")?.map_or(0.0, |v| v.0);
    if !(variabledraft.is_finite() && variabledraft < depth) {
        return Err(el.err(format!(
            "<{}><variabledraft> {variabledraft} must lie below the still water level (depth {depth})",
            el.name()
        )));
    }
    let point = |name: &str| -> Result<DVec3> {
        let c = el.req_child(name)?;
        c.check_attrs(&["x", "y", "z"])?;
        c.xyz()
    };
    let (axis0, axis1) = (point("flapaxis0")?, point("flapaxis1")?);
    let d = axis1 - axis0;
    if !(d.length() > 0.0 && d.is_finite()) {
        return Err(el.err(format!(
            "<{}>: flapaxis0 and flapaxis1 must be different points",
            el.name()
        )));
    }
    if two_d && (d.x.abs() > 1e-9 * d.length() || d.z.abs() > 1e-9 * d.length()) {
        return Err(el.err(format!(
            "<{}>: in 2D the hinge axis (flapaxis0 → flapaxis1) must lie along y",
            el.name()
        )));
    }
    Ok(FlapHinge {
        axis0,
        axis1,
        variabledraft,
        lever: depth - variabledraft,
    })
}

/// `<awas_zsurf>`; `height` is the wave height (Hs for a spectrum), `ramp_end` when the ramp
/// ends (the default start).
/// Longest `<calcserielength>` search, in peak periods (each search samples the series' groups
/// 20 times per inverse bandwidth).
const MAX_SERIE_LENGTH_PERIODS: f64 = 100_000.0;

/// Most components a 2nd-order irregular sea may have: its bound waves are O(N²) pairs, each a
/// harmonic of the paddle's motion evaluated every time step.
const MAX_SECOND_ORDER_COMPONENTS: usize = 2000;

fn check_pair_count(el: &El, n: usize) -> Result<()> {
    if n > MAX_SECOND_ORDER_COMPONENTS {
        return Err(el.err(format!(
            "2nd order over {n} components means about {} bound-wave pairs, each evaluated every \
             time step: use at most {MAX_SECOND_ORDER_COMPONENTS} <waves>, or order 1",
            n * (n - 1) / 2
        )));
    }
    Ok(())
}

fn read_awas(el: &El, dp: f64, height: f64, ramp_end: f64, spectrum: bool, wave_order: u8) -> Result<AwasDef> {
    el.check_attrs(&[])?;
    el.check_children(AWAS_CHILDREN)?;
    let opt = |name: &str| -> Result<Option<(f64, El)>> { value(el, name) };
    let start = match opt("startawas")? {
        None => ramp_end,
        Some((v, _)) if v >= 0.0 && v.is_finite() => v,
        Some((v, c)) => return Err(c.attr_err("value", format!("<startawas> must be >= 0, got {v}"))),
    };
    let (swl, _) = required(el, "swl")?;
    // DualSPHysics's default is 2 for regular waves; an irregular sea's target follows the
    // order the paddle makes it at, so that a 2nd-order sea's bound long waves are not absorbed
    // as if they were reflected.
    let order = match opt("elevation")? {
        None => {
            if spectrum {
                wave_order
            } else {
                2
            }
        }
        Some((v, _)) if v == 1.0 || v == 2.0 => v as u8,
        Some((v, c)) => return Err(c.attr_err("value", format!("<elevation> must be 1 or 2, got {v}"))),
    };
    let gauge_x = match el.child("gaugex")? {
        None => 5.0 * dp,
        Some(c) => {
            c.check_attrs(&["value", "valueh", "valuedp"])?;
            let given: Vec<(&str, f64)> = [("value", 1.0), ("valueh", height), ("valuedp", dp)]
                .into_iter()
                .filter(|(a, _)| c.attr(a).is_some())
                .collect();
            if given.len() != 1 {
                return Err(c.err("<gaugex> takes exactly one of value (m), valueh (wave heights), valuedp (dp)"));
            }
            let (attr, unit) = given[0];
            let v = c.f64(attr)?;
            if !(v > 0.0 && v.is_finite()) {
                return Err(c.attr_err(attr, format!("<gaugex> {attr} must be > 0, got {v}")));
            }
            v * unit
        }
    };
    let gauge_y = opt("gaugey")?.map(|v| v.0);
    let gauge_zmin = opt("gaugezmin")?.map(|v| v.0);
    let gauge_zmax = opt("gaugezmax")?.map(|v| v.0);
    if let (Some(a), Some(b)) = (gauge_zmin, gauge_zmax)
        && a >= b
    {
        return Err(el.err(format!("<awas_zsurf>: gaugezmin {a} must be below gaugezmax {b}")));
    }
    let gauge_dz = match opt("gaugedp")? {
        None => 0.1 * dp,
        Some((v, _)) if v > 0.0 && v.is_finite() => v * dp,
        Some((v, c)) => return Err(c.attr_err("value", format!("<gaugedp> must be > 0, got {v}"))),
    };
    let coef_mass_limit = match opt("coefmasslimit")? {
        None => None,
        Some((v, _)) if v > 0.0 && v < 1.0 => Some(v),
        Some((v, c)) => return Err(c.attr_err("value", format!("<coefmasslimit> must lie in (0, 1), got {v}"))),
    };
    let save_data = match opt("savedata")? {
        None => 0,
        Some((v, _)) if [0.0, 1.0, 2.0, 3.0].contains(&v) => v as u8,
        Some((v, c)) => return Err(c.attr_err("value", format!("<savedata> must be 0, 1, 2 or 3, got {v}"))),
    };
    let limit_ace = match opt("limitace")? {
        None => 2.0,
        Some((v, _)) if v >= 0.0 && v.is_finite() => v,
        Some((v, c)) => return Err(c.attr_err("value", format!("<limitace> must be >= 0, got {v}"))),
    };
    let drift = match el.child("correction")? {
        None => None,
        Some(c) => {
            c.check_attrs(&["coefstroke", "coefperiod", "powerfunc"])?;
            let get = |a: &str| -> Result<f64> {
                let v = c.f64(a)?;
                if v > 0.0 && v.is_finite() {
                    Ok(v)
                } else {
                    Err(c.attr_err(a, format!("<correction> {a} must be > 0, got {v}")))
                }
            };
            Some(DriftCorrection {
                coef_stroke: get("coefstroke")?,
                coef_period: get("coefperiod")?,
                power: get("powerfunc")?,
            })
        }
    };
    Ok(AwasDef {
        start,
        swl,
        order,
        gauge_x,
        gauge_y,
        gauge_zmin,
        gauge_zmax,
        gauge_dz,
        coef_mass_limit,
        save_data,
        limit_ace,
        drift,
    })
}

/// The sea of a spectral element's `<spectrum>`, `<peakcoef>`, `<discretization>`, `<waves>` and
/// `<randomseed>` for significant height `hs` and peak period `tp` (a `<piston_spectrum>`'s, a
/// relaxation zone's `<rzwaves_spectrum>`).
pub(super) fn read_spectrum_sea(el: &El, g: f64, depth: f64, hs: f64, tp: f64) -> Result<IrregularSea> {
    let kind_el = el.req_child("spectrum")?;
    kind_el.check_attrs(&["value"])?;
    let kind = match kind_el.req_attr("value")? {
        "jonswap" => SpectrumKind::Jonswap {
            gamma: positive(el, "peakcoef", Some(3.3))?,
        },
        "pierson-moskowitz" => SpectrumKind::PiersonMoskowitz,
        other => {
            return Err(kind_el.attr_err(
                "value",
                format!("<spectrum> \"{other}\" is not a spectrum (jonswap, pierson-moskowitz)"),
            ));
        }
    };
    let disc = match el.child("discretization")? {
        None => Discretisation::Stretched,
        Some(c) => {
            c.check_attrs(&["value"])?;
            let v = c.req_attr("value")?;
            Discretisation::parse(v).ok_or_else(|| {
                c.attr_err(
                    "value",
                    format!(
                        "<discretization> \"{v}\" is not one of {}",
                        Discretisation::NAMES.join(", ")
                    ),
                )
            })?
        }
    };
    let waves = match value(el, "waves")? {
        None => 50,
        Some((v, _)) if (1.0..=100_000.0).contains(&v) && v.fract() == 0.0 => v as usize,
        Some((v, c)) => {
            return Err(c.attr_err(
                "value",
                format!("<waves> must be a whole number of components >= 1, got {v}"),
            ));
        }
    };
    let seed = match el.child("randomseed")? {
        None => 0,
        Some(c) => {
            c.check_attrs(&["value"])?;
            let v = c.i64("value")?;
            u64::try_from(v).map_err(|_| c.attr_err("value", format!("<randomseed> must be >= 0, got {v}")))?
        }
    };
    let spectrum = Spectrum { kind, hs, tp };
    Ok(IrregularSea::new(spectrum, depth, g, waves, disc, seed))
}

/// The spectrum, its components and the series start of a `<piston_spectrum>`; returns the sea
/// (phases shifted to the series start) and each component's stroke amplitude.
fn read_sea(
    el: &El,
    g: f64,
    depth: f64,
    hs: f64,
    tp: f64,
    paddle: Paddle,
    focused: bool,
) -> Result<(IrregularSea, Vec<f64>)> {
    let mut sea = read_spectrum_sea(el, g, depth, hs, tp)?;
    if focused {
        focus(el, &mut sea, hs)?;
    }
    let amplitudes = sea.paddle_amplitudes(paddle, g);
    if let Some(c) = el.child("serieini")? {
        c.check_attrs(&["value", "autofit"])?;
        let t0 = c.opt_f64("value")?.unwrap_or(0.0);
        if !(t0 >= 0.0 && t0.is_finite()) {
            return Err(c.attr_err("value", format!("<serieini> must be a finite time >= 0, got {t0}")));
        }
        let start = if c.opt_bool("autofit")?.unwrap_or(false) {
            sea.zero_crossing(&amplitudes, t0).ok_or_else(|| {
                c.err("<serieini autofit>: the paddle's motion has no zero crossing within 20 peak periods")
            })?
        } else {
            t0
        };
        sea.shift(start);
    }
    Ok((sea, amplitudes))
}

/// `piston_focused`: the components' amplitudes and phases for a focus at `xf` (the module's
/// doc gives the rule).
fn focus(el: &El, sea: &mut IrregularSea, hs: f64) -> Result<()> {
    let (xf, _) = required(el, "xf")?;
    if !(xf > 0.0 && xf.is_finite()) {
        return Err(el.err(format!("<piston_focused><xf> must be > 0 (from the paddle), got {xf}")));
    }
    let fphase = value(el, "fphase")?.map_or(0.0, |v| v.0).to_radians();
    let pretime = value(el, "fpretime")?.map_or(0.0, |v| v.0).max(0.0);
    let ramp = value(el, "ramptime")?.map_or(0.0, |v| v.0).max(0.0);
    let mut nwaves = 1000.0;
    for c in el.children()?.into_iter().filter(|c| c.name() == "maxwaveh") {
        c.check_attrs(&["nwaves", "time"])?;
        if let Some(n) = c.opt_f64("nwaves")? {
            if n < 2.0 {
                return Err(c.attr_err("nwaves", format!("<maxwaveh nwaves> must be >= 2, got {n}")));
            }
            nwaves = n;
        }
    }
    let sum: f64 = sea.components.iter().map(|c| c.amplitude).sum();
    if sum <= 0.0 {
        return Err(el.err("<piston_focused>: the spectrum's band carries no energy"));
    }
    let crest = 0.5 * hs * (nwaves.ln() / 2.0).sqrt();
    let slowest = sea
        .components
        .iter()
        .map(|c| {
            let kd = c.k * sea.depth;
            0.5 * (c.omega / c.k) * (1.0 + 2.0 * kd / (2.0 * kd).sinh())
        })
        .fold(f64::INFINITY, f64::min);
    let tf = ramp + pretime + xf / slowest;
    for c in &mut sea.components {
        c.amplitude *= crest / sum;
        c.phase = (c.k * xf - c.omega * tf + fphase).rem_euclid(std::f64::consts::TAU);
    }
    Ok(())
}
