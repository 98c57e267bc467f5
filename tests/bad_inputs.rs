//! Bad input files, each run through the built binary in a temporary directory: the tool must
//! exit non-zero, name the field at fault and what is wrong with it (`path: problem`), leave
//! the input untouched, and never panic or print a backtrace.
//!
//! Most cases start from the preset `static-1` as JSON (threats 0 and 1 are sectors, 2–5
//! circles) and break one thing.

use serde_json::{Value, json};
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_uavplan");

/// The preset `static-1` as a JSON value.
fn base() -> Value {
    let s = uavplan::scenario::preset("static-1").expect("preset").load().expect("valid preset");
    serde_json::to_value(s.file()).expect("encode")
}

/// `static-1` with one change, as JSON text.
fn json_with(change: impl FnOnce(&mut Value)) -> String {
    let mut v = base();
    change(&mut v);
    serde_json::to_string_pretty(&v).expect("encode")
}

/// `static-1` as TOML text with `from` replaced by `to` (once; `from` must occur).
fn toml_with(from: &str, to: &str) -> String {
    let text = uavplan::scenario::preset("static-1").expect("preset").source;
    assert!(text.contains(from), "`{from}` is not in static-1.toml");
    text.replacen(from, to, 1)
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        // a panic would print a backtrace: make sure it would show
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run uavplan")
}

/// Asserts a failed run that did not panic and whose stderr holds every one of `expected`.
fn assert_refused(out: &Output, expected: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "exit status {:?} for a bad input; stderr:\n{stderr}", out.status);
    assert_eq!(out.status.code(), Some(1), "stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "panicked:\n{stderr}");
    assert!(!stderr.contains("stack backtrace") && !stderr.contains("RUST_BACKTRACE"), "backtrace:\n{stderr}");
    assert!(stderr.starts_with("error: "), "stderr:\n{stderr}");
    for e in expected {
        assert!(stderr.contains(e), "expected `{e}` in stderr:\n{stderr}");
    }
}

/// Writes `contents` to `file` in a fresh directory, runs `scenario check` and `plan` on it,
/// and asserts both refuse it with every one of `expected` in the message, leaving the file
/// byte-identical and no other file behind.
fn bad(file: &str, contents: impl AsRef<[u8]>, expected: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(file);
    std::fs::write(&path, contents.as_ref()).expect("write input");
    assert_refused(&run(dir.path(), &["scenario", "check", file]), expected);
    assert_refused(&run(dir.path(), &["plan", file, "--out", "result.json", "--plot", "plot.svg"]), expected);
    assert_eq!(std::fs::read(&path).expect("read input"), contents.as_ref(), "the input changed");
    let left: Vec<_> = std::fs::read_dir(dir.path()).expect("list").map(|e| e.expect("entry").file_name()).collect();
    assert_eq!(left.len(), 1, "files left behind: {left:?}");
}

fn bad_json(change: impl FnOnce(&mut Value), expected: &[&str]) {
    bad("scenario.json", json_with(change), expected);
}

fn bad_toml(from: &str, to: &str, expected: &[&str]) {
    bad("scenario.toml", toml_with(from, to), expected);
}

// --- not a scenario at all -------------------------------------------------------------

#[test]
fn empty_file() {
    bad("scenario.json", "", &["the file is empty"]);
    bad("scenario.toml", "  \n\t\n", &["the file is empty"]);
}

#[test]
fn binary_garbage() {
    let bytes: Vec<u8> = (0u32..512).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8 | 0x80).collect();
    bad("scenario.json", &bytes, &["not UTF-8"]);
    bad("scenario.bin", &bytes, &["not UTF-8"]);
}

#[test]
fn file_too_large() {
    // sparse: 65 MiB of nothing, written in no time
    let dir = tempfile::tempdir().expect("temp dir");
    let f = std::fs::File::create(dir.path().join("huge.json")).expect("create");
    f.set_len(uavplan::scenario::MAX_FILE_BYTES + 1).expect("set length");
    assert_refused(
        &run(dir.path(), &["scenario", "check", "huge.json"]),
        &["huge.json is 67108865 bytes, more than the limit of 64 MiB"],
    );
}

#[test]
fn json_array() {
    bad("scenario.json", "[1, 2, 3]", &["JSON error: .:", "a scenario is a JSON object"]);
}

#[test]
fn json_array_of_fields_in_order() {
    // serde would read a struct from its fields in order; a scenario is an object
    let v = base();
    let fields: Vec<Value> = v.as_object().expect("object").values().cloned().collect();
    bad("scenario.json", serde_json::to_string(&fields).expect("encode"), &["a scenario is a JSON object"]);
}

#[test]
fn geojson() {
    let g = json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [1.0, 2.0]}, "properties": {}}]});
    bad("area.geojson", g.to_string(), &["JSON error: features: unknown field `features`", "looks like GeoJSON"]);
}

#[test]
fn result_file_given_as_scenario() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["plan", "static-2", "--out", "result.json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let result = std::fs::read(dir.path().join("result.json")).expect("result");
    bad("result.json", result, &["format_version: unknown field", "looks like a plan result, not a scenario"]);
}

#[test]
fn a_number_instead_of_an_object() {
    bad("scenario.json", "42", &["JSON error: .: invalid type: integer `42`", "a scenario is a JSON object"]);
}

// --- syntax, with line and column --------------------------------------------------------

#[test]
fn malformed_json_reports_line_and_column() {
    bad("scenario.json", "{\n  \"name\": \"x\",\n  \"area\": }\n", &["JSON error:", "(line 3, column 11)"]);
}

#[test]
fn malformed_toml_reports_line_and_column() {
    bad_toml("name = \"static-1\"", "name = \"static-1", &["TOML error: .:", "(line 7, column 17)"]);
}

#[test]
fn duplicate_key() {
    bad("scenario.toml", toml_with("[area]", "[area]\nmin_km = [0.0, 0.0]"), &["TOML error", "duplicate key"]);
}

// --- unknown, missing and mistyped fields ---------------------------------------------

#[test]
fn unknown_top_level_field() {
    bad_json(|v| v["colour"] = json!("red"), &["JSON error: colour: unknown field `colour`"]);
}

#[test]
fn unknown_field_in_start() {
    bad_toml(
        "speed_kmh = 125.0",
        "speed_kmh = 125.0\naltitude_ft = 300",
        &["TOML error: start.altitude_ft: unknown field"],
    );
}

#[test]
fn unknown_field_in_a_threat() {
    bad_json(|v| v["threats"][2]["colour"] = json!("red"), &["threats[2].colour: unknown field `colour`"]);
}

#[test]
fn field_of_another_threat_kind() {
    bad_json(|v| v["threats"][2]["axis_deg"] = json!(30), &["threats[2]: unknown field `axis_deg` for kind `circle`"]);
}

#[test]
fn field_of_another_motion_model() {
    bad_json(
        |v| v["threat_motion"] = json!({"model": "constant_velocity", "speed_max_kmh": 50}),
        &["threat_motion: unknown field `speed_max_kmh` for model `constant_velocity`"],
    );
}

#[test]
fn missing_top_level_field() {
    bad_json(
        |v| drop(v.as_object_mut().expect("object").remove("vehicle")),
        &["JSON error: .: missing field `vehicle`"],
    );
}

#[test]
fn missing_field_in_goal() {
    bad_toml("radius_km = 10.0", "", &["TOML error: goal: missing field `radius_km`"]);
}

#[test]
fn missing_field_in_a_threat() {
    bad_json(
        |v| drop(v["threats"][2].as_object_mut().expect("object").remove("radius_km")),
        &["threats[2]: missing field `radius_km`"],
    );
}

#[test]
fn missing_threat_kind() {
    bad_json(
        |v| drop(v["threats"][4].as_object_mut().expect("object").remove("kind")),
        &["threats[4]: missing field `kind`"],
    );
}

#[test]
fn unknown_threat_kind() {
    bad_json(|v| v["threats"][1]["kind"] = json!("hexagon"), &["threats[1].kind: unknown variant `hexagon`"]);
}

#[test]
fn wrong_type_inside_a_threat() {
    bad_json(|v| v["threats"][3]["radius_km"] = json!("15"), &["threats[3].radius_km: invalid type: string \"15\""]);
}

#[test]
fn wrong_type_inside_a_motion_model() {
    bad_json(
        |v| v["threat_motion"] = json!({"model": "random_manoeuvre", "speed_max_kmh": "fast"}),
        &["threat_motion.speed_max_kmh: invalid type: string \"fast\""],
    );
}

#[test]
fn point_with_three_numbers() {
    bad_toml(
        "position_km = [0.0, 0.0]",
        "position_km = [0.0, 0.0, 3.0]",
        &["TOML error: start.position_km: invalid length 3, expected a point [x, y]"],
    );
    bad_json(
        |v| v["threats"][2]["center_km"] = json!([75.0]),
        &["threats[2].center_km: invalid length 1, expected a point [x, y]"],
    );
}

#[test]
fn negative_integer_for_a_count() {
    bad_json(|v| v["planner"]["max_horizons"] = json!(-1), &["planner.max_horizons: invalid value: integer `-1`"]);
}

// --- numbers that are not finite -------------------------------------------------------

#[test]
fn toml_nan() {
    bad_toml("heading_deg = 45.0", "heading_deg = nan", &["start.heading_deg: must be a finite number, got NaN"]);
}

#[test]
fn toml_infinity() {
    bad_toml("radius_km = 15.0", "radius_km = inf", &["threats[2].radius_km: must be a finite number, got inf"]);
    bad_toml("max_km = [100.0, 100.0]", "max_km = [100.0, -inf]", &["area.max_km[1]: must be a finite number"]);
}

#[test]
fn json_number_out_of_range() {
    bad("scenario.json", json_with(|_| ()).replacen("125.0", "1e999", 1), &["start.speed_kmh: number out of range"]);
}

// --- values that break the rules ---------------------------------------------------------

#[test]
fn negative_threat_radius() {
    bad_json(|v| v["threats"][3]["radius_km"] = json!(-5), &["threats[3].radius_km: must be > 0, got -5"]);
}

#[test]
fn zero_sector_radius() {
    bad_json(|v| v["threats"][0]["radius_km"] = json!(0), &["threats[0].radius_km: must be > 0, got 0"]);
}

#[test]
fn huge_threat_radius() {
    bad_json(|v| v["threats"][2]["radius_km"] = json!(1e300), &["threats[2].radius_km: must be ≤ 5000 km, got 1e300"]);
}

#[test]
fn span_zero() {
    bad_json(|v| v["threats"][0]["span_deg"] = json!(0), &["threats[0].span_deg: must be in (0, 360], got 0"]);
}

#[test]
fn span_over_a_turn() {
    bad_json(|v| v["threats"][1]["span_deg"] = json!(361), &["threats[1].span_deg: must be in (0, 360], got 361"]);
}

#[test]
fn sector_axis_far_out_of_range() {
    bad_json(|v| v["threats"][1]["axis_deg"] = json!(1e12), &["threats[1].axis_deg: must be in [-360, 360], got 1e12"]);
}

#[test]
fn speed_range_inverted() {
    bad_json(|v| v["vehicle"]["speed_kmh"] = json!([150, 100]), &["vehicle.speed_kmh: range is empty or inverted"]);
}

#[test]
fn speed_range_empty() {
    bad_json(|v| v["vehicle"]["speed_kmh"] = json!([120, 120]), &["vehicle.speed_kmh: range is empty or inverted"]);
}

#[test]
fn speed_not_positive() {
    bad_json(|v| v["vehicle"]["speed_kmh"] = json!([0, 150]), &["vehicle.speed_kmh[0]: must be > 0, got 0"]);
}

/// Issue 18, item 18: `[1e-9, 2e-9]` km/h was valid, and planning it ran out of memory (24 GB)
/// densifying the route at a hundred-millionth of a metre. (Only `scenario check` here: on a
/// build without the rule, `plan` would take the machine's memory.)
#[test]
fn speed_no_fixed_wing_flies() {
    for range in [json!([1e-9, 2e-9]), json!([5, 150])] {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("s.json"), json_with(|v| v["vehicle"]["speed_kmh"] = range.clone()))
            .expect("write");
        assert_refused(
            &run(dir.path(), &["scenario", "check", "s.json"]),
            &["vehicle.speed_kmh[0]: must be ≥ 10 km/h (no fixed wing flies slower"],
        );
    }
}

#[test]
fn speed_above_the_vehicle_bound() {
    bad_json(|v| v["vehicle"]["speed_kmh"] = json!([100, 2500]), &["vehicle.speed_kmh[1]: must be ≤ 2000 km/h"]);
}

#[test]
fn acceleration_range_without_zero() {
    bad_json(|v| v["vehicle"]["accel_mps2"] = json!([1, 5]), &["vehicle.accel_mps2: range must contain 0, got [1, 5]"]);
    bad_json(|v| v["vehicle"]["accel_mps2"] = json!([-5, -1]), &["vehicle.accel_mps2: range must contain 0"]);
}

#[test]
fn acceleration_range_empty() {
    bad_json(|v| v["vehicle"]["accel_mps2"] = json!([0, 0]), &["vehicle.accel_mps2: range is empty"]);
}

#[test]
fn bank_angle_out_of_range() {
    bad_json(|v| v["vehicle"]["max_bank_deg"] = json!(85), &["vehicle.max_bank_deg: must be in [1, 80], got 85"]);
}

#[test]
fn goal_radius_zero_or_negative() {
    bad_json(|v| v["goal"]["radius_km"] = json!(0), &["goal.radius_km: must be > 0, got 0"]);
    bad_json(|v| v["goal"]["radius_km"] = json!(-2.5), &["goal.radius_km: must be > 0, got -2.5"]);
}

#[test]
fn start_outside_the_area() {
    bad_json(|v| v["start"]["position_km"] = json!([-1, 50]), &["start.position_km: must lie inside the area"]);
}

#[test]
fn start_speed_outside_the_vehicle_limits() {
    bad_json(
        |v| v["start"]["speed_kmh"] = json!(99),
        &["start.speed_kmh: must be within vehicle.speed_kmh [100, 150], got 99"],
    );
    bad_json(
        |v| v["start"]["speed_kmh"] = json!(151),
        &["start.speed_kmh: must be within vehicle.speed_kmh [100, 150], got 151"],
    );
}

#[test]
fn start_heading_out_of_range() {
    bad_json(|v| v["start"]["heading_deg"] = json!(1e30), &["start.heading_deg: must be in [-360, 360], got 1e30"]);
    bad_json(|v| v["start"]["heading_deg"] = json!(-400), &["start.heading_deg: must be in [-360, 360], got -400"]);
}

#[test]
fn cruise_speed_outside_the_vehicle_limits() {
    bad_json(
        |v| v["planner"]["cruise_speed_kmh"] = json!(200),
        &["planner.cruise_speed_kmh: must be within vehicle.speed_kmh"],
    );
}

#[test]
fn moving_threat_faster_than_the_threat_model() {
    bad_json(
        |v| {
            v["threats"]
                .as_array_mut()
                .expect("array")
                .push(json!({"kind": "moving_circle", "center_km": [50, 50], "radius_km": 2, "velocity_mps": [200, 0]}))
        },
        &["threats[6].velocity_mps: speed 720.0 km/h exceeds the bound of 600 km/h"],
    );
}

#[test]
fn moving_threat_faster_than_its_own_manoeuvre_bound() {
    bad_json(
        |v| {
            v["threats"].as_array_mut().expect("array").push(json!({"kind": "moving_circle", "center_km": [50, 50],
                "radius_km": 2, "velocity_mps": [0, 20], "manoeuvre": {"model": "random_manoeuvre"}}))
        },
        &["threats[6].velocity_mps: speed 72.0 km/h exceeds the bound of 50 km/h"],
    );
}

#[test]
fn manoeuvre_speed_bound_above_the_threat_model() {
    bad_json(
        |v| v["threat_motion"] = json!({"model": "random_manoeuvre", "speed_max_kmh": 900}),
        &["threat_motion.speed_max_kmh: must be ≤ 600 km/h"],
    );
}

#[test]
fn too_many_threats() {
    bad_json(
        |v| {
            let t = v["threats"][2].clone();
            v["threats"] = Value::Array(vec![t; uavplan::scenario::MAX_THREATS + 1]);
        },
        &["threats: 50001 threats exceed the limit of 50000"],
    );
}

#[test]
fn too_many_polygon_vertices() {
    bad_json(
        |v| {
            let ring: Vec<Value> = (0..5001)
                .map(|k| {
                    let a = std::f64::consts::TAU * f64::from(k) / 5001.0;
                    json!([50.0 + 5.0 * a.cos(), 50.0 + 5.0 * a.sin()])
                })
                .collect();
            v["threats"].as_array_mut().expect("array").push(json!({"kind": "polygon", "vertices_km": ring}));
        },
        &["threats[6].vertices_km: 5001 vertices exceed the limit of 5000"],
    );
}

#[test]
fn mission_longer_than_the_limit() {
    bad_json(
        |v| v["goal"]["center_km"] = json!([5200, 0]),
        &["goal.center_km: mission of 5200 km is longer than the limit"],
    );
}

#[test]
fn area_larger_than_the_limit() {
    bad_json(|v| v["area"]["max_km"] = json!([6000, 100]), &["area.max_km[0]: side 6000 km is longer than the limit"]);
}

#[test]
fn area_inverted() {
    bad_json(|v| v["area"]["max_km"] = json!([100, -5]), &["area.max_km[1]: must be greater than area.min_km[1]"]);
}

#[test]
fn coordinate_far_out_of_range() {
    bad_json(
        |v| v["threats"][2]["center_km"] = json!([1e300, 0]),
        &["threats[2].center_km[0]: must be in [-10000, 10000], got 1e300"],
    );
}

#[test]
fn polygon_not_simple() {
    bad_json(
        |v| {
            v["threats"]
                .as_array_mut()
                .expect("array")
                .push(json!({"kind": "polygon", "vertices_km": [[10, 10], [20, 20], [20, 10], [10, 20]]}))
        },
        &["threats[6].vertices_km: polygon is not simple: edges 0 and 2 cross"],
    );
}

#[test]
fn polygon_with_too_few_vertices() {
    bad_json(
        |v| {
            v["threats"]
                .as_array_mut()
                .expect("array")
                .push(json!({"kind": "polygon", "vertices_km": [[10, 10], [20, 20]]}))
        },
        &["threats[6].vertices_km: needs at least 3 distinct vertices, got 2"],
    );
}

#[test]
fn fence_that_excludes_the_start() {
    bad_json(
        |v| v["fence"] = json!({"min_km": [10, 10], "max_km": [120, 120]}),
        &["fence: the start position lies outside the fence"],
    );
}

/// Issue 18, item 10: static-1's arrival circle (centre (100, 100), radius 10 km) beyond
/// a fence corner at (90.5, 90.5), 13.4 km away, passed: each edge's half-plane reaches the
/// circle, the corner does not. A corner at (93, 93), 9.9 km away, does reach it.
#[test]
fn fence_whose_corner_stops_short_of_the_arrival_circle() {
    bad_json(
        |v| v["fence"] = json!({"min_km": [-10, -10], "max_km": [90.5, 90.5]}),
        &["fence: the arrival circle lies wholly outside the fence: its centre is 13.435 km from the fence"],
    );
    let reaching = json_with(|v| v["fence"] = json!({"min_km": [-10, -10], "max_km": [93, 93]}));
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("s.json"), reaching).expect("write");
    let out = run(dir.path(), &["scenario", "check", "s.json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn planner_settings_out_of_range() {
    bad_json(|v| v["planner"]["horizon_segments"] = json!(0), &["planner.horizon_segments: must be in [1, 6], got 0"]);
    bad_json(|v| v["planner"]["max_horizons"] = json!(0), &["planner.max_horizons: must be in [1, 1000000], got 0"]);
    bad_json(
        |v| v["planner"]["max_planning_time_s"] = json!(0),
        &["planner.max_planning_time_s: must be in [0.001, 3600], got 0"],
    );
    bad_json(
        |v| v["planner"]["world_step_s"] = json!(-0.1),
        &["planner.world_step_s: must be in [0.001, 10], got -0.1"],
    );
}

#[test]
fn empty_name() {
    bad_json(|v| v["name"] = json!("  "), &["name: must not be empty"]);
}

#[test]
fn every_problem_is_listed() {
    bad_json(
        |v| {
            v["threats"][3]["radius_km"] = json!(-5);
            v["goal"]["radius_km"] = json!(0);
            v["vehicle"]["max_bank_deg"] = json!(0);
        },
        &[
            "invalid scenario:",
            "  - threats[3].radius_km: must be > 0, got -5",
            "  - goal.radius_km: must be > 0, got 0",
            "  - vehicle.max_bank_deg: must be in [1, 80], got 0",
        ],
    );
}

// --- legal but unusual ---------------------------------------------------------------------

#[test]
fn start_inside_a_threat_is_legal_and_said() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = json_with(|v| {
        v["start"]["position_km"] = json!([10, 10]);
        v["threats"]
            .as_array_mut()
            .expect("array")
            .push(json!({"kind": "circle", "center_km": [10, 10], "radius_km": 3}));
    });
    std::fs::write(dir.path().join("s.json"), &text).expect("write");
    let check = run(dir.path(), &["scenario", "check", "s.json"]);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    assert!(String::from_utf8_lossy(&check.stdout).contains("the start lies inside threats [6]"));
    let plan = run(dir.path(), &["plan", "s.json", "--out", "r.json"]);
    assert!(plan.status.success(), "{}", String::from_utf8_lossy(&plan.stderr));
    let summary = String::from_utf8_lossy(&plan.stdout);
    assert!(summary.contains("note:          the start lies inside threat 6"), "{summary}");
    let verify = run(dir.path(), &["verify", "s.json", "r.json"]);
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stdout));
}

// --- bad command-line values and other inputs ----------------------------------------------

#[test]
fn no_such_scenario() {
    let dir = tempfile::tempdir().expect("temp dir");
    assert_refused(&run(dir.path(), &["plan", "no-such-file.json"]), &["no preset or file named `no-such-file.json`"]);
}

#[test]
fn bad_command_line_numbers() {
    let dir = tempfile::tempdir().expect("temp dir");
    assert_refused(
        &run(dir.path(), &["plan", "static-1", "--max-planning-time-s", "0"]),
        &["--max-planning-time-s: must be in"],
    );
    assert_refused(&run(dir.path(), &["plan", "static-1", "--max-planning-time-s", "NaN"]), &["--max-planning-time-s"]);
    assert_refused(&run(dir.path(), &["plan", "static-1", "--sample-s=-1"]), &["--sample-s: must be > 0"]);
    assert_refused(&run(dir.path(), &["plan", "static-1", "--exposure-weight", "inf"]), &["--exposure-weight"]);
}

#[test]
fn result_file_that_is_not_a_result() {
    // `verify` says "could not check" with status 2 (1 is "the result violates the scenario")
    let unchecked = |out: &Output, expected: &str| {
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "stderr:\n{stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(expected), "stderr:\n{stderr}");
        assert!(!stderr.contains("panicked"), "panicked:\n{stderr}");
    };
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("r.json"), "{\"samples\": 3}").expect("write");
    unchecked(&run(dir.path(), &["verify", "static-1", "r.json"]), "r.json is not a result file");
    std::fs::write(dir.path().join("r.json"), [0xff, 0xfe, 0x00]).expect("write");
    unchecked(&run(dir.path(), &["verify", "static-1", "r.json"]), "r.json is not a result file");
    unchecked(&run(dir.path(), &["verify", "static-1", "nothing.json"]), "cannot read nothing.json");
}

// --- geographic positions ----------------------------------------------------------------

/// The geographic preset `highlands` (threats 0 circle, 1 polygon, 2 sector, 3 polygon) with
/// one change, as JSON text.
fn geo_json_with(change: impl FnOnce(&mut Value)) -> String {
    let s = uavplan::scenario::preset("highlands").expect("preset").load().expect("valid preset");
    let mut v = s.source_document().expect("a geographic preset").clone();
    change(&mut v);
    serde_json::to_string_pretty(&v).expect("encode")
}

fn bad_geo(change: impl FnOnce(&mut Value), expected: &[&str]) {
    bad("scenario.json", geo_json_with(change), expected);
}

#[test]
fn geographic_latitude_out_of_range() {
    bad_geo(
        |v| v["threats"][1]["vertices"][1]["lat_deg"] = json!(95),
        &["threats[1].vertices[1].lat_deg: must be in [-90, 90], got 95"],
    );
}

#[test]
fn geographic_longitude_out_of_range_in_the_origin() {
    bad_geo(|v| v["origin"]["lon_deg"] = json!(200), &["origin.lon_deg: must be in [-180, 180], got 200"]);
}

#[test]
fn geographic_position_not_an_object() {
    bad_geo(|v| v["goal"]["center"] = json!([56.4, -3.4]), &["goal.center: expected a position"]);
}

#[test]
fn geographic_position_with_an_unknown_key() {
    bad_geo(|v| v["start"]["position"]["alt_m"] = json!(100), &["start.position: unknown field `alt_m`"]);
}

#[test]
fn geographic_and_km_position_together() {
    bad_geo(
        |v| v["goal"]["center_km"] = json!([60, -130]),
        &["goal.center: give either `center` (lat/lon) or `center_km`, not both"],
    );
}

#[test]
fn geographic_position_too_far_from_the_origin() {
    bad_geo(
        |v| v["threats"][0]["center"] = json!({"lat_deg": 40.0, "lon_deg": -4.0}),
        &["threats[0].center: lies", "km from the origin", "within 1000 km"],
    );
}

#[test]
fn geographic_threats_need_an_origin_when_the_start_is_in_km() {
    bad_json(
        |v| {
            v["threats"]
                .as_array_mut()
                .expect("array")
                .push(json!({"kind": "circle", "center": {"lat_deg": 1, "lon_deg": 1}, "radius_km": 3}))
        },
        &["origin: required: the start is in km and other positions are in lat/lon"],
    );
}

#[test]
fn geographic_area_corners_inverted() {
    bad_geo(
        |v| {
            v["area"] = json!({"min": {"lat_deg": 57.7, "lon_deg": -4.6}, "max": {"lat_deg": 56.2, "lon_deg": -3.0}});
        },
        &["area.max: must lie north-east of area.min"],
    );
}

#[test]
fn geographic_latitude_of_the_wrong_type() {
    bad_geo(
        |v| v["start"]["position"]["lat_deg"] = json!("57.6"),
        &["start.position.lat_deg: expected a number of degrees"],
    );
}

#[test]
fn bad_origin_option_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["plan", "static-1", "--origin", "91,0"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("lat_deg: must be in [-90, 90], got 91"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Issue 18, item 13: `plan /dev/zero` read without bound (the limit came from the size the
/// file reports, 0 for a device). Reading stops one byte past the limit.
#[cfg(unix)]
#[test]
fn a_device_is_read_no_further_than_the_limit() {
    let dir = tempfile::tempdir().expect("temp dir");
    for args in [&["scenario", "check", "/dev/zero"][..], &["plan", "/dev/zero"]] {
        let started = std::time::Instant::now();
        let out = run(dir.path(), args);
        assert_refused(&out, &["/dev/zero holds more than the limit of 64 MiB"]);
        // a loose bound: reading 64 MiB takes well under a second, reading on never ends
        assert!(started.elapsed().as_secs_f64() < 30.0, "{args:?}: {:?}", started.elapsed());
    }
}

/// Result files have a limit too (they had none): a sparse file past it is refused unread.
#[test]
fn a_result_file_past_the_limit_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let f = std::fs::File::create(dir.path().join("huge.json")).expect("create");
    f.set_len(uavplan::report::result::MAX_RESULT_BYTES + 1).expect("set length");
    let out = run(dir.path(), &["verify", "static-1", "huge.json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("huge.json holds more than the limit of 512 MiB"), "{stderr}");
}

/// The simplicity test looks only at edges whose boxes meet (an R-tree; every pair took
/// seconds on 20 polygons of 5 000 vertices) and still names the first crossing pair, as
/// comparing every pair does.
#[test]
fn a_large_polygon_that_crosses_itself_names_its_first_crossing() {
    let n = 2_000;
    let mut vs: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let r = if i % 2 == 0 { 10.0 } else { 4.0 };
            [50.0 + r * a.cos(), 50.0 + r * a.sin()]
        })
        .collect();
    vs.swap(300, 1_100);
    // every pair of non-adjacent edges, by orientation signs
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    let proper = |a, b, c, d| {
        let (d1, d2, d3, d4) = (orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d));
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    };
    let first = (0..n)
        .flat_map(|i| (i + 2..n).map(move |j| (i, j)))
        .find(|&(i, j)| !(i == 0 && j == n - 1) && proper(vs[i], vs[(i + 1) % n], vs[j], vs[(j + 1) % n]))
        .expect("the swap makes edges cross");
    let expected = format!("threats[6].vertices_km: polygon is not simple: edges {} and {} cross", first.0, first.1);
    bad_json(
        |v| v["threats"].as_array_mut().expect("threats").push(json!({"kind": "polygon", "vertices_km": vs})),
        &[&expected],
    );
}
