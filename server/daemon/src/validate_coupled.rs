//! The coupled validations (issue 6): `surfzone demo coupled`'s three cases, a server and the
//! wave-model stub on loopback, as `surfzone validate coupled_oneway|coupled_reflecting|
//! coupled_absorbing` (windows over gRPC) and the same names with `_zenoh` (windows over zenoh).
//!
//! Full: dp 0.01 m (H/dp 5), 6 periods analysed, the issue's bounds (height 5 %, phase
//! 0.05 T, Kr ≥ 0.8, Kr < 5 %). Reduced (CI): dp 0.02 m (H/dp 2.5), 3 periods, the issue's
//! phase and reflecting bounds (0.05 T, Kr ≥ 0.8), and two widened where this resolution costs
//! height. SPH's incident wave comes in a few % below the stub's, and its outlet reflects a
//! few % (at dp 0.015: 4.4 % below over the gauges, 4.9 % reflected by Mansard–Funke on SPH's
//! gauges), whose standing pattern puts the 0.25 and 0.75 L gauges lower still, so the one-way
//! height bound is 15 %. The absorbing case's stub sees the two waves' mismatch over its
//! footprint as reflection, so its bound is Kr < 10 %. Measured at dp 0.02 (2026-12-15, about
//! 100 s each here against 235 s at dp 0.015): one-way −4.0, −2.6, −11.3 % (dp 0.015: −4.0,
//! −1.2, −6.6 %), phases within 0.028 T; reflecting Kr 0.906 (0.926); absorbing Kr 7.7 % (4.8 %).
//! Those figures are at coefh 1.2; see below for 1.5.
//!
//! The boxes here use coefh 1.5 ([`COUPLED_COEFH`], h = 2.12 dp) since 2026-12-15, as the open
//! boxes do now (`validate_inout::BOX_COEFH`; they were at 1.2, h = 1.70 dp, until their
//! outlet's reflection stopped growing with h). At a fixed h/dp a wave loses
//! height along an SPH box at a rate h/dp sets, not dp (`validate_inout::box_xml`): on this
//! wave 3.4 % per L at 1.2 and 1.1 % at 1.5 (`examples/box_decay`, H/dp 3). At H/dp 5 that
//! loss decided the one-way figure: at 1.2 `coupled_oneway --full` gave −0.8, −5.1, −3.8 %
//! (failing 5 % at 0.5 L), at 1.5 −1.8, −3.4, −2.7 %. A longer h makes the outlet reflect more
//! (`validate_inout::box_xml`), which the absorbing case shows: the stub's Kr 4.0 % at 1.5
//! against 2.4 % at 1.2, both inside the issue's 5 %. Reduced, at 1.5 (2026-12-15, 56–63 s
//! each, 1 thread, beside another run): one-way −5.4, +2.3, −6.9 %, phases within 0.031 T;
//! reflecting Kr 0.920; absorbing Kr 9.5 %. With the zones' buffers following their surface and
//! the piston's correction rate (`inout::Absorbing::rate`, later on 2026-12-15; 49–55 s each,
//! 1 thread, beside another run): one-way +1.3, +0.3, −1.0 %, phases within 0.014 T;
//! reflecting Kr 0.912; absorbing Kr 3.2 %. Each step sums over about
//! 1.56 times the neighbours ((1.5/1.2)² in 2D), over a time step 1.25 times as long, so the
//! cost per simulated second hardly changes. `surfzone demo coupled` uses 1.5 too: at its
//! default dp on 2 cores (2026-12-15) one-way took 175 s at 1.5 against 186 s at 1.2,
//! reflecting 183 s, absorbing 195 s, each within 5 minutes.

use crate::demo::{Case, DemoOptions, Limits, Transport, demo_coupled};
use crate::error::CliError;
use crate::validate::{Mode, Report, finish};

/// The coupled boxes' coefh: the open boxes' (h = 2.12 dp), one value for every box. The
/// module's note says why.
pub const COUPLED_COEFH: f64 = crate::validate_inout::BOX_COEFH;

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
    crate::demo::scene_xml(case, dp_of(mode), COUPLED_COEFH)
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
        periods: if mode == Mode::Full { 6.0 } else { 3.0 },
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
    // The SPH box's particles, from the session's summary (the demo copies it under sph/).
    let particles = std::fs::read_to_string(out.join("sph").join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
        .map_or(0, |v| {
            ["n_fluid", "n_boundary"]
                .iter()
                .map(|k| v[k].as_u64().unwrap_or(0))
                .sum::<u64>()
        });
    Ok(finish(
        &name,
        mode,
        setup,
        r.metrics,
        wall,
        particles as usize,
        l.sph_steps,
    ))
}
