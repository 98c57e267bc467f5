//! Scenarios from GeoJSON files of restricted areas.
//!
//! Each feature becomes one threat (a MultiPolygon one per part): a Polygon or MultiPolygon
//! a polygon threat with its vertices in lat/lon, a Point with a `radius_m` property a circle,
//! and with `axis_deg` and `span_deg` too, a sector (angles in the scenario's convention:
//! degrees from east, counter-clockwise, in the plane at the origin). A feature's `name`
//! property, else its `id`, names the threat. Features written by the export as context
//! (`role` `path`, `start`, `goal` or `fence`) are skipped. Anything else (a line, a hole in
//! a polygon, a point without a radius, a bad number) is an error naming the feature.
//!
//! The scenario's origin is the start position; its area is the latitude-longitude box around
//! the start, the arrival circle and the threats, grown by a margin.

use super::error::ScenarioError;
use super::load::{Format, from_geographic};
use crate::geo::{GeoPoint, LocalFrame, OriginSource};
use geojson::{Feature, GeoJson, GeometryValue, Position};
use serde::Serialize;
use serde_json::Value;

/// Margin around the content in the imported area: this fraction of its larger side, at
/// least [`AREA_MARGIN_MIN_KM`].
pub const AREA_MARGIN_FRACTION: f64 = 0.1;
/// Smallest margin around the content in the imported area, km.
pub const AREA_MARGIN_MIN_KM: f64 = 5.0;

/// Mission and vehicle settings the GeoJSON file does not hold.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportSettings {
    /// Scenario name.
    pub name: String,
    /// One-line description.
    pub description: Option<String>,
    /// Start position (also the plane's origin).
    pub start: GeoPoint,
    /// Centre of the arrival circle.
    pub goal: GeoPoint,
    /// Radius of the arrival circle, km.
    pub goal_radius_km: f64,
    /// Start heading, degrees from east, counter-clockwise; `None`: towards the goal.
    pub heading_deg: Option<f64>,
    /// Start airspeed, km/h.
    pub speed_kmh: f64,
    /// Vehicle airspeed range, km/h.
    pub speed_range_kmh: [f64; 2],
}

/// Why a GeoJSON file could not be imported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// The text is not GeoJSON.
    #[error("not a GeoJSON document: {0}")]
    Parse(String),
    /// One feature cannot be a threat.
    #[error("feature {label}: {message}")]
    Feature {
        /// Index of the feature in the file, with its id or name when it has one.
        label: String,
        /// What is wrong.
        message: String,
    },
    /// The scenario made from the file is invalid (each problem names the feature).
    #[error("the imported scenario is invalid:\n{}", .0.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<String>),
    /// The document has no threats.
    #[error("the file holds no Polygon, MultiPolygon or Point feature to import")]
    Empty,
}

/// The area as a latitude-longitude box, so that it fits the content in any plane (the
/// scenario may be projected anew at another origin with `--origin`).
#[derive(Serialize)]
struct AreaOut {
    min: GeoPoint,
    max: GeoPoint,
}

#[derive(Serialize)]
struct StartOut {
    position: GeoPoint,
    heading_deg: f64,
    speed_kmh: f64,
}

#[derive(Serialize)]
struct GoalOut {
    center: GeoPoint,
    radius_km: f64,
}

#[derive(Serialize)]
struct VehicleOut {
    speed_kmh: [f64; 2],
    accel_mps2: [f64; 2],
    max_bank_deg: f64,
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum ThreatOut {
    Circle {
        #[serde(skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        center: GeoPoint,
        radius_km: f64,
    },
    Sector {
        #[serde(skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        center: GeoPoint,
        radius_km: f64,
        axis_deg: f64,
        span_deg: f64,
    },
    Polygon {
        #[serde(skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        vertices: Vec<GeoPoint>,
    },
}

#[derive(Serialize)]
struct ScenarioOut {
    name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    origin: GeoPoint,
    area: AreaOut,
    start: StartOut,
    goal: GoalOut,
    vehicle: VehicleOut,
    threats: Vec<ThreatOut>,
}

/// `feature 3 (id "x", name "y")`.
fn label(index: usize, f: &Feature) -> String {
    let mut parts = Vec::new();
    match &f.id {
        Some(geojson::feature::Id::String(s)) => parts.push(format!("id \"{s}\"")),
        Some(geojson::feature::Id::Number(n)) => parts.push(format!("id {n}")),
        None => {}
    }
    if let Some(name) = f.property("name").and_then(Value::as_str) {
        parts.push(format!("name \"{name}\""));
    }
    if parts.is_empty() { format!("{index}") } else { format!("{index} ({})", parts.join(", ")) }
}

fn name_of(f: &Feature) -> Option<String> {
    if let Some(n) = f.property("name").and_then(Value::as_str) {
        return Some(n.to_string());
    }
    match &f.id {
        Some(geojson::feature::Id::String(s)) => Some(s.clone()),
        Some(geojson::feature::Id::Number(n)) => Some(n.to_string()),
        None => None,
    }
}

fn geo(p: &Position) -> Result<GeoPoint, String> {
    let c = p.as_slice();
    if c.len() < 2 {
        return Err(format!("a position needs [lon, lat], got {c:?}"));
    }
    let g = GeoPoint::new(c[1], c[0]);
    match g.problem() {
        Some((k, m)) => Err(format!("position [{}, {}]: {k} {m}", c[0], c[1])),
        None => Ok(g),
    }
}

fn polygon(rings: &[Vec<Position>]) -> Result<Vec<GeoPoint>, String> {
    let Some(outer) = rings.first() else { return Err("a Polygon without rings".into()) };
    if rings.len() > 1 {
        return Err(format!(
            "a polygon with {} hole(s) is not supported: give each area as its own polygon",
            rings.len() - 1
        ));
    }
    let mut ring = outer.iter().map(geo).collect::<Result<Vec<_>, _>>()?;
    if ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    if ring.len() < 3 {
        return Err(format!("a polygon needs at least 3 distinct positions, got {}", ring.len()));
    }
    Ok(ring)
}

fn number(f: &Feature, key: &str) -> Result<Option<f64>, String> {
    match f.property(key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(format!("property `{key}` must be a number, got {v}")),
        },
    }
}

/// The threats of one feature.
fn threats_of(f: &Feature) -> Result<Vec<ThreatOut>, String> {
    let name = name_of(f);
    let Some(g) = &f.geometry else { return Err("the feature has no geometry".into()) };
    match &g.value {
        GeometryValue::Polygon { coordinates } => {
            Ok(vec![ThreatOut::Polygon { name, vertices: polygon(coordinates)? }])
        }
        GeometryValue::MultiPolygon { coordinates } => coordinates
            .iter()
            .enumerate()
            .map(|(k, rings)| {
                let part = name.as_ref().map(|n| format!("{n} (part {})", k + 1));
                polygon(rings)
                    .map(|vertices| ThreatOut::Polygon { name: part, vertices })
                    .map_err(|e| format!("part {k}: {e}"))
            })
            .collect(),
        GeometryValue::Point { coordinates } => {
            let center = geo(coordinates)?;
            let Some(radius_m) = number(f, "radius_m")? else {
                return Err("a Point needs a `radius_m` property (metres) to be a threat".into());
            };
            match (number(f, "axis_deg")?, number(f, "span_deg")?) {
                (None, None) => Ok(vec![ThreatOut::Circle { name, center, radius_km: radius_m / 1000.0 }]),
                (Some(axis_deg), Some(span_deg)) => {
                    Ok(vec![ThreatOut::Sector { name, center, radius_km: radius_m / 1000.0, axis_deg, span_deg }])
                }
                _ => Err("a sector needs both `axis_deg` and `span_deg`".into()),
            }
        }
        other => Err(format!(
            "{} features are not supported; use Polygon, MultiPolygon, or Point with `radius_m`",
            other.type_name()
        )),
    }
}

/// Makes a geographic scenario document from a GeoJSON text, validated as a scenario.
///
/// # Errors
/// [`ImportError`]: not GeoJSON, a feature that cannot be a threat (named by index and id or
/// name), no threats, or a scenario that does not validate.
pub fn geojson_scenario(text: &str, settings: &ImportSettings) -> Result<String, ImportError> {
    let doc: GeoJson = text.parse().map_err(|e: geojson::Error| ImportError::Parse(e.to_string()))?;
    let features: Vec<Feature> = match doc {
        GeoJson::FeatureCollection(c) => c.features,
        GeoJson::Feature(f) => vec![f],
        GeoJson::Geometry(g) => vec![Feature::from(g)],
    };
    let mut threats = Vec::new();
    // the feature label of each threat, to name it in validation problems
    let mut origin_of = Vec::new();
    for (i, f) in features.iter().enumerate() {
        if let Some(role) = f.property("role").and_then(Value::as_str) {
            if role != "threat" {
                continue;
            }
        }
        let list = threats_of(f).map_err(|message| ImportError::Feature { label: label(i, f), message })?;
        origin_of.extend(std::iter::repeat_n(label(i, f), list.len()));
        threats.extend(list);
    }
    if threats.is_empty() {
        return Err(ImportError::Empty);
    }
    let frame = LocalFrame::new(settings.start, OriginSource::Scenario);
    let heading_deg = settings.heading_deg.unwrap_or_else(|| {
        let g = frame.to_local_m(settings.goal);
        g.y.atan2(g.x).to_degrees()
    });
    let out = ScenarioOut {
        name: settings.name.clone(),
        description: settings.description.clone(),
        origin: settings.start,
        area: area(&frame, settings, &threats),
        start: StartOut { position: settings.start, heading_deg, speed_kmh: settings.speed_kmh },
        goal: GoalOut { center: settings.goal, radius_km: settings.goal_radius_km },
        vehicle: VehicleOut { speed_kmh: settings.speed_range_kmh, accel_mps2: [-5.0, 5.0], max_bank_deg: 30.0 },
        threats,
    };
    let value = serde_json::to_value(&out).map_err(|e| ImportError::Parse(e.to_string()))?;
    match from_geographic(value, Format::Json, None, &super::TerrainSource::Dir(std::path::PathBuf::from("."))) {
        Ok(_) => {}
        Err(ScenarioError::Invalid(problems)) => {
            return Err(ImportError::Invalid(
                problems
                    .iter()
                    .map(|p| {
                        let feature = p
                            .path
                            .strip_prefix("threats[")
                            .and_then(|r| r.split(']').next())
                            .and_then(|k| k.parse::<usize>().ok())
                            .and_then(|k| origin_of.get(k));
                        match feature {
                            Some(f) => format!("{p} (feature {f})"),
                            None => p.to_string(),
                        }
                    })
                    .collect(),
            ));
        }
        Err(e) => return Err(ImportError::Invalid(vec![e.to_string()])),
    }
    serde_json::to_string_pretty(&out).map_err(|e| ImportError::Parse(e.to_string()))
}

/// The planar bounding box of the start, the arrival circle and the threats, with a margin.
fn area(frame: &LocalFrame, settings: &ImportSettings, threats: &[ThreatOut]) -> AreaOut {
    let mut lo = [0.0f64; 2];
    let mut hi = [0.0f64; 2];
    let mut add = |p: GeoPoint, r_km: f64| {
        if p.problem().is_some() {
            return;
        }
        let q = frame.to_local_km(p);
        for a in 0..2 {
            lo[a] = lo[a].min(q[a] - r_km);
            hi[a] = hi[a].max(q[a] + r_km);
        }
    };
    add(settings.goal, settings.goal_radius_km.max(0.0));
    for t in threats {
        match t {
            ThreatOut::Circle { center, radius_km, .. } | ThreatOut::Sector { center, radius_km, .. } => {
                add(*center, radius_km.max(0.0));
            }
            ThreatOut::Polygon { vertices, .. } => vertices.iter().for_each(|v| add(*v, 0.0)),
        }
    }
    let margin = (AREA_MARGIN_FRACTION * (hi[0] - lo[0]).max(hi[1] - lo[1])).max(AREA_MARGIN_MIN_KM);
    let (lo, hi) = ([lo[0] - margin, lo[1] - margin], [hi[0] + margin, hi[1] + margin]);
    // the planar box's outline in lat/lon, and the lat/lon box around it, rounded outwards
    let mut south_west = GeoPoint::new(90.0, 180.0);
    let mut north_east = GeoPoint::new(-90.0, -180.0);
    let n = 32;
    for k in 0..=n {
        let f = f64::from(k) / f64::from(n);
        let (x, y) = (lo[0] + f * (hi[0] - lo[0]), lo[1] + f * (hi[1] - lo[1]));
        for p in [[x, lo[1]], [x, hi[1]], [lo[0], y], [hi[0], y]] {
            let g = frame.km_to_geo(p);
            south_west = GeoPoint::new(south_west.lat_deg.min(g.lat_deg), south_west.lon_deg.min(g.lon_deg));
            north_east = GeoPoint::new(north_east.lat_deg.max(g.lat_deg), north_east.lon_deg.max(g.lon_deg));
        }
    }
    let down = |x: f64| (x * 1e3).floor() / 1e3;
    let up = |x: f64| (x * 1e3).ceil() / 1e3;
    AreaOut {
        min: GeoPoint::new(down(south_west.lat_deg).max(-90.0), down(south_west.lon_deg).max(-180.0)),
        max: GeoPoint::new(up(north_east.lat_deg).min(90.0), up(north_east.lon_deg).min(180.0)),
    }
}
