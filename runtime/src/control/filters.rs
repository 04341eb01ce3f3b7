//! The LTI filter H: ṗ = w, ẇ = K1 p + K2 w + input (state [p; w] = 2N×C, input N×C), in
//! continuous time and discretized exactly.
//!
//! Two discretizations at period h, both exact for what they describe:
//! - [`DiscreteFilter::new`]: the continuous filter with its input held (zero-order hold):
//!   Ad = e^{Acl h}, Bd = ∫₀ʰ e^{Acl s} ds · B.
//! - [`DiscreteFilter::sampled_loop`]: the double integrator under a zero-order hold with the
//!   feedback u = K x_k + input_k also held, i.e. the closed loop a sampled-data controller actually
//!   produces: Ad = e^{Ah} + Γ K, Bd = Γ, e^{Ah} = [[I, hI], [0, I]], Γ = [h²/2 I; h I]. A sampled
//!   controller whose filters model its own loop this way sees no O(h) mismatch between the
//!   filters and the plant it drives.
//!
//! With diagonal K1 and K2 (e.g. [`Gains::decoupled`]) every block of Ad and Bd is diagonal, so
//! each joint is its own 2×2 filter; [`DiscreteFilter::step`] then takes 3 multiply-adds per
//! state entry instead of 3N (the regressor filter χ is 2N×P). Any other gain uses the dense
//! blocks.

use crate::control::gains::Gains;
use crate::linalg::{self, Block2};
use crate::manipulator::{Matrix, Vector};

/// Continuous-time derivative of the filter state: (ṗ, ẇ) = (w, K1 p + K2 w + input).
pub fn derivative<const N: usize, const C: usize>(
    gains: &Gains<N>,
    p: &Matrix<N, C>,
    w: &Matrix<N, C>,
    input: &Matrix<N, C>,
) -> (Matrix<N, C>, Matrix<N, C>) {
    (*w, gains.k1() * p + gains.k2() * w + input)
}

/// The filter sampled at period h with the input held over each period:
/// [p; w]ₖ₊₁ = Ad [p; w]ₖ + Bd inputₖ, Ad = e^{Acl h}, Bd = ∫₀ʰ e^{Acl s} ds · B, B = [0; I].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteFilter<const N: usize> {
    ad: Block2<N>,
    bd_top: Matrix<N, N>,
    bd_bottom: Matrix<N, N>,
    period: f64,
    /// The same Ad and Bd per joint, when all their blocks are diagonal.
    decoupled: Option<PerJoint<N>>,
}

/// Columns per block of the per-joint update: a block of N×8 state entries is contiguous, and so
/// are its coefficients, so the update vectorizes without shuffles whatever N.
const BLOCK_COLUMNS: usize = 8;

/// Joint i's 2×2 filter: [p; w]ᵢ ← [[a11 a12]; [a21 a22]]ᵢ [p; w]ᵢ + [b1; b2]ᵢ inputᵢ. Each
/// coefficient column is repeated over [`BLOCK_COLUMNS`] columns, so that a block of the state
/// and its coefficients are contiguous arrays of the same shape (the update then vectorizes).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PerJoint<const N: usize> {
    a11: Matrix<N, BLOCK_COLUMNS>,
    a12: Matrix<N, BLOCK_COLUMNS>,
    a21: Matrix<N, BLOCK_COLUMNS>,
    a22: Matrix<N, BLOCK_COLUMNS>,
    b1: Matrix<N, BLOCK_COLUMNS>,
    b2: Matrix<N, BLOCK_COLUMNS>,
}

impl<const N: usize> PerJoint<N> {
    /// The diagonals of Ad's blocks and of Bd, or `None` when an off-diagonal entry is not 0.
    fn of(ad: &Block2<N>, bd_top: &Matrix<N, N>, bd_bottom: &Matrix<N, N>) -> Option<Self> {
        let blocks = [&ad.b11, &ad.b12, &ad.b21, &ad.b22, bd_top, bd_bottom];
        let diagonal = |m: &Matrix<N, N>| {
            m.iter()
                .enumerate()
                .all(|(k, &x)| k % (N + 1) == 0 || x == 0.0)
        };
        if !blocks.iter().all(|m| diagonal(m)) {
            return None;
        }
        let diag = |m: &Matrix<N, N>| Matrix::from_fn(|i, _| m[(i, i)]);
        Some(Self {
            a11: diag(&ad.b11),
            a12: diag(&ad.b12),
            a21: diag(&ad.b21),
            a22: diag(&ad.b22),
            b1: diag(bd_top),
            b2: diag(bd_bottom),
        })
    }
}

impl<const N: usize> DiscreteFilter<N> {
    /// Exact zero-order-hold discretization of the filter of `gains` at period `h` (> 0, finite);
    /// `None` otherwise.
    pub fn new(gains: &Gains<N>, h: f64) -> Option<Self> {
        if !(h.is_finite() && h > 0.0) {
            return None;
        }
        let (ad, gamma) = linalg::exp_and_integral(&gains.closed_loop(), h);
        if !(ad.is_finite() && gamma.is_finite()) {
            return None;
        }
        Some(Self::from_parts(ad, gamma.b12, gamma.b22, h))
    }

    /// The closed loop of the double integrator sampled at period `h` (> 0, finite) with the
    /// feedback u = K x_k + input_k held over each period (see the module docs); `None` for an
    /// invalid period or when that sampled loop is not stable (an eigenvalue of Ad on or outside
    /// the unit circle: h too long for K).
    pub fn sampled_loop(gains: &Gains<N>, h: f64) -> Option<Self> {
        if !(h.is_finite() && h > 0.0) {
            return None;
        }
        let i = Matrix::<N, N>::identity();
        let (g_top, g_bottom) = (i * (0.5 * h * h), i * h);
        let ad = Block2 {
            b11: i + g_top * gains.k1(),
            b12: i * h + g_top * gains.k2(),
            b21: g_bottom * gains.k1(),
            b22: i + g_bottom * gains.k2(),
        };
        if !linalg::is_schur_stable(&ad) {
            return None;
        }
        Some(Self::from_parts(ad, g_top, g_bottom, h))
    }

    fn from_parts(ad: Block2<N>, bd_top: Matrix<N, N>, bd_bottom: Matrix<N, N>, h: f64) -> Self {
        Self {
            decoupled: PerJoint::of(&ad, &bd_top, &bd_bottom),
            ad,
            bd_top,
            bd_bottom,
            period: h,
        }
    }

    /// Whether the per-joint path is in use (every block of Ad and Bd diagonal).
    pub fn is_decoupled(&self) -> bool {
        self.decoupled.is_some()
    }

    /// The sample period h.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Ad = e^{Acl h}.
    pub fn ad(&self) -> &Block2<N> {
        &self.ad
    }

    /// Bd = ∫₀ʰ e^{Acl s} ds · B as its two N×N halves (position rows, velocity rows).
    pub fn bd(&self) -> (&Matrix<N, N>, &Matrix<N, N>) {
        (&self.bd_top, &self.bd_bottom)
    }

    /// One period: the state after h with `input` held.
    pub fn step<const C: usize>(
        &self,
        p: &Matrix<N, C>,
        w: &Matrix<N, C>,
        input: &Matrix<N, C>,
    ) -> (Matrix<N, C>, Matrix<N, C>) {
        let (mut p1, mut w1) = (*p, *w);
        self.step_in_place(&mut p1, &mut w1, input);
        (p1, w1)
    }

    /// One period in place: (p, w) ← the state after h with `input` held. Each column of the
    /// state only depends on the same column, so no N×C temporary is needed.
    pub fn step_in_place<const C: usize>(
        &self,
        p: &mut Matrix<N, C>,
        w: &mut Matrix<N, C>,
        input: &Matrix<N, C>,
    ) {
        if N == 0 {
            return; // nothing to do, and the slices below are chunked by N
        }
        match &self.decoupled {
            Some(d) => {
                let block = N * BLOCK_COLUMNS;
                let blocks = p
                    .as_mut_slice()
                    .chunks_mut(block)
                    .zip(w.as_mut_slice().chunks_mut(block))
                    .zip(input.as_slice().chunks(block));
                for ((pb, wb), ub) in blocks {
                    // The last block may hold fewer columns; every slice is cut to its length.
                    let n = pb.len();
                    let (wb, ub) = (&mut wb[..n], &ub[..n]);
                    let (a11, a12) = (&d.a11.as_slice()[..n], &d.a12.as_slice()[..n]);
                    let (a21, a22) = (&d.a21.as_slice()[..n], &d.a22.as_slice()[..n]);
                    let (b1, b2) = (&d.b1.as_slice()[..n], &d.b2.as_slice()[..n]);
                    for k in 0..n {
                        let (pk, wk, uk) = (pb[k], wb[k], ub[k]);
                        pb[k] = a11[k] * pk + a12[k] * wk + b1[k] * uk;
                        wb[k] = a21[k] * pk + a22[k] * wk + b2[k] * uk;
                    }
                }
            }
            None => {
                let ad = &self.ad;
                let columns = p
                    .as_mut_slice()
                    .chunks_exact_mut(N)
                    .zip(w.as_mut_slice().chunks_exact_mut(N))
                    .zip(input.as_slice().chunks_exact(N));
                for ((pc, wc), uc) in columns {
                    let (pj, wj) = (
                        Vector::<N>::from_column_slice(pc),
                        Vector::from_column_slice(wc),
                    );
                    let uj = Vector::<N>::from_column_slice(uc);
                    let p1 = ad.b11 * pj + ad.b12 * wj + self.bd_top * uj;
                    let w1 = ad.b21 * pj + ad.b22 * wj + self.bd_bottom * uj;
                    pc.copy_from_slice(p1.as_slice());
                    wc.copy_from_slice(w1.as_slice());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> Gains<2> {
        Gains::new(
            Matrix::<2, 2>::new(-2.0, 0.5, 0.3, -3.0),
            Matrix::<2, 2>::new(-2.5, 0.2, -0.1, -1.5),
        )
        .unwrap()
    }

    /// RK4 with 2000 substeps of ẋ = f(x) over h.
    fn rk4(
        f: impl Fn(&(Vector<2>, Vector<2>)) -> (Vector<2>, Vector<2>),
        x: (Vector<2>, Vector<2>),
        h: f64,
    ) -> (Vector<2>, Vector<2>) {
        let n = 2000;
        let dt = h / f64::from(n);
        let mut x = x;
        let add = |a: &(Vector<2>, Vector<2>), k: &(Vector<2>, Vector<2>), s: f64| {
            (a.0 + k.0 * s, a.1 + k.1 * s)
        };
        for _ in 0..n {
            let k1 = f(&x);
            let k2 = f(&add(&x, &k1, dt / 2.0));
            let k3 = f(&add(&x, &k2, dt / 2.0));
            let k4 = f(&add(&x, &k3, dt));
            x.0 += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (dt / 6.0);
            x.1 += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (dt / 6.0);
        }
        x
    }

    /// Diagonal but unequal gains take the per-joint path; it must equal the dense blocks.
    #[test]
    fn per_joint_step_equals_the_dense_step() {
        let k1 = Matrix::<3, 3>::from_diagonal(&nalgebra::Vector3::new(-4.0, -9.0, -2.5));
        let k2 = Matrix::<3, 3>::from_diagonal(&nalgebra::Vector3::new(-3.0, -1.5, -4.0));
        let g = Gains::new(k1, k2).unwrap();
        let p = Matrix::<3, 4>::from_fn(|i, j| ((5 * i + 3 * j) % 7) as f64 - 3.0);
        let w = Matrix::<3, 4>::from_fn(|i, j| ((2 * i + 5 * j) % 9) as f64 * 0.5 - 2.0);
        let input = Matrix::<3, 4>::from_fn(|i, j| ((i + 4 * j) % 5) as f64 - 1.5);
        for h in [1e-3, 0.05] {
            for fast in [
                DiscreteFilter::new(&g, h),
                DiscreteFilter::sampled_loop(&g, h),
            ] {
                let fast = fast.unwrap();
                assert!(fast.is_decoupled());
                let dense = DiscreteFilter {
                    decoupled: None,
                    ..fast
                };
                let (pf, wf) = fast.step(&p, &w, &input);
                let (pd, wd) = dense.step(&p, &w, &input);
                assert!((pf - pd).norm() <= 1e-14 * pd.norm(), "h = {h}");
                assert!((wf - wd).norm() <= 1e-14 * wd.norm(), "h = {h}");
            }
        }
        assert!(!DiscreteFilter::new(&gains(), 1e-3).unwrap().is_decoupled());
    }

    #[test]
    fn held_input_discretization_matches_integration() {
        let g = gains();
        let (p, w, input) = (
            Vector::<2>::new(0.3, -0.7),
            Vector::<2>::new(1.1, 0.4),
            Vector::<2>::new(-2.0, 5.0),
        );
        for h in [1e-3, 0.05, 0.4] {
            let f = DiscreteFilter::new(&g, h).unwrap();
            let (p1, w1) = f.step(&p, &w, &input);
            let reference = rk4(|x| derivative(&g, &x.0, &x.1, &input), (p, w), h);
            assert!((p1 - reference.0).norm() < 1e-12, "h = {h}");
            assert!((w1 - reference.1).norm() < 1e-12, "h = {h}");
        }
    }

    #[test]
    fn sampled_loop_matches_the_held_feedback_double_integrator() {
        let g = gains();
        let (p, w, input) = (
            Vector::<2>::new(0.3, -0.7),
            Vector::<2>::new(1.1, 0.4),
            Vector::<2>::new(-2.0, 5.0),
        );
        let h = 0.02;
        let f = DiscreteFilter::sampled_loop(&g, h).unwrap();
        let (p1, w1) = f.step(&p, &w, &input);
        let u = g.feedback(&p, &w) + input;
        let reference = rk4(|x| (x.1, u), (p, w), h);
        assert!((p1 - reference.0).norm() < 1e-12);
        assert!((w1 - reference.1).norm() < 1e-12);
    }

    /// Seven joints at 1 kHz put all 14 eigenvalues within 1e-2 of 1, where a test on the
    /// characteristic polynomial loses its accuracy; the loop is stable and must be accepted.
    #[test]
    fn sampled_loop_of_seven_joints_at_one_kilohertz_is_accepted() {
        let g = Gains::<7>::decoupled(5.0, 1.0).unwrap();
        for h in [1e-4, 1e-3, 4e-3] {
            assert!(DiscreteFilter::sampled_loop(&g, h).is_some(), "h = {h}");
        }
        // One joint's loop at h = 1 s is [[−11.5, −4], [−25, −9]]: trace −20.5, unstable.
        assert!(DiscreteFilter::sampled_loop(&g, 1.0).is_none());
    }

    #[test]
    fn sampled_loop_is_refused_when_the_period_is_too_long() {
        let g = Gains::<2>::decoupled(1.0, 1.0).unwrap();
        assert!(DiscreteFilter::sampled_loop(&g, 1e-3).is_some());
        assert!(DiscreteFilter::sampled_loop(&g, 0.5).is_some());
        // K = [−1, −2] per joint: compare with the spectral radius of one joint's dense 2×2
        // sampled loop [[1 − h²/2, h − h²], [−h, 1 − 2h]].
        for h in [1.5, 1.9, 2.1, 3.0] {
            let a = nalgebra::Matrix2::new(1.0 - 0.5 * h * h, h - h * h, -h, 1.0 - 2.0 * h);
            let radius = a
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            assert_eq!(
                DiscreteFilter::sampled_loop(&g, h).is_some(),
                radius < 1.0,
                "h = {h}, spectral radius {radius}"
            );
        }
        assert!(DiscreteFilter::sampled_loop(&g, f64::NAN).is_none());
        assert!(DiscreteFilter::new(&g, 0.0).is_none());
    }
}
