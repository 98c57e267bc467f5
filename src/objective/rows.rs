//! The constraint rows of a horizon, by group, behind one layout.
//!
//! Rows come in this order, which [`HorizonProblem::violations`] reads back by group:
//!
//! 1. per segment: the kinematic rows kept (speed, acceleration, bank, tangential
//!    acceleration), the fence rows, one row per moving threat;
//! 2. one row per static threat to evade in the plane;
//! 3. the shortest total duration, when a moving threat requires it;
//! 4. with altitude planned ([`super::VerticalSpec`]): per segment the vertical rows and one
//!    terrain row, then one row per volume to evade.

use super::chain::{self, ChainFrame, ChainSegment};
use super::{
    FAR_M, HorizonProblem, MAX_MOVER_SAMPLES, PER_SEGMENT, SAMPLING_TOL_M, SOFTMIN_CUTOFF, SOFTMIN_M, SegGrad,
    kinematics,
};
use crate::geometry::{Aabb, QuadBezier, Vec2};
use std::ops::Range;

/// How many rows each group has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct RowLayout {
    /// Segments of the horizon.
    pub segments: usize,
    /// Kinematic rows kept per segment.
    pub kinematic: usize,
    /// Fence rows per segment.
    pub fence: usize,
    /// Moving-threat rows per segment.
    pub movers: usize,
    /// Rows of the static threats to evade in the plane.
    pub keep_out: usize,
    /// 1 with a shortest total duration, else 0.
    pub min_total: usize,
    /// Vertical rows per segment (altitude planned).
    pub vertical: usize,
    /// Terrain rows per segment (altitude planned).
    pub terrain: usize,
    /// Rows of the volumes to evade (altitude planned).
    pub keep_out3: usize,
}

/// What a row says about a plan when it is violated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum RowKind {
    /// A limit of the vehicle or the fence.
    Vehicle,
    /// Clearance from a moving threat (and the duration that sees it).
    Clearance,
    /// Clearance from a static threat to evade.
    KeepOut,
    /// Clearance from the ground, or the ceiling.
    Terrain,
}

impl RowLayout {
    fn per_segment(&self) -> usize {
        self.kinematic + self.fence + self.movers
    }

    fn plane_rows(&self) -> usize {
        self.segments * self.per_segment() + self.keep_out + self.min_total
    }

    /// Every row.
    pub fn total(&self) -> usize {
        self.plane_rows() + self.segments * (self.vertical + self.terrain) + self.keep_out3
    }

    /// The rows of each kind, as ranges in row order.
    pub fn groups(&self) -> Vec<(RowKind, Range<usize>)> {
        let mut out = Vec::new();
        let per = self.per_segment();
        for i in 0..self.segments {
            let base = i * per;
            out.push((RowKind::Vehicle, base..base + self.kinematic + self.fence));
            out.push((RowKind::Clearance, base + self.kinematic + self.fence..base + per));
        }
        let mut r = self.segments * per;
        out.push((RowKind::KeepOut, r..r + self.keep_out));
        r += self.keep_out;
        out.push((RowKind::Clearance, r..r + self.min_total));
        r += self.min_total;
        for _ in 0..self.segments {
            out.push((RowKind::Vehicle, r..r + self.vertical));
            r += self.vertical;
            out.push((RowKind::Terrain, r..r + self.terrain));
            r += self.terrain;
        }
        out.push((RowKind::KeepOut, r..r + self.keep_out3));
        out
    }
}

/// Writes rows in order: values, and Jacobian rows when asked for.
pub(super) struct Rows<'a> {
    values: &'a mut [f64],
    jacobian: Option<&'a mut [f64]>,
    n: usize,
    r: usize,
}

impl<'a> Rows<'a> {
    pub fn new(values: &'a mut [f64], jacobian: Option<&'a mut [f64]>, n: usize) -> Self {
        Self { values, jacobian, n, r: 0 }
    }

    /// Writes the next row's value; its Jacobian row (zeroed) when the Jacobian is wanted.
    pub fn push(&mut self, value: f64) -> Option<&mut [f64]> {
        let r = self.r;
        self.values[r] = value;
        self.r += 1;
        let n = self.n;
        self.jacobian.as_deref_mut().map(|j| &mut j[r * n..(r + 1) * n])
    }

    /// Rows written.
    pub fn written(&self) -> usize {
        self.r
    }
}

impl HorizonProblem {
    /// Speed, acceleration, bank and tangential-acceleration rows of segment `i`.
    pub(super) fn kinematic_rows(&self, i: usize, seg: &ChainSegment, rows: &mut Rows<'_>) {
        let l = &self.spec.limits;
        let a_mag = l.accel_magnitude_max_mps2();
        let a_lat = l.lateral_accel_max_mps2();
        let k = kinematics(seg);
        let t = seg.duration_s;
        let (t2, t3) = (t * t, t * t * t);
        let (t4, t5) = (t2 * t2, t2 * t3);
        let mut kin: [(f64, SegGrad); PER_SEGMENT] = [(0.0, SegGrad::default()); PER_SEGMENT];
        // speed at the end ≤ v_max (the start is the previous end, or the given state)
        let vmax2 = l.speed_max_mps * l.speed_max_mps;
        kin[0] = (
            k.b.length_squared() / (t2 * vmax2) - 1.0,
            SegGrad { a: Vec2::ZERO, b: 2.0 * k.b / (t2 * vmax2), t: -2.0 * k.b.length_squared() / (t3 * vmax2) },
        );
        // slowest speed over the segment ≥ v_min
        let vmin2 = l.speed_min_mps * l.speed_min_mps;
        kin[1] = (
            1.0 - k.m / (t2 * vmin2),
            SegGrad {
                a: -2.0 * (1.0 - k.u_min) * k.q / (t2 * vmin2),
                b: -2.0 * k.u_min * k.q / (t2 * vmin2),
                t: 2.0 * k.m / (t3 * vmin2),
            },
        );
        // acceleration magnitude
        let am2 = a_mag * a_mag;
        let cc = k.c.length_squared();
        kin[2] = (
            cc / (t4 * am2) - 1.0,
            SegGrad { a: -2.0 * k.c / (t4 * am2), b: 2.0 * k.c / (t4 * am2), t: -4.0 * cc / (t5 * am2) },
        );
        // lateral acceleration |a×b| / (T²·min|B'|) ≤ g·tan φ
        let m_floor = (0.1 * l.speed_min_mps * t).powi(2);
        let m = k.m.max(m_floor);
        let xab = k.a.perp_dot(k.b);
        let al2 = a_lat * a_lat;
        let dm_live = k.m >= m_floor;
        let coef = 2.0 * xab / (t4 * m * al2);
        let coef_m = if dm_live { -xab * xab / (t4 * m * m * al2) } else { 0.0 };
        kin[3] = (
            xab * xab / (t4 * m * al2) - 1.0,
            SegGrad {
                a: coef * Vec2::new(k.b.y, -k.b.x) + coef_m * 2.0 * (1.0 - k.u_min) * k.q,
                b: coef * Vec2::new(-k.a.y, k.a.x) + coef_m * 2.0 * k.u_min * k.q,
                t: -4.0 * xab * xab / (t5 * m * al2),
            },
        );
        // tangential acceleration is monotone along a segment: max at the end, min at the start
        let bl = k.b.length().max(1e-9);
        let f1 = k.b.dot(k.c) / bl;
        let df1_db = k.c / bl - k.b.dot(k.c) * k.b / (bl * bl * bl) + k.b / bl;
        let df1_da = -k.b / bl;
        kin[4] = (
            (f1 / t2 - l.accel_max_mps2) / a_mag,
            SegGrad { a: df1_da / (t2 * a_mag), b: df1_db / (t2 * a_mag), t: -2.0 * f1 / (t3 * a_mag) },
        );
        let al = k.a.length().max(1e-9);
        let f0 = k.a.dot(k.c) / al;
        let df0_da = k.c / al - k.a.dot(k.c) * k.a / (al * al * al) - k.a / al;
        let df0_db = k.a / al;
        kin[5] = (
            (l.accel_min_mps2 - f0 / t2) / a_mag,
            SegGrad { a: -df0_da / (t2 * a_mag), b: -df0_db / (t2 * a_mag), t: 2.0 * f0 / (t3 * a_mag) },
        );
        for ((v, g), keep) in kin.into_iter().zip(self.kinematic_rows) {
            if !keep {
                continue;
            }
            if let Some(row) = rows.push(v) {
                self.chain_seg_grad(seg, i, &g, row);
            }
        }
    }

    /// The fence: control points P1, P2 inside every half-plane.
    pub(super) fn fence_rows(&self, seg: &ChainSegment, rows: &mut Rows<'_>) {
        let Some(f) = &self.spec.fence else { return };
        let ls = self.spec.frame.length_scale_m;
        for (normal, off) in f.halfplanes() {
            for (p, jp) in [(seg.p1, &seg.j1), (seg.p2, &seg.j2)] {
                if let Some(row) = rows.push((normal.dot(p) - off) / ls) {
                    jp.accumulate(*normal / ls, row);
                }
            }
        }
    }

    /// Moving threats: a soft minimum over sample times of the clearance left (u = 0 is the
    /// previous segment's end, or the present state), over the `live` samples of `ms` before
    /// the arrival circle ([`HorizonProblem::live_mover_samples`]).
    pub(super) fn mover_rows(
        &self,
        i: usize,
        seg: &ChainSegment,
        t_start: f64,
        live: usize,
        ms: usize,
        rows: &mut Rows<'_>,
    ) {
        let s = &self.spec;
        let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
        let ls = s.frame.length_scale_m;
        let t = seg.duration_s;
        for mv in &s.movers {
            if live == 0 {
                // nothing left to clear: a constant row, as for a threat far away
                rows.push(-FAR_M / ls);
                continue;
            }
            let mut gs = [(0.0f64, Vec2::ZERO, 0.0f64, 0.0f64); MAX_MOVER_SAMPLES];
            let mut lo = f64::INFINITY;
            for (jj, slot) in gs.iter_mut().enumerate().take(live) {
                let u = (jj + 1) as f64 / ms as f64;
                let tau = t_start + u * t;
                let c = mv.position_m + (tau - mv.t_ref_s) * mv.velocity_mps;
                let d = curve.point(u) - c;
                let dist = d.length().max(1e-9);
                let (req, dreq) = mv.required_m(tau);
                let g = dist - req;
                // ∂g/∂p = d̂;  ∂g/∂τ = −d̂·v_threat − ∂req/∂τ
                let dhat = d / dist;
                *slot = (g, dhat, u, -dhat.dot(mv.velocity_mps) - dreq);
                lo = lo.min(g);
            }
            // weights of the soft minimum, computed once
            let mut sum = 0.0;
            for x in &mut gs[..live] {
                let w = (-(x.0 - lo) / SOFTMIN_M).exp();
                sum += w;
                x.0 = w;
            }
            let softmin = lo - SOFTMIN_M * sum.ln();
            if let Some(row) = rows.push(-softmin / ls) {
                // gather per control point and per time first, chain once
                let mut gq = [Vec2::ZERO; 3];
                let (mut g_all, mut g_own) = (0.0, 0.0);
                for &(w, dhat, u, g_tau) in &gs[..live] {
                    let w = w / sum;
                    let gp = -w * dhat / ls;
                    let v = 1.0 - u;
                    gq[0] += v * v * gp;
                    gq[1] += 2.0 * u * v * gp;
                    gq[2] += u * u * gp;
                    let gt = -w * g_tau / ls * s.frame.time_scale_s;
                    g_all += gt;
                    g_own += gt * u;
                }
                Self::chain_point_grad(seg, &gq, row);
                for prev in 0..i {
                    row[ChainFrame::var(prev) + 2] += g_all;
                }
                row[ChainFrame::var(i) + 2] += g_own;
            }
        }
    }

    /// Static threats to evade in the plane: a soft minimum of the signed distance over the
    /// sample points of the whole horizon, one row per threat.
    pub(super) fn keep_out_rows(&self, chain: &[ChainSegment], rows: &mut Rows<'_>) {
        let s = &self.spec;
        if s.keep_out.is_empty() {
            return;
        }
        let per_segment = s.settings.keep_out_samples.clamp(1, 64);
        let ls = s.frame.length_scale_m;
        let mut samples = self.keep_out_buffer.borrow_mut();
        // The curve lies in the box of its control points: a threat whose box is farther
        // from it than [`FAR_M`] cannot bind; its row reads as if the threat were exactly
        // FAR_M away, a constant lower bound of the clearance, so the row and its zero
        // gradient agree.
        let goal = s.cost.goal();
        let chain_box = chain.iter().fold(Aabb::EMPTY, |b, sg| b.union(Aabb::from_points([sg.p0, sg.p1, sg.p2])));
        // the sample points, shared by every threat; the mission ends on entering the
        // arrival circle, so does the evasion (the arrival circle may well overlap a threat)
        let mut points = self.keep_out_points.borrow_mut();
        points.clear();
        // last sampled parameter of each segment (0: none)
        let mut sampled_to = [0.0; chain::MAX_SEGMENTS];
        'chain: for (i, seg) in chain.iter().enumerate() {
            let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
            for jj in 1..=per_segment {
                let u = jj as f64 / per_segment as f64;
                let q = curve.point(u);
                if goal.contains(q) {
                    break 'chain;
                }
                points.push((q, i, u, 0.0));
                sampled_to[i] = u;
            }
        }
        let first_u = 1.0 / per_segment as f64;
        for ((shape, shape_box), pieces) in s.keep_out.iter().zip(&self.keep_out_boxes).zip(&self.keep_out_pieces) {
            let gap = chain_box.gap_m(shape_box);
            if gap > FAR_M {
                rows.push((s.keep_out_clearance_m - FAR_M) / ls);
                continue;
            }
            samples.clear();
            // Cheap lower bounds of every sample's signed distance; the exact distance of
            // the sample with the least bound starts the soft minimum, and a sample whose
            // bound is that far above the smallest distance found has no weight in it
            // (below e^−SOFTMIN_CUTOFF) and is left out.
            let mut first = None;
            for (k, pt) in points.iter_mut().enumerate() {
                pt.3 = shape.signed_distance_lower_bound_m(pt.0);
                // outside the threat's box the signed distance is at least the distance
                // to the box (inside it the threat may be entered: no bound from the box)
                let to_box = shape_box.distance_m(pt.0);
                if to_box > 0.0 {
                    pt.3 = pt.3.max(to_box);
                }
                if first.is_none_or(|(_, b)| pt.3 < b) {
                    first = Some((k, pt.3));
                }
            }
            let mut lo = first.map_or(f64::INFINITY, |(k, _)| shape.signed_distance_m(points[k].0));
            for &(q, i, u, bound) in points.iter() {
                if bound > lo + SOFTMIN_CUTOFF * SOFTMIN_M {
                    continue;
                }
                let (sd, grad) = shape.signed_distance_with_gradient(q);
                samples.push((sd, grad, i, u));
                lo = lo.min(sd);
            }
            // Between two samples a curve can pass a corner or a small circle much
            // nearer than at either: each segment adds its closest approach to every
            // piece of the boundary near it ([`crate::threat::Shape::boundary_pieces`]), so the
            // nearest point of the curve is always sampled. Where that piece is the nearest
            // part of the boundary, the signed distance is stationary along the curve, so the
            // sample's gradient is exact there.
            for piece in pieces {
                for (i, seg) in chain.iter().enumerate() {
                    let u_hi = sampled_to[i];
                    if u_hi < first_u {
                        break;
                    }
                    let curve = QuadBezier::new(seg.p0, seg.p1, seg.p2);
                    if piece.sampling_error_m(&curve, first_u) <= SAMPLING_TOL_M {
                        continue;
                    }
                    let reach = lo + SOFTMIN_CUTOFF * SOFTMIN_M;
                    let Some(u) = piece.closest_param(&curve, first_u, u_hi, reach) else { continue };
                    let (sd, grad) = shape.signed_distance_with_gradient(curve.point(u));
                    if sd <= reach {
                        samples.push((sd, grad, i, u));
                        lo = lo.min(sd);
                    }
                }
            }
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
            let softmin = lo - SOFTMIN_M * sum.ln();
            if let Some(row) = rows.push((s.keep_out_clearance_m - softmin) / ls) {
                let mut gq = [[Vec2::ZERO; 3]; chain::MAX_SEGMENTS];
                for &(w, grad, i, u) in samples.iter() {
                    let v = 1.0 - u;
                    let g = -(w / sum) * grad / ls;
                    gq[i][0] += v * v * g;
                    gq[i][1] += 2.0 * u * v * g;
                    gq[i][2] += u * u * g;
                }
                for (seg, g) in chain.iter().zip(&gq) {
                    Self::chain_point_grad(seg, g, row);
                }
            }
        }
    }

    /// The horizon reaches past a moving threat's closest approach.
    pub(super) fn duration_row(&self, chain: &[ChainSegment], rows: &mut Rows<'_>) {
        let s = &self.spec;
        let Some(t_min) = s.min_total_s else { return };
        let total: f64 = chain.iter().map(|sg| sg.duration_s).sum();
        if let Some(row) = rows.push((t_min - total) / s.frame.time_scale_s) {
            for i in 0..chain.len() {
                row[ChainFrame::var(i) + 2] = -1.0;
            }
        }
    }
}
