//! Scenes in DualSPHysics's case XML, read directly (no GenCase step): constants, mk
//! configuration, the lattice geometry, motion, gauges and execution parameters.
//!
//! The engine is handed the scene's text; opening files is the caller's business.

mod casedef;
mod commands;
mod damping_xml;
mod dsph_names;
pub mod expr;
mod gauges_xml;
pub mod geometry;
mod initial_density;
mod initials_xml;
pub mod inout_xml;
pub mod lenient;
mod mlpistons_xml;
mod motion_xml;
pub mod normals;
pub mod params;
mod processed;
mod relaxation_xml;
pub mod solitary_xml;
pub mod wavepaddles_xml;
pub mod xml;

use crate::error::SceneError;
use crate::gauges::GaugeDef;
use crate::motion::BodyMotion;
use crate::particles::Particles;
use glam::DVec3;
use params::Parameters;

/// A scene ready to simulate: initial particles, constants and everything the run needs.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The file name used in messages.
    pub file: String,
    pub three_d: bool,
    pub dp: f64,
    pub h: f64,
    pub c0: f64,
    pub rho0: f64,
    pub gamma: f64,
    pub gravity: DVec3,
    pub cfl: f64,
    /// Still-water height used by the sound-speed rule.
    pub hswl: f64,
    pub particles: Particles,
    /// mDBC ghost vectors of the boundary particles, by particle id (boundaries have ids
    /// 0..n_boundary): the ghost node of particle i sits at pos + bound_normals[idp]
    /// (`normals::ghost_vectors`). Empty with DBC.
    pub bound_normals: Vec<glam::Vec3>,
    /// mkbound of each boundary mk, for motion and force gauges: (mk, mkbound).
    pub bound_mks: Vec<(u16, u16)>,
    pub params: Parameters,
    pub motions: Vec<BodyMotion>,
    pub gauges: Vec<GaugeDef>,
    pub domain_min: DVec3,
    pub domain_max: DVec3,
    /// The periodic axes (`Parameters::periodic`); along each the domain is the period.
    pub periodic: [bool; 3],
    /// Wavemakers (`<special><wavepaddles>`): what they make; their motion is in `motions`.
    pub wave_paddles: Vec<wavepaddles_xml::PaddleDef>,
    /// Solitary-wave pistons (`<wavepaddles><piston_solitary>`); their motion is in `motions`.
    pub solitary: Vec<solitary_xml::SolitaryDef>,
    /// Damping zones (`<special><damping>`), applied to the fluid after each step.
    pub damping: Vec<crate::zones::damping::DampingZone>,
    /// Relaxation zones (`<special><relaxationzones>`), applied to the fluid after damping.
    pub relaxation: Vec<crate::zones::relaxation::RelaxZone>,
    /// Multi-layer pistons (`<special><mlayerpistons>`): boundaries moved layer by layer.
    pub ml_pistons: Vec<crate::wavemakers::mlpiston::MlPistonDef>,
    /// Open boundary zones (`<special><inout>`), if any.
    pub inout: Option<inout_xml::InOutDef>,
    /// The zone of each initial buffer particle, by id (`crate::zones`).
    pub buffer_zone: Vec<(u32, usize)>,
    /// The compute backend the scene asks for (`<execution><surfzone><backend>`); the command
    /// line's `--backend` and `--adapter` override it.
    pub backend: Option<BackendRequest>,
    /// Things the user should know that do not stop the run.
    pub warnings: Vec<String>,
}

/// Which backend a scene asks to run on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BackendRequest {
    /// `"cpu"` or `"gpu"`.
    pub name: String,
    /// GPU adapter by index or part of its name.
    pub adapter: Option<String>,
}

/// The words of the reader's refusal of a lattice over its bound (`Scene::from_xml_bounded`),
/// for a caller that answers it as a resource limit.
pub const LATTICE_TOO_LARGE: &str = "lattice nodes, more than";

impl Scene {
    /// Parses a case file's text; `file` names it in error messages. A scene that names a data
    /// file (an `<inout>` series in a CSV) needs [`Scene::from_xml_with_files`].
    pub fn from_xml(text: &str, file: &str) -> Result<Scene, SceneError> {
        casedef::read_case(
            text,
            file,
            &|name: &str| {
                Err(format!(
                    "this reader was given no data files; run the scene from its folder (surfzone run reads \
                 \"{name}\" beside the scene)"
                ))
            },
            0,
        )
    }

    /// As [`Scene::from_xml`], with `files` reading the data files the scene names (relative to
    /// the scene; the caller decides where that is).
    pub fn from_xml_with_files(text: &str, file: &str, files: inout_xml::DataFiles) -> Result<Scene, SceneError> {
        casedef::read_case(text, file, files, 0)
    }

    /// As [`Scene::from_xml_with_files`], refusing (before allocating them) a clip box of more
    /// than `max_nodes` lattice nodes: a server's bound on what one scene may make it allocate.
    pub fn from_xml_bounded(
        text: &str,
        file: &str,
        files: inout_xml::DataFiles,
        max_nodes: usize,
    ) -> Result<Scene, SceneError> {
        casedef::read_case(text, file, files, max_nodes.max(1))
    }

    pub fn n_fluid(&self) -> usize {
        self.particles.n_fluid()
    }

    pub fn n_boundary(&self) -> usize {
        self.particles.n_boundary()
    }

    /// The cell grid (cells of 2h) over the simulation domain; with periodic axes, cells of the
    /// side that makes each period whole (`nsearch::grid::periodic_cell`, checked when read).
    pub fn grid(&self) -> crate::nsearch::CellGrid {
        use crate::nsearch::{CellGrid, grid::periodic_cell};
        let two_h = 2.0 * self.h;
        if !self.periodic.iter().any(|&p| p) {
            return CellGrid::covering(self.domain_min, self.domain_max, two_h, !self.three_d);
        }
        let periods: Vec<f64> = (0..3)
            .filter(|&a| self.periodic[a])
            .map(|a| self.domain_max[a] - self.domain_min[a])
            .collect();
        let cell = periodic_cell(&periods, two_h).unwrap_or(two_h);
        CellGrid::covering_periodic(self.domain_min, self.domain_max, cell, !self.three_d, self.periodic)
    }

    /// The first time step: DtFixed, else DtIni, else DualSPHysics's h / c0.
    pub fn first_dt(&self) -> f64 {
        let p = &self.params;
        p.dt_fixed.or(p.dt_ini).unwrap_or(self.h / self.c0)
    }

    /// The mk a boundary `mkbound` has in outputs, if that mkbound exists.
    pub fn mk_of_mkbound(&self, mkbound: u16) -> Option<u16> {
        self.bound_mks.iter().find(|(_, b)| *b == mkbound).map(|(mk, _)| *mk)
    }
}
