//! The cell grid over the simulation domain.

use glam::{DVec3, Vec3};

/// A regular grid of cubic cells of side `cell` (2h) covering the domain from `origin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellGrid {
    pub origin: DVec3,
    pub cell: f64,
    /// Number of cells along x, y, z (y is 1 in 2D).
    pub dims: [u32; 3],
}

impl CellGrid {
    /// A grid covering `[min, max]` with cells of side `cell`; `two_d` collapses y to one cell.
    pub fn covering(min: DVec3, max: DVec3, cell: f64, two_d: bool) -> CellGrid {
        let n = |lo: f64, hi: f64| (((hi - lo) / cell).floor() as i64 + 1).max(1) as u32;
        CellGrid {
            origin: min,
            cell,
            dims: [
                n(min.x, max.x),
                if two_d { 1 } else { n(min.y, max.y) },
                n(min.z, max.z),
            ],
        }
    }

    pub fn n_cells(&self) -> usize {
        self.dims.iter().map(|&d| d as usize).product()
    }

    /// Integer cell coordinates of a position, or `None` outside the grid.
    pub fn cell_of(&self, p: DVec3) -> Option<[u32; 3]> {
        let r = (p - self.origin) / self.cell;
        let c = [
            r.x.floor(),
            if self.dims[1] == 1 { 0.0 } else { r.y.floor() },
            r.z.floor(),
        ];
        let mut out = [0u32; 3];
        for a in 0..3 {
            if !(c[a] >= 0.0 && c[a] < self.dims[a] as f64) {
                return None;
            }
            out[a] = c[a] as u32;
        }
        Some(out)
    }

    pub fn linear(&self, c: [u32; 3]) -> u32 {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    pub fn coords(&self, linear: u32) -> [u32; 3] {
        let x = linear % self.dims[0];
        let yz = linear / self.dims[0];
        [x, yz % self.dims[1], yz / self.dims[1]]
    }

    /// The corner of a cell, in f64 host coordinates.
    pub fn cell_origin(&self, c: [u32; 3]) -> DVec3 {
        self.origin + DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * self.cell
    }

    /// The x slab, of `slabs` per cell, holding position `p` of cell `c` (see `CellSort`): taken
    /// from the f32 offset the kernels see, so that windows and screening agree.
    pub fn slab_of(&self, c: [u32; 3], p: DVec3, slabs: u32) -> u8 {
        let width = (self.cell / slabs as f64) as f32;
        ((self.offset_in(c, p).x / width) as u32).min(slabs - 1) as u8
    }

    /// A position as the f32 offset from the corner of cell `c` (what kernels see).
    pub fn offset_in(&self, c: [u32; 3], p: DVec3) -> Vec3 {
        (p - self.cell_origin(c)).as_vec3()
    }
}

/// Visits the rows of cells around cell `own`: for each neighbouring (y, z) row (3 in 2D, 9 in
/// 3D) the first and last linear cell of the x-run [cx − 1, cx + 1] (consecutive in the sorted
/// order), and the y, z shift that takes an offset in `own`'s frame into that row's frame. The x
/// shift differs per cell of the run, so kernels add (cx_a − cx_b)·cell per pair; a particle's
/// cell x index travels in the w lane of its offset.
#[inline(always)]
pub fn for_each_neighbour_row<const D3: bool>(
    grid: &CellGrid,
    own: [u32; 3],
    cell: f32,
    mut f: impl FnMut(u32, u32, [f32; 3]),
) {
    let [nx, ny, nz] = grid.dims;
    let [cx, cy, cz] = own;
    let (ylo, yhi) = if D3 {
        (cy.saturating_sub(1), (cy + 1).min(ny - 1))
    } else {
        (0, 0)
    };
    let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
    for z in cz.saturating_sub(1)..=(cz + 1).min(nz - 1) {
        for y in ylo..=yhi {
            let shift = [0.0, (cy as f32 - y as f32) * cell, (cz as f32 - z as f32) * cell];
            let row = nx * (y + ny * z);
            f(row + x0, row + x1, shift);
        }
    }
}

/// Visits the windows of candidate neighbours of a particle at offset `off` in cell `own`, when
/// cells are cut into `slabs` slabs along x (see `CellSort`). For each neighbouring (y, z) row
/// (3 in 2D, 9 in 3D) it passes the first and last linear bin (`cell·slabs + slab`, consecutive
/// in the sorted order) and the row's y, z shift as in `for_each_neighbour_row`.
///
/// The window is cut to the sphere of radius `cell` (2h): a row whose nearest point lies at
/// distance d across y and z can only hold neighbours within √(cell² − d²) in x, and a row with
/// d ≥ cell none. The bounds are widened by a hundredth of a slab, far more than the f32
/// rounding of the offsets, so no neighbour is ever cut.
#[inline(always)]
pub fn for_each_neighbour_window<const D3: bool>(
    grid: &CellGrid,
    own: [u32; 3],
    off: [f32; 3],
    slabs: u32,
    cell: f32,
    mut f: impl FnMut(u32, u32, [f32; 3]),
) {
    let [nx, ny, nz] = grid.dims;
    let [cx, cy, cz] = own;
    let (ylo, yhi) = if D3 {
        (cy.saturating_sub(1), (cy + 1).min(ny - 1))
    } else {
        (0, 0)
    };
    let per_slab = slabs as f32 / cell;
    // The particle's x in slab units from its cell's corner (kept small: f32 is exact there
    // even in a long flume), its cell's first slab along the row, and the row's last slab.
    let local = off[0] * per_slab;
    let base = (cx * slabs) as i64;
    let last = (nx * slabs - 1) as i64;
    let cell2 = cell * cell;
    // Distance across one axis from the particle to a neighbouring row of cells.
    let gap = |row: u32, own: u32, o: f32| match row.cmp(&own) {
        std::cmp::Ordering::Less => o,
        std::cmp::Ordering::Equal => 0.0,
        std::cmp::Ordering::Greater => cell - o,
    };
    for z in cz.saturating_sub(1)..=(cz + 1).min(nz - 1) {
        let dz = gap(z, cz, off[2]);
        for y in ylo..=yhi {
            let dy = if D3 { gap(y, cy, off[1]) } else { 0.0 };
            let rest = cell2 - (dy * dy + dz * dz);
            if rest < -1e-4 * cell2 {
                continue;
            }
            let half = rest.max(0.0).sqrt() * per_slab + 0.01;
            let x0 = (base + (local - half).floor() as i64).max(0) as u32;
            let x1 = (base + (local + half).floor() as i64).min(last) as u32;
            let shift = [0.0, (cy as f32 - y as f32) * cell, (cz as f32 - z as f32) * cell];
            let row = nx * (y + ny * z) * slabs;
            f(row + x0, row + x1, shift);
        }
    }
}
