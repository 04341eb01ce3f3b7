//! 2N×2N matrices stored as 2×2 blocks of N×N matrices.
//!
//! Stable Rust cannot size a matrix by `2 * N` in generic code, and every closed-loop matrix of the
//! controllers (Acl = [[0, I], [K1, K2]], its exponential, its integral) has this block shape, so
//! they are kept as four N×N blocks.

use crate::manipulator::Matrix;

/// Largest number of joints for which the characteristic polynomial of a 2N×2N block matrix can
/// be formed (its coefficients live in a fixed-size array).
pub const MAX_DOF: usize = 16;
/// Largest degree of a characteristic polynomial: 2·[`MAX_DOF`].
pub const MAX_ORDER: usize = 2 * MAX_DOF;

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

/// Coefficients c₀…c₂ₙ (ascending powers) of det(sI − A) by the Faddeev–LeVerrier recursion, or
/// `None` when 2N exceeds [`MAX_ORDER`]. Only entries `0..=2N` are meaningful; c₂ₙ = 1.
pub fn characteristic_polynomial<const N: usize>(a: &Block2<N>) -> Option<[f64; MAX_ORDER + 1]> {
    let n = 2 * N;
    if n > MAX_ORDER {
        return None;
    }
    let mut c = [0.0; MAX_ORDER + 1];
    c[n] = 1.0;
    let mut m = Block2::<N>::zeros();
    for k in 1..=n {
        // M_k = A M_{k−1} + c_{n−k+1} I, c_{n−k} = −tr(A M_k)/k.
        m = a.mul(&m).add(&Block2::identity().scale(c[n - k + 1]));
        c[n - k] = -a.mul(&m).trace() / k as f64;
    }
    Some(c)
}

/// Routh–Hurwitz test: whether every root of Σ cₖ sᵏ (ascending coefficients, degree `degree`,
/// leading coefficient positive) has a strictly negative real part. A first-column entry of the
/// Routh array that is zero (to 1e-12 relative to its row) means a root on or right of the
/// imaginary axis, hence "not Hurwitz".
pub fn is_hurwitz_polynomial(coefficients: &[f64], degree: usize) -> bool {
    if degree == 0 {
        return true;
    }
    if degree > MAX_ORDER || coefficients.len() <= degree {
        return false;
    }
    let width = MAX_ORDER / 2 + 2;
    let mut upper = [0.0; MAX_ORDER / 2 + 2];
    let mut lower = [0.0; MAX_ORDER / 2 + 2];
    // Descending coefficients a_i = c_{degree−i}; row 0 holds a0, a2, …; row 1 holds a1, a3, ….
    for i in 0..=degree {
        let a = coefficients[degree - i];
        if !a.is_finite() {
            return false;
        }
        if i % 2 == 0 {
            upper[i / 2] = a;
        } else {
            lower[i / 2] = a;
        }
    }
    if upper[0] <= 0.0 {
        return false;
    }
    for _ in 1..=degree {
        let row_scale = lower
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        if lower[0] <= 1e-12 * row_scale {
            return false;
        }
        let mut next = [0.0; MAX_ORDER / 2 + 2];
        for j in 0..width - 1 {
            next[j] = (lower[0] * upper[j + 1] - upper[0] * lower[j + 1]) / lower[0];
        }
        upper = lower;
        lower = next;
    }
    true
}

/// Schur–Cohn test: whether every root of Σ cₖ zᵏ (ascending coefficients, degree `degree`) lies
/// strictly inside the unit circle: p is Schur stable iff |c₀| < |cₙ| and the reduced polynomial
/// (cₙ p(z) − c₀ p*(z))/z of degree n − 1 is Schur stable, p*(z) = zⁿ p(1/z) the reversed one.
pub fn is_schur_polynomial(coefficients: &[f64], degree: usize) -> bool {
    if degree > MAX_ORDER || coefficients.len() <= degree {
        return false;
    }
    let mut a = [0.0; MAX_ORDER + 1];
    a[..=degree].copy_from_slice(&coefficients[..=degree]);
    if !a.iter().all(|x| x.is_finite()) {
        return false;
    }
    let mut n = degree;
    while n > 0 {
        let (lead, constant) = (a[n], a[0]);
        if constant.abs() >= lead.abs() * (1.0 - 1e-12) {
            return false;
        }
        let mut reduced = [0.0; MAX_ORDER + 1];
        for i in 1..=n {
            reduced[i - 1] = lead * a[i] - constant * a[n - i];
        }
        n -= 1;
        // Rescale so repeated products neither overflow nor underflow.
        let scale = reduced[..=n].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if !(scale > 0.0 && scale.is_finite()) {
            return false;
        }
        for (dst, src) in a.iter_mut().zip(reduced.iter()) {
            *dst = src / scale;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manipulator::Matrix;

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
    fn characteristic_polynomial_of_the_paper_loop() {
        let k = Matrix::<2, 2>::identity() * -2.0;
        let c = characteristic_polynomial(&Block2::companion(&k, &k)).unwrap();
        // (s² + 2s + 2)² = s⁴ + 4s³ + 8s² + 8s + 4.
        for (got, want) in c[..5].iter().zip([4.0, 8.0, 8.0, 4.0, 1.0]) {
            assert!((got - want).abs() < 1e-12, "{:?}", &c[..5]);
        }
    }

    #[test]
    fn routh_hurwitz_decides_stability() {
        assert!(is_hurwitz_polynomial(&[4.0, 8.0, 8.0, 4.0, 1.0], 4));
        assert!(is_hurwitz_polynomial(&[2.0, 3.0, 1.0], 2));
        // s² − s + 2: right half plane; s² + 1: on the imaginary axis; s³ + s² + s + 1 = (s + 1)(s² + 1).
        assert!(!is_hurwitz_polynomial(&[2.0, -1.0, 1.0], 2));
        assert!(!is_hurwitz_polynomial(&[1.0, 0.0, 1.0], 2));
        assert!(!is_hurwitz_polynomial(&[1.0, 1.0, 1.0, 1.0], 3));
        // (s + 1)³ is Hurwitz, (s − 0.1)(s + 1)² is not.
        assert!(is_hurwitz_polynomial(&[1.0, 3.0, 3.0, 1.0], 3));
        assert!(!is_hurwitz_polynomial(&[-0.1, 0.8, 1.9, 1.0], 3));
        assert!(!is_hurwitz_polynomial(&[f64::NAN, 1.0, 1.0], 2));
    }

    #[test]
    fn schur_cohn_decides_stability() {
        // (z − 0.9)², (z − 0.5)(z + 0.7) inside; (z − 1.1)(z − 0.5) outside; z² + 1 on the circle.
        assert!(is_schur_polynomial(&[0.81, -1.8, 1.0], 2));
        assert!(is_schur_polynomial(&[-0.35, 0.2, 1.0], 2));
        assert!(!is_schur_polynomial(&[0.55, -1.6, 1.0], 2));
        assert!(!is_schur_polynomial(&[1.0, 0.0, 1.0], 2));
        // Degree 4: (z² − 1.8z + 0.81)(z² + 0.25) inside, (z² − 1.8z + 0.81)(z² + 1.21) not.
        let mul = |p: [f64; 3], q: [f64; 3]| {
            let mut r = [0.0; 5];
            for i in 0..3 {
                for j in 0..3 {
                    r[i + j] += p[i] * q[j];
                }
            }
            r
        };
        assert!(is_schur_polynomial(
            &mul([0.81, -1.8, 1.0], [0.25, 0.0, 1.0]),
            4
        ));
        assert!(!is_schur_polynomial(
            &mul([0.81, -1.8, 1.0], [1.21, 0.0, 1.0]),
            4
        ));
    }
}
