//! The scenario file format: a serde mirror of what users write, in the units they write.
//!
//! Keys carry their unit (`radius_km`, `speed_kmh`, `accel_mps2`, `heading_deg`); angles are
//! degrees from east, counter-clockwise. Unknown keys are errors, not silent defaults. The
//! format is documented in `docs/formats.md`; [`super::load`] turns it into a validated
//! [`super::Scenario`].

use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name, shown in reports.
    pub name: String,
    /// One line on what the scene shows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Map extent (the paper's L): plots, normalisation and the global search's extent. It
    /// does not fence the UAV in.
    pub area: AreaFile,
    /// Optional hard boundary the UAV must stay inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fence: Option<FenceFile>,
    /// Initial state.
    pub start: StartFile,
    /// Mission (arrival) area.
    pub goal: GoalFile,
    /// Vehicle limits.
    pub vehicle: VehicleFile,
    /// Threat areas, static and moving; their position in this list is their id.
    #[serde(default)]
    pub threats: Vec<ThreatFile>,
    /// Default motion of moving threats (constant velocity when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threat_motion: Option<MotionFile>,
    /// Planner settings; every key is optional.
    #[serde(default, skip_serializing_if = "PlannerFile::is_default")]
    pub planner: PlannerFile,
}

/// Rectangular map extent, km.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaFile {
    /// South-west corner, km.
    pub min_km: [f64; 2],
    /// North-east corner, km.
    pub max_km: [f64; 2],
}

/// Hard inclusion boundary, km: either a rectangle (`min_km` and `max_km`) or a convex
/// polygon (`vertices_km`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FenceFile {
    /// South-west corner of a rectangular fence, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_km: Option<[f64; 2]>,
    /// North-east corner of a rectangular fence, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_km: Option<[f64; 2]>,
    /// Vertices of a convex polygonal fence, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices_km: Option<Vec<[f64; 2]>>,
}

/// Initial state of the UAV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartFile {
    /// Position, km.
    pub position_km: [f64; 2],
    /// Heading, degrees from east, counter-clockwise.
    pub heading_deg: f64,
    /// Airspeed, km/h.
    pub speed_kmh: f64,
}

/// Mission area: the mission ends when the UAV enters this circle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalFile {
    /// Centre, km.
    pub center_km: [f64; 2],
    /// Arrival radius, km.
    pub radius_km: f64,
}

/// Vehicle limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// Airspeed range `[min, max]`, km/h.
    pub speed_kmh: [f64; 2],
    /// Tangential acceleration range `[min, max]`, m/s²; must contain 0.
    pub accel_mps2: [f64; 2],
    /// Largest bank angle, degrees (turn-rate limit `g·tan φ / v`).
    #[serde(default = "default_bank_deg")]
    pub max_bank_deg: f64,
    /// Range within which moving threats are sensed, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing_range_km: Option<f64>,
}

fn default_bank_deg() -> f64 {
    30.0
}

/// One threat area.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ThreatFile {
    /// Disc.
    Circle {
        /// Centre, km.
        center_km: [f64; 2],
        /// Radius, km.
        radius_km: f64,
        /// Optional label.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    /// Fan-shaped sector.
    Sector {
        /// Apex, km.
        center_km: [f64; 2],
        /// Radius, km.
        radius_km: f64,
        /// Direction the sector faces, degrees from east, counter-clockwise.
        axis_deg: f64,
        /// Full opening angle, degrees, in `(0, 360]`.
        span_deg: f64,
        /// Optional label.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    /// Simple polygon (convex or not).
    Polygon {
        /// Vertices, km, in order; the ring closes itself.
        vertices_km: Vec<[f64; 2]>,
        /// Optional label.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    /// Disc moving over time.
    MovingCircle {
        /// Centre at mission time zero, km.
        center_km: [f64; 2],
        /// Radius, km.
        radius_km: f64,
        /// Velocity, m/s (east, north).
        velocity_mps: [f64; 2],
        /// Motion model of this threat (the scenario's `threat_motion` when absent).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        manoeuvre: Option<MotionFile>,
        /// Optional label.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
}

/// Motion model of moving threats.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionFile {
    /// Straight line at the initial velocity.
    ConstantVelocity,
    /// Seeded random manoeuvres within bounds (the paper's threat model).
    RandomManoeuvre {
        /// Speed bound, km/h (the paper: 50).
        #[serde(default = "default_threat_speed_kmh")]
        speed_max_kmh: f64,
        /// Tangential acceleration bound, m/s² (the paper: 1).
        #[serde(default = "default_threat_accel")]
        accel_max_mps2: f64,
        /// Turn-rate bound, rad/s (the paper: 0.2).
        #[serde(default = "default_threat_turn")]
        turn_rate_max_radps: f64,
        /// How long each random command is held, s.
        #[serde(default = "default_hold_s")]
        command_hold_s: f64,
    },
}

fn default_threat_speed_kmh() -> f64 {
    50.0
}
fn default_threat_accel() -> f64 {
    1.0
}
fn default_threat_turn() -> f64 {
    0.2
}
fn default_hold_s() -> f64 {
    10.0
}

/// Planner settings as written in files; absent keys take the documented defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerFile {
    /// λ (the paper's α): cost of one km inside a threat, in km of flight. Default 10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exposure_weight: Option<f64>,
    /// Bézier segments per horizon. Default 3 (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon_segments: Option<usize>,
    /// Nominal flight time of one segment, s. Default 150.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment_time_s: Option<f64>,
    /// Preferred airspeed, km/h. Default: the start speed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cruise_speed_kmh: Option<f64>,
    /// Give up after this many horizons. Default 2000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_horizons: Option<usize>,
    /// Give up after this much planning wall time, s. Default 30.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_planning_time_s: Option<f64>,
    /// Clearance kept from moving threats, km. Default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_margin_km: Option<f64>,
    /// β of the paper's eq. 16: weight of heading changes while avoiding. Default 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_change_weight: Option<f64>,
    /// γ of the paper's eq. 16: weight of speed changes while avoiding. Default 10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_change_weight: Option<f64>,
    /// Collision risk μ(cpa) above which a moving threat must be avoided. Default 0.6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub risk_threshold: Option<f64>,
    /// Seed and guide every horizon with the global search (`true`, default), or plan each
    /// horizon from the straight distance to the goal alone, as the paper does (`false`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub global_guidance: Option<bool>,
    /// World step of the closed-loop simulation, s. Default 0.1 (the paper's Δt).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_step_s: Option<f64>,
}

impl PlannerFile {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}
