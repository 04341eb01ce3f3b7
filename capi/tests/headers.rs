//! The committed C headers in capi/include/ are what the generator and this crate write today,
//! byte for byte, and the storage sizes they state are those of the compiled Rust types.
//!
//! With `DYNREG_BLESS=1` the stale headers are rewritten instead of failing.

use dynreg_capi::{MODELS, header};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .expect("the repository root exists")
}

fn include() -> PathBuf {
    repo().join("capi/include")
}

/// Compares `fresh` with the committed file (or rewrites it under `DYNREG_BLESS=1`); returns a
/// complaint when stale.
fn check(file: &str, fresh: &str) -> Option<String> {
    let path = include().join(file);
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed == fresh {
        return None;
    }
    if std::env::var_os("DYNREG_BLESS").is_some_and(|v| v == "1") {
        dynreg_codegen::write_atomically(&path, fresh).unwrap_or_else(|e| panic!("{e}"));
        return None;
    }
    let line = fresh
        .lines()
        .zip(committed.lines())
        .position(|(a, b)| a != b)
        .unwrap_or_else(|| fresh.lines().count().min(committed.lines().count()))
        + 1;
    Some(format!(
        "capi/include/{file} is stale (first difference at line {line})"
    ))
}

fn model_header(name: &str) -> String {
    let scratch = tempfile::tempdir().expect("a temporary folder");
    let out = scratch.path();
    let generated = dynreg_codegen::Builder::new()
        .spec(repo().join("robots").join(name).join("robot.toml"))
        .c_abi(true)
        .f32(false)
        .out_dir(out)
        .quiet()
        .generate()
        .unwrap_or_else(|e| panic!("{e}"));
    let written = std::fs::read_to_string(out.join(format!("{name}.h"))).expect("NAME.h written");
    let header = generated[0].c_header.clone().expect("a C header");
    assert_eq!(written, header, "Builder writes the header it returns");
    header
}

#[test]
fn committed_headers_are_up_to_date() {
    let mut stale = Vec::new();
    stale.extend(check("dynreg.h", &header::common()));
    for model in &MODELS {
        stale.extend(check(
            &format!("{}.h", model.name),
            &model_header(model.name),
        ));
        stale.extend(check(
            &format!("{}_control.h", model.name),
            &header::control(model),
        ));
    }
    assert!(
        stale.is_empty(),
        "{}; refresh with `DYNREG_BLESS=1 cargo test -p dynreg-capi --test headers` (or \
         `dynreg generate robots/NAME/robot.toml --c-header capi/include/NAME.h` for a model \
         header)",
        stale.join("; ")
    );
}

/// `#define NAME VALUE` of a header, as a number.
fn define(header: &str, name: &str) -> usize {
    header
        .lines()
        .find_map(|l| l.strip_prefix(&format!("#define {name} ")))
        .unwrap_or_else(|| panic!("{name} is not defined"))
        .trim()
        .parse()
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn storage_sizes_and_alignments_are_those_of_the_rust_types() {
    use dynreg_capi::{planar2, ur5};
    let header = |name: &str| {
        std::fs::read_to_string(include().join(format!("{name}_control.h"))).expect("committed")
    };
    let (p2, u5) = (header("planar2"), header("ur5"));
    let cases = [
        (
            &p2,
            "PLANAR2_NAM",
            size_of::<planar2::Planar2Nam>(),
            align_of::<planar2::Planar2Nam>(),
        ),
        (
            &p2,
            "PLANAR2_SLOTINE_LI",
            size_of::<planar2::Planar2SlotineLi>(),
            align_of::<planar2::Planar2SlotineLi>(),
        ),
        (
            &u5,
            "UR5_NAM",
            size_of::<ur5::Ur5Nam>(),
            align_of::<ur5::Ur5Nam>(),
        ),
        (
            &u5,
            "UR5_SLOTINE_LI",
            size_of::<ur5::Ur5SlotineLi>(),
            align_of::<ur5::Ur5SlotineLi>(),
        ),
    ];
    for (text, name, size, align) in cases {
        assert_eq!(define(text, &format!("{name}_SIZE")), size, "{name}");
        assert_eq!(define(text, &format!("{name}_ALIGN")), align, "{name}");
    }
}

#[test]
fn model_headers_state_the_sizes_and_names_of_the_models() {
    use dynreg::Manipulator;
    use dynreg_robots::planar2::Planar2;
    let text = std::fs::read_to_string(include().join("planar2.h")).expect("committed");
    assert_eq!(define(&text, "PLANAR2_DOF"), Planar2::DOF);
    assert_eq!(define(&text, "PLANAR2_NUM_PARAMS"), Planar2::NUM_PARAMS);
    let names: Vec<String> = Planar2::PARAM_NAMES
        .iter()
        .map(|n| format!("{n:?}"))
        .collect();
    let line = format!(
        "static const char *const PLANAR2_PARAM_NAMES[PLANAR2_NUM_PARAMS] = {{{}}};",
        names.join(", ")
    );
    assert!(text.contains(&line), "{line}");
}
