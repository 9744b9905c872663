//! Periodic boundaries as DualSPHysics's parameters define them (`XPeriodicIncY` … `YZPeriodic`):
//! how they are read, a uniform flow through a box periodic along both axes and a still layer
//! periodic in x (CPU), and the GPU
//! against the CPU on a periodic channel and a 3D tank periodic in y. The channel's physics is
//! the `poiseuille` validation (`tests/validation.rs`).

use surfzone_engine::{Backend, Scene, Simulation};
use surfzone_validation::poiseuille::channel_xml;

fn scene(xml: &str) -> Scene {
    Scene::from_xml(xml, "periodic.xml").unwrap_or_else(|e| panic!("{e}"))
}

fn err(xml: &str) -> String {
    Scene::from_xml(xml, "periodic.xml").expect_err("refused").to_string()
}

fn channel() -> String {
    channel_xml(0.005, 0.05, 2, "")
}

fn with_keys(keys: &str) -> String {
    channel().replace(r#"<parameter key="XPeriodicIncZ" value="0" />"#, keys)
}

#[test]
fn the_keys_switch_axes_on_as_dualsphysics_reads_them() {
    let s = scene(&channel());
    assert_eq!(s.periodic, [true, false, false]);
    let g = s.grid();
    assert_eq!(g.periodic, [true, false, false]);
    // The period is the particles' extent plus dp (DualSPHysics's MapRealPos), whole cells.
    let (lo, hi) = s
        .particles
        .pos
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.x), b.max(p.x)));
    assert!((s.domain_min.x - (lo - 0.0025)).abs() < 1e-12 && (s.domain_max.x - (hi + 0.0025)).abs() < 1e-12);
    assert!((g.period(0) - 0.1).abs() < 1e-12 && g.cell >= 2.0 * s.h, "{g:?}");
    // `surfzone check` names the axis and its period.
    let report = surfzone_service::check::check(&s);
    assert!(
        report.modules.iter().any(|m| m == "periodic: x (period 0.100000 m)"),
        "{:?}",
        report.modules
    );
    // XZPeriodic by its presence, whatever its value (JSph::LoadCaseConfig; the uniform box
    // below runs with it): here x 0.1 m and z 0.13 m share no cell of 2h to 3h.
    let e = err(&with_keys(r#"<parameter key="XZPeriodic" value="0" />"#));
    assert!(
        e.contains("x 0.100000 m and z 0.130000 m") && e.contains("share a cell"),
        "{e}"
    );
    // Switched-off keys do not count.
    let off = scene(&with_keys(
        r#"<parameter key="XPeriodicIncZ" value="0" active="false" />"#,
    ));
    assert_eq!(off.periodic, [false; 3]);
    let hashed = scene(&with_keys(r##"<parameter key="#XPeriodicIncZ" value="0" />"##));
    assert_eq!(hashed.periodic, [false; 3]);
}

#[test]
fn what_is_not_built_yet_or_cannot_be_is_refused_by_name() {
    let e = err(&with_keys(r#"<parameter key="XPeriodicIncZ" value="0.3" />"#));
    assert!(
        e.contains("XPeriodicIncZ=0.3") && e.contains("does not implement yet"),
        "{e}"
    );
    let e = err(&with_keys(r#"<parameter key="YPeriodicIncX" value="0" />"#));
    assert!(e.contains("need a 3D case"), "{e}");
    // A channel 0.02 m long: shorter than three kernel supports.
    let short = channel()
        .replace(r#"<size x="0.095""#, r#"<size x="0.015""#)
        .replace(r#"<pointmax x="0.1""#, r#"<pointmax x="0.02""#);
    assert!(short.contains(r#"<size x="0.015""#), "the channel's boxes changed");
    let e = err(&short);
    assert!(e.contains("at least 3") && e.contains("x 0.02"), "{e}");
}

/// A 2D box of fluid alone, periodic along x and z, pushed along x by a body force: a flow with
/// no gradient anywhere, so every particle must keep ρ0 and gain g t, wherever it stands
/// against the ends, while all of them cross the x ends (an image missed or doubled would make
/// the particles next to an end denser or lighter than the rest).
fn uniform_box() -> String {
    let dp = 0.01;
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<case>
  <casedef>
    <constantsdef>
      <lattice bound="1" fluid="1" />
      <gravity x="2" y="0" z="0" />
      <rhop0 value="1000" />
      <hswl value="0.1" auto="false" />
      <gamma value="7" />
      <speedsystem value="1" auto="false" />
      <coefsound value="10" />
      <speedsound value="0" auto="true" />
      <coefh value="1.2" />
      <cflnumber value="0.2" />
    </constantsdef>
    <mkconfig boundcount="240" fluidcount="9" />
    <geometry>
      <definition dp="{dp}">
        <pointmin x="0" y="0" z="0" />
        <pointmax x="0.2" y="0" z="0.2" />
      </definition>
      <commands>
        <mainlist>
          <setdrawmode mode="full" />
          <setmkfluid mk="0" />
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="0" y="0" z="0" />
            <size x="0.15" y="0" z="0.11" />
          </drawbox>
        </mainlist>
      </commands>
    </geometry>
  </casedef>
  <execution>
    <parameters>
      <parameter key="StepAlgorithm" value="2" />
      <parameter key="Kernel" value="2" />
      <parameter key="ViscoTreatment" value="1" />
      <parameter key="Visco" value="0.01" />
      <parameter key="DensityDT" value="1" />
      <parameter key="DensityDTvalue" value="0.1" />
      <parameter key="XZPeriodic" value="1" />
      <parameter key="TimeMax" value="0.2" />
      <parameter key="TimeOut" value="0.2" />
    </parameters>
  </execution>
</case>
"#
    )
}

#[test]
fn a_uniform_flow_crosses_the_ends_unchanged() {
    let s = scene(&uniform_box());
    assert_eq!(s.periodic, [true, false, true]);
    assert_eq!(s.n_boundary(), 0);
    let mut sim = Simulation::new(&s).expect("sim");
    while Backend::time(&sim) < 0.2 {
        sim.step().expect("step");
    }
    let t = Backend::time(&sim);
    let p = sim.particles();
    assert_eq!(p.len(), s.particles.len(), "no particle lost");
    let g = s.grid();
    let mut crossed = 0;
    for i in 0..p.len() {
        let u = p.vel[i].x as f64;
        // f32 velocities summed over some 100 steps: 1e-4 of g t is round-off's share.
        assert!(
            (u - 2.0 * t).abs() < 1e-4 * 2.0 * t,
            "particle {i}: u {u} against g t {}",
            2.0 * t
        );
        assert!(p.vel[i].z.abs() < 1e-5, "particle {i}: w {}", p.vel[i].z);
        assert!((p.rho[i] - 1000.0).abs() < 1e-3, "particle {i}: rho {}", p.rho[i]);
        let x = p.pos[i];
        assert!(
            x.x >= g.origin.x && x.x < g.origin.x + g.period(0),
            "wrapped into the grid: {x}"
        );
        // Where the particle started, by id: moved by ½ g t² along x, modulo the period.
        let x0 = s.particles.pos[p.idp[i] as usize];
        let moved = x0.x + t * t - x.x;
        let periods = (moved / g.period(0)).round();
        assert!(
            (moved - periods * g.period(0)).abs() < 1e-5,
            "particle {i} at {x} from {x0}"
        );
        crossed += (periods != 0.0) as usize;
        assert!((x.z - x0.z).abs() < 1e-6);
    }
    assert!(crossed > 20, "{crossed} particles crossed the x end");
}

/// A still layer of water over a DBC bed, periodic in x with no side walls: the periodic still
/// tank. d = 0.2 m, 20 layers, 0.4 m long, run for 20 sqrt(d/g).
fn still_layer() -> String {
    let dp = 0.01;
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<case>
  <casedef>
    <constantsdef>
      <lattice bound="1" fluid="1" />
      <gravity x="0" y="0" z="-9.81" />
      <rhop0 value="1000" />
      <hswl value="0.2" auto="false" />
      <gamma value="7" />
      <speedsystem value="0" auto="true" />
      <coefsound value="10" />
      <speedsound value="0" auto="true" />
      <coefh value="1.0" />
      <cflnumber value="0.2" />
    </constantsdef>
    <mkconfig boundcount="240" fluidcount="9" />
    <geometry>
      <definition dp="{dp}">
        <pointmin x="0" y="0" z="-0.05" />
        <pointmax x="0.5" y="0" z="0.4" />
      </definition>
      <commands>
        <mainlist>
          <setdrawmode mode="full" />
          <setmkbound mk="0" />
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="0" y="0" z="-0.02" />
            <size x="0.395" y="0" z="0.02" />
          </drawbox>
          <setmkfluid mk="0" />
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="0" y="0" z="0.01" />
            <size x="0.395" y="0" z="0.19" />
          </drawbox>
        </mainlist>
      </commands>
    </geometry>
  </casedef>
  <execution>
    <parameters>
      <parameter key="StepAlgorithm" value="2" />
      <parameter key="Kernel" value="2" />
      <parameter key="ViscoTreatment" value="1" />
      <parameter key="Visco" value="0.01" />
      <parameter key="ViscoBoundFactor" value="1" />
      <parameter key="DensityDT" value="1" />
      <parameter key="DensityDTvalue" value="0.1" />
      <parameter key="XPeriodicIncZ" value="0" />
      <parameter key="TimeMax" value="2.86" />
      <parameter key="TimeOut" value="2.86" />
      <simulationdomain>
        <posmin x="default" y="default" z="default" />
        <posmax x="default" y="default" z="default + 50%" />
      </simulationdomain>
    </parameters>
  </execution>
</case>
"#
    )
}

/// The periodic still tank: a layer with no side walls keeps every particle, and the columns
/// next to the ends settle as the middle's: the mean bed pressure of the 4 columns at each end
/// within 1 % of rho0 g d of the middle third's. An image missed or doubled across an end
/// changes a particle's density by a neighbour's share, several per cent, which at c0 = 10
/// sqrt(g d) is a pressure error of the order of rho0 g d itself. The layer as a whole is still
/// settling at 20 sqrt(d/g) (its bed pressure and largest speed are printed, not held: they are
/// the lattice start's and DBC's, `hydrostatic2d`'s subject, not the ends').
#[test]
fn a_still_layer_periodic_in_x_settles_alike_at_its_ends() {
    let s = scene(&still_layer());
    assert_eq!(s.periodic, [true, false, false]);
    let (d, g, dp) = (0.2_f64, 9.81_f64, 0.01_f64);
    let mut sim = Simulation::new(&s).expect("sim");
    while Backend::time(&sim) < s.params.time_max {
        sim.step().expect("step");
    }
    let eos = sim.consts.eos;
    let p = sim.particles();
    assert_eq!(p.len(), s.particles.len(), "no particle lost");
    let grid = s.grid();
    let (x0, period) = (grid.origin.x, grid.period(0));
    // Fluid within 3 dp of the bed's surface (dp/2 above its top row at z = 0): its pressure
    // against rho0 g (surface − z), the surface dp/2 above the top row.
    let surface = d + 0.5 * dp;
    let (mut vmax, mut all, mut ends, mut middle) = (0f64, (0.0, 0.0, 0), (0.0, 0usize), (0.0, 0usize));
    for i in 0..p.len() {
        if !p.kind[i].is_fluid() {
            continue;
        }
        vmax = vmax.max(p.vel[i].length() as f64);
        let x = p.pos[i];
        if x.z > 3.0 * dp {
            continue;
        }
        let pr = eos.pressure(p.rho[i]) as f64;
        all.0 += pr;
        all.1 += 1000.0 * g * (surface - x.z);
        all.2 += 1;
        let xi = (x.x - x0).rem_euclid(period);
        if xi < 4.0 * dp || xi > period - 4.0 * dp {
            ends.0 += pr;
            ends.1 += 1;
        } else if xi > period / 3.0 && xi < 2.0 * period / 3.0 {
            middle.0 += pr;
            middle.1 += 1;
        }
    }
    let bed = (all.0 - all.1) / all.1;
    let vref = (g * d).sqrt();
    let rho_gd = 1000.0 * g * d;
    let (pe, pm) = (ends.0 / ends.1 as f64, middle.0 / middle.1 as f64);
    eprintln!(
        "periodic still layer: bed pressure {:+.2} %, max speed {:.2e} sqrt(g d), ends against middle {:+.3} % of rho0 g d ({} and {} particles)",
        100.0 * bed,
        vmax / vref,
        100.0 * (pe - pm) / rho_gd,
        ends.1,
        middle.1
    );
    assert!(
        ((pe - pm) / rho_gd).abs() < 0.01,
        "the ends' bed pressure {pe:.1} Pa against the middle's {pm:.1} Pa"
    );
}

// ---- the GPU against the CPU ----

fn one_step_parity(s: &Scene, label: &str, steps: usize, tol: f64) {
    let Some(mut g) = surfzone_tests::gpu_or_skip(s) else {
        return;
    };
    let mut c = Simulation::new(s).expect("cpu");
    for _ in 0..steps {
        c.step().expect("cpu step");
        g.advance(0.0).expect("gpu step");
    }
    let pc = c.particles().clone();
    let pg = g.particles().expect("download").clone();
    assert_eq!(pc.len(), pg.len(), "{label}: particles");
    let by_id: std::collections::HashMap<u32, usize> = pg.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let grid = s.grid();
    let (mut dx, mut dv, mut vmax, mut drho): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..pc.len() {
        let j = by_id[&pc.idp[i]];
        let mut d = pc.pos[i] - pg.pos[j];
        for a in 0..3 {
            if grid.periodic[a] {
                d[a] -= grid.period(a) * (d[a] / grid.period(a)).round();
            }
        }
        dx = dx.max(d.abs().max_element());
        dv = dv.max((pc.vel[i] - pg.vel[j]).abs().max_element() as f64);
        vmax = vmax.max(pc.vel[i].abs().max_element() as f64);
        drho = drho.max((pc.rho[i] - pg.rho[j]).abs() as f64);
    }
    // Positions against the grid's size, velocities against their largest, ρ against ρ0: the
    // two backends' f32 sums in another order (gpu_parity's bound).
    let size = (s.domain_max - s.domain_min).max_element();
    assert!(dx / size <= tol, "{label}: positions differ by {dx:.3e}");
    assert!(
        dv / vmax.max(1e-12) <= tol,
        "{label}: velocities differ by {dv:.3e} of {vmax:.3e}"
    );
    assert!(drho / 1000.0 <= tol, "{label}: densities differ by {drho:.3e}");
}

#[test]
fn gpu_matches_cpu_on_a_periodic_channel() {
    let s = scene(&channel_xml(0.005, 1.0, 2, ""));
    one_step_parity(&s, "2D periodic channel, mDBC, 3 steps", 3, 1e-4);
    // Long enough for the fluid next to the ends to take its images' velocity through them.
    one_step_parity(&s, "2D periodic channel, mDBC, 200 steps", 200, 1e-3);
    one_step_parity(&scene(&uniform_box()), "2D box periodic in x and z, 60 steps", 60, 1e-4);
}

/// A 3D tank periodic in y (the distributed wave tanks' set-up): walls at the x ends and the
/// bed, none across y.
#[test]
fn gpu_matches_cpu_on_a_tank_periodic_in_y() {
    let dp = 0.02;
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<case>
  <casedef>
    <constantsdef>
      <lattice bound="1" fluid="1" />
      <gravity x="0" y="0" z="-9.81" />
      <rhop0 value="1000" />
      <hswl value="0.1" auto="false" />
      <gamma value="7" />
      <speedsystem value="0" auto="true" />
      <coefsound value="20" />
      <speedsound value="0" auto="true" />
      <coefh value="1.2" />
      <cflnumber value="0.2" />
    </constantsdef>
    <mkconfig boundcount="240" fluidcount="9" />
    <geometry>
      <definition dp="{dp}">
        <pointmin x="-0.1" y="0" z="-0.1" />
        <pointmax x="0.5" y="0.4" z="0.3" />
      </definition>
      <commands>
        <mainlist>
          <setmkbound mk="0" />
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="-0.04" y="0" z="-0.04" />
            <size x="0.48" y="0.3" z="0.04" />
          </drawbox>
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="-0.04" y="0" z="0" />
            <size x="0.04" y="0.3" z="0.2" />
          </drawbox>
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="0.4" y="0" z="0" />
            <size x="0.04" y="0.3" z="0.2" />
          </drawbox>
          <setmkfluid mk="0" />
          <drawbox>
            <boxfill>solid</boxfill>
            <point x="0.02" y="0" z="0.02" />
            <size x="0.2" y="0.3" z="0.1" />
          </drawbox>
        </mainlist>
      </commands>
    </geometry>
  </casedef>
  <execution>
    <parameters>
      <parameter key="StepAlgorithm" value="2" />
      <parameter key="Kernel" value="2" />
      <parameter key="ViscoTreatment" value="1" />
      <parameter key="Visco" value="0.01" />
      <parameter key="ViscoBoundFactor" value="0" />
      <parameter key="DensityDT" value="1" />
      <parameter key="DensityDTvalue" value="0.1" />
      <parameter key="YPeriodicIncZ" value="0.0" />
      <parameter key="TimeMax" value="0.1" />
      <parameter key="TimeOut" value="0.1" />
    </parameters>
  </execution>
</case>
"#
    );
    let s = scene(&xml);
    assert_eq!(s.periodic, [false, true, false]);
    one_step_parity(&s, "3D dam break periodic in y, 3 steps", 3, 1e-4);
}
