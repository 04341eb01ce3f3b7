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
