//! Validation of a parsed km-frame file into a [`Scenario`]: every problem is collected
//! with the path of its field, e.g. `threats[3].radius_km: must be > 0, got -5`, instead of
//! stopping at the first.

use super::error::{Check, ScenarioError, num};
use super::file::{FenceFile, MotionFile, PlannerFile, ScenarioFile, ThreatFile};
use super::limits::*;
use super::vertical::{self, TerrainSource};
use super::{Fence, Goal, PlannerSettings, Scenario, ThreatSpec};
use crate::geo::LocalFrame;
use crate::geometry::{Aabb, Vec2, signed_area_m2};
use crate::threat::{Circle, MotionModel, MovingCircle, Polygon, Sector, Shape};
use crate::units::{deg_to_rad, km_to_m, kmh_to_mps};
use crate::vehicle::{VehicleLimits, VehicleState};
use std::path::PathBuf;

fn v2(p: [f64; 2]) -> Vec2 {
    Vec2::new(km_to_m(p[0]), km_to_m(p[1]))
}

/// Validates a km-frame file, without its terrain (see [`vertical::attach`]).
pub(super) fn validate(file: ScenarioFile) -> Result<Scenario, ScenarioError> {
    let mut ck = Check::default();

    if file.name.trim().is_empty() {
        ck.fail("name", "must not be empty");
    }

    // Area.
    let a = &file.area;
    let area_ok = ck.point("area.min_km", a.min_km) & ck.point("area.max_km", a.max_km);
    let mut area = Aabb::EMPTY;
    if area_ok {
        for (axis, name) in [(0, "x"), (1, "y")] {
            if a.max_km[axis] <= a.min_km[axis] {
                ck.fail(
                    format!("area.max_km[{axis}]"),
                    format!(
                        "must be greater than area.min_km[{axis}] ({name}: {} ≤ {})",
                        a.max_km[axis], a.min_km[axis]
                    ),
                );
            } else if a.max_km[axis] - a.min_km[axis] > MAX_AREA_SIDE_KM {
                ck.fail(
                    format!("area.max_km[{axis}]"),
                    format!(
                        "side {} km is longer than the limit of {MAX_AREA_SIDE_KM} km",
                        a.max_km[axis] - a.min_km[axis]
                    ),
                );
            }
        }
        area = Aabb::from_corners(v2(a.min_km), v2(a.max_km));
    }

    // Vehicle.
    let vf = &file.vehicle;
    let mut vehicle_ok = true;
    let [smin, smax] = vf.speed_kmh;
    if ck.positive("vehicle.speed_kmh[0]", smin) & ck.positive("vehicle.speed_kmh[1]", smax) {
        if smax <= smin {
            ck.fail("vehicle.speed_kmh", format!("range is empty or inverted: [{smin}, {smax}]"));
            vehicle_ok = false;
        } else if smax > 2000.0 {
            ck.fail("vehicle.speed_kmh[1]", format!("must be ≤ 2000 km/h, got {}", num(smax)));
            vehicle_ok = false;
        } else if smin < MIN_SPEED_KMH {
            ck.fail(
                "vehicle.speed_kmh[0]",
                format!(
                    "must be ≥ {MIN_SPEED_KMH} km/h (no fixed wing flies slower; is the unit km/h?), got {}",
                    num(smin)
                ),
            );
            vehicle_ok = false;
        }
    } else {
        vehicle_ok = false;
    }
    let [amin, amax] = vf.accel_mps2;
    if ck.finite("vehicle.accel_mps2[0]", amin) & ck.finite("vehicle.accel_mps2[1]", amax) {
        if amin > 0.0 || amax < 0.0 {
            ck.fail("vehicle.accel_mps2", format!("range must contain 0, got [{amin}, {amax}]"));
            vehicle_ok = false;
        } else if amin >= amax {
            ck.fail("vehicle.accel_mps2", format!("range is empty: [{amin}, {amax}]"));
            vehicle_ok = false;
        }
    } else {
        vehicle_ok = false;
    }
    vehicle_ok &= ck.within("vehicle.max_bank_deg", vf.max_bank_deg, 1.0, 80.0);
    let sensing_range_m = match vf.sensing_range_km {
        Some(r) => {
            ck.positive("vehicle.sensing_range_km", r);
            km_to_m(r)
        }
        None => km_to_m(45.0),
    };
    let vehicle = VehicleLimits {
        speed_min_mps: kmh_to_mps(smin),
        speed_max_mps: kmh_to_mps(smax),
        accel_min_mps2: amin,
        accel_max_mps2: amax,
        max_bank_rad: deg_to_rad(vf.max_bank_deg),
    };

    // Start.
    let s = &file.start;
    let mut start_pos = Vec2::ZERO;
    if ck.point("start.position_km", s.position_km) {
        start_pos = v2(s.position_km);
        if area_ok && !area.is_empty() && !area.contains(start_pos) {
            ck.fail(
                "start.position_km",
                format!("must lie inside the area [{:?}, {:?}] km, got {:?}", a.min_km, a.max_km, s.position_km),
            );
        }
    }
    ck.within("start.heading_deg", s.heading_deg, -MAX_ANGLE_DEG, MAX_ANGLE_DEG);
    if ck.finite("start.speed_kmh", s.speed_kmh) && vehicle_ok && (s.speed_kmh < smin || s.speed_kmh > smax) {
        ck.fail(
            "start.speed_kmh",
            format!("must be within vehicle.speed_kmh [{smin}, {smax}], got {}", num(s.speed_kmh)),
        );
    }
    let start = VehicleState::new(start_pos, deg_to_rad(s.heading_deg), kmh_to_mps(s.speed_kmh));

    // Goal.
    let g = &file.goal;
    let mut goal = Goal { center_m: Vec2::ZERO, radius_m: 1.0 };
    if ck.point("goal.center_km", g.center_km) {
        goal.center_m = v2(g.center_km);
        let dist_km = goal.center_m.distance(start_pos) / 1000.0;
        if dist_km > MAX_AREA_SIDE_KM {
            ck.fail(
                "goal.center_km",
                format!("mission of {dist_km:.0} km is longer than the limit of {MAX_AREA_SIDE_KM} km"),
            );
        }
    }
    if ck.radius("goal.radius_km", g.radius_km) {
        goal.radius_m = km_to_m(g.radius_km);
    }

    // Fence.
    let fence = file.fence.as_ref().and_then(|f| check_fence(&mut ck, f));
    if let Some(fence) = &fence {
        if !fence.contains(start_pos) {
            ck.fail("fence", "the start position lies outside the fence");
        }
        // exactly: a test per half-plane misses a corner that stops short of the circle
        let gap_m = fence.distance_m(goal.center_m);
        if gap_m >= goal.radius_m {
            ck.fail(
                "fence",
                format!(
                    "the arrival circle lies wholly outside the fence: its centre is {:.3} km from the fence, its radius {:.3} km",
                    gap_m / 1000.0,
                    goal.radius_m / 1000.0
                ),
            );
        }
    }

    // Motion model.
    let threat_motion = match &file.threat_motion {
        Some(m) => check_motion(&mut ck, "threat_motion", m),
        None => MotionModel::ConstantVelocity,
    };

    // Threats.
    if file.threats.len() > MAX_THREATS {
        ck.fail("threats", format!("{} threats exceed the limit of {MAX_THREATS}", file.threats.len()));
    }
    let total_vertices: usize = file
        .threats
        .iter()
        .map(|t| match t {
            ThreatFile::Polygon { vertices_km, .. } => vertices_km.len(),
            _ => 0,
        })
        .sum::<usize>()
        + file.fence.as_ref().and_then(|f| f.vertices_km.as_ref()).map_or(0, Vec::len);
    if total_vertices > MAX_TOTAL_VERTICES {
        ck.fail(
            "threats",
            format!("{total_vertices} polygon vertices in all exceed the limit of {MAX_TOTAL_VERTICES}"),
        );
        // checking each polygon would take long; the file is refused anyway
        return Err(ScenarioError::Invalid(ck.problems));
    }
    let mut threats = Vec::with_capacity(file.threats.len());
    for (i, t) in file.threats.iter().enumerate() {
        if let Some(spec) = check_threat(&mut ck, &format!("threats[{i}]"), t, threat_motion) {
            threats.push(spec);
        }
    }

    // Planner.
    let planner = check_planner(&mut ck, &file.planner, start.speed_mps(), &vehicle, vehicle_ok);
    let vertical_limits = vertical::check_limits(&mut ck, &file, vehicle.speed_min_mps);

    if !ck.problems.is_empty() {
        return Err(ScenarioError::Invalid(ck.problems));
    }
    Ok(Scenario {
        name: file.name.clone(),
        description: file.description.clone(),
        area,
        fence,
        start,
        goal,
        vehicle,
        sensing_range_m,
        threats,
        threat_motion,
        planner,
        vertical: vertical_limits,
        terrain: None,
        airspace: None,
        terrain_source: TerrainSource::Dir(PathBuf::from(".")),
        file,
        frame: LocalFrame::default_origin(),
        source: None,
    })
}

fn check_fence(ck: &mut Check, f: &FenceFile) -> Option<Fence> {
    match (&f.min_km, &f.max_km, &f.vertices_km) {
        (Some(lo), Some(hi), None) => {
            if !(ck.point("fence.min_km", *lo) & ck.point("fence.max_km", *hi)) {
                return None;
            }
            if hi[0] <= lo[0] || hi[1] <= lo[1] {
                ck.fail("fence.max_km", format!("must be north-east of fence.min_km, got {lo:?} .. {hi:?}"));
                return None;
            }
            Some(Fence::rectangle(v2(*lo), v2(*hi)))
        }
        (None, None, Some(vs)) => {
            if vs.len() < 3 {
                ck.fail("fence.vertices_km", format!("needs at least 3 vertices, got {}", vs.len()));
                return None;
            }
            let mut ok = true;
            for (k, p) in vs.iter().enumerate() {
                ok &= ck.point(&format!("fence.vertices_km[{k}]"), *p);
            }
            if !ok {
                return None;
            }
            let pts: Vec<Vec2> = vs.iter().map(|p| v2(*p)).collect();
            if !is_convex(&pts) {
                ck.fail("fence.vertices_km", "a fence polygon must be convex and non-degenerate");
                return None;
            }
            Some(Fence::new(pts))
        }
        _ => {
            ck.fail("fence", "give either `min_km` and `max_km` (rectangle) or `vertices_km` (polygon)");
            None
        }
    }
}

fn is_convex(pts: &[Vec2]) -> bool {
    let n = pts.len();
    let mut sign = 0.0f64;
    for i in 0..n {
        let a = pts[i];
        let b = pts[(i + 1) % n];
        let c = pts[(i + 2) % n];
        let cross = (b - a).perp_dot(c - b);
        if cross.abs() < 1e-9 {
            continue;
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return false;
        }
    }
    sign != 0.0 && 2.0 * signed_area_m2(pts).abs() > 1e-6
}

fn check_motion(ck: &mut Check, path: &str, m: &MotionFile) -> MotionModel {
    match m {
        MotionFile::ConstantVelocity => MotionModel::ConstantVelocity,
        MotionFile::RandomManoeuvre { speed_max_kmh, accel_max_mps2, turn_rate_max_radps, command_hold_s } => {
            if ck.positive(&format!("{path}.speed_max_kmh"), *speed_max_kmh) && *speed_max_kmh > MAX_THREAT_SPEED_KMH {
                ck.fail(
                    format!("{path}.speed_max_kmh"),
                    format!(
                        "must be ≤ {MAX_THREAT_SPEED_KMH} km/h (the threat model's range), got {}",
                        num(*speed_max_kmh)
                    ),
                );
            }
            ck.within(&format!("{path}.accel_max_mps2"), *accel_max_mps2, 0.0, 50.0);
            ck.within(&format!("{path}.turn_rate_max_radps"), *turn_rate_max_radps, 0.0, 5.0);
            ck.within(&format!("{path}.command_hold_s"), *command_hold_s, 0.1, 3600.0);
            MotionModel::RandomManoeuvre {
                speed_max_mps: kmh_to_mps(*speed_max_kmh),
                accel_max_mps2: *accel_max_mps2,
                turn_rate_max_radps: *turn_rate_max_radps,
                command_hold_s: *command_hold_s,
            }
        }
    }
}

fn check_threat(ck: &mut Check, path: &str, t: &ThreatFile, default_motion: MotionModel) -> Option<ThreatSpec> {
    let before = ck.problems.len();
    let spec = match t {
        ThreatFile::Circle { center_km, radius_km, floor_m, ceiling_m, name } => {
            ck.point(&format!("{path}.center_km"), *center_km);
            ck.radius(&format!("{path}.radius_km"), *radius_km);
            let (floor_m, ceiling_m) = vertical::check_extent(ck, path, *floor_m, *ceiling_m);
            ThreatSpec::Static {
                name: name.clone(),
                shape: Shape::Circle(Circle::new(v2(*center_km), km_to_m(*radius_km))),
                floor_m,
                ceiling_m,
            }
        }
        ThreatFile::Sector { center_km, radius_km, axis_deg, span_deg, floor_m, ceiling_m, name } => {
            ck.point(&format!("{path}.center_km"), *center_km);
            ck.radius(&format!("{path}.radius_km"), *radius_km);
            ck.within(&format!("{path}.axis_deg"), *axis_deg, -MAX_ANGLE_DEG, MAX_ANGLE_DEG);
            if ck.finite(&format!("{path}.span_deg"), *span_deg) && !(*span_deg > 0.0 && *span_deg <= 360.0) {
                ck.fail(format!("{path}.span_deg"), format!("must be in (0, 360], got {}", num(*span_deg)));
            }
            let (floor_m, ceiling_m) = vertical::check_extent(ck, path, *floor_m, *ceiling_m);
            ThreatSpec::Static {
                name: name.clone(),
                shape: Shape::Sector(Sector::new(
                    v2(*center_km),
                    km_to_m(*radius_km),
                    deg_to_rad(*axis_deg),
                    deg_to_rad(*span_deg),
                )),
                floor_m,
                ceiling_m,
            }
        }
        ThreatFile::Polygon { vertices_km, floor_m, ceiling_m, name } => {
            let vpath = format!("{path}.vertices_km");
            let mut pts: Vec<[f64; 2]> = vertices_km.clone();
            if pts.len() > 1 && pts.first() == pts.last() {
                pts.pop();
            }
            if pts.len() < 3 {
                ck.fail(&vpath, format!("needs at least 3 distinct vertices, got {}", pts.len()));
            } else if pts.len() > MAX_POLYGON_VERTICES {
                ck.fail(&vpath, format!("{} vertices exceed the limit of {MAX_POLYGON_VERTICES}", pts.len()));
            } else {
                let mut ok = true;
                for (k, p) in pts.iter().enumerate() {
                    ok &= ck.point(&format!("{vpath}[{k}]"), *p);
                }
                if ok {
                    let ring: Vec<Vec2> = pts.iter().map(|p| v2(*p)).collect();
                    if let Some(msg) = crate::threat::simple_polygon_problem(&ring) {
                        ck.fail(&vpath, msg);
                    }
                }
            }
            let (floor_m, ceiling_m) = vertical::check_extent(ck, path, *floor_m, *ceiling_m);
            ThreatSpec::Static {
                name: name.clone(),
                shape: Shape::Polygon(Polygon::new(pts.iter().map(|p| v2(*p)).collect())),
                floor_m,
                ceiling_m,
            }
        }
        ThreatFile::Radar { center_km, antenna_agl_m, range_km, min_elevation_deg, floor_m, ceiling_m, name } => {
            return vertical::check_radar(
                ck,
                path,
                *center_km,
                *antenna_agl_m,
                *range_km,
                *min_elevation_deg,
                *floor_m,
                *ceiling_m,
                name.clone(),
            );
        }
        ThreatFile::MovingCircle { center_km, radius_km, velocity_mps, manoeuvre, name } => {
            ck.point(&format!("{path}.center_km"), *center_km);
            ck.radius(&format!("{path}.radius_km"), *radius_km);
            let motion = manoeuvre.as_ref().map(|m| check_motion(ck, &format!("{path}.manoeuvre"), m));
            if ck.pair(&format!("{path}.velocity_mps"), *velocity_mps) {
                let speed_kmh = 3.6 * Vec2::from(*velocity_mps).length();
                let bound_kmh = match motion.unwrap_or(default_motion) {
                    MotionModel::RandomManoeuvre { speed_max_mps, .. } => {
                        (speed_max_mps * 3.6).min(MAX_THREAT_SPEED_KMH)
                    }
                    MotionModel::ConstantVelocity => MAX_THREAT_SPEED_KMH,
                };
                if speed_kmh > bound_kmh + 1e-9 {
                    ck.fail(
                        format!("{path}.velocity_mps"),
                        format!("speed {speed_kmh:.1} km/h exceeds the bound of {bound_kmh} km/h"),
                    );
                }
            }
            ThreatSpec::Moving {
                name: name.clone(),
                threat: MovingCircle {
                    center_m: v2(*center_km),
                    radius_m: km_to_m(*radius_km),
                    velocity_mps: Vec2::from(*velocity_mps),
                    motion,
                },
            }
        }
    };
    (ck.problems.len() == before).then_some(spec)
}

fn check_planner(
    ck: &mut Check,
    p: &PlannerFile,
    start_speed_mps: f64,
    vehicle: &VehicleLimits,
    vehicle_ok: bool,
) -> PlannerSettings {
    let mut s = PlannerSettings::defaults(start_speed_mps);
    if let Some(w) = p.exposure_weight {
        if ck.within("planner.exposure_weight", w, 0.0, 1e6) {
            s.exposure_weight = w;
        }
    }
    if let Some(n) = p.horizon_segments {
        if (1..=6).contains(&n) {
            s.horizon_segments = n;
        } else {
            ck.fail("planner.horizon_segments", format!("must be in [1, 6], got {n}"));
        }
    }
    if let Some(t) = p.segment_time_s {
        if ck.within("planner.segment_time_s", t, 5.0, 3600.0) {
            s.segment_time_s = t;
        }
    }
    if let Some(v) = p.cruise_speed_kmh {
        if ck.finite("planner.cruise_speed_kmh", v) {
            let mps = kmh_to_mps(v);
            if vehicle_ok && (mps < vehicle.speed_min_mps - 1e-9 || mps > vehicle.speed_max_mps + 1e-9) {
                ck.fail("planner.cruise_speed_kmh", format!("must be within vehicle.speed_kmh, got {}", num(v)));
            }
            s.cruise_speed_mps = mps;
        }
    }
    if let Some(n) = p.max_horizons {
        if (1..=1_000_000).contains(&n) {
            s.max_horizons = n;
        } else {
            ck.fail("planner.max_horizons", format!("must be in [1, 1000000], got {n}"));
        }
    }
    if let Some(t) = p.max_planning_time_s {
        if ck.within("planner.max_planning_time_s", t, 0.001, 3600.0) {
            s.max_planning_time_s = t;
        }
    }
    if let Some(m) = p.safety_margin_km {
        if ck.within("planner.safety_margin_km", m, 0.0, 100.0) {
            s.safety_margin_m = km_to_m(m);
        }
    }
    if let Some(b) = p.heading_change_weight {
        if ck.within("planner.heading_change_weight", b, 0.0, 1e6) {
            s.heading_change_weight = b;
        }
    }
    if let Some(g) = p.speed_change_weight {
        if ck.within("planner.speed_change_weight", g, 0.0, 1e6) {
            s.speed_change_weight = g;
        }
    }
    if let Some(r) = p.risk_threshold {
        if ck.within("planner.risk_threshold", r, 0.0, 1.0) {
            s.risk_threshold = r;
        }
    }
    if let Some(g) = p.global_guidance {
        s.global_guidance = g;
    }
    if let Some(dt) = p.world_step_s {
        if ck.within("planner.world_step_s", dt, 0.001, 10.0) {
            s.world_step_s = dt;
        }
    }
    s
}
