//! The numeric dynamics against Pinocchio: every tests/fixtures/*.json and
//! tests/fixtures/mimic/*.json (URDFs with mimic joints that have no generated model), written by
//! tools/pinocchio_fixtures.py, and every tests/fixtures/floating/*.json (free-flyer models,
//! tools/pinocchio_floating_fixtures.py) is loaded with the URDF it names and compared point by
//! point.

use dynreg_codegen::model::{Model, load_urdf};
use dynreg_codegen::numeric::{FloatingRobot, NumericError, Robot};
use nalgebra::{DMatrix, DVector, Isometry3};
use serde_json::Value;
use std::path::{Path, PathBuf};

const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures");
const TOL: f64 = 1e-9;

fn fixture_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = [
        FIXTURES.to_string(),
        format!("{FIXTURES}/mimic"),
        format!("{FIXTURES}/floating"),
    ]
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

/// What the comparison reads of a fixed-base or a floating robot.
trait Oracle: Sized {
    fn new(model: &Model, gravity: [f64; 3]) -> Result<Self, NumericError>;
    fn joint_names(&self) -> &[String];
    fn link_names(&self) -> &[String];
    fn params(&self) -> DVector<f64>;
    fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64>;
    fn coriolis_and_friction(&self, q: &[f64], v: &[f64]) -> DVector<f64>;
    fn gravity_torque(&self, q: &[f64]) -> DVector<f64>;
    fn inverse_dynamics(&self, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64>;
    fn regressor(&self, q: &[f64], v: &[f64], a: &[f64]) -> DMatrix<f64>;
    fn frame_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, NumericError>;
    fn frame_jacobian(&self, q: &[f64], link: &str) -> Result<DMatrix<f64>, NumericError>;
}

macro_rules! oracle {
    ($t:ty) => {
        impl Oracle for $t {
            fn new(model: &Model, gravity: [f64; 3]) -> Result<Self, NumericError> {
                <$t>::new(model, gravity)
            }
            fn joint_names(&self) -> &[String] {
                <$t>::joint_names(self)
            }
            fn link_names(&self) -> &[String] {
                <$t>::link_names(self)
            }
            fn params(&self) -> DVector<f64> {
                <$t>::params(self)
            }
            fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
                <$t>::mass_matrix(self, q)
            }
            fn coriolis_and_friction(&self, q: &[f64], v: &[f64]) -> DVector<f64> {
                <$t>::coriolis_and_friction(self, q, v)
            }
            fn gravity_torque(&self, q: &[f64]) -> DVector<f64> {
                <$t>::gravity_torque(self, q)
            }
            fn inverse_dynamics(&self, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64> {
                <$t>::inverse_dynamics(self, q, v, a)
            }
            fn regressor(&self, q: &[f64], v: &[f64], a: &[f64]) -> DMatrix<f64> {
                <$t>::regressor(self, q, v, a)
            }
            fn frame_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, NumericError> {
                <$t>::frame_pose(self, q, link)
            }
            fn frame_jacobian(&self, q: &[f64], link: &str) -> Result<DMatrix<f64>, NumericError> {
                <$t>::frame_jacobian(self, q, link)
            }
        }
    };
}
oracle!(Robot);
oracle!(FloatingRobot);

fn check(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("fixture readable");
    let fx: Value = serde_json::from_str(&text).expect("fixture is JSON");
    let urdf = Path::new(REPO).join(fx["urdf"].as_str().expect("urdf path"));
    let model = match load_urdf(&urdf) {
        Ok(m) => m,
        Err(e) => return vec![format!("cannot load {}: {e}", urdf.display())],
    };
    match fx["base"].as_str() {
        Some("floating") => check_with::<FloatingRobot>(path, &fx, &model),
        None => check_with::<Robot>(path, &fx, &model),
        Some(other) => vec![format!("unknown base {other:?}")],
    }
}

fn check_with<R: Oracle>(path: &Path, fx: &Value, model: &Model) -> Vec<String> {
    let g = numbers(&fx["gravity"], "gravity");
    let robot = R::new(model, [g[0], g[1], g[2]]).expect("robot from a valid model");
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
    let floating = files
        .iter()
        .filter(|f| f.parent().is_some_and(|d| d.ends_with("floating")))
        .count();
    assert!(
        floating >= 6,
        "{floating} floating-base fixtures, expected 6"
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
