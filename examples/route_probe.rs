use uavplan::planner::global::{RouteProblem, graph, plan_route};
use uavplan::scenario;
fn main() {
    for name in ["static-1", "static-2"] {
        let s = scenario::resolve(name).unwrap();
        let field = s.static_field();
        let region = RouteProblem::default_region(s.area, s.start.position_m, s.goal, s.fence.as_ref());
        for w in [10.0, f64::INFINITY] {
            let p = RouteProblem {
                field: &field,
                exposure_weight: w,
                goal: s.goal,
                fence: None,
                start_m: s.start.position_m,
                region,
            };
            let t = std::time::Instant::now();
            let g = graph::search(&p);
            let tg = t.elapsed();
            let r = plan_route(&p);
            let tr = t.elapsed();
            match (g, r) {
                (Some(g), Some(r)) => {
                    let gc = p.polyline_cost(&g);
                    println!(
                        "{name} w={w}: graph cost {:.3} km ({} pts, {:?}), refined {:.3} km len {:.3} km ({} pts, {:?})",
                        gc / 1000.0,
                        g.len(),
                        tg,
                        r.cost_m / 1000.0,
                        r.length_m / 1000.0,
                        r.points.len(),
                        tr
                    );
                    let e = (r.cost_m - r.length_m) / w / 1000.0;
                    println!(
                        "   exposure {:.3} km; pts: {:?}",
                        e,
                        r.points
                            .iter()
                            .map(|p| ((p.x / 100.0).round() / 10.0, (p.y / 100.0).round() / 10.0))
                            .collect::<Vec<_>>()
                    );
                }
                _ => println!("{name} w={w}: no route"),
            }
        }
    }
}
