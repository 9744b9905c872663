// Shared by every surfzone kernel: the run's constants, the device state, and the buffers.
// One bind group holds them all; each kernel uses the ones it needs.

struct Params {
    n_cap: u32,
    dims_x: u32,
    dims_y: u32,
    dims_z: u32,
    n_cells: u32,
    n_motion: u32,
    verlet_steps: u32,
    n_chunks: u32,
    cell: f32,
    h: f32,
    eta2: f32,
    four_h2: f32,
    mass_f: f32,
    mass_b: f32,
    c0: f32,
    visco: f32,
    visco_b: f32,
    ddt_coef: f32,
    rho0: f32,
    ddt_gz: f32,
    gravity: vec4<f32>,
    inv_gamma: f32,
    eos_b: f32,
    gamma: f32,
    cfl: f32,
    dt_min: f32,
    // 0: variable time step.
    dt_fixed: f32,
    rhop_min: f32,
    rhop_max: f32,
    kernel_ad: f32,
    kernel_inv_h: f32,
    kernel_bwen: f32,
    n_damping: u32,
    // The simulation domain relative to the grid origin (fluid outside is excluded).
    dom_hi: vec4<f32>,
    // Which axes are periodic (x, y, z: 1), the grid a whole number of cells along each.
    periodic: vec4<u32>,
}

// The device-side state of a run, read back after each batch of steps.
struct State {
    // Particles in the arrays (before a sort: with those marked out; after: kept).
    n: u32,
    n_bound: u32,
    // Steps completed in the whole run, and in the current batch.
    step: u32,
    k: u32,
    dt: f32,
    dt_next: f32,
    dt_p: f32,
    raised: u32,
    n_excluded: atomic<u32>,
    n_nonfinite: atomic<u32>,
    first_bad_idp: atomic<u32>,
    // Simulated time since the batch began (the moving bodies' clock).
    t_batch: f32,
}

// A fluid particle leaving the run: reason 0 position, 1 density.
struct Excluded {
    idp: u32,
    reason: u32,
    step: u32,
    pad: u32,
    posc: vec4<f32>,
    velrho: vec4<f32>,
    cell: u32,
    pad1: u32,
    pad2: u32,
    pad3: u32,
}

// A moving body's displacement since its last update (w: its mk) and velocity, for the
// predictor (first n_motion entries) and the end of the step (next n_motion).
struct Motion {
    delta: vec4<f32>,
    vel: vec4<f32>,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read_write> S: State;
// Offset from the corner of the particle's cell (w: the cell's x index as f32).
@group(0) @binding(2) var<storage, read_write> posc: array<vec4<f32>>;
// Linear cell index (of the last sort: offsets drift out of it until the next).
@group(0) @binding(3) var<storage, read_write> cell: array<u32>;
@group(0) @binding(4) var<storage, read_write> velrho: array<vec4<f32>>;
// Particle id and code (kind in bits 0-7, mk in bits 8-23).
@group(0) @binding(5) var<storage, read_write> ident: array<vec2<u32>>;
// Velocity and density of the previous step (Verlet).
@group(0) @binding(6) var<storage, read_write> prev: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> posc_b: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> cell_b: array<u32>;
@group(0) @binding(9) var<storage, read_write> velrho_b: array<vec4<f32>>;
@group(0) @binding(10) var<storage, read_write> ident_b: array<vec2<u32>>;
@group(0) @binding(11) var<storage, read_write> prev_b: array<vec4<f32>>;
// Symplectic: the state at the start of the step, two entries a particle: pre[2i] its position
// (offset and cell x, as posc), pre[2i + 1] its velocity and density (as velrho).
@group(0) @binding(12) var<storage, read_write> pre: array<vec4<f32>>;
// Two entries a particle: acered[2i] dv/dt (xyz) and dρ/dt (w); acered[2i + 1] what the time
// step needs: the ViscDt term, |a|², |v|², 0. (Bindings 13 and 15 are unused: the pairs were
// two arrays each, and packed they keep the forces and the corrector within 8 storage buffers.)
@group(0) @binding(14) var<storage, read_write> acered: array<vec4<f32>>;
@group(0) @binding(16) var<storage, read_write> keys: array<u32>;
@group(0) @binding(17) var<storage, read_write> ranks: array<u32>;
@group(0) @binding(18) var<storage, read_write> counts: array<atomic<u32>>;
// Exclusive prefix sum of counts: bins are boundary cells, fluid cells, then "out".
@group(0) @binding(19) var<storage, read_write> begin: array<u32>;
@group(0) @binding(20) var<storage, read_write> order: array<u32>;
@group(0) @binding(21) var<storage, read_write> sums: array<u32>;
@group(0) @binding(22) var<storage, read_write> partials: array<vec4<f32>>;
// Per step of a batch: the dt used (f32 bits) and whether it was raised to dt_min.
@group(0) @binding(23) var<storage, read_write> records: array<vec2<u32>>;
@group(0) @binding(24) var<storage, read_write> excluded: array<Excluded>;
@group(0) @binding(25) var<storage, read_write> motion: array<Motion>;
@group(0) @binding(26) var<storage, read_write> damping: array<Damping>;
// mDBC ghost vectors (surfzone_engine::scene::normals) by particle id; one zero entry with DBC.
@group(0) @binding(27) var<storage, read_write> ghost: array<vec4<f32>>;
// mDBC2's velocities, by sorted index: each wall particle's viscous velocity (xyz), from `mdbc`
// (SlipMode 2 or 3 with ViscoBoundFactor > 0); each fluid particle's no-penetration velocity change
// per axis (xyz) and whether any applies (w), from `no_penetration` (NoPenetration). One entry
// when neither is on. (One buffer for both: the stage's limit of storage buffers, 32 on
// lavapipe, leaves no room for another.)
@group(0) @binding(28) var<storage, read_write> mdbc2_vel: array<vec4<f32>>;
// Particle shifting's concentration gradient (xyz) and weight |v| · free-surface factor (w), by
// sorted index, from `shifting`; one entry unless Shifting.
@group(0) @binding(29) var<storage, read_write> shift: array<vec4<f32>>;
// A damping zone (layout::Damping): kind 0 plane, 1 box, 2 cylinder.
struct Damping {
    kind: u32,
    faces: u32,
    redumax: f32,
    overlimit: f32,
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    d: vec4<f32>,
    factor: vec4<f32>,
    quad: array<vec4<f32>, 2>,
}

const KIND_FIXED: u32 = 0u;
const KIND_MOVING: u32 = 1u;
const KIND_FLUID: u32 = 2u;
// An open boundary zone's buffer particle: sorted with the fluid, moved and given its velocity
// and density by its zone (on the host: zones.wgsl).
const KIND_BUFFER: u32 = 3u;
// Marked for removal at the next sort.
const KIND_OUT: u32 = 255u;

const WG: u32 = 128u;
// Dispatches wider than 65,535 workgroups go two-dimensional.
const ROW: u32 = 65535u * 128u;

fn kind_of(code: u32) -> u32 {
    return code & 0xffu;
}

fn is_fluid(code: u32) -> bool {
    return kind_of(code) == KIND_FLUID;
}

fn is_buffer(code: u32) -> bool {
    return kind_of(code) == KIND_BUFFER;
}

// Fluid and buffer particles: what the fluid sees as fluid neighbours.
fn in_fluid_section(code: u32) -> bool {
    return is_fluid(code) || is_buffer(code);
}

fn index(gid: vec3<u32>) -> u32 {
    return gid.x + gid.y * ROW;
}

fn cell_coords(c: u32) -> vec3<u32> {
    let x = c % P.dims_x;
    let yz = c / P.dims_x;
    return vec3<u32>(x, yz % P.dims_y, yz / P.dims_y);
}

fn finite(v: f32) -> bool {
    // NaN fails both; infinities fail the bound.
    return abs(v) <= 3.4e38;
}

// Tait: P = B((ρ/ρ0)^γ − 1); γ = 7 by multiplications, as the CPU's powi.
fn pressure(rho: f32) -> f32 {
    let x = rho / P.rho0;
    var xg: f32;
    if (P.gamma == 7.0) {
        let x2 = x * x;
        let x4 = x2 * x2;
        xg = x4 * x2 * x;
    } else {
        xg = pow(x, P.gamma);
    }
    return P.eos_b * (xg - 1.0);
}
