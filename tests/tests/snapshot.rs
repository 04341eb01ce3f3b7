//! The checked-in generated file of planar2 (tests/generated/planar2.rs, compiled into this crate
//! as `dynreg_tests::planar2_snapshot`) is what the generator writes today, the generator is
//! deterministic, and its output carries no path of this machine.

mod support;

use dynreg::{Manipulator, Vector};
use std::path::{Path, PathBuf};
use support::Rng;

const SNAPSHOT: &str = include_str!("../generated/planar2.rs");
const REFRESH: &str = "dynreg generate robots/planar2/robot.toml -o tests/generated/planar2.rs";

fn repo() -> PathBuf {
    Path::new(support::REPO)
        .canonicalize()
        .expect("the repository root exists")
}

fn generate(spec: &Path) -> String {
    dynreg_codegen::generate_to_string(spec).unwrap_or_else(|e| panic!("{e}"))
}

/// With `DYNREG_BLESS=1` the test rewrites the snapshot instead of failing (then rebuild to
/// compile the new file).
#[test]
fn planar2_snapshot_is_up_to_date() {
    let fresh = generate(&repo().join("robots/planar2/robot.toml"));
    if fresh != SNAPSHOT && std::env::var_os("DYNREG_BLESS").is_some_and(|v| v == "1") {
        dynreg_codegen::write_atomically(&repo().join("tests/generated/planar2.rs"), &fresh)
            .unwrap_or_else(|e| panic!("{e}"));
        return;
    }
    if fresh != SNAPSHOT {
        let line = fresh
            .lines()
            .zip(SNAPSHOT.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| fresh.lines().count().min(SNAPSHOT.lines().count()))
            + 1;
        panic!(
            "tests/generated/planar2.rs is stale (first difference at line {line}); refresh it from the \
             repository root with `{REFRESH}` (or `cargo run -p dynreg-codegen --bin dynreg -- \
             generate robots/planar2/robot.toml -o tests/generated/planar2.rs`, or \
             `DYNREG_BLESS=1 cargo test -p dynreg-tests --test snapshot`)"
        );
    }
}

#[test]
fn the_snapshot_computes_what_the_robots_crate_computes() {
    use dynreg_robots::planar2::Planar2 as Built;
    use dynreg_tests::planar2_snapshot::Planar2 as Snapshot;
    let mut rng = Rng::new(7);
    for _ in 0..4 {
        let q: Vector<2> = rng.vector(3.0);
        let qd: Vector<2> = rng.vector(2.0);
        let u: Vector<2> = rng.vector(2.0);
        let lambda: Vector<2> = rng.vector(10.0);
        assert_eq!(
            Snapshot.inverse_dynamics(&q, &qd, &u, &lambda),
            Built.inverse_dynamics(&q, &qd, &u, &lambda)
        );
        assert_eq!(
            Snapshot.regressor(&q, &qd, &u),
            Built.regressor(&q, &qd, &u)
        );
        assert_eq!(Snapshot.tip_jacobian(&q), Built.tip_jacobian(&q));
    }
    assert_eq!(Snapshot::PARAM_NAMES, Built::PARAM_NAMES);
    assert_eq!(Snapshot::PARAM_KINDS, Built::PARAM_KINDS);
}

/// Every spec the project ships or tests with.
fn all_specs() -> Vec<PathBuf> {
    let root = repo();
    let mut specs: Vec<PathBuf> = std::fs::read_dir(root.join("robots"))
        .expect("robots/ is readable")
        .filter_map(|e| e.ok().map(|e| e.path().join("robot.toml")))
        .filter(|p| p.is_file())
        .collect();
    specs.sort();
    specs.push(root.join("tests/specs/hostile/robot.toml"));
    specs
}

#[test]
fn generation_is_deterministic_and_names_no_path_of_this_machine() {
    let root_text = repo().display().to_string();
    let home = std::env::var("HOME").ok().filter(|h| h.len() > 1);
    for spec in all_specs() {
        let first = generate(&spec);
        assert_header_is_portable(&spec, &first, &root_text, home.as_deref());
        assert_eq!(
            first,
            generate(&spec),
            "{}: two runs differ",
            spec.display()
        );
        // The same spec named through a relative, non-normalized path.
        let folder = spec.parent().and_then(Path::file_name).expect("a folder");
        let parent = spec.parent().and_then(Path::parent).expect("a parent");
        let relative = pathdiff(
            parent,
            &std::env::current_dir().expect("a working directory"),
        )
        .join(folder)
        .join(".")
        .join("robot.toml");
        assert_eq!(
            first,
            generate(&relative),
            "{} and {} give different output",
            spec.display(),
            relative.display()
        );
    }
}

/// `target` relative to `from` (both absolute).
fn pathdiff(target: &Path, from: &Path) -> PathBuf {
    let target: Vec<_> = target.components().collect();
    let from = from.canonicalize().expect("cwd exists");
    let from: Vec<_> = from.components().collect();
    let common = target.iter().zip(&from).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for c in &target[common..] {
        out.push(c);
    }
    out
}

/// The output names neither the repository's absolute path nor the home folder, and its header
/// names the spec as FOLDER/robot.toml and the URDF relative to it.
fn assert_header_is_portable(spec: &Path, source: &str, root_text: &str, home: Option<&str>) {
    assert!(
        !source.contains(root_text),
        "{}: the output names {root_text}",
        spec.display()
    );
    if let Some(home) = home {
        assert!(
            !source.contains(home),
            "{}: the output names {home}",
            spec.display()
        );
    }
    let header: Vec<&str> = source.lines().take_while(|l| l.starts_with("//")).collect();
    assert!(
        header[0].contains("@generated"),
        "{}: {}",
        spec.display(),
        header[0]
    );
    let folder = spec.parent().and_then(Path::file_name).expect("a folder");
    let named = format!("// spec: \"{}/robot.toml\"", folder.to_string_lossy());
    assert!(
        header.contains(&named.as_str()),
        "{}: header {header:?}",
        spec.display()
    );
    assert!(
        header
            .iter()
            .any(|l| l.starts_with("// urdf: \"") && l.ends_with("(relative to the spec)")),
        "{}: header {header:?}",
        spec.display()
    );
}
