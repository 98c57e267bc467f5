//! The paper's comparison methods: Cross Gaps and Detour.
//!
//! Both treat static threats as hard obstacles and plan the shortest flyable path that never
//! enters one; they differ in what counts as an obstacle:
//!
//! - [`cross_gaps`]: every threat on its own, so the path threads the gaps between them;
//! - [`detour`]: every cluster of threats (threats whose clearance zones overlap or touch) as
//!   its convex hull, hulls that overlap merged, so the path goes around whole clusters.
//!
//! The shared machinery:
//!
//! 1. every threat is split into convex pieces and each piece inflated by the clearance `ρ`
//!    into a circumscribed polygon (`obstacle.rs`): outside it, a point is farther than `ρ`
//!    from the threat; `ρ` is 1.25 times the fillet radius `R`, itself 1.05 times the
//!    tightest turn radius at the faster of the start and cruise speeds;
//! 2. the shortest path to the arrival circle among the obstacles comes from the reduced
//!    visibility graph (`visibility.rs`), priced backwards from the circle;
//! 3. the start is joined to it by a turn from the start heading and a tangent leg (tried to
//!    every node, both turning senses, cheapest first), and the polyline is flown with fillets
//!    (`smooth.rs`);
//! 4. the finished chain is checked against the exact threat shapes and the vehicle limits;
//!    a candidate that fails is dropped for the next one.
//!
//! When no way reaches the arrival circle the path goes instead to the *closest safe
//! approach*: the point, reachable from the start and outside every obstacle, nearest the
//! arrival circle. The result says so (`reached_goal` false, a reason) and the path ends there.
//!
//! A start inside an obstacle (within `ρ` of a threat, or inside a threat) is left first: the obstacles holding the start do not block the first leg, whose
//! turn and leg are chosen for the least exposure to the threats themselves (to the metre),
//! then the least length. A start inside a threat therefore leaves it by the shortest way out
//! that the turn allows, and the result notes the exposure.

pub mod cross_gaps;
pub mod detour;
mod obstacle;
mod visibility;

use crate::geometry::{TimedBezier, Vec2};
use crate::planner::{HorizonPlan, Pilot};
use crate::scenario::Scenario;
use crate::threat::{MovingState, ThreatField};
use crate::trajectory::Trajectory;
use crate::trajectory::smooth::{self, EndRule, Flight, StartTurn};
use crate::units::m_to_km;
use crate::vehicle::VehicleState;
use obstacle::Obstacle;
use visibility::{Clock, Costs, Graph, Scene, Target};

/// Fillet radius over the tightest turn radius.
const RADIUS_MARGIN_RATIO: f64 = 1.05;
/// Clearance over the fillet radius: leaves straights of a few metres between the fillets
/// around an inflated corner (a clearance equal to the radius would leave none).
const CLEARANCE_RATIO: f64 = 1.25;
/// Fraction of the acceleration limit used to change speed.
const RAMP_ACCEL_RATIO: f64 = 0.5;
/// Start connections tried before giving up.
const MAX_TRIES: usize = 40;
/// Reachable vertices, nearest first, from which a candidate closest approach is looked at.
const APPROACH_VIEWERS: usize = 64;
/// Flattening tolerance of the final check, m.
const CHECK_TOLERANCE_M: f64 = 0.05;
/// The last leg runs this far into the arrival circle, so that arrival never hangs on
/// rounding, m.
const GOAL_OVERRUN_M: f64 = 5.0;

/// A baseline's planned flight.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselinePath {
    /// The flight, a C1 chain from the start state at `t = 0`.
    pub segments: Vec<TimedBezier>,
    /// The planned polyline (start, end of the start turn, corners, end), m.
    pub polyline_m: Vec<Vec2>,
    /// Whether the path ends in the arrival circle.
    pub reached_goal: bool,
    /// Why not, when not.
    pub reason: Option<String>,
    /// Remarks: clearance used, start inside a threat, moving threats ignored.
    pub notes: Vec<String>,
    /// Clearance kept from threats (the inflation `ρ`), m.
    pub clearance_m: f64,
    /// Where the path stops short of the arrival circle: its distance from the circle, m.
    pub closest_approach_m: Option<f64>,
}

/// What a method contributes: its obstacles and how it explains a goal it cannot reach.
pub(crate) struct Setup<'a> {
    /// Name, as in result files.
    pub name: &'static str,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Why the goal cannot be reached, given the scene.
    pub why_unreachable: &'a dyn Fn(&Scene<'_>, &ThreatField) -> String,
}

/// Clearance and fillet radius for `scenario`: `(ρ, R)`, m.
pub(crate) fn clearance_m(scenario: &Scenario) -> (f64, f64) {
    let v = scenario.start.speed_mps().max(scenario.planner.cruise_speed_mps);
    let radius = RADIUS_MARGIN_RATIO * scenario.vehicle.min_turn_radius_m(v);
    (CLEARANCE_RATIO * radius, radius)
}

/// The obstacles of every static threat's convex pieces, inflated by `clearance_m`.
pub(crate) fn inflated_pieces(field: &ThreatField, clearance: f64, clock: &Clock) -> Vec<Obstacle> {
    let mut out = Vec::new();
    for k in 0..field.len() {
        if clock.expired() {
            break;
        }
        for piece in obstacle::pieces_within(field.shape(k), clock) {
            let ring = obstacle::inflate(&piece, clearance);
            if ring.len() >= 3 {
                out.push(Obstacle::new(ring, vec![field.id(k)]));
            }
        }
    }
    out
}

fn id_list(ids: &[usize]) -> String {
    ids.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
}

/// Points of the arrival circle's rim, every half degree.
fn rim(scenario: &Scenario) -> impl Iterator<Item = Vec2> + '_ {
    let g = scenario.goal;
    (0..720).map(move |k| {
        let a = std::f64::consts::TAU * f64::from(k) / 720.0;
        g.center_m + g.radius_m * Vec2::new(a.cos(), a.sin())
    })
}

/// Ids of the threats covering the whole rim of the arrival circle, if they do.
pub(crate) fn threats_covering_goal(scenario: &Scenario, field: &ThreatField) -> Option<Vec<usize>> {
    let mut ids = Vec::new();
    for p in rim(scenario) {
        let mut covered = false;
        for k in 0..field.len() {
            if field.shape(k).contains(p) {
                covered = true;
                ids.push(field.id(k));
            }
        }
        if !covered {
            return None;
        }
    }
    ids.sort_unstable();
    ids.dedup();
    Some(ids)
}

/// Ids of the threats whose obstacles cover the whole rim of the arrival circle, if they do.
pub(crate) fn obstacles_covering_goal(scenario: &Scenario, scene: &Scene<'_>) -> Option<Vec<usize>> {
    let mut ids = Vec::new();
    for p in rim(scenario) {
        let holding = scene.holding(p);
        if holding.is_empty() {
            return None;
        }
        for k in holding {
            ids.extend(scene.obstacles[k].threats.iter().copied());
        }
    }
    ids.sort_unstable();
    ids.dedup();
    Some(ids)
}

/// One way to leave the start: the turn, then the polyline.
#[derive(Debug, Clone)]
struct Candidate {
    turn: StartTurn,
    legs: Vec<Vec2>,
    cost_m: f64,
    exposure_m: f64,
}

/// Everything the planning of one method needs.
struct Planner<'a> {
    scenario: &'a Scenario,
    field: ThreatField,
    scene: Scene<'a>,
    graph: Graph,
    flight: Flight,
    start: Vec2,
    dir: Vec2,
    /// Obstacles holding the start: they do not block the first leg.
    except: Vec<usize>,
}

/// Why a finished chain was rejected.
#[derive(Debug, Clone, PartialEq)]
struct Rejection {
    /// When the chain first goes wrong, s.
    t_s: f64,
    /// What is wrong.
    what: String,
}

impl<'a> Planner<'a> {
    fn new(scenario: &'a Scenario, obstacles: Vec<Obstacle>, radius_m: f64, clock: Clock) -> Self {
        let field = scenario.column_field();
        let scene = Scene { obstacles, fence: scenario.fence.as_ref(), goal: scenario.goal, clock };
        let graph = Graph::build(&scene);
        let start = scenario.start.position_m;
        let dir = scenario.start.velocity_mps.normalize_or(Vec2::X);
        let except = scene.holding(start);
        let l = scenario.vehicle;
        let ramp = if scenario.planner.cruise_speed_mps >= scenario.start.speed_mps() {
            RAMP_ACCEL_RATIO * l.accel_max_mps2
        } else {
            RAMP_ACCEL_RATIO * l.accel_min_mps2
        };
        let flight = Flight {
            start_speed_mps: scenario.start.speed_mps(),
            cruise_speed_mps: if ramp == 0.0 { scenario.start.speed_mps() } else { scenario.planner.cruise_speed_mps },
            speed_min_mps: l.speed_min_mps,
            radius_m,
            ramp_accel_mps2: ramp,
        };
        Self { scenario, field, scene, graph, flight, start, dir, except }
    }

    /// Exact length of the polyline inside threats, m.
    fn exposure(&self, pts: &[Vec2]) -> f64 {
        pts.windows(2).map(|w| self.field.inside_length_m(w[0], w[1])).sum()
    }

    /// Start connections to `target`, best first.
    fn candidates(&self, costs: &Costs, target: Target) -> Vec<Candidate> {
        let r = self.flight.radius_m;
        let g = self.scenario.goal;
        let mut out: Vec<Candidate> = Vec::new();
        for side in [1.0, -1.0] {
            // straight to the target: radially into the arrival circle, to a point where it
            // meets an obstacle, or to the target point
            let aims: Vec<Vec2> = match target {
                Target::Goal => std::iter::once(g.center_m).chain(costs.corners.iter().copied()).collect(),
                Target::Point(p) => vec![p],
            };
            for (k, aim) in aims.into_iter().enumerate() {
                let Some(turn) = smooth::start_turn(self.start, self.dir, r, side, aim) else {
                    continue;
                };
                let end = match target {
                    Target::Goal if k == 0 => {
                        let off = turn.exit - g.center_m;
                        (off.length() > g.radius_m).then(|| g.center_m + g.radius_m * off.normalize())
                    }
                    _ => Some(aim),
                };
                if let Some(end) = end {
                    if self.scene.free(turn.exit, end, &self.except) {
                        out.push(Candidate {
                            turn,
                            legs: vec![turn.exit, end],
                            cost_m: turn.length_m(r) + turn.exit.distance(end),
                            exposure_m: 0.0,
                        });
                    }
                }
            }
            // via a node
            for (i, &node) in self.graph.nodes.iter().enumerate() {
                if !costs.dist[i].is_finite() {
                    continue;
                }
                let Some(turn) = smooth::start_turn(self.start, self.dir, r, side, node) else {
                    continue;
                };
                if !self.scene.free(turn.exit, node, &self.except) {
                    continue;
                }
                let mut legs = vec![turn.exit];
                legs.extend(costs.path(&self.graph, i));
                out.push(Candidate {
                    turn,
                    legs,
                    cost_m: turn.length_m(r) + turn.exit.distance(node) + costs.dist[i],
                    exposure_m: 0.0,
                });
            }
        }
        // the turn must keep clear too; near threats, the least exposure wins first
        let near_threat = !self.except.is_empty();
        let mut kept: Vec<Candidate> = Vec::with_capacity(out.len());
        for mut c in out {
            let arc = c.turn.points(self.start);
            if !arc.windows(2).all(|w| self.scene.free(w[0], w[1], &self.except)) {
                continue;
            }
            if near_threat {
                c.exposure_m = self.exposure(&arc) + self.exposure(&c.legs[..2.min(c.legs.len())]);
            }
            kept.push(c);
        }
        kept.sort_by(|a, b| a.exposure_m.round().total_cmp(&b.exposure_m.round()).then(a.cost_m.total_cmp(&b.cost_m)));
        kept
    }

    /// Checks a finished chain against the exact shapes, the fence and the vehicle limits.
    fn check(&self, segments: &[TimedBezier]) -> Result<(), Rejection> {
        let traj = Trajectory::from_segments(segments.to_vec());
        let poly = traj.flatten(CHECK_TOLERANCE_M);
        // entries after the path is first outside every threat are failures; before that it
        // is leaving a threat it started in
        let t_free = poly.iter().find(|(_, p)| self.field.coverage(*p) == 0).map_or(f64::INFINITY, |(t, _)| *t);
        if let Some(c) = crate::threat::crossings(&self.field, &poly).into_iter().find(|c| c.enter_t_s > t_free + 1e-9)
        {
            return Err(Rejection { t_s: c.enter_t_s, what: format!("it would enter threat {}", c.threat) });
        }
        if let Some(f) = self.scenario.fence.as_ref() {
            if let Some((t, _)) = poly.iter().find(|(_, p)| !f.contains(*p)) {
                return Err(Rejection { t_s: *t, what: "it would leave the fence".into() });
            }
        }
        let l = self.scenario.vehicle;
        let slack = 1.0 + 1e-6;
        for s in segments {
            let (m, _) = s.curve.min_deriv_sq();
            let v_lo = m.sqrt() / s.duration_s;
            let v_hi = s.speed(0.0).max(s.speed(1.0));
            let a = s.acceleration().length();
            let (at0, at1) = (s.tangential_accel(0.0), s.tangential_accel(1.0));
            let lateral = s.lateral_accel(s.curve.min_deriv_sq().1).abs();
            let ok = v_lo >= l.speed_min_mps / slack
                && v_hi <= l.speed_max_mps * slack
                && a <= l.accel_magnitude_max_mps2() * slack
                && lateral <= l.lateral_accel_max_mps2() * slack
                && at0.min(at1) >= l.accel_min_mps2 * slack - 1e-9
                && at0.max(at1) <= l.accel_max_mps2 * slack + 1e-9;
            if !ok {
                return Err(Rejection { t_s: s.t0_s, what: "it would break a vehicle limit".into() });
            }
        }
        Ok(())
    }

    /// The first candidate whose chain passes the check, or the best candidate's chain cut
    /// before its first failure.
    fn fly(&self, candidates: &[Candidate], end: EndRule) -> Option<(Vec<TimedBezier>, Vec<Vec2>, Option<Rejection>)> {
        let mut first_fail: Option<(Vec<TimedBezier>, Vec<Vec2>, Rejection)> = None;
        for c in candidates.iter().take(MAX_TRIES) {
            if self.scene.clock.expired() {
                break;
            }
            let mut legs = c.legs.clone();
            // the last leg runs a little into the arrival circle, so that arrival does not
            // hang on rounding
            if end == EndRule::Extend && legs.len() >= 2 {
                let n = legs.len();
                let d = (legs[n - 1] - legs[n - 2]).normalize_or_zero();
                legs[n - 1] += d * GOAL_OVERRUN_M;
            }
            let Some(segments) = smooth::build(self.start, &c.turn, &legs, self.flight, end) else {
                continue;
            };
            let mut polyline = vec![self.start];
            polyline.extend(legs.iter().copied());
            match self.check(&segments) {
                Ok(()) => return Some((segments, polyline, None)),
                Err(why) => {
                    if first_fail.is_none() {
                        first_fail = Some((segments, polyline, why));
                    }
                }
            }
        }
        let (segments, polyline, why) = first_fail?;
        let mut traj = Trajectory::from_segments(segments);
        traj.truncate_at((why.t_s - 1.0).max(0.0));
        Some((traj.segments().to_vec(), polyline, Some(why)))
    }

    /// The reachable point outside every obstacle nearest the arrival circle.
    fn closest_approach(&self) -> Option<Vec2> {
        let g = self.scenario.goal;
        let reach = self.graph.reachable(&self.scene, self.start, &self.except);
        let mut cands: Vec<(Vec2, bool)> =
            self.graph.nodes.iter().zip(&reach).filter(|(_, r)| **r).map(|(p, _)| (*p, true)).collect();
        let closest_on = |a: Vec2, b: Vec2| crate::geometry::closest_point_on_segment(g.center_m, a, b).0;
        for o in &self.scene.obstacles {
            for (a, b) in o.edges() {
                cands.push((closest_on(a, b), false));
            }
        }
        // where obstacle boundaries cross: the corners of the free region
        for (i, p) in self.scene.obstacles.iter().enumerate() {
            if self.scene.clock.expired() {
                return None;
            }
            for q in &self.scene.obstacles[i + 1..] {
                if !p.bbox.intersects(&q.bbox) {
                    continue;
                }
                for (a, b) in p.edges() {
                    for (c, d) in q.edges() {
                        if let Some(x) = segment_crossing(a, b, c, d) {
                            cands.push((x, false));
                        }
                    }
                }
            }
        }
        if let Some(f) = self.scenario.fence.as_ref() {
            let v = f.vertices_m();
            for i in 0..v.len() {
                cands.push((closest_on(v[i], v[(i + 1) % v.len()]), false));
            }
        }
        cands.retain(|(p, _)| !g.contains(*p) && self.scene.is_free_point(*p));
        cands.sort_by(|a, b| a.0.distance(g.center_m).total_cmp(&b.0.distance(g.center_m)));
        let mut reachable_nodes: Vec<Vec2> =
            self.graph.nodes.iter().zip(&reach).filter(|(_, r)| **r).map(|(p, _)| *p).collect();
        for (p, known) in cands {
            if self.scene.clock.expired() {
                return None;
            }
            if known || self.scene.free(self.start, p, &self.except) {
                return Some(p);
            }
            // a point on an obstacle boundary that can be reached is seen from a reachable
            // vertex near it (the ends of its own edge, at the latest): look from the nearest
            // few only, which keeps the search linear in the number of candidates
            let near = APPROACH_VIEWERS.min(reachable_nodes.len());
            if near == 0 {
                continue;
            }
            reachable_nodes.select_nth_unstable_by(near - 1, |a, b| a.distance(p).total_cmp(&b.distance(p)));
            if reachable_nodes[..near].iter().any(|u| self.scene.free(*u, p, &[])) {
                return Some(p);
            }
        }
        None
    }
}

/// Where segments `a`–`b` and `c`–`d` cross, if they do.
fn segment_crossing(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> Option<Vec2> {
    let (r, s) = (b - a, d - c);
    let den = r.perp_dot(s);
    if den.abs() <= 1e-12 * r.length() * s.length() {
        return None;
    }
    let t = (c - a).perp_dot(s) / den;
    let u = (c - a).perp_dot(r) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then(|| a + t * r)
}

/// Plans `scenario` with `method`'s obstacles, within `clock` (see [`Clock`]): a planning
/// that runs out of time flies nothing and says so.
pub(crate) fn plan(scenario: &Scenario, method: Setup<'_>, clock: Clock) -> BaselinePath {
    let name = method.name;
    let mut out = plan_within(scenario, method, clock.clone());
    if clock.expired() {
        out_of_time(scenario, name, &mut out);
    }
    out
}

/// `out`, made the path of a planning that ran out of time: the start alone, no arrival,
/// and the reason.
pub(crate) fn out_of_time(scenario: &Scenario, name: &str, out: &mut BaselinePath) {
    out.segments.clear();
    out.polyline_m = vec![scenario.start.position_m];
    out.reached_goal = scenario.goal.contains(scenario.start.position_m);
    out.closest_approach_m = None;
    out.reason = Some(format!(
        "stopped after the planning-time limit of {} s: the {name} path search did not finish",
        scenario.planner.max_planning_time_s
    ));
}

fn plan_within(scenario: &Scenario, method: Setup<'_>, clock: Clock) -> BaselinePath {
    let (clearance, radius) = clearance_m(scenario);
    let planner = Planner::new(scenario, method.obstacles, radius, clock);
    let mut notes = vec![format!(
        "{} keeps {:.2} km from every threat (1.25 × the fillet radius of {:.2} km at {:.0} km/h); gaps narrower than {:.2} km count as closed",
        method.name,
        m_to_km(clearance),
        m_to_km(radius),
        crate::units::mps_to_kmh(scenario.start.speed_mps().max(scenario.planner.cruise_speed_mps)),
        m_to_km(2.0 * clearance)
    )];
    if scenario.has_moving_threats() {
        notes.push(format!(
            "{} is a static method: it does not avoid moving threats; their tracks and any collisions are still recorded",
            method.name
        ));
    }
    let inside: Vec<usize> = (0..planner.field.len())
        .filter(|&k| planner.field.shape(k).contains(planner.start))
        .map(|k| planner.field.id(k))
        .collect();
    if !inside.is_empty() {
        notes.push(format!(
            "the start lies inside threat{} {}; the path leaves by the least exposure its first turn allows",
            if inside.len() > 1 { "s" } else { "" },
            id_list(&inside)
        ));
    }
    let mut out = BaselinePath {
        segments: Vec::new(),
        polyline_m: vec![planner.start],
        reached_goal: false,
        reason: None,
        notes,
        clearance_m: clearance,
        closest_approach_m: None,
    };
    if scenario.goal.contains(planner.start) {
        out.reached_goal = true;
        return out;
    }
    // every turn dips the speed by a hair and regains it: a vehicle that cannot both slow
    // down and speed up cannot fly it
    let l = scenario.vehicle;
    if l.accel_min_mps2 >= 0.0 || l.accel_max_mps2 <= 0.0 {
        out.reason = Some(format!(
            "{} needs a vehicle that can both slow down and speed up (vehicle.accel_mps2 with min < 0 < max, got [{}, {}]): its turns dip the speed slightly and regain it",
            method.name, l.accel_min_mps2, l.accel_max_mps2
        ));
        return out;
    }

    let to_goal = planner.graph.costs_to(&planner.scene, Target::Goal);
    let cands = planner.candidates(&to_goal, Target::Goal);
    if !cands.is_empty() {
        if let Some((segments, polyline, failure)) = planner.fly(&cands, EndRule::Extend) {
            out.segments = segments;
            out.polyline_m = polyline;
            match failure {
                None => out.reached_goal = true,
                Some(why) => {
                    out.reason = Some(format!(
                        "the smoothed path could not keep clear ({} at t = {:.0} s); it stops 1 s before",
                        why.what, why.t_s
                    ));
                }
            }
            return out;
        }
    }

    // the arrival circle cannot be reached: fly to the closest safe approach
    let why = (method.why_unreachable)(&planner.scene, &planner.field);
    let Some(approach) = planner.closest_approach() else {
        out.reason = Some(format!("{why}; no safe way leads away from the start"));
        return out;
    };
    let to_point = planner.graph.costs_to(&planner.scene, Target::Point(approach));
    let cands = planner.candidates(&to_point, Target::Point(approach));
    let gap_m = scenario.goal.signed_distance_m(approach);
    match planner.fly(&cands, EndRule::Fixed) {
        Some((segments, polyline, failure)) => {
            out.segments = segments;
            out.polyline_m = polyline;
            out.closest_approach_m = Some(gap_m);
            out.reason = Some(match failure {
                None => format!(
                    "{why}; the path ends at the closest safe approach, {:.2} km from the arrival circle",
                    m_to_km(gap_m)
                ),
                Some(f) => format!(
                    "{why}; the path to the closest safe approach could not keep clear ({} at t = {:.0} s) and stops 1 s before",
                    f.what, f.t_s
                ),
            });
        }
        None => out.reason = Some(format!("{why}; no flyable way leads to the closest safe approach")),
    }
    out
}

/// A pilot that flies a precomputed chain: each horizon is the rest of the chain from the
/// present time, cut to the next few segments (at least 30 s of flight), so that the closed
/// loop of [`crate::sim`] records arrival, moving threats, separation and metrics exactly as
/// for the Through-out planner.
#[derive(Debug, Clone)]
pub struct Scripted {
    chain: Vec<TimedBezier>,
    cursor: usize,
}

impl Scripted {
    /// Pilot flying `chain` (a C1 chain starting at `t = 0`).
    #[must_use]
    pub fn new(chain: Vec<TimedBezier>) -> Self {
        Self { chain, cursor: 0 }
    }

    /// Pilot flying `chain`, planned in the plane, with its altitude given: level at the
    /// start's altitude, or where altitude is planned the lowest climb-limited profile over
    /// the ground. Where the ground rises faster than the vehicle can climb the chain is cut
    /// before it, and the second value says why.
    #[must_use]
    pub fn over_ground(scenario: &Scenario, chain: Vec<TimedBezier>) -> (Self, Option<String>) {
        let start = scenario.start;
        let (chain, cut) = super::vertical::give_altitude(scenario, chain, start.altitude_m, start.climb_mps);
        (Self::new(chain), cut)
    }
}

/// Segments per scripted horizon, at least.
const SCRIPT_SEGMENTS: usize = 3;
/// Flight time per scripted horizon, at least, s.
const SCRIPT_SPAN_S: f64 = 30.0;

impl Pilot for Scripted {
    fn plan(
        &mut self,
        _state: VehicleState,
        t_s: f64,
        _known: &[MovingState],
        _previous: &[TimedBezier],
    ) -> HorizonPlan {
        while self.cursor < self.chain.len() && self.chain[self.cursor].t1_s() <= t_s + 1e-9 {
            self.cursor += 1;
        }
        let mut segments = Vec::new();
        for seg in &self.chain[self.cursor..] {
            let piece = if seg.t0_s < t_s { seg.split_at_time(t_s).1 } else { *seg };
            segments.push(piece);
            if segments.len() >= SCRIPT_SEGMENTS && piece.t1_s() >= t_s + SCRIPT_SPAN_S {
                break;
            }
        }
        HorizonPlan {
            segments,
            evaluations: 0,
            solves_at_budget: 0,
            feasible: true,
            fallback: false,
            replan_after_s: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::QuadBezier;

    #[test]
    fn scripted_pilot_returns_the_rest_of_its_chain() {
        let a = TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(100.0, 0.0)), 0.0, 10.0);
        let b = TimedBezier::new(QuadBezier::line(Vec2::new(100.0, 0.0), Vec2::new(200.0, 0.0)), 10.0, 10.0);
        let mut p = Scripted::new(vec![a, b]);
        let s = VehicleState::at(Vec2::ZERO, Vec2::new(10.0, 0.0), 0.0, 0.0);
        let h = p.plan(s, 5.0, &[], &[]);
        assert_eq!(h.segments.len(), 2);
        assert!((h.segments[0].curve.p0 - Vec2::new(50.0, 0.0)).length() < 1e-9);
        assert!(p.plan(s, 20.0, &[], &[]).segments.is_empty());
    }

    #[test]
    fn crossing_segments_meet_once() {
        let x = segment_crossing(Vec2::ZERO, Vec2::new(2.0, 2.0), Vec2::new(0.0, 2.0), Vec2::new(2.0, 0.0));
        assert!(x.is_some_and(|p| (p - Vec2::ONE).length() < 1e-12));
        assert!(segment_crossing(Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE).is_none());
    }
}
