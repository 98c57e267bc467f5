//! The random moving-threat scenes of the `avoidance` example, shared with
//! `tests/avoidance_scenes.rs`: a seeded generator, and one scene flown against the same
//! scene without its threats.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uavplan::mission;
use uavplan::planner::Method;
use uavplan::scenario::{self, Format, Scenario};
use uavplan::sim::{PlanOptions, metrics};

/// The scene of `seed` as TOML, with its threats or, for the reference flight, without.
pub fn scene_toml(seed: u64, with_threats: bool) -> String {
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

pub fn scene(seed: u64, with_threats: bool) -> Scenario {
    scenario::from_str(&scene_toml(seed, with_threats), Format::Toml).expect("the generator makes valid scenes")
}

/// Whether flying straight on at the start's velocity enters a moving threat (at constant
/// velocity) before the arrival circle, checked every 0.5 s.
pub fn straight_collides(s: &Scenario) -> bool {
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

pub struct Outcome {
    pub seed: u64,
    pub encounter: bool,
    pub reached: bool,
    pub collisions: usize,
    pub min_separation_km: f64,
    pub extra_km: f64,
    pub extra_s: f64,
    pub loops: usize,
    pub planning_ms: f64,
}

pub fn fly(seed: u64, method: Method) -> Outcome {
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
