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
use super::velocity_obstacle::{AbsoluteCone, risk};
use crate::geometry::{Aabb, TimedBezier, Vec2};
use crate::objective::chain::ChainFrame;
use crate::objective::terms::ChordCost;
use crate::objective::{Avoidance, HorizonSettings, HorizonSpec, PredictedMover, Terminal};
use crate::scenario::Scenario;
use crate::sim::{HorizonPlan, Pilot};
use crate::solver::SolverSettings;
use crate::threat::{MovingState, ThreatField};
use crate::vehicle::VehicleState;
use std::time::Instant;

/// Chords per segment for the exact cost.
const CHORDS: usize = 16;
/// Clearance samples per segment.
const MOVER_SAMPLES: usize = 8;
/// Clearance kept from static threats the route does not cross, m.
const KEEP_OUT_CLEARANCE_M: f64 = 30.0;
/// Growth of the required clearance with prediction time, m/s: an allowance for threats that
/// manoeuvre away from their constant-velocity prediction.
const CLEARANCE_GROWTH_MPS: f64 = 1.0;
/// Largest such allowance, m.
const CLEARANCE_GROWTH_CAP_M: f64 = 1_500.0;

/// The route with its cost-to-go, densified for the terminal cost.
#[derive(Debug, Clone)]
struct Guidance {
    route: Route,
    points: Vec<Vec2>,
    s_m: Vec<f64>,
    remaining_m: Vec<f64>,
}

impl Guidance {
    fn new(route: Route, field: &ThreatField, exposure_weight: f64, spacing_m: f64) -> Self {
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
        Self { route, points, s_m, remaining_m }
    }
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
}

impl<'a> ThroughOut<'a> {
    /// Prepares the planner: static threat field and, unless disabled, the global route.
    #[must_use]
    pub fn new(scenario: &'a Scenario) -> Self {
        Self::with_deadline(scenario, None)
    }

    /// As [`ThroughOut::new`], with a wall-time deadline for the global route searches (the
    /// first one and any reroute): a search that does not finish in time leaves the
    /// horizons without guidance, flying by the straight distance to the arrival circle.
    #[must_use]
    pub fn with_deadline(scenario: &'a Scenario, deadline: Option<Instant>) -> Self {
        let field = scenario.static_field();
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
        };
        // from inside the arrival circle there is nothing to plan (and no route to search)
        if scenario.goal.contains(scenario.start.position_m) {
            me.notes.push("the start lies inside the arrival circle: the mission is complete before it starts".into());
        } else if p.global_guidance {
            me.reroute(scenario.start.position_m);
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

    fn route_problem(&self, from: Vec2) -> RouteProblem<'_> {
        let s = self.scenario;
        RouteProblem {
            field: &self.field,
            exposure_weight: s.planner.exposure_weight,
            goal: s.goal,
            fence: s.fence.as_ref(),
            start_m: from,
            region: RouteProblem::default_region(s.area, from, s.goal, s.fence.as_ref()),
        }
    }

    fn reroute(&mut self, from: Vec2) {
        let problem = self.route_problem(from);
        match global::plan_route_until(&problem, self.deadline) {
            Ok(route) => {
                self.guidance = Some(Guidance::new(
                    route,
                    &self.field,
                    self.scenario.planner.exposure_weight,
                    0.5 * self.segment_length_m,
                ));
                self.progress_s = 0.0;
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

    fn terminal(&self, guide: Option<&Guidance>, p0: Vec2) -> Terminal {
        let goal = self.scenario.goal;
        let Some(g) = guide else {
            return Terminal::GoalDistance { center_m: goal.center_m, radius_m: goal.radius_m };
        };
        let n = self.scenario.planner.horizon_segments as f64;
        let s_now = g.route.project(p0, (self.progress_s - self.segment_length_m).max(0.0));
        let s_end = s_now + (n + 2.0) * self.segment_length_m;
        let mut points = Vec::new();
        let mut remaining_m = Vec::new();
        for (i, s) in g.s_m.iter().enumerate() {
            if *s > s_now && *s <= s_end {
                points.push(g.points[i]);
                remaining_m.push(g.remaining_m[i]);
            }
        }
        let last = g.points.len().saturating_sub(1);
        let direct = points.is_empty() || g.s_m.get(last).is_some_and(|s| *s <= s_end);
        if points.is_empty() {
            if let (Some(q), Some(r)) = (g.points.last(), g.remaining_m.last()) {
                points.push(*q);
                remaining_m.push(*r);
            }
        }
        Terminal::Route { points, remaining_m, direct }
    }
}

impl ThroughOut<'_> {
    /// Static threats near `region` that the route ahead does not cross and that do not
    /// contain `p0`: the horizon evades them by constraint (eq. 9, `d > r`).
    fn keep_out(&self, p0: Vec2, region: Aabb) -> Vec<crate::threat::Shape> {
        let Some(g) = &self.guidance else {
            return Vec::new();
        };
        let n = self.scenario.planner.horizon_segments as f64;
        let s_now = g.route.project(p0, (self.progress_s - self.segment_length_m).max(0.0));
        let s_end = s_now + (n + 3.0) * self.segment_length_m;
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
        let s = self.scenario;
        let p = &s.planner;
        let n = p.horizon_segments;
        let l = s.vehicle;
        let p0 = state.position_m;
        let t_nom = p.segment_time_s;
        let len = self.segment_length_m;

        // progress along the route; reroute when far off it
        if let Some(g) = &self.guidance {
            let s_now = g.route.project(p0, (self.progress_s - len).max(0.0));
            let off = g.route.point_at(s_now).distance(p0);
            if off > (2.0 * len).max(3_000.0) {
                self.reroute(p0);
            } else {
                self.progress_s = self.progress_s.max(s_now);
            }
        }
        let frame = ChainFrame {
            p0_m: p0,
            v0_mps: state.velocity_mps,
            t0_s: t_s,
            segments: n,
            length_scale_m: len,
            time_scale_s: t_nom,
        };
        let dur_bounds = ((0.05 * t_nom).max(5.0), 2.0 * t_nom);

        // starts: the previous plan, the route ahead, straight on
        let mut starts: Vec<Vec<f64>> = Vec::new();
        let route_start = self.guidance.as_ref().map(|g| {
            let s_now = g.route.project(p0, (self.progress_s - len).max(0.0));
            let ends: Vec<Vec2> = (1..=n).map(|k| g.route.point_at(s_now + k as f64 * len)).collect();
            ends
        });
        // the previous plan, minus the sliver of its first segment left before the next tick
        let kept: Vec<&TimedBezier> = previous.iter().filter(|sg| sg.duration_s >= dur_bounds.0).take(n).collect();
        if !kept.is_empty() {
            let mut ends: Vec<Vec2> = kept.iter().map(|sg| sg.curve.p2).collect();
            let mut durs: Vec<f64> = kept.iter().map(|sg| sg.duration_s.clamp(dur_bounds.0, dur_bounds.1)).collect();
            while ends.len() < n {
                let last = *ends.last().unwrap_or(&p0);
                let v = kept.last().map_or(state.velocity_mps, |sg| sg.velocity(1.0));
                ends.push(last + t_nom * v);
                durs.push(t_nom);
            }
            starts.push(frame.encode(&ends, &durs));
        }
        if let Some(ends) = &route_start {
            starts.push(frame.encode(ends, &vec![t_nom; n]));
        }
        let straight: Vec<Vec2> = (1..=n).map(|k| p0 + (k as f64 * t_nom) * state.velocity_mps).collect();
        let fallback = frame.encode(&straight, &vec![t_nom; n]);
        // straight on is always the last start: it meets the vehicle limits, so a solve from
        // it stays near them when the other starts end outside (it is only tried when they
        // fail)
        starts.push(fallback.clone());

        // nearby static threats and the terminal cost
        let reach = n as f64 * dur_bounds.1 * l.speed_max_mps;
        let mut region = Aabb::around(p0, reach);
        let terminal = self.terminal(self.guidance.as_ref(), p0);
        if let Terminal::Route { points, .. } = &terminal {
            for q in points {
                region = region.including(*q);
            }
        }
        let cost = local_cost(&self.field, s, region);
        let keep_out = self.keep_out(p0, region);

        // moving threats: clearance constraints for those that can come near, eq. 16 when risky
        let horizon_s = n as f64 * dur_bounds.1;
        let mut movers = Vec::new();
        let mut risky = false;
        for m in known {
            let r = m.radius_m + p.safety_margin_m;
            let reach_m = horizon_s * (l.speed_max_mps + m.velocity_mps.length()) + r + CLEARANCE_GROWTH_CAP_M;
            if m.position_m.distance(p0) <= reach_m {
                movers.push(PredictedMover {
                    position_m: m.position_m,
                    velocity_mps: m.velocity_mps,
                    clearance_m: r,
                    growth_mps: CLEARANCE_GROWTH_MPS,
                    growth_cap_m: CLEARANCE_GROWTH_CAP_M,
                    t_ref_s: t_s,
                });
            }
            let mu = risk(p0, state.velocity_mps, m.position_m, m.velocity_mps, r);
            let cone = AbsoluteCone::new(p0, m.position_m, m.velocity_mps, r);
            if mu > p.risk_threshold && cone.contains(state.velocity_mps) {
                risky = true;
            }
        }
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
            settings: HorizonSettings {
                chords: CHORDS,
                mover_samples: MOVER_SAMPLES,
                cruise_speed_mps: p.cruise_speed_mps,
                speed_preference_m: 0.04 * len,
                duration_preference_m: 0.01 * len,
                duration_bounds_s: dur_bounds,
            },
        };
        if std::env::var("UAV_DEBUG").is_ok() {
            let prob = crate::objective::HorizonProblem::new(spec.clone());
            for (i, st) in starts.iter().enumerate() {
                use crate::solver::NlpProblem;
                let f = prob.objective(st, None);
                let out = crate::solver::solve(&prob, st, &self.solver);
                eprintln!(
                    "  start {i}: f0 {:.1} -> f {:.1} status {:?} evals {} viol {:?} x {:?}",
                    f,
                    out.objective,
                    out.status,
                    out.evaluations,
                    prob.violations(&out.x),
                    out.x.iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>()
                );
            }
            if let Terminal::Route { points, remaining_m, .. } = &spec.terminal {
                eprintln!(
                    "  window {:?}",
                    points
                        .iter()
                        .zip(remaining_m)
                        .map(|(q, r)| (
                            (q.x / 100.0).round() / 10.0,
                            (q.y / 100.0).round() / 10.0,
                            (r / 100.0).round() / 10.0
                        ))
                        .collect::<Vec<_>>()
                );
            }
        }
        horizon::solve(spec, &starts, fallback, &self.solver)
    }
}
