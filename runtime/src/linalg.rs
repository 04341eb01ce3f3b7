//! The dense linear algebra the controllers need beyond nalgebra's, allocation-free and
//! panic-free:
//!
//! - 2N×2N matrices stored as 2×2 blocks of N×N matrices ([`Block2`]): stable Rust cannot size a
//!   matrix by `2 * N` in generic code, and every closed-loop matrix of the controllers
//!   (Acl = [[0, I], [K1, K2]], its exponential, its integral) has this block shape; their
//!   exponential and integral ([`exp_and_integral`]) and a Schur-stability test
//!   ([`is_schur_stable`]);
//! - an in-place Cholesky solve for many right-hand sides ([`cholesky_solve_in_place`]), and the
//!   inverse of a symmetric positive definite matrix through its Cholesky factor
//!   ([`spd_inverse`]);
//! - symmetric eigenvalues by fixed-sweep Jacobi rotations ([`jacobi_eigen`], [`min_eigen`]).

use crate::manipulator::{Matrix, Vector};

/// A 2N×2N matrix `[[b11, b12], [b21, b22]]` made of N×N blocks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block2<const N: usize> {
    /// Upper-left block.
    pub b11: Matrix<N, N>,
    /// Upper-right block.
    pub b12: Matrix<N, N>,
    /// Lower-left block.
    pub b21: Matrix<N, N>,
    /// Lower-right block.
    pub b22: Matrix<N, N>,
}

impl<const N: usize> Block2<N> {
    /// The 2N×2N zero matrix.
    pub fn zeros() -> Self {
        let z = Matrix::<N, N>::zeros();
        Self {
            b11: z,
            b12: z,
            b21: z,
            b22: z,
        }
    }

    /// The 2N×2N identity.
    pub fn identity() -> Self {
        let z = Matrix::<N, N>::zeros();
        let i = Matrix::<N, N>::identity();
        Self {
            b11: i,
            b12: z,
            b21: z,
            b22: i,
        }
    }

    /// The closed-loop matrix A + BK = [[0, I], [K1, K2]] of the double integrator under u = K1 q + K2 q̇.
    pub fn companion(k1: &Matrix<N, N>, k2: &Matrix<N, N>) -> Self {
        Self {
            b11: Matrix::zeros(),
            b12: Matrix::identity(),
            b21: *k1,
            b22: *k2,
        }
    }

    /// Matrix product `self · rhs`.
    pub fn mul(&self, rhs: &Self) -> Self {
        Self {
            b11: self.b11 * rhs.b11 + self.b12 * rhs.b21,
            b12: self.b11 * rhs.b12 + self.b12 * rhs.b22,
            b21: self.b21 * rhs.b11 + self.b22 * rhs.b21,
            b22: self.b21 * rhs.b12 + self.b22 * rhs.b22,
        }
    }

    /// Sum `self + rhs`.
    pub fn add(&self, rhs: &Self) -> Self {
        Self {
            b11: self.b11 + rhs.b11,
            b12: self.b12 + rhs.b12,
            b21: self.b21 + rhs.b21,
            b22: self.b22 + rhs.b22,
        }
    }

    /// `s · self`.
    pub fn scale(&self, s: f64) -> Self {
        Self {
            b11: self.b11 * s,
            b12: self.b12 * s,
            b21: self.b21 * s,
            b22: self.b22 * s,
        }
    }

    /// Trace of the 2N×2N matrix.
    pub fn trace(&self) -> f64 {
        self.b11.trace() + self.b22.trace()
    }

    /// Entry (i, j) of the 2N×2N matrix, 0-based; 0 outside the matrix.
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        if i >= 2 * N || j >= 2 * N {
            return 0.0;
        }
        let block = match (i < N, j < N) {
            (true, true) => &self.b11,
            (true, false) => &self.b12,
            (false, true) => &self.b21,
            (false, false) => &self.b22,
        };
        block[(i % N, j % N)]
    }

    /// Maximum absolute row sum (the ∞-norm).
    pub fn norm_inf(&self) -> f64 {
        let mut best = 0.0_f64;
        for i in 0..N {
            let mut top = 0.0;
            let mut bottom = 0.0;
            for j in 0..N {
                top += self.b11[(i, j)].abs() + self.b12[(i, j)].abs();
                bottom += self.b21[(i, j)].abs() + self.b22[(i, j)].abs();
            }
            best = best.max(top).max(bottom);
        }
        best
    }

    /// `self · [top; bottom]` for a 2N×C matrix given as its two N×C halves.
    pub fn apply<const C: usize>(
        &self,
        top: &Matrix<N, C>,
        bottom: &Matrix<N, C>,
    ) -> (Matrix<N, C>, Matrix<N, C>) {
        (
            self.b11 * top + self.b12 * bottom,
            self.b21 * top + self.b22 * bottom,
        )
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        [&self.b11, &self.b12, &self.b21, &self.b22]
            .iter()
            .all(|b| b.iter().all(|x| x.is_finite()))
    }
}

/// Solves D X = B in place for every column of B, with D = L Lᵀ given by its Cholesky factor:
/// a forward and a back substitution per column, by the reciprocals of the pivots. nalgebra's
/// `Cholesky::solve` copies B and sweeps it generically: 2–3 times slower for 7×70 (Ψ̄ = D̂⁻¹W).
pub fn cholesky_solve_in_place<const N: usize, const C: usize>(
    factor: &nalgebra::Cholesky<f64, nalgebra::Const<N>>,
    b: &mut Matrix<N, C>,
) {
    if N == 0 {
        return;
    }
    let l = factor.l_dirty();
    let reciprocal: [f64; N] = core::array::from_fn(|i| 1.0 / l[(i, i)]);
    for column in b.as_mut_slice().chunks_exact_mut(N) {
        // L y = b, then Lᵀ x = y; only the lower triangle of `l` is read.
        for i in 0..N {
            let mut sum = column[i];
            for k in 0..i {
                sum -= l[(i, k)] * column[k];
            }
            column[i] = sum * reciprocal[i];
        }
        for i in (0..N).rev() {
            let mut sum = column[i];
            for k in i + 1..N {
                sum -= l[(k, i)] * column[k];
            }
            column[i] = sum * reciprocal[i];
        }
    }
}

/// The inverse of a symmetric positive definite matrix D (only its lower triangle is read), by
/// its Cholesky factor D = L Lᵀ: W = L⁻¹ by forward substitution, then D⁻¹ = Wᵀ W. About N³/2
/// multiply-adds, no divisions but the N reciprocals of the pivots; `None` when a pivot is not
/// positive and finite (D not positive definite, or not finite).
// The index ranges are the triangles of the formulas; iterator chains would hide them.
#[allow(clippy::needless_range_loop)]
pub fn spd_inverse<const N: usize>(d: &Matrix<N, N>) -> Option<Matrix<N, N>> {
    // Row-major lower triangles: row i of L (and of W) is contiguous for the inner products.
    let mut l = [[0.0_f64; N]; N];
    let mut reciprocal = [0.0_f64; N];
    for j in 0..N {
        let mut pivot = d[(j, j)];
        for k in 0..j {
            pivot -= l[j][k] * l[j][k];
        }
        if !(pivot.is_finite() && pivot > 0.0) {
            return None;
        }
        let ljj = libm::sqrt(pivot);
        reciprocal[j] = 1.0 / ljj;
        l[j][j] = ljj;
        for i in j + 1..N {
            let mut sum = d[(i, j)];
            for k in 0..j {
                sum -= l[i][k] * l[j][k];
            }
            l[i][j] = sum * reciprocal[j];
        }
    }
    // W = L⁻¹, lower: W_ii = 1/L_ii, W_ij = −(Σ_{j≤k<i} L_ik W_kj)/L_ii.
    let mut w = [[0.0_f64; N]; N];
    for i in 0..N {
        w[i][i] = reciprocal[i];
        for j in 0..i {
            let mut sum = 0.0;
            for k in j..i {
                sum += l[i][k] * w[k][j];
            }
            w[i][j] = -sum * reciprocal[i];
        }
    }
    // (Wᵀ W)_ij = Σ_{k ≥ max(i, j)} W_ki W_kj, symmetric.
    let mut inverse = Matrix::<N, N>::zeros();
    for j in 0..N {
        for i in j..N {
            let mut sum = 0.0;
            for row in &w[i..] {
                sum += row[i] * row[j];
            }
            inverse[(i, j)] = sum;
            inverse[(j, i)] = sum;
        }
    }
    Some(inverse)
}

/// Whether every eigenvalue of `a` lies strictly inside the unit circle, decided by repeated
/// squaring: ρ(A) < 1 exactly when A^k → 0, and A^(2^m) reaches that limit (or diverges) within
/// 64 squarings for any spectral radius farther than about 1e-17 from 1. Unlike a test on the
/// characteristic polynomial, this stays reliable when the 2N eigenvalues cluster near 1, as they
/// do for a fast sample rate (h = 1 ms gives |z| ≈ 1 − ωh for every joint).
pub fn is_schur_stable<const N: usize>(a: &Block2<N>) -> bool {
    if !a.is_finite() {
        return false;
    }
    let mut power = *a;
    for _ in 0..64 {
        let norm = power.norm_inf();
        if !norm.is_finite() || norm > 1e100 {
            return false;
        }
        if norm < 1e-30 {
            return true;
        }
        power = power.mul(&power);
    }
    false
}

/// e^{A h} and ∫₀ʰ e^{A s} ds, by a Taylor series on h/2^s followed by s doublings
/// (Φ(2τ) = Φ(τ)², Γ(2τ) = (I + Φ(τ)) Γ(τ)).
pub fn exp_and_integral<const N: usize>(a: &Block2<N>, h: f64) -> (Block2<N>, Block2<N>) {
    let norm = a.norm_inf() * h.abs();
    let mut squarings = 0u32;
    let mut tau = h;
    while norm / f64::from(1u32 << squarings.min(30)) > 0.5 && squarings < 60 {
        squarings += 1;
        tau *= 0.5;
    }
    let a_tau = a.scale(tau);
    let mut term = Block2::identity();
    let mut phi = Block2::zeros();
    let mut gamma = Block2::zeros();
    // ‖Aτ‖ ≤ 1/2, so 20 terms bring the truncation below 2^-20/20! ≈ 4e-25.
    for k in 0..20 {
        phi = phi.add(&term);
        gamma = gamma.add(&term.scale(tau / f64::from(k + 1)));
        term = term.mul(&a_tau).scale(1.0 / f64::from(k + 1));
    }
    for _ in 0..squarings {
        gamma = Block2::identity().add(&phi).mul(&gamma);
        phi = phi.mul(&phi);
    }
    (phi, gamma)
}

/// Eigenvalues and eigenvectors (columns) of a symmetric matrix by cyclic Jacobi rotations: a
/// fixed maximum of sweeps, no allocation, no failure (a non-finite input gives non-finite
/// output).
pub fn jacobi_eigen<const N: usize>(m: &Matrix<N, N>) -> (Vector<N>, Matrix<N, N>) {
    let mut a = (m + m.transpose()) * 0.5;
    let mut v = Matrix::<N, N>::identity();
    let scale = a.iter().fold(0.0_f64, |s, x| s + x * x);
    for _sweep in 0..50 {
        let mut off = 0.0;
        for p in 0..N {
            for q in (p + 1)..N {
                off += a[(p, q)] * a[(p, q)];
            }
        }
        // Relative 1e-12 in norm: round-off keeps the off-diagonal part from shrinking further.
        if off.is_nan() || off <= 1e-24 * scale {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + libm::sqrt(theta * theta + 1.0));
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / libm::sqrt(t * t + 1.0);
                let s = t * c;
                for k in 0..N {
                    let akp = a[(k, p)];
                    let akq = a[(k, q)];
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..N {
                    let apk = a[(p, k)];
                    let aqk = a[(q, k)];
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..N {
                    let vkp = v[(k, p)];
                    let vkq = v[(k, q)];
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    (a.diagonal(), v)
}

/// The smallest eigenvalue of a symmetric matrix and a unit eigenvector of it.
pub fn min_eigen<const N: usize>(m: &Matrix<N, N>) -> (f64, Vector<N>) {
    let (values, vectors) = jacobi_eigen(m);
    let mut best = 0;
    for i in 1..N {
        if values[i] < values[best] {
            best = i;
        }
    }
    if N == 0 {
        return (f64::INFINITY, Vector::zeros());
    }
    (values[best], vectors.column(best).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(k1: f64, k2: f64) -> Block2<1> {
        Block2::companion(&Matrix::<1, 1>::new(k1), &Matrix::<1, 1>::new(k2))
    }

    fn dense(b: &Block2<1>) -> nalgebra::Matrix2<f64> {
        nalgebra::Matrix2::new(b.b11[0], b.b12[0], b.b21[0], b.b22[0])
    }

    #[test]
    fn exponential_and_integral_match_sylvester_closed_form() {
        // s² + 3s + 2 = (s + 1)(s + 2): eigenvalues a = −1, b = −2.
        let acl = scalar(-2.0, -3.0);
        let a_m = dense(&acl);
        let (a, b) = (-1.0_f64, -2.0_f64);
        let i = nalgebra::Matrix2::identity();
        for h in [1e-3, 0.1, 1.0, 7.5] {
            let (phi, gamma) = exp_and_integral(&acl, h);
            let pa = (a_m - i * b) / (a - b);
            let pb = (a_m - i * a) / (b - a);
            let exp = pa * (a * h).exp() + pb * (b * h).exp();
            let int = pa * (((a * h).exp() - 1.0) / a) + pb * (((b * h).exp() - 1.0) / b);
            assert!(
                (dense(&phi) - exp).norm() < 1e-13 * (1.0 + exp.norm()),
                "h = {h}"
            );
            assert!(
                (dense(&gamma) - int).norm() < 1e-13 * (1.0 + int.norm()),
                "h = {h}"
            );
        }
    }

    #[test]
    fn cholesky_solve_in_place_matches_nalgebra() {
        let h = Matrix::<4, 9>::from_fn(|i, j| ((3 * i + 7 * j) % 11) as f64 / 3.0 - 1.5);
        let d = h * h.transpose() + Matrix::<4, 4>::identity() * 0.1;
        let factor = d.cholesky().unwrap();
        let mut x = h;
        cholesky_solve_in_place(&factor, &mut x);
        let expected = factor.solve(&h);
        assert!((x - expected).norm() <= 1e-13 * expected.norm());
        assert!((d * x - h).norm() <= 1e-12 * h.norm());
    }

    #[test]
    fn spd_inverse_inverts_and_refuses_what_is_not_positive_definite() {
        let h = Matrix::<5, 9>::from_fn(|i, j| ((3 * i + 7 * j) % 11) as f64 / 3.0 - 1.5);
        let d = h * h.transpose() + Matrix::<5, 5>::identity() * 0.1;
        let inverse = spd_inverse(&d).unwrap();
        let reference = d.try_inverse().unwrap();
        assert!((inverse - reference).norm() <= 1e-12 * reference.norm());
        assert!((d * inverse - Matrix::<5, 5>::identity()).norm() <= 1e-12);
        assert_eq!(inverse, inverse.transpose());
        // Indefinite (eigenvalues 3 and −1), singular, and not finite.
        assert!(spd_inverse(&Matrix::<2, 2>::new(1.0, 2.0, 2.0, 1.0)).is_none());
        assert!(spd_inverse(&Matrix::<2, 2>::new(1.0, 1.0, 1.0, 1.0)).is_none());
        assert!(spd_inverse(&Matrix::<2, 2>::new(f64::NAN, 0.0, 0.0, 1.0)).is_none());
        assert!(spd_inverse(&Matrix::<0, 0>::zeros()).is_some());
    }

    #[test]
    fn jacobi_matches_a_known_spectrum() {
        // Eigenvalues of [[2,1,0],[1,2,0],[0,0,5]] are 1, 3, 5.
        let m = Matrix::<3, 3>::new(2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 5.0);
        let (mut values, vectors) = jacobi_eigen(&m);
        let reconstructed = vectors * Matrix::<3, 3>::from_diagonal(&values) * vectors.transpose();
        assert!((reconstructed - m).norm() < 1e-12);
        values.as_mut_slice().sort_by(f64::total_cmp);
        assert!((values - Vector::<3>::new(1.0, 3.0, 5.0)).norm() < 1e-12);
        let (lmin, v) = min_eigen(&m);
        assert!((lmin - 1.0).abs() < 1e-12);
        assert!((m * v - v * lmin).norm() < 1e-12);
    }
}
