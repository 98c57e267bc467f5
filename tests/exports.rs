//! Exports a flight crew can load safely (issue 18, items 1 to 5), checked from the files as a
//! receiving tool reads them: `.plan` legs straight in latitude and longitude (and as
//! geodesics) against the planner's shapes and the exported geofence, the mission's end,
//! exported outlines against densely sampled true boundaries, GeoJSON feature ids, and GDAL.

mod common;

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde_json::Value;
use std::io::Write;
use std::process::Command;
use uavplan::geo::GeoPoint;
use uavplan::geometry::{Vec2, point_segment_distance};
use uavplan::planner::Method;
use uavplan::report::PlanResult;
use uavplan::report::export::{
    EXPORT_TOLERANCE_M, ExportFormat, ExportOptions, LEG_TOLERANCE_M, LOITER_RADIUS_TURN_RATIO, MissionEnd, export,
};
use uavplan::scenario::{self, Format, Scenario};
use uavplan::threat::Shape;

const METHODS: [Method; 3] = [Method::ThroughOut, Method::Detour, Method::CrossGaps];

/// Slack of these checks for the flown path sampled every 2 m (chords of a curve whose
/// radius is at least a couple of hundred metres: millimetres) and rounding, m.
const SAMPLING_SLACK_M: f64 = 0.5;

fn preset(name: &str) -> Scenario {
    scenario::preset(name).expect("preset").load().expect("valid preset")
}

/// `static-1` placed at 57° N 4° W, as in the issue.
fn static_1_placed() -> Scenario {
    preset("static-1").with_origin(GeoPoint::new(57.0, -4.0)).expect("valid origin")
}

/// `highlands` inside a rectangular fence with edges of 105 km and 162 km.
fn highlands_fenced() -> Scenario {
    let text = format!(
        "{}\n[fence]\nmin_km = [-20.0, -150.0]\nmax_km = [85.0, 12.0]\n",
        scenario::preset("highlands").expect("preset").source
    );
    scenario::from_str(&text, Format::Toml).expect("valid fenced scene")
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).expect("JSON")
}

fn wgs84() -> Geodesic {
    Geodesic::wgs84()
}

/// Whether `p` (lat, lon) lies in `ring` of (lat, lon): straight edges in longitude and
/// latitude, as GeoJSON and the autopilots' fences read a polygon (crossing number).
fn in_ring(ring: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut c = false;
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1) {
            c = !c;
        }
    }
    c
}

/// Points every `step_m` or closer along the straight line in latitude and longitude from
/// `a` to `b` and along the geodesic between them, both as (lat, lon).
fn drawn_line(a: (f64, f64), b: (f64, f64), step_m: f64) -> Vec<(f64, f64)> {
    let g = wgs84();
    let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) = g.inverse(a.0, a.1, b.0, b.1);
    let n = ((s12 / step_m).ceil() as usize).max(1);
    let mut out = Vec::with_capacity(2 * n + 2);
    for k in 0..=n {
        let f = k as f64 / n as f64;
        out.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        let (lat, lon): (f64, f64) = g.direct(a.0, a.1, azi1, f * s12);
        out.push((lat, lon));
    }
    out
}

/// The flown path from the result's segments, every 2 m at most, in the plane (m).
fn flown(r: &PlanResult) -> Vec<Vec2> {
    let mut out: Vec<Vec2> = Vec::new();
    for seg in r.timed_segments() {
        let n = ((seg.curve.arc_length() / 2.0).ceil() as usize).max(1);
        let from = usize::from(!out.is_empty());
        out.extend((from..=n).map(|k| seg.curve.point(k as f64 / n as f64)));
    }
    out
}

/// The pieces of a polyline binned on a square grid, for distances up to a cell's size.
struct Grid<'a> {
    path: &'a [Vec2],
    cell_m: f64,
    bins: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl<'a> Grid<'a> {
    fn new(path: &'a [Vec2], cell_m: f64) -> Self {
        let mut bins: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
        for i in 0..path.len().saturating_sub(1) {
            let key = |p: Vec2| ((p.x / cell_m).floor() as i64, (p.y / cell_m).floor() as i64);
            let (a, b) = (key(path[i]), key(path[i + 1]));
            for x in a.0.min(b.0)..=a.0.max(b.0) {
                for y in a.1.min(b.1)..=a.1.max(b.1) {
                    bins.entry((x, y)).or_default().push(i);
                }
            }
        }
        Self { path, cell_m, bins }
    }

    /// Distance of `q` from the polyline when it is below the cell size (else at least that).
    fn distance(&self, q: Vec2) -> f64 {
        let (cx, cy) = ((q.x / self.cell_m).floor() as i64, (q.y / self.cell_m).floor() as i64);
        let mut best = f64::INFINITY;
        for x in cx - 1..=cx + 1 {
            for y in cy - 1..=cy + 1 {
                for &i in self.bins.get(&(x, y)).map_or(&[][..], Vec::as_slice) {
                    best = best.min(point_segment_distance(q, self.path[i], self.path[i + 1]));
                }
            }
        }
        best
    }
}

/// The waypoints of a `.plan` (NAV_WAYPOINT items, in order) as (lat, lon).
fn plan_waypoints(plan: &Value) -> Vec<(f64, f64)> {
    plan["mission"]["items"]
        .as_array()
        .expect("items")
        .iter()
        .take_while(|it| it["command"] == 16)
        .map(|it| (it["params"][4].as_f64().expect("lat"), it["params"][5].as_f64().expect("lon")))
        .collect()
}

/// Checks every leg of the `.plan` `text` of `r`, as drawn (straight in latitude and
/// longitude, and as a geodesic, a point every 2 m): within [`LEG_TOLERANCE_M`] of the flown
/// path between its waypoints; entering no static threat and no exported geofence polygon or
/// circle that stretch of the flown path does not enter; keeping the stretch's clearance
/// from every static threat less [`LEG_TOLERANCE_M`]; inside the exported fence where the
/// stretch is. Returns the number of legs and the largest deviation, m.
fn check_legs(s: &Scenario, r: &PlanResult, text: &str, spacing_km: f64) -> (usize, f64) {
    let plan = json(text);
    let frame = s.frame();
    let g = wgs84();
    let path = flown(r);
    let path_geo: Vec<(f64, f64)> = path
        .iter()
        .map(|p| {
            let q = frame.to_geo(*p);
            (q.lat_deg, q.lon_deg)
        })
        .collect();
    let wps = plan_waypoints(&plan);
    let field = s.static_field();
    let fence = &plan["geoFence"];
    let ring_of = |p: &Value| -> Vec<(f64, f64)> {
        p["polygon"]
            .as_array()
            .expect("ring")
            .iter()
            .map(|q| (q[0].as_f64().expect("lat"), q[1].as_f64().expect("lon")))
            .collect()
    };
    let exclusions: Vec<Vec<(f64, f64)>> = fence["polygons"]
        .as_array()
        .expect("polygons")
        .iter()
        .filter(|p| p["inclusion"] == false)
        .map(ring_of)
        .collect();
    let inclusions: Vec<Vec<(f64, f64)>> = fence["polygons"]
        .as_array()
        .expect("polygons")
        .iter()
        .filter(|p| p["inclusion"] == true)
        .map(ring_of)
        .collect();
    let circles: Vec<((f64, f64), f64)> = fence["circles"]
        .as_array()
        .expect("circles")
        .iter()
        .map(|c| {
            let ctr = &c["circle"]["center"];
            ((ctr[0].as_f64().expect("lat"), ctr[1].as_f64().expect("lon")), c["circle"]["radius"].as_f64().expect("r"))
        })
        .collect();
    let in_circle = |c: &((f64, f64), f64), p: (f64, f64)| -> bool {
        let d: f64 = g.inverse(c.0.0, c.0.1, p.0, p.1);
        d <= c.1
    };
    // the flown path's point nearest to each waypoint, searching on from the previous one
    let mut at = Vec::with_capacity(wps.len());
    let mut from = 0;
    for w in &wps {
        let q = frame.to_local_m(GeoPoint::new(w.0, w.1));
        let k = (from..path.len()).min_by(|a, b| path[*a].distance(q).total_cmp(&path[*b].distance(q))).expect("path");
        assert!(path[k].distance(q) < 2.0, "waypoint {w:?} is off the flown path by {} m", path[k].distance(q));
        at.push(k);
        from = k;
    }
    assert_eq!(at.first(), Some(&0), "the first waypoint is the start");
    assert_eq!(at.last(), Some(&(path.len() - 1)), "the last waypoint is the arrival");
    let mut worst: f64 = 0.0;
    for (leg, w) in at.windows(2).enumerate() {
        let stretch = &path[w[0]..=w[1]];
        let grid = Grid::new(stretch, 4.0 * LEG_TOLERANCE_M);
        let stretch_geo = &path_geo[w[0]..=w[1]];
        let along: f64 = stretch.windows(2).map(|p| p[0].distance(p[1])).sum();
        assert!(along <= spacing_km * 1000.0 + 4.0, "leg {leg}: {along} m flown");
        // what the stretch enters, and its clearance from the threats it does not enter
        let clear: Vec<Option<f64>> = (0..field.len())
            .map(|k| {
                let sh = field.shape(k);
                let enters = stretch.iter().any(|p| sh.contains(*p))
                    || stretch.windows(2).any(|p| sh.inside_length_m(p[0], p[1]) > 0.0);
                (!enters).then(|| stretch.iter().map(|p| sh.signed_distance_m(*p)).fold(f64::INFINITY, f64::min))
            })
            .collect();
        let ex_entered: Vec<bool> =
            exclusions.iter().map(|ring| stretch_geo.iter().any(|p| in_ring(ring, *p))).collect();
        let ci_entered: Vec<bool> = circles.iter().map(|c| stretch_geo.iter().any(|p| in_circle(c, *p))).collect();
        let in_held: Vec<bool> = inclusions.iter().map(|ring| stretch_geo.iter().all(|p| in_ring(ring, *p))).collect();
        for p in drawn_line(wps[leg], wps[leg + 1], 2.0) {
            let q = frame.to_local_m(GeoPoint::new(p.0, p.1));
            let dev = grid.distance(q);
            worst = worst.max(dev);
            assert!(dev <= LEG_TOLERANCE_M + SAMPLING_SLACK_M, "leg {leg} strays {dev} m from the flown path at {p:?}");
            for (k, c) in clear.iter().enumerate() {
                if let Some(c) = c {
                    let sh = field.shape(k);
                    assert!(
                        !sh.contains(q),
                        "leg {leg} enters threat {} at {p:?}, which its stretch clears",
                        field.id(k)
                    );
                    let d = sh.signed_distance_m(q);
                    assert!(
                        d >= c - LEG_TOLERANCE_M - SAMPLING_SLACK_M,
                        "leg {leg} passes {d} m from threat {} where the flown path keeps {c} m",
                        field.id(k)
                    );
                }
            }
            for (k, ring) in exclusions.iter().enumerate() {
                assert!(ex_entered[k] || !in_ring(ring, p), "leg {leg} enters exported fence polygon {k} at {p:?}");
            }
            for (k, c) in circles.iter().enumerate() {
                assert!(ci_entered[k] || !in_circle(c, p), "leg {leg} enters exported fence circle {k} at {p:?}");
            }
            for (k, ring) in inclusions.iter().enumerate() {
                assert!(!in_held[k] || in_ring(ring, p), "leg {leg} leaves the exported fence at {p:?}");
            }
        }
    }
    (wps.len() - 1, worst)
}

fn plan_text(s: &Scenario, r: &PlanResult, o: &ExportOptions) -> String {
    export(s, r, ExportFormat::QgcPlan, o).expect("export").text
}

#[test]
fn plan_legs_keep_to_the_flown_path_and_clear_of_what_it_clears() {
    // issue 18, item 1: static-1 at 57° N 4° W with 1 km waypoints ran legs 316 m into the
    // exported sector 0 and 64 m into the true one, which the flown path never enters
    for (name, s) in
        [("static-1 placed", static_1_placed()), ("highlands", preset("highlands")), ("fenced", highlands_fenced())]
    {
        for method in METHODS {
            let r = common::plan(&s, method);
            for spacing_km in [1.0, 5.0] {
                let o = ExportOptions { waypoint_spacing_km: spacing_km, ..ExportOptions::default() };
                let (legs, worst) = check_legs(&s, &r, &plan_text(&s, &r, &o), spacing_km);
                println!("{name} {method:?} at {spacing_km} km: {legs} legs, within {worst:.1} m of the flown path");
            }
        }
    }
}

#[test]
fn the_plan_says_how_many_legs_it_shortened_and_that_it_checked_them() {
    let s = static_1_placed();
    let r = common::plan(&s, Method::ThroughOut);
    let e = export(&s, &r, ExportFormat::QgcPlan, &ExportOptions::default()).expect("export");
    let waypoints = plan_waypoints(&json(&e.text)).len();
    // more waypoints than a fixed 1 km spacing: the path turns near threats
    let length_km = r.metrics.length_km;
    assert!(waypoints as f64 > length_km.ceil() + 1.0, "{waypoints} waypoints over {length_km} km");
    assert!(e.notes.iter().any(|n| n.contains("legs made shorter") && n.contains("within 10 m")), "{:?}", e.notes);
    assert!(e.notes.iter().any(|n| n.contains("every leg checked as drawn")), "{:?}", e.notes);
    assert!(!e.warnings.iter().any(|w| w.contains("leg")), "no leg breaks a rule: {:?}", e.warnings);
}

/// The turn radius at cruise speed, m.
fn turn_radius_m(s: &Scenario) -> f64 {
    s.vehicle.min_turn_radius_m(s.planner.cruise_speed_mps)
}

#[test]
fn the_mission_ends_in_a_loiter_with_room_and_warns_of_a_straight_return_across_threats() {
    // issue 18, item 2: the mission ended with its last waypoint, and an autopilot's return
    // to launch from there crosses every restricted area of highlands
    let s = preset("highlands");
    let r = common::plan(&s, Method::ThroughOut);
    let e = export(&s, &r, ExportFormat::QgcPlan, &ExportOptions::default()).expect("export");
    let plan = json(&e.text);
    let items = plan["mission"]["items"].as_array().expect("items");
    let last = items.last().expect("items");
    assert_eq!(last["command"], 17, "MAV_CMD_NAV_LOITER_UNLIM");
    assert_eq!(last["frame"], 3);
    assert_eq!(last["autoContinue"], true);
    let radius = last["params"][2].as_f64().expect("radius");
    // a sensible multiple of the tightest turn, clockwise (positive) as both autopilots read it
    assert!(radius >= 1.5 * turn_radius_m(&s) && radius <= 3.0 * turn_radius_m(&s), "radius {radius}");
    assert!((radius - LOITER_RADIUS_TURN_RATIO * turn_radius_m(&s)).abs() <= 10.0);
    let centre = s
        .frame()
        .to_local_m(GeoPoint::new(last["params"][4].as_f64().expect("lat"), last["params"][5].as_f64().expect("lon")));
    // the loiter circle keeps clear of every threat
    let field = s.static_field();
    for k in 0..field.len() {
        let d = field.shape(k).signed_distance_m(centre);
        assert!(d > radius, "the loiter reaches into threat {}: centre {d} m from it", field.id(k));
    }
    // a straight line home from the last waypoint crosses threats; the warning names each
    let wps = plan_waypoints(&plan);
    let a = s.frame().to_local_m(GeoPoint::new(wps[wps.len() - 1].0, wps[wps.len() - 1].1));
    let home = s.frame().to_local_m(GeoPoint::new(wps[0].0, wps[0].1));
    let crossed: Vec<usize> =
        (0..field.len()).filter(|&k| field.shape(k).inside_length_m(a, home) > 0.0).map(|k| field.id(k)).collect();
    assert!(!crossed.is_empty());
    let warning = e.warnings.iter().find(|w| w.contains("straight return to launch")).expect("an RTL warning");
    for id in crossed {
        assert!(warning.contains(&format!("threat {id} (")), "{warning}");
    }
}

#[test]
fn a_return_flies_the_checked_legs_back_and_a_landing_lands_at_the_arrival() {
    let s = highlands_fenced();
    let r = common::plan(&s, Method::Detour);
    let back = ExportOptions { mission_end: MissionEnd::Return, ..ExportOptions::default() };
    let e = export(&s, &r, ExportFormat::QgcPlan, &back).expect("export");
    let plan = json(&e.text);
    let items = plan["mission"]["items"].as_array().expect("items");
    let all: Vec<(f64, f64)> = items
        .iter()
        .filter(|it| it["command"] == 16)
        .map(|it| (it["params"][4].as_f64().expect("lat"), it["params"][5].as_f64().expect("lon")))
        .collect();
    // out and back over the same points: a palindrome around the arrival point
    let n = all.len();
    assert!(n >= 3 && n % 2 == 1, "{n} waypoints");
    for k in 0..n / 2 {
        assert_eq!(all[k], all[n - 1 - k], "waypoint {k} and its return");
    }
    let last = items.last().expect("items");
    assert_eq!(last["command"], 17);
    assert_eq!(
        (last["params"][4].as_f64(), last["params"][5].as_f64()),
        (Some(all[0].0), Some(all[0].1)),
        "over the start"
    );
    assert!(!e.warnings.iter().any(|w| w.contains("straight return")), "{:?}", e.warnings);
    // the outbound legs are the checked ones
    let out = ExportOptions { mission_end: MissionEnd::Loiter, ..ExportOptions::default() };
    assert_eq!(plan_waypoints(&json(&plan_text(&s, &r, &out))), all[..=n / 2].to_vec());

    let land = ExportOptions { mission_end: MissionEnd::Land, ..ExportOptions::default() };
    let plan = json(&plan_text(&s, &r, &land));
    let items = plan["mission"]["items"].as_array().expect("items");
    let k = items.len();
    assert_eq!(items[k - 2]["command"], 189, "MAV_CMD_DO_LAND_START");
    assert_eq!(items[k - 1]["command"], 21, "MAV_CMD_NAV_LAND");
    assert_eq!(items[k - 1]["params"][6].as_f64(), Some(0.0), "on the ground at home's elevation");
    let wps = plan_waypoints(&plan);
    let arrival = wps[wps.len() - 1];
    assert_eq!(
        (items[k - 1]["params"][4].as_f64(), items[k - 1]["params"][5].as_f64()),
        (Some(arrival.0), Some(arrival.1))
    );
}

/// Points every `step_m` or closer along the boundary of `shape`, m.
fn boundary(shape: &Shape, step_m: f64) -> Vec<Vec2> {
    let arc = |c: Vec2, r: f64, from: f64, span: f64| -> Vec<Vec2> {
        let n = ((r * span / step_m).ceil() as usize).max(1);
        (0..=n).map(|k| from + span * k as f64 / n as f64).map(|a| c + Vec2::new(a.cos(), a.sin()) * r).collect()
    };
    let line = |a: Vec2, b: Vec2| -> Vec<Vec2> {
        let n = ((a.distance(b) / step_m).ceil() as usize).max(1);
        (0..=n).map(|k| a.lerp(b, k as f64 / n as f64)).collect()
    };
    match shape {
        Shape::Circle(c) => arc(c.center_m(), c.radius_m(), 0.0, std::f64::consts::TAU),
        Shape::Sector(s) => {
            let from = s.axis_rad() - 0.5 * s.span_rad();
            let to = from + s.span_rad();
            let tip = |a: f64| s.center_m() + Vec2::new(a.cos(), a.sin()) * s.radius_m();
            let mut pts = arc(s.center_m(), s.radius_m(), from, s.span_rad());
            pts.extend(line(s.center_m(), tip(from)));
            pts.extend(line(s.center_m(), tip(to)));
            pts
        }
        Shape::Polygon(p) => {
            let v = p.vertices_m();
            (0..v.len()).flat_map(|i| line(v[i], v[(i + 1) % v.len()])).collect()
        }
    }
}

/// The long mission of `tests/geo.rs`: a circle and a sector 60 km and 110 km from a start
/// 40 km off the origin.
fn long_mission() -> Scenario {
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
    scenario::from_str(&text, Format::Json).expect("valid")
}

/// The exterior ring of a GeoJSON polygon feature as (lat, lon), not closed.
fn feature_ring(f: &geojson::Feature) -> Vec<(f64, f64)> {
    let Some(geojson::GeometryValue::Polygon { coordinates }) = f.geometry.as_ref().map(|g| g.value.clone()) else {
        panic!("a polygon")
    };
    let ring = &coordinates[0];
    ring[..ring.len() - 1].iter().map(|p| (p[1], p[0])).collect()
}

#[test]
fn exported_outlines_contain_every_threat_as_drawn_and_stay_within_the_tolerance() {
    // issue 18, item 5: a 140 km fence edge drawn straight in latitude and longitude was up
    // to 612 m off the planner's edge, and a circle's exported polygon let the true circle
    // poke out by 0.16 m
    let g = wgs84();
    for (name, s) in [("static-1 placed", static_1_placed()), ("fenced", highlands_fenced()), ("long", long_mission())]
    {
        let r = common::plan(&s, Method::Detour);
        let o = ExportOptions::default();
        let fc: geojson::FeatureCollection =
            export(&s, &r, ExportFormat::GeoJson, &o).expect("export").text.parse().expect("GeoJSON");
        let plan = json(&plan_text(&s, &r, &o));
        let frame = s.frame();
        let field = s.static_field();
        let role = |f: &geojson::Feature| f.property("role").and_then(Value::as_str).map(str::to_string);
        let mut worst_out: f64 = 0.0;
        let mut closest_in = f64::INFINITY;
        for f in fc.features.iter().filter(|f| role(f).as_deref() == Some("threat")) {
            let id = f.property("id").and_then(Value::as_u64).expect("threat id") as usize;
            let k = (0..field.len()).find(|&k| field.id(k) == id).expect("a static threat");
            let shape = field.shape(k);
            let ring = feature_ring(f);
            // every point of the true boundary lies inside the outline read in lat/lon
            for p in boundary(shape, 5.0) {
                let q = frame.to_geo(p);
                assert!(in_ring(&ring, (q.lat_deg, q.lon_deg)), "{name}: threat {id} pokes out at {q}");
            }
            // every point of the outline as drawn (straight in lat/lon, and geodesic) lies
            // outside the threat and within the tolerance of it
            for i in 0..ring.len() {
                for p in drawn_line(ring[i], ring[(i + 1) % ring.len()], 5.0) {
                    let d = shape.signed_distance_m(frame.to_local_m(GeoPoint::new(p.0, p.1)));
                    assert!(d > 0.0, "{name}: the outline of threat {id} cuts {d} m into it at {p:?}");
                    assert!(d <= EXPORT_TOLERANCE_M, "{name}: the outline of threat {id} is {d} m off it at {p:?}");
                    worst_out = worst_out.max(d);
                    closest_in = closest_in.min(d);
                }
            }
        }
        // the .plan's fence circles, read as geodesic circles, contain the circles
        for c in plan["geoFence"]["circles"].as_array().expect("circles") {
            let ctr =
                (c["circle"]["center"][0].as_f64().expect("lat"), c["circle"]["center"][1].as_f64().expect("lon"));
            let radius = c["circle"]["radius"].as_f64().expect("radius");
            let centre_m = frame.to_local_m(GeoPoint::new(ctr.0, ctr.1));
            let k = (0..field.len())
                .find(|&k| matches!(field.shape(k), Shape::Circle(ci) if ci.center_m().distance(centre_m) < 0.01))
                .expect("its threat");
            let Shape::Circle(ci) = field.shape(k) else { unreachable!() };
            let mut far: f64 = 0.0;
            for p in boundary(field.shape(k), 5.0) {
                let q = frame.to_geo(p);
                let d: f64 = g.inverse(ctr.0, ctr.1, q.lat_deg, q.lon_deg);
                far = far.max(d);
            }
            assert!(
                far < radius && radius <= ci.radius_m() + EXPORT_TOLERANCE_M,
                "{name}: radius {radius}, threat reaches {far}"
            );
        }
        // the fence as drawn lies inside the planner's fence and within the tolerance of it
        if let Some(fence) = &s.fence {
            let f = fc.features.iter().find(|f| role(f).as_deref() == Some("fence")).expect("fence");
            let ring = feature_ring(f);
            let depth = |q: Vec2| fence.halfplanes().iter().map(|(n, c)| c - n.dot(q)).fold(f64::INFINITY, f64::min);
            for i in 0..ring.len() {
                for p in drawn_line(ring[i], ring[(i + 1) % ring.len()], 5.0) {
                    let d = depth(frame.to_local_m(GeoPoint::new(p.0, p.1)));
                    assert!(
                        d > 0.0 && d <= EXPORT_TOLERANCE_M,
                        "{name}: the fence as drawn is {d} m inside it at {p:?}"
                    );
                }
            }
        }
        println!("{name}: outlines {closest_in:.2}–{worst_out:.2} m outside their threats");
    }
}

#[test]
fn every_geojson_feature_has_a_unique_top_level_id() {
    // issue 18, item 4: the threats' integer `id` property became GDAL's feature id and
    // collided with the path's, start's and goal's
    let s = highlands_fenced();
    let r = common::plan(&s, Method::Detour);
    let fc: geojson::FeatureCollection = export(&s, &r, ExportFormat::GeoJson, &ExportOptions::default())
        .expect("export")
        .text
        .parse()
        .expect("GeoJSON");
    let ids: Vec<String> =
        fc.features.iter().map(|f| format!("{:?}", f.id.as_ref().expect("a top-level id"))).collect();
    let mut unique = ids.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), ids.len(), "{ids:?}");
    // the threats keep their scenario index as a property
    let threat_ids: Vec<u64> = fc.features.iter().filter_map(|f| f.property("id").and_then(Value::as_u64)).collect();
    assert_eq!(threat_ids, (0..s.threats.len() as u64).collect::<Vec<_>>());
}

/// `ogr2ogr`, or `None` (with a loud message) when it is not installed and not required.
fn ogr2ogr() -> Option<&'static str> {
    let found = Command::new("ogr2ogr").arg("--version").output().is_ok_and(|o| o.status.success());
    if found {
        return Some("ogr2ogr");
    }
    assert!(
        std::env::var_os("UAVPLAN_REQUIRE_OGR2OGR").is_none(),
        "ogr2ogr is required (UAVPLAN_REQUIRE_OGR2OGR is set) but not installed: apt-get install gdal-bin"
    );
    // straight to the process's stderr: the harness captures only `eprintln!`
    let _ = writeln!(
        std::io::stderr().lock(),
        "SKIPPED geojson_export_converts_to_geopackage_with_gdal: ogr2ogr not found (install gdal-bin); CI runs this test"
    );
    None
}

#[test]
fn geojson_export_converts_to_geopackage_with_gdal() {
    let Some(ogr) = ogr2ogr() else { return };
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, s) in [("highlands", highlands_fenced()), ("static-1", static_1_placed()), ("mixed", preset("mixed-1"))]
    {
        let r = common::plan(&s, Method::Detour);
        let src = dir.path().join(format!("{name}.geojson"));
        std::fs::write(&src, export(&s, &r, ExportFormat::GeoJson, &ExportOptions::default()).expect("export").text)
            .expect("write");
        let dst = dir.path().join(format!("{name}.gpkg"));
        let out = Command::new(ogr).args(["-f", "GPKG"]).arg(&dst).arg(&src).output().expect("run ogr2ogr");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success() && !err.contains("ERROR"), "{name}: ogr2ogr failed: {err}");
        let info = Command::new("ogrinfo").args(["-so", "-al"]).arg(&dst).output().expect("run ogrinfo");
        let text = String::from_utf8_lossy(&info.stdout);
        let features = s.threats.len() + 3 + usize::from(s.fence.is_some());
        assert!(text.contains(&format!("Feature Count: {features}")), "{name}: {text}");
    }
}

#[test]
fn cli_chooses_the_mission_end_and_its_help_states_the_altitude_reference() {
    let bin = env!("CARGO_BIN_EXE_uavplan");
    let help = Command::new(bin).args(["plan", "--help"]).output().expect("run");
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    for needle in ["--mission-end", "loiter", "land", "return", "relative to home", "absolute altitude"] {
        assert!(help.contains(needle), "--help lacks `{needle}`:\n{help}");
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |args: &[&str]| Command::new(bin).args(args).current_dir(dir.path()).output().expect("run");
    let out = run(&["plan", "highlands", "--method", "detour", "--export", "l.plan", "--mission-end", "land"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan = json(&std::fs::read_to_string(dir.path().join("l.plan")).expect("read"));
    assert_eq!(
        plan["mission"]["items"].as_array().and_then(|i| i.last()).map(|i| i["command"].clone()),
        Some(21.into())
    );
    // the default ends in a loiter, and the run warns of the straight return home
    let out = run(&["plan", "highlands", "--method", "detour", "--export", "d.plan"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("export WARNING: a straight return to launch"), "{stdout}");
    assert!(stdout.contains("MAV_CMD_NAV_LOITER_UNLIM"), "{stdout}");
    let out = run(&["plan", "highlands", "--export", "x.plan", "--mission-end", "crash"]);
    assert_eq!(out.status.code(), Some(2), "clap's usage error");
    assert!(!dir.path().join("x.plan").exists());
}

#[test]
fn without_gdal_the_geopackage_test_skips_loudly_and_fails_where_it_is_required() {
    let me = std::env::current_exe().expect("this test binary");
    let test = "geojson_export_converts_to_geopackage_with_gdal";
    let run = |require: bool| {
        let mut c = Command::new(&me);
        c.args([test, "--exact"]).env("PATH", "").env_remove("UAVPLAN_REQUIRE_OGR2OGR");
        if require {
            c.env("UAVPLAN_REQUIRE_OGR2OGR", "1");
        }
        c.output().expect("run the test binary")
    };
    let out = run(false);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && err.contains(&format!("SKIPPED {test}")), "{err}");
    assert!(!run(true).status.success(), "a required ogr2ogr that is missing must fail the test");
}

#[test]
fn with_json_on_stdout_the_export_warnings_go_to_stderr() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .args(["plan", "highlands", "--method", "detour", "--json", "--export", "h.plan"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    assert!(out.status.success());
    let _: Value = serde_json::from_slice(&out.stdout).expect("stdout is the result JSON alone");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("export WARNING: a straight return to launch"), "{err}");
}
