//! The Python package's test suite (`python/run_tests.sh`: a virtual environment,
//! `pip install ./python`, pytest), run by `cargo test` so that the README's one test command
//! runs every test.
//!
//! Without a Python 3 that can make a virtual environment it prints `SKIPPED` and passes;
//! with `UAVPLAN_REQUIRE_PYTHON=1` (as CI sets it) it fails instead.

use std::path::Path;
use std::process::Command;

/// Whether `python3 -m venv` can work here.
fn python_with_venv() -> bool {
    Command::new("python3")
        .args(["-c", "import venv, ensurepip"])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn the_python_package_passes_its_tests() {
    let required = std::env::var("UAVPLAN_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    if !python_with_venv() {
        assert!(!required, "UAVPLAN_REQUIRE_PYTHON=1 but python3 with venv and ensurepip is not available");
        eprintln!("SKIPPED: the Python package's tests need python3 with venv (Debian: apt-get install python3-venv)");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cmd = Command::new("bash");
    cmd.arg(root.join("python/run_tests.sh"))
        .current_dir(root)
        .env("UAVPLAN_BIN", env!("CARGO_BIN_EXE_uavplan"))
        // the package's own build, out of the way of the build running this test
        .env("CARGO_TARGET_DIR", root.join("python/target"));
    // what cargo sets for this test is not for the package's build
    for (key, _) in std::env::vars_os() {
        let key = key.to_string_lossy().into_owned();
        if key.starts_with("CARGO_") && !["CARGO_HOME", "CARGO_TARGET_DIR"].contains(&key.as_str()) {
            cmd.env_remove(&key);
        }
    }
    let out = cmd.output().expect("run python/run_tests.sh");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    // pytest's last line: "N passed in …"
    eprintln!("{}", stdout.lines().last().unwrap_or(""));
    assert!(out.status.success(), "python/run_tests.sh failed ({}):\n{stdout}\n{stderr}", out.status);
    assert!(stdout.contains(" passed"), "pytest ran no test:\n{stdout}");
    assert!(!stdout.contains(" skipped"), "pytest skipped tests:\n{stdout}");
}
