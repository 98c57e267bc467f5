//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod scenes;
pub mod scenes3d;

use uavplan::mission;
use uavplan::planner::Method;
use uavplan::report::{PlanResult, ResultOptions};
use uavplan::scenario::{self, Format, Scenario};
use uavplan::sim::PlanOptions;

/// Plans `s` with `method` and returns the result file.
pub fn plan(s: &Scenario, method: Method) -> PlanResult {
    let plan = mission::plan(s, method, &PlanOptions::default());
    PlanResult::new(s, &plan, None, uavplan::threat::MotionKind::ConstantVelocity, &ResultOptions::default())
}

/// A scenario from TOML text.
pub fn scene(toml: &str) -> Scenario {
    scenario::from_str(toml, Format::Toml).expect("test scene is valid")
}

/// A scene with the paper's vehicle on a 100 km area, start (0, 0) heading east, goal at
/// `goal` with radius `goal_r`, and `threats` (TOML `[[threats]]` tables).
pub fn paper_scene(goal: [f64; 2], goal_r: f64, heading_deg: f64, exposure_weight: f64, threats: &str) -> Scenario {
    scene(&paper_scene_toml(goal, goal_r, heading_deg, exposure_weight, threats))
}

/// The TOML text of [`paper_scene`]; `extra` follows the `[planner]` table's
/// `exposure_weight` line, so it may add planner keys before any `[[threats]]`.
pub fn paper_scene_toml(goal: [f64; 2], goal_r: f64, heading_deg: f64, exposure_weight: f64, extra: &str) -> String {
    format!(
        r#"
name = "test"
[area]
min_km = [-10.0, -50.0]
max_km = [110.0, 50.0]
[start]
position_km = [0.0, 0.0]
heading_deg = {heading_deg}
speed_kmh = 125.0
[goal]
center_km = [{}, {}]
radius_km = {goal_r}
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
[planner]
exposure_weight = {exposure_weight}
{extra}
"#,
        goal[0], goal[1]
    )
}
