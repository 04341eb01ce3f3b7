//! The numeric dynamics on a floating base (`FloatingRobot`): identities between its quantities,
//! the fixed-base oracle where the two must agree, closed forms for a free body, and the base
//! rows against the rate of the robot's linear momentum and the Jacobian against the motion of
//! its frames, both by finite differences along an exactly parameterized path.

mod numeric_support;

use dynreg_codegen::model::{JointKind, Model, load_urdf};
use dynreg_codegen::numeric::{FloatingRobot, JointExtras, Robot};
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use numeric_support::{Builder, assert_close, assert_close_m, inertial, origin, spatial_tree};
use std::path::Path;

const GRAVITY: [f64; 3] = [0.3, -0.2, -9.81];

/// A small deterministic generator, so every state is reproducible.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, n: usize, r: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(-r, r)).collect()
    }
    fn rotation(&mut self) -> UnitQuaternion<f64> {
        let axis = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), 0.5);
        UnitQuaternion::from_scaled_axis(axis.normalize() * self.range(-3.0, 3.0))
    }
}

/// q = [position; quaternion (x, y, z, w); joints].
fn configuration(position: Vector3<f64>, r: &UnitQuaternion<f64>, joints: &[f64]) -> Vec<f64> {
    let c = r.quaternion().coords; // (x, y, z, w)
    let mut q = vec![position.x, position.y, position.z, c.x, c.y, c.z, c.w];
    q.extend_from_slice(joints);
    q
}

/// A random state (q, v, a) of `robot`.
fn state(robot: &FloatingRobot, rng: &mut Lcg) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = robot.joint_dof();
    let position = Vector3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(0.0, 2.0),
    );
    let q = configuration(position, &rng.rotation(), &rng.vec(n, 3.0));
    (q, rng.vec(6 + n, 2.0), rng.vec(6 + n, 3.0))
}

fn floating(model: &Model) -> FloatingRobot {
    FloatingRobot::new(model, GRAVITY).unwrap()
}

/// The mimic gripper, with a body on its (massless) root so that it can float.
fn gripper() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gripper/robot.urdf");
    let mut model = load_urdf(&path).unwrap();
    model.links[0].inertial = Some(inertial(
        3.0,
        origin([0.02, -0.01, 0.05], [0.1, 0.2, 0.3]),
        [0.05, 0.001, -0.002, 0.04, 0.003, 0.03],
    ));
    model
}

#[test]
fn sizes_follow_the_free_flyer_convention() {
    let r = floating(&spatial_tree());
    assert_eq!((r.joint_dof(), r.nq(), r.nv()), (6, 13, 12));
    assert_eq!(r.body_count(), 7);
    // The base is the root with the links fixed to it: the pedestal (4 kg) and the camera (0.3 kg).
    assert!((r.base_params().mass - 4.3).abs() < 1e-12);
    assert_eq!(r.params().len(), 70);
    assert_eq!(r.params().as_slice()[..10], r.base_params().to_array());
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_tau_is_m_a_plus_c_plus_g() {
    let mut rng = Lcg(7);
    for model in [spatial_tree(), gripper()] {
        let extras: Vec<JointExtras> = (0..model.dofs.len())
            .map(|i| JointExtras {
                armature: 0.01 * i as f64,
                viscous: 0.2,
                coulomb: 0.1 * i as f64,
            })
            .collect();
        let robot = floating(&model).with_extras(&extras).unwrap();
        for _ in 0..6 {
            let (q, v, a) = state(&robot, &mut rng);
            let m = robot.mass_matrix(&q);
            assert_close_m("M symmetric", &m, &m.transpose(), 1e-13);
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 1e-6, "M not positive definite: {eig}");
            let c = robot.coriolis_and_friction(&q, &v);
            let g = robot.gravity_torque(&q);
            let expected = &m * DVector::from_column_slice(&a) + c + g;
            let tau = robot.inverse_dynamics(&q, &v, &a);
            assert_close(
                "τ = M·a + c + g",
                tau.as_slice(),
                expected.as_slice(),
                1e-11,
            );
        }
    }
}

#[test]
fn regressor_times_params_is_tau_base_rows_included() {
    let mut rng = Lcg(11);
    for model in [spatial_tree(), gripper()] {
        let nominal = floating(&model);
        // Parameters away from the URDF's, so a column in the wrong place shows.
        let params: Vec<f64> = nominal
            .params()
            .iter()
            .map(|x| x * (1.0 + rng.range(-0.3, 0.3)) + rng.range(-0.01, 0.01))
            .collect();
        let robot = nominal.with_params(&params).unwrap();
        for _ in 0..6 {
            let (q, v, a) = state(&robot, &mut rng);
            let y = robot.regressor(&q, &v, &a);
            assert_eq!(y.shape(), (robot.nv(), 10 * robot.body_count()));
            let tau = robot.inverse_dynamics(&q, &v, &a);
            let ylambda = &y * DVector::from_vec(params.clone());
            assert_close("Y·λ = τ", ylambda.as_slice(), tau.as_slice(), 1e-11);
            // The base's own columns act on the base rows only.
            assert!(
                y.view((6, 0), (robot.joint_dof(), 10))
                    .iter()
                    .all(|&x| x == 0.0)
            );
        }
    }
}

#[test]
fn a_robot_falling_freely_at_rest_needs_no_force() {
    // v = 0 and every point accelerating with g: in the base frame v̇_base = (Rᵀg, 0), joints at
    // rest. Nothing has to push anywhere, so every entry of τ vanishes.
    let mut rng = Lcg(3);
    for model in [spatial_tree(), gripper()] {
        let robot = floating(&model);
        for _ in 0..4 {
            let (q, _, _) = state(&robot, &mut rng);
            let r = robot.base_pose(&q).rotation;
            let down = r.inverse() * Vector3::from(GRAVITY);
            let mut a = vec![0.0; robot.nv()];
            a[..3].copy_from_slice(down.as_slice());
            let tau = robot.inverse_dynamics(&q, &vec![0.0; robot.nv()], &a);
            assert!(tau.amax() < 1e-12, "τ in free fall: {tau}");
        }
    }
}

/// One rigid body with COM offset c and mass m: a floating model with no joints.
fn single_body(m: f64, c: [f64; 3]) -> Model {
    Builder::new("body", "base")
        .joint(
            "weld",
            JointKind::Fixed,
            ("base", "block"),
            origin([0.1, 0.0, 0.0], [0.0, 0.0, 0.0]),
            [1.0, 0.0, 0.0],
            Some(inertial(
                m,
                origin(c, [0.2, -0.1, 0.4]),
                [0.3, 0.01, 0.02, 0.25, -0.01, 0.2],
            )),
        )
        .build()
}

#[test]
fn gravity_on_a_single_free_body_is_its_weight_in_the_base_frame() {
    // g_base = [−m·Rᵀg; −h × Rᵀg] with h the first moment about the base origin.
    let (m, c) = (2.5, [0.2, -0.3, 0.4]);
    let robot = floating(&single_body(m, c));
    assert_eq!((robot.nq(), robot.nv()), (7, 6));
    let mut rng = Lcg(5);
    for _ in 0..4 {
        let r = rng.rotation();
        let q = configuration(Vector3::new(0.3, 0.1, -0.2), &r, &[]);
        let down = r.inverse() * Vector3::from(GRAVITY);
        let h = Vector3::new(0.1 + c[0], c[1], c[2]) * m;
        let force = -down * m;
        let moment = -h.cross(&down);
        let expected = [force.x, force.y, force.z, moment.x, moment.y, moment.z];
        let g = robot.gravity_torque(&q);
        assert_close("g of a free body", g.as_slice(), &expected, 1e-13);
        // Its mass matrix is its spatial inertia, linear block m·1.
        let mm = robot.mass_matrix(&q);
        assert_close_m(
            "linear block",
            &mm.view((0, 0), (3, 3)).into_owned(),
            &(DMatrix::identity(3, 3) * m),
            1e-14,
        );
    }
}

#[test]
fn joint_rows_at_a_base_at_rest_are_the_fixed_base_dynamics_under_rotated_gravity() {
    let mut rng = Lcg(13);
    for model in [spatial_tree(), gripper()] {
        let robot = floating(&model);
        let n = robot.joint_dof();
        for _ in 0..4 {
            let (q, mut v, mut a) = state(&robot, &mut rng);
            v[..6].fill(0.0);
            a[..6].fill(0.0);
            let r = robot.base_pose(&q).rotation;
            let local = r.inverse() * Vector3::from(GRAVITY);
            let fixed = Robot::new(&model, local.into()).unwrap();
            let tau = robot.inverse_dynamics(&q, &v, &a);
            let expected = fixed.inverse_dynamics(&q[7..], &v[6..], &a[6..]);
            assert_close(
                "joint rows",
                &tau.as_slice()[6..],
                expected.as_slice(),
                1e-12,
            );
            let m = robot.mass_matrix(&q);
            assert_close_m(
                "joint block",
                &m.view((6, 6), (n, n)).into_owned(),
                &fixed.mass_matrix(&q[7..]),
                1e-13,
            );
        }
    }
}

/// A path through state (q, v, a) at t = 0: base position p0 + ṗt + p̈t²/2, orientation
/// R0·exp(ωt + αt²/2), joints q + q̇t + q̈t²/2. Returns q(t) and the (v, a) it has at t = 0.
struct Path3 {
    p0: Vector3<f64>,
    dp: Vector3<f64>,
    ddp: Vector3<f64>,
    r0: UnitQuaternion<f64>,
    omega: Vector3<f64>,
    alpha: Vector3<f64>,
    joints: Vec<f64>,
    rates: Vec<f64>,
    accelerations: Vec<f64>,
}

impl Path3 {
    fn random(rng: &mut Lcg, n: usize) -> Path3 {
        let v3 = |rng: &mut Lcg, s: f64| {
            Vector3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s))
        };
        Path3 {
            p0: v3(rng, 1.0),
            dp: v3(rng, 1.0),
            ddp: v3(rng, 2.0),
            r0: rng.rotation(),
            omega: v3(rng, 1.5),
            alpha: v3(rng, 2.0),
            joints: rng.vec(n, 2.0),
            rates: rng.vec(n, 1.5),
            accelerations: rng.vec(n, 2.0),
        }
    }

    fn q(&self, t: f64) -> Vec<f64> {
        let p = self.p0 + self.dp * t + self.ddp * (t * t / 2.0);
        let r =
            self.r0 * UnitQuaternion::from_scaled_axis(self.omega * t + self.alpha * (t * t / 2.0));
        let joints: Vec<f64> = (0..self.joints.len())
            .map(|i| self.joints[i] + self.rates[i] * t + self.accelerations[i] * t * t / 2.0)
            .collect();
        configuration(p, &r, &joints)
    }

    /// v and v̇ at t = 0: the body-frame linear velocity Rᵀṗ has derivative Rᵀp̈ − ω × Rᵀṗ.
    fn velocity_acceleration(&self) -> (Vec<f64>, Vec<f64>) {
        let linear = self.r0.inverse() * self.dp;
        let linear_rate = self.r0.inverse() * self.ddp - self.omega.cross(&linear);
        let mut v = [linear.as_slice(), self.omega.as_slice()].concat();
        let mut a = [linear_rate.as_slice(), self.alpha.as_slice()].concat();
        v.extend_from_slice(&self.rates);
        a.extend_from_slice(&self.accelerations);
        (v, a)
    }
}

/// The robot's centre of mass times its mass, in the world, from the links' inertials.
fn first_moment(model: &Model, robot: &FloatingRobot, q: &[f64]) -> (Vector3<f64>, f64) {
    let poses = robot.link_poses(q);
    let mut sum = Vector3::zeros();
    let mut mass = 0.0;
    for (link, pose) in model.links.iter().zip(&poses) {
        if let Some(i) = &link.inertial {
            let c = pose * nalgebra::Point3::from(i.origin.xyz);
            sum += c.coords * i.mass;
            mass += i.mass;
        }
    }
    (sum, mass)
}

#[test]
fn base_force_is_the_rate_of_linear_momentum_minus_weight() {
    // Σ external forces = M·ẍ_com: the world applies R·f_base and gravity M·g, so
    // R·f_base = M·(ẍ_com − g), ẍ_com by central differences along the path.
    let mut rng = Lcg(17);
    for model in [spatial_tree(), gripper()] {
        let robot = floating(&model);
        for _ in 0..4 {
            let path = Path3::random(&mut rng, robot.joint_dof());
            let (v, a) = path.velocity_acceleration();
            let h = 1e-4;
            let x = |t: f64| first_moment(&model, &robot, &path.q(t)).0;
            let mass = first_moment(&model, &robot, &path.q(0.0)).1;
            let acc = (x(h) - 2.0 * x(0.0) + x(-h)) / (h * h);
            let expected = acc - Vector3::from(GRAVITY) * mass;
            let tau = robot.inverse_dynamics(&path.q(0.0), &v, &a);
            let force = path.r0 * Vector3::new(tau[0], tau[1], tau[2]);
            assert_close("R·f_base", force.as_slice(), expected.as_slice(), 1e-5);
        }
    }
}

#[test]
fn jacobian_maps_v_to_the_world_motion_of_each_frame() {
    let mut rng = Lcg(19);
    for model in [spatial_tree(), gripper()] {
        let robot = floating(&model);
        for _ in 0..3 {
            let path = Path3::random(&mut rng, robot.joint_dof());
            let (v, _) = path.velocity_acceleration();
            let h = 1e-6;
            for link in robot.link_names().to_vec() {
                let pose =
                    |t: f64| -> Isometry3<f64> { robot.frame_pose(&path.q(t), &link).unwrap() };
                let (p1, p0) = (pose(h), pose(-h));
                let linear = (p1.translation.vector - p0.translation.vector) / (2.0 * h);
                // ω_world from the rotation between the two poses.
                let angular = (p1.rotation * p0.rotation.inverse()).scaled_axis() / (2.0 * h);
                let jv = robot.frame_jacobian(&path.q(0.0), &link).unwrap()
                    * DVector::from_column_slice(&v);
                let expected = [linear.as_slice(), angular.as_slice()].concat();
                assert_close(&format!("J·v of {link}"), jv.as_slice(), &expected, 1e-7);
            }
        }
    }
}

#[test]
fn frames_fixed_to_the_base_move_with_the_base_pose() {
    let robot = floating(&spatial_tree());
    let r = UnitQuaternion::from_euler_angles(0.3, -0.4, 1.1);
    let q = configuration(Vector3::new(1.0, 2.0, 3.0), &r, &[0.1; 6]);
    let base = Isometry3::from_parts(Translation3::new(1.0, 2.0, 3.0), r);
    let fixed = Robot::new(&spatial_tree(), GRAVITY).unwrap();
    let camera = base * fixed.frame_pose(&q[7..], "camera").unwrap();
    let got = robot.frame_pose(&q, "camera").unwrap();
    assert!((got.to_homogeneous() - camera.to_homogeneous()).amax() < 1e-14);
}

#[test]
fn bad_input_is_refused() {
    let robot = floating(&spatial_tree());
    let mut q = configuration(Vector3::zeros(), &UnitQuaternion::identity(), &[0.0; 6]);
    robot.check_quaternion(&q).unwrap();
    q[6] = 1.001;
    let e = robot.check_quaternion(&q).unwrap_err().to_string();
    assert!(e.contains("norm 1.001") && e.contains("q[3..7]"), "{e}");
    let e = robot.with_params(&[1.0; 60]).unwrap_err().to_string();
    assert!(e.contains("expected 70 parameters"), "{e}");
    // No mass at all: the base block of D would vanish.
    let mut massless = single_body(1.0, [0.0; 3]);
    for l in &mut massless.links {
        l.inertial = None;
    }
    let e = FloatingRobot::new(&massless, GRAVITY)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("a floating base needs mass") && e.contains("link `base`"),
        "{e}"
    );
    // The gripper's root carries nothing: its shoulder turning against the base moves nothing.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gripper/robot.urdf");
    assert!(FloatingRobot::new(&load_urdf(&path).unwrap(), GRAVITY).is_err());
    // A point mass has no rotational inertia about its centre.
    let mut point = single_body(1.0, [0.0; 3]);
    let i = point.links[1].inertial.as_mut().unwrap();
    (i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(FloatingRobot::new(&point, GRAVITY).is_err());
    // The merged base body must be physical: a rod-like inertia is not. (Each link fixed to the
    // root is not checked on its own: tiago_no_hand's antennas and anymal's dummy `base` have
    // placeholder inertias, and both float; see the Pinocchio fixtures.)
    let mut bad = single_body(1.0, [0.0; 3]);
    let i = bad.links[1].inertial.as_mut().unwrap();
    (i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz) = (1.0, 0.0, 0.0, 0.1, 0.0, 0.1);
    let e = FloatingRobot::new(&bad, GRAVITY).unwrap_err().to_string();
    assert!(
        e.contains("link `base`") && e.contains("triangle inequality"),
        "{e}"
    );
}
