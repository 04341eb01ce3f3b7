//! The sampled controllers behind the C functions: caller-provided storage holding a
//! [`Sampled`] law whose reference is the joint sample the caller sets before each step.
//!
//! Every C function is a monomorphic wrapper (written by [`c_controllers!`]) around one of the
//! generic functions here, so the logic exists once for every law and model.

use crate::status;
use core::mem::MaybeUninit;
use dynreg::control::reference::{Desired, JointSample, Reference, ReferenceStatus};
use dynreg::{Controller, Matrix, SampledController, SampledLaw, Vector};

/// The reference of a controller driven from C: the last sample given to `set_reference`.
#[derive(Clone, Copy, Debug, Default)]
pub struct HeldSample<const N: usize>(pub Option<JointSample<N>>);

impl<const N: usize> Reference<N> for HeldSample<N> {
    fn desired(&mut self, _t: f64) -> (Desired<N>, ReferenceStatus) {
        // `step` refuses to run before a sample is set, so the rest pose is never used.
        let sample = self.0.unwrap_or(JointSample {
            q: Vector::zeros(),
            qd: Vector::zeros(),
            qdd: Vector::zeros(),
        });
        (Desired::Joint(sample), ReferenceStatus::Ok)
    }
}

/// The storage a C caller provides for one controller (its size and alignment are constants in
/// the model's `NAME_control.h`): `None` after a failed `init`.
pub struct Storage<L: SampledLaw<N, P>, const N: usize, const P: usize>(
    pub Option<dynreg::Sampled<L, HeldSample<N>, N, P>>,
);

/// A column-major N×N matrix from C.
pub fn matrix<const N: usize>(columns: &[[f64; N]; N]) -> Matrix<N, N> {
    Matrix::from_data(dynreg::nalgebra::ArrayStorage(*columns))
}

/// `init`: builds the law (or its status code) and samples it at `period`; the storage is
/// written in every case, so a failed `init` leaves it valid and unconfigured.
pub fn init<L: SampledLaw<N, P>, const N: usize, const P: usize>(
    storage: Option<&mut MaybeUninit<Storage<L, N, P>>>,
    law: Result<L, i32>,
    period: f64,
) -> i32 {
    let Some(storage) = storage else {
        return status::NULL_POINTER;
    };
    let sampled = law.and_then(|law| {
        Controller::new(law, HeldSample(None))
            .sampled(period)
            .map_err(status::of_config)
    });
    let code = match &sampled {
        Ok(_) => status::OK,
        Err(code) => *code,
    };
    storage.write(Storage(sampled.ok()));
    code
}

/// `set_reference`: the joint sample q_d, q̇_d, q̈_d the following steps track.
pub fn set_reference<L: SampledLaw<N, P>, const N: usize, const P: usize>(
    storage: Option<&mut Storage<L, N, P>>,
    q: Option<&[f64; N]>,
    qd: Option<&[f64; N]>,
    qdd: Option<&[f64; N]>,
) -> i32 {
    let (Some(storage), Some(q), Some(qd), Some(qdd)) = (storage, q, qd, qdd) else {
        return status::NULL_POINTER;
    };
    let Some(sampled) = &mut storage.0 else {
        return status::NOT_INITIALIZED;
    };
    sampled.reference_mut().0 = Some(JointSample {
        q: Vector::from(*q),
        qd: Vector::from(*qd),
        qdd: Vector::from(*qdd),
    });
    status::OK
}

/// `reset`: restarts the law from (q0, q̇0) at t0 (the first step does this by itself). The
/// reference must be set: a law starts from it (Nam's free response from x(0) − x_d(0)).
pub fn reset<L: SampledLaw<N, P>, const N: usize, const P: usize>(
    storage: Option<&mut Storage<L, N, P>>,
    t0: f64,
    q0: Option<&[f64; N]>,
    qd0: Option<&[f64; N]>,
) -> i32 {
    let (Some(storage), Some(q0), Some(qd0)) = (storage, q0, qd0) else {
        return status::NULL_POINTER;
    };
    let Some(sampled) = &mut storage.0 else {
        return status::NOT_INITIALIZED;
    };
    if sampled.reference_mut().0.is_none() {
        return status::NO_REFERENCE;
    }
    sampled.reset(t0, &Vector::from(*q0), &Vector::from(*qd0));
    status::OK
}

/// `step`: the torque to hold over [t, t + h) from the measurement (q, q̇) at t, and the step's
/// flags ([`status::flags`]).
pub fn step<L: SampledLaw<N, P>, const N: usize, const P: usize>(
    storage: Option<&mut Storage<L, N, P>>,
    t: f64,
    q: Option<&[f64; N]>,
    qd: Option<&[f64; N]>,
    tau_out: Option<&mut [f64; N]>,
    flags_out: Option<&mut u32>,
) -> i32 {
    let (Some(storage), Some(q), Some(qd), Some(tau_out), Some(flags_out)) =
        (storage, q, qd, tau_out, flags_out)
    else {
        return status::NULL_POINTER;
    };
    let Some(sampled) = &mut storage.0 else {
        return status::NOT_INITIALIZED;
    };
    if sampled.reference_mut().0.is_none() {
        return status::NO_REFERENCE;
    }
    let out = sampled.step(t, &Vector::from(*q), &Vector::from(*qd));
    let [tau] = out.torque.data.0;
    *tau_out = tau;
    *flags_out = status::flags(&out.status);
    status::OK
}

/// `lambda_hat`: the current estimate λ̂, the one the next step starts from.
pub fn lambda_hat<L: SampledLaw<N, P>, const N: usize, const P: usize>(
    storage: Option<&Storage<L, N, P>>,
    out: Option<&mut [f64; P]>,
) -> i32 {
    let (Some(storage), Some(out)) = (storage, out) else {
        return status::NULL_POINTER;
    };
    let Some(sampled) = &storage.0 else {
        return status::NOT_INITIALIZED;
    };
    let [estimate] = sampled.estimate().data.0;
    *out = estimate;
    status::OK
}

/// The C functions of the sampled Nam and Slotine–Li laws on one model: `$name_nam_*` and
/// `$name_slotine_li_*`, with storage types `$Nam` and `$SlotineLi`. Identifiers are spelled
/// out because a declarative macro cannot join them.
#[macro_export]
macro_rules! c_controllers {
    (
        $model:ty, $n:literal, $p:literal,
        nam: $Nam:ident {
            $nam_init:ident, $nam_set_reference:ident, $nam_reset:ident, $nam_step:ident,
            $nam_lambda_hat:ident $(,)?
        },
        slotine_li: $Sl:ident {
            $sl_init:ident, $sl_set_reference:ident, $sl_reset:ident, $sl_step:ident,
            $sl_lambda_hat:ident $(,)?
        } $(,)?
    ) => {
        #[doc = concat!("Storage of the sampled Nam law on `", stringify!($model), "`.")]
        pub type $Nam = $crate::controllers::Storage<::dynreg::Nam<$model, $n, $p>, $n, $p>;
        #[doc = concat!("Storage of the sampled Slotine–Li law on `", stringify!($model), "`.")]
        pub type $Sl = $crate::controllers::Storage<::dynreg::SlotineLi<$model, $n, $p>, $n, $p>;

        /// Nam's law with K = [K1 K2] (column-major N×N each), adaptation gain κ, λ̂(0), and
        /// the defaults of `NamConfig::new`, sampled at `period` (s).
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $nam_init(
            storage: Option<&mut ::core::mem::MaybeUninit<$Nam>>,
            k1: Option<&[[f64; $n]; $n]>,
            k2: Option<&[[f64; $n]; $n]>,
            kappa: f64,
            lambda_hat0: Option<&[f64; $p]>,
            period: f64,
        ) -> i32 {
            let (Some(k1), Some(k2), Some(lambda_hat0)) = (k1, k2, lambda_hat0) else {
                return $crate::controllers::init::<::dynreg::Nam<$model, $n, $p>, $n, $p>(
                    storage,
                    Err($crate::status::NULL_POINTER),
                    period,
                );
            };
            let law = ::dynreg::Gains::new(
                $crate::controllers::matrix(k1),
                $crate::controllers::matrix(k2),
            )
            .map_err($crate::status::of_gains)
            .and_then(|gains| {
                let config =
                    ::dynreg::NamConfig::new(gains, kappa, ::dynreg::Vector::from(*lambda_hat0));
                ::dynreg::Nam::new(<$model>::default(), config).map_err($crate::status::of_config)
            });
            $crate::controllers::init(storage, law, period)
        }

        /// Sets the joint reference q_d, q̇_d, q̈_d for the following steps.
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $nam_set_reference(
            storage: Option<&mut $Nam>,
            q_d: Option<&[f64; $n]>,
            qd_d: Option<&[f64; $n]>,
            qdd_d: Option<&[f64; $n]>,
        ) -> i32 {
            $crate::controllers::set_reference(storage, q_d, qd_d, qdd_d)
        }

        /// Restarts from (q0, q̇0) at t0 with the reference set last (the first step restarts by
        /// itself).
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $nam_reset(
            storage: Option<&mut $Nam>,
            t0: f64,
            q0: Option<&[f64; $n]>,
            qd0: Option<&[f64; $n]>,
        ) -> i32 {
            $crate::controllers::reset(storage, t0, q0, qd0)
        }

        /// One control step: τ to hold over [t, t + h), the step's flags in `status_out`.
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $nam_step(
            storage: Option<&mut $Nam>,
            t: f64,
            q: Option<&[f64; $n]>,
            qd: Option<&[f64; $n]>,
            tau_out: Option<&mut [f64; $n]>,
            status_out: Option<&mut u32>,
        ) -> i32 {
            $crate::controllers::step(storage, t, q, qd, tau_out, status_out)
        }

        /// The current estimate λ̂ (P).
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $nam_lambda_hat(
            storage: Option<&$Nam>,
            out: Option<&mut [f64; $p]>,
        ) -> i32 {
            $crate::controllers::lambda_hat(storage, out)
        }

        /// Slotine–Li with the sliding gain Λ and K_D (column-major N×N each), the diagonal of
        /// Γ, λ̂(0), sampled at `period` (s).
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $sl_init(
            storage: Option<&mut ::core::mem::MaybeUninit<$Sl>>,
            sliding_gain: Option<&[[f64; $n]; $n]>,
            kd: Option<&[[f64; $n]; $n]>,
            gamma: Option<&[f64; $p]>,
            lambda_hat0: Option<&[f64; $p]>,
            period: f64,
        ) -> i32 {
            let (Some(sliding_gain), Some(kd), Some(gamma), Some(lambda_hat0)) =
                (sliding_gain, kd, gamma, lambda_hat0)
            else {
                return $crate::controllers::init::<::dynreg::SlotineLi<$model, $n, $p>, $n, $p>(
                    storage,
                    Err($crate::status::NULL_POINTER),
                    period,
                );
            };
            let mut config =
                ::dynreg::SlotineLiConfig::new(1.0, 1.0, 1.0, ::dynreg::Vector::from(*lambda_hat0));
            config.sliding_gain = $crate::controllers::matrix(sliding_gain);
            config.kd = $crate::controllers::matrix(kd);
            config.gamma = ::dynreg::Vector::from(*gamma);
            let law = ::dynreg::SlotineLi::new(<$model>::default(), config)
                .map_err($crate::status::of_config);
            $crate::controllers::init(storage, law, period)
        }

        /// Sets the joint reference q_d, q̇_d, q̈_d for the following steps.
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $sl_set_reference(
            storage: Option<&mut $Sl>,
            q_d: Option<&[f64; $n]>,
            qd_d: Option<&[f64; $n]>,
            qdd_d: Option<&[f64; $n]>,
        ) -> i32 {
            $crate::controllers::set_reference(storage, q_d, qd_d, qdd_d)
        }

        /// Restarts from (q0, q̇0) at t0 with the reference set last (the first step restarts by
        /// itself).
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $sl_reset(
            storage: Option<&mut $Sl>,
            t0: f64,
            q0: Option<&[f64; $n]>,
            qd0: Option<&[f64; $n]>,
        ) -> i32 {
            $crate::controllers::reset(storage, t0, q0, qd0)
        }

        /// One control step: τ to hold over [t, t + h), the step's flags in `status_out`.
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $sl_step(
            storage: Option<&mut $Sl>,
            t: f64,
            q: Option<&[f64; $n]>,
            qd: Option<&[f64; $n]>,
            tau_out: Option<&mut [f64; $n]>,
            status_out: Option<&mut u32>,
        ) -> i32 {
            $crate::controllers::step(storage, t, q, qd, tau_out, status_out)
        }

        /// The current estimate λ̂ (P).
        #[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
        #[unsafe(no_mangle)]
        pub extern "C" fn $sl_lambda_hat(
            storage: Option<&$Sl>,
            out: Option<&mut [f64; $p]>,
        ) -> i32 {
            $crate::controllers::lambda_hat(storage, out)
        }
    };
}
