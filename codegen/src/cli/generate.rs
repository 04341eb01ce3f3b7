//! `dynreg generate SPEC [-o FILE] [--check]`: print or write the generated model, or check that
//! FILE is up to date.
//!
//! With `-o` the file is replaced atomically (a temporary file in the same folder, then a rename),
//! so an interrupted or failed run never leaves a half-written file. With `--check` nothing is
//! written: the exit code is 0 when FILE holds exactly what would be generated and 1 when it is
//! stale or missing, with a message that names the command to refresh it.

use crate::builder::{generate_to_string, write_atomically};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The robot spec (robot.toml).
    pub spec: PathBuf,
    /// Where to write the generated Rust; standard output when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Do not write: exit non-zero when the output file is missing or differs from what would be
    /// generated.
    #[arg(long, requires = "output")]
    pub check: bool,
}

/// What `--check` found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Freshness {
    Fresh,
    Missing,
    /// Differs from the generated text, first at this line (1-based).
    Stale {
        first_difference: usize,
    },
}

/// Compares the file at `path` with `generated`.
pub fn freshness(path: &Path, generated: &str) -> Result<Freshness, String> {
    let current = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Freshness::Missing),
        Err(e) => return Err(format!("{}: cannot read: {e}", path.display())),
    };
    if current == generated.as_bytes() {
        return Ok(Freshness::Fresh);
    }
    let current = String::from_utf8_lossy(&current);
    let mut ours = generated.lines();
    let mut theirs = current.lines();
    let mut line = 1;
    while ours.next() == theirs.next() {
        line += 1;
    }
    Ok(Freshness::Stale {
        first_difference: line,
    })
}

pub fn run(args: Args) -> Result<ExitCode, String> {
    let source = generate_to_string(&args.spec).map_err(|e| e.to_string())?;
    match (&args.output, args.check) {
        (Some(out), true) => {
            let refresh = format!(
                "regenerate with `dynreg generate {} -o {}`",
                args.spec.display(),
                out.display()
            );
            match freshness(out, &source)? {
                Freshness::Fresh => Ok(ExitCode::SUCCESS),
                Freshness::Missing => {
                    eprintln!("error: {} does not exist: {refresh}", out.display());
                    Ok(ExitCode::FAILURE)
                }
                Freshness::Stale { first_difference } => {
                    eprintln!(
                        "error: {} is stale (differs from the generated code at line \
                         {first_difference}): {refresh}",
                        out.display()
                    );
                    Ok(ExitCode::FAILURE)
                }
            }
        }
        (Some(out), false) => {
            write_atomically(out, &source).map_err(|e| e.to_string())?;
            Ok(ExitCode::SUCCESS)
        }
        (None, _) => {
            print!("{source}");
            Ok(ExitCode::SUCCESS)
        }
    }
}
