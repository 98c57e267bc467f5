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

/// Issue 18, item 11: `--sample-s 1e-7` took 3.4 GB and wrote a 2.7 GB file whose samples
/// were silently capped; `--sample-s 4000` gave a result `verify` rejects. Both are refused
/// before planning, naming the option and its limits.
#[test]
fn sample_intervals_outside_what_verify_checks_are_refused_before_planning() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (args, why) in [
        (&["plan", "static-1", "--sample-s", "1e-7", "--out", "r.json"][..], "more than the 1000000 a result may hold"),
        (&["plan", "static-1", "--sample-s", "4000", "--out", "r.json"], "must be in (0, 5] s"),
        (&["plan", "static-1", "--sample-s", "1e9", "--out", "r.json"], "must be in (0, 5] s"),
        (&["plan", "static-1", "--sample-s", "0", "--out", "r.json"], "must be > 0"),
        (&["plan", "static-1", "--sample-s", "NaN", "--out", "r.json"], "must be > 0"),
        (&["compare", "static-1", "--sample-s", "1e-7"], "more than the 1000000 a result may hold"),
        (&["compare", "static-1", "--sample-s", "4000"], "must be in (0, 5] s"),
    ] {
        let started = std::time::Instant::now();
        let out = run(dir.path(), args);
        let e = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains("--sample-s") && e.contains(why), "{args:?}: expected `{why}` in {e}");
        assert!(out.stdout.is_empty(), "{args:?}: refused before planning");
        assert!(started.elapsed().as_secs_f64() < 30.0, "{args:?}");
    }
    assert!(std::fs::read_dir(dir.path()).expect("list").next().is_none(), "nothing written");
    // the coarsest interval allowed gives a result `verify` accepts
    for name in ["static-1", "dynamic-1"] {
        let out = run(dir.path(), &["plan", name, "--sample-s", "5", "--out", "r.json"]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let v = run(dir.path(), &["verify", name, "r.json"]);
        assert_eq!(v.status.code(), Some(0), "{name}: {}", text(&v.stdout));
    }
}

/// Issue 18, item 10: `plan` said "reached" and exited 0 on a result `verify` rejects. Now a
/// planned result goes through the library's checker first: a static method flown through
/// moving threats collides, and `plan` says its result FAILED its check, writes no export
/// for flight, and exits 3; `verify` rejects the same result with 1.
#[test]
fn a_plan_that_fails_its_own_check_is_not_reported_as_a_success() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let out = run(d, &["plan", "dynamic-1", "--method", "cross-gaps", "--out", "r.json", "--export", "m.plan"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{stdout}{}", text(&out.stderr));
    assert!(!stdout.contains("reached the arrival circle"), "{stdout}");
    assert!(stdout.contains("FAILED the tool's own check") && stdout.contains("collision"), "{stdout}");
    assert!(text(&out.stderr).contains("fails the tool's own check"));
    assert!(d.join("r.json").exists(), "the result is written, to show what went wrong");
    assert!(!d.join("m.plan").exists(), "no mission is exported for flight");
    assert_eq!(run(d, &["verify", "dynamic-1", "r.json"]).status.code(), Some(1));
    let json = run(d, &["plan", "dynamic-1", "--method", "detour", "--json"]);
    assert_eq!(json.status.code(), Some(3));
    let r: serde_json::Value = serde_json::from_slice(&json.stdout).expect("the result on stdout");
    assert!(r["notes"].as_array().expect("notes").iter().any(|n| n.as_str().is_some_and(|n| n.contains("own check"))));
    let cmp = run(d, &["compare", "dynamic-1"]);
    let table = text(&cmp.stdout);
    assert_eq!(cmp.status.code(), Some(3), "{table}");
    let row = |m: &str| table.lines().find(|l| l.trim_start().starts_with(&format!("{m} "))).unwrap_or("").to_string();
    assert!(row("cross-gaps").contains("FAILED") && row("detour").contains("FAILED"), "{table}");
    assert!(row("through-out").contains(" yes "), "{table}");
}

/// The same promise as a property: on scenes where the planner cannot keep the limits (a
/// fence corner that barely reaches the arrival circle) or can, `plan` exits 0 exactly when
/// `verify` accepts its result, and 3 exactly when `verify` rejects it.
#[test]
fn plan_and_verify_agree_on_every_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let corner = r#"{"name": "corner", "area": {"min_km": [0, 0], "max_km": [100, 100]},
      "fence": {"min_km": [-10, -10], "max_km": [93, 93]},
      "start": {"position_km": [0, 0], "heading_deg": 45, "speed_kmh": 125},
      "goal": {"center_km": [100, 100], "radius_km": 10},
      "vehicle": {"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30}}"#;
    std::fs::write(d.join("corner.json"), corner).expect("write");
    for scene in ["corner.json", "static-1", "dynamic-2"] {
        for method in ["through-out", "cross-gaps", "detour", "greedy-vo"] {
            let out = run(d, &["plan", scene, "--method", method, "--out", "r.json"]);
            let v = run(d, &["verify", scene, "r.json"]);
            let (p, c) = (out.status.code(), v.status.code());
            assert!(
                (p == Some(0) && c == Some(0)) || (p == Some(3) && c == Some(1)),
                "{scene} {method}: plan {p:?}, verify {c:?}\n{}",
                text(&v.stdout)
            );
            if p == Some(3) {
                assert!(!text(&out.stdout).contains("reached the arrival circle"), "{scene} {method}");
            }
        }
    }
}

/// Issue 18, item 9: the exit codes are documented for every subcommand, in `--help` too.
#[test]
fn every_command_documents_its_exit_status() {
    let dir = tempfile::tempdir().expect("temp dir");
    for cmd in [
        &["--help"][..],
        &["plan", "--help"],
        &["compare", "--help"],
        &["verify", "--help"],
        &["montecarlo", "--help"],
        &["bench", "--help"],
        &["import", "--help"],
        &["scenarios", "--help"],
        &["scenario", "--help"],
    ] {
        let out = run(dir.path(), cmd);
        let help = text(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{cmd:?}");
        assert!(help.contains("Exit status: 0"), "{cmd:?}:\n{help}");
    }
    let verify = text(&run(dir.path(), &["verify", "--help"]).stdout);
    assert!(verify.contains("1 when the result violates the scenario") && verify.contains("2 when it could not check"));
    let plan = text(&run(dir.path(), &["plan", "--help"]).stdout);
    assert!(plan.contains("3 when the planned result fails the check"), "{plan}");
    // and the README's command-line section says the same
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README");
    for needle in ["Exit status", "3", "could not check"] {
        assert!(readme.contains(needle), "README lacks `{needle}`");
    }
}
