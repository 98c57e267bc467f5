#[path = "dense_optimum.rs"]
#[allow(dead_code)]
mod dense_optimum;
use uavplan::planner::{self, Method, PlanOptions};
use uavplan::planner::global::RouteProblem;
use uavplan::sim::metrics;
fn main() {
    let n: u64 = std::env::args().nth(1).map(|a| a.parse().unwrap()).unwrap_or(20);
    let mut ratios = Vec::new();
    for seed in 0..n {
        let s = dense_optimum::random_scene(seed);
        let field = s.static_field();
        let region = RouteProblem::default_region(s.area, s.start.position_m, s.goal, s.fence.as_ref());
        let p = RouteProblem { field: &field, exposure_weight: s.planner.exposure_weight, goal: s.goal, fence: None, start_m: s.start.position_m, region };
        let d = dense_optimum::dense(&p, 500.0, 8);
        let t = std::time::Instant::now();
        let plan = planner::plan(&s, Method::ThroughOut, &PlanOptions::default());
        let el = t.elapsed();
        let m = metrics::evaluate(&s, &plan.record);
        let rc = plan.route.as_ref().map_or(f64::NAN, |r| r.cost_m);
        let k = m.kinematics;
        println!("seed {seed:3}: reached {} flown {:.2} route {:.2} dense {:.2} flown/dense {:.4} route/dense {:.4} E {:.2} t {:?} h {} v [{:.1},{:.1}] a {:.2}",
            plan.reached_goal(), m.cost_m/1e3, rc/1e3, d/1e3, m.cost_m/d, rc/d, m.exposure_m/1e3, el, plan.record.horizons.len(), k.speed_min_mps*3.6, k.speed_max_mps*3.6, k.accel_magnitude_max_mps2);
        ratios.push(m.cost_m / d);
    }
    ratios.sort_by(f64::total_cmp);
    println!("median {:.4} max {:.4}", ratios[ratios.len()/2], ratios[ratios.len()-1]);
}
