//! The run set-up: what a parsed scene makes of the models. Every model is built from its own
//! definitions; this module is the one place that unpacks a [`Scene`] into them and checks the
//! invariants a run needs, for both backends (the CPU's `Simulation` and the GPU's).
//! `scene/` and this module import the models; no model imports either.

use crate::motion::{BodyTrack, MotionTimeline};
use crate::nsearch::CellGrid;
use crate::scene::Scene;
use crate::scene::params::Parameters;
use crate::sph::SphConstants;
use crate::sph::eos::Tait;
use crate::sph::mdbc::{BoundaryMethod, SlipMode};
use crate::sph::timestep::TimeStepRule;
use crate::wavemakers::awas::AwasDef;
use crate::wavemakers::awas::{Awas, AwasPlacement};
use crate::wavemakers::paddle::PaddleDef;
use crate::wavemakers::stroke::FlapMotion;
use crate::zones::{ZoneContext, ZoneSet};
use glam::DVec3;

impl SphConstants {
    /// Builds the constants from the scene's values. `hswl` is the still-water height used by the
    /// sound-speed rule (docs/physics.md): c0 = coefsound · sqrt(g · hswl) unless given.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        three_d: bool,
        dp: f64,
        h: f64,
        c0: f64,
        rho0: f64,
        gamma: f64,
        gravity: DVec3,
        cfl: f64,
        p: &Parameters,
    ) -> Self {
        let dim = if three_d { 3 } else { 2 };
        let mass = rho0 * dp.powi(dim);
        SphConstants {
            three_d,
            dp,
            h,
            c0,
            eos: Tait::new(rho0, c0, gamma),
            gravity,
            cfl,
            mass_fluid: mass,
            mass_bound: mass,
            eta2: (0.1 * h) * (0.1 * h),
            kernel: p.kernel,
            visco_kind: p.visco_kind,
            visco: p.visco,
            visco_bound_factor: p.visco_bound_factor,
            density_dt: p.density_dt,
            delta: p.density_dt_value,
            mdbc: p.boundary == BoundaryMethod::Mdbc,
            mdbc2: p.boundary == BoundaryMethod::Mdbc && p.slip_mode != SlipMode::Vel0,
            no_penetration: p.no_penetration,
            slip_mode: p.slip_mode,
        }
    }

    /// The constants of a parsed scene.
    pub fn of_scene(s: &Scene) -> Self {
        Self::new(s.three_d, s.dp, s.h, s.c0, s.rho0, s.gamma, s.gravity, s.cfl, &s.params)
    }
}

impl TimeStepRule {
    /// The rule of a parsed scene: dt_min = DtMin, else CoefDtMin · h / c0.
    pub fn of_scene(s: &Scene) -> Self {
        let p = &s.params;
        TimeStepRule {
            h: s.h,
            c0: s.c0,
            cfl: s.cfl,
            dt_min: p.dt_min.unwrap_or(p.coef_dt_min * s.h / s.c0),
            dt_fixed: p.dt_fixed,
        }
    }
}

impl BodyTrack {
    /// The bodies of a scene, with nothing applied yet.
    pub fn of_scene(scene: &Scene) -> Result<Vec<BodyTrack>, String> {
        scene
            .motions
            .iter()
            .map(|m| {
                let timeline = MotionTimeline::build(m, scene.params.time_max, !scene.three_d)?;
                let mk = scene
                    .mk_of_mkbound(m.mkbound)
                    .ok_or_else(|| format!("no particles for mkbound {}", m.mkbound))?;
                let awas = scene
                    .wave_paddles
                    .iter()
                    .find(|w| w.mkbound == m.mkbound)
                    .and_then(|w| w.awas.as_ref().map(|a| (w, a)))
                    .map(|(w, a)| Awas::of_scene(scene, w, a, mk));
                let flap = scene
                    .wave_paddles
                    .iter()
                    .find(|w| w.mkbound == m.mkbound)
                    .and_then(FlapMotion::of_paddle);
                Ok(BodyTrack::new(timeline, mk, awas, flap))
            })
            .collect()
    }
}

impl Awas {
    /// The absorption of `paddle` (its particles carry `mk` in `scene`): the gauge stands in
    /// front of the particles' face at rest, mid-width unless `gaugey` says, over the domain's
    /// height unless `gaugezmin`/`gaugezmax` say.
    pub fn of_scene(scene: &Scene, paddle: &PaddleDef, def: &AwasDef, mk: u16) -> Awas {
        let p = &scene.particles;
        let mine = (0..p.len()).filter(|&i| p.mk[i] == mk);
        let front0 = mine.clone().map(|i| p.pos[i].x).fold(f64::NEG_INFINITY, f64::max);
        let y_range = mine.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
            (lo.min(p.pos[i].y), hi.max(p.pos[i].y))
        });
        let three_d = scene.three_d;
        Awas::new(
            paddle,
            def,
            AwasPlacement {
                front0,
                mid_y: 0.5 * (y_range.0 + y_range.1),
                mass_fluid: scene.rho0 * scene.dp.powi(if three_d { 3 } else { 2 }),
                g: scene.gravity.length(),
                domain_z: (scene.domain_min.z, scene.domain_max.z),
                three_d,
            },
        )
    }
}

impl ZoneSet {
    /// The zones of `scene` as a run starts them (None without `<inout>`): both backends run
    /// these same rules.
    pub fn of_scene(scene: &Scene, consts: &SphConstants) -> Option<ZoneSet> {
        let def = scene.inout.as_ref()?;
        let next_id = scene.particles.idp.iter().max().map_or(0, |m| m + 1);
        Some(ZoneSet::new(
            def.zones.clone(),
            &scene.buffer_zone,
            next_id,
            ZoneContext {
                dp: scene.dp,
                h: scene.h,
                three_d: scene.three_d,
                g: scene.gravity.length(),
                mass_fluid: consts.mass_fluid,
                eos: consts.eos,
                zmax: scene.domain_max.z,
                zmin: scene.domain_min.z,
                determ_limit: def.determ_limit,
            },
        ))
    }
}

/// What both backends start a run from: the models a scene makes, its invariants checked once.
#[derive(Debug, Clone)]
pub struct RunSetup {
    pub consts: SphConstants,
    pub rule: TimeStepRule,
    pub grid: CellGrid,
    pub motions: Vec<BodyTrack>,
    /// The open boundary zones (None without `<inout>`).
    pub zones: Option<ZoneSet>,
}

impl RunSetup {
    pub fn of_scene(scene: &Scene) -> Result<RunSetup, String> {
        let consts = SphConstants::of_scene(scene);
        let grid = scene.grid();
        let motions = BodyTrack::of_scene(scene)?;
        let rule = TimeStepRule::of_scene(scene);
        let n_boundary = scene.particles.n_boundary();
        if consts.mdbc && scene.bound_normals.len() != n_boundary {
            return Err(format!(
                "mDBC needs a ghost vector for each of the {} boundary particles; the scene has {}",
                n_boundary,
                scene.bound_normals.len()
            ));
        }
        let zones = ZoneSet::of_scene(scene, &consts);
        Ok(RunSetup {
            consts,
            rule,
            grid,
            motions,
            zones,
        })
    }
}

/// The scene's multi-layer pistons over their particles (their mk's moving particles at rest).
pub fn ml_pistons(scene: &Scene) -> Result<Vec<crate::wavemakers::mlpiston::MlPiston>, String> {
    use crate::particles::Kind;
    scene
        .ml_pistons
        .iter()
        .map(|d| {
            let mk = scene
                .mk_of_mkbound(d.mkbound)
                .ok_or_else(|| format!("<mlayerpistons>: no particles for mkbound {}", d.mkbound))?;
            let p = &scene.particles;
            let parts: Vec<(u32, DVec3)> = (0..p.len())
                .filter(|&i| p.mk[i] == mk && p.kind[i] == Kind::Moving)
                .map(|i| (p.idp[i], p.pos[i]))
                .collect();
            if parts.is_empty() {
                return Err(format!(
                    "<mlayerpistons>: mkbound {} has no moving particles",
                    d.mkbound
                ));
            }
            Ok(crate::wavemakers::mlpiston::MlPiston::new(d, mk, &parts, scene.dp))
        })
        .collect()
}
