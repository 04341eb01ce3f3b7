//! The spec expression parser.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| dynreg_codegen::fuzzing::expr(data));
