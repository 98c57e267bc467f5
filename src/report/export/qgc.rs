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
//! Mission items: MAV_CMD_NAV_WAYPOINT (16) at every waypoint (`waypoints.rs`), then the end
//! ([`super::MissionEnd`]): MAV_CMD_NAV_LOITER_UNLIM (17, radius in `param3`, positive:
//! clockwise); or MAV_CMD_DO_LAND_START (189) and MAV_CMD_NAV_LAND (21, on the ground); or
//! the waypoints back to the start and a loiter there.
//!
//! # Altitude
//! Every item is in the mission's [`PlanFrame`], with the `AltitudeMode` QGroundControl
//! writes for that frame (`QGroundControlQmlGlobal::AltMode`) and `AMSLAltAboveTerrain` as
//! QGroundControl's `SimpleMissionItem` saves it: the altitude above mean sea level for an
//! item in the terrain frame (the terrain's height plus the item's height above it), and
//! null (NaN) otherwise.
//!
//! | scenario | `frame` | `AltitudeMode` | `Altitude` | `AMSLAltAboveTerrain` | `plannedHomePosition` alt |
//! |---|---|---|---|---|---|
//! | planned in the plane | 3, MAV_FRAME_GLOBAL_RELATIVE_ALT | 1, relative | `--altitude-m` | null | `--home-altitude-m` |
//! | altitude planned (default) | 0, MAV_FRAME_GLOBAL | 2, absolute | AMSL | null | the DEM's ground at the start (`--home-altitude-m` without terrain) |
//! | `--altitude-frame terrain` | 10, MAV_FRAME_GLOBAL_TERRAIN_ALT | 4, terrain frame | above the DEM | AMSL | the DEM's ground at the start |
//!
//! The mission's `globalPlanAltitudeMode` is the same `AltitudeMode` (every item has it).
//!
//! # Geofence
//! An autopilot's exclusion fence is a whole column. A threat with a floor or a ceiling
//! (which the mission may fly over or under) and a radar (within whose range the mission may
//! fly unseen) would have the autopilot break off a mission that keeps out of them, so they
//! are left out of the geofence (the notes say so); the legs are checked against them
//! instead (`waypoints.rs`).

use super::vertical::PlanFrame;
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
/// MAV_TYPE_FIXED_WING.
const VEHICLE_FIXED_WING: u32 = 1;

fn latlon(p: GeoPoint) -> Value {
    json!([p.lat_deg, p.lon_deg])
}

/// A `SimpleItem` of `command` at `w` in `frame`, with the first three parameters `p123`
/// (the fourth, yaw, is NaN: written as null, as QGroundControl does).
fn item(command: u32, w: &Waypoint, p123: [f64; 3], frame: PlanFrame) -> Value {
    let amsl_above_terrain = match frame {
        PlanFrame::AboveTerrain => json!(w.amsl_m),
        _ => Value::Null,
    };
    json!({
        "AMSLAltAboveTerrain": amsl_above_terrain,
        "Altitude": w.altitude_m,
        "AltitudeMode": frame.qgc_altitude_mode(),
        "autoContinue": true,
        "command": command,
        "doJumpId": 0,
        "frame": frame.mav_frame(),
        "params": [p123[0], p123[1], p123[2], null, w.position.lat_deg, w.position.lon_deg, w.altitude_m],
        "type": "SimpleItem"
    })
}

pub(super) fn write(m: &Mission<'_>, options: &ExportOptions) -> Result<Export, ExportError> {
    let plan = super::waypoints::plan(m, options);
    let frame = plan.frame;
    let mut items: Vec<Value> = plan.waypoints.iter().map(|w| item(NAV_WAYPOINT, w, [0.0; 3], frame)).collect();
    match &plan.end {
        EndItems::Loiter { center, radius_m } => {
            items.push(item(NAV_LOITER_UNLIM, center, [0.0, 0.0, *radius_m], frame));
        }
        EndItems::Land { at } => {
            items.push(item(DO_LAND_START, at, [0.0; 3], frame));
            items.push(item(NAV_LAND, at, [0.0; 3], frame));
        }
        EndItems::Return { waypoints, center, radius_m } => {
            items.extend(waypoints.iter().map(|w| item(NAV_WAYPOINT, w, [0.0; 3], frame)));
            items.push(item(NAV_LOITER_UNLIM, center, [0.0, 0.0, *radius_m], frame));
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
    let (mut banded, mut radars) = (Vec::new(), Vec::new());
    for t in &m.threats {
        if t.moving {
            moving += 1;
        } else if t.kind == "radar" {
            radars.push(t.id.to_string());
        } else if t.banded() {
            banded.push(t.id.to_string());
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
    let mut mission = json!({
        "cruiseSpeed": m.scenario.planner.cruise_speed_mps,
        "firmwareType": options.firmware.mav_autopilot(),
        "globalPlanAltitudeMode": frame.qgc_altitude_mode(),
        "hoverSpeed": 5,
        "items": items,
        "plannedHomePosition": [home.lat_deg, home.lon_deg, plan.home_amsl_m],
        "vehicleType": VEHICLE_FIXED_WING,
        "version": 2
    });
    if frame == PlanFrame::RelativeToHome {
        // as written before altitude was planned: QGroundControl's default mode
        if let Some(o) = mission.as_object_mut() {
            o.remove("globalPlanAltitudeMode");
        }
    }
    let doc = json!({
        "fileType": "Plan",
        "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
        "groundStation": "QGroundControl",
        "mission": mission,
        "rallyPoints": {"points": [], "version": 2},
        "version": 1
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| encode("QGroundControl plan")(&e))?;
    let mut notes = m.notes();
    notes.extend(plan.notes);
    if moving > 0 {
        notes.push(format!("{moving} moving threat(s) left out of the geofence"));
    }
    if !banded.is_empty() {
        notes.push(format!(
            "threat(s) {} with a floor or a ceiling left out of the geofence: an autopilot's exclusion fence is a \
             whole column, which the mission flies over or under; the legs are checked to keep out of them",
            banded.join(", ")
        ));
    }
    if !radars.is_empty() {
        notes.push(format!(
            "radar(s) {} left out of the geofence: the mission may fly within a radar's range where the terrain \
             hides it",
            radars.join(", ")
        ));
    }

    let mut warnings = m.outline_warnings();
    warnings.extend(plan.warnings);
    if frame == PlanFrame::AboveTerrain && options.firmware == super::Firmware::Px4 {
        warnings.push(
            "the waypoints are in MAV_FRAME_GLOBAL_TERRAIN_ALT, which ArduPlane flies with its own terrain data \
             (TERRAIN_ENABLE) and QGroundControl offers only where the firmware supports it: check that your PX4 \
             accepts it, or export with --altitude-frame amsl"
                .to_string(),
        );
    }
    if frame == PlanFrame::AboveTerrain {
        notes.push(
            "the autopilot holds the waypoints' heights above its own terrain data: the legs are checked over the \
             scenario's DEM, so its data must agree with it"
                .to_string(),
        );
    }
    Ok(Export { text, notes, warnings })
}
