// Gauges measured on the device (surfzone_engine::gauges::measure is the CPU's twin): each
// invocation gathers over the particles near its point, and only the sums come back.
//
// `gio` holds a measurement's inputs and outputs, as vec4s:
//   [0]  counts (bits of u32): points, MaxZ gauges, force gauges;
//   [1]  Wendland's a_D and 1/h (gauges always use Wendland, as DualSPHysics's);
//   then each point (offset from its cell's corner xyz, cell index bits; u32::MAX: outside the
//   grid), two entries per MaxZ gauge (point0 as a point; dist_limit, height), one per force
//   gauge (the mk's bits);
//   then the outputs: per point (Σ m W m/ρ, Σ v W m/ρ), per MaxZ gauge (found, highest z from
//   point0's cell corner), per force gauge (Σ of the boundary particles' accelerations).
// The particles are read as the last sort left them (offsets may have drifted a little out of
// their cell), with those marked for removal still counted as fluid, as the CPU's gauges see
// them.

@group(1) @binding(0) var<storage, read_write> gio: array<vec4<f32>>;

fn n_points() -> u32 {
    return bitcast<u32>(gio[0].x);
}

fn n_maxz() -> u32 {
    return bitcast<u32>(gio[0].y);
}

fn n_force() -> u32 {
    return bitcast<u32>(gio[0].z);
}

fn outputs_at() -> u32 {
    return 2u + n_points() + 2u * n_maxz() + n_force();
}

fn wendland_w(rr2: f32) -> f32 {
    let q = sqrt(rr2) * gio[1].y;
    let wq = max(1.0 - 0.5 * q, 0.0);
    let wq2 = wq * wq;
    return gio[1].x * wq2 * wq2 * (2.0 * q + 1.0);
}

// The first and last of the cells `reach` away from `c` along an axis of `n` cells.
fn span(c: u32, reach: u32, n: u32) -> vec2<u32> {
    return vec2<u32>(select(c - reach, 0u, c < reach), min(c + reach, n - 1u));
}

@compute @workgroup_size(64)
fn probe_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    let j = gid.x;
    if (j >= n_points()) {
        return;
    }
    let pt = gio[2u + j];
    let lin = bitcast<u32>(pt.w);
    var s = vec4<f32>(0.0);
    if (lin != 0xffffffffu) {
        let own = cell_coords(lin);
        let nc = P.n_cells;
        // The rows around the point, across periodic ends too (forces.wgsl's neighbour_rows).
        let rows = neighbour_rows(own);
        for (var zv = rows.zlo; zv <= rows.zhi; zv++) {
            let z = real_index(zv, P.dims_z);
            for (var yv = rows.ylo; yv <= rows.yhi; yv++) {
                let y = real_index(yv, P.dims_y);
                let row = P.dims_x * (y + P.dims_y * z);
                for (var k = 0u; k < 3u; k++) {
                    let xr = x_run(own.x, k);
                    if (!xr.ok) {
                        continue;
                    }
                    let pa = vec4<f32>(pt.x, pt.y + f32(i32(own.y) - yv) * P.cell, pt.z + f32(i32(own.z) - zv) * P.cell, f32(own.x) + xr.sx);
                    for (var b = begin[nc + row + xr.x0]; b < begin[nc + row + xr.x1 + 1u]; b++) {
                        let d = separation(pa, posc[b]);
                        if (d.w < P.four_h2 && d.w >= 1e-18) {
                            let vr = velrho[b];
                            let f = wendland_w(d.w) * P.mass_f / vr.w;
                            s += vec4<f32>(f * P.mass_f, f * vr.xyz);
                        }
                    }
                }
            }
        }
    }
    gio[outputs_at() + j] = s;
}

@compute @workgroup_size(64)
fn probe_maxz(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = gid.x;
    if (g >= n_maxz()) {
        return;
    }
    let at = 2u + n_points() + 2u * g;
    let pt = gio[at];
    let dist = gio[at + 1u].x;
    let height = gio[at + 1u].y;
    let lin = bitcast<u32>(pt.w);
    var found = 0.0;
    var zmax = -3.4e38;
    if (lin != 0xffffffffu) {
        let own = cell_coords(lin);
        let nc = P.n_cells;
        // One cell more on every side: offsets may have drifted out of their cell.
        let reach = u32(ceil(dist / P.cell)) + 1u;
        let xs = span(own.x, reach, P.dims_x);
        var ys = vec2<u32>(0u, 0u);
        if (D3) {
            ys = span(own.y, reach, P.dims_y);
        }
        let ztop = min(own.z + u32(ceil((pt.z + height) / P.cell)) + 1u, P.dims_z - 1u);
        let zs = vec2<u32>(select(own.z - 1u, 0u, own.z == 0u), ztop);
        for (var z = zs.x; z <= zs.y; z++) {
            for (var y = ys.x; y <= ys.y; y++) {
                let row = P.dims_x * (y + P.dims_y * z);
                for (var b = begin[nc + row + xs.x]; b < begin[nc + row + xs.y + 1u]; b++) {
                    let pb = posc[b];
                    let cb = cell_coords(cell[b]);
                    let dx = pb.x + (f32(cb.x) - f32(own.x)) * P.cell - pt.x;
                    var dy = 0.0;
                    if (D3) {
                        dy = pb.y + (f32(cb.y) - f32(own.y)) * P.cell - pt.y;
                    }
                    let zb = pb.z + (f32(cb.z) - f32(own.z)) * P.cell;
                    if (dx * dx + dy * dy <= dist * dist && zb >= pt.z && zb <= pt.z + height) {
                        found = 1.0;
                        zmax = max(zmax, zb);
                    }
                }
            }
        }
    }
    gio[outputs_at() + n_points() + g] = vec4<f32>(found, zmax, 0.0, 0.0);
}

// The acceleration the fluid gives boundary particle i: pressure and viscosity, as the CPU's
// interaction::boundary_accelerations.
fn boundary_ace(i: u32) -> vec3<f32> {
    let pa0 = posc[i];
    let va = velrho[i];
    let pra = pressure(va.w);
    let own = cell_coords(cell[i]);
    let nc = P.n_cells;
    let rows = neighbour_rows(own);
    // An mDBC2 wall's viscous velocity, as the fluid sees it (forces.wgsl).
    var vv = va.xyz;
    if (WALL_VEL) {
        vv = mdbc2_vel[i].xyz;
    }
    var a = vec3<f32>(0.0);
    for (var zv = rows.zlo; zv <= rows.zhi; zv++) {
        let z = real_index(zv, P.dims_z);
        for (var yv = rows.ylo; yv <= rows.yhi; yv++) {
            let y = real_index(yv, P.dims_y);
            let row = P.dims_x * (y + P.dims_y * z);
            for (var k = 0u; k < 3u; k++) {
                let xr = x_run(own.x, k);
                if (!xr.ok) {
                    continue;
                }
                let pa = vec4<f32>(pa0.x, pa0.y + f32(i32(own.y) - yv) * P.cell, pa0.z + f32(i32(own.z) - zv) * P.cell, pa0.w + xr.sx);
                for (var b = begin[nc + row + xr.x0]; b < begin[nc + row + xr.x1 + 1u]; b++) {
                    let d = separation(pa, posc[b]);
                    if (d.w >= P.four_h2 || d.w < 1e-18) {
                        continue;
                    }
                    let fr = kernel_fac(d.w) * d.xyz;
                    let vb = velrho[b];
                    var dv = vv - vb.xyz;
                    if (!D3) {
                        dv.y = 0.0;
                    }
                    let p_vpm = -(pra + pressure(vb.w)) / (va.w * vb.w) * P.mass_f;
                    let dotp = dot(dv, d.xyz);
                    var visc = vec3<f32>(0.0);
                    if (LAM) {
                        let lam = P.mass_f * 4.0 * P.visco_b * dot(d.xyz, fr) / ((va.w + vb.w) * (d.w + P.eta2));
                        visc = lam * dv;
                    } else if (dotp < 0.0) {
                        let amubar = P.h * dotp / (d.w + P.eta2);
                        let pi = (-P.visco_b * P.c0 * amubar / ((va.w + vb.w) * 0.5)) * P.mass_f;
                        visc = -pi * fr;
                    }
                    a += p_vpm * fr + visc;
                }
            }
        }
    }
    return a;
}

var<workgroup> force_sums: array<vec3<f32>, 64>;

// One workgroup per force gauge: each invocation sums the accelerations of every 64th boundary
// particle of the gauge's mk, then a tree adds the 64 sums (a fixed order: reproducible).
@compute @workgroup_size(64)
fn probe_force(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let g = wid.x;
    let l = lid.x;
    let mk = bitcast<u32>(gio[2u + n_points() + 2u * n_maxz() + g].x);
    var s = vec3<f32>(0.0);
    for (var i = l; i < S.n_bound; i += 64u) {
        if ((ident[i].y >> 8u) == mk) {
            s += boundary_ace(i);
        }
    }
    force_sums[l] = s;
    workgroupBarrier();
    for (var w = 32u; w > 0u; w >>= 1u) {
        if (l < w) {
            force_sums[l] += force_sums[l + w];
        }
        workgroupBarrier();
    }
    if (l == 0u) {
        gio[outputs_at() + n_points() + n_maxz() + g] = vec4<f32>(force_sums[0], 0.0);
    }
}
