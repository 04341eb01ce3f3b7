//! The interface every generated floating-base model implements (a spec with
//! `base = "floating"`).
//!
//! The base floats on a free-flyer joint in Pinocchio's convention (docs/topology.md):
//!
//! | vector | entries |
//! |---|---|
//! | q (`NQ` = 7 + n) | base origin in the world (x, y, z), base orientation as a unit quaternion (qx, qy, qz, qw), the n joint positions |
//! | v, v̇ (`NV` = 6 + n) | the base's spatial velocity in the base frame, linear (of the base origin) then angular, then the joint rates; v̇ its time derivative |
//! | τ, c, g (`NV`) | the wrench the world would apply to the base (force, then moment about the base origin, in the base frame), then the joint torques |
//! | λ (`P`) | the spec's parameters; with `standard_bodies = true` the base body's 10 first |
//!
//! The base part of v is not the derivative of the base part of q (ṗ = R·v_linear,
//! Ṙ = R·[ω]×), which is why a floating model does not implement
//! [`Manipulator`](crate::Manipulator): that trait and the adaptive laws assume q̇ = v. The
//! functions read the quaternion as given (the rotation matrix entries are polynomials in it):
//! pass a unit quaternion. Every model satisfies, for all q, v, v̇ and λ,
//!
//! `M(q;λ)·v̇ + c(q,v;λ) + g(q;λ) = τ(q,v,v̇;λ) = regressor(q,v,v̇)·λ + known(q,v,v̇)`.

use crate::manipulator::{Matrix, ParamKind, Vector};
use nalgebra::Isometry3;

/// Rigid-body dynamics of a robot on a floating base, linear in a parameter vector λ ∈ R^P.
///
/// | method | symbol | identity | shape |
/// |---|---|---|---|
/// | `inverse_dynamics` | τ | M(q;λ)v̇ + c(q,v;λ) + g(q;λ); rows 0..6 the base wrench | NV |
/// | `mass_matrix` | M(q;λ) | rotor inertia on the joints' diagonal; symmetric positive definite; the base block is the whole robot's spatial inertia in the base frame, linear first | NV×NV |
/// | `coriolis_and_friction` | c(q,v;λ) | τ at v̇ = 0 without gravity, joint friction included | NV |
/// | `gravity` | g(q;λ) | τ at rest; the base rows are the robot's weight wrench in the base frame | NV |
/// | `regressor` | Y(q,v,v̇) | Y·λ + κ = τ, base rows included (the base-wrench equations of floating-base identification) | NV×P |
/// | `known` | κ(q,v,v̇) | the λ-free part of τ | NV |
/// | `tip_pose` | G(q) | tip frame in the world (the base pose composed) | SE(3) |
/// | `tip_jacobian` | J(q) | world velocity of the tip origin (rows 0..3) and world angular velocity (rows 3..6) from v | 6×NV |
/// | `tip_jacobian_dot_v` | J̇v | ẍ_tip = J·v̇ + J̇v | 6 |
pub trait FloatingBase<const NQ: usize, const NV: usize, const P: usize> {
    /// The robot's name (from its spec).
    const NAME: &'static str;
    /// Names of the n = NV − 6 moving joints, in the model's order (the base has none).
    const JOINT_NAMES: &'static [&'static str];
    /// Names of the entries of λ.
    const PARAM_NAMES: [&'static str; P];
    /// What each entry of λ is physically; the base body is `body: 0` (the root link).
    const PARAM_KINDS: [ParamKind; P];
    /// λ at the spec's nominal values.
    const NOMINAL: [f64; P];

    /// The nominal λ as a vector.
    fn nominal(&self) -> Vector<P> {
        Vector::<P>::from_column_slice(&Self::NOMINAL)
    }

    /// Inverse dynamics τ = M(q;λ)v̇ + c(q,v;λ) + g(q;λ): the base wrench, then the joint
    /// torques (friction included).
    fn inverse_dynamics(
        &self,
        q: &Vector<NQ>,
        v: &Vector<NV>,
        vd: &Vector<NV>,
        lambda: &Vector<P>,
    ) -> Vector<NV>;
    /// The NV×NV mass matrix M(q;λ), rotor inertia included.
    fn mass_matrix(&self, q: &Vector<NQ>, lambda: &Vector<P>) -> Matrix<NV, NV>;
    /// Coriolis, centrifugal and friction terms c(q,v;λ), without gravity.
    fn coriolis_and_friction(
        &self,
        q: &Vector<NQ>,
        v: &Vector<NV>,
        lambda: &Vector<P>,
    ) -> Vector<NV>;
    /// Gravity terms g(q;λ): τ at v = v̇ = 0.
    fn gravity(&self, q: &Vector<NQ>, lambda: &Vector<P>) -> Vector<NV>;
    /// The regressor Y(q,v,v̇): Y·λ + `known` = τ, the six base rows included.
    fn regressor(&self, q: &Vector<NQ>, v: &Vector<NV>, vd: &Vector<NV>) -> Matrix<NV, P>;
    /// The λ-free part of τ.
    fn known(&self, q: &Vector<NQ>, v: &Vector<NV>, vd: &Vector<NV>) -> Vector<NV>;
    /// Pose of the tip frame in the world.
    fn tip_pose(&self, q: &Vector<NQ>) -> Isometry3<f64>;
    /// Jacobian of the tip frame origin: 6×NV, world-aligned, linear rows first.
    fn tip_jacobian(&self, q: &Vector<NQ>) -> Matrix<6, NV>;
    /// J̇(q,v)·v, the velocity-product part of the tip's acceleration (same layout as the
    /// Jacobian).
    fn tip_jacobian_dot_v(&self, q: &Vector<NQ>, v: &Vector<NV>) -> Vector<6>;
}
