// One force evaluation, gather-only: each invocation sums over the neighbours of its particle
// and writes only that particle's derivatives. The same pair terms as the CPU backend
// (surfzone_engine::sph::interaction), in the same f32 arithmetic.

override D3: bool = false;
// 0: Wendland C2, 1: cubic spline.
override KERNEL: u32 = 0u;
override LAM: bool = false;
// 0 none, 1 Molteni, 2 Fourtakas, 3 Fourtakas full.
override DDT: u32 = 0u;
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

struct Acc {
    a: vec4<f32>,
    viscdt: f32,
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
        let rhob = vb.w;
        let invb = 1.0 / rhob;
        let qb = pressure(rhob) / rhob;
        let p_vpm = -(qa * invb + qb * inva) * mb;
        var ax = p_vpm * frx;
        var ay = p_vpm * fry;
        var az = p_vpm * frz;
        var arho = mb * (dvx * frx + dvy * fry + dvz * frz);
        let inv_r2 = 1.0 / (rr2 + P.eta2);
        let dot = dvx * drx + dvy * dry + dvz * drz;
        let dot_rr2 = dot * inv_r2;
        let rfr = fac * rr2;
        if (LAM) {
            let lam = mb * 4.0 * visco * rfr * inv_r2 / (va.w + rhob);
            ax += lam * dvx;
            ay += lam * dvy;
            az += lam * dvz;
        } else if (dot < 0.0) {
            let pi = -visco * P.c0 * P.h * dot_rr2 * 2.0 / (va.w + rhob) * mb;
            ax -= pi * frx;
            ay -= pi * fry;
            az -= pi * frz;
        }
        if (DDT != 0u && (fluid_b || DDT == 3u)) {
            var hyd = 0.0;
            if (DDT >= 2u) {
                hyd = P.rho0 * hydrostatic_ratio_m1(P.ddt_gz * drz);
            }
            let drho = va.w - rhob + hyd;
            arho += P.ddt_coef * drho * rfr * inv_r2 * (mb * invb);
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
    var acc = Acc(vec4<f32>(0.0), 0.0);
    var arho_b = 0.0;
    var inva = 0.0;
    var qa = 0.0;
    if (fluid) {
        inva = 1.0 / va.w;
        qa = pressure(va.w) / va.w;
    }
    let x0 = select(own.x - 1u, 0u, own.x == 0u);
    let x1 = min(own.x + 1u, P.dims_x - 1u);
    var ylo = 0u;
    var yhi = 0u;
    if (D3) {
        ylo = select(own.y - 1u, 0u, own.y == 0u);
        yhi = min(own.y + 1u, P.dims_y - 1u);
    }
    let zlo = select(own.z - 1u, 0u, own.z == 0u);
    let zhi = min(own.z + 1u, P.dims_z - 1u);
    for (var z = zlo; z <= zhi; z++) {
        for (var y = ylo; y <= yhi; y++) {
            let sh_y = (f32(own.y) - f32(y)) * P.cell;
            let sh_z = (f32(own.z) - f32(z)) * P.cell;
            let pa = vec4<f32>(pa0.x, pa0.y + sh_y, pa0.z + sh_z, pa0.w);
            let row = P.dims_x * (y + P.dims_y * z);
            let first = row + x0;
            let last = row + x1;
            if (fluid) {
                acc = fluid_pairs(pa, va, qa, inva, begin[nc + first], begin[nc + last + 1u], true, acc);
                acc = fluid_pairs(pa, va, qa, inva, begin[first], begin[last + 1u], false, acc);
            } else {
                arho_b = boundary_pairs(pa, va, begin[nc + first], begin[nc + last + 1u], arho_b);
            }
        }
    }
    if (fluid) {
        let a = acc.a + vec4<f32>(P.gravity.xyz, 0.0);
        ace[i] = a;
        red[i] = vec4<f32>(acc.viscdt, dot(a.xyz, a.xyz), dot(va.xyz, va.xyz), 0.0);
    } else {
        ace[i] = vec4<f32>(0.0, 0.0, 0.0, arho_b);
        var v2 = 0.0;
        if (DT_ALL) {
            v2 = dot(va.xyz, va.xyz);
        }
        red[i] = vec4<f32>(0.0, 0.0, v2, 0.0);
    }
}
