//! Models compiled from the test inputs: the hostile-names spec (generated into `OUT_DIR` by
//! build.rs) and the checked-in snapshot of planar2's generated file. The integration tests live
//! in tests/tests/.
#![no_std]

// The generated code must compile without warnings: here that is a build error.

/// Generated from tests/specs/hostile/robot.toml, whose URDF names try to inject code.
#[deny(warnings)]
pub mod hostile {
    dynreg::include_model!("hostile");
}

/// The checked-in generated file of robots/planar2 (kept fresh by the `snapshot` test). Included
/// rather than a `#[path]` module so that `cargo fmt` leaves the generator's formatting alone.
#[deny(warnings)]
pub mod planar2_snapshot {
    include!("../generated/planar2.rs");
}

/// The README: its Rust examples are compiled and run as doctests, so they stay true.
#[doc = include_str!("../../README.md")]
pub mod readme {}
