//! The URDF reader on well-formed input: tree, order, indices, values, merging.

use approx::assert_relative_eq;
use dynreg_codegen::model::{JointKind, Model, load_urdf, parse_urdf};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/urdf")
        .join(name)
}

fn parse(xml: &str) -> Model {
    match parse_urdf(xml, "test.urdf") {
        Ok(model) => model,
        Err(e) => panic!("{e}"),
    }
}

fn inertial(xyz: &str, rpy: &str, mass: f64, diag: [f64; 3]) -> String {
    format!(
        r#"<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>
        <inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        diag[0], diag[1], diag[2]
    )
}

fn unit_link(name: &str) -> String {
    format!(
        "<link name=\"{name}\">{}</link>",
        inertial("0 0 0", "0 0 0", 1.0, [0.1, 0.1, 0.1])
    )
}

#[test]
fn two_link_tree_and_order() {
    let model = load_urdf(&data("two_link.urdf")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.name, "two_link");
    let links: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, ["base", "upper", "fore", "tool"]);
    let joints: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["shoulder", "elbow", "tool_joint"]);
    assert_eq!(model.dofs, vec![0, 1]);
    assert_eq!(model.joints[0].kind, JointKind::Revolute);
    assert_eq!(model.joints[1].kind, JointKind::Continuous);
    assert_eq!(model.joints[2].kind, JointKind::Fixed);
    assert_eq!(model.joints[0].dof, Some(0));
    assert_eq!(model.joints[1].dof, Some(1));
    assert_eq!(model.joints[2].dof, None);
    assert_eq!((model.joints[0].parent, model.joints[0].child), (0, 1));
    assert_eq!((model.joints[2].parent, model.joints[2].child), (2, 3));
    assert_eq!(model.links[0].parent_joint, None);
    assert_eq!(model.links[0].child_joints, vec![0]);
    assert_eq!(model.links[3].parent_joint, Some(2));
    let bodies: Vec<Option<usize>> = model.links.iter().map(|l| l.body).collect();
    assert_eq!(bodies, [None, Some(0), Some(1), Some(1)]);
    assert!(model.links[0].inertial.is_none());
    assert_eq!(model.joints[0].origin.xyz, [0.0, 0.0, 0.1]);
    assert_eq!(model.joints[0].damping, 0.1);
    assert_eq!(model.joints[0].friction, 0.05);
    let limit = model.joints[0].limit.unwrap();
    assert_eq!(
        (limit.lower, limit.upper, limit.effort, limit.velocity),
        (-3.0, 3.0, 10.0, 2.0)
    );
    // Continuous without <limit>, <axis xyz="0 0 2"> normalized.
    assert_eq!(model.joints[1].limit, None);
    assert_eq!(model.joints[1].axis, [0.0, 0.0, 1.0]);
    assert_eq!(model.joints[1].damping, 0.0);
    assert_eq!(model.joints[2].axis, [1.0, 0.0, 0.0]);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

#[test]
fn fixed_joint_mid_chain_merges_into_parent_body() {
    // l1: 1 kg at (0.1, 0, 0); l1b, 0.5 m further out behind a fixed joint rotated 90° about z.
    let xml = format!(
        r#"<robot name="merge"><link name="base"/>
        <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
          <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <link name="l1">{}</link>
        <joint name="f" type="fixed"><origin xyz="0.5 0 0" rpy="0 0 1.5707963267948966"/>
          <parent link="l1"/><child link="l1b"/></joint>
        <link name="l1b">{}</link>
        <joint name="j2" type="revolute"><origin xyz="0 0 0.3"/><parent link="l1b"/>
          <child link="l2"/><axis xyz="1 0 0"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        {}
        </robot>"#,
        inertial("0.1 0 0", "0 0 0", 1.0, [0.01, 0.02, 0.03]),
        inertial("0 0 0", "0 0 0", 2.0, [0.1, 0.2, 0.3]),
        unit_link("l2"),
    );
    let model = parse(&xml);
    let l1b = model.link_index("l1b").unwrap();
    assert_eq!(model.links[l1b].body, Some(0));
    assert_eq!(
        model.link_index("l2").map(|l| model.links[l].body),
        Some(Some(1))
    );
    let params = model.body_params();
    assert_eq!(params.len(), 2);
    // By hand: m = 3; m·c = 1·0.1 + 2·0.5 along x; l1 about the origin diag(0.01, 0.03, 0.04);
    // l1b rotated diag(0.2, 0.1, 0.3), plus 2·0.25 on yy and zz: diag(0.2, 0.6, 0.8).
    let expected = [3.0, 1.1, 0.0, 0.0, 0.21, 0.0, 0.63, 0.0, 0.0, 0.84];
    for (got, want) in params[0].to_array().iter().zip(expected) {
        assert_relative_eq!(*got, want, epsilon = 1e-12);
    }
}

#[test]
fn rpy_on_inertial_origin_rotates_inertia() {
    let xml = format!(
        r#"<robot name="r"><link name="base"/>
        <joint name="j" type="revolute"><parent link="base"/><child link="l"/>
          <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <link name="l">{}</link></robot>"#,
        inertial("0 0 0", "1.5707963267948966 0 0", 1.0, [1.0, 2.0, 2.5])
    );
    let model = parse(&xml);
    let inertial = model.links[1].inertial.unwrap();
    assert_eq!(inertial.origin.rpy, [std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    // A quarter turn about x swaps the y and z moments.
    let p = model.body_params()[0].to_array();
    assert_relative_eq!(p[4], 1.0, epsilon = 1e-12);
    assert_relative_eq!(p[6], 2.5, epsilon = 1e-12);
    assert_relative_eq!(p[9], 2.0, epsilon = 1e-12);
    assert_relative_eq!(p[8], 0.0, epsilon = 1e-12);
}

#[test]
fn continuous_and_prismatic_joints() {
    let xml = format!(
        r#"<robot name="r"><link name="base"/>
        <joint name="spin" type="continuous"><parent link="base"/><child link="a"/>
          <axis xyz="0 1 0"/></joint>{}
        <joint name="slide" type="prismatic"><origin xyz="0 0 1" rpy="0.1 0.2 0.3"/>
          <parent link="a"/><child link="b"/><axis xyz="0 0 -1"/>
          <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>{}
        </robot>"#,
        unit_link("a"),
        unit_link("b")
    );
    let model = parse(&xml);
    assert_eq!(model.joints[0].kind, JointKind::Continuous);
    assert!(model.joints[0].kind.is_moving());
    assert_eq!(model.joints[0].axis, [0.0, 1.0, 0.0]);
    assert_eq!(model.joints[1].kind, JointKind::Prismatic);
    assert_eq!(model.joints[1].axis, [0.0, 0.0, -1.0]);
    assert_eq!(model.joints[1].origin.rpy, [0.1, 0.2, 0.3]);
    assert_eq!(model.dofs, vec![0, 1]);
}

#[test]
fn siblings_keep_file_order_not_name_order() {
    // Children of base in file order: zeta, alpha (+ alpha's child beta), mid.
    let xml = format!(
        r#"<robot name="r">
        {}{}{}{}<link name="base"/>
        <joint name="zeta" type="revolute"><parent link="base"/><child link="z"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="beta" type="revolute"><parent link="a"/><child link="b"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="alpha" type="revolute"><parent link="base"/><child link="a"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="mid" type="revolute"><parent link="base"/><child link="m"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#,
        unit_link("z"),
        unit_link("a"),
        unit_link("b"),
        unit_link("m"),
    );
    let model = parse(&xml);
    let joints: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["zeta", "alpha", "beta", "mid"]);
    let links: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, ["base", "z", "a", "b", "m"]);
    assert_eq!(model.links[0].child_joints, vec![0, 1, 3]);
    assert_eq!(model.links[2].child_joints, vec![2]);
    assert_eq!(model.dofs, vec![0, 1, 2, 3]);
}

#[test]
fn axis_normalized_and_defaulted() {
    let xml = format!(
        r#"<robot name="r"><link name="base"/>
        <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
          <axis xyz="3 0 4"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>{}
        <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>{}
        </robot>"#,
        unit_link("a"),
        unit_link("b")
    );
    let model = parse(&xml);
    assert_relative_eq!(model.joints[0].axis[0], 0.6, epsilon = 1e-15);
    assert_relative_eq!(model.joints[0].axis[2], 0.8, epsilon = 1e-15);
    // No <axis>: URDF's default (1, 0, 0).
    assert_eq!(model.joints[1].axis, [1.0, 0.0, 0.0]);
}

#[test]
fn missing_inertial_is_none_and_present_zero_inertial_is_kept() {
    let xml = format!(
        r#"<robot name="r"><link name="base"><inertial><mass value="0"/>
          <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <link name="a"/>
        <joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>{}
        </robot>"#,
        unit_link("b")
    );
    let model = parse(&xml);
    let base = &model.links[0];
    assert!(base.inertial.is_some_and(|i| i.mass == 0.0));
    assert!(model.links[1].inertial.is_none());
    assert!(model.links[2].inertial.is_some());
    // The massless link a carries b through a fixed joint: one body with b's mass.
    assert_relative_eq!(model.body_params()[0].mass, 1.0);
}

#[test]
fn limits_may_be_infinite_in_urdf_1_2() {
    let xml = format!(
        r#"<robot name="r" version="1.2"><link name="base"/>
        <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
          <limit effort="3"/></joint>{}</robot>"#,
        unit_link("a")
    );
    let model = parse(&xml);
    let limit = model.joints[0].limit.unwrap();
    assert_eq!(limit.lower, f64::NEG_INFINITY);
    assert_eq!(limit.upper, f64::INFINITY);
    assert_eq!(limit.effort, 3.0);
}

#[test]
fn elements_unknown_to_urdf_are_ignored() {
    let xml = format!(
        r#"<robot name="r"><link name="base"/>
        <transmission name="t"><type>x</type></transmission>
        <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
        <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/>
          <safety_controller k_velocity="1"/></joint>{}</robot>"#,
        unit_link("a")
    );
    let model = parse(&xml);
    assert_eq!(model.joints.len(), 1);
}
