//! An independent check of a result against its scenario, from the result's `samples`.
//!
//! This module does not use the planner's geometry or metrics: it reads the scenario *file*
//! (km, km/h, degrees as written), has its own point-in-shape and distance formulas, and
//! recomputes everything from the sampled path: arrival, length, exposure per threat, depth,
//! speed, tangential and lateral acceleration, turn rate, jumps between samples, the fence,
//! and the separation from moving threats, whose tracks it regenerates from the scenario
//! and the seed with the world model ([`crate::threat::ThreatTracks`]). It therefore checks
//! results from any tool that writes the documented format.
//!
//! Limits are checked with a small slack for finite differencing of 1 s samples
//! ([`SPEED_SLACK_KMH`], [`ACCEL_SLACK_MPS2`], [`TURN_SLACK_RATIO`]).
//!
//! Between two samples the vehicle limits bound what can have happened, and the checker
//! holds each interval to both sides of that bound: the speed between the samples lies
//! between the lowest and the highest profile the speed range and the acceleration limits
//! allow from the two ends, so the path covers between `s_min` and `s_max`; the heading
//! turns by at most `Θ = g·tan φ·∫ dt/v` over the lowest profile, so the chord is at least
//! `s_min·cos(Θ/2)` (while `Θ < π`) and the arc at most `chord / cos(Θ/2)`. A chord longer
//! than `s_max` is a jump; one shorter than the least the speeds allow is a path that did
//! not move as its speeds say (a UAV holding still); the claimed length must lie between
//! the chords' sum and the arcs' bound. Samples farther apart than [`MAX_SAMPLE_GAP_S`] are
//! refused: between them the checker can no longer see what the path did (a result cut to
//! its first and last samples would otherwise hide a crossing in a chord band kilometres
//! wide).
//!
//! A result that cannot be checked at all is an [`Unchecked`] error of [`check`], not a
//! violation: an unknown `format_version`, a scenario that does not validate, or moving
//! threats whose tracks would take more than [`MAX_TRACK_STEPS`] world steps to regenerate.
//! Values no flight can have (a position beyond the coordinate limit, a time beyond
//! [`MAX_MISSION_S`]) are violations found before any work that grows with them.
//!
//! Between two samples the checker only knows the straight chord, which may lie up to
//! `a·Δt²/8` from the flown curve (`a` the largest acceleration the vehicle limits allow,
//! `Δt` the sample interval): about 1 m at 1 s. A path that grazes a threat's boundary closer
//! than that may be inside or outside; the exposure claims are therefore checked against a
//! band, from the length surely inside to the length inside or within that distance of a
//! boundary, rather than against one number.

mod shapes;
pub mod vertical;

use crate::report::result::{FORMAT_VERSION, PlanResult};
use crate::scenario::{MAX_COORDINATE_KM, ScenarioFile, ThreatFile};
pub use crate::sim::MAX_MISSION_S;
use rstar::{AABB, RTree, primitives::GeomWithData, primitives::Rectangle};
use shapes::{Area, area_of};

/// Slack on speed limits, km/h.
pub const SPEED_SLACK_KMH: f64 = 0.5;
/// Largest vertical acceleration a plan is taken to fly, m/s²: half of g, what a climb-out
/// may ask for (the horizons ask for a tenth).
const VERTICAL_ACCEL_BOUND_MPS2: f64 = 0.5 * crate::units::G_MPS2;
/// Slack on acceleration limits, m/s².
pub const ACCEL_SLACK_MPS2: f64 = 0.05;
/// Relative slack on the turn-rate limit.
pub const TURN_SLACK_RATIO: f64 = 0.02;
/// Spacing at which the sampled path is densified for exposure, km.
pub const DENSIFY_KM: f64 = 0.01;
/// Tolerance on a claimed metric: relative part.
pub const CLAIM_RELATIVE: f64 = 0.01;
/// Tolerance on a claimed metric: absolute part, km.
pub const CLAIM_ABSOLUTE_KM: f64 = 0.05;
/// Longest interval between two samples the checker accepts, s. Between samples it knows
/// only the chord, which may lie `a·Δt²/8` from the curve: 23 m at 5 s for the paper's
/// vehicle (a ≈ 7.5 m/s²), still small against threats kilometres across, where at 60 s it
/// would be 3.4 km. `uavplan plan --sample-s` is held to the same bound.
pub const MAX_SAMPLE_GAP_S: f64 = crate::report::result::MAX_SAMPLE_S;
/// Tolerance on the claimed flight time against the samples' time span, s.
pub const FLIGHT_TIME_TOL_S: f64 = 1e-3;
/// Most world steps (one step of one moving threat) the checker spends regenerating the
/// moving threats' tracks, about ten seconds of work: past it the result is not checked
/// ([`Unchecked::TooMuchWork`]) rather than checked for hours.
pub const MAX_TRACK_STEPS: f64 = 1e9;

/// Why a result could not be checked at all (as opposed to a [`Violation`], which says the
/// result is wrong).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Unchecked {
    /// The result's `format_version` is one this checker does not read.
    #[error("format_version {found} is not a result format this checker reads (it reads version {FORMAT_VERSION})")]
    FormatVersion {
        /// The version the result claims.
        found: u32,
    },
    /// The scenario does not validate, so there is nothing to check the result against.
    #[error("the scenario is invalid: {0}")]
    InvalidScenario(String),
    /// Regenerating the moving threats' tracks would take more than [`MAX_TRACK_STEPS`].
    #[error(
        "checking {threats} moving threats over {duration_s:.0} s at a world step of {dt_s} s takes {steps:.1e} world steps, more than the limit of {MAX_TRACK_STEPS:.0e}"
    )]
    TooMuchWork {
        /// Moving threats.
        threats: usize,
        /// Time span of the samples, s.
        duration_s: f64,
        /// World step of the scenario, s.
        dt_s: f64,
        /// World steps needed.
        steps: f64,
    },
}

/// One thing that does not hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Time of the sample concerned, s (`None` for whole-path checks).
    pub t_s: Option<f64>,
    /// Short name of the rule, e.g. `speed_max`.
    pub rule: &'static str,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.t_s {
            Some(t) => write!(f, "t = {t:.1} s: {}: {}", self.rule, self.message),
            None => write!(f, "{}: {}", self.rule, self.message),
        }
    }
}

/// What the checker measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measured {
    /// Whether the last sample lies in the arrival circle.
    pub arrived: bool,
    /// Length of the sampled polyline, km.
    pub length_km: f64,
    /// Exposure per static threat (id, km).
    pub exposure_by_threat_km: Vec<(usize, f64)>,
    /// Total exposure, km.
    pub exposure_km: f64,
    /// Deepest penetration, km.
    pub max_depth_km: f64,
    /// Slowest and fastest sampled speed, km/h.
    pub speed_range_kmh: (f64, f64),
    /// Most negative and most positive tangential acceleration, m/s².
    pub accel_range_mps2: (f64, f64),
    /// Largest turn rate relative to the bank limit.
    pub turn_ratio_max: f64,
    /// Smallest distance to a moving threat's edge, km.
    pub min_separation_km: Option<f64>,
    /// Cost `L + λE` with the measured length and exposure, km.
    pub cost_km: f64,
    /// What was measured in three dimensions (by [`check_plan`], which has the terrain).
    pub vertical: Option<vertical::VerticalMeasured>,
}

/// The outcome of a check.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Everything that does not hold.
    pub violations: Vec<Violation>,
    /// What was measured.
    pub measured: Measured,
}

impl Report {
    /// Whether everything holds.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.violations.is_empty()
    }
}

/// Whether `claimed` lies outside the band `[low, high]` by more than the claim tolerance.
fn claim_outside(claimed: f64, low: f64, high: f64) -> bool {
    (claimed < low && claim_differs(claimed, low)) || (claimed > high && claim_differs(claimed, high))
}

fn claim_differs(claimed: f64, measured: f64) -> bool {
    (claimed - measured).abs() > CLAIM_RELATIVE * measured.abs().max(claimed.abs()) + CLAIM_ABSOLUTE_KM
}

/// Largest distance between a sample's `lat_deg`/`lon_deg` and the geographic position of its
/// `x_km`/`y_km` in the scenario's plane, m.
pub const GEO_SLACK_M: f64 = 1.0;

/// Checks the geographic fields of `result` against the scenario's plane `frame`: the origin
/// it names, and every sample's `lat_deg`/`lon_deg` against its planar position. Results
/// without these fields (older files, other tools) pass.
#[must_use]
pub fn verify_geo(frame: &crate::geo::LocalFrame, result: &PlanResult) -> Vec<Violation> {
    let mut v = Vec::new();
    if let Some(o) = &result.origin {
        let origin = crate::geo::GeoPoint::new(o.lat_deg, o.lon_deg);
        let off_m = frame.geodesic_distance_m(origin, frame.origin());
        if off_m > GEO_SLACK_M {
            v.push(Violation {
                t_s: None,
                rule: "origin",
                message: format!("the result's origin {origin} is {off_m:.0} m from the scenario's {}", frame.origin()),
            });
            return v;
        }
    }
    let mut worst: Option<(f64, f64)> = None;
    for s in &result.samples {
        if let (Some(lat), Some(lon)) = (s.lat_deg, s.lon_deg) {
            let at = frame.km_to_geo([s.x_km, s.y_km]);
            let d = frame.geodesic_distance_m(at, crate::geo::GeoPoint::new(lat, lon));
            if !d.is_finite() || d > GEO_SLACK_M && worst.is_none_or(|(_, w)| d > w) {
                worst = Some((s.t_s, d));
            }
        }
    }
    if let Some((t, d)) = worst {
        v.push(Violation {
            t_s: Some(t),
            rule: "lat_lon",
            message: format!("lat_deg/lon_deg lie {d:.1} m from the sample's x_km/y_km in the scenario's plane"),
        });
    }
    v
}

/// Checks `result` against `scenario`; a result that cannot be checked at all
/// ([`Unchecked`]) gives a report with one violation, rule `unchecked`, saying why.
#[must_use]
pub fn verify(scenario: &ScenarioFile, result: &PlanResult) -> Report {
    check(scenario, result).unwrap_or_else(|e| Report {
        violations: vec![Violation { t_s: None, rule: "unchecked", message: e.to_string() }],
        measured: Measured::default(),
    })
}

/// Checks `result` against the validated `scenario` it was planned for, in the scenario's
/// plane: [`check`] on its file and [`verify_geo`] on its frame, the checks `uavplan verify`
/// runs, so that a run can check its own result before it reports success.
///
/// # Errors
/// As [`check`].
pub fn check_plan(scenario: &crate::scenario::Scenario, result: &PlanResult) -> Result<Report, Unchecked> {
    let mut rep = check(scenario.file(), result)?;
    rep.violations.extend(verify_geo(scenario.frame(), result));
    // in three dimensions: the clearance over the DEM, the vertical limits, the radars
    let (violations, measured) = vertical::verify_vertical(scenario, result);
    rep.violations.extend(violations);
    rep.measured.exposure_km += measured.radar_exposure_km.iter().map(|r| r.1).fold(0.0, |a, b| a + b);
    rep.measured.vertical = Some(measured);
    Ok(rep)
}

/// The speed profile between two samples that the speed range and the acceleration limits
/// allow, km/h at `tau` of `dt` seconds: `lowest` or highest.
#[derive(Debug, Clone, Copy)]
struct Profile {
    v0_kmh: f64,
    v1_kmh: f64,
    floor_kmh: f64,
    ceiling_kmh: f64,
    accel_min_kmhps: f64,
    accel_max_kmhps: f64,
}

impl Profile {
    fn lowest(&self, tau: f64, dt: f64) -> f64 {
        self.floor_kmh
            .max(self.v0_kmh + self.accel_min_kmhps * tau)
            .max(self.v1_kmh - self.accel_max_kmhps * (dt - tau))
    }

    fn highest(&self, tau: f64, dt: f64) -> f64 {
        self.ceiling_kmh
            .min(self.v0_kmh + self.accel_max_kmhps * tau)
            .min(self.v1_kmh - self.accel_min_kmhps * (dt - tau))
    }

    /// `(s_min km, s_max km, ∫ dt / v_lowest in s²/km)` over an interval of `dt` s.
    fn integrals(&self, dt: f64) -> (f64, f64, f64) {
        // The lowest profile is a maximum of linear pieces, so convex, and the midpoint rule
        // gives at most its integral; the highest is concave, and the rule gives at least
        // its integral: either way on the side of the path. (1/v is left to the turn slack.)
        const STEPS: usize = 16;
        let h = dt / STEPS as f64;
        let (mut lo, mut hi, mut inv) = (0.0, 0.0, 0.0);
        for j in 0..STEPS {
            let tau = h * (j as f64 + 0.5);
            let (l, u) = (self.lowest(tau, dt), self.highest(tau, dt).max(0.0));
            lo += l * h;
            hi += u * h;
            inv += if l > 0.0 { h * 3600.0 / l } else { f64::INFINITY };
        }
        (lo / 3600.0, hi / 3600.0, inv)
    }
}

/// The first value no flight can have, if any: no samples, a non-finite number, a sample
/// beyond the coordinate or mission-time limits, a non-finite segment. Refused before any work
/// that grows with such values (densifying a chord to a sample at 1e7 km, or stepping moving
/// threats to 1e9 s); the check stops at it.
fn unphysical(result: &PlanResult) -> Option<Violation> {
    let refuse = |t: Option<f64>, rule: &'static str, message: String| Some(Violation { t_s: t, rule, message });
    let samples = &result.samples;
    if samples.is_empty() {
        return refuse(None, "samples", "the result has no samples".into());
    }
    for (k, s) in samples.iter().enumerate() {
        if ![s.t_s, s.x_km, s.y_km, s.speed_kmh, s.heading_deg].iter().all(|x| x.is_finite()) {
            return refuse(Some(s.t_s), "finite", format!("sample {k} holds a non-finite number"));
        }
    }
    for (k, s) in samples.iter().enumerate() {
        if s.x_km.abs() > MAX_COORDINATE_KM || s.y_km.abs() > MAX_COORDINATE_KM {
            return refuse(
                Some(s.t_s),
                "range",
                format!(
                    "sample {k} at ({:.3e}, {:.3e}) km lies beyond the coordinate limit of ±{MAX_COORDINATE_KM} km",
                    s.x_km, s.y_km
                ),
            );
        }
        if !(-1e-6..=MAX_MISSION_S).contains(&s.t_s) {
            return refuse(
                Some(s.t_s),
                "range",
                format!("sample {k} at t = {:.3e} s lies outside [0, {MAX_MISSION_S}] s, the longest mission", s.t_s),
            );
        }
    }
    for (k, g) in result.segments.iter().enumerate() {
        let all = [g.p0_km[0], g.p0_km[1], g.p1_km[0], g.p1_km[1], g.p2_km[0], g.p2_km[1], g.t0_s, g.t1_s];
        if !all.iter().all(|x| x.is_finite()) {
            return refuse(Some(g.t0_s), "finite", format!("segment {k} holds a non-finite number"));
        }
    }
    None
}

/// The start rules (time, position, speed of the first sample) and the arrival rules (the
/// claim matches the last sample; nothing flown after entering the arrival circle), pushed
/// onto `v`; whether the last sample is in the arrival circle. `result` has samples.
fn start_and_arrival(scenario: &ScenarioFile, result: &PlanResult, v: &mut Vec<Violation>) -> bool {
    let mut fail = |t: Option<f64>, rule: &'static str, message: String| v.push(Violation { t_s: t, rule, message });
    let samples = &result.samples;
    let start = &scenario.start;
    let s0 = &samples[0];
    if s0.t_s.abs() > 1e-6 {
        fail(Some(s0.t_s), "start_time", "the first sample is not at t = 0".into());
    }
    let d0 = shapes::len(s0.x_km - start.position_km[0], s0.y_km - start.position_km[1]);
    if d0 > 0.001 {
        fail(Some(s0.t_s), "start_position", format!("the first sample is {d0:.3} km from the start position"));
    }
    if (s0.speed_kmh - start.speed_kmh).abs() > SPEED_SLACK_KMH {
        fail(Some(0.0), "start_speed", format!("starts at {:.2} km/h, not {:.2}", s0.speed_kmh, start.speed_kmh));
    }
    let g = &scenario.goal;
    let in_goal = |x: f64, y: f64| shapes::len(x - g.center_km[0], y - g.center_km[1]) <= g.radius_km + 1e-6;
    let last = &samples[samples.len() - 1];
    let arrived = in_goal(last.x_km, last.y_km);
    if result.reached_goal && !arrived {
        fail(
            Some(last.t_s),
            "arrival",
            "claims to reach the goal but the last sample is outside the arrival circle".into(),
        );
    }
    if !result.reached_goal && arrived {
        fail(
            Some(last.t_s),
            "arrival",
            "the last sample is inside the arrival circle but the result claims no arrival".into(),
        );
    }
    // an earlier sample counts as arrived only when clearly inside: one that grazes the rim
    // within the tolerance just before the arrival sample is the approach, not an overshoot
    let clearly_in_goal = |x: f64, y: f64| shapes::len(x - g.center_km[0], y - g.center_km[1]) <= g.radius_km - 1e-6;
    if let Some(early) = samples[..samples.len() - 1].iter().find(|s| clearly_in_goal(s.x_km, s.y_km)) {
        fail(Some(early.t_s), "arrival", "the path continues after entering the arrival circle".into());
    }
    arrived
}

/// The first sample outside the scenario's fence, with the message, if any.
fn outside_fence(scenario: &ScenarioFile, result: &PlanResult) -> Option<(f64, String)> {
    let area = shapes::fence_area(scenario.fence.as_ref()?)?;
    result
        .samples
        .iter()
        .find(|s| !area.contains(s.x_km, s.y_km))
        .map(|s| (s.t_s, format!("({:.3}, {:.3}) km is outside the fence", s.x_km, s.y_km)))
}

/// Checks `result` against `scenario`.
///
/// # Errors
/// [`Unchecked`] when the result cannot be checked at all: an unknown format version, an
/// invalid scenario, or moving-threat tracks beyond [`MAX_TRACK_STEPS`].
pub fn check(scenario: &ScenarioFile, result: &PlanResult) -> Result<Report, Unchecked> {
    if result.format_version != FORMAT_VERSION {
        return Err(Unchecked::FormatVersion { found: result.format_version });
    }
    let mut v: Vec<Violation> = Vec::new();
    let mut m = Measured::default();
    if let Some(refused) = unphysical(result) {
        v.push(refused);
        return Ok(Report { violations: v, measured: m });
    }
    let samples = &result.samples;
    let (s0, last) = (&samples[0], &samples[samples.len() - 1]);
    m.arrived = start_and_arrival(scenario, result, &mut v);
    let mut fail = |t: Option<f64>, rule: &'static str, message: String| v.push(Violation { t_s: t, rule, message });

    // kinematics from consecutive samples
    let (arc_bound_km, chord_reach_km) = kinematics(scenario, result, &mut m, &mut fail);
    let vf = &scenario.vehicle;
    let (amin, amax) = (vf.accel_mps2[0], vf.accel_mps2[1]);
    let lat_max = crate::units::G_MPS2 * vf.max_bank_deg.to_radians().tan();
    let span_s = last.t_s - s0.t_s;
    if (result.metrics.flight_time_s - span_s).abs() > FLIGHT_TIME_TOL_S + 1e-9 * span_s.abs() {
        fail(
            None,
            "flight_time",
            format!("claims {:.3} s of flight, the samples span {span_s:.3} s", result.metrics.flight_time_s),
        );
    }

    if let Some(out) = outside_fence(scenario, result) {
        fail(Some(out.0), "fence", out.1);
    }

    // exposure and depth on the densified polyline, with the band the chords leave open
    let statics: Vec<(usize, Area)> =
        scenario.threats.iter().enumerate().filter_map(|(i, t)| area_of(t).map(|a| (i, a))).collect();
    // each area's altitude band (the whole column without floor and ceiling), and the
    // altitude along a chord, linear between its samples (level where samples give none)
    let bands: Vec<(f64, f64)> = statics.iter().map(|(i, _)| vertical::band_of(&scenario.threats[*i])).collect();
    let altitude = |s: &crate::report::result::SampleOut| s.altitude_m.filter(|z| z.is_finite());
    let a_bound_mps2 = amin.abs().max(amax).hypot(lat_max);
    // a gap beyond the bound is a violation already; the band stays the bound's
    let dt_max_s = samples.windows(2).map(|w| w[1].t_s - w[0].t_s).fold(0.0, f64::max).min(MAX_SAMPLE_GAP_S);
    let band_km = a_bound_mps2 * dt_max_s * dt_max_s / 8.0 / 1000.0;
    let mut exposure = vec![0.0; statics.len()];
    let mut exposure_sure = vec![0.0; statics.len()];
    let mut exposure_maybe = vec![0.0; statics.len()];
    let mut depth_max = 0.0f64;
    // boxes of the areas, grown by the band, so that each chord looks at the areas near it
    // only (a scene may hold 50 000 threats)
    let index: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>> = RTree::bulk_load(
        statics
            .iter()
            .enumerate()
            .map(|(k, (_, a))| {
                let (x0, y0, x1, y1) = a.bounds();
                let g = band_km + 1e-9;
                GeomWithData::new(Rectangle::from_corners([x0 - g, y0 - g], [x1 + g, y1 + g]), k)
            })
            .collect(),
    );
    let mut near: Vec<usize> = Vec::new();
    for (w, reach_km) in samples.windows(2).zip(chord_reach_km.iter().copied()) {
        let (a, b) = (&w[0], &w[1]);
        let len = shapes::len(b.x_km - a.x_km, b.y_km - a.y_km);
        near.clear();
        let env =
            AABB::from_corners([a.x_km.min(b.x_km), a.y_km.min(b.y_km)], [a.x_km.max(b.x_km), a.y_km.max(b.y_km)]);
        near.extend(index.locate_in_envelope_intersecting(&env).map(|e| e.data));
        if near.is_empty() {
            continue;
        }
        // a chord longer than any flight can cover (a jump, reported above) is densified as
        // finely as the longest possible one, so that the work stays bounded by the flight
        let n = ((len.min(reach_km) / DENSIFY_KM).ceil() as usize).max(1);
        let (za, zb) = (altitude(a), altitude(b));
        // the chord's altitude error over its gap, for the most vertical acceleration a plan
        // asks for (half of g, in a climb-out): a band for the faces the samples pass near
        let gap_s = (b.t_s - a.t_s).clamp(0.0, MAX_SAMPLE_GAP_S);
        let band_z_m = VERTICAL_ACCEL_BOUND_MPS2 * gap_s * gap_s / 8.0;
        let len3 = match (za, zb) {
            (Some(za), Some(zb)) => len.hypot((zb - za) / 1000.0),
            _ => len,
        };
        let piece = len3 / n as f64;
        for j in 0..n {
            let f = (j as f64 + 0.5) / n as f64;
            let (x, y) = (a.x_km + f * (b.x_km - a.x_km), a.y_km + f * (b.y_km - a.y_km));
            let z = za.zip(zb).map(|(za, zb)| za + f * (zb - za));
            for &k in &near {
                let area = &statics[k].1;
                let (floor, ceiling) = bands[k];
                let (in_band, near_face, in_reach) = match z {
                    Some(z) => (
                        z >= floor && z <= ceiling,
                        (z - floor).abs() <= band_z_m || (z - ceiling).abs() <= band_z_m,
                        z >= floor - band_z_m && z <= ceiling + band_z_m,
                    ),
                    None => (true, false, true),
                };
                let inside = in_band && area.contains(x, y);
                let near_boundary = area.boundary_distance(x, y) <= band_km;
                if inside {
                    exposure[k] += piece;
                    let vertical_depth = z.map_or(f64::INFINITY, |z| (z - floor).min(ceiling - z) / 1000.0);
                    depth_max = depth_max.max(area.depth(x, y).min(vertical_depth));
                    if !near_boundary && !near_face {
                        exposure_sure[k] += piece;
                    }
                }
                if inside || (in_reach && (near_boundary || (near_face && area.contains(x, y)))) {
                    exposure_maybe[k] += piece;
                }
            }
        }
    }
    m.exposure_by_threat_km =
        statics.iter().zip(&exposure).filter(|(_, e)| **e > 0.0).map(|((i, _), e)| (*i, *e)).collect();
    m.exposure_km = exposure.iter().fold(0.0, |a, b| a + b);
    m.max_depth_km = depth_max;
    let weight = scenario.planner.exposure_weight.unwrap_or(10.0);
    m.cost_km = m.length_km + weight * m.exposure_km;

    // claims of the result
    let c = &result.metrics;
    // the sampled polyline cuts curves short; the result's length is the arc length, which
    // lies between the chords and the most the limits let each arc exceed its chord
    if claim_outside(c.length_km, m.length_km, arc_bound_km) {
        fail(
            None,
            "length",
            format!(
                "claims {:.3} km, samples give {:.3} km ({:.3}–{arc_bound_km:.3} km for the arcs between them)",
                c.length_km, m.length_km, m.length_km
            ),
        );
    }
    let total = |v: &[f64]| v.iter().fold(0.0, |a, b| a + b);
    let (sure, maybe) = (total(&exposure_sure), total(&exposure_maybe));
    // radars are checked by their line of sight, over the scenario's terrain
    // ([`check_plan`]): here the claim less what the crossings give to radars
    let to_radars: f64 = result
        .crossings
        .iter()
        .filter(|x| matches!(scenario.threats.get(x.threat), Some(ThreatFile::Radar { .. })))
        .map(|x| x.exposure_km)
        .fold(0.0, |a, b| a + b);
    let claimed_areas = c.exposure_km - to_radars;
    if claim_outside(claimed_areas, sure, maybe) {
        fail(
            None,
            "exposure",
            format!(
                "claims {claimed_areas:.3} km inside threat areas, samples give {:.3} km ({sure:.3}–{maybe:.3} km with grazing)",
                m.exposure_km
            ),
        );
    }
    for (k, (id, _)) in statics.iter().enumerate() {
        let claimed: f64 =
            result.crossings.iter().filter(|x| x.threat == *id).map(|x| x.exposure_km).fold(0.0, |a, b| a + b);
        let (e, sure, maybe) = (exposure[k], exposure_sure[k], exposure_maybe[k]);
        if claim_outside(claimed, sure, maybe) {
            fail(
                None,
                "crossings",
                format!(
                    "threat {id}: crossings claim {claimed:.3} km, samples give {e:.3} km ({sure:.3}–{maybe:.3} km with grazing)"
                ),
            );
        }
    }
    if claim_differs(c.max_depth, m.max_depth_km) {
        fail(None, "max_depth", format!("claims {:.3} km, samples give {:.3} km", c.max_depth, m.max_depth_km));
    }

    m.min_separation_km = moving_threats(scenario, result, &mut fail)?;
    joins(result, &mut fail);
    Ok(Report { violations: v, measured: m })
}

/// The kinematic rules between consecutive samples: the speed band, time advancing, no gap
/// the checker cannot see through, no jump beyond the speeds flown and no less progress than
/// they and the bank limit allow, the tangential acceleration and the turn rate. Fills the
/// measured ranges and length into `m`; returns the most the arcs between the samples may
/// be longer than their chords, summed, and each chord's reach (which bounds the exposure's
/// densification).
fn kinematics(
    scenario: &ScenarioFile,
    result: &PlanResult,
    m: &mut Measured,
    fail: &mut impl FnMut(Option<f64>, &'static str, String),
) -> (f64, Vec<f64>) {
    let samples = &result.samples;
    let vf = &scenario.vehicle;
    let (vmin, vmax) = (vf.speed_kmh[0], vf.speed_kmh[1]);
    let (amin, amax) = (vf.accel_mps2[0], vf.accel_mps2[1]);
    let lat_max = crate::units::G_MPS2 * vf.max_bank_deg.to_radians().tan();
    let mut speed_range = (f64::INFINITY, 0.0f64);
    let mut accel_range = (0.0f64, 0.0f64);
    let mut turn_ratio = 0.0f64;
    let mut length_km = 0.0;
    // what the limits allow between two samples, with the checker's slack
    let profile = |v0_kmh: f64, v1_kmh: f64| Profile {
        v0_kmh,
        v1_kmh,
        floor_kmh: (vmin - SPEED_SLACK_KMH).max(0.0),
        ceiling_kmh: vmax + SPEED_SLACK_KMH,
        accel_min_kmhps: (amin.min(0.0) - ACCEL_SLACK_MPS2) * 3.6,
        accel_max_kmhps: (amax.max(0.0) + ACCEL_SLACK_MPS2) * 3.6,
    };
    // the most a chord may be shorter than the arc it stands for, summed: the claimed
    // length must lie between the chords and this
    let mut arc_bound_km = 0.0;
    // the most each chord may cover, which bounds the exposure's densification too
    let mut chord_reach_km: Vec<f64> = Vec::with_capacity(samples.len().saturating_sub(1));
    let mut gap_reported = false;
    for (k, s) in samples.iter().enumerate() {
        speed_range = (speed_range.0.min(s.speed_kmh), speed_range.1.max(s.speed_kmh));
        if s.speed_kmh < vmin - SPEED_SLACK_KMH || s.speed_kmh > vmax + SPEED_SLACK_KMH {
            fail(
                Some(s.t_s),
                if s.speed_kmh > vmax { "speed_max" } else { "speed_min" },
                format!("speed {:.2} km/h outside [{vmin}, {vmax}]", s.speed_kmh),
            );
        }
        if k == 0 {
            continue;
        }
        let p = &samples[k - 1];
        let dt = s.t_s - p.t_s;
        // along the path in three dimensions where the samples give their altitudes
        let dz_km = match (p.altitude_m, s.altitude_m) {
            (Some(a), Some(b)) if a.is_finite() && b.is_finite() => (b - a) / 1000.0,
            _ => 0.0,
        };
        let step_km = shapes::len(s.x_km - p.x_km, s.y_km - p.y_km).hypot(dz_km);
        if dt <= 0.0 {
            fail(Some(s.t_s), "time", format!("sample {k} does not advance in time"));
            chord_reach_km.push(0.0);
            length_km += step_km;
            arc_bound_km += step_km;
            continue;
        }
        if dt > MAX_SAMPLE_GAP_S + 1e-9 && !gap_reported {
            gap_reported = true;
            fail(
                Some(s.t_s),
                "sample_gap",
                format!(
                    "{dt:.1} s since the last sample, more than the {MAX_SAMPLE_GAP_S} s between samples the checker can see through"
                ),
            );
        }
        length_km += step_km;
        let (s_min_km, s_max_km, inv_v) = profile(p.speed_kmh, s.speed_kmh).integrals(dt);
        // the flight between the samples is at most the highest speed profile, and at most
        // the speed limit whatever the samples claim
        let reach_km = s_max_km.max(0.0);
        chord_reach_km.push((vmax + SPEED_SLACK_KMH) / 3600.0 * dt * 1.01 + 0.002);
        if step_km > reach_km * 1.01 + 0.002 {
            fail(
                Some(s.t_s),
                "jump",
                format!("moved {step_km:.3} km in {dt:.2} s, more than {reach_km:.3} km at the speeds flown"),
            );
        }
        // the heading turns by at most Θ over the interval: the chord is at least
        // s_min·cos(Θ/2), and the arc at most chord / cos(Θ/2)
        let theta = lat_max * (1.0 + TURN_SLACK_RATIO) * inv_v / 1000.0;
        if theta < std::f64::consts::PI {
            let c = (0.5 * theta).cos();
            let least_km = s_min_km * c;
            if step_km < least_km * 0.99 - 0.002 {
                fail(
                    Some(s.t_s),
                    "progress",
                    format!(
                        "moved {step_km:.3} km in {dt:.2} s, less than the {least_km:.3} km the speeds flown and the bank limit allow"
                    ),
                );
            }
            arc_bound_km += (step_km / c).min(reach_km.max(step_km));
        } else {
            arc_bound_km += reach_km.max(step_km);
        }
        let a = (s.speed_kmh - p.speed_kmh) / 3.6 / dt;
        accel_range = (accel_range.0.min(a), accel_range.1.max(a));
        if a > amax + ACCEL_SLACK_MPS2 || a < amin - ACCEL_SLACK_MPS2 {
            fail(Some(s.t_s), "accel_tangential", format!("speed changes at {a:.2} m/s², outside [{amin}, {amax}]"));
        }
        let mut dh = (s.heading_deg - p.heading_deg).to_radians();
        dh = (dh + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let omega = dh.abs() / dt;
        // The bank limit holds at every instant, ω ≤ g·tan φ / v, so the heading can change
        // over the interval by at most g·tan φ·∫ dt / v. The speed between two samples is not
        // known: it may dip below both (a turn at the bottom of a speed dip is the tightest),
        // but no lower than the speed range and the tangential acceleration limits allow
        // from either end. The mean of 1/v over that lowest profile makes the check one a
        // flyable path never fails; the mean speed of the two samples made it fail U-turns
        // flown at the bottom of the speed range.
        let (v0, v1) = (p.speed_kmh / 3.6, s.speed_kmh / 3.6);
        let v_floor = (vmin / 3.6).max(1e-3);
        let lowest = |tau: f64| v_floor.max(v0 + amin.min(0.0) * tau).max(v1 - amax.max(0.0) * (dt - tau));
        const STEPS: usize = 64;
        let inv_v_mean = (0..STEPS).map(|j| 1.0 / lowest(dt * (j as f64 + 0.5) / STEPS as f64)).fold(0.0, |a, b| a + b)
            / STEPS as f64;
        let v_mps = 1.0 / inv_v_mean;
        let ratio = omega * v_mps / lat_max;
        turn_ratio = turn_ratio.max(ratio);
        if ratio > 1.0 + TURN_SLACK_RATIO {
            fail(
                Some(s.t_s),
                "turn_rate",
                format!("turns at {:.4} rad/s, above the bank limit g·tan φ / v = {:.4} rad/s", omega, lat_max / v_mps),
            );
        }
    }
    m.speed_range_kmh = speed_range;
    m.accel_range_mps2 = accel_range;
    m.turn_ratio_max = turn_ratio;
    m.length_km = length_km;
    (arc_bound_km, chord_reach_km)
}

/// The moving-threat rules: their tracks regenerated step by step alongside the samples, no
/// sample inside one, and the claimed closest approach no closer than the samples give;
/// the least separation measured, if the scenario has moving threats.
fn moving_threats(
    scenario: &ScenarioFile,
    result: &PlanResult,
    fail: &mut impl FnMut(Option<f64>, &'static str, String),
) -> Result<Option<f64>, Unchecked> {
    let samples = &result.samples;
    let movers = scenario.threats.iter().filter(|t| matches!(t, ThreatFile::MovingCircle { .. })).count();
    if movers == 0 {
        return Ok(None);
    }
    let mut walker = match shapes::Walker::new(scenario, result) {
        Ok(w) => w,
        Err(shapes::TrackError::InvalidScenario(e)) => return Err(Unchecked::InvalidScenario(e)),
    };
    let duration_s = samples.last().map_or(0.0, |s| s.t_s).max(0.0);
    let steps = movers as f64 * (duration_s / walker.dt_s() + samples.len() as f64);
    if steps > MAX_TRACK_STEPS {
        return Err(Unchecked::TooMuchWork { threats: movers, duration_s, dt_s: walker.dt_s(), steps });
    }
    let threats = walker.threats.clone();
    let mut min_sep = f64::INFINITY;
    for s in samples {
        for ((id, radius_km), (cx, cy)) in threats.iter().zip(walker.at(s.t_s)) {
            let sep = shapes::len(s.x_km - cx, s.y_km - cy) - radius_km;
            min_sep = min_sep.min(sep);
            if sep < 0.0 {
                fail(Some(s.t_s), "collision", format!("{:.3} km inside moving threat {id}", -sep));
            }
        }
    }
    if let Some(claimed) = result.metrics.min_separation_km {
        // the result measures at every world step, the samples only every sample_s
        if claimed > min_sep + CLAIM_ABSOLUTE_KM {
            fail(None, "min_separation", format!("claims {claimed:.3} km, samples give {min_sep:.3} km"));
        }
    }
    Ok(Some(min_sep))
}

/// The C1 rule of the segments, when the result gives them: no gap, no velocity jump, no
/// time gap at any join.
fn joins(result: &PlanResult, fail: &mut impl FnMut(Option<f64>, &'static str, String)) {
    for (k, w) in result.segments.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let gap = shapes::len(a.p2_km[0] - b.p0_km[0], a.p2_km[1] - b.p0_km[1]);
        let va = [(a.p2_km[0] - a.p1_km[0]) / (a.t1_s - a.t0_s), (a.p2_km[1] - a.p1_km[1]) / (a.t1_s - a.t0_s)];
        let vb = [(b.p1_km[0] - b.p0_km[0]) / (b.t1_s - b.t0_s), (b.p1_km[1] - b.p0_km[1]) / (b.t1_s - b.t0_s)];
        let dv_mps = 2000.0 * shapes::len(va[0] - vb[0], va[1] - vb[1]);
        if gap > 1e-6 || dv_mps > 1e-3 || (a.t1_s - b.t0_s).abs() > 1e-6 {
            fail(
                Some(a.t1_s),
                "c1",
                format!("join {k}: position gap {:.2e} km, velocity jump {:.2e} m/s", gap, dv_mps),
            );
        }
    }
}

#[cfg(test)]
mod tests;
