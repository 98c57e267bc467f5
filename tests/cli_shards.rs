//! `uavplan montecarlo --shard I/N` and `uavplan merge` as the built binary: the shards of a
//! batch merged are the file of the unsharded batch but for its timing, and files that are
//! not the shards of one batch are refused with the file and the problem named.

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

/// `montecarlo dynamic-1 --runs 7 --seed 11` with `extra` arguments (which may give another
/// `--runs` or `--seed`), its file as written.
fn batch(dir: &Path, json: &str, extra: &[&str]) -> String {
    let mut args = vec!["montecarlo", "dynamic-1", "--quiet", "--json", json];
    for (flag, default) in [("--runs", "7"), ("--seed", "11")] {
        if !extra.contains(&flag) {
            args.extend_from_slice(&[flag, default]);
        }
    }
    args.extend_from_slice(extra);
    let out = run(dir, &args);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    std::fs::read_to_string(dir.join(json)).expect("the file is written")
}

/// The file's text before its `timing`, the only part that depends on the machine.
fn before_timing(file: &str) -> &str {
    &file[..file.find("\"timing\"").expect("a timing object")]
}

#[test]
fn merged_shards_are_the_unsharded_batch() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let whole = batch(d, "whole.json", &[]);
    let mut seeds = Vec::new();
    for i in 1..=3 {
        let part = batch(d, &format!("part-{i}.json"), &["--shard", &format!("{i}/3")]);
        let doc: serde_json::Value = serde_json::from_str(&part).expect("JSON");
        assert_eq!(doc["shard"]["index"], i);
        assert_eq!(doc["runs"], 7, "a shard names the whole batch's runs");
        let held: Vec<u64> =
            doc["variants"].as_array().expect("variants").iter().filter_map(|v| v["seed"].as_u64()).collect();
        seeds.extend(held);
    }
    // contiguous slices of seed + i: 2, 2 and 3 variants
    assert_eq!(seeds, (11..18).collect::<Vec<u64>>());
    // given in any order
    let out = run(d, &["merge", "part-3.json", "part-1.json", "part-2.json", "--json", "all.json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.starts_with("dynamic-1 (through-out), 7 runs, seeds 11..17, threats: random_manoeuvre\n"),
        "{stdout}"
    );
    let merged = std::fs::read_to_string(d.join("all.json")).expect("merged file");
    assert_eq!(before_timing(&merged), before_timing(&whole), "merged shards differ from the unsharded batch");
    let (m, w): (serde_json::Value, serde_json::Value) =
        (serde_json::from_str(&merged).expect("JSON"), serde_json::from_str(&whole).expect("JSON"));
    assert!(m.get("shard").is_none());
    assert_eq!(m["timing"]["planning_time_s"].as_array().map(Vec::len), Some(7));
    assert_eq!(m.as_object().map(|o| o.keys().collect::<Vec<_>>()), w.as_object().map(|o| o.keys().collect()));
    // the terminal says which slice a shard ran
    let out = run(d, &["montecarlo", "dynamic-1", "--runs", "7", "--seed", "11", "--shard", "2/3", "--quiet"]);
    let stdout = text(&out.stdout);
    assert!(stdout.starts_with("dynamic-1 (through-out), shard 2/3: 2 of 7 runs, seeds 13..14,"), "{stdout}");
}

#[test]
fn files_that_are_not_one_batch_are_refused_by_name() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    for (name, extra) in [
        ("a1.json", &["--shard", "1/2"][..]),
        ("a2.json", &["--shard", "2/2"]),
        ("s2.json", &["--shard", "2/2", "--seed", "12"]),
        ("r2.json", &["--shard", "2/2", "--runs", "8"]),
        ("m2.json", &["--shard", "2/2", "--threat-motion", "constant"]),
        ("b3.json", &["--shard", "3/3"]),
    ] {
        batch(d, name, extra);
    }
    std::fs::write(d.join("junk.json"), "{\"format_version\": 1}").expect("write");
    for (args, says) in [
        (&["a1.json"][..], "shard 2/2 missing: no file holds variants 3..6 (seeds 14..17)"),
        (&["a1.json", "a2.json", "a2.json"], "a2.json and a2.json are both shard 2/2"),
        (&["a1.json", "s2.json"], "s2.json: its seed is 12, a1.json's 11"),
        (&["a1.json", "r2.json"], "r2.json: its runs is 8, a1.json's 7"),
        (&["a1.json", "m2.json"], "m2.json: its threat_motion is constant_velocity, a1.json's random_manoeuvre"),
        (&["a1.json", "b3.json"], "b3.json: it is shard 3/3, a1.json one of 2: parts of different splits"),
        (&["a1.json", "junk.json"], "junk.json is not a Monte Carlo file in the documented format"),
        (&["a1.json", "none.json"], "cannot read none.json"),
    ] {
        let mut all = vec!["merge"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--json", "all.json"]);
        let out = run(d, &all);
        let e = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: expected `{says}` in: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(!d.join("all.json").exists(), "{args:?} wrote a file");
    }
    // shards beyond the batch, before anything is planned
    for (shard, says) in [
        ("0/3", "the index must be in [1, 3]"),
        ("4/3", "the index must be in [1, 3]"),
        ("1/8", "8 shards of 7 runs would leave a shard empty"),
        ("1-3", "expected I/N"),
    ] {
        let out = run(d, &["montecarlo", "dynamic-1", "--runs", "7", "--shard", shard, "--quiet", "--json", "x.json"]);
        let e = text(&out.stderr);
        assert_ne!(out.status.code(), Some(0), "{shard}");
        assert!(e.contains(says), "{shard}: {e}");
        assert!(!d.join("x.json").exists());
    }
    let help = run(d, &["merge", "--help"]);
    assert!(text(&help.stdout).contains("Exit status: 0"));
}
