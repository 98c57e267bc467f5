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
    /// Sector: apex, radius, axis and half-opening in radians, and the tips of its two
    /// edges (`axis ∓ half`), computed once ([`Area::sector`]).
    Sector { cx: f64, cy: f64, r: f64, axis: f64, half: f64, tips: [(f64, f64); 2] },
    /// Polygon vertices.
    Polygon(Vec<(f64, f64)>),
}

/// The area of a static threat (`None` for moving threats).
pub fn area_of(t: &ThreatFile) -> Option<Area> {
    match t {
        ThreatFile::Circle { center_km, radius_km, .. } => {
            Some(Area::Circle { cx: center_km[0], cy: center_km[1], r: *radius_km })
        }
        ThreatFile::Sector { center_km, radius_km, axis_deg, span_deg, .. } => Some(Area::sector(
            center_km[0],
            center_km[1],
            *radius_km,
            axis_deg.to_radians(),
            0.5 * span_deg.to_radians(),
        )),
        ThreatFile::Polygon { vertices_km, .. } => {
            let mut pts: Vec<(f64, f64)> = vertices_km.iter().map(|p| (p[0], p[1])).collect();
            if pts.len() > 1 && pts.first() == pts.last() {
                pts.pop();
            }
            Some(Area::Polygon(pts))
        }
        ThreatFile::MovingCircle { .. } => None,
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

/// Length of `(dx, dy)`: coordinates within the checker's range (±10 000 km, checked first)
/// cannot overflow the squares, so the plain square root does what `hypot` does at a
/// fraction of its cost.
pub fn len(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

fn seg_dist(px: f64, py: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let (dx, dy) = (bx - ax, by - ay);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 { (((px - ax) * dx + (py - ay) * dy) / l2).clamp(0.0, 1.0) } else { 0.0 };
    len(px - ax - t * dx, py - ay - t * dy)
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
    /// A sector with apex `(cx, cy)`, radius `r`, axis and half-opening in radians.
    pub fn sector(cx: f64, cy: f64, r: f64, axis: f64, half: f64) -> Self {
        let tip = |a: f64| (cx + r * a.cos(), cy + r * a.sin());
        Area::Sector { cx, cy, r, axis, half, tips: [tip(axis - half), tip(axis + half)] }
    }

    /// Whether `(x, y)` is in the closed area.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Area::Circle { cx, cy, r } => len(x - cx, y - cy) <= *r,
            Area::Sector { cx, cy, r, axis, half, .. } => {
                let d = len(x - cx, y - cy);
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
            Area::Circle { cx, cy, r } => (len(x - cx, y - cy) - r).abs(),
            Area::Sector { cx, cy, r, axis, half, tips } => {
                let d = len(x - cx, y - cy);
                if *half >= std::f64::consts::PI {
                    return (d - r).abs();
                }
                let bearing = (y - cy).atan2(x - cx);
                let diff =
                    (bearing - axis + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
                // the arc is nearest only to points whose bearing lies within the span
                let arc = if diff.abs() <= *half { (d - r).abs() } else { f64::INFINITY };
                let edge = |t: (f64, f64)| seg_dist(x, y, *cx, *cy, t.0, t.1);
                arc.min(edge(tips[0])).min(edge(tips[1]))
            }
            Area::Polygon(pts) => ring_distance(pts, x, y),
        }
    }

    /// Distance from an inside point to the boundary, km.
    pub fn depth(&self, x: f64, y: f64) -> f64 {
        match self {
            Area::Circle { cx, cy, r } => r - len(x - cx, y - cy),
            Area::Sector { cx, cy, r, half, tips, .. } => {
                let arc = r - len(x - cx, y - cy);
                if *half >= std::f64::consts::PI {
                    return arc;
                }
                let edge = |t: (f64, f64)| seg_dist(x, y, *cx, *cy, t.0, t.1);
                arc.min(edge(tips[0])).min(edge(tips[1]))
            }
            Area::Polygon(pts) => ring_distance(pts, x, y),
        }
    }
}

/// Why the moving threats' tracks cannot be regenerated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TrackError {
    /// The scenario does not validate: nothing to check against.
    InvalidScenario(String),
    /// The result names a motion model the checker does not know: the result is at fault.
    UnknownMotion(String),
}

/// The moving threats of a scenario as the world model moves them, walked forward in time:
/// [`Walker::at`] gives every threat's centre at a time no earlier than the last one asked
/// for, stepping the world only as far as needed, so that memory stays one position per
/// threat however many samples a result holds.
pub struct Walker {
    world: ThreatTracks,
    dt_s: f64,
    tick: u64,
    prev: Vec<(f64, f64)>,
    now: Vec<(f64, f64)>,
    /// `(id, radius km)` of each threat, in the world's order.
    pub threats: Vec<(usize, f64)>,
}

impl Walker {
    /// The tracks of `scenario`'s moving threats with the result's seed and threat motion, with
    /// the world step of the scenario.
    pub fn new(scenario: &ScenarioFile, result: &PlanResult) -> Result<Self, TrackError> {
        let s = crate::scenario::from_file(scenario.clone()).map_err(|e| TrackError::InvalidScenario(e.to_string()))?;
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
            other => return Err(TrackError::UnknownMotion(other.to_string())),
        };
        let movers = s.moving_threats();
        let world = ThreatTracks::new(&movers, model, result.seed);
        let centres = |w: &ThreatTracks| -> Vec<(f64, f64)> {
            w.states().map(|st| (st.position_m.x / 1e3, st.position_m.y / 1e3)).collect()
        };
        let prev = centres(&world);
        Ok(Self {
            threats: movers.iter().map(|(id, m)| (*id, m.radius_m / 1000.0)).collect(),
            now: prev.clone(),
            prev,
            world,
            dt_s: s.planner.world_step_s,
            tick: 0,
        })
    }

    /// World step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Every threat's centre (km) at `t_s`, interpolated within the world step; a time earlier
    /// than the last one asked for gives the position in the step reached (the result's times
    /// go backwards only when it is broken, which the time check reports).
    pub fn at(&mut self, t_s: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        // advance until the tick after t, interpolating within the step
        while (self.tick as f64) * self.dt_s < t_s - 1e-9 {
            std::mem::swap(&mut self.prev, &mut self.now);
            self.world.step(self.dt_s);
            self.tick += 1;
            self.now.clear();
            self.now.extend(self.world.states().map(|st| (st.position_m.x / 1e3, st.position_m.y / 1e3)));
        }
        let t_tick = self.tick as f64 * self.dt_s;
        let f = if self.tick == 0 { 1.0 } else { (1.0 - (t_tick - t_s) / self.dt_s).clamp(0.0, 1.0) };
        self.prev.iter().zip(&self.now).map(move |(a, b)| (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)))
    }
}

impl Area {
    /// A box around the area, km: `(min_x, min_y, max_x, max_y)`.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        match self {
            Area::Circle { cx, cy, r } | Area::Sector { cx, cy, r, .. } => (cx - r, cy - r, cx + r, cy + r),
            Area::Polygon(pts) => pts
                .iter()
                .fold((f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY), |(a, b, c, d), p| {
                    (a.min(p.0), b.min(p.1), c.max(p.0), d.max(p.1))
                }),
        }
    }
}
