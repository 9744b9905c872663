//! Files a run writes, in DualSPHysics's names and layouts so users' scripts keep working.

pub mod append_csv;
pub mod gauge_csv;
pub mod summary;
pub mod vtu;
