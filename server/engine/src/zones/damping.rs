//! Passive absorption: damping zones (DualSPHysics's `<special><damping>`) that slow the fluid
//! down after each step (docs/physics.md, "Absorption"):
//! v_c ← v_c · max(0, 1 − dt · redumax · fdis² · factor_c) per component c, where fdis ∈ [0, 1]
//! grows from 0 at `limitmin` to 1 at `limitmax` and stays 1 for `overlimit` beyond it; past
//! that, and on the near side of `limitmin`, nothing is damped.
//!
//! The shapes measure the distance into the zone their own way: a plane (`dampingzone`, from
//! the point limitmin toward limitmax, optionally only inside a prism `domain`), a box
//! (`dampingbox`, outward from an inner box toward an outer one through the faces named by
//! `directions`), a cylinder (`dampingcylinder`, radially from its axis).

use crate::particles::Particles;
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// Faces of a damping box, in the order of `DampingShape::Box::faces`.
pub const BOX_FACES: [&str; 6] = ["left", "right", "front", "back", "bottom", "top"];

/// Where a damping zone acts and how far into it a point is.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum DampingShape {
    /// From the plane through `origin` (limitmin) with unit normal `normal` (toward limitmax),
    /// over `width` = |limitmax − limitmin|; `domain` limits it to a vertical prism.
    Plane {
        origin: DVec3,
        normal: DVec3,
        width: f64,
        domain: Option<PrismDomain>,
    },
    /// Outward from the inner box (limitmin) toward the outer one (limitmax) through the faces
    /// switched on in `faces` (−x, +x, −y, +y, −z, +z: left, right, front, back, bottom, top).
    Box {
        inner: (DVec3, DVec3),
        outer: (DVec3, DVec3),
        faces: [bool; 6],
    },
    /// Radially from the axis through `point` along unit `axis`, from `rmin` to `rmax`.
    Cylinder {
        point: DVec3,
        axis: DVec3,
        rmin: f64,
        rmax: f64,
    },
}

/// A vertical prism over a quadrilateral in x–y, between zmin and zmax.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct PrismDomain {
    pub zmin: f64,
    pub zmax: f64,
    pub quad: [DVec2; 4],
}

impl PrismDomain {
    /// Inside the z range and the quadrilateral (even–odd rule, so any simple quad works).
    pub fn contains(&self, x: DVec3) -> bool {
        if x.z < self.zmin || x.z > self.zmax {
            return false;
        }
        let mut inside = false;
        for i in 0..4 {
            let (a, b) = (self.quad[i], self.quad[(i + 1) % 4]);
            if (a.y > x.y) != (b.y > x.y) && x.x < a.x + (x.y - a.y) * (b.x - a.x) / (b.y - a.y) {
                inside = !inside;
            }
        }
        inside
    }
}

/// One damping zone.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct DampingZone {
    pub shape: DampingShape,
    /// Reach of full damping beyond limitmax (m).
    pub overlimit: f64,
    /// Reduction rate at full damping (1/s).
    pub redumax: f64,
    /// Per-component factors.
    pub factor: DVec3,
}

/// Normalised distance `pen / gap` into a ramp of width `gap`, with full damping for `over`
/// beyond; 0 outside.
fn ramp(pen: f64, gap: f64, over: f64) -> f64 {
    if pen <= 0.0 || pen > gap + over {
        0.0
    } else {
        (pen / gap).min(1.0)
    }
}

impl DampingZone {
    /// How far into the zone `x` is: 0 (not damped) to 1 (full damping).
    pub fn fdis(&self, x: DVec3) -> f64 {
        let over = self.overlimit;
        match &self.shape {
            DampingShape::Plane {
                origin,
                normal,
                width,
                domain,
            } => {
                if domain.as_ref().is_some_and(|d| !d.contains(x)) {
                    return 0.0;
                }
                ramp((x - *origin).dot(*normal), *width, over)
            }
            DampingShape::Box { inner, outer, faces } => {
                let mut f: f64 = 0.0;
                for a in 0..3 {
                    let below = (inner.0[a] - x[a], inner.0[a] - outer.0[a]);
                    let above = (x[a] - inner.1[a], outer.1[a] - inner.1[a]);
                    if faces[2 * a] {
                        f = f.max(ramp(below.0, below.1, over));
                    }
                    if faces[2 * a + 1] {
                        f = f.max(ramp(above.0, above.1, over));
                    }
                }
                f
            }
            DampingShape::Cylinder {
                point,
                axis,
                rmin,
                rmax,
            } => {
                let r = x - *point;
                let radial = (r - *axis * r.dot(*axis)).length();
                ramp(radial - rmin, rmax - rmin, over)
            }
        }
    }

    /// The factor each velocity component is multiplied by over a step of `dt` at `x`.
    pub fn reduction(&self, x: DVec3, dt: f64) -> DVec3 {
        let f = self.fdis(x);
        if f == 0.0 {
            return DVec3::ONE;
        }
        (DVec3::ONE - self.factor * (dt * self.redumax * f * f)).max(DVec3::ZERO)
    }
}

/// Damps the fluid's velocities after a step of `dt`, zone after zone.
pub fn apply(zones: &[DampingZone], p: &mut Particles, dt: f64) {
    if zones.is_empty() {
        return;
    }
    let (pos, kind) = (&p.pos, &p.kind);
    p.vel
        .par_iter_mut()
        .enumerate()
        .with_min_len(4096)
        .filter(|(i, _)| kind[*i].is_fluid())
        .for_each(|(i, v)| {
            for z in zones {
                let r = z.reduction(pos[i], dt);
                if r != DVec3::ONE {
                    *v = (v.as_dvec3() * r).as_vec3();
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zone(shape: DampingShape) -> DampingZone {
        DampingZone {
            shape,
            overlimit: 0.5,
            redumax: 10.0,
            factor: DVec3::new(1.0, 1.0, 0.5),
        }
    }

    /// A plane zone from x = 4 toward x = 3 (damping toward −x): 0 before 4, linear to 1 at 3,
    /// 1 to 2.5 (overlimit), 0 beyond; the reduction is 1 − dt·redumax·fdis²·factor, clamped.
    #[test]
    fn plane_ramp_and_reduction() {
        let z = zone(DampingShape::Plane {
            origin: DVec3::new(4.0, 0.0, 0.0),
            normal: DVec3::NEG_X,
            width: 1.0,
            domain: None,
        });
        let at = |x: f64| z.fdis(DVec3::new(x, 0.3, -0.2));
        assert_eq!(at(4.5), 0.0);
        assert!((at(3.75) - 0.25).abs() < 1e-12);
        assert_eq!(at(3.0), 1.0);
        assert_eq!(at(2.6), 1.0);
        assert_eq!(at(2.4), 0.0);
        let r = z.reduction(DVec3::new(3.5, 0.0, 0.0), 0.01);
        assert!((r.x - (1.0 - 0.01 * 10.0 * 0.25)).abs() < 1e-12);
        assert!((r.z - (1.0 - 0.01 * 10.0 * 0.25 * 0.5)).abs() < 1e-12);
        assert_eq!(z.reduction(DVec3::new(3.0, 0.0, 0.0), 1.0), DVec3::ZERO);
    }

    /// A box zone damps only through its active faces; a cylinder radially; a prism domain
    /// cuts a plane zone.
    #[test]
    fn box_cylinder_and_domain() {
        let mut faces = [true; 6];
        faces[5] = false; // -top
        let b = zone(DampingShape::Box {
            inner: (DVec3::ZERO, DVec3::ONE),
            outer: (DVec3::splat(-1.0), DVec3::splat(2.0)),
            faces,
        });
        assert_eq!(b.fdis(DVec3::splat(0.5)), 0.0);
        assert!((b.fdis(DVec3::new(1.5, 0.5, 0.5)) - 0.5).abs() < 1e-12);
        assert!((b.fdis(DVec3::new(0.5, 0.5, -0.25)) - 0.25).abs() < 1e-12);
        assert_eq!(b.fdis(DVec3::new(0.5, 0.5, 1.5)), 0.0);
        let c = zone(DampingShape::Cylinder {
            point: DVec3::ZERO,
            axis: DVec3::Z,
            rmin: 1.0,
            rmax: 3.0,
        });
        assert!((c.fdis(DVec3::new(0.0, 2.0, 7.0)) - 0.5).abs() < 1e-12);
        assert_eq!(c.fdis(DVec3::new(0.5, 0.0, 0.0)), 0.0);
        let d = zone(DampingShape::Plane {
            origin: DVec3::ZERO,
            normal: DVec3::X,
            width: 1.0,
            domain: Some(PrismDomain {
                zmin: -1.0,
                zmax: 0.0,
                quad: [
                    DVec2::new(0.0, 0.0),
                    DVec2::new(2.0, 0.0),
                    DVec2::new(2.0, 1.0),
                    DVec2::new(0.0, 1.0),
                ],
            }),
        });
        assert!(d.fdis(DVec3::new(0.5, 0.5, -0.5)) > 0.0);
        assert_eq!(d.fdis(DVec3::new(0.5, 1.5, -0.5)), 0.0);
        assert_eq!(d.fdis(DVec3::new(0.5, 0.5, 0.5)), 0.0);
    }
}
