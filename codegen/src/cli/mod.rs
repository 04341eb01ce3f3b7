//! Subcommands of the `dynreg` binary. Each `run` returns the exit code, or an error message
//! that the binary prints to stderr with a non-zero exit.

pub mod eval;
pub mod generate;
pub mod inspect;
