//! `uavplan montecarlo` as the built binary: bounded batches, files two batches of the same
//! seed can be compared with a plain diff, and no `NaN` anywhere.

use std::path::Path;
use std::process::{Command, Output};

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run uavplan")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Issue 18, item 14: `--runs 18446744073709551615` panicked on a capacity overflow (exit
/// 101) and 10¹² aborted allocating 56 TB. The count is bounded, before anything is planned.
#[test]
fn a_batch_beyond_the_limit_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    for runs in ["18446744073709551615", "1000000000000", "1000001", "0"] {
        let out = run(dir.path(), &["montecarlo", "static-1", "--runs", runs, "--quiet", "--json", "mc.json"]);
        let e = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "--runs {runs}: {e}");
        assert!(e.contains("--runs: must be in [1, 1000000]"), "--runs {runs}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    assert!(!dir.path().join("mc.json").exists());
}

/// The file of `montecarlo … --json` as a JSON value.
fn batch(dir: &Path, name: &str, args: &[&str]) -> (serde_json::Value, String) {
    let mut all = vec!["montecarlo"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--quiet", "--json", name]);
    let out = run(dir, &all);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let bytes = std::fs::read(dir.join(name)).expect("json written");
    let raw = text(&bytes);
    (serde_json::from_slice(&bytes).expect("valid JSON"), text(&out.stdout) + &raw)
}

/// Issue 18, item 16: two batches with the same seed differed in timing fields spread over
/// the file; they are now all in `timing`, so the files differ nowhere else. And
/// `montecarlo static-1 --runs 2` printed "extra time on them: NaN s".
#[test]
fn batches_with_one_seed_differ_only_in_their_timing_and_say_none_for_no_values() {
    let dir = tempfile::tempdir().expect("temp dir");
    for args in [&["dynamic-1", "--runs", "6", "--seed", "3"][..], &["static-1", "--runs", "2"]] {
        let (mut a, text_a) = batch(dir.path(), "a.json", args);
        let (mut b, text_b) = batch(dir.path(), "b.json", args);
        for (doc, all) in [(&a, &text_a), (&b, &text_b)] {
            assert!(!all.contains("NaN") && !all.contains("nan"), "{args:?}: {all}");
            let timing = doc["timing"].as_object().expect("a timing object");
            for key in ["wall_time_s", "runs_per_second", "planning_time_ms", "planning_time_s"] {
                assert!(timing.contains_key(key), "{key} not in timing");
            }
            assert_eq!(
                doc["variants"].as_array().expect("variants").len(),
                doc["runs"].as_u64().expect("runs") as usize
            );
        }
        let planning = |d: &serde_json::Value| d["timing"]["planning_time_s"].as_array().map_or(0, Vec::len);
        assert_eq!(planning(&a), a["variants"].as_array().map_or(0, Vec::len));
        a.as_object_mut().expect("object").remove("timing");
        b.as_object_mut().expect("object").remove("timing");
        assert_eq!(a, b, "{args:?}: two batches of one seed differ outside `timing`");
    }
    // static-1 has neither moving threats nor encounters
    let out = run(dir.path(), &["montecarlo", "static-1", "--runs", "2", "--quiet"]);
    let stdout = text(&out.stdout);
    assert!(stdout.contains("extra time on them:   none (no encounters)"), "{stdout}");
    assert!(stdout.contains("min separation km:    none (no moving threats)"), "{stdout}");
    let (doc, _) = batch(dir.path(), "c.json", &["static-1", "--runs", "2"]);
    assert!(doc["summary"]["extra_time_on_encounters_s_median"].is_null());
    assert!(doc["summary"]["min_separation_km"].is_null());
    assert!(doc["summary"]["extra_length_on_encounters_km"].is_null());
    assert_eq!(doc["summary"]["loops"], 0);
    assert_eq!(doc["summary"]["runs_with_loops"], 0);
    // the reference flight of a scene without moving threats is the scene's own flight:
    // nothing was avoided, so nothing was paid
    for v in doc["variants"].as_array().expect("variants") {
        assert_eq!(v["extra_length_m"], 0.0, "{v}");
        assert_eq!(v["extra_time_s"], 0.0, "{v}");
        assert_eq!(v["loops"], 0, "{v}");
    }
}

/// The same for `bench`: its counts preallocated too (exit 101 on 2⁶⁴ − 1).
#[test]
fn bench_counts_beyond_their_limits_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let huge = "18446744073709551615";
    for (args, why) in [
        (&["bench", "--runs", huge, "--montecarlo", "0"][..], "--runs: must be in [1, 10000]"),
        (&["bench", "--runs", "1", "--spread", huge, "--montecarlo", "0"], "--spread: must be at most 10000"),
        (&["bench", "--runs", "1", "--montecarlo", huge], "--montecarlo: must be at most 1000000"),
    ] {
        let out = run(dir.path(), args);
        let e = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains(why), "{args:?}: {e}");
    }
}
