//! The cell-linked list finds exactly the pairs a brute-force search finds, on random clouds and
//! on particles lying on cell faces, in 2D and 3D, and far from the origin: through whole rows
//! of cells, and through the windows of x slabs the CPU's force loop screens; and on periodic
//! grids, where the pairs across an end are those of the nearest image.

use glam::DVec3;
use surfzone_engine::nsearch::brute::{pairs_within, pairs_within_periodic};
use surfzone_engine::nsearch::{CellGrid, CellSort, SortClass, for_each_neighbour_row, for_each_neighbour_window};

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
fn rng(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Pairs found through the grid the way the interaction kernels find them: f32 offsets in
/// each particle's cell, rows of three cells (`slabs` 0) or windows of x slabs cut to the
/// sphere (`slabs` ≥ 1), y and z shifted into the row's frame and x corrected by the
/// difference of cell indices.
fn grid_pairs(pos: &[DVec3], radius: f64, three_d: bool, origin: Option<DVec3>, slabs: u32) -> Vec<(u32, u32)> {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in pos {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let grid = CellGrid::covering(origin.unwrap_or(lo), hi, radius, !three_d);
    pairs_on(&grid, pos, radius, three_d, slabs)
}

/// The pairs of `pos` found through `grid` (cells of side ≥ `radius`), as `grid_pairs`.
fn pairs_on(grid: &CellGrid, pos: &[DVec3], radius: f64, three_d: bool, slabs: u32) -> Vec<(u32, u32)> {
    let grid = *grid;
    let cells: Vec<u32> = pos
        .iter()
        .map(|p| grid.linear(grid.cell_of(*p).expect("inside")))
        .collect();
    let slab: Vec<u8> = pos
        .iter()
        .map(|p| grid.slab_of(grid.cell_of(*p).expect("inside"), *p, slabs.max(1)))
        .collect();
    let class = vec![SortClass::Fluid; pos.len()];
    let sort = CellSort::build_with_slabs(&grid, &class, &cells, &slab, slabs.max(1));
    let sorted: Vec<DVec3> = sort.order.iter().map(|&i| pos[i as usize]).collect();
    let off: Vec<[f32; 4]> = (0..sorted.len())
        .map(|i| {
            let c = grid.coords(sort.cell[i]);
            let o = grid.offset_in(c, sorted[i]);
            [o.x, o.y, o.z, c[0] as f32]
        })
        .collect();
    let cs = grid.cell as f32;
    let r2 = (radius * radius) as f32;
    let mut out = Vec::new();
    for i in 0..sorted.len() {
        let visit = |first: u32, last: u32, sh: [f32; 3], out: &mut Vec<(u32, u32)>| {
            let range = if slabs == 0 {
                sort.fluid_run(first, last)
            } else {
                sort.fluid_window(first, last)
            };
            for j in range {
                // y, z shifted into the row's frame; x by cell indices, the row's x shift in cells.
                let mut d = [0, 1, 2].map(|k| off[i][k] + if k > 0 { sh[k] } else { 0.0 } - off[j][k]);
                d[0] += (off[i][3] + sh[0] - off[j][3]) * cs;
                let dy = if three_d { d[1] } else { 0.0 };
                if i != j && d[0] * d[0] + dy * dy + d[2] * d[2] < r2 {
                    out.push((sort.order[i], sort.order[j]));
                }
            }
        };
        let own = grid.coords(sort.cell[i]);
        let o = [off[i][0], off[i][1], off[i][2]];
        match (slabs, three_d) {
            (0, true) => for_each_neighbour_row::<true>(&grid, own, cs, |a, b, sh| visit(a, b, sh, &mut out)),
            (0, false) => for_each_neighbour_row::<false>(&grid, own, cs, |a, b, sh| visit(a, b, sh, &mut out)),
            (_, true) => {
                for_each_neighbour_window::<true>(&grid, own, o, slabs, cs, |a, b, sh| visit(a, b, sh, &mut out))
            }
            (_, false) => {
                for_each_neighbour_window::<false>(&grid, own, o, slabs, cs, |a, b, sh| visit(a, b, sh, &mut out))
            }
        }
    }
    out.sort_unstable();
    out
}

/// Pairs whose distance is within f32 rounding of the radius may fall either way; drop them
/// from both lists before comparing.
fn without_borderline(pairs: Vec<(u32, u32)>, pos: &[DVec3], radius: f64) -> Vec<(u32, u32)> {
    pairs
        .into_iter()
        .filter(|&(a, b)| ((pos[a as usize] - pos[b as usize]).length() - radius).abs() > 1e-5 * radius)
        .collect()
}

fn check(pos: &[DVec3], radius: f64, three_d: bool, origin: Option<DVec3>) {
    let expect = without_borderline(pairs_within(pos, radius), pos, radius);
    assert!(!expect.is_empty());
    // Whole rows, whole-cell windows, and windows of 3, 4 (the force loop's) and 8 slabs.
    for slabs in [0, 1, 3, 4, 8] {
        let got = without_borderline(grid_pairs(pos, radius, three_d, origin, slabs), pos, radius);
        assert_eq!(got, expect, "{slabs} slabs");
    }
}

#[test]
fn random_clouds_2d_and_3d() {
    let mut s = 7u64;
    for three_d in [false, true] {
        let n = if three_d { 1500 } else { 1200 };
        let pos: Vec<DVec3> = (0..n)
            .map(|_| {
                DVec3::new(
                    rng(&mut s) * 1.3,
                    if three_d { rng(&mut s) * 0.7 } else { 0.0 },
                    rng(&mut s) * 0.9,
                )
            })
            .collect();
        check(&pos, 0.08, three_d, None);
    }
}

/// Particles exactly on cell faces and corners (coordinates that are multiples of the cell).
#[test]
fn particles_on_cell_faces() {
    let r = 0.1;
    let mut pos = Vec::new();
    for i in 0..12 {
        for k in 0..12 {
            pos.push(DVec3::new(i as f64 * 0.05, 0.0, k as f64 * 0.05));
            pos.push(DVec3::new(i as f64 * 0.1, 0.0, k as f64 * 0.1 + 0.033));
        }
    }
    check(&pos, r, false, None);
    let mut pos3 = Vec::new();
    for i in 0..7 {
        for j in 0..7 {
            for k in 0..7 {
                pos3.push(DVec3::new(i as f64 * 0.05, j as f64 * 0.05, k as f64 * 0.05));
            }
        }
    }
    check(&pos3, r, true, None);
}

/// Cell-relative f32 offsets keep pair distances exact far from the grid origin (10 km along a
/// flume): absolute f32 positions there are only good to 1e-3 m, 2.5 % of this radius.
#[test]
fn far_from_origin_keeps_precision() {
    let mut s = 11u64;
    let pos: Vec<DVec3> = (0..800)
        .map(|_| DVec3::new(10_000.0 + rng(&mut s) * 0.5, 0.0, 3.0 + rng(&mut s) * 0.5))
        .collect();
    check(&pos, 0.04, false, Some(DVec3::ZERO));
}

/// On a grid periodic along some axes, the grid finds the pairs of the nearest images: random
/// clouds in 2D (x periodic; x and z) and 3D (y; x and y; all three), through rows and through
/// windows of slabs, with periods whole numbers of cells a little larger than the radius.
#[test]
fn periodic_grids_find_the_nearest_images() {
    let mut s = 23u64;
    let radius = 0.08;
    let cases: [(bool, [bool; 3]); 5] = [
        (false, [true, false, false]),
        (false, [true, false, true]),
        (true, [false, true, false]),
        (true, [true, true, false]),
        (true, [true, true, true]),
    ];
    for (three_d, periodic) in cases {
        // Periods of 4 and 5 cells of 0.09 (the cell must divide both).
        let size = DVec3::new(0.45, if three_d { 0.36 } else { 0.0 }, 0.36);
        let n = if three_d { 1500 } else { 700 };
        let pos: Vec<DVec3> = (0..n)
            .map(|_| DVec3::new(rng(&mut s), rng(&mut s), rng(&mut s)) * size)
            .collect();
        let grid = CellGrid::covering_periodic(DVec3::ZERO, size, 0.09, !three_d, periodic);
        let periods = [0, 1, 2].map(|a| periodic[a].then(|| size[a]));
        let expect = pairs_within_periodic(&pos, radius, periods);
        let across = expect
            .iter()
            .filter(|&&(a, b)| (pos[a as usize] - pos[b as usize]).length() >= radius)
            .count();
        assert!(across > 50, "{periodic:?}: {across} pairs across an end");
        let drop = |pairs: Vec<(u32, u32)>| -> Vec<(u32, u32)> {
            pairs
                .into_iter()
                .filter(|&(a, b)| {
                    let mut d = pos[a as usize] - pos[b as usize];
                    for (k, p) in periods.iter().enumerate() {
                        if let Some(p) = p {
                            d[k] -= p * (d[k] / p).round();
                        }
                    }
                    (d.length() - radius).abs() > 1e-5 * radius
                })
                .collect()
        };
        let expect = drop(expect);
        for slabs in [0, 1, 3, 4] {
            let got = drop(pairs_on(&grid, &pos, radius, three_d, slabs));
            assert_eq!(got, expect, "{periodic:?}, {slabs} slabs");
        }
    }
}
