//! Shared by the integration tests: a seeded generator, the numeric oracle of a spec at given
//! symbol values (expressed in the spec's base frame, as the generated code is), and comparisons.
#![allow(dead_code)] // each test binary uses a different part

use dynreg::{Matrix, Vector};
use dynreg_codegen::Spec;
use dynreg_codegen::model::Model;
use dynreg_codegen::numeric::{JointExtras, Robot};
use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, SMatrix};
use std::path::PathBuf;

/// The repository root.
pub const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The relative tolerance of every comparison with the oracle and of every exact identity.
pub const TOL: f64 = 1e-9;

/// xorshift64: reproducible points without a dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed | 1)
    }

    /// Uniform in [−1, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// Entries uniform in [−scale, scale).
    pub fn vector<const N: usize>(&mut self, scale: f64) -> Vector<N> {
        Vector::<N>::from_fn(|_, _| scale * self.uniform())
    }
}

/// robots/MODULE/robot.toml.
pub fn robot_spec(module: &str) -> PathBuf {
    PathBuf::from(REPO)
        .join("robots")
        .join(module)
        .join("robot.toml")
}

/// Loads a spec and its URDF, panicking with the spec's own message.
pub fn load(spec: &std::path::Path) -> (Spec, Model) {
    Spec::load(spec).unwrap_or_else(|e| panic!("{e}"))
}

/// Symbol values near the nominal ones: relative and absolute perturbations, so that symbols
/// whose nominal is zero move too.
pub fn perturbed_symbols(spec: &Spec, rng: &mut Rng) -> Vec<f64> {
    spec.symbols
        .iter()
        .map(|s| s.nominal * (1.0 + 0.25 * rng.uniform()) + 0.02 * rng.uniform())
        .collect()
}

/// The numeric Newton–Euler model of a spec at given symbol values: payloads, friction and
/// armature included, gravity as the spec gives it, results in the spec's base frame.
pub struct Oracle {
    pub robot: Robot,
    /// Pose of the base frame in the root (world) frame.
    pub base: Isometry3<f64>,
    pub tip: String,
    pub extras: Vec<JointExtras>,
}

impl Oracle {
    pub fn new(spec: &Spec, model: &Model, symbols: &[f64]) -> Oracle {
        let (applied, extras) = spec.apply(model, symbols).unwrap_or_else(|e| panic!("{e}"));
        let at_rest = Robot::new(&applied, [0.0; 3]).unwrap_or_else(|e| panic!("{e}"));
        let n = at_rest.dof();
        // The base is fixed to the root, so its pose does not depend on q.
        let base = at_rest
            .frame_pose(&vec![0.0; n], &model.links[spec.base].name)
            .unwrap_or_else(|e| panic!("{e}"));
        let gravity = base.rotation * nalgebra::Vector3::from(spec.gravity);
        let extras: Vec<JointExtras> = (0..n)
            .map(|i| JointExtras {
                armature: extras.armature[i],
                viscous: extras.viscous[i],
                coulomb: extras.coulomb[i],
            })
            .collect();
        let robot = Robot::new(&applied, gravity.into())
            .and_then(|r| r.with_extras(&extras))
            .unwrap_or_else(|e| panic!("{e}"));
        Oracle {
            robot,
            base,
            tip: model.links[spec.tip].name.clone(),
            extras,
        }
    }

    pub fn joint_names(&self) -> &[String] {
        self.robot.joint_names()
    }

    pub fn inverse_dynamics<const N: usize>(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qdd: &Vector<N>,
    ) -> Vector<N> {
        vector(
            &self
                .robot
                .inverse_dynamics(q.as_slice(), qd.as_slice(), qdd.as_slice()),
        )
    }

    pub fn mass_matrix<const N: usize>(&self, q: &Vector<N>) -> Matrix<N, N> {
        matrix(&self.robot.mass_matrix(q.as_slice()))
    }

    /// Coriolis, centrifugal and friction torques.
    pub fn coriolis_and_friction<const N: usize>(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
    ) -> Vector<N> {
        vector(
            &self
                .robot
                .coriolis_and_friction(q.as_slice(), qd.as_slice()),
        )
    }

    pub fn gravity<const N: usize>(&self, q: &Vector<N>) -> Vector<N> {
        vector(&self.robot.gravity_torque(q.as_slice()))
    }

    /// viscous·q̇ + coulomb·sign(q̇), sign(0) = 0.
    pub fn friction<const N: usize>(&self, qd: &Vector<N>) -> Vector<N> {
        Vector::<N>::from_fn(|i, _| self.extras[i].friction(qd[i]))
    }

    fn base_rotation(&self) -> Rotation3<f64> {
        self.base.rotation.to_rotation_matrix()
    }

    /// The tip pose in the base frame.
    pub fn tip_pose<const N: usize>(&self, q: &Vector<N>) -> Isometry3<f64> {
        let world = self
            .robot
            .frame_pose(q.as_slice(), &self.tip)
            .unwrap_or_else(|e| panic!("{e}"));
        self.base.inverse() * world
    }

    /// The tip Jacobian, linear rows first, in base-frame axes.
    pub fn tip_jacobian<const N: usize>(&self, q: &Vector<N>) -> Matrix<6, N> {
        let j: Matrix<6, N> = matrix(
            &self
                .robot
                .frame_jacobian(q.as_slice(), &self.tip)
                .unwrap_or_else(|e| panic!("{e}")),
        );
        let rt = self.base_rotation().inverse();
        let mut out = j;
        for c in 0..N {
            out.fixed_view_mut::<3, 1>(0, c)
                .copy_from(&(rt * j.fixed_view::<3, 1>(0, c)));
            out.fixed_view_mut::<3, 1>(3, c)
                .copy_from(&(rt * j.fixed_view::<3, 1>(3, c)));
        }
        out
    }

    /// J̇·q̇: the tip's classical acceleration at q̈ = 0, in base-frame axes.
    pub fn tip_jacobian_dot_qd<const N: usize>(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<6> {
        let zero = [0.0; N];
        let a = self
            .robot
            .frame_acceleration(q.as_slice(), qd.as_slice(), &zero, &self.tip)
            .unwrap_or_else(|e| panic!("{e}"));
        let rt = self.base_rotation().inverse();
        let lin = rt * a.fixed_rows::<3>(0);
        let ang = rt * a.fixed_rows::<3>(3);
        Vector::<6>::from_fn(|i, _| if i < 3 { lin[i] } else { ang[i - 3] })
    }
}

/// A dynamic vector as a static one (the length is the caller's contract).
pub fn vector<const N: usize>(v: &DVector<f64>) -> Vector<N> {
    assert_eq!(v.len(), N, "oracle vector length");
    Vector::<N>::from_column_slice(v.as_slice())
}

/// A dynamic matrix as a static one.
pub fn matrix<const R: usize, const C: usize>(m: &DMatrix<f64>) -> Matrix<R, C> {
    assert_eq!(m.shape(), (R, C), "oracle matrix shape");
    Matrix::<R, C>::from_column_slice(m.as_slice())
}

/// Panics unless |a − b| ≤ tol·max(1, max|b|) entry by entry, naming the worst entry.
pub fn assert_close<const R: usize, const C: usize>(
    what: &str,
    ours: &SMatrix<f64, R, C>,
    reference: &SMatrix<f64, R, C>,
    tol: f64,
) {
    let scale = reference.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let mut worst = (0, 0, 0.0f64);
    for i in 0..R {
        for j in 0..C {
            let error = (ours[(i, j)] - reference[(i, j)]).abs();
            // NaN counts as the worst possible error.
            if error.is_nan() || error > worst.2 {
                worst = (i, j, if error.is_nan() { f64::INFINITY } else { error });
            }
        }
    }
    let (i, j, error) = worst;
    assert!(
        error <= tol * scale,
        "{what}: entry ({i},{j}) is {} but the reference is {} (error {error:e}, allowed {:e})",
        ours[(i, j)],
        reference[(i, j)],
        tol * scale
    );
}

/// Panics unless `m` is symmetric and positive definite.
pub fn assert_symmetric_positive_definite<const N: usize>(what: &str, m: &Matrix<N, N>) {
    assert_close(&format!("{what} symmetry"), m, &m.transpose(), 1e-12);
    let dynamic = DMatrix::from_column_slice(N, N, m.as_slice());
    let eigen = dynamic.clone().symmetric_eigenvalues();
    let smallest = eigen.min();
    assert!(
        smallest > 1e-12 * eigen.max().max(1.0),
        "{what}: not positive definite (eigenvalues {eigen:?})"
    );
    assert!(
        dynamic.cholesky().is_some(),
        "{what}: Cholesky fails although the eigenvalues are positive"
    );
}
