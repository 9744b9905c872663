// Time integration on cell-relative positions (the same schemes as
// surfzone_engine::sph::integrator): fluid moves; boundaries integrate density only, clamped at
// ρ0 (DBC). Offsets may leave their cell during a step; the next sort moves them back.

// 0: the motion for the predictor's half step, 1: for the end of the step.
override MOTION_AT: u32 = 0u;
// Verlet's periodic Euler step is decided on the device from the step count.

@compute @workgroup_size(128)
fn save(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    pre_posc[i] = posc[i];
    pre_velrho[i] = velrho[i];
}

@compute @workgroup_size(128)
fn predictor(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let half = 0.5 * S.dt;
    let d = ace[i];
    let pv = pre_velrho[i];
    let rho = pv.w + half * d.w;
    if (i >= S.n_bound) {
        let pp = pre_posc[i];
        velrho[i] = vec4<f32>(pv.xyz + half * d.xyz, rho);
        posc[i] = vec4<f32>(pp.xyz + pv.xyz * half, pp.w);
    } else {
        velrho[i].w = max(rho, P.rho0);
    }
}

@compute @workgroup_size(128)
fn corrector(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let dt = S.dt;
    let d = ace[i];
    let pv = pre_velrho[i];
    let eps = -(d.w / velrho[i].w) * dt;
    let rho = pv.w * (2.0 - eps) / (2.0 + eps);
    if (i >= S.n_bound) {
        let pp = pre_posc[i];
        let v = pv.xyz + dt * d.xyz;
        posc[i] = vec4<f32>(pp.xyz + (pv.xyz + v) * (0.5 * dt), pp.w);
        velrho[i] = vec4<f32>(v, rho);
    } else {
        velrho[i].w = max(rho, P.rho0);
    }
}

@compute @workgroup_size(128)
fn verlet(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let dt = S.dt;
    let euler = (S.step + 1u) % P.verlet_steps == 0u;
    let d = ace[i];
    let cur = velrho[i];
    let old = prev[i];
    var nv: vec4<f32>;
    if (euler) {
        nv = vec4<f32>(cur.xyz + dt * d.xyz, cur.w + dt * d.w);
    } else {
        nv = vec4<f32>(old.xyz + 2.0 * dt * d.xyz, old.w + 2.0 * dt * d.w);
    }
    if (i >= S.n_bound) {
        let p = posc[i];
        posc[i] = vec4<f32>(p.xyz + cur.xyz * dt + d.xyz * (0.5 * dt * dt), p.w);
        prev[i] = cur;
        velrho[i] = nv;
    } else {
        prev[i].w = cur.w;
        velrho[i].w = max(nv.w, P.rho0);
    }
}

// Prescribed bodies: displacement since their last update and velocity now.
@compute @workgroup_size(128)
fn apply_motion(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n_bound) {
        return;
    }
    let code = ident[i].y;
    if (kind_of(code) != KIND_MOVING) {
        return;
    }
    let mk = code >> 8u;
    for (var m = 0u; m < P.n_motion; m++) {
        let e = motion[MOTION_AT * P.n_motion + m];
        if (u32(e.delta.w) == mk) {
            posc[i] = vec4<f32>(posc[i].xyz + e.delta.xyz, posc[i].w);
            velrho[i] = vec4<f32>(e.vel.xyz, velrho[i].w);
        }
    }
}

// Marks fluid leaving the domain or the density range (removed at the next sort) and counts
// non-finite values, which stop the run.
@compute @workgroup_size(128)
fn check(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let o = posc[i];
    let v = velrho[i];
    let id = ident[i];
    let ok = finite(o.x) && finite(o.y) && finite(o.z) && finite(v.x) && finite(v.y) && finite(v.z) && finite(v.w);
    if (!ok) {
        atomicAdd(&S.n_nonfinite, 1u);
        atomicMin(&S.first_bad_idp, id.x);
        return;
    }
    if (!is_fluid(id.y)) {
        return;
    }
    let c = vec3<f32>(cell_coords(cell[i]));
    let r = c * P.cell + o.xyz;
    var reason = 2u;
    if (any(r < vec3<f32>(0.0)) || any(r > P.dom_hi.xyz)) {
        reason = 0u;
    } else if (v.w < P.rhop_min || v.w > P.rhop_max) {
        reason = 1u;
    }
    if (reason < 2u) {
        let slot = atomicAdd(&S.n_excluded, 1u);
        excluded[slot] = Excluded(id.x, reason, S.step, 0u, o, v, cell[i], 0u, 0u, 0u);
        ident[i].y = (id.y & 0xffffff00u) | KIND_OUT;
    }
}

@compute @workgroup_size(1)
fn end_step() {
    S.k += 1u;
    S.step += 1u;
    S.dt = S.dt_next;
}
