//! Property tests over random scenes (`common::scenes`): results an independent checker
//! accepts, deterministic planning, and lossless file round trips.
//!
//! Every planning property runs for every method in [`METHODS`] (Through-out, Cross Gaps,
//! Detour and greedy VO); adding a method to the planner is one line there. Case counts are
//! small because each case plans a whole mission (10–50 ms in release); proptest prints the
//! failing seed, and `common::scenes::random_scene` rebuilds the scene from it.
//!
//! A scene that once failed is kept as a scenario file in `tests/property_regressions/`,
//! named after what it found, and replayed from the file: a seed means another scene as soon
//! as the generator changes, a file means the same scene for good.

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
const METHODS: &[Method] = &[Method::ThroughOut, Method::CrossGaps, Method::Detour, Method::GreedyVo];

/// The folder of the regression scenes.
fn regressions_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/property_regressions")
}

/// The regression scene `name` (a file of `tests/property_regressions/`).
fn regression(name: &str) -> uavplan::scenario::Scenario {
    let path = regressions_dir().join(format!("{name}.json"));
    scenario::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The property of [`results_pass_the_independent_check`] for one scene and method.
fn check_result(s: &uavplan::scenario::Scenario, method: Method) -> Result<(), String> {
    let r = common::plan(s, method);
    let rep = verify(s.file(), &r);
    if r.reached_goal {
        if !rep.ok() {
            return Err(format!("{method}: {:#?}", rep.violations));
        }
    } else {
        if r.reason.is_none() {
            return Err(format!("{method}: no reason for not arriving"));
        }
        let broken: Vec<_> = rep.violations.iter().filter(|v| VEHICLE_RULES.contains(&v.rule)).collect();
        if !broken.is_empty() {
            return Err(format!("{method}: {broken:#?}"));
        }
    }
    Ok(())
}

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
            // an arrival passes every check; an honest non-arrival has a reason and keeps
            // every vehicle limit
            if let Err(e) = check_result(&s, method) {
                prop_assert!(false, "seed {seed}: {e}");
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

/// Every scene of `tests/property_regressions/` passes the independent check with every
/// method; the folder must be there and hold scenes (a test over nothing would pass).
#[test]
fn every_regression_scene_passes_the_independent_check_with_every_method() {
    let dir = regressions_dir();
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let mut names: Vec<std::path::PathBuf> =
        entries.map(|e| e.expect("entry").path()).filter(|p| p.extension().is_some_and(|x| x == "json")).collect();
    names.sort();
    assert!(names.len() >= 4, "the regression scenes are gone from {}", dir.display());
    for path in names {
        let s = scenario::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for &method in METHODS {
            if let Err(e) = check_result(&s, method) {
                panic!("{}: {e}", path.display());
            }
        }
    }
}

/// Found by `results_pass_the_independent_check` (seed 13669816424114531696 of the
/// generator then): the first horizon's only start (the route ahead, behind the start
/// heading) ended outside the speed limits, and that plan was flown because a static
/// keep-out violation of the straight fallback counted as a vehicle-limit violation. The
/// flown speed went from 89 to 236 km/h with limits [100, 150].
#[test]
fn regression_first_horizon_outside_the_speed_limits() {
    let s = regression("first-horizon-outside-the-speed-limits");
    let r = common::plan(&s, Method::ThroughOut);
    let m = &verify(s.file(), &r).measured;
    assert!(m.speed_range_kmh.0 >= 99.5 && m.speed_range_kmh.1 <= 150.5, "{m:?}");
}

/// Found by `results_pass_the_independent_check` (seed 14846305724555392733): the 1 s
/// sample before arrival lay 0.4 mm outside the arrival circle, within the checker's 1 mm
/// tolerance, so `verify` called the path one that "continues after entering the arrival
/// circle".
#[test]
fn regression_sample_grazing_the_arrival_circle_before_arrival() {
    let s = regression("sample-grazing-the-arrival-circle-before-arrival");
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

/// Found by the same property (seed 6859425086757805154): the planner measured a
/// crossing's depth at nine points of each chord, and a straight chord across a polygon has
/// its deepest point anywhere, so the result claimed 4.04 km where the path went 4.21 km
/// deep.
#[test]
fn regression_depth_measured_between_chord_points() {
    let s = regression("depth-measured-between-chord-points");
    let r = common::plan(&s, Method::ThroughOut);
    let rep = verify(s.file(), &r);
    assert!(
        (rep.measured.max_depth_km - r.metrics.max_depth).abs() < 0.01,
        "{} vs {}",
        rep.measured.max_depth_km,
        r.metrics.max_depth
    );
}

/// Found by `results_pass_the_independent_check` (seed 6599695240668804227): the path
/// grazed a sector's edge for 150 m at most 0.1 mm deep; the 1 s samples' chords cannot see
/// that, and `verify` called the (correct) exposure claim wrong by 0.15 km. It now checks
/// claims against the band the chords leave open.
#[test]
fn regression_grazing_crossing_between_samples() {
    let s = regression("grazing-crossing-between-samples");
    let r = common::plan(&s, Method::ThroughOut);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

/// Determinism with moving threats too: random manoeuvres are drawn from the seed alone.
#[test]
fn planning_with_random_manoeuvres_is_deterministic() {
    use uavplan::mission;
    use uavplan::report::ResultOptions;
    use uavplan::sim::PlanOptions;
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
                    let plan = mission::plan(&s, method, &options);
                    let r = PlanResult::new(
                        &s,
                        &plan,
                        None,
                        uavplan::threat::MotionKind::RandomManoeuvre,
                        &ResultOptions { sample_s: 1.0, seed },
                    );
                    serde_json::to_string(&without_times(r)).expect("encode")
                };
                assert!(run() == run(), "{name}, {method}, seed {seed}: two runs differ");
            }
        }
    }
}

/// Every method the planner has is in [`METHODS`] (the doc promised every method while the
/// list held Through-out alone).
#[test]
fn the_properties_cover_every_method() {
    for name in ["through-out", "cross-gaps", "detour", "greedy-vo"] {
        let m: Method = name.parse().expect("a method");
        assert!(METHODS.contains(&m), "{name} is not covered");
    }
    for m in Method::ALL {
        assert!(METHODS.contains(&m), "{m} is not covered");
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
