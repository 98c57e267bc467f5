//! The command line for the comparison methods: `plan --method` and `compare`, run as the
//! built binary in a temporary directory.

use std::path::Path;
use std::process::{Command, Output};
use uavplan::report::{CompareFile, PlanResult};

fn uavplan(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_uavplan")).current_dir(dir).args(args).output().expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn compare_prints_a_table_and_writes_the_results_and_an_overlaid_plot() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = uavplan(dir.path(), &["compare", "static-1", "--json", "all.json", "--plot", "all.svg"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    let rows: Vec<&str> = stdout.lines().collect();
    assert_eq!(rows[0], "static-1");
    assert!(rows[1].contains("L (km)") && rows[1].contains("E (km)") && rows[1].contains("planning (ms)"));
    let row = |m: &str| rows.iter().find(|l| l.trim_start().starts_with(&format!("{m} "))).copied().unwrap_or("");
    assert!(row("through-out").contains(" yes "), "{stdout}");
    assert!(row("cross-gaps").contains(" NO "), "{stdout}");
    assert!(row("detour").contains(" NO "), "{stdout}");
    assert!(stdout.contains("cross-gaps: no threat-free way reaches the arrival circle"), "{stdout}");

    let file: CompareFile =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("all.json")).expect("json written"))
            .expect("the documented format");
    assert_eq!(file.comparisons.len(), 1);
    let methods: Vec<&str> = file.comparisons[0].results.iter().map(|r| r.method.as_str()).collect();
    assert_eq!(methods, ["through-out", "cross-gaps", "detour"]);
    let svg = std::fs::read_to_string(dir.path().join("all.svg")).expect("plot written");
    for label in ["through-out: reached", "cross-gaps: not reached", "detour: not reached", "closest safe approach"] {
        assert!(svg.contains(label), "legend lacks {label}");
    }
}

#[test]
fn plan_with_a_baseline_writes_a_result_that_verifies() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = uavplan(dir.path(), &["plan", "static-2", "--method", "detour", "--out", "r.json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("did NOT reach the arrival circle"));
    let r: PlanResult =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).expect("result")).expect("format");
    assert_eq!(r.method, "detour");
    assert!(!r.reached_goal);
    assert!(r.reason.as_deref().is_some_and(|w| w.contains("closest safe approach")));
    let check = uavplan(dir.path(), &["verify", "static-2", "r.json"]);
    assert!(check.status.success(), "{}", text(&check.stdout));
}

#[test]
fn unknown_method_and_output_over_an_input_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = uavplan(dir.path(), &["plan", "static-1", "--method", "zigzag"]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("expected through-out, cross-gaps, detour or greedy-vo"),
        "{}",
        text(&out.stderr)
    );

    let scene = dir.path().join("scene.toml");
    let shown = uavplan(dir.path(), &["scenario", "show", "ring-gap"]);
    std::fs::write(&scene, &shown.stdout).expect("write scene");
    let out = uavplan(dir.path(), &["compare", "scene.toml", "--json", "scene.toml"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("refusing to write output over the input file"), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&scene).expect("scene"), shown.stdout, "the input is untouched");
}
