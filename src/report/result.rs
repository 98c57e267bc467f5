//! The result file: what a planning run produced, in the documented JSON format.
//!
//! Every method writes the same fields. Units are in the names (`_km`, `_s`, `_kmh`,
//! `_deg`); the names the format started with (`max_depth`, `cost`) are kept and are in km.
//! The format is documented in `docs/formats.md`; `uavplan verify` checks a result against
//! its scenario from `samples` alone.

use crate::geometry::{TimedBezier, Vec2};
use crate::planner::Method;
use crate::scenario::Scenario;
use crate::sim::metrics::{self, Metrics};
use crate::sim::{Plan, Trigger};
use crate::threat::MotionKind;
use crate::units::{m_to_km, mps_to_kmh, rad_to_deg};
use serde::{Deserialize, Serialize};

/// Version of the result format.
pub const FORMAT_VERSION: u32 = 1;

/// Most samples a result holds: a million, 11.6 days at the default 1 s, and about 200 MB
/// of JSON. `uavplan plan` refuses a `--sample-s` that could give more before it plans, and
/// a result file with more is refused when read ([`read`]), so that reading one is bounded.
pub const MAX_SAMPLES: usize = 1_000_000;

/// Longest interval between samples, s: the most `verify` checks through
/// ([`crate::verify::MAX_SAMPLE_GAP_S`]). Between samples it knows only the chord, which may
/// lie `a·Δt²/8` from the curve: 23 m at 5 s for the paper's vehicle, where at 60 s it would
/// be 3.4 km and a result could hide a crossing in it.
pub const MAX_SAMPLE_S: f64 = 5.0;

/// Why a sample interval cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SampleIntervalError {
    /// Not a positive finite number, or more than [`MAX_SAMPLE_S`].
    #[error("the sample interval must be in (0, {MAX_SAMPLE_S}] s (the most `verify` checks through), got {sample_s}")]
    OutOfRange {
        /// The interval asked for, s.
        sample_s: f64,
    },
    /// A flight of `flight_s` seconds would give more than [`MAX_SAMPLES`] samples.
    #[error(
        "a flight of up to {flight_s:.0} s sampled every {sample_s} s gives up to {samples:.0} samples, more than the {MAX_SAMPLES} a result may hold; use a sample interval of at least {least_s:.3} s (at most {MAX_SAMPLE_S} s)"
    )]
    TooManySamples {
        /// The interval asked for, s.
        sample_s: f64,
        /// The longest flight, s.
        flight_s: f64,
        /// Samples it would give.
        samples: f64,
        /// The shortest interval that fits, s.
        least_s: f64,
    },
}

/// Checks that samples every `sample_s` of a flight of up to `flight_s` fit a result: the
/// interval in (0, [`MAX_SAMPLE_S`]] and at most [`MAX_SAMPLES`] samples.
///
/// # Errors
/// [`SampleIntervalError`].
pub fn check_sample_interval(sample_s: f64, flight_s: f64) -> Result<(), SampleIntervalError> {
    if !(sample_s.is_finite() && sample_s > 0.0 && sample_s <= MAX_SAMPLE_S) {
        return Err(SampleIntervalError::OutOfRange { sample_s });
    }
    // the samples at every step from the start, and the end
    let samples = (flight_s.max(0.0) / sample_s).floor() + 2.0;
    if samples > MAX_SAMPLES as f64 {
        let least_s = flight_s / (MAX_SAMPLES as f64 - 2.0);
        return Err(SampleIntervalError::TooManySamples { sample_s, flight_s, samples, least_s });
    }
    Ok(())
}

/// Largest result file read, bytes (512 MiB): room for [`MAX_SAMPLES`] samples with every
/// other field, and a bound on what reading a wrong path (`/dev/zero`) can cost.
pub const MAX_RESULT_BYTES: u64 = 512 << 20;

/// Why a result file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ResultFileError {
    /// The file could not be opened or read.
    #[error("cannot read {path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// Underlying error.
        error: std::io::Error,
    },
    /// The file holds more than [`MAX_RESULT_BYTES`] (reading stopped there).
    #[error("{path} holds more than the limit of {} MiB for a result file (reading stopped there)", MAX_RESULT_BYTES >> 20)]
    TooLarge {
        /// The file.
        path: String,
    },
    /// The text is not a result in the documented format (including an unknown
    /// `format_version` and more than [`MAX_SAMPLES`] samples).
    #[error("{path} is not a result file in the documented format: {error}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong, with line and column.
        error: serde_json::Error,
    },
}

/// Reads a result file, reading at most one byte past [`MAX_RESULT_BYTES`] and decoding as
/// it reads, so that memory stays bounded by the samples kept ([`MAX_SAMPLES`]) rather than
/// by the file's size.
///
/// # Errors
/// [`ResultFileError`]: the file cannot be read, is too large, or is not in the format (an
/// unknown `format_version` included).
pub fn read(path: &std::path::Path) -> Result<PlanResult, ResultFileError> {
    use std::io::Read;
    let name = || path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| ResultFileError::Io { path: name(), error })?;
    if file.metadata().is_ok_and(|m| m.len() > MAX_RESULT_BYTES) {
        return Err(ResultFileError::TooLarge { path: name() });
    }
    let mut reader = Counted { inner: file.take(MAX_RESULT_BYTES + 1), bytes: 0 };
    let parsed: Result<PlanResult, serde_json::Error> =
        serde_json::from_reader(std::io::BufReader::with_capacity(1 << 16, &mut reader));
    if reader.bytes > MAX_RESULT_BYTES {
        return Err(ResultFileError::TooLarge { path: name() });
    }
    parsed.map_err(|error| match error.io_error_kind() {
        Some(_) => ResultFileError::Io { path: name(), error: error.into() },
        None => ResultFileError::Format { path: name(), error },
    })
}

/// A reader that counts what it gives.
struct Counted<R> {
    inner: R,
    bytes: u64,
}

impl<R: std::io::Read> std::io::Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }
}

/// `format_version` as read: only [`FORMAT_VERSION`], so that a file of another version is
/// refused by name rather than misread.
fn known_version<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    let v = u32::deserialize(d)?;
    if v != FORMAT_VERSION {
        return Err(serde::de::Error::custom(format!(
            "format_version {v} is not a result format this tool reads (it reads version {FORMAT_VERSION})"
        )));
    }
    Ok(v)
}

/// `samples` as read: at most [`MAX_SAMPLES`], refused as soon as there are more.
fn bounded_samples<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<SampleOut>, D::Error> {
    struct Bounded;
    impl<'de> serde::de::Visitor<'de> for Bounded {
        type Value = Vec<SampleOut>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "a list of at most {MAX_SAMPLES} samples")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 16));
            while let Some(s) = seq.next_element()? {
                if out.len() == MAX_SAMPLES {
                    return Err(serde::de::Error::custom(format!(
                        "more than {MAX_SAMPLES} samples, the most a result may hold"
                    )));
                }
                out.push(s);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Bounded)
}

/// A position in the local frame, km.
pub type PointKm = [f64; 2];

fn km(p: Vec2) -> PointKm {
    [m_to_km(p.x), m_to_km(p.y)]
}

/// Mission metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsOut {
    /// Flown length to the arrival circle, km.
    pub length_km: f64,
    /// Length flown inside static threats, summed over threats, km.
    pub exposure_km: f64,
    /// Deepest penetration into a static threat, km.
    pub max_depth: f64,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Mission cost `C = L + λ·E`, km.
    pub cost: f64,
    /// λ used for `cost`.
    pub exposure_weight: f64,
    /// Number of moving threats entered.
    pub collisions: usize,
    /// Smallest distance to a moving threat's edge, km (negative inside); absent without
    /// moving threats.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_separation_km: Option<f64>,
    /// Slowest speed, km/h.
    pub speed_min_kmh: f64,
    /// Fastest speed, km/h.
    pub speed_max_kmh: f64,
    /// Strongest deceleration, m/s².
    pub accel_tangential_min_mps2: f64,
    /// Strongest tangential acceleration, m/s².
    pub accel_tangential_max_mps2: f64,
    /// Largest acceleration magnitude, m/s².
    pub accel_magnitude_max_mps2: f64,
    /// Largest lateral acceleration, m/s².
    pub accel_lateral_max_mps2: f64,
    /// Largest turn rate as a fraction of the bank-angle limit at the speed flown.
    pub turn_rate_ratio_max: f64,
    /// Largest velocity jump at a segment join, m/s (0 for C1).
    pub join_velocity_error_mps: f64,
    /// Least height above the terrain over the path, m (with terrain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    /// Fastest climb, m/s (where altitude is planned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub climb_max_mps: Option<f64>,
    /// Fastest descent, m/s, negative (where altitude is planned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub descent_max_mps: Option<f64>,
    /// Lowest altitude flown, m above mean sea level (where altitude is planned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_min_m: Option<f64>,
    /// Highest altitude flown, m above mean sea level (where altitude is planned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_max_m: Option<f64>,
    /// Loops flown: full turns of the heading within five minutes
    /// ([`metrics::loop_times`]); 0 in files written before the count.
    #[serde(default)]
    pub loops: usize,
    /// What avoiding the moving threats cost against the same method's flight of the scene
    /// without them (zero without moving threats); absent where it was not computed (a
    /// result built by [`PlanResult::new`] alone, or written before the field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub avoidance: Option<AvoidanceOut>,
}

/// What avoiding the moving threats cost ([`metrics::AvoidanceCost`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AvoidanceOut {
    /// Flown length less the reference flight's, km.
    pub extra_length_km: f64,
    /// Flight time less the reference flight's, s.
    pub extra_time_s: f64,
    /// Length of the reference flight (the same scene without its moving threats), km.
    pub reference_length_km: f64,
    /// Flight time of the reference flight, s.
    pub reference_flight_time_s: f64,
}

impl From<&metrics::AvoidanceCost> for AvoidanceOut {
    fn from(a: &metrics::AvoidanceCost) -> Self {
        Self {
            extra_length_km: m_to_km(a.extra_length_m),
            extra_time_s: a.extra_time_s,
            reference_length_km: m_to_km(a.reference_length_m),
            reference_flight_time_s: a.reference_flight_time_s,
        }
    }
}

/// One flown segment: a quadratic Bézier flown from `t0_s` to `t1_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentOut {
    /// Start point, km.
    pub p0_km: PointKm,
    /// Control point, km.
    pub p1_km: PointKm,
    /// End point, km.
    pub p2_km: PointKm,
    /// Start time, s.
    pub t0_s: f64,
    /// End time, s.
    pub t1_s: f64,
    /// Altitudes of the three control points, m above mean sea level: the segment is the
    /// quadratic Bézier through `(p0, z0)`, `(p1, z1)`, `(p2, z2)` (absent in files of
    /// tools that plan in the plane: level).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_m: Option<[f64; 3]>,
}

impl SegmentOut {
    fn from_timed(s: &TimedBezier) -> Self {
        Self {
            p0_km: km(s.curve.p0),
            p1_km: km(s.curve.p1),
            p2_km: km(s.curve.p2),
            t0_s: s.t0_s,
            t1_s: s.t1_s(),
            z_m: Some(s.z_m),
        }
    }
}

/// One sample of the flown path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleOut {
    /// Time, s.
    pub t_s: f64,
    /// East, km.
    pub x_km: f64,
    /// North, km.
    pub y_km: f64,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Heading, degrees from east, counter-clockwise, in (−180, 180].
    pub heading_deg: f64,
    /// Latitude of the sample, degrees (WGS84, from the plane's origin; see `origin`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lat_deg: Option<f64>,
    /// Longitude of the sample, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lon_deg: Option<f64>,
    /// Altitude, m above mean sea level.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<f64>,
    /// Vertical speed, m/s (positive up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub climb_mps: Option<f64>,
    /// Height of the terrain under the sample, m above mean sea level (with terrain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_m: Option<f64>,
}

/// The geographic origin of the result's plane: where its (0, 0) km lies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginOut {
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Where it came from: `scenario` (its `origin`), `start` (its geographic start),
    /// `option` (`--origin`) or `default` (0° N 0° E: the scenario is not anchored anywhere).
    pub source: String,
}

/// One stretch inside a static threat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossingOut {
    /// Threat id: index in the scenario's `threats`.
    pub threat: usize,
    /// Entry time, s.
    pub enter_t_s: f64,
    /// Exit time, s.
    pub exit_t_s: f64,
    /// Length inside, km.
    pub exposure_km: f64,
    /// Deepest penetration, km.
    pub max_depth: f64,
}

/// What a radar saw of the path, by length flown within its range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarSightOut {
    /// Threat id: index in the scenario's `threats`.
    pub threat: usize,
    /// Length seen, km (the radar's exposure).
    pub seen_km: f64,
    /// Length hidden by the terrain, km.
    pub masked_km: f64,
    /// Length below the radar's horizon, km.
    pub below_horizon_km: f64,
    /// Length below its lowest elevation or outside its altitude band, km.
    pub outside_km: f64,
}

/// A position of a moving threat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSampleOut {
    /// Time, s.
    pub t_s: f64,
    /// East, km.
    pub x_km: f64,
    /// North, km.
    pub y_km: f64,
}

/// Track of one moving threat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackOut {
    /// Threat id: index in the scenario's `threats`.
    pub id: usize,
    /// Radius, km.
    pub radius_km: f64,
    /// Centre over time.
    pub samples: Vec<TrackSampleOut>,
}

/// One planned horizon (for plots and the animated view).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HorizonOut {
    /// When it was planned, s.
    pub t_s: f64,
    /// Why: `start`, `segment_end`, `new_threat`, `clearance` or `risk`.
    pub trigger: Trigger,
    /// Whether the plan met every constraint of its program.
    pub feasible: bool,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Wall time of the solve, ms.
    pub solve_time_ms: f64,
    /// The planned segments.
    pub segments: Vec<SegmentOut>,
}

/// A whole result file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanResult {
    /// Format version ([`FORMAT_VERSION`]; another is refused when read).
    #[serde(deserialize_with = "known_version")]
    pub format_version: u32,
    /// Scenario name.
    pub scenario: String,
    /// Method: `through-out`, `cross-gaps`, `detour` or `greedy-vo`.
    pub method: Method,
    /// Whether the UAV entered the arrival circle.
    pub reached_goal: bool,
    /// Why not, when not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Why the path enters the threats it enters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explanation: Option<String>,
    /// Seed of the random threat manoeuvres.
    pub seed: u64,
    /// Motion model of the moving threats in this run: `constant_velocity` or
    /// `random_manoeuvre`.
    pub threat_motion: MotionKind,
    /// Mission metrics.
    pub metrics: MetricsOut,
    /// Wall time of the whole run, ms.
    pub planning_time_ms: f64,
    /// The flown segments in order (a C1 chain).
    pub segments: Vec<SegmentOut>,
    /// The flown path sampled every `sample_s`, start and arrival included (at most
    /// [`MAX_SAMPLES`]; more are refused when read).
    #[serde(deserialize_with = "bounded_samples")]
    pub samples: Vec<SampleOut>,
    /// Sampling interval of `samples`, s.
    pub sample_s: f64,
    /// Stretches inside static threats.
    pub crossings: Vec<CrossingOut>,
    /// Moving threat tracks.
    #[serde(default)]
    pub threat_tracks: Vec<TrackOut>,
    /// Every planned horizon.
    #[serde(default)]
    pub horizons: Vec<HorizonOut>,
    /// The global route that guided the horizons, km.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub route_km: Vec<PointKm>,
    /// What each radar saw of the path.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub radar_sight: Vec<RadarSightOut>,
    /// Remarks (e.g. a start inside a threat).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Through-out with altitude planned: the plan of the same scenario with every threat as
    /// a whole column, measured in this scenario; the flown plan is never the costlier.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub full_column: Option<crate::sim::FullColumn>,
    /// Geographic origin of the plane; `samples` carry `lat_deg` and `lon_deg` from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<OriginOut>,
}

/// Options of the result that are not part of the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResultOptions {
    /// Interval of `samples`, s.
    pub sample_s: f64,
    /// Seed used.
    pub seed: u64,
}

impl Default for ResultOptions {
    fn default() -> Self {
        Self { sample_s: 1.0, seed: 0 }
    }
}

impl MetricsOut {
    fn from_metrics(m: &Metrics, exposure_weight: f64) -> Self {
        let k = &m.kinematics;
        Self {
            length_km: m_to_km(m.length_m),
            exposure_km: m_to_km(m.exposure_m),
            max_depth: m_to_km(m.max_depth_m),
            flight_time_s: m.flight_time_s,
            cost: m_to_km(m.cost_m),
            exposure_weight,
            collisions: m.collisions,
            min_separation_km: m.min_separation_m.map(m_to_km),
            speed_min_kmh: mps_to_kmh(k.speed_min_mps),
            speed_max_kmh: mps_to_kmh(k.speed_max_mps),
            accel_tangential_min_mps2: k.accel_tangential_min_mps2,
            accel_tangential_max_mps2: k.accel_tangential_max_mps2,
            accel_magnitude_max_mps2: k.accel_magnitude_max_mps2,
            accel_lateral_max_mps2: k.accel_lateral_max_mps2,
            turn_rate_ratio_max: k.turn_rate_ratio_max,
            join_velocity_error_mps: k.join_velocity_error_mps,
            min_clearance_m: m.vertical.and_then(|v| v.min_clearance_m),
            climb_max_mps: m.vertical.map(|v| v.climb_max_mps),
            descent_max_mps: m.vertical.map(|v| v.descent_max_mps),
            altitude_min_m: m.vertical.map(|v| v.altitude_min_m),
            altitude_max_m: m.vertical.map(|v| v.altitude_max_m),
            loops: m.loops.len(),
            avoidance: m.avoidance.as_ref().map(AvoidanceOut::from),
        }
    }
}

impl PlanResult {
    /// The result of `plan` for `scenario`, with `explanation` of its crossings.
    #[must_use]
    pub fn new(
        scenario: &Scenario,
        plan: &Plan,
        explanation: Option<String>,
        threat_motion: MotionKind,
        options: &ResultOptions,
    ) -> Self {
        let m = metrics::evaluate(scenario, &plan.record);
        let traj = &plan.record.trajectory;
        let frame = scenario.frame();
        let sample = |t_s: f64, position_m: Vec2, velocity_mps: Vec2, altitude_m: f64, climb_mps: f64| {
            let geo = frame.to_geo(position_m);
            // airspeed: along the path in three dimensions
            let speed = velocity_mps.length().hypot(climb_mps);
            SampleOut {
                t_s,
                x_km: m_to_km(position_m.x),
                y_km: m_to_km(position_m.y),
                speed_kmh: mps_to_kmh(speed),
                heading_deg: rad_to_deg(velocity_mps.y.atan2(velocity_mps.x)),
                lat_deg: Some(geo.lat_deg),
                lon_deg: Some(geo.lon_deg),
                altitude_m: Some(altitude_m),
                climb_mps: Some(climb_mps),
                ground_m: scenario.terrain.as_ref().and_then(|t| t.height_m(position_m)),
            }
        };
        let mut samples: Vec<SampleOut> = traj
            .sample(options.sample_s)
            .into_iter()
            .map(|p| sample(p.t_s, p.position_m, p.velocity_mps, p.altitude_m, p.climb_mps))
            .collect();
        if samples.is_empty() {
            // Nothing was flown (the start is in the arrival circle, or the budget ran out
            // before the first horizon): the path is the start state alone, so that the
            // result still says where the UAV is and `verify` can check it.
            let s = scenario.start;
            samples.push(sample(0.0, s.position_m, s.velocity_mps, s.altitude_m, s.climb_mps));
        }
        Self {
            format_version: FORMAT_VERSION,
            scenario: scenario.name.clone(),
            method: plan.method,
            reached_goal: plan.reached_goal(),
            reason: plan.reason().map(str::to_string),
            explanation,
            seed: options.seed,
            threat_motion,
            metrics: MetricsOut::from_metrics(&m, scenario.planner.exposure_weight),
            planning_time_ms: plan.record.planning_time.as_secs_f64() * 1e3,
            segments: traj.segments().iter().map(SegmentOut::from_timed).collect(),
            samples,
            sample_s: options.sample_s,
            crossings: m
                .crossings
                .iter()
                .map(|c| CrossingOut {
                    threat: c.threat,
                    enter_t_s: c.enter_t_s,
                    exit_t_s: c.exit_t_s,
                    exposure_km: m_to_km(c.exposure_m),
                    max_depth: m_to_km(c.max_depth_m),
                })
                .collect(),
            threat_tracks: plan
                .record
                .tracks
                .iter()
                .map(|t| TrackOut {
                    id: t.id,
                    radius_km: m_to_km(t.radius_m),
                    samples: t
                        .samples
                        .iter()
                        .map(|(ts, p)| TrackSampleOut { t_s: *ts, x_km: m_to_km(p.x), y_km: m_to_km(p.y) })
                        .collect(),
                })
                .collect(),
            horizons: plan
                .record
                .horizons
                .iter()
                .map(|h| HorizonOut {
                    t_s: h.t_s,
                    trigger: h.trigger,
                    feasible: h.plan.feasible,
                    evaluations: h.plan.evaluations,
                    solve_time_ms: h.solve_time_s * 1e3,
                    segments: h.plan.segments.iter().map(SegmentOut::from_timed).collect(),
                })
                .collect(),
            route_km: plan.route.as_ref().map(|r| r.points.iter().map(|p| km(*p)).collect()).unwrap_or_default(),
            radar_sight: m
                .radars
                .iter()
                .map(|r| RadarSightOut {
                    threat: r.threat,
                    seen_km: m_to_km(r.seen_m),
                    masked_km: m_to_km(r.masked_m),
                    below_horizon_km: m_to_km(r.below_horizon_m),
                    outside_km: m_to_km(r.outside_m),
                })
                .collect(),
            notes: plan.notes.clone(),
            full_column: plan.full_column,
            origin: Some(OriginOut {
                lat_deg: frame.origin().lat_deg,
                lon_deg: frame.origin().lon_deg,
                source: frame.source().name().to_string(),
            }),
        }
    }

    /// The flown segments back in SI form.
    #[must_use]
    pub fn timed_segments(&self) -> Vec<TimedBezier> {
        self.segments.iter().map(|s| s.to_timed()).collect()
    }
}

impl SegmentOut {
    /// The segment in SI form.
    #[must_use]
    pub fn to_timed(&self) -> TimedBezier {
        let v = |p: PointKm| Vec2::new(p[0] * 1000.0, p[1] * 1000.0);
        let seg = TimedBezier::new(
            crate::geometry::QuadBezier::new(v(self.p0_km), v(self.p1_km), v(self.p2_km)),
            self.t0_s,
            self.t1_s - self.t0_s,
        );
        match self.z_m {
            Some(z) => seg.with_altitude(z),
            None => seg,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A result's JSON with `n` samples (all else empty or zero).
    fn with_samples(n: usize) -> String {
        let metrics = r#"{"length_km":0,"exposure_km":0,"max_depth":0,"flight_time_s":0,"cost":0,"exposure_weight":0,"collisions":0,"speed_min_kmh":0,"speed_max_kmh":0,"accel_tangential_min_mps2":0,"accel_tangential_max_mps2":0,"accel_magnitude_max_mps2":0,"accel_lateral_max_mps2":0,"turn_rate_ratio_max":0,"join_velocity_error_mps":0}"#;
        let sample = r#"{"t_s":0,"x_km":0,"y_km":0,"speed_kmh":0,"heading_deg":0}"#;
        let mut samples = String::with_capacity(n * (sample.len() + 1));
        for k in 0..n {
            if k > 0 {
                samples.push(',');
            }
            samples.push_str(sample);
        }
        format!(
            r#"{{"format_version":1,"scenario":"s","method":"through-out","reached_goal":false,"seed":0,"threat_motion":"constant_velocity","metrics":{metrics},"planning_time_ms":0,"segments":[],"samples":[{samples}],"sample_s":1,"crossings":[]}}"#
        )
    }

    /// Issue 18, item 13: a result of millions of samples is refused as it is read, so that
    /// reading one stays bounded.
    #[test]
    fn more_samples_than_the_limit_are_refused_when_read() {
        let ok: PlanResult = serde_json::from_str(&with_samples(3)).expect("three samples read");
        assert_eq!(ok.samples.len(), 3);
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("many.json");
        std::fs::write(&path, with_samples(MAX_SAMPLES + 1)).expect("write");
        let err = read(&path).expect_err("refused");
        assert!(err.to_string().contains("more than 1000000 samples"), "{err}");
        std::fs::write(&path, with_samples(MAX_SAMPLES)).expect("write");
        assert_eq!(read(&path).expect("at the limit").samples.len(), MAX_SAMPLES);
    }
}
