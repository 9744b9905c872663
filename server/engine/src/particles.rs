//! The particle store: one array per field (structure of arrays), host positions in f64.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// What a particle is. Boundary particles come first in every sorted order, as in DualSPHysics.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Kind {
    /// A boundary particle that never moves (DBC wall).
    Fixed = 0,
    /// A boundary particle whose motion is prescribed (`motion` in the scene).
    Moving = 1,
    /// A fluid particle.
    Fluid = 2,
    /// A buffer particle of an open boundary zone (`<inout>`): a fluid neighbour to the fluid,
    /// but moved and given its velocity and density by its zone, not by the equations.
    Buffer = 3,
}

impl Kind {
    pub fn is_fluid(self) -> bool {
        self == Kind::Fluid
    }
    /// Whether the particle sits with the fluid in the sorted order (fluid and buffer): what the
    /// fluid sees as fluid neighbours.
    pub fn in_fluid_section(self) -> bool {
        matches!(self, Kind::Fluid | Kind::Buffer)
    }
    /// DualSPHysics's `Type` code in particle output: 0 fixed, 1 moving, 3 fluid; surfzone's
    /// 4 for open-boundary buffer particles.
    pub fn type_code(self) -> u8 {
        match self {
            Kind::Fixed => 0,
            Kind::Moving => 1,
            Kind::Fluid => 3,
            Kind::Buffer => 4,
        }
    }
}

/// Particle state. Every array has the same length; index order is the current sort order.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Unique particle id, fixed for the particle's life (DualSPHysics `Idp`).
    pub idp: Vec<u32>,
    pub kind: Vec<Kind>,
    /// The mk shown in outputs (fluid: mkfluid + 1; boundary: mkbound + fluidcount + 2).
    pub mk: Vec<u16>,
    pub pos: Vec<DVec3>,
    pub vel: Vec<Vec3>,
    pub rho: Vec<f32>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.idp.len()
    }

    pub fn is_empty(&self) -> bool {
        self.idp.is_empty()
    }

    pub fn push(&mut self, idp: u32, kind: Kind, mk: u16, pos: DVec3, vel: Vec3, rho: f32) {
        self.idp.push(idp);
        self.kind.push(kind);
        self.mk.push(mk);
        self.pos.push(pos);
        self.vel.push(vel);
        self.rho.push(rho);
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    pub fn n_fluid(&self) -> usize {
        self.count(Kind::Fluid)
    }

    /// Boundary particles (fixed and moving): neither fluid nor buffer.
    pub fn n_boundary(&self) -> usize {
        self.kind.iter().filter(|k| !k.in_fluid_section()).count()
    }

    /// Reorders every array so that the new element `i` is the old element `order[i]`; elements
    /// not named in `order` are dropped.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32]) {
            let new: Vec<T> = order.par_iter().with_min_len(4096).map(|&i| v[i as usize]).collect();
            *v = new;
        }
        apply(&mut self.idp, order);
        apply(&mut self.kind, order);
        apply(&mut self.mk, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.rho, order);
    }
}

/// Why a fluid particle was removed from the run.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ExclusionReason {
    /// It left the simulation domain.
    Position,
    /// Its density left [RhopOutMin, RhopOutMax].
    Density,
}

impl ExclusionReason {
    pub fn as_str(self) -> &'static str {
        match self {
            ExclusionReason::Position => "position",
            ExclusionReason::Density => "density",
        }
    }
}

/// A particle removed from the run, as it was when removed.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct ExcludedParticle {
    pub idp: u32,
    pub time: f64,
    pub reason: ExclusionReason,
    pub pos: DVec3,
    pub vel: Vec3,
    pub rho: f32,
}
