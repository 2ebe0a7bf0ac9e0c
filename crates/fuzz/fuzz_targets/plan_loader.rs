//! cargo-fuzz target: `tractor_crab::fuzzing::plan_loader`, whose docs say what it checks.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| tractor_crab::fuzzing::plan_loader(data));
