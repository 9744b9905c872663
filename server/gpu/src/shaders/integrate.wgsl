// Time integration on cell-relative positions (the same schemes as
// surfzone_engine::sph::integrator): fluid moves; boundaries integrate density only, clamped at
// ρ0 (DBC). Offsets may leave their cell during a step; the next sort moves them back.

// Which motion `apply_motion` makes, from the body's motion table (see layout::Motion):
// 0 the Symplectic predictor's half step, t → t + dt/2; 1 the rest of a Symplectic step,
// t + dt/2 → t + dt; 2 the placement at the start of the run (the table's first sample);
// 3 a whole Verlet step, t → t + dt. t is the batch's clock S.t_batch.
override MOTION_AT: u32 = 0u;
// Verlet's periodic Euler step is decided on the device from the step count.
// Particle shifting (`shifting` in forces.wgsl) in the corrector and Verlet: the shift
// ShiftCoef · h · dt · weight · ∇C, each component within ±0.1 dp.
override SHIFT_ON: bool = false;
override SHIFT_A: f32 = 0.0;
override SHIFT_CAP: f32 = 0.0;

fn shift_of(i: u32, dt: f32) -> vec3<f32> {
    if (!SHIFT_ON) {
        return vec3<f32>(0.0);
    }
    let s = shift[i];
    if (s.w == 0.0) {
        return vec3<f32>(0.0);
    }
    return clamp(s.xyz * (SHIFT_A * dt * s.w), vec3<f32>(-SHIFT_CAP), vec3<f32>(SHIFT_CAP));
}

// mDBC2's no-penetration correction (`no_penetration` in forces.wgsl) in the corrector and Verlet.
override NOPEN: bool = false;

// The no-penetration correction as sph::integrator applies it: along each axis with a change
// s, the new velocity is base + s and that axis's displacement the new velocity times dt.
// Returns the velocity (xyz) in [0] and the displacement in [1].
fn no_penetration_fix(i: u32, base: vec3<f32>, v_in: vec3<f32>, dpos_in: vec3<f32>, dt: f32) -> array<vec3<f32>, 2> {
    var v = v_in;
    var dpos = dpos_in;
    let s = mdbc2_vel[i];
    if (s.w != 0.0) {
        for (var a = 0u; a < 3u; a++) {
            if (s[a] != 0.0) {
                v[a] = base[a] + s[a];
                dpos[a] = v[a] * dt;
            }
        }
    }
    return array<vec3<f32>, 2>(v, dpos);
}

@compute @workgroup_size(128)
fn save(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    pre[2u * i] = posc[i];
    pre[2u * i + 1u] = velrho[i];
}

@compute @workgroup_size(128)
fn predictor(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    // Buffer particles: their zone moves them and sets their velocity and density.
    if (i >= S.n || is_buffer(ident[i].y)) {
        return;
    }
    let half = 0.5 * S.dt;
    let d = acered[2u * i];
    let pv = pre[2u * i + 1u];
    let rho = pv.w + half * d.w;
    if (i >= S.n_bound) {
        let pp = pre[2u * i];
        velrho[i] = vec4<f32>(pv.xyz + half * d.xyz, rho);
        posc[i] = vec4<f32>(pp.xyz + pv.xyz * half, pp.w);
    } else {
        velrho[i].w = max(rho, P.rho0);
    }
}

@compute @workgroup_size(128)
fn corrector(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    // Buffer particles: their zone moves them and sets their velocity and density.
    if (i >= S.n || is_buffer(ident[i].y)) {
        return;
    }
    let dt = S.dt;
    let d = acered[2u * i];
    let pv = pre[2u * i + 1u];
    let eps = -(d.w / velrho[i].w) * dt;
    let rho = pv.w * (2.0 - eps) / (2.0 + eps);
    if (i >= S.n_bound) {
        let pp = pre[2u * i];
        var v = pv.xyz + dt * d.xyz;
        var dpos = (pv.xyz + v) * (0.5 * dt);
        if (NOPEN) {
            let fixed = no_penetration_fix(i, pv.xyz, v, dpos, dt);
            v = fixed[0];
            dpos = fixed[1];
        }
        posc[i] = vec4<f32>(pp.xyz + dpos + shift_of(i, dt), pp.w);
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
    // Buffer particles: their zone moves them and sets their velocity and density; their
    // history is that state, as the fluid's first step after crossing expects.
    if (is_buffer(ident[i].y)) {
        prev[i] = velrho[i];
        return;
    }
    let dt = S.dt;
    let euler = (S.step + 1u) % P.verlet_steps == 0u;
    let d = acered[2u * i];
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
        var v = nv.xyz;
        var dpos = cur.xyz * dt + d.xyz * (0.5 * dt * dt);
        if (NOPEN) {
            let fixed = no_penetration_fix(i, cur.xyz, v, dpos, dt);
            v = fixed[0];
            dpos = fixed[1];
        }
        posc[i] = vec4<f32>(p.xyz + dpos + shift_of(i, dt), p.w);
        prev[i] = cur;
        velrho[i] = vec4<f32>(v, nv.w);
    } else {
        prev[i].w = cur.w;
        velrho[i].w = max(nv.w, P.rho0);
    }
}

// A body's displacement since the batch began and velocity at time t into the batch, linear
// between the samples of its table.
fn body_at(body: u32, t: f32) -> array<vec3<f32>, 2> {
    let tau = motion[0].delta.x;
    let samples = u32(motion[0].delta.y);
    let u = max(t / tau, 0.0);
    let k = min(u32(floor(u)), samples - 2u);
    let f = min(u - f32(k), 1.0);
    let a = motion[1u + body * samples + k];
    let b = motion[2u + body * samples + k];
    return array<vec3<f32>, 2>(mix(a.delta.xyz, b.delta.xyz, f), mix(a.vel.xyz, b.vel.xyz, f));
}

// Prescribed bodies: moved by their displacement (a flap: turned by its angle) over the
// interval MOTION_AT names, and given their velocity at its end.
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
    let samples = u32(motion[0].delta.y);
    let t = S.t_batch;
    var t_from = t;
    var t_to = t + S.dt;
    if (MOTION_AT == 0u) {
        t_to = t + 0.5 * S.dt;
    } else if (MOTION_AT == 1u) {
        t_from = t + 0.5 * S.dt;
    } else if (MOTION_AT == 2u) {
        t_to = t;
    }
    for (var m = 0u; m < P.n_motion; m++) {
        if (u32(motion[1u + m * samples].delta.w) != mk) {
            continue;
        }
        let end = body_at(m, t_to);
        var delta = end[0] - body_at(m, t_from)[0];
        if (MOTION_AT == 2u) {
            delta = end[0];
        }
        let hinge = motion[1u + P.n_motion * samples + 2u * m].delta;
        if (hinge.w > 0.5) {
            // A flap: turned by delta.x about its hinge axis, velocity ω × r (Rodrigues).
            let axis = motion[2u + P.n_motion * samples + 2u * m].delta.xyz;
            let r = vec3<f32>(cell_coords(cell[i])) * P.cell + posc[i].xyz - hinge.xyz;
            let c = cos(delta.x);
            let s = sin(delta.x);
            let rr = r * c + cross(axis, r) * s + axis * dot(axis, r) * (1.0 - c);
            posc[i] = vec4<f32>(posc[i].xyz + (rr - r), posc[i].w);
            velrho[i] = vec4<f32>(end[1].x * cross(axis, rr), velrho[i].w);
            // mDBC: the ghost vector turns with the flap (one entry with DBC, all zero).
            let id = ident[i].x;
            if (id < arrayLength(&ghost)) {
                let q = ghost[id].xyz;
                ghost[id] = vec4<f32>(q * c + cross(axis, q) * s + axis * dot(axis, q) * (1.0 - c), 0.0);
            }
        } else {
            posc[i] = vec4<f32>(posc[i].xyz + delta, posc[i].w);
            velrho[i] = vec4<f32>(end[1], velrho[i].w);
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
    let free = P.periodic.xyz == vec3<u32>(0u);
    if (any(((r < vec3<f32>(0.0)) | (r > P.dom_hi.xyz)) & free)) {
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

// Damping zones (surfzone_engine::damping, its CPU twin): how far into zone z the point r
// (relative to the grid origin) is, 0 to 1.
fn damp_ramp(pen: f32, gap: f32, over: f32) -> f32 {
    if (pen <= 0.0 || pen > gap + over) {
        return 0.0;
    }
    return min(pen / gap, 1.0);
}

fn in_quad(z: Damping, r: vec3<f32>) -> bool {
    if (r.z < z.c.x || r.z > z.c.y) {
        return false;
    }
    let q = array<vec2<f32>, 4>(z.quad[0].xy, z.quad[0].zw, z.quad[1].xy, z.quad[1].zw);
    var inside = false;
    for (var i = 0u; i < 4u; i++) {
        let a = q[i];
        let b = q[(i + 1u) % 4u];
        if ((a.y > r.y) != (b.y > r.y) && r.x < a.x + (r.y - a.y) * (b.x - a.x) / (b.y - a.y)) {
            inside = !inside;
        }
    }
    return inside;
}

fn damp_fdis(z: Damping, r: vec3<f32>) -> f32 {
    if (z.kind == 0u) {
        if (z.b.w > 0.5 && !in_quad(z, r)) {
            return 0.0;
        }
        return damp_ramp(dot(r - z.a.xyz, z.b.xyz), z.a.w, z.overlimit);
    }
    if (z.kind == 1u) {
        var f = 0.0;
        for (var a = 0u; a < 3u; a++) {
            if ((z.faces & (1u << (2u * a))) != 0u) {
                f = max(f, damp_ramp(z.a[a] - r[a], z.a[a] - z.c[a], z.overlimit));
            }
            if ((z.faces & (1u << (2u * a + 1u))) != 0u) {
                f = max(f, damp_ramp(r[a] - z.b[a], z.d[a] - z.b[a], z.overlimit));
            }
        }
        return f;
    }
    let rel = r - z.a.xyz;
    let radial = length(rel - z.b.xyz * dot(rel, z.b.xyz));
    return damp_ramp(radial - z.c.x, z.c.y - z.c.x, z.overlimit);
}

// After the step: v ← v · max(0, 1 − dt·redumax·fdis²·factor), zone after zone, fluid only.
@compute @workgroup_size(128)
fn damp(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n || i < S.n_bound || !is_fluid(ident[i].y)) {
        return;
    }
    let r = vec3<f32>(cell_coords(cell[i])) * P.cell + posc[i].xyz;
    var v = velrho[i].xyz;
    for (var k = 0u; k < P.n_damping; k++) {
        let z = damping[k];
        let f = damp_fdis(z, r);
        if (f > 0.0) {
            v = v * max(vec3<f32>(1.0) - z.factor.xyz * (S.dt * z.redumax * f * f), vec3<f32>(0.0));
        }
    }
    velrho[i] = vec4<f32>(v, velrho[i].w);
}

@compute @workgroup_size(1)
fn end_step() {
    S.k += 1u;
    S.step += 1u;
    S.t_batch += S.dt;
    S.dt = S.dt_next;
}
