//! The cell grid over the simulation domain.

use glam::{DVec3, Vec3};

/// A regular grid of cubic cells of side `cell` (2h, or a little more on a periodic grid)
/// covering the domain from `origin`.
///
/// Along a periodic axis the grid is exactly `dims` cells long (the period is a whole number of
/// cells: [`periodic_cell`]) and its ends are neighbours: the cells before 0 are the last cells,
/// seen shifted by the period (`for_each_neighbour_row`). Such an axis has at least 3 cells, so
/// that no cell is its own neighbour twice.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct CellGrid {
    pub origin: DVec3,
    pub cell: f64,
    /// Number of cells along x, y, z (y is 1 in 2D).
    pub dims: [u32; 3],
    /// Which axes are periodic (DualSPHysics's `XPeriodicIncY` … `YZPeriodic`).
    pub periodic: [bool; 3],
}

/// The cell side for a grid whose periodic axes have lengths `periods`: the smallest side of at
/// least `min_cell` (2h) that makes every period a whole number of cells, at most 1.5·`min_cell`
/// and at least 3 cells a period; `None` when there is none. One periodic axis always has one
/// (P / ⌊P / 2h⌋) when P ≥ 6h; two must be commensurate.
pub fn periodic_cell(periods: &[f64], min_cell: f64) -> Option<f64> {
    let first = *periods.first()?;
    let n_max = (first / min_cell * (1.0 + 1e-12)).floor() as u64;
    let n_min = (first / (1.5 * min_cell)).ceil().max(3.0) as u64;
    (n_min..=n_max).rev().map(|n| first / n as f64).find(|&cell| {
        periods.iter().all(|&p| {
            let k = (p / cell).round();
            k >= 3.0 && (p / cell - k).abs() < 1e-9 * k
        })
    })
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
            periodic: [false; 3],
        }
    }

    /// As [`CellGrid::covering`], with the axes `periodic` says periodic: each spans
    /// `[min, max)` exactly, its length a whole number of `cell` ([`periodic_cell`]).
    pub fn covering_periodic(min: DVec3, max: DVec3, cell: f64, two_d: bool, periodic: [bool; 3]) -> CellGrid {
        let mut g = Self::covering(min, max, cell, two_d);
        for a in 0..3 {
            if periodic[a] {
                g.dims[a] = ((max[a] - min[a]) / cell).round().max(1.0) as u32;
            }
        }
        g.periodic = periodic;
        g
    }

    /// Whether any axis is periodic.
    pub fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// The length of periodic axis `a` (its whole grid).
    pub fn period(&self, a: usize) -> f64 {
        self.dims[a] as f64 * self.cell
    }

    /// `p` with each periodic coordinate brought into the grid, `[origin, origin + period)`
    /// (DualSPHysics's `UpdatePeriodicPos`); the other coordinates as they are.
    pub fn wrap(&self, mut p: DVec3) -> DVec3 {
        for a in 0..3 {
            if self.periodic[a] {
                let len = self.period(a);
                let r = p[a] - self.origin[a];
                if !(0.0..len).contains(&r) && r.is_finite() {
                    let w = r.rem_euclid(len);
                    // rem_euclid can round up to len itself for a tiny negative r.
                    p[a] = self.origin[a] + if w >= len { 0.0 } else { w };
                }
            }
        }
        p
    }

    pub fn n_cells(&self) -> usize {
        self.dims.iter().map(|&d| d as usize).product()
    }

    /// Integer cell coordinates of a position, or `None` outside the grid (on a periodic axis
    /// too: [`CellGrid::wrap`] the position first).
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

/// The neighbouring rows of cell index `c` along an axis of `n` cells: virtual indices
/// `c − 1 ..= c + 1`, clamped to the grid, or all three on a periodic axis (where virtual −1 is
/// cell n − 1 and virtual n is cell 0). Returns (first, last) virtual indices.
#[inline(always)]
fn row_span(c: u32, n: u32, periodic: bool) -> (i64, i64) {
    if periodic {
        (c as i64 - 1, c as i64 + 1)
    } else {
        (c.saturating_sub(1) as i64, (c + 1).min(n - 1) as i64)
    }
}

/// The real cell of virtual index `v` along an axis of `n` cells (`v` is within one of the grid).
#[inline(always)]
fn real_index(v: i64, n: u32) -> u32 {
    if v < 0 {
        (v + n as i64) as u32
    } else if v >= n as i64 {
        (v - n as i64) as u32
    } else {
        v as u32
    }
}

/// Splits the run of virtual bins `lo..=hi` along a row of `n` bins into the runs of real bins
/// it covers, each with the x shift, in whole periods (cells·`per`), that takes a neighbour's
/// cell x index into the particle's frame: one run clamped to the row, or on a periodic row up to
/// three (the bins before the row's start are its last, seen one period back).
#[inline(always)]
fn x_runs(lo: i64, hi: i64, n: i64, periodic: bool, per: f32, mut f: impl FnMut(u32, u32, f32)) {
    if !periodic {
        let (a, b) = (lo.max(0), hi.min(n - 1));
        if a <= b {
            f(a as u32, b as u32, 0.0);
        }
        return;
    }
    if lo < 0 {
        f((lo + n) as u32, (hi.min(-1) + n) as u32, per);
    }
    let (a, b) = (lo.max(0), hi.min(n - 1));
    if a <= b {
        f(a as u32, b as u32, 0.0);
    }
    if hi >= n {
        f((lo.max(n) - n) as u32, (hi - n) as u32, -per);
    }
}

/// Visits the rows of cells around cell `own`: for each neighbouring (y, z) row (3 in 2D, 9 in
/// 3D) the first and last linear cell of the x-run [cx − 1, cx + 1] (consecutive in the sorted
/// order), and the shift that takes the row's frame into `own`'s: y, z in length, x in cells
/// (added to the cell x index a particle's offset carries). The x shift differs per cell of the
/// run, so kernels add (cx_a + shift_x − cx_b)·cell per pair; a particle's cell x index travels
/// in the w lane of its offset.
///
/// On a periodic axis the rows wrap: a run across the end of x is visited as two (the cells at
/// the row's other end with an x shift of ± the row's cells), and rows across the end of y or z
/// carry the period in their shift. Without periodic axes the rows, their order and their
/// shifts are those of a plain grid.
#[inline(always)]
pub fn for_each_neighbour_row<const D3: bool>(
    grid: &CellGrid,
    own: [u32; 3],
    cell: f32,
    mut f: impl FnMut(u32, u32, [f32; 3]),
) {
    let [nx, ny, nz] = grid.dims;
    let [cx, cy, cz] = own;
    let per = grid.periodic;
    let (ylo, yhi) = if D3 { row_span(cy, ny, per[1]) } else { (0, 0) };
    let (zlo, zhi) = row_span(cz, nz, per[2]);
    for zv in zlo..=zhi {
        let z = real_index(zv, nz);
        for yv in ylo..=yhi {
            let y = real_index(yv, ny);
            let (sy, sz) = ((cy as i64 - yv) as f32 * cell, (cz as i64 - zv) as f32 * cell);
            let row = nx * (y + ny * z);
            x_runs(
                cx as i64 - 1,
                cx as i64 + 1,
                nx as i64,
                per[0],
                nx as f32,
                |a, b, sx| f(row + a, row + b, [sx, sy, sz]),
            );
        }
    }
}

/// Visits the windows of candidate neighbours of a particle at offset `off` in cell `own`, when
/// cells are cut into `slabs` slabs along x (see `CellSort`). For each neighbouring (y, z) row
/// (3 in 2D, 9 in 3D) it passes the first and last linear bin (`cell·slabs + slab`, consecutive
/// in the sorted order) and the row's shift as in `for_each_neighbour_row` (periodic axes
/// included).
///
/// The window is cut to the sphere of radius `cell` (2h or more): a row whose nearest point lies
/// at distance d across y and z can only hold neighbours within √(cell² − d²) in x, and a row
/// with d ≥ cell none. The bounds are widened by a hundredth of a slab, far more than the f32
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
    let per = grid.periodic;
    let (ylo, yhi) = if D3 { row_span(cy, ny, per[1]) } else { (0, 0) };
    let (zlo, zhi) = row_span(cz, nz, per[2]);
    let per_slab = slabs as f32 / cell;
    // The particle's x in slab units from its cell's corner (kept small: f32 is exact there
    // even in a long flume), its cell's first slab along the row, and the row's slabs.
    let local = off[0] * per_slab;
    let base = (cx * slabs) as i64;
    let row_bins = (nx * slabs) as i64;
    let cell2 = cell * cell;
    // Distance across one axis from the particle to a neighbouring row of cells.
    let gap = |row: i64, own: u32, o: f32| match row.cmp(&(own as i64)) {
        std::cmp::Ordering::Less => o,
        std::cmp::Ordering::Equal => 0.0,
        std::cmp::Ordering::Greater => cell - o,
    };
    for zv in zlo..=zhi {
        let z = real_index(zv, nz);
        let dz = gap(zv, cz, off[2]);
        for yv in ylo..=yhi {
            let y = real_index(yv, ny);
            let dy = if D3 { gap(yv, cy, off[1]) } else { 0.0 };
            let rest = cell2 - (dy * dy + dz * dz);
            if rest < -1e-4 * cell2 {
                continue;
            }
            let half = rest.max(0.0).sqrt() * per_slab + 0.01;
            let x0 = base + (local - half).floor() as i64;
            let x1 = base + (local + half).floor() as i64;
            let (sy, sz) = ((cy as i64 - yv) as f32 * cell, (cz as i64 - zv) as f32 * cell);
            let row = nx * (y + ny * z) * slabs;
            x_runs(x0, x1, row_bins, per[0], nx as f32, |a, b, sx| {
                f(row + a, row + b, [sx, sy, sz])
            });
        }
    }
}
