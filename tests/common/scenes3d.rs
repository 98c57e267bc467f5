//! Small scenes planned in three dimensions, over the presets' synthetic DEMs (paths relative
//! to the package root, where the tests run).

use uavplan::scenario::Scenario;

/// A low-lying scene (the `low-ceiling` synthetic DEM, 250 m ± 60 m) with a circle of 12 km
/// whose ceiling is 900 m across the straight line, a square with a floor of 1500 m to its
/// north, and a whole-column circle to its south.
pub const LOW_CEILING: &str = r#"
name = "low-ceiling-test"
origin = { lat_deg = 46.2, lon_deg = 11.5 }
[terrain]
file = "scenarios/terrain/low-ceiling.tif"
[area]
min_km = [-5.0, -20.0]
max_km = [65.0, 20.0]
[start]
position_km = [0.0, 0.0]
heading_deg = 0.0
speed_kmh = 125.0
altitude_m = 500.0
[goal]
center_km = [60.0, 0.0]
radius_km = 3.0
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
climb_mps = [-5.0, 5.0]
min_clearance_m = 100.0
ceiling_m = 2500.0
[[threats]]
kind = "circle"
center_km = [30.0, 0.0]
radius_km = 12.0
floor_m = 0.0
ceiling_m = 900.0
[[threats]]
kind = "polygon"
vertices_km = [[40.0, 8.0], [50.0, 8.0], [50.0, 18.0], [40.0, 18.0]]
floor_m = 1500.0
ceiling_m = 6000.0
[[threats]]
kind = "circle"
center_km = [20.0, -14.0]
radius_km = 4.0
"#;

/// The low-ceiling scene without its terrain: altitude is planned (the threats have floors
/// and ceilings), over a ground the planner takes at sea level.
pub fn no_terrain() -> Scenario {
    let text = LOW_CEILING.replace("[terrain]\nfile = \"scenarios/terrain/low-ceiling.tif\"\n", "");
    assert!(!text.contains("[terrain]"));
    super::scene(&text)
}

/// An open plain (the `radar-exposed` DEM) with a radar 8 km north of the straight line.
pub const RADAR: &str = r#"
name = "radar-test"
origin = { lat_deg = 45.8, lon_deg = 8.9 }
[terrain]
file = "scenarios/terrain/radar-exposed.tif"
[area]
min_km = [-5.0, -15.0]
max_km = [65.0, 25.0]
[start]
position_km = [0.0, 0.0]
heading_deg = 0.0
speed_kmh = 125.0
[goal]
center_km = [60.0, 0.0]
radius_km = 3.0
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
climb_mps = [-5.0, 5.0]
min_clearance_m = 100.0
ceiling_m = 3000.0
[planner]
exposure_weight = 0.3
[[threats]]
kind = "radar"
center_km = [30.0, 8.0]
antenna_agl_m = 15.0
range_km = 30.0
min_elevation_deg = -5.0
"#;
