//! dynreg runtime: the [`Manipulator`] trait that generated robot models implement, adaptive
//! controllers that run on them, and (with `std`) a closed-loop simulator.
#![no_std]

#[cfg(feature = "std")]
extern crate std;

pub mod manipulator;

pub use manipulator::{Manipulator, Matrix, PhysicalParameters, Vector};
pub use nalgebra;
