//! The non-adaptive baseline: the same feedback as [`Nam`](crate::control::nam::Nam) with λ̂
//! fixed, τ = D(q;λ)u + C(q,q̇;λ) + g(q;λ), u = K1 q + K2 q̇ + v.
//!
//! Its only state is the q_d filter of the paper's reference form (2N reals: q_d then q̇_d).

use crate::control::filters::{self, DiscreteFilter};
use crate::control::gains::Gains;
use crate::control::reference::{self, Reference, ReferenceStatus};
use crate::control::{self as ctl, ContinuousController, ControlOutput, SampledController, Status};
use crate::manipulator::{Manipulator, Vector};

/// Computed torque with fixed parameters λ (P).
pub struct ComputedTorque<M, R, const N: usize, const P: usize> {
    model: M,
    reference: R,
    gains: Gains<N>,
    lambda: Vector<P>,
    filter: Option<DiscreteFilter<N>>,
    ref_q: Vector<N>,
    ref_v: Vector<N>,
}

impl<M, R, const N: usize, const P: usize> ComputedTorque<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    /// Computed torque on `model` at parameters `lambda`.
    pub fn new(model: M, reference: R, gains: Gains<N>, lambda: Vector<P>) -> Self {
        Self {
            model,
            reference,
            gains,
            lambda,
            filter: None,
            ref_q: Vector::zeros(),
            ref_v: Vector::zeros(),
        }
    }

    /// The same controller sampled at period `h`; `None` for an invalid period or one too long
    /// for the sampled loop to be stable. The q_d filter of the paper's reference form is
    /// discretized as the sampled loop ([`DiscreteFilter::sampled_loop`]), like the sampled
    /// [`Nam`](crate::control::nam::Nam), so both follow the same model trajectory.
    pub fn sampled(mut self, h: f64) -> Option<Self> {
        self.filter = Some(DiscreteFilter::sampled_loop(&self.gains, h)?);
        Some(self)
    }

    /// Torque and reference filter input at (t, q, q̇) with the q_d filter at `ref_q`.
    fn law(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        ref_q: &Vector<N>,
    ) -> (ControlOutput<N, P>, Vector<N>) {
        let mut status = Status::default();
        let (desired, rs) = self.reference.desired(t);
        status.reference_not_reached = rs != ReferenceStatus::Ok;
        let resolved = reference::resolve(&desired, &self.gains, ref_q);
        let mut torque = Vector::zeros();
        if ctl::all_finite(q) && ctl::all_finite(qd) && ctl::all_finite(&resolved.v) {
            let u = self.gains.feedback(q, qd) + resolved.v;
            torque = self.model.mass_matrix(q, &self.lambda) * u
                + self.model.coriolis(q, qd, &self.lambda)
                + self.model.gravity(q, &self.lambda);
            if !ctl::all_finite(&torque) {
                status.torque_replaced = true;
                torque = Vector::zeros();
            }
        } else {
            status.input_not_finite = true;
        }
        (
            ControlOutput {
                torque,
                q_desired: resolved.q_desired,
                lambda_hat: self.lambda,
                status,
            },
            resolved.filter_input,
        )
    }
}

impl<M, R, const N: usize, const P: usize> ContinuousController<N, P> for ComputedTorque<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    fn state_len(&self) -> usize {
        2 * N
    }

    fn initial_state(&mut self, _t0: f64, _q0: &Vector<N>, _qd0: &Vector<N>, state: &mut [f64]) {
        state.iter_mut().for_each(|x| *x = 0.0);
    }

    fn evaluate(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &[f64],
        derivative: &mut [f64],
    ) -> ControlOutput<N, P> {
        let mut it = state.iter();
        let (mut rq, mut rv) = (Vector::<N>::zeros(), Vector::<N>::zeros());
        ctl::unpack(&mut rq, &mut it);
        ctl::unpack(&mut rv, &mut it);
        let (out, input) = self.law(t, q, qd, &rq);
        let (dq, dv) = filters::derivative(&self.gains, &rq, &rv, &input);
        ctl::pack(derivative, &[dq.as_slice(), dv.as_slice()]);
        out
    }
}

impl<M, R, const N: usize, const P: usize> SampledController<N, P> for ComputedTorque<M, R, N, P>
where
    M: Manipulator<N, P>,
    R: Reference<N>,
{
    /// The period given to [`ComputedTorque::sampled`] (0 if it was not made sampled).
    fn period(&self) -> f64 {
        self.filter.map_or(0.0, |f| f.period())
    }

    fn reset(&mut self, _t0: f64, _q0: &Vector<N>, _qd0: &Vector<N>) {
        self.ref_q = Vector::zeros();
        self.ref_v = Vector::zeros();
    }

    fn step(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>) -> ControlOutput<N, P> {
        let rq = self.ref_q;
        let (out, input) = self.law(t, q, qd, &rq);
        if let Some(f) = self.filter {
            (self.ref_q, self.ref_v) = f.step(&self.ref_q, &self.ref_v, &input);
        }
        out
    }
}
