//! The keys that make a scenario three-dimensional: the terrain, the start's altitude, the
//! vertical limits, threats' floors and ceilings, and radars.
//!
//! A scenario without any of them is flown level at the start's altitude, as in the plane.
//! With terrain, a threat with a floor or a ceiling, or a radar, altitude is planned: the
//! scenario then carries the [`Airspace`] the planner reads, built here once (terrain
//! envelope, radar surfaces, best coverage), so that every run of the scenario shares it.

use super::error::{Check, num};
use super::{Scenario, ScenarioError, ThreatSpec};
use crate::airspace::Airspace;
use crate::geometry::{Aabb, Vec2};
use crate::terrain::{Dem, Terrain};
use crate::threat::{Radar, RadarMask, Volume};
use crate::units::km_to_m;
use crate::vehicle::VerticalLimits;
use std::path::PathBuf;
use std::sync::Arc;

/// Where a scenario's DEM file is looked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TerrainSource {
    /// Relative to this directory (the scenario file's).
    Dir(PathBuf),
    /// Among the presets' DEMs, compiled in.
    Embedded,
}

/// Grid step of the planner's radar surfaces, m.
pub const RADAR_MASK_STEP_M: f64 = 150.0;
/// A radar's lowest elevation when the file gives none: no limit, degrees.
pub const NO_ELEVATION_LIMIT_DEG: f64 = -89.0;
/// Highest ceiling, threat floor or ceiling accepted, m above mean sea level.
pub const MAX_ALTITUDE_M: f64 = 30_000.0;
/// Lowest altitude accepted, m (the shores of the Dead Sea lie 430 m below sea level).
pub const MIN_ALTITUDE_M: f64 = -1_000.0;
/// Reach of the ground a default start altitude clears, m: a start at the clearance over
/// ground rising ahead, with no vertical speed, would sink under it in its first seconds
/// (a quadratic segment cannot climb at once), so the default clears the highest ground
/// within this distance of the start by the clearance.
pub const START_GROUND_REACH_M: f64 = 2_000.0;
/// Spacing of the ground read within [`START_GROUND_REACH_M`] of the start, m.
const START_GROUND_STEP_M: f64 = 100.0;
/// Height a default start altitude keeps above the clearance over that ground, m: the
/// horizons keep 20 m above the clearance (room for an autopilot's altitude loop), and their
/// ground row, a soft minimum over a segment's samples, reads up to some 10 m under the
/// least of them where they are alike (level flight over level ground). A default start
/// lower than that would begin with a first horizon that no plan meets, and fly what an
/// infeasible solve stopped at.
pub const START_MARGIN_M: f64 = 30.0;

/// Checks the vehicle's vertical limits.
pub(super) fn check_limits(ck: &mut Check, file: &super::ScenarioFile, speed_min_mps: f64) -> VerticalLimits {
    let v = &file.vehicle;
    let mut out = VerticalLimits::default();
    if let Some([descent, climb]) = v.climb_mps {
        let finite = ck.finite("vehicle.climb_mps[0]", descent) & ck.finite("vehicle.climb_mps[1]", climb);
        if finite {
            if descent > 0.0 {
                ck.fail("vehicle.climb_mps[0]", format!("the largest descent must be ≤ 0, got {}", num(descent)));
            }
            if climb <= 0.0 {
                ck.fail("vehicle.climb_mps[1]", format!("the largest climb must be > 0, got {}", num(climb)));
            }
            for (k, rate) in [(0, descent), (1, climb)] {
                if rate.abs() >= speed_min_mps && speed_min_mps > 0.0 {
                    ck.fail(
                        format!("vehicle.climb_mps[{k}]"),
                        format!(
                            "{} m/s is not below the slowest airspeed ({:.1} m/s): a fixed wing climbs and descends along its path",
                            num(rate),
                            speed_min_mps
                        ),
                    );
                }
            }
            out.descent_max_mps = descent;
            out.climb_max_mps = climb;
        }
    }
    if let Some(c) = v.min_clearance_m {
        if ck.within("vehicle.min_clearance_m", c, 0.0, 5_000.0) {
            out.min_clearance_m = c;
        }
    }
    if let Some(c) = v.ceiling_m {
        if ck.within("vehicle.ceiling_m", c, MIN_ALTITUDE_M, MAX_ALTITUDE_M) {
            out.ceiling_m = c;
        }
    }
    if let Some(z) = file.start.altitude_m {
        if ck.within("start.altitude_m", z, MIN_ALTITUDE_M, MAX_ALTITUDE_M) && z > out.ceiling_m {
            ck.fail("start.altitude_m", format!("{} m is above vehicle.ceiling_m ({} m)", num(z), num(out.ceiling_m)));
        }
    }
    out
}

/// Checks a threat's floor and ceiling: `(floor, ceiling)`, `−∞` and `+∞` where absent.
pub(super) fn check_extent(ck: &mut Check, path: &str, floor: Option<f64>, ceiling: Option<f64>) -> (f64, f64) {
    let mut f = f64::NEG_INFINITY;
    let mut c = f64::INFINITY;
    if let Some(v) = floor {
        if ck.within(&format!("{path}.floor_m"), v, MIN_ALTITUDE_M, MAX_ALTITUDE_M) {
            f = v;
        }
    }
    if let Some(v) = ceiling {
        if ck.within(&format!("{path}.ceiling_m"), v, MIN_ALTITUDE_M, MAX_ALTITUDE_M) {
            c = v;
        }
    }
    if f >= c {
        ck.fail(format!("{path}.floor_m"), format!("must be below ceiling_m, got {} ≥ {}", num(f), num(c)));
    }
    (f, c)
}

/// Checks a radar (its site's ground comes with the terrain, in [`attach`]).
#[expect(clippy::too_many_arguments, reason = "the radar's keys as the file gives them")]
pub(super) fn check_radar(
    ck: &mut Check,
    path: &str,
    center_km: [f64; 2],
    antenna_agl_m: f64,
    range_km: f64,
    min_elevation_deg: Option<f64>,
    floor_m: Option<f64>,
    ceiling_m: Option<f64>,
    name: Option<String>,
) -> Option<ThreatSpec> {
    let before = ck.problems.len();
    let center_ok = ck.point(&format!("{path}.center_km"), center_km);
    ck.within(&format!("{path}.antenna_agl_m"), antenna_agl_m, 0.0, 1_000.0);
    ck.within(&format!("{path}.range_km"), range_km, 0.001, 1_000.0);
    // without a limit the radar looks down as far as its line of sight goes: the horizon and
    // the terrain decide (a limit of 0° would hide everything below the antenna's horizontal
    // plane, which lies above the radar horizon everywhere)
    let elevation = min_elevation_deg.unwrap_or(NO_ELEVATION_LIMIT_DEG);
    if let Some(e) = min_elevation_deg {
        ck.within(&format!("{path}.min_elevation_deg"), e, -10.0, 80.0);
    }
    let (floor, ceiling) = check_extent(ck, path, floor_m, ceiling_m);
    if ck.problems.len() > before || !center_ok {
        return None;
    }
    match Radar::new(
        Vec2::new(km_to_m(center_km[0]), km_to_m(center_km[1])),
        antenna_agl_m,
        0.0,
        km_to_m(range_km),
        elevation.to_radians(),
        floor,
        ceiling,
    ) {
        Ok(radar) => Some(ThreatSpec::Radar { name, radar }),
        Err(why) => {
            ck.fail(path, why);
            None
        }
    }
}

/// The bytes of a preset's DEM, by the file name its scenario gives.
fn embedded(name: &str) -> Option<&'static [u8]> {
    super::embedded::TERRAIN_FILES.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// Reads the DEM (if the scenario names one), sets the start's altitude, places the radars
/// on the ground and builds the airspace where altitude is planned.
///
/// # Errors
/// Every problem found, by field: a DEM that cannot be read or placed, a start below the
/// ground plus the clearance, a radar or the mission's reach over unknown ground.
pub(crate) fn attach(s: &mut Scenario) -> Result<(), ScenarioError> {
    let mut ck = Check::default();
    s.terrain = None;
    s.airspace = None;
    if let Some(t) = s.file().terrain.clone() {
        if s.frame.is_default() {
            ck.fail(
                "terrain.file",
                "a DEM is placed by its coordinates: the scenario needs an `origin` (or positions in latitude and longitude)",
            );
        } else {
            let dem = match &s.terrain_source {
                TerrainSource::Dir(dir) => Dem::read(&dir.join(&t.file)),
                TerrainSource::Embedded => match embedded(&t.file) {
                    Some(bytes) => Dem::from_bytes(&t.file, bytes),
                    None => Err(crate::terrain::TerrainError::Format(format!("no preset DEM is called `{}`", t.file))),
                },
            };
            match dem {
                Ok(dem) => s.terrain = Some(Terrain::new(dem, s.frame, t.file.clone())),
                Err(e) => ck.fail("terrain.file", format!("cannot read `{}`: {e}", t.file)),
            }
        }
    }
    if !ck.problems.is_empty() {
        return Err(ScenarioError::Invalid(ck.problems));
    }
    // the start's altitude, above the ground and its clearance
    let clearance = s.vertical.min_clearance_m;
    let ground = match &s.terrain {
        Some(t) => match t.height_m(s.start.position_m) {
            Some(g) => g,
            None => {
                ck.fail("start.position_km", "the DEM has no terrain under the start");
                return Err(ScenarioError::Invalid(ck.problems));
            }
        },
        None => 0.0,
    };
    let altitude = s.file().start.altitude_m.unwrap_or_else(|| {
        // at the clearance at least, and the margin above it as far as the ceiling allows
        let least = highest_ground_near_start_m(s, ground) + clearance;
        if s.terrain.is_some() { (least + START_MARGIN_M).min(s.vertical.ceiling_m).max(least) } else { least }
    });
    if altitude < ground + clearance - 1e-6 {
        let what = if s.terrain.is_some() { "the ground" } else { "sea level (no terrain)" };
        ck.fail(
            "start.altitude_m",
            format!(
                "{} m is below {what} ({} m) plus vehicle.min_clearance_m ({} m)",
                num(altitude),
                num(ground.round()),
                num(clearance)
            ),
        );
    }
    if altitude > s.vertical.ceiling_m {
        ck.fail(
            "start.altitude_m",
            format!("{} m is above vehicle.ceiling_m ({} m)", num(altitude.round()), num(s.vertical.ceiling_m)),
        );
    }
    s.start.altitude_m = altitude;
    s.start.climb_mps = 0.0;
    // radars stand on the ground
    if let Some(t) = s.terrain.clone() {
        for (i, threat) in s.threats.iter_mut().enumerate() {
            if let ThreatSpec::Radar { radar, .. } = threat {
                match t.height_m(radar.center_m()) {
                    Some(g) => *radar = radar.with_site_ground_m(g),
                    None => ck.fail(format!("threats[{i}].center_km"), "the DEM has no terrain under the radar"),
                }
            }
        }
    }
    if !ck.problems.is_empty() {
        return Err(ScenarioError::Invalid(ck.problems));
    }
    build_airspace(s)
}

/// Builds the airspace where altitude is planned (nothing otherwise).
pub(crate) fn build_airspace(s: &mut Scenario) -> Result<(), ScenarioError> {
    let vertical = s.terrain.is_some()
        || s.threats.iter().any(|t| match t {
            ThreatSpec::Static { floor_m, ceiling_m, .. } => floor_m.is_finite() || ceiling_m.is_finite(),
            ThreatSpec::Radar { .. } => true,
            ThreatSpec::Moving { .. } => false,
        });
    if !vertical {
        s.airspace = None;
        return Ok(());
    }
    let volumes = volumes_of(s);
    let core = s.area.including(s.start.position_m).union(Aabb::around(s.goal.center_m, s.goal.radius_m));
    let region = s.search_region(s.start.position_m);
    match Airspace::new(volumes, s.terrain.clone(), &core, &region, s.vertical.min_clearance_m, s.vertical.ceiling_m) {
        Ok(a) => {
            s.airspace = Some(Arc::new(a));
            Ok(())
        }
        Err(e) => {
            let mut ck = Check::default();
            ck.fail("terrain.file", e.to_string());
            Err(ScenarioError::Invalid(ck.problems))
        }
    }
}

/// The airspace of `s` after its threats changed, over the same terrain as `base` (its
/// envelope shared).
pub(crate) fn rebuild_airspace(s: &mut Scenario, base: &Airspace) {
    let region = s.search_region(s.start.position_m);
    s.airspace = Some(Arc::new(base.with_volumes(volumes_of(s), &region)));
}

/// The threat volumes of `s` with their ids: prisms, and radars through their masks.
fn volumes_of(s: &Scenario) -> Vec<(usize, Volume)> {
    s.threats
        .iter()
        .enumerate()
        .filter_map(|(i, t)| match t {
            ThreatSpec::Static { shape, floor_m, ceiling_m, .. } => {
                Some((i, Volume::Prism { shape: shape.clone(), floor_m: *floor_m, ceiling_m: *ceiling_m }))
            }
            ThreatSpec::Radar { radar, .. } => {
                let mask = match &s.terrain {
                    Some(t) => RadarMask::over_terrain(*radar, t, RADAR_MASK_STEP_M),
                    None => RadarMask::sea_level(*radar),
                };
                Some((i, Volume::Radar(std::sync::Arc::new(mask))))
            }
            ThreatSpec::Moving { .. } => None,
        })
        .collect()
}

/// The highest ground within [`START_GROUND_REACH_M`] of the start (read every
/// [`START_GROUND_STEP_M`], where the DEM has ground), and at least `ground_m`, the ground under
/// the start.
fn highest_ground_near_start_m(s: &Scenario, ground_m: f64) -> f64 {
    let Some(t) = &s.terrain else { return ground_m };
    let n = (START_GROUND_REACH_M / START_GROUND_STEP_M).round() as i32;
    let mut top = ground_m;
    for i in -n..=n {
        for j in -n..=n {
            let d = Vec2::new(f64::from(i), f64::from(j)) * START_GROUND_STEP_M;
            if d.length() <= START_GROUND_REACH_M {
                if let Some(g) = t.height_m(s.start.position_m + d) {
                    top = top.max(g);
                }
            }
        }
    }
    top
}
