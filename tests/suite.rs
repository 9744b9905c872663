//! The workspace's integration tests, one module a subject, built as one test binary: one link
//! instead of fourteen, and one pool of test threads, so a long test of one subject overlaps the
//! tests of the others instead of leaving a core idle at the end of its own binary (cargo runs
//! test binaries one after another). Run one subject with its module path as the filter:
//! `cargo test --release -p surfzone-tests --test suite mdbc::`.

mod architecture;
mod checkpoints;
mod coupling;
mod damping;
mod docker;
mod dualsphysics_cases;
mod gpu_parity;
mod inout;
mod jobs_wire;
mod mdbc;
mod mlpiston;
mod neighbour_search;
mod outputs;
mod particle_accounting;
mod periodic;
mod relaxation;
mod scene_reader;
mod security;
mod thread_count_determinism;
mod validation;
mod wavemakers;
mod waves_toolbox;
