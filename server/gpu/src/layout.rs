//! The host mirrors of the WGSL structs in `shaders/common.wgsl` (same field order and padding).

use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Params {
    pub n_cap: u32,
    pub dims_x: u32,
    pub dims_y: u32,
    pub dims_z: u32,
    pub n_cells: u32,
    pub n_motion: u32,
    pub verlet_steps: u32,
    pub n_chunks: u32,
    pub cell: f32,
    pub h: f32,
    pub eta2: f32,
    pub four_h2: f32,
    pub mass_f: f32,
    pub mass_b: f32,
    pub c0: f32,
    pub visco: f32,
    pub visco_b: f32,
    pub ddt_coef: f32,
    pub rho0: f32,
    pub ddt_gz: f32,
    pub gravity: [f32; 4],
    pub inv_gamma: f32,
    pub eos_b: f32,
    pub gamma: f32,
    pub cfl: f32,
    pub dt_min: f32,
    pub dt_fixed: f32,
    pub rhop_min: f32,
    pub rhop_max: f32,
    pub kernel_ad: f32,
    pub kernel_inv_h: f32,
    pub kernel_bwen: f32,
    /// Damping zones in the `damping` buffer.
    pub n_damping: u32,
    pub dom_hi: [f32; 4],
    /// Which axes are periodic (x, y, z: 1; w unused).
    pub periodic: [u32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct State {
    pub n: u32,
    pub n_bound: u32,
    pub step: u32,
    pub k: u32,
    pub dt: f32,
    pub dt_next: f32,
    pub dt_p: f32,
    pub raised: u32,
    pub n_excluded: u32,
    pub n_nonfinite: u32,
    pub first_bad_idp: u32,
    /// Simulated time since the batch began (the moving bodies' clock).
    pub t_batch: f32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Excluded {
    pub idp: u32,
    pub reason: u32,
    pub step: u32,
    pub pad: u32,
    pub posc: [f32; 4],
    pub velrho: [f32; 4],
    pub cell: u32,
    pub pad1: [u32; 3],
}

/// One sample of a prescribed body's motion table: displacement since the batch began (xyz;
/// w: the body's mk) and velocity, at time `k·tau` into the batch. Entry 0 of the table is a
/// header instead: delta = (tau, samples per body, 0, 0).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Motion {
    pub delta: [f32; 4],
    pub vel: [f32; 4],
}

/// A damping zone (surfzone_engine::zones::damping), positions relative to the grid origin:
/// kind 0 plane (a: origin, w width; b: unit normal, w 1 with a prism domain; c: zmin, zmax;
/// quad: its x–y corners), 1 box (a, b: inner min, max; c, d: outer min, max; `faces` bits
/// −x +x −y +y −z +z), 2 cylinder (a: axis point; b: unit axis; c: rmin, rmax).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct Damping {
    pub kind: u32,
    pub faces: u32,
    pub redumax: f32,
    pub overlimit: f32,
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub c: [f32; 4],
    pub d: [f32; 4],
    pub factor: [f32; 4],
    pub quad: [[f32; 4]; 2],
}

/// Kind codes in the low byte of a particle's code (the mk sits above).
pub const KIND_OUT: u32 = 255;
/// Kind code of an open boundary zone's buffer particle (`Kind::Buffer`).
pub const KIND_BUFFER: u32 = 3;
/// Set in a [`ZoneRec`]'s code by the host for a particle it appends (`zone_apply` then starts
/// its Verlet history too); never stored in the particle arrays.
pub const ZONE_NEW: u32 = 1 << 31;

/// A particle as the open boundary zones read it back (`zone_select`) and write it again
/// (`zone_apply`): its state, its index in the arrays, id and code.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default, PartialEq)]
pub struct ZoneRec {
    pub posc: [f32; 4],
    pub velrho: [f32; 4],
    pub cell: u32,
    pub idx: u32,
    pub id: u32,
    pub code: u32,
}

/// A relaxation zone (surfzone_engine::zones::relaxation) for `relax.wgsl`, positions relative
/// to the grid origin. `kind` 0: waves (`a`: centre x, half width, swl z, depth; `b`: coefdir x,
/// coefdir z); 1: a uniform current (`e`: box centre, half width along `f`: the current's
/// unit direction; `r0`–`r2`: the inverse of the box's rotation, by rows; `pivot`, `corner`,
/// `size`: the rotation's pivot, the unturned box's corner and size). Both: `b.z` coefdt; `c`:
/// ψ, β, ramp (s), τ0 (the zone's time t − start at the batch's start); `d.x` duration (0: to the
/// end). `rterm` holds from `first` the `n_wave` wave terms (K, Ω, B, Φ at the batch's start),
/// then the `n_drift` drift terms (K, D), and from `speed_first` the `n_speed` speed entries
/// (τ, v).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct RelaxZone {
    pub kind: u32,
    pub first: u32,
    pub n_wave: u32,
    pub n_drift: u32,
    pub speed_first: u32,
    pub n_speed: u32,
    pub pad: [u32; 2],
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub c: [f32; 4],
    pub d: [f32; 4],
    pub e: [f32; 4],
    pub f: [f32; 4],
    pub r0: [f32; 4],
    pub r1: [f32; 4],
    pub r2: [f32; 4],
    pub pivot: [f32; 4],
    pub corner: [f32; 4],
    pub size: [f32; 4],
}
