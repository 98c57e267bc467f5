//! The Python package's test suite, run by `cargo test` so that the README's one test command
//! runs every test: `python/run_tests.sh` makes (or reuses) a virtual environment under the
//! target directory, installs the package with `pip install ./python` when its sources
//! changed, and runs pytest against this build's `uavplan` binary.
//!
//! Without a Python 3 that can make a virtual environment with pip it prints `SKIPPED` and
//! passes; with `UAVPLAN_REQUIRE_PYTHON=1` (as CI sets it) that is a failure instead.

use std::path::Path;
use std::process::Command;

/// The interpreter: `$PYTHON`, else `python3`.
fn python() -> String {
    std::env::var("PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Why `python -m venv` cannot make an environment with pip here, if it cannot.
fn missing_python() -> Option<String> {
    let python = python();
    match Command::new(&python).args(["-c", "import sys, venv, ensurepip; assert sys.version_info >= (3, 9)"]).output()
    {
        Err(e) => Some(format!("{python} cannot be run: {e}")),
        Ok(o) if !o.status.success() => Some(format!(
            "{python} is not a Python ≥ 3.9 with venv and ensurepip (Debian: apt-get install python3-venv): {}",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Ok(_) => None,
    }
}

#[test]
fn the_python_package_passes_its_tests() {
    let required = std::env::var("UAVPLAN_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    if let Some(why) = missing_python() {
        assert!(!required, "UAVPLAN_REQUIRE_PYTHON=1 but {why}");
        eprintln!("SKIPPED: the Python package's tests: {why}");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // <target>/tmp: the environment and the package's build go beside it, out of the way of
    // the build running this test
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).parent().expect("the target directory");
    let mut cmd = Command::new("bash");
    // what cargo sets for running this test is not for the package's build (a user's cargo
    // settings, CARGO_HOME, CARGO_NET_… and the like, stay)
    for (key, _) in std::env::vars_os() {
        let key = key.to_string_lossy();
        let set_by_cargo = key == "CARGO"
            || ["CARGO_MANIFEST_", "CARGO_PKG_", "CARGO_BIN_", "CARGO_CRATE_", "CARGO_PRIMARY_", "CARGO_TARGET_"]
                .iter()
                .any(|p| key.starts_with(p));
        if set_by_cargo {
            cmd.env_remove(&*key);
        }
    }
    cmd.arg(root.join("python/run_tests.sh"))
        .current_dir(root)
        .env("PYTHON", python())
        .env("UAVPLAN_BIN", env!("CARGO_BIN_EXE_uavplan"))
        .env("UAVPLAN_VENV", target.join("python-venv"))
        .env("CARGO_TARGET_DIR", target.join("python-build"));
    let out = cmd.output().expect("run python/run_tests.sh");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    // pytest's last line: "N passed in …"
    eprintln!("{}", stdout.lines().last().unwrap_or(""));
    assert!(out.status.success(), "python/run_tests.sh failed ({}):\n{stdout}\n{stderr}", out.status);
    assert!(stdout.contains(" passed"), "pytest ran no test:\n{stdout}");
    for word in [" skipped", " xfailed", " deselected"] {
        assert!(!stdout.contains(word), "pytest did not run every test:\n{stdout}");
    }
}
