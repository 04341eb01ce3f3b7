//! The library entry points: [`generate_to_string`] and the build-script [`Builder`].

use crate::derive::derive_model;
use crate::emit::{EmitOptions, Provenance, emit, fnv1a};
pub use crate::spec::Error;
use crate::spec::Spec;
use std::path::{Path, PathBuf};

/// Generates the Rust model of one spec (`robot.toml`) as source text.
pub fn generate_to_string(spec_path: impl AsRef<Path>) -> Result<String, Error> {
    Ok(generate_one(spec_path.as_ref(), EmitOptions::default())?.source)
}

/// One generated model.
#[derive(Clone, Debug)]
pub struct Generated {
    /// Module name (also the file stem).
    pub name: String,
    /// Name of the generated unit struct.
    pub type_name: String,
    /// Number of degrees of freedom N (the joints; a floating base adds its six to NV).
    pub dof: usize,
    /// Whether the model floats (`base = "floating"`: it implements `dynreg::FloatingBase`,
    /// with NQ = N + 7 and NV = N + 6, instead of `Manipulator`).
    pub floating: bool,
    /// Number of entries P of λ.
    pub params: usize,
    /// Number of physical symbols S.
    pub symbols: usize,
    /// The spec file as given.
    pub spec: PathBuf,
    /// The URDF resolved against the spec's folder.
    pub urdf: PathBuf,
    /// Every file the output depends on (the spec and its URDF): what a build script must watch.
    pub inputs: Vec<PathBuf>,
    /// The generated Rust source.
    pub source: String,
    /// The C header of the model's C ABI, with [`Builder::c_abi`] (`NAME.h`).
    pub c_header: Option<String>,
}

pub(crate) fn generate_one(spec_path: &Path, options: EmitOptions) -> Result<Generated, Error> {
    let (spec, model) = Spec::load(spec_path)?;
    let read = |p: &Path, max: u64, what: &str| {
        crate::read::read_to_string_capped(p, max, what)
            .map_err(|e| Error::new(format!("{}: {e}", p.display())))
    };
    let spec_bytes = read(spec_path, crate::spec::limits::MAX_SPEC_BYTES, "spec file")?;
    let urdf_bytes = read(
        &spec.urdf_path,
        crate::model::MAX_INPUT_BYTES as u64,
        "URDF",
    )?;
    let (spec_bytes, urdf_bytes) = (spec_bytes.as_bytes(), urdf_bytes.as_bytes());
    let derived = derive_model(&model, &spec)?;
    let options = EmitOptions {
        c_abi: options.c_abi && !(derived.floating() && options.c_abi_fixed_base_only),
        ..options
    };
    let shown = spec_path.display().to_string();
    crate::spec::limits::check_derived(&derived, &shown, options.f32)?;
    let provenance = Provenance {
        spec: spec_display_name(spec_path),
        urdf: spec.urdf_as_written.clone(),
        content_hash: fnv1a(&[spec_bytes, urdf_bytes]),
    };
    let source = emit(&derived, &spec.name, &spec.type_name, &provenance, options)
        .map_err(|e| Error::new(format!("{}: {e}", spec_path.display())))?;
    crate::spec::limits::check_source(&source, &shown)?;
    let c_header = options
        .c_abi
        .then(|| crate::emit::c_abi::header(&derived, &spec.name, &provenance));
    Ok(Generated {
        name: spec.name.clone(),
        type_name: spec.type_name.clone(),
        dof: derived.n(),
        floating: derived.floating(),
        params: derived.p(),
        symbols: derived.symbol_names.len(),
        spec: spec_path.to_path_buf(),
        urdf: spec.urdf_path.clone(),
        inputs: vec![spec_path.to_path_buf(), spec.urdf_path.clone()],
        source,
        c_header,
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

pub use crate::write::write_atomically;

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
///
/// | option | default |
/// |---|---|
/// | [`spec`](Builder::spec), [`specs`](Builder::specs): the `robot.toml` files | none |
/// | [`out_dir`](Builder::out_dir): where the files go | `OUT_DIR` |
/// | [`f32`](Builder::f32): also emit every function in single precision (`NAME_f32`) | on |
/// | [`c_abi`](Builder::c_abi): also emit the C ABI and write its header `NAME.h` | off |
/// | [`include_file`](Builder::include_file): also write an index of the modules and `for_each_robot!` | off |
/// | [`quiet`](Builder::quiet): no `cargo:` directives | off |
#[derive(Clone, Debug)]
pub struct Builder {
    specs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    quiet: bool,
    f32: bool,
    c_abi: bool,
    include_file: Option<PathBuf>,
}

impl Default for Builder {
    fn default() -> Self {
        Self {
            specs: Vec::new(),
            out_dir: None,
            quiet: false,
            f32: true,
            c_abi: false,
            include_file: None,
        }
    }
}

impl Builder {
    /// A builder with no spec and the defaults above.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether to emit every function in single precision too, as inherent `NAME_f32` functions
    /// (for targets without a fast f64 unit). On by default: it adds about half again to the
    /// file and its compile time, and unused functions cost nothing at run time.
    pub fn f32(mut self, on: bool) -> Self {
        self.f32 = on;
        self
    }

    /// Whether to emit the C ABI too: a module `c_abi` of `#[no_mangle] extern "C"` functions
    /// `NAME_FUNCTION` (one per f64 function; arrays through pointers, column-major, a null
    /// pointer answered with status 1), and its C header `NAME.h` next to `NAME.rs`. Off by
    /// default; docs/c-api.md describes both. Floating-base models get no C ABI (it covers the
    /// `Manipulator` functions).
    pub fn c_abi(mut self, on: bool) -> Self {
        self.c_abi = on;
        self
    }

    /// Also writes `file` (relative to the output folder) holding one module per generated
    /// model, `pub mod NAME { include!("NAME.rs"); }` in the order the specs were added, and
    /// the macro `for_each_robot!`: `for_each_robot!(callback)` calls
    /// `callback!(NAME, Type, N, P);` once per fixed-base model, and `for_each_floating_robot!`,
    /// which calls `callback!(NAME, Type, NQ, NV, P);` once per floating-base model. A crate
    /// includes it once:
    /// `include!(concat!(env!("OUT_DIR"), "/robots.rs"));`.
    pub fn include_file(mut self, file: impl AsRef<Path>) -> Self {
        self.include_file = Some(file.as_ref().to_path_buf());
        self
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
            let options = EmitOptions {
                f32: self.f32,
                c_abi: self.c_abi,
                c_abi_fixed_base_only: true,
            };
            let generated = generate_one(spec, options)?;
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
            let inputs: Vec<&Path> = generated.inputs.iter().map(PathBuf::as_path).collect();
            crate::write::write_output(
                &out_dir.join(format!("{}.rs", generated.name)),
                &generated.source,
                &inputs,
            )?;
            if let Some(header) = &generated.c_header {
                crate::write::write_output(
                    &out_dir.join(format!("{}.h", generated.name)),
                    header,
                    &inputs,
                )?;
            }
            written.push(generated);
        }
        if let Some(file) = &self.include_file {
            write_atomically(&out_dir.join(file), &include_file(&written))?;
        }
        Ok(written)
    }
}

/// The index of [`Builder::include_file`]: a module per model and `for_each_robot!`.
fn include_file(models: &[Generated]) -> String {
    let mut out = String::from("// @generated by dynreg-codegen: the generated models.\n\n");
    for model in models {
        // Module and type names are identifiers (checked by the spec), so they print as is.
        out.push_str(&format!(
            "#[doc = {:?}]\npub mod {} {{\n    include!({:?});\n}}\n\n",
            format!(
                "Generated from `{}`: {} joints{}, {} parameters.",
                spec_display_name(&model.spec),
                model.dof,
                if model.floating {
                    " on a floating base"
                } else {
                    ""
                },
                model.params
            ),
            model.name,
            format!("{}.rs", model.name),
        ));
    }
    out.push_str(
        "/// Calls `$callback!(module, Type, N, P);` once per generated fixed-base model (a \
         `dynreg::Manipulator`), in the order they were generated.\n#[macro_export]\nmacro_rules! \
         for_each_robot {\n    ($callback:ident) => {\n",
    );
    for model in models.iter().filter(|m| !m.floating) {
        out.push_str(&format!(
            "        $callback!({}, {}, {}, {});\n",
            model.name, model.type_name, model.dof, model.params
        ));
    }
    out.push_str("    };\n}\n\n");
    out.push_str(
        "/// Calls `$callback!(module, Type, NQ, NV, P);` once per generated floating-base model \
         (a `dynreg::FloatingBase`), in the order they were generated.\n#[macro_export]\n\
         macro_rules! for_each_floating_robot {\n    ($callback:ident) => {\n",
    );
    for model in models.iter().filter(|m| m.floating) {
        out.push_str(&format!(
            "        $callback!({}, {}, {}, {}, {});\n",
            model.name,
            model.type_name,
            model.dof + 7,
            model.dof + 6,
            model.params
        ));
    }
    out.push_str("    };\n}\n");
    out
}
