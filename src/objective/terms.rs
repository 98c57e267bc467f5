//! The exact mission cost of straight chords and of Bézier segments flattened into chords,
//! with analytic gradients.
//!
//! The mission is judged by `C = L + λ·E`: length flown plus λ times the length flown inside
//! threats (summed over threats). On a straight chord `a`–`b` both terms are exact: the chord
//! is clipped against every threat (`ℓ_k = |b − a|·Σ(t_out − t_in)` over its inside
//! intervals). That is the paper's eq. 5 with its intent restored: the exposure term is a
//! penalty, zero outside a threat, growing with the length flown inside, and it vanishes as a
//! crossing moves out to the boundary, which is where a forced crossing is cheapest (the
//! paper's eq. 9, `d → r`).
//!
//! Gradient: a crossing parameter `t` where the chord meets a boundary piece with outward
//! normal `n` moves as `∂t/∂a = −(1 − t)·n/(n·d)`, `∂t/∂b = −t·n/(n·d)` (`d = b − a`, implicit
//! differentiation of the piece's equation). At a grazing crossing `n·d → 0` and the exact
//! derivative is unbounded (the chord length grows like the square root of the penetration);
//! there `|n·d|` is floored at [`GRAZING_FLOOR`]`·|d|`, so the gradient stays finite while the
//! value stays exact.
//!
//! Nothing counts after the UAV has entered the arrival circle: a chord entering it is cut
//! at the entry point, and later chords cost nothing.

use crate::geometry::{Aabb, QuadBezier, Vec2};
use crate::scenario::Goal;
use crate::threat::{Intervals, Shape};

/// Floor of `|n·d| / |d|` in crossing derivatives (sine of the grazing angle, ~1.1°).
pub const GRAZING_FLOOR: f64 = 0.02;

/// Exact cost over a set of nearby static threats.
#[derive(Debug, Clone)]
pub struct ChordCost {
    shapes: Vec<(Shape, Aabb)>,
    exposure_weight: f64,
    goal: Goal,
}

/// Cost of one Bézier segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentCost {
    /// Mission cost up to the arrival circle, m.
    pub cost_m: f64,
    /// Length of the chord polyline up to the arrival circle, m.
    pub length_m: f64,
    /// Whether the segment enters the arrival circle.
    pub arrived: bool,
}

fn crossing_derivative(t: f64, n: Vec2, d: Vec2) -> (Vec2, Vec2) {
    let len = d.length();
    let mut den = n.dot(d);
    let floor = GRAZING_FLOOR * len;
    if den.abs() < floor {
        den = if den < 0.0 { -floor } else { floor };
    }
    (-(1.0 - t) * n / den, -t * n / den)
}

impl ChordCost {
    /// Cost over `shapes` (only those near the region of interest need be given) with
    /// exposure weight λ and the arrival circle `goal`.
    #[must_use]
    pub fn new(shapes: Vec<Shape>, exposure_weight: f64, goal: Goal) -> Self {
        let shapes = shapes
            .into_iter()
            .map(|s| {
                let b = s.bounding_box();
                (s, b)
            })
            .collect();
        Self { shapes, exposure_weight, goal }
    }

    /// The arrival circle.
    #[must_use]
    pub fn goal(&self) -> Goal {
        self.goal
    }

    /// Exact cost of chord `a`–`b`, m: its length plus λ times its length inside threats.
    /// Adds `∂/∂a` and `∂/∂b` into `grad` when given.
    pub fn chord(&self, a: Vec2, b: Vec2, grad: Option<(&mut Vec2, &mut Vec2)>) -> f64 {
        self.chord_among(u64::MAX, a, b, grad)
    }

    /// Shapes whose boxes meet `region`, as a bit mask (bit `k` for shape `k`; shapes past
    /// the 64th are always included).
    fn near_mask(&self, region: &Aabb) -> u64 {
        let mut mask = 0u64;
        for (k, (_, sb)) in self.shapes.iter().enumerate().take(64) {
            if sb.intersects(region) {
                mask |= 1 << k;
            }
        }
        mask
    }

    /// As [`ChordCost::chord`], over the shapes in `mask` only (see [`ChordCost::near_mask`]).
    fn chord_among(&self, mask: u64, a: Vec2, b: Vec2, grad: Option<(&mut Vec2, &mut Vec2)>) -> f64 {
        let d = b - a;
        let len = d.length();
        if len <= 1e-9 {
            return 0.0;
        }
        let unit = d / len;
        let mut cost = len;
        let (mut ga, mut gb) = (-unit, unit);
        let bbox = Aabb::from_corners(a, b);
        let mut iv = Intervals::new();
        for (k, (shape, sb)) in self.shapes.iter().enumerate() {
            if (k < 64 && mask & (1 << k) == 0) || !sb.intersects(&bbox) {
                continue;
            }
            iv.clear();
            shape.inside_intervals(a, b, &mut iv);
            if iv.is_empty() {
                continue;
            }
            let frac = iv.total();
            cost += self.exposure_weight * frac * len;
            if grad.is_some() {
                let w = self.exposure_weight;
                ga += -w * frac * unit;
                gb += w * frac * unit;
                for (t0, t1) in iv.iter() {
                    for (t, sign) in [(t0, -1.0), (t1, 1.0)] {
                        if t <= 0.0 || t >= 1.0 {
                            continue;
                        }
                        let n = shape.boundary_normal(a + t * d);
                        let (dta, dtb) = crossing_derivative(t, n, d);
                        ga += w * len * sign * dta;
                        gb += w * len * sign * dtb;
                    }
                }
            }
        }
        if let Some((pa, pb)) = grad {
            *pa += ga;
            *pb += gb;
        }
        cost
    }

    /// Parameter at which chord `a`–`b` first enters the arrival circle, if it does and `a`
    /// is outside it.
    #[must_use]
    pub fn goal_entry(&self, a: Vec2, b: Vec2) -> Option<f64> {
        let g = self.goal;
        if g.contains(a) {
            return None;
        }
        let d = b - a;
        let f = a - g.center_m;
        let qa = d.length_squared();
        let qb = f.dot(d);
        let qc = f.length_squared() - g.radius_m * g.radius_m;
        let disc = qb * qb - qa * qc;
        if qa <= f64::MIN_POSITIVE || disc < 0.0 {
            return None;
        }
        let t = (-qb - disc.sqrt()) / qa;
        (0.0..=1.0).contains(&t).then_some(t)
    }

    /// Cost of chord `a`–`b` cut at its entry into the arrival circle `t`, with gradient.
    fn cut_chord(&self, mask: u64, a: Vec2, b: Vec2, t: f64, grad: Option<(&mut Vec2, &mut Vec2)>) -> f64 {
        let d = b - a;
        let e = a + t * d;
        let Some((pa, pb)) = grad else {
            return self.chord_among(mask, a, e, None);
        };
        let (mut ga, mut ge) = (Vec2::ZERO, Vec2::ZERO);
        let cost = self.chord_among(mask, a, e, Some((&mut ga, &mut ge)));
        let n = (e - self.goal.center_m).normalize_or_zero();
        let (dta, dtb) = crossing_derivative(t, n, d);
        let ged = ge.dot(d);
        *pa += ga + (1.0 - t) * ge + ged * dta;
        *pb += t * ge + ged * dtb;
        cost
    }

    /// Cost of a Bézier flattened into `chords` equal-parameter chords, cut at the arrival
    /// circle. When `grad` is given, adds `∂cost/∂P0..P2` and `∂length/∂P0..P2` into it.
    pub fn bezier(
        &self,
        curve: &QuadBezier,
        chords: usize,
        mut grad: Option<(&mut [Vec2; 3], &mut [Vec2; 3])>,
    ) -> SegmentCost {
        let m = chords.max(1);
        let mut out = SegmentCost { cost_m: 0.0, length_m: 0.0, arrived: false };
        let basis = |u: f64| {
            let v = 1.0 - u;
            [v * v, 2.0 * u * v, u * u]
        };
        // the curve lies in the box of its control points: only shapes meeting it can count
        let mask = self.near_mask(&Aabb::from_points([curve.p0, curve.p1, curve.p2]));
        let mut a = curve.p0;
        for j in 0..m {
            let (u0, u1) = (j as f64 / m as f64, (j + 1) as f64 / m as f64);
            let b = curve.point(u1);
            let entry = self.goal_entry(a, b);
            let (mut ga, mut gb) = (Vec2::ZERO, Vec2::ZERO);
            let want = grad.is_some();
            let (cost, length) = match entry {
                Some(t) => {
                    let c = self.cut_chord(mask, a, b, t, want.then_some((&mut ga, &mut gb)));
                    (c, t * a.distance(b))
                }
                None => (self.chord_among(mask, a, b, want.then_some((&mut ga, &mut gb))), a.distance(b)),
            };
            out.cost_m += cost;
            out.length_m += length;
            if let Some((gc, gl)) = grad.as_mut() {
                let (ba, bb) = (basis(u0), basis(u1));
                // length gradient of the (possibly cut) chord
                let d = b - a;
                let len = d.length();
                let (mut la, mut lb) = (Vec2::ZERO, Vec2::ZERO);
                if len > 1e-9 {
                    let unit = d / len;
                    match entry {
                        Some(t) => {
                            let n = (a + t * d - self.goal.center_m).normalize_or_zero();
                            let (dta, dtb) = crossing_derivative(t, n, d);
                            la = -t * unit + len * dta;
                            lb = t * unit + len * dtb;
                        }
                        None => {
                            la = -unit;
                            lb = unit;
                        }
                    }
                }
                for c in 0..3 {
                    gc[c] += ba[c] * ga + bb[c] * gb;
                    gl[c] += ba[c] * la + bb[c] * lb;
                }
            }
            if entry.is_some() {
                out.arrived = true;
                break;
            }
            a = b;
        }
        out
    }

    /// Cost of flying straight from `p` into the arrival circle, to the point
    /// [`ARRIVAL_INSET_M`](crate::scenario::ARRIVAL_INSET_M) inside the rim nearest `p`
    /// (so a plan ending there has arrived); adds its gradient into `grad` when given. Zero
    /// inside the circle.
    pub fn to_goal(&self, p: Vec2, grad: Option<&mut Vec2>) -> f64 {
        let g = self.goal;
        let off = p - g.center_m;
        let dist = off.length();
        if dist <= g.radius_m {
            return 0.0;
        }
        let u = off / dist;
        // aim a little inside the rim, so that a plan ending there has arrived
        let inset = g.aim_radius_m();
        let q = g.center_m + inset * u;
        let Some(gp) = grad else {
            return self.chord(p, q, None);
        };
        let (mut ga, mut gq) = (Vec2::ZERO, Vec2::ZERO);
        let cost = self.chord(p, q, Some((&mut ga, &mut gq)));
        // dq/dp = (r/|off|)(I − u uᵀ)
        let k = inset / dist;
        *gp += ga + k * (gq - gq.dot(u) * u);
        cost
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::threat::{Circle, Polygon, Sector};
    use approx::assert_relative_eq;

    fn cost() -> ChordCost {
        ChordCost::new(
            vec![
                Shape::Circle(Circle::new(Vec2::new(0.0, 0.0), 10_000.0)),
                Shape::Sector(Sector::new(Vec2::new(20_000.0, 12_000.0), 8_000.0, 3.5, 1.8)),
                Shape::Polygon(Polygon::new(vec![
                    Vec2::new(-5_000.0, 14_000.0),
                    Vec2::new(6_000.0, 15_000.0),
                    Vec2::new(2_000.0, 22_000.0),
                ])),
            ],
            10.0,
            Goal { center_m: Vec2::new(50_000.0, 0.0), radius_m: 5_000.0 },
        )
    }

    #[test]
    fn chord_through_a_circle_costs_length_plus_weighted_chord() {
        let c = cost();
        let v = c.chord(Vec2::new(-20_000.0, 0.0), Vec2::new(20_000.0, 0.0), None);
        assert_relative_eq!(v, 40_000.0 + 10.0 * 20_000.0, max_relative = 1e-12);
        assert_eq!(c.goal_entry(Vec2::new(40_000.0, 0.0), Vec2::new(60_000.0, 0.0)), Some(0.25));
        let inset = crate::scenario::ARRIVAL_INSET_M;
        assert_relative_eq!(c.to_goal(Vec2::new(40_000.0, 0.0), None), 5_000.0 + inset, max_relative = 1e-12);
        let seg = c.bezier(&QuadBezier::line(Vec2::new(30_000.0, 0.0), Vec2::new(60_000.0, 0.0)), 8, None);
        assert!(seg.arrived);
        assert_relative_eq!(seg.cost_m, 15_000.0, max_relative = 1e-12);
    }

    #[test]
    fn gradients_match_finite_differences() {
        let c = cost();
        let h = 0.01;
        let pairs = [
            (Vec2::new(-14_000.0, 6_000.0), Vec2::new(45_000.0, 2_000.0)),
            (Vec2::new(9_000.0, 20_000.0), Vec2::new(26_000.0, 5_000.0)),
            (Vec2::new(-3_000.0, 10_000.0), Vec2::new(8_000.0, 21_000.0)),
        ];
        for (a, b) in pairs {
            let (mut ga, mut gb) = (Vec2::ZERO, Vec2::ZERO);
            c.chord(a, b, Some((&mut ga, &mut gb)));
            for axis in [Vec2::X, Vec2::Y] {
                let fa = (c.chord(a + h * axis, b, None) - c.chord(a - h * axis, b, None)) / (2.0 * h);
                let fb = (c.chord(a, b + h * axis, None) - c.chord(a, b - h * axis, None)) / (2.0 * h);
                assert_relative_eq!(ga.dot(axis), fa, epsilon = 1e-4, max_relative = 1e-5);
                assert_relative_eq!(gb.dot(axis), fb, epsilon = 1e-4, max_relative = 1e-5);
            }
        }
        let curve =
            QuadBezier::new(Vec2::new(-15_000.0, 3_000.0), Vec2::new(20_000.0, 16_000.0), Vec2::new(52_000.0, 2_000.0));
        let mut gc = [Vec2::ZERO; 3];
        let mut gl = [Vec2::ZERO; 3];
        c.bezier(&curve, 16, Some((&mut gc, &mut gl)));
        for k in 0..3 {
            for axis in [Vec2::X, Vec2::Y] {
                let bump = |s: f64| {
                    let mut q = [curve.p0, curve.p1, curve.p2];
                    q[k] += s * h * axis;
                    c.bezier(&QuadBezier::new(q[0], q[1], q[2]), 16, None)
                };
                let (p, m) = (bump(1.0), bump(-1.0));
                assert_relative_eq!(
                    gc[k].dot(axis),
                    (p.cost_m - m.cost_m) / (2.0 * h),
                    epsilon = 1e-3,
                    max_relative = 1e-5
                );
                assert_relative_eq!(
                    gl[k].dot(axis),
                    (p.length_m - m.length_m) / (2.0 * h),
                    epsilon = 1e-6,
                    max_relative = 1e-6
                );
            }
        }
        let p = Vec2::new(30_000.0, 9_000.0);
        let mut gp = Vec2::ZERO;
        c.to_goal(p, Some(&mut gp));
        for axis in [Vec2::X, Vec2::Y] {
            let fd = (c.to_goal(p + h * axis, None) - c.to_goal(p - h * axis, None)) / (2.0 * h);
            assert_relative_eq!(gp.dot(axis), fd, epsilon = 1e-4, max_relative = 1e-5);
        }
    }
}
