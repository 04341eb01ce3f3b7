//! The output writer (`dynreg generate -o`, `Builder`): never overwrites an input, never opens a
//! device, FIFO or socket, writes through symlinks, refuses read-only targets and keeps the
//! permissions of writable ones; `-o -` and `-o /dev/stdout` print.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const PLANAR2_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar2/robot.urdf");
const PLANAR2_SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar2/robot.toml");

/// Runs the CLI, killing it if it has not finished within 60 s (a hang is a failure).
fn dynreg(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the dynreg binary runs");
    let start = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("dynreg {args:?} hangs");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A folder with a copy of planar2 (`robot.toml`, `robot.urdf`).
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("writer")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    std::fs::copy(PLANAR2_URDF, dir.join("robot.urdf")).expect("URDF copied");
    std::fs::copy(PLANAR2_SPEC, dir.join("robot.toml")).expect("spec copied");
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

fn expected() -> String {
    dynreg_codegen::generate_to_string(PLANAR2_SPEC).expect("planar2 generates")
}

#[test]
fn refuses_to_overwrite_an_input() {
    let dir = scratch("inputs");
    let spec = dir.join("robot.toml");
    let urdf = dir.join("robot.urdf");
    let before = (std::fs::read(&spec).unwrap(), std::fs::read(&urdf).unwrap());
    std::fs::hard_link(&spec, dir.join("alias.toml")).expect("hard link");
    let by_other_name = dir.join("sub/../robot.urdf");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    for (target, input) in [
        (spec.clone(), "robot.toml"),
        (urdf.clone(), "robot.urdf"),
        (dir.join("alias.toml"), "robot.toml"),
        (by_other_name, "robot.urdf"),
    ] {
        let out = dynreg(&["generate", s(&spec), "-o", s(&target)]);
        assert_eq!(out.status.code(), Some(1), "{target:?} accepted");
        let e = stderr(&out);
        assert!(e.contains("is the input") && e.contains(input), "{e}");
        // --check neither reads it as output nor suggests the destructive command.
        let out = dynreg(&["generate", s(&spec), "--check", "-o", s(&target)]);
        assert_eq!(out.status.code(), Some(1));
        let e = stderr(&out);
        assert!(
            e.contains("is the input") && !e.contains("regenerate with"),
            "{e}"
        );
    }
    assert_eq!(
        before,
        (std::fs::read(&spec).unwrap(), std::fs::read(&urdf).unwrap())
    );
}

#[test]
fn builder_refuses_to_overwrite_an_input() {
    // The spec names its URDF `planar2.rs`: the module file it would write into the same folder.
    let dir = scratch("builder_input");
    std::fs::rename(dir.join("robot.urdf"), dir.join("planar2.rs")).unwrap();
    let spec = dir.join("planar2.toml");
    std::fs::write(
        &spec,
        std::fs::read_to_string(dir.join("robot.toml"))
            .unwrap()
            .replace("robot.urdf", "planar2.rs"),
    )
    .unwrap();
    let urdf_before = std::fs::read(dir.join("planar2.rs")).unwrap();
    let e = dynreg_codegen::Builder::new()
        .spec(&spec)
        .out_dir(&dir)
        .quiet()
        .generate()
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("is the input") && e.contains("planar2.rs"),
        "{e}"
    );
    assert_eq!(std::fs::read(dir.join("planar2.rs")).unwrap(), urdf_before);
}

#[cfg(unix)]
#[test]
fn refuses_fifos_and_devices_without_opening_them() {
    let dir = scratch("special");
    let fifo = dir.join("out.fifo");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let spec = dir.join("robot.toml");
    for args in [
        vec!["generate", s(&spec), "-o", s(&fifo)],
        vec!["generate", s(&spec), "--check", "-o", s(&fifo)],
    ] {
        let out = dynreg(&args);
        assert_eq!(out.status.code(), Some(1));
        let e = stderr(&out);
        assert!(e.contains("is not a regular file (a FIFO)"), "{e}");
    }
    let out = dynreg(&["generate", s(&spec), "-o", "/dev/null"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("/dev/null: is not a regular file (a device)"));
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(!meta.is_file(), "/dev/null is still a device");
    let out = dynreg(&["generate", s(&spec), "-o", s(&dir)]);
    assert!(
        stderr(&out).contains("is not a regular file (a folder)"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn dash_and_dev_stdout_print() {
    let dir = scratch("stdout");
    let spec = dir.join("robot.toml");
    for target in ["-", "/dev/stdout"] {
        let out = dynreg(&["generate", s(&spec), "-o", target]);
        assert!(out.status.success(), "{}", stderr(&out));
        let printed = String::from_utf8(out.stdout).unwrap();
        assert_eq!(printed.lines().count(), expected().lines().count());
    }
    let out = dynreg(&["generate", s(&spec), "--check", "-o", "-"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("not standard output"));
}

#[cfg(unix)]
#[test]
fn writes_through_a_symlink() {
    let dir = scratch("symlink");
    let target = dir.join("real.rs");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.rs");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = dynreg(&["generate", s(&dir.join("robot.toml")), "-o", s(&link)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let written = std::fs::read_to_string(&target).unwrap();
    assert_eq!(written.lines().count(), expected().lines().count());
    // A dangling symlink is refused: there is no file to write through to.
    let dangling = dir.join("dangling.rs");
    std::os::unix::fs::symlink(dir.join("missing.rs"), &dangling).unwrap();
    let out = dynreg(&["generate", s(&dir.join("robot.toml")), "-o", s(&dangling)]);
    assert!(
        stderr(&out).contains("is a symlink to a missing file"),
        "{}",
        stderr(&out)
    );
}

#[cfg(unix)]
#[test]
fn keeps_permissions_and_refuses_read_only_targets() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = scratch("permissions");
    let spec = dir.join("robot.toml");
    let shared = dir.join("shared.rs");
    std::fs::write(&shared, "old").unwrap();
    std::fs::set_permissions(&shared, std::fs::Permissions::from_mode(0o664)).unwrap();
    let out = dynreg(&["generate", s(&spec), "-o", s(&shared)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mode = std::fs::metadata(&shared).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o664);
    assert_ne!(std::fs::read_to_string(&shared).unwrap(), "old");

    let locked = dir.join("locked.rs");
    std::fs::write(&locked, "old").unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o444)).unwrap();
    let out = dynreg(&["generate", s(&spec), "-o", s(&locked)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("is read-only; refusing to replace it"));
    assert_eq!(std::fs::read_to_string(&locked).unwrap(), "old");
    let mode = std::fs::metadata(&locked).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o444);
}
