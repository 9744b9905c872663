// Open boundary zones (`<inout>`): the device's side. The zones' rules run on the host
// (surfzone_engine::inout, the CPU backend's own code) over the particles these kernels read back
// and write again; removed particles leave at the next sort, which compacts the arrays.

// Per zone, two entries: (plane origin relative to the grid origin, lowest s selected) and
// (inward unit normal, highest s selected), s the signed distance from the plane.
@group(1) @binding(0) var<storage, read_write> zslab: array<vec4<f32>>;
// A particle read back or written again (layout::ZoneRec).
struct ZoneRec {
    posc: vec4<f32>,
    velrho: vec4<f32>,
    cell: u32,
    idx: u32,
    id: u32,
    code: u32,
}
@group(1) @binding(1) var<storage, read_write> zrec: array<ZoneRec>;
// [0]: records selected; [1]: records the host wrote for zone_apply.
@group(1) @binding(2) var<storage, read_write> zctl: array<atomic<u32>>;

// Set by the host in a written record's code: a new particle (its Verlet history starts now).
const ZONE_NEW: u32 = 0x80000000u;

// Every fluid and buffer particle between a zone's slab bounds, into zrec (in no particular
// order: the host sorts them).
@compute @workgroup_size(128)
fn zone_select(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let code = ident[i].y;
    if (!in_fluid_section(code)) {
        return;
    }
    let o = posc[i];
    let r = vec3<f32>(cell_coords(cell[i])) * P.cell + o.xyz;
    let zones = arrayLength(&zslab) / 2u;
    for (var k = 0u; k < zones; k++) {
        let a = zslab[2u * k];
        let b = zslab[2u * k + 1u];
        let s = dot(r - a.xyz, b.xyz);
        if (s >= a.w && s <= b.w) {
            let slot = atomicAdd(&zctl[0], 1u);
            zrec[slot] = ZoneRec(o, velrho[i], cell[i], i, ident[i].x, code);
            return;
        }
    }
}

// The host's records back into the arrays, each at its index.
@compute @workgroup_size(128)
fn zone_apply(@builtin(global_invocation_id) gid: vec3<u32>) {
    let j = index(gid);
    if (j >= atomicLoad(&zctl[1])) {
        return;
    }
    let w = zrec[j];
    let i = w.idx;
    posc[i] = w.posc;
    velrho[i] = w.velrho;
    cell[i] = w.cell;
    ident[i] = vec2<u32>(w.id, w.code & ~ZONE_NEW);
    if ((w.code & ZONE_NEW) != 0u) {
        prev[i] = w.velrho;
    }
}
