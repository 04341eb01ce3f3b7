//! Slotine–Li sampled with a normalized parameter update whose adaptation stiffness is bounded
//! for any Γ and any size of the regressor.
//!
//! The error system of Slotine–Li is D ṡ = −K_D s + Yλ̃, dλ̃/dt = −ΓYᵀs: near s = 0 a
//! mass-spring system whose stiffness ΓYᵀD⁻¹Y grows with Γ and with Y², and Y grows with
//! q̇r = q̇_d − Λe (Coriolis terms are quadratic in it) during every transient. Forward Euler of
//! dλ̂/dt = −ΓYᵀs (the plain sampled law) then lets the estimate run away within a few samples
//! once ω·h or that stiffness is large (measured in docs/adaptive-control.md).
//!
//! The update here is, with D̂ = D(q; λ_nominal) and the cap ω_a:
//!
//! λ̂_{k+1} = λ̂_k − hΓYᵀ(D̂ + YΓYᵀ/ω_a²)⁻¹D̂ s
//!
//! (an N×N Cholesky solve, however large P). Where YΓYᵀ ≪ ω_a²D̂ it is Slotine–Li's
//! λ̂ − hΓYᵀs; where Y or Γ is large the torque change it causes per second,
//! YΓYᵀ(D̂ + YΓYᵀ/ω_a²)⁻¹D̂s, stays below ω_a²·D̂s in the D̂-norm: the parameter loop never
//! runs faster than ω_a, however Γ is chosen. The torque law is Slotine–Li's unchanged
//! ([`tracking`]); in continuous time the same normalized rate replaces −ΓYᵀs. The robust
//! modifications apply through
//! [`Modifications::sampled_update`](crate::control::robust::Modifications::sampled_update).
//!
//! The status flags [`Status::out_of_bounds`](crate::control::Status::out_of_bounds) when λ̂
//! leaves the sane box of [`SaneBounds`] or |τᵢ| exceeds its limit: the controller keeps running
//! (the caller decides), but a run that looks fine by its status is then one that is fine.

use crate::control::gains::Gains;
use crate::control::law::{ConfigError, ContinuousLaw, DesiredMotion, Discretization, SampledLaw};
use crate::control::robust::ParameterBox;
use crate::control::slotine_li::{SlotineLi, SlotineLiState, not_finite, tracking};
use crate::control::{self as ctl, ControlOutput};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// Where an estimate or a torque stops being plausible.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SaneBounds<const N: usize, const P: usize> {
    /// λ̂ is flagged outside this box.
    pub parameters: ParameterBox<P>,
    /// |τᵢ| is flagged above this (N).
    pub torque: Vector<N>,
}

impl<const N: usize, const P: usize> SaneBounds<N, P> {
    /// λ̂ within ±`fraction`·|λ_nominal,i| (at least ±`floor`) of the nominal λ, |τᵢ| ≤ `torque`.
    pub fn around(nominal: &Vector<P>, fraction: f64, floor: f64, torque: Vector<N>) -> Self {
        Self {
            parameters: ParameterBox::relative(nominal, fraction, floor),
            torque,
        }
    }

    /// Whether λ̂ or τ is outside the bounds (or not finite).
    pub fn violated(&self, lambda: &Vector<P>, torque: &Vector<N>) -> bool {
        let inside = lambda.iter().all(|x| x.is_finite())
            && (0..P).all(|i| {
                self.parameters.lower[i] <= lambda[i] && lambda[i] <= self.parameters.upper[i]
            })
            && (0..N).all(|i| torque[i].is_finite() && torque[i].abs() <= self.torque[i]);
        !inside
    }
}

/// The normalized increment −hΓYᵀ(D̂ + YΓYᵀ/ω_a²)⁻¹D̂s; `None` when the N×N system does not
/// factor (D̂ not positive definite) or the result is not finite.
pub fn normalized_increment<const N: usize, const P: usize>(
    mass: &Matrix<N, N>,
    regressor: &Matrix<N, P>,
    gamma: &Vector<P>,
    s: &Vector<N>,
    h: f64,
    cap: f64,
) -> Option<Vector<P>> {
    let gy = Matrix::<P, N>::from_fn(|i, j| gamma[i] * regressor[(j, i)]);
    let system = mass + regressor * gy * (1.0 / (cap * cap));
    let ch = ctl::factor_positive_definite(&system, 0.0)?;
    let delta = gy * ch.solve(&(mass * s)) * -h;
    ctl::all_finite(&delta).then_some(delta)
}

/// Slotine–Li with the normalized update (see the module docs): a [`ContinuousLaw`] and a
/// [`SampledLaw`] for the shell (`Controller::new(law, reference).sampled(h)`).
#[derive(Clone, Debug)]
pub struct NormalizedSlotineLi<M, const N: usize, const P: usize> {
    law: SlotineLi<M, N, P>,
    cap: f64,
    nominal: Vector<P>,
    bounds: Option<SaneBounds<N, P>>,
}

impl<M, const N: usize, const P: usize> NormalizedSlotineLi<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// `law` with adaptation-stiffness cap `cap` = ω_a (rad/s, e.g.
    /// [`ModelTuning::adaptation_cap`](crate::control::tuning::ModelTuning::adaptation_cap)),
    /// D̂ evaluated at `nominal`.
    pub fn new(law: SlotineLi<M, N, P>, cap: f64, nominal: Vector<P>) -> Result<Self, ConfigError> {
        if !(cap.is_finite() && cap > 0.0) {
            return Err(ConfigError::AdaptationGain);
        }
        if !ctl::all_finite(&nominal) {
            return Err(ConfigError::InitialEstimate);
        }
        Ok(Self {
            law,
            cap,
            nominal,
            bounds: None,
        })
    }

    /// Flags λ̂ or τ outside `bounds` in the status.
    pub fn with_bounds(mut self, bounds: SaneBounds<N, P>) -> Self {
        self.bounds = Some(bounds);
        self
    }

    /// The normalized rate (or increment over `h`) and the output at one evaluation.
    fn evaluate(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        lambda: &Vector<P>,
        h: f64,
    ) -> (ControlOutput<N, P>, Option<(Vector<P>, f64, bool)>) {
        let cfg = self.law.config();
        let Some(tr) = tracking(self.law.model(), cfg, q, qd, desired, lambda) else {
            return (not_finite(desired, lambda), None);
        };
        let mut out = ControlOutput {
            torque: tr.torque,
            q_desired: desired.q,
            lambda_hat: *lambda,
            status: tr.status,
        };
        if let Some(b) = &self.bounds {
            out.status.out_of_bounds = b.violated(lambda, &tr.torque);
        }
        let mass = self.law.model().mass_matrix(q, &self.nominal);
        let increment =
            normalized_increment(&mass, &tr.regressor, &cfg.gamma, &tr.sliding.s, h, self.cap)
                .unwrap_or_else(Vector::zeros);
        (
            out,
            Some((increment, tr.sliding.s.norm(), tr.status.torque_saturated)),
        )
    }
}

impl<M, const N: usize, const P: usize> ContinuousLaw<N, P> for NormalizedSlotineLi<M, N, P>
where
    M: Manipulator<N, P>,
{
    type State = SlotineLiState<N, P>;

    fn reference_gains(&self) -> Option<&Gains<N>> {
        self.law.config().reference_gains.as_ref()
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
        SlotineLiState::initial(&self.law.config().lambda_hat0)
    }

    /// dλ̂/dt = −ΓYᵀ(D̂ + YΓYᵀ/ω_a²)⁻¹D̂s, through the continuous modifications.
    fn derivative(
        &mut self,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &SlotineLiState<N, P>,
    ) -> (ControlOutput<N, P>, SlotineLiState<N, P>) {
        let mut ds = SlotineLiState::initial(&Vector::zeros());
        let (mut out, rate) = self.evaluate(q, qd, desired, &state.lambda_hat, 1.0);
        if let Some((raw, error, saturated)) = rate {
            let adjusted = self.law.config().modifications.continuous_rate(
                self.law.model(),
                q,
                &state.lambda_hat,
                &raw,
                error,
                saturated,
            );
            ds.lambda_hat = adjusted.value;
            out.status.adaptation_projected = adjusted.projected;
        }
        (out, ds)
    }
}

impl<M, const N: usize, const P: usize> SampledLaw<N, P> for NormalizedSlotineLi<M, N, P>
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
        let (mut out, increment) = self.evaluate(q, qd, desired, &state.lambda_hat, *h);
        if let Some((increment, error, saturated)) = increment {
            let adjusted = self.law.config().modifications.sampled_update(
                self.law.model(),
                q,
                &state.lambda_hat,
                &increment,
                *h,
                error,
                saturated,
            );
            state.lambda_hat = adjusted.value;
            out.status.adaptation_projected = adjusted.projected;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd() -> Matrix<2, 2> {
        Matrix::<2, 2>::new(2.0, 0.3, 0.3, 0.5)
    }

    fn regressor() -> Matrix<2, 3> {
        Matrix::<2, 3>::new(1.0, -0.4, 2.0, 0.2, 3.0, -1.0)
    }

    /// Small Γ: the update is Slotine–Li's forward Euler −hΓYᵀs to first order in Γ.
    #[test]
    fn small_gains_give_slotine_li() {
        let gamma = Vector::<3>::new(1e-6, 2e-6, 3e-6);
        let s = Vector::<2>::new(0.3, -0.7);
        let h = 1e-3;
        let got = normalized_increment(&spd(), &regressor(), &gamma, &s, h, 10.0).unwrap();
        let euler = (regressor().transpose() * s).component_mul(&gamma) * -h;
        assert!(
            (got - euler).norm() <= 1e-6 * euler.norm(),
            "{got} vs {euler}"
        );
    }

    /// Huge Γ: the torque change per second stays below ω_a²·‖D̂s‖ (in the D̂⁻¹ norm), where
    /// forward Euler's grows with Γ.
    #[test]
    fn the_torque_rate_is_bounded_for_any_gain() {
        let s = Vector::<2>::new(0.3, -0.7);
        let (h, cap) = (1e-3, 10.0);
        let d = spd();
        let d_inv = d.try_inverse().unwrap();
        let norm = |tau: &Vector<2>| tau.dot(&(d_inv * tau)).sqrt();
        let bound = cap * cap * norm(&(d * s));
        for scale in [1.0, 1e3, 1e6, 1e9] {
            let gamma = Vector::<3>::new(1.0, 2.0, 0.5) * scale;
            let delta = normalized_increment(&d, &regressor(), &gamma, &s, h, cap).unwrap();
            let rate = regressor() * delta / h;
            assert!(norm(&rate) <= bound * (1.0 + 1e-9), "Γ × {scale}: {rate}");
            let euler = regressor() * (regressor().transpose() * s).component_mul(&gamma);
            if scale >= 1e3 {
                assert!(
                    norm(&euler) > 10.0 * bound,
                    "forward Euler is not bounded here"
                );
            }
        }
    }

    #[test]
    fn indefinite_mass_is_refused() {
        let d = Matrix::<2, 2>::new(1.0, 0.0, 0.0, -1.0);
        let s = Vector::<2>::new(0.3, -0.7);
        let gamma = Vector::<3>::repeat(1e-9);
        assert!(normalized_increment(&d, &regressor(), &gamma, &s, 1e-3, 1.0).is_none());
    }
}
