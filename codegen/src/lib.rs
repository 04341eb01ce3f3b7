//! dynreg-codegen: reads a URDF and a spec of uncertain parameters, and generates specialized Rust
//! for the robot's dynamics and parameter regressors.

pub mod builder;
pub mod cli;
pub mod derive;
pub mod emit;
pub mod expr;
pub mod model;
pub mod numeric;
pub mod spec;

pub use builder::{Builder, Error, Generated, generate_to_string};
pub use derive::{Derived, Inputs, derive};
pub use spec::{JointExtras, Spec};
