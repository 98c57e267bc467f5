//! The `.plan` mission: waypoints along the flown path whose straight legs keep to it and
//! clear of what it clears, how the mission ends, and the check of every leg as drawn before
//! the file is written.
//!
//! # Waypoints
//! An autopilot flies a straight leg between two waypoints, not the planner's curve. The
//! waypoints are therefore chosen along the flown path (the result's segments, flattened to
//! within 5 cm) so that every leg
//!
//! - (a) stays within [`LEG_TOLERANCE_M`] of the flown path, as a tool draws it: straight in
//!   latitude and longitude, and as a geodesic (the worse of the two counts);
//! - (b) enters no static threat, and no exported outline of one (`outline.rs`), that
//!   the flown path between the same two waypoints does not enter, and keeps at least the
//!   clearance that stretch of the flown path keeps from it, less [`LEG_TOLERANCE_M`];
//! - (c) stays inside the fence and its exported outline where the flown path does.
//!
//! `--waypoint-spacing-km` is the longest distance flown between two waypoints: from each
//! waypoint the next is the farthest point within it whose leg passes `Checker::check_leg`, found by
//! halving where the longest leg fails (near a threat, in a turn). Every chosen leg is then
//! checked once more, independently of how it was chosen (`Checker::verify_legs`): points every
//! [`CHECK_STEP_M`] along both drawings of the leg, tested against the planner's shapes, the
//! exported outlines in latitude and longitude as a tool reads them, the fence circles as
//! geodesic circles, and the flown path. Whatever does not hold is reported as a warning.
//!
//! # Altitude
//! Each [`Waypoint`] carries its own altitude. Today every waypoint flies at the export
//! altitude above home; when altitude becomes a planned dimension, waypoints will carry the
//! planned altitude and `Checker::check_leg` gains a terrain term (the leg's clearance above the
//! terrain between its two altitudes), next to the horizontal ones.
//!
//! # The mission's end
//! See [`MissionEnd`]: a loiter (default), a landing, or a return along the flown path.

use super::edges::EdgeIndex;
use super::outline::render_deviation_m;
use super::{FenceCircle, Mission, MissionEnd};
use crate::geo::{GeoPoint, LocalFrame};
use crate::geometry::{Aabb, Vec2, point_segment_distance};
use crate::scenario::Fence;
use crate::threat::{Shape, ThreatField};
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

/// Largest distance of a leg, as drawn, from the flown path, and how much of the flown
/// path's clearance from a threat a leg may give up, m.
pub const LEG_TOLERANCE_M: f64 = 10.0;

/// Spacing of the points at which the final check tests each leg, m.
pub const CHECK_STEP_M: f64 = 5.0;

/// Radius of the final loiter as a multiple of the tightest turn at cruise speed.
pub const LOITER_RADIUS_TURN_RATIO: f64 = 2.0;

/// Glide slope below which a landing approach from the export altitude counts as flyable,
/// degrees (PX4's default `FW_LND_ANG`, and a usual ArduPlane approach).
pub const LANDING_GLIDE_DEG: f64 = 5.0;

/// Deviation the waypoints are chosen for, m: nine tenths of [`LEG_TOLERANCE_M`], which the
/// final check holds them to.
const SELECTION_DEVIATION_M: f64 = 0.9 * LEG_TOLERANCE_M;

/// Chord tolerance of the flattened flown path, m.
const FLATTEN_TOLERANCE_M: f64 = 0.05;

/// Longest piece of the flattened flown path, m: waypoints sit on its vertices.
const PIECE_MAX_M: f64 = 25.0;

/// Most points of the flattened flown path (its pieces grow beyond [`PIECE_MAX_M`] on a path
/// longer than 25 000 km, which no scenario the validator accepts flies).
const MAX_POINTS: f64 = 1e6;

/// Distance within which a piece of the flown path records its clearance from an area, m.
/// Beyond it the flown path's clearance is taken as this (a leg within [`LEG_TOLERANCE_M`]
/// of the path keeps more than enough).
const REACH_M: f64 = 4.0 * LEG_TOLERANCE_M;

/// A mission waypoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Position, WGS84.
    pub position: GeoPoint,
    /// Position in the scenario's plane, m.
    pub position_m: Vec2,
    /// Altitude above home, m (MAV_FRAME_GLOBAL_RELATIVE_ALT). Today the export altitude
    /// at every waypoint; a planner with terrain will give each its own.
    pub altitude_m: f64,
    /// Distance flown from the start to here, m (along the flown path; the mission's end
    /// items beyond the arrival count on from the arrival).
    pub along_m: f64,
}

/// How the mission ends, as written.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EndItems {
    /// MAV_CMD_NAV_LOITER_UNLIM round `center` (after the last waypoint).
    Loiter {
        /// Centre of the loiter circle.
        center: Waypoint,
        /// Radius, m (clockwise).
        radius_m: f64,
    },
    /// MAV_CMD_DO_LAND_START, then MAV_CMD_NAV_LAND at `at`, on the ground at home's
    /// elevation (the planner knows no terrain).
    Land {
        /// Where to land: the arrival point.
        at: Waypoint,
    },
    /// The outbound waypoints again in reverse order (the flown path backwards), then a
    /// loiter over the start.
    Return {
        /// Waypoints from the arrival back to the start.
        waypoints: Vec<Waypoint>,
        /// Centre of the loiter over the start.
        center: Waypoint,
        /// Radius, m.
        radius_m: f64,
    },
}

/// One leg's check.
#[derive(Debug, Clone, PartialEq)]
pub struct LegCheck {
    /// Largest distance of the leg, as drawn, from the flown path between its waypoints, m.
    pub deviation_m: f64,
    /// The worst shortfall of clearance: what, the leg's clearance and the flown path's
    /// there, m (a negative leg clearance: the leg enters it).
    pub shortfall: Option<(String, f64, f64)>,
    /// Whether the leg leaves the fence (or its exported outline) where the flown path
    /// stays inside.
    pub leaves_fence: bool,
}

impl LegCheck {
    /// Whether the leg keeps every rule.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.deviation_m <= LEG_TOLERANCE_M && self.shortfall.is_none() && !self.leaves_fence
    }

    /// Whether the leg keeps every rule with the deviation held to [`SELECTION_DEVIATION_M`],
    /// as the waypoints are chosen: the final check samples the drawings more densely than
    /// this one and must not find a leg a hair over the tolerance.
    fn chosen(&self) -> bool {
        self.deviation_m <= SELECTION_DEVIATION_M && self.ok()
    }
}

/// What the check of the chosen legs found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LegsReport {
    /// Legs checked.
    pub legs: usize,
    /// Points tested along them.
    pub points: usize,
    /// Largest distance of a leg point from the flown path, m.
    pub deviation_max_m: f64,
    /// The smallest clearance of a leg from a threat the flown path clears there, with that
    /// threat and the flown path's clearance from it, m.
    pub closest: Option<(String, f64, f64)>,
    /// Every rule broken, in words.
    pub problems: Vec<String>,
}

/// The mission as written to a `.plan`.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionPlan {
    /// Waypoints from the start to the arrival, in order.
    pub waypoints: Vec<Waypoint>,
    /// The items after the last waypoint.
    pub end: EndItems,
    /// The check of every leg as drawn.
    pub report: LegsReport,
    /// Remarks.
    pub notes: Vec<String>,
    /// Rules that could not be kept, and hazards the crew must know.
    pub warnings: Vec<String>,
}

/// Something the mission keeps clear of, in the plane: a threat as the planner has it, or
/// an exported outline of one as a tool draws it.
#[derive(Debug, Clone)]
pub(super) struct Area {
    /// Name for messages: `threat 2`, `the exported outline of threat 2`, ….
    pub label: String,
    /// The scenario's id of the threat it stands for.
    pub threat: usize,
    /// Whether it is an export of a moving threat (where it starts).
    pub moving: bool,
    /// Shape containing the area as drawn, m.
    pub shape: Shape,
    /// The area as drawn lies within this distance of `shape`, m.
    pub slack_m: f64,
    /// How a tool tests a point against it.
    pub drawn: Drawn,
    /// A polygon's edges, indexed.
    edges: Option<EdgeIndex>,
}

/// How a tool draws an area.
#[derive(Debug, Clone)]
pub(super) enum Drawn {
    /// The planner's own shape.
    Plane,
    /// A ring straight in latitude and longitude (GeoJSON, KML, a `.plan` fence polygon),
    /// indexed in (longitude, latitude).
    Ring(EdgeIndex),
    /// A geodesic circle (a `.plan` fence circle): centre and radius, m.
    Circle(GeoPoint, f64),
}

/// The index of a ring of positions in (longitude, latitude), as GeoJSON and the
/// autopilots' fences read a polygon: straight edges in those coordinates.
pub(super) fn latlon_index(ring: &[GeoPoint]) -> EdgeIndex {
    EdgeIndex::new(ring.iter().map(|p| lonlat(*p)).collect())
}

fn lonlat(p: GeoPoint) -> Vec2 {
    Vec2::new(p.lon_deg, p.lat_deg)
}

impl Area {
    pub(super) fn new(label: String, threat: usize, moving: bool, shape: Shape, slack_m: f64, drawn: Drawn) -> Self {
        let edges = match &shape {
            Shape::Polygon(p) => Some(EdgeIndex::new(p.vertices_m().to_vec())),
            _ => None,
        };
        Self { label, threat, moving, shape, slack_m, drawn, edges }
    }

    /// Distance of the segment `a`–`b` from the shape when below `cap_m`: negative when it
    /// touches or enters the shape, `cap_m` when farther.
    fn segment_distance_m(&self, a: Vec2, b: Vec2, cap_m: f64) -> f64 {
        match &self.edges {
            Some(e) => e.segment_distance(a, b, cap_m),
            None => self.shape.segment_distance_m(a, b).map_or(-1.0, |d| d.min(cap_m)),
        }
    }

    /// Signed distance of `q` from the shape's boundary (negative inside), clamped to
    /// `±cap_m`.
    fn signed_distance_m(&self, q: Vec2, cap_m: f64) -> f64 {
        match &self.edges {
            Some(e) => e.point_distance(q, cap_m),
            None => self.shape.signed_distance_m(q).clamp(-cap_m, cap_m),
        }
    }

    /// Whether a tool finds `p` (also given in the plane, `q`) inside.
    fn drawn_contains(&self, q: Vec2, p: GeoPoint, geodesic: &Geodesic) -> bool {
        match &self.drawn {
            Drawn::Plane => self.edges.as_ref().map_or_else(|| self.shape.contains(q), |e| e.contains(q)),
            Drawn::Ring(ring) => ring.contains(lonlat(p)),
            Drawn::Circle(c, r) => {
                let s: f64 = geodesic.inverse(c.lat_deg, c.lon_deg, p.lat_deg, p.lon_deg);
                s <= *r
            }
        }
    }
}

/// A region the mission stays inside: the fence, or its exported outline.
#[derive(Debug, Clone)]
pub(super) struct FenceArea {
    /// Name for messages.
    pub label: String,
    /// A convex polygon inside the region as drawn, shrunk by `margin_m` (m).
    pub fence: Fence,
    /// The region as drawn contains `fence` shrunk by this, m.
    pub margin_m: f64,
    /// How a tool draws it (`None`: the planner's own fence), indexed in (longitude,
    /// latitude).
    pub ring: Option<EdgeIndex>,
}

impl FenceArea {
    /// Distance of `p` inside the fence polygon (negative outside; exact inside a convex
    /// polygon), m.
    fn depth_m(&self, p: Vec2) -> f64 {
        self.fence.halfplanes().iter().map(|(n, c)| c - n.dot(p)).fold(f64::INFINITY, f64::min)
    }

    /// Whether a tool finds `p` (`q` in the plane) inside.
    fn contains(&self, q: Vec2, p: GeoPoint) -> bool {
        match &self.ring {
            Some(ring) => ring.contains(lonlat(p)),
            None => self.fence.contains(q),
        }
    }
}

/// The flown path flattened, and what is near it.
struct FlownPath {
    points: Vec<Vec2>,
    /// Distance flown to each point, m.
    along_m: Vec<f64>,
    /// For each piece (`points[i]`–`points[i + 1]`): the areas within reach and the
    /// piece's distance from their shape, m (negative: it touches or enters the shape).
    near: Vec<Vec<(usize, f64)>>,
    /// For each point: the areas a tool finds it inside.
    inside: Vec<Vec<usize>>,
    /// For each point: whether it lies inside each fence area as drawn.
    in_fence: Vec<Vec<bool>>,
}

/// Everything the legs are checked against.
pub(super) struct Checker<'a> {
    frame: &'a LocalFrame,
    geodesic: Geodesic,
    areas: Vec<Area>,
    field: ThreatField,
    fences: Vec<FenceArea>,
    slack_max_m: f64,
    path: FlownPath,
}

impl<'a> Checker<'a> {
    pub(super) fn new(frame: &'a LocalFrame, points: Vec<Vec2>, areas: Vec<Area>, fences: Vec<FenceArea>) -> Self {
        let geodesic = Geodesic::wgs84();
        let field = ThreatField::new(areas.iter().enumerate().map(|(k, a)| (k, a.shape.clone())).collect());
        let slack_max_m = areas.iter().map(|a| a.slack_m).fold(0.0, f64::max);
        let mut along_m = Vec::with_capacity(points.len());
        let mut total = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                total += p.distance(points[i - 1]);
            }
            along_m.push(total);
        }
        let geo: Vec<GeoPoint> = points.iter().map(|p| frame.to_geo(*p)).collect();
        let mut near = Vec::with_capacity(points.len().saturating_sub(1));
        let mut inside: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
        for w in 0..points.len().saturating_sub(1) {
            let (a, b) = (points[w], points[w + 1]);
            let region = Aabb::from_points([a, b]).inflated(REACH_M + slack_max_m);
            let mut here = Vec::new();
            field.for_each_near(&region, |k| {
                let id = field.id(k);
                let d = areas[id].segment_distance_m(a, b, REACH_M + areas[id].slack_m + 1.0);
                if d <= REACH_M + areas[id].slack_m {
                    here.push((id, d));
                }
                // only an area the piece comes within its slack of can hold its ends
                if d <= areas[id].slack_m {
                    for (i, q) in [(w, a), (w + 1, b)] {
                        if !inside[i].contains(&id) && areas[id].drawn_contains(q, geo[i], &geodesic) {
                            inside[i].push(id);
                        }
                    }
                }
            });
            near.push(here);
        }
        let in_fence =
            points.iter().zip(&geo).map(|(q, p)| fences.iter().map(|f| f.contains(*q, *p)).collect()).collect();
        let path = FlownPath { points, along_m, near, inside, in_fence };
        Self { frame, geodesic, areas, field, fences, slack_max_m, path }
    }

    /// The flown path's clearance from each area within reach between points `i` and `j`,
    /// less the area's slack, m (negative or zero: the flown path enters it there).
    fn stretch_clearance(&self, i: usize, j: usize) -> Vec<(usize, f64)> {
        let mut out: Vec<(usize, f64)> = Vec::new();
        for piece in &self.path.near[i..j] {
            for &(k, d) in piece {
                let d = d - self.areas[k].slack_m;
                match out.iter_mut().find(|e| e.0 == k) {
                    Some(e) => e.1 = e.1.min(d),
                    None => out.push((k, d)),
                }
            }
        }
        out
    }

    /// Checks the straight leg from point `i` to point `j` of the flown path (rules (a) to
    /// (c) of the module docs), in the plane with the drawings' deviation as a margin.
    ///
    /// This is where a terrain check will join: with altitudes at both waypoints, the leg's
    /// lowest clearance above the terrain beneath it against the flown path's.
    fn check_leg(&self, i: usize, j: usize) -> LegCheck {
        let pts = &self.path.points;
        let (a, b) = (pts[i], pts[j]);
        let render = render_deviation_m(self.frame, &self.geodesic, a, b);
        let stretch_dev = pts[i..=j].iter().map(|p| point_segment_distance(*p, a, b)).fold(0.0, f64::max);
        let deviation_m = stretch_dev + render + FLATTEN_TOLERANCE_M;
        let stretch = self.stretch_clearance(i, j);
        let mut shortfall: Option<(String, f64, f64)> = None;
        let region = Aabb::from_points([a, b]).inflated(REACH_M + self.slack_max_m + render);
        self.field.for_each_near(&region, |k| {
            let id = self.field.id(k);
            let area = &self.areas[id];
            let path_clear = stretch.iter().find(|e| e.0 == id).map_or(REACH_M, |e| e.1);
            if path_clear <= 0.0 {
                return;
            }
            let leg_clear = area.segment_distance_m(a, b, REACH_M + render + area.slack_m) - render - area.slack_m;
            let required = (path_clear.min(REACH_M) - LEG_TOLERANCE_M).max(0.0);
            if leg_clear <= required && shortfall.as_ref().is_none_or(|s| leg_clear - required < s.1 - s.2) {
                shortfall = Some((area.label.clone(), leg_clear, path_clear));
            }
        });
        let mut leaves_fence = false;
        for (f, fence) in self.fences.iter().enumerate() {
            let path_inside = self.path.in_fence[i..=j].iter().all(|v| v[f]);
            // a convex region holds a straight leg when it holds both ends
            if path_inside && fence.depth_m(a).min(fence.depth_m(b)) < fence.margin_m + render {
                leaves_fence = true;
            }
        }
        LegCheck { deviation_m, shortfall, leaves_fence }
    }

    /// Point indices of the waypoints: the first point, then from each waypoint the farthest
    /// point at most `spacing_m` further along whose leg passes [`Self::check_leg`] (the
    /// longest leg, else found by halving), and the last point. Also returns how many legs
    /// were shortened by the check and the legs no spacing could make pass.
    fn choose(&self, spacing_m: f64) -> (Vec<usize>, usize, Vec<(usize, usize, LegCheck)>) {
        let n = self.path.points.len();
        let mut out = vec![0];
        let mut shortened = 0;
        let mut failed = Vec::new();
        let mut i = 0;
        while i + 1 < n {
            let reach = self.path.along_m[i] + spacing_m + 1e-9;
            // the farthest point within the spacing (at least the next one)
            let far = self.path.along_m.partition_point(|s| *s <= reach).saturating_sub(1).max(i + 1).min(n - 1);
            let next = if self.check_leg(i, far).chosen() {
                far
            } else {
                let first = self.check_leg(i, i + 1);
                if first.chosen() {
                    let (mut lo, mut hi) = (i + 1, far);
                    while hi - lo > 1 {
                        let mid = lo + (hi - lo) / 2;
                        if self.check_leg(i, mid).chosen() {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    lo
                } else {
                    failed.push((i, i + 1, first));
                    i + 1
                }
            };
            if next < far {
                shortened += 1;
            }
            out.push(next);
            i = next;
        }
        (out, shortened, failed)
    }

    /// The waypoint at point `i`.
    fn waypoint(&self, i: usize, altitude_m: f64) -> Waypoint {
        let p = self.path.points[i];
        Waypoint { position: self.frame.to_geo(p), position_m: p, altitude_m, along_m: self.path.along_m[i] }
    }

    /// Areas a disc of `radius_m` round `c` reaches into, with how far (m), leaving out the
    /// areas `exempt` (those the mission is in anyway); and the fences it leaves.
    fn disc_overlaps(&self, c: Vec2, radius_m: f64, exempt: &[usize]) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        let region = Aabb::around(c, radius_m + self.slack_max_m);
        self.field.for_each_near(&region, |k| {
            let id = self.field.id(k);
            if exempt.contains(&id) {
                return;
            }
            let a = &self.areas[id];
            let over = radius_m + a.slack_m - a.shape.signed_distance_m(c);
            if over >= 0.0 {
                out.push((a.label.clone(), over));
            }
        });
        for f in &self.fences {
            let over = radius_m + f.margin_m - f.depth_m(c);
            if over >= 0.0 {
                out.push((f.label.clone(), over));
            }
        }
        out
    }

    /// Areas whose shape contains `p` (the mission is in them there anyway).
    fn areas_at(&self, p: Vec2) -> Vec<usize> {
        let mut out = Vec::new();
        self.field.for_each_near(&Aabb::from_corners(p, p).inflated(self.slack_max_m), |k| {
            let id = self.field.id(k);
            let a = &self.areas[id];
            if a.shape.signed_distance_m(p) <= a.slack_m {
                out.push(id);
            }
        });
        out
    }

    /// Areas the straight line from `a` to `b` (as drawn) enters, leaving out `exempt`,
    /// with the length inside the planner's shape, m.
    fn line_enters(&self, a: Vec2, b: Vec2, exempt: &[usize]) -> Vec<(String, f64)> {
        let render = render_deviation_m(self.frame, &self.geodesic, a, b);
        let mut out = Vec::new();
        self.field.for_each_near(&Aabb::from_points([a, b]).inflated(self.slack_max_m + render), |k| {
            let id = self.field.id(k);
            if exempt.contains(&id) {
                return;
            }
            let area = &self.areas[id];
            if area.shape.segment_distance_m(a, b).is_none_or(|d| d <= render + area.slack_m) {
                out.push((area.label.clone(), area.shape.inside_length_m(a, b)));
            }
        });
        out
    }

    /// Tests every leg between consecutive waypoints (given as point indices) at points every
    /// [`CHECK_STEP_M`] along both of its drawings, against the areas as a tool draws them,
    /// the fences and the flown path between the two waypoints.
    fn verify_legs(&self, idx: &[usize]) -> LegsReport {
        let mut report = LegsReport { legs: idx.len().saturating_sub(1), ..LegsReport::default() };
        let pts = &self.path.points;
        for w in idx.windows(2) {
            let (i, j) = (w[0], w[1]);
            let (a, b) = (pts[i], pts[j]);
            let (ga, gb) = (self.frame.to_geo(a), self.frame.to_geo(b));
            let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
                self.geodesic.inverse(ga.lat_deg, ga.lon_deg, gb.lat_deg, gb.lon_deg);
            let n = ((s12 / CHECK_STEP_M).ceil() as usize).max(1);
            // what the flown path between the two waypoints enters, and its clearances
            let stretch = self.stretch_clearance(i, j);
            let entered: Vec<usize> = {
                let mut e: Vec<usize> = self.path.inside[i..=j].iter().flatten().copied().collect();
                e.extend(stretch.iter().filter(|s| s.1 <= 0.0).map(|s| s.0));
                e.sort_unstable();
                e.dedup();
                e
            };
            let fences_held: Vec<bool> =
                (0..self.fences.len()).map(|f| self.path.in_fence[i..=j].iter().all(|v| v[f])).collect();
            for k in 0..=n {
                let f = k as f64 / n as f64;
                let straight = GeoPoint::new(
                    ga.lat_deg + f * (gb.lat_deg - ga.lat_deg),
                    ga.lon_deg + f * (gb.lon_deg - ga.lon_deg),
                );
                let (lat, lon): (f64, f64) = self.geodesic.direct(ga.lat_deg, ga.lon_deg, azi1, f * s12);
                for p in [straight, GeoPoint::new(lat, lon)] {
                    report.points += 1;
                    let q = self.frame.to_local_m(p);
                    let dev = pts[i..j]
                        .iter()
                        .zip(&pts[i + 1..=j])
                        .map(|(u, v)| point_segment_distance(q, *u, *v))
                        .fold(f64::INFINITY, f64::min)
                        + FLATTEN_TOLERANCE_M;
                    let dev = if i == j { q.distance(a) } else { dev };
                    report.deviation_max_m = report.deviation_max_m.max(dev);
                    if dev > LEG_TOLERANCE_M {
                        report.problems.push(format!(
                            "the leg to waypoint {} strays {dev:.1} m from the flown path (at {p})",
                            idx.iter().position(|x| *x == j).unwrap_or(0) + 1
                        ));
                    }
                    self.field.for_each_near(&Aabb::from_corners(q, q).inflated(REACH_M + self.slack_max_m), |k| {
                        let id = self.field.id(k);
                        let area = &self.areas[id];
                        if entered.contains(&id) {
                            return;
                        }
                        let path_clear = stretch.iter().find(|e| e.0 == id).map_or(REACH_M, |e| e.1);
                        if area.drawn_contains(q, p, &self.geodesic) {
                            report.problems.push(format!(
                                "a leg enters {} at {p}, which the flown path there does not",
                                area.label
                            ));
                        } else if matches!(area.drawn, Drawn::Plane) {
                            let clear = area.signed_distance_m(q, REACH_M + 1.0);
                            if clear < path_clear.min(REACH_M) - LEG_TOLERANCE_M - 1e-6 {
                                report.problems.push(format!(
                                    "a leg passes {clear:.1} m from {} at {p}, where the flown path keeps {path_clear:.1} m",
                                    area.label
                                ));
                            }
                            if clear < REACH_M && report.closest.as_ref().is_none_or(|c| clear < c.1) {
                                report.closest = Some((area.label.clone(), clear, path_clear));
                            }
                        }
                    });
                    for (f, fence) in self.fences.iter().enumerate() {
                        if fences_held[f] && !fence.contains(q, p) {
                            report.problems.push(format!("a leg leaves {} at {p}", fence.label));
                        }
                    }
                }
            }
        }
        report.problems.dedup();
        report
    }
}

/// The flown path of `m` as points in the plane: its segments flattened to within
/// [`FLATTEN_TOLERANCE_M`] in pieces of at most [`PIECE_MAX_M`], or its samples when it has
/// no segments (a result from another tool).
fn flown_points(m: &Mission<'_>) -> Vec<Vec2> {
    let segments = m.result.timed_segments();
    let mut out: Vec<Vec2> = Vec::new();
    if segments.is_empty() {
        out.extend(m.path.iter().map(|p| Vec2::new(p.local_km[0] * 1000.0, p.local_km[1] * 1000.0)));
    } else {
        // pieces of at most PIECE_MAX_M, or longer on a path so long that they would number
        // more than MAX_POINTS
        let total_m: f64 = segments.iter().map(|s| s.curve.arc_length()).sum();
        let piece_m = PIECE_MAX_M.max(total_m / MAX_POINTS);
        for s in &segments {
            for p in s.curve.flatten(FLATTEN_TOLERANCE_M) {
                match out.last().copied() {
                    Some(last) if last.distance(p) <= 1e-9 => {}
                    Some(last) => {
                        let k = (last.distance(p) / piece_m).ceil().max(1.0) as usize;
                        out.extend((1..=k).map(|j| last.lerp(p, j as f64 / k as f64)));
                    }
                    None => out.push(p),
                }
            }
        }
    }
    out.dedup_by(|a, b| a.distance(*b) <= 1e-9);
    out
}

/// Builds the checker for `m`: the planner's static threats, every exported outline of them
/// (and of the moving threats where they start), the `.plan` fence circles, the fence and
/// its outline.
pub(super) fn checker<'a>(m: &'a Mission<'_>) -> Checker<'a> {
    let mut areas = Vec::new();
    let field = m.scenario.static_field();
    for k in 0..field.len() {
        areas.push(Area::new(
            format!("threat {}", field.id(k)),
            field.id(k),
            false,
            field.shape(k).clone(),
            0.0,
            Drawn::Plane,
        ));
    }
    for t in &m.threats {
        areas.push(Area::new(
            format!("the exported outline of threat {}", t.id),
            t.id,
            t.moving,
            Shape::Polygon(crate::threat::Polygon::new(t.outline.plane.clone())),
            t.outline.render_m,
            Drawn::Ring(latlon_index(&t.outline.geo)),
        ));
        if let Some(FenceCircle { center_m, radius_m, plane_radius_max_m }) = &t.fence_circle {
            areas.push(Area::new(
                format!("the .plan fence circle of threat {}", t.id),
                t.id,
                false,
                Shape::Circle(crate::threat::Circle::new(*center_m, *plane_radius_max_m)),
                0.0,
                Drawn::Circle(m.frame.to_geo(*center_m), *radius_m),
            ));
        }
    }
    let mut fences = Vec::new();
    if let (Some(f), Some(outline)) = (&m.scenario.fence, &m.fence) {
        fences.push(FenceArea { label: "the fence".into(), fence: f.clone(), margin_m: 0.0, ring: None });
        fences.push(FenceArea {
            label: "the exported fence".into(),
            fence: Fence::new(outline.plane.clone()),
            margin_m: outline.render_m,
            ring: Some(latlon_index(&outline.geo)),
        });
    }
    Checker::new(&m.frame, flown_points(m), areas, fences)
}

fn list(items: &[(String, f64)]) -> String {
    items.iter().map(|(l, v)| format!("{l} ({v:.0} m)")).collect::<Vec<_>>().join(", ")
}

/// Plans the `.plan` mission of `m`: waypoints, the end items, the check of every leg, and
/// what the crew should know.
pub(super) fn plan(m: &Mission<'_>, spacing_km: f64, altitude_m: f64, end: MissionEnd) -> MissionPlan {
    let ck = checker(m);
    let spacing_m = spacing_km * 1000.0;
    let (idx, shortened, failed) = ck.choose(spacing_m);
    let waypoints: Vec<Waypoint> = idx.iter().map(|&i| ck.waypoint(i, altitude_m)).collect();
    let mut report = ck.verify_legs(&idx);
    let mut notes = Vec::new();
    let mut warnings = Vec::new();
    let shortest_km =
        waypoints.windows(2).map(|w| (w[1].along_m - w[0].along_m) / 1000.0).fold(f64::INFINITY, f64::min);
    notes.push(format!(
        "{} waypoints at {altitude_m} m above home, at most {spacing_km} km apart along the flown path; \
         {shortened} legs made shorter (the shortest {:.2} km) to keep within {LEG_TOLERANCE_M:.0} m of the \
         flown path and clear of what it clears",
        waypoints.len(),
        if shortest_km.is_finite() { shortest_km } else { 0.0 }
    ));
    notes.push(match &report.closest {
        Some((what, leg, path)) => format!(
            "every leg checked as drawn ({} points): the legs stay within {:.1} m of the flown path; \
             the nearest a leg comes to a threat the flown path clears is {leg:.1} m from {what} (the flown path: {path:.1} m)",
            report.points, report.deviation_max_m
        ),
        None => format!(
            "every leg checked as drawn ({} points): the legs stay within {:.1} m of the flown path and \
             more than {REACH_M:.0} m from every threat the flown path clears",
            report.points, report.deviation_max_m
        ),
    });
    for (i, j, c) in &failed {
        let what = c.shortfall.as_ref().map_or_else(
            || format!("strays {:.1} m from the flown path", c.deviation_m),
            |(l, leg, path)| format!("comes {leg:.1} m from {l} where the flown path keeps {path:.1} m"),
        );
        warnings.push(format!(
            "the leg from {} to {} km along the path cannot keep the rules even at the closest spacing: it {what}",
            ck.path.along_m[*i] / 1000.0,
            ck.path.along_m[*j] / 1000.0
        ));
    }
    warnings.append(&mut report.problems);
    // where the flown path itself enters an exported outline of a static threat it clears
    let entered: Vec<usize> = {
        let mut e: Vec<usize> = ck.path.inside.iter().flatten().copied().collect();
        e.sort_unstable();
        e.dedup();
        e
    };
    for &id in &entered {
        let a = &ck.areas[id];
        let through =
            entered.iter().any(|&o| matches!(ck.areas[o].drawn, Drawn::Plane) && ck.areas[o].threat == a.threat);
        if !matches!(a.drawn, Drawn::Plane) && !a.moving && !through {
            warnings.push(format!(
                "the flown path passes so close to threat {} that it enters {}, drawn {:.0} m outside the threat",
                a.threat,
                a.label,
                super::outline::OUTLINE_OFFSET_M
            ));
        }
    }
    for (f, fence) in ck.fences.iter().enumerate() {
        if ck.path.in_fence.iter().any(|v| !v[f]) {
            warnings.push(format!("the flown path leaves {}", fence.label));
        }
    }

    let speed = m.scenario.planner.cruise_speed_mps;
    let turn_m = m.scenario.vehicle.min_turn_radius_m(speed);
    let radius_m = (LOITER_RADIUS_TURN_RATIO * turn_m / 10.0).ceil() * 10.0;
    let last = *waypoints.last().unwrap_or(&ck.waypoint(0, altitude_m));
    let first = waypoints[0];
    let at_end = ck.areas_at(last.position_m);
    let end_items = match end {
        MissionEnd::Loiter => {
            let here = ck.disc_overlaps(last.position_m, radius_m, &at_end);
            let goal = m.scenario.goal.center_m;
            let centre = if here.is_empty() {
                notes.push(format!(
                    "the mission ends in a loiter (MAV_CMD_NAV_LOITER_UNLIM) of {radius_m:.0} m radius round the arrival point"
                ));
                last.position_m
            } else if ck.disc_overlaps(goal, radius_m, &at_end).is_empty()
                && ck.line_enters(last.position_m, goal, &at_end).is_empty()
            {
                notes.push(format!(
                    "the mission ends in a loiter (MAV_CMD_NAV_LOITER_UNLIM) of {radius_m:.0} m radius over the arrival \
                     circle's centre: round the arrival point it would reach into {}",
                    list(&here)
                ));
                goal
            } else {
                warnings.push(format!(
                    "the final loiter ({radius_m:.0} m radius round the arrival point) reaches into {}",
                    list(&here)
                ));
                last.position_m
            };
            let center = Waypoint {
                position: m.frame.to_geo(centre),
                position_m: centre,
                altitude_m,
                along_m: last.along_m + centre.distance(last.position_m),
            };
            EndItems::Loiter { center, radius_m }
        }
        MissionEnd::Land => {
            let glide_m = altitude_m.max(0.0) / LANDING_GLIDE_DEG.to_radians().tan();
            let approach_m = waypoints.len().checked_sub(2).map_or(0.0, |k| last.along_m - waypoints[k].along_m);
            notes.push(
                "the mission ends in a landing at the arrival point (MAV_CMD_DO_LAND_START, MAV_CMD_NAV_LAND) on the \
                 ground at home's elevation; the planner knows no terrain: check the ground there"
                    .to_string(),
            );
            if approach_m < glide_m {
                warnings.push(format!(
                    "the landing approach (the last leg, {approach_m:.0} m) is shorter than a {LANDING_GLIDE_DEG}° glide \
                     from {altitude_m} m ({glide_m:.0} m): plan the approach in the ground station"
                ));
            }
            EndItems::Land { at: Waypoint { altitude_m: 0.0, ..last } }
        }
        MissionEnd::Return => {
            let turn = ck.disc_overlaps(last.position_m, radius_m, &at_end);
            if !turn.is_empty() {
                warnings.push(format!(
                    "turning back at the arrival point takes a circle of {radius_m:.0} m round it, which reaches into {}",
                    list(&turn)
                ));
            }
            let at_start = ck.areas_at(first.position_m);
            let home = ck.disc_overlaps(first.position_m, radius_m, &at_start);
            if !home.is_empty() {
                warnings
                    .push(format!("the loiter over the start ({radius_m:.0} m radius) reaches into {}", list(&home)));
            }
            notes.push(format!(
                "the mission returns along the flown path (its {} waypoints in reverse, each leg checked as above) and \
                 ends in a loiter (MAV_CMD_NAV_LOITER_UNLIM) of {radius_m:.0} m radius over the start",
                waypoints.len()
            ));
            let back: Vec<Waypoint> = waypoints
                .iter()
                .rev()
                .skip(1)
                .map(|w| Waypoint { along_m: 2.0 * last.along_m - w.along_m, ..*w })
                .collect();
            let center = Waypoint { along_m: 2.0 * last.along_m, ..first };
            EndItems::Return { waypoints: back, center, radius_m }
        }
    };
    if end != MissionEnd::Return && waypoints.len() > 1 {
        let mut exempt = at_end.clone();
        exempt.extend(ck.areas_at(first.position_m));
        // the planner's threats the line runs inside, longest first
        let mut crossed: Vec<(String, f64)> = ck
            .line_enters(last.position_m, first.position_m, &exempt)
            .into_iter()
            .filter(|(l, inside)| l.starts_with("threat ") && *inside > 0.0)
            .collect();
        crossed.sort_by(|a, b| b.1.total_cmp(&a.1));
        if !crossed.is_empty() {
            const NAMED: usize = 8;
            let mut what: Vec<String> =
                crossed.iter().take(NAMED).map(|(l, v)| format!("{l} ({:.1} km inside)", v / 1000.0)).collect();
            if crossed.len() > NAMED {
                what.push(format!("{} more", crossed.len() - NAMED));
            }
            warnings.push(format!(
                "a straight return to launch from the arrival point would cross {}: the mission does not end \
                 in one, but do not command RTL there (--mission-end return flies back along the flown path)",
                what.join(", ")
            ));
        }
    }
    MissionPlan { waypoints, end: end_items, report, notes, warnings }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::OriginSource;
    use crate::threat::Circle;

    /// A quarter turn of radius 1 km round a circular threat of 980 m: the flown path keeps
    /// 20 m from it all the way.
    fn quarter_turn() -> (LocalFrame, Vec<Vec2>, Vec<Area>) {
        let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
        let points: Vec<Vec2> = (0..=400)
            .map(|k| {
                let a = std::f64::consts::FRAC_PI_2 * f64::from(k) / 400.0;
                Vec2::new(a.cos(), a.sin()) * 1000.0
            })
            .collect();
        let areas = vec![Area::new(
            "threat 0".into(),
            0,
            false,
            Shape::Circle(Circle::new(Vec2::ZERO, 980.0)),
            0.0,
            Drawn::Plane,
        )];
        (frame, points, areas)
    }

    #[test]
    fn a_turn_round_a_threat_is_split_into_legs_that_keep_its_clearance() {
        let (frame, points, areas) = quarter_turn();
        let ck = Checker::new(&frame, points, areas, Vec::new());
        let last = ck.path.points.len() - 1;
        // one straight leg across the turn cuts deep into the threat
        let whole = ck.check_leg(0, last);
        assert!(!whole.ok());
        let (label, leg, path) = whole.shortfall.clone().expect("a shortfall");
        assert_eq!(label, "threat 0");
        assert!(leg < 0.0 && (path - 20.0).abs() < 0.1, "leg {leg}, path {path}");
        let (idx, shortened, failed) = ck.choose(5000.0);
        assert!(failed.is_empty());
        assert!(shortened >= 1 && idx.len() >= 7, "{idx:?}");
        let (a, b) = (idx[0], *idx.last().expect("waypoints"));
        assert_eq!((a, b), (0, last));
        for w in idx.windows(2) {
            let (p, q) = (ck.path.points[w[0]], ck.path.points[w[1]]);
            // a chord of the 1 km circle keeps its sagitta off the 980 m threat
            let clear = point_segment_distance(Vec2::ZERO, p, q) - 980.0;
            assert!(clear >= 20.0 - LEG_TOLERANCE_M, "leg {w:?} keeps {clear} m");
        }
        let report = ck.verify_legs(&idx);
        assert!(report.problems.is_empty(), "{:?}", report.problems);
        assert!(report.deviation_max_m <= LEG_TOLERANCE_M);
        let (what, leg, path) = report.closest.expect("the threat is near");
        assert_eq!(what, "threat 0");
        assert!(leg > 10.0 && leg <= 20.0 + 1e-6 && (path - 20.0).abs() < 0.1, "{leg} {path}");
    }

    #[test]
    fn the_loiter_disc_and_the_straight_line_home_see_the_threat() {
        let (frame, points, areas) = quarter_turn();
        let ck = Checker::new(&frame, points, areas, Vec::new());
        let over = ck.disc_overlaps(Vec2::new(1000.0, 0.0), 100.0, &[]);
        assert_eq!(over.len(), 1);
        assert!((over[0].1 - 80.0).abs() < 1e-6, "{over:?}");
        assert!(ck.disc_overlaps(Vec2::new(1200.0, 0.0), 100.0, &[]).is_empty());
        let crossed = ck.line_enters(Vec2::new(0.0, 1000.0), Vec2::new(1000.0, 0.0), &[]);
        assert_eq!(crossed.len(), 1);
        assert!(ck.line_enters(Vec2::new(0.0, 1000.0), Vec2::new(1000.0, 0.0), &[0]).is_empty());
    }

    #[test]
    fn a_ring_of_positions_holds_its_inside_and_its_boundary() {
        let ring = latlon_index(&[
            GeoPoint::new(0.0, 0.0),
            GeoPoint::new(0.0, 1.0),
            GeoPoint::new(1.0, 1.0),
            GeoPoint::new(1.0, 0.0),
        ]);
        assert!(ring.contains(lonlat(GeoPoint::new(0.5, 0.5))));
        assert!(ring.contains(lonlat(GeoPoint::new(0.0, 0.5))));
        assert!(!ring.contains(lonlat(GeoPoint::new(1.5, 0.5))));
    }
}
