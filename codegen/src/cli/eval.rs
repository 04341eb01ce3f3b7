//! `dynreg eval` (not yet implemented).

use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> Result<ExitCode, String> {
    Err("not implemented yet".to_string())
}
