//! QGroundControl `.plan`: a mission of NAV_WAYPOINT items along the flown path, its end,
//! and the threats as exclusion geofences.
//!
//! The fields follow QGroundControl's plan file format: `fileType` "Plan", `version` 1,
//! `mission` version 2 with `SimpleItem`s, `geoFence` version 2 with polygons and circles
//! (`inclusion` false for threats, true for the scenario's fence), and an empty
//! `rallyPoints`. Sectors and polygons are fence polygons, their outlines as in every export
//! (`outline.rs`); circles are fence circles whose geodesic radius contains the
//! planner's circle; moving threats have no place in a static fence and are left out (the
//! notes say so).
//!
//! Mission items, all in MAV_FRAME_GLOBAL_RELATIVE_ALT (3: altitude above home) unless said:
//! MAV_CMD_NAV_WAYPOINT (16) at every waypoint (`waypoints.rs`), then the end
//! ([`super::MissionEnd`]): MAV_CMD_NAV_LOITER_UNLIM (17, radius in `param3`, positive:
//! clockwise); or MAV_CMD_DO_LAND_START (189) and MAV_CMD_NAV_LAND (21, at altitude 0: home's
//! elevation); or the waypoints back to the start and a loiter there.

use super::waypoints::{EndItems, Waypoint};
use super::{Export, ExportError, ExportOptions, Mission, encode};
use crate::geo::GeoPoint;
use serde_json::{Value, json};

/// MAV_CMD_NAV_WAYPOINT.
const NAV_WAYPOINT: u32 = 16;
/// MAV_CMD_NAV_LOITER_UNLIM.
const NAV_LOITER_UNLIM: u32 = 17;
/// MAV_CMD_NAV_LAND.
const NAV_LAND: u32 = 21;
/// MAV_CMD_DO_LAND_START.
const DO_LAND_START: u32 = 189;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude above the home position.
const FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// MAV_TYPE_FIXED_WING.
const VEHICLE_FIXED_WING: u32 = 1;

fn latlon(p: GeoPoint) -> Value {
    json!([p.lat_deg, p.lon_deg])
}

/// A `SimpleItem` of `command` at `w` with the first three parameters `p123` (the fourth,
/// yaw, is NaN: written as null, as QGroundControl does).
fn item(command: u32, w: &Waypoint, p123: [f64; 3]) -> Value {
    json!({
        "AMSLAltAboveTerrain": null,
        "Altitude": w.altitude_m,
        "AltitudeMode": 1,
        "autoContinue": true,
        "command": command,
        "doJumpId": 0,
        "frame": FRAME_GLOBAL_RELATIVE_ALT,
        "params": [p123[0], p123[1], p123[2], null, w.position.lat_deg, w.position.lon_deg, w.altitude_m],
        "type": "SimpleItem"
    })
}

pub(super) fn write(m: &Mission<'_>, options: &ExportOptions) -> Result<Export, ExportError> {
    let plan = super::waypoints::plan(m, options.waypoint_spacing_km, options.altitude_m, options.mission_end);
    let mut items: Vec<Value> = plan.waypoints.iter().map(|w| item(NAV_WAYPOINT, w, [0.0; 3])).collect();
    match &plan.end {
        EndItems::Loiter { center, radius_m } => items.push(item(NAV_LOITER_UNLIM, center, [0.0, 0.0, *radius_m])),
        EndItems::Land { at } => {
            items.push(item(DO_LAND_START, at, [0.0; 3]));
            items.push(item(NAV_LAND, at, [0.0; 3]));
        }
        EndItems::Return { waypoints, center, radius_m } => {
            items.extend(waypoints.iter().map(|w| item(NAV_WAYPOINT, w, [0.0; 3])));
            items.push(item(NAV_LOITER_UNLIM, center, [0.0, 0.0, *radius_m]));
        }
    }
    for (k, it) in items.iter_mut().enumerate() {
        it["doJumpId"] = json!(k + 1);
    }
    let mut polygons = Vec::new();
    let mut circles = Vec::new();
    if let Some(f) = &m.fence {
        polygons.push(
            json!({"inclusion": true, "polygon": f.geo.iter().map(|p| latlon(*p)).collect::<Vec<_>>(), "version": 1}),
        );
    }
    let mut moving = 0;
    for t in &m.threats {
        if t.moving {
            moving += 1;
        } else if let (Some((center, _)), Some(c)) = (t.circle, t.fence_circle) {
            circles.push(
                json!({"circle": {"center": latlon(center), "radius": c.radius_m}, "inclusion": false, "version": 1}),
            );
        } else {
            polygons.push(
                json!({"inclusion": false, "polygon": t.outline.geo.iter().map(|p| latlon(*p)).collect::<Vec<_>>(), "version": 1}),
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
    notes.extend(plan.notes);
    if moving > 0 {
        notes.push(format!("{moving} moving threat(s) left out of the geofence"));
    }
    let mut warnings = m.outline_warnings();
    warnings.extend(plan.warnings);
    Ok(Export { text, notes, warnings })
}
