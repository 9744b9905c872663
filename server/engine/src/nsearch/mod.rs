//! Neighbour search: a cell-linked list with cells of 2h, built by a counting sort by cell.
//!
//! Particles are sorted so that every cell's particles are contiguous, boundary particles of all
//! cells first and then fluid particles (DualSPHysics's order), and excluded particles last.
//! Inside a cell (or each x slab of a cell, see `sort`) the previous order is kept (the sort is
//! stable), so a run is reproducible.

pub mod brute;
pub mod grid;
pub mod sort;

pub use grid::{CellGrid, for_each_neighbour_row, for_each_neighbour_window};
pub use sort::{CellSort, SortClass};
