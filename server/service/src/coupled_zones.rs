//! Scenes whose open boundary zones take their data from a coupling peer
//! (`<imposevelocity mode="coupled">`): only `surfzone serve` has a peer to give them, so
//! `surfzone run` and job submission refuse them by name, and `surfzone check` describes the grid
//! each zone expects.

use surfzone_engine::Scene;
use surfzone_engine::zones::{CoupledInput, VelocityMode};

/// Each coupled zone of the scene: its index (the protocol's zone number, 0-based, in the order
/// of `<inoutzone>`) and its input grid.
pub fn coupled_zones(scene: &Scene) -> Vec<(usize, &CoupledInput)> {
    let Some(io) = &scene.inout else { return Vec::new() };
    io.zones
        .iter()
        .enumerate()
        .filter_map(|(i, z)| match &z.velocity {
            VelocityMode::Coupled(c) => Some((i, c.as_ref())),
            _ => None,
        })
        .collect()
}

/// The refusal for a command that has no peer (`what`: "surfzone run", "a job"), or `None`
/// where the scene has no coupled zone.
pub fn refusal(scene: &Scene, what: &str) -> Option<String> {
    let zones = coupled_zones(scene);
    if zones.is_empty() {
        return None;
    }
    let list: Vec<String> = zones
        .iter()
        .map(|(i, _)| format!("zone {i} (<inoutzone> {})", i + 1))
        .collect();
    Some(format!(
        "{}: {} take{} velocity and surface from a coupling peer (<imposevelocity mode=\"coupled\">), \
         and {what} has none to give them: run the scene as a session of `surfzone serve` with a \
         wave model attached (docs/coupling.md; `surfzone demo coupled` shows one), or give the \
         zone{} a velocity of its own",
        scene.file,
        list.join(", "),
        if zones.len() == 1 { "s its" } else { " their" },
        if zones.len() == 1 { "" } else { "s" },
    ))
}

/// What a coupled zone expects from its peer, for `surfzone check`.
pub fn describe(i: usize, c: &CoupledInput) -> String {
    let span = |v: &[f64], one: &str, many: &str| match (v.first(), v.last()) {
        (Some(a), Some(b)) if v.len() > 1 => format!("{} {many} ({a:.4} … {b:.4} m)", v.len()),
        (Some(a), _) => format!("1 {one} ({a:.4} m)"),
        _ => format!("no {one}"),
    };
    format!(
        "coupled: zone {i} expects u, w on {} × {} × {}, and η at {}; swl {:.4} m, depth {:.4} m; its peer attaches through `surfzone serve`",
        span(&c.section, "position along the zone", "positions along the zone"),
        span(&c.z, "level", "levels"),
        span(&c.xi, "distance from its plane", "distances from its plane"),
        span(&c.eta_xi, "distance", "distances"),
        c.swl,
        c.depth
    )
}
