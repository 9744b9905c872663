//! mDBC boundaries (`Boundary` 2): ghost-node densities, still water, and bad input.

use surfzone_engine::{Backend, Scene, Simulation};
use surfzone_service::scenes::{Physics, still_tank};

const DEPTH: f64 = 0.3;
const LENGTH: f64 = 0.6;
const DP: f64 = 0.01;

fn tank(boundary: u8, time_max: f64) -> Scene {
    let physics = Physics {
        boundary,
        density_dt: 1,
        ..Physics::default()
    };
    let xml = still_tank(DEPTH, LENGTH, DP, None, &physics, time_max, time_max);
    Scene::from_xml(&xml, "tank.xml").expect("tank scene")
}

/// A linear density field over the tank: 20 kg/m³ per metre down and 5 along x.
fn field(x: glam::DVec3) -> f64 {
    1000.0 + 5.0 * (x.x - 0.5 * LENGTH) + 20.0 * (DEPTH - x.z)
}

/// The 2D tank with its fluid at rest holding `field` and its walls at ρ0, ready to step.
fn tank_holding_the_field(physics: &Physics) -> (Scene, Simulation) {
    let (scene, sim) = tank_holding(physics, field);
    assert_eq!(scene.bound_normals.len(), scene.particles.n_boundary());
    (scene, sim)
}

/// The 2D tank with its fluid at rest holding the density field `rho` and its walls at ρ0.
fn tank_holding(physics: &Physics, rho: impl Fn(glam::DVec3) -> f64) -> (Scene, Simulation) {
    let xml = still_tank(DEPTH, LENGTH, DP, None, physics, 1.0, 1.0);
    let mut scene = Scene::from_xml(&xml, "tank.xml").expect("tank scene");
    for i in 0..scene.particles.len() {
        scene.particles.rho[i] = if scene.particles.kind[i].is_fluid() {
            rho(scene.particles.pos[i]) as f32
        } else {
            1000.0
        };
    }
    let sim = Simulation::new(&scene).expect("simulation");
    (scene, sim)
}

/// The 2D tank's wall particles below 0.2 m (0.1 m under the surface) whose ghost nodes lie
/// inside the water, with fluid all round (the corners' included), with their ghost vectors.
fn walls_with_wet_ghosts(scene: &Scene, p: &surfzone_engine::particles::Particles) -> Vec<(usize, glam::DVec3)> {
    (0..p.len())
        .filter(|&i| !p.kind[i].is_fluid() && p.pos[i].z <= 0.2)
        .map(|i| (i, scene.bound_normals[p.idp[i] as usize].as_dvec3()))
        .filter(|&(i, g)| {
            let ghost = p.pos[i] + g;
            g != glam::DVec3::ZERO && ghost.x > 0.0 && ghost.x < LENGTH && ghost.z > 0.0
        })
        .collect()
}

/// The first-order corrected ghost interpolation reproduces a linear density field exactly: with
/// the fluid at rest holding one, every wall particle whose ghost node has fluid on all sides
/// (below 0.2 m, 0.1 m under the surface) gets the field's value at its own position. The fluid
/// starts at rest without density diffusion, so the first force evaluation sees the field
/// unchanged, and that evaluation's boundary densities are what the step leaves on the walls.
/// Bound: 0.01 kg/m³, f32 rounding of sums of order 1000 over some 30 neighbours (a few 1e-3),
/// against the 0.05–2 kg/m³ by which the field changes between a particle and its ghost: a wrong
/// sign or a missing gradient term misses it by 5 to 200 times.
#[test]
fn wall_densities_continue_a_linear_field() {
    let physics = Physics {
        boundary: 2,
        density_dt: 0,
        ..Physics::default()
    };
    let (scene, mut sim) = tank_holding_the_field(&physics);
    sim.step().expect("one step");
    let p = sim.particles().clone();
    let (mut checked, mut worst) = (0, 0f64);
    let (mut walls, mut bed) = (0, 0);
    for (i, g) in walls_with_wet_ghosts(&scene, &p) {
        if g.x.abs() > 1e-6 && g.z.abs() < 1e-6 {
            walls += 1;
        }
        if g.x.abs() < 1e-6 {
            bed += 1;
        }
        let want = field(p.pos[i]);
        worst = worst.max((p.rho[i] as f64 - want).abs());
        checked += 1;
    }
    eprintln!("{checked} wall particles ({walls} side, {bed} bed): worst {worst:.2e} kg/m³");
    assert!(walls >= 20 && bed >= 60, "{walls} side and {bed} bed particles checked");
    assert!(worst < 0.01, "worst wall density error {worst} kg/m³");
}

/// A wall never pulls on the fluid: with the fluid in tension (a field 8–16 kg/m³ below ρ0,
/// which the ghost interpolation would continue onto the walls, as it continues the field of
/// `wall_densities_continue_a_linear_field`), the mDBC walls hold ρ0, as DualSPHysics holds its
/// walls (`ComputeVelrhopBound`), and as the DBC walls of the same tank do. Next to the free
/// surface, where the ghosts' kernel support is cut, unheld walls took densities below ρ0; with
/// the hold the 20-layer 3D tank's largest speed after 40 sqrt(d/g) went from 5.8e-3 to
/// 4.1e-3 sqrt(g d) (`hydrostatic3d --full`).
///
/// What is measured: the first fluid column's mean acceleration away from the side walls over
/// the first step (its velocity over the time stepped), below 0.2 m. The fluid in tension
/// draws it inward, towards its own lower pressure, against walls at ρ0. DBC's walls and held
/// mDBC walls give the same acceleration, to 1 % (they can differ only in the corrector, where
/// DBC's walls have gained a little density by continuity); walls taking the field's
/// 984–992 kg/m³ hold it in place (0.02 m/s² against 587 m/s², measured without the hold). The
/// GPU holds them the same (to the parity bound, 0.01 kg/m³ and 1e-3 dp).
#[test]
fn walls_never_pull_on_the_fluid() {
    let inward = |boundary: u8| -> (f64, Scene) {
        let physics = Physics {
            boundary,
            density_dt: 0,
            ..Physics::default()
        };
        let (scene, mut sim) = tank_holding(&physics, |x| field(x) - 16.0);
        sim.step().expect("one step");
        let t = sim.time();
        let p = sim.particles();
        let (mut sum, mut n) = (0.0, 0);
        for i in 0..p.len() {
            let x = p.pos[i];
            if !p.kind[i].is_fluid() || x.z > 0.2 {
                continue;
            }
            if x.x < 1.5 * DP {
                sum += p.vel[i].x as f64 / t;
                n += 1;
            } else if x.x > LENGTH - 1.5 * DP {
                sum -= p.vel[i].x as f64 / t;
                n += 1;
            }
        }
        assert!(n >= 30, "{n} particles next to the side walls");
        (sum / n as f64, scene)
    };
    let (dbc, _) = inward(1);
    let (mdbc, scene) = inward(2);
    eprintln!("acceleration away from the side walls: DBC {dbc:.4} m/s², mDBC {mdbc:.4} m/s²");
    assert!(dbc > 0.0, "the fluid in tension draws the column inward ({dbc})");
    assert!((mdbc / dbc - 1.0).abs() < 0.01, "mDBC: {mdbc} m/s², DBC: {dbc} m/s²");
    gpu_matches_cpu(&scene, 1e-4, DP);
}

/// The same in 3D (h = 1.5 dp, the 4×4 system, walls in y too): a field sloping along x, y and z
/// is continued onto the bed, the four side walls and their corners. Bound as in 2D.
#[test]
fn wall_densities_continue_a_linear_field_in_3d() {
    let (depth, side, dp) = (0.12, 0.2, 0.02);
    let field3 = |x: glam::DVec3| 1000.0 + 5.0 * (x.x - 0.1) + 3.0 * (x.y - 0.1) + 20.0 * (depth - x.z);
    let physics = Physics {
        boundary: 2,
        density_dt: 0,
        coefh: 0.866025,
        ..Physics::default()
    };
    let xml = still_tank(depth, side, dp, Some(side), &physics, 1.0, 1.0);
    let mut scene = Scene::from_xml(&xml, "tank3d.xml").expect("3D tank scene");
    for i in 0..scene.particles.len() {
        scene.particles.rho[i] = if scene.particles.kind[i].is_fluid() {
            field3(scene.particles.pos[i]) as f32
        } else {
            1000.0
        };
    }
    let mut sim = Simulation::new(&scene).expect("simulation");
    sim.step().expect("one step");
    let p = sim.particles().clone();
    let (mut checked, mut worst, mut y_walls) = (0, 0f64, 0);
    for i in 0..p.len() {
        if p.kind[i].is_fluid() || p.pos[i].z > depth - 0.05 {
            continue;
        }
        let g = scene.bound_normals[p.idp[i] as usize].as_dvec3();
        let ghost = p.pos[i] + g;
        let inside = (0.0..side).contains(&ghost.x) && (0.0..side).contains(&ghost.y) && ghost.z > 0.0;
        if g == glam::DVec3::ZERO || !inside {
            continue;
        }
        if g.y.abs() > 1e-6 {
            y_walls += 1;
        }
        worst = worst.max((p.rho[i] as f64 - field3(p.pos[i])).abs());
        checked += 1;
    }
    eprintln!("3D: {checked} wall particles ({y_walls} facing y): worst {worst:.2e} kg/m³");
    assert!(checked >= 200 && y_walls >= 50, "{checked} checked, {y_walls} facing y");
    assert!(worst < 0.01, "worst 3D wall density error {worst} kg/m³");
}

/// Still water stays still and hydrostatic: after 1 s (about 6 sloshing-free gravity time
/// scales sqrt(d/g)), the fastest fluid particle moves at under 2 % of sqrt(g d) and the mean
/// pressure over the bottom three layers in the middle is within 3 % of ρ0 g (depth below the
/// surface), the bound the DBC still-tank validation holds (hydrostatic2d). The run also shows
/// that mDBC leaves less gap under the water than DBC: the bottom layer settles lower.
#[test]
fn still_water_stays_still_with_mdbc() {
    let g: f64 = 9.81;
    let mut lowest = Vec::new();
    for boundary in [1u8, 2] {
        let scene = tank(boundary, 1.0);
        let mut sim = Simulation::new(&scene).expect("simulation");
        let m0 = sim.fluid_mass();
        while sim.time() < 1.0 {
            sim.step().expect("step");
        }
        assert!(sim.excluded().is_empty(), "Boundary {boundary}: fluid lost");
        assert!((sim.fluid_mass() - m0).abs() < 1e-9 * m0);
        let eos = sim.consts.eos;
        let p = sim.particles();
        let mut vmax = 0f64;
        let (mut sp, mut se, mut n) = (0.0, 0.0, 0);
        let mut bottom = Vec::new();
        let fluid_top = DEPTH + 0.5 * DP;
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            vmax = vmax.max(p.vel[i].length() as f64);
            let x = p.pos[i];
            if (x.x - 0.5 * LENGTH).abs() < 0.1 && x.z < 3.5 * DP {
                sp += eos.pressure(p.rho[i]) as f64;
                se += 1000.0 * g * (fluid_top - x.z);
                n += 1;
            }
            if (x.x - 0.5 * LENGTH).abs() < 0.2 && x.z < 1.5 * DP {
                bottom.push(x.z);
            }
        }
        assert!(n > 50, "{n} particles near the bed");
        let ratio = sp / se;
        eprintln!(
            "Boundary {boundary}: vmax {vmax:.4} m/s, bed pressure / hydrostatic {ratio:.4}, bottom layer z {:.5}",
            bottom.iter().sum::<f64>() / bottom.len() as f64
        );
        assert!(vmax < 0.02 * (g * DEPTH).sqrt(), "Boundary {boundary}: vmax {vmax}");
        if boundary == 2 {
            assert!((ratio - 1.0).abs() < 0.03, "mDBC bed pressure ratio {ratio}");
        }
        lowest.push(bottom.iter().sum::<f64>() / bottom.len() as f64);
    }
    assert!(
        lowest[1] < lowest[0],
        "mDBC bottom layer at {} vs DBC {}",
        lowest[1],
        lowest[0]
    );
}

fn edited(find: &str, replace: &str) -> String {
    let xml = still_tank(DEPTH, LENGTH, DP, None, &Physics::default(), 0.1, 0.1);
    assert!(xml.contains(find), "the generated scene holds {find}");
    xml.replacen(find, replace, 1)
}

fn error_of(xml: &str) -> String {
    match Scene::from_xml(xml, "tank.xml") {
        Ok(_) => panic!("the scene was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_boundary_parameters_are_refused_with_their_line() {
    let e = error_of(&edited(
        r#"<parameter key="Boundary" value="1" />"#,
        r#"<parameter key="Boundary" value="3" />"#,
    ));
    assert!(
        e.contains("tank.xml:") && e.contains("Boundary") && e.contains("2 (mDBC)"),
        "{e}"
    );
    let e = error_of(&edited(
        r#"<parameter key="Boundary" value="1" />"#,
        r#"<parameter key="Boundary" value="2" /><parameter key="SlipMode" value="4" />"#,
    ));
    assert!(e.contains("SlipMode") && e.contains("3 (mDBC2 free slip)"), "{e}");
    // NoPenetration on walls it does not correct (SlipMode 1 here): ignored with a warning
    // naming its line, as DualSPHysics's reader ignores it.
    let s = Scene::from_xml(
        &edited(
            r#"<parameter key="Boundary" value="1" />"#,
            r#"<parameter key="Boundary" value="2" /><parameter key="NoPenetration" value="1" />"#,
        ),
        "tank.xml",
    )
    .expect("read");
    assert!(!s.params.no_penetration);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.starts_with("line ") && w.contains("NoPenetration") && w.contains("SlipMode 2 or 3")),
        "{:?}",
        s.warnings
    );
}

/// mDBC2 (`SlipMode` 3): each wall particle takes its ghost's density, corrected to first order
/// (exact for a linear field), with the hydrostatic pressure across the gap added,
/// p_b = p(ρ_g) − ρ0 gravity·g (g the ghost vector; on the bed ρ0 g |g|): on the bed the
/// field's own slope (20 kg/m³ per m) is replaced by the hydrostatic one (ρ0 g/c0², 8 kg/m³ per
/// m here), and on the side walls the field's slope along x is not carried at all. A wall
/// taking `SlipMode` 1's value (the field at its own position) misses by up to 0.8 kg/m³ on the
/// bed and 0.35 on the walls; the bound, 0.01 kg/m³, is the f32 rounding of the first test.
#[test]
fn mdbc2_walls_clone_the_ghost_pressure() {
    let physics = Physics {
        boundary: 2,
        slip_mode: 3,
        visco_bound_factor: 0.0,
        density_dt: 0,
        ..Physics::default()
    };
    let (scene, mut sim) = tank_holding_the_field(&physics);
    let eos = sim.consts.eos;
    let gravity = sim.consts.gravity;
    sim.step().expect("one step");
    let p = sim.particles().clone();
    let (mut checked, mut worst, mut worst_rule1) = (0, 0f64, 0f64);
    for (i, g) in walls_with_wet_ghosts(&scene, &p) {
        let ghost = p.pos[i] + g;
        let p_b = eos.pressure(field(ghost) as f32) as f64 - 1000.0 * gravity.dot(g);
        let want = eos.density_for_pressure(p_b);
        worst = worst.max((p.rho[i] as f64 - want).abs());
        worst_rule1 = worst_rule1.max((field(p.pos[i]) - want).abs());
        checked += 1;
    }
    eprintln!(
        "mDBC2: {checked} wall particles: worst {worst:.2e} kg/m³ (SlipMode 1's value would be {worst_rule1:.2} off)"
    );
    assert!(checked >= 80, "{checked} wall particles checked");
    assert!(worst_rule1 > 0.3, "the test tells the rules apart ({worst_rule1})");
    assert!(worst < 0.01, "worst mDBC2 wall density error {worst} kg/m³");
}

/// The GPU backend's mDBC gives the CPU's densities and motion, in 2D and 3D.
#[test]
fn gpu_mdbc_matches_the_cpu() {
    gpu_matches_cpu(&tank(2, 0.05), 0.05, DP);
    let physics = Physics {
        boundary: 2,
        coefh: 0.866025,
        ..Physics::default()
    };
    let xml = still_tank(0.12, 0.2, 0.02, Some(0.2), &physics, 0.02, 0.02);
    gpu_matches_cpu(&Scene::from_xml(&xml, "tank3d.xml").expect("3D tank"), 0.02, 0.02);
}

/// The same with mDBC2's rule (`SlipMode` 3), in 2D and 3D.
#[test]
fn gpu_mdbc2_matches_the_cpu() {
    let physics = Physics {
        boundary: 2,
        slip_mode: 3,
        visco_bound_factor: 0.0,
        density_dt: 1,
        coefh: 1.2,
        ..Physics::default()
    };
    let xml = still_tank(DEPTH, LENGTH, DP, None, &physics, 0.05, 0.05);
    gpu_matches_cpu(&Scene::from_xml(&xml, "tank.xml").expect("tank"), 0.05, DP);
    let physics3 = Physics {
        coefh: 0.866025,
        ..physics
    };
    let xml = still_tank(0.12, 0.2, 0.02, Some(0.2), &physics3, 0.02, 0.02);
    gpu_matches_cpu(&Scene::from_xml(&xml, "tank3d.xml").expect("3D tank"), 0.02, 0.02);
}

fn gpu_matches_cpu(scene: &Scene, t: f64, dp: f64) {
    let Some(mut gpu) = surfzone_tests::gpu_or_skip(scene) else {
        return;
    };
    let mut cpu = Simulation::new(scene).expect("simulation");
    Backend::advance(&mut cpu, t).expect("cpu run");
    gpu.advance(t).expect("gpu run");
    let a = cpu.particles().clone();
    let b = gpu.particles().expect("gpu particles").clone();
    let by_id = |p: &surfzone_engine::particles::Particles| {
        let mut v: Vec<usize> = (0..p.len()).collect();
        v.sort_by_key(|&i| p.idp[i]);
        v
    };
    let (ia, ib) = (by_id(&a), by_id(&b));
    assert_eq!(ia.len(), ib.len());
    let (mut drho_b, mut dpos) = (0f64, 0f64);
    for (&i, &j) in ia.iter().zip(&ib) {
        if a.kind[i].is_fluid() {
            dpos = dpos.max((a.pos[i] - b.pos[j]).length());
        } else {
            drho_b = drho_b.max((a.rho[i] - b.rho[j]).abs() as f64);
        }
    }
    eprintln!(
        "{}: GPU vs CPU after {t} s: boundary density {drho_b:.2e} kg/m³, fluid position {dpos:.2e} m",
        if scene.three_d { "3D" } else { "2D" }
    );
    // The same f32 sums, rounded (and fused) differently by the device: the boundary densities
    // agree to 1e-5 relative, 0.01 kg/m³ (a few f32 rounding steps of ρ, 6e-5 kg/m³ each, times
    // the up to 1e3 condition of a system near the surface; an eighth of the hydrostatic step
    // over one dp, 0.083 kg/m³), positions to 1e-3 dp. Without the device's correction the walls
    // would sit at ρ0, 2.5 kg/m³ below the bed's hydrostatic density.
    assert!(drho_b < 0.01, "boundary density gap {drho_b}");
    assert!(dpos < 1e-3 * dp, "fluid position gap {dpos}");
}

/// The tank of mDBC2 walls (coefh 1.2, no wall viscosity, laminar ν, Symplectic) with its
/// fluid thrown at the bed: the bottom three rows move down at `speed` m/s when the run starts.
fn slammed_tank(no_penetration: bool, speed: f32, time_max: f64) -> Scene {
    slammed_tank_with(no_penetration, speed, time_max, 2)
}

/// [`slammed_tank`] with DualSPHysics's StepAlgorithm `step_algorithm` (1 Verlet, 2 Symplectic).
fn slammed_tank_with(no_penetration: bool, speed: f32, time_max: f64, step_algorithm: u8) -> Scene {
    let physics = Physics {
        step_algorithm,
        boundary: 2,
        slip_mode: 3,
        no_penetration,
        visco_bound_factor: 0.0,
        visco_treatment: 3,
        visco: 1e-6,
        density_dt: 1,
        coefh: 1.2,
        ..Physics::default()
    };
    let xml = still_tank(DEPTH, LENGTH, DP, None, &physics, time_max, time_max);
    let mut scene = Scene::from_xml(&xml, "tank.xml").expect("tank scene");
    for i in 0..scene.particles.len() {
        if scene.particles.kind[i].is_fluid() && scene.particles.pos[i].z < 3.5 * DP {
            scene.particles.vel[i].z = -speed;
        }
    }
    scene
}

/// The lowest fluid particle's height over a run of `scene` to `t`.
fn lowest_fluid(scene: &Scene, t: f64) -> f64 {
    let mut sim = Simulation::new(scene).expect("simulation");
    let mut lowest = f64::INFINITY;
    while sim.time() < t {
        sim.step().expect("step");
        let p = sim.particles();
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                lowest = lowest.min(p.pos[i].z);
            }
        }
    }
    lowest
}

/// `NoPenetration` holds fluid thrown at a wall off it. The tank's three bottom rows hit the bed
/// at 2 m/s (1.2 sqrt(g d), a slam). The resting bottom row sits dp above the first wall
/// layer; the correction starts at 3/4 of that and reflects the approach from 1/4, so with it the
/// lowest fluid particle stays above 0.6 dp (0.69 dp measured). Without it the slam drives the
/// row to 0.32 dp (measured): below 0.45 dp, so the test tells the two apart. At 0.5 m/s the row
/// never comes within 3/4 dp and the two runs are the same. Verlet's step applies the correction
/// too and is held to the same bound.
#[test]
fn no_penetration_keeps_a_slam_off_the_bed() {
    let off = lowest_fluid(&slammed_tank(false, 2.0, 0.1), 0.1);
    let on = lowest_fluid(&slammed_tank(true, 2.0, 0.1), 0.1);
    eprintln!("slam at 2 m/s: lowest fluid z {off:.5} m without NoPenetration, {on:.5} m with");
    assert!(
        on > 0.6 * DP,
        "with NoPenetration the fluid came to {on} m of the wall layer"
    );
    assert!(
        off < 0.45 * DP,
        "without it the fluid stayed at {off} m: the slam tests nothing"
    );
    let verlet = lowest_fluid(&slammed_tank_with(true, 2.0, 0.1, 1), 0.1);
    eprintln!("the same with Verlet: {verlet:.5} m");
    assert!(
        verlet > 0.6 * DP,
        "Verlet with NoPenetration: the fluid came to {verlet} m"
    );
}

/// The GPU backend's no-penetration correction moves the slammed fluid as the CPU's does, in
/// Symplectic's corrector and in Verlet's step.
#[test]
fn gpu_no_penetration_matches_the_cpu() {
    gpu_matches_cpu(&slammed_tank(true, 2.0, 0.02), 0.02, DP);
    gpu_matches_cpu(&slammed_tank_with(true, 2.0, 0.02, 1), 0.02, DP);
}

/// Stokes's first problem: a layer of fluid sliding at U over a bed, without gravity, viscous
/// (laminar ν), its top and ends free. In the fluid's frame the bed starts moving at −U, and the
/// fluid's velocity is u(z) = U erf(ζ / (2 sqrt(ν t))), ζ the distance from the bed's surface
/// (dp/2 below the first fluid row; the layer is 5 boundary layers deep, so its free top does not
/// change this by 1e-5). 2D, dp 5 mm, ν = 2e-3 m²/s, U = 0.05 m/s, to t = 0.2 s: 2 sqrt(ν t) =
/// 40 mm, 8 dp, against h = 7.1 mm.
fn stokes_layer(slip_mode: u8, visco_bound_factor: f64) -> Scene {
    let dp = 0.005;
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" />
            <rhop0 value="1000" />
            <hswl value="0.1" auto="false" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="20" />
            <speedsound value="2" auto="false" />
            <coefh value="1" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="{dp}">
                <pointmin x="-0.1" y="0" z="-0.03" />
                <pointmax x="0.7" y="0" z="0.2" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.0525" y="-1" z="-0.0175" />
                        <size x="0.705" y="2" z="0.015" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.0025" y="-1" z="-0.0025" />
                        <size x="0.605" y="2" z="0.2" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <parameters>
            <parameter key="Boundary" value="2" />
            <parameter key="SlipMode" value="{slip_mode}" />
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="3" />
            <parameter key="Visco" value="{STOKES_NU}" />
            <parameter key="ViscoBoundFactor" value="{visco_bound_factor}" />
            <parameter key="DensityDT" value="0" />
            <parameter key="TimeMax" value="{STOKES_T}" />
            <parameter key="TimeOut" value="{STOKES_T}" />
        </parameters>
    </execution>
</case>
"#
    );
    let mut scene = Scene::from_xml(&xml, "stokes.xml").expect("Stokes scene");
    for i in 0..scene.particles.len() {
        if scene.particles.kind[i].is_fluid() {
            scene.particles.vel[i].x = STOKES_U as f32;
        }
    }
    scene
}

const STOKES_NU: f64 = 2e-3;
const STOKES_T: f64 = 0.2;
const STOKES_U: f64 = 0.05;

/// The largest |u − u_exact| / U over the fluid of `scene` in the middle of the layer (0.2 to
/// 0.4 m; the ends are free and spread) and within 3 boundary layers of the bed, after
/// `STOKES_T` on the CPU.
fn stokes_error(scene: &Scene) -> f64 {
    let mut sim = Simulation::new(scene).expect("simulation");
    Backend::advance(&mut sim, STOKES_T).expect("run");
    let delta = 2.0 * (STOKES_NU * sim.time()).sqrt();
    let p = sim.particles();
    let wall = -0.0025;
    let mut worst = 0f64;
    let mut n = 0;
    for i in 0..p.len() {
        let x = p.pos[i];
        if !p.kind[i].is_fluid() || !(0.2..0.4).contains(&x.x) || x.z - wall > 3.0 * delta {
            continue;
        }
        let exact = STOKES_U * libm::erf((x.z - wall) / delta);
        worst = worst.max((p.vel[i].x as f64 - exact).abs() / STOKES_U);
        n += 1;
    }
    assert!(n > 400, "{n} particles compared");
    worst
}

/// mDBC2's no-slip wall (`SlipMode` 2: the wall lends the viscous term the tangential part of
/// 2 v_w − v_ghost) grows Stokes's boundary layer: the worst velocity error near the bed is
/// within (h/δ)² = 3.1 % of U, δ = 2 sqrt(ν t) = 40 mm and h = 7.1 mm, the order of the kernel's
/// smoothing error of a second derivative on a profile of scale δ (2.0 % measured). A wall that lends its own velocity (`SlipMode` 1, 8.2 %) misses the bound, and
/// free slip (3, 93 %: the layer slides on) or no wall viscosity misses it by far.
#[test]
fn no_slip_walls_grow_stokes_boundary_layer() {
    let bound = (7.07e-3f64 / 0.04).powi(2);
    let no_slip = stokes_error(&stokes_layer(2, 1.0));
    let vel0 = stokes_error(&stokes_layer(1, 1.0));
    let free = stokes_error(&stokes_layer(3, 1.0));
    eprintln!(
        "Stokes layer, worst |u - u_exact| / U: SlipMode 2 {no_slip:.4}, 1 {vel0:.4}, 3 {free:.4} (bound {bound:.4})"
    );
    assert!(no_slip < bound, "no-slip wall: {no_slip}");
    assert!(vel0 > bound, "the test tells a wall at its own velocity apart ({vel0})");
    assert!(free > 0.5, "free slip lets the layer slide ({free})");
}

/// The GPU backend's no-slip mDBC2 wall gives the CPU's Stokes layer.
#[test]
fn gpu_no_slip_matches_the_cpu() {
    gpu_matches_cpu(&stokes_layer(2, 1.0), 0.05, 0.005);
}
