// Counting sort of the particles by (class, cell), deterministic: atomic counts per bin,
// exclusive prefix sum, scatter, then each bin put in particle-id order.

// Moves drifted offsets back into their cell, and gives each particle its bin.
@compute @workgroup_size(128)
fn bin_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let code = ident[i].y;
    let nc = P.n_cells;
    if (kind_of(code) == KIND_OUT) {
        keys[i] = 2u * nc;
        return;
    }
    var o = posc[i];
    let c = vec3<i32>(cell_coords(cell[i]));
    let shift = vec3<i32>(floor(o.xyz / P.cell));
    var nc3 = c + shift;
    var d = shift;
    let dims = vec3<i32>(i32(P.dims_x), i32(P.dims_y), i32(P.dims_z));
    // Fluid leaving through a periodic end enters through the other: the period is whole cells,
    // so its offset stays (boundaries stay where their motion puts them, as on the CPU).
    let wrap = (P.periodic.xyz != vec3<u32>(0u)) & vec3<bool>(in_fluid_section(code));
    nc3 = select(nc3, ((nc3 % dims) + dims) % dims, wrap);
    let outside = any(nc3 < vec3<i32>(0)) || any(nc3 >= dims);
    if (outside) {
        if (is_buffer(code)) {
            // A buffer particle outside the grid has left its zone: removed, not excluded.
            ident[i].y = (code & 0xffffff00u) | KIND_OUT;
            keys[i] = 2u * nc;
            return;
        }
        if (is_fluid(code)) {
            // Left the grid: removed, as a position exclusion.
            let slot = atomicAdd(&S.n_excluded, 1u);
            excluded[slot] = Excluded(ident[i].x, 0u, S.step, 0u, o, velrho[i], cell[i], 0u, 0u, 0u);
            ident[i].y = (code & 0xffffff00u) | KIND_OUT;
            keys[i] = 2u * nc;
            return;
        }
        // Boundaries never leave: clamped into the edge cell.
        nc3 = clamp(nc3, vec3<i32>(0), dims - vec3<i32>(1));
        d = nc3 - c;
    }
    o = vec4<f32>(o.xyz - vec3<f32>(d) * P.cell, f32(nc3.x));
    posc[i] = o;
    let lin = u32(nc3.x) + P.dims_x * (u32(nc3.y) + P.dims_y * u32(nc3.z));
    cell[i] = lin;
    if (in_fluid_section(code)) {
        keys[i] = nc + lin;
    } else {
        keys[i] = lin;
    }
}

@compute @workgroup_size(128)
fn count_bins(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    ranks[i] = atomicAdd(&counts[keys[i]], 1u);
}

@compute @workgroup_size(128)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = index(gid);
    if (i >= S.n) {
        return;
    }
    let k = keys[i];
    if (k < 2u * P.n_cells) {
        order[begin[k] + ranks[i]] = i;
    }
}

// One invocation per bin: insertion sort of its slots by particle id, so that the order does not
// depend on which invocation won an atomic.
@compute @workgroup_size(128)
fn sort_bins(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = index(gid);
    if (b >= 2u * P.n_cells) {
        return;
    }
    let lo = begin[b];
    let hi = begin[b + 1u];
    for (var s = lo + 1u; s < hi; s++) {
        let v = order[s];
        let id = ident[v].x;
        var t = s;
        loop {
            if (t <= lo) {
                break;
            }
            let u = order[t - 1u];
            if (ident[u].x <= id) {
                break;
            }
            order[t] = u;
            t--;
        }
        order[t] = v;
    }
}

// The kept particles in sorted order, into the second set of arrays.
@compute @workgroup_size(128)
fn gather_pos(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = index(gid);
    let kept = begin[2u * P.n_cells];
    if (s >= kept) {
        return;
    }
    let j = order[s];
    posc_b[s] = posc[j];
    cell_b[s] = cell[j];
    velrho_b[s] = velrho[j];
}

// The gather in two passes (positions, cells, velocities; then ids and the previous state), so
// that each binds at most 8 storage buffers.
@compute @workgroup_size(128)
fn gather_rest(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = index(gid);
    let kept = begin[2u * P.n_cells];
    if (s >= kept) {
        return;
    }
    let j = order[s];
    ident_b[s] = ident[j];
    prev_b[s] = prev[j];
}

@compute @workgroup_size(1)
fn set_count() {
    S.n = begin[2u * P.n_cells];
    S.n_bound = begin[P.n_cells];
}

@compute @workgroup_size(128)
fn clear_counts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = index(gid);
    if (b < 2u * P.n_cells + 1u) {
        atomicStore(&counts[b], 0u);
    }
}

@compute @workgroup_size(128)
fn copy_back_pos(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = index(gid);
    if (s >= begin[2u * P.n_cells]) {
        return;
    }
    posc[s] = posc_b[s];
    cell[s] = cell_b[s];
    velrho[s] = velrho_b[s];
}

// The copy back in two passes, as the gather.
@compute @workgroup_size(128)
fn copy_back_rest(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = index(gid);
    if (s >= begin[2u * P.n_cells]) {
        return;
    }
    ident[s] = ident_b[s];
    prev[s] = prev_b[s];
}
