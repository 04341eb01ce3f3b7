//! Desired trajectories: joint space, the paper's external input, and task space through
//! damped-least-squares inverse kinematics.

use crate::manipulator::{Manipulator, Matrix, Vector};
use nalgebra::Isometry3;

/// Desired joint position, velocity and acceleration (each N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSample<const N: usize> {
    /// q_d.
    pub q: Vector<N>,
    /// q̇_d.
    pub qd: Vector<N>,
    /// q̈_d.
    pub qdd: Vector<N>,
}

/// Desired task coordinates r, ṙ, r̈ (each N, in the coordinates a [`TaskSelection`] picks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSample<const N: usize> {
    /// r.
    pub r: Vector<N>,
    /// ṙ.
    pub rd: Vector<N>,
    /// r̈.
    pub rdd: Vector<N>,
}

/// What a reference provides at time t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Desired<const N: usize> {
    /// A joint trajectory; the controller uses v = H⁻¹(q_d) = q̈d − K2 q̇d − K1 qd.
    Joint(JointSample<N>),
    /// The paper's form: v itself is given and q_d = H_t(v) is its zero-state response, which the
    /// controller integrates.
    Input(Vector<N>),
}

/// Whether a reference sample is trustworthy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceStatus {
    /// Exact (or inverse kinematics converged).
    Ok,
    /// Inverse kinematics did not reach its tolerance; the best iterate is returned.
    NotReached,
}

/// A source of desired motion, sampled by the controller at each evaluation.
pub trait Reference<const N: usize> {
    /// The desired motion at time t (s).
    fn desired(&mut self, t: f64) -> (Desired<N>, ReferenceStatus);
}

/// A joint trajectory given by a closure t ↦ (q_d, q̇_d, q̈_d).
pub struct JointTrajectory<F>(pub F);

impl<F> core::fmt::Debug for JointTrajectory<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("JointTrajectory(..)")
    }
}

impl<const N: usize, F: FnMut(f64) -> JointSample<N>> Reference<N> for JointTrajectory<F> {
    fn desired(&mut self, t: f64) -> (Desired<N>, ReferenceStatus) {
        (Desired::Joint((self.0)(t)), ReferenceStatus::Ok)
    }
}

/// The paper's reference: t ↦ v_ext(t); q_d = H_t(v_ext).
pub struct ExternalInput<F>(pub F);

impl<F> core::fmt::Debug for ExternalInput<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("ExternalInput(..)")
    }
}

impl<const N: usize, F: FnMut(f64) -> Vector<N>> Reference<N> for ExternalInput<F> {
    fn desired(&mut self, t: f64) -> (Desired<N>, ReferenceStatus) {
        (Desired::Input((self.0)(t)), ReferenceStatus::Ok)
    }
}

/// Which N of the 6 tip coordinates are the task coordinates z: indices 0–2 are the tip position
/// (x, y, z in the base frame), 3–5 the rotation vector (axis·angle) of the tip orientation. The
/// rows of the geometric Jacobian with the same indices are used, which for rows 3–5 is exact
/// only while the tip rotates about a fixed axis (planar arms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskSelection<const N: usize> {
    rows: [usize; N],
}

impl<const N: usize> TaskSelection<N> {
    /// `None` when a row is ≥ 6 or repeated.
    pub fn new(rows: [usize; N]) -> Option<Self> {
        for (i, &r) in rows.iter().enumerate() {
            if r >= 6 || rows[..i].contains(&r) {
                return None;
            }
        }
        Some(Self { rows })
    }

    /// The selected row indices.
    pub fn rows(&self) -> &[usize; N] {
        &self.rows
    }

    /// z = G(q) in the selected coordinates.
    pub fn coordinates(&self, pose: &Isometry3<f64>) -> Vector<N> {
        let p = pose.translation.vector;
        let w = pose.rotation.scaled_axis();
        Vector::<N>::from_fn(|i, _| {
            let r = self.rows[i];
            if r < 3 { p[r] } else { w[r - 3] }
        })
    }

    /// The selected rows of a 6-row vector (a Jacobian column, J̇q̇).
    pub fn select(&self, v: &Vector<6>) -> Vector<N> {
        Vector::<N>::from_fn(|i, _| v[self.rows[i]])
    }

    /// The selected N×N block of a 6×N Jacobian.
    pub fn jacobian<const M: usize>(&self, j: &Matrix<6, M>) -> Matrix<N, M> {
        Matrix::<N, M>::from_fn(|i, c| j[(self.rows[i], c)])
    }
}

/// Settings of the damped-least-squares Newton inverse kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// Damping μ of Δq = Jᵀ(JJᵀ + μ²I)⁻¹e.
    pub damping: f64,
    /// Stop when ‖r − z(q)‖ is below this (in task units).
    pub tolerance: f64,
    /// Newton iterations per sample.
    pub max_iterations: usize,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            damping: 1e-6,
            tolerance: 1e-12,
            max_iterations: 50,
        }
    }
}

/// A task-space reference r(t), ṙ, r̈ mapped to joint space: q_d = G⁻¹(r) by damped Newton
/// iterations warm-started at the previous solution, q̇_d = J⁻¹ṙ, q̈_d = J⁻¹(r̈ − J̇q̇_d), with J
/// the selected rows of the tip Jacobian.
pub struct TaskSpace<M, F, const N: usize, const P: usize> {
    model: M,
    selection: TaskSelection<N>,
    source: F,
    guess: Vector<N>,
    settings: IkSettings,
}

impl<M, F, const N: usize, const P: usize> core::fmt::Debug for TaskSpace<M, F, N, P> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("TaskSpace")
            .field("selection", &self.selection)
            .field("guess", &self.guess)
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

impl<M, F, const N: usize, const P: usize> TaskSpace<M, F, N, P> {
    /// `guess` is the joint configuration the first inverse kinematics starts from; it picks the
    /// branch (elbow up or down).
    pub fn new(
        model: M,
        selection: TaskSelection<N>,
        source: F,
        guess: Vector<N>,
        settings: IkSettings,
    ) -> Self {
        Self {
            model,
            selection,
            source,
            guess,
            settings,
        }
    }

    /// The last joint solution (the next warm start).
    pub fn last_solution(&self) -> &Vector<N> {
        &self.guess
    }
}

/// Solves J x = b by damped least squares (exact for a well-conditioned square J).
fn dls_solve<const N: usize>(j: &Matrix<N, N>, b: &Vector<N>, damping: f64) -> Vector<N> {
    let jjt = j * j.transpose() + Matrix::<N, N>::identity() * (damping * damping);
    match jjt.cholesky() {
        Some(ch) => j.transpose() * ch.solve(b),
        None => Vector::zeros(),
    }
}

impl<const N: usize, const P: usize, M, F> TaskSpace<M, F, N, P>
where
    M: Manipulator<N, P>,
    F: FnMut(f64) -> TaskSample<N>,
{
    /// Inverse kinematics of one task sample from the current warm start.
    pub fn solve(&mut self, sample: &TaskSample<N>) -> (JointSample<N>, ReferenceStatus) {
        let mut q = self.guess;
        let mut reached = false;
        for _ in 0..=self.settings.max_iterations {
            let e = sample.r - self.selection.coordinates(&self.model.tip_pose(&q));
            if e.norm() <= self.settings.tolerance {
                reached = true;
                break;
            }
            let j = self.selection.jacobian(&self.model.tip_jacobian(&q));
            q += dls_solve(&j, &e, self.settings.damping);
        }
        if !q.iter().all(|x| x.is_finite()) {
            q = self.guess;
            reached = false;
        }
        let j = self.selection.jacobian(&self.model.tip_jacobian(&q));
        let qd = dls_solve(&j, &sample.rd, self.settings.damping);
        let bias = self
            .selection
            .select(&self.model.tip_jacobian_dot_qd(&q, &qd));
        let qdd = dls_solve(&j, &(sample.rdd - bias), self.settings.damping);
        self.guess = q;
        let status = if reached {
            ReferenceStatus::Ok
        } else {
            ReferenceStatus::NotReached
        };
        (JointSample { q, qd, qdd }, status)
    }
}

impl<const N: usize, const P: usize, M, F> Reference<N> for TaskSpace<M, F, N, P>
where
    M: Manipulator<N, P>,
    F: FnMut(f64) -> TaskSample<N>,
{
    fn desired(&mut self, t: f64) -> (Desired<N>, ReferenceStatus) {
        let sample = (self.source)(t);
        let (joint, status) = self.solve(&sample);
        (Desired::Joint(joint), status)
    }
}
