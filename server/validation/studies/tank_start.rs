//! How the 20-layer 3D still tank (`surfzone validate hydrostatic3d --full`'s scene) settles
//! from other starts: the harness behind `validate::hydrostatic_case`'s notes on damped starts
//! and other packings.
//!
//! ```text
//! cargo run --release -p surfzone-validation --example tank_start -- [--packing cubic|fcc|bcc]
//!     [--damp-for 10] [--tau 0.1] [--jitter 0.0] [--run 40]
//! ```
//! `--packing fcc|bcc` replaces the fluid's cubic lattice sites by face- or body-centred cubic
//! sites filling the same region (the cubic sites' cells) at the same number density, with
//! hydrostatic densities and the mass per particle scaled so the fluid's mass is the region's;
//! the walls stay GenCase's. `--jitter F` moves each fluid particle by up to ±F dp along each
//! axis (ChaCha8, seed 1). `--damp-for T` multiplies every fluid velocity by exp(−dt / τ)
//! (`--tau`, seconds) after each step for the first T sqrt(d/g), then releases it; `--run` is
//! how long the tank runs after that, in sqrt(d/g). Every 2.5 sqrt(d/g) it prints the fluid's
//! largest, 99th-percentile and rms speed in sqrt(g d) and how many particles pass 1e-3.
//! Set `RAYON_NUM_THREADS` to choose the threads.

use glam::{DVec3, Vec3};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use surfzone_engine::particles::{Kind, Particles};
use surfzone_engine::sph::eos::Tait;
use surfzone_engine::zones::damping::{DampingShape, DampingZone};
use surfzone_engine::{Scene, Simulation};
use surfzone_validation::Mode;
use surfzone_validation::hydrostatic::hydrostatic_case;

fn main() -> Result<(), String> {
    let (mut packing, mut damp_for, mut tau, mut jitter, mut run) = ("cubic".to_string(), 0.0, 0.1, 0.0, 40.0);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--packing" => packing = value()?,
            "--damp-for" => damp_for = number(&a, &value()?)?,
            "--tau" => tau = number(&a, &value()?)?,
            "--jitter" => jitter = number(&a, &value()?)?,
            "--run" => run = number(&a, &value()?)?,
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    let case = hydrostatic_case(Mode::Full, true);
    let mut scene = Scene::from_xml(&case.xml, "hydrostatic3d.xml").map_err(|e| e.to_string())?;
    let (dp, g, d) = (case.dp, scene.gravity.length(), 0.3f64);
    let (unit, vref) = ((d / g).sqrt(), (g * d).sqrt());
    let mass_factor = match packing.as_str() {
        "cubic" => 1.0,
        "fcc" | "bcc" => repack(&mut scene, packing == "fcc"),
        _ => return Err(format!("--packing {packing}: not one of cubic, fcc, bcc")),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    for i in 0..scene.particles.len() {
        if scene.particles.kind[i].is_fluid() && jitter > 0.0 {
            scene.particles.pos[i] += DVec3::new(uniform(), uniform(), uniform()) * (2.0 * jitter * dp);
        }
    }
    println!("{packing}: {} fluid particles", scene.n_fluid());
    let mut sim = Simulation::new(&scene)?;
    sim.consts.mass_fluid *= mass_factor;
    if damp_for > 0.0 {
        // A plane zone below the tank whose full-damping reach covers all of it.
        sim.set_damping(vec![DampingZone {
            shape: DampingShape::Plane {
                origin: DVec3::new(0.0, 0.0, scene.domain_min.z - 1.0),
                normal: DVec3::Z,
                width: 1e-9,
                domain: None,
            },
            overlimit: scene.domain_max.z - scene.domain_min.z + 2.0,
            redumax: 1.0 / tau,
            factor: DVec3::ONE,
        }]);
    }
    let mut released = damp_for <= 0.0;
    let mut next_print = 2.5;
    let wall = std::time::Instant::now();
    loop {
        sim.step().map_err(|e| e.to_string())?;
        let t = sim.time() / unit;
        if !released && t >= damp_for {
            sim.set_damping(Vec::new());
            released = true;
        }
        if t < next_print {
            continue;
        }
        next_print += 2.5;
        let p = sim.particles();
        let mut v: Vec<f64> = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.vel[i].length() as f64 / vref)
            .collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let rms = (v.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
        println!(
            "t {t:5.1} sqrt(d/g){}: max {:.2e} p99 {:.2e} rms {rms:.2e}, {} above 1e-3, {} excluded ({:.0} s)",
            if released { "" } else { " (damped)" },
            v[n - 1],
            v[n * 99 / 100],
            v.iter().filter(|&&x| x > 1e-3).count(),
            sim.excluded().len(),
            wall.elapsed().as_secs_f64()
        );
        if t - damp_for >= run - 1e-9 {
            return Ok(());
        }
    }
}

fn number(flag: &str, v: &str) -> Result<f64, String> {
    v.parse().map_err(|_| format!("{flag} {v}: not a number"))
}

/// Replaces the fluid's cubic sites by fcc or bcc sites filling the region they stand for (the
/// box of their cells, dp wide), the number of sublattice planes along each axis rounded so the
/// number density stays near 1/dp³. Returns the factor that makes the mass per particle the
/// region's ρ0 V / N.
fn repack(scene: &mut Scene, fcc: bool) -> f64 {
    let dp = scene.dp;
    let old = scene.particles.clone();
    let fluid: Vec<usize> = (0..old.len()).filter(|&i| old.kind[i].is_fluid()).collect();
    let (lo, hi) = fluid.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(l, h), &i| (l.min(old.pos[i]), h.max(old.pos[i])),
    );
    let (lo, hi) = (lo - DVec3::splat(0.5 * dp), hi + DVec3::splat(0.5 * dp));
    let size = hi - lo;
    // Plane spacing in dp: fcc a/2 with 4 sites per a³ = 4 dp³; bcc a/2 with 2 per a³ = 2 dp³.
    let spacing = if fcc { 0.5 * 4f64.cbrt() } else { 0.5 * 2f64.cbrt() };
    let n = (size / (dp * spacing)).round().as_ivec3();
    let mut repacked = Particles::default();
    for i in 0..old.len() {
        if !old.kind[i].is_fluid() {
            repacked.push(old.idp[i], old.kind[i], old.mk[i], old.pos[i], old.vel[i], old.rho[i]);
        }
    }
    let (eos, g, mk) = (
        Tait::new(scene.rho0, scene.c0, scene.gamma),
        scene.gravity.length(),
        old.mk[fluid[0]],
    );
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                let keep = if fcc {
                    (i + j + k) % 2 == 0
                } else {
                    i % 2 == j % 2 && j % 2 == k % 2
                };
                if !keep {
                    continue;
                }
                let f = (DVec3::new(i as f64, j as f64, k as f64) + 0.5) / n.as_dvec3();
                let x = lo + f * size;
                let rho = eos.hydrostatic_density(g, hi.z - x.z) as f32;
                let id = repacked.len() as u32;
                repacked.push(id, Kind::Fluid, mk, x, Vec3::ZERO, rho);
            }
        }
    }
    let n_new = repacked.n_fluid();
    scene.particles = repacked;
    size.x * size.y * size.z / dp.powi(3) / n_new as f64
}
