// The time step from the maxima of the force evaluation (Monaghan & Kos 1999, DualSPHysics's
// form): dt = CFL · min(sqrt(h/|a|max), h / (max(c0, 10|v|max) + h·ViscDt_max)).
// Two passes: GROUPS workgroups reduce strided slices to partial maxima, then one workgroup
// reduces those and applies the rule. GROUPS covers the particles once, up to 256 (the
// partials' length): a small scene dispatches a few groups instead of 256 mostly idle ones,
// each paying its barriers (the maximum does not depend on how the slices are cut).

// 0: Symplectic predictor (sets dt_p), 1: Symplectic corrector (dt_next = min(dt_p, dt_c),
// records the step), 2: Verlet (the step's own dt, recorded).
override MODE: u32 = 0u;

override GROUPS: u32 = 256u;
var<workgroup> wmax: array<vec4<f32>, 256>;

fn tree_max(l: u32, v: vec4<f32>) -> vec4<f32> {
    wmax[l] = v;
    workgroupBarrier();
    for (var d = 128u; d > 0u; d = d / 2u) {
        if (l < d) {
            wmax[l] = max(wmax[l], wmax[l + d]);
        }
        workgroupBarrier();
    }
    return wmax[0];
}

@compute @workgroup_size(256)
fn reduce_partial(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let l = lid.x;
    var m = vec4<f32>(0.0);
    let n = S.n;
    for (var i = wid.x * 256u + l; i < n; i += GROUPS * 256u) {
        m = max(m, acered[2u * i + 1u]);
    }
    let r = tree_max(l, m);
    if (l == 0u) {
        partials[wid.x] = r;
    }
}

fn dt_rule(m: vec4<f32>) -> f32 {
    if (P.dt_fixed > 0.0) {
        return P.dt_fixed;
    }
    let ace_max = sqrt(m.y);
    let vel_max = sqrt(m.z);
    var dt_force = 3.4e38;
    if (ace_max > 0.0) {
        dt_force = sqrt(P.h / ace_max);
    }
    let dt_cv = P.h / (max(P.c0, 10.0 * vel_max) + P.h * m.x);
    var dt = P.cfl * min(dt_force, dt_cv);
    if (dt < P.dt_min) {
        dt = P.dt_min;
        S.raised += 1u;
    }
    return dt;
}

@compute @workgroup_size(256)
fn reduce_dt(@builtin(local_invocation_id) lid: vec3<u32>) {
    let l = lid.x;
    let r = tree_max(l, select(vec4<f32>(0.0), partials[l], l < GROUPS));
    if (l != 0u) {
        return;
    }
    let dt = dt_rule(r);
    if (MODE == 0u) {
        S.dt_p = dt;
        return;
    }
    var used = S.dt;
    if (MODE == 1u) {
        S.dt_next = min(S.dt_p, dt);
    } else {
        used = dt;
        S.dt = dt;
        S.dt_next = dt;
    }
    records[S.k] = vec2<u32>(bitcast<u32>(used), S.raised);
}
