//! The kernels' uniform parameters and the damping table, from the run's constants and scene.

use super::*;

/// The scene's damping zones for the device, relative to the grid origin (one empty entry when
/// there are none: a binding cannot be empty).
pub(super) fn damping_table(scene: &Scene, grid: &CellGrid) -> Vec<Damping> {
    use surfzone_engine::zones::damping::DampingShape;
    let o = grid.origin;
    let v4 = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    let mut table: Vec<Damping> = scene
        .damping
        .iter()
        .map(|z| {
            let mut g = Damping {
                redumax: z.redumax as f32,
                overlimit: z.overlimit as f32,
                factor: v4(z.factor, 0.0),
                ..Damping::default()
            };
            match &z.shape {
                DampingShape::Plane {
                    origin,
                    normal,
                    width,
                    domain,
                } => {
                    g.kind = 0;
                    g.a = v4(*origin - o, *width);
                    g.b = v4(*normal, if domain.is_some() { 1.0 } else { 0.0 });
                    if let Some(dm) = domain {
                        // Unbounded z limits stay infinite-like in f32.
                        let clamp = |z: f64| (z - o.z).clamp(-1e30, 1e30) as f32;
                        g.c = [clamp(dm.zmin), clamp(dm.zmax), 0.0, 0.0];
                        let q = dm.quad.map(|p| [(p.x - o.x) as f32, (p.y - o.y) as f32]);
                        g.quad = [
                            [q[0][0], q[0][1], q[1][0], q[1][1]],
                            [q[2][0], q[2][1], q[3][0], q[3][1]],
                        ];
                    }
                }
                DampingShape::Box { inner, outer, faces } => {
                    g.kind = 1;
                    g.faces = faces.iter().enumerate().map(|(k, on)| u32::from(*on) << k).sum();
                    g.a = v4(inner.0 - o, 0.0);
                    g.b = v4(inner.1 - o, 0.0);
                    g.c = v4(outer.0 - o, 0.0);
                    g.d = v4(outer.1 - o, 0.0);
                }
                DampingShape::Cylinder {
                    point,
                    axis,
                    rmin,
                    rmax,
                } => {
                    g.kind = 2;
                    g.a = v4(*point - o, 0.0);
                    g.b = v4(*axis, 0.0);
                    g.c = [*rmin as f32, *rmax as f32, 0.0, 0.0];
                }
            }
            g
        })
        .collect();
    if table.is_empty() {
        table.push(Damping::default());
    }
    table
}

/// The uniform block of a run: the interaction coefficients the CPU loops use
/// ([`Coefs`]), the grid, the time-step rule and the exclusion limits.
pub(super) fn params_of(
    c: &SphConstants,
    rule: &TimeStepRule,
    scene: &Scene,
    n_cap: u32,
    n_chunks: u32,
    n_motion: u32,
) -> Params {
    let grid = scene.grid();
    let p = &scene.params;
    let k = Coefs::new(c, &grid);
    let (inv_h, ad, bwen) = match c.kernel {
        KernelKind::Wendland => {
            let [a, b, w] = Wendland::new(c.h, c.three_d).coefficients();
            (a, b, w)
        }
        KernelKind::CubicSpline => {
            let [a, b] = CubicSpline::new(c.h, c.three_d).coefficients();
            (a, b, 0.0)
        }
    };
    let hi = scene.domain_max - grid.origin;
    let [gx, gy, gz] = k.gravity;
    Params {
        n_cap,
        dims_x: grid.dims[0],
        dims_y: grid.dims[1],
        dims_z: grid.dims[2],
        n_cells: grid.n_cells() as u32,
        n_motion,
        verlet_steps: p.verlet_steps.max(1),
        n_chunks,
        cell: k.cell,
        h: k.h,
        eta2: k.eta2,
        four_h2: k.four_h2,
        mass_f: k.mass_f,
        mass_b: k.mass_b,
        c0: k.c0,
        visco: k.visco,
        visco_b: k.visco_b,
        ddt_coef: k.ddt,
        rho0: k.rho0,
        ddt_gz: k.ddt_gz,
        gravity: [gx, gy, gz, 0.0],
        inv_gamma: k.inv_gamma,
        eos_b: c.eos.b as f32,
        gamma: c.eos.gamma as f32,
        cfl: rule.cfl as f32,
        dt_min: rule.dt_min as f32,
        dt_fixed: rule.dt_fixed.unwrap_or(0.0) as f32,
        rhop_min: p.rhop_out_min as f32,
        rhop_max: p.rhop_out_max as f32,
        kernel_ad: ad,
        kernel_inv_h: inv_h,
        kernel_bwen: bwen,
        n_damping: scene.damping.len() as u32,
        dom_hi: [hi.x as f32, hi.y as f32, hi.z as f32, 0.0],
        periodic: [
            grid.periodic[0] as u32,
            grid.periodic[1] as u32,
            grid.periodic[2] as u32,
            0,
        ],
    }
}
