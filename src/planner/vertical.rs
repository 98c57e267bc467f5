//! Through-out where altitude is planned: the route's altitudes, and the 3-D parts of each
//! horizon (its cost over the threat volumes, its cost-to-go along the 3-D route, the
//! volumes it evades, the altitudes of its starts).
//!
//! The global route is searched in the plane with exposure weighed by the airspace's best
//! coverage ([`crate::airspace`]), so it goes over a threat whose ceiling is low, under one
//! whose floor is high, through a pass rather than over ground no altitude clears, and behind
//! the terrain that hides a radar; the cheapest climb-limited altitude profile along it
//! ([`super::global::profile`]) gives it its altitudes. Each horizon then plans its segments
//! in three dimensions against that route's cost-to-go.

use super::global::Route;
use super::global::profile::{self, ProfileLimits};
use super::pilot::HorizonPlan;
use crate::airspace::{Airspace, ENVELOPE_RADIUS_M};
use crate::geometry::{Aabb, QuadBezier, TimedBezier, Vec2, Vec3};
use crate::objective::chain::{ChainFrame, VerticalFrame};
use crate::objective::volume_cost::VolumeCost;
use crate::objective::{Terminal3, VerticalSpec};
use crate::scenario::Scenario;
use crate::threat::MovingState;
use crate::threat::{Intervals, Volume};
use crate::trajectory::altitude::CEILING_MARGIN_M;
use crate::vehicle::{VehicleState, VerticalLimits};
use std::sync::Arc;

/// Largest vertical acceleration a plan asks for, m/s² (a tenth of g): gentle enough for an
/// autopilot's altitude loop to follow.
pub const VERTICAL_ACCEL_MPS2: f64 = 1.0;
/// Height the horizons keep above the lowest safe altitude (the terrain envelope plus the
/// vehicle's clearance), m: room for the aircraft's own altitude tracking.
pub const TERRAIN_MARGIN_M: f64 = 20.0;
/// How far under the clearance over the DEM a path planned in the plane may dip before it is
/// cut there, m (the checker's slack on the same chord).
const CLEARANCE_SLACK_M: f64 = 1.0;
/// Share of the climb and descent rates the horizons' rows allow: the solver meets a row
/// within its tolerance (some thousandths of a m/s), so the rows keep this far inside the
/// vehicle's limits and the flown rates never pass them.
const CLIMB_ROW_SHARE: f64 = 0.99;
/// The ground rows' least samples per segment are those of this many nominal segments at
/// the top speed: segments a little longer than nominal keep the same count.
const NOMINAL_SAMPLE_MARGIN: f64 = 1.3;
/// Share of the climb and descent rates a start's altitudes use.
const START_GRADIENT_SHARE: f64 = 0.8;

/// The 3-D side of a Through-out run.
#[derive(Debug)]
pub(super) struct Altitude {
    airspace: Arc<Airspace>,
    /// Every volume of the scene, for the route's remaining costs.
    cost: VolumeCost,
    limits: VerticalLimits,
    exposure_weight: f64,
    cruise_mps: f64,
}

impl Altitude {
    /// Where `scenario` plans altitude.
    pub fn new(scenario: &Scenario) -> Option<Self> {
        let airspace = Arc::clone(scenario.airspace()?);
        let volumes = airspace.volumes().iter().map(|(_, v)| v.clone()).collect();
        let cost = VolumeCost::new(volumes, scenario.planner.exposure_weight, scenario.goal);
        Some(Self {
            airspace,
            cost,
            limits: scenario.vertical,
            exposure_weight: scenario.planner.exposure_weight,
            cruise_mps: scenario.planner.cruise_speed_mps,
        })
    }

    /// The altitudes of the route's densified points `dense` (on the route, in order), from
    /// its cheapest climb-limited profile starting at `z0_m`; the remaining 3-D cost from
    /// each; and whether a profile within the limits exists (else the lowest safe altitudes,
    /// which a horizon climbs to as it can).
    pub fn route_altitudes(&self, route: &Route, dense: &[Vec2], z0_m: f64) -> (Vec<f64>, Vec<f64>, bool) {
        let limits = ProfileLimits {
            start_m: z0_m,
            climb_gradient: self.limits.climb_max_mps / self.cruise_mps,
            descent_gradient: -self.limits.descent_max_mps.min(-0.01) / self.cruise_mps,
            exposure_weight: self.exposure_weight,
        };
        let profile = profile::profile(&self.airspace, &route.points, &limits);
        let feasible = profile.as_ref().is_some_and(|p| p.1);
        let z: Vec<f64> = match profile {
            Some((p, _)) => altitudes_along(&p, dense),
            None => dense
                .iter()
                .map(|q| {
                    (self.airspace.lowest_safe_m(*q).0 + TERRAIN_MARGIN_M).min(self.limits.ceiling_m - CEILING_MARGIN_M)
                })
                .map(|z| if z.is_finite() { z } else { self.limits.ceiling_m - CEILING_MARGIN_M })
                .collect(),
        };
        let mut remaining = vec![0.0; dense.len()];
        for i in (0..dense.len().saturating_sub(1)).rev() {
            let (a, b) = (at(dense[i], z[i]), at(dense[i + 1], z[i + 1]));
            remaining[i] = remaining[i + 1] + self.cost.chord(a, b, None);
        }
        (z, remaining, feasible)
    }

    /// The cost over the volumes near `region`.
    pub fn local_cost(&self, region: &Aabb) -> VolumeCost {
        let near: Vec<Volume> = self
            .airspace
            .volumes()
            .iter()
            .filter(|(_, v)| v.footprint_box().intersects(region))
            .map(|(_, v)| v.clone())
            .collect();
        VolumeCost::new(near, self.exposure_weight, self.cost.goal())
    }

    /// The highest lowest safe altitude over `region`, m (`+∞` where it reaches unknown
    /// ground or beyond the terrain envelope).
    pub fn highest_safe_m(&self, region: &Aabb) -> f64 {
        self.airspace.envelope().map_or(0.0, |e| e.max_in(region)) + self.airspace.clearance_m()
    }

    /// Prisms near `region` to evade: those the UAV at `p0`, `z0` is not inside and the
    /// route's `window` (3-D) does not enter.
    pub fn keep_out(&self, p0: Vec2, z0: f64, region: &Aabb, window: &[Vec3]) -> Vec<Volume> {
        let mut scratch = Intervals::new();
        let mut inside = Vec::new();
        self.airspace
            .volumes()
            .iter()
            .filter(|(_, v)| matches!(v, Volume::Prism { .. }) && v.footprint_box().intersects(region))
            .filter(|(_, v)| !v.contains(p0, z0))
            .filter(|(_, v)| {
                window.windows(2).all(|w| {
                    inside.clear();
                    v.inside(w[0], w[1], &mut scratch, &mut inside);
                    inside.iter().all(|iv| (iv.t1 - iv.t0) * w[0].distance(w[1]) <= 1.0)
                })
            })
            .map(|(_, v)| v.clone())
            .collect()
    }

    /// The chain's altitude frame for a horizon from `state` with nominal segment time `t_nom`.
    pub fn frame(&self, state: &VehicleState, t_nom: f64) -> VerticalFrame {
        VerticalFrame {
            z0_m: state.altitude_m,
            vz0_mps: state.climb_mps,
            scale_m: (self.limits.climb_max_mps * t_nom).max(50.0),
        }
    }

    /// The 3-D parts of a horizon.
    pub fn spec(
        &self,
        cost: VolumeCost,
        terminal: Terminal3,
        keep_out: Vec<Volume>,
        nominal_segment_m: f64,
    ) -> VerticalSpec {
        VerticalSpec {
            cost,
            terminal,
            keep_out,
            airspace: Arc::clone(&self.airspace),
            climb_mps: (CLIMB_ROW_SHARE * self.limits.descent_max_mps, CLIMB_ROW_SHARE * self.limits.climb_max_mps),
            vertical_accel_max_mps2: VERTICAL_ACCEL_MPS2,
            terrain_samples: (NOMINAL_SAMPLE_MARGIN * nominal_segment_m / ENVELOPE_RADIUS_M).ceil() as usize,
            terrain_margin_m: TERRAIN_MARGIN_M,
        }
    }

    /// `x` (a start of `frame`'s program, its altitudes unset) with altitudes for its
    /// segment ends: `wanted(p)` at each end where the climb and descent rates allow from the
    /// previous one, and never below the lowest safe altitude where a climb reaches it.
    pub fn with_altitudes(
        &self,
        frame: &ChainFrame,
        x: &[f64],
        state: &VehicleState,
        wanted: impl Fn(Vec2) -> f64,
    ) -> Vec<f64> {
        let n = frame.segments;
        let mut ends = Vec::with_capacity(n);
        let mut durs = Vec::with_capacity(n);
        for i in 0..n {
            let v = ChainFrame::var(i);
            ends.push(frame.p0_m + frame.length_scale_m * Vec2::new(x[v], x[v + 1]));
            durs.push(frame.time_scale_s * x[v + 2]);
        }
        let mut z = Vec::with_capacity(n);
        let mut prev = state.altitude_m;
        // a segment's altitude is quadratic and joins the previous one C1: from a vertical
        // speed `vz` at its start, a change `Δz` over `t` ends at `2Δz/t − vz`, so the reach
        // within the rates is `(vz + rate)·t/2`, not `rate·t`
        let mut vz = state.climb_mps;
        for (e, t) in ends.iter().zip(&durs) {
            let up = prev + 0.5 * (vz + START_GRADIENT_SHARE * self.limits.climb_max_mps) * t;
            let down = prev + 0.5 * (vz + START_GRADIENT_SHARE * self.limits.descent_max_mps) * t;
            let (down, up) = (down.min(up), up.max(down));
            let safe = self.airspace.lowest_safe_m(*e).0 + TERRAIN_MARGIN_M;
            let target = wanted(*e).max(if safe.is_finite() { safe } else { up });
            let zi = target.clamp(down, up).min(self.limits.ceiling_m - CEILING_MARGIN_M);
            if *t > 0.0 {
                vz = 2.0 * (zi - prev) / t - vz;
            }
            z.push(zi);
            prev = zi;
        }
        frame.encode3(&ends, &z, &durs)
    }
}

/// Longest a climb-out flies straight on, s.
const CLIMB_OUT_S: f64 = 60.0;
/// Height over the horizons' margin at which a climb-out hands back to them, m: above the
/// few metres their ground row's soft minimum reads under its samples.
const CLIMB_OUT_DONE_M: f64 = 15.0;
/// Most vertical acceleration a climb-out asks for, m/s² (half of g, a load factor of 1.5,
/// within the lift margin of a fixed wing flown well above its stall speed), if the
/// vehicle's acceleration bound allows it: the horizons' tenth of g, from level flight at the
/// clearance over ground rising at 5 % at 35 m/s, leaves the UAV 1.5 m under the clearance
/// before it climbs away, over 10 % 6 m; half of g, 0.3 m and 1.2 m.
pub const CLIMB_OUT_ACCEL_MAX_MPS2: f64 = 0.5 * crate::units::G_MPS2;
/// Pieces of a climb-out, s: each is one constant vertical acceleration, and from level flight
/// a piece of `t` reaches its climb rate by its end at no more than `climb/t`.
const CLIMB_OUT_PIECE_S: f64 = 1.0;
/// Vertical speed under which a climb-out is levelling off, m/s.
const CLIMB_OUT_LEVEL_MPS: f64 = 1.5;
/// Spacing in time of the checks of a climb-out against the moving threats and the fence, s.
const CLIMB_OUT_CHECK_S: f64 = 1.0;

impl Altitude {
    /// A climb-out from `state` at `t_s`, for a horizon none of whose solves meets its rows:
    /// from a start under the horizons' margin over the ground (a start given at the
    /// clearance itself, over rising ground), a quadratic segment from level flight cannot
    /// rise above the margin at once, and no plan of the horizon's program exists. Flown
    /// straight on, climbing as the climb rate and the vehicle's acceleration allow, until
    /// it levels off over the margin (at most [`CLIMB_OUT_S`]); `None` unless the UAV is
    /// under the margin and the climb-out keeps the clearance over the DEM itself, the
    /// fence, and every moving threat's radius and safety margin. The plan replans where it
    /// hands back.
    pub fn climb_out(
        &self,
        scenario: &Scenario,
        state: &VehicleState,
        t_s: f64,
        known: &[MovingState],
    ) -> Option<HorizonPlan> {
        use crate::trajectory::altitude::fly_profile_unbuffered;
        let p0 = state.position_m;
        let wanted = |p: Vec2| self.airspace.lowest_safe_m(p).0 + TERRAIN_MARGIN_M + CLIMB_OUT_DONE_M;
        if state.altitude_m >= wanted(p0) {
            return None;
        }
        let v0 = state.velocity_mps;
        let pieces = (CLIMB_OUT_S / CLIMB_OUT_PIECE_S).round() as usize;
        let line: Vec<TimedBezier> = (0..pieces)
            .map(|k| {
                let (t0, t1) = (k as f64 * CLIMB_OUT_PIECE_S, (k + 1) as f64 * CLIMB_OUT_PIECE_S);
                let (a, b) = (p0 + t0 * v0, p0 + t1 * v0);
                TimedBezier::new(QuadBezier::new(a, 0.5 * (a + b), b), t_s + t0, CLIMB_OUT_PIECE_S)
            })
            .collect();
        let limits = flown_profile_limits(
            &self.limits,
            CLIMB_OUT_ACCEL_MAX_MPS2.min(scenario.vehicle.accel_magnitude_max_mps2()),
        );
        let segments = fly_profile_unbuffered(&line, state.altitude_m, state.climb_mps, &limits, wanted).segments;
        // hand back at the first piece's end over the margin and levelling off (a horizon from
        // a fast climb low over the ground seldom finds its way down), at the end if none is
        let last = segments.last().map_or(t_s, TimedBezier::t1_s);
        let done_s = segments
            .iter()
            .find(|sg| {
                sg.altitude_m(1.0) >= wanted(sg.curve.point(1.0)) - CLIMB_OUT_DONE_M / 2.0
                    && sg.climb_rate_mps(1.0) <= CLIMB_OUT_LEVEL_MPS
            })
            .map_or(last, TimedBezier::t1_s);
        let mut segments = segments;
        segments.retain(|sg| sg.t0_s < done_s);
        if segments.is_empty() || first_below_ground(scenario, &segments).is_some() {
            return None;
        }
        let margin_m = scenario.planner.safety_margin_m;
        let steps = ((done_s - t_s) / CLIMB_OUT_CHECK_S).ceil() as usize;
        let clear = (0..=steps).all(|k| {
            let t = (t_s + k as f64 * CLIMB_OUT_CHECK_S).min(done_s);
            let p = segments.iter().find(|sg| t <= sg.t1_s()).map_or(p0, |sg| sg.position_at(t));
            scenario.fence.as_ref().is_none_or(|f| f.contains(p))
                && known.iter().all(|m| m.predict(t - t_s).distance(p) > m.radius_m + margin_m)
        });
        clear.then_some(HorizonPlan {
            segments,
            evaluations: 0,
            solves_at_budget: 0,
            feasible: true,
            fallback: false,
            replan_after_s: Some(done_s),
        })
    }
}

/// The limits of a profile flown over a planned path ([`crate::trajectory::altitude`]): the
/// vehicle's climb and descent rates and ceiling, `vertical_accel_mps2`, the ground read at
/// the envelope's radius.
fn flown_profile_limits(v: &VerticalLimits, vertical_accel_mps2: f64) -> crate::trajectory::altitude::ProfileLimits {
    crate::trajectory::altitude::ProfileLimits {
        climb_mps: v.climb_max_mps,
        descent_mps: v.descent_max_mps,
        vertical_accel_mps2,
        ceiling_m: v.ceiling_m,
        spacing_m: ENVELOPE_RADIUS_M,
    }
}

/// Gives a path planned in the plane (a baseline's, or the greedy pilot's) its altitude:
/// level at the start's altitude in a scenario without altitude planned, else the lowest
/// climb-limited profile over the ground ([`crate::trajectory::altitude`]). Where the ground
/// rises faster than the vehicle can climb, the path is cut before it, with why.
pub(super) fn give_altitude(
    scenario: &Scenario,
    chain: Vec<crate::geometry::TimedBezier>,
    z0_m: f64,
    vz0_mps: f64,
) -> (Vec<crate::geometry::TimedBezier>, Option<String>) {
    use crate::trajectory::altitude::fly_profile;
    let Some(air) = scenario.airspace() else {
        return (chain.into_iter().map(|s| s.level_at(z0_m)).collect(), None);
    };
    let limits = flown_profile_limits(&scenario.vertical, VERTICAL_ACCEL_MPS2);
    let lowest = |p: Vec2| air.lowest_safe_m(p).0 + TERRAIN_MARGIN_M;
    let out = fly_profile(&chain, z0_m, vz0_mps, &limits, lowest);
    if out.shortfall_m <= 0.0 {
        return (out.segments, None);
    }
    // the profile misses the planner's envelope somewhere; cut before the first piece that
    // truly runs below the clearance over the ground itself (or off the DEM)
    let Some((i, _, _)) = first_below_ground(scenario, &out.segments) else {
        return (out.segments, None);
    };
    let mut segments = out.segments;
    let reason =
        "the ground ahead rises faster than the vehicle can climb over it at this heading, above its ceiling or off the DEM; the path stops before it"
            .to_string();
    let cut = (segments[i].t0_s - 1.0).max(segments.first().map_or(0.0, |s| s.t0_s));
    segments.retain(|s| s.t0_s < cut);
    if let Some(last) = segments.last_mut() {
        if last.t1_s() > cut {
            *last = last.split_at_time(cut).0;
        }
    }
    (segments, Some(reason))
}

/// The first of `segments` that runs more than [`CLEARANCE_SLACK_M`] under the vehicle's
/// clearance over the DEM itself (or off it; over sea level without terrain), read every 20 m,
/// with the first such point and the time it is flown at; `None` where every segment keeps it
/// or altitude is not planned.
#[must_use]
pub fn first_below_ground(
    scenario: &Scenario,
    segments: &[crate::geometry::TimedBezier],
) -> Option<(usize, Vec2, f64)> {
    let air = scenario.airspace()?;
    let ground = |p: Vec2| air.terrain().map_or(Some(0.0), |t| t.height_m(p));
    let clearance = scenario.vertical.min_clearance_m;
    segments.iter().enumerate().find_map(|(i, s)| {
        let n = ((s.curve.arc_length() / 20.0).ceil() as usize).max(2);
        (0..=n).find_map(|k| {
            let u = k as f64 / n as f64;
            let p = s.curve.point(u);
            ground(p).is_none_or(|g| s.altitude_m(u) < g + clearance - CLEARANCE_SLACK_M).then_some((
                i,
                p,
                s.t0_s + u * s.duration_s,
            ))
        })
    })
}

/// A point of the plane at an altitude.
fn at(p: Vec2, z: f64) -> Vec3 {
    Vec3::new(p.x, p.y, z)
}

/// The altitudes of the plane points `dense` (in order along the same route as `profile`),
/// interpolated along the profile by distance flown in the plane.
fn altitudes_along(profile: &[Vec3], dense: &[Vec2]) -> Vec<f64> {
    let mut s_profile = Vec::with_capacity(profile.len());
    let mut acc = 0.0;
    for (i, p) in profile.iter().enumerate() {
        if i > 0 {
            acc += profile[i - 1].truncate().distance(p.truncate());
        }
        s_profile.push(acc);
    }
    let mut out = Vec::with_capacity(dense.len());
    let mut acc = 0.0;
    let mut k = 0;
    for (i, q) in dense.iter().enumerate() {
        if i > 0 {
            acc += dense[i - 1].distance(*q);
        }
        while k + 1 < profile.len() && s_profile[k + 1] < acc {
            k += 1;
        }
        let z = if k + 1 < profile.len() {
            let (s0, s1) = (s_profile[k], s_profile[k + 1]);
            let f = if s1 > s0 { ((acc - s0) / (s1 - s0)).clamp(0.0, 1.0) } else { 0.0 };
            profile[k].z + f * (profile[k + 1].z - profile[k].z)
        } else {
            profile.last().map_or(0.0, |p| p.z)
        };
        out.push(z);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn altitudes_follow_the_profile_by_distance_flown() {
        let profile = [Vec3::new(0.0, 0.0, 100.0), Vec3::new(1_000.0, 0.0, 300.0), Vec3::new(3_000.0, 0.0, 300.0)];
        let dense = [Vec2::ZERO, Vec2::new(500.0, 0.0), Vec2::new(2_000.0, 0.0), Vec2::new(3_000.0, 0.0)];
        let z = altitudes_along(&profile, &dense);
        assert_eq!(z, vec![100.0, 200.0, 300.0, 300.0]);
    }
}
