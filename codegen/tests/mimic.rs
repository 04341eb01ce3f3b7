//! Mimic joints through the symbolic derivation: every fixture of a URDF with mimic joints
//! (tests/fixtures/{,mimic/}*.json with `body_joint_names`, from Pinocchio's mimic model) against the
//! derived functions the generator emits, evaluated straight from their DAG; and the errors of
//! the spec and the generator for mimic joints.

use dynreg_codegen::model::load_urdf;
use dynreg_codegen::{Derived, FunctionId, Inputs, Spec, derive};
use nalgebra::DMatrix;
use serde_json::Value;
use std::path::{Path, PathBuf};

const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const TOL: f64 = 1e-9;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn rows(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Relative difference entry by entry, against max(1, |theirs|) (as the other fixture tests).
fn check(errors: &mut Vec<String>, what: &str, ours: &DMatrix<f64>, theirs: &DMatrix<f64>) {
    if ours.shape() != theirs.shape() {
        errors.push(format!(
            "{what}: shape {:?} vs {:?}",
            ours.shape(),
            theirs.shape()
        ));
        return;
    }
    for (k, (a, b)) in ours.iter().zip(theirs.iter()).enumerate() {
        let e = (a - b).abs() / b.abs().max(1.0);
        if e.is_nan() || e > TOL {
            errors.push(format!("{what}[{k}]: ours {a} vs Pinocchio {b} ({e:e})"));
            return;
        }
    }
}

fn column(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v)
}

fn mimic_fixtures() -> Vec<(PathBuf, Value)> {
    let mut files: Vec<PathBuf> = ["tests/fixtures", "tests/fixtures/mimic"]
        .iter()
        .flat_map(|folder| {
            std::fs::read_dir(Path::new(REPO).join(folder))
                .expect("fixtures folder")
                .filter_map(|e| e.ok().map(|e| e.path()))
        })
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .filter_map(|file| {
            let json: Value =
                serde_json::from_str(&std::fs::read_to_string(&file).expect("readable"))
                    .expect("JSON");
            json.get("body_joint_names")
                .is_some()
                .then_some((file, json))
        })
        .collect()
}

/// Tip frame and spec for a fixture: the tip is the child link of the last mimic joint, so the
/// Jacobian goes through the coupling. Small robots get every body's standard parameters
/// uncertain (so the regressor is compared column by column); large ones one mass (τ = Y·λ +
/// known still holds in full), which keeps the derivation short.
fn spec_for(json: &Value, model: &dynreg_codegen::model::Model) -> (String, String) {
    let bodies = model.bodies.len();
    let last_mimic = model
        .bodies
        .iter()
        .rev()
        .find(|&&j| model.joints[j].mimic.is_some())
        .expect("a mimic joint");
    let tip = model.links[model.joints[*last_mimic].child].name.clone();
    let urdf = Path::new(REPO).join(json["urdf"].as_str().expect("urdf"));
    let mut text = format!("urdf = {:?}\ntip = {tip:?}\n", urdf.display().to_string());
    if bodies <= 10 {
        text += "standard_bodies = true\n";
    } else {
        text += &format!("[[link]]\nname = {tip:?}\nuncertain = [\"mass\"]\n");
    }
    (text, tip)
}

fn eval(d: &Derived, id: FunctionId, inputs: &Inputs<'_>) -> DMatrix<f64> {
    let f = d.eval(id, inputs).expect("derived");
    let shape = d.function(id).expect("derived");
    DMatrix::from_column_slice(shape.rows, shape.cols, &f)
}

#[test]
fn derived_functions_match_pinocchio_mimic_models() {
    let fixtures = mimic_fixtures();
    assert!(fixtures.len() >= 4, "mimic fixtures: {}", fixtures.len());
    let mut errors = Vec::new();
    for (file, json) in &fixtures {
        let name = file.file_stem().unwrap().to_string_lossy().to_string();
        let urdf = Path::new(REPO).join(json["urdf"].as_str().expect("urdf"));
        let model = load_urdf(&urdf).unwrap_or_else(|e| panic!("{e}"));
        let bodies = json["body_joint_names"].as_array().expect("bodies").len();
        assert_eq!(model.bodies.len(), bodies, "{name}");
        let (text, tip) = spec_for(json, &model);
        let spec_path = std::env::temp_dir().join(format!("{name}-mimic.toml"));
        let spec = Spec::parse(&text, &spec_path, &model).unwrap_or_else(|e| panic!("{e}"));
        let d = derive(&model, &spec).unwrap_or_else(|e| panic!("{name}: {e}"));
        let n = d.n();
        assert_eq!(n, json["joint_names"].as_array().unwrap().len(), "{name}");
        let lambda = d.nominal().to_vec();
        let standard = bodies <= 10;
        for (k, p) in json["points"].as_array().unwrap().iter().enumerate() {
            let (q, v, a) = (numbers(&p["q"]), numbers(&p["v"]), numbers(&p["a"]));
            let at = |w: &str| format!("{name} point {k} {w}");
            let inputs = Inputs {
                q: &q,
                qd: &v,
                u: &a,
                qd_r: &v,
                qdd_r: &a,
                lambda: &lambda,
                ..Inputs::default()
            };
            // URDF damping enters the spec as friction, which Pinocchio does not model.
            let friction = eval(&d, FunctionId::Friction, &inputs);
            check(
                &mut errors,
                &at("M"),
                &eval(&d, FunctionId::MassMatrix, &inputs),
                &rows(&p["M"]),
            );
            let c = eval(&d, FunctionId::CoriolisMatrix, &inputs) * column(&v);
            check(&mut errors, &at("C·v"), &c, &column(&numbers(&p["c"])));
            let c_friction = eval(&d, FunctionId::CoriolisAndFriction, &inputs) - &friction;
            check(
                &mut errors,
                &at("c"),
                &c_friction,
                &column(&numbers(&p["c"])),
            );
            check(
                &mut errors,
                &at("g"),
                &eval(&d, FunctionId::Gravity, &inputs),
                &column(&numbers(&p["g"])),
            );
            let tau = column(&numbers(&p["tau"]));
            check(
                &mut errors,
                &at("tau"),
                &(eval(&d, FunctionId::InverseDynamics, &inputs) - &friction),
                &tau,
            );
            let y = eval(&d, FunctionId::Regressor, &inputs);
            let known = eval(&d, FunctionId::Known, &inputs);
            check(
                &mut errors,
                &at("Y·λ + known"),
                &(&y * column(&lambda) + known - &friction),
                &tau,
            );
            if standard {
                check(&mut errors, &at("Y"), &y, &rows(&p["Y"]));
            }
            let y_sl = eval(&d, FunctionId::RegressorSlotineLi, &inputs);
            let known_sl = eval(&d, FunctionId::KnownSlotineLi, &inputs);
            check(
                &mut errors,
                &at("Slotine–Li at (q̇, q̈)"),
                &(&y_sl * column(&lambda) + known_sl - &friction),
                &tau,
            );
            let frame = p["frames"]
                .as_array()
                .unwrap()
                .iter()
                .find(|f| f["frame"] == tip.as_str())
                .expect("tip frame");
            let pose = d.eval(FunctionId::TipPose, &inputs).unwrap();
            check(
                &mut errors,
                &at("R"),
                &DMatrix::from_column_slice(3, 3, &pose[..9]),
                &rows(&frame["R"]),
            );
            check(
                &mut errors,
                &at("p"),
                &column(&pose[9..]),
                &column(&numbers(&frame["p"])),
            );
            check(
                &mut errors,
                &at("J"),
                &eval(&d, FunctionId::TipJacobian, &inputs),
                &rows(&frame["J"]),
            );
        }
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

fn gripper_with(mimic: &str) -> dynreg_codegen::model::Model {
    let xml = format!(
        "<robot name=\"g\"><link name=\"base\"/>\
         <joint name=\"lead\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>\
         <axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
         <link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" \
         iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\
         <joint name=\"follow\" type=\"revolute\"><parent link=\"base\"/><child link=\"b\"/>\
         <origin xyz=\"0 0.1 0\"/><axis xyz=\"1 0 0\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>{mimic}</joint>\
         <link name=\"b\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"0.5\"/>\
         <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\
         </link></robot>"
    );
    dynreg_codegen::model::parse_urdf(&xml, "g.urdf").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn spec_refuses_friction_on_a_mimic_joint() {
    let model = gripper_with(r#"<mimic joint="lead" multiplier="-1"/>"#);
    let path = Path::new("g/robot.toml");
    for entry in [
        "viscous = 0.1",
        "uncertain = [\"coulomb\"]",
        "armature = 0.01",
    ] {
        let text = format!(
            "urdf = \"g.urdf\"\ntip = \"b\"\n[[link]]\nname = \"b\"\nuncertain = [\"mass\"]\n\
             [[joint]]\nname = \"follow\"\n{entry}\n"
        );
        let Err(e) = Spec::parse(&text, path, &model) else {
            panic!("friction on a mimic joint accepted: {entry}");
        };
        let text = e.to_string();
        for needle in [
            "robot.toml",
            "[[joint]] \"follow\"",
            "mimic joint",
            "\"lead\"",
        ] {
            assert!(text.contains(needle), "missing {needle:?} in {text}");
        }
    }
}

#[test]
fn generator_refuses_a_revolute_mimic_it_cannot_write() {
    let path = Path::new("g/robot.toml");
    let text = "urdf = \"g.urdf\"\ntip = \"b\"\n[[link]]\nname = \"b\"\nuncertain = [\"mass\"]\n";
    // sin(2q) is no polynomial in sin q and cos q: the generator says so; the oracle evaluates it.
    let model = gripper_with(r#"<mimic joint="lead" multiplier="2"/>"#);
    let spec = Spec::parse(text, path, &model).unwrap_or_else(|e| panic!("{e}"));
    let Err(e) = derive(&model, &spec) else {
        panic!("multiplier 2 on a revolute mimic joint accepted");
    };
    let message = e.to_string();
    for needle in [
        "g.urdf",
        "joint \"follow\"",
        "field `mimic`",
        "multiplier 2",
        "dynreg eval",
    ] {
        assert!(message.contains(needle), "missing {needle:?} in {message}");
    }
    assert!(dynreg_codegen::numeric::Robot::new(&model, [0.0, 0.0, -9.81]).is_ok());
    // ±1 with an offset is written with the leader's sin and cos.
    let model = gripper_with(r#"<mimic joint="lead" multiplier="-1" offset="0.3"/>"#);
    let spec = Spec::parse(text, path, &model).unwrap_or_else(|e| panic!("{e}"));
    let d = derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    let robot = dynreg_codegen::numeric::Robot::new(&model, [0.0, 0.0, -9.81]).unwrap();
    for q in [-0.7, 0.2, 1.1] {
        let inputs = Inputs {
            q: &[q],
            lambda: d.nominal(),
            ..Inputs::default()
        };
        let g = d.eval(FunctionId::Gravity, &inputs).unwrap();
        let m = d.eval(FunctionId::MassMatrix, &inputs).unwrap();
        let (g_oracle, m_oracle) = (
            robot.gravity_torque(&[q])[0],
            robot.mass_matrix(&[q])[(0, 0)],
        );
        assert!(
            (g[0] - g_oracle).abs() <= 1e-12 * g_oracle.abs().max(1.0),
            "{g:?} {g_oracle}"
        );
        assert!(
            (m[0] - m_oracle).abs() <= 1e-12 * m_oracle.abs().max(1.0),
            "{m:?} {m_oracle}"
        );
    }
}

#[test]
fn inspect_shows_the_coupling() {
    let model = load_urdf(&Path::new(REPO).join("robots/gripper/robot.urdf"))
        .unwrap_or_else(|e| panic!("{e}"));
    let report = dynreg_codegen::cli::inspect::report(&model);
    for needle in [
        "3 degrees of freedom",
        "right_proximal --[revolute finger_right, mimics finger_left]",
        "mimic coupling (7 bodies on 3 DoF",
        "tip_left             = 1 · finger_left (dof 2) - 0.1",
        "tip_right            = 1 · finger_left (dof 2) + 0.1",
        "slider               = 0.02 · finger_left (dof 2) + 0.005",
    ] {
        assert!(report.contains(needle), "missing {needle:?} in\n{report}");
    }
}

/// `count` revolute joints from the base, joint k > 0 mimicking joint k − 1 (joint 0 mimics the
/// last one when `cycle`).
fn long_chain(count: usize, cycle: bool) -> String {
    let mut xml = String::from("<robot name=\"chain\"><link name=\"base\"/>");
    for k in 0..count {
        let mimic = match (k, cycle) {
            (0, false) => String::new(),
            (0, true) => format!("<mimic joint=\"j{}\" multiplier=\"-1\"/>", count - 1),
            _ => format!("<mimic joint=\"j{}\" multiplier=\"-1\"/>", k - 1),
        };
        xml += &format!(
            "<joint name=\"j{k}\" type=\"revolute\"><parent link=\"base\"/><child link=\"l{k}\"/>\
             <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\
             {mimic}</joint><link name=\"l{k}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" \
             ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>"
        );
    }
    xml + "</robot>"
}

#[test]
fn long_mimic_chains_and_cycles_cost_linear_time() {
    let count = 5000;
    let model = dynreg_codegen::model::parse_urdf(&long_chain(count, false), "chain.urdf")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((model.dofs.len(), model.bodies.len()), (1, count));
    for (k, c) in model.coupling.iter().enumerate() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        assert_eq!((c.dof, c.multiplier, c.offset), (0, sign, 0.0), "body {k}");
    }
    let Err(e) = dynreg_codegen::model::parse_urdf(&long_chain(count, true), "cycle.urdf") else {
        panic!("a cycle of {count} mimics accepted");
    };
    let text = e.to_string();
    assert!(
        text.contains("cycle") && text.contains("`j0`"),
        "{}",
        &text[..200.min(text.len())]
    );
}
