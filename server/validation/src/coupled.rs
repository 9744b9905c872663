//! The coupled validations (issue 6): `surfzone demo coupled`'s three cases, a server and the
//! wave-model stub on loopback, as `surfzone validate coupled_oneway|coupled_reflecting|
//! coupled_absorbing` (windows over gRPC) and the same names with `_zenoh` (windows over zenoh).
//!
//! Full: dp 0.01 m (H/dp 5), 6 periods analysed, the issue's bounds (height 5 %, phase
//! 0.05 T, Kr ≥ 0.8, Kr < 5 %). Reduced (CI): dp 0.02 m (H/dp 2.5), 2 periods, the issue's
//! phase and reflecting bounds (0.05 T, Kr ≥ 0.8), and two widened where this resolution costs
//! height: SPH's incident wave comes in a few % below the stub's and its outlet reflects a few %,
//! whose standing pattern puts the 0.25 and 0.75 L gauges lower still, so the one-way height
//! bound is 15 %; the absorbing case's stub sees the two waves' mismatch over its footprint as
//! reflection, so its bound is Kr < 10 %. The boxes run at coefh 1.5 ([`COUPLED_COEFH`], the
//! coupled box's default). History and measurements: `docs/validation/coupled.md`.

use crate::report::{Mode, Report, finish};
use surfzone_service::demo::{Case, DemoOptions, Limits, Transport, demo_coupled};
use surfzone_service::error::CliError;
use surfzone_service::scenes::coupled_box;

/// The coupled boxes' coefh: the open boxes' (h = 2.12 dp), one value for every box. The
/// module's note says why.
pub const COUPLED_COEFH: f64 = coupled_box::DEFAULT_COEFH;

fn dp_of(mode: Mode) -> f64 {
    if mode == Mode::Full { 0.01 } else { 0.02 }
}

fn limits(mode: Mode) -> Limits {
    match mode {
        Mode::Full => Limits::ISSUE,
        Mode::Reduced => Limits {
            height: 0.15,
            phase: 0.05,
            kr_reflecting: 0.8,
            kr_absorbing: 0.10,
        },
    }
}

pub fn scene(case: Case, mode: Mode) -> String {
    coupled_box::scene_xml(case, dp_of(mode), COUPLED_COEFH)
}

pub fn coupled(case: Case, transport: Transport, mode: Mode, threads: usize) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let name = match transport {
        Transport::Grpc => format!("coupled_{}", format!("{case:?}").to_lowercase()),
        Transport::Zenoh => format!("coupled_{}_zenoh", format!("{case:?}").to_lowercase()),
    };
    let out = std::env::temp_dir().join(format!("surfzone-validate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let r = demo_coupled(&DemoOptions {
        transport,
        case,
        out: out.clone(),
        dp: dp_of(mode),
        periods: if mode == Mode::Full { 6.0 } else { 2.0 },
        coefh: COUPLED_COEFH,
        threads,
        limits: limits(mode),
    })?;
    let l = &r.latency;
    let setup = format!(
        "{}; outputs in {}; {} windows, round trip p50 {:.1} ms / p99 {:.1} ms, exchange p50 {:.2} ms / p99 {:.2} ms, overhead {:.2} % of SPH time",
        r.setup,
        out.display(),
        l.windows,
        1e3 * l.p50_round_trip_s,
        1e3 * l.p99_round_trip_s,
        1e3 * l.p50_exchange_s,
        1e3 * l.p99_exchange_s,
        100.0 * l.overhead_ratio
    );
    // The SPH box's particles at the start (fluid and walls; the session's summary does not
    // list them).
    let particles = crate::report::parse(&scene(case, mode), &format!("{name}.xml"))?
        .particles
        .len();
    Ok(finish(&name, mode, setup, r.metrics, wall, particles, l.sph_steps))
}
