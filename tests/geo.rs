//! Geographic scenarios and exports: the projection agrees with geodesics, geographic and
//! polygon scenes plan with every method and pass `verify`, and every export reads back with
//! an independent parser (the `geojson` crate, `quick-xml`, `serde_json` against
//! QGroundControl's documented plan fields, the `csv` crate).

mod common;

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};
use uavplan::planner::Method;
use uavplan::report::PlanResult;
use uavplan::report::export::{EXPORT_TOLERANCE_M, ExportFormat, ExportOptions, Firmware, MissionEnd, export};
use uavplan::scenario::{self, Format, Scenario};

const BIN: &str = env!("CARGO_BIN_EXE_uavplan");
const METHODS: [Method; 3] = [Method::ThroughOut, Method::Detour, Method::CrossGaps];

fn wgs84() -> Geodesic {
    Geodesic::wgs84()
}

/// Geodesic distance, m.
fn geodesic_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    wgs84().inverse(a.0, a.1, b.0, b.1)
}

/// The sample positions of a result as (lat, lon).
fn latlon(r: &PlanResult) -> Vec<(f64, f64)> {
    r.samples.iter().map(|s| (s.lat_deg.expect("lat_deg"), s.lon_deg.expect("lon_deg"))).collect()
}

fn verified(s: &Scenario, method: Method) -> PlanResult {
    let r = common::plan(s, method);
    let rep = uavplan::verify::verify(s.file(), &r);
    let geo = uavplan::verify::verify_geo(s.frame(), &r);
    assert!(rep.ok() && geo.is_empty(), "{} {method:?}: {:?} {geo:?}", s.name, rep.violations);
    r
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN).args(args).current_dir(dir).env("RUST_BACKTRACE", "1").output().expect("run uavplan")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Whether `p` lies in the ring (both (lat, lon)), read as GeoJSON and the autopilots' fences
/// read a polygon: straight edges in longitude and latitude (crossing number).
fn in_latlon_ring(ring: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut c = false;
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1) {
            c = !c;
        }
    }
    c
}

// --- the projection -------------------------------------------------------------------

/// A 150 km mission: start, goal and threats in lat/lon, the origin 40 km off the start so
/// that the start is not the projection's exact point.
fn long_mission() -> (String, (f64, f64), (f64, f64)) {
    let g = wgs84();
    let start = (52.0, 1.0);
    let (glat, glon): (f64, f64) = g.direct(start.0, start.1, 70.0, 150_000.0);
    let (olat, olon): (f64, f64) = g.direct(start.0, start.1, 160.0, 40_000.0);
    let (t1lat, t1lon): (f64, f64) = g.direct(start.0, start.1, 60.0, 60_000.0);
    let (t2lat, t2lon): (f64, f64) = g.direct(start.0, start.1, 75.0, 110_000.0);
    let text = format!(
        r#"{{"name": "long", "origin": {{"lat_deg": {olat}, "lon_deg": {olon}}},
  "area": {{"min": {{"lat_deg": 51.0, "lon_deg": 0.0}}, "max": {{"lat_deg": 53.5, "lon_deg": 4.0}}}},
  "start": {{"position": {{"lat_deg": {}, "lon_deg": {}}}, "heading_deg": 20, "speed_kmh": 125}},
  "goal": {{"center": {{"lat_deg": {glat}, "lon_deg": {glon}}}, "radius_km": 3}},
  "vehicle": {{"speed_kmh": [100, 150], "accel_mps2": [-5, 5]}},
  "threats": [
    {{"kind": "circle", "center": {{"lat_deg": {t1lat}, "lon_deg": {t1lon}}}, "radius_km": 8}},
    {{"kind": "sector", "center": {{"lat_deg": {t2lat}, "lon_deg": {t2lon}}}, "radius_km": 10, "axis_deg": 200, "span_deg": 90}}
  ]}}"#,
        start.0, start.1
    );
    (text, start, (glat, glon))
}

#[test]
fn planar_distances_agree_with_geodesics_within_a_tenth_of_a_percent_over_150_km() {
    let (text, start, goal) = long_mission();
    let s = scenario::from_str(&text, Format::Json).expect("valid");
    // the scenario's points: every planar distance against the geodesic one between the
    // positions as written
    let doc: Value = serde_json::from_str(&text).expect("json");
    let written = |v: &Value| (v["lat_deg"].as_f64().expect("lat"), v["lon_deg"].as_f64().expect("lon"));
    let geo_points =
        [written(&doc["start"]["position"]), written(&doc["goal"]["center"]), written(&doc["threats"][0]["center"])];
    let field = s.static_field();
    let uavplan::threat::Shape::Circle(c) = field.shape(0) else { panic!("threat 0 is a circle") };
    let planar = [s.start.position_m, s.goal.center_m, c.center_m()];
    for i in 0..3 {
        for j in i + 1..3 {
            let g = geodesic_m(geo_points[i], geo_points[j]);
            let p = planar[i].distance(planar[j]);
            assert!((p - g).abs() <= 1e-3 * g, "points {i}, {j}: planar {p:.1} m, geodesic {g:.1} m");
        }
    }
    let straight = geodesic_m(start, goal);
    assert!((straight - 150_000.0).abs() < 1e-3);

    for method in METHODS {
        let r = verified(&s, method);
        assert!(r.reached_goal, "{method:?}");
        // the flown length against the geodesic length of the sampled path in lat/lon
        let pts = latlon(&r);
        let geodesic_km: f64 = pts.windows(2).map(|w| geodesic_m(w[0], w[1])).sum::<f64>() / 1000.0;
        let rel = (r.metrics.length_km - geodesic_km).abs() / geodesic_km;
        println!("{method:?}: length {:.4} km, geodesic {geodesic_km:.4} km, relative {rel:.2e}", r.metrics.length_km);
        assert!(rel < 1e-3, "{method:?}: metrics {} km, geodesic {geodesic_km} km", r.metrics.length_km);
        // no shorter than the straight way to the arrival circle's edge
        assert!(r.metrics.length_km >= 0.999 * (straight - 3_000.0) / 1000.0);
        // the path starts at the start as written and ends within the arrival circle
        let first = pts.first().copied().expect("samples");
        assert!(geodesic_m(first, start) < 1.0, "first sample {first:?}");
        let last = pts.last().copied().expect("samples");
        assert!(geodesic_m(last, goal) <= 3_000.0 * 1.001, "last sample {last:?}");
        let o = r.origin.as_ref().expect("origin");
        assert_eq!(o.source, "scenario");
    }
}

// --- the real-place preset and its GeoJSON ---------------------------------------------

/// The shipped GeoJSON, read with the `geojson` crate.
fn shipped_geojson() -> geojson::FeatureCollection {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/highlands.geojson"))
        .expect("read scenarios/highlands.geojson");
    text.parse().expect("GeoJSON")
}

fn preset(name: &str) -> Scenario {
    scenario::preset(name).expect("preset").load().expect("valid preset")
}

#[test]
fn the_highlands_preset_is_the_import_of_its_geojson() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/highlands.geojson")).expect("read");
    let settings = scenario::ImportSettings {
        name: "highlands".into(),
        description: None,
        start: uavplan::geo::GeoPoint::new(57.596, -4.428),
        goal: uavplan::geo::GeoPoint::new(56.396, -3.437),
        goal_radius_km: 5.0,
        heading_deg: None,
        speed_kmh: 125.0,
        speed_range_kmh: [100.0, 150.0],
    };
    let imported = scenario::from_str(&scenario::geojson_scenario(&text, &settings).expect("import"), Format::Json)
        .expect("valid import");
    let shipped = preset("highlands");
    let (a, b) = (imported.file(), shipped.file());
    assert_eq!(a.threats.len(), b.threats.len());
    assert_eq!(a.area, b.area);
    assert!((a.start.heading_deg - b.start.heading_deg).abs() < 0.01);
    assert_eq!(imported.static_field().len(), shipped.static_field().len());
    for (x, y) in a.threats.iter().zip(&b.threats) {
        let (x, y) = (serde_json::to_value(x).expect("encode"), serde_json::to_value(y).expect("encode"));
        assert_eq!(x, y);
    }
    // the mission is about 150 km, geodesically
    let d = geodesic_m((57.596, -4.428), (56.396, -3.437));
    assert!((140_000.0..160_000.0).contains(&d), "{d}");
}

/// Checks a GeoJSON export against the result and, for polygon threats, the positions
/// written in `source` (the shipped GeoJSON) when given.
fn check_geojson(text: &str, s: &Scenario, r: &PlanResult, source: Option<&geojson::FeatureCollection>) {
    let fc: geojson::FeatureCollection = text.parse().expect("the export is GeoJSON");
    let role = |f: &geojson::Feature| f.property("role").and_then(Value::as_str).map(str::to_string);
    let path = fc.features.iter().find(|f| role(f).as_deref() == Some("path")).expect("path feature");
    let Some(geojson::GeometryValue::LineString { coordinates }) = path.geometry.as_ref().map(|g| g.value.clone())
    else {
        panic!("the path is a LineString")
    };
    assert_eq!(coordinates.len(), r.samples.len());
    for (c, smp) in coordinates.iter().zip(&r.samples) {
        // RFC 7946: longitude first
        assert!((c[0] - smp.lon_deg.expect("lon")).abs() < 1e-9 && (c[1] - smp.lat_deg.expect("lat")).abs() < 1e-9);
    }
    let threats: Vec<&geojson::Feature> = fc.features.iter().filter(|f| role(f).as_deref() == Some("threat")).collect();
    assert_eq!(threats.len(), s.threats.len());
    for f in &fc.features {
        if let Some(geojson::GeometryValue::Polygon { coordinates }) = f.geometry.as_ref().map(|g| &g.value) {
            let ring = &coordinates[0];
            assert_eq!(ring.first(), ring.last(), "rings are closed");
            // right-hand rule: exterior rings counter-clockwise in (lon, lat)
            let area: f64 = ring.windows(2).map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1]).sum();
            assert!(area > 0.0, "ring of {:?} is clockwise", f.properties);
        }
    }
    if let Some(src) = source {
        let polys = |fs: &[&geojson::Feature]| -> Vec<Vec<Vec<f64>>> {
            fs.iter()
                .filter_map(|f| match f.geometry.as_ref().map(|g| &g.value) {
                    Some(geojson::GeometryValue::Polygon { coordinates })
                        if f.property("kind").and_then(Value::as_str).is_none_or(|k| k == "polygon") =>
                    {
                        Some(coordinates[0].iter().map(|p| p.as_slice().to_vec()).collect())
                    }
                    _ => None,
                })
                .collect()
        };
        let written = polys(&src.features.iter().collect::<Vec<_>>());
        let exported = polys(&threats);
        assert_eq!(written.len(), exported.len());
        for (w, e) in written.iter().zip(&exported) {
            // every vertex as written lies inside the exported outline (drawn 2 m outside
            // the threat, its edges densified), and within the stated tolerance of one of
            // its vertices
            let ring: Vec<(f64, f64)> = e.iter().map(|p| (p[1], p[0])).collect();
            for v in &w[..w.len() - 1] {
                assert!(in_latlon_ring(&ring, (v[1], v[0])), "vertex {v:?} outside its exported outline");
                let near = ring.iter().map(|q| geodesic_m(*q, (v[1], v[0]))).fold(f64::INFINITY, f64::min);
                assert!(near <= EXPORT_TOLERANCE_M, "vertex {v:?}: nearest exported vertex {near} m away");
            }
        }
    }
}

/// Checks a KML export with `quick-xml`'s reader: the KML 2.2 namespace, one placemark per
/// threat plus the path, start, arrival circle (and fence), and the path's coordinates at
/// `amsl_m` above mean sea level (`absolute`, not tessellated: the `.plan`'s height).
fn check_kml(text: &str, s: &Scenario, r: &PlanResult, amsl_m: f64) {
    use quick_xml::Reader;
    use quick_xml::events::Event;
    let mut reader = Reader::from_str(text);
    let mut placemarks = 0;
    let mut stack: Vec<String> = Vec::new();
    let mut path_coords: Option<String> = None;
    let mut path_altitude_mode: Option<String> = None;
    let mut path_tessellate = false;
    let mut namespace = None;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                if name == "kml" {
                    namespace = e
                        .try_get_attribute("xmlns")
                        .expect("attribute")
                        .map(|a| String::from_utf8_lossy(&a.value).into_owned());
                }
                if name == "Placemark" {
                    placemarks += 1;
                }
                stack.push(name);
            }
            Event::End(_) => {
                stack.pop();
            }
            Event::Text(t) => {
                let inside = |tags: &[&str]| stack.len() >= tags.len() && stack[stack.len() - tags.len()..] == *tags;
                if inside(&["LineString", "coordinates"]) {
                    path_coords = Some(t.decode().expect("text").into_owned());
                }
                if inside(&["LineString", "altitudeMode"]) {
                    path_altitude_mode = Some(t.decode().expect("text").into_owned());
                }
                if inside(&["LineString", "tessellate"]) {
                    path_tessellate = true;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(namespace.as_deref(), Some("http://www.opengis.net/kml/2.2"));
    // an elevated path: absolute altitude above mean sea level, not clamped to the ground
    assert_eq!(path_altitude_mode.as_deref(), Some("absolute"));
    assert!(!path_tessellate, "tessellate applies to lines on the ground only");
    assert_eq!(placemarks, s.threats.len() + 3 + usize::from(s.fence.is_some()));
    let coords: Vec<Vec<f64>> = path_coords
        .expect("a LineString")
        .split_whitespace()
        .map(|t| t.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert_eq!(coords.len(), r.samples.len());
    for (c, smp) in coords.iter().zip(&r.samples) {
        assert_eq!(c.len(), 3);
        assert!((c[0] - smp.lon_deg.expect("lon")).abs() < 1e-9 && (c[1] - smp.lat_deg.expect("lat")).abs() < 1e-9);
        assert!((c[2] - amsl_m).abs() < 1e-9);
    }
}

/// Checks a `.plan` export against QGroundControl's documented plan format.
fn check_plan(text: &str, s: &Scenario, r: &PlanResult, o: &ExportOptions) {
    let v: Value = serde_json::from_str(text).expect("JSON");
    assert_eq!(v["fileType"], "Plan");
    assert_eq!(v["version"], 1);
    assert!(v["groundStation"].is_string());
    let m = &v["mission"];
    assert_eq!(m["version"], 2);
    for k in ["firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"] {
        assert!(m[k].is_number(), "mission.{k}");
    }
    assert_eq!(m["plannedHomePosition"].as_array().map(Vec::len), Some(3));
    // MAV_AUTOPILOT codes, from the MAVLink common message set
    let autopilot = match o.firmware {
        Firmware::Px4 => 12,
        Firmware::Ardupilot => 3,
    };
    assert_eq!(m["firmwareType"].as_u64(), Some(autopilot));
    assert_eq!(m["plannedHomePosition"][2].as_f64(), Some(o.home_altitude_m));
    let all_items = m["items"].as_array().expect("items");
    for (k, it) in all_items.iter().enumerate() {
        assert_eq!(it["doJumpId"], k + 1);
    }
    // the waypoints, then the mission's end: a loiter with a radius (MAV_CMD_NAV_LOITER_UNLIM)
    let n_wp = all_items.iter().take_while(|it| it["command"] == 16).count();
    let items = &all_items[..n_wp];
    assert!(items.len() >= 2);
    let end = &all_items[n_wp..];
    assert_eq!(end.len(), 1, "one end item");
    assert_eq!(end[0]["command"], 17, "MAV_CMD_NAV_LOITER_UNLIM");
    assert_eq!(end[0]["frame"], 3);
    assert!(end[0]["params"][2].as_f64().expect("radius") > 0.0);
    let mut previous: Option<(f64, f64, usize)> = None;
    // distance flown to each sample, and the longest step between samples, km
    let mut flown_km = vec![0.0];
    for w in r.samples.windows(2) {
        flown_km.push(flown_km[flown_km.len() - 1] + (w[1].x_km - w[0].x_km).hypot(w[1].y_km - w[0].y_km));
    }
    let step_km = flown_km.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let samples = latlon(r);
    for (k, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["command"], 16, "MAV_CMD_NAV_WAYPOINT");
        assert_eq!(it["frame"], 3, "MAV_FRAME_GLOBAL_RELATIVE_ALT");
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["doJumpId"], k + 1);
        assert_eq!(it["AltitudeMode"], 1);
        assert!(it["AMSLAltAboveTerrain"].is_null());
        assert_eq!(it["Altitude"].as_f64(), Some(o.altitude_m));
        let p = it["params"].as_array().expect("params");
        assert_eq!(p.len(), 7);
        assert!(p[3].is_null());
        assert_eq!(p[6].as_f64(), Some(o.altitude_m));
        let here = (p[4].as_f64().expect("lat"), p[5].as_f64().expect("lon"));
        // the sample the waypoint sits on, searching on from the previous waypoint's
        let from = previous.map_or(0, |p| p.2);
        let at = (from..samples.len())
            .min_by(|a, b| geodesic_m(samples[*a], here).total_cmp(&geodesic_m(samples[*b], here)))
            .expect("samples");
        assert!(geodesic_m(samples[at], here) <= 1000.0 * step_km, "waypoint {k} is off the path");
        if let Some(prev) = previous {
            // waypoints along the path, the spacing apart in distance flown (the last may be
            // closer), and no farther apart in a straight line than along the path
            let d_km = geodesic_m((prev.0, prev.1), here) / 1000.0;
            let along_km = flown_km[at] - flown_km[prev.2];
            assert!(d_km <= along_km + 2.0 * step_km, "waypoint {k}: {d_km} km apart, {along_km} km flown");
            // at most the spacing apart (closer where a leg must be, see plan_legs_*)
            assert!(along_km <= o.waypoint_spacing_km + 2.0 * step_km, "waypoint {k}: {along_km} km flown");
        }
        previous = Some((here.0, here.1, at));
    }
    let first = items[0]["params"].as_array().expect("params");
    let start = samples[0];
    assert!(geodesic_m(start, (first[4].as_f64().expect("lat"), first[5].as_f64().expect("lon"))) < 1.0);
    let fence = &v["geoFence"];
    assert_eq!(fence["version"], 2);
    let circles = fence["circles"].as_array().expect("circles");
    let polygons = fence["polygons"].as_array().expect("polygons");
    let field = s.static_field();
    let n_circles = (0..field.len()).filter(|&k| field.shape(k).kind_name() == "circle").count();
    assert_eq!(circles.len(), n_circles);
    assert_eq!(polygons.len(), field.len() - n_circles + usize::from(s.fence.is_some()));
    for c in circles {
        assert_eq!(c["inclusion"], false);
        assert_eq!(c["version"], 1);
        assert_eq!(c["circle"]["center"].as_array().map(Vec::len), Some(2));
        assert!(c["circle"]["radius"].as_f64().expect("radius") > 0.0);
    }
    for p in polygons {
        assert_eq!(p["version"], 1);
        assert!(p["inclusion"].is_boolean());
        let ring = p["polygon"].as_array().expect("polygon");
        assert!(ring.len() >= 3);
        assert!(
            ring.iter().all(|q| q
                .as_array()
                .is_some_and(|q| q.len() == 2 && q[0].as_f64().is_some_and(|lat| lat.abs() <= 90.0)))
        );
    }
    assert_eq!(v["rallyPoints"]["version"], 2);
    assert_eq!(v["rallyPoints"]["points"].as_array().map(Vec::len), Some(0));
}

/// Checks a CSV export with the `csv` crate.
fn check_csv(text: &str, r: &PlanResult, level_amsl_m: f64) {
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rd.headers().expect("header").iter().map(str::to_string).collect();
    // the columns the format started with, then the altitudes (issue 14)
    assert_eq!(
        header,
        [
            "t_s",
            "x_km",
            "y_km",
            "lat_deg",
            "lon_deg",
            "speed_kmh",
            "heading_deg",
            "course_deg",
            "altitude_m",
            "ground_m"
        ]
    );
    let rows: Vec<csv::StringRecord> = rd.records().map(|x| x.expect("row")).collect();
    assert_eq!(rows.len(), r.samples.len());
    for (row, s) in rows.iter().zip(&r.samples) {
        let f = |k: usize| row[k].parse::<f64>().expect("number");
        assert!((f(0) - s.t_s).abs() < 1e-3);
        assert!((f(1) - s.x_km).abs() < 1e-6 && (f(2) - s.y_km).abs() < 1e-6);
        assert!((f(3) - s.lat_deg.expect("lat")).abs() < 1e-7 && (f(4) - s.lon_deg.expect("lon")).abs() < 1e-7);
        assert!((0.0..360.0).contains(&f(7)));
        // planned in the plane: the height the .plan and the KML fly, over unknown ground
        assert!((f(8) - level_amsl_m).abs() < 1e-3, "altitude_m {}", f(8));
        assert!(row[9].is_empty(), "no terrain, no ground_m");
    }
}

/// Exports `r` to every format and reads each back.
fn check_exports(s: &Scenario, r: &PlanResult, source: Option<&geojson::FeatureCollection>) {
    let o = ExportOptions {
        waypoint_spacing_km: 2.0,
        altitude_m: 120.0,
        home_altitude_m: 45.0,
        firmware: Firmware::Ardupilot,
        mission_end: MissionEnd::Loiter,
        ..ExportOptions::default()
    };
    let text = |f| export(s, r, f, &o).expect("export").text;
    check_geojson(&text(ExportFormat::GeoJson), s, r, source);
    check_kml(&text(ExportFormat::Kml), s, r, o.home_altitude_m + o.altitude_m);
    check_plan(&text(ExportFormat::QgcPlan), s, r, &o);
    check_csv(&text(ExportFormat::Csv), r, o.home_altitude_m + o.altitude_m);
}

#[test]
fn the_highlands_preset_plans_with_every_method_verifies_and_exports_to_every_format() {
    let s = preset("highlands");
    let source = shipped_geojson();
    for method in METHODS {
        let r = verified(&s, method);
        assert!(r.reached_goal, "{method:?}");
        println!(
            "highlands {method:?}: L {:.2} km, E {:.3} km, flight {:.0} s",
            r.metrics.length_km, r.metrics.exposure_km, r.metrics.flight_time_s
        );
        check_exports(&s, &r, Some(&source));
    }
}

#[test]
fn a_sector_exports_as_a_polygon_that_contains_it() {
    // the sector of the long mission, in the plane: every point of its arc lies inside the
    // exported fence polygon
    let (text, _, _) = long_mission();
    let s = scenario::from_str(&text, Format::Json).expect("valid");
    let r = common::plan(&s, Method::Detour);
    let plan: Value =
        serde_json::from_str(&export(&s, &r, ExportFormat::QgcPlan, &ExportOptions::default()).expect("export").text)
            .expect("json");
    let ring: Vec<(f64, f64)> = plan["geoFence"]["polygons"][0]["polygon"]
        .as_array()
        .expect("polygon")
        .iter()
        .map(|p| (p[0].as_f64().expect("lat"), p[1].as_f64().expect("lon")))
        .collect();
    let field = s.static_field();
    let uavplan::threat::Shape::Sector(sec) = field.shape(1) else { panic!("threat 1 is a sector") };
    let inside = |p: (f64, f64)| {
        // ray casting in (lon, lat): fine at this size
        let mut c = false;
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            if (a.0 > p.0) != (b.0 > p.0) && p.1 < a.1 + (p.0 - a.0) * (b.1 - a.1) / (b.0 - a.0) {
                c = !c;
            }
        }
        c
    };
    let axis = sec.axis_rad();
    let span = sec.span_rad();
    for k in 0..=40 {
        // just inside the arc and the two edges
        let a = axis - 0.495 * span + 0.99 * span * f64::from(k) / 40.0;
        let p = sec.center_m() + uavplan::geometry::Vec2::new(a.cos(), a.sin()) * (0.999 * sec.radius_m());
        assert!(sec.contains(p));
        let g = s.frame().to_geo(p);
        assert!(inside((g.lat_deg, g.lon_deg)), "arc point at {}° is outside the exported polygon", a.to_degrees());
    }
}

// --- polygon scenes ---------------------------------------------------------------------

fn polygon_scene(vertices: &str) -> Scenario {
    common::paper_scene(
        [100.0, 0.0],
        5.0,
        0.0,
        10.0,
        &format!("[[threats]]\nkind = \"polygon\"\nvertices_km = {vertices}\n"),
    )
}

#[test]
fn convex_and_non_convex_polygon_scenes_plan_with_every_method_verify_and_export() {
    let convex = polygon_scene("[[40.0, -15.0], [60.0, -12.0], [62.0, 14.0], [45.0, 18.0]]");
    // a U opening towards the start: its pocket is a trap for a planner that only looks ahead
    let pocket = polygon_scene(
        "[[30.0, -20.0], [60.0, -20.0], [60.0, 20.0], [30.0, 20.0], [30.0, 12.0], [52.0, 12.0], [52.0, -12.0], [30.0, -12.0]]",
    );
    for s in [convex, pocket] {
        let field = s.static_field();
        // the straight line really crosses the polygon
        assert!(field.shape(0).inside_length_m(s.start.position_m, s.goal.center_m) > 1000.0);
        for method in METHODS {
            let r = verified(&s, method);
            assert!(r.reached_goal, "{method:?}");
            assert!(r.metrics.exposure_km < 1e-6, "{method:?} enters the polygon: {}", r.metrics.exposure_km);
            // km scene without an origin: placed at the default, and the notes say so
            assert_eq!(r.origin.as_ref().map(|o| o.source.as_str()), Some("default"));
            let e = export(&s, &r, ExportFormat::GeoJson, &ExportOptions::default()).expect("export");
            assert!(e.notes.iter().any(|n| n.contains("default")), "{:?}", e.notes);
            check_exports(&s, &r, None);
        }
    }
}

// --- command line ------------------------------------------------------------------------

#[test]
fn cli_plans_exports_and_verifies_a_geographic_scene_with_an_origin_override() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let out = run(
        d,
        &[
            "plan",
            "highlands",
            "--origin",
            "57.0,-4.0",
            "--out",
            "r.json",
            "--export",
            "p.geojson",
            "--export",
            "p.kml",
            "--export",
            "p.plan",
            "--export",
            "p.csv",
            "--waypoint-spacing-km",
            "3",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("origin:") && stdout.contains("--origin"), "{stdout}");
    for f in ["r.json", "p.geojson", "p.kml", "p.plan", "p.csv"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let r: PlanResult = serde_json::from_slice(&std::fs::read(d.join("r.json")).expect("read")).expect("result");
    assert_eq!(r.origin.as_ref().map(|o| o.source.as_str()), Some("option"));
    // the start as written in the preset, whatever the plane
    assert!(geodesic_m(latlon(&r)[0], (57.596, -4.428)) < 1.0);
    let v = run(d, &["verify", "highlands", "r.json"]);
    assert!(v.status.success(), "{}{}", String::from_utf8_lossy(&v.stdout), stderr(&v));
}

#[test]
fn cli_exports_a_km_scene_at_the_default_origin_and_says_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["plan", "static-1", "--method", "detour", "--export", "p.geojson"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("no origin") && stdout.contains("default"), "{stdout}");
    let fc: geojson::FeatureCollection =
        std::fs::read_to_string(dir.path().join("p.geojson")).expect("read").parse().expect("GeoJSON");
    assert!(!fc.features.is_empty());
}

#[test]
fn cli_refuses_an_unknown_export_format_and_an_export_over_the_input_before_planning() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let out = run(d, &["plan", "static-1", "--export", "p.gpx"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("--export p.gpx: unknown format"), "{}", stderr(&out));
    std::fs::write(d.join("s.geojson"), "{}").expect("write");
    let toml = run(d, &["scenario", "show", "static-1"]);
    std::fs::write(d.join("s.csv"), &toml.stdout).expect("write");
    // a scenario named s.csv, exported over itself
    let out = run(d, &["plan", "s.csv", "--export", "s.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("refusing to write output over the input"), "{}", stderr(&out));
    assert_eq!(std::fs::read(d.join("s.csv")).expect("read"), toml.stdout);
    for (flag, value, message) in [
        ("--waypoint-spacing-km", "0", "--waypoint-spacing-km: must be in [0.01, 1000], got 0"),
        ("--altitude-m", "1e9", "--altitude-m: must be in [-500, 20000], got 1000000000"),
        ("--home-altitude-m", "NaN", "--home-altitude-m: must be in [-500, 9000], got NaN"),
        ("--home-altitude-m", "9001", "--home-altitude-m: must be in [-500, 9000], got 9001"),
    ] {
        let out = run(d, &["plan", "static-1", "--export", "a.plan", flag, value]);
        assert_eq!(out.status.code(), Some(1), "{flag} {value}");
        assert!(stderr(&out).contains(message), "{}", stderr(&out));
        assert!(!d.join("a.plan").exists());
    }
    let out = run(d, &["plan", "static-1", "--export", "a.plan", "--firmware", "betaflight"]);
    assert_eq!(out.status.code(), Some(2), "clap's usage error");
    assert!(stderr(&out).contains("--firmware") && stderr(&out).contains("ardupilot"), "{}", stderr(&out));
    assert!(!d.join("a.plan").exists());
}

#[test]
fn cli_writes_the_plan_for_the_chosen_autopilot_and_home_altitude() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let read = |name: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(name)).expect("read")).expect("JSON")
    };
    let out = run(d, &["plan", "highlands", "--method", "detour", "--export", "px4.plan"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let px4 = read("px4.plan");
    assert_eq!(px4["mission"]["firmwareType"], 12, "MAV_AUTOPILOT_PX4 by default");
    assert_eq!(px4["mission"]["plannedHomePosition"][2].as_f64(), Some(0.0));
    let args = ["plan", "highlands", "--method", "detour", "--export", "ap.plan"];
    let out = run(d, &[&args[..], &["--firmware", "ardupilot", "--home-altitude-m", "312.5"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let ap = read("ap.plan");
    assert_eq!(ap["mission"]["firmwareType"], 3, "MAV_AUTOPILOT_ARDUPILOTMEGA");
    assert_eq!(ap["mission"]["vehicleType"], 1, "still a fixed wing");
    assert_eq!(ap["mission"]["plannedHomePosition"][2].as_f64(), Some(312.5));
    // the home is the start either way, and the waypoints stay relative to it
    assert_eq!(ap["mission"]["plannedHomePosition"][0], px4["mission"]["plannedHomePosition"][0]);
    assert_eq!(ap["mission"]["items"], px4["mission"]["items"]);
}

#[test]
fn cli_imports_geojson_into_a_scenario_that_plans() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/highlands.geojson");
    let out = run(d, &["import", "geojson", src, "--start", "57.596,-4.428", "--goal", "56.396,-3.437"]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::write(d.join("imported.json"), &out.stdout).expect("write");
    let s = scenario::from_path(&d.join("imported.json")).expect("valid scenario");
    assert_eq!(s.static_field().len(), 4);
    assert_eq!(s.name, "highlands");
    let plan = run(d, &["plan", "imported.json", "--method", "cross-gaps", "--out", "r.json"]);
    assert!(plan.status.success(), "{}", stderr(&plan));
}

/// Runs `import geojson` on `doc` and returns the failed run's stderr.
fn import_refused(doc: &str) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("z.geojson"), doc).expect("write");
    let out = run(dir.path(), &["import", "geojson", "z.geojson", "--start", "50,1", "--goal", "50.5,1.5"]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(out.stdout.is_empty());
    e
}

#[test]
fn bad_geojson_features_are_refused_naming_the_feature() {
    let circle = r#"{"type": "Feature", "properties": {"radius_m": 2000}, "geometry": {"type": "Point", "coordinates": [1.2, 50.2]}}"#;
    let collection = |second: &str| format!(r#"{{"type": "FeatureCollection", "features": [{circle}, {second}]}}"#);
    let e = import_refused(&collection(
        r#"{"type": "Feature", "id": "L7", "properties": {"name": "road"}, "geometry": {"type": "LineString", "coordinates": [[1, 50], [2, 51]]}}"#,
    ));
    assert!(
        e.contains("feature 1 (id \"L7\", name \"road\")") && e.contains("LineString features are not supported"),
        "{e}"
    );
    let e = import_refused(&collection(
        r#"{"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [1, 50]}}"#,
    ));
    assert!(e.contains("feature 1:") && e.contains("radius_m"), "{e}");
    let e = import_refused(&collection(
        r#"{"type": "Feature", "properties": {"radius_m": 1000, "axis_deg": 10}, "geometry": {"type": "Point", "coordinates": [1, 50]}}"#,
    ));
    assert!(e.contains("needs both `axis_deg` and `span_deg`"), "{e}");
    let e = import_refused(&collection(
        r#"{"type": "Feature", "id": 3, "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[1,50],[1.1,50],[1.1,50.1],[1,50]], [[1.02,50.02],[1.05,50.02],[1.05,50.05],[1.02,50.02]]]}}"#,
    ));
    assert!(e.contains("feature 1 (id 3)") && e.contains("hole"), "{e}");
    let e = import_refused(&collection(
        r#"{"type": "Feature", "properties": {"name": "bow"}, "geometry": {"type": "Polygon", "coordinates": [[[1,50],[1.1,50.1],[1.1,50],[1,50.1],[1,50]]]}}"#,
    ));
    assert!(e.contains("polygon is not simple") && e.contains("feature 1 (name \"bow\")"), "{e}");
    let e = import_refused(&collection(
        r#"{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[1,95],[1.1,50],[1.1,50.1],[1,95]]]}}"#,
    ));
    assert!(e.contains("feature 1") && e.contains("lat_deg must be in [-90, 90], got 95"), "{e}");
    let e = import_refused(r#"{"type": "Topology"}"#);
    assert!(e.contains("not a GeoJSON document"), "{e}");
    let e = import_refused(r#"{"type": "FeatureCollection", "features": []}"#);
    assert!(e.contains("holds no Polygon"), "{e}");
}

#[test]
fn scenario_show_prints_a_geographic_scenario_as_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(dir.path(), &["scenario", "show", "highlands", "--format", "json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["start"]["position"]["lat_deg"], 57.596);
    assert!(v["origin"].is_object());
    // and it reads back as the same scenario
    let back = scenario::from_str(&String::from_utf8_lossy(&out.stdout), Format::Json).expect("valid");
    assert_eq!(back.file(), preset("highlands").file());
}

#[test]
fn plots_of_a_geographic_scene_carry_a_latitude_longitude_grid_and_km_scenes_none() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let out = run(d, &["plan", "highlands", "--method", "detour", "--plot", "geo.svg"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(d.join("geo.svg")).expect("read");
    // the preset spans 56.40–57.60° N and 3.44–4.43° W: half-degree lines
    for label in ["56.5°N", "57.0°N", "57.5°N", "3.5°W", "4.0°W"] {
        assert!(svg.contains(label), "{label} missing");
    }
    assert!(!svg.contains("56.0°N") && !svg.contains("58.0°N"), "lines outside the view");
    let out = run(d, &["plan", "static-1", "--method", "detour", "--plot", "km.svg"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(d.join("km.svg")).expect("read");
    assert!(!svg.contains("°N") && !svg.contains("°E"), "a km scene at the default origin has no graticule");
}
