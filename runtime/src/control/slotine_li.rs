//! Slotine–Li adaptive control (J.-J. E. Slotine and W. Li, "On the adaptive control of robot
//! manipulators", 1987).
//!
//! With e = q − q_d: q̇r = q̇_d − Λe, q̈r = q̈_d − Λė, s = q̇ − q̇r = ė + Λe;
//! τ = Y(q, q̇, q̇r, q̈r)·λ̂ + known − K_D s with Y the model's `regressor_slotine_li` (Christoffel
//! Coriolis matrix, so Ḋ − 2C is skew and V = ½sᵀDs + ½λ̃ᵀΓ⁻¹λ̃ decreases);
//! dλ̂/dt = −Γ Yᵀ s. No inverse of D̂ is needed, so λ̂ may leave the physical set without
//! breaking the torque law (a [`Modifications`] projection keeps it physical when wanted).
//!
//! References: a joint trajectory is used directly; the paper's form (v given, q_d = H_t(v))
//! is resolved with [`SlotineLiConfig::reference_gains`] by integrating the filter H, with
//! q̈_d = K1 q_d + K2 q̇_d + v.
//!
//! Sampled form: at t_k the torque is computed with λ̂_k and held; then
//! λ̂_{k+1} = λ̂_k − hΓYᵀs (forward Euler, through [`Modifications::sampled_update`]) and the
//! reference filter advances by its exact ZOH discretization.

use crate::control::filters::{self, DiscreteFilter};
use crate::control::gains::Gains;
use crate::control::reference::{Desired, JointSample, Reference, ReferenceStatus};
use crate::control::robust::{ModificationError, Modifications};
use crate::control::{self as ctl, ContinuousController, ControlOutput, SampledController, Status};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// Why a Slotine–Li or composite configuration was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LawConfigError {
    /// Λ or K_D is not symmetric positive definite (or not finite).
    Gains,
    /// Γ has an entry that is not finite and positive, or λ̂(0) is not finite.
    Adaptation,
    /// A setting of the composite estimator is out of range.
    Estimator,
    /// The sample period must be finite and > 0.
    Period,
    /// A robust modification is invalid.
    Modification(ModificationError),
}

impl core::fmt::Display for LawConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LawConfigError::Gains => {
                f.write_str("Lambda and K_D must be symmetric positive definite")
            }
            LawConfigError::Adaptation => {
                f.write_str("Gamma must be finite and positive, lambda0 finite")
            }
            LawConfigError::Estimator => f.write_str("composite estimator setting out of range"),
            LawConfigError::Period => f.write_str("sample period must be finite and positive"),
            LawConfigError::Modification(e) => write!(f, "robust modification: {e}"),
        }
    }
}

/// Configuration of [`SlotineLi`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineLiConfig<const N: usize, const P: usize> {
    /// Λ (N×N, symmetric positive definite): the sliding-surface slope (1/s).
    pub lambda: Matrix<N, N>,
    /// K_D (N×N, symmetric positive definite): feedback on s (N·m·s/rad).
    pub kd: Matrix<N, N>,
    /// Diagonal of Γ (P, each > 0).
    pub gamma: Vector<P>,
    /// λ̂(0) (P).
    pub lambda0: Vector<P>,
    /// K of the filter H used to resolve a [`Desired::Input`] reference (the paper's form);
    /// `None` when only joint trajectories are used.
    pub reference_gains: Option<Gains<N>>,
    /// Robust modifications (default none).
    pub modifications: Modifications<N, P>,
}

impl<const N: usize, const P: usize> SlotineLiConfig<N, P> {
    /// Λ = λ·I, K_D = k_d·I, Γ = γ·I, no modification.
    pub fn new(lambda: f64, kd: f64, gamma: f64, lambda0: Vector<P>) -> Self {
        Self {
            lambda: Matrix::identity() * lambda,
            kd: Matrix::identity() * kd,
            gamma: Vector::repeat(gamma),
            lambda0,
            reference_gains: None,
            modifications: Modifications::none(),
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), LawConfigError> {
        if !(is_spd(&self.lambda) && is_spd(&self.kd)) {
            return Err(LawConfigError::Gains);
        }
        if !(self.gamma.iter().all(|g| g.is_finite() && *g > 0.0) && ctl::all_finite(&self.lambda0))
        {
            return Err(LawConfigError::Adaptation);
        }
        self.modifications
            .validate()
            .map_err(LawConfigError::Modification)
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
    pub lambda: Vector<P>,
    /// q_d of the paper's reference form (N); unused for joint trajectories.
    pub ref_q: Vector<N>,
    /// q̇_d of the paper's reference form (N).
    pub ref_v: Vector<N>,
}

impl<const N: usize, const P: usize> SlotineLiState<N, P> {
    /// P + 2N.
    pub const LEN: usize = P + 2 * N;

    /// λ̂ = λ̂(0), reference filter at rest.
    pub fn initial(lambda0: &Vector<P>) -> Self {
        Self {
            lambda: *lambda0,
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
        }
    }

    /// Writes λ̂, q_d, q̇_d in that order.
    pub fn write(&self, out: &mut [f64]) {
        ctl::pack(
            out,
            &[
                self.lambda.as_slice(),
                self.ref_q.as_slice(),
                self.ref_v.as_slice(),
            ],
        );
    }

    /// Reads what [`write`](Self::write) wrote; missing entries read as 0.
    pub fn read(flat: &[f64]) -> Self {
        let mut s = Self::initial(&Vector::zeros());
        let mut it = flat.iter();
        ctl::unpack(&mut s.lambda, &mut it);
        ctl::unpack(&mut s.ref_q, &mut it);
        ctl::unpack(&mut s.ref_v, &mut it);
        s
    }
}

/// The desired motion at t and the input of the reference filter (zero for joint trajectories).
pub(crate) struct DesiredMotion<const N: usize> {
    pub joint: JointSample<N>,
    pub filter_input: Vector<N>,
    pub status: Status,
}

/// q_d, q̇_d, q̈_d from a reference; the paper's form uses the filter state (ref_q, ref_v).
pub(crate) fn desired_motion<R: Reference<N>, const N: usize>(
    reference: &mut R,
    gains: Option<&Gains<N>>,
    t: f64,
    ref_q: &Vector<N>,
    ref_v: &Vector<N>,
) -> DesiredMotion<N> {
    let mut status = Status::default();
    let (desired, rs) = reference.desired(t);
    status.reference_not_reached = rs != ReferenceStatus::Ok;
    match desired {
        Desired::Joint(joint) => DesiredMotion {
            joint,
            filter_input: Vector::zeros(),
            status,
        },
        Desired::Input(v) => {
            let qdd = match gains {
                Some(g) => g.feedback(ref_q, ref_v) + v,
                None => {
                    // No filter to resolve the paper's form with: flag it, hold at rest.
                    status.reference_not_reached = true;
                    Vector::zeros()
                }
            };
            DesiredMotion {
                joint: JointSample {
                    q: *ref_q,
                    qd: *ref_v,
                    qdd,
                },
                filter_input: if gains.is_some() { v } else { Vector::zeros() },
                status,
            }
        }
    }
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
    desired: &JointSample<N>,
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

/// Everything one evaluation of the Slotine–Li law produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineLiEvaluation<const N: usize, const P: usize> {
    /// Torque (after the saturation modification), q_d, λ̂, status.
    pub output: ControlOutput<N, P>,
    /// Y(q, q̇, q̇r, q̈r) (N×P).
    pub regressor: Matrix<N, P>,
    /// Sliding variables.
    pub sliding: Sliding<N>,
    /// Input of the reference filter (N).
    pub filter_input: Vector<N>,
    /// Whether the saturation modification clipped the torque.
    pub saturated: bool,
}

/// Slotine–Li adaptive controller on model `M` following reference `R`.
pub struct SlotineLi<M, R, const N: usize, const P: usize> {
    model: M,
    reference: R,
    config: SlotineLiConfig<N, P>,
}

impl<M, R, const N: usize, const P: usize> SlotineLi<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    /// Checks the configuration.
    pub fn new(
        model: M,
        reference: R,
        config: SlotineLiConfig<N, P>,
    ) -> Result<Self, LawConfigError> {
        config.validate()?;
        Ok(Self {
            model,
            reference,
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SlotineLiConfig<N, P> {
        &self.config
    }

    /// The model the controller computes with.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The torque law at (t, q, q̇) in `state`.
    pub fn evaluate_law(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &SlotineLiState<N, P>,
    ) -> SlotineLiEvaluation<N, P> {
        let cfg = &self.config;
        let desired = desired_motion(
            &mut self.reference,
            cfg.reference_gains.as_ref(),
            t,
            &state.ref_q,
            &state.ref_v,
        );
        let mut status = desired.status;
        let mut ev = SlotineLiEvaluation {
            output: ControlOutput {
                torque: Vector::zeros(),
                q_desired: desired.joint.q,
                lambda_hat: state.lambda,
                status,
            },
            regressor: Matrix::zeros(),
            sliding: Sliding {
                qd_r: Vector::zeros(),
                qdd_r: Vector::zeros(),
                s: Vector::zeros(),
            },
            filter_input: desired.filter_input,
            saturated: false,
        };
        let j = &desired.joint;
        if !(ctl::all_finite(q)
            && ctl::all_finite(qd)
            && ctl::all_finite(&j.q)
            && ctl::all_finite(&j.qd)
            && ctl::all_finite(&j.qdd))
        {
            status.input_not_finite = true;
            ev.output.status = status;
            ev.filter_input = Vector::zeros();
            return ev;
        }
        let sl = sliding(&cfg.lambda, q, qd, j);
        let y = self.model.regressor_slotine_li(q, qd, &sl.qd_r, &sl.qdd_r);
        let known = self.model.known_slotine_li(q, qd, &sl.qd_r, &sl.qdd_r);
        let feedback = cfg.kd * sl.s;
        let mut torque = y * state.lambda + known - feedback;
        if !ctl::all_finite(&torque) {
            status.torque_replaced = true;
            torque = y * cfg.lambda0 + known - feedback;
            if !ctl::all_finite(&torque) {
                torque = Vector::zeros();
            }
        }
        let limited = cfg.modifications.limit_torque(&torque);
        status.torque_saturated = limited.saturated;
        ev.output.torque = limited.torque;
        ev.output.status = status;
        ev.saturated = limited.saturated;
        ev.regressor = if ctl::all_finite(&y) {
            y
        } else {
            Matrix::zeros()
        };
        ev.sliding = sl;
        ev
    }

    /// The law's own dλ̂/dt = −ΓYᵀs, before modifications.
    fn raw_rate(&self, ev: &SlotineLiEvaluation<N, P>) -> Vector<P> {
        (ev.regressor.transpose() * ev.sliding.s).component_mul(&self.config.gamma) * -1.0
    }

    /// Continuous time: the evaluation and dstate/dt.
    pub fn derivative(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &SlotineLiState<N, P>,
    ) -> (SlotineLiEvaluation<N, P>, SlotineLiState<N, P>) {
        let mut ev = self.evaluate_law(t, q, qd, state);
        let mut ds = SlotineLiState::initial(&Vector::zeros());
        if ev.output.status.input_not_finite {
            return (ev, ds);
        }
        if let Some(g) = &self.config.reference_gains {
            (ds.ref_q, ds.ref_v) =
                filters::derivative(g, &state.ref_q, &state.ref_v, &ev.filter_input);
        }
        let raw = self.raw_rate(&ev);
        let adjusted = self.config.modifications.continuous_rate(
            &self.model,
            q,
            &state.lambda,
            &raw,
            ev.sliding.s.norm(),
            ev.saturated,
        );
        ds.lambda = adjusted.value;
        ev.output.status.adaptation_projected = adjusted.projected;
        (ev, ds)
    }

    /// This controller sampled at period h.
    pub fn sampled(self, h: f64) -> Result<SampledSlotineLi<M, R, N, P>, LawConfigError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(LawConfigError::Period);
        }
        let filter = match &self.config.reference_gains {
            Some(g) => Some(DiscreteFilter::new(g, h).ok_or(LawConfigError::Period)?),
            None => None,
        };
        let state = SlotineLiState::initial(&self.config.lambda0);
        Ok(SampledSlotineLi {
            law: self,
            filter,
            period: h,
            state,
        })
    }
}

impl<M, R, const N: usize, const P: usize> ContinuousController<N, P> for SlotineLi<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    fn state_len(&self) -> usize {
        SlotineLiState::<N, P>::LEN
    }

    fn initial_state(&mut self, _t0: f64, _q0: &Vector<N>, _qd0: &Vector<N>, state: &mut [f64]) {
        SlotineLiState::<N, P>::initial(&self.config.lambda0).write(state);
    }

    fn evaluate(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &[f64],
        derivative: &mut [f64],
    ) -> ControlOutput<N, P> {
        let s = SlotineLiState::read(state);
        let (ev, ds) = self.derivative(t, q, qd, &s);
        ds.write(derivative);
        ev.output
    }
}

/// [`SlotineLi`] at a fixed sample period (see the module docs).
pub struct SampledSlotineLi<M, R, const N: usize, const P: usize> {
    law: SlotineLi<M, R, N, P>,
    filter: Option<DiscreteFilter<N>>,
    period: f64,
    state: SlotineLiState<N, P>,
}

impl<M, R, const N: usize, const P: usize> SampledSlotineLi<M, R, N, P> {
    /// The current state.
    pub fn state(&self) -> &SlotineLiState<N, P> {
        &self.state
    }
}

impl<M, R, const N: usize, const P: usize> SampledController<N, P> for SampledSlotineLi<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    fn period(&self) -> f64 {
        self.period
    }

    fn reset(&mut self, _t0: f64, _q0: &Vector<N>, _qd0: &Vector<N>) {
        self.state = SlotineLiState::initial(&self.law.config.lambda0);
    }

    fn step(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>) -> ControlOutput<N, P> {
        let mut ev = self.law.evaluate_law(t, q, qd, &self.state);
        if ev.output.status.input_not_finite {
            return ev.output;
        }
        let h = self.period;
        let increment = self.law.raw_rate(&ev) * h;
        let adjusted = self.law.config.modifications.sampled_update(
            &self.law.model,
            q,
            &self.state.lambda,
            &increment,
            h,
            ev.sliding.s.norm(),
            ev.saturated,
        );
        self.state.lambda = adjusted.value;
        ev.output.status.adaptation_projected = adjusted.projected;
        if let Some(f) = &self.filter {
            (self.state.ref_q, self.state.ref_v) =
                f.step(&self.state.ref_q, &self.state.ref_v, &ev.filter_input);
        }
        ev.output
    }
}
