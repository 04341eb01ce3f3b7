//! Discrete-time linearization of a manipulator's state-space model, the (A, B) pair an MPC or
//! iLQR solver takes.
//!
//! State x = [q; q̇] ∈ R²ᴺ, input u = τ. One step of length h from (q, q̇) under τ held:
//!
//! - semi-implicit (symplectic) Euler: q̇⁺ = q̇ + h·q̈, q⁺ = q + h·q̇⁺;
//! - explicit Euler: q⁺ = q + h·q̇, q̇⁺ = q̇ + h·q̈;
//!
//! with q̈ = FD(q, q̇, τ; λ). A = ∂x⁺/∂x and B = ∂x⁺/∂τ follow exactly from
//! [`Derivatives::forward_dynamics_derivatives`] (the Jacobian of the step as implemented, not of
//! the continuous flow). A is 2N×2N as [`Block2`]; B is 2N×N as its two N×N halves.

use crate::derivatives::Derivatives;
use crate::linalg::Block2;
use crate::manipulator::{Matrix, Vector};

/// The integrator a discrete step uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// q̇⁺ = q̇ + h·q̈, then q⁺ = q + h·q̇⁺ (the usual choice for mechanical systems: energy
    /// stays bounded).
    SemiImplicitEuler,
    /// q⁺ = q + h·q̇, q̇⁺ = q̇ + h·q̈.
    ExplicitEuler,
}

/// One discrete step x⁺ = f(x, τ) and its linearization at (x, τ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization<const N: usize> {
    /// q⁺.
    pub q_next: Vector<N>,
    /// q̇⁺.
    pub qd_next: Vector<N>,
    /// ∂x⁺/∂x.
    pub a: Block2<N>,
    /// ∂q⁺/∂τ (upper half of B).
    pub b_q: Matrix<N, N>,
    /// ∂q̇⁺/∂τ (lower half of B).
    pub b_qd: Matrix<N, N>,
}

/// The step of `integrator` with length h from (q, q̇) under τ, and its (A, B); `None` when
/// D(q; λ) is not positive definite.
pub fn linearize<M, const N: usize, const P: usize>(
    model: &M,
    q: &Vector<N>,
    qd: &Vector<N>,
    tau: &Vector<N>,
    lambda: &Vector<P>,
    h: f64,
    integrator: Integrator,
) -> Option<Linearization<N>>
where
    M: Derivatives<N, P>,
{
    let fd = model.forward_dynamics_derivatives(q, qd, tau, lambda)?;
    let identity = Matrix::<N, N>::identity();
    let qd_next = qd + fd.qdd * h;
    // The velocity row is the same for both integrators.
    let v_q = fd.qdd_dq * h;
    let v_qd = identity + fd.qdd_dqd * h;
    let v_tau = fd.qdd_dtau * h;
    Some(match integrator {
        Integrator::SemiImplicitEuler => Linearization {
            q_next: q + qd_next * h,
            qd_next,
            a: Block2 {
                b11: identity + v_q * h,
                b12: v_qd * h,
                b21: v_q,
                b22: v_qd,
            },
            b_q: v_tau * h,
            b_qd: v_tau,
        },
        Integrator::ExplicitEuler => Linearization {
            q_next: q + qd * h,
            qd_next,
            a: Block2 {
                b11: identity,
                b12: identity * h,
                b21: v_q,
                b22: v_qd,
            },
            b_q: Matrix::<N, N>::zeros(),
            b_qd: v_tau,
        },
    })
}
