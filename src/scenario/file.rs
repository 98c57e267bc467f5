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
    /// Optional digital elevation model of the ground; with it, altitude is planned over
    /// the terrain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainFile>,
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
    #[serde(deserialize_with = "point::exact")]
    pub min_km: [f64; 2],
    /// North-east corner, km.
    #[serde(deserialize_with = "point::exact")]
    pub max_km: [f64; 2],
}

/// Hard inclusion boundary, km: either a rectangle (`min_km` and `max_km`) or a convex
/// polygon (`vertices_km`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FenceFile {
    /// South-west corner of a rectangular fence, km.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "point::exact_opt")]
    pub min_km: Option<[f64; 2]>,
    /// North-east corner of a rectangular fence, km.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "point::exact_opt")]
    pub max_km: Option<[f64; 2]>,
    /// Vertices of a convex polygonal fence, km.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "point::exact_vec_opt")]
    pub vertices_km: Option<Vec<[f64; 2]>>,
}

/// The ground under the mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainFile {
    /// A GeoTIFF (`.tif`) or SRTM (`.hgt`) DEM, relative to the scenario file; heights in
    /// metres above mean sea level.
    pub file: String,
}

/// Initial state of the UAV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartFile {
    /// Position, km.
    #[serde(deserialize_with = "point::exact")]
    pub position_km: [f64; 2],
    /// Heading, degrees from east, counter-clockwise.
    pub heading_deg: f64,
    /// Airspeed, km/h.
    pub speed_kmh: f64,
    /// Altitude, m above mean sea level. Default: `vehicle.min_clearance_m` above the
    /// ground at the start (above sea level without terrain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<f64>,
}

/// Mission area: the mission ends when the UAV enters this circle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalFile {
    /// Centre, km.
    #[serde(deserialize_with = "point::exact")]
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
    /// Vertical speed range `[largest descent (≤ 0), largest climb (> 0)]`, m/s. Default
    /// `[-5, 5]`.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "point::exact_opt")]
    pub climb_mps: Option<[f64; 2]>,
    /// Least height above the terrain anywhere on the path, m. Default 100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    /// Highest altitude, m above mean sea level. Default 5000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ceiling_m: Option<f64>,
}

fn default_bank_deg() -> f64 {
    30.0
}

/// One threat area.
///
/// Read through `raw::ThreatRaw`, a flat table of every key any kind has, rather than
/// serde's internally tagged enums: those buffer the table before looking at `kind`, which
/// loses the path of a field with the wrong type (`threats[2]` instead of
/// `threats[2].radius_km`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", try_from = "raw::ThreatRaw")]
pub enum ThreatFile {
    /// Disc (a vertical cylinder between `floor_m` and `ceiling_m`).
    Circle {
        /// Centre, km.
        center_km: [f64; 2],
        /// Radius, km.
        radius_km: f64,
        /// Lowest altitude covered, m above mean sea level (default: the whole column).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        floor_m: Option<f64>,
        /// Highest altitude covered, m above mean sea level (default: the whole column).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ceiling_m: Option<f64>,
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
        /// Lowest altitude covered, m above mean sea level (default: the whole column).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        floor_m: Option<f64>,
        /// Highest altitude covered, m above mean sea level (default: the whole column).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ceiling_m: Option<f64>,
        /// Optional label.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    /// Simple polygon (convex or not): a prism between `floor_m` and `ceiling_m`.
    Polygon {
        /// Vertices, km, in order; the ring closes itself.
        vertices_km: Vec<[f64; 2]>,
        /// Lowest altitude covered, m above mean sea level (default: the whole column).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        floor_m: Option<f64>,
        /// Highest altitude covered, m above mean sea level (default: the whole column).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ceiling_m: Option<f64>,
        /// Optional label.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    /// A ground radar: exposed where it has line of sight within its range
    /// (`crate::threat::Radar`).
    Radar {
        /// Site, km.
        center_km: [f64; 2],
        /// Antenna height above the ground at the site, m.
        antenna_agl_m: f64,
        /// Slant range, km.
        range_km: f64,
        /// Lowest elevation angle seen, degrees (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min_elevation_deg: Option<f64>,
        /// Lowest altitude seen, m above mean sea level (default: no floor).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        floor_m: Option<f64>,
        /// Highest altitude seen, m above mean sea level (default: no ceiling).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ceiling_m: Option<f64>,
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
///
/// Read through `raw::MotionRaw`, for the same reason as [`ThreatFile`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", try_from = "raw::MotionRaw")]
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

/// Points `[x, y]` read strictly: exactly two numbers.
///
/// serde's `[f64; 2]` stops reading after two elements; TOML then silently drops a third one
/// (`[1, 2, 3]` reads as `[1, 2]`) and JSON reports "trailing characters". Both are wrong
/// for a file format whose every point is a pair.
mod point {
    use serde::Deserialize;
    use serde::de::{self, Deserializer, IgnoredAny, SeqAccess, Visitor};
    use std::fmt;

    /// A point read strictly.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Pt(pub [f64; 2]);

    impl<'de> Deserialize<'de> for Pt {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = Pt;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    f.write_str("a point [x, y] of two numbers")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Pt, A::Error> {
                    let x: f64 = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(0, &self))?;
                    let y: f64 = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(1, &self))?;
                    let mut n = 2;
                    while seq.next_element::<IgnoredAny>()?.is_some() {
                        n += 1;
                    }
                    if n > 2 {
                        return Err(de::Error::invalid_length(n, &self));
                    }
                    Ok(Pt([x, y]))
                }
            }
            d.deserialize_seq(V)
        }
    }

    /// `[f64; 2]`, strictly.
    pub fn exact<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        Pt::deserialize(d).map(|p| p.0)
    }

    /// `Option<[f64; 2]>`, strictly.
    pub fn exact_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        Option::<Pt>::deserialize(d).map(|p| p.map(|p| p.0))
    }

    /// `Option<Vec<[f64; 2]>>`, strictly.
    pub fn exact_vec_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
        Option::<Vec<Pt>>::deserialize(d).map(|v| v.map(|v| v.into_iter().map(|p| p.0).collect()))
    }
}

/// Flat forms of the tagged threat and motion tables, read field by field so that every
/// error keeps its full path; [`TryFrom`] then checks which keys the kind allows.
mod raw {
    use super::point::{exact_opt, exact_vec_opt};
    use super::{MotionFile, ThreatFile};
    use serde::Deserialize;

    #[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum ThreatKind {
        Circle,
        Sector,
        Polygon,
        MovingCircle,
        Radar,
    }

    /// Every key of every threat kind.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct ThreatRaw {
        kind: ThreatKind,
        #[serde(default, deserialize_with = "exact_opt")]
        center_km: Option<[f64; 2]>,
        #[serde(default)]
        radius_km: Option<f64>,
        #[serde(default)]
        axis_deg: Option<f64>,
        #[serde(default)]
        span_deg: Option<f64>,
        #[serde(default, deserialize_with = "exact_vec_opt")]
        vertices_km: Option<Vec<[f64; 2]>>,
        #[serde(default, deserialize_with = "exact_opt")]
        velocity_mps: Option<[f64; 2]>,
        #[serde(default)]
        manoeuvre: Option<MotionFile>,
        #[serde(default)]
        floor_m: Option<f64>,
        #[serde(default)]
        ceiling_m: Option<f64>,
        #[serde(default)]
        antenna_agl_m: Option<f64>,
        #[serde(default)]
        range_km: Option<f64>,
        #[serde(default)]
        min_elevation_deg: Option<f64>,
        #[serde(default)]
        name: Option<String>,
    }

    /// The keys given, in declaration order.
    fn given(r: &ThreatRaw) -> Vec<&'static str> {
        let mut out = Vec::new();
        let mut key = |present: bool, name: &'static str| {
            if present {
                out.push(name);
            }
        };
        key(r.center_km.is_some(), "center_km");
        key(r.radius_km.is_some(), "radius_km");
        key(r.axis_deg.is_some(), "axis_deg");
        key(r.span_deg.is_some(), "span_deg");
        key(r.vertices_km.is_some(), "vertices_km");
        key(r.velocity_mps.is_some(), "velocity_mps");
        key(r.manoeuvre.is_some(), "manoeuvre");
        key(r.floor_m.is_some(), "floor_m");
        key(r.ceiling_m.is_some(), "ceiling_m");
        key(r.antenna_agl_m.is_some(), "antenna_agl_m");
        key(r.range_km.is_some(), "range_km");
        key(r.min_elevation_deg.is_some(), "min_elevation_deg");
        out
    }

    fn only(kind: &str, given: &[&'static str], allowed: &[&'static str]) -> Result<(), String> {
        match given.iter().find(|k| !allowed.contains(k)) {
            None => Ok(()),
            Some(k) => {
                let expected: Vec<String> = allowed.iter().chain(["name"].iter()).map(|a| format!("`{a}`")).collect();
                Err(format!("unknown field `{k}` for kind `{kind}`, expected one of {}", expected.join(", ")))
            }
        }
    }

    fn need<T>(v: Option<T>, key: &str) -> Result<T, String> {
        v.ok_or_else(|| format!("missing field `{key}`"))
    }

    impl TryFrom<ThreatRaw> for ThreatFile {
        type Error = String;
        fn try_from(r: ThreatRaw) -> Result<Self, String> {
            let keys = given(&r);
            match r.kind {
                ThreatKind::Circle => {
                    only("circle", &keys, &["center_km", "radius_km", "floor_m", "ceiling_m"])?;
                    Ok(ThreatFile::Circle {
                        center_km: need(r.center_km, "center_km")?,
                        radius_km: need(r.radius_km, "radius_km")?,
                        floor_m: r.floor_m,
                        ceiling_m: r.ceiling_m,
                        name: r.name,
                    })
                }
                ThreatKind::Sector => {
                    only("sector", &keys, &["center_km", "radius_km", "axis_deg", "span_deg", "floor_m", "ceiling_m"])?;
                    Ok(ThreatFile::Sector {
                        center_km: need(r.center_km, "center_km")?,
                        radius_km: need(r.radius_km, "radius_km")?,
                        axis_deg: need(r.axis_deg, "axis_deg")?,
                        span_deg: need(r.span_deg, "span_deg")?,
                        floor_m: r.floor_m,
                        ceiling_m: r.ceiling_m,
                        name: r.name,
                    })
                }
                ThreatKind::Polygon => {
                    only("polygon", &keys, &["vertices_km", "floor_m", "ceiling_m"])?;
                    Ok(ThreatFile::Polygon {
                        vertices_km: need(r.vertices_km, "vertices_km")?,
                        floor_m: r.floor_m,
                        ceiling_m: r.ceiling_m,
                        name: r.name,
                    })
                }
                ThreatKind::Radar => {
                    only(
                        "radar",
                        &keys,
                        &["center_km", "antenna_agl_m", "range_km", "min_elevation_deg", "floor_m", "ceiling_m"],
                    )?;
                    Ok(ThreatFile::Radar {
                        center_km: need(r.center_km, "center_km")?,
                        antenna_agl_m: need(r.antenna_agl_m, "antenna_agl_m")?,
                        range_km: need(r.range_km, "range_km")?,
                        min_elevation_deg: r.min_elevation_deg,
                        floor_m: r.floor_m,
                        ceiling_m: r.ceiling_m,
                        name: r.name,
                    })
                }
                ThreatKind::MovingCircle => {
                    only("moving_circle", &keys, &["center_km", "radius_km", "velocity_mps", "manoeuvre"])?;
                    Ok(ThreatFile::MovingCircle {
                        center_km: need(r.center_km, "center_km")?,
                        radius_km: need(r.radius_km, "radius_km")?,
                        velocity_mps: need(r.velocity_mps, "velocity_mps")?,
                        manoeuvre: r.manoeuvre,
                        name: r.name,
                    })
                }
            }
        }
    }

    #[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum MotionModelName {
        ConstantVelocity,
        RandomManoeuvre,
    }

    /// Every key of every motion model.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct MotionRaw {
        model: MotionModelName,
        #[serde(default)]
        speed_max_kmh: Option<f64>,
        #[serde(default)]
        accel_max_mps2: Option<f64>,
        #[serde(default)]
        turn_rate_max_radps: Option<f64>,
        #[serde(default)]
        command_hold_s: Option<f64>,
    }

    impl TryFrom<MotionRaw> for MotionFile {
        type Error = String;
        fn try_from(r: MotionRaw) -> Result<Self, String> {
            match r.model {
                MotionModelName::ConstantVelocity => {
                    let keys: Vec<&'static str> = [
                        (r.speed_max_kmh.is_some(), "speed_max_kmh"),
                        (r.accel_max_mps2.is_some(), "accel_max_mps2"),
                        (r.turn_rate_max_radps.is_some(), "turn_rate_max_radps"),
                        (r.command_hold_s.is_some(), "command_hold_s"),
                    ]
                    .into_iter()
                    .filter_map(|(present, k)| present.then_some(k))
                    .collect();
                    match keys.first() {
                        None => Ok(MotionFile::ConstantVelocity),
                        Some(k) => Err(format!("unknown field `{k}` for model `constant_velocity`, which has none")),
                    }
                }
                MotionModelName::RandomManoeuvre => Ok(MotionFile::RandomManoeuvre {
                    speed_max_kmh: r.speed_max_kmh.unwrap_or_else(super::default_threat_speed_kmh),
                    accel_max_mps2: r.accel_max_mps2.unwrap_or_else(super::default_threat_accel),
                    turn_rate_max_radps: r.turn_rate_max_radps.unwrap_or_else(super::default_threat_turn),
                    command_hold_s: r.command_hold_s.unwrap_or_else(super::default_hold_s),
                }),
            }
        }
    }
}
