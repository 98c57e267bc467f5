//! Plan a built-in scenario with every method and print what each flew.
//!
//! `cargo run --release --example plan_preset [preset]` (default `static-1`).

use uavplan::mission::{self, Request};
use uavplan::report::summary;
use uavplan::scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "static-1".into());
    let s = scenario::resolve(&name)?;
    for checked in mission::compare(&s, &Request::default())? {
        let r = &checked.result;
        println!(
            "{:<12} reached {:<5} L {:>7.2} km  E {:>6.2} km  C {:>7.2}  check {}",
            r.method.name(),
            r.reached_goal,
            r.metrics.length_km,
            r.metrics.exposure_km,
            r.metrics.cost,
            if checked.passed() { "holds" } else { "FAILS" }
        );
    }
    // the full summary of the main method, as `uavplan plan` prints it
    let best = mission::plan_checked(&s, &Request::default())?;
    print!("\n{}", summary::summary(&best.result));
    Ok(())
}
