//! The numeric dynamics against Pinocchio: every tests/fixtures/*.json and
//! tests/fixtures/mimic/*.json (URDFs with mimic joints that have no generated model), written by
//! tools/pinocchio_fixtures.py, is loaded with the URDF it names and compared point by point.

use dynreg_codegen::model::load_urdf;
use dynreg_codegen::numeric::Robot;
use nalgebra::DMatrix;
use serde_json::Value;
use std::path::{Path, PathBuf};

const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures");
const TOL: f64 = 1e-9;

fn fixture_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = [FIXTURES.to_string(), format!("{FIXTURES}/mimic")]
        .iter()
        .flat_map(|folder| {
            std::fs::read_dir(folder)
                .unwrap_or_else(|e| panic!("cannot read {folder}: {e}"))
                .map(|entry| entry.expect("directory entry").path())
        })
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

fn numbers(v: &Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("{what}: {x} is not a number"))
        })
        .collect()
}

fn matrix(v: &Value, what: &str) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap_or_else(|| panic!("{what}: not an array of rows"))
        .iter()
        .enumerate()
        .map(|(i, r)| numbers(r, &format!("{what} row {i}")))
        .collect();
    let ncols = rows.first().map_or(0, Vec::len);
    assert!(rows.iter().all(|r| r.len() == ncols), "{what}: ragged rows");
    DMatrix::from_fn(rows.len(), ncols, |i, j| rows[i][j])
}

/// Records a mismatch unless |a − b| ≤ TOL·max(1, |b|) entry by entry.
fn compare(errors: &mut Vec<String>, what: &str, ours: &DMatrix<f64>, theirs: &DMatrix<f64>) {
    if ours.shape() != theirs.shape() {
        errors.push(format!(
            "{what}: shape {:?} vs Pinocchio {:?}",
            ours.shape(),
            theirs.shape()
        ));
        return;
    }
    let worst = ours
        .iter()
        .zip(theirs.iter())
        .enumerate()
        .map(|(k, (a, b))| (k, (a - b).abs() / b.abs().max(1.0)))
        .fold(
            (0, 0.0),
            |acc, x| if x.1 > acc.1 || x.1.is_nan() { x } else { acc },
        );
    // NaN fails this too.
    if worst.1.is_nan() || worst.1 > TOL {
        let (i, j) = (worst.0 % ours.nrows(), worst.0 / ours.nrows());
        errors.push(format!(
            "{what}[{i},{j}]: ours {} vs Pinocchio {} (relative {:e})",
            ours[(i, j)],
            theirs[(i, j)],
            worst.1
        ));
    }
}

fn column(v: Vec<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, &v)
}

fn check(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("fixture readable");
    let fx: Value = serde_json::from_str(&text).expect("fixture is JSON");
    let urdf = Path::new(REPO).join(fx["urdf"].as_str().expect("urdf path"));
    let model = match load_urdf(&urdf) {
        Ok(m) => m,
        Err(e) => return vec![format!("cannot load {}: {e}", urdf.display())],
    };
    let g = numbers(&fx["gravity"], "gravity");
    let robot = Robot::new(&model, [g[0], g[1], g[2]]).expect("robot from a valid model");
    let mut errors = Vec::new();

    let names: Vec<String> = fx["joint_names"]
        .as_array()
        .expect("joint_names")
        .iter()
        .map(|n| n.as_str().expect("joint name").to_string())
        .collect();
    if names != robot.joint_names() {
        return vec![format!(
            "joint order {:?} vs fixture {:?}",
            robot.joint_names(),
            names
        )];
    }
    compare(
        &mut errors,
        "params",
        &column(robot.params().as_slice().to_vec()),
        &column(numbers(&fx["params"], "params")),
    );

    let points = fx["points"].as_array().expect("points");
    assert!(!points.is_empty(), "{}: no points", path.display());
    for (k, p) in points.iter().enumerate() {
        let q = numbers(&p["q"], "q");
        let v = numbers(&p["v"], "v");
        let a = numbers(&p["a"], "a");
        let at = |what: &str| format!("point {k} {what}");
        compare(
            &mut errors,
            &at("M"),
            &robot.mass_matrix(&q),
            &matrix(&p["M"], "M"),
        );
        compare(
            &mut errors,
            &at("c"),
            &column(robot.coriolis_and_friction(&q, &v).as_slice().to_vec()),
            &column(numbers(&p["c"], "c")),
        );
        compare(
            &mut errors,
            &at("g"),
            &column(robot.gravity_torque(&q).as_slice().to_vec()),
            &column(numbers(&p["g"], "g")),
        );
        compare(
            &mut errors,
            &at("tau"),
            &column(robot.inverse_dynamics(&q, &v, &a).as_slice().to_vec()),
            &column(numbers(&p["tau"], "tau")),
        );
        compare(
            &mut errors,
            &at("Y"),
            &robot.regressor(&q, &v, &a),
            &matrix(&p["Y"], "Y"),
        );
        let frames = p["frames"].as_array().expect("frames");
        if frames.len() != robot.link_names().len() {
            errors.push(format!(
                "point {k}: {} frames in the fixture, {} links here",
                frames.len(),
                robot.link_names().len()
            ));
        }
        for f in frames {
            let name = f["frame"].as_str().expect("frame name");
            let pose = match robot.frame_pose(&q, name) {
                Ok(pose) => pose,
                Err(e) => {
                    errors.push(format!("point {k}: {e}"));
                    continue;
                }
            };
            let rot = pose.rotation.to_rotation_matrix().into_inner();
            compare(
                &mut errors,
                &at(&format!("{name} p")),
                &column(pose.translation.vector.as_slice().to_vec()),
                &column(numbers(&f["p"], "p")),
            );
            compare(
                &mut errors,
                &at(&format!("{name} R")),
                &DMatrix::from_fn(3, 3, |i, j| rot[(i, j)]),
                &matrix(&f["R"], "R"),
            );
            compare(
                &mut errors,
                &at(&format!("{name} J")),
                &robot.frame_jacobian(&q, name).expect("known frame"),
                &matrix(&f["J"], "J"),
            );
        }
    }
    errors
}

#[test]
fn numeric_dynamics_match_pinocchio() {
    let files = fixture_files();
    assert!(
        !files.is_empty(),
        "no fixtures in {FIXTURES}; run tools/pinocchio_fixtures.py"
    );
    let mut failures = Vec::new();
    for file in &files {
        let errors = check(file);
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        if errors.is_empty() {
            eprintln!("{name}: ok");
        } else {
            eprintln!("{name}: {} mismatches", errors.len());
            for e in errors.iter().take(10) {
                eprintln!("    {e}");
            }
            failures.push(name);
        }
    }
    assert!(failures.is_empty(), "disagree with Pinocchio: {failures:?}");
}
