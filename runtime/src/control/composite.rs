//! Composite adaptive control (Slotine and Li, "Composite adaptive control of robot
//! manipulators", Automatica 1989): the Slotine–Li tracking law driven by the sliding error s
//! and by a filtered prediction error of the torque.
//!
//! Torque: Slotine–Li's tracking term ([`slotine_li::tracking`]),
//! τ = Y(q, q̇, q̇r, q̈r)λ̂ + known − K_D s.
//!
//! Prediction without q̈. Lagrange's equation in momentum form, p = D(q)q̇:
//! τ = ṗ − Ḋq̇ + C(q,q̇) + g(q) (C the Coriolis vector with friction), each term linear in λ:
//! p = Ψ̃_D(q,q̇)λ + D̃q̇; Ḋq̇ from a central difference of that map along q̇ (q ± εq̇ with
//! ‖εq̇‖∞ = [`CompositeConfig::difference_step`]); C + g = `regressor(q, q̇, 0)`λ + `known(q, q̇, 0)`.
//! Through the low-pass f = a/(s + a), f∗ṗ = a(p − f∗p) when the filter of p starts at p(0), so
//! f∗τ = W_f λ + k_f with W_f = a(Ψ_p − f∗Ψ_p) + f∗(−Ψ_Ḋ + Ψ_Cg), all computable from q, q̇, τ.
//! Prediction error e = (W_f λ̂ − (f∗τ − k_f))/m, m² = 1 + ν‖W_f‖²_F, W̄ = W_f/m.
//!
//! Estimators ([`Estimator`]):
//! - gradient: dλ̂/dt = −Γ(Yᵀs + γ_p W̄ᵀe);
//! - least squares with bounded-gain forgetting: dλ̂/dt = −G(Yᵀs + W̄ᵀe),
//!   dG/dt = β(t)G − G W̄ᵀW̄ G, β(t) = β0(1 − tr G / k0) clamped at ≥ 0, G(0) = g0·Γ (so G stays
//!   bounded by tr G ≤ k0 and keeps adapting when excitation returns).
//!
//! The tracking configuration's [`Update`](crate::control::normalized::Update) applies to the
//! tracking term: with [`Update::Normalized`](crate::control::normalized::Update::Normalized), s
//! in Yᵀs becomes the normalized w = (D̂ + YΓYᵀ/ω_a²)⁻¹D̂s (G in place of Γ for least squares),
//! so the adaptation stiffness of the tracking error stays below ω_a.
//!
//! Sampled form: the torque with λ̂_k is held over the period; the first-order filters advance
//! by their exact ZOH discretization (α = e^{−ah}); G by the information form
//! G⁺ = (G⁻¹ + hW̄ᵀW̄)⁻¹ = G − GW̄ᵀ(I/h + W̄GW̄ᵀ)⁻¹W̄G (an N×N solve), scaled by (1 + hβ);
//! λ̂_{k+1} = λ̂_k − hG⁺(Yᵀs + W̄ᵀe), through
//! [`Modifications::sampled_update`](crate::control::robust::Modifications::sampled_update).

use crate::control::gains::Gains;
use crate::control::law::{
    ConfigError, ContinuousLaw, DesiredMotion, Discretization, LawState, SampledLaw,
};
use crate::control::normalized::diagonal_gain_times_transpose;
use crate::control::slotine_li::{self, SlotineLiConfig, Tracking};
use crate::control::{self as ctl, ControlOutput};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// The estimator of the prediction term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Estimator {
    /// Normalized gradient: Γ from the tracking configuration, prediction weight γ_p.
    Gradient {
        /// γ_p ≥ 0.
        prediction_weight: f64,
    },
    /// Least squares with bounded-gain forgetting (G replaces Γ in both terms).
    LeastSquares {
        /// G(0) = g0·Γ (Γ of the tracking configuration), g0 > 0.
        initial_gain: f64,
        /// β0 ≥ 0 (1/s).
        forgetting: f64,
        /// k0 > 0: bound on tr G; forgetting acts only while tr G < k0 (choose k0 > g0·tr Γ).
        max_trace: f64,
    },
}

/// Configuration of [`Composite`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeConfig<const N: usize, const P: usize> {
    /// Λ, K_D, Γ, λ̂(0), reference gains and robust modifications, as for Slotine–Li.
    pub tracking: SlotineLiConfig<N, P>,
    /// Bandwidth a of the prediction filter a/(s + a) (rad/s), > 0.
    pub filter_bandwidth: f64,
    /// ν ≥ 0 of the normalization m² = 1 + ν‖W_f‖².
    pub normalization: f64,
    /// The estimator.
    pub estimator: Estimator,
    /// Largest joint displacement ‖εq̇‖∞ of the central difference for Ḋq̇.
    pub difference_step: f64,
}

impl<const N: usize, const P: usize> CompositeConfig<N, P> {
    /// Composite law over `tracking` with a = 10 rad/s, ν = 1, ε = 1e-5 and `estimator`.
    pub fn new(tracking: SlotineLiConfig<N, P>, estimator: Estimator) -> Self {
        Self {
            tracking,
            filter_bandwidth: 10.0,
            normalization: 1.0,
            estimator,
            difference_step: 1e-5,
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.tracking.validate()?;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        let estimator_ok = match self.estimator {
            Estimator::Gradient { prediction_weight } => non_negative(prediction_weight),
            Estimator::LeastSquares {
                initial_gain,
                forgetting,
                max_trace,
            } => positive(initial_gain) && non_negative(forgetting) && positive(max_trace),
        };
        if estimator_ok
            && positive(self.filter_bandwidth)
            && non_negative(self.normalization)
            && positive(self.difference_step)
        {
            Ok(())
        } else {
            Err(ConfigError::Estimator)
        }
    }

    fn uses_gain_matrix(&self) -> bool {
        matches!(self.estimator, Estimator::LeastSquares { .. })
    }
}

/// The state of a composite controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeState<const N: usize, const P: usize> {
    /// λ̂ (P).
    pub lambda_hat: Vector<P>,
    /// q_d, q̇_d of the paper's reference form (N each).
    pub ref_q: Vector<N>,
    /// q̇_d.
    pub ref_v: Vector<N>,
    /// f∗Ψ_p (N×P), Ψ_p = Ψ̃_D(q, q̇).
    pub momentum_regressor: Matrix<N, P>,
    /// f∗(D̃q̇) (N).
    pub momentum_known: Vector<N>,
    /// f∗(−Ψ_Ḋ + Ψ_Cg) (N×P).
    pub rest_regressor: Matrix<N, P>,
    /// f∗(−k_Ḋ + k_Cg) (N).
    pub rest_known: Vector<N>,
    /// f∗τ (N).
    pub torque: Vector<N>,
    /// G (P×P), least squares only (last in the flat form, which omits it for the gradient
    /// estimator).
    pub gain: Matrix<P, P>,
}

impl<const N: usize, const P: usize> CompositeState<N, P> {
    /// Flat length without G: P + 5N + 2NP.
    pub const LEN_GRADIENT: usize = P + 5 * N + 2 * N * P;
    /// Flat length with G: [`LEN_GRADIENT`](Self::LEN_GRADIENT) + P².
    pub const LEN_LEAST_SQUARES: usize = Self::LEN_GRADIENT + P * P;

    fn zeros() -> Self {
        Self {
            lambda_hat: Vector::zeros(),
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
            momentum_regressor: Matrix::zeros(),
            momentum_known: Vector::zeros(),
            rest_regressor: Matrix::zeros(),
            rest_known: Vector::zeros(),
            torque: Vector::zeros(),
            gain: Matrix::zeros(),
        }
    }
}

/// The flat form: fields in declaration order, G last (cut off by a shorter slice).
impl<const N: usize, const P: usize> LawState<N> for CompositeState<N, P> {
    /// [`LEN_LEAST_SQUARES`](CompositeState::LEN_LEAST_SQUARES).
    const LEN: usize = Self::LEN_LEAST_SQUARES;

    ctl::flat_state!(Self::zeros(); lambda_hat, ref_q, ref_v, momentum_regressor, momentum_known, rest_regressor, rest_known, torque, gain);
}

/// The terms of the prediction equation at one (q, q̇).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictionTerms<const N: usize, const P: usize> {
    /// Ψ_p = Ψ̃_D(q, q̇) (N×P).
    pub momentum_regressor: Matrix<N, P>,
    /// D̃(q)q̇ (N).
    pub momentum_known: Vector<N>,
    /// −Ψ_Ḋ + Ψ_Cg (N×P).
    pub rest_regressor: Matrix<N, P>,
    /// −k_Ḋ + k_Cg (N).
    pub rest_known: Vector<N>,
}

/// Ψ_p, D̃q̇, and the rest of τ = ṗ − Ḋq̇ + C + g at (q, q̇); `step` is ‖εq̇‖∞.
pub fn prediction_terms<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    q: &Vector<N>,
    qd: &Vector<N>,
    step: f64,
) -> PredictionTerms<N, P> {
    let zero = Vector::<N>::zeros();
    let tilde_d = |q: &Vector<N>| model.known(q, &zero, qd) - model.known(q, &zero, &zero);
    let momentum_regressor = model.regressor_mass_times(q, qd);
    let momentum_known = tilde_d(q);
    let mut rest_regressor = model.regressor(q, qd, &zero);
    let mut rest_known = model.known(q, qd, &zero);
    let speed = qd.amax();
    if speed > 0.0 && speed.is_finite() {
        let eps = step / speed;
        let (plus, minus) = (q + qd * eps, q - qd * eps);
        let scale = 1.0 / (2.0 * eps);
        rest_regressor -= (model.regressor_mass_times(&plus, qd)
            - model.regressor_mass_times(&minus, qd))
            * scale;
        rest_known -= (tilde_d(&plus) - tilde_d(&minus)) * scale;
    }
    PredictionTerms {
        momentum_regressor,
        momentum_known,
        rest_regressor,
        rest_known,
    }
}

/// The prediction part of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prediction<const N: usize, const P: usize> {
    /// The prediction terms at (q, q̇).
    terms: PredictionTerms<N, P>,
    /// W̄ = W_f/m (N×P).
    filtered_regressor: Matrix<N, P>,
    /// e = (W_f λ̂ − (f∗τ − k_f))/m (N).
    error: Vector<N>,
}

ctl::law_type!(
    /// The composite law on model `M`: a [`ContinuousLaw`] and a [`SampledLaw`].
    Composite,
    CompositeConfig
);

impl<M, const N: usize, const P: usize> Composite<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// The state at the start of a run from (q0, q̇0): filters of p start at p(0).
    pub fn initial_state(&self, q0: &Vector<N>, qd0: &Vector<N>) -> CompositeState<N, P> {
        let mut s = CompositeState::zeros();
        s.lambda_hat = self.config.tracking.lambda_hat0;
        if ctl::all_finite(q0) && ctl::all_finite(qd0) {
            let t = prediction_terms(&self.model, q0, qd0, self.config.difference_step);
            s.momentum_regressor = t.momentum_regressor;
            s.momentum_known = t.momentum_known;
        }
        if let Estimator::LeastSquares { initial_gain, .. } = self.config.estimator {
            s.gain = Matrix::from_diagonal(&self.config.tracking.gamma) * initial_gain;
        }
        s
    }

    /// The tracking term and the prediction error at (q, q̇) in `state`; `None` for a
    /// non-finite measurement or desired motion.
    fn evaluate(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &CompositeState<N, P>,
    ) -> Option<(Tracking<N, P>, Prediction<N, P>)> {
        let tr = slotine_li::tracking(
            &self.model,
            &self.config.tracking,
            q,
            qd,
            desired,
            &state.lambda_hat,
        )?;
        let terms = prediction_terms(&self.model, q, qd, self.config.difference_step);
        let a = self.config.filter_bandwidth;
        let w = (terms.momentum_regressor - state.momentum_regressor) * a + state.rest_regressor;
        let k = (terms.momentum_known - state.momentum_known) * a + state.rest_known;
        let m = libm::sqrt(1.0 + self.config.normalization * w.norm_squared());
        let (w_bar, e) = if m.is_finite() && ctl::all_finite(&w) && ctl::all_finite(&k) {
            (w / m, (w * state.lambda_hat - (state.torque - k)) / m)
        } else {
            (Matrix::zeros(), Vector::zeros())
        };
        Some((
            tr,
            Prediction {
                terms,
                filtered_regressor: w_bar,
                error: if ctl::all_finite(&e) {
                    e
                } else {
                    Vector::zeros()
                },
            },
        ))
    }

    /// The combined error direction Yᵀs + weight·W̄ᵀe before the gain; with the normalized
    /// update, s is replaced by w at q, normalized with `gain` (Γ when `None`).
    fn combined(
        &self,
        q: &Vector<N>,
        tr: &Tracking<N, P>,
        pr: &Prediction<N, P>,
        gain: Option<&Matrix<P, P>>,
    ) -> Vector<P> {
        let weight = match self.config.estimator {
            Estimator::Gradient { prediction_weight } => prediction_weight,
            Estimator::LeastSquares { .. } => 1.0,
        };
        let y = &tr.regressor;
        let gain_yt = || match gain {
            Some(g) => g * y.transpose(),
            None => diagonal_gain_times_transpose(&self.config.tracking.gamma, y),
        };
        let w =
            self.config
                .tracking
                .update
                .sliding_error(&self.model, q, y, gain_yt, &tr.sliding.s);
        y.transpose() * w + pr.filtered_regressor.transpose() * pr.error * weight
    }

    /// The error norm the dead zone sees: ‖(s, e)‖.
    fn error_norm(tr: &Tracking<N, P>, pr: &Prediction<N, P>) -> f64 {
        libm::sqrt(tr.sliding.s.norm_squared() + pr.error.norm_squared())
    }

    /// β(t) of bounded-gain forgetting.
    fn forgetting(&self, gain: &Matrix<P, P>) -> f64 {
        match self.config.estimator {
            Estimator::LeastSquares {
                forgetting,
                max_trace,
                ..
            } => (forgetting * (1.0 - gain.trace() / max_trace)).max(0.0),
            Estimator::Gradient { .. } => 0.0,
        }
    }
}

impl<M, const N: usize, const P: usize> ContinuousLaw<N, P> for Composite<M, N, P>
where
    M: Manipulator<N, P>,
{
    type State = CompositeState<N, P>;

    fn reference_gains(&self) -> Option<&Gains<N>> {
        self.config.tracking.reference_gains.as_ref()
    }

    /// Without G for the gradient estimator.
    fn state_len(&self) -> usize {
        if self.config.uses_gain_matrix() {
            CompositeState::<N, P>::LEN_LEAST_SQUARES
        } else {
            CompositeState::<N, P>::LEN_GRADIENT
        }
    }

    fn estimate<'a>(&'a self, state: &'a CompositeState<N, P>) -> &'a Vector<P> {
        &state.lambda_hat
    }

    fn initial(
        &mut self,
        _t0: f64,
        q0: &Vector<N>,
        qd0: &Vector<N>,
        _desired: &mut dyn FnMut() -> DesiredMotion<N>,
    ) -> CompositeState<N, P> {
        self.initial_state(q0, qd0)
    }

    fn derivative(
        &mut self,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &CompositeState<N, P>,
    ) -> (ControlOutput<N, P>, CompositeState<N, P>) {
        let mut ds = CompositeState::zeros();
        let Some((tr, pr)) = self.evaluate(q, qd, desired, state) else {
            return (slotine_li::not_finite(desired, &state.lambda_hat), ds);
        };
        let mut out = tr.output(desired, &state.lambda_hat);
        let tracking = &self.config.tracking;
        let a = self.config.filter_bandwidth;
        ds.momentum_regressor = (pr.terms.momentum_regressor - state.momentum_regressor) * a;
        ds.momentum_known = (pr.terms.momentum_known - state.momentum_known) * a;
        ds.rest_regressor = (pr.terms.rest_regressor - state.rest_regressor) * a;
        ds.rest_known = (pr.terms.rest_known - state.rest_known) * a;
        ds.torque = (tr.torque - state.torque) * a;
        let raw = match self.config.estimator {
            Estimator::Gradient { .. } => {
                self.combined(q, &tr, &pr, None)
                    .component_mul(&tracking.gamma)
                    * -1.0
            }
            Estimator::LeastSquares { .. } => {
                let g = &state.gain;
                let direction = self.combined(q, &tr, &pr, Some(g));
                let gw = g * pr.filtered_regressor.transpose();
                ds.gain = g * self.forgetting(g) - gw * gw.transpose();
                if !ctl::all_finite(&ds.gain) {
                    ds.gain = Matrix::zeros();
                }
                -(g * direction)
            }
        };
        let adjusted = tracking.modifications.continuous_rate(
            &self.model,
            q,
            &state.lambda_hat,
            &raw,
            Self::error_norm(&tr, &pr),
            tr.status.torque_saturated,
        );
        ds.lambda_hat = adjusted.value;
        out.status.adaptation_projected = adjusted.projected;
        (out, ds)
    }
}

/// The composite law's sampled-time data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeDiscrete {
    /// The period h.
    pub period: f64,
    /// α = e^{−ah} of the prediction filter's exact ZOH discretization.
    pub alpha: f64,
}

/// G⁺ = G − GW̄ᵀ(I/h + W̄GW̄ᵀ)⁻¹W̄G; `None` if the solve fails.
fn information_update<const N: usize, const P: usize>(
    gain: &Matrix<P, P>,
    w_bar: &Matrix<N, P>,
    h: f64,
) -> Option<Matrix<P, P>> {
    let gw = gain * w_bar.transpose();
    let s = Matrix::<N, N>::identity() / h + w_bar * gw;
    let ch = s.cholesky()?;
    let updated = gain - gw * ch.solve(&gw.transpose());
    // Symmetrize: round-off would otherwise accumulate an antisymmetric part.
    let updated = (updated + updated.transpose()) * 0.5;
    ctl::all_finite(&updated).then_some(updated)
}

impl<M, const N: usize, const P: usize> SampledLaw<N, P> for Composite<M, N, P>
where
    M: Manipulator<N, P>,
{
    type Discrete = CompositeDiscrete;

    fn discretize(
        &self,
        h: f64,
        _discretization: Discretization,
    ) -> Result<CompositeDiscrete, ConfigError> {
        Ok(CompositeDiscrete {
            period: h,
            alpha: libm::exp(-self.config.filter_bandwidth * h),
        })
    }

    fn step(
        &mut self,
        discrete: &mut CompositeDiscrete,
        state: &mut CompositeState<N, P>,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P> {
        let Some((tr, pr)) = self.evaluate(q, qd, desired, state) else {
            return slotine_li::not_finite(desired, &state.lambda_hat);
        };
        let mut out = tr.output(desired, &state.lambda_hat);
        let h = discrete.period;
        let cfg = &self.config;
        let increment = match cfg.estimator {
            Estimator::Gradient { .. } => {
                self.combined(q, &tr, &pr, None)
                    .component_mul(&cfg.tracking.gamma)
                    * -h
            }
            Estimator::LeastSquares { .. } => {
                let beta = self.forgetting(&state.gain);
                if let Some(g) = information_update(&state.gain, &pr.filtered_regressor, h) {
                    state.gain = g * (1.0 + h * beta);
                }
                -(state.gain * self.combined(q, &tr, &pr, Some(&state.gain))) * h
            }
        };
        let adjusted = cfg.tracking.modifications.sampled_update(
            &self.model,
            q,
            &state.lambda_hat,
            &increment,
            h,
            Self::error_norm(&tr, &pr),
            tr.status.torque_saturated,
        );
        state.lambda_hat = adjusted.value;
        out.status.adaptation_projected = adjusted.projected;
        // Exact ZOH of a/(s + a): y⁺ = αy + (1 − α)x with x held.
        let (alpha, beta) = (discrete.alpha, 1.0 - discrete.alpha);
        let s = state;
        s.momentum_regressor = s.momentum_regressor * alpha + pr.terms.momentum_regressor * beta;
        s.momentum_known = s.momentum_known * alpha + pr.terms.momentum_known * beta;
        s.rest_regressor = s.rest_regressor * alpha + pr.terms.rest_regressor * beta;
        s.rest_known = s.rest_known * alpha + pr.terms.rest_known * beta;
        s.torque = s.torque * alpha + tr.torque * beta;
        out
    }
}
