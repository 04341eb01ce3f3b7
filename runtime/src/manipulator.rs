//! The interface every generated robot model implements.
//!
//! `N` is the number of degrees of freedom, `P` the number of entries of the parameter vector λ.
//! Joint order is the model's (depth-first over the URDF tree, siblings in file order).
//! Every generated model satisfies, for all q, q̇, u and λ:
//!
//! `D(q;λ)·u + C(q,q̇;λ) + g(q;λ) = regressor(q,q̇,u)·λ + known(q,q̇,u)`.

use nalgebra::{Isometry3, SMatrix, SVector};

/// A column vector of `N` reals.
pub type Vector<const N: usize> = SVector<f64, N>;
/// An `R`×`C` matrix of reals.
pub type Matrix<const R: usize, const C: usize> = SMatrix<f64, R, C>;

/// Rigid-body dynamics of a manipulator, linear in a parameter vector λ ∈ R^P.
pub trait Manipulator<const N: usize, const P: usize> {
    /// The robot's name (from its spec).
    const NAME: &'static str;
    /// Names of the moving joints, in the model's order.
    const JOINT_NAMES: [&'static str; N];
    /// Names of the entries of λ (a monomial of the spec's physical symbols each).
    const PARAM_NAMES: [&'static str; P];
    /// λ at the spec's nominal values.
    const NOMINAL: [f64; P];

    /// The nominal λ as a vector.
    fn nominal(&self) -> Vector<P> {
        Vector::<P>::from_column_slice(&Self::NOMINAL)
    }

    /// Inverse dynamics τ = D(q;λ)q̈ + C(q,q̇;λ) + g(q;λ) (friction included).
    fn inverse_dynamics(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qdd: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Vector<N>;
    /// Joint-space inertia matrix D(q;λ), rotor inertia included.
    fn mass_matrix(&self, q: &Vector<N>, lambda: &Vector<P>) -> Matrix<N, N>;
    /// Coriolis, centrifugal and friction torques C(q,q̇;λ), without gravity.
    fn coriolis(&self, q: &Vector<N>, qd: &Vector<N>, lambda: &Vector<P>) -> Vector<N>;
    /// Christoffel-form Coriolis matrix: `coriolis_matrix·q̇` is the Coriolis/centrifugal part of
    /// `coriolis` (friction excluded) and Ḋ − 2·coriolis_matrix is skew-symmetric.
    fn coriolis_matrix(&self, q: &Vector<N>, qd: &Vector<N>, lambda: &Vector<P>) -> Matrix<N, N>;
    /// Gravity torques g(q;λ).
    fn gravity(&self, q: &Vector<N>, lambda: &Vector<P>) -> Vector<N>;

    /// Ψ̃_D(q,u): Ψ̃_D·λ = (D(q;λ) − D̃(q))·u.
    fn regressor_mass(&self, q: &Vector<N>, u: &Vector<N>) -> Matrix<N, P>;
    /// Ψ_C(q,q̇): Ψ_C·λ = C(q,q̇;λ) − C̃(q,q̇).
    fn regressor_coriolis(&self, q: &Vector<N>, qd: &Vector<N>) -> Matrix<N, P>;
    /// Ψ_g(q): Ψ_g·λ = g(q;λ) − g̃(q).
    fn regressor_gravity(&self, q: &Vector<N>) -> Matrix<N, P>;
    /// Ψ̃_D(q,u) + Ψ_C(q,q̇) + Ψ_g(q).
    fn regressor(&self, q: &Vector<N>, qd: &Vector<N>, u: &Vector<N>) -> Matrix<N, P>;
    /// The λ-free part D̃(q)u + C̃(q,q̇) + g̃(q).
    fn known(&self, q: &Vector<N>, qd: &Vector<N>, u: &Vector<N>) -> Vector<N>;

    /// Slotine–Li regressor: D(q)q̈r + C(q,q̇)q̇r + F(q̇) + g(q) = Y·λ + `known_slotine_li`, with C the
    /// Christoffel matrix and F the friction evaluated at the measured q̇.
    fn regressor_slotine_li(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qd_r: &Vector<N>,
        qdd_r: &Vector<N>,
    ) -> Matrix<N, P>;
    /// The λ-free part of the Slotine–Li expression.
    fn known_slotine_li(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qd_r: &Vector<N>,
        qdd_r: &Vector<N>,
    ) -> Vector<N>;

    /// Pose of the tip frame in the base frame, G(q).
    fn tip_pose(&self, q: &Vector<N>) -> Isometry3<f64>;
    /// Geometric Jacobian of the tip frame origin: 6×N, linear rows first, world-aligned.
    fn tip_jacobian(&self, q: &Vector<N>) -> Matrix<6, N>;
    /// J̇(q,q̇)·q̇, the velocity-product part of the tip's spatial acceleration (same layout as the Jacobian).
    fn tip_jacobian_dot_qd(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<6>;
}

/// The physical symbols of a spec, and the map from them to λ (each λ entry is a monomial of symbols).
pub trait PhysicalParameters<const S: usize, const P: usize> {
    /// Names of the physical symbols declared in the spec.
    const SYMBOL_NAMES: [&'static str; S];
    /// Their nominal values.
    const SYMBOL_NOMINAL: [f64; S];
    /// λ for the given physical symbol values.
    fn lambda_from_symbols(&self, symbols: &Vector<S>) -> Vector<P>;
}
