//! The simulated robot: a model evaluated at the TRUE parameters, q̈ = D(q;λ)⁻¹(τ − C − g).

use crate::manipulator::{Manipulator, Vector};

/// A plant: `model` at `lambda` (P), optionally switching to other parameters at a given time
/// (a payload change).
#[derive(Clone, Debug)]
pub struct Plant<M, const N: usize, const P: usize> {
    /// The model.
    pub model: M,
    /// True λ before any change (P).
    pub lambda: Vector<P>,
    /// (t_change, λ after t_change).
    pub change: Option<(f64, Vector<P>)>,
}

impl<M: Manipulator<N, P>, const N: usize, const P: usize> Plant<M, N, P> {
    /// A plant with constant parameters.
    pub fn new(model: M, lambda: Vector<P>) -> Self {
        Self {
            model,
            lambda,
            change: None,
        }
    }

    /// The same plant whose parameters become `after` at time `t`.
    pub fn with_change(mut self, t: f64, after: Vector<P>) -> Self {
        self.change = Some((t, after));
        self
    }

    /// The parameters in force on the segment that starts at `t` (a change at t applies from t).
    pub fn lambda_from(&self, t: f64) -> Vector<P> {
        match self.change {
            Some((tc, after)) if t >= tc => after,
            _ => self.lambda,
        }
    }

    /// Forward dynamics q̈ at parameters `lambda`; zero if D is not positive definite.
    pub fn acceleration(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        tau: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Vector<N> {
        let d = self.model.mass_matrix(q, lambda);
        let rhs =
            tau - self.model.coriolis_and_friction(q, qd, lambda) - self.model.gravity(q, lambda);
        d.cholesky().map_or_else(Vector::zeros, |ch| ch.solve(&rhs))
    }
}
