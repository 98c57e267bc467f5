//! Files are safe: outputs appear whole or not at all, never over an input, and a failed run
//! leaves nothing behind. Each test runs the built binary in its own temporary directory.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_uavplan");

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN).args(args).current_dir(dir).env("RUST_BACKTRACE", "1").output().expect("run uavplan")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn assert_failed(out: &Output, expected: &str) {
    let e = stderr(out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.contains(expected), "expected `{expected}` in:\n{e}");
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A directory holding `scen.json` (the preset static-2) and its bytes.
fn with_scenario() -> (tempfile::TempDir, Vec<u8>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["scenario", "show", "static-2", "--format", "json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::write(dir.path().join("scen.json"), &out.stdout).expect("write");
    (dir, out.stdout)
}

#[test]
fn output_over_the_input_is_refused() {
    let (dir, bytes) = with_scenario();
    assert_failed(
        &run(dir.path(), &["plan", "scen.json", "--out", "scen.json"]),
        "refusing to write output over the input",
    );
    assert_failed(
        &run(dir.path(), &["plan", "scen.json", "--plot", "scen.json"]),
        "refusing to write output over the input",
    );
    // the same file by another spelling
    assert_failed(&run(dir.path(), &["plan", "scen.json", "--out", "./sub/../scen.json"]), "refusing");
    assert_eq!(std::fs::read(dir.path().join("scen.json")).expect("read"), bytes);
    assert_eq!(listing(dir.path()), ["scen.json"]);
}

#[cfg(unix)]
#[test]
fn output_over_a_link_to_the_input_is_refused() {
    let (dir, bytes) = with_scenario();
    std::os::unix::fs::symlink("scen.json", dir.path().join("soft.json")).expect("symlink");
    std::fs::hard_link(dir.path().join("scen.json"), dir.path().join("hard.json")).expect("hard link");
    assert_failed(&run(dir.path(), &["plan", "scen.json", "--out", "soft.json"]), "refusing");
    assert_failed(&run(dir.path(), &["plan", "scen.json", "--out", "hard.json"]), "refusing");
    assert_eq!(std::fs::read(dir.path().join("scen.json")).expect("read"), bytes);
    assert_eq!(listing(dir.path()), ["hard.json", "scen.json", "soft.json"]);
}

#[test]
fn unsupported_plot_format_fails_before_planning_and_leaves_nothing() {
    let (dir, _) = with_scenario();
    let out = run(dir.path(), &["plan", "scen.json", "--out", "r.json", "--plot", "p.gif"]);
    assert_failed(&out, "--plot p.gif: unsupported plot format");
    assert!(out.stdout.is_empty(), "no summary: nothing was planned");
    assert_eq!(listing(dir.path()), ["scen.json"], "neither the result nor the plot, nor a temporary file");
    assert_failed(&run(dir.path(), &["plan", "scen.json", "--plot", "noextension"]), "unsupported plot format");
    assert_eq!(listing(dir.path()), ["scen.json"]);
}

#[test]
fn two_outputs_naming_one_file_are_refused() {
    let (dir, _) = with_scenario();
    assert_failed(
        &run(dir.path(), &["plan", "scen.json", "--out", "x.svg", "--plot", "x.svg"]),
        "two outputs name the same file",
    );
    assert_eq!(listing(dir.path()), ["scen.json"]);
}

#[test]
fn output_that_cannot_be_placed_leaves_nothing() {
    let (dir, _) = with_scenario();
    std::fs::create_dir(dir.path().join("taken")).expect("mkdir");
    // a directory where the result should go: the rename fails after the plan
    assert_failed(&run(dir.path(), &["plan", "scen.json", "--out", "taken"]), "cannot move the output into place");
    assert_eq!(listing(dir.path()), ["scen.json", "taken"]);
    assert!(listing(&dir.path().join("taken")).is_empty());
}

#[test]
fn successful_run_writes_whole_outputs_and_no_temporary_files() {
    let (dir, bytes) = with_scenario();
    // an older result in the way is replaced whole
    std::fs::write(dir.path().join("r.json"), "old").expect("write");
    let out = run(dir.path(), &["plan", "scen.json", "--out", "r.json", "--plot", "out/p.svg"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(listing(dir.path()), ["out", "r.json", "scen.json"]);
    assert_eq!(listing(&dir.path().join("out")), ["p.svg"]);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).expect("read")).expect("whole JSON");
    assert_eq!(r["scenario"], "static-2");
    let svg = std::fs::read_to_string(dir.path().join("out/p.svg")).expect("read");
    assert!(svg.trim_end().ends_with("</svg>"), "a whole SVG");
    assert_eq!(std::fs::read(dir.path().join("scen.json")).expect("read"), bytes);
}

#[test]
fn failed_load_leaves_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("bad.toml"), "name = 3\n").expect("write");
    assert_failed(&run(dir.path(), &["plan", "bad.toml", "--out", "r.json", "--plot", "p.png"]), "bad.toml");
    assert_eq!(listing(dir.path()), ["bad.toml"]);
}

#[test]
fn bench_writes_the_spread_of_the_static_presets() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["bench", "--runs", "1", "--montecarlo", "0", "--spread", "3", "--json", "b.json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("b.json")).expect("json written")).expect("valid JSON");
    let spread = doc["spread"].as_array().expect("spread");
    let names: Vec<&str> = spread.iter().filter_map(|s| s["scenario"].as_str()).collect();
    assert_eq!(names, ["static-1", "static-2"]);
    for s in spread {
        assert_eq!(s["variants"], 3);
        let c: Vec<f64> =
            s["cost_km"].as_array().expect("cost_km").iter().filter_map(serde_json::Value::as_f64).collect();
        // both presets cross threats into the arrival circle: C well above the 140 km flown
        assert!(c.len() == 3 && c[0] > 200.0 && c[0] <= c[1] && c[1] <= c[2], "{c:?}");
    }
    assert!(String::from_utf8_lossy(&out.stdout).contains("spread: 3 variants"));
}

/// The file type of `path` (not following a link), for comparisons.
#[cfg(unix)]
fn kind(path: &Path) -> String {
    use std::os::unix::fs::FileTypeExt;
    let t = std::fs::symlink_metadata(path).expect("stat").file_type();
    let k = if t.is_fifo() {
        "fifo"
    } else if t.is_char_device() {
        "char device"
    } else if t.is_symlink() {
        "symlink"
    } else if t.is_file() {
        "file"
    } else {
        "other"
    };
    k.to_string()
}

/// Issue 18, item 12: as root, the atomic rename replaced a FIFO (and `/dev/null`) with a
/// regular file and exited 0. Every output flag refuses a target that is not a regular file,
/// before planning, and leaves it as it was.
#[cfg(unix)]
#[test]
fn a_fifo_is_never_replaced_by_an_output() {
    let (dir, _) = with_scenario();
    let fifo = dir.path().join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("run mkfifo");
    assert!(made.success());
    for args in [
        &["plan", "scen.json", "--out", "pipe"][..],
        &["plan", "scen.json", "--plot", "pipe"],
        &["plan", "scen.json", "--html", "pipe"],
        &["plan", "scen.json", "--export", "pipe"],
        &["compare", "scen.json", "--json", "pipe"],
        &["montecarlo", "scen.json", "--runs", "1", "--quiet", "--json", "pipe"],
    ] {
        let out = run(dir.path(), args);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains("pipe") && e.contains("not a regular file"), "{args:?}: {e}");
        assert!(out.stdout.is_empty(), "{args:?}: refused before planning");
        assert_eq!(kind(&fifo), "fifo", "{args:?} replaced the FIFO");
    }
    assert_eq!(listing(dir.path()), ["pipe", "scen.json"]);
}

/// The same for devices, and for a link to one.
#[cfg(unix)]
#[test]
fn a_device_is_never_replaced_by_an_output() {
    let (dir, _) = with_scenario();
    std::os::unix::fs::symlink("/dev/null", dir.path().join("null-link")).expect("symlink");
    for target in ["/dev/null", "/dev/full", "null-link"] {
        let out = run(dir.path(), &["plan", "scen.json", "--out", target]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{target}: {e}");
        assert!(e.contains("a character device, not a regular file"), "{target}: {e}");
    }
    assert_eq!(kind(Path::new("/dev/null")), "char device");
    assert_eq!(kind(Path::new("/dev/full")), "char device");
    assert_eq!(kind(&dir.path().join("null-link")), "symlink");
}

/// A link to a regular file is followed: the file it names gets the output, the link stays.
#[cfg(unix)]
#[test]
fn an_output_through_a_link_replaces_the_file_it_names() {
    let (dir, _) = with_scenario();
    std::fs::write(dir.path().join("real.json"), "old").expect("write");
    std::os::unix::fs::symlink("real.json", dir.path().join("link.json")).expect("symlink");
    let out = run(dir.path(), &["plan", "scen.json", "--out", "link.json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(kind(&dir.path().join("link.json")), "symlink");
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("real.json")).expect("read")).expect("a result");
    assert_eq!(r["scenario"], "static-2");
    assert_eq!(listing(dir.path()), ["link.json", "real.json", "scen.json"]);
}
