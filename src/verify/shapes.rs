//! The checker's own geometry, in km, written independently of [`crate::threat`]:
//! sectors by bearing difference (not half-planes), polygons by winding number (not crossing
//! number).

use crate::report::result::PlanResult;
use crate::scenario::{FenceFile, ScenarioFile, ThreatFile};
use crate::threat::{MotionModel, ThreatTracks};

/// A static threat area in km.
#[derive(Debug, Clone)]
pub enum Area {
    /// Disc.
    Circle { cx: f64, cy: f64, r: f64 },
    /// Sector: apex, radius, axis and half-opening in radians.
    Sector { cx: f64, cy: f64, r: f64, axis: f64, half: f64 },
    /// Polygon vertices.
    Polygon(Vec<(f64, f64)>),
}

/// The area of a static threat (`None` for moving threats).
pub fn area_of(t: &ThreatFile) -> Option<Area> {
    match t {
        ThreatFile::Circle { center_km, radius_km, .. } => {
            Some(Area::Circle { cx: center_km[0], cy: center_km[1], r: *radius_km })
        }
        ThreatFile::Sector { center_km, radius_km, axis_deg, span_deg, .. } => Some(Area::Sector {
            cx: center_km[0],
            cy: center_km[1],
            r: *radius_km,
            axis: axis_deg.to_radians(),
            half: 0.5 * span_deg.to_radians(),
        }),
        ThreatFile::Polygon { vertices_km, .. } => {
            let mut pts: Vec<(f64, f64)> = vertices_km.iter().map(|p| (p[0], p[1])).collect();
            if pts.len() > 1 && pts.first() == pts.last() {
                pts.pop();
            }
            Some(Area::Polygon(pts))
        }
        // a radar is checked by its line of sight, not as an area
        ThreatFile::MovingCircle { .. } | ThreatFile::Radar { .. } => None,
    }
}

/// The fence as an area.
pub fn fence_area(f: &FenceFile) -> Option<Area> {
    match (&f.min_km, &f.max_km, &f.vertices_km) {
        (Some(a), Some(b), None) => Some(Area::Polygon(vec![(a[0], a[1]), (b[0], a[1]), (b[0], b[1]), (a[0], b[1])])),
        (None, None, Some(vs)) => Some(Area::Polygon(vs.iter().map(|p| (p[0], p[1])).collect())),
        _ => None,
    }
}

fn seg_dist(px: f64, py: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let (dx, dy) = (bx - ax, by - ay);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 { (((px - ax) * dx + (py - ay) * dy) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (px - ax - t * dx).hypot(py - ay - t * dy)
}

/// Distance from `(x, y)` to the closed ring `pts`, km.
fn ring_distance(pts: &[(f64, f64)], x: f64, y: f64) -> f64 {
    (0..pts.len())
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
            seg_dist(x, y, a.0, a.1, b.0, b.1)
        })
        .fold(f64::INFINITY, f64::min)
}

fn winding(pts: &[(f64, f64)], x: f64, y: f64) -> i32 {
    let n = pts.len();
    let mut w = 0;
    for i in 0..n {
        let (ax, ay) = pts[i];
        let (bx, by) = pts[(i + 1) % n];
        let cross = (bx - ax) * (y - ay) - (x - ax) * (by - ay);
        if ay <= y {
            if by > y && cross > 0.0 {
                w += 1;
            }
        } else if by <= y && cross < 0.0 {
            w -= 1;
        }
    }
    w
}

impl Area {
    /// Whether `(x, y)` is in the closed area.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Area::Circle { cx, cy, r } => (x - cx).hypot(y - cy) <= *r,
            Area::Sector { cx, cy, r, axis, half } => {
                let d = (x - cx).hypot(y - cy);
                if d > *r {
                    return false;
                }
                if d == 0.0 || *half >= std::f64::consts::PI {
                    return true;
                }
                let bearing = (y - cy).atan2(x - cx);
                let diff =
                    (bearing - axis + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
                diff.abs() <= *half + 1e-12
            }
            Area::Polygon(pts) => winding(pts, x, y) != 0 || ring_distance(pts, x, y) <= 1e-12,
        }
    }

    /// Distance from any point to the boundary, km (inside or outside).
    pub fn boundary_distance(&self, x: f64, y: f64) -> f64 {
        match self {
            Area::Circle { cx, cy, r } => ((x - cx).hypot(y - cy) - r).abs(),
            Area::Sector { cx, cy, r, axis, half } => {
                let d = (x - cx).hypot(y - cy);
                if *half >= std::f64::consts::PI {
                    return (d - r).abs();
                }
                let bearing = (y - cy).atan2(x - cx);
                let diff =
                    (bearing - axis + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
                // the arc is nearest only to points whose bearing lies within the span
                let arc = if diff.abs() <= *half { (d - r).abs() } else { f64::INFINITY };
                let edge = |a: f64| seg_dist(x, y, *cx, *cy, cx + r * a.cos(), cy + r * a.sin());
                arc.min(edge(axis + half)).min(edge(axis - half))
            }
            Area::Polygon(pts) => ring_distance(pts, x, y),
        }
    }

    /// Distance from an inside point to the boundary, km.
    pub fn depth(&self, x: f64, y: f64) -> f64 {
        match self {
            Area::Circle { cx, cy, r } => r - (x - cx).hypot(y - cy),
            Area::Sector { cx, cy, r, axis, half } => {
                let arc = r - (x - cx).hypot(y - cy);
                if *half >= std::f64::consts::PI {
                    return arc;
                }
                let edge = |a: f64| seg_dist(x, y, *cx, *cy, cx + r * a.cos(), cy + r * a.sin());
                arc.min(edge(axis + half)).min(edge(axis - half))
            }
            Area::Polygon(pts) => ring_distance(pts, x, y),
        }
    }
}

/// One regenerated track: id, radius (km) and centres (km) at the requested times.
pub type Track = (usize, f64, Vec<(f64, f64)>);

/// Tracks of the moving threats at the given times: `(id, radius km, centres km)`, from the
/// scenario, the result's seed and threat motion, with the world step of the scenario.
pub fn tracks(scenario: &ScenarioFile, result: &PlanResult, times: Vec<f64>) -> Result<Vec<Track>, String> {
    let s = crate::scenario::from_file(scenario.clone()).map_err(|e| format!("the scenario is invalid: {e}"))?;
    let model = match result.threat_motion.as_str() {
        "constant_velocity" => MotionModel::ConstantVelocity,
        "random_manoeuvre" => match s.threat_motion {
            m @ MotionModel::RandomManoeuvre { .. } => m,
            MotionModel::ConstantVelocity => MotionModel::RandomManoeuvre {
                speed_max_mps: 50.0 / 3.6,
                accel_max_mps2: 1.0,
                turn_rate_max_radps: 0.2,
                command_hold_s: 10.0,
            },
        },
        other => return Err(format!("unknown threat_motion `{other}`")),
    };
    let movers = s.moving_threats();
    let mut world = ThreatTracks::new(&movers, model, result.seed);
    let dt = s.planner.world_step_s;
    let mut out: Vec<Track> =
        movers.iter().map(|(id, m)| (*id, m.radius_m / 1000.0, Vec::with_capacity(times.len()))).collect();
    let mut prev: Vec<(f64, f64)> = world.states().map(|st| (st.position_m.x / 1e3, st.position_m.y / 1e3)).collect();
    let mut tick: u64 = 0;
    for t in times {
        // advance until the tick after t, interpolating within the step
        while (tick as f64) * dt < t - 1e-9 {
            prev = world.states().map(|st| (st.position_m.x / 1e3, st.position_m.y / 1e3)).collect();
            world.step(dt);
            tick += 1;
        }
        let now: Vec<(f64, f64)> = world.states().map(|st| (st.position_m.x / 1e3, st.position_m.y / 1e3)).collect();
        let t_tick = tick as f64 * dt;
        let f = if tick == 0 { 1.0 } else { (1.0 - (t_tick - t) / dt).clamp(0.0, 1.0) };
        for (k, track) in out.iter_mut().enumerate() {
            let (a, b) = (prev[k], now[k]);
            track.2.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        }
    }
    Ok(out)
}
