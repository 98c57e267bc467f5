//! KML 2.2 for Google Earth: the flown path at the export altitude, the start, the arrival
//! circle, the fence and the threats as filled polygons, coordinates `lon,lat[,alt]`.
//!
//! # Altitude
//! The flown path is a `LineString` with `altitudeMode` `absolute` (above mean sea level).
//! Where altitude is planned each coordinate carries the planned altitude of its sample.
//! For a scenario planned in the plane it is at `home_altitude_m + altitude_m`: the same
//! height as the `.plan` mission, which flies `altitude_m` above home (KML has no mode
//! relative to a home position, and `relativeToGround` would follow the terrain, which that
//! planner does not know). The path is not `tessellate`d: that only applies to lines clamped
//! to the ground. The areas are drawn on the ground (`clampToGround`, tessellated so that
//! their edges follow it); a threat's floor and ceiling are in its description.

use super::{Export, ExportError, Heights, Mission, encode};
use crate::geo::GeoPoint;
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesText, Event};
use std::io;

type W = Writer<Vec<u8>>;

fn text(w: &mut W, tag: &str, value: &str) -> io::Result<()> {
    w.create_element(tag).write_text_content(BytesText::new(value))?;
    Ok(())
}

fn coords(points: impl Iterator<Item = GeoPoint>, alt_m: Option<f64>) -> String {
    coords3(points.map(|p| (p, alt_m)))
}

/// `lon,lat[,alt]` for each point with its own altitude.
fn coords3(points: impl Iterator<Item = (GeoPoint, Option<f64>)>) -> String {
    points
        .map(|(p, alt_m)| match alt_m {
            Some(a) => format!("{},{},{a}", p.lon_deg, p.lat_deg),
            None => format!("{},{}", p.lon_deg, p.lat_deg),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn style(w: &mut W, id: &str, line: &str, width: &str, fill: Option<&str>) -> io::Result<()> {
    w.create_element("Style").with_attribute(("id", id)).write_inner_content(|w| {
        w.create_element("LineStyle").write_inner_content(|w| {
            text(w, "color", line)?;
            text(w, "width", width)
        })?;
        if let Some(fill) = fill {
            w.create_element("PolyStyle").write_inner_content(|w| text(w, "color", fill))?;
        }
        Ok(())
    })?;
    Ok(())
}

fn polygon(w: &mut W, name: &str, style: &str, description: &str, ring: &[GeoPoint]) -> io::Result<()> {
    w.create_element("Placemark").write_inner_content(|w| {
        text(w, "name", name)?;
        text(w, "description", description)?;
        text(w, "styleUrl", &format!("#{style}"))?;
        w.create_element("Polygon").write_inner_content(|w| {
            text(w, "tessellate", "1")?;
            w.create_element("outerBoundaryIs").write_inner_content(|w| {
                w.create_element("LinearRing").write_inner_content(|w| {
                    text(w, "coordinates", &coords(ring.iter().chain(ring.first()).copied(), None))
                })?;
                Ok(())
            })?;
            Ok(())
        })?;
        Ok(())
    })?;
    Ok(())
}

fn document(m: &Mission<'_>) -> io::Result<Vec<u8>> {
    let r = m.result;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 1);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.create_element("kml").with_attribute(("xmlns", "http://www.opengis.net/kml/2.2")).write_inner_content(|w| {
        w.create_element("Document").write_inner_content(|w| {
            text(w, "name", &format!("{} ({})", r.scenario, r.method))?;
            text(
                w,
                "description",
                &format!(
                    "reached the arrival circle: {}; length {:.2} km; exposure {:.2} km; flight time {:.0} s",
                    r.reached_goal, r.metrics.length_km, r.metrics.exposure_km, r.metrics.flight_time_s
                ),
            )?;
            // colours are aabbggrr
            style(w, "path", "ff00a5ff", "3", None)?;
            style(w, "threat", "ff0000ff", "1", Some("550000ff"))?;
            style(w, "moving", "ffff00ff", "1", Some("33ff00ff"))?;
            style(w, "goal", "ff00c000", "2", Some("3300c000"))?;
            style(w, "fence", "ff000000", "2", Some("00000000"))?;
            let description = match m.heights {
                Heights::Level { above_home_m, home_m } => format!(
                    "{above_home_m} m above home, home {home_m} m above mean sea level: {} m above mean sea level \
                     (altitudeMode absolute), as in the .plan export",
                    home_m + above_home_m
                ),
                Heights::Planned { terrain: true } => {
                    "the planned altitudes, m above mean sea level (altitudeMode absolute), over the scenario's DEM"
                        .to_string()
                }
                Heights::Planned { terrain: false } => {
                    "the planned altitudes, m above mean sea level (altitudeMode absolute); the scenario has no \
                     terrain: the planner took the ground at sea level"
                        .to_string()
                }
            };
            w.create_element("Placemark").write_inner_content(|w| {
                text(w, "name", "flown path")?;
                text(w, "description", &description)?;
                text(w, "styleUrl", "#path")?;
                w.create_element("LineString").write_inner_content(|w| {
                    text(w, "altitudeMode", "absolute")?;
                    text(w, "coordinates", &coords3(m.path.iter().map(|p| (p.geo, Some(p.altitude_m)))))
                })?;
                Ok(())
            })?;
            w.create_element("Placemark").write_inner_content(|w| {
                text(w, "name", "start")?;
                w.create_element("Point")
                    .write_inner_content(|w| text(w, "coordinates", &coords([m.start()].into_iter(), None)))?;
                Ok(())
            })?;
            polygon(w, "arrival circle", "goal", &format!("radius {:.0} m", m.scenario.goal.radius_m), &m.goal_ring)?;
            if let Some(f) = &m.fence {
                polygon(w, "fence", "fence", "the UAV must stay inside", &f.geo)?;
            }
            w.create_element("Folder").write_inner_content(|w| {
                text(w, "name", "threats")?;
                for t in &m.threats {
                    let name = match &t.name {
                        Some(n) => format!("threat {}: {n}", t.id),
                        None => format!("threat {}", t.id),
                    };
                    let mut description = match (t.moving, t.radius_m) {
                        (true, Some(r)) => format!("moving circle, radius {r:.0} m, at mission time 0"),
                        (false, Some(r)) if t.kind == "radar" => format!("radar, range {r:.0} m"),
                        (false, Some(r)) => format!("{}, radius {r:.0} m", t.kind),
                        _ => t.kind.to_string(),
                    };
                    if let Some(band) = t.band_text() {
                        description.push_str(&format!(", {band}"));
                    }
                    polygon(w, &name, if t.moving { "moving" } else { "threat" }, &description, &t.outline.geo)?;
                }
                Ok(())
            })?;
            Ok(())
        })?;
        Ok(())
    })?;
    Ok(w.into_inner())
}

pub(super) fn write(m: &Mission<'_>) -> Result<Export, ExportError> {
    let err = encode("KML");
    let bytes = document(m).map_err(|e| err(&e))?;
    let text = String::from_utf8(bytes).map_err(|e| err(&e))?;
    Ok(Export { text, notes: m.notes(), warnings: m.outline_warnings() })
}
