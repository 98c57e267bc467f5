//! Scenario parsing and validation on arbitrary bytes; see `harness.rs`.

#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::check_parse(data));
