//! Property tests over random scenes (`common::scenes`): results an independent checker
//! accepts, deterministic planning, and lossless file round trips.
//!
//! Every planning property runs for every method in [`METHODS`]; adding a method to the
//! planner is one line there. Case counts are small because each case plans a whole mission
//! (10–50 ms in release); proptest prints the failing seed, and `common::scenes::random_scene`
//! rebuilds the scene from it.

mod common;

use common::scenes::{Cover, random_scene, random_scene_file};
use proptest::prelude::*;
use uavplan::planner::Method;
use uavplan::report::PlanResult;
use uavplan::scenario::{self, Format};
use uavplan::verify::verify;

/// Cases of a property: `default`, or `$UAVPLAN_PROPTEST_CASES` for a deeper run.
fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("UAVPLAN_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig::with_cases(n)
}

/// The methods every planning property covers.
const METHODS: &[Method] = &[Method::ThroughOut];

/// Rules of `verify` about the vehicle limits and the path's continuity, which hold for
/// every result, arrived or not.
const VEHICLE_RULES: &[&str] =
    &["speed_max", "speed_min", "accel_tangential", "turn_rate", "jump", "c1", "start_position"];

/// A result with the run's wall times zeroed: they are the only fields that may differ
/// between two runs of the same input.
fn without_times(mut r: PlanResult) -> PlanResult {
    r.planning_time_ms = 0.0;
    for h in &mut r.horizons {
        h.solve_time_ms = 0.0;
    }
    r
}

proptest! {
    #![proptest_config(cases(32))]

    #[test]
    fn results_pass_the_independent_check(seed in any::<u64>()) {
        let s = random_scene(seed);
        for &method in METHODS {
            let r = common::plan(&s, method);
            let rep = verify(s.file(), &r);
            if r.reached_goal {
                prop_assert!(rep.ok(), "{method}, seed {seed}: {:#?}", rep.violations);
            } else {
                // an honest non-arrival: a reason, and a path that keeps every vehicle limit
                prop_assert!(r.reason.is_some(), "{method}, seed {seed}: no reason for not arriving");
                let broken: Vec<_> = rep.violations.iter().filter(|v| VEHICLE_RULES.contains(&v.rule)).collect();
                prop_assert!(broken.is_empty(), "{method}, seed {seed}: {broken:#?}");
            }
        }
    }
}

proptest! {
    #![proptest_config(cases(12))]

    #[test]
    fn planning_is_deterministic(seed in any::<u64>()) {
        let s = random_scene(seed);
        for &method in METHODS {
            let a = without_times(common::plan(&s, method));
            let b = without_times(common::plan(&s, method));
            // compare the JSON, so that a difference shows as text rather than as two huge
            // debug dumps, and so that NaN-free equality is bit for bit
            let (ja, jb) = (serde_json::to_string(&a).expect("encode"), serde_json::to_string(&b).expect("encode"));
            prop_assert!(ja == jb, "{method}, seed {seed}: two runs differ");
        }
    }

    #[test]
    fn results_round_trip_through_json(seed in any::<u64>()) {
        let s = random_scene(seed);
        for &method in METHODS {
            let r = common::plan(&s, method);
            let text = serde_json::to_string_pretty(&r).expect("encode");
            let back: PlanResult = serde_json::from_str(&text).expect("decode");
            prop_assert!(back == r, "{method}, seed {seed}: the result changed through JSON");
            prop_assert_eq!(serde_json::to_string_pretty(&back).expect("encode"), text);
        }
    }
}

proptest! {
    #![proptest_config(cases(128))]

    #[test]
    fn scenarios_round_trip_through_json_and_toml(seed in any::<u64>()) {
        let s = random_scene(seed);
        let json = serde_json::to_string_pretty(s.file()).expect("encode JSON");
        let back = scenario::from_str(&json, Format::Json).expect("decode JSON");
        prop_assert_eq!(&back, &s);
        let toml = toml::to_string_pretty(s.file()).expect("encode TOML");
        let back = scenario::from_str(&toml, Format::Toml).expect("decode TOML");
        prop_assert_eq!(&back, &s);
        // and the texts are fixed points
        prop_assert_eq!(serde_json::to_string_pretty(back.file()).expect("encode"), json);
        prop_assert_eq!(toml::to_string_pretty(back.file()).expect("encode"), toml);
    }

    #[test]
    fn covered_goals_are_covered(seed in any::<u64>()) {
        // the generator's promise, checked with the planner's own cover test
        let (file, cover) = random_scene_file(seed);
        let s = scenario::from_file(file).expect("valid");
        let covered = uavplan::report::explain::goal_cover(&s, &s.static_field()).is_some();
        if cover != Cover::None {
            prop_assert!(covered, "seed {seed}: {cover:?} does not cover the arrival circle");
        }
    }
}

/// Found by `results_pass_the_independent_check`: the first horizon's only start (the route
/// ahead, behind the start heading) ended outside the speed limits, and that plan was flown
/// because a static keep-out violation of the straight fallback counted as a vehicle-limit
/// violation. The flown speed went from 89 to 236 km/h with limits [100, 150].
#[test]
fn regression_first_horizon_outside_the_speed_limits() {
    let s = random_scene(13_669_816_424_114_531_696);
    let r = common::plan(&s, Method::ThroughOut);
    let m = &verify(s.file(), &r).measured;
    assert!(m.speed_range_kmh.0 >= 99.5 && m.speed_range_kmh.1 <= 150.5, "{m:?}");
}

/// Found by `results_pass_the_independent_check`: the 1 s sample before arrival lay 0.4 mm
/// outside the arrival circle, within the checker's 1 mm tolerance, so `verify` called the
/// path one that "continues after entering the arrival circle".
#[test]
fn regression_sample_grazing_the_arrival_circle_before_arrival() {
    let s = random_scene(14_846_305_724_555_392_733);
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

/// Found by the same property: the planner measured a crossing's depth at nine points of
/// each chord, and a straight chord across a polygon has its deepest point anywhere, so the
/// result claimed 4.04 km where the path went 4.21 km deep.
#[test]
fn regression_depth_measured_between_chord_points() {
    let s = random_scene(6_859_425_086_757_805_154);
    let r = common::plan(&s, Method::ThroughOut);
    let rep = verify(s.file(), &r);
    assert!(
        (rep.measured.max_depth_km - r.metrics.max_depth).abs() < 0.01,
        "{} vs {}",
        rep.measured.max_depth_km,
        r.metrics.max_depth
    );
}

/// Found by `results_pass_the_independent_check`: the path grazed a sector's edge for
/// 150 m at most 0.1 mm deep; the 1 s samples' chords cannot see that, and `verify` called
/// the (correct) exposure claim wrong by 0.15 km. It now checks claims against the band
/// the chords leave open.
#[test]
fn regression_grazing_crossing_between_samples() {
    let s = random_scene(6_599_695_240_668_804_227);
    let r = common::plan(&s, Method::ThroughOut);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

/// Determinism with moving threats too: random manoeuvres are drawn from the seed alone.
#[test]
fn planning_with_random_manoeuvres_is_deterministic() {
    use uavplan::planner::{self, PlanOptions};
    use uavplan::report::ResultOptions;
    use uavplan::threat::MotionModel;
    let motion = MotionModel::RandomManoeuvre {
        speed_max_mps: 50.0 / 3.6,
        accel_max_mps2: 1.0,
        turn_rate_max_radps: 0.2,
        command_hold_s: 10.0,
    };
    for name in ["dynamic-1", "dynamic-2"] {
        let s = scenario::resolve(name).expect("preset");
        for seed in [1, 2] {
            for &method in METHODS {
                let options = PlanOptions { seed, threat_motion: Some(motion) };
                let run = || {
                    let plan = planner::plan(&s, method, &options);
                    let r =
                        PlanResult::new(&s, &plan, None, "random_manoeuvre", &ResultOptions { sample_s: 1.0, seed });
                    serde_json::to_string(&without_times(r)).expect("encode")
                };
                assert!(run() == run(), "{name}, {method}, seed {seed}: two runs differ");
            }
        }
    }
}

#[test]
fn the_generator_is_seeded() {
    assert_eq!(random_scene_file(7).0, random_scene_file(7).0);
    assert_ne!(random_scene_file(7).0, random_scene_file(8).0);
    // it makes every kind of scene within a few seeds
    let covers: Vec<Cover> = (0..40).map(|k| random_scene_file(k).1).collect();
    for c in [Cover::None, Cover::Disc, Cover::Ring] {
        assert!(covers.contains(&c), "{c:?} never made");
    }
}

/// Prints the scene of seed `$UAVPLAN_SEED` as JSON, to replay a failing case with the CLI:
/// `UAVPLAN_SEED=N cargo test --release --test properties print_scene -- --ignored --nocapture`.
#[test]
#[ignore = "a tool to replay a failing seed, not a test"]
fn print_scene() {
    let seed: u64 = std::env::var("UAVPLAN_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    println!("{}", serde_json::to_string_pretty(random_scene(seed).file()).expect("encode"));
}
