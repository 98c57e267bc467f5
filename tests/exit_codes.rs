//! What the command line's exit status and standard output promise (`docs/trust.md`,
//! "Exit status"): a closed pipe is not an error, any other failed write is (status 1), and
//! no run ends with a panic (status 101). Each test runs the built binary.

use std::path::Path;
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_uavplan");

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN).args(args).current_dir(dir).env("RUST_BACKTRACE", "1").output().expect("run uavplan")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A scenario whose start lies inside a threat: `scenario check` prints an extra line on it.
const START_IN_THREAT: &str = r#"{"name": "t", "area": {"min_km": [0, 0], "max_km": [100, 100]},
 "start": {"position_km": [50, 50], "heading_deg": 0, "speed_kmh": 125},
 "goal": {"center_km": [90, 90], "radius_km": 5},
 "vehicle": {"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30},
 "threats": [{"kind": "circle", "center_km": [50, 50], "radius_km": 5}]}"#;

fn dir_with_start_in_threat() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("start-in-threat.json"), START_IN_THREAT).expect("write");
    dir
}

/// Runs `args` with standard output a pipe whose reader is gone before the tool starts
/// writing (a shell sleeps first, then becomes the tool).
fn with_closed_stdout(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("sleep 0.3; exec \"$0\" \"$@\"")
        .arg(BIN)
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run sh");
    drop(child.stdout.take());
    child.wait_with_output().expect("wait")
}

/// Runs `args` with standard output on `/dev/full`, where every write fails with ENOSPC.
fn with_full_stdout(dir: &Path, args: &[&str]) -> Output {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("open /dev/full");
    Command::new(BIN).args(args).current_dir(dir).env("RUST_BACKTRACE", "1").stdout(full).output().expect("run uavplan")
}

/// Issue 18, item 7: `scenario check` on a start inside a threat printed two lines with
/// `println!`, which panics on a closed pipe (exit 101).
#[test]
fn a_closed_pipe_is_not_an_error() {
    let dir = dir_with_start_in_threat();
    for args in [
        &["scenario", "check", "start-in-threat.json"][..],
        &["scenario", "show", "static-1"],
        &["scenarios"],
        &["plan", "static-1", "--json"],
        &["--help"],
    ] {
        let out = with_closed_stdout(dir.path(), args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// Issue 18, item 8: output lost to a full disk exited 0.
#[test]
fn a_failed_write_to_standard_output_exits_1() {
    let dir = dir_with_start_in_threat();
    for args in [
        &["scenario", "show", "static-1"][..],
        &["scenario", "show", "static-1", "--format", "json"],
        &["scenario", "check", "start-in-threat.json"],
        &["scenarios"],
        &["plan", "static-1", "--json"],
        &["plan", "static-1"],
        &["--help"],
        &["plan", "--help"],
    ] {
        let out = with_full_stdout(dir.path(), args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("cannot write to standard output"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn a_usage_error_exits_2() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["plan", "static-1", "--no-such-flag"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}

/// A directory with `r.json`, a result of `static-1` planned by the tool.
fn dir_with_result() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["plan", "static-1", "--out", "r.json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    dir
}

/// `r.json` changed by `forge`, written as `name`.
fn forged(dir: &Path, name: &str, forge: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("r.json")).expect("read")).expect("json");
    forge(&mut v);
    std::fs::write(dir.join(name), serde_json::to_vec(&v).expect("encode")).expect("write");
}

/// Issue 18, item 9: `verify` exits 0 when every check holds, 1 when the result violates the
/// scenario, and 2 when it could not check (the result unreadable, not a result, of an
/// unknown format version; the scenario unknown; the report unwritable).
#[test]
fn verify_exit_status_tells_a_violation_from_a_failed_check() {
    let dir = dir_with_result();
    let d = dir.path();
    assert_eq!(run(d, &["verify", "static-1", "r.json"]).status.code(), Some(0));
    forged(d, "cut.json", |v| {
        let s = v["samples"].as_array().expect("samples").clone();
        v["samples"] = serde_json::json!([s[0], s[s.len() - 1]]);
    });
    forged(d, "v999.json", |v| v["format_version"] = serde_json::json!(999));
    std::fs::write(d.join("notes.txt"), "not a result").expect("write");
    std::fs::write(d.join("scenario.json"), "{}").expect("write");
    let out = run(d, &["verify", "static-1", "cut.json"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    assert!(text(&out.stdout).contains("VIOLATION"));
    for (args, why) in [
        (&["verify", "static-1", "missing.json"][..], "cannot read missing.json"),
        (&["verify", "static-1", "notes.txt"], "not a result file in the documented format"),
        (&["verify", "static-1", "v999.json"], "format_version 999"),
        (&["verify", "static-1", "."], "cannot read ."),
        (&["verify", "static-1", "/dev/zero"], "not a result file"),
        (&["verify", "no-such-preset", "r.json"], "no preset or file named"),
        (&["verify", "scenario.json", "r.json"], "cannot load scenario"),
        (&["verify", "static-1"], "required"),
    ] {
        let out = run(d, args);
        let e = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(why), "{args:?}: expected `{why}` in {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    let out = with_full_stdout(d, &["verify", "static-1", "r.json"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}
