//! Counting sort of particles by (class, cell, slab): counts per bin, exclusive prefix sum,
//! stable scatter. The same three passes a GPU does with atomic counters, here serial and exact.
//!
//! A cell (2h) may be cut into `slabs` equal slabs along x, and its particles ordered by slab.
//! A particle's neighbours in a row of cells then lie in one contiguous window of slabs, from
//! its own slab in the cell before to its own slab in the cell after: 2·slabs + 1 slabs of the
//! row's 3·slabs, so fewer candidates are screened (3/4 of them with 4 slabs).

use super::CellGrid;

/// Which block of the sorted order a particle goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SortClass {
    Boundary,
    Fluid,
    /// Outside the grid or marked for removal: sorted to the end and dropped.
    Out,
}

/// The result of a sort: the permutation and where each cell's particles begin.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub struct CellSort {
    /// `order[i]` is the old index of the particle now at `i` (excluded ones are not listed).
    pub order: Vec<u32>,
    /// Bin starts, `2·ncells·slabs + 1` entries: boundary bins of all cells, then fluid bins;
    /// bin `cell·slabs + slab` of each class.
    pub begin: Vec<u32>,
    /// Linear cell index of every sorted particle.
    pub cell: Vec<u32>,
    /// Slab of every sorted particle inside its cell (all 0 when `slabs` is 1).
    pub slab: Vec<u8>,
    pub n_cells: usize,
    /// Slabs per cell along x (1: whole cells).
    pub slabs: u32,
}

impl Default for CellSort {
    fn default() -> Self {
        CellSort {
            order: Vec::new(),
            begin: vec![0],
            cell: Vec::new(),
            slab: Vec::new(),
            n_cells: 0,
            slabs: 1,
        }
    }
}

impl CellSort {
    /// Sorts particles given their class and (for in-grid ones) their cell, whole cells.
    pub fn build(grid: &CellGrid, class: &[SortClass], cell: &[u32]) -> CellSort {
        Self::build_with_slabs(grid, class, cell, &[], 1)
    }

    /// Sorts particles by class, cell and slab (`slab[i] < slabs`; empty when `slabs` is 1).
    pub fn build_with_slabs(grid: &CellGrid, class: &[SortClass], cell: &[u32], slab: &[u8], slabs: u32) -> CellSort {
        let m = slabs as usize;
        let nc = grid.n_cells() * m;
        let nbins = 2 * nc;
        let slab_of = |i: usize| if m == 1 { 0 } else { slab[i] as usize };
        let bin = |i: usize| -> usize {
            match class[i] {
                SortClass::Boundary => cell[i] as usize * m + slab_of(i),
                SortClass::Fluid => nc + cell[i] as usize * m + slab_of(i),
                SortClass::Out => nbins,
            }
        };
        let mut begin = vec![0u32; nbins + 2];
        for i in 0..class.len() {
            begin[bin(i) + 1] += 1;
        }
        for b in 0..=nbins {
            begin[b + 1] += begin[b];
        }
        let kept = begin[nbins] as usize;
        let mut next = begin.clone();
        let mut order = vec![0u32; kept];
        let mut sorted_cell = vec![0u32; kept];
        let mut sorted_slab = vec![0u8; kept];
        for i in 0..class.len() {
            let b = bin(i);
            if b == nbins {
                continue;
            }
            let slot = next[b] as usize;
            next[b] += 1;
            order[slot] = i as u32;
            sorted_cell[slot] = cell[i];
            sorted_slab[slot] = slab_of(i) as u8;
        }
        begin.truncate(nbins + 1);
        CellSort {
            order,
            begin,
            cell: sorted_cell,
            slab: sorted_slab,
            n_cells: grid.n_cells(),
            slabs,
        }
    }

    /// Sorted index range of bins `first..=last` of the boundary block (`fluid`: false) or the
    /// fluid block.
    #[inline(always)]
    fn bins(&self, fluid: bool, first: usize, last: usize) -> std::ops::Range<usize> {
        let base = if fluid { self.n_cells * self.slabs as usize } else { 0 };
        self.begin[base + first] as usize..self.begin[base + last + 1] as usize
    }

    /// The bins of cells `first..=last`, whole.
    fn cell_bins(&self, first: u32, last: u32) -> (usize, usize) {
        let m = self.slabs as usize;
        (first as usize * m, last as usize * m + m - 1)
    }

    /// Sorted index range of the boundary particles in cell `c`.
    pub fn boundary_range(&self, c: u32) -> std::ops::Range<usize> {
        self.boundary_run(c, c)
    }

    /// Sorted index range of the fluid particles in cell `c`.
    pub fn fluid_range(&self, c: u32) -> std::ops::Range<usize> {
        self.fluid_run(c, c)
    }

    /// Sorted index range of the boundary particles in cells `first..=last` (a row).
    pub fn boundary_run(&self, first: u32, last: u32) -> std::ops::Range<usize> {
        let (a, b) = self.cell_bins(first, last);
        self.bins(false, a, b)
    }

    /// Sorted index range of the fluid particles in cells `first..=last` (a row).
    pub fn fluid_run(&self, first: u32, last: u32) -> std::ops::Range<usize> {
        let (a, b) = self.cell_bins(first, last);
        self.bins(true, a, b)
    }

    /// Sorted index range of the boundary particles in bins `first..=last` (a window).
    #[inline(always)]
    pub fn boundary_window(&self, first: u32, last: u32) -> std::ops::Range<usize> {
        self.bins(false, first as usize, last as usize)
    }

    /// Sorted index range of the fluid particles in bins `first..=last` (a window).
    #[inline(always)]
    pub fn fluid_window(&self, first: u32, last: u32) -> std::ops::Range<usize> {
        self.bins(true, first as usize, last as usize)
    }

    /// Number of boundary particles (they occupy `0..n_boundary`).
    pub fn n_boundary(&self) -> usize {
        self.begin[self.n_cells * self.slabs as usize] as usize
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }
}
