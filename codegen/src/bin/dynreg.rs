//! The `dynreg` command line: inspect a URDF, evaluate its dynamics, generate code.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "dynreg",
    version,
    about = "Robot dynamics and parameter regressors from URDF"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the tree, joint order, bodies after merging, parameter table and warnings.
    Inspect(dynreg_codegen::cli::inspect::Args),
    /// Evaluate M, c, g, τ, Y, FK and J at points read from JSON; print JSON.
    Eval(dynreg_codegen::cli::eval::Args),
    /// Generate the Rust model for a robot spec (robot.toml).
    Generate(dynreg_codegen::cli::generate::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(args) => dynreg_codegen::cli::inspect::run(args),
        Command::Eval(args) => dynreg_codegen::cli::eval::run(args),
        Command::Generate(args) => dynreg_codegen::cli::generate::run(args),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
