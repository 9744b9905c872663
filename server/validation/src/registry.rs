//! `surfzone validate NAME [--full]`: the validations by name. Each has a full form (the figure
//! quoted in reports) and a reduced form that CI runs, with the resolution, duration and
//! tolerance of each written beside it in its own file.

use crate::dambreak2d::{dambreak_case, dambreak2d};
use crate::hydrostatic::{hydrostatic, hydrostatic_case};
use crate::report::{Mode, Report};
use surfzone_service::demo::{Case, Transport};
use surfzone_service::error::CliError;

pub struct Validation {
    pub name: &'static str,
    pub about: &'static str,
    pub run: fn(Mode, usize) -> Result<Report, CliError>,
    /// The scene the validation runs, as case XML (for `--write-scene`).
    pub scene: fn(Mode) -> String,
}

pub const ALL: &[Validation] = &[
    Validation {
        name: "dambreak2d",
        about: "2D dam break on a dry bed: surge front vs Koshizuka & Oka (1996) for T <= 3 (20 %)",
        run: dambreak2d,
        scene: |m| dambreak_case(m).xml,
    },
    Validation {
        name: "hydrostatic2d",
        about: "2D still-water tank: bed pressure within 2 % of hydrostatic, speed below 1e-3 sqrt(g d)",
        run: |m, t| hydrostatic(m, t, false),
        scene: |m| hydrostatic_case(m, false).xml,
    },
    Validation {
        name: "hydrostatic3d",
        about: "3D still-water tank: bed pressure within 2 % of hydrostatic, speed below 1e-3 sqrt(g d)",
        run: |m, t| hydrostatic(m, t, true),
        scene: |m| hydrostatic_case(m, true).xml,
    },
    Validation {
        name: "poiseuille",
        about: "periodic channel, start-up of plane Poiseuille flow: mDBC plates, layer velocities within 3 % of u_max of Morris et al.'s series (H/dp 40), uniform along x, no fluid lost",
        run: crate::poiseuille::poiseuille,
        scene: crate::poiseuille::poiseuille_scene_xml,
    },
    Validation {
        name: "waves_regular",
        about: "piston flume, regular waves: incident H within 3 % (H/dp 10), Kr < 5 % with AWAS + damping, >= 3x without",
        run: crate::waves_regular::waves_regular,
        scene: crate::waves_regular::scene_xml,
    },
    Validation {
        name: "waves_flap",
        about: "flap flume (hinge on the bed), H = 0.08 m: incident H within 3 % (dp 0.008, H/dp 10), Kr < 5 % with AWAS + damping, >= 3x without",
        run: crate::waves_regular::waves_flap,
        scene: crate::waves_regular::flap_scene_xml,
    },
    Validation {
        name: "rz_regular",
        about: "flume, regular waves from a relaxation zone (rzwaves_regular, DualSPHysics's example settings) + damping zone: incident H within 3 % (H/dp 10), Kr <= 3 %",
        run: crate::relaxation::rz_regular,
        scene: crate::relaxation::rz_scene_xml,
    },
    Validation {
        name: "rz_irregular",
        about: "flume, JONSWAP sea from a relaxation zone (rzwaves_spectrum): gauge Hm0 within 7 % of the components' linear series, correlation >= 0.9",
        run: crate::relaxation::rz_irregular,
        scene: crate::relaxation::rz_irregular_scene_xml,
    },
    Validation {
        name: "rz_current",
        about: "periodic channel, a current from a relaxation zone (rz_uniform): depth-mean current half a channel away within 2 %, level within 1 dp, no particle lost",
        run: crate::relaxation::rz_current,
        scene: crate::relaxation::rz_current_scene_xml,
    },
    Validation {
        name: "mlpiston_regular",
        about: "flume, regular waves from a multi-layer piston (piston1d) driven by layered Airy velocities: incident H within 3 % (H/dp 10), within 5 % of a single piston's",
        run: crate::mlpiston::mlpiston_regular,
        scene: crate::mlpiston::ml_scene_xml,
    },
    Validation {
        name: "waves_irregular",
        about: "piston flume, JONSWAP with AWAS: gauge Hm0 within 7 % of the components' linear series, correlation >= 0.9",
        run: crate::waves_irregular::waves_irregular,
        scene: crate::waves_irregular::irregular_scene_xml,
    },
    Validation {
        name: "solitary",
        about: "piston_solitary (Boussinesq), H/d 0.3: crest within 10 % of H at 1-4 m, celerity within 3 % of sqrt(g (d + H))",
        run: crate::solitary::solitary,
        scene: crate::solitary::solitary_scene_xml,
    },
    Validation {
        name: "focused",
        about: "piston_focused, JONSWAP Hs 0.04 m: the group focuses at xf's gauge, within 0.15 Tp of the linear focus time, crest within 15 % of the linear sum",
        run: crate::focused::focused,
        scene: crate::focused::focused_scene_xml,
    },
    Validation {
        name: "waves_decay",
        about: "piston flume, regular waves: with mDBC the height at 5 L within 5 % (H/dp 10), and less loss than DBC",
        run: crate::waves_decay::waves_decay,
        scene: crate::waves_decay::decay_scene_xml,
    },
    Validation {
        name: "inout_waves",
        about: "open boundaries: Stokes waves from an inlet to an absorbing outlet, 2 L box: H and eta RMSE within 4 %, Kr <= 4 %, mean level drift < dp/2",
        run: crate::inout_waves::inout_waves,
        scene: crate::inout_waves::waves_scene_xml,
    },
    Validation {
        name: "inout_waves_airy",
        about: "open boundaries: Airy waves (kh 1.37, H/L 0.016) from an inlet to an absorbing outlet, 2 L box: H and eta RMSE (vs linear theory) within 4 %, Kr <= 4 %, mean level drift < dp/2",
        run: crate::inout_waves::inout_waves_airy,
        scene: crate::inout_waves::airy_scene_xml,
    },
    Validation {
        name: "inout_jonswap",
        about: "open boundaries: a JONSWAP sea from an inlet to an absorbing outlet, 2 L box: Hm0 at the middle within 7 % of the target series",
        run: crate::inout_jonswap::inout_jonswap,
        scene: crate::inout_jonswap::jonswap_scene_xml,
    },
    Validation {
        name: "coupled_oneway",
        about: "coupling over gRPC: the stub's regular wave (kh 0.96) through a coupled inlet; SPH gauges' height within 5 %, phase within 0.05 T",
        run: |m, t| crate::coupled::coupled(Case::Oneway, Transport::Grpc, m, t),
        scene: |m| crate::coupled::scene(Case::Oneway, m),
    },
    Validation {
        name: "coupled_reflecting",
        about: "two-way coupling over gRPC: an SPH box ending at a wall; the stub sees Kr >= 0.8 (only the feedback makes it)",
        run: |m, t| crate::coupled::coupled(Case::Reflecting, Transport::Grpc, m, t),
        scene: |m| crate::coupled::scene(Case::Reflecting, m),
    },
    Validation {
        name: "coupled_absorbing",
        about: "two-way coupling over gRPC: an SPH box ending in an absorbing outlet; the stub sees Kr < 5 %",
        run: |m, t| crate::coupled::coupled(Case::Absorbing, Transport::Grpc, m, t),
        scene: |m| crate::coupled::scene(Case::Absorbing, m),
    },
    Validation {
        name: "coupled_oneway_zenoh",
        about: "the one-way case with its windows over zenoh",
        run: |m, t| crate::coupled::coupled(Case::Oneway, Transport::Zenoh, m, t),
        scene: |m| crate::coupled::scene(Case::Oneway, m),
    },
    Validation {
        name: "coupled_reflecting_zenoh",
        about: "the reflecting case with its windows over zenoh",
        run: |m, t| crate::coupled::coupled(Case::Reflecting, Transport::Zenoh, m, t),
        scene: |m| crate::coupled::scene(Case::Reflecting, m),
    },
    Validation {
        name: "coupled_absorbing_zenoh",
        about: "the absorbing case with its windows over zenoh",
        run: |m, t| crate::coupled::coupled(Case::Absorbing, Transport::Zenoh, m, t),
        scene: |m| crate::coupled::scene(Case::Absorbing, m),
    },
    Validation {
        name: "awas_long",
        about: "piston with AWAS over 50 (full 100) periods: mean paddle position and water level drift below 1 %, no particle loss",
        run: crate::awas_long::awas_long,
        scene: crate::awas_long::long_scene_xml,
    },
    Validation {
        name: "fuzz",
        about: "no input crashes the server: mutated scenes, data files and RPC messages (100,000 cases per target): no panic, no case over 10 s, every refusal with its reason",
        run: crate::fuzz::fuzz,
        scene: |_| surfzone_service::scenes::dam_break(0.2, 0.8, 0.02, None, &Default::default(), 0.1, 0.05, ""),
    },
];

/// The data files a validation's scene names (written beside it by `--write-scene`).
pub fn data_files(name: &str, mode: Mode) -> Vec<(String, String)> {
    match name {
        "mlpiston_regular" => crate::mlpiston::data_files(mode),
        _ => Vec::new(),
    }
}

pub fn find(name: &str) -> Result<&'static Validation, CliError> {
    ALL.iter().find(|v| v.name == name).ok_or_else(|| {
        let names: Vec<&str> = ALL.iter().map(|v| v.name).collect();
        CliError::BadInput(format!("no validation named '{name}' (known: {})", names.join(", ")))
    })
}
