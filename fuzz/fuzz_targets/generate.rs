//! Specs built from the real vocabulary through derivation and emission.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| dynreg_codegen::fuzzing::generate(data));
