//! Every input the fuzzers (`fuzz/`) found a bug with, replayed through the same checks
//! (`fuzz/harness.rs`) by plain `cargo test`, with the hostile inputs found by review that
//! exercise the same checks. Inputs live in `tests/fuzz_regressions/parse/` and
//! `tests/fuzz_regressions/plan/`, named after what they found; `docs/trust.md` says how to
//! add one. A folder that is missing or empty fails its test: a replay of nothing passes
//! and says nothing.

#[path = "../fuzz/harness.rs"]
mod harness;

use std::path::PathBuf;

fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions").join(target);
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("the corpus {} is missing: {e}", dir.display()));
    let mut out: Vec<(PathBuf, Vec<u8>)> = entries
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_file() && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
        .map(|p| {
            let bytes = std::fs::read(&p).expect("read input");
            (p, bytes)
        })
        .collect();
    out.sort();
    assert!(!out.is_empty(), "the corpus {} holds no input", dir.display());
    out
}

/// Runs `check` on every input of `target`, naming the input that fails.
fn replay(target: &str, check: impl Fn(&[u8]) + std::panic::RefUnwindSafe) -> usize {
    let all = inputs(target);
    for (path, bytes) in &all {
        if std::panic::catch_unwind(|| check(bytes)).is_err() {
            panic!("{} fails again", path.display());
        }
    }
    all.len()
}

/// Issue 18, item 20: this replayed a folder that did not exist, and so asserted nothing.
#[test]
fn parse_inputs_found_by_fuzzing() {
    let n = replay("parse", harness::check_parse);
    assert!(n >= 10, "{n} parse inputs");
}

/// Plan inputs are saved as JSON cases (`UAVPLAN_FUZZ_DUMP=1` prints one), which stay the
/// same scene when the harness's byte decoding changes; other files are raw fuzzer inputs.
#[test]
fn plan_inputs_found_by_fuzzing() {
    let n = replay("plan", |bytes| {
        if let Ok(case) = serde_json::from_slice::<harness::PlanCase>(bytes) {
            harness::check_plan_case(&case);
        } else {
            let scene = harness::scene(bytes).expect("a raw input decodes to a scene");
            harness::check_plan(&scene);
        }
    });
    assert!(n > 0, "the plan regressions are gone");
}
