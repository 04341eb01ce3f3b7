//! A floating base: the root link and every link fixed to it form one free rigid body, the base,
//! joined to the world by a 6-DoF free-flyer joint (Pinocchio's `JointModelFreeFlyer`).
//!
//! Conventions (Pinocchio's, so vectors compare entry by entry):
//! - q has nq = 7 + n entries: the base origin's position in the world (x, y, z), the base
//!   orientation as a unit quaternion (qx, qy, qz, qw), then the n joint positions;
//! - v and v̇ (`a`) have nv = 6 + n entries: the base's spatial velocity in the base frame, linear
//!   (the velocity of the base origin, in base coordinates) then angular, then the joint rates.
//!   The base part of v is not the derivative of the base part of q; v̇'s base part is the time
//!   derivative of v's (the spatial acceleration of the base in its own frame);
//! - τ has nv entries: the wrench the world would have to apply to the base, force then moment
//!   about the base origin, in the base frame, then the joint torques. With nothing acting on the
//!   base, physical motions have τ_base = 0;
//! - gravity is a world vector; the base feels it rotated into its frame, Rᵀg;
//! - parameters: 10 per body as in [`super::Robot`], the base first (the links fixed to the
//!   root, merged, about the root frame's origin), then the moving bodies in body order.
//!
//! The quaternion is normalized before use, so the results are those at the orientation it
//! points to; callers that read user input check its norm first
//! ([`FloatingRobot::check_quaternion`]). The joint part (mimic coupling, extras) is that of
//! [`super::Robot`]: the recursions of `rnea`, `crba` and `regressor` run with the root frame
//! moving as the base does.

use super::crba::crba_with_root;
use super::kinematics;
use super::regressor::regressor_from;
use super::rnea::{RootMotion, body_force, rnea_from};
use super::spatial::{Force, Motion, inertia_matrix};
use super::{NumericError, Robot, check_finite};
use crate::model::geometry::skew;
use crate::model::validate::check_floating_base;
use crate::model::{Model, StandardParams};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3,
};

/// Largest accepted |‖(qx, qy, qz, qw)‖ − 1| of a base quaternion read from user input.
pub const QUATERNION_TOLERANCE: f64 = 1e-10;

/// A robot on a floating base, ready for numeric evaluation.
#[derive(Clone, Debug)]
pub struct FloatingRobot {
    /// The joints and their bodies, as on a fixed base (the root frame is the base frame).
    joints: Robot,
    /// The base body's standard parameters in the base frame.
    base: StandardParams,
}

/// A [`Force`] as Pinocchio orders a wrench: force, then moment.
fn wrench(f: &Force) -> [f64; 6] {
    [
        f.linear.x,
        f.linear.y,
        f.linear.z,
        f.angular.x,
        f.angular.y,
        f.angular.z,
    ]
}

/// A base velocity or acceleration, linear first, as a [`Motion`].
fn base_motion(x: &[f64]) -> Motion {
    Motion::new(
        Vector3::new(x[3], x[4], x[5]),
        Vector3::new(x[0], x[1], x[2]),
    )
}

impl FloatingRobot {
    /// The floating robot of `model` (its root link is the base) under world gravity `gravity`,
    /// with the URDF's body parameters and zero joint extras. Refuses a model whose base is not
    /// physical ([`check_floating_base`]).
    pub fn new(model: &Model, gravity: [f64; 3]) -> Result<FloatingRobot, NumericError> {
        check_floating_base(model).map_err(|e| NumericError::InvalidModel(e.to_string()))?;
        Ok(FloatingRobot {
            joints: Robot::new(model, gravity)?,
            base: model.root_params(),
        })
    }

    /// The same robot with body parameters `params` (length 10·[`FloatingRobot::body_count`]:
    /// the base, then the moving bodies).
    pub fn with_params(&self, params: &[f64]) -> Result<FloatingRobot, NumericError> {
        if params.len() != 10 * self.body_count() {
            return Err(NumericError::InvalidValue(format!(
                "expected {} parameters (10 per body, the base and {} moving bodies), got {}",
                10 * self.body_count(),
                self.joints.body_count(),
                params.len()
            )));
        }
        check_finite("params", params)?;
        let mut base = [0.0; 10];
        base.copy_from_slice(&params[..10]);
        Ok(FloatingRobot {
            joints: self.joints.with_params(&params[10..])?,
            base: StandardParams::from_array(base),
        })
    }

    /// The same robot with joint extras `extras` (length n; the base has none).
    pub fn with_extras(&self, extras: &[super::JointExtras]) -> Result<Self, NumericError> {
        Ok(FloatingRobot {
            joints: self.joints.with_extras(extras)?,
            base: self.base,
        })
    }

    /// The same robot under another world gravity.
    pub fn with_gravity(&self, gravity: [f64; 3]) -> Result<FloatingRobot, NumericError> {
        Ok(FloatingRobot {
            joints: self.joints.with_gravity(gravity)?,
            base: self.base,
        })
    }

    /// Number of joint degrees of freedom n (the base's six not counted).
    pub fn joint_dof(&self) -> usize {
        self.joints.dof()
    }

    /// Length of q: 7 + n.
    pub fn nq(&self) -> usize {
        7 + self.joint_dof()
    }

    /// Length of v, v̇ and τ: 6 + n.
    pub fn nv(&self) -> usize {
        6 + self.joint_dof()
    }

    /// Number of bodies with parameters: the base and every moving body.
    pub fn body_count(&self) -> usize {
        1 + self.joints.body_count()
    }

    /// The joints' names in joint order (length n).
    pub fn joint_names(&self) -> &[String] {
        self.joints.joint_names()
    }

    /// Every link name, in the model's link order.
    pub fn link_names(&self) -> &[String] {
        self.joints.link_names()
    }

    /// World gravity (m/s²).
    pub fn gravity(&self) -> [f64; 3] {
        self.joints.gravity()
    }

    /// The joints and their bodies (body parameters without the base, extras, coupling).
    pub fn joints(&self) -> &Robot {
        &self.joints
    }

    /// The base body's standard parameters.
    pub fn base_params(&self) -> &StandardParams {
        &self.base
    }

    /// Body parameters as one vector of length 10·[`FloatingRobot::body_count`], the base first.
    pub fn params(&self) -> DVector<f64> {
        let mut all = self.base.to_array().to_vec();
        all.extend(self.joints.params().iter());
        DVector::from_vec(all)
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Result<usize, NumericError> {
        self.joints.link_index(name)
    }

    /// An error unless the base quaternion q[3..7] has unit norm within
    /// [`QUATERNION_TOLERANCE`].
    pub fn check_quaternion(&self, q: &[f64]) -> Result<(), NumericError> {
        self.check_q(q);
        let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
            return Err(NumericError::InvalidValue(format!(
                "the base quaternion q[3..7] = {:?} has norm {norm}, not 1 (within \
                 {QUATERNION_TOLERANCE:e}); divide it by its norm",
                &q[3..7]
            )));
        }
        Ok(())
    }

    /// The base frame's pose in the world at configuration q (quaternion normalized).
    pub fn base_pose(&self, q: &[f64]) -> Isometry3<f64> {
        self.check_q(q);
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
        Isometry3::from_parts(Translation3::new(q[0], q[1], q[2]), rotation)
    }

    fn check_q(&self, q: &[f64]) {
        assert_eq!(
            q.len(),
            self.nq(),
            "q has length {}, nq is {}",
            q.len(),
            self.nq()
        );
    }

    fn check_v(&self, what: &str, x: &[f64]) {
        assert_eq!(
            x.len(),
            self.nv(),
            "{what} has length {}, nv is {}",
            x.len(),
            self.nv()
        );
    }

    /// The root motion the joint recursions start from: the base's velocity and acceleration in
    /// its frame, gravity (−Rᵀg) included in the acceleration when `gravity`.
    fn root_motion(&self, q: &[f64], v: &[f64], a: &[f64], gravity: bool) -> RootMotion {
        let r = self.base_pose(q).rotation;
        let mut acceleration = base_motion(&a[..6]);
        if gravity {
            acceleration.linear -= r.inverse() * Vector3::from(self.gravity());
        }
        RootMotion {
            velocity: base_motion(&v[..6]),
            acceleration,
        }
    }

    /// τ = [base wrench; joint torques] of the rigid bodies plus the joint extras, gravity
    /// included when `gravity`.
    fn rnea(&self, q: &[f64], v: &[f64], a: &[f64], gravity: bool) -> DVector<f64> {
        let j = &self.joints;
        let (qj, vj, aj) = (&q[7..], &v[6..], &a[6..]);
        let root = self.root_motion(q, v, a, gravity);
        let (qb, vb, ab) = (j.body_positions(qj), j.body_rates(vj), j.body_rates(aj));
        let (tau_bodies, on_root) = rnea_from(j.tree(), j.body_params(), &qb, &vb, &ab, &root);
        let base = body_force(&self.base, &root.velocity, &root.acceleration) + on_root;
        let mut out = DVector::zeros(self.nv());
        out.rows_mut(0, 6).copy_from_slice(&wrench(&base));
        out.rows_mut(6, self.joint_dof())
            .copy_from(&j.project(&tau_bodies));
        for (i, e) in j.extras().iter().enumerate() {
            out[6 + i] += e.armature * aj[i] + e.friction(vj[i]);
        }
        out
    }

    /// τ(q, v, v̇) = M(q)·v̇ + c(q, v) + g(q), length nv: RNEA with the base moving, joint
    /// extras added.
    pub fn inverse_dynamics(&self, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64> {
        self.check_q(q);
        self.check_v("v", v);
        self.check_v("a", a);
        self.rnea(q, v, a, true)
    }

    /// g(q), length nv: τ at v = v̇ = 0 (the base rows hold the robot's weight, in the base
    /// frame).
    pub fn gravity_torque(&self, q: &[f64]) -> DVector<f64> {
        self.check_q(q);
        let zero = vec![0.0; self.nv()];
        self.rnea(q, &zero, &zero, true)
    }

    /// c(q, v), length nv: Coriolis and centrifugal terms without gravity plus joint friction,
    /// so that τ = M·v̇ + c + g.
    pub fn coriolis_and_friction(&self, q: &[f64], v: &[f64]) -> DVector<f64> {
        self.check_q(q);
        self.check_v("v", v);
        let zero = vec![0.0; self.nv()];
        self.rnea(q, v, &zero, false)
    }

    /// The nv×nv mass matrix M(q) by CRBA: the base block is the whole robot's spatial inertia
    /// in the base frame (linear rows and columns first), armature on the joints' diagonal.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.check_q(q);
        let j = &self.joints;
        let n = self.joint_dof();
        let g = j.coupling_matrix();
        let crba = crba_with_root(j.tree(), j.body_params(), &j.body_positions(&q[7..]));
        let mut m = DMatrix::zeros(6 + n, 6 + n);
        // inertia_matrix is angular first; swap the halves to Pinocchio's linear-first order.
        let total = inertia_matrix(&self.base.add(&crba.composite_on_root));
        let swap = |k: usize| (k + 3) % 6;
        for r in 0..6 {
            for c in 0..6 {
                m[(r, c)] = total[(swap(r), swap(c))];
            }
        }
        let mut coupling = DMatrix::zeros(6, j.body_count());
        for (b, f) in crba.root_forces.iter().enumerate() {
            coupling.column_mut(b).copy_from_slice(&wrench(f));
        }
        let coupling = coupling * &g;
        m.view_mut((0, 6), (6, n)).copy_from(&coupling);
        m.view_mut((6, 0), (n, 6)).copy_from(&coupling.transpose());
        let joints = g.transpose() * crba.mass_matrix * &g;
        m.view_mut((6, 6), (n, n)).copy_from(&joints);
        for (i, e) in j.extras().iter().enumerate() {
            m[(6 + i, 6 + i)] += e.armature;
        }
        m
    }

    /// Y(q, v, v̇), nv × 10·[`FloatingRobot::body_count`], with τ_rigid = Y·params
    /// ([`FloatingRobot::params`] order, the base first). The six base rows are the base-wrench
    /// equations; the base's own columns appear only in them.
    pub fn regressor(&self, q: &[f64], v: &[f64], a: &[f64]) -> DMatrix<f64> {
        self.check_q(q);
        self.check_v("v", v);
        self.check_v("a", a);
        let j = &self.joints;
        let n = self.joint_dof();
        let nb = j.body_count();
        let root = self.root_motion(q, v, a, true);
        let (qb, vb, ab) = (
            j.body_positions(&q[7..]),
            j.body_rates(&v[6..]),
            j.body_rates(&a[6..]),
        );
        let (y_joints, y_root) = regressor_from(j.tree(), &qb, &vb, &ab, &root);
        let mut y = DMatrix::zeros(6 + n, 10 * (1 + nb));
        for k in 0..10 {
            let mut unit = [0.0; 10];
            unit[k] = 1.0;
            let f = body_force(
                &StandardParams::from_array(unit),
                &root.velocity,
                &root.acceleration,
            );
            y.view_mut((0, k), (6, 1)).copy_from_slice(&wrench(&f));
        }
        y.view_mut((0, 10), (6, 10 * nb)).copy_from(&y_root);
        let projected = j.coupling_matrix().transpose() * y_joints;
        y.view_mut((6, 10), (n, 10 * nb)).copy_from(&projected);
        y
    }

    /// World poses of every link frame (in [`FloatingRobot::link_names`] order).
    pub fn link_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let base = self.base_pose(q);
        self.joints
            .link_poses(&q[7..])
            .into_iter()
            .map(|pose| base * pose)
            .collect()
    }

    /// World pose of link `link`'s frame.
    pub fn frame_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, NumericError> {
        let base = self.base_pose(q);
        Ok(base * self.joints.frame_pose(&q[7..], link)?)
    }

    /// The 6×nv Jacobian of link `link`'s frame: rows 0..3 give the world velocity of the frame
    /// origin, rows 3..6 the world angular velocity (world-aligned, at the frame origin), from
    /// v = [base linear; base angular (both in the base frame); joint rates].
    pub fn frame_jacobian(&self, q: &[f64], link: &str) -> Result<DMatrix<f64>, NumericError> {
        let base = self.base_pose(q);
        let r: Matrix3<f64> = base.rotation.to_rotation_matrix().into_inner();
        let l = self.link_index(link)?;
        let j = &self.joints;
        let qb = j.body_positions(&q[7..]);
        let bodies = kinematics::body_poses(j.tree(), &qb);
        // The frame origin relative to the base origin, in the base frame.
        let offset = kinematics::link_pose(j.tree(), &bodies, l)
            .translation
            .vector;
        let n = self.joint_dof();
        let mut jac = DMatrix::zeros(6, 6 + n);
        jac.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        // ω_world × (p − p_base) with ω_world = R·ω and p − p_base = R·offset.
        jac.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-skew(&(r * offset)) * r));
        jac.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        let in_base = self.joints.frame_jacobian(&q[7..], link)?;
        for c in 0..n {
            let linear = r * Vector3::new(in_base[(0, c)], in_base[(1, c)], in_base[(2, c)]);
            let angular = r * Vector3::new(in_base[(3, c)], in_base[(4, c)], in_base[(5, c)]);
            jac.fixed_view_mut::<3, 1>(0, 6 + c).copy_from(&linear);
            jac.fixed_view_mut::<3, 1>(3, 6 + c).copy_from(&angular);
        }
        Ok(jac)
    }
}
