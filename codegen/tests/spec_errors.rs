//! robot.toml: every error path names the file, the thing and the field; and the declarations of
//! the spec reference (docs/robot-toml.md) that the shipped robots do not exercise (uncertain angles through their sine and
//! cosine, bound inertias and payload frames) give the model they describe.

use dynreg_codegen::Spec;
use dynreg_codegen::model::Model;
use dynreg_codegen::numeric::{JointExtras, Robot};
use dynreg_codegen::{FunctionId, Inputs, derive};
use std::path::{Path, PathBuf};

const PLANAR2_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar2/robot.urdf");

/// Writes `robot.toml` (with `URDF` replaced by the planar2 URDF's path) into its own folder.
fn write_spec(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("spec_errors")
        .join(name);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let path = dir.join("robot.toml");
    std::fs::write(&path, text.replace("URDF", PLANAR2_URDF)).expect("spec written");
    path
}

fn load(name: &str, text: &str) -> Result<(Spec, Model), String> {
    Spec::load(&write_spec(name, text)).map_err(|e| e.to_string())
}

/// The error message, which must name the spec file and contain every fragment.
fn error(name: &str, text: &str, fragments: &[&str]) -> String {
    let message = match load(name, text) {
        Ok(_) => panic!("{name}: the spec was accepted"),
        Err(message) => message,
    };
    assert!(
        message.contains(&format!("{name}/robot.toml")),
        "{name}: the message does not name the file: {message}"
    );
    for fragment in fragments {
        assert!(
            message.contains(fragment),
            "{name}: {message:?} lacks {fragment:?}"
        );
    }
    message
}

const HEAD: &str = "urdf = \"URDF\"\ntip = \"tip\"\n";

fn spec(body: &str) -> String {
    format!("{HEAD}{body}")
}

#[test]
fn unknown_names_are_errors_that_name_them() {
    error(
        "unknown_link",
        &spec("[[link]]\nname = \"link9\"\nuncertain = [\"mass\"]\n"),
        &["unknown link \"link9\""],
    );
    error(
        "unknown_joint",
        &spec("[[joint]]\nname = \"joint9\"\nviscous = 1.0\n"),
        &["unknown joint \"joint9\""],
    );
    error(
        "unknown_link_field",
        &spec("[[link]]\nname = \"link2\"\nuncertain = [\"mas\"]\n"),
        &["[[link]] \"link2\"", "unknown field \"mas\""],
    );
    error(
        "unknown_joint_field",
        &spec("[[joint]]\nname = \"joint2\"\nuncertain = [\"damping_coefficient\"]\n"),
        &[
            "[[joint]] \"joint2\"",
            "unknown field \"damping_coefficient\"",
        ],
    );
    error(
        "unknown_payload_field",
        &spec(
            "[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = 1.0\nuncertain = [\"colour\"]\n",
        ),
        &["[[payload]] \"box\"", "unknown field \"colour\""],
    );
    error(
        "payload_on_unknown_link",
        &spec("[[payload]]\nname = \"box\"\nlink = \"link7\"\nmass = 1.0\n"),
        &["unknown link \"link7\""],
    );
    error(
        "bind_unknown_field",
        &spec(
            "[[symbol]]\nname = \"a\"\nnominal = 1.0\n[[bind]]\nlink = \"link2\"\nfield = \"length\"\nvalue = \"a\"\n",
        ),
        &["link \"link2\" field \"length\"", "unknown field"],
    );
    error(
        "bind_unknown_payload",
        &spec(
            "[[symbol]]\nname = \"a\"\nnominal = 1.0\n[[bind]]\npayload = \"nothing\"\nfield = \"mass\"\nvalue = \"a\"\n",
        ),
        &["unknown payload \"nothing\""],
    );
    error(
        "bind_unknown_joint",
        &spec(
            "[[symbol]]\nname = \"a\"\nnominal = 1.0\n[[bind]]\njoint = \"jointX\"\nfield = \"origin.x\"\nvalue = \"a\"\n",
        ),
        &["unknown joint \"jointX\""],
    );
}

#[test]
fn unknown_keys_are_rejected() {
    error(
        "unknown_top_key",
        &spec("colour = \"red\"\n"),
        &["unknown field `colour`"],
    );
    error(
        "unknown_link_key",
        &spec("[[link]]\nname = \"link2\"\nuncertian = [\"mass\"]\n"),
        &["unknown field `uncertian`"],
    );
    error(
        "unknown_payload_key",
        &spec("[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = 1.0\norigin = [0, 0, 0]\n"),
        &["unknown field `origin`"],
    );
    error("missing_tip", "urdf = \"URDF\"\n", &["missing field `tip`"]);
    error("not_toml", "urdf = \n", &["robot.toml"]);
    error("wrong_type", &spec("gravity = \"down\"\n"), &["gravity"]);
}

#[test]
fn missing_urdf_and_bad_frames_are_errors() {
    error(
        "missing_urdf",
        "urdf = \"nowhere.urdf\"\ntip = \"tip\"\n",
        &["field `urdf`", "nowhere.urdf", "not found"],
    );
    error(
        "bad_tip",
        "urdf = \"URDF\"\ntip = \"hand\"\n",
        &["field `tip`", "unknown link \"hand\""],
    );
    error(
        "bad_base",
        &spec("base = \"floor\"\n"),
        &["field `base`", "unknown link \"floor\""],
    );
    error(
        "moving_base",
        &spec("base = \"link1\"\n"),
        &["field `base`", "\"link1\" moves"],
    );
    error(
        "bad_type_name",
        &spec("type_name = \"not an ident\"\n"),
        &["field `type_name`"],
    );
}

#[test]
fn non_polynomial_terms_name_the_term() {
    let message = error(
        "uncertain_angle",
        &spec("[[link]]\nname = \"link2\"\nuncertain = [\"com.roll\"]\n"),
        &[
            "\"com.roll\"",
            "sine and cosine",
            "not polynomial",
            "`sin = ...`",
        ],
    );
    assert!(message.contains("[[link]] \"link2\""), "{message}");
    error(
        "uncertain_joint_angle",
        &spec("[[joint]]\nname = \"joint2\"\nuncertain = [\"origin.yaw\"]\n"),
        &["[[joint]] \"joint2\"", "\"origin.yaw\"", "not polynomial"],
    );
    error(
        "bound_angle",
        &spec(
            "[[symbol]]\nname = \"t\"\nnominal = 0.1\n[[bind]]\njoint = \"joint2\"\nfield = \"origin.pitch\"\nvalue = \"t\"\n",
        ),
        &[
            "joint \"joint2\" field \"origin.pitch\"",
            "not polynomial",
            "declare its sine and cosine",
            "`sin = ...` and `cos = ...`",
        ],
    );
    error(
        "division_by_symbol",
        &spec(
            "[[symbol]]\nname = \"l\"\nnominal = 0.5\n[[bind]]\nlink = \"link2\"\nfield = \"com.x\"\nvalue = \"1 / l\"\n",
        ),
        &["link \"link2\" field \"com.x\"", "not polynomial"],
    );
}

#[test]
fn bad_expressions_are_errors() {
    let bind = |value: &str| {
        spec(&format!(
            "[[symbol]]\nname = \"l\"\nnominal = 0.5\n[[bind]]\nlink = \"link2\"\nfield = \"com.x\"\nvalue = \"{value}\"\n"
        ))
    };
    error(
        "expr_incomplete",
        &bind("l +"),
        &["field \"com.x\"", "end of expression"],
    );
    error(
        "expr_unknown_symbol",
        &bind("l * k"),
        &["unknown symbol \"k\""],
    );
    error("expr_bad_character", &bind("l $ 2"), &["'$'"]);
    error("expr_bad_exponent", &bind("l ^ 0.5"), &["exponent"]);
    error("expr_parenthesis", &bind("(l / 2"), &["')'"]);
    error("expr_zero_division", &bind("l / 0"), &["division by zero"]);
    error(
        "bind_value_and_sin",
        &spec(
            "[[symbol]]\nname = \"s\"\nnominal = 0.0\n[[bind]]\nlink = \"link2\"\nfield = \"com.roll\"\nvalue = \"0\"\nsin = \"s\"\n",
        ),
        &["either `value`, or both `sin` and `cos`"],
    );
    error(
        "sin_on_length",
        &spec(
            "[[symbol]]\nname = \"s\"\nnominal = 0.0\n[[symbol]]\nname = \"c\"\nnominal = 1.0\n[[bind]]\nlink = \"link2\"\nfield = \"com.x\"\nsin = \"s\"\ncos = \"c\"\n",
        ),
        &["bind only an angle field"],
    );
    error(
        "sin_cos_not_unit",
        &spec(
            "[[symbol]]\nname = \"s\"\nnominal = 0.5\n[[symbol]]\nname = \"c\"\nnominal = 0.5\n[[bind]]\nlink = \"link2\"\nfield = \"com.roll\"\nsin = \"s\"\ncos = \"c\"\n",
        ),
        &["sin² + cos²"],
    );
    error(
        "fixed_joint_sin_cos",
        &spec(
            "[[symbol]]\nname = \"s\"\nnominal = 0.0\n[[symbol]]\nname = \"c\"\nnominal = 1.0\n[[bind]]\njoint = \"tip_joint\"\nfield = \"origin.yaw\"\nsin = \"s\"\ncos = \"c\"\n",
        ),
        &[
            "joint \"tip_joint\" field \"origin.yaw\"",
            "origin angles of a fixed joint must be numeric",
        ],
    );
    error(
        "symbol_not_identifier",
        &spec("[[symbol]]\nname = \"a b\"\nnominal = 1.0\n"),
        &["[[symbol]] \"a b\"", "identifier"],
    );
    error(
        "unused_symbol",
        &spec("[[symbol]]\nname = \"a\"\nnominal = 1.0\n"),
        &["\"a\" is declared but no [[bind]] uses it"],
    );
}

#[test]
fn duplicates_are_errors() {
    error(
        "link_twice",
        &spec(
            "[[link]]\nname = \"link2\"\nuncertain = [\"mass\"]\n[[link]]\nname = \"link2\"\nuncertain = [\"izz\"]\n",
        ),
        &["link listed twice"],
    );
    error(
        "field_twice",
        &spec("[[link]]\nname = \"link2\"\nuncertain = [\"mass\", \"mass\"]\n"),
        &["field \"mass\" listed twice"],
    );
    error(
        "joint_twice",
        &spec(
            "[[joint]]\nname = \"joint1\"\nviscous = 1.0\n[[joint]]\nname = \"joint1\"\ncoulomb = 1.0\n",
        ),
        &["joint listed twice"],
    );
    error(
        "payload_named_as_link",
        &spec("[[payload]]\nname = \"link1\"\nlink = \"link2\"\nmass = 1.0\n"),
        &["already used by a link or payload"],
    );
    error(
        "symbol_twice",
        &spec("[[symbol]]\nname = \"a\"\nnominal = 1.0\n[[symbol]]\nname = \"a\"\nnominal = 2.0\n"),
        &["symbol \"a\" is declared twice"],
    );
    error(
        "bound_and_uncertain",
        &spec(
            "[[link]]\nname = \"link2\"\nuncertain = [\"mass\"]\n[[symbol]]\nname = \"a\"\nnominal = 1.0\n[[bind]]\nlink = \"link2\"\nfield = \"mass\"\nvalue = \"a\"\n",
        ),
        &["already has a value"],
    );
    error(
        "bind_standard_link",
        &spec(
            "[[link]]\nname = \"link2\"\nstandard = true\n[[symbol]]\nname = \"a\"\nnominal = 1.0\n[[bind]]\nlink = \"link2\"\nfield = \"mass\"\nvalue = \"a\"\n",
        ),
        &["already has a value"],
    );
    error(
        "standard_and_uncertain",
        &spec("[[link]]\nname = \"link2\"\nstandard = true\nuncertain = [\"mass\"]\n"),
        &["remove `uncertain`"],
    );
    error(
        "standard_bodies_and_link",
        &spec("standard_bodies = true\n[[link]]\nname = \"link2\"\nuncertain = [\"mass\"]\n"),
        &["standard_bodies"],
    );
}

#[test]
fn unphysical_nominal_values_are_errors() {
    error(
        "negative_payload_mass",
        &spec("[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = -1.0\n"),
        &[
            "[[payload]] \"box\"",
            "\"mass\" is -1",
            "cannot be negative",
        ],
    );
    error(
        "negative_bound_mass",
        &spec(
            "[[symbol]]\nname = \"m\"\nnominal = 2.0\n[[bind]]\nlink = \"link2\"\nfield = \"mass\"\nvalue = \"-m\"\n",
        ),
        &["link \"link2\"", "\"mass\" is -2"],
    );
    error(
        "negative_viscous",
        &spec("[[joint]]\nname = \"joint1\"\nviscous = -0.5\n"),
        &["joint \"joint1\"", "\"viscous\" is -0.5"],
    );
    error(
        "negative_armature",
        &spec("[[joint]]\nname = \"joint2\"\narmature = -1.0\nuncertain = [\"armature\"]\n"),
        &["joint \"joint2\"", "\"armature\""],
    );
    error(
        "bad_payload_inertia",
        &spec(
            "[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = 1.0\ninertia = { ixx = 1.0, iyy = 0.1, izz = 0.1 }\n",
        ),
        &["[[payload]] \"box\"", "triangle inequality"],
    );
    error(
        "nan_payload",
        &spec("[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = nan\n"),
        &["[[payload]] \"box\"", "not a finite number"],
    );
    error(
        "infinite_gravity",
        &spec("gravity = [0.0, inf, 0.0]\n"),
        &["`gravity`", "finite"],
    );
    error(
        "infinite_symbol",
        &spec(
            "[[symbol]]\nname = \"l\"\nnominal = inf\n[[bind]]\nlink = \"link2\"\nfield = \"com.x\"\nvalue = \"l\"\n",
        ),
        &["symbol \"l\"", "not a finite number"],
    );
    error(
        "friction_on_fixed_joint",
        &spec("[[joint]]\nname = \"tip_joint\"\nviscous = 1.0\n"),
        &["[[joint]] \"tip_joint\"", "fixed joint"],
    );
    error(
        "fixed_link",
        &spec("[[link]]\nname = \"base_link\"\nuncertain = [\"mass\"]\n"),
        &["[[link]] \"base_link\"", "fixed to the base"],
    );
}

/// Numeric mass matrices of two models at a few configurations agree.
fn same_mass_matrices(a: &Model, b: &Model) {
    assert_eq!(a.links.len(), b.links.len());
    let ra = Robot::new(a, [0.0, -9.81, 0.0]).expect("robot");
    let rb = Robot::new(b, [0.0, -9.81, 0.0]).expect("robot");
    for q in [[0.3, -1.2], [2.0, 0.7], [-0.4, 2.9]] {
        let (ma, mb) = (ra.mass_matrix(&q), rb.mass_matrix(&q));
        assert!((&ma - &mb).amax() < 1e-12, "{ma} vs {mb}");
        let (ga, gb) = (ra.gravity_torque(&q), rb.gravity_torque(&q));
        assert!((&ga - &gb).amax() < 1e-12, "{ga} vs {gb}");
    }
}

/// A second symbolic angle of link 2's inertial frame.
const YAW: f64 = 0.9;

fn spec_text_numeric(theta: f64, phi: f64) -> String {
    spec(&format!(
        "[[payload]]\nname = \"box\"\nlink = \"link2\"\nxyz = [0.4, 0.0, 0.0]\nrpy = [0.0, {phi}, 0.0]\nmass = 2.0\n\
         com = [0.05, 0.02, 0.0]\ninertia = {{ ixx = 0.02, iyy = 0.03, izz = 0.04 }}\n\
         [[bind]]\nlink = \"link2\"\nfield = \"com.roll\"\nvalue = \"{theta}\"\n\
         [[bind]]\nlink = \"link2\"\nfield = \"com.yaw\"\nvalue = \"{YAW}\"\n"
    ))
}

/// link2's inertial rolled by θ about x, declared through s = sin θ and c = cos θ; a payload
/// frame pitched by φ the same way. The spec at (sin θ, cos θ, sin φ, cos φ) is the model with
/// those angles written numerically, and the derived dynamics agree with it.
#[test]
fn angles_declared_through_sine_and_cosine() {
    let text = spec(
        "[[payload]]\nname = \"box\"\nlink = \"link2\"\nxyz = [0.4, 0.0, 0.0]\nmass = 2.0\ncom = [0.05, 0.02, 0.0]\n\
         inertia = { ixx = 0.02, iyy = 0.03, izz = 0.04 }\n\
         [[symbol]]\nname = \"s\"\nnominal = 0.0\n[[symbol]]\nname = \"c\"\nnominal = 1.0\n\
         [[symbol]]\nname = \"sp\"\nnominal = 0.0\n[[symbol]]\nname = \"cp\"\nnominal = 1.0\n\
         [[symbol]]\nname = \"sy\"\nnominal = 0.0\n[[symbol]]\nname = \"cy\"\nnominal = 1.0\n\
         [[bind]]\nlink = \"link2\"\nfield = \"com.roll\"\nsin = \"s\"\ncos = \"c\"\n\
         [[bind]]\nlink = \"link2\"\nfield = \"com.yaw\"\nsin = \"sy\"\ncos = \"cy\"\n\
         [[bind]]\npayload = \"box\"\nfield = \"origin.pitch\"\nsin = \"sp\"\ncos = \"cp\"\n",
    );
    let (spec, model) = load("sin_cos", &text).expect("the spec is valid");
    assert_eq!(spec.symbol_names(), ["s", "c", "sp", "cp", "sy", "cy"]);
    let (theta, phi) = (0.7f64, -0.4f64);
    let values = [
        theta.sin(),
        theta.cos(),
        phi.sin(),
        phi.cos(),
        YAW.sin(),
        YAW.cos(),
    ];
    let (applied, _) = spec.apply(&model, &values).expect("applies");

    // The same model with the angles written as numbers.
    let numeric = spec_text_numeric(theta, phi);
    let (numeric_spec, _) = load("sin_cos_numeric", &numeric).expect("numeric spec");
    let (with_box, _) = numeric_spec.apply(&model, &[]).expect("applies");
    same_mass_matrices(&applied, &with_box);
    // The rotation matters: at θ = φ = 0 the matrices differ.
    let (at_zero, _) = spec
        .apply(&model, &[0.0, 1.0, 0.0, 1.0, 0.0, 1.0])
        .expect("applies");
    let r0 = Robot::new(&at_zero, [0.0; 3]).expect("robot");
    let r1 = Robot::new(&applied, [0.0; 3]).expect("robot");
    assert!((r0.mass_matrix(&[0.3, 0.4]) - r1.mass_matrix(&[0.3, 0.4])).amax() > 1e-3);

    // The derivation is polynomial in (s, c, sp, cp, sy, cy) and agrees with the numeric model.
    assert_derived_matches_oracle(&spec, &model, &values);
}

/// joint2's origin rolled by θ, declared through s = sin θ and c = cos θ: the spec at
/// (sin θ, cos θ) is the URDF with the roll written as θ, and the derived dynamics agree with it.
#[test]
fn a_joint_origin_angle_declared_through_sine_and_cosine() {
    let text = spec(
        "[[symbol]]\nname = \"s\"\nnominal = 0.0\n[[symbol]]\nname = \"c\"\nnominal = 1.0\n\
         [[bind]]\njoint = \"joint2\"\nfield = \"origin.roll\"\nsin = \"s\"\ncos = \"c\"\n",
    );
    let (spec, model) = load("joint_sin_cos", &text).expect("the spec is valid");
    let theta = 0.6f64;
    let values = [theta.sin(), theta.cos()];
    let (applied, _) = spec.apply(&model, &values).expect("applies");
    let joint2 = model
        .joints
        .iter()
        .position(|j| j.name == "joint2")
        .expect("joint2");
    let mut written = model.clone();
    written.joints[joint2].origin.rpy[0] = theta;
    same_mass_matrices(&applied, &written);
    // The roll matters: the URDF's own (zero) roll gives other matrices.
    let r0 = Robot::new(&model, [0.0, -9.81, 0.0]).expect("robot");
    let r1 = Robot::new(&written, [0.0, -9.81, 0.0]).expect("robot");
    assert!((r0.mass_matrix(&[0.3, 0.4]) - r1.mass_matrix(&[0.3, 0.4])).amax() > 1e-3);
    assert_derived_matches_oracle(&spec, &model, &values);
    assert_derived_matches_oracle(&spec, &model, &[0.0, 1.0]);
}

/// Geometry bound to a polynomial, friction nominals from the URDF's `<dynamics>`, and a payload
/// with a full inertia whose fields are uncertain: the spec evaluates to the model it describes.
#[test]
fn declarations_evaluate_to_the_model_they_describe() {
    let text = spec(
        "[[symbol]]\nname = \"l\"\nnominal = 0.5\n\
         [[bind]]\njoint = \"joint2\"\nfield = \"origin.x\"\nvalue = \"l\"\n\
         [[bind]]\nlink = \"link1\"\nfield = \"com.x\"\nvalue = \"l/2\"\n\
         [[payload]]\nname = \"box\"\nlink = \"link2\"\nxyz = [0.5, 0.0, 0.0]\nmass = 2.0\ncom = [0.0, 0.1, 0.0]\n\
         inertia = { ixx = 0.02, iyy = 0.03, izz = 0.04, ixy = 0.001 }\nuncertain = [\"mass\", \"com.y\", \"izz\"]\n\
         [[joint]]\nname = \"joint1\"\nviscous = 0.7\ncoulomb = 0.2\narmature = 0.1\nuncertain = [\"coulomb\", \"armature\"]\n",
    );
    let (spec, model) = load("declarations", &text).expect("valid");
    assert_eq!(
        spec.symbol_names(),
        [
            "box.mass",
            "box.com.y",
            "box.izz",
            "joint1.coulomb",
            "joint1.armature",
            "l"
        ]
    );
    assert_eq!(spec.nominal_symbols(), [2.0, 0.1, 0.04, 0.2, 0.1, 0.5]);
    let values = [3.0, -0.05, 0.06, 0.4, 0.2, 0.8];
    let (applied, extras) = spec.apply(&model, &values).expect("applies");
    let joint2 = applied
        .joints
        .iter()
        .position(|j| j.name == "joint2")
        .expect("joint2");
    assert_eq!(applied.joints[joint2].origin.xyz, [0.8, 0.0, 0.0]);
    let link1 = applied
        .links
        .iter()
        .position(|l| l.name == "link1")
        .expect("link1");
    assert_eq!(
        applied.links[link1]
            .inertial
            .as_ref()
            .expect("inertial")
            .origin
            .xyz,
        [0.4, 0.0, 0.0]
    );
    let payload = applied
        .links
        .iter()
        .find(|l| l.name == "box")
        .expect("the payload is a link");
    let inertial = payload.inertial.as_ref().expect("payload inertial");
    assert_eq!(
        (
            inertial.mass,
            inertial.origin.xyz,
            inertial.izz,
            inertial.ixy
        ),
        (3.0, [0.0, -0.05, 0.0], 0.06, 0.001)
    );
    assert_eq!(extras.viscous, [0.7, 0.0]);
    assert_eq!(extras.coulomb, [0.4, 0.0]);
    assert_eq!(extras.armature, [0.2, 0.0]);
}

#[test]
fn friction_nominals_come_from_the_urdf_dynamics() {
    let urdf = std::fs::read_to_string(PLANAR2_URDF)
        .expect("planar2 URDF")
        .replacen(
            "<axis xyz=\"0 0 1\"/>",
            "<axis xyz=\"0 0 1\"/>\n    <dynamics damping=\"0.25\" friction=\"0.125\"/>",
            1,
        );
    let dir = write_spec("urdf_dynamics", "")
        .parent()
        .expect("folder")
        .to_path_buf();
    std::fs::write(dir.join("robot.urdf"), urdf).expect("URDF");
    std::fs::write(
        dir.join("robot.toml"),
        "urdf = \"robot.urdf\"\ntip = \"tip\"\n[[joint]]\nname = \"joint1\"\nuncertain = [\"viscous\", \"coulomb\"]\n",
    )
    .expect("spec");
    let (spec, _) = Spec::load(&dir.join("robot.toml")).expect("valid");
    assert_eq!(spec.symbol_names(), ["joint1.viscous", "joint1.coulomb"]);
    assert_eq!(spec.nominal_symbols(), [0.25, 0.125]);
}

/// Module and type names are sanitized identifiers, never keywords, whatever the spec or the
/// folder says.
#[test]
fn names_become_valid_identifiers() {
    let cases = [
        ("fn", "fn_robot", "FnRobot"),
        ("Self", "self_robot", "SelfRobot"),
        ("gen", "gen_robot", "GenRobot"),
        (
            "3 \\\"arm\\\"); panic!(",
            "robot_3_arm_panic",
            "Robot3ArmPanic",
        ),
        ("my-arm v2", "my_arm_v2", "MyArmV2"),
        ("ünïcode", "n_code", "NCode"),
    ];
    for (k, (raw, module, type_name)) in cases.iter().enumerate() {
        let (spec, _) = load(&format!("name_{k}"), &spec(&format!("name = \"{raw}\"\n")))
            .unwrap_or_else(|e| panic!("{raw}: {e}"));
        assert_eq!(
            (spec.name.as_str(), spec.type_name.as_str()),
            (*module, *type_name),
            "{raw}"
        );
    }
    error(
        "type_name_keyword",
        &spec("type_name = \"Self\"\n"),
        &["field `type_name`", "keyword"],
    );
}

/// The derived inverse dynamics at `values` agree with the numeric model of the spec there.
fn assert_derived_matches_oracle(spec: &Spec, model: &Model, values: &[f64]) {
    let (applied, extras) = spec.apply(model, values).expect("applies");
    let derived = derive(model, spec).expect("derives");
    let lambda = derived
        .eval(
            FunctionId::LambdaFromSymbols,
            &Inputs {
                symbols: values,
                ..Default::default()
            },
        )
        .expect("lambda_from_symbols");
    let n = model.dofs.len();
    let extras: Vec<JointExtras> = (0..n)
        .map(|i| JointExtras {
            armature: extras.armature[i],
            viscous: extras.viscous[i],
            coulomb: extras.coulomb[i],
        })
        .collect();
    let robot = Robot::new(&applied, spec.gravity)
        .and_then(|r| r.with_extras(&extras))
        .expect("robot");
    for (q, qd, u) in [
        ([0.3, -1.2], [0.5, 1.0], [1.0, -2.0]),
        ([2.0, 0.7], [-1.5, 0.2], [0.3, 0.1]),
    ] {
        let inputs = Inputs {
            q: &q,
            qd: &qd,
            u: &u,
            lambda: &lambda,
            symbols: values,
            ..Default::default()
        };
        let ours = derived
            .eval(FunctionId::InverseDynamics, &inputs)
            .expect("inverse_dynamics");
        let want = robot.inverse_dynamics(&q, &qd, &u);
        for i in 0..n {
            assert!(
                (ours[i] - want[i]).abs() < 1e-9 * want.amax().max(1.0),
                "{ours:?} vs {want}"
            );
        }
    }
}

#[test]
fn a_payload_position_can_be_uncertain() {
    let text = format!(
        "{HEAD}gravity = [0.0, -9.81, 0.0]\n[[payload]]\nname = \"box\"\nlink = \"link2\"\nxyz = [0.5, 0.0, 0.0]\nmass = 2.0\n\
         uncertain = [\"mass\", \"origin.x\"]\n"
    );
    let (payload_spec, model) = load("payload_origin", &text).expect("valid");
    assert_eq!(payload_spec.symbol_names(), ["box.mass", "box.origin.x"]);
    assert_eq!(payload_spec.nominal_symbols(), [2.0, 0.5]);
    let (applied, _) = payload_spec.apply(&model, &[3.0, 0.7]).expect("applies");
    let joint = applied
        .joints
        .iter()
        .find(|j| j.name == "box_joint")
        .expect("payload joint");
    assert_eq!(joint.origin.xyz, [0.7, 0.0, 0.0]);
    assert_derived_matches_oracle(&payload_spec, &model, &[3.0, 0.7]);
    error(
        "payload_uncertain_angle",
        &spec(
            "[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = 1.0\nuncertain = [\"origin.yaw\"]\n",
        ),
        &["[[payload]] \"box\"", "\"origin.yaw\"", "not polynomial"],
    );
}

/// `base = "floating"`: accepted by the spec (the root floats, `floating_base` set) and derived
/// over nv = 6 + n; what the generator does not do yet (base parameters, the C ABI) is a clear
/// error; and the spec's own errors.
#[test]
fn floating_base() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/ur5/robot.urdf");
    let write = |name: &str, text: &str| {
        let folder = dir.path().join(name);
        std::fs::create_dir_all(&folder).unwrap();
        let path = folder.join("robot.toml");
        std::fs::write(&path, text).unwrap();
        path
    };
    let spec = write(
        "ur5_floating",
        &format!("urdf = {ur5:?}\ntip = \"tool0\"\nbase = \"floating\"\n"),
    );
    let (spec, model) = Spec::load(&spec).unwrap();
    assert!(spec.floating_base);
    assert_eq!(spec.base, 0);
    let e = derive(&model, &spec).unwrap_err().to_string();
    assert!(
        e.contains("ur5_floating/robot.toml") && e.contains("no uncertain parameter"),
        "{e}"
    );
    let standard = write(
        "ur5_standard_floating",
        &format!("urdf = {ur5:?}\ntip = \"tool0\"\nbase = \"floating\"\nstandard_bodies = true\n"),
    );
    let (spec, model) = Spec::load(&standard).unwrap();
    let derived = derive(&model, &spec).unwrap();
    assert!(derived.floating());
    assert_eq!((derived.nq(), derived.nv(), derived.p()), (13, 12, 70));
    assert_eq!(&derived.param_names()[..2], ["world.m", "world.mcx"]);
    let e = dynreg_codegen::generate_to_string(&standard);
    assert!(e.is_ok(), "{e:?}");
    let mut derived = derived;
    let e = dynreg_codegen::base_parameters(&mut derived)
        .unwrap_err()
        .to_string();
    assert!(e.contains("floating-base model"), "{e}");
    let base = write(
        "ur5_floating_base_parameters",
        &format!(
            "urdf = {ur5:?}\ntip = \"tool0\"\nbase = \"floating\"\nstandard_bodies = true\n\
             base_parameters = true\n"
        ),
    );
    let (spec, model) = Spec::load(&base).unwrap();
    let e = dynreg_codegen::derive_model(&model, &spec)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ur5_floating_base_parameters/robot.toml")
            && e.contains("field `base_parameters`")
            && e.contains("floating-base"),
        "{e}"
    );
    let fixed = write(
        "ur5_fixed",
        &format!("urdf = {ur5:?}\ntip = \"tool0\"\nbase = \"base_link\"\n"),
    );
    assert!(!Spec::load(&fixed).unwrap().0.floating_base);

    // `base` names either the floating base or a link, not both.
    let both = write(
        "both",
        &format!("urdf = {ur5:?}\ntip = \"tool0\"\nbase = \"floating\"\nbase = \"base_link\"\n"),
    );
    let e = Spec::load(&both).unwrap_err().to_string();
    assert!(
        e.contains("both/robot.toml") && e.contains("duplicate key") && e.contains("base"),
        "{e}"
    );

    // planar2's root carries nothing: it cannot float.
    let e = error(
        "floating_massless",
        &format!("{HEAD}base = \"floating\"\n"),
        &["field `base`", "a floating base needs mass"],
    );
    assert!(
        e.contains("link `base_link` and the links fixed to it"),
        "{e}"
    );

    // A link named `floating` makes the value ambiguous.
    let text = std::fs::read_to_string(ur5)
        .unwrap()
        .replace("\"world\"", "\"floating\"");
    let folder = dir.path().join("ambiguous");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("robot.urdf"), text).unwrap();
    let spec = write(
        "ambiguous",
        "urdf = \"robot.urdf\"\ntip = \"tool0\"\nbase = \"floating\"\n",
    );
    let e = Spec::load(&spec).unwrap_err().to_string();
    assert!(
        e.contains("ambiguous/robot.toml") && e.contains("a link named \"floating\""),
        "{e}"
    );
}
