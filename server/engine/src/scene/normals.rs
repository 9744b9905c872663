//! Wall normals for mDBC (English et al. 2021), computed from the scene's lattice geometry.
//!
//! mDBC mirrors each boundary particle across the boundary limit, the wall surface half a dp
//! beyond the particles (DualSPHysics's convention): the ghost node sits at r + g, where g, the
//! particle's *ghost vector*, is twice the vector from the particle to the nearest point of the
//! limit. DualSPHysics's GenCase derives g from its shapes' surfaces; surfaces here are read off
//! the lattice, which holds every shape already drawn:
//!
//! - a node is *wet* when fluid may reach it: a fluid node, or an empty one connected to fluid
//!   through empty nodes (faces, 4 in 2D, 6 in 3D);
//! - the limit is the surface of the wet nodes' cells (cubes of side dp centred on the nodes), so
//!   the limit point of a boundary particle is the nearest point of its nearest wet cell: dp/2
//!   beyond a flat wall's first layer, and the corner point dp/2 off both walls in a corner;
//! - a wall wet on both sides (the outer face of a tank's walls, past which the clip box leaves
//!   empty nodes) is read from the side nearer the fluid: where the other side's nearest cell is
//!   within one dp as near as the nearest cell and has the shorter path to fluid (through wet
//!   nodes), it wins. Without this rule the middle layer of a three-layer wall would face the
//!   empty outside as often as the water;
//! - a particle farther than `reach` (DualSPHysics's `maxdisth` = 2, times h) from the limit
//!   gets g = 0: no fluid sees it, and it keeps ρ0.

use super::geometry::{Lattice, Material};
use glam::DVec3;
use std::collections::VecDeque;

type Idx = [i64; 3];

/// The wet nodes of a lattice: each node's path length (in nodes) to the nearest fluid node,
/// `u32::MAX` for nodes that are not wet (slots as the lattice's).
struct Wet<'a> {
    lattice: &'a Lattice,
    steps: Vec<u32>,
}

impl<'a> Wet<'a> {
    /// Breadth-first search from every fluid node through the empty nodes.
    fn of(lattice: &'a Lattice) -> Wet<'a> {
        let n = lattice.n;
        let mut wet = Wet {
            lattice,
            steps: vec![u32::MAX; n[0] * n[1] * n[2]],
        };
        let mut queue = VecDeque::new();
        for (i, m) in lattice.nodes() {
            if let Material::Fluid(_) = m {
                let s = lattice.slot(i).expect("a lattice node lies in the lattice");
                wet.steps[s] = 0;
                queue.push_back(i);
            }
        }
        while let Some(i) = queue.pop_front() {
            let next = wet.steps[lattice.slot(i).expect("queued nodes lie in the lattice")] + 1;
            for ax in 0..3 {
                for d in [-1i64, 1] {
                    let mut j = i;
                    j[ax] += d;
                    let Some(s) = lattice.slot(j) else { continue };
                    if wet.steps[s] == u32::MAX && lattice.get(j).is_none() {
                        wet.steps[s] = next;
                        queue.push_back(j);
                    }
                }
            }
        }
        wet
    }

    fn steps_at(&self, i: Idx) -> Option<u32> {
        self.lattice.slot(i).map(|s| self.steps[s]).filter(|&v| v != u32::MAX)
    }
}

/// The ghost vector g of each boundary particle at `positions` (lattice nodes): the ghost node
/// is at r + g; g = 0 for a particle farther than `reach` from the limit or with no wet node
/// near. In 2D (`three_d` false) the y components are 0.
pub fn ghost_vectors(lattice: &Lattice, positions: &[DVec3], reach: f64, three_d: bool) -> Vec<DVec3> {
    let wet = Wet::of(lattice);
    let dp = lattice.dp;
    let half = 0.5 * dp;
    // The nearest point of a cell in Chebyshev shell r lies at least (r − ½) dp away.
    let max_shell = (reach / dp).ceil() as i64 + 2;
    let tie = dp * (1.0 + 1e-9);
    positions
        .iter()
        .map(|&r| {
            let c = lattice.snap(r);
            // (distance to the cell, path steps to fluid, limit point) of every wet cell seen.
            let mut seen: Vec<(f64, u32, DVec3)> = Vec::new();
            let mut best = f64::INFINITY;
            for shell in 1..=max_shell {
                if best + tie < (shell as f64 - 0.5) * dp {
                    break;
                }
                let ylim = if three_d { shell } else { 0 };
                for dz in -shell..=shell {
                    for dy in -ylim..=ylim {
                        for dx in -shell..=shell {
                            if dx.abs().max(dy.abs()).max(dz.abs()) != shell {
                                continue;
                            }
                            let q = [c[0] + dx, c[1] + dy, c[2] + dz];
                            let Some(steps) = wet.steps_at(q) else { continue };
                            let centre = lattice.position(q);
                            let mut p = r.clamp(centre - DVec3::splat(half), centre + DVec3::splat(half));
                            if !three_d {
                                p.y = r.y;
                            }
                            let d = (p - r).length();
                            best = best.min(d);
                            seen.push((d, steps, p));
                        }
                    }
                }
            }
            if best > reach {
                return DVec3::ZERO;
            }
            // The nearest cell (ties: the one nearer the fluid), unless the wall is wet on its
            // other side too, within one dp as near, by a shorter path to fluid: then the
            // nearest cell of that side.
            let by_distance = |a: &&(f64, u32, DVec3), b: &&(f64, u32, DVec3)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
            let Some(&first) = seen.iter().min_by(by_distance) else {
                return DVec3::ZERO;
            };
            let facing = first.2 - r;
            let other = seen
                .iter()
                .filter(|s| s.0 <= best + tie && (s.2 - r).dot(facing) < 0.0)
                .min_by(by_distance);
            let (d, _, p) = match other {
                Some(&o) if o.1 < first.1 => o,
                _ => first,
            };
            if d <= reach { 2.0 * (p - r) } else { DVec3::ZERO }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::geometry::{BoxFaces, DrawMode};

    const DP: f64 = 0.1;

    /// A 2D tank: walls `layers` thick around an interior 2 m × 1 m (inner faces at x = 0, 2 and
    /// z = 0), water 0.5 m deep, with `margin` of empty lattice outside the walls.
    fn tank(layers: i64, margin: f64) -> Lattice {
        let t = (layers - 1) as f64 * DP;
        let lo = DVec3::new(-t - margin, 0.0, -t - margin);
        // Half a dp past the last node, so that the node count does not hang on rounding.
        let hi = DVec3::new(2.0 + t + margin + 1.5 * DP, 0.0, 1.0 + margin + 1.5 * DP);
        let mut l = Lattice::new(DP, lo, hi, 1 << 24).expect("small lattice");
        let solid = BoxFaces {
            solid: true,
            ..BoxFaces::default()
        };
        let wall = Some(Material::Bound(0));
        l.draw_box(
            DVec3::new(-t, 0.0, -t),
            DVec3::new(2.0 + 2.0 * t, 0.0, 1.0 + t),
            solid,
            DrawMode::Full,
            wall,
        );
        l.draw_box(
            DVec3::new(DP, 0.0, DP),
            DVec3::new(2.0 - 2.0 * DP, 0.0, 1.5),
            solid,
            DrawMode::Full,
            None,
        );
        l.draw_box(
            DVec3::new(DP, 0.0, DP),
            DVec3::new(2.0 - 2.0 * DP, 0.0, 0.5 - DP),
            solid,
            DrawMode::Full,
            Some(Material::Fluid(0)),
        );
        l
    }

    fn ghost(l: &Lattice, x: f64, z: f64, reach: f64) -> DVec3 {
        ghost_vectors(l, &[DVec3::new(x, 0.0, z)], reach, false)[0]
    }

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-9
    }

    /// Bed and wall layers mirror across the limit dp/2 beyond the first layer; deeper layers
    /// farther, up to the reach.
    #[test]
    fn flat_walls_mirror_across_the_limit() {
        let l = tank(4, 0.3);
        let reach = 0.34;
        assert!(close(ghost(&l, 1.0, 0.0, reach), DVec3::new(0.0, 0.0, DP)));
        assert!(close(ghost(&l, 1.0, -DP, reach), DVec3::new(0.0, 0.0, 3.0 * DP)));
        assert!(close(ghost(&l, 1.0, -2.0 * DP, reach), DVec3::new(0.0, 0.0, 5.0 * DP)));
        // The outermost layer faces the empty margin outside.
        assert!(close(ghost(&l, 1.0, -3.0 * DP, reach), DVec3::new(0.0, 0.0, -DP)));
        // Without the margin it is 3.5 dp from the limit: beyond the reach.
        assert_eq!(ghost(&tank(4, 0.0), 1.0, -3.0 * DP, reach), DVec3::ZERO);
        // Right wall, under water and above it (the empty tank interior is wet too).
        assert!(close(ghost(&l, 2.0, 0.3, reach), DVec3::new(-DP, 0.0, 0.0)));
        assert!(close(ghost(&l, 2.0 + DP, 0.8, reach), DVec3::new(-3.0 * DP, 0.0, 0.0)));
    }

    /// A concave corner mirrors across the corner point of the limit.
    #[test]
    fn corners_mirror_across_the_corner_point() {
        let l = tank(4, 0.3);
        assert!(close(ghost(&l, 0.0, 0.0, 0.34), DVec3::new(DP, 0.0, DP)));
        assert!(close(ghost(&l, -DP, -DP, 0.34), DVec3::new(3.0 * DP, 0.0, 3.0 * DP)));
    }

    /// Past the walls the clip box leaves empty nodes, wet over the wall tops: the middle layers
    /// still face the fluid; only the outermost layer, out of the fluid's reach, faces out.
    #[test]
    fn thick_walls_face_the_fluid() {
        let l = tank(3, 0.3);
        let reach = 0.28;
        assert!(close(ghost(&l, 1.0, -DP, reach), DVec3::new(0.0, 0.0, 3.0 * DP)));
        assert!(close(ghost(&l, 2.0 + DP, 0.3, reach), DVec3::new(-3.0 * DP, 0.0, 0.0)));
        // The outer layer: 0.5 dp from the outside, 2.5 dp from the inside.
        assert!(close(ghost(&l, 2.0 + 2.0 * DP, 0.3, reach), DVec3::new(DP, 0.0, 0.0)));
        let l4 = tank(4, 0.3);
        // Four layers: the third is 1.5 dp from the outside and 2.5 dp from the inside, within
        // one dp of each other: the fluid side wins.
        assert!(close(ghost(&l4, 1.0, -2.0 * DP, 0.34), DVec3::new(0.0, 0.0, 5.0 * DP)));
    }

    /// With no empty margin (walls at the clip box) nothing changes inside.
    #[test]
    fn walls_at_the_clip_box_edge() {
        let l = tank(3, 0.0);
        assert!(close(
            ghost(&l, 2.0 + 2.0 * DP, 0.3, 0.28),
            DVec3::new(-5.0 * DP, 0.0, 0.0)
        ));
        assert!(close(ghost(&l, 0.5, 0.0, 0.28), DVec3::new(0.0, 0.0, DP)));
    }
}
