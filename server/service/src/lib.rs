//! surfzone-service: the product over the engine, as a library: `run`, `check`, the outputs, the
//! coupling and jobs server (`serve`), the jobs client (`remote`), the wave toolbox (`waves`,
//! `analyse`), the scenes surfzone writes (`scenes`), `demo`, `bench` and `bench-load`. The `surfzone` command
//! (`server/daemon`) calls it; the validations (`server/validation`) build on it, never the
//! other way.

/// `println!` that does not panic when standard output is gone (`surfzone check x.xml | head`:
/// Rust ignores SIGPIPE, so the write fails and `println!` would panic). The line is dropped and
/// the command goes on to its own exit status; what it writes to files is unaffected.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `print!` that does not panic when standard output is gone (see [`outln!`]).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

pub mod analyse;
pub mod backends;
pub mod bench;
pub mod check;
pub mod checkpoint;
pub mod coupled_zones;
pub mod demo;
pub mod dualsphysics;
pub mod error;
pub mod figures;
pub mod load_bench;
pub mod output;
pub mod progress;
pub mod remote;
pub mod run;
pub mod scenes;
pub mod serve;
pub mod signal;
pub mod waves;

pub use error::CliError;
