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

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use uavplan::mission;
use uavplan::mission::montecarlo::quantile;
use uavplan::planner::Method;
use uavplan::scenario::{self, Format, Scenario};
use uavplan::sim::{PlanOptions, metrics};

/// The scene of `seed` as TOML, and the threats' `(centre km, velocity m/s)`.
fn scene_toml(seed: u64, with_threats: bool) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(2..=8);
    let mut threats = String::new();
    let mut placed = 0;
    while placed < n {
        let (x, y): (f64, f64) = (rng.random_range(10.0..95.0), rng.random_range(10.0..95.0));
        let heading: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let speed_mps: f64 = rng.random_range(0.0..50.0) / 3.6;
        if x.hypot(y) < 20.0 || (x - 100.0).hypot(y - 100.0) < 17.0 {
            continue;
        }
        placed += 1;
        if with_threats {
            threats.push_str(&format!(
                "[[threats]]\nkind = \"moving_circle\"\ncenter_km = [{x:.4}, {y:.4}]\nradius_km = 5.0\nvelocity_mps = [{:.5}, {:.5}]\n\n",
                speed_mps * heading.cos(),
                speed_mps * heading.sin()
            ));
        }
    }
    format!(
        r#"name = "avoid-{seed}"
[area]
min_km = [0.0, 0.0]
max_km = [100.0, 100.0]
[start]
position_km = [0.0, 0.0]
heading_deg = 45.0
speed_kmh = 125.0
[goal]
center_km = [100.0, 100.0]
radius_km = 10.0
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
sensing_range_km = 45.0
[planner]
exposure_weight = 10.0
safety_margin_km = 0.5

{threats}"#
    )
}

fn scene(seed: u64, with_threats: bool) -> Scenario {
    scenario::from_str(&scene_toml(seed, with_threats), Format::Toml).expect("the generator makes valid scenes")
}

/// Whether flying straight on at the start's velocity enters a moving threat (at constant
/// velocity) before the arrival circle, checked every 0.5 s.
fn straight_collides(s: &Scenario) -> bool {
    let (p0, v) = (s.start.position_m, s.start.velocity_mps);
    let movers = s.moving_threats();
    let mut t = 0.0;
    loop {
        let p = p0 + t * v;
        if s.goal.contains(p) || t > 10_000.0 {
            return false;
        }
        if movers.iter().any(|(_, m)| p.distance(m.center_m + t * m.velocity_mps) < m.radius_m) {
            return true;
        }
        t += 0.5;
    }
}

struct Outcome {
    seed: u64,
    encounter: bool,
    reached: bool,
    collisions: usize,
    min_separation_km: f64,
    extra_km: f64,
    extra_s: f64,
    loops: usize,
    planning_ms: f64,
}

fn fly(seed: u64, method: Method) -> Outcome {
    let s = scene(seed, true);
    let calm = scene(seed, false);
    let plan = mission::plan(&s, method, &PlanOptions::default());
    let reference = mission::plan(&calm, method, &PlanOptions::default());
    let m = metrics::evaluate(&s, &plan.record);
    let r = metrics::evaluate(&calm, &reference.record);
    Outcome {
        seed,
        encounter: straight_collides(&s),
        reached: plan.reached_goal(),
        collisions: m.collisions,
        min_separation_km: m.min_separation_m.unwrap_or(f64::INFINITY) / 1000.0,
        extra_km: (m.length_m - r.length_m) / 1000.0,
        extra_s: m.flight_time_s - r.flight_time_s,
        loops: m.loops.len(),
        planning_ms: plan.record.planning_time.as_secs_f64() * 1e3,
    }
}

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
