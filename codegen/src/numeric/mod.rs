//! Independent f64 rigid-body dynamics of a [`Model`]: the oracle the generated code is tested
//! against. Written to be obviously right, not fast.
//!
//! - [`Robot`]: the model with gravity, body parameters and joint extras; every quantity below.
//! - [`spatial`]: 6-D motion and force vectors, cross products, change of frame, body inertia.
//! - [`tree`]: the moving bodies as the algorithms walk them (fixed children merged).
//! - [`kinematics`]: world poses, geometric Jacobians, classical accelerations of link frames.
//! - [`rnea`]: inverse dynamics by recursive Newton–Euler.
//! - [`crba`]: the mass matrix by composite rigid bodies (independent of RNEA).
//! - [`regressor`]: the standard-parameter regressor Y, τ = Y·params.
//! - [`floating`]: [`FloatingRobot`], the same on a free-flyer base (Pinocchio's convention).
//!
//! Frames and orders: the world frame is the root link's frame. Joint vectors (q, q̇, q̈, τ) have
//! length n = [`Robot::dof`] in the model's joint order (`Model::dofs`). Body b is the child link
//! of moving joint b (`Model::bodies`, mimic joints included) with its fixed children merged; its
//! ten standard parameters are [m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] about its
//! frame origin, in its frame. The modules below work on one joint value per body; [`Robot`]
//! maps the degrees of freedom onto the bodies through the mimic coupling
//! q_b = a_b·q[dof_b] + c_b (so q̇_b = G·q̇ with constant G) and projects back: τ = Gᵀτ_bodies,
//! M = Gᵀ·M_bodies·G, Y = Gᵀ·Y_bodies, J = J_bodies·G. Without mimic joints G is the identity.
//! Revolute and continuous joints rotate their child by q about the axis, prismatic joints
//! translate it by q along the axis: child frame = parent frame · origin · motion(q).
//!
//! Sizes of q, q̇, q̈ and parameter vectors are the caller's contract: a wrong length panics, as
//! in nalgebra. Check user input first (the `dynreg eval` command does).

pub mod crba;
pub mod floating;
pub mod kinematics;
pub mod regressor;
pub mod rnea;
pub mod spatial;
pub mod tree;

use crate::model::{Coupling, Model, StandardParams};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};
use tree::Tree;

pub use floating::FloatingRobot;

/// Why a robot could not be built or a frame not found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NumericError {
    /// The model breaks an invariant the algorithms need.
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// No link has this name.
    #[error("unknown frame `{name}` (links: {known})")]
    UnknownFrame {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A parameter, gravity or extras value of the wrong size or not finite.
    #[error("{0}")]
    InvalidValue(String),
}

/// Per-joint terms beyond the rigid bodies, all zero by default. Joint i then adds
/// armature·q̈ᵢ + viscous·q̇ᵢ + coulomb·sign(q̇ᵢ) to τᵢ (sign(0) = 0).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointExtras {
    /// Reflected rotor inertia: added to Mᵢᵢ.
    pub armature: f64,
    /// Viscous friction coefficient.
    pub viscous: f64,
    /// Coulomb friction magnitude.
    pub coulomb: f64,
}

impl JointExtras {
    /// The URDF's `<dynamics damping friction>` of each moving joint (armature zero), in joint
    /// order.
    pub fn from_model(model: &Model) -> Vec<JointExtras> {
        model
            .dofs
            .iter()
            .map(|&j| JointExtras {
                armature: 0.0,
                viscous: model.joints[j].damping,
                coulomb: model.joints[j].friction,
            })
            .collect()
    }

    /// The friction torque at joint rate `v`.
    pub fn friction(&self, v: f64) -> f64 {
        let sign = if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.viscous * v + self.coulomb * sign
    }
}

/// A model ready for numeric evaluation: the tree, gravity, the body parameters (nominal from
/// the URDF unless replaced) and joint extras (zero unless replaced).
#[derive(Clone, Debug)]
pub struct Robot {
    tree: Tree,
    joint_names: Vec<String>,
    link_names: Vec<String>,
    gravity: Vector3<f64>,
    params: Vec<StandardParams>,
    extras: Vec<JointExtras>,
    /// Each body's joint position in terms of the degrees of freedom.
    coupling: Vec<Coupling>,
}

fn check_finite(what: &str, values: &[f64]) -> Result<(), NumericError> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(NumericError::InvalidValue(format!(
            "{what}[{i}] is {}, not a finite number",
            values[i]
        ))),
        None => Ok(()),
    }
}

impl Robot {
    /// The robot of `model` with world gravity `gravity` (m/s², world frame; (0, 0, −9.81) for
    /// the usual z-up base), the URDF's body parameters and zero joint extras.
    pub fn new(model: &Model, gravity: [f64; 3]) -> Result<Robot, NumericError> {
        check_finite("gravity", &gravity)?;
        let tree = Tree::new(model)?;
        let n = model.dofs.len();
        if let Some((k, &j)) = model
            .dofs
            .iter()
            .enumerate()
            .find(|&(k, &j)| model.joints.get(j).and_then(|jt| jt.dof) != Some(k))
        {
            return Err(NumericError::InvalidModel(format!(
                "degree of freedom {k} names joint index {j}, whose dof index differs"
            )));
        }
        if model.coupling.len() != tree.body_count() || model.coupling.iter().any(|c| c.dof >= n) {
            return Err(NumericError::InvalidModel(
                "the mimic coupling does not match the bodies".to_string(),
            ));
        }
        Ok(Robot {
            tree,
            joint_names: model
                .dofs
                .iter()
                .map(|&j| model.joints[j].name.clone())
                .collect(),
            link_names: model.links.iter().map(|l| l.name.clone()).collect(),
            gravity: Vector3::from(gravity),
            params: model.body_params(),
            extras: vec![JointExtras::default(); n],
            coupling: model.coupling.clone(),
        })
    }

    /// The same robot with body parameters `params` (length 10·[`Robot::body_count`], body by
    /// body in body order).
    pub fn with_params(&self, params: &[f64]) -> Result<Robot, NumericError> {
        let n = self.body_count();
        if params.len() != 10 * n {
            return Err(NumericError::InvalidValue(format!(
                "expected {} parameters (10 per body, {n} bodies), got {}",
                10 * n,
                params.len()
            )));
        }
        check_finite("params", params)?;
        let mut out = self.clone();
        out.params = params
            .chunks_exact(10)
            .map(|c| {
                let mut a = [0.0; 10];
                a.copy_from_slice(c);
                StandardParams::from_array(a)
            })
            .collect();
        Ok(out)
    }

    /// The same robot with joint extras `extras` (length n, joint order).
    pub fn with_extras(&self, extras: &[JointExtras]) -> Result<Robot, NumericError> {
        if extras.len() != self.dof() {
            return Err(NumericError::InvalidValue(format!(
                "expected extras for {} joints, got {}",
                self.dof(),
                extras.len()
            )));
        }
        for (i, e) in extras.iter().enumerate() {
            check_finite(
                &format!("extras of joint {}", self.joint_names[i]),
                &[e.armature, e.viscous, e.coulomb],
            )?;
        }
        let mut out = self.clone();
        out.extras = extras.to_vec();
        Ok(out)
    }

    /// The same robot under another world gravity.
    pub fn with_gravity(&self, gravity: [f64; 3]) -> Result<Robot, NumericError> {
        check_finite("gravity", &gravity)?;
        let mut out = self.clone();
        out.gravity = Vector3::from(gravity);
        Ok(out)
    }

    /// Number of degrees of freedom n (moving joints that are no mimic).
    pub fn dof(&self) -> usize {
        self.extras.len()
    }

    /// Number of moving bodies (n plus the mimic joints).
    pub fn body_count(&self) -> usize {
        self.tree.body_count()
    }

    /// Each body's joint position in terms of the degrees of freedom.
    pub fn coupling(&self) -> &[Coupling] {
        &self.coupling
    }

    /// The bodies' joint positions q_b = a_b·q[dof_b] + c_b.
    pub fn body_positions(&self, q: &[f64]) -> Vec<f64> {
        self.coupling
            .iter()
            .map(|c| c.multiplier * q[c.dof] + c.offset)
            .collect()
    }

    /// The bodies' joint rates (or accelerations) G·v: a_b·v[dof_b].
    pub fn body_rates(&self, v: &[f64]) -> Vec<f64> {
        self.coupling
            .iter()
            .map(|c| c.multiplier * v[c.dof])
            .collect()
    }

    /// Gᵀ·x for one value per body: what the degrees of freedom feel of the bodies' joint
    /// torques.
    fn project(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut out = DVector::zeros(self.dof());
        for (b, c) in self.coupling.iter().enumerate() {
            out[c.dof] += c.multiplier * x[b];
        }
        out
    }

    /// G as a matrix: body rows, degree-of-freedom columns.
    fn coupling_matrix(&self) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.body_count(), self.dof());
        for (b, c) in self.coupling.iter().enumerate() {
            g[(b, c.dof)] = c.multiplier;
        }
        g
    }

    /// Moving joint names in joint order (length n).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Every link name, fixed ones included, in the model's link order: the frames that
    /// [`Robot::frame_pose`] and friends accept.
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// World gravity (m/s²).
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity.into()
    }

    /// The tree the algorithms walk.
    pub fn tree(&self) -> &Tree {
        &self.tree
    }

    /// Body parameters in joint order.
    pub fn body_params(&self) -> &[StandardParams] {
        &self.params
    }

    /// Body parameters as one vector of length 10·[`Robot::body_count`], body by body.
    pub fn params(&self) -> DVector<f64> {
        DVector::from_iterator(
            10 * self.body_count(),
            self.params.iter().flat_map(|p| p.to_array()),
        )
    }

    /// Joint extras in joint order.
    pub fn extras(&self) -> &[JointExtras] {
        &self.extras
    }

    fn check_len(&self, what: &str, x: &[f64]) {
        assert_eq!(
            x.len(),
            self.dof(),
            "{what} has length {}, the robot has {} joints",
            x.len(),
            self.dof()
        );
    }

    /// τ(q, q̇, q̈) = M(q)·q̈ + c(q, q̇) + g(q), length n: the rigid bodies by RNEA plus the joint
    /// extras (armature·q̈ + friction). Inputs of length n.
    pub fn inverse_dynamics(&self, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64> {
        self.check_len("q", q);
        self.check_len("v", v);
        self.check_len("a", a);
        let (qb, vb, ab) = (
            self.body_positions(q),
            self.body_rates(v),
            self.body_rates(a),
        );
        let tau_bodies = rnea::rnea(&self.tree, &self.params, &qb, &vb, &ab, &self.gravity);
        let mut tau = self.project(&tau_bodies);
        for (i, e) in self.extras.iter().enumerate() {
            tau[i] += e.armature * a[i] + e.friction(v[i]);
        }
        tau
    }

    /// The n×n mass matrix M(q) by CRBA, armature added to the diagonal.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.check_len("q", q);
        let g = self.coupling_matrix();
        let m_bodies = crba::crba(&self.tree, &self.params, &self.body_positions(q));
        let mut m = g.transpose() * m_bodies * &g;
        for (i, e) in self.extras.iter().enumerate() {
            m[(i, i)] += e.armature;
        }
        m
    }

    /// The gravity torque g(q), length n: τ at rest.
    pub fn gravity_torque(&self, q: &[f64]) -> DVector<f64> {
        self.check_len("q", q);
        let zero = vec![0.0; self.body_count()];
        let qb = self.body_positions(q);
        self.project(&rnea::rnea(
            &self.tree,
            &self.params,
            &qb,
            &zero,
            &zero,
            &self.gravity,
        ))
    }

    /// The joint friction torques F(v) alone, viscous·v + Coulomb·sign(v) per joint.
    pub fn friction(&self, v: &[f64]) -> DVector<f64> {
        self.check_len("v", v);
        DVector::from_iterator(
            self.extras.len(),
            self.extras.iter().zip(v).map(|(e, &x)| e.friction(x)),
        )
    }

    /// c(q, q̇), length n: Coriolis and centrifugal torques without gravity, plus joint friction
    /// (viscous·q̇ + coulomb·sign(q̇)), so that τ = M·q̈ + c + g.
    pub fn coriolis_and_friction(&self, q: &[f64], v: &[f64]) -> DVector<f64> {
        self.check_len("q", q);
        self.check_len("v", v);
        let zero = vec![0.0; self.body_count()];
        let (qb, vb) = (self.body_positions(q), self.body_rates(v));
        let c_bodies = rnea::rnea(&self.tree, &self.params, &qb, &vb, &zero, &Vector3::zeros());
        let mut c = self.project(&c_bodies);
        for (i, e) in self.extras.iter().enumerate() {
            c[i] += e.friction(v[i]);
        }
        c
    }

    /// Y(q, q̇, q̈), n×10·[`Robot::body_count`], with τ_rigid = Y·params ([`Robot::params`]
    /// order); joint extras are not part of it.
    pub fn regressor(&self, q: &[f64], v: &[f64], a: &[f64]) -> DMatrix<f64> {
        self.check_len("q", q);
        self.check_len("v", v);
        self.check_len("a", a);
        let (qb, vb, ab) = (
            self.body_positions(q),
            self.body_rates(v),
            self.body_rates(a),
        );
        let y = regressor::regressor(&self.tree, &qb, &vb, &ab, &self.gravity);
        self.coupling_matrix().transpose() * y
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Result<usize, NumericError> {
        self.link_names
            .iter()
            .position(|l| l == name)
            .ok_or_else(|| NumericError::UnknownFrame {
                name: name.to_string(),
                known: self.link_names.join(", "),
            })
    }

    /// World poses of every link frame (in [`Robot::link_names`] order).
    pub fn link_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        self.check_len("q", q);
        let bodies = kinematics::body_poses(&self.tree, &self.body_positions(q));
        (0..self.link_names.len())
            .map(|l| kinematics::link_pose(&self.tree, &bodies, l))
            .collect()
    }

    /// World pose of link `link`'s frame.
    pub fn frame_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, NumericError> {
        self.check_len("q", q);
        let l = self.link_index(link)?;
        let bodies = kinematics::body_poses(&self.tree, &self.body_positions(q));
        Ok(kinematics::link_pose(&self.tree, &bodies, l))
    }

    /// The 6×n geometric Jacobian of link `link`'s frame: rows 0..3 give the world velocity of the
    /// frame origin, rows 3..6 the world angular velocity (world-aligned, at the frame origin).
    pub fn frame_jacobian(&self, q: &[f64], link: &str) -> Result<DMatrix<f64>, NumericError> {
        self.check_len("q", q);
        let l = self.link_index(link)?;
        let jac = kinematics::link_jacobian(&self.tree, &self.body_positions(q), l);
        Ok(jac * self.coupling_matrix())
    }

    /// World velocity of link `link`'s frame, [linear of the origin; angular] = J·q̇.
    pub fn frame_velocity(
        &self,
        q: &[f64],
        v: &[f64],
        link: &str,
    ) -> Result<Vector6<f64>, NumericError> {
        self.check_len("q", q);
        self.check_len("v", v);
        let l = self.link_index(link)?;
        let zero = vec![0.0; self.body_count()];
        let (qb, vb) = (self.body_positions(q), self.body_rates(v));
        Ok(kinematics::link_motion(&self.tree, &qb, &vb, &zero, l).0)
    }

    /// Classical world acceleration of link `link`'s frame, [linear of the origin (d²p/dt²);
    /// angular (dω/dt)] = J·q̈ + J̇·q̇. Gravity plays no part.
    pub fn frame_acceleration(
        &self,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        link: &str,
    ) -> Result<Vector6<f64>, NumericError> {
        self.check_len("q", q);
        self.check_len("v", v);
        self.check_len("a", a);
        let l = self.link_index(link)?;
        let (qb, vb, ab) = (
            self.body_positions(q),
            self.body_rates(v),
            self.body_rates(a),
        );
        Ok(kinematics::link_motion(&self.tree, &qb, &vb, &ab, l).1)
    }
}
