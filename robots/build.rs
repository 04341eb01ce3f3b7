//! Generates one module per robot folder that holds a `robot.toml`, and the `for_each_robot!`
//! macro that lists them, into OUT_DIR (`robots.rs`, included by lib.rs); each with its C ABI
//! (module `c_abi`) and C header `NAME.h`, which the C layer (capi/) ships.

use std::path::PathBuf;

fn main() {
    let mut specs: Vec<PathBuf> = std::fs::read_dir(".")
        .expect("robots/ is readable")
        .filter_map(|entry| entry.ok())
        .map(|entry| entry.path().join("robot.toml"))
        .filter(|spec| spec.is_file())
        .map(|spec| spec.strip_prefix(".").map(PathBuf::from).unwrap_or(spec))
        .collect();
    // Sorted so the generated index is the same on every file system.
    specs.sort();
    println!("cargo:rerun-if-changed=.");
    if let Err(error) = dynreg_codegen::Builder::new()
        .specs(&specs)
        .c_abi(true)
        .include_file("robots.rs")
        .generate()
    {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
