//! K. Nam's direct adaptive controller (SPEC.md §3–4).
//!
//! τ = D̂(q)u + Ĉ(q,q̇) + ĝ(q) with D̂, Ĉ, ĝ the model at λ̂; u = K1 q + K2 q̇ + v.
//! Ψ̄ = D̂⁻¹ W(q, q̇, u) with W the model's `regressor`. Filters (all through H):
//! χ = [χq; χv] (2N×P), χ̇q = χv, χ̇v = K1χq + K2χv + Ψ̄; χ̃ (2N), driven by Ψ̄λ̂; the free
//! response x_f (2N) from x(0); in the paper's reference form the desired q_d = H_t(v_ext) (2N).
//! With H = χq: ε = Hλ̂ − χ̃q, ξ = q − q_d + ε − x_f,q and dλ̂/dt = −κ Hᵀ(HHᵀ + δ0 I)⁻¹ξ.
//!
//! Singular or indefinite D̂ (Cholesky fails or a squared pivot falls below
//! `min_pivot_ratio` × max diag): the status says so, dλ̂/dt is held at zero, and D, C, g, Ψ̄ are
//! evaluated at the fallback parameters (continuous time: `NamConfig::fallback_lambda`; sampled:
//! the last λ̂ whose D̂ factored, initially the fallback) — never NaN, and the torque is that of
//! computed torque at a physical parameter set.

use crate::control::filters::{self, DiscreteFilter};
use crate::control::gains::Gains;
use crate::control::reference::{self, Reference, ReferenceStatus};
use crate::control::{self as ctl, ContinuousController, ControlOutput, SampledController, Status};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// How dλ̂/dt is computed in continuous time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptationForm {
    /// (3.10): (HHᵀ + δ0 I)⁻¹ by a Cholesky solve at every evaluation.
    Direct,
    /// (3.11)–(3.14): R = (HHᵀ + δ0 I)⁻¹ carried as a state, Ṙ = −R(Φ + Φᵀ)R, R(0) = I/δ0,
    /// Φ = χv Hᵀ.
    Riccati,
}

/// How λ̂ is advanced over one sample period h in sampled-data operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiscreteUpdate {
    /// λ̂ ← λ̂ − κh HᵀRξ (unstable once κh·‖HᵀRH‖ > 2, e.g. κ = 1000 and h > 2 ms).
    ForwardEuler,
    /// Backward Euler of the law, closed form since ξ is affine in λ̂ with slope H:
    /// (I + κh HᵀRH)Δ = −κh HᵀRξ, λ̂ ← λ̂ + Δ. Stable for every κh > 0 (a contraction of the
    /// error component HΔλ).
    Implicit,
}

/// Why a configuration was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// κ must be finite and ≥ 0.
    Kappa,
    /// δ0 must be finite and > 0.
    Delta0,
    /// λ̂(0), the fallback or the bounds contain a non-finite value, or a lower bound exceeds an
    /// upper one.
    Parameters,
    /// The sample period must be finite and > 0.
    Period,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ConfigError::Kappa => "kappa must be finite and non-negative",
            ConfigError::Delta0 => "delta0 must be finite and positive",
            ConfigError::Parameters => {
                "parameter vectors must be finite with lower <= upper bounds"
            }
            ConfigError::Period => "sample period must be finite and positive",
        })
    }
}

/// Configuration of [`Nam`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamConfig<const N: usize, const P: usize> {
    /// K = [K1 K2].
    pub gains: Gains<N>,
    /// Adaptation gain κ (1/s); 0 turns adaptation off.
    pub kappa: f64,
    /// Regularization δ0 of (HHᵀ + δ0 I)⁻¹.
    pub delta0: f64,
    /// λ̂(0) (P).
    pub lambda0: Vector<P>,
    /// Continuous-time form of the law.
    pub form: AdaptationForm,
    /// Parameters used when D̂ fails to factor (P); should be physical. Default λ̂(0).
    pub fallback_lambda: Vector<P>,
    /// Optional box [lower, upper] that λ̂ is projected onto (a remedy that keeps D̂ positive
    /// definite when the box holds only physical values).
    pub bounds: Option<(Vector<P>, Vector<P>)>,
    /// D̂ counts as singular when a squared Cholesky pivot is below this × its largest diagonal.
    pub min_pivot_ratio: f64,
}

impl<const N: usize, const P: usize> NamConfig<N, P> {
    /// The paper's law with δ0 = 1e-3, the direct form, fallback λ̂(0), no bounds.
    pub fn new(gains: Gains<N>, kappa: f64, lambda0: Vector<P>) -> Self {
        Self {
            gains,
            kappa,
            delta0: 1e-3,
            lambda0,
            form: AdaptationForm::Direct,
            fallback_lambda: lambda0,
            bounds: None,
            min_pivot_ratio: 1e-9,
        }
    }

    fn validate(&self) -> Result<(), ConfigError> {
        if !(self.kappa.is_finite() && self.kappa >= 0.0) {
            return Err(ConfigError::Kappa);
        }
        if !(self.delta0.is_finite() && self.delta0 > 0.0) {
            return Err(ConfigError::Delta0);
        }
        let finite = |v: &Vector<P>| v.iter().all(|x| x.is_finite());
        if !(finite(&self.lambda0)
            && finite(&self.fallback_lambda)
            && self.min_pivot_ratio.is_finite())
        {
            return Err(ConfigError::Parameters);
        }
        if let Some((lo, hi)) = &self.bounds
            && !(finite(lo) && finite(hi) && lo.iter().zip(hi.iter()).all(|(a, b)| a <= b))
        {
            return Err(ConfigError::Parameters);
        }
        Ok(())
    }
}

/// The controller state; in continuous time it is integrated as the flat vector of
/// [`NamState::LEN`] reals written by [`NamState::write`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamState<const N: usize, const P: usize> {
    /// λ̂ (P).
    pub lambda: Vector<P>,
    /// χq = H = H_t(Ψ̄) (N×P).
    pub chi_q: Matrix<N, P>,
    /// χv = χ̇q (N×P).
    pub chi_v: Matrix<N, P>,
    /// χ̃q = H_t(Ψ̄λ̂) (N).
    pub chit_q: Vector<N>,
    /// χ̃v (N).
    pub chit_v: Vector<N>,
    /// Free response C e^{Acl t} x(0): position part (N).
    pub free_q: Vector<N>,
    /// Free response, velocity part (N).
    pub free_v: Vector<N>,
    /// q_d = H_t(v_ext) in the paper's reference form (N); zero otherwise.
    pub ref_q: Vector<N>,
    /// Its derivative (N).
    pub ref_v: Vector<N>,
    /// R = (HHᵀ + δ0 I)⁻¹ (N×N), integrated in the Riccati form.
    pub r: Matrix<N, N>,
}

impl<const N: usize, const P: usize> NamState<N, P> {
    /// Number of reals in the flat state: P + 2NP + 6N + N².
    pub const LEN: usize = P + 2 * N * P + 6 * N + N * N;

    /// The state at the start of a run from x(0) = (q0, q̇0).
    pub fn initial(lambda0: &Vector<P>, delta0: f64, q0: &Vector<N>, qd0: &Vector<N>) -> Self {
        Self {
            lambda: *lambda0,
            chi_q: Matrix::zeros(),
            chi_v: Matrix::zeros(),
            chit_q: Vector::zeros(),
            chit_v: Vector::zeros(),
            free_q: *q0,
            free_v: *qd0,
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
            r: Matrix::identity() / delta0,
        }
    }

    /// All zeros (the shape of a derivative).
    pub fn zeros() -> Self {
        Self {
            lambda: Vector::zeros(),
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

    /// Writes the flat form (fields in declaration order, matrices column-major) into `out`.
    pub fn write(&self, out: &mut [f64]) {
        ctl::pack(
            out,
            &[
                self.lambda.as_slice(),
                self.chi_q.as_slice(),
                self.chi_v.as_slice(),
                self.chit_q.as_slice(),
                self.chit_v.as_slice(),
                self.free_q.as_slice(),
                self.free_v.as_slice(),
                self.ref_q.as_slice(),
                self.ref_v.as_slice(),
                self.r.as_slice(),
            ],
        );
    }

    /// Reads the flat form written by [`write`](Self::write); missing entries read as 0.
    pub fn read(flat: &[f64]) -> Self {
        let mut s = Self::zeros();
        let mut it = flat.iter();
        ctl::unpack(&mut s.lambda, &mut it);
        ctl::unpack(&mut s.chi_q, &mut it);
        ctl::unpack(&mut s.chi_v, &mut it);
        ctl::unpack(&mut s.chit_q, &mut it);
        ctl::unpack(&mut s.chit_v, &mut it);
        ctl::unpack(&mut s.free_q, &mut it);
        ctl::unpack(&mut s.free_v, &mut it);
        ctl::unpack(&mut s.ref_q, &mut it);
        ctl::unpack(&mut s.ref_v, &mut it);
        ctl::unpack(&mut s.r, &mut it);
        s
    }

    /// The augmented error ξ = q − q_d + Hλ̂ − χ̃q − x_f,q given the measured q and q_d (N).
    pub fn xi(&self, q: &Vector<N>, q_desired: &Vector<N>) -> Vector<N> {
        q - q_desired + self.chi_q * self.lambda - self.chit_q - self.free_q
    }
}

/// Everything one evaluation of the law produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamEvaluation<const N: usize, const P: usize> {
    /// Torque, q_d, λ̂ and status.
    pub output: ControlOutput<N, P>,
    /// Ψ̄ = D̂⁻¹W(q, q̇, u) (N×P), at the fallback parameters when D̂ failed.
    pub psi: Matrix<N, P>,
    /// u = Kx + v (N).
    pub u: Vector<N>,
    /// ξ (N).
    pub xi: Vector<N>,
    /// Input of the q_d filter (v_ext in the paper's form, else 0) (N).
    pub reference_input: Vector<N>,
}

/// Nam's controller on model `M` following reference `R` (see the module docs).
pub struct Nam<M, R, const N: usize, const P: usize> {
    model: M,
    reference: R,
    config: NamConfig<N, P>,
}

impl<M, R, const N: usize, const P: usize> Nam<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    /// Checks the configuration (the gains were checked Hurwitz when built).
    pub fn new(model: M, reference: R, config: NamConfig<N, P>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            model,
            reference,
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &NamConfig<N, P> {
        &self.config
    }

    /// The model the controller computes with.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The reference.
    pub fn reference_mut(&mut self) -> &mut R {
        &mut self.reference
    }

    /// The initial state for x(0) = (q0, q̇0).
    pub fn initial(&self, q0: &Vector<N>, qd0: &Vector<N>) -> NamState<N, P> {
        NamState::initial(&self.config.lambda0, self.config.delta0, q0, qd0)
    }

    /// Evaluates the control law at (t, q, q̇) in state `state`; `fallback` is used when D̂ fails.
    pub fn evaluate_law(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &NamState<N, P>,
        fallback: &Vector<P>,
    ) -> NamEvaluation<N, P> {
        let mut status = Status::default();
        let (desired, reference_status) = self.reference.desired(t);
        status.reference_not_reached = reference_status != ReferenceStatus::Ok;
        let resolved = reference::resolve(&desired, &self.config.gains, &state.ref_q);
        if !(ctl::all_finite(q)
            && ctl::all_finite(qd)
            && ctl::all_finite(&resolved.v)
            && ctl::all_finite(&resolved.q_desired))
        {
            status.input_not_finite = true;
            return NamEvaluation {
                output: ControlOutput {
                    torque: Vector::zeros(),
                    q_desired: resolved.q_desired,
                    lambda_hat: state.lambda,
                    status,
                },
                psi: Matrix::zeros(),
                u: Vector::zeros(),
                xi: Vector::zeros(),
                reference_input: Vector::zeros(),
            };
        }
        let u = self.config.gains.feedback(q, qd) + resolved.v;
        let w = self.model.regressor(q, qd, &u);
        let mut used = state.lambda;
        let mut d = self.model.mass_matrix(q, &used);
        let mut factor = ctl::factor_positive_definite(&d, self.config.min_pivot_ratio);
        if factor.is_none() {
            status.mass_matrix_fallback = true;
            used = *fallback;
            d = self.model.mass_matrix(q, &used);
            factor = ctl::factor_positive_definite(&d, self.config.min_pivot_ratio);
        }
        let psi = match &factor {
            Some(ch) => ch.solve(&w),
            None => Matrix::zeros(),
        };
        let mut torque = d * u + self.model.coriolis(q, qd, &used) + self.model.gravity(q, &used);
        if !ctl::all_finite(&torque) {
            status.torque_replaced = true;
            let f = fallback;
            torque = self.model.mass_matrix(q, f) * u
                + self.model.coriolis(q, qd, f)
                + self.model.gravity(q, f);
            if !ctl::all_finite(&torque) {
                torque = Vector::zeros();
            }
        }
        let psi = if ctl::all_finite(&psi) {
            psi
        } else {
            Matrix::zeros()
        };
        NamEvaluation {
            output: ControlOutput {
                torque,
                q_desired: resolved.q_desired,
                lambda_hat: state.lambda,
                status,
            },
            psi,
            u,
            xi: state.xi(q, &resolved.q_desired),
            reference_input: resolved.filter_input,
        }
    }

    /// Continuous time: the evaluation at (t, q, q̇, state) and dstate/dt.
    pub fn derivative(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &NamState<N, P>,
    ) -> (NamEvaluation<N, P>, NamState<N, P>) {
        let fallback = self.config.fallback_lambda;
        let ev = self.evaluate_law(t, q, qd, state, &fallback);
        let mut ds = NamState::zeros();
        if ev.output.status.input_not_finite {
            return (ev, ds);
        }
        let gains = &self.config.gains;
        (ds.chi_q, ds.chi_v) = filters::derivative(gains, &state.chi_q, &state.chi_v, &ev.psi);
        (ds.chit_q, ds.chit_v) = filters::derivative(
            gains,
            &state.chit_q,
            &state.chit_v,
            &(ev.psi * state.lambda),
        );
        (ds.free_q, ds.free_v) =
            filters::derivative(gains, &state.free_q, &state.free_v, &Vector::zeros());
        (ds.ref_q, ds.ref_v) =
            filters::derivative(gains, &state.ref_q, &state.ref_v, &ev.reference_input);
        let h = &state.chi_q;
        if self.config.form == AdaptationForm::Riccati {
            let phi = state.chi_v * h.transpose();
            ds.r = -(state.r * (phi + phi.transpose()) * state.r);
        }
        if self.config.kappa > 0.0 && !ev.output.status.mass_matrix_fallback {
            let r_xi = match self.config.form {
                AdaptationForm::Riccati => Some(state.r * ev.xi),
                AdaptationForm::Direct => (h * h.transpose()
                    + Matrix::<N, N>::identity() * self.config.delta0)
                    .cholesky()
                    .map(|ch| ch.solve(&ev.xi)),
            };
            if let Some(r_xi) = r_xi {
                let rate = h.transpose() * r_xi * (-self.config.kappa);
                if ctl::all_finite(&rate) {
                    ds.lambda = project_rate(&state.lambda, &rate, self.config.bounds.as_ref());
                }
            }
        }
        (ev, ds)
    }

    /// Turns this controller into a sampled-data one at period `h` (exact ZOH filters).
    pub fn sampled(
        self,
        h: f64,
        update: DiscreteUpdate,
    ) -> Result<SampledNam<M, R, N, P>, ConfigError> {
        let filter = DiscreteFilter::new(&self.config.gains, h).ok_or(ConfigError::Period)?;
        let state = self.initial(&Vector::zeros(), &Vector::zeros());
        let last_valid = self.config.fallback_lambda;
        Ok(SampledNam {
            nam: self,
            filter,
            update,
            state,
            last_valid,
            started: false,
        })
    }
}

/// Zeroes the rate components that would push λ̂ out of its box.
fn project_rate<const P: usize>(
    lambda: &Vector<P>,
    rate: &Vector<P>,
    bounds: Option<&(Vector<P>, Vector<P>)>,
) -> Vector<P> {
    let Some((lo, hi)) = bounds else { return *rate };
    Vector::<P>::from_fn(|i, _| {
        let r = rate[i];
        if (lambda[i] <= lo[i] && r < 0.0) || (lambda[i] >= hi[i] && r > 0.0) {
            0.0
        } else {
            r
        }
    })
}

fn clamp_to<const P: usize>(
    lambda: &Vector<P>,
    bounds: Option<&(Vector<P>, Vector<P>)>,
) -> Vector<P> {
    let Some((lo, hi)) = bounds else {
        return *lambda;
    };
    Vector::<P>::from_fn(|i, _| lambda[i].max(lo[i]).min(hi[i]))
}

impl<M, R, const N: usize, const P: usize> ContinuousController<N, P> for Nam<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    fn state_len(&self) -> usize {
        NamState::<N, P>::LEN
    }

    fn initial_state(&mut self, _t0: f64, q0: &Vector<N>, qd0: &Vector<N>, state: &mut [f64]) {
        self.initial(q0, qd0).write(state);
    }

    fn evaluate(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &[f64],
        derivative: &mut [f64],
    ) -> ControlOutput<N, P> {
        let s = NamState::read(state);
        let (ev, ds) = self.derivative(t, q, qd, &s);
        ds.write(derivative);
        ev.output
    }
}

/// [`Nam`] sampled at a fixed period: the filters advance by their exact ZOH discretization and
/// λ̂ by a [`DiscreteUpdate`]. At each sample: λ̂ is updated from ξ(t_k), then the torque is
/// computed with the new λ̂, then the filters advance to t_k + h with Ψ̄(t_k) held. R is formed
/// directly as (HHᵀ + δ0 I)⁻¹ (the Riccati form is a continuous-time device).
pub struct SampledNam<M, R, const N: usize, const P: usize> {
    nam: Nam<M, R, N, P>,
    filter: DiscreteFilter<N>,
    update: DiscreteUpdate,
    state: NamState<N, P>,
    last_valid: Vector<P>,
    started: bool,
}

impl<M, R, const N: usize, const P: usize> SampledNam<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    /// The current controller state.
    pub fn state(&self) -> &NamState<N, P> {
        &self.state
    }

    /// The exact discretization in use.
    pub fn filter(&self) -> &DiscreteFilter<N> {
        &self.filter
    }

    /// The λ̂ increment of one period for the error ξ and H = χq.
    fn increment(&self, h_mat: &Matrix<N, P>, xi: &Vector<N>) -> Option<Vector<P>> {
        let cfg = &self.nam.config;
        let gain = cfg.kappa * self.filter.period();
        let s = h_mat * h_mat.transpose() + Matrix::<N, N>::identity() * cfg.delta0;
        let ch = s.cholesky()?;
        let rhs = h_mat.transpose() * ch.solve(xi) * (-gain);
        let delta = match self.update {
            DiscreteUpdate::ForwardEuler => rhs,
            DiscreteUpdate::Implicit => {
                let g = Matrix::<P, P>::identity() + h_mat.transpose() * ch.solve(h_mat) * gain;
                g.cholesky()?.solve(&rhs)
            }
        };
        ctl::all_finite(&delta).then_some(delta)
    }
}

impl<M, R, const N: usize, const P: usize> SampledController<N, P> for SampledNam<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    fn period(&self) -> f64 {
        self.filter.period()
    }

    fn reset(&mut self, _t0: f64, q0: &Vector<N>, qd0: &Vector<N>) {
        self.state = self.nam.initial(q0, qd0);
        self.last_valid = self.nam.config.fallback_lambda;
        self.started = true;
    }

    fn step(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>) -> ControlOutput<N, P> {
        if !self.started {
            self.reset(t, q, qd);
        }
        let before = self.state;
        let fallback = self.last_valid;
        // ξ(t_k) needs q_d(t_k); evaluate once at the current λ̂ to get it.
        let probe = self.nam.evaluate_law(t, q, qd, &self.state, &fallback);
        if probe.output.status.input_not_finite {
            return probe.output;
        }
        if self.nam.config.kappa > 0.0
            && let Some(delta) = self.increment(&self.state.chi_q, &probe.xi)
        {
            self.state.lambda = clamp_to(
                &(self.state.lambda + delta),
                self.nam.config.bounds.as_ref(),
            );
        }
        let mut ev = self.nam.evaluate_law(t, q, qd, &self.state, &fallback);
        if ev.output.status.mass_matrix_fallback {
            // Hold adaptation: keep λ̂ from before this sample.
            self.state.lambda = before.lambda;
            ev.output.lambda_hat = before.lambda;
        } else {
            self.last_valid = self.state.lambda;
        }
        ev.output.status.reference_not_reached |= probe.output.status.reference_not_reached;
        let s = &mut self.state;
        (s.chi_q, s.chi_v) = self.filter.step(&s.chi_q, &s.chi_v, &ev.psi);
        (s.chit_q, s.chit_v) = self.filter.step(&s.chit_q, &s.chit_v, &(ev.psi * s.lambda));
        (s.free_q, s.free_v) = self.filter.step(&s.free_q, &s.free_v, &Vector::zeros());
        (s.ref_q, s.ref_v) = self.filter.step(&s.ref_q, &s.ref_v, &ev.reference_input);
        ev.output
    }
}
