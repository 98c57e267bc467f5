//! The closed loop: the world advances in fixed steps, the UAV flies its plan, the planner
//! replans from the present state.
//!
//! Time runs in ticks `t_k = k·Δt` (the paper's Δt = 0.1 s). Moving threats advance one step
//! per tick whatever the UAV does, so their tracks depend only on the scenario and the seed
//! and anyone can recompute them. At a tick the UAV is wherever its plan puts it; the planner
//! replans from that state (which keeps the flown path C1) when
//!
//! - the next tick would pass the end of the plan's first segment ("fly the first segment,
//!   then replan", the paper's receding horizon);
//! - a moving threat comes into sensing range;
//! - on a periodic check, the rest of the plan would pass closer than the safety margin to
//!   a known threat predicted at constant velocity from its present state;
//! - while a known threat is a risk (μ above the threshold), every few seconds.
//!
//! The planner only ever sees threats within sensing range, and only their present position
//! and velocity. The mission ends on entering the arrival circle (the entry time is found by
//! bisection within the tick), or when the horizon or wall-time budget is spent.

pub mod metrics;

use crate::geometry::{TimedBezier, Vec2};
use crate::planner::global::Route;
use crate::planner::{HorizonPlan, Method, Pilot};
use crate::scenario::{Goal, Scenario};
use crate::threat::velocity_obstacle::risk;
use crate::threat::{MotionModel, MovingState, ThreatTracks};
use crate::trajectory::Trajectory;
use crate::vehicle::VehicleState;
use std::time::{Duration, Instant};

/// Longest mission the closed loop flies, s (about 5.8 days, longer than any fixed wing
/// but the solar ones stays up): the mission-time limit is three area diagonals at the
/// slowest speed plus 10 minutes, but never more than this. It bounds everything that grows
/// with the flight time (world steps, samples, tracks), and `verify` refuses a result whose
/// times go beyond it.
pub const MAX_MISSION_S: f64 = 500_000.0;

/// Ticks between checks of the wall-time budget while flying a plan.
const WALL_CHECK_TICKS: u64 = 256;

/// Why a horizon was planned (named in result files as [`Trigger::name`] gives).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// First horizon.
    Start,
    /// The previous plan was flown to its replanning time: the end of its first segment, or
    /// the time the planner asked for ([`HorizonPlan::replan_after_s`]).
    SegmentEnd,
    /// A moving threat came into sensing range.
    NewThreat,
    /// The rest of the plan would break the safety margin.
    Clearance,
    /// Periodic replan while a threat is a risk.
    Risk,
}

/// A trigger equals its name (`Trigger::Start == "start"`).
impl PartialEq<&str> for Trigger {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

impl std::fmt::Display for Trigger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Trigger {
    /// Name used in result files.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Trigger::Start => "start",
            Trigger::SegmentEnd => "segment_end",
            Trigger::NewThreat => "new_threat",
            Trigger::Clearance => "clearance",
            Trigger::Risk => "risk",
        }
    }
}

/// A horizon as recorded in the result.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizonRecord {
    /// When it was planned, s.
    pub t_s: f64,
    /// Why.
    pub trigger: Trigger,
    /// What was planned.
    pub plan: HorizonPlan,
    /// Wall time of the solve, s.
    pub solve_time_s: f64,
}

/// Settings of the closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// World step Δt, s.
    pub dt_s: f64,
    /// Most horizons.
    pub max_horizons: usize,
    /// Most planning wall time, s.
    pub max_wall_s: f64,
    /// Longest mission, s of flight (at most [`MAX_MISSION_S`] as [`SimConfig::from_scenario`]
    /// sets it).
    pub max_mission_s: f64,
    /// Seed of random threat manoeuvres.
    pub seed: u64,
    /// Motion model of moving threats without their own.
    pub threat_motion: MotionModel,
    /// Sensing range, m.
    pub sensing_range_m: f64,
    /// Clearance to keep from moving threats, m.
    pub safety_margin_m: f64,
    /// Risk above which a threat triggers periodic replanning.
    pub risk_threshold: f64,
    /// Interval of threat-track samples in the record, s.
    pub track_sample_s: f64,
    /// Interval of the predicted-clearance check, s.
    pub check_interval_s: f64,
    /// Interval of replanning while a threat is a risk, s.
    pub risk_replan_s: f64,
}

impl SimConfig {
    /// Configuration from the scenario's settings and the run options.
    #[must_use]
    pub fn from_scenario(s: &Scenario, options: &PlanOptions) -> Self {
        // Long enough to fly a detour of three times the area's diagonal at the slowest speed.
        let span = s.area_diagonal_m().max(s.start.position_m.distance(s.goal.center_m));
        Self {
            dt_s: s.planner.world_step_s,
            max_horizons: s.planner.max_horizons,
            max_wall_s: s.planner.max_planning_time_s,
            max_mission_s: (3.0 * span / s.vehicle.speed_min_mps + 600.0).min(MAX_MISSION_S),
            seed: options.seed,
            threat_motion: options.threat_motion.unwrap_or(MotionModel::ConstantVelocity),
            sensing_range_m: s.sensing_range_m,
            safety_margin_m: s.planner.safety_margin_m,
            risk_threshold: s.planner.risk_threshold,
            track_sample_s: 1.0,
            check_interval_s: 1.0,
            risk_replan_s: 30.0,
        }
    }
}

/// Options of one planning run that are not part of the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanOptions {
    /// Seed of the random threat manoeuvres.
    pub seed: u64,
    /// Motion model of moving threats; `None` uses each threat's model and else constant
    /// velocity (the scenario's `threat_motion` applies only when asked for, e.g. by
    /// `montecarlo`).
    pub threat_motion: Option<MotionModel>,
}

/// Result of a planning run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Method that produced it.
    pub method: Method,
    /// Closed-loop record: flown trajectory, horizons, threat tracks.
    pub record: SimRecord,
    /// The global route the horizons were guided by, if any; for the baselines, their planned
    /// polyline.
    pub route: Option<Route>,
    /// Remarks for the summary (e.g. the start lies inside a threat).
    pub notes: Vec<String>,
    /// Where altitude is planned and some threat does not fill its whole column: the same
    /// method's plan with every threat as a whole column, which the flown plan is never worse
    /// than.
    pub full_column: Option<FullColumn>,
}

/// The full-column comparison of a 3-D scenario: the same scenario with every threat as a
/// whole column, its global route's cost and, unless that route shows it cannot win, its
/// flown plan measured in the scenario itself.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FullColumn {
    /// Cost `L + λE` of the full-column scenario's global route, km: within a fraction of a
    /// per cent of the least any full-column plan can cost there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route_cost_km: Option<f64>,
    /// The full-column plan's cost in the scenario (its exposure counted in the threats' true
    /// volumes), km; absent when it was not flown because the 3-D plan costs clearly less
    /// than its route.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_km: Option<f64>,
    /// Its cost in the full-column scenario (every threat a whole column), km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column_cost_km: Option<f64>,
    /// Its length, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_km: Option<f64>,
    /// Whether it reached the arrival circle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reached_goal: Option<bool>,
    /// Whether it is the plan flown: it was cheaper than the 3-D plan (or reached the
    /// arrival circle where the 3-D plan did not).
    pub flown: bool,
}

impl Plan {
    /// Whether the UAV entered the arrival circle.
    #[must_use]
    pub fn reached_goal(&self) -> bool {
        self.record.reached_goal
    }

    /// Why the arrival circle was not reached, when it was not.
    #[must_use]
    pub fn reason(&self) -> Option<&str> {
        self.record.reason.as_deref()
    }
}

/// Samples of one moving threat's track.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackRecord {
    /// Threat id (index in the scenario's threat list).
    pub id: usize,
    /// Radius, m.
    pub radius_m: f64,
    /// `(t_s, centre)` samples.
    pub samples: Vec<(f64, Vec2)>,
}

/// Everything a closed-loop run produced.
#[derive(Debug, Clone)]
pub struct SimRecord {
    /// The flown path, from the start to arrival (or to where the run stopped).
    pub trajectory: Trajectory,
    /// Every horizon planned.
    pub horizons: Vec<HorizonRecord>,
    /// Moving threat tracks.
    pub tracks: Vec<TrackRecord>,
    /// Whether the arrival circle was entered.
    pub reached_goal: bool,
    /// Why not, when not.
    pub reason: Option<String>,
    /// Smallest distance to a moving threat's edge over the flight at every tick, m
    /// (negative inside; `None` without moving threats).
    pub min_separation_m: Option<f64>,
    /// Moving threats the UAV entered.
    pub collisions: Vec<usize>,
    /// Wall time of the run.
    pub planning_time: Duration,
}

/// The part of `plan` from `t_s` on (the segment flown at `t_s` split there).
fn remainder(plan: &[TimedBezier], t_s: f64) -> Vec<TimedBezier> {
    let mut out = Vec::with_capacity(plan.len());
    for seg in plan {
        if seg.t1_s() <= t_s + 1e-9 {
            continue;
        }
        if seg.t0_s < t_s {
            out.push(seg.split_at_time(t_s).1);
        } else {
            out.push(*seg);
        }
    }
    out
}

/// Appends the part of `plan` flown between `from_s` and `to_s` to `flown`.
fn commit(flown: &mut Trajectory, plan: &[TimedBezier], from_s: f64, to_s: f64) {
    for seg in plan {
        let (a, b) = (seg.t0_s.max(from_s), seg.t1_s().min(to_s));
        if b - a <= 1e-9 {
            continue;
        }
        let mut piece = *seg;
        if b < piece.t1_s() {
            piece = piece.split_at_time(b).0;
        }
        if a > piece.t0_s {
            piece = piece.split_at_time(a).1;
        }
        flown.push(piece);
    }
}

/// Ticks from tick `k` to the next one at which, in a scene without moving threats,
/// anything but the flight along `plan` can happen: the replanning time, a wall-clock check
/// (every [`WALL_CHECK_TICKS`]), the mission-time limit, or a tick from which the arrival
/// circle is within reach. The state at a tick is the plan's position then, so flying those
/// ticks at once gives the very result of flying them one by one, at a fraction of the cost
/// (a mission of an hour is 36 000 ticks of 0.1 s).
#[expect(clippy::too_many_arguments, reason = "the loop's state at one tick, passed as it is")]
fn quiet_ticks(
    plan: &[TimedBezier],
    goal: &Goal,
    position_m: Vec2,
    k: u64,
    dt: f64,
    replan_at: Option<f64>,
    max_ticks: u64,
    speed_max_mps: f64,
) -> u64 {
    let speed = plan_speed_bound_mps(plan, speed_max_mps);
    let to_goal_m = goal.signed_distance_m(position_m);
    let t = k as f64 * dt;
    let mut steps = 1;
    loop {
        let kk = k + steps;
        let tt = kk as f64 * dt;
        // the tick after `kk` must not come within reach of the circle either
        let near_goal = !out_of_reach(to_goal_m, speed, tt + dt - t);
        if replan_due(replan_at, tt, dt) || kk % WALL_CHECK_TICKS == 0 || kk + 1 >= max_ticks || near_goal {
            return steps;
        }
        steps += 1;
    }
}

/// Whether the loop replans at the tick at `t_s`: the replanning time falls before the next.
fn replan_due(replan_at: Option<f64>, t_s: f64, dt: f64) -> bool {
    replan_at.is_none_or(|at| t_s + dt > at - 1e-9)
}

/// A bound of the UAV's speed along `plan`, m/s, with a margin: no faster than the fastest
/// end of a segment (`B'` is linear in `u`), and at least `floor_mps`.
fn plan_speed_bound_mps(plan: &[TimedBezier], floor_mps: f64) -> f64 {
    plan.iter().map(|s| s.speed(0.0).max(s.speed(1.0))).fold(floor_mps, f64::max) * 1.01 + 0.1
}

/// Whether a target `distance_m` away surely cannot be reached within `span_s` at
/// `speed_mps` (with a margin).
fn out_of_reach(distance_m: f64, speed_mps: f64, span_s: f64) -> bool {
    distance_m > 1.01 * speed_mps * span_s + 1.0
}

fn plan_position(plan: &[TimedBezier], t_s: f64) -> Option<(Vec2, Vec2)> {
    let seg = plan.iter().find(|s| t_s <= s.t1_s() + 1e-9).or(plan.last())?;
    let u = seg.param_at(t_s);
    Some((seg.curve.point(u), seg.velocity(u)))
}

/// Altitude and vertical speed of `plan` at `t_s` (0 for an empty plan).
fn plan_altitude(plan: &[TimedBezier], t_s: f64) -> (f64, f64) {
    plan.iter().find(|s| t_s <= s.t1_s() + 1e-9).or(plan.last()).map_or((0.0, 0.0), |seg| {
        let u = seg.param_at(t_s);
        (seg.altitude_m(u), seg.climb_rate_mps(u))
    })
}

/// The first time in `(t0_s, t1_s]` at which `plan` is inside the arrival circle, if any.
///
/// Looking only at the end of the tick misses a small arrival circle crossed within one
/// world step (a 10 m circle at 25 m/s and Δt = 1.25 s): the UAV would fly through it and
/// on, and the result would claim a later arrival. The tick is therefore searched in
/// sub-steps of at most an eighth of the radius (at `speed_bound_mps`), each local minimum
/// of the distance near the rim is refined by golden-section search, and the entry time is
/// found by bisection.
fn goal_entry(
    plan: &[TimedBezier],
    goal: &crate::scenario::Goal,
    t0_s: f64,
    t1_s: f64,
    speed_bound_mps: f64,
) -> Option<f64> {
    let dist = |t: f64| plan_position(plan, t).map_or(f64::INFINITY, |(p, _)| goal.signed_distance_m(p));
    // Farther from the circle than the UAV can fly in the tick: no entry, nothing to search
    // (the usual case, every tick of the mission but the last).
    if out_of_reach(dist(t0_s), speed_bound_mps, t1_s - t0_s) {
        return None;
    }
    let entry = |mut lo: f64, mut hi: f64| {
        // dist(lo) > 0 ≥ dist(hi)
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if dist(mid) <= 0.0 { hi = mid } else { lo = mid }
        }
        hi
    };
    let step_m = goal.radius_m / 8.0;
    let n = ((speed_bound_mps * (t1_s - t0_s) / step_m).ceil() as usize).clamp(1, 4096);
    let h = (t1_s - t0_s) / n as f64;
    // the most the UAV moves in one sub-step (more than `step_m` when `n` hit its cap)
    let reach_m = speed_bound_mps * h;
    let times: Vec<f64> = (0..=n).map(|j| if j == n { t1_s } else { t0_s + j as f64 * h }).collect();
    let d: Vec<f64> = times.iter().map(|&t| dist(t)).collect();
    for j in 1..=n {
        if d[j] <= 0.0 {
            return Some(entry(times[j - 1], times[j]));
        }
        // a dip between samples that may reach inside: refine the minimum
        let lo = j.saturating_sub(1);
        let hi = (j + 1).min(n);
        if d[j] <= d[lo] && d[j] <= d[hi] && d[j] < 2.0 * reach_m {
            let (mut a, mut b) = (times[lo], times[hi]);
            const PHI: f64 = 0.618_033_988_749_894_9;
            for _ in 0..60 {
                let (x1, x2) = (b - PHI * (b - a), a + PHI * (b - a));
                if dist(x1) <= dist(x2) { b = x2 } else { a = x1 }
            }
            let t_min = 0.5 * (a + b);
            if dist(t_min) <= 0.0 {
                return Some(entry(times[lo], t_min));
            }
        }
    }
    None
}

/// Whether the plan from `t_s` on keeps `margin_m` from every known threat predicted at
/// constant velocity, over at most `lookahead_s` and until it enters the arrival circle
/// `goal` (where the mission ends), checked every 2 s.
///
/// Grid points where no threat can have come near are skipped: a threat `g` metres beyond
/// its margin cannot close that gap in less than `g / (v_uav + v_threat)`, nor can the UAV
/// reach the arrival circle from `d` metres away in less than `d / v_uav`. The UAV's speed
/// along a quadratic Bézier is largest at one of its ends (`B'` is linear in `u`), so the
/// fastest segment end bounds it. The answer is the one the full grid gives.
fn plan_is_clear(
    plan: &[TimedBezier],
    t_s: f64,
    known: &[MovingState],
    margin_m: f64,
    lookahead_s: f64,
    goal: &Goal,
) -> bool {
    const STEP_S: f64 = 2.0;
    if known.is_empty() {
        return true;
    }
    let end = plan.last().map_or(t_s, TimedBezier::t1_s).min(t_s + lookahead_s);
    let v_uav = plan_speed_bound_mps(plan, 0.0);
    let mut j = 0u64;
    loop {
        let tau = t_s + j as f64 * STEP_S;
        if tau > end {
            return true;
        }
        let mut skip_s = f64::INFINITY;
        if let Some((p, _)) = plan_position(plan, tau) {
            if goal.contains(p) {
                return true;
            }
            skip_s = (p.distance(goal.center_m) - goal.radius_m) / v_uav;
            for k in known {
                let gap = p.distance(k.predict(tau - t_s)) - (k.radius_m + margin_m);
                if gap < 0.0 {
                    return false;
                }
                skip_s = skip_s.min(gap / (v_uav + k.velocity_mps.length()));
            }
        }
        // the grid points before `tau + skip_s` are clear
        j += if skip_s.is_finite() { (skip_s / STEP_S).floor() as u64 + 1 } else { 1 };
    }
}

/// Runs the closed loop for `scenario` with `pilot`.
pub fn run(scenario: &Scenario, pilot: &mut dyn Pilot, config: &SimConfig, started: Instant) -> SimRecord {
    let dt = config.dt_s;
    let goal = scenario.goal;
    let movers = scenario.moving_threats();
    let mut tracks = ThreatTracks::new(&movers, config.threat_motion, config.seed);
    let mut track_records: Vec<TrackRecord> = tracks
        .states()
        .map(|s| TrackRecord { id: s.id, radius_m: s.radius_m, samples: vec![(0.0, s.position_m)] })
        .collect();
    let mut record = SimRecord {
        trajectory: Trajectory::new(),
        horizons: Vec::new(),
        tracks: Vec::new(),
        reached_goal: false,
        reason: None,
        min_separation_m: None,
        collisions: Vec::new(),
        planning_time: Duration::ZERO,
    };
    let mut min_sep = f64::INFINITY;
    let mut separation = |p: Vec2, tracks: &ThreatTracks, collisions: &mut Vec<usize>| {
        for s in tracks.states() {
            let d = p.distance(s.position_m) - s.radius_m;
            min_sep = min_sep.min(d);
            if d < 0.0 && !collisions.contains(&s.id) {
                collisions.push(s.id);
            }
        }
    };

    let mut state = scenario.start;
    if goal.contains(state.position_m) {
        record.reached_goal = true;
        record.tracks = track_records;
        return record;
    }
    separation(state.position_m, &tracks, &mut record.collisions);

    let track_every = ((config.track_sample_s / dt).round() as u64).max(1);
    let check_every = ((config.check_interval_s / dt).round() as u64).max(1);
    let risk_every = ((config.risk_replan_s / dt).round() as u64).max(1);
    let max_ticks = (config.max_mission_s / dt).ceil() as u64;

    let mut plan: Vec<TimedBezier> = Vec::new();
    let mut replan_at: Option<f64> = None;
    let mut known_ids: Vec<usize> = Vec::new();
    let mut known: Vec<MovingState> = Vec::new();
    let mut last_replan_tick = 0u64;
    let mut trigger = Some(Trigger::Start);
    let mut k: u64 = 0;
    loop {
        let t = k as f64 * dt;
        // sensing, reused buffers (no moving threats: nothing to sense)
        known.clear();
        if !tracks.is_empty() {
            known.extend(tracks.states().filter(|s| s.position_m.distance(state.position_m) <= config.sensing_range_m));
        }
        // triggers other than the start and segment end
        let newly_known = known.iter().any(|s| !known_ids.contains(&s.id));
        if trigger.is_none() && !known.is_empty() {
            if newly_known {
                trigger = Some(Trigger::NewThreat);
            } else if k % check_every == 0 && k > last_replan_tick {
                if !plan_is_clear(&plan, t, &known, config.safety_margin_m, 600.0, &goal) {
                    trigger = Some(Trigger::Clearance);
                } else if k - last_replan_tick >= risk_every
                    && known.iter().any(|s| {
                        risk(
                            state.position_m,
                            state.velocity_mps,
                            s.position_m,
                            s.velocity_mps,
                            s.radius_m + config.safety_margin_m,
                        ) > config.risk_threshold
                    })
                {
                    trigger = Some(Trigger::Risk);
                }
            }
        }
        if newly_known || known.len() != known_ids.len() {
            known_ids.clear();
            known_ids.extend(known.iter().map(|s| s.id));
        }
        if replan_due(replan_at, t, dt) && trigger.is_none() {
            trigger = Some(Trigger::SegmentEnd);
        }
        // the budget is also checked between horizons, in case one horizon is flown for many
        // ticks: every WALL_CHECK_TICKS ticks, and with moving threats, whose ticks cost work
        // per threat, as many times more often as there are threats (every tick from
        // WALL_CHECK_TICKS of them: a clock reading is nothing beside their work, but beside
        // three threats' a third of a tick, 1 % of `terrain-movers`)
        let out_of_time = |started: Instant| started.elapsed().as_secs_f64() > config.max_wall_s;
        let every = (WALL_CHECK_TICKS / tracks.len().max(1) as u64).max(1);
        let check_wall = k % every == 0;
        if trigger.is_none() && check_wall && out_of_time(started) {
            if let Some(first) = plan.first() {
                commit(&mut record.trajectory, &plan, first.t0_s, t);
            }
            record.reason = Some(format!("stopped after the planning-time limit of {} s", config.max_wall_s));
            break;
        }
        if let Some(why) = trigger.take() {
            // what was flown of the last plan is kept whether or not another horizon follows,
            // so a run stopped by a budget returns its whole path so far
            if let Some(first) = plan.first() {
                commit(&mut record.trajectory, &plan, first.t0_s, t);
            }
            if record.horizons.len() >= config.max_horizons {
                record.reason = Some(format!("stopped after the limit of {} horizons", config.max_horizons));
                break;
            }
            if out_of_time(started) {
                record.reason = Some(format!("stopped after the planning-time limit of {} s", config.max_wall_s));
                break;
            }
            let previous = remainder(&plan, t);
            let t0 = Instant::now();
            let hp = pilot.plan(state, t, &known, &previous);
            let solve_time_s = t0.elapsed().as_secs_f64();
            plan = hp.segments.clone();
            replan_at = hp.replan_time_s();
            record.horizons.push(HorizonRecord { t_s: t, trigger: why, plan: hp, solve_time_s });
            last_replan_tick = k;
        }
        if plan.is_empty() {
            record.reason = Some("the planner returned no segment".into());
            break;
        }
        // advance one tick, or, without moving threats, every tick at which nothing could
        // happen but the flight along the plan (see [`quiet_ticks`])
        let steps = if tracks.is_empty() {
            quiet_ticks(&plan, &goal, state.position_m, k, dt, replan_at, max_ticks, scenario.vehicle.speed_max_mps)
        } else {
            1
        };
        let t_next = (k + steps) as f64 * dt;
        tracks.step(dt);
        let Some((p_next, v_next)) = plan_position(&plan, t_next) else {
            break;
        };
        let speed_bound_mps = scenario.vehicle.speed_max_mps.max(state.speed_mps()).max(v_next.length());
        if let Some(hi) = goal_entry(&plan, &goal, t, t_next, speed_bound_mps) {
            let start = plan.first().map_or(t, |s| s.t0_s);
            commit(&mut record.trajectory, &plan, start, hi);
            if let Some(end) = record.trajectory.end_state() {
                separation(end.position_m, &tracks, &mut record.collisions);
            }
            record.reached_goal = true;
            k += 1;
            break;
        }
        let (z_next, vz_next) = plan_altitude(&plan, t_next);
        state = VehicleState::at(p_next, v_next, z_next, vz_next);
        separation(p_next, &tracks, &mut record.collisions);
        k += steps;
        if k % track_every == 0 {
            for (rec, s) in track_records.iter_mut().zip(tracks.states()) {
                rec.samples.push((k as f64 * dt, s.position_m));
            }
        }
        if k >= max_ticks {
            let start = plan.first().map_or(t_next, |s| s.t0_s);
            commit(&mut record.trajectory, &plan, start, t_next);
            record.reason = Some(format!("stopped after the mission-time limit of {:.0} s", config.max_mission_s));
            break;
        }
    }
    if !record.reached_goal && record.reason.is_none() {
        record.reason = Some("the run stopped before arrival".into());
    }
    // final track sample at the end time
    let t_end = record.trajectory.end_time_s();
    for (rec, s) in track_records.iter_mut().zip(tracks.states()) {
        if rec.samples.last().is_none_or(|(t, _)| (t - t_end).abs() > 1e-9) {
            rec.samples.push((k as f64 * dt, s.position_m));
        }
    }
    if !movers.is_empty() {
        record.min_separation_m = Some(min_sep);
    }
    record.tracks = track_records;
    record
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::QuadBezier;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The clearance check on every 2 s step, without skipping.
    fn clear_on_every_step(plan: &[TimedBezier], t_s: f64, known: &[MovingState], margin_m: f64, goal: &Goal) -> bool {
        let end = plan.last().map_or(t_s, TimedBezier::t1_s).min(t_s + 600.0);
        let mut j = 0u64;
        loop {
            let tau = t_s + j as f64 * 2.0;
            if tau > end {
                return true;
            }
            if let Some((p, _)) = plan_position(plan, tau) {
                if goal.contains(p) {
                    return true;
                }
                if known.iter().any(|k| p.distance(k.predict(tau - t_s)) < k.radius_m + margin_m) {
                    return false;
                }
            }
            j += 1;
        }
    }

    #[test]
    fn the_bounded_clearance_check_agrees_with_every_step() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut clear, mut blocked, mut cut) = (0, 0, 0);
        for _ in 0..400 {
            // three chained segments of about 150 s at 30–42 m/s
            let mut plan = Vec::new();
            let (mut p, mut t) = (Vec2::ZERO, 0.0);
            let mut heading: f64 = rng.random_range(-0.5..0.5);
            for _ in 0..3 {
                let d: f64 = rng.random_range(120.0..180.0);
                let v: f64 = rng.random_range(30.0..42.0);
                let mid = p + 0.5 * d * v * Vec2::new(heading.cos(), heading.sin());
                heading += rng.random_range(-0.6..0.6);
                let end = mid + 0.5 * d * v * Vec2::new(heading.cos(), heading.sin());
                plan.push(TimedBezier::new(QuadBezier::new(p, mid, end), t, d));
                (p, t) = (end, t + d);
            }
            let known: Vec<MovingState> = (0..3)
                .map(|id| MovingState {
                    id,
                    position_m: Vec2::new(rng.random_range(-5e3..25e3), rng.random_range(-12e3..12e3)),
                    velocity_mps: Vec2::new(rng.random_range(-15.0..15.0), rng.random_range(-15.0..15.0)),
                    radius_m: rng.random_range(1e3..5e3),
                })
                .collect();
            let t_s = rng.random_range(0.0..100.0);
            // an arrival circle somewhere along or beside the plan, often reached within it
            let goal = Goal {
                center_m: Vec2::new(rng.random_range(5e3..25e3), rng.random_range(-6e3..6e3)),
                radius_m: rng.random_range(1e3..5e3),
            };
            let expected = clear_on_every_step(&plan, t_s, &known, 200.0, &goal);
            assert_eq!(plan_is_clear(&plan, t_s, &known, 200.0, 600.0, &goal), expected);
            // with no arrival in reach, the check runs to the plan's end
            let away = Goal { center_m: Vec2::new(1e7, 1e7), radius_m: 1e3 };
            let to_end = clear_on_every_step(&plan, t_s, &known, 200.0, &away);
            assert_eq!(plan_is_clear(&plan, t_s, &known, 200.0, 600.0, &away), to_end);
            if expected {
                clear += 1
            } else {
                blocked += 1
            }
            if expected && !to_end {
                cut += 1;
            }
        }
        // both answers occur, and the arrival circle changes some, so the agreement says
        // something
        assert!(clear > 40 && blocked > 40, "clear {clear}, blocked {blocked}");
        assert!(cut > 5, "the arrival circle ends the check early in {cut} cases");
    }

    #[test]
    fn quiet_ticks_stop_at_every_event() {
        // 20 km east at 25 m/s from t = 0, into an arrival circle of 1 km around the end
        let plan = [TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(20_000.0, 0.0)), 0.0, 800.0)];
        let goal = Goal { center_m: Vec2::new(20_000.0, 0.0), radius_m: 1_000.0 };
        let dt = 0.1;
        let quiet = |k: u64, replan_at: Option<f64>, max_ticks: u64| {
            let p = plan_position(&plan, k as f64 * dt).map(|(p, _)| p).unwrap_or_default();
            quiet_ticks(&plan, &goal, p, k, dt, replan_at, max_ticks, 25.0)
        };
        let far = 1_000_000;
        // the loop replans at the first tick k with k·dt + dt > 40 − 1e-9, k = 399
        assert_eq!(quiet(300, Some(40.0), far), 99);
        // no replanning time: replan at once
        assert_eq!(quiet(300, None, far), 1);
        // the wall-clock check every WALL_CHECK_TICKS ticks
        assert_eq!(quiet(300, Some(1e6), far), 2 * WALL_CHECK_TICKS - 300);
        // the mission-time limit: land on the last tick before it
        assert_eq!(quiet(300, Some(1e6), 350), 49);
        // the arrival circle, 250 m ahead at tick 7500: land within a tick's flight (at the
        // bounding speed) of where the circle could first be reached
        let k = 7_500;
        let steps = quiet(k, Some(1e6), far);
        assert!(k + steps < (k / WALL_CHECK_TICKS + 1) * WALL_CHECK_TICKS, "setup: the wall check comes later");
        let p = plan_position(&plan, k as f64 * dt).expect("inside the plan").0;
        let speed = 25.0 * 1.01 + 0.1;
        let left = goal.signed_distance_m(p) - 1.01 * speed * (steps as f64 * dt) - 1.0;
        assert!(left > 0.0 && left <= 1.01 * speed * dt + 1e-9, "{steps} ticks leave {left} m");
    }
}
