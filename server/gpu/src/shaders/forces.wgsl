// One force evaluation, gather-only: each invocation sums over the neighbours of its particle
// and writes only that particle's derivatives. The same pair terms as the CPU backend
// (surfzone_engine::sph::interaction), in the same f32 arithmetic.

override D3: bool = false;
// 0: Wendland C2, 1: cubic spline.
override KERNEL: u32 = 0u;
override LAM: bool = false;
// 0 none, 1 Molteni, 2 Fourtakas, 3 Fourtakas full (surfzone_engine::sph::interaction::ddt_code).
override DDT: u32 = 0u;
// The diffusion left out for a fluid particle with a wall particle within 2h
// (SphConstants::ddt_off_near_walls), as DualSPHysics does.
override DDT_WALL_OFF: bool = false;
// mDBC: boundary densities come from the `mdbc` kernel, not continuity.
override MDBC: bool = false;
// mDBC2's density rule (SlipMode 2 or 3; surfzone_engine::sph::mdbc::mdbc2_density), with the
// particle spacing its condition number is scaled by.
override MDBC2: bool = false;
// The walls lend the fluid-wall viscosity a velocity (SphConstants::walls_lend_velocity).
override WALL_VEL: bool = false;
override DP: f32 = 0.0;
// The time step's |v|max over all particles (DtAllParticles), not only the fluid.
override DT_ALL: bool = false;

// F(r) with ∇W = F·r.
fn kernel_fac(rr2: f32) -> f32 {
    let r = sqrt(rr2);
    let q = r * P.kernel_inv_h;
    if (KERNEL == 0u) {
        let wq = max(1.0 - 0.5 * q, 0.0);
        return P.kernel_bwen * wq * wq * wq;
    }
    var dwdr = 0.0;
    if (q < 1.0) {
        dwdr = P.kernel_ad * P.kernel_inv_h * (-3.0 * q + 2.25 * q * q);
    } else if (q < 2.0) {
        let t = 2.0 - q;
        dwdr = -0.75 * P.kernel_ad * P.kernel_inv_h * t * t;
    }
    if (r > 0.0) {
        return dwdr / r;
    }
    return 0.0;
}

// (1 + x)^(1/γ) − 1 (Fourtakas's hydrostatic density ratio): the binomial series where |x| is
// small, as on the CPU.
fn hydrostatic_ratio_m1(x: f32) -> f32 {
    let a = P.inv_gamma;
    if (abs(x) < 0.05) {
        let c2 = a * (a - 1.0) * 0.5;
        let c3 = c2 * (a - 2.0) / 3.0;
        let c4 = c3 * (a - 3.0) * 0.25;
        return x * (a + x * (c2 + x * (c3 + x * c4)));
    }
    return exp(a * log(1.0 + x)) - 1.0;
}

// r_a − r_b (xyz) and its square (w): x across the cells of the row by their x indices; y, z
// in the row's frame (pa already shifted); y is 0 in 2D.
fn separation(pa: vec4<f32>, pb: vec4<f32>) -> vec4<f32> {
    let drx = (pa.x - pb.x) + (pa.w - pb.w) * P.cell;
    var dry = 0.0;
    if (D3) {
        dry = pa.y - pb.y;
    }
    let drz = pa.z - pb.z;
    return vec4<f32>(drx, dry, drz, drx * drx + dry * dry + drz * drz);
}

// The rows of cells whose particles can lie within 2h of a point in cell `c`: virtual y and z
// indices ylo..=yhi (0..=0 in 2D) and zlo..=zhi, clamped to the grid or, along a periodic axis,
// one past each end (`real_index` maps them into the grid); along x the runs of `x_run`
// (as nsearch::for_each_neighbour_row).
struct Rows {
    ylo: i32,
    yhi: i32,
    zlo: i32,
    zhi: i32,
}

fn axis_span(c: u32, n: u32, periodic: bool) -> vec2<i32> {
    if (periodic) {
        return vec2<i32>(i32(c) - 1, i32(c) + 1);
    }
    return vec2<i32>(select(i32(c) - 1, 0, c == 0u), min(i32(c) + 1, i32(n) - 1));
}

fn neighbour_rows(c: vec3<u32>) -> Rows {
    var r = Rows(0, 0, 0, 0);
    if (D3) {
        let y = axis_span(c.y, P.dims_y, P.periodic.y != 0u);
        r.ylo = y.x;
        r.yhi = y.y;
    }
    let z = axis_span(c.z, P.dims_z, P.periodic.z != 0u);
    r.zlo = z.x;
    r.zhi = z.y;
    return r;
}

// The cell of virtual index v (within one of the grid) along an axis of n cells.
fn real_index(v: i32, n: u32) -> u32 {
    return u32((v + i32(n)) % i32(n));
}

// A run of cells along a row, and the x shift (in cells) into the particle's frame.
struct XRun {
    ok: bool,
    x0: u32,
    x1: u32,
    sx: f32,
}

// Run k of the row around cell x index cx: 0 the cells before a periodic start (the row's last,
// one period back), 1 the cells inside the grid, 2 those past a periodic end.
fn x_run(cx: u32, k: u32) -> XRun {
    let n = i32(P.dims_x);
    let lo = i32(cx) - 1;
    let hi = i32(cx) + 1;
    let per = P.periodic.x != 0u;
    if (k == 0u) {
        return XRun(per && lo < 0, u32(lo + n), u32(min(hi, -1) + n), f32(n));
    }
    if (k == 1u) {
        let a = max(lo, 0);
        let b = min(hi, n - 1);
        return XRun(a <= b, u32(a), u32(b), 0.0);
    }
    return XRun(per && hi >= n, u32(max(lo, n) - n), u32(hi - n), -f32(n));
}

struct Acc {
    // ace xyz and dρ/dt without the diffusion.
    a: vec4<f32>,
    viscdt: f32,
    // The density diffusion, and the wall particles within 2h.
    ddt: f32,
    walls: u32,
}

// The sums of fluid particle a over the neighbours in [lo, hi) (all fluid, or all boundary).
fn fluid_pairs(pa: vec4<f32>, va: vec4<f32>, qa: f32, inva: f32, lo: u32, hi: u32, fluid_b: bool, acc_in: Acc) -> Acc {
    var acc = acc_in;
    var mb = P.mass_b;
    var visco = P.visco_b;
    if (fluid_b) {
        mb = P.mass_f;
        visco = P.visco;
    }
    for (var b = lo; b < hi; b++) {
        let dr = separation(pa, posc[b]);
        let drx = dr.x;
        let dry = dr.y;
        let drz = dr.z;
        let rr2 = dr.w;
        if (rr2 >= P.four_h2 || rr2 < 1e-18) {
            continue;
        }
        if (!fluid_b) {
            acc.walls += 1u;
        }
        let fac = kernel_fac(rr2);
        let frx = fac * drx;
        let fry = fac * dry;
        let frz = fac * drz;
        let vb = velrho[b];
        let dvx = va.x - vb.x;
        var dvy = 0.0;
        if (D3) {
            dvy = va.y - vb.y;
        }
        let dvz = va.z - vb.z;
        // The viscous terms' velocity difference: an mDBC2 wall lends its viscous velocity
        // (sph::mdbc::wall_viscous_velocity).
        var dv_v = vec3<f32>(dvx, dvy, dvz);
        if (WALL_VEL && !fluid_b) {
            let w = mdbc2_vel[b];
            dv_v = vec3<f32>(va.x - w.x, 0.0, va.z - w.z);
            if (D3) {
                dv_v.y = va.y - w.y;
            }
        }
        let rhob = vb.w;
        let invb = 1.0 / rhob;
        let qb = pressure(rhob) / rhob;
        let p_vpm = -(qa * invb + qb * inva) * mb;
        var ax = p_vpm * frx;
        var ay = p_vpm * fry;
        var az = p_vpm * frz;
        var arho = mb * (dvx * frx + dvy * fry + dvz * frz);
        let inv_r2 = 1.0 / (rr2 + P.eta2);
        let dot = dv_v.x * drx + dv_v.y * dry + dv_v.z * drz;
        let dot_rr2 = dot * inv_r2;
        let rfr = fac * rr2;
        if (LAM) {
            let lam = mb * 4.0 * visco * rfr * inv_r2 / (va.w + rhob);
            ax += lam * dv_v.x;
            ay += lam * dv_v.y;
            az += lam * dv_v.z;
        } else if (dot < 0.0) {
            let pi = -visco * P.c0 * P.h * dot_rr2 * 2.0 / (va.w + rhob) * mb;
            ax -= pi * frx;
            ay -= pi * fry;
            az -= pi * frz;
        }
        if (DDT != 0u && fluid_b) {
            var hyd = 0.0;
            if (DDT >= 2u) {
                hyd = P.rho0 * hydrostatic_ratio_m1(P.ddt_gz * drz);
            }
            let drho = va.w - rhob + hyd;
            acc.ddt += P.ddt_coef * drho * rfr * inv_r2 * (mb * invb);
        }
        acc.a += vec4<f32>(ax, ay, az, arho);
        acc.viscdt = max(acc.viscdt, dot_rr2);
    }
    return acc;
}

// DBC: dρ/dt of boundary particle a from its fluid neighbours in [lo, hi).
fn boundary_pairs(pa: vec4<f32>, va: vec4<f32>, lo: u32, hi: u32, arho_in: f32) -> f32 {
    var arho = arho_in;
    for (var b = lo; b < hi; b++) {
        let dr = separation(pa, posc[b]);
        let drx = dr.x;
        let dry = dr.y;
        let drz = dr.z;
        let rr2 = dr.w;
        if (rr2 >= P.four_h2 || rr2 < 1e-18) {
            continue;
        }
        let fac = kernel_fac(rr2);
        let vb = velrho[b];
        var dvy = 0.0;
        if (D3) {
            dvy = va.y - vb.y;
        }
        arho += P.mass_f * fac * ((va.x - vb.x) * drx + dvy * dry + (va.z - vb.z) * drz);
    }
    return arho;
}

@compute @workgroup_size(128)
fn forces(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let pa0 = posc[i];
    let va = velrho[i];
    let own = cell_coords(cell[i]);
    let fluid = i >= S.n_bound;
    let nc = P.n_cells;
    var acc = Acc(vec4<f32>(0.0), 0.0, 0.0, 0u);
    var arho_b = 0.0;
    var inva = 0.0;
    var qa = 0.0;
    if (fluid) {
        inva = 1.0 / va.w;
        qa = pressure(va.w) / va.w;
    }
    let rows = neighbour_rows(own);
    for (var zv = rows.zlo; zv <= rows.zhi; zv++) {
        let z = real_index(zv, P.dims_z);
        for (var yv = rows.ylo; yv <= rows.yhi; yv++) {
            let y = real_index(yv, P.dims_y);
            let sh_y = f32(i32(own.y) - yv) * P.cell;
            let sh_z = f32(i32(own.z) - zv) * P.cell;
            let row = P.dims_x * (y + P.dims_y * z);
            for (var k = 0u; k < 3u; k++) {
                let xr = x_run(own.x, k);
                if (!xr.ok) {
                    continue;
                }
                let pa = vec4<f32>(pa0.x, pa0.y + sh_y, pa0.z + sh_z, pa0.w + xr.sx);
                let first = row + xr.x0;
                let last = row + xr.x1;
                if (fluid) {
                    acc = fluid_pairs(pa, va, qa, inva, begin[nc + first], begin[nc + last + 1u], true, acc);
                    acc = fluid_pairs(pa, va, qa, inva, begin[first], begin[last + 1u], false, acc);
                } else if (!MDBC) {
                    arho_b = boundary_pairs(pa, va, begin[nc + first], begin[nc + last + 1u], arho_b);
                }
            }
        }
    }
    if (fluid) {
        var a = acc.a + vec4<f32>(P.gravity.xyz, 0.0);
        if (!(DDT_WALL_OFF && acc.walls > 0u)) {
            a.w += acc.ddt;
        }
        acered[2u * i] = a;
        if (is_buffer(ident[i].y)) {
            // Its zone moves it: the one-sided kernel at a buffer's back must not set the time
            // step (its speed does only where every particle's does, as a boundary's).
            var v2 = 0.0;
            if (DT_ALL) {
                v2 = dot(va.xyz, va.xyz);
            }
            acered[2u * i + 1u] = vec4<f32>(acc.viscdt, 0.0, v2, 0.0);
        } else {
            acered[2u * i + 1u] = vec4<f32>(acc.viscdt, dot(a.xyz, a.xyz), dot(va.xyz, va.xyz), 0.0);
        }
    } else {
        acered[2u * i] = vec4<f32>(0.0, 0.0, 0.0, arho_b);
        var v2 = 0.0;
        if (DT_ALL) {
            v2 = dot(va.xyz, va.xyz);
        }
        acered[2u * i + 1u] = vec4<f32>(0.0, 0.0, v2, 0.0);
    }
}

// W(r), as the CPU's Kernel::w.
fn kernel_w(rr2: f32) -> f32 {
    let q = sqrt(rr2) * P.kernel_inv_h;
    if (KERNEL == 0u) {
        if (q >= 2.0) {
            return 0.0;
        }
        let wq = 1.0 - 0.5 * q;
        let wq2 = wq * wq;
        return P.kernel_ad * wq2 * wq2 * (2.0 * q + 1.0);
    }
    if (q < 1.0) {
        return P.kernel_ad * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    }
    if (q < 2.0) {
        let t = 2.0 - q;
        return P.kernel_ad * 0.25 * t * t * t;
    }
    return 0.0;
}

struct Solved {
    x: array<f32, 4>,
    det: f32,
}

// The n×n system m·x = rhs by Gaussian elimination with partial pivoting, and its determinant:
// surfzone_engine::sph::mdbc::solve, step for step.
fn solve(m_in: array<array<f32, 4>, 4>, rhs_in: array<f32, 4>, n: u32) -> Solved {
    var m = m_in;
    var rhs = rhs_in;
    var det = 1.0;
    for (var k = 0u; k < n; k++) {
        var p = k;
        for (var r = k + 1u; r < n; r++) {
            if (abs(m[r][k]) > abs(m[p][k])) {
                p = r;
            }
        }
        if (p != k) {
            let t = m[p];
            m[p] = m[k];
            m[k] = t;
            let tr = rhs[p];
            rhs[p] = rhs[k];
            rhs[k] = tr;
            det = -det;
        }
        let piv = m[k][k];
        det *= piv;
        if (piv == 0.0) {
            return Solved(array<f32, 4>(0.0, 0.0, 0.0, 0.0), 0.0);
        }
        for (var r = k + 1u; r < n; r++) {
            let f = m[r][k] / piv;
            for (var c = k; c < n; c++) {
                m[r][c] -= f * m[k][c];
            }
            rhs[r] -= f * rhs[k];
        }
    }
    var x = array<f32, 4>(0.0, 0.0, 0.0, 0.0);
    for (var kk = 0u; kk < n; kk++) {
        let k = n - 1u - kk;
        var s = rhs[k];
        for (var c = k + 1u; c < n; c++) {
            s -= m[k][c] * x[c];
        }
        x[k] = s / m[k][k];
    }
    return Solved(x, det);
}

// DualSPHysics's scaled condition number dp²·‖A‖∞·‖A⁻¹‖∞ of the unscaled system rebuilt from
// the scaled one (surfzone_engine::sph::mdbc::condition).
fn condition(m: array<array<f32, 4>, 4>, n: u32) -> f32 {
    var a: array<array<f32, 4>, 4>;
    for (var r = 0u; r < n; r++) {
        for (var c = 0u; c < n; c++) {
            let rs = select(1.0 / P.h, 1.0, r == 0u);
            let cs = select(P.h, 1.0, c == 0u);
            a[r][c] = m[r][c] * rs * cs;
        }
    }
    var inv: array<array<f32, 4>, 4>;
    for (var c = 0u; c < n; c++) {
        var e = array<f32, 4>(0.0, 0.0, 0.0, 0.0);
        e[c] = 1.0;
        let x = solve(a, e, n).x;
        for (var r = 0u; r < n; r++) {
            inv[r][c] = x[r];
        }
    }
    var na = 0.0;
    var ni = 0.0;
    for (var r = 0u; r < n; r++) {
        var sa = 0.0;
        var si = 0.0;
        for (var c = 0u; c < n; c++) {
            sa += abs(a[r][c]);
            si += abs(inv[r][c]);
        }
        na = max(na, sa);
        ni = max(ni, si);
    }
    return DP * DP * na * ni;
}

// mDBC2's wall density from the ghost's system (surfzone_engine::sph::mdbc::mdbc2_density).
fn mdbc2_density(m: array<array<f32, 4>, 4>, rhs: array<f32, 4>, n: u32, g: vec3<f32>) -> f32 {
    let shepard = rhs[0] / m[0][0];
    var rho_g = shepard;
    if (m[0][0] < 0.1) {
        rho_g = max(shepard, P.rho0);
    } else {
        let sol = solve(m, rhs, n);
        if (abs(sol.det) >= 1e-3 && condition(m, n) <= 50.0) {
            rho_g = sol.x[0];
        }
    }
    let gap = length(g);
    let p_b = pressure(rho_g) - P.rho0 * dot(P.gravity.xyz, g / gap) * gap;
    let x = 1.0 + max(p_b, -0.99 * P.eos_b) / P.eos_b;
    return P.rho0 * exp(P.inv_gamma * log(x));
}

// The axis of unknown `col` of the mDBC system: x, z in 2D; x, y, z in 3D.
fn mdbc_axis(col: u32) -> u32 {
    if (D3) {
        return col;
    }
    return select(2u, 0u, col == 0u);
}

// SlipMode 2 (no-slip) or 3 (free slip), for wall_viscous_velocity.
override NO_SLIP: bool = false;

// The velocity an mDBC2 wall lends to the fluid-wall viscosity (xyz; w 0)
// (surfzone_engine::sph::mdbc::wall_viscous_velocity).
fn wall_viscous_velocity(g: vec3<f32>, v_wall: vec3<f32>, v_ghost: vec3<f32>, wet: bool) -> vec4<f32> {
    let n = g / length(g);
    var v = v_wall;
    if (wet) {
        v = v_ghost;
        if (NO_SLIP) {
            v = 2.0 * v_wall - v_ghost;
        }
    }
    let t = v - n * dot(v, n);
    return vec4<f32>(t, 0.0);
}

// mDBC (surfzone_engine::sph::mdbc): each boundary particle's density from the fluid around its
// ghost node, by the first-order corrected interpolation (Shepard where ill-conditioned, ρ0
// with no fluid near), before each force evaluation.
@compute @workgroup_size(128)
fn mdbc(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n_bound) {
        return;
    }
    let g = ghost[ident[i].x].xyz;
    let v_wall = velrho[i].xyz;
    if (g.x == 0.0 && g.y == 0.0 && g.z == 0.0) {
        velrho[i].w = P.rho0;
        if (WALL_VEL) {
            mdbc2_vel[i] = vec4<f32>(v_wall, 0.0);
        }
        return;
    }
    // The ghost's cell and its offset there (sph::mdbc::ghost_cell).
    let own = cell_coords(cell[i]);
    let pi = posc[i];
    let dims = vec3<u32>(P.dims_x, P.dims_y, P.dims_z);
    var gc = vec3<u32>(0u);
    var go = vec3<f32>(0.0);
    for (var a = 0u; a < 3u; a++) {
        let rel = f32(own[a]) * P.cell + pi[a] + g[a];
        let n = f32(dims[a]);
        if (P.periodic[a] != 0u) {
            // Wrapped round a periodic axis, its offset kept (the period is whole cells).
            let k = floor(rel / P.cell);
            gc[a] = u32(k - n * floor(k / n));
            go[a] = rel - k * P.cell;
        } else {
            let k = clamp(floor(rel / P.cell), 0.0, n - 1.0);
            gc[a] = u32(k);
            go[a] = rel - k * P.cell;
        }
    }
    let na = select(2u, 3u, D3);
    let h = P.h;
    let mass = P.mass_f;
    var m: array<array<f32, 4>, 4>;
    var rhs = array<f32, 4>(0.0, 0.0, 0.0, 0.0);
    var vel = vec3<f32>(0.0);
    let nc = P.n_cells;
    let rows = neighbour_rows(gc);
    for (var zv = rows.zlo; zv <= rows.zhi; zv++) {
        let z = real_index(zv, P.dims_z);
        for (var yv = rows.ylo; yv <= rows.yhi; yv++) {
            let y = real_index(yv, P.dims_y);
            let sh_y = f32(i32(gc.y) - yv) * P.cell;
            let sh_z = f32(i32(gc.z) - zv) * P.cell;
            let row = P.dims_x * (y + P.dims_y * z);
            for (var k = 0u; k < 3u; k++) {
                let xr = x_run(gc.x, k);
                if (!xr.ok) {
                    continue;
                }
                let pa = vec4<f32>(go.x, go.y + sh_y, go.z + sh_z, f32(gc.x) + xr.sx);
                let lo = begin[nc + row + xr.x0];
                let hi = begin[nc + row + xr.x1 + 1u];
                for (var j = lo; j < hi; j++) {
                    let dr4 = separation(pa, posc[j]);
                    if (dr4.w >= P.four_h2) {
                        continue;
                    }
                    let dr = array<f32, 3>(dr4.x, dr4.y, dr4.z);
                    let w = kernel_w(dr4.w);
                    let fac = kernel_fac(dr4.w);
                    let vol = mass / velrho[j].w;
                    let vw = vol * w;
                    m[0][0] += vw;
                    rhs[0] += mass * w;
                    vel += vw * velrho[j].xyz;
                    for (var col = 0u; col < na; col++) {
                        m[0][col + 1u] -= vw * dr[mdbc_axis(col)] / h;
                    }
                    for (var r = 0u; r < na; r++) {
                        let gh = fac * dr[mdbc_axis(r)] * h;
                        m[r + 1u][0] += vol * gh;
                        rhs[r + 1u] += mass * gh;
                        for (var col = 0u; col < na; col++) {
                            m[r + 1u][col + 1u] -= vol * gh * dr[mdbc_axis(col)] / h;
                        }
                    }
                }
            }
        }
    }
    if (m[0][0] <= 0.0) {
        velrho[i].w = P.rho0;
        if (WALL_VEL) {
            mdbc2_vel[i] = wall_viscous_velocity(g, v_wall, vec3<f32>(0.0), false);
        }
        return;
    }
    if (MDBC2) {
        velrho[i].w = mdbc2_density(m, rhs, na + 1u, g);
        if (WALL_VEL) {
            mdbc2_vel[i] = wall_viscous_velocity(g, v_wall, vel / m[0][0], true);
        }
        return;
    }
    let sol = solve(m, rhs, na + 1u);
    var rho = rhs[0] / m[0][0];
    if (abs(sol.det) >= 1e-3) {
        rho = sol.x[0];
        for (var col = 0u; col < na; col++) {
            rho -= sol.x[col + 1u] * g[mdbc_axis(col)] / h;
        }
    }
    // Never below ρ0, as the CPU's density_at_ghost.
    velrho[i].w = max(rho, P.rho0);
}

// Particle shifting (surfzone_engine::sph::shifting): 1 none next to walls, 2 none next to
// fixed walls, 3 full; ShiftTFS (0: no free-surface detection).
override SHIFT: u32 = 0u;
override SHIFT_TFS: f32 = 0.0;

// Each fluid particle's concentration gradient Σ V_b ∇W_ab and shift weight |v| · (∇·r − T)/
// (dim − T) (0 below T, or next to the walls its mode ignores), as the CPU's
// sph::shifting::gather. Run before the evaluation that finishes a step.
@compute @workgroup_size(128)
fn shifting(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n || i < S.n_bound) {
        return;
    }
    let pa0 = posc[i];
    let own = cell_coords(cell[i]);
    let nc = P.n_cells;
    var grad = vec3<f32>(0.0);
    var divr = 0.0;
    var blocked = false;
    let rows = neighbour_rows(own);
    for (var zv = rows.zlo; zv <= rows.zhi; zv++) {
        let z = real_index(zv, P.dims_z);
        for (var yv = rows.ylo; yv <= rows.yhi; yv++) {
            let y = real_index(yv, P.dims_y);
            let sh_y = f32(i32(own.y) - yv) * P.cell;
            let sh_z = f32(i32(own.z) - zv) * P.cell;
            let row = P.dims_x * (y + P.dims_y * z);
            for (var k = 0u; k < 3u; k++) {
                let xr = x_run(own.x, k);
                if (!xr.ok) {
                    continue;
                }
                let pa = vec4<f32>(pa0.x, pa0.y + sh_y, pa0.z + sh_z, pa0.w + xr.sx);
                let first = row + xr.x0;
                let last = row + xr.x1;
                for (var b = begin[first]; b < begin[last + 1u]; b++) {
                    let dr = separation(pa, posc[b]);
                    if (dr.w >= P.four_h2) {
                        continue;
                    }
                    if (SHIFT == 1u || (SHIFT == 2u && kind_of(ident[b].y) == KIND_FIXED)) {
                        blocked = true;
                        continue;
                    }
                    if (dr.w < 1e-18) {
                        continue;
                    }
                    let f = kernel_fac(dr.w) * P.mass_b / velrho[b].w;
                    grad += f * dr.xyz;
                    divr -= f * dr.w;
                }
                for (var b = begin[nc + first]; b < begin[nc + last + 1u]; b++) {
                    let dr = separation(pa, posc[b]);
                    if (dr.w >= P.four_h2 || dr.w < 1e-18) {
                        continue;
                    }
                    let f = kernel_fac(dr.w) * P.mass_f / velrho[b].w;
                    grad += f * dr.xyz;
                    divr -= f * dr.w;
                }
            }
        }
    }
    var weight = 0.0;
    if (!blocked) {
        var surface = 1.0;
        if (SHIFT_TFS > 0.0) {
            let dim = select(2.0, 3.0, D3);
            surface = select((divr - SHIFT_TFS) / (dim - SHIFT_TFS), 0.0, divr < SHIFT_TFS);
        }
        let va = velrho[i];
        weight = sqrt(va.x * va.x + va.y * va.y + va.z * va.z) * surface;
    }
    shift[i] = vec4<f32>(grad, weight);
}

// mDBC2's no-penetration correction (surfzone_engine::sph::mdbc::no_penetration) of each fluid
// particle, from the first-layer walls (|g| < 1.75 dp) within 1.25 dp whose plane it is within
// 3/4 of |g| of: per axis, the mean over those walls of −f dv_c n̂_c² where dv_c n̂_c < 0, with
// f = 3 − 4 max(d/|g|, 1/4). Run before the evaluation that finishes a step.
@compute @workgroup_size(128)
fn no_penetration(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n || i < S.n_bound) {
        return;
    }
    let pa0 = posc[i];
    let va = velrho[i];
    let own = cell_coords(cell[i]);
    let reach2 = (1.25 * DP) * (1.25 * DP);
    let first_layer = 1.75 * DP;
    var sum = vec3<f32>(0.0);
    var count = vec3<f32>(0.0);
    let rows = neighbour_rows(own);
    for (var zv = rows.zlo; zv <= rows.zhi; zv++) {
        let z = real_index(zv, P.dims_z);
        for (var yv = rows.ylo; yv <= rows.yhi; yv++) {
            let y = real_index(yv, P.dims_y);
            let sh_y = f32(i32(own.y) - yv) * P.cell;
            let sh_z = f32(i32(own.z) - zv) * P.cell;
            let row = P.dims_x * (y + P.dims_y * z);
            for (var k = 0u; k < 3u; k++) {
                let xr = x_run(own.x, k);
                if (!xr.ok) {
                    continue;
                }
                let pa = vec4<f32>(pa0.x, pa0.y + sh_y, pa0.z + sh_z, pa0.w + xr.sx);
                let lo = begin[row + xr.x0];
                let hi = begin[row + xr.x1 + 1u];
                for (var b = lo; b < hi; b++) {
                    let dr = separation(pa, posc[b]);
                    if (dr.w >= reach2) {
                        continue;
                    }
                    let g = ghost[ident[b].x].xyz;
                    let len = sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
                    if (len == 0.0 || len >= first_layer) {
                        continue;
                    }
                    let nh = g / len;
                    let d = nh.x * dr.x + nh.y * dr.y + nh.z * dr.z;
                    if (d >= 0.75 * len) {
                        continue;
                    }
                    let f = 3.0 - 4.0 * max(d / len, 0.25);
                    let vb = velrho[b];
                    for (var a = 0u; a < 3u; a++) {
                        let dv = va[a] - vb[a];
                        if (abs(nh[a]) > 1e-3 && dv * nh[a] < 0.0) {
                            count[a] += 1.0;
                            sum[a] -= f * dv * nh[a] * nh[a];
                        }
                    }
                }
            }
        }
    }
    var out = vec4<f32>(0.0);
    for (var a = 0u; a < 3u; a++) {
        if (count[a] > 0.0) {
            out[a] = sum[a] / count[a];
            out.w = 1.0;
        }
    }
    mdbc2_vel[i] = out;
}
