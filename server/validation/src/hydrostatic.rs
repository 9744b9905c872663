//! `hydrostatic2d`, `hydrostatic3d`: tanks of still water settling to the hydrostatic pressure.

use crate::report::{Case, Mode, Report, finish, in_pool, metric, parse};
use surfzone_engine::Simulation;
use surfzone_service::error::CliError;
use surfzone_service::scenes::{self, Physics};

/// Still water settling in a tank with DBC walls. The bed pressure is the mean Tait pressure of
/// the fluid within 3 dp of the bed in the middle third of the tank, compared with ρ0 g (d − z̄),
/// the hydrostatic pressure at those particles' mean height z̄ above the bed (the particles sit
/// 1–3 dp above the bed, so ρ0 g d itself would be 4–12 % off by geometry alone); the free
/// surface is dp/2 above the top layer and the wall surface dp/2 above the bed particles, so
/// d = 0.5 m is the water between them. Run for 40·sqrt(d/g) (the reduced 3D tank 32.5, the
/// reduced 2D tank 30; the issue asks for at least 20): 2D d = 0.5 m, dp d/50 (full) or d/25
/// (reduced); 3D d = 0.3 m, dp d/20 or d/10.
pub fn hydrostatic_case(mode: Mode, three_d: bool) -> Case {
    let (d, layers) = match (three_d, mode) {
        (false, Mode::Full) => (0.5, 50.0),
        (false, Mode::Reduced) => (0.5, 25.0),
        (true, Mode::Full) => (0.3, 20.0),
        (true, Mode::Reduced) => (0.3, 10.0),
    };
    let dp = d / layers;
    let g: f64 = 9.81;
    // A lattice start rearranges into a disordered packing between about 10 and 25 sqrt(d/g) and
    // then settles; 40 sqrt(d/g) (the issue asks for at least 20) sees it settled.
    //
    // History and measurements: `docs/validation/hydrostatic.md` (`hydrostatic_case`).
    let t_end = match (three_d, mode) {
        (_, Mode::Full) => 40.0,
        (true, Mode::Reduced) => 32.5,
        (false, Mode::Reduced) => 30.0,
    } * (d / g).sqrt();
    let length = if three_d { d } else { 2.0 * d };
    // 3D uses DualSPHysics's 3D smoothing length h = 1.5 dp (coefh 0.866025), as its 3D dam
    // break does; 2D uses coefh 1.0 as Val2D.
    //
    // 3D walls are mDBC (DualSPHysics 5's modified DBC).
    //
    // Other packings instead (`tank_start --packing fcc|bcc`; the fluid region's 7220 cubic sites replaced by
    // 7200 face-centred or body-centred cubic sites at the same number density, hydrostatic
    // densities, mass per particle scaled to the region's): both start hotter (rms 1.1e-2 and
    // 1.5e-2 sqrt(g d) at 2.5 sqrt(d/g), where the cubic start has 2.0e-3; the walls stay cubic)
    // and at 17.5 fcc is at rms 1.7e-3, max 8.5e-3 (cubic 1.3e-3, 4.0e-3), bcc at 12.5 at rms
    // 3.6e-3, max 1.2e-2. Neither is a way to a quieter tank.
    //
    // History and measurements: `docs/validation/hydrostatic.md` (`hydrostatic_case`).
    let physics = Physics {
        coefh: if three_d { 0.866025 } else { 1.0 },
        boundary: if three_d { 2 } else { 1 },
        ..Physics::default()
    };
    let xml = scenes::still_tank(
        d,
        length,
        dp,
        if three_d { Some(d) } else { None },
        &physics,
        t_end,
        t_end / 10.0,
    );
    Case {
        xml,
        dp,
        t_end,
        a: length,
    }
}

pub fn hydrostatic(mode: Mode, threads: usize, three_d: bool) -> Result<Report, CliError> {
    let wall = std::time::Instant::now();
    let Case {
        xml,
        dp,
        t_end,
        a: length,
    } = hydrostatic_case(mode, three_d);
    let layers = (hydrostatic_depth(three_d) / dp).round();
    let g: f64 = 9.81;
    let name = if three_d { "hydrostatic3d" } else { "hydrostatic2d" };
    let scene = parse(&xml, &format!("{name}.xml"))?;
    let particles = scene.particles.len();
    let rho0 = scene.rho0;
    let (p_mean, p_expect, vmax, steps, mass, surface) = in_pool(threads, || -> Result<_, CliError> {
        let mut sim = Simulation::new(&scene).map_err(CliError::Other)?;
        let m0 = sim.fluid_mass();
        let p0 = sim.particles().clone();
        let fluid_z = p0
            .pos
            .iter()
            .zip(&p0.kind)
            .filter(|(_, k)| k.is_fluid())
            .map(|(p, _)| p.z);
        let surface = fluid_z.clone().fold(f64::NEG_INFINITY, f64::max) + 0.5 * dp;
        let bed = fluid_z.fold(f64::INFINITY, f64::min) - dp;
        while sim.time() < t_end {
            sim.step().map_err(|e| CliError::Numerical(e.to_string()))?;
        }
        let eos = sim.consts.eos;
        let m1 = sim.fluid_mass();
        let n_ex = sim.excluded().len();
        let steps = sim.steps();
        let p = sim.particles();
        let (mut sum_p, mut sum_e, mut n, mut vmax) = (0.0, 0.0, 0usize, 0f64);
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            vmax = vmax.max(p.vel[i].length() as f64);
            let x = p.pos[i];
            let middle = x.x > length / 3.0 && x.x < 2.0 * length / 3.0;
            if middle && x.z - bed <= 3.0 * dp + 1e-9 {
                sum_p += eos.pressure(p.rho[i]) as f64;
                sum_e += rho0 * g * (surface - x.z);
                n += 1;
            }
        }
        Ok((
            sum_p / n as f64,
            sum_e / n as f64,
            vmax,
            steps,
            (m0, m1, n_ex),
            surface - bed - 0.5 * dp,
        ))
    })??;
    let vref = (g * surface).sqrt();
    let metrics = vec![
        metric(
            "bed pressure error (relative)",
            (p_mean - p_expect) / p_expect,
            0.02,
            &format!(
                "mean {p_mean:.1} Pa vs hydrostatic {p_expect:.1} Pa (rho0 g d = {:.1} Pa)",
                rho0 * g * surface
            ),
        ),
        metric(
            "max speed / sqrt(g d)",
            vmax / vref,
            1e-3,
            &format!("max |v| = {vmax:.3e} m/s"),
        ),
        metric(
            "fluid mass change (relative)",
            (mass.1 - mass.0) / mass.0,
            1e-12,
            &format!("{} particles excluded", mass.2),
        ),
    ];
    Ok(finish(
        name,
        mode,
        format!(
            "d = {surface:.3} m, dp = {dp} m ({layers} layers), {:.2} s = {} sqrt(d/g), Symplectic, Wendland, artificial visco 0.01, Fourtakas DDT 0.1, {} walls",
            t_end,
            // Rounded to the half unit the durations are given in (32.5, 35, 40).
            (2.0 * t_end / (hydrostatic_depth(three_d) / g).sqrt()).round() / 2.0,
            if three_d { "mDBC" } else { "DBC" }
        ),
        metrics,
        wall,
        particles,
        steps,
    ))
}

fn hydrostatic_depth(three_d: bool) -> f64 {
    if three_d { 0.3 } else { 0.5 }
}
