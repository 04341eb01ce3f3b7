//! `dynreg inspect` run as a process on a good and a bad URDF.

use std::path::PathBuf;
use std::process::Command;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/urdf")
        .join(name)
}

#[test]
fn inspect_good_file() {
    let output = Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .arg("inspect")
        .arg(data("two_link.urdf"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run dynreg: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    for needle in [
        "robot `two_link`",
        "joint order (2 DoF)",
        "upper --[revolute shoulder, dof 0]",
        "tool --[fixed tool_joint]",
        "body 1 (joint elbow, frame fore): links fore, tool",
        // Body 1: 0.5 kg at x 0.2 plus 0.2 kg at x 0.4 → 0.7 kg, m·cx = 0.18.
        "mass 0.7",
        "1.800000e-1",
        "standard parameters",
        "frames",
        "warnings: 0",
    ] {
        assert!(stdout.contains(needle), "missing {needle:?} in:\n{stdout}");
    }
    // Tree indentation grows with depth.
    assert!(stdout.contains("\n        tool --["), "{stdout}");
}

#[test]
fn inspect_bad_file_fails_with_message() {
    let output = Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .arg("inspect")
        .arg(data("zero_axis.urdf"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run dynreg: {e}"));
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    for needle in ["error:", "zero_axis.urdf", "joint `elbow`", "field `axis`"] {
        assert!(stderr.contains(needle), "missing {needle:?} in: {stderr}");
    }
    assert!(output.stdout.is_empty());
}

#[test]
fn inspect_missing_file_fails() {
    let output = Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .args(["inspect", "/nonexistent/robot.urdf"])
        .output()
        .unwrap_or_else(|e| panic!("cannot run dynreg: {e}"));
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("cannot read"));
}

fn inspect(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .arg("inspect")
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run dynreg: {e}"))
}

#[test]
fn inspect_floating_base() {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let solo = repo.join("tests/floating/solo12.urdf");
    let output = inspect(&[solo.as_os_str(), "--floating".as_ref()]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for needle in [
        "floating base (free-flyer root, Pinocchio's convention): nq = 7 + 12 = 19, nv = 6 + 12 = 18",
        "qx qy qz qw",
        "base body (frame base_link): links base_link",
        "mass 1.16115091",
    ] {
        assert!(stdout.contains(needle), "missing {needle:?} in:\n{stdout}");
    }

    // A root that carries nothing cannot float.
    let gripper = repo.join("robots/gripper/robot.urdf");
    let output = inspect(&[gripper.as_os_str(), "--floating".as_ref()]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains("--floating") && stderr.contains("a floating base needs mass"),
        "{stderr}"
    );

    // A spec with base = "floating": the floating section, and the generated functions' counts.
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("robot.toml");
    let ur5 = repo.join("robots/ur5/robot.urdf");
    std::fs::write(
        &spec,
        format!(
            "urdf = {:?}\ntip = \"tool0\"\nbase = \"floating\"\nstandard_bodies = true\n",
            ur5.to_str().unwrap()
        ),
    )
    .unwrap();
    let output = inspect(&[ur5.as_os_str(), "--spec".as_ref(), spec.as_os_str()]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        stdout.matches("floating base (free-flyer root").count(),
        1,
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "operations of the generated floating-base functions (dynreg::FloatingBase, nq = 13, \
             nv = 12), λ at run time (70 parameters):"
        ),
        "{stdout}"
    );
    for name in [
        "inverse_dynamics",
        "mass_matrix",
        "regressor",
        "tip_jacobian_dot_v",
    ] {
        assert!(stdout.contains(&format!("\n  {name} ")), "{name}: {stdout}");
    }
}
