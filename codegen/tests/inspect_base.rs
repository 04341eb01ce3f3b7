//! `dynreg inspect --spec` prints the base-parameter table.

use std::path::PathBuf;
use std::process::Command;

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

#[test]
fn inspect_prints_the_base_parameter_table() {
    let output = Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .arg("inspect")
        .arg(robots().join("planar2/robot.urdf"))
        .arg("--spec")
        .arg(robots().join("planar2_base/robot.toml"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run dynreg: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    for needle in [
        "base parameters: rank B = 6 of P = 20",
        "    0  link1.mcx + 0.5*link2.m\n",
        "    2  link1.Izz + 0.25*link2.m\n",
        "    5  link2.Izz\n",
        "regrouped into the base parameters (1): link2.m\n",
        "unidentifiable, never enter (13; 13 structurally zero): link1.m, link1.mcz,",
        "condition number of the scaled base regressor:",
        "regroupings: 1 fold to zero in the expression graph",
        // The generated base model's own counts: 6 regressor columns.
        "operations of the generated functions, λ at run time (6 parameters)",
    ] {
        assert!(stdout.contains(needle), "missing {needle:?} in:\n{stdout}");
    }
}
