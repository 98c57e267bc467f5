//! The checker's own geometry, in km, written independently of [`crate::threat`]:
//! sectors by bearing difference (not half-planes), polygons by winding number (not crossing
//! number).
//!
//! A polygon of more than [`GRIDDED_VERTICES`] vertices is checked through a grid of its
//! edges ([`Grid`]): the winding number along a ray counts only the edges in the cells the
//! ray crosses, and the nearest edge is searched ring by ring of cells outward. The answers
//! are those of looking at every edge; a path past a star of 5 000 vertices costs what the
//! edges near it cost, not 5 000 edge tests per point.

use crate::report::result::PlanResult;
use crate::scenario::{FenceFile, ScenarioFile, ThreatFile};
use crate::threat::{MotionKind, MotionModel, ThreatTracks};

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
    /// A polygon of many vertices, with a grid of its edges.
    Gridded(Box<Grid>),
}

/// Above this many vertices a polygon is checked through a [`Grid`].
pub const GRIDDED_VERTICES: usize = 64;

/// A polygon's edges filed by the cells of a grid over its box: edge `i` (vertex `i` to
/// `i + 1`) is in every cell its segment passes through.
#[derive(Debug, Clone)]
pub struct Grid {
    pts: Vec<(f64, f64)>,
    x0: f64,
    y0: f64,
    cw: f64,
    ch: f64,
    cols: usize,
    rows: usize,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(pts: Vec<(f64, f64)>) -> Self {
        let n = pts.len();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for &(x, y) in &pts {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        let side = ((n as f64).sqrt().ceil() as usize).clamp(1, 256);
        let (cols, rows) = (side, side);
        let cw = ((x1 - x0) / cols as f64).max(1e-9);
        let ch = ((y1 - y0) / rows as f64).max(1e-9);
        let mut g = Self { pts, x0, y0, cw, ch, cols, rows, cells: vec![Vec::new(); cols * rows] };
        for i in 0..n {
            let (a, b) = (g.pts[i], g.pts[(i + 1) % n]);
            // the rows the edge spans, and in each the columns of its part within the row
            let (r0, r1) = (g.row(a.1.min(b.1)), g.row(a.1.max(b.1)));
            for r in r0..=r1 {
                let (lo, hi) = (g.y0 + r as f64 * g.ch, g.y0 + (r + 1) as f64 * g.ch);
                let x_at = |y: f64| if b.1 == a.1 { a.0 } else { a.0 + (y - a.1) * (b.0 - a.0) / (b.1 - a.1) };
                let (ya, yb) = (a.1.min(b.1).max(lo), a.1.max(b.1).min(hi));
                let (xa, xb) = if b.1 == a.1 { (a.0, b.0) } else { (x_at(ya), x_at(yb)) };
                for c in g.col(xa.min(xb))..=g.col(xa.max(xb)) {
                    g.cells[r * cols + c].push(i as u32);
                }
            }
        }
        g
    }

    fn col(&self, x: f64) -> usize {
        (((x - self.x0) / self.cw).floor().max(0.0) as usize).min(self.cols - 1)
    }

    fn row(&self, y: f64) -> usize {
        (((y - self.y0) / self.ch).floor().max(0.0) as usize).min(self.rows - 1)
    }

    fn edge(&self, i: u32) -> ((f64, f64), (f64, f64)) {
        let i = i as usize;
        (self.pts[i], self.pts[(i + 1) % self.pts.len()])
    }

    /// The winding number of the ring around `(x, y)`, along the ray to the nearer side of
    /// the box: each edge the ray crosses is counted in the cell where it crosses the ray.
    fn winding(&self, x: f64, y: f64) -> i32 {
        let y1 = self.y0 + self.rows as f64 * self.ch;
        if y < self.y0 || y > y1 {
            return 0;
        }
        let r = self.row(y);
        let c = self.col(x);
        let right = self.cols - c <= c + 1;
        let mut w = 0;
        let cells: Box<dyn Iterator<Item = usize>> =
            if right { Box::new(c..self.cols) } else { Box::new((0..=c).rev()) };
        for cc in cells {
            for &i in &self.cells[r * self.cols + cc] {
                let ((ax, ay), (bx, by)) = self.edge(i);
                let cross = (bx - ax) * (y - ay) - (x - ax) * (by - ay);
                let up = ay <= y && by > y;
                let down = ay > y && by <= y;
                if !(up || down) {
                    continue;
                }
                // count the edge once: in the cell where it crosses the ray (the ray's own cell
                // for a crossing that rounding puts just behind its start)
                let xc = ax + (y - ay) * (bx - ax) / (by - ay);
                let home = if right { self.col(xc).max(c) } else { self.col(xc).min(c) };
                if home != cc {
                    continue;
                }
                if right {
                    if up && cross > 0.0 {
                        w += 1;
                    } else if down && cross < 0.0 {
                        w -= 1;
                    }
                } else if up && cross < 0.0 {
                    w -= 1;
                } else if down && cross > 0.0 {
                    w += 1;
                }
            }
        }
        w
    }

    /// Distance from `(x, y)` to the ring, searching rings of cells outward until no unseen
    /// cell can hold a nearer edge.
    fn distance(&self, x: f64, y: f64) -> f64 {
        let (c, r) = (self.col(x) as i64, self.row(y) as i64);
        let step = self.cw.min(self.ch);
        let mut best = f64::INFINITY;
        let reach = self.cols.max(self.rows) as i64;
        for k in 0..=reach {
            // every cell k away, on the square ring around (c, r)
            for dr in -k..=k {
                for dc in -k..=k {
                    if dr.abs() != k && dc.abs() != k {
                        continue;
                    }
                    let (rr, cc) = (r + dr, c + dc);
                    if rr < 0 || cc < 0 || rr >= self.rows as i64 || cc >= self.cols as i64 {
                        continue;
                    }
                    for &i in &self.cells[rr as usize * self.cols + cc as usize] {
                        let ((ax, ay), (bx, by)) = self.edge(i);
                        best = best.min(seg_dist(x, y, ax, ay, bx, by));
                    }
                }
            }
            // a cell k + 1 away or farther lies at least k cells from (x, y)
            if best <= k as f64 * step {
                break;
            }
        }
        best
    }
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
            Some(Area::polygon(pts))
        }
        // a radar is checked by its line of sight, not as an area
        ThreatFile::MovingCircle { .. } | ThreatFile::Radar { .. } => None,
    }
}

/// The fence as an area.
pub fn fence_area(f: &FenceFile) -> Option<Area> {
    match (&f.min_km, &f.max_km, &f.vertices_km) {
        (Some(a), Some(b), None) => Some(Area::Polygon(vec![(a[0], a[1]), (b[0], a[1]), (b[0], b[1]), (a[0], b[1])])),
        (None, None, Some(vs)) => Some(Area::polygon(vs.iter().map(|p| (p[0], p[1])).collect())),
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
    /// A polygon through `pts`, gridded when it has more than [`GRIDDED_VERTICES`].
    pub fn polygon(pts: Vec<(f64, f64)>) -> Self {
        if pts.len() > GRIDDED_VERTICES { Area::Gridded(Box::new(Grid::new(pts))) } else { Area::Polygon(pts) }
    }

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
            Area::Gridded(g) => g.winding(x, y) != 0 || g.distance(x, y) <= 1e-12,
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
            Area::Gridded(g) => g.distance(x, y),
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
            Area::Gridded(g) => g.distance(x, y),
        }
    }
}

/// Why the moving threats' tracks cannot be regenerated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TrackError {
    /// The scenario does not validate: nothing to check against.
    InvalidScenario(String),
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
        let s = crate::scenario::from_file_in_plane(scenario.clone())
            .map_err(|e| TrackError::InvalidScenario(e.to_string()))?;
        let model = match result.threat_motion {
            MotionKind::ConstantVelocity => MotionModel::ConstantVelocity,
            MotionKind::RandomManoeuvre => match s.threat_motion {
                m @ MotionModel::RandomManoeuvre { .. } => m,
                MotionModel::ConstantVelocity => MotionModel::RandomManoeuvre {
                    speed_max_mps: 50.0 / 3.6,
                    accel_max_mps2: 1.0,
                    turn_rate_max_radps: 0.2,
                    command_hold_s: 10.0,
                },
            },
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
            Area::Gridded(g) => Area::Polygon(g.pts.clone()).bounds(),
            Area::Polygon(pts) => pts
                .iter()
                .fold((f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY), |(a, b, c, d), p| {
                    (a.min(p.0), b.min(p.1), c.max(p.0), d.max(p.1))
                }),
        }
    }
}
