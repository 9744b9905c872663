//! `<special><mlayerpistons>`: multi-layer pistons as DualSPHysics's `_FmtXML_MLPistons.xml`
//! writes them — `piston1d` (`mkbound`, `filevelx`, `incz`, `timedataini`, `smooth`) and
//! `piston2d` (`mkbound`, `incz`, `smoothz`, `smoothy`, and `veldata` with `filevelx`, `posy`,
//! `timedataini`); the physics: `crate::wavemakers::mlpiston`.
//!
//! A velocity file is the one DualSPHysics reads (and pydsphtools writes from a SPH run): `;`
//! separated, an optional first line naming the section (`px:;X;py:;Y`), a header
//! `time;pz_0;…;pz_{n-1};vel_0;…;vel_{n-1}`, then rows of the time, the n layers' heights and
//! their x velocities. `smoothy` is read and not applied (a warning says so); DualSPHysics's
//! AWAS on these pistons (`filezsurf`, `awas_zsurf`, "not available for now" in its format
//! file) is refused.

use super::inout_xml::{DataFiles, text_file};
use super::wavepaddles_xml::value;
use super::xml::{El, Result, unknown_element};
use crate::wavemakers::mlpiston::{LayerSeries, MlPistonDef};

const KINDS: &[&str] = &["piston1d", "piston2d"];

/// Reads the pistons.
pub fn read_mlpistons(el: &El, files: DataFiles) -> Result<Vec<MlPistonDef>> {
    el.check_attrs(&[])?;
    let mut out = Vec::new();
    for c in el.children()? {
        c.check_attrs(&[])?;
        let (series, smooth) = match c.name() {
            "piston1d" => {
                c.check_children(&[
                    "mkbound",
                    "filevelx",
                    "incz",
                    "timedataini",
                    "smooth",
                    "filezsurf",
                    "awas_zsurf",
                ])?;
                refuse_awas(&c)?;
                let incz = number(&c, "incz")?;
                let offset = number(&c, "timedataini")?;
                let s = series(&c, files, incz, 0.0, offset)?;
                (vec![s], level(&c, "smooth")?)
            }
            "piston2d" => {
                c.check_children(&["mkbound", "incz", "smoothz", "smoothy", "veldata"])?;
                let incz = number(&c, "incz")?;
                if level(&c, "smoothy")? > 0 {
                    c.warn(
                        "<piston2d><smoothy>: surfzone does not smooth the motion across y (only smoothz is applied)",
                    );
                }
                let mut all = Vec::new();
                for v in c.children()?.into_iter().filter(|v| v.name() == "veldata") {
                    v.check_attrs(&[])?;
                    v.check_children(&["filevelx", "posy", "timedataini"])?;
                    let (y, _) =
                        value(&v, "posy")?.ok_or_else(|| v.err("<veldata>: missing required element <posy>"))?;
                    let offset = number(&v, "timedataini")?;
                    let s = series(&v, files, incz, y, offset)?;
                    if let Some(last) = all.last().map(|l: &LayerSeries| l.y)
                        && y <= last
                    {
                        return Err(v.err(format!("<veldata> posy must increase: {y} after {last}")));
                    }
                    all.push(s);
                }
                if all.is_empty() {
                    return Err(c.err("<piston2d> has no <veldata>"));
                }
                (all, level(&c, "smoothz")?)
            }
            _ => return Err(unknown_element(&c, el, KINDS)),
        };
        let (mk, at) = value(&c, "mkbound")?
            .ok_or_else(|| c.err(format!("<{}>: missing required element <mkbound>", c.name())))?;
        if !(mk >= 0.0 && mk.fract() == 0.0 && mk <= u16::MAX as f64) {
            return Err(at.attr_err("value", format!("<mkbound> must be a whole number >= 0, got {mk}")));
        }
        out.push(MlPistonDef {
            mkbound: mk as u16,
            series,
            smooth,
        });
    }
    Ok(out)
}

/// A multi-layer piston moves its mk's particles itself: `<motion>` must declare the mk (with
/// `<mvnull>`, as DualSPHysics needs and pydsphtools writes), and no wavemaker may drive it too.
pub fn check_drives(
    pistons: &[(MlPistonDef, El)],
    motions: &[(crate::motion::BodyMotion, El)],
    paddles: &[super::wavepaddles_xml::PaddleDef],
) -> Result<()> {
    for (d, at) in pistons {
        if !motions.iter().any(|(m, _)| m.mkbound == d.mkbound) {
            return Err(at.err(format!(
                "<mlayerpistons> drives mkbound {0}, which has no <objreal ref=\"{0}\"> in <motion> \
                 (DualSPHysics needs one, with <mvnull>)",
                d.mkbound
            )));
        }
        if paddles.iter().any(|w| w.mkbound == d.mkbound) {
            return Err(at.err(format!(
                "<mlayerpistons> drives mkbound {}, which a <wavepaddles> wavemaker drives too",
                d.mkbound
            )));
        }
    }
    Ok(())
}

fn refuse_awas(c: &El) -> Result<()> {
    for n in ["filezsurf", "awas_zsurf"] {
        if let Some(a) = c.child(n)? {
            return Err(a.err(format!(
                "<{}><{n}>: AWAS on a multi-layer piston is not implemented (DualSPHysics's format file marks it \
                 \"not available for now\" too)",
                c.name()
            )));
        }
    }
    Ok(())
}

/// A finite number, 0 when absent.
fn number(el: &El, name: &str) -> Result<f64> {
    match value(el, name)? {
        None => Ok(0.0),
        Some((v, _)) if v.is_finite() => Ok(v),
        Some((v, c)) => Err(c.attr_err("value", format!("<{name}> must be finite, got {v}"))),
    }
}

/// A whole number of levels ≥ 0, 0 when absent.
fn level(el: &El, name: &str) -> Result<u32> {
    match value(el, name)? {
        None => Ok(0),
        Some((v, _)) if v >= 0.0 && v.fract() == 0.0 && v <= 1000.0 => Ok(v as u32),
        Some((v, c)) => Err(c.attr_err(
            "value",
            format!("<{name}> must be a whole number from 0 to 1000, got {v}"),
        )),
    }
}

/// The series of `<filevelx>` in `el`, heights raised by `incz`.
fn series(el: &El, files: DataFiles, incz: f64, y: f64, offset: f64) -> Result<LayerSeries> {
    let c = el.req_child("filevelx")?;
    c.check_attrs(&["value"])?;
    let name = c.req_attr("value")?;
    let bad = |msg: String| c.attr_err("value", format!("<filevelx> \"{name}\": {msg}"));
    let text = text_file(files, name).map_err(&bad)?;
    let mut s = LayerSeries {
        y,
        offset,
        times: Vec::new(),
        z: Vec::new(),
        u: Vec::new(),
    };
    let mut layers = None;
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(';').map(str::trim).filter(|v| !v.is_empty()).collect();
        let nums: Option<Vec<f64>> = cells.iter().map(|v| v.parse::<f64>().ok()).collect();
        let Some(nums) = nums else {
            // The section line and the header, before the first row.
            if s.times.is_empty() {
                if cells.first().is_some_and(|h| h.eq_ignore_ascii_case("time")) {
                    if cells.len() < 3 || cells.len().is_multiple_of(2) {
                        return Err(bad(format!(
                            "line {}: the header has {} columns; expected time, n layer heights and n velocities",
                            k + 1,
                            cells.len()
                        )));
                    }
                    layers = Some((cells.len() - 1) / 2);
                }
                continue;
            }
            return Err(bad(format!("line {}: expected numbers, got \"{line}\"", k + 1)));
        };
        let n = *layers.get_or_insert(nums.len().saturating_sub(1) / 2);
        if nums.len() != 1 + 2 * n || n == 0 || nums.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "line {}: expected {} finite numbers (time, {n} heights, {n} velocities), got {}",
                k + 1,
                1 + 2 * n,
                nums.len()
            )));
        }
        let t = nums[0];
        if let Some(&last) = s.times.last()
            && t <= last
        {
            return Err(bad(format!("line {}: times must increase ({t} after {last})", k + 1)));
        }
        let mut pairs: Vec<(f64, f64)> = (0..n).map(|i| (nums[1 + i] + incz, nums[1 + n + i])).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        if pairs.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(bad(format!("line {}: two layers at the same height", k + 1)));
        }
        s.times.push(t);
        s.z.push(pairs.iter().map(|p| p.0).collect());
        s.u.push(pairs.iter().map(|p| p.1).collect());
    }
    if s.times.is_empty() {
        return Err(bad("no rows of data".into()));
    }
    Ok(s)
}
