//! The wgpu backend against the CPU backend (the reference): one step field by field, a dam
//! break up to T = t·sqrt(2g/a) = 3, and GPU determinism. Without an adapter these tests skip
//! with a printed reason, except where SURFZONE_REQUIRE_GPU is set (CI), where that fails.
//!
//! Tolerances (issue 3): after one step max|Δ|/max|field_cpu| ≤ 1e-4 — the two backends do
//! the same f32 arithmetic in a different summation order, whose rounding is ~1e-7 relative per
//! sum; over the dam break to T = 3 the front within 1 % of a and the gauge series within 2 %
//! (see the dam-break test for how instants of chaotic gauges are judged).

use std::collections::HashMap;
use surfzone_engine::gauges::GaugeValue;
use surfzone_engine::particles::Particles;
use surfzone_engine::{Backend, Scene, Simulation};
use surfzone_gpu::GpuSimulation;
use surfzone_service::scenes::{Physics, dam_break};

fn gpu(scene: &Scene) -> Option<GpuSimulation> {
    surfzone_tests::gpu_or_skip(scene)
}

fn by_id(p: &Particles) -> HashMap<u32, usize> {
    p.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect()
}

/// max|a − b| / max|a| over a field given as per-particle vectors.
fn rel(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let mut d: f64 = 0.0;
    let mut m: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        for k in 0..3 {
            d = d.max((x[k] - y[k]).abs());
            m = m.max(x[k].abs());
        }
    }
    if m > 0.0 { d / m } else { d }
}

/// (position, velocity, ρ − ρ0) of `p` in the order of `ids` (the issue's fields; positions
/// relative to the domain's corner).
fn fields(p: &Particles, corner: glam::DVec3, ids: &[u32], rho0: f64) -> [Vec<[f64; 3]>; 3] {
    let m = by_id(p);
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for id in ids {
        let i = m[id];
        out[0].push((p.pos[i] - corner).to_array());
        out[1].push(p.vel[i].as_dvec3().to_array());
        out[2].push([p.rho[i] as f64 - rho0, 0.0, 0.0]);
    }
    out
}

fn scene(step_algorithm: u8, density_dt: u8, three_d: bool, edit: &[(&str, &str)]) -> Scene {
    let physics = Physics {
        step_algorithm,
        density_dt,
        ..Default::default()
    };
    let width = three_d.then_some(0.1);
    let dp = if three_d { 0.02 } else { 0.01 };
    let mut xml = dam_break(0.2, 0.8, dp, width, &physics, 1.0, 1.0, "");
    for (from, to) in edit {
        assert!(xml.contains(from), "the generated scene has {from}");
        xml = xml.replace(from, to);
    }
    Scene::from_xml(&xml, "dam.xml").expect("scene")
}

fn one_step(scene: &Scene, label: &str) {
    let Some(mut g) = gpu(scene) else { return };
    let mut c = Simulation::new(scene).expect("cpu");
    // Three steps: the first is DtIni's, the others use the rule's dt from device reductions.
    for _ in 0..3 {
        c.step().expect("cpu step");
        g.advance(0.0).expect("gpu step");
    }
    assert_eq!(c.steps(), g.steps());
    assert!(
        (Backend::time(&c) - g.time()).abs() <= 1e-6 * Backend::time(&c),
        "{label}: time {} vs {}",
        Backend::time(&c),
        g.time()
    );
    let pc = c.particles().clone();
    let pg = g.particles().expect("download").clone();
    let mut ids = pc.idp.clone();
    ids.sort();
    let mut gids = pg.idp.clone();
    gids.sort();
    assert_eq!(ids, gids, "{label}: particle ids");
    let rho0 = c.consts.rho0();
    let fc = fields(&pc, scene.domain_min, &ids, rho0);
    let fg = fields(&pg, scene.domain_min, &ids, rho0);
    for (k, name) in ["position", "velocity", "rho - rho0"].iter().enumerate() {
        let r = rel(&fc[k], &fg[k]);
        assert!(r <= 1e-4, "{label}: {name} differs by {r:.2e} of its largest value");
    }
}

#[test]
fn symplectic_wendland_artificial_molteni_match_cpu() {
    one_step(&scene(2, 1, false, &[]), "2D Symplectic Molteni");
}

#[test]
fn verlet_cubic_laminar_fourtakas_match_cpu() {
    let s = scene(
        1,
        2,
        false,
        &[
            ("key=\"Kernel\" value=\"2\"", "key=\"Kernel\" value=\"1\""),
            (
                "key=\"ViscoTreatment\" value=\"1\"",
                "key=\"ViscoTreatment\" value=\"3\"",
            ),
        ],
    );
    one_step(&s, "2D Verlet cubic laminar Fourtakas");
}

#[test]
fn three_d_fourtakas_full_matches_cpu() {
    one_step(&scene(2, 3, true, &[]), "3D Symplectic Fourtakas-full");
}

#[test]
fn two_gpu_runs_are_bit_identical() {
    let s = scene(2, 1, false, &[]);
    let run = || -> Option<Particles> {
        let mut g = gpu(&s)?;
        g.advance(0.02).expect("gpu run");
        Some(g.particles().expect("download").clone())
    };
    let (Some(a), Some(b)) = (run(), run()) else { return };
    assert_eq!(a, b);
}

/// Runs that share one device (`GpuSimulation::with_device`, as a server's sessions would) give
/// the bits a run on its own device gives, one after the other and side by side.
#[test]
fn runs_sharing_a_device_match_a_run_on_its_own() {
    let s = scene(2, 1, false, &[]);
    let Some(mut own) = gpu(&s) else { return };
    own.advance(0.02).expect("gpu run");
    let alone = own.particles().expect("download").clone();
    let dev = surfzone_gpu::context::open(None, 1 << 20, 1).expect("an adapter, as the run above had");
    let mut a = GpuSimulation::with_device(&s, &dev.device, &dev.queue, None).expect("shared device");
    let mut b = GpuSimulation::with_device(&s, &dev.device, &dev.queue, None).expect("shared device");
    a.advance(0.01).expect("run a");
    b.advance(0.02).expect("run b");
    a.advance(0.02).expect("run a");
    assert_eq!(a.particles().expect("download"), &alone);
    assert_eq!(b.particles().expect("download"), &alone);
}

/// Particle shifting on the device (Shifting 3, ShiftTFS 1.5, then Shifting 1) against the
/// CPU's, over 0.05 s of the dam break (about 170 steps): the backends' positions agree to
/// 1e-4 of the largest (one step's tolerance, as the rounding of the two summation orders grows
/// little over so short a run), while shifting itself moves the CPU's particles by far more
/// than that (at least 10 times the backends' difference; the unshifted run stops at the first
/// step past 0.05 s, and one step's motion is about 1e-4 of the largest position, against the
/// 2e-3 shifting makes; the backends differ by 2e-7), so a device shift that was missing,
/// reversed or misweighted would fail.
#[test]
fn shifting_matches_cpu() {
    let at = "<parameter key=\"CoefDtMin\" value=\"0.05\" />";
    let plain = scene(2, 1, false, &[]);
    let Some(_) = gpu(&plain) else { return };
    let mut c0 = Simulation::new(&plain).expect("cpu");
    while Backend::time(&c0) < 0.05 {
        c0.step().expect("cpu step");
    }
    let p0 = c0.particles().clone();
    for mode in [3, 1] {
        let with = format!(
            "<parameter key=\"Shifting\" value=\"{mode}\" />\n<parameter key=\"ShiftTFS\" value=\"1.5\" />\n{at}"
        );
        let s = scene(2, 1, false, &[(at, &with)]);
        let mut g = gpu(&s).expect("gpu");
        g.advance(0.05).expect("gpu run");
        // The same number of steps on the CPU (the two clocks may round either side of 0.05 s).
        let mut c = Simulation::new(&s).expect("cpu");
        while c.steps() < g.steps() {
            c.step().expect("cpu step");
        }
        let pc = c.particles().clone();
        let pg = g.particles().expect("download").clone();
        let mut ids = pc.idp.clone();
        ids.sort();
        let rho0 = c.consts.rho0();
        let pos = |p: &Particles| fields(p, s.domain_min, &ids, rho0)[0].clone();
        let backends = rel(&pos(&pc), &pos(&pg));
        let shifted = rel(&pos(&pc), &pos(&p0));
        eprintln!("Shifting {mode}: CPU vs GPU {backends:.2e}, shifted vs not {shifted:.2e}");
        assert!(backends <= 1e-4, "Shifting {mode}: positions differ by {backends:.2e}");
        assert!(
            shifted >= 10.0 * backends,
            "Shifting {mode}: shifting moved {shifted:.2e}, the backends differ by {backends:.2e}"
        );
    }
}

fn numbers(v: &GaugeValue) -> Vec<f64> {
    match v {
        GaugeValue::Swl(p) | GaugeValue::Velocity(p) | GaugeValue::Force(p) => p.to_array().to_vec(),
        GaugeValue::MaxZ(z) => vec![*z],
    }
}

/// Largest x of the fluid within `band` of the bed.
fn front(p: &Particles, band: f64, x0: f64) -> f64 {
    (0..p.len())
        .filter(|&i| p.kind[i].is_fluid() && p.pos[i].z - x0 < band)
        .map(|i| p.pos[i].x)
        .fold(f64::MIN, f64::max)
}

/// Gauges of the a = 0.2 m dam break: a point velocity in the surge's path, a vertical SWL line
/// the surge passes, the force on the walls, and the column's top (MaxZ).
const DAM_GAUGES: &str = r#"<velocity name="Toe">
                    <point x="0.25" y="0" z="0.02" />
                </velocity>
                <swl name="Front">
                    <pointdp coefdp="0.5" />
                    <point0 x="0.35" y="0" z="0.0" />
                    <point2 x="0.35" y="0" z="0.3" />
                </swl>
                <force name="walls">
                    <target mkbound="0" />
                </force>
                <maxz name="Column">
                    <point0 x="0.1" y="0" z="0.0" />
                    <height value="0.5" />
                    <distlimit coefdp="1.5" />
                </maxz>"#;

/// Largest |Δ| and RMS of Δ between two runs' gauge series, per gauge, and the largest value
/// of the first run's.
#[derive(Debug, Clone, Default)]
struct SeriesGap {
    max_dev: f64,
    sum_sq: f64,
    samples: usize,
    max_value: f64,
}

impl SeriesGap {
    fn add(&mut self, a: &GaugeValue, b: &GaugeValue) {
        for (u, v) in numbers(a).into_iter().zip(numbers(b)) {
            self.max_dev = self.max_dev.max((u - v).abs());
            self.sum_sq += (u - v) * (u - v);
            self.max_value = self.max_value.max(u.abs());
        }
        self.samples += 1;
    }

    /// Largest difference over the largest value.
    fn max_rel(&self) -> f64 {
        self.max_dev / self.max_value
    }

    /// RMS difference over the largest value.
    fn rms_rel(&self) -> f64 {
        (self.sum_sq / self.samples as f64).sqrt() / self.max_value
    }
}

/// The dam break of a = 0.2 m to T = 3 on the GPU, on the CPU, and on the CPU again from
/// positions nudged by ±1e-6 dp (a few f32 ulps of the cell offsets): the third run measures how
/// far round-off alone moves this flow.
///
/// Asserted (issue 3): the front (the farthest fluid within 2 dp of the bed's first fluid layer;
/// since the diffusion is left out next to DBC walls the surge rides above a band of 0.6 dp,
/// `docs/validation/wave_decay.md`) within 1 % of a at every 0.1 in T; every gauge series
/// (SWL, point velocity at the surge's path, force on the walls) within 2 % of its largest value
/// in RMS over the series; and at every sample within 2 % of the largest value, or within twice
/// the round-off floor where that is larger (the GPU run is one more sample of that spread, and
/// may sit on the far side of the CPU run from the nudged one). It is for the point-velocity and
/// force gauges: a round-off nudge of the CPU run alone moves their single instants by more than
/// 2 % (measured here 4.6 % and 2.8 %, against 2.5 % and 2.5 % between CPU and GPU; after the
/// diffusion change 3.0 % against 4.5 % at the point velocity), so no f32 code in another summation
/// order could meet 2 % there; the SWL gauge is held to 2 %.
#[test]
fn dam_break_front_and_gauges_follow_the_cpu_to_t3() {
    let gauges = DAM_GAUGES;
    let (a, dp) = (0.2, 0.01);
    let physics = Physics::default();
    let xml = dam_break(a, 0.8, dp, None, &physics, 1.0, 1.0, gauges);
    let scene = Scene::from_xml(&xml, "dam.xml").expect("scene");
    let Some(mut g) = gpu(&scene) else { return };
    let mut c = Simulation::new(&scene).expect("cpu");
    let mut nudged_scene = scene.clone();
    for (i, p) in nudged_scene.particles.pos.iter_mut().enumerate() {
        if scene.particles.kind[i].is_fluid() {
            p.x += if i % 2 == 0 { 1e-6 } else { -1e-6 } * dp;
        }
    }
    let mut nudged = Simulation::new(&nudged_scene).expect("cpu, nudged");
    let zbed = scene
        .particles
        .pos
        .iter()
        .zip(&scene.particles.kind)
        .filter(|(_, k)| k.is_fluid())
        .map(|(p, _)| p.z)
        .fold(f64::MAX, f64::min);
    let t_of = |tt: f64| tt / (2.0 * 9.81 / a).sqrt();
    let mut worst_front = 0f64;
    let n_g = scene.gauges.len();
    let (mut gpu_gap, mut floor) = (vec![SeriesGap::default(); n_g], vec![SeriesGap::default(); n_g]);
    for k in 1..=30 {
        let t = t_of(0.1 * k as f64);
        c.advance(t).expect("cpu");
        g.advance(t).expect("gpu");
        nudged.advance(t).expect("cpu, nudged");
        let fc = front(c.particles(), 0.1 * a, zbed);
        let fg = front(g.particles().expect("download"), 0.1 * a, zbed);
        worst_front = worst_front.max((fc - fg).abs() / a);
        let vc = Backend::measure(&mut c, &scene.gauges).expect("cpu gauges");
        let vg = g.measure(&scene.gauges).expect("gpu gauges");
        let vn = Backend::measure(&mut nudged, &scene.gauges).expect("nudged gauges");
        for k in 0..n_g {
            gpu_gap[k].add(&vc[k], &vg[k]);
            floor[k].add(&vc[k], &vn[k]);
        }
    }
    assert!(
        worst_front <= 0.01,
        "front differs by {:.2} % of a",
        100.0 * worst_front
    );
    for k in 0..n_g {
        let name = &scene.gauges[k].name;
        let (gg, fl) = (&gpu_gap[k], &floor[k]);
        eprintln!(
            "gauge {name}: GPU vs CPU largest {:.2} %, RMS {:.2} %; round-off floor (CPU nudged) largest {:.2} %, RMS {:.2} %",
            100.0 * gg.max_rel(),
            100.0 * gg.rms_rel(),
            100.0 * fl.max_rel(),
            100.0 * fl.rms_rel()
        );
        assert!(
            gg.rms_rel() <= 0.02,
            "gauge {name}: RMS difference {:.2} % > 2 %",
            100.0 * gg.rms_rel()
        );
        // The GPU run is another sample of the same round-off spread: it may sit on the far
        // side of the CPU run from the nudged one, so twice the measured floor.
        let bound = (2.0 * fl.max_rel()).max(0.02);
        assert!(
            gg.max_rel() <= bound,
            "gauge {name}: largest difference {:.2} % of its largest value > {:.2} %",
            100.0 * gg.max_rel(),
            100.0 * bound
        );
    }
}

/// The sort kernels against their CPU twins (`surfzone_gpu::kernels::twins`) on a dam break
/// whose particles have moved since their last sort: every bin key as `bin_keys`' twin gives it
/// (except a particle within 1e-5 of a cell face, where the device's f32 division may round to
/// either side), the counts, the bin starts as the exclusive scan of the counts, and the sorted
/// order (by bin, then by id) exactly.
#[test]
fn sort_kernels_match_their_cpu_twins() {
    use surfzone_gpu::kernels::twins;
    let xml = dam_break(0.2, 0.8, 0.01, None, &Physics::default(), 1.0, 1.0, "");
    let scene = Scene::from_xml(&xml, "dam.xml").expect("scene");
    let Some(mut g) = gpu(&scene) else { return };
    g.advance(0.05).expect("gpu run");
    let probe = g.probe_sort().expect("sort probe");
    let grid = *g.grid();
    let n_bins = 2 * grid.n_cells() + 1;
    let side = grid.cell as f32;
    let mut checked = 0;
    for i in 0..probe.keys.len() {
        let o = probe.posc[i];
        // y is not an axis of a 2D grid (one cell deep).
        let near_face = (0..3).filter(|&a| grid.dims[a] > 1).any(|a| {
            let f = (o[a] / side).fract().abs();
            !(1e-5..=1.0 - 1e-5).contains(&f)
        });
        if !near_face {
            let twin = twins::bin_key(&grid, o, probe.cell[i], probe.ident[i][1]);
            assert_eq!(
                probe.keys[i], twin,
                "bin key of particle {i} (id {})",
                probe.ident[i][0]
            );
            checked += 1;
        }
    }
    // Wall particles of the lattice often sit on cell faces; most of the rest do not.
    assert!(
        checked > probe.keys.len() / 2,
        "only {checked} of {} keys checked",
        probe.keys.len()
    );
    assert_eq!(probe.counts, twins::bin_counts(&probe.keys, n_bins), "bin counts");
    assert_eq!(probe.begin, twins::exclusive_scan(&probe.counts), "bin starts");
    let ids: Vec<u32> = probe.ident.iter().map(|x| x[0]).collect();
    let want: Vec<u32> = twins::sorted_order(&probe.keys, &ids, (n_bins - 1) as u32)
        .into_iter()
        .map(|i| ids[i as usize])
        .collect();
    let got: Vec<u32> = probe.sorted_ident.iter().map(|x| x[0]).collect();
    assert_eq!(got, want, "sorted order");
    // The state is still a valid one: the run goes on.
    g.advance(0.06).expect("gpu run after the probe");
}

/// The dam break with a paddle (mk 1) standing against the water column and oscillating
/// (mvrectsinu, 2 Hz, 1 cm) into it.
fn paddle_scene(step_algorithm: u8) -> Scene {
    Scene::from_xml(&paddle_xml(step_algorithm), "paddle.xml").expect("scene")
}

fn paddle_xml(step_algorithm: u8) -> String {
    let paddle = r#"                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.23" y="-1" z="0.02" />
                        <size x="0.02" y="2" z="0.15" />
                    </drawbox>
                </mainlist>"#;
    let motion = r#"        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvrectsinu id="1" duration="10" anglesunits="radians">
                    <freq x="2" y="0" z="0" />
                    <ampl x="-0.01" y="0" z="0" />
                    <phase x="0" y="0" z="0" />
                </mvrectsinu>
            </objreal>
        </motion>
    </casedef>"#;
    let physics = Physics {
        step_algorithm,
        ..Default::default()
    };
    dam_break(0.2, 0.8, 0.01, None, &physics, 1.0, 1.0, "")
        .replace("                </mainlist>", paddle)
        .replace("    </casedef>", motion)
}

/// `DtAllParticles 1` on the device: the time step's |v|max is over every particle, the moving
/// paddle's included. The rule takes max(c0, 10 |v|max) (`TimeStepRule::dt`), so the paddle is
/// shaken at 120 Hz here, 7.5 m/s from t = 0, above c0/10 (5.6 m/s) while the fluid starts at
/// rest: the CPU's three steps with the flag end at another time than without it (checked
/// here to differ by more than 1e-5 relative), and the device's must end at the CPU's (1e-6,
/// `one_step`), so a device that ignored the flag would fail.
#[test]
fn dt_all_particles_matches_cpu() {
    let key = r#"<parameter key="RhopOutMin""#;
    let fast = paddle_xml(2).replace(r#"<freq x="2" y="0" z="0" />"#, r#"<freq x="120" y="0" z="0" />"#);
    assert!(fast.contains(key) && fast.contains(r#"<freq x="120""#));
    let xml = fast.replace(
        key,
        &format!("<parameter key=\"DtAllParticles\" value=\"1\" />\n            {key}"),
    );
    let scene = Scene::from_xml(&xml, "paddle_dtall.xml").expect("scene");
    let time_after_three = |s: &Scene| {
        let mut c = Simulation::new(s).expect("cpu");
        for _ in 0..3 {
            c.step().expect("cpu step");
        }
        Backend::time(&c)
    };
    let without = Scene::from_xml(&fast, "paddle_fast.xml").expect("scene");
    let (with, without) = (time_after_three(&scene), time_after_three(&without));
    println!("three steps end at {with} s with the flag, {without} s without");
    assert!(
        (with - without).abs() > 1e-5 * without,
        "the flag must change the time step here: {with} vs {without}"
    );
    one_step(&scene, "paddle, DtAllParticles");
}

/// Moving boundaries on the device, many steps per submission: after three steps every field
/// as in the other parity tests, and over 0.1 s (about 350 steps, in batches) the paddle's
/// particles where the CPU puts them, with the CPU's velocity to 1e-4 of its largest value.
/// Position bound: the CPU adds each step's increments in f64, the device adds two per step to
/// f32 offsets of up to 2h, each rounded by up to ε·2h/2 (ε = f32::EPSILON), so at most
/// 2·steps·ε·2h/2 apart (4.8e-6 m by 0.1 s; measured 2.6e-8 m); a motion off by half a step
/// (|v|·dt/2, about 1.4e-5 m here) would show.
#[test]
fn moving_paddle_matches_cpu_symplectic_and_verlet() {
    for algo in [2u8, 1] {
        let scene = paddle_scene(algo);
        let label = if algo == 2 { "Symplectic" } else { "Verlet" };
        one_step(&scene, &format!("paddle, {label}"));
        let Some(mut g) = gpu(&scene) else { return };
        let mut c = Simulation::new(&scene).expect("cpu");
        let mk = scene.mk_of_mkbound(1).expect("paddle mk");
        for t in [0.05, 0.1] {
            c.advance(t).expect("cpu");
            g.advance(t).expect("gpu");
            assert_eq!(c.steps(), g.steps(), "{label}: steps by t = {t}");
            let pc = c.particles().clone();
            let pg = g.particles().expect("download").clone();
            let ig = by_id(&pg);
            let (mut dx, mut dv, mut vmax) = (0f64, 0f64, 0f64);
            for i in (0..pc.len()).filter(|&i| pc.mk[i] == mk) {
                let j = ig[&pc.idp[i]];
                dx = dx.max((pc.pos[i] - pg.pos[j]).length());
                dv = dv.max((pc.vel[i] - pg.vel[j]).length() as f64);
                vmax = vmax.max(pc.vel[i].length() as f64);
            }
            let bound = c.steps() as f64 * f32::EPSILON as f64 * c.grid().cell;
            eprintln!(
                "{label} t = {t}: paddle position gap {dx:.2e} m (bound {bound:.1e}), velocity gap {dv:.2e} (max {vmax:.3})"
            );
            assert!(
                dx <= bound,
                "{label}: paddle particles {dx:.2e} m from the CPU's at t = {t}"
            );
            assert!(
                dv <= 1e-4 * vmax,
                "{label}: paddle velocity differs by {dv:.2e} at t = {t}"
            );
        }
    }
}

/// The gauge kernels (`gauges.wgsl`) against their CPU twin, the engine's `Probe`, on the same
/// device state (downloaded): SWL, point velocity, MaxZ and force gauges, mid-surge, at dp 2 cm
/// (what is compared is the sums' arithmetic, which the resolution does not change). Bounds:
/// the kernels sum in f32 what the twin sums in f64, a relative 1e-6 per sum; 1e-4 of each
/// gauge's scale (dp for positions, the largest value for velocity and force) leaves room for
/// the SWL crossing's interpolation and for the sum orders.
#[test]
fn gauge_kernels_match_their_cpu_twin() {
    // The dam-break gauges plus an SWL line along the bed (the surge front).
    let gauges = format!(
        r#"{DAM_GAUGES}
                <swl name="Along">
                    <pointdp coefdp="0.5" />
                    <point0 x="-0.005" y="0" z="0.01" />
                    <point2 x="0.8" y="0" z="0.01" />
                </swl>"#
    );
    let dp = 0.02;
    let xml = dam_break(0.2, 0.8, dp, None, &Physics::default(), 1.0, 1.0, &gauges);
    let scene = Scene::from_xml(&xml, "dam.xml").expect("scene");
    let Some(mut g) = gpu(&scene) else { return };
    for t in [0.1, 0.2] {
        g.advance(t).expect("gpu run");
        let dev = g.measure(&scene.gauges).expect("device gauges");
        let host = g.measure_on_host(&scene.gauges).expect("host twin");
        for (k, (d, h)) in dev.iter().zip(&host).enumerate() {
            let (nd, nh) = (numbers(d), numbers(h));
            let scale = match d {
                GaugeValue::Swl(_) | GaugeValue::MaxZ(_) => dp,
                _ => nh.iter().fold(0f64, |m, v| m.max(v.abs())),
            };
            let gap = nd.iter().zip(&nh).fold(0f64, |m, (a, b)| m.max((a - b).abs()));
            eprintln!("t = {t}, gauge {}: device {nd:?}, twin {nh:?}", scene.gauges[k].name);
            assert!(
                gap <= 1e-4 * scale,
                "gauge {}: {gap:.2e} apart (scale {scale:.2e})",
                scene.gauges[k].name
            );
        }
    }
}

/// Each zone's counts: created, removed, into the fluid, out of it.
fn zone_counts(b: &dyn Backend) -> Vec<[u64; 4]> {
    b.zone_stats()
        .iter()
        .map(|z| [z.created, z.removed, z.to_fluid, z.from_fluid])
        .collect()
}

/// Open boundary zones on the device against the CPU, step by step over `steps` steps of
/// `scene`: the same zone events, the same particles (ids, kinds), the same fluid mass, and
/// positions (from the domain's corner), velocities and densities (ρ − ρ0) by id within
/// `tol` of the largest. Returns the zones' counts.
fn zones_follow_the_cpu(scene: &Scene, steps: usize, tol: [f64; 3], label: &str, room: Option<u32>) -> Vec<[u64; 4]> {
    let Some(mut g) = surfzone_tests::gpu_with_room_or_skip(scene, room) else {
        return Vec::new();
    };
    let capacity = g.capacity();
    let mut c = Simulation::new(scene).expect("cpu");
    for _ in 0..steps {
        c.step().expect("cpu step");
        g.advance(0.0).expect("gpu step");
    }
    assert_eq!(c.steps(), g.steps());
    if room == Some(0) {
        assert!(g.capacity() > capacity, "{label}: the arrays were to grow");
        println!("{label}: the GPU's arrays grew from {capacity} to {}", g.capacity());
    }
    let counts = zone_counts(&c);
    println!("{label}: zone counts (created, removed, to fluid, from fluid) {counts:?}");
    assert_eq!(
        counts,
        zone_counts(&g),
        "{label}: zone counts (created, removed, to fluid, from fluid)"
    );
    assert_eq!(c.fluid_mass(), g.fluid_mass(), "{label}: fluid mass");
    let cp = c.particles().clone();
    let gp = g.particles().expect("download").clone();
    let sorted_ids = |p: &Particles| {
        let mut v = p.idp.clone();
        v.sort_unstable();
        v
    };
    let ids = sorted_ids(&cp);
    assert_eq!(ids, sorted_ids(&gp), "{label}: particle ids");
    let (mc, mg) = (by_id(&cp), by_id(&gp));
    let kinds = ids.iter().filter(|id| cp.kind[mc[id]] != gp.kind[mg[id]]).count();
    assert_eq!(kinds, 0, "{label}: particles of another kind");
    let rho0 = c.constants().rho0();
    let a = fields(&cp, scene.domain_min, &ids, rho0);
    let b = fields(&gp, scene.domain_min, &ids, rho0);
    for (k, name) in ["position", "velocity", "density"].iter().enumerate() {
        let r = rel(&a[k], &b[k]);
        println!(
            "{label}: {name} differs by {r:.2e} of the largest (bound {:.0e})",
            tol[k]
        );
        assert!(r <= tol[k], "{label}: {name} {r:.3e} > {:.0e}", tol[k]);
    }
    counts
}

/// The zones on the device (`zones.wgsl`: the device selects the particles the zones act on,
/// the host runs the CPU's zone rules on them and writes back what changed, new particles at
/// the end of the arrays, removed ones compacted away by the next sort) against the CPU, over
/// 600 steps (0.1 s) of two boxes: the bundled current (imposed velocity, hydrostatic
/// density, fixed zsurf), and a box whose inlet makes an Airy wave with the absorbing
/// correction (the wave's surface per buffer particle, the gauge's delayed record) and whose
/// outlet extrapolates velocity and density from the fluid at ghost nodes, run with Verlet
/// (a buffer particle's history is its imposed state, which its first step as fluid reads). Every zone event
/// must match, count for count, and every particle: one crossing decided otherwise would
/// change the counts and the ids. Tolerances: 1e-5 of the largest position and 1e-3 of the
/// largest velocity: the backends round f32 sums in different orders (about 1e-7 relative per
/// step; the one-step bound is 1e-4), and the differences grow over hundreds of steps. Density:
/// 1e-2 of the largest excursion ρ − ρ0 (9 kg/m³ here): ρ is stored in f32, whose spacing at
/// 1000 kg/m³ is 6.1e-5, and a last-bit difference in dρ/dt rounds a step's update to the
/// neighbouring value: 600 steps of that alone can part the backends by 0.037 kg/m³, and the
/// velocities' own differences move dρ/dt apart too (the bound is 0.09 kg/m³ here). On lavapipe
/// they parted by 1.4e-7, 5.9e-5 and 7.6e-6 (current) and 3.1e-6, 7.7e-4 and 2.4e-3 (waves,
/// Verlet; Symplectic gave 6.7e-7, 2.7e-4 and 2.7e-3, the density at the bed under the
/// extrapolated outlet).
/// In those 600 steps 15 particles crossed each zone of the current and 16 the wave inlet.
/// The wave box's GPU run starts with arrays that hold only its own particles, so its first
/// refill makes them grow (`GpuSimulation::grow`: the arrays and their contents copied to
/// larger ones on the device), and it must still follow the CPU.
#[test]
fn open_boundary_zones_match_the_cpu() {
    let current = surfzone_tests::example_scene("inout_current.xml");
    let s = Scene::from_xml(&current, "inout_current.xml").expect("scene");
    let tol = [1e-5, 1e-3, 1e-2];
    let counts = zones_follow_the_cpu(&s, 600, tol, "current", None);
    if counts.is_empty() {
        return;
    }
    // Particles crossed both zones both ways: every kind of event happened.
    assert!(
        counts[0][0] > 0 && counts[0][2] > 0 && counts[1][1] > 0 && counts[1][3] > 0,
        "{counts:?}"
    );
    let inlet = "<imposevelocity mode=\"0\">\n                        <velocity v=\"0.2\" />\n                    </imposevelocity>\n                    <imposerhop mode=\"1\" />\n                    <imposezsurf mode=\"0\">\n                        <zsurf value=\"0.31\" />\n                    </imposezsurf>";
    let outlet = "<imposevelocity mode=\"0\">\n                        <velocity v=\"-0.2\" comment=\"Along the inward direction (-x): outflow\" />\n                    </imposevelocity>\n                    <imposerhop mode=\"1\" />";
    assert!(current.contains(inlet) && current.contains(outlet));
    let waves = current
        .replace(
            inlet,
            "<imposevelocity mode=\"wave\">\n<wave theory=\"airy\" height=\"0.04\" period=\"1.2\" depth=\"0.3\" swl=\"0.31\" ramp=\"0\" />\n</imposevelocity>\n<imposerhop mode=\"1\" />\n<imposezsurf mode=\"wave\" />\n<absorbing swl=\"0.31\" depth=\"0.3\" />",
        )
        .replace(outlet, "<imposevelocity mode=\"2\" />\n<imposerhop mode=\"2\" />")
        .replace(
            "<parameter key=\"StepAlgorithm\" value=\"2\" />",
            "<parameter key=\"StepAlgorithm\" value=\"1\" />",
        );
    let s = Scene::from_xml(&waves, "inout_waves.xml").expect("scene");
    let counts = zones_follow_the_cpu(&s, 600, tol, "wave inlet, extrapolated outlet", Some(0));
    assert!(counts[0][0] > 0 && counts[0][2] > 0, "{counts:?}");
}
