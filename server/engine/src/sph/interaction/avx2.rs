//! The candidate screening with AVX2 intrinsics: the one place the engine uses `unsafe` (loads
//! and stores through pointers, always from slices whose length was checked).

use super::{CHUNK, NB_CAP, Neighbours};
use std::arch::x86_64::*;

/// For each 8-bit mask of kept lanes, the lanes to gather so the kept ones come first.
const PACK: [[i32; 8]; 256] = {
    let mut t = [[0i32; 8]; 256];
    let mut m = 0;
    while m < 256 {
        let (mut j, mut l) = (0, 0);
        while l < 8 {
            if m & (1 << l) != 0 {
                t[m][j] = l;
                j += 1;
            }
            l += 1;
        }
        m += 1;
    }
    t
};

/// Screens the candidates `cand` (x, y, z offsets and the cell's x index; sorted indices
/// from `start`) against particle `p` (the row's frame), appending those with
/// 1e-18 ≤ r² < 4h² to `nb` exactly as the scalar loop does: same r², same order.
/// Returns the new neighbour count.
///
/// # Safety
/// The CPU must have AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn screen_chunk<const D3: bool>(
    p: [f32; 4],
    cell: f32,
    four_h2: f32,
    cand: [&[f32]; 4],
    start: usize,
    nb: &mut Neighbours,
) -> usize {
    let [cx, cy, cz, cw] = cand;
    let len = cx.len();
    assert!(len <= CHUNK && cy.len() == len && cz.len() == len && cw.len() == len);
    assert!(nb.n + CHUNK <= NB_CAP, "room for a whole chunk");
    let mut n = nb.n;
    let (vpx, vpy, vpz, vpw) = (
        _mm256_set1_ps(p[0]),
        _mm256_set1_ps(p[1]),
        _mm256_set1_ps(p[2]),
        _mm256_set1_ps(p[3]),
    );
    let (vcell, vlo, vhi) = (_mm256_set1_ps(cell), _mm256_set1_ps(1e-18), _mm256_set1_ps(four_h2));
    let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let zero = _mm256_setzero_ps();
    let mut k = 0;
    while k + 8 <= len {
        // SAFETY (loads): k + 8 <= len, the length of every candidate slice.
        let (x, y, z, w) = unsafe {
            (
                _mm256_loadu_ps(cx.as_ptr().add(k)),
                _mm256_loadu_ps(cy.as_ptr().add(k)),
                _mm256_loadu_ps(cz.as_ptr().add(k)),
                _mm256_loadu_ps(cw.as_ptr().add(k)),
            )
        };
        let drx = _mm256_add_ps(_mm256_sub_ps(vpx, x), _mm256_mul_ps(_mm256_sub_ps(vpw, w), vcell));
        let dry = if D3 { _mm256_sub_ps(vpy, y) } else { zero };
        let drz = _mm256_sub_ps(vpz, z);
        let rr = if D3 {
            _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(drx, drx), _mm256_mul_ps(dry, dry)),
                _mm256_mul_ps(drz, drz),
            )
        } else {
            // The scalar loop adds dry² = 0 too: x + 0 = x, so the sum is the same.
            _mm256_add_ps(_mm256_mul_ps(drx, drx), _mm256_mul_ps(drz, drz))
        };
        let keep = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(rr, vlo),
            _mm256_cmp_ps::<_CMP_LT_OQ>(rr, vhi),
        );
        let mask = _mm256_movemask_ps(keep) as usize;
        if mask != 0 {
            // SAFETY (table load): PACK has 256 rows of 8 i32.
            let perm = unsafe { _mm256_loadu_si256(PACK[mask].as_ptr().cast()) };
            let idx = _mm256_add_epi32(_mm256_set1_epi32((start + k) as i32), iota);
            // SAFETY (stores): n + 8 <= nb.n + k + 8 <= nb.n + CHUNK <= NB_CAP, the length
            // of every neighbour array; lanes past the kept ones are overwritten later or
            // lie past the count.
            debug_assert!(n + 8 <= NB_CAP);
            unsafe {
                _mm256_storeu_si256(nb.b.as_mut_ptr().add(n).cast(), _mm256_permutevar8x32_epi32(idx, perm));
                _mm256_storeu_ps(nb.dr[0].as_mut_ptr().add(n), _mm256_permutevar8x32_ps(drx, perm));
                _mm256_storeu_ps(nb.dr[1].as_mut_ptr().add(n), _mm256_permutevar8x32_ps(dry, perm));
                _mm256_storeu_ps(nb.dr[2].as_mut_ptr().add(n), _mm256_permutevar8x32_ps(drz, perm));
                _mm256_storeu_ps(nb.rr2.as_mut_ptr().add(n), _mm256_permutevar8x32_ps(rr, perm));
            }
            n += mask.count_ones() as usize;
        }
        k += 8;
    }
    // The tail (fewer than 8), one candidate at a time with the same operations. Handing it
    // to `screen`'s two scalar passes instead was measured 2–7 % slower per particle-step
    // (21k dam break, 1 thread, best of 4 and of 6): a 2D row has about 13 candidates, so
    // the tail is a large share of the screening.
    let (lo, span) = (1e-18f32.to_bits(), four_h2.to_bits() - 1e-18f32.to_bits());
    while k < len {
        let drx = (p[0] - cx[k]) + (p[3] - cw[k]) * cell;
        let dry = if D3 { p[1] - cy[k] } else { 0.0 };
        let drz = p[2] - cz[k];
        let rr = drx * drx + dry * dry + drz * drz;
        if rr.to_bits().wrapping_sub(lo) < span {
            nb.b[n] = (start + k) as u32;
            nb.dr[0][n] = drx;
            nb.dr[1][n] = dry;
            nb.dr[2][n] = drz;
            nb.rr2[n] = rr;
            n += 1;
        }
        k += 1;
    }
    n
}

/// Fills `nb`'s v_a − v_b, ρ_b, P_b/ρ_b and 1/ρ_b for its first `np` neighbours (a whole
/// number of lane groups) with 8-lane gathers: the values the scalar loop copies.
///
/// # Safety
/// The CPU must have AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather<const D3: bool>(
    va: [f32; 3],
    velrho: &[[f32; 4]],
    pq: &[[f32; 2]],
    nb: &mut Neighbours,
    np: usize,
) {
    assert!(np.is_multiple_of(8) && np <= NB_CAP && pq.len() == velrho.len() && !velrho.is_empty());
    assert!(velrho.len() <= i32::MAX as usize / 4, "gather offsets fit in i32");
    // The gathers read through raw offsets, so every index is clamped to the last particle
    // (a no-op: the screening only keeps indices of particles).
    let last = _mm256_set1_epi32((velrho.len() - 1) as i32);
    let vr = velrho.as_ptr().cast::<f32>();
    let q = pq.as_ptr().cast::<f32>();
    let (vax, vay, vaz) = (_mm256_set1_ps(va[0]), _mm256_set1_ps(va[1]), _mm256_set1_ps(va[2]));
    for g in (0..np).step_by(8) {
        // SAFETY: g + 8 <= np <= NB_CAP; every b <= velrho.len() − 1 (clamped), so 4b + 3
        // and 2b + 1 are inside `velrho` and `pq`.
        unsafe {
            let b = _mm256_min_epu32(_mm256_loadu_si256(nb.b.as_ptr().add(g).cast()), last);
            let b4 = _mm256_slli_epi32::<2>(b);
            let b2 = _mm256_slli_epi32::<1>(b);
            let one = _mm256_set1_epi32(1);
            let vbx = _mm256_i32gather_ps::<4>(vr, b4);
            let vbz = _mm256_i32gather_ps::<4>(vr, _mm256_add_epi32(b4, _mm256_set1_epi32(2)));
            let rhob = _mm256_i32gather_ps::<4>(vr, _mm256_add_epi32(b4, _mm256_set1_epi32(3)));
            let qb = _mm256_i32gather_ps::<4>(q, b2);
            let invb = _mm256_i32gather_ps::<4>(q, _mm256_add_epi32(b2, one));
            _mm256_storeu_ps(nb.dv[0].as_mut_ptr().add(g), _mm256_sub_ps(vax, vbx));
            let dvy = if D3 {
                let vby = _mm256_i32gather_ps::<4>(vr, _mm256_add_epi32(b4, one));
                _mm256_sub_ps(vay, vby)
            } else {
                _mm256_setzero_ps()
            };
            _mm256_storeu_ps(nb.dv[1].as_mut_ptr().add(g), dvy);
            _mm256_storeu_ps(nb.dv[2].as_mut_ptr().add(g), _mm256_sub_ps(vaz, vbz));
            _mm256_storeu_ps(nb.rhob.as_mut_ptr().add(g), rhob);
            _mm256_storeu_ps(nb.qb.as_mut_ptr().add(g), qb);
            _mm256_storeu_ps(nb.invb.as_mut_ptr().add(g), invb);
        }
    }
}

/// Fourtakas's hydrostatic term ρ0 ((1 + ddt_gz Δz)^(1/γ) − 1) of `nb`'s first `np`
/// neighbours: 8 lanes of `hydrostatic_ratio_m1`'s series where all 8 are inside its
/// range, the scalar function otherwise; the same operations either way.
///
/// # Safety
/// The CPU must have AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn hydrostatic(rho0: f32, ddt_gz: f32, inv_gamma: f32, nb: &mut Neighbours, np: usize) {
    assert!(np.is_multiple_of(8) && np <= NB_CAP);
    let a = inv_gamma;
    let c2 = a * (a - 1.0) * 0.5;
    let c3 = c2 * (a - 2.0) / 3.0;
    let c4 = c3 * (a - 3.0) * 0.25;
    let (va, vc2, vc3, vc4) = (
        _mm256_set1_ps(a),
        _mm256_set1_ps(c2),
        _mm256_set1_ps(c3),
        _mm256_set1_ps(c4),
    );
    let (vgz, vrho0, lim) = (_mm256_set1_ps(ddt_gz), _mm256_set1_ps(rho0), _mm256_set1_ps(0.05));
    let abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff));
    for g in (0..np).step_by(8) {
        // SAFETY: g + 8 <= np <= NB_CAP.
        let dz = unsafe { _mm256_loadu_ps(nb.dr[2].as_ptr().add(g)) };
        let x = _mm256_mul_ps(vgz, dz);
        let small = _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_and_ps(x, abs_mask), lim);
        if _mm256_movemask_ps(small) == 0xff {
            let t = _mm256_add_ps(vc3, _mm256_mul_ps(x, vc4));
            let t = _mm256_add_ps(vc2, _mm256_mul_ps(x, t));
            let t = _mm256_add_ps(va, _mm256_mul_ps(x, t));
            let r = _mm256_mul_ps(vrho0, _mm256_mul_ps(x, t));
            // SAFETY: as the load.
            unsafe { _mm256_storeu_ps(nb.hyd.as_mut_ptr().add(g), r) };
        } else {
            for k in g..g + 8 {
                nb.hyd[k] = rho0 * super::hydrostatic_ratio_m1(ddt_gz * nb.dr[2][k], inv_gamma);
            }
        }
    }
}
