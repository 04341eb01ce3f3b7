//! Slotine–Li adaptive control (J.-J. E. Slotine and W. Li, "On the adaptive control of robot
//! manipulators", 1987).
//!
//! With e = q − q_d: q̇r = q̇_d − Λe, q̈r = q̈_d − Λė, s = q̇ − q̇r = ė + Λe;
//! τ = Y(q, q̇, q̇r, q̈r)·λ̂ + known − K_D s with Y the model's `regressor_slotine_li` (Christoffel
//! Coriolis matrix, so Ḋ − 2C is skew and V = ½sᵀDs + ½λ̃ᵀΓ⁻¹λ̃ decreases);
//! dλ̂/dt = −Γ Yᵀ s. Y holds the friction at q̇r: the plant's F(q̇) − F(q̇r) enters V̇ as
//! −sᵀ(F(q̇) − F(q̇r)) ≤ 0 for any monotone friction, and the compensation pushes towards the
//! reference where F(q̇) would push along a slow wrong-way creep. No inverse of D̂ is needed, so λ̂ may leave the physical set without
//! breaking the torque law (a [`Modifications`] projection keeps it physical when wanted).
//!
//! References: a joint trajectory is used directly; the paper's form (v given, q_d = H_t(v))
//! is resolved by the shell of [`law`](crate::control::law) with
//! [`SlotineLiConfig::reference_gains`] (the filter H, q̈_d = K1 q_d + K2 q̇_d + v).
//!
//! Sampled form: at t_k the torque is computed with λ̂_k and held; then
//! λ̂_{k+1} = λ̂_k − hΓYᵀs (forward Euler, [`Update::Euler`]) or the normalized
//! λ̂_k − hΓYᵀw ([`Update::Normalized`], bounded adaptation stiffness, see
//! [`normalized`](crate::control::normalized)), through [`Modifications::sampled_update`]; the
//! shell advances the reference filter by the same discretization as every other law.
//!
//! The tracking term ([`tracking`]) is the composite law's too.

use crate::control::gains::Gains;
use crate::control::law::{
    ConfigError, ContinuousLaw, DesiredMotion, Discretization, LawState, SampledLaw,
};
use crate::control::normalized::{SaneBounds, Update, diagonal_gain_times_transpose};
use crate::control::robust::Modifications;
use crate::control::{self as ctl, ControlOutput, Status};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// Configuration of [`SlotineLi`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineLiConfig<const N: usize, const P: usize> {
    /// Λ (N×N, symmetric positive definite): the sliding-surface slope (1/s).
    pub sliding_gain: Matrix<N, N>,
    /// K_D (N×N, symmetric positive definite): feedback on s (N·m·s/rad).
    pub kd: Matrix<N, N>,
    /// Diagonal of Γ (P, each > 0).
    pub gamma: Vector<P>,
    /// λ̂(0) (P).
    pub lambda_hat0: Vector<P>,
    /// K of the filter H used to resolve a reference in the paper's form
    /// ([`Desired::Input`](crate::control::reference::Desired::Input)); `None` when only joint
    /// trajectories are used.
    pub reference_gains: Option<Gains<N>>,
    /// Robust modifications (default none).
    pub modifications: Modifications<N, P>,
    /// The parameter update (default [`Update::Euler`]).
    pub update: Update<P>,
    /// Flag λ̂ or τ outside these bounds in [`Status::out_of_bounds`] (default none).
    pub sane_bounds: Option<SaneBounds<N, P>>,
}

impl<const N: usize, const P: usize> SlotineLiConfig<N, P> {
    /// Λ = λ·I, K_D = k_d·I, Γ = γ·I, no modification, forward Euler, no sane bounds.
    pub fn new(sliding_gain: f64, kd: f64, gamma: f64, lambda_hat0: Vector<P>) -> Self {
        Self {
            sliding_gain: Matrix::identity() * sliding_gain,
            kd: Matrix::identity() * kd,
            gamma: Vector::repeat(gamma),
            lambda_hat0,
            reference_gains: None,
            modifications: Modifications::none(),
            update: Update::Euler,
            sane_bounds: None,
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(is_spd(&self.sliding_gain) && is_spd(&self.kd)) {
            return Err(ConfigError::Gains);
        }
        if !self.gamma.iter().all(|g| g.is_finite() && *g > 0.0) {
            return Err(ConfigError::AdaptationGain);
        }
        if !ctl::all_finite(&self.lambda_hat0) {
            return Err(ConfigError::InitialEstimate);
        }
        self.update.validate()?;
        self.modifications
            .validate()
            .map_err(ConfigError::Modifications)
    }
}

/// Whether a matrix is finite, symmetric and positive definite.
pub(crate) fn is_spd<const N: usize>(m: &Matrix<N, N>) -> bool {
    ctl::all_finite(m) && (m - m.transpose()).amax() <= 1e-12 * m.amax() && m.cholesky().is_some()
}

/// The state of a Slotine–Li controller: [`SlotineLiState::LEN`] reals when flat.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineLiState<const N: usize, const P: usize> {
    /// λ̂ (P).
    pub lambda_hat: Vector<P>,
    /// q_d of the paper's reference form (N); unused for joint trajectories.
    pub ref_q: Vector<N>,
    /// q̇_d of the paper's reference form (N).
    pub ref_v: Vector<N>,
}

impl<const N: usize, const P: usize> SlotineLiState<N, P> {
    /// λ̂ = λ̂(0), reference filter at rest.
    pub fn initial(lambda_hat0: &Vector<P>) -> Self {
        Self {
            lambda_hat: *lambda_hat0,
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
        }
    }
}

/// The flat form: λ̂, q_d, q̇_d.
impl<const N: usize, const P: usize> LawState<N> for SlotineLiState<N, P> {
    /// P + 2N.
    const LEN: usize = P + 2 * N;

    ctl::flat_state!(Self::initial(&Vector::zeros()); lambda_hat, ref_q, ref_v);
}

/// The sliding variables of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sliding<const N: usize> {
    /// q̇r = q̇_d − Λe (N).
    pub qd_r: Vector<N>,
    /// q̈r = q̈_d − Λė (N).
    pub qdd_r: Vector<N>,
    /// s = q̇ − q̇r (N).
    pub s: Vector<N>,
}

/// q̇r, q̈r and s for the measurement (q, q̇) and the desired motion.
pub fn sliding<const N: usize>(
    lambda: &Matrix<N, N>,
    q: &Vector<N>,
    qd: &Vector<N>,
    desired: &DesiredMotion<N>,
) -> Sliding<N> {
    let e = q - desired.q;
    let ed = qd - desired.qd;
    let qd_r = desired.qd - lambda * e;
    let qdd_r = desired.qdd - lambda * ed;
    Sliding {
        qd_r,
        qdd_r,
        s: qd - qd_r,
    }
}

/// The Slotine–Li tracking term at one evaluation, shared by the composite law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracking<const N: usize, const P: usize> {
    /// τ = Yλ̂ + known − K_D s after the saturation modification (N).
    pub torque: Vector<N>,
    /// Y(q, q̇, q̇r, q̈r) (N×P); zero if not finite.
    pub regressor: Matrix<N, P>,
    /// Sliding variables.
    pub sliding: Sliding<N>,
    /// The desired motion's status with `torque_replaced` and `torque_saturated` added.
    pub status: Status,
}

impl<const N: usize, const P: usize> Tracking<N, P> {
    /// What the law returns for this evaluation: the tracking torque and its status, with the
    /// estimate `lambda` in force.
    pub fn output(&self, desired: &DesiredMotion<N>, lambda: &Vector<P>) -> ControlOutput<N, P> {
        ControlOutput {
            torque: self.torque,
            q_desired: desired.q,
            lambda_hat: *lambda,
            status: self.status,
        }
    }
}

/// The tracking term τ = Y(q, q̇, q̇r, q̈r)λ̂ + known − K_D s of `config` at λ̂ = `lambda`, then
/// limited by the modifications' saturation; a non-finite τ is replaced by the one at λ̂(0) (or
/// zero); `out_of_bounds` set from the config's sane bounds. `None` when the measurement or the
/// desired motion is not finite.
pub fn tracking<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    config: &SlotineLiConfig<N, P>,
    q: &Vector<N>,
    qd: &Vector<N>,
    desired: &DesiredMotion<N>,
    lambda: &Vector<P>,
) -> Option<Tracking<N, P>> {
    if !(ctl::all_finite(q) && ctl::all_finite(qd) && desired.is_finite()) {
        return None;
    }
    let mut status = desired.status;
    let sl = sliding(&config.sliding_gain, q, qd, desired);
    let y = model.regressor_slotine_li(q, qd, &sl.qd_r, &sl.qdd_r);
    let known = model.known_slotine_li(q, qd, &sl.qd_r, &sl.qdd_r);
    let feedback = config.kd * sl.s;
    let mut torque = y * lambda + known - feedback;
    if !ctl::all_finite(&torque) {
        status.torque_replaced = true;
        torque = y * config.lambda_hat0 + known - feedback;
        if !ctl::all_finite(&torque) {
            torque = Vector::zeros();
        }
    }
    let limited = config.modifications.limit_torque(&torque);
    status.torque_saturated = limited.saturated;
    if let Some(b) = &config.sane_bounds {
        status.out_of_bounds = b.violated(lambda, &limited.torque);
    }
    Some(Tracking {
        torque: limited.torque,
        regressor: if ctl::all_finite(&y) {
            y
        } else {
            Matrix::zeros()
        },
        sliding: sl,
        status,
    })
}

/// The output of an evaluation whose measurement or desired motion was not finite: zero torque,
/// `input_not_finite`.
pub(crate) fn not_finite<const N: usize, const P: usize>(
    desired: &DesiredMotion<N>,
    lambda: &Vector<P>,
) -> ControlOutput<N, P> {
    let mut status = desired.status;
    status.input_not_finite = true;
    ControlOutput {
        torque: Vector::zeros(),
        q_desired: desired.q,
        lambda_hat: *lambda,
        status,
    }
}

ctl::law_type!(
    /// Slotine–Li's law on model `M`: a [`ContinuousLaw`] and a [`SampledLaw`].
    SlotineLi,
    SlotineLiConfig
);

impl<M, const N: usize, const P: usize> SlotineLi<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// The law's own dλ̂/dt = −ΓYᵀs (or −ΓYᵀw, [`Update::Normalized`]) at q, before
    /// modifications.
    fn raw_rate(&self, q: &Vector<N>, tr: &Tracking<N, P>) -> Vector<P> {
        let gamma = &self.config.gamma;
        let w = self.config.update.sliding_error(
            &self.model,
            q,
            &tr.regressor,
            || diagonal_gain_times_transpose(gamma, &tr.regressor),
            &tr.sliding.s,
        );
        (tr.regressor.transpose() * w).component_mul(gamma) * -1.0
    }
}

impl<M, const N: usize, const P: usize> ContinuousLaw<N, P> for SlotineLi<M, N, P>
where
    M: Manipulator<N, P>,
{
    type State = SlotineLiState<N, P>;

    fn reference_gains(&self) -> Option<&Gains<N>> {
        self.config.reference_gains.as_ref()
    }

    fn estimate<'a>(&'a self, state: &'a SlotineLiState<N, P>) -> &'a Vector<P> {
        &state.lambda_hat
    }

    fn initial(
        &mut self,
        _t0: f64,
        _q0: &Vector<N>,
        _qd0: &Vector<N>,
        _desired: &mut dyn FnMut() -> DesiredMotion<N>,
    ) -> SlotineLiState<N, P> {
        SlotineLiState::initial(&self.config.lambda_hat0)
    }

    fn derivative(
        &mut self,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &SlotineLiState<N, P>,
    ) -> (ControlOutput<N, P>, SlotineLiState<N, P>) {
        let mut ds = SlotineLiState::initial(&Vector::zeros());
        let Some(tr) = tracking(&self.model, &self.config, q, qd, desired, &state.lambda_hat)
        else {
            return (not_finite(desired, &state.lambda_hat), ds);
        };
        let mut out = tr.output(desired, &state.lambda_hat);
        let raw = self.raw_rate(q, &tr);
        let adjusted = self.config.modifications.continuous_rate(
            &self.model,
            q,
            &state.lambda_hat,
            &raw,
            tr.sliding.s.norm(),
            tr.status.torque_saturated,
        );
        ds.lambda_hat = adjusted.value;
        out.status.adaptation_projected = adjusted.projected;
        (out, ds)
    }
}

impl<M, const N: usize, const P: usize> SampledLaw<N, P> for SlotineLi<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// The period h.
    type Discrete = f64;

    fn discretize(&self, h: f64, _discretization: Discretization) -> Result<f64, ConfigError> {
        Ok(h)
    }

    fn step(
        &mut self,
        h: &mut f64,
        state: &mut SlotineLiState<N, P>,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P> {
        let Some(tr) = tracking(&self.model, &self.config, q, qd, desired, &state.lambda_hat)
        else {
            return not_finite(desired, &state.lambda_hat);
        };
        let mut out = tr.output(desired, &state.lambda_hat);
        let increment = self.raw_rate(q, &tr) * *h;
        let adjusted = self.config.modifications.sampled_update(
            &self.model,
            q,
            &state.lambda_hat,
            &increment,
            *h,
            tr.sliding.s.norm(),
            tr.status.torque_saturated,
        );
        state.lambda_hat = adjusted.value;
        out.status.adaptation_projected = adjusted.projected;
        out
    }
}
