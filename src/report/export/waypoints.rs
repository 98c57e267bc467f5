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
//! Each [`Waypoint`] carries its own altitude. A scenario planned in the plane flies every
//! waypoint at the export altitude above home, and the rules above are the whole check.
//! Where altitude is planned each waypoint is at the flown path's altitude there, each leg
//! is flown with its altitude linear between its waypoints' (above mean sea level, or above
//! the terrain), and `Checker::check_leg` and `Checker::verify_legs` add the vertical rules
//! of `vertical.rs`: the leg keeps the clearance above the DEM and stays below the ceiling,
//! and rules (b) hold for the threat volumes, between their floors and ceilings, in three
//! dimensions (a leg over a threat whose ceiling is low stays above the ceiling where the
//! flown path does). What each radar sees of the legs is measured and reported.
//!
//! # The mission's end
//! See [`MissionEnd`]: a loiter (default), a landing, or a return along the flown path.

use super::edges::EdgeIndex;
use super::outline::render_deviation_m;
use super::vertical::{
    CEILING_SLACK_M, GROUND_TOLERANCE_M, LOITER_GROUND_MARGIN_M, LegProfile, PlanFrame, SIGHT_STEP_M, Vertical,
    outside_band_m,
};
use super::{AltitudeFrame, ExportOptions, FenceCircle, Heights, Mission, MissionEnd};
use crate::geo::{GeoPoint, LocalFrame};
use crate::geometry::{Aabb, Vec2, point_segment_distance};
use crate::scenario::{Fence, ThreatSpec};
use crate::threat::{Radar, Shape, ThreatField, Visibility};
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
    /// Altitude as the `.plan` writes it, in the mission's [`PlanFrame`], m: above home (the
    /// export altitude, for a scenario planned in the plane), above mean sea level, or above
    /// the terrain under the waypoint.
    pub altitude_m: f64,
    /// Altitude above mean sea level, m: where the vehicle is meant to be.
    pub amsl_m: f64,
    /// The ground under the waypoint (the scenario's DEM), m above mean sea level.
    pub ground_m: Option<f64>,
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
    /// MAV_CMD_DO_LAND_START, then MAV_CMD_NAV_LAND at `at`, on the ground: the DEM's at the
    /// arrival point, home's elevation for a scenario planned in the plane, sea level for one
    /// planned in altitude without terrain.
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
    /// Where altitude is planned over terrain: the least height of a leg point above the
    /// DEM, m, with the clearance the legs had to keep there.
    pub ground_clearance_min_m: Option<(f64, f64)>,
    /// What each radar sees of the legs as drawn, beside what it sees of the flown path.
    pub radar_seen: Vec<RadarSeen>,
}

/// What a radar sees of the legs as drawn and of the flown path, by its exact line of sight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarSeen {
    /// The radar's threat id.
    pub threat: usize,
    /// Length of the legs it sees, m.
    pub legs_m: f64,
    /// Length of the flown path it sees, m (measured the same way).
    pub path_m: f64,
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
    /// The reference of the waypoints' altitudes.
    pub frame: PlanFrame,
    /// The altitude of `plannedHomePosition`, m above mean sea level: the DEM's ground at the
    /// start, or `--home-altitude-m`.
    pub home_amsl_m: f64,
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
    /// The altitudes it covers, `(floor, ceiling)`, m above mean sea level (`±∞`: the whole
    /// column).
    pub band_m: (f64, f64),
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
        Self { label, threat, moving, shape, slack_m, band_m: (f64::NEG_INFINITY, f64::INFINITY), drawn, edges }
    }

    /// The same area between `band_m.0` and `band_m.1` (m above mean sea level).
    #[must_use]
    fn with_band(self, band_m: (f64, f64)) -> Self {
        Self { band_m, ..self }
    }

    /// Whether it covers less than the whole column.
    fn banded(&self) -> bool {
        self.band_m.0 > f64::NEG_INFINITY || self.band_m.1 < f64::INFINITY
    }

    /// Whether altitude `z_m` lies within its band (`None`: any altitude, as in the plane).
    fn covers(&self, z_m: Option<f64>) -> bool {
        z_m.is_none_or(|z| outside_band_m(self.band_m, z) <= 0.0)
    }

    /// The 3-D separation of `q` at altitude `z_m` from the shape (see `vertical.rs`): the
    /// larger of the signed distance from the footprint (clamped to `±cap_m`) and the
    /// distance outside the band, m.
    fn separation_m(&self, q: Vec2, z_m: f64, cap_m: f64) -> f64 {
        self.signed_distance_m(q, cap_m).max(outside_band_m(self.band_m, z_m))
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
    /// piece's distance from their shape, m (negative: it touches or enters the shape); for
    /// an area with a floor or a ceiling, the piece's least 3-D separation from it (see
    /// [`Area::separation_m`]), read every [`BAND_STEP_M`] or less.
    near: Vec<Vec<(usize, f64)>>,
    /// For each point: the areas a tool finds it inside (within their bands, for areas
    /// with a floor or a ceiling).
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
    /// The flown path's altitudes and the vertical rules, where altitude is planned.
    vertical: Option<Vertical>,
    /// The radars whose sight of the legs is measured, with their threat ids.
    radars: Vec<(usize, Radar)>,
}

/// Largest distance between the points at which a leg's or a piece's separation from an
/// area with a floor or a ceiling is read, m.
const BAND_STEP_M: f64 = 5.0;

/// The altitude of piece `w` at fraction `f`, where altitude is planned.
fn piece_z(vertical: Option<&Vertical>, w: usize, f: f64) -> Option<f64> {
    vertical.map(|v| (1.0 - f) * v.z_m[w] + f * v.z_m[w + 1])
}

impl<'a> Checker<'a> {
    /// `vertical` holds the altitude of every one of `points`, where altitude is planned.
    pub(super) fn new(
        frame: &'a LocalFrame,
        points: Vec<Vec2>,
        areas: Vec<Area>,
        fences: Vec<FenceArea>,
        vertical: Option<Vertical>,
    ) -> Self {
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
                let area = &areas[id];
                let d = area.segment_distance_m(a, b, REACH_M + area.slack_m + 1.0);
                if d <= REACH_M + area.slack_m {
                    let d = match piece_z(vertical.as_ref(), w, 0.0) {
                        Some(_) if area.banded() => {
                            let n = ((a.distance(b) / BAND_STEP_M).ceil() as usize).max(1);
                            (0..=n)
                                .map(|s| {
                                    let f = s as f64 / n as f64;
                                    let z = piece_z(vertical.as_ref(), w, f).unwrap_or(0.0);
                                    area.separation_m(a.lerp(b, f), z, REACH_M + area.slack_m + 1.0)
                                })
                                .fold(f64::INFINITY, f64::min)
                        }
                        _ => d,
                    };
                    here.push((id, d));
                }
                // only an area the piece comes within its slack of can hold its ends
                if d <= area.slack_m {
                    for (i, q) in [(w, a), (w + 1, b)] {
                        let z = vertical.as_ref().map(|v| v.z_m[i]);
                        if !inside[i].contains(&id) && area.covers(z) && area.drawn_contains(q, geo[i], &geodesic) {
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
        Self { frame, geodesic, areas, field, fences, slack_max_m, path, vertical, radars: Vec::new() }
    }

    /// The same checker measuring what `radars` (with their threat ids) see of the legs.
    #[must_use]
    fn with_radars(self, radars: Vec<(usize, Radar)>) -> Self {
        Self { radars, ..self }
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
    /// (c) of the module docs), in the plane with the drawings' deviation as a margin; where
    /// altitude is planned, also in altitude (`vertical.rs`): against the areas with a floor
    /// or a ceiling in three dimensions, read every [`super::LEG_GROUND_STEP_M`] with the
    /// separation's change between readings as a margin, and against the ground and the
    /// ceiling.
    fn check_leg(&self, i: usize, j: usize) -> LegCheck {
        let pts = &self.path.points;
        let (a, b) = (pts[i], pts[j]);
        let render = render_deviation_m(self.frame, &self.geodesic, a, b);
        let stretch_dev = pts[i..=j].iter().map(|p| point_segment_distance(*p, a, b)).fold(0.0, f64::max);
        let deviation_m = stretch_dev + render + FLATTEN_TOLERANCE_M;
        let stretch = self.stretch_clearance(i, j);
        let mut shortfall: Option<(String, f64, f64)> = None;
        let profile = self.vertical.as_ref().map(|v| v.leg_profile(i, j, a, b));
        let region = Aabb::from_points([a, b]).inflated(REACH_M + self.slack_max_m + render);
        self.field.for_each_near(&region, |k| {
            let id = self.field.id(k);
            let area = &self.areas[id];
            let path_clear = stretch.iter().find(|e| e.0 == id).map_or(REACH_M, |e| e.1);
            if path_clear <= 0.0 {
                return;
            }
            let required = (path_clear.min(REACH_M) - LEG_TOLERANCE_M).max(0.0);
            let leg_clear = match &profile {
                Some(leg) if area.banded() => self.banded_leg_clearance_m(area, leg, (i, j), render, required),
                _ => area.segment_distance_m(a, b, REACH_M + render + area.slack_m) - render - area.slack_m,
            };
            if leg_clear <= required && shortfall.as_ref().is_none_or(|s| leg_clear - required < s.1 - s.2) {
                shortfall = Some((area.label.clone(), leg_clear, path_clear));
            }
        });
        if let (Some(v), Some(leg)) = (&self.vertical, &profile) {
            let mut worse = |what: &str, leg_m: f64, path_m: f64, required_m: f64| {
                if leg_m < required_m && shortfall.as_ref().is_none_or(|s| leg_m - required_m < s.1 - s.2) {
                    shortfall = Some((what.to_string(), leg_m, path_m));
                }
            };
            if let Some(clear) = v.leg_clearance_m(leg, render + FLATTEN_TOLERANCE_M) {
                if !v.clearance_kept(i, j, clear) {
                    worse("the ground", clear.1, v.path_clearance_m(i, j), v.required_clearance_m(i, j));
                }
            }
            // below the ceiling (or the flown path's highest altitude there, if higher)
            let top = v.leg_top_m(leg, render + FLATTEN_TOLERANCE_M);
            let allowed = v.ceiling_m.max(v.path_top_m(i, j)) + CEILING_SLACK_M;
            worse("the ceiling", allowed - top, v.ceiling_m - v.path_top_m(i, j), 0.0);
        }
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

    /// A lower bound of the 3-D separation from `area` (an area with a floor or a ceiling)
    /// of the leg from point `i` to point `j`, read as `leg` in the plane and drawn within
    /// `render_m` of it, m; exact enough to tell whether it exceeds `required_m`.
    ///
    /// The separation changes along the leg by at most its rate `L` (its horizontal part by
    /// the distance, its vertical part by the altitude's rate of change), so between two
    /// readings `δ` apart it is at least their mean less `L·δ/2`; where that bound does not
    /// clear `required_m`, the interval is halved and read again (down to millimetres), so
    /// that a leg as close to the area as the flown path is still told apart from one that
    /// enters it.
    fn banded_leg_clearance_m(
        &self,
        area: &Area,
        leg: &LegProfile,
        (i, j): (usize, usize),
        render_m: f64,
        required_m: f64,
    ) -> f64 {
        let Some(v) = &self.vertical else { return f64::INFINITY };
        let (a, b) = (self.path.points[i], self.path.points[j]);
        let len = a.distance(b);
        let cap = REACH_M + render_m + area.slack_m + 1.0;
        let sep = |q: Vec2, z: f64| {
            (area.signed_distance_m(q, cap) - render_m - area.slack_m).max(outside_band_m(area.band_m, z))
        };
        let terrain = v.terrain.as_ref().map(|t| &t.0).filter(|_| v.frame == PlanFrame::AboveTerrain);
        let at = |f: f64| {
            let q = a.lerp(b, f);
            let g = terrain.and_then(|t| t.height_m(q)).unwrap_or(f64::NAN);
            sep(q, v.leg_altitude_m(i, j, f, g))
        };
        let ground_rate = if terrain.is_some() { leg.slope.iter().copied().fold(0.0, f64::max) } else { 0.0 };
        let rate = (leg.dz_ds_max + ground_rate).max(1.0);
        let s: Vec<f64> = leg.q.iter().zip(&leg.z).map(|(q, z)| sep(*q, *z)).collect();
        let n = s.len().saturating_sub(1).max(1);
        let mut bound = s.iter().copied().fold(f64::INFINITY, f64::min);
        // intervals still to bound: (f0, f1, s0, s1, halvings left)
        let mut open: Vec<(f64, f64, f64, f64, u32)> = (0..s.len().saturating_sub(1))
            .map(|k| (k as f64 / n as f64, (k + 1) as f64 / n as f64, s[k], s[k + 1], 12))
            .collect();
        while let Some((f0, f1, s0, s1, left)) = open.pop() {
            let lower = 0.5 * (s0 + s1) - 0.5 * rate * (f1 - f0) * len;
            if lower > required_m || left == 0 {
                bound = bound.min(lower);
                continue;
            }
            let fm = 0.5 * (f0 + f1);
            let sm = at(fm);
            bound = bound.min(sm);
            open.push((f0, fm, s0, sm, left - 1));
            open.push((fm, f1, sm, s1, left - 1));
        }
        bound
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

    /// The waypoint at point `i`: at the flown path's altitude there where altitude is
    /// planned, else level as `heights` says.
    fn waypoint(&self, i: usize, heights: Heights) -> Waypoint {
        let p = self.path.points[i];
        let (altitude_m, amsl_m, ground_m) = match (&self.vertical, heights) {
            (Some(v), _) => {
                let ground = v.ground_m[i].is_finite().then_some(v.ground_m[i]);
                (v.frame_altitude_m(v.z_m[i], ground), v.z_m[i], ground)
            }
            (None, Heights::Level { above_home_m, home_m }) => (above_home_m, home_m + above_home_m, None),
            (None, Heights::Planned { .. }) => (0.0, 0.0, None),
        };
        Waypoint {
            position: self.frame.to_geo(p),
            position_m: p,
            altitude_m,
            amsl_m,
            ground_m,
            along_m: self.path.along_m[i],
        }
    }

    /// Areas a disc of `radius_m` round `c` reaches into, with how far (m), leaving out the
    /// areas `exempt` (those the mission is in anyway) and, flown at altitude `z_m`, those
    /// whose band it is more than [`LEG_TOLERANCE_M`] above or below; and the fences it
    /// leaves.
    fn disc_overlaps(&self, c: Vec2, radius_m: f64, exempt: &[usize], z_m: Option<f64>) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        let region = Aabb::around(c, radius_m + self.slack_max_m);
        self.field.for_each_near(&region, |k| {
            let id = self.field.id(k);
            if exempt.contains(&id) || z_m.is_some_and(|z| outside_band_m(self.areas[id].band_m, z) > LEG_TOLERANCE_M) {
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

    /// Areas whose shape contains `p` (the mission is in them there anyway), at altitude
    /// `z_m` within their bands.
    fn areas_at(&self, p: Vec2, z_m: Option<f64>) -> Vec<usize> {
        let mut out = Vec::new();
        self.field.for_each_near(&Aabb::from_corners(p, p).inflated(self.slack_max_m), |k| {
            let id = self.field.id(k);
            let a = &self.areas[id];
            if a.shape.signed_distance_m(p) <= a.slack_m && a.covers(z_m) {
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
    /// the fences and the flown path between the two waypoints; where altitude is planned,
    /// at the altitude the leg is flown there, against the areas between their floors and
    /// ceilings, the exact DEM and the ceiling; and measures what each radar sees of the legs.
    fn verify_legs(&self, idx: &[usize]) -> LegsReport {
        let mut report = LegsReport { legs: idx.len().saturating_sub(1), ..LegsReport::default() };
        let pts = &self.path.points;
        let vertical = self.vertical.as_ref();
        let terrain = vertical.and_then(|v| v.terrain.as_ref().map(|t| &t.0));
        for w in idx.windows(2) {
            let (i, j) = (w[0], w[1]);
            let number = idx.iter().position(|x| *x == j).unwrap_or(0) + 1;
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
            // the vertical rules of this leg, and the worst the leg comes to each
            let required = vertical.map(|v| v.required_clearance_m(i, j));
            let allowed_top = vertical.map(|v| v.ceiling_m.max(v.path_top_m(i, j)) + CEILING_SLACK_M);
            let mut low: Option<(f64, GeoPoint)> = None;
            let mut high: Option<(f64, GeoPoint)> = None;
            let mut no_ground: Option<GeoPoint> = None;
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
                    // the ground and the altitude the leg is flown at here
                    let ground = terrain.map(|t| t.height_m(q).unwrap_or(f64::NAN));
                    let z = vertical.map(|v| v.leg_altitude_m(i, j, f, ground.unwrap_or(f64::NAN)));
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
                            "the leg to waypoint {number} strays {dev:.1} m from the flown path (at {p})"
                        ));
                    }
                    self.field.for_each_near(&Aabb::from_corners(q, q).inflated(REACH_M + self.slack_max_m), |k| {
                        let id = self.field.id(k);
                        let area = &self.areas[id];
                        if entered.contains(&id) {
                            return;
                        }
                        let path_clear = stretch.iter().find(|e| e.0 == id).map_or(REACH_M, |e| e.1);
                        // at the leg's altitude for an area with a floor or a ceiling
                        let z_here = z.filter(|_| area.banded());
                        if area.covers(z_here) && area.drawn_contains(q, p, &self.geodesic) {
                            let at = z_here.map_or_else(String::new, |z| format!(" at {z:.0} m"));
                            report.problems.push(format!(
                                "a leg enters {} at {p}{at}, which the flown path there does not",
                                area.label
                            ));
                        } else if matches!(area.drawn, Drawn::Plane) {
                            let clear = match z_here {
                                Some(z) => area.separation_m(q, z, REACH_M + 1.0),
                                None => area.signed_distance_m(q, REACH_M + 1.0),
                            };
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
                    if let (Some(z), Some(required)) = (z, required) {
                        match ground {
                            Some(g) if g.is_finite() => {
                                let c = z - g;
                                if report.ground_clearance_min_m.is_none_or(|m| c < m.0) {
                                    report.ground_clearance_min_m = Some((c, required));
                                }
                                if c < required - GROUND_TOLERANCE_M - 1e-6 && low.is_none_or(|l| c < l.0) {
                                    low = Some((c, p));
                                }
                            }
                            Some(_) => no_ground = no_ground.or(Some(p)),
                            None => {}
                        }
                    }
                    if let (Some(z), Some(top)) = (z, allowed_top) {
                        if z > top && high.is_none_or(|h| z > h.0) {
                            high = Some((z, p));
                        }
                    }
                }
            }
            if let (Some((c, p)), Some(required)) = (low, required) {
                report.problems.push(format!(
                    "the leg to waypoint {number} passes {c:.1} m above the ground at {p}, more than \
                     {GROUND_TOLERANCE_M:.0} m below the {required:.1} m it must keep there"
                ));
            }
            if let (Some((z, p)), Some(v)) = (high, vertical) {
                report.problems.push(format!(
                    "the leg to waypoint {number} climbs to {z:.0} m at {p}, above the ceiling of {:.0} m",
                    v.ceiling_m
                ));
            }
            if let Some(p) = no_ground {
                report.problems.push(format!("the DEM has no data under the leg to waypoint {number} (at {p})"));
            }
        }
        report.problems.dedup();
        report.radar_seen = self.radar_sight(idx);
        report
    }

    /// What each radar sees of the legs (straight in latitude and longitude) and of the flown
    /// path, by its exact line of sight, tested every [`SIGHT_STEP_M`] or less.
    fn radar_sight(&self, idx: &[usize]) -> Vec<RadarSeen> {
        let Some(v) = &self.vertical else { return Vec::new() };
        let terrain = v.terrain.as_ref().map(|t| &t.0);
        let step = crate::sim::metrics::vertical::sight_step_m(terrain);
        let pts = &self.path.points;
        self.radars
            .iter()
            .map(|(id, radar)| {
                let seen = |q: Vec2, z: f64| radar.visibility(q, z, terrain, step) == Visibility::Seen;
                let mut legs_m = 0.0;
                for w in idx.windows(2) {
                    let (i, j) = (w[0], w[1]);
                    let (ga, gb) = (self.frame.to_geo(pts[i]), self.frame.to_geo(pts[j]));
                    let len = pts[i].distance(pts[j]);
                    let n = ((len / SIGHT_STEP_M).ceil() as usize).max(1);
                    for k in 0..n {
                        let f = (k as f64 + 0.5) / n as f64;
                        let p = GeoPoint::new(
                            ga.lat_deg + f * (gb.lat_deg - ga.lat_deg),
                            ga.lon_deg + f * (gb.lon_deg - ga.lon_deg),
                        );
                        let q = self.frame.to_local_m(p);
                        let g = terrain.and_then(|t| t.height_m(q)).unwrap_or(f64::NAN);
                        if seen(q, v.leg_altitude_m(i, j, f, g)) {
                            legs_m += len / n as f64;
                        }
                    }
                }
                let mut path_m = 0.0;
                let last = idx.last().copied().unwrap_or(0);
                for w in 0..last {
                    let (a, b) = (pts[w], pts[w + 1]);
                    let len = a.distance(b);
                    let n = ((len / SIGHT_STEP_M).ceil() as usize).max(1);
                    for k in 0..n {
                        let f = (k as f64 + 0.5) / n as f64;
                        if seen(a.lerp(b, f), (1.0 - f) * v.z_m[w] + f * v.z_m[w + 1]) {
                            path_m += len / n as f64;
                        }
                    }
                }
                RadarSeen { threat: *id, legs_m, path_m }
            })
            .collect()
    }
}

/// The flown path of `m` as points in the plane, with its altitude at each (m above mean
/// sea level): its segments flattened to within [`FLATTEN_TOLERANCE_M`] in pieces of at most
/// [`PIECE_MAX_M`], each point's altitude the segment's at the curve parameter the point
/// stands for (a segment without altitudes, from a tool that plans in the plane, takes the
/// samples' altitude at that time); or its samples when it has no segments (a result from
/// another tool).
fn flown_points(m: &Mission<'_>) -> (Vec<Vec2>, Vec<f64>) {
    let segments = m.result.timed_segments();
    let level: Vec<bool> = m.result.segments.iter().map(|s| s.z_m.is_none()).collect();
    let sampled_z = |t: f64| {
        let k = m.path.partition_point(|p| p.t_s < t);
        match (k.checked_sub(1).and_then(|i| m.path.get(i)), m.path.get(k)) {
            (Some(a), Some(b)) if b.t_s > a.t_s => {
                a.altitude_m + (t - a.t_s) / (b.t_s - a.t_s) * (b.altitude_m - a.altitude_m)
            }
            (_, Some(b)) => b.altitude_m,
            (Some(a), None) => a.altitude_m,
            (None, None) => 0.0,
        }
    };
    let mut out: Vec<(Vec2, f64)> = Vec::new();
    if segments.is_empty() {
        out.extend(m.path.iter().map(|p| (Vec2::new(p.local_km[0] * 1000.0, p.local_km[1] * 1000.0), p.altitude_m)));
    } else {
        // pieces of at most PIECE_MAX_M, or longer on a path so long that they would number
        // more than MAX_POINTS
        let total_m: f64 = segments.iter().map(|s| s.curve.arc_length()).sum();
        let piece_m = PIECE_MAX_M.max(total_m / MAX_POINTS);
        for (k_seg, s) in segments.iter().enumerate() {
            let z_at = |u: f64| if level[k_seg] { sampled_z(s.t0_s + u * s.duration_s) } else { s.altitude_m(u) };
            let flat = s.curve.flatten(FLATTEN_TOLERANCE_M);
            let n = flat.len().saturating_sub(1).max(1) as f64;
            for (v, p) in flat.into_iter().enumerate() {
                let u = v as f64 / n;
                match out.last().copied() {
                    Some((last, _)) if last.distance(p) <= 1e-9 => {}
                    Some((last, _)) => {
                        let k = (last.distance(p) / piece_m).ceil().max(1.0) as usize;
                        let u0 = if v == 0 { u } else { (v - 1) as f64 / n };
                        out.extend((1..=k).map(|j| {
                            let f = j as f64 / k as f64;
                            (last.lerp(p, f), z_at(u0 + f * (u - u0)))
                        }));
                    }
                    None => out.push((p, z_at(u))),
                }
            }
        }
    }
    out.dedup_by(|a, b| a.0.distance(b.0) <= 1e-9);
    out.into_iter().unzip()
}

/// Builds the checker for `m`: the planner's static threats, every exported outline of them
/// (and of the moving threats where they start), the `.plan` fence circles, the fence and
/// its outline; where altitude is planned, each with its floor and ceiling, the flown path's
/// altitudes, the DEM and the radars. A radar's range is exported as an outline but is no
/// area to keep out of (the flown path may fly within it unseen): its sight of the legs is
/// measured instead.
pub(super) fn checker<'a>(m: &'a Mission<'_>, frame: PlanFrame) -> Checker<'a> {
    let band_of = |id: usize| match m.scenario.threats.get(id) {
        Some(ThreatSpec::Static { floor_m, ceiling_m, .. }) if m.planned() => (*floor_m, *ceiling_m),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let mut areas = Vec::new();
    let field = m.scenario.static_field();
    for k in 0..field.len() {
        areas.push(
            Area::new(format!("threat {}", field.id(k)), field.id(k), false, field.shape(k).clone(), 0.0, Drawn::Plane)
                .with_band(band_of(field.id(k))),
        );
    }
    for t in m.threats.iter().filter(|t| t.kind != "radar") {
        areas.push(
            Area::new(
                format!("the exported outline of threat {}", t.id),
                t.id,
                t.moving,
                Shape::Polygon(crate::threat::Polygon::new(t.outline.plane.clone())),
                t.outline.render_m,
                Drawn::Ring(latlon_index(&t.outline.geo)),
            )
            .with_band(band_of(t.id)),
        );
        if let Some(FenceCircle { center_m, radius_m, plane_radius_max_m }) = &t.fence_circle {
            areas.push(
                Area::new(
                    format!("the .plan fence circle of threat {}", t.id),
                    t.id,
                    false,
                    Shape::Circle(crate::threat::Circle::new(*center_m, *plane_radius_max_m)),
                    0.0,
                    Drawn::Circle(m.frame.to_geo(*center_m), *radius_m),
                )
                .with_band(band_of(t.id)),
            );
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
    let (points, z_m) = flown_points(m);
    let vertical = m.planned().then(|| {
        let v = &m.scenario.vertical;
        Vertical::new(&points, z_m, m.scenario.terrain.as_ref(), v.min_clearance_m, v.ceiling_m, frame)
    });
    let radars = m
        .scenario
        .threats
        .iter()
        .enumerate()
        .filter_map(|(id, t)| match t {
            ThreatSpec::Radar { radar, .. } => Some((id, *radar)),
            _ => None,
        })
        .collect();
    Checker::new(&m.frame, points, areas, fences, vertical).with_radars(radars)
}

fn list(items: &[(String, f64)]) -> String {
    items.iter().map(|(l, v)| format!("{l} ({v:.0} m)")).collect::<Vec<_>>().join(", ")
}

/// Plans the `.plan` mission of `m`: waypoints, the end items, the check of every leg, and
/// what the crew should know.
pub(super) fn plan(m: &Mission<'_>, options: &ExportOptions) -> MissionPlan {
    let (spacing_km, end) = (options.waypoint_spacing_km, options.mission_end);
    let frame = match m.heights {
        Heights::Level { .. } => PlanFrame::RelativeToHome,
        Heights::Planned { .. } => match options.altitude_frame {
            AltitudeFrame::Amsl => PlanFrame::Amsl,
            AltitudeFrame::Terrain => PlanFrame::AboveTerrain,
        },
    };
    let ck = checker(m, frame);
    let spacing_m = spacing_km * 1000.0;
    let (idx, shortened, failed) = ck.choose(spacing_m);
    let waypoints: Vec<Waypoint> = idx.iter().map(|&i| ck.waypoint(i, m.heights)).collect();
    let mut report = ck.verify_legs(&idx);
    let mut notes = Vec::new();
    let mut warnings = Vec::new();
    let shortest_km =
        waypoints.windows(2).map(|w| (w[1].along_m - w[0].along_m) / 1000.0).fold(f64::INFINITY, f64::min);
    let at = match m.heights {
        Heights::Level { above_home_m, .. } => format!("at {above_home_m} m above home"),
        Heights::Planned { .. } => {
            let (lo, hi) = waypoints
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| (lo.min(w.altitude_m), hi.max(w.altitude_m)));
            format!("at the planned altitudes, {lo:.0} to {hi:.0} m {}", frame.describe())
        }
    };
    notes.push(format!(
        "{} waypoints {at}, at most {spacing_km} km apart along the flown path; \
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
    if let (Some(v), Some((least, _))) = (&ck.vertical, report.ground_clearance_min_m) {
        let flown = v.path_clearance_m(0, ck.path.points.len() - 1);
        notes.push(format!(
            "every leg point checked above the DEM, the altitude linear {} between the waypoints: the lowest a leg \
             comes is {least:.1} m above the ground (the vehicle's clearance: {:.0} m; the flown path: {flown:.1} m)",
            if frame == PlanFrame::AboveTerrain { "above the terrain" } else { "above mean sea level" },
            v.clearance_m
        ));
        if flown < v.clearance_m - 1.0 {
            let k = (0..ck.path.points.len()).min_by(|a, b| v.height_m(*a).total_cmp(&v.height_m(*b))).unwrap_or(0);
            warnings.push(format!(
                "the flown path itself comes {flown:.1} m above the ground at {} ({:.2} km along), less than the \
                 vehicle's clearance of {:.0} m: the legs there keep only what it keeps",
                m.frame.to_geo(ck.path.points[k]),
                ck.path.along_m[k] / 1000.0,
                v.clearance_m
            ));
        }
    }
    for r in &report.radar_seen {
        notes.push(format!(
            "radar {}: by its line of sight every {SIGHT_STEP_M:.0} m, it sees {:.2} km of the legs as drawn and \
             {:.2} km of the flown path; the legs keep out of the threat volumes, not out of a radar's sight",
            r.threat,
            r.legs_m / 1000.0,
            r.path_m / 1000.0
        ));
        if r.legs_m > r.path_m + (0.02 * r.path_m).max(100.0) {
            warnings.push(format!(
                "radar {} sees {:.2} km more of the legs than of the flown path: the straight legs leave the \
                 terrain's cover where the flown path keeps it (a closer --waypoint-spacing-km keeps them nearer)",
                r.threat,
                (r.legs_m - r.path_m) / 1000.0
            ));
        }
    }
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
    let last = *waypoints.last().unwrap_or(&ck.waypoint(0, m.heights));
    let first = waypoints[0];
    let z_at = |w: &Waypoint| m.planned().then_some(w.amsl_m);
    let at_end = ck.areas_at(last.position_m, z_at(&last));
    let loiter = Loiter { m, frame, radius_m };
    let end_items = match end {
        MissionEnd::Loiter => {
            let goal = m.scenario.goal.center_m;
            let (here_at, _) = loiter.altitude(last.position_m, &last);
            let here = ck.disc_overlaps(last.position_m, radius_m, &at_end, here_at.map(|l| l.amsl_m));
            let (goal_at, _) = loiter.altitude(goal, &last);
            let centre = if here.is_empty() {
                notes.push(format!(
                    "the mission ends in a loiter (MAV_CMD_NAV_LOITER_UNLIM) of {radius_m:.0} m radius round the arrival point"
                ));
                last.position_m
            } else if ck.disc_overlaps(goal, radius_m, &at_end, goal_at.map(|l| l.amsl_m)).is_empty()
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
            let center = loiter.center(
                centre,
                &last,
                last.along_m + centre.distance(last.position_m),
                &mut notes,
                &mut warnings,
            );
            EndItems::Loiter { center, radius_m }
        }
        MissionEnd::Land => {
            let at = match m.heights {
                Heights::Level { .. } => {
                    notes.push(
                        "the mission ends in a landing at the arrival point (MAV_CMD_DO_LAND_START, MAV_CMD_NAV_LAND) on \
                         the ground at home's elevation; the planner knows no terrain: check the ground there"
                            .to_string(),
                    );
                    Waypoint { altitude_m: 0.0, amsl_m: last.amsl_m - last.altitude_m, ..last }
                }
                Heights::Planned { terrain } => {
                    let ground = if terrain { last.ground_m.unwrap_or(0.0) } else { 0.0 };
                    notes.push(if terrain {
                        format!(
                            "the mission ends in a landing at the arrival point (MAV_CMD_DO_LAND_START, \
                             MAV_CMD_NAV_LAND) on the DEM's ground there, {ground:.0} m above mean sea level"
                        )
                    } else {
                        "the mission ends in a landing at the arrival point (MAV_CMD_DO_LAND_START, MAV_CMD_NAV_LAND) \
                         at 0 m above mean sea level: the scenario has no terrain, so the ground there is unknown: \
                         check it"
                            .to_string()
                    });
                    let altitude_m = if frame == PlanFrame::AboveTerrain { 0.0 } else { ground };
                    Waypoint { altitude_m, amsl_m: ground, ground_m: terrain.then_some(ground), ..last }
                }
            };
            let height_m = last.amsl_m - at.amsl_m;
            let glide_m = height_m.max(0.0) / LANDING_GLIDE_DEG.to_radians().tan();
            let approach_m = waypoints.len().checked_sub(2).map_or(0.0, |k| last.along_m - waypoints[k].along_m);
            if approach_m < glide_m {
                let from = match m.heights {
                    Heights::Level { above_home_m, .. } => format!("{above_home_m} m"),
                    Heights::Planned { .. } => format!("{height_m:.0} m above the landing point"),
                };
                warnings.push(format!(
                    "the landing approach (the last leg, {approach_m:.0} m) is shorter than a {LANDING_GLIDE_DEG}° glide \
                     from {from} ({glide_m:.0} m): plan the approach in the ground station"
                ));
            }
            if let (Some(k), Some(t)) = (waypoints.len().checked_sub(2), &m.scenario.terrain) {
                if let Some((above_m, before_m)) =
                    glide_obstruction(t, waypoints[k].position_m, at.position_m, at.amsl_m)
                {
                    warnings.push(format!(
                        "the ground rises {above_m:.0} m into a {LANDING_GLIDE_DEG}° glide to the landing point, \
                         {before_m:.0} m before it along the last leg: plan the approach in the ground station"
                    ));
                }
            }
            EndItems::Land { at }
        }
        MissionEnd::Return => {
            let turn = ck.disc_overlaps(last.position_m, radius_m, &at_end, z_at(&last));
            if !turn.is_empty() {
                warnings.push(format!(
                    "turning back at the arrival point takes a circle of {radius_m:.0} m round it, which reaches into {}",
                    list(&turn)
                ));
            }
            if let (Some(g), true) = (loiter.ground_top_m(last.position_m), m.planned()) {
                let clearance = m.scenario.vertical.min_clearance_m;
                if last.amsl_m < g + clearance {
                    warnings.push(format!(
                        "turning back at the arrival point at {:.0} m takes a circle of {radius_m:.0} m round it over \
                         ground up to {g:.0} m, less than the {clearance:.0} m clearance",
                        last.amsl_m
                    ));
                }
            }
            let at_start = ck.areas_at(first.position_m, z_at(&first));
            let (start_at, _) = loiter.altitude(first.position_m, &first);
            let home = ck.disc_overlaps(first.position_m, radius_m, &at_start, start_at.map(|l| l.amsl_m));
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
            let center = loiter.center(first.position_m, &first, 2.0 * last.along_m, &mut notes, &mut warnings);
            EndItems::Return { waypoints: back, center, radius_m }
        }
    };
    if end != MissionEnd::Return && waypoints.len() > 1 {
        let mut exempt = at_end.clone();
        exempt.extend(ck.areas_at(first.position_m, None));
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
    let home_amsl_m = match m.heights {
        Heights::Level { home_m, .. } => home_m,
        Heights::Planned { terrain: true } => first.ground_m.unwrap_or(m.options.home_altitude_m),
        Heights::Planned { terrain: false } => m.options.home_altitude_m,
    };
    MissionPlan { waypoints, end: end_items, report, notes, warnings, frame, home_amsl_m }
}

/// A loiter's altitude where altitude is planned: the altitude it is entered at, raised
/// where the ground under its circle (and [`LOITER_GROUND_MARGIN_M`] beyond) needs more.
#[derive(Debug, Clone, Copy)]
struct LoiterAltitude {
    /// Altitude above mean sea level, m (at the centre, in the terrain frame).
    amsl_m: f64,
    /// Altitude as written in the mission's frame, m.
    written_m: f64,
    /// Highest ground under the circle, m, when known.
    ground_top_m: Option<f64>,
    /// How much it was raised above the entry altitude, m.
    raised_m: f64,
}

/// Where and how high the mission's final loiter flies.
struct Loiter<'a, 'b> {
    m: &'a Mission<'b>,
    frame: PlanFrame,
    radius_m: f64,
}

impl Loiter<'_, '_> {
    /// The highest ground within the loiter's reach of `c` (the circle and the margin),
    /// m; `None` without terrain or where it is not wholly known.
    fn ground_top_m(&self, c: Vec2) -> Option<f64> {
        let t = self.m.scenario.terrain.as_ref()?;
        let reach = self.radius_m + LOITER_GROUND_MARGIN_M;
        let top = t.envelope(&Aabb::around(c, 1.0), 25.0, reach).value_m(c);
        top.is_finite().then_some(top)
    }

    /// The loiter's altitude round `c`, entered from waypoint `from` (`None` for a scenario
    /// planned in the plane, which loiters at the export altitude), and whether the ground
    /// under it is unknown.
    fn altitude(&self, c: Vec2, from: &Waypoint) -> (Option<LoiterAltitude>, bool) {
        if !self.m.planned() {
            return (None, false);
        }
        let clearance = self.m.scenario.vertical.min_clearance_m;
        let top = self.ground_top_m(c);
        let unknown = self.m.scenario.terrain.is_some() && top.is_none();
        let ground_c = self.m.scenario.terrain.as_ref().and_then(|t| t.height_m(c));
        let at = match (self.frame, top, ground_c) {
            // the autopilot holds its height above the terrain round the circle
            (PlanFrame::AboveTerrain, _, Some(g)) => {
                let h = from.altitude_m.max(clearance);
                LoiterAltitude { amsl_m: g + h, written_m: h, ground_top_m: top, raised_m: h - from.altitude_m }
            }
            (_, Some(top), _) => {
                let z = from.amsl_m.max(top + clearance);
                LoiterAltitude { amsl_m: z, written_m: z, ground_top_m: Some(top), raised_m: z - from.amsl_m }
            }
            _ => LoiterAltitude { amsl_m: from.amsl_m, written_m: from.amsl_m, ground_top_m: None, raised_m: 0.0 },
        };
        (Some(at), unknown)
    }

    /// The loiter's centre item at `c`, entered from waypoint `from`, `along_m` along the
    /// mission; what the crew should know of its altitude goes to `notes` and `warnings`.
    fn center(
        &self,
        c: Vec2,
        from: &Waypoint,
        along_m: f64,
        notes: &mut Vec<String>,
        warnings: &mut Vec<String>,
    ) -> Waypoint {
        let ground_m = self.m.scenario.terrain.as_ref().and_then(|t| t.height_m(c));
        let base = Waypoint { position: self.m.frame.to_geo(c), position_m: c, ground_m, along_m, ..*from };
        let (Some(at), unknown) = self.altitude(c, from) else { return base };
        let v = &self.m.scenario.vertical;
        if unknown {
            warnings.push(format!(
                "the DEM does not cover the whole loiter circle ({:.0} m radius): check the ground under it",
                self.radius_m
            ));
        }
        if at.raised_m > 0.5 {
            notes.push(format!(
                "the loiter flies {:.0} m higher than the waypoint before it, at {:.0} m {}, to keep {:.0} m above \
                 the ground under its circle (up to {:.0} m): the vehicle climbs as it enters it",
                at.raised_m,
                at.written_m,
                self.frame.describe(),
                v.min_clearance_m,
                at.ground_top_m.unwrap_or(f64::NAN)
            ));
        }
        let top_amsl = match (self.frame, at.ground_top_m) {
            (PlanFrame::AboveTerrain, Some(g)) => g + at.written_m,
            _ => at.amsl_m,
        };
        if top_amsl > v.ceiling_m + CEILING_SLACK_M {
            warnings.push(format!(
                "the loiter reaches {top_amsl:.0} m above mean sea level, above the vehicle's ceiling of {:.0} m",
                v.ceiling_m
            ));
        }
        Waypoint { altitude_m: at.written_m, amsl_m: at.amsl_m, ..base }
    }
}

/// Where the ground along the last leg, from `from` to the landing point `at` on ground
/// `ground_m`, rises above a [`LANDING_GLIDE_DEG`] glide to it: how far above it at most, m,
/// and how far before the landing point, m; read every 10 m.
fn glide_obstruction(t: &crate::terrain::Terrain, from: Vec2, at: Vec2, ground_m: f64) -> Option<(f64, f64)> {
    let len = from.distance(at);
    let n = ((len / 10.0).ceil() as usize).max(1);
    let mut profile = Vec::new();
    t.profile_m(at, from, n, &mut profile);
    let slope = LANDING_GLIDE_DEG.to_radians().tan();
    profile
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, g)| g.is_finite())
        .map(|(k, g)| {
            let before = len * k as f64 / n as f64;
            (g - (ground_m + before * slope), before)
        })
        .filter(|(above, _)| *above > 0.0)
        .max_by(|a, b| a.0.total_cmp(&b.0))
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
        let ck = Checker::new(&frame, points, areas, Vec::new(), None);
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
        let ck = Checker::new(&frame, points, areas, Vec::new(), None);
        let over = ck.disc_overlaps(Vec2::new(1000.0, 0.0), 100.0, &[], None);
        assert_eq!(over.len(), 1);
        assert!((over[0].1 - 80.0).abs() < 1e-6, "{over:?}");
        assert!(ck.disc_overlaps(Vec2::new(1200.0, 0.0), 100.0, &[], None).is_empty());
        let crossed = ck.line_enters(Vec2::new(0.0, 1000.0), Vec2::new(1000.0, 0.0), &[]);
        assert_eq!(crossed.len(), 1);
        assert!(ck.line_enters(Vec2::new(0.0, 1000.0), Vec2::new(1000.0, 0.0), &[0]).is_empty());
    }

    /// A climb over a cylinder 1 km in radius whose ceiling is 900 m: the flown path rises
    /// from 900 m at x = ±2 km to 1000 m over its centre (75 m above the ceiling over its
    /// rim), in points every 10 m.
    fn over_a_low_ceiling() -> (LocalFrame, Vec<Vec2>, Vec<f64>, Vec<Area>) {
        let frame = LocalFrame::new(GeoPoint::new(46.0, 11.0), OriginSource::Scenario);
        let xs: Vec<f64> = (0..=400).map(|k| -2_000.0 + 10.0 * f64::from(k)).collect();
        let points = xs.iter().map(|x| Vec2::new(*x, 0.0)).collect();
        let z = xs.iter().map(|x| 900.0 + 100.0 * (1.0 - (x / 2_000.0).powi(2))).collect();
        let area =
            Area::new("threat 0".into(), 0, false, Shape::Circle(Circle::new(Vec2::ZERO, 1_000.0)), 0.0, Drawn::Plane)
                .with_band((0.0, 900.0));
        (frame, points, z, vec![area])
    }

    #[test]
    fn a_leg_over_a_low_ceiling_keeps_above_it_where_the_flown_path_does() {
        let (frame, points, z, areas) = over_a_low_ceiling();
        let vertical = Vertical::new(&points, z.clone(), None, 100.0, 5_000.0, PlanFrame::Amsl);
        let ck = Checker::new(&frame, points.clone(), areas.clone(), Vec::new(), Some(vertical));
        let last = points.len() - 1;
        // straight across at 900 m it would skim the ceiling all the way over the footprint
        let whole = ck.check_leg(0, last);
        let (what, leg, path) = whole.shortfall.clone().expect("the leg meets the ceiling");
        assert_eq!(what, "threat 0");
        assert!(leg <= 0.0 && path > 70.0, "leg {leg}, path {path}");
        // in the plane the same leg is fine: the footprint is all the path flies through
        let flat = Checker::new(&frame, points.clone(), areas, Vec::new(), None);
        assert!(flat.check_leg(0, last).shortfall.is_none());
        let (idx, shortened, failed) = ck.choose(5_000.0);
        assert!(failed.is_empty() && shortened >= 1, "{failed:?}");
        for w in idx.windows(2) {
            // the leg's own altitude, linear between its waypoints, over the footprint
            let (a, b) = (points[w[0]].x, points[w[1]].x);
            for k in 0..=200 {
                let f = f64::from(k) / 200.0;
                let x = a + f * (b - a);
                let alt = z[w[0]] + f * (z[w[1]] - z[w[0]]);
                if x.abs() <= 1_000.0 {
                    assert!(alt > 900.0, "leg {w:?} at x = {x}: {alt} m, under the ceiling");
                }
            }
        }
        let report = ck.verify_legs(&idx);
        assert!(report.problems.is_empty(), "{:?}", report.problems);
    }

    #[test]
    fn legs_over_a_ridge_the_flown_path_hugs_are_split_to_keep_the_clearance() {
        // a triangular ridge of 800 m at x = 0 over ground of 200 m, and a flown path 120 m
        // above it, in points every 10 m
        let frame = LocalFrame::new(GeoPoint::new(46.0, 11.0), OriginSource::Scenario);
        let region = Aabb::from_corners(Vec2::new(-3_000.0, -1_000.0), Vec2::new(3_000.0, 1_000.0));
        let ridge = |p: Vec2| 200.0 + 600.0 * (1.0 - p.x.abs() / 1_500.0).max(0.0);
        let dem = crate::terrain::synth::dem_from_fn(&frame, &region, 50.0, ridge);
        let terrain = crate::terrain::Terrain::new(dem, frame, "ridge");
        let points: Vec<Vec2> = (0..=500).map(|k| Vec2::new(-2_500.0 + 10.0 * f64::from(k), 0.0)).collect();
        let z: Vec<f64> = points.iter().map(|p| terrain.height_m(*p).expect("covered") + 120.0).collect();
        let vertical = Vertical::new(&points, z.clone(), Some(&terrain), 100.0, 5_000.0, PlanFrame::Amsl);
        let ck = Checker::new(&frame, points.clone(), Vec::new(), Vec::new(), Some(vertical));
        let last = points.len() - 1;
        let whole = ck.check_leg(0, last);
        let (what, leg, _) = whole.shortfall.clone().expect("a straight leg runs into the ridge");
        assert_eq!(what, "the ground");
        assert!(leg < -300.0, "{leg}");
        let (idx, _, failed) = ck.choose(5_000.0);
        assert!(failed.is_empty(), "{failed:?}");
        // a waypoint near the crest at least: the chords up each flank clear it
        assert!(idx.len() >= 3, "{idx:?}");
        assert!(idx.iter().any(|&k| points[k].x.abs() <= 100.0), "{idx:?}");
        for w in idx.windows(2) {
            let (a, b) = (points[w[0]], points[w[1]]);
            for k in 0..=1000 {
                let f = f64::from(k) / 1000.0;
                let alt = z[w[0]] + f * (z[w[1]] - z[w[0]]);
                let clear = alt - terrain.height_m(a.lerp(b, f)).expect("covered");
                assert!(clear >= 100.0 - GROUND_TOLERANCE_M, "leg {w:?} at {f}: {clear} m above the ground");
            }
        }
        let report = ck.verify_legs(&idx);
        assert!(report.problems.is_empty(), "{:?}", report.problems);
        let (least, required) = report.ground_clearance_min_m.expect("over terrain");
        assert!(least >= 100.0 - GROUND_TOLERANCE_M && required == 100.0, "{least} {required}");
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
