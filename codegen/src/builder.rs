//! The library entry points: [`generate_to_string`] and the build-script [`Builder`].

use crate::derive::derive_model;
use crate::emit::{Provenance, emit, fnv1a};
pub use crate::spec::Error;
use crate::spec::Spec;
use std::path::{Path, PathBuf};

/// Generates the Rust model of one spec (`robot.toml`) as source text.
pub fn generate_to_string(spec_path: impl AsRef<Path>) -> Result<String, Error> {
    Ok(generate_one(spec_path.as_ref())?.source)
}

/// One generated model.
#[derive(Clone, Debug)]
pub struct Generated {
    /// Module name (also the file stem).
    pub name: String,
    pub type_name: String,
    pub dof: usize,
    pub params: usize,
    pub symbols: usize,
    /// The spec file as given.
    pub spec: PathBuf,
    /// The URDF resolved against the spec's folder.
    pub urdf: PathBuf,
    /// Every file the output depends on (the spec and its URDF): what a build script must watch.
    pub inputs: Vec<PathBuf>,
    pub source: String,
}

fn generate_one(spec_path: &Path) -> Result<Generated, Error> {
    let (spec, model) = Spec::load(spec_path)?;
    let read = |p: &Path| {
        std::fs::read(p).map_err(|e| Error::new(format!("{}: cannot read: {e}", p.display())))
    };
    let spec_bytes = read(spec_path)?;
    let urdf_bytes = read(&spec.urdf_path)?;
    let derived = derive_model(&model, &spec)?;
    let provenance = Provenance {
        spec: spec_display_name(spec_path),
        urdf: spec.urdf_as_written.clone(),
        content_hash: fnv1a(&[&spec_bytes, &urdf_bytes]),
    };
    let source = emit(&derived, &spec.name, &spec.type_name, &provenance)
        .map_err(|e| Error::new(format!("{}: {e}", spec_path.display())))?;
    Ok(Generated {
        name: spec.name.clone(),
        type_name: spec.type_name.clone(),
        dof: derived.n(),
        params: derived.p(),
        symbols: derived.symbol_names.len(),
        spec: spec_path.to_path_buf(),
        urdf: spec.urdf_path.clone(),
        inputs: vec![spec_path.to_path_buf(), spec.urdf_path.clone()],
        source,
    })
}

/// The spec as the generated header names it: its folder and file name (`planar2/robot.toml`),
/// the same from any working directory and free of the machine's absolute paths.
fn spec_display_name(spec_path: &Path) -> String {
    let full = spec_path
        .canonicalize()
        .unwrap_or_else(|_| spec_path.to_path_buf());
    let file = full.file_name().map(|f| f.to_string_lossy().into_owned());
    let folder = full
        .parent()
        .and_then(Path::file_name)
        .map(|f| f.to_string_lossy().into_owned());
    match (folder, file) {
        (Some(folder), Some(file)) => format!("{folder}/{file}"),
        (None, Some(file)) => file,
        _ => "robot.toml".to_string(),
    }
}

/// Writes `contents` to `path` through a temporary file in the same folder, so that readers never
/// see a half-written file; leaves the file untouched when it already has these contents.
pub fn write_atomically(path: &Path, contents: &str) -> Result<(), Error> {
    if std::fs::read(path).is_ok_and(|old| old == contents.as_bytes()) {
        return Ok(());
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    // Unique per process and call, so concurrent writers never share a temporary file.
    static NEXT_TEMP: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let serial = NEXT_TEMP.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let temp = dir.join(format!(".{file_name}.{}.{serial}.tmp", std::process::id()));
    let fail = |e: std::io::Error| Error::new(format!("{}: cannot write: {e}", path.display()));
    std::fs::write(&temp, contents).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        fail(e)
    })?;
    std::fs::rename(&temp, path).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        fail(e)
    })
}

/// Generates models from build.rs, in the style of prost-build:
///
/// ```no_run
/// // build.rs
/// dynreg_codegen::Builder::new().spec("robots/planar2/robot.toml").generate().unwrap();
/// // lib.rs: dynreg::include_model!("planar2");
/// ```
///
/// Writes `NAME.rs` per spec into `OUT_DIR` (or [`Builder::out_dir`]) and prints
/// `cargo:rerun-if-changed` for every spec and URDF.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    specs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    quiet: bool,
}

impl Builder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a spec file (`robot.toml`).
    pub fn spec(mut self, path: impl AsRef<Path>) -> Self {
        self.specs.push(path.as_ref().to_path_buf());
        self
    }

    /// Adds several spec files.
    pub fn specs<P: AsRef<Path>>(mut self, paths: impl IntoIterator<Item = P>) -> Self {
        self.specs
            .extend(paths.into_iter().map(|p| p.as_ref().to_path_buf()));
        self
    }

    /// Where to write; `OUT_DIR` by default.
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Do not print `cargo:` directives (when not running inside a build script).
    pub fn quiet(mut self) -> Self {
        self.quiet = true;
        self
    }

    /// Generates every spec; returns what was written, in the order the specs were added.
    pub fn generate(self) -> Result<Vec<Generated>, Error> {
        let out_dir = match self.out_dir {
            Some(d) => d,
            None => PathBuf::from(std::env::var_os("OUT_DIR").ok_or_else(|| {
                Error::new("OUT_DIR is not set: call Builder::out_dir or run from a build script")
            })?),
        };
        let mut written = Vec::new();
        for spec in &self.specs {
            if !self.quiet {
                println!("cargo:rerun-if-changed={}", spec.display());
            }
            let generated = generate_one(spec)?;
            if !self.quiet {
                for input in generated.inputs.iter().skip(1) {
                    println!("cargo:rerun-if-changed={}", input.display());
                }
            }
            if written.iter().any(|g: &Generated| g.name == generated.name) {
                return Err(Error::new(format!(
                    "{}: a second spec generates module {:?}",
                    spec.display(),
                    generated.name
                )));
            }
            write_atomically(
                &out_dir.join(format!("{}.rs", generated.name)),
                &generated.source,
            )?;
            written.push(generated);
        }
        Ok(written)
    }
}
