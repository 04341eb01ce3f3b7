//! The shell every control law plugs into.
//!
//! A law owns its mathematics: its state, its torque, its update and their order. The shell owns
//! the scaffolding every law needs in the same shape:
//!
//! - the reference: read once per evaluation and resolved by one function ([`resolve`]) into
//!   q_d, q̇_d, q̈_d and the input v of the filter H, so that every law tracks the same q_d; in
//!   the paper's form (v given, q_d = H_t(v)) the filter's state lives in the law's state and the
//!   shell integrates it (continuous time) or advances it by one discretization ([`Sampled`]);
//! - the two controller traits: [`Controller`] implements
//!   [`ContinuousController`] for any [`ContinuousLaw`] and
//!   [`Sampled`] implements [`SampledController`] for any
//!   [`SampledLaw`];
//! - the flat state the simulator integrates ([`LawState`]);
//! - the one error type every constructor returns ([`ConfigError`]).
//!
//! A new law is one file: a configuration, a state implementing [`LawState`], and the two
//! traits. `docs/laws.md` walks through one.

use core::marker::PhantomData;

use crate::control::filters::{self, DiscreteFilter};
use crate::control::gains::Gains;
use crate::control::reference::{Desired, Reference, ReferenceStatus};
use crate::control::robust::ModificationError;
use crate::control::{ContinuousController, ControlOutput, SampledController, Status};
use crate::manipulator::Vector;

/// Why a law, its configuration or its sampled form was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// The sample period is not finite and positive.
    Period,
    /// At this period the sampled loop e^{Ah} + ΓK is not Schur-stable (h too long for K), so
    /// its discretization ([`Discretization::SampledLoop`]) does not exist.
    PeriodTooLong,
    /// A matrix gain of the law (Slotine–Li's Λ or K_D) is not finite, symmetric and positive
    /// definite.
    Gains,
    /// An adaptation gain (Nam's κ ≥ 0, each entry of Nam's metric Γ or of Slotine–Li's Γ > 0)
    /// is out of range or not finite.
    AdaptationGain,
    /// Nam's regularization δ0 is not finite and positive.
    Regularization,
    /// The initial estimate λ̂(0) (or computed torque's fixed λ) has a non-finite entry.
    InitialEstimate,
    /// Nam's fallback parameters have a non-finite entry.
    Fallback,
    /// Nam's `min_pivot_ratio` is not finite and ≥ 0.
    PivotRatio,
    /// A setting of the composite law's estimator or prediction filter is out of range.
    Estimator,
    /// A robust modification was refused.
    Modifications(ModificationError),
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::Period => f.write_str("sample period must be finite and positive"),
            ConfigError::PeriodTooLong => {
                f.write_str("sample period too long for the gains: the sampled loop is not stable")
            }
            ConfigError::Gains => {
                f.write_str("Lambda and K_D must be finite, symmetric and positive definite")
            }
            ConfigError::AdaptationGain => f.write_str(
                "adaptation gain out of range (kappa finite and >= 0, Gamma finite and > 0)",
            ),
            ConfigError::Regularization => f.write_str("delta0 must be finite and positive"),
            ConfigError::InitialEstimate => f.write_str("lambda_hat0 must be finite"),
            ConfigError::Fallback => f.write_str("fallback_lambda must be finite"),
            ConfigError::PivotRatio => f.write_str("min_pivot_ratio must be finite and >= 0"),
            ConfigError::Estimator => {
                f.write_str("composite estimator or prediction filter setting out of range")
            }
            ConfigError::Modifications(e) => write!(f, "robust modification: {e}"),
        }
    }
}

/// How the discrete-time filters of a sampled law (the reference filter, and Nam's χ, χ̃ and
/// free response) are discretized.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Discretization {
    /// Exact for the loop the sampled controller closes: the double integrator under a zero-order
    /// hold with u = K x_k + v_k held ([`DiscreteFilter::sampled_loop`]). Refused when that loop is
    /// unstable (h too long for K).
    #[default]
    SampledLoop,
    /// Exact for the continuous filter H with its input held ([`DiscreteFilter::new`]).
    HeldInput,
}

impl Discretization {
    /// The filter of `gains` at period `h` in this discretization.
    pub fn filter<const N: usize>(
        self,
        gains: &Gains<N>,
        h: f64,
    ) -> Result<DiscreteFilter<N>, ConfigError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ConfigError::Period);
        }
        match self {
            Discretization::SampledLoop => {
                DiscreteFilter::sampled_loop(gains, h).ok_or(ConfigError::PeriodTooLong)
            }
            Discretization::HeldInput => DiscreteFilter::new(gains, h).ok_or(ConfigError::Period),
        }
    }
}

/// The desired motion at one evaluation, resolved from the reference for every law alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesiredMotion<const N: usize> {
    /// q_d (N).
    pub q: Vector<N>,
    /// q̇_d (N).
    pub qd: Vector<N>,
    /// q̈_d (N).
    pub qdd: Vector<N>,
    /// v = q̈_d − K2 q̇_d − K1 q_d = H⁻¹(q_d) (N); zero when the law has no reference gains and
    /// the reference is a joint trajectory.
    pub v: Vector<N>,
    /// Input of the reference filter: v in the paper's form, zero for a joint trajectory (N).
    pub filter_input: Vector<N>,
    /// `reference_not_reached` set when the reference flagged its sample, or when it is in the
    /// paper's form and the law has no gains to resolve it with; every other field `false`.
    pub status: Status,
}

impl<const N: usize> DesiredMotion<N> {
    /// At rest at the origin, nothing flagged (what a state built before any reference was read
    /// starts from).
    pub fn at_rest() -> Self {
        Self {
            q: Vector::zeros(),
            qd: Vector::zeros(),
            qdd: Vector::zeros(),
            v: Vector::zeros(),
            filter_input: Vector::zeros(),
            status: Status::default(),
        }
    }

    /// Whether q_d, q̇_d and q̈_d are finite.
    pub fn is_finite(&self) -> bool {
        crate::control::all_finite(&self.q)
            && crate::control::all_finite(&self.qd)
            && crate::control::all_finite(&self.qdd)
    }
}

/// The one reference resolver. A joint sample is used as given, with v = q̈_d − K2 q̇_d − K1 q_d.
/// In the paper's form q_d = H_t(v) is the reference filter's state (`filter_q`, `filter_v`):
/// q_d = filter_q, q̇_d = filter_v, q̈_d = K1 q_d + K2 q̇_d + v. `gains` is K of H; without it a
/// joint sample gets v = 0 and the paper's form cannot be resolved (flagged, held at the filter
/// state with q̈_d = 0 and no filter input).
pub fn resolve<const N: usize>(
    desired: &Desired<N>,
    reference_status: ReferenceStatus,
    gains: Option<&Gains<N>>,
    filter_q: &Vector<N>,
    filter_v: &Vector<N>,
) -> DesiredMotion<N> {
    let mut status = Status {
        reference_not_reached: reference_status != ReferenceStatus::Ok,
        ..Status::default()
    };
    match desired {
        Desired::Joint(s) => DesiredMotion {
            q: s.q,
            qd: s.qd,
            qdd: s.qdd,
            v: gains.map_or_else(Vector::zeros, |g| {
                g.inverse_filter_input(&s.q, &s.qd, &s.qdd)
            }),
            filter_input: Vector::zeros(),
            status,
        },
        Desired::Input(v) => {
            let (qdd, filter_input) = match gains {
                Some(g) => (g.feedback(filter_q, filter_v) + v, *v),
                None => {
                    status.reference_not_reached = true;
                    (Vector::zeros(), Vector::zeros())
                }
            };
            DesiredMotion {
                q: *filter_q,
                qd: *filter_v,
                qdd,
                v: *v,
                filter_input,
                status,
            }
        }
    }
}

/// A law's state: its flat form for the simulator's integrator, and the reference filter (q_d,
/// q̇_d of the paper's form) it carries for the shell.
pub trait LawState<const N: usize>: Copy {
    /// Reals in the full flat form.
    const LEN: usize;
    /// Writes the flat form into `out`; writing stops at the end of `out`, so a shorter slice
    /// keeps a prefix (a law whose trailing fields are unused says so by a shorter
    /// [`ContinuousLaw::state_len`]).
    fn write(&self, out: &mut [f64]);
    /// Reads what [`write`](Self::write) wrote; entries past the end of `flat` read as 0.
    fn read(flat: &[f64]) -> Self;
    /// The reference filter's state (q_d, q̇_d); zero and unused for joint trajectories.
    fn reference(&self) -> (&Vector<N>, &Vector<N>);
    /// The same, to advance it.
    fn reference_mut(&mut self) -> (&mut Vector<N>, &mut Vector<N>);
}

/// A law in continuous time: its state and state derivative, integrated with the plant.
pub trait ContinuousLaw<const N: usize, const P: usize> {
    /// The law's state.
    type State: LawState<N>;
    /// K of the filter H that resolves the paper's reference form (and gives v for a joint
    /// trajectory); `None` when the law follows joint trajectories only.
    fn reference_gains(&self) -> Option<&Gains<N>>;
    /// Reals of the flat state the integrator carries (default: all of them).
    fn state_len(&self) -> usize {
        Self::State::LEN
    }
    /// The parameter estimate λ̂ held in `state` (P).
    fn estimate<'a>(&'a self, state: &'a Self::State) -> &'a Vector<P>;
    /// The state at the start of a run from (q0, q̇0) at t0; `desired` reads the reference at t0
    /// (a law that does not need it does not call it).
    fn initial(
        &mut self,
        t0: f64,
        q0: &Vector<N>,
        qd0: &Vector<N>,
        desired: &mut dyn FnMut() -> DesiredMotion<N>,
    ) -> Self::State;
    /// The output at (t, q, q̇) in `state`, and dstate/dt except the reference filter's part,
    /// which the shell adds (leave it zero).
    fn derivative(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &Self::State,
    ) -> (ControlOutput<N, P>, Self::State);
}

/// A law at a fixed sample period, its torque held between samples.
pub trait SampledLaw<const N: usize, const P: usize>: ContinuousLaw<N, P> {
    /// What the law keeps for sampled operation: its discretization at the period, and any
    /// memory of the run that is not part of [`ContinuousLaw::State`].
    type Discrete;
    /// The law's discrete data at period `h` (finite, > 0, checked by the shell).
    fn discretize(
        &self,
        h: f64,
        discretization: Discretization,
    ) -> Result<Self::Discrete, ConfigError>;
    /// Clears the run memory in `discrete` at a restart (default: nothing to clear).
    fn restart(&self, _discrete: &mut Self::Discrete) {}
    /// One sample at (t, q, q̇): updates `state` to the next sample except the reference
    /// filter, which the shell advances, and returns the torque to hold over [t, t + h).
    fn step(
        &mut self,
        discrete: &mut Self::Discrete,
        state: &mut Self::State,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P>;
}

/// A law with its reference: a continuous-time controller (see the module docs).
#[derive(Debug)]
pub struct Controller<L, R, const N: usize, const P: usize> {
    law: L,
    reference: R,
    _estimate: PhantomData<fn() -> Vector<P>>,
}

impl<L, R, const N: usize, const P: usize> Controller<L, R, N, P>
where
    L: ContinuousLaw<N, P>,
    R: Reference<N>,
{
    /// `law` following `reference`.
    pub fn new(law: L, reference: R) -> Self {
        Self {
            law,
            reference,
            _estimate: PhantomData,
        }
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The law, mutably.
    pub fn law_mut(&mut self) -> &mut L {
        &mut self.law
    }

    /// The reference, mutably.
    pub fn reference_mut(&mut self) -> &mut R {
        &mut self.reference
    }

    /// The reference at t resolved against the reference filter in `state` ([`resolve`]).
    pub fn desired(&mut self, t: f64, state: &L::State) -> DesiredMotion<N> {
        let (filter_q, filter_v) = state.reference();
        let (desired, status) = self.reference.desired(t);
        resolve(
            &desired,
            status,
            self.law.reference_gains(),
            filter_q,
            filter_v,
        )
    }

    /// The state at the start of a run from (q0, q̇0) at t0.
    pub fn initial(&mut self, t0: f64, q0: &Vector<N>, qd0: &Vector<N>) -> L::State {
        let gains = self.law.reference_gains().copied();
        let reference = &mut self.reference;
        let zero = Vector::<N>::zeros();
        let mut desired = || {
            let (desired, status) = reference.desired(t0);
            resolve(&desired, status, gains.as_ref(), &zero, &zero)
        };
        self.law.initial(t0, q0, qd0, &mut desired)
    }

    /// The output at (t, q, q̇) in `state` and the whole dstate/dt (the reference filter's part
    /// included).
    pub fn derivative(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &L::State,
    ) -> (ControlOutput<N, P>, L::State) {
        let desired = self.desired(t, state);
        let (out, mut ds) = self.law.derivative(t, q, qd, &desired, state);
        if !out.status.input_not_finite
            && let Some(g) = self.law.reference_gains()
        {
            let (filter_q, filter_v) = state.reference();
            let (dq, dv) = filters::derivative(g, filter_q, filter_v, &desired.filter_input);
            let (ds_q, ds_v) = ds.reference_mut();
            (*ds_q, *ds_v) = (dq, dv);
        }
        (out, ds)
    }

    /// This controller sampled at period `h` with the default [`Discretization::SampledLoop`].
    pub fn sampled(self, h: f64) -> Result<Sampled<L, R, N, P>, ConfigError>
    where
        L: SampledLaw<N, P>,
    {
        self.sampled_with(h, Discretization::default())
    }

    /// This controller sampled at period `h` with `discretization`: [`ConfigError::Period`] for
    /// a period that is not finite and positive, [`ConfigError::PeriodTooLong`] when the sampled
    /// loop is unstable at it.
    pub fn sampled_with(
        mut self,
        h: f64,
        discretization: Discretization,
    ) -> Result<Sampled<L, R, N, P>, ConfigError>
    where
        L: SampledLaw<N, P>,
    {
        if !(h.is_finite() && h > 0.0) {
            return Err(ConfigError::Period);
        }
        let reference_filter = match self.law.reference_gains() {
            Some(g) => Some(discretization.filter(g, h)?),
            None => None,
        };
        let discrete = self.law.discretize(h, discretization)?;
        let zero = Vector::<N>::zeros();
        let state = self
            .law
            .initial(0.0, &zero, &zero, &mut DesiredMotion::at_rest);
        Ok(Sampled {
            controller: self,
            discrete,
            reference_filter,
            state,
            period: h,
            started: false,
        })
    }
}

impl<L, R, const N: usize, const P: usize> ContinuousController<N, P> for Controller<L, R, N, P>
where
    L: ContinuousLaw<N, P>,
    R: Reference<N>,
{
    fn state_len(&self) -> usize {
        self.law.state_len()
    }

    fn initial_state(&mut self, t0: f64, q0: &Vector<N>, qd0: &Vector<N>, state: &mut [f64]) {
        self.initial(t0, q0, qd0).write(state);
    }

    fn evaluate(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &[f64],
        derivative: &mut [f64],
    ) -> ControlOutput<N, P> {
        let s = L::State::read(state);
        let (out, ds) = self.derivative(t, q, qd, &s);
        ds.write(derivative);
        out
    }
}

/// A law with its reference at a fixed sample period (see the module docs). At each sample the
/// reference is read once and resolved, the law steps, and the reference filter advances by the
/// same discretization as the law's own filters.
pub struct Sampled<L, R, const N: usize, const P: usize>
where
    L: SampledLaw<N, P>,
{
    controller: Controller<L, R, N, P>,
    discrete: L::Discrete,
    reference_filter: Option<DiscreteFilter<N>>,
    state: L::State,
    period: f64,
    started: bool,
}

impl<L, R, const N: usize, const P: usize> core::fmt::Debug for Sampled<L, R, N, P>
where
    L: SampledLaw<N, P> + core::fmt::Debug,
    L::Discrete: core::fmt::Debug,
    L::State: core::fmt::Debug,
    R: core::fmt::Debug,
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Sampled")
            .field("controller", &self.controller)
            .field("discrete", &self.discrete)
            .field("state", &self.state)
            .field("period", &self.period)
            .finish_non_exhaustive()
    }
}

impl<L, R, const N: usize, const P: usize> Sampled<L, R, N, P>
where
    L: SampledLaw<N, P>,
    R: Reference<N>,
{
    /// The current state (after the last `step`: at the next sample).
    pub fn state(&self) -> &L::State {
        &self.state
    }

    /// The law.
    pub fn law(&self) -> &L {
        self.controller.law()
    }

    /// The law's discrete data.
    pub fn discrete(&self) -> &L::Discrete {
        &self.discrete
    }

    /// The reference filter's discretization, when the law has reference gains.
    pub fn reference_filter(&self) -> Option<&DiscreteFilter<N>> {
        self.reference_filter.as_ref()
    }

    /// The reference, mutably: for a caller that sets each sample before the step, as the C
    /// layer does.
    pub fn reference_mut(&mut self) -> &mut R {
        self.controller.reference_mut()
    }
}

impl<L, R, const N: usize, const P: usize> SampledController<N, P> for Sampled<L, R, N, P>
where
    L: SampledLaw<N, P>,
    R: Reference<N>,
{
    fn period(&self) -> f64 {
        self.period
    }

    fn reset(&mut self, t0: f64, q0: &Vector<N>, qd0: &Vector<N>) {
        self.state = self.controller.initial(t0, q0, qd0);
        self.controller.law.restart(&mut self.discrete);
        self.started = true;
    }

    fn step(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>) -> ControlOutput<N, P> {
        if !self.started {
            self.reset(t, q, qd);
        }
        let desired = self.controller.desired(t, &self.state);
        let out = self
            .controller
            .law
            .step(&mut self.discrete, &mut self.state, t, q, qd, &desired);
        if !out.status.input_not_finite
            && let Some(f) = &self.reference_filter
        {
            let (filter_q, filter_v) = self.state.reference_mut();
            f.step_in_place(filter_q, filter_v, &desired.filter_input);
        }
        out
    }

    fn estimate(&self) -> Vector<P> {
        *self.controller.law.estimate(&self.state)
    }
}
