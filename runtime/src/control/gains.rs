//! The state-feedback gain K = [K1 K2] of u = K1 q + K2 q̇ + v, checked Hurwitz at construction.
//!
//! How the check works: Acl = [[0, I], [K1, K2]] is Hurwitz exactly when e^{Acl t} is Schur
//! stable for some t > 0. With t = 1/‖Acl‖∞ the exponential is accurate (a scaled Taylor series)
//! and an eigenvalue with Re λ = −ε‖Acl‖ becomes one of modulus e^{−ε}, which repeated squaring
//! ([`linalg::is_schur_stable`]) drives to zero. No eigenvalue solver, no allocation, no limit on
//! the number of joints, and no characteristic polynomial: its coefficients span ω^{2N} (1e14
//! for 7 joints at ω = 10 rad/s), where a Routh–Hurwitz test loses its accuracy.

use crate::linalg::{self, Block2};
use crate::manipulator::Matrix;

/// Why a gain was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainError {
    /// A gain entry is NaN or infinite.
    NonFinite,
    /// A row-major K slice did not hold N·2N entries.
    WrongLength,
    /// A + BK has an eigenvalue with real part ≥ 0.
    NotHurwitz,
}

impl core::fmt::Display for GainError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            GainError::NonFinite => "gain entry is not finite",
            GainError::WrongLength => "K must have N rows of 2N entries",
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
        let closed_loop = gains.closed_loop();
        let scale = closed_loop.norm_inf();
        if !(scale.is_finite() && scale > 0.0) {
            // Acl = [[0, I], [0, 0]] has norm 1, so this is only reached for non-finite sums.
            return Err(GainError::NonFinite);
        }
        let (exponential, _) = linalg::exp_and_integral(&closed_loop, 1.0 / scale);
        if linalg::is_schur_stable(&exponential) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent check: the largest real part of the eigenvalues of the dense 4×4 Acl.
    fn max_real_part(k1: &Matrix<2, 2>, k2: &Matrix<2, 2>) -> f64 {
        let mut a = nalgebra::Matrix4::<f64>::zeros();
        for i in 0..2 {
            a[(i, i + 2)] = 1.0;
            for j in 0..2 {
                a[(i + 2, j)] = k1[(i, j)];
                a[(i + 2, j + 2)] = k2[(i, j)];
            }
        }
        a.complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn paper_gain_is_accepted() {
        let g = Gains::<2>::from_row_major(&[-2.0, 0.0, -2.0, 0.0, 0.0, -2.0, 0.0, -2.0]).unwrap();
        assert_eq!(*g.k1(), Matrix::<2, 2>::identity() * -2.0);
        assert_eq!(*g.k2(), Matrix::<2, 2>::identity() * -2.0);
    }

    #[test]
    fn unstable_marginal_and_malformed_gains_are_refused() {
        let i = Matrix::<2, 2>::identity();
        assert_eq!(Gains::new(i * 2.0, i * -2.0), Err(GainError::NotHurwitz));
        assert_eq!(Gains::new(i * -2.0, i * 0.0), Err(GainError::NotHurwitz));
        assert_eq!(Gains::new(i * 0.0, i * -2.0), Err(GainError::NotHurwitz));
        assert_eq!(Gains::new(i * f64::NAN, i), Err(GainError::NonFinite));
        assert_eq!(
            Gains::<2>::from_row_major(&[-2.0, 0.0, -2.0]),
            Err(GainError::WrongLength)
        );
        assert!(Gains::<2>::decoupled(3.0, 0.7).is_ok());
    }

    /// Seven stiff joints: the characteristic polynomial's coefficients reach ω^14 = 1e14 here,
    /// which a Routh–Hurwitz test could not resolve; the exponential test must.
    #[test]
    fn seven_stiff_joints_are_decided_correctly() {
        for (omega, zeta) in [(10.0, 1.0), (50.0, 0.7), (0.1, 0.05)] {
            assert!(
                Gains::<7>::decoupled(omega, zeta).is_ok(),
                "ω = {omega}, ζ = {zeta}"
            );
        }
        let mut k2 = Matrix::<7, 7>::identity() * -20.0;
        k2[(6, 6)] = 0.5; // one joint with negative damping
        assert_eq!(
            Gains::new(Matrix::<7, 7>::identity() * -100.0, k2),
            Err(GainError::NotHurwitz)
        );
    }

    #[test]
    fn coupled_gains_agree_with_eigenvalues() {
        // A deterministic spread of coupled gains, stable and unstable, compared with the
        // eigenvalues of the dense closed-loop matrix.
        let mut seed = 0x2545_F491_4F6C_DD1D_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 5.0
        };
        let (mut stable, mut unstable) = (0, 0);
        for _ in 0..400 {
            let k1 = Matrix::<2, 2>::from_fn(|_, _| next());
            let k2 = Matrix::<2, 2>::from_fn(|_, _| next());
            let re = max_real_part(&k1, &k2);
            if re.abs() < 1e-6 {
                continue;
            }
            let accepted = Gains::new(k1, k2).is_ok();
            assert_eq!(accepted, re < 0.0, "K1 = {k1}, K2 = {k2}, max Re = {re}");
            if accepted {
                stable += 1;
            } else {
                unstable += 1;
            }
        }
        assert!(
            stable > 20 && unstable > 20,
            "{stable} stable, {unstable} unstable"
        );
    }
}
