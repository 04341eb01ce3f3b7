//! Control laws generic over a [`Manipulator`](crate::Manipulator), and the pieces they share.
//!
//! - [`law`]: the shell every law plugs into — the reference resolver, the flat state, the
//!   continuous and sampled controller impls, [`ConfigError`](law::ConfigError).
//! - The laws: [`nam`], [`slotine_li`], [`composite`], [`computed_torque`].
//! - Their building blocks: [`gains`] (K, Hurwitz-checked), [`filters`] (H and its exact
//!   discretizations), [`reference`](mod@reference) (joint, the paper's input form, task space),
//!   [`robust`] (the modifications every adaptive law applies).
//! - The traits a simulator or a program drives: [`ContinuousController`],
//!   [`SampledController`]; what they return: [`ControlOutput`], [`Status`].
//!
//! Data flow of one evaluation: reference → [`law::resolve`] → q_d, q̇_d, q̈_d, v → the law's
//! torque and update (with [`robust::Modifications`]) → [`ControlOutput`]; the shell advances the
//! reference filter.

pub mod composite;
pub mod computed_torque;
pub mod filters;
pub mod gains;
pub mod law;
pub mod nam;
pub mod normalized;
pub mod reference;
pub mod robust;
pub mod slotine_li;
pub mod tuning;

use crate::manipulator::{Matrix, Vector};

/// Conditions met during one controller evaluation. All `false` is the normal case. Build one
/// as `Status { field: true, ..Status::default() }`: fields may be added.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Status {
    /// D̂(q) = D(q; λ̂) failed its Cholesky factorization (singular or indefinite): adaptation was
    /// held and the torque used the fallback parameters.
    pub mass_matrix_fallback: bool,
    /// The reference's inverse kinematics did not converge.
    pub reference_not_reached: bool,
    /// The measured q or q̇ was not finite: zero torque, state held.
    pub input_not_finite: bool,
    /// The computed torque was not finite and was replaced by zero.
    pub torque_replaced: bool,
    /// A projection of the law's [`Modifications`](robust::Modifications) changed dλ̂/dt or λ̂.
    pub adaptation_projected: bool,
    /// The modifications' saturation clipped the torque.
    pub torque_saturated: bool,
    /// λ̂ or the torque left the sane bounds the controller was given
    /// ([`normalized::SaneBounds`]).
    pub out_of_bounds: bool,
}

impl Status {
    /// Whether no condition was met.
    pub fn is_ok(&self) -> bool {
        *self == Status::default()
    }
}

/// What a controller returns at each evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput<const N: usize, const P: usize> {
    /// Joint torque τ (N).
    pub torque: Vector<N>,
    /// The desired joint position q_d at this time (N).
    pub q_desired: Vector<N>,
    /// The parameter estimate λ̂ in force (P; fixed for the baseline).
    pub lambda_hat: Vector<P>,
    /// What happened.
    pub status: Status,
}

/// A controller whose state is integrated together with the plant's.
pub trait ContinuousController<const N: usize, const P: usize> {
    /// Number of reals in the controller state.
    fn state_len(&self) -> usize;
    /// Writes the initial state for a run from (q0, q̇0) at t0 into `state` (`state_len` long).
    fn initial_state(&mut self, t0: f64, q0: &Vector<N>, qd0: &Vector<N>, state: &mut [f64]);
    /// Torque at (t, q, q̇, state), and the state derivative written into `derivative`.
    fn evaluate(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        state: &[f64],
        derivative: &mut [f64],
    ) -> ControlOutput<N, P>;
}

/// A controller called once per sample period with the torque held in between.
pub trait SampledController<const N: usize, const P: usize> {
    /// The sample period h (s).
    fn period(&self) -> f64;
    /// Restarts from (q0, q̇0) at t0 (the first `step` does this itself when not called).
    fn reset(&mut self, t0: f64, q0: &Vector<N>, qd0: &Vector<N>);
    /// The torque to hold over [t, t + h) given the measurement (q, q̇) at t.
    fn step(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>) -> ControlOutput<N, P>;
    /// The current parameter estimate λ̂ (P): after a `step`, the one the next step starts from.
    /// (A step's [`ControlOutput::lambda_hat`] is the estimate its torque used, which for a law
    /// that updates after the torque is one update behind this.)
    fn estimate(&self) -> Vector<P>;
}

/// Cholesky factor of a symmetric matrix that must be comfortably positive definite: `None` when
/// the factorization fails or a squared pivot is below `min_pivot_ratio` × the largest diagonal.
pub(crate) fn factor_positive_definite<const N: usize>(
    m: &Matrix<N, N>,
    min_pivot_ratio: f64,
) -> Option<nalgebra::Cholesky<f64, nalgebra::Const<N>>> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let scale = m.diagonal().iter().fold(0.0_f64, |a, &x| a.max(x.abs()));
    let ch = m.cholesky()?;
    let l = ch.l_dirty();
    let smallest = (0..N).fold(f64::INFINITY, |a, i| a.min(l[(i, i)] * l[(i, i)]));
    if smallest > min_pivot_ratio * scale {
        Some(ch)
    } else {
        None
    }
}

pub(crate) fn all_finite<const R: usize, const C: usize>(m: &Matrix<R, C>) -> bool {
    m.iter().all(|x| x.is_finite())
}

/// The methods of a [`LawState`](law::LawState) impl whose flat form is the listed matrix fields
/// in order (column-major each, written by [`pack`], read by [`unpack`] into the state `$zero`)
/// and whose reference is `ref_q`, `ref_v`: one definition for every law's state.
macro_rules! flat_state {
    ($zero:expr; $($field:ident),+ $(,)?) => {
        fn write(&self, out: &mut [f64]) {
            $crate::control::pack(out, &[$(self.$field.as_slice()),+]);
        }

        fn read(flat: &[f64]) -> Self {
            let mut s: Self = $zero;
            let mut it = flat.iter();
            $($crate::control::unpack(&mut s.$field, &mut it);)+
            s
        }

        fn reference(&self) -> (&Vector<N>, &Vector<N>) {
            (&self.ref_q, &self.ref_v)
        }

        fn reference_mut(&mut self) -> (&mut Vector<N>, &mut Vector<N>) {
            (&mut self.ref_q, &mut self.ref_v)
        }
    };
}
pub(crate) use flat_state;

/// A law's type — the model it computes with and its checked configuration — with `new` (which
/// runs the configuration's `validate`), `config` and `model`: one definition for every
/// adaptive law, so a new law declares only what is its own.
macro_rules! law_type {
    ($(#[$doc:meta])* $name:ident, $config:ident) => {
        $(#[$doc])*
        #[derive(Clone, Debug)]
        pub struct $name<M, const N: usize, const P: usize> {
            model: M,
            config: $config<N, P>,
        }

        impl<M, const N: usize, const P: usize> $name<M, N, P>
        where
            M: Manipulator<N, P>,
        {
            /// Checks the configuration (`validate`) and keeps it with the model.
            pub fn new(model: M, config: $config<N, P>) -> Result<Self, ConfigError> {
                config.validate()?;
                Ok(Self { model, config })
            }

            /// The configuration.
            pub fn config(&self) -> &$config<N, P> {
                &self.config
            }

            /// The model the controller computes with.
            pub fn model(&self) -> &M {
                &self.model
            }
        }
    };
}
pub(crate) use law_type;

/// Copies matrices into a flat state slice, column-major each, in order; stops at the slice end.
pub(crate) fn pack(out: &mut [f64], parts: &[&[f64]]) {
    let mut slots = out.iter_mut();
    for part in parts {
        // Part first: zip must not draw a slot once the part is exhausted.
        for (x, slot) in part.iter().zip(slots.by_ref()) {
            *slot = *x;
        }
    }
}

/// Reads entries from `source` into `m`, column-major; missing entries become 0.
pub(crate) fn unpack<const R: usize, const C: usize>(
    m: &mut Matrix<R, C>,
    source: &mut core::slice::Iter<'_, f64>,
) {
    for x in m.iter_mut() {
        *x = source.next().copied().unwrap_or(0.0);
    }
}
