//! Exports of a planned mission for the tools people fly with: GeoJSON (RFC 7946), KML 2.2
//! (Google Earth), a QGroundControl `.plan` mission, and CSV.
//!
//! Every format is written in WGS84 from the scenario's plane ([`crate::geo::LocalFrame`]);
//! a km-frame scenario without an origin is placed at [`crate::geo::DEFAULT_ORIGIN`]. Threats
//! are written where the format has a place for them. Circles and sectors become polygons
//! where the format has no such shape (GeoJSON, KML; sectors in `.plan`). Every exported
//! outline contains its threat as the receiving tool draws it, with long edges densified and
//! arcs circumscribed, and stays within [`EXPORT_TOLERANCE_M`] of the planner's boundary
//! (see `outline.rs` for how). The `.plan` mission's waypoints are
//! chosen so that its straight legs keep to the flown path and clear of what it clears, and
//! the mission ends as [`MissionEnd`] says ([`mission_plan`]; `waypoints.rs`).
//!
//! # Altitude
//! Where altitude is planned ([`Scenario::plans_altitude`]) every export carries the planned
//! altitudes, in metres above mean sea level (AMSL) as the planner and the DEM have them: the
//! `.plan` in MAV_FRAME_GLOBAL (or, with [`AltitudeFrame::Terrain`], above the terrain at
//! each waypoint, MAV_FRAME_GLOBAL_TERRAIN_ALT), KML `absolute`, GeoJSON `[lon, lat, alt]`
//! and CSV `altitude_m` beside `ground_m`. Without terrain the ground under the path is
//! unknown: the planner assumed it at sea level, and the notes say so.
//!
//! A scenario planned in the plane flies at [`ExportOptions::altitude_m`] above home (the
//! start), whose altitude above mean sea level is [`ExportOptions::home_altitude_m`]. The
//! `.plan` writes it relative to home (MAV_FRAME_GLOBAL_RELATIVE_ALT); KML has no
//! relative-to-home mode, so it writes the same altitude as `absolute` (home altitude plus
//! altitude above home, above mean sea level). Both files therefore put the path at the same
//! height. The formats are documented in `docs/formats.md`.

mod csv_out;
mod edges;
mod geojson_out;
mod kml;
mod outline;
mod qgc;
mod vertical;
mod waypoints;

pub use outline::{ARC_OVERSHOOT_MAX_M, ARC_STEP_DEG, EDGE_RENDER_TOLERANCE_M, EXPORT_TOLERANCE_M, OUTLINE_OFFSET_M};
pub use vertical::{GROUND_TOLERANCE_M, LEG_GROUND_STEP_M, LOITER_GROUND_MARGIN_M, PlanFrame, SIGHT_STEP_M};
pub use waypoints::{
    CHECK_STEP_M, EndItems, LANDING_GLIDE_DEG, LEG_TOLERANCE_M, LOITER_RADIUS_TURN_RATIO, LegCheck, LegsReport,
    MissionPlan, RadarSeen, Waypoint,
};

use crate::geo::{GeoPoint, LocalFrame};
use crate::geometry::Vec2;
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use crate::threat::Shape;
use outline::{Outline, Side, ccw, circle_ring, sector_ring};
use std::path::Path;

/// An export format, chosen by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// `.geojson`: RFC 7946 FeatureCollection.
    GeoJson,
    /// `.kml`: KML 2.2.
    Kml,
    /// `.plan`: QGroundControl mission with geofence.
    QgcPlan,
    /// `.csv`: the samples with both frames.
    Csv,
}

impl ExportFormat {
    /// The format of `path` by its extension (case-insensitive), if it is one.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("geojson") => Some(Self::GeoJson),
            Some("kml") => Some(Self::Kml),
            Some("plan") => Some(Self::QgcPlan),
            Some("csv") => Some(Self::Csv),
            _ => None,
        }
    }

    /// Short name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::GeoJson => "GeoJSON",
            Self::Kml => "KML",
            Self::QgcPlan => "QGroundControl plan",
            Self::Csv => "CSV",
        }
    }
}

/// Autopilot a `.plan` export is written for (QGroundControl's `firmwareType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Firmware {
    /// PX4 (MAV_AUTOPILOT_PX4, 12).
    #[default]
    Px4,
    /// ArduPilot, ArduPlane for a fixed wing (MAV_AUTOPILOT_ARDUPILOTMEGA, 3).
    Ardupilot,
}

impl Firmware {
    /// The MAV_AUTOPILOT code QGroundControl stores as `firmwareType`.
    #[must_use]
    pub fn mav_autopilot(self) -> u32 {
        match self {
            Firmware::Px4 => 12,
            Firmware::Ardupilot => 3,
        }
    }
}

/// How a `.plan` mission ends after its last waypoint (at the arrival point).
///
/// A mission that simply ends leaves the autopilot to its own devices: ArduPlane and PX4
/// then return to launch in a straight line, which may cross every threat the mission went
/// round. Each ending is an explicit item instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MissionEnd {
    /// Loiter without end (MAV_CMD_NAV_LOITER_UNLIM, 17, which PX4 and ArduPlane both fly
    /// for a fixed wing) round the arrival point, or over the arrival circle's centre when a
    /// circle round the arrival point would reach into a threat; radius
    /// [`LOITER_RADIUS_TURN_RATIO`] times the tightest turn at cruise speed.
    #[default]
    Loiter,
    /// Land at the arrival point: MAV_CMD_DO_LAND_START (189), then MAV_CMD_NAV_LAND (21)
    /// on the ground: the DEM's where the scenario has terrain, else home's elevation (a
    /// scenario planned in the plane) or sea level. The crew must check the ground and the
    /// approach (the last leg).
    Land,
    /// Fly back along the flown path (the same waypoints in reverse, so the same checked
    /// legs), then loiter over the start. The flown path backwards clears what it cleared
    /// forwards; the turn at the arrival point and the loiter are checked for room.
    Return,
}

impl MissionEnd {
    /// Name as on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            MissionEnd::Loiter => "loiter",
            MissionEnd::Land => "land",
            MissionEnd::Return => "return",
        }
    }
}

/// The altitude reference of a `.plan` export's waypoints where altitude is planned.
///
/// A scenario planned in the plane is always written relative to home
/// (MAV_FRAME_GLOBAL_RELATIVE_ALT, at [`ExportOptions::altitude_m`]); this chooses between the
/// two references that carry a planned altitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AltitudeFrame {
    /// Metres above mean sea level, MAV_FRAME_GLOBAL (0): the altitudes as planned, whatever
    /// terrain data the autopilot has. Each leg is then flown with its altitude linear
    /// between its two waypoints.
    #[default]
    Amsl,
    /// Metres above the terrain at each waypoint, MAV_FRAME_GLOBAL_TERRAIN_ALT (10): the
    /// planned altitude less the DEM's ground there. The autopilot holds its height above
    /// its own terrain data, linear between the two waypoints' heights, so its data must
    /// agree with the scenario's DEM. Needs terrain in the scenario.
    Terrain,
}

impl AltitudeFrame {
    /// Name as on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            AltitudeFrame::Amsl => "amsl",
            AltitudeFrame::Terrain => "terrain",
        }
    }
}

/// Settings of the exported mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportOptions {
    /// Longest distance flown between two waypoints (`.plan`), km; legs are shorter where
    /// they must be to keep to the flown path (see [`mission_plan`]).
    pub waypoint_spacing_km: f64,
    /// Flight altitude above the home position (the start) of a scenario planned in the
    /// plane, m: relative to home in `.plan`, and added to `home_altitude_m` as an absolute
    /// altitude in KML and the CSV. Where altitude is planned the exports carry the planned
    /// altitudes instead.
    pub altitude_m: f64,
    /// Altitude of the home position (the start) above mean sea level (`.plan`, KML), m,
    /// without terrain (with terrain, home is on the DEM's ground).
    pub home_altitude_m: f64,
    /// Autopilot of a `.plan` export.
    pub firmware: Firmware,
    /// How a `.plan` mission ends.
    pub mission_end: MissionEnd,
    /// The altitude reference of a `.plan` export where altitude is planned (a scenario
    /// planned in the plane is written relative to home whatever this says).
    pub altitude_frame: AltitudeFrame,
}

impl ExportOptions {
    /// Checks every setting's range (the error names the command-line option).
    ///
    /// # Errors
    /// [`ExportError::Option`] for a setting out of range.
    pub fn check(&self) -> Result<(), ExportError> {
        let ranges = [
            ("waypoint-spacing-km", self.waypoint_spacing_km, 0.01, 1000.0),
            ("altitude-m", self.altitude_m, -500.0, 20_000.0),
            ("home-altitude-m", self.home_altitude_m, -500.0, 9_000.0),
        ];
        for (name, v, lo, hi) in ranges {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(ExportError::Option(format!("--{name}: must be in [{lo}, {hi}], got {v}")));
            }
        }
        Ok(())
    }

    /// Checks the settings against the scenario a `.plan` is exported for: the terrain frame
    /// needs terrain.
    ///
    /// # Errors
    /// [`ExportError::Option`] for `--altitude-frame terrain` without terrain.
    pub fn check_plan_for(&self, scenario: &Scenario) -> Result<(), ExportError> {
        if self.altitude_frame == AltitudeFrame::Terrain && scenario.terrain.is_none() {
            return Err(ExportError::Option(format!(
                "--altitude-frame terrain: scenario `{}` has no terrain, so the height of its waypoints above the \
                 ground is unknown; give it a DEM (`terrain.file`) or use --altitude-frame amsl",
                scenario.name
            )));
        }
        Ok(())
    }
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            waypoint_spacing_km: 1.0,
            altitude_m: 100.0,
            home_altitude_m: 0.0,
            firmware: Firmware::Px4,
            mission_end: MissionEnd::Loiter,
            altitude_frame: AltitudeFrame::Amsl,
        }
    }
}

/// Why an export could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// An option is out of range.
    #[error("{0}")]
    Option(String),
    /// The result has no samples to export.
    #[error("the result has no samples")]
    NoSamples,
    /// Encoding failed (an I/O error on the in-memory buffer, or JSON/CSV encoding).
    #[error("cannot encode the {format}: {message}")]
    Encode {
        /// Format name.
        format: &'static str,
        /// What went wrong.
        message: String,
    },
}

/// An encoded export and remarks on it for the user.
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// The file's content.
    pub text: String,
    /// What the user should know (waypoint count and deviation, what was left out).
    pub notes: Vec<String>,
    /// What the crew must know before flying it: a rule the mission could not keep, a
    /// straight return to launch that would cross a threat, a loiter without room.
    pub warnings: Vec<String>,
}

/// Encodes `result` (planned for `scenario`) in `format`.
///
/// # Errors
/// [`ExportError`] when an option is out of range or the result has no samples.
pub fn export(
    scenario: &Scenario,
    result: &PlanResult,
    format: ExportFormat,
    options: &ExportOptions,
) -> Result<Export, ExportError> {
    options.check()?;
    if result.samples.is_empty() {
        return Err(ExportError::NoSamples);
    }
    if format == ExportFormat::QgcPlan {
        options.check_plan_for(scenario)?;
    }
    let mission = Mission::new(scenario, result, options);
    match format {
        ExportFormat::GeoJson => geojson_out::write(&mission),
        ExportFormat::Kml => kml::write(&mission),
        ExportFormat::QgcPlan => qgc::write(&mission, options),
        ExportFormat::Csv => csv_out::write(&mission),
    }
}

/// The `.plan` mission of `result` without encoding it: the waypoints, how the mission
/// ends, the check of every leg as drawn, and the notes and warnings the export carries.
///
/// # Errors
/// [`ExportError`] when an option is out of range or the result has no samples.
pub fn mission_plan(
    scenario: &Scenario,
    result: &PlanResult,
    options: &ExportOptions,
) -> Result<MissionPlan, ExportError> {
    options.check()?;
    if result.samples.is_empty() {
        return Err(ExportError::NoSamples);
    }
    options.check_plan_for(scenario)?;
    let mission = Mission::new(scenario, result, options);
    Ok(waypoints::plan(&mission, options))
}

/// One sample of the flown path in both frames.
#[derive(Debug, Clone, Copy)]
struct PathPoint {
    t_s: f64,
    local_km: [f64; 2],
    geo: GeoPoint,
    speed_kmh: f64,
    heading_deg: f64,
    /// Altitude as exported, m above mean sea level (see [`Heights`]).
    altitude_m: f64,
    /// The ground under it, m above mean sea level, where the scenario has terrain.
    ground_m: Option<f64>,
}

/// Where the exported altitudes come from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Heights {
    /// A scenario planned in the plane: level at `above_home_m` over home, whose altitude
    /// above mean sea level is `home_m`.
    Level {
        /// Altitude above home, m.
        above_home_m: f64,
        /// Home above mean sea level, m.
        home_m: f64,
    },
    /// The planned altitudes, above mean sea level; `terrain`: whether the ground under the
    /// path is known (otherwise the planner took it at sea level).
    Planned {
        /// Whether the scenario has a DEM.
        terrain: bool,
    },
}

/// The outline of one threat, ready to write.
#[derive(Debug, Clone)]
struct ThreatOut {
    id: usize,
    name: Option<String>,
    kind: &'static str,
    /// Centre and radius for circles (written natively where the format allows).
    circle: Option<(GeoPoint, f64)>,
    /// Sector parameters: axis and span, degrees (plane convention).
    sector: Option<(f64, f64)>,
    /// Radius for circles and sectors, m.
    radius_m: Option<f64>,
    /// The exported outline (containing the threat as drawn).
    outline: Outline,
    /// A static circle's `.plan` fence circle.
    fence_circle: Option<FenceCircle>,
    moving: bool,
    /// The altitudes it covers, `(floor, ceiling)`, m above mean sea level (`±∞` for the
    /// whole column; a radar's is its band).
    band_m: (f64, f64),
}

impl ThreatOut {
    /// Whether it covers less than the whole column (a floor or a ceiling).
    fn banded(&self) -> bool {
        self.band_m.0 > f64::NEG_INFINITY || self.band_m.1 < f64::INFINITY
    }

    /// Its floor and ceiling in words, for descriptions (`None` for the whole column).
    fn band_text(&self) -> Option<String> {
        let (f, c) = self.band_m;
        match (f > f64::NEG_INFINITY, c < f64::INFINITY) {
            (false, false) => None,
            (true, false) => Some(format!("from {f:.0} m above mean sea level up")),
            (false, true) => Some(format!("up to {c:.0} m above mean sea level")),
            (true, true) => Some(format!("from {f:.0} m to {c:.0} m above mean sea level")),
        }
    }
}

/// A `.plan` fence circle: a geodesic circle round the centre as written, containing the
/// planner's circle.
#[derive(Debug, Clone, Copy)]
struct FenceCircle {
    /// Centre in the plane, m.
    center_m: Vec2,
    /// Geodesic radius as written, m.
    radius_m: f64,
    /// Largest plane distance of its boundary from the centre, m.
    plane_radius_max_m: f64,
}

impl FenceCircle {
    fn new(frame: &LocalFrame, center_m: Vec2, threat_radius_m: f64) -> Self {
        let radius_m = outline::fence_circle_radius_m(frame, center_m, threat_radius_m);
        let (_, plane_radius_max_m) = outline::geodesic_circle_in_plane_m(frame, center_m, radius_m);
        Self { center_m, radius_m, plane_radius_max_m }
    }
}

/// What every format draws from.
struct Mission<'a> {
    scenario: &'a Scenario,
    result: &'a PlanResult,
    frame: LocalFrame,
    path: Vec<PathPoint>,
    threats: Vec<ThreatOut>,
    /// The fence's exported outline (inside the fence as drawn).
    fence: Option<Outline>,
    goal_ring: Vec<GeoPoint>,
    heights: Heights,
    /// The options the mission is exported with.
    options: ExportOptions,
}

impl<'a> Mission<'a> {
    fn new(scenario: &'a Scenario, result: &'a PlanResult, options: &ExportOptions) -> Self {
        let frame = *scenario.frame();
        let heights = if scenario.plans_altitude() {
            Heights::Planned { terrain: scenario.terrain.is_some() }
        } else {
            Heights::Level { above_home_m: options.altitude_m, home_m: options.home_altitude_m }
        };
        let path = result
            .samples
            .iter()
            .map(|s| {
                let at_m = Vec2::new(s.x_km * 1000.0, s.y_km * 1000.0);
                let ground_m = s.ground_m.or_else(|| scenario.terrain.as_ref().and_then(|t| t.height_m(at_m)));
                let altitude_m = match heights {
                    Heights::Level { above_home_m, home_m } => home_m + above_home_m,
                    // a result from a tool without altitudes: level at the start's
                    Heights::Planned { .. } => s.altitude_m.unwrap_or(scenario.start_altitude_m()),
                };
                PathPoint {
                    t_s: s.t_s,
                    local_km: [s.x_km, s.y_km],
                    geo: frame.km_to_geo([s.x_km, s.y_km]),
                    speed_kmh: s.speed_kmh,
                    heading_deg: s.heading_deg,
                    altitude_m,
                    ground_m,
                }
            })
            .collect();
        let threats = scenario
            .threats
            .iter()
            .enumerate()
            .map(|(id, t)| {
                let name = t.name().map(str::to_string);
                let band_m = match t {
                    ThreatSpec::Static { floor_m, ceiling_m, .. } => (*floor_m, *ceiling_m),
                    ThreatSpec::Radar { radar, .. } => radar.band_m(),
                    ThreatSpec::Moving { .. } => (f64::NEG_INFINITY, f64::INFINITY),
                };
                let out = |kind, circle, sector, radius_m, ring: Vec<Vec2>, fence_circle, moving| ThreatOut {
                    id,
                    name: name.clone(),
                    kind,
                    circle,
                    sector,
                    radius_m,
                    outline: outline::outline(&frame, ring, Side::Outside),
                    fence_circle,
                    moving,
                    band_m,
                };
                match t {
                    ThreatSpec::Static { shape: Shape::Circle(c), .. } => out(
                        "circle",
                        Some((frame.to_geo(c.center_m()), c.radius_m())),
                        None,
                        Some(c.radius_m()),
                        circle_ring(c.center_m(), c.radius_m()),
                        Some(FenceCircle::new(&frame, c.center_m(), c.radius_m())),
                        false,
                    ),
                    ThreatSpec::Static { shape: Shape::Sector(s), .. } => out(
                        "sector",
                        None,
                        Some((s.axis_rad().to_degrees(), s.span_rad().to_degrees())),
                        Some(s.radius_m()),
                        sector_ring(s.center_m(), s.radius_m(), s.axis_rad(), s.span_rad()),
                        None,
                        false,
                    ),
                    ThreatSpec::Static { shape: Shape::Polygon(p), .. } => {
                        out("polygon", None, None, None, ccw(p.vertices_m().to_vec()), None, false)
                    }
                    // a radar as the disc of its range, where it may see the UAV; no geofence
                    ThreatSpec::Radar { radar, .. } => out(
                        "radar",
                        Some((frame.to_geo(radar.center_m()), radar.range_m())),
                        None,
                        Some(radar.range_m()),
                        circle_ring(radar.center_m(), radar.range_m()),
                        None,
                        false,
                    ),
                    ThreatSpec::Moving { threat, .. } => out(
                        "moving_circle",
                        Some((frame.to_geo(threat.center_m), threat.radius_m)),
                        None,
                        Some(threat.radius_m),
                        circle_ring(threat.center_m, threat.radius_m),
                        None,
                        true,
                    ),
                }
            })
            .collect();
        let fence = scenario.fence.as_ref().map(|f| outline::outline(&frame, f.vertices_m().to_vec(), Side::Inside));
        let goal_ring =
            outline::outline(&frame, circle_ring(scenario.goal.center_m, scenario.goal.radius_m), Side::Outside).geo;
        Self { scenario, result, frame, path, threats, fence, goal_ring, heights, options: *options }
    }

    /// Whether the exported altitudes are the planned ones.
    fn planned(&self) -> bool {
        matches!(self.heights, Heights::Planned { .. })
    }

    fn start(&self) -> GeoPoint {
        self.frame.to_geo(self.scenario.start.position_m)
    }

    fn goal(&self) -> GeoPoint {
        self.frame.to_geo(self.scenario.goal.center_m)
    }

    /// Remarks every format shares.
    fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if self.frame.is_default() {
            notes.push(format!(
                "the scenario has no origin: (0, 0) km is placed at the default {} (set one with --origin LAT,LON)",
                self.frame.origin()
            ));
        }
        match self.heights {
            Heights::Level { above_home_m, home_m } => notes.push(format!(
                "the scenario is planned in the plane and has no terrain: the path flies level at {above_home_m} m \
                 above home ({} m above mean sea level, --home-altitude-m {home_m}); the ground under it is unknown: \
                 check that it clears the terrain",
                home_m + above_home_m
            )),
            Heights::Planned { terrain: false } => notes.push(
                "the scenario has no terrain: the altitudes are the planned ones above mean sea level, over a ground \
                 the planner took at sea level; the ground under the path is unknown: check that it clears the terrain"
                    .to_string(),
            ),
            Heights::Planned { terrain: true } => {
                let d = ExportOptions::default();
                if self.options.altitude_m != d.altitude_m || self.options.home_altitude_m != d.home_altitude_m {
                    notes.push(
                        "--altitude-m and --home-altitude-m are not used: the altitudes are the planned ones, above \
                         mean sea level, and home is on the DEM's ground"
                            .to_string(),
                    );
                }
            }
        }
        notes
    }

    /// Warnings every format with outlines shares: outlines that could not be offset.
    fn outline_warnings(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .threats
            .iter()
            .filter(|t| !t.outline.offset)
            .map(|t| {
                format!(
                    "threat {} is too narrow somewhere to draw its outline {OUTLINE_OFFSET_M} m outside it: it is \
                     exported as it is, and a tool drawing it may cut up to {:.1} m into it",
                    t.id, t.outline.render_m
                )
            })
            .collect();
        if self.fence.as_ref().is_some_and(|f| !f.offset) {
            out.push(format!(
                "the fence could not be drawn {OUTLINE_OFFSET_M} m inside itself: it is exported as it is"
            ));
        }
        out
    }
}

fn encode(format: &'static str) -> impl Fn(&dyn std::fmt::Display) -> ExportError {
    move |e| ExportError::Encode { format, message: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mission_end_names_are_the_command_line_values() {
        let names: Vec<&str> =
            [MissionEnd::Loiter, MissionEnd::Land, MissionEnd::Return].map(MissionEnd::name).to_vec();
        assert_eq!(names, ["loiter", "land", "return"]);
        assert_eq!(MissionEnd::default(), MissionEnd::Loiter);
    }
}
