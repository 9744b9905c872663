//! `<wavepaddles><piston_solitary>` (`_FmtXML_WavePaddlesSolitary.xml`): mkbound, theory (1
//! Rayleigh, 2 Boussinesq, the default, 3 KdV), start, depth, pistondir, durationcoef,
//! waveheight, waves, and for the waves after the first startcoefN, durationcoefN and
//! waveheightN (each defaulting to the previous wave's); `savemotion` is accepted. The paddle's
//! path is `wavemakers::solitary::paddle_path`.

use super::xml::{El, Result};
use crate::wavemakers::solitary::{SolitaryTheory, SolitaryWave, TrainWave, paddle_path};
use glam::DVec3;

/// A solitary-wave piston read from the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SolitaryDef {
    pub mkbound: u16,
    pub dir: DVec3,
    pub train: Vec<TrainWave>,
}

impl SolitaryDef {
    /// The piston's path: times from the first wave's start and positions along `dir`.
    pub fn path(&self) -> (Vec<f64>, Vec<DVec3>) {
        let (t, x) = paddle_path(&self.train);
        (t, x.iter().map(|&x| self.dir * x).collect())
    }

    pub fn start(&self) -> f64 {
        self.train.first().map_or(0.0, |w| w.start)
    }
}

fn value(el: &El, name: &str) -> Result<Option<f64>> {
    match el.child(name)? {
        None => Ok(None),
        Some(c) => {
            c.check_attrs(&["value"])?;
            Ok(Some(c.f64("value")?))
        }
    }
}

fn positive(el: &El, name: &str, v: Option<f64>) -> Result<Option<f64>> {
    match v {
        Some(x) if x <= 0.0 || x.is_nan() => Err(el.err(format!("<piston_solitary><{name}> must be > 0, found {x}"))),
        v => Ok(v),
    }
}

pub fn read_solitary(el: &El, g: f64, two_d: bool) -> Result<SolitaryDef> {
    el.check_attrs(&[])?;
    let mkbound =
        value(el, "mkbound")?.ok_or_else(|| el.err("<piston_solitary>: missing required element <mkbound>"))?;
    if !(0.0..=u16::MAX as f64).contains(&mkbound) || mkbound.fract() != 0.0 {
        return Err(el.err(format!("<piston_solitary><mkbound> {mkbound} is not a valid mkbound")));
    }
    let theory = match value(el, "theory")?.unwrap_or(2.0) as i64 {
        1 => SolitaryTheory::Rayleigh,
        2 => SolitaryTheory::Boussinesq,
        3 => SolitaryTheory::KdV,
        t => {
            return Err(el.err(format!(
                "<piston_solitary><theory> {t}: expected 1 (Rayleigh), 2 (Boussinesq) or 3 (KdV)"
            )));
        }
    };
    let depth = positive(el, "depth", value(el, "depth")?)?
        .ok_or_else(|| el.err("<piston_solitary>: missing required element <depth>"))?;
    let start = value(el, "start")?.unwrap_or(0.0).max(0.0);
    let mut dir = match el.child("pistondir")? {
        Some(d) => d.xyz_or_zero()?,
        None => DVec3::X,
    };
    if two_d {
        dir.y = 0.0;
    }
    if dir.length() == 0.0 {
        return Err(el.err("<piston_solitary><pistondir> has zero length"));
    }
    let dir = dir.normalize();
    let waves = value(el, "waves")?.unwrap_or(1.0);
    if waves < 1.0 || waves.fract() != 0.0 {
        return Err(el.err(format!("<piston_solitary><waves> {waves}: a whole number >= 1")));
    }
    let mut height = positive(el, "waveheight", value(el, "waveheight")?)?
        .ok_or_else(|| el.err("<piston_solitary>: missing required element <waveheight>"))?;
    let mut coef = positive(el, "durationcoef", value(el, "durationcoef")?)?.unwrap_or(1.0);
    let mut startcoef = 1.0;
    let mut train: Vec<TrainWave> = Vec::new();
    for n in 1..=waves as usize {
        if n > 1 {
            let tag = |base: &str| format!("{base}{n}");
            height = positive(el, &tag("waveheight"), value(el, &tag("waveheight"))?)?.unwrap_or(height);
            coef = positive(el, &tag("durationcoef"), value(el, &tag("durationcoef"))?)?.unwrap_or(coef);
            startcoef = positive(el, &tag("startcoef"), value(el, &tag("startcoef"))?)?.unwrap_or(startcoef);
        }
        let wave = SolitaryWave {
            height,
            depth,
            g,
            theory,
        };
        let start = match train.last() {
            None => start,
            Some(p) => p.start + startcoef * p.wave.duration() * p.duration_coef,
        };
        train.push(TrainWave {
            wave,
            start,
            duration_coef: coef,
        });
    }
    let mut known: Vec<String> = [
        "mkbound",
        "theory",
        "start",
        "depth",
        "pistondir",
        "durationcoef",
        "waveheight",
        "waves",
        "savemotion",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for n in 2..=waves.max(2.0) as usize + 8 {
        for b in ["startcoef", "durationcoef", "waveheight"] {
            known.push(format!("{b}{n}"));
        }
    }
    for c in el.children()? {
        if !known.iter().any(|k| k == c.name()) {
            c.soft(c.err(format!(
                "<{}> is not supported inside <piston_solitary> (supported: mkbound, theory, start, depth, pistondir, durationcoef, waveheight, waves, startcoefN, durationcoefN, waveheightN, savemotion)",
                c.name()
            )));
        }
    }
    Ok(SolitaryDef {
        mkbound: mkbound as u16,
        dir,
        train,
    })
}
