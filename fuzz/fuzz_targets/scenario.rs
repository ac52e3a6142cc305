//! Fuzzes the scenario reader through `harness::fuzzing::parse` (the same entry the replay test
//! in crates/cli/tests/bad_inputs.rs uses): any panic is a bug; errors are the contract.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = harness::fuzzing::parse("scenario", data);
});
