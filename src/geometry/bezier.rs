//! Quadratic Bézier curves (paper eqs. 3–4) and their time parameterisation.
//!
//! `B(u) = (1−u)²P0 + 2u(1−u)P1 + u²P2`, `u ∈ [0, 1]`. A [`TimedBezier`] maps flight time
//! `t ∈ [t0, t0 + T]` linearly onto `u`, so the velocity is `B'(u)/T` and the acceleration
//! `B''/T²`, which is constant over a segment. Two segments join C1 in time when their
//! end/start points coincide and `2(P2−P1)/T` of the first equals `2(P1−P0)/T` of the second
//! (paper eq. 6 with the segment durations made explicit).

use super::{Aabb, Vec2, heading_of};

/// Gauss–Legendre nodes and weights on `[-1, 1]`, 8 points.
#[expect(clippy::excessive_precision, reason = "tabulated nodes and weights, kept as published")]
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// A quadratic Bézier curve in the plane, control points in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadBezier {
    /// Start point P0, m.
    pub p0: Vec2,
    /// Control point P1, m.
    pub p1: Vec2,
    /// End point P2, m.
    pub p2: Vec2,
}

impl QuadBezier {
    /// Curve from its three control points.
    #[must_use]
    pub fn new(p0: Vec2, p1: Vec2, p2: Vec2) -> Self {
        Self { p0, p1, p2 }
    }

    /// A straight line from `a` to `b` traversed at constant parametric speed.
    #[must_use]
    pub fn line(a: Vec2, b: Vec2) -> Self {
        Self::new(a, 0.5 * (a + b), b)
    }

    /// Position `B(u)`.
    #[must_use]
    pub fn point(&self, u: f64) -> Vec2 {
        let v = 1.0 - u;
        v * v * self.p0 + 2.0 * u * v * self.p1 + u * u * self.p2
    }

    /// Parametric derivative `B'(u) = 2(1−u)(P1−P0) + 2u(P2−P1)`.
    #[must_use]
    pub fn deriv(&self, u: f64) -> Vec2 {
        2.0 * (1.0 - u) * (self.p1 - self.p0) + 2.0 * u * (self.p2 - self.p1)
    }

    /// Second parametric derivative `B'' = 2(P2 − 2P1 + P0)`, constant along the curve.
    #[must_use]
    pub fn second_deriv(&self) -> Vec2 {
        2.0 * (self.p2 - 2.0 * self.p1 + self.p0)
    }

    /// Smallest `|B'(u)|²` over `u ∈ [0, 1]` and where it occurs.
    ///
    /// `B'` is affine in `u`, so `|B'|²` is a convex quadratic: its maximum is at an end and its
    /// minimum at `u* = clamp(a·(a−b)/|a−b|², 0, 1)` with `a = B'(0)`, `b = B'(1)`.
    #[must_use]
    pub fn min_deriv_sq(&self) -> (f64, f64) {
        let a = self.deriv(0.0);
        let b = self.deriv(1.0);
        let d = a - b;
        let dd = d.length_squared();
        let u = if dd <= f64::MIN_POSITIVE { 0.0 } else { (a.dot(d) / dd).clamp(0.0, 1.0) };
        (self.deriv(u).length_squared(), u)
    }

    /// Arc length between parameters `u0 ≤ u1`, m (composite 4×8-point Gauss–Legendre).
    #[must_use]
    pub fn arc_length_between(&self, u0: f64, u1: f64) -> f64 {
        const PIECES: usize = 4;
        let h = (u1 - u0) / PIECES as f64;
        let mut total = 0.0;
        for k in 0..PIECES {
            let mid = u0 + (k as f64 + 0.5) * h;
            for &(x, w) in &GL8 {
                total += w * self.deriv(mid + 0.5 * h * x).length();
            }
        }
        0.5 * h * total
    }

    /// Total arc length, m.
    #[must_use]
    pub fn arc_length(&self) -> f64 {
        self.arc_length_between(0.0, 1.0)
    }

    /// Splits at `u` by de Casteljau's construction; both halves trace the curve exactly.
    #[must_use]
    pub fn split(&self, u: f64) -> (QuadBezier, QuadBezier) {
        let a = self.p0.lerp(self.p1, u);
        let b = self.p1.lerp(self.p2, u);
        let m = a.lerp(b, u);
        (QuadBezier::new(self.p0, a, m), QuadBezier::new(m, b, self.p2))
    }

    /// The part of the curve between `u0 < u1`, reparameterised onto `[0, 1]`.
    #[must_use]
    pub fn sub(&self, u0: f64, u1: f64) -> QuadBezier {
        let (_, right) = self.split(u0);
        if u1 >= 1.0 {
            return right;
        }
        let local = (u1 - u0) / (1.0 - u0);
        right.split(local).0
    }

    /// Polyline through the curve whose chords stay within `tolerance_m` of it.
    ///
    /// A chord over a parameter step `h` deviates from a quadratic by at most `|B''|h²/8`.
    #[must_use]
    pub fn flatten(&self, tolerance_m: f64) -> Vec<Vec2> {
        let bend = self.second_deriv().length();
        let n = ((bend / (8.0 * tolerance_m.max(1e-9))).sqrt().ceil() as usize).clamp(1, 4096);
        (0..=n).map(|k| self.point(k as f64 / n as f64)).collect()
    }

    /// Parameter in `[u_lo, u_hi]` of the curve point nearest to `c`.
    ///
    /// `|B(u) − c|²` is a quartic, with at most two local minima: a scan at nine
    /// parameters brackets the nearest, and Newton's method on the cubic
    /// `(B(u) − c)·B'(u)`, kept inside the bracket by bisection, refines it. Written here
    /// because the keep-out rows ask for it at every evaluation, on a curve of known form.
    #[must_use]
    pub fn closest_param(&self, c: Vec2, u_lo: f64, u_hi: f64) -> f64 {
        const SCAN: usize = 8;
        let at = |k: usize| u_lo + (u_hi - u_lo) * k as f64 / SCAN as f64;
        let d2 = |u: f64| (self.point(u) - c).length_squared();
        let k = (0..=SCAN).min_by(|a, b| d2(at(*a)).total_cmp(&d2(at(*b)))).unwrap_or(0);
        let (mut lo, mut hi) = (at(k.saturating_sub(1)), at((k + 1).min(SCAN)));
        // half the derivative of |B − c|², and its derivative
        let g = |u: f64| (self.point(u) - c).dot(self.deriv(u));
        let dg = |u: f64| self.deriv(u).length_squared() + (self.point(u) - c).dot(self.second_deriv());
        let scanned = at(k);
        let mut u = scanned;
        for _ in 0..40 {
            let gu = g(u);
            if gu == 0.0 {
                break;
            }
            if gu < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let slope = dg(u);
            let newton = u - gu / slope;
            let next = if slope > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            if (next - u).abs() <= 1e-13 {
                u = next;
                break;
            }
            u = next;
        }
        // without a sign change in the bracket the iteration may wander: never worse than the scan
        let refined = d2(u) <= d2(scanned);
        let mut best = if refined { u } else { scanned };
        // The scan's bracket may hold a local minimum only: |B − c|² has at most two, since its
        // half-derivative g is a cubic. Each piece of the interval on which g rises (between
        // the roots of its derivative, a quadratic) and changes sign holds one; the nearest of
        // those and the scan's is the closest approach.
        let (a, bb) = (self.p1 - self.p0, self.p0 - 2.0 * self.p1 + self.p2);
        let (qa, qb, qc) =
            (6.0 * bb.length_squared(), 12.0 * a.dot(bb), 2.0 * (self.p0 - c).dot(bb) + 4.0 * a.length_squared());
        let mut cuts = [u_lo, u_hi, u_hi, u_hi];
        let disc = qb * qb - 4.0 * qa * qc;
        if qa > 0.0 && disc > 0.0 {
            let r = disc.sqrt();
            cuts[1] = ((-qb - r) / (2.0 * qa)).clamp(u_lo, u_hi);
            cuts[2] = ((-qb + r) / (2.0 * qa)).clamp(u_lo, u_hi);
        }
        for w in cuts.windows(2) {
            let (mut s, mut e) = (w[0], w[1]);
            // the piece the iteration converged in holds no other minimum
            if !(e > s && g(s) < 0.0 && g(e) > 0.0) || (refined && s <= u && u <= e) {
                continue;
            }
            for _ in 0..60 {
                let m = 0.5 * (s + e);
                if g(m) < 0.0 { s = m } else { e = m }
            }
            let root = 0.5 * (s + e);
            if d2(root) < d2(best) {
                best = root;
            }
        }
        best
    }

    /// Box holding the whole curve (the box of its control polygon).
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        Aabb::from_points([self.p0, self.p1, self.p2])
    }
}

/// A quadratic Bézier flown from time `t0_s` for `duration_s` seconds, with its altitude.
///
/// The altitude is a quadratic Bézier in the same parameter, `z(u) = (1−u)²z0 + 2u(1−u)z1 +
/// u²z2`: the segment is a quadratic Bézier in three dimensions whose plane projection is
/// `curve`. Plane-only planning leaves the altitude level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedBezier {
    /// Geometry in the plane, m.
    pub curve: QuadBezier,
    /// Time at `u = 0`, s.
    pub t0_s: f64,
    /// Flight time over the segment, s; always positive.
    pub duration_s: f64,
    /// Altitude control values `[z0, z1, z2]`, m above mean sea level.
    pub z_m: [f64; 3],
}

/// Where the chain `plan` puts the UAV at `t_s`: on the first segment not yet ended then,
/// and past the last one straight on at its final velocity (the origin for an empty chain).
#[must_use]
pub fn position_on(plan: &[TimedBezier], t_s: f64) -> Vec2 {
    match plan.iter().find(|sg| t_s <= sg.t1_s()) {
        Some(sg) => sg.position_at(t_s),
        None => plan.last().map_or(Vec2::ZERO, |sg| sg.curve.p2 + (t_s - sg.t1_s()) * sg.velocity(1.0)),
    }
}

/// The quadratic Bézier with control values `z` at `u`.
fn scalar_bezier(z: &[f64; 3], u: f64) -> f64 {
    let v = 1.0 - u;
    v * v * z[0] + 2.0 * u * v * z[1] + u * u * z[2]
}

impl TimedBezier {
    /// Segment starting at `t0_s` and lasting `duration_s` (> 0), level at altitude 0.
    #[must_use]
    pub fn new(curve: QuadBezier, t0_s: f64, duration_s: f64) -> Self {
        Self { curve, t0_s, duration_s, z_m: [0.0; 3] }
    }

    /// The same segment with the altitude control values `z_m`.
    #[must_use]
    pub fn with_altitude(self, z_m: [f64; 3]) -> Self {
        Self { z_m, ..self }
    }

    /// The same segment level at `altitude_m`.
    #[must_use]
    pub fn level_at(self, altitude_m: f64) -> Self {
        self.with_altitude([altitude_m; 3])
    }

    /// Altitude at parameter `u`, m.
    #[must_use]
    pub fn altitude_m(&self, u: f64) -> f64 {
        scalar_bezier(&self.z_m, u)
    }

    /// Altitude at time `t_s`, m.
    #[must_use]
    pub fn altitude_at(&self, t_s: f64) -> f64 {
        self.altitude_m(self.param_at(t_s))
    }

    /// Vertical speed at parameter `u`, m/s (positive up; linear in `u`).
    #[must_use]
    pub fn climb_rate_mps(&self, u: f64) -> f64 {
        let z = &self.z_m;
        (2.0 * (1.0 - u) * (z[1] - z[0]) + 2.0 * u * (z[2] - z[1])) / self.duration_s
    }

    /// Vertical acceleration, m/s² (constant over the segment).
    #[must_use]
    pub fn vertical_accel_mps2(&self) -> f64 {
        let z = &self.z_m;
        2.0 * (z[2] - 2.0 * z[1] + z[0]) / (self.duration_s * self.duration_s)
    }

    /// Airspeed at `u`: the speed along the 3-D curve, m/s.
    #[must_use]
    pub fn speed3(&self, u: f64) -> f64 {
        self.speed(u).hypot(self.climb_rate_mps(u))
    }

    /// Whether the segment is level (every altitude control value the same).
    #[must_use]
    pub fn is_level(&self) -> bool {
        self.z_m[0] == self.z_m[1] && self.z_m[1] == self.z_m[2]
    }

    /// Time at the end of the segment, s.
    #[must_use]
    pub fn t1_s(&self) -> f64 {
        self.t0_s + self.duration_s
    }

    /// Curve parameter at time `t_s`, clamped to `[0, 1]`.
    #[must_use]
    pub fn param_at(&self, t_s: f64) -> f64 {
        ((t_s - self.t0_s) / self.duration_s).clamp(0.0, 1.0)
    }

    /// Position at time `t_s`, m.
    #[must_use]
    pub fn position_at(&self, t_s: f64) -> Vec2 {
        self.curve.point(self.param_at(t_s))
    }

    /// Velocity at parameter `u`, m/s.
    #[must_use]
    pub fn velocity(&self, u: f64) -> Vec2 {
        self.curve.deriv(u) / self.duration_s
    }

    /// Acceleration vector, m/s² (constant over the segment).
    #[must_use]
    pub fn acceleration(&self) -> Vec2 {
        self.curve.second_deriv() / (self.duration_s * self.duration_s)
    }

    /// Speed at parameter `u`, m/s.
    #[must_use]
    pub fn speed(&self, u: f64) -> f64 {
        self.velocity(u).length()
    }

    /// Heading at parameter `u`, rad.
    #[must_use]
    pub fn heading(&self, u: f64) -> f64 {
        heading_of(self.curve.deriv(u))
    }

    /// Tangential (along-track) acceleration at `u`, m/s².
    #[must_use]
    pub fn tangential_accel(&self, u: f64) -> f64 {
        let v = self.velocity(u);
        let s = v.length();
        if s <= f64::MIN_POSITIVE { 0.0 } else { v.dot(self.acceleration()) / s }
    }

    /// Lateral (cross-track) acceleration at `u`, m/s², positive when turning left.
    #[must_use]
    pub fn lateral_accel(&self, u: f64) -> f64 {
        let v = self.velocity(u);
        let s = v.length();
        if s <= f64::MIN_POSITIVE { 0.0 } else { v.perp_dot(self.acceleration()) / s }
    }

    /// Turn rate at `u`, rad/s, positive counter-clockwise.
    #[must_use]
    pub fn turn_rate(&self, u: f64) -> f64 {
        let v = self.velocity(u);
        let s2 = v.length_squared();
        if s2 <= f64::MIN_POSITIVE { 0.0 } else { v.perp_dot(self.acceleration()) / s2 }
    }

    /// Splits at time `t_s` into the part flown before and the part after.
    #[must_use]
    pub fn split_at_time(&self, t_s: f64) -> (TimedBezier, TimedBezier) {
        let u = self.param_at(t_s);
        let (a, b) = self.curve.split(u);
        let d0 = self.duration_s * u;
        let z = &self.z_m;
        let lerp = |p: f64, q: f64| p + u * (q - p);
        let (za, zb) = (lerp(z[0], z[1]), lerp(z[1], z[2]));
        let zm = lerp(za, zb);
        (
            TimedBezier::new(a, self.t0_s, d0).with_altitude([z[0], za, zm]),
            TimedBezier::new(b, self.t0_s + d0, self.duration_s - d0).with_altitude([zm, zb, z[2]]),
        )
    }

    /// Largest velocity mismatch, m/s, and position gap, m, between the end of `self` and the
    /// start of `next`: both are zero for a C1 join.
    #[must_use]
    pub fn join_error(&self, next: &TimedBezier) -> (f64, f64) {
        let dv = (self.velocity(1.0) - next.velocity(0.0)).length();
        let dp = self.curve.p2.distance(next.curve.p0);
        (dv, dp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample() -> QuadBezier {
        QuadBezier::new(Vec2::new(0.0, 0.0), Vec2::new(1000.0, 1000.0), Vec2::new(2000.0, 0.0))
    }

    #[test]
    fn end_points_and_tangents_follow_control_polygon() {
        let b = sample();
        assert_eq!(b.point(0.0), b.p0);
        assert_eq!(b.point(1.0), b.p2);
        assert_eq!(b.deriv(0.0), 2.0 * (b.p1 - b.p0));
        assert_eq!(b.deriv(1.0), 2.0 * (b.p2 - b.p1));
        let mid = b.point(0.5);
        assert_relative_eq!(mid.x, 1000.0);
        assert_relative_eq!(mid.y, 500.0);
    }

    proptest::proptest! {
        #[test]
        fn closest_param_finds_the_nearest_point_of_dense_sampling(
            p in proptest::array::uniform6(-5_000.0f64..5_000.0),
            c in proptest::array::uniform2(-8_000.0f64..8_000.0),
            lo in 0.0f64..0.5,
            width in 0.1f64..0.5,
        ) {
            let b = QuadBezier::new(Vec2::new(p[0], p[1]), Vec2::new(p[2], p[3]), Vec2::new(p[4], p[5]));
            let c = Vec2::new(c[0], c[1]);
            let hi = lo + width;
            let u = b.closest_param(c, lo, hi);
            proptest::prop_assert!((lo..=hi).contains(&u));
            let dense = (0..=20_000)
                .map(|k| b.point(lo + width * f64::from(k) / 20_000.0).distance(c))
                .fold(f64::INFINITY, f64::min);
            // dense sampling overestimates the minimum by at most half a step's chord
            let found = b.point(u).distance(c);
            proptest::prop_assert!(found <= dense + 1e-6, "found {found} dense {dense}");
            let step = b.deriv(0.0).length().max(b.deriv(1.0).length()) * width / 20_000.0;
            proptest::prop_assert!(found >= dense - step, "found {found} below dense {dense}");
        }
    }

    #[test]
    fn closest_param_finds_the_nearer_of_two_local_minima() {
        // a case the scan of nine samples alone got wrong (0.38 m short of the nearest): the
        // nearest point lies in another bracket than the best sample's
        let b = QuadBezier::new(
            Vec2::new(4384.788881849479, 3870.4747343781564),
            Vec2::new(1786.9252959998971, 4615.011752630918),
            Vec2::new(2575.2284127198423, -2853.574105176634),
        );
        let c = Vec2::new(5424.110613137667, 1846.2913328033878);
        let (lo, width) = (0.31817560164214437, 0.4952140846215124);
        let u = b.closest_param(c, lo, lo + width);
        let dense = (0..=200_000)
            .map(|k| b.point(lo + width * f64::from(k) / 200_000.0).distance(c))
            .fold(f64::INFINITY, f64::min);
        assert!(b.point(u).distance(c) <= dense + 1e-6, "found {} dense {dense}", b.point(u).distance(c));
    }

    #[test]
    fn closest_param_of_a_line_is_the_foot_of_the_perpendicular() {
        let l = QuadBezier::line(Vec2::new(0.0, 0.0), Vec2::new(1_000.0, 0.0));
        assert_relative_eq!(l.closest_param(Vec2::new(250.0, 40.0), 0.0, 1.0), 0.25, epsilon = 1e-9);
        // beyond the end, and outside a restricted range: the nearer end of the range
        assert_relative_eq!(l.closest_param(Vec2::new(1_300.0, 40.0), 0.0, 1.0), 1.0, epsilon = 1e-9);
        assert_relative_eq!(l.closest_param(Vec2::new(250.0, 40.0), 0.5, 1.0), 0.5, epsilon = 1e-9);
    }

    #[test]
    fn straight_line_length_is_exact() {
        let l = QuadBezier::line(Vec2::new(1.0, 2.0), Vec2::new(301.0, 402.0));
        assert_relative_eq!(l.arc_length(), 500.0, max_relative = 1e-12);
    }

    #[test]
    fn parabola_length_matches_closed_form() {
        // y = x(2000 - x)/2000 for x in [0, 2000]: length by the closed form of ∫sqrt(1 + y'^2).
        let b = sample();
        let f = |x: f64| {
            let s = 1.0 - x / 1000.0; // y'
            0.5 * (s * (1.0 + s * s).sqrt() + s.asinh())
        };
        let exact = 1000.0 * (f(0.0) - f(2000.0));
        assert_relative_eq!(b.arc_length(), exact, max_relative = 1e-9);
    }

    #[test]
    fn split_halves_trace_the_same_curve() {
        let b = sample();
        let (l, r) = b.split(0.3);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!((l.point(u) - b.point(0.3 * u)).length() < 1e-9);
            assert!((r.point(u) - b.point(0.3 + 0.7 * u)).length() < 1e-9);
        }
        let s = b.sub(0.2, 0.6);
        assert!((s.point(0.5) - b.point(0.4)).length() < 1e-9);
    }

    #[test]
    fn min_speed_of_symmetric_turn_is_at_the_middle() {
        let (m, u) = sample().min_deriv_sq();
        assert_relative_eq!(u, 0.5);
        assert_relative_eq!(m, 2000.0f64.powi(2));
    }

    #[test]
    fn flatten_respects_tolerance() {
        let b = sample();
        let pts = b.flatten(1.0);
        for w in pts.windows(2) {
            let mid_chord = 0.5 * (w[0] + w[1]);
            // the curve point closest to the chord midpoint lies within tolerance
            let best = (0..=2000).map(|k| b.point(k as f64 / 2000.0).distance(mid_chord)).fold(f64::INFINITY, f64::min);
            assert!(best <= 1.0 + 1e-3, "chord deviates by {best}");
        }
    }

    #[test]
    fn timed_segment_kinematics() {
        // Quarter-circle-like turn flown in 100 s.
        let seg = TimedBezier::new(sample(), 10.0, 100.0);
        assert_relative_eq!(seg.speed(0.0), 2.0 * 2f64.sqrt() * 1000.0 / 100.0);
        assert_relative_eq!(seg.acceleration().y, -4000.0 / 10000.0);
        // turning right (clockwise) at the start
        assert!(seg.turn_rate(0.0) < 0.0);
        assert!(seg.lateral_accel(0.5) < 0.0);
        // at the apex the acceleration is purely lateral
        assert_relative_eq!(seg.tangential_accel(0.5), 0.0, epsilon = 1e-12);
        let (a, b) = seg.split_at_time(35.0);
        assert_relative_eq!(a.t1_s(), 35.0);
        assert_relative_eq!(b.t0_s, 35.0);
        let (dv, dp) = a.join_error(&b);
        assert!(dv < 1e-9 && dp < 1e-9);
    }

    #[test]
    fn a_split_keeps_the_altitude_profile() {
        let seg = TimedBezier::new(sample(), 10.0, 100.0).with_altitude([500.0, 700.0, 650.0]);
        assert_relative_eq!(seg.climb_rate_mps(0.0), 4.0);
        assert_relative_eq!(seg.climb_rate_mps(1.0), -1.0);
        assert_relative_eq!(seg.vertical_accel_mps2(), -0.05);
        let (a, b) = seg.split_at_time(42.0);
        for k in 0..=10 {
            let t = 10.0 + 10.0 * f64::from(k);
            let part = if t <= 42.0 { a } else { b };
            assert_relative_eq!(part.altitude_at(t), seg.altitude_at(t), epsilon = 1e-9);
        }
        assert_relative_eq!(a.climb_rate_mps(1.0), b.climb_rate_mps(0.0), epsilon = 1e-12);
        assert_relative_eq!(a.climb_rate_mps(1.0), seg.climb_rate_mps(0.32), epsilon = 1e-12);
        assert!(!seg.is_level() && TimedBezier::new(sample(), 0.0, 1.0).level_at(3.0).is_level());
    }
}
