// Exclusive prefix sum of `counts` into `begin` over n_bins = 2·n_cells + 1 entries, in three
// passes: each workgroup scans a chunk of 1024, one workgroup scans the chunk totals, and each
// chunk then adds its offset.

const CHUNK: u32 = 1024u;
var<workgroup> tmp: array<u32, 256>;

fn n_bins() -> u32 {
    return 2u * P.n_cells + 1u;
}

// The exclusive prefix of v over the workgroup's 256 invocations (Hillis–Steele).
fn scan_256(l: u32, v: u32) -> u32 {
    tmp[l] = v;
    workgroupBarrier();
    for (var d = 1u; d < 256u; d = d * 2u) {
        var add = 0u;
        if (l >= d) {
            add = tmp[l - d];
        }
        workgroupBarrier();
        tmp[l] = tmp[l] + add;
        workgroupBarrier();
    }
    let incl = tmp[l];
    workgroupBarrier();
    return incl - v;
}

@compute @workgroup_size(256)
fn scan_local(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let l = lid.x;
    let chunk = wid.x + wid.y * 65535u;
    let base = chunk * CHUNK + l * 4u;
    let n = n_bins();
    var v = vec4<u32>(0u);
    for (var q = 0u; q < 4u; q++) {
        if (base + q < n) {
            v[q] = atomicLoad(&counts[base + q]);
        }
    }
    let mine = v.x + v.y + v.z + v.w;
    let before = scan_256(l, mine);
    var run = before;
    for (var q = 0u; q < 4u; q++) {
        if (base + q < n) {
            begin[base + q] = run;
        }
        run += v[q];
    }
    if (l == 255u) {
        sums[chunk] = run;
    }
}

// One workgroup: each invocation scans a run of consecutive chunk totals.
@compute @workgroup_size(256)
fn scan_sums(@builtin(local_invocation_id) lid: vec3<u32>) {
    let l = lid.x;
    let nch = P.n_chunks;
    let per = (nch + 255u) / 256u;
    let lo = min(l * per, nch);
    let hi = min(lo + per, nch);
    var mine = 0u;
    for (var c = lo; c < hi; c++) {
        mine += sums[c];
    }
    var run = scan_256(l, mine);
    for (var c = lo; c < hi; c++) {
        let v = sums[c];
        sums[c] = run;
        run += v;
    }
}

@compute @workgroup_size(256)
fn scan_add(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let chunk = wid.x + wid.y * 65535u;
    let off = sums[chunk];
    let base = chunk * CHUNK + lid.x * 4u;
    let n = n_bins();
    for (var q = 0u; q < 4u; q++) {
        if (base + q < n) {
            begin[base + q] += off;
        }
    }
}
