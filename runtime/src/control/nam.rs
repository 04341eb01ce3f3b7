//! K. Nam's direct adaptive controller.
//!
//! Control: τ = D̂(q)u + Ĉ(q,q̇) + ĝ(q) with D̂, Ĉ, ĝ the model at λ̂, u = K1 q + K2 q̇ + v, and
//! v = H_t⁻¹(q_d) from the [`Reference`](crate::control::reference::Reference).
//!
//! Adaptation, with Ψ̄ = D̂⁻¹ Ψ(q, q̇, u) (Ψ the model's `regressor`) and every filter the
//! closed loop H(s) = (s²I − K2 s − K1)⁻¹:
//!
//! - χ = [χq; χv] (2N×P): χ̇q = χv, χ̇v = K1χq + K2χv + Ψ̄, χ(0) = 0; H = H_t(Ψ̄) = χq;
//! - χ̃ (2N): the same filter driven by Ψ̄λ̂;
//! - the free response x_f (2N) of x(0) − x_d(0) (x_d(0) = 0 in the paper's form, where q_d is
//!   the zero-state response to v), so that on the perturbed linear model ξ = H·(λ̂ − λ) exactly;
//!   when the modifications' saturation clips τ, x_f is also driven by the defect
//!   u_eff − u = D̂⁻¹(τ_clipped − τ), which keeps that identity under saturation;
//! - in the paper's form ([`Desired::Input`](crate::control::reference::Desired)) q_d = H_t(v)
//!   is itself a filter state (2N);
//! - ε = Hλ̂ − χ̃q, ξ = q − q_d + ε − x_f,q, and dλ̂/dt = −κ ΓHᵀ(HΓHᵀ + δ0 I)⁻¹ξ (3.10), or the
//!   equivalent R-ODE (3.11)–(3.14) with R(0) = I/δ0 and Ṙ = −R(Φ + Φᵀ)R, Φ = χv ΓHᵀ.
//!   Γ = diag([`NamConfig::gamma`]) is the metric of the parameter space: Γ = I is the paper's
//!   law (the minimum-Euclidean-norm correction); Γᵢ = sᵢ² with sᵢ a parameter's magnitude is
//!   the same law in the relative parameters λᵢ/sᵢ, which keeps a kg·m² inertia of 10⁻³ from
//!   taking the correction a 4 kg mass should (see [`NamConfig::gamma`]).
//!
//! [`Nam`] plugs into the shell of [`law`](crate::control::law): `Controller::new(nam,
//! reference)` runs it in continuous time (state and state derivative integrated with the
//! plant), `.sampled(h)` at a fixed period (the filters advance by their exact discretization,
//! λ̂ by the configured [`DiscreteUpdate`], the held torque is evaluated at the
//! [`EvaluationPoint`]; see [`NamDiscrete`] for the order of a sample).
//!
//! [`Modifications`] (projection, σ-modification, dead zone, saturation) act on the rate
//! (continuous) or the new estimate (sampled); [`Modifications::none`] leaves the law exactly as
//! above.
//!
//! Singular or indefinite D̂ (its Cholesky factorization fails, or a squared pivot falls below
//! `min_pivot_ratio` × its largest diagonal entry): [`Status::mass_matrix_fallback`] is set,
//! adaptation is held (dλ̂/dt = 0, or the sampled update is refused), and D, C, g and Ψ̄ are
//! evaluated at a physical parameter set instead — continuous time: `fallback_lambda`; sampled:
//! the last λ̂ whose D̂ factored at the evaluation point (initially `fallback_lambda`). The torque is then
//! that of computed torque at those parameters: finite and bounded. A non-finite measurement gives
//! zero torque with [`Status::input_not_finite`] and leaves the state unchanged.
//!
//! Nothing here allocates or panics.

use crate::control::filters::{self, DiscreteFilter};
use crate::control::gains::Gains;
use crate::control::law::{
    ConfigError, ContinuousLaw, DesiredMotion, Discretization, LawState, SampledLaw,
};
use crate::control::robust::Modifications;
use crate::control::{self as ctl, ControlOutput, Status};
use crate::linalg;
use crate::manipulator::{Manipulator, Matrix, Vector};

/// How dλ̂/dt is computed in continuous time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptationForm {
    /// (3.10): (HHᵀ + δ0 I)⁻¹ξ by a Cholesky solve at every evaluation.
    Direct,
    /// (3.11)–(3.14): R = (HΓHᵀ + δ0 I)⁻¹ carried as a state, Ṙ = −R(Φ + Φᵀ)R, R(0) = I/δ0,
    /// Φ = χv ΓHᵀ.
    Riccati,
}

/// How λ̂ is advanced over one sample period h in sampled-data operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiscreteUpdate {
    /// λ̂ ← λ̂ − κh HᵀRξ. On the linear model (ξ = HΔλ) it multiplies the error along each right
    /// singular vector of H (singular value σ) by 1 − κh·σ²/(σ² + δ0): unstable once that
    /// factor passes −1, i.e. for κh > 2 as soon as σ² ≫ δ0 (κ = 1000: h > 2 ms).
    ForwardEuler,
    /// Backward Euler of the law, in closed form because ξ is affine in λ̂ with slope H:
    /// (I + κh HᵀRH)Δ = −κh HᵀRξ, λ̂ ← λ̂ + Δ, solved as Δ = −κh Hᵀ((1 + κh)HHᵀ + δ0 I)⁻¹ξ
    /// (an N×N system, however large P). On the linear model the error becomes
    /// (I + κh HᵀRH)⁻¹Δλ: a factor 1/(1 + κh·σ²/(σ² + δ0)) ∈ (0, 1] per direction, for every
    /// κh > 0.
    Implicit,
}

/// Configuration of [`Nam`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamConfig<const N: usize, const P: usize> {
    /// K = [K1 K2] (Hurwitz-checked when built).
    pub gains: Gains<N>,
    /// Adaptation gain κ (1/s); 0 turns adaptation off.
    pub kappa: f64,
    /// Diagonal of the metric Γ (P, each > 0; default all 1, the paper's law). The update is
    /// Nam's law in μ = Γ^{-1/2}λ: with the Euclidean metric the correction of ξ goes to the
    /// parameters whose columns of H are largest per unit, which on a 7-joint arm are the small
    /// inertias of the distal links (a few 10⁻³ kg·m²); measured on the Panda they grew to 50×
    /// their magnitude until the sampled update became unstable (docs/adaptive-control.md).
    pub gamma: Vector<P>,
    /// Regularization δ0 of (HHᵀ + δ0 I)⁻¹.
    pub delta0: f64,
    /// λ̂(0) (P).
    pub lambda_hat0: Vector<P>,
    /// Continuous-time form of the law.
    pub form: AdaptationForm,
    /// Parameters the torque uses while D̂ fails to factor (P); should be physical. Default λ̂(0).
    pub fallback_lambda: Vector<P>,
    /// D̂ counts as singular when a squared Cholesky pivot is below this × its largest diagonal.
    pub min_pivot_ratio: f64,
    /// How λ̂ advances over one period when sampled.
    pub update: DiscreteUpdate,
    /// Robust modifications of the update and the torque; [`Modifications::none`] is the paper's
    /// law.
    pub modifications: Modifications<N, P>,
    /// Where the sampled law evaluates the torque and Ψ̄ it holds over a period.
    pub evaluation_point: EvaluationPoint,
}

/// The state at which the sampled law evaluates the torque and Ψ̄ that it holds over
/// [t_k, t_k + h). The feedback u_k = K x_k + v_k is always formed at the sample, as the
/// sampled-loop filters assume.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EvaluationPoint {
    /// At the measured (q_k, q̇_k). The held torque is then right only at t_k: the plant's
    /// mean acceleration over the period misses u_k by O(h) (half a period of its drift), which
    /// the filters do not model and the adaptation reads as a parameter error. On the paper's
    /// example at 1 ms: 1.5e-3 m RMS and λ̂ off by 0.084.
    Sample,
    /// At the middle of the period, predicted with the commanded acceleration:
    /// q_m = q_k + (h/2) q̇_k + (h²/8) u_k, q̇_m = q̇_k + (h/2) u_k. The acceleration is then
    /// u_k (+ Ψ̄Δλ) at the midpoint and, by the midpoint rule, the plant's state at t_k + h is
    /// the sampled loop's to O(h³) per period: the residual is O(h²) (4.3e-7 m at 1 ms on the
    /// paper's example, λ̂ within 8.4e-5).
    PredictedMidpoint,
}

impl EvaluationPoint {
    /// The state (q, q̇) at which the torque and Ψ̄ are evaluated for the sample (q, q̇) at period
    /// h with the commanded acceleration u.
    pub fn state<const N: usize>(
        self,
        q: &Vector<N>,
        qd: &Vector<N>,
        u: &Vector<N>,
        h: f64,
    ) -> (Vector<N>, Vector<N>) {
        match self {
            EvaluationPoint::Sample => (*q, *qd),
            EvaluationPoint::PredictedMidpoint => {
                (q + qd * (0.5 * h) + u * (0.125 * h * h), qd + u * (0.5 * h))
            }
        }
    }
}

impl<const N: usize, const P: usize> NamConfig<N, P> {
    /// The paper's law: δ0 = 1e-3, the direct form, fallback λ̂(0), pivot ratio 1e-9, the
    /// implicit sampled update, no modifications; sampled, the torque at the predicted midpoint
    /// of each period.
    pub fn new(gains: Gains<N>, kappa: f64, lambda_hat0: Vector<P>) -> Self {
        Self {
            gains,
            kappa,
            gamma: Vector::repeat(1.0),
            delta0: 1e-3,
            lambda_hat0,
            form: AdaptationForm::Direct,
            fallback_lambda: lambda_hat0,
            min_pivot_ratio: 1e-9,
            update: DiscreteUpdate::Implicit,
            modifications: Modifications::none(),
            evaluation_point: EvaluationPoint::PredictedMidpoint,
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.kappa.is_finite() && self.kappa >= 0.0)
            || !self.gamma.iter().all(|g| g.is_finite() && *g > 0.0)
        {
            return Err(ConfigError::AdaptationGain);
        }
        if !(self.delta0.is_finite() && self.delta0 > 0.0) {
            return Err(ConfigError::Regularization);
        }
        if !ctl::all_finite(&self.lambda_hat0) {
            return Err(ConfigError::InitialEstimate);
        }
        if !ctl::all_finite(&self.fallback_lambda) {
            return Err(ConfigError::Fallback);
        }
        if !(self.min_pivot_ratio.is_finite() && self.min_pivot_ratio >= 0.0) {
            return Err(ConfigError::PivotRatio);
        }
        self.modifications
            .validate()
            .map_err(ConfigError::Modifications)
    }
}

/// The controller state; in continuous time it is integrated as the flat vector of
/// [`NamState::LEN`] reals written by [`NamState::write`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamState<const N: usize, const P: usize> {
    /// λ̂ (P).
    pub lambda_hat: Vector<P>,
    /// χq = H = H_t(Ψ̄) (N×P).
    pub chi_q: Matrix<N, P>,
    /// χv = χ̇q (N×P).
    pub chi_v: Matrix<N, P>,
    /// χ̃q = H_t(Ψ̄λ̂) (N).
    pub chit_q: Vector<N>,
    /// χ̃v (N).
    pub chit_v: Vector<N>,
    /// Free response C e^{Acl t}(x(0) − x_d(0)): position part (N).
    pub free_q: Vector<N>,
    /// Free response, velocity part (N).
    pub free_v: Vector<N>,
    /// q_d = H_t(v) in the paper's reference form (N); unused (zero) otherwise.
    pub ref_q: Vector<N>,
    /// Its derivative (N).
    pub ref_v: Vector<N>,
    /// R = (HΓHᵀ + δ0 I)⁻¹ (N×N), integrated in the Riccati form (otherwise it stays I/δ0).
    pub r: Matrix<N, N>,
}

impl<const N: usize, const P: usize> NamState<N, P> {
    /// The state at the start of a run whose initial tracking error is x(0) − x_d(0) =
    /// (`q_error`, `qd_error`).
    pub fn initial(
        lambda_hat0: &Vector<P>,
        delta0: f64,
        q_error: &Vector<N>,
        qd_error: &Vector<N>,
    ) -> Self {
        Self {
            r: Matrix::identity() / delta0,
            lambda_hat: *lambda_hat0,
            free_q: *q_error,
            free_v: *qd_error,
            ..Self::zeros()
        }
    }

    /// All zeros (the shape of a derivative).
    pub fn zeros() -> Self {
        Self {
            lambda_hat: Vector::zeros(),
            chi_q: Matrix::zeros(),
            chi_v: Matrix::zeros(),
            chit_q: Vector::zeros(),
            chit_v: Vector::zeros(),
            free_q: Vector::zeros(),
            free_v: Vector::zeros(),
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
            r: Matrix::zeros(),
        }
    }

    /// ε = Hλ̂ − χ̃q (3.6)/(4.21) (N).
    pub fn epsilon(&self) -> Vector<N> {
        self.chi_q * self.lambda_hat - self.chit_q
    }

    /// ξ = q − q_d + ε − x_f,q (3.8) for the measured q and the desired q_d (N).
    pub fn xi(&self, q: &Vector<N>, q_desired: &Vector<N>) -> Vector<N> {
        q - q_desired + self.epsilon() - self.free_q
    }
}

/// The flat form: fields in declaration order, matrices column-major.
impl<const N: usize, const P: usize> LawState<N> for NamState<N, P> {
    /// P + 2NP + 6N + N².
    const LEN: usize = P + 2 * N * P + 6 * N + N * N;

    ctl::flat_state!(Self::zeros(); lambda_hat, chi_q, chi_v, chit_q, chit_v, free_q, free_v, ref_q, ref_v, r);
}

/// Everything one evaluation of the law produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamEvaluation<const N: usize, const P: usize> {
    /// Torque, q_d, λ̂ and status.
    pub output: ControlOutput<N, P>,
    /// Ψ̄ = D̂⁻¹Ψ(q, q̇, u) (N×P), at the fallback parameters when D̂ failed.
    pub psi: Matrix<N, P>,
    /// u = Kx + v (N).
    pub u: Vector<N>,
    /// ξ at the λ̂ in force before this evaluation (N).
    pub xi: Vector<N>,
    /// Input of the q_d filter (v in the paper's form, else 0) (N).
    pub reference_input: Vector<N>,
    /// u_eff − u when the modifications' saturation clipped τ (N); the input of the
    /// free-response filter. Zero otherwise.
    pub saturation_defect: Vector<N>,
}

impl<const N: usize, const P: usize> NamEvaluation<N, P> {
    fn not_finite(q_desired: Vector<N>, lambda: Vector<P>, mut status: Status) -> Self {
        status.input_not_finite = true;
        Self {
            output: ControlOutput {
                torque: Vector::zeros(),
                q_desired,
                lambda_hat: lambda,
                status,
            },
            psi: Matrix::zeros(),
            u: Vector::zeros(),
            xi: Vector::zeros(),
            reference_input: Vector::zeros(),
            saturation_defect: Vector::zeros(),
        }
    }
}

/// What the torque computation hands to the adaptation (Ψ̄ is written into the caller's matrix).
struct LawTerms<const N: usize> {
    torque: Vector<N>,
    /// Which candidate parameter set was used.
    index: usize,
    /// u_eff − u caused by torque saturation (zero without it).
    defect: Vector<N>,
}

/// Nam's law on model `M` (see the module docs): a [`ContinuousLaw`] and a [`SampledLaw`].
#[derive(Clone, Debug)]
pub struct Nam<M, const N: usize, const P: usize> {
    model: M,
    config: NamConfig<N, P>,
}

impl<M, const N: usize, const P: usize> Nam<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// Checks the configuration (the gains were checked Hurwitz when built).
    pub fn new(model: M, config: NamConfig<N, P>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self { model, config })
    }

    /// The configuration.
    pub fn config(&self) -> &NamConfig<N, P> {
        &self.config
    }

    /// The model the controller computes with.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The Cholesky-checked D(q; λ) when it is comfortably positive definite.
    fn factor(
        &self,
        q: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Option<(Matrix<N, N>, nalgebra::Cholesky<f64, nalgebra::Const<N>>)> {
        let d = self.model.mass_matrix(q, lambda);
        ctl::factor_positive_definite(&d, self.config.min_pivot_ratio).map(|ch| (d, ch))
    }

    /// Torque, Ψ̄ and the saturation defect at the parameters `candidates` in order of
    /// preference: the first whose D̂ factors is used; if none does, the last is used with Ψ̄ = 0.
    /// Returns the index used.
    ///
    /// When the modifications' saturation clips τ, the acceleration the plant receives is that of
    /// u_eff = u + D̂⁻¹(τ_clipped − τ) rather than u. The defect u_eff − u drives the
    /// free-response filter (so ξ stays H·Δλ on the linear model instead of blaming the
    /// parameters for the clipping) and Ψ̄ is evaluated at u_eff. Ψ̄ goes into `psi` (an out
    /// parameter: the sampled step would otherwise copy the N×P matrix on its way out).
    fn torque_and_regressor(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        u: &Vector<N>,
        candidates: &[&Vector<P>],
        status: &mut Status,
        psi: &mut Matrix<N, P>,
    ) -> LawTerms<N> {
        let mut chosen = None;
        for (i, lambda) in candidates.iter().enumerate() {
            if let Some(f) = self.factor(q, lambda) {
                chosen = Some((i, f));
                break;
            }
        }
        let last = candidates.len().saturating_sub(1);
        let (index, d, factor) = match chosen {
            Some((i, (d, ch))) => (i, d, Some(ch)),
            None => match candidates.get(last) {
                Some(l) => (last, self.model.mass_matrix(q, l), None),
                None => {
                    psi.fill(0.0);
                    return LawTerms {
                        torque: Vector::zeros(),
                        index: 0,
                        defect: Vector::zeros(),
                    };
                }
            },
        };
        if index != 0 || factor.is_none() {
            status.mass_matrix_fallback = true;
        }
        let mut torque = match candidates.get(index) {
            Some(l) => {
                d * u + self.model.coriolis_and_friction(q, qd, l) + self.model.gravity(q, l)
            }
            None => Vector::zeros(),
        };
        if !ctl::all_finite(&torque) {
            status.torque_replaced = true;
            torque = Vector::zeros();
        }
        let mut defect = Vector::zeros();
        if !self.config.modifications.is_identity() {
            let limited = self.config.modifications.limit_torque(&torque);
            status.torque_saturated |= limited.saturated;
            if limited.saturated
                && let Some(ch) = &factor
            {
                let dv = ch.solve(&(limited.torque - torque));
                if ctl::all_finite(&dv) {
                    defect = dv;
                }
            }
            torque = limited.torque;
        }
        match &factor {
            Some(ch) => {
                *psi = self.model.regressor(q, qd, &(u + defect));
                linalg::cholesky_solve_in_place(ch, psi);
                if !ctl::all_finite(psi) {
                    psi.fill(0.0);
                }
            }
            None => psi.fill(0.0),
        }
        LawTerms {
            torque,
            index,
            defect,
        }
    }

    /// The torque τ = D̂(q)u + Ĉ(q,q̇) + ĝ(q) with u = K1 q + K2 q̇ + v, and Ψ̄ = D̂⁻¹Ψ(q,q̇,u) and
    /// ξ = q − q_d + ε − x_f,q, at (q, q̇) in `state` for the resolved `desired` motion;
    /// `fallback` replaces λ̂ when D̂ fails to factor.
    pub fn evaluate_law(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &NamState<N, P>,
        fallback: &Vector<P>,
    ) -> NamEvaluation<N, P> {
        let mut status = desired.status;
        if !inputs_finite(q, qd, desired) {
            return NamEvaluation::not_finite(desired.q, state.lambda_hat, status);
        }
        let u = self.config.gains.feedback(q, qd) + desired.v;
        let mut psi = Matrix::zeros();
        let terms = self.torque_and_regressor(
            q,
            qd,
            &u,
            &[&state.lambda_hat, fallback],
            &mut status,
            &mut psi,
        );
        NamEvaluation {
            output: ControlOutput {
                torque: terms.torque,
                q_desired: desired.q,
                lambda_hat: state.lambda_hat,
                status,
            },
            psi,
            u,
            xi: state.xi(q, &desired.q),
            reference_input: desired.filter_input,
            saturation_defect: terms.defect,
        }
    }

    /// HΓ: H with column i scaled by Γᵢ (N×P).
    fn weighted(&self, h: &Matrix<N, P>) -> Matrix<N, P> {
        let mut hg = *h;
        for (i, mut col) in hg.column_iter_mut().enumerate() {
            col *= self.config.gamma[i];
        }
        hg
    }

    /// −κ ΓHᵀ(HΓHᵀ + δ0 I)⁻¹ξ with the inverse taken directly or as the integrated R.
    fn raw_rate(&self, state: &NamState<N, P>, xi: &Vector<N>) -> Option<Vector<P>> {
        let h = &state.chi_q;
        let hg = self.weighted(h);
        let r_xi = match self.config.form {
            AdaptationForm::Riccati => Some(state.r * xi),
            AdaptationForm::Direct => regularized_gram(&hg, h, self.config.delta0)
                .cholesky()
                .map(|ch| ch.solve(xi)),
        }?;
        let rate = hg.tr_mul(&r_xi) * (-self.config.kappa);
        ctl::all_finite(&rate).then_some(rate)
    }

    /// The λ̂ increment of one period h for the error ξ and H = χq.
    fn increment(&self, h: f64, h_mat: &Matrix<N, P>, xi: &Vector<N>) -> Option<Vector<P>> {
        let cfg = &self.config;
        let gain = cfg.kappa * h;
        let hg = self.weighted(h_mat);
        let delta = match cfg.update {
            DiscreteUpdate::ForwardEuler => {
                let ch = regularized_gram(&hg, h_mat, cfg.delta0).cholesky()?;
                hg.tr_mul(&ch.solve(xi)) * (-gain)
            }
            DiscreteUpdate::Implicit => implicit_increment(&hg, h_mat, xi, gain, cfg.delta0)?,
        };
        ctl::all_finite(&delta).then_some(delta)
    }
}

impl<M, const N: usize, const P: usize> ContinuousLaw<N, P> for Nam<M, N, P>
where
    M: Manipulator<N, P>,
{
    type State = NamState<N, P>;

    fn reference_gains(&self) -> Option<&Gains<N>> {
        Some(&self.config.gains)
    }

    fn estimate<'a>(&'a self, state: &'a NamState<N, P>) -> &'a Vector<P> {
        &state.lambda_hat
    }

    /// x(0) − x_d(0) from the reference at t0 (x_d(0) = 0 in the paper's form, where q_d is the
    /// zero-state response to v) starts the free response.
    fn initial(
        &mut self,
        _t0: f64,
        q0: &Vector<N>,
        qd0: &Vector<N>,
        desired: &mut dyn FnMut() -> DesiredMotion<N>,
    ) -> NamState<N, P> {
        let d = desired();
        let (q_error, qd_error) = if ctl::all_finite(&d.q) && ctl::all_finite(&d.qd) {
            (q0 - d.q, qd0 - d.qd)
        } else {
            (*q0, *qd0)
        };
        NamState::initial(
            &self.config.lambda_hat0,
            self.config.delta0,
            &q_error,
            &qd_error,
        )
    }

    fn derivative(
        &mut self,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &NamState<N, P>,
    ) -> (ControlOutput<N, P>, NamState<N, P>) {
        let fallback = self.config.fallback_lambda;
        let mut ev = self.evaluate_law(q, qd, desired, state, &fallback);
        let mut ds = NamState::zeros();
        if ev.output.status.input_not_finite {
            return (ev.output, ds);
        }
        let gains = &self.config.gains;
        (ds.chi_q, ds.chi_v) = filters::derivative(gains, &state.chi_q, &state.chi_v, &ev.psi);
        (ds.chit_q, ds.chit_v) = filters::derivative(
            gains,
            &state.chit_q,
            &state.chit_v,
            &(ev.psi * state.lambda_hat),
        );
        (ds.free_q, ds.free_v) =
            filters::derivative(gains, &state.free_q, &state.free_v, &ev.saturation_defect);
        if self.config.form == AdaptationForm::Riccati {
            let phi = state.chi_v * self.weighted(&state.chi_q).transpose();
            ds.r = -(state.r * (phi + phi.transpose()) * state.r);
        }
        let status = &mut ev.output.status;
        if self.config.kappa > 0.0 && !status.mass_matrix_fallback {
            let raw = self.raw_rate(state, &ev.xi).unwrap_or_else(Vector::zeros);
            let mods = &self.config.modifications;
            ds.lambda_hat = if mods.is_identity() {
                raw
            } else {
                let adjusted = mods.continuous_rate(
                    &self.model,
                    q,
                    &state.lambda_hat,
                    &raw,
                    ev.xi.norm(),
                    status.torque_saturated,
                );
                status.adaptation_projected |= adjusted.projected;
                adjusted.value
            };
        }
        (ev.output, ds)
    }
}

/// Nam's sampled-time data: the filters' discretization and what the law remembers between
/// samples.
///
/// At each sample t_k: ξ(t_k) is formed with the reference read once, λ̂ advanced by the
/// [`DiscreteUpdate`] (then by the modifications), u_k = K x_k + v_k, the torque and Ψ̄ computed
/// with the new λ̂ at the [`EvaluationPoint`] (default: the predicted midpoint of the period),
/// and the filters advanced to t_k + h by their exact discretization ([`Discretization`]) with
/// that Ψ̄ held. In the paper's reference form q_d is the discretized filter's response to v, so
/// it is the model trajectory of the sampled loop. R is formed directly as (HHᵀ + δ0 I)⁻¹ (the
/// Riccati form is a continuous-time device). If D̂ at the new λ̂ fails to factor at the
/// evaluation point, the update is refused (λ̂ kept) and the status says so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamDiscrete<const N: usize, const P: usize> {
    filter: DiscreteFilter<N>,
    last_valid: Vector<P>,
    saturated: bool,
}

impl<const N: usize, const P: usize> NamDiscrete<N, P> {
    /// The exact discretization of χ, χ̃ and the free response.
    pub fn filter(&self) -> &DiscreteFilter<N> {
        &self.filter
    }

    /// The last λ̂ whose D̂ factored at the evaluation point (the sampled fallback).
    pub fn last_valid(&self) -> &Vector<P> {
        &self.last_valid
    }
}

impl<M, const N: usize, const P: usize> SampledLaw<N, P> for Nam<M, N, P>
where
    M: Manipulator<N, P>,
{
    type Discrete = NamDiscrete<N, P>;

    fn discretize(
        &self,
        h: f64,
        discretization: Discretization,
    ) -> Result<NamDiscrete<N, P>, ConfigError> {
        Ok(NamDiscrete {
            filter: discretization.filter(&self.config.gains, h)?,
            last_valid: self.config.fallback_lambda,
            saturated: false,
        })
    }

    fn restart(&self, discrete: &mut NamDiscrete<N, P>) {
        discrete.last_valid = self.config.fallback_lambda;
        discrete.saturated = false;
    }

    fn step(
        &mut self,
        discrete: &mut NamDiscrete<N, P>,
        state: &mut NamState<N, P>,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P> {
        let mut status = desired.status;
        if !inputs_finite(q, qd, desired) {
            return NamEvaluation::not_finite(desired.q, state.lambda_hat, status).output;
        }
        let h = discrete.filter.period();
        let previous = state.lambda_hat;
        let xi = state.xi(q, &desired.q);
        let cfg = &self.config;
        let mut candidate = previous;
        if cfg.kappa > 0.0 {
            let raw = self
                .increment(h, &state.chi_q, &xi)
                .unwrap_or_else(Vector::zeros);
            candidate = if cfg.modifications.is_identity() {
                previous + raw
            } else {
                let adjusted = cfg.modifications.sampled_update(
                    &self.model,
                    q,
                    &previous,
                    &raw,
                    h,
                    xi.norm(),
                    discrete.saturated,
                );
                status.adaptation_projected |= adjusted.projected;
                adjusted.value
            };
        }
        let u = cfg.gains.feedback(q, qd) + desired.v;
        let (q_eval, qd_eval) = cfg.evaluation_point.state(q, qd, &u, h);
        let last_valid = discrete.last_valid;
        let mut psi = Matrix::zeros();
        let terms = self.torque_and_regressor(
            &q_eval,
            &qd_eval,
            &u,
            &[&candidate, &previous, &last_valid],
            &mut status,
            &mut psi,
        );
        let (torque, used) = (terms.torque, terms.index);
        // Only an estimate whose D̂ factored is kept; otherwise the update is refused.
        state.lambda_hat = if used == 0 { candidate } else { previous };
        match used {
            0 => discrete.last_valid = candidate,
            1 => discrete.last_valid = previous,
            _ => {}
        }
        discrete.saturated = status.torque_saturated;
        let filter = &discrete.filter;
        let psi_lambda = psi * state.lambda_hat;
        filter.step_in_place(&mut state.chi_q, &mut state.chi_v, &psi);
        filter.step_in_place(&mut state.chit_q, &mut state.chit_v, &psi_lambda);
        filter.step_in_place(&mut state.free_q, &mut state.free_v, &terms.defect);
        ControlOutput {
            torque,
            q_desired: desired.q,
            lambda_hat: state.lambda_hat,
            status,
        }
    }
}

fn inputs_finite<const N: usize>(
    q: &Vector<N>,
    qd: &Vector<N>,
    desired: &DesiredMotion<N>,
) -> bool {
    ctl::all_finite(q)
        && ctl::all_finite(qd)
        && ctl::all_finite(&desired.v)
        && ctl::all_finite(&desired.q)
        && ctl::all_finite(&desired.filter_input)
}

/// The backward-Euler increment Δ = −g (I + g ΓHᵀRH)⁻¹ΓHᵀRξ with R = (HΓHᵀ + δ0 I)⁻¹ and
/// g = κh, computed as −g ΓHᵀ((1 + g)HΓHᵀ + δ0 I)⁻¹ξ (push-through identity): one N×N
/// factorization instead of a P×P one, which is what keeps the step cheap when P ≫ N. `hg` is
/// HΓ.
fn implicit_increment<const N: usize, const P: usize>(
    hg: &Matrix<N, P>,
    h: &Matrix<N, P>,
    xi: &Vector<N>,
    gain: f64,
    delta0: f64,
) -> Option<Vector<P>> {
    let system = hg * h.transpose() * (1.0 + gain) + Matrix::<N, N>::identity() * delta0;
    Some(hg.tr_mul(&system.cholesky()?.solve(xi)) * (-gain))
}

/// HΓHᵀ + δ0 I (N×N) from `hg` = HΓ and H.
fn regularized_gram<const N: usize, const P: usize>(
    hg: &Matrix<N, P>,
    h: &Matrix<N, P>,
    delta0: f64,
) -> Matrix<N, N> {
    hg * h.transpose() + Matrix::<N, N>::identity() * delta0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The predicted midpoint is exact for motion at the commanded acceleration.
    #[test]
    fn predicted_midpoint_is_exact_at_constant_acceleration() {
        let (q, qd, u) = (
            Vector::<2>::new(0.3, -1.1),
            Vector::<2>::new(2.0, 0.5),
            Vector::<2>::new(-4.0, 7.0),
        );
        let h = 0.01;
        let (qm, qdm) = EvaluationPoint::PredictedMidpoint.state(&q, &qd, &u, h);
        let t = h / 2.0;
        assert!((qm - (q + qd * t + u * (t * t / 2.0))).norm() < 1e-15);
        assert!((qdm - (qd + u * t)).norm() < 1e-15);
        assert_eq!(EvaluationPoint::Sample.state(&q, &qd, &u, h), (q, qd));
    }

    /// The N×N form of the implicit step equals the P×P system it replaces, for the Euclidean
    /// and a weighted metric: (I + g ΓHᵀRH)Δ = −g ΓHᵀRξ, R = (HΓHᵀ + δ0 I)⁻¹, by explicit
    /// inverses.
    #[test]
    fn implicit_increment_equals_the_full_system() {
        let h = Matrix::<2, 5>::from_fn(|i, j| ((3 * i + 7 * j) % 11) as f64 / 5.0 - 1.0);
        let xi = Vector::<2>::new(0.3, -1.2);
        for weights in [
            Vector::<5>::repeat(1.0),
            Vector::<5>::new(1e-4, 2.0, 0.5, 9.0, 1e-2),
        ] {
            let gamma = Matrix::<5, 5>::from_diagonal(&weights);
            let hg = h * gamma;
            for (gain, delta0) in [(0.01, 1e-3), (5.0, 1e-3), (200.0, 1e-6), (1.0, 0.5)] {
                let r = (h * gamma * h.transpose() + Matrix::<2, 2>::identity() * delta0)
                    .try_inverse()
                    .unwrap();
                let full = Matrix::<5, 5>::identity() + gamma * h.transpose() * r * h * gain;
                let expected =
                    full.try_inverse().unwrap() * gamma * h.transpose() * r * xi * (-gain);
                let got = implicit_increment(&hg, &h, &xi, gain, delta0).unwrap();
                assert!(
                    (got - expected).norm() <= 1e-12 * expected.norm().max(1.0),
                    "{got} {expected}"
                );
            }
        }
    }
}
