//! The fuzz targets' checks, shared with the regression tests of the main crate
//! (`tests/fuzz_regressions.rs` includes this file), so that a saved crashing input is
//! replayed by plain `cargo test` exactly as the fuzzer ran it.
//!
//! - [`check_parse`]: scenario parsing and validation on arbitrary bytes, as JSON and as
//!   TOML. No panic; an error renders to a non-empty message whose problems each name a
//!   field; a scenario that validates survives writing out and reading back in both formats.
//! - [`check_plan`]: the bytes become a small [`Scene`] (a few threats of every kind,
//!   vehicle limits, planner settings, from bounded ranges that also reach past the
//!   validation limits), which is validated; a valid one is planned with at most 0.05 s and
//!   30 horizons, and its result built, summarised, explained and verified. No panic; the
//!   run ends within its budget and [`BUDGET_SLACK_S`]; every number of the result is
//!   finite; no false arrival; the flown path keeps the vehicle limits as `verify` measures
//!   them.

#![allow(dead_code, reason = "each includer uses part of the harness")]

use arbitrary::{Arbitrary, Unstructured};
use serde::{Deserialize, Serialize};
use uavplan::mission;
use uavplan::planner::Method;
use uavplan::report::{PlanResult, ResultOptions, explain, summary};
use uavplan::scenario::{
    AreaFile, FenceFile, Format, GoalFile, MotionFile, PlannerFile, ScenarioError, ScenarioFile, StartFile, ThreatFile,
    VehicleFile, from_file, from_str,
};
use uavplan::sim::PlanOptions;
use uavplan::sim::metrics;
use uavplan::threat::MotionModel;

/// How far past its planning-time budget a run may end here, s: the documented slack is a
/// few tens of milliseconds (`docs/trust.md`); this allows a loaded machine and a debug
/// build, and still catches a run that ignores its budget (one such took 14 s on 0.05 s).
pub const BUDGET_SLACK_S: f64 = 1.0;

/// Parsing and validation of `data` as JSON and as TOML.
pub fn check_parse(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    check(&text, Format::Json);
    check(&text, Format::Toml);
}

fn check(text: &str, format: Format) {
    match from_str(text, format) {
        Ok(s) => {
            let json = serde_json::to_string(s.file()).expect("a valid scenario encodes as JSON");
            let back = from_str(&json, Format::Json).expect("its JSON reads back");
            assert_eq!(back, s, "JSON round trip changed the scenario");
            let toml = toml::to_string_pretty(s.file()).expect("a valid scenario encodes as TOML");
            let back = from_str(&toml, Format::Toml).expect("its TOML reads back");
            assert_eq!(back, s, "TOML round trip changed the scenario");
        }
        Err(e) => {
            let message = e.to_string();
            assert!(!message.is_empty());
            if let ScenarioError::Invalid(problems) = &e {
                assert!(!problems.is_empty());
                assert!(problems.iter().all(|p| !p.path.is_empty() && !p.message.is_empty()), "{message}");
            }
        }
    }
}

/// One threat of a [`Scene`], in small integers.
#[derive(Debug, Arbitrary)]
pub enum Threat {
    Circle { c: (i8, i8), r: u8 },
    Sector { c: (i8, i8), r: u8, axis: i16, span: u16 },
    Polygon { vs: Vec<(i8, i8)> },
    Moving { c: (i8, i8), r: u8, v: (i8, i8), manoeuvre: bool },
}

/// A small scene in small integers; [`scenario_file`] maps it to a scenario file.
#[derive(Debug, Arbitrary)]
pub struct Scene {
    side: u8,
    start: (u8, u8),
    heading: i16,
    speed: u8,
    goal: (i8, i8),
    goal_r: u8,
    speed_range: (u8, u8),
    accel: (i8, i8),
    bank: u8,
    threats: Vec<Threat>,
    weight: u8,
    segments: u8,
    segment_time: u8,
    guidance: bool,
    world_step: u8,
    random_motion: bool,
    seed: u64,
    /// A rectangular fence, its margins around the area in 255ths of 0.3 sides.
    fence: Option<(u8, u8, u8, u8)>,
    /// The scenario's default motion of moving threats: random manoeuvres.
    manoeuvre_default: bool,
}

/// `k` of 255 of the way from `lo` to `hi`.
fn frac(k: u8, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * f64::from(k) / 255.0
}

/// A coordinate from -0.25·side to 1.25·side, km.
fn coord(k: i8, side: f64) -> f64 {
    0.5 * side + side * 0.75 * f64::from(k) / 128.0
}

/// The scenario file of `s` (not yet validated).
#[must_use]
pub fn scenario_file(s: &Scene) -> ScenarioFile {
    let side = frac(s.side, 0.5, 200.0);
    let vmin = frac(s.speed_range.0, 0.0, 400.0);
    let vmax = vmin + frac(s.speed_range.1, -20.0, 300.0);
    let threats = s
        .threats
        .iter()
        .take(8)
        .map(|t| match t {
            Threat::Circle { c, r } => ThreatFile::Circle {
                center_km: [coord(c.0, side), coord(c.1, side)],
                radius_km: frac(*r, -1.0, 0.5 * side),
                floor_m: None,
                ceiling_m: None,
                name: None,
            },
            Threat::Sector { c, r, axis, span } => ThreatFile::Sector {
                center_km: [coord(c.0, side), coord(c.1, side)],
                radius_km: frac(*r, -1.0, 0.5 * side),
                axis_deg: f64::from(*axis) / 50.0,
                span_deg: f64::from(*span) / 150.0,
                floor_m: None,
                ceiling_m: None,
                name: None,
            },
            Threat::Polygon { vs } => ThreatFile::Polygon {
                vertices_km: vs.iter().take(12).map(|p| [coord(p.0, side), coord(p.1, side)]).collect(),
                floor_m: None,
                ceiling_m: None,
                name: None,
            },
            Threat::Moving { c, r, v, manoeuvre } => ThreatFile::MovingCircle {
                center_km: [coord(c.0, side), coord(c.1, side)],
                radius_km: frac(*r, -0.5, 0.2 * side),
                velocity_mps: [f64::from(v.0), f64::from(v.1)],
                manoeuvre: manoeuvre.then(|| MotionFile::RandomManoeuvre {
                    speed_max_kmh: 500.0,
                    accel_max_mps2: 2.0,
                    turn_rate_max_radps: 0.3,
                    command_hold_s: 5.0,
                }),
                name: None,
            },
        })
        .collect();
    ScenarioFile {
        name: "fuzz".into(),
        description: None,
        area: AreaFile { min_km: [0.0, 0.0], max_km: [side, side] },
        fence: s.fence.map(|(w, so, e, n)| FenceFile {
            min_km: Some([-frac(w, 0.0, 0.3 * side), -frac(so, 0.0, 0.3 * side)]),
            max_km: Some([side + frac(e, 0.0, 0.3 * side), side + frac(n, 0.0, 0.3 * side)]),
            vertices_km: None,
        }),
        terrain: None,
        start: StartFile {
            position_km: [frac(s.start.0, 0.0, side), frac(s.start.1, 0.0, side)],
            heading_deg: f64::from(s.heading) / 50.0,
            speed_kmh: vmin + frac(s.speed, -5.0, vmax - vmin + 5.0),
            altitude_m: None,
        },
        goal: GoalFile {
            center_km: [coord(s.goal.0, side), coord(s.goal.1, side)],
            radius_km: frac(s.goal_r, -0.5, 0.3 * side),
        },
        vehicle: VehicleFile {
            speed_kmh: [vmin, vmax],
            accel_mps2: [f64::from(s.accel.0) / 10.0, f64::from(s.accel.1) / 10.0],
            max_bank_deg: frac(s.bank, 0.0, 85.0),
            sensing_range_km: None,
            climb_mps: None,
            min_clearance_m: None,
            ceiling_m: None,
        },
        threats,
        threat_motion: s.manoeuvre_default.then_some(MotionFile::RandomManoeuvre {
            speed_max_kmh: 100.0,
            accel_max_mps2: 1.0,
            turn_rate_max_radps: 0.2,
            command_hold_s: 10.0,
        }),
        planner: PlannerFile {
            exposure_weight: Some(frac(s.weight, 0.0, 100.0)),
            horizon_segments: Some(usize::from(s.segments % 8)),
            segment_time_s: Some(frac(s.segment_time, 1.0, 400.0)),
            max_horizons: Some(30),
            max_planning_time_s: Some(0.05),
            global_guidance: Some(s.guidance),
            world_step_s: Some(frac(s.world_step, 0.0, 2.0)),
            ..PlannerFile::default()
        },
    }
}

fn finite(label: &str, v: f64) {
    assert!(v.is_finite(), "{label} is {v}");
}

/// The scene `data` decodes to, as libFuzzer's typed targets decode it (`None` when the
/// bytes run out first).
#[must_use]
pub fn scene(data: &[u8]) -> Option<Scene> {
    Scene::arbitrary_take_rest(Unstructured::new(data)).ok()
}

/// One planning case as saved for regressions: the scenario file (not yet validated) and
/// the run options. Saved as JSON, a case stays the same scene however [`Scene`] changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanCase {
    /// Seed of the random threat manoeuvres.
    pub seed: u64,
    /// Random manoeuvres (the paper's bounds) instead of constant velocity.
    pub random_motion: bool,
    /// The scenario.
    pub scenario: ScenarioFile,
}

/// The case of `scene`.
#[must_use]
pub fn plan_case(scene: &Scene) -> PlanCase {
    PlanCase { seed: scene.seed, random_motion: scene.random_motion, scenario: scenario_file(scene) }
}

/// Planning of `scene`; with `$UAVPLAN_FUZZ_DUMP` set, prints its [`PlanCase`] as JSON first
/// (ready to be saved in `tests/fuzz_regressions/plan/`).
pub fn check_plan(scene: &Scene) {
    let case = plan_case(scene);
    if std::env::var_os("UAVPLAN_FUZZ_DUMP").is_some() {
        eprintln!("{}", serde_json::to_string_pretty(&case).unwrap_or_default());
    }
    check_plan_case(&case);
}

/// Planning of `case`: see the module documentation for what is checked.
pub fn check_plan_case(case: &PlanCase) {
    let Ok(s) = from_file(case.scenario.clone()) else {
        return;
    };
    let options = PlanOptions {
        seed: case.seed,
        // as the CLI's --threat-motion: the scenario's random model, else the paper's
        threat_motion: Some(match (case.random_motion, s.threat_motion) {
            (false, _) => MotionModel::ConstantVelocity,
            (true, m @ MotionModel::RandomManoeuvre { .. }) => m,
            (true, MotionModel::ConstantVelocity) => MotionModel::RandomManoeuvre {
                speed_max_mps: 50.0 / 3.6,
                accel_max_mps2: 1.0,
                turn_rate_max_radps: 0.2,
                command_hold_s: 10.0,
            },
        }),
    };
    let plan = mission::plan(&s, Method::ThroughOut, &options);
    let planned_s = plan.record.planning_time.as_secs_f64();
    assert!(
        planned_s <= s.planner.max_planning_time_s + BUDGET_SLACK_S,
        "planned for {planned_s:.3} s on a budget of {} s",
        s.planner.max_planning_time_s
    );
    let m = metrics::evaluate(&s, &plan.record);
    let why = explain::explain(&s, &m);
    let r = PlanResult::new(
        &s,
        &plan,
        why,
        uavplan::threat::MotionKind::ConstantVelocity,
        &ResultOptions { sample_s: 1.0, seed: case.seed },
    );
    let _ = summary::summary(&r);
    assert!(!r.samples.is_empty(), "a result always holds the start");
    let mt = &r.metrics;
    for (label, v) in [
        ("length_km", mt.length_km),
        ("exposure_km", mt.exposure_km),
        ("max_depth", mt.max_depth),
        ("flight_time_s", mt.flight_time_s),
        ("cost", mt.cost),
        ("speed_min_kmh", mt.speed_min_kmh),
        ("speed_max_kmh", mt.speed_max_kmh),
        ("accel_tangential_min_mps2", mt.accel_tangential_min_mps2),
        ("accel_tangential_max_mps2", mt.accel_tangential_max_mps2),
        ("accel_magnitude_max_mps2", mt.accel_magnitude_max_mps2),
        ("accel_lateral_max_mps2", mt.accel_lateral_max_mps2),
        ("turn_rate_ratio_max", mt.turn_rate_ratio_max),
        ("join_velocity_error_mps", mt.join_velocity_error_mps),
    ] {
        finite(label, v);
    }
    for p in &r.samples {
        for v in [p.t_s, p.x_km, p.y_km, p.speed_kmh, p.heading_deg] {
            finite("sample", v);
        }
    }
    for g in &r.segments {
        for v in [g.p0_km[0], g.p0_km[1], g.p1_km[0], g.p1_km[1], g.p2_km[0], g.p2_km[1], g.t0_s, g.t1_s] {
            finite("segment", v);
        }
    }
    let rep = uavplan::verify::verify(s.file(), &r);
    for v in &rep.violations {
        assert!(v.rule != "arrival", "the result lies about arrival: {v}");
        assert!(
            !matches!(v.rule, "speed_max" | "speed_min" | "accel_tangential" | "turn_rate" | "jump" | "c1"),
            "the flown path breaks a vehicle limit: {v}"
        );
    }
}
