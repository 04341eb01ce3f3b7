//! The state-feedback gain K = [K1 K2] of u = K1 q + K2 q̇ + v, checked Hurwitz at construction.
//!
//! How the check works: the characteristic polynomial det(sI − Acl) of Acl = [[0, I], [K1, K2]]
//! (which equals det(s²I − K2 s − K1)) is formed by the Faddeev–LeVerrier recursion on the 2×2
//! block form, and its roots are tested by the Routh–Hurwitz criterion. Both are finite
//! algorithms (no iteration to convergence, no eigenvalue solver, no allocation), so the test
//! works without `std`. Up to [`MAX_DOF`](crate::linalg::MAX_DOF) joints.

use crate::linalg::{self, Block2};
use crate::manipulator::Matrix;

/// Why a gain was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainError {
    /// A gain entry is NaN or infinite.
    NonFinite,
    /// A row-major K slice did not hold N·2N entries.
    WrongLength,
    /// More joints than [`MAX_DOF`](crate::linalg::MAX_DOF).
    TooManyJoints,
    /// A + BK has an eigenvalue with real part ≥ 0.
    NotHurwitz,
}

impl core::fmt::Display for GainError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            GainError::NonFinite => "gain entry is not finite",
            GainError::WrongLength => "K must have N rows of 2N entries",
            GainError::TooManyJoints => "too many joints for the Hurwitz check",
            GainError::NotHurwitz => "A + BK is not Hurwitz",
        })
    }
}

/// K = [K1 K2] (N×2N) with A + BK Hurwitz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<const N: usize> {
    k1: Matrix<N, N>,
    k2: Matrix<N, N>,
}

impl<const N: usize> Gains<N> {
    /// K1 (position gain, N×N) and K2 (velocity gain, N×N); refused unless A + BK is Hurwitz.
    pub fn new(k1: Matrix<N, N>, k2: Matrix<N, N>) -> Result<Self, GainError> {
        if !k1.iter().chain(k2.iter()).all(|x| x.is_finite()) {
            return Err(GainError::NonFinite);
        }
        let gains = Self { k1, k2 };
        let poly = linalg::characteristic_polynomial(&gains.closed_loop())
            .ok_or(GainError::TooManyJoints)?;
        if linalg::is_hurwitz_polynomial(&poly, 2 * N) {
            Ok(gains)
        } else {
            Err(GainError::NotHurwitz)
        }
    }

    /// K given row-major as N rows of 2N entries, i.e. the paper's `[[K1 K2]]`.
    pub fn from_row_major(k: &[f64]) -> Result<Self, GainError> {
        if k.len() != 2 * N * N {
            return Err(GainError::WrongLength);
        }
        let k1 = Matrix::<N, N>::from_fn(|i, j| k[i * 2 * N + j]);
        let k2 = Matrix::<N, N>::from_fn(|i, j| k[i * 2 * N + N + j]);
        Self::new(k1, k2)
    }

    /// Decoupled joints with natural frequency ω > 0 and damping ζ > 0: K1 = −ω²I, K2 = −2ζωI.
    pub fn decoupled(omega: f64, zeta: f64) -> Result<Self, GainError> {
        Self::new(
            Matrix::identity() * (-omega * omega),
            Matrix::identity() * (-2.0 * zeta * omega),
        )
    }

    /// Position gain K1.
    pub fn k1(&self) -> &Matrix<N, N> {
        &self.k1
    }

    /// Velocity gain K2.
    pub fn k2(&self) -> &Matrix<N, N> {
        &self.k2
    }

    /// K x = K1 q + K2 q̇.
    pub fn feedback(&self, q: &crate::Vector<N>, qd: &crate::Vector<N>) -> crate::Vector<N> {
        self.k1 * q + self.k2 * qd
    }

    /// Acl = A + BK = [[0, I], [K1, K2]] in block form.
    pub fn closed_loop(&self) -> Block2<N> {
        Block2::companion(&self.k1, &self.k2)
    }

    /// H⁻¹ of a desired joint trajectory: v = q̈d − K2 q̇d − K1 qd.
    pub fn inverse_filter_input(
        &self,
        q: &crate::Vector<N>,
        qd: &crate::Vector<N>,
        qdd: &crate::Vector<N>,
    ) -> crate::Vector<N> {
        qdd - self.k2 * qd - self.k1 * q
    }
}
