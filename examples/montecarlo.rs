//! A Monte Carlo batch: seeded variants of a dynamic scene with random threat manoeuvres,
//! flown on every core, and their collision and arrival rates.
//!
//! `cargo run --release --example montecarlo [preset] [runs]` (default `dynamic-1`, 50).

use uavplan::mission::montecarlo::{self, McConfig};
use uavplan::planner::Method;
use uavplan::scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "dynamic-1".into());
    let runs: usize = args.next().map_or(Ok(50), |a| a.parse())?;
    let s = scenario::resolve(&name)?;
    let cfg = McConfig { runs, seed: 7, method: Method::ThroughOut, threat_motion: montecarlo::random_motion(&s) };
    cfg.check()?;
    let report = montecarlo::run(&s, &cfg, &|| {});
    let collided = report.runs.iter().filter(|r| r.collisions > 0).count();
    let arrived = report.runs.iter().filter(|r| r.reached_goal).count();
    let mut flight: Vec<f64> = report.runs.iter().map(|r| r.flight_time_s).collect();
    flight.sort_by(f64::total_cmp);
    println!(
        "{name}: {runs} variants (seeds 7..{}), {collided} with a collision, {arrived} arrived, median flight {:.0} s, {:.1} s wall",
        7 + runs - 1,
        montecarlo::quantile(&flight, 0.5),
        report.wall_time_s
    );
    Ok(())
}
