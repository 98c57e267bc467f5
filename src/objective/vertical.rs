//! The horizon program where altitude is planned: the 3-D mission cost and cost-to-go, and
//! the rows for the vertical limits, the ground and the volumes to evade.
//!
//! Rows of each segment (all `≤ 0`):
//!
//! - vertical speed at the end within `[descent, climb]` (it is linear along a segment, and
//!   the start is the previous end or the present state);
//! - airspeed (3-D) at the end `≤ v_max`, and the whole 3-D acceleration within the magnitude
//!   bound (the plane's rows keep the horizontal speed, turn and tangential limits);
//! - vertical acceleration `≤` [`VerticalSpec::vertical_accel_max_mps2`];
//! - the highest altitude of the segment (an end, or the top of its parabola) `≤` the ceiling;
//! - the ground: at samples at most [`crate::airspace::ENVELOPE_RADIUS_M`] apart, the altitude
//!   less the sag of the altitude between samples is above the lowest safe altitude (the
//!   terrain envelope plus the clearance) by the margin, through a soft minimum (below the
//!   minimum, so the row is conservative). The envelope holds the highest ground within its
//!   radius of each sample, so the whole curve keeps the clearance, not only its samples.
//!
//! and one row per volume to evade: a soft minimum of the volume's signed distance (the
//! larger of the horizontal and the vertical one) over the samples and each segment's
//! closest approaches to the footprint's corners, arcs and edges, above the clearance.

use super::ahead::Ahead;
use super::chain::{self, ChainSegment};
use super::rows::Rows;
use super::volume_cost::{VolumeCost, altitude_at, point3};
use super::{FAR_M, HorizonProblem, SOFTMIN_CUTOFF, SOFTMIN_M, cheapest_route_point};
use crate::airspace::{Airspace, ENVELOPE_RADIUS_M};
use crate::geometry::{Aabb, QuadBezier, Vec2, Vec3};
use crate::terrain::samples_keeping_sign;
use crate::threat::{BoundaryPiece, Volume};
use std::sync::Arc;

/// Temperature of the soft minimum over terrain samples, m.
const TERRAIN_SOFTMIN_M: f64 = 3.0;
/// The vertical rows of a segment: climb, descent, airspeed, acceleration, vertical
/// acceleration, ceiling.
pub(super) const VERTICAL_ROWS: usize = 6;
/// Ground above the highest the rows read (where the envelope is infinite: unknown ground),
/// so that the rows stay finite, m.
const UNKNOWN_GROUND_CAP_M: f64 = 20_000.0;
/// Rounding margin of the keep-out rows' skipped samples, m: far above the error of a
/// distance bound summed over a chain's samples, far below anything the rows resolve.
const SKIP_MARGIN_M: f64 = 1e-3;

/// Cost-to-go along a 3-D route: the least of `cost(p → q_k) + R_k` over route points `q_k`
/// (with their altitudes) and, when the window reaches the route's end, of flying straight
/// into the arrival circle.
#[derive(Debug, Clone, PartialEq)]
pub struct Terminal3 {
    /// Route points, m (altitude above mean sea level).
    pub points: Vec<Vec3>,
    /// Remaining mission cost from each point, m.
    pub remaining_m: Vec<f64>,
    /// Whether flying straight into the arrival circle is a candidate.
    pub direct: bool,
    /// The highest lowest safe altitude over a box holding every chord the cost-to-go can
    /// draw (the horizon's reach and the points), m: a chord wholly at or above it runs
    /// through no ground, and its ground is not sampled (`+∞`: always sampled).
    pub ground_top_m: f64,
}

impl Terminal3 {
    /// Cost-to-go from `p`; adds its gradient into `grad` when given. A chord to a route
    /// point also pays for the ground it runs through over `airspace`: 0.05 per m of chord
    /// and m of depth under the lowest safe altitude (a chord through a ridge would otherwise
    /// undercut the route through its pass).
    pub fn eval(&self, cost: &VolumeCost, airspace: &Airspace, p: Vec3, grad: Option<&mut Vec3>) -> f64 {
        let mut unused = 0.0;
        self.eval_ahead(cost, airspace, &Ahead::NONE, p, grad.map(|g| (g, &mut unused)))
    }

    /// [`Terminal3::eval`] with the chords to route points also charged for the moving threats
    /// they run into in the plane ([`Ahead`]); adds the gradient in `p` and in the horizon's
    /// end time into `grad` when given.
    pub fn eval_ahead(
        &self,
        cost: &VolumeCost,
        airspace: &Airspace,
        ahead: &Ahead<'_>,
        p: Vec3,
        grad: Option<(&mut Vec3, &mut f64)>,
    ) -> f64 {
        let mut g0 = Vec3::ZERO;
        let mut first_t = 0.0;
        let first = if self.direct {
            let (a, ga, gt) = ahead.to_circle(p.truncate(), cost.goal());
            first_t = gt;
            let c = cost.to_goal(p, Some(&mut g0)) + a;
            g0 += ga.extend(0.0);
            c
        } else {
            f64::INFINITY
        };
        let (best, (g, gt)) = cheapest_route_point(
            &self.remaining_m,
            |k| p.distance(self.points[k]),
            |k| {
                let q = self.points[k];
                let (mut g, mut unused) = (Vec3::ZERO, Vec3::ZERO);
                let mut c = cost.chord(p, q, Some((&mut g, &mut unused)));
                if p.z.min(q.z) < self.ground_top_m {
                    c += chord_ground_m(airspace, p, q, Some(&mut g));
                }
                let (a, ga, gt) = ahead.chord(p.truncate(), q.truncate());
                (c + a, (g + ga.extend(0.0), gt))
            },
            (first, (g0, first_t)),
        );
        if let Some((out, out_t)) = grad {
            *out += g;
            *out_t += gt;
        }
        best
    }
}

/// Samples of a cost-to-go chord in [`chord_ground_m`] (at the midpoints of equal pieces).
const CHORD_GROUND_SAMPLES: usize = 48;
/// Price of the ground a cost-to-go chord runs through, per m of chord and m of depth under
/// the lowest safe altitude: a chord 300 m under a ridge for 1 km costs 15 km more.
pub(super) const CHORD_GROUND_WEIGHT: f64 = 0.05;

/// The ground the straight chord from `p` to `q` runs through, priced: `w·∫ max(0, S − z) ds`
/// along it, `S` the lowest safe altitude (midpoint rule at fixed fractions, so the price is
/// continuous in `p`); its gradient in `p` is added into `grad`. The cost-to-go flies
/// straight to a route point: priced at its length alone, a chord through a ridge to a point
/// beyond it is cheaper than the route through the pass, and it draws the horizon's end to
/// the ridge, where no plan climbs over in time (the horizons' own ground rows keep the
/// flight safe, but it then stops short of the goal). Unknown ground is not priced here.
#[must_use]
pub(super) fn chord_ground_m(airspace: &Airspace, p: Vec3, q: Vec3, grad: Option<&mut Vec3>) -> f64 {
    let d = q - p;
    let len = d.length();
    if len <= 0.0 {
        return 0.0;
    }
    let m = CHORD_GROUND_SAMPLES as f64;
    // the deficit changes by at most `slope·|d_xy|/m + |d_z|/m` from one sample to the next
    // where the safe altitude's slope is bounded: samples it surely leaves clear (they add
    // nothing) are passed, so the price is the plain sum's
    let (step_xy_m, step_z_m) = (d.truncate().length() / m, d.z.abs() / m);
    let (mut area, mut g) = (0.0, Vec3::ZERO);
    let mut j = 0;
    while j < CHORD_GROUND_SAMPLES {
        let s = (j as f64 + 0.5) / m;
        let x = p + s * d;
        let (safe, gs) = airspace.lowest_safe_m(x.truncate());
        let deficit = safe - x.z;
        j += 1;
        if deficit > 0.0 && safe.is_finite() {
            area += deficit;
            // ∂x/∂p = (1 − s)·I
            g += (1.0 - s) * Vec3::new(gs.x, gs.y, -1.0);
        } else if deficit < 0.0 {
            let (slope, reach_m) = airspace.safe_slope_near(x.truncate());
            j = j.saturating_add(samples_keeping_sign(-deficit, slope, reach_m, step_xy_m, step_z_m));
        }
    }
    if area <= 0.0 {
        return 0.0;
    }
    let k = CHORD_GROUND_WEIGHT / m;
    if let Some(out) = grad {
        // P = k·L·Σ deficit, ∂L/∂p = −d/L
        *out += k * (len * g - area * d / len);
    }
    k * len * area
}

/// What a horizon needs where altitude is planned.
#[derive(Debug, Clone)]
pub struct VerticalSpec {
    /// The 3-D mission cost over the nearby volumes (it replaces the plane's cost; its
    /// arrival circle is the same).
    pub cost: VolumeCost,
    /// Cost-to-go at the horizon's end.
    pub terminal: Terminal3,
    /// Volumes to evade (kept at least the horizon's keep-out clearance away).
    pub keep_out: Vec<Volume>,
    /// The terrain and the ceiling.
    pub airspace: Arc<Airspace>,
    /// Vertical speed limits `(largest descent ≤ 0, largest climb > 0)`, m/s.
    pub climb_mps: (f64, f64),
    /// Largest vertical acceleration, m/s².
    pub vertical_accel_max_mps2: f64,
    /// The least samples a segment takes in the ground and keep-out rows (those of a nominal
    /// segment at the top speed, with a margin): a longer segment takes enough that its
    /// samples lie at most [`ENVELOPE_RADIUS_M`] apart.
    pub terrain_samples: usize,
    /// Height kept above the lowest safe altitude, m.
    pub terrain_margin_m: f64,
}

/// Derivatives of a scalar with respect to one segment's `a = B'(0)`, `b = B'(1)` (plane),
/// altitude control values and duration.
#[derive(Debug, Clone, Copy, Default)]
struct SegGrad3 {
    a: Vec2,
    b: Vec2,
    z: [f64; 3],
    t: f64,
}

/// `∂/∂z_k` of `c_z = 2(z2 − 2z1 + z0)`.
const DCZ: [f64; 3] = [2.0, -4.0, 2.0];

fn basis(u: f64) -> [f64; 3] {
    let v = 1.0 - u;
    [v * v, 2.0 * u * v, u * u]
}

impl HorizonProblem {
    /// Adds `∂/∂(a, b, z, T)` of one segment into a gradient row.
    fn chain_seg_grad3(&self, seg: &ChainSegment, index: usize, g: &SegGrad3, row: &mut [f64]) {
        self.chain_seg_grad(seg, index, &super::SegGrad { a: g.a, b: g.b, t: g.t }, row);
        Self::chain_altitude_grad(seg, &g.z, row);
    }

    /// Adds `∂/∂z` of the three altitude control values into a gradient row.
    pub(super) fn chain_altitude_grad(seg: &ChainSegment, gz: &[f64; 3], row: &mut [f64]) {
        for (jz, g) in seg.jz.iter().zip(gz) {
            if *g != 0.0 {
                for (o, d) in row.iter_mut().zip(jz) {
                    *o += g * d;
                }
            }
        }
    }

    /// Adds `∂/∂P` of three 3-D control points into a gradient row.
    pub(super) fn chain_point_grad3(seg: &ChainSegment, grads: &[Vec3; 3], row: &mut [f64]) {
        Self::chain_point_grad(seg, &[grads[0].truncate(), grads[1].truncate(), grads[2].truncate()], row);
        Self::chain_altitude_grad(seg, &[grads[0].z, grads[1].z, grads[2].z], row);
    }

    /// The vertical rows of segment `i` ([`VERTICAL_ROWS`]).
    pub(super) fn vertical_rows(&self, v: &VerticalSpec, i: usize, seg: &ChainSegment, rows: &mut Rows<'_>) {
        let l = &self.spec.limits;
        let k = super::kinematics(seg);
        let t = seg.duration_s;
        let (t2, t3) = (t * t, t * t * t);
        let (t4, t5) = (t2 * t2, t2 * t3);
        let z = seg.z;
        let (az, bz) = (2.0 * (z[1] - z[0]), 2.0 * (z[2] - z[1]));
        let cz = bz - az;
        let (descent, climb) = v.climb_mps;
        let climb_scale = climb.max(0.1);
        let descent_scale = (-descent).max(0.1);
        let mut out = [(0.0, SegGrad3::default()); VERTICAL_ROWS];
        // vertical speed at the end: b_z / T
        out[0] = (
            (bz / t - climb) / climb_scale,
            SegGrad3 {
                z: [0.0, -2.0 / (t * climb_scale), 2.0 / (t * climb_scale)],
                t: -bz / (t2 * climb_scale),
                ..SegGrad3::default()
            },
        );
        out[1] = (
            (descent - bz / t) / descent_scale,
            SegGrad3 {
                z: [0.0, 2.0 / (t * descent_scale), -2.0 / (t * descent_scale)],
                t: bz / (t2 * descent_scale),
                ..SegGrad3::default()
            },
        );
        // airspeed at the end
        let vmax2 = l.speed_max_mps * l.speed_max_mps;
        let s2 = k.b.length_squared() + bz * bz;
        out[2] = (
            s2 / (t2 * vmax2) - 1.0,
            SegGrad3 {
                b: 2.0 * k.b / (t2 * vmax2),
                z: [0.0, -4.0 * bz / (t2 * vmax2), 4.0 * bz / (t2 * vmax2)],
                t: -2.0 * s2 / (t3 * vmax2),
                ..SegGrad3::default()
            },
        );
        // the whole acceleration
        let am2 = l.accel_magnitude_max_mps2().powi(2);
        let c2 = k.c.length_squared() + cz * cz;
        let dz_acc = |scale: f64| DCZ.map(|d| 2.0 * cz * d / scale);
        out[3] = (
            c2 / (t4 * am2) - 1.0,
            SegGrad3 {
                a: -2.0 * k.c / (t4 * am2),
                b: 2.0 * k.c / (t4 * am2),
                z: dz_acc(t4 * am2),
                t: -4.0 * c2 / (t5 * am2),
            },
        );
        let av2 = v.vertical_accel_max_mps2.powi(2);
        out[4] = (
            cz * cz / (t4 * av2) - 1.0,
            SegGrad3 { z: dz_acc(t4 * av2), t: -4.0 * cz * cz / (t5 * av2), ..SegGrad3::default() },
        );
        // the ceiling: the end, or the top of the parabola z(u) = z0 + a_z·u + c_z·u²/2
        let ls = self.spec.frame.length_scale_m;
        // kept a little under the ceiling: the solver's tolerance would otherwise leave the top
        // of a climb a hair above it, and a checker reads that as a violation
        let ceiling = v.airspace.ceiling_m() - crate::trajectory::altitude::CEILING_MARGIN_M;
        let top = if cz < 0.0 { -az / cz } else { 1.0 };
        let u = if top > 0.0 && top < 1.0 { top } else { 1.0 };
        let zt = z[0] * basis(u)[0] + z[1] * basis(u)[1] + z[2] * basis(u)[2];
        out[5] = ((zt - ceiling) / ls, SegGrad3 { z: basis(u).map(|b| b / ls), ..SegGrad3::default() });
        for (value, g) in out {
            if let Some(row) = rows.push(value) {
                self.chain_seg_grad3(seg, i, &g, row);
            }
        }
    }

    /// The terrain row of segment `i`.
    pub(super) fn terrain_row(&self, v: &VerticalSpec, seg: &ChainSegment, rows: &mut Rows<'_>) {
        let ls = self.spec.frame.length_scale_m;
        let z = seg.z;
        let m = samples_of(seg, v.terrain_samples);
        let du = 1.0 / m as f64;
        let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
        let cz = 2.0 * (z[2] - 2.0 * z[1] + z[0]);
        // the altitude's sag below its chord between samples, |c_z|·Δu²/8, smoothly
        let smooth = (cz * cz + 1.0).sqrt();
        let sag = smooth * du * du / 8.0;
        let dsag = DCZ.map(|d| cz / smooth * d * du * du / 8.0);
        let mut lo = f64::INFINITY;
        let mut samples = self.terrain_buffer.borrow_mut();
        samples.clear();
        for k in 1..=m {
            let u = k as f64 * du;
            let p = curve.point(u);
            let (e, ge) = v.airspace.lowest_safe_m(p);
            let (e, ge) = if e.is_finite() { (e, ge) } else { (UNKNOWN_GROUND_CAP_M, Vec2::ZERO) };
            let g = altitude_at(&z, u) - e - v.terrain_margin_m - sag;
            lo = lo.min(g);
            samples.push((g, ge, u));
        }
        let mut sum = 0.0;
        for smp in samples.iter_mut() {
            let w = (-(smp.0 - lo) / TERRAIN_SOFTMIN_M).exp();
            sum += w;
            smp.0 = w;
        }
        let soft = lo - TERRAIN_SOFTMIN_M * sum.ln();
        if let Some(row) = rows.push(-soft / ls) {
            let mut gq = [Vec3::ZERO; 3];
            for &(w, ge, u) in samples.iter() {
                let w = w / sum / ls;
                let b = basis(u);
                for c in 0..3 {
                    // −∂g/∂P: the ground's slope in the plane, the altitude up
                    gq[c] += w * b[c] * Vec3::new(ge.x, ge.y, -1.0);
                }
            }
            for c in 0..3 {
                gq[c].z += dsag[c] / ls;
            }
            Self::chain_point_grad3(seg, &gq, row);
        }
    }

    /// The rows of the volumes to evade.
    pub(super) fn keep_out3_rows(&self, v: &VerticalSpec, chain: &[ChainSegment], rows: &mut Rows<'_>) {
        if v.keep_out.is_empty() {
            return;
        }
        let s = &self.spec;
        let ls = s.frame.length_scale_m;
        let goal = s.cost.goal();
        // sample points up to the arrival circle, shared by every volume
        let mut buffers = self.keep_out3_buffers.borrow_mut();
        let super::KeepOut3Buffers { points, samples } = &mut *buffers;
        points.clear();
        let mut sampled_to = [0.0; chain::MAX_SEGMENTS];
        let mut first_u = [1.0; chain::MAX_SEGMENTS];
        'chain: for (i, seg) in chain.iter().enumerate() {
            let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
            let m = samples_of(seg, v.terrain_samples);
            first_u[i] = 1.0 / m as f64;
            for k in 1..=m {
                let u = k as f64 / m as f64;
                let q = point3(&curve, &seg.z, u);
                if goal.contains(q.truncate()) {
                    break 'chain;
                }
                points.push((q, i, u));
                sampled_to[i] = u;
            }
        }
        let chain_box = chain.iter().fold(Aabb::EMPTY, |b, sg| b.union(Aabb::from_points([sg.p0, sg.p1, sg.p2])));
        let (z_lo, z_hi) =
            chain.iter().flat_map(|sg| sg.z).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
        for (vol, pieces) in v.keep_out.iter().zip(&self.keep_out3_pieces) {
            let (floor, ceiling) = vol.altitude_range_m();
            let vertical_gap = (floor - z_hi).max(z_lo - ceiling);
            if chain_box.gap_m(&vol.footprint_box()) > FAR_M || vertical_gap > FAR_M || points.is_empty() {
                rows.push((s.keep_out_clearance_m - FAR_M) / ls);
                continue;
            }
            samples.clear();
            let mut lo = f64::INFINITY;
            // A sample farther than the cutoff above the least is dropped below, so it need
            // not be priced: the signed distance is at least the vertical gap, and it is
            // 1-Lipschitz in space (the larger of two 1-Lipschitz distances), so it falls
            // no faster than the samples' spacing from the last one priced. The margin
            // covers rounding, so exactly the samples kept below are priced.
            let cut = SOFTMIN_CUTOFF * SOFTMIN_M + SKIP_MARGIN_M;
            let (mut bound, mut last) = (f64::NEG_INFINITY, None::<Vec3>);
            let mut footprint = None;
            for &(q, i, u) in points.iter() {
                if let Some(a) = last.replace(q) {
                    bound -= (q - a).length();
                }
                let vertical = (floor - q.z).max(q.z - ceiling);
                if vertical > bound {
                    bound = vertical;
                }
                if bound > lo + cut {
                    continue;
                }
                if let Some((sd, g)) = vol.signed_distance_along(q.truncate(), q.z, &mut footprint) {
                    bound = sd;
                    samples.push((sd, g, i, u));
                    lo = lo.min(sd);
                }
            }
            // the closest approaches to the footprint's pieces, as in the plane
            for piece in pieces {
                for (i, seg) in chain.iter().enumerate() {
                    let (u_lo, u_hi) = (first_u[i], sampled_to[i]);
                    if u_hi < u_lo {
                        break;
                    }
                    let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
                    if piece.sampling_error_m(&curve, u_lo) <= super::SAMPLING_TOL_M {
                        continue;
                    }
                    let reach = lo + SOFTMIN_CUTOFF * SOFTMIN_M;
                    let Some(u) = piece.closest_param(&curve, u_lo, u_hi, reach) else { continue };
                    let q = point3(&curve, &seg.z, u);
                    if let Some((sd, g)) = vol.signed_distance_with_gradient(q.truncate(), q.z) {
                        if sd <= reach {
                            samples.push((sd, g, i, u));
                            lo = lo.min(sd);
                        }
                    }
                }
            }
            samples.retain(|smp| smp.0 <= lo + SOFTMIN_CUTOFF * SOFTMIN_M);
            if samples.is_empty() {
                rows.push((s.keep_out_clearance_m - FAR_M) / ls);
                continue;
            }
            let mut sum = 0.0;
            for smp in samples.iter_mut() {
                let w = (-(smp.0 - lo) / SOFTMIN_M).exp();
                sum += w;
                smp.0 = w;
            }
            let soft = lo - SOFTMIN_M * sum.ln();
            if let Some(row) = rows.push((s.keep_out_clearance_m - soft) / ls) {
                let mut gq = [[Vec3::ZERO; 3]; chain::MAX_SEGMENTS];
                for &(w, g, i, u) in samples.iter() {
                    let b = basis(u);
                    let g = -(w / sum) * g / ls;
                    for c in 0..3 {
                        gq[i][c] += b[c] * g;
                    }
                }
                for (seg, g) in chain.iter().zip(&gq) {
                    Self::chain_point_grad3(seg, g, row);
                }
            }
        }
    }
}

/// Samples of a segment for the ground and keep-out rows: at least `least`, and enough that
/// consecutive ones lie at most [`ENVELOPE_RADIUS_M`] apart (a quadratic's speed peaks at an
/// end, so `max(|B'(0)|, |B'(1)|)·Δu` bounds their distance). A count fixed per horizon
/// keeps the rows smooth as the solver moves the points; counting every segment by the
/// longest one the durations allow would double a nominal segment's samples.
pub(super) fn samples_of(seg: &ChainSegment, least: usize) -> usize {
    let reach_m = 2.0 * (seg.p1 - seg.p0).length().max((seg.p2 - seg.p1).length());
    let m = (reach_m / ENVELOPE_RADIUS_M).ceil();
    let m = if m.is_finite() { (m as usize).min(512) } else { 512 };
    m.max(least).clamp(2, 512)
}

/// The boundary pieces of each volume to evade (its footprint's), for the closest approaches.
pub(super) fn keep_out3_pieces(volumes: &[Volume]) -> Vec<Vec<BoundaryPiece>> {
    volumes
        .iter()
        .map(|v| match v {
            Volume::Prism { shape, .. } => shape.boundary_pieces(),
            Volume::Radar(_) => Vec::new(),
        })
        .collect()
}
