//! Exports of a planned mission for the tools people fly with: GeoJSON (RFC 7946), KML 2.2
//! (Google Earth), a QGroundControl `.plan` mission, and CSV.
//!
//! Every format is written in WGS84 from the scenario's plane ([`crate::geo::LocalFrame`]);
//! a km-frame scenario without an origin is placed at [`crate::geo::DEFAULT_ORIGIN`]. Threats
//! are written where the format has a place for them. Circles and sectors become polygons
//! where the format has no such shape (GeoJSON, KML; sectors in `.plan`): each arc is
//! replaced by a **circumscribing** polygon with a vertex every [`ARC_STEP_DEG`] at most, so
//! the exported area contains the whole threat and exceeds its radius by at most
//! `1/cos(2.5°) − 1` ≈ 0.1 %. The formats are documented in `docs/formats.md`.

mod csv_out;
mod geojson_out;
mod kml;
mod qgc;

use crate::geo::{GeoPoint, LocalFrame};
use crate::geometry::Vec2;
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use crate::threat::Shape;
use std::path::Path;

/// Largest angle between two vertices of an exported arc, degrees.
pub const ARC_STEP_DEG: f64 = 5.0;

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

/// Settings of the exported mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportOptions {
    /// Distance between waypoints along the flown path (`.plan`), km.
    pub waypoint_spacing_km: f64,
    /// Flight altitude above the home position (`.plan`, KML), m.
    pub altitude_m: f64,
    /// Altitude of the home position (the start) above mean sea level (`.plan`), m.
    pub home_altitude_m: f64,
    /// Autopilot of a `.plan` export.
    pub firmware: Firmware,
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
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self { waypoint_spacing_km: 1.0, altitude_m: 100.0, home_altitude_m: 0.0, firmware: Firmware::Px4 }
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
    let mission = Mission::new(scenario, result);
    match format {
        ExportFormat::GeoJson => geojson_out::write(&mission),
        ExportFormat::Kml => kml::write(&mission, options),
        ExportFormat::QgcPlan => qgc::write(&mission, options),
        ExportFormat::Csv => csv_out::write(&mission),
    }
}

/// One sample of the flown path in both frames.
#[derive(Debug, Clone, Copy)]
struct PathPoint {
    t_s: f64,
    local_km: [f64; 2],
    geo: GeoPoint,
    speed_kmh: f64,
    heading_deg: f64,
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
    /// Counter-clockwise ring, not closed.
    ring: Vec<GeoPoint>,
    moving: bool,
}

/// What every format draws from.
struct Mission<'a> {
    scenario: &'a Scenario,
    result: &'a PlanResult,
    frame: LocalFrame,
    path: Vec<PathPoint>,
    threats: Vec<ThreatOut>,
    /// Fence ring, counter-clockwise, not closed.
    fence: Option<Vec<GeoPoint>>,
    goal_ring: Vec<GeoPoint>,
}

impl<'a> Mission<'a> {
    fn new(scenario: &'a Scenario, result: &'a PlanResult) -> Self {
        let frame = *scenario.frame();
        let path = result
            .samples
            .iter()
            .map(|s| PathPoint {
                t_s: s.t_s,
                local_km: [s.x_km, s.y_km],
                geo: frame.km_to_geo([s.x_km, s.y_km]),
                speed_kmh: s.speed_kmh,
                heading_deg: s.heading_deg,
            })
            .collect();
        let geo_ring = |ring: Vec<Vec2>| ring.into_iter().map(|p| frame.to_geo(p)).collect::<Vec<_>>();
        let threats = scenario
            .threats
            .iter()
            .enumerate()
            .map(|(id, t)| {
                let name = t.name().map(str::to_string);
                match t {
                    ThreatSpec::Static { shape: Shape::Circle(c), .. } => ThreatOut {
                        id,
                        name,
                        kind: "circle",
                        circle: Some((frame.to_geo(c.center_m()), c.radius_m())),
                        sector: None,
                        radius_m: Some(c.radius_m()),
                        ring: geo_ring(circle_ring(c.center_m(), c.radius_m())),
                        moving: false,
                    },
                    ThreatSpec::Static { shape: Shape::Sector(s), .. } => ThreatOut {
                        id,
                        name,
                        kind: "sector",
                        circle: None,
                        sector: Some((s.axis_rad().to_degrees(), s.span_rad().to_degrees())),
                        radius_m: Some(s.radius_m()),
                        ring: geo_ring(sector_ring(s.center_m(), s.radius_m(), s.axis_rad(), s.span_rad())),
                        moving: false,
                    },
                    ThreatSpec::Static { shape: Shape::Polygon(p), .. } => ThreatOut {
                        id,
                        name,
                        kind: "polygon",
                        circle: None,
                        sector: None,
                        radius_m: None,
                        ring: geo_ring(ccw(p.vertices_m().to_vec())),
                        moving: false,
                    },
                    ThreatSpec::Moving { threat, .. } => ThreatOut {
                        id,
                        name,
                        kind: "moving_circle",
                        circle: Some((frame.to_geo(threat.center_m), threat.radius_m)),
                        sector: None,
                        radius_m: Some(threat.radius_m),
                        ring: geo_ring(circle_ring(threat.center_m, threat.radius_m)),
                        moving: true,
                    },
                }
            })
            .collect();
        let fence = scenario.fence.as_ref().map(|f| geo_ring(ccw(f.vertices_m().to_vec())));
        let goal_ring = geo_ring(circle_ring(scenario.goal.center_m, scenario.goal.radius_m));
        Self { scenario, result, frame, path, threats, fence, goal_ring }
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
        notes
    }
}

/// Points of an arc from `from_rad` over `span_rad` (counter-clockwise), on a radius that
/// makes the chords tangent to the arc of radius `radius_m`.
fn arc(center: Vec2, radius_m: f64, from_rad: f64, span_rad: f64) -> Vec<Vec2> {
    let n = (span_rad.to_degrees() / ARC_STEP_DEG).ceil().max(1.0) as usize;
    let step = span_rad / n as f64;
    let r = radius_m / (0.5 * step).cos();
    (0..=n).map(|k| from_rad + step * k as f64).map(|a| center + Vec2::new(a.cos(), a.sin()) * r).collect()
}

/// A circumscribing polygon of a circle, counter-clockwise, not closed.
fn circle_ring(center: Vec2, radius_m: f64) -> Vec<Vec2> {
    let mut ring = arc(center, radius_m, 0.0, std::f64::consts::TAU);
    ring.pop();
    ring
}

/// A circumscribing polygon of a sector (apex and arc), counter-clockwise, not closed.
fn sector_ring(apex: Vec2, radius_m: f64, axis_rad: f64, span_rad: f64) -> Vec<Vec2> {
    if span_rad >= std::f64::consts::TAU - 1e-9 {
        return circle_ring(apex, radius_m);
    }
    let mut ring = vec![apex];
    ring.extend(arc(apex, radius_m, axis_rad - 0.5 * span_rad, span_rad));
    ring
}

/// The ring in counter-clockwise order.
fn ccw(mut ring: Vec<Vec2>) -> Vec<Vec2> {
    let n = ring.len();
    let area: f64 = (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum();
    if area < 0.0 {
        ring.reverse();
    }
    ring
}

/// Indices of the samples used as waypoints: the first, then the first sample at least
/// `spacing_km` of path further on, …, and the last.
fn waypoint_indices(path: &[PathPoint], spacing_km: f64) -> Vec<usize> {
    let mut out = vec![0];
    let mut since = 0.0;
    for i in 1..path.len() {
        let (a, b) = (path[i - 1].local_km, path[i].local_km);
        since += (b[0] - a[0]).hypot(b[1] - a[1]);
        if since >= spacing_km - 1e-9 || i == path.len() - 1 {
            out.push(i);
            since = 0.0;
        }
    }
    out
}

/// Largest distance of a sample from the straight leg between the waypoints around it, m.
fn waypoint_deviation_m(path: &[PathPoint], idx: &[usize]) -> f64 {
    let mut worst: f64 = 0.0;
    for w in idx.windows(2) {
        let a = Vec2::from(path[w[0]].local_km);
        let b = Vec2::from(path[w[1]].local_km);
        for p in &path[w[0]..=w[1]] {
            let p = Vec2::from(p.local_km);
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            worst = worst.max(p.distance(a + ab * t) * 1000.0);
        }
    }
    worst
}

fn encode(format: &'static str) -> impl Fn(&dyn std::fmt::Display) -> ExportError {
    move |e| ExportError::Encode { format, message: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumscribed_circle_contains_the_circle() {
        let ring = circle_ring(Vec2::ZERO, 1000.0);
        // every edge's distance from the centre is at least the radius
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            let d = (b - a).perp_dot(-a).abs() / (b - a).length();
            assert!(d >= 1000.0 - 1e-6, "edge {i} at {d}");
            assert!(a.length() <= 1000.0 * 1.001, "vertex {i} too far");
        }
    }

    #[test]
    fn waypoints_keep_the_ends() {
        let path: Vec<PathPoint> = (0..11)
            .map(|k| PathPoint {
                t_s: f64::from(k),
                local_km: [f64::from(k) * 0.3, 0.0],
                geo: GeoPoint::new(0.0, 0.0),
                speed_kmh: 100.0,
                heading_deg: 0.0,
            })
            .collect();
        let idx = waypoint_indices(&path, 1.0);
        assert_eq!(idx.first(), Some(&0));
        assert_eq!(idx.last(), Some(&10));
        assert!(waypoint_deviation_m(&path, &idx) < 1e-9);
    }
}
