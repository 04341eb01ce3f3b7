//! `dynreg eval` as a user runs it: the built binary, real files, its JSON checked against
//! [`Robot`], and every kind of bad input rejected with a message and a non-zero exit.

use dynreg_codegen::model::load_urdf;
use dynreg_codegen::numeric::Robot;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn urdf(name: &str) -> PathBuf {
    Path::new(REPO).join("robots").join(name).join("robot.urdf")
}

/// `points.json` holding `contents` in a temporary folder of its own.
struct Points {
    path: PathBuf,
    // Removes the folder when the file is no longer used, pass or fail.
    _dir: tempfile::TempDir,
}

impl std::ops::Deref for Points {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

fn temp_file(test: &str, contents: &str) -> Points {
    let dir = tempfile::Builder::new()
        .prefix(&format!("dynreg-eval-{test}-"))
        .tempdir()
        .unwrap();
    let path = dir.path().join("points.json");
    std::fs::write(&path, contents).unwrap();
    Points { path, _dir: dir }
}

fn eval(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .arg("eval")
        .args(args)
        .output()
        .expect("run dynreg")
}

fn run_ok(args: &[&str]) -> Value {
    let out = eval(args);
    assert!(
        out.status.success(),
        "dynreg eval {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// Runs with bad input and returns stderr, checking the exit code and that nothing panicked.
fn run_err(args: &[&str]) -> String {
    let out = eval(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "dynreg eval {args:?} succeeded");
    assert!(
        !stderr.contains("panicked"),
        "dynreg eval {args:?} panicked: {stderr}"
    );
    assert!(
        out.stdout.is_empty(),
        "dynreg eval {args:?} printed a result"
    );
    stderr
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matrix_rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(numbers).collect()
}

fn assert_close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * y.abs().max(1.0),
            "{what}[{i}]: {x} vs {y}"
        );
    }
}

fn assert_rows(what: &str, rows: &[Vec<f64>], m: &nalgebra::DMatrix<f64>) {
    assert_eq!(rows.len(), m.nrows(), "{what}: row count");
    for (i, row) in rows.iter().enumerate() {
        let expected: Vec<f64> = m.row(i).iter().copied().collect();
        assert_close(&format!("{what} row {i}"), row, &expected);
    }
}

const PLANAR_POINTS: &str = r#"{"points": [
    {"q": [0.3, -1.1], "v": [0.5, 2.0], "a": [-1.0, 0.25]},
    {"q": [2.9, 0.4], "v": [-1.5, 0.0], "a": [0.0, 3.0], "note": "extra keys are ignored"}
]}"#;

#[test]
fn output_matches_the_numeric_robot() {
    let points = temp_file("ok", PLANAR_POINTS);
    let path = urdf("planar2");
    let out = run_ok(&[
        path.to_str().unwrap(),
        "--points",
        points.to_str().unwrap(),
        "--gravity",
        "0",
        "-9.81",
        "0",
    ]);
    let robot = Robot::new(&load_urdf(&path).unwrap(), [0.0, -9.81, 0.0]).unwrap();
    assert_eq!(out["joint_names"], serde_json::json!(["joint1", "joint2"]));
    assert_close(
        "params",
        &numbers(&out["params"]),
        robot.params().as_slice(),
    );
    let input: Value = serde_json::from_str(PLANAR_POINTS).unwrap();
    let results = out["points"].as_array().unwrap();
    assert_eq!(results.len(), 2);
    for (p, r) in input["points"].as_array().unwrap().iter().zip(results) {
        let (q, v, a) = (numbers(&p["q"]), numbers(&p["v"]), numbers(&p["a"]));
        assert_rows("M", &matrix_rows(&r["M"]), &robot.mass_matrix(&q));
        assert_close(
            "c",
            &numbers(&r["c"]),
            robot.coriolis_and_friction(&q, &v).as_slice(),
        );
        assert_close("g", &numbers(&r["g"]), robot.gravity_torque(&q).as_slice());
        let tau = robot.inverse_dynamics(&q, &v, &a);
        assert_close("tau", &numbers(&r["tau"]), tau.as_slice());
        assert_rows("Y", &matrix_rows(&r["Y"]), &robot.regressor(&q, &v, &a));
        // The default frame is the end of the first chain.
        assert_eq!(r["fk"]["frame"], "tip");
        let pose = robot.frame_pose(&q, "tip").unwrap();
        assert_close(
            "p",
            &numbers(&r["fk"]["p"]),
            pose.translation.vector.as_slice(),
        );
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        let rot = nalgebra::DMatrix::from_fn(3, 3, |i, j| rot[(i, j)]);
        assert_rows("R", &matrix_rows(&r["fk"]["R"]), &rot);
        assert_rows(
            "J",
            &matrix_rows(&r["J"]),
            &robot.frame_jacobian(&q, "tip").unwrap(),
        );
    }
}

#[test]
fn frame_and_default_gravity() {
    let points = temp_file(
        "frame",
        r#"{"points":[{"q":[0.1,0.2,0.3,0.4,0.5,0.6],"v":[0,0,0,0,0,0],"a":[0,0,0,0,0,0]}]}"#,
    );
    let path = urdf("ur5");
    let out = run_ok(&[
        path.to_str().unwrap(),
        "--points",
        points.to_str().unwrap(),
        "--frame",
        "forearm_link",
    ]);
    let robot = Robot::new(&load_urdf(&path).unwrap(), [0.0, 0.0, -9.81]).unwrap();
    let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
    let r = &out["points"][0];
    assert_eq!(r["fk"]["frame"], "forearm_link");
    assert_close("g", &numbers(&r["g"]), robot.gravity_torque(&q).as_slice());
    assert_close(
        "tau = g at rest",
        &numbers(&r["tau"]),
        robot.gravity_torque(&q).as_slice(),
    );
    assert_rows(
        "J",
        &matrix_rows(&r["J"]),
        &robot.frame_jacobian(&q, "forearm_link").unwrap(),
    );
}

#[test]
fn a_pinocchio_fixture_can_be_fed_back() {
    let fixture = Path::new(REPO).join("tests/fixtures/planar2.json");
    let Ok(text) = std::fs::read_to_string(&fixture) else {
        panic!("missing {}", fixture.display());
    };
    let fx: Value = serde_json::from_str(&text).unwrap();
    let out = run_ok(&[
        urdf("planar2").to_str().unwrap(),
        "--points",
        fixture.to_str().unwrap(),
        "--gravity",
        "0",
        "-9.81",
        "0",
    ]);
    for (theirs, ours) in fx["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(out["points"].as_array().unwrap())
    {
        for key in ["c", "g", "tau"] {
            let (a, b) = (numbers(&ours[key]), numbers(&theirs[key]));
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-9 * y.abs().max(1.0),
                    "{key}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    let planar = urdf("planar2");
    let planar = planar.to_str().unwrap();
    let good = temp_file("good", PLANAR_POINTS);
    let good = good.to_str().unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("bad-json", "{\"points\": [".to_string(), "invalid JSON"),
        (
            "no-points",
            "{\"states\": []}".to_string(),
            "missing field `points`",
        ),
        ("not-array", "{\"points\": 3}".to_string(), "not an array"),
        ("empty", "{\"points\": []}".to_string(), "empty"),
        (
            "not-object",
            "{\"points\": [1]}".to_string(),
            "points[0] is not an object",
        ),
        (
            "missing-v",
            r#"{"points":[{"q":[0,0],"a":[0,0]}]}"#.to_string(),
            "points[0].v: missing",
        ),
        (
            "short-q",
            r#"{"points":[{"q":[0],"v":[0,0],"a":[0,0]}]}"#.to_string(),
            "points[0].q: has 1 entries",
        ),
        (
            "long-a",
            r#"{"points":[{"q":[0,0],"v":[0,0],"a":[0,0,0]}]}"#.to_string(),
            "points[0].a: has 3 entries",
        ),
        (
            "nan",
            r#"{"points":[{"q":[0,"NaN"],"v":[0,0],"a":[0,0]}]}"#.to_string(),
            "points[0].q: entry 1",
        ),
        (
            "null",
            r#"{"points":[{"q":[0,0],"v":[null,0],"a":[0,0]}]}"#.to_string(),
            "points[0].v: entry 0",
        ),
        (
            "huge",
            r#"{"points":[{"q":[0,0],"v":[0,0],"a":[1e999,0]}]}"#.to_string(),
            "points.json",
        ),
        (
            "second",
            r#"{"points":[{"q":[0,0],"v":[0,0],"a":[0,0]},{"q":[0,0],"v":[0,0]}]}"#.to_string(),
            "points[1].a: missing",
        ),
    ];
    for (name, contents, expected) in cases {
        let path = temp_file(name, &contents);
        let stderr = run_err(&[planar, "--points", path.to_str().unwrap()]);
        assert!(
            stderr.contains(expected),
            "{name}: expected `{expected}` in: {stderr}"
        );
    }

    let stderr = run_err(&["/nonexistent/robot.urdf", "--points", good]);
    assert!(stderr.contains("/nonexistent/robot.urdf"), "{stderr}");
    let stderr = run_err(&[planar, "--points", "/nonexistent/points.json"]);
    assert!(stderr.contains("/nonexistent/points.json"), "{stderr}");
    let stderr = run_err(&[planar, "--points", good, "--frame", "no_such_link"]);
    assert!(stderr.contains("no_such_link"), "{stderr}");
    let stderr = run_err(&[planar, "--points", good, "--gravity", "0", "nan", "0"]);
    assert!(stderr.contains("gravity"), "{stderr}");
    run_err(&[planar, "--points", good, "--gravity", "0", "-9.81"]);
    run_err(&[planar]);
    // A file that is not a URDF.
    let stderr = run_err(&[good, "--points", good]);
    assert!(stderr.contains("error"), "{stderr}");
}

/// Feeds every floating-base Pinocchio fixture to `dynreg eval --floating` (each point's q, v, a;
/// every frame in turn would be slow, so the last one) and compares all it prints, 1e-9 relative.
#[test]
fn floating_fixtures_agree_through_eval() {
    let folder = Path::new(REPO).join("tests/fixtures/floating");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(
        files.len() >= 6,
        "floating fixtures missing in {}",
        folder.display()
    );
    for fixture in files {
        let fx: Value = serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
        let urdf = Path::new(REPO).join(fx["urdf"].as_str().unwrap());
        let frame = fx["points"][0]["frames"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()["frame"]
            .as_str()
            .unwrap()
            .to_string();
        let out = run_ok(&[
            urdf.to_str().unwrap(),
            "--points",
            fixture.to_str().unwrap(),
            "--floating",
            "--frame",
            &frame,
        ]);
        let name = fixture.file_name().unwrap().to_string_lossy().into_owned();
        let n = fx["joint_names"].as_array().unwrap().len();
        assert_eq!(out["base"], "floating", "{name}");
        assert_eq!(
            (out["nq"].as_u64(), out["nv"].as_u64()),
            (Some(7 + n as u64), Some(6 + n as u64))
        );
        let close = |what: &str, a: &[f64], b: &[f64]| {
            assert_eq!(a.len(), b.len(), "{name} {what}: lengths");
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-9 * y.abs().max(1.0),
                    "{name} {what}[{i}]: {x} vs Pinocchio {y}"
                );
            }
        };
        close("params", &numbers(&out["params"]), &numbers(&fx["params"]));
        for (theirs, ours) in fx["points"]
            .as_array()
            .unwrap()
            .iter()
            .zip(out["points"].as_array().unwrap())
        {
            for key in ["c", "g", "tau"] {
                close(key, &numbers(&ours[key]), &numbers(&theirs[key]));
            }
            for key in ["M", "Y"] {
                close(
                    key,
                    &matrix_rows(&ours[key]).concat(),
                    &matrix_rows(&theirs[key]).concat(),
                );
            }
            let f = theirs["frames"].as_array().unwrap().last().unwrap();
            close("p", &numbers(&ours["fk"]["p"]), &numbers(&f["p"]));
            close(
                "R",
                &matrix_rows(&ours["fk"]["R"]).concat(),
                &matrix_rows(&f["R"]).concat(),
            );
            close(
                "J",
                &matrix_rows(&ours["J"]).concat(),
                &matrix_rows(&f["J"]).concat(),
            );
        }
    }
}

#[test]
fn floating_bad_input_is_an_error() {
    let ur5 = urdf("ur5");
    let ur5 = ur5.to_str().unwrap();
    let zeros = |k: usize| format!("[{}]", vec!["0"; k].join(","));
    let point = |q: &str, v: &str| format!(r#"{{"points":[{{"q":{q},"v":{v},"a":{v}}}]}}"#);
    let unit_q = "[0,0,0, 0,0,0,1, 0,0,0,0,0,0]";
    let cases = [
        (
            "fixed-length-q",
            point(&zeros(6), &zeros(12)),
            "points[0].q: has 6 entries, a floating robot with 6 joints has nq = 7 + 6 = 13",
        ),
        (
            "short-v",
            point(unit_q, &zeros(6)),
            "points[0].v: has 6 entries, a floating robot with 6 joints has nv = 6 + 6 = 12",
        ),
        (
            "zero-quaternion",
            point(&zeros(13), &zeros(12)),
            "points[0].q: the base quaternion q[3..7] = [0.0, 0.0, 0.0, 0.0] has norm 0, not 1",
        ),
        (
            "long-quaternion",
            point("[0,0,0, 0,0,0.6,0.8000001, 0,0,0,0,0,0]", &zeros(12)),
            "divide it by its norm",
        ),
    ];
    for (name, contents, expected) in cases {
        let path = temp_file(name, &contents);
        let stderr = run_err(&[ur5, "--floating", "--points", path.to_str().unwrap()]);
        assert!(
            stderr.contains(expected),
            "{name}: expected `{expected}` in: {stderr}"
        );
    }
    // A unit quaternion written to 17 digits is accepted.
    let ok = temp_file(
        "unit",
        &point("[0,0,0, 0,0,0.6,0.8, 0,0,0,0,0,0]", &zeros(12)),
    );
    let out = run_ok(&[ur5, "--floating", "--points", ok.to_str().unwrap()]);
    assert_eq!(numbers(&out["points"][0]["tau"]).len(), 12);
    // The gripper's root carries no mass: on a floating base D would be singular.
    let gripper = urdf("gripper");
    let path = temp_file("gripper", &point(&zeros(10), &zeros(9)));
    let stderr = run_err(&[
        gripper.to_str().unwrap(),
        "--floating",
        "--points",
        path.to_str().unwrap(),
    ]);
    assert!(
        stderr.contains("--floating") && stderr.contains("a floating base needs mass"),
        "{stderr}"
    );
}
