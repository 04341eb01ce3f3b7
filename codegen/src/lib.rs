//! dynreg-codegen: reads a URDF and a spec of uncertain parameters, and generates specialized Rust
//! for the robot's dynamics and parameter regressors.

pub mod model;
pub mod cli;
