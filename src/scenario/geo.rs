//! Geographic positions in scenario files.
//!
//! Wherever a file gives a position in km (`start.position_km`, `goal.center_km`,
//! `threats[].center_km`, `threats[].vertices_km`, `fence.vertices_km`, `area.min_km` and
//! `area.max_km`), it may instead give it in WGS84 under the same key without the unit
//! suffix: `start.position = {lat_deg, lon_deg}`, `threats[2].vertices = [{lat_deg, lon_deg},
//! ...]`. Such a document is read as a JSON value, its positions are projected into the local
//! plane ([`crate::geo::LocalFrame`]) and written back under the km keys, and the result is
//! read as an ordinary km-frame file. The validation that follows is therefore the same for
//! both kinds of file, and `uavplan verify` checks a geographic scenario in its plane.
//!
//! The plane's origin is the file's `origin`, else its geographic start position; a file
//! whose start is in km but which gives other positions in lat/lon must name an `origin`.

use super::error::FieldProblem;
use crate::geo::{GeoPoint, LocalFrame, MAX_RANGE_KM, OriginSource};
use serde_json::{Map, Value};

/// Geographic keys and their km twins, per object.
const START_KEYS: &[(&str, &str)] = &[("position", "position_km")];
const GOAL_KEYS: &[(&str, &str)] = &[("center", "center_km")];
const THREAT_KEYS: &[(&str, &str)] = &[("center", "center_km"), ("vertices", "vertices_km")];
const FENCE_KEYS: &[(&str, &str)] = &[("vertices", "vertices_km")];
const AREA_KEYS: &[(&str, &str)] = &[("min", "min_km"), ("max", "max_km")];

/// Points per side when the geographic area box is projected (its sides are curves in the
/// plane; the plane's area is their bounding box).
const AREA_SIDE_POINTS: usize = 32;

/// Whether the text may hold geographic content: a cheap test before parsing it twice.
pub(crate) fn may_be_geographic(text: &str) -> bool {
    text.contains("lat_deg") || text.contains("origin")
}

fn object<'a>(v: &'a Value, key: &str) -> Option<&'a Map<String, Value>> {
    v.get(key).and_then(Value::as_object)
}

/// Whether a parsed document names an origin or gives any position in lat/lon.
pub(crate) fn is_geographic(doc: &Value) -> bool {
    let has = |o: Option<&Map<String, Value>>, keys: &[(&str, &str)]| {
        o.is_some_and(|o| keys.iter().any(|(geo, _)| o.contains_key(*geo)))
    };
    // a result file has an `origin` too; it is refused as what it is by the usual path
    if doc.get("format_version").is_some() {
        return false;
    }
    doc.get("origin").is_some()
        || has(object(doc, "start"), START_KEYS)
        || has(object(doc, "goal"), GOAL_KEYS)
        || has(object(doc, "fence"), FENCE_KEYS)
        || has(object(doc, "area"), AREA_KEYS)
        || doc
            .get("threats")
            .and_then(Value::as_array)
            .is_some_and(|ts| ts.iter().any(|t| has(t.as_object(), THREAT_KEYS)))
}

struct Rewrite<'a> {
    frame: Option<&'a LocalFrame>,
    problems: Vec<FieldProblem>,
}

impl Rewrite<'_> {
    fn fail(&mut self, path: String, message: impl Into<String>) {
        self.problems.push(FieldProblem { path, message: message.into() });
    }

    /// A `{lat_deg, lon_deg}` object, checked.
    fn point(&mut self, path: &str, v: &Value) -> Option<GeoPoint> {
        let p = point_of(path, v).map_err(|(p, m)| self.fail(p, m)).ok()?;
        let frame = self.frame?;
        let range_km = frame.range_m(p) / 1000.0;
        if range_km > MAX_RANGE_KM {
            self.fail(
                path.to_string(),
                format!(
                    "lies {range_km:.0} km from the origin ({}); geographic positions must lie within {MAX_RANGE_KM} km of it",
                    frame.origin()
                ),
            );
            return None;
        }
        Some(p)
    }

    fn km(&mut self, path: &str, v: &Value) -> Option<Value> {
        let p = self.point(path, v)?;
        let frame = self.frame?;
        Some(km_value(frame.to_local_km(p)))
    }

    fn km_list(&mut self, path: &str, v: &Value) -> Option<Value> {
        let Some(items) = v.as_array() else {
            self.fail(path.to_string(), "expected a list of positions [{\"lat_deg\": …, \"lon_deg\": …}, …]");
            return None;
        };
        let mut out = Vec::with_capacity(items.len());
        for (k, item) in items.iter().enumerate() {
            out.push(self.km(&format!("{path}[{k}]"), item));
        }
        out.into_iter().collect::<Option<Vec<Value>>>().map(Value::Array)
    }

    /// Replaces the geographic keys of `obj` (at `path`) by their km twins.
    fn object(&mut self, path: &str, obj: &mut Map<String, Value>, keys: &[(&str, &str)]) {
        for (geo, km) in keys {
            let Some(v) = obj.remove(*geo) else { continue };
            let at = format!("{path}.{geo}");
            if obj.contains_key(*km) {
                self.fail(at, format!("give either `{geo}` (lat/lon) or `{km}`, not both"));
                continue;
            }
            let value = if *geo == "vertices" { self.km_list(&at, &v) } else { self.km(&at, &v) };
            if let Some(value) = value {
                obj.insert((*km).to_string(), value);
            }
        }
    }

    /// The geographic area box (`min` south-west, `max` north-east corner) as its planar
    /// bounding box.
    fn area(&mut self, area: &mut Map<String, Value>) {
        let (Some(lo), Some(hi)) = (area.get("min").cloned(), area.get("max").cloned()) else {
            if area.contains_key("min") || area.contains_key("max") {
                self.fail("area".into(), "a geographic area needs both `min` (south-west) and `max` (north-east)");
            }
            return;
        };
        if area.contains_key("min_km") || area.contains_key("max_km") {
            self.fail("area".into(), "give either `min` and `max` (lat/lon) or `min_km` and `max_km`, not both");
            return;
        }
        area.remove("min");
        area.remove("max");
        let (Some(lo), Some(hi)) = (self.point("area.min", &lo), self.point("area.max", &hi)) else { return };
        if hi.lat_deg <= lo.lat_deg || hi.lon_deg <= lo.lon_deg {
            self.fail(
                "area.max".into(),
                format!(
                    "must lie north-east of area.min ({lo} .. {hi}); an area across the antimeridian is not supported"
                ),
            );
            return;
        }
        let Some(frame) = self.frame else { return };
        let n = AREA_SIDE_POINTS;
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for k in 0..=n {
            let f = k as f64 / n as f64;
            let lat = lo.lat_deg + f * (hi.lat_deg - lo.lat_deg);
            let lon = lo.lon_deg + f * (hi.lon_deg - lo.lon_deg);
            for p in [
                GeoPoint::new(lat, lo.lon_deg),
                GeoPoint::new(lat, hi.lon_deg),
                GeoPoint::new(lo.lat_deg, lon),
                GeoPoint::new(hi.lat_deg, lon),
            ] {
                let q = frame.to_local_km(p);
                for a in 0..2 {
                    min[a] = min[a].min(q[a]);
                    max[a] = max[a].max(q[a]);
                }
            }
        }
        area.insert("min_km".into(), km_value(min));
        area.insert("max_km".into(), km_value(max));
    }
}

fn km_value(p: [f64; 2]) -> Value {
    Value::Array(vec![Value::from(p[0]), Value::from(p[1])])
}

/// A `{lat_deg, lon_deg}` object at `path`, or the path and message of what is wrong.
fn point_of(path: &str, v: &Value) -> Result<GeoPoint, (String, String)> {
    let Some(o) = v.as_object() else {
        return Err((path.to_string(), format!("expected a position {{\"lat_deg\": …, \"lon_deg\": …}}, got {v}")));
    };
    if let Some(k) = o.keys().find(|k| *k != "lat_deg" && *k != "lon_deg") {
        return Err((path.to_string(), format!("unknown field `{k}`, expected `lat_deg` and `lon_deg`")));
    }
    let num = |k: &str| -> Result<f64, (String, String)> {
        match o.get(k) {
            None => Err((path.to_string(), format!("missing field `{k}`"))),
            Some(x) => {
                x.as_f64().ok_or_else(|| (format!("{path}.{k}"), format!("expected a number of degrees, got {x}")))
            }
        }
    };
    let p = GeoPoint::new(num("lat_deg")?, num("lon_deg")?);
    match p.problem() {
        Some((k, m)) => Err((format!("{path}.{k}"), m)),
        None => Ok(p),
    }
}

/// The plane of a document: `--origin`, else `origin`, else the geographic start.
fn frame_of(doc: &Value, origin_override: Option<GeoPoint>, problems: &mut Vec<FieldProblem>) -> Option<LocalFrame> {
    let found = if let Some(o) = origin_override {
        return Some(LocalFrame::new(o, OriginSource::Option));
    } else if let Some(o) = doc.get("origin") {
        point_of("origin", o).map(|p| LocalFrame::new(p, OriginSource::Scenario))
    } else if let Some(p) = object(doc, "start").and_then(|s| s.get("position")) {
        point_of("start.position", p).map(|p| LocalFrame::new(p, OriginSource::Start))
    } else {
        Err((
            "origin".to_string(),
            "required: the start is in km and other positions are in lat/lon, so the plane needs an origin \
             {\"lat_deg\": …, \"lon_deg\": …} for its (0, 0)"
                .to_string(),
        ))
    };
    match found {
        Ok(frame) => Some(frame),
        Err((path, message)) => {
            problems.push(FieldProblem { path, message });
            None
        }
    }
}

/// The document with every geographic position replaced by its km twin, and the plane used.
///
/// # Errors
/// Every problem found, with the field's path (e.g. `threats[2].vertices[1].lat_deg`).
pub(crate) fn to_local(
    doc: &Value,
    origin_override: Option<GeoPoint>,
) -> Result<(Value, LocalFrame), Vec<FieldProblem>> {
    let mut problems = Vec::new();
    let frame = frame_of(doc, origin_override, &mut problems);
    let mut out = doc.clone();
    let mut rw = Rewrite { frame: frame.as_ref(), problems };
    if let Some(root) = out.as_object_mut() {
        root.remove("origin");
        if let Some(o) = root.get_mut("start").and_then(Value::as_object_mut) {
            rw.object("start", o, START_KEYS);
        }
        if let Some(o) = root.get_mut("goal").and_then(Value::as_object_mut) {
            rw.object("goal", o, GOAL_KEYS);
        }
        if let Some(o) = root.get_mut("fence").and_then(Value::as_object_mut) {
            rw.object("fence", o, FENCE_KEYS);
        }
        if let Some(o) = root.get_mut("area").and_then(Value::as_object_mut) {
            rw.area(o);
        }
        if let Some(ts) = root.get_mut("threats").and_then(Value::as_array_mut) {
            for (i, t) in ts.iter_mut().enumerate() {
                if let Some(o) = t.as_object_mut() {
                    rw.object(&format!("threats[{i}]"), o, THREAT_KEYS);
                }
            }
        }
    }
    // a bad geographic start is reported once, not as the origin and again as the start
    let mut seen = std::collections::HashSet::new();
    rw.problems.retain(|p| seen.insert((p.path.clone(), p.message.clone())));
    match (rw.problems.is_empty(), frame) {
        (true, Some(frame)) => Ok((out, frame)),
        _ => Err(rw.problems),
    }
}
