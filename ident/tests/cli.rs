//! The `dynreg-ident` command line end to end on a robot.toml it has never seen (the UR5 with
//! standard bodies and viscous friction on one joint, written here): excite, a simulated log of
//! the designed trajectory, estimate with the consistent fit, validate on another log, export,
//! and the exported URDF and robot.toml read back by the generator give the consistent λ.

// Per-joint quantities of several vectors are compared by one joint index.
#![allow(clippy::needless_range_loop)]

use dynreg_codegen::{Spec, derive};
use dynreg_ident::cli::{ParamsFile, read_coefficients};
use dynreg_ident::study::{SensorNoise, exact, measured};
use dynreg_ident::{Model, Samples, SpecModel, consistent};
use std::path::Path;
use std::process::Command;

fn run(args: &[&str], cwd: &Path) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dynreg-ident"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// t, q and τ only, as most arms log them.
fn write_log(path: &Path, s: &Samples) {
    let n = s.q[0].len();
    let mut text = String::from("t");
    for j in 0..n {
        text += &format!(",q{j}");
    }
    for j in 0..n {
        text += &format!(",tau{j}");
    }
    text.push('\n');
    let tau = s.tau.as_ref().unwrap();
    for k in 0..s.len() {
        text += &format!("{}", s.t[k]);
        for v in s.q[k].iter().chain(&tau[k]) {
            text += &format!(",{v}");
        }
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn excite_estimate_validate_export() {
    let scratch = tempfile::tempdir().unwrap();
    let d = scratch.path().to_path_buf();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/ur5/robot.urdf")
        .canonicalize()
        .unwrap();
    let spec_text = format!(
        "urdf = \"{}\"\ntip = \"tool0\"\nstandard_bodies = true\n\n[[joint]]\nname = \"elbow_joint\"\nviscous = 0.5\nuncertain = [\"viscous\"]\n",
        urdf.display()
    );
    std::fs::write(d.join("arm.toml"), &spec_text).unwrap();

    let (ok, out, err) = run(
        &[
            "excite",
            "arm.toml",
            "-o",
            "exc.csv",
            "--coefficients",
            "exc.json",
            "--evaluations",
            "300",
            "--rate",
            "50",
        ],
        &d,
    );
    assert!(ok, "{out}{err}");
    assert!(
        out.contains("37 base parameters") && out.contains("before") && out.contains("after"),
        "{out}"
    );
    let header = std::fs::read_to_string(d.join("exc.csv")).unwrap();
    assert!(
        header.starts_with("t,q0,q1,q2,q3,q4,q5,qd0,"),
        "{}",
        &header[..60]
    );

    // The arm: the designed trajectory on perturbed parameters, 20-bit encoders, 1 % torque noise.
    let trajectory = read_coefficients(&d.join("exc.json")).unwrap();
    let (spec, model) = Spec::load(&d.join("arm.toml")).unwrap();
    let full = SpecModel::new(derive(&model, &spec).unwrap());
    let truth = consistent::perturbed(&full.param_kinds(), &full.nominal(), 0.1, 8);
    let noise = SensorNoise {
        encoder_bits: 20,
        torque_fraction: 0.01,
        seed: 3,
    };
    let (log, _) = measured(
        &exact(&full, &truth, &trajectory, 500.0, 1.0),
        &noise,
        "log.csv",
    );
    write_log(
        &d.join("log.csv"),
        &Samples {
            t: log.t.clone(),
            q: log.q.clone(),
            qd: vec![],
            qdd: vec![],
            tau: log.tau.clone(),
        },
    );
    let other = dynreg_ident::fourier::Fourier {
        offset: trajectory.offset.iter().map(|x| x + 0.1).collect(),
        ..trajectory.clone()
    };
    let (vlog, _) = measured(
        &exact(&full, &truth, &other, 500.0, 1.0),
        &SensorNoise { seed: 4, ..noise },
        "val.csv",
    );
    write_log(
        &d.join("val.csv"),
        &Samples {
            t: vlog.t.clone(),
            q: vlog.q.clone(),
            qd: vec![],
            qdd: vec![],
            tau: vlog.tau.clone(),
        },
    );

    let (ok, out, err) = run(
        &[
            "estimate",
            "arm.toml",
            "log.csv",
            "--consistent",
            "--decimate",
            "5",
            "-o",
            "params.json",
        ],
        &d,
    );
    assert!(ok, "{out}{err}");
    assert!(
        out.contains("weighted least squares")
            && out.contains("elbow_joint.viscous")
            && out.contains("consistent vs unconstrained"),
        "{out}"
    );
    let params: ParamsFile =
        serde_json::from_str(&std::fs::read_to_string(d.join("params.json")).unwrap()).unwrap();
    let consistent = params.consistent.expect("consistent λ");
    let viscous = consistent
        .names
        .iter()
        .position(|n| n == "elbow_joint.viscous")
        .unwrap();
    let true_viscous = truth[full
        .param_names()
        .iter()
        .position(|n| n == "elbow_joint.viscous")
        .unwrap()];
    assert!(
        (consistent.values[viscous] - true_viscous).abs() < 0.1 * true_viscous,
        "{} vs {true_viscous}",
        consistent.values[viscous]
    );

    let (ok, out, err) = run(
        &[
            "validate",
            "arm.toml",
            "params.json",
            "val.csv",
            "--decimate",
            "5",
            "--plots",
            "plots",
        ],
        &d,
    );
    assert!(ok, "{out}{err}");
    assert!(
        out.contains("R²") && d.join("plots/tau_elbow_joint.svg").is_file(),
        "{out}"
    );
    let (ok, out, err) = run(
        &[
            "validate",
            "arm.toml",
            "params.json",
            "val.csv",
            "--consistent",
        ],
        &d,
    );
    assert!(ok, "{out}{err}");

    let (ok, out, err) = run(
        &[
            "export",
            "arm.toml",
            "params.json",
            "--urdf",
            "identified.urdf",
            "--toml",
            "identified.toml",
        ],
        &d,
    );
    assert!(ok, "{out}{err}");
    // Read back by the generator: the nominal λ of the exported files is the consistent λ.
    let (spec2, model2) = Spec::load(&d.join("identified.toml")).unwrap();
    let back = SpecModel::new(derive(&model2, &spec2).unwrap());
    assert_eq!(back.param_names(), consistent.names);
    for (k, (a, b)) in back.nominal().iter().zip(&consistent.values).enumerate() {
        let scale = consistent.values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(
            (a - b).abs() <= 1e-9 * scale,
            "{}: exported {a} vs fitted {b}",
            consistent.names[k]
        );
    }

    // Bad input: a log of another arm, and a parameter file of another spec.
    std::fs::write(d.join("short.csv"), "t,q0,q1,tau0,tau1\n0,0,0,0,0\n").unwrap();
    let (ok, _, err) = run(&["estimate", "arm.toml", "short.csv"], &d);
    assert!(
        !ok && err.contains("short.csv:1") && err.contains("missing column `q2`"),
        "{err}"
    );
    std::fs::write(d.join("other.json"), r#"{"spec":"x","base":{"names":["a"],"values":[1]},"noise_std":[],"residual_rms":[],"condition":1,"consistent":null}"#).unwrap();
    let (ok, _, err) = run(&["validate", "arm.toml", "other.json", "val.csv"], &d);
    assert!(
        !ok && err.contains("other.json") && err.contains("no value for parameter"),
        "{err}"
    );
    let (ok, _, err) = run(
        &["export", "arm.toml", "other.json", "--urdf", "x.urdf"],
        &d,
    );
    assert!(!ok && err.contains("no consistent parameters"), "{err}");
}
