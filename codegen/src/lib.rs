//! dynreg-codegen: reads a URDF and a spec of uncertain parameters, and generates specialized Rust
//! for the robot's dynamics and parameter regressors.

pub mod builder;
pub mod cli;
pub mod derive;
pub mod emit;
pub mod expr;
#[doc(hidden)]
pub mod fuzzing;
pub mod model;
pub mod numeric;
pub mod read;
pub mod spec;
pub mod write;

pub use builder::{Builder, Error, Generated, generate_to_string};
pub use spec::{JointExtras, Spec};
