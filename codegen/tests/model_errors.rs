//! Every error path of the model layer: each message must name the file, the link or joint and
//! the field. Also the warnings for legal but suspicious input.

use dynreg_codegen::model::{Model, load_urdf, parse_urdf};
use std::path::PathBuf;

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn unit_inertial() -> &'static str {
    r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#
}

fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{}</link>", unit_inertial())
}

fn revolute(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/>\
         <child link=\"{child}\"/><axis xyz=\"0 0 1\"/>{LIMIT}{extra}</joint>"
    )
}

/// A one-joint robot whose moving link is `<link name="arm">` with `arm_body` inside.
fn one_joint(arm_body: &str, joint_extra: &str) -> String {
    format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<link name=\"arm\">{arm_body}</link></robot>",
        revolute("shoulder", "base", "arm", joint_extra)
    )
}

fn inertial(mass: &str, i: [&str; 6]) -> String {
    format!(
        "<inertial><mass value=\"{mass}\"/><inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" \
         iyz=\"{}\" izz=\"{}\"/></inertial>",
        i[0], i[1], i[2], i[3], i[4], i[5]
    )
}

#[track_caller]
fn expect_error(xml: &str, source: &str, needles: &[&str]) -> String {
    match parse_urdf(xml, source) {
        Ok(_) => panic!("{source}: expected an error, the model was accepted"),
        Err(e) => {
            let text = e.to_string();
            assert_eq!(e.source_name, source);
            assert!(text.starts_with(&format!("{source}: ")), "{text}");
            for needle in needles {
                assert!(text.contains(needle), "missing {needle:?} in: {text}");
            }
            text
        }
    }
}

#[track_caller]
fn expect_ok(xml: &str) -> Model {
    match parse_urdf(xml, "ok.urdf") {
        Ok(model) => model,
        Err(e) => panic!("{e}"),
    }
}

#[track_caller]
fn expect_warning(model: &Model, needles: &[&str]) {
    let found = model
        .warnings
        .iter()
        .any(|w| needles.iter().all(|n| w.message.contains(n)));
    assert!(found, "no warning with {needles:?} in {:?}", model.warnings);
}

#[test]
fn malformed_xml() {
    expect_error(
        "<robot name=\"r\"><link name=\"a\"></robot>",
        "malformed.urdf",
        &["malformed URDF"],
    );
    expect_error("", "empty.urdf", &["malformed URDF"]);
    expect_error("not xml at all", "text.urdf", &["malformed URDF"]);
}

#[test]
fn missing_required_attribute() {
    let xml = "<robot name=\"r\"><link name=\"base\"/><link name=\"a\"/>\
               <joint name=\"j\" type=\"fixed\"><parent link=\"base\"/></joint></robot>";
    expect_error(xml, "nochild.urdf", &["malformed URDF", "child"]);
}

#[test]
fn no_links() {
    expect_error(
        "<robot name=\"r\"></robot>",
        "nolinks.urdf",
        &["robot `r`", "no <link>"],
    );
}

#[test]
fn unknown_parent_and_child() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}</robot>",
        link("arm"),
        revolute("shoulder", "bsae", "arm", "")
    );
    expect_error(
        &xml,
        "parent.urdf",
        &["joint `shoulder`", "field `parent`", "`bsae`"],
    );
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}</robot>",
        link("arm"),
        revolute("shoulder", "base", "amr", "")
    );
    expect_error(
        &xml,
        "child.urdf",
        &["joint `shoulder`", "field `child`", "`amr`"],
    );
}

#[test]
fn cycles() {
    // Root base is fine, but b and c form a loop off to the side.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}{}{}{}</robot>",
        link("a"),
        link("b"),
        link("c"),
        revolute("j0", "base", "a", ""),
        revolute("j1", "b", "c", "") + &revolute("j2", "c", "b", "")
    );
    expect_error(&xml, "cycle.urdf", &["link `", "cycle", "`b`", "`c`"]);
    // Every link a child: no root at all.
    let xml = format!(
        "<robot name=\"r\">{}{}{}{}</robot>",
        link("a"),
        link("b"),
        revolute("j1", "a", "b", ""),
        revolute("j2", "b", "a", "")
    );
    expect_error(&xml, "loop.urdf", &["cycle", "`a`", "`b`", "no root"]);
    // A joint from a link to itself.
    let xml = format!(
        "<robot name=\"r\">{}{}</robot>",
        link("a"),
        revolute("self", "a", "a", "")
    );
    expect_error(
        &xml,
        "self.urdf",
        &["joint `self`", "field `child`", "cycle"],
    );
}

#[test]
fn several_roots_are_named() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/><link name=\"stray\"/>{}{}</robot>",
        link("arm"),
        revolute("j", "base", "arm", "")
    );
    expect_error(
        &xml,
        "roots.urdf",
        &["several root links", "`base`", "`stray`"],
    );
}

#[test]
fn link_child_of_two_joints() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}{}{}</robot>",
        link("a"),
        link("b"),
        revolute("j1", "base", "a", "") + &revolute("j2", "base", "b", ""),
        revolute("j3", "a", "b", "")
    );
    expect_error(
        &xml,
        "twoparents.urdf",
        &["joint `j3`", "field `child`", "`b`", "`j2`"],
    );
}

#[test]
fn duplicate_names() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}{}</robot>",
        link("arm"),
        link("arm"),
        revolute("j", "base", "arm", "")
    );
    expect_error(
        &xml,
        "duplink.urdf",
        &["link `arm`", "field `name`", "duplicate"],
    );
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}{}{}</robot>",
        link("a"),
        link("b"),
        revolute("j", "base", "a", ""),
        revolute("j", "a", "b", "")
    );
    expect_error(
        &xml,
        "dupjoint.urdf",
        &["joint `j`", "field `name`", "duplicate"],
    );
}

#[test]
fn empty_names() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/><link name=\"\"/>{}</robot>",
        link("a")
    );
    expect_error(
        &xml,
        "emptyname.urdf",
        &["link `#2`", "field `name`", "empty"],
    );
}

#[test]
fn zero_axis() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<joint name=\"shoulder\" type=\"revolute\">\
         <parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 0\"/>{LIMIT}</joint></robot>",
        link("arm")
    );
    expect_error(
        &xml,
        "axis.urdf",
        &["joint `shoulder`", "field `axis`", "zero axis"],
    );
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/zero_axis.urdf");
    let Err(e) = load_urdf(&path) else {
        panic!("zero_axis.urdf accepted");
    };
    assert!(e.to_string().contains("zero_axis.urdf"), "{e}");
    assert!(e.message.contains("joint `elbow`: field `axis`"), "{e}");
}

#[test]
fn non_finite_numbers() {
    let bad_origin = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<joint name=\"shoulder\" type=\"revolute\">\
         <origin xyz=\"0 NaN 0\"/><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint></robot>",
        link("arm")
    );
    expect_error(
        &bad_origin,
        "nan.urdf",
        &["joint `shoulder`", "field `origin xyz`", "NaN"],
    );
    let bad_rpy = bad_origin.replace("xyz=\"0 NaN 0\"", "rpy=\"0 0 inf\"");
    expect_error(
        &bad_rpy,
        "inf.urdf",
        &["joint `shoulder`", "field `origin rpy`", "inf"],
    );
    let bad_axis = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<joint name=\"shoulder\" type=\"revolute\">\
         <parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 -inf\"/>{LIMIT}</joint></robot>",
        link("arm")
    );
    expect_error(
        &bad_axis,
        "axisinf.urdf",
        &["joint `shoulder`", "field `axis`", "non-finite"],
    );
    let xml = one_joint(&inertial("inf", ["1", "0", "0", "1", "0", "1"]), "");
    expect_error(
        &xml,
        "mass.urdf",
        &["link `arm`", "field `inertial mass`", "non-finite"],
    );
    let xml = one_joint(&inertial("1", ["1", "nan", "0", "1", "0", "1"]), "");
    expect_error(
        &xml,
        "ixy.urdf",
        &["link `arm`", "field `inertial inertia ixy`", "NaN"],
    );
    let xml = one_joint(
        "<inertial><origin xyz=\"0 0 0\" rpy=\"nan 0 0\"/><mass value=\"1\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>",
        "",
    );
    expect_error(
        &xml,
        "irpy.urdf",
        &["link `arm`", "field `inertial origin rpy`"],
    );
    let xml = one_joint(unit_inertial(), "<dynamics damping=\"nan\"/>");
    expect_error(
        &xml,
        "damp.urdf",
        &["joint `shoulder`", "field `dynamics damping`"],
    );
    let xml = one_joint(unit_inertial(), "").replace("lower=\"-1\"", "lower=\"nan\"");
    expect_error(
        &xml,
        "limnan.urdf",
        &["joint `shoulder`", "field `limit lower`", "NaN"],
    );
}

#[test]
fn malformed_vector_components() {
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<joint name=\"shoulder\" type=\"revolute\">\
         <origin xyz=\"0 0 abc 1\"/><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint></robot>",
        link("arm")
    );
    expect_error(
        &xml,
        "vec.urdf",
        &["joint `shoulder`", "field `origin xyz`", "`abc`"],
    );
    let xml = one_joint(
        "<inertial><origin rpy=\"0 0,1 0\"/><mass value=\"1\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>",
        "",
    );
    expect_error(
        &xml,
        "rpy.urdf",
        &["link `arm`", "field `origin rpy`", "`0,1`"],
    );
    let xml =
        one_joint(unit_inertial(), "").replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 1\"/>");
    expect_error(
        &xml,
        "axis2.urdf",
        &[
            "joint `shoulder`",
            "field `axis xyz`",
            "holds 2 numbers, expected 3",
        ],
    );
}

#[test]
fn huge_numbers() {
    let xml = one_joint(&inertial("1e308", ["1", "0", "0", "1", "0", "1"]), "");
    expect_error(
        &xml,
        "huge.urdf",
        &["link `arm`", "field `inertial mass`", "exceeds"],
    );
    let xml = one_joint(&inertial("1", ["1e13", "0", "0", "1e13", "0", "1e13"]), "");
    expect_error(
        &xml,
        "big.urdf",
        &["link `arm`", "field `inertial inertia ixx`", "exceeds"],
    );
    // Beyond f64 parses as infinity: still an error, never an overflow.
    let xml = one_joint(&inertial("1e400", ["1", "0", "0", "1", "0", "1"]), "");
    expect_error(&xml, "over.urdf", &["link `arm`", "field `inertial mass`"]);
    // Just inside the bound: accepted (no overflow in the mass-distribution checks).
    let big = "1e12";
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/><joint name=\"j\" type=\"prismatic\">\
         <origin xyz=\"{big} {big} {big}\"/><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint>\
         <link name=\"arm\">{}</link></robot>",
        inertial(big, [big, "0", "0", big, "0", big])
    );
    expect_ok(&xml);
}

#[test]
fn negative_mass_damping_friction() {
    let xml = one_joint(&inertial("-1", ["1", "0", "0", "1", "0", "1"]), "");
    expect_error(
        &xml,
        "negmass.urdf",
        &["link `arm`", "field `inertial mass`", "negative"],
    );
    let xml = one_joint(unit_inertial(), "<dynamics damping=\"-0.1\"/>");
    expect_error(
        &xml,
        "negdamp.urdf",
        &["joint `shoulder`", "field `dynamics damping`", "negative"],
    );
    let xml = one_joint(unit_inertial(), "<dynamics friction=\"-2\"/>");
    expect_error(
        &xml,
        "negfric.urdf",
        &["joint `shoulder`", "field `dynamics friction`", "negative"],
    );
}

#[test]
fn unphysical_inertia() {
    let xml = one_joint(&inertial("1", ["-0.1", "0", "0", "1", "0", "1"]), "");
    expect_error(
        &xml,
        "negdiag.urdf",
        &["link `arm`", "field `inertial inertia ixx`", "negative"],
    );
    let xml = one_joint(&inertial("1", ["1", "0", "0", "1", "0", "-1e-3"]), "");
    expect_error(
        &xml,
        "negizz.urdf",
        &["link `arm`", "field `inertial inertia izz`", "negative"],
    );
    // Positive diagonal, indefinite matrix: eigenvalues −1, 1, 3.
    let xml = one_joint(&inertial("1", ["1", "2", "0", "1", "0", "1"]), "");
    expect_error(
        &xml,
        "indef.urdf",
        &[
            "link `arm`",
            "field `inertial inertia`",
            "positive semi-definite",
            "-1.0",
        ],
    );
    // Definite but impossible: 3 > 1 + 1.
    let xml = one_joint(&inertial("1", ["1", "0", "0", "1", "0", "3"]), "");
    expect_error(
        &xml,
        "triangle.urdf",
        &[
            "link `arm`",
            "field `inertial inertia`",
            "triangle inequality",
            "3.0",
        ],
    );
    // Equality (a thin rod or flat plate) and tiny rounding are accepted.
    expect_ok(&one_joint(
        &inertial("1", ["1", "0", "0", "1", "0", "2"]),
        "",
    ));
    expect_ok(&one_joint(
        &inertial("1", ["1", "0", "0", "1", "0", "2.0000001"]),
        "",
    ));
    // Zero up to rounding (a real URDF writes 1e-20 off-diagonal entries on a zero inertia).
    expect_ok(&one_joint(
        &inertial("1", ["0", "0", "1.3e-20", "0", "0", "0"]),
        "",
    ));
    expect_ok(&one_joint(
        &inertial("1", ["-1e-20", "0", "0", "1e-20", "0", "1e-20"]),
        "",
    ));
}

/// Real URDFs often give the base link a placeholder inertia; it never moves, so it is only a
/// warning there, while the same inertia on a moving link stays an error.
#[test]
fn unphysical_inertia_fixed_to_the_world_is_a_warning() {
    let placeholder = inertial("1", ["0", "0", "0", "0", "0", "3e-6"]);
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\">{placeholder}</link>\
         <link name=\"camera\">{placeholder}</link>\
         <joint name=\"mount\" type=\"fixed\"><parent link=\"base\"/><child link=\"camera\"/></joint>\
         {}<link name=\"arm\">{}</link></robot>",
        revolute("shoulder", "base", "arm", ""),
        unit_inertial()
    );
    let model = expect_ok(&xml);
    expect_warning(
        &model,
        &["link `base`", "triangle inequality", "fixed to the world"],
    );
    expect_warning(
        &model,
        &["link `camera`", "triangle inequality", "fixed to the world"],
    );
    let xml = one_joint(&placeholder, "");
    expect_error(&xml, "moving.urdf", &["link `arm`", "triangle inequality"]);
}

#[test]
fn limits() {
    let xml = one_joint(unit_inertial(), "")
        .replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"");
    expect_error(
        &xml,
        "limits.urdf",
        &["joint `shoulder`", "field `limit`", "lower limit 1"],
    );
    let xml = one_joint(unit_inertial(), "").replace("effort=\"1\"", "effort=\"-5\"");
    expect_error(
        &xml,
        "effort.urdf",
        &["joint `shoulder`", "field `limit effort`", "negative"],
    );
    let xml = one_joint(unit_inertial(), "").replace("velocity=\"1\"", "velocity=\"-5\"");
    expect_error(
        &xml,
        "vel.urdf",
        &["joint `shoulder`", "field `limit velocity`", "negative"],
    );
}

#[test]
fn singular_mass_matrix() {
    // Revolute joint carrying only massless links.
    let xml = "<robot name=\"r\"><link name=\"base\"/><joint name=\"j\" type=\"revolute\">\
               <parent link=\"base\"/><child link=\"a\"/><axis xyz=\"0 0 1\"/>\
               <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
               <link name=\"a\"/><joint name=\"f\" type=\"fixed\"><parent link=\"a\"/>\
               <child link=\"b\"/></joint><link name=\"b\"/></robot>";
    expect_error(
        xml,
        "singular.urdf",
        &["joint `j`", "field `child`", "singular", "`a`"],
    );
    // Massless thin rod along z, joint about z: no inertia about the axis, still singular.
    let xml = one_joint(&inertial("0", ["1", "0", "0", "1", "0", "0"]), "");
    expect_error(&xml, "axisless.urdf", &["joint `shoulder`", "singular"]);
    // Prismatic joint moving no mass, whatever the inertia.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/><joint name=\"slide\" type=\"prismatic\">\
         <parent link=\"base\"/><child link=\"a\"/>{LIMIT}</joint><link name=\"a\">{}</link></robot>",
        inertial("0", ["1", "0", "0", "1", "0", "1"])
    );
    expect_error(
        &xml,
        "prism.urdf",
        &["joint `slide`", "field `child`", "no mass"],
    );
}

#[test]
fn mimic_joint_follows_its_leader() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/mimic.urdf");
    let model = load_urdf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        model.dofs.len(),
        1,
        "the mimic joint is no degree of freedom"
    );
    assert_eq!(model.bodies.len(), 2, "but it moves a body");
    let follower = &model.joints[model.bodies[1]];
    assert_eq!(follower.name, "finger_b");
    assert_eq!(follower.dof, None);
    let c = model.coupling[1];
    assert_eq!((c.dof, c.multiplier, c.offset), (0, 1.0, 0.0));
}

/// A robot with one independent joint `lead` and mimic joints given as (name, parent link,
/// `<mimic>` element); every joint's child link is named after it.
fn mimic_robot(mimics: &[(&str, &str, &str)]) -> String {
    let mut xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}",
        revolute("lead", "base", "lead_link", ""),
        link("lead_link")
    );
    for (name, parent, mimic) in mimics {
        xml += &revolute(name, parent, &format!("{name}_link"), mimic);
        xml += &link(&format!("{name}_link"));
    }
    xml + "</robot>"
}

#[test]
fn mimic_chains_compose() {
    let model = expect_ok(&mimic_robot(&[
        // Declared before its own leader: order in the file does not matter.
        (
            "c",
            "b_link",
            r#"<mimic joint="b" multiplier="3" offset="0.5"/>"#,
        ),
        (
            "b",
            "lead_link",
            r#"<mimic joint="lead" multiplier="-2" offset="0.25"/>"#,
        ),
    ]));
    assert_eq!(model.dofs.len(), 1);
    let by_name = |n: &str| {
        let j = model.joints.iter().position(|j| j.name == n).unwrap();
        model.coupling[model.joints[j].body.unwrap()]
    };
    // q_b = −2·q + 0.25; q_c = 3·q_b + 0.5 = −6·q + 1.25.
    let b = by_name("b");
    assert_eq!((b.dof, b.multiplier, b.offset), (0, -2.0, 0.25));
    let c = by_name("c");
    assert_eq!((c.dof, c.multiplier, c.offset), (0, -6.0, 1.25));
}

#[test]
fn mimic_errors_name_the_joint_and_field() {
    expect_error(
        &mimic_robot(&[("f", "lead_link", r#"<mimic joint="nobody"/>"#)]),
        "unknown.urdf",
        &[
            "joint `f`",
            "field `mimic`",
            "attribute `joint`",
            "`nobody`",
        ],
    );
    expect_error(
        &mimic_robot(&[("f", "lead_link", r#"<mimic joint="lead" multiplier="0"/>"#)]),
        "zero.urdf",
        &[
            "joint `f`",
            "field `mimic`",
            "attribute `multiplier`",
            "zero",
        ],
    );
    expect_error(
        &mimic_robot(&[("f", "lead_link", r#"<mimic joint="lead" multiplier="x"/>"#)]),
        "text.urdf",
        &["mimic", "multiplier"],
    );
    expect_error(
        &mimic_robot(&[("f", "lead_link", r#"<mimic joint="f"/>"#)]),
        "self.urdf",
        &["joint `f`", "field `mimic`", "cycle", "`f` → `f`"],
    );
    expect_error(
        &mimic_robot(&[
            ("f", "lead_link", r#"<mimic joint="g"/>"#),
            ("g", "f_link", r#"<mimic joint="h"/>"#),
            ("h", "g_link", r#"<mimic joint="f"/>"#),
        ]),
        "cycle.urdf",
        &["field `mimic`", "cycle", "`f`", "`g`", "`h`"],
    );
    // A fixed leader: the joint to follow does not move.
    let fixed_leader = format!(
        "<robot name=\"r\"><link name=\"base\"/><joint name=\"weld\" type=\"fixed\">\
         <parent link=\"base\"/><child link=\"w\"/></joint>{}{}{}</robot>",
        link("w"),
        revolute("f", "w", "f_link", r#"<mimic joint="weld"/>"#),
        link("f_link")
    );
    expect_error(
        &fixed_leader,
        "fixed_leader.urdf",
        &["joint `f`", "field `mimic`", "`weld` is a fixed joint"],
    );
}

#[test]
fn mimic_warnings() {
    // On a fixed joint a <mimic> moves nothing and is ignored; on a mimic joint <dynamics> is.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}{}<joint name=\"weld\" type=\"fixed\">\
         <parent link=\"a\"/><child link=\"w\"/><mimic joint=\"lead\"/></joint>{}{}{}</robot>",
        revolute("lead", "base", "a", ""),
        link("a"),
        link("w"),
        revolute(
            "f",
            "a",
            "f_link",
            r#"<mimic joint="lead"/><dynamics damping="0.1"/>"#
        ),
        link("f_link")
    );
    let model = expect_ok(&xml);
    let text: Vec<&str> = model.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(
        text.iter().any(|w| w.contains("joint `weld`")
            && w.contains("field `mimic`")
            && w.contains("ignored")),
        "{text:?}"
    );
    assert!(
        text.iter().any(|w| w.contains("joint `f`")
            && w.contains("field `dynamics`")
            && w.contains("`lead`")),
        "{text:?}"
    );
    assert_eq!(model.dofs.len(), 1);
}

#[test]
fn mimic_group_moving_mass_is_not_singular() {
    // The leader's own link is massless, but its mimic joint moves mass: D is 1×1 and positive.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<link name=\"a\"/>{}{}</robot>",
        revolute("lead", "base", "a", ""),
        revolute(
            "f",
            "base",
            "f_link",
            r#"<mimic joint="lead" multiplier="-1"/>"#
        ),
        link("f_link")
    );
    expect_ok(&xml);
    // Neither moves anything: singular.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}<link name=\"a\"/>{}<link name=\"b\"/>\
         </robot>",
        revolute("lead", "base", "a", ""),
        revolute("f", "base", "b", r#"<mimic joint="lead"/>"#),
    );
    expect_error(
        &xml,
        "singular.urdf",
        &["joint `lead`", "field `child`", "singular"],
    );
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar", "spherical", "hinge"] {
        let xml = format!(
            "<robot name=\"r\"><link name=\"base\"/>{}<joint name=\"odd\" type=\"{kind}\">\
             <parent link=\"base\"/><child link=\"arm\"/></joint></robot>",
            link("arm")
        );
        expect_error(&xml, "type.urdf", &["joint `odd`", "field `type`", kind]);
    }
}

#[test]
fn unreadable_file() {
    let Err(e) = load_urdf(std::path::Path::new("/nonexistent/robot.urdf")) else {
        panic!("missing file accepted");
    };
    assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");
    assert!(e.message.contains("cannot read"), "{e}");
}

#[test]
fn warnings_for_legal_but_suspicious_input() {
    // Zero mass with non-zero inertia: legal, D invertible, but flagged twice.
    let model = expect_ok(&one_joint(
        &inertial("0", ["1", "0", "0", "1", "0", "1"]),
        "",
    ));
    expect_warning(
        &model,
        &["link `arm`", "field `inertial mass`", "mass is 0"],
    );
    expect_warning(&model, &["joint `shoulder`", "moves no mass"]);
    // Revolute without <limit>.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/><joint name=\"free\" type=\"revolute\">\
         <parent link=\"base\"/><child link=\"a\"/></joint>{}</robot>",
        link("a")
    );
    let model = expect_ok(&xml);
    expect_warning(&model, &["joint `free`", "field `limit`", "no <limit>"]);
    // A massless moving body carrying a massive child.
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"/><link name=\"hub\"/>{}{}{}</robot>",
        link("arm"),
        revolute("j1", "base", "hub", ""),
        revolute("j2", "hub", "arm", "")
    );
    let model = expect_ok(&xml);
    expect_warning(&model, &["joint `j1`", "link `hub`", "massless"]);
    // Nothing moves.
    let model = expect_ok("<robot name=\"r\"><link name=\"base\"/></robot>");
    expect_warning(&model, &["no moving joint"]);
    assert!(model.dofs.is_empty());
}
