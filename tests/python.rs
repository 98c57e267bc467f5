//! The Python package's test suite, run by `cargo test` so that the README's one test command
//! runs every test: `python/run_tests.sh` makes (or reuses) a virtual environment under the
//! target directory, installs the package with `pip install ./python` when its sources
//! changed, and runs pytest against this build's `uavplan` binary.
//!
//! Without a Python ≥ 3.9 that can make a virtual environment with pip it prints `SKIPPED`
//! and passes; with `UAVPLAN_REQUIRE_PYTHON=1` (as CI sets it) that is a failure instead.

use std::path::Path;
use std::process::Command;

/// The interpreter: `$PYTHON`, else `python3`.
fn python() -> String {
    std::env::var("PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Why `python -m venv` cannot make an environment with pip in `dir`, if it cannot: it is
/// tried (Debian's python3 without python3-venv imports `venv` but makes no environment).
fn missing_python(dir: &Path) -> Option<String> {
    let python = python();
    let run = |cmd: &mut Command| match cmd.output() {
        Err(e) => Err(format!("{e}")),
        Ok(o) if !o.status.success() => Err(String::from_utf8_lossy(&o.stderr).trim().to_string()),
        Ok(_) => Ok(()),
    };
    let version = "import sys; assert sys.version_info >= (3, 9), sys.version";
    if let Err(e) = run(Command::new(&python).args(["-c", version])) {
        return Some(format!("{python} is not a Python ≥ 3.9: {e}"));
    }
    let _ = std::fs::remove_dir_all(dir);
    let made = run(Command::new(&python).arg("-m").arg("venv").arg(dir))
        .and_then(|()| run(Command::new(dir.join("bin/python")).args(["-m", "pip", "--version"])));
    let _ = std::fs::remove_dir_all(dir);
    made.err()
        .map(|e| format!("{python} -m venv makes no environment with pip (Debian: apt-get install python3-venv): {e}"))
}

#[test]
fn the_python_package_passes_its_tests() {
    let required = std::env::var("UAVPLAN_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // <target>/tmp: the environment and the package's build go beside it, out of the way of
    // the build running this test
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let target = tmp.parent().expect("the target directory");
    let venv = target.join("python-venv");
    // a kept environment that runs needs no probe
    let kept = Command::new(venv.join("bin/python")).args(["-c", ""]).output().is_ok_and(|o| o.status.success());
    let missing = if kept { None } else { missing_python(&tmp.join("python-venv-probe")) };
    if let Some(why) = missing {
        assert!(!required, "UAVPLAN_REQUIRE_PYTHON=1 but {why}");
        eprintln!("SKIPPED: the Python package's tests: {why}");
        return;
    }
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
        .env("UAVPLAN_VENV", &venv)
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
