use uavplan::planner::{self, Method, PlanOptions};
use uavplan::scenario;
use uavplan::sim::metrics;
fn main() {
    let names: Vec<String> = std::env::args().skip(1).collect();
    for name in names {
        let mut s = scenario::resolve(&name).unwrap();
        if let Ok(v) = std::env::var("SEG_T") {
            let mut p = s.planner;
            p.segment_time_s = v.parse().unwrap();
            s = s.with_planner(p);
        }
        let t = std::time::Instant::now();
        let plan = planner::plan(&s, Method::ThroughOut, &PlanOptions::default());
        let el = t.elapsed();
        let m = metrics::evaluate(&s, &plan.record);
        let route_c = plan.route.as_ref().map(|r| r.cost_m / 1000.0).unwrap_or(f64::NAN);
        println!(
            "{name}: reached {} reason {:?} L {:.3} E {:.3} C {:.3} (route {:.3}) T {:.0}s horizons {} time {:?}",
            plan.reached_goal(),
            plan.reason(),
            m.length_m / 1e3,
            m.exposure_m / 1e3,
            m.cost_m / 1e3,
            route_c,
            m.flight_time_s,
            plan.record.horizons.len(),
            el
        );
        let k = m.kinematics;
        println!(
            "  speed [{:.2},{:.2}] km/h at [{:.2},{:.2}] lat {:.2} mag {:.2} turn {:.3} join {:.2e} collisions {} minsep {:?}",
            k.speed_min_mps * 3.6,
            k.speed_max_mps * 3.6,
            k.accel_tangential_min_mps2,
            k.accel_tangential_max_mps2,
            k.accel_lateral_max_mps2,
            k.accel_magnitude_max_mps2,
            k.turn_rate_ratio_max,
            k.join_velocity_error_mps,
            m.collisions,
            m.min_separation_m
        );
        let infeasible = plan.record.horizons.iter().filter(|h| !h.plan.feasible).count();
        let fb = plan.record.horizons.iter().filter(|h| h.plan.fallback).count();
        let evals: usize = plan.record.horizons.iter().map(|h| h.plan.evaluations).sum();
        let st: f64 = plan.record.horizons.iter().map(|h| h.solve_time_s).sum();
        println!(
            "  infeasible {} fallback {} evals/h {:.1} solve/h {:.3} ms",
            infeasible,
            fb,
            evals as f64 / plan.record.horizons.len() as f64,
            st * 1e3 / plan.record.horizons.len() as f64
        );
        if std::env::var("HORIZONS").is_ok() {
            for h in &plan.record.horizons {
                let sg = h.plan.segments[0];
                println!(
                    "   t {:.0} {:?} feas {} fb {} ev {} p0 ({:.2},{:.2}) ends {:?}",
                    h.t_s,
                    h.trigger,
                    h.plan.feasible,
                    h.plan.fallback,
                    h.plan.evaluations,
                    sg.curve.p0.x / 1e3,
                    sg.curve.p0.y / 1e3,
                    h.plan
                        .segments
                        .iter()
                        .map(|s| (
                            (s.curve.p2.x / 10.0).round() / 100.0,
                            (s.curve.p2.y / 10.0).round() / 100.0,
                            s.duration_s.round()
                        ))
                        .collect::<Vec<_>>()
                );
            }
        }
        for c in &m.crossings {
            println!(
                "  crossing threat {} {:.0}-{:.0}s E {:.3} km depth {:.3}",
                c.threat,
                c.enter_t_s,
                c.exit_t_s,
                c.exposure_m / 1e3,
                c.max_depth_m / 1e3
            );
        }
    }
}
