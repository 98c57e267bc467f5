//! Issue 17's targets on the `avoidance` example's random scenes (2 to 8 moving 5 km
//! circles at constant velocity across the dynamic presets' mission): over the encounters of
//! the 200 scenes from seed 1, no collision, no loop, every scene arrived, a median extra
//! length of at most 0.25 km against the same flight without the threats, a 90th percentile
//! of at most 1 km and no scene over 4 km. The planner measured 0.214 / 0.877 / 3.33 km on
//! this set when the test was written: a change that loses the timed route's way past a
//! group (one turning point only, or the 1 km limit back) fails it.

// the example also reports the extra time and the planning time, which this test leaves
#[allow(dead_code)]
#[path = "../examples/avoidance/scenes.rs"]
mod scenes;

use rayon::prelude::*;
use uavplan::mission::montecarlo::quantile;
use uavplan::planner::Method;

#[test]
fn over_200_random_scenes_avoidance_costs_little_and_never_loops_or_collides() {
    let out: Vec<scenes::Outcome> = (1..=200u64).into_par_iter().map(|k| scenes::fly(k, Method::ThroughOut)).collect();
    for o in &out {
        assert!(o.reached, "seed {}: did not arrive", o.seed);
        assert_eq!(o.collisions, 0, "seed {}: collided", o.seed);
        assert_eq!(o.loops, 0, "seed {}: looped", o.seed);
        assert!(o.min_separation_km >= 0.5 - 1e-3, "seed {}: {} km from a threat's edge", o.seed, o.min_separation_km);
    }
    let enc: Vec<&scenes::Outcome> = out.iter().filter(|o| o.encounter).collect();
    assert!(enc.len() > 80, "setup: {} encounters", enc.len());
    let km: Vec<f64> = enc.iter().map(|o| o.extra_km).collect();
    let worst = enc.iter().max_by(|a, b| a.extra_km.total_cmp(&b.extra_km)).expect("encounters");
    assert!(quantile(&km, 0.5) <= 0.25, "median {:.3} km", quantile(&km, 0.5));
    assert!(quantile(&km, 0.9) <= 1.0, "90th percentile {:.3} km", quantile(&km, 0.9));
    assert!(worst.extra_km <= 4.0, "seed {}: {:.2} km extra", worst.seed, worst.extra_km);
}
