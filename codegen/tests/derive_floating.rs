//! The symbolic floating-base functions (`base = "floating"`), evaluated straight from the
//! derived graph, against Pinocchio's free-flyer fixtures (tests/fixtures/floating/*.json) and
//! the numeric oracle `FloatingRobot`: M, c, g, τ, the regressor (base rows included), the tip
//! pose and Jacobian, at 1e-9 relative.

use dynreg_codegen::numeric::FloatingRobot;
use dynreg_codegen::{Derived, FunctionId, Inputs, Spec, derive};
use nalgebra::DMatrix;
use serde_json::Value;
use std::path::Path;

const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const TOL: f64 = 1e-9;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn rows(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn worst(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(
            0.0,
            |m: f64, x| if x.is_nan() { f64::NAN } else { m.max(x) },
        )
}

/// A floating spec over `urdf` with every body's standard parameters uncertain (λ = the
/// oracle's and Pinocchio's parameter vector, the base first).
fn spec(dir: &Path, urdf: &str, tip: &str) -> std::path::PathBuf {
    let path = dir.join("robot.toml");
    std::fs::write(
        &path,
        format!(
            "urdf = {:?}\nbase = \"floating\"\ntip = {tip:?}\nstandard_bodies = true\n",
            Path::new(REPO).join(urdf).display().to_string()
        ),
    )
    .unwrap();
    path
}

fn eval(d: &Derived, id: FunctionId, q: &[f64], v: &[f64], a: &[f64], l: &[f64]) -> Vec<f64> {
    d.eval(
        id,
        &Inputs {
            q,
            qd: v,
            u: a,
            lambda: l,
            ..Inputs::default()
        },
    )
    .expect("derived function")
}

fn check_fixture(name: &str, tip: &str) -> f64 {
    let text = std::fs::read_to_string(format!("{REPO}/tests/fixtures/floating/{name}.json"))
        .expect("fixture");
    let fx: Value = serde_json::from_str(&text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = spec(dir.path(), fx["urdf"].as_str().unwrap(), tip);
    let (spec, model) = Spec::load(&path).unwrap();
    let start = std::time::Instant::now();
    let d = derive(&model, &spec).unwrap();
    eprintln!("{name}: derived in {:?}", start.elapsed());
    let params = numbers(&fx["params"]);
    let w = worst(d.nominal(), &params);
    assert!(
        w <= 1e-12,
        "{name}: λ is the fixture's parameter vector ({w:e})"
    );
    let robot = FloatingRobot::new(&model, [0.0, 0.0, -9.81]).unwrap();
    // The spec keeps the URDF's joint damping and friction, which Pinocchio's c and τ leave out.
    let (_, extras) = spec.apply(&model, &spec.nominal_symbols()).unwrap();
    let mut max: f64 = 0.0;
    for p in fx["points"].as_array().unwrap() {
        let (q, v, a) = (numbers(&p["q"]), numbers(&p["v"]), numbers(&p["a"]));
        let friction = |mut x: Vec<f64>| {
            for (j, xj) in x[6..].iter_mut().enumerate() {
                let vj: f64 = v[6 + j];
                let sign = if vj > 0.0 {
                    1.0
                } else if vj < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                *xj += extras.viscous[j] * vj + extras.coulomb[j] * sign;
            }
            x
        };
        let l = &params;
        let mut check = |what: &str, ours: Vec<f64>, theirs: &[f64]| {
            let w = worst(&ours, theirs);
            assert!(w <= TOL, "{name} {what}: relative {w:e}");
            max = max.max(w);
        };
        let m = rows(&p["M"]);
        check(
            "M",
            eval(&d, FunctionId::MassMatrix, &q, &v, &a, l),
            m.as_slice(),
        );
        check(
            "c",
            eval(&d, FunctionId::CoriolisAndFriction, &q, &v, &a, l),
            &friction(numbers(&p["c"])),
        );
        check(
            "g",
            eval(&d, FunctionId::Gravity, &q, &v, &a, l),
            &numbers(&p["g"]),
        );
        check(
            "tau",
            eval(&d, FunctionId::InverseDynamics, &q, &v, &a, l),
            &friction(numbers(&p["tau"])),
        );
        let y = rows(&p["Y"]);
        check(
            "Y",
            eval(&d, FunctionId::Regressor, &q, &v, &a, l),
            y.as_slice(),
        );
        let frame = p["frames"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["frame"] == tip)
            .expect("tip frame in the fixture");
        let pose = eval(&d, FunctionId::TipPose, &q, &v, &a, l);
        check("tip R", pose[..9].to_vec(), rows(&frame["R"]).as_slice());
        check("tip p", pose[9..].to_vec(), &numbers(&frame["p"]));
        let j = rows(&frame["J"]);
        check(
            "tip J",
            eval(&d, FunctionId::TipJacobian, &q, &v, &a, l),
            j.as_slice(),
        );
        let oracle_j = robot.frame_jacobian(&q, tip).unwrap();
        check(
            "tip J (oracle)",
            eval(&d, FunctionId::TipJacobian, &q, &v, &a, l),
            oracle_j.as_slice(),
        );
    }
    max
}

#[test]
fn solo12_matches_pinocchio() {
    let w = check_fixture("solo12", "FL_FOOT");
    eprintln!("solo12: worst relative {w:e}");
}

#[test]
fn ur5_matches_pinocchio() {
    check_fixture("ur5", "tool0");
}

#[test]
fn anymal_kinova_matches_pinocchio() {
    check_fixture("anymal_kinova", "j2s6s200_link_finger_tip_1");
}

/// The tip on the base itself (a link fixed to the root): its Jacobian has no joint columns.
#[test]
fn tiago_matches_pinocchio_with_the_tip_on_the_base() {
    check_fixture("tiago_no_hand", "base_cover_link");
}

#[test]
fn tiago_matches_pinocchio() {
    check_fixture("tiago_no_hand", "arm_tool_link");
}

#[test]
fn talos_matches_pinocchio() {
    check_fixture("talos_reduced", "gripper_left_fingertip_1_link");
}

/// A mimic finger on a floating base (Y = diag(1₆, G)ᵀ·Y_bodies).
#[test]
fn panda_fingers_match_pinocchio() {
    check_fixture("panda_fingers", "panda_leftfinger");
}
