//! Planning on small arbitrary scenes with small budgets; see `harness.rs`.

#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|scene: harness::Scene| harness::check_plan(&scene));
