//! GeoJSON (RFC 7946): one FeatureCollection with the flown path, the start, the arrival
//! circle, the fence and the threats, positions `[lon, lat]`, rings closed and
//! counter-clockwise (the right-hand rule).
//!
//! Every feature has a top-level `id`, its number in the file (1, 2, …; RFC 7946 §3.2).
//! GDAL takes that as the feature id (FID); without it GDAL promoted the threats' integer
//! `id` property to the FID, which collided with the sequential FIDs of the other features,
//! and `ogr2ogr -f GPKG` failed on a UNIQUE constraint. The threats' `id` property (their
//! index in the scenario) stays, as an ordinary attribute.
//!
//! # Altitude
//! Where altitude is planned the flown path's positions (and the start's) are `[lon, lat,
//! alt]`, `alt` the planned altitude in metres above mean sea level, as the DEM and the
//! `.plan` have it; the path's `altitude_reference` property says so. RFC 7946 (§3.1.1)
//! takes a third coordinate as height above the WGS 84 ellipsoid: the two differ by the
//! geoid's undulation there (tens of metres), which the tools we write for ignore. Threats
//! with a floor or a ceiling carry `floor_m` and `ceiling_m` (m above mean sea level).
//! A scenario planned in the plane writes `[lon, lat]`, as before.

use super::{Export, ExportError, Mission, encode};
use crate::geo::GeoPoint;
use geojson::feature::Id;
use geojson::{Feature, FeatureCollection, Geometry, GeometryValue, JsonObject, JsonValue};

fn position(p: GeoPoint) -> Vec<f64> {
    vec![p.lon_deg, p.lat_deg]
}

/// `[lon, lat, alt]` where the altitude is planned, else `[lon, lat]`.
fn position3(p: GeoPoint, alt_m: Option<f64>) -> Vec<f64> {
    match alt_m {
        Some(a) => vec![p.lon_deg, p.lat_deg, a],
        None => position(p),
    }
}

fn closed(ring: &[GeoPoint]) -> Vec<Vec<f64>> {
    ring.iter().chain(ring.first()).map(|p| position(*p)).collect()
}

fn feature(geometry: GeometryValue, properties: JsonObject) -> Feature {
    Feature {
        bbox: None,
        geometry: Some(Geometry::new(geometry)),
        id: None,
        properties: Some(properties),
        foreign_members: None,
    }
}

fn props(pairs: &[(&str, JsonValue)]) -> JsonObject {
    pairs.iter().map(|(k, v)| ((*k).to_string(), v.clone())).collect()
}

pub(super) fn write(m: &Mission<'_>) -> Result<Export, ExportError> {
    let r = m.result;
    let planned = m.planned();
    let alt = |a: f64| planned.then_some(a);
    let mut path_props = props(&[
        ("role", "path".into()),
        ("scenario", r.scenario.clone().into()),
        ("method", r.method.name().into()),
        ("reached_goal", r.reached_goal.into()),
        ("length_km", r.metrics.length_km.into()),
        ("exposure_km", r.metrics.exposure_km.into()),
        ("flight_time_s", r.metrics.flight_time_s.into()),
    ]);
    if planned {
        path_props.insert("altitude_reference".into(), "mean sea level".into());
        if let Some(c) = r.metrics.min_clearance_m {
            path_props.insert("min_clearance_m".into(), c.into());
        }
    }
    let mut features = vec![feature(
        GeometryValue::new_line_string(m.path.iter().map(|p| position3(p.geo, alt(p.altitude_m)))),
        path_props,
    )];
    let start_alt = m.path.first().and_then(|p| alt(p.altitude_m));
    features
        .push(feature(GeometryValue::new_point(position3(m.start(), start_alt)), props(&[("role", "start".into())])));
    features.push(feature(
        GeometryValue::new_polygon([closed(&m.goal_ring)]),
        props(&[
            ("role", "goal".into()),
            ("center_lat_deg", m.goal().lat_deg.into()),
            ("center_lon_deg", m.goal().lon_deg.into()),
            ("radius_m", m.scenario.goal.radius_m.into()),
        ]),
    ));
    if let Some(f) = &m.fence {
        features.push(feature(GeometryValue::new_polygon([closed(&f.geo)]), props(&[("role", "fence".into())])));
    }
    for t in &m.threats {
        let mut p = props(&[("role", "threat".into()), ("id", t.id.into()), ("kind", t.kind.into())]);
        if let Some(name) = &t.name {
            p.insert("name".into(), name.clone().into());
        }
        if let Some(radius) = t.radius_m {
            p.insert("radius_m".into(), radius.into());
        }
        if let Some((center, _)) = t.circle {
            p.insert("center_lat_deg".into(), center.lat_deg.into());
            p.insert("center_lon_deg".into(), center.lon_deg.into());
        }
        if let Some((axis, span)) = t.sector {
            p.insert("axis_deg".into(), axis.into());
            p.insert("span_deg".into(), span.into());
        }
        if t.moving {
            p.insert("moving".into(), true.into());
        }
        if t.band_m.0 > f64::NEG_INFINITY {
            p.insert("floor_m".into(), t.band_m.0.into());
        }
        if t.band_m.1 < f64::INFINITY {
            p.insert("ceiling_m".into(), t.band_m.1.into());
        }
        features.push(feature(GeometryValue::new_polygon([closed(&t.outline.geo)]), p));
    }
    for (k, f) in features.iter_mut().enumerate() {
        f.id = Some(Id::Number((k + 1).into()));
    }
    let collection = FeatureCollection { bbox: None, features, foreign_members: None };
    let text = serde_json::to_string_pretty(&collection).map_err(|e| encode("GeoJSON")(&e))?;
    Ok(Export { text, notes: m.notes(), warnings: m.outline_warnings() })
}
