// Relaxation zones (`<relaxationzones>`): the device's twin of surfzone_engine::zones::relaxation.
// After the step (and the damping), each fluid particle's velocity in a zone is blended toward
// the zone's target: v_c ← f_c v_T,c + (1 − f_c) v_c, f_c = C_c · F(s).

// layout::RelaxZone.
struct RelaxZone {
    kind: u32,
    first: u32,
    n_wave: u32,
    n_drift: u32,
    speed_first: u32,
    n_speed: u32,
    pad0: u32,
    pad1: u32,
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    d: vec4<f32>,
    e: vec4<f32>,
    f: vec4<f32>,
    r0: vec4<f32>,
    r1: vec4<f32>,
    r2: vec4<f32>,
    pivot: vec4<f32>,
    corner: vec4<f32>,
    size: vec4<f32>,
}

@group(1) @binding(0) var<storage, read_write> rzone: array<RelaxZone>;
// Wave terms (K, Ω, B, Φ), drift terms (K, D, 0, 0) and speed entries (τ, v, 0, 0).
@group(1) @binding(1) var<storage, read_write> rterm: array<vec4<f32>>;

// F(s) = [tanh((s + ψ)β) − tanh((s − ψ)β) − F₁] / [2 tanh(ψβ) − F₁], 0 outside [−1, 1].
fn rz_weight(psi: f32, beta: f32, s: f32) -> f32 {
    if (s < -1.0 || s > 1.0) {
        return 0.0;
    }
    let f1 = tanh((1.0 + psi) * beta) - tanh((1.0 - psi) * beta);
    let top = tanh((s + psi) * beta) - tanh((s - psi) * beta) - f1;
    return clamp(top / (2.0 * tanh(psi * beta) - f1), 0.0, 1.0);
}

// The wavemakers' ramp R(s) = 6s² − 8s³ + 3s⁴ over `ramp` seconds.
fn rz_ramp(tau: f32, ramp: f32) -> f32 {
    if (ramp > 0.0 && tau < ramp) {
        let s = max(tau / ramp, 0.0);
        return s * s * (6.0 - 8.0 * s + 3.0 * s * s);
    }
    return 1.0;
}

// The speed table's value at τ, linear between entries, held at its ends.
fn rz_speed(z: RelaxZone, tau: f32) -> f32 {
    let a = z.speed_first;
    let n = z.n_speed;
    if (n == 1u || tau <= rterm[a].x) {
        return rterm[a].y;
    }
    for (var j = 1u; j < n; j++) {
        let q = rterm[a + j];
        if (tau < q.x) {
            let p = rterm[a + j - 1u];
            return p.y + (q.y - p.y) * (tau - p.x) / (q.x - p.x);
        }
    }
    return rterm[a + n - 1u].y;
}

@compute @workgroup_size(128)
fn relax(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n || i < S.n_bound || !is_fluid(ident[i].y)) {
        return;
    }
    let r = vec3<f32>(cell_coords(cell[i])) * P.cell + posc[i].xyz;
    // Time since the batch began, at the end of this step.
    let tb = S.t_batch + S.dt;
    var v = velrho[i].xyz;
    for (var k = 0u; k < arrayLength(&rzone); k++) {
        let z = rzone[k];
        let tau = z.c.w + tb;
        if (tau < 0.0 || (z.d.x > 0.0 && tau > z.d.x)) {
            continue;
        }
        var strength = 1.0;
        if (z.b.z > 0.0) {
            strength = min(1.0, z.b.z * S.dt);
        }
        if (z.kind == 0u) {
            let x = r.x - z.a.x;
            let f = rz_weight(z.c.x, z.c.y, x / z.a.y);
            if (f == 0.0) {
                continue;
            }
            let zd = r.z - z.a.z + z.a.w;
            var u = 0.0;
            var w = 0.0;
            for (var j = z.first; j < z.first + z.n_wave; j++) {
                let t = rterm[j];
                let th = t.x * x - t.y * tb - t.w;
                u += t.z * cosh(t.x * zd) * cos(th);
                w += t.z * sinh(t.x * zd) * sin(th);
            }
            for (var j = z.first + z.n_wave; j < z.first + z.n_wave + z.n_drift; j++) {
                let t = rterm[j];
                u -= t.y * cosh(t.x * zd);
            }
            let ramp = rz_ramp(tau, z.c.z);
            let cx = z.b.x * f * strength;
            let cz = z.b.y * f * strength;
            v.x = cx * u * ramp + (1.0 - cx) * v.x;
            v.z = cz * w * ramp + (1.0 - cz) * v.z;
        } else {
            let q = r - z.pivot.xyz;
            let l = vec3<f32>(dot(z.r0.xyz, q), dot(z.r1.xyz, q), dot(z.r2.xyz, q)) + z.pivot.xyz - z.corner.xyz;
            if (any(l <= vec3<f32>(0.0)) || any(l >= z.size.xyz)) {
                continue;
            }
            let f = rz_weight(z.c.x, z.c.y, dot(r - z.e.xyz, z.f.xyz) / z.e.w);
            if (f == 0.0) {
                continue;
            }
            let c = f * strength;
            v = c * z.f.xyz * rz_speed(z, tau) + (1.0 - c) * v;
        }
    }
    velrho[i] = vec4<f32>(v, velrho[i].w);
}
