//! dynreg-codegen: reads a URDF and a spec of uncertain parameters, and generates specialized Rust
//! for the robot's dynamics and parameter regressors.
//!
//! | to… | use |
//! |---|---|
//! | generate models from build.rs | [`Builder`] (returns one [`Generated`] per spec; fails with [`Error`]) |
//! | generate one model as text | [`generate_to_string`] |
//! | read a URDF into the validated tree | [`model::load_urdf`], [`model::Model`] |
//! | read a spec (`robot.toml`) | [`Spec::load`], [`Spec::parse`] |
//! | evaluate the dynamics numerically (the oracle) | [`numeric::Robot`] |
//! | the symbolic functions before emission: evaluate, count operations | [`derive`] → [`Derived`], [`FunctionId`], [`Inputs`], [`CompiledFunction`], [`op_counts`], [`nominal_op_counts`] |
//!
//! The `dynreg` command line (`inspect`, `eval`, `generate`) is behind the default feature `cli`;
//! a build script depends on this crate with `default-features = false` and does not compile
//! clap.
#![warn(missing_docs, missing_debug_implementations)]

mod builder;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
mod derive;
mod emit;
mod expr;
#[doc(hidden)]
pub mod fuzzing;
pub mod model;
pub mod numeric;
pub mod read;
pub mod spec;
pub mod write;

pub use builder::{Builder, Error, Generated, generate_to_string, write_atomically};
pub use derive::{
    APPROXIMATE_LIMIT, BaseParameters, CompiledFunction, Derived, FunctionId, Inputs, Report,
    base_parameters, derive, derive_model, nominal_op_counts, reduce,
};
pub use dynreg::ParamKind;
pub use emit::{function_name, op_counts};
pub use expr::{NumPoly, OpCount};
pub use spec::{JointExtras, Spec};
