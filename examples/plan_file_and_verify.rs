//! Load a scenario file, plan it, write the result and check the written file again the
//! way `uavplan verify` does, independently of the planner.
//!
//! `cargo run --release --example plan_file_and_verify [scenario file] [result.json]`
//! (default `scenarios/ridge-pass.toml`, a scene over synthetic terrain, and a temporary
//! result file).

use std::path::PathBuf;
use uavplan::mission::{self, Request};
use uavplan::report::result;
use uavplan::scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = PathBuf::from(args.next().unwrap_or_else(|| "scenarios/ridge-pass.toml".into()));
    let out = args.next().map_or_else(|| std::env::temp_dir().join("uavplan-example-result.json"), PathBuf::from);
    let s = scenario::from_path(&file)?;
    let checked = mission::plan_checked(&s, &Request::default())?;
    std::fs::write(&out, serde_json::to_string_pretty(&checked.result)?)?;
    println!(
        "planned {} ({}): reached {}, result in {}",
        s.name,
        file.display(),
        checked.result.reached_goal,
        out.display()
    );
    if let Some(c) = checked.result.metrics.min_clearance_m {
        println!("least height above the ground: {c:.1} m");
    }
    // read the file back and check it from its samples alone
    let written = result::read(&out)?;
    let report = mission::verify(&s, &written)?;
    if report.ok() {
        println!(
            "verify: all checks hold (length {:.2} km, exposure {:.3} km)",
            report.measured.length_km, report.measured.exposure_km
        );
        Ok(())
    } else {
        for v in &report.violations {
            println!("verify: VIOLATION {v}");
        }
        Err(format!("{} violation(s)", report.violations.len()).into())
    }
}
