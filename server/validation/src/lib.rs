//! surfzone-validation: the physics validations of `surfzone validate` (one file per case, each
//! with its full and reduced form and the bound of each), the reference data they compare with
//! (`reference`, each set with its source), and, in `studies/`, the research harnesses that
//! produced the figures in `docs/validation/`. It builds on `surfzone-service` (its scenes, runs
//! and server); the product never imports it.

pub mod awas_long;
pub mod coupled;
pub mod dambreak2d;
pub mod flume;
pub mod focused;
pub mod fuzz;
pub mod hydrostatic;
pub mod inout_box;
pub mod inout_jonswap;
pub mod inout_waves;
pub mod mlpiston;
pub mod poiseuille;
pub mod reference;
pub mod registry;
pub mod relaxation;
pub mod report;
pub mod solitary;
pub mod waves_decay;
pub mod waves_irregular;
pub mod waves_regular;

pub use registry::{ALL, Validation, data_files, find};
pub use report::{Mode, Report, print, save};
