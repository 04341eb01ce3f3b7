//! Status codes (what every C function returns) and the flags of one control step.

use core::ffi::{CStr, c_char};
use dynreg::control::gains::GainError;
use dynreg::{ConfigError, Status};

/// One status code: its value, its C macro name (after `DYNREG_`) and its message.
pub struct Code {
    /// The value every C function returns.
    pub value: i32,
    /// `DYNREG_` + this is the macro in dynreg.h.
    pub name: &'static str,
    /// What [`dynreg_status_message`] returns.
    pub message: &'static CStr,
}

/// Success.
pub const OK: i32 = 0;
/// A pointer argument was null; nothing was written. (The generated model functions return the
/// same value.)
pub const NULL_POINTER: i32 = 1;
/// `step`, `reset`, `set_reference` or `lambda_hat` on storage whose last `init` failed.
pub const NOT_INITIALIZED: i32 = 2;
/// `step` or `reset` before the first `set_reference`.
pub const NO_REFERENCE: i32 = 3;
/// A gain matrix has a non-finite entry.
pub const GAIN_NOT_FINITE: i32 = 4;
/// Nam's K = [K1 K2] does not make the reference filter stable (A + BK not Hurwitz).
pub const GAINS_NOT_HURWITZ: i32 = 5;
/// See [`ConfigError::Period`].
pub const PERIOD: i32 = 6;
/// See [`ConfigError::PeriodTooLong`].
pub const PERIOD_TOO_LONG: i32 = 7;
/// See [`ConfigError::Gains`].
pub const GAINS: i32 = 8;
/// See [`ConfigError::AdaptationGain`].
pub const ADAPTATION_GAIN: i32 = 9;
/// See [`ConfigError::Regularization`].
pub const REGULARIZATION: i32 = 10;
/// See [`ConfigError::InitialEstimate`].
pub const INITIAL_ESTIMATE: i32 = 11;
/// See [`ConfigError::Fallback`].
pub const FALLBACK: i32 = 12;
/// See [`ConfigError::PivotRatio`].
pub const PIVOT_RATIO: i32 = 13;
/// See [`ConfigError::Estimator`].
pub const ESTIMATOR: i32 = 14;
/// See [`ConfigError::Modifications`].
pub const MODIFICATIONS: i32 = 15;

/// Every code, in value order (dynreg.h lists them so).
pub const CODES: [Code; 16] = [
    Code {
        value: OK,
        name: "OK",
        message: c"ok",
    },
    Code {
        value: NULL_POINTER,
        name: "NULL_POINTER",
        message: c"a pointer argument is null; nothing was written",
    },
    Code {
        value: NOT_INITIALIZED,
        name: "NOT_INITIALIZED",
        message: c"the controller's last init failed; call init again",
    },
    Code {
        value: NO_REFERENCE,
        name: "NO_REFERENCE",
        message: c"no reference yet: call set_reference before step or reset",
    },
    Code {
        value: GAIN_NOT_FINITE,
        name: "GAIN_NOT_FINITE",
        message: c"a gain matrix has a non-finite entry",
    },
    Code {
        value: GAINS_NOT_HURWITZ,
        name: "GAINS_NOT_HURWITZ",
        message: c"K1, K2 do not make the reference filter stable (A + BK is not Hurwitz)",
    },
    Code {
        value: PERIOD,
        name: "PERIOD",
        message: c"the period must be finite and positive",
    },
    Code {
        value: PERIOD_TOO_LONG,
        name: "PERIOD_TOO_LONG",
        message: c"the period is too long for the gains: the sampled loop is not stable",
    },
    Code {
        value: GAINS,
        name: "GAINS",
        message: c"sliding_gain and kd must be finite, symmetric and positive definite",
    },
    Code {
        value: ADAPTATION_GAIN,
        name: "ADAPTATION_GAIN",
        message: c"adaptation gain out of range (kappa finite and >= 0, gamma finite and > 0)",
    },
    Code {
        value: REGULARIZATION,
        name: "REGULARIZATION",
        message: c"delta0 must be finite and positive",
    },
    Code {
        value: INITIAL_ESTIMATE,
        name: "INITIAL_ESTIMATE",
        message: c"lambda_hat0 must be finite",
    },
    Code {
        value: FALLBACK,
        name: "FALLBACK",
        message: c"the fallback parameters must be finite",
    },
    Code {
        value: PIVOT_RATIO,
        name: "PIVOT_RATIO",
        message: c"min_pivot_ratio must be finite and >= 0",
    },
    Code {
        value: ESTIMATOR,
        name: "ESTIMATOR",
        message: c"an estimator setting is out of range",
    },
    Code {
        value: MODIFICATIONS,
        name: "MODIFICATIONS",
        message: c"a robust modification was refused",
    },
];

/// The code of a refused configuration.
pub fn of_config(error: ConfigError) -> i32 {
    match error {
        ConfigError::Period => PERIOD,
        ConfigError::PeriodTooLong => PERIOD_TOO_LONG,
        ConfigError::Gains => GAINS,
        ConfigError::AdaptationGain => ADAPTATION_GAIN,
        ConfigError::Regularization => REGULARIZATION,
        ConfigError::InitialEstimate => INITIAL_ESTIMATE,
        ConfigError::Fallback => FALLBACK,
        ConfigError::PivotRatio => PIVOT_RATIO,
        ConfigError::Estimator => ESTIMATOR,
        ConfigError::Modifications(_) => MODIFICATIONS,
    }
}

/// The code of refused filter gains.
pub fn of_gains(error: GainError) -> i32 {
    match error {
        GainError::NonFinite | GainError::WrongLength => GAIN_NOT_FINITE,
        GainError::NotHurwitz => GAINS_NOT_HURWITZ,
    }
}

/// The message of a status code: a static, NUL-terminated string (never null; an unknown code
/// has the message "unknown status code").
#[allow(unsafe_code)] // `#[unsafe(no_mangle)]` only
#[unsafe(no_mangle)]
pub extern "C" fn dynreg_status_message(status: i32) -> *const c_char {
    CODES
        .iter()
        .find(|c| c.value == status)
        .map_or(c"unknown status code", |c| c.message)
        .as_ptr()
}

/// One flag of [`Status`]: its bit, its C macro name (after `DYNREG_FLAG_`), what it means.
pub struct Flag {
    /// The bit in a step's `status_out`.
    pub bit: u32,
    /// `DYNREG_FLAG_` + this is the macro in dynreg.h.
    pub name: &'static str,
    /// What it means, for the header's comment.
    pub meaning: &'static str,
}

/// The flags of a step, in bit order.
pub const FLAGS: [Flag; 7] = [
    Flag {
        bit: 1 << 0,
        name: "MASS_MATRIX_FALLBACK",
        meaning: "D(q; lambda_hat) failed to factor: adaptation held, torque at the fallback",
    },
    Flag {
        bit: 1 << 1,
        name: "REFERENCE_NOT_REACHED",
        meaning: "the reference flagged its sample",
    },
    Flag {
        bit: 1 << 2,
        name: "INPUT_NOT_FINITE",
        meaning: "q or qd was not finite: zero torque, state held",
    },
    Flag {
        bit: 1 << 3,
        name: "TORQUE_REPLACED",
        meaning: "the torque was not finite and was replaced by zero",
    },
    Flag {
        bit: 1 << 4,
        name: "ADAPTATION_PROJECTED",
        meaning: "a robust modification projected the update",
    },
    Flag {
        bit: 1 << 5,
        name: "TORQUE_SATURATED",
        meaning: "the torque was clipped",
    },
    Flag {
        bit: 1 << 6,
        name: "OUT_OF_BOUNDS",
        meaning: "lambda_hat or the torque left the sane bounds",
    },
];

/// The bits of a step's status (0 when nothing happened).
pub fn flags(status: &Status) -> u32 {
    // Destructured so that a new field of `Status` cannot be forgotten here.
    let Status {
        mass_matrix_fallback,
        reference_not_reached,
        input_not_finite,
        torque_replaced,
        adaptation_projected,
        torque_saturated,
        out_of_bounds,
    } = *status;
    [
        mass_matrix_fallback,
        reference_not_reached,
        input_not_finite,
        torque_replaced,
        adaptation_projected,
        torque_saturated,
        out_of_bounds,
    ]
    .iter()
    .zip(&FLAGS)
    .fold(
        0,
        |bits, (&on, flag)| if on { bits | flag.bit } else { bits },
    )
}
