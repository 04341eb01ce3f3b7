//! Spec parser and resolution, then the numeric model at the nominal symbols.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| dynreg_codegen::fuzzing::spec(data));
