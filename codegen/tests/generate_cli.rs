//! `dynreg generate`: standard output, `-o` (atomic, never half-written), and `--check` (0 when
//! fresh, 1 with a message naming the refresh command when stale or missing).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const PLANAR2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar2/robot.toml");

fn dynreg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .args(args)
        .output()
        .expect("the dynreg binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A fresh empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("generate_cli_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn expected() -> String {
    dynreg_codegen::generate_to_string(PLANAR2).expect("planar2 generates")
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn prints_to_standard_output_without_o() {
    let out = dynreg(&["generate", PLANAR2]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(String::from_utf8(out.stdout).expect("UTF-8"), expected());
}

#[test]
fn writes_with_o_and_checks_fresh_stale_and_missing() {
    let dir = scratch("check");
    let file = dir.join("planar2.rs");
    let file_arg = file.to_str().expect("UTF-8 path");

    let out = dynreg(&["generate", PLANAR2, "--check", "-o", file_arg]);
    assert_eq!(out.status.code(), Some(1), "missing file must fail --check");
    let message = stderr(&out);
    assert!(message.contains("does not exist"), "{message}");
    assert!(
        message.contains(&format!("dynreg generate {PLANAR2} -o {file_arg}")),
        "{message}"
    );
    assert!(!file.exists(), "--check must not write");

    let out = dynreg(&["generate", PLANAR2, "-o", file_arg]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&file).expect("written"), expected());
    assert_eq!(
        files_in(&dir),
        ["planar2.rs"],
        "no temporary file is left behind"
    );

    let out = dynreg(&["generate", PLANAR2, "-o", file_arg, "--check"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));

    let mut edited = expected();
    edited = edited.replacen("pub struct Planar2;", "pub struct Planar2; // edited", 1);
    std::fs::write(&file, &edited).expect("edit");
    let out = dynreg(&["generate", PLANAR2, "-o", file_arg, "--check"]);
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.contains("is stale"), "{message}");
    let line = expected()
        .lines()
        .position(|l| l == "pub struct Planar2;")
        .expect("the struct line")
        + 1;
    assert!(message.contains(&format!("at line {line}")), "{message}");
    assert!(
        message.contains("regenerate with `dynreg generate"),
        "{message}"
    );
    assert_eq!(
        std::fs::read_to_string(&file).expect("kept"),
        edited,
        "--check must not write"
    );

    // A truncated file is stale too.
    std::fs::write(&file, &expected()[..100]).expect("truncate");
    let out = dynreg(&["generate", PLANAR2, "-o", file_arg, "--check"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn check_needs_an_output_file() {
    let out = dynreg(&["generate", PLANAR2, "--check"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--output"), "{}", stderr(&out));
}

#[test]
fn a_failed_generation_leaves_the_output_untouched() {
    let dir = scratch("failed");
    let spec = dir.join("robot.toml");
    std::fs::write(&spec, "urdf = \"missing.urdf\"\ntip = \"tip\"\n").expect("spec");
    let file = dir.join("out.rs");
    std::fs::write(&file, "previous contents").expect("old output");
    let out = dynreg(&[
        "generate",
        spec.to_str().unwrap(),
        "-o",
        file.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let message = stderr(&out);
    assert!(
        message.contains("missing.urdf") && message.contains("not found"),
        "{message}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "previous contents");
    assert_eq!(files_in(&dir), ["out.rs", "robot.toml"]);

    let out = dynreg(&[
        "generate",
        spec.to_str().unwrap(),
        "-o",
        file.to_str().unwrap(),
        "--check",
    ]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn an_unwritable_output_is_an_error_and_writes_nothing() {
    let dir = scratch("unwritable");
    let file = dir.join("no such folder").join("out.rs");
    let out = dynreg(&["generate", PLANAR2, "-o", file.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("cannot write"), "{}", stderr(&out));
    assert_eq!(files_in(&dir), Vec::<String>::new());
}

/// Another process (other hash seeds, other addresses) writes the same bytes, for every robot.
#[test]
fn output_is_the_same_from_another_process() {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut specs: Vec<PathBuf> = std::fs::read_dir(&robots)
        .expect("robots/ is readable")
        .filter_map(|e| e.ok().map(|e| e.path().join("robot.toml")))
        .filter(|p| p.is_file())
        .collect();
    specs.sort();
    assert!(!specs.is_empty());
    for spec in specs {
        let out = dynreg(&["generate", spec.to_str().expect("UTF-8 path")]);
        assert!(out.status.success(), "{}: {}", spec.display(), stderr(&out));
        let here = dynreg_codegen::generate_to_string(&spec).expect("generates");
        assert!(
            out.stdout == here.as_bytes(),
            "{}: the binary and the library disagree",
            spec.display()
        );
    }
}

#[test]
fn c_header_writes_the_header_and_the_c_abi_and_check_reads_both() {
    let dir = scratch("c_header");
    let (rust, header) = (dir.join("planar2.rs"), dir.join("planar2.h"));
    let (rust_arg, header_arg) = (
        rust.to_str().expect("UTF-8"),
        header.to_str().expect("UTF-8"),
    );
    let out = dynreg(&[
        "generate",
        PLANAR2,
        "-o",
        rust_arg,
        "--c-header",
        header_arg,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let built = dynreg_codegen::Builder::new()
        .spec(PLANAR2)
        .c_abi(true)
        .out_dir(scratch("c_header_builder"))
        .quiet()
        .generate()
        .expect("planar2 generates");
    let written = std::fs::read_to_string(&header).expect("header written");
    assert_eq!(Some(&written), built[0].c_header.as_ref());
    assert!(written.contains("int planar2_mass_matrix("), "{written}");
    let source = std::fs::read_to_string(&rust).expect("Rust written");
    assert_eq!(source, built[0].source);
    assert!(source.contains("pub extern \"C\" fn planar2_mass_matrix("));
    assert!(
        !expected().contains("extern \"C\""),
        "no C ABI without --c-header"
    );

    // The header alone is enough to check.
    let out = dynreg(&["generate", PLANAR2, "--check", "--c-header", header_arg]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    std::fs::write(&header, written.replace("PLANAR2_DOF 2", "PLANAR2_DOF 3")).expect("edit");
    let out = dynreg(&[
        "generate",
        PLANAR2,
        "--check",
        "-o",
        rust_arg,
        "--c-header",
        header_arg,
    ]);
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.contains("planar2.h is stale"), "{message}");
    assert!(
        message.contains(&format!("--c-header {header_arg}")),
        "{message}"
    );
    assert!(!message.contains("planar2.rs is stale"), "{message}");
}

/// A floating-base model has no C ABI: asked for one on the command line it is an error naming
/// the spec; the Builder (a folder of robots) leaves it out and lists the model in
/// `for_each_floating_robot!`, not `for_each_robot!`.
#[test]
fn a_floating_model_gets_no_c_abi_and_its_own_index_macro() {
    let solo = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/solo12_floating/robot.toml"
    );
    let dir = scratch("floating_c_header");
    let header = dir.join("solo12_floating.h");
    let out = dynreg(&[
        "generate",
        solo,
        "-o",
        dir.join("solo12_floating.rs").to_str().expect("UTF-8"),
        "--c-header",
        header.to_str().expect("UTF-8"),
    ]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert!(
        err.contains("solo12_floating") && err.contains("fixed-base models only"),
        "{err}"
    );
    assert!(!header.exists());
    let out_dir = scratch("floating_builder");
    let built = dynreg_codegen::Builder::new()
        .specs([PLANAR2, solo])
        .c_abi(true)
        .include_file("robots.rs")
        .out_dir(&out_dir)
        .quiet()
        .generate()
        .expect("both generate");
    assert!(built[0].c_header.is_some() && built[1].c_header.is_none());
    assert!(built[1].floating && !built[0].floating);
    let index = std::fs::read_to_string(out_dir.join("robots.rs")).expect("index");
    assert!(
        index.contains("$callback!(planar2, Planar2, 2, ")
            && index.contains("$callback!(solo12_floating, Solo12Floating, 19, 18, 130);"),
        "{index}"
    );
    let fixed = &index[index.find("macro_rules! for_each_robot").unwrap()..];
    let fixed = &fixed[..fixed.find("for_each_floating_robot").unwrap()];
    assert!(!fixed.contains("solo12_floating"), "{index}");
}
