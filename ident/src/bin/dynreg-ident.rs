//! `dynreg-ident`: identification on any robot.toml (see docs/identification.md).

use clap::Parser as _;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = dynreg_ident::cli::Cli::parse();
    match dynreg_ident::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
