//! Replays the committed fuzz corpus (`fuzz/corpus/<target>/`) through the functions the fuzz
//! targets call, on the stable toolchain without libFuzzer: a corpus entry that panics again is
//! a regression. docs/fuzzing.md says how the corpus is grown and minimized.

use std::path::{Path, PathBuf};

fn corpus(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} holds no corpus", dir.display());
    files
}

fn replay(target: &str, run: fn(&[u8])) {
    for file in corpus(target) {
        let data = std::fs::read(&file).expect("corpus file readable");
        // One message per failing entry, so a regression names its reproducer.
        if std::panic::catch_unwind(|| run(&data)).is_err() {
            panic!("{target}: {} panics", file.display());
        }
    }
}

#[test]
fn urdf_corpus() {
    replay("urdf", dynreg_codegen::fuzzing::urdf);
}

#[test]
fn spec_corpus() {
    replay("spec", dynreg_codegen::fuzzing::spec);
}

#[test]
fn expr_corpus() {
    replay("expr", dynreg_codegen::fuzzing::expr);
}

#[test]
fn generate_corpus() {
    replay("generate", dynreg_codegen::fuzzing::generate);
}
