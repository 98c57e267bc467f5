//! Exports of plans flown in three dimensions (issue 14), read back from the files as a
//! receiving tool reads them: `.plan` frames, altitude modes and altitudes against the
//! result's samples, the terrain frame as the altitude less the DEM's ground, every leg as
//! drawn (straight in latitude and longitude, and as a geodesic) sampled against the DEM and
//! against threats' floors and ceilings, the mission's end, KML `absolute` coordinates,
//! GeoJSON's third coordinate and the CSV's altitude columns.
//!
//! The ground is the scenario's DEM (`Terrain::height_m`, the terrain model the scenario
//! format defines); everything else is recomputed here from the files.

mod common;

use common::scenes3d::{LOW_CEILING, RADAR, no_terrain};
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde_json::Value;
use uavplan::geo::GeoPoint;
use uavplan::planner::Method;
use uavplan::report::PlanResult;
use uavplan::report::export::{
    AltitudeFrame, ExportError, ExportFormat, ExportOptions, GROUND_TOLERANCE_M, MissionEnd, export,
};
use uavplan::scenario::{self, Scenario};

/// Spacing of the points at which these tests sample a leg, m (the issue asks for 20 m or
/// less).
const LEG_SAMPLE_M: f64 = 10.0;

fn preset(name: &str) -> Scenario {
    scenario::preset(name).expect("preset").load().expect("valid preset")
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).expect("JSON")
}

fn text(s: &Scenario, r: &PlanResult, format: ExportFormat, o: &ExportOptions) -> String {
    export(s, r, format, o).expect("export").text
}

/// A `.plan`'s mission items.
fn items(plan: &Value) -> &[Value] {
    plan["mission"]["items"].as_array().expect("items")
}

/// The NAV_WAYPOINT items before the mission's end, as (lat, lon, `Altitude`).
fn waypoints(plan: &Value) -> Vec<(f64, f64, f64)> {
    items(plan)
        .iter()
        .take_while(|it| it["command"] == 16)
        .map(|it| {
            let p = &it["params"];
            let alt = it["Altitude"].as_f64().expect("Altitude");
            assert_eq!(p[6].as_f64(), Some(alt), "param7 is the altitude");
            (p[4].as_f64().expect("lat"), p[5].as_f64().expect("lon"), alt)
        })
        .collect()
}

/// The DEM's ground at (lat, lon), m.
fn ground_at(s: &Scenario, lat: f64, lon: f64) -> f64 {
    let t = s.terrain.as_ref().expect("terrain");
    t.height_m(s.frame().to_local_m(GeoPoint::new(lat, lon))).expect("inside the DEM")
}

/// The result's altitude where its sampled path passes nearest (lat, lon): linear between
/// the two samples around the nearest point of the polyline.
fn sampled_altitude(s: &Scenario, r: &PlanResult, lat: f64, lon: f64) -> (f64, f64) {
    let q = s.frame().to_local_m(GeoPoint::new(lat, lon));
    let mut best = (f64::INFINITY, 0.0);
    for w in r.samples.windows(2) {
        let a = uavplan::geometry::Vec2::new(w[0].x_km * 1000.0, w[0].y_km * 1000.0);
        let b = uavplan::geometry::Vec2::new(w[1].x_km * 1000.0, w[1].y_km * 1000.0);
        let ab = b - a;
        let f = if ab.length_squared() > 0.0 { ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
        let d = q.distance(a + f * ab);
        if d < best.0 {
            let (za, zb) = (w[0].altitude_m.expect("altitude"), w[1].altitude_m.expect("altitude"));
            best = (d, za + f * (zb - za));
        }
    }
    (best.1, best.0)
}

/// Points every [`LEG_SAMPLE_M`] or closer along both drawings of the leg from `a` to `b`
/// (lat, lon), each with its fraction of the leg.
fn drawn(a: (f64, f64), b: (f64, f64)) -> Vec<(f64, f64, f64)> {
    let g = Geodesic::wgs84();
    let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) = g.inverse(a.0, a.1, b.0, b.1);
    let n = ((s12 / LEG_SAMPLE_M).ceil() as usize).max(1);
    let mut out = Vec::with_capacity(2 * n + 2);
    for k in 0..=n {
        let f = k as f64 / n as f64;
        out.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1), f));
        let (lat, lon): (f64, f64) = g.direct(a.0, a.1, azi1, f * s12);
        out.push((lat, lon, f));
    }
    out
}

/// Every leg of a `.plan` in MAV_FRAME_GLOBAL (`terrain`: MAV_FRAME_GLOBAL_TERRAIN_ALT) as
/// an autopilot flies it, sampled: `(lat, lon, altitude above mean sea level, ground)`.
fn leg_points(s: &Scenario, plan: &Value, terrain_frame: bool) -> Vec<(f64, f64, f64, f64)> {
    let wps = waypoints(plan);
    let mut out = Vec::new();
    for w in wps.windows(2) {
        let (a, b) = (w[0], w[1]);
        for (lat, lon, f) in drawn((a.0, a.1), (b.0, b.1)) {
            let g = ground_at(s, lat, lon);
            let alt = (1.0 - f) * a.2 + f * b.2;
            // the terrain frame holds the height above the ground, linear between the waypoints
            let amsl = if terrain_frame { g + alt } else { alt };
            out.push((lat, lon, amsl, g));
        }
    }
    out
}

#[test]
fn plan_waypoints_are_at_the_flown_altitudes_in_amsl_and_the_terrain_frame_gives_altitude_less_ground() {
    let s = preset("ridge-pass");
    let r = common::plan(&s, Method::ThroughOut);
    let amsl = json(&text(&s, &r, ExportFormat::QgcPlan, &ExportOptions::default()));
    let terrain_o = ExportOptions { altitude_frame: AltitudeFrame::Terrain, ..ExportOptions::default() };
    let terrain = json(&text(&s, &r, ExportFormat::QgcPlan, &terrain_o));
    // home on the ground at the start; QGroundControl's mode for the whole plan
    for (plan, mode) in [(&amsl, 2), (&terrain, 4)] {
        let home = plan["mission"]["plannedHomePosition"].as_array().expect("home");
        let start = &r.samples[0];
        let ground = ground_at(&s, start.lat_deg.expect("lat"), start.lon_deg.expect("lon"));
        assert!((home[2].as_f64().expect("alt") - ground).abs() < 1e-6, "home {home:?}, ground {ground}");
        assert_eq!(plan["mission"]["globalPlanAltitudeMode"], mode);
    }
    let (a, t) = (waypoints(&amsl), waypoints(&terrain));
    assert!(a.len() > 20 && t.len() > 20);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for it in items(&amsl) {
        assert_eq!(it["frame"], 0, "MAV_FRAME_GLOBAL");
        assert_eq!(it["AltitudeMode"], 2, "QGroundControl's AltitudeModeAbsolute");
        assert!(it["AMSLAltAboveTerrain"].is_null());
    }
    for &(lat, lon, alt) in &a {
        let (flown, off_m) = sampled_altitude(&s, &r, lat, lon);
        assert!(off_m < 20.0, "waypoint {lat} {lon} is {off_m} m off the sampled path");
        // the samples are a second apart: the path's altitude between them is within
        // centimetres of the chord at 5 m/s of climb
        assert!((alt - flown).abs() < 0.5, "waypoint at {alt} m, the flown path {flown} m");
        lo = lo.min(alt);
        hi = hi.max(alt);
    }
    // the plan climbs through the pass: the altitudes are not one level
    assert!(hi - lo > 500.0, "{lo}..{hi}");
    for it in items(&terrain) {
        assert_eq!(it["frame"], 10, "MAV_FRAME_GLOBAL_TERRAIN_ALT");
        assert_eq!(it["AltitudeMode"], 4, "QGroundControl's AltitudeModeTerrainFrame");
    }
    for (it, &(lat, lon, alt)) in items(&terrain).iter().zip(&t) {
        let g = ground_at(&s, lat, lon);
        let amsl_m = it["AMSLAltAboveTerrain"].as_f64().expect("AMSL above terrain");
        assert!((alt - (amsl_m - g)).abs() < 1e-6, "height {alt} m vs {amsl_m} m − ground {g} m");
        let (flown, _) = sampled_altitude(&s, &r, lat, lon);
        assert!((amsl_m - flown).abs() < 0.5, "{amsl_m} vs the flown {flown}");
        assert!(alt >= s.vertical.min_clearance_m - GROUND_TOLERANCE_M, "{alt} m above the ground");
    }
}

#[test]
fn every_plan_leg_of_a_3d_scene_keeps_the_clearance_above_the_dem_in_either_frame() {
    for (name, s) in [("ridge-pass", preset("ridge-pass")), ("low-ceiling", common::scene(LOW_CEILING))] {
        let r = common::plan(&s, Method::ThroughOut);
        let clearance = s.vertical.min_clearance_m;
        let flown_min = r.metrics.min_clearance_m.expect("terrain");
        // where the flown path itself keeps less, the legs keep what it keeps
        let must = clearance.min(flown_min) - GROUND_TOLERANCE_M;
        for (frame, terrain_frame) in [(AltitudeFrame::Amsl, false), (AltitudeFrame::Terrain, true)] {
            for spacing_km in [1.0, 5.0] {
                let o = ExportOptions {
                    waypoint_spacing_km: spacing_km,
                    altitude_frame: frame,
                    ..ExportOptions::default()
                };
                let e = export(&s, &r, ExportFormat::QgcPlan, &o).expect("export");
                let plan = json(&e.text);
                let points = leg_points(&s, &plan, terrain_frame);
                let least = points.iter().map(|p| p.2 - p.3).fold(f64::INFINITY, f64::min);
                println!("{name} {frame:?} {spacing_km} km: {} leg points, least {least:.1} m", points.len());
                assert!(least >= must, "{name} {frame:?}: a leg comes {least} m above the DEM");
                let ceiling = s.vertical.ceiling_m;
                let top = points.iter().map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
                let flown_top = r.metrics.altitude_max_m.expect("planned");
                assert!(top <= ceiling.max(flown_top) + 0.5, "{name} {frame:?}: {top} m over the ceiling {ceiling}");
                assert!(!e.warnings.iter().any(|w| w.contains("leg")), "{name}: {:?}", e.warnings);
                assert!(e.notes.iter().any(|n| n.contains("checked above the DEM")), "{:?}", e.notes);
            }
        }
    }
}

#[test]
fn legs_over_a_low_ceiling_stay_above_it_and_banded_threats_stay_out_of_the_geofence() {
    let s = common::scene(LOW_CEILING);
    let r = common::plan(&s, Method::ThroughOut);
    let inside_circle = |lat: f64, lon: f64| {
        let q = s.frame().to_local_m(GeoPoint::new(lat, lon));
        q.distance(uavplan::geometry::Vec2::new(30_000.0, 0.0)) <= 12_000.0
    };
    // the flown path crosses the footprint, above the ceiling, and enters nothing
    let over: Vec<f64> = r
        .samples
        .iter()
        .filter(|p| inside_circle(p.lat_deg.expect("lat"), p.lon_deg.expect("lon")))
        .map(|p| p.altitude_m.expect("altitude"))
        .collect();
    assert!(over.len() > 100, "the path crosses the footprint: {} samples", over.len());
    assert!(over.iter().all(|z| *z > 900.0), "over the ceiling");
    assert!(r.metrics.exposure_km < 1e-9);
    for frame in [AltitudeFrame::Amsl, AltitudeFrame::Terrain] {
        let o = ExportOptions { altitude_frame: frame, ..ExportOptions::default() };
        let e = export(&s, &r, ExportFormat::QgcPlan, &o).expect("export");
        let plan = json(&e.text);
        let points = leg_points(&s, &plan, frame == AltitudeFrame::Terrain);
        let crossing: Vec<&(f64, f64, f64, f64)> = points.iter().filter(|p| inside_circle(p.0, p.1)).collect();
        assert!(!crossing.is_empty());
        let lowest = crossing.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
        assert!(lowest > 900.0, "{frame:?}: a leg over the footprint comes down to {lowest} m, under the ceiling");
        // the geofence holds the whole-column circle (threat 2) only
        let fence = &plan["geoFence"];
        assert_eq!(fence["circles"].as_array().map(Vec::len), Some(1));
        let c = &fence["circles"][0]["circle"]["center"];
        let centre = s.frame().to_local_km(GeoPoint::new(c[0].as_f64().expect("lat"), c[1].as_f64().expect("lon")));
        assert!((centre[0] - 20.0).abs() < 0.01 && (centre[1] + 14.0).abs() < 0.01, "{centre:?}");
        assert_eq!(fence["polygons"].as_array().map(Vec::len), Some(0));
        assert!(
            e.notes.iter().any(|n| n.contains("threat(s) 0, 1 with a floor or a ceiling left out")),
            "{:?}",
            e.notes
        );
    }
}

#[test]
fn the_mission_ends_at_altitudes_clear_of_the_ground() {
    let s = preset("ridge-pass");
    let r = common::plan(&s, Method::ThroughOut);
    let clearance = s.vertical.min_clearance_m;
    let end_of = |o: &ExportOptions| {
        let plan = json(&text(&s, &r, ExportFormat::QgcPlan, o));
        let all = items(&plan).to_vec();
        let n = all.iter().take_while(|it| it["command"] == 16).count();
        (all[..n].to_vec(), all[n..].to_vec())
    };
    // a loiter at least at the arrival altitude, and clear of the ground under its circle
    let (wps, end) = end_of(&ExportOptions::default());
    assert_eq!(end.len(), 1);
    assert_eq!(end[0]["command"], 17);
    let arrival = wps.last().expect("waypoints")["Altitude"].as_f64().expect("alt");
    let loiter = &end[0];
    let z = loiter["Altitude"].as_f64().expect("alt");
    assert!(z >= arrival - 1e-9);
    let (lat, lon) = (loiter["params"][4].as_f64().expect("lat"), loiter["params"][5].as_f64().expect("lon"));
    let radius = loiter["params"][2].as_f64().expect("radius");
    let c = s.frame().to_local_m(GeoPoint::new(lat, lon));
    let t = s.terrain.as_ref().expect("terrain");
    let mut top = f64::NEG_INFINITY;
    for i in -40..=40 {
        for j in -40..=40 {
            let p = c + uavplan::geometry::Vec2::new(f64::from(i), f64::from(j)) * (radius / 40.0);
            if p.distance(c) <= radius {
                top = top.max(t.height_m(p).expect("covered"));
            }
        }
    }
    assert!(z - top >= clearance, "the loiter at {z} m over ground up to {top} m");
    // a landing on the DEM's ground at the arrival point (0 above it in the terrain frame)
    for (frame, mode) in [(AltitudeFrame::Amsl, 2), (AltitudeFrame::Terrain, 4)] {
        let o = ExportOptions { mission_end: MissionEnd::Land, altitude_frame: frame, ..ExportOptions::default() };
        let (wps, end) = end_of(&o);
        let commands: Vec<&Value> = end.iter().map(|it| &it["command"]).collect();
        assert_eq!(commands, [189, 21]);
        let land = &end[1];
        assert_eq!(land["AltitudeMode"], mode);
        let last = &wps.last().expect("waypoints")["params"];
        assert_eq!(land["params"][4], last[4]);
        let ground = ground_at(&s, last[4].as_f64().expect("lat"), last[5].as_f64().expect("lon"));
        let want = if frame == AltitudeFrame::Amsl { ground } else { 0.0 };
        assert!((land["Altitude"].as_f64().expect("alt") - want).abs() < 1e-6, "{land}");
    }
    // a return flies the same waypoints back at the same altitudes, then loiters over the
    // start no lower than it
    let (outbound, _) = end_of(&ExportOptions::default());
    let o = ExportOptions { mission_end: MissionEnd::Return, ..ExportOptions::default() };
    let plan = json(&text(&s, &r, ExportFormat::QgcPlan, &o));
    let all = items(&plan);
    let (out, rest) = all.split_at(outbound.len());
    assert_eq!(out, &outbound[..]);
    let (back, end) = rest.split_at(rest.len() - 1);
    assert_eq!(back.len(), out.len() - 1);
    for (b, w) in back.iter().zip(out.iter().rev().skip(1)) {
        assert_eq!(b["command"], 16);
        assert_eq!(b["params"], w["params"]);
    }
    assert_eq!(end[0]["command"], 17);
    assert!(end[0]["Altitude"].as_f64().expect("alt") >= out[0]["Altitude"].as_f64().expect("alt"));
}

#[test]
fn kml_geojson_and_csv_carry_the_flown_altitudes() {
    let s = preset("ridge-pass");
    let r = common::plan(&s, Method::ThroughOut);
    let o = ExportOptions::default();
    // KML: the path's coordinates, absolute
    let kml = text(&s, &r, ExportFormat::Kml, &o);
    let doc = kml_path(&kml);
    assert_eq!(doc.0, "absolute");
    assert_eq!(doc.1.len(), r.samples.len());
    for (c, p) in doc.1.iter().zip(&r.samples) {
        assert!((c.0 - p.lon_deg.expect("lon")).abs() < 1e-9 && (c.1 - p.lat_deg.expect("lat")).abs() < 1e-9);
        assert!((c.2 - p.altitude_m.expect("alt")).abs() < 1e-6, "{c:?}");
    }
    // GeoJSON: [lon, lat, alt] along the path and at the start
    let g = json(&text(&s, &r, ExportFormat::GeoJson, &o));
    let features = g["features"].as_array().expect("features");
    let path = features.iter().find(|f| f["properties"]["role"] == "path").expect("path");
    assert_eq!(path["properties"]["altitude_reference"], "mean sea level");
    let coords = path["geometry"]["coordinates"].as_array().expect("coordinates");
    assert_eq!(coords.len(), r.samples.len());
    for (c, p) in coords.iter().zip(&r.samples) {
        let c = c.as_array().expect("position");
        assert_eq!(c.len(), 3);
        assert!((c[2].as_f64().expect("alt") - p.altitude_m.expect("alt")).abs() < 1e-6);
    }
    let start = features.iter().find(|f| f["properties"]["role"] == "start").expect("start");
    assert_eq!(start["geometry"]["coordinates"].as_array().map(Vec::len), Some(3));
    // CSV: every column the format had, then altitude_m and ground_m
    let csv = text(&s, &r, ExportFormat::Csv, &o);
    let mut rd = csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = rd.headers().expect("header").iter().map(str::to_string).collect();
    assert_eq!(&header[..8], ["t_s", "x_km", "y_km", "lat_deg", "lon_deg", "speed_kmh", "heading_deg", "course_deg"]);
    assert_eq!(&header[8..], ["altitude_m", "ground_m"]);
    let rows: Vec<csv::StringRecord> = rd.records().map(|x| x.expect("row")).collect();
    assert_eq!(rows.len(), r.samples.len());
    for (row, p) in rows.iter().zip(&r.samples) {
        let f = |k: usize| row[k].parse::<f64>().expect("number");
        assert!((f(8) - p.altitude_m.expect("alt")).abs() < 1e-3);
        let ground = ground_at(&s, f(3), f(4));
        assert!((f(9) - ground).abs() < 0.01, "ground_m {} vs the DEM's {ground}", f(9));
    }
}

/// The flown path of a KML document: its `altitudeMode` and its coordinates as (lon, lat,
/// alt), read with `quick-xml`'s reader.
fn kml_path(kml: &str) -> (String, Vec<(f64, f64, f64)>) {
    use quick_xml::events::Event;
    let mut rd = quick_xml::Reader::from_str(kml);
    let (mut stack, mut mode, mut coords) = (Vec::<String>::new(), String::new(), String::new());
    loop {
        match rd.read_event().expect("XML") {
            Event::Start(e) => stack.push(String::from_utf8_lossy(e.name().as_ref()).into_owned()),
            Event::End(_) => {
                stack.pop();
            }
            Event::Text(t) => {
                let v = t.decode().expect("text").into_owned();
                let inside = |tag: &str| {
                    stack.len() >= 2 && stack[stack.len() - 2] == "LineString" && stack[stack.len() - 1] == tag
                };
                if inside("altitudeMode") {
                    mode = v;
                } else if inside("coordinates") {
                    coords.push_str(&v);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let points = coords
        .split_whitespace()
        .map(|c| {
            let v: Vec<f64> = c.split(',').map(|x| x.parse().expect("number")).collect();
            assert_eq!(v.len(), 3, "lon,lat,alt");
            (v[0], v[1], v[2])
        })
        .collect();
    (mode, points)
}

#[test]
fn without_terrain_the_exports_say_the_ground_is_unknown_and_the_terrain_frame_is_refused() {
    let s = no_terrain();
    assert!(s.plans_altitude() && s.terrain.is_none());
    let r = common::plan(&s, Method::ThroughOut);
    let o = ExportOptions::default();
    let e = export(&s, &r, ExportFormat::QgcPlan, &o).expect("export");
    assert!(e.notes.iter().any(|n| n.contains("has no terrain") && n.contains("unknown")), "{:?}", e.notes);
    let plan = json(&e.text);
    assert_eq!(plan["mission"]["plannedHomePosition"][2].as_f64(), Some(o.home_altitude_m));
    for (it, p) in items(&plan).iter().zip(waypoints(&plan)) {
        assert_eq!(it["frame"], 0);
        let (flown, _) = sampled_altitude(&s, &r, p.0, p.1);
        assert!((p.2 - flown).abs() < 0.5);
    }
    for format in [ExportFormat::Kml, ExportFormat::GeoJson, ExportFormat::Csv] {
        let e = export(&s, &r, format, &o).expect("export");
        assert!(e.notes.iter().any(|n| n.contains("has no terrain")), "{format:?}: {:?}", e.notes);
    }
    let terrain = ExportOptions { altitude_frame: AltitudeFrame::Terrain, ..ExportOptions::default() };
    match export(&s, &r, ExportFormat::QgcPlan, &terrain) {
        Err(ExportError::Option(m)) => {
            assert!(m.contains("--altitude-frame terrain") && m.contains("no terrain"), "{m}")
        }
        other => panic!("expected a refusal, got {:?}", other.map(|e| e.notes)),
    }
    // the other formats have no frame to choose: they export
    assert!(export(&s, &r, ExportFormat::Kml, &terrain).is_ok());
}

#[test]
fn cli_refuses_the_terrain_frame_without_terrain_before_planning() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, LOW_CEILING.replace("[terrain]\nfile = \"scenarios/terrain/low-ceiling.tif\"\n", ""))
        .expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .arg("plan")
        .arg(&scene)
        .arg("--export")
        .arg(dir.path().join("m.plan"))
        .args(["--altitude-frame", "terrain", "--out"])
        .arg(dir.path().join("r.json"))
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--altitude-frame terrain") && err.contains("no terrain"), "{err}");
    assert!(!dir.path().join("r.json").exists() && !dir.path().join("m.plan").exists(), "nothing written");
    let help =
        std::process::Command::new(env!("CARGO_BIN_EXE_uavplan")).args(["plan", "--help"]).output().expect("run");
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("--altitude-frame") && help.contains("MAV_FRAME_GLOBAL_TERRAIN_ALT"), "{help}");
}

#[test]
fn a_radar_is_no_geofence_and_its_sight_of_the_legs_is_reported() {
    let s = common::scene(RADAR);
    let r = common::plan(&s, Method::ThroughOut);
    let seen_km = r.radar_sight.first().expect("a radar").seen_km;
    let e = export(&s, &r, ExportFormat::QgcPlan, &ExportOptions::default()).expect("export");
    let plan = json(&e.text);
    assert_eq!(plan["geoFence"]["circles"].as_array().map(Vec::len), Some(0));
    assert_eq!(plan["geoFence"]["polygons"].as_array().map(Vec::len), Some(0));
    assert!(e.notes.iter().any(|n| n.contains("radar(s) 0 left out of the geofence")), "{:?}", e.notes);
    let note = e.notes.iter().find(|n| n.starts_with("radar 0:")).expect("a sight note");
    // the flown path's sight measured by the export agrees with the result's
    let path_km: f64 = note
        .split(" km of the flown path")
        .next()
        .and_then(|h| h.rsplit(' ').next())
        .and_then(|v| v.parse().ok())
        .expect("a length");
    assert!((path_km - seen_km).abs() <= 0.05 * seen_km.max(1.0), "{path_km} vs the result's {seen_km}: {note}");
    // the KML and GeoJSON draw its range, with its band
    let g = json(&text(&s, &r, ExportFormat::GeoJson, &ExportOptions::default()));
    let radar = g["features"].as_array().expect("features").iter().find(|f| f["properties"]["kind"] == "radar");
    assert!(radar.is_some());
}

/// A scene over steep synthetic hills written as a GeoTIFF (EPSG:4326, Float32) in `dir`:
/// ridges 6 km apart across the way, 500 m from valley to crest, steeper than the vehicle
/// climbs. The start is high enough to clear the first crest (from the default start, on the
/// ground plus the clearance, no climb within the limits clears it).
fn hills(dir: &std::path::Path) -> Scenario {
    use uavplan::geo::{LocalFrame, OriginSource};
    use uavplan::geometry::{Aabb, Vec2};
    let origin = GeoPoint::new(46.5, 9.0);
    let frame = LocalFrame::new(origin, OriginSource::Scenario);
    let region = Aabb::from_corners(Vec2::new(-15_000.0, -25_000.0), Vec2::new(75_000.0, 25_000.0));
    let dem = uavplan::terrain::synth::dem_from_fn(&frame, &region, 100.0, |p| {
        let (x, y) = (p.x / 1000.0, p.y / 1000.0);
        600.0 + 250.0 * (std::f64::consts::TAU * x / 6.0).sin() + 40.0 * (0.3 * y).cos()
    });
    let file = std::io::BufWriter::new(std::fs::File::create(dir.join("hills.tif")).expect("create"));
    dem.write_geotiff(file, false).expect("write the DEM");
    let text = format!(
        r#"
name = "hills"
origin = {{ lat_deg = {}, lon_deg = {} }}
[terrain]
file = "{}"
[area]
min_km = [-5.0, -15.0]
max_km = [65.0, 15.0]
[start]
position_km = [0.0, 0.0]
heading_deg = 0.0
speed_kmh = 125.0
altitude_m = 1000.0
[goal]
center_km = [60.0, 0.0]
radius_km = 3.0
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
climb_mps = [-5.0, 5.0]
min_clearance_m = 100.0
ceiling_m = 3000.0
"#,
        origin.lat_deg,
        origin.lon_deg,
        dir.join("hills.tif").display()
    );
    common::scene(&text)
}

#[test]
fn legs_over_steep_hills_keep_the_clearance_at_every_spacing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = hills(dir.path());
    let r = common::plan(&s, Method::ThroughOut);
    let clearance = s.vertical.min_clearance_m;
    let flown_min = r.metrics.min_clearance_m.expect("terrain");
    let z: Vec<f64> = r.samples.iter().map(|p| p.altitude_m.expect("alt")).collect();
    let (lo, hi) = z.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(*v), a.1.max(*v)));
    println!("hills: the flown path from {lo:.0} to {hi:.0} m, least {flown_min:.1} m above the DEM");
    for frame in [AltitudeFrame::Amsl, AltitudeFrame::Terrain] {
        for spacing_km in [1.0, 5.0, 20.0] {
            let o =
                ExportOptions { waypoint_spacing_km: spacing_km, altitude_frame: frame, ..ExportOptions::default() };
            let e = export(&s, &r, ExportFormat::QgcPlan, &o).expect("export");
            let plan = json(&e.text);
            let points = leg_points(&s, &plan, frame == AltitudeFrame::Terrain);
            let least = points.iter().map(|p| p.2 - p.3).fold(f64::INFINITY, f64::min);
            let n = waypoints(&plan).len();
            println!("{frame:?} at {spacing_km} km: {n} waypoints, least {least:.1} m above the DEM");
            assert!(least >= clearance.min(flown_min) - GROUND_TOLERANCE_M, "{frame:?} {spacing_km} km: {least} m");
            assert!(!e.warnings.iter().any(|w| w.contains("leg")), "{:?}", e.warnings);
        }
    }
}

#[test]
fn a_result_whose_segments_carry_no_altitude_is_exported_at_its_samples_altitudes() {
    // a result file from a tool that writes the segments in the plane only
    let s = preset("ridge-pass");
    let mut r = common::plan(&s, Method::ThroughOut);
    for seg in &mut r.segments {
        seg.z_m = None;
    }
    let plan = json(&text(&s, &r, ExportFormat::QgcPlan, &ExportOptions::default()));
    for (lat, lon, alt) in waypoints(&plan) {
        let (flown, _) = sampled_altitude(&s, &r, lat, lon);
        assert!((alt - flown).abs() < 0.5, "waypoint at {alt} m, the samples {flown} m");
    }
}
