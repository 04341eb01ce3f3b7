//! A spec whose base is not the URDF root: the base hangs from the root through a rotated fixed
//! joint, so the generated functions, which work in the base frame with gravity given in the
//! base frame, must equal the world-frame oracle rotated into the base.

use dynreg_codegen::Spec;
use dynreg_codegen::numeric::Robot;
use dynreg_codegen::{FunctionId, Inputs, derive};
use nalgebra::{DMatrix, Vector3};
use std::path::Path;

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="hung">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <origin xyz="0.3 -0.2 1.5" rpy="2.8 0.4 -1.1"/>
    <parent link="world"/>
    <child link="base"/>
  </joint>
  <link name="base"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="a">
    <inertial>
      <origin xyz="0.1 0.02 0.05" rpy="0.1 0 0.2"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <origin xyz="0.3 0 0.05" rpy="0.3 0 0"/>
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="b">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0.3 0 0" rpy="0 0.5 0"/>
    <parent link="b"/>
    <child link="tool"/>
  </joint>
  <link name="tool"/>
</robot>
"#;

fn close(what: &str, ours: &[f64], want: &[f64]) {
    assert_eq!(ours.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (i, (a, b)) in ours.iter().zip(want).enumerate() {
        assert!((a - b).abs() <= 1e-9 * scale, "{what}[{i}]: {a} vs {b}");
    }
}

#[test]
fn functions_are_in_the_base_frame() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("generate_base_frame");
    std::fs::create_dir_all(&dir).expect("scratch folder");
    std::fs::write(dir.join("robot.urdf"), URDF).expect("URDF");
    std::fs::write(
        dir.join("robot.toml"),
        "urdf = \"robot.urdf\"\nbase = \"base\"\ntip = \"tool\"\ngravity = [0.0, 0.0, -9.81]\n\
         [[link]]\nname = \"b\"\nuncertain = [\"mass\"]\n",
    )
    .expect("spec");
    let (spec, model) = Spec::load(&dir.join("robot.toml")).expect("valid");
    let derived = derive(&model, &spec).expect("derives");

    // The oracle in the world frame: the base pose and gravity rotated out of the base frame.
    let world = Robot::new(&model, [0.0; 3]).expect("robot");
    let base = world.frame_pose(&[0.0, 0.0], "base").expect("base");
    let gravity = base.rotation * Vector3::new(0.0, 0.0, -9.81);
    let oracle = world.with_gravity(gravity.into()).expect("gravity");
    let rb = base.rotation.to_rotation_matrix().matrix().transpose();

    let lambda = [1.0];
    for (q, qd, u) in [
        ([0.4, -1.1], [0.7, 1.3], [0.2, -0.5]),
        ([2.2, 0.6], [-1.0, 0.4], [1.0, 0.3]),
    ] {
        let inputs = Inputs {
            q: &q,
            qd: &qd,
            u: &u,
            lambda: &lambda,
            ..Default::default()
        };
        let eval = |id: FunctionId| {
            derived
                .eval(id, &inputs)
                .expect("every function is derived")
        };
        close(
            "gravity",
            &eval(FunctionId::Gravity),
            oracle.gravity_torque(&q).as_slice(),
        );
        close(
            "inverse_dynamics",
            &eval(FunctionId::InverseDynamics),
            oracle.inverse_dynamics(&q, &qd, &u).as_slice(),
        );
        let pose = base.inverse() * oracle.frame_pose(&q, "tool").expect("tool");
        let mut want: Vec<f64> = pose
            .rotation
            .to_rotation_matrix()
            .matrix()
            .as_slice()
            .to_vec();
        want.extend(pose.translation.vector.iter());
        close("tip_pose", &eval(FunctionId::TipPose), &want);
        let j = oracle.frame_jacobian(&q, "tool").expect("tool");
        let mut jb = DMatrix::<f64>::zeros(6, 2);
        for c in 0..2 {
            let lin = rb * j.fixed_view::<3, 1>(0, c);
            let ang = rb * j.fixed_view::<3, 1>(3, c);
            jb.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
            jb.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
        }
        close(
            "tip_jacobian",
            &eval(FunctionId::TipJacobian),
            jb.as_slice(),
        );
    }
    // The world-frame answer is different: the test would notice a base frame ignored.
    let q = [0.4, -1.1];
    let world_pose = oracle.frame_pose(&q, "tool").expect("tool");
    let generated = derived
        .eval(
            FunctionId::TipPose,
            &Inputs {
                q: &q,
                qd: &[0.0; 2],
                u: &[0.0; 2],
                lambda: &lambda,
                ..Default::default()
            },
        )
        .expect("tip_pose");
    assert!((generated[9] - world_pose.translation.vector[0]).abs() > 1e-3);
}
