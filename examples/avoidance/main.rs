//! What avoiding moving threats costs, over seeded random scenes.
//!
//! Each scene is the dynamic presets' mission (start at (0, 0) km heading 45° at 125 km/h,
//! arrival circle of 10 km around (100, 100) km, the paper's vehicle, 45 km sensing range,
//! 0.5 km safety margin) with 2 to 8 moving circles of 5 km radius, each at a random place
//! in the area (not within 20 km of the start, not over the arrival circle), flying at
//! constant velocity in a random direction at 0 to 50 km/h. The scenes where flying straight
//! at the start's velocity would enter a threat before the arrival circle are the
//! *encounters*; over them the program reports the extra length flown against the same
//! method's flight of the scene without threats (median, 90th percentile, largest), the extra
//! time, the collisions and the loops (full turns within five minutes). The same seed gives
//! the same scenes and the same figures.
//!
//! ```sh
//! cargo run --release --example avoidance                     # 200 scenes from seed 1
//! cargo run --release --example avoidance -- --scenes 50 --seed 7 --method greedy-vo --list
//! ```

mod scenes;

use rayon::prelude::*;
use scenes::{Outcome, fly, scene_toml};
use uavplan::mission::montecarlo::quantile;
use uavplan::planner::Method;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let scenes: u64 = value("--scenes").map_or(200, |v| v.parse().expect("--scenes: a count"));
    let seed: u64 = value("--seed").map_or(1, |v| v.parse().expect("--seed: a number"));
    let method: Method = value("--method").map_or(Method::ThroughOut, |v| v.parse().expect("--method"));
    let list = args.iter().any(|a| a == "--list");
    if let Some(one) = value("--toml") {
        print!("{}", scene_toml(one.parse().expect("--toml: a seed"), true));
        return;
    }
    let started = std::time::Instant::now();
    let out: Vec<Outcome> = (seed..seed + scenes).into_par_iter().map(|k| fly(k, method)).collect();
    if list {
        for o in &out {
            println!(
                "seed {:4} encounter {:5} reached {:5} collisions {} min sep {:7.3} km extra {:7.3} km {:7.1} s loops {} planning {:6.1} ms",
                o.seed,
                o.encounter,
                o.reached,
                o.collisions,
                o.min_separation_km,
                o.extra_km,
                o.extra_s,
                o.loops,
                o.planning_ms
            );
        }
    }
    let enc: Vec<&Outcome> = out.iter().filter(|o| o.encounter).collect();
    let km: Vec<f64> = enc.iter().map(|o| o.extra_km).collect();
    let s: Vec<f64> = enc.iter().map(|o| o.extra_s).collect();
    let worst = enc.iter().max_by(|a, b| a.extra_km.total_cmp(&b.extra_km));
    println!("{scenes} scenes from seed {seed}, method {method}: {} encounters", enc.len());
    println!(
        "  extra length on encounters km: median {:.3}, p90 {:.3}, max {:.3} (seed {})",
        quantile(&km, 0.5),
        quantile(&km, 0.9),
        quantile(&km, 1.0),
        worst.map_or(0, |o| o.seed)
    );
    println!(
        "  extra time on encounters s:    median {:.1}, p90 {:.1}, max {:.1}",
        quantile(&s, 0.5),
        quantile(&s, 0.9),
        quantile(&s, 1.0)
    );
    println!(
        "  collisions: {} scenes; loops: {} in {} scenes; not arrived: {}",
        out.iter().filter(|o| o.collisions > 0).count(),
        out.iter().map(|o| o.loops).sum::<usize>(),
        out.iter().filter(|o| o.loops > 0).count(),
        out.iter().filter(|o| !o.reached).count()
    );
    let sep: Vec<f64> = out.iter().map(|o| o.min_separation_km).filter(|v| v.is_finite()).collect();
    println!("  least separation km: {:.3}; wall {:.1} s", quantile(&sep, 0.0), started.elapsed().as_secs_f64());
}
