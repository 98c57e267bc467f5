use uavplan::planner::through_out::ThroughOut;
use uavplan::scenario;
use uavplan::sim::Pilot;
fn main() {
    let s = scenario::resolve("static-1").unwrap();
    let mut pilot = ThroughOut::new(&s);
    let mut state = s.start;
    let mut prev = Vec::new();
    let mut t = 0.0;
    for h in 0..40 {
        let hp = pilot.plan(state, t, &[], &prev);
        let seg = hp.segments[0];
        println!(
            "h{h} t={t:.0} feasible {} fallback {} evals {} first: p0 ({:.2},{:.2}) p2 ({:.2},{:.2}) T {:.1}  ends: {:?}",
            hp.feasible,
            hp.fallback,
            hp.evaluations,
            seg.curve.p0.x / 1e3,
            seg.curve.p0.y / 1e3,
            seg.curve.p2.x / 1e3,
            seg.curve.p2.y / 1e3,
            seg.duration_s,
            hp.segments
                .iter()
                .map(|s| (
                    (s.curve.p2.x / 100.0).round() / 10.0,
                    (s.curve.p2.y / 100.0).round() / 10.0,
                    s.duration_s.round()
                ))
                .collect::<Vec<_>>()
        );
        t = seg.t1_s();
        state = uavplan::vehicle::VehicleState { position_m: seg.curve.p2, velocity_mps: seg.velocity(1.0) };
        prev = hp.segments[1..].to_vec();
        if s.goal.contains(state.position_m) {
            break;
        }
    }
}
