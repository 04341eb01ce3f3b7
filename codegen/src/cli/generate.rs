//! `dynreg generate SPEC -o FILE [--check]`: write the generated model, or check that FILE is
//! up to date.

use crate::builder::{generate_to_string, write_atomically};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The robot spec (robot.toml).
    pub spec: PathBuf,
    /// Where to write the generated Rust; standard output when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Do not write: exit non-zero when the output file differs from what would be generated.
    #[arg(long, requires = "output")]
    pub check: bool,
}

pub fn run(args: Args) -> Result<ExitCode, String> {
    let source = generate_to_string(&args.spec).map_err(|e| e.to_string())?;
    match (&args.output, args.check) {
        (Some(out), true) => {
            let current = std::fs::read_to_string(out).unwrap_or_default();
            if current == source {
                Ok(ExitCode::SUCCESS)
            } else {
                eprintln!(
                    "{} is stale: regenerate with `dynreg generate {} -o {}`",
                    out.display(),
                    args.spec.display(),
                    out.display()
                );
                Ok(ExitCode::FAILURE)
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
