//! URDF reader, model validation, inspect report and numeric dynamics.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| dynreg_codegen::fuzzing::urdf(data));
