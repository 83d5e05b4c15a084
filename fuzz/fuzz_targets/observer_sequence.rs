//! The `observer_sequence` target; its body is
//! [`smc_fuzz::observer_sequence`], which the stable replay test
//! (`tests/replay.rs`) runs on the committed corpus.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| smc_fuzz::observer_sequence(data));
