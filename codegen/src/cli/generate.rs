//! `dynreg generate SPEC [-o FILE] [--check]`: print or write the generated model, or check that
//! FILE is up to date.
//!
//! With `-o` the file is replaced atomically (a temporary file in the same folder, then a rename),
//! so an interrupted or failed run never leaves a half-written file; `-o -` (or `/dev/stdout`)
//! prints. The path must not be one of the inputs and must be a regular file if it exists (see
//! [`crate::write`]). With `--check` nothing is written: the exit code is 0 when FILE holds
//! exactly what would be generated and 1 when it is stale or missing, with a message that names
//! the command to refresh it.
//!
//! `--c-header FILE` adds the C ABI to the generated Rust (module `c_abi`) and writes its C
//! header to FILE (checked, not written, with `--check`); see docs/c-api.md.

use crate::builder::{Generated, generate_one};
use crate::emit::EmitOptions;
use crate::write::{check_output_path, write_output};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
#[command(group = clap::ArgGroup::new("output_or_header").args(["output", "c_header"]).multiple(true))]
pub struct Args {
    /// The robot spec (robot.toml).
    pub spec: PathBuf,
    /// Where to write the generated Rust; standard output when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Do not write: exit non-zero when the output file is missing or differs from what would be
    /// generated.
    #[arg(long, requires = "output_or_header")]
    pub check: bool,
    /// Also emit the C ABI and write its C header to this file.
    #[arg(long, value_name = "FILE")]
    pub c_header: Option<PathBuf>,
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

/// Compares the file at `path` with `generated`; refuses `path` when it is one of `inputs` or
/// not a regular file (so a FIFO is never opened).
pub fn freshness(path: &Path, generated: &str, inputs: &[&Path]) -> Result<Freshness, String> {
    if check_output_path(path, inputs)
        .map_err(|e| e.to_string())?
        .is_none()
    {
        return Ok(Freshness::Missing);
    }
    // One byte past the generated text is enough to tell a difference.
    let current = crate::read::read_prefix(path, generated.len() as u64 + 1)
        .map_err(|e| format!("{}: {e}", path.display()))?;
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

/// Whether `-o` names standard output.
fn is_stdout(path: &Path) -> bool {
    path == Path::new("-") || path == Path::new("/dev/stdout")
}

/// Checks one file; prints why it is not fresh.
fn check_file(out: &Path, text: &str, inputs: &[&Path], refresh: &str) -> Result<bool, String> {
    match freshness(out, text, inputs)? {
        Freshness::Fresh => Ok(true),
        Freshness::Missing => {
            eprintln!("error: {} does not exist: {refresh}", out.display());
            Ok(false)
        }
        Freshness::Stale { first_difference } => {
            eprintln!(
                "error: {} is stale (differs from the generated code at line \
                 {first_difference}): {refresh}",
                out.display()
            );
            Ok(false)
        }
    }
}

pub fn run(args: Args) -> Result<ExitCode, String> {
    let options = EmitOptions {
        c_abi: args.c_header.is_some(),
        ..EmitOptions::default()
    };
    let Generated {
        source,
        inputs,
        c_header,
        ..
    } = generate_one(&args.spec, options).map_err(|e| e.to_string())?;
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let header = args.c_header.as_deref().zip(c_header.as_deref());
    if args.check {
        if args.output.as_deref().is_some_and(is_stdout) {
            return Err("--check needs a file to compare with, not standard output".to_string());
        }
        let mut refresh = format!("regenerate with `dynreg generate {}", args.spec.display());
        if let Some(out) = &args.output {
            refresh.push_str(&format!(" -o {}", out.display()));
        }
        if let Some(h) = &args.c_header {
            refresh.push_str(&format!(" --c-header {}", h.display()));
        }
        refresh.push('`');
        let mut fresh = true;
        if let Some(out) = &args.output {
            fresh &= check_file(out, &source, &inputs, &refresh)?;
        }
        if let Some((path, text)) = header {
            fresh &= check_file(path, text, &inputs, &refresh)?;
        }
        return Ok(if fresh {
            ExitCode::SUCCESS
        } else {
            ExitCode::FAILURE
        });
    }
    if let Some((path, text)) = header {
        if is_stdout(path) {
            return Err("--c-header needs a file, not standard output".to_string());
        }
        write_output(path, text, &inputs).map_err(|e| e.to_string())?;
    }
    match &args.output {
        Some(out) if !is_stdout(out) => {
            write_output(out, &source, &inputs).map_err(|e| e.to_string())?;
            Ok(ExitCode::SUCCESS)
        }
        _ => {
            // A closed pipe is an error to report, not a panic.
            let mut stdout = std::io::stdout().lock();
            std::io::Write::write_all(&mut stdout, source.as_bytes())
                .and_then(|()| std::io::Write::flush(&mut stdout))
                .map_err(|e| format!("cannot write the output: {e}"))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}
