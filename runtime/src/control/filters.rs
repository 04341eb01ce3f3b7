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

use crate::control::gains::Gains;
use crate::linalg::{self, Block2};
use crate::manipulator::Matrix;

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
        Some(Self {
            ad,
            bd_top: gamma.b12,
            bd_bottom: gamma.b22,
            period: h,
        })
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
        Some(Self {
            ad,
            bd_top: g_top,
            bd_bottom: g_bottom,
            period: h,
        })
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
        let (p1, w1) = self.ad.apply(p, w);
        (p1 + self.bd_top * input, w1 + self.bd_bottom * input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manipulator::Vector;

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
