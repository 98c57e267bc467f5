//! Moving threats: the paper's dynamic presets, the mixed preset, sensing, reproducibility.
//! Separation is checked by `uavplan::verify`, which regenerates the threat tracks from the
//! scenario and the seed and measures the samples against them.

mod common;

use uavplan::geometry::TimedBezier;
use uavplan::mission;
use uavplan::mission::montecarlo::{McConfig, run};
use uavplan::planner::Method;
use uavplan::planner::through_out::ThroughOut;
use uavplan::planner::{HorizonPlan, Pilot};
use uavplan::report::{PlanResult, ResultOptions};
use uavplan::scenario;
use uavplan::sim::PlanOptions;
use uavplan::sim::{self, SimConfig};
use uavplan::threat::{MotionModel, MovingState};
use uavplan::vehicle::VehicleState;
use uavplan::verify::verify;

fn check(name: &str) -> PlanResult {
    let s = scenario::resolve(name).expect("preset");
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal, "{name}: {:?}", r.reason);
    assert_eq!(r.metrics.collisions, 0, "{name}");
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{name}: {:#?}", rep.violations);
    let sep = rep.measured.min_separation_km.expect("moving threats");
    // the safety margin (0.5 km) is kept, measured independently from the samples
    assert!(sep >= 0.5 - 1e-3, "{name}: closest edge {sep} km");
    let claimed = r.metrics.min_separation_km.expect("moving threats");
    assert!(claimed >= 0.5 - 1e-3, "{name}: closest edge at every world step {claimed} km");
    r
}

#[test]
fn dynamic_1_arrives_with_the_safety_margin() {
    check("dynamic-1");
}

#[test]
fn dynamic_2_arrives_with_the_safety_margin() {
    check("dynamic-2");
}

#[test]
fn dynamic_2x_arrives_with_the_safety_margin() {
    check("dynamic-2x");
}

#[test]
fn mixed_1_crosses_static_cover_and_avoids_moving_threats() {
    let r = check("mixed-1");
    // the static cover around the arrival circle is crossed once, at a thin point
    assert_eq!(r.crossings.len(), 1, "{:?}", r.crossings);
    assert!(r.metrics.exposure_km < 10.0);
}

/// Wraps a pilot and records what it was told.
struct Recorder<'a> {
    inner: ThroughOut<'a>,
    seen: Vec<(f64, VehicleState, Vec<MovingState>)>,
}

impl Pilot for Recorder<'_> {
    fn plan(&mut self, state: VehicleState, t_s: f64, known: &[MovingState], previous: &[TimedBezier]) -> HorizonPlan {
        self.seen.push((t_s, state, known.to_vec()));
        self.inner.plan(state, t_s, known, previous)
    }
}

#[test]
fn planner_sees_only_present_states_within_sensing_range() {
    let s = scenario::resolve("dynamic-1").expect("preset");
    let options = PlanOptions { seed: 3, threat_motion: Some(MotionModel::ConstantVelocity) };
    let config = SimConfig::from_scenario(&s, &options);
    let mut pilot = Recorder { inner: ThroughOut::new(&s), seen: Vec::new() };
    let record = sim::run(&s, &mut pilot, &config, std::time::Instant::now());
    assert!(record.reached_goal);
    let movers = s.moving_threats();
    let mut saw_any = false;
    for (t, state, known) in &pilot.seen {
        for k in known {
            saw_any = true;
            assert!(k.position_m.distance(state.position_m) <= s.sensing_range_m + 1e-6, "sensed beyond range at {t}");
            // the present state, recomputed from the scenario: constant velocity from t = 0
            let (_, m) = movers.iter().find(|(id, _)| *id == k.id).expect("known id");
            let now = m.center_m + *t * m.velocity_mps;
            assert!(k.position_m.distance(now) < 1.0, "threat {} at {t}: not its present position", k.id);
        }
        // every threat in range is known
        for (id, m) in &movers {
            let now = m.center_m + *t * m.velocity_mps;
            if now.distance(state.position_m) < s.sensing_range_m - 1.0 {
                assert!(known.iter().any(|k| k.id == *id), "threat {id} in range at {t} but unknown");
            }
        }
    }
    assert!(saw_any, "the threats come into range during the flight");
}

#[test]
fn random_manoeuvres_repeat_bit_for_bit_with_the_seed() {
    let s = scenario::resolve("dynamic-2x").expect("preset");
    let random = match s.threat_motion {
        m @ MotionModel::RandomManoeuvre { .. } => m,
        MotionModel::ConstantVelocity => panic!("dynamic-2x defines random manoeuvres"),
    };
    let go = |seed| {
        let plan = mission::plan(&s, Method::ThroughOut, &PlanOptions { seed, threat_motion: Some(random) });
        let mut r = PlanResult::new(
            &s,
            &plan,
            None,
            uavplan::threat::MotionKind::RandomManoeuvre,
            &ResultOptions { sample_s: 1.0, seed },
        );
        r.planning_time_ms = 0.0;
        for h in &mut r.horizons {
            h.solve_time_ms = 0.0;
        }
        r
    };
    let (a, b, c) = (go(11), go(11), go(12));
    assert!(a == b, "same seed, same run");
    assert!(a.threat_tracks != c.threat_tracks, "another seed moves the threats otherwise");
    // and the independent check regenerates the manoeuvres from the seed
    let rep = verify(s.file(), &a);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

#[test]
fn monte_carlo_batches_have_no_collisions() {
    for name in ["dynamic-1", "dynamic-2x"] {
        let s = scenario::resolve(name).expect("preset");
        let cfg = McConfig { runs: 24, seed: 100, method: Method::ThroughOut, threat_motion: s.threat_motion };
        let report = run(&s, &cfg, &|| {});
        assert_eq!(report.runs.len(), 24);
        for r in &report.runs {
            assert_eq!(r.collisions, 0, "{name} seed {}", r.seed);
            assert!(r.reached_goal, "{name} seed {}", r.seed);
        }
    }
}
