//! Scenarios: what the mission is (area, start, goal, vehicle, threats, planner settings).
//!
//! A [`Scenario`] is the validated, SI-unit form of a [`ScenarioFile`]. It keeps the file it
//! came from, so writing a scenario back out reproduces exactly what was read.

mod check;
mod embedded;
mod error;
mod file;
mod geo;
mod import;
mod limits;
mod load;
mod vertical;

pub use embedded::{PRESETS, Preset, preset, preset_names};
pub use error::{FieldProblem, ScenarioError};
pub use file::{
    AreaFile, FenceFile, GoalFile, MotionFile, PlannerFile, ScenarioFile, StartFile, TerrainFile, ThreatFile,
    VehicleFile,
};
pub use import::{AREA_MARGIN_FRACTION, AREA_MARGIN_MIN_KM, ImportError, ImportSettings, geojson_scenario};
pub use limits::{
    MAX_ANGLE_DEG, MAX_AREA_SIDE_KM, MAX_COORDINATE_KM, MAX_FILE_BYTES, MAX_POLYGON_VERTICES, MAX_RADIUS_KM,
    MAX_THREAT_SPEED_KMH, MAX_THREATS, MAX_TOTAL_VERTICES, MIN_SPEED_KMH,
};
pub(crate) use load::from_file_in_plane;
pub use load::{Format, from_file, from_path, from_str, from_str_in_dir, read_text, resolve};
pub use vertical::START_MARGIN_M;

use crate::airspace::Airspace;
use crate::geo::{GeoPoint, LocalFrame, OriginSource};
use crate::geometry::{Aabb, Vec2};
use crate::terrain::Terrain;
use crate::threat::{Circle, MotionModel, MovingCircle, Radar, Shape, ThreatField};
use crate::vehicle::{VehicleLimits, VehicleState, VerticalLimits};
use std::sync::Arc;
pub(crate) use vertical::TerrainSource;

/// The arrival circle: the mission ends when the UAV enters it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Centre, m.
    pub center_m: Vec2,
    /// Arrival radius, m.
    pub radius_m: f64,
}

/// How far inside the arrival circle routes and horizons aim, m: a route that ends exactly
/// on the rim leaves the UAV a rounding error short of arriving, and a receding horizon
/// aiming there creeps along the rim.
pub const ARRIVAL_INSET_M: f64 = 30.0;

impl Goal {
    /// Radius of the circle on which routes end, m: [`ARRIVAL_INSET_M`] inside the rim, but
    /// never less than half the radius.
    #[must_use]
    pub fn aim_radius_m(&self) -> f64 {
        (self.radius_m - ARRIVAL_INSET_M).max(0.5 * self.radius_m)
    }

    /// Signed distance to the arrival circle, m (negative inside).
    #[must_use]
    pub fn signed_distance_m(&self, p: Vec2) -> f64 {
        p.distance(self.center_m) - self.radius_m
    }

    /// Whether `p` has arrived (is in the closed circle).
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        self.signed_distance_m(p) <= 0.0
    }
}

/// A convex inclusion boundary the UAV must not leave.
#[derive(Debug, Clone, PartialEq)]
pub struct Fence {
    vertices_m: Vec<Vec2>,
    /// Outward unit normal `n` and offset `c` of each edge: inside is `n·p ≤ c`.
    halfplanes: Vec<(Vec2, f64)>,
}

impl Fence {
    /// Fence through the vertices of a convex polygon (either orientation).
    #[must_use]
    pub fn new(mut vertices_m: Vec<Vec2>) -> Self {
        let n = vertices_m.len();
        let area: f64 = (0..n).map(|i| vertices_m[i].perp_dot(vertices_m[(i + 1) % n])).sum();
        if area < 0.0 {
            vertices_m.reverse();
        }
        let halfplanes = (0..n)
            .map(|i| {
                let a = vertices_m[i];
                let e = (vertices_m[(i + 1) % n] - a).normalize_or_zero();
                let normal = Vec2::new(e.y, -e.x);
                (normal, normal.dot(a))
            })
            .collect();
        Self { vertices_m, halfplanes }
    }

    /// Rectangular fence.
    #[must_use]
    pub fn rectangle(min_m: Vec2, max_m: Vec2) -> Self {
        Self::new(vec![min_m, Vec2::new(max_m.x, min_m.y), max_m, Vec2::new(min_m.x, max_m.y)])
    }

    /// Vertices, counter-clockwise, m.
    #[must_use]
    pub fn vertices_m(&self) -> &[Vec2] {
        &self.vertices_m
    }

    /// Edge half-planes `(n, c)`: inside is `n·p ≤ c`.
    #[must_use]
    pub fn halfplanes(&self) -> &[(Vec2, f64)] {
        &self.halfplanes
    }

    /// Whether `p` is inside or on the fence.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        self.halfplanes.iter().all(|(n, c)| n.dot(p) <= c + 1e-9)
    }

    /// Bounding box.
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        Aabb::from_points(self.vertices_m.iter().copied())
    }

    /// Distance from `p` to the fenced area, m: 0 inside or on the fence, else the distance
    /// to its nearest edge.
    #[must_use]
    pub fn distance_m(&self, p: Vec2) -> f64 {
        if self.contains(p) {
            return 0.0;
        }
        let n = self.vertices_m.len();
        (0..n)
            .map(|i| {
                let (q, _) =
                    crate::geometry::closest_point_on_segment(p, self.vertices_m[i], self.vertices_m[(i + 1) % n]);
                p.distance(q)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// One threat of the scenario, in file order.
#[derive(Debug, Clone, PartialEq)]
pub enum ThreatSpec {
    /// A static threat area, between a floor and a ceiling.
    Static {
        /// Optional label.
        name: Option<String>,
        /// Its shape.
        shape: Shape,
        /// Lowest altitude covered, m above mean sea level (`−∞`: from the ground).
        floor_m: f64,
        /// Highest altitude covered, m above mean sea level (`+∞`: the whole column).
        ceiling_m: f64,
    },
    /// A ground radar.
    Radar {
        /// Optional label.
        name: Option<String>,
        /// The radar (its antenna above the ground at its site).
        radar: Radar,
    },
    /// A moving threat.
    Moving {
        /// Optional label.
        name: Option<String>,
        /// Its initial state and motion model.
        threat: MovingCircle,
    },
}

impl ThreatSpec {
    /// Label given in the file, if any.
    #[must_use]
    pub fn name(&self) -> Option<&str> {
        match self {
            ThreatSpec::Static { name, .. } | ThreatSpec::Moving { name, .. } | ThreatSpec::Radar { name, .. } => {
                name.as_deref()
            }
        }
    }
}

/// Planner settings in SI units, with the documented defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerSettings {
    /// λ (the paper's α): cost of one metre inside a threat, in metres of flight.
    pub exposure_weight: f64,
    /// Bézier segments per horizon (the paper: 3).
    pub horizon_segments: usize,
    /// Nominal flight time of one segment, s.
    pub segment_time_s: f64,
    /// Preferred airspeed, m/s.
    pub cruise_speed_mps: f64,
    /// Give up after this many horizons.
    pub max_horizons: usize,
    /// Give up after this much planning wall time, s.
    pub max_planning_time_s: f64,
    /// Clearance kept from moving threats, m.
    pub safety_margin_m: f64,
    /// β of eq. 16: weight of heading changes while avoiding.
    pub heading_change_weight: f64,
    /// γ of eq. 16: weight of speed changes while avoiding.
    pub speed_change_weight: f64,
    /// μ(cpa) above which a moving threat must be avoided.
    pub risk_threshold: f64,
    /// Seed and guide horizons with the global search.
    pub global_guidance: bool,
    /// World step of the closed loop, s.
    pub world_step_s: f64,
}

impl PlannerSettings {
    /// Defaults for a vehicle starting at `start_speed_mps`.
    #[must_use]
    pub fn defaults(start_speed_mps: f64) -> Self {
        Self {
            exposure_weight: 10.0,
            horizon_segments: 3,
            segment_time_s: 150.0,
            cruise_speed_mps: start_speed_mps,
            max_horizons: 2000,
            max_planning_time_s: 30.0,
            safety_margin_m: 500.0,
            heading_change_weight: 5.0,
            speed_change_weight: 10.0,
            risk_threshold: 0.6,
            global_guidance: true,
            world_step_s: 0.1,
        }
    }

    /// Same settings with another exposure weight.
    #[must_use]
    pub fn with_exposure_weight(mut self, weight: f64) -> Self {
        self.exposure_weight = weight;
        self
    }

    /// Same settings with another planning-time budget.
    #[must_use]
    pub fn with_max_planning_time_s(mut self, seconds: f64) -> Self {
        self.max_planning_time_s = seconds;
        self
    }
}

/// A validated scenario in SI units.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// One line on what the scene shows.
    pub description: Option<String>,
    /// Map extent, m.
    pub area: Aabb,
    /// Hard inclusion boundary, if any.
    pub fence: Option<Fence>,
    /// Initial state.
    pub start: VehicleState,
    /// Arrival circle.
    pub goal: Goal,
    /// Vehicle limits.
    pub vehicle: VehicleLimits,
    /// Sensing range for moving threats, m.
    pub sensing_range_m: f64,
    /// Threats in file order (their index is their id).
    pub threats: Vec<ThreatSpec>,
    /// Default motion model of moving threats.
    pub threat_motion: MotionModel,
    /// Planner settings.
    pub planner: PlannerSettings,
    /// Vertical limits: climb and descent rates, clearance above the ground, ceiling.
    pub vertical: VerticalLimits,
    /// The ground, when the scenario has a DEM.
    pub terrain: Option<Terrain>,
    /// Where altitude is planned (terrain, a threat with a floor or a ceiling, or a radar):
    /// the airspace the planner reads.
    airspace: Option<Arc<Airspace>>,
    /// Where the DEM file is looked for.
    pub(crate) terrain_source: TerrainSource,
    file: ScenarioFile,
    /// The local plane and its geographic origin.
    pub(crate) frame: LocalFrame,
    /// The document as written, when it was geographic (its `file` is then the projection).
    pub(crate) source: Option<serde_json::Value>,
}

/// Two scenarios are equal when they describe the same flight: where the DEM was read
/// from (a directory or the compiled-in presets) is not part of that, the DEM itself is.
impl PartialEq for Scenario {
    fn eq(&self, other: &Self) -> bool {
        // destructured so that a new field cannot be forgotten here
        let Scenario {
            name,
            description,
            area,
            fence,
            start,
            goal,
            vehicle,
            sensing_range_m,
            threats,
            threat_motion,
            planner,
            vertical,
            terrain,
            airspace,
            terrain_source: _,
            file,
            frame,
            source,
        } = self;
        *name == other.name
            && *description == other.description
            && *area == other.area
            && *fence == other.fence
            && *start == other.start
            && *goal == other.goal
            && *vehicle == other.vehicle
            && *sensing_range_m == other.sensing_range_m
            && *threats == other.threats
            && *threat_motion == other.threat_motion
            && *planner == other.planner
            && *vertical == other.vertical
            && *terrain == other.terrain
            && *airspace == other.airspace
            && *file == other.file
            && *frame == other.frame
            && *source == other.source
    }
}

impl Scenario {
    /// The file this scenario was read from, in the km frame (writing it back reproduces
    /// the input). For a geographic scenario this is its projection into the local plane,
    /// which is what the planner and `uavplan verify` work in; [`Scenario::source_document`]
    /// is what was written.
    #[must_use]
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// The document as written, for a scenario that names an origin or gives positions in
    /// lat/lon (`None` for a plain km-frame file, which [`Scenario::file`] reproduces).
    #[must_use]
    pub fn source_document(&self) -> Option<&serde_json::Value> {
        self.source.as_ref()
    }

    /// The local east-north plane: its geographic origin and where that came from.
    #[must_use]
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }

    /// Whether the scenario is anchored to a real place (an origin given in the file, a
    /// geographic start, or `--origin`), rather than placed at [`crate::geo::DEFAULT_ORIGIN`].
    #[must_use]
    pub fn is_geographic(&self) -> bool {
        !self.frame.is_default()
    }

    /// The same scenario in the plane centred on `origin` (for `--origin`): a geographic
    /// document is projected anew there; a km-frame one keeps its coordinates and has its
    /// (0, 0) placed at `origin`.
    ///
    /// # Errors
    /// As loading: a position too far from the new origin is refused.
    pub fn with_origin(self, origin: GeoPoint) -> Result<Scenario, ScenarioError> {
        match &self.source {
            Some(doc) => load::from_geographic(doc.clone(), Format::Json, Some(origin), &self.terrain_source),
            None => {
                let mut s = Scenario { frame: LocalFrame::new(origin, OriginSource::Option), ..self };
                vertical::attach(&mut s)?;
                Ok(s)
            }
        }
    }

    /// The static threats' footprints, indexed for fast queries (radars left out).
    #[must_use]
    pub fn static_field(&self) -> ThreatField {
        ThreatField::new(
            self.threats
                .iter()
                .enumerate()
                .filter_map(|(i, t)| match t {
                    ThreatSpec::Static { shape, .. } => Some((i, shape.clone())),
                    ThreatSpec::Moving { .. } | ThreatSpec::Radar { .. } => None,
                })
                .collect(),
        )
    }

    /// Every static threat as a whole column: the footprints, and each radar as the disc of
    /// its range. The methods that plan in the plane see the threats so.
    #[must_use]
    pub fn column_field(&self) -> ThreatField {
        ThreatField::new(
            self.threats
                .iter()
                .enumerate()
                .filter_map(|(i, t)| match t {
                    ThreatSpec::Static { shape, .. } => Some((i, shape.clone())),
                    ThreatSpec::Radar { radar, .. } => {
                        Some((i, Shape::Circle(Circle::new(radar.center_m(), radar.range_m()))))
                    }
                    ThreatSpec::Moving { .. } => None,
                })
                .collect(),
        )
    }

    /// Whether altitude is planned: the scenario has terrain, a threat with a floor or a
    /// ceiling, or a radar. Without any, a plan is flown level at the start's altitude, as
    /// in the plane.
    #[must_use]
    pub fn plans_altitude(&self) -> bool {
        self.airspace.is_some()
    }

    /// The airspace the planner reads, where altitude is planned.
    #[must_use]
    pub fn airspace(&self) -> Option<&Arc<Airspace>> {
        self.airspace.as_ref()
    }

    /// The altitude at the start, m above mean sea level.
    #[must_use]
    pub fn start_altitude_m(&self) -> f64 {
        self.start.altitude_m
    }

    /// The region the global route is searched over: the area, the start and the arrival
    /// circle, with a margin of 15 % of the larger side, within the fence.
    #[must_use]
    pub fn search_region(&self, from_m: Vec2) -> Aabb {
        let core = self.area.including(from_m).union(Aabb::around(self.goal.center_m, self.goal.radius_m));
        let margin = 0.15 * core.size().max_element();
        let region = core.inflated(margin);
        match &self.fence {
            Some(f) => {
                let fb = f.bounding_box();
                Aabb { min: region.min.max(fb.min), max: region.max.min(fb.max) }
            }
            None => region,
        }
    }

    /// The same scenario with every threat as a whole column (floors and ceilings dropped,
    /// each radar the disc of its range), over the same terrain: the plan a 3-D plan must not
    /// be worse than.
    ///
    /// # Errors
    /// As loading (the airspace is built anew).
    pub fn as_full_column(&self) -> Result<Scenario, ScenarioError> {
        let mut s = self.clone();
        s.threats = self
            .threats
            .iter()
            .map(|t| match t {
                ThreatSpec::Static { name, shape, .. } => ThreatSpec::Static {
                    name: name.clone(),
                    shape: shape.clone(),
                    floor_m: f64::NEG_INFINITY,
                    ceiling_m: f64::INFINITY,
                },
                ThreatSpec::Radar { name, radar } => ThreatSpec::Static {
                    name: name.clone(),
                    shape: Shape::Circle(Circle::new(radar.center_m(), radar.range_m())),
                    floor_m: f64::NEG_INFINITY,
                    ceiling_m: f64::INFINITY,
                },
                other => other.clone(),
            })
            .collect();
        match self.airspace.clone().filter(|_| s.terrain.is_some()) {
            // the same ground: the terrain envelope is shared
            Some(base) => vertical::rebuild_airspace(&mut s, &base),
            None => {
                s.airspace = None;
                vertical::build_airspace(&mut s)?;
            }
        }
        Ok(s)
    }

    /// The moving threats with their ids.
    #[must_use]
    pub fn moving_threats(&self) -> Vec<(usize, MovingCircle)> {
        self.threats
            .iter()
            .enumerate()
            .filter_map(|(i, t)| match t {
                ThreatSpec::Moving { threat, .. } => Some((i, *threat)),
                ThreatSpec::Static { .. } | ThreatSpec::Radar { .. } => None,
            })
            .collect()
    }

    /// Whether any threat moves.
    #[must_use]
    pub fn has_moving_threats(&self) -> bool {
        self.threats.iter().any(|t| matches!(t, ThreatSpec::Moving { .. }))
    }

    /// Length of the area's diagonal, m (the paper's `√2·L`).
    #[must_use]
    pub fn area_diagonal_m(&self) -> f64 {
        self.area.size().length()
    }

    /// Same scenario with other planner settings.
    #[must_use]
    pub fn with_planner(mut self, planner: PlannerSettings) -> Self {
        self.planner = planner;
        self
    }

    /// Same scenario with another default threat motion model.
    #[must_use]
    pub fn with_threat_motion(mut self, model: MotionModel) -> Self {
        self.threat_motion = model;
        self
    }
}
