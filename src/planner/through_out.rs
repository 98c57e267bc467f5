//! The paper's Through-out method: receding-horizon Bézier SQP that crosses threats at the
//! least cost when it must, guided by the global route.
//!
//! Each horizon plans `N` (default 3) C1 quadratic Bézier segments from the present state
//! (the paper's nine points P0…P8), solves the program of [`crate::objective`] by SQP from
//! several starts (the previous plan, the route ahead, straight on), flies the first segment
//! and replans. The cost-to-go at the horizon's end is the remaining cost along the global
//! route ([`super::global`]); with `global_guidance = false` it is the straight distance to
//! the arrival circle, as in the paper.

use super::global::{self, Route, RouteProblem};
use super::horizon;
use super::vertical::Altitude;
use crate::geometry::{Aabb, TimedBezier, Vec2, Vec3, position_on};
use crate::objective::chain::ChainFrame;
use crate::objective::terms::ChordCost;
use crate::objective::{Avoidance, HorizonSettings, HorizonSpec, PredictedMover, Terminal, Terminal3, side, turn};
use crate::planner::{HorizonPlan, Pilot};
use crate::scenario::{Goal, Scenario};
use crate::solver::SolverSettings;
use crate::threat::velocity_obstacle::{AbsoluteCone, closest_approach, risk};
use crate::threat::{MovingState, ThreatField};
use crate::vehicle::VehicleState;
use std::collections::BTreeMap;
use std::time::Instant;

/// Chords per segment for the exact cost.
const CHORDS: usize = 16;
/// Clearance samples per segment: about 20 s apart on a stretched 600 s segment, where the
/// clearance between samples can dip by some 15 m (covered by [`SAMPLING_ALLOWANCE_M`]).
const MOVER_SAMPLES: usize = 32;
/// Keep-out sample points per segment: the closest approaches the samples could miss are
/// sampled too, so a few are enough.
const KEEP_OUT_SAMPLES: usize = 8;
/// Length of the previous plan's straight extension, in nominal segments, where a whole
/// segment straight on would enter a threat (see `ThroughOut::plan`). Over 60 perturbed starts
/// each: static-1 1907 -> 1489 evaluations, cost 238.80 -> 238.53 (worst 242.0 -> 239.0);
/// mixed-1 2554 -> 2030; static-2 898 -> 949, cost 225.31 -> 225.15 (worst 235.1 -> 229.7).
/// Over 200 random scenes: p90 flown/optimum 1.0017 -> 1.0013, 3 % more evaluations.
const BLOCKED_EXTENSION: f64 = 0.3;
/// Evaluation budget of a solve while the route is being tracked, which then starts from the
/// tracked route alone (see `ThroughOut::plan`): over 200 random scenes a 60-evaluation budget
/// there saves 12 % of all evaluations, and the single start 5 % more; on the static presets
/// no solve beyond that budget, or from another start, ever beat the tracked route.
const TRACKING_EVALUATIONS: usize = 60;

/// Stopping tolerances of a horizon where altitude is planned and no moving threat is known,
/// or where every known moving threat holds its velocity: a relative change of the
/// objective, and a change of every scaled variable (0.5 m in the plane, 8 cm in altitude and
/// 15 ms in time at a nominal segment of 150 s). At the plane's tolerances (`1e-7`, `1e-5`),
/// a solve resting on an active row (a volume's floor, the ground, the edge of a moving
/// threat's clearance) crept on to its budget in steps far finer than the next replanning
/// resolves (the `slsqp` crate stops on its tolerances only at a point meeting every row
/// exactly). Among threats that manoeuvre the plane's tolerances stay: with these there too,
/// over 64 random-manoeuvre runs of `terrain-movers`, loops rose from 1 to 5 and the 90th
/// percentile of the avoidance's extra length from 7.4 to 9.2 km (see `docs/performance.md`).
const FTOL_REL_3D: f64 = 1e-5;
/// See [`FTOL_REL_3D`].
const XTOL_ABS_3D: f64 = 1e-4;
/// Extra clearance that covers the dip of the path between clearance samples, m.
const SAMPLING_ALLOWANCE_M: f64 = 30.0;
/// Clearance kept from static threats the route does not cross, m.
const KEEP_OUT_CLEARANCE_M: f64 = 30.0;
/// Growth of the required clearance with prediction time, m/s: an allowance for threats that
/// manoeuvre away from their constant-velocity prediction.
const CLEARANCE_GROWTH_MPS: f64 = 1.0;
/// Largest such allowance, m.
const CLEARANCE_GROWTH_CAP_M: f64 = 1_500.0;
/// A moving threat whose velocity the horizons have seen unchanged (within
/// [`STEADY_TOLERANCE_MPS`]) for this long is predicted without the manoeuvre allowance, s.
const STEADY_AFTER_S: f64 = 10.0;
/// How long past [`STEADY_AFTER_S`] a threat just sighted is looked at again, s: the loop
/// replans at the tick before a requested time, which must already see the threat steady.
const LOOK_AGAIN_MARGIN_S: f64 = 0.5;
/// Change of a moving threat's velocity between two observations under which it counts as
/// held, m/s.
const STEADY_TOLERANCE_MPS: f64 = 0.05;
/// Weight of time lost against the cruise speed while a known moving threat within the
/// horizon's reach may manoeuvre, or the flight is over [`WAIT_BUDGET_S`] late (a second lost costs a second of cruise). Without
/// moving threats time does not enter the mission cost and the planner cruises.
const SLOWDOWN_WEIGHT: f64 = 1.0;
/// Time the flight may lose against its route at the cruise speed for free while every known
/// moving threat holds its velocity, s: within it, waiting for a threat to pass costs
/// nothing (distance is what a mission pays); beyond it, time lost costs as
/// [`SLOWDOWN_WEIGHT`] says, so that a UAV boxed in by converging threats does not loiter.
const WAIT_BUDGET_S: f64 = 300.0;
/// Below this much more than the wanted clearance, a threat counts as on top of the UAV: the
/// requirement shrinks to what is left and escape starts are added, m.
const ESCAPE_BAND_M: f64 = 300.0;
/// Slack on the clearance left when escaping, m.
const ESCAPE_SLACK_M: f64 = 100.0;
/// How far inside a moving threat's clearance the plan being flown may come, as the threat
/// is predicted now, before the horizon counts it as escaping, m (rounding and the plan's
/// sampling).
const KEPT_TOLERANCE_M: f64 = 1.0;
/// How far off its route the UAV may be while moving threats are known, in a flat scene
/// without static threats, before a new route is searched from where it is, m: the cost-to-go's
/// window reaches a few segments ahead, so the old route draws the UAV back to itself there,
/// where flying on to the arrival circle from where a dodge left it is shorter.
const OFF_ROUTE_DODGING_M: f64 = 2_000.0;
/// How much nearer than the clearance plus [`TIMED_ROOM_M`] the rest of a route may come to a
/// moving threat as predicted, one it was already found clear of, before a timed route
/// replaces it, m: the flight deviates from a route by some hundreds of metres, and a route
/// replaced at every such deviation would swap sides.
const TIMED_KEPT_SLACK_M: f64 = 300.0;
/// Clearance beyond the horizons' own that a timed route leaves each moving threat as
/// predicted, m: room for the horizons to fly its corners and speed changes without pressing
/// on their rows. A route at the bare clearance near the arrival circle led the horizons off
/// it, round a threat the long way (one random scene 11.5 km extra); over 20 sets of 200
/// random scenes 100 m gave the least worst scene with every 90th percentile under 1 km (150
/// and 200 m: two sets' 90th percentiles over 1 km).
const TIMED_ROOM_M: f64 = 100.0;
/// Weight of the cruise-speed preference along a timed route, as a share of a nominal
/// segment's length (0.04 elsewhere): the route's way past the threats holds only at its
/// speed.
const TIMED_SPEED_PREFERENCE: f64 = 0.5;
/// Share of the speed band a timed route keeps from either end of it: the horizons fly
/// turns and speed changes within the band, and cannot keep its ends on average.
const TIMED_SPEED_MARGIN: f64 = 0.05;
/// The clearance the horizons ask of a moving threat's centre, m: its radius, the safety
/// margin, and the dip of the path between the rows' samples.
fn wanted_clearance_m(m: &MovingState, safety_margin_m: f64) -> f64 {
    m.radius_m + safety_margin_m + SAMPLING_ALLOWANCE_M
}

/// Time step of [`least_distance_along`], s.
const KEPT_STEP_S: f64 = 1.0;
/// Most moving threats a horizon's program keeps clear of by constraint: those that can come
/// nearest soonest (the least time the gap to each can close in at the highest closing
/// speed). Each costs one row per segment, and SQP's subproblem grows with the rows: with
/// 10 000 threats in sensing range, one horizon took two minutes. The others are no nearer
/// than these by that bound; the loop's clearance check replans as they come closer, and
/// its separation check records any collision whatever the planner saw.
pub const MAX_MOVER_ROWS: usize = 24;
/// Most threats on a collision course a horizon adds dodging starts for (two each), the
/// soonest closest approaches first.
const MAX_DODGED: usize = 4;

/// Longest segment time while an encounter lies ahead, in nominal segment times.
const MAX_TIME_STRETCH: f64 = 4.0;

/// Most points of the densified route: the spacing is half a nominal segment, but never so
/// fine that a route gets more points than this, so the work per horizon (which scans the
/// points) is bounded by the scene, not by how short the segments are. The presets use
/// well under a hundred.
const MAX_GUIDANCE_POINTS: usize = 4_096;

/// The route with its cost-to-go, densified for the terminal cost.
#[derive(Debug, Clone)]
struct Guidance {
    route: Route,
    points: Vec<Vec2>,
    s_m: Vec<f64>,
    remaining_m: Vec<f64>,
    /// Altitude of each point, where altitude is planned (its remaining cost is then 3-D).
    z_m: Option<Vec<f64>>,
}

impl Guidance {
    fn new(route: Route, field: &ThreatField, exposure_weight: f64, spacing_m: f64) -> Self {
        let spacing_m = spacing_m.max(route.length_m / MAX_GUIDANCE_POINTS as f64);
        let points = route.densified(spacing_m);
        let mut s_m = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                acc += points[i - 1].distance(*p);
            }
            s_m.push(acc);
        }
        // exact remaining cost, the same measure the horizons use
        let mut remaining_m = vec![0.0; points.len()];
        for i in (0..points.len().saturating_sub(1)).rev() {
            remaining_m[i] = remaining_m[i + 1] + field.segment_cost_m(points[i], points[i + 1], exposure_weight);
        }
        Self { route, points, s_m, remaining_m, z_m: None }
    }

    /// The altitude the route flies at `p` (projected onto it from `from_s_m` on).
    fn altitude_near(&self, p: Vec2, from_s_m: f64) -> Option<f64> {
        let z = self.z_m.as_ref()?;
        let s = self.route.project(p, from_s_m);
        let k = self.s_m.partition_point(|v| *v < s).min(z.len().saturating_sub(1));
        if k == 0 {
            return z.first().copied();
        }
        let (s0, s1) = (self.s_m[k - 1], self.s_m[k]);
        let f = if s1 > s0 { ((s - s0) / (s1 - s0)).clamp(0.0, 1.0) } else { 1.0 };
        Some(z[k - 1] + f * (z[k] - z[k - 1]))
    }
}

/// Segment ends and durations of a flyable turn by `turn_rad` (positive to the left) on
/// arcs of `radius_m` at the present speed, split over the first segments so that no
/// segment turns more than 60°, the rest straight on for `t_nom` each.
fn turn_start(state: VehicleState, turn_rad: f64, radius_m: f64, t_nom: f64, n: usize) -> (Vec<Vec2>, Vec<f64>) {
    let v = state.speed_mps().max(1.0);
    let arcs = ((turn_rad.abs() / 60f64.to_radians()).ceil() as usize).clamp(1, n);
    let step = turn_rad / arcs as f64;
    let mut p = state.position_m;
    let mut heading = state.velocity_mps.normalize_or(Vec2::X);
    let (mut ends, mut durs) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        if k < arcs {
            // a quadratic Bézier on the arc's tangents: its control point is R·tan(θ/2) ahead
            let leg = radius_m * (0.5 * step.abs()).tan();
            let corner = p + leg * heading;
            heading = crate::geometry::rotate(heading, step);
            p = corner + leg * heading;
            durs.push((2.0 * leg / v).max(5.0));
        } else {
            p += t_nom * v * heading;
            durs.push(t_nom);
        }
        ends.push(p);
    }
    (ends, durs)
}

/// Whether `chain` starts with `state`'s velocity, joins C1 and keeps the vehicle's limits.
fn flyable(chain: &[TimedBezier], state: VehicleState, l: &crate::vehicle::VehicleLimits) -> bool {
    const TOL_MPS: f64 = 1e-6;
    let Some(first) = chain.first() else { return false };
    if (first.velocity(0.0) - state.velocity_mps).length() > TOL_MPS || first.curve.p0.distance(state.position_m) > 1e-6
    {
        return false;
    }
    let joins_ok = chain.windows(2).all(|w| {
        let (dv, dp) = w[0].join_error(&w[1]);
        dv <= TOL_MPS && dp <= 1e-6
    });
    let slack = 1e-6;
    joins_ok
        && chain.iter().all(|sg| {
            let (m, u) = sg.curve.min_deriv_sq();
            sg.duration_s > 0.0
                && m.sqrt() / sg.duration_s >= l.speed_min_mps - slack
                && sg.speed(0.0).max(sg.speed(1.0)) <= l.speed_max_mps + slack
                && sg.acceleration().length() <= l.accel_magnitude_max_mps2() + slack
                && sg.lateral_accel(u).abs() <= l.lateral_accel_max_mps2() + slack
                && sg.tangential_accel(1.0) <= l.accel_max_mps2 + slack
                && sg.tangential_accel(0.0) >= l.accel_min_mps2 - slack
        })
}

/// Mission cost of flying `chain` until `until_s` (or into the arrival circle), plus the
/// cost-to-go from where it stops, m.
fn cost_to_go(cost: &ChordCost, terminal: &Terminal, chain: &[TimedBezier], until_s: f64) -> f64 {
    let mut total = 0.0;
    let mut end = None;
    for sg in chain {
        if sg.t0_s >= until_s {
            break;
        }
        let piece = if sg.t1_s() > until_s { sg.split_at_time(until_s).0 } else { *sg };
        let c = cost.bezier(&piece.curve, CHORDS, None);
        total += c.cost_m;
        if c.arrived {
            return total;
        }
        end = Some(piece.curve.p2);
    }
    end.map_or(f64::INFINITY, |p| total + terminal.eval(cost, p, None))
}

/// Below this angle between the heading and the route ahead, the tracker flies straight on, rad.
const STRAIGHT_ON_RAD: f64 = 1e-3;
/// A tracked route must beat the SQP plan by this much, plus [`TRACK_PREFERENCE_RATIO`] of
/// its cost, to be flown instead, m.
const TRACK_PREFERENCE_M: f64 = 0.0;
/// See [`TRACK_PREFERENCE_M`].
const TRACK_PREFERENCE_RATIO: f64 = 0.0;

/// Where `plan` (non-empty) puts the UAV `k·step_s` after `t_s`, for `k = 1..=count`; past
/// its end, straight on at its final velocity.
fn positions_along(plan: &[TimedBezier], t_s: f64, step_s: f64, count: usize) -> Vec<Vec2> {
    (1..=count).map(|k| position_on(plan, t_s + k as f64 * step_s)).collect()
}

/// The least distance, m, between the plan `plan` flown from `t_s` on and the centre of the
/// moving threat `m` predicted at constant velocity, at steps of [`KEPT_STEP_S`] (between
/// steps the distance can dip by well under a metre at the threats' sizes), up to the first
/// step inside the arrival circle `goal` (the mission ends there, and the clearance rows ask
/// nothing past it); `None` when the plan ends before `t_s`.
fn least_distance_along(plan: &[TimedBezier], t_s: f64, m: &MovingState, goal: &Goal) -> Option<f64> {
    let end_s = plan.last()?.t1_s();
    if end_s < t_s {
        return None;
    }
    let steps = ((end_s - t_s) / KEPT_STEP_S).ceil() as usize;
    let mut least = f64::INFINITY;
    for k in 0..=steps {
        let t = (t_s + k as f64 * KEPT_STEP_S).min(end_s);
        let Some(sg) = plan.iter().find(|sg| t <= sg.t1_s()) else { continue };
        let p = sg.position_at(t);
        least = least.min(p.distance(m.predict(t - t_s)));
        if goal.contains(p) {
            break;
        }
    }
    least.is_finite().then_some(least)
}

/// `count` points spaced `step_m` apart along a polyline from its first point (the last
/// point repeats past the end).
fn along_polyline(points: &[Vec2], step_m: f64, count: usize) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(count);
    let mut want = step_m;
    let mut walked = 0.0;
    for w in points.windows(2) {
        let l = w[0].distance(w[1]);
        while out.len() < count && walked + l >= want {
            out.push(w[0].lerp(w[1], (want - walked) / l.max(1e-9)));
            want += step_m;
        }
        walked += l;
    }
    while out.len() < count {
        out.push(*points.last().unwrap_or(&Vec2::ZERO));
    }
    out
}

/// When to replan a static scene's SQP plan, if not at the end of its first segment: after a
/// nominal segment time, but never past the end of the next-to-last segment nor past half the
/// plan.
///
/// Where a corner lies ahead, SQP leaves the turn to the cost-to-go, whose route turns
/// sharply for free: the horizon's end parks at the corner and the segments before it shrink,
/// down to seconds, and replanning at the end of each first segment re-solves nearly the same
/// program every few seconds. Flying on for up to a nominal segment keeps the replanning
/// rate the paper's; the half of the plan left keeps the next horizon room to turn (flying
/// all but the last few seconds of a plan parked at a corner leaves none).
fn hold_until(plan: &[TimedBezier], t_s: f64, t_nom: f64) -> Option<f64> {
    let first_end = plan.first()?.t1_s();
    let plan_end = plan.last()?.t1_s();
    let next_to_last_end = plan[plan.len().saturating_sub(2)].t1_s();
    let hold = (t_s + t_nom).min(next_to_last_end).min(t_s + 0.5 * (plan_end - t_s));
    (hold > first_end + 1e-6).then_some(hold)
}

fn local_cost(field: &ThreatField, scenario: &Scenario, region: Aabb) -> ChordCost {
    let mut near = Vec::new();
    field.near(&region, &mut near);
    ChordCost::new(
        near.into_iter().map(|k| field.shape(k).clone()).collect(),
        scenario.planner.exposure_weight,
        scenario.goal,
    )
}

/// The shape of one horizon's chain, shared by its start generators.
struct HorizonShape<'a> {
    /// The chain's encoding frame.
    frame: &'a ChainFrame,
    /// Nominal segment time, s.
    t_nom: f64,
    /// Nominal segment length, m.
    len: f64,
    /// Least and largest segment durations, s.
    dur_bounds: (f64, f64),
}

/// The Through-out planner as a closed-loop pilot.
#[derive(Debug)]
pub struct ThroughOut<'a> {
    scenario: &'a Scenario,
    field: ThreatField,
    guidance: Option<Guidance>,
    progress_s: f64,
    notes: Vec<String>,
    segment_length_m: f64,
    solver: SolverSettings,
    deadline: Option<Instant>,
    /// Whether the last plan was the tracked route rather than an SQP solution.
    tracked_last: bool,
    /// Where altitude is planned.
    altitude: Option<Altitude>,
    /// The start altitude of the global route's altitude profile while it is still to be
    /// found: the first horizon finds it, so that a pilot built for its route's cost alone
    /// (as the full-column comparison builds one) never pays for it.
    profile_from_m: Option<f64>,
    /// What the horizons have seen of each moving threat, by its id.
    sightings: BTreeMap<usize, Sighting>,
    /// How late the flight is against the cruise speed along its routes, s.
    delay: Delay,
    /// The last plan returned, which the flight follows until the next horizon.
    flying: Vec<TimedBezier>,
    /// The tangents of the flight's last [`turn::LOOP_WINDOW_S`] ([`turn::tangents`]).
    turns: Vec<(f64, Vec2)>,
    /// The present route's speed and threats where it is a timed route past moving threats
    /// ([`global::timed`]).
    timed: Option<Timed>,
}

/// A timed route in force.
#[derive(Debug, Clone, PartialEq)]
struct Timed {
    /// Its speed, which the horizons cruise at, m/s.
    speed_mps: f64,
    /// The moving threats it has been found to leave [`TIMED_ROOM_M`] beyond their clearance
    /// (when it was chosen, or when it was last kept), by id.
    against: Vec<usize>,
}

/// How late the flight is against flying its global route at the cruise speed: the time
/// between two horizons less the route progress made, at the cruise speed, summed (a new
/// route starts a new stretch; the time up to it counts as no progress lost).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Delay {
    /// Seconds lost so far.
    lost_s: f64,
    /// The last horizon's time, route serial and position along that route (s, m).
    last: Option<(f64, u32, f64)>,
    /// Serial of the present route (each reroute counts one up).
    route_serial: u32,
}

impl Delay {
    /// Takes in a horizon at `t_s`, `s_m` along the present route, and returns the seconds lost.
    fn update(&mut self, t_s: f64, s_m: Option<f64>, cruise_mps: f64) -> f64 {
        if let Some(s_m) = s_m {
            if let Some((t0, serial, s0)) = self.last {
                if serial == self.route_serial {
                    self.lost_s += (t_s - t0) - (s_m - s0) / cruise_mps;
                }
            }
            self.last = Some((t_s, self.route_serial, s_m));
        }
        self.lost_s.max(0.0)
    }
}

/// What the horizons have seen of one moving threat: the velocity it has held, and since
/// when.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sighting {
    /// The velocity first seen in the present stretch, m/s.
    velocity_mps: Vec2,
    /// When the present stretch began, s.
    since_s: f64,
    /// When the threat was first seen, s.
    first_s: f64,
}

impl Sighting {
    /// Whether `velocity_mps` ends the present stretch. Each sighting is compared with the
    /// first of the stretch, not the last one, so that a slow turn seen at replans seconds
    /// apart still ends it.
    fn turned(&self, velocity_mps: Vec2) -> bool {
        self.velocity_mps.distance(velocity_mps) > STEADY_TOLERANCE_MPS
    }

    /// How long the threat, seen at `t_s` with `velocity_mps`, has held its velocity, s,
    /// without taking the sighting in.
    fn held_s(&self, velocity_mps: Vec2, t_s: f64) -> f64 {
        if self.turned(velocity_mps) { 0.0 } else { t_s - self.since_s }
    }

    /// Takes in the threat's velocity seen at `t_s`, and returns how long it has held its
    /// velocity, s.
    fn observe(&mut self, velocity_mps: Vec2, t_s: f64) -> f64 {
        if self.turned(velocity_mps) {
            *self = Sighting { velocity_mps, since_s: t_s, ..*self };
        }
        t_s - self.since_s
    }
}

impl<'a> ThroughOut<'a> {
    /// Prepares the planner: static threat field and, unless disabled, the global route.
    #[must_use]
    pub fn new(scenario: &'a Scenario) -> Self {
        Self::with_deadline(scenario, None)
    }

    /// As [`ThroughOut::new`], with a wall-time deadline: each global route search (the first
    /// one and any reroute) may take half the time left to it, and a search that does not
    /// finish in time leaves the horizons without guidance, flying by the straight distance
    /// to the arrival circle; no horizon solve runs past it.
    #[must_use]
    pub fn with_deadline(scenario: &'a Scenario, deadline: Option<Instant>) -> Self {
        // with altitude planned, every footprint (radars as their range) gives graph nodes
        let altitude = Altitude::new(scenario);
        let field = if altitude.is_some() { scenario.column_field() } else { scenario.static_field() };
        let p = &scenario.planner;
        let segment_length_m = p.cruise_speed_mps * p.segment_time_s;
        let mut notes = Vec::new();
        let inside: Vec<usize> = (0..field.len())
            .filter(|&k| field.shape(k).contains(scenario.start.position_m))
            .map(|k| field.id(k))
            .collect();
        if !inside.is_empty() {
            notes.push(format!(
                "the start lies inside threat{} {}; the planner leaves by the cheapest way",
                if inside.len() > 1 { "s" } else { "" },
                inside.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
            ));
        }
        let mut me = Self {
            scenario,
            field,
            guidance: None,
            progress_s: 0.0,
            notes,
            segment_length_m,
            solver: SolverSettings { max_evaluations: 120, ftol_rel: 1e-7, xtol_abs: 1e-5 },
            deadline,
            tracked_last: false,
            altitude,
            profile_from_m: None,
            sightings: BTreeMap::new(),
            delay: Delay::default(),
            flying: Vec::new(),
            turns: Vec::new(),
            timed: None,
        };
        // from inside the arrival circle there is nothing to plan (and no route to search)
        if scenario.goal.contains(scenario.start.position_m) {
            me.notes.push("the start lies inside the arrival circle: the mission is complete before it starts".into());
        } else if p.global_guidance {
            // the altitude profile waits for the first horizon
            me.reroute(scenario.start.position_m, scenario.start.altitude_m, false);
        }
        me
    }

    /// The route currently guiding the horizons.
    #[must_use]
    pub fn route(&self) -> Option<&Route> {
        self.guidance.as_ref().map(|g| &g.route)
    }

    /// Remarks for the summary.
    #[must_use]
    pub fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// The previous plan as a start, minus the sliver of its first segment left before the
    /// next tick; a tracked route is sampled at nominal segment times instead: its legs run
    /// for tens of minutes, and clamping their durations would leave ends tens of kilometres
    /// beyond what the durations can fly.
    fn previous_start(
        &self,
        h: &HorizonShape<'_>,
        state: &VehicleState,
        t_s: f64,
        previous: &[TimedBezier],
    ) -> Option<Vec<f64>> {
        let n = h.frame.segments;
        let (t_nom, dur_bounds, p0) = (h.t_nom, h.dur_bounds, state.position_m);
        let kept: Vec<&TimedBezier> = previous.iter().filter(|sg| sg.duration_s >= dur_bounds.0).take(n).collect();
        if self.tracked_last && !previous.is_empty() {
            let ends = positions_along(previous, t_s, t_nom, n);
            return Some(h.frame.encode(&ends, &vec![t_nom; n]));
        }
        if kept.is_empty() {
            return None;
        }
        let mut ends: Vec<Vec2> = kept.iter().map(|sg| sg.curve.p2).collect();
        let mut durs: Vec<f64> = kept.iter().map(|sg| sg.duration_s.clamp(dur_bounds.0, dur_bounds.1)).collect();
        while ends.len() < n {
            let last = *ends.last().unwrap_or(&p0);
            let v = kept.last().map_or(state.velocity_mps, |sg| sg.velocity(1.0));
            // straight on for a nominal segment, or, where that would enter a threat (the
            // plan parked at a corner it has yet to turn), for a short stretch: a start deep
            // inside a threat to evade costs SQP dozens of evaluations to leave it
            let blocked = self.field.inside_length_m(last, last + t_nom * v) > 0.0;
            let ext = if blocked { (BLOCKED_EXTENSION * t_nom).max(dur_bounds.0) } else { t_nom };
            ends.push(last + ext * v);
            durs.push(ext);
        }
        Some(h.frame.encode(&ends, &durs))
    }

    /// Starts along the global route from `s_now` (the route's position at the UAV): the
    /// route ahead at nominal segments, and the rest of the route into the arrival circle
    /// when it is within reach (the chain spread evenly over it ends where the route enters
    /// the circle).
    fn route_starts(&self, h: &HorizonShape<'_>, s_now: Option<f64>) -> Vec<Vec<f64>> {
        let (Some(g), Some(s_now)) = (&self.guidance, s_now) else { return Vec::new() };
        let n = h.frame.segments;
        let cruise = self.scenario.planner.cruise_speed_mps;
        let mut out = Vec::new();
        let ends: Vec<Vec2> = (1..=n).map(|k| g.route.point_at(s_now + k as f64 * h.len)).collect();
        out.push(h.frame.encode(&ends, &vec![h.t_nom; n]));
        let rest = g.route.length_m - s_now;
        if rest > 0.0 && rest <= n as f64 * h.dur_bounds.1 * cruise {
            let step = rest / n as f64;
            let ends: Vec<Vec2> = (1..=n).map(|k| g.route.point_at(s_now + k as f64 * step)).collect();
            let dur = (step / cruise).clamp(h.dur_bounds.0, h.dur_bounds.1);
            out.push(h.frame.encode(&ends, &vec![dur; n]));
        }
        out
    }

    /// Flyable turns toward the route ahead (or the goal), and 30° either side of it: the
    /// previous plan can sit in a local optimum that heads the wrong way.
    fn turn_starts(&self, h: &HorizonShape<'_>, state: &VehicleState, s_now: Option<f64>) -> Vec<Vec<f64>> {
        let p0 = state.position_m;
        let aim = match (&self.guidance, s_now) {
            (Some(g), Some(s_now)) => g.route.point_at(s_now + 1.5 * h.len),
            _ => self.scenario.goal.center_m,
        };
        let v0 = state.velocity_mps;
        let to = aim - p0;
        let delta = v0.perp_dot(to).atan2(v0.dot(to));
        if delta.abs() <= 0.2 || to.length() <= 1.0 {
            return Vec::new();
        }
        let radius = 1.2 * self.scenario.vehicle.min_turn_radius_m(state.speed_mps());
        [0.0f64, 0.52, -0.52]
            .into_iter()
            .map(|extra| {
                let (ends, durs) = turn_start(*state, delta + extra, radius, h.t_nom, h.frame.segments);
                h.frame.encode(&ends, &durs)
            })
            .collect()
    }

    /// Dodging starts: pass each threat on a collision course on either side, the soonest
    /// few; with the shortest horizon that then reaches past the earliest such closest
    /// approach.
    fn dodge_starts(
        &self,
        h: &HorizonShape<'_>,
        state: &VehicleState,
        s_now: Option<f64>,
        known: &[MovingState],
    ) -> (Vec<Vec<f64>>, Option<f64>) {
        let p = &self.scenario.planner;
        let n = h.frame.segments;
        let (t_nom, len, p0) = (h.t_nom, h.len, state.position_m);
        let mut out = Vec::new();
        let mut min_total_s: Option<f64> = None;
        let mut on_course: Vec<(f64, &MovingState)> = known
            .iter()
            .filter_map(|m| {
                let r = m.radius_m + p.safety_margin_m + CLEARANCE_GROWTH_CAP_M;
                let (t_cpa, d_cpa) = closest_approach(p0, state.velocity_mps, m.position_m, m.velocity_mps);
                let horizon = n as f64 * t_nom;
                (d_cpa < r && t_cpa > 0.0 && t_cpa <= horizon).then_some((t_cpa, m))
            })
            .collect();
        if on_course.len() > MAX_DODGED {
            on_course.sort_by(|a, b| a.0.total_cmp(&b.0));
            on_course.truncate(MAX_DODGED);
        }
        for m in on_course.into_iter().map(|(_, m)| m) {
            let r = m.radius_m + p.safety_margin_m + CLEARANCE_GROWTH_CAP_M;
            let (t_cpa, _) = closest_approach(p0, state.velocity_mps, m.position_m, m.velocity_mps);
            let v_rel = state.velocity_mps - m.velocity_mps;
            let side = v_rel.perp().normalize_or_zero();
            let threat_then = m.predict(t_cpa);
            let after = match (&self.guidance, s_now) {
                (Some(g), Some(s_now)) => g.route.point_at(s_now + (t_cpa / t_nom + 1.5) * len),
                _ => p0 + (t_cpa + t_nom) * state.velocity_mps,
            };
            for sign in [1.0, -1.0] {
                let dodge = threat_then + sign * (r + 1_000.0) * side;
                let ends = along_polyline(&[p0, dodge, after], len, n);
                out.push(h.frame.encode(&ends, &vec![t_nom; n]));
            }
            let need = (t_cpa + 60.0).min(0.9 * n as f64 * h.dur_bounds.1);
            min_total_s = Some(min_total_s.map_or(need, |t: f64| t.min(need)));
        }
        (out, min_total_s)
    }

    /// A horizon's segment time: nominal, or longer while a moving threat's closest approach
    /// lies beyond the nominal horizon, so that the horizon sees the encounter and can dodge
    /// early and gently instead of late and hard.
    fn segment_time_s(&self, state: &VehicleState, known: &[MovingState]) -> f64 {
        let p = &self.scenario.planner;
        let n = p.horizon_segments;
        let mut t_nom = p.segment_time_s;
        for m in known {
            let r = m.radius_m + p.safety_margin_m;
            let (t_cpa, d_cpa) = closest_approach(state.position_m, state.velocity_mps, m.position_m, m.velocity_mps);
            if d_cpa < r + CLEARANCE_GROWTH_CAP_M + 2_000.0 {
                let need = (t_cpa + 0.5 * p.segment_time_s) / n as f64;
                t_nom = t_nom.max(need.min(MAX_TIME_STRETCH * p.segment_time_s));
            }
        }
        t_nom
    }

    /// Progress along the global route from `state`, for a horizon whose segments are `len`
    /// long; a new route when the UAV is far off it. Returns whether the UAV is far off a
    /// timed route (see [`ThroughOut::time_route`]), which is timed anew from where it is
    /// rather than replaced by the static route.
    fn follow_route(&mut self, state: &VehicleState, len: f64, dodging: bool) -> bool {
        let p0 = state.position_m;
        if let Some(g) = &self.guidance {
            let s_now = g.route.project(p0, (self.progress_s - len).max(0.0));
            let off = g.route.point_at(s_now).distance(p0);
            let far_m = if dodging { OFF_ROUTE_DODGING_M } else { (2.0 * len).max(3_000.0) };
            if off > far_m && dodging && self.timed.is_some() {
                return true;
            }
            if off > far_m {
                self.reroute(p0, state.altitude_m, true);
            } else {
                self.progress_s = self.progress_s.max(s_now);
            }
        }
        false
    }

    /// Among moving threats that all hold their velocity, in a flat scene without static
    /// threats: where the rest of the route, flown from here at its speed, would come
    /// within a threat's clearance plus [`TIMED_ROOM_M`] as predicted (less
    /// [`TIMED_KEPT_SLACK_M`] for the threats it was already found clear of), a timed route
    /// past all of them ([`global::timed`]) replaces it, and the horizons cruise at its
    /// speed. A route that stays clear is kept, so the way past a group is chosen once.
    fn time_route(&mut self, state: &VehicleState, t_s: f64, known: &[MovingState], retime: bool) {
        let s = self.scenario;
        let p = &s.planner;
        let steady = known
            .iter()
            .all(|m| self.sightings.get(&m.id).is_some_and(|k| k.held_s(m.velocity_mps, t_s) >= STEADY_AFTER_S));
        let p0 = state.position_m;
        let Some(g) = self.guidance.as_ref() else { return };
        if !steady {
            // a timed route stays while a threat turns, unless the UAV is far off it
            if retime {
                self.reroute(p0, state.altitude_m, true);
            }
            return;
        }
        let disc = |m: &MovingState, extra_m: f64| global::timed::Disc {
            center_m: m.position_m,
            velocity_mps: m.velocity_mps,
            clearance_m: wanted_clearance_m(m, p.safety_margin_m) + extra_m,
        };
        // the rest of the route: from here to the first vertex past the UAV's place on it
        let s_now = g.route.project(p0, self.progress_s);
        let mut rest = vec![p0];
        let mut along = 0.0;
        for w in g.route.points.windows(2) {
            along += w[0].distance(w[1]);
            if along > s_now {
                rest.push(w[1]);
            }
        }
        let speed = self.timed_speed_mps().unwrap_or(p.cruise_speed_mps);
        let l = &s.vehicle;
        let margin = TIMED_SPEED_MARGIN * (l.speed_max_mps - l.speed_min_mps);
        let band = (l.speed_min_mps + margin, l.speed_max_mps - margin);
        // the slack is for the flight's deviations from a way chosen with the room: a threat
        // seen since the way was chosen (or last kept) must leave the room too
        let slack = |m: &MovingState| {
            let newly = self.timed.as_ref().is_some_and(|t| !t.against.contains(&m.id));
            if newly { TIMED_ROOM_M } else { TIMED_ROOM_M - TIMED_KEPT_SLACK_M }
        };
        let kept: Vec<_> = known.iter().map(|m| disc(m, slack(m))).collect();
        // a horizon's first segment changes the speed over its nominal time
        let ramp_s = p.segment_time_s;
        let now = global::timed::Pace { start_mps: state.speed_mps(), ramp_s, speed_mps: speed };
        if !retime {
            if self.timed.is_none() {
                if global::timed::keeps_clear(&rest, now, &kept) {
                    return;
                }
            } else if let Some(v) = global::timed::clear_speed(&rest, band, now, &kept) {
                // the way past is kept; only the speed along it follows the flight
                self.timed = Some(Timed { speed_mps: v, against: known.iter().map(|m| m.id).collect() });
                return;
            }
        }
        let search = global::timed::TimedSearch {
            start_m: p0,
            heading: state.velocity_mps.normalize_or_zero(),
            turn_radius_m: l.min_turn_radius_m(state.speed_mps()),
            goal: s.goal,
            speed_mps: band,
            start_mps: state.speed_mps(),
            ramp_s,
            region: s.search_region(p0),
            fence: s.fence.as_ref(),
        };
        let wanted: Vec<_> = known.iter().map(|m| disc(m, TIMED_ROOM_M)).collect();
        let found = search.search(&wanted);
        let Some(timed) = found else {
            // a timed route that no longer keeps clear (or that the UAV is far off) gives way
            // to the static route from here
            if self.timed.is_some() {
                self.reroute(p0, state.altitude_m, true);
            }
            return;
        };
        let route = Route::new(&self.route_problem(p0), timed.points);
        self.guidance = Some(Guidance::new(route, &self.field, p.exposure_weight, 0.5 * self.segment_length_m));
        self.progress_s = 0.0;
        self.delay.route_serial += 1;
        self.timed = Some(Timed { speed_mps: timed.speed_mps, against: known.iter().map(|m| m.id).collect() });
    }

    /// The speed of the timed route in force, if any, m/s.
    fn timed_speed_mps(&self) -> Option<f64> {
        self.timed.as_ref().map(|t| t.speed_mps)
    }

    fn route_problem(&self, from: Vec2) -> RouteProblem<'_> {
        RouteProblem::for_scenario(self.scenario, &self.field, self.scenario.planner.exposure_weight, from)
    }

    /// The deadline of a route search from now: half the time left, so that a search that
    /// cannot finish (a polygon of thousands of vertices) leaves the horizons the other half
    /// to fly by instead of the whole budget spent before the first one.
    fn route_deadline(&self) -> Option<Instant> {
        let now = Instant::now();
        self.deadline.map(|d| now + d.saturating_duration_since(now) / 2)
    }

    /// A new global route from `from`; its altitude profile (from `from_altitude_m`, where
    /// altitude is planned) now, or at the next horizon unless `profile_now`.
    fn reroute(&mut self, from: Vec2, from_altitude_m: f64, profile_now: bool) {
        let problem = self.route_problem(from);
        match global::plan_route_until(&problem, self.route_deadline()) {
            Ok(route) => {
                let g = Guidance::new(
                    route,
                    &self.field,
                    self.scenario.planner.exposure_weight,
                    0.5 * self.segment_length_m,
                );
                self.guidance = Some(g);
                self.progress_s = 0.0;
                self.delay.route_serial += 1;
                self.profile_from_m = None;
                self.timed = None;
                if profile_now {
                    self.attach_profile(from_altitude_m);
                } else if self.altitude.is_some() {
                    self.profile_from_m = Some(from_altitude_m);
                }
            }
            Err(why) => {
                let note = match why {
                    global::SearchFailure::Unreachable if self.scenario.fence.is_some() => {
                        "no global route reaches the arrival circle inside the fence"
                    }
                    global::SearchFailure::Unreachable => "no global route reaches the arrival circle",
                    global::SearchFailure::OutOfTime => {
                        "the global route search ran out of planning time; no route guided the horizons"
                    }
                };
                if !self.notes.iter().any(|n| n == note) {
                    self.notes.push(note.into());
                }
                self.guidance = None;
            }
        }
    }

    /// Gives the guiding route its altitude profile from `from_altitude_m`, where altitude is
    /// planned.
    fn attach_profile(&mut self, from_altitude_m: f64) {
        let (Some(alt), Some(g)) = (&self.altitude, self.guidance.as_mut()) else { return };
        let (z, remaining, feasible) = alt.route_altitudes(&g.route, &g.points, from_altitude_m);
        g.z_m = Some(z);
        g.remaining_m = remaining;
        let note = "no altitude profile of the global route keeps within the climb limits over the ground; the horizons climb as they can";
        if !feasible && !self.notes.iter().any(|n| n == note) {
            self.notes.push(note.into());
        }
    }

    fn terminal(&self, guide: Option<&Guidance>, p0: Vec2, len: f64) -> Terminal {
        let goal = self.scenario.goal;
        let Some(g) = guide else {
            return Terminal::GoalDistance { center_m: goal.center_m, radius_m: goal.radius_m };
        };
        let (window, direct) = self.window(g, p0, len);
        let points = window.iter().map(|&i| g.points[i]).collect();
        let remaining_m = window.iter().map(|&i| g.remaining_m[i]).collect();
        Terminal::Route { points, remaining_m, direct }
    }

    /// The route points of the cost-to-go window ahead of `p0` (at least the last one), and
    /// whether the window reaches the route's end.
    fn window(&self, g: &Guidance, p0: Vec2, len: f64) -> (Vec<usize>, bool) {
        let n = self.scenario.planner.horizon_segments as f64;
        let s_now = g.route.project(p0, (self.progress_s - self.segment_length_m).max(0.0));
        let s_end = s_now + (n + 2.0) * len;
        let mut window: Vec<usize> = (0..g.s_m.len()).filter(|&i| g.s_m[i] > s_now && g.s_m[i] <= s_end).collect();
        let last = g.points.len().saturating_sub(1);
        let direct = window.is_empty() || g.s_m.get(last).is_some_and(|s| *s <= s_end);
        if window.is_empty() && !g.points.is_empty() {
            window.push(last);
        }
        (window, direct)
    }

    /// The 3-D cost-to-go over the same window (straight at the present altitude to the
    /// arrival circle without a route).
    fn terminal3(&self, guide: Option<&Guidance>, p0: Vec2, z0: f64, len: f64) -> Terminal3 {
        let Some((g, z)) = guide.and_then(|g| g.z_m.as_ref().map(|z| (g, z))) else {
            return Terminal3 {
                points: Vec::new(),
                remaining_m: Vec::new(),
                direct: true,
                ground_top_m: f64::INFINITY,
            };
        };
        let _ = z0;
        let (window, direct) = self.window(g, p0, len);
        let points = window.iter().map(|&i| Vec3::new(g.points[i].x, g.points[i].y, z[i])).collect();
        let remaining_m = window.iter().map(|&i| g.remaining_m[i]).collect();
        Terminal3 { points, remaining_m, direct, ground_top_m: f64::INFINITY }
    }
}

impl ThroughOut<'_> {
    /// The route ahead flown from `state`: a turn from the present heading onto the route,
    /// then the route's legs with their corners rounded at a flyable radius.
    fn track_route(&self, state: VehicleState, t_s: f64) -> Option<Vec<TimedBezier>> {
        use crate::trajectory::smooth::{EndRule, Flight, StartTurn, build, start_turn};
        let g = self.guidance.as_ref()?;
        let l = &self.scenario.vehicle;
        let p0 = state.position_m;
        let dir = state.velocity_mps.normalize_or_zero();
        if dir == Vec2::ZERO {
            return None;
        }
        let speed = state.speed_mps();
        let cruise = self.scenario.planner.cruise_speed_mps;
        let radius = 1.15 * l.min_turn_radius_m(speed.max(cruise));
        let s_now = g.route.project(p0, (self.progress_s - self.segment_length_m).max(0.0));
        // no speed ramp for a small difference: a ramp of a few millimetres makes a sliver
        // of a segment whose velocity is all rounding
        let cruise = if (cruise - speed).abs() < 0.5 { speed } else { cruise };
        let flight = Flight {
            start_speed_mps: speed,
            cruise_speed_mps: cruise,
            speed_min_mps: l.speed_min_mps,
            radius_m: radius,
            ramp_accel_mps2: 0.5 * l.accel_max_mps2.min(-l.accel_min_mps2).max(0.1),
        };
        for lead in [3.0, 6.0, 12.0] {
            let s_target = s_now + lead * radius + g.route.point_at(s_now).distance(p0);
            if s_target >= g.route.length_m {
                break;
            }
            let target = g.route.point_at(s_target);
            let side = if dir.perp_dot(target - p0) >= 0.0 { 1.0 } else { -1.0 };
            let to = target - p0;
            let off_heading = dir.perp_dot(to).atan2(dir.dot(to)).abs();
            let (turn, first) = if off_heading < STRAIGHT_ON_RAD {
                // Already heading for the route (flying the previous track): no turn, and the
                // first leg exactly along the heading, so the join stays exactly C1 instead of
                // through a sliver of an arc.
                let straight_on = StartTurn { center: p0, side, swept_rad: 0.0, exit: p0 };
                (straight_on, p0 + to.length() * dir)
            } else {
                let Some(turn) = start_turn(p0, dir, radius, side, target) else { continue };
                (turn, target)
            };
            let mut legs = vec![turn.exit, first];
            let mut acc = 0.0;
            for w in g.route.points.windows(2) {
                acc += w[0].distance(w[1]);
                if acc > s_target + 1.0 {
                    legs.push(w[1]);
                }
            }
            // Shift every corner outward by the depth its fillet cuts, so the rounded path
            // passes through the route's corners instead of inside them: where the route
            // hugs a threat, the threat is on the inside of the turn.
            // (not the first target: the start turn leaves on the tangent through it)
            let mut shifted = legs.clone();
            for i in 2..legs.len().saturating_sub(1) {
                let d_in = (legs[i] - legs[i - 1]).normalize_or_zero();
                let d_out = (legs[i + 1] - legs[i]).normalize_or_zero();
                let theta = d_in.perp_dot(d_out).atan2(d_in.dot(d_out)).abs();
                let inward = (d_out - d_in).normalize_or_zero();
                let cut = radius * (1.0 / (0.5 * theta).cos().max(0.05) - 1.0);
                // only where the legs are long enough for the shift to keep their fillets
                let room = legs[i].distance(legs[i - 1]).min(legs[i].distance(legs[i + 1]));
                if room > 10.0 * (cut + radius * (0.5 * theta).tan()) {
                    shifted[i] = legs[i] - cut * inward;
                }
            }
            if let Some(chain) = build(p0, &turn, &shifted, flight, EndRule::Extend) {
                let chain: Vec<TimedBezier> =
                    chain.into_iter().map(|sg| TimedBezier::new(sg.curve, sg.t0_s + t_s, sg.duration_s)).collect();
                if flyable(&chain, state, l) {
                    return Some(chain);
                }
            }
        }
        None
    }

    /// Static threats near `region` that the route ahead does not cross and that do not
    /// contain `p0`: the horizon evades them by constraint (eq. 9, `d > r`).
    fn keep_out(&self, p0: Vec2, region: Aabb, len: f64) -> Vec<crate::threat::Shape> {
        let Some(g) = &self.guidance else {
            return Vec::new();
        };
        let n = self.scenario.planner.horizon_segments as f64;
        let s_now = g.route.project(p0, (self.progress_s - self.segment_length_m).max(0.0));
        let s_end = s_now + (n + 3.0) * len;
        let mut window = vec![g.route.point_at(s_now)];
        for (i, sv) in g.s_m.iter().enumerate() {
            if *sv > s_now && *sv <= s_end {
                window.push(g.points[i]);
            }
        }
        window.push(g.route.point_at(s_end));
        let mut near = Vec::new();
        self.field.near(&region, &mut near);
        near.into_iter()
            .map(|k| self.field.shape(k))
            .filter(|shape| !shape.contains(p0) && window.windows(2).all(|w| shape.inside_length_m(w[0], w[1]) <= 0.0))
            .cloned()
            .collect()
    }
}

impl Pilot for ThroughOut<'_> {
    fn plan(&mut self, state: VehicleState, t_s: f64, known: &[MovingState], previous: &[TimedBezier]) -> HorizonPlan {
        // the flight since the last horizon is the last plan up to now
        let from_s = self.turns.last().map_or(f64::NEG_INFINITY, |&(t, _)| t + turn::TURN_STEP_S);
        let first_s = self.flying.first().map_or(t_s, |sg| sg.t0_s).max(from_s);
        self.turns.extend(turn::tangents(&self.flying, first_s, t_s));
        self.turns.retain(|&(t, _)| t >= t_s - turn::LOOP_WINDOW_S);
        let out = self.plan_horizon(state, t_s, known, previous);
        self.flying.clone_from(&out.segments);
        out
    }
}

impl ThroughOut<'_> {
    /// One horizon (see [`Pilot::plan`]).
    fn plan_horizon(
        &mut self,
        state: VehicleState,
        t_s: f64,
        known: &[MovingState],
        previous: &[TimedBezier],
    ) -> HorizonPlan {
        if let Some(z0) = self.profile_from_m.take() {
            self.attach_profile(z0);
        }
        let s = self.scenario;
        let p = &s.planner;
        let n = p.horizon_segments;
        let l = s.vehicle;
        let p0 = state.position_m;
        let t_nom = self.segment_time_s(&state, known);
        let len = p.cruise_speed_mps * t_nom;
        // in a flat scene without static threats the route is the straight way to the arrival
        // circle, and a new one from where a dodge left the UAV costs next to nothing (over
        // terrain a route comes with its altitude profile, which costs tens of milliseconds)
        let dodging = !known.is_empty() && self.field.is_empty() && self.altitude.is_none();
        let retime = self.follow_route(&state, len, dodging);
        if dodging {
            self.time_route(&state, t_s, known, retime);
        }
        // along a timed route the segments keep their nominal time: the route has chosen the
        // way past the threats, and a segment stretched to reach the closest approach would
        // spread the change to the route's speed over minutes
        let t_nom = if self.timed.is_some() { p.segment_time_s } else { t_nom };
        let len = p.cruise_speed_mps * t_nom;
        let cruise_mps = self.timed_speed_mps().unwrap_or(p.cruise_speed_mps);
        let frame = ChainFrame {
            p0_m: p0,
            v0_mps: state.velocity_mps,
            t0_s: t_s,
            segments: n,
            length_scale_m: len,
            time_scale_s: t_nom,
            vertical: self.altitude.as_ref().map(|a| a.frame(&state, t_nom)),
        };
        let dur_bounds = ((0.05 * t_nom).max(5.0), 2.0 * t_nom);

        // starts: the previous plan, the route ahead, turns toward it, dodges, straight on;
        // the route's position at the UAV is found once for all of them
        let h = HorizonShape { frame: &frame, t_nom, len, dur_bounds };
        let s_now = self.guidance.as_ref().map(|g| g.route.project(p0, (self.progress_s - len).max(0.0)));
        let late_s = self.delay.update(t_s, s_now, cruise_mps);
        let mut starts: Vec<Vec<f64>> = Vec::new();
        starts.extend(self.previous_start(&h, &state, t_s, previous));
        starts.extend(self.route_starts(&h, s_now));
        starts.extend(self.turn_starts(&h, &state, s_now));
        let (dodges, min_total_s) = self.dodge_starts(&h, &state, s_now, known);
        starts.extend(dodges);
        let straight: Vec<Vec2> = (1..=n).map(|k| p0 + (k as f64 * t_nom) * state.velocity_mps).collect();
        let fallback = frame.encode(&straight, &vec![t_nom; n]);
        // straight on is always the last start: it meets the vehicle limits, so a solve from
        // it stays near them when the other starts end outside (it is only tried when they
        // fail)
        starts.push(fallback.clone());

        // nearby static threats and the terminal cost
        let reach = n as f64 * dur_bounds.1 * l.speed_max_mps;
        let mut region = Aabb::around(p0, reach);
        let terminal = self.terminal(self.guidance.as_ref(), p0, len);
        if let Terminal::Route { points, .. } = &terminal {
            for q in points {
                region = region.including(*q);
            }
        }
        // with altitude planned, the horizon's cost, cost-to-go and evasion are 3-D; the
        // plane's cost then only knows the arrival circle
        let (cost, terminal, keep_out, vertical) = match &self.altitude {
            None => (local_cost(&self.field, s, region), terminal, self.keep_out(p0, region, len), None),
            Some(alt) => {
                let mut t3 = self.terminal3(self.guidance.as_ref(), p0, state.altitude_m, len);
                // the cost-to-go's chords run from the horizon's end, within the region, to
                // the route points
                let chords = t3.points.iter().fold(region, |b, q| b.including(q.truncate()));
                t3.ground_top_m = alt.highest_safe_m(&chords);
                let mut window = vec![Vec3::new(p0.x, p0.y, state.altitude_m)];
                window.extend(t3.points.iter().copied());
                let spec = alt.spec(
                    alt.local_cost(&region),
                    t3,
                    alt.keep_out(p0, state.altitude_m, &region, &window),
                    t_nom * l.speed_max_mps,
                );
                let goal_only = ChordCost::new(Vec::new(), p.exposure_weight, s.goal);
                (
                    goal_only,
                    Terminal::GoalDistance { center_m: s.goal.center_m, radius_m: s.goal.radius_m },
                    Vec::new(),
                    Some(spec),
                )
            }
        };
        // the starts' altitudes: the route's, within the climb rates and over the ground
        let route_altitude = |q: Vec2| {
            self.guidance
                .as_ref()
                .and_then(|g| g.altitude_near(q, (self.progress_s - len).max(0.0)))
                .unwrap_or(state.altitude_m)
        };
        let fallback = match &self.altitude {
            Some(alt) => {
                for x in &mut starts {
                    *x = alt.with_altitudes(&frame, x, &state, route_altitude);
                }
                alt.with_altitudes(&frame, &fallback, &state, route_altitude)
            }
            None => fallback,
        };

        // moving threats: clearance constraints for those that can come near, eq. 16 when risky
        let horizon_s = n as f64 * dur_bounds.1;
        let mut movers = Vec::new();
        // per entry of `movers`: whether the threat has been seen changing its velocity and
        // not holding the new one since
        let mut manoeuvring = Vec::new();
        let mut escapes: Vec<Vec<f64>> = Vec::new();
        let mut risky = false;
        let mut look_again_s = f64::INFINITY;
        let mut all_steady = true;
        // the rows go to the threats that can come nearest soonest (see MAX_MOVER_ROWS)
        let soonest_s = |m: &MovingState| {
            let gap = m.position_m.distance(p0) - wanted_clearance_m(m, p.safety_margin_m);
            gap.max(0.0) / (l.speed_max_mps + m.velocity_mps.length()).max(1e-9)
        };
        let rows_for: Vec<bool> = if known.len() > MAX_MOVER_ROWS {
            let mut order: Vec<usize> = (0..known.len()).collect();
            order.sort_by(|&a, &b| soonest_s(&known[a]).total_cmp(&soonest_s(&known[b])).then(a.cmp(&b)));
            let mut keep = vec![false; known.len()];
            for &k in order.iter().take(MAX_MOVER_ROWS) {
                keep[k] = true;
            }
            keep
        } else {
            vec![true; known.len()]
        };
        for (m, rows) in known.iter().zip(rows_for) {
            let sighting = self.sightings.entry(m.id).or_insert(Sighting {
                velocity_mps: m.velocity_mps,
                since_s: t_s,
                first_s: t_s,
            });
            let held_s = sighting.observe(m.velocity_mps, t_s);
            let first_s = sighting.first_s;
            let sighting_changed = sighting.since_s > first_s;
            let r = m.radius_m + p.safety_margin_m;
            let reach_m = horizon_s * (l.speed_max_mps + m.velocity_mps.length()) + r + CLEARANCE_GROWTH_CAP_M;
            let d0 = m.position_m.distance(p0);
            if rows && d0 <= reach_m {
                let wanted = wanted_clearance_m(m, p.safety_margin_m);
                let steady = held_s >= STEADY_AFTER_S;
                all_steady &= steady;
                // Near the threat the allowance goes. Where the threat has come nearer than
                // the plan allowed for (it manoeuvred onto the UAV), ask for no less than is
                // left, so the program stays feasible and its solution is a way out rather
                // than whatever an infeasible solve stops at. A threat that has held its
                // velocity cannot have: while the plan being flown still keeps `r` from it,
                // the whole clearance is asked for, so that a pass at the edge of the
                // clearance does not wear it down replan by replan.
                let (clearance_m, growth_mps) = if d0 < wanted + ESCAPE_BAND_M {
                    // what the plan being flown keeps from the threat as it is now predicted
                    // (it keeps `r` between its samples when the prediction held), or, with
                    // no plan or a threat that may have turned, what is left now
                    let left = if steady {
                        least_distance_along(previous, t_s, m, &s.goal).map_or(d0, |c| c.min(d0))
                    } else {
                        d0
                    };
                    let c =
                        if steady && left >= r - KEPT_TOLERANCE_M { wanted } else { wanted.min(left - ESCAPE_SLACK_M) };
                    (c.max(m.radius_m + ESCAPE_SLACK_M), 0.0)
                } else if steady {
                    // it has flown straight at one speed for a while: trust the prediction
                    (wanted, 0.0)
                } else {
                    // a threat may turn: allow for it to stray from its straight line by up to
                    // its own speed times the prediction time, within the cap
                    (wanted, CLEARANCE_GROWTH_MPS.max(m.velocity_mps.length()))
                };
                manoeuvring.push(!steady && sighting_changed);
                movers.push(PredictedMover {
                    position_m: m.position_m,
                    velocity_mps: m.velocity_mps,
                    clearance_m,
                    growth_mps,
                    growth_cap_m: CLEARANCE_GROWTH_CAP_M,
                    t_ref_s: t_s,
                });
                if growth_mps > 0.0 && t_s < first_s + STEADY_AFTER_S {
                    // a threat just seen: look again soon, so that a plan bent wide for a
                    // manoeuvre it may not make is flown no longer than need be
                    look_again_s = look_again_s.min(first_s + STEADY_AFTER_S + LOOK_AGAIN_MARGIN_S);
                }
                if d0 < wanted + ESCAPE_BAND_M + 3_000.0 && escapes.is_empty() {
                    // escape starts: flyable turns of 45° to 180° either way, then straight on,
                    // so that the solver starts from manoeuvres the vehicle can fly
                    let radius = 1.2 * l.min_turn_radius_m(state.speed_mps());
                    for deg in [45.0f64, 90.0, 135.0, 180.0] {
                        for sign in [1.0, -1.0] {
                            let (ends, durs) = turn_start(state, sign * deg.to_radians(), radius, t_nom, n);
                            escapes.push(frame.encode(&ends, &durs));
                        }
                    }
                }
            }
            let mu = risk(p0, state.velocity_mps, m.position_m, m.velocity_mps, r);
            let cone = AbsoluteCone::new(p0, m.position_m, m.velocity_mps, r);
            if mu > p.risk_threshold && cone.contains(state.velocity_mps) {
                risky = true;
            }
        }
        // The sides the plan being flown takes past the moving threats that manoeuvre: a
        // replan keeps them when it can (see `objective::side`). Past a threat that holds its
        // velocity the prediction holds too, and a replan that turns the other way has found
        // the better way past, not dodged a turn of the threat (over 5 x 200 scenes of such
        // threats, keeping their sides too made every figure worse). In three dimensions the
        // rule is off: its extra solves doubled the planning time of `terrain-movers` among
        // manoeuvring threats, where no run looped without it.
        let flown = previous
            .last()
            .filter(|last| !movers.is_empty() && self.altitude.is_none() && last.t1_s() > t_s)
            .map(|_| side::flown(previous, t_s));
        let sides: Vec<side::KeepSide> = flown
            .map(|flown| {
                let kept = |(i, mv): (usize, &PredictedMover)| {
                    let sense = side::pass_sense(mv, t_s, side::SIDE_STEP_S, &flown)?;
                    manoeuvring[i].then_some(side::KeepSide { mover: i, sense })
                };
                movers.iter().enumerate().filter_map(kept).collect()
            })
            .unwrap_or_default();
        // Among moving threats a replan can carry on a turn the plans before it began, through
        // a full circle: a loop is kept a last resort (see `objective::turn`).
        let loop_guard = (!movers.is_empty()).then(|| self.turns.clone());
        let avoidance = risky.then(|| Avoidance {
            heading_weight: p.heading_change_weight,
            speed_weight: p.speed_change_weight,
            scale_m: s.area_diagonal_m(),
            heading0: state.velocity_mps.normalize_or_zero(),
        });

        let spec = HorizonSpec {
            frame,
            limits: l,
            cost,
            terminal,
            movers,
            fence: s.fence.clone(),
            keep_out,
            keep_out_clearance_m: KEEP_OUT_CLEARANCE_M,
            avoidance,
            min_total_s,
            settings: HorizonSettings {
                chords: CHORDS,
                keep_out_samples: KEEP_OUT_SAMPLES,
                mover_samples: MOVER_SAMPLES,
                cruise_speed_mps: cruise_mps,
                speed_preference_m: if self.timed.is_some() { TIMED_SPEED_PREFERENCE } else { 0.04 } * len,
                slowdown_weight: if known.is_empty() || (all_steady && late_s < WAIT_BUDGET_S) {
                    0.0
                } else {
                    SLOWDOWN_WEIGHT
                },
                look_ahead: all_steady,
                duration_preference_m: 0.01 * len,
                duration_bounds_s: dur_bounds,
            },
            vertical,
            sides,
            loop_guard,
        };
        match &self.altitude {
            Some(alt) => starts.extend(escapes.iter().map(|x| alt.with_altitudes(&frame, x, &state, route_altitude))),
            None => starts.extend(escapes),
        }

        // Route tracking: the route's corners rounded into a flyable chain from the present
        // state. Where SQP lands in a worse local optimum (sharp corners near a covered
        // arrival circle), flying the tracked route for one nominal segment is the better
        // plan, judged by the same mission cost-to-go.
        let judge = (spec.cost.clone(), spec.terminal.clone());
        let evade = ChordCost::new(spec.keep_out.clone(), 1.0, s.goal);
        // (in the plane: the tracker rounds the route's corners in the plane only)
        let tracked = if known.is_empty() && self.altitude.is_none() { self.track_route(state, t_s) } else { None };
        // While the route is being tracked and can be tracked on, SQP has that flyable plan to
        // beat: a solve that cannot within a shorter budget seldom does with a longer one, and
        // the other starts, there to find a better basin than the previous plan's, would only
        // be compared with the tracked route again
        let mut settings = self.solver;
        if (self.altitude.is_some() && known.is_empty()) || (!known.is_empty() && all_steady) {
            settings.ftol_rel = FTOL_REL_3D;
            settings.xtol_abs = XTOL_ABS_3D;
        }
        if self.tracked_last && tracked.is_some() {
            settings.max_evaluations = settings.max_evaluations.min(TRACKING_EVALUATIONS);
            // the first start is the tracked route, sampled at nominal segment times
            starts.truncate(1);
        }
        let mut solved = horizon::solve_until(spec, &starts, fallback, &settings, self.deadline);
        if !solved.feasible {
            if let Some(mut out) = self.altitude.as_ref().and_then(|a| a.climb_out(s, &state, t_s, known)) {
                out.evaluations = solved.evaluations;
                out.solves_at_budget = solved.solves_at_budget;
                return out;
            }
        }
        // the tracker rounds corners inside them: it must not cut into a threat to evade
        let tracked = tracked.filter(|track| {
            track.iter().all(|sg| {
                let c = evade.bezier(&sg.curve, CHORDS, None);
                c.cost_m <= c.length_m + 1e-6
            })
        });
        if let Some(track) = tracked {
            let horizon_end = solved.segments.last().map_or(t_s, TimedBezier::t1_s).max(t_s + t_nom);
            let cost_track = cost_to_go(&judge.0, &judge.1, &track, horizon_end);
            let cost_solved = cost_to_go(&judge.0, &judge.1, &solved.segments, horizon_end);
            if cost_track < cost_solved - TRACK_PREFERENCE_M - TRACK_PREFERENCE_RATIO * cost_solved.abs() {
                self.tracked_last = true;
                return HorizonPlan {
                    segments: track.into_iter().map(|sg| sg.level_at(state.altitude_m)).collect(),
                    evaluations: solved.evaluations,
                    solves_at_budget: solved.solves_at_budget,
                    feasible: true,
                    fallback: false,
                    replan_after_s: Some(t_s + t_nom),
                };
            }
        }
        self.tracked_last = false;
        if known.is_empty() {
            solved.replan_after_s = hold_until(&solved.segments, t_s, t_nom);
        } else if look_again_s.is_finite() {
            solved.replan_after_s = Some(solved.replan_time_s().map_or(look_again_s, |at| at.min(look_again_s)));
        }
        if self.altitude.is_none() {
            // planned in the plane: flown level at the present altitude
            for sg in &mut solved.segments {
                *sg = sg.level_at(state.altitude_m);
            }
        }
        solved
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{QuadBezier, rotate};

    /// Issue 18, item 18: the route was densified at half a segment whatever the segment,
    /// and a vehicle at 1e-9 km/h asked for points 1e-8 m apart. The points are bounded by
    /// the scene: a 7 000 km route at a spacing of a millimetre gets no more than the cap.
    #[test]
    fn the_guidance_points_are_bounded_by_the_route_not_the_segments() {
        let field = ThreatField::new(Vec::new());
        let corners = vec![Vec2::ZERO, Vec2::new(5.0e6, 0.0), Vec2::new(5.0e6, 5.0e6)];
        let route = Route { length_m: 1.0e7, cost_m: 1.0e7, points: corners.clone() };
        let g = Guidance::new(route, &field, 10.0, 1e-3);
        assert!(g.points.len() <= MAX_GUIDANCE_POINTS + corners.len(), "{} points", g.points.len());
        // the cost-to-go still runs from the start's full length down to 0 at the end
        assert!((g.remaining_m[0] - 1.0e7).abs() < 1.0 && g.remaining_m.last() == Some(&0.0));
        // an ordinary spacing is kept as it is
        let short = Route { length_m: 1.0e5, cost_m: 1.0e5, points: vec![Vec2::ZERO, Vec2::new(1.0e5, 0.0)] };
        assert_eq!(Guidance::new(short, &field, 10.0, 2_600.0).points.len(), 40);
    }

    #[test]
    fn a_plan_with_a_short_first_segment_is_held_for_a_nominal_segment_within_its_first_half() {
        let chain = |durations: &[f64]| {
            let mut t = 100.0;
            durations
                .iter()
                .map(|d| {
                    let seg = TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(1_000.0, 0.0)), t, *d);
                    t += d;
                    seg
                })
                .collect::<Vec<_>>()
        };
        // nominal segments: the paper's rule, the end of the first segment
        assert_eq!(hold_until(&chain(&[150.0, 150.0, 150.0]), 100.0, 150.0), None);
        // shrunk segments: up to the next-to-last segment's end...
        assert_eq!(hold_until(&chain(&[20.0, 30.0, 200.0]), 100.0, 150.0), Some(150.0));
        // ...and up to half the plan...
        assert_eq!(hold_until(&chain(&[9.0, 9.0, 9.0]), 100.0, 150.0), Some(113.5));
        // ...and at most a nominal segment
        assert_eq!(hold_until(&chain(&[40.0, 200.0, 200.0]), 100.0, 150.0), Some(250.0));
        // a single segment is flown to its end
        assert_eq!(hold_until(&chain(&[20.0]), 100.0, 150.0), None);
    }

    #[test]
    fn a_plan_is_sampled_in_time_and_extended_straight_on_past_its_end() {
        // 10 m/s east for 1000 s, then a quarter turn of 100 s, ending northwards at 10 m/s·π/2
        let leg = TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(10_000.0, 0.0)), 0.0, 1_000.0);
        let turn = TimedBezier::new(
            QuadBezier::new(Vec2::new(10_000.0, 0.0), Vec2::new(11_000.0, 0.0), Vec2::new(11_000.0, 1_000.0)),
            1_000.0,
            100.0,
        );
        let at = positions_along(&[leg, turn], 100.0, 300.0, 4);
        for (got, want) in at.iter().zip([Vec2::new(4_000.0, 0.0), Vec2::new(7_000.0, 0.0), Vec2::new(10_000.0, 0.0)]) {
            assert!(got.distance(want) < 1e-9, "{got} vs {want}");
        }
        // 200 s past the turn's end, at its final velocity (0, 20) m/s
        assert!(at[3].distance(Vec2::new(11_000.0, 1_000.0 + 200.0 * 20.0)) < 1e-9, "{}", at[3]);
    }

    #[test]
    fn a_threat_counts_as_steady_only_while_it_holds_its_first_velocity() {
        let v = Vec2::new(10.0, 0.0);
        let mut seen = Sighting { velocity_mps: v, since_s: 0.0, first_s: 0.0 };
        assert_eq!(seen.observe(v, 0.0), 0.0);
        assert_eq!(seen.observe(v, 25.0), 25.0);
        // a change within the tolerance keeps the stretch
        assert_eq!(seen.observe(v + Vec2::new(0.0, 0.04), 30.0), 30.0);
        // a slow turn, seen a second apart: each step is under the tolerance, but against
        // the first velocity of the stretch it is not, so the stretch ends
        let mut t = 30.0;
        let mut ended = false;
        for k in 1..=10 {
            t += 1.0;
            let turned = rotate(Vec2::new(10.0, 0.0), 0.001 * f64::from(k));
            if seen.observe(turned, t) == 0.0 {
                ended = true;
                break;
            }
        }
        assert!(ended, "a turn of 0.01 rad (0.1 m/s at 10 m/s) ends the stretch");
        assert_eq!(seen.first_s, 0.0, "the first sighting stays");
        assert!(seen.since_s > 30.0);
    }

    #[test]
    fn the_plan_being_flown_is_measured_against_the_threat_as_predicted_now() {
        // the plan: 10 m/s east from the origin for 1000 s, from t = 100 s
        let plan = [TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(10_000.0, 0.0)), 100.0, 1_000.0)];
        // seen at t = 300 s (the UAV at x = 2 km): 3 km north of x = 6 km, coming south at
        // 5 m/s; the distance² (10t − 7000)² + (4500 − 5t)² is least at t = 740 s, where the
        // UAV is at x = 6.4 km and the threat 0.8 km north of x = 6 km: 400·√5 m
        let m = MovingState {
            id: 0,
            position_m: Vec2::new(6_000.0, 3_000.0),
            velocity_mps: Vec2::new(0.0, -5.0),
            radius_m: 100.0,
        };
        let far = Goal { center_m: Vec2::new(50_000.0, 0.0), radius_m: 1_000.0 };
        let d = least_distance_along(&plan, 300.0, &m, &far).expect("the plan runs on");
        assert!((d - 400.0 * 5f64.sqrt()).abs() < 1e-6, "{d}");
        // a plan that ended before now says nothing
        assert_eq!(least_distance_along(&plan, 1_200.0, &m, &far), None);
        // the mission ends at the arrival circle: with its edge at x = 5.005 km (passed between
        // the steps at 600 and 601 s), the least is at the first step inside, t = 601 s, with
        // the UAV at x = 5.01 km and the threat at (6, 1.495) km: √(990² + 1 495²), not the
        // 894 m the plan comes to past the entry
        let near = Goal { center_m: Vec2::new(6_000.0, 0.0), radius_m: 995.0 };
        let d = least_distance_along(&plan, 300.0, &m, &near).expect("the plan runs on");
        assert!((d - 990f64.hypot(1_495.0)).abs() < 1e-6, "{d}");
    }

    /// A 5 km threat that crosses the UAV's way at x = 50 km northwards at 15 m/s from
    /// y = −20 km: only an early slowdown lets it by.
    const CROSSING_TOML: &str = r#"
name = "crossing"
[area]
min_km = [-10.0, -50.0]
max_km = [110.0, 50.0]
[start]
position_km = [0.0, 0.0]
heading_deg = 0.0
speed_kmh = 125.0
[goal]
center_km = [100.0, 0.0]
radius_km = 10.0
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
[planner]
safety_margin_km = 0.5
[[threats]]
kind = "moving_circle"
center_km = [50.0, -20.0]
radius_km = 5.0
velocity_mps = [0.0, 15.0]
"#;

    /// The crossing threat of [`CROSSING_TOML`] at `t_s`.
    fn crossing_at(t_s: f64) -> MovingState {
        MovingState {
            id: 0,
            position_m: Vec2::new(50_000.0, -20_000.0 + 15.0 * t_s),
            velocity_mps: Vec2::new(0.0, 15.0),
            radius_m: 5_000.0,
        }
    }

    /// Flies `pilot`'s plans from `plan` at `t_s` through replans `steps_s` apart, with the
    /// threats `threats_at(t)` known; returns the time, the plan, and for each replan the
    /// route's serial and timed speed.
    fn fly_replans(
        pilot: &mut ThroughOut<'_>,
        mut plan: HorizonPlan,
        mut t_s: f64,
        steps_s: &[f64],
        threats_at: impl Fn(f64) -> Vec<MovingState>,
    ) -> (f64, HorizonPlan, Vec<(u32, Option<f64>)>) {
        let mut routes = Vec::new();
        for step_s in steps_s {
            t_s += step_s;
            let sg = plan.segments.iter().find(|sg| t_s <= sg.t1_s()).expect("the plan reaches on");
            let state = VehicleState::at(sg.position_at(t_s), sg.velocity(sg.param_at(t_s)), 0.0, 0.0);
            plan = pilot.plan(state, t_s, &threats_at(t_s), &plan.segments);
            routes.push((pilot.delay.route_serial, pilot.timed_speed_mps()));
        }
        (t_s, plan, routes)
    }

    /// Issue 17: among threats that hold their velocity the way past is chosen once. Once the
    /// crossing threat has held its velocity for 10 s, a timed route replaces the static one;
    /// the replans after it, along the plan, keep it.
    #[test]
    fn a_timed_route_past_a_steady_threat_is_chosen_once_and_kept() {
        let s = crate::scenario::from_str(CROSSING_TOML, crate::scenario::Format::Toml).expect("a valid scene");
        let mut pilot = ThroughOut::new(&s);
        let state = VehicleState::new(Vec2::ZERO, 0.0, 125.0 / 3.6);
        let plan = pilot.plan(state, 0.0, &[crossing_at(0.0)], &[]);
        assert!(pilot.timed.is_none(), "a threat just seen is not yet steady");
        let steps = [11.0, 30.0, 30.0, 30.0, 60.0, 60.0, 120.0];
        let (_, _, routes) = fly_replans(&mut pilot, plan, 0.0, &steps, |t| vec![crossing_at(t)]);
        let (first, speed) = routes[0];
        let speed = speed.expect("a timed route once the threat is steady");
        // only the slow end of the band lets the threat by
        assert!(speed < 30.0, "timed at {speed} m/s");
        for (k, (serial, timed)) in routes.iter().enumerate() {
            assert_eq!(*serial, first, "replan {k} searched a new route");
            assert!(timed.is_some(), "replan {k} dropped the timed route");
        }
    }

    /// A threat first seen while a timed route is kept gets none of the slack the route keeps
    /// for the flight's deviations: a still threat whose edge the route would pass 5.48 km
    /// from its centre (inside the room, outside the slack) makes a new route once steady.
    #[test]
    fn a_threat_seen_after_the_timed_route_was_chosen_must_leave_it_the_room() {
        let s = crate::scenario::from_str(CROSSING_TOML, crate::scenario::Format::Toml).expect("a valid scene");
        let mut pilot = ThroughOut::new(&s);
        let state = VehicleState::new(Vec2::ZERO, 0.0, 125.0 / 3.6);
        let plan = pilot.plan(state, 0.0, &[crossing_at(0.0)], &[]);
        let (t_s, plan, routes) = fly_replans(&mut pilot, plan, 0.0, &[11.0, 30.0], |t| vec![crossing_at(t)]);
        let (chosen, speed) = routes[1];
        assert!(speed.is_some(), "setup: a timed route along y = 0");
        // the still threat beside the route where it crosses x = 70 km
        let route = pilot.guidance.as_ref().expect("a route").route.points.clone();
        let leg =
            route.windows(2).find(|w| w[0].x <= 70_000.0 && 70_000.0 <= w[1].x).expect("the route passes x = 70 km");
        let (a, b) = (leg[0], leg[1]);
        let on_route = a + (b - a) * ((70_000.0 - a.x) / (b.x - a.x));
        let normal = (b - a).perp().normalize();
        let wanted_m = 5_000.0 + 500.0 + SAMPLING_ALLOWANCE_M;
        let off_m = wanted_m + TIMED_ROOM_M - 150.0;
        assert!(off_m > wanted_m + TIMED_ROOM_M - TIMED_KEPT_SLACK_M, "setup: within the slack");
        let still =
            MovingState { id: 1, position_m: on_route + off_m * normal, velocity_mps: Vec2::ZERO, radius_m: 5_000.0 };
        let both = |t: f64| vec![crossing_at(t), still];
        let (_, _, after) = fly_replans(&mut pilot, plan, t_s, &[5.0, 11.0], both);
        assert_eq!(after[0].0, chosen, "a threat just seen is not yet steady");
        assert_ne!(after[1].0, chosen, "the route past the new threat was kept");
    }

    #[test]
    fn the_delay_counts_time_lost_against_the_route_at_the_cruise_speed() {
        let mut d = Delay::default();
        // 100 s for 3 km at 30 m/s: on time; then 100 s for 2.4 km: 20 s lost
        assert_eq!(d.update(0.0, Some(0.0), 30.0), 0.0);
        assert!(d.update(100.0, Some(3_000.0), 30.0).abs() < 1e-9);
        assert!((d.update(200.0, Some(5_400.0), 30.0) - 20.0).abs() < 1e-9);
        // ahead of time takes it back, but never below nothing
        assert!((d.update(300.0, Some(9_000.0), 30.0) - 0.0).abs() < 1e-9);
        // a new route starts a new stretch: the time up to it is not counted as lost
        d.route_serial += 1;
        assert!((d.update(400.0, Some(0.0), 30.0) - 0.0).abs() < 1e-9);
        assert!((d.update(500.0, Some(1_500.0), 30.0) - 50.0).abs() < 1e-9);
        // without a route nothing changes
        assert!((d.update(600.0, None, 30.0) - 50.0).abs() < 1e-9);
    }
}
