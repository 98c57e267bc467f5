//! QGroundControl `.plan`: a mission of NAV_WAYPOINT items along the flown path, and the
//! threats as exclusion geofences.
//!
//! The fields follow QGroundControl's plan file format: `fileType` "Plan", `version` 1,
//! `mission` version 2 with `SimpleItem`s (MAV_CMD_NAV_WAYPOINT = 16, frame 3 =
//! MAV_FRAME_GLOBAL_RELATIVE_ALT, altitude above home), `geoFence` version 2 with polygons
//! and circles (`inclusion` false for threats, true for the scenario's fence), and an empty
//! `rallyPoints`. Sectors and polygons are fence polygons; circles are fence circles; moving
//! threats have no place in a static fence and are left out (the notes say so).

use super::{Export, ExportError, ExportOptions, Mission, encode, waypoint_deviation_m, waypoint_indices};
use crate::geo::GeoPoint;
use serde_json::{Value, json};

/// MAV_CMD_NAV_WAYPOINT.
const NAV_WAYPOINT: u32 = 16;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude above the home position.
const FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// MAV_TYPE_FIXED_WING.
const VEHICLE_FIXED_WING: u32 = 1;

fn latlon(p: GeoPoint) -> Value {
    json!([p.lat_deg, p.lon_deg])
}

pub(super) fn write(m: &Mission<'_>, options: &ExportOptions) -> Result<Export, ExportError> {
    let alt = options.altitude_m;
    let idx = waypoint_indices(&m.path, options.waypoint_spacing_km);
    let items: Vec<Value> = idx
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let p = m.path[i].geo;
            json!({
                "AMSLAltAboveTerrain": null,
                "Altitude": alt,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": NAV_WAYPOINT,
                "doJumpId": k + 1,
                "frame": FRAME_GLOBAL_RELATIVE_ALT,
                "params": [0, 0, 0, null, p.lat_deg, p.lon_deg, alt],
                "type": "SimpleItem"
            })
        })
        .collect();
    let mut polygons = Vec::new();
    let mut circles = Vec::new();
    if let Some(f) = &m.fence {
        polygons.push(
            json!({"inclusion": true, "polygon": f.iter().map(|p| latlon(*p)).collect::<Vec<_>>(), "version": 1}),
        );
    }
    let mut moving = 0;
    for t in &m.threats {
        if t.moving {
            moving += 1;
        } else if let Some((center, radius_m)) = t.circle {
            circles.push(
                json!({"circle": {"center": latlon(center), "radius": radius_m}, "inclusion": false, "version": 1}),
            );
        } else {
            polygons.push(
                json!({"inclusion": false, "polygon": t.ring.iter().map(|p| latlon(*p)).collect::<Vec<_>>(), "version": 1}),
            );
        }
    }
    let home = m.path[0].geo;
    let doc = json!({
        "fileType": "Plan",
        "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": m.scenario.planner.cruise_speed_mps,
            "firmwareType": options.firmware.mav_autopilot(),
            "hoverSpeed": 5,
            "items": items,
            "plannedHomePosition": [home.lat_deg, home.lon_deg, options.home_altitude_m],
            "vehicleType": VEHICLE_FIXED_WING,
            "version": 2
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| encode("QGroundControl plan")(&e))?;
    let mut notes = m.notes();
    notes.push(format!(
        "{} waypoints every {} km at {} m above home; the legs between them stay within {:.0} m of the flown path",
        idx.len(),
        options.waypoint_spacing_km,
        alt,
        waypoint_deviation_m(&m.path, &idx)
    ));
    if moving > 0 {
        notes.push(format!("{moving} moving threat(s) left out of the geofence"));
    }
    Ok(Export { text, notes })
}
