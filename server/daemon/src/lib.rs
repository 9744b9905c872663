//! surfzone-server: the `surfzone` command line (run, check, validate, bench, waves, analyse) over
//! the engine, and `surfzone serve`, the coupling and jobs server.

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
pub mod demo;
pub mod dsph;
pub mod error;
pub mod output;
pub mod progress;
pub mod remote;
pub mod run;
pub mod scenes;
pub mod serve;
pub mod validate;
pub mod validate_coupled;
pub mod validate_inout;
pub mod validate_waves;
pub mod waves;

pub use error::CliError;
