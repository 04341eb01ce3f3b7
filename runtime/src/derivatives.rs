//! Partial derivatives of the dynamics, for trajectory optimization (iLQR/DDP), model-predictive
//! control and Kalman-type estimators.
//!
//! The generator emits ∂τ/∂q, ∂τ/∂q̇ and ∂g/∂q (dual-number recursions sharing their
//! subexpressions); forward dynamics and its derivatives follow here from the generated D, τ and
//! ∂τ by one Cholesky factorization of D:
//!
//! q̈ = D⁻¹(τ − C(q, q̇) − g(q)),  ∂q̈/∂x = −D⁻¹·∂τ/∂x (x = q or q̇, at q̈),  ∂q̈/∂τ = D⁻¹.
//!
//! Friction is included; the derivative of Coulomb friction F_c·sign(q̇) is taken as 0 everywhere
//! (the torque is constant away from q̇ = 0 and jumps there).

use crate::linalg::{cholesky_solve_in_place, spd_inverse};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// Forward dynamics at (q, q̇, τ; λ) and its partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForwardDerivatives<const N: usize> {
    /// q̈ = D⁻¹(τ − C − g).
    pub qdd: Vector<N>,
    /// ∂q̈/∂q = −D⁻¹·∂τ/∂q at (q, q̇, q̈).
    pub qdd_dq: Matrix<N, N>,
    /// ∂q̈/∂q̇ = −D⁻¹·∂τ/∂q̇.
    pub qdd_dqd: Matrix<N, N>,
    /// ∂q̈/∂τ = D⁻¹.
    pub qdd_dtau: Matrix<N, N>,
}

/// Derivatives of a generated model's dynamics. Column j of every matrix is the derivative with
/// respect to joint j (the model's joint order).
pub trait Derivatives<const N: usize, const P: usize>: Manipulator<N, P> {
    /// ∂τ/∂q of `inverse_dynamics` at (q, q̇, q̈; λ), friction and armature included.
    fn inverse_dynamics_dq(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qdd: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Matrix<N, N>;
    /// ∂τ/∂q̇ of `inverse_dynamics` at (q, q̇; λ) (it does not depend on q̈): 2·C(q, q̇) with C the
    /// Christoffel matrix (`coriolis_matrix`), plus the viscous friction on the diagonal; Coulomb
    /// friction contributes 0.
    fn inverse_dynamics_dqd(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Matrix<N, N>;
    /// ∂g/∂q of `gravity` at (q; λ).
    fn gravity_dq(&self, q: &Vector<N>, lambda: &Vector<P>) -> Matrix<N, N>;

    /// Forward dynamics q̈ = D⁻¹(τ − C − g) by a Cholesky solve; `None` when D(q; λ) is not
    /// positive definite (λ far from physical).
    fn forward_dynamics(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        tau: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Option<Vector<N>> {
        let factor = self.mass_matrix(q, lambda).cholesky()?;
        let mut qdd = tau - self.inverse_dynamics(q, qd, &Vector::<N>::zeros(), lambda);
        cholesky_solve_in_place(&factor, &mut qdd);
        Some(qdd)
    }

    /// Forward dynamics and its derivatives with respect to q, q̇ and τ, from one factorization of
    /// D; `None` when D(q; λ) is not positive definite.
    ///
    /// ∂q̈/∂τ = D⁻¹ is an output, so it is formed once from the Cholesky factor
    /// ([`spd_inverse`]); q̈ and the other two derivatives are then products with it (vectorized
    /// matrix products, where 2N + 1 triangular solves would each be a chain of dependent
    /// operations).
    fn forward_dynamics_derivatives(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        tau: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Option<ForwardDerivatives<N>> {
        let qdd_dtau = spd_inverse(&self.mass_matrix(q, lambda))?;
        let qdd = qdd_dtau * (tau - self.inverse_dynamics(q, qd, &Vector::<N>::zeros(), lambda));
        let minus_inverse = -qdd_dtau;
        let qdd_dq = minus_inverse * self.inverse_dynamics_dq(q, qd, &qdd, lambda);
        let qdd_dqd = minus_inverse * self.inverse_dynamics_dqd(q, qd, lambda);
        Some(ForwardDerivatives {
            qdd,
            qdd_dq,
            qdd_dqd,
            qdd_dtau,
        })
    }
}
