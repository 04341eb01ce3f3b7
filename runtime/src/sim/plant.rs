//! The simulated robot: a model evaluated at the TRUE parameters, q̈ = D(q;λ)⁻¹(τ − c − g), with
//! the model's Coulomb friction regularized so that an adaptive integrator can cross q̇ = 0.
//!
//! A generated model writes Coulomb friction as F_c·sign(q̇) (sign 0 = 0). That term jumps by
//! 2F_c where a joint reverses and has no sticking state: from rest (sign 0 = 0, then ±1) or
//! where the applied torque is below F_c, q̇ chatters about 0 and the step size collapses (the
//! xArm7, F_c = 0.3–1 N·m on every joint, stops with `StepTooSmall` at t = 0). The plant
//! therefore integrates F_c·tanh(q̇/v_s) in place of F_c·sign(q̇) ([`Friction::Regularized`],
//! v_s = [`REGULARIZATION_VELOCITY`] = 0.01 rad/s by default):
//! - for |q̇| ≥ 3v_s the two differ by at most 2F_c·e^{−6} < 0.5 % of F_c, and they agree in
//!   sign everywhere;
//! - a joint that should stick (|τ_net| < F_c) creeps instead at q̇ = v_s·atanh(τ_net/F_c);
//! - a joint of inertia I that slides to rest travels (I/F_c)·v_s²·π²/12 further than with the
//!   sign, and one breaking away under τ > F_c leads it by δ = F_c·v_s·ln(2τ/(τ − F_c))/(τ + F_c)
//!   in q̇ (runtime/tests/plant_friction.rs pins these closed forms to 1e-9);
//! - the term is stiff, F_c·(D⁻¹)ᵢᵢ/v_s, while |q̇ᵢ| ≲ v_s: 6·10⁵ /s on the xArm7's light
//!   joint 7 at 0.01 rad/s. On the first seconds of the xArm7 sweep's run 0 the integrator
//!   takes 93 steps per 1 ms sample at v_s = 10⁻², 650 at 10⁻³ and 2000 at 10⁻⁴
//!   (`cargo run --release --example arms -- --integration 3 --vs V --gamma 1e-6`).
//!
//! The controller is not told: its model keeps sign(q̇), a plant/model mismatch of at most F_c
//! per joint, confined to |q̇ᵢ| < 3v_s. Where a controller compensates F_c·sign(q̇) itself, a
//! joint moving slowly the wrong way is held there: the compensation exceeds F_c·tanh(q̇/v_s)
//! and the joint creeps at q̇ = v_s·atanh(τ/F_c) unless the feedback overcomes F_c
//! (docs/adaptive-control.md, the xArm7's joint 7).

use crate::manipulator::{Manipulator, Vector};

/// The default regularization velocity v_s (rad/s or m/s) of [`Friction::Regularized`].
pub const REGULARIZATION_VELOCITY: f64 = 1e-2;

/// How the plant integrates the model's Coulomb friction F_c·sign(q̇).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// As generated: F_c·sign(q̇), discontinuous at q̇ = 0 (an arm without Coulomb friction
    /// integrates the same either way).
    Model,
    /// F_c·tanh(q̇/v_s) in place of F_c·sign(q̇) (see the module docs for its effect).
    Regularized {
        /// v_s (rad/s or m/s), positive.
        velocity: f64,
    },
}

impl Default for Friction {
    fn default() -> Self {
        Friction::Regularized {
            velocity: REGULARIZATION_VELOCITY,
        }
    }
}

/// A plant: `model` at `lambda` (P), optionally switching to other parameters at a given time
/// (a payload change), integrating Coulomb friction as `friction` says.
#[derive(Clone, Debug)]
pub struct Plant<M, const N: usize, const P: usize> {
    /// The model.
    pub model: M,
    /// True λ before any change (P).
    pub lambda: Vector<P>,
    /// (t_change, λ after t_change).
    pub change: Option<(f64, Vector<P>)>,
    /// How Coulomb friction is integrated.
    pub friction: Friction,
    /// (λ, F_c at that λ) for `lambda` and the changed λ, so a right-hand side does not extract
    /// F_c again; any other λ is extracted on the spot.
    coulomb: [(Vector<P>, Vector<N>); 2],
}

impl<M: Manipulator<N, P>, const N: usize, const P: usize> Plant<M, N, P> {
    /// A plant with constant parameters and regularized Coulomb friction
    /// ([`Friction::default`]).
    pub fn new(model: M, lambda: Vector<P>) -> Self {
        let at = (lambda, coulomb_torques(&model, &lambda));
        Self {
            model,
            lambda,
            change: None,
            friction: Friction::default(),
            coulomb: [at, at],
        }
    }

    /// The same plant whose parameters become `after` at time `t`.
    pub fn with_change(mut self, t: f64, after: Vector<P>) -> Self {
        self.change = Some((t, after));
        self.coulomb[1] = (after, coulomb_torques(&self.model, &after));
        self
    }

    /// The same plant integrating Coulomb friction as `friction` says.
    pub fn with_friction(mut self, friction: Friction) -> Self {
        self.friction = friction;
        self
    }

    /// The parameters in force on the segment that starts at `t` (a change at t applies from t).
    pub fn lambda_from(&self, t: f64) -> Vector<P> {
        match self.change {
            Some((tc, after)) if t >= tc => after,
            _ => self.lambda,
        }
    }

    /// The Coulomb friction torques F_c (N) of the model at `lambda`.
    pub fn coulomb(&self, lambda: &Vector<P>) -> Vector<N> {
        self.coulomb
            .iter()
            .find(|(l, _)| l == lambda)
            .map_or_else(|| coulomb_torques(&self.model, lambda), |(_, f)| *f)
    }

    /// Forward dynamics q̈ at parameters `lambda` with the plant's friction; zero if D is not
    /// positive definite.
    pub fn acceleration(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        tau: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Vector<N> {
        let d = self.model.mass_matrix(q, lambda);
        let mut rhs =
            tau - self.model.coriolis_and_friction(q, qd, lambda) - self.model.gravity(q, lambda);
        if let Friction::Regularized { velocity } = self.friction {
            let fc = self.coulomb(lambda);
            for i in 0..N {
                if fc[i] != 0.0 {
                    rhs[i] += fc[i] * (sign(qd[i]) - (qd[i] / velocity).tanh());
                }
            }
        }
        d.cholesky().map_or_else(Vector::zeros, |ch| ch.solve(&rhs))
    }
}

/// sign as generated code evaluates it: 0 at 0.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// F_c of `model` at `lambda`, read from c(q, q̇) itself: per joint c(s·1) = s²h + s·b + F_c·sign(s)
/// (Coriolis quadratic, viscous friction linear in q̇), so
/// F_c = [2(c(s) − c(−s)) − (c(2s) − c(−2s))]/2. Entries within rounding of zero (relative to
/// the terms) are zero, so a model without Coulomb friction integrates exactly as before.
pub fn coulomb_torques<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    lambda: &Vector<P>,
) -> Vector<N> {
    let q = Vector::<N>::zeros();
    let c = |s: f64| model.coriolis_and_friction(&q, &Vector::<N>::repeat(s), lambda);
    let (c1, m1, c2, m2) = (c(1.0), c(-1.0), c(2.0), c(-2.0));
    Vector::<N>::from_fn(|i, _| {
        let fc = (2.0 * (c1[i] - m1[i]) - (c2[i] - m2[i])) / 2.0;
        let scale = c1[i].abs() + m1[i].abs() + c2[i].abs() + m2[i].abs();
        if fc.abs() <= 1e-9 * scale.max(f64::MIN_POSITIVE) {
            0.0
        } else {
            fc
        }
    })
}
