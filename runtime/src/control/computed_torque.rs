//! The non-adaptive baseline: the same feedback as [`Nam`](crate::control::nam::Nam) with λ
//! fixed, τ = D(q;λ)u + C(q,q̇;λ) + g(q;λ), u = K1 q + K2 q̇ + v.
//!
//! Its only state is the reference filter of the paper's form (2N reals: q_d then q̇_d), which the
//! shell of [`law`](crate::control::law) integrates or, sampled, advances by the same
//! discretization as the sampled [`Nam`](crate::control::nam::Nam), so both follow the same model
//! trajectory.

use crate::control::gains::Gains;
use crate::control::law::{
    ConfigError, ContinuousLaw, DesiredMotion, Discretization, LawState, SampledLaw,
};
use crate::control::{self as ctl, ControlOutput};
use crate::manipulator::{Manipulator, Vector};

/// Computed torque with fixed parameters λ (P).
#[derive(Clone, Debug)]
pub struct ComputedTorque<M, const N: usize, const P: usize> {
    model: M,
    gains: Gains<N>,
    lambda: Vector<P>,
}

impl<M, const N: usize, const P: usize> ComputedTorque<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// Computed torque on `model` with gains K at parameters `lambda`;
    /// [`ConfigError::InitialEstimate`] when λ is not finite.
    pub fn new(model: M, gains: Gains<N>, lambda: Vector<P>) -> Result<Self, ConfigError> {
        if !ctl::all_finite(&lambda) {
            return Err(ConfigError::InitialEstimate);
        }
        Ok(Self {
            model,
            gains,
            lambda,
        })
    }

    /// τ = D(q;λ)u + C(q,q̇;λ) + g(q;λ) with u = K1 q + K2 q̇ + v; zero torque and
    /// `input_not_finite` for a non-finite measurement or v.
    fn law(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P> {
        let mut status = desired.status;
        let mut torque = Vector::zeros();
        if ctl::all_finite(q) && ctl::all_finite(qd) && ctl::all_finite(&desired.v) {
            let u = self.gains.feedback(q, qd) + desired.v;
            torque = self.model.mass_matrix(q, &self.lambda) * u
                + self.model.coriolis_and_friction(q, qd, &self.lambda)
                + self.model.gravity(q, &self.lambda);
            if !ctl::all_finite(&torque) {
                status.torque_replaced = true;
                torque = Vector::zeros();
            }
        } else {
            status.input_not_finite = true;
        }
        ControlOutput {
            torque,
            q_desired: desired.q,
            lambda_hat: self.lambda,
            status,
        }
    }
}

/// Computed torque's state: the reference filter of the paper's form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputedTorqueState<const N: usize> {
    /// q_d of the paper's reference form (N); unused for joint trajectories.
    pub ref_q: Vector<N>,
    /// q̇_d (N).
    pub ref_v: Vector<N>,
}

impl<const N: usize> ComputedTorqueState<N> {
    /// The filter at rest.
    pub fn zeros() -> Self {
        Self {
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
        }
    }
}

/// The flat form: q_d, then q̇_d.
impl<const N: usize> LawState<N> for ComputedTorqueState<N> {
    /// 2N.
    const LEN: usize = 2 * N;

    ctl::flat_state!(Self::zeros(); ref_q, ref_v);
}

impl<M, const N: usize, const P: usize> ContinuousLaw<N, P> for ComputedTorque<M, N, P>
where
    M: Manipulator<N, P>,
{
    type State = ComputedTorqueState<N>;

    fn reference_gains(&self) -> Option<&Gains<N>> {
        Some(&self.gains)
    }

    /// The fixed λ.
    fn estimate<'a>(&'a self, _state: &'a ComputedTorqueState<N>) -> &'a Vector<P> {
        &self.lambda
    }

    fn initial(
        &mut self,
        _t0: f64,
        _q0: &Vector<N>,
        _qd0: &Vector<N>,
        _desired: &mut dyn FnMut() -> DesiredMotion<N>,
    ) -> ComputedTorqueState<N> {
        ComputedTorqueState::zeros()
    }

    fn derivative(
        &mut self,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        _state: &ComputedTorqueState<N>,
    ) -> (ControlOutput<N, P>, ComputedTorqueState<N>) {
        (self.law(q, qd, desired), ComputedTorqueState::zeros())
    }
}

impl<M, const N: usize, const P: usize> SampledLaw<N, P> for ComputedTorque<M, N, P>
where
    M: Manipulator<N, P>,
{
    /// Nothing: the reference filter is the shell's.
    type Discrete = ();

    fn discretize(&self, _h: f64, _discretization: Discretization) -> Result<(), ConfigError> {
        Ok(())
    }

    fn step(
        &mut self,
        _discrete: &mut (),
        _state: &mut ComputedTorqueState<N>,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P> {
        self.law(q, qd, desired)
    }
}
