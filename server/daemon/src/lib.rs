//! surfzone-server: the `surfzone` command line (run, check, validate, bench, waves, analyse) over
//! the engine, and `surfzone serve`, the coupling and jobs server.

pub mod analyse;
pub mod backends;
pub mod bench;
pub mod check;
pub mod demo;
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
