//! The LTI filter H: ṗ = w, ẇ = K1 p + K2 w + input (state [p; w] = 2N×C, input N×C), in
//! continuous time and discretized exactly under a zero-order hold.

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
