//! The nonlinear program of one receding horizon (paper eqs. 5–9 and 16).
//!
//! Decision vector and C1 chain: see [`chain`]. Objective, in metres of equivalent flight:
//!
//! - the exact mission cost of the horizon's segments, each flattened into chords
//!   ([`terms::ChordCost`]), up to the arrival circle;
//! - a terminal cost-to-go at the horizon's end ([`Terminal`]): the global search's remaining
//!   cost (default) or the straight distance to the arrival circle (the paper's `d_last-f`);
//! - weak preferences for the cruise speed and the nominal segment duration, which only break
//!   ties along directions the mission cost does not see, and a cost on time lost against the
//!   cruise speed where the planner asks for one (`HorizonSettings::slowdown_weight`: without
//!   it a planner dodges a crossing threat by waiting, which keeps the path short but the
//!   flight long);
//! - with moving threats whose predictions the planner trusts, their charge on the
//!   cost-to-go's chord ([`ahead`]);
//! - while a moving threat is a risk, the paper's eq. 16 avoidance costs: `β·|sin Δη|` (RMS
//!   heading change from the horizon's start) and `γ·|Δv|/(v_max − v_min)` (speed changes),
//!   scaled by the area diagonal as the paper normalises its distance term.
//!
//! Inequality constraints, all scaled to order one: speed within `[v_min, v_max]` over each
//! whole segment (exactly: `|B'|²` is a convex quadratic in `u`), tangential acceleration
//! within `[a_min, a_max]` (exactly: it is monotone along a segment), acceleration magnitude
//! and lateral acceleration (bank) limits, the fence (the control points stay inside it, so the
//! convex-hull property keeps the whole curve inside), clearance from predicted moving
//! threats at sample times, and clearance from the static threats that are to be evaded.
//!
//! The last is the paper's eq. 9, read as it is written: threats the global route does not
//! cross are to be evaded, `d > r`, a hard constraint (a soft minimum of the signed distance
//! over each segment's sample points, and over its closest approaches to the threat's
//! corners and to arcs and edges the samples could miss, stays above a small clearance);
//! threats the route must cross are left to the exposure cost, which drives the crossing to
//! its cheapest, `d → r`. Evading by constraint rather than by cost matters for the solver:
//! the exact exposure of a path grazing a threat grows like the square root of the
//! penetration, a wall that SQP handles poorly, while a distance constraint is smooth and
//! linearises well.

pub mod ahead;
pub mod chain;
mod rows;
pub mod side;
pub mod terms;
pub mod turn;
mod vertical;
pub mod volume_cost;

pub use vertical::{Terminal3, VerticalSpec};

use crate::geometry::{Aabb, QuadBezier, Vec2, Vec3};
use crate::scenario::Fence;
use crate::solver::NlpProblem;
use crate::threat::{BoundaryPiece, Shape};
use crate::vehicle::VehicleLimits;
use ahead::Ahead;
use chain::{ChainFrame, ChainSegment, MAX_VARS};
use std::cell::RefCell;
use terms::ChordCost;

/// Cost-to-go from the end of a horizon.
#[derive(Debug, Clone, PartialEq)]
pub enum Terminal {
    /// Straight distance to the arrival circle (the paper's literal eq. 5 term).
    GoalDistance {
        /// Centre of the arrival circle, m.
        center_m: Vec2,
        /// Arrival radius, m.
        radius_m: f64,
    },
    /// Remaining cost along the global route: the least of `cost(p → q_k) + R_k` over a
    /// window of route points `q_k` with remaining costs `R_k`, and, once the window reaches
    /// the end of the route, of flying straight into the arrival circle.
    Route {
        /// Route points, m.
        points: Vec<Vec2>,
        /// Remaining mission cost from each point, m.
        remaining_m: Vec<f64>,
        /// Whether flying straight into the arrival circle is a candidate (only when the
        /// window reaches the end of the route, so that every threat on the way is known).
        direct: bool,
    },
}

impl Terminal {
    /// Cost-to-go from `p`; adds its gradient into `grad` when given.
    pub fn eval(&self, cost: &ChordCost, p: Vec2, grad: Option<&mut Vec2>) -> f64 {
        let mut unused = 0.0;
        self.eval_ahead(cost, &Ahead::NONE, p, grad.map(|g| (g, &mut unused)))
    }

    /// [`Terminal::eval`] with the chords to route points also charged for the moving threats
    /// they run into ([`Ahead`]); adds the gradient in `p` and in the horizon's end time into
    /// `grad` when given.
    pub fn eval_ahead(&self, cost: &ChordCost, ahead: &Ahead<'_>, p: Vec2, grad: Option<(&mut Vec2, &mut f64)>) -> f64 {
        match self {
            Terminal::GoalDistance { center_m, radius_m } => {
                let d = p - *center_m;
                let len = d.length();
                if len <= *radius_m {
                    return 0.0;
                }
                if let Some((g, _)) = grad {
                    *g += d / len;
                }
                len - radius_m
            }
            Terminal::Route { points, remaining_m, direct } => {
                let mut best_grad = Vec2::ZERO;
                let mut first_t = 0.0;
                let first = if *direct {
                    let (a, ga, gt) = ahead.to_circle(p, cost.goal());
                    first_t = gt;
                    let c = cost.to_goal(p, Some(&mut best_grad)) + a;
                    best_grad += ga;
                    c
                } else {
                    f64::INFINITY
                };
                let (best, (g, gt)) = cheapest_route_point(
                    remaining_m,
                    |k| p.distance(points[k]),
                    |k| {
                        let mut g = Vec2::ZERO;
                        let mut unused = Vec2::ZERO;
                        let c = cost.chord(p, points[k], Some((&mut g, &mut unused)));
                        let (a, ga, gt) = ahead.chord(p, points[k]);
                        (c + a, (g + ga, gt))
                    },
                    (first, (best_grad, first_t)),
                );
                if let Some((out, out_t)) = grad {
                    *out += g;
                    *out_t += gt;
                }
                best
            }
        }
    }
}

/// The least of `chord(k) + remaining[k]` over a route window and `best` (the cost of flying
/// straight into the arrival circle, or `∞`), with the gradient that goes with it.
///
/// A chord costs at least its length, so `distance(k) + R_k` bounds each point's cost from
/// below: trying the points in the order of that bound, the first chord clear of threats ends
/// the search. (The order is kept on the stack; a window longer than it, which no horizon of
/// a few segments has, tries the points beyond it in route order afterwards.)
pub(crate) fn cheapest_route_point<G: Copy>(
    remaining_m: &[f64],
    distance: impl Fn(usize) -> f64,
    mut chord: impl FnMut(usize) -> (f64, G),
    best: (f64, G),
) -> (f64, G) {
    let (mut best, mut best_grad) = best;
    let mut order = [(0.0, 0usize); SORTED_ROUTE_POINTS];
    let mut count = 0;
    for (k, r) in remaining_m.iter().enumerate().take(SORTED_ROUTE_POINTS) {
        let bound = distance(k) + r;
        if bound < best {
            order[count] = (bound, k);
            count += 1;
        }
    }
    let order = &mut order[..count];
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut consider = |k: usize, best: &mut f64, best_grad: &mut G| {
        let (c, g) = chord(k);
        let c = c + remaining_m[k];
        if c < *best {
            *best = c;
            *best_grad = g;
        }
    };
    for &(bound, k) in order.iter() {
        if bound >= best {
            break;
        }
        consider(k, &mut best, &mut best_grad);
    }
    for (k, r) in remaining_m.iter().enumerate().skip(SORTED_ROUTE_POINTS) {
        if distance(k) + r < best {
            consider(k, &mut best, &mut best_grad);
        }
    }
    (best, best_grad)
}

/// A moving threat as the planner predicts it: constant velocity from its present state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictedMover {
    /// Centre at `t_ref_s`, m.
    pub position_m: Vec2,
    /// Velocity, m/s.
    pub velocity_mps: Vec2,
    /// Radius plus safety margin, m.
    pub clearance_m: f64,
    /// Growth of the required clearance per second of prediction, m/s (manoeuvre allowance).
    pub growth_mps: f64,
    /// Largest manoeuvre allowance, m.
    pub growth_cap_m: f64,
    /// Time of the observation, s.
    pub t_ref_s: f64,
}

impl PredictedMover {
    fn required_m(&self, t_s: f64) -> (f64, f64) {
        let g = self.growth_mps * (t_s - self.t_ref_s).max(0.0);
        if g >= self.growth_cap_m {
            (self.clearance_m + self.growth_cap_m, 0.0)
        } else {
            (self.clearance_m + g, self.growth_mps)
        }
    }
}

/// The eq. 16 avoidance costs, active while a moving threat is a risk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Avoidance {
    /// β: weight of heading change.
    pub heading_weight: f64,
    /// γ: weight of speed change.
    pub speed_weight: f64,
    /// Length that turns the dimensionless eq. 16 terms into metres (the area diagonal).
    pub scale_m: f64,
    /// Unit vector of the heading at the start of the horizon.
    pub heading0: Vec2,
}

/// Tuning of the horizon program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HorizonSettings {
    /// Chords per segment for the cost.
    pub chords: usize,
    /// Sample points per segment for the clearance from static threats to evade (at most
    /// 64), to which each segment's closest approaches to nearby corners, and to arcs and
    /// edges that the samples could miss by more than 10 m, are added.
    pub keep_out_samples: usize,
    /// Sample times per segment for moving-threat clearance (at most 64), aggregated by a
    /// soft minimum into one constraint per segment and threat.
    pub mover_samples: usize,
    /// Preferred airspeed, m/s.
    pub cruise_speed_mps: f64,
    /// Weight of the cruise-speed preference, m per unit squared relative deviation.
    pub speed_preference_m: f64,
    /// Weight of time lost against the cruise speed, per metre of lost distance (1: a second
    /// lost costs as much as flying a second at cruise speed).
    pub slowdown_weight: f64,
    /// Whether the cost-to-go's chords are charged for the moving threats they run into as
    /// predicted ([`ahead::Ahead`]): only when the predictions can be trusted that far.
    pub look_ahead: bool,
    /// Weight of the nominal-duration preference, m per unit squared relative deviation.
    pub duration_preference_m: f64,
    /// Shortest and longest segment duration, s.
    pub duration_bounds_s: (f64, f64),
}

/// Everything one horizon needs.
#[derive(Debug, Clone)]
pub struct HorizonSpec {
    /// Start state and scaling of the chain.
    pub frame: ChainFrame,
    /// Vehicle limits.
    pub limits: VehicleLimits,
    /// Exact cost over the nearby static threats, with λ and the arrival circle.
    pub cost: ChordCost,
    /// Cost-to-go at the horizon's end.
    pub terminal: Terminal,
    /// Predicted moving threats to keep clear of.
    pub movers: Vec<PredictedMover>,
    /// Hard inclusion boundary.
    pub fence: Option<Fence>,
    /// Static threats to evade (keep at least `keep_out_clearance_m` outside).
    pub keep_out: Vec<Shape>,
    /// Clearance from the threats to evade, m.
    pub keep_out_clearance_m: f64,
    /// Eq. 16 costs, when avoidance is active.
    pub avoidance: Option<Avoidance>,
    /// Shortest total duration of the horizon, s: while a moving threat is on a collision
    /// course, the horizon must reach past the closest approach, so the dodge is planned now
    /// instead of pushed beyond the horizon's end.
    pub min_total_s: Option<f64>,
    /// Tuning.
    pub settings: HorizonSettings,
    /// Where altitude is planned: the 3-D cost, cost-to-go and rows. The plane's `cost`
    /// then only gives the arrival circle, and its `terminal` and `keep_out` are unused.
    pub vertical: Option<VerticalSpec>,
    /// Sides to keep past moving threats: among plans that meet every constraint, one that
    /// passes each of these threats this way is preferred ([`HorizonProblem::keeps_sides`]).
    pub sides: Vec<side::KeepSide>,
    /// Where loops are to be kept a last resort: the tangents of the flight's last
    /// [`turn::LOOP_WINDOW_S`] ([`turn::tangents`]); among plans that meet every constraint,
    /// one that completes no loop after them is preferred ([`HorizonProblem::completes_loop`]).
    /// `None`: no rule (no moving threat in reach, where no replan carries on a turn).
    pub loop_guard: Option<Vec<(f64, Vec2)>>,
}

/// Route points of the cost-to-go window tried in the order of their lower bounds.
const SORTED_ROUTE_POINTS: usize = 64;
/// Kinematic rows per segment, at most: v_max, v_min, |a|, lateral, a_t max, a_t min.
const PER_SEGMENT: usize = 6;
/// Beyond this gap between boxes a static threat to evade cannot bind, m.
const FAR_M: f64 = 2_000.0;
/// Tolerance of the ground rows and the rows of the volumes to evade, in the rows' units
/// (length over the length scale: centimetres, where the clearances have tens of metres of
/// margin). The horizon accepts them to it (see `planner::horizon`), and the solver is told
/// so: it then stops on such a row met within it instead of creeping along it a rounding
/// error outside, which 3-D solves under a floor did for half their evaluations.
pub const GROUND_ROW_TOL: f64 = 1e-5;

/// Soft-minimum samples farther above the smallest than this many temperatures are left
/// out: their weight is below `e^−30 ≈ 1e−13`.
const SOFTMIN_CUTOFF: f64 = 30.0;
/// Below this much a closest approach to a threat to evade can hide between two regular
/// samples, the approach is not sampled itself, m (against a clearance of tens of metres).
const SAMPLING_TOL_M: f64 = 10.0;
/// Most clearance samples per segment and moving threat.
const MAX_MOVER_SAMPLES: usize = 64;
/// Smoothing of the slowdown hinge, m.
const SLOWDOWN_SMOOTHING_M: f64 = 10.0;
/// Temperature of the soft minimum over sample points, m.
const SOFTMIN_M: f64 = 20.0;

/// Largest violation of each group of constraints (≤ 0 when the group is met).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violations {
    /// Vehicle limits and the fence.
    pub vehicle: f64,
    /// Evasion of static threats the route does not cross.
    pub keep_out: f64,
    /// Clearance from moving threats.
    pub clearance: f64,
    /// Clearance from the ground and the ceiling (altitude planned).
    pub terrain: f64,
}

/// [`HorizonSpec`] as a [`NlpProblem`].
#[derive(Debug)]
pub struct HorizonProblem {
    spec: HorizonSpec,
    /// Which kinematic rows are not implied by the others (see [`HorizonProblem::new`]).
    kinematic_rows: [bool; PER_SEGMENT],
    /// How many rows each group has.
    layout: rows::RowLayout,
    keep_out_boxes: Vec<Aabb>,
    /// Boundary pieces of each threat to evade, sampled at each segment's closest approach.
    keep_out_pieces: Vec<Vec<BoundaryPiece>>,
    chain: RefCell<Vec<ChainSegment>>,
    /// Keep-out samples of one threat (signed distance or weight, gradient, segment, u),
    /// kept between evaluations so that the inner loop does not allocate.
    keep_out_buffer: RefCell<Vec<(f64, Vec2, usize, f64)>>,
    /// Keep-out sample points of the chain (point, segment, u, bound), shared by the threats.
    keep_out_points: RefCell<Vec<(Vec2, usize, f64, f64)>>,
    /// Footprint pieces of each volume to evade (altitude planned).
    keep_out3_pieces: Vec<Vec<BoundaryPiece>>,
    /// Terrain samples of one segment (weight, slope of the lowest safe altitude, u).
    terrain_buffer: RefCell<Vec<(f64, Vec2, f64)>>,
    /// Sample points and samples of the volumes to evade.
    keep_out3_buffers: RefCell<KeepOut3Buffers>,
    /// Each row's tolerance ([`NlpProblem::row_tolerance`]).
    row_tolerances: Vec<f64>,
}

/// The buffers of the rows of the volumes to evade, kept between evaluations.
#[derive(Debug, Default)]
pub(super) struct KeepOut3Buffers {
    /// Sample points of the chain (point, segment, u), shared by the volumes.
    pub points: Vec<(Vec3, usize, f64)>,
    /// One volume's samples (signed distance or weight, gradient, segment, u).
    pub samples: Vec<(f64, Vec3, usize, f64)>,
}

/// Partial derivatives of a scalar with respect to one segment's `a = B'(0)`, `b = B'(1)` and
/// duration.
#[derive(Debug, Clone, Copy, Default)]
struct SegGrad {
    a: Vec2,
    b: Vec2,
    t: f64,
}

impl HorizonProblem {
    /// Wraps a spec.
    #[must_use]
    pub fn new(spec: HorizonSpec) -> Self {
        // Rows implied by the acceleration-magnitude row are left out: fewer constraints make
        // each SQP iteration cheaper. Tangential acceleration never exceeds the magnitude, so a
        // tangential bound equal to the magnitude bound is implied, and so is the bank limit
        // when g·tan φ is at least the magnitude bound.
        let l = &spec.limits;
        let a_mag = l.accel_magnitude_max_mps2();
        let kinematic_rows =
            [true, true, true, l.lateral_accel_max_mps2() < a_mag, l.accel_max_mps2 < a_mag, -l.accel_min_mps2 < a_mag];
        let keep_out_boxes = spec.keep_out.iter().map(Shape::bounding_box).collect();
        let keep_out_pieces = spec.keep_out.iter().map(Shape::boundary_pieces).collect();
        let layout = rows::RowLayout {
            segments: spec.frame.segments,
            kinematic: kinematic_rows.iter().filter(|k| **k).count(),
            fence: spec.fence.as_ref().map_or(0, |f| 2 * f.halfplanes().len()),
            movers: spec.movers.len(),
            keep_out: spec.keep_out.len(),
            min_total: usize::from(spec.min_total_s.is_some()),
            vertical: if spec.vertical.is_some() { vertical::VERTICAL_ROWS } else { 0 },
            terrain: usize::from(spec.vertical.is_some()),
            keep_out3: spec.vertical.as_ref().map_or(0, |v| v.keep_out.len()),
        };
        let keep_out3_pieces =
            spec.vertical.as_ref().map_or_else(Vec::new, |v| vertical::keep_out3_pieces(&v.keep_out));
        // the ground rows and the volumes' rows (the last ones) at their own tolerance, the
        // others at the solver's
        let total = layout.total();
        let mut row_tolerances = vec![crate::solver::slsqp::FEASIBILITY_TOL; total];
        for (kind, range) in layout.groups() {
            if kind == rows::RowKind::Terrain {
                row_tolerances[range].fill(GROUND_ROW_TOL);
            }
        }
        row_tolerances[total - layout.keep_out3..].fill(GROUND_ROW_TOL);
        Self {
            row_tolerances,
            spec,
            kinematic_rows,
            layout,
            keep_out_boxes,
            keep_out_pieces,
            chain: RefCell::new(Vec::with_capacity(chain::MAX_SEGMENTS)),
            keep_out_buffer: RefCell::new(Vec::with_capacity(chain::MAX_SEGMENTS * 64)),
            keep_out_points: RefCell::new(Vec::with_capacity(chain::MAX_SEGMENTS * 64)),
            keep_out3_pieces,
            terrain_buffer: RefCell::new(Vec::new()),
            keep_out3_buffers: RefCell::new(KeepOut3Buffers::default()),
        }
    }

    /// The spec.
    #[must_use]
    pub fn spec(&self) -> &HorizonSpec {
        &self.spec
    }

    /// The chain of segments for decision vector `x`.
    #[must_use]
    pub fn segments(&self, x: &[f64]) -> Vec<ChainSegment> {
        let mut out = Vec::new();
        self.spec.frame.build(x, &mut out);
        out
    }

    /// Adds `∂/∂(a, b, T)` of one segment into a gradient row through the chain Jacobians.
    fn chain_seg_grad(&self, seg: &ChainSegment, index: usize, g: &SegGrad, row: &mut [f64]) {
        // a = 2(P1 − P0), b = 2(P2 − P1)
        seg.j0.accumulate(-2.0 * g.a, row);
        seg.j1.accumulate(2.0 * g.a - 2.0 * g.b, row);
        seg.j2.accumulate(2.0 * g.b, row);
        row[ChainFrame::var(index) + 2] += g.t * self.spec.frame.time_scale_s;
    }

    fn chain_point_grad(seg: &ChainSegment, grads: &[Vec2; 3], row: &mut [f64]) {
        seg.j0.accumulate(grads[0], row);
        seg.j1.accumulate(grads[1], row);
        seg.j2.accumulate(grads[2], row);
    }

    /// Moving-threat clearance samples of each segment that count, of `ms` per segment: the
    /// mission ends on entering the arrival circle, and so does the clearance, so samples
    /// past the first one inside the circle are left out. The first one inside counts: the
    /// entry lies between it and the one before, and a path closing on a threat as it
    /// enters would otherwise go unchecked for up to a sample's spacing (a random scene
    /// entered the circle a metre inside the safety margin that way).
    fn live_mover_samples(&self, chain: &[ChainSegment], ms: usize) -> [usize; chain::MAX_SEGMENTS] {
        let goal = self.spec.cost.goal();
        let mut live = [0; chain::MAX_SEGMENTS];
        for (i, seg) in chain.iter().enumerate() {
            let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
            if let Some(first_in) = (0..ms).find(|j| goal.contains(curve.point((j + 1) as f64 / ms as f64))) {
                live[i] = first_in + 1;
                break;
            }
            live[i] = ms;
        }
        live
    }

    fn with_chain<R>(&self, x: &[f64], f: impl FnOnce(&[ChainSegment]) -> R) -> R {
        let mut chain = self.chain.borrow_mut();
        self.spec.frame.build(x, &mut chain);
        f(&chain)
    }
}

/// Segment kinematics: `a = B'(0)`, `b = B'(1)`, `c = B''`, and the minimum of `|B'|²`.
struct Kin {
    a: Vec2,
    b: Vec2,
    c: Vec2,
    m: f64,
    u_min: f64,
    q: Vec2,
}

fn kinematics(seg: &ChainSegment) -> Kin {
    let a = 2.0 * (seg.p1 - seg.p0);
    let b = 2.0 * (seg.p2 - seg.p1);
    let c = b - a;
    let cc = c.length_squared();
    let u_min = if cc <= f64::MIN_POSITIVE { 0.0 } else { (-a.dot(c) / cc).clamp(0.0, 1.0) };
    let q = a + u_min * c;
    Kin { a, b, c, m: q.length_squared(), u_min, q }
}

impl NlpProblem for HorizonProblem {
    fn dimension(&self) -> usize {
        self.spec.frame.dimension()
    }

    fn constraint_count(&self) -> usize {
        self.layout.total()
    }

    fn bounds(&self) -> Vec<(f64, f64)> {
        let s = &self.spec;
        let (tmin, tmax) = s.settings.duration_bounds_s;
        let reach = s.frame.segments as f64 * tmax * s.limits.speed_max_mps * 1.5 / s.frame.length_scale_m;
        let mut out: Vec<(f64, f64)> = (0..s.frame.segments)
            .flat_map(|_| {
                [(-reach, reach), (-reach, reach), (tmin / s.frame.time_scale_s, tmax / s.frame.time_scale_s)]
            })
            .collect();
        if let (Some(v), Some(vf)) = (&s.vertical, &s.frame.vertical) {
            // from below sea level (a start may be) to the ceiling
            let lo = (vf.z0_m.min(0.0) - 500.0 - vf.z0_m) / vf.scale_m;
            let hi = (v.airspace.ceiling_m().max(vf.z0_m) - vf.z0_m) / vf.scale_m;
            out.extend((0..s.frame.segments).map(|_| (lo, hi)));
        }
        out
    }

    fn objective(&self, x: &[f64], gradient: Option<&mut [f64]>) -> f64 {
        let s = &self.spec;
        let set = &s.settings;
        let want_grad = gradient.is_some();
        let mut row = [0.0; MAX_VARS];
        let n = self.dimension();
        let total = self.with_chain(x, |chain| {
            let mut total = 0.0;
            let mut arrived = false;
            for (i, seg) in chain.iter().enumerate() {
                let t = seg.duration_s;
                let vi = ChainFrame::var(i) + 2;
                let tau = t / s.frame.time_scale_s - 1.0;
                total += set.duration_preference_m * tau * tau;
                if want_grad {
                    row[vi] += 2.0 * set.duration_preference_m * tau;
                }
                if arrived {
                    continue;
                }
                let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
                let mut gc = [Vec2::ZERO; 3];
                let mut gl = [Vec2::ZERO; 3];
                let (mut gc3, mut gl3) = ([Vec3::ZERO; 3], [Vec3::ZERO; 3]);
                let sc = match &s.vertical {
                    None => s.cost.bezier(&curve, set.chords, want_grad.then_some((&mut gc, &mut gl))),
                    Some(v) => v.cost.bezier(&curve, &seg.z, set.chords, want_grad.then_some((&mut gc3, &mut gl3))),
                };
                total += sc.cost_m;
                // cruise-speed preference on the mean speed length/T
                let rel = sc.length_m / (t * set.cruise_speed_mps) - 1.0;
                total += set.speed_preference_m * rel * rel;
                // time lost against flying the same length at the cruise speed, as distance:
                // a smooth hinge, so slowing down costs and speeding up earns nothing
                let lost = t * set.cruise_speed_mps - sc.length_m;
                let root = (lost * lost + SLOWDOWN_SMOOTHING_M * SLOWDOWN_SMOOTHING_M).sqrt();
                total += set.slowdown_weight * 0.5 * (lost + root);
                if want_grad {
                    let dhinge = set.slowdown_weight * 0.5 * (1.0 + lost / root);
                    let k = 2.0 * set.speed_preference_m * rel / (t * set.cruise_speed_mps) - dhinge;
                    if s.vertical.is_some() {
                        Self::chain_point_grad3(seg, &gc3, &mut row[..n]);
                        Self::chain_point_grad3(seg, &[k * gl3[0], k * gl3[1], k * gl3[2]], &mut row[..n]);
                    } else {
                        Self::chain_point_grad(seg, &gc, &mut row[..n]);
                        let gls = [k * gl[0], k * gl[1], k * gl[2]];
                        Self::chain_point_grad(seg, &gls, &mut row[..n]);
                    }
                    row[vi] += (-2.0 * set.speed_preference_m * rel * sc.length_m / (t * t * set.cruise_speed_mps)
                        + dhinge * set.cruise_speed_mps)
                        * s.frame.time_scale_s;
                }
                arrived = sc.arrived;
            }
            if let (Some(last), false) = (chain.last(), arrived) {
                let ahead = Ahead {
                    movers: if set.look_ahead { &s.movers } else { &[] },
                    t_end_s: last.t0_s + last.duration_s,
                    speed_mps: set.cruise_speed_mps,
                };
                let mut gt = 0.0;
                match &s.vertical {
                    None => {
                        let mut gp = Vec2::ZERO;
                        total +=
                            s.terminal.eval_ahead(&s.cost, &ahead, last.p2, want_grad.then_some((&mut gp, &mut gt)));
                        if want_grad {
                            last.j2.accumulate(gp, &mut row[..n]);
                        }
                    }
                    Some(v) => {
                        let mut gp = Vec3::ZERO;
                        let end = Vec3::new(last.p2.x, last.p2.y, last.z[2]);
                        let g = want_grad.then_some((&mut gp, &mut gt));
                        total += v.terminal.eval_ahead(&v.cost, &v.airspace, &ahead, end, g);
                        if want_grad {
                            last.j2.accumulate(gp.truncate(), &mut row[..n]);
                            Self::chain_altitude_grad(last, &[0.0, 0.0, gp.z], &mut row[..n]);
                        }
                    }
                }
                if want_grad && gt != 0.0 {
                    // the end time is the start's plus every duration
                    for i in 0..chain.len() {
                        row[ChainFrame::var(i) + 2] += gt * s.frame.time_scale_s;
                    }
                }
            }
            if let Some(av) = &s.avoidance {
                total += self.avoidance_cost(av, chain, want_grad.then_some(&mut row[..n]));
            }
            total
        });
        let scale = 1.0 / s.frame.length_scale_m;
        for g in &mut row[..n] {
            *g *= scale;
        }
        let total = total * scale;
        if let Some(g) = gradient {
            g.copy_from_slice(&row[..n]);
        }
        total
    }

    fn row_tolerance(&self, row: usize) -> f64 {
        self.row_tolerances.get(row).copied().unwrap_or(crate::solver::slsqp::FEASIBILITY_TOL)
    }

    fn constraints(&self, x: &[f64], values: &mut [f64], mut jacobian: Option<&mut [f64]>) {
        let s = &self.spec;
        let n = self.dimension();
        if let Some(j) = jacobian.as_deref_mut() {
            j.fill(0.0);
        }
        self.with_chain(x, |chain| {
            let mut rows = rows::Rows::new(values, jacobian, n);
            let mut t_start = s.frame.t0_s;
            let ms = s.settings.mover_samples.clamp(1, MAX_MOVER_SAMPLES);
            let live_samples =
                if s.movers.is_empty() { [0; chain::MAX_SEGMENTS] } else { self.live_mover_samples(chain, ms) };
            for (i, seg) in chain.iter().enumerate() {
                self.kinematic_rows(i, seg, &mut rows);
                self.fence_rows(seg, &mut rows);
                self.mover_rows(i, seg, t_start, live_samples[i], ms, &mut rows);
                t_start += seg.duration_s;
            }
            self.keep_out_rows(chain, &mut rows);
            self.duration_row(chain, &mut rows);
            if let Some(v) = &s.vertical {
                for (i, seg) in chain.iter().enumerate() {
                    self.vertical_rows(v, i, seg, &mut rows);
                    self.terrain_row(v, seg, &mut rows);
                }
                self.keep_out3_rows(v, chain, &mut rows);
            }
            debug_assert_eq!(rows.written(), self.layout.total());
        });
    }
}

impl HorizonProblem {
    /// For each predicted moving threat, the least clearance left over the horizon's sample
    /// times (distance minus the required clearance, m; negative when it is not met).
    #[must_use]
    pub fn clearance_left_m(&self, x: &[f64]) -> Vec<f64> {
        let ms = self.spec.settings.mover_samples.clamp(1, MAX_MOVER_SAMPLES);
        self.with_chain(x, |chain| {
            // the samples the constraint rows take
            let live = self.live_mover_samples(chain, ms);
            self.spec
                .movers
                .iter()
                .map(|mv| {
                    let mut t_start = self.spec.frame.t0_s;
                    let mut least = f64::INFINITY;
                    for (seg, &live) in chain.iter().zip(&live) {
                        let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
                        for jj in 1..=live {
                            let u = jj as f64 / ms as f64;
                            let tau = t_start + u * seg.duration_s;
                            let c = mv.position_m + (tau - mv.t_ref_s) * mv.velocity_mps;
                            least = least.min(curve.point(u).distance(c) - mv.required_m(tau).0);
                        }
                        t_start += seg.duration_s;
                    }
                    least
                })
                .collect()
        })
    }

    /// Largest violation of each group of constraints at `x` (each ≤ 0 when met, `-∞` for an
    /// empty group).
    #[must_use]
    pub fn violations(&self, x: &[f64]) -> Violations {
        let mut values = vec![0.0; self.layout.total()];
        self.constraints(x, &mut values, None);
        let mut out = Violations {
            vehicle: f64::NEG_INFINITY,
            keep_out: f64::NEG_INFINITY,
            clearance: f64::NEG_INFINITY,
            terrain: f64::NEG_INFINITY,
        };
        for (kind, range) in self.layout.groups() {
            let worst = values[range].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let slot = match kind {
                rows::RowKind::Vehicle => &mut out.vehicle,
                rows::RowKind::Clearance => &mut out.clearance,
                rows::RowKind::KeepOut => &mut out.keep_out,
                rows::RowKind::Terrain => &mut out.terrain,
            };
            *slot = slot.max(worst);
        }
        out
    }

    /// Whether flying the plan `x` after the flight of [`HorizonSpec::loop_guard`] completes
    /// a loop ([`turn::completes_loop`]); `false` without the rule.
    #[must_use]
    pub fn completes_loop(&self, x: &[f64]) -> bool {
        let Some(flown) = &self.spec.loop_guard else { return false };
        let plan: Vec<_> = self.segments(x).iter().map(ChainSegment::timed).collect();
        turn::completes_loop(flown, &plan, self.spec.frame.t0_s)
    }

    /// Whether the plan `x` passes every threat of [`HorizonSpec::sides`] the way it asks
    /// ([`side::pass_sense`], flown on straight past its end; a plan that makes no pass of
    /// one does not keep its side).
    #[must_use]
    pub fn keeps_sides(&self, x: &[f64]) -> bool {
        if self.spec.sides.is_empty() {
            return true;
        }
        let plan: Vec<_> = self.segments(x).iter().map(ChainSegment::timed).collect();
        if plan.is_empty() {
            return false;
        }
        let t0 = self.spec.frame.t0_s;
        let positions = side::flown(&plan, t0);
        self.spec
            .sides
            .iter()
            .all(|k| side::pass_sense(&self.spec.movers[k.mover], t0, side::SIDE_STEP_S, &positions) == Some(k.sense))
    }

    /// Eq. 16 avoidance costs with gradient.
    fn avoidance_cost(&self, av: &Avoidance, chain: &[ChainSegment], row: Option<&mut [f64]>) -> f64 {
        const HEADING_SAMPLES: usize = 4;
        const EPS_MPS: f64 = 0.1;
        let l = &self.spec.limits;
        let span = (l.speed_max_mps - l.speed_min_mps).max(1e-9);
        let h0p = Vec2::new(-av.heading0.y, av.heading0.x);
        let mut sum_sin2 = 0.0;
        let mut count = 0usize;
        let mut speed_sum = 0.0;
        // first pass: values; keep per-sample data for the gradient
        let mut sins: Vec<(usize, f64, f64, Vec2)> = Vec::with_capacity(chain.len() * HEADING_SAMPLES);
        let mut dvs: Vec<(f64, f64)> = Vec::with_capacity(chain.len());
        for (i, seg) in chain.iter().enumerate() {
            let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
            for jj in 1..=HEADING_SAMPLES {
                let u = jj as f64 / HEADING_SAMPLES as f64;
                let d = curve.deriv(u);
                let len = d.length().max(1e-9);
                let t = d / len;
                let s = t.dot(h0p);
                sum_sin2 += s * s;
                count += 1;
                sins.push((i, u, s, (h0p - s * t) / len));
            }
            let k = kinematics(seg);
            let dv = (k.b.length() - k.a.length()) / seg.duration_s;
            let smooth = (dv * dv + EPS_MPS * EPS_MPS).sqrt();
            speed_sum += smooth / span;
            dvs.push((dv, smooth));
        }
        let rms = (sum_sin2 / count as f64 + 1e-12).sqrt();
        let n_seg = chain.len() as f64;
        let value = av.scale_m * (av.heading_weight * rms + av.speed_weight * speed_sum / n_seg);
        if let Some(row) = row {
            let kh = av.scale_m * av.heading_weight / (rms * count as f64);
            for &(i, u, s, ds_dd) in &sins {
                let seg = &chain[i];
                let g = kh * s * ds_dd;
                // B'(u) = Σ P_c β'_c(u)
                let db = [-2.0 * (1.0 - u), 2.0 * (1.0 - 2.0 * u), 2.0 * u];
                Self::chain_point_grad(seg, &[db[0] * g, db[1] * g, db[2] * g], row);
            }
            for (i, seg) in chain.iter().enumerate() {
                let (dv, smooth) = dvs[i];
                let k = kinematics(seg);
                let coef = av.scale_m * av.speed_weight / n_seg / span * dv / smooth;
                let t = seg.duration_s;
                let bl = k.b.length().max(1e-9);
                let al = k.a.length().max(1e-9);
                let g = SegGrad { a: -coef * k.a / (al * t), b: coef * k.b / (bl * t), t: -coef * dv / t };
                self.chain_seg_grad(seg, i, &g, row);
            }
        }
        value
    }
}

#[cfg(test)]
mod tests;
