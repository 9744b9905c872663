//! The box a wave model couples to (`surfzone demo coupled`, the `coupled_*` validations): an
//! open box (`open_box`) whose inlet takes a coupling peer's data, for the demo's Airy wave,
//! H = 0.05 m, T = 1.3 s in d = 0.3 m (kh 0.96, L 1.96 m). One way, the box is 1.25 L long into
//! an absorbing outlet; reflecting, 1 L to a wall; absorbing, 1 L to an outlet. Gauges 0.25,
//! 0.5 and 0.75 L in.

use super::open_box::{BoxEnd, BoxInlet, BoxSpec, box_with};
use serde::Serialize;
use surfzone_oceanwave::flume::FlumeConfig;

pub const G: f64 = 9.81;
pub const DEPTH: f64 = 0.3;
pub const HEIGHT: f64 = 0.05;
pub const PERIOD: f64 = 1.3;

/// The coupled box's coefh unless told otherwise: an open box's (`open_box::DEFAULT_COEFH`).
pub const DEFAULT_COEFH: f64 = super::open_box::DEFAULT_COEFH;

/// The three coupled cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Case {
    Oneway,
    Reflecting,
    Absorbing,
}

/// The SPH box of a case: `length` of fluid after the coupled inlet, gauges 0.25, 0.5 and
/// 0.75 L in.
pub fn coupled_box(end: BoxEnd, length: f64, dp: f64, duration: f64, coefh: f64) -> BoxSpec {
    let l = FlumeConfig::standard(G, DEPTH, HEIGHT, PERIOD).wavelength();
    BoxSpec {
        dp,
        depth: DEPTH,
        period: PERIOD,
        height: HEIGHT,
        length,
        inlet: BoxInlet::Coupled,
        end,
        gauges: vec![0.25 * l, 0.5 * l, 0.75 * l],
        time_max: duration,
        coefh,
    }
}

/// The box a case couples to (for `validate --write-scene`), TimeMax 20 s.
pub fn scene_xml(case: Case, dp: f64, coefh: f64) -> String {
    let l = FlumeConfig::standard(G, DEPTH, HEIGHT, PERIOD).wavelength();
    let (end, length) = case_box(case, l);
    box_with(&coupled_box(end, length, dp, 20.0, coefh))
}

pub fn case_box(case: Case, l: f64) -> (BoxEnd, f64) {
    match case {
        Case::Reflecting => (BoxEnd::Wall, l),
        Case::Absorbing => (BoxEnd::Outlet, l),
        Case::Oneway => (BoxEnd::Outlet, 1.25 * l),
    }
}
