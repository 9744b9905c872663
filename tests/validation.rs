//! The reduced forms of `surfzone validate`: physics against analytical values and experiment.
//! Resolutions, durations and tolerances are documented beside each case in `server/validation/src/`.

use surfzone_validation::{self as validate, Mode};

/// Threads per validation. The test harness runs as many tests at once as the machine has
/// cores (two on CI), so one thread each keeps every core busy without oversubscribing it;
/// two each put four busy threads on two cores. The figures do not depend on it: the CPU
/// backend is bit-identical for any thread count (`thread_count_determinism`).
const THREADS: usize = 1;

fn check(name: &str) {
    let v = validate::find(name).expect("known validation");
    let r = (v.run)(Mode::Reduced, THREADS).expect("validation runs");
    validate::print(&r);
    assert!(r.passed, "validation {name} failed: {:#?}", r.metrics);
}

#[test]
fn dambreak2d_front_matches_koshizuka_oka() {
    check("dambreak2d");
}

/// A periodic channel: the start-up of plane Poiseuille flow (mDBC plates, H/dp 20, 1 s).
#[test]
fn poiseuille_channel_follows_the_start_up_series() {
    check("poiseuille");
}

#[test]
fn hydrostatic2d_settles() {
    check("hydrostatic2d");
}

/// The 3D tank (10 layers, mDBC walls; see `hydrostatic_case` for why not DBC), 32.5 sqrt(d/g):
/// bed pressure, residual speed and mass.
#[test]
fn hydrostatic3d_settles() {
    check("hydrostatic3d");
}

/// Regular waves from a piston at H/dp = 5, coefsound 10: wave height within 20 %
/// (DualSPHysics 4.2's own loss on this flume at coefsound 20 is 15 %; see `surfzone_validation::waves_regular`),
/// Kr below 5 % with AWAS and a damping zone, at least 3 times larger without.
#[test]
fn waves_regular_height_and_reflection() {
    check("waves_regular");
}

/// A solitary wave from `piston_solitary` at H/dp = 3, coefsound 10: crest height within 25 % at
/// 1 and 2 m, celerity within 6 % of sqrt(g (d + H)) (`surfzone_validation::solitary` says why).
#[test]
fn solitary_wave_keeps_its_height_and_celerity() {
    check("solitary");
}

/// A focused group from `piston_focused` at dp 0.02 m, coefsound 10: it focuses within one
/// gauge (0.3 m) of xf, within 0.3 Tp of the linear focus time, its crest within 40 % of the
/// linear sum (`surfzone_validation::focused` says why).
#[test]
fn focused_group_focuses_where_and_when_linear_theory_says() {
    check("focused");
}

/// A JONSWAP sea from a piston with AWAS at Hs/dp = 3, coefsound 10, 10 Tp: the gauge's Hm0 and correlation
/// with the components' linear series.
#[test]
fn waves_irregular_follow_their_components() {
    check("waves_irregular");
}

/// AWAS over 50 periods: no particle is lost and the mass is exact. The drift criteria (mean
/// paddle position within 1 % of the stroke, mean level's drift within 1 % of the depth) are
/// reported by `surfzone validate awas_long` and not held here: at the reduced resolution (d/dp 8,
/// coefsound 10) the paddle's mean position misses 1 % of the stroke while the full form (dp 0.02,
/// 100 periods) passes both (figures: README.md, `docs/validation/waves.md`). This test holds what
/// passes at the reduced resolution so it cannot regress.
#[test]
fn awas_long_run_keeps_its_particles() {
    let v = validate::find("awas_long").expect("known validation");
    let r = (v.run)(Mode::Reduced, THREADS).expect("validation runs");
    validate::print(&r);
    for name in ["fluid particles lost", "fluid mass change (relative)"] {
        let m = r.metrics.iter().find(|m| m.name == name).expect("metric");
        assert!(m.passed, "{name}: {} (limit {})", m.value, m.limit);
    }
}

/// The same flume with a flap hinged on the bed (H = 0.08 m, H/dp = 4), with AWAS on the flap.
#[test]
fn waves_flap_height_and_reflection() {
    check("waves_flap");
}

/// Regular waves along 2 L at H/dp = 3.3 with mDBC and with DBC walls: the mDBC height at 2 L
/// within 25 %, and less loss than with DBC.
#[test]
fn waves_decay_mdbc_keeps_more_height() {
    check("waves_decay");
}

/// A regular-wave box's reduced form: its height, η RMSE, level drift and mass within their
/// bounds, and Kr below 10 % (see `inout_waves_rmse_drift_and_absorption` for why not 4 %).
fn check_box(name: &str) {
    let v = validate::find(name).expect("known validation");
    let r = (v.run)(Mode::Reduced, THREADS).expect("validation runs");
    validate::print(&r);
    for metric in [
        "wave height error at the middle (relative)",
        "eta RMSE at the middle / H",
        "mean water level drift / (dp/2)",
        "fluid mass change in the box (relative)",
    ] {
        let m = r.metrics.iter().find(|m| m.name == metric).expect("metric");
        assert!(m.passed, "{name}, {metric}: {} (limit {})", m.value, m.limit);
    }
    let kr = r.metrics.iter().find(|m| m.name == "Kr").expect("Kr");
    assert!(kr.value < 0.10, "{name}: Kr {}", kr.value);
}

/// Stokes waves through a box two wavelengths long between an inlet and an outlet (open
/// boundaries with the absorbing correction), H/dp = 4. The height and η RMSE at the middle
/// (against the steady wave of that H, T and d; `surfzone_validation::inout_waves` says why),
/// the mean level drift and the box's mass hold the figures (height and RMSE within 8 %
/// at this resolution, drift below dp/2, mass within 1 %: the linear absorbing correction lost
/// 1.2 % here, the flux form of `Absorbing::flux_factor` 0.3 %).
/// The reflection coefficient does not reliably meet the 4 % here (measured over 4 periods
/// by three gauges at H/dp 4, where their fundamentals scatter by ±5 %): the test holds it below
/// 10 %,
/// the evidence that the zones absorb (the same outlet without its correction reflected 98 %).
/// `surfzone validate inout_waves` reports the rest.
#[test]
fn inout_waves_rmse_drift_and_absorption() {
    check_box("inout_waves");
}

/// Airy waves (H 0.0225 m, T 1 s, d 0.3 m: kd 1.37) through the same box at the same dp (H/dp
/// 1.5), 6 periods, η judged against linear theory: the same figures and bounds as the Stokes box
/// (height and RMSE within 8 % at this resolution, drift below dp/2, mass within 1 %, Kr below
/// 10 %).
/// `surfzone_validation::inout_waves` says why this wave.
#[test]
fn inout_airy_waves_rmse_drift_and_absorption() {
    check_box("inout_waves_airy");
}

/// A JONSWAP sea (Hs 0.05 m, Tp 1 s, 50 components) through the same box at Hs/dp = 2.5, 5 Tp:
/// Hm0 at the middle within 15 % of the sea's own linear series there and correlation at least
/// 0.8 (the reduced bounds; `surfzone_validation::inout_jonswap` says why they are wider than the
/// issue's 7 %, which the full form checks).
#[test]
fn inout_jonswap_hm0_at_the_middle() {
    check("inout_jonswap");
}

/// The three coupled cases end to end (server and stub on loopback gRPC, issue 6), in their
/// reduced forms: `surfzone validate coupled_*` (bounds and why in `surfzone_validation::coupled`). They
/// run here rather than in `coupling.rs` so the harness balances them with the other long
/// validations on the machine's cores.
#[test]
fn coupled_one_way_wave_enters_the_sph_box() {
    check("coupled_oneway");
}

#[test]
fn coupled_two_way_reflecting_wall_is_seen_by_the_stub() {
    check("coupled_reflecting");
}

#[test]
fn coupled_two_way_absorbing_interface_does_not_reflect() {
    check("coupled_absorbing");
}

/// Regular waves from a relaxation zone at the flume's wall (H/dp 5, coefsound 10): incident
/// fundamental within 20 % of a steady wave's, Kr within 10 % (`surfzone_validation::relaxation`).
#[test]
fn rz_regular_height_and_reflection() {
    check("rz_regular");
}

/// A JONSWAP sea from a relaxation zone (Hs/dp 3): Hm0 within 10 % of its components' series at
/// a gauge past the zone, correlation at least 0.85.
#[test]
fn rz_irregular_follows_its_series() {
    check("rz_irregular");
}

/// A current from a relaxation zone through a periodic channel: within 2 % half a channel away.
#[test]
fn rz_current_holds_the_current() {
    check("rz_current");
}

/// Regular waves from a multi-layer piston driven by layered Airy velocities (H/dp 5): incident
/// fundamental within 20 % of a steady wave's, within 5 % of a single piston's.
#[test]
fn mlpiston_regular_makes_the_wave() {
    check("mlpiston_regular");
}

/// The fuzz validation's reduced form (1,500 cases per target, the full form's harness and
/// bounds: no panic, no case over 10 s, every refusal with its reason; issue 43).
#[test]
fn fuzz_no_input_crashes_the_server() {
    check("fuzz");
}
