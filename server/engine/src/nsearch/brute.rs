//! Brute-force neighbour lists: the oracle the cell search is tested against.

use glam::DVec3;

/// All pairs `(a, b)`, `a != b`, with |x_a − x_b| < radius, sorted.
pub fn pairs_within(pos: &[DVec3], radius: f64) -> Vec<(u32, u32)> {
    let r2 = radius * radius;
    let mut out = Vec::new();
    for (a, pa) in pos.iter().enumerate() {
        for (b, pb) in pos.iter().enumerate() {
            if a != b && (*pa - *pb).length_squared() < r2 {
                out.push((a as u32, b as u32));
            }
        }
    }
    out
}

/// As [`pairs_within`], with the axes given a period measured between nearest images (the
/// minimum-image convention; each period at least twice the radius).
pub fn pairs_within_periodic(pos: &[DVec3], radius: f64, periods: [Option<f64>; 3]) -> Vec<(u32, u32)> {
    let r2 = radius * radius;
    let mut out = Vec::new();
    for (a, pa) in pos.iter().enumerate() {
        for (b, pb) in pos.iter().enumerate() {
            let mut d = *pa - *pb;
            for (k, p) in periods.iter().enumerate() {
                if let Some(p) = p {
                    d[k] -= p * (d[k] / p).round();
                }
            }
            if a != b && d.length_squared() < r2 {
                out.push((a as u32, b as u32));
            }
        }
    }
    out
}
