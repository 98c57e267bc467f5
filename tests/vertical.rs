//! Known answers in three dimensions: a ridge above the ceiling forces the pass, a threat with
//! a low ceiling is flown over, one with a high floor is flown under, a radar's valley hides
//! the route; and properties of every 3-D plan: clearance over the DEM sampled densely along
//! the flown segments (not the planner's samples), the vertical limits, and a cost no worse
//! than the plan that treats every threat as a whole column.
//!
//! The presets' terrains are synthetic (`src/terrain/synth.rs`, shipped under
//! `scenarios/terrain/`); the random scenes here build their own DEMs and write them as
//! GeoTIFFs, read back through the scenario's `terrain.file`.

use uavplan::geometry::{TimedBezier, Vec2};
use uavplan::mission;
use uavplan::planner::Method;
use uavplan::scenario::{self, Scenario};
use uavplan::sim::{Plan, PlanOptions, metrics};

fn preset(name: &str) -> Scenario {
    scenario::preset(name).unwrap_or_else(|| panic!("{name} is a preset")).load().expect("preset loads")
}

fn plan(s: &Scenario, method: Method) -> Plan {
    mission::plan(s, method, &PlanOptions::default())
}

/// The DEM's height at `p` (sea level in a scenario without terrain), m; `None` off the DEM.
fn ground_m(s: &Scenario, p: Vec2) -> Option<f64> {
    match s.airspace().and_then(|a| a.terrain()) {
        Some(t) => t.height_m(p),
        None => Some(0.0),
    }
}

/// Points of the flown segments every ~20 m: `(plane point, altitude)`.
fn dense(segments: &[TimedBezier]) -> Vec<(Vec2, f64)> {
    let mut out = Vec::new();
    for seg in segments {
        let n = ((seg.curve.arc_length() / 20.0).ceil() as usize).max(2);
        for k in 0..=n {
            let u = k as f64 / n as f64;
            out.push((seg.curve.point(u), seg.altitude_m(u)));
        }
    }
    out
}

/// The least height above the DEM along the flown segments, m.
fn least_clearance_m(s: &Scenario, segments: &[TimedBezier]) -> f64 {
    dense(segments).iter().map(|(p, z)| z - ground_m(s, *p).unwrap_or(f64::INFINITY)).fold(f64::INFINITY, f64::min)
}

/// The flown plan keeps the scenario's clearance (within the checker's metre), its climb and
/// descent rates and its ceiling, everywhere along its segments.
fn assert_flyable(name: &str, s: &Scenario, p: &Plan) {
    let segs = p.record.trajectory.segments();
    assert!(!segs.is_empty(), "{name}: flies");
    let least = least_clearance_m(s, segs);
    assert!(
        least >= s.vertical.min_clearance_m - 1.0,
        "{name} ({}): {least:.1} m above the ground, less than {} m",
        p.method,
        s.vertical.min_clearance_m
    );
    for seg in segs {
        for k in 0..=8 {
            let u = f64::from(k) / 8.0;
            let vz = seg.climb_rate_mps(u);
            assert!(
                vz <= s.vertical.climb_max_mps + 1e-6 && vz >= s.vertical.descent_max_mps - 1e-6,
                "{name} ({}): climb {vz:.3} m/s at t = {:.1} s",
                p.method,
                seg.t0_s + u * seg.duration_s
            );
            let z = seg.altitude_m(u);
            assert!(z <= s.vertical.ceiling_m, "{name} ({}): {z} m above the ceiling", p.method);
        }
    }
}

/// Where the flown path first crosses `x = x_m`: its `y`, m.
fn crossing_y_m(p: &Plan, x_m: f64) -> Option<f64> {
    let pts = dense(p.record.trajectory.segments());
    pts.windows(2).find(|w| (w[0].0.x - x_m) * (w[1].0.x - x_m) <= 0.0).map(|w| w[0].0.y)
}

/// Writes a synthetic DEM of `height` (m, over the plane of a scenario whose origin is 46.5° N
/// 9° E) on a 200 m grid over `region` as the GeoTIFF `dir/file`.
/// Gaussian hills placed by a seed: each range `(least, span)`, a hill's value at
/// `least + span·(0.5 + 0.5·trig(seed, index))`.
struct Hills {
    height_m: (f64, f64),
    x_m: (f64, f64),
    y_m: (f64, f64),
    width_m: (f64, f64),
}

impl Hills {
    /// `count` hills for `k`: `(x, y, height, width)`, m.
    fn place(&self, k: f64, count: u32) -> Vec<(f64, f64, f64, f64)> {
        let at = |(least, span): (f64, f64), t: f64| least + span * (0.5 + 0.5 * t);
        (0..count)
            .map(|i| {
                let j = f64::from(i);
                let h = at(self.height_m, (1.7 * k + 2.3 * j).sin());
                let x = at(self.x_m, (0.9 * k + 1.3 * j).cos());
                let y = at(self.y_m, (2.1 * k + 0.7 * j).sin());
                let w = at(self.width_m, (k + j).cos());
                (x, y, h, w)
            })
            .collect()
    }
}

/// The hills' height at `p`, m.
fn hills_m(hills: &[(f64, f64, f64, f64)], p: Vec2) -> f64 {
    hills.iter().map(|(x, y, h, w)| h * (-((p.x - x).powi(2) + (p.y - y).powi(2)) / (w * w)).exp()).sum::<f64>()
}

fn write_dem(dir: &std::path::Path, file: &str, region: &uavplan::geometry::Aabb, height: impl Fn(Vec2) -> f64) {
    let origin = uavplan::geo::GeoPoint::new(46.5, 9.0);
    let frame = uavplan::geo::LocalFrame::new(origin, uavplan::geo::OriginSource::Scenario);
    let dem = uavplan::terrain::synth::dem_from_fn(&frame, region, 200.0, height);
    let out = std::fs::File::create(dir.join(file)).expect("create the DEM");
    dem.write_geotiff(std::io::BufWriter::new(out), false).expect("write the DEM");
}

#[test]
fn a_ridge_above_the_ceiling_forces_the_pass() {
    // ridge-pass: a north-south ridge at x = 30 km, 2600 m high (ceiling 2200 m), with a
    // pass of about 1100 m at y = 12 km
    let s = preset("ridge-pass");
    let p = plan(&s, Method::ThroughOut);
    assert!(p.reached_goal(), "{:?}", p.record.reason);
    assert_flyable("ridge-pass", &s, &p);
    let y = crossing_y_m(&p, 30_000.0).expect("crosses the ridge line");
    assert!((y - 12_000.0).abs() < 2_500.0, "crosses the ridge at y = {:.1} km, not in the pass", y / 1e3);
    // the ridge itself, away from the pass, is out of reach under the ceiling
    let ridge = ground_m(&s, Vec2::new(30_000.0, 0.0)).expect("on the DEM");
    assert!(ridge + s.vertical.min_clearance_m > s.vertical.ceiling_m, "the ridge is {ridge} m");
}

#[test]
fn methods_that_plan_in_the_plane_stop_before_a_ridge_they_cannot_climb() {
    // Cross Gaps and Detour see threats, not terrain: their straight way crosses the ridge,
    // which the ceiling leaves no room over. They must stop short of it and say so, never
    // fly into it.
    let s = preset("ridge-pass");
    for method in [Method::CrossGaps, Method::Detour] {
        let p = plan(&s, method);
        assert!(!p.reached_goal(), "{method}: cannot arrive over the ridge");
        let reason = p.record.reason.clone().unwrap_or_default();
        assert!(reason.contains("ground"), "{method}: {reason}");
        assert_flyable("ridge-pass", &s, &p);
    }
}

#[test]
fn the_pass_is_found_from_starts_moved_and_turned_a_little() {
    // ridge-pass from starts a few hundred metres off and a few degrees turned. The
    // cost-to-go flies straight to a route point: priced at its length alone, a chord
    // through the ridge to a point beyond the pass undercut the route through it, drew the
    // horizons east into the ridge, and two of these flights stopped before it (safe, but
    // short of the goal). A chord now pays for the ground it runs through.
    let dir = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/scenarios/ridge-pass.toml")).expect("preset file");
    let text = text
        .replace("file = \"terrain/ridge-pass.tif\"", &format!("file = \"{root}/scenarios/terrain/ridge-pass.tif\""));
    for (k, (x_km, y_km, heading_deg)) in [
        (-0.15312294872912252, 0.057293358851469356, 1.6669616271142083),
        (-0.013244279429033279, -0.5529512915430748, -4.176185584073943),
        (0.3, 0.4, 5.0),
        (-0.4, -0.2, -2.5),
    ]
    .into_iter()
    .enumerate()
    {
        let moved = text
            .replace("position_km = [0.0, 0.0]", &format!("position_km = [{x_km:?}, {y_km:?}]"))
            .replace("heading_deg = 0.0", &format!("heading_deg = {heading_deg:?}"));
        let path = dir.path().join(format!("ridge-pass-{k}.toml"));
        std::fs::write(&path, moved).expect("written");
        let s = scenario::from_path(&path).expect("loads");
        let p = plan(&s, Method::ThroughOut);
        assert!(p.reached_goal(), "start {k}: reaches the goal through the pass");
        assert_flyable(&format!("ridge-pass start {k}"), &s, &p);
    }
}

#[test]
fn a_threat_with_a_low_ceiling_is_flown_over_when_the_climb_costs_less_than_going_round() {
    // low-ceiling: a 12 km circle at (30, 0) km from the ground to 1200 m across the way
    let s = preset("low-ceiling");
    let p = plan(&s, Method::ThroughOut);
    assert!(p.reached_goal());
    assert_flyable("low-ceiling", &s, &p);
    let m = metrics::evaluate(&s, &p.record);
    assert!(m.exposure_m < 1.0, "exposure {} m", m.exposure_m);
    let over: Vec<f64> = dense(p.record.trajectory.segments())
        .iter()
        .filter(|(q, _)| q.distance(Vec2::new(30_000.0, 0.0)) < 12_000.0)
        .map(|x| x.1)
        .collect();
    assert!(!over.is_empty(), "the path crosses the footprint");
    assert!(
        over.iter().all(|z| *z > 1_200.0),
        "lowest over the footprint {:.1} m",
        over.iter().fold(f64::INFINITY, |a, b| a.min(*b))
    );
    // shorter than going round: the way round is at least the tangent detour of the circle
    let round = plan(&s, Method::Detour);
    assert!(m.length_m < metrics::evaluate(&s, &round.record).length_m, "over is shorter than round");
}

#[test]
fn a_threat_with_a_high_floor_is_flown_under() {
    // high-floor: a polygon over x in [15, 45] km, all of y, from 1500 m up; the ground under
    // it rises to a plateau of about 1000 m
    let s = preset("high-floor");
    let p = plan(&s, Method::ThroughOut);
    assert!(p.reached_goal());
    assert_flyable("high-floor", &s, &p);
    let m = metrics::evaluate(&s, &p.record);
    assert!(m.exposure_m < 1.0, "exposure {} m", m.exposure_m);
    let under: Vec<f64> = dense(p.record.trajectory.segments())
        .iter()
        .filter(|(q, _)| (15_000.0..=45_000.0).contains(&q.x))
        .map(|x| x.1)
        .collect();
    assert!(!under.is_empty());
    assert!(
        under.iter().all(|z| *z < 1_500.0),
        "highest under the floor {:.1} m",
        under.iter().fold(0.0_f64, |a, b| a.max(*b))
    );
    // the start and the goal are 60 km apart: a straight way under, not round the 48 km wall
    assert!(m.length_m < 62_000.0, "{} km", m.length_m / 1e3);
}

#[test]
fn every_3d_preset_is_flyable_and_no_costlier_than_its_full_column_plan() {
    for name in
        ["ridge-pass", "low-ceiling", "high-floor", "radar-valley", "radar-horizon", "radar-exposed", "terrain-movers"]
    {
        let s = preset(name);
        let p = plan(&s, Method::ThroughOut);
        if ground_m(&s, s.start.position_m).is_some() {
            assert_flyable(name, &s, &p);
        }
        // every preset but ridge-pass and terrain-movers (terrain and whole columns) has a floor,
        // a ceiling or a radar
        let whole_columns = matches!(name, "ridge-pass" | "terrain-movers");
        assert_eq!(p.full_column.is_some(), !whole_columns, "{name}: the full-column plan is reported");
        let column = s.as_full_column().expect("full column");
        let cp = plan(&column, Method::ThroughOut);
        let own = metrics::evaluate(&s, &p.record).cost_m / 1e3;
        let theirs = metrics::evaluate(&column, &cp.record).cost_m / 1e3;
        if cp.reached_goal() {
            assert!(p.reached_goal(), "{name}: the full-column plan arrives, so must the 3-D plan");
        }
        if p.reached_goal() == cp.reached_goal() {
            assert!(own <= theirs + 1e-6, "{name}: C = {own:.3} against {theirs:.3} for full columns");
        }
        if let Some(reported) = p.full_column.and_then(|f| f.column_cost_km) {
            assert!((reported - theirs).abs() < 1e-6, "{name}: reported {reported} vs {theirs}");
        }
        // the route the comparison leans on is no costlier than the plan flown along it
        if let Some(route) = p.full_column.and_then(|f| f.route_cost_km) {
            assert!(route <= theirs * 1.005 + 1e-6, "{name}: route {route:.3} against the flown {theirs:.3}");
        }
    }
}

/// A point's exposure to a radar by marching the line of sight over the DEM, independent of
/// the planner's masking surfaces: slant range, the 4/3-Earth bulge and the ground (the
/// presets' radars have no elevation limit, floor or ceiling).
fn seen(s: &Scenario, radar_m: Vec2, antenna_m: f64, range_m: f64, p: Vec2, z: f64) -> bool {
    const R_EFF_M: f64 = 4.0 / 3.0 * 6_371_000.0;
    let d = radar_m.distance(p);
    let dz = z - antenna_m;
    if (d * d + dz * dz).sqrt() > range_m {
        return false;
    }
    // the straight line dropped by the bulge d(D-d)/2R below the chord between the ends
    let steps = ((d / 50.0).ceil() as usize).max(2);
    (1..steps).all(|k| {
        let f = k as f64 / steps as f64;
        let q = radar_m + (p - radar_m) * f;
        let line = antenna_m + dz * f - f * d * (1.0 - f) * d / (2.0 * R_EFF_M);
        line > ground_m(s, q).unwrap_or(0.0)
    })
}

/// Length flown in the radar's sight, m, by the march above at 25 m steps.
fn exposure_to_radar_m(s: &Scenario, p: &Plan, radar_m: Vec2, antenna_agl_m: f64, range_m: f64) -> f64 {
    let has_terrain = s.airspace().and_then(|a| a.terrain()).is_some();
    let site = if has_terrain { ground_m(s, radar_m).expect("the radar is on the DEM") } else { 0.0 };
    let antenna = site + antenna_agl_m;
    let pts = dense(p.record.trajectory.segments());
    pts.windows(2)
        .filter(|w| seen(s, radar_m, antenna, range_m, (w[0].0 + w[1].0) * 0.5, 0.5 * (w[0].1 + w[1].1)))
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            (a.0.distance_squared(b.0) + (a.1 - b.1).powi(2)).sqrt()
        })
        .sum()
}

#[test]
fn a_plan_low_under_a_radar_horizon_claims_the_exposure_a_march_finds() {
    // radar-horizon: a coastal radar at (30, 75) km, antenna 20 m up over the sea, 120 km
    // range; the plan drops below its horizon and flies there. Over the sea the planner's
    // horizon is a closed form, and a plan flown within millimetres of it once left a march of
    // its own on the other side for 100 m: the planner keeps a margin under the exact horizon,
    // so its E agrees with a march whatever start heading (eight, a few thousandths of a
    // degree apart) chooses the descent.
    let base = preset("radar-horizon");
    let (radar, agl, range) = (Vec2::new(30_000.0, 75_000.0), 20.0, 120_000.0);
    for k in 0..8 {
        let mut s = base.clone();
        let turn = (0.003 * f64::from(k)).to_radians();
        let v = s.start.velocity_mps;
        s.start.velocity_mps = Vec2::new(v.x * turn.cos() - v.y * turn.sin(), v.x * turn.sin() + v.y * turn.cos());
        let p = plan(&s, Method::ThroughOut);
        assert!(p.reached_goal(), "heading turned {k}: arrives");
        let marched = exposure_to_radar_m(&s, &p, radar, agl, range);
        let claimed = metrics::evaluate(&s, &p.record).exposure_m;
        assert!(
            (claimed - marched).abs() <= (0.02 * marched).max(100.0),
            "heading turned {k}: planner's E {claimed:.0} m against the march's {marched:.0} m"
        );
    }
}

#[test]
fn a_valley_hides_the_route_from_the_radar_on_the_hill() {
    // radar-valley: a radar on a hill at (30, 15) km, 50 km range, over an east-west valley
    // walled to the north; flown through the valley the UAV is masked where a plan that
    // treats the radar as a plain circle of its range is seen
    let s = preset("radar-valley");
    let (radar, agl, range) = (Vec2::new(30_000.0, 15_000.0), 15.0, 50_000.0);
    let masked = plan(&s, Method::ThroughOut);
    assert!(masked.reached_goal());
    let column = s.as_full_column().expect("full column");
    let plain = plan(&column, Method::ThroughOut);
    let e_masked = exposure_to_radar_m(&s, &masked, radar, agl, range);
    let e_plain = exposure_to_radar_m(&s, &plain, radar, agl, range);
    assert!(e_plain > 5_000.0, "the plain-circle plan is seen for {e_plain:.0} m");
    assert!(e_masked <= 0.1 * e_plain, "masked plan seen for {e_masked:.0} m against {e_plain:.0} m");
    // and the planner's own count agrees with the march
    let m = metrics::evaluate(&s, &masked.record);
    assert!(
        (m.exposure_m - e_masked).abs() <= (0.02 * e_masked).max(100.0),
        "planner's E {:.0} m against the march's {e_masked:.0} m",
        m.exposure_m
    );
}

#[test]
fn plans_over_random_terrain_keep_their_clearance_and_vertical_limits() {
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    for seed in 0..5_u32 {
        // hills of random height and place over rolling ground: some steep, some higher
        // than a straight climb from the start can clear
        let k = f64::from(seed);
        let hills = Hills {
            height_m: (300.0, 900.0),
            x_m: (8_000.0, 45_000.0),
            y_m: (-12_000.0, 24_000.0),
            width_m: (1_500.0, 3_000.0),
        }
        .place(k, 6);
        let height = move |p: Vec2| 200.0 + hills_m(&hills, p);
        let region = Aabb::from_corners(Vec2::new(-10_000.0, -25_000.0), Vec2::new(72_000.0, 25_000.0));
        let file = format!("dem-{seed}.tif");
        write_dem(dir.path(), &file, &region, height);
        let text = format!(
            r#"{{"name": "hills-{seed}", "origin": {{"lat_deg": 46.5, "lon_deg": 9.0}},
            "terrain": {{"file": "{file}"}},
            "area": {{"min_km": [-5, -20], "max_km": [65, 20]}},
            "start": {{"position_km": [0, 0], "heading_deg": 0, "speed_kmh": 125}},
            "goal": {{"center_km": [60, 0], "radius_km": 3}},
            "vehicle": {{"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                        "climb_mps": [-4, 4], "min_clearance_m": 120, "ceiling_m": 4000}},
            "threats": [{{"kind": "circle", "center_km": [30, {y}], "radius_km": 8, "floor_m": 0, "ceiling_m": {c}}}]}}"#,
            y = -6.0 + 3.0 * k,
            c = 1_000.0 + 300.0 * k
        );
        let s = scenario::from_str_in_dir(&text, scenario::Format::Json, dir.path()).expect("scene loads");
        let p = plan(&s, Method::ThroughOut);
        assert!(p.reached_goal(), "hills-{seed}: {:?}", p.record.reason);
        assert_flyable(&format!("hills-{seed}"), &s, &p);
        // Cross Gaps plans in the plane: over ground it cannot climb in time it stops short,
        // and says so, but what it flies keeps the clearance
        let p = plan(&s, Method::CrossGaps);
        if p.record.trajectory.segments().is_empty() || !p.reached_goal() {
            let reason = p.record.reason.clone().unwrap_or_default();
            assert!(reason.contains("ground") || reason.contains("threat"), "hills-{seed}: {reason}");
        }
        if !p.record.trajectory.segments().is_empty() {
            assert_flyable(&format!("hills-{seed}"), &s, &p);
        }
    }
}

#[test]
fn a_full_column_flight_into_the_ground_is_never_the_plan_flown() {
    // A radar of 45 km range on low ground sees nearly everything; hills and a ridge stand
    // across the way. The full-column comparison flew its plan into a hill (850 m under the
    // ground) and arrived, and, arriving where the 3-D flight had stopped before the ground,
    // was the plan flown. It is now cut before the ground like the 3-D flight.
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    let k = 15.0 * 1.37 + 0.5;
    let hills = Hills {
        height_m: (300.0, 1_400.0),
        x_m: (5_000.0, 50_000.0),
        y_m: (-15_000.0, 30_000.0),
        width_m: (1_000.0, 4_000.0),
    }
    .place(k, 8);
    let ridge_x = 25_000.0 + 10_000.0 * k.sin();
    let height = move |p: Vec2| {
        let ridge = 1_500.0
            * (-((p.x - ridge_x) / 1_500.0).powi(2)).exp()
            * (1.0 - (-((p.y - 8_000.0 * k.cos()) / 2_500.0).powi(2)).exp());
        200.0 + ridge + hills_m(&hills, p)
    };
    let region = Aabb::from_corners(Vec2::new(-10_000.0, -25_000.0), Vec2::new(72_000.0, 25_000.0));
    write_dem(dir.path(), "dem.tif", &region, height);
    let text = format!(
        r#"{{"name": "wide-radar", "origin": {{"lat_deg": 46.5, "lon_deg": 9.0}},
        "terrain": {{"file": "dem.tif"}},
        "area": {{"min_km": [-5, -20], "max_km": [65, 20]}},
        "start": {{"position_km": [0, {sy}], "heading_deg": {hd}, "speed_kmh": 125}},
        "goal": {{"center_km": [60, {gy}], "radius_km": 3}},
        "vehicle": {{"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                    "climb_mps": [-4, 4], "min_clearance_m": 120, "ceiling_m": 4000}},
        "threats": [{{"kind": "radar", "center_km": [{rx}, -20], "antenna_agl_m": 25, "range_km": 45}},
                    {{"kind": "circle", "center_km": [20, -8], "radius_km": 5, "floor_m": 0, "ceiling_m": 1300}}]}}"#,
        sy = 5.0 * k.sin(),
        hd = 20.0 * (1.3 * k).cos(),
        gy = 6.0 * (0.7 * k).cos(),
        rx = 35.0 + 3.0 * k.cos()
    );
    let s = scenario::from_str_in_dir(&text, scenario::Format::Json, dir.path()).expect("scene loads");
    let p = plan(&s, Method::ThroughOut);
    assert_flyable("wide-radar", &s, &p);
}

#[test]
fn a_mission_that_starts_at_the_edge_of_its_dem_still_has_a_global_route() {
    // The DEM covers the area and no more, and the start lies 200 m inside its edge (the
    // loader asks only that the DEM cover the start and the arrival circle). The terrain
    // envelope there reaches past the edge, so the route search saw the start walled in by
    // unknown ground, found no route, and the horizons flew without one.
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    let height = |p: Vec2| {
        300.0
            + 500.0 * (-((p.x - 30_000.0).powi(2) + (p.y - 4_000.0).powi(2)) / 4e7).exp()
            + 150.0 * (p.x / 7_000.0).sin() * (p.y / 5_000.0).cos()
    };
    let region = Aabb::from_corners(Vec2::new(-5_000.0, -20_000.0), Vec2::new(65_000.0, 20_000.0));
    write_dem(dir.path(), "dem.tif", &region, height);
    let text = r#"{"name": "edge-start", "origin": {"lat_deg": 46.5, "lon_deg": 9.0},
        "terrain": {"file": "dem.tif"},
        "area": {"min_km": [-5, -20], "max_km": [65, 20]},
        "start": {"position_km": [-4.8, 2], "heading_deg": 0, "speed_kmh": 125},
        "goal": {"center_km": [61, -3], "radius_km": 3},
        "vehicle": {"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                    "climb_mps": [-4, 4], "min_clearance_m": 120, "ceiling_m": 4000},
        "threats": [{"kind": "circle", "center_km": [30, -2], "radius_km": 9, "floor_m": 0, "ceiling_m": 1400}]}"#;
    let s = scenario::from_str_in_dir(text, scenario::Format::Json, dir.path()).expect("scene loads");
    let p = plan(&s, Method::ThroughOut);
    assert!(p.route.is_some(), "a global route from the start at the DEM's edge: {:?}", p.notes);
    assert!(p.reached_goal(), "{:?}", p.record.reason);
    assert_flyable("edge-start", &s, &p);
    // over the threat's low ceiling, not round it: about the straight line's length
    let m = metrics::evaluate(&s, &p.record);
    assert!(m.exposure_m < 1.0 && m.length_m < 70_000.0, "E {:.0} m, L {:.0} m", m.exposure_m, m.length_m);
}

#[test]
fn a_default_start_is_planned_from_a_feasible_first_horizon() {
    // A default start altitude at the clearance exactly lay inside the 20 m the horizons keep
    // above it, and over level ground the first horizon met no plan: its infeasible solve had
    // flown under the vehicle's least speed. The default keeps a margin above the clearance.
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    let height = |p: Vec2| 300.0 + 600.0 * (-((p.x - 20_000.0).powi(2) + p.y.powi(2)) / 2.5e7).exp();
    let region = Aabb::from_corners(Vec2::new(-10_000.0, -20_000.0), Vec2::new(60_000.0, 20_000.0));
    write_dem(dir.path(), "dem.tif", &region, height);
    let text = r#"{"name": "default-start", "origin": {"lat_deg": 46.5, "lon_deg": 9.0},
        "terrain": {"file": "dem.tif"},
        "area": {"min_km": [-5, -15], "max_km": [50, 15]},
        "start": {"position_km": [0, 0], "heading_deg": 0, "speed_kmh": 110},
        "goal": {"center_km": [45, 0], "radius_km": 3},
        "vehicle": {"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                    "climb_mps": [-3, 6], "min_clearance_m": 120, "ceiling_m": 4000}}"#;
    let s = scenario::from_str_in_dir(text, scenario::Format::Json, dir.path()).expect("scene loads");
    let ground = ground_m(&s, s.start.position_m).expect("ground at the start");
    assert!(s.start.altitude_m >= ground + 120.0 + 20.0, "default start {} m over {ground} m", s.start.altitude_m);
    let p = plan(&s, Method::ThroughOut);
    assert!(p.record.horizons[0].plan.feasible, "the first horizon meets every row");
    assert!(p.reached_goal(), "{:?}", p.record.reason);
    assert_flyable("default-start", &s, &p);
}

#[test]
fn a_default_start_over_rising_ground_keeps_its_clearance() {
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    for (k, grade) in [0.01, 0.02, 0.04, 0.06].into_iter().enumerate() {
        // ground rising eastwards from the start, levelling off at 20 km; the start's
        // altitude is left to its default: the clearance and the start margin above the
        // highest ground within 2 km of the start
        let height = move |p: Vec2| 400.0 + grade * p.x.clamp(0.0, 20_000.0);
        let region = Aabb::from_corners(Vec2::new(-10_000.0, -15_000.0), Vec2::new(50_000.0, 15_000.0));
        let file = format!("slope-{k}.tif");
        write_dem(dir.path(), &file, &region, height);
        let text = format!(
            r#"{{"name": "slope-{k}", "origin": {{"lat_deg": 46.5, "lon_deg": 9.0}},
            "terrain": {{"file": "{file}"}},
            "area": {{"min_km": [-5, -10], "max_km": [45, 10]}},
            "start": {{"position_km": [0, 0], "heading_deg": 0, "speed_kmh": 125}},
            "goal": {{"center_km": [40, 0], "radius_km": 3}},
            "vehicle": {{"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                        "climb_mps": [-5, 5], "min_clearance_m": 100, "ceiling_m": 4000}},
            "threats": []}}"#
        );
        let s = scenario::from_str_in_dir(&text, scenario::Format::Json, dir.path()).expect("scene loads");
        let ground0 = ground_m(&s, s.start.position_m).expect("ground at the start");
        let want = ground0 + grade * 2_000.0 + 100.0 + scenario::START_MARGIN_M;
        assert!((s.start.altitude_m - want).abs() < 1.0, "the default start altitude {} vs {want}", s.start.altitude_m);
        let p = plan(&s, Method::ThroughOut);
        assert!(p.reached_goal(), "slope-{k}: {:?}", p.record.reason);
        assert_flyable(&format!("slope-{k} ({grade})"), &s, &p);
    }
}

#[test]
fn a_start_given_at_the_clearance_itself_climbs_out_over_rising_ground() {
    // A start given at exactly the clearance over ground rising ahead is valid, but it lies
    // under the 20 m the horizons keep above the clearance, and a quadratic segment from
    // level flight cannot rise at once: no plan of the first horizon's program exists, and
    // the flight had stopped within its first second. It now climbs out straight on and
    // hands back to the horizons once above their margin.
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    for (k, (grade, heading_deg)) in
        [(0.0, 0.0), (0.02, 0.0), (0.05, 0.0), (0.08, 0.0), (0.04, 30.0), (0.03, -45.0)].into_iter().enumerate()
    {
        let hill = move |p: Vec2| 250.0 * (-((p.x - 12_000.0).powi(2) + (p.y - 3_000.0).powi(2)) / 1.6e7).exp();
        let height = move |p: Vec2| 400.0 + grade * p.x.clamp(0.0, 20_000.0) + hill(p);
        let region = Aabb::from_corners(Vec2::new(-10_000.0, -15_000.0), Vec2::new(50_000.0, 15_000.0));
        let file = format!("rising-{k}.tif");
        write_dem(dir.path(), &file, &region, height);
        let scene = |altitude: &str| {
            format!(
                r#"{{"name": "rising-{k}", "origin": {{"lat_deg": 46.5, "lon_deg": 9.0}},
                "terrain": {{"file": "{file}"}},
                "area": {{"min_km": [-5, -10], "max_km": [45, 10]}},
                "start": {{"position_km": [0, 0], "heading_deg": {heading_deg}, "speed_kmh": 125{altitude}}},
                "goal": {{"center_km": [40, 0], "radius_km": 3}},
                "vehicle": {{"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                            "climb_mps": [-5, 5], "min_clearance_m": 100, "ceiling_m": 4000}},
                "threats": [{{"kind": "circle", "center_km": [25, -2], "radius_km": 6, "floor_m": 0, "ceiling_m": 1200}}]}}"#
            )
        };
        let probe = scenario::from_str_in_dir(&scene(""), scenario::Format::Json, dir.path()).expect("scene loads");
        let ground = ground_m(&probe, probe.start.position_m).expect("ground at the start");
        let text = scene(&format!(r#", "altitude_m": {}"#, ground + 100.0 + 1e-3));
        let s = scenario::from_str_in_dir(&text, scenario::Format::Json, dir.path())
            .expect("a start at the clearance is valid");
        let p = plan(&s, Method::ThroughOut);
        let name = format!("rising-{k} (grade {grade}, heading {heading_deg}°)");
        assert!(p.reached_goal(), "{name}: {:?}", p.record.reason);
        assert_flyable(&name, &s, &p);
        // the climb-out is the first horizon's plan, and it hands the next one a start from
        // which its program has a plan
        let h = &p.record.horizons;
        assert!(
            h[0].plan.feasible && h[0].plan.segments.iter().all(|sg| sg.duration_s <= 2.0 + 1e-9),
            "{name}: the first horizon climbs out"
        );
        assert!(h.len() > 1 && h[1].plan.feasible, "{name}: the horizon after the climb-out is feasible");
    }
}

#[test]
fn a_start_low_under_the_radar_horizon_stays_low() {
    // radar-horizon started 2 m above its clearance over the sea: the first horizon had no
    // plan, and what its infeasible solve stopped at climbed to 450 m, into the radar's sight
    // (C = 97 against 57 from a start at the clearance). The climb-out hands the horizons a
    // start above their margin, and the plan stays under the horizon.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(path.join("radar-horizon.toml")).expect("the preset's file");
    assert!(text.contains("altitude_m = 600.0"), "setup: the preset starts at 600 m");
    for altitude in [100.0, 102.0, 110.0] {
        let low = text.replace("altitude_m = 600.0", &format!("altitude_m = {altitude}"));
        let s = scenario::from_str_in_dir(&low, scenario::Format::Toml, &path).expect("scene loads");
        let p = plan(&s, Method::ThroughOut);
        assert!(p.reached_goal(), "from {altitude} m: {:?}", p.record.reason);
        assert_flyable("radar-horizon", &s, &p);
        let m = metrics::evaluate(&s, &p.record);
        assert!(m.exposure_m < 100.0, "from {altitude} m: seen for {:.0} m", m.exposure_m);
        assert!(m.length_m < 58_000.0, "from {altitude} m: L {:.0} m", m.length_m);
    }
}

#[test]
fn through_out_stops_before_a_wall_it_cannot_climb_over_and_never_flies_into_it() {
    use uavplan::geometry::Aabb;
    let dir = tempfile::tempdir().expect("temp dir");
    // a wall across the whole map at x = 25 km, 2800 m high, with the ceiling at 2500 m: no
    // altitude clears it and there is no way round
    let height = |p: Vec2| 300.0 + 2_500.0 * (-((p.x - 25_000.0) / 2_000.0).powi(2)).exp();
    let region = Aabb::from_corners(Vec2::new(-10_000.0, -30_000.0), Vec2::new(60_000.0, 30_000.0));
    write_dem(dir.path(), "wall.tif", &region, height);
    let text = r#"{"name": "wall", "origin": {"lat_deg": 46.5, "lon_deg": 9.0},
        "terrain": {"file": "wall.tif"},
        "area": {"min_km": [-5, -25], "max_km": [55, 25]},
        "start": {"position_km": [0, 0], "heading_deg": 0, "speed_kmh": 125, "altitude_m": 600},
        "goal": {"center_km": [50, 0], "radius_km": 3},
        "vehicle": {"speed_kmh": [100, 150], "accel_mps2": [-5, 5], "max_bank_deg": 30,
                    "climb_mps": [-5, 5], "min_clearance_m": 100, "ceiling_m": 2500},
        "threats": []}"#;
    let s = scenario::from_str_in_dir(text, scenario::Format::Json, dir.path()).expect("scene loads");
    let p = plan(&s, Method::ThroughOut);
    assert!(!p.reached_goal(), "nothing clears the wall");
    if !p.record.trajectory.segments().is_empty() {
        assert_flyable("wall", &s, &p);
    }
    let reason = p.record.reason.clone().unwrap_or_default();
    assert!(reason.contains("ground"), "{reason}");
}
